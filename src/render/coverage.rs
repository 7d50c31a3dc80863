//! A drawing as pixels by exact-area accumulation, for animation frames.
//!
//! tiny-skia anti-aliases each path by supersampling four sub-scanlines
//! and sets up its blending pipeline for every path; a morph frame holds
//! thousands of strokes a few pixels wide, so that is most of the cost of a
//! GIF. Here every edge adds, to each pixel cell it crosses, the signed
//! area it leaves to its right; a running sum along each row then gives
//! every pixel its winding coverage, exactly (the method of LibArt and of
//! FreeType's grey rasterizer, also font-rs's). One pass per run of
//! identically painted items, instead of one rasterizer set-up per item.
//!
//! Within a run, coverage is the winding number clamped to 1, so strokes
//! that overlap come out as their union, as one SVG path of them would;
//! an even-odd fill folds its winding about the odd numbers. Frames are
//! painted in RGBA or, for outputs that keep only grey levels, in luma.

use tiny_skia::{FillRule, Pixmap};

use super::drawing::{Drawing, Item, Paint, Seg, SubPath};
use super::paint::{build_path, sk_stroke};
use crate::lines::bezier::Point;
use crate::raster::floor;
use crate::raster::luma::luma_of;

/// How far a chord of a flattened curve may stray from the curve, pixels.
/// The vertices are moved out to keep the curve's area (see
/// [`Coverage::cubic`]), so on a line two pixels wide no ink is lost on
/// average, and a point moves by at most two thirds of this.
const TOLERANCE: f32 = 0.1;

/// Coverage below this is left as paper (a 512th: no 8-bit channel moves).
const EPSILON: f32 = 1.0 / 512.0;

/// The signed-area accumulator of one canvas, reused from frame to frame.
/// Memory: 4 bytes per pixel.
///
/// It works on a window of the canvas, the whole of it unless
/// [`Coverage::window`] narrows it to the box of the next path: a morph
/// frame is thousands of thin strokes spread over the canvas, and an
/// accumulator the canvas's size keeps few of their cells in cache (each row
/// a stroke crosses was a miss: most of the time of a GIF frame's
/// rasterizing). Within a window the cells of one stroke lie together.
pub struct Coverage {
    /// The canvas, pixels.
    w: usize,
    h: usize,
    /// The window: its top left corner and size, pixels, within the canvas.
    x0: usize,
    y0: usize,
    ww: usize,
    wh: usize,
    /// The window's cells, row-major with its width; zero outside the spans
    /// touched since the last resolve.
    acc: Vec<f32>,
    /// The window's rows touched since the last resolve, `lo..hi`.
    rows: (usize, usize),
    /// Per window row, the blocks of `1 << shift` columns touched since the
    /// last resolve, one bit each. Between them a row's running sum stays
    /// as it is, so a resolve adds up only these cells and paints the gaps
    /// at one coverage: a long diagonal line resolves the cells along it,
    /// not the box it spans, and a run of strokes spread over the canvas
    /// the cells its strokes cross. Past the last, the sum is the closed
    /// outlines' total, zero.
    blocks: Vec<u64>,
    shift: u32,
    /// Per window row, the columns touched since the last resolve,
    /// `[first, last + 1)`: within its first and last block a thin
    /// stroke's row is a few cells of the block's sixteen or more, and the
    /// rest hold zero.
    spans: Vec<[u32; 2]>,
}

/// A row's span with no column touched.
const NO_SPAN: [u32; 2] = [u32::MAX, 0];

/// The fewest columns a block of [`Coverage::blocks`] spans, as a power of
/// two: a cache line of cells.
const BLOCK_SHIFT: u32 = 4;

/// The shift of the blocks for a window `ww` columns wide: 64 blocks or
/// fewer, each at least `1 << BLOCK_SHIFT` columns.
fn block_shift(ww: usize) -> u32 {
    let per_block = ww.div_ceil(64).max(1 << BLOCK_SHIFT);
    per_block.next_power_of_two().trailing_zeros()
}

impl Coverage {
    /// An empty accumulator for a `w × h` canvas.
    pub fn new(w: usize, h: usize) -> Coverage {
        Coverage {
            w,
            h,
            x0: 0,
            y0: 0,
            ww: w,
            wh: h,
            acc: vec![0.0; w * h],
            rows: (h, 0),
            blocks: vec![0; h],
            shift: block_shift(w),
            spans: vec![NO_SPAN; h],
        }
    }

    /// Narrows the accumulator to the canvas's pixels that `min..max`
    /// (pixels) touches, or widens it back to the whole canvas (`None`), for
    /// the paths added up to the next [`Coverage::resolve`]. Every path
    /// added then must lie within the box: the coverage outside the window
    /// is lost. Only between a resolve and the next add (it does nothing
    /// otherwise). The coverage inside is the same, to the bit, as without
    /// a window: coordinates stay the canvas's and only the cells' indices
    /// move. Cost: O(the window's rows).
    pub fn window(&mut self, bounds: Option<(Point, Point)>) {
        if self.rows.0 < self.rows.1 {
            return;
        }
        let (x0, y0, x1, y1) = match bounds {
            // NaN bounds compare false and give the whole canvas.
            Some((lo, hi)) if lo[0] <= hi[0] && lo[1] <= hi[1] => {
                let clip = |v: f32, n: usize| v.clamp(0.0, n as f32) as usize;
                // A cell's right neighbour takes the rest of its area, and a
                // piece crossing a row's top or bottom edge counts in that
                // row: one more column and row than the box covers.
                (
                    clip(floor(lo[0]), self.w),
                    clip(floor(lo[1]), self.h),
                    clip(floor(hi[0]) + 2.0, self.w),
                    clip(floor(hi[1]) + 1.0, self.h),
                )
            }
            _ => (0, 0, self.w, self.h),
        };
        (self.x0, self.y0) = (x0, y0);
        (self.ww, self.wh) = (x1.saturating_sub(x0), y1.saturating_sub(y0));
        self.rows = (self.wh, 0);
        self.shift = block_shift(self.ww);
    }

