//! The teeth of a smile as one bright row, not a fence.
//!
//! The narrow shadows between teeth are dark lines on a bright ground, and
//! the FDoG draws each of them: a smile shows a row of short arcs across
//! the mouth, which reads as a grimace. An illustrator draws the lips
//! around the teeth and leaves the teeth white. [`teeth_filled`] closes
//! those gaps (a grey closing, which removes dark features narrower than
//! its square and keeps every step edge) where the closing finds teeth:
//! brighter than the skin and less red than it. The dark inside of an
//! open mouth, and the slit of a closed one, are far darker than the skin
//! and stay as they are; so do the lips, which are redder.

use image::GrayImage;

use super::zones::Zone;

/// The half-side of the closing's square, as a fraction of the face
/// width (2.5 px on a 250-px face, never under 1 px): the gap between two
/// front teeth is under a hundredth of the face, a tooth three or four.
const RADIUS: f32 = 0.01;

/// How much brighter than the skin (grey levels) the closing must be for
/// a pixel to be read as a tooth: teeth in the samples are 40 to 80
/// levels above the skin beside the mouth, a highlight on the lip a few.
const BRIGHTER: f32 = 24.0;

/// How much less red than the skin (the redness plane's levels, R − G) a
/// pixel must be to be read as part of a tooth: teeth are 6 to 16 levels
/// under the skin on the samples; lips are redder than the skin.
const PALER: f32 = 3.0;

/// `luma` with the gaps between teeth in `zone` (the mouth) filled from the
/// teeth beside them. `red` is the photo's redness (`128 + R − G`, see
/// [`crate::raster::luma::redness`]); the skin is the zone's median luma
/// and redness. A pixel is filled, in proportion to the zone's weight, to
/// the grey closing of the zone (a square of half-side [`RADIUS`] of
/// `face_width`) where that closing is [`BRIGHTER`] than the skin, the
/// pixel is [`PALER`] than the skin, and the pixel is not darker than the
/// skin by more than half the closing's excess over it (the inside of an
/// open mouth is). `None` when nothing is filled (no teeth show, a grey
/// photo, planes of two sizes). Cost: O(zone pixels × radius) for the
/// closing, a selection of the median, and a copy of `luma` when filled.
pub fn teeth_filled(
    luma: &GrayImage,
    red: &GrayImage,
    zone: &Zone,
    face_width: f32,
) -> Option<GrayImage> {
    let (w, h) = luma.dimensions();
    if red.dimensions() != (w, h) || face_width.is_nan() || face_width <= 0.0 {
        return None;
    }
    let (x0, y0, x1, y1) = zone.pixels(w, h);
    let (zw, zh) = ((x1 - x0) as usize, (y1 - y0) as usize);
    if zw < 3 || zh < 3 {
        return None;
    }
    // The zone's pixels of a plane, row by row.
    let cut = |img: &GrayImage| -> Vec<u8> {
        img.rows()
            .skip(y0 as usize)
            .take(zh)
            .flat_map(|row| row.skip(x0 as usize).take(zw).map(|p| p.0[0]))
            .collect()
    };
    let (plane, redness) = (cut(luma), cut(red));
    let weights: Vec<f32> = (0..zh)
        .flat_map(|y| (0..zw).map(move |x| (x, y)))
        .map(|(x, y)| {
            zone.weight(
                (x0 as usize + x) as f32 + 0.5,
                (y0 as usize + y) as f32 + 0.5,
            )
        })
        .collect();
    let median = |values: &[u8]| {
        let mut v: Vec<u8> = values
            .iter()
            .zip(&weights)
            .filter(|(_, &m)| m > 0.0)
            .map(|(&v, _)| v)
            .collect();
        let n = v.len();
        (n > 0).then(|| *v.select_nth_unstable(n / 2).1 as f32)
    };
    let (skin, skin_red) = (median(&plane)?, median(&redness)?);
    let r = ((RADIUS * face_width).round() as usize).clamp(1, zw.max(zh));
    let closed = closing(&plane, zw, zh, r);
    let mut out: Option<GrayImage> = None;
    for (i, ((&v, &c), (&red, &m))) in plane
        .iter()
        .zip(&closed)
        .zip(redness.iter().zip(&weights))
        .enumerate()
    {
        let (v, c) = (v as f32, c as f32);
        let tooth =
            c >= skin + BRIGHTER && red as f32 <= skin_red - PALER && v >= skin - 0.5 * (c - skin);
        if tooth && c > v && m > 0.0 {
            let (x, y) = ((i % zw) as u32, (i / zw) as u32);
            let p = out
                .get_or_insert_with(|| luma.clone())
                .get_pixel_mut(x0 + x, y0 + y);
            p.0[0] = (v + m * (c - v)).round().clamp(0.0, 255.0) as u8;
        }
    }
    out
}

/// The grey closing of a `w × h` plane by a square of half-side `r`: the
/// largest value within `r` on each axis, then the smallest of those.
/// Near the border the square is cut off, so a dark gap there is closed
/// only from the side that exists. Cost: O(w·h·r).
fn closing(plane: &[u8], w: usize, h: usize, r: usize) -> Vec<u8> {
    let dilated = filter(plane, w, h, r, u8::max);
    filter(&dilated, w, h, r, u8::min)
}

