//! Small dark blobs: freckles and moles, told apart from skin texture.
//!
//! A blob is a local maximum, over space and a few scales, of the
//! scale-normalised Laplacian of Gaussian of the inverted image
//! (`σ² ∇²G_σ ∗ (1 − I)`, Lindeberg's blob detector): a dark disc of
//! radius `r` responds most at `σ = r/√2`. Skin pores, film grain and JPEG
//! noise are blobs too, so a blob is kept only if it stands out three ways:
//!
//! * its response is an outlier among all responses of the image at that
//!   scale (above the median by `significance` median absolute deviations),
//!   so a field of equal noise yields nothing however strong it is;
//! * it is darker than its surroundings by a clear contrast in grey levels
//!   (`min_contrast`): the median of the square ring `4r` around it minus
//!   the darkest pixel of its disc;
//! * that contrast is several times (`noise_ratio`) the spread of the ring
//!   itself (its median absolute deviation), so a blob in busy texture (hair,
//!   stubble, a patterned collar) is not taken for a freckle on clean skin;
//! * it is round: the two curvatures of the blurred image at its centre
//!   (the eigenvalues of its Hessian at the blob's scale) are both those of
//!   a pit and the smaller is at least `min_roundness` of the larger. A
//!   crease, a lash line or the gap between two teeth is a valley, curved
//!   across and flat along, and the detector would otherwise bead it with
//!   a chain of "freckles".
//!
//! Cost: one Gaussian blur and Laplacian per scale (O(pixels) each), a
//! sort per scale for the median, and O(r²) per candidate.

use rayon::prelude::*;

use super::edges::gaussian_blur;
use super::GrayF;

/// A dark blob, in the image's pixel coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Blob {
    /// Centre, pixels (pixel centres at `x + 0.5`).
    pub x: f32,
    /// Centre, pixels.
    pub y: f32,
    /// Radius, pixels (`√2 σ` of the scale that found it).
    pub r: f32,
    /// Ring median minus the darkest pixel of the disc, intensity units.
    pub contrast: f32,
}

/// Settings of [`dark_blobs`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlobParams {
    /// The smallest and largest blob radius sought, pixels.
    pub radius: (f32, f32),
    /// Number of scales between them (at least 2).
    pub scales: usize,
    /// How many median absolute deviations above the median response a
    /// blob must be.
    pub significance: f32,
    /// Least darkening against the ring, intensity units (`0..=1`).
    pub min_contrast: f32,
    /// Least contrast as a multiple of the grain around the blob: the
    /// median absolute fine detail (the image minus a 1 px blur) within
    /// `noise_radius`.
    pub noise_ratio: f32,
    /// The half-size of the window the grain is measured in, pixels.
    pub noise_radius: f32,
    /// The least ratio of the smaller to the larger curvature at the
    /// blob's centre (`0..=1`; 1 is a disc, 0 a straight valley).
    pub min_roundness: f32,
}

impl Default for BlobParams {
    fn default() -> Self {
        BlobParams {
            radius: (1.0, 3.0),
            scales: 4,
            significance: 2.0,
            min_contrast: 0.06,
            noise_ratio: 10.0,
            noise_radius: 12.0,
            min_roundness: 0.35,
        }
    }
}

