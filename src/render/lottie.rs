//! Lottie (Bodymovin JSON) animations, and Telegram stickers (`.tgs`).
//!
//! The same legs the animated SVG is written from ([`MorphPart`]s), with
//! the same pairing: layers and items by index, runs of opaque strokes
//! joined, and each item's sub-paths morphed from the leg's start to its
//! end when their structure matches, cross-faded otherwise. Lottie players interpolate a path shape only
//! between keyframes of one vertex count, so every path is written with the
//! same vertices at both ends; our cubic segments become Lottie's form
//! (vertices `v`, and in `i` and out `o` tangents relative to their
//! vertex). Each drawing layer of each part of each leg is one shape layer
//! whose in and out points (`ip`, `op`) are its leg's frames, so legs join
//! exactly; ping-pong plays the legs back reversed after the forward ones,
//! as copies of the same layers keyed the other way. Lottie's y axis
//! points down, like ours, so coordinates map directly.
//!
//! Lottie has no repeat setting in the file: the player decides (lottie-web
//! loops when asked to, Telegram always loops). Once and loop write the
//! same document, which ends on the last keyframe's frame.
//!
//! Limits: a part's cross-fade opacity is applied to each of its shape
//! layers on its own, so where two layers of one fading part overlap they
//! are composited one over the other rather than as one group.

use serde::{Serialize, Serializer};

use super::drawing::{Drawing, Item, LineCap, LineJoin, Paint, Seg, SubPath};
use super::smil::{merged, plan, MorphPart, RepeatMode};

/// Timing of a Lottie animation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LottieTiming {
    /// Frames per second of the document (`fr`).
    pub fps: f32,
    /// Frames from one keyframe to the next (a leg), at least 1.
    pub frames_per_leg: u32,
    /// How it plays; ping-pong adds the legs reversed after the forward
    /// ones.
    pub repeat: RepeatMode,
}

impl LottieTiming {
    /// The document's length in frames (`op`) for `legs` legs: the forward
    /// legs plus the last keyframe's own frame, or for ping-pong the legs
    /// there and back (the first frame comes round again when it loops).
    pub fn frames(&self, legs: usize) -> u64 {
        let forward = legs as u64 * self.frames_per_leg.max(1) as u64;
        match self.repeat {
            RepeatMode::PingPong => 2 * forward,
            _ => forward + 1,
        }
    }

    /// The document's length, seconds.
    pub fn seconds(&self, legs: usize) -> f64 {
        self.frames(legs) as f64 / self.fps.max(f32::MIN_POSITIVE) as f64
    }
}

/// Telegram's sticker canvas, pixels a side.
pub const TGS_SIZE: u32 = 512;
/// Telegram's sticker frame rate.
pub const TGS_FPS: f32 = 60.0;
/// Telegram's longest sticker, frames at [`TGS_FPS`] (3 s).
pub const TGS_MAX_FRAMES: u64 = 180;
/// Telegram's largest sticker file, bytes (gzipped).
pub const TGS_MAX_BYTES: usize = 64 * 1024;

/// Why a Telegram sticker could not be written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TgsError {
    /// There is nothing to animate.
    #[error("the animation has no legs, so there is no sticker to write")]
    Empty,
    /// Longer than Telegram's 3 s.
    #[error(
        "a Telegram sticker lasts at most 3 s, but this animation lasts {seconds:.2} s \
         ({legs} leg(s) of {leg_seconds:.2} s{pingpong}); shorten it with a smaller -k, \
         a higher --fps, or fewer keyframes",
        pingpong = if *.pingpong { ", there and back" } else { "" }
    )]
    TooLong {
        /// The animation's length, seconds.
        seconds: f64,
        /// Its legs (keyframes minus one).
        legs: usize,
        /// Seconds per leg.
        leg_seconds: f64,
        /// Whether it plays the legs back (ping-pong doubles the length).
        pingpong: bool,
    },
    /// Larger than Telegram's 64 KB once gzipped, even with whole-pixel
    /// coordinates.
    #[error(
        "the sticker is {bytes} bytes gzipped even with its points rounded to whole pixels, \
         over Telegram's 65536 (64 KB); try -s two-tone (fewer paths) or fewer keyframes"
    )]
    TooLarge {
        /// The gzipped size at whole pixels, bytes.
        bytes: usize,
    },
}

/// A number rounded for the document; integers are written without a
/// fraction (`12`, `12.5`, never `12.0` or `-0`).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Num(f64);

impl Num {
    fn at(v: f64, decimals: i32) -> Num {
        let s = 10f64.powi(decimals);
        let r = (v * s).round() / s;
        Num(if r.is_finite() && r != 0.0 { r } else { 0.0 })
    }
}

impl Serialize for Num {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if self.0.fract() == 0.0 && self.0.abs() < 1e15 {
            s.serialize_i64(self.0 as i64)
        } else {
            s.serialize_f64(self.0)
        }
    }
}

type P2 = [Num; 2];

/// A keyframe's easing handle: a number for shapes, one per dimension
/// for other properties, as Bodymovin writes them.
#[derive(Serialize)]
struct Ease {
    x: EaseV,
    y: EaseV,
}

#[derive(Serialize, Clone, Copy)]
#[serde(untagged)]
enum EaseV {
    Shape(u8),
    Dims([u8; 1]),
}

/// The easing handles of a linear keyframe, `(out, in)`.
fn linear(shape: bool) -> (Ease, Ease) {
    let v = |n| {
        if shape {
            EaseV::Shape(n)
        } else {
            EaseV::Dims([n])
        }
    };
    (Ease { x: v(0), y: v(0) }, Ease { x: v(1), y: v(1) })
}

