//! The animated SVG: each path of the first drawing morphs into the
//! matching path of the last with SMIL `<animate attributeName="d">`, so it
//! plays in a browser with no script. Paths whose structure differs between
//! the ends (hatch lines, which are recomputed for every shape) cross-fade
//! instead.

use svg::node::element::{Animate, Group, Rectangle};
use svg::Document;

use super::drawing::{
    hex, path_data_coarse, push_num, same_structure, Drawing, Item, LineCap, LineJoin, Paint,
    SubPath,
};
use super::svg::item_path;
use crate::lines::bezier::Point;

/// How the animation repeats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RepeatMode {
    /// A → B once, then B stays.
    Once,
    /// A → B, again and again.
    Loop,
    /// A → B → A, again and again.
    PingPong,
}

impl RepeatMode {
    /// Its name: `once`, `loop` or `pingpong`.
    pub fn name(self) -> &'static str {
        match self {
            RepeatMode::Once => "once",
            RepeatMode::Loop => "loop",
            RepeatMode::PingPong => "pingpong",
        }
    }

    /// Parses `once`, `loop` or `pingpong`.
    pub fn from_name(s: &str) -> Option<Self> {
        match s.to_ascii_lowercase().as_str() {
            "once" => Some(RepeatMode::Once),
            "loop" => Some(RepeatMode::Loop),
            "pingpong" | "ping-pong" => Some(RepeatMode::PingPong),
            _ => None,
        }
    }
}

/// Timing of the animation: the A → B leg lasts `k / fps` seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// Seconds from A to B.
    pub seconds: f32,
    /// Repeat mode.
    pub repeat: RepeatMode,
}

fn secs(v: f32) -> String {
    let mut s = String::new();
    push_num(&mut s, v);
    s.push('s');
    s
}

/// Where an animation element sits in the sequence: leg `leg` of `legs`,
/// each lasting `t.seconds`.
#[derive(Clone, Copy, Debug)]
struct Clock {
    t: Timing,
    leg: usize,
    legs: usize,
}

impl Clock {
    /// The whole cycle, seconds: all legs, twice for ping-pong.
    fn cycle(&self) -> f32 {
        let forward = self.t.seconds * self.legs as f32;
        match self.t.repeat {
            RepeatMode::PingPong => 2.0 * forward,
            _ => forward,
        }
    }

    /// The times (fractions of the cycle) at which this leg is at its start
    /// (`false`) or its end (`true`), from 0 to 1: it waits at its start,
    /// runs, waits at its end (and for ping-pong runs back).
    fn track(&self) -> Vec<(f64, bool)> {
        let (i, n) = (self.leg as f64, self.legs as f64);
        let mut pts = match self.t.repeat {
            RepeatMode::PingPong => vec![
                (0.0, false),
                (i / (2.0 * n), false),
                ((i + 1.0) / (2.0 * n), true),
                ((2.0 * n - i - 1.0) / (2.0 * n), true),
                ((2.0 * n - i) / (2.0 * n), false),
                (1.0, false),
            ],
            _ => vec![
                (0.0, false),
                (i / n, false),
                ((i + 1.0) / n, true),
                (1.0, true),
            ],
        };
        pts.dedup_by(|b, a| (a.0 - b.0).abs() < 1e-9);
        pts
    }

    /// The intervals (fractions of the cycle) in which this leg is shown.
    fn shown(&self) -> Vec<(f64, f64)> {
        let (i, n) = (self.leg as f64, self.legs as f64);
        let mut v = match self.t.repeat {
            RepeatMode::PingPong => vec![
                (i / (2.0 * n), (i + 1.0) / (2.0 * n)),
                ((2.0 * n - i - 1.0) / (2.0 * n), (2.0 * n - i) / (2.0 * n)),
            ],
            _ => vec![(i / n, (i + 1.0) / n)],
        };
        if v.len() == 2 && (v[0].1 - v[1].0).abs() < 1e-9 {
            v = vec![(v[0].0, v[1].1)];
        }
        v
    }

    /// Played once, an animation holds its last value (`fill="freeze"`);
    /// repeated without end, it has no last value to hold.
    fn finish(&self, a: Animate) -> Animate {
        match self.t.repeat {
            RepeatMode::Once => a.set("fill", "freeze"),
            _ => a.set("repeatCount", "indefinite"),
        }
    }
}

