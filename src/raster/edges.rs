//! Edge detectors producing bi-level edge maps, in the spirit of MATLAB's
//! `edge`: Sobel, Prewitt and Roberts with thinning, Laplacian of Gaussian
//! zero crossings, and Canny.
//!
//! Conventions shared by every operator here: input intensities are in
//! `0..=1` (any finite values work), the output [`Bitmap`] has the size of
//! the input with `true` marking an edge pixel, borders are replicated
//! (OpenCV's `BORDER_REPLICATE`), and an empty image gives an empty map.
//! Everything is single-threaded and allocates a few whole-image buffers
//! per call, never per pixel.

use super::{Bitmap, GrayF};

/// A maximum response (gradient magnitude or |Laplacian|) at or below this
/// is treated as a flat image. Relative thresholds are scale-free, so
/// without a floor the float rounding noise of a constant image would be
/// "edges" at full contrast.
const FLAT: f32 = 1e-6;

/// tan 22.5° = √2 − 1, the boundary between a horizontal and a diagonal
/// gradient direction in Canny's 4-way quantisation.
const TAN_22_5: f32 = 0.414_213_57;

/// tan 67.5° = √2 + 1, the boundary between diagonal and vertical.
const TAN_67_5: f32 = 2.414_213_6;

// ---------------------------------------------------------------------------
// Gaussian blur
// ---------------------------------------------------------------------------

/// Gaussian blur with standard deviation `sigma` (pixels).
///
/// The kernel is the sampled Gaussian truncated at radius `ceil(3σ)`
/// (capped at `2·max(w, h) + 1` so an absurd sigma stays cheap; by then
/// the image is flat anyway) and normalised to sum 1, so the mean intensity
/// is kept. Borders are replicated. A `sigma` that is not finite or not
/// positive returns a copy.
///
/// Cost: separable, `2·(2r + 1)` multiply-adds per pixel with `r` the
/// radius (symmetry halves the multiplies), one intermediate image, and
/// one padded row buffer.
pub fn gaussian_blur(img: &GrayF, sigma: f32) -> GrayF {
    let (w, h) = (img.width(), img.height());
    if w == 0 || h == 0 || !(sigma.is_finite() && sigma > 0.0) {
        return img.clone();
    }
    let kernel = half_gaussian(sigma, 2 * w.max(h) + 1);
    let tmp = blur_rows(img, &kernel);
    blur_cols(&tmp, &kernel)
}

/// The right half of a normalised sampled Gaussian: `k[j]` is the weight at
/// offsets `±j`.
fn half_gaussian(sigma: f32, max_radius: usize) -> Vec<f32> {
    let sigma = sigma as f64;
    let radius = ((3.0 * sigma).ceil() as usize).clamp(1, max_radius.max(1));
    // `(j / σ)²` rather than `j² / σ²`: for a subnormal σ the latter is 0/0.
    let k: Vec<f64> = (0..=radius)
        .map(|j| {
            let t = j as f64 / sigma;
            (-0.5 * t * t).exp()
        })
        .collect();
    let sum = k[0] + 2.0 * k[1..].iter().sum::<f64>();
    k.into_iter().map(|v| (v / sum) as f32).collect()
}

/// Horizontal pass of a symmetric kernel. Each row is copied once into a
/// replicate-padded buffer so the inner loops are branch-free and run over
/// contiguous slices (they vectorise).
fn blur_rows(img: &GrayF, k: &[f32]) -> GrayF {
    let (w, h) = (img.width(), img.height());
    let r = k.len() - 1;
    let mut out = GrayF::new(w, h);
    let mut pad = vec![0.0f32; w + 2 * r];
    for (row, orow) in img
        .as_slice()
        .chunks_exact(w)
        .zip(out.as_mut_slice().chunks_exact_mut(w))
    {
        pad[..r].fill(row[0]);
        pad[r..r + w].copy_from_slice(row);
        pad[r + w..].fill(row[w - 1]);
        for (o, &p) in orow.iter_mut().zip(row) {
            *o = k[0] * p;
        }
        for (j, &c) in k.iter().enumerate().skip(1) {
            let left = &pad[r - j..r - j + w];
            let right = &pad[r + j..r + j + w];
            for ((o, &a), &b) in orow.iter_mut().zip(left).zip(right) {
                *o += c * (a + b);
            }
        }
    }
    out
}

/// Vertical pass of a symmetric kernel, accumulated whole rows at a time so
/// the border clamp is per row, not per pixel.
fn blur_cols(img: &GrayF, k: &[f32]) -> GrayF {
    let (w, h) = (img.width(), img.height());
    let src = img.as_slice();
    let row = |y: isize| {
        let y = y.clamp(0, h as isize - 1) as usize;
        &src[y * w..(y + 1) * w]
    };
    let mut out = GrayF::new(w, h);
    for (y, orow) in out.as_mut_slice().chunks_exact_mut(w).enumerate() {
        let y = y as isize;
        for (o, &p) in orow.iter_mut().zip(row(y)) {
            *o = k[0] * p;
        }
        for (j, &c) in k.iter().enumerate().skip(1) {
            let (up, down) = (row(y - j as isize), row(y + j as isize));
            for ((o, &a), &b) in orow.iter_mut().zip(up).zip(down) {
                *o += c * (a + b);
            }
        }
    }
    out
}

