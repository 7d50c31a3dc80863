//! `linemorph portrait`: the styled portrait as SVG, SVGZ, PNG or a viewer
//! page, and optionally its FLRec.

use std::path::{Path, PathBuf};

use clap::Args;

use linemorph::portrait::{analyze, line_art_scene, portrait_scene, style_lod, styled_record};
use linemorph::raster::Bitmap;
use linemorph::render::drawing::{decimals_for, Drawing};
use linemorph::render::html::viewer_html;
use linemorph::render::paint::render_drawing;
use linemorph::render::pdf::{drawing_pdf, PageSetup};
use linemorph::render::plotter::{plot, Order, Paper};
use linemorph::render::styling::{style_portrait, style_scene};
use linemorph::render::svg::{gzip, to_svg, to_svg_at};
use linemorph::render::{render_two_tone, View};
use linemorph::scene::Scene;
use linemorph::style::Style;

use super::input::{load, parse_frect, AnalysisArgs, LodArgs, PhotoArgs};
use super::output::{check_distinct, check_not_input, pixmap_png, png_bytes, write_atomic, Staged};
use super::style::StyleArg;
use super::CliError;

/// Arguments of `linemorph portrait`.
#[derive(Args, Debug)]
pub struct PortraitArgs {
    #[command(flatten)]
    photo: PhotoArgs,
    /// Output file: .svg (vector), .svgz (gzipped SVG), .pdf (vector, for print), .png (raster) or .html (a viewer with pan, zoom and level of detail); - for standard output (with --format).
    #[arg(
        short,
        long,
        value_name = "OUT.svg|OUT.svgz|OUT.pdf|OUT.png|OUT.html|-"
    )]
    output: PathBuf,
    /// The output format, whatever the name: svg, svgz, pdf, png or html (needed for -o -).
    #[arg(long, value_name = "FORMAT")]
    format: Option<String>,
    #[command(flatten)]
    style: StyleArg,
    /// Also write the feature-line record as JSON.
    #[arg(long, value_name = "FLREC.json")]
    flrec: Option<PathBuf>,
    #[command(flatten)]
    analysis: AnalysisArgs,
    #[command(flatten)]
    lod: LodArgs,
    /// Render only this region of the photo (pixels), enlarged by --zoom.
    #[arg(long, value_name = "X,Y,W,H", value_parser = parse_frect)]
    view: Option<[f32; 4]>,
    /// Zoom factor of the view; line-length thresholds shrink by it, so finer lines appear.
    #[arg(long, value_name = "Z", default_value_t = 1.0)]
    zoom: f32,
    /// PNG resolution: output pixels per photo pixel, on top of --zoom (no effect on detail).
    #[arg(long, value_name = "S", conflicts_with = "width")]
    scale: Option<f32>,
    /// PNG width in pixels (sets --scale to fit).
    #[arg(long, value_name = "PX")]
    width: Option<u32>,
    /// The two-tone illustration only: with a PNG output, exactly the two-tone bitmap.
    #[arg(long)]
    no_details: bool,
    /// Write a pen-plotter SVG: the lines a pen draws (no fills), in mm on --paper, one layer per pen colour, ordered to cut pen-up travel.
    #[arg(long)]
    plotter: bool,
    /// Paper of the plotter SVG (default A4) or the PDF (default: the photo at 96 dpi): A3, A4, A5, Letter, Legal or WxHmm (turned to landscape for a wide photo).
    #[arg(long, value_name = "SIZE")]
    paper: Option<String>,
    /// Margin on every side of the --paper sheet (default 10), or around the photo-sized PDF page (default 0), mm.
    #[arg(long, value_name = "MM")]
    margin: Option<f32>,
    /// Plotter pen width for the preview stroke, mm.
    #[arg(long, value_name = "MM", default_value_t = 0.3, requires = "plotter")]
    pen_width: f32,
    /// Plotter path order: as the portrait lists them, greedy nearest-neighbour, or greedy then 2-opt.
    #[arg(long, value_enum, default_value = "optimized", requires = "plotter")]
    plot_order: PlotOrder,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum PlotOrder {
    /// The order of the portrait's layers and strokes.
    None,
    /// Lines that touch merged, then nearest-neighbour order.
    Greedy,
    /// Greedy, then 2-opt passes.
    Optimized,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Svg,
    Svgz,
    Pdf,
    Png,
    Html,
}

fn output_kind(path: &Path, format: Option<&str>) -> Result<Kind, CliError> {
    match super::output::format_name(path, format, "svg|svgz|pdf|png|html")?.as_deref() {
        Some("svg") => Ok(Kind::Svg),
        Some("svgz") => Ok(Kind::Svgz),
        Some("pdf") => Ok(Kind::Pdf),
        Some("png") => Ok(Kind::Png),
        Some("html" | "htm") => Ok(Kind::Html),
        _ => Err(CliError::usage_at(
            path,
            "unknown output type; name it .svg, .svgz, .pdf, .png or .html".into(),
        )),
    }
}

