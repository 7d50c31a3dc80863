//! Resizing grey images: bicubic enlargement, used to magnify the small
//! facial windows before edge detection so that thin lines span several
//! pixels, and area-average reduction, used to analyse a large face at a
//! working size.

use rayon::prelude::*;

use super::GrayF;

/// Keys' cubic convolution parameter. `-0.5` makes the kernel Catmull-Rom,
/// the only Keys kernel that reproduces quadratics to third order and the
/// one OpenCV, MATLAB and Pillow use for "bicubic".
const KEYS_A: f64 = -0.5;

/// Keys' cubic convolution kernel at distance `x` (in source pixels).
fn keys(x: f64) -> f64 {
    let x = x.abs();
    if x <= 1.0 {
        ((KEYS_A + 2.0) * x - (KEYS_A + 3.0)) * x * x + 1.0
    } else if x < 2.0 {
        ((KEYS_A * x - 5.0 * KEYS_A) * x + 8.0 * KEYS_A) * x - 4.0 * KEYS_A
    } else {
        0.0
    }
}

/// The four source taps and their weights for every output coordinate of
/// one axis. Computed once per axis, so the per-pixel passes only multiply
/// and add, and border clamping never happens in an inner loop.
struct Taps {
    /// Source indices, already clamped to `0..src_len` (replicate border).
    index: Vec<[usize; 4]>,
    weight: Vec<[f32; 4]>,
}

impl Taps {
    fn new(src_len: usize, dst_len: usize, factor: f64) -> Self {
        let last = src_len as isize - 1;
        let mut index = Vec::with_capacity(dst_len);
        let mut weight = Vec::with_capacity(dst_len);
        for d in 0..dst_len {
            let s = (d as f64 + 0.5) / factor - 0.5;
            let base = s.floor();
            let t = s - base;
            let base = base as isize;
            let w = [keys(1.0 + t), keys(t), keys(1.0 - t), keys(2.0 - t)];
            // Renormalising removes the rounding drift of the four cubic
            // evaluations, so a constant image stays exactly constant.
            let sum: f64 = w.iter().sum();
            index.push(std::array::from_fn(|k| {
                (base - 1 + k as isize).clamp(0, last) as usize
            }));
            weight.push(std::array::from_fn(|k| (w[k] / sum) as f32));
        }
        Taps { index, weight }
    }
}

/// Output length for one axis: `round(len * factor)`, at least 1 unless the
/// input axis is empty.
fn scaled_len(len: usize, factor: f64) -> usize {
    if len == 0 {
        0
    } else {
        ((len as f64 * factor).round() as usize).max(1)
    }
}

/// Resamples `img` by `factor` with bicubic interpolation (Keys' cubic
/// convolution kernel with `a = -0.5`, i.e. Catmull-Rom).
///
/// The output is `round(w · factor) × round(h · factor)` pixels, at least
/// 1 along each non-empty axis; an empty input gives an empty output.
/// Pixel centres are aligned: output pixel `d` samples the source at
/// `(d + 0.5) / factor − 0.5`, and taps falling outside the image replicate
/// the border (OpenCV's `INTER_CUBIC` with `BORDER_REPLICATE`). A `factor`
/// that is not finite or not positive is treated as 1, which returns an
/// exact copy. Factors below 1 are accepted but do not prefilter, so they
/// alias; this function is meant for enlarging.
///
/// The output size is the caller's responsibility: an absurd factor asks
/// for an absurd allocation.
///
/// Cost: separable, a horizontal pass then a vertical pass, 4 taps each,
/// so about 8 multiply-adds per output pixel and one intermediate image of
/// `out_w × h` floats.
pub fn enlarge(img: &GrayF, factor: f32) -> GrayF {
    let factor = if factor.is_finite() && factor > 0.0 {
        factor as f64
    } else {
        1.0
    };
    let (w, h) = (img.width(), img.height());
    let (ow, oh) = (scaled_len(w, factor), scaled_len(h, factor));
    if w == 0 || h == 0 {
        return GrayF::new(ow, oh);
    }
    if ow == w && oh == h && factor == 1.0 {
        return img.clone();
    }

    let src = img.as_slice();
    let xt = Taps::new(w, ow, factor);
    let yt = Taps::new(h, oh, factor);

    // Horizontal pass: h rows of ow samples.
    let mut tmp = vec![0.0f32; ow * h];
    for (row_in, row_out) in src.chunks_exact(w).zip(tmp.chunks_exact_mut(ow)) {
        for ((o, idx), wt) in row_out.iter_mut().zip(&xt.index).zip(&xt.weight) {
            *o = wt[0] * row_in[idx[0]]
                + wt[1] * row_in[idx[1]]
                + wt[2] * row_in[idx[2]]
                + wt[3] * row_in[idx[3]];
        }
    }

    // Vertical pass on whole rows, so the inner loop runs over contiguous
    // memory and vectorises.
    let mut out = GrayF::new(ow, oh);
    for ((row_out, idx), wt) in out
        .as_mut_slice()
        .chunks_exact_mut(ow)
        .zip(&yt.index)
        .zip(&yt.weight)
    {
        let r0 = &tmp[idx[0] * ow..][..ow];
        let r1 = &tmp[idx[1] * ow..][..ow];
        let r2 = &tmp[idx[2] * ow..][..ow];
        let r3 = &tmp[idx[3] * ow..][..ow];
        for ((((o, &a), &b), &c), &d) in row_out.iter_mut().zip(r0).zip(r1).zip(r2).zip(r3) {
            *o = wt[0] * a + wt[1] * b + wt[2] * c + wt[3] * d;
        }
    }
    out
}

