//! Outline tracing of the two-tone illustration: every ink region and every
//! hole in it as a closed polygon, ready for an even-odd fill.
//!
//! # Algorithm
//!
//! Ink regions are the 8-connected components of ink; their holes are the
//! 4-connected components of paper that do not reach the image border (the
//! dual connectivity, so that regions and holes nest as a tree). Everything
//! outside the image is paper.
//!
//! 1. **Labelling** (run-length union-find, O(pixels) time, O(runs)
//!    memory) gives every region and hole its pixel count.
//! 2. **Clean-up** with `min_area`: ink regions with fewer than `min_area`
//!    pixels become paper (speckles are dropped), then, on that image, holes
//!    with fewer than `min_area` paper pixels become ink (they are filled).
//!    The second step cannot create new small regions or holes, so the
//!    result is stable: cleaning it again changes nothing. See
//!    [`remove_small_regions`].
//! 3. **Crack following.** A *crack* is the unit edge between two 4-adjacent
//!    pixels (or a pixel and the outside) of different tone. Each crack is
//!    walked with ink on its right *as seen on screen* (`y` down). Arriving
//!    at a pixel corner, the walk turns left if the pixel ahead-left is ink,
//!    goes straight if only the one ahead-right is ink, and turns right
//!    otherwise. At a *saddle* corner (two ink pixels touching only
//!    diagonally) this turns towards the other ink pixel, joining the
//!    diagonal pair: ink is 8-connected, paper 4-connected, for outer and
//!    hole contours alike. Horizontal cracks are scanned row by row and each
//!    unvisited one starts a new contour; a bit per horizontal crack marks
//!    the visited ones (every closed crack path has a horizontal crack).
//! 4. **Staircase reduction** (as potrace does before its optimisation):
//!    the polygon through the midpoints of the cracks, with consecutive
//!    collinear midpoints merged, so straight runs and 45° staircases
//!    become single segments. Its vertices lie on the exact boundary and its
//!    edges within 0.5 px of it.
//!
//! # Coordinates and orientation
//!
//! Points are pixel-corner coordinates: pixel `(x, y)` covers
//! `[x, x+1] × [y, y+1]`, `x` right, `y` down. Outer boundaries have
//! **positive** shoelace area in these coordinates ([`signed_area`]), i.e.
//! they run clockwise on screen; holes have negative area (counter-clockwise
//! on screen). An island inside a hole is an outer contour of its own, so
//! an even-odd (or non-zero) fill of all contours reproduces the image.
//!
//! # Limits
//!
//! * The midpoint polygon is not the exact boundary: it cuts every corner by
//!   up to 0.5 px, so one-pixel features shrink (a lone pixel becomes a
//!   diamond of area ½, a diagonal pair of pixels a thin bar). Use
//!   [`trace_cracks`] where exactness matters.
//! * No curve fitting or corner detection is done; that is left to the
//!   caller.
//! * A saddle corner of an exact crack polygon is visited twice by the
//!   same contour (the polygon touches itself there), which is harmless for
//!   even-odd and non-zero fills.
//! * Coordinates are `f32`, exact for images up to 2²⁴ pixels on a side.
//! * Cost is O(pixels) for the labelling pass plus O(runs + cracks) for
//!   the rest, with one allocation per contour: fine for two-tone
//!   illustrations (a 1024² blobby image takes a few ms), slow-ish for
//!   noise, where every pixel may be a contour of its own (a 1024²
//!   checkerboard has half a million). Both are timed in
//!   `benches/outline.rs`.

use crate::raster::Bitmap;

/// A point in pixel-corner coordinates `[x, y]` (pixels, `y` down).
pub type Point = [f32; 2];

/// One closed boundary polygon: the outer boundary of an ink region or the
/// boundary of one of its holes.
#[derive(Clone, Debug, PartialEq)]
pub struct Contour {
    /// The vertices in walking order; the polygon closes from the last point
    /// back to the first, which is not repeated. At least three points.
    /// Outer boundaries have positive [`signed_area`], holes negative.
    pub points: Vec<Point>,
    /// Whether this is the boundary of a hole (a 4-connected paper region
    /// enclosed by ink) rather than the outer boundary of an ink region.
    pub hole: bool,
    /// Pixel count of the region this contour bounds, the number `min_area`
    /// is compared against: for an outer boundary the ink pixels of its
    /// 8-connected region (its holes and anything in them not counted), for
    /// a hole the paper pixels of the 4-connected hole (islands in it not
    /// counted). The number of pixels *enclosed* by the boundary, holes
    /// included, is instead `|signed_area|` of the [`trace_cracks`] polygon.
    pub area: usize,
}

/// The outlines of `bitmap` as crack-midpoint polygons (see the module
/// docs): one outer contour per ink region of at least `min_area` pixels,
/// and one hole contour per hole of at least `min_area` paper pixels
/// (smaller regions are dropped and smaller holes filled, as by
/// [`remove_small_regions`]). `min_area` 0 or 1 keeps everything.
///
/// Contours come in the row-major order of their topmost-leftmost crack, so
/// every contour comes after the one enclosing it (a region before its
/// holes, a hole before the islands in it). The result has the same
/// contours, in the same order with the same `hole` and `area`, as
/// [`trace_cracks`]. Every vertex lies on the exact boundary and every edge
/// within 0.5 px of it.
///
/// Cost: O(pixels) time; memory one bit per pixel plus the runs of the
/// image and the output (another image-sized copy only when `min_area`
/// actually removes something).
pub fn trace_outlines(bitmap: &Bitmap, min_area: usize) -> Vec<Contour> {
    trace(bitmap, min_area, Mode::Midpoints)
}