// ---------------------------------------------------------------------------
// Gradients
// ---------------------------------------------------------------------------

/// An image gradient: `gx` is the intensity change per pixel to the right,
/// `gy` per pixel downwards, both on the input's intensity scale.
///
/// Every constructor scales its kernel so that an axis-aligned unit step
/// (0 to 1) gives magnitude 1 at the edge, which makes explicit thresholds
/// comparable across operators.
#[derive(Clone, Debug, PartialEq)]
pub struct Gradient {
    /// Horizontal derivative, positive when intensity increases to the right.
    pub gx: GrayF,
    /// Vertical derivative, positive when intensity increases downwards.
    pub gy: GrayF,
}

impl Gradient {
    /// Sobel gradient: `[1 2 1]` smoothing across, `[-1 0 1]` difference
    /// along, divided by 4 (the smoothing sum; the central difference spans
    /// two pixels, so a unit step gives 1 on both pixels beside it). MATLAB
    /// divides by 8, which gives 0.5 for the same step. Cost: ~10 flops per
    /// pixel, two output images, two row buffers.
    pub fn sobel(img: &GrayF) -> Self {
        Self::smoothed_central(img, 2.0)
    }

    /// Prewitt gradient: `[1 1 1]` smoothing, `[-1 0 1]` difference, divided
    /// by 3 so a unit step gives 1. Cost as [`Gradient::sobel`].
    pub fn prewitt(img: &GrayF) -> Self {
        Self::smoothed_central(img, 1.0)
    }

    /// Roberts cross gradient on each 2×2 block, stored at the block's
    /// top-left pixel.
    ///
    /// The two diagonal differences `d1 = p(x,y) − p(x+1,y+1)` and
    /// `d2 = p(x+1,y) − p(x,y+1)` are rotated back to the axes,
    /// `gx = (d2 − d1)/2`, `gy = −(d1 + d2)/2` (the 2×2 averaged forward
    /// differences), so the thinning can use the axis direction; the
    /// magnitude is `√(d1² + d2²)/√2`, i.e. the Roberts magnitude scaled so a
    /// unit step gives 1. Cost: ~8 flops per pixel.
    pub fn roberts(img: &GrayF) -> Self {
        let (w, h) = (img.width(), img.height());
        let mut gx = GrayF::new(w, h);
        let mut gy = GrayF::new(w, h);
        if w == 0 || h == 0 {
            return Gradient { gx, gy };
        }
        let src = img.as_slice();
        for y in 0..h {
            let cur = &src[y * w..(y + 1) * w];
            let yn = (y + 1).min(h - 1);
            let nxt = &src[yn * w..(yn + 1) * w];
            let ox = &mut gx.as_mut_slice()[y * w..(y + 1) * w];
            let oy = &mut gy.as_mut_slice()[y * w..(y + 1) * w];
            // Interior: x + 1 exists.
            for x in 0..w - 1 {
                let (a, b, c, d) = (cur[x], cur[x + 1], nxt[x], nxt[x + 1]);
                ox[x] = 0.5 * ((b - a) + (d - c));
                oy[x] = 0.5 * ((c - a) + (d - b));
            }
            // Last column: replicate, so b = a and d = c.
            let (a, c) = (cur[w - 1], nxt[w - 1]);
            ox[w - 1] = 0.0;
            oy[w - 1] = c - a;
        }
        Gradient { gx, gy }
    }

    /// Shared Sobel/Prewitt body: vertical pass into two row buffers (the
    /// smoothed row `s` and the vertical difference `d`), then horizontal
    /// pass with the borders handled outside the inner loop.
    fn smoothed_central(img: &GrayF, centre: f32) -> Self {
        let (w, h) = (img.width(), img.height());
        let mut gx = GrayF::new(w, h);
        let mut gy = GrayF::new(w, h);
        if w == 0 || h == 0 {
            return Gradient { gx, gy };
        }
        let scale = 1.0 / (2.0 + centre);
        let src = img.as_slice();
        let mut s = vec![0.0f32; w];
        let mut d = vec![0.0f32; w];
        for y in 0..h {
            let (yu, yd) = (y.saturating_sub(1), (y + 1).min(h - 1));
            let up = &src[yu * w..(yu + 1) * w];
            let mid = &src[y * w..(y + 1) * w];
            let dn = &src[yd * w..(yd + 1) * w];
            for (((sv, dv), (&u, &m)), &n) in s
                .iter_mut()
                .zip(d.iter_mut())
                .zip(up.iter().zip(mid))
                .zip(dn)
            {
                *sv = u + centre * m + n;
                *dv = n - u;
            }
            let ox = &mut gx.as_mut_slice()[y * w..(y + 1) * w];
            let oy = &mut gy.as_mut_slice()[y * w..(y + 1) * w];
            if w == 1 {
                ox[0] = 0.0;
                oy[0] = d[0];
                continue;
            }
            for ((o, &l), &r) in ox[1..w - 1].iter_mut().zip(&s[..w - 2]).zip(&s[2..]) {
                *o = (r - l) * scale;
            }
            for (((o, &l), &r), &c) in oy[1..w - 1]
                .iter_mut()
                .zip(&d[..w - 2])
                .zip(&d[2..])
                .zip(&d[1..w - 1])
            {
                *o = (l + centre * c + r) * scale;
            }
            // Replicated borders: the missing neighbour equals the edge pixel.
            ox[0] = (s[1] - s[0]) * scale;
            ox[w - 1] = (s[w - 1] - s[w - 2]) * scale;
            oy[0] = ((1.0 + centre) * d[0] + d[1]) * scale;
            oy[w - 1] = (d[w - 2] + (1.0 + centre) * d[w - 1]) * scale;
        }
        Gradient { gx, gy }
    }

