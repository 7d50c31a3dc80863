//! The styled drawing as a one-page vector PDF, for print: every item is a
//! PDF path (`m`, `l`, `c`, `h`) filled (non-zero or even-odd) or stroked
//! with its width, caps and joins (miter limit 4, as SVG's), in DeviceRGB;
//! opacity below 1 is an `ExtGState` with equal stroke and fill alpha, which
//! for one path paints what SVG's `opacity` on that path paints. The paper
//! colour fills the drawing's rectangle, which also clips it, as the SVG's
//! viewport does. No raster image is ever written, and the content stream
//! is deflated.
//!
//! Coordinates stay in photo pixels: one transform (`cm`) at the top of the
//! stream turns the page upside down (PDF's y axis points up) and scales
//! pixels to points, so stroke widths scale with the drawing.

use std::collections::BTreeSet;
use std::io::Write;

use pdf_writer::types::{LineCapStyle, LineJoinStyle};
use pdf_writer::{Content, Filter, Finish, Name, Pdf, Rect, Ref};

use super::drawing::{Drawing, LineCap, LineJoin, Paint, Seg};
use super::plotter::Paper;

/// Points per inch.
const PT_PER_INCH: f32 = 72.0;
/// Points per millimetre.
const PT_PER_MM: f32 = 72.0 / 25.4;

/// Where the drawing goes on the page.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PageSetup {
    /// A page the drawing's own size, `dpi` photo pixels to the inch, with
    /// a blank `margin` (mm) on every side. At 96 dpi (the CSS pixel) one
    /// photo pixel is 0.75 pt, so a 512×600 photo makes a 384×450 pt page
    /// (135.5×158.8 mm).
    Native {
        /// Photo pixels per inch; a value that is not positive and finite
        /// counts as 96.
        dpi: f32,
        /// Blank border on every side, mm; negative or non-finite counts
        /// as none.
        margin: f32,
    },
    /// A sheet (`Paper::parse`, the plotter's sheets), turned to landscape
    /// for a drawing wider than tall; the drawing is scaled to fit inside
    /// the sheet's margins and centred.
    Sheet(Paper),
}

impl PageSetup {
    /// The photo's size at 96 dpi, no margin.
    pub const DEFAULT: PageSetup = PageSetup::Native {
        dpi: 96.0,
        margin: 0.0,
    };

    /// For a `width × height` px drawing: the page size (pt), the scale
    /// (pt per px) and the drawing's top-left corner on the page (pt from
    /// the page's top-left).
    /// A sheet whose numbers make no page (not finite, not positive) is laid
    /// out as [`PageSetup::DEFAULT`].
    pub fn layout(&self, width: u32, height: u32) -> ([f32; 2], f32, [f32; 2]) {
        let (w, h) = (width.max(1) as f32, height.max(1) as f32);
        let out = self.layout_as_asked(w, h);
        let ([pw, ph], s, [ox, oy]) = out;
        let fine =
            [pw, ph, s, ox, oy].iter().all(|v| v.is_finite()) && pw > 0.0 && ph > 0.0 && s > 0.0;
        if fine {
            out
        } else {
            PageSetup::DEFAULT.layout_as_asked(w, h)
        }
    }

    fn layout_as_asked(&self, w: f32, h: f32) -> ([f32; 2], f32, [f32; 2]) {
        match *self {
            PageSetup::Native { dpi, margin } => {
                let dpi = if dpi.is_finite() && dpi > 0.0 {
                    dpi
                } else {
                    96.0
                };
                let m = if margin.is_finite() {
                    margin.max(0.0)
                } else {
                    0.0
                } * PT_PER_MM;
                let s = PT_PER_INCH / dpi;
                ([w * s + 2.0 * m, h * s + 2.0 * m], s, [m, m])
            }
            PageSetup::Sheet(paper) => {
                let paper = paper.oriented_for(w, h);
                let (s, off) = paper.fit(w, h);
                (
                    [paper.width * PT_PER_MM, paper.height * PT_PER_MM],
                    s * PT_PER_MM,
                    [off[0] * PT_PER_MM, off[1] * PT_PER_MM],
                )
            }
        }
    }
}

/// The graphics state the stream is in, so each item writes only what
/// changes.
#[derive(Default, PartialEq)]
struct State {
    fill: Option<[u8; 3]>,
    stroke: Option<[u8; 3]>,
    width: Option<f32>,
    cap: Option<LineCap>,
    join: Option<LineJoin>,
    alpha: Option<u8>,
}

fn rgb(c: [u8; 3]) -> [f32; 3] {
    c.map(|v| v as f32 / 255.0)
}

