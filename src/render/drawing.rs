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

/// SVG path data of sub-paths in its compact form: coordinates rounded to
/// hundredths of a pixel, then written relative to the current point
/// (`m`, `l`, `c`, `z`; the first move absolute), with a repeated command
/// letter left out and no separator where the grammar needs none (`c.5-1`,
/// `.5.25`). Each offset is the difference of two *rounded* absolute
/// positions, so reading the path back gives every point to within 0.005
/// px with no drift along the path. Because the offsets are linear in the
/// points, two paths of the same structure interpolate (SMIL `d`) exactly
/// as their absolute forms would. Cost: linear in the segments.
pub fn path_data(paths: &[SubPath]) -> String {
    let q = |p: Point| [hundredths(p[0]), hundredths(p[1])];
    let mut w = PathWriter::default();
    let mut cur = [0i64, 0];
    for (i, sp) in paths.iter().enumerate() {
        let start = q(sp.start);
        if i == 0 {
            w.command('M');
            w.pair(start);
        } else {
            w.command('m');
            w.pair([start[0] - cur[0], start[1] - cur[1]]);
        }
        cur = start;
        for seg in &sp.segs {
            match *seg {
                Seg::Line(p) => {
                    let p = q(p);
                    w.command('l');
                    w.pair([p[0] - cur[0], p[1] - cur[1]]);
                    cur = p;
                }
                Seg::Cubic(a, b, c) => {
                    let (a, b, c) = (q(a), q(b), q(c));
                    w.command('c');
                    for p in [a, b, c] {
                        w.pair([p[0] - cur[0], p[1] - cur[1]]);
                    }
                    cur = c;
                }
            }
        }
        if sp.closed {
            w.command('z');
            // After a close the current point is the sub-path's start.
            cur = start;
        }
    }
    w.out
}

/// `v` in hundredths, rounded half away from zero; non-finite values
/// (never produced by the fit) become 0 rather than an invalid path.
fn hundredths(v: f32) -> i64 {
    let r = (v as f64 * 100.0).round();
    if r.is_finite() {
        r.clamp(-1e15, 1e15) as i64
    } else {
        0
    }
}

/// Writes path commands and numbers with the fewest characters.
#[derive(Default)]
struct PathWriter {
    out: String,
    /// The last command letter written (a repeat is implicit, except
    /// after a move, where pairs would mean lines).
    last: Option<char>,
    /// Whether the last thing written is a number, and whether it has a
    /// decimal point (then a following `.5` needs no separator).
    after_number: Option<bool>,
}

impl PathWriter {
    fn command(&mut self, c: char) {
        let implicit = self.last == Some(c) && !matches!(c, 'm' | 'M' | 'z');
        if !implicit {
            self.out.push(c);
            self.after_number = None;
        }
        self.last = Some(c);
    }

    fn pair(&mut self, p: [i64; 2]) {
        self.number(p[0]);
        self.number(p[1]);
    }

    /// One number given in hundredths: `-1.5`, `.25`, `-.05`, `3`.
    fn number(&mut self, n: i64) {
        let (int, frac) = (n.unsigned_abs() / 100, n.unsigned_abs() % 100);
        let mut s = String::new();
        if n < 0 {
            s.push('-');
        }
        if int > 0 || frac == 0 {
            s.push_str(&int.to_string());
        }
        if frac > 0 {
            s.push('.');
            if frac % 10 == 0 {
                s.push(char::from(b'0' + (frac / 10) as u8));
            } else {
                s.push_str(&format!("{frac:02}"));
            }
        }
        let needs_space = match self.after_number {
            None => false,
            Some(_) if s.starts_with('-') => false,
            Some(had_dot) => !(had_dot && s.starts_with('.')),
        };
        if needs_space {
            self.out.push(' ');
        }
        self.after_number = Some(s.contains('.'));
        self.out.push_str(&s);
    }
}

/// The shortest hex form of a colour: `#rgb` when each channel's two digits
/// are equal (`#000`, `#fff`), else `#rrggbb`.
pub fn hex(c: [u8; 3]) -> String {
    if c.iter().all(|v| v >> 4 == v & 15) {
        format!("#{:x}{:x}{:x}", c[0] & 15, c[1] & 15, c[2] & 15)
    } else {
        format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The points of path data as usvg reads it (absolute, in order).
    fn read_back(d: &str) -> Vec<[f32; 2]> {
        let svg = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="10" height="10"><path d="{d}"/></svg>"#
        );
        let tree = usvg::Tree::from_str(&svg, &usvg::Options::default()).unwrap();
        let Some(usvg::Node::Path(p)) = tree.root().children().first() else {
            return Vec::new();
        };
        p.data().points().iter().map(|p| [p.x, p.y]).collect()
    }

    proptest::proptest! {
        /// Relative, compact path data reads back (usvg) to every rounded
        /// absolute point, with no drift however long the path.
        #[test]
        fn compact_path_data_reads_back_exactly(
            subs in proptest::collection::vec(
                (
                    proptest::collection::vec(
                        (proptest::bool::ANY, proptest::collection::vec(-300.0f32..900.0, 6)),
                        1..40,
                    ),
                    proptest::bool::ANY,
                    -300.0f32..900.0,
                    -300.0f32..900.0,
                ),
                1..5,
            )
        ) {
            let paths: Vec<SubPath> = subs
                .iter()
                .map(|(segs, closed, x, y)| SubPath {
                    start: [*x, *y],
                    segs: segs
                        .iter()
                        .map(|(line, v)| {
                            if *line {
                                Seg::Line([v[0], v[1]])
                            } else {
                                Seg::Cubic([v[0], v[1]], [v[2], v[3]], [v[4], v[5]])
                            }
                        })
                        .collect(),
                    closed: *closed,
                })
                .collect();
            let mut want = Vec::new();
            for sp in &paths {
                want.push(sp.start);
                for seg in &sp.segs {
                    match *seg {
                        Seg::Line(p) => want.push(p),
                        Seg::Cubic(a, b, c) => want.extend([a, b, c]),
                    }
                }
            }
            let got = read_back(&path_data(&paths));
            proptest::prop_assert_eq!(got.len(), want.len());
            for (g, w) in got.iter().zip(&want) {
                for i in 0..2 {
                    let r = (w[i] as f64 * 100.0).round() / 100.0;
                    proptest::prop_assert!((g[i] as f64 - r).abs() < 2e-3, "{g:?} vs {w:?}");
                }
            }
        }
    }

    #[test]
    fn colours_are_short() {
        assert_eq!(hex([0, 0, 0]), "#000");
        assert_eq!(hex([255, 0x11, 0xcc]), "#f1c");
        assert_eq!(hex([0x2a, 0x25, 0x20]), "#2a2520");
        assert_eq!(hex([0x10, 0x10, 0x10]), "#101010");
    }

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
        assert_eq!(path_data(&[sp, line]), "M0 0c1 0 2 1 2 2zm5 5l1.5 0");
        let wiggle = SubPath {
            start: [10.004, -0.5],
            segs: vec![
                Seg::Cubic([10.5, -0.25], [9.95, 0.0], [10.0, 0.05]),
                Seg::Cubic([10.0, 0.1], [11.0, 0.1], [12.0, 0.0]),
                Seg::Line([12.0, 3.0]),
                Seg::Line([11.0, 3.0]),
            ],
            closed: false,
        };
        assert_eq!(
            path_data(&[wiggle]),
            "M10-.5c.5.25-.05.5 0 .55 0 .05 1 .05 2-.05l0 3-1 0"
        );
    }
}
