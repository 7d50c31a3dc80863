//! Control-point-free morphs between two line drawings by the feature
//! transform.
//!
//! The method of "NPAR by Example: line drawing facial animation from
//! photographs" (the paper this crate follows): every ink pixel `a` of
//! drawing A travels in a straight line to its nearest ink pixel `f(a)` of
//! B, and every ink pixel `b` of B arrives from its nearest ink pixel `g(b)`
//! of A, where "nearest" is the exact feature transform
//! ([`crate::raster::dt`]) under a chosen [`Metric`]. The correspondence set
//! is
//!
//! `L = {(a, f(a)) | a ∈ A} ∪ {(g(b), b) | b ∈ B}`, so `|L| = |A| + |B|`,
//!
//! and frame `i` of `k` is `S_i = {u + (i/k)(v − u) : (u, v) ∈ L}`. (The
//! paper prints `u − v`, a sign slip: with it `S_k` would not be B.) Taking
//! both directions is what makes the ends exact: the `u`s are all of A (each
//! `g(b)` is itself in A) and the `v`s all of B, so `S_0 = A` and `S_k = B`
//! as pixel sets, and every ink pixel of both drawings takes part in every
//! frame.
//!
//! Coordinates: pixel `(x, y)` is the point `(x, y)` of the integer grid, so
//! rounding a point maps a pixel back to itself.
//!
//! Written by hand, not with a crate, because this is the heart of the
//! method and its details are the result: which pixel pairs with which
//! (deterministic ties from the feature transform), the exact end frames,
//! and the order of the pairs in the JSON export.
//!
//! Cost: [`correspondences`] is two feature transforms, O(pixels); each
//! frame is O(|L|) for the points plus O(pixels) to clear its canvas, with
//! no allocation per point (the `_into` variants reuse the canvas).

use crate::raster::dt::{feature_transform_metric, DtError, FeatureTransform, Metric};
use crate::raster::{Bitmap, GrayF};

/// The straight-line correspondences `L` between the ink of two drawings of
/// the same size.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Correspondences {
    /// Width of both drawings, pixels.
    pub width: u32,
    /// Height of both drawings, pixels.
    pub height: u32,
    /// The metric "nearest" was measured in.
    pub metric: Metric,
    /// Number of pairs `(a, f(a))` that start at an ink pixel of A; they come
    /// first in [`pairs`](Self::pairs), in row-major order of `a`.
    pub from_a: usize,
    /// Number of pairs `(g(b), b)` that end at an ink pixel of B; they follow,
    /// in row-major order of `b`.
    pub from_b: usize,
    /// `[ux, uy, vx, vy]`: a pixel `u` of A travels to a pixel `v` of B.
    pub pairs: Vec<[u32; 4]>,
}

/// Why a morph could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum MorphError {
    /// The two drawings differ in size.
    #[error(
        "the two drawings differ in size: A is {a_width}×{a_height} pixels, \
         B is {b_width}×{b_height}; render both at the same size before morphing"
    )]
    SizeMismatch {
        /// Width of A, pixels.
        a_width: usize,
        /// Height of A, pixels.
        a_height: usize,
        /// Width of B, pixels.
        b_width: usize,
        /// Height of B, pixels.
        b_height: usize,
    },
    /// Drawing A has no ink, so nothing can travel from it.
    #[error(
        "drawing A has no ink pixel, so there is nothing to morph from; \
         check that the first portrait produced any lines"
    )]
    NoInkA,
    /// Drawing B has no ink, so nothing can travel to it.
    #[error(
        "drawing B has no ink pixel, so there is nothing to morph to; \
         check that the second portrait produced any lines"
    )]
    NoInkB,
    /// Zero steps were asked for: `i/k` is undefined.
    #[error("the morph needs at least one step from A to B (k = 0); ask for k ≥ 1")]
    NoSteps,
    /// A frame index past the last frame.
    #[error("frame {i} does not exist: the frames of a {k}-step morph are 0..={k}")]
    FrameOutOfRange {
        /// The frame asked for.
        i: usize,
        /// The number of steps.
        k: usize,
    },
    /// The drawings are too large for the feature transform.
    #[error(
        "the drawings are too large to morph ({width}×{height} pixels); \
         each side must be below 32768 pixels"
    )]
    TooLarge {
        /// Width, pixels.
        width: usize,
        /// Height, pixels.
        height: usize,
    },
}