fn key_time(v: f64) -> String {
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() {
        "0".into()
    } else {
        s.to_string()
    }
}

/// An `<animate>` of one attribute from its value on the element, `from`,
/// to `to` (and back, for ping-pong). For a single leg, once and loop are
/// SMIL "to" animations, which start from the element's own value, so the
/// start is not written a second time (a third of an animated path's
/// bytes); ping-pong needs `values="from;to;from"`. In a sequence of legs,
/// every animation runs on the whole cycle and holds its ends outside its
/// own leg (`keyTimes`), so all legs keep one clock.
fn animate(attr: &str, from: &str, to: &str, c: Clock) -> Animate {
    let a = Animate::new().set("attributeName", attr);
    if c.legs > 1 {
        let track = c.track();
        let values: Vec<&str> = track
            .iter()
            .map(|&(_, end)| if end { to } else { from })
            .collect();
        let times: Vec<String> = track.iter().map(|&(t, _)| key_time(t)).collect();
        return c.finish(
            a.set("values", values.join(";"))
                .set("keyTimes", times.join(";"))
                .set("dur", secs(c.cycle())),
        );
    }
    let a = match c.t.repeat {
        RepeatMode::PingPong => a
            .set("values", format!("{from};{to};{from}"))
            .set("dur", secs(2.0 * c.t.seconds)),
        _ => a.set("to", to).set("dur", secs(c.t.seconds)),
    };
    c.finish(a)
}

/// The discrete `visibility` animation that shows a leg's group only in its
/// own part of the cycle.
fn visibility(c: Clock) -> Animate {
    let mut pts: Vec<(f64, &str)> = vec![(0.0, "hidden")];
    for (a, b) in c.shown() {
        pts.push((a, "visible"));
        if b < 1.0 - 1e-9 {
            pts.push((b, "hidden"));
        }
    }
    // A switch at time 0 replaces the initial value.
    while pts.len() > 1 && pts[1].0 < 1e-9 {
        pts.remove(0);
    }
    let values: Vec<&str> = pts.iter().map(|p| p.1).collect();
    let times: Vec<String> = pts.iter().map(|p| key_time(p.0)).collect();
    c.finish(
        Animate::new()
            .set("attributeName", "visibility")
            .set("calcMode", "discrete")
            .set("values", values.join(";"))
            .set("keyTimes", times.join(";"))
            .set("dur", secs(c.cycle())),
    )
}

fn opacity_str(v: f32) -> String {
    let mut s = String::new();
    push_num(&mut s, v.clamp(0.0, 1.0));
    s
}

/// The item's paths animated from `a` to `b`, as [`plan`] has them.
fn morph_item(a: &Item, b: &Item, t: Clock, mut g: Group) -> Group {
    let plan = plan(a, b);
    if let Some((a, b)) = plan.moving {
        let (da, db) = rayon::join(|| keyframe_data(&a.paths), || keyframe_data(&b.paths));
        // The base `d` (what a static renderer shows, and where a `to`
        // animation starts) is the first keyframe's data too: its
        // collapsed sub-paths in whole pixels draw nothing either way.
        let p = item_path(&a).set("d", da.clone());
        g = if da == db {
            g.add(p)
        } else {
            g.add(p.add(animate("d", &da, &db, t)))
        };
    }
    cross_fade(plan.fading_out.as_ref(), plan.fading_in.as_ref(), t, g)
}

/// `a` fading out and `b` fading in, each staying where it is.
fn cross_fade(a: Option<&Item>, b: Option<&Item>, t: Clock, mut g: Group) -> Group {
    if let Some(a) = a {
        for p in still_paths(a) {
            g = g.add(p.add(animate("opacity", &opacity_str(a.opacity), "0", t)));
        }
    }
    if let Some(b) = b {
        for p in still_paths(b) {
            g = g.add(p.set("opacity", "0").add(animate(
                "opacity",
                "0",
                &opacity_str(b.opacity),
                t,
            )));
        }
    }
    g
}

