//! The edge-operator contact sheet: a window and what each operator finds in
//! it, side by side and labelled, as the paper compares the operators.

use image::{Rgb, RgbImage};

use super::font::{draw_text, text_height, text_width};
use crate::raster::{Bitmap, GrayF};

/// Tiles per row of the sheet.
const COLUMNS: usize = 4;

/// Lays out the window (grey) and each labelled edge map (black on white)
/// in a grid of equal tiles, each with its label above it. All edge maps
/// must have the window's size; a smaller one is drawn clipped. Cost:
/// O(tiles × tile pixels).
pub fn edge_sheet(window: &GrayF, window_label: &str, edges: &[(String, Bitmap)]) -> RgbImage {
    let (tw, th) = (window.width().max(1) as u32, window.height().max(1) as u32);
    let scale = (tw / 120).clamp(1, 3);
    let label_h = text_height(scale) + 6;
    let pad = 6u32;
    let tiles = 1 + edges.len();
    let cols = tiles.min(COLUMNS) as u32;
    let rows = tiles.div_ceil(COLUMNS) as u32;
    let cell_w = tw.max(text_width("LOG+CANNY", scale)) + pad;
    let cell_h = th + label_h + pad;
    let mut img = RgbImage::from_pixel(
        cols * cell_w + pad,
        rows * cell_h + pad,
        Rgb([200, 200, 200]),
    );
    let origin = |i: usize| {
        let (c, r) = ((i % COLUMNS) as u32, (i / COLUMNS) as u32);
        (pad + c * cell_w, pad + r * cell_h)
    };
    let (ox, oy) = origin(0);
    draw_text(
        &mut img,
        ox as i64,
        oy as i64,
        window_label,
        scale,
        Rgb([0, 0, 0]),
    );
    for y in 0..window.height() as u32 {
        for x in 0..window.width() as u32 {
            let v = (window.get(x as usize, y as usize).clamp(0.0, 1.0) * 255.0).round() as u8;
            img.put_pixel(ox + x, oy + label_h + y, Rgb([v, v, v]));
        }
    }
    for (i, (label, bm)) in edges.iter().enumerate() {
        let (ox, oy) = origin(i + 1);
        draw_text(&mut img, ox as i64, oy as i64, label, scale, Rgb([0, 0, 0]));
        for y in 0..th {
            for x in 0..tw {
                let ink = bm.get_or_paper(x as isize, y as isize);
                let v = if ink { 0 } else { 255 };
                img.put_pixel(ox + x, oy + label_h + y, Rgb([v, v, v]));
            }
        }
    }
    img
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sheet_holds_every_tile() {
        let win = GrayF::from_fn(20, 10, |x, _| x as f32 / 20.0);
        let edges: Vec<(String, Bitmap)> = (0..6)
            .map(|i| (format!("OP{i}"), Bitmap::from_fn(20, 10, |x, _| x == i)))
            .collect();
        let img = edge_sheet(&win, "WINDOW", &edges);
        // Two rows of four cells.
        assert!(img.height() > 2 * 10 && img.width() > 4 * 20);
        let black = img.pixels().filter(|p| p.0 == [0, 0, 0]).count();
        assert!(black >= 6 * 10, "each tile's edge column is drawn");
    }
}
