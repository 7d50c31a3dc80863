//! Fitting tracked pixel chains with piecewise cubic Bézier curves.
//!
//! # Algorithm
//!
//! This is Philip J. Schneider's "An Algorithm for Automatically Fitting
//! Digitized Curves" (*Graphics Gems*, 1990), written out by hand here
//! because it is the heart of the method: the fit decides both how a stroke
//! looks and how it can be morphed. For a chain of samples (skeleton pixel
//! centres ~0.5–1.5 px apart, staircase-shaped, or any polyline):
//!
//! 1. **Corners.** At every sample the turning angle is measured between
//!    the chords to the first samples at least 3 px away (straight-line
//!    distance) on either side — wide enough that the single-pixel steps of
//!    a digital staircase, or ±0.5 px jitter, turn by far less than a real
//!    corner. Samples turning by more than [`FitParams::corner_angle`] that
//!    are local maxima of that angle become corners: segment boundaries
//!    with independent tangents on either side.
//! 2. **Light smoothing.** Between corners (which, like the ends of an open
//!    chain, stay put) the samples are smoothed with two passes of a
//!    `[1 2 1]/4` filter. The smoothed samples serve for tangent estimates,
//!    the initial parameterization, split choices and as *anchors* (below);
//!    the curve is fitted to, and its deviation measured against, the
//!    original samples.
//! 3. **Tangents** at joins are the linear term of a least-squares
//!    quadratic through the smoothed samples within 4 px on both sides,
//!    which is unbiased on circles and averages the staircase away.
//! 4. **Fit one segment** (Schneider): chord-length parameterization; the
//!    handle lengths `α₁, α₂` along the join tangents by linear least
//!    squares — and at corners and chain ends, where no neighbour shares
//!    the tangent, after two rounds along a one-sided tangent estimate (6 px
//!    window), the whole inner control point, which removes that
//!    estimate's bias; one Newton–Raphson step per sample towards its
//!    nearest curve point (reparameterization); repeat, up to 8 rounds,
//!    while the error is within 4× the tolerance (or 0.5 px) and still
//!    falling. A sample's error is its distance to the curve point at its
//!    Newton-refined parameter, an upper bound on its distance to the
//!    curve, so an accepted segment is within tolerance for certain.
//! 5. **Split** a segment that does not fit at its sample of largest error
//!    (or, within 1.5 px of it, at the sample nearest the smoothed chain),
//!    with the tangent there estimated from the neighbours on both sides
//!    and shared by the two halves, so the join is G1. The curve passes
//!    through the join's *anchor*: the smoothed sample, or a point on the
//!    way to it from the sample, no farther than half the tolerance from
//!    the sample. Anchoring on the staircase's centre line rather than on a
//!    stair is what keeps noisy chains from splitting into slivers. Recurse
//!    (with an explicit stack, so long chains cannot overflow it). A long
//!    segment (over 256 samples) far beyond tolerance whose worst sample is
//!    in its outer quarters is split in the middle instead, which keeps the
//!    recursion balanced and the cost O(n log n) on very long chains.
//!
//! A closed chain is cut at a corner if it has one, else at the sample
//! nearest the smoothed loop, whose two sides then share one tangent: the
//! fit is closed and G1 at that seam.
//!
//! # Limits
//!
//! * Greedy: few segments, not provably the fewest. Splitting at the worst
//!   sample and fixed join tangents are Schneider's choices.
//! * The error bound is checked at the samples only; between two samples
//!   (≤ ~1.5 px apart) the curve cannot stray far, but it is not checked.
//!   A polygon with longer edges (a traced outline) must be given as
//!   [`densified`] samples, or the curve may bulge between its corners.
//! * Samples within ~1.5 px of an open chain's ends are never corners, and
//!   turns tighter than the ±3 px neighbourhood are seen as one corner.
//! * With noise close to the tolerance (e.g. ±0.5 px jitter at 0.75 px),
//!   every sample must still be within tolerance, so the segment count
//!   grows; give noisy input a tolerance that covers its noise.
//! * [`refit`] reuses a fit's structure on moved samples with free inner
//!   control points. It is exactly linear in the samples, but its joins are
//!   only as tangent-continuous as the moved samples are smooth: G1 is not
//!   imposed, since that constraint is not linear.
//!
//! Cost: about O(n log n) for a chain of n samples (each level of splitting
//! refits each sample a few times), roughly 0.3–0.5 ms for a smooth
//! 1000-sample stroke in a release build, more for erratic chains that need
//! a segment every few pixels (~1 ms for a 1000-step random walk).

// `!(a > b)` is this module's way of saying "fails unless a > b", NaN
// included: degenerate input must take the safe branch, never the other.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::bezier::{cross, dist2, distance, dot, normalize, scale, sub, Cubic, Point, Power};

/// Half-width (px, straight-line distance) of the neighbourhood a turning
/// angle is measured over: big enough that a one-pixel staircase step turns
/// by ~20° rather than 45°.
const CORNER_SPAN: f32 = 3.0;
/// Half-width (px) of the two-sided window a join tangent is estimated on.
const TANGENT_SPAN: f32 = 4.0;
/// Width (px) of the one-sided window used at chain ends and corners (only
/// a fallback there, the least squares normally choose those tangents);
/// wider than the two-sided one because one-sided estimates are noisier.
const END_TANGENT_SPAN: f32 = 6.0;
/// How far (px) from the worst sample a split may move to find a sample
/// that lies on the smoothed chain.
const SPLIT_SPAN: f32 = 1.5;
/// A split moves off the worst sample only if that makes its residual from
/// the smoothed chain smaller by at least this much (px); keeps noise-free
/// input splitting exactly at the worst sample.
const SPLIT_MARGIN: f32 = 0.05;
/// Most samples any neighbourhood walk visits, so runs of duplicate points
/// cannot make corner detection or tangent estimates quadratic.
const MAX_WALK: usize = 64;
/// Most least-squares/Newton rounds per segment attempt (Schneider uses 4;
/// more rounds rescue some segments that would otherwise split).
const MAX_REPARAM: usize = 8;
/// Reparameterize only while the error is within this multiple of the
/// tolerance; beyond it splitting is sure to be needed anyway.
const REPARAM_FACTOR: f32 = 4.0;
/// ... but always while it is within this many pixels: chord-length
/// parameters alone can be that far off on a smooth arc, which matters for
/// tight tolerances.
const REPARAM_FLOOR: f32 = 0.5;
/// Segments longer than this many samples that are far from fitting are
/// split in the middle rather than at an outlying worst sample.
const BALANCE_MIN: isize = 256;
/// Newton steps per sample per reparameterization round.
const NEWTON_STEPS: usize = 1;
/// Rounds fitted with the estimated tangents at free ends too, before the
/// free control points are let loose: the constrained fit fixes the
/// parameterization quickly, the free one then removes the estimate's bias.
const CONSTRAINED_ROUNDS: usize = 2;

/// The smallest tolerance used, pixels: requests below it (0, negative,
/// NaN) fit at this.
pub const MIN_TOLERANCE: f32 = 1e-3;

/// Parameters of [`fit`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitParams {
    /// Largest allowed distance (px) of any input sample from the fitted
    /// curve. Zero, negative or NaN means 0: every segment then interpolates
    /// its samples, typically one segment per pair of samples.
    pub tolerance: f32,
    /// Smallest turning angle (degrees, measured over ±3 px) that makes a
    /// sample a corner. 180 or more, or NaN, disables corners; 0 or less
    /// makes every local maximum of the turning angle a corner.
    pub corner_angle: f32,
}

impl Default for FitParams {
    /// 0.75 px and 60°: within a pixel of the skeleton, and only clearly
    /// sharp bends are corners.
    fn default() -> Self {
        FitParams {
            tolerance: 0.75,
            corner_angle: 60.0,
        }
    }
}

/// The structure of a fit: which input samples start and end each segment,
/// where exactly the segment ends are, and the parameter of every sample
/// within its segment. Applying it to another list of samples of the same
/// length with [`refit`] gives the corresponding curve.
///
/// Segment `k` covers the samples `breaks[k] ..= breaks[k + 1]`: it starts
/// at the anchor of break `k` (`t = 0`) and ends at the anchor of break
/// `k + 1` (`t = 1`), so the two segments at a break share its sample. For
/// a closed chain the indices run on past the last sample and are to be
/// taken modulo the number of samples `n`: `breaks[0] < n` and
/// `breaks.last() == breaks[0] + n`.
///
/// The anchor of break `k` is `s + anchor_weights[k]·(s̃ − s)` where `s` is
/// the sample at the break and `s̃` the same sample after the fit's light
/// smoothing (see [`FitStructure::anchors`]); the weight is 0 — the anchor
/// is the sample itself — at corners and at the ends of an open chain.
#[derive(Clone, Debug, PartialEq)]
pub struct FitStructure {
    /// Sample indices of the segment boundaries, strictly increasing except
    /// for the degenerate fits of one sample (`[0, 0]` open, `[0, 1]`
    /// closed); one more than there are segments, or none for no samples.
    pub breaks: Vec<usize>,
    /// Parameter `t ∈ [0, 1]` of every input sample within the segment that
    /// covers it, indexed like the samples. Break samples store 0 (they are
    /// represented by the anchors, at `t = 0` and `t = 1` of the segments
    /// they join), except the last sample of an open chain, which stores 1.
    pub params: Vec<f32>,
    /// Whether the chain is a loop: the last segment ends at the first
    /// segment's start.
    pub closed: bool,
    /// One flag per break: whether the fit is tangent-continuous (G1) there.
    /// False at corners and at the two ends of an open chain; for a closed
    /// chain the first and last flags describe the same seam and are equal.
    /// The smoothing behind the anchors holds the non-smooth breaks fixed.
    pub smooth: Vec<bool>,
    /// One weight in `[0, 1]` per break: how far its anchor lies from the
    /// sample towards the smoothed sample. Never more than half the fit's
    /// tolerance away from the sample.
    pub anchor_weights: Vec<f32>,
}

