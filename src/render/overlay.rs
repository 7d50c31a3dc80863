//! The regions overlay: the photo with the face box and the five labelled
//! windows drawn over it, for checking and correcting the layout.

use image::{Rgb, RgbImage};

use super::font::{draw_text, text_height};
use crate::face::{Layout, Rect, WindowName};

fn color(name: WindowName) -> Rgb<u8> {
    Rgb(match name {
        WindowName::LE => [230, 40, 40],
        WindowName::RE => [40, 110, 240],
        WindowName::LC => [240, 160, 0],
        WindowName::RC => [20, 180, 80],
        WindowName::FH => [190, 60, 220],
    })
}

/// Draws a rectangle outline `thickness` pixels wide, clipped to the image.
fn draw_rect(img: &mut RgbImage, r: Rect, thickness: u32, c: Rgb<u8>) {
    let (w, h) = img.dimensions();
    let (x0, y0) = (r.x, r.y);
    let (x1, y1) = ((r.x + r.w).min(w), (r.y + r.h).min(h));
    for y in y0..y1 {
        for x in x0..x1 {
            let edge = x < x0 + thickness
                || y < y0 + thickness
                || x + thickness >= x1
                || y + thickness >= y1;
            if edge {
                img.put_pixel(x, y, c);
            }
        }
    }
}

/// The photo with the face box (white) and the windows (one colour each,
/// labelled with their names). Cost: O(photo pixels).
pub fn regions_overlay(photo: &RgbImage, layout: &Layout) -> RgbImage {
    let mut img = photo.clone();
    let t = (photo.width().max(photo.height()) / 400).max(1);
    let scale = (photo.width().max(photo.height()) / 300).max(1);
    draw_rect(&mut img, layout.face, t, Rgb([255, 255, 255]));
    for w in &layout.windows {
        let c = color(w.name);
        draw_rect(&mut img, w.rect, t, c);
        let pad = t as i64 + 2;
        let (lx, ly) = (w.rect.x as i64 + pad, w.rect.y as i64 + pad);
        // A dark backing keeps the label readable on any skin or background.
        let tw = super::font::text_width(w.name.as_str(), scale) + 2;
        let th = text_height(scale) + 2;
        for y in ly - 1..ly - 1 + th as i64 {
            for x in lx - 1..lx - 1 + tw as i64 {
                if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
                    img.put_pixel(x as u32, y as u32, Rgb([0, 0, 0]));
                }
            }
        }
        draw_text(&mut img, lx, ly, w.name.as_str(), scale, c);
    }
    img
}