/// The drawing as a PDF file of one page, laid out by `page`. Coordinates
/// are rounded to hundredths of a photo pixel first (and anything not
/// finite becomes 0), so the file holds short numbers and is valid
/// whatever the drawing holds. Cost: linear in the segments, plus deflate
/// of the content stream (about 10 bytes per segment before compression).
pub fn drawing_pdf(drawing: &Drawing, page: PageSetup) -> Vec<u8> {
    let drawing = drawing.rounded(2);
    let (w, h) = (drawing.width.max(1) as f32, drawing.height.max(1) as f32);
    let ([pw, ph], s, [ox, oy]) = page.layout(drawing.width, drawing.height);

    let mut content = Content::new();
    // Photo pixels, y down, onto the page.
    content.transform([s, 0.0, 0.0, -s, ox, ph - oy]);
    content.set_miter_limit(4.0);
    // The paper, and the clip to the drawing.
    let [r, g, b] = rgb(drawing.paper);
    content.set_fill_rgb(r, g, b);
    content.rect(0.0, 0.0, w, h).fill_nonzero();
    content.rect(0.0, 0.0, w, h).clip_nonzero().end_path();

    // A page starts opaque.
    let mut state = State {
        alpha: Some(255),
        ..State::default()
    };
    let mut alphas = BTreeSet::new();
    for item in drawing.layers.iter().flat_map(|l| &l.items) {
        // NaN counts as invisible, as it does in the raster renderer.
        let alpha = (item.opacity.clamp(0.0, 1.0) * 255.0).round();
        if alpha.is_nan() || alpha < 1.0 {
            continue;
        }
        let alpha = alpha as u8;
        if let Paint::Stroke { width, .. } = item.paint {
            // PDF draws a zero width as the thinnest line; SVG draws none.
            if !(width.is_finite() && width > 0.0) {
                continue;
            }
        }
        // A lone move draws nothing in SVG; leave it out here too.
        let paths: Vec<_> = item
            .paths
            .iter()
            .filter(|sp| !sp.segs.is_empty() || sp.closed)
            .collect();
        if paths.is_empty() {
            continue;
        }
        if state.alpha != Some(alpha) {
            alphas.insert(alpha);
            content.set_parameters(Name(format!("A{alpha}").as_bytes()));
        }
        state.alpha = Some(alpha);
        match item.paint {
            Paint::Fill { .. } => {
                if state.fill != Some(item.color) {
                    let [r, g, b] = rgb(item.color);
                    content.set_fill_rgb(r, g, b);
                    state.fill = Some(item.color);
                }
            }
            Paint::Stroke { width, cap, join } => {
                if state.stroke != Some(item.color) {
                    let [r, g, b] = rgb(item.color);
                    content.set_stroke_rgb(r, g, b);
                    state.stroke = Some(item.color);
                }
                if state.width != Some(width) {
                    content.set_line_width(width);
                    state.width = Some(width);
                }
                if state.cap != Some(cap) {
                    content.set_line_cap(match cap {
                        LineCap::Butt => LineCapStyle::ButtCap,
                        LineCap::Round => LineCapStyle::RoundCap,
                        LineCap::Square => LineCapStyle::ProjectingSquareCap,
                    });
                    state.cap = Some(cap);
                }
                if state.join != Some(join) {
                    content.set_line_join(match join {
                        LineJoin::Miter => LineJoinStyle::MiterJoin,
                        LineJoin::Round => LineJoinStyle::RoundJoin,
                        LineJoin::Bevel => LineJoinStyle::BevelJoin,
                    });
                    state.join = Some(join);
                }
            }
        }
        for sp in paths {
            content.move_to(sp.start[0], sp.start[1]);
            for seg in &sp.segs {
                match *seg {
                    Seg::Line(p) => {
                        content.line_to(p[0], p[1]);
                    }
                    Seg::Cubic(a, b, c) => {
                        content.cubic_to(a[0], a[1], b[0], b[1], c[0], c[1]);
                    }
                }
            }
            if sp.closed {
                content.close_path();
            }
        }
        match item.paint {
            Paint::Fill { even_odd: true } => content.fill_even_odd(),
            Paint::Fill { even_odd: false } => content.fill_nonzero(),
            Paint::Stroke { .. } => content.stroke(),
        };
    }
    let stream = deflate(&content.finish());

    let (catalog, tree, page_id, content_id) = (Ref::new(1), Ref::new(2), Ref::new(3), Ref::new(4));
    let gs_ids: Vec<(u8, Ref)> = alphas
        .iter()
        .enumerate()
        .map(|(i, &a)| (a, Ref::new(5 + i as i32)))
        .collect();
    let mut pdf = Pdf::new();
    pdf.catalog(catalog).pages(tree);
    pdf.pages(tree).kids([page_id]).count(1);
    {
        let mut p = pdf.page(page_id);
        p.parent(tree)
            .media_box(Rect::new(0.0, 0.0, pw, ph))
            .contents(content_id);
        let mut res = p.resources();
        if !gs_ids.is_empty() {
            let mut states = res.ext_g_states();
            for (a, id) in &gs_ids {
                states.pair(Name(format!("A{a}").as_bytes()), *id);
            }
            states.finish();
        }
        res.finish();
        p.finish();
    }
    pdf.stream(content_id, &stream).filter(Filter::FlateDecode);
    for (a, id) in &gs_ids {
        let v = *a as f32 / 255.0;
        pdf.ext_graphics(*id)
            .stroking_alpha(v)
            .non_stroking_alpha(v);
    }
    pdf.finish()
}

