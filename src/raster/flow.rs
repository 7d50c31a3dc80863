//! Coherent lines: the edge tangent flow (ETF) and the flow-based
//! difference of Gaussians (FDoG) of Kang, Lee and Chui, "Coherent Line
//! Drawing", NPAR 2007.
//!
//! The ETF is a field of unit tangents along the image's edges: the Sobel
//! gradient turned by 90°, then smoothed by a filter that weighs each
//! neighbour by how much stronger its edge is (`w_m`) and how well it is
//! aligned (`w_d`), flipping neighbours that point the other way (`φ`).
//! The FDoG then takes a 1-D difference of Gaussians *across* the flow at
//! each pixel and averages that response *along* the flow's streamline, so
//! a line is reinforced by its own continuation while noise, which has no
//! coherent direction, averages away. The result is long, smooth, unbroken
//! lines: the look of a pen drawing rather than of an edge map.
//!
//! No crate implements it, and it is the heart of the portrait's look, so
//! it is written here, with the reference formulas and defaults
//! (σc = 1, σs = 1.6 σc, ρ = 0.99, σm = 3, τ = 0.5, μ = 5, two ETF passes).
//! Two details decide whether it works at all, and both follow Kang's
//! released code: the DoG runs on 8-bit grey levels (the tanh threshold is
//! not scale-free: on `0..=1` intensities nothing would pass it), and the
//! streamline flips a tangent that would turn it back, since after
//! refinement neighbouring tangents often point opposite ways.
//!
//! The ETF filter here is separable (a horizontal pass, then a vertical
//! one, as in Kang's code) unless [`FlowParams::separable`] is off; the unit
//! test `separable_flow_is_close_to_the_disc` measures how close the two
//! are. Cost at 1024²: see `benches/analysis.rs`.

use rayon::prelude::*;

use super::edges::Gradient;
use super::{Bitmap, GrayF};

/// A field of unit edge tangents with the normalised gradient magnitude,
/// one per pixel. A tangent is `(0, 0)` where the image is flat.
#[derive(Clone, Debug, PartialEq)]
pub struct TangentFlow {
    width: usize,
    height: usize,
    tx: Vec<f32>,
    ty: Vec<f32>,
    mag: Vec<f32>,
}

impl TangentFlow {
    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The unit tangent at `(x, y)`, or `(0, 0)` where the image is flat.
    /// Its sign is arbitrary: a tangent and its opposite are the same flow.
    #[inline]
    pub fn tangent(&self, x: usize, y: usize) -> [f32; 2] {
        let i = y * self.width + x;
        [self.tx[i], self.ty[i]]
    }

    /// The gradient magnitude at `(x, y)` divided by the image's largest,
    /// `0..=1`.
    #[inline]
    pub fn magnitude(&self, x: usize, y: usize) -> f32 {
        self.mag[y * self.width + x]
    }
}

/// Settings of the edge tangent flow.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlowParams {
    /// Radius μ of the smoothing neighbourhood, pixels (reference 5).
    pub radius: usize,
    /// Number of refinement passes (reference 2–3).
    pub iterations: usize,
    /// A horizontal pass then a vertical one per iteration, instead of the
    /// whole disc: `2(2μ + 1)` neighbours per pixel instead of about πμ².
    pub separable: bool,
}

impl Default for FlowParams {
    fn default() -> Self {
        FlowParams {
            radius: 5,
            iterations: 2,
            separable: true,
        }
    }
}

/// `tanh` for the `w_m` weight, whose argument is a difference of
/// normalised magnitudes and so lies in `-1..=1`: an odd polynomial of
/// degree 7 fitted there by least squares, within 10⁻⁴ of `tanh`, with no
/// division, so the filter's inner loop vectorises.
#[inline(always)]
fn tanh_unit(x: f32) -> f32 {
    let x2 = x * x;
    x * (0.999_749_6 + x2 * (-0.329_458_1 + x2 * (0.116_770_5 - 0.025_551_2 * x2)))
}

/// The edge tangent flow of `img` (any intensity scale). Cost: the Sobel
/// gradient plus `iterations × neighbours` multiply-adds per pixel, with
/// `neighbours = 2(2μ + 1)` when separable (22 at μ = 5); two padded
/// copies of its three `f32` planes as scratch.
pub fn tangent_flow(img: &GrayF, params: &FlowParams) -> TangentFlow {
    let (w, h) = (img.width(), img.height());
    let g = Gradient::sobel(img);
    let n = w * h;
    let (mut tx, mut ty, mut mag) = (vec![0.0f32; n], vec![0.0f32; n], vec![0.0f32; n]);
    let mut max = 0.0f32;
    for i in 0..n {
        let (gx, gy) = (g.gx.as_slice()[i], g.gy.as_slice()[i]);
        let m = (gx * gx + gy * gy).sqrt();
        max = max.max(m);
        mag[i] = m;
        if m > 0.0 {
            // The gradient turned by +90°: (gx, gy) → (−gy, gx).
            tx[i] = -gy / m;
            ty[i] = gx / m;
        }
    }
    if max > 0.0 {
        mag.iter_mut().for_each(|m| *m /= max);
    }
    let mut flow = TangentFlow {
        width: w,
        height: h,
        tx,
        ty,
        mag,
    };
    let r = params.radius as isize;
    if w == 0 || h == 0 || r == 0 {
        return flow;
    }
    let offsets: Vec<Vec<(isize, isize)>> = if params.separable {
        vec![
            (-r..=r).map(|d| (d, 0)).collect(),
            (-r..=r).map(|d| (0, d)).collect(),
        ]
    } else {
        let disc = (-r..=r)
            .flat_map(|dy| (-r..=r).map(move |dx| (dx, dy)))
            .filter(|&(dx, dy)| dx * dx + dy * dy < r * r)
            .collect();
        vec![disc]
    };
    // Each pass reads one padded copy and writes the other's inside, so the
    // tangents are copied in and out once, not once a pass.
    let mut src = Padded::new(&flow, params.radius);
    let mut dst = src.clone();
    for _ in 0..params.iterations {
        for offs in &offsets {
            refine(&src, offs, &mut dst);
            std::mem::swap(&mut src, &mut dst);
        }
    }
    src.store(&mut flow);
    flow
}