#[derive(Serialize)]
struct Key<A> {
    t: Num,
    s: A,
    #[serde(skip_serializing_if = "Option::is_none")]
    o: Option<Ease>,
    #[serde(skip_serializing_if = "Option::is_none")]
    i: Option<Ease>,
}

#[derive(Serialize)]
#[serde(untagged)]
enum K<S, A> {
    Static(S),
    Keys(Vec<Key<A>>),
}

/// An animatable property: a static value `S`, or keyframes of `A`
/// (scalars are keyed as one-element arrays).
#[derive(Serialize)]
struct Prop<S, A> {
    a: u8,
    k: K<S, A>,
}

type Scalar = Prop<Num, [Num; 1]>;

fn fixed<S, A>(v: S) -> Prop<S, A> {
    Prop {
        a: 0,
        k: K::Static(v),
    }
}

/// Where one copy of a leg sits in time: the leg's start drawing is keyed
/// at `start`, its end drawing at `end` (before it when played back).
#[derive(Clone, Copy, Debug)]
struct Clock {
    start: f64,
    end: f64,
}

/// Two linear keyframes, the start value at `c.start` and the end value at
/// `c.end`, in time order; `shape` for a path's keyframes.
fn tween<S, A>(c: Clock, at_start: A, at_end: A, shape: bool) -> Prop<S, A> {
    let (out, into) = linear(shape);
    let (mut first, mut second) = ((c.start, at_start), (c.end, at_end));
    if c.end < c.start {
        std::mem::swap(&mut first, &mut second);
    }
    Prop {
        a: 1,
        k: K::Keys(vec![
            Key {
                t: Num::at(first.0, 3),
                s: first.1,
                o: Some(out),
                i: Some(into),
            },
            Key {
                t: Num::at(second.0, 3),
                s: second.1,
                o: None,
                i: None,
            },
        ]),
    }
}

/// A scalar that is keyed only when it changes.
fn scalar(c: Clock, a: f64, b: f64, decimals: i32) -> Scalar {
    let (a, b) = (Num::at(a, decimals), Num::at(b, decimals));
    if a == b {
        fixed(a)
    } else {
        tween(c, [a], [b], false)
    }
}

#[derive(Serialize)]
struct Transform {
    a: Prop<P2, P2>,
    p: Prop<P2, P2>,
    s: Prop<P2, P2>,
    r: Scalar,
    o: Scalar,
}

impl Transform {
    fn with_opacity(o: Scalar) -> Transform {
        let zero = [Num(0.0), Num(0.0)];
        Transform {
            a: fixed(zero),
            p: fixed(zero),
            s: fixed([Num(100.0), Num(100.0)]),
            r: fixed(Num(0.0)),
            o,
        }
    }
}

/// A Lottie path: vertices, tangents relative to them, closed or not.
#[derive(Serialize, Clone, PartialEq)]
struct Bezier {
    c: bool,
    v: Vec<P2>,
    i: Vec<P2>,
    o: Vec<P2>,
}

#[derive(Serialize)]
#[serde(tag = "ty")]
enum Shape {
    #[serde(rename = "gr")]
    Group { it: Vec<Shape> },
    #[serde(rename = "sh")]
    Path { ks: Prop<Bezier, [Bezier; 1]> },
    #[serde(rename = "st")]
    Stroke {
        c: Prop<[Num; 3], [Num; 3]>,
        o: Scalar,
        w: Scalar,
        lc: u8,
        lj: u8,
        #[serde(skip_serializing_if = "Option::is_none")]
        ml: Option<u8>,
    },
    #[serde(rename = "fl")]
    Fill {
        c: Prop<[Num; 3], [Num; 3]>,
        o: Scalar,
        r: u8,
    },
    #[serde(rename = "rc")]
    Rect {
        p: Prop<P2, P2>,
        s: Prop<P2, P2>,
        r: Scalar,
    },
    #[serde(rename = "tr")]
    Tr(Transform),
}

#[derive(Serialize)]
struct ShapeLayer {
    ddd: u8,
    ind: usize,
    ty: u8,
    nm: String,
    sr: u8,
    ks: Transform,
    ao: u8,
    shapes: Vec<Shape>,
    ip: Num,
    op: Num,
    st: u8,
    bm: u8,
}

#[derive(Serialize)]
struct Document {
    v: &'static str,
    fr: Num,
    ip: u8,
    op: Num,
    w: u32,
    h: u32,
    nm: &'static str,
    ddd: u8,
    assets: [u8; 0],
    layers: Vec<ShapeLayer>,
    #[serde(skip_serializing_if = "Option::is_none")]
    tgs: Option<u8>,
}

/// Where the drawing goes on the canvas: `p ↦ p · scale + (dx, dy)`,
/// rounded to `1 / steps` of a canvas pixel.
#[derive(Clone, Copy, Debug)]
struct Fit {
    scale: f64,
    dx: f64,
    dy: f64,
    steps: f64,
}

impl Fit {
    const IDENTITY: Fit = Fit {
        scale: 1.0,
        dx: 0.0,
        dy: 0.0,
        steps: 10.0,
    };

    /// The fit for one keyframe of a morphing sub-path: whole canvas
    /// pixels where it encloses nothing (a stroke faded to its centre
    /// line), which is seen only on the way, thin, and with the rounding
    /// scaled down by the interpolation (as the animated SVG does).
    fn at(self, sp: &SubPath) -> Fit {
        if sp.encloses_nothing() {
            Fit {
                steps: self.steps.min(1.0),
                ..self
            }
        } else {
            self
        }
    }