/// `img` reduced to `ow × oh` by area averaging: each output pixel is the
/// mean of the input area it covers, pixels partly covered counting by the
/// fraction covered (so nothing aliases, and a constant stays constant).
/// Meant for reducing; an output side not smaller than the input's is
/// resampled the same way, which for enlarging is nearest-neighbour-like.
///
/// Cost: separable, about `w/ow + 1` multiply-adds per pixel per pass
/// (rows in parallel), one intermediate image of `ow × h` floats.
pub fn shrink(img: &GrayF, ow: usize, oh: usize) -> GrayF {
    let (w, h) = (img.width(), img.height());
    if w == 0 || h == 0 || ow == 0 || oh == 0 {
        return GrayF::new(ow, oh);
    }
    let xs = area_taps(w, ow);
    let ys = area_taps(h, oh);
    // Rows are independent in both passes: they run in parallel, each
    // summed in the same order whatever the thread count.
    let mut tmp = vec![0.0f32; ow * h];
    let rows = img.as_slice().par_chunks_exact(w);
    rows.zip(tmp.par_chunks_exact_mut(ow))
        .for_each(|(row_in, row_out)| {
            for (o, (first, weights)) in row_out.iter_mut().zip(&xs) {
                *o = weights
                    .iter()
                    .zip(&row_in[*first..])
                    .map(|(wt, v)| wt * v)
                    .sum();
            }
        });
    let mut out = GrayF::new(ow, oh);
    let rows = out.as_mut_slice().par_chunks_exact_mut(ow);
    rows.zip(ys.par_iter())
        .for_each(|(row_out, (first, weights))| {
            for (k, &wt) in weights.iter().enumerate() {
                let src = &tmp[(first + k) * ow..][..ow];
                for (o, &v) in row_out.iter_mut().zip(src) {
                    *o += wt * v;
                }
            }
        });
    out
}

