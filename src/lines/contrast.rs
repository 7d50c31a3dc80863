//! The contrast of a face brought up to a floor before its lines are
//! sought.
//!
//! The FDoG's threshold is not scale-free: it is applied to a response in
//! grey levels (see [`crate::raster::flow`]), so the same face drawn from a
//! flat photo (a hazy scan, warm indoor light, a camera's soft JPEG) loses
//! the lines a crisp photo of it gives, its brows and the sides of its nose
//! first. The filter is linear in the image, so stretching the luma about
//! its mean by a gain is the same as filtering the photo as it is with the
//! threshold lowered by that gain; it is done on the image so every later
//! step that reads it (the dark holes of a brow, the moves onto edges)
//! sees the same photo.

use crate::raster::GrayF;

/// The most a flat photo is stretched: a face box whose spread is below
/// the floor by more than this is mostly fog or blur, and stretched
/// further it would draw its noise (grain, JPEG blocks) as lines.
pub const MAX_GAIN: f32 = 1.6;

/// Stretches `img` (intensities `0..=1`) in place about its mean inside
/// `rect` (pixels, `[x0, y0, x1, y1]`, clipped to the image), clamped to
/// `0..=1`, by the gain that brings its standard deviation there up to
/// `floor` grey levels (of 255), at most [`MAX_GAIN`], and returns the
/// gain. It is 1, and nothing is written, when the spread is there
/// already, when `floor` is 0 or the rectangle holds no pixel. In place:
/// on a large photo a copy of the working image would be a fifth of the
/// run's peak memory. Cost: one pass over the rectangle, one over the
/// image.
pub fn stretch(img: &mut GrayF, rect: [usize; 4], floor: f32) -> f32 {
    let Some((mean, sd)) = mean_and_spread(img, rect) else {
        return 1.0;
    };
    let gain = gain_for(sd, floor);
    if gain != 1.0 {
        for v in img.as_mut_slice() {
            *v = (mean + gain * (*v - mean)).clamp(0.0, 1.0);
        }
    }
    gain
}

fn gain_for(sd: f32, floor: f32) -> f32 {
    if floor <= 0.0 || sd >= floor {
        1.0
    } else {
        (floor / sd.max(1e-6)).min(MAX_GAIN)
    }
}

/// The mean (`0..=1`) and the standard deviation (grey levels of 255) of
/// `img` inside `rect`; `None` for an empty rectangle.
fn mean_and_spread(img: &GrayF, [x0, y0, x1, y1]: [usize; 4]) -> Option<(f32, f32)> {
    let (x1, y1) = (x1.min(img.width()), y1.min(img.height()));
    if x0 >= x1 || y0 >= y1 {
        return None;
    }
    // In f64: a face box of a large photo has millions of pixels, and the
    // sum of squares in f32 would lose the spread of a flat one.
    let (mut sum, mut sum2) = (0.0f64, 0.0f64);
    for y in y0..y1 {
        for x in x0..x1 {
            let v = img.get(x, y) as f64;
            sum += v;
            sum2 += v * v;
        }
    }
    let n = ((x1 - x0) * (y1 - y0)) as f64;
    let mean = sum / n;
    let sd = 255.0 * (sum2 / n - mean * mean).max(0.0).sqrt();
    Some((mean as f32, sd as f32))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 40 × 40 image of two halves, `mid ± half` (0..=1).
    fn halves(mid: f32, half: f32) -> GrayF {
        GrayF::from_fn(40, 40, |x, _| if x < 20 { mid - half } else { mid + half })
    }

    const ALL: [usize; 4] = [0, 0, 40, 40];

    /// The gain [`stretch`] applies, on a copy.
    fn contrast_gain(img: &GrayF, rect: [usize; 4], floor: f32) -> f32 {
        stretch(&mut img.clone(), rect, floor)
    }

    #[test]
    fn a_flat_face_is_stretched_to_the_floor_about_its_mean() {
        // Two halves 40 grey levels apart have a spread of 20.
        let img = halves(0.5, 20.0 / 255.0);
        let g = contrast_gain(&img, ALL, 30.0);
        assert!((g - 1.5).abs() < 1e-3, "{g}");
        let mut s = img.clone();
        assert_eq!(stretch(&mut s, ALL, 30.0), g);
        assert!((s.get(0, 0) - (0.5 - 30.0 / 255.0)).abs() < 1e-4);
        assert!((s.get(39, 0) - (0.5 + 30.0 / 255.0)).abs() < 1e-4);
    }

    #[test]
    fn a_crisp_face_an_empty_box_and_no_floor_are_left_alone() {
        let img = halves(0.5, 40.0 / 255.0);
        assert_eq!(contrast_gain(&img, ALL, 30.0), 1.0);
        let mut same = img.clone();
        assert_eq!(stretch(&mut same, ALL, 30.0), 1.0);
        assert_eq!(same, img);
        assert_eq!(contrast_gain(&halves(0.5, 0.01), ALL, 0.0), 1.0);
        assert_eq!(contrast_gain(&img, [10, 10, 10, 30], 30.0), 1.0);
        assert_eq!(contrast_gain(&img, [50, 50, 60, 60], 30.0), 1.0);
    }

    #[test]
    fn the_gain_is_capped_and_measured_in_the_box_only() {
        // A uniform box has no spread: the cap, not infinity.
        let img = halves(0.5, 0.2);
        assert_eq!(contrast_gain(&img, [0, 0, 20, 40], 30.0), MAX_GAIN);
        // The stretch about the box's mean clamps what leaves 0..=1.
        let mut s = img.clone();
        assert_eq!(stretch(&mut s, [0, 0, 20, 40], 30.0), MAX_GAIN);
        assert!((s.get(0, 0) - 0.3).abs() < 1e-5);
        assert!((s.get(39, 0) - (0.3 + MAX_GAIN * 0.4)).abs() < 1e-5);
        let mut dark = halves(0.1, 0.05);
        stretch(&mut dark, [20, 0, 40, 40], 30.0);
        assert_eq!(dark.get(0, 0), 0.0);
    }
}