/// The exact outlines of `bitmap`: the same contours as [`trace_outlines`]
/// but with the crack polygon itself, whose vertices are the pixel corners
/// where the boundary turns (integer coordinates, axis-parallel edges, no
/// collinear vertices). Its even-odd fill is exactly the ink of
/// [`remove_small_regions`]`(bitmap, min_area)`. Cost: as
/// [`trace_outlines`].
pub fn trace_cracks(bitmap: &Bitmap, min_area: usize) -> Vec<Contour> {
    trace(bitmap, min_area, Mode::Cracks)
}

/// The image the tracers actually outline: `bitmap` with every ink region
/// (8-connected) of fewer than `min_area` pixels turned to paper, and then
/// every hole (4-connected paper not reaching the border) of fewer than
/// `min_area` pixels turned to ink. Holes are measured after the speckles
/// in them are gone. Cleaning the result again changes nothing.
/// Cost: O(pixels) time, one image-sized copy.
pub fn remove_small_regions(bitmap: &Bitmap, min_area: usize) -> Bitmap {
    match clean(bitmap, min_area).0 {
        Some(cleaned) => cleaned,
        None => bitmap.clone(),
    }
}

/// `bitmap` with every hole (4-connected paper not reaching the border) of
/// fewer than `min_area` pixels turned to ink, and nothing else changed.
/// Cost: O(pixels) time, one image-sized copy.
pub fn fill_small_holes(bitmap: &Bitmap, min_area: usize) -> Bitmap {
    match filled(&Labels::new(Runs::of(bitmap)), min_area) {
        Some(l) => l.runs.to_bitmap(),
        None => bitmap.clone(),
    }
}

/// The labels with every hole of fewer than `min_area` pixels made ink, or
/// `None` when there is none.
fn filled(labels: &Labels, min_area: usize) -> Option<Labels> {
    labels.recolour(
        |(ink, size, bg)| !ink && !bg && size < min_area,
        |(ink, size, bg)| ink || (!bg && size < min_area),
    )
}

/// Signed shoelace area of a closed polygon in square pixels: positive for
/// outer boundaries and negative for holes as returned here (clockwise on
/// screen with `y` down is positive). Fewer than three points give 0.
/// Cost: O(points).
pub fn signed_area(points: &[Point]) -> f64 {
    let n = points.len();
    if n < 3 {
        return 0.0;
    }
    let mut twice = 0.0f64;
    for i in 0..n {
        let [ax, ay] = points[i];
        let [bx, by] = points[(i + 1) % n];
        twice += ax as f64 * by as f64 - bx as f64 * ay as f64;
    }
    twice / 2.0
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Mode {
    Cracks,
    Midpoints,
}

/// Walking directions, clockwise on screen: a right turn is `+1`.
const EAST: u8 = 0;
const SOUTH: u8 = 1;
const WEST: u8 = 2;
const NORTH: u8 = 3;
const STEP: [(i64, i64); 4] = [(1, 0), (0, 1), (-1, 0), (0, -1)];
/// Offset from a corner `(x, y)` to the pixel ahead-left when walking in
/// direction `d`; the pixel ahead-right is `AHEAD_LEFT[(d + 1) % 4]`.
const AHEAD_LEFT: [(isize, isize); 4] = [(0, -1), (0, 0), (-1, 0), (-1, -1)];

/// The image as runs: maximal horizontal stretches of one tone. The runs of
/// a row alternate in tone and tile it; every row of a non-empty image has
/// at least one.
struct Runs {
    width: usize,
    /// Index of the first run of each row, and the total at the end
    /// (`height + 1` entries).
    row_start: Vec<usize>,
    /// First pixel of each run.
    x0: Vec<usize>,
    /// Tone of each run.
    ink: Vec<bool>,
}

impl Runs {
    /// Cost: one pass over the pixels, comparing 64 or 8 at a time where
    /// the tone does not change.
    fn of(bitmap: &Bitmap) -> Runs {
        let uniform64 = [[false; 64], [true; 64]];
        let uniform8 = [[false; 8], [true; 8]];
        let (w, h) = (bitmap.width(), bitmap.height());
        let mut runs = Runs {
            width: w,
            row_start: Vec::with_capacity(h + 1),
            x0: Vec::new(),
            ink: Vec::new(),
        };
        if w > 0 {
            for row in bitmap.as_slice().chunks_exact(w).take(h) {
                runs.row_start.push(runs.x0.len());
                let mut x = 0;
                while x < w {
                    let v = row[x];
                    runs.x0.push(x);
                    runs.ink.push(v);
                    x += 1;
                    while x + 64 <= w && row[x..x + 64] == uniform64[v as usize] {
                        x += 64;
                    }
                    while x + 8 <= w && row[x..x + 8] == uniform8[v as usize] {
                        x += 8;
                    }
                    while x < w && row[x] == v {
                        x += 1;
                    }
                }
            }
        }
        while runs.row_start.len() < h + 1 {
            runs.row_start.push(runs.x0.len());
        }
        runs
    }

    fn height(&self) -> usize {
        self.row_start.len() - 1
    }

    /// The runs of row `y`, as an index range.
    fn row(&self, y: usize) -> (usize, usize) {
        (self.row_start[y], self.row_start[y + 1])
    }

    /// One past the last pixel of run `r`, whose row's runs end before
    /// `row_end`.
    fn end(&self, r: usize, row_end: usize) -> usize {
        if r + 1 < row_end {
            self.x0[r + 1]
        } else {
            self.width
        }
    }

    /// The same image with run `r` given the tone `tone(r)`, adjacent runs
    /// of equal tone merged. Cost: O(runs).
    fn retone(&self, tone: impl Fn(usize) -> bool) -> Runs {
        let mut out = Runs {
            width: self.width,
            row_start: Vec::with_capacity(self.row_start.len()),
            x0: Vec::new(),
            ink: Vec::new(),
        };
        for y in 0..self.height() {
            let (b0, b1) = self.row(y);
            out.row_start.push(out.x0.len());
            for r in b0..b1 {
                let v = tone(r);
                if r == b0 || out.ink.last() != Some(&v) {
                    out.x0.push(self.x0[r]);
                    out.ink.push(v);
                }
            }
        }
        out.row_start.push(out.x0.len());
        out
    }

    /// The image as a bitmap. Cost: O(pixels), a zeroed allocation and a
    /// fill per ink run.
    fn to_bitmap(&self) -> Bitmap {
        let w = self.width;
        let mut out = Bitmap::new(w, self.height());
        let px = out.as_mut_slice();
        for y in 0..self.height() {
            let (b0, b1) = self.row(y);
            for r in (b0..b1).filter(|&r| self.ink[r]) {
                px[y * w + self.x0[r]..y * w + self.end(r, b1)].fill(true);
            }
        }
        out
    }
}

/// Connected components of the runs: ink 8-connected, paper 4-connected,
/// all paper reaching the border joined into the outside paper.
struct Labels {
    runs: Runs,
    /// Component (union-find root) of each run.
    comp: Vec<usize>,
    /// Pixel count per root, indexed like `comp`'s values.
    size: Vec<usize>,
    /// The root of the outside paper.
    background: usize,
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

fn union(parent: &mut [usize], a: usize, b: usize) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        parent[ra.max(rb)] = ra.min(rb);
    }
}