    /// Adds the edge from `a` to `b` (pixels; any part outside the canvas
    /// is clipped, keeping its effect on the pixels to its right). Cost:
    /// O(rows + columns it crosses).
    pub fn line(&mut self, a: Point, b: Point) {
        // One test for all four: a sum with a NaN or an infinity is not
        // finite (and finite coordinates this large draw nothing anyway).
        if !(a[0] + a[1] + b[0] + b[1]).is_finite() {
            return;
        }
        // Walk downwards; an upward edge winds the other way.
        let (dir, p, q) = if a[1] < b[1] {
            (1.0, a, b)
        } else if a[1] > b[1] {
            (-1.0, b, a)
        } else {
            return;
        };
        let top = p[1].max(self.y0 as f32);
        let bottom = q[1].min((self.y0 + self.wh) as f32);
        if top >= bottom || self.ww == 0 {
            return;
        }
        let dxdy = (q[0] - p[0]) / (q[1] - p[1]);
        let x_at = |y: f32| p[0] + (y - p[1]) * dxdy;
        // Through i32: a saturating cast to usize costs several times more,
        // and both values lie in 0..=h here. Rows are the canvas's; the
        // window's start at `y0`.
        let first = top as i32 as usize;
        let last = ((bottom as i32 as usize) + 1).min(self.y0 + self.wh);
        self.rows = (
            self.rows.0.min(first - self.y0),
            self.rows.1.max(last - self.y0),
        );
        let mut y0 = top;
        let mut x0 = x_at(top);
        for row in first..last {
            let y1 = ((row + 1) as f32).min(bottom);
            if y1 <= y0 {
                break;
            }
            let x1 = if y1 == bottom {
                x_at(bottom)
            } else {
                x0 + (y1 - y0) * dxdy
            };
            self.row_piece(row, x0, x1, dir * (y1 - y0));
            (x0, y0) = (x1, y1);
        }
    }

    /// The part of an edge within one row (of the canvas), from `xa` to
    /// `xb`, of signed height `d`: shared among the columns it crosses in
    /// proportion to its run through each (it is straight). The row's
    /// touched blocks are marked once here, not per cell: a flattened curve
    /// is mostly pieces within one or two cells.
    #[inline]
    fn row_piece(&mut self, row: usize, xa: f32, xb: f32, d: f32) {
        let (l, r) = if xa < xb { (xa, xb) } else { (xb, xa) };
        let first = floor(l);
        // Columns first..=floor(r) and the one after, in the window; a
        // piece reaching past its right edge leaves the sum non-zero up to
        // it, and one left of it lands on its first column.
        let (left, right) = (self.x0 as f32, (self.x0 + self.ww) as f32);
        let lo = (first.clamp(left, right - 1.0) - left) as u32;
        let hi = ((floor(r) + 2.0).clamp(left + 1.0, right) - left) as u32;
        let wrow = row - self.y0;
        // Blocks lo >> shift ..= (hi - 1) >> shift; the last is below 64.
        let (a, b) = (lo >> self.shift, (hi - 1) >> self.shift);
        self.blocks[wrow] |= (u64::MAX >> (63 - b)) & (u64::MAX << a);
        let span = &mut self.spans[wrow];
        *span = [span[0].min(lo), span[1].max(hi)];
        let base = wrow * self.ww;
        if r <= first + 1.0 {
            self.cell(base, first, 0.5 * (l + r), d);
            return;
        }
        let per_px = d / (r - l);
        let mut x = l;
        let mut c = first;
        // Columns left of the window all land on its first: merge them.
        if c < left {
            let end = r.min(left);
            self.cell(base, left - 1.0, 0.0, per_px * (end - l));
            x = end;
            c = left;
        }
        // Right of the window the rest covers nothing.
        while x < r && c < right {
            let end = (c + 1.0).min(r);
            self.cell(base, c, 0.5 * (x + end), per_px * (end - x));
            x = end;
            c += 1.0;
        }
    }

    /// A piece of edge inside column `c` (of the canvas) of the window's
    /// row starting at `base`, at mean x `xm`, of signed height `d`: the
    /// cell gets the area right of the piece, the next cell the rest, so the
    /// running sum holds `d` from there on.
    #[inline]
    fn cell(&mut self, base: usize, c: f32, xm: f32, d: f32) {
        if c < self.x0 as f32 {
            self.acc[base] += d;
            return;
        }
        let ci = c as i32 as usize - self.x0;
        if ci >= self.ww {
            return;
        }
        let f = (xm - c).clamp(0.0, 1.0);
        self.acc[base + ci] += d * (1.0 - f);
        if ci + 1 < self.ww {
            self.acc[base + ci + 1] += d * f;
        }
    }