/// Computes the correspondences `L` from A to B under `metric`: for each ink
/// pixel of A its nearest ink pixel of B, then for each ink pixel of B its
/// nearest ink pixel of A (both in row-major order).
///
/// Errors: the sizes differ ([`MorphError::SizeMismatch`], checked first), A
/// or B has no ink ([`MorphError::NoInkA`], [`MorphError::NoInkB`]), or a
/// side is 32768 pixels or more ([`MorphError::TooLarge`]).
///
/// Cost: two feature transforms, O(pixels) time; the result holds 16 bytes
/// per ink pixel of A and of B. Deterministic.
pub fn correspondences(
    a: &Bitmap,
    b: &Bitmap,
    metric: Metric,
) -> Result<Correspondences, MorphError> {
    let (w, h) = (a.width(), a.height());
    if (w, h) != (b.width(), b.height()) {
        return Err(MorphError::SizeMismatch {
            a_width: w,
            a_height: h,
            b_width: b.width(),
            b_height: b.height(),
        });
    }
    let ink_a = a.as_slice();
    let ink_b = b.as_slice();
    if !ink_a.iter().any(|&p| p) {
        return Err(MorphError::NoInkA);
    }
    if !ink_b.iter().any(|&p| p) {
        return Err(MorphError::NoInkB);
    }
    let too_large = |_: DtError| MorphError::TooLarge {
        width: w,
        height: h,
    };
    // The transform checks this too; checking first avoids allocating the
    // pairs of an image it will refuse.
    if w >= 1 << 15 || h >= 1 << 15 {
        return Err(too_large(DtError::TooLarge(w.saturating_mul(h))));
    }
    let n_a = ink_a.iter().filter(|&&p| p).count();
    let n_b = ink_b.iter().filter(|&&p| p).count();
    // A's pixels look up B's feature transform, and B's pixels A's: the two
    // are independent and each transform is one thread's work, so they run
    // side by side. A's pairs are made where all of them will be.
    let (from_a, from_b) = rayon::join(
        || {
            let ft = feature_transform_metric(b, metric)?;
            let mut pairs = Vec::with_capacity(n_a + n_b);
            push_pairs(&mut pairs, a, &ft, true);
            Ok(pairs)
        },
        || {
            let ft = feature_transform_metric(a, metric)?;
            let mut pairs = Vec::with_capacity(n_b);
            push_pairs(&mut pairs, b, &ft, false);
            Ok(pairs)
        },
    );
    let mut pairs = from_a.map_err(too_large)?;
    pairs.extend(from_b.map_err(too_large)?);
    Ok(Correspondences {
        width: w as u32,
        height: h as u32,
        metric,
        from_a: n_a,
        from_b: n_b,
        pairs,
    })
}

/// Appends one pair per ink pixel of `ink` (row-major) with its nearest
/// foreground pixel in `other`: `[ink, other]` when `ink_first`, else
/// `[other, ink]`. Sides are below 2¹⁵ (the transform checked), so
/// coordinates fit in u32; the one division per pair is in u32, which is
/// several times faster than in usize.
fn push_pairs(pairs: &mut Vec<[u32; 4]>, ink: &Bitmap, other: &FeatureTransform, ink_first: bool) {
    let w = ink.width();
    if w == 0 {
        return;
    }
    let w32 = w as u32;
    for (y, row) in ink.as_slice().chunks_exact(w).enumerate() {
        for (x, _) in row.iter().enumerate().filter(|(_, &p)| p) {
            let j = other.nearest_index(y * w + x) as u32;
            let (px, py, qx, qy) = (x as u32, y as u32, j % w32, j / w32);
            pairs.push(if ink_first {
                [px, py, qx, qy]
            } else {
                [qx, qy, px, py]
            });
        }
    }
}