impl Labels {
    /// Cost: O(runs · α) with path halving.
    fn new(runs: Runs) -> Labels {
        let h = runs.height();
        let n = runs.x0.len();
        let bg = n;
        let ink = &runs.ink;
        let mut parent: Vec<usize> = (0..=n).collect();
        for y in 0..h {
            let (b0, b1) = runs.row(y);
            let border_row = y == 0 || y + 1 == h;
            for r in (b0..b1).filter(|&r| !ink[r] && (border_row || r == b0 || r + 1 == b1)) {
                union(&mut parent, r, bg);
            }
            if y == 0 {
                continue;
            }
            let (a0, a1) = runs.row(y - 1);
            let (mut i, mut j) = (a0, b0);
            // Invariant: runs i (row above) and j (this row) overlap.
            while i < a1 && j < b1 {
                if ink[i] == ink[j] {
                    union(&mut parent, i, j);
                }
                let (ei, ej) = (runs.end(i, a1), runs.end(j, b1));
                if ei < ej {
                    i += 1;
                } else if ej < ei {
                    j += 1;
                } else {
                    // Both rows change tone at the same x: a saddle if the
                    // tones differ; ink joins diagonally (8-connectivity).
                    if i + 1 < a1 && j + 1 < b1 {
                        if ink[i] && ink[j + 1] {
                            union(&mut parent, i, j + 1);
                        }
                        if ink[j] && ink[i + 1] {
                            union(&mut parent, j, i + 1);
                        }
                    }
                    i += 1;
                    j += 1;
                }
            }
        }
        let mut size = vec![0usize; n + 1];
        let mut comp = vec![0usize; n];
        for y in 0..h {
            let (b0, b1) = runs.row(y);
            for (r, c) in (b0..b1).zip(&mut comp[b0..b1]) {
                *c = find(&mut parent, r);
                size[*c] += runs.end(r, b1) - runs.x0[r];
            }
        }
        let background = find(&mut parent, bg);
        Labels {
            runs,
            comp,
            size,
            background,
        }
    }

    /// Pixel count of the component containing pixel `(x, y)`, 0 outside.
    fn size_at(&self, x: usize, y: usize) -> usize {
        if y >= self.runs.height() || x >= self.runs.width {
            return 0;
        }
        let (b0, b1) = self.runs.row(y);
        let k = self.runs.x0[b0..b1].partition_point(|&s| s <= x);
        if k == 0 {
            return 0;
        }
        self.size[self.comp[b0 + k - 1]]
    }

    /// Tone, component size and whether the component is the outside
    /// paper, of run `r`.
    fn class(&self, r: usize) -> (bool, usize, bool) {
        let c = self.comp[r];
        (self.runs.ink[r], self.size[c], c == self.background)
    }

    /// Whether some run's class satisfies `pred`; if so, the runs
    /// relabelled with tones `tone(class)`.
    fn recolour(
        &self,
        pred: impl Fn((bool, usize, bool)) -> bool,
        tone: impl Fn((bool, usize, bool)) -> bool,
    ) -> Option<Labels> {
        if !(0..self.comp.len()).any(|r| pred(self.class(r))) {
            return None;
        }
        Some(Labels::new(self.runs.retone(|r| tone(self.class(r)))))
    }
}

/// Applies the `min_area` clean-up; returns the cleaned image (`None` when
/// nothing changed) and the labels of the image to trace.
fn clean(bitmap: &Bitmap, min_area: usize) -> (Option<Bitmap>, Labels) {
    let mut labels = Labels::new(Runs::of(bitmap));
    if min_area <= 1 {
        return (None, labels);
    }
    let mut changed = false;
    // Speckles first, then holes in what is left.
    if let Some(l) = labels.recolour(
        |(ink, size, _)| ink && size < min_area,
        |(ink, size, _)| ink && size >= min_area,
    ) {
        labels = l;
        changed = true;
    }
    if let Some(l) = filled(&labels, min_area) {
        labels = l;
        changed = true;
    }
    let cleaned = changed.then(|| labels.runs.to_bitmap());
    (cleaned, labels)
}