    /// Euclidean magnitude `√(gx² + gy²)`, same units as the components.
    /// Cost: one pass.
    pub fn magnitude(&self) -> GrayF {
        let mut m = GrayF::new(self.gx.width(), self.gx.height());
        for ((o, &x), &y) in m
            .as_mut_slice()
            .iter_mut()
            .zip(self.gx.as_slice())
            .zip(self.gy.as_slice())
        {
            // Not `hypot`: its overflow care costs ~10× and gradients of
            // image intensities cannot overflow.
            *o = (x * x + y * y).sqrt();
        }
        m
    }
}

/// `img` with a one-pixel frame of zeros: neighbour lookups in the
/// suppression loops then need no bounds tests, and "outside" counts as no
/// response, so a border pixel can still be a maximum.
fn pad_zero(img: &GrayF) -> Vec<f32> {
    let (w, h) = (img.width(), img.height());
    let pw = w + 2;
    let mut p = vec![0.0f32; pw * (h + 2)];
    for (y, row) in img.as_slice().chunks_exact(w).enumerate() {
        p[(y + 1) * pw + 1..(y + 1) * pw + 1 + w].copy_from_slice(row);
    }
    p
}

/// MATLAB's automatic threshold for the gradient operators: `√(4 ·
/// mean(mag²))`, i.e. twice the RMS magnitude.
fn auto_threshold(mag: &GrayF) -> f32 {
    let v = mag.as_slice();
    if v.is_empty() {
        return 0.0;
    }
    let mean_sq = v.iter().map(|&m| (m as f64) * (m as f64)).sum::<f64>() / v.len() as f64;
    (4.0 * mean_sq).sqrt() as f32
}

/// Threshold plus MATLAB-style thinning: a pixel survives when its magnitude
/// is positive, at least `threshold`, and a local maximum along the dominant
/// gradient axis (left/right when `|gx| ≥ |gy|`, else up/down). Ties keep
/// the later pixel of a plateau (`m ≥ previous`, `m > next`), so a perfect
/// step, whose two flanking pixels have equal magnitude, gives a 1-pixel
/// line where MATLAB's strict test would give none.
fn threshold_and_thin(g: &Gradient, threshold: Option<f32>) -> Bitmap {
    let (w, h) = (g.gx.width(), g.gx.height());
    let mut out = Bitmap::new(w, h);
    if w == 0 || h == 0 {
        return out;
    }
    let mag = g.magnitude();
    let thr = threshold.unwrap_or_else(|| auto_threshold(&mag));
    let pm = pad_zero(&mag);
    let pw = w + 2;
    let (gx, gy) = (g.gx.as_slice(), g.gy.as_slice());
    let bits = out.as_mut_slice();
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            let pi = (y + 1) * pw + x + 1;
            let m = pm[pi];
            if !(m > 0.0 && m >= thr) {
                continue;
            }
            let (prev, next) = if gx[i].abs() >= gy[i].abs() {
                (pm[pi - 1], pm[pi + 1])
            } else {
                (pm[pi - pw], pm[pi + pw])
            };
            bits[i] = m >= prev && m > next;
        }
    }
    out
}

/// Sobel edges: gradient magnitude (unit step → 1, see [`Gradient::sobel`])
/// at least `threshold`, thinned to local maxima along the dominant axis.
///
/// `threshold` is in intensity units per pixel; `None` picks MATLAB's
/// automatic threshold `√(4 · mean(mag²))` (twice the RMS magnitude), which
/// adapts to contrast. Cost: O(pixels), about 30 flops and four float images.
pub fn sobel(img: &GrayF, threshold: Option<f32>) -> Bitmap {
    threshold_and_thin(&Gradient::sobel(img), threshold)
}

/// Prewitt edges; as [`sobel`] with the Prewitt kernel ([`Gradient::prewitt`]).
pub fn prewitt(img: &GrayF, threshold: Option<f32>) -> Bitmap {
    threshold_and_thin(&Gradient::prewitt(img), threshold)
}

/// Roberts edges; as [`sobel`] with the Roberts cross ([`Gradient::roberts`]),
/// which has no smoothing and so is the most noise-sensitive of the three.
/// The edge is marked at the top-left pixel of the 2×2 block.
pub fn roberts(img: &GrayF, threshold: Option<f32>) -> Bitmap {
    threshold_and_thin(&Gradient::roberts(img), threshold)
}