impl FitStructure {
    /// Number of segments described. Cost: O(1).
    pub fn segment_count(&self) -> usize {
        self.breaks.len().saturating_sub(1)
    }

    /// The segment endpoints this structure gives for `points` (pixels), one
    /// per break: the points [`refit`] makes its segments start and end at.
    /// Linear in `points`. The smoothed samples are the input after two
    /// passes of `[1 2 1]/4` (cyclic when closed) holding the samples at
    /// non-smooth breaks and the ends of an open chain fixed.
    ///
    /// Returns an empty `Vec` when `points` does not fit the structure (see
    /// [`refit`]). Cost: O(n).
    pub fn anchors(&self, points: &[Point]) -> Vec<Point> {
        let n = points.len();
        if n != self.params.len() || !self.is_valid(n) {
            return Vec::new();
        }
        let needs_smoothing = self.anchor_weights.iter().any(|&w| w != 0.0);
        let smoothed = if needs_smoothing {
            let mut fixed = vec![false; n];
            for (&b, &s) in self.breaks.iter().zip(&self.smooth) {
                if !s {
                    fixed[b % n] = true;
                }
            }
            if !self.closed {
                fixed[0] = true;
                fixed[n - 1] = true;
            }
            smooth_chain(points, &fixed)
        } else {
            Vec::new()
        };
        self.breaks
            .iter()
            .zip(&self.anchor_weights)
            .map(|(&b, &w)| {
                let p = points[b % n];
                if w == 0.0 {
                    p
                } else {
                    anchor_point(p, smoothed[b % n], w)
                }
            })
            .collect()
    }

    /// Whether the structure can be applied to `n` samples without
    /// indexing out of range: per-break vectors of equal length, breaks
    /// non-decreasing, within `0..n` when open, spanning exactly one turn
    /// when closed.
    fn is_valid(&self, n: usize) -> bool {
        let b = &self.breaks;
        if b.len() != self.smooth.len() || b.len() != self.anchor_weights.len() {
            return false;
        }
        if n == 0 {
            return b.is_empty();
        }
        if b.len() < 2 || b.windows(2).any(|w| w[1] < w[0]) {
            return false;
        }
        let (first, last) = (b[0], b[b.len() - 1]);
        if self.closed {
            first < n && last.checked_sub(first) == Some(n)
        } else {
            last < n
        }
    }
}

/// The result of [`fit`]: the segments and how they map onto the samples.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    /// The cubic segments in chain order (pixels); each starts exactly where
    /// the previous one ends, and for a closed chain the last ends where the
    /// first starts.
    pub segments: Vec<Cubic>,
    /// Which samples each segment covers and their parameters.
    pub structure: FitStructure,
}

/// The widest gap, pixels, that [`densified`] leaves between samples.
pub const MAX_GAP: f32 = 1.0;

/// `polygon` (closed when `closed`) with points added along every edge
/// longer than [`MAX_GAP`], evenly spaced: the samples [`fit`] needs. Its
/// error is measured at the samples only, so an outline traced as a few
/// long straight edges (a thin bar is four corners) could be fitted by a
/// curve that passes its corners and bulges between them. Cost: O(the
/// polygon's length in pixels).
pub fn densified(polygon: &[Point], closed: bool) -> Vec<Point> {
    let n = polygon.len();
    let edges = if closed { n } else { n.saturating_sub(1) };
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let a = polygon[i];
        out.push(a);
        if i < edges {
            let b = polygon[(i + 1) % n];
            let d = distance(a, b);
            // A non-finite edge is left as it is: nothing to fill it with.
            if d > MAX_GAP && d.is_finite() {
                // Bounded for absurd input; a traced edge is at most the
                // image's diagonal.
                let k = (d / MAX_GAP).ceil().min(1e6) as usize;
                for j in 1..k {
                    let t = j as f32 / k as f32;
                    out.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
                }
            }
        }
    }
    out
}

/// Fits `points` (pixels, in chain order) with few cubic segments, keeping
/// every point within `params.tolerance` of the curve, splitting at corners
/// and joining G1 elsewhere. See the module documentation for the method
/// and its limits.
///
/// `closed` means the last point connects back to the first (which is not
/// repeated); the fit is then a closed loop. An open fit starts exactly at
/// the first point and ends exactly at the last. Degenerate inputs: no
/// points give no segments; one point gives one zero-length segment; two
/// points give one straight segment (two, there and back, when closed).
///
/// Never panics. Cost: about O(n log n) time and O(n) memory for n points.
pub fn fit(points: &[Point], closed: bool, params: &FitParams) -> Fit {
    let trivial = |segments: Vec<Cubic>, breaks: Vec<usize>, params: Vec<f32>| {
        let k = breaks.len();
        Fit {
            segments,
            structure: FitStructure {
                breaks,
                params,
                closed,
                smooth: vec![false; k],
                anchor_weights: vec![0.0; k],
            },
        }
    };
    match *points {
        [] => trivial(Vec::new(), Vec::new(), Vec::new()),
        [p] => trivial(
            vec![Cubic::point(p)],
            vec![0, usize::from(closed)],
            vec![0.0],
        ),
        [a, b] if closed => trivial(
            vec![Cubic::line(a, b), Cubic::line(b, a)],
            vec![0, 1, 2],
            vec![0.0, 0.0],
        ),
        [a, b] => trivial(vec![Cubic::line(a, b)], vec![0, 1], vec![0.0, 1.0]),
        _ => Fitter::new(points, closed, params).run(),
    }
}

/// Least-squares fit of `points` — another list of samples with the same
/// length as the one `structure` came from, e.g. the same stroke's samples
/// moved somewhere else — holding the breaks and the per-sample parameters
/// fixed.
///
/// Each segment runs between the anchors of its breaks
/// ([`FitStructure::anchors`]); its inner control points solve the 2×2
/// normal equations (one system per coordinate, sharing its matrix) of the
/// least-squares fit of its interior samples at their fixed parameters.
/// The anchors are linear in the points and the matrix depends only on the
/// parameters, so the result is linear in the points:
/// `refit(lerp(A, B, s)) == lerp(refit(A), refit(B), s)` up to float
/// rounding — which is what makes morphing by control points exact. A
/// segment whose parameters leave the system singular or nearly so (too few
/// interior samples, or all at one parameter) is regularized towards the
/// straight line between its ends, which keeps that linearity.
///
/// Joins are not forced to be G1: they are as smooth as the moved samples
/// are (see the module documentation). On the points the structure came
/// from, the result is at least as close to the samples in the
/// least-squares sense as the fit itself (unless regularized).
///
/// Returns an empty `Vec` (never panics) when `points.len()` differs from
/// `structure.params.len()` or the structure is inconsistent (per-break
/// vectors of different lengths, breaks decreasing or out of range).
/// Cost: O(n).
pub fn refit(points: &[Point], structure: &FitStructure) -> Vec<Cubic> {
    let anchors = structure.anchors(points);
    if anchors.is_empty() {
        return Vec::new();
    }
    let n = points.len();
    structure
        .breaks
        .windows(2)
        .zip(anchors.windows(2))
        .map(|(b, a)| {
            let samples = (b[0] + 1..b[1]).map(|j| (structure.params[j % n], points[j % n]));
            free_fit(a[0], a[1], samples)
        })
        .collect()
}

/// Largest distance (px) from any of `points` to the curve made of
/// `segments` (each point's distance to its nearest segment, found with
/// [`Cubic::nearest`]).
///
/// Returns 0 for no points and `f32::INFINITY` for points but no segments.
/// Cost: O(points × segments) in the worst case; segments whose control
/// box is farther than the best distance so far are skipped cheaply, and
/// the search starts from the segment nearest the previous point, so points
/// in chain order cost about one or two nearest-point searches each.
pub fn max_deviation(points: &[Point], segments: &[Cubic]) -> f32 {
    if points.is_empty() {
        return 0.0;
    }
    if segments.is_empty() {
        return f32::INFINITY;
    }
    let boxes: Vec<(Point, Point)> = segments.iter().map(Cubic::control_bounds).collect();
    let mut guess = 0;
    let mut worst = 0.0f32;
    for &p in points {
        let mut best = segments[guess].nearest(p).1;
        for (k, (seg, &(lo, hi))) in segments.iter().zip(&boxes).enumerate() {
            if k == guess {
                continue;
            }
            let dx = (lo[0] - p[0]).max(p[0] - hi[0]).max(0.0);
            let dy = (lo[1] - p[1]).max(p[1] - hi[1]).max(0.0);
            if dx.hypot(dy) >= best {
                continue;
            }
            let d = seg.nearest(p).1;
            if d < best {
                best = d;
                guess = k;
            }
        }
        worst = worst.max(best);
    }
    worst
}