impl Correspondences {
    /// Compact JSON:
    /// `{"width":W,"height":H,"metric":"l2","from_a":N,"from_b":M,"pairs":[[ux,uy,vx,vy],...]}`
    /// with the pairs in the order of [`pairs`](Self::pairs) (the first
    /// `from_a` start at A's ink pixels, the rest end at B's). Cost: O(|L|),
    /// about 20 bytes per pair.
    pub fn to_json(&self) -> String {
        use std::fmt::Write;
        let mut s = String::with_capacity(96 + self.pairs.len() * 22);
        // Writing to a String cannot fail, so the results are ignored.
        let _ = write!(
            s,
            "{{\"width\":{},\"height\":{},\"metric\":\"{}\",\"from_a\":{},\"from_b\":{},\"pairs\":[",
            self.width,
            self.height,
            self.metric.name(),
            self.from_a,
            self.from_b
        );
        for (n, [ux, uy, vx, vy]) in self.pairs.iter().enumerate() {
            if n > 0 {
                s.push(',');
            }
            let _ = write!(s, "[{ux},{uy},{vx},{vy}]");
        }
        s.push_str("]}");
        s
    }

    /// Number of correspondences, `|A| + |B|`.
    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    /// Whether there are no correspondences (never, for a result of
    /// [`correspondences`]).
    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }
}

/// The morph parameter `t = i / k` of frame `i` of a `k`-step morph, checked:
/// [`MorphError::NoSteps`] when `k == 0`, [`MorphError::FrameOutOfRange`]
/// when `i > k`. `t` is exactly 0 at `i = 0` and exactly 1 at `i = k`.
pub fn frame_t(i: usize, k: usize) -> Result<f32, MorphError> {
    if k == 0 {
        return Err(MorphError::NoSteps);
    }
    if i > k {
        return Err(MorphError::FrameOutOfRange { i, k });
    }
    Ok(lenient_t(i, k))
}

/// `i / k` without errors, for the infallible frame functions: `i` past `k`
/// is the last frame, and `k == 0` (no steps) is frame 0.
fn lenient_t(i: usize, k: usize) -> f32 {
    if k == 0 {
        0.0
    } else {
        // In f64 so that huge i and k keep their ratio; exact at the ends.
        (i.min(k) as f64 / k as f64) as f32
    }
}

/// The points of frame `i` of `k`, `u + (i/k)(v − u)` for each pair, in pair
/// order (pixel coordinates, `x` right, `y` down). Infallible: `i > k` gives
/// the last frame and `k == 0` the first; use [`frame_t`] to have those
/// reported as errors. Cost: O(1) per point, no allocation.
pub fn frame_points(
    c: &Correspondences,
    i: usize,
    k: usize,
) -> impl Iterator<Item = [f32; 2]> + '_ {
    frame_points_at(c, lenient_t(i, k))
}

/// The points of the morph at parameter `t` (0 = A, 1 = B), clamped to
/// `0..=1`; NaN counts as 0. At `t = 0` and `t = 1` the points are exactly
/// the integer pixels `u` and `v`. Cost: O(1) per point, no allocation.
pub fn frame_points_at(c: &Correspondences, t: f32) -> impl Iterator<Item = [f32; 2]> + '_ {
    let t = clamped(t);
    c.pairs.iter().map(move |pair| lerp_pair(pair, t))
}

/// `t` clamped to `0..=1`, NaN read as 0.
fn clamped(t: f32) -> f32 {
    if t.is_nan() {
        0.0
    } else {
        t.clamp(0.0, 1.0)
    }
}

/// The point of a pair `[ux, uy, vx, vy]` at `t` (in `0..=1`).
#[inline(always)]
fn lerp_pair(&[ux, uy, vx, vy]: &[u32; 4], t: f32) -> [f32; 2] {
    let lerp = |u: u32, v: u32| {
        let (u, v) = (u as f32, v as f32);
        // `u + t (v − u)`: exactly u at t = 0 and exactly v at t = 1
        // (integers below 2²⁴ are exact in f32).
        u + t * (v - u)
    };
    [lerp(ux, vx), lerp(uy, vy)]
}

/// Frame `i` of `k` as a bi-level image: each point rounded to the nearest
/// pixel (halves away from zero) and inked. Frame 0 is exactly A and frame
/// `k` exactly B. Infallible like [`frame_points`]. Cost: O(|L| + pixels).
pub fn frame_bilevel(c: &Correspondences, i: usize, k: usize) -> Bitmap {
    let mut out = Bitmap::new(c.width as usize, c.height as usize);
    frame_bilevel_into(c, lenient_t(i, k), &mut out);
    out
}

