//! Topology-preserving thinning of bi-level images to 1-pixel-wide skeletons.
//!
//! The scheme is algorithm A1 of Z. Guo and R. W. Hall, "Parallel thinning
//! with two-subiteration algorithms", *Communications of the ACM* 32(3),
//! 359–373, 1989 — the rules scikit-image's `thin` uses, so before the 2×2
//! pass below the skeletons agree pixel for pixel (tested against a
//! full-scan reference). Guo–Hall rather than Zhang–Suen because it is
//! proven topology-preserving, whereas Zhang–Suen erases 2×2 squares and
//! two-pixel-thick diagonals.
//!
//! Two additions on top of the paper:
//! * each subiteration only looks at a list of candidate contour pixels, and
//!   a pixel leaves the list once both subiterations have rejected its
//!   current neighbourhood, so late iterations touch only the few pixels
//!   near the last deletions instead of the whole image;
//! * Guo–Hall can stop with 2×2 blocks of ink (staircases at junctions). A
//!   final pass deletes one *simple* pixel of each such block — one whose
//!   removal changes neither the 8-connectivity of ink nor the
//!   4-connectivity of paper in its 3×3 neighbourhood — and thinning
//!   resumes around it until nothing changes.

use crate::raster::Bitmap;

// Neighbourhood code: bit k is set when neighbour k is ink, counter-clockwise
// from east with north = y − 1 (on screen: up), exactly Guo–Hall's x1..x8
// and scikit-image's mask, so the rules below read like the paper:
// bit 0 E, 1 NE, 2 N, 3 NW, 4 W, 5 SW, 6 S, 7 SE.
const fn bit(code: u8, k: usize) -> bool {
    (code >> (k % 8)) & 1 == 1
}

/// Guo–Hall's C(P): the number of 8-connected ink runs around P. It equals
/// Yokoi's 8-connectivity number, so `C(P) == 1` is exactly "P is simple".
const fn crossing(code: u8) -> u32 {
    let mut count = 0;
    let mut k = 0;
    while k < 8 {
        if !bit(code, k) && (bit(code, k + 1) || bit(code, k + 2)) {
            count += 1;
        }
        k += 2;
    }
    count
}

/// Guo–Hall's N(P) = min(N1, N2); requiring N(P) ≥ 2 keeps line ends.
const fn guo_hall_n(code: u8) -> u32 {
    let (mut n1, mut n2) = (0, 0);
    let mut k = 1;
    while k < 8 {
        if bit(code, k) || bit(code, k - 1) {
            n1 += 1;
        }
        if bit(code, k) || bit(code, k + 1) {
            n2 += 1;
        }
        k += 2;
    }
    if n1 < n2 {
        n1
    } else {
        n2
    }
}

/// Deletable in the first subiteration (removes south-east boundary points).
const SUB1: u8 = 1;
/// Deletable in the second subiteration (removes north-west boundary points).
const SUB2: u8 = 2;
/// Simple point: deleting it alone preserves topology.
const SIMPLE: u8 = 4;

/// One 256-entry table answering all three questions for a neighbourhood
/// code; built at compile time so the hot loop is one load per pixel.
const LUT: [u8; 256] = build_lut();

const fn build_lut() -> [u8; 256] {
    let mut lut = [0u8; 256];
    let mut i = 0;
    while i < 256 {
        let code = i as u8;
        let simple = crossing(code) == 1;
        let n = guo_hall_n(code);
        let common = simple && n >= 2 && n <= 3;
        let mut entry = 0;
        if simple {
            entry |= SIMPLE;
        }
        // (x2 ∨ x3 ∨ ¬x8) ∧ x1 = 0
        if common && !((bit(code, 1) || bit(code, 2) || !bit(code, 7)) && bit(code, 0)) {
            entry |= SUB1;
        }
        // (x6 ∨ x7 ∨ ¬x4) ∧ x5 = 0
        if common && !((bit(code, 5) || bit(code, 6) || !bit(code, 3)) && bit(code, 4)) {
            entry |= SUB2;
        }
        lut[i] = entry;
        i += 1;
    }
    lut
}

