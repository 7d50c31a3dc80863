//! Styling: a vector scene and a style become a drawing. This is the only
//! place where style settings turn into geometry (tapered outlines, hatch
//! lines, jitter), so the SVG and raster outputs, which both draw the
//! result, cannot disagree about them.

use std::borrow::Cow;

use lyon::algorithms::hatching::{HatchSegment, Hatcher, HatchingOptions, RegularHatchingPattern};
use lyon::math::{point, Angle};
use lyon::path::Path as LyonPath;

use super::drawing::{Drawing, Item, Layer, LineCap, LineJoin, Paint, Seg, SubPath};
use super::hatch::{hatch, HatchParams, MIN_WIDTH};
use crate::face::WindowName;
use crate::lines::bezier::{Cubic, Point};
use crate::scene::{Region, Scene, SceneDot, Stroke};
use crate::style::{BaseMode, Cap, Color, Dots, Join, Lines, Style};

fn rgb(c: Color) -> [u8; 3] {
    [c.r, c.g, c.b]
}

fn cap(c: Cap) -> LineCap {
    match c {
        Cap::Butt => LineCap::Butt,
        Cap::Round => LineCap::Round,
        Cap::Square => LineCap::Square,
    }
}

fn join(j: Join) -> LineJoin {
    match j {
        Join::Miter => LineJoin::Miter,
        Join::Round => LineJoin::Round,
        Join::Bevel => LineJoin::Bevel,
    }
}

/// A small, fast, seedable generator (SplitMix64): the jitter must be the
/// same on every run and platform, and needs no statistical finesse.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        // Uniform in [-1, 1).
        (z >> 40) as f32 / (1u64 << 23) as f32 - 1.0
    }

    fn offset(&mut self, amp: f32) -> Point {
        [self.next() * amp, self.next() * amp]
    }
}

fn add(a: Point, b: Point) -> Point {
    [a[0] + b[0], a[1] + b[1]]
}

/// A stroke's cubics with a seeded wobble: segment ends move by one shared
/// offset (so the chain stays connected), control points by their own.
fn jittered(cubics: &[Cubic], amp: f32, rng: &mut SplitMix) -> Vec<Cubic> {
    if amp <= 0.0 {
        return cubics.to_vec();
    }
    let mut prev_end = rng.offset(amp);
    cubics
        .iter()
        .map(|c| {
            let end = rng.offset(amp);
            let out = Cubic {
                p0: add(c.p0, prev_end),
                p1: add(c.p1, rng.offset(amp)),
                p2: add(c.p2, rng.offset(amp)),
                p3: add(c.p3, end),
            };
            prev_end = end;
            out
        })
        .collect()
}

/// The outline of an open stroke of varying width that narrows towards
/// its free ends, as a closed path of cubics: each segment of the centre
/// line is offset to both sides by moving its control points along the
/// normals at its ends (the classic approximation of an offset curve,
/// close for widths small beside the curvature, as a pen line's are), so
/// the outline has as many segments per side as the centre line and an SVG
/// writes it in about twice the space, not the dozens of points a polygon
/// takes. `width(k, t)` is the full width at parameter `t` of segment `k`,
/// taken at the segment's ends and thirds; it is multiplied by the taper
/// profile `√(min(1, s / (taper·L), (L − s) / (taper·L)))` along the arc
/// length `s` (each term only at a free end): blunt like a pen set down
/// and lifted, not a needle. The tips keep `tip` of the width (see
/// [`LINE_TIP`], [`HAIR_TIP`]). An end that is not free is rounded, so lines
/// that meet at a junction join without a notch. The command structure
/// depends only on the number of segments and which ends are free, so the
/// outlines of a stroke's two ends in a morph interpolate.
fn tapered_outline(
    cubics: &[Cubic],
    width: impl Fn(usize, f32) -> f32,
    taper: f32,
    tip: f32,
    free: [bool; 2],
) -> Option<SubPath> {
    let n = cubics.len();
    if n == 0 {
        return None;
    }
    // Arc length along the chain, per segment the mean of chord and
    // control polygon (a fair estimate for the gentle curves of a fit).
    let seg_len: Vec<f32> = cubics
        .iter()
        .map(|c| 0.5 * (dist(c.p0, c.p1) + dist(c.p1, c.p2) + dist(c.p2, c.p3) + dist(c.p0, c.p3)))
        .collect();
    let total: f32 = seg_len.iter().sum();
    let ramp = (taper * total).max(1e-3);
    let profile = |s: f32| {
        let mut f = 1.0f32;
        if taper > 0.0 && free[0] {
            f = f.min(s / ramp);
        }
        if taper > 0.0 && free[1] {
            f = f.min((total - s) / ramp);
        }
        f.clamp(0.0, 1.0).sqrt().max(tip)
    };
    let normals = break_normals(cubics, false);
    // Half widths at each segment's ends and thirds.
    let mut start = 0.0f32;
    let halves: Vec<[f32; 4]> = cubics
        .iter()
        .enumerate()
        .map(|(k, _)| {
            let h = [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0]
                .map(|t| 0.5 * width(k, t) * profile(start + t * seg_len[k]));
            start += seg_len[k];
            h
        })
        .collect();
    let side =
        |k: usize, sign: f32| offset_cubic(&cubics[k], normals[k], normals[k + 1], halves[k], sign);
    let mut segs = Vec::with_capacity(2 * n + 2);
    let left: Vec<Cubic> = (0..n).map(|k| side(k, 1.0)).collect();
    let right: Vec<Cubic> = (0..n).rev().map(|k| side(k, -1.0)).collect();
    segs.extend(left.iter().map(|c| Seg::Cubic(c.p1, c.p2, c.p3)));
    let last = &cubics[n - 1];
    // The end's cap: flat (a line across) where the end is free, else round.
    if free[1] {
        segs.push(Seg::Line(right[0].p3));
    } else {
        round_cap(last.p3, normals[n], halves[n - 1][3], &mut segs);
    }
    segs.extend(right.iter().map(|c| Seg::Cubic(c.p2, c.p1, c.p0)));
    // A free start's flat cap is the line back to `start`, which the
    // close draws: written out, it would be one more command per outline
    // in every keyframe.
    if !free[0] {
        let back = [-normals[0][0], -normals[0][1]];
        round_cap(cubics[0].p0, back, halves[0][0], &mut segs);
    }
    Some(SubPath {
        start: left[0].p0,
        segs,
        closed: true,
    })
}

