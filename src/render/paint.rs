//! The styled scene as pixels, with tiny-skia: anti-aliased, at any scale.

use tiny_skia::{FillRule, Paint as SkPaint, PathBuilder, Pixmap, Stroke, Transform};

use super::drawing::{Drawing, Item, LineCap, LineJoin, Paint, Seg, SubPath};
use super::raster::View;

/// Our sub-paths as one tiny-skia path; `None` when empty.
pub(crate) fn build_path(paths: &[SubPath]) -> Option<tiny_skia::Path> {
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

/// Outputs of at most this many pixels are drawn at twice their size and
/// reduced (16 Mpx: 64 MB of canvas at twice the size, in bands); larger
/// ones at their size.
const SUPERSAMPLED_PIXELS: u64 = 16 << 20;

/// A portrait is drawn in this many bands of rows, in parallel. A fixed
/// number, so the picture is the same for any number of threads; each band
/// walks every path again, so few.
const BANDS: usize = 4;

/// Renders the `view` of a drawing (a region in photo pixels and a zoom),
/// for a portrait: drawn at twice the size and each 2×2 block averaged, so
/// thin lines get the coverage they have (tiny-skia's anti-aliasing alone
/// gives a line under a pixel wide a third less ink and some wider ones
/// more, where librsvg and Chromium give what the geometry says, and
/// hatching's tone is nothing but that coverage); outputs over 16 Mpx are
/// drawn at their size. The rows are drawn in `BANDS` bands on the rayon
/// pool. `None` when the output would be too large for tiny-skia. Cost:
/// O(4 × output pixels + bands × path segments); memory 4 bytes per
/// output pixel and 16 per pixel of the bands being drawn.
pub fn render_drawing(drawing: &Drawing, view: View) -> Option<Pixmap> {
    use rayon::prelude::*;
    let (w, h) = view.output_size();
    if w as u64 * h as u64 > SUPERSAMPLED_PIXELS {
        return render_at_size(drawing, view);
    }
    let mut out = Pixmap::new(w, h)?;
    let (w, h) = (w as usize, h as usize);
    let rows = h.div_ceil(BANDS);
    let zoom = 2.0 * view.zoom;
    let drawn = out
        .data_mut()
        .par_chunks_mut(rows * w * 4)
        .enumerate()
        .map(|(i, dst)| {
            let band_h = dst.len() / (w * 4);
            let mut big = Pixmap::new(2 * w as u32, 2 * band_h as u32)?;
            let transform = Transform::from_translate(-view.x, -view.y)
                .post_scale(zoom, zoom)
                .post_translate(0.0, -2.0 * (i * rows) as f32);
            paint_items(drawing, &mut big.as_mut(), transform);
            let src = big.data();
            let row = 2 * w * 4;
            for (y, out_row) in dst.chunks_exact_mut(w * 4).enumerate() {
                let (top, bottom) = (&src[2 * y * row..][..row], &src[(2 * y + 1) * row..][..row]);
                for (x, px) in out_row.chunks_exact_mut(4).enumerate() {
                    for (c, v) in px.iter_mut().enumerate() {
                        let k = 8 * x + c;
                        let sum = top[k] as u32
                            + top[k + 4] as u32
                            + bottom[k] as u32
                            + bottom[k + 4] as u32;
                        *v = ((sum + 2) / 4) as u8;
                    }
                }
            }
            Some(())
        })
        .collect::<Option<Vec<()>>>();
    drawn.map(|_| out)
}

/// Renders the `view` of a drawing at its size, one sample per pixel as
/// tiny-skia anti-aliases (thin lines get a little less ink than their
/// geometry; see [`render_drawing`]). `None` when the output would be too
/// large for tiny-skia. Cost: O(output pixels + path segments).
pub fn render_at_size(drawing: &Drawing, view: View) -> Option<Pixmap> {
    let (w, h) = view.output_size();
    let mut pixmap = Pixmap::new(w, h)?;
    let transform = Transform::from_translate(-view.x, -view.y).post_scale(view.zoom, view.zoom);
    paint_items(drawing, &mut pixmap.as_mut(), transform);
    Some(pixmap)
}

/// Paints the paper, then every item of the drawing by `transform`, over
/// `target`.
fn paint_items(drawing: &Drawing, target: &mut tiny_skia::PixmapMut, transform: Transform) {
    let [r, g, b] = drawing.paper;
    target.fill(tiny_skia::Color::from_rgba8(r, g, b, 255));
    for layer in &drawing.layers {
        for item in &layer.items {
            let Some(path) = build_path(&item.paths) else {
                continue;
            };
            let paint = sk_paint(item);
            match item.paint {
                Paint::Fill { even_odd } => {
                    let rule = if even_odd {
                        FillRule::EvenOdd
                    } else {
                        FillRule::Winding
                    };
                    target.fill_path(&path, &paint, rule, transform, None);
                }
                Paint::Stroke { width, cap, join } => {
                    let stroke = sk_stroke(width, cap, join);
                    target.stroke_path(&path, &paint, &stroke, transform, None);
                }
            }
        }
    }
}

/// tiny-skia's anti-aliased paint in an item's colour and opacity.
pub(crate) fn sk_paint(item: &Item) -> SkPaint<'static> {
    let mut paint = SkPaint::default();
    let [r, g, b] = item.color;
    let a = (item.opacity.clamp(0.0, 1.0) * 255.0).round() as u8;
    paint.set_color_rgba8(r, g, b, a);
    paint.anti_alias = true;
    paint
}

