//! Exact distance and feature transforms under the Euclidean (L2),
//! city-block (L1) and chessboard (L∞) metrics.
//!
//! The algorithm is the separable lower-envelope transform of A. Meijster,
//! J. Roerdink and W. Hesselink, "A General Algorithm for Computing Distance
//! Transforms in Linear Time", Mathematical Morphology and its Applications
//! to Image and Signal Processing (2000); for L2 it is the same construction
//! as P. Felzenszwalb and D. Huttenlocher, "Distance Transforms of Sampled
//! Functions", Theory of Computing 8 (2012).
//!
//! All three metrics are `d = φ(|dx|, |dy|)` with `φ` non-decreasing in
//! `|dy|` (`√(dx² + dy²)`, `|dx| + |dy|`, `max(|dx|, |dy|)`), so the nearest
//! foreground pixel to `(x, y)` can be found column by column:
//! `d(x, y) = min_q φ(|x − q|, g_q(y))`, where `g_q(y)` is the vertical
//! distance from row `y` to the nearest foreground pixel of column `q`.
//!
//! 1. Column pass: one downward and one upward sweep give every pixel the
//!    nearest foreground row in its own column (the upper on ties).
//! 2. Row pass: for each row, the lower envelope of the one-dimensional
//!    functions `f_q(x) = φ(|x − q|, g_q)` over the columns `q` that have
//!    foreground: a left-to-right stack scan keeps only the columns that are
//!    nearest somewhere, then one sweep reads the answer off. For L1 and L∞
//!    (Meijster et al.) two columns `i < u` have a separator `Sep(i, u)`,
//!    the last `x` where `i` is at least as near as `u` (that set is always
//!    a prefix): L1 `⌊(g_u − g_i + i + u) / 2⌋` when `|g_u − g_i| < u − i`
//!    (else one column is always, or never, the nearer); L∞
//!    `max(i + g_u, ⌊(i + u) / 2⌋)` if `g_i ≤ g_u`, else
//!    `min(u − g_i, ⌊(i + u) / 2⌋)`. For L2 (Felzenszwalb–Huttenlocher) the
//!    boundary of two parabolas is the fraction
//!    `(u² + g_u² − i² − g_i²) / 2(u − i)`, compared by cross-multiplication
//!    rather than divided out: a division would sit on the scan's critical
//!    path and cost more than the rest of the step.
//!
//! Keeping the winning column and its row gives the feature transform (a
//! nearest foreground pixel itself) at no extra cost. Everything is integer
//! arithmetic (products below 2⁴⁸), so the distances are exact. Ties are
//! broken by fixed rules (the upper pixel within a column, the left column
//! within a row, as the scans meet them), so the chosen feature depends only on the
//! bitmap and the metric. Cost: O(width × height) time, about 25–35 ns per
//! pixel on one core of the development machine; memory is the result's 8
//! bytes per pixel (the passes work in it) plus a few rows of scratch.
//!
//! Two-pass nearest-feature propagation (Rosenfeld and Pfaltz, 1966) is
//! also exact for L1 and L∞, by the triangle inequality, but the separable
//! form shares its column pass with L2 and measured about a third faster.
//!
//! Written by hand rather than taken from a crate because the morph rests on
//! it: every ink pixel travels to the pixel this returns, so it must be exact
//! (not a chamfer approximation) and its ties must be deterministic.

use super::Bitmap;

/// A distance between pixels: which "nearest" the feature transform finds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Metric {
    /// Euclidean: `√(dx² + dy²)`. Straight-line travel; the paper's choice.
    L2,
    /// City block (Manhattan): `|dx| + |dy|`.
    L1,
    /// Chessboard (Chebyshev): `max(|dx|, |dy|)`.
    Linf,
}

impl Metric {
    /// All metrics, in declaration order.
    pub const ALL: [Metric; 3] = [Metric::L2, Metric::L1, Metric::Linf];