// ---------------------------------------------------------------------------
// Laplacian of Gaussian
// ---------------------------------------------------------------------------

/// Laplacian of Gaussian: [`gaussian_blur`] with `sigma` (pixels), then the
/// 5-point Laplacian `L = N + S + E + W − 4·C` with replicated borders.
///
/// Not scale-normalised (no σ² factor): only its sign and its values
/// relative to its own maximum are used. Negative on the bright side of an
/// edge. Cost: the blur plus 5 flops per pixel.
pub fn laplacian_of_gaussian(img: &GrayF, sigma: f32) -> GrayF {
    let (w, h) = (img.width(), img.height());
    let mut lap = GrayF::new(w, h);
    if w == 0 || h == 0 {
        return lap;
    }
    let b = gaussian_blur(img, sigma);
    let src = b.as_slice();
    for y in 0..h {
        let (yu, yd) = (y.saturating_sub(1), (y + 1).min(h - 1));
        let up = &src[yu * w..(yu + 1) * w];
        let mid = &src[y * w..(y + 1) * w];
        let dn = &src[yd * w..(yd + 1) * w];
        let out = &mut lap.as_mut_slice()[y * w..(y + 1) * w];
        if w == 1 {
            out[0] = up[0] + dn[0] - 2.0 * mid[0];
            continue;
        }
        for (((((o, &u), &d), &l), &r), &c) in out[1..w - 1]
            .iter_mut()
            .zip(&up[1..w - 1])
            .zip(&dn[1..w - 1])
            .zip(&mid[..w - 2])
            .zip(&mid[2..])
            .zip(&mid[1..w - 1])
        {
            *o = u + d + l + r - 4.0 * c;
        }
        // Replicated borders: the missing neighbour is the pixel itself.
        out[0] = up[0] + dn[0] + mid[1] - 3.0 * mid[0];
        out[w - 1] = up[w - 1] + dn[w - 1] + mid[w - 2] - 3.0 * mid[w - 1];
    }
    lap
}

/// True when `a` and `b` have strictly opposite signs.
#[inline]
fn opposite(a: f32, b: f32) -> bool {
    ((a > 0.0) & (b < 0.0)) | ((a < 0.0) & (b > 0.0))
}

/// Laplacian-of-Gaussian edges: zero crossings of
/// [`laplacian_of_gaussian`]`(img, sigma)` with a large enough slope.
///
/// For each pixel `p` and its right and its lower neighbour `q`: when `L`
/// has opposite signs at `p` and `q` and `|L(p) − L(q)| ≥ slope_threshold ·
/// max|L|`, the one of the two with the smaller `|L|` (the one nearer the
/// zero; `p` on a tie) is an edge. As in MATLAB, a pixel where `L` is exactly
/// 0 is an edge when its left and right (or upper and lower) neighbours
/// have opposite signs and differ by the same threshold.
///
/// `sigma` is in pixels; `slope_threshold` is relative to the maximum
/// `|L|`, in `0..=1` (0 keeps every sign change; [`EdgeParams`] uses 0.02).
/// A flat image (max `|L|` ≤ 1e-6) has no edges. Cost: the blur plus
/// O(pixels).
pub fn log_edges(img: &GrayF, sigma: f32, slope_threshold: f32) -> Bitmap {
    let (w, h) = (img.width(), img.height());
    let mut out = Bitmap::new(w, h);
    if w == 0 || h == 0 {
        return out;
    }
    let lap = laplacian_of_gaussian(img, sigma);
    let max = lap.max_abs();
    if max <= FLAT {
        return out;
    }
    let thr = slope_threshold * max;
    let l = lap.as_slice();
    let bits = out.as_mut_slice();
    // Branch-free (`&`, `|` on bools): sign changes in textured regions are
    // unpredictable, and mispredictions dominated this loop.
    let crossing = |a: f32, b: f32| opposite(a, b) & ((a - b).abs() >= thr);
    // Marks `out[k]` where `a[k]`, `b[k]` cross and the `out` side is the
    // nearer to zero (`a` on a tie). Called once per side, so every loop
    // writes one slice and vectorises.
    let mark = |a: &[f32], b: &[f32], out: &mut [bool], a_side: bool| {
        for ((o, &x), &y) in out.iter_mut().zip(a).zip(b) {
            *o |= crossing(x, y) & ((x.abs() <= y.abs()) == a_side);
        }
    };
    for y in 0..h {
        let row = y * w;
        // Each pixel with its right neighbour.
        let (a, b) = (&l[row..row + w - 1], &l[row + 1..row + w]);
        mark(a, b, &mut bits[row..row + w - 1], true);
        mark(a, b, &mut bits[row + 1..row + w], false);
        // Each pixel with its lower neighbour.
        if y + 1 < h {
            let (a, b) = (&l[row..row + w], &l[row + w..row + 2 * w]);
            mark(a, b, &mut bits[row..row + w], true);
            mark(a, b, &mut bits[row + w..row + 2 * w], false);
        }
    }
    // Exact zeros between opposite signs: the crossing lies on the pixel.
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            if l[i] != 0.0 {
                continue;
            }
            let horizontal = x > 0 && x + 1 < w && crossing(l[i - 1], l[i + 1]);
            let vertical = y > 0 && y + 1 < h && crossing(l[i - w], l[i + w]);
            bits[i] |= horizontal | vertical;
        }
    }
    out
}

