//! The portrait generator: from a photo's luma and its face layout to the
//! two-tone illustration, the line layer (coherent lines over the whole
//! photo), the freckles and the feature-line record.
//!
//! For each of the five windows: crop, enlarge, detect edges, drop the edges
//! that repeat the two-tone illustration's contours, thin to a skeleton,
//! track the skeleton into lines and dots, and map them back to the photo.
//! When the line layer is drawn too, the parts of detail lines that trace
//! one of its lines are left out of the drawing (not of the record), so a
//! crease is drawn once.

use image::GrayImage;

use crate::face::{Layout, Rect, Window, WindowName};
use crate::lines::coherent::{line_layer, LineLayer, LineParams};
use crate::lines::fit::FitParams;
use crate::lines::track::{chain_length, track};
use crate::lines::{Dot, FeatureLine, FlRec, LevelOfDetail};
use crate::raster::blobs::{dark_blobs, BlobParams};
use crate::raster::boundary::near_boundary;
use crate::raster::dt::feature_transform;
use crate::raster::edges::{detect, gaussian_blur, EdgeOperator, EdgeParams};
use crate::raster::flow::FdogParams;
use crate::raster::otsu::{histogram, otsu_threshold, two_tone};
use crate::raster::resize::{enlarge, shrink};
use crate::raster::thin::thin;
use crate::raster::{Bitmap, GrayF};
use crate::render::drawing::Drawing;
use crate::render::hatch::Tone;
use crate::render::styling::{pen_for_face, pen_scale, style_portrait};
use crate::scene::{add_line_layer, art_scene, build_scene, Scene};
use crate::style::{BaseMode, Dots, Style};

/// A photo (or line art) ready to be drawn: its luma, where its face is,
/// and whether it is line art. The front door of the library for one
/// portrait; [`crate::Animation`] morphs several.
///
/// ```
/// use linemorph::{style::Style, Portrait};
/// let photo = image::RgbImage::from_pixel(64, 64, image::Rgb([200, 180, 160]));
/// let portrait = Portrait::from_photo(&photo);
/// let svg = portrait.svg(&Style::default());
/// assert!(svg.starts_with("<svg"));
/// ```
#[derive(Clone, Debug)]
pub struct Portrait {
    luma: GrayImage,
    /// The photo's redness, when its colour is known.
    red: Option<GrayImage>,
    layout: Layout,
    art: bool,
}

impl Portrait {
    /// A photo: its BT.601 luma, the face found by the detector (or a
    /// centred box when none is found), the eye windows refined. Cost: the
    /// face detector, O(pixels) at several scales.
    pub fn from_photo(rgb: &image::RgbImage) -> Portrait {
        let luma = crate::raster::luma::luma(rgb);
        let (w, h) = luma.dimensions();
        let face =
            crate::face::detect_face(&luma).unwrap_or_else(|| crate::face::centred_box(w, h));
        Portrait::with_face(luma, face).with_colour(rgb)
    }

    /// The same portrait knowing the photo's colour (`rgb`, the size of its
    /// luma; another size is ignored): the line layer then draws the lips'
    /// outline, a change of hue that luma all but loses (see
    /// [`crate::lines::lips`]). Cost: one pass over the photo.
    pub fn with_colour(mut self, rgb: &image::RgbImage) -> Portrait {
        if !self.art && rgb.dimensions() == self.luma.dimensions() {
            self.red = Some(crate::raster::luma::redness(rgb));
        }
        self
    }

    /// A photo's luma with its face box given (photo pixels); the windows
    /// are laid out from it and the eyes refined. A box that does not fit
    /// is clipped to the photo.
    pub fn with_face(luma: GrayImage, face: Rect) -> Portrait {
        let (w, h) = luma.dimensions();
        let face = face.expanded(0.0, w, h);
        let layout = crate::face::refine_eyes(&crate::face::layout_from_face(face, w, h), &luma);
        Portrait {
            luma,
            red: None,
            layout,
            art: false,
        }
    }

    /// A photo's luma with a full layout (face box and windows), used as
    /// it is; an error (see [`Layout::check`]) if it does not fit the photo.
    pub fn with_layout(luma: GrayImage, layout: Layout) -> Result<Portrait, crate::Error> {
        let (w, h) = luma.dimensions();
        layout.check(w, h).map_err(crate::Error::Regions)?;
        Ok(Portrait {
            luma,
            red: None,
            layout,
            art: false,
        })
    }

    /// Line art rendered on white (its luma): its ink is the drawing, and
    /// `face` (photo pixels) is where the face is, for aligning it with
    /// others in an animation.
    pub fn line_art(luma: GrayImage, face: Rect) -> Portrait {
        let (w, h) = luma.dimensions();
        Portrait {
            layout: crate::face::layout_from_face(face.expanded(0.0, w, h), w, h),
            luma,
            red: None,
            art: true,
        }
    }

