//! Tracking a skeleton into chains of pixels: the raw record of feature
//! lines ("FLRec" in the paper) before any smoothing or vectorisation.
//!
//! A skeleton pixel with one ink 8-neighbour is an *endpoint*, one with
//! three or more is a *junction pixel*. On an 8-connected skeleton junction
//! pixels come in small clusters (a "T" whose stem meets the bar squarely
//! has four), so tracking treats each 8-connected cluster of junction
//! pixels as one junction:
//! * a cluster from which fewer than three branches leave is not a
//!   junction at all — it is the corner of a staircase or a right-angle
//!   bend, whose pixels are walked through like any line pixel;
//! * otherwise one pixel of the cluster, its *hub* (the most central one),
//!   is where walks stop, and a walk that reaches another pixel of a
//!   cluster whose hub is already taken stops there, so branches meeting at
//!   a junction become separate lines instead of running through it.

use crate::raster::Bitmap;
use std::collections::HashMap;

/// A chain of 8-adjacent skeleton pixels in window-local pixel coordinates
/// `(x, y)`, `y` down.
///
/// Consecutive points are 8-adjacent (Chebyshev distance 1). When `closed`
/// the last point is also adjacent to the first, which is not repeated.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Chain {
    /// The pixels in walking order; at least two.
    pub points: Vec<(u32, u32)>,
    /// Whether the chain is a loop (its last point touches its first).
    pub closed: bool,
}

/// Everything tracked from one skeleton: every ink pixel appears exactly
/// once, either in one of `lines` or in `dots`.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Tracks {
    /// Chains of two or more pixels, in the order they were found:
    /// lines from endpoints (row-major order of the endpoints) and from
    /// junctions, then closed loops, then leftovers.
    pub lines: Vec<Chain>,
    /// Pixels that belong to no chain — isolated pixels and single-pixel
    /// leftovers beside junctions — in row-major order.
    pub dots: Vec<(u32, u32)>,
}

/// Euclidean length of a chain in pixels: the sum of the distances between
/// consecutive points (1 per axial step, √2 per diagonal step), plus the
/// closing segment from the last point back to the first when `closed`.
///
/// Points need not be adjacent; any gap counts as a straight segment.
/// Fewer than two points have length 0. Cost: O(points).
pub fn chain_length(points: &[(u32, u32)], closed: bool) -> f64 {
    fn dist(a: (u32, u32), b: (u32, u32)) -> f64 {
        let dx = f64::from(a.0) - f64::from(b.0);
        let dy = f64::from(a.1) - f64::from(b.1);
        dx.hypot(dy)
    }
    let open: f64 = points.windows(2).map(|w| dist(w[0], w[1])).sum();
    match (closed, points.first(), points.last()) {
        (true, Some(&first), Some(&last)) if points.len() > 1 => open + dist(last, first),
        _ => open,
    }
}

/// Tracks the skeleton's pixels into chains and dots.
///
/// Order of work, each over pixels not yet taken:
/// 1. from every endpoint, in row-major order, walk until an endpoint, a
///    junction hub (included as the walk's last point) or a dead end; a
///    reached hub's untaken neighbours are queued, and once the endpoints
///    are done lines also start from those, so the branches of a "T" or an
///    "X" are separate lines (3 and 4) and the hub belongs to one of them;
/// 2. closed loops, started at a pixel with two untaken neighbours;
/// 3. whatever is left (clusters at junction blobs), from anywhere.
///
/// Isolated pixels and walks that could not leave their first pixel are
/// dots. Each step goes to an adjacent hub if there is one, so branches
/// end on it; otherwise to the candidate with the fewest untaken
/// neighbours, preferring a 4-neighbour to a diagonal one on ties, so a
/// walk does not skip the corner pixel of a staircase.
///
/// The input is meant to be a thinned skeleton (`raster::thin::thin`),
/// but any bitmap is accepted: a thick blob simply yields many lines.
/// Coordinates beyond `u32::MAX` saturate.
///
/// Cost: O(pixels) time, iterative (no recursion); memory one byte per
/// pixel of a padded copy plus a map over junction pixels.
pub fn track(skeleton: &Bitmap) -> Tracks {
    if skeleton.width() == 0 || skeleton.height() == 0 {
        return Tracks::default();
    }
    let mut tracker = Tracker::new(skeleton);
    tracker.find_junctions();
    tracker.run();
    let mut tracks = tracker.tracks;
    tracks.dots.sort_unstable_by_key(|&(x, y)| (y, x));
    tracks
}

