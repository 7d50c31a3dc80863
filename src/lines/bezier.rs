//! Cubic Bézier segments in pixel coordinates, and the little geometry the
//! curve fitter ([`super::fit`]) and the renderers need from them.
//!
//! A [`Cubic`] is stored by its four control points in the Bernstein basis,
//! `B(t) = (1-t)³·p0 + 3(1-t)²t·p1 + 3(1-t)t²·p2 + t³·p3`, `t ∈ [0, 1]`.
//! Everything is in `f32` pixels (x right, y down), the unit of the rest of
//! the crate; intermediate sums that could lose precision use `f64`.
//!
//! Flattening uses the classic uniform-subdivision bound (the chord error
//! of a step `h` is at most `h²/8 · max|B''|`, and `max|B''|` is at most six
//! times the largest second difference of the control points), so the
//! number of points it emits is known up front and the error bound is a
//! guarantee, not an estimate. Arc length uses Gravesen's estimate
//! (J. Gravesen, "Adaptive subdivision and the length and energy of Bézier
//! curves", 1997: the mean of chord and control-polygon lengths) with
//! adaptive subdivision. Nearest points are found by dense sampling (two samples
//! per pixel of control polygon) with every local minimum refined by
//! safeguarded Newton steps, so only a minimum narrower than the sampling
//! step could be missed.
//!
//! No function here panics, whatever the input: degenerate curves
//! (coincident control points) and non-positive or NaN tolerances are
//! handled by documented fallbacks.

// `!(a > b)` means "fails unless a > b", NaN included: degenerate input
// must take the safe branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

/// A point or vector `[x, y]` in pixels.
pub type Point = [f32; 2];

/// Largest number of points [`Cubic::flatten`] emits for one segment, so a
/// tiny tolerance on a huge curve cannot exhaust memory.
const MAX_FLATTEN_POINTS: usize = 1 << 16;

/// Smallest tolerance the flattening and length functions work to (px);
/// smaller, zero, negative or NaN tolerances are raised to this.
const MIN_TOLERANCE: f32 = 1e-4;

/// Deepest subdivision [`Cubic::arclen`] goes to (at most `2^16` leaves).
const MAX_ARCLEN_DEPTH: u32 = 16;

/// A cubic Bézier segment: starts at `p0` heading towards `p1`, ends at `p3`
/// arriving from the direction of `p2`. Coordinates are pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cubic {
    /// Start point (`t = 0`).
    pub p0: Point,
    /// First inner control point; `3·(p1 − p0)` is the derivative at `t = 0`.
    pub p1: Point,
    /// Second inner control point; `3·(p3 − p2)` is the derivative at `t = 1`.
    pub p2: Point,
    /// End point (`t = 1`).
    pub p3: Point,
}

impl Cubic {
    /// The curve from its four control points (pixels). Cost: O(1).
    pub fn new(p0: Point, p1: Point, p2: Point, p3: Point) -> Cubic {
        Cubic { p0, p1, p2, p3 }
    }

    /// A zero-length segment sitting at `p` (all four control points equal).
    /// Cost: O(1).
    pub fn point(p: Point) -> Cubic {
        Cubic::new(p, p, p, p)
    }

    /// The straight segment from `a` to `b` with its inner control points at
    /// 1/3 and 2/3 of the way, so that it is also uniformly parameterized
    /// (`eval(t)` is `t` of the way from `a` to `b`). Cost: O(1).
    pub fn line(a: Point, b: Point) -> Cubic {
        Cubic::new(
            a,
            lerp_point(a, b, 1.0 / 3.0),
            lerp_point(a, b, 2.0 / 3.0),
            b,
        )
    }

    /// The point at parameter `t` (pixels). `t` is not clamped: outside
    /// `[0, 1]` the polynomial is extrapolated. Cost: O(1).
    pub fn eval(&self, t: f32) -> Point {
        let mt = 1.0 - t;
        let (b0, b1, b2, b3) = (mt * mt * mt, 3.0 * mt * mt * t, 3.0 * mt * t * t, t * t * t);
        [
            b0 * self.p0[0] + b1 * self.p1[0] + b2 * self.p2[0] + b3 * self.p3[0],
            b0 * self.p0[1] + b1 * self.p1[1] + b2 * self.p2[1] + b3 * self.p3[1],
        ]
    }