/// The dark blobs of `img` (intensities `0..=1`) that pass the tests of
/// the module documentation, strongest first. Blobs closer than the larger
/// radius to a stronger one are dropped.
pub fn dark_blobs(img: &GrayF, params: &BlobParams) -> Vec<Blob> {
    let (w, h) = (img.width(), img.height());
    let n = params.scales.max(2);
    let (r0, r1) = (
        params.radius.0.max(0.5),
        params.radius.1.max(params.radius.0.max(0.5)),
    );
    if w < 3 || h < 3 {
        return Vec::new();
    }
    let sigmas: Vec<f32> = (0..n)
        .map(|i| {
            let t = i as f32 / (n - 1) as f32;
            r0 * (r1 / r0).powf(t) / std::f32::consts::SQRT_2
        })
        .collect();
    let blurred: Vec<GrayF> = sigmas.iter().map(|&s| gaussian_blur(img, s)).collect();
    let responses: Vec<GrayF> = blurred
        .iter()
        .zip(&sigmas)
        .map(|(g, &s)| normalised_log(g, s))
        .collect();
    let smooth = gaussian_blur(img, 1.0);
    let fine = GrayF::from_fn(w, h, |x, y| img.get(x, y) - smooth.get(x, y));
    let thresholds: Vec<f32> = responses
        .iter()
        .map(|r| {
            let (med, mad) = median_mad(r.as_slice().to_vec());
            med + params.significance * mad.max(1e-6)
        })
        .collect();
    // Candidates (local maxima over space and scale above the outlier
    // threshold) are cheap to find; the contrast and grain tests look at a
    // window around each, so they run in parallel.
    let mut candidates = Vec::new();
    for (k, resp) in responses.iter().enumerate() {
        for y in 1..h - 1 {
            for x in 1..w - 1 {
                let v = resp.get(x, y);
                if v <= thresholds[k] || v <= 0.0 {
                    continue;
                }
                let is_max = (k.saturating_sub(1)..=(k + 1).min(n - 1)).all(|kk| {
                    (y - 1..=y + 1).all(|yy| {
                        (x - 1..=x + 1).all(|xx| {
                            (kk == k && xx == x && yy == y) || responses[kk].get(xx, yy) < v
                        })
                    })
                });
                if is_max && roundness(&blurred[k], x, y) >= params.min_roundness {
                    candidates.push((v, x, y, sigmas[k] * std::f32::consts::SQRT_2));
                }
            }
        }
    }
    let mut found: Vec<(f32, Blob)> = candidates
        .into_par_iter()
        .filter_map(|(v, x, y, r)| {
            contrast(img, &fine, x, y, r, params).map(|contrast| {
                (
                    v,
                    Blob {
                        x: x as f32 + 0.5,
                        y: y as f32 + 0.5,
                        r,
                        contrast,
                    },
                )
            })
        })
        .collect();
    // Equal responses keep their scan order, so the result is deterministic.
    found.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut kept: Vec<Blob> = Vec::new();
    for (_, b) in found {
        if kept
            .iter()
            .all(|k| (k.x - b.x).hypot(k.y - b.y) > k.r.max(b.r))
        {
            kept.push(b);
        }
    }
    kept
}

/// `σ² ∇²g` of `g = G_σ ∗ I`: positive at the centre of a dark blob (a
/// bright blob of the inverted image, whose Laplacian is the negative of
/// this).
fn normalised_log(g: &GrayF, sigma: f32) -> GrayF {
    let (w, h) = (g.width(), g.height());
    let s2 = sigma * sigma;
    GrayF::from_fn(w, h, |x, y| {
        let (x, y) = (x as isize, y as isize);
        let c = g.get_clamped(x, y);
        let lap = g.get_clamped(x - 1, y)
            + g.get_clamped(x + 1, y)
            + g.get_clamped(x, y - 1)
            + g.get_clamped(x, y + 1)
            - 4.0 * c;
        // A dark blob is a pit of the image: its Laplacian is positive there.
        s2 * lap
    })
}

/// How round a pit of the blurred image `g` is at the inner pixel
/// `(x, y)`: the smaller eigenvalue of its Hessian over the larger, by
/// central differences. 1 for a disc, near 0 along a valley, negative at a
/// saddle, −∞ where it is not a pit at all.
fn roundness(g: &GrayF, x: usize, y: usize) -> f32 {
    let at = |dx: isize, dy: isize| g.get((x as isize + dx) as usize, (y as isize + dy) as usize);
    let c = at(0, 0);
    let hxx = at(-1, 0) + at(1, 0) - 2.0 * c;
    let hyy = at(0, -1) + at(0, 1) - 2.0 * c;
    let hxy = 0.25 * (at(1, 1) - at(1, -1) - at(-1, 1) + at(-1, -1));
    let mean = 0.5 * (hxx + hyy);
    let spread = (0.25 * (hxx - hyy) * (hxx - hyy) + hxy * hxy).sqrt();
    let (big, small) = (mean + spread, mean - spread);
    if big <= 0.0 {
        return f32::NEG_INFINITY;
    }
    small / big
}