    /// Adds a cubic Bézier from `a`, flattened within [`TOLERANCE`].
    fn cubic(&mut self, a: Point, c1: Point, c2: Point, b: Point) {
        // A polyline of n pieces strays at most 3/4 · max |second
        // difference| / n² from the cubic.
        let dd = |p: Point, q: Point, r: Point| {
            let (x, y) = (p[0] - 2.0 * q[0] + r[0], p[1] - 2.0 * q[1] + r[1]);
            x * x + y * y
        };
        let m = dd(a, c1, c2).max(dd(c1, c2, b)).sqrt();
        let n = ((0.75 * m / TOLERANCE).sqrt().ceil() as i32).clamp(1, 256) as usize;
        // Forward differences of the polynomial at steps of 1/n: three
        // additions per point instead of its evaluation.
        let h = 1.0 / n as f32;
        let mut p = a;
        let (mut d1, mut d2, mut d3) = ([0.0f32; 2], [0.0f32; 2], [0.0f32; 2]);
        for k in 0..2 {
            // The power-basis coefficients: p(t) = a + c·t + q·t² + e·t³.
            let c = 3.0 * (c1[k] - a[k]);
            let q = 3.0 * (c2[k] - 2.0 * c1[k] + a[k]);
            let e = b[k] - 3.0 * c2[k] + 3.0 * c1[k] - a[k];
            d1[k] = c * h + q * h * h + e * h * h * h;
            d2[k] = 2.0 * q * h * h + 6.0 * e * h * h * h;
            d3[k] = 6.0 * e * h * h * h;
        }
        // Chords cut inside the curve, each by two thirds of its sagitta
        // (h²/8 of the curvature vector) on average: each inner vertex is
        // moved out by that much, a twelfth of the second difference
        // centred on it, so the polygon keeps the curve's area to fourth
        // order and strays from it by less than a chord alone would.
        let mut at = a;
        for _ in 1..n {
            p = [p[0] + d1[0], p[1] + d1[1]];
            let q = [p[0] - d2[0] / 12.0, p[1] - d2[1] / 12.0];
            self.line(at, q);
            at = q;
            d1 = [d1[0] + d2[0], d1[1] + d2[1]];
            d2 = [d2[0] + d3[0], d2[1] + d3[1]];
        }
        // The last point exactly, so a chain's pieces meet without a gap.
        self.line(at, b);
    }

    /// Adds a sub-path as a filled outline (an open one is closed by a
    /// straight line, as a fill closes it).
    pub fn sub_path(&mut self, sp: &SubPath) {
        let mut at = sp.start;
        for seg in &sp.segs {
            match *seg {
                Seg::Line(p) => {
                    self.line(at, p);
                    at = p;
                }
                Seg::Cubic(c1, c2, p) => {
                    self.cubic(at, c1, c2, p);
                    at = p;
                }
            }
        }
        self.line(at, sp.start);
    }

    /// Adds a tiny-skia path (a stroke's outline) as filled.
    fn sk_path(&mut self, path: &tiny_skia::Path) {
        use tiny_skia::PathSegment as S;
        let pt = |p: tiny_skia::Point| [p.x, p.y];
        let (mut start, mut at) = ([0.0; 2], [0.0; 2]);
        for seg in path.segments() {
            match seg {
                S::MoveTo(p) => {
                    self.line(at, start);
                    start = pt(p);
                    at = start;
                }
                S::LineTo(p) => {
                    self.line(at, pt(p));
                    at = pt(p);
                }
                S::QuadTo(c, p) => {
                    // The quadratic as the cubic it is.
                    let (c, p) = (pt(c), pt(p));
                    let c1 = [
                        at[0] + 2.0 / 3.0 * (c[0] - at[0]),
                        at[1] + 2.0 / 3.0 * (c[1] - at[1]),
                    ];
                    let c2 = [
                        p[0] + 2.0 / 3.0 * (c[0] - p[0]),
                        p[1] + 2.0 / 3.0 * (c[1] - p[1]),
                    ];
                    self.cubic(at, c1, c2, p);
                    at = p;
                }
                S::CubicTo(c1, c2, p) => {
                    self.cubic(at, pt(c1), pt(c2), pt(p));
                    at = pt(p);
                }
                S::Close => {
                    self.line(at, start);
                    at = start;
                }
            }
        }
        self.line(at, start);
    }

    /// Calls `f(pixel index, coverage)` for every pixel with coverage
    /// (`0..=1`) and clears the accumulator. Under the non-zero rule the
    /// coverage is the winding number's size clamped to 1; under even-odd
    /// it folds about the odd numbers (1 − |w − 1| on 0..=2, and so on), as
    /// FreeType's grey rasterizer resolves it: exact wherever one edge
    /// crosses a pixel. Cost: O(the span of pixels touched in each row).
    pub fn resolve(&mut self, rule: FillRule, mut f: impl FnMut(usize, f32)) {
        let coverage = |sum: f32| match rule {
            FillRule::Winding => sum.abs().min(1.0),
            FillRule::EvenOdd => even_odd(sum),
        };
        let (lo, hi) = self.rows;
        let block = 1usize << self.shift;
        for row in lo..hi.min(self.wh) {
            let mut bits = std::mem::take(&mut self.blocks[row]);
            let [lo, hi] = std::mem::replace(&mut self.spans[row], NO_SPAN);
            let (lo, hi) = (lo as usize, hi as usize);
            let cells = &mut self.acc[row * self.ww..(row + 1) * self.ww];
            let pixel = (self.y0 + row) * self.w + self.x0;
            let mut sum = 0.0f32;
            let mut x = 0;
            while bits != 0 {
                let start = (bits.trailing_zeros() as usize) << self.shift;
                bits &= bits - 1;
                let end = (start + block).min(self.ww);
                // Untouched cells hold zero, those of the gap and those of
                // the block outside the row's span: the coverage there is
                // that of the sum so far, for every pixel of it.
                let (from, to) = (start.max(lo).min(end), end.min(hi).max(start));
                let c = coverage(sum);
                if c > EPSILON {
                    paint_run(&mut f, pixel + x..pixel + from, c);
                }
                for (i, a) in cells[from..to.max(from)].iter_mut().enumerate() {
                    sum += *a;
                    *a = 0.0;
                    let c = coverage(sum);
                    if c > EPSILON {
                        f(pixel + from + i, c);
                    }
                }
                let c = coverage(sum);
                if c > EPSILON {
                    paint_run(&mut f, pixel + to.max(from)..pixel + end, c);
                }
                x = end;
            }
        }
        self.rows = (self.wh, 0);
    }
}

