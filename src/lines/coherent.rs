//! The line layer of a portrait: the coherent lines (FDoG, see
//! [`crate::raster::flow`]) of the whole photo, as thin lines with a
//! strength at every point and solid ink areas.
//!
//! Steps: the luma is brought to a working size where the face is at most
//! [`LineParams::max_face`] pixels wide (a huge face would draw its pores
//! and single hairs), and a flat face's contrast is brought up to a floor
//! ([`LineParams::min_contrast`], see [`super::contrast`]); the ETF and
//! FDoG run there. Line pixels start from
//! seeds and grow by hysteresis along weaker response (`τ_low`), so a
//! contour that fades for a stretch, as a jaw or the side of a nose does,
//! stays one line. On the face (its box grown by [`FACE_MARGIN`]) a seed
//! is any FDoG line pixel (`τ`); elsewhere it must also have a response of
//! [`LineParams::background_contrast`] grey levels, so the banding of a
//! dark backdrop or the weave of a jacket is not drawn as the face is, as
//! an artist draws the face in full and the rest sparingly. Soft contours
//! of the face (a jaw against the neck, the side of a nose), too wide for
//! σc, are found by a second FDoG at half the size; its lines are added on
//! the face where the fine scale has nothing near. The nose, whose wings
//! and nostrils are soft shading edges, is filtered with a lower contrast
//! floor ([`LineParams::nose_rho`] in [`super::zones::nose_zone`]).
//! Pinholes in the ink are filled ([`HOLE_SIDE`]), and it is split into
//! solid areas (deeper than [`LineParams::solid_radius`] from paper, or
//! [`LineParams::brow_radius`] in the brows: brows, lash lines, dark hair)
//! and thin lines, which are thinned and tracked;
//! the tracks are joined through the junctions they cross by good
//! continuation ([`super::join`]), so a line with a spur is one stroke,
//! and their staircase is smoothed out ([`destaircased`]). A line along a
//! step edge is moved onto the edge ([`EDGE_REACH`]): the FDoG finds it on
//! the dark side. Given the photo's redness, the lips are read darker by
//! it first ([`super::lips`]), so their outline is drawn.
//! Everything is returned in photo pixels.

use image::GrayImage;

use super::bezier::Point;
use super::contrast::stretch;
use super::join::join_through;
use super::lips::lip_toned;
use super::outline::{fill_small_holes, trace_outlines, Contour};
use super::teeth::teeth_filled;
use super::track::{chain_length, track};
use super::zones::{brow_zones, mouth_zone, nose_zone, Zone};
use crate::face::Rect;
use crate::raster::dt::{feature_transform, FeatureTransform};
use crate::raster::edges::gaussian_blur;
use crate::raster::flow::{
    fdog_lines, flow_dog, grow, hysteresis, line_strength, tangent_flow, Fdog, FdogParams,
    FlowParams,
};
use crate::raster::resize::{enlarge, shrink};
use crate::raster::thin::thin;
use crate::raster::{Bitmap, GrayF};

/// Settings of the line layer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineParams {
    /// The edge tangent flow.
    pub flow: FlowParams,
    /// The FDoG (its `tau` picks the line seeds).
    pub fdog: FdogParams,
    /// The hysteresis threshold on `1 + tanh(H)`, ≥ `tau`: weaker line
    /// pixels 8-connected to a seed are kept.
    pub tau_low: f32,
    /// FDoG passes (1 = plain; more paste the lines back and filter again).
    pub passes: usize,
    /// The largest face width, working pixels: a wider face is analysed on
    /// the photo scaled down to this.
    pub max_face: f32,
    /// Ink deeper than this many working pixels from paper is a solid area.
    pub solid_radius: f32,
    /// The same depth in the brows ([`super::zones::brow_zones`]), where a
    /// thinner band of ink is already a solid brow.
    pub brow_radius: f32,
    /// Lines shorter than this many working pixels are dropped (specks).
    pub min_length: f32,
    /// Off the face, the least response of a line seed, grey levels.
    pub background_contrast: f32,
    /// Whether soft contours are sought at half size on the face.
    pub coarse: bool,
    /// ρ on the nose ([`super::zones::nose_zone`]): its wings and nostrils
    /// are soft shading edges, drawn only with a lower contrast floor (a ρ
    /// nearer to one) than the rest of the face. Equal to `fdog.rho`, the nose is
    /// filtered as the rest.
    pub nose_rho: f32,
    /// ρ on the brows ([`super::zones::brow_zones`]): a brow's upper edge
    /// fades into the forehead, and a fair or thin brow is a faint band,
    /// so that at the face's ρ only its lower edge, or nothing, is drawn.
    /// Equal to `fdog.rho`, the brows are filtered as the rest.
    pub brow_rho: f32,
    /// Grey levels the lips are darkened by at their reddest, where the
    /// photo's redness is given ([`super::lips::lip_toned`] in
    /// [`super::zones::mouth_zone`]); 0 reads luma alone.
    pub lip_contrast: f32,
    /// The least contrast of the face, grey levels: a face box whose luma
    /// has a smaller standard deviation is stretched up to it (by at most
    /// [`super::contrast::MAX_GAIN`]) before the FDoG, so a flat photo
    /// draws the lines a crisp one does. 0 reads the photo as it is.
    pub min_contrast: f32,
}

/// How much the face box is grown on each side (as a fraction of its size)
/// to take the region drawn in full: brows, ears, chin and hairline.
pub const FACE_MARGIN: f32 = 0.25;

/// A face narrower than this many pixels is analysed enlarged to it (by at
/// most [`MAX_ENLARGE`]): the FDoG's scale is a pixel, which on a small face
/// would blur an eye's lids into one blob.
pub const MIN_FACE: f32 = 150.0;

/// Holes in the ink of a brow zone of fewer than (this fraction of the
/// face width)² pixels are filled when they are dark ([`DARK_HOLE`]): the
/// middle of a brow between its two drawn edges, which is smaller than
/// the brow (about a third of the face long and a twentieth high); the
/// samples' are 40 to 100 px on faces of 270 px, against 1,050 here.
pub const BROW_HOLE_SIDE: f32 = 0.12;

/// How much darker than the brow zone's median (a fraction of the luma's
/// range, 20 grey levels) a hole must be to be a brow's middle and not the
/// skin between two lines.
pub const DARK_HOLE: f32 = 0.08;

/// The most a small face is enlarged for the line layer.
pub const MAX_ENLARGE: f32 = 2.0;

/// Holes in the line layer's ink of fewer than (this fraction of the face
/// width)² pixels are filled before thinning (8 pixels on a 250-px face):
/// pinholes, not shapes. The white of an eye or a nostril is far larger.
pub const HOLE_SIDE: f32 = 0.011;

impl Default for LineParams {
    fn default() -> Self {
        LineParams {
            flow: FlowParams::default(),
            fdog: FdogParams::default(),
            tau_low: 0.85,
            passes: 2,
            max_face: 320.0,
            solid_radius: 3.0,
            brow_radius: 2.0,
            min_length: 4.0,
            background_contrast: 3.0,
            coarse: true,
            nose_rho: 0.998,
            brow_rho: 0.995,
            lip_contrast: 48.0,
            min_contrast: 58.0,
        }
    }
}

/// One thin line of the layer.
#[derive(Clone, Debug, PartialEq)]
pub struct InkLine {
    /// Pixel centres along the line, photo pixels, with the staircase
    /// smoothed out (see [`destaircased`]).
    pub points: Vec<Point>,
    /// Whether it is a closed loop.
    pub closed: bool,
    /// The line strength (`0..=1`, see [`line_strength`]) at each point.
    pub strength: Vec<f32>,
    /// Whether the first and the last point are free ends (where the line
    /// stops, rather than meets others at a junction): only free ends taper.
    pub free_ends: [bool; 2],
    /// Length, photo pixels.
    pub length: f32,
}