/// Photo pixels per inch of a PDF page without `--paper`: the CSS pixel,
/// so one photo pixel is 0.75 pt.
const PDF_DPI: f32 = 96.0;

/// The `--paper` sheet with `margin` mm, or the usage error naming both.
fn sheet(paper: &str, margin: f32) -> Result<Paper, CliError> {
    Paper::parse(paper, margin).ok_or_else(|| {
        CliError::usage(format!(
            "--paper {paper} with --margin {margin}: name A3, A4, A5, Letter or Legal, or give WxHmm, with margins narrower than half the sheet"
        ))
    })
}

/// Runs `linemorph portrait`.
pub fn run(a: PortraitArgs) -> Result<(), CliError> {
    let kind = output_kind(&a.output, a.format.as_deref())?;
    let paper = if a.plotter {
        if kind != Kind::Svg {
            return Err(CliError::usage_at(
                &a.output,
                "--plotter writes an SVG; name the output .svg".into(),
            ));
        }
        if !(a.pen_width > 0.0 && a.pen_width <= 10.0) {
            return Err(CliError::usage(format!(
                "--pen-width must be within (0, 10] mm, got {}",
                a.pen_width
            )));
        }
        Some(sheet(
            a.paper.as_deref().unwrap_or("A4"),
            a.margin.unwrap_or(10.0),
        )?)
    } else {
        None
    };
    let page = if kind == Kind::Pdf {
        match &a.paper {
            Some(p) => PageSetup::Sheet(sheet(p, a.margin.unwrap_or(10.0))?),
            None => {
                let margin = a.margin.unwrap_or(0.0);
                if !(0.0..=1000.0).contains(&margin) {
                    return Err(CliError::usage(format!(
                        "--margin must be within [0, 1000] mm, got {margin}"
                    )));
                }
                PageSetup::Native {
                    dpi: PDF_DPI,
                    margin,
                }
            }
        }
    } else {
        PageSetup::DEFAULT
    };
    if paper.is_none() && kind != Kind::Pdf && (a.paper.is_some() || a.margin.is_some()) {
        return Err(CliError::usage(
            "--paper and --margin apply to --plotter and to a .pdf output".into(),
        ));
    }
    if !(a.zoom > 0.0 && a.zoom <= 64.0) {
        return Err(CliError::usage(format!(
            "--zoom must be within (0, 64], got {}",
            a.zoom
        )));
    }
    if let Some(s) = a.scale {
        if !(s > 0.0 && s <= 64.0) {
            return Err(CliError::usage(format!(
                "--scale must be within (0, 64], got {s}"
            )));
        }
    }
    let mut inputs = vec![a.photo.photo.as_path()];
    if let Some(r) = &a.photo.regions {
        inputs.push(r.as_path());
    }
    check_not_input(&a.output, &inputs)?;
    if let Some(f) = &a.flrec {
        check_not_input(f, &inputs)?;
        check_distinct(&[&a.output, f])?;
    }
    let style = a.style.load()?;
    let opts = a.analysis.options()?.for_style(&style);
    let photo = load(&a.photo)?;
    let used =
        linemorph::portrait::window_enlargement(&photo.layout, opts.enlarge, opts.detail_face);
    // Only an enlargement asked for is worth a word: the default follows
    // the face.
    if a.analysis.enlarge.is_some() && used < opts.enlarge {
        say!(
            "linemorph: {}: --enlarge {} is lowered to {used:.2} for windows this large (an enlarged window has at most {} pixels)",
            a.photo.photo.display(),
            opts.enlarge,
            linemorph::portrait::MAX_WINDOW_PIXELS
        );
    }
    let (w, h) = photo.rgb.dimensions();
    let mut view = match a.view {
        Some([x, y, vw, vh]) => View {
            x,
            y,
            w: vw,
            h: vh,
            zoom: a.zoom,
        },
        None => View {
            zoom: a.zoom,
            ..View::whole(w, h)
        },
    };
    let lod_zoom = view.zoom;
    if let Some(px) = a.width {
        view.zoom = px.max(1) as f32 / view.w;
    } else if let Some(s) = a.scale {
        view.zoom *= s;
    }
    let (ow, oh) = view.output_size();
    if ow as u64 * oh as u64 > 100_000_000 {
        return Err(CliError::usage(format!(
            "the output would be {ow}×{oh} pixels; reduce --zoom, --scale, --width or --view"
        )));
    }
    let mut lod = a.lod.apply(style_lod(photo.layout.face.w as f32, &style))?;
    lod.zoom = lod_zoom;
    if a.no_details {
        lod.min_length = [f32::INFINITY; 5];
        lod.keep_dots = false;
    }
    // The viewer does its own level of detail: it gets every stroke and the
    // thresholds.
    let thresholds = lod.min_length;
    if kind == Kind::Html {
        lod.min_length = [0.0; 5];
        lod.zoom = 1.0;
    }
    if photo.art {
        if let Some(f) = &a.flrec {
            return Err(CliError::usage_at(
                f,
                "line art has no feature-line record; --flrec needs a photo".into(),
            ));
        }
        let mut scene = line_art_scene(&photo.luma, &style);
        if a.no_details {
            scene.strokes.clear();
            scene.dots.clear();
        }
        let bytes = match &paper {
            Some(paper) => plotter_bytes(&scene, &style, paper, &a),
            None => {
                let drawing = style_scene(&scene, &style);
                drawing_bytes(&a, kind, &drawing, view, None, thresholds, page)?
            }
        };
        return write_atomic(&a.output, &bytes);
    }
    let analysis = analyze(&photo.luma, photo.red().as_ref(), &photo.layout, &opts);
    let rec = styled_record(&analysis, &lod, &style);
    let scene = portrait_scene(&analysis, &rec, &lod, &style);
    let bytes = match &paper {
        Some(paper) => plotter_bytes(&scene, &style, paper, &a),
        None => {
            let drawing = style_portrait(&scene, &style);
            let two_tone = a.no_details.then_some(&analysis.two_tone);
            drawing_bytes(&a, kind, &drawing, view, two_tone, thresholds, page)?
        }
    };
    // The portrait and its record are renamed into place together.
    let mut out = Staged::default();
    out.add(&a.output, &bytes)?;
    if let Some(path) = &a.flrec {
        out.add(path, rec.to_json().as_bytes())?;
    }
    out.commit()
}