    /// The first derivative `dB/dt` at `t` (pixels per unit of `t`); its
    /// direction is the tangent. Cost: O(1).
    pub fn derivative(&self, t: f32) -> Point {
        let mt = 1.0 - t;
        let (a, b, c) = (3.0 * mt * mt, 6.0 * mt * t, 3.0 * t * t);
        let d0 = sub(self.p1, self.p0);
        let d1 = sub(self.p2, self.p1);
        let d2 = sub(self.p3, self.p2);
        [
            a * d0[0] + b * d1[0] + c * d2[0],
            a * d0[1] + b * d1[1] + c * d2[1],
        ]
    }

    /// The second derivative `d²B/dt²` at `t` (pixels per unit of `t`²).
    /// Cost: O(1).
    pub fn second_derivative(&self, t: f32) -> Point {
        let mt = 1.0 - t;
        let e0 = second_difference(self.p0, self.p1, self.p2);
        let e1 = second_difference(self.p1, self.p2, self.p3);
        [
            6.0 * (mt * e0[0] + t * e1[0]),
            6.0 * (mt * e0[1] + t * e1[1]),
        ]
    }

    /// Control-point interpolation: `t = 0` gives `self`, `t = 1` gives
    /// `other`, each control point moving on a straight line in between.
    /// This is the morph of two segments whose samples correspond
    /// parameter by parameter. Cost: O(1).
    pub fn lerp(&self, other: &Cubic, t: f32) -> Cubic {
        Cubic::new(
            lerp_point(self.p0, other.p0, t),
            lerp_point(self.p1, other.p1, t),
            lerp_point(self.p2, other.p2, t),
            lerp_point(self.p3, other.p3, t),
        )
    }

    /// The two halves of the curve split at `t` (de Casteljau); the first
    /// covers `[0, t]`, the second `[t, 1]`, each reparameterized to
    /// `[0, 1]`. Cost: O(1).
    pub fn split(&self, t: f32) -> (Cubic, Cubic) {
        let p01 = lerp_point(self.p0, self.p1, t);
        let p12 = lerp_point(self.p1, self.p2, t);
        let p23 = lerp_point(self.p2, self.p3, t);
        let p012 = lerp_point(p01, p12, t);
        let p123 = lerp_point(p12, p23, t);
        let mid = lerp_point(p012, p123, t);
        (
            Cubic::new(self.p0, p01, p012, mid),
            Cubic::new(mid, p123, p23, self.p3),
        )
    }

    /// Appends to `out` a polyline approximating the curve: the points at
    /// `t = i/n`, `i = 1..=n` (so `p0` is *not* appended and the last point
    /// is exactly `p3`). Every point of the curve is within `tolerance`
    /// pixels of the polyline and vice versa.
    ///
    /// `n` comes from the uniform-subdivision bound
    /// `n = ⌈√(0.75·M / tolerance)⌉` where `M` is the largest second
    /// difference of the control points, capped at 65 536 points; a
    /// tolerance below 1e-4 px (or NaN) is treated as 1e-4 px. A
    /// straight segment gives a single point. Cost: O(n).
    pub fn flatten(&self, tolerance: f32, out: &mut Vec<Point>) {
        let n = self.flatten_count(tolerance);
        out.reserve(n);
        for i in 1..n {
            out.push(self.eval(i as f32 / n as f32));
        }
        out.push(self.p3);
    }

    /// The number of chords [`Cubic::flatten`] uses for `tolerance`.
    fn flatten_count(&self, tolerance: f32) -> usize {
        let tol = sanitize_tolerance(tolerance);
        let m = norm(second_difference(self.p0, self.p1, self.p2))
            .max(norm(second_difference(self.p1, self.p2, self.p3)));
        // `as` saturates (NaN → 0, ∞ → usize::MAX), and the clamp keeps
        // the count sane either way.
        let n = (0.75 * m / tol).sqrt().ceil();
        (n as usize).clamp(1, MAX_FLATTEN_POINTS)
    }