/// tiny-skia's stroke settings for ours.
pub(crate) fn sk_stroke(width: f32, cap: LineCap, join: LineJoin) -> Stroke {
    Stroke {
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
    }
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

/// An opaque canvas as PNG into `out` (cleared first): 8-bit grey when
/// every pixel is grey, as a black-and-white style's are (a third of the
/// bytes to filter and compress, and a smaller file), else 8-bit RGB.
/// `fast` trades size for speed (animation frames). Cost: one pass to
/// test and pack the pixels, then the encoder's.
pub fn encode_png(
    pixmap: &Pixmap,
    fast: bool,
    out: &mut Vec<u8>,
) -> Result<(), png::EncodingError> {
    let px = pixmap.data();
    let (w, h) = (pixmap.width(), pixmap.height());
    if px.chunks_exact(4).all(|p| p[0] == p[1] && p[1] == p[2]) {
        let luma: Vec<u8> = px.chunks_exact(4).map(|p| p[0]).collect();
        return encode_grey_png(&luma, w, h, fast, out);
    }
    encode_png_as(
        to_rgb(pixmap).as_raw(),
        w,
        h,
        png::ColorType::Rgb,
        fast,
        out,
    )
}

/// An 8-bit grey image (`w × h` bytes, row-major) as PNG into `out`,
/// exactly as [`encode_png`] writes a grey canvas. Cost: the encoder's.
pub fn encode_grey_png(
    luma: &[u8],
    w: u32,
    h: u32,
    fast: bool,
    out: &mut Vec<u8>,
) -> Result<(), png::EncodingError> {
    encode_png_as(luma, w, h, png::ColorType::Grayscale, fast, out)
}

/// The deflate level of a drawing's PNG (not `fast`). With no row filter,
/// level 3 both beats the encoder's default (level 6 after adaptive
/// filtering) on size and takes half its time or less: 10–37 % smaller
/// and 2–3.4× faster on line drawings, hatching and two-tone fills of
/// 640–1024 px (a 1024-px line drawing: 130 KB in 27 ms against 144 KB in
/// 61 ms).
const DRAWING_LEVEL: u8 = 3;

/// `raw` as an 8-bit PNG of `colour` into `out` (cleared first). A drawing
/// is paper with ink on it: its rows are long runs of one value, which
/// deflate matches as they are, while a row filter turns each anti-aliased
/// edge into differences that match nothing; so no filter and
/// [`DRAWING_LEVEL`]. `fast` (animation frames) is the encoder's fastest
/// setting instead, whose run-length matcher needs the adaptive filters
/// (unfiltered it writes 2.4 times the bytes).
fn encode_png_as(
    raw: &[u8],
    w: u32,
    h: u32,
    colour: png::ColorType,
    fast: bool,
    out: &mut Vec<u8>,
) -> Result<(), png::EncodingError> {
    out.clear();
    let mut enc = png::Encoder::new(&mut *out, w, h);
    enc.set_color(colour);
    enc.set_depth(png::BitDepth::Eight);
    // The compression first: setting it picks a filter, which is then set.
    if fast {
        enc.set_compression(png::Compression::Fast);
        enc.set_filter(png::Filter::Adaptive);
    } else {
        enc.set_deflate_compression(png::DeflateCompression::Level(DRAWING_LEVEL));
        enc.set_filter(png::Filter::NoFilter);
    }
    let mut writer = enc.write_header()?;
    writer.write_image_data(raw)?;
    writer.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::render::drawing::Layer;

    fn drawing(items: Vec<Item>) -> Drawing {
        Drawing {
            width: 40,
            height: 30,
            paper: [250, 240, 230],
            layers: vec![Layer {
                id: "test".into(),
                items,
            }],
        }
    }

    fn item(paths: Vec<SubPath>, paint: Paint, opacity: f32) -> Item {
        Item::black(paths, paint, opacity)
    }

    fn square(x0: f32, y0: f32, x1: f32, y1: f32) -> SubPath {
        SubPath::from_points(&[[x0, y0], [x1, y0], [x1, y1], [x0, y1]], true).unwrap()
    }

    /// A drawing of one opaque black stroke from `a` to `b`.
    fn line(a: [f32; 2], b: [f32; 2], width: f32, cap: LineCap, join: LineJoin) -> Drawing {
        let stroke = Paint::Stroke { width, cap, join };
        let path = SubPath::from_points(&[a, b], false).unwrap();
        drawing(vec![item(vec![path], stroke, 1.0)])
    }

    fn luma(img: &image::RgbImage, x: u32, y: u32) -> u8 {
        img.get_pixel(x, y).0[1]
    }

    #[test]
    fn paper_fills_and_a_square_is_ink_exactly_where_it_is() {
        let fill = Paint::Fill { even_odd: false };
        let d = drawing(vec![item(vec![square(10.0, 10.0, 20.0, 20.0)], fill, 1.0)]);
        let img = to_rgb(&render_drawing(&d, View::whole(40, 30)).unwrap());
        assert_eq!(img.dimensions(), (40, 30));
        assert_eq!(img.get_pixel(2, 2).0, [250, 240, 230], "paper");
        assert_eq!(img.get_pixel(15, 15).0, [0, 0, 0], "inside");
        // Pixel-aligned edges: no partial coverage on either side.
        assert_eq!(luma(&img, 10, 15), 0);
        assert_eq!(luma(&img, 9, 15), 240);
        assert_eq!(luma(&img, 19, 15), 0);
        assert_eq!(luma(&img, 20, 15), 240);
    }

    #[test]
    fn even_odd_leaves_the_hole_and_opacity_mixes_with_paper() {
        let rings = vec![square(5.0, 5.0, 35.0, 25.0), square(15.0, 10.0, 25.0, 20.0)];
        let d = drawing(vec![item(
            rings.clone(),
            Paint::Fill { even_odd: true },
            1.0,
        )]);
        let img = to_rgb(&render_drawing(&d, View::whole(40, 30)).unwrap());
        assert_eq!(luma(&img, 7, 7), 0);
        assert_eq!(luma(&img, 20, 15), 240, "the hole");
        let half = drawing(vec![item(rings, Paint::Fill { even_odd: false }, 0.5)]);
        let img = to_rgb(&render_drawing(&half, View::whole(40, 30)).unwrap());
        let g = luma(&img, 20, 15) as i32;
        assert!((g - 120).abs() <= 2, "half ink over paper 240: {g}");
    }

    #[test]
    fn a_one_pixel_line_gets_its_coverage_and_a_zoomed_view_scales_it() {
        // A horizontal line 1 px wide straddling two pixel rows: each row
        // half covered, as librsvg and Chromium draw it.
        let d = line(
            [5.0, 15.0],
            [35.0, 15.0],
            1.0,
            LineCap::Butt,
            LineJoin::Miter,
        );
        let img = to_rgb(&render_drawing(&d, View::whole(40, 30)).unwrap());
        for y in [14, 15] {
            let g = luma(&img, 20, y) as i32;
            assert!((g - 120).abs() <= 8, "row {y}: {g}");
        }
        assert_eq!(luma(&img, 20, 12), 240);
        // A line half a pixel wide inside row 15 covers half of it; drawn
        // at its size, tiny-skia's hairline would give it about a third
        // less, so the double-size drawing is what gets this right.
        let d2 = line(
            [5.0, 15.25],
            [35.0, 15.25],
            0.5,
            LineCap::Butt,
            LineJoin::Miter,
        );
        let img2 = to_rgb(&render_drawing(&d2, View::whole(40, 30)).unwrap());
        let g = luma(&img2, 20, 15) as i32;
        assert!((g - 120).abs() <= 12, "half a pixel of ink: {g}");
        // The region x 0..20, y 10..20 at 2×: the line is 2 px wide, at
        // rows 9 and 10 of a 40×20 image, fully inked.
        let view = View {
            x: 0.0,
            y: 10.0,
            w: 20.0,
            h: 10.0,
            zoom: 2.0,
        };
        let img = to_rgb(&render_drawing(&d, view).unwrap());
        assert_eq!(img.dimensions(), (40, 20));
        assert_eq!(luma(&img, 20, 9), 0);
        assert_eq!(luma(&img, 20, 10), 0);
        assert_eq!(luma(&img, 20, 7), 240);
    }

    #[test]
    fn the_bands_give_one_picture_for_any_number_of_threads() {
        // A round-capped diagonal across every band of a 40 × 30 portrait.
        let d = line(
            [3.0, 1.5],
            [37.0, 28.7],
            1.3,
            LineCap::Round,
            LineJoin::Round,
        );
        let with = |threads| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| render_drawing(&d, View::whole(40, 30)).unwrap())
        };
        let one = with(1);
        assert!(one.data() == with(3).data());
        // The line is whole across the band edges (rows 8, 16 and 24).
        let img = to_rgb(&one);
        for y in [7, 8, 15, 16, 23, 24] {
            let darkest = (0..40).map(|x| luma(&img, x, y)).min().unwrap();
            assert!(darkest < 100, "row {y}: {darkest}");
        }
    }

    #[test]
    fn a_grey_canvas_is_written_as_a_grey_png_and_a_colour_one_as_rgb() {
        let mut p = Pixmap::new(3, 2).unwrap();
        p.fill(tiny_skia::Color::from_rgba8(200, 200, 200, 255));
        let mut out = Vec::new();
        for (fast, colour) in [(true, false), (false, false), (true, true), (false, true)] {
            if colour {
                p.data_mut()[..3].copy_from_slice(&[10, 20, 30]);
            }
            encode_png(&p, fast, &mut out).unwrap();
            let back = image::load_from_memory(&out).unwrap();
            let want = if colour {
                image::ColorType::Rgb8
            } else {
                image::ColorType::L8
            };
            assert_eq!(back.color(), want);
            assert_eq!(back.to_rgb8().into_raw(), to_rgb(&p).into_raw());
        }
    }

    /// Thin anti-aliased strokes on paper, as a portrait is: unfiltered at
    /// [`DRAWING_LEVEL`], the PNG reads back to the same pixels and is
    /// smaller than the encoder's default (adaptive filters, level 6).
    #[test]
    fn a_drawing_compresses_better_unfiltered() {
        let paths: Vec<SubPath> = (0..40)
            .map(|k| {
                let y = 4.0 + 5.3 * k as f32;
                SubPath {
                    start: [3.0, y],
                    segs: vec![Seg::Cubic(
                        [60.0, y - 9.0],
                        [140.0, y + 11.0],
                        [217.0, y + 0.4],
                    )],
                    closed: false,
                }
            })
            .collect();
        let stroke = Paint::Stroke {
            width: 1.3,
            cap: LineCap::Round,
            join: LineJoin::Round,
        };
        let mut d = drawing(vec![item(paths, stroke, 1.0)]);
        (d.width, d.height) = (220, 220);
        d.paper = [255; 3];
        let p = render_drawing(&d, View::whole(220, 220)).unwrap();
        let mut ours = Vec::new();
        encode_png(&p, false, &mut ours).unwrap();
        let back = image::load_from_memory(&ours).unwrap();
        assert_eq!(back.to_rgb8().into_raw(), to_rgb(&p).into_raw());
        let grey: Vec<u8> = p.data().chunks_exact(4).map(|px| px[0]).collect();
        let mut default = Vec::new();
        use image::ImageEncoder;
        image::codecs::png::PngEncoder::new(&mut default)
            .write_image(&grey, 220, 220, image::ExtendedColorType::L8)
            .unwrap();
        assert!(
            ours.len() < default.len(),
            "{} vs {}",
            ours.len(),
            default.len()
        );
    }
}
