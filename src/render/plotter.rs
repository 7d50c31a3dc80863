//! Pen-plotter output: a portrait as the lines a pen draws (centre lines,
//! no fills), in millimetres on a sheet of paper, one Inkscape layer per pen
//! colour, and in an order that keeps the pen's travel in the air short.
//!
//! The order is made in three steps, each a classic of plotter tools
//! (vpype's `linemerge` and `linesort`, and the 2-opt of tour improvement):
//! lines whose ends touch are merged into one; then, from the sheet's
//! corner, the next line is always the one with the nearest free end
//! (either end: a line may be drawn backwards), found through a grid of
//! ends; then 2-opt passes reverse runs of the order wherever that
//! shortens the moves between them, looking a window of lines ahead.

use std::fmt::Write as _;

use crate::lines::bezier::{Cubic, Point};
use crate::scene::Scene;
use crate::style::Style;

use super::hatch::hatch;
use super::styling::{dot_radius, hatch_params, portrait_style};

/// One pen stroke: a polyline, pixels (or millimetres once placed).
pub type Polyline = Vec<Point>;

/// The polylines of one pen.
#[derive(Clone, Debug, PartialEq)]
pub struct Pen {
    /// The ink colour, `[r, g, b]`.
    pub color: [u8; 3],
    /// The lines it draws, in drawing order.
    pub lines: Vec<Polyline>,
}

/// How far apart (pixels) the tolerance of flattening curves into
/// polylines puts the polyline from the curve.
const FLATTEN: f32 = 0.1;

/// The lines a pen draws for a scene in a style: the centre lines of the
/// line layer, the detail strokes and the hatching, the outlines of the
/// solid areas and of the two-tone regions the style draws, and a small
/// circle per dot (as large as the portrait draws it, with the pen of its
/// face); grouped by ink colour, in scene order. Cost: linear in the
/// scene, plus the hatching.
pub fn pen_lines(scene: &Scene, style: &Style) -> Vec<Pen> {
    let style = &*portrait_style(scene, style);
    let mut pens: Vec<Pen> = Vec::new();
    let mut add = |color: [u8; 3], line: Polyline| {
        if line.len() < 2 {
            return;
        }
        match pens.iter_mut().find(|p| p.color == color) {
            Some(p) => p.lines.push(line),
            None => pens.push(Pen {
                color,
                lines: vec![line],
            }),
        }
    };
    let rgb = |c: crate::style::Color| [c.r, c.g, c.b];
    if style.base.mode != crate::style::BaseMode::None {
        for r in &scene.regions {
            add(rgb(style.base.color), flatten(&r.fit.segments, r.closed));
        }
    }
    for s in &scene.strokes {
        let color = if s.strength.is_some() && style.lines.draw {
            style.lines.color
        } else {
            style.detail.color
        };
        add(rgb(color), flatten(&s.fit.segments, s.closed));
    }
    let solid_color = if style.lines.draw {
        style.lines.color
    } else {
        style.base.color
    };
    for r in &scene.solids {
        add(rgb(solid_color), flatten(&r.fit.segments, true));
    }
    if let (true, Some(tone)) = (style.hatch.draw, &scene.tone) {
        for run in hatch(tone, scene.width, scene.height, &hatch_params(style)) {
            add(rgb(style.hatch.color), run.points);
        }
    }
    if style.detail.dots != crate::style::Dots::None {
        for d in &scene.dots {
            let r = dot_radius(d, style);
            let circle = (0..=8)
                .map(|k| {
                    let a = k as f32 * std::f32::consts::TAU / 8.0;
                    [d.at[0] + r * a.cos(), d.at[1] + r * a.sin()]
                })
                .collect();
            add(rgb(style.detail.color), circle);
        }
    }
    pens
}

/// A chain of cubics as a polyline (closed: back to its start).
fn flatten(cubics: &[Cubic], closed: bool) -> Polyline {
    let mut out = Vec::new();
    if let Some(first) = cubics.first() {
        out.push(first.p0);
    }
    for c in cubics {
        c.flatten(FLATTEN, &mut out);
    }
    if closed {
        if let Some(&first) = out.first() {
            out.push(first);
        }
    }
    out.dedup();
    out
}

