//! Automatic face detection with the SeetaFace frontal detector.
//!
//! The model (1.2 MB, BSD-2-Clause, see `assets/model/LICENSE-SeetaFace`)
//! is compiled into the binary, so detection needs no file or download at
//! run time.

use image::GrayImage;

use super::{rect_clipped, Rect};
use crate::raster::resize::shrink;
use crate::raster::GrayF;

const MODEL: &[u8] = include_bytes!("../../assets/model/seeta_fd_frontal_v1.0.bin");

/// Longest side the detector sees: larger photos are area-averaged down
/// first, which keeps detection near 0.1 s whatever the photo size.
const DETECT_SIDE: u32 = 640;

/// Finds the most confident frontal face in a luma image and returns its box
/// in photo pixels, or `None` when there is none. Cost: about 0.1 s for a
/// 512-px photo, independent of photo size above 640 px.
pub fn detect_face(luma: &GrayImage) -> Option<Rect> {
    let (w, h) = luma.dimensions();
    // The detector requires windows of at least 20 px; anything smaller
    // has no face worth drawing.
    if w < 24 || h < 24 {
        return None;
    }
    let scale = (DETECT_SIDE as f32 / w.max(h) as f32).min(1.0);
    let small;
    let img = if scale < 1.0 {
        let sw = ((w as f32 * scale).round() as u32).max(24);
        let sh = ((h as f32 * scale).round() as u32).max(24);
        // An area average: it does not alias, and costs a tenth of a
        // triangle filter at this ratio.
        small = shrink(&GrayF::from_luma(luma), sw as usize, sh as usize).to_luma();
        &small
    } else {
        luma
    };
    let model = rustface::read_model(std::io::Cursor::new(MODEL)).ok()?;
    let mut detector = rustface::create_detector_with_model(model);
    // No minimum face size is set: this detector's pyramid always starts at
    // the image's own size (it stores a minimum but never reads it), so its
    // 40-px window, a sixteenth of 640 px, is the smallest it looks for;
    // faces a little smaller still match it (the test finds a twentieth).
    detector.set_score_thresh(2.0);
    detector.set_pyramid_scale_factor(0.8);
    detector.set_slide_window_step(4, 4);
    let data = rustface::ImageData::new(img.as_raw(), img.width(), img.height());
    let faces = detector.detect(&data);
    let best = faces
        .iter()
        .max_by(|a, b| a.score().total_cmp(&b.score()))?;
    let b = best.bbox();
    let inv = 1.0 / scale;
    let r = rect_clipped(
        b.x() as f32 * inv,
        b.y() as f32 * inv,
        b.width() as f32 * inv,
        b.height() as f32 * inv,
        w,
        h,
    );
    (r.w >= 8 && r.h >= 8).then_some(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The astronaut sample (a 96-px face in 512 × 512) pasted on a grey
    /// canvas of `side` pixels.
    fn padded(side: u32) -> GrayImage {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/samples/astronaut.png");
        let photo = image::open(path).unwrap().to_luma8();
        let mut canvas = GrayImage::from_pixel(side, side, image::Luma([128]));
        image::imageops::replace(&mut canvas, &photo, 0, 0);
        canvas
    }

    #[test]
    fn finds_a_face_down_to_a_twentieth_of_the_longer_side() {
        let f = detect_face(&padded(512)).expect("the sample's face");
        assert!(
            (170..=182).contains(&f.x) && (85..=110).contains(&f.w),
            "{f:?}"
        );
        // A tenth and a twentieth of the side: still found, in the same
        // place.
        for side in [960, 1920] {
            let g = detect_face(&padded(side)).expect("a small face");
            assert!(
                g.x.abs_diff(f.x) <= 8 && g.w.abs_diff(f.w) <= 12,
                "{side}: {g:?} {f:?}"
            );
        }
        // A grey canvas has none.
        assert_eq!(
            detect_face(&GrayImage::from_pixel(640, 480, image::Luma([128]))),
            None
        );
    }
}