/// The paths that draw an item which does not move: a fill's circles of
/// one radius as a stroke of that width through zero-length sub-paths
/// with round caps (which SVG draws as discs: `m12.3 4.5 0 0`, a fifth of
/// a circle's four cubics) when that is shorter, and the rest as they are.
/// A circle here is what [`SubPath::circle`] makes: the styled dots.
fn still_paths(item: &Item) -> Vec<svg::node::element::Path> {
    if !matches!(item.paint, Paint::Fill { .. }) {
        return vec![item_path(item)];
    }
    let mut rest = Item {
        paths: Vec::new(),
        ..item.clone()
    };
    // Circles by radius in hundredths of a pixel (the width is written
    // so), in order of first appearance.
    let mut by_radius: Vec<(i64, Vec<SubPath>)> = Vec::new();
    for sp in &item.paths {
        match sp.as_circle() {
            Some((c, r)) => {
                let key = (r as f64 * 100.0).round() as i64;
                let dot = SubPath::from_points(&[c, c], false).expect("two points");
                match by_radius.iter_mut().find(|(k, _)| *k == key) {
                    Some((_, v)) => v.push(dot),
                    None => by_radius.push((key, vec![dot])),
                }
            }
            None => rest.paths.push(sp.clone()),
        }
    }
    let mut out = Vec::new();
    for (key, dots) in by_radius {
        let discs = Item {
            paths: dots,
            paint: Paint::Stroke {
                width: key as f32 / 50.0,
                cap: LineCap::Round,
                join: LineJoin::Round,
            },
            ..item.clone()
        };
        let as_fill = Item {
            paths: discs
                .paths
                .iter()
                .map(|d| SubPath::circle(d.start, key as f32 / 100.0))
                .collect(),
            ..item.clone()
        };
        let (p, q) = (item_path(&discs), item_path(&as_fill));
        out.push(if p.to_string().len() < q.to_string().len() {
            p
        } else {
            q
        });
    }
    if !rest.paths.is_empty() {
        out.push(item_path(&rest));
    }
    out
}

/// A filled sub-path at most this many pixels across that grows from a
/// point inside it (or shrinks to one) is written as a fade.
const FADE_SIZE: f32 = 4.0;

/// How an item pair is animated: the sub-paths that move, and those that
/// fade where they are.
pub(crate) struct Plan {
    /// The sub-paths that move, at both ends (none when the pair's
    /// structures differ, or nothing moves).
    pub moving: Option<(Item, Item)>,
    /// What of `a` fades out where it is, as `a` draws it.
    pub fading_out: Option<Item>,
    /// What of `b` fades in where it is, as `b` draws it.
    pub fading_in: Option<Item>,
}

/// How `a` becomes `b`. Paths of one structure ([`same_structure`])
/// interpolate, but for the small filled shapes that only shrink to a point
/// inside them or grow from one (a dot where a torn line fades, a freckle
/// that one portrait has and the other lacks): interpolated, such a shape
/// is scaled about that point, and a fade of a shape a few pixels wide
/// looks the same and needs no second keyframe, which for a collapsed dot
/// is four cubics of zeros. Fills only: a stroked point still draws its
/// caps. Paths of different structures cross-fade whole.
pub(crate) fn plan(a: &Item, b: &Item) -> Plan {
    let some = |i: Item| (!i.paths.is_empty()).then_some(i);
    if !same_structure(&a.paths, &b.paths) {
        return Plan {
            moving: None,
            fading_out: some(a.clone()),
            fading_in: some(b.clone()),
        };
    }
    let fill = matches!(a.paint, Paint::Fill { .. }) && matches!(b.paint, Paint::Fill { .. });
    let empty = |i: &Item| Item {
        paths: Vec::new(),
        ..i.clone()
    };
    let (mut ma, mut mb, mut out, mut inn) = (empty(a), empty(b), empty(a), empty(b));
    for (x, y) in a.paths.iter().zip(&b.paths) {
        if fill && shrinks_to(x, y) {
            out.paths.push(x.clone());
        } else if fill && shrinks_to(y, x) {
            inn.paths.push(y.clone());
        } else {
            ma.paths.push(x.clone());
            mb.paths.push(y.clone());
        }
    }
    Plan {
        moving: (!ma.paths.is_empty()).then_some((ma, mb)),
        fading_out: some(out),
        fading_in: some(inn),
    }
}