/// Flag bits of a padded pixel.
const INK: u8 = 1;
const VISITED: u8 = 2;
/// The hub of a real junction cluster.
const HUB: u8 = 4;
/// A member of a real junction cluster (three or more branches).
const JUNCTION: u8 = 8;
/// Three or more ink neighbours.
const CROWDED: u8 = 16;
/// Already assigned to a cluster (real or not).
const GROUPED: u8 = 32;
/// Scratch: member of the cluster being examined.
const MEMBER: u8 = 64;
/// Scratch: a branch pixel leaving the cluster being examined.
const EXIT: u8 = 128;

struct Tracker {
    width: usize,
    stride: usize,
    flags: Vec<u8>,
    endpoints: Vec<usize>,
    crowded: Vec<usize>,
    /// Member of a real junction cluster → its hub.
    hub_of: HashMap<usize, usize>,
    /// Untaken neighbours of reached hubs: where further lines start.
    seeds: Vec<usize>,
    tracks: Tracks,
}

impl Tracker {
    fn new(skeleton: &Bitmap) -> Self {
        let (width, height) = (skeleton.width(), skeleton.height());
        let stride = width + 2;
        let mut flags = vec![0u8; stride * (height + 2)];
        for (y, row) in skeleton.as_slice().chunks_exact(width).enumerate() {
            let base = (y + 1) * stride + 1;
            for (cell, &b) in flags[base..base + width].iter_mut().zip(row) {
                *cell = if b { INK } else { 0 };
            }
        }
        let mut tracker = Tracker {
            width,
            stride,
            flags,
            endpoints: Vec::new(),
            crowded: Vec::new(),
            hub_of: HashMap::new(),
            seeds: Vec::new(),
            tracks: Tracks::default(),
        };
        for y in 1..=height {
            for i in y * stride + 1..=y * stride + width {
                if tracker.flags[i] & INK == 0 {
                    continue;
                }
                match tracker.degree(i) {
                    0 => {
                        tracker.flags[i] |= VISITED;
                        let p = tracker.coords(i);
                        tracker.tracks.dots.push(p);
                    }
                    1 => tracker.endpoints.push(i),
                    2 => {}
                    _ => {
                        tracker.flags[i] |= CROWDED;
                        tracker.crowded.push(i);
                    }
                }
            }
        }
        tracker
    }

    /// The 8 neighbours of interior padded index `i`: the four axial ones
    /// (E, S, W, N) first, then the diagonals (SE, SW, NW, NE).
    #[inline]
    fn neighbours(&self, i: usize) -> [usize; 8] {
        let s = self.stride;
        [
            i + 1,
            i + s,
            i - 1,
            i - s,
            i + s + 1,
            i + s - 1,
            i - s - 1,
            i - s + 1,
        ]
    }

    #[inline]
    fn has(&self, i: usize, flag: u8) -> bool {
        self.flags[i] & flag != 0
    }

    fn degree(&self, i: usize) -> usize {
        self.neighbours(i)
            .iter()
            .filter(|&&j| self.has(j, INK))
            .count()
    }

    fn coords(&self, i: usize) -> (u32, u32) {
        let (x, y) = (i % self.stride - 1, i / self.stride - 1);
        debug_assert!(x < self.width);
        let clamp = |v: usize| u32::try_from(v).unwrap_or(u32::MAX);
        (clamp(x), clamp(y))
    }