fn dist(a: Point, b: Point) -> f32 {
    // Not `hypot`: its overflow care costs several times more, and
    // coordinates on a sheet cannot overflow.
    let (dx, dy) = (a[0] - b[0], a[1] - b[1]);
    (dx * dx + dy * dy).sqrt()
}

/// Pen-down and pen-up lengths of drawing `lines` in order from `start`
/// (the pen's rest), in the lines' units.
pub fn travel(lines: &[Polyline], start: Point) -> (f64, f64) {
    let (mut down, mut up) = (0.0f64, 0.0f64);
    let mut at = start;
    for l in lines {
        if let (Some(&a), Some(&b)) = (l.first(), l.last()) {
            up += dist(at, a) as f64;
            down += l.windows(2).map(|w| dist(w[0], w[1]) as f64).sum::<f64>();
            at = b;
        }
    }
    (down, up)
}

/// How much work the ordering does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Order {
    /// The lines as the scene lists them.
    AsIs,
    /// Merged and in nearest-neighbour order.
    Greedy,
    /// Merged, nearest-neighbour, then improved by 2-opt.
    Optimized,
}

/// How near (in the lines' units) two ends must be to be merged.
pub const MERGE_GAP: f32 = 0.25;

/// The lines ordered to cut the pen's travel in the air, from `start`.
/// Cost: merging and the greedy order are about linear (a grid of ends);
/// each 2-opt pass is `lines × window`.
pub fn order(lines: Vec<Polyline>, start: Point, how: Order) -> Vec<Polyline> {
    if how == Order::AsIs {
        return lines;
    }
    let merged = merge(lines, MERGE_GAP);
    let mut ordered = greedy(merged, start);
    if how == Order::Optimized {
        two_opt(&mut ordered);
    }
    ordered
}

/// A grid of line ends for nearest-neighbour queries.
struct EndGrid {
    cell: f32,
    x0: f32,
    y0: f32,
    cols: usize,
    rows: usize,
    /// For each cell, the (line, which end) pairs in it.
    cells: Vec<Vec<(u32, bool)>>,
}

impl EndGrid {
    fn new(lines: &[Polyline], cell: f32) -> Self {
        let ends = lines.iter().flat_map(|l| [l[0], l[l.len() - 1]]);
        let (mut x0, mut y0, mut x1, mut y1) = (f32::MAX, f32::MAX, f32::MIN, f32::MIN);
        for p in ends {
            x0 = x0.min(p[0]);
            y0 = y0.min(p[1]);
            x1 = x1.max(p[0]);
            y1 = y1.max(p[1]);
        }
        if x0 > x1 {
            (x0, y0, x1, y1) = (0.0, 0.0, 0.0, 0.0);
        }
        let cell = cell.max(1e-3);
        let cols = (((x1 - x0) / cell) as usize + 1).min(4096);
        let rows = (((y1 - y0) / cell) as usize + 1).min(4096);
        let cell = ((x1 - x0) / cols as f32)
            .max((y1 - y0) / rows as f32)
            .max(cell);
        let mut g = EndGrid {
            cell,
            x0,
            y0,
            cols,
            rows,
            cells: vec![Vec::new(); cols * rows],
        };
        for (i, l) in lines.iter().enumerate() {
            g.insert(l[0], i as u32, false);
            g.insert(l[l.len() - 1], i as u32, true);
        }
        g
    }

    fn cell_of(&self, p: Point) -> (usize, usize) {
        let cx = ((p[0] - self.x0) / self.cell).max(0.0) as usize;
        let cy = ((p[1] - self.y0) / self.cell).max(0.0) as usize;
        (cx.min(self.cols - 1), cy.min(self.rows - 1))
    }

    fn insert(&mut self, p: Point, line: u32, end: bool) {
        let (cx, cy) = self.cell_of(p);
        self.cells[cy * self.cols + cx].push((line, end));
    }