/// The line layer of a photo, in photo pixels.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct LineLayer {
    /// The thin lines.
    pub lines: Vec<InkLine>,
    /// The boundaries of the solid areas (fill them even-odd), pixel-corner
    /// coordinates.
    pub solids: Vec<Contour>,
    /// Every line-layer pixel at the working scale (lines and solids), for
    /// telling what the layer already draws.
    pub ink: Bitmap,
    /// Photo pixels per working pixel (1 unless the face was scaled down).
    pub unit: f32,
    /// The width of the face box it was drawn for, photo pixels.
    pub face_width: f32,
}

/// The line layer of a photo's luma for the face box `face` and the eye
/// windows `eyes` (photo pixels; the pupil found in each is drawn as a
/// solid dot). With the photo's redness `red` (see
/// [`crate::raster::luma::redness`]), the lips are read darker by it
/// ([`LineParams::lip_contrast`]). Cost at a working size of `n` pixels:
/// the ETF and FDoG (about 100 multiply-adds and 30 bilinear samples per
/// pixel, in parallel over rows) and a quarter of that again for the
/// coarse scale, three exact distance transforms, thinning and tracking,
/// a blur and about 30 samples per line point for the moves onto edges,
/// all O(n).
pub fn line_layer(
    luma: &GrayImage,
    red: Option<&GrayImage>,
    face: Rect,
    eyes: &[Rect],
    params: &LineParams,
) -> LineLayer {
    let face_width = face.w as f32;
    let mouth = red.zip(mouth_zone(face, eyes));
    let filled = mouth.and_then(|(red, zone)| teeth_filled(luma, red, &zone, face_width));
    let luma = filled.as_ref().unwrap_or(luma);
    let toned =
        mouth.and_then(|(red, zone)| lip_toned(luma, red, &zone, params.lip_contrast, face_width));
    let luma = toned.as_ref().unwrap_or(luma);
    let (w, h) = luma.dimensions();
    if w == 0 || h == 0 {
        return LineLayer {
            unit: 1.0,
            face_width,
            ..LineLayer::default()
        };
    }
    let scale = if face_width > params.max_face && params.max_face > 0.0 {
        params.max_face / face_width
    } else if face_width > 0.0 && face_width < MIN_FACE {
        (MIN_FACE / face_width).min(MAX_ENLARGE)
    } else {
        1.0
    };
    let (ww, wh) = (
        ((w as f32 * scale).round() as u32).max(1),
        ((h as f32 * scale).round() as u32).max(1),
    );
    let mut work = if (ww, wh) == (w, h) {
        GrayF::from_luma(luma)
    } else if scale > 1.0 {
        enlarge(&GrayF::from_luma(luma), scale)
    } else {
        shrink(&GrayF::from_luma(luma), ww as usize, wh as usize)
    };
    let (ww, wh) = (work.width() as u32, work.height() as u32);
    // The size actually used on each axis, after rounding.
    let unit = w as f32 / ww as f32;
    let box_px = |v: u32| (v as f32 / unit) as usize;
    let face_box = [
        box_px(face.x),
        box_px(face.y),
        box_px(face.x + face.w),
        box_px(face.y + face.h),
    ];
    stretch(&mut work, face_box, params.min_contrast);
    let on_face = face_region(face, unit, ww as usize, wh as usize);
    let tau_low = params.tau_low.max(params.fdog.tau);
    let lines_of = |he: &GrayF| {
        // Off the face a line must stand out, and so must what it grows
        // into (half as much): a hair line grown on along the faint grain
        // of a backdrop would streak across it.
        let off_face_ok =
            |x: usize, y: usize, contrast: f32| on_face(x, y) || he.get(x, y) <= -contrast;
        let (seeds, weak) = (fdog_lines(he, params.fdog.tau), fdog_lines(he, tau_low));
        let seeds = Bitmap::from_fn(seeds.width(), seeds.height(), |x, y| {
            seeds.get(x, y) && off_face_ok(x, y, params.background_contrast)
        });
        let weak = Bitmap::from_fn(weak.width(), weak.height(), |x, y| {
            weak.get(x, y) && off_face_ok(x, y, 0.5 * params.background_contrast)
        });
        grow(&seeds, &weak)
    };
    // Iterated FDoG: the lines kept are pasted onto the photo as black and
    // the filter runs again with the same flow, which joins broken lines;
    // away from the lines the photo is unchanged, and so is the response.
    // The nose's contours (its wings, the nostrils, the tip's shadow) are
    // soft shading edges: they are drawn with a smaller contrast floor than
    // the rest of the face, where the same floor would draw every crease
    // and shading contour of the skin.
    // The nose's and the brows' soft edges are filtered with their own ρ:
    // a per-pixel map, blended across each zone's soft edge.
    let brows = brow_zones(face, eyes);
    let full_size = || {
        let flow = tangent_flow(&work, &params.flow);
        let mut zones = Vec::new();
        if params.nose_rho != params.fdog.rho {
            zones.extend(nose_zone(face, eyes).map(|z| (z, params.nose_rho)));
        }
        if params.brow_rho != params.fdog.rho {
            zones.extend(brows.iter().map(|&z| (z, params.brow_rho)));
        }
        let rho_map = (!zones.is_empty())
            .then(|| rho_map(&zones, params.fdog.rho, unit, ww as usize, wh as usize));
        let first = Fdog::with_rho(&work, &flow, &params.fdog, rho_map.as_ref());
        let mut he = first.he.clone();
        let mut ink = lines_of(&he);
        for _ in 1..params.passes.max(1) {
            let pasted = GrayF::from_fn(ww as usize, wh as usize, |x, y| {
                if ink.get(x, y) {
                    0.0
                } else {
                    work.get(x, y)
                }
            });
            he = first.pasted(&pasted, &ink, &flow, &params.fdog);
            ink = lines_of(&he);
        }
        (he, ink)
    };
    // The soft contours of the face where the FDoG has no line, at half
    // size, and the photo blurred for putting lines onto their edges, read
    // only the photo: they are made beside the full-size filter, whose
    // thresholds and pastes run on one core and would leave another idle.
    let coarse = params.coarse && ww >= 16 && wh >= 16;
    let ((he, mut ink), (extra, blurred)) = rayon::join(full_size, || {
        let extra = coarse.then(|| coarse_lines(&work, params));
        (extra, gaussian_blur(&work, 1.0))
    });
    let mut strength = GrayF::from_fn(he.width(), he.height(), |x, y| line_strength(he.get(x, y)));
    // Coarse pieces shorter than 8 % of the face would be clutter; nearer
    // than 2 % of the face (3 px at least: a coarse pixel is two) to an FDoG
    // line, they are the same contour.
    if let Some(extra) = extra {
        let min_piece = (0.08 * face_width / unit).max(8.0) as usize;
        let gap = (0.02 * face_width / unit).max(3.0);
        add_far(
            &mut ink,
            &mut strength,
            extra.into_iter(),
            &on_face,
            min_piece,
            gap,
        );
    }
    // Pinholes in the ink (where hair strands run into a contour and
    // leave specks of paper between them) would thin into a ladder of tiny
    // loops, which tracking cuts into pieces too short to draw: the
    // contour would be lost along them. They are filled first.
    // A hole of one pixel is a pinhole on any face.
    let hole = (HOLE_SIDE * face_width / unit).powi(2).round().max(2.0);
    ink = fill_small_holes(&ink, hole as usize);
    // A brow is a band of hair a few pixels wide that the FDoG reads as one
    // dark band, or as its two edges: thinned, it would be one line down
    // its middle, or an outline round it, where a draughtsman fills it in.
    // Its middle between two edges is filled first, then the band is solid
    // from a smaller depth than elsewhere.
    let brow_hole = (BROW_HOLE_SIDE * face_width / unit).powi(2) as usize;
    for z in &brows {
        let rect = [z.x0 / unit, z.y0 / unit, z.x1 / unit, z.y1 / unit];
        fill_dark_holes(&mut ink, &work, rect, brow_hole);
    }
    let in_brows = |x: usize, y: usize| {
        let (px, py) = ((x as f32 + 0.5) * unit, (y as f32 + 0.5) * unit);
        brows.iter().any(|z| z.weight(px, py) >= 0.5)
    };
    let SplitInk {
        mut solid,
        lines: mut thin_ink,
        depth,
    } = split_ink_by(&ink, |x, y| {
        if in_brows(x, y) {
            params.brow_radius.min(params.solid_radius)
        } else {
            params.solid_radius
        }
    });
    // Small solid pieces (beads along a dark band of hair) draw as the line
    // they are part of; only areas of some size (brows, lash lines) are
    // solid. At least (6 % of the face)². The pupil in each eye window is
    // kept: thinned, it would be a stroke too short to draw, and the eye
    // would be blank.
    let min_solid = (0.06 * face_width / unit).powi(2) as usize;
    // A brow runs across the face. A solid in a brow zone that runs up and
    // down is the hair at a temple, where the zone reaches over the face's
    // edge (an eye window found off the eye): it stays a line.
    let temple = |p: &[(usize, usize)]| upright(p) && p.iter().any(|&(x, y)| in_brows(x, y));
    let small: Vec<Vec<(usize, usize)>> = pieces(&solid)
        .into_iter()
        .filter(|p| p.len() < min_solid || temple(p))
        .collect();
    let pupils: Vec<usize> = eyes
        .iter()
        .filter_map(|e| pupil(&small, *e, unit))
        .collect();
    for (i, piece) in small.into_iter().enumerate() {
        if !pupils.contains(&i) {
            for (x, y) in piece {
                solid.set(x, y, false);
                thin_ink.set(x, y, true);
            }
        }
    }
    let skeleton = thin(&thin_ink);
    let tracks = track(&skeleton);
    let free = |p: Option<&(u32, u32)>| {
        p.is_some_and(|&(x, y)| skeleton.ink_neighbours8(x as usize, y as usize) <= 1)
    };
    // A line is one stroke through a junction it crosses, not two that
    // stop there.
    let chains = join_through(tracks.lines, |p| free(Some(&p)));
    // Step edges are drawn on the edge, not on its dark side where the
    // FDoG finds them: `blurred` tells where the edge is.
    let to_photo = |(x, y): (u32, u32)| [(x as f32 + 0.5) * unit, (y as f32 + 0.5) * unit];
    let shifted = |pts: &[(u32, u32)], closed: bool, free_ends: [bool; 2]| -> Vec<Point> {
        let shifts: Vec<Point> = pts
            .iter()
            .map(|&(x, y)| onto_the_edge(&blurred, x as f32, y as f32, EDGE_REACH))
            .collect();
        // Smoothed along the line, so that it moves as a whole and does
        // not take up the noise of the gradient (which, fitted, would cost
        // curves: 8 % more path data in a morph at ±3 points).
        let along = |i: usize| {
            smooth(
                &shifts.iter().map(|v| v[i]).collect::<Vec<_>>(),
                closed,
                EDGE_SMOOTHING,
            )
        };
        let (sx, sy) = (along(0), along(1));
        // An end that meets another line at a junction stays on it: the
        // move fades in over the smoothing's reach from there.
        let n = pts.len();
        let fade = |i: usize| {
            let reach = EDGE_SMOOTHING as f32;
            let mut f = 1.0f32;
            if !closed && !free_ends[0] {
                f = f.min(i as f32 / reach);
            }
            if !closed && !free_ends[1] {
                f = f.min((n - 1 - i) as f32 / reach);
            }
            f.min(1.0)
        };
        pts.iter()
            .zip(sx.iter().zip(&sy))
            .enumerate()
            .map(|(i, (&p, (dx, dy)))| {
                let (q, f) = (to_photo(p), fade(i) * unit);
                [q[0] + dx * f, q[1] + dy * f]
            })
            .collect()
    };
    let lines = chains
        .into_iter()
        .filter_map(|chain| {
            let length = chain_length(&chain.points, chain.closed) as f32;
            if length < params.min_length {
                return None;
            }
            let raw: Vec<f32> = chain
                .points
                .iter()
                .map(|&(x, y)| {
                    let (x, y) = (x as usize, y as usize);
                    let band = depth
                        .as_ref()
                        .map_or(0.0, |ft| band_strength(ft.distance(x, y)));
                    strength.get(x, y).max(band)
                })
                .collect();
            let free_ends = if chain.closed {
                [false; 2]
            } else {
                [free(chain.points.first()), free(chain.points.last())]
            };
            Some(InkLine {
                free_ends,
                points: destaircased(
                    &shifted(&chain.points, chain.closed, free_ends),
                    chain.closed,
                ),
                closed: chain.closed,
                strength: smooth(&raw, chain.closed, 3),
                length: length * unit,
            })
        })
        .collect();
    let solids = trace_outlines(&solid, 4)
        .into_iter()
        .map(|mut c| {
            c.points.iter_mut().for_each(|p| {
                p[0] *= unit;
                p[1] *= unit;
            });
            c
        })
        .collect();
    LineLayer {
        lines,
        solids,
        ink,
        unit,
        face_width,
    }
}

