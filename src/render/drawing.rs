//! The styled vector scene: what the SVG writer and the raster renderer both
//! draw. Styling happens once, before either, so the two outputs agree by
//! construction: they differ only in who turns the same paths into pixels.

use crate::face::WindowName;
use crate::lines::bezier::{lerp_point, Cubic, Point};

/// One segment of a sub-path, starting where the previous one ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Seg {
    /// A straight line to the point.
    Line(Point),
    /// A cubic Bézier with two control points and an end point.
    Cubic(Point, Point, Point),
}

/// The control-point distance of a quarter circle of radius 1 as a cubic,
/// `4(√2 − 1)/3`: the curve is off the circle by at most 0.03 % of `r`.
const CIRCLE_K: f32 = 0.552_284_8;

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

    /// Its segments as cubics, each from where the one before ended (a
    /// straight segment as the cubic of a line); not the closing segment.
    pub fn cubics(&self) -> impl Iterator<Item = Cubic> + '_ {
        let mut at = self.start;
        self.segs.iter().map(move |s| {
            let c = match *s {
                Seg::Line(p) => Cubic::line(at, p),
                Seg::Cubic(a, b, p) => Cubic::new(at, a, b, p),
            };
            at = c.p3;
            c
        })
    }

    /// The area it encloses, square pixels, positive when it turns
    /// clockwise on screen (y down); curves are flattened into eight chords
    /// (a straight segment's are exact), a fraction of a percent off.
    /// Cost: linear in the segments.
    pub fn signed_area(&self) -> f64 {
        let mut area = 0.0f64;
        let mut chord = |p: [f32; 2], q: [f32; 2]| {
            area += p[0] as f64 * q[1] as f64 - q[0] as f64 * p[1] as f64;
        };
        for c in self.cubics() {
            let mut last = c.p0;
            for k in 1..=8 {
                let r = c.eval(k as f32 / 8.0);
                chord(last, r);
                last = r;
            }
        }
        let end = self.segs.last().map_or(self.start, |s| match *s {
            Seg::Line(p) | Seg::Cubic(_, _, p) => p,
        });
        chord(end, self.start);
        area / 2.0
    }

    /// A circle of radius `r` (pixels) about `c` as four cubics, starting
    /// at its rightmost point and turning clockwise on screen.
    pub fn circle(c: Point, r: f32) -> SubPath {
        let p = |dx: f32, dy: f32| [c[0] + dx, c[1] + dy];
        let k = CIRCLE_K * r;
        SubPath {
            start: p(r, 0.0),
            segs: vec![
                Seg::Cubic(p(r, k), p(k, r), p(0.0, r)),
                Seg::Cubic(p(-k, r), p(-r, k), p(-r, 0.0)),
                Seg::Cubic(p(-r, -k), p(-k, -r), p(0.0, -r)),
                Seg::Cubic(p(k, -r), p(r, -k), p(r, 0.0)),
            ],
            closed: true,
        }
    }

    /// The centre and radius of a sub-path that [`SubPath::circle`] made
    /// (to within a thousandth of the radius, for the rounding of its
    /// arithmetic), else `None`.
    pub fn as_circle(&self) -> Option<(Point, f32)> {
        let Some(&Seg::Cubic(_, _, left)) = self.segs.get(1) else {
            return None;
        };
        let c = lerp_point(self.start, left, 0.5);
        let r = 0.5 * (self.start[0] - left[0]);
        let twin = SubPath::circle(c, r);
        let tol = 1e-3 * r.max(1.0);
        let near = |p: Point, q: Point| (p[0] - q[0]).abs() <= tol && (p[1] - q[1]).abs() <= tol;
        let alike = r > 0.0
            && self.closed
            && self.segs.len() == 4
            && self.points().count() == 13
            && self.points().zip(twin.points()).all(|(p, q)| near(p, q));
        alike.then_some((c, r))
    }

    /// Every point that defines it, in order: its start, then each
    /// segment's control and end points.
    pub fn points(&self) -> impl Iterator<Item = Point> + '_ {
        std::iter::once(self.start).chain(self.segs.iter().flat_map(|s| {
            let (n, pts) = match *s {
                Seg::Line(p) => (1, [p; 3]),
                Seg::Cubic(a, b, c) => (3, [a, b, c]),
            };
            pts.into_iter().take(n)
        }))
    }

    /// Whether it is closed and encloses under a hundredth of a square
    /// pixel, so a fill of it paints nothing: a stroke's outline collapsed
    /// to its centre line, where the stroke has faded or not yet grown.
    pub fn encloses_nothing(&self) -> bool {
        self.closed && self.signed_area().abs() < 0.01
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

#[cfg(test)]
impl Item {
    /// A black item with no window, for tests.
    pub(crate) fn black(paths: Vec<SubPath>, paint: Paint, opacity: f32) -> Item {
        Item {
            paths,
            paint,
            color: [0, 0, 0],
            opacity,
            window: None,
            length: None,
        }
    }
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

impl Drawing {
    /// Whether the drawing interpolates to `other` ([`Drawing::lerp`]):
    /// one size and paper, the same layers of the same items, each pair
    /// painted alike with paths of one structure. Cost: linear in the
    /// segments, no allocation.
    pub fn interpolates_to(&self, other: &Drawing) -> bool {
        (self.width, self.height, self.paper) == (other.width, other.height, other.paper)
            && self.layers.len() == other.layers.len()
            && self.layers.iter().zip(&other.layers).all(|(a, b)| {
                a.id == b.id
                    && a.items.len() == b.items.len()
                    && a.items
                        .iter()
                        .zip(&b.items)
                        .all(|(x, y)| x.interpolates_to(y))
            })
    }

    /// The drawing `t` (`0..=1`) of the way to `other`, item by item as an
    /// animated SVG plays it; `None` unless it
    /// [interpolates](Drawing::interpolates_to) to it. Cost: linear in the
    /// points.
    pub fn lerp(&self, other: &Drawing, t: f32) -> Option<Drawing> {
        if !self.interpolates_to(other) {
            return None;
        }
        let layers = self
            .layers
            .iter()
            .zip(&other.layers)
            .map(|(a, b)| Layer {
                id: a.id.clone(),
                items: a
                    .items
                    .iter()
                    .zip(&b.items)
                    .map(|(x, y)| x.lerp(y, t))
                    .collect(),
            })
            .collect();
        Some(Drawing { layers, ..*self })
    }

    /// The drawing with every coordinate rounded to `decimals` decimals
    /// (at most four), as [`path_data_at`] writes it. Writing a rounded
    /// drawing at the same precision changes nothing more, so an SVG and a
    /// raster made from one rounded drawing show the same geometry, point
    /// for point; rounding at [`decimals_for`] the output's zoom moves no
    /// point by more than 0.05 output pixels. Cost: linear in the points.
    pub fn rounded(&self, decimals: u32) -> Drawing {
        let scale = 10f64.powi(decimals.min(4) as i32);
        let r = |p: Point| p.map(|v| (steps(v, scale) as f64 / scale) as f32);
        let mut out = self.clone();
        for item in out.layers.iter_mut().flat_map(|l| l.items.iter_mut()) {
            for sp in &mut item.paths {
                sp.start = r(sp.start);
                for seg in &mut sp.segs {
                    *seg = match *seg {
                        Seg::Line(p) => Seg::Line(r(p)),
                        Seg::Cubic(a, b, c) => Seg::Cubic(r(a), r(b), r(c)),
                    };
                }
            }
        }
        out
    }
}

/// Whether two lists of sub-paths have one structure: as many sub-paths,
/// each closed or open alike, with the same kinds of segments in order.
/// Only such paths can be interpolated point for point (what SMIL does to
/// `d`, Lottie to a path's vertices, and [`Drawing::lerp`]).
pub(crate) fn same_structure(a: &[SubPath], b: &[SubPath]) -> bool {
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

impl SubPath {
    /// The sub-path `t` of the way to `other`, point by point; `other`
    /// must have its structure ([`same_structure`]).
    fn lerp(&self, other: &SubPath, t: f32) -> SubPath {
        let l = |a, b| lerp_point(a, b, t);
        SubPath {
            start: l(self.start, other.start),
            segs: self
                .segs
                .iter()
                .zip(&other.segs)
                .map(|(p, q)| match (*p, *q) {
                    (Seg::Cubic(a, b, c), Seg::Cubic(d, e, f)) => {
                        Seg::Cubic(l(a, d), l(b, e), l(c, f))
                    }
                    (Seg::Line(a), Seg::Line(b) | Seg::Cubic(_, _, b)) => Seg::Line(l(a, b)),
                    (Seg::Cubic(_, _, a), Seg::Line(b)) => Seg::Line(l(a, b)),
                })
                .collect(),
            closed: self.closed,
        }
    }
}

impl Item {
    /// Whether the item interpolates to `other`: painted alike (fill rule,
    /// or stroke ends; a stroke's width may differ), the same colour, and
    /// paths of one structure ([`same_structure`]).
    fn interpolates_to(&self, other: &Item) -> bool {
        let alike = match (self.paint, other.paint) {
            (Paint::Fill { even_odd: a }, Paint::Fill { even_odd: b }) => a == b,
            (
                Paint::Stroke { cap, join, .. },
                Paint::Stroke {
                    cap: c, join: j, ..
                },
            ) => cap == c && join == j,
            _ => false,
        };
        alike && self.color == other.color && same_structure(&self.paths, &other.paths)
    }

    /// The item `t` of the way to `other`, which it must
    /// [interpolate](Item::interpolates_to) to: every point, the opacity
    /// and a stroke's width.
    fn lerp(&self, other: &Item, t: f32) -> Item {
        let paint = match (self.paint, other.paint) {
            (Paint::Stroke { width, cap, join }, Paint::Stroke { width: w, .. }) => Paint::Stroke {
                width: width + t * (w - width),
                cap,
                join,
            },
            _ => self.paint,
        };
        Item {
            paths: self
                .paths
                .iter()
                .zip(&other.paths)
                .map(|(a, b)| a.lerp(b, t))
                .collect(),
            paint,
            color: self.color,
            opacity: self.opacity + t * (other.opacity - self.opacity),
            window: self.window,
            length: self.length,
        }
    }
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

/// The decimals path data needs at `zoom` output pixels per viewBox unit:
/// enough that rounding moves no point by more than 0.05 output pixels
/// (steps of 0.1 px, invisible to an anti-aliasing rasterizer), so one
/// decimal at 1×, two from 1× up to 10×, none at a tenth or less; at most
/// four. Non-finite or non-positive zooms get one.
pub fn decimals_for(zoom: f32) -> u32 {
    if !(zoom.is_finite() && zoom > 0.0) {
        return 1;
    }
    // Zooms a hair over a power of ten (float noise) do not ask for more.
    let d = ((zoom as f64 * 10.0).log10() - 1e-6).ceil();
    d.clamp(0.0, 4.0) as u32
}

/// SVG path data of sub-paths at one decimal (tenths of a pixel, what a
/// drawing at its own size needs: [`decimals_for`] of 1). See
/// [`path_data_at`].
pub fn path_data(paths: &[SubPath]) -> String {
    path_data_at(paths, 1)
}

/// SVG path data of sub-paths in its compact form: coordinates rounded to
/// `decimals` decimals (at most four), then written relative to the
/// current point (`m`, `l`, `c`, `z`), with a repeated command letter left
/// out, the `l` after a move left out (pairs after a move are lines), and
/// no separator where the grammar needs none (`c.5-1`, `.5.5`). The first
/// move is a relative `m` too, which the grammar reads as absolute.
///
/// Which commands are written depends only on the structure (the kinds of
/// the segments and which sub-paths close), never on the numbers: no `h`,
/// `v` or `s`, nothing dropped for being zero. So two paths of the same
/// structure have the same command list, which SMIL needs to interpolate
/// `d`; and because every offset is linear in the points, they interpolate
/// exactly as their absolute forms would. Each offset is the difference of
/// two *rounded* absolute positions, so reading the path back gives every
/// point to within half a step with no drift along the path.
/// Cost: linear in the segments.
pub fn path_data_at(paths: &[SubPath], decimals: u32) -> String {
    path_data_coarse(paths, decimals, |_| false)
}

/// [`path_data_at`], except that the sub-paths for which `whole(i)` holds
/// (by index) have their points rounded to whole pixels: for an animation
/// keyframe where a sub-path draws nothing (a stroke's outline collapsed
/// to its centre line as it fades), whose position is seen only scaled by
/// how far the in-between is from it, and then on a line that thin. Still
/// relative to the rounded positions, so nothing drifts; the command list
/// is the same. Cost: linear in the segments.
pub fn path_data_coarse(paths: &[SubPath], decimals: u32, whole: impl Fn(usize) -> bool) -> String {
    let decimals = decimals.min(4);
    let scale = 10f64.powi(decimals as i32);
    let unit = 10i64.pow(decimals);
    let round = |p: Point, whole: bool| {
        if whole {
            [steps(p[0], 1.0) * unit, steps(p[1], 1.0) * unit]
        } else {
            [steps(p[0], scale), steps(p[1], scale)]
        }
    };
    let mut w = PathWriter {
        decimals,
        ..PathWriter::default()
    };
    let mut cur = [0i64, 0];
    for (i, sp) in paths.iter().enumerate() {
        let coarse = whole(i);
        let q = |p: Point| round(p, coarse);
        let start = q(sp.start);
        w.command('m');
        w.pair([start[0] - cur[0], start[1] - cur[1]]);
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

/// `v` in steps of `1 / scale`, rounded half away from zero; non-finite
/// values (never produced by the fit) become 0 rather than an invalid
/// path.
fn steps(v: f32, scale: f64) -> i64 {
    let r = (v as f64 * scale).round();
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
    /// Decimals of the numbers given to [`PathWriter::number`].
    decimals: u32,
    /// The last command letter in effect (a repeat is implicit; so is an
    /// `l` after an `m`, whose further pairs are lines).
    last: Option<char>,
    /// Whether the last thing written is a number, and whether it has a
    /// decimal point (then a following `.5` needs no separator).
    after_number: Option<bool>,
}

impl PathWriter {
    fn command(&mut self, c: char) {
        let implicit = self.last == Some(c) && !matches!(c, 'm' | 'z');
        if !implicit {
            self.out.push(c);
            self.after_number = None;
        }
        self.last = Some(c);
    }

    fn pair(&mut self, p: [i64; 2]) {
        self.number(p[0]);
        self.number(p[1]);
        // Pairs after a move's first are lines.
        if self.last == Some('m') {
            self.last = Some('l');
        }
    }

    /// One number given in steps of `10^-decimals`: `-1.5`, `.25`, `-.05`,
    /// `3`, with no trailing zeros.
    fn number(&mut self, n: i64) {
        let unit = 10u64.pow(self.decimals);
        let (int, mut frac) = (n.unsigned_abs() / unit, n.unsigned_abs() % unit);
        let mut s = String::new();
        if n < 0 {
            s.push('-');
        }
        if int > 0 || frac == 0 {
            s.push_str(&int.to_string());
        }
        if frac > 0 {
            let mut digits = self.decimals as usize;
            while frac % 10 == 0 {
                frac /= 10;
                digits -= 1;
            }
            s.push('.');
            s.push_str(&format!("{frac:0digits$}"));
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

    /// The command letters of path data, implicit repeats spelled out (a
    /// pair after a move's first is a line): what SMIL compares.
    fn commands(d: &str) -> Vec<char> {
        let mut out = Vec::new();
        let (mut cmd, mut numbers) = (' ', 0usize);
        let per = |c: char| match c {
            'c' | 'C' => 6,
            'z' | 'Z' => 0,
            _ => 2,
        };
        let b = d.as_bytes();
        let mut i = 0;
        while i < b.len() {
            let c = b[i] as char;
            if c.is_ascii_alphabetic() {
                cmd = c;
                numbers = 0;
                if per(c) == 0 {
                    out.push(c);
                }
                i += 1;
            } else if c == '-' || c == '.' || c.is_ascii_digit() {
                // One number: sign, digits, at most one dot.
                let mut j = i + 1;
                let mut dot = c == '.';
                while j < b.len() && (b[j].is_ascii_digit() || (b[j] == b'.' && !dot)) {
                    dot |= b[j] == b'.';
                    j += 1;
                }
                if numbers % per(cmd) == 0 {
                    let implied = match cmd {
                        'm' if numbers > 0 => 'l',
                        'M' if numbers > 0 => 'L',
                        c => c,
                    };
                    out.push(implied);
                }
                numbers += 1;
                i = j;
            } else {
                i += 1;
            }
        }
        out
    }

    fn points_of(paths: &[SubPath]) -> Vec<[f32; 2]> {
        paths.iter().flat_map(SubPath::points).collect()
    }

    fn sub_paths() -> impl proptest::strategy::Strategy<Value = Vec<SubPath>> {
        use proptest::prelude::*;
        proptest::collection::vec(
            (
                proptest::collection::vec(
                    (
                        any::<bool>(),
                        proptest::collection::vec(-300.0f32..900.0, 6),
                    ),
                    1..40,
                ),
                any::<bool>(),
                -300.0f32..900.0,
                -300.0f32..900.0,
            ),
            1..5,
        )
        .prop_map(|subs| {
            subs.iter()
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
                .collect()
        })
    }

    /// The same structure with other numbers: every point moved by its own
    /// offset, some of them onto 0 or onto the previous point.
    fn reshaped(paths: &[SubPath], k: u32) -> Vec<SubPath> {
        let mut n = k;
        let mut f = |p: Point| {
            n = n.wrapping_mul(1_103_515_245).wrapping_add(12_345);
            match n >> 28 {
                0..=2 => [0.0, 0.0],
                3..=4 => [p[0], 0.0],
                _ => [p[0] + (n % 97) as f32 - 48.0, p[1] - (n % 31) as f32],
            }
        };
        paths
            .iter()
            .map(|sp| SubPath {
                start: f(sp.start),
                segs: sp
                    .segs
                    .iter()
                    .map(|s| match *s {
                        Seg::Line(p) => Seg::Line(f(p)),
                        Seg::Cubic(a, b, c) => Seg::Cubic(f(a), f(b), f(c)),
                    })
                    .collect(),
                closed: sp.closed,
            })
            .collect()
    }

    proptest::proptest! {
        /// Relative, compact path data reads back (usvg) to every rounded
        /// absolute point, with no drift however long the path: within
        /// 0.05 px of the drawing's own point at one decimal, within half
        /// a step at every other precision.
        #[test]
        fn compact_path_data_reads_back_exactly(paths in sub_paths(), decimals in 0u32..4) {
            let want = points_of(&paths);
            let got = read_back(&path_data(&paths));
            proptest::prop_assert_eq!(got.len(), want.len());
            for (g, w) in got.iter().zip(&want) {
                for i in 0..2 {
                    let r = (w[i] as f64 * 10.0).round() / 10.0;
                    proptest::prop_assert!((g[i] as f64 - r).abs() < 1e-3, "{g:?} vs {w:?}");
                    proptest::prop_assert!((g[i] - w[i]).abs() <= 0.05 + 1e-3, "{g:?} vs {w:?}");
                }
            }
            let got = read_back(&path_data_at(&paths, decimals));
            let half = 0.5 * 10f64.powi(-(decimals as i32));
            proptest::prop_assert_eq!(got.len(), want.len());
            for (g, w) in got.iter().zip(&want) {
                for i in 0..2 {
                    proptest::prop_assert!(
                        (g[i] as f64 - w[i] as f64).abs() <= half + 1e-3,
                        "{g:?} vs {w:?} at {decimals} decimals"
                    );
                }
            }
        }

        /// Two keyframes of one structure have the same command list
        /// whatever their numbers (zeros and repeated points included), and
        /// it is the structure's: one `m` per sub-path, a letter per segment,
        /// `z` where it closes.
        #[test]
        fn keyframes_of_one_structure_have_the_same_commands(paths in sub_paths(), k in 0u32..1000) {
            let other = reshaped(&paths, k);
            let mut want = Vec::new();
            for sp in &paths {
                want.push('m');
                for s in &sp.segs {
                    want.push(match s { Seg::Line(_) => 'l', Seg::Cubic(..) => 'c' });
                }
                if sp.closed {
                    want.push('z');
                }
            }
            proptest::prop_assert_eq!(&commands(&path_data(&paths)), &want);
            proptest::prop_assert_eq!(&commands(&path_data(&other)), &want);
            proptest::prop_assert_eq!(&commands(&path_data_at(&other, 0)), &want);
        }
    }

    #[test]
    fn command_lists_are_read_as_smil_reads_them() {
        assert_eq!(
            commands("m1 2 3 4c1 2 3 4 5 6 7 8 9 10 11 12z"),
            ['m', 'l', 'c', 'c', 'z']
        );
        assert_eq!(commands("m.5.5-1-1l2 2"), ['m', 'l', 'l']);
    }

    proptest::proptest! {
        /// A rounded drawing writes the same path data as the drawing.
        #[test]
        fn rounding_first_changes_no_path_data(paths in sub_paths(), decimals in 0u32..5) {
            let d = Drawing {
                width: 10,
                height: 10,
                paper: [255; 3],
                layers: vec![Layer {
                    id: "base".into(),
                    items: vec![Item {
                        paths: paths.clone(),
                        paint: Paint::Fill { even_odd: false },
                        color: [0; 3],
                        opacity: 1.0,
                        window: None,
                        length: None,
                    }],
                }],
            };
            let r = d.rounded(decimals);
            proptest::prop_assert_eq!(
                path_data_at(&r.layers[0].items[0].paths, decimals),
                path_data_at(&paths, decimals)
            );
        }
    }

    #[test]
    fn decimals_follow_the_zoom() {
        assert_eq!(decimals_for(1.0), 1);
        assert_eq!(decimals_for(0.5), 1);
        assert_eq!(decimals_for(0.1), 0);
        assert_eq!(decimals_for(0.01), 0);
        assert_eq!(decimals_for(2.0), 2);
        assert_eq!(decimals_for(10.0), 2);
        assert_eq!(decimals_for(64.0), 3);
        assert_eq!(decimals_for(1e9), 4);
        assert_eq!(decimals_for(f32::NAN), 1);
        assert_eq!(decimals_for(-1.0), 1);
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
    fn drawings_of_one_structure_interpolate_point_by_point() {
        let line = |y: f32| SubPath::from_points(&[[0.0, y], [10.0, y]], false).unwrap();
        let stroke = |width| Paint::Stroke {
            width,
            cap: LineCap::Round,
            join: LineJoin::Round,
        };
        let drawing = |y: f32, width: f32, opacity: f32| Drawing {
            width: 20,
            height: 20,
            paper: [255; 3],
            layers: vec![Layer {
                id: "lines".into(),
                items: vec![Item::black(vec![line(y)], stroke(width), opacity)],
            }],
        };
        let (a, b) = (drawing(2.0, 1.0, 1.0), drawing(6.0, 3.0, 0.0));
        assert_eq!(a.lerp(&b, 0.0), Some(a.clone()));
        assert_eq!(a.lerp(&b, 1.0), Some(b.clone()));
        assert_eq!(a.lerp(&b, 0.25), Some(drawing(3.0, 1.5, 0.75)));
        // A fill against a stroke, a path with another segment, another
        // colour: nothing to interpolate.
        let mut c = b.clone();
        c.layers[0].items[0].paint = Paint::Fill { even_odd: false };
        assert_eq!(a.lerp(&c, 0.5), None);
        let mut c = b.clone();
        c.layers[0].items[0].paths[0]
            .segs
            .push(Seg::Line([12.0, 6.0]));
        assert_eq!(a.lerp(&c, 0.5), None);
        let mut c = b.clone();
        c.layers[0].items[0].color = [9, 9, 9];
        assert_eq!(a.lerp(&c, 0.5), None);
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
        assert_eq!(path_data(&[sp, line]), "m0 0c1 0 2 1 2 2zm5 5 1.5 0");
        let wiggle = SubPath {
            start: [10.25, -0.5],
            segs: vec![
                Seg::Cubic([10.5, -0.25], [9.75, 0.0], [10.0, 0.25]),
                Seg::Cubic([10.0, 0.1], [11.0, 0.1], [12.0, 0.0]),
                Seg::Line([12.0, 3.0]),
                Seg::Line([11.0, 3.0]),
            ],
            closed: false,
        };
        // Rounded to tenths first, half away from zero (10.25 -> 10.3,
        // -0.25 -> -0.3), then differenced.
        assert_eq!(
            path_data(std::slice::from_ref(&wiggle)),
            "m10.3-.5c.2.2-.5.5-.3.8 0-.2 1-.2 2-.3l0 3-1 0"
        );
        assert_eq!(
            path_data_at(&[wiggle], 2),
            "m10.25-.5c.25.25-.5.5-.25.75 0-.15 1-.15 2-.25l0 3-1 0"
        );
    }
}
