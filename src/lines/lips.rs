//! The lips' outline from their colour.
//!
//! Lips are redder than the skin around them on every face (the skin over
//! them is thin and shows the blood beneath), but often hardly darker: the
//! border of the lower lip and the top of the upper lip are changes of hue
//! that luma all but loses, so the FDoG, which reads luma, draws the slit
//! between the lips and not their outline. [`lip_toned`] darkens the luma in
//! the mouth zone by how much redder each pixel is than the zone's skin, so
//! the lips' outline becomes an edge of luma that the FDoG follows. The
//! skin (the zone's median redness) and everything outside the zone keep
//! their luma, and a grey photo is left as it is.

use image::GrayImage;

use super::zones::Zone;
use crate::raster::edges::gaussian_blur;
use crate::raster::GrayF;

/// The redness (R − G, grey levels) from skin to lips below which a zone is
/// grey or nearly so and is not toned; the contrast reaches its full value
/// at twice this. Lips on the samples spread by 6 to 20 levels (the lower
/// on desaturated video frames at reduced contrast).
pub const MIN_SPREAD: f32 = 4.0;

/// The part of the way from the skin's redness to the lips' below which a
/// pixel is read as skin: the skin varies too (a flush, a shadow's tint),
/// and toned it would draw its blotches and weaken the nostrils' edge.
pub const KNEE: f32 = 0.3;

/// The blur of the redness, as a fraction of the face width (1.5 px on a
/// 250-px face, never under 1 px): colour is stored at half resolution or
/// less in JPEG and video, in blocks that would otherwise draw as steps.
const BLUR: f32 = 0.006;