/// `pick` (max or min) over a square of half-side `r`, separably: along
/// each row, then across rows a whole row at a time (which the compiler
/// vectorises).
fn filter(plane: &[u8], w: usize, h: usize, r: usize, pick: impl Fn(u8, u8) -> u8) -> Vec<u8> {
    let mut rows = vec![0u8; w * h];
    for (src, dst) in plane.chunks_exact(w).zip(rows.chunks_exact_mut(w)) {
        for (x, d) in dst.iter_mut().enumerate() {
            let (a, b) = (x.saturating_sub(r), (x + r + 1).min(w));
            *d = src[a..b].iter().fold(src[x], |m, &v| pick(m, v));
        }
    }
    let mut out = vec![0u8; w * h];
    for (y, dst) in out.chunks_exact_mut(w).enumerate() {
        let (a, b) = (y.saturating_sub(r), (y + r + 1).min(h));
        dst.copy_from_slice(&rows[a * w..(a + 1) * w]);
        for src in rows[(a + 1) * w..b * w].chunks_exact(w) {
            dst.iter_mut().zip(src).for_each(|(d, &v)| *d = pick(*d, v));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lines::zones::{mouth_zone, test_eye, TEST_FACE};

    /// A 320-px photo with a 250-px face whose mouth zone runs from y = 180
    /// to 270 and x = 94 to 226: skin at luma 160 and redness 150, lips
    /// (the ellipse centred at (160, 225), 50 × 16 px half-axes) darker and
    /// redder; with `teeth`, a row of them from x = 125 to 195 and y = 212
    /// to 226, bright and pale, with 2-px shadows between them at x = 140,
    /// 160 and 180, and the dark inside of the mouth below them, 4 px high.
    fn mouth(teeth: bool) -> (GrayImage, GrayImage) {
        let lips = |x: u32, y: u32| {
            let (dx, dy) = ((x as f32 - 160.0) / 50.0, (y as f32 - 225.0) / 16.0);
            dx * dx + dy * dy <= 1.0
        };
        let row = |x: u32, y: u32| teeth && (125..195).contains(&x) && (212..230).contains(&y);
        let gap = |x: u32| [140, 141, 160, 161, 180, 181].contains(&x);
        let luma = GrayImage::from_fn(320, 320, |x, y| {
            image::Luma([match (row(x, y), lips(x, y)) {
                (true, _) if y >= 226 => 30,
                (true, _) if gap(x) => 150,
                (true, _) => 220,
                (false, true) => 130,
                _ => 160,
            }])
        });
        let red = GrayImage::from_fn(320, 320, |x, y| {
            image::Luma([match (row(x, y), lips(x, y)) {
                (true, _) => 138,
                (false, true) => 170,
                _ => 150,
            }])
        });
        (luma, red)
    }

    fn zone() -> Zone {
        mouth_zone(TEST_FACE, &[test_eye(215, 110), test_eye(105, 110)]).unwrap()
    }

    #[test]
    fn the_shadows_between_teeth_are_filled_and_nothing_else_changes() {
        let (luma, red) = mouth(true);
        let out = teeth_filled(&luma, &red, &zone(), 250.0).unwrap();
        for (x, y, p) in out.enumerate_pixels() {
            let before = luma.get_pixel(x, y).0[0];
            if before == 150 && (212..226).contains(&y) {
                assert_eq!(p.0[0], 220, "the gap at ({x}, {y})");
            } else {
                assert_eq!(p.0[0], before, "({x}, {y}) is not a gap");
            }
        }
    }

    #[test]
    fn a_closed_mouth_and_a_grey_photo_are_left_as_they_are() {
        let (luma, red) = mouth(false);
        assert_eq!(teeth_filled(&luma, &red, &zone(), 250.0), None);
        let (luma, _) = mouth(true);
        let grey = GrayImage::from_pixel(320, 320, image::Luma([128]));
        assert_eq!(teeth_filled(&luma, &grey, &zone(), 250.0), None);
        let small = GrayImage::from_pixel(100, 100, image::Luma([128]));
        assert_eq!(teeth_filled(&luma, &small, &zone(), 250.0), None);
        assert_eq!(teeth_filled(&luma, &red_of(&luma), &zone(), f32::NAN), None);
    }

    fn red_of(luma: &GrayImage) -> GrayImage {
        GrayImage::from_pixel(luma.width(), luma.height(), image::Luma([150]))
    }

    #[test]
    fn closing_removes_dark_lines_narrower_than_its_square_and_keeps_steps() {
        // A step from 10 to 200 at x = 5 and a 2-px dark line at x = 12, 13.
        let (w, h) = (20, 5);
        let plane: Vec<u8> = (0..w * h)
            .map(|i| match i % w {
                x if x < 5 => 10,
                12 | 13 => 50,
                _ => 200,
            })
            .collect();
        let c = closing(&plane, w, h, 1);
        for y in 0..h {
            for x in 0..w {
                let want = if x < 5 { 10 } else { 200 };
                assert_eq!(c[y * w + x], want, "({x}, {y})");
            }
        }
    }
}