    /// The point in steps of the canvas.
    fn q(&self, p: [f32; 2]) -> [i64; 2] {
        let t = |v: f32, d: f64| {
            let r = ((v as f64 * self.scale + d) * self.steps).round();
            if r.is_finite() {
                r.clamp(-1e12, 1e12) as i64
            } else {
                0
            }
        };
        [t(p[0], self.dx), t(p[1], self.dy)]
    }

    /// A point in steps, in canvas pixels.
    fn px(&self, p: [i64; 2]) -> P2 {
        [Num(p[0] as f64 / self.steps), Num(p[1] as f64 / self.steps)]
    }
}

/// Whether a closed sub-path's last segment ends on its start, so the
/// duplicate vertex can go (Lottie's closing segment takes its place).
fn returns_to_start(sp: &SubPath) -> bool {
    let end = match sp.segs.last() {
        Some(Seg::Line(p) | Seg::Cubic(_, _, p)) => *p,
        None => return false,
    };
    sp.closed
        && sp.segs.len() > 1
        && (end[0] - sp.start[0]).abs() < 1e-4
        && (end[1] - sp.start[1]).abs() < 1e-4
}

/// The sub-path in Lottie's form. A closed sub-path whose last segment
/// ends on its start loses that duplicate vertex when `fold` (which the
/// caller decides for both ends of a morph at once, so they keep one
/// vertex count); otherwise the vertices are the start and every
/// segment's end. Tangents are differences of rounded positions, so every
/// control point is exactly its rounded self.
fn bezier(sp: &SubPath, fold: bool, fit: Fit) -> Bezier {
    let n = sp.segs.len() + 1;
    let mut v = Vec::with_capacity(n);
    let mut ins = vec![[0i64; 2]; n];
    let mut outs = vec![[0i64; 2]; n];
    let mut cur = fit.q(sp.start);
    v.push(cur);
    for (j, seg) in sp.segs.iter().enumerate() {
        let end = match *seg {
            Seg::Line(p) => fit.q(p),
            Seg::Cubic(c1, c2, p) => {
                let (c1, c2, p) = (fit.q(c1), fit.q(c2), fit.q(p));
                outs[j] = [c1[0] - cur[0], c1[1] - cur[1]];
                ins[j + 1] = [c2[0] - p[0], c2[1] - p[1]];
                p
            }
        };
        v.push(end);
        cur = end;
    }
    if fold && n > 2 {
        // The last vertex is the first: its in tangent moves to vertex 0.
        let last = ins.pop().unwrap_or_default();
        outs.pop();
        let dup = v.pop().unwrap_or_default();
        let first = v[0];
        ins[0] = [last[0] + dup[0] - first[0], last[1] + dup[1] - first[1]];
    }
    Bezier {
        c: sp.closed,
        v: v.into_iter().map(|p| fit.px(p)).collect(),
        i: ins.into_iter().map(|p| fit.px(p)).collect(),
        o: outs.into_iter().map(|p| fit.px(p)).collect(),
    }
}

fn color(c: [u8; 3]) -> [Num; 3] {
    c.map(|v| Num::at(v as f64 / 255.0, 3))
}

/// The fill or stroke of an item morphing from `a` to `b` (colour and
/// paint kind from `a`, as the animated SVG has them; width and opacity
/// keyed when they change); the opacity is the item's own, percent.
fn paint(a: &Item, b: &Item, c: Clock, fit: Fit) -> Shape {
    let o = scalar(
        c,
        a.opacity.clamp(0.0, 1.0) as f64 * 100.0,
        b.opacity.clamp(0.0, 1.0) as f64 * 100.0,
        1,
    );
    match (a.paint, b.paint) {
        (Paint::Fill { even_odd }, _) => Shape::Fill {
            c: fixed(color(a.color)),
            o,
            r: if even_odd { 2 } else { 1 },
        },
        (Paint::Stroke { width, cap, join }, other) => {
            let wb = match other {
                Paint::Stroke { width, .. } => width,
                Paint::Fill { .. } => width,
            };
            Shape::Stroke {
                c: fixed(color(a.color)),
                o,
                w: scalar(
                    c,
                    width.max(0.0) as f64 * fit.scale,
                    wb.max(0.0) as f64 * fit.scale,
                    2,
                ),
                lc: match cap {
                    LineCap::Butt => 1,
                    LineCap::Round => 2,
                    LineCap::Square => 3,
                },
                lj: match join {
                    LineJoin::Miter => 1,
                    LineJoin::Round => 2,
                    LineJoin::Bevel => 3,
                },
                ml: (join == LineJoin::Miter).then_some(4),
            }
        }
    }
}

/// A static group of one item drawn with its own paint, its group
/// opacity `o` (percent).
fn still_group(item: &Item, o: Scalar, c: Clock, fit: Fit) -> Shape {
    let mut it: Vec<Shape> = item
        .paths
        .iter()
        .map(|sp| Shape::Path {
            ks: fixed(bezier(sp, returns_to_start(sp), fit)),
        })
        .collect();
    it.push(paint(item, item, c, fit));
    it.push(Shape::Tr(Transform::with_opacity(o)));
    Shape::Group { it }
}