/// For each of `dst` output pixels of one axis, the first input pixel it
/// covers and the weights (summing to 1) of the input pixels it covers.
fn area_taps(src: usize, dst: usize) -> Vec<(usize, Vec<f32>)> {
    let step = src as f64 / dst as f64;
    (0..dst)
        .map(|i| {
            let (a, b) = (i as f64 * step, ((i + 1) as f64 * step).min(src as f64));
            let first = (a.floor() as usize).min(src - 1);
            let last = ((b.ceil() as usize).max(first + 1)).min(src);
            let weights: Vec<f32> = (first..last)
                .map(|j| {
                    let overlap = (b.min(j as f64 + 1.0) - a.max(j as f64)).max(0.0);
                    (overlap / (b - a).max(1e-12)) as f32
                })
                .collect();
            (first, weights)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shrink_averages_areas() {
        let img = GrayF::from_fn(6, 4, |x, y| (x + 10 * y) as f32);
        let half = shrink(&img, 3, 2);
        assert_eq!((half.width(), half.height()), (3, 2));
        // The 2×2 block at (0, 0): 0, 1, 10, 11.
        assert!((half.get(0, 0) - 5.5).abs() < 1e-5);
        assert!((half.get(2, 1) - (24.0 + 25.0 + 34.0 + 35.0) / 4.0).abs() < 1e-4);
        let flat = GrayF::from_fn(7, 5, |_, _| 0.3);
        let s = shrink(&flat, 3, 2);
        assert!(s.as_slice().iter().all(|&v| (v - 0.3).abs() < 1e-6));
        assert_eq!(shrink(&flat, 0, 2).width(), 0);
    }

    #[test]
    fn sizes() {
        let img = GrayF::new(10, 7);
        let e = enlarge(&img, 2.0);
        assert_eq!((e.width(), e.height()), (20, 14));
        let e = enlarge(&img, 1.5);
        assert_eq!((e.width(), e.height()), (15, 11)); // round(10.5) = 11
        let e = enlarge(&GrayF::new(3, 3), 0.1);
        assert_eq!((e.width(), e.height()), (1, 1));
        for bad in [0.0, -2.0, f32::NAN, f32::INFINITY] {
            let e = enlarge(&img, bad);
            assert_eq!((e.width(), e.height()), (10, 7));
        }
    }

    #[test]
    fn empty_and_single_pixel() {
        let e = enlarge(&GrayF::new(0, 0), 2.0);
        assert_eq!((e.width(), e.height()), (0, 0));
        let e = enlarge(&GrayF::new(0, 5), 2.0);
        assert_eq!((e.width(), e.height()), (0, 10));
        let one = GrayF::from_fn(1, 1, |_, _| 0.25);
        let e = enlarge(&one, 3.0);
        assert_eq!((e.width(), e.height()), (3, 3));
        assert!(e.as_slice().iter().all(|&v| (v - 0.25).abs() < 1e-6));
    }

    #[test]
    fn constant_stays_constant() {
        let img = GrayF::from_fn(9, 5, |_, _| 0.7);
        for f in [2.0, 1.3, 3.7, 0.6] {
            let e = enlarge(&img, f);
            assert!(
                e.as_slice().iter().all(|&v| (v - 0.7).abs() < 1e-6),
                "factor {f}"
            );
        }
    }

    #[test]
    fn linear_ramp_stays_linear_in_the_interior() {
        let (a, b, c) = (0.01f64, 0.02f64, 0.1f64);
        let img = GrayF::from_fn(20, 16, |x, y| (a * x as f64 + b * y as f64 + c) as f32);
        for f in [2.0f64, 2.5, 3.0] {
            let e = enlarge(&img, f as f32);
            // Away from the border the four taps never clamp, and
            // Catmull-Rom reproduces linear functions exactly.
            for yo in 0..e.height() {
                let ys = (yo as f64 + 0.5) / f - 0.5;
                if !(1.0..=14.0).contains(&ys) {
                    continue;
                }
                for xo in 0..e.width() {
                    let xs = (xo as f64 + 0.5) / f - 0.5;
                    if !(1.0..=18.0).contains(&xs) {
                        continue;
                    }
                    let want = a * xs + b * ys + c;
                    let got = e.get(xo, yo) as f64;
                    assert!(
                        (got - want).abs() < 1e-4,
                        "f {f} ({xo},{yo}): {got} vs {want}"
                    );
                }
            }
        }
    }

    #[test]
    fn factor_one_is_identity() {
        let img = GrayF::from_fn(7, 4, |x, y| ((x * 31 + y * 17) % 11) as f32 / 10.0);
        assert_eq!(enlarge(&img, 1.0), img);
    }

    #[test]
    fn interpolates_known_samples_at_integer_factor() {
        // With factor 1 mapping is exact; with factor 2 output pixel pairs
        // straddle each source pixel symmetrically, so their mean is close
        // to that pixel on a smooth image.
        let img = GrayF::from_fn(12, 12, |x, y| {
            ((x as f32 * 0.3).sin() + (y as f32 * 0.2).cos()) * 0.25 + 0.5
        });
        let e = enlarge(&img, 2.0);
        for y in 2..10 {
            for x in 2..10 {
                let m = (e.get(2 * x, 2 * y)
                    + e.get(2 * x + 1, 2 * y)
                    + e.get(2 * x, 2 * y + 1)
                    + e.get(2 * x + 1, 2 * y + 1))
                    / 4.0;
                assert!((m - img.get(x, y)).abs() < 0.01);
            }
        }
    }
}