/// The width kept at the free tips of a line-layer stroke, as a fraction
/// of its width there: a pen set down and lifted leaves a visible end, and
/// a needle tip would lose a short crease (a nose wing, the corner of an
/// eye) to the anti-aliasing at most of its length.
const LINE_TIP: f32 = 0.4;

/// The width kept at the tips of tapered detail strokes and hatch lines:
/// a hair, which keeps them visible when rasterized.
const HAIR_TIP: f32 = 0.08;

/// The outline of a closed stroke of varying width: its two offset loops,
/// the outer one way round and the inner the other, so a non-zero fill
/// paints the ring between them.
fn ring_outline(cubics: &[Cubic], width: impl Fn(usize, f32) -> f32) -> Option<Vec<SubPath>> {
    let n = cubics.len();
    if n == 0 {
        return None;
    }
    let normals = break_normals(cubics, true);
    let side = |sign: f32| -> Vec<Cubic> {
        (0..n)
            .map(|k| {
                let h = [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0].map(|t| 0.5 * width(k, t));
                offset_cubic(&cubics[k], normals[k], normals[k + 1], h, sign)
            })
            .collect()
    };
    let left = side(1.0);
    let right: Vec<Cubic> = side(-1.0).into_iter().rev().collect();
    let outer = SubPath {
        start: left[0].p0,
        segs: left.iter().map(|c| Seg::Cubic(c.p1, c.p2, c.p3)).collect(),
        closed: true,
    };
    let inner = SubPath {
        start: right[0].p3,
        segs: right.iter().map(|c| Seg::Cubic(c.p2, c.p1, c.p0)).collect(),
        closed: true,
    };
    Some(vec![outer, inner])
}

/// The unit normals at the breaks of a chain of cubics (`n + 1` of them):
/// at the ends the end tangents' (for a closed chain the seam's bisector),
/// inside the bisector of the two segments' normals.
fn break_normals(cubics: &[Cubic], closed: bool) -> Vec<Point> {
    let n = cubics.len();
    let end_normal = |c: &Cubic, at_end: bool| {
        let d = if at_end {
            first_nonzero(&[sub(c.p3, c.p2), sub(c.p3, c.p1), sub(c.p3, c.p0)])
        } else {
            first_nonzero(&[sub(c.p1, c.p0), sub(c.p2, c.p0), sub(c.p3, c.p0)])
        };
        unit([-d[1], d[0]])
    };
    let bisect = |a: Point, b: Point| {
        let m = unit([a[0] + b[0], a[1] + b[1]]);
        if m == [0.0, 0.0] {
            a
        } else {
            m
        }
    };
    let mut normals = Vec::with_capacity(n + 1);
    let (first, last) = (
        end_normal(&cubics[0], false),
        end_normal(&cubics[n - 1], true),
    );
    normals.push(if closed { bisect(last, first) } else { first });
    for k in 1..n {
        normals.push(bisect(
            end_normal(&cubics[k - 1], true),
            end_normal(&cubics[k], false),
        ));
    }
    normals.push(if closed { normals[0] } else { last });
    normals
}

/// A cubic offset to one side (`sign` ±1) by the half widths `h` at its
/// ends and thirds: its control points moved along the normals at its ends.
fn offset_cubic(c: &Cubic, n0: Point, n1: Point, h: [f32; 4], sign: f32) -> Cubic {
    let off = |p: Point, nn: Point, h: f32| [p[0] + sign * nn[0] * h, p[1] + sign * nn[1] * h];
    Cubic {
        p0: off(c.p0, n0, h[0]),
        p1: off(c.p1, n0, h[1]),
        p2: off(c.p2, n1, h[2]),
        p3: off(c.p3, n1, h[3]),
    }
}

/// The half disc at an end `p` from its side `p + h·n` round to `p − h·n`,
/// turning through the direction `(n.y, −n.x)`, as one cubic: its radius
/// is at most 1.8 % off (a fiftieth of a pixel on a pen line two pixels
/// wide), and a cap takes half the path data of two quarter circles.
fn round_cap(p: Point, n: Point, h: f32, segs: &mut Vec<Seg>) {
    const K: f32 = 4.0 / 3.0;
    let d = [n[1], -n[0]];
    let at = |a: f32, b: f32| {
        [
            p[0] + h * (a * n[0] + b * d[0]),
            p[1] + h * (a * n[1] + b * d[1]),
        ]
    };
    segs.push(Seg::Cubic(at(1.0, K), at(-1.0, K), at(-1.0, 0.0)));
}

fn dist(a: Point, b: Point) -> f32 {
    // Not `hypot`: its care for overflow costs a library call per point
    // of every frame, and pixel coordinates never come near it.
    let (dx, dy) = (a[0] - b[0], a[1] - b[1]);
    (dx * dx + dy * dy).sqrt()
}

fn sub(a: Point, b: Point) -> Point {
    [a[0] - b[0], a[1] - b[1]]
}

fn unit(v: Point) -> Point {
    let n = (v[0] * v[0] + v[1] * v[1]).sqrt();
    if n > 1e-6 {
        [v[0] / n, v[1] / n]
    } else {
        [0.0, 0.0]
    }
}

/// The first vector of `vs` that is not (nearly) zero, or zero.
fn first_nonzero(vs: &[Point]) -> Point {
    vs.iter()
        .copied()
        .find(|v| v[0] * v[0] + v[1] * v[1] > 1e-12)
        .unwrap_or([0.0, 0.0])
}

/// A line-layer stroke's width at parameter `t` of segment `k`: its
/// strength there (interpolated between the samples the segment covers)
/// mapped linearly from 0 to 1 onto `width_min..=width_max`.
fn line_width(stroke: &Stroke, strength: &[f32], lines: &Lines, k: usize, t: f32) -> f32 {
    let n = strength.len();
    let b = &stroke.fit.structure.breaks;
    let s = match (b.get(k), b.get(k + 1)) {
        (Some(&i0), Some(&i1)) if n > 0 => {
            let at = i0 as f32 + t * (i1 as f32 - i0 as f32);
            let (lo, frac) = (at.floor(), at - at.floor());
            let get = |i: usize| strength[i % n];
            get(lo as usize) * (1.0 - frac) + get(lo as usize + 1) * frac
        }
        _ => strength.first().copied().unwrap_or(1.0),
    };
    strength_width(s, lines)
}