    /// The nearest end to `p`, within `reach`, of a line that `alive`
    /// accepts, searching rings of cells outwards; `(line, is_last_end)`.
    fn nearest(
        &mut self,
        p: Point,
        lines: &[Polyline],
        alive: &[bool],
        reach: f32,
    ) -> Option<(usize, bool)> {
        let (cx, cy) = self.cell_of(p);
        let end_of = |(l, e): (u32, bool)| {
            let line = &lines[l as usize];
            if e {
                line[line.len() - 1]
            } else {
                line[0]
            }
        };
        let mut best: Option<((u32, bool), f32)> = None;
        let all = self.cols.max(self.rows);
        let max_ring = if reach.is_finite() {
            all.min((reach / self.cell).ceil() as usize + 1)
        } else {
            all
        };
        for ring in 0..=max_ring {
            // Once a candidate is nearer than anything this ring could hold,
            // stop.
            if let Some((_, d)) = best {
                if d < (ring as f32 - 1.0).max(0.0) * self.cell {
                    break;
                }
            }
            let (r, cols, rows) = (ring as isize, self.cols as isize, self.rows as isize);
            for y in (cy as isize - r)..=(cy as isize + r) {
                if y < 0 || y >= rows {
                    continue;
                }
                let on_edge = y == cy as isize - r || y == cy as isize + r;
                let xs: Vec<isize> = if on_edge {
                    ((cx as isize - r)..=(cx as isize + r)).collect()
                } else {
                    vec![cx as isize - r, cx as isize + r]
                };
                for x in xs {
                    if x < 0 || x >= cols {
                        continue;
                    }
                    let cell = &mut self.cells[y as usize * self.cols + x as usize];
                    // Drop the ends of lines already drawn as they are met.
                    cell.retain(|&(l, _)| alive[l as usize]);
                    for &e in cell.iter() {
                        let d = dist(p, end_of(e));
                        if best.is_none_or(|(_, bd)| d < bd) {
                            best = Some((e, d));
                        }
                    }
                }
            }
        }
        best.filter(|&(_, d)| d <= reach)
            .map(|((l, e), _)| (l as usize, e))
    }
}

/// Lines joined where an end of one meets an end of another (within
/// `gap`), reversing as needed, until no two meet. Closed lines are left
/// alone (their ends meet each other).
fn merge(lines: Vec<Polyline>, gap: f32) -> Vec<Polyline> {
    let mut lines: Vec<Polyline> = lines.into_iter().filter(|l| l.len() >= 2).collect();
    if lines.is_empty() {
        return lines;
    }
    let closed = |l: &Polyline| dist(l[0], l[l.len() - 1]) <= gap;
    let mut alive: Vec<bool> = vec![true; lines.len()];
    let mut grid = EndGrid::new(&lines, spread_cell(&lines).max(gap));
    let mut out = Vec::new();
    for i in 0..lines.len() {
        if !alive[i] {
            continue;
        }
        alive[i] = false;
        let mut line = std::mem::take(&mut lines[i]);
        if !closed(&line) {
            // Grow at the end, then at the start.
            for _ in 0..2 {
                loop {
                    let tail = line[line.len() - 1];
                    let Some((j, at_end)) = grid.nearest(tail, &lines, &alive, gap) else {
                        break;
                    };
                    if closed(&lines[j]) {
                        break;
                    }
                    alive[j] = false;
                    let mut next = std::mem::take(&mut lines[j]);
                    if at_end {
                        next.reverse();
                    }
                    line.extend(next.into_iter().skip(1));
                }
                line.reverse();
            }
        }
        out.push(line);
    }
    out
}

/// A grid cell size that puts about four line ends in a cell.
fn spread_cell(lines: &[Polyline]) -> f32 {
    let (mut x0, mut y0, mut x1, mut y1) = (f32::MAX, f32::MAX, f32::MIN, f32::MIN);
    for l in lines {
        for p in [l[0], l[l.len() - 1]] {
            x0 = x0.min(p[0]);
            y0 = y0.min(p[1]);
            x1 = x1.max(p[0]);
            y1 = y1.max(p[1]);
        }
    }
    let area = ((x1 - x0).max(1.0) * (y1 - y0).max(1.0)) as f64;
    ((4.0 * area / (2 * lines.len()).max(1) as f64).sqrt() as f32).max(1e-3)
}