/// The width of the band the FDoG draws about a line, as a strength: a
/// band one pixel wide is 0, one five pixels wide (its centre 2.5 pixels
/// from paper) 1. A line is drawn as wide as the band it came from or as
/// its response says, whichever is wider: strong, dark features (a lash
/// line, a brow, the mouth) draw wide bands.
pub fn band_strength(depth: f32) -> f32 {
    ((2.0 * depth - 1.0) / 4.0).clamp(0.0, 1.0)
}

/// ρ per working pixel (`unit` photo pixels each, `w × h` of them): `base`,
/// moved towards the own ρ of the zone that weighs most there, by its
/// weight. Where zones overlap (the two brows' between eyes found close
/// together) ρ stays within theirs, not the sum of their moves. Cost:
/// O(w·h·zones).
fn rho_map(zones: &[(Zone, f32)], base: f32, unit: f32, w: usize, h: usize) -> GrayF {
    GrayF::from_fn(w, h, |x, y| {
        let (px, py) = ((x as f32 + 0.5) * unit, (y as f32 + 0.5) * unit);
        let (weight, rho) = zones
            .iter()
            .map(|(z, r)| (z.weight(px, py), *r))
            .fold((0.0, base), |a, b| if b.0 > a.0 { b } else { a });
        base + weight * (rho - base)
    })
}

/// Whether a working pixel lies on the face: inside the ellipse inscribed
/// in the face box grown by [`FACE_MARGIN`].
fn face_region(face: Rect, unit: f32, w: usize, h: usize) -> impl Fn(usize, usize) -> bool {
    let (cx, cy) = (
        (face.x as f32 + face.w as f32 / 2.0) / unit,
        (face.y as f32 + face.h as f32 / 2.0) / unit,
    );
    let (rx, ry) = (
        (face.w as f32 * (0.5 + FACE_MARGIN) / unit).max(1.0),
        (face.h as f32 * (0.5 + FACE_MARGIN) / unit).max(1.0),
    );
    move |x: usize, y: usize| {
        let (dx, dy) = ((x as f32 + 0.5 - cx) / rx, (y as f32 + 0.5 - cy) / ry);
        x < w && y < h && dx * dx + dy * dy <= 1.0
    }
}