fn trace(bitmap: &Bitmap, min_area: usize, mode: Mode) -> Vec<Contour> {
    let (w, h) = (bitmap.width(), bitmap.height());
    let mut out = Vec::new();
    if w == 0 || h == 0 {
        return out;
    }
    let (cleaned, labels) = clean(bitmap, min_area);
    let img = cleaned.as_ref().unwrap_or(bitmap);
    let runs = &labels.runs;
    let mut visited = vec![0u64; ((h + 1) * w).div_ceil(64)];
    let mut dirs: Vec<u8> = Vec::new();
    let mut scratch: Vec<[i64; 2]> = Vec::new();
    // The horizontal cracks of line y lie between rows y - 1 and y, where
    // the tones of the two rows' runs differ; rows outside are paper.
    for y in 0..=h {
        let (mut i, ie) = if y > 0 { runs.row(y - 1) } else { (0, 0) };
        let (mut j, je) = if y < h { runs.row(y) } else { (0, 0) };
        let mut x = 0;
        while x < w {
            let (above, ea) = if i < ie {
                (runs.ink[i], runs.end(i, ie))
            } else {
                (false, w)
            };
            let (below, eb) = if j < je {
                (runs.ink[j], runs.end(j, je))
            } else {
                (false, w)
            };
            let e = ea.min(eb);
            if above != below {
                for cx in x..e {
                    let idx = y * w + cx;
                    if visited[idx / 64] & (1 << (idx % 64)) != 0 {
                        continue;
                    }
                    // Ink on the right: eastwards over ink, westwards under
                    // it. The first crack met of a hole has ink above.
                    let (start, d0) = if below {
                        ((cx, y), EAST)
                    } else {
                        ((cx + 1, y), WEST)
                    };
                    walk(img, start, d0, &mut visited, &mut dirs);
                    let points = polygon(start, &dirs, mode, &mut scratch);
                    if points.len() >= 3 {
                        out.push(Contour {
                            points,
                            hole: !below,
                            area: labels.size_at(cx, y),
                        });
                    }
                }
            }
            if ea == e {
                i += 1;
            }
            if eb == e {
                j += 1;
            }
            x = e;
        }
    }
    out
}

/// Follows the crack path from corner `start` in direction `d0` until it
/// closes, recording one direction per crack in `dirs` and marking the
/// horizontal cracks in `visited`.
fn walk(img: &Bitmap, start: (usize, usize), d0: u8, visited: &mut [u64], dirs: &mut Vec<u8>) {
    let w = img.width();
    let limit = 2 * (img.width() + 1) * (img.height() + 1);
    dirs.clear();
    let (sx, sy) = (start.0 as isize, start.1 as isize);
    let (mut x, mut y) = (sx, sy);
    let mut d = d0;
    let mut mark = |cx: isize, cy: isize| {
        let i = cy as usize * w + cx as usize;
        visited[i / 64] |= 1 << (i % 64);
    };
    loop {
        dirs.push(d);
        match d {
            EAST => {
                mark(x, y);
                x += 1;
            }
            SOUTH => y += 1,
            WEST => {
                x -= 1;
                mark(x, y);
            }
            _ => {
                debug_assert_eq!(d, NORTH);
                y -= 1;
            }
        }
        let (lx, ly) = AHEAD_LEFT[d as usize];
        let (rx, ry) = AHEAD_LEFT[(d as usize + 1) % 4];
        let next = if img.get_or_paper(x + lx, y + ly) {
            (d + 3) % 4
        } else if img.get_or_paper(x + rx, y + ry) {
            d
        } else {
            (d + 1) % 4
        };
        if (x, y) == (sx, sy) && next == d0 {
            break;
        }
        d = next;
        if dirs.len() > limit {
            debug_assert!(false, "crack walk did not close");
            break;
        }
    }
}

/// Builds the crack or midpoint polygon of a closed crack path.
fn polygon(start: (usize, usize), dirs: &[u8], mode: Mode, pts: &mut Vec<[i64; 2]>) -> Vec<Point> {
    let n = dirs.len();
    pts.clear();
    // Start at a corner, where the direction changes.
    let Some(i0) = (0..n).find(|&i| dirs[i] != dirs[(i + n - 1) % n]) else {
        return Vec::new();
    };
    let (mut x, mut y) = (start.0 as i64, start.1 as i64);
    for &d in &dirs[..i0] {
        x += STEP[d as usize].0;
        y += STEP[d as usize].1;
    }
    let mut k = 0;
    while k < n {
        let d = dirs[(i0 + k) % n];
        let mut len = 1;
        while k + len < n && dirs[(i0 + k + len) % n] == d {
            len += 1;
        }
        let (ux, uy) = STEP[d as usize];
        match mode {
            Mode::Cracks => pts.push([x, y]),
            Mode::Midpoints => {
                // Doubled coordinates keep the midpoints integral.
                push_merged(pts, [2 * x + ux, 2 * y + uy]);
                if len > 1 {
                    let l = 2 * len as i64 - 1;
                    push_merged(pts, [2 * x + l * ux, 2 * y + l * uy]);
                }
            }
        }
        x += len as i64 * ux;
        y += len as i64 * uy;
        k += len;
    }
    let scale = match mode {
        Mode::Cracks => 1.0,
        Mode::Midpoints => 0.5,
    };
    let s = close_merged(pts);
    pts[s..]
        .iter()
        .map(|&[x, y]| [x as f32 * scale, y as f32 * scale])
        .collect()
}