/// Thins `bitmap` to a topology-preserving, 8-connected skeleton one pixel
/// wide.
///
/// Guarantees: the result is a subset of the input; every 8-connected ink
/// component and every hole (4-connected paper component) survives, so a
/// ring stays a loop and a lone 2×2 square becomes a single pixel rather than
/// vanishing; line ends are kept, so a thick stroke keeps most of its
/// length; the result contains no 2×2 block of ink except where no pixel of
/// the block is simple — four diagonal strokes meeting at a 2×2 core, where
/// removing any pixel would cut a stroke off; and `thin(&thin(b)) == thin(b)`.
/// Being a thinning and not a medial axis, a blob with neither holes nor
/// protrusions collapses to a short line or a single pixel.
///
/// Cost: one pass over the image to pad it and find the contour, then work
/// proportional to the pixels on the successive contours (each candidate is
/// looked up in a 256-entry table), one O(pixels) scan for 2×2 blocks, and
/// one pass to write the result. Memory: two bytes per pixel of a copy
/// padded by one pixel, plus the candidate lists.
pub fn thin(bitmap: &Bitmap) -> Bitmap {
    let (width, height) = (bitmap.width(), bitmap.height());
    if width == 0 || height == 0 {
        return bitmap.clone();
    }
    let mut thinner = Thinner::new(bitmap);
    thinner.guo_hall();
    thinner.log.clear();
    let mut changed = thinner.break_all_blocks();
    while changed {
        thinner.guo_hall();
        let log = std::mem::take(&mut thinner.log);
        changed = thinner.break_blocks_near(&log);
    }
    let stride = thinner.stride;
    Bitmap::from_fn(width, height, |x, y| {
        thinner.ink[(y + 1) * stride + x + 1] != 0
    })
}

/// Working state of one thinning run, on a copy padded by one paper pixel
/// on every side so that neighbour indexing needs no bounds tests.
struct Thinner {
    stride: usize,
    /// 1 = ink, 0 = paper; padding is paper.
    ink: Vec<u8>,
    /// 0: not a candidate; 1 + the number of subiterations that have
    /// examined the pixel since its neighbourhood last changed.
    state: Vec<u8>,
    /// Candidate contour pixels (padded indices, no duplicates).
    candidates: Vec<usize>,
    /// Scratch: candidates marked for deletion in the current subiteration.
    marked: Vec<usize>,
    /// Every pixel deleted, so the 2×2 pass can revisit only their
    /// surroundings.
    log: Vec<usize>,
}

impl Thinner {
    fn new(bitmap: &Bitmap) -> Self {
        let (width, height) = (bitmap.width(), bitmap.height());
        let stride = width + 2;
        let mut ink = vec![0u8; stride * (height + 2)];
        for (y, row) in bitmap.as_slice().chunks_exact(width).enumerate() {
            let base = (y + 1) * stride + 1;
            for (cell, &b) in ink[base..base + width].iter_mut().zip(row) {
                *cell = u8::from(b);
            }
        }
        let mut state = vec![0u8; ink.len()];
        let mut candidates = Vec::new();
        // Only contour pixels (some 4-neighbour is paper) can ever be
        // deleted; interior pixels join when a neighbour goes.
        for y in 1..=height {
            for i in y * stride + 1..=y * stride + width {
                if ink[i] & !(ink[i - 1] & ink[i + 1] & ink[i - stride] & ink[i + stride]) != 0 {
                    state[i] = 1;
                    candidates.push(i);
                }
            }
        }
        Thinner {
            stride,
            ink,
            state,
            candidates,
            marked: Vec::new(),
            log: Vec::new(),
        }
    }

    #[inline]
    fn code(&self, i: usize) -> u8 {
        neighbourhood(&self.ink, self.stride, i)
    }

    #[inline]
    fn offsets(&self) -> [usize; 8] {
        let s = self.stride;
        // Added to `i - s - 1` (the NW neighbour), so no offset is negative.
        [0, 1, 2, s, s + 2, 2 * s, 2 * s + 1, 2 * s + 2]
    }

    /// Deletes ink pixel `i` and makes its ink neighbours fresh candidates.
    fn delete(&mut self, i: usize) {
        self.ink[i] = 0;
        self.state[i] = 0;
        self.log.push(i);
        let nw = i - self.stride - 1;
        for off in self.offsets() {
            let j = nw + off;
            if self.ink[j] != 0 {
                if self.state[j] == 0 {
                    self.candidates.push(j);
                }
                self.state[j] = 1;
            }
        }
    }