/// Calls `f(i, c)` for every pixel `i` of `run`: the pixels of a row
/// between the cells that carry coverage, which all have the same. Kept
/// out of line so the hot loop over cells keeps `f` inlined.
#[inline(never)]
fn paint_run(f: &mut impl FnMut(usize, f32), run: std::ops::Range<usize>, c: f32) {
    run.for_each(|i| f(i, c));
}

/// The even-odd coverage of a winding sum: its distance to the nearest
/// even number, at most 1. The remainder by 2 is taken without `%`, which
/// is a software routine on `f32` (a tenth of the time of a morph of line
/// art went there): below 2 it is the sum itself, and above,
/// `s − 2·⌊s/2⌋` is exact (the halving and the doubling are, and the
/// difference of two floats within a factor of two of each other is), so
/// the result is the same for every sum.
#[inline]
fn even_odd(sum: f32) -> f32 {
    let s = sum.abs();
    let m = if s < 2.0 { s } else { s - 2.0 * floor(0.5 * s) };
    if m > 1.0 {
        2.0 - m
    } else {
        m
    }
}

/// A canvas that frames are painted on, opaque: RGBA ([`Pixmap`]) for
/// pictures, or one luma byte a pixel ([`LumaCanvas`]) for outputs that
/// keep only grey levels (GIF, APNG, the ink of a frame), which is a
/// quarter of the memory to clear, blend and read.
pub trait Surface: Sized + Send {
    /// A canvas of `w × h` pixels; `None` when the size cannot be held.
    fn new(w: u32, h: u32) -> Option<Self>;
    /// Paints every pixel `paper`.
    fn clear(&mut self, paper: [u8; 3]);
    /// Paints pixel `i` (row-major) `color`, opaque.
    fn set(&mut self, i: usize, color: [u8; 3]);
    /// Paints `color` at `opacity` over the pixels by the coverage in `cov`
    /// under `rule`, and clears it.
    fn composite(&mut self, cov: &mut Coverage, rule: FillRule, color: [u8; 3], opacity: f32);

    /// Paints every pixel `i` (row-major, as far as both reach) opaque in
    /// `shades[level[i]]` (a level past the last shade takes the last) and
    /// zeroes `level`: a frame of grey levels through its palette.
    fn paint_levels(&mut self, level: &mut [u16], shades: &[[u8; 3]]) {
        let Some(&last) = shades.last() else {
            return;
        };
        // Most of a frame is bare paper: cleared to it at once, and only
        // the rest painted.
        self.clear(shades[0]);
        for (i, g) in level.iter_mut().enumerate() {
            if *g > 0 {
                self.set(i, shades.get(*g as usize).copied().unwrap_or(last));
                *g = 0;
            }
        }
    }
}

/// `dst` moved towards `ink` by `a` (`0..=1`), rounded to a byte.
#[inline]
fn blend(dst: u8, ink: f32, a: f32) -> u8 {
    let f = dst as f32;
    (f + (ink - f) * a + 0.5) as u8
}

impl Surface for Pixmap {
    fn new(w: u32, h: u32) -> Option<Self> {
        Pixmap::new(w, h)
    }

    fn clear(&mut self, [r, g, b]: [u8; 3]) {
        self.fill(tiny_skia::Color::from_rgba8(r, g, b, 255));
    }

    fn set(&mut self, i: usize, [r, g, b]: [u8; 3]) {
        if let Some(px) = self.data_mut().get_mut(4 * i..4 * i + 4) {
            px.copy_from_slice(&[r, g, b, 255]);
        }
    }

    fn composite(&mut self, cov: &mut Coverage, rule: FillRule, color: [u8; 3], opacity: f32) {
        let data = self.data_mut();
        let ink = color.map(|c| c as f32);
        cov.resolve(rule, |i, c| {
            let a = c * opacity;
            for (v, &k) in data[4 * i..4 * i + 3].iter_mut().zip(&ink) {
                *v = blend(*v, k, a);
            }
        });
    }
}

/// A grey canvas: the 8-bit luma ([`luma_of`]) of each pixel, row-major.
/// Blending luma is blending the colours and taking the luma of the
/// result, up to rounding; for grey paper and ink it is the same bytes.
pub struct LumaCanvas {
    width: usize,
    data: Vec<u8>,
}

impl LumaCanvas {
    /// The pixels, row-major.
    pub fn data(&self) -> &[u8] {
        &self.data
    }

    /// The width, pixels.
    pub fn width(&self) -> usize {
        self.width
    }
}

impl Surface for LumaCanvas {
    fn new(w: u32, h: u32) -> Option<Self> {
        let n = (w as usize).checked_mul(h as usize)?;
        (n > 0).then(|| LumaCanvas {
            width: w as usize,
            data: vec![0; n],
        })
    }

    fn clear(&mut self, [r, g, b]: [u8; 3]) {
        self.data.fill(luma_of(r, g, b));
    }

    fn set(&mut self, i: usize, [r, g, b]: [u8; 3]) {
        if let Some(v) = self.data.get_mut(i) {
            *v = luma_of(r, g, b);
        }
    }