    /// Arc length of the curve in pixels, to within about `tolerance`
    /// pixels (adaptive subdivision until the control polygon is within
    /// `tolerance` of the chord on every piece, then Gravesen's
    /// `(chord + polygon) / 2` per piece, which is far more accurate than
    /// that criterion suggests). Tolerances below 1e-4 px or NaN are
    /// treated as 1e-4 px; subdivision stops at depth 16 regardless.
    /// Cost: O(number of pieces), a handful for a typical stroke segment.
    pub fn arclen(&self, tolerance: f32) -> f32 {
        let tol = sanitize_tolerance(tolerance);
        // Summed in f64 so thousands of pieces do not accumulate rounding.
        fn rec(c: &Cubic, tol: f32, depth: u32) -> f64 {
            let chord = distance(c.p0, c.p3);
            let poly = distance(c.p0, c.p1) + distance(c.p1, c.p2) + distance(c.p2, c.p3);
            // `!(x > tol)` rather than `x <= tol`, so NaN stops too.
            if !(poly - chord > tol) || depth >= MAX_ARCLEN_DEPTH {
                return 0.5 * (f64::from(chord) + f64::from(poly));
            }
            let (a, b) = c.split(0.5);
            rec(&a, tol * 0.5, depth + 1) + rec(&b, tol * 0.5, depth + 1)
        }
        rec(self, tol, 0) as f32
    }

    /// The parameter `t ∈ [0, 1]` of the point of the curve nearest to `p`,
    /// and the distance to it in pixels.
    ///
    /// Samples the curve densely (two samples per pixel of control-polygon
    /// length, 16 to 256 samples), then refines every local minimum of the
    /// sampled distance with safeguarded Newton steps on
    /// `(B(t) − p)·B'(t) = 0` and keeps the best; refining only the best
    /// sample could settle in the wrong basin on a looping curve. Cost:
    /// O(samples), about twenty flops per sample.
    pub fn nearest(&self, p: Point) -> (f32, f32) {
        let poly =
            distance(self.p0, self.p1) + distance(self.p1, self.p2) + distance(self.p2, self.p3);
        let samples = ((2.0 * poly).ceil() as usize).clamp(16, 256);
        let power = Power::new(self);
        let q = sub(p, self.p0);
        let at = |i: usize| {
            let t = i as f32 / samples as f32;
            (t, dist2(power.eval(t), q))
        };
        let mut best = (0.0f32, f32::INFINITY);
        let (mut prev, mut cur) = ((0.0f32, f32::INFINITY), at(0));
        for i in 0..=samples {
            let next = if i < samples {
                at(i + 1)
            } else {
                (1.0, f32::INFINITY)
            };
            // `!(a > b)` rather than `a <= b` so NaN distances still count.
            if !(cur.1 > prev.1) && !(cur.1 > next.1) {
                let r = power.refine(q, cur.0, cur.1, 8);
                if !(r.1 >= best.1) {
                    best = r;
                }
            }
            (prev, cur) = (cur, next);
        }
        (best.0, best.1.sqrt())
    }

    /// Axis-aligned box of the control points, `(min, max)`; it contains
    /// the whole curve (convex-hull property). Cost: O(1).
    pub fn control_bounds(&self) -> (Point, Point) {
        let xs = [self.p0[0], self.p1[0], self.p2[0], self.p3[0]];
        let ys = [self.p0[1], self.p1[1], self.p2[1], self.p3[1]];
        let min = [
            xs.iter().copied().fold(f32::INFINITY, f32::min),
            ys.iter().copied().fold(f32::INFINITY, f32::min),
        ];
        let max = [
            xs.iter().copied().fold(f32::NEG_INFINITY, f32::max),
            ys.iter().copied().fold(f32::NEG_INFINITY, f32::max),
        ];
        (min, max)
    }
}

/// A cubic in power form relative to its start point,
/// `B(t) − p0 = ((a·t + b)·t + c)·t`: the cheap evaluation of position and
/// both derivatives that nearest-point searches repeat many times. Working
/// relative to `p0` avoids the cancellation the power form otherwise
/// suffers far from the origin.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Power {
    a: Point,
    b: Point,
    c: Point,
}