    /// Alternates the two Guo–Hall subiterations until no candidate is left.
    fn guo_hall(&mut self) {
        let mut sub = SUB1;
        while !self.candidates.is_empty() {
            // Mark against the unchanged image: the subiteration is parallel.
            let mut marked = std::mem::take(&mut self.marked);
            marked.clear();
            for &i in &self.candidates {
                if LUT[usize::from(self.code(i))] & sub != 0 {
                    marked.push(i);
                }
                self.state[i] += 1;
            }
            // Guo–Hall proves parallel deletion safe; re-testing simplicity
            // against the current image makes that hold by construction
            // (it only rejects when a neighbour went in this subiteration,
            // and such a pixel is re-examined later anyway).
            for &i in &marked {
                if LUT[usize::from(self.code(i))] & SIMPLE != 0 {
                    self.delete(i);
                }
            }
            self.marked = marked;
            // Keep pixels still ink that have not yet been seen by both
            // subiterations in their current neighbourhood.
            let mut kept = 0;
            for r in 0..self.candidates.len() {
                let i = self.candidates[r];
                if self.ink[i] != 0 && self.state[i] < 3 {
                    self.candidates[kept] = i;
                    kept += 1;
                } else {
                    self.state[i] = 0;
                }
            }
            self.candidates.truncate(kept);
            sub = if sub == SUB1 { SUB2 } else { SUB1 };
        }
    }

    /// If the 2×2 block with top-left padded index `t` is all ink, deletes
    /// its simple pixel with the fewest ink neighbours (the most exposed
    /// one, which keeps corners square and lines central). Returns whether
    /// a pixel was deleted.
    fn break_block(&mut self, t: usize) -> bool {
        let block = [t, t + 1, t + self.stride, t + self.stride + 1];
        if block.iter().any(|&i| self.ink[i] == 0) {
            return false;
        }
        let best = block
            .iter()
            .map(|&i| (i, self.code(i)))
            .filter(|&(_, code)| LUT[usize::from(code)] & SIMPLE != 0)
            .min_by_key(|&(_, code)| code.count_ones());
        match best {
            Some((i, _)) => {
                self.delete(i);
                true
            }
            None => false,
        }
    }

    /// Scans every 2×2 block once. Cost: O(pixels).
    fn break_all_blocks(&mut self) -> bool {
        let mut changed = false;
        let rows = self.ink.len() / self.stride - 2;
        let width = self.stride - 2;
        for y in 1..=rows {
            for t in y * self.stride + 1..=y * self.stride + width {
                changed |= self.break_block(t);
            }
        }
        changed
    }

    /// Re-examines only the 2×2 blocks whose 4×4 surroundings (which decide
    /// the simplicity of their pixels) contain a deleted pixel.
    fn break_blocks_near(&mut self, deleted: &[usize]) -> bool {
        let mut changed = false;
        let s = self.stride;
        for &d in deleted {
            for dy in 0..4 {
                for dx in 0..4 {
                    // Top-left corners from (x − 2, y − 2) to (x + 1, y + 1).
                    let Some(t) = (d + dy * s + dx).checked_sub(2 * s + 2) else {
                        continue;
                    };
                    if t + s + 1 < self.ink.len() {
                        changed |= self.break_block(t);
                    }
                }
            }
        }
        changed
    }
}