// ---------------------------------------------------------------------------
// Canny
// ---------------------------------------------------------------------------

/// Canny edges: [`gaussian_blur`] with `sigma` (pixels), Sobel gradient
/// ([`Gradient::sobel`], so a unit step gives about `1/(σ√(2π))` after the
/// blur; the scale cancels because the thresholds are relative),
/// non-maximum suppression across the gradient direction quantised to 0°,
/// 45°, 90° or 135°, then hysteresis with 8-connectivity.
///
/// `low` and `high` are relative to the maximum gradient magnitude of the
/// image, in `0..=1` like MATLAB's `[low high]`: a suppressed maximum with
/// magnitude `≥ high · max` is strong, one `≥ low · max` is kept when it is
/// 8-connected to a strong pixel through such pixels. `low` above `high`
/// is lowered to `high`. A flat image (max magnitude ≤ 1e-6) has no edges.
///
/// Cost: the blur, the gradient, and O(pixels) for suppression and
/// hysteresis (explicit stack, never recursion); about six whole-image
/// buffers.
pub fn canny(img: &GrayF, sigma: f32, low: f32, high: f32) -> Bitmap {
    canny_scaled(img, sigma, low, high, |max| max)
}

/// [`canny`] with thresholds that are not relative to the image's largest
/// gradient but steps: `low` and `high` are the intensity steps (in the
/// image's units) whose blurred edge just passes, so the same contrast is
/// an edge in every photo whatever else it holds.
pub fn canny_steps(img: &GrayF, sigma: f32, low: f32, high: f32) -> Bitmap {
    // A unit step blurred by σ has a peak Sobel gradient of 1/(σ√(2π)).
    let unit = 1.0 / (sigma.max(1e-3) * (2.0 * std::f32::consts::PI).sqrt());
    canny_scaled(img, sigma, low, high, |_| unit)
}

/// The body of [`canny`]: `scale(max)` turns the thresholds into gradient
/// magnitudes, given the largest one.
fn canny_scaled(
    img: &GrayF,
    sigma: f32,
    low: f32,
    high: f32,
    scale: impl Fn(f32) -> f32,
) -> Bitmap {
    let (w, h) = (img.width(), img.height());
    let mut out = Bitmap::new(w, h);
    if w == 0 || h == 0 {
        return out;
    }
    let g = Gradient::sobel(&gaussian_blur(img, sigma));
    let mag = g.magnitude();
    let max = mag.max_abs();
    if max <= FLAT {
        return out;
    }
    let hi = high * scale(max);
    let lo = low.min(high) * scale(max);

    // Suppression, writing a padded state map: 0 = not an edge, 1 = weak
    // candidate, 2 = edge. The zero frame stops the hysteresis walk at the
    // border without bounds tests.
    const WEAK: u8 = 1;
    const EDGE: u8 = 2;
    let pm = pad_zero(&mag);
    let pw = w + 2;
    let mut state = vec![0u8; pm.len()];
    let mut stack = Vec::new();
    let (gx, gy) = (g.gx.as_slice(), g.gy.as_slice());
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            let pi = (y + 1) * pw + x + 1;
            let m = pm[pi];
            if !(m > 0.0 && m >= lo) {
                continue;
            }
            let (ax, ay) = (gx[i].abs(), gy[i].abs());
            // Offset to the neighbour along the gradient (y down).
            let step = if ay <= ax * TAN_22_5 {
                1
            } else if ay >= ax * TAN_67_5 {
                pw
            } else if (gx[i] > 0.0) == (gy[i] > 0.0) {
                pw + 1
            } else {
                pw - 1
            };
            // Strict on one side, loose on the other, so a two-pixel plateau
            // (a symmetric step) keeps exactly one pixel, as OpenCV does.
            if m > pm[pi - step] && m >= pm[pi + step] {
                if m >= hi {
                    state[pi] = EDGE;
                    stack.push(pi);
                } else {
                    state[pi] = WEAK;
                }
            }
        }
    }

    while let Some(pi) = stack.pop() {
        for n in [
            pi - pw - 1,
            pi - pw,
            pi - pw + 1,
            pi - 1,
            pi + 1,
            pi + pw - 1,
            pi + pw,
            pi + pw + 1,
        ] {
            if state[n] == WEAK {
                state[n] = EDGE;
                stack.push(n);
            }
        }
    }

    let bits = out.as_mut_slice();
    for y in 0..h {
        let srow = &state[(y + 1) * pw + 1..(y + 1) * pw + 1 + w];
        for (b, &s) in bits[y * w..(y + 1) * w].iter_mut().zip(srow) {
            *b = s == EDGE;
        }
    }
    out
}

// ---------------------------------------------------------------------------
// Dispatch
// ---------------------------------------------------------------------------