impl Power {
    /// The power form of `cubic`; positions it returns are relative to
    /// `cubic.p0`.
    pub(crate) fn new(cubic: &Cubic) -> Power {
        let d1 = sub(cubic.p1, cubic.p0);
        let d2 = sub(cubic.p2, cubic.p1);
        let d3 = sub(cubic.p3, cubic.p2);
        // c = 3·d1, b = 3·(d2 − d1), a = d3 − 2·d2 + d1.
        Power {
            a: [d3[0] - 2.0 * d2[0] + d1[0], d3[1] - 2.0 * d2[1] + d1[1]],
            b: scale(sub(d2, d1), 3.0),
            c: scale(d1, 3.0),
        }
    }

    /// `B(t) − p0`.
    pub(crate) fn eval(&self, t: f32) -> Point {
        [
            ((self.a[0] * t + self.b[0]) * t + self.c[0]) * t,
            ((self.a[1] * t + self.b[1]) * t + self.c[1]) * t,
        ]
    }

    /// Up to `iterations` Newton steps on `(B(t) − p)·B'(t) = 0` towards
    /// the curve point nearest `q` (given relative to `p0`), starting from
    /// `t` whose squared distance is `d2`. Each step is clamped to
    /// `[0, 1]`, halved up to twice if it does not bring the point closer
    /// and dropped if it still does not; iteration stops once a step moves
    /// the point by less than 1e-4 px. Returns the best `(t, d²)` seen.
    pub(crate) fn refine(
        &self,
        q: Point,
        mut t: f32,
        mut d2: f32,
        iterations: usize,
    ) -> (f32, f32) {
        let (a, b, c) = (self.a, self.b, self.c);
        for _ in 0..iterations {
            let e = sub(self.eval(t), q);
            let d1 = [
                (3.0 * a[0] * t + 2.0 * b[0]) * t + c[0],
                (3.0 * a[1] * t + 2.0 * b[1]) * t + c[1],
            ];
            let dd = [6.0 * a[0] * t + 2.0 * b[0], 6.0 * a[1] * t + 2.0 * b[1]];
            let speed2 = dot(d1, d1);
            let num = dot(e, d1);
            let den = speed2 + dot(e, dd);
            // A non-positive second derivative of the squared distance
            // means Newton would climb; a plain gradient step scaled by
            // |B'|² is the safe direction then.
            let step = if den > f32::EPSILON * speed2 {
                num / den
            } else if speed2 > 0.0 {
                num / speed2
            } else {
                break;
            };
            if !step.is_finite() {
                break;
            }
            let mut improved = false;
            let mut h = step;
            for _ in 0..3 {
                let nt = (t - h).clamp(0.0, 1.0);
                if nt == t {
                    break;
                }
                let nd2 = dist2(self.eval(nt), q);
                if nd2 < d2 {
                    t = nt;
                    d2 = nd2;
                    improved = true;
                    break;
                }
                h *= 0.5;
            }
            // `h²·|B'|²` is the squared move of the point along the curve.
            if !improved || h * h * speed2 < 1e-8 {
                break;
            }
        }
        (t, d2)
    }
}

/// Euclidean distance between two points, pixels. Cost: O(1).
///
/// A plain square root of the sum of squares rather than `hypot`, which is
/// several times slower and guards against overflow only beyond 1e19 px.
pub fn distance(a: Point, b: Point) -> f32 {
    norm(sub(a, b))
}

/// Squared distance (px²): cheaper than [`distance`] for comparisons.
pub(crate) fn dist2(a: Point, b: Point) -> f32 {
    let d = sub(a, b);
    dot(d, d)
}

/// `a − b`.
pub(crate) fn sub(a: Point, b: Point) -> Point {
    [a[0] - b[0], a[1] - b[1]]
}

/// `a · s`.
pub(crate) fn scale(a: Point, s: f32) -> Point {
    [a[0] * s, a[1] * s]
}