/// Two passes of `[1 2 1]/4` over `points` (cyclic — a fixed sample is
/// never moved, so an open chain must fix both ends), keeping the samples
/// marked `fixed`. Linear in the points. Cost: O(n).
fn smooth_chain(points: &[Point], fixed: &[bool]) -> Vec<Point> {
    let n = points.len();
    let mut cur = points.to_vec();
    if n < 3 {
        return cur;
    }
    let mut next = cur.clone();
    for _ in 0..2 {
        for i in 0..n {
            if fixed[i] {
                continue;
            }
            let (a, b, c) = (cur[(i + n - 1) % n], cur[i], cur[(i + 1) % n]);
            next[i] = [
                0.25 * (a[0] + 2.0 * b[0] + c[0]),
                0.25 * (a[1] + 2.0 * b[1] + c[1]),
            ];
        }
        std::mem::swap(&mut cur, &mut next);
    }
    cur
}

/// The point `w` of the way from sample `p` to its smoothed position `s`.
/// Shared by [`fit`] and [`refit`] so both compute anchors bit for bit the
/// same way.
fn anchor_point(p: Point, s: Point, w: f32) -> Point {
    [p[0] + w * (s[0] - p[0]), p[1] + w * (s[1] - p[1])]
}

/// The cubic from `p0` to `p3` whose inner control points minimize the
/// squared distances to `samples` (pairs of parameter and point), solved
/// in f64. The normal matrix depends only on the parameters; when it is
/// (nearly) singular a ridge term pulls the solution towards the straight
/// line's control points, so the result stays linear in all the points.
fn free_fit(p0: Point, p3: Point, samples: impl Iterator<Item = (f32, Point)>) -> Cubic {
    let line = Cubic::line(p0, p3);
    let (mut a11, mut a12, mut a22) = (0.0f64, 0.0f64, 0.0f64);
    let mut r1 = [0.0f64; 2];
    let mut r2 = [0.0f64; 2];
    for (t, p) in samples {
        let [b0, b1, b2, b3] = bernstein(t);
        a11 += b1 * b1;
        a12 += b1 * b2;
        a22 += b2 * b2;
        for c in 0..2 {
            let rest = f64::from(p[c]) - b0 * f64::from(p0[c]) - b3 * f64::from(p3[c]);
            r1[c] += b1 * rest;
            r2[c] += b2 * rest;
        }
    }
    let trace = a11 + a22;
    if !(trace > 1e-12) {
        return line;
    }
    // det / (a11·a22) is 1 − cos² of the angle between the two basis
    // columns; below 1e-3 the plain solution amplifies noise enormously.
    let det = a11 * a22 - a12 * a12;
    let lambda = if det > 1e-3 * a11 * a22 {
        0.0
    } else {
        1e-3 * trace
    };
    let (m11, m22) = (a11 + lambda, a22 + lambda);
    let det = m11 * m22 - a12 * a12;
    if !(det > 0.0) {
        return line;
    }
    let mut p1 = [0.0f32; 2];
    let mut p2 = [0.0f32; 2];
    for c in 0..2 {
        let y1 = r1[c] + lambda * f64::from(line.p1[c]);
        let y2 = r2[c] + lambda * f64::from(line.p2[c]);
        p1[c] = ((y1 * m22 - y2 * a12) / det) as f32;
        p2[c] = ((m11 * y2 - a12 * y1) / det) as f32;
    }
    Cubic::new(p0, p1, p2, p3)
}

/// The four cubic Bernstein polynomials at `t`, in f64.
fn bernstein(t: f32) -> [f64; 4] {
    let t = f64::from(t);
    let mt = 1.0 - t;
    [mt * mt * mt, 3.0 * mt * mt * t, 3.0 * mt * t * t, t * t * t]
}

/// Solves the `k × k` system `m·x = y` (k ≤ 4) by Gaussian elimination with
/// partial pivoting; `None` when a pivot is negligible against the
/// matrix's largest diagonal entry (singular or nearly so).
fn solve(mut m: [[f64; 4]; 4], mut y: [f64; 4], k: usize) -> Option<[f64; 4]> {
    let scale = (0..k).map(|i| m[i][i].abs()).fold(0.0f64, f64::max);
    if !(scale > 0.0) || !scale.is_finite() {
        return None;
    }
    for col in 0..k {
        let pivot = (col..k).max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))?;
        if !(m[pivot][col].abs() > 1e-10 * scale) {
            return None;
        }
        m.swap(col, pivot);
        y.swap(col, pivot);
        let top = m[col];
        for row in col + 1..k {
            let f = m[row][col] / top[col];
            for (a, b) in m[row][col..k].iter_mut().zip(&top[col..k]) {
                *a -= f * b;
            }
            y[row] -= f * y[col];
        }
    }
    let mut x = [0.0f64; 4];
    for row in (0..k).rev() {
        let mut v = y[row];
        for c in row + 1..k {
            v -= m[row][c] * x[c];
        }
        x[row] = v / m[row][row];
    }
    Some(x)
}

/// One end of a segment being fitted.
#[derive(Clone, Copy, Debug)]
struct End {
    /// Unrolled sample index.
    idx: isize,
    /// Where the curve ends: the break's anchor.
    pos: Point,
    /// Unit tangent pointing into the segment: the shared join tangent, or
    /// at a `free` end an estimate to fall back on.
    dir: Point,
    /// Whether the inner control point is free (corner or chain end) rather
    /// than constrained to `pos + α·dir` (G1 join).
    free: bool,
    /// Anchor weight of the break (see [`FitStructure::anchor_weights`]).
    weight: f32,
}

/// Least-squares sums of one segment at fixed parameters: `s[i][j] =
/// Σ Bᵢ₊₁·Bⱼ₊₁` and `x[i] = Σ Bᵢ₊₁·(p − B₀·p0 − B₃·p3)` over its interior
/// samples `p` (B₀…B₃ the Bernstein polynomials, p0/p3 the anchors).
struct Moments {
    s: [[f64; 2]; 2],
    x: [[f64; 2]; 2],
}

/// Why a segment did not fit.
#[derive(Clone, Copy, Debug)]
struct Failure {
    /// The interior sample of largest error.
    worst: isize,
    /// Whether the error was far beyond tolerance (no reparameterization
    /// was worth trying).
    hopeless: bool,
}

/// One fitted segment, between two ends.
struct Piece {
    start: End,
    end: End,
    cubic: Cubic,
}

/// The state of one [`fit`] call on three or more samples.
///
/// Sample indices are "unrolled" `isize`s: for a closed chain index `j`
/// means sample `j mod n`, so a loop can be walked past its seam.
struct Fitter<'a> {
    raw: &'a [Point],
    /// The samples after the smoothing of step 2 (same indexing).
    smooth: Vec<Point>,
    closed: bool,
    n: isize,
    tolerance: f32,
    corner_angle: f32,
    /// Per-sample parameters being filled in.
    params: Vec<f32>,
    /// Scratch: parameters of the segment being fitted.
    u: Vec<f32>,
}

impl<'a> Fitter<'a> {
    fn new(raw: &'a [Point], closed: bool, params: &FitParams) -> Self {
        Fitter {
            raw,
            smooth: Vec::new(),
            closed,
            // Slices never exceed isize::MAX elements.
            n: raw.len() as isize,
            // `max` returns the other operand for NaN: NaN becomes the
            // floor. A floor above float noise keeps a segment between two
            // neighbouring samples always acceptable, so splitting ends
            // (at exactly 0 rounding could reject it forever).
            tolerance: params.tolerance.max(MIN_TOLERANCE),
            corner_angle: params.corner_angle.to_radians(),
            params: vec![0.0; raw.len()],
            u: Vec::new(),
        }
    }

    fn wrap(&self, j: isize) -> usize {
        // Unrolled indices stay within a turn or two of 0..n; a compare is
        // much cheaper than the division of `rem_euclid` in the inner loops.
        let n = self.n;
        let j = if j < 0 {
            j + n
        } else if j >= n {
            j - n
        } else {
            j
        };
        if (0..n).contains(&j) {
            j as usize
        } else {
            j.rem_euclid(n) as usize
        }
    }

    fn raw(&self, j: isize) -> Point {
        self.raw[self.wrap(j)]
    }

    fn sm(&self, j: isize) -> Point {
        self.smooth[self.wrap(j)]
    }