/// Pixels the ETF filter handles together: a fixed count, so its inner
/// loop has a known length and vectorises.
const BLOCK: usize = 32;

/// The tangents and magnitudes with a frame of zeros `r` wide (and wider
/// on the right, to a whole number of blocks), so the filter's neighbour
/// lookups need no bounds tests; a zero tangent outside contributes
/// nothing.
#[derive(Clone)]
struct Padded {
    w: usize,
    h: usize,
    r: usize,
    stride: usize,
    tx: Vec<f32>,
    ty: Vec<f32>,
    mag: Vec<f32>,
}

impl Padded {
    fn new(f: &TangentFlow, r: usize) -> Self {
        let (w, h) = (f.width, f.height);
        let stride = w.div_ceil(BLOCK) * BLOCK + 2 * r;
        let n = stride * (h + 2 * r);
        let mut p = Padded {
            w,
            h,
            r,
            stride,
            tx: vec![0.0; n],
            ty: vec![0.0; n],
            mag: vec![0.0; n],
        };
        for y in 0..h {
            let at = p.row(y);
            let src = y * w..(y + 1) * w;
            p.tx[at..at + w].copy_from_slice(&f.tx[src.clone()]);
            p.ty[at..at + w].copy_from_slice(&f.ty[src.clone()]);
            p.mag[at..at + w].copy_from_slice(&f.mag[src]);
        }
        p
    }

    /// The index of the first pixel of row `y`.
    fn row(&self, y: usize) -> usize {
        (y + self.r) * self.stride + self.r
    }

    /// The tangents back into `f`, which they were made from.
    fn store(&self, f: &mut TangentFlow) {
        let w = self.w;
        for y in 0..self.h {
            let at = self.row(y);
            f.tx[y * w..(y + 1) * w].copy_from_slice(&self.tx[at..at + w]);
            f.ty[y * w..(y + 1) * w].copy_from_slice(&self.ty[at..at + w]);
        }
    }

    /// The block of `BLOCK` values of each plane starting at index `at`.
    #[inline(always)]
    fn block(&self, at: usize) -> [&[f32; BLOCK]; 3] {
        fn get(v: &[f32], at: usize) -> &[f32; BLOCK] {
            v[at..at + BLOCK].try_into().expect("a block is BLOCK long")
        }
        [get(&self.tx, at), get(&self.ty, at), get(&self.mag, at)]
    }
}

/// One pass of Kang's filter over the neighbours `offsets`, from `src`
/// into the inside of `dst` (the same size; its frame stays zero):
/// `t′(x) = normalise(Σ φ t(y) w_m w_d)` with `φ·w_d = t(x)·t(y)` and
/// `w_m = ½(1 + tanh(ĝ(y) − ĝ(x)))` (the ½ cancels in the normalisation).
/// A block of pixels at a time, one neighbour offset at a time over the
/// whole block, so the inner loops run over fixed-length arrays and
/// vectorise; rows run in parallel.
fn refine(src: &Padded, offsets: &[(isize, isize)], dst: &mut Padded) {
    let (w, stride) = (src.w, src.stride);
    let deltas: Vec<isize> = offsets
        .iter()
        .map(|&(dx, dy)| dy * stride as isize + dx)
        .collect();
    let first = src.row(0);
    let rows = dst.tx[first..]
        .par_chunks_mut(stride)
        .zip(dst.ty[first..].par_chunks_mut(stride))
        .take(src.h);
    rows.enumerate().for_each(|(y, (otx, oty))| {
        let c = src.row(y);
        for x0 in (0..w).step_by(BLOCK) {
            let at = c + x0;
            let [ctx, cty, cg] = src.block(at);
            let (mut sx, mut sy) = ([0.0f32; BLOCK], [0.0f32; BLOCK]);
            for &d in &deltas {
                let [utx, uty, ug] = src.block((at as isize + d) as usize);
                for i in 0..BLOCK {
                    let wgt =
                        (ctx[i] * utx[i] + cty[i] * uty[i]) * (1.0 + tanh_unit(ug[i] - cg[i]));
                    sx[i] += wgt * utx[i];
                    sy[i] += wgt * uty[i];
                }
            }
            for i in 0..BLOCK {
                let len = (sx[i] * sx[i] + sy[i] * sy[i]).sqrt();
                // A zero tangent stays zero; a cancelled sum keeps its direction.
                let turn = len > 1e-12;
                sx[i] = if turn { sx[i] / len } else { ctx[i] };
                sy[i] = if turn { sy[i] / len } else { cty[i] };
            }
            let n = BLOCK.min(w - x0);
            otx[x0..x0 + n].copy_from_slice(&sx[..n]);
            oty[x0..x0 + n].copy_from_slice(&sy[..n]);
        }
    });
}