    /// Width and height, pixels.
    pub fn size(&self) -> (u32, u32) {
        self.luma.dimensions()
    }

    /// The face box and windows.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// The luma it is drawn from.
    pub fn luma(&self) -> &GrayImage {
        &self.luma
    }

    /// Whether it is line art (drawn as it is, not analysed as a photo).
    pub fn is_line_art(&self) -> bool {
        self.art
    }

    /// The unstyled vector portrait for `style`, photo pixels: the analysis
    /// the style needs, the record filtered at the style's level of detail,
    /// fitted. Cost: the analysis, about O(pixels) (see [`analyze`]).
    pub fn scene(&self, style: &Style) -> Scene {
        if self.art {
            return line_art_scene(&self.luma, style);
        }
        let opts = AnalysisOptions::default().for_style(style);
        let analysis = analyze(&self.luma, self.red.as_ref(), &self.layout, &opts);
        let lod = style_lod(self.layout.face.w as f32, style);
        let rec = styled_record(&analysis, &lod, style);
        portrait_scene(&analysis, &rec, &lod, style)
    }

    /// The styled drawing, photo pixels. Cost: [`scene`](Self::scene) and
    /// styling.
    pub fn drawing(&self, style: &Style) -> Drawing {
        let scene = self.scene(style);
        style_portrait(&scene, style)
    }

    /// The portrait as an SVG document at the photo's size.
    pub fn svg(&self, style: &Style) -> String {
        let (w, h) = self.size();
        crate::render::svg::to_svg(&self.drawing(style), crate::render::View::whole(w, h))
    }

    /// The portrait as an RGB raster at the photo's size (drawn at twice the
    /// size and reduced, as [`crate::render::paint::render_drawing`] does).
    /// `None` when the canvas would be too large to allocate.
    pub fn raster(&self, style: &Style) -> Option<image::RgbImage> {
        let (w, h) = self.size();
        let pixmap = crate::render::paint::render_drawing(
            &self.drawing(style),
            crate::render::View::whole(w, h),
        )?;
        Some(crate::render::paint::to_rgb(&pixmap))
    }
}

/// Where the Otsu histogram comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ThresholdSource {
    /// The face box grown by a margin: robust to dark backgrounds.
    Face,
    /// The whole photo, as the paper did.
    Image,
    /// A fixed threshold: ink is `luma <= t`.
    Fixed(u8),
}

/// How much the face box is grown, per side and as a fraction of its size,
/// for the face histogram: enough to take in hair and the neck's shadow, so
/// that the dark features have their share of the histogram.
pub const FACE_HISTOGRAM_MARGIN: f32 = 0.15;

/// The most pixels an enlarged window may have (2048²): a window that
/// large already resolves a face's finest lines, and each of its pixels
/// costs about 25 bytes of edge-detection scratch.
pub const MAX_WINDOW_PIXELS: f32 = 4_194_304.0;

/// The widest a face is, by default, once its windows are enlarged:
/// pixels. The line layer reads a face at most 320 px wide
/// ([`crate::lines::coherent::LineParams::max_face`]), and the windows'
/// detail lines, finer, need no more than twice that: the windows of a
/// larger face are enlarged less (a 700-px face's not at all), which draws
/// the same lines in a quarter of the pixels.
pub const DETAIL_FACE: f32 = 640.0;

/// The enlargement the windows of `layout` get for a requested `enlarge`:
/// the same for every window, at most `enlarge`, at most what brings the
/// face to `detail_face` pixels, and small enough that the largest window
/// stays within [`MAX_WINDOW_PIXELS`] (but never below 1: a window is
/// never reduced). Cost: constant.
pub fn window_enlargement(layout: &Layout, enlarge: f32, detail_face: f32) -> f32 {
    let largest = layout
        .windows
        .iter()
        .map(|w| w.rect.w as f32 * w.rect.h as f32)
        .fold(0.0f32, f32::max);
    if largest <= 0.0 {
        return enlarge;
    }
    let by_face = if layout.face.w > 0 {
        detail_face / layout.face.w as f32
    } else {
        f32::INFINITY
    };
    enlarge
        .min((MAX_WINDOW_PIXELS / largest).sqrt())
        .min(by_face)
        .max(1.0)
}