/// Draws the morph at parameter `t` (as in [`frame_points_at`]) into `out`,
/// reusing its buffer: `out` is cleared first, and replaced by a new bitmap
/// when its size is not the correspondences' size. Points outside the image
/// (possible only in hand-built correspondences) are skipped.
/// Cost: O(|L| + pixels), no allocation when `out` has the right size.
pub fn frame_bilevel_into(c: &Correspondences, t: f32, out: &mut Bitmap) {
    let (w, h) = (c.width as usize, c.height as usize);
    if (out.width(), out.height()) != (w, h) {
        *out = Bitmap::new(w, h);
    } else {
        out.as_mut_slice().fill(false);
    }
    let bits = out.as_mut_slice();
    for [x, y] in frame_points_at(c, t) {
        let (x, y) = (x.round(), y.round());
        if x >= 0.0 && y >= 0.0 && (x as usize) < w && (y as usize) < h {
            bits[y as usize * w + x as usize] = true;
        }
    }
}

/// Frame `i` of `k` as ink coverage (0 = paper, 1 = full ink): each point is
/// splatted bilinearly onto its four surrounding pixels ([`splat_grey`]),
/// coverage adds up and saturates at 1. A point on a pixel gives that pixel
/// exactly 1, so frame 0 is exactly A's indicator and frame `k` exactly B's.
/// Infallible like [`frame_points`]. Cost: O(|L| + pixels), and a scratch of
/// two bytes per pixel (an animation splats into its own, reused).
pub fn frame_grey(c: &Correspondences, i: usize, k: usize) -> GrayF {
    let (w, h) = (c.width as usize, c.height as usize);
    let mut acc = vec![0u16; w * h];
    splat_grey(c, lenient_t(i, k), &mut acc);
    let mut out = GrayF::new(w, h);
    for (v, &a) in out.as_mut_slice().iter_mut().zip(&acc) {
        *v = (a as f32 / GREY_ONE as f32).min(1.0);
    }
    out
}

/// One point's ink in the fixed-point coverage of [`splat_grey`]: a pixel
/// at or above it is full ink.
pub const GREY_ONE: u16 = 256;

/// Adds the morph at parameter `t` (as in [`frame_points_at`]) to `acc`,
/// the coverage of a `width × height` frame in row-major order, in units of
/// 1/[`GREY_ONE`]: each point's ink is split bilinearly onto its four
/// surrounding pixels, by weights in 1/16 of a pixel on each axis that sum
/// to exactly [`GREY_ONE`], so a point on a pixel gives that pixel exactly
/// one ink and frame 0 is exactly A's indicator. Additions saturate, which
/// for weights that are never negative is the same in any order. Weight
/// that falls outside the image is dropped; an `acc` of another size is
/// left as it is. Two bytes a pixel, half the memory of a float frame,
/// which is what the scatter's cache misses cost. Cost: O(|L|).
pub fn splat_grey(c: &Correspondences, t: f32, acc: &mut [u16]) {
    let (w, h) = (c.width as usize, c.height as usize);
    if acc.len() != w * h {
        return;
    }
    // The points' positions in sixteenths of a pixel, a batch at a time:
    // that loop vectorises, and the scatter after it is left on its own.
    const BATCH: usize = 64;
    let (mut xs, mut ys) = ([0i32; BATCH], [0i32; BATCH]);
    let t = clamped(t);
    for batch in c.pairs.chunks(BATCH) {
        for (pair, (x, y)) in batch.iter().zip(xs.iter_mut().zip(&mut ys)) {
            let [px, py] = lerp_pair(pair, t);
            (*x, *y) = (sixteenths(px), sixteenths(py));
        }
        for (&x, &y) in xs.iter().zip(&ys).take(batch.len()) {
            splat_point(acc, w, h, x, y);
        }
    }
}

/// The farthest a point may lie from the origin, pixels, to be rounded to
/// sixteenths exactly by [`sixteenths`]; points farther, possible only in
/// hand-built correspondences, are dropped.
const SPLAT_REACH: f32 = 524_288.0;