/// The lines in nearest-neighbour order from `start`, each turned to begin
/// at the end nearest the pen.
fn greedy(mut lines: Vec<Polyline>, start: Point) -> Vec<Polyline> {
    let n = lines.len();
    if n == 0 {
        return lines;
    }
    let mut grid = EndGrid::new(&lines, spread_cell(&lines));
    let mut alive = vec![true; n];
    let mut out = Vec::with_capacity(n);
    let mut at = start;
    while let Some((i, at_end)) = grid.nearest(at, &lines, &alive, f32::INFINITY) {
        alive[i] = false;
        let mut l = std::mem::take(&mut lines[i]);
        if at_end {
            l.reverse();
        }
        at = l[l.len() - 1];
        out.push(l);
    }
    out
}

/// How many lines ahead a 2-opt move may reach.
const WINDOW: usize = 24;
/// The most 2-opt passes.
const PASSES: usize = 4;

/// Improves an order by 2-opt: reversing the run of lines `i+1 ..= j`
/// (their order and each one's direction) whenever that shortens the two
/// moves at its ends, for `j` up to [`WINDOW`] lines after `i`, until a
/// pass finds nothing or [`PASSES`] are done.
fn two_opt(lines: &mut [Polyline]) {
    let n = lines.len();
    if n < 3 {
        return;
    }
    let first = |l: &Polyline| l[0];
    let last = |l: &Polyline| l[l.len() - 1];
    for _ in 0..PASSES {
        let mut improved = false;
        for i in 0..n - 1 {
            let prev_end = last(&lines[i]);
            for j in i + 2..(i + 1 + WINDOW).min(n) {
                let (s, e) = (first(&lines[i + 1]), last(&lines[j]));
                let before = dist(prev_end, s)
                    + if j + 1 < n {
                        dist(e, first(&lines[j + 1]))
                    } else {
                        0.0
                    };
                let after = dist(prev_end, e)
                    + if j + 1 < n {
                        dist(s, first(&lines[j + 1]))
                    } else {
                        0.0
                    };
                if after + 1e-4 < before {
                    lines[i + 1..=j].reverse();
                    for l in &mut lines[i + 1..=j] {
                        l.reverse();
                    }
                    improved = true;
                }
            }
        }
        if !improved {
            break;
        }
    }
}

/// A sheet of paper and its margins, millimetres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Paper {
    /// Width, mm.
    pub width: f32,
    /// Height, mm.
    pub height: f32,
    /// The blank margin on every side, mm.
    pub margin: f32,
}

impl Paper {
    /// A sheet by name (`A3`, `A4`, `A5`, `Letter`, `Legal`, any case) or
    /// as `WxHmm`, in portrait orientation; `None` for anything else.
    pub fn parse(s: &str, margin: f32) -> Option<Paper> {
        let s = s.trim().to_ascii_lowercase();
        let (w, h) = match s.as_str() {
            "a3" => (297.0, 420.0),
            "a4" => (210.0, 297.0),
            "a5" => (148.0, 210.0),
            "letter" => (215.9, 279.4),
            "legal" => (215.9, 355.6),
            _ => {
                let dims = s.strip_suffix("mm")?;
                let (w, h) = dims.split_once('x')?;
                (w.trim().parse().ok()?, h.trim().parse().ok()?)
            }
        };
        let ok = |v: f32| v.is_finite() && v > 0.0 && v <= 10_000.0;
        (ok(w) && ok(h) && margin >= 0.0 && 2.0 * margin < w.min(h)).then_some(Paper {
            width: w,
            height: h,
            margin,
        })
    }

    /// The sheet turned to landscape when the picture is wider than tall.
    pub fn oriented_for(self, width: f32, height: f32) -> Paper {
        let landscape = width > height;
        let (a, b) = (self.width.min(self.height), self.width.max(self.height));
        Paper {
            width: if landscape { b } else { a },
            height: if landscape { a } else { b },
            ..self
        }
    }

    /// The scale (mm per picture pixel) and offset (mm) that fit a
    /// `width × height` picture inside the margins, centred.
    pub fn fit(&self, width: f32, height: f32) -> (f32, Point) {
        let (aw, ah) = (
            self.width - 2.0 * self.margin,
            self.height - 2.0 * self.margin,
        );
        let s = (aw / width.max(1.0)).min(ah / height.max(1.0));
        (
            s,
            [
                (self.width - s * width) / 2.0,
                (self.height - s * height) / 2.0,
            ],
        )
    }
}