/// Settings of the analysis.
#[derive(Clone, Debug, PartialEq)]
pub struct AnalysisOptions {
    /// The edge operator for detail lines.
    pub operator: EdgeOperator,
    /// Its parameters (at the enlarged window's scale).
    pub edge_params: EdgeParams,
    /// Enlargement of each window before edge detection (default 2),
    /// lowered where a window would exceed [`MAX_WINDOW_PIXELS`] or the face
    /// `detail_face` (see [`window_enlargement`]).
    pub enlarge: f32,
    /// The widest the face may be in an enlarged window, pixels (default
    /// [`DETAIL_FACE`]; infinity for no bound, as for an enlargement asked
    /// for by hand).
    pub detail_face: f32,
    /// Detail edges within this many photo pixels of a two-tone boundary
    /// are dropped as main contours (default 2).
    pub contour_margin: f32,
    /// Where the two-tone threshold comes from.
    pub threshold: ThresholdSource,
    /// The line layer's settings, or `None` for no line layer.
    pub lines: Option<LineParams>,
    /// Whether freckles are sought (see [`freckles`]).
    pub freckles: bool,
    /// Whether the photo's tone is kept, for hatching (see [`tone`]).
    pub tone: bool,
}

impl Default for AnalysisOptions {
    fn default() -> Self {
        AnalysisOptions {
            operator: EdgeOperator::LogCanny,
            edge_params: EdgeParams::default(),
            enlarge: 2.0,
            detail_face: DETAIL_FACE,
            contour_margin: 2.0,
            threshold: ThresholdSource::Face,
            lines: Some(LineParams::default()),
            freckles: true,
            tone: false,
        }
    }
}

impl AnalysisOptions {
    /// These options with the parts `style` draws: the line layer with the
    /// style's settings (or none), and freckles when its dots are freckles.
    pub fn for_style(mut self, style: &Style) -> Self {
        self.lines = style.lines.draw.then(|| line_params(style));
        self.freckles = style.detail.dots == Dots::Freckles;
        self.tone = style.hatch.draw;
        self
    }
}

/// The result of the analysis of one photo.
#[derive(Clone, Debug, PartialEq)]
pub struct Analysis {
    /// The Otsu (or fixed) threshold used: ink is `luma <= threshold`.
    pub threshold: u8,
    /// The two-tone illustration, photo size.
    pub two_tone: Bitmap,
    /// Every tracked line and dot, before any level-of-detail filtering.
    pub flrec: FlRec,
    /// The line layer, when asked for.
    pub lines: Option<LineLayer>,
    /// The freckles found on the face, when asked for (each assigned to the
    /// window it lies in, or the nearest).
    pub freckles: Vec<Dot>,
    /// The photo's tone, when asked for.
    pub tone: Option<Tone>,
    /// The face box's width, photo pixels, that the pen is sized by.
    pub face_width: f32,
}

/// The rectangles of the two eye windows, photo pixels.
fn eye_rects(layout: &Layout) -> Vec<Rect> {
    layout
        .windows
        .iter()
        .filter(|w| matches!(w.name, WindowName::LE | WindowName::RE))
        .map(|w| w.rect)
        .collect()
}

/// The threshold for `luma` by the chosen source.
pub fn threshold_for(luma: &GrayImage, layout: &Layout, source: ThresholdSource) -> u8 {
    match source {
        ThresholdSource::Fixed(t) => t,
        ThresholdSource::Image => otsu_threshold(&histogram(luma, None)),
        ThresholdSource::Face => {
            let r = layout
                .face
                .expanded(FACE_HISTOGRAM_MARGIN, luma.width(), luma.height());
            otsu_threshold(&histogram(luma, Some((r.x, r.y, r.w, r.h))))
        }
    }
}

/// Runs the whole analysis of a photo's luma, and of its redness `red` (see
/// [`crate::raster::luma::redness`]) when it has colour: the line layer
/// reads the lips' outline from it. Cost: O(photo pixels) for the
/// two-tone image, the line layer and their distance transforms, plus
/// O(enlarged window pixels) per window.
pub fn analyze(
    luma: &GrayImage,
    red: Option<&GrayImage>,
    layout: &Layout,
    opts: &AnalysisOptions,
) -> Analysis {
    // A layout that does not fit the photo would read outside it.
    let (w, h) = luma.dimensions();
    let clipped;
    let layout = if layout.check(w, h).is_ok() {
        layout
    } else {
        clipped = layout.clipped(w, h);
        &clipped
    };
    let opts = &AnalysisOptions {
        enlarge: window_enlargement(layout, opts.enlarge, opts.detail_face),
        ..opts.clone()
    };
    let threshold = threshold_for(luma, layout, opts.threshold);
    let tt = two_tone(luma, threshold);
    // The line layer, the windows' detail lines and the skin's blobs read
    // the photo independently: they run side by side.
    let (lines, (flrec, blobs)) = rayon::join(
        || {
            opts.lines
                .as_ref()
                .map(|p| line_layer(luma, red, layout.face, &eye_rects(layout), p))
        },
        || {
            rayon::join(
                || detail_lines(luma, layout, &tt, opts),
                || opts.freckles.then(|| skin_blobs(luma, layout)),
            )
        },
    );
    let freckles = blobs.map_or_else(Vec::new, |b| away_from_lines(b, layout, lines.as_ref()));
    Analysis {
        threshold,
        two_tone: tt,
        flrec,
        lines,
        freckles,
        tone: opts.tone.then(|| tone(luma, layout.face.w as f32)),
        face_width: layout.face.w as f32,
    }
}