/// Sets the `extra` pixels (with their strengths) that lie on the face and
/// more than `gap` pixels from `ink` as ink, in 8-connected pieces of at
/// least `min_pixels` (shorter bits would be specks).
fn add_far(
    ink: &mut Bitmap,
    strength: &mut GrayF,
    extra: impl Iterator<Item = (usize, usize, f32)>,
    on_face: &impl Fn(usize, usize) -> bool,
    min_pixels: usize,
    gap: f32,
) {
    let (w, h) = (ink.width(), ink.height());
    let far = match feature_transform(ink) {
        Ok(ft) => Bitmap::from_fn(w, h, |x, y| ft.distance(x, y) > gap),
        Err(_) => Bitmap::from_fn(w, h, |_, _| true),
    };
    let mut add = Bitmap::new(w, h);
    let mut value = GrayF::new(w, h);
    for (x, y, s) in extra {
        if x < w && y < h && on_face(x, y) && far.get(x, y) {
            add.set(x, y, true);
            value.set(x, y, s);
        }
    }
    for piece in pieces(&add) {
        if piece.len() >= min_pixels {
            for (x, y) in piece {
                ink.set(x, y, true);
                strength.set(x, y, value.get(x, y));
            }
        }
    }
}

/// Holes in `ink` inside `rect` (working pixels, `[x0, y0, x1, y1]`) that
/// are darker than the rectangle's median in `work` (luma, 0..1) by
/// [`DARK_HOLE`] on average, and of fewer than `max_area` pixels, made
/// ink: the dark middle of a brow whose two edges the FDoG drew. A hole is
/// 4-connected paper that does not reach the rectangle's edge; paper there
/// is skin as often as not. Cost: O(rectangle pixels).
fn fill_dark_holes(ink: &mut Bitmap, work: &GrayF, rect: [f32; 4], max_area: usize) {
    let clip = |v: f32, n: usize| (v.max(0.0) as usize).min(n);
    let (x0, x1) = (clip(rect[0], ink.width()), clip(rect[2], ink.width()));
    let (y0, y1) = (clip(rect[1], ink.height()), clip(rect[3], ink.height()));
    if x1 < x0 + 3 || y1 < y0 + 3 {
        return;
    }
    let (w, h) = (x1 - x0, y1 - y0);
    let mut luma: Vec<f32> = (y0..y1)
        .flat_map(|y| (x0..x1).map(move |x| work.get(x, y)))
        .collect();
    let n = luma.len();
    let median = *luma.select_nth_unstable_by(n / 2, f32::total_cmp).1;
    let paper = Bitmap::from_fn(w, h, |x, y| !ink.get(x0 + x, y0 + y));
    for hole in components(&paper, &NEIGHBOURS4) {
        let open = hole
            .iter()
            .any(|&(x, y)| x == 0 || y == 0 || x + 1 == w || y + 1 == h);
        // A brow's middle runs across the face; one that runs up and down
        // lies between strands of hair at a temple.
        if open || hole.len() >= max_area || upright(&hole) {
            continue;
        }
        let dark = hole
            .iter()
            .map(|&(x, y)| work.get(x0 + x, y0 + y))
            .sum::<f32>();
        if dark / (hole.len() as f32) < median - DARK_HOLE {
            hole.into_iter()
                .for_each(|(x, y)| ink.set(x0 + x, y0 + y, true));
        }
    }
}

/// Whether the pixels' box is taller than wide (`false` for none).
fn upright(pixels: &[(usize, usize)]) -> bool {
    let Some(&(x, y)) = pixels.first() else {
        return false;
    };
    let (mut lo, mut hi) = ([x, y], [x, y]);
    for &(x, y) in pixels {
        lo = [lo[0].min(x), lo[1].min(y)];
        hi = [hi[0].max(x), hi[1].max(y)];
    }
    hi[1] - lo[1] > hi[0] - lo[0]
}

/// The four neighbours of a pixel that share an edge with it: paper is
/// connected through them, where ink is through all eight.
const NEIGHBOURS4: [(isize, isize); 4] = [(-1, 0), (1, 0), (0, -1), (0, 1)];

/// The 8-connected components of a bitmap's ink, as pixel lists.
fn pieces(b: &Bitmap) -> Vec<Vec<(usize, usize)>> {
    components(b, &Bitmap::NEIGHBOURS8)
}

/// The components of a bitmap's ink connected through `neighbours`, as
/// pixel lists. Cost: O(pixels).
fn components(b: &Bitmap, neighbours: &[(isize, isize)]) -> Vec<Vec<(usize, usize)>> {
    let mut seen = Bitmap::new(b.width(), b.height());
    let mut out = Vec::new();
    for (x, y) in b.ink_pixels() {
        if seen.get(x, y) {
            continue;
        }
        seen.set(x, y, true);
        let (mut piece, mut stack) = (Vec::new(), vec![(x, y)]);
        while let Some((px, py)) = stack.pop() {
            piece.push((px, py));
            for &(dx, dy) in neighbours {
                let (nx, ny) = (px as isize + dx, py as isize + dy);
                if b.get_or_paper(nx, ny) && !seen.get(nx as usize, ny as usize) {
                    seen.set(nx as usize, ny as usize, true);
                    stack.push((nx as usize, ny as usize));
                }
            }
        }
        out.push(piece);
    }
    out
}