/// The plotter SVG of a scene on `paper`, its lines ordered per pen as the
/// flags ask; prints the pen-down and pen-up lengths on stderr.
fn plotter_bytes(scene: &Scene, style: &Style, paper: &Paper, a: &PortraitArgs) -> Vec<u8> {
    let how = match a.plot_order {
        PlotOrder::None => Order::AsIs,
        PlotOrder::Greedy => Order::Greedy,
        PlotOrder::Optimized => Order::Optimized,
    };
    let p = plot(scene, style, paper, how, a.pen_width);
    say!(
        "plotter: {} lines for {} pen(s) on {}×{} mm: pen down {:.2} m, pen up {:.2} m",
        p.lines,
        p.pens,
        p.paper.width,
        p.paper.height,
        p.down / 1000.0,
        p.up / 1000.0
    );
    p.svg.into_bytes()
}

/// The drawing encoded as the output asks: the viewer page (with the level
/// of detail `thresholds`), the SVG or SVGZ of `view`, the PDF of the whole
/// drawing laid out on `page`, or the PNG of `view` (exactly the `two_tone`
/// bitmap when given, for `--no-details`).
fn drawing_bytes(
    a: &PortraitArgs,
    kind: Kind,
    drawing: &Drawing,
    view: View,
    two_tone: Option<&Bitmap>,
    thresholds: [f32; 5],
    page: PageSetup,
) -> Result<Vec<u8>, CliError> {
    let (w, h) = (drawing.width, drawing.height);
    // Rounded once to what the output shows, so the SVG and the PNG of
    // one view draw the same points.
    let decimals = match kind {
        Kind::Html => 2,
        _ => decimals_for(view.zoom),
    };
    let drawing = &drawing.rounded(decimals);
    let bytes = match kind {
        Kind::Html => {
            let title = a
                .photo
                .photo
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            // The viewer zooms in: two decimals keep 0.1 px up to 10×.
            let svg = to_svg_at(drawing, View::whole(w, h), decimals);
            viewer_html(&title, &svg, thresholds).into_bytes()
        }
        Kind::Svg => to_svg(drawing, view).into_bytes(),
        Kind::Svgz => gzip(&to_svg(drawing, view)),
        Kind::Pdf => drawing_pdf(drawing, page),
        Kind::Png => match two_tone {
            Some(tt) => png_bytes(&render_two_tone(tt, view))?,
            None => {
                let pixmap = render_drawing(drawing, view).ok_or_else(|| {
                    let (ow, oh) = view.output_size();
                    CliError::usage(format!("cannot render a {ow}×{oh} image"))
                })?;
                pixmap_png(&pixmap)?
            }
        },
    };
    Ok(bytes)
}