/// Dot product.
pub(crate) fn dot(a: Point, b: Point) -> f32 {
    a[0] * b[0] + a[1] * b[1]
}

/// z-component of the cross product (positive when `b` turns left of `a`
/// in a y-up frame).
pub(crate) fn cross(a: Point, b: Point) -> f32 {
    a[0] * b[1] - a[1] * b[0]
}

/// Length of a vector.
pub(crate) fn norm(a: Point) -> f32 {
    dot(a, a).sqrt()
}

/// `a` scaled to unit length, or `None` when it is (numerically) zero or
/// not finite.
pub(crate) fn normalize(a: Point) -> Option<Point> {
    let n = norm(a);
    if n > f32::MIN_POSITIVE * 16.0 && n.is_finite() {
        Some([a[0] / n, a[1] / n])
    } else {
        None
    }
}

/// The point `t` of the way from `a` to `b`. Written as `a + t(b − a)`
/// rather than `(1−t)a + tb` so that `t = 0` returns `a` exactly.
pub(crate) fn lerp_point(a: Point, b: Point, t: f32) -> Point {
    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
}

/// `a − 2b + c`, the second difference of three control points.
fn second_difference(a: Point, b: Point, c: Point) -> Point {
    [a[0] - 2.0 * b[0] + c[0], a[1] - 2.0 * b[1] + c[1]]
}