    /// Groups crowded pixels into 8-connected clusters, keeps those with
    /// three or more branches as junctions and picks each one's hub.
    /// Cost: linear in the crowded pixels and their neighbours.
    fn find_junctions(&mut self) {
        let crowded = std::mem::take(&mut self.crowded);
        let mut members = Vec::new();
        let mut exits = Vec::new();
        let mut stack = Vec::new();
        for &start in &crowded {
            if self.has(start, GROUPED) {
                continue;
            }
            // The cluster.
            members.clear();
            self.flags[start] |= GROUPED | MEMBER;
            stack.push(start);
            while let Some(i) = stack.pop() {
                members.push(i);
                for j in self.neighbours(i) {
                    if self.has(j, CROWDED) && !self.has(j, GROUPED) {
                        self.flags[j] |= GROUPED | MEMBER;
                        stack.push(j);
                    }
                }
            }
            // Pixels leaving it. One whose every neighbour is in the
            // cluster and that touches two or more of them bridges a
            // staircase corner rather than starting a branch.
            exits.clear();
            for &m in &members {
                for j in self.neighbours(m) {
                    if self.has(j, INK) && !self.has(j, MEMBER) && !self.has(j, EXIT) {
                        let (mut inside, mut outside) = (0, 0);
                        for k in self.neighbours(j) {
                            if self.has(k, MEMBER) {
                                inside += 1;
                            } else if self.has(k, INK) {
                                outside += 1;
                            }
                        }
                        if outside > 0 || inside < 2 {
                            self.flags[j] |= EXIT;
                            exits.push(j);
                        }
                    }
                }
            }
            // Branches: 8-connected groups of exits (clears EXIT).
            let mut branches = 0;
            for &e in &exits {
                if !self.has(e, EXIT) {
                    continue;
                }
                branches += 1;
                self.flags[e] &= !EXIT;
                stack.push(e);
                while let Some(i) = stack.pop() {
                    for j in self.neighbours(i) {
                        if self.has(j, EXIT) {
                            self.flags[j] &= !EXIT;
                            stack.push(j);
                        }
                    }
                }
            }
            if branches >= 3 {
                // Most central: most 4-neighbours in the cluster, then most
                // 8-neighbours in it, then most ink neighbours; ties go to
                // the first in row-major order.
                let score = |i: usize| {
                    let n = self.neighbours(i);
                    let inside = |s: &[usize]| s.iter().filter(|&&j| self.has(j, MEMBER)).count();
                    (inside(&n[..4]), inside(&n), self.degree(i))
                };
                let hub = members
                    .iter()
                    .copied()
                    .max_by(|&a, &b| score(a).cmp(&score(b)).then(b.cmp(&a)))
                    .unwrap_or(start);
                self.flags[hub] |= HUB;
                for &m in &members {
                    self.flags[m] |= JUNCTION;
                    self.hub_of.insert(m, hub);
                }
            }
            for &m in &members {
                self.flags[m] &= !MEMBER;
            }
        }
    }

    fn run(&mut self) {
        let endpoints = std::mem::take(&mut self.endpoints);
        for &e in &endpoints {
            if !self.has(e, VISITED) {
                self.walk(e, false);
            }
        }
        self.drain_seeds();
        let height = self.flags.len() / self.stride - 2;
        for y in 1..=height {
            for i in y * self.stride + 1..=y * self.stride + self.width {
                let loop_start = self.flags[i] & (INK | VISITED | JUNCTION) == INK
                    && self.degree(i) == 2
                    && self
                        .neighbours(i)
                        .iter()
                        .all(|&j| self.flags[j] & (INK | VISITED) != INK | VISITED);
                if loop_start {
                    self.walk(i, true);
                    self.drain_seeds();
                }
            }
        }
        for y in 1..=height {
            for i in y * self.stride + 1..=y * self.stride + self.width {
                if self.flags[i] & (INK | VISITED) == INK {
                    self.walk(i, false);
                    self.drain_seeds();
                }
            }
        }
    }

    fn drain_seeds(&mut self) {
        while let Some(s) = self.seeds.pop() {
            if !self.has(s, VISITED) {
                self.walk(s, false);
            }
        }
    }

    /// Marks `i` taken; a hub queues its untaken neighbours as seeds.
    fn take(&mut self, i: usize) {
        self.flags[i] |= VISITED;
        if self.has(i, HUB) {
            for j in self.neighbours(i) {
                if self.flags[j] & (INK | VISITED) == INK {
                    self.seeds.push(j);
                }
            }
        }
    }

