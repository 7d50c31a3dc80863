//! The animated SVG: each path of the first drawing morphs into the
//! matching path of the last with SMIL `<animate attributeName="d">`, so it
//! plays in a browser with no script. Paths whose structure differs between
//! the ends (hatch lines, which are recomputed for every shape) cross-fade
//! instead.

use svg::node::element::{Animate, Group, Rectangle};
use svg::Document;

use super::drawing::{hex, path_data, push_num, Drawing, Item, Seg, SubPath};
use super::svg::item_path;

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

fn same_structure(a: &[SubPath], b: &[SubPath]) -> bool {
    a.len() == b.len()
        && a.iter().zip(b).all(|(x, y)| {
            x.closed == y.closed
                && x.segs.len() == y.segs.len()
                && x.segs.iter().zip(&y.segs).all(|(p, q)| {
                    matches!(
                        (p, q),
                        (Seg::Line(_), Seg::Line(_)) | (Seg::Cubic(..), Seg::Cubic(..))
                    )
                })
        })
}

fn secs(v: f32) -> String {
    let mut s = String::new();
    push_num(&mut s, v);
    s.push('s');
    s
}

/// An `<animate>` of one attribute between two values (and back, for
/// ping-pong).
fn animate(attr: &str, from: &str, to: &str, t: Timing) -> Animate {
    let (values, dur) = match t.repeat {
        RepeatMode::PingPong => (format!("{from};{to};{from}"), 2.0 * t.seconds),
        _ => (format!("{from};{to}"), t.seconds),
    };
    let a = Animate::new()
        .set("attributeName", attr)
        .set("values", values)
        .set("dur", secs(dur))
        .set("fill", "freeze");
    match t.repeat {
        RepeatMode::Once => a,
        _ => a.set("repeatCount", "indefinite"),
    }
}

fn opacity_str(v: f32) -> String {
    let mut s = String::new();
    push_num(&mut s, v.clamp(0.0, 1.0));
    s
}

/// The item, its path animated from `a` to `b` when their structure
/// matches; otherwise both, cross-fading.
fn morph_item(a: &Item, b: &Item, t: Timing, g: Group) -> Group {
    if same_structure(&a.paths, &b.paths) {
        let (da, db) = (path_data(&a.paths), path_data(&b.paths));
        let p = item_path(a);
        if da == db {
            return g.add(p);
        }
        return g.add(p.add(animate("d", &da, &db, t)));
    }
    let fade_out = item_path(a).add(animate("opacity", &opacity_str(a.opacity), "0", t));
    let fade_in =
        item_path(b)
            .set("opacity", "0")
            .add(animate("opacity", "0", &opacity_str(b.opacity), t));
    g.add(fade_out).add(fade_in)
}

/// One part of an animated SVG: the drawings at its two ends and an
/// optional group opacity animation `(from, to)`.
pub type MorphPart = (Drawing, Drawing, Option<(f32, f32)>);

/// The animated SVG of one or more parts, each a pair of drawings of
/// identical layer and item structure (the two ends of a stroke-mode morph,
/// styled) and an optional group opacity animation `(from, to)` for
/// cross-fades. Parts are drawn in order, each in its own group.
/// Cost: linear in the path data.
pub fn animated_svg(parts: &[MorphPart], t: Timing) -> String {
    let Some((first, _, _)) = parts.first() else {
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
    let prefixed = parts.len() > 1;
    for (i, (start, end, fade)) in parts.iter().enumerate() {
        let mut part = Group::new();
        if let Some((o0, o1)) = *fade {
            part = part.set("opacity", opacity_str(o0)).add(animate(
                "opacity",
                &opacity_str(o0),
                &opacity_str(o1),
                t,
            ));
        }
        for (la, lb) in start.layers.iter().zip(&end.layers) {
            if la.items.is_empty() && lb.items.is_empty() {
                continue;
            }
            // Ids stay unique when the two halves each have their layers.
            let id = if prefixed {
                format!("p{i}-{}", la.id)
            } else {
                la.id.clone()
            };
            let mut g = Group::new().set("id", id);
            for (ia, ib) in la.items.iter().zip(&lb.items) {
                if ia.paths.is_empty() && ib.paths.is_empty() {
                    continue;
                }
                g = morph_item(ia, ib, t, g);
            }
            part = part.add(g);
        }
        doc = doc.add(part);
    }
    doc.to_string()
}