/// Which of the small solid `pieces` (working pixels) is the pupil of the
/// eye window `eye` (photo pixels): the roundish one (its box at most twice
/// as long as wide) nearest the window's centre, within its middle third
/// (wider, it took the blot where a lash line ends).
fn pupil(pieces: &[Vec<(usize, usize)>], eye: Rect, unit: f32) -> Option<usize> {
    let (cx, cy) = (
        (eye.x as f32 + eye.w as f32 / 2.0) / unit,
        (eye.y as f32 + eye.h as f32 / 2.0) / unit,
    );
    let (rx, ry) = (eye.w as f32 / 6.0 / unit, eye.h as f32 / 6.0 / unit);
    pieces
        .iter()
        .enumerate()
        .filter_map(|(i, p)| {
            let (mut x0, mut x1, mut y0, mut y1) = (usize::MAX, 0, usize::MAX, 0);
            let (mut sx, mut sy) = (0.0f32, 0.0f32);
            for &(x, y) in p {
                (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
                sx += x as f32 + 0.5;
                sy += y as f32 + 0.5;
            }
            let (bw, bh) = ((x1 - x0 + 1) as f32, (y1 - y0 + 1) as f32);
            let n = p.len() as f32;
            let (dx, dy) = (sx / n - cx, sy / n - cy);
            let round = bw <= 2.0 * bh && bh <= 2.0 * bw;
            (round && dx.abs() <= rx && dy.abs() <= ry).then_some((i, dx * dx + dy * dy))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}

/// The skeleton of the lines of an FDoG at half size, at the full working
/// size (each coarse pixel as its 2×2 block, so a line stays 8-connected),
/// with their strengths.
fn coarse_lines(work: &GrayF, params: &LineParams) -> Vec<(usize, usize, f32)> {
    let (w, h) = (work.width(), work.height());
    let (cw, ch) = (w.div_ceil(2), h.div_ceil(2));
    let small = shrink(work, cw, ch);
    let flow = tangent_flow(&small, &params.flow);
    let he = flow_dog(&small, &flow, &params.fdog);
    let lines = hysteresis(&he, params.fdog.tau, params.tau_low.max(params.fdog.tau));
    thin(&lines)
        .ink_pixels()
        .flat_map(|(x, y)| {
            let s = line_strength(he.get(x, y));
            [(0, 0), (1, 0), (0, 1), (1, 1)].map(|(dx, dy)| (2 * x + dx, 2 * y + dy, s))
        })
        .collect()
}

/// The points of a tracked line with the skeleton's staircase smoothed
/// out: one pass of the `[1, 2, 1] / 4` kernel along the line (wrapping
/// when `closed`; the two ends of an open line stay). A digital line steps
/// by whole pixels, up to half a pixel off the edge it traces; fitted as
/// they are, those steps use up the fit's tolerance and make it cut the
/// line into many short curves that wobble with them. Smoothed, each step
/// is spread over three points: the root-mean-square offset from the edge
/// falls by three quarters on a slope of 1/3, by about 45 % on 1/4 and
/// 1/5, and by 20 to 30 % on 1/2 and on a shallow 1/10 (whose steps are
/// far apart). The fit then follows the edge with fewer, smoother curves
/// (a fifth less path data for a morph), and a curve of radius `R` moves
/// inwards by only about `1 / (4R)` pixels where it runs along the pixel
/// grid, `1 / (2R)` where it runs diagonally. Cost: O(points).
pub fn destaircased(points: &[Point], closed: bool) -> Vec<Point> {
    let n = points.len();
    if n < 3 {
        return points.to_vec();
    }
    (0..n)
        .map(|i| {
            let (a, b) = if closed {
                ((i + n - 1) % n, (i + 1) % n)
            } else if i == 0 || i + 1 == n {
                return points[i];
            } else {
                (i - 1, i + 1)
            };
            let (p, q, r) = (points[a], points[i], points[b]);
            [
                0.25 * (p[0] + r[0]) + 0.5 * q[0],
                0.25 * (p[1] + r[1]) + 0.5 * q[1],
            ]
        })
        .collect()
}

/// How far a line point may move onto the edge it lies by, working pixels.
/// The FDoG's line along a step edge lies on its dark side, about one σc
/// in: the skeleton of that band runs up to a pixel and a half from the
/// edge, where the contour of a chin, a lip or a jaw is seen.
pub const EDGE_REACH: f32 = 1.5;

/// The moves onto the edge are averaged over this many points to each
/// side along a line.
pub const EDGE_SMOOTHING: usize = 6;

/// The move, working pixels, that brings a line point at `(x, y)` onto the
/// steepest point of the edge it lies by, looking up to `reach` pixels
/// towards the light along the gradient of `blurred` (the working image
/// blurred by σ = 1, so a pixel's noise does not steer it), in quarter
/// pixels. A point in a valley (where the profile turns up again within
/// three pixels towards the dark, by more than a quarter of the rise
/// towards the light: a crease, a lash line, a hair) is a dark line, drawn
/// where it is: no move. Nor on flat ground. Cost: about 30 bilinear
/// samples.
fn onto_the_edge(blurred: &GrayF, x: f32, y: f32, reach: f32) -> Point {
    let gx = blurred.sample(x + 1.0, y) - blurred.sample(x - 1.0, y);
    let gy = blurred.sample(x, y + 1.0) - blurred.sample(x, y - 1.0);
    let g = gx.hypot(gy);
    // Below an eighth of a grey level per pixel there is no direction to
    // move in.
    if g.is_nan() || g <= 1e-3 {
        return [0.0, 0.0];
    }
    let (ux, uy) = (gx / g, gy / g);
    let at = |t: f32| blurred.sample(x + t * ux, y + t * uy);
    let (here, light) = (at(0.0), at(2.0));
    // Towards the dark the profile of a valley turns up again within three
    // pixels, past its floor; a step's stays down. 0.02 is five grey levels.
    let rise = at(-3.0) - at(-1.0).min(at(-2.0)).min(here);
    if rise > 0.02 && rise > 0.25 * (light - here).abs() {
        return [0.0, 0.0];
    }
    let slope = |t: f32| at(t + 0.5) - at(t - 0.5);
    let (mut best, mut steepest) = (0.0, slope(0.0));
    for k in 1..=(4.0 * reach).floor() as usize {
        let t = k as f32 / 4.0;
        let s = slope(t);
        if s > steepest {
            (best, steepest) = (t, s);
        }
    }
    [best * ux, best * uy]
}

/// A moving average of `v` over `±r` neighbours (wrapping when `closed`),
/// so a line's width changes smoothly along it.
fn smooth(v: &[f32], closed: bool, r: usize) -> Vec<f32> {
    let n = v.len() as isize;
    (0..n)
        .map(|i| {
            let (mut sum, mut count) = (0.0, 0.0);
            for j in i - r as isize..=i + r as isize {
                let k = if closed {
                    j.rem_euclid(n)
                } else if (0..n).contains(&j) {
                    j
                } else {
                    continue;
                };
                sum += v[k as usize];
                count += 1.0;
            }
            sum / count
        })
        .collect()
}

/// Ink split into solid areas and lines ([`split_ink`]), with how deep in
/// the ink each pixel lies.
pub struct SplitInk {
    /// The solid areas: the ink more than the radius from paper, and the
    /// ink within one pixel more than the radius of it.
    pub solid: Bitmap,
    /// The rest of the ink: the lines.
    pub lines: Bitmap,
    /// The exact distance transform of the paper, whose distance at an ink
    /// pixel is how deep in the ink it lies; `None` when there is no paper.
    pub depth: Option<FeatureTransform>,
}

/// Ink split into solid areas and thin lines by an opening of radius
/// `radius`: ink more than `radius` pixels from paper is the core of a
/// solid area, which takes all ink within one pixel more than `radius` of
/// that core (its anti-aliased rim stays with it); the rest is lines.
/// Cost: two exact distance transforms (the first is kept, as `depth`).
pub fn split_ink(ink: &Bitmap, radius: f32) -> SplitInk {
    split_ink_by(ink, |_, _| radius)
}

/// [`split_ink`] with the radius read at each pixel: `radius(x, y)`.
fn split_ink_by(ink: &Bitmap, radius: impl Fn(usize, usize) -> f32) -> SplitInk {
    let (w, h) = (ink.width(), ink.height());
    let paper = Bitmap::from_fn(w, h, |x, y| !ink.get(x, y));
    let depth = feature_transform(&paper).ok();
    let core = match &depth {
        Some(ft) => Bitmap::from_fn(w, h, |x, y| {
            ink.get(x, y) && ft.dist2(x, y) as f32 > radius(x, y).powi(2)
        }),
        None => ink.clone(), // no paper at all: everything is solid
    };
    let solid = match feature_transform(&core) {
        Ok(ft) => Bitmap::from_fn(w, h, |x, y| {
            ink.get(x, y) && ft.dist2(x, y) as f32 <= (radius(x, y) + 1.0).powi(2)
        }),
        Err(_) => Bitmap::new(w, h),
    };
    let lines = Bitmap::from_fn(w, h, |x, y| ink.get(x, y) && !solid.get(x, y));
    SplitInk {
        solid,
        lines,
        depth,
    }
}

#[cfg(test)]
mod tests {
    use super::super::zones::{test_eye, TEST_FACE};
    use super::*;

    /// The settings, with the photo read at the contrast it is drawn at:
    /// these synthetic faces are flat but for what each test puts on them.
    fn as_given() -> LineParams {
        LineParams {
            min_contrast: 0.0,
            ..LineParams::default()
        }
    }

    #[test]
    fn a_faint_ring_on_a_flat_face_is_drawn_once_its_contrast_is_raised() {
        // A ring 14 grey levels dark on a flat face: under the FDoG's
        // threshold as it is (18 levels would pass), over it stretched by
        // the largest gain (a flat face has no spread of its own).
        let img = GrayImage::from_fn(200, 200, |x, y| {
            let (x, y) = (x as f32 + 0.5, y as f32 + 0.5);
            let ring = 1.0 - ((x - 100.0).hypot(y - 100.0) - 50.0).abs().clamp(0.0, 1.0);
            image::Luma([(150.0 - 14.0 * ring).round() as u8])
        });
        let rings = |p: &LineParams| {
            line_layer(&img, None, FACE_200, &[], p)
                .lines
                .into_iter()
                .filter(|l| l.closed && l.length > 300.0)
                .count()
        };
        assert_eq!(rings(&as_given()), 0);
        assert_eq!(rings(&LineParams::default()), 1);
    }

    #[test]
    fn a_dark_ring_and_a_bar_give_a_line_and_a_solid() {
        // A thin dark ring (a line), anti-aliased, and a soft dark band about
        // 12 px across, like a brow.
        let img = GrayImage::from_fn(180, 100, |x, y| {
            let (x, y) = (x as f32 + 0.5, y as f32 + 0.5);
            let ring = 1.0 - ((x - 50.0).hypot(y - 50.0) - 30.0).abs().clamp(0.0, 1.0);
            let bar = (-(y - 50.0).powi(2) / (2.0 * 4.5 * 4.5)).exp()
                * (30.0 - (x - 140.0).abs()).clamp(0.0, 1.0);
            image::Luma([(210.0 - 170.0 * ring.max(bar)) as u8])
        });
        // A face of MIN_FACE: analysed at the photo's size.
        let face = Rect {
            x: 0,
            y: 0,
            w: MIN_FACE as u32,
            h: 100,
        };
        let layer = line_layer(&img, None, face, &[], &as_given());
        assert_eq!(layer.unit, 1.0);
        let ring: Vec<&InkLine> = layer
            .lines
            .iter()
            .filter(|l| l.points.iter().all(|p| p[0] < 90.0))
            .collect();
        assert_eq!(ring.len(), 1, "one line for the ring");
        assert!(ring[0].closed && ring[0].length > 150.0);
        assert!(ring[0].strength.iter().all(|&s| s > 0.5));
        let off = |p: &Point| ((p[0] - 50.0).hypot(p[1] - 50.0) - 30.0).abs();
        assert!(ring[0].points.iter().all(|p| off(p) < 2.0));
        assert!(
            layer
                .solids
                .iter()
                .any(|c| c.points.iter().all(|p| p[0] > 100.0)),
            "the bar is solid"
        );
    }

    /// A 200-px face filling its photo, and an 80 × 60 eye window on it
    /// centred at (100, 104).
    const FACE_200: Rect = Rect {
        x: 0,
        y: 0,
        w: 200,
        h: 200,
    };
    const EYE_200: Rect = Rect {
        x: 60,
        y: 74,
        w: 80,
        h: 60,
    };

    #[test]
    fn a_pupil_in_an_eye_window_stays_a_solid_dot() {
        // A soft dark blob (an iris and its pupil) under a lid line, in a 200-px face:
        // too small a solid to be kept on its own merits.
        let img = GrayImage::from_fn(200, 200, |x, y| {
            let (x, y) = (x as f32 + 0.5, y as f32 + 0.5);
            let disc = (-((x - 100.0).powi(2) + (y - 104.0).powi(2)) / (2.0 * 5.0 * 5.0)).exp();
            let lid = (1.0 - (y - 96.0).abs()).clamp(0.0, 1.0)
                * (24.0 - (x - 100.0).abs()).clamp(0.0, 1.0);
            image::Luma([(220.0 - 190.0 * disc.max(lid)) as u8])
        });
        let (face, eye) = (FACE_200, EYE_200);
        let in_disc = |c: &Contour| {
            c.points
                .iter()
                .all(|p| (p[0] - 100.0).hypot(p[1] - 104.0) < 9.0)
        };
        let with = line_layer(&img, None, face, &[eye], &as_given());
        assert!(with.solids.iter().any(in_disc), "{:?}", with.solids);
        // Without the eye window it is thinned like any small piece.
        let without = line_layer(&img, None, face, &[], &as_given());
        assert!(!without.solids.iter().any(in_disc));
        // A window whose middle is elsewhere keeps nothing either.
        let aside = Rect { x: 0, ..eye };
        let far = line_layer(&img, None, face, &[aside], &as_given());
        assert!(!far.solids.iter().any(in_disc));
    }

    /// A 200-px photo of a soft dark band 50 px long and about 6 px across
    /// (a Gaussian of σ 2.5), like a brow, centred at `centre`: lying, or
    /// `upright`.
    fn soft_band(upright: bool, centre: [f32; 2]) -> GrayImage {
        const SIGMA: f32 = 2.5;
        GrayImage::from_fn(200, 200, |x, y| {
            let (x, y) = (x as f32 + 0.5 - centre[0], y as f32 + 0.5 - centre[1]);
            let (along, across) = if upright { (y, x) } else { (x, y) };
            let band = (-across.powi(2) / (2.0 * SIGMA * SIGMA)).exp()
                * (25.0 - along.abs()).clamp(0.0, 1.0);
            image::Luma([(220.0 - 190.0 * band) as u8])
        })
    }

    #[test]
    fn a_band_over_an_eye_is_a_solid_brow_where_elsewhere_it_is_a_line() {
        // A soft dark band 50 px long, like a brow, 0.3 of the eyes' distance
        // (88 px on this 200-px face) above an eye window's centre.
        let img = soft_band(false, [100.0, 78.0]);
        let (face, eye) = (FACE_200, EYE_200);
        let on_band = |c: &Contour| c.points.iter().all(|p| (p[1] - 78.0).abs() < 8.0);
        let brow = line_layer(&img, None, face, &[eye], &as_given());
        assert!(brow.solids.iter().any(on_band), "{:?}", brow.solids);
        // With the depth of the rest of the face, it is a line there too.
        let plain = LineParams {
            brow_radius: 3.0,
            ..as_given()
        };
        let thin = line_layer(&img, None, face, &[eye], &plain);
        assert!(!thin.solids.iter().any(on_band), "{:?}", thin.solids);
        // Below the eye, where no brow is, the same band is a line.
        let below = Rect { y: 20, ..eye };
        let line = line_layer(&img, None, face, &[below], &as_given());
        assert!(!line.solids.iter().any(on_band), "{:?}", line.solids);
        assert!(line.lines.iter().any(|l| l.length > 40.0));
    }

    #[test]
    fn a_band_running_up_and_down_in_a_brow_zone_stays_a_line() {
        // The same soft band as a brow, turned upright in the brow zone: a
        // lock of hair at the temple.
        let img = soft_band(true, [80.0, 75.0]);
        let layer = line_layer(&img, None, FACE_200, &[EYE_200], &as_given());
        let on_band = |c: &Contour| c.points.iter().all(|p| (p[0] - 80.0).abs() < 8.0);
        assert!(!layer.solids.iter().any(on_band), "{:?}", layer.solids);
        assert!(layer.lines.iter().any(|l| l.length > 40.0));
    }

    #[test]
    fn only_dark_enclosed_holes_of_a_brow_zone_are_filled() {
        // Four rings of ink (2 px thick, 20 × 8 px outside) on a 100 × 40
        // canvas of luma 0.6: around a dark middle (0.3), around a light
        // one, around a dark one cut open, and around a dark one too large.
        let mut ink = Bitmap::new(100, 40);
        let ring = |ink: &mut Bitmap, x0: usize, w: usize, open: bool| {
            for y in 10..18 {
                for x in x0..x0 + w {
                    let edge = !(12..16).contains(&y) || !(x0 + 2..x0 + w - 2).contains(&x);
                    let cut = open && x == x0 + w / 2 && y < 12;
                    ink.set(x, y, edge && !cut);
                }
            }
        };
        ring(&mut ink, 2, 20, false);
        ring(&mut ink, 26, 20, false);
        ring(&mut ink, 50, 20, true);
        ring(&mut ink, 74, 24, false);
        let light = |x: usize| (26..46).contains(&x);
        let work = GrayF::from_fn(100, 40, |x, y| {
            let inside = (12..16).contains(&y) && !light(x);
            if inside {
                0.3
            } else {
                0.6
            }
        });
        let before = ink.clone();
        // The holes are 16 × 4 = 64 px, and 20 × 4 = 80 in the last ring.
        fill_dark_holes(&mut ink, &work, [0.0, 0.0, 100.0, 40.0], 70);
        for y in 0..40 {
            for x in 0..100 {
                let filled = (12..16).contains(&y) && (4..20).contains(&x);
                assert_eq!(ink.get(x, y), before.get(x, y) || filled, "({x}, {y})");
            }
        }
        // A hole is only one inside the rectangle given.
        let mut cut = before.clone();
        fill_dark_holes(&mut cut, &work, [0.0, 0.0, 10.0, 40.0], 70);
        assert_eq!(cut, before);
    }

    #[test]
    fn lips_of_the_skins_lightness_are_outlined_by_their_redness() {
        // A photo of one grey level: the lips (an ellipse 50 × 16 px in
        // half-axes, centred at (160, 225)) differ from the skin only in
        // hue, as they often nearly do.
        let luma = GrayImage::from_pixel(320, 320, image::Luma([170]));
        let red = GrayImage::from_fn(320, 320, |x, y| {
            let (dx, dy) = ((x as f32 - 160.0) / 50.0, (y as f32 - 225.0) / 16.0);
            image::Luma([if dx * dx + dy * dy <= 1.0 { 175 } else { 140 }])
        });
        let face = TEST_FACE;
        let eyes = [test_eye(215, 110), test_eye(105, 110)];
        let params = as_given();
        assert!(line_layer(&luma, None, face, &eyes, &params)
            .lines
            .is_empty());
        let off = LineParams {
            lip_contrast: 0.0,
            ..params
        };
        assert!(line_layer(&luma, Some(&red), face, &eyes, &off)
            .lines
            .is_empty());
        // Read with its redness, the outline is drawn, near the lips' edge
        // all round: below, above and at both corners.
        let layer = line_layer(&luma, Some(&red), face, &eyes, &params);
        let points: Vec<Point> = layer.lines.iter().flat_map(|l| l.points.clone()).collect();
        assert!(!points.is_empty());
        for p in &points {
            let r = ((p[0] - 160.0) / 50.0).hypot((p[1] - 225.0) / 16.0);
            assert!((0.6..1.2).contains(&r), "{p:?} at {r}");
        }
        let near = |x: f32, y: f32| points.iter().any(|p| (p[0] - x).hypot(p[1] - y) < 5.0);
        assert!(near(160.0, 211.0) && near(160.0, 239.0), "{points:?}");
        assert!(near(112.0, 225.0) && near(208.0, 225.0), "{points:?}");
    }

    /// A face box 200 px wide at (60, 40) on a 320-px photo, with its two
    /// eye windows where the box puts them, for the tests of the zones
    /// placed by the eyes.
    fn zoned_face() -> (Rect, [Rect; 2]) {
        let eye = |x| Rect {
            x,
            y: 80,
            w: 80,
            h: 60,
        };
        let face = Rect {
            x: 60,
            y: 40,
            w: 200,
            h: 200,
        };
        (face, [eye(170), eye(70)])
    }

    /// A 320-px photo of light skin (grey 200) darkened by `depth(x, y)`
    /// grey levels at each pixel centre: the marks of a test.
    fn skin_with(depth: impl Fn(f32, f32) -> f32) -> GrayImage {
        GrayImage::from_fn(320, 320, |x, y| {
            let d = depth(x as f32 + 0.5, y as f32 + 0.5);
            image::Luma([(200.0 - d).round() as u8])
        })
    }

    /// Checks that of two equal marks on `img` (on [`zoned_face`]), the one
    /// in a zone with its own ρ is drawn and the other not, and that with
    /// `plain` (that ρ set to the face's) neither is: `near(p, in_zone)`
    /// tells the points of each mark.
    fn drawn_only_with_the_zones_rho(
        img: &GrayImage,
        plain: LineParams,
        near: impl Fn(&Point, bool) -> bool,
    ) {
        let (face, eyes) = zoned_face();
        let count = |layer: &LineLayer, in_zone: bool| {
            layer
                .lines
                .iter()
                .flat_map(|l| &l.points)
                .filter(|p| near(p, in_zone))
                .count()
        };
        let zoned = line_layer(img, None, face, &eyes, &as_given());
        assert!(count(&zoned, true) >= 30, "{:?}", zoned.lines);
        assert_eq!(count(&zoned, false), 0);
        let flat = line_layer(img, None, face, &eyes, &plain);
        assert_eq!(count(&flat, true), 0);
        assert_eq!(count(&flat, false), 0);
    }

    #[test]
    fn overlapping_zones_move_rho_no_further_than_one_does() {
        let zone = |x0: f32| Zone {
            x0,
            y0: 0.0,
            x1: x0 + 10.0,
            y1: 10.0,
            feather: 4.0,
        };
        // Two zones whose soft edges overlap over x 8..14: ρ never passes
        // theirs there. Then two apart, each with its own ρ.
        let map = rho_map(
            &[(zone(0.0), 0.995), (zone(12.0), 0.995)],
            0.99,
            1.0,
            24,
            12,
        );
        for x in 0..24 {
            let r = map.get(x, 5);
            assert!((0.99..=0.995).contains(&r), "{x}: {r}");
        }
        assert_eq!(map.get(5, 5), 0.995);
        assert_eq!(map.get(20, 5), 0.995);
        let two = rho_map(
            &[(zone(0.0), 0.998), (zone(30.0), 0.995)],
            0.99,
            1.0,
            44,
            12,
        );
        assert_eq!(two.get(5, 5), 0.998);
        assert_eq!(two.get(35, 5), 0.995);
        assert_eq!(two.get(22, 5), 0.99);
    }

    #[test]
    fn a_soft_crease_is_drawn_on_the_nose_and_not_on_the_cheek() {
        // Two equal faint creases, one on the nose, one on the cheek: 12
        // grey levels deep and soft (σ 2 px) on light skin, as a nose wing's
        // shading edge is. Drawn from 9 to 16 levels deep; at 17 both are.
        let crease = |x: f32, y: f32, cx: f32| {
            let along = (1.0 - ((y - 167.5).abs() - 22.0).max(0.0) / 3.0).clamp(0.0, 1.0);
            along * (-(x - cx).powi(2) / (2.0 * 2.0 * 2.0)).exp()
        };
        let img = skin_with(|x, y| 12.0 * (crease(x, y, 160.0) + crease(x, y, 90.0)));
        let nose_rho = as_given().fdog.rho;
        // With the nose filtered as the rest of the face, neither is drawn.
        drawn_only_with_the_zones_rho(
            &img,
            LineParams {
                nose_rho,
                ..as_given()
            },
            |p, nose| {
                let cx = if nose { 160.0 } else { 90.0 };
                (p[0] - cx).abs() < 4.0 && (145.0..190.0).contains(&p[1])
            },
        );
    }

    #[test]
    fn a_faint_band_is_drawn_as_a_brow_above_an_eye_and_not_on_the_cheek() {
        // Two equal faint bands, 14 grey levels deep and soft (σ 1.5 px)
        // on light skin, as a thin fair brow is: one above the left eye, in
        // its brow zone, one on the cheek below it. Drawn from 12 to 16
        // levels deep; at 18 both are.
        let depth = 14.0;
        let band = |x: f32, y: f32, cy: f32| {
            let along = (1.0 - ((x - 110.0).abs() - 25.0).max(0.0) / 3.0).clamp(0.0, 1.0);
            along * (-(y - cy).powi(2) / (2.0 * 1.5 * 1.5)).exp()
        };
        let img = skin_with(|x, y| depth * (band(x, y, 80.0) + band(x, y, 200.0)));
        let brow_rho = as_given().fdog.rho;
        // With the brows filtered as the rest of the face, neither is drawn.
        drawn_only_with_the_zones_rho(
            &img,
            LineParams {
                brow_rho,
                ..as_given()
            },
            |p, brow| {
                let cy = if brow { 80.0 } else { 200.0 };
                (p[1] - cy).abs() < 4.0 && (90.0..130.0).contains(&p[0])
            },
        );
    }

    #[test]
    fn a_small_face_is_analysed_enlarged_and_mapped_back() {
        // Two dark rings 3 px apart, as the lids of a small eye are: on the
        // photo's own grid the FDoG's blur would merge them.
        let img = GrayImage::from_fn(100, 100, |x, y| {
            let d = (x as f32 + 0.5 - 50.0).hypot(y as f32 + 0.5 - 50.0);
            let ring = |r: f32| 1.0 - (d - r).abs().clamp(0.0, 1.0);
            image::Luma([(210.0 - 170.0 * ring(20.0).max(ring(23.0))) as u8])
        });
        let face = Rect {
            x: 12,
            y: 12,
            w: 75,
            h: 75,
        };
        let layer = line_layer(&img, None, face, &[], &as_given());
        assert!((layer.unit - 0.5).abs() < 1e-3, "unit {}", layer.unit);
        let on = |r: f32| {
            layer.lines.iter().any(|l| {
                l.closed
                    && l.points
                        .iter()
                        .all(|p| ((p[0] - 50.0).hypot(p[1] - 50.0) - r).abs() < 1.0)
            })
        };
        assert!(on(20.0) && on(23.0), "both rings, in photo pixels");
    }

    #[test]
    fn a_wide_face_is_analysed_smaller_and_mapped_back() {
        let img = GrayImage::from_fn(400, 200, |x, _| {
            image::Luma([if x < 200 { 60 } else { 200 }])
        });
        let face = Rect {
            x: 0,
            y: 0,
            w: 640,
            h: 200,
        };
        let layer = line_layer(&img, None, face, &[], &as_given());
        assert!((layer.unit - 2.0).abs() < 1e-3);
        assert!(!layer.lines.is_empty());
        for l in &layer.lines {
            assert!(
                l.points.iter().all(|p| (p[0] - 197.0).abs() < 6.0),
                "near the step"
            );
        }
    }

    #[test]
    fn destaircasing_brings_a_digital_line_nearer_its_edge() {
        // The pixel centres of lines y = m·x, as a thinned skeleton steps
        // along them, and their root-mean-square offset from the line
        // before and after.
        let digital = |m: f32| -> Vec<Point> {
            (0..60)
                .map(|x| [x as f32 + 0.5, (x as f32 * m).round() + 0.5])
                .collect()
        };
        let rms = |v: &[Point], m: f32| {
            let inner = &v[1..v.len() - 1];
            let sq: f32 = inner
                .iter()
                .map(|p| ((p[1] - 0.5) - m * (p[0] - 0.5)).powi(2) / (1.0 + m * m))
                .sum();
            (sq / inner.len() as f32).sqrt()
        };
        for (m, most) in [(0.5, 0.75), (1.0 / 3.0, 0.3), (0.25, 0.6), (0.1, 0.82)] {
            let raw = digital(m);
            let (before, after) = (rms(&raw, m), rms(&destaircased(&raw, false), m));
            assert!(after < most * before, "slope {m}: {before} -> {after}");
        }
        let raw = digital(1.0 / 3.0);
        let smooth = destaircased(&raw, false);
        assert_eq!((smooth[0], smooth[59]), (raw[0], raw[59]));
        // The ends stay; a straight run stays straight.
        let row: Vec<Point> = (0..8).map(|x| [x as f32, 4.0]).collect();
        assert_eq!(destaircased(&row, false), row);
        // A closed loop wraps: the corners of a square move in, by a
        // quarter of a pixel along each axis, and nothing else moves.
        let square = [
            [0.0, 0.0],
            [1.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [2.0, 2.0],
            [1.0, 2.0],
            [0.0, 2.0],
            [0.0, 1.0],
        ];
        let s = destaircased(&square, true);
        assert_eq!(s[0], [0.25, 0.25]);
        assert_eq!(s[1], [1.0, 0.0]);
        assert_eq!(s[4], [1.75, 1.75]);
        assert_eq!(destaircased(&square[..2], false), square[..2]);
    }

    #[test]
    fn a_point_by_a_step_moves_onto_it_and_one_in_a_valley_stays() {
        // A soft step from dark (x < 20) to light, and a dark line at x = 60
        // on light: columns only, so the gradient runs along x.
        let img = GrayF::from_fn(80, 20, |x, y| {
            let _ = y;
            let x = x as f32;
            let step = 0.2 + 0.6 / (1.0 + (-(x - 19.5) / 0.8).exp());
            let valley = 0.6 * (-(x - 60.0).powi(2) / 2.0).exp();
            if x < 40.0 {
                step
            } else {
                0.8 - valley
            }
        });
        let blurred = gaussian_blur(&img, 1.0);
        // A pixel and a half into the dark side: onto the edge, to within a
        // quarter pixel; a pixel in, the same; on the edge, no move.
        for x in [18.0f32, 18.5, 19.5] {
            let [dx, dy] = onto_the_edge(&blurred, x, 10.0, EDGE_REACH);
            assert!(
                (x + dx - 19.5).abs() <= 0.25 && dy.abs() < 1e-4,
                "{x}: {dx}"
            );
        }
        // Never further than the reach.
        let [dx, _] = onto_the_edge(&blurred, 16.0, 10.0, EDGE_REACH);
        assert!(dx > 0.0 && dx <= EDGE_REACH, "{dx}");
        // In the valley, at its centre or off it, and on flat paper: stays.
        for x in [60.0f32, 59.0, 61.0, 75.0] {
            assert_eq!(
                onto_the_edge(&blurred, x, 10.0, EDGE_REACH),
                [0.0, 0.0],
                "{x}"
            );
        }
    }

    #[test]
    fn smoothing_keeps_constants_and_wraps() {
        assert_eq!(smooth(&[2.0; 5], false, 2), vec![2.0; 5]);
        let s = smooth(&[0.0, 0.0, 0.0, 3.0], true, 1);
        assert_eq!(s, vec![1.0, 0.0, 1.0, 1.0]);
    }
}