    fn composite(&mut self, cov: &mut Coverage, rule: FillRule, [r, g, b]: [u8; 3], opacity: f32) {
        let data = &mut self.data;
        let ink = luma_of(r, g, b) as f32;
        cov.resolve(rule, |i, c| data[i] = blend(data[i], ink, c * opacity));
    }

    /// Each shade's luma is taken once, and every pixel written from that
    /// table: a byte a pixel, so the pass over paper costs no more than the
    /// clear it replaces.
    fn paint_levels(&mut self, level: &mut [u16], shades: &[[u8; 3]]) {
        let lumas: Vec<u8> = shades.iter().map(|&[r, g, b]| luma_of(r, g, b)).collect();
        let Some(&last) = lumas.last() else {
            return;
        };
        if level.len() < self.data.len() {
            self.data.fill(lumas[0]);
        }
        for (v, g) in self.data.iter_mut().zip(level.iter_mut()) {
            *v = lumas.get(*g as usize).copied().unwrap_or(last);
            *g = 0;
        }
        level.iter_mut().skip(self.data.len()).for_each(|g| *g = 0);
    }
}

/// Renders a drawing at its size (photo pixels, no view) onto `surface`
/// (the drawing's size), with `cov` as scratch (its size). Opaque fills
/// and every even-odd fill are composited one by one, opaque strokes one
/// sub-path at a time, runs of translucent items painted alike (colour,
/// opacity, paint) as one. Cost: O(path length + the row spans each
/// composite covers).
pub fn render_frame<S: Surface>(drawing: &Drawing, surface: &mut S, cov: &mut Coverage) {
    surface.clear(drawing.paper);
    let items: Vec<&Item> = drawing.layers.iter().flat_map(|l| &l.items).collect();
    let mut i = 0;
    while i < items.len() {
        let first = items[i];
        let opacity = first.opacity.clamp(0.0, 1.0);
        match first.paint {
            // An SVG viewer fills each even-odd path by itself: windings of
            // two paths must not cancel.
            Paint::Fill { even_odd: true } => {
                cov.window(bounds(&first.paths, reach(first)));
                add_item(first, cov);
                surface.composite(cov, FillRule::EvenOdd, first.color, opacity);
                i += 1;
            }
            // Opaque strokes one sub-path at a time, as an SVG viewer
            // paints them: where two cross inside a pixel, the clamped
            // winding of both would count their overlap twice (a hatched
            // frame came out 6 grey levels darker than its portrait).
            Paint::Stroke { width, cap, join } if opacity >= 1.0 => {
                let stroke = sk_stroke(width, cap, join);
                for k in 0..first.paths.len() {
                    let one = &first.paths[k..k + 1];
                    cov.window(bounds(one, reach(first)));
                    add_stroke(one, &stroke, cov);
                    surface.composite(cov, FillRule::Winding, first.color, opacity);
                }
                i += 1;
            }
            // An opaque fill by itself, for the same reason.
            Paint::Fill { .. } if opacity >= 1.0 => {
                cov.window(bounds(&first.paths, reach(first)));
                add_item(first, cov);
                surface.composite(cov, FillRule::Winding, first.color, opacity);
                i += 1;
            }
            _ => {
                let mut j = i;
                while j < items.len() && (j == i || runs_with(first, items[j])) {
                    j += 1;
                }
                let run = &items[i..j];
                cov.window(
                    run.iter()
                        .filter_map(|it| bounds(&it.paths, reach(it)))
                        .reduce(union),
                );
                run.iter().for_each(|it| add_item(it, cov));
                surface.composite(cov, FillRule::Winding, first.color, opacity);
                i = j;
            }
        }
    }
}

/// How far an item's ink may reach past its paths' points, pixels: a fill
/// lies within their hull, and its flattened polygon strays past that by
/// less than [`TOLERANCE`] (a vertex moves out by at most a ninth of it,
/// see [`Coverage::cubic`]); a stroke's outline reaches half its width
/// out, a miter join up to the miter limit (tiny-skia's 4) times that.
fn reach(item: &Item) -> f32 {
    match item.paint {
        Paint::Fill { .. } => TOLERANCE,
        Paint::Stroke { width, .. } => 2.0 * width.max(0.0) + 1.0 + TOLERANCE,
    }
}

/// The box of the points (ends and control points, so the curves are
/// inside) of `paths`, grown by `pad` pixels; `None` for no points.
fn bounds(paths: &[SubPath], pad: f32) -> Option<(Point, Point)> {
    let mut lo = [f32::INFINITY; 2];
    let mut hi = [f32::NEG_INFINITY; 2];
    let mut add = |p: Point| {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    };
    for sp in paths {
        add(sp.start);
        for seg in &sp.segs {
            match *seg {
                Seg::Line(p) => add(p),
                Seg::Cubic(c1, c2, p) => [c1, c2, p].into_iter().for_each(&mut add),
            }
        }
    }
    (lo[0] <= hi[0]).then(|| ([lo[0] - pad, lo[1] - pad], [hi[0] + pad, hi[1] + pad]))
}

/// The box holding two boxes.
fn union((a0, a1): (Point, Point), (b0, b1): (Point, Point)) -> (Point, Point) {
    (
        [a0[0].min(b0[0]), a0[1].min(b0[1])],
        [a1[0].max(b1[0]), a1[1].max(b1[1])],
    )
}

/// Whether `b` joins a run that `a` (never an even-odd fill) started: the
/// same colour, opacity and paint. A run is composited once, as an SVG group with
/// an opacity is: right for a cross-faded part of a morph, whose strokes
/// fade together; where two strokes translucent in themselves overlap, an
/// SVG viewer draws that spot darker than this does.
fn runs_with(a: &Item, b: &Item) -> bool {
    a.opacity == b.opacity && a.color == b.color && a.paint == b.paint
}

