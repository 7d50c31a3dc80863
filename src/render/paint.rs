//! The styled scene as pixels, with tiny-skia: anti-aliased, at any scale.

use tiny_skia::{FillRule, Paint as SkPaint, PathBuilder, Pixmap, Stroke, Transform};

use super::drawing::{Drawing, LineCap, LineJoin, Paint, Seg, SubPath};
use super::raster::View;

fn build_path(paths: &[SubPath]) -> Option<tiny_skia::Path> {
    let mut pb = PathBuilder::new();
    for sp in paths {
        pb.move_to(sp.start[0], sp.start[1]);
        for seg in &sp.segs {
            match *seg {
                Seg::Line(p) => pb.line_to(p[0], p[1]),
                Seg::Cubic(a, b, c) => pb.cubic_to(a[0], a[1], b[0], b[1], c[0], c[1]),
            }
        }
        if sp.closed {
            pb.close();
        }
    }
    pb.finish()
}

/// Renders the `view` of a drawing (a region in photo pixels and a zoom);
/// `None` when the output would be too large for tiny-skia. Cost:
/// O(output pixels + path segments).
pub fn render_drawing(drawing: &Drawing, view: View) -> Option<Pixmap> {
    let (w, h) = view.output_size();
    let mut pixmap = Pixmap::new(w, h)?;
    let [r, g, b] = drawing.paper;
    pixmap.fill(tiny_skia::Color::from_rgba8(r, g, b, 255));
    let transform = Transform::from_translate(-view.x, -view.y).post_scale(view.zoom, view.zoom);
    for layer in &drawing.layers {
        for item in &layer.items {
            let Some(path) = build_path(&item.paths) else {
                continue;
            };
            let mut paint = SkPaint::default();
            let [r, g, b] = item.color;
            let a = (item.opacity.clamp(0.0, 1.0) * 255.0).round() as u8;
            paint.set_color_rgba8(r, g, b, a);
            paint.anti_alias = true;
            match item.paint {
                Paint::Fill { even_odd } => {
                    let rule = if even_odd {
                        FillRule::EvenOdd
                    } else {
                        FillRule::Winding
                    };
                    pixmap.fill_path(&path, &paint, rule, transform, None);
                }
                Paint::Stroke { width, cap, join } => {
                    let stroke = Stroke {
                        width,
                        line_cap: match cap {
                            LineCap::Butt => tiny_skia::LineCap::Butt,
                            LineCap::Round => tiny_skia::LineCap::Round,
                            LineCap::Square => tiny_skia::LineCap::Square,
                        },
                        line_join: match join {
                            LineJoin::Miter => tiny_skia::LineJoin::Miter,
                            LineJoin::Round => tiny_skia::LineJoin::Round,
                            LineJoin::Bevel => tiny_skia::LineJoin::Bevel,
                        },
                        ..Stroke::default()
                    };
                    pixmap.stroke_path(&path, &paint, &stroke, transform, None);
                }
            }
        }
    }
    Some(pixmap)
}

/// A rendered pixmap as RGB (the paper is opaque, so premultiplied and
/// straight colour are the same).
pub fn to_rgb(pixmap: &Pixmap) -> image::RgbImage {
    let raw = pixmap
        .data()
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    image::RgbImage::from_raw(pixmap.width(), pixmap.height(), raw).expect("3 bytes per pixel")
}