/// zlib-wrapped deflate, what `/FlateDecode` reads.
fn deflate(data: &[u8]) -> Vec<u8> {
    let mut enc = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::best());
    // Writing to a Vec cannot fail.
    let _ = enc.write_all(data);
    enc.finish().unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::drawing::{Item, Layer, SubPath};
    use std::io::Read;

    fn drawing(items: Vec<Item>) -> Drawing {
        Drawing {
            width: 200,
            height: 100,
            paper: [250, 245, 240],
            layers: vec![Layer {
                id: "base".into(),
                items,
            }],
        }
    }

    fn stroke(opacity: f32) -> Item {
        Item {
            paths: vec![SubPath::from_points(&[[10.0, 10.0], [190.0, 90.0]], false).unwrap()],
            paint: Paint::Stroke {
                width: 2.5,
                cap: LineCap::Round,
                join: LineJoin::Bevel,
            },
            color: [10, 20, 30],
            opacity,
            window: None,
            length: None,
        }
    }

    /// The page's content stream, inflated.
    fn content_of(pdf: &[u8]) -> String {
        let find = |from: usize, what: &[u8]| {
            from + pdf[from..]
                .windows(what.len())
                .position(|w| w == what)
                .unwrap()
        };
        let i = find(0, b"stream\n") + "stream\n".len();
        let j = find(i, b"\nendstream");
        let mut out = String::new();
        flate2::read::ZlibDecoder::new(&pdf[i..j])
            .read_to_string(&mut out)
            .unwrap();
        out
    }

    #[test]
    fn a_page_of_paths_with_their_paint() {
        let fill = Item {
            paths: vec![SubPath::from_points(&[[0.0, 0.0], [5.0, 0.0], [5.0, 5.0]], true).unwrap()],
            paint: Paint::Fill { even_odd: true },
            ..stroke(1.0)
        };
        let pdf = drawing_pdf(
            &drawing(vec![stroke(1.0), fill, stroke(0.5)]),
            PageSetup::DEFAULT,
        );
        let text = String::from_utf8_lossy(&pdf);
        assert!(text.starts_with("%PDF-"));
        assert!(text.contains("/MediaBox [0 0 150 75]"), "{text}");
        assert!(text.contains("/FlateDecode"));
        assert!(!text.contains("/Image"));
        assert!(
            text.contains("/CA 0.5") && text.contains("/ca 0.5"),
            "{text}"
        );
        let c = content_of(&pdf);
        for op in [
            "0.75 0 0 -0.75 0 75 cm",
            "4 M",
            "2.5 w",
            "1 J",
            "2 j",
            "10 10 m\n190 90 l\nS",
            "h\nf*",
            "/A128 gs",
        ] {
            assert!(c.contains(op), "{op} in\n{c}");
        }
        // Opaque items before any translucent one need no state.
        assert_eq!(c.matches(" gs").count(), 1, "{c}");
    }

    #[test]
    fn a_sheet_fits_the_drawing_inside_its_margins() {
        let paper = Paper::parse("A4", 10.0).unwrap();
        let setup = PageSetup::Sheet(paper);
        let ([pw, ph], s, [ox, oy]) = setup.layout(200, 100);
        // Landscape A4, 277 mm wide inside the margins.
        assert!((pw - 297.0 * PT_PER_MM).abs() < 0.01 && (ph - 210.0 * PT_PER_MM).abs() < 0.01);
        assert!((s * 200.0 - 277.0 * PT_PER_MM).abs() < 0.01);
        assert!((ox - 10.0 * PT_PER_MM).abs() < 0.01);
        assert!((oy - (ph - s * 100.0) / 2.0).abs() < 0.01);
        let pdf = drawing_pdf(&drawing(vec![stroke(1.0)]), setup);
        assert!(String::from_utf8_lossy(&pdf).contains("/MediaBox [0 0 841.8"));
    }

    #[test]
    fn nothing_invalid_reaches_the_page() {
        let mut bad = stroke(f32::NAN);
        let mut nan = stroke(1.0);
        nan.paths[0].start = [f32::NAN, f32::INFINITY];
        let mut zero = stroke(1.0);
        zero.paint = Paint::Stroke {
            width: 0.0,
            cap: LineCap::Butt,
            join: LineJoin::Miter,
        };
        bad.paths.push(SubPath::default());
        let mut d = drawing(vec![bad, nan, zero]);
        d.width = 0;
        let pdf = drawing_pdf(
            &d,
            PageSetup::Native {
                dpi: f32::NAN,
                margin: -3.0,
            },
        );
        let c = content_of(&pdf);
        assert!(!c.contains("NaN") && !c.contains("inf"), "{c}");
        assert_eq!(c.matches(" S").count() + c.matches("\nS").count(), 1, "{c}");
    }
}
