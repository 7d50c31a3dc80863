//! The styled scene as an SVG document: `viewBox` in photo pixels, the base
//! layer, then one group per window whose strokes carry `data-window` and
//! `data-length` for zoom-dependent level of detail in a viewer.

use svg::node::element::{Group, Path, Rectangle};
use svg::Document;

use super::drawing::{
    decimals_for, hex, path_data_at, push_num, Drawing, Item, LineCap, LineJoin, Paint,
};
use super::raster::View;

fn num(v: f32) -> String {
    let mut s = String::new();
    push_num(&mut s, v);
    s
}

fn cap_name(c: LineCap) -> &'static str {
    match c {
        LineCap::Butt => "butt",
        LineCap::Round => "round",
        LineCap::Square => "square",
    }
}

fn join_name(j: LineJoin) -> &'static str {
    match j {
        LineJoin::Miter => "miter",
        LineJoin::Round => "round",
        LineJoin::Bevel => "bevel",
    }
}

/// One `<path>` for an item, with only the attributes that differ from SVG's
/// defaults, its path data at one decimal (a drawing at its own size).
pub fn item_path(item: &Item) -> Path {
    item_path_at(item, 1)
}

/// [`item_path`] with path data at `decimals` decimals
/// ([`decimals_for`] the output's zoom).
pub fn item_path_at(item: &Item, decimals: u32) -> Path {
    let mut p = Path::new().set("d", path_data_at(&item.paths, decimals));
    match item.paint {
        Paint::Fill { even_odd } => {
            p = p.set("fill", hex(item.color));
            if even_odd {
                p = p.set("fill-rule", "evenodd");
            }
        }
        Paint::Stroke { width, cap, join } => {
            p = p
                .set("fill", "none")
                .set("stroke", hex(item.color))
                .set("stroke-width", num(width));
            if cap != LineCap::Butt {
                p = p.set("stroke-linecap", cap_name(cap));
            }
            if join != LineJoin::Miter {
                p = p.set("stroke-linejoin", join_name(join));
            }
        }
    }
    if item.opacity < 1.0 {
        p = p.set("opacity", num(item.opacity.max(0.0)));
    }
    if let Some(w) = item.window {
        p = p.set("data-window", w.as_str());
    }
    if let Some(l) = item.length {
        p = p.set("data-length", num(l));
    }
    p
}

/// The SVG document of a drawing's `view`, as text: the `viewBox` is the
/// view's region in photo pixels and `width`/`height` its output size;
/// path data is rounded to what that size shows ([`decimals_for`] the
/// view's zoom: tenths of a photo pixel at 1×). Cost: linear in the
/// segments.
pub fn to_svg(drawing: &Drawing, view: View) -> String {
    to_svg_at(drawing, view, decimals_for(view.zoom))
}

/// [`to_svg`] with path data at `decimals` decimals (at most four), for a
/// document that will be shown larger than its size, as the viewer's is.
pub fn to_svg_at(drawing: &Drawing, view: View, decimals: u32) -> String {
    let (ow, oh) = view.output_size();
    let mut vb = String::new();
    for (i, v) in [view.x, view.y, view.w, view.h].into_iter().enumerate() {
        if i > 0 {
            vb.push(' ');
        }
        push_num(&mut vb, v);
    }
    let mut doc = Document::new()
        .set("viewBox", vb)
        .set("width", ow)
        .set("height", oh)
        .add(
            Rectangle::new()
                .set("width", drawing.width)
                .set("height", drawing.height)
                .set("fill", hex(drawing.paper)),
        );
    for layer in &drawing.layers {
        if layer.items.is_empty() {
            continue;
        }
        let mut g = Group::new().set("id", layer.id.as_str());
        for item in &layer.items {
            if !item.paths.is_empty() {
                g = g.add(item_path_at(item, decimals));
            }
        }
        doc = doc.add(g);
    }
    doc.to_string()
}

/// `text` gzipped, as an `.svgz` file holds an SVG document: best
/// compression, no file name and a zero time stamp, so the same text always
/// gives the same bytes. Path data compresses about fourfold. Cost: linear
/// in the text (deflate at level 9, a few MB/s).
pub fn gzip(text: &str) -> Vec<u8> {
    use std::io::Write;
    let mut enc = flate2::GzBuilder::new().write(Vec::new(), flate2::Compression::best());
    // Writing to a Vec cannot fail.
    let _ = enc.write_all(text.as_bytes());
    enc.finish().unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gzip_round_trips_and_is_deterministic() {
        use std::io::Read;
        let text = "<svg xmlns=\"http://www.w3.org/2000/svg\"/>".repeat(100);
        let z = gzip(&text);
        assert_eq!(&z[..2], &[0x1f, 0x8b], "gzip magic");
        assert!(z.len() < text.len() / 10);
        let mut back = String::new();
        flate2::read::GzDecoder::new(&z[..])
            .read_to_string(&mut back)
            .unwrap();
        assert_eq!(back, text);
        assert_eq!(gzip(&text), z);
        assert!(!gzip("").is_empty());
    }
}