/// Whether `b` lies on the segment from `a` to `c`, strictly between them,
/// walking forward (so `b` is a removable collinear vertex).
fn collinear_forward(a: [i64; 2], b: [i64; 2], c: [i64; 2]) -> bool {
    let (ux, uy) = (b[0] - a[0], b[1] - a[1]);
    let (vx, vy) = (c[0] - b[0], c[1] - b[1]);
    ux * vy - uy * vx == 0 && ux * vx + uy * vy > 0
}

fn push_merged(pts: &mut Vec<[i64; 2]>, p: [i64; 2]) {
    while pts.len() >= 2 && collinear_forward(pts[pts.len() - 2], pts[pts.len() - 1], p) {
        pts.pop();
    }
    pts.push(p);
}

/// Merges collinear vertices across the seam of a closed polygon; returns
/// the index of the first vertex to keep.
fn close_merged(pts: &mut Vec<[i64; 2]>) -> usize {
    let mut s = 0;
    while pts.len() - s >= 3 {
        let n = pts.len();
        if collinear_forward(pts[n - 2], pts[n - 1], pts[s]) {
            pts.pop();
        } else if collinear_forward(pts[n - 1], pts[s], pts[s + 1]) {
            s += 1;
        } else {
            break;
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Even-odd fill of all contours, sampled at pixel centres.
    fn fill(contours: &[Contour], w: usize, h: usize) -> Bitmap {
        Bitmap::from_fn(w, h, |x, y| {
            let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
            let mut inside = false;
            for c in contours {
                let n = c.points.len();
                for i in 0..n {
                    let [ax, ay] = c.points[i].map(f64::from);
                    let [bx, by] = c.points[(i + 1) % n].map(f64::from);
                    if (ay > py) != (by > py) && px < ax + (py - ay) * (bx - ax) / (by - ay) {
                        inside = !inside;
                    }
                }
            }
            inside
        })
    }

    fn dist_to_segment(p: Point, a: Point, b: Point) -> f64 {
        let [px, py] = p.map(f64::from);
        let [ax, ay] = a.map(f64::from);
        let [bx, by] = b.map(f64::from);
        let (dx, dy) = (bx - ax, by - ay);
        let l2 = dx * dx + dy * dy;
        let t = if l2 > 0.0 {
            (((px - ax) * dx + (py - ay) * dy) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        ((px - ax - t * dx).powi(2) + (py - ay - t * dy).powi(2)).sqrt()
    }

    fn dist_to_polygon(p: Point, poly: &[Point]) -> f64 {
        let n = poly.len();
        (0..n)
            .map(|i| dist_to_segment(p, poly[i], poly[(i + 1) % n]))
            .fold(f64::INFINITY, f64::min)
    }

    fn bitmap(rows: &[&str]) -> Bitmap {
        let h = rows.len();
        let w = rows.first().map_or(0, |r| r.len());
        Bitmap::from_fn(w, h, |x, y| rows[y].as_bytes()[x] == b'#')
    }

    /// Checks the invariants shared by all results; returns the contours.
    fn check(b: &Bitmap, min_area: usize) -> Vec<Contour> {
        let cracks = trace_cracks(b, min_area);
        let mids = trace_outlines(b, min_area);
        assert_eq!(cracks.len(), mids.len());
        for (c, m) in cracks.iter().zip(&mids) {
            assert_eq!((c.hole, c.area), (m.hole, m.area));
            assert!(c.area >= min_area.max(1));
            let (ac, am) = (signed_area(&c.points), signed_area(&m.points));
            assert_eq!(ac > 0.0, !c.hole, "orientation of {c:?}");
            assert_eq!(am > 0.0, !m.hole, "orientation of {m:?}");
            assert_eq!(ac.fract(), 0.0);
            // Exact polygon: integer corners, axis-parallel, turning at each.
            let n = c.points.len();
            for i in 0..n {
                let (p, q, r) = (c.points[i], c.points[(i + 1) % n], c.points[(i + 2) % n]);
                assert!(p[0].fract() == 0.0 && p[1].fract() == 0.0);
                assert!((p[0] == q[0]) != (p[1] == q[1]));
                assert!((p[0] == q[0]) != (q[0] == r[0]));
            }
        }
        let cleaned = remove_small_regions(b, min_area);
        assert_eq!(fill(&cracks, b.width(), b.height()), cleaned);
        cracks
    }

    fn square(x0: f32, y0: f32, x1: f32, y1: f32) -> Vec<Point> {
        vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
    }

    #[test]
    fn single_pixel() {
        let b = Bitmap::from_fn(1, 1, |_, _| true);
        let c = check(&b, 0);
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].points, square(0.0, 0.0, 1.0, 1.0));
        assert_eq!((c[0].hole, c[0].area), (false, 1));
        assert_eq!(signed_area(&c[0].points), 1.0);
        let m = trace_outlines(&b, 0);
        assert_eq!(
            m[0].points,
            vec![[0.5, 0.0], [1.0, 0.5], [0.5, 1.0], [0.0, 0.5]]
        );
        assert_eq!(signed_area(&m[0].points), 0.5);

        let b = bitmap(&["...", ".#.", "..."]);
        let c = check(&b, 1);
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].points, square(1.0, 1.0, 2.0, 2.0));
    }

    #[test]
    fn square_with_one_pixel_hole() {
        let b = bitmap(&["###", "#.#", "###"]);
        let c = check(&b, 0);
        assert_eq!(c.len(), 2);
        assert_eq!((c[0].hole, c[0].area), (false, 8));
        assert_eq!(c[0].points, square(0.0, 0.0, 3.0, 3.0));
        assert_eq!(signed_area(&c[0].points), 9.0);
        assert_eq!((c[1].hole, c[1].area), (true, 1));
        assert_eq!(signed_area(&c[1].points), -1.0);
        let mut hole = c[1].points.clone();
        hole.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(hole, vec![[1.0, 1.0], [1.0, 2.0], [2.0, 1.0], [2.0, 2.0]]);
    }

    #[test]
    fn diagonal_pixels_are_one_region() {
        for b in [bitmap(&["#.", ".#"]), bitmap(&[".#", "#."])] {
            let c = check(&b, 0);
            assert_eq!(c.len(), 1);
            assert_eq!((c[0].hole, c[0].area), (false, 2));
            assert_eq!(c[0].points.len(), 8);
            assert_eq!(signed_area(&c[0].points), 2.0);
            // The midpoint polygon is a bar along the diagonal.
            let m = trace_outlines(&b, 0);
            assert_eq!(m[0].points.len(), 4);
            assert!((signed_area(&m[0].points) - 1.5).abs() < 1e-9);
        }
        // Paper is 4-connected: a diagonal gap in ink does not join paper.
        let b = bitmap(&["###", "#.#", "##.", "###"]);
        let c = check(&b, 0);
        let b2 = bitmap(&["####", "#.##", "##.#", "####"]);
        let c2 = check(&b2, 0);
        // (2, 2) reaches the border, (1, 1) does not: it is a hole.
        assert_eq!(c.len(), 2);
        assert_eq!((c[1].hole, c[1].area), (true, 1));
        assert_eq!(c2.iter().filter(|c| c.hole).count(), 2);
    }

    #[test]
    fn checkerboard_is_one_region() {
        let b = Bitmap::from_fn(4, 4, |x, y| (x + y) % 2 == 0);
        assert_eq!(b.count_components8(), 1);
        let c = check(&b, 0);
        assert_eq!(c.iter().filter(|c| !c.hole).count(), 1);
        assert_eq!(c[0].area, 8);
        // The two interior paper pixels are 4-isolated holes.
        assert_eq!(c.iter().filter(|c| c.hole).count(), 2);
        assert!(c.iter().filter(|c| c.hole).all(|c| c.area == 1));
        let b = Bitmap::from_fn(4, 4, |x, y| (x + y) % 2 == 1);
        let c = check(&b, 0);
        assert_eq!(c.iter().filter(|c| !c.hole).count(), 1);
    }

    #[test]
    fn ring_with_island_nests() {
        let b = bitmap(&[
            ".......", ".#####.", ".#...#.", ".#.#.#.", ".#...#.", ".#####.", ".......",
        ]);
        let c = check(&b, 0);
        assert_eq!(c.len(), 3);
        assert_eq!((c[0].hole, c[0].area), (false, 16));
        assert_eq!((c[1].hole, c[1].area), (true, 8));
        assert_eq!((c[2].hole, c[2].area), (false, 1));
        assert_eq!(signed_area(&c[0].points), 25.0);
        assert_eq!(signed_area(&c[1].points), -9.0);
        assert_eq!(c[2].points, square(3.0, 3.0, 4.0, 4.0));
        // min_area 2 drops the island first, so the hole has 9 pixels; 10
        // then fills that hole too.
        let f = check(&b, 2);
        let summary: Vec<_> = f.iter().map(|c| (c.hole, c.area)).collect();
        assert_eq!(summary, vec![(false, 16), (true, 9)]);
        let f = check(&b, 10);
        assert_eq!(f.len(), 1);
        assert_eq!((f[0].hole, f[0].area), (false, 25));
    }

    /// Two speckles, a ring with a 2-pixel hole and a ring round an island.
    fn holes_and_speckles() -> Bitmap {
        bitmap(&[
            "#.........",
            "...####...",
            "...#..#...",
            "...####...",
            "..........",
            "..#####..#",
            "..#...#...",
            "..#.#.#...",
            "..#...#...",
            "..#####...",
        ])
    }

    #[test]
    fn min_area_drops_speckles_and_fills_small_holes() {
        let b = holes_and_speckles();
        let all = check(&b, 0);
        assert_eq!(all.len(), 7);
        // min_area 2: the corner speckles go, and so does the island, whose
        // hole grows to 9 pixels.
        let c = check(&b, 2);
        let summary: Vec<_> = c.iter().map(|c| (c.hole, c.area)).collect();
        assert_eq!(
            summary,
            vec![(false, 10), (true, 2), (false, 16), (true, 9)]
        );
        // min_area 3: the 2-pixel hole is filled.
        let c = check(&b, 3);
        let summary: Vec<_> = c.iter().map(|c| (c.hole, c.area)).collect();
        assert_eq!(summary, vec![(false, 12), (false, 16), (true, 9)]);
        assert_eq!(c[0].points, square(3.0, 1.0, 7.0, 4.0));
        // min_area 13: the small block goes; the 9-pixel hole is filled.
        let c = check(&b, 13);
        let summary: Vec<_> = c.iter().map(|c| (c.hole, c.area)).collect();
        assert_eq!(summary, vec![(false, 25)]);
        // Larger than everything: nothing left.
        assert!(check(&b, 26).is_empty());
    }

    #[test]
    fn filling_small_holes_keeps_speckles_and_open_paper() {
        let b = holes_and_speckles();
        // Below 3: the 2-pixel hole is filled; the 8-pixel hole (the
        // island is ink and stays), the speckles and the paper reaching
        // the border stay.
        let f = fill_small_holes(&b, 3);
        let mut want = b.clone();
        want.set(4, 2, true);
        want.set(5, 2, true);
        assert_eq!(f, want);
        assert_eq!(fill_small_holes(&f, 3), f);
        // Below 9: the ring around the island is filled too.
        let g = fill_small_holes(&b, 9);
        assert!((3..6).all(|x| g.get(x, 6) && g.get(x, 8)));
        assert!(g.get(0, 0) && !g.get(9, 9));
        // Nothing to fill: the same image.
        assert_eq!(fill_small_holes(&b, 1), b);
    }

    #[test]
    fn degenerate_images() {
        for (w, h) in [(0, 0), (0, 5), (5, 0), (1, 1), (3, 2)] {
            assert!(trace_outlines(&Bitmap::new(w, h), 0).is_empty());
            assert!(trace_cracks(&Bitmap::new(w, h), 3).is_empty());
        }
        let b = Bitmap::from_fn(5, 4, |_, _| true);
        let c = check(&b, 0);
        assert_eq!(c.len(), 1);
        assert_eq!((c[0].hole, c[0].area), (false, 20));
        assert_eq!(c[0].points, square(0.0, 0.0, 5.0, 4.0));
        assert_eq!(trace_outlines(&b, 20).len(), 1);
        assert!(trace_outlines(&b, 21).is_empty());
        // A one-pixel-wide ring along the image border.
        let b = Bitmap::from_fn(6, 5, |x, y| x == 0 || y == 0 || x == 5 || y == 4);
        let c = check(&b, 0);
        assert_eq!(c.len(), 2);
        assert_eq!((c[0].hole, c[0].area), (false, 18));
        assert_eq!((c[1].hole, c[1].area), (true, 12));
        assert_eq!(signed_area(&c[1].points), -12.0);
        assert_eq!(check(&b, 13).len(), 1);
        // Single rows and columns.
        let b = Bitmap::from_fn(7, 1, |x, _| x % 3 != 1);
        assert_eq!(check(&b, 0).len(), 3);
        let b = Bitmap::from_fn(1, 7, |_, y| y % 3 != 1);
        assert_eq!(check(&b, 2).len(), 2);
    }

    #[test]
    fn staircases_become_straight_segments() {
        let n = 32;
        let b = Bitmap::from_fn(n, n, |x, y| x <= y);
        let c = check(&b, 0);
        assert_eq!(c.len(), 1);
        assert!(c[0].points.len() > 2 * n);
        let m = trace_outlines(&b, 0);
        assert_eq!(m[0].points.len(), 6, "{:?}", m[0].points);
        // No unit axis steps are left anywhere.
        let p = &m[0].points;
        for i in 0..p.len() {
            let (a, b) = (p[i], p[(i + 1) % p.len()]);
            let (dx, dy) = ((b[0] - a[0]).abs(), (b[1] - a[1]).abs());
            assert!(!((dx == 0.0 && dy == 1.0) || (dx == 1.0 && dy == 0.0)));
        }
    }

    /// A deterministic xorshift generator for test images.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f32 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 40) as f32 / (1u64 << 24) as f32
        }
    }

    /// A blobby two-tone image: thresholded bilinear value noise of two
    /// octaves (cells of `cell` and `cell / 4` pixels).
    fn blobby(w: usize, h: usize, cell: usize, seed: u64) -> Bitmap {
        let mut rng = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
        let octave = |rng: &mut Rng, cell: usize| {
            let (gw, gh) = (w / cell + 2, h / cell + 2);
            let grid: Vec<f32> = (0..gw * gh).map(|_| rng.next()).collect();
            move |x: usize, y: usize| {
                let (fx, fy) = (x as f32 / cell as f32, y as f32 / cell as f32);
                let (ix, iy) = (fx as usize, fy as usize);
                let (tx, ty) = (fx - ix as f32, fy - iy as f32);
                let g = |i: usize, j: usize| grid[j * gw + i];
                let top = g(ix, iy) * (1.0 - tx) + g(ix + 1, iy) * tx;
                let bot = g(ix, iy + 1) * (1.0 - tx) + g(ix + 1, iy + 1) * tx;
                top * (1.0 - ty) + bot * ty
            }
        };
        let coarse = octave(&mut rng, cell.max(1));
        let fine = octave(&mut rng, (cell / 4).max(1));
        Bitmap::from_fn(w, h, |x, y| coarse(x, y) + 0.3 * fine(x, y) > 0.65)
    }

    fn tiny_skia_fill(contours: &[Contour], w: usize, h: usize) -> Bitmap {
        use tiny_skia::{FillRule, Paint, PathBuilder, Pixmap, Transform};
        let mut pixmap = Pixmap::new(w as u32, h as u32).unwrap();
        let mut pb = PathBuilder::new();
        for c in contours {
            pb.move_to(c.points[0][0], c.points[0][1]);
            for p in &c.points[1..] {
                pb.line_to(p[0], p[1]);
            }
            pb.close();
        }
        if let Some(path) = pb.finish() {
            let mut paint = Paint::default();
            paint.set_color_rgba8(0, 0, 0, 255);
            paint.anti_alias = false;
            pixmap.fill_path(
                &path,
                &paint,
                FillRule::EvenOdd,
                Transform::identity(),
                None,
            );
        }
        let px = pixmap.pixels();
        Bitmap::from_fn(w, h, |x, y| px[y * w + x].alpha() > 127)
    }

    fn agreement(a: &Bitmap, b: &Bitmap) -> f64 {
        let same = a
            .as_slice()
            .iter()
            .zip(b.as_slice())
            .filter(|(p, q)| p == q)
            .count();
        same as f64 / a.as_slice().len().max(1) as f64
    }

    fn random_bitmap() -> impl Strategy<Value = Bitmap> {
        (0usize..=24, 0usize..=24).prop_flat_map(|(w, h)| {
            proptest::collection::vec(any::<bool>(), w * h)
                .prop_map(move |bits| Bitmap::from_fn(w, h, |x, y| bits[y * w + x]))
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        #[test]
        fn crack_polygons_fill_exactly(b in random_bitmap()) {
            let c = check(&b, 0);
            prop_assert_eq!(c.iter().filter(|c| !c.hole).count(), b.count_components8());
            let ink: usize = c.iter().filter(|c| !c.hole).map(|c| c.area).sum();
            prop_assert_eq!(ink, b.count_ink());
            // Enclosed pixels of an outer contour = its ink + its holes'
            // enclosed pixels (checked in total).
            let outer: f64 = c.iter().filter(|c| !c.hole).map(|c| signed_area(&c.points)).sum();
            let holes: f64 = c.iter().filter(|c| c.hole).map(|c| signed_area(&c.points)).sum();
            prop_assert_eq!((outer + holes) as usize, b.count_ink());
        }

        #[test]
        fn min_area_cleaning_is_stable(b in random_bitmap(), k in 0usize..8) {
            let c = check(&b, k);
            let cleaned = remove_small_regions(&b, k);
            if k <= 1 {
                prop_assert_eq!(&cleaned, &b);
            }
            prop_assert_eq!(&remove_small_regions(&cleaned, k), &cleaned);
            prop_assert_eq!(&trace_cracks(&cleaned, 0), &c);
            prop_assert_eq!(&trace_outlines(&cleaned, k), &trace_outlines(&b, k));
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        #[test]
        fn midpoint_polygons_are_close(seed in any::<u64>(), cell in 6usize..20) {
            let (w, h) = (64, 64);
            let b = blobby(w, h, cell, seed);
            let cracks = check(&b, 0);
            let mids = trace_outlines(&b, 0);
            let own = agreement(&fill(&mids, w, h), &b);
            prop_assert!(own >= 0.98, "own fill agreement {}", own);
            let skia = agreement(&tiny_skia_fill(&mids, w, h), &b);
            prop_assert!(skia >= 0.98, "tiny-skia agreement {}", skia);
            for (c, m) in cracks.iter().zip(&mids) {
                prop_assert!(m.points.len() <= 2 * c.points.len());
                for &p in &m.points {
                    prop_assert!(dist_to_polygon(p, &c.points) < 1e-6);
                }
                // Edges stay within half a pixel of the exact boundary ...
                let n = m.points.len();
                for i in 0..n {
                    let (a, q) = (m.points[i], m.points[(i + 1) % n]);
                    for t in 0..=8 {
                        let t = t as f32 / 8.0;
                        let s = [a[0] + t * (q[0] - a[0]), a[1] + t * (q[1] - a[1])];
                        prop_assert!(dist_to_polygon(s, &c.points) <= 0.5 + 1e-6);
                    }
                }
                // ... and the exact corners within half a pixel of them.
                for &p in &c.points {
                    prop_assert!(dist_to_polygon(p, &m.points) <= 0.5 + 1e-6);
                }
            }
        }
    }

    /// The cracks between pixels of different tone (the outside is paper):
    /// each lies on exactly one contour, with its ink on the right.
    fn tone_cracks(b: &Bitmap) -> usize {
        let (w, h) = (b.width() as isize, b.height() as isize);
        let mut n = 0;
        for y in 0..=h {
            for x in 0..=w {
                let here = b.get_or_paper(x, y);
                n += usize::from(here != b.get_or_paper(x - 1, y));
                n += usize::from(here != b.get_or_paper(x, y - 1));
            }
        }
        n
    }

    /// Perimeter of a crack polygon: the number of cracks it walks.
    fn perimeter(points: &[Point]) -> usize {
        let n = points.len();
        (0..n)
            .map(|i| {
                let (a, b) = (points[i], points[(i + 1) % n]);
                ((b[0] - a[0]).abs() + (b[1] - a[1]).abs()) as usize
            })
            .sum()
    }

    /// Tracing walks every crack once: the contours' perimeters add up to
    /// the image's cracks, and no contour is walked twice, so the work and
    /// the output are linear in the pixels even for the worst case.
    #[test]
    fn every_crack_is_walked_once() {
        for n in [2, 16, 64, 256] {
            // Every paper pixel off the border is a hole: the most contours
            // a two-tone image can have.
            let b = Bitmap::from_fn(n, n, |x, y| (x + y) % 2 == 0);
            let c = trace_cracks(&b, 0);
            assert_eq!(c.len(), 1 + (n - 2) * (n - 2) / 2, "{n}×{n} checkerboard");
            assert!(c[1..].iter().all(|c| c.hole && c.points.len() == 4));
            let walked: usize = c.iter().map(|c| perimeter(&c.points)).sum();
            assert_eq!(walked, 2 * n * n, "{n}×{n} checkerboard");
            assert_eq!(walked, tone_cracks(&b));
            let m = trace_outlines(&b, 0);
            assert_eq!(m.len(), c.len());
            let points: usize = m.iter().map(|c| c.points.len()).sum();
            assert!(points <= walked, "{points} midpoints for {walked} cracks");
        }
        for seed in 0..8 {
            let b = blobby(256, 256, 24, seed);
            let walked: usize = trace_cracks(&b, 0)
                .iter()
                .map(|c| perimeter(&c.points))
                .sum();
            assert_eq!(walked, tone_cracks(&b), "blobby seed {seed}");
        }
    }
}