/// The groups of one item pair, in drawing order (bottom first).
fn item_groups(a: &Item, b: &Item, c: Clock, fit: Fit, out: &mut Vec<Shape>) {
    // As in the animated SVG: what moves is keyed, what stays fades.
    let plan = plan(a, b);
    if let Some((a, b)) = &plan.moving {
        out.push(moving_group(a, b, c, fit));
    }
    let ends = [
        (plan.fading_out, [100.0, 0.0]),
        (plan.fading_in, [0.0, 100.0]),
    ];
    for (item, [from, to]) in ends {
        if let Some(item) = item {
            let o = tween(c, [Num(from)], [Num(to)], false);
            out.push(still_group(&item, o, c, fit));
        }
    }
}

/// The group of an item pair of one structure, its paths keyed from `a`'s
/// to `b`'s.
fn moving_group(a: &Item, b: &Item, c: Clock, fit: Fit) -> Shape {
    let mut it: Vec<Shape> = a
        .paths
        .iter()
        .zip(&b.paths)
        .map(|(pa, pb)| {
            let fold = returns_to_start(pa) && returns_to_start(pb);
            let (ba, bb) = (bezier(pa, fold, fit.at(pa)), bezier(pb, fold, fit.at(pb)));
            Shape::Path {
                ks: if ba == bb {
                    fixed(ba)
                } else {
                    tween(c, [ba], [bb], true)
                },
            }
        })
        .collect();
    it.push(paint(a, b, c, fit));
    it.push(Shape::Tr(Transform::with_opacity(fixed(Num(100.0)))));
    Shape::Group { it }
}

/// The shape layers of one copy of one leg, in drawing order (bottom
/// first), shown from `ip` to `op`.
#[allow(clippy::too_many_arguments)]
fn leg_layers(
    parts: &[MorphPart],
    leg: usize,
    copy: usize,
    c: Clock,
    (ip, op): (f64, f64),
    fit: Fit,
    out: &mut Vec<ShapeLayer>,
) {
    for (pi, (start, end, fade)) in parts.iter().enumerate() {
        for (la, lb) in start.layers.iter().zip(&end.layers) {
            let mut shapes = Vec::new();
            for (ia, ib) in merged(&la.items, &lb.items) {
                if ia.paths.is_empty() && ib.paths.is_empty() {
                    continue;
                }
                item_groups(&ia, &ib, c, fit, &mut shapes);
            }
            if shapes.is_empty() {
                continue;
            }
            // Lottie draws the first shape on top.
            shapes.reverse();
            let o = match *fade {
                Some((o0, o1)) => scalar(
                    c,
                    o0.clamp(0.0, 1.0) as f64 * 100.0,
                    o1.clamp(0.0, 1.0) as f64 * 100.0,
                    1,
                ),
                None => fixed(Num(100.0)),
            };
            let back = if copy > 0 { "r" } else { "" };
            out.push(ShapeLayer {
                ddd: 0,
                ind: 0,
                ty: 4,
                nm: format!("l{leg}p{pi}{back}-{}", la.id),
                sr: 1,
                ks: Transform::with_opacity(o),
                ao: 0,
                shapes,
                ip: Num::at(ip, 3),
                op: Num::at(op, 3),
                st: 0,
                bm: 0,
            });
        }
    }
}

/// The paper: a rectangle of the drawing's size under everything.
fn paper_layer(d: &Drawing, fit: Fit, op: f64) -> ShapeLayer {
    let (w, h) = (d.width as f64 * fit.scale, d.height as f64 * fit.scale);
    let shapes = vec![Shape::Group {
        it: vec![
            Shape::Rect {
                p: fixed([Num::at(fit.dx + w / 2.0, 2), Num::at(fit.dy + h / 2.0, 2)]),
                s: fixed([Num::at(w, 2), Num::at(h, 2)]),
                r: fixed(Num(0.0)),
            },
            Shape::Fill {
                c: fixed(color(d.paper)),
                o: fixed(Num(100.0)),
                r: 1,
            },
            Shape::Tr(Transform::with_opacity(fixed(Num(100.0)))),
        ],
    }];
    ShapeLayer {
        ddd: 0,
        ind: 0,
        ty: 4,
        nm: "paper".into(),
        sr: 1,
        ks: Transform::with_opacity(fixed(Num(100.0))),
        ao: 0,
        shapes,
        ip: Num(0.0),
        op: Num::at(op, 3),
        st: 0,
        bm: 0,
    }
}

/// The document; `canvas` a square side to fit the drawing into, with
/// coordinates rounded to `1 / steps` pixel.
fn document(legs: &[Vec<MorphPart>], timing: LottieTiming, canvas: Option<(u32, f64)>) -> Document {
    let first = legs.iter().flatten().next().map(|p| &p.0);
    let (dw, dh) = first.map_or((0, 0), |d| (d.width, d.height));
    let (w, h, fit) = match canvas {
        Some((side, steps)) => {
            let scale = side as f64 / dw.max(dh).max(1) as f64;
            let fit = Fit {
                scale,
                dx: (side as f64 - dw as f64 * scale) / 2.0,
                dy: (side as f64 - dh as f64 * scale) / 2.0,
                steps,
            };
            (side, side, fit)
        }
        None => (dw, dh, Fit::IDENTITY),
    };
    let f = timing.frames_per_leg.max(1) as f64;
    let n = legs.len();
    let total = timing.frames(n) as f64;
    let mut layers = Vec::new();
    if let Some(d) = first {
        layers.push(paper_layer(d, fit, total));
    }
    for (li, parts) in legs.iter().enumerate() {
        let s = li as f64 * f;
        let last = li + 1 == n;
        // Forward: the last leg also shows the last keyframe's own frame.
        let op = if last && timing.repeat != RepeatMode::PingPong {
            total
        } else {
            s + f
        };
        let fwd = Clock {
            start: s,
            end: s + f,
        };
        leg_layers(parts, li, 0, fwd, (s, op), fit, &mut layers);
        if timing.repeat == RepeatMode::PingPong {
            let (ip, op) = (total - s - f, total - s);
            let back = Clock { start: op, end: ip };
            leg_layers(parts, li, 1, back, (ip, op), fit, &mut layers);
        }
    }
    // Lottie lists layers top first.
    layers.reverse();
    for (i, l) in layers.iter_mut().enumerate() {
        l.ind = i + 1;
    }
    Document {
        v: "5.7.0",
        fr: Num::at(timing.fps as f64, 3),
        ip: 0,
        op: Num::at(total, 3),
        w,
        h,
        nm: "linemorph",
        ddd: 0,
        assets: [],
        layers,
        tgs: None,
    }
}