    /// The short name used on the command line and in JSON: `"l2"`, `"l1"`
    /// or `"linf"`.
    pub fn name(self) -> &'static str {
        match self {
            Metric::L2 => "l2",
            Metric::L1 => "l1",
            Metric::Linf => "linf",
        }
    }

    /// Parses a metric name, ignoring ASCII case: `l2`/`euclidean`,
    /// `l1`/`cityblock`/`manhattan`, `linf`/`chessboard`/`chebyshev`.
    /// `None` for anything else.
    pub fn from_name(name: &str) -> Option<Metric> {
        let n = name.trim().to_ascii_lowercase();
        match n.as_str() {
            "l2" | "euclidean" => Some(Metric::L2),
            "l1" | "cityblock" | "city-block" | "manhattan" => Some(Metric::L1),
            "linf" | "l-inf" | "chessboard" | "chebyshev" => Some(Metric::Linf),
            _ => None,
        }
    }

    /// The distance between two pixels in the metric's natural integer form:
    /// squared for L2, plain for L1 and L∞ (pixels², pixels, pixels).
    /// Exact for coordinate differences below 2¹⁵.
    #[inline]
    pub fn raw(self, dx: usize, dy: usize) -> u32 {
        match self {
            Metric::L2 => (dx * dx + dy * dy) as u32,
            Metric::L1 => (dx + dy) as u32,
            Metric::Linf => dx.max(dy) as u32,
        }
    }
}

impl std::fmt::Display for Metric {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The exact distance transform of a bitmap under one [`Metric`], together
/// with its feature transform (a nearest foreground pixel of every pixel).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FeatureTransform {
    width: usize,
    height: usize,
    metric: Metric,
    /// The metric's natural integer form: squared for L2, plain otherwise.
    raw: Vec<u32>,
    /// Row-major index of the nearest foreground pixel.
    nearest: Vec<u32>,
}

/// Why a transform could not be computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum DtError {
    /// The bitmap has no foreground pixel, so no distance is defined.
    #[error("the image has no ink pixel to measure distances to")]
    NoForeground,
    /// The image is too large for 32-bit squared distances and indices.
    #[error(
        "the image is too large for the distance transform ({0} pixels); \
         each side must be below 32768 pixels"
    )]
    TooLarge(usize),
}

impl FeatureTransform {
    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The metric the distances are measured in.
    pub fn metric(&self) -> Metric {
        self.metric
    }

    /// The distance from `(x, y)` to the nearest foreground pixel in the
    /// metric's natural integer form, as stored: the *squared* Euclidean
    /// distance (pixels²) for L2, the plain distance (pixels) for L1 and L∞.
    /// Comparing these is comparing distances. O(1).
    #[inline]
    pub fn raw(&self, x: usize, y: usize) -> u32 {
        self.raw[y * self.width + x]
    }

    /// The squared distance (pixels²) from `(x, y)` to the nearest
    /// foreground pixel, exact, in the transform's metric: for L2 the stored
    /// value `dx² + dy²`; for L1 `(|dx| + |dy|)²`; for L∞ `max(|dx|, |dy|)²`.
    /// So `dist2(x, y) <= r * r` tests "within `r`" whatever the metric. O(1).
    #[inline]
    pub fn dist2(&self, x: usize, y: usize) -> u32 {
        let r = self.raw(x, y);
        match self.metric {
            Metric::L2 => r,
            // Plain distances are below 2¹⁶, so their squares fit in u32.
            Metric::L1 | Metric::Linf => r * r,
        }
    }

    /// The distance in pixels from `(x, y)` to the nearest foreground pixel
    /// in the transform's metric (a square root for L2, exact integers
    /// otherwise). O(1).
    #[inline]
    pub fn distance(&self, x: usize, y: usize) -> f32 {
        let r = self.raw(x, y) as f32;
        match self.metric {
            Metric::L2 => r.sqrt(),
            Metric::L1 | Metric::Linf => r,
        }
    }

    /// A nearest foreground pixel of `(x, y)`. Among equally near pixels the
    /// choice is deterministic (it depends only on the bitmap and metric).
    #[inline]
    pub fn nearest(&self, x: usize, y: usize) -> (usize, usize) {
        let i = self.nearest[y * self.width + x] as usize;
        (i % self.width, i / self.width)
    }