    /// Steps a neighbourhood walk from `j` may take in direction `dir`
    /// without passing `lo`/`hi` or (closed) meeting itself round the loop.
    fn reach(&self, j: isize, dir: isize, lo: isize, hi: isize) -> isize {
        let room = if dir < 0 { j - lo } else { hi - j };
        let room = if self.closed {
            room.min((self.n - 1) / 2)
        } else {
            room
        };
        room.clamp(0, MAX_WALK as isize)
    }

    fn run(mut self) -> Fit {
        let n = self.n;
        let corners = self.find_corners();
        let mut fixed = vec![false; self.raw.len()];
        for &c in &corners {
            fixed[c as usize] = true;
        }
        if !self.closed {
            fixed[0] = true;
            fixed[self.raw.len() - 1] = true;
        }
        self.smooth = smooth_chain(self.raw, &fixed);

        // Piece boundaries: corners and chain ends, in unrolled indices.
        let cornerless_loop = self.closed && corners.is_empty();
        let mut bounds: Vec<isize> = Vec::new();
        if cornerless_loop {
            let start = self.quietest_sample();
            bounds.extend([start, start + n]);
        } else if self.closed {
            bounds.extend(corners.iter().copied());
            bounds.push(corners[0] + n);
        } else {
            bounds.push(0);
            bounds.extend(corners.iter().copied());
            bounds.push(n - 1);
        }

        let mut pieces: Vec<Piece> = Vec::new();
        for w in bounds.windows(2) {
            let (a, b) = (w[0], w[1]);
            let (start, end, limits) = if cornerless_loop {
                // Tangent windows wrap round the seam of a cornerless loop.
                let limits = (a - n, b + n);
                let dir = self
                    .tangent(a, limits, true, true)
                    .unwrap_or_else(|| self.chord_dir(a - 1, a + 1));
                let start = self.join(a, dir);
                let end = End {
                    idx: b,
                    dir: scale(dir, -1.0),
                    ..start
                };
                (start, end, limits)
            } else {
                // Elsewhere they stop at the piece's corners.
                let limits = (a, b);
                let da = self
                    .tangent(a, limits, false, true)
                    .unwrap_or_else(|| self.chord_dir(a, b));
                let db = self
                    .tangent(b, limits, true, false)
                    .map(|t| scale(t, -1.0))
                    .unwrap_or_else(|| self.chord_dir(b, a));
                (self.corner(a, da), self.corner(b, db), limits)
            };
            self.fit_piece(start, end, limits, &mut pieces);
        }

        let mut breaks = Vec::with_capacity(pieces.len() + 1);
        let mut smooth = Vec::with_capacity(pieces.len() + 1);
        let mut weights = Vec::with_capacity(pieces.len() + 1);
        if let Some(p) = pieces.first() {
            breaks.push(p.start.idx as usize);
            smooth.push(!p.start.free);
            weights.push(p.start.weight);
        }
        for p in &pieces {
            breaks.push(p.end.idx as usize);
            smooth.push(!p.end.free);
            weights.push(p.end.weight);
        }
        for &b in &breaks {
            let i = self.wrap(b as isize);
            self.params[i] = 0.0;
        }
        if !self.closed {
            self.params[self.raw.len() - 1] = 1.0;
        }
        Fit {
            segments: pieces.into_iter().map(|p| p.cubic).collect(),
            structure: FitStructure {
                breaks,
                params: self.params,
                closed: self.closed,
                smooth,
                anchor_weights: weights,
            },
        }
    }

    /// The end at a corner or chain end `j`: anchored at the sample, free
    /// inner control point, `dir` as fallback tangent.
    fn corner(&self, j: isize, dir: Point) -> End {
        End {
            idx: j,
            pos: self.raw(j),
            dir,
            free: true,
            weight: 0.0,
        }
    }

    /// The end at a G1 join at sample `j` with forward tangent `dir`,
    /// anchored between the sample and the smoothed sample, at most half
    /// the tolerance from the sample (so that sample is always within
    /// tolerance of the curve, which passes through the anchor).
    fn join(&self, j: isize, dir: Point) -> End {
        let r = self.residual(j);
        let half = 0.5 * self.tolerance;
        let weight = if r <= half {
            1.0
        } else if r.is_finite() {
            half / r
        } else {
            0.0
        };
        End {
            idx: j,
            pos: anchor_point(self.raw(j), self.sm(j), weight),
            dir,
            free: false,
            weight,
        }
    }

    /// Step 1: samples (original indices, ascending) where the chain turns
    /// by more than the corner angle over ±[`CORNER_SPAN`], local maxima
    /// of that angle only. The ends of an open chain are never corners.
    fn find_corners(&self) -> Vec<isize> {
        let n = self.n;
        if !(self.corner_angle < std::f32::consts::PI) {
            return Vec::new();
        }
        let limits = if self.closed { (-n, 2 * n) } else { (0, n - 1) };
        // (angle, back neighbour, forward neighbour) per sample.
        let turns: Vec<Option<(f32, isize, isize)>> = (0..n)
            .map(|i| {
                let b = self.span_neighbour(i, -1, limits)?;
                let f = self.span_neighbour(i, 1, limits)?;
                let p = self.raw(i);
                let din = sub(p, self.raw(b));
                let dout = sub(self.raw(f), p);
                Some((cross(din, dout).atan2(dot(din, dout)).abs(), b, f))
            })
            .collect();
        let angle = |j: isize| turns[self.wrap(j)].map_or(0.0, |t| t.0);
        (0..n)
            .filter(|&i| {
                let Some((a, b, f)) = turns[i as usize] else {
                    return false;
                };
                // Ties go to the earliest sample of a plateau.
                a > self.corner_angle
                    && (b + 1..i).all(|j| a > angle(j))
                    && (i + 1..f).all(|j| a >= angle(j))
            })
            .collect()
    }

    /// The first sample walking from `i` in direction `dir` that is at least
    /// [`CORNER_SPAN`] away from it in a straight line; failing that, the
    /// farthest one visited if at least half that far.
    fn span_neighbour(&self, i: isize, dir: isize, (lo, hi): (isize, isize)) -> Option<isize> {
        let p = self.raw(i);
        let mut far: Option<(f32, isize)> = None;
        for s in 1..=self.reach(i, dir, lo, hi) {
            let j = i + dir * s;
            let d2 = dist2(self.raw(j), p);
            if d2 >= CORNER_SPAN * CORNER_SPAN {
                return Some(j);
            }
            if far.is_none_or(|(fd2, _)| d2 > fd2) {
                far = Some((d2, j));
            }
        }
        let half = 0.5 * CORNER_SPAN;
        far.filter(|&(d2, _)| d2 >= half * half).map(|(_, j)| j)
    }

    /// How far sample `j` lies from the smoothed chain (px): large on
    /// staircase outliers and noisy samples.
    fn residual(&self, j: isize) -> f32 {
        distance(self.raw(j), self.sm(j))
    }

    /// The seam of a cornerless loop: the sample nearest the smoothed loop
    /// (the first of those within the split margin).
    fn quietest_sample(&self) -> isize {
        let mut best = 0;
        for j in 1..self.n {
            if self.residual(j) < self.residual(best) - SPLIT_MARGIN {
                best = j;
            }
        }
        best
    }

    /// Unit direction from sample `a` to sample `b`, or +x if they coincide.
    fn chord_dir(&self, a: isize, b: isize) -> Point {
        normalize(sub(self.raw(b), self.raw(a))).unwrap_or([1.0, 0.0])
    }

    /// Step 3: the unit forward tangent at sample `j` — the linear term of
    /// the least-squares quadratic `a·s + b·s²` (s = signed chord length
    /// along the smoothed samples) through the smoothed samples within the
    /// tangent span, looking back and/or forward but never past the limits.
    /// `None` when no neighbour is usable.
    fn tangent(&self, j: isize, (lo, hi): (isize, isize), back: bool, fwd: bool) -> Option<Point> {
        let span = if back && fwd {
            TANGENT_SPAN
        } else {
            END_TANGENT_SPAN
        };
        let o = self.sm(j);
        let (mut s2, mut s3, mut s4) = (0.0f64, 0.0f64, 0.0f64);
        let mut xa = [0.0f64; 2];
        let mut xb = [0.0f64; 2];
        let mut count = 0usize;
        for (dir, on) in [(-1isize, back), (1, fwd)] {
            if !on {
                continue;
            }
            let mut s = 0.0f64;
            let mut prev = o;
            for step in 1..=self.reach(j, dir, lo, hi) {
                let q = self.sm(j + dir * step);
                // The nearest neighbour is always taken, however far.
                if step > 1 && distance(q, o) > span {
                    break;
                }
                s += f64::from(distance(q, prev));
                prev = q;
                let ss = s * dir as f64;
                let d = sub(q, o);
                s2 += ss * ss;
                s3 += ss * ss * ss;
                s4 += ss * ss * ss * ss;
                for c in 0..2 {
                    xa[c] += ss * f64::from(d[c]);
                    xb[c] += ss * ss * f64::from(d[c]);
                }
                count += 1;
            }
        }
        if !(s2 > 0.0) {
            return None;
        }
        let lin = [(xa[0] / s2) as f32, (xa[1] / s2) as f32];
        let det = s2 * s4 - s3 * s3;
        if count >= 3 && det > 1e-9 * s2 * s4 {
            let a = [
                ((xa[0] * s4 - xb[0] * s3) / det) as f32,
                ((xa[1] * s4 - xb[1] * s3) / det) as f32,
            ];
            // A quadratic through few noisy samples can point backwards;
            // the plain linear fit cannot.
            if dot(a, lin) > 0.0 {
                if let Some(t) = normalize(a) {
                    return Some(t);
                }
            }
        }
        normalize(lin)
    }