/// The detail lines and dots of the five windows (FLRec): each window
/// enlarged, its edges found, the two-tone contours dropped, thinned and
/// tracked, in photo pixels.
fn detail_lines(luma: &GrayImage, layout: &Layout, tt: &Bitmap, opts: &AnalysisOptions) -> FlRec {
    let mut flrec = FlRec {
        width: luma.width(),
        height: luma.height(),
        scale: opts.enlarge,
        windows: layout.windows.iter().map(|&w| w.into()).collect(),
        lines: Vec::new(),
        dots: Vec::new(),
    };
    let (w, h) = luma.dimensions();
    for win in layout.windows.iter().filter(|w_| w_.rect.fits_in(w, h)) {
        let edges = window_edges(luma, win, opts);
        let (sx, sy) = scales(win, &edges);
        let kept = drop_contours(&edges, win, (sx, sy), tt, opts.contour_margin);
        let skeleton = thin(&kept);
        let tracks = track(&skeleton);
        let to_photo = |(x, y): (u32, u32)| {
            [
                win.rect.x as f32 + x as f32 / sx,
                win.rect.y as f32 + y as f32 / sy,
            ]
        };
        // Lengths are measured at the enlarged scale, then brought back.
        let len_scale = 2.0 / (sx + sy);
        for chain in tracks.lines {
            flrec.lines.push(FeatureLine {
                window: win.name,
                length: (chain_length(&chain.points, chain.closed) * len_scale as f64) as f32,
                closed: chain.closed,
                points: chain.points.iter().map(|&p| to_photo(p)).collect(),
            });
        }
        for p in tracks.dots {
            let [x, y] = to_photo(p);
            flrec.dots.push(Dot {
                window: win.name,
                x,
                y,
                r: 0.0,
            });
        }
    }
    flrec
}

/// How wide the face is, at most, in the cells of the tone map: its
/// shading needs no finer grid.
pub const TONE_FACE_CELLS: f32 = 160.0;

/// The photo's tone for hatching: its luma blurred at 1.5 % of the face
/// width (the scale of the face's shading, not of its pores), on a grid
/// where the face is at most [`TONE_FACE_CELLS`] cells wide. Cost: an area
/// reduction and a blur, O(photo pixels).
pub fn tone(luma: &GrayImage, face_width: f32) -> Tone {
    let (w, h) = luma.dimensions();
    let unit = (face_width / TONE_FACE_CELLS).max(1.0);
    let (tw, th) = (
        ((w as f32 / unit).round() as usize).max(1),
        ((h as f32 / unit).round() as usize).max(1),
    );
    let small = shrink(&GrayF::from_luma(luma), tw, th);
    let unit = w as f32 / tw as f32;
    Tone {
        map: gaussian_blur(&small, 0.015 * face_width / unit),
        unit,
        face_width,
    }
}

/// Where the line layer already draws: its ink grown by a margin, at the
/// layer's working scale, to leave out the parts of detail strokes that
/// would draw the same crease twice.
struct LineMask {
    near: Bitmap,
    unit: f32,
}

impl LineMask {
    fn new(layer: &LineLayer, margin: f32) -> Self {
        let m = margin.max(0.0) / layer.unit;
        let near = match feature_transform(&layer.ink) {
            Ok(ft) => Bitmap::from_fn(layer.ink.width(), layer.ink.height(), |x, y| {
                ft.distance(x, y) <= m
            }),
            Err(_) => Bitmap::new(layer.ink.width(), layer.ink.height()),
        };
        LineMask {
            near,
            unit: layer.unit,
        }
    }

    /// Whether the photo point `p` lies near a line.
    fn covers(&self, p: [f32; 2]) -> bool {
        let (w, h) = (self.near.width(), self.near.height());
        if w == 0 || h == 0 || !(p[0] >= 0.0 && p[1] >= 0.0) {
            return false;
        }
        let (x, y) = ((p[0] / self.unit) as usize, (p[1] / self.unit) as usize);
        x < w && y < h && self.near.get(x, y)
    }
}