/// Settings of the flow-based DoG; the defaults are the reference's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FdogParams {
    /// σc, the centre Gaussian across the flow, pixels (σs = 1.6 σc).
    pub sigma_c: f32,
    /// σm, the Gaussian along the flow, pixels.
    pub sigma_m: f32,
    /// ρ, the weight of the surround Gaussian (noise sensitivity).
    pub rho: f32,
    /// τ, the threshold on `1 + tanh(H)`: smaller keeps fewer lines.
    pub tau: f32,
}

impl Default for FdogParams {
    fn default() -> Self {
        FdogParams {
            sigma_c: 1.0,
            sigma_m: 3.0,
            rho: 0.99,
            tau: 0.5,
        }
    }
}

/// Samples of a Gaussian at integer offsets `-r..=r`, unnormalised.
fn gaussian_taps(sigma: f32, r: usize) -> Vec<f32> {
    let s = sigma.max(1e-3);
    (-(r as isize)..=r as isize)
        .map(|k| (-(k * k) as f32 / (2.0 * s * s)).exp())
        .collect()
}

/// `v` rounded to the nearest integer (ties to even), for `v` in
/// `[−0.5, 2²²)`: by adding 1.5·2²³, which leaves the integer in the
/// mantissa. A saturating `as usize` costs a dozen instructions with
/// branches, and the FDoG converts a position on every one of its ~30
/// samples per pixel. Near an integer `x`, `round_index(x − 0.5)` may give
/// `x` or `x − 1`; a bilinear sample is the same either way.
#[inline(always)]
fn round_index(v: f32) -> usize {
    ((v + 12_582_912.0).to_bits() - 0x4B40_0000) as usize
}

/// A plane with one replicated column on the right and one row below, so
/// a bilinear sample anywhere in `[0, w−1] × [0, h−1]` reads four pixels
/// with no clamping.
struct Plane {
    w: usize,
    h: usize,
    stride: usize,
    data: Vec<f32>,
}

impl Plane {
    fn new(img: &GrayF) -> Self {
        let (w, h) = (img.width(), img.height());
        let stride = w + 1;
        let mut data = Vec::with_capacity(stride * (h + 1));
        for row in img.as_slice().chunks_exact(w.max(1)).take(h) {
            data.extend_from_slice(row);
            data.push(row[w - 1]);
        }
        let last = data.len() - stride;
        data.extend_from_within(last..);
        Plane { w, h, stride, data }
    }

    /// Bilinear sample at `(x, y)`, which must lie in `[0, w−1] × [0, h−1]`.
    #[inline(always)]
    fn sample(&self, x: f32, y: f32) -> f32 {
        let (xi, yi) = (round_index(x - 0.5), round_index(y - 0.5));
        let (fx, fy) = (x - xi as f32, y - yi as f32);
        let i = yi * self.stride + xi;
        let d = &self.data[i..i + self.stride + 2];
        let top = d[0] + fx * (d[1] - d[0]);
        let bot = d[self.stride] + fx * (d[self.stride + 1] - d[self.stride]);
        top + fy * (bot - top)
    }

    /// Whether `(x, y)` lies in `[0, w−1] × [0, h−1]`.
    #[inline(always)]
    fn inside(&self, x: f32, y: f32) -> bool {
        x >= 0.0 && y >= 0.0 && x <= (self.w - 1) as f32 && y <= (self.h - 1) as f32
    }
}

/// The FDoG response `H_e` of `img` (intensities `0..=1`) along `flow`, in
/// 8-bit grey-level units: negative on the dark side of an edge and along
/// dark lines. A pixel is a line where `H_e < 0` and `1 + tanh(H_e) < τ`
/// ([`fdog_lines`]); `−tanh(H_e)` is its strength ([`line_strength`]).
///
/// Cost: `2⌈3σs⌉ + 1` bilinear samples across the flow and up to
/// `2⌈3σm⌉` streamline steps along it per pixel (11 and 18 at the
/// defaults), two `f32` planes.
pub fn flow_dog(img: &GrayF, flow: &TangentFlow, params: &FdogParams) -> GrayF {
    Fdog::new(img, flow, params).he
}

/// An FDoG with its intermediate `H_g` kept, so that the FDoG of the same
/// image with a few pixels changed (lines pasted on it) can be computed
/// near them only ([`Fdog::pasted`]).
#[derive(Clone, Debug)]
pub struct Fdog {
    /// `H_g`, the DoG across the flow ([`dog_across`]).
    pub hg: GrayF,
    /// `H_e`, the response ([`flow_dog`]).
    pub he: GrayF,
    /// ρ per pixel, when it varies ([`Fdog::with_rho`]).
    rho: Option<GrayF>,
}

impl Fdog {
    /// The FDoG of `img` along `flow`, as [`flow_dog`]. Cost: as
    /// [`flow_dog`], and the two planes kept.
    pub fn new(img: &GrayF, flow: &TangentFlow, params: &FdogParams) -> Fdog {
        Fdog::with_rho(img, flow, params, None)
    }

    /// [`Fdog::new`] with ρ given per pixel by `rho` where it is `Some`
    /// (the same size as `img`; `params.rho` is then unused).
    pub fn with_rho(
        img: &GrayF,
        flow: &TangentFlow,
        params: &FdogParams,
        rho: Option<&GrayF>,
    ) -> Fdog {
        let hg = dog_across_at(img, flow, params.sigma_c, Rho::of(params.rho, rho), None);
        let he = integrate_along(&hg, flow, params.sigma_m, None);
        Fdog {
            hg,
            he,
            rho: rho.cloned(),
        }
    }