    /// The next pixel of a walk at `i`: a hub if one is adjacent (so
    /// branches end on it), otherwise the candidate with the fewest untaken
    /// neighbours of its own, so that a corner pixel only this walk can
    /// reach is not stranded (Warnsdorff's rule); ties go to 4-neighbours
    /// before diagonal ones, so a walk does not cut a staircase corner.
    fn step(&self, i: usize) -> Option<usize> {
        let untaken = |j: usize| self.flags[j] & (INK | VISITED) == INK;
        let mut best: Option<(usize, usize)> = None;
        // Axial neighbours come first, and only a strictly better count
        // replaces the current best.
        for j in self.neighbours(i) {
            if !untaken(j) {
                continue;
            }
            if self.has(j, HUB) {
                return Some(j);
            }
            let onward = self
                .neighbours(j)
                .iter()
                .filter(|&&k| k != i && untaken(k))
                .count();
            if best.is_none_or(|(_, b)| onward < b) {
                best = Some((j, onward));
            }
        }
        best.map(|(j, _)| j)
    }

    /// Walks from `start` and records the line (or a dot when it cannot
    /// move). `may_close`: the walk goes round a loop, so a dead end next
    /// to `start` closes it.
    fn walk(&mut self, start: usize, may_close: bool) {
        let mut points = vec![self.coords(start)];
        self.take(start);
        let mut at = start;
        let mut dead_end = false;
        loop {
            let Some(next) = self.step(at) else {
                dead_end = true;
                break;
            };
            self.take(next);
            points.push(self.coords(next));
            at = next;
            if self.has(at, HUB) {
                break;
            }
            if self.has(at, JUNCTION)
                && self
                    .hub_of
                    .get(&at)
                    .is_some_and(|&hub| self.has(hub, VISITED))
            {
                break;
            }
        }
        if points.len() == 1 {
            self.tracks.dots.push(points[0]);
            return;
        }
        let closed = may_close && dead_end && points.len() >= 3 && {
            let (a, b) = (points[0], points[points.len() - 1]);
            a.0.abs_diff(b.0) <= 1 && a.1.abs_diff(b.1) <= 1
        };
        self.tracks.lines.push(Chain { points, closed });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raster::thin::thin;
    use proptest::prelude::*;
    use std::collections::HashSet;

    fn from_art(rows: &[&str]) -> Bitmap {
        let h = rows.len();
        let w = rows.first().map_or(0, |r| r.len());
        Bitmap::from_fn(w, h, |x, y| rows[y].as_bytes()[x] == b'#')
    }

    fn from_points(w: usize, h: usize, pts: &[(u32, u32)]) -> Bitmap {
        let mut b = Bitmap::new(w, h);
        for &(x, y) in pts {
            b.set(x as usize, y as usize, true);
        }
        b
    }

    fn adjacent(a: (u32, u32), b: (u32, u32)) -> bool {
        a != b && a.0.abs_diff(b.0) <= 1 && a.1.abs_diff(b.1) <= 1
    }

    /// The invariants `track` promises, for any bitmap.
    fn check(b: &Bitmap) -> Tracks {
        let t = track(b);
        let mut seen = HashSet::new();
        for line in &t.lines {
            assert!(line.points.len() >= 2, "short line {line:?}");
            for w in line.points.windows(2) {
                assert!(adjacent(w[0], w[1]), "gap in {line:?}");
            }
            if line.closed {
                assert!(line.points.len() >= 3);
                assert!(adjacent(line.points[0], line.points[line.points.len() - 1]));
            }
        }
        for &p in t.lines.iter().flat_map(|l| &l.points).chain(&t.dots) {
            assert!(b.get(p.0 as usize, p.1 as usize), "{p:?} is paper");
            assert!(seen.insert(p), "{p:?} tracked twice");
        }
        assert_eq!(seen.len(), b.count_ink(), "pixels missed");
        t
    }

    /// Bresenham's segment, both ends included.
    fn segment(a: (i32, i32), b: (i32, i32)) -> Vec<(u32, u32)> {
        let (dx, dy) = ((b.0 - a.0).abs(), -(b.1 - a.1).abs());
        let (sx, sy) = ((b.0 - a.0).signum(), (b.1 - a.1).signum());
        let (mut x, mut y, mut err) = (a.0, a.1, dx + dy);
        let mut out = vec![(x as u32, y as u32)];
        while (x, y) != b {
            let e2 = 2 * err;
            if e2 >= dy {
                err += dy;
                x += sx;
            }
            if e2 <= dx {
                err += dx;
                y += sy;
            }
            out.push((x as u32, y as u32));
        }
        out
    }

    fn polyline(vertices: &[(i32, i32)]) -> Vec<(u32, u32)> {
        let mut out: Vec<(u32, u32)> = vec![];
        for w in vertices.windows(2) {
            let seg = segment(w[0], w[1]);
            let skip = usize::from(!out.is_empty());
            out.extend_from_slice(&seg[skip..]);
        }
        out
    }

    fn reversed(mut v: Vec<(u32, u32)>) -> Vec<(u32, u32)> {
        v.reverse();
        v
    }

    #[test]
    fn empty_bitmaps() {
        for (w, h) in [(0, 0), (0, 3), (4, 0), (usize::MAX, 0)] {
            assert_eq!(track(&Bitmap::new(w, h)), Tracks::default());
        }
        assert_eq!(check(&Bitmap::new(5, 5)), Tracks::default());
    }

    #[test]
    fn single_pixels_are_dots() {
        let t = check(&from_art(&["#"]));
        assert_eq!(t.dots, vec![(0, 0)]);
        assert!(t.lines.is_empty());
        let t = check(&from_art(&["#.#..", ".....", "...#."]));
        assert_eq!(t.dots, vec![(0, 0), (2, 0), (3, 2)]);
        assert!(t.lines.is_empty());
    }

    #[test]
    fn two_pixels_make_a_line() {
        let t = check(&from_art(&[".#", "#."]));
        assert_eq!(
            t.lines,
            vec![Chain {
                points: vec![(1, 0), (0, 1)],
                closed: false
            }]
        );
    }

    #[test]
    fn straight_lines_in_order_from_one_end() {
        for (a, b) in [
            ((2, 3), (30, 3)),
            ((5, 1), (5, 20)),
            ((1, 1), (20, 20)),
            ((3, 2), (28, 13)),
            ((28, 2), (3, 17)),
        ] {
            let pts = segment(a, b);
            let t = check(&from_points(32, 24, &pts));
            assert!(t.dots.is_empty());
            assert_eq!(t.lines.len(), 1);
            let line = &t.lines[0];
            assert!(!line.closed);
            // Starts at the end that comes first in row-major order.
            let expected = if (pts[0].1, pts[0].0) < (pts[pts.len() - 1].1, pts[pts.len() - 1].0) {
                pts
            } else {
                reversed(pts)
            };
            assert_eq!(line.points, expected);
        }
    }

    #[test]
    fn bent_polylines_in_order_from_one_end() {
        for vertices in [
            &[(2, 2), (20, 2), (20, 18)][..],
            &[(2, 2), (12, 12), (22, 2), (30, 14)][..],
            &[(3, 20), (3, 3), (15, 9), (28, 3), (28, 20)][..],
            &[(1, 1), (10, 4), (4, 12), (25, 20)][..],
        ] {
            let pts = polyline(vertices);
            let t = check(&from_points(32, 24, &pts));
            assert!(t.dots.is_empty(), "{t:?}");
            assert_eq!(t.lines.len(), 1, "{t:?}");
            let line = &t.lines[0].points;
            assert!(*line == pts || *line == reversed(pts.clone()), "{line:?}");
        }
    }

    /// Midpoint circle.
    fn circle(cx: i32, cy: i32, r: i32) -> Vec<(u32, u32)> {
        let mut pts = HashSet::new();
        let (mut x, mut y, mut d) = (r, 0, 1 - r);
        while y <= x {
            for (px, py) in [
                (x, y),
                (y, x),
                (-y, x),
                (-x, y),
                (-x, -y),
                (-y, -x),
                (y, -x),
                (x, -y),
            ] {
                pts.insert(((cx + px) as u32, (cy + py) as u32));
            }
            y += 1;
            if d < 0 {
                d += 2 * y + 1;
            } else {
                x -= 1;
                d += 2 * (y - x) + 1;
            }
        }
        pts.into_iter().collect()
    }

    #[test]
    fn digital_circle_is_one_closed_loop() {
        for r in [2, 5, 11, 17] {
            let t = check(&from_points(40, 40, &circle(20, 20, r)));
            assert!(t.dots.is_empty());
            assert_eq!(t.lines.len(), 1, "r={r}: {t:?}");
            assert!(t.lines[0].closed);
        }
        // The smallest 8-loop: a diamond of four pixels.
        let t = check(&from_art(&[".#.", "#.#", ".#."]));
        assert_eq!(t.lines.len(), 1);
        assert!(t.lines[0].closed);
    }

    #[test]
    fn thinned_ring_is_one_closed_loop() {
        let ring = Bitmap::from_fn(40, 40, |x, y| {
            let r = ((x as f64 - 19.5).powi(2) + (y as f64 - 19.5).powi(2)).sqrt();
            (10.0..=15.0).contains(&r)
        });
        let t = check(&thin(&ring));
        assert_eq!(t.lines.len(), 1, "{t:?}");
        assert!(t.lines[0].closed);
        let len = chain_length(&t.lines[0].points, true);
        assert!(
            (len - 2.0 * std::f64::consts::PI * 12.5).abs() < 8.0,
            "{len}"
        );
    }

    fn assert_branches(t: &Tracks, n: usize) {
        assert!(t.dots.is_empty(), "{t:?}");
        assert_eq!(t.lines.len(), n, "{t:?}");
        assert!(
            t.lines.iter().all(|l| !l.closed && l.points.len() >= 4),
            "{t:?}"
        );
    }

    #[test]
    fn t_junctions_give_three_lines() {
        // Stem meeting the bar squarely (a cluster of four junction pixels),
        // upside down, and meeting it through a dip (one junction pixel).
        let square = [polyline(&[(2, 3), (22, 3)]), polyline(&[(12, 4), (12, 18)])].concat();
        let t = check(&from_points(25, 20, &square));
        assert_branches(&t, 3);
        // The bar is split at the hub, which ends one of its halves.
        assert!(
            t.lines.iter().any(|l| l.points.last() == Some(&(12, 3))),
            "{t:?}"
        );
        let upside_down = [
            polyline(&[(2, 18), (22, 18)]),
            polyline(&[(12, 2), (12, 17)]),
        ]
        .concat();
        assert_branches(&check(&from_points(25, 20, &upside_down)), 3);
        let dip = [
            polyline(&[(2, 3), (11, 3), (12, 4), (13, 3), (22, 3)]),
            polyline(&[(12, 5), (12, 18)]),
        ]
        .concat();
        assert_branches(&check(&from_points(25, 20, &dip)), 3);
        let thick_t = Bitmap::from_fn(30, 30, |x, y| {
            (3..27).contains(&x) && (3..8).contains(&y)
                || (13..18).contains(&x) && (3..27).contains(&y)
        });
        assert_branches(&check(&thin(&thick_t)), 3);
    }

    #[test]
    fn crossings_give_four_lines() {
        // Diagonal X through one pixel, a "+" (a cluster of five), an X
        // with a 2×2 core (which thinning keeps), and a thick "+" thinned.
        let x = [segment((2, 2), (18, 18)), segment((18, 2), (2, 18))].concat();
        let x: Vec<_> = x.into_iter().collect::<HashSet<_>>().into_iter().collect();
        assert_branches(&check(&from_points(21, 21, &x)), 4);
        let plus = [
            segment((2, 10), (18, 10)),
            segment((10, 2), (10, 9)),
            segment((10, 11), (10, 18)),
        ]
        .concat();
        let t = check(&from_points(21, 21, &plus));
        assert_branches(&t, 4);
        assert!(
            t.lines.iter().any(|l| l.points.last() == Some(&(10, 10))),
            "hub ends a line: {t:?}"
        );
        let core = [
            segment((1, 1), (9, 9)),
            segment((10, 9), (17, 2)),
            segment((9, 10), (2, 17)),
            segment((10, 10), (17, 17)),
        ]
        .concat();
        let core_bitmap = from_points(20, 20, &core);
        assert!(
            core_bitmap.get(9, 9)
                && core_bitmap.get(10, 9)
                && core_bitmap.get(9, 10)
                && core_bitmap.get(10, 10)
        );
        assert_branches(&check(&core_bitmap), 4);
        let thick_plus = Bitmap::from_fn(31, 31, |x, y| {
            (13..18).contains(&x) && (2..29).contains(&y)
                || (13..18).contains(&y) && (2..29).contains(&x)
        });
        assert_branches(&check(&thin(&thick_plus)), 4);
    }

    #[test]
    fn a_mix() {
        let mut pts = polyline(&[(2, 2), (15, 2), (20, 7)]);
        pts.extend(circle(30, 12, 5));
        pts.extend([(2, 10), (15, 20)]);
        pts.extend([segment((2, 14), (12, 14)), segment((7, 15), (7, 22))].concat());
        let t = check(&from_points(40, 25, &pts));
        assert_eq!(t.dots, vec![(2, 10), (15, 20)]);
        assert_eq!(t.lines.len(), 1 + 1 + 3, "{t:?}");
        assert_eq!(t.lines.iter().filter(|l| l.closed).count(), 1);
    }

    #[test]
    fn figure_eight_and_theta_without_endpoints() {
        let eight = [circle(8, 8, 5), circle(19, 8, 6)].concat();
        let eight: Vec<_> = eight
            .into_iter()
            .collect::<HashSet<_>>()
            .into_iter()
            .collect();
        check(&from_points(30, 20, &eight));
        let theta = [circle(12, 12, 8), segment((4, 12), (20, 12))].concat();
        let theta: Vec<_> = theta
            .into_iter()
            .collect::<HashSet<_>>()
            .into_iter()
            .collect();
        let t = check(&from_points(25, 25, &theta));
        assert!(t.lines.len() >= 3, "{t:?}");
    }

    #[test]
    fn thick_and_full_bitmaps_are_still_accounted_for() {
        for (w, h) in [(1, 1), (2, 2), (3, 3), (10, 7), (1, 12)] {
            check(&Bitmap::from_fn(w, h, |_, _| true));
        }
    }

    #[test]
    fn long_spiral_is_iterative() {
        // A square spiral of ~40 000 pixels tracked as one walk: recursion
        // would overflow the stack.
        let n = 401;
        let mut b = Bitmap::new(n, n);
        let (mut x, mut y, mut len) = (0usize, 0usize, n - 1);
        let mut dir = 0;
        b.set(x, y, true);
        while len >= 2 {
            for _ in 0..len {
                match dir {
                    0 => x += 1,
                    1 => y += 1,
                    2 => x -= 1,
                    _ => y -= 1,
                }
                b.set(x, y, true);
            }
            // Spacing of one pixel between turns: shorten after each
            // vertical and (but the first) horizontal leg.
            if dir != 0 || len != n - 1 {
                len -= 2;
            }
            dir = (dir + 1) % 4;
        }
        let t = check(&b);
        assert_eq!(t.lines.len(), 1, "{}", t.lines.len());
        assert!(t.lines[0].points.len() > 30_000);
    }

    #[test]
    fn lengths() {
        assert_eq!(chain_length(&[], false), 0.0);
        assert_eq!(chain_length(&[(3, 3)], true), 0.0);
        assert_eq!(
            chain_length(&[(0, 0), (1, 0), (2, 1)], false),
            1.0 + 2f64.sqrt()
        );
        let square = [(0, 0), (1, 0), (1, 1), (0, 1)];
        assert_eq!(chain_length(&square, false), 3.0);
        assert_eq!(chain_length(&square, true), 4.0);
        assert_eq!(chain_length(&[(0, 0), (3, 4)], false), 5.0);
    }

    fn noise() -> impl Strategy<Value = Bitmap> {
        (0usize..=24, 0usize..=24, 0.05f64..0.95).prop_flat_map(|(w, h, p)| {
            prop::collection::vec(prop::bool::weighted(p), w * h).prop_map(move |bits| {
                let mut b = Bitmap::new(w, h);
                b.as_mut_slice().copy_from_slice(&bits);
                b
            })
        })
    }

    /// Noise smoothed into blobs by majority votes.
    fn blobs() -> impl Strategy<Value = Bitmap> {
        noise().prop_map(|mut b| {
            for _ in 0..2 {
                let prev = b.clone();
                b = Bitmap::from_fn(prev.width(), prev.height(), |x, y| {
                    prev.ink_neighbours8(x, y) + usize::from(prev.get(x, y)) >= 5
                });
            }
            b
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]
        #[test]
        fn invariants_on_thinned_blobs(b in blobs()) {
            check(&thin(&b));
        }

        #[test]
        fn invariants_on_thinned_noise(b in noise()) {
            check(&thin(&b));
        }

        #[test]
        fn invariants_on_raw_noise(b in noise()) {
            check(&b);
        }
    }
}