    /// The row-major index (`y * width + x`) of a nearest foreground pixel of
    /// the pixel with row-major index `i`. O(1); panics if `i` is out of
    /// range, like slice indexing.
    #[inline]
    pub fn nearest_index(&self, i: usize) -> usize {
        self.nearest[i] as usize
    }
}

/// Checks the preconditions shared by all metrics.
fn check(fg: &Bitmap) -> Result<(), DtError> {
    let (w, h) = (fg.width(), fg.height());
    // Squared distances up to w² + h² and indices up to w·h must fit in u32.
    if w >= 1 << 15 || h >= 1 << 15 {
        return Err(DtError::TooLarge(w.saturating_mul(h)));
    }
    if !fg.as_slice().iter().any(|&b| b) {
        return Err(DtError::NoForeground);
    }
    Ok(())
}

/// Computes the exact distance and feature transform of the foreground
/// (`true`) pixels under `metric`. Cost: O(pixels) time; memory is the
/// result's 8 bytes per pixel (the passes work in it) plus a few rows of
/// scratch.
pub fn feature_transform_metric(fg: &Bitmap, metric: Metric) -> Result<FeatureTransform, DtError> {
    let mut ft = FeatureTransform {
        width: 0,
        height: 0,
        metric,
        raw: Vec::new(),
        nearest: Vec::new(),
    };
    ft.recompute(fg, metric)?;
    Ok(ft)
}

impl FeatureTransform {
    /// Replaces this transform by that of `fg` under `metric`, reusing its
    /// memory: the same as [`feature_transform_metric`] without allocating
    /// when the size is unchanged (fresh memory costs a page fault per 4 KiB,
    /// a large part of the run time at a megapixel). On error `self` is left
    /// as it was. Cost: O(pixels).
    pub fn recompute(&mut self, fg: &Bitmap, metric: Metric) -> Result<(), DtError> {
        check(fg)?;
        let (w, h) = (fg.width(), fg.height());
        // Every element is overwritten below, so stale contents are fine.
        self.nearest.resize(w * h, 0);
        self.raw.resize(w * h, 0);
        (self.width, self.height, self.metric) = (w, h, metric);
        column_pass(fg, &mut self.nearest);
        let mut rows = RowScratch::new(w, h);
        for y in 0..h {
            let span = y * w..(y + 1) * w;
            let (out_raw, out_nearest) = (&mut self.raw[span.clone()], &mut self.nearest[span]);
            // L1 and L∞ differ only in their distance and separator, so they
            // share one scan (monomorphised per closure pair); L2 has its own
            // division-free scan.
            match metric {
                Metric::L2 => rows.run_l2(y, out_raw, out_nearest),
                Metric::L1 => rows.run(
                    y,
                    out_raw,
                    out_nearest,
                    |dx, g| dx + g,
                    |i, gi, u, gu| {
                        let c = gu - gi;
                        if c >= u - i {
                            FAR // i is always at least as near
                        } else if c < i - u {
                            -FAR // i is never as near
                        } else {
                            (c + i + u).div_euclid(2)
                        }
                    },
                ),
                Metric::Linf => rows.run(
                    y,
                    out_raw,
                    out_nearest,
                    |dx, g| dx.max(g),
                    |i, gi, u, gu| {
                        let mid = (i + u).div_euclid(2);
                        if gi <= gu {
                            (i + gu).max(mid)
                        } else {
                            (u - gi).min(mid)
                        }
                    },
                ),
            }
        }
        Ok(())
    }
}

/// Computes the exact Euclidean distance and feature transform of the
/// foreground (`true`) pixels: [`feature_transform_metric`] with
/// [`Metric::L2`]. Cost: O(pixels) time, 8 bytes per pixel.
pub fn feature_transform(fg: &Bitmap) -> Result<FeatureTransform, DtError> {
    feature_transform_metric(fg, Metric::L2)
}

/// Phantom rows of the column pass for "no foreground above" and "no
/// foreground below": far outside any image (sides are below 2¹⁵), so that
/// a real row always wins and the sweeps need no branches. Both are `>= h`
/// as u32, which is how the row pass recognises an empty column.
const ABOVE: u32 = (1u32 << 20).wrapping_neg();
const BELOW: u32 = 1 << 20;

