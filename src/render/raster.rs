//! The portrait as a raster: the two-tone illustration with the detail lines
//! drawn over it, anti-aliased by tiny-skia.

use image::{Rgb, RgbImage};
use tiny_skia::{Paint, PathBuilder, Pixmap, Stroke, Transform};

use crate::lines::FlRec;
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

/// Ink of the two-tone layer and of the detail lines.
const INK: [u8; 3] = [0, 0, 0];
const PAPER: [u8; 3] = [255, 255, 255];
const LINE: [u8; 3] = [0, 0, 0];

/// Width of a detail line in output pixels at zoom 1; it grows with the
/// square root of the zoom so that zoomed-in lines stay fine.
const LINE_WIDTH: f32 = 1.0;

/// Renders the two-tone illustration (nearest-neighbour, so at zoom 1 the
/// pixels are exactly the bitmap's) with `rec`'s lines and dots stroked over
/// it. With an empty record the output is exactly the two-tone bitmap, ink
/// black and paper white. Cost: O(output pixels + line points).
pub fn render_portrait(two_tone: &Bitmap, rec: Option<&FlRec>, view: View) -> RgbImage {
    let (ow, oh) = view.output_size();
    let mut img = RgbImage::from_fn(ow, oh, |ox, oy| {
        let px = (view.x + (ox as f32 + 0.5) / view.zoom).floor();
        let py = (view.y + (oy as f32 + 0.5) / view.zoom).floor();
        let ink = two_tone.get_or_paper(px as isize, py as isize);
        Rgb(if ink { INK } else { PAPER })
    });
    let Some(rec) = rec.filter(|r| !r.lines.is_empty() || !r.dots.is_empty()) else {
        return img;
    };
    let Some(mut pixmap) = Pixmap::new(ow, oh) else {
        return img;
    };
    for (dst, src) in pixmap.data_mut().chunks_exact_mut(4).zip(img.pixels()) {
        dst.copy_from_slice(&[src.0[0], src.0[1], src.0[2], 255]);
    }
    let mut paint = Paint::default();
    paint.set_color_rgba8(LINE[0], LINE[1], LINE[2], 255);
    paint.anti_alias = true;
    let stroke = Stroke {
        width: LINE_WIDTH * view.zoom.max(1.0).sqrt(),
        line_cap: tiny_skia::LineCap::Round,
        line_join: tiny_skia::LineJoin::Round,
        ..Stroke::default()
    };
    // Points sit on the enlarged window's pixel grid; drawing through pixel
    // centres keeps a line on the skin it came from.
    let to_out = |x: f32, y: f32| {
        (
            (x - view.x) * view.zoom + 0.5 * view.zoom,
            (y - view.y) * view.zoom + 0.5 * view.zoom,
        )
    };
    let mut pb = PathBuilder::new();
    for line in &rec.lines {
        let mut pts = line.points.iter();
        let Some(&[x0, y0]) = pts.next() else {
            continue;
        };
        let (sx, sy) = to_out(x0, y0);
        pb.move_to(sx, sy);
        for &[x, y] in pts {
            let (ox, oy) = to_out(x, y);
            pb.line_to(ox, oy);
        }
        if line.closed {
            pb.close();
        }
    }
    for dot in &rec.dots {
        let (ox, oy) = to_out(dot.x, dot.y);
        // A zero-length segment with round caps draws a round dot.
        pb.move_to(ox, oy);
        pb.line_to(ox + 0.01, oy);
    }
    if let Some(path) = pb.finish() {
        pixmap.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
    }
    for (dst, src) in img.pixels_mut().zip(pixmap.data().chunks_exact(4)) {
        // Opaque background: premultiplied equals straight colour.
        dst.0 = [src[0], src[1], src[2]];
    }
    img
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn without_lines_it_is_the_bitmap() {
        let b = Bitmap::from_fn(7, 5, |x, y| (x + y) % 3 == 0);
        let img = render_portrait(&b, None, View::whole(7, 5));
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
        let img = render_portrait(&b, None, v);
        assert_eq!(img.dimensions(), (8, 8));
        assert_eq!(img.get_pixel(3, 0).0[0], 0);
        assert_eq!(img.get_pixel(4, 0).0[0], 255);
    }
}