    /// `H_e` of `img`, which is the image this FDoG was made of (with the
    /// same flow and parameters) except at the `changed` pixels: exactly
    /// [`flow_dog`] of `img`, computed only where the filters reach a
    /// changed pixel and copied elsewhere. A DoG sample reads the image
    /// within `⌈3σs⌉ + 1` pixels on each axis, a streamline `H_g` within
    /// `⌈3σm⌉ + 1`; beyond the sum nothing it reads has changed, and the
    /// arithmetic is the same, so neither is the result. Cost: the FDoG's
    /// per pixel near the changes, two box dilations, O(pixels).
    pub fn pasted(
        &self,
        img: &GrayF,
        changed: &Bitmap,
        flow: &TangentFlow,
        params: &FdogParams,
    ) -> GrayF {
        let across = across_reach(params.sigma_c) + 2;
        let along = along_steps(params.sigma_m) + 2;
        let near_hg = dilated(changed, across);
        let near_he = dilated(&near_hg, along);
        let hg = dog_across_at(
            img,
            flow,
            params.sigma_c,
            Rho::of(params.rho, self.rho.as_ref()),
            Some((&near_hg, &self.hg)),
        );
        integrate_along(&hg, flow, params.sigma_m, Some((&near_he, &self.he)))
    }
}

/// How far the DoG across the flow samples on each side, pixels:
/// `⌈3σs⌉`, σs = 1.6 σc.
fn across_reach(sigma_c: f32) -> usize {
    (3.0 * (1.6 * sigma_c)).ceil().max(1.0) as usize
}

/// How many steps a streamline takes each way: `⌈3σm⌉`.
fn along_steps(sigma_m: f32) -> usize {
    (3.0 * sigma_m).ceil().max(0.0) as usize
}

/// The pixels within `r` of `b`'s ink on both axes (a dilation by a
/// `(2r + 1)²` square), by running counts along rows, then columns.
/// Cost: O(pixels).
fn dilated(b: &Bitmap, r: usize) -> Bitmap {
    let (w, h) = (b.width(), b.height());
    let mut rows = Bitmap::new(w, h);
    for y in 0..h {
        spread(w, r, |x| b.get(x, y), |x, v| rows.set(x, y, v));
    }
    let mut out = Bitmap::new(w, h);
    for x in 0..w {
        spread(h, r, |y| rows.get(x, y), |y, v| out.set(x, y, v));
    }
    out
}

/// Along a line of `n` pixels, whether any of `get` is set within `r`
/// of each, by a count slid along: O(n) whatever `r`.
fn spread(n: usize, r: usize, get: impl Fn(usize) -> bool, mut set: impl FnMut(usize, bool)) {
    let mut count: usize = (0..r.min(n)).map(|i| get(i) as usize).sum();
    for i in 0..n {
        if i + r < n {
            count += get(i + r) as usize;
        }
        if i > r {
            count -= get(i - r - 1) as usize;
        }
        set(i, count > 0);
    }
}

/// Iterated FDoG: after each pass the lines found are pasted back onto the
/// photo as black and the filter runs again with the same flow, which
/// joins broken lines and darkens faint ones. `passes` = 1 is plain FDoG.
pub fn flow_dog_iterated(
    img: &GrayF,
    flow: &TangentFlow,
    params: &FdogParams,
    passes: usize,
) -> GrayF {
    let first = Fdog::new(img, flow, params);
    let mut he = first.he.clone();
    for _ in 1..passes {
        let ink = fdog_lines(&he, params.tau);
        let pasted = GrayF::from_fn(img.width(), img.height(), |x, y| {
            if ink.get(x, y) {
                0.0
            } else {
                img.get(x, y)
            }
        });
        he = first.pasted(&pasted, &ink, flow, params);
    }
    he
}

/// `H_g`: the 1-D DoG `G_σc − ρ G_σs` across the flow (along the gradient
/// direction), on grey levels `0..=255`, each Gaussian normalised over the
/// samples that fall inside the image.
pub fn dog_across(img: &GrayF, flow: &TangentFlow, sigma_c: f32, rho: f32) -> GrayF {
    dog_across_at(img, flow, sigma_c, Rho::Constant(rho), None)
}

/// The surround weight of a DoG: one for the image, or one per pixel.
#[derive(Clone, Copy)]
enum Rho<'a> {
    /// The same ρ everywhere.
    Constant(f32),
    /// ρ at each pixel, a plane the size of the image, where most pixels
    /// are `usual` (and take the faster path).
    PerPixel { map: &'a GrayF, usual: f32 },
}