/// A separator beyond any image (sides are below 2¹⁵).
const FAR: i64 = 1 << 40;

/// Writes into `col_row` (`w × h`, contents ignored), for every pixel, the
/// row of the nearest foreground pixel in its own column (the upper one on
/// ties), or a phantom row `>= h` if the column has none. Sweeps the image row by row, all columns at once, so memory is read
/// in order (walking each column would stride through the whole image), and
/// with selects instead of branches, so the compiler can vectorise it.
fn column_pass(fg: &Bitmap, col_row: &mut [u32]) {
    let (w, h) = (fg.width(), fg.height());
    let bits = fg.as_slice();
    // Downward: the last foreground row at or above.
    let mut seen = vec![ABOVE; w];
    for y in 0..h {
        let yy = y as u32;
        let span = y * w..(y + 1) * w;
        for ((s, &b), r) in seen
            .iter_mut()
            .zip(&bits[span.clone()])
            .zip(&mut col_row[span])
        {
            *s = if b { yy } else { *s };
            *r = *s;
        }
    }
    // Upward: the next foreground row at or below replaces the one above
    // when strictly nearer, so the upper wins ties. With the phantoms,
    // `y − ABOVE` and `BELOW − y` (wrapping) exceed any real distance.
    seen.fill(BELOW);
    for y in (0..h).rev() {
        let yy = y as u32;
        let span = y * w..(y + 1) * w;
        for ((s, &b), r) in seen
            .iter_mut()
            .zip(&bits[span.clone()])
            .zip(&mut col_row[span])
        {
            *s = if b { yy } else { *s };
            let up = yy.wrapping_sub(*r);
            let down = s.wrapping_sub(yy);
            *r = if down < up { *s } else { *r };
        }
    }
}

/// Per-row buffers of the envelope scan, allocated once per transform.
struct RowScratch {
    /// Image height, as the column pass's phantom rows are recognised by
    /// being at least this.
    height: u32,
    /// The row's column-pass result, copied before it is overwritten.
    col_row: Vec<u32>,
    /// The lower envelope, left to right.
    env: Vec<Piece>,
    /// The Euclidean lower envelope, left to right.
    parabolas: Vec<Parabola>,
}

/// One parabola `(x − col)² + g²` of a row's Euclidean lower envelope, with
/// the boundary to its left neighbour, `x = num / den` (`den > 0`), kept as
/// a fraction so that no division is needed.
#[derive(Clone, Copy, Default)]
struct Parabola {
    /// The column `q`.
    col: i64,
    /// `g_q² + q²`: the parabola is `x² − 2qx + fq`.
    fq: i64,
    /// Numerator of the left boundary.
    num: i64,
    /// Denominator of the left boundary, positive (1 for the first).
    den: i64,
    /// Its squared vertical distance `g_q²`.
    g2: i64,
    /// Row-major index of its foreground pixel.
    feature: u32,
}

/// One column of a row's lower envelope.
#[derive(Clone, Copy, Default)]
struct Piece {
    /// The column `q`.
    col: i64,
    /// Its vertical distance `g_q` to its nearest foreground pixel.
    g: i64,
    /// The first `x` where it is the nearest column.
    start: i64,
    /// Its distance value at `start`, kept to test it against a newcomer.
    at_start: i64,
    /// Row-major index of its foreground pixel.
    feature: u32,
}

impl RowScratch {
    fn new(w: usize, h: usize) -> Self {
        RowScratch {
            height: h as u32,
            col_row: vec![0; w],
            env: vec![Piece::default(); w],
            parabolas: vec![Parabola::default(); w],
        }
    }

