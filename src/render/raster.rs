//! The two-tone illustration as a raster, pixel for pixel, and the view
//! (region and zoom) that every raster output shares.

use image::{Rgb, RgbImage};

use crate::raster::Bitmap;

/// The part of the photo to render and how much to enlarge it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// Left edge of the viewed region, photo pixels.
    pub x: f32,
    /// Top edge, photo pixels.
    pub y: f32,
    /// Width of the viewed region, photo pixels.
    pub w: f32,
    /// Height of the viewed region, photo pixels.
    pub h: f32,
    /// Output pixels per photo pixel.
    pub zoom: f32,
}

impl View {
    /// The whole photo at its own size.
    pub fn whole(width: u32, height: u32) -> View {
        View {
            x: 0.0,
            y: 0.0,
            w: width as f32,
            h: height as f32,
            zoom: 1.0,
        }
    }

    /// Output size in pixels, at least 1×1.
    pub fn output_size(&self) -> (u32, u32) {
        (
            ((self.w * self.zoom).round() as u32).max(1),
            ((self.h * self.zoom).round() as u32).max(1),
        )
    }
}

/// The two-tone bitmap in the view, nearest-neighbour, ink black and paper
/// white: at zoom 1 over the whole photo its pixels are exactly the
/// bitmap's. Cost: O(output pixels).
pub fn render_two_tone(two_tone: &Bitmap, view: View) -> RgbImage {
    let (ow, oh) = view.output_size();
    RgbImage::from_fn(ow, oh, |ox, oy| {
        let px = (view.x + (ox as f32 + 0.5) / view.zoom).floor();
        let py = (view.y + (oy as f32 + 0.5) / view.zoom).floor();
        let ink = two_tone.get_or_paper(px as isize, py as isize);
        Rgb(if ink { [0, 0, 0] } else { [255, 255, 255] })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn it_is_the_bitmap() {
        let b = Bitmap::from_fn(7, 5, |x, y| (x + y) % 3 == 0);
        let img = render_two_tone(&b, View::whole(7, 5));
        for (x, y, p) in img.enumerate_pixels() {
            assert_eq!(p.0[0] == 0, b.get(x as usize, y as usize));
        }
    }

    #[test]
    fn zoom_enlarges_the_view() {
        let b = Bitmap::from_fn(10, 10, |x, _| x < 5);
        let v = View {
            x: 4.0,
            y: 0.0,
            w: 2.0,
            h: 2.0,
            zoom: 4.0,
        };
        let img = render_two_tone(&b, v);
        assert_eq!(img.dimensions(), (8, 8));
        assert_eq!(img.get_pixel(3, 0).0[0], 0);
        assert_eq!(img.get_pixel(4, 0).0[0], 255);
    }
}