impl<'a> Rho<'a> {
    fn of(usual: f32, map: Option<&'a GrayF>) -> Rho<'a> {
        map.map_or(Rho::Constant(usual), |map| Rho::PerPixel { map, usual })
    }
}

/// [`dog_across`], computed only where `only`'s mask is set and copied
/// from its plane elsewhere.
fn dog_across_at(
    img: &GrayF,
    flow: &TangentFlow,
    sigma_c: f32,
    rho: Rho,
    only: Option<(&Bitmap, &GrayF)>,
) -> GrayF {
    let (w, h) = (img.width(), img.height());
    let mut out = GrayF::new(w, h);
    if w == 0 || h == 0 {
        return out;
    }
    let sigma_s = 1.6 * sigma_c;
    let t = across_reach(sigma_c);
    let (gc, gs) = (gaussian_taps(sigma_c, t), gaussian_taps(sigma_s, t));
    let (sum_c, sum_s): (f32, f32) = (gc.iter().sum(), gs.iter().sum());
    // Inside the image every sample counts: one combined kernel when ρ is
    // constant, the centre and surround kernels apart when it varies.
    let combined = |rho: f32| -> Vec<f32> {
        gc.iter()
            .zip(&gs)
            .map(|(&c, &s)| 255.0 * (c / sum_c - rho * s / sum_s))
            .collect()
    };
    let (k, kc, ks) = match rho {
        Rho::Constant(r) => (combined(r), Vec::new(), Vec::new()),
        Rho::PerPixel { usual, .. } => (
            combined(usual),
            gc.iter().map(|&c| 255.0 * c / sum_c).collect(),
            gs.iter().map(|&s| 255.0 * s / sum_s).collect(),
        ),
    };
    let plane = Plane::new(img);
    let tf = t as f32;
    let rows = out.as_mut_slice().par_chunks_exact_mut(w).enumerate();
    rows.for_each(|(y, orow)| {
        let (ftx, fty) = (&flow.tx[y * w..(y + 1) * w], &flow.ty[y * w..(y + 1) * w]);
        for (x, o) in orow.iter_mut().enumerate() {
            if let Some((mask, prev)) = only {
                if !mask.get(x, y) {
                    *o = prev.get(x, y);
                    continue;
                }
            }
            let (nx, ny) = (fty[x], -ftx[x]);
            let (px, py) = (x as f32, y as f32);
            let (x0, y0) = (px - tf * nx, py - tf * ny);
            let inside = plane.inside(x0, y0) && plane.inside(px + tf * nx, py + tf * ny);
            let r = match rho {
                Rho::Constant(r) => r,
                Rho::PerPixel { map, .. } => map.get(x, y),
            };
            *o = match rho {
                _ if !inside => dog_clipped(&plane, &gc, &gs, tf, px, py, nx, ny, r),
                Rho::PerPixel { usual, .. } if r != usual => {
                    let (mut ac, mut as_) = (0.0, 0.0);
                    for (j, (&cj, &sj)) in kc.iter().zip(&ks).enumerate() {
                        let s = j as f32;
                        let v = plane.sample(x0 + s * nx, y0 + s * ny);
                        ac += cj * v;
                        as_ += sj * v;
                    }
                    ac - r * as_
                }
                _ => k.iter().enumerate().fold(0.0, |acc, (j, &kj)| {
                    let s = j as f32;
                    acc + kj * plane.sample(x0 + s * nx, y0 + s * ny)
                }),
            };
        }
    });
    out
}

/// The DoG at `(px, py)` across the unit normal `(nx, ny)` where some of
/// its samples fall outside the image: each Gaussian normalised over the
/// samples inside.
#[allow(clippy::too_many_arguments)]
#[inline]
fn dog_clipped(
    plane: &Plane,
    gc: &[f32],
    gs: &[f32],
    tf: f32,
    px: f32,
    py: f32,
    nx: f32,
    ny: f32,
    rho: f32,
) -> f32 {
    let (mut ac, mut wc, mut as_, mut ws) = (0.0, 0.0, 0.0, 0.0);
    for j in 0..gc.len() {
        let s = j as f32 - tf;
        let (sx, sy) = (px + s * nx, py + s * ny);
        if !plane.inside(sx, sy) {
            continue;
        }
        let v = plane.sample(sx, sy);
        ac += gc[j] * v;
        wc += gc[j];
        as_ += gs[j] * v;
        ws += gs[j];
    }
    // The centre sample is always inside, so both sums are > 0.
    255.0 * (ac / wc - rho * as_ / ws)
}

/// `H_e`: the Gaussian-weighted mean of `H_g` along the flow's streamline
/// through each pixel, 1 px steps both ways up to `⌈3σm⌉`. At each step
/// the tangent and `H_g` are read at the nearest pixel (as Kang's code
/// does), the tangent flipped whenever it would turn the streamline back;
/// a streamline stops at the border or at a zero tangent.
///
/// With `only`, it is computed where the mask is set and copied from the
/// plane elsewhere.
pub fn integrate_along(
    hg: &GrayF,
    flow: &TangentFlow,
    sigma_m: f32,
    only: Option<(&Bitmap, &GrayF)>,
) -> GrayF {
    let (w, h) = (hg.width(), hg.height());
    let mut out = GrayF::new(w, h);
    if w == 0 || h == 0 {
        return out;
    }
    let steps = along_steps(sigma_m);
    let g = gaussian_taps(sigma_m, steps);
    let g = &g[steps + 1..]; // g[k - 1] for k = 1..=steps
                             // What a step reads, side by side: one load, one bounds test.
    let cells: Vec<[f32; 3]> = (0..w * h)
        .map(|i| [flow.tx[i], flow.ty[i], hg.as_slice()[i]])
        .collect();
    let (wf, hf) = ((w - 1) as f32, (h - 1) as f32);
    let rows = out.as_mut_slice().par_chunks_exact_mut(w).enumerate();
    rows.for_each_init(
        || vec![Lane::default(); w],
        |lanes, (y, orow)| {
            let row = &cells[y * w..(y + 1) * w];
            let mut wsum = vec![1.0f32; w];
            for (o, c) in orow.iter_mut().zip(row) {
                *o = c[2];
            }
            for sign in [1.0f32, -1.0] {
                for (x, (l, c)) in lanes.iter_mut().zip(row).enumerate() {
                    *l = Lane {
                        px: x as f32,
                        py: y as f32,
                        vx: sign * c[0],
                        vy: sign * c[1],
                        cx: c[0],
                        cy: c[1],
                        alive: (c[0] != 0.0 || c[1] != 0.0)
                            && only.is_none_or(|(mask, _)| mask.get(x, y)),
                    };
                }
                // Every streamline of the row takes its k-th step before any
                // takes its next: a step waits on the load the one before
                // picked, and the streamlines' chains overlap this way.
                for &gk in g {
                    for ((l, acc), ws) in lanes.iter_mut().zip(orow.iter_mut()).zip(&mut wsum) {
                        if !l.alive {
                            continue;
                        }
                        // Flip without a branch: which way it goes is a coin toss.
                        let flip = 1.0f32.copysign(l.cx * l.vx + l.cy * l.vy);
                        let (cx, cy) = (flip * l.cx, flip * l.cy);
                        let (px, py) = (l.px + cx, l.py + cy);
                        if !(px >= 0.0 && py >= 0.0 && px <= wf && py <= hf) {
                            l.alive = false;
                            continue;
                        }
                        let [nx, ny, hv] = cells[round_index(py) * w + round_index(px)];
                        *acc += gk * hv;
                        *ws += gk;
                        *l = Lane {
                            px,
                            py,
                            vx: cx,
                            vy: cy,
                            cx: nx,
                            cy: ny,
                            alive: nx != 0.0 || ny != 0.0,
                        };
                    }
                }
            }
            for (x, (o, ws)) in orow.iter_mut().zip(&wsum).enumerate() {
                match only {
                    Some((mask, prev)) if !mask.get(x, y) => *o = prev.get(x, y),
                    _ => *o /= ws,
                }
            }
        },
    );
    out
}

/// One streamline in flight: its position, its last step, the tangent it
/// steps along next, and whether it is still going.
#[derive(Clone, Copy, Default)]
struct Lane {
    px: f32,
    py: f32,
    vx: f32,
    vy: f32,
    cx: f32,
    cy: f32,
    alive: bool,
}

/// The line pixels of an FDoG response: `H_e < 0` and `1 + tanh(H_e) < τ`,
/// tested as `H_e < atanh(τ − 1)` (`tanh` is increasing), so no `tanh` per
/// pixel. Cost: one pass.
pub fn fdog_lines(he: &GrayF, tau: f32) -> Bitmap {
    let limit = if tau >= 1.0 {
        0.0
    } else if tau <= 0.0 {
        f32::NEG_INFINITY
    } else {
        (tau - 1.0).atanh().min(0.0)
    };
    let bits = he.as_slice().iter().map(|&v| v < limit).collect();
    Bitmap::from_vec(he.width(), he.height(), bits).expect("one bit per pixel")
}

/// Line pixels with hysteresis: the [`fdog_lines`] at `tau` (the seeds)
/// and every pixel that passes the weaker `tau_low` and is 8-connected to
/// a seed through such pixels, so a line that fades for a stretch is not
/// cut, while weak response on its own (texture, noise) is not drawn.
/// Cost: one pass plus a flood fill.
pub fn hysteresis(he: &GrayF, tau: f32, tau_low: f32) -> Bitmap {
    grow(&fdog_lines(he, tau), &fdog_lines(he, tau_low))
}

/// The pixels of `weak` 8-connected to a seed through `weak` pixels, and
/// the seeds themselves (a flood fill from every seed). Cost: O(pixels).
pub fn grow(seeds: &Bitmap, weak: &Bitmap) -> Bitmap {
    let mut keep = seeds.clone();
    let mut stack: Vec<(usize, usize)> = seeds.ink_pixels().collect();
    while let Some((x, y)) = stack.pop() {
        for (dx, dy) in Bitmap::NEIGHBOURS8 {
            let (nx, ny) = (x as isize + dx, y as isize + dy);
            if weak.get_or_paper(nx, ny) && !keep.get(nx as usize, ny as usize) {
                keep.set(nx as usize, ny as usize, true);
                stack.push((nx as usize, ny as usize));
            }
        }
    }
    keep
}

/// The response, grey levels, of a line of strength `tanh(1)` ≈ 0.76 (see
/// [`line_strength`]): about the median of the lines of a portrait, whose
/// responses run from a fraction of a grey level to a dozen.
pub const STRENGTH_SCALE: f32 = 3.0;

/// The strength of a line at a response `H_e`: `−tanh(H_e / 3)`, `0..=1` on
/// the dark side (0 elsewhere). The threshold's `tanh(H_e)` saturates at a
/// response of two grey levels; this spreads the lines of a portrait over
/// the range, for their widths.
#[inline]
pub fn line_strength(he: f32) -> f32 {
    (-(he / STRENGTH_SCALE).tanh()).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lines_of(img: &GrayF) -> (GrayF, Bitmap) {
        let flow = tangent_flow(img, &FlowParams::default());
        let he = flow_dog(img, &flow, &FdogParams::default());
        let ink = fdog_lines(&he, FdogParams::default().tau);
        (he, ink)
    }

    /// `base` with up to 0.05 of xorshift noise added (from `seed`).
    fn noisy(base: &GrayF, mut seed: u32) -> GrayF {
        GrayF::from_fn(base.width(), base.height(), |x, y| {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            base.get(x, y) + 0.05 * (seed % 1000) as f32 / 1000.0
        })
    }

    /// An FDoG of a picture with lines pasted on it, computed only near
    /// them, is the FDoG of the pasted picture bit for bit, at the default
    /// scales and at wider ones; and far from the paste nothing changed.
    #[test]
    fn a_pasted_fdog_is_the_fdog_of_the_pasted_picture() {
        let img = noisy(&disc(90, 70, 30.0, 35.0, 14.0), 11);
        // A short stroke pasted in the left part, nothing on the right.
        let ink = Bitmap::from_fn(90, 70, |x, y| (10..30).contains(&x) && (y == 12 || y == 13));
        let pasted = GrayF::from_fn(
            90,
            70,
            |x, y| if ink.get(x, y) { 0.0 } else { img.get(x, y) },
        );
        let flow = tangent_flow(&img, &FlowParams::default());
        for params in [
            FdogParams::default(),
            FdogParams {
                sigma_c: 1.7,
                sigma_m: 4.2,
                ..FdogParams::default()
            },
        ] {
            let first = Fdog::new(&img, &flow, &params);
            let got = first.pasted(&pasted, &ink, &flow, &params);
            let want = flow_dog(&pasted, &flow, &params);
            assert_eq!(got.as_slice(), want.as_slice());
            // The response did change near the paste, and not at the far side.
            assert_ne!(got.get(20, 14), first.he.get(20, 14));
            assert_eq!(got.get(80, 60), first.he.get(80, 60));
        }
    }

    /// ρ given per pixel is the constant-ρ FDoG where the map holds that
    /// constant, on either side of a step between two values (away from
    /// the step by the filters' reach), and its pasted update is exact.
    #[test]
    fn a_per_pixel_rho_is_the_constant_rho_where_it_is_constant() {
        let img = noisy(&disc(120, 60, 60.0, 30.0, 20.0), 5);
        let flow = tangent_flow(&img, &FlowParams::default());
        let (lo, hi) = (0.99, 0.998);
        let at = |rho: f32| FdogParams {
            rho,
            ..FdogParams::default()
        };
        let map = GrayF::from_fn(120, 60, |x, _| if x < 60 { lo } else { hi });
        let mixed = Fdog::with_rho(&img, &flow, &at(lo), Some(&map));
        let (want_lo, want_hi) = (
            flow_dog(&img, &flow, &at(lo)),
            flow_dog(&img, &flow, &at(hi)),
        );
        // Centre and surround summed apart: equal up to rounding.
        let reach = across_reach(1.0) + along_steps(3.0) + 2;
        for y in 0..60 {
            for x in (0..60 - reach).chain(60 + reach..120) {
                let want = if x < 60 { &want_lo } else { &want_hi };
                let (g, w) = (mixed.he.get(x, y), want.get(x, y));
                assert!((g - w).abs() < 1e-3, "({x}, {y}): {g} vs {w}");
            }
        }
        // The two constants differ there, so the map is what was used.
        assert!(want_hi.get(100, 30) < want_lo.get(100, 30));
        // A paste onto the mixed FDoG is the mixed FDoG of the pasted image.
        let ink = Bitmap::from_fn(120, 60, |x, y| (50..70).contains(&x) && y == 12);
        let pasted = GrayF::from_fn(
            120,
            60,
            |x, y| if ink.get(x, y) { 0.0 } else { img.get(x, y) },
        );
        let got = mixed.pasted(&pasted, &ink, &flow, &at(lo));
        let want = Fdog::with_rho(&pasted, &flow, &at(lo), Some(&map)).he;
        assert_eq!(got.as_slice(), want.as_slice());
    }

    #[test]
    fn a_dilation_reaches_r_pixels_on_each_axis() {
        let mut b = Bitmap::new(12, 9);
        b.set(5, 4, true);
        let d = dilated(&b, 2);
        for y in 0..9usize {
            for x in 0..12usize {
                let near = x.abs_diff(5) <= 2 && y.abs_diff(4) <= 2;
                assert_eq!(d.get(x, y), near, "{x},{y}");
            }
        }
        assert_eq!(dilated(&b, 0), b);
        assert_eq!(dilated(&b, 50).count_ink(), 12 * 9);
    }

    fn disc(w: usize, h: usize, cx: f32, cy: f32, r: f32) -> GrayF {
        GrayF::from_fn(w, h, |x, y| {
            let d = (x as f32 + 0.5 - cx).hypot(y as f32 + 0.5 - cy);
            // Anti-aliased: dark inside, light outside.
            0.2 + 0.6 * (d - r + 0.5).clamp(0.0, 1.0)
        })
    }

    #[test]
    fn flow_of_a_disc_is_tangent_to_circles() {
        let img = disc(80, 80, 40.0, 40.0, 25.0);
        let flow = tangent_flow(&img, &FlowParams::default());
        let mut worst = 0.0f32;
        for y in 0..80 {
            for x in 0..80 {
                let (dx, dy) = (x as f32 + 0.5 - 40.0, y as f32 + 0.5 - 40.0);
                let d = dx.hypot(dy);
                if (d - 25.0).abs() > 3.0 {
                    continue;
                }
                let [tx, ty] = flow.tangent(x, y);
                // Tangent ⟂ radius: |cos| of the angle between them.
                worst = worst.max((tx * dx + ty * dy).abs() / d);
            }
        }
        assert!(worst < 0.2, "largest |cos(tangent, radius)| {worst}");
    }

    #[test]
    fn a_drawn_disc_gives_one_closed_line_on_its_edge() {
        let img = disc(96, 96, 48.0, 48.0, 30.0);
        let (_, ink) = lines_of(&img);
        let skeleton = crate::raster::thin::thin(&ink);
        let tracks = crate::lines::track::track(&skeleton);
        assert_eq!(tracks.lines.len(), 1, "{} lines", tracks.lines.len());
        assert!(tracks.lines[0].closed);
        assert!(tracks.dots.is_empty());
        for &(x, y) in &tracks.lines[0].points {
            let d = (x as f32 + 0.5 - 48.0).hypot(y as f32 + 0.5 - 48.0);
            // The dark side of the edge: just inside the rim.
            assert!((26.0..=31.0).contains(&d), "point at radius {d}");
        }
    }

    #[test]
    fn a_step_edge_gives_one_straight_line() {
        let img = GrayF::from_fn(64, 48, |x, _| if x < 30 { 0.25 } else { 0.75 });
        let (_, ink) = lines_of(&img);
        let skeleton = crate::raster::thin::thin(&ink);
        let tracks = crate::lines::track::track(&skeleton);
        assert_eq!(tracks.lines.len(), 1);
        let xs: Vec<u32> = tracks.lines[0].points.iter().map(|p| p.0).collect();
        assert!(xs.iter().all(|&x| (27..30).contains(&x)), "{xs:?}");
        assert!(tracks.lines[0].points.len() >= 40, "spans the image");
    }

    #[test]
    fn white_noise_gives_almost_no_lines() {
        let mut s = 12345u64;
        let img = GrayF::from_fn(128, 128, |_, _| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            0.5 + 0.08 * (((s >> 33) as f32 / (1u64 << 31) as f32) - 0.5)
        });
        let (_, ink) = lines_of(&img);
        let frac = ink.count_ink() as f32 / (128.0 * 128.0);
        assert!(frac < 0.01, "ink fraction {frac}");
    }