/// The Lottie document of a sequence of legs (A → B, B → C, …), as
/// compact JSON: one shape layer per drawing layer per part per leg, each
/// shown only during its leg, paths keyed at the leg's two ends with linear
/// easing, coordinates in the drawing's pixels to a tenth. The canvas is
/// the first drawing's size. Empty `legs` give a document with no layers.
/// Cost: linear in the path data (the document is a few times the size of
/// the animated SVG before compression).
pub fn lottie_json(legs: &[Vec<MorphPart>], timing: LottieTiming) -> String {
    serde_json::to_string(&document(legs, timing, None)).unwrap_or_default()
}

/// The legs as a Telegram sticker (`.tgs`): the Lottie document on a
/// 512×512 canvas (the drawing scaled to fit and centred, the paper
/// behind the drawing only), at 60 fps, gzipped. `timing` is the
/// animation's own (its frame rate and frames per leg); the legs are
/// resampled to 60 fps with their length kept. Coordinates are rounded
/// to a tenth of a canvas pixel, or, when that is over 64 KB gzipped, to
/// whole canvas pixels (every point within half a pixel of the 512×512
/// canvas; control points too, so an outline a pixel or two wide thickens
/// and thins by up to a pixel); collapsed outlines are at whole pixels
/// either way. Errors: no legs, longer than 3 s, over 64 KB gzipped even
/// at whole pixels. Cost: one or two documents and gzip passes.
pub fn tgs(legs: &[Vec<MorphPart>], timing: LottieTiming) -> Result<Vec<u8>, TgsError> {
    if legs.is_empty() {
        return Err(TgsError::Empty);
    }
    let fps = if timing.fps.is_finite() && timing.fps > 0.0 {
        timing.fps as f64
    } else {
        TGS_FPS as f64
    };
    let leg_seconds = timing.frames_per_leg.max(1) as f64 / fps;
    let per_leg = (leg_seconds * TGS_FPS as f64)
        .round()
        .clamp(1.0, u32::MAX as f64) as u32;
    let at60 = LottieTiming {
        fps: TGS_FPS,
        frames_per_leg: per_leg,
        repeat: timing.repeat,
    };
    if at60.frames(legs.len()) > TGS_MAX_FRAMES {
        return Err(TgsError::TooLong {
            seconds: at60.seconds(legs.len()),
            legs: legs.len(),
            leg_seconds,
            pingpong: timing.repeat == RepeatMode::PingPong,
        });
    }
    let mut bytes = Vec::new();
    for steps in [10.0, 1.0] {
        let mut doc = document(legs, at60, Some((TGS_SIZE, steps)));
        doc.tgs = Some(1);
        let text = serde_json::to_string(&doc).unwrap_or_default();
        bytes = super::svg::gzip(&text);
        if bytes.len() <= TGS_MAX_BYTES {
            return Ok(bytes);
        }
    }
    Err(TgsError::TooLarge { bytes: bytes.len() })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::drawing::{Layer, LineCap, LineJoin};

    fn stroke(points: &[[f32; 2]]) -> Item {
        Item {
            paths: vec![SubPath::from_points(points, false).unwrap()],
            paint: Paint::Stroke {
                width: 2.0,
                cap: LineCap::Round,
                join: LineJoin::Round,
            },
            color: [0, 0, 0],
            opacity: 0.5,
            window: None,
            length: None,
        }
    }

    fn drawing(items: Vec<Item>) -> Drawing {
        Drawing {
            width: 40,
            height: 20,
            paper: [255, 255, 255],
            layers: vec![Layer {
                id: "base".into(),
                items,
            }],
        }
    }

    /// A closed cubic loop (its last segment ends on its start).
    fn ring(x: f32) -> Item {
        let c = |a: [f32; 2], b: [f32; 2], p: [f32; 2]| Seg::Cubic(a, b, p);
        Item {
            paths: vec![SubPath {
                start: [x, 0.0],
                segs: vec![
                    c([x + 2.0, 0.0], [x + 4.0, 2.0], [x + 4.0, 4.0]),
                    c([x + 4.0, 6.0], [x, 6.0], [x, 4.0]),
                    c([x - 1.0, 2.0], [x - 1.0, 0.0], [x, 0.0]),
                ],
                closed: true,
            }],
            paint: Paint::Fill { even_odd: true },
            ..stroke(&[[0.0, 0.0]])
        }
    }

    fn timing(frames_per_leg: u32, repeat: RepeatMode) -> LottieTiming {
        LottieTiming {
            fps: 30.0,
            frames_per_leg,
            repeat,
        }
    }

    /// Every path shape in the document, with the layer it is in.
    fn paths(doc: &serde_json::Value) -> Vec<(&serde_json::Value, &serde_json::Value)> {
        fn walk<'a>(
            layer: &'a serde_json::Value,
            shapes: &'a serde_json::Value,
            out: &mut Vec<(&'a serde_json::Value, &'a serde_json::Value)>,
        ) {
            for s in shapes.as_array().into_iter().flatten() {
                match s["ty"].as_str() {
                    Some("sh") => out.push((layer, &s["ks"])),
                    Some("gr") => walk(layer, &s["it"], out),
                    _ => {}
                }
            }
        }
        let mut out = Vec::new();
        for l in doc["layers"].as_array().unwrap() {
            walk(l, &l["shapes"], &mut out);
        }
        out
    }

    fn parse(s: &str) -> serde_json::Value {
        serde_json::from_str(s).unwrap()
    }

    /// A dot that shrinks to its centre is a still path whose group fades
    /// out, not a path keyed to a collapsed circle; a dot that travels is
    /// keyed.
    #[test]
    fn a_dot_that_shrinks_in_place_fades() {
        let dot = |c: [f32; 2], r: f32| Item {
            paths: vec![SubPath::circle(c, r)],
            paint: Paint::Fill { even_odd: false },
            opacity: 1.0,
            ..stroke(&[[0.0, 0.0]])
        };
        let a = drawing(vec![dot([5.0, 5.0], 0.7), dot([12.0, 5.0], 0.7)]);
        let b = drawing(vec![dot([5.0, 5.0], 0.0), dot([15.0, 6.0], 0.7)]);
        let doc = parse(&lottie_json(
            &[vec![(a, b, None)]],
            timing(30, RepeatMode::Loop),
        ));
        let ps = paths(&doc);
        assert_eq!(ps.len(), 2);
        let keyed = |ks: &serde_json::Value| ks["a"] == 1;
        assert_eq!(ps.iter().filter(|(_, ks)| keyed(ks)).count(), 1);
        let still = ps.iter().find(|(_, ks)| !keyed(ks)).unwrap().1;
        assert_eq!(still["k"]["v"].as_array().unwrap().len(), 4);
        // Its group's opacity runs from 100 to 0.
        let text = serde_json::to_string(&doc).unwrap();
        assert!(
            text.contains(r#""s":[100]"#) && text.contains(r#""s":[0]"#),
            "{text}"
        );
    }

    #[test]
    fn a_path_keeps_its_vertex_count_and_lines_have_no_tangents() {
        let a = drawing(vec![
            stroke(&[[0.0, 1.0], [10.0, 1.0], [20.0, 5.0]]),
            ring(10.0),
        ]);
        let b = drawing(vec![
            stroke(&[[0.0, 9.0], [10.0, 9.0], [20.0, 15.0]]),
            ring(20.0),
        ]);
        let text = lottie_json(&[vec![(a, b, None)]], timing(60, RepeatMode::Loop));
        assert!(!text.contains('\n') && !text.contains(".0,"), "{text}");
        let doc = parse(&text);
        assert_eq!((doc["w"].as_u64(), doc["h"].as_u64()), (Some(40), Some(20)));
        assert_eq!(
            (doc["fr"].as_f64(), doc["ip"].as_f64(), doc["op"].as_f64()),
            (Some(30.0), Some(0.0), Some(61.0))
        );
        let ps = paths(&doc);
        assert_eq!(ps.len(), 2);
        for (_, ks) in &ps {
            assert_eq!(ks["a"], 1);
            let k = ks["k"].as_array().unwrap();
            assert_eq!(k.len(), 2);
            assert_eq!(
                (k[0]["t"].as_f64(), k[1]["t"].as_f64()),
                (Some(0.0), Some(60.0))
            );
            let (s0, s1) = (&k[0]["s"][0], &k[1]["s"][0]);
            let n = s0["v"].as_array().unwrap().len();
            assert_eq!(s1["v"].as_array().unwrap().len(), n);
            for key in ["i", "o"] {
                assert_eq!(s0[key].as_array().unwrap().len(), n);
                assert_eq!(s1[key].as_array().unwrap().len(), n);
            }
        }
        // The polyline: three vertices, no tangents, open.
        let line = &ps
            .iter()
            .find(|(_, ks)| ks["k"][0]["s"][0]["c"] == false)
            .unwrap()
            .1;
        let s = &line["k"][0]["s"][0];
        assert_eq!(s["v"], serde_json::json!([[0, 1], [10, 1], [20, 5]]));
        assert_eq!(s["i"], serde_json::json!([[0, 0], [0, 0], [0, 0]]));
        // The ring: its duplicate closing vertex folded away, the last
        // segment's handles kept (out of vertex 2, into vertex 0).
        let ring = &ps
            .iter()
            .find(|(_, ks)| ks["k"][0]["s"][0]["c"] == true)
            .unwrap()
            .1;
        let s = &ring["k"][0]["s"][0];
        assert_eq!(s["v"], serde_json::json!([[10, 0], [14, 4], [10, 4]]));
        assert_eq!(s["o"][2], serde_json::json!([-1, -2]));
        assert_eq!(s["i"][0], serde_json::json!([-1, 0]));
        assert_eq!(s["o"][0], serde_json::json!([2, 0]));
        // Stroke: width, round cap and join, opacity in percent; fill even-odd.
        assert!(text.contains(r#""ty":"st","c":{"a":0,"k":[0,0,0]},"o":{"a":0,"k":50},"w":{"a":0,"k":2},"lc":2,"lj":2"#), "{text}");
        assert!(
            text.contains(r#""ty":"fl","c":{"a":0,"k":[0,0,0]},"o":{"a":0,"k":50},"r":2"#),
            "{text}"
        );
        // The paper is the bottom layer, white, the drawing's size.
        let layers = doc["layers"].as_array().unwrap();
        let paper = layers.last().unwrap();
        assert_eq!(paper["nm"], "paper");
        assert_eq!(
            paper["shapes"][0]["it"][0]["s"]["k"],
            serde_json::json!([40, 20])
        );
        assert_eq!(
            paper["shapes"][0]["it"][1]["c"]["k"],
            serde_json::json!([1, 1, 1])
        );
    }

    /// A stroke's outline keyed where it fills a quad and where it has
    /// collapsed onto its centre line: the first keyframe keeps tenths of a
    /// pixel, the collapsed one is in whole pixels, with the same vertex
    /// count.
    #[test]
    fn a_collapsed_outline_is_keyed_in_whole_pixels() {
        let quad = |pts: &[[f32; 2]]| Item {
            paths: vec![SubPath::from_points(pts, true).unwrap()],
            paint: Paint::Fill { even_odd: false },
            ..stroke(&[[0.0, 0.0]])
        };
        let a = drawing(vec![quad(&[
            [1.26, 1.0],
            [5.0, 1.0],
            [5.0, 2.36],
            [1.26, 2.36],
        ])]);
        let b = drawing(vec![quad(&[
            [10.26, 4.0],
            [14.71, 4.0],
            [14.71, 4.0],
            [10.26, 4.0],
        ])]);
        let doc = parse(&lottie_json(
            &[vec![(a, b, None)]],
            timing(10, RepeatMode::Loop),
        ));
        let ps = paths(&doc);
        let k = &ps[0].1["k"];
        assert_eq!(
            k[0]["s"][0]["v"],
            serde_json::json!([[1.3, 1], [5, 1], [5, 2.4], [1.3, 2.4]])
        );
        assert_eq!(
            k[1]["s"][0]["v"],
            serde_json::json!([[10, 4], [15, 4], [15, 4], [10, 4]])
        );
    }

    #[test]
    fn legs_show_only_in_their_own_frames_and_ping_pong_plays_them_back() {
        let a = drawing(vec![stroke(&[[0.0, 1.0], [10.0, 1.0]])]);
        let b = drawing(vec![stroke(&[[0.0, 9.0], [10.0, 9.0]])]);
        let legs = vec![
            vec![(a.clone(), b.clone(), None)],
            vec![(b.clone(), a.clone(), None)],
        ];
        let ranges = |doc: &serde_json::Value| -> Vec<(String, f64, f64)> {
            doc["layers"]
                .as_array()
                .unwrap()
                .iter()
                .map(|l| {
                    (
                        l["nm"].as_str().unwrap().to_string(),
                        l["ip"].as_f64().unwrap(),
                        l["op"].as_f64().unwrap(),
                    )
                })
                .collect()
        };
        let doc = parse(&lottie_json(&legs, timing(10, RepeatMode::Once)));
        assert_eq!(doc["op"], 21);
        assert_eq!(
            ranges(&doc),
            [
                ("l1p0-base".into(), 10.0, 21.0),
                ("l0p0-base".into(), 0.0, 10.0),
                ("paper".into(), 0.0, 21.0)
            ]
        );
        // Leg 1 is keyed from its own start.
        let k = &doc["layers"][0]["shapes"][0]["it"][0]["ks"]["k"];
        assert_eq!(
            (k[0]["t"].as_f64(), k[1]["t"].as_f64()),
            (Some(10.0), Some(20.0))
        );
        assert_eq!(k[0]["s"][0]["v"][0], serde_json::json!([0, 9]));

        let doc = parse(&lottie_json(&legs, timing(10, RepeatMode::PingPong)));
        assert_eq!(doc["op"], 40);
        let mut r = ranges(&doc);
        r.sort_by(|x, y| x.1.total_cmp(&y.1));
        assert_eq!(
            r,
            [
                ("l0p0-base".into(), 0.0, 10.0),
                ("paper".into(), 0.0, 40.0),
                ("l1p0-base".into(), 10.0, 20.0),
                ("l1p0r-base".into(), 20.0, 30.0),
                ("l0p0r-base".into(), 30.0, 40.0)
            ]
        );
        // Played back: leg 0's copy has the end drawing at 30, the start at 40.
        let back = doc["layers"]
            .as_array()
            .unwrap()
            .iter()
            .find(|l| l["nm"] == "l0p0r-base")
            .unwrap();
        let k = &back["shapes"][0]["it"][0]["ks"]["k"];
        assert_eq!(
            (k[0]["t"].as_f64(), k[1]["t"].as_f64()),
            (Some(30.0), Some(40.0))
        );
        assert_eq!(k[0]["s"][0]["v"][0], serde_json::json!([0, 9]));
        assert_eq!(k[1]["s"][0]["v"][0], serde_json::json!([0, 1]));
    }

    #[test]
    fn different_structures_cross_fade_and_part_fades_key_the_layer() {
        let a = drawing(vec![stroke(&[[0.0, 1.0], [10.0, 1.0]])]);
        let b = drawing(vec![stroke(&[[0.0, 9.0], [5.0, 9.0], [10.0, 9.0]])]);
        let text = lottie_json(
            &[vec![(a, b, Some((1.0, 0.25)))]],
            timing(60, RepeatMode::Loop),
        );
        let doc = parse(&text);
        let layer = &doc["layers"][0];
        assert_eq!(layer["ks"]["o"]["k"][0]["s"], serde_json::json!([100]));
        assert_eq!(layer["ks"]["o"]["k"][1]["s"], serde_json::json!([25]));
        let groups = layer["shapes"].as_array().unwrap();
        assert_eq!(groups.len(), 2);
        // Top first: B fading in over A fading out; both paths static.
        let fade = |g: &serde_json::Value| {
            let it = g["it"].as_array().unwrap();
            assert_eq!(it[0]["ks"]["a"], 0);
            let o = &it.last().unwrap()["o"]["k"];
            (
                o[0]["s"][0].as_f64().unwrap(),
                o[1]["s"][0].as_f64().unwrap(),
            )
        };
        assert_eq!(fade(&groups[0]), (0.0, 100.0));
        assert_eq!(fade(&groups[1]), (100.0, 0.0));
        assert_eq!(
            groups[0]["it"][0]["ks"]["k"]["v"].as_array().unwrap().len(),
            3
        );
    }

    #[test]
    fn stickers_are_512_square_at_60_fps_and_refuse_what_telegram_would() {
        let a = drawing(vec![stroke(&[[0.0, 1.0], [40.0, 1.0]])]);
        let b = drawing(vec![stroke(&[[0.0, 19.0], [40.0, 19.0]])]);
        let legs = vec![vec![(a.clone(), b.clone(), None)]];
        let gz = tgs(&legs, timing(60, RepeatMode::Loop)).unwrap();
        let mut text = String::new();
        std::io::Read::read_to_string(&mut flate2::read::GzDecoder::new(&gz[..]), &mut text)
            .unwrap();
        let doc = parse(&text);
        assert_eq!(
            (doc["w"].as_u64(), doc["h"].as_u64(), doc["fr"].as_f64()),
            (Some(512), Some(512), Some(60.0))
        );
        assert_eq!(doc["op"], 121);
        assert_eq!(doc["tgs"], 1);
        // 40×20 scaled by 12.8 and centred: y from 128 to 384.
        let k = &paths(&doc)[0].1["k"];
        assert_eq!(
            k[0]["s"][0]["v"],
            serde_json::json!([[0, 140.8], [512, 140.8]])
        );
        assert_eq!(k[1]["t"], 120);
        // Two legs of 2 s: too long, with what to do.
        let two = vec![legs[0].clone(), vec![(b, a, None)]];
        let e = tgs(&two, timing(60, RepeatMode::Loop)).unwrap_err();
        assert!(matches!(e, TgsError::TooLong { legs: 2, .. }));
        let msg = e.to_string();
        assert!(
            msg.contains("4.02 s") && msg.contains("-k") && msg.contains("--fps"),
            "{msg}"
        );
        assert!(tgs(&two, timing(40, RepeatMode::Loop)).is_ok());
        assert_eq!(tgs(&[], timing(1, RepeatMode::Loop)), Err(TgsError::Empty));
        let big = TgsError::TooLarge { bytes: 80_000 }.to_string();
        assert!(
            big.contains("80000 bytes") && big.contains("65536") && big.contains("two-tone"),
            "{big}"
        );
    }

    /// Strokes too many for 64 KB at tenths of a pixel, few enough at
    /// whole pixels: the sticker is written at whole pixels.
    #[test]
    fn a_sticker_too_big_at_tenths_is_written_at_whole_pixels() {
        let mut seed = 7u32;
        let mut next = move || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (seed >> 8) as f32 / (1u32 << 24) as f32
        };
        let mut strokes = |n: usize| -> Drawing {
            drawing(
                (0..n)
                    .map(|_| {
                        let pts: Vec<[f32; 2]> =
                            (0..4).map(|_| [40.0 * next(), 20.0 * next()]).collect();
                        stroke(&pts)
                    })
                    .collect(),
            )
        };
        let (a, b) = (strokes(1400), strokes(1400));
        let legs = vec![vec![(a, b, None)]];
        let at = |steps: f64| {
            let mut doc = document(&legs, timing(60, RepeatMode::Loop), Some((TGS_SIZE, steps)));
            doc.tgs = Some(1);
            super::super::svg::gzip(&serde_json::to_string(&doc).unwrap()).len()
        };
        assert!(at(10.0) > TGS_MAX_BYTES && at(1.0) <= TGS_MAX_BYTES);
        let gz = tgs(&legs, timing(60, RepeatMode::Loop)).unwrap();
        assert!(gz.len() <= TGS_MAX_BYTES);
        let mut text = String::new();
        std::io::Read::read_to_string(&mut flate2::read::GzDecoder::new(&gz[..]), &mut text)
            .unwrap();
        let doc = parse(&text);
        for (_, ks) in paths(&doc) {
            for key in ks["k"].as_array().unwrap() {
                for p in key["s"][0]["v"].as_array().unwrap() {
                    assert!(p.as_array().unwrap().iter().all(|c| c.is_i64()), "{p}");
                }
            }
        }
    }

    #[test]
    fn odd_input_gives_a_document_not_a_panic() {
        let empty = lottie_json(&[], timing(0, RepeatMode::PingPong));
        assert!(parse(&empty)["layers"].as_array().unwrap().is_empty());
        let mut weird = stroke(&[[f32::NAN, 1.0], [f32::INFINITY, -0.0]]);
        weird.opacity = f32::NAN;
        let d = drawing(vec![
            weird,
            Item {
                paths: vec![],
                ..stroke(&[[0.0, 0.0]])
            },
        ]);
        let t = LottieTiming {
            fps: f32::NAN,
            frames_per_leg: 0,
            repeat: RepeatMode::Once,
        };
        parse(&lottie_json(&[vec![(d.clone(), d.clone(), None)]], t));
        assert!(tgs(&[vec![(d.clone(), d, None)]], t).is_ok());
    }
}
