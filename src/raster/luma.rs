//! RGB to luma with the ITU-R BT.601 weights, and the red–green
//! difference that luma leaves out.

use image::{GrayImage, RgbImage};

/// Converts RGB to 8-bit luma, Y = 0.299 R + 0.587 G + 0.114 B.
///
/// Uses OpenCV's fixed-point form (weights scaled by 2^14, rounded), so
/// the result equals `cv2.cvtColor(.., COLOR_RGB2GRAY)` bit for bit; that is
/// what makes our Otsu thresholds comparable with OpenCV's. Cost: one pass.
pub fn luma(rgb: &RgbImage) -> GrayImage {
    let raw = rgb
        .as_raw()
        .chunks_exact(3)
        .map(|p| luma_of(p[0], p[1], p[2]))
        .collect();
    GrayImage::from_raw(rgb.width(), rgb.height(), raw).expect("one luma byte per RGB pixel")
}

/// The 8-bit BT.601 luma of one sRGB pixel, as [`luma`] computes it. Cost:
/// three multiplies.
#[inline]
pub fn luma_of(r: u8, g: u8, b: u8) -> u8 {
    const WR: u32 = 4899; // round(0.299 * 16384)
    const WG: u32 = 9617; // round(0.587 * 16384)
    const WB: u32 = 1868; // round(0.114 * 16384)
    ((r as u32 * WR + g as u32 * WG + b as u32 * WB + (1 << 13)) >> 14) as u8
}

/// The photo's redness, `128 + R − G` clamped to 0..=255: where a face is
/// redder than its skin (its lips) though not darker, which luma cannot
/// tell. 128 on every grey pixel. Cost: one pass.
pub fn redness(rgb: &RgbImage) -> GrayImage {
    let raw = rgb
        .as_raw()
        .chunks_exact(3)
        .map(|p| (128 + p[0] as i32 - p[1] as i32).clamp(0, 255) as u8)
        .collect();
    GrayImage::from_raw(rgb.width(), rgb.height(), raw).expect("one byte per RGB pixel")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_match_bt601() {
        let rgb =
            RgbImage::from_raw(4, 1, vec![255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255]).unwrap();
        let y = luma(&rgb);
        assert_eq!(y.as_raw(), &vec![76, 150, 29, 255]);
    }

    #[test]
    fn redness_is_red_less_green_about_the_middle() {
        let rgb = RgbImage::from_raw(4, 1, vec![255, 0, 0, 0, 255, 0, 90, 90, 90, 200, 150, 120])
            .unwrap();
        assert_eq!(redness(&rgb).as_raw(), &vec![255, 0, 128, 178]);
    }
}