fn add_item(item: &Item, cov: &mut Coverage) {
    match item.paint {
        Paint::Fill { .. } => item.paths.iter().for_each(|sp| cov.sub_path(sp)),
        Paint::Stroke { width, cap, join } => {
            add_stroke(&item.paths, &sk_stroke(width, cap, join), cov)
        }
    }
}

fn add_stroke(paths: &[SubPath], stroke: &tiny_skia::Stroke, cov: &mut Coverage) {
    if let Some(outline) = build_path(paths).and_then(|p| p.stroke(stroke, 1.0)) {
        cov.sk_path(&outline);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn even_odd_coverage_is_the_remainder_by_two_folded() {
        let reference = |sum: f32| {
            let m = sum.abs() % 2.0;
            if m > 1.0 {
                2.0 - m
            } else {
                m
            }
        };
        let mut sums = vec![0.0f32, -0.0, 1.0, 2.0, 3.0, 4.0, 1e7, 3e7, f32::MAX];
        let mut v = -9.0f32;
        while v < 9.0 {
            sums.extend([v, v + 1e-6, v - 1e-6, v * 1e5 + 0.25]);
            v += 0.013;
        }
        for s in sums {
            assert_eq!(even_odd(s).to_bits(), reference(s).to_bits(), "{s}");
        }
        assert!(even_odd(f32::NAN).is_nan() && even_odd(f32::INFINITY).is_nan());
        assert_eq!(even_odd(2.5), 0.5);
        assert_eq!(even_odd(-3.25), 0.75);
    }

    /// A drawing of one layer on white paper.
    fn drawing(width: u32, height: u32, items: Vec<Item>) -> Drawing {
        Drawing {
            width,
            height,
            paper: [255, 255, 255],
            layers: vec![crate::render::drawing::Layer {
                id: "t".into(),
                items,
            }],
        }
    }

    /// The coverage of every pixel after adding `paths` as fills.
    fn coverage(w: usize, h: usize, paths: &[SubPath]) -> Vec<f32> {
        let mut cov = Coverage::new(w, h);
        paths.iter().for_each(|p| cov.sub_path(p));
        let mut out = vec![0.0; w * h];
        cov.resolve(FillRule::Winding, |i, c| out[i] = c);
        out
    }

    fn rect(x0: f32, y0: f32, x1: f32, y1: f32) -> SubPath {
        SubPath::from_points(&[[x0, y0], [x1, y0], [x1, y1], [x0, y1]], true).unwrap()
    }

    #[test]
    fn a_pixel_aligned_square_covers_its_pixels_exactly() {
        let c = coverage(6, 5, &[rect(1.0, 1.0, 4.0, 3.0)]);
        for y in 0..5 {
            for x in 0..6 {
                let inside = (1..4).contains(&x) && (1..3).contains(&y);
                assert_eq!(c[y * 6 + x], if inside { 1.0 } else { 0.0 }, "{x},{y}");
            }
        }
    }

    #[test]
    fn strokes_apart_in_one_block_and_across_blocks_keep_their_gaps() {
        // Three bars in the same rows: two within one 16-column block with
        // paper between them, one in a later block; one of them half a
        // pixel off the grid, so its edge cells are halves.
        let bars = [
            rect(1.0, 1.0, 3.0, 4.0),
            rect(8.5, 1.0, 10.5, 4.0),
            rect(40.0, 1.0, 42.0, 4.0),
        ];
        let c = coverage(64, 5, &bars);
        for y in 0..5 {
            for x in 0..64 {
                let rows = (1..4).contains(&y);
                let want = match x {
                    1 | 2 | 9 | 40 | 41 if rows => 1.0,
                    8 | 10 if rows => 0.5,
                    _ => 0.0,
                };
                assert_eq!(c[y * 64 + x], want, "{x},{y}");
            }
        }
    }

    #[test]
    fn coverage_is_the_area_inside_each_pixel() {
        // A square offset by a quarter pixel, and a right triangle whose
        // hypotenuse halves one pixel.
        let c = coverage(4, 4, &[rect(1.25, 1.0, 2.25, 2.0)]);
        assert!((c[4 + 1] - 0.75).abs() < 1e-5 && (c[4 + 2] - 0.25).abs() < 1e-5);
        let tri = SubPath::from_points(&[[1.0, 1.0], [2.0, 1.0], [1.0, 2.0]], true).unwrap();
        let c = coverage(4, 4, &[tri]);
        assert!((c[4 + 1] - 0.5).abs() < 1e-5, "{}", c[5]);
        // The total is the polygon's area, whichever way round it runs.
        let poly: [Point; 3] = [[0.3, 0.2], [3.7, 0.9], [2.1, 3.6]];
        let area = 0.5
            * ((poly[1][0] - poly[0][0]) * (poly[2][1] - poly[0][1])
                - (poly[2][0] - poly[0][0]) * (poly[1][1] - poly[0][1]))
                .abs();
        for order in [poly, [poly[2], poly[1], poly[0]]] {
            let c = coverage(4, 4, &[SubPath::from_points(&order, true).unwrap()]);
            assert!((c.iter().sum::<f32>() - area).abs() < 1e-4);
        }
    }

    #[test]
    fn overlapping_fills_are_their_union_and_outside_parts_are_clipped() {
        let c = coverage(4, 4, &[rect(0.0, 0.0, 3.0, 3.0), rect(1.0, 1.0, 4.0, 4.0)]);
        assert_eq!(c[5], 1.0);
        assert_eq!(c.iter().sum::<f32>(), 14.0);
        // A square mostly off the canvas on every side covers all of it.
        let c = coverage(3, 2, &[rect(-10.0, -7.0, 20.0, 9.0)]);
        assert!(c.iter().all(|&v| v == 1.0), "{c:?}");
        // One off the left edge still covers the pixels to its right.
        let c = coverage(3, 1, &[rect(-5.0, 0.0, 1.5, 1.0)]);
        assert_eq!(c, [1.0, 0.5, 0.0]);
    }

    #[test]
    fn a_window_on_a_path_gives_the_same_coverage_to_the_bit() {
        let (w, h) = (40, 30);
        // Shapes inside the canvas, across each of its edges, a thin
        // diagonal sliver, a curve, and one wholly off the canvas.
        let shapes = [
            vec![rect(3.3, 4.6, 9.1, 8.2)],
            vec![rect(-5.5, 10.2, 4.7, 14.9)],
            vec![rect(35.2, -3.1, 46.0, 2.5)],
            vec![rect(12.0, 27.5, 20.5, 33.0)],
            vec![
                SubPath::from_points(&[[5.2, 25.1], [33.7, 3.4], [34.4, 4.2], [6.1, 25.8]], true)
                    .unwrap(),
            ],
            vec![SubPath {
                start: [20.0, 10.0],
                segs: vec![
                    Seg::Cubic([30.0, 2.0], [38.0, 20.0], [22.0, 24.0]),
                    Seg::Line([18.5, 16.25]),
                ],
                closed: true,
            }],
            vec![rect(50.0, 40.0, 60.0, 45.0)],
        ];
        // One accumulator for all, windowed in turn, as frames reuse it.
        let mut cov = Coverage::new(w, h);
        for paths in &shapes {
            let whole = coverage(w, h, paths);
            cov.window(bounds(paths, TOLERANCE));
            paths.iter().for_each(|p| cov.sub_path(p));
            let mut windowed = vec![0.0f32; w * h];
            cov.resolve(FillRule::Winding, |i, c| windowed[i] = c);
            let bits = |v: &[f32]| v.iter().map(|c| c.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&windowed), bits(&whole), "{paths:?}");
        }
        // Back to the whole canvas, and the accumulator was left clean.
        cov.window(None);
        assert!(cov.acc.iter().all(|&a| a == 0.0));
        let all: Vec<SubPath> = shapes.concat();
        all.iter().for_each(|p| cov.sub_path(p));
        let mut whole = vec![0.0f32; w * h];
        cov.resolve(FillRule::Winding, |i, c| whole[i] = c);
        assert_eq!(whole, coverage(w, h, &all));
    }

    #[test]
    fn a_circle_of_cubics_has_the_area_of_the_circle() {
        const K: f32 = 0.552_284_8 * 5.0;
        let (cx, cy) = (8.0, 8.0);
        let circle = SubPath {
            start: [cx + 5.0, cy],
            segs: vec![
                Seg::Cubic([cx + 5.0, cy + K], [cx + K, cy + 5.0], [cx, cy + 5.0]),
                Seg::Cubic([cx - K, cy + 5.0], [cx - 5.0, cy + K], [cx - 5.0, cy]),
                Seg::Cubic([cx - 5.0, cy - K], [cx - K, cy - 5.0], [cx, cy - 5.0]),
                Seg::Cubic([cx + K, cy - 5.0], [cx + 5.0, cy - K], [cx + 5.0, cy]),
            ],
            closed: true,
        };
        let c = coverage(16, 16, &[circle]);
        let area: f32 = c.iter().sum();
        assert!((area - std::f32::consts::PI * 25.0).abs() < 0.4, "{area}");
        assert!(c[8 * 16 + 8] > 0.9999);
        assert_eq!(c[0], 0.0);
    }

    #[test]
    fn even_odd_folds_the_winding_and_keeps_edge_coverage() {
        // Two squares wound the same way, the inner one's edges half-way
        // through pixels: windings 1 and 2.
        let mut cov = Coverage::new(8, 1);
        for sp in [rect(0.0, 0.0, 8.0, 1.0), rect(2.5, 0.0, 5.5, 1.0)] {
            cov.sub_path(&sp);
        }
        let mut out = [0.0f32; 8];
        cov.resolve(FillRule::EvenOdd, |i, c| out[i] = c);
        assert_eq!(out, [1.0, 1.0, 0.5, 0.0, 0.0, 0.5, 1.0, 1.0]);
        // The same under non-zero is all ink, and the accumulator was
        // cleared by the first resolve.
        for sp in [rect(0.0, 0.0, 8.0, 1.0), rect(2.5, 0.0, 5.5, 1.0)] {
            cov.sub_path(&sp);
        }
        cov.resolve(FillRule::Winding, |i, c| out[i] = c);
        assert_eq!(out, [1.0; 8]);
    }

    #[test]
    fn painting_levels_is_clearing_and_setting_each_inked_pixel() {
        let shades: Vec<[u8; 3]> = (0..=8u8)
            .map(|g| [255 - 20 * g, 250 - 25 * g, 240 - 30 * g])
            .collect();
        // Levels 9 and 10 lie past the last shade, which they take.
        let levels: Vec<u16> = (0..30u16).map(|i| (i * 7) % 11).collect();
        let mut fast = LumaCanvas::new(6, 5).unwrap();
        let mut left = levels.clone();
        fast.paint_levels(&mut left, &shades);
        assert!(left.iter().all(|&g| g == 0));
        let mut slow = LumaCanvas::new(6, 5).unwrap();
        slow.clear(shades[0]);
        for (i, &g) in levels.iter().enumerate() {
            if g > 0 {
                slow.set(i, shades[(g as usize).min(8)]);
            }
        }
        assert_eq!(fast.data(), slow.data());
        // The colour canvas paints by the trait's own loop: its luma is the
        // grey canvas's.
        let mut rgba = Pixmap::new(6, 5).unwrap();
        let mut left = levels.clone();
        rgba.paint_levels(&mut left, &shades);
        let luma: Vec<u8> = rgba
            .data()
            .chunks_exact(4)
            .map(|p| luma_of(p[0], p[1], p[2]))
            .collect();
        assert_eq!(luma, fast.data());
    }

    #[test]
    fn a_luma_canvas_is_the_luma_of_the_colour_frame() {
        use crate::render::drawing::{LineCap, LineJoin};
        let stroke = Paint::Stroke {
            width: 1.5,
            cap: LineCap::Round,
            join: LineJoin::Round,
        };
        let line = SubPath::from_points(&[[3.0, 4.0], [27.0, 17.0]], false).unwrap();
        let ring = vec![rect(14.0, 2.0, 28.0, 12.0), rect(17.0, 5.0, 24.5, 8.5)];
        let items = |ink: [u8; 3], tint: [u8; 3]| {
            let mut a = Item::black(
                vec![rect(2.0, 2.0, 12.5, 12.5)],
                Paint::Fill { even_odd: false },
                0.6,
            );
            a.color = tint;
            let mut b = Item::black(vec![line.clone()], stroke, 1.0);
            b.color = ink;
            let mut c = Item::black(ring.clone(), Paint::Fill { even_odd: true }, 1.0);
            c.color = ink;
            vec![a, b, c]
        };
        for (ink, tint, most) in [
            ([0, 0, 0], [90, 90, 90], 0),
            ([20, 40, 160], [200, 60, 30], 2),
        ] {
            let d = drawing(30, 20, items(ink, tint));
            let mut rgba = Pixmap::new(30, 20).unwrap();
            render_frame(&d, &mut rgba, &mut Coverage::new(30, 20));
            let mut grey = LumaCanvas::new(30, 20).unwrap();
            render_frame(&d, &mut grey, &mut Coverage::new(30, 20));
            for (p, &l) in rgba.data().chunks_exact(4).zip(grey.data()) {
                let want = luma_of(p[0], p[1], p[2]) as i32;
                assert!((want - l as i32).abs() <= most, "{want} {l}");
            }
        }
    }

    #[test]
    fn a_frame_matches_tiny_skia_and_composites_opacity() {
        use crate::render::drawing::{LineCap, LineJoin};
        let item = Item::black;
        let stroke = Paint::Stroke {
            width: 2.0,
            cap: LineCap::Round,
            join: LineJoin::Round,
        };
        let line = SubPath::from_points(&[[4.0, 5.0], [30.0, 21.0]], false).unwrap();
        let drawing = drawing(
            40,
            30,
            vec![
                item(
                    vec![rect(2.0, 2.0, 12.0, 12.0)],
                    Paint::Fill { even_odd: false },
                    0.5,
                ),
                item(vec![line], stroke, 1.0),
                item(
                    vec![rect(20.0, 2.0, 36.0, 12.0), rect(24.0, 5.0, 30.0, 9.0)],
                    Paint::Fill { even_odd: true },
                    1.0,
                ),
            ],
        );
        let mut ours = Pixmap::new(40, 30).unwrap();
        render_frame(&drawing, &mut ours, &mut Coverage::new(40, 30));
        let theirs =
            crate::render::paint::render_at_size(&drawing, super::super::View::whole(40, 30))
                .unwrap();
        let (a, b) = (ours.data(), theirs.data());
        // Half-opaque paint over paper inside the first square.
        assert_eq!(a[4 * (3 * 40 + 3)], 128);
        // The even-odd hole is paper, its ring ink.
        assert_eq!(a[4 * (7 * 40 + 27)], 255);
        assert_eq!(a[4 * (3 * 40 + 22)], 0);
        // Everywhere within a few grey levels of tiny-skia's picture, and
        // the same amount of ink.
        let diff = a
            .iter()
            .zip(b)
            .map(|(&x, &y)| (x as i32 - y as i32).abs())
            .max()
            .unwrap();
        assert!(diff <= 40, "{diff}");
        let ink = |d: &[u8]| d.chunks(4).map(|p| 255 - p[0] as u32).sum::<u32>() as f32;
        assert!(
            (ink(a) / ink(b) - 1.0).abs() < 0.03,
            "{} {}",
            ink(a),
            ink(b)
        );
    }

    #[test]
    fn opaque_strokes_that_overlap_in_a_pixel_are_painted_one_after_the_other() {
        use crate::render::drawing::{LineCap, LineJoin};
        // Two 1 px lines on the same centre line, each half over rows 14
        // and 15: an SVG viewer paints the second over the first, half of
        // what is left (255 → 128 → 64); a clamped winding would give 0.
        let stroke = Paint::Stroke {
            width: 1.0,
            cap: LineCap::Butt,
            join: LineJoin::Miter,
        };
        let line = || SubPath::from_points(&[[2.0, 15.0], [30.0, 15.0]], false).unwrap();
        for items in [
            vec![Item::black(vec![line(), line()], stroke, 1.0)],
            vec![
                Item::black(vec![line()], stroke, 1.0),
                Item::black(vec![line()], stroke, 1.0),
            ],
        ] {
            let d = drawing(32, 30, items);
            let mut p = Pixmap::new(32, 30).unwrap();
            render_frame(&d, &mut p, &mut Coverage::new(32, 30));
            for y in [14, 15] {
                let v = p.data()[4 * (y * 32 + 16)] as i32;
                assert!((v - 64).abs() <= 1, "row {y}: {v}");
            }
        }
    }
}