/// The width of a line of strength `s`, see [`line_width`].
fn strength_width(s: f32, lines: &Lines) -> f32 {
    let u = s.clamp(0.0, 1.0);
    let max = lines.width_max.max(lines.width_min);
    lines.width_min + u * (max - lines.width_min)
}

/// A freckle is drawn at this fraction of its radius in the photo (or the
/// style's dot radius, if larger): a little smaller than the mark, as a
/// pen dot is.
const FRECKLE_SIZE: f32 = 0.7;

/// The radius a dot is drawn at, photo pixels: the style's dot radius or
/// [`FRECKLE_SIZE`] of the mark's, whichever is larger, times the dot's
/// weight (a morph shrinks a vanishing dot). The plotter draws it so too.
pub(crate) fn dot_radius(dot: &SceneDot, style: &Style) -> f32 {
    dot.weight.clamp(0.0, 1.0) * style.detail.dot_radius.max(FRECKLE_SIZE * dot.r)
}

/// Hatch lines inside the regions (even-odd) at `angle` degrees, `spacing`
/// pixels apart, as two-point sub-paths.
fn hatch_lines(regions: &[&Region], angle: f32, spacing: f32) -> Vec<SubPath> {
    // lyon's hatcher unwraps its first edge, so it must get at least one:
    // a polygon of non-zero area has edges in every direction.
    let has_area = |pts: &[Point]| {
        let a: f32 = (0..pts.len())
            .map(|i| {
                let (p, q) = (pts[i], pts[(i + 1) % pts.len()]);
                p[0] * q[1] - q[0] * p[1]
            })
            .sum();
        pts.len() >= 3 && a.is_finite() && a.abs() > 1e-3
    };
    let shapes: Vec<&[Point]> = regions
        .iter()
        .filter(|r| r.closed && has_area(&r.samples))
        .map(|r| r.samples.as_slice())
        .collect();
    if shapes.is_empty() {
        return Vec::new();
    }
    let mut b = LyonPath::builder();
    for samples in shapes {
        let mut it = samples.iter();
        let Some(&first) = it.next() else { continue };
        b.begin(point(first[0], first[1]));
        for &p in it {
            b.line_to(point(p[0], p[1]));
        }
        b.end(true);
    }
    let path = b.build();
    let mut out = Vec::new();
    let mut hatcher = Hatcher::new();
    // lyon's hatch lines run along (cos θ, −sin θ): in our y-down frame a
    // positive angle already turns them counter-clockwise on the page, as
    // the style says.
    let options = HatchingOptions::angle(Angle::degrees(angle)).with_tolerance(0.1);
    hatcher.hatch_path(
        path.iter(),
        &options,
        &mut RegularHatchingPattern {
            interval: spacing.max(0.5),
            callback: &mut |seg: &HatchSegment| {
                let (a, b) = (seg.a.position, seg.b.position);
                if let Some(sp) = SubPath::from_points(&[[a.x, a.y], [b.x, b.y]], false) {
                    out.push(sp);
                }
            },
        },
    );
    out
}

/// The regions the base draws: the two-tone regions, and the solid areas
/// when no line layer draws them (line art's fills in a style without one).
fn base_regions<'a>(scene: &'a Scene, style: &Style) -> Vec<&'a Region> {
    let solids = if style.lines.draw {
        &[][..]
    } else {
        &scene.solids[..]
    };
    scene.regions.iter().chain(solids).collect()
}

fn base_layer(scene: &Scene, style: &Style) -> Layer {
    let base = &style.base;
    let color = rgb(base.color);
    let shapes = base_regions(scene, style);
    // Fills and hatching need closed shapes; an outline draws open pieces too.
    let regions: Vec<SubPath> = shapes
        .iter()
        .filter(|r| r.closed || base.mode == BaseMode::Outline)
        .filter_map(|r| SubPath::from_cubics(&r.fit.segments, r.closed))
        .collect();
    let item = |paths: Vec<SubPath>, paint: Paint| Item {
        paths,
        paint,
        color,
        opacity: base.opacity,
        window: None,
        length: None,
    };
    let items = match base.mode {
        BaseMode::None => Vec::new(),
        BaseMode::Fill => vec![item(regions, Paint::Fill { even_odd: true })],
        BaseMode::Outline => vec![item(
            regions,
            Paint::Stroke {
                width: base.outline_width,
                cap: LineCap::Round,
                join: LineJoin::Round,
            },
        )],
        BaseMode::Hatch => {
            let paint = Paint::Stroke {
                width: base.hatch_width,
                cap: LineCap::Butt,
                join: LineJoin::Miter,
            };
            let mut items = vec![item(
                hatch_lines(&shapes, base.hatch_angle, base.hatch_spacing),
                paint,
            )];
            if base.cross_hatch {
                items.push(item(
                    hatch_lines(&shapes, base.hatch_angle + 90.0, base.hatch_spacing),
                    paint,
                ));
            }
            items
        }
    };
    Layer {
        id: "base".into(),
        items,
    }
}

fn stroke_item(stroke: &Stroke, style: &Style, rng: &mut SplitMix) -> Option<Item> {
    let d = &style.detail;
    let cubics = jittered(&stroke.fit.segments, d.jitter, rng);
    let (path, paint) = if d.taper > 0.0 && !stroke.closed {
        (
            tapered_outline(&cubics, |_, _| d.width, d.taper, HAIR_TIP, stroke.free_ends)?,
            Paint::Fill { even_odd: false },
        )
    } else {
        (
            SubPath::from_cubics(&cubics, stroke.closed)?,
            Paint::Stroke {
                width: d.width,
                cap: cap(d.cap),
                join: join(d.join),
            },
        )
    };
    Some(Item {
        paths: vec![path],
        paint,
        color: rgb(d.color),
        opacity: d.intensity,
        window: stroke.window,
        // Line art's strokes have no window, so viewers never hide them.
        length: stroke.window.map(|_| stroke.length),
    })
}

/// A stroke of the line layer as a filled outline whose width follows its
/// strength (times its weight) and narrows at its free ends.
fn line_item(stroke: &Stroke, strength: &[f32], style: &Style) -> Option<Item> {
    let l = &style.lines;
    let width = |k, t| stroke.weight.clamp(0.0, 1.0) * line_width(stroke, strength, l, k, t);
    let paths = if stroke.closed {
        ring_outline(&stroke.fit.segments, width)?
    } else {
        vec![tapered_outline(
            &stroke.fit.segments,
            width,
            l.taper,
            LINE_TIP,
            stroke.free_ends,
        )?]
    };
    Some(Item {
        paths,
        paint: Paint::Fill { even_odd: false },
        color: rgb(l.color),
        opacity: l.intensity,
        window: None,
        length: None,
    })
}

