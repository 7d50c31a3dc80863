//! The styled vector scene: what the SVG writer and the raster renderer both
//! draw. Styling happens once, before either, so the two outputs agree by
//! construction: they differ only in who turns the same paths into pixels.

use crate::face::WindowName;
use crate::lines::bezier::{Cubic, Point};

/// One segment of a sub-path, starting where the previous one ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Seg {
    /// A straight line to the point.
    Line(Point),
    /// A cubic Bézier with two control points and an end point.
    Cubic(Point, Point, Point),
}

/// A connected run of segments from a start point, open or closed.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct SubPath {
    /// Where the sub-path starts, pixels.
    pub start: Point,
    /// The segments, in order.
    pub segs: Vec<Seg>,
    /// Whether it closes back to `start`.
    pub closed: bool,
}

impl SubPath {
    /// A sub-path through a chain of cubics (each starting where the
    /// previous ended); `None` for an empty chain.
    pub fn from_cubics(cubics: &[Cubic], closed: bool) -> Option<SubPath> {
        let first = cubics.first()?;
        Some(SubPath {
            start: first.p0,
            segs: cubics
                .iter()
                .map(|c| Seg::Cubic(c.p1, c.p2, c.p3))
                .collect(),
            closed,
        })
    }

    /// A polyline (or polygon, when closed) sub-path; `None` when empty.
    pub fn from_points(points: &[Point], closed: bool) -> Option<SubPath> {
        let (&start, rest) = points.split_first()?;
        Some(SubPath {
            start,
            segs: rest.iter().map(|&p| Seg::Line(p)).collect(),
            closed,
        })
    }
}

/// Line ends of a stroked path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LineCap {
    /// Flat, at the end point.
    Butt,
    /// A half disc.
    Round,
    /// Flat, half the width beyond the end point.
    Square,
}

/// Corners of a stroked path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LineJoin {
    /// Sharp (SVG's default miter limit 4).
    Miter,
    /// Rounded.
    Round,
    /// Cut off.
    Bevel,
}

/// How an item's paths are painted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Paint {
    /// Filled; `even_odd` chooses the fill rule (else non-zero).
    Fill {
        /// Even-odd fill rule, for regions with holes.
        even_odd: bool,
    },
    /// Stroked with a constant width.
    Stroke {
        /// Width, pixels.
        width: f32,
        /// Line ends.
        cap: LineCap,
        /// Corners.
        join: LineJoin,
    },
}

/// One drawn thing: paths, how they are painted, and in what colour.
#[derive(Clone, Debug, PartialEq)]
pub struct Item {
    /// The geometry, pixels.
    pub paths: Vec<SubPath>,
    /// Fill or stroke.
    pub paint: Paint,
    /// `[r, g, b]`.
    pub color: [u8; 3],
    /// 0..1.
    pub opacity: f32,
    /// The window a detail stroke came from, for level of detail in viewers.
    pub window: Option<WindowName>,
    /// The stroke's length in photo pixels, for level of detail in viewers.
    pub length: Option<f32>,
}

/// A named group of items, drawn in order.
#[derive(Clone, Debug, PartialEq)]
pub struct Layer {
    /// The group's id: `base`, `lines` (line art's strokes), or a window
    /// name.
    pub id: String,
    /// The items.
    pub items: Vec<Item>,
}

/// The whole styled scene in photo pixel coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct Drawing {
    /// Width, photo pixels.
    pub width: u32,
    /// Height, photo pixels.
    pub height: u32,
    /// The paper colour behind everything.
    pub paper: [u8; 3],
    /// The layers, bottom first.
    pub layers: Vec<Layer>,
}

/// Appends `v` with at most two decimals and no trailing zeros (`12`,
/// `12.5`, `-0.25`), the form SVG path data and attributes use here.
pub fn push_num(out: &mut String, v: f32) {
    let r = (v as f64 * 100.0).round() / 100.0;
    let r = if r == 0.0 { 0.0 } else { r }; // no "-0"
    let s = format!("{r:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    out.push_str(s);
}

/// SVG path data (`M x y C … Z`) of sub-paths, numbers with at most two
/// decimals. Cost: linear in the segments.
pub fn path_data(paths: &[SubPath]) -> String {
    let mut d = String::new();
    let pt = |d: &mut String, p: Point| {
        push_num(d, p[0]);
        d.push(' ');
        push_num(d, p[1]);
    };
    for sp in paths {
        if !d.is_empty() {
            d.push(' ');
        }
        d.push('M');
        pt(&mut d, sp.start);
        for seg in &sp.segs {
            match *seg {
                Seg::Line(p) => {
                    d.push('L');
                    pt(&mut d, p);
                }
                Seg::Cubic(a, b, c) => {
                    d.push('C');
                    pt(&mut d, a);
                    d.push(' ');
                    pt(&mut d, b);
                    d.push(' ');
                    pt(&mut d, c);
                }
            }
        }
        if sp.closed {
            d.push('Z');
        }
    }
    d
}

/// `#rrggbb` of a colour.
pub fn hex(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short() {
        let mut s = String::new();
        for v in [12.0, 12.5, -0.25, 0.004, -0.004, 1.23456, 100.999] {
            push_num(&mut s, v);
            s.push(',');
        }
        assert_eq!(s, "12,12.5,-0.25,0,0,1.23,101,");
    }

    #[test]
    fn path_data_of_a_closed_cubic_path() {
        let c = Cubic {
            p0: [0.0, 0.0],
            p1: [1.0, 0.0],
            p2: [2.0, 1.0],
            p3: [2.0, 2.0],
        };
        let sp = SubPath::from_cubics(&[c], true).unwrap();
        let line = SubPath::from_points(&[[5.0, 5.0], [6.5, 5.0]], false).unwrap();
        assert_eq!(path_data(&[sp, line]), "M0 0C1 0 2 1 2 2Z M5 5L6.5 5");
    }
}