/// The edge operators offered, named as in the paper's comparison (MATLAB's
/// `edge` methods) plus the union of LoG and Canny.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EdgeOperator {
    /// [`sobel`] with thinning.
    Sobel,
    /// [`prewitt`] with thinning.
    Prewitt,
    /// [`roberts`] with thinning.
    Roberts,
    /// [`log_edges`], zero crossings of the Laplacian of Gaussian.
    Log,
    /// [`canny`].
    Canny,
    /// Union of [`log_edges`] and [`canny`]: LoG adds the faint fine lines,
    /// Canny the clean long contours.
    LogCanny,
    /// The coherent lines of the flow-based difference of Gaussians
    /// ([`super::flow`], reference settings): lines, not edges, so a dark
    /// crease is one line rather than its two sides.
    Fdog,
}

impl EdgeOperator {
    /// Every operator, in a stable order.
    pub const ALL: [EdgeOperator; 7] = [
        EdgeOperator::Sobel,
        EdgeOperator::Prewitt,
        EdgeOperator::Roberts,
        EdgeOperator::Log,
        EdgeOperator::Canny,
        EdgeOperator::LogCanny,
        EdgeOperator::Fdog,
    ];

    /// The lowercase name: "sobel", "prewitt", "roberts", "log", "canny",
    /// "log+canny" or "fdog".
    pub fn name(&self) -> &'static str {
        match self {
            EdgeOperator::Sobel => "sobel",
            EdgeOperator::Prewitt => "prewitt",
            EdgeOperator::Roberts => "roberts",
            EdgeOperator::Log => "log",
            EdgeOperator::Canny => "canny",
            EdgeOperator::LogCanny => "log+canny",
            EdgeOperator::Fdog => "fdog",
        }
    }

    /// The operator called `s` (as [`EdgeOperator::name`] gives, any case,
    /// surrounding whitespace ignored), or `None`.
    pub fn from_name(s: &str) -> Option<Self> {
        let s = s.trim();
        Self::ALL
            .into_iter()
            .find(|op| op.name().eq_ignore_ascii_case(s))
    }
}

/// Parameters of every operator, for [`detect`].
///
/// The defaults are for the facial windows after their ×2 enlargement, so
/// the sigmas are in enlarged pixels.
#[derive(Clone, Debug, PartialEq)]
pub struct EdgeParams {
    /// Sobel/Prewitt/Roberts magnitude threshold, in intensity units per
    /// pixel on `0..=1` input (a unit step gives 1), typically `0..=1`;
    /// `None` (default) is MATLAB's automatic `√(4 · mean(mag²))`.
    pub gradient_threshold: Option<f32>,
    /// LoG Gaussian standard deviation in pixels, > 0; default 2.0.
    pub log_sigma: f32,
    /// LoG zero-crossing slope threshold relative to max `|L|`, `0..=1`;
    /// default 0.05: at 0.02 (the peers' benchmark setting) skin grain in
    /// an enlarged window becomes a maze of short loops, at 0.05 the
    /// creases under an eye remain and most of the grain is gone.
    pub log_slope: f32,
    /// Canny Gaussian standard deviation in pixels, > 0; default 1.5.
    pub canny_sigma: f32,
    /// Canny low hysteresis threshold relative to the maximum gradient,
    /// `0..=high`; default 0.08.
    pub canny_low: f32,
    /// Canny high hysteresis threshold relative to the maximum gradient,
    /// `low..=1`; default 0.2.
    pub canny_high: f32,
}

impl Default for EdgeParams {
    fn default() -> Self {
        EdgeParams {
            gradient_threshold: None,
            log_sigma: 2.0,
            log_slope: 0.05,
            canny_sigma: 1.5,
            canny_low: 0.08,
            canny_high: 0.2,
        }
    }
}