/// Tolerances the flattening and length code can work to.
fn sanitize_tolerance(tolerance: f32) -> f32 {
    if tolerance > MIN_TOLERANCE {
        tolerance
    } else {
        MIN_TOLERANCE
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Point, b: Point, eps: f32) -> bool {
        distance(a, b) <= eps
    }

    /// A quarter of the unit circle scaled to `r`, with the standard
    /// handle length `4/3·tan(π/8)·r`.
    fn quarter(r: f32) -> Cubic {
        let k = 4.0 / 3.0 * (std::f32::consts::PI / 8.0).tan() * r;
        Cubic::new([r, 0.0], [r, k], [k, r], [0.0, r])
    }

    #[test]
    fn eval_hits_endpoints_and_line_is_uniform() {
        let c = Cubic::new([1.0, 2.0], [3.0, 7.0], [8.0, -1.0], [10.0, 4.0]);
        assert_eq!(c.eval(0.0), c.p0);
        assert_eq!(c.eval(1.0), c.p3);
        let l = Cubic::line([0.0, 0.0], [9.0, 3.0]);
        for i in 0..=10 {
            let t = i as f32 / 10.0;
            assert!(close(l.eval(t), [9.0 * t, 3.0 * t], 1e-5));
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let c = Cubic::new([1.0, 2.0], [3.0, 7.0], [8.0, -1.0], [10.0, 4.0]);
        let h = 1e-3;
        for i in 1..10 {
            let t = i as f32 / 10.0;
            let fd = scale(sub(c.eval(t + h), c.eval(t - h)), 0.5 / h);
            assert!(close(c.derivative(t), fd, 2e-2), "t={t}");
            let fd2 = scale(sub(c.derivative(t + h), c.derivative(t - h)), 0.5 / h);
            assert!(close(c.second_derivative(t), fd2, 5e-2), "t={t}");
        }
        assert!(close(c.derivative(0.0), scale(sub(c.p1, c.p0), 3.0), 1e-5));
        assert!(close(c.derivative(1.0), scale(sub(c.p3, c.p2), 3.0), 1e-5));
    }

    #[test]
    fn split_halves_trace_the_same_curve() {
        let c = Cubic::new([1.0, 2.0], [3.0, 7.0], [8.0, -1.0], [10.0, 4.0]);
        let (a, b) = c.split(0.3);
        for i in 0..=10 {
            let s = i as f32 / 10.0;
            assert!(close(a.eval(s), c.eval(0.3 * s), 1e-4));
            assert!(close(b.eval(s), c.eval(0.3 + 0.7 * s), 1e-4));
        }
    }

    #[test]
    fn lerp_interpolates_control_points() {
        let a = Cubic::line([0.0, 0.0], [3.0, 0.0]);
        let b = Cubic::line([0.0, 6.0], [3.0, 6.0]);
        assert_eq!(a.lerp(&b, 0.0), a);
        assert_eq!(a.lerp(&b, 0.5), Cubic::line([0.0, 3.0], [3.0, 3.0]));
        assert_eq!(a.lerp(&b, 1.0), b);
    }

    #[test]
    fn flatten_stays_within_tolerance() {
        let c = quarter(50.0);
        for tol in [1.0, 0.25, 0.01] {
            let mut pts = vec![c.p0];
            c.flatten(tol, &mut pts);
            assert_eq!(*pts.last().unwrap(), c.p3);
            // Midpoints of the chords are where a chord is farthest from
            // the curve; they must be within tolerance of the circle.
            for w in pts.windows(2) {
                let m = lerp_point(w[0], w[1], 0.5);
                assert!((norm(m) - 50.0).abs() <= tol + 0.03, "tol={tol}");
            }
        }
        let mut out = Vec::new();
        Cubic::line([0.0, 0.0], [100.0, 0.0]).flatten(0.1, &mut out);
        assert_eq!(out, vec![[100.0, 0.0]]);
    }

    #[test]
    fn flatten_survives_degenerate_tolerances() {
        let c = quarter(1e6);
        for tol in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            let mut out = Vec::new();
            c.flatten(tol, &mut out);
            assert!(!out.is_empty() && out.len() <= MAX_FLATTEN_POINTS);
            assert_eq!(*out.last().unwrap(), c.p3);
        }
    }

    #[test]
    fn arclen_of_quarter_circle_and_line() {
        let l = quarter(50.0).arclen(1e-3);
        assert!((l - 25.0 * std::f32::consts::PI).abs() < 0.02, "{l}");
        assert!((Cubic::line([0.0, 0.0], [3.0, 4.0]).arclen(0.1) - 5.0).abs() < 1e-5);
        assert_eq!(Cubic::point([2.0, 2.0]).arclen(0.1), 0.0);
        assert!(quarter(50.0).arclen(f32::NAN).is_finite());
    }

    #[test]
    fn nearest_finds_foot_points() {
        let c = quarter(50.0);
        for i in 0..=20 {
            let a = i as f32 / 20.0 * std::f32::consts::FRAC_PI_2;
            let p = [60.0 * a.cos(), 60.0 * a.sin()];
            let (_, d) = c.nearest(p);
            assert!((d - 10.0).abs() < 0.05, "{i}: {d}");
        }
        // Beyond the end, the endpoint is nearest.
        let (t, d) = c.nearest([50.0, -10.0]);
        assert_eq!(t, 0.0);
        assert!((d - 10.0).abs() < 1e-4);
        // Degenerate curve.
        let (t, d) = Cubic::point([1.0, 1.0]).nearest([4.0, 5.0]);
        assert!(t.is_finite() && (d - 5.0).abs() < 1e-5);
    }

    #[test]
    fn nearest_matches_brute_force_on_loops() {
        // A self-intersecting loop and an S: distance functions with
        // several local minima.
        let curves = [
            Cubic::new([0.0, 0.0], [120.0, 80.0], [-120.0, 80.0], [0.0, 0.0]),
            Cubic::new([0.0, 0.0], [60.0, 90.0], [-20.0, -90.0], [40.0, 0.0]),
            Cubic::new([3.0, 4.0], [3.1, 4.0], [2.9, 4.1], [3.0, 4.05]),
        ];
        for c in &curves {
            for i in 0..40 {
                let p = [
                    -40.0 + 97.0 * ((i * 7) % 40) as f32 / 40.0,
                    -30.0 + 110.0 * ((i * 13) % 40) as f32 / 40.0,
                ];
                let brute = (0..=20_000)
                    .map(|k| distance(c.eval(k as f32 / 20_000.0), p))
                    .fold(f32::INFINITY, f32::min);
                let (t, d) = c.nearest(p);
                assert!((0.0..=1.0).contains(&t));
                assert!((distance(c.eval(t), p) - d).abs() < 1e-3);
                assert!(d <= brute + 1e-3, "{c:?} {p:?}: {d} vs {brute}");
            }
        }
    }
}