/// A scene made ready for a pen plotter: the SVG and what the pens travel.
#[derive(Clone, Debug, PartialEq)]
pub struct Plot {
    /// The plotter SVG (see [`plotter_svg`]).
    pub svg: String,
    /// The sheet actually used (turned to landscape for a wide scene).
    pub paper: Paper,
    /// Number of pens (one per colour).
    pub pens: usize,
    /// Number of lines, all pens.
    pub lines: usize,
    /// Pen-down length, mm.
    pub down: f64,
    /// Pen-up travel, mm, each pen starting from the sheet's corner.
    pub up: f64,
}

/// The whole plotter job for a scene: its lines per pen, placed on
/// `paper` (turned to suit the scene), ordered `how` from the sheet's
/// corner, drawn `pen_mm` wide in the preview. Cost: that of [`order`].
pub fn plot(scene: &Scene, style: &Style, paper: &Paper, how: Order, pen_mm: f32) -> Plot {
    let paper = paper.oriented_for(scene.width as f32, scene.height as f32);
    let mut pens = place(&pen_lines(scene, style), scene.width, scene.height, &paper);
    let (mut down, mut up, mut lines) = (0.0, 0.0, 0);
    for pen in &mut pens {
        pen.lines = order(std::mem::take(&mut pen.lines), [0.0, 0.0], how);
        let (d, u) = travel(&pen.lines, [0.0, 0.0]);
        down += d;
        up += u;
        lines += pen.lines.len();
    }
    Plot {
        svg: plotter_svg(&pens, &paper, pen_mm),
        pens: pens.len(),
        paper,
        lines,
        down,
        up,
    }
}

/// The plotter SVG: the sheet in millimetres, one Inkscape layer per pen
/// (`inkscape:label="1 #1c1611"`, in pen order), each line a path of
/// straight segments to 0.01 mm, stroked `pen_mm` wide for the preview.
pub fn plotter_svg(pens: &[Pen], paper: &Paper, pen_mm: f32) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" \
         xmlns:inkscape=\"http://www.inkscape.org/namespaces/inkscape\" \
         width=\"{w}mm\" height=\"{h}mm\" viewBox=\"0 0 {w} {h}\">",
        w = mm(paper.width),
        h = mm(paper.height)
    );
    for (i, pen) in pens.iter().enumerate() {
        let [r, g, b] = pen.color;
        let hex = format!("#{r:02x}{g:02x}{b:02x}");
        let _ = writeln!(
            s,
            "<g inkscape:groupmode=\"layer\" inkscape:label=\"{} {}\" fill=\"none\" \
             stroke=\"{hex}\" stroke-width=\"{}\" stroke-linecap=\"round\" stroke-linejoin=\"round\">",
            i + 1,
            if pen.color == [0, 0, 0] { "black".to_owned() } else { hex.clone() },
            mm(pen_mm)
        );
        for l in &pen.lines {
            s.push_str("<path d=\"");
            for (k, p) in l.iter().enumerate() {
                s.push(if k == 0 { 'M' } else { 'L' });
                s.push_str(&mm(p[0]));
                s.push(' ');
                s.push_str(&mm(p[1]));
            }
            s.push_str("\"/>\n");
        }
        s.push_str("</g>\n");
    }
    s.push_str("</svg>\n");
    s
}

/// A length in mm with at most two decimals and no trailing zeros.
fn mm(v: f32) -> String {
    let r = (v as f64 * 100.0).round() / 100.0;
    let r = if r == 0.0 { 0.0 } else { r };
    let t = format!("{r:.2}");
    t.trim_end_matches('0').trim_end_matches('.').to_owned()
}

