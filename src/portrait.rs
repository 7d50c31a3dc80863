//! The portrait generator: from a photo's luma and its face layout to the
//! two-tone illustration and the feature-line record.
//!
//! For each of the five windows: crop, enlarge, detect edges, drop the edges
//! that repeat the two-tone illustration's own contours, thin to a skeleton,
//! track the skeleton into lines and dots, and map them back to the photo.

use image::GrayImage;

use crate::face::{Layout, Window};
use crate::lines::fit::FitParams;
use crate::lines::track::{chain_length, track};
use crate::lines::{Dot, FeatureLine, FlRec, LevelOfDetail};
use crate::raster::boundary::near_boundary;
use crate::raster::edges::{detect, EdgeOperator, EdgeParams};
use crate::raster::otsu::{histogram, otsu_threshold, two_tone};
use crate::raster::resize::enlarge;
use crate::raster::thin::thin;
use crate::raster::{Bitmap, GrayF};
use crate::render::drawing::Drawing;
use crate::render::styling::style_scene;
use crate::scene::{art_scene, build_scene, Scene};
use crate::style::{BaseMode, Style};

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

/// Settings of the analysis.
#[derive(Clone, Debug, PartialEq)]
pub struct AnalysisOptions {
    /// The edge operator for detail lines.
    pub operator: EdgeOperator,
    /// Its parameters (at the enlarged window's scale).
    pub edge_params: EdgeParams,
    /// Enlargement of each window before edge detection (default 2).
    pub enlarge: f32,
    /// Detail edges within this many photo pixels of a two-tone boundary
    /// are dropped as main contours (default 2).
    pub contour_margin: f32,
    /// Where the two-tone threshold comes from.
    pub threshold: ThresholdSource,
}

impl Default for AnalysisOptions {
    fn default() -> Self {
        AnalysisOptions {
            operator: EdgeOperator::LogCanny,
            edge_params: EdgeParams::default(),
            enlarge: 2.0,
            contour_margin: 2.0,
            threshold: ThresholdSource::Face,
        }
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

/// Runs the whole analysis. Cost: O(photo pixels) for the two-tone image and
/// its distance transform, plus O(enlarged window pixels) per window.
pub fn analyze(luma: &GrayImage, layout: &Layout, opts: &AnalysisOptions) -> Analysis {
    let threshold = threshold_for(luma, layout, opts.threshold);
    let tt = two_tone(luma, threshold);
    let mut flrec = FlRec {
        width: luma.width(),
        height: luma.height(),
        scale: opts.enlarge,
        windows: layout.windows.iter().map(|&w| w.into()).collect(),
        lines: Vec::new(),
        dots: Vec::new(),
    };
    for win in &layout.windows {
        let edges = window_edges(luma, win, opts);
        let (sx, sy) = scales(win, &edges);
        let kept = drop_contours(&edges, win, (sx, sy), &tt, opts.contour_margin);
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
            });
        }
    }
    Analysis {
        threshold,
        two_tone: tt,
        flrec,
    }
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
    lod.keep_dots = style.detail.dots;
    lod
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
    let rec = lod.apply(&analysis.flrec);
    let scene = portrait_scene(analysis, &rec, style);
    let drawing = style_scene(&scene, style);
    (rec, drawing)
}

/// The unstyled scene of an analysis whose record `rec` is already filtered
/// by level of detail, fitted and traced as `style` asks.
pub fn portrait_scene(analysis: &Analysis, rec: &FlRec, style: &Style) -> Scene {
    build_scene(
        &analysis.two_tone,
        rec,
        style.base.min_area as usize,
        &fit_params(style),
        style.base.mode == BaseMode::Outline,
    )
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

/// The fit a style asks for.
pub fn fit_params(style: &Style) -> FitParams {
    FitParams {
        tolerance: style.fit.tolerance,
        corner_angle: style.fit.corner_angle,
    }
}