/// A detail line of the record without the parts that lie on the line
/// layer: the runs of its points away from every line, each of at least
/// `min_points` points and `min_length` photo pixels (a closed line cut
/// open at its covered parts).
fn uncovered_runs(
    line: &FeatureLine,
    mask: &LineMask,
    min_points: usize,
    min_length: f32,
) -> Vec<FeatureLine> {
    let free: Vec<bool> = line.points.iter().map(|&p| !mask.covers(p)).collect();
    if free.iter().all(|&f| f) {
        return vec![line.clone()];
    }
    let n = line.points.len();
    // Start a closed line's walk at a covered point, so no run wraps.
    let start = if line.closed {
        free.iter().position(|&f| !f).unwrap_or(0)
    } else {
        0
    };
    let mut runs = Vec::new();
    let mut run: Vec<[f32; 2]> = Vec::new();
    for k in 0..n {
        let i = (start + k) % n;
        if free[i] {
            run.push(line.points[i]);
        } else if !run.is_empty() {
            runs.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        runs.push(run);
    }
    runs.into_iter()
        .filter(|r| r.len() >= min_points.max(2))
        .map(|points| FeatureLine {
            window: line.window,
            length: points
                .windows(2)
                .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
                .sum(),
            closed: false,
            points,
        })
        .filter(|l| l.length >= min_length)
        .collect()
}

/// How far from every line a freckle lies, as a fraction of the face
/// width: nearer, a dark blob is part of the feature the line draws (a lash,
/// the corner of an eye or a lip, a strand at the hairline).
pub const FRECKLE_CLEARANCE: f32 = 0.02;

/// The face width, pixels, at which freckles are sought (a wider face is
/// scaled down to it): the smallest freckle sought, 0.4 % of the face, is
/// then about a pixel across, and the line layer works at this scale too.
pub const FRECKLE_FACE: f32 = 320.0;

/// Freckles and moles on the face: small dark blobs inside the face box
/// (grown by 10 %), each of freckle size (0.4–1.3 % of the face width in
/// radius), round, clearly darker than the skin around it and standing out from
/// the texture around it (see [`crate::raster::blobs`]: in hair or stubble
/// the ring around a blob is as busy as the blob), and not on a line the
/// line layer draws (within [`FRECKLE_CLEARANCE`]: an eye, a nostril, a
/// brow). Each is assigned to the
/// window that contains it, or the nearest. Cost: O(face box pixels).
pub fn freckles(luma: &GrayImage, layout: &Layout, lines: Option<&LineLayer>) -> Vec<Dot> {
    away_from_lines(skin_blobs(luma, layout), layout, lines)
}

/// The freckle-like blobs of the face box (grown by 10 %), before the
/// line layer is consulted.
fn skin_blobs(luma: &GrayImage, layout: &Layout) -> Vec<Dot> {
    let fw = layout.face.w as f32;
    let r = layout.face.expanded(0.1, luma.width(), luma.height());
    if r.w < 8 || r.h < 8 {
        return Vec::new();
    }
    let img = crop(
        luma,
        &Window {
            name: WindowName::FH,
            rect: r,
        },
    );
    // A freckle is a few pixels wide on a face of FRECKLE_FACE pixels; a
    // larger face is searched at that size (the blob filters' cost grows
    // with the square of the face).
    let unit = (fw / FRECKLE_FACE).max(1.0);
    let img = if unit > 1.0 {
        let (ww, wh) = (
            ((img.width() as f32 / unit).round() as usize).max(1),
            ((img.height() as f32 / unit).round() as usize).max(1),
        );
        shrink(&img, ww, wh)
    } else {
        img
    };
    let unit_x = r.w as f32 / img.width() as f32;
    let unit_y = r.h as f32 / img.height() as f32;
    let wf = fw / unit;
    let params = BlobParams {
        radius: ((0.004 * wf).max(0.8), (0.013 * wf).max(2.0)),
        noise_radius: 0.05 * wf,
        ..BlobParams::default()
    };
    dark_blobs(&img, &params)
        .into_iter()
        .map(|b| {
            let (x, y) = (r.x as f32 + b.x * unit_x, r.y as f32 + b.y * unit_y);
            Dot {
                window: nearest_window(layout, x, y),
                x: x - 0.5,
                y: y - 0.5,
                r: b.r * unit,
            }
        })
        .collect()
}

/// The blobs `dots` (their centres at `x + 0.5`) that are not on a line
/// the line layer draws: within [`FRECKLE_CLEARANCE`] of the face width of
/// its ink, a blob is an eye, a nostril or a brow.
fn away_from_lines(dots: Vec<Dot>, layout: &Layout, lines: Option<&LineLayer>) -> Vec<Dot> {
    let fw = layout.face.w as f32;
    let near_line = |x: f32, y: f32, rad: f32| {
        lines.is_some_and(|l| {
            let (cx, cy) = (x / l.unit, y / l.unit);
            let reach = (rad + FRECKLE_CLEARANCE * fw + 1.0) / l.unit;
            let (w, h) = (l.ink.width() as f32, l.ink.height() as f32);
            let (x0, x1) = (
                (cx - reach).max(0.0) as usize,
                (cx + reach).min(w - 1.0) as usize,
            );
            let (y0, y1) = (
                (cy - reach).max(0.0) as usize,
                (cy + reach).min(h - 1.0) as usize,
            );
            (y0..=y1).any(|yy| (x0..=x1).any(|xx| l.ink.get(xx, yy)))
        })
    };
    dots.into_iter()
        .filter(|d| !near_line(d.x + 0.5, d.y + 0.5, d.r))
        .collect()
}

/// The window containing `(x, y)`, or the one whose centre is nearest.
fn nearest_window(layout: &Layout, x: f32, y: f32) -> WindowName {
    let inside = |r: &Rect| r.contains(x, y);
    if let Some(w) = layout.windows.iter().find(|w| inside(&w.rect)) {
        return w.name;
    }
    let d = |r: &Rect| {
        let (cx, cy) = (r.x as f32 + r.w as f32 / 2.0, r.y as f32 + r.h as f32 / 2.0);
        (cx - x).hypot(cy - y)
    };
    layout
        .windows
        .iter()
        .min_by(|a, b| d(&a.rect).total_cmp(&d(&b.rect)))
        .map_or(WindowName::FH, |w| w.name)
}

/// The window's crop of the luma, as floats in `0..=1`.
pub fn crop(luma: &GrayImage, win: &Window) -> GrayF {
    let r = win.rect;
    GrayF::from_fn(r.w as usize, r.h as usize, |x, y| {
        luma.get_pixel(r.x + x as u32, r.y + y as u32).0[0] as f32 / 255.0
    })
}

/// The enlarged window and its edges by the chosen operator.
pub fn window_edges(luma: &GrayImage, win: &Window, opts: &AnalysisOptions) -> Bitmap {
    let big = enlarge(&crop(luma, win), opts.enlarge);
    detect(&big, opts.operator, &opts.edge_params)
}

/// The actual enlargement of a window on each axis (rounding makes it differ
/// slightly from the requested factor).
fn scales(win: &Window, enlarged: &Bitmap) -> (f32, f32) {
    (
        enlarged.width() as f32 / win.rect.w as f32,
        enlarged.height() as f32 / win.rect.h as f32,
    )
}

/// The edges of an enlarged window with the pixels that land near a
/// two-tone boundary removed. The distance transform runs on the window
/// grown by the margin and two pixels, which sees every boundary pixel that
/// can be within the margin of the window, at a fraction of the photo's cost.
fn drop_contours(
    edges: &Bitmap,
    win: &Window,
    (sx, sy): (f32, f32),
    two_tone: &Bitmap,
    margin: f32,
) -> Bitmap {
    let grow = margin.max(0.0).ceil() as usize + 2;
    let (x0, y0) = (
        (win.rect.x as usize).saturating_sub(grow),
        (win.rect.y as usize).saturating_sub(grow),
    );
    let x1 = (win.rect.x as usize + win.rect.w as usize + grow).min(two_tone.width());
    let y1 = (win.rect.y as usize + win.rect.h as usize + grow).min(two_tone.height());
    let near = near_boundary(&two_tone.crop(x0, y0, x1 - x0, y1 - y0), margin);
    Bitmap::from_fn(edges.width(), edges.height(), |x, y| {
        if !edges.get(x, y) {
            return false;
        }
        let px = (win.rect.x as f32 + (x as f32 + 0.5) / sx) as usize;
        let py = (win.rect.y as f32 + (y as f32 + 0.5) / sy) as usize;
        let (cx, cy) = (
            (px - x0).min(near.width() - 1),
            (py - y0).min(near.height() - 1),
        );
        !near.get(cx, cy)
    })
}

/// The level of detail a style asks for: the face-relative defaults for a
/// face box `face_width` pixels wide, replaced window by window where the
/// style sets a minimum length, with the style's choice about dots.
pub fn style_lod(face_width: f32, style: &Style) -> LevelOfDetail {
    let mut lod = LevelOfDetail::for_face(face_width);
    for (dst, src) in lod
        .min_length
        .iter_mut()
        .zip(style.detail.min_length.per_window)
    {
        if let Some(v) = src {
            *dst = v;
        }
    }
    lod.keep_dots = style.detail.dots != Dots::None;
    lod
}

/// The record of an analysis as a style draws it: filtered by `lod`, with
/// the freckles as its dots when the style's dots are freckles (the
/// tracked dots otherwise: every isolated skeleton pixel, as the paper
/// has them).
pub fn styled_record(analysis: &Analysis, lod: &LevelOfDetail, style: &Style) -> FlRec {
    let mut rec = lod.apply(&analysis.flrec);
    if style.detail.dots == Dots::Freckles && lod.keep_dots {
        rec.dots = analysis.freckles.clone();
    }
    rec
}

/// The styled vector portrait of an analysis: the record filtered by `lod`,
/// fitted into a scene, and styled. Returns the filtered record too (it is
/// what `--flrec` writes). Cost: dominated by tracing and fitting the
/// two-tone regions, O(photo pixels).
pub fn portrait_drawing(
    analysis: &Analysis,
    lod: &LevelOfDetail,
    style: &Style,
) -> (FlRec, Drawing) {
    let rec = styled_record(analysis, lod, style);
    let scene = portrait_scene(analysis, &rec, lod, style);
    let drawing = style_portrait(&scene, style);
    (rec, drawing)
}

/// How near (photo pixels) to a line of the line layer a detail line's
/// point is taken for the same crease.
pub const DEDUPE_MARGIN: f32 = 2.0;

/// The unstyled scene of an analysis whose record `rec` is already filtered
/// by `lod`, fitted and traced as `style` asks; with a line layer, the
/// detail lines lose the parts within [`DEDUPE_MARGIN`] of its lines, and
/// what is left of a line must still be as long as `lod` asks.
pub fn portrait_scene(
    analysis: &Analysis,
    rec: &FlRec,
    lod: &LevelOfDetail,
    style: &Style,
) -> Scene {
    // Fitted and filtered with the pen the face is drawn with.
    let pen = pen_for_face(analysis.face_width, style);
    let style = pen.as_ref().unwrap_or(style);
    let layer = analysis.lines.as_ref().filter(|_| style.lines.draw);
    // With a line layer, the detail lines lose the parts it draws already.
    let deduped;
    let rec = match layer {
        Some(layer) => {
            let mask = LineMask::new(layer, DEDUPE_MARGIN);
            let min_points = (3.0 * rec.scale).ceil() as usize;
            deduped = FlRec {
                lines: rec
                    .lines
                    .iter()
                    .flat_map(|l| uncovered_runs(l, &mask, min_points, lod.threshold(l.window)))
                    .collect(),
                ..rec.clone()
            };
            &deduped
        }
        None => rec,
    };
    let mut scene = build_scene(
        &analysis.two_tone,
        rec,
        style.base.min_area as usize,
        &fit_params(style),
        style.base.mode == BaseMode::Outline,
    );
    if style.hatch.draw {
        scene.tone = analysis.tone.clone();
    }
    if let Some(layer) = layer {
        add_line_layer(
            &mut scene,
            layer,
            line_min_length(style.lines.min_length, layer.face_width),
            &fit_params(style),
        );
    }
    scene.face_width = analysis.face_width;
    scene
}

/// The shortest line-layer line drawn on a face `face_width` pixels wide:
/// the style's `min_length` in proportion to the face ([`pen_scale`]). An
/// eye's crease that is 6 px long on a 250-px face is 2.3 px long on a
/// 96-px one, and a fixed length would drop it; on a 1000-px face it is
/// 24 px, and a fixed length would keep every speck of skin.
pub fn line_min_length(min_length: f32, face_width: f32) -> f32 {
    min_length * pen_scale(face_width)
}

/// Rendered line art's ink: pixels at least a quarter covered
/// (`luma <= 191` on white). A one-pixel line that falls between two pixel
/// rows covers each by half, so a mid-grey threshold would break it into
/// dashes; at a quarter every column of such a line keeps a pixel.
pub const ART_THRESHOLD: u8 = 191;

/// The unstyled scene of line art rendered on white (its luma): its fills
/// and its lines as [`art_scene`] splits them, fitted as `style` asks.
/// Cost: O(pixels) plus the fits.
pub fn line_art_scene(luma: &GrayImage, style: &Style) -> Scene {
    art_scene(
        &two_tone(luma, ART_THRESHOLD),
        style.base.min_area as usize,
        &fit_params(style),
        style.base.mode == BaseMode::Outline,
    )
}

/// The line-layer settings a style asks for (a `width_max` below
/// `width_min` counts as `width_min`, a `tau_low` below `tau` as `tau`).
pub fn line_params(style: &Style) -> LineParams {
    let l = &style.lines;
    LineParams {
        fdog: FdogParams {
            sigma_c: l.sigma_c,
            sigma_m: l.sigma_m,
            rho: l.rho,
            tau: l.tau,
        },
        tau_low: l.tau_low.max(l.tau),
        passes: l.passes as usize,
        nose_rho: l.nose_rho,
        brow_rho: l.brow_rho,
        lip_contrast: l.lip_contrast,
        min_contrast: l.min_contrast,
        ..LineParams::default()
    }
}

/// The fit a style asks for.
pub fn fit_params(style: &Style) -> FitParams {
    FitParams {
        tolerance: style.fit.tolerance,
        corner_angle: style.fit.corner_angle,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::face::layout_from_face;

    fn layout(face: u32, side: u32) -> Layout {
        let r = Rect {
            x: 0,
            y: 0,
            w: face,
            h: face,
        };
        layout_from_face(r, side, side)
    }

    #[test]
    fn the_shortest_line_follows_the_face() {
        assert!((line_min_length(6.0, 96.0) - 2.304).abs() < 1e-5);
        assert_eq!(line_min_length(6.0, 125.0), 3.0);
        assert_eq!(line_min_length(6.0, 250.0), 6.0);
        assert_eq!(line_min_length(6.0, 1000.0), 24.0);
        // No face (line art): as written.
        assert_eq!(line_min_length(6.0, 0.0), 6.0);
        assert_eq!(line_min_length(6.0, f32::NAN), 6.0);
    }

    #[test]
    fn large_windows_are_enlarged_less_and_never_reduced() {
        // A 200-px face: its windows are far below the bound.
        assert_eq!(window_enlargement(&layout(200, 400), 8.0, INF), 8.0);
        // A 2400-px face: its largest window (0.44 × 0.3 of the face, and
        // 0.72 × 0.28 for the forehead) enlarged 8× would be 66 MP.
        let big = layout(2400, 2400);
        let f = window_enlargement(&big, 8.0, INF);
        assert!((1.0..8.0).contains(&f), "{f}");
        for w in &big.windows {
            let px = w.rect.w as f32 * w.rect.h as f32 * f * f;
            assert!(px <= MAX_WINDOW_PIXELS * 1.0001, "{:?}: {px}", w.name);
        }
        // A window already over the bound is analysed as it is.
        assert_eq!(window_enlargement(&layout(9000, 9000), 2.0, INF), 1.0);
    }

    const INF: f32 = f32::INFINITY;

    #[test]
    fn the_windows_of_a_large_face_are_enlarged_to_the_detail_face_only() {
        // A 250-px face: twice, as asked. A 400-px face: to 640 px.
        assert_eq!(window_enlargement(&layout(250, 400), 2.0, DETAIL_FACE), 2.0);
        let f = window_enlargement(&layout(400, 600), 2.0, DETAIL_FACE);
        assert!((f - 1.6).abs() < 1e-6, "{f}");
        // A 700-px face is read at its size, never reduced.
        assert_eq!(window_enlargement(&layout(700, 900), 2.0, DETAIL_FACE), 1.0);
        // With no bound, the request stands.
        assert_eq!(window_enlargement(&layout(400, 600), 2.0, INF), 2.0);
    }

    #[test]
    fn a_layout_outside_the_photo_is_refused_or_clipped_never_read_outside() {
        let luma = GrayImage::from_fn(120, 100, |x, _| image::Luma([(x * 2) as u8]));
        let mut l = layout(120, 120);
        l.height = 100;
        // The face box and windows of a 120×120 photo on a 120×100 one: the
        // box and the lower windows reach past its bottom.
        let e = Portrait::with_layout(luma.clone(), l.clone()).expect_err("refused");
        assert!(e.to_string().contains("not inside"), "{e}");
        // The analysis itself clips rather than reading outside.
        let a = analyze(&luma, None, &l, &AnalysisOptions::default());
        assert_eq!(a.two_tone.width(), 120);
        let fits = l.clipped(120, 100);
        assert!(Portrait::with_layout(luma, fits).is_ok());
    }

    #[test]
    fn analysis_of_a_huge_window_uses_the_lowered_enlargement() {
        let luma = GrayImage::from_fn(2400, 2400, |x, y| {
            image::Luma([if (x / 300 + y / 300) % 2 == 0 {
                60
            } else {
                200
            }])
        });
        let l = layout(2400, 2400);
        let opts = AnalysisOptions {
            enlarge: 8.0,
            detail_face: INF,
            lines: None,
            freckles: false,
            ..AnalysisOptions::default()
        };
        let a = analyze(&luma, None, &l, &opts);
        assert_eq!(a.flrec.scale, window_enlargement(&l, 8.0, INF));
    }
}