/// The pens' lines placed on the sheet (mm).
pub fn place(pens: &[Pen], width: u32, height: u32, paper: &Paper) -> Vec<Pen> {
    let (s, off) = paper.fit(width as f32, height as f32);
    pens.iter()
        .map(|p| Pen {
            color: p.color,
            lines: p
                .lines
                .iter()
                .map(|l| {
                    l.iter()
                        .map(|q| [off[0] + s * q[0], off[1] + s * q[1]])
                        .collect()
                })
                .collect(),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A grid of short horizontal dashes, shuffled.
    fn dashes(n: usize) -> Vec<Polyline> {
        let mut v: Vec<Polyline> = (0..n)
            .map(|i| {
                let (x, y) = ((i % 50) as f32 * 4.0, (i / 50) as f32 * 3.0);
                vec![[x, y], [x + 2.0, y]]
            })
            .collect();
        let mut s = 7u64;
        for i in (1..v.len()).rev() {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            v.swap(i, (s >> 33) as usize % (i + 1));
        }
        v
    }

    #[test]
    fn ordering_keeps_every_line_and_cuts_travel() {
        let lines = dashes(2000);
        let (down0, up0) = travel(&lines, [0.0, 0.0]);
        let greedy = order(lines.clone(), [0.0, 0.0], Order::Greedy);
        let best = order(lines.clone(), [0.0, 0.0], Order::Optimized);
        let (down1, up1) = travel(&greedy, [0.0, 0.0]);
        let (down2, up2) = travel(&best, [0.0, 0.0]);
        assert!((down0 - down1).abs() < 1e-3 && (down0 - down2).abs() < 1e-3);
        assert!(up1 < up0 / 10.0, "greedy {up1} vs as is {up0}");
        assert!(up2 <= up1, "2-opt {up2} vs greedy {up1}");
        // Every dash is still there, possibly reversed.
        let key = |l: &Polyline| {
            let (a, b) = (l[0], l[l.len() - 1]);
            let (a, b) = if (a[0], a[1]) <= (b[0], b[1]) {
                (a, b)
            } else {
                (b, a)
            };
            [
                a[0].to_bits(),
                a[1].to_bits(),
                b[0].to_bits(),
                b[1].to_bits(),
            ]
        };
        let mut k0: Vec<_> = lines.iter().map(key).collect();
        let mut k2: Vec<_> = best.iter().map(key).collect();
        k0.sort();
        k2.sort();
        assert_eq!(k0, k2);
    }

    #[test]
    fn lines_that_touch_merge_into_one() {
        let lines = vec![
            vec![[0.0, 0.0], [10.0, 0.0]],
            vec![[20.0, 0.0], [10.0, 0.0]],
            vec![[20.0, 0.1], [20.0, 10.0]],
            vec![[50.0, 50.0], [60.0, 50.0]],
        ];
        let m = merge(lines, MERGE_GAP);
        assert_eq!(m.len(), 2, "{m:?}");
        let long = m.iter().find(|l| l.len() > 2).unwrap();
        assert_eq!(long.len(), 4);
        let (down, _) = travel(&m, [0.0, 0.0]);
        assert!((down - 40.0).abs() < 0.2, "{down}");
    }

    #[test]
    fn paper_by_name_and_size_and_fit() {
        let a4 = Paper::parse("A4", 10.0).unwrap();
        assert_eq!((a4.width, a4.height), (210.0, 297.0));
        assert_eq!(Paper::parse("100x50mm", 5.0).unwrap().width, 100.0);
        assert!(Paper::parse("A9", 10.0).is_none());
        assert!(Paper::parse("100x50mm", 30.0).is_none(), "margins too wide");
        let l = a4.oriented_for(640.0, 360.0);
        assert_eq!((l.width, l.height), (297.0, 210.0));
        let (s, off) = l.fit(640.0, 360.0);
        assert!((s * 640.0 - 277.0).abs() < 1e-3 || (s * 360.0 - 190.0).abs() < 1e-3);
        assert!(off[0] >= 10.0 - 1e-3 && off[1] >= 10.0 - 1e-3);
        let svg = plotter_svg(
            &[Pen {
                color: [0, 0, 0],
                lines: vec![vec![[10.0, 10.0], [20.0, 10.5]]],
            }],
            &l,
            0.3,
        );
        assert!(svg.contains("width=\"297mm\"") && svg.contains("inkscape:label=\"1 black\""));
        assert!(svg.contains("M10 10L20 10.5"));
    }

    #[test]
    fn empty_and_degenerate_input() {
        assert!(order(Vec::new(), [0.0, 0.0], Order::Optimized).is_empty());
        let one = vec![vec![[1.0, 1.0], [1.0, 1.0]]];
        assert_eq!(order(one, [0.0, 0.0], Order::Optimized).len(), 1);
    }
}