/// The median and the median absolute deviation of `v`.
fn median_mad(mut v: Vec<f32>) -> (f32, f32) {
    if v.is_empty() {
        return (0.0, 0.0);
    }
    let mid = v.len() / 2;
    let med = *v.select_nth_unstable_by(mid, f32::total_cmp).1;
    for x in v.iter_mut() {
        *x = (*x - med).abs();
    }
    let mad = *v.select_nth_unstable_by(mid, f32::total_cmp).1;
    (med, mad)
}

/// The blob's contrast if it passes the contrast and noise tests.
fn contrast(
    img: &GrayF,
    fine: &GrayF,
    x: usize,
    y: usize,
    r: f32,
    params: &BlobParams,
) -> Option<f32> {
    let (w, h) = (img.width() as isize, img.height() as isize);
    let ri = r.round().max(1.0) as isize;
    let (x, y) = (x as isize, y as isize);
    let mut darkest = f32::MAX;
    for yy in (y - ri).max(0)..=(y + ri).min(h - 1) {
        for xx in (x - ri).max(0)..=(x + ri).min(w - 1) {
            darkest = darkest.min(img.get(xx as usize, yy as usize));
        }
    }
    let outer = 4 * ri;
    let mut ring = Vec::new();
    for yy in (y - outer).max(0)..=(y + outer).min(h - 1) {
        for xx in (x - outer).max(0)..=(x + outer).min(w - 1) {
            if (xx - x).abs() > 2 * ri || (yy - y).abs() > 2 * ri {
                ring.push(img.get(xx as usize, yy as usize));
            }
        }
    }
    let (med, _) = median_mad(ring);
    let c = med - darkest;
    if c < params.min_contrast {
        return None;
    }
    // The grain around it: the fine detail (the image minus a 1 px blur)
    // in a window of `noise_radius`, away from the blob itself.
    let nr = params.noise_radius.max(2.0 * r).round() as isize;
    let mut grain = Vec::new();
    for yy in (y - nr).max(0)..=(y + nr).min(h - 1) {
        for xx in (x - nr).max(0)..=(x + nr).min(w - 1) {
            if (xx - x).abs() > 2 * ri || (yy - y).abs() > 2 * ri {
                grain.push(fine.get(xx as usize, yy as usize).abs());
            }
        }
    }
    let (noise, _) = median_mad(grain);
    (c >= params.noise_ratio * noise).then_some(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Light skin with a few dark spots of the given radii and depths.
    fn skin(spots: &[(f32, f32, f32, f32)], noise: f32) -> GrayF {
        let mut s = 99u64;
        GrayF::from_fn(120, 90, |x, y| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let grain = noise * (((s >> 33) as f32 / (1u64 << 31) as f32) - 0.5);
            let mut v = 0.78 + grain;
            for &(cx, cy, r, d) in spots {
                let dist = (x as f32 + 0.5 - cx).hypot(y as f32 + 0.5 - cy);
                v -= d * (r + 0.5 - dist).clamp(0.0, 1.0);
            }
            v
        })
    }

    #[test]
    fn finds_freckles_of_freckle_size() {
        let spots = [
            (20.0, 20.0, 1.5, 0.15),
            (60.0, 30.0, 2.0, 0.2),
            (95.0, 70.0, 2.5, 0.12),
        ];
        let blobs = dark_blobs(&skin(&spots, 0.01), &BlobParams::default());
        assert_eq!(blobs.len(), 3, "{blobs:?}");
        for &(cx, cy, r, _) in &spots {
            let b = blobs
                .iter()
                .find(|b| (b.x - cx).hypot(b.y - cy) < 1.5)
                .expect("each spot found");
            assert!((b.r - r).abs() < 1.2, "radius {} for {r}", b.r);
        }
    }

    #[test]
    fn a_field_of_equal_noise_gives_nothing() {
        let blobs = dark_blobs(&skin(&[], 0.12), &BlobParams::default());
        assert!(blobs.len() <= 1, "{} blobs in noise", blobs.len());
    }

    #[test]
    fn faint_spots_and_big_shadows_are_not_freckles() {
        // A spot of 3 grey levels, and a dark patch of radius 12.
        let spots = [(30.0, 30.0, 2.0, 0.012), (80.0, 50.0, 12.0, 0.3)];
        let blobs = dark_blobs(&skin(&spots, 0.0), &BlobParams::default());
        assert!(
            blobs.iter().all(|b| (b.x - 30.0).hypot(b.y - 30.0) > 3.0),
            "{blobs:?}"
        );
        assert!(
            blobs.iter().all(|b| (b.x - 80.0).hypot(b.y - 50.0) > 6.0),
            "{blobs:?}"
        );
    }

    #[test]
    fn a_crease_is_not_beaded_with_freckles() {
        // A dark line 2 px wide across the skin, with gentle bumps along it
        // (a crease, a lash line, the gaps between teeth), and one round spot
        // of the same depth beside it.
        let mut img = skin(&[(60.0, 70.0, 2.0, 0.15)], 0.01);
        for y in 0..img.height() {
            for x in 0..img.width() {
                let bump = 0.03 * (x as f32 * 0.7).sin();
                let across = (y as f32 + 0.5 - 30.0).abs();
                let v = img.get(x, y) - (0.15 + bump) * (1.5 - across).clamp(0.0, 1.0);
                img.set(x, y, v);
            }
        }
        let blobs = dark_blobs(&img, &BlobParams::default());
        assert!(
            blobs.iter().all(|b| (b.y - 30.0).abs() > 4.0),
            "blobs on the line: {blobs:?}"
        );
        assert!(
            blobs.iter().any(|b| (b.x - 60.0).hypot(b.y - 70.0) < 1.5),
            "the spot is lost: {blobs:?}"
        );
        // Without the roundness test the line is beaded.
        let any = BlobParams {
            min_roundness: f32::NEG_INFINITY,
            ..BlobParams::default()
        };
        assert!(dark_blobs(&img, &any)
            .iter()
            .any(|b| (b.y - 30.0).abs() <= 4.0));
    }

    #[test]
    fn roundness_is_one_for_a_pit_and_zero_along_a_valley() {
        let pit = GrayF::from_fn(9, 9, |x, y| {
            let (dx, dy) = (x as f32 - 4.0, y as f32 - 4.0);
            dx * dx + dy * dy
        });
        let valley = GrayF::from_fn(9, 9, |_, y| (y as f32 - 4.0).powi(2));
        let saddle = GrayF::from_fn(9, 9, |x, y| {
            (y as f32 - 4.0).powi(2) - (x as f32 - 4.0).powi(2)
        });
        // A valley and a saddle turned 45°: only the mixed derivative sees
        // them.
        let diagonal = GrayF::from_fn(9, 9, |x, y| (x as f32 - y as f32).powi(2));
        let twisted = GrayF::from_fn(9, 9, |x, y| (x as f32 - 4.0) * (y as f32 - 4.0));
        assert!((roundness(&pit, 4, 4) - 1.0).abs() < 1e-6);
        assert!(roundness(&valley, 4, 4).abs() < 1e-6);
        assert!(roundness(&diagonal, 4, 4).abs() < 1e-6);
        assert!(roundness(&saddle, 4, 4) < 0.0);
        assert!((roundness(&twisted, 4, 4) + 1.0).abs() < 1e-6);
        let flat = GrayF::from_fn(3, 3, |_, _| 0.5);
        assert_eq!(roundness(&flat, 1, 1), f32::NEG_INFINITY);
    }

    #[test]
    fn tiny_images_are_handled() {
        for (w, h) in [(0, 0), (1, 5), (2, 2), (3, 3)] {
            let img = GrayF::from_fn(w, h, |_, _| 0.5);
            assert!(dark_blobs(&img, &BlobParams::default()).is_empty());
        }
    }
}