/// `luma` darkened in `zone` where `red` (the photo's `128 + R − G`, see
/// [`crate::raster::luma::redness`]) is redder than the zone's skin: with
/// the skin at the zone's median redness and the lips at its 95th
/// percentile, a pixel more than [`KNEE`] of the way from one to the other
/// is darkened in proportion, by `contrast` grey levels at the lips'
/// redness and beyond (less where the spread from skin to lips is under
/// twice [`MIN_SPREAD`]), times the zone's weight. `face_width` (photo
/// pixels) sizes the blur the redness is read through. A zone whose
/// redness spreads less than [`MIN_SPREAD`] from skin to lips, a
/// `contrast` of 0, or planes of two sizes leave `luma` as it is: `None`,
/// and nothing is copied. Cost: O(zone pixels), with a Gaussian blur and
/// two selections over them, and a copy of `luma` when it is toned.
pub fn lip_toned(
    luma: &GrayImage,
    red: &GrayImage,
    zone: &Zone,
    contrast: f32,
    face_width: f32,
) -> Option<GrayImage> {
    let (w, h) = luma.dimensions();
    if red.dimensions() != (w, h) || contrast.is_nan() || contrast <= 0.0 {
        return None;
    }
    let (x0, y0, x1, y1) = zone.pixels(w, h);
    let (zw, zh) = ((x1 - x0) as usize, (y1 - y0) as usize);
    if zw < 2 || zh < 2 {
        return None;
    }
    let plane = GrayF::from_fn(zw, zh, |x, y| {
        red.get_pixel(x0 + x as u32, y0 + y as u32).0[0] as f32
    });
    let smooth = gaussian_blur(&plane, (BLUR * face_width).max(1.0));
    let weight = |x: usize, y: usize| {
        zone.weight(
            (x0 as usize + x) as f32 + 0.5,
            (y0 as usize + y) as f32 + 0.5,
        )
    };
    let mut inside: Vec<f32> = (0..zh)
        .flat_map(|y| (0..zw).map(move |x| (x, y)))
        .filter(|&(x, y)| weight(x, y) > 0.0)
        .map(|(x, y)| smooth.get(x, y))
        .collect();
    if inside.len() < 2 {
        return None;
    }
    let n = inside.len();
    let skin = *inside.select_nth_unstable_by(n / 2, f32::total_cmp).1;
    let lips = *inside
        .select_nth_unstable_by(n - 1 - (n - 1) / 20, f32::total_cmp)
        .1;
    let spread = lips - skin;
    // The contrast rises from nothing at MIN_SPREAD to full at twice it, so
    // a zone's colour noise is never toned up into lines all at once.
    let gain = ((spread - MIN_SPREAD) / MIN_SPREAD).clamp(0.0, 1.0);
    if gain <= 0.0 {
        return None;
    }
    let contrast = contrast * gain;
    let mut out = luma.clone();
    for y in 0..zh {
        for x in 0..zw {
            let m = weight(x, y);
            let excess =
                (((smooth.get(x, y) - skin) / spread - KNEE) / (1.0 - KNEE)).clamp(0.0, 1.0);
            if m > 0.0 && excess > 0.0 {
                let p = out.get_pixel_mut(x0 + x as u32, y0 + y as u32);
                p.0[0] = (p.0[0] as f32 - contrast * excess * m)
                    .round()
                    .clamp(0.0, 255.0) as u8;
            }
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lines::zones::{mouth_zone, test_eye, TEST_FACE};

    /// A 320-px photo with a 250-px face whose eyes sit at y = 110, so the
    /// mouth zone (d = 110) runs from y = 180 to 270 and x = 94 to 226;
    /// `lips` its redness inside the ellipse of the lips (centred at
    /// (160, 225), 50 × 16 px half-axes), 140 on the skin around.
    fn face_with_lips(lips: u8) -> (GrayImage, Zone) {
        let zone = mouth_zone(TEST_FACE, &[test_eye(215, 110), test_eye(105, 110)]).unwrap();
        let red = GrayImage::from_fn(320, 320, |x, y| {
            let (dx, dy) = ((x as f32 - 160.0) / 50.0, (y as f32 - 225.0) / 16.0);
            image::Luma([if dx * dx + dy * dy <= 1.0 { lips } else { 140 }])
        });
        (red, zone)
    }

    #[test]
    fn redder_lips_are_read_darker_and_the_skin_is_not() {
        let luma = GrayImage::from_pixel(320, 320, image::Luma([170]));
        let (red, zone) = face_with_lips(170);
        let out = lip_toned(&luma, &red, &zone, 48.0, 250.0).unwrap();
        let at = |x: u32, y: u32| out.get_pixel(x, y).0[0];
        // The middle of the lips by the full contrast, the skin of the zone
        // and everything outside it not at all.
        assert_eq!(at(160, 225), 170 - 48);
        assert_eq!(at(160, 190), 170);
        assert_eq!(at(100, 260), 170);
        assert_eq!(at(160, 60), 170);
        // Across the lips' edge the darkening falls smoothly (the redness is
        // read blurred): no step of more than half the contrast per pixel.
        for y in 200..225 {
            assert!(at(160, y).abs_diff(at(160, y + 1)) <= 24, "{y}");
        }
    }

    #[test]
    fn grey_photos_and_mismatched_planes_are_left_as_they_are() {
        let luma = GrayImage::from_fn(320, 320, |x, y| image::Luma([(x ^ y) as u8]));
        let (_, zone) = face_with_lips(170);
        let grey = GrayImage::from_pixel(320, 320, image::Luma([128]));
        assert_eq!(lip_toned(&luma, &grey, &zone, 48.0, 250.0), None);
        // Lips hardly redder than the skin are noise, not lips; a little
        // redder, they are toned by part of the contrast: half at a spread
        // of one and a half times MIN_SPREAD.
        let (faint, _) = face_with_lips(143);
        assert_eq!(lip_toned(&luma, &faint, &zone, 48.0, 250.0), None);
        let flat = GrayImage::from_pixel(320, 320, image::Luma([170]));
        let (pale, _) = face_with_lips(146);
        let toned = lip_toned(&flat, &pale, &zone, 48.0, 250.0).unwrap();
        assert_eq!(toned.get_pixel(160, 225).0[0], 170 - 24);
        let (red, _) = face_with_lips(170);
        assert_eq!(lip_toned(&luma, &red, &zone, 0.0, 250.0), None);
        let small = GrayImage::from_pixel(100, 100, image::Luma([200]));
        assert_eq!(lip_toned(&luma, &small, &zone, 48.0, 250.0), None);
    }
}