    /// The Euclidean row pass: Felzenszwalb–Huttenlocher's lower envelope of
    /// the parabolas `(x − q)² + g_q²`, with the boundaries compared as
    /// fractions by cross-multiplication. That keeps it exact and keeps
    /// divisions, which are slow and would sit on the scan's critical path,
    /// out entirely. Products stay below 2⁴⁸, far inside i64. Arguments as
    /// in [`run`](Self::run).
    #[inline(always)]
    fn run_l2(&mut self, y: usize, raw: &mut [u32], nearest: &mut [u32]) {
        let w = nearest.len();
        let h = self.height;
        self.col_row.copy_from_slice(nearest);
        let env = &mut self.parabolas;
        let mut k = 0usize; // envelope size
        for (u, &r) in self.col_row.iter().enumerate() {
            if r >= h {
                continue; // an empty column (phantom row) is never nearest
            }
            let feature = r * w as u32 + u as u32;
            let g = y as i64 - r as i64;
            let u = u as i64;
            let fu = g * g + u * u;
            // Drop the top parabola while the newcomer's boundary with it,
            // (fu − fp) / 2(u − p), is at or left of the top's own left
            // boundary num / den: the top is then nowhere strictly lowest.
            // The first parabola has no left boundary and is never dropped
            // here.
            let (mut num, mut den) = (0, 1);
            while k > 0 {
                let p = &env[k - 1];
                (num, den) = (fu - p.fq, 2 * (u - p.col));
                if k > 1 && num * p.den <= p.num * den {
                    k -= 1;
                } else {
                    break;
                }
            }
            env[k] = Parabola {
                col: u,
                fq: fu,
                num,
                den,
                g2: g * g,
                feature,
            };
            k += 1;
        }
        // Walk right: move to the next parabola once its left boundary is
        // strictly left of x, so on a tie the left (smaller) column stays.
        let mut j = 0usize;
        for x in 0..w {
            let xi = x as i64;
            while j + 1 < k && env[j + 1].num < xi * env[j + 1].den {
                j += 1;
            }
            let p = &env[j];
            let dx = xi - p.col;
            // Below 2³¹: (2¹⁵)² twice.
            raw[x] = (dx * dx + p.g2) as u32;
            nearest[x] = p.feature;
        }
    }