/// Runs operator `op` on `img` with `params`; the map has the size of
/// `img`. Cost: that of the operator ([`EdgeOperator::LogCanny`] runs both;
/// [`EdgeOperator::Fdog`] the flow and FDoG, about 100 multiply-adds and
/// 30 samples per pixel).
pub fn detect(img: &GrayF, op: EdgeOperator, params: &EdgeParams) -> Bitmap {
    match op {
        EdgeOperator::Sobel => sobel(img, params.gradient_threshold),
        EdgeOperator::Prewitt => prewitt(img, params.gradient_threshold),
        EdgeOperator::Roberts => roberts(img, params.gradient_threshold),
        EdgeOperator::Log => log_edges(img, params.log_sigma, params.log_slope),
        EdgeOperator::Canny => canny(img, params.canny_sigma, params.canny_low, params.canny_high),
        EdgeOperator::LogCanny => {
            let mut e = log_edges(img, params.log_sigma, params.log_slope);
            e.union_with(&canny(
                img,
                params.canny_sigma,
                params.canny_low,
                params.canny_high,
            ));
            e
        }
        EdgeOperator::Fdog => {
            use super::flow::{fdog_lines, flow_dog, tangent_flow, FdogParams, FlowParams};
            let p = FdogParams::default();
            let flow = tangent_flow(img, &FlowParams::default());
            fdog_lines(&flow_dog(img, &flow, &p), p.tau)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const STEP_X: usize = 16;

    /// 0 left of column `STEP_X`, 1 from it on.
    fn step(w: usize, h: usize) -> GrayF {
        GrayF::from_fn(w, h, |x, _| if x >= STEP_X { 1.0 } else { 0.0 })
    }

    /// Every row has an edge pixel within ±1 of the step (between columns
    /// 15 and 16), and none is farther.
    fn assert_step_line(e: &Bitmap, what: &str) {
        let near = |x: usize| (STEP_X - 2..=STEP_X + 1).contains(&x);
        for (x, y) in e.ink_pixels() {
            assert!(near(x), "{what}: stray edge at ({x},{y})");
        }
        for y in 0..e.height() {
            assert!(
                (0..e.width()).any(|x| e.get(x, y)),
                "{what}: row {y} has no edge"
            );
        }
    }

    #[test]
    fn gradients_give_one_on_a_unit_step() {
        let img = step(32, 8);
        for (name, g) in [
            ("sobel", Gradient::sobel(&img)),
            ("prewitt", Gradient::prewitt(&img)),
            ("roberts", Gradient::roberts(&img)),
        ] {
            let m = g.magnitude();
            assert!((m.max_abs() - 1.0).abs() < 1e-6, "{name}: {}", m.max_abs());
            assert!(g.gy.max_abs() < 1e-6, "{name}");
        }
    }

    #[test]
    fn vertical_step_found_by_every_operator() {
        let img = step(32, 24);
        let p = EdgeParams::default();
        for op in EdgeOperator::ALL {
            let e = detect(&img, op, &p);
            assert_step_line(&e, op.name());
        }
        // Thinning makes the gradient operators one pixel wide here.
        for op in [
            EdgeOperator::Sobel,
            EdgeOperator::Prewitt,
            EdgeOperator::Roberts,
            EdgeOperator::Canny,
        ] {
            assert_eq!(detect(&img, op, &p).count_ink(), 24, "{}", op.name());
        }
        assert_step_line(&sobel(&img, Some(0.5)), "sobel 0.5");
        assert_eq!(sobel(&img, Some(1.5)).count_ink(), 0);
    }

    #[test]
    fn horizontal_step_found() {
        let img = GrayF::from_fn(20, 32, |_, y| if y >= STEP_X { 0.8 } else { 0.1 });
        for op in EdgeOperator::ALL {
            let e = detect(&img, op, &EdgeParams::default());
            for (x, y) in e.ink_pixels() {
                assert!(
                    (STEP_X - 2..=STEP_X + 1).contains(&y),
                    "{} at ({x},{y})",
                    op.name()
                );
            }
            for x in 0..20 {
                assert!((0..32).any(|y| e.get(x, y)), "{} column {x}", op.name());
            }
        }
    }

    #[test]
    fn constant_image_has_no_edges() {
        let img = GrayF::from_fn(30, 20, |_, _| 0.37);
        let mut p = EdgeParams::default();
        for op in EdgeOperator::ALL {
            assert_eq!(detect(&img, op, &p).count_ink(), 0, "{}", op.name());
        }
        // Zero thresholds must not turn "0 ≥ 0" into edges.
        p.gradient_threshold = Some(0.0);
        p.log_slope = 0.0;
        p.canny_low = 0.0;
        p.canny_high = 0.0;
        for op in EdgeOperator::ALL {
            assert_eq!(
                detect(&img, op, &p).count_ink(),
                0,
                "{} zero thresholds",
                op.name()
            );
        }
    }

    fn disc() -> GrayF {
        GrayF::from_fn(64, 64, |x, y| {
            let (dx, dy) = (x as f32 - 32.0, y as f32 - 32.0);
            if dx * dx + dy * dy <= 400.0 {
                1.0
            } else {
                0.0
            }
        })
    }

    fn radius(x: usize, y: usize) -> f32 {
        (x as f32 - 32.0).hypot(y as f32 - 32.0)
    }

    #[test]
    fn disc_canny_on_the_circle_and_closed() {
        let p = EdgeParams::default();
        let e = canny(&disc(), p.canny_sigma, p.canny_low, p.canny_high);
        assert!(e.count_ink() > 100);
        let mut covered = [false; 360];
        for (x, y) in e.ink_pixels() {
            let r = radius(x, y);
            assert!((r - 20.0).abs() <= 1.5, "canny pixel ({x},{y}) at r = {r}");
            // Each pixel covers its own angular width (±0.75 px of arc), so
            // a contiguous 8-connected ring covers every degree.
            let a = (y as f32 - 32.0).atan2(x as f32 - 32.0).to_degrees();
            let half = (0.75 / r).to_degrees();
            let mut d = (a - half).ceil() as i32;
            while d as f32 <= a + half {
                covered[d.rem_euclid(360) as usize] = true;
                d += 1;
            }
        }
        let n = covered.iter().filter(|&&c| c).count();
        assert!(n >= 324, "canny covers only {n} of 360 degrees");
    }

    #[test]
    fn disc_log_on_the_circle() {
        let p = EdgeParams::default();
        let e = log_edges(&disc(), p.log_sigma, p.log_slope);
        assert!(e.count_ink() > 100);
        for (x, y) in e.ink_pixels() {
            let r = radius(x, y);
            assert!((r - 20.0).abs() <= 2.0, "log pixel ({x},{y}) at r = {r}");
        }
    }

    #[test]
    fn hysteresis_keeps_only_weak_edges_connected_to_strong() {
        // A strong step at x = 10 and an isolated weak one (10 % contrast) at
        // x = 30.
        let img = GrayF::from_fn(40, 30, |x, _| match x {
            0..=9 => 0.0,
            10..=29 => 1.0,
            _ => 1.1,
        });
        let e = canny(&img, 1.5, 0.05, 0.2);
        assert!(e.ink_pixels().all(|(x, _)| (8..=11).contains(&x)));
        assert!(e.count_ink() >= 30);
        let e = canny(&img, 1.5, 0.05, 0.08);
        assert!(e.ink_pixels().any(|(x, _)| (28..=31).contains(&x)));

        // A long step whose contrast fades towards the bottom: only its top
        // is strong, the rest survives through 8-connected weak pixels.
        let (w, h) = (24, 400);
        let img = GrayF::from_fn(w, h, |x, y| {
            let c = 1.0 - 0.85 * y as f32 / h as f32;
            if x >= 12 {
                c
            } else {
                0.0
            }
        });
        let e = canny(&img, 1.0, 0.1, 0.9);
        for y in 2..h - 2 {
            assert!((10..=13).any(|x| e.get(x, y)), "row {y} lost");
        }
    }

    #[test]
    fn blur_preserves_impulse_sum_and_constants() {
        let mut img = GrayF::new(41, 41);
        img.set(20, 20, 1.0);
        for sigma in [0.5, 1.0, 2.0, 4.5] {
            let b = gaussian_blur(&img, sigma);
            let sum: f32 = b.as_slice().iter().sum();
            assert!((sum - 1.0).abs() < 1e-4, "sigma {sigma}: sum {sum}");
            assert!((b.get(19, 20) - b.get(21, 20)).abs() < 1e-7);
            assert!((b.get(20, 19) - b.get(20, 21)).abs() < 1e-7);
        }
        let c = GrayF::from_fn(13, 7, |_, _| 0.6);
        for sigma in [0.3, 1.5, 3.0, 50.0] {
            let b = gaussian_blur(&c, sigma);
            assert!(
                b.as_slice().iter().all(|&v| (v - 0.6).abs() < 1e-5),
                "sigma {sigma}"
            );
        }
        for sigma in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            assert_eq!(gaussian_blur(&img, sigma), img);
        }
        // Subnormal sigma: an identity kernel, not NaN.
        assert_eq!(gaussian_blur(&img, 1e-40), img);
    }

    #[test]
    fn degenerate_sizes_do_not_panic() {
        let p = EdgeParams::default();
        for (w, h) in [(0, 0), (0, 3), (3, 0), (1, 1), (1, 5), (5, 1), (2, 2)] {
            let img = GrayF::from_fn(w, h, |x, y| ((x + y) % 2) as f32);
            for op in EdgeOperator::ALL {
                let e = detect(&img, op, &p);
                assert_eq!((e.width(), e.height()), (w, h));
            }
            let b = gaussian_blur(&img, 2.0);
            assert_eq!((b.width(), b.height()), (w, h));
            let l = laplacian_of_gaussian(&img, 2.0);
            assert_eq!((l.width(), l.height()), (w, h));
        }
        let one = GrayF::from_fn(1, 1, |_, _| 0.5);
        for op in EdgeOperator::ALL {
            assert_eq!(detect(&one, op, &p).count_ink(), 0);
        }
    }

    #[test]
    fn names_round_trip() {
        for op in EdgeOperator::ALL {
            assert_eq!(EdgeOperator::from_name(op.name()), Some(op));
            assert_eq!(EdgeOperator::from_name(&op.name().to_uppercase()), Some(op));
        }
        assert_eq!(
            EdgeOperator::from_name("Log+Canny"),
            Some(EdgeOperator::LogCanny)
        );
        assert_eq!(EdgeOperator::from_name("scharr"), None);
        assert_eq!(EdgeOperator::from_name(""), None);
    }

    proptest! {
        #[test]
        fn detect_never_panics(
            (w, h, data) in (1usize..12, 1usize..12).prop_flat_map(|(w, h)| {
                (Just(w), Just(h), proptest::collection::vec(0.0f32..=1.0, w * h))
            }),
            thr in proptest::option::of(0.0f32..2.0),
            log_sigma in 0.0f32..5.0,
            log_slope in 0.0f32..1.0,
            canny_sigma in 0.0f32..5.0,
            canny_low in 0.0f32..1.0,
            canny_high in 0.0f32..1.0,
        ) {
            let img = GrayF::from_fn(w, h, |x, y| data[y * w + x]);
            let params = EdgeParams { gradient_threshold: thr, log_sigma, log_slope, canny_sigma, canny_low, canny_high };
            for op in EdgeOperator::ALL {
                let e = detect(&img, op, &params);
                prop_assert_eq!((e.width(), e.height()), (w, h));
                let e = detect(&img, op, &EdgeParams::default());
                prop_assert_eq!((e.width(), e.height()), (w, h));
            }
        }
    }
}
