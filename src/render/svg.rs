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
    use crate::face::WindowName;
    use crate::render::drawing::{Layer, SubPath};
    use usvg::roxmltree;

    fn item(paths: Vec<SubPath>, paint: Paint, color: [u8; 3], opacity: f32) -> Item {
        Item {
            paths,
            paint,
            color,
            opacity,
            window: None,
            length: None,
        }
    }

    fn layer(id: &str, items: Vec<Item>) -> Layer {
        Layer {
            id: id.into(),
            items,
        }
    }

    fn polyline(points: &[[f32; 2]], closed: bool) -> SubPath {
        SubPath::from_points(points, closed).unwrap()
    }

    /// A 20 × 10 drawing with one item of each kind: a filled even-odd
    /// square, a thin butt-ended line, a window's round stroke with a
    /// length, and layers with nothing to draw.
    fn small() -> Drawing {
        let square = polyline(&[[2.0, 2.0], [6.0, 2.0], [6.0, 6.0], [2.0, 6.0]], true);
        let line = polyline(&[[1.05, 1.5], [10.25, 8.75]], false);
        let curl = SubPath::from_cubics(
            &[crate::lines::bezier::Cubic::new(
                [12.0, 2.0],
                [14.0, 2.0],
                [16.0, 4.0],
                [16.0, 6.0],
            )],
            false,
        )
        .unwrap();
        let fill = Paint::Fill { even_odd: true };
        let thin = Paint::Stroke {
            width: 0.25,
            cap: LineCap::Butt,
            join: LineJoin::Miter,
        };
        let round = Paint::Stroke {
            width: 1.5,
            cap: LineCap::Round,
            join: LineJoin::Bevel,
        };
        Drawing {
            width: 20,
            height: 10,
            paper: [255, 255, 255],
            layers: vec![
                layer(
                    "base",
                    vec![item(vec![square], fill, [0x12, 0x34, 0x56], 0.5)],
                ),
                layer("lines", vec![item(vec![line], thin, [0, 0, 0], 1.0)]),
                layer(
                    "LE",
                    vec![Item {
                        window: Some(WindowName::LE),
                        length: Some(12.345),
                        ..item(vec![curl], round, [0xff, 0, 0], -0.2)
                    }],
                ),
                layer("RE", vec![]),
                layer("LC", vec![item(vec![], thin, [0, 0, 0], 1.0)]),
            ],
        }
    }

    fn elements<'a>(
        node: roxmltree::Node<'a, 'a>,
    ) -> impl Iterator<Item = roxmltree::Node<'a, 'a>> {
        node.children().filter(|n| n.is_element())
    }

    /// A number as written in an attribute, within the two decimals
    /// [`push_num`] keeps.
    fn attr_num(n: roxmltree::Node, name: &str) -> f32 {
        let v = n.attribute(name).unwrap_or_else(|| panic!("no {name}"));
        v.parse().unwrap_or_else(|_| panic!("{name}={v:?}"))
    }

    #[test]
    fn a_small_drawing_is_a_well_formed_document() {
        let text = to_svg(&small(), View::whole(20, 10));
        let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
        let svg = doc.root_element();
        assert_eq!(svg.tag_name().name(), "svg");
        assert_eq!(
            svg.tag_name().namespace(),
            Some("http://www.w3.org/2000/svg")
        );
        assert_eq!(svg.attribute("viewBox"), Some("0 0 20 10"));
        assert_eq!(svg.attribute("width"), Some("20"));
        assert_eq!(svg.attribute("height"), Some("10"));
        let kids: Vec<_> = elements(svg).collect();
        // Paper first, then one group per layer that has items: the empty
        // RE is left out; LC, whose only item has no paths, has no path.
        assert_eq!(kids[0].tag_name().name(), "rect");
        assert_eq!(kids[0].attribute("width"), Some("20"));
        assert_eq!(kids[0].attribute("height"), Some("10"));
        assert_eq!(kids[0].attribute("fill"), Some("#fff"));
        let ids: Vec<_> = kids[1..]
            .iter()
            .map(|g| g.attribute("id").unwrap())
            .collect();
        assert_eq!(ids, ["base", "lines", "LE", "LC"]);
        assert!(kids[1..].iter().all(|g| g.tag_name().name() == "g"));
        let paths: Vec<Vec<_>> = kids[1..].iter().map(|g| elements(*g).collect()).collect();
        assert_eq!(paths.iter().map(Vec::len).collect::<Vec<_>>(), [1, 1, 1, 0]);

        let base = paths[0][0];
        assert_eq!(base.attribute("d"), Some("m2 2 4 0 0 4-4 0z"));
        assert_eq!(base.attribute("fill"), Some("#123456"));
        assert_eq!(base.attribute("fill-rule"), Some("evenodd"));
        assert_eq!(attr_num(base, "opacity"), 0.5);
        assert_eq!(base.attribute("stroke"), None);

        // SVG's defaults (butt, miter, full opacity, non-zero) are left out.
        let line = paths[1][0];
        assert_eq!(line.attribute("fill"), Some("none"));
        assert_eq!(line.attribute("stroke"), Some("#000"));
        assert_eq!(line.attribute("stroke-width"), Some("0.25"));
        for absent in ["stroke-linecap", "stroke-linejoin", "opacity", "fill-rule"] {
            assert_eq!(line.attribute(absent), None, "{absent}");
        }
        for absent in ["data-window", "data-length"] {
            assert_eq!(line.attribute(absent), None, "{absent}");
        }

        let curl = paths[2][0];
        assert_eq!(curl.attribute("stroke"), Some("#f00"));
        assert_eq!(curl.attribute("stroke-linecap"), Some("round"));
        assert_eq!(curl.attribute("stroke-linejoin"), Some("bevel"));
        assert_eq!(curl.attribute("stroke-width"), Some("1.5"));
        // A negative opacity is clamped to 0, never written as an invalid
        // value.
        assert_eq!(curl.attribute("opacity"), Some("0"));
        assert_eq!(curl.attribute("data-window"), Some("LE"));
        assert_eq!(curl.attribute("data-length"), Some("12.35"));
        assert!((attr_num(curl, "data-length") - 12.345).abs() <= 0.005 + 1e-5);
        assert_eq!(curl.attribute("d"), Some("m12 2c2 0 4 2 4 4"));

        // It is an SVG document of the view's size, not only XML.
        let tree = usvg::Tree::from_str(&text, &usvg::Options::default()).expect("valid SVG");
        assert_eq!(tree.size().width(), 20.0);
        assert_eq!(tree.size().height(), 10.0);
    }

    #[test]
    fn an_empty_drawing_is_only_paper() {
        let mut d = small();
        d.paper = [0x20, 0x25, 0x2a];
        for layers in [vec![], vec![layer("base", vec![]), layer("lines", vec![])]] {
            d.layers = layers;
            let text = to_svg(&d, View::whole(20, 10));
            let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
            let kids: Vec<_> = elements(doc.root_element()).collect();
            assert_eq!(kids.len(), 1, "{text}");
            assert_eq!(kids[0].tag_name().name(), "rect");
            assert_eq!(kids[0].attribute("fill"), Some("#20252a"));
            assert!(usvg::Tree::from_str(&text, &usvg::Options::default()).is_ok());
        }
    }

    /// The points of the document's `n`th path, as usvg reads its path
    /// data (absolute, in order).
    fn points_read_back(text: &str, n: usize) -> Vec<[f32; 2]> {
        let doc = roxmltree::Document::parse(text).unwrap();
        let path = doc.descendants().filter(|e| e.has_tag_name("path")).nth(n);
        let d = path.and_then(|p| p.attribute("d")).unwrap();
        let svg = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="10" height="10"><path d="{d}"/></svg>"#
        );
        let tree = usvg::Tree::from_str(&svg, &usvg::Options::default()).unwrap();
        let Some(usvg::Node::Path(p)) = tree.root().children().first() else {
            panic!("no path in {svg}");
        };
        p.data().points().iter().map(|p| [p.x, p.y]).collect()
    }

    #[test]
    fn small_numbers_drop_their_leading_zero_and_read_back() {
        // Offsets below one in path data are written `.5` and `-.05`, run
        // together where the grammar allows it.
        let p = polyline(&[[0.05, 0.5], [0.0, 0.45], [0.75, -0.3]], false);
        let d = Drawing {
            width: 2,
            height: 2,
            paper: [255; 3],
            layers: vec![layer(
                "lines",
                vec![item(
                    vec![p],
                    Paint::Stroke {
                        width: 0.054,
                        cap: LineCap::Square,
                        join: LineJoin::Miter,
                    },
                    [0; 3],
                    0.333,
                )],
            )],
        };
        let text = to_svg_at(&d, View::whole(2, 2), 2);
        let doc = roxmltree::Document::parse(&text).unwrap();
        let path = doc.descendants().find(|n| n.has_tag_name("path")).unwrap();
        assert_eq!(path.attribute("d"), Some("m.05.5-.05-.05.75-.75"));
        assert_eq!(path.attribute("stroke-linecap"), Some("square"));
        // Attributes keep two decimals and their leading zero.
        assert_eq!(path.attribute("stroke-width"), Some("0.05"));
        assert_eq!(path.attribute("opacity"), Some("0.33"));
        assert!((attr_num(path, "stroke-width") - 0.054).abs() <= 0.005);
        assert!((attr_num(path, "opacity") - 0.333).abs() <= 0.005);
        let got = points_read_back(&text, 0);
        let want = [[0.05, 0.5], [0.0, 0.45], [0.75, -0.3]];
        assert_eq!(got.len(), want.len());
        for (g, w) in got.iter().zip(want) {
            assert!(
                (g[0] - w[0]).abs() < 1e-4 && (g[1] - w[1]).abs() < 1e-4,
                "{got:?}"
            );
        }
    }

    #[test]
    fn path_data_follows_the_views_zoom() {
        // At 1× tenths of a pixel; at 4× hundredths; the viewBox is the
        // view's region and the size its output size.
        let d = small();
        let whole = to_svg(&d, View::whole(20, 10));
        let line = |text: &str| {
            let pts = points_read_back(text, 1);
            assert_eq!(pts.len(), 2);
            [pts[0], pts[1]]
        };
        let at1 = line(&whole);
        let view = View {
            x: 0.5,
            y: 1.25,
            w: 12.0,
            h: 6.0,
            zoom: 4.0,
        };
        let zoomed = to_svg(&d, view);
        let at4 = line(&zoomed);
        let want = [[1.05f32, 1.5], [10.25, 8.75]];
        for k in 0..2 {
            for i in 0..2 {
                assert!((at1[k][i] - want[k][i]).abs() <= 0.05 + 1e-4, "{at1:?}");
                assert!((at4[k][i] - want[k][i]).abs() <= 0.005 + 1e-4, "{at4:?}");
            }
        }
        // 1.05 is not a tenth, so only the finer document keeps it.
        assert!((at1[0][0] - 1.05).abs() > 0.01, "{at1:?}");
        let doc = roxmltree::Document::parse(&zoomed).unwrap();
        let svg = doc.root_element();
        assert_eq!(svg.attribute("viewBox"), Some("0.5 1.25 12 6"));
        assert_eq!(svg.attribute("width"), Some("48"));
        assert_eq!(svg.attribute("height"), Some("24"));
    }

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
