//! Otsu's threshold and the two-tone illustration.
//!
//! N. Otsu, "A threshold selection method from gray-level histograms",
//! IEEE SMC 1979: the threshold that maximises the between-class variance of
//! the 256-bin histogram.

use image::GrayImage;

use super::Bitmap;

/// A 256-bin luma histogram.
pub type Histogram = [u64; 256];

/// Histogram of the luma values inside the rectangle `x, y, w, h` (pixels),
/// clipped to the image. Cost: one pass over the rectangle.
pub fn histogram(luma: &GrayImage, rect: Option<(u32, u32, u32, u32)>) -> Histogram {
    let (iw, ih) = luma.dimensions();
    let (x0, y0, w, h) = rect.unwrap_or((0, 0, iw, ih));
    let (x1, y1) = (
        (x0.saturating_add(w)).min(iw),
        (y0.saturating_add(h)).min(ih),
    );
    let mut hist = [0u64; 256];
    for y in y0.min(ih)..y1 {
        // In usize: y × width wraps u32 past 2³² pixels.
        let (y, w) = (y as usize, iw as usize);
        let row = &luma.as_raw()[y * w..(y + 1) * w];
        for &v in &row[x0.min(iw) as usize..x1 as usize] {
            hist[v as usize] += 1;
        }
    }
    hist
}

/// Otsu's threshold of a histogram: ink is `luma <= threshold`.
///
/// Follows OpenCV's `getThreshVal_Otsu_8u` step for step (same running
/// sums, the same `FLT_EPSILON` guard, first maximum wins), so the result
/// equals `cv2.threshold(.., THRESH_OTSU)` on the same pixels. An empty or
/// single-valued histogram gives 0. Cost: 256 steps.
pub fn otsu_threshold(hist: &Histogram) -> u8 {
    let total: u64 = hist.iter().sum();
    if total == 0 {
        return 0;
    }
    let scale = 1.0 / total as f64;
    let mu: f64 = hist
        .iter()
        .enumerate()
        .map(|(i, &c)| i as f64 * c as f64)
        .sum::<f64>()
        * scale;
    let (mut mu1, mut q1) = (0.0f64, 0.0f64);
    let (mut max_sigma, mut max_val) = (0.0f64, 0u8);
    let eps = f32::EPSILON as f64;
    for (i, &count) in hist.iter().enumerate() {
        let p_i = count as f64 * scale;
        mu1 *= q1;
        q1 += p_i;
        let q2 = 1.0 - q1;
        if q1.min(q2) < eps || q1.max(q2) > 1.0 - eps {
            continue;
        }
        mu1 = (mu1 + i as f64 * p_i) / q1;
        let mu2 = (mu - q1 * mu1) / q2;
        let sigma = q1 * q2 * (mu1 - mu2) * (mu1 - mu2);
        if sigma > max_sigma {
            max_sigma = sigma;
            max_val = i as u8;
        }
    }
    max_val
}

/// The two-tone illustration: ink where `luma <= threshold`. Cost: one pass.
pub fn two_tone(luma: &GrayImage, threshold: u8) -> Bitmap {
    let bits = luma.as_raw().iter().map(|&v| v <= threshold).collect();
    Bitmap::from_vec(luma.width() as usize, luma.height() as usize, bits)
        .expect("one luma byte per pixel")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Between-class variance of the split `luma <= t` | `luma > t`, or
    /// `None` when a class is empty.
    fn variance(hist: &Histogram, t: usize) -> Option<f64> {
        let total: f64 = hist.iter().sum::<u64>() as f64;
        let (mut n1, mut s1, mut n2, mut s2) = (0.0, 0.0, 0.0, 0.0);
        for (i, &c) in hist.iter().enumerate() {
            if i <= t {
                n1 += c as f64;
                s1 += i as f64 * c as f64;
            } else {
                n2 += c as f64;
                s2 += i as f64 * c as f64;
            }
        }
        (n1 > 0.0 && n2 > 0.0).then(|| (n1 / total) * (n2 / total) * (s1 / n1 - s2 / n2).powi(2))
    }

    /// Brute force: the largest between-class variance over all splits.
    fn brute_max(hist: &Histogram) -> f64 {
        (0..255)
            .filter_map(|t| variance(hist, t))
            .fold(0.0, f64::max)
    }

    #[test]
    fn bimodal_histogram_splits_between_modes() {
        let mut h = [0u64; 256];
        h[40] = 500;
        h[41] = 300;
        h[200] = 700;
        h[210] = 100;
        let t = otsu_threshold(&h);
        assert!((41..200).contains(&t), "t = {t}");
        assert_eq!(variance(&h, t as usize), Some(brute_max(&h)));
    }

    #[test]
    fn degenerate_histograms() {
        assert_eq!(otsu_threshold(&[0; 256]), 0);
        let mut h = [0u64; 256];
        h[128] = 99;
        assert_eq!(otsu_threshold(&h), 0);
    }

    proptest::proptest! {
        #[test]
        fn agrees_with_brute_force(bins in proptest::collection::vec((0usize..256, 1u64..1000), 2..12)) {
            let mut h = [0u64; 256];
            for (i, c) in bins { h[i] += c; }
            // Ties may be broken either way by rounding; the variance must be the maximum.
            let t = otsu_threshold(&h) as usize;
            let best = brute_max(&h);
            let got = variance(&h, t).unwrap_or(0.0);
            proptest::prop_assert!((got - best).abs() <= 1e-9 * best.max(1.0), "t={} got={} best={}", t, got, best);
        }
    }

    #[test]
    fn histogram_of_a_clipped_rect() {
        let img = GrayImage::from_fn(10, 10, |x, _| image::Luma([x as u8]));
        let h = histogram(&img, Some((8, 0, 5, 2)));
        assert_eq!(h[8] + h[9], 4);
        assert_eq!(h.iter().sum::<u64>(), 4);
    }
}