    #[test]
    fn separable_flow_is_close_to_the_disc() {
        // A photo-like test image: two discs and a soft diagonal ramp.
        let a = disc(96, 96, 40.0, 44.0, 22.0);
        let img = GrayF::from_fn(96, 96, |x, y| {
            let b = if (x as f32 - 70.0).hypot(y as f32 - 20.0) < 12.0 {
                -0.3
            } else {
                0.0
            };
            a.get(x, y) + b + 0.002 * (x + y) as f32
        });
        let sep = tangent_flow(&img, &FlowParams::default());
        let full = tangent_flow(
            &img,
            &FlowParams {
                separable: false,
                ..FlowParams::default()
            },
        );
        // The lines each draws lie within a pixel of the other's, both ways
        // (on the six samples: 0.967–0.998, `examples/zz_flow`).
        let p = FdogParams::default();
        let a = fdog_lines(&flow_dog(&img, &sep, &p), p.tau);
        let b = fdog_lines(&flow_dog(&img, &full, &p), p.tau);
        let near = |m: &Bitmap, x: usize, y: usize| {
            (-1..=1).any(|dy| (-1..=1).any(|dx| m.get_or_paper(x as isize + dx, y as isize + dy)))
        };
        for (p, q) in [(&a, &b), (&b, &a)] {
            let ink: Vec<_> = p.ink_pixels().collect();
            let close = ink.iter().filter(|&&(x, y)| near(q, x, y)).count();
            let frac = close as f32 / ink.len() as f32;
            assert!(ink.len() > 200 && frac > 0.97, "{frac} of {}", ink.len());
        }
    }

