//! Pixel algorithms: luma, Otsu, edges, thinning, distance transforms.

pub mod bitmap;
pub mod blobs;
pub mod boundary;
pub mod dt;
pub mod edges;
pub mod flow;
pub mod gray;
pub mod luma;
pub mod otsu;
pub mod resize;
pub mod thin;

pub use bitmap::Bitmap;
pub use gray::GrayF;

/// `x.floor()` without the library call it compiles to on a baseline
/// x86-64 (no SSE4.1 rounding instruction), for the per-pixel and
/// per-point loops; exact for every finite `x` (from 2²³ on a float is an
/// integer already).
#[inline]
pub(crate) fn floor(x: f32) -> f32 {
    if x.abs() >= 8_388_608.0 {
        return x;
    }
    let t = x as i32 as f32;
    if t > x {
        t - 1.0
    } else {
        t
    }
}

/// `v.round() as u8` for `v` in `0..=255` (halves round up) without the
/// library call `round` compiles to on a baseline x86-64. The one
/// difference, from just below 0.5 (within 2⁻²⁴), where the sum rounds up
/// to 1, is invisible in a colour channel.
#[inline]
pub(crate) fn round_u8(v: f32) -> u8 {
    (v + 0.5) as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_and_round_u8_agree_with_the_library() {
        let mut v = -300.0f32;
        while v < 300.0 {
            for x in [v, v + 0.5, v - 1e-4, v + 1e-4, -v] {
                assert_eq!(floor(x), x.floor(), "{x}");
            }
            v += 0.25;
        }
        for x in [1e9f32, -1e9, 8_388_608.5, -8_388_607.5, 0.0, -0.0] {
            assert_eq!(floor(x), x.floor(), "{x}");
        }
        for k in 0..=255 * 64 {
            let x = k as f32 / 64.0;
            assert_eq!(round_u8(x), x.round() as u8, "{x}");
        }
    }
}