    /// Steps 4–5 for the piece from `start` to `end`; split tangents are
    /// estimated within `limits`. Appends the segments to `out` in order.
    fn fit_piece(&mut self, start: End, end: End, limits: (isize, isize), out: &mut Vec<Piece>) {
        // Explicit stack, left half on top, so output is in chain order and
        // thousands of splits cannot overflow the call stack.
        let mut stack = vec![(start, end)];
        while let Some((start, end)) = stack.pop() {
            match self.fit_segment(&start, &end) {
                Ok(cubic) => out.push(Piece { start, end, cubic }),
                Err(failure) => {
                    let s = self.choose_split(failure, start.idx, end.idx);
                    let c = self
                        .tangent(s, limits, true, true)
                        .unwrap_or_else(|| self.chord_dir(s - 1, s + 1));
                    let right = self.join(s, c);
                    let left = End {
                        dir: scale(c, -1.0),
                        ..right
                    };
                    stack.push((right, end));
                    stack.push((start, left));
                }
            }
        }
    }

    /// Schneider's fit of one segment. `Ok` with the cubic (and the interior
    /// samples' parameters written to `self.params`) when every sample is
    /// within tolerance, else `Err` with the interior sample of largest
    /// error and how badly it failed.
    fn fit_segment(&mut self, start: &End, end: &End) -> Result<Cubic, Failure> {
        let (first, last) = (start.idx, end.idx);
        let m = (last - first + 1) as usize;
        // Chord-length parameterization on the smoothed samples.
        let mut u = std::mem::take(&mut self.u);
        u.clear();
        u.push(0.0);
        let mut acc = 0.0f64;
        let mut poly = 0.0f32;
        for j in first + 1..=last {
            acc += f64::from(distance(self.sm(j), self.sm(j - 1)));
            poly += distance(self.raw(j), self.raw(j - 1));
            u.push(acc as f32);
        }
        if acc > 0.0 {
            let inv = 1.0 / acc;
            for v in &mut u {
                *v = ((f64::from(*v) * inv) as f32).min(1.0);
            }
        } else {
            for (k, v) in u.iter_mut().enumerate() {
                *v = k as f32 / (m - 1) as f32;
            }
        }
        if let Some(v) = u.last_mut() {
            *v = 1.0;
        }

        let mut result = Err(Failure {
            worst: first + 1,
            hopeless: true,
        });
        let mut prev = f32::INFINITY;
        for round in 0..MAX_REPARAM {
            let cubic = self.control_points(start, end, &u, poly, round >= CONSTRAINED_ROUNDS);
            let (err, worst) = self.reparameterize(&cubic, first, &mut u);
            if err <= self.tolerance {
                for (k, &t) in u.iter().enumerate() {
                    let i = self.wrap(first + k as isize);
                    self.params[i] = t;
                }
                result = Ok(cubic);
                break;
            }
            let hopeless = !(err <= (REPARAM_FACTOR * self.tolerance).max(REPARAM_FLOOR));
            result = Err(Failure { worst, hopeless });
            // Hopelessly far, or no longer improving: split instead — but
            // give free ends their first free round regardless.
            let freeing = round + 1 == CONSTRAINED_ROUNDS && (start.free || end.free);
            if hopeless || (err > 0.99 * prev && !freeing) {
                break;
            }
            prev = err;
        }
        self.u = u;
        result
    }

    /// The inner control points for parameters `u`: least squares over the
    /// handle lengths along the join tangents (Schneider's α₁, α₂) and over
    /// the free control points at corners and chain ends. A solution is
    /// rejected when singular, when a handle is not positive along its
    /// tangent, or when it is longer than the samples' whole polyline
    /// (`poly`, which would make loops); free ends then fall back to their
    /// estimated tangents, and failing that both handles are a third of the
    /// chord (Schneider's fallback).
    fn control_points(
        &self,
        start: &End,
        end: &End,
        u: &[f32],
        poly: f32,
        allow_free: bool,
    ) -> Cubic {
        let (p0, p3) = (start.pos, end.pos);
        let chord = distance(p0, p3);
        let moments = self.moments(start, end, u);
        let attempts: &[(bool, bool)] = if allow_free && (start.free || end.free) {
            &[(start.free, end.free), (false, false)]
        } else {
            &[(false, false)]
        };
        for &free in attempts {
            if let Some(c) = self.least_squares(start, end, &moments, free, poly) {
                return c;
            }
        }
        let a = chord / 3.0;
        Cubic::new(
            p0,
            [p0[0] + a * start.dir[0], p0[1] + a * start.dir[1]],
            [p3[0] + a * end.dir[0], p3[1] + a * end.dir[1]],
            p3,
        )
    }

    /// One least-squares solve for [`Fitter::control_points`]; `free` says
    /// which ends have a free control point (two unknowns) rather than a
    /// handle length along their tangent (one unknown). `moments` are the
    /// segment's [`Moments`] for `u`.
    fn least_squares(
        &self,
        start: &End,
        end: &End,
        m: &Moments,
        (free0, free3): (bool, bool),
        poly: f32,
    ) -> Option<Cubic> {
        let (p0, p3) = (start.pos, end.pos);
        let f = |p: Point| [f64::from(p[0]), f64::from(p[1])];
        let (q0, q3) = (f(p0), f(p3));
        // Every design-matrix column is a basis polynomial (B1 or B2,
        // index 0 or 1 here) times a fixed vector: the axes for a free
        // control point, the tangent for a handle length.
        let mut cols: [(usize, [f64; 2]); 4] = [(0, [0.0; 2]); 4];
        let mut k = 0;
        for (basis, free, dir) in [(0usize, free0, start.dir), (1, free3, end.dir)] {
            if free {
                cols[k] = (basis, [1.0, 0.0]);
                cols[k + 1] = (basis, [0.0, 1.0]);
                k += 2;
            } else {
                cols[k] = (basis, f(dir));
                k += 1;
            }
        }
        // Right-hand sides Σ Bᵢ·(p − fixed part of the curve), per basis.
        let mut rhs = m.x;
        for (i, rhs) in rhs.iter_mut().enumerate() {
            for c in 0..2 {
                if !free0 {
                    rhs[c] -= m.s[i][0] * q0[c];
                }
                if !free3 {
                    rhs[c] -= m.s[i][1] * q3[c];
                }
            }
        }
        let dot2 = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
        let mut n = [[0.0f64; 4]; 4];
        let mut y = [0.0f64; 4];
        for a in 0..k {
            for b in 0..k {
                n[a][b] = m.s[cols[a].0][cols[b].0] * dot2(cols[a].1, cols[b].1);
            }
            y[a] = dot2(cols[a].1, rhs[cols[a].0]);
        }
        let x = solve(n, y, k)?;
        let max = f64::from(poly);
        let eps = 1e-6 * f64::from(distance(p0, p3).max(poly));
        // The handle vectors, checked against their tangent directions.
        let handle = |x: &[f64], free: bool, d: Point, base: [f64; 2]| {
            let d = f(d);
            let h = if free {
                [x[0] - base[0], x[1] - base[1]]
            } else {
                [x[0] * d[0], x[0] * d[1]]
            };
            let len = dot2(h, h).sqrt();
            (dot2(h, d) > eps && len <= max && len.is_finite()).then_some(h)
        };
        let h0 = handle(&x, free0, start.dir, q0)?;
        let h3 = handle(&x[if free0 { 2 } else { 1 }..], free3, end.dir, q3)?;
        Some(Cubic::new(
            p0,
            [(q0[0] + h0[0]) as f32, (q0[1] + h0[1]) as f32],
            [(q3[0] + h3[0]) as f32, (q3[1] + h3[1]) as f32],
            p3,
        ))
    }

    /// The sums every least-squares system of the segment is built from,
    /// in one pass over its interior samples.
    fn moments(&self, start: &End, end: &End, u: &[f32]) -> Moments {
        let f = |p: Point| [f64::from(p[0]), f64::from(p[1])];
        let (q0, q3) = (f(start.pos), f(end.pos));
        let mut m = Moments {
            s: [[0.0; 2]; 2],
            x: [[0.0; 2]; 2],
        };
        let interior = u.len().saturating_sub(1);
        for (i, &t) in u.iter().enumerate().take(interior).skip(1) {
            let [b0, b1, b2, b3] = bernstein(t);
            let p = f(self.raw(first_plus(start.idx, i)));
            m.s[0][0] += b1 * b1;
            m.s[0][1] += b1 * b2;
            m.s[1][1] += b2 * b2;
            for c in 0..2 {
                let r = p[c] - b0 * q0[c] - b3 * q3[c];
                m.x[0][c] += b1 * r;
                m.x[1][c] += b2 * r;
            }
        }
        m.s[1][0] = m.s[0][1];
        m
    }