/// Whether `shape`, a closed sub-path at most [`FADE_SIZE`] across, turns
/// into `point`: every point of it at one place inside `shape`'s bounds.
fn shrinks_to(shape: &SubPath, point: &SubPath) -> bool {
    let c = point.start;
    let same = |p: Point| (p[0] - c[0]).abs() < 1e-3 && (p[1] - c[1]).abs() < 1e-3;
    if !shape.closed || shape.encloses_nothing() || !point.points().all(same) {
        return false;
    }
    let (mut lo, mut hi) = (shape.start, shape.start);
    for p in shape.points() {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (0..2).all(|k| hi[k] - lo[k] <= FADE_SIZE && lo[k] <= c[k] && c[k] <= hi[k])
}

/// The path data of one keyframe of a morphing path: tenths of a pixel,
/// but whole pixels for the sub-paths that enclose nothing there (a line
/// that has faded to its centre line, or has not yet grown from it). Such
/// a line is seen only on the way, where its width is what the other
/// end's weight gives it and the rounding is scaled down by the same
/// interpolation, so at half way a line half as wide is off by at most a
/// quarter of a pixel. About a third fewer characters for those sub-paths.
fn keyframe_data(paths: &[SubPath]) -> String {
    path_data_coarse(paths, 1, |i| paths[i].encloses_nothing())
}

/// How an item may share one `<path>` with its neighbours, if it may: as
/// an opaque stroke (stroking sub-paths of one path paints what stroking
/// them as separate paths does when nothing is translucent, but for the
/// anti-aliased edge where two strokes cross, now drawn once); or as an
/// opaque non-zero fill whose closed sub-paths all wind one way at both
/// ends (stroke outlines, dots; see [`same_way`]). Other fills are left
/// alone, since the windings of overlapping sub-paths of one path can
/// cancel.
fn merge_key(a: &Item, b: &Item) -> Option<(Paint, [u8; 3], i8)> {
    if a.opacity < 1.0 || b.opacity < 1.0 || !same_structure(&a.paths, &b.paths) {
        return None;
    }
    if a.paint != b.paint || a.color != b.color {
        return None;
    }
    let winding = match a.paint {
        Paint::Stroke { .. } => 0,
        Paint::Fill { even_odd: false } => same_way(&a.paths, &b.paths)?,
        Paint::Fill { even_odd: true } => return None,
    };
    Some((a.paint, a.color, winding))
}

/// `1` or `-1` when every closed sub-path of both ends encloses its area
/// turning that way (by the sign of its area) or encloses none (a stroke's
/// outline collapsed to its centre line, where it appears or vanishes):
/// overlapping outlines of one path then add their windings and never
/// cancel, so a non-zero fill of them all paints their union. The outlines
/// of strokes are all drawn one way round, whichever way the stroke runs.
/// An in-between blends two outlines wound alike; it could turn over only
/// where a stroke turns half round on its way, which a morph to the
/// nearest counterpart does not do.
fn same_way(a: &[SubPath], b: &[SubPath]) -> Option<i8> {
    let mut sign = 0i8;
    for sp in a.iter().chain(b) {
        if !sp.closed {
            return None;
        }
        // No ink to cancel.
        if sp.encloses_nothing() {
            continue;
        }
        let s = if sp.signed_area() > 0.0 { 1 } else { -1 };
        if sign != 0 && s != sign {
            return None;
        }
        sign = s;
    }
    (sign != 0).then_some(sign)
}

/// The item pairs of a layer with each run of consecutive mergeable items
/// of the same paint and colour joined into one item of many sub-paths, so
/// that a run of strokes is one `<path>` and one `<animate>`, not one per
/// stroke. Order is kept, so the picture is the same.
pub(crate) fn merged(a: &[Item], b: &[Item]) -> Vec<(Item, Item)> {
    let mut out: Vec<(Item, Item)> = Vec::new();
    // The key of the run the last output item is, if it can grow.
    let mut run = None;
    for (x, y) in a.iter().zip(b) {
        let key = merge_key(x, y);
        if let (Some(k), Some((px, py))) = (key, out.last_mut()) {
            if run == Some(k) {
                px.paths.extend(x.paths.iter().cloned());
                py.paths.extend(y.paths.iter().cloned());
                // A merged path belongs to no single stroke.
                px.window = None;
                px.length = None;
                continue;
            }
        }
        out.push((x.clone(), y.clone()));
        run = key;
    }
    out
}

/// One part of an animated SVG: the drawings at its two ends and an
/// optional group opacity animation `(from, to)`.
pub type MorphPart = (Drawing, Drawing, Option<(f32, f32)>);

/// The animated SVG of a sequence of legs (A → B, B → C, …), each one or
/// more parts, each part a pair of drawings of identical layer and item
/// structure (the two ends of a stroke-mode morph, styled) and an optional
/// group opacity animation `(from, to)` for cross-fades. Parts are drawn in
/// order, each in its own group; with several legs each leg is a group
/// shown only during its own time, and a static renderer shows the first
/// leg's start. Each leg lasts `t.seconds`. Cost: linear in the path data.
pub fn animated_svg(legs: &[Vec<MorphPart>], t: Timing) -> String {
    let Some((first, _, _)) = legs.iter().flatten().next() else {
        return Document::new().to_string();
    };
    let (w, h) = (first.width, first.height);
    let mut doc = Document::new()
        .set("viewBox", format!("0 0 {w} {h}"))
        .set("width", w)
        .set("height", h)
        .add(
            Rectangle::new()
                .set("width", w)
                .set("height", h)
                .set("fill", hex(first.paper)),
        );
    let n = legs.len();
    for (li, parts) in legs.iter().enumerate() {
        let clock = Clock {
            t,
            leg: li,
            legs: n,
        };
        let mut leg_group = Group::new();
        if n > 1 {
            leg_group = leg_group.set("id", format!("leg{li}"));
            if li > 0 {
                leg_group = leg_group.set("visibility", "hidden");
            }
            leg_group = leg_group.add(visibility(clock));
        }
        let prefixed = parts.len() > 1 || n > 1;
        for (i, (start, end, fade)) in parts.iter().enumerate() {
            let mut part = Group::new();
            if let Some((o0, o1)) = *fade {
                part = part.set("opacity", opacity_str(o0)).add(animate(
                    "opacity",
                    &opacity_str(o0),
                    &opacity_str(o1),
                    clock,
                ));
            }
            for (la, lb) in start.layers.iter().zip(&end.layers) {
                if la.items.is_empty() && lb.items.is_empty() {
                    continue;
                }
                // Ids stay unique when parts and legs each have their layers.
                let id = match (n > 1, prefixed) {
                    (true, _) => format!("l{li}p{i}-{}", la.id),
                    (false, true) => format!("p{i}-{}", la.id),
                    _ => la.id.clone(),
                };
                let mut g = Group::new().set("id", id);
                for (ia, ib) in merged(&la.items, &lb.items) {
                    if ia.paths.is_empty() && ib.paths.is_empty() {
                        continue;
                    }
                    g = morph_item(&ia, &ib, clock, g);
                }
                part = part.add(g);
            }
            // A single leg needs no group of its own.
            if n > 1 {
                leg_group = leg_group.add(part);
            } else {
                doc = doc.add(part);
            }
        }
        if n > 1 {
            doc = doc.add(leg_group);
        }
    }
    doc.to_string()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::drawing::path_data;
    use usvg::roxmltree;

    fn stroke(y: f32, opacity: f32) -> Item {
        Item {
            paths: vec![SubPath::from_points(&[[0.0, y], [10.0, y]], false).unwrap()],
            paint: Paint::Stroke {
                width: 1.0,
                cap: LineCap::Round,
                join: LineJoin::Round,
            },
            color: [0, 0, 0],
            opacity,
            window: None,
            length: Some(10.0),
        }
    }

    fn fill(points: &[[f32; 2]]) -> Item {
        Item {
            paths: vec![SubPath::from_points(points, true).unwrap()],
            paint: Paint::Fill { even_odd: false },
            ..stroke(0.0, 1.0)
        }
    }

    /// A keyframe writes a sub-path that encloses ink in tenths of a pixel
    /// and one collapsed to a line (a faded stroke's outline) in whole
    /// pixels, with the same command list as the other end's.
    #[test]
    fn a_collapsed_outline_is_written_in_whole_pixels() {
        let quad = |pts: [[f32; 2]; 4]| SubPath::from_points(&pts, true).unwrap();
        let inked = quad([[1.23, 1.0], [5.0, 1.0], [5.0, 2.34], [1.23, 2.34]]);
        // There and back along one line: no area.
        let collapsed = quad([[10.26, 4.0], [14.71, 4.0], [14.71, 4.0], [10.26, 4.0]]);
        let d = keyframe_data(&[inked.clone(), collapsed.clone()]);
        assert_eq!(d, "m1.2 1 3.8 0 0 1.3-3.8 0zm8.8 3 5 0 0 0-5 0z");
        // Alone, the inked one reads as `path_data` writes it.
        assert_eq!(
            keyframe_data(std::slice::from_ref(&inked)),
            path_data_coarse(&[inked], 1, |_| false)
        );
        let fine = path_data_coarse(std::slice::from_ref(&collapsed), 1, |_| false);
        let commands = |d: &str| {
            d.chars()
                .filter(|c| c.is_ascii_alphabetic())
                .collect::<String>()
        };
        assert_eq!(commands(&keyframe_data(&[collapsed])), commands(&fine));
    }

    fn dot(c: [f32; 2], r: f32) -> Item {
        Item {
            paths: vec![SubPath::circle(c, r)],
            paint: Paint::Fill { even_odd: false },
            ..stroke(0.0, 1.0)
        }
    }

    fn one_layer(items: Vec<Item>) -> Drawing {
        Drawing {
            width: 40,
            height: 20,
            paper: [255, 255, 255],
            layers: vec![crate::render::drawing::Layer {
                id: "base".into(),
                items,
            }],
        }
    }

    /// A dot that shrinks to its centre (or grows from it) is not
    /// interpolated but fades where it is, drawn as a round cap; a dot
    /// that travels, a dot that shrinks to a point outside it, and a large
    /// shape keep their `d` animation.
    #[test]
    fn dots_that_grow_or_shrink_in_place_fade() {
        let big = |r| Item {
            paths: vec![SubPath::circle([20.0, 10.0], r)],
            ..dot([0.0, 0.0], 1.0)
        };
        let a = one_layer(vec![
            dot([3.0, 4.0], 0.7),
            dot([5.0, 4.0], 0.7),
            dot([9.0, 9.0], 0.0),
            dot([12.0, 3.0], 0.7),
            dot([15.0, 3.0], 0.7),
            big(6.0),
        ]);
        let b = one_layer(vec![
            dot([3.0, 4.0], 0.0),
            dot([5.0, 4.0], 0.0),
            dot([9.0, 9.0], 0.7),
            dot([13.0, 3.0], 0.7), // travels
            dot([18.0, 3.0], 0.0), // vanishes away from itself
            big(0.0),
        ]);
        let svg = animated_svg(
            &[vec![(a, b, None)]],
            Timing {
                seconds: 1.0,
                repeat: RepeatMode::Loop,
            },
        );
        let doc = roxmltree::Document::parse(&svg).unwrap();
        let paths: Vec<_> = doc
            .descendants()
            .filter(|e| e.has_tag_name("path"))
            .collect();
        let animated = |p: &roxmltree::Node<'_, '_>, attr: &str| {
            p.children()
                .any(|c| c.attribute("attributeName") == Some(attr))
        };
        let moving: Vec<_> = paths.iter().filter(|p| animated(p, "d")).collect();
        assert_eq!(moving.len(), 1, "{svg}");
        assert_eq!(moving[0].attribute("d").unwrap().matches('m').count(), 3);
        let fades: Vec<_> = paths.iter().filter(|p| animated(p, "opacity")).collect();
        assert_eq!(fades.len(), 2, "{svg}");
        // The two vanishing dots, as discs of their width.
        assert_eq!(fades[0].attribute("d"), Some("m3 4 0 0m2 0 0 0"));
        assert_eq!(fades[0].attribute("stroke-width"), Some("1.4"));
        assert_eq!(fades[0].attribute("stroke-linecap"), Some("round"));
        assert_eq!(fades[0].attribute("opacity"), None);
        // A lone dot is shorter as its circle.
        assert_eq!(fades[1].attribute("opacity"), Some("0"));
        assert_eq!(fades[1].attribute("fill"), Some("#000"));
        assert_eq!(
            fades[1].attribute("d").map(str::to_string),
            Some(path_data(&[SubPath::circle([9.0, 9.0], 0.7)]))
        );
    }

    /// Only what `SubPath::circle` made reads as a circle.
    #[test]
    fn circles_are_told_from_other_shapes() {
        let c = SubPath::circle([3.5, -2.0], 0.7);
        let (at, r) = c.as_circle().unwrap();
        assert!((at[0] - 3.5).abs() < 1e-6 && (at[1] + 2.0).abs() < 1e-6);
        assert!((r - 0.7).abs() < 1e-6);
        assert_eq!(SubPath::circle([1.0, 1.0], 0.0).as_circle(), None);
        let mut squashed = c.clone();
        if let Some(crate::render::drawing::Seg::Cubic(_, _, p)) = squashed.segs.get_mut(0) {
            p[1] += 0.1;
        }
        assert_eq!(squashed.as_circle(), None);
        let mut open = c.clone();
        open.closed = false;
        assert_eq!(open.as_circle(), None);
        let square = SubPath::from_points(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]], true);
        assert_eq!(square.unwrap().as_circle(), None);
    }

    /// The round caps of zero-length sub-paths paint the discs that the
    /// circles do, as resvg renders them.
    #[test]
    fn round_dots_render_as_their_circles() {
        let render = |p: svg::node::element::Path| {
            let svg = Document::new()
                .set("width", 24)
                .set("height", 12)
                .add(p)
                .to_string();
            let tree = usvg::Tree::from_str(&svg, &usvg::Options::default()).unwrap();
            let mut pixmap = tiny_skia::Pixmap::new(24, 12).unwrap();
            resvg::render(
                &tree,
                tiny_skia::Transform::identity(),
                &mut pixmap.as_mut(),
            );
            pixmap
                .pixels()
                .iter()
                .map(|p| p.alpha() as f32 / 255.0)
                .collect::<Vec<_>>()
        };
        let centres = [[4.3, 4.0], [11.0, 6.5], [18.2, 7.1], [19.0, 7.6]];
        let circles = Item {
            paths: centres.iter().map(|&c| SubPath::circle(c, 1.5)).collect(),
            ..dot([0.0, 0.0], 1.0)
        };
        let still = still_paths(&circles);
        assert_eq!(still.len(), 1);
        assert!(still[0].to_string().contains("stroke-linecap"));
        let (discs, fill) = (render(still[0].clone()), render(item_path(&circles)));
        let ink: f32 = fill.iter().sum();
        let off: f32 = discs.iter().zip(&fill).map(|(a, b)| (a - b).abs()).sum();
        assert!(ink > 20.0 && off < 0.03 * ink, "ink {ink}, off {off}");
    }

    #[test]
    fn runs_of_opaque_strokes_and_fills_wound_one_way_become_one_path() {
        let square = |x: f32| fill(&[[x, 0.0], [x + 2.0, 0.0], [x + 2.0, 2.0], [x, 2.0]]);
        // An L, wound as the squares are (clockwise on screen).
        let ell = fill(&[
            [0.0, 0.0],
            [4.0, 0.0],
            [4.0, 1.0],
            [1.0, 1.0],
            [1.0, 4.0],
            [0.0, 4.0],
        ]);
        // The same L wound the other way.
        let mut lle = ell.clone();
        lle.paths[0] = SubPath::from_points(
            &[
                [0.0, 4.0],
                [1.0, 4.0],
                [1.0, 1.0],
                [4.0, 1.0],
                [4.0, 0.0],
                [0.0, 0.0],
            ],
            true,
        )
        .unwrap();
        let a = vec![
            stroke(1.0, 1.0),
            stroke(2.0, 1.0),
            stroke(3.0, 1.0),
            stroke(4.0, 0.5), // translucent: alone
            square(0.0),
            square(5.0),
            ell.clone(),
            lle.clone(), // wound the other way: starts a run of its own
            stroke(5.0, 1.0),
        ];
        let m = merged(&a, &a);
        let sizes: Vec<usize> = m.iter().map(|(x, _)| x.paths.len()).collect();
        assert_eq!(sizes, [3, 1, 3, 1, 1]);
        assert_eq!(m[0].0.length, None);
        // Fills that change shape on the way merge while both ends wind one
        // way; a fill that turns over on the way does not.
        let (x, y) = (square(0.0), square(5.0));
        let grown = fill(&[[5.0, 0.0], [9.0, 0.0], [9.0, 2.0], [5.0, 2.0]]);
        assert_eq!(
            merged(&[x.clone(), y.clone()], &[x.clone(), grown]).len(),
            1
        );
        assert_eq!(merged(&[x.clone(), ell], &[x, lle]).len(), 2);
        // Opposite windings do not share a path.
        let cw = fill(&[[0.0, 0.0], [0.0, 2.0], [2.0, 2.0], [2.0, 0.0]]);
        assert_eq!(
            merged(&[square(0.0), cw.clone()], &[square(0.0), cw]).len(),
            2
        );
        // An outline collapsed to its centre line (no area) goes with any.
        let flat = fill(&[[3.0, 1.0], [5.0, 1.0], [5.0, 1.0], [3.0, 1.0]]);
        assert_eq!(
            merged(&[square(0.0), flat.clone()], &[square(0.0), square(3.0)]).len(),
            1
        );
    }

    #[test]
    fn once_and_loop_are_to_animations_and_ping_pong_has_values() {
        let a = Drawing {
            width: 20,
            height: 20,
            paper: [255, 255, 255],
            layers: vec![crate::render::drawing::Layer {
                id: "base".into(),
                items: vec![stroke(1.0, 1.0)],
            }],
        };
        let mut b = a.clone();
        b.layers[0].items[0] = stroke(9.0, 1.0);
        let timing = |repeat| Timing {
            seconds: 2.0,
            repeat,
        };
        let once = animated_svg(
            &[vec![(a.clone(), b.clone(), None)]],
            timing(RepeatMode::Once),
        );
        assert!(once.contains(r#"d="m0 1 10 0""#), "{once}");
        assert!(once.contains(r#"to="m0 9 10 0""#) && !once.contains("values="));
        assert!(!once.contains("repeatCount"));
        let pp = animated_svg(
            &[vec![(a.clone(), b.clone(), None)]],
            timing(RepeatMode::PingPong),
        );
        assert!(
            pp.contains(r#"values="m0 1 10 0;m0 9 10 0;m0 1 10 0""#),
            "{pp}"
        );
        assert!(pp.contains(r#"dur="4s""#));
        // Three keyframes: two legs on one clock, the second hidden at first.
        let legs = vec![
            vec![(a.clone(), b.clone(), None)],
            vec![(b.clone(), a.clone(), None)],
        ];
        let seq = animated_svg(&legs, timing(RepeatMode::Loop));
        assert!(seq.contains(r#"keyTimes="0;0.5;1" repeatCount="indefinite" values="m0 1 10 0;m0 9 10 0;m0 9 10 0""#), "{seq}");
        assert!(
            seq.contains(r#"values="m0 9 10 0;m0 9 10 0;m0 1 10 0""#),
            "{seq}"
        );
        assert!(seq.contains(r#"id="leg1" visibility="hidden""#), "{seq}");
        assert!(
            seq.contains(r#"keyTimes="0;0.5" repeatCount="indefinite" values="visible;hidden""#),
            "{seq}"
        );
        assert!(
            seq.contains(r#"keyTimes="0;0.5" repeatCount="indefinite" values="hidden;visible""#),
            "{seq}"
        );
        assert_eq!(seq.matches(r#"dur="4s""#).count(), 4, "{seq}");
        let pp = Clock {
            t: timing(RepeatMode::PingPong),
            leg: 0,
            legs: 2,
        };
        assert_eq!(pp.shown(), vec![(0.0, 0.25), (0.75, 1.0)]);
        assert_eq!(
            pp.track(),
            vec![(0.0, false), (0.25, true), (0.75, true), (1.0, false)]
        );
        let last = Clock { leg: 1, ..pp };
        assert_eq!(last.shown(), vec![(0.25, 0.75)]);
    }
}