/// Neighbourhood code of interior padded index `i` (see the bit layout
/// above).
#[inline]
fn neighbourhood(ink: &[u8], s: usize, i: usize) -> u8 {
    ink[i + 1]
        | ink[i + 1 - s] << 1
        | ink[i - s] << 2
        | ink[i - 1 - s] << 3
        | ink[i - 1] << 4
        | ink[i - 1 + s] << 5
        | ink[i + s] << 6
        | ink[i + 1 + s] << 7
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn from_art(rows: &[&str]) -> Bitmap {
        let h = rows.len();
        let w = rows.first().map_or(0, |r| r.len());
        Bitmap::from_fn(w, h, |x, y| rows[y].as_bytes()[x] == b'#')
    }

    fn art(b: &Bitmap) -> String {
        let mut s = String::new();
        for y in 0..b.height() {
            for x in 0..b.width() {
                s.push(if b.get(x, y) { '#' } else { '.' });
            }
            s.push('\n');
        }
        s
    }

    fn is_subset(a: &Bitmap, b: &Bitmap) -> bool {
        a.as_slice()
            .iter()
            .zip(b.as_slice())
            .all(|(&x, &y)| !x || y)
    }

    fn has_block(b: &Bitmap) -> bool {
        (1..b.height()).any(|y| {
            (1..b.width())
                .any(|x| b.get(x - 1, y - 1) && b.get(x, y - 1) && b.get(x - 1, y) && b.get(x, y))
        })
    }

    /// A 2×2 block none of whose pixels is simple (the documented exception).
    fn block_is_irreducible(b: &Bitmap, x: usize, y: usize) -> bool {
        let code = |px: usize, py: usize| {
            let g =
                |dx: isize, dy: isize| u8::from(b.get_or_paper(px as isize + dx, py as isize + dy));
            g(1, 0)
                | g(1, -1) << 1
                | g(0, -1) << 2
                | g(-1, -1) << 3
                | g(-1, 0) << 4
                | g(-1, 1) << 5
                | g(0, 1) << 6
                | g(1, 1) << 7
        };
        [(x, y), (x + 1, y), (x, y + 1), (x + 1, y + 1)]
            .iter()
            .all(|&(px, py)| LUT[usize::from(code(px, py))] & SIMPLE == 0)
    }

    fn has_reducible_block(b: &Bitmap) -> bool {
        (1..b.height()).any(|y| {
            (1..b.width()).any(|x| {
                b.get(x - 1, y - 1)
                    && b.get(x, y - 1)
                    && b.get(x - 1, y)
                    && b.get(x, y)
                    && !block_is_irreducible(b, x - 1, y - 1)
            })
        })
    }

    /// Holes: 4-connected paper components not touching the outside.
    fn holes(b: &Bitmap) -> usize {
        let (w, h) = (b.width() + 2, b.height() + 2);
        let paper = |x: usize, y: usize| !b.get_or_paper(x as isize - 1, y as isize - 1);
        let mut seen = vec![false; w * h];
        let mut count = 0;
        let mut stack = Vec::new();
        for start in 0..w * h {
            if seen[start] || !paper(start % w, start / w) {
                continue;
            }
            count += 1;
            seen[start] = true;
            stack.push(start);
            while let Some(i) = stack.pop() {
                let (x, y) = (i % w, i / w);
                let mut visit = |nx: usize, ny: usize| {
                    let j = ny * w + nx;
                    if !seen[j] && paper(nx, ny) {
                        seen[j] = true;
                        stack.push(j);
                    }
                };
                if x > 0 {
                    visit(x - 1, y);
                }
                if x + 1 < w {
                    visit(x + 1, y);
                }
                if y > 0 {
                    visit(x, y - 1);
                }
                if y + 1 < h {
                    visit(x, y + 1);
                }
            }
        }
        count - 1
    }

    /// Every property `thin` promises, for one input.
    fn check(input: &Bitmap) -> Bitmap {
        let out = thin(input);
        let shown = || format!("input:\n{}output:\n{}", art(input), art(&out));
        assert!(is_subset(&out, input), "not a subset\n{}", shown());
        assert!(!has_block(&out), "2x2 block left\n{}", shown());
        assert_eq!(
            out.count_components8(),
            input.count_components8(),
            "components\n{}",
            shown()
        );
        assert_eq!(holes(&out), holes(input), "holes\n{}", shown());
        assert_eq!(thin(&out), out, "not idempotent\n{}", shown());
        out
    }

    /// Ink within `radius` of the segment from `a` to `b`.
    fn capsule(w: usize, h: usize, a: (f64, f64), b: (f64, f64), radius: f64) -> Bitmap {
        Bitmap::from_fn(w, h, |x, y| {
            dist_to_segment((x as f64, y as f64), a, b) <= radius
        })
    }

    fn dist_to_segment(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len2 = dx * dx + dy * dy;
        let t = if len2 == 0.0 {
            0.0
        } else {
            (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
        };
        let (cx, cy) = (a.0 + t * dx, a.1 + t * dy);
        ((p.0 - cx).powi(2) + (p.1 - cy).powi(2)).sqrt()
    }

    /// Small deterministic generator, so the blob tests need no dependency.
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> u64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            self.0 >> 33
        }
    }

    /// Random noise smoothed by repeated majority votes into blobs.
    fn blobs(w: usize, h: usize, seed: u64, density: u64) -> Bitmap {
        let mut rng = Lcg(seed);
        let mut b = Bitmap::from_fn(w, h, |_, _| rng.next() % 100 < density);
        for _ in 0..3 {
            let prev = b.clone();
            b = Bitmap::from_fn(w, h, |x, y| {
                let n = prev.ink_neighbours8(x, y) + usize::from(prev.get(x, y));
                n >= 5
            });
        }
        b
    }

    #[test]
    fn empty_and_degenerate_sizes() {
        for (w, h) in [(0, 0), (0, 5), (5, 0), (usize::MAX, 0)] {
            let b = Bitmap::new(w, h);
            assert_eq!(thin(&b), b);
        }
        check(&Bitmap::new(1, 1));
        check(&Bitmap::new(7, 3));
    }

    #[test]
    fn single_pixel_stays() {
        let b = from_art(&["#"]);
        assert_eq!(check(&b), b);
        let b = from_art(&["...", ".#.", "..."]);
        assert_eq!(check(&b), b);
    }

    #[test]
    fn all_ink_becomes_a_thin_connected_skeleton() {
        for (w, h) in [
            (1, 1),
            (2, 2),
            (3, 3),
            (1, 9),
            (9, 1),
            (2, 7),
            (16, 16),
            (40, 11),
        ] {
            let out = check(&Bitmap::from_fn(w, h, |_, _| true));
            assert!(out.count_ink() >= 1);
        }
    }

    #[test]
    fn lone_square_becomes_one_pixel_not_nothing() {
        let out = check(&from_art(&["....", ".##.", ".##.", "...."]));
        assert_eq!(out.count_ink(), 1, "{}", art(&out));
    }

    #[test]
    fn thin_lines_are_left_alone() {
        let line = from_art(&["..........", ".########.", ".........."]);
        assert_eq!(check(&line), line);
        let diag = Bitmap::from_fn(8, 8, |x, y| x == y);
        assert_eq!(check(&diag), diag);
        let stairs = from_art(&["##....", ".##...", "..##..", "...##."]);
        let out = check(&stairs);
        assert!(out.count_ink() >= 4);
    }

    #[test]
    fn thick_lines_at_many_angles() {
        let (w, h) = (64, 64);
        for step in 0..12 {
            let angle = step as f64 * std::f64::consts::PI / 12.0;
            let (c, s) = (angle.cos(), angle.sin());
            let half = 24.0;
            let a = (32.0 - half * c, 32.0 - half * s);
            let b = (32.0 + half * c, 32.0 + half * s);
            for radius in [1.0, 2.5, 4.0] {
                let input = capsule(w, h, a, b, radius);
                let out = check(&input);
                // The skeleton hugs the axis ...
                let near = out
                    .ink_pixels()
                    .filter(|&(x, y)| dist_to_segment((x as f64, y as f64), a, b) <= 1.5)
                    .count();
                assert!(
                    near * 10 >= out.count_ink() * 9,
                    "off axis at {step} r={radius}\n{}",
                    art(&out)
                );
                // ... and spans most of the stroke.
                let along: Vec<f64> = out
                    .ink_pixels()
                    .map(|(x, y)| (x as f64 - 32.0) * c + (y as f64 - 32.0) * s)
                    .collect();
                let span = along.iter().cloned().fold(f64::MIN, f64::max)
                    - along.iter().cloned().fold(f64::MAX, f64::min);
                assert!(
                    span >= 0.85 * 2.0 * half,
                    "span {span} at {step} r={radius}\n{}",
                    art(&out)
                );
                // One pixel wide: far fewer pixels than a thick stroke has.
                assert!(
                    out.count_ink() as f64 <= 2.0 * half * 1.5 + 8.0,
                    "{}",
                    art(&out)
                );
            }
        }
    }

    #[test]
    fn thick_ring_stays_a_loop() {
        let ring = Bitmap::from_fn(40, 40, |x, y| {
            let r = ((x as f64 - 19.5).powi(2) + (y as f64 - 19.5).powi(2)).sqrt();
            (10.0..=15.0).contains(&r)
        });
        let out = check(&ring);
        assert_eq!(holes(&out), 1);
        assert_eq!(out.count_components8(), 1);
        // A closed curve: every pixel has two or more neighbours.
        assert!(
            out.ink_pixels()
                .all(|(x, y)| out.ink_neighbours8(x, y) >= 2),
            "{}",
            art(&out)
        );
    }

    #[test]
    fn filled_rectangle_and_plus() {
        let rect = Bitmap::from_fn(30, 20, |x, y| (3..27).contains(&x) && (4..16).contains(&y));
        let out = check(&rect);
        assert!(out.count_ink() >= 10);
        let plus = Bitmap::from_fn(31, 31, |x, y| {
            (13..18).contains(&x) && (2..29).contains(&y)
                || (13..18).contains(&y) && (2..29).contains(&x)
        });
        let out = check(&plus);
        // Four arms reaching close to the ends of the bars.
        assert!(
            out.get(15, 4) && out.get(15, 26) && out.get(4, 15) && out.get(26, 15),
            "{}",
            art(&out)
        );
    }

    #[test]
    fn blocks_left_by_guo_hall_are_broken() {
        // Found by search: plain Guo–Hall stops with a 2×2 block on these.
        for rows in [
            &[".##.###", "..##..#", "#######", ".######"][..],
            &["#####", "#####", "###.#", "#.###", "####.", "#####"][..],
            &["##...", "#.##.", "###.#", ".####", "#.###", "##.##"][..],
        ] {
            let input = from_art(rows);
            assert!(has_block(&guo_hall_only(&input)));
            let out = check(&input);
            assert!(!has_block(&out), "{}", art(&out));
        }
    }

    #[test]
    fn x_with_square_core_is_the_only_kept_block() {
        let x = from_art(&[
            "#......#", ".#....#.", "..#..#..", "...##...", "...##...", "..#..#..", ".#....#.",
            "#......#",
        ]);
        let out = thin(&x);
        assert_eq!(out, x, "removing any core pixel would cut a stroke off");
        assert!(has_block(&out) && !has_reducible_block(&out));
    }

    #[test]
    fn random_blobs() {
        for seed in 0..40 {
            let b = blobs(48, 40, seed, 35 + seed % 30);
            check(&b);
        }
    }

    fn small_bitmap() -> impl Strategy<Value = Bitmap> {
        (0usize..=24, 0usize..=24, 0.05f64..0.95).prop_flat_map(|(w, h, p)| {
            prop::collection::vec(prop::bool::weighted(p), w * h).prop_map(move |bits| {
                let mut b = Bitmap::new(w, h);
                b.as_mut_slice().copy_from_slice(&bits);
                b
            })
        })
    }

    /// scikit-image's formulation: every pixel, every subiteration, until
    /// an iteration deletes nothing.
    fn guo_hall_reference(b: &Bitmap) -> Bitmap {
        let mut cur = b.clone();
        loop {
            let mut changed = false;
            for sub in [SUB1, SUB2] {
                let snapshot = cur.clone();
                for (x, y) in snapshot.ink_pixels() {
                    let g = |dx: isize, dy: isize| {
                        u8::from(snapshot.get_or_paper(x as isize + dx, y as isize + dy))
                    };
                    let code = g(1, 0)
                        | g(1, -1) << 1
                        | g(0, -1) << 2
                        | g(-1, -1) << 3
                        | g(-1, 0) << 4
                        | g(-1, 1) << 5
                        | g(0, 1) << 6
                        | g(1, 1) << 7;
                    if LUT[usize::from(code)] & sub != 0 {
                        cur.set(x, y, false);
                        changed = true;
                    }
                }
            }
            if !changed {
                return cur;
            }
        }
    }

    fn guo_hall_only(b: &Bitmap) -> Bitmap {
        if b.width() == 0 || b.height() == 0 {
            return b.clone();
        }
        let mut t = Thinner::new(b);
        t.guo_hall();
        let s = t.stride;
        Bitmap::from_fn(b.width(), b.height(), |x, y| {
            t.ink[(y + 1) * s + x + 1] != 0
        })
    }

    #[test]
    fn contour_lists_match_full_scans() {
        for seed in 0..20 {
            let b = blobs(40, 33, seed, 40 + seed % 20);
            assert_eq!(guo_hall_only(&b), guo_hall_reference(&b));
        }
        let full = Bitmap::from_fn(17, 12, |_, _| true);
        assert_eq!(guo_hall_only(&full), guo_hall_reference(&full));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]
        #[test]
        fn random_small_bitmaps(b in small_bitmap()) {
            let out = thin(&b);
            prop_assert!(is_subset(&out, &b));
            prop_assert!(!has_reducible_block(&out), "\n{}", art(&out));
            prop_assert_eq!(out.count_components8(), b.count_components8());
            prop_assert_eq!(holes(&out), holes(&b));
            prop_assert_eq!(thin(&out), out);
        }

        #[test]
        fn contour_lists_match_full_scans_on_noise(b in small_bitmap()) {
            prop_assert_eq!(guo_hall_only(&b), guo_hall_reference(&b));
        }
    }
}