    /// Newton–Raphson reparameterization of the interior samples onto
    /// `cubic` (parameters clamped to `[0, 1]`, steps kept only if they
    /// bring the curve point closer). Returns the largest remaining
    /// distance between a sample and its curve point — the two end samples
    /// included, whose distance to the curve near its anchored ends is
    /// measured without storing a parameter — and the interior sample with
    /// the largest one.
    fn reparameterize(&self, cubic: &Cubic, first: isize, u: &mut [f32]) -> (f32, isize) {
        let power = Power::new(cubic);
        let last_k = u.len().saturating_sub(1);
        let mut err = 0.0f32;
        for (k, t0) in [(0usize, 0.0f32), (last_k, 1.0)] {
            let q = sub(self.raw(first_plus(first, k)), cubic.p0);
            let (_, d2) = power.refine(q, t0, dist2(power.eval(t0), q), NEWTON_STEPS);
            err = err.max(d2.sqrt());
        }
        let mut worst = (0.0f32, first + 1);
        for (k, t) in u.iter_mut().enumerate().take(last_k).skip(1) {
            let q = sub(self.raw(first_plus(first, k)), cubic.p0);
            let d2 = dist2(power.eval(*t), q);
            let (nt, nd2) = power.refine(q, *t, d2, NEWTON_STEPS);
            *t = nt;
            // NaN (from non-finite input) counts as the worst error.
            if !(nd2 <= worst.0) {
                worst = (nd2, first_plus(first, k));
            }
        }
        let err = if worst.0.is_nan() {
            f32::NAN
        } else {
            err.max(worst.0.sqrt())
        };
        (err, worst.1)
    }

    /// Step 5: where to split `first ..= last` after `failure`: the sample
    /// within [`SPLIT_SPAN`] of the worst one (strictly inside the segment)
    /// that lies clearly nearest the smoothed chain, else the worst sample.
    /// A segment hopelessly far from fitting whose worst sample lies in its
    /// outer quarters is split in the middle instead: it needs several
    /// splits anyway, and peeling slivers off long chains one at a time
    /// would cost O(n²).
    fn choose_split(&self, failure: Failure, first: isize, last: isize) -> isize {
        let mut worst = failure.worst.clamp(first + 1, (last - 1).max(first + 1));
        let quarter = (last - first) / 4;
        if failure.hopeless
            && last - first > BALANCE_MIN
            && (worst < first + quarter || worst > last - quarter)
        {
            worst = first + (last - first) / 2;
        }
        let p = self.raw(worst);
        let mut best = worst;
        let mut best_res = self.residual(worst);
        for dir in [-1isize, 1] {
            for step in 1..=MAX_WALK as isize {
                let j = worst + dir * step;
                if j <= first || j >= last || distance(self.raw(j), p) > SPLIT_SPAN {
                    break;
                }
                let r = self.residual(j);
                if r < best_res - SPLIT_MARGIN {
                    best = j;
                    best_res = r;
                }
            }
        }
        best
    }
}