/// The face width, photo pixels, on which a style's sizes in pixels (line
/// and stroke widths, dot radii, hatch spacing, fit tolerance, shortest
/// line) apply as written; the built-in styles were drawn for faces of
/// about this size. A portrait sizes its pen by its face against it, so
/// the same face looks the same drawn from a small photo or a large one.
pub const PEN_FACE: f32 = 250.0;

/// The factor on a style's pixel sizes for a face `face_width` photo
/// pixels wide: `face_width / PEN_FACE`; 1 where there is no face (0, or
/// not a number), as for line art.
pub fn pen_scale(face_width: f32) -> f32 {
    if face_width > 0.0 && face_width.is_finite() {
        face_width / PEN_FACE
    } else {
        1.0
    }
}

/// `style` as a portrait of `scene` (or an animation whose first key it
/// is) draws it: the pen sized for its face (see [`pen_for_face`]).
/// Apply it once, to the style of a whole animation, so every frame draws
/// with one pen.
pub fn portrait_style<'a>(scene: &Scene, style: &'a Style) -> Cow<'a, Style> {
    match pen_for_face(scene.face_width, style) {
        Some(s) => Cow::Owned(s),
        None => Cow::Borrowed(style),
    }
}

/// A scene styled as a portrait: [`style_scene`] with [`portrait_style`].
pub fn style_portrait(scene: &Scene, style: &Style) -> Drawing {
    style_scene(scene, &portrait_style(scene, style))
}

/// A style's pen for a face `face_width` photo pixels wide ([`pen_scale`]
/// of it, `f`):
/// - on a larger face, every pixel size of the pen times `f`: line and
///   stroke widths, dot radius and jitter, the base's outline, hatch and
///   smallest region (times `f²`), and the fit's tolerance (a curve as
///   close to its pixels relative to the face, in as few segments); the
///   shortest line is scaled where the scene is built
///   ([`crate::portrait::line_min_length`]), the tone's hatching where it
///   is laid ([`super::hatch::Tone::hatch_scale`]). A portrait of a
///   4000-px photo is then the portrait of a 1000-px one, enlarged, not
///   the same drawing in hairlines.
/// - on a smaller face, the fit's tolerance times `f` too: the corners of
///   eyes, lids and nostrils of a face 100 px wide are a few pixels, and a
///   fit as loose as on a large face would straighten them (the smallest
///   of the samples' faces drew 0.036 less of its features). For a
///   style that hatches, the line and stroke widths times `f` but never
///   below [`MIN_WIDTH`] (or the style's own width, if thinner): an outline
///   drawn with the pen of a large face would cover a small one in ink that
///   tells nothing of its tone. Other styles keep their widths there, which
///   stay legible on a small face.
///
/// `None` when the style is drawn as written. Cost: a copy of the style.
pub fn pen_for_face(face_width: f32, style: &Style) -> Option<Style> {
    let f = pen_scale(face_width);
    if f == 1.0 {
        return None;
    }
    let mut s = style.clone();
    if f > 1.0 {
        s.lines.width_min *= f;
        s.lines.width_max *= f;
        s.detail.width *= f;
        s.detail.dot_radius *= f;
        s.detail.jitter *= f;
        s.base.outline_width *= f;
        s.base.hatch_width *= f;
        s.base.hatch_spacing *= f;
        s.base.min_area = (s.base.min_area as f32 * f * f).round() as u32;
        s.fit.tolerance *= f;
    } else {
        if style.hatch.draw {
            let scale = |w: f32| (w * f).max(w.min(MIN_WIDTH));
            s.lines.width_min = scale(s.lines.width_min);
            s.lines.width_max = scale(s.lines.width_max);
            s.detail.width = scale(s.detail.width);
        }
        s.fit.tolerance *= f;
    }
    Some(s)
}

/// The hatching a style asks for (a line shorter than twice its width is
/// not drawn).
pub(crate) fn hatch_params(style: &Style) -> HatchParams {
    let h = &style.hatch;
    HatchParams {
        levels: h.levels.as_slice().to_vec(),
        angles: h.angles.as_slice().to_vec(),
        spacing: h.spacing,
        overshoot: h.overshoot,
        wobble: h.wobble,
        gamma: h.gamma,
        min_length: 2.0 * h.width,
        line_width: h.width,
    }
}

/// The hatching of the scene's tone as the style asks, full ink: with a
/// `taper`, one filled outline per hatch line narrowing over `taper` pixels
/// at both ends; without, the centre lines stroked with round ends (a
/// quarter of the path data); `None` when the style does not hatch or the
/// scene has no tone.
fn hatch_layer(scene: &Scene, style: &Style) -> Option<Layer> {
    let h = &style.hatch;
    let tone = scene.tone.as_ref().filter(|_| h.draw)?;
    let runs = hatch(tone, scene.width, scene.height, &hatch_params(style));
    let width = h.width * tone.hatch_scale(h.width);
    let (paths, paint) = if h.taper > 0.0 {
        let paths = runs
            .iter()
            .filter_map(|run| {
                let taper = (h.taper / run.length.max(1e-3)).min(0.5);
                let cubics: Vec<Cubic> = run
                    .points
                    .windows(2)
                    .map(|w| Cubic::line(w[0], w[1]))
                    .collect();
                tapered_outline(&cubics, |_, _| width, taper, HAIR_TIP, [true; 2])
            })
            .collect();
        (paths, Paint::Fill { even_odd: false })
    } else {
        let paths = runs
            .iter()
            .filter_map(|run| SubPath::from_points(&run.points, false))
            .collect();
        let paint = Paint::Stroke {
            width,
            cap: LineCap::Round,
            join: LineJoin::Round,
        };
        (paths, paint)
    };
    Some(Layer {
        id: "hatch".into(),
        items: vec![Item {
            paths,
            paint,
            color: rgb(h.color),
            opacity: 1.0,
            window: None,
            length: None,
        }],
    })
}