    /// The lower envelope of `f(|x − q|, g_q)` over the columns `q` with
    /// foreground, for row `y` (Meijster et al.'s scan). `nearest` holds the
    /// column pass's rows on entry and the features' row-major indices on
    /// exit; `raw` gets the distances. `sep(i, g_i, u, g_u)` is the last `x`
    /// where column `i < u` is at least as near as `u`.
    #[inline(always)]
    fn run(
        &mut self,
        y: usize,
        raw: &mut [u32],
        nearest: &mut [u32],
        f: impl Fn(i64, i64) -> i64,
        sep: impl Fn(i64, i64, i64, i64) -> i64,
    ) {
        let w = nearest.len();
        let h = self.height;
        self.col_row.copy_from_slice(nearest);
        let env = &mut self.env;
        let mut k = 0usize; // envelope size
        for (u, &r) in self.col_row.iter().enumerate() {
            if r >= h {
                continue; // an empty column (phantom row) is never nearest
            }
            // Sides are below 2¹⁵, so the index fits in u32.
            let feature = r * w as u32 + u as u32;
            let (u, gu) = (u as i64, (y as i64 - r as i64).abs());
            // Drop envelope columns that `u` beats (strictly) where they
            // start: by the prefix property they are beaten everywhere.
            while k > 0 && env[k - 1].at_start > f((env[k - 1].start - u).abs(), gu) {
                k -= 1;
            }
            let start = match k {
                0 => 0,
                _ => sep(env[k - 1].col, env[k - 1].g, u, gu) + 1,
            };
            // A column that is nowhere in the image the nearest is dropped.
            if start < w as i64 {
                env[k] = Piece {
                    col: u,
                    g: gu,
                    start,
                    at_start: f((start - u).abs(), gu),
                    feature,
                };
                k += 1;
            }
        }
        // k > 0: the image has foreground, so some column has a row, and the
        // first piece starts at x = 0 (a piece is dropped only for one that
        // starts no later).
        let mut j = k.saturating_sub(1);
        for x in (0..w).rev() {
            let p = &env[j];
            // Distances are below 2³¹ (squared: (2¹⁵)² · 2), so they fit.
            raw[x] = f((x as i64 - p.col).abs(), p.g) as u32;
            nearest[x] = p.feature;
            // Branch-free: where one piece hands over to the next is
            // data-dependent, so a branch here would mispredict often.
            j -= usize::from(x as i64 == p.start && j > 0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn brute_raw(fg: &Bitmap, metric: Metric, x: usize, y: usize) -> u32 {
        fg.ink_pixels()
            .map(|(px, py)| metric.raw(px.abs_diff(x), py.abs_diff(y)))
            .min()
            .unwrap()
    }

    fn brute_d2(fg: &Bitmap, x: usize, y: usize) -> u32 {
        brute_raw(fg, Metric::L2, x, y)
    }

    fn check_metric(fg: &Bitmap, metric: Metric) {
        let ft = feature_transform_metric(fg, metric).unwrap();
        assert_eq!(ft.metric(), metric);
        assert_eq!((ft.width(), ft.height()), (fg.width(), fg.height()));
        for y in 0..fg.height() {
            for x in 0..fg.width() {
                let d = brute_raw(fg, metric, x, y);
                assert_eq!(ft.raw(x, y), d, "{metric} at ({x},{y})");
                let (nx, ny) = ft.nearest(x, y);
                assert!(
                    fg.get(nx, ny),
                    "{metric}: feature of ({x},{y}) is not foreground"
                );
                assert_eq!(
                    metric.raw(nx.abs_diff(x), ny.abs_diff(y)),
                    d,
                    "{metric} at ({x},{y})"
                );
                assert_eq!(ft.nearest_index(y * fg.width() + x), ny * fg.width() + nx);
                let (d2, plain) = match metric {
                    Metric::L2 => (d, (d as f32).sqrt()),
                    _ => (d * d, d as f32),
                };
                assert_eq!(ft.dist2(x, y), d2);
                assert_eq!(ft.distance(x, y), plain);
            }
        }
    }

    fn check_against_brute_force(fg: &Bitmap) {
        let ft = feature_transform(fg).unwrap();
        for y in 0..fg.height() {
            for x in 0..fg.width() {
                let d2 = brute_d2(fg, x, y);
                assert_eq!(ft.dist2(x, y), d2, "at ({x},{y})");
                let (nx, ny) = ft.nearest(x, y);
                assert!(fg.get(nx, ny), "feature of ({x},{y}) is not foreground");
                assert_eq!((nx.abs_diff(x).pow(2) + ny.abs_diff(y).pow(2)) as u32, d2);
            }
        }
        for metric in Metric::ALL {
            check_metric(fg, metric);
        }
    }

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

    #[test]
    fn empty_image_is_an_error() {
        assert_eq!(
            feature_transform(&Bitmap::new(4, 3)),
            Err(DtError::NoForeground)
        );
        assert_eq!(
            feature_transform(&Bitmap::new(0, 0)),
            Err(DtError::NoForeground)
        );
        for metric in Metric::ALL {
            for (w, h) in [(4, 3), (0, 0), (0, 5), (5, 0), (1, 1)] {
                assert_eq!(
                    feature_transform_metric(&Bitmap::new(w, h), metric),
                    Err(DtError::NoForeground)
                );
            }
        }
    }

    #[test]
    fn too_large_is_an_error() {
        for metric in Metric::ALL {
            assert!(matches!(
                feature_transform_metric(&Bitmap::new(1 << 15, 1), metric),
                Err(DtError::TooLarge(_))
            ));
        }
    }

    #[test]
    fn single_pixel() {
        let mut b = Bitmap::new(7, 5);
        b.set(2, 3, true);
        let ft = feature_transform(&b).unwrap();
        assert_eq!(ft.dist2(6, 0), 16 + 9);
        assert_eq!(ft.nearest(0, 0), (2, 3));
        check_against_brute_force(&b);
        let l1 = feature_transform_metric(&b, Metric::L1).unwrap();
        assert_eq!(l1.raw(6, 0), 4 + 3);
        assert_eq!(l1.dist2(6, 0), 49);
        assert_eq!(l1.distance(6, 0), 7.0);
        let linf = feature_transform_metric(&b, Metric::Linf).unwrap();
        assert_eq!(linf.raw(6, 0), 4);
        assert_eq!(linf.nearest(6, 0), (2, 3));
        // A lone pixel in a 1×1 image.
        let one = Bitmap::from_fn(1, 1, |_, _| true);
        check_against_brute_force(&one);
    }

    #[test]
    fn full_image_and_thin_images() {
        let full = Bitmap::from_fn(5, 4, |_, _| true);
        for metric in Metric::ALL {
            let ft = feature_transform_metric(&full, metric).unwrap();
            assert!((0..4).all(|y| (0..5).all(|x| ft.raw(x, y) == 0 && ft.nearest(x, y) == (x, y))));
        }
        check_against_brute_force(&full);
        check_against_brute_force(&Bitmap::from_fn(9, 1, |x, _| x == 6));
        check_against_brute_force(&Bitmap::from_fn(1, 9, |_, y| y == 0 || y == 8));
        check_against_brute_force(&Bitmap::from_fn(1, 9, |_, y| y == 4));
        check_against_brute_force(&Bitmap::from_fn(9, 1, |x, _| x == 0 || x == 8));
    }

    #[test]
    fn corners_of_a_large_image() {
        // Features in opposite corners: the propagation must carry them
        // across the whole image in both directions.
        let mut b = Bitmap::new(40, 30);
        b.set(39, 0, true);
        b.set(0, 29, true);
        check_against_brute_force(&b);
    }

    #[test]
    fn metric_names_round_trip() {
        for metric in Metric::ALL {
            assert_eq!(Metric::from_name(metric.name()), Some(metric));
            assert_eq!(metric.to_string(), metric.name());
        }
        assert_eq!(Metric::from_name("L2"), Some(Metric::L2));
        assert_eq!(Metric::from_name("Chessboard"), Some(Metric::Linf));
        assert_eq!(Metric::from_name("manhattan"), Some(Metric::L1));
        assert_eq!(Metric::from_name("l3"), None);
        assert_eq!(Metric::from_name(""), None);
    }

    #[test]
    fn ties_are_deterministic() {
        let b = random_bitmap(17, 13, 42, 0.1);
        for metric in Metric::ALL {
            assert_eq!(
                feature_transform_metric(&b, metric),
                feature_transform_metric(&b.clone(), metric)
            );
        }
    }

    #[test]
    fn recompute_reuses_and_matches_a_fresh_transform() {
        let small = random_bitmap(9, 7, 3, 0.2);
        let big = random_bitmap(23, 31, 4, 0.05);
        let mut ft = feature_transform_metric(&small, Metric::L1).unwrap();
        for (b, metric) in [
            (&big, Metric::L2),
            (&small, Metric::Linf),
            (&big, Metric::L1),
        ] {
            ft.recompute(b, metric).unwrap();
            assert_eq!(ft, feature_transform_metric(b, metric).unwrap());
        }
        // On error the transform is left as it was.
        let before = ft.clone();
        assert_eq!(
            ft.recompute(&Bitmap::new(3, 3), Metric::L2),
            Err(DtError::NoForeground)
        );
        assert_eq!(ft, before);
    }

    proptest! {
        #[test]
        fn exact_on_random_images(w in 1usize..20, h in 1usize..20, seed in any::<u64>(), density in 0.01f64..0.6) {
            check_against_brute_force(&random_bitmap(w, h, seed, density));
        }

        #[test]
        fn exact_on_wide_and_tall_images(long in 1usize..70, short in 1usize..4, tall in any::<bool>(), seed in any::<u64>(), density in 0.0f64..0.3) {
            let (w, h) = if tall { (short, long) } else { (long, short) };
            check_against_brute_force(&random_bitmap(w, h, seed, density));
        }

        #[test]
        fn exact_on_sparse_images(w in 1usize..32, h in 1usize..32, seed in any::<u64>(), density in 0.0f64..0.02) {
            check_against_brute_force(&random_bitmap(w, h, seed, density));
        }
    }
}