    #[test]
    fn dark_lines_are_stronger_than_faint_ones() {
        let img = GrayF::from_fn(80, 40, |x, _| match x {
            20..=21 => 0.1,
            60..=61 => 0.6,
            _ => 0.7,
        });
        let (he, ink) = lines_of(&img);
        let (dark, faint) = (line_strength(he.get(20, 20)), line_strength(he.get(60, 20)));
        assert!(ink.get(20, 20) && ink.get(60, 20));
        assert!(dark > faint, "{dark} vs {faint}");
    }

    #[test]
    fn hysteresis_extends_lines_but_not_weak_texture() {
        // A line that fades out along its length, and a lone faint mark.
        let img = GrayF::from_fn(120, 60, |x, y| {
            let line = (19..=20).contains(&y) && x >= 10;
            let depth = if x < 60 {
                0.5
            } else {
                0.5 * (110.0 - x as f32).max(0.0) / 50.0
            };
            let mark = (44..=45).contains(&y) && (40..60).contains(&x);
            0.8 - if line { depth } else { 0.0 } - if mark { 0.03 } else { 0.0 }
        });
        let flow = tangent_flow(&img, &FlowParams::default());
        let he = flow_dog(&img, &flow, &FdogParams::default());
        let (seeds, grown) = (fdog_lines(&he, 0.5), hysteresis(&he, 0.5, 0.9));
        let reach = |b: &Bitmap| (0..120).rev().find(|&x| b.get(x, 20)).unwrap_or(0);
        assert!(
            reach(&grown) > reach(&seeds),
            "{} vs {}",
            reach(&grown),
            reach(&seeds)
        );
        assert!(grown
            .as_slice()
            .iter()
            .zip(seeds.as_slice())
            .all(|(&g, &s)| g || !s));
        assert!(
            (40..60).all(|x| !grown.get(x, 44) && !grown.get(x, 45)),
            "no lone mark"
        );
    }

    #[test]
    fn the_threshold_is_the_reference_formula() {
        let he = GrayF::from_fn(200, 1, |x, _| (x as f32 - 150.0) / 20.0);
        for tau in [0.0f32, 0.01, 0.3, 0.5, 0.85, 0.99, 1.0] {
            let lines = fdog_lines(&he, tau);
            for x in 0..200 {
                let v = he.get(x, 0);
                assert_eq!(
                    lines.get(x, 0),
                    v < 0.0 && 1.0 + v.tanh() < tau,
                    "τ {tau}, H {v}"
                );
            }
        }
    }

    #[test]
    fn degenerate_images_do_not_panic() {
        for (w, h) in [(0, 0), (1, 1), (1, 7), (7, 1), (2, 2)] {
            let img = GrayF::from_fn(w, h, |x, y| ((x + y) % 2) as f32);
            let (he, ink) = lines_of(&img);
            assert_eq!((he.width(), ink.height()), (w, h));
        }
        let flat = GrayF::from_fn(16, 16, |_, _| 0.5);
        assert_eq!(lines_of(&flat).1.count_ink(), 0);
    }
}