/// Applies a style to a scene. Deterministic: the jitter's sequence depends
/// only on the style's seed and the scene. Cost: linear in the scene's
/// segments, plus hatching (linear in hatch lines × region edges crossed).
pub fn style_scene(scene: &Scene, style: &Style) -> Drawing {
    // The hatching reads only the tone: it is laid while the strokes are
    // styled.
    let (hatch, (mut layers, at)) =
        rayon::join(|| hatch_layer(scene, style), || stroke_layers(scene, style));
    if let Some(h) = hatch {
        layers.insert(at, h);
    }
    Drawing {
        width: scene.width,
        height: scene.height,
        paper: rgb(style.paper.color),
        layers,
    }
}

/// Every layer of the styled scene but the hatching, and the place of the
/// hatching among them.
fn stroke_layers(scene: &Scene, style: &Style) -> (Vec<Layer>, usize) {
    let mut rng = SplitMix(style.detail.seed);
    let mut hatch_at = 1;
    let mut layers = vec![base_layer(scene, style)];
    // The line layer and line art's lines first, in a `lines` group (left
    // out when empty); then one group per face window, kept even when empty
    // so a portrait's document always has the same structure.
    let groups = std::iter::once(None).chain(WindowName::ALL.map(Some));
    for window in groups {
        let mut items: Vec<Item> = Vec::new();
        if window.is_none() && style.lines.draw {
            let solids: Vec<SubPath> = scene
                .solids
                .iter()
                .filter_map(|r| SubPath::from_cubics(&r.fit.segments, true))
                .collect();
            if !solids.is_empty() {
                items.push(Item {
                    paths: solids,
                    paint: Paint::Fill { even_odd: true },
                    color: rgb(style.lines.color),
                    opacity: style.lines.intensity,
                    window: None,
                    length: None,
                });
            }
        }
        items.extend(
            scene
                .strokes
                .iter()
                .filter(|s| s.window == window)
                .filter_map(|s| match &s.strength {
                    Some(v) if style.lines.draw => line_item(s, v, style),
                    // Line art's lines, in a style without a line layer.
                    _ => stroke_item(s, style, &mut rng),
                }),
        );
        if style.detail.dots != Dots::None {
            for dot in scene.dots.iter().filter(|d| d.window == window) {
                items.push(Item {
                    paths: vec![SubPath::circle(dot.at, dot_radius(dot, style))],
                    paint: Paint::Fill { even_odd: false },
                    color: rgb(style.detail.color),
                    opacity: style.detail.intensity,
                    window,
                    length: None,
                });
            }
        }
        if window.is_none() {
            // The outlines first, then the hatching, as an artist works.
            if !items.is_empty() {
                layers.push(Layer {
                    id: "lines".into(),
                    items,
                });
            }
            hatch_at = layers.len();
            continue;
        }
        layers.push(Layer {
            id: window.map_or("lines", |w| w.as_str()).into(),
            items,
        });
    }
    (layers, hatch_at)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lines::fit::{fit, FitParams};

    /// A wave, so the fit has several segments.
    fn wave() -> Vec<Point> {
        (0..=80)
            .map(|i| {
                let x = 10.0 + i as f32;
                [x, 50.0 + 15.0 * (x / 8.0).sin()]
            })
            .collect()
    }

    /// The boundary of an axis-aligned square, one sample per pixel, as a
    /// closed chain.
    fn square(x0: f32, y0: f32, side: f32) -> Vec<Point> {
        let n = side as usize;
        let mut pts = Vec::new();
        for i in 0..n {
            pts.push([x0 + i as f32, y0]);
        }
        for i in 0..n {
            pts.push([x0 + side, y0 + i as f32]);
        }
        for i in 0..n {
            pts.push([x0 + side - i as f32, y0 + side]);
        }
        for i in 0..n {
            pts.push([x0, y0 + side - i as f32]);
        }
        pts
    }

    fn region(samples: Vec<Point>, hole: bool) -> Region {
        Region {
            hole,
            closed: true,
            fit: fit(&samples, true, &FitParams::default()),
            samples,
        }
    }

    /// The sub-path's on-curve points: its start and every segment's end.
    fn ends(sp: &SubPath) -> Vec<Point> {
        let mut out = vec![sp.start];
        out.extend(sp.segs.iter().map(|s| match *s {
            Seg::Line(p) | Seg::Cubic(_, _, p) => p,
        }));
        out
    }

    /// A straight horizontal centre line at y = 10 from x = 0 to 100 in
    /// four segments.
    fn straight() -> Vec<Cubic> {
        (0..4)
            .map(|k| Cubic::line([25.0 * k as f32, 10.0], [25.0 * (k + 1) as f32, 10.0]))
            .collect()
    }

    /// The outline's full width at each break of [`straight`]: the spread
    /// of its on-curve points in y at that x.
    fn widths_at_breaks(sp: &SubPath) -> Vec<f32> {
        let pts = ends(sp);
        (0..=4)
            .map(|k| {
                let x = 25.0 * k as f32;
                let ys: Vec<f32> = pts
                    .iter()
                    .filter(|p| (p[0] - x).abs() < 1e-4)
                    .map(|p| p[1])
                    .collect();
                assert!(ys.len() >= 2, "both sides at x = {x}: {pts:?}");
                let lo = ys.iter().copied().fold(f32::INFINITY, f32::min);
                let hi = ys.iter().copied().fold(f32::NEG_INFINITY, f32::max);
                hi - lo
            })
            .collect()
    }

    fn close(a: f32, b: f32, eps: f32) -> bool {
        (a - b).abs() <= eps
    }

    #[test]
    fn taper_narrows_towards_free_ends_only() {
        let sp = tapered_outline(&straight(), |_, _| 2.0, 0.25, HAIR_TIP, [true; 2]).unwrap();
        assert!(sp.closed);
        let w = widths_at_breaks(&sp);
        // The ramp is a quarter of the 100 px length: full width from 25 px
        // in, the 0.08 hair at the tips.
        let want = [0.16, 2.0, 2.0, 2.0, 0.16];
        for (got, want) in w.iter().zip(want) {
            assert!(close(*got, want, 1e-4), "widths {w:?}");
        }
        // Between tip and ramp's end the profile is the square root.
        let half = tapered_outline(&straight(), |_, _| 2.0, 0.5, HAIR_TIP, [true; 2]).unwrap();
        let w = widths_at_breaks(&half);
        assert!(close(w[1], 2.0 * 0.5f32.sqrt(), 1e-4), "widths {w:?}");
        assert!(close(w[2], 2.0, 1e-4), "widths {w:?}");
        // A line-layer stroke keeps 0.4 of its width at the tips.
        let pen = tapered_outline(&straight(), |_, _| 2.0, 0.25, LINE_TIP, [true; 2]).unwrap();
        let w = widths_at_breaks(&pen);
        assert!(
            close(w[0], 0.8, 1e-4) && close(w[4], 0.8, 1e-4),
            "widths {w:?}"
        );
    }

    #[test]
    fn a_line_layer_stroke_keeps_its_pen_tip() {
        // A straight line of full strength, free at both ends, in the
        // line-drawing style: its tips are 0.4 of its widest.
        let samples: Vec<Point> = (0..=100).map(|x| [x as f32, 10.0]).collect();
        let mut stroke = Stroke::detail(samples, false);
        stroke.strength = Some(vec![1.0; 101]);
        stroke.free_ends = [true; 2];
        let mut s = Scene::empty(120, 20);
        s.strokes.push(stroke);
        let style = crate::style::builtin("line-drawing").unwrap();
        let d = style_scene(&s, &style);
        let paths: Vec<&SubPath> = d
            .layers
            .iter()
            .flat_map(|l| &l.items)
            .flat_map(|i| &i.paths)
            .collect();
        assert_eq!(paths.len(), 1);
        let spread_at = |x: f32| {
            let ys: Vec<f32> = ends(paths[0])
                .into_iter()
                .filter(|p| (p[0] - x).abs() < 1e-3)
                .map(|p| p[1])
                .collect();
            ys.iter().copied().fold(f32::MIN, f32::max)
                - ys.iter().copied().fold(f32::MAX, f32::min)
        };
        let w = style.lines.width_max;
        for x in [0.0, 100.0] {
            assert!(
                close(spread_at(x), LINE_TIP * w, 1e-3),
                "tip at {x}: {} of {w}",
                spread_at(x)
            );
        }
    }

    #[test]
    fn a_joined_end_keeps_its_width_and_is_rounded() {
        let sp = tapered_outline(&straight(), |_, _| 2.0, 0.25, HAIR_TIP, [true, false]).unwrap();
        let w = widths_at_breaks(&sp);
        assert!(close(w[0], 0.16, 1e-4), "widths {w:?}");
        assert!(close(w[4], 2.0, 1e-4), "widths {w:?}");
        // The round cap, one cubic, reaches one half width beyond the end
        // at its middle, and stays within 2 % of that circle; the free end
        // is cut straight at x = 0.
        let caps: Vec<Cubic> = sp
            .cubics()
            .filter(|c| c.p0[0] > 99.9 && c.p3[0] > 99.9)
            .collect();
        assert_eq!(caps.len(), 1, "{sp:?}");
        let tip = caps[0].eval(0.5);
        assert!(
            close(tip[0], 101.0, 1e-4) && close(tip[1], 10.0, 1e-4),
            "{tip:?}"
        );
        for k in 0..=20 {
            let p = caps[0].eval(k as f32 / 20.0);
            let r = (p[0] - 100.0).hypot(p[1] - 10.0);
            assert!((r - 1.0).abs() <= 0.02, "radius {r} at {p:?}");
        }
        let pts = ends(&sp);
        let min_x = pts.iter().map(|p| p[0]).fold(f32::INFINITY, f32::min);
        assert!(close(min_x, 0.0, 1e-4), "{pts:?}");
    }

    #[test]
    fn no_taper_gives_constant_width() {
        for free in [[true; 2], [false; 2]] {
            let sp = tapered_outline(&straight(), |_, _| 2.0, 0.0, HAIR_TIP, free).unwrap();
            let w = widths_at_breaks(&sp);
            assert!(w.iter().all(|&v| close(v, 2.0, 1e-4)), "{free:?}: {w:?}");
        }
        // A style without taper strokes the centre line at the detail width.
        let mut s = Scene::empty(100, 100);
        s.strokes.push(Stroke::detail(wave(), false));
        let mut style = Style::default();
        style.detail.width = 1.7;
        let d = style_scene(&s, &style);
        let item = &d.layers.iter().find(|l| l.id == "LE").unwrap().items[0];
        assert_eq!(
            item.paint,
            Paint::Stroke {
                width: 1.7,
                cap: LineCap::Round,
                join: LineJoin::Round
            }
        );
        assert_eq!(
            item.paths,
            vec![SubPath::from_cubics(&s.strokes[0].fit.segments, false).unwrap()]
        );
    }

    #[test]
    fn style_taper_fills_open_strokes_and_strokes_closed_ones() {
        let mut s = Scene::empty(100, 100);
        s.strokes.push(Stroke::detail(wave(), false));
        let ring: Vec<Point> = (0..40)
            .map(|i| {
                let a = i as f32 / 40.0 * std::f32::consts::TAU;
                [50.0 + 10.0 * a.cos(), 50.0 + 10.0 * a.sin()]
            })
            .collect();
        s.strokes.push(Stroke::detail(ring, true));
        let mut style = Style::default();
        style.detail.taper = 0.3;
        style.detail.width = 3.0;
        let d = style_scene(&s, &style);
        let items = &d.layers.iter().find(|l| l.id == "LE").unwrap().items;
        assert_eq!(items.len(), 2);
        assert_eq!(items[0].paint, Paint::Fill { even_odd: false });
        assert!(matches!(items[1].paint, Paint::Stroke { width, .. } if width == 3.0));
        // The open stroke's outline is 3 px wide in the middle and a hair
        // at its ends. Its on-curve points run out along one side (start,
        // one per break), across the end, and back along the other, so
        // break k's two sides are points k and 2n + 1 - k; the close draws
        // the start's cap.
        let pts = ends(&items[0].paths[0]);
        let n = s.strokes[0].fit.segments.len();
        assert!(n >= 3, "the wave needs several segments");
        assert_eq!(pts.len(), 2 * n + 2);
        assert!(items[0].paths[0].closed);
        let w: Vec<f32> = (0..=n).map(|k| dist(pts[k], pts[2 * n + 1 - k])).collect();
        assert!(
            close(w[0], 3.0 * 0.08, 1e-3) && close(w[n], 3.0 * 0.08, 1e-3),
            "{w:?}"
        );
        assert!(
            w[1..n].iter().all(|&v| v > w[0] && v <= 3.0 + 1e-3),
            "{w:?}"
        );
        assert!(w.iter().any(|&v| close(v, 3.0, 1e-3)), "{w:?}");
    }

    #[test]
    fn no_jitter_leaves_the_geometry_unchanged() {
        let c = Stroke::detail(wave(), false).fit.segments;
        let mut rng = SplitMix(42);
        assert_eq!(jittered(&c, 0.0, &mut rng), c);
        // No numbers are drawn either, so later strokes' wobble is as it was.
        assert_eq!(rng.0, 42);
    }

    #[test]
    fn jitter_moves_points_by_at_most_its_amplitude_and_keeps_the_chain() {
        let c = Stroke::detail(wave(), false).fit.segments;
        assert!(c.len() >= 2, "the wave needs several segments");
        let j = jittered(&c, 0.8, &mut SplitMix(3));
        assert_eq!(j.len(), c.len());
        for (a, b) in c.iter().zip(&j) {
            for (p, q) in [(a.p0, b.p0), (a.p1, b.p1), (a.p2, b.p2), (a.p3, b.p3)] {
                assert!((p[0] - q[0]).abs() <= 0.8 && (p[1] - q[1]).abs() <= 0.8);
            }
        }
        assert_ne!(j, c);
        for w in j.windows(2) {
            assert_eq!(w[0].p3, w[1].p0, "segments stay joined");
        }
    }

    #[test]
    fn jitter_is_the_same_for_a_seed_and_differs_for_another() {
        let mut s = Scene::empty(100, 100);
        s.strokes.push(Stroke::detail(wave(), false));
        s.strokes.push(Stroke::detail(
            wave().iter().map(|p| [p[0], p[1] - 20.0]).collect(),
            false,
        ));
        let mut style = Style::default();
        style.detail.jitter = 1.0;
        style.detail.seed = 7;
        let a = style_scene(&s, &style);
        assert_eq!(style_scene(&s, &style), a);
        style.detail.seed = 8;
        let b = style_scene(&s, &style);
        assert_ne!(b, a);
        style.detail.jitter = 0.0;
        let plain = style_scene(&s, &style);
        assert_ne!(plain, a);
        // Only the geometry moves.
        let le = |d: &Drawing| {
            d.layers
                .iter()
                .find(|l| l.id == "LE")
                .unwrap()
                .items
                .clone()
        };
        for (x, y) in le(&a).iter().zip(le(&plain).iter()) {
            assert_eq!((x.paint, x.color, x.opacity), (y.paint, y.color, y.opacity));
            assert_eq!(ends(&x.paths[0]).len(), ends(&y.paths[0]).len());
        }
    }

    #[test]
    fn splitmix_is_spread_over_minus_one_to_one() {
        let mut rng = SplitMix(1);
        let v: Vec<f32> = (0..10_000).map(|_| rng.next()).collect();
        assert!(v.iter().all(|x| (-1.0..1.0).contains(x)));
        let mean = v.iter().sum::<f32>() / v.len() as f32;
        assert!(mean.abs() < 0.03, "mean {mean}");
        assert!(v.iter().any(|&x| x < -0.99) && v.iter().any(|&x| x > 0.99));
    }

    /// Each hatch line as its two ends.
    fn segments(lines: &[SubPath]) -> Vec<(Point, Point)> {
        lines
            .iter()
            .map(|sp| {
                assert!(!sp.closed);
                match sp.segs[..] {
                    [Seg::Line(b)] => (sp.start, b),
                    _ => panic!("not a two-point line: {sp:?}"),
                }
            })
            .collect()
    }

    #[test]
    fn hatch_lines_lie_inside_at_the_angle_and_spacing() {
        let sq = region(square(10.0, 10.0, 40.0), false);
        for angle in [0.0f32, 30.0, 45.0, 90.0, -60.0, 135.0] {
            let segs = segments(&hatch_lines(&[&sq], angle, 4.0));
            let a = angle.to_radians();
            // Positive angles turn counter-clockwise on the page, which
            // in a y-down frame is towards negative y.
            let dir = [a.cos(), -a.sin()];
            let normal = [-dir[1], dir[0]];
            // About one line per spacing across the square's extent along
            // the normal.
            let extent = 40.0 * (normal[0].abs() + normal[1].abs());
            let n = segs.len() as f32;
            assert!(
                (n - extent / 4.0).abs() <= 1.5,
                "{angle}°: {n} lines over {extent} px"
            );
            let mut offsets = Vec::new();
            for &(p, q) in &segs {
                for r in [p, q] {
                    assert!(
                        (10.0 - 1e-3..=50.0 + 1e-3).contains(&r[0])
                            && (10.0 - 1e-3..=50.0 + 1e-3).contains(&r[1]),
                        "{angle}°: {r:?} outside"
                    );
                }
                let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
                let len = dx.hypot(dy);
                assert!(len > 0.0);
                let cross = (dx * dir[1] - dy * dir[0]) / len;
                assert!(
                    cross.abs() < 1e-4,
                    "{angle}°: line {p:?}-{q:?} is off the angle"
                );
                // Each end on the square's boundary: a line runs across.
                let on_edge = |r: Point| {
                    [r[0] - 10.0, 50.0 - r[0], r[1] - 10.0, 50.0 - r[1]]
                        .iter()
                        .any(|d| d.abs() < 1e-3)
                };
                assert!(on_edge(p) && on_edge(q), "{angle}°: {p:?}-{q:?}");
                offsets.push(p[0] * normal[0] + p[1] * normal[1]);
            }
            offsets.sort_by(f32::total_cmp);
            for w in offsets.windows(2) {
                assert!((w[1] - w[0] - 4.0).abs() < 1e-3, "{angle}°: {offsets:?}");
            }
        }
    }

    #[test]
    fn hatching_leaves_holes_empty() {
        let outer = region(square(0.0, 0.0, 60.0), false);
        let hole = region(square(20.0, 20.0, 20.0), true);
        let segs = segments(&hatch_lines(&[&outer, &hole], 0.0, 3.0));
        let mut across_hole = 0;
        for (p, q) in segs {
            assert_eq!(p[1], q[1]);
            let (lo, hi) = (p[0].min(q[0]), p[0].max(q[0]));
            if p[1] > 20.0 && p[1] < 40.0 {
                across_hole += 1;
                // Beside the hole: a 20 px piece on either side of it.
                assert!(hi <= 20.0 + 1e-3 || lo >= 40.0 - 1e-3, "{p:?}-{q:?}");
                assert!((hi - lo - 20.0).abs() < 1e-3, "{p:?}-{q:?}");
            } else {
                assert!((hi - lo - 60.0).abs() < 1e-3, "{p:?}-{q:?}");
            }
        }
        assert!(across_hole >= 2 * 6, "{across_hole} pieces beside the hole");
    }

    #[test]
    fn a_dot_is_drawn_at_its_weight_of_the_radius() {
        let mut s = Scene::empty(40, 20);
        for (x, weight) in [(10.0, 1.0), (30.0, 0.5)] {
            s.dots.push(crate::scene::SceneDot {
                window: None,
                at: [x, 10.0],
                r: 0.0,
                weight,
            });
        }
        let style = Style::default();
        let d = style_scene(&s, &style);
        // A circle's width: the span of its cubics' end points across x.
        let widths: Vec<f32> = d
            .layers
            .iter()
            .flat_map(|l| &l.items)
            .flat_map(|i| &i.paths)
            .map(|p| {
                let xs: Vec<f32> = p.cubics().map(|c| c.p0[0]).collect();
                xs.iter().copied().fold(f32::MIN, f32::max)
                    - xs.iter().copied().fold(f32::MAX, f32::min)
            })
            .collect();
        let r = style.detail.dot_radius;
        assert_eq!(widths.len(), 2, "{widths:?}");
        assert!(close(widths[0], 2.0 * r, 1e-4), "{widths:?} for {r}");
        assert!(close(widths[1], r, 1e-4), "{widths:?} for {r}");
    }

    #[test]
    fn hatching_needs_a_closed_shape_with_area() {
        let flat = region((0..20).map(|i| [i as f32, 5.0]).collect(), false);
        assert!(hatch_lines(&[&flat], 45.0, 2.0).is_empty());
        let mut open = region(square(0.0, 0.0, 20.0), false);
        open.closed = false;
        assert!(hatch_lines(&[&open], 45.0, 2.0).is_empty());
        assert!(hatch_lines(&[], 45.0, 2.0).is_empty());
    }

    #[test]
    fn base_hatch_is_drawn_as_the_style_says() {
        let mut s = Scene::empty(60, 60);
        s.regions.push(region(square(10.0, 10.0, 40.0), false));
        let mut style = Style::default();
        style.base.mode = BaseMode::Hatch;
        style.base.hatch_angle = 30.0;
        style.base.hatch_spacing = 5.0;
        style.base.hatch_width = 0.7;
        style.base.color = Color::new(10, 20, 30);
        style.base.opacity = 0.4;
        let d = style_scene(&s, &style);
        let base = &d.layers[0];
        assert_eq!(base.id, "base");
        assert_eq!(base.items.len(), 1);
        let item = &base.items[0];
        assert_eq!(
            item.paint,
            Paint::Stroke {
                width: 0.7,
                cap: LineCap::Butt,
                join: LineJoin::Miter
            }
        );
        assert_eq!((item.color, item.opacity), ([10, 20, 30], 0.4));
        // Along (cos a, -sin a) for a = 30°, then 120° for the cross set.
        let along = |lines: &[SubPath], a: f32| {
            let d = [a.to_radians().cos(), -a.to_radians().sin()];
            let segs = segments(lines);
            !segs.is_empty()
                && segs.iter().all(|(p, q)| {
                    let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
                    ((dx * d[1] - dy * d[0]) / dx.hypot(dy)).abs() < 1e-4
                })
        };
        assert!(along(&item.paths, 30.0));
        style.base.cross_hatch = true;
        let d = style_scene(&s, &style);
        let items = &d.layers[0].items;
        assert_eq!(items.len(), 2);
        assert_eq!(items[0], item.clone());
        assert!(along(&items[1].paths, 120.0));
    }

    #[test]
    fn the_pen_is_sized_by_the_face() {
        let hatched = crate::style::builtin("pen-and-ink").unwrap();
        // A face half the reference width, hatched: widths halved, none
        // below MIN_WIDTH unless the style's own is thinner.
        let small = pen_for_face(PEN_FACE / 2.0, &hatched).unwrap();
        assert_eq!(
            small.lines.width_max,
            (hatched.lines.width_max / 2.0).max(MIN_WIDTH)
        );
        assert_eq!(
            small.lines.width_min,
            hatched.lines.width_min.min(MIN_WIDTH)
        );
        assert_eq!(
            small.detail.width,
            (hatched.detail.width / 2.0).max(MIN_WIDTH)
        );
        assert!(small.lines.width_max < hatched.lines.width_max);
        // Every style fits a small face proportionally finer.
        assert_eq!(small.fit.tolerance, hatched.fit.tolerance / 2.0);
        // A style that does not hatch keeps its widths on a small face.
        let lines = crate::style::builtin("line-drawing").unwrap();
        let small = pen_for_face(PEN_FACE / 2.0, &lines).unwrap();
        assert_eq!(small.fit.tolerance, lines.fit.tolerance / 2.0);
        assert_eq!(
            Style {
                fit: lines.fit,
                ..small
            },
            lines
        );
        // A face three times the reference: every size of the pen tripled,
        // the smallest region nine times, whatever the style.
        for style in [&hatched, &lines] {
            let big = pen_for_face(3.0 * PEN_FACE, style).unwrap();
            assert_eq!(big.lines.width_min, 3.0 * style.lines.width_min);
            assert_eq!(big.lines.width_max, 3.0 * style.lines.width_max);
            assert_eq!(big.detail.width, 3.0 * style.detail.width);
            assert_eq!(big.detail.dot_radius, 3.0 * style.detail.dot_radius);
            assert_eq!(big.base.outline_width, 3.0 * style.base.outline_width);
            assert_eq!(big.base.hatch_spacing, 3.0 * style.base.hatch_spacing);
            assert_eq!(big.fit.tolerance, 3.0 * style.fit.tolerance);
            assert_eq!(big.base.min_area, 9 * style.base.min_area);
            // The tone's hatching is scaled where it is laid, not twice.
            assert_eq!(big.hatch, style.hatch);
        }
        // The reference face, or no face at all: as written.
        for face in [PEN_FACE, 0.0, -5.0, f32::NAN, f32::INFINITY] {
            assert!(pen_for_face(face, &hatched).is_none(), "{face}");
        }
    }
}