/// `v` in sixteenths of a pixel, rounded: `⌊16 v + ½⌋`, which for `v` in
/// `0..`[`SPLAT_REACH`] is exact in `f32` and so is the same as
/// `16 ⌊v⌋ + ⌊16 (v − ⌊v⌋) + ½⌋`, the whole pixel and its rounded fraction
/// (a fraction that rounds to 16 is the next pixel's 0, which weighs the
/// same cells alike). Anything else is a position left of every image.
#[inline(always)]
fn sixteenths(v: f32) -> i32 {
    if (0.0..SPLAT_REACH).contains(&v) {
        (v * 16.0 + 0.5) as i32
    } else {
        i32::MIN
    }
}

/// Adds one point's ink at `(x, y)` sixteenths of a pixel (see
/// [`splat_grey`]) to the `w × h` coverage `acc`.
#[inline(always)]
fn splat_point(acc: &mut [u16], w: usize, h: usize, x: i32, y: i32) {
    let (fx, fy) = ((x & 15) as u16, (y & 15) as u16);
    let weights = [
        (16 - fx) * (16 - fy),
        fx * (16 - fy),
        (16 - fx) * fy,
        fx * fy,
    ];
    let (x0, y0) = ((x >> 4) as isize, (y >> 4) as isize);
    // Inside, the four cells are written without a test each: a zero
    // weight added changes nothing.
    if x0 >= 0 && y0 >= 0 && (x0 as usize) + 1 < w && (y0 as usize) + 1 < h {
        let i = y0 as usize * w + x0 as usize;
        if let Some(cells) = acc.get_mut(i..i + w + 2) {
            cells[0] = cells[0].saturating_add(weights[0]);
            cells[1] = cells[1].saturating_add(weights[1]);
            cells[w] = cells[w].saturating_add(weights[2]);
            cells[w + 1] = cells[w + 1].saturating_add(weights[3]);
            return;
        }
    }
    for (k, weight) in weights.into_iter().enumerate() {
        let (x, y) = (x0 + (k & 1) as isize, y0 + (k >> 1) as isize);
        if weight > 0 && x >= 0 && y >= 0 && (x as usize) < w && (y as usize) < h {
            let v = &mut acc[y as usize * w + x as usize];
            *v = v.saturating_add(weight);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn random_bitmap(w: usize, h: usize, seed: u64, density: f64) -> Bitmap {
        let mut s = seed | 1;
        let mut b = Bitmap::from_fn(w, h, |_, _| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s % 10_000) as f64 / 10_000.0 < density
        });
        if b.count_ink() == 0 {
            b.set(w / 2, h / 2, true);
        }
        b
    }

    fn ring(w: usize, h: usize, cx: f64, cy: f64, r: f64) -> Bitmap {
        Bitmap::from_fn(w, h, |x, y| {
            let d = ((x as f64 - cx).powi(2) + (y as f64 - cy).powi(2)).sqrt();
            (d - r).abs() < 0.75
        })
    }

    fn brute_nearest(fg: &Bitmap, metric: Metric, x: u32, y: u32) -> u32 {
        fg.ink_pixels()
            .map(|(px, py)| metric.raw(px.abs_diff(x as usize), py.abs_diff(y as usize)))
            .min()
            .unwrap()
    }

    fn check_morph(a: &Bitmap, b: &Bitmap, metric: Metric, k: usize) {
        let c = correspondences(a, b, metric).unwrap();
        assert_eq!(c.pairs.len(), a.count_ink() + b.count_ink());
        assert_eq!((c.from_a, c.from_b), (a.count_ink(), b.count_ink()));
        assert_eq!(c.len(), c.from_a + c.from_b);
        // The A pairs start at A's pixels in row-major order, the B pairs end
        // at B's, and each partner is a nearest pixel of the other drawing.
        for (p, (x, y)) in c.pairs[..c.from_a].iter().zip(a.ink_pixels()) {
            assert_eq!([p[0], p[1]], [x as u32, y as u32]);
            assert!(b.get(p[2] as usize, p[3] as usize));
            let d = metric.raw(p[0].abs_diff(p[2]) as usize, p[1].abs_diff(p[3]) as usize);
            assert_eq!(d, brute_nearest(b, metric, p[0], p[1]));
        }
        for (p, (x, y)) in c.pairs[c.from_a..].iter().zip(b.ink_pixels()) {
            assert_eq!([p[2], p[3]], [x as u32, y as u32]);
            assert!(a.get(p[0] as usize, p[1] as usize));
            let d = metric.raw(p[0].abs_diff(p[2]) as usize, p[1].abs_diff(p[3]) as usize);
            assert_eq!(d, brute_nearest(a, metric, p[2], p[3]));
        }
        assert_eq!(&frame_bilevel(&c, 0, k), a);
        assert_eq!(&frame_bilevel(&c, k, k), b);
        let indicator = |bm: &Bitmap| {
            GrayF::from_fn(bm.width(), bm.height(), |x, y| {
                if bm.get(x, y) {
                    1.0
                } else {
                    0.0
                }
            })
        };
        assert_eq!(frame_grey(&c, 0, k), indicator(a));
        assert_eq!(frame_grey(&c, k, k), indicator(b));
        for i in 0..=k {
            let g = frame_grey(&c, i, k);
            assert!(g.as_slice().iter().all(|&v| (0.0..=1.0).contains(&v)));
            let bm = frame_bilevel(&c, i, k);
            assert!(bm.count_ink() >= 1 && bm.count_ink() <= c.len());
        }
    }

    proptest! {
        #[test]
        fn ends_are_exact_on_random_images(
            w in 1usize..16, h in 1usize..16, seed in any::<u64>(),
            da in 0.01f64..0.5, db in 0.01f64..0.5, k in 1usize..6, m in 0usize..3,
        ) {
            let a = random_bitmap(w, h, seed, da);
            let b = random_bitmap(w, h, seed.rotate_left(17) ^ 0x9e37_79b9_7f4a_7c15, db);
            check_morph(&a, &b, Metric::ALL[m], k);
        }
    }

    #[test]
    fn circle_to_shifted_larger_circle() {
        let a = ring(64, 48, 20.0, 24.0, 8.0);
        let b = ring(64, 48, 40.0, 22.0, 15.0);
        for metric in Metric::ALL {
            check_morph(&a, &b, metric, 8);
        }
        // Halfway, the A pairs have moved about halfway to B: every point's
        // distance from its start is half its pair's length.
        let c = correspondences(&a, &b, Metric::L2).unwrap();
        for (p, q) in frame_points(&c, 4, 8).zip(&c.pairs) {
            let mid = [(q[0] + q[2]) as f32 / 2.0, (q[1] + q[3]) as f32 / 2.0];
            assert!((p[0] - mid[0]).abs() < 1e-4 && (p[1] - mid[1]).abs() < 1e-4);
        }
        // The halfway drawing lies between the two centres.
        let half = frame_bilevel(&c, 4, 8);
        let (sx, n) = half
            .ink_pixels()
            .fold((0usize, 0usize), |(s, n), (x, _)| (s + x, n + 1));
        let mean_x = sx as f64 / n as f64;
        assert!(mean_x > 22.0 && mean_x < 38.0, "mean x {mean_x}");
    }

    /// A `w × h` bitmap inked at `(x, y)` alone.
    fn dot(w: usize, h: usize, x: usize, y: usize) -> Bitmap {
        let mut b = Bitmap::new(w, h);
        b.set(x, y, true);
        b
    }

    #[test]
    fn single_pixels_travel_in_a_straight_line() {
        let (a, b) = (dot(11, 3, 0, 1), dot(11, 3, 10, 1));
        let c = correspondences(&a, &b, Metric::L2).unwrap();
        assert_eq!(c.pairs, vec![[0, 1, 10, 1], [0, 1, 10, 1]]);
        for i in 0..=10 {
            let f = frame_bilevel(&c, i, 10);
            assert_eq!(f.ink_pixels().collect::<Vec<_>>(), vec![(i, 1)]);
        }
        // A point a quarter of the way between pixels splits its ink 3:1;
        // the two coincident pairs add up, and the overlap saturates.
        let g = frame_grey(&c, 1, 40);
        assert_eq!(g.get(0, 1), 1.0);
        assert!((g.get(1, 1) - 0.5).abs() < 1e-6, "{}", g.get(1, 1));
        assert_eq!(g.get(0, 0), 0.0);
    }

    #[test]
    fn splatted_ink_sums_to_one_point_each_and_saturates() {
        // B's dot is in the last row and column, where the points arrive by
        // the bordered path, not the four-cell one.
        let (a, b) = (dot(8, 4, 1, 1), dot(8, 4, 7, 3));
        let c = correspondences(&a, &b, Metric::L2).unwrap();
        // At any t both points' ink (two of them, the pair each way) is
        // all on the frame, in sixteenths of a pixel on each axis.
        for i in 0..=7 {
            let mut acc = vec![0u16; 32];
            splat_grey(&c, i as f32 / 7.0, &mut acc);
            let sum: u32 = acc.iter().map(|&v| v as u32).sum();
            assert_eq!(sum, 2 * GREY_ONE as u32, "{i}");
            assert!(acc.iter().filter(|&&v| v > 0).count() <= 4);
        }
        let mut end = vec![0u16; 32];
        splat_grey(&c, 1.0, &mut end);
        assert_eq!(end[3 * 8 + 7], 2 * GREY_ONE);
        // A pixel hit 300 times holds the most a u16 can, not a wrapped sum.
        let many = Correspondences {
            pairs: vec![[3, 1, 3, 1]; 300],
            from_a: 300,
            from_b: 0,
            ..c.clone()
        };
        let mut acc = vec![0u16; 32];
        splat_grey(&many, 0.5, &mut acc);
        assert_eq!(acc[8 + 3], u16::MAX);
        // A buffer of another size is left alone.
        let mut small = vec![7u16; 5];
        splat_grey(&c, 0.5, &mut small);
        assert_eq!(small, vec![7; 5]);
    }

    /// The splat as its documentation defines it, one cell at a time: the
    /// point's whole pixel and its fraction rounded to sixteenths (16 being
    /// the next pixel's 0), each cell inside the image given its weight.
    fn splat_by_definition(c: &Correspondences, t: f32) -> Vec<u16> {
        let (w, h) = (c.width as i64, c.height as i64);
        let mut acc = vec![0u16; (w * h) as usize];
        for [x, y] in frame_points_at(c, t) {
            let (x0, y0) = (x.floor(), y.floor());
            let fx = ((x - x0) * 16.0).round() as u16;
            let fy = ((y - y0) * 16.0).round() as u16;
            for (dx, dy, weight) in [
                (0, 0, (16 - fx) * (16 - fy)),
                (1, 0, fx * (16 - fy)),
                (0, 1, (16 - fx) * fy),
                (1, 1, fx * fy),
            ] {
                let (cx, cy) = (x0 as i64 + dx, y0 as i64 + dy);
                if (0..w).contains(&cx) && (0..h).contains(&cy) {
                    let v = &mut acc[(cy * w + cx) as usize];
                    *v = v.saturating_add(weight);
                }
            }
        }
        acc
    }

    proptest! {
        #[test]
        fn the_splat_is_its_definition(
            w in 1u32..12, h in 1u32..12, t in 0.0f32..=1.0,
            pairs in proptest::collection::vec([0u32..16, 0u32..16, 0u32..16, 0u32..16], 0..40),
        ) {
            let c = Correspondences {
                width: w,
                height: h,
                metric: Metric::L2,
                from_a: pairs.len(),
                from_b: 0,
                pairs,
            };
            let mut acc = vec![0u16; (w * h) as usize];
            splat_grey(&c, t, &mut acc);
            prop_assert_eq!(acc, splat_by_definition(&c, t));
        }
    }

    #[test]
    fn json_round_trips() {
        let a = ring(30, 20, 10.0, 10.0, 4.0);
        let b = ring(30, 20, 18.0, 9.0, 6.0);
        let c = correspondences(&a, &b, Metric::Linf).unwrap();
        let json = c.to_json();
        assert!(!json.contains(' ') && !json.contains('\n'));
        let v: serde_json::Value = serde_json::from_str(&json).unwrap();
        assert_eq!(v["width"], 30);
        assert_eq!(v["height"], 20);
        assert_eq!(v["metric"], "linf");
        assert_eq!(v["from_a"].as_u64().unwrap() as usize, a.count_ink());
        assert_eq!(v["from_b"].as_u64().unwrap() as usize, b.count_ink());
        let pairs = v["pairs"].as_array().unwrap();
        assert_eq!(pairs.len(), a.count_ink() + b.count_ink());
        for (p, q) in pairs.iter().zip(&c.pairs) {
            let p: Vec<u32> = p
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_u64().unwrap() as u32)
                .collect();
            assert_eq!(p.as_slice(), q.as_slice());
        }
    }

    #[test]
    fn errors() {
        let a = Bitmap::from_fn(4, 3, |x, y| x == y);
        let b = Bitmap::from_fn(3, 4, |x, y| x == y);
        let e = correspondences(&a, &b, Metric::L2).unwrap_err();
        assert!(matches!(
            e,
            MorphError::SizeMismatch {
                a_width: 4,
                a_height: 3,
                b_width: 3,
                b_height: 4
            }
        ));
        assert!(e.to_string().contains("4×3") && e.to_string().contains("3×4"));
        let empty = Bitmap::new(4, 3);
        assert!(matches!(
            correspondences(&empty, &a, Metric::L1),
            Err(MorphError::NoInkA)
        ));
        assert!(matches!(
            correspondences(&a, &empty, Metric::L1),
            Err(MorphError::NoInkB)
        ));
        assert!(matches!(
            correspondences(&empty, &empty, Metric::L1),
            Err(MorphError::NoInkA)
        ));
        let none = Bitmap::new(0, 0);
        assert!(matches!(
            correspondences(&none, &none, Metric::L2),
            Err(MorphError::NoInkA)
        ));
        let big = Bitmap::from_fn(1 << 15, 1, |x, _| x == 0);
        assert!(matches!(
            correspondences(&big, &big, Metric::L2),
            Err(MorphError::TooLarge { .. })
        ));

        assert!(matches!(frame_t(0, 0), Err(MorphError::NoSteps)));
        assert!(matches!(
            frame_t(5, 4),
            Err(MorphError::FrameOutOfRange { i: 5, k: 4 })
        ));
        assert_eq!(frame_t(0, 4).unwrap(), 0.0);
        assert_eq!(frame_t(4, 4).unwrap(), 1.0);
        assert_eq!(frame_t(1, 4).unwrap(), 0.25);
    }

    #[test]
    fn degenerate_frame_requests_do_not_panic() {
        let a = Bitmap::from_fn(5, 5, |x, y| x == y);
        let b = Bitmap::from_fn(5, 5, |x, y| x + y == 4);
        let c = correspondences(&a, &b, Metric::L2).unwrap();
        assert_eq!(frame_bilevel(&c, 0, 0), a);
        assert_eq!(frame_bilevel(&c, 9, 3), b);
        // Hand-built correspondences that point outside the image.
        let bad = Correspondences {
            width: 2,
            height: 2,
            metric: Metric::L2,
            from_a: 1,
            from_b: 0,
            pairs: vec![[0, 0, 9, 9], [u32::MAX, 1, 1, u32::MAX]],
        };
        for i in 0..=4 {
            let _ = frame_bilevel(&bad, i, 4);
            let _ = frame_grey(&bad, i, 4);
        }
        // A NaN parameter is the start.
        let (mut nan, mut start) = (vec![0u16; 25], vec![0u16; 25]);
        splat_grey(&c, f32::NAN, &mut nan);
        splat_grey(&c, 0.0, &mut start);
        assert!(start.iter().any(|&v| v > 0));
        assert_eq!(nan, start);
        let mut bm = Bitmap::new(0, 0);
        frame_bilevel_into(&c, 7.0, &mut bm);
        assert_eq!(bm, b);
    }

    #[test]
    fn deterministic() {
        let a = random_bitmap(40, 30, 7, 0.05);
        let b = random_bitmap(40, 30, 8, 0.05);
        for metric in Metric::ALL {
            let c1 = correspondences(&a, &b, metric).unwrap();
            let c2 = correspondences(&a.clone(), &b.clone(), metric).unwrap();
            assert_eq!(c1, c2);
            assert_eq!(c1.to_json(), c2.to_json());
        }
    }
}