/// Unrolled index `k` samples after `first`.
fn first_plus(first: isize, k: usize) -> isize {
    // k < n ≤ isize::MAX, so the cast is exact.
    first + k as isize
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::f32::consts::PI;

    #[test]
    fn densified_samples_keep_the_vertices_and_fill_long_edges() {
        let square = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]];
        let closed = densified(&square, true);
        assert_eq!(closed.len(), 40);
        let open = densified(&square, false);
        assert_eq!(open.len(), 31);
        for (pts, closed) in [(&closed, true), (&open, false)] {
            let n = pts.len();
            let edges = if closed { n } else { n - 1 };
            for i in 0..edges {
                assert!(distance(pts[i], pts[(i + 1) % n]) <= MAX_GAP + 1e-4);
            }
            // The vertices, in order, every tenth sample.
            for (k, v) in square.iter().enumerate() {
                assert_eq!(pts[10 * k], *v);
            }
        }
        // Short edges, one point and none: as given.
        let dense = [[0.0, 0.0], [0.5, 0.5], [1.0, 0.0]];
        assert_eq!(densified(&dense, false), dense.to_vec());
        assert_eq!(densified(&[[1.0, 2.0]], true), vec![[1.0, 2.0]]);
        assert!(densified(&[], true).is_empty());
        // A non-finite vertex leaves its edges as they are.
        assert_eq!(densified(&[[0.0, 0.0], [f32::NAN, 0.0]], true).len(), 2);
    }

    /// Deterministic jitter source (SplitMix64), so tests need no RNG crate.
    struct Rng(u64);

    impl Rng {
        fn next_u64(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }
        /// Uniform in `[-1, 1)`.
        fn signed(&mut self) -> f32 {
            (self.next_u64() >> 40) as f32 / (1u64 << 23) as f32 - 1.0
        }
    }

    fn jitter(points: &[Point], amp: f32, seed: u64) -> Vec<Point> {
        let mut rng = Rng(seed);
        points
            .iter()
            .map(|p| [p[0] + amp * rng.signed(), p[1] + amp * rng.signed()])
            .collect()
    }

    /// Samples of the arc of radius `r` round (100, 100) from angle `a0`
    /// to `a1` (radians), about `step` px apart; `closed` leaves out the
    /// repeated end.
    fn arc(r: f32, a0: f32, a1: f32, step: f32, closed: bool) -> Vec<Point> {
        let count = ((a1 - a0).abs() * r / step).ceil() as usize;
        let end = if closed { count } else { count + 1 };
        (0..end)
            .map(|i| {
                let a = a0 + (a1 - a0) * i as f32 / count as f32;
                [100.0 + r * a.cos(), 100.0 + r * a.sin()]
            })
            .collect()
    }

    fn sine() -> Vec<Point> {
        (0..=400)
            .map(|i| {
                let x = i as f32 * 0.5;
                [x, 50.0 + 20.0 * (2.0 * PI * x / 100.0).sin()]
            })
            .collect()
    }

    /// Two straight legs meeting at a right angle at (50, 10); index of the
    /// corner sample.
    fn right_angle() -> (Vec<Point>, usize) {
        let mut pts: Vec<Point> = (0..=70).map(|i| [50.0 * i as f32 / 70.0, 10.0]).collect();
        let corner = pts.len() - 1;
        pts.extend((1..=70).map(|i| [50.0, 10.0 + 50.0 * i as f32 / 70.0]));
        (pts, corner)
    }

    /// A circle of radius `r` digitized into 8-connected pixel centres in
    /// order round the circle, without the redundant pixels of "L" steps
    /// (as a thinned skeleton would be).
    fn pixel_circle(r: f32) -> Vec<Point> {
        let mut px: Vec<[i32; 2]> = Vec::new();
        for i in 0..20_000 {
            let a = 2.0 * PI * i as f32 / 20_000.0;
            let p = [
                (60.0 + r * a.cos()).round() as i32,
                (60.0 + r * a.sin()).round() as i32,
            ];
            if px.last() != Some(&p) && px.first() != Some(&p) {
                px.push(p);
            }
        }
        let adjacent =
            |a: [i32; 2], b: [i32; 2]| (a[0] - b[0]).abs() <= 1 && (a[1] - b[1]).abs() <= 1;
        let mut changed = true;
        while changed {
            changed = false;
            let n = px.len();
            for i in 0..n {
                if adjacent(px[(i + n - 1) % n], px[(i + 1) % n]) {
                    px.remove(i);
                    changed = true;
                    break;
                }
            }
        }
        px.iter().map(|p| [p[0] as f32, p[1] as f32]).collect()
    }

    /// Angle (radians) between the tangent directions at the end of `a`
    /// and the start of `b`.
    fn join_angle(a: &Cubic, b: &Cubic) -> f32 {
        let da = a.derivative(1.0);
        let db = b.derivative(0.0);
        cross(da, db).atan2(dot(da, db)).abs()
    }

    /// The invariants every fit must satisfy; returns its deviation.
    fn check(points: &[Point], closed: bool, tol: f32, f: &Fit) -> f32 {
        let s = &f.structure;
        assert_eq!(s.breaks.len(), f.segments.len() + 1);
        assert_eq!(s.smooth.len(), s.breaks.len());
        assert_eq!(s.params.len(), points.len());
        assert_eq!(s.closed, closed);
        for w in f.segments.windows(2) {
            assert_eq!(w[0].p3, w[1].p0, "segments must chain");
        }
        let n = points.len();
        let anchors = s.anchors(points);
        assert_eq!(anchors.len(), s.breaks.len());
        for (k, seg) in f.segments.iter().enumerate() {
            assert_eq!(seg.p0, anchors[k]);
            assert_eq!(seg.p3, anchors[k + 1]);
        }
        for (k, &b) in s.breaks.iter().enumerate() {
            let w = s.anchor_weights[k];
            assert!((0.0..=1.0).contains(&w));
            if !s.smooth[k] {
                assert_eq!(w, 0.0, "corners and ends are anchored at their samples");
            }
            assert!(distance(anchors[k], points[b % n]) <= 0.5 * tol + 1e-4);
        }
        if closed {
            assert_eq!(f.segments.last().unwrap().p3, f.segments[0].p0);
            assert_eq!(s.smooth[0], *s.smooth.last().unwrap());
            assert_eq!(s.breaks.last().unwrap() - s.breaks[0], n);
        } else {
            assert_eq!(f.segments[0].p0, points[0]);
            assert_eq!(f.segments.last().unwrap().p3, points[n - 1]);
        }
        max_deviation(points, &f.segments)
    }

    /// Asserts G1 at every join flagged smooth: the tangents agree within
    /// 1e-3 rad, plus what f32 rounding of the control points allows for
    /// very short handles (a few ulps of the coordinates over the handle).
    fn check_g1(f: &Fit) {
        let segs = &f.segments;
        let m = segs.len();
        let allowed = |a: &Cubic, b: &Cubic| {
            let mag = a.p3[0].abs().max(a.p3[1].abs()).max(1.0);
            let h = distance(a.p2, a.p3).min(distance(b.p0, b.p1));
            1e-3 + 4.0 * f32::EPSILON * mag / h
        };
        for k in 1..m {
            if f.structure.smooth[k] {
                let a = join_angle(&segs[k - 1], &segs[k]);
                assert!(
                    a < allowed(&segs[k - 1], &segs[k]),
                    "join {k} turns {a} rad"
                );
            }
        }
        if f.structure.closed && f.structure.smooth[0] && m > 1 {
            let a = join_angle(&segs[m - 1], &segs[0]);
            assert!(a < allowed(&segs[m - 1], &segs[0]), "seam turns {a} rad");
        }
    }

    fn fit_default(points: &[Point], closed: bool) -> Fit {
        fit(points, closed, &FitParams::default())
    }

    const TOL: f32 = 0.75;

    #[test]
    fn degenerate_inputs() {
        let f = fit_default(&[], false);
        assert!(f.segments.is_empty() && f.structure.breaks.is_empty());
        assert_eq!(max_deviation(&[], &f.segments), 0.0);
        assert_eq!(refit(&[], &f.structure), Vec::<Cubic>::new());

        for closed in [false, true] {
            let f = fit_default(&[[3.0, 4.0]], closed);
            assert_eq!(f.segments, vec![Cubic::point([3.0, 4.0])]);
            assert_eq!(
                refit(&[[5.0, 6.0]], &f.structure),
                vec![Cubic::point([5.0, 6.0])]
            );
        }

        let f = fit_default(&[[0.0, 0.0], [3.0, 0.0]], false);
        assert_eq!(f.segments, vec![Cubic::line([0.0, 0.0], [3.0, 0.0])]);
        assert_eq!(
            refit(&[[0.0, 0.0], [6.0, 0.0]], &f.structure),
            vec![Cubic::line([0.0, 0.0], [6.0, 0.0])]
        );
        let pts = [[0.0, 0.0], [3.0, 0.0]];
        let f = fit_default(&pts, true);
        assert_eq!(check(&pts, true, TOL, &f), 0.0);

        // Duplicates everywhere, and all points equal.
        for closed in [false, true] {
            let same = vec![[7.0, 7.0]; 50];
            let f = fit_default(&same, closed);
            assert_eq!(check(&same, closed, TOL, &f), 0.0);
            let mut dup = Vec::new();
            for p in arc(20.0, 0.0, 3.0, 0.7, false) {
                dup.extend([p, p, p]);
            }
            let f = fit_default(&dup, closed);
            assert!(check(&dup, closed, TOL, &f) <= TOL);
            assert!(f.segments.iter().all(|c| c
                .p0
                .iter()
                .chain(&c.p1)
                .chain(&c.p2)
                .all(|v| v.is_finite())));
        }

        // A line walked back and forth (a 180° turn) and collinear loops.
        let mut back: Vec<Point> = (0..=40).map(|i| [i as f32 * 0.5, 0.0]).collect();
        back.extend((0..40).rev().map(|i| [i as f32 * 0.5, 0.0]));
        for closed in [false, true] {
            let f = fit_default(&back, closed);
            assert!(check(&back, closed, TOL, &f) <= TOL);
        }
    }

    #[test]
    fn odd_parameters_do_not_panic() {
        let pts = arc(30.0, 0.0, 4.0, 0.7, false);
        for (tolerance, corner_angle) in [
            (0.0, 60.0),
            (-1.0, 0.0),
            (f32::NAN, f32::NAN),
            (f32::INFINITY, 180.0),
            (1e-9, -5.0),
        ] {
            let f = fit(
                &pts,
                false,
                &FitParams {
                    tolerance,
                    corner_angle,
                },
            );
            let d = check(&pts, false, tolerance.max(MIN_TOLERANCE), &f);
            if tolerance.is_finite() && tolerance <= 1e-6 || tolerance.is_nan() {
                assert!(d <= MIN_TOLERANCE + 1e-4, "interpolating fit deviates {d}");
            }
        }
    }

    #[test]
    fn circle_noise_free() {
        let pts = arc(50.0, 0.0, 2.0 * PI, 0.7, true);
        let f = fit_default(&pts, true);
        let d = check(&pts, true, TOL, &f);
        assert!(d <= TOL, "deviation {d}");
        assert!(f.segments.len() <= 8, "{} segments", f.segments.len());
        assert!(
            f.structure.smooth.iter().all(|&s| s),
            "a circle has no corners"
        );
        check_g1(&f);
    }

    #[test]
    fn quarter_circle_is_one_tight_cubic() {
        let pts = arc(50.0, 0.0, PI / 2.0, 0.7, false);
        let f = fit(
            &pts,
            false,
            &FitParams {
                tolerance: 0.03,
                ..FitParams::default()
            },
        );
        let d = check(&pts, false, TOL, &f);
        assert!(d <= 0.03, "deviation {d}");
        assert_eq!(f.segments.len(), 1);
    }

    #[test]
    fn open_arc_sine_and_line() {
        let arc270 = arc(40.0, 0.3, 0.3 + 1.5 * PI, 0.7, false);
        let f = fit_default(&arc270, false);
        assert!(check(&arc270, false, TOL, &f) <= TOL);
        assert!(f.segments.len() <= 5, "{} segments", f.segments.len());
        assert!(f.structure.smooth[1..f.segments.len()].iter().all(|&s| s));
        check_g1(&f);

        let s = sine();
        let f = fit_default(&s, false);
        assert!(check(&s, false, TOL, &f) <= TOL);
        assert!(f.segments.len() <= 12, "{} segments", f.segments.len());
        assert!(f.structure.smooth[1..f.segments.len()].iter().all(|&s| s));
        check_g1(&f);

        let line: Vec<Point> = (0..=200)
            .map(|i| [10.0 + 0.6 * i as f32, 20.0 + 0.3 * i as f32])
            .collect();
        let f = fit_default(&line, false);
        assert!(check(&line, false, TOL, &f) <= 1e-3);
        assert_eq!(f.segments.len(), 1);
    }

    #[test]
    fn right_angle_is_a_corner() {
        let (pts, corner) = right_angle();
        let f = fit_default(&pts, false);
        assert!(check(&pts, false, TOL, &f) <= 1e-3);
        let k = f
            .structure
            .breaks
            .iter()
            .position(|&b| b == corner)
            .expect("corner must be a break");
        assert!(!f.structure.smooth[k]);
        let a = join_angle(&f.segments[k - 1], &f.segments[k]);
        assert!((a - PI / 2.0).abs() < 0.02, "tangents differ by {a} rad");
        assert_eq!(f.segments.len(), 2);
    }

    #[test]
    fn closed_square_keeps_its_corners() {
        let mut pts = Vec::new();
        for side in 0..4 {
            for i in 0..50 {
                let s = i as f32 * 0.6;
                pts.push(match side {
                    0 => [s, 0.0],
                    1 => [30.0, s],
                    2 => [30.0 - s, 30.0],
                    _ => [0.0, 30.0 - s],
                });
            }
        }
        let f = fit_default(&pts, true);
        assert!(check(&pts, true, TOL, &f) <= 1e-3);
        assert_eq!(f.segments.len(), 4);
        assert!(f.structure.smooth.iter().all(|&s| !s));
    }

    #[test]
    fn pixel_staircase_circle() {
        let pts = pixel_circle(30.0);
        assert!(pts.len() > 150);
        let f = fit_default(&pts, true);
        let d = check(&pts, true, TOL, &f);
        assert!(d <= TOL, "deviation {d}");
        assert!(
            f.structure.smooth.iter().all(|&s| s),
            "staircase steps are not corners"
        );
        assert!(f.segments.len() <= 10, "{} segments", f.segments.len());
        check_g1(&f);
        // Open, at sub-pixel spacing as the tracker delivers it.
        let half: Vec<Point> = pts[..pts.len() / 2]
            .iter()
            .map(|p| [p[0] * 0.6, p[1] * 0.6])
            .collect();
        let f = fit_default(&half, false);
        assert!(check(&half, false, TOL, &f) <= TOL);
        assert!(f.structure.smooth[1..f.segments.len()].iter().all(|&s| s));
    }

    /// ±0.5 px uniform jitter on both coordinates (up to 0.71 px across the
    /// stroke). At the default tolerance every jittered sample is still
    /// within it — guaranteed — but the noise nearly fills the tolerance
    /// band, so segments multiply. Fitted at tolerance + jitter, the count
    /// stays within 3× the noise-free fit's and the curve within tolerance
    /// + jitter of both the samples and the clean curve.
    #[test]
    fn jittered_inputs() {
        let (corner_pts, _) = right_angle();
        // (name, samples, the curve they sample, closed)
        let ideal_pixel_circle: Vec<Point> = arc(30.0, 0.0, 2.0 * PI, 0.2, true)
            .iter()
            .map(|p| [p[0] - 40.0, p[1] - 40.0])
            .collect();
        let cases: Vec<(&str, Vec<Point>, Vec<Point>, bool)> = vec![
            ("circle", arc(50.0, 0.0, 2.0 * PI, 0.7, true), vec![], true),
            (
                "arc",
                arc(40.0, 0.3, 0.3 + 1.5 * PI, 0.7, false),
                vec![],
                false,
            ),
            ("sine", sine(), vec![], false),
            ("corner", corner_pts, vec![], false),
            ("staircase", pixel_circle(30.0), ideal_pixel_circle, true),
        ];
        let noisy_params = FitParams {
            tolerance: TOL + 0.5,
            ..FitParams::default()
        };
        for (name, clean, ideal, closed) in cases {
            let base = fit_default(&clean, closed).segments.len();
            let ideal = if ideal.is_empty() {
                clean.clone()
            } else {
                ideal
            };
            for seed in 1..=4u64 {
                let noisy = jitter(&clean, 0.5, seed);
                let f = fit_default(&noisy, closed);
                let d = check(&noisy, closed, TOL, &f);
                assert!(d <= TOL, "{name}/{seed}: deviation {d} from the samples");
                let dc = max_deviation(&ideal, &f.segments);
                assert!(
                    dc <= TOL + 0.5,
                    "{name}/{seed}: deviation {dc} from the clean curve"
                );
                check_g1(&f);
                let tight = f.segments.len();

                let f = fit(&noisy, closed, &noisy_params);
                let d = check(&noisy, closed, TOL + 0.5, &f);
                assert!(
                    d <= TOL + 0.5,
                    "{name}/{seed}: deviation {d} from the samples"
                );
                let dc = max_deviation(&ideal, &f.segments);
                assert!(
                    dc <= TOL + 0.5,
                    "{name}/{seed}: deviation {dc} from the clean curve"
                );
                check_g1(&f);
                assert!(
                    f.segments.len() <= 3 * base,
                    "{name}/{seed}: {} segments vs {base}",
                    f.segments.len()
                );
                assert!(
                    tight <= 8 * base,
                    "{name}/{seed}: {tight} segments vs {base}"
                );
            }
        }
    }

    #[test]
    fn refit_reproduces_the_fit() {
        let (corner_pts, _) = right_angle();
        let cases: Vec<(Vec<Point>, bool)> = vec![
            (arc(50.0, 0.0, 2.0 * PI, 0.7, true), true),
            (sine(), false),
            (corner_pts.clone(), false),
            (jitter(&sine(), 0.5, 9), false),
            (pixel_circle(30.0), true),
        ];
        for (pts, closed) in cases {
            let f = fit_default(&pts, closed);
            let r = refit(&pts, &f.structure);
            assert_eq!(r.len(), f.segments.len());
            let d = max_deviation(&pts, &r);
            assert!(d <= 2.0 * TOL, "refit deviation {d}");
        }
        // Moving the samples rigidly moves the refit with them.
        let pts = sine();
        let f = fit_default(&pts, false);
        let moved: Vec<Point> = pts.iter().map(|p| [p[0] + 5.0, p[1] - 3.0]).collect();
        let r = refit(&moved, &f.structure);
        let r0 = refit(&pts, &f.structure);
        for (a, b) in r.iter().zip(&r0) {
            for (p, q) in [(a.p1, b.p1), (a.p2, b.p2)] {
                assert!(distance(p, [q[0] + 5.0, q[1] - 3.0]) < 1e-3);
            }
        }
    }

    #[test]
    fn refit_is_linear() {
        for (seed, closed) in [(1u64, false), (2, true), (3, false)] {
            let mut rng = Rng(seed);
            let len = 300;
            let a: Vec<Point> = (0..len)
                .map(|_| [100.0 + 100.0 * rng.signed(), 100.0 + 100.0 * rng.signed()])
                .collect();
            let b: Vec<Point> = (0..len)
                .map(|_| [100.0 + 100.0 * rng.signed(), 100.0 + 100.0 * rng.signed()])
                .collect();
            // A structure with plenty of segments, from a smooth stroke.
            let shape = if closed {
                arc(60.0, 0.0, 2.0 * PI, 60.0 * 2.0 * PI / len as f32, true)
            } else {
                jitter(&sine()[..len], 0.5, seed)
            };
            let structure = fit_default(&shape, closed).structure;
            let ra = refit(&a, &structure);
            let rb = refit(&b, &structure);
            for s in [0.25f32, 0.5] {
                let mix: Vec<Point> = a
                    .iter()
                    .zip(&b)
                    .map(|(p, q)| [p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])])
                    .collect();
                let rm = refit(&mix, &structure);
                assert_eq!(rm.len(), ra.len());
                for ((m, x), y) in rm.iter().zip(&ra).zip(&rb) {
                    let l = x.lerp(y, s);
                    for (p, q) in [(m.p0, l.p0), (m.p1, l.p1), (m.p2, l.p2), (m.p3, l.p3)] {
                        assert!(distance(p, q) <= 1e-3, "{p:?} vs {q:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn refit_rejects_mismatches() {
        let pts = sine();
        let f = fit_default(&pts, false);
        assert!(refit(&pts[1..], &f.structure).is_empty());
        let mut bad = f.structure.clone();
        bad.breaks.reverse();
        assert!(refit(&pts, &bad).is_empty());
        let mut bad = f.structure.clone();
        *bad.breaks.last_mut().unwrap() = pts.len();
        assert!(refit(&pts, &bad).is_empty());
        let mut bad = f.structure.clone();
        bad.closed = true;
        assert!(refit(&pts, &bad).is_empty());
        // Odd parameters are still solved without panicking.
        let mut odd = f.structure.clone();
        odd.params.iter_mut().for_each(|t| *t = 0.5);
        assert_eq!(refit(&pts, &odd).len(), f.segments.len());
        assert_eq!(max_deviation(&pts, &[]), f32::INFINITY);
    }

    #[test]
    fn long_chains_fit() {
        // Many loops of a spiral: thousands of samples, one call.
        let pts: Vec<Point> = (0..20_000)
            .map(|i| {
                let a = i as f32 * 0.01;
                let r = 20.0 + 0.5 * a;
                [500.0 + r * a.cos(), 500.0 + r * a.sin()]
            })
            .collect();
        let f = fit_default(&pts, false);
        assert!(check(&pts, false, TOL, &f) <= TOL);
        check_g1(&f);
    }

    /// Random walks with steps of at most 1 px, inside 0..200.
    fn walk() -> impl Strategy<Value = Vec<Point>> {
        (
            0.0f32..200.0,
            0.0f32..200.0,
            prop::collection::vec((0.0f32..1.0, -PI..PI), 1..200),
        )
            .prop_map(|(x, y, steps)| {
                let mut p = [x, y];
                let mut out = vec![p];
                for (len, dir) in steps {
                    p = [
                        (p[0] + len * dir.cos()).clamp(0.0, 200.0),
                        (p[1] + len * dir.sin()).clamp(0.0, 200.0),
                    ];
                    out.push(p);
                }
                out
            })
    }

    proptest! {
        // No seed file: a failure prints its minimal input, and test runs
        // should not write into the source tree.
        #![proptest_config(ProptestConfig {
            cases: 256,
            failure_persistence: None,
            ..ProptestConfig::default()
        })]

        #[test]
        fn random_walks_fit_within_tolerance(pts in walk(), closed in any::<bool>()) {
            let f = fit_default(&pts, closed);
            let d = check(&pts, closed, TOL, &f);
            prop_assert!(d <= TOL + 1e-4, "deviation {}", d);
            check_g1(&f);
            let r = refit(&pts, &f.structure);
            prop_assert_eq!(r.len(), f.segments.len());
        }

        #[test]
        fn arbitrary_polylines_never_panic(
            pts in prop::collection::vec((0.0f32..200.0, 0.0f32..200.0), 0..200),
            closed in any::<bool>(),
        ) {
            let pts: Vec<Point> = pts.into_iter().map(|(x, y)| [x, y]).collect();
            let f = fit_default(&pts, closed);
            if !pts.is_empty() {
                let d = check(&pts, closed, TOL, &f);
                prop_assert!(d <= TOL + 1e-4, "deviation {}", d);
            }
            prop_assert_eq!(refit(&pts, &f.structure).len(), f.segments.len());
        }
    }
}
