//! The stroke-mode morph: every stroke, region boundary and dot of portrait
//! A travels to the nearest ink of B, and every one of B comes from the
//! nearest ink of A, as whole curves rather than scattered pixels (a
//! line-layer stroke's samples that a split leaves alone stay where they
//! are and fade out).
//!
//! Each A stroke's samples `p` move to `f(p)`, the nearest ink pixel of B by
//! the exact feature transform; the moved samples are refitted with the
//! *same* fit structure (breakpoints and parameters), so the start and end
//! curves have identical command structure and interpolating their control
//! points is exactly the fit of every in-between (see `lines::fit::refit`).
//! Where the targets of consecutive samples jump apart (they land on
//! different lines of B), a single path would draw a long false segment
//! across the gap, so the stroke is split there and each piece follows its
//! own part of B. B's strokes are treated the same way with `g`.
//!
//! Written by hand: it is the heart of the animation.

use crate::lines::bezier::{lerp_point, Cubic, Point};
use crate::lines::fit::{fit, refit, Fit, FitParams};
use crate::morph::MorphError;
use crate::raster::dt::{feature_transform_metric, FeatureTransform, Metric};
use crate::raster::Bitmap;
use crate::scene::{Region, Scene, SceneDot, Stroke};

/// The two ends of a stroke-mode morph: scenes with the same strokes,
/// regions, dots and solids in the same order and with the same curve
/// structure, `start` looking like A and `end` like B.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenePair {
    /// The first frame: A's curves, and B's curves collapsed onto A's ink.
    pub start: Scene,
    /// The last frame: A's curves moved onto B's ink (but for the lone
    /// samples of torn line-layer strokes, which stay and fade out), and
    /// B's curves.
    pub end: Scene,
    /// How many items of each list come from A (the rest come from B).
    pub from_a: Counts,
}

/// How many items of each list of a scene.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    /// Strokes.
    pub strokes: usize,
    /// Two-tone regions.
    pub regions: usize,
    /// Dots.
    pub dots: usize,
    /// The line layer's solid areas (which never move: they cross-fade).
    pub solids: usize,
}

/// What the two-tone region boundaries do during the morph.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RegionMotion {
    /// They travel like strokes, split where their targets jump: right for
    /// outlines, which are lines.
    Move,
    /// They stay where they are (both ends equal), for the caller to
    /// cross-fade: a filled or hatched shape cut into open pieces would fill
    /// across its cuts.
    Fade,
}

/// A jump between the targets of consecutive samples larger than this many
/// pixels, or than this many times their spacing, splits a stroke.
const JUMP_PX: f32 = 1.5;
const JUMP_RATIO: f32 = 3.0;

/// The ink raster of a scene: every sample of its strokes, region
/// boundaries and dots, as the pixel that contains it.
pub fn ink_raster(scene: &Scene) -> Bitmap {
    let (w, h) = (scene.width as usize, scene.height as usize);
    let mut b = Bitmap::new(w, h);
    let mut mark = |p: Point| {
        let (x, y) = (p[0].floor(), p[1].floor());
        if x >= 0.0 && y >= 0.0 && (x as usize) < w && (y as usize) < h {
            b.set(x as usize, y as usize, true);
        }
    };
    for s in &scene.strokes {
        s.samples.iter().for_each(|&p| mark(p));
    }
    for r in scene.regions.iter().chain(&scene.solids) {
        r.samples.iter().for_each(|&p| mark(p));
    }
    for d in &scene.dots {
        mark(d.at);
    }
    b
}

/// The centre of the nearest ink pixel to `p` (pixels).
fn nearest(ft: &FeatureTransform, p: Point) -> Point {
    let x = (p[0].floor().max(0.0) as usize).min(ft.width() - 1);
    let y = (p[1].floor().max(0.0) as usize).min(ft.height() - 1);
    let (nx, ny) = ft.nearest(x, y);
    [nx as f32 + 0.5, ny as f32 + 0.5]
}

fn dist(a: Point, b: Point) -> f32 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Index ranges of the pieces a chain splits into where the targets jump.
/// For a closed chain with a jump, the pieces run from just after one jump
/// to the next, wrapping around; `None` means no jump at all.
fn pieces(samples: &[Point], targets: &[Point], closed: bool) -> Option<Vec<Vec<usize>>> {
    let n = samples.len();
    let jumps = |i: usize| {
        let j = (i + 1) % n;
        let d = dist(targets[i], targets[j]);
        d > JUMP_PX && d > JUMP_RATIO * dist(samples[i], samples[j])
    };
    let last = if closed { n } else { n.saturating_sub(1) };
    let cuts: Vec<usize> = (0..last).filter(|&i| jumps(i)).collect();
    if cuts.is_empty() {
        return None;
    }
    let mut out = Vec::new();
    if closed {
        for (k, &c) in cuts.iter().enumerate() {
            let next = cuts[(k + 1) % cuts.len()];
            let mut piece = Vec::new();
            let mut i = (c + 1) % n;
            loop {
                piece.push(i);
                if i == next {
                    break;
                }
                i = (i + 1) % n;
            }
            out.push(piece);
        }
    } else {
        let mut start = 0;
        for &c in &cuts {
            out.push((start..=c).collect());
            start = c + 1;
        }
        out.push((start..n).collect());
    }
    Some(out)
}

/// One curve's two ends: `fixed` is where it is drawn in its own portrait,
/// `moved` where it goes in the other.
struct Ends {
    fixed: Fit,
    moved: Vec<Cubic>,
    fixed_samples: Vec<Point>,
    moved_samples: Vec<Point>,
    closed: bool,
    /// The indices of the chain's samples this piece takes, or `None` for
    /// the whole chain.
    index: Option<Vec<usize>>,
}

impl Ends {
    /// Which ends of this piece are free, given the chain's: an end cut by
    /// a split is not (it stays round, so the pieces of a stroke still
    /// join where they part), the chain's own ends keep theirs. Every end of
    /// a piece of a loop is a cut.
    fn free_ends(&self, chain: [bool; 2], n: usize, loop_: bool) -> [bool; 2] {
        match &self.index {
            None => chain,
            Some(_) if loop_ => [false; 2],
            Some(ix) => [
                ix.first().is_some_and(|&i| i == 0 && chain[0]),
                ix.last().is_some_and(|&i| i + 1 == n && chain[1]),
            ],
        }
    }

    /// The piece's samples and fit where it is drawn, then where it goes
    /// (a refit that could not be made stands still, see [`moved_fit`]).
    fn shapes(self) -> [(Vec<Point>, Fit); 2] {
        let moved = moved_fit(&self.fixed, self.moved);
        [
            (self.fixed_samples, self.fixed),
            (self.moved_samples, moved),
        ]
    }

    /// A per-sample attribute of the chain, restricted to this piece.
    fn take(&self, values: &[f32]) -> Vec<f32> {
        match &self.index {
            None => values.to_vec(),
            Some(ix) => ix.iter().filter_map(|&i| values.get(i).copied()).collect(),
        }
    }
}

/// Splits and moves one chain; single-sample pieces come back as dots.
fn move_chain(
    samples: &[Point],
    own_fit: &Fit,
    closed: bool,
    ft: &FeatureTransform,
    params: &FitParams,
    dots: &mut Vec<(Point, Point)>,
    coherent: bool,
) -> Vec<Ends> {
    let mut targets: Vec<Point> = samples.iter().map(|&p| nearest(ft, p)).collect();
    if coherent {
        targets = coherent_targets(samples, &targets, closed);
    }
    match pieces(samples, &targets, closed) {
        None => vec![Ends {
            moved: refit(&targets, &own_fit.structure),
            fixed: own_fit.clone(),
            fixed_samples: samples.to_vec(),
            moved_samples: targets,
            closed,
            index: None,
        }],
        Some(list) => {
            let mut out = Vec::new();
            for idx in list {
                let s: Vec<Point> = idx.iter().map(|&i| samples[i]).collect();
                let t: Vec<Point> = idx.iter().map(|&i| targets[i]).collect();
                if s.len() < 2 {
                    dots.push((s[0], t[0]));
                    continue;
                }
                let f = fit(&s, false, params);
                out.push(Ends {
                    moved: refit(&t, &f.structure),
                    fixed: f,
                    fixed_samples: s,
                    moved_samples: t,
                    closed: false,
                    index: Some(idx),
                });
            }
            out
        }
    }
}

/// How many samples either way the displacement of a line-layer stroke
/// is averaged over.
const COHERENT_RADIUS: usize = 8;

/// The targets of a line-layer stroke's samples moved coherently: each
/// sample moves by the mean displacement to the nearest ink of its
/// neighbourhood along the stroke (±[`COHERENT_RADIUS`] samples), so the
/// stroke bends smoothly towards the other portrait's lines instead of
/// tearing where neighbouring samples' nearest ink lies on different
/// lines. Its weight fades to nothing on the way (the other portrait's
/// own line takes over), so it need not land on the ink exactly.
fn coherent_targets(samples: &[Point], targets: &[Point], closed: bool) -> Vec<Point> {
    let n = samples.len() as isize;
    let d: Vec<Point> = samples
        .iter()
        .zip(targets)
        .map(|(p, q)| [q[0] - p[0], q[1] - p[1]])
        .collect();
    let r = COHERENT_RADIUS as isize;
    (0..n)
        .map(|i| {
            let (mut sx, mut sy, mut c) = (0.0, 0.0, 0.0);
            for j in i - r..=i + r {
                let k = if closed {
                    j.rem_euclid(n)
                } else if (0..n).contains(&j) {
                    j
                } else {
                    continue;
                };
                sx += d[k as usize][0];
                sy += d[k as usize][1];
                c += 1.0;
            }
            let p = samples[i as usize];
            [p[0] + sx / c, p[1] + sy / c]
        })
        .collect()
}

fn moved_fit(fixed: &Fit, moved: Vec<Cubic>) -> Fit {
    // A refit that could not be made (it never happens for consistent
    // structures) falls back to standing still rather than vanishing.
    let segments = if moved.len() == fixed.segments.len() {
        moved
    } else {
        fixed.segments.clone()
    };
    Fit {
        segments,
        structure: fixed.structure.clone(),
    }
}

/// Builds the two ends of the morph from A to B. Both scenes must have the
/// same size and some ink. `params` is used to fit the pieces of split
/// strokes; `motion` says whether region boundaries move or stay. Cost:
/// two feature transforms, O(pixels), plus the refits, linear in the
/// samples; the two directions run in parallel.
pub fn morph_scenes(
    a: &Scene,
    b: &Scene,
    metric: Metric,
    params: &FitParams,
    motion: RegionMotion,
) -> Result<ScenePair, MorphError> {
    if (a.width, a.height) != (b.width, b.height) {
        return Err(MorphError::SizeMismatch {
            a_width: a.width as usize,
            a_height: a.height as usize,
            b_width: b.width as usize,
            b_height: b.height as usize,
        });
    }
    let (ink_a, ink_b) = (ink_raster(a), ink_raster(b));
    // The two directions are independent: they run side by side, and are
    // joined in order, so the result is the same on any number of threads.
    let (ft_b, ft_a) = rayon::join(
        || feature_transform_metric(&ink_b, metric),
        || feature_transform_metric(&ink_a, metric),
    );
    let ft_b = ft_b.map_err(|_| MorphError::NoInkB)?;
    let ft_a = ft_a.map_err(|_| MorphError::NoInkA)?;
    // Pass 0 moves A's curves onto B; pass 1 brings B's curves from A.
    let (mut from, to) = rayon::join(
        || pass(0, a, &ft_b, params, motion),
        || pass(1, b, &ft_a, params, motion),
    );
    let from_a = Counts {
        strokes: from.start.strokes.len(),
        regions: from.start.regions.len(),
        dots: from.start.dots.len(),
        solids: from.start.solids.len(),
    };
    from.start.append(to.start);
    from.end.append(to.end);
    let start = Scene {
        tone: a.tone.clone(),
        face_width: a.face_width,
        ..from.start.into_scene(a.width, a.height)
    };
    let end = Scene {
        tone: b.tone.clone(),
        face_width: b.face_width,
        ..from.end.into_scene(a.width, a.height)
    };
    Ok(ScenePair { start, end, from_a })
}

/// The items of one pass at the morph's two ends, in scene order.
#[derive(Default)]
struct Items {
    strokes: Vec<Stroke>,
    regions: Vec<Region>,
    dots: Vec<SceneDot>,
    solids: Vec<Region>,
}

impl Items {
    fn append(&mut self, mut other: Items) {
        self.strokes.append(&mut other.strokes);
        self.regions.append(&mut other.regions);
        self.dots.append(&mut other.dots);
        self.solids.append(&mut other.solids);
    }

    fn into_scene(self, width: u32, height: u32) -> Scene {
        Scene {
            strokes: self.strokes,
            regions: self.regions,
            dots: self.dots,
            solids: self.solids,
            ..Scene::empty(width, height)
        }
    }
}

/// What one pass puts at the start and at the end of the morph.
#[derive(Default)]
struct Halves {
    start: Items,
    end: Items,
}

/// One direction of the morph: pass 0 moves A's items (`src`) onto B's
/// ink through B's feature transform `ft`, pass 1 brings B's from A's.
fn pass(
    pass: usize,
    src: &Scene,
    ft: &FeatureTransform,
    params: &FitParams,
    motion: RegionMotion,
) -> Halves {
    let mut out = Halves::default();
    let (start, end) = (&mut out.start, &mut out.end);
    let mut loose = Vec::new();
    for s in &src.strokes {
        let mut singles = Vec::new();
        let coherent = s.strength.is_some();
        let ends = move_chain(
            &s.samples,
            &s.fit,
            s.closed,
            ft,
            params,
            &mut singles,
            coherent,
        );
        // A single sample of a line-layer stroke, where it tore, fades
        // where it is, as the rest of the stroke fades on its way: a
        // torn stroke's samples flying one by one would draw dotted
        // trails across the in-betweens. One of line art or of a detail
        // line travels at its size.
        loose.extend(singles.into_iter().map(|(p, q)| {
            if coherent {
                (s.window, p, p, 0.0)
            } else {
                (s.window, p, q, 1.0)
            }
        }));
        for e in ends {
            let strength = s.strength.as_deref().map(|v| e.take(v));
            let (closed, free_ends) = (
                e.closed,
                e.free_ends(s.free_ends, s.samples.len(), s.closed),
            );
            let [(samples, fit), (to_samples, to_fit)] = e.shapes();
            let fixed = Stroke {
                window: s.window,
                length: s.length,
                closed,
                strength,
                free_ends,
                weight: s.weight,
                samples,
                fit,
            };
            // A line of the line layer hands its weight over: it is
            // drawn at no width where it arrives in the other
            // portrait, whose own line there takes over, so the first
            // frame is exactly A and the last exactly B.
            let moved = Stroke {
                samples: to_samples,
                fit: to_fit,
                weight: if fixed.strength.is_some() { 0.0 } else { 1.0 },
                ..fixed.clone()
            };
            push_ends(pass, fixed, moved, &mut start.strokes, &mut end.strokes);
        }
    }
    for r in &src.regions {
        if motion == RegionMotion::Fade {
            start.regions.push(r.clone());
            end.regions.push(r.clone());
            continue;
        }
        // A one-sample piece of an outline draws nothing: it is dropped.
        let mut singles = Vec::new();
        let ends = move_chain(
            &r.samples,
            &r.fit,
            r.closed,
            ft,
            params,
            &mut singles,
            false,
        );
        for e in ends {
            let closed = e.closed;
            let [(samples, fit), (to_samples, to_fit)] = e.shapes();
            let region = |samples, fit| Region {
                hole: r.hole,
                closed,
                samples,
                fit,
            };
            let (fixed, moved) = (region(samples, fit), region(to_samples, to_fit));
            push_ends(pass, fixed, moved, &mut start.regions, &mut end.regions);
        }
    }
    let mut dots: Vec<(SceneDot, SceneDot)> = src
        .dots
        .iter()
        .map(|d| {
            (
                *d,
                SceneDot {
                    at: nearest(ft, d.at),
                    ..*d
                },
            )
        })
        .collect();
    for (window, p, q, arrives) in loose {
        let dot = |at, weight| SceneDot {
            window,
            at,
            r: 0.0,
            weight,
        };
        dots.push((dot(p, 1.0), dot(q, arrives)));
    }
    for (fixed, moved) in dots {
        push_ends(pass, fixed, moved, &mut start.dots, &mut end.dots);
    }
    // Solid areas stay where they are, for the caller to cross-fade.
    start.solids.extend(src.solids.iter().cloned());
    end.solids.extend(src.solids.iter().cloned());
    out
}

/// Appends one item's two ends: pass 0 moves A's items (fixed at the
/// start), pass 1 brings B's (fixed at the end).
fn push_ends<T>(pass: usize, fixed: T, moved: T, start: &mut Vec<T>, end: &mut Vec<T>) {
    let (a, b) = if pass == 0 {
        (fixed, moved)
    } else {
        (moved, fixed)
    };
    start.push(a);
    end.push(b);
}

/// The in-between scene at `t ∈ [0, 1]`: every control point, sample and
/// dot linearly interpolated (what SMIL does to `d`). Cost: linear.
pub fn lerp_scene(pair: &ScenePair, t: f32) -> Scene {
    let (a, b) = (&pair.start, &pair.end);
    let lerp_fit = |fa: &Fit, fb: &Fit| Fit {
        segments: fa
            .segments
            .iter()
            .zip(&fb.segments)
            .map(|(x, y)| x.lerp(y, t))
            .collect(),
        structure: fa.structure.clone(),
    };
    let lerp_samples = |sa: &[Point], sb: &[Point]| {
        sa.iter()
            .zip(sb)
            .map(|(&p, &q)| lerp_point(p, q, t))
            .collect()
    };
    Scene {
        width: a.width,
        height: a.height,
        strokes: a
            .strokes
            .iter()
            .zip(&b.strokes)
            .map(|(x, y)| Stroke {
                samples: lerp_samples(&x.samples, &y.samples),
                fit: lerp_fit(&x.fit, &y.fit),
                weight: x.weight + t * (y.weight - x.weight),
                ..x.clone()
            })
            .collect(),
        regions: a
            .regions
            .iter()
            .zip(&b.regions)
            .map(|(x, y)| Region {
                hole: x.hole,
                closed: x.closed,
                samples: lerp_samples(&x.samples, &y.samples),
                fit: lerp_fit(&x.fit, &y.fit),
            })
            .collect(),
        dots: a
            .dots
            .iter()
            .zip(&b.dots)
            .map(|(x, y)| SceneDot {
                at: lerp_point(x.at, y.at, t),
                weight: x.weight + t * (y.weight - x.weight),
                ..*x
            })
            .collect(),
        solids: a.solids.clone(),
        tone: a.tone.clone(),
        face_width: a.face_width + t * (b.face_width - a.face_width),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::face::WindowName;

    fn region(samples: Vec<Point>) -> Region {
        Region {
            hole: false,
            closed: true,
            fit: fit(&samples, true, &FitParams::default()),
            samples,
        }
    }

    /// `n` points round a circle, the first `phase` steps past angle 0.
    fn circle(c: Point, r: f32, n: usize, phase: f32) -> Vec<Point> {
        (0..n)
            .map(|i| {
                let a = (i as f32 + phase) / n as f32 * std::f32::consts::TAU;
                [c[0] + r * a.cos(), c[1] + r * a.sin()]
            })
            .collect()
    }

    /// Pixel centres along a row from `x0` to `x1` inclusive.
    fn row(y: usize, x0: usize, x1: usize) -> Vec<Point> {
        (x0..=x1)
            .map(|x| [x as f32 + 0.5, y as f32 + 0.5])
            .collect()
    }

    /// Pixel centres down a column from `y0` to `y1` inclusive.
    fn column(x: usize, y0: usize, y1: usize) -> Vec<Point> {
        (y0..=y1)
            .map(|y| [x as f32 + 0.5, y as f32 + 0.5])
            .collect()
    }

    /// The boundary of an axis-aligned square through pixel centres.
    fn square(x0: usize, y0: usize, side: usize) -> Vec<Point> {
        let (x1, y1) = (x0 + side, y0 + side);
        let mut p = row(y0, x0, x1 - 1);
        p.extend(column(x1, y0, y1 - 1));
        p.extend(row(y1, x0 + 1, x1).into_iter().rev());
        p.extend(column(x0, y0 + 1, y1).into_iter().rev());
        p
    }

    fn morph(a: &Scene, b: &Scene, motion: RegionMotion) -> ScenePair {
        morph_scenes(a, b, Metric::L2, &FitParams::default(), motion).unwrap()
    }

    fn near(p: Point, q: Point, eps: f32) -> bool {
        (p[0] - q[0]).abs() <= eps && (p[1] - q[1]).abs() <= eps
    }

    fn on_ink(ink: &Bitmap, p: Point) -> bool {
        let (x, y) = (p[0] - 0.5, p[1] - 0.5);
        x.fract() == 0.0
            && y.fract() == 0.0
            && x >= 0.0
            && y >= 0.0
            && ink.get(x as usize, y as usize)
    }

    #[test]
    fn ink_raster_marks_the_pixel_of_every_sample() {
        let mut s = Scene::empty(10, 8);
        s.strokes
            .push(Stroke::detail(vec![[1.2, 1.9], [2.99, 1.0]], false));
        s.regions
            .push(region(vec![[5.0, 5.0], [6.5, 5.0], [6.0, 6.5]]));
        s.dots.push(SceneDot {
            window: None,
            at: [9.5, 7.5],
            r: 1.0,
            weight: 1.0,
        });
        // Outside the frame: ignored, not wrapped or clamped.
        s.dots.push(SceneDot {
            window: None,
            at: [-0.5, 3.0],
            r: 0.0,
            weight: 1.0,
        });
        s.solids
            .push(region(vec![[0.5, 7.5], [12.0, 7.5], [0.5, 20.0]]));
        let ink = ink_raster(&s);
        let want = [(1, 1), (2, 1), (5, 5), (6, 5), (6, 6), (9, 7), (0, 7)];
        for (x, y) in want {
            assert!(ink.get(x, y), "({x}, {y})");
        }
        assert_eq!(ink.count_ink(), want.len());
    }

    #[test]
    fn an_open_chain_splits_where_its_targets_jump() {
        let samples: Vec<Point> = (0..10).map(|i| [i as f32, 0.0]).collect();
        let mut targets = samples.clone();
        assert_eq!(pieces(&samples, &targets, false), None);
        for t in &mut targets[4..] {
            t[1] = 20.0;
        }
        assert_eq!(
            pieces(&samples, &targets, false),
            Some(vec![(0..=3).collect(), (4..=9).collect()])
        );
        // A gap no wider than three sample spacings is the chain's own
        // spacing, not a jump.
        let sparse: Vec<Point> = (0..10).map(|i| [10.0 * i as f32, 0.0]).collect();
        let wide: Vec<Point> = sparse.iter().map(|p| [3.0 * p[0], 0.0]).collect();
        assert_eq!(pieces(&sparse, &wide, false), None);
        // Nor is any gap of at most 1.5 px.
        let dense: Vec<Point> = (0..10).map(|i| [0.1 * i as f32, 0.0]).collect();
        let spread: Vec<Point> = (0..10).map(|i| [1.5 * i as f32, 0.0]).collect();
        assert_eq!(pieces(&dense, &spread, false), None);
        // Only a loop is cut across its seam.
        let ring = circle([0.0, 0.0], 10.0, 10, 0.0);
        let spread: Vec<Point> = (0..10).map(|i| [10.0 * i as f32, 0.0]).collect();
        assert_eq!(pieces(&ring, &spread, false), None);
        assert_eq!(pieces(&ring, &spread, true), Some(vec![(0..10).collect()]));
    }

    #[test]
    fn pieces_of_a_closed_chain_wrap_past_its_start() {
        let samples = circle([0.0, 0.0], 10.0, 8, 0.0);
        let lifted = |ix: &[usize]| {
            let mut t = samples.clone();
            for &i in ix {
                t[i][1] += 40.0;
            }
            t
        };
        assert_eq!(pieces(&samples, &samples, true), None);
        // Jumps after samples 2 and 5: the second piece runs on past the
        // last sample round to the first.
        assert_eq!(
            pieces(&samples, &lifted(&[3, 4, 5]), true),
            Some(vec![vec![3, 4, 5], vec![6, 7, 0, 1, 2]])
        );
        // One jump (after sample 2) opens the loop there into a single
        // piece of every sample, starting just after it.
        let one: Vec<Point> = (0..8)
            .map(|i| [100.0 + 8.0 * ((i + 5) % 8) as f32, 100.0])
            .collect();
        assert_eq!(
            pieces(&samples, &one, true),
            Some(vec![vec![3, 4, 5, 6, 7, 0, 1, 2]])
        );
        // A piece ends at the last sample where a jump crosses the seam,
        // and the next starts at sample 0.
        assert_eq!(
            pieces(&samples, &lifted(&[0, 1, 2, 3]), true),
            Some(vec![vec![4, 5, 6, 7], vec![0, 1, 2, 3]])
        );
    }

    #[test]
    fn a_closed_stroke_between_two_lines_splits_into_wrapped_halves() {
        // A's loop lies between two upright lines of B: the samples right
        // of the centre go to the right line, the others to the left. The
        // loop starts just past angle 0, in the right half, so the right
        // piece wraps round past sample 0.
        let n = 40;
        let ring = circle([30.5, 30.5], 10.0, n, 0.5);
        let mut a = Scene::empty(60, 60);
        a.strokes.push(Stroke::detail(ring.clone(), true));
        let mut b = Scene::empty(60, 60);
        b.strokes.push(Stroke::detail(column(15, 15, 44), false));
        b.strokes.push(Stroke::detail(column(45, 15, 44), false));
        let pair = morph(&a, &b, RegionMotion::Fade);
        assert_eq!(pair.from_a.strokes, 2);
        let left: Vec<usize> = (10..30).collect();
        let right: Vec<usize> = (30..40).chain(0..10).collect();
        for (k, (ix, x)) in [(left, 15.5), (right, 45.5)].into_iter().enumerate() {
            let (s, e) = (&pair.start.strokes[k], &pair.end.strokes[k]);
            let want: Vec<Point> = ix.iter().map(|&i| ring[i]).collect();
            assert_eq!(s.samples, want, "piece {k}");
            assert!(!s.closed && !e.closed, "piece {k} is open");
            // Every end of a piece of a loop is a cut, so none is free.
            assert_eq!(s.free_ends, [false; 2]);
            assert_eq!(e.free_ends, [false; 2]);
            // The piece lands on its own line, in the same rows.
            assert_eq!(e.samples.len(), want.len());
            for (p, q) in want.iter().zip(&e.samples) {
                assert_eq!(*q, [x, p[1].floor() + 0.5], "piece {k}");
            }
            // Both ends have the same curve structure, and the moved one is
            // the straight line it lands on.
            assert_eq!(s.fit.structure, e.fit.structure);
            assert_eq!(s.fit.segments.len(), e.fit.segments.len());
            assert!(!e.fit.segments.is_empty());
            for c in &e.fit.segments {
                for p in [c.p0, c.p1, c.p2, c.p3] {
                    assert!((p[0] - x).abs() < 1e-3, "piece {k}: {c:?}");
                }
            }
            // The piece's fit starts and ends at its samples.
            let (first, last) = (s.fit.segments[0].p0, s.fit.segments.last().unwrap().p3);
            assert!(near(first, want[0], 1e-4) && near(last, want[want.len() - 1], 1e-4));
        }
    }

    #[test]
    fn a_single_sample_piece_becomes_a_dot() {
        // The last sample sits a row lower than the rest, nearer B's lower
        // line: alone in its piece, it travels as a dot.
        let mut samples = row(10, 5, 19);
        samples.push([20.5, 11.5]);
        let mut a = Scene::empty(40, 30);
        a.strokes.push(Stroke::detail(samples.clone(), false));
        let mut b = Scene::empty(40, 30);
        b.strokes.push(Stroke::detail(row(5, 0, 30), false));
        b.strokes.push(Stroke::detail(row(16, 0, 30), false));
        let pair = morph(&a, &b, RegionMotion::Fade);
        assert_eq!(pair.from_a.strokes, 1);
        assert_eq!(pair.from_a.dots, 1);
        let (s, e) = (&pair.start.strokes[0], &pair.end.strokes[0]);
        assert_eq!(s.samples, samples[..15]);
        assert_eq!(e.samples, row(5, 5, 19));
        // The chain's own start stays free, the cut end does not.
        assert_eq!(s.free_ends, [true, false]);
        let dot = SceneDot {
            window: Some(WindowName::LE),
            at: [20.5, 11.5],
            r: 0.0,
            weight: 1.0,
        };
        assert_eq!(pair.start.dots[0], dot);
        assert_eq!(
            pair.end.dots[0],
            SceneDot {
                at: [20.5, 16.5],
                ..dot
            }
        );
    }

    #[test]
    fn one_sample_pieces_of_an_outline_are_dropped() {
        let mut samples = row(10, 5, 19);
        samples.push([20.5, 11.5]);
        let mut a = Scene::empty(40, 30);
        a.regions.push(Region {
            hole: true,
            closed: false,
            fit: fit(&samples, false, &FitParams::default()),
            samples: samples.clone(),
        });
        let mut b = Scene::empty(40, 30);
        b.strokes.push(Stroke::detail(row(5, 0, 30), false));
        b.strokes.push(Stroke::detail(row(16, 0, 30), false));
        let pair = morph(&a, &b, RegionMotion::Move);
        assert_eq!(pair.from_a.regions, 1);
        assert_eq!(pair.from_a.dots, 0);
        assert_eq!(pair.start.regions[0].samples, samples[..15]);
        assert!(pair.start.regions[0].hole);
        assert_eq!(pair.end.regions[0].samples, row(5, 5, 19));
    }

    #[test]
    fn a_refit_that_cannot_be_made_stands_still() {
        let fixed = fit(&row(0, 0, 9), false, &FitParams::default());
        let other: Vec<Cubic> = fixed
            .segments
            .iter()
            .map(|c| Cubic::line([c.p0[0], 5.0], [c.p3[0], 5.0]))
            .collect();
        assert_eq!(moved_fit(&fixed, other.clone()).segments, other);
        assert_eq!(moved_fit(&fixed, Vec::new()), fixed);
        let mut extra = other.clone();
        extra.push(Cubic::point([0.0, 0.0]));
        assert_eq!(moved_fit(&fixed, extra), fixed);

        // A stroke whose fit was made for other samples cannot be refitted
        // to its moved ones: its curve stays where it is, its samples move.
        let samples = row(10, 5, 24);
        let mut s = Stroke::detail(samples.clone(), false);
        s.fit = fit(&samples[..15], false, &FitParams::default());
        assert!(refit(&samples, &s.fit.structure).is_empty());
        let mut a = Scene::empty(40, 30);
        a.strokes.push(s.clone());
        let mut b = Scene::empty(40, 30);
        b.strokes.push(Stroke::detail(row(5, 0, 30), false));
        let pair = morph(&a, &b, RegionMotion::Fade);
        assert_eq!(pair.from_a.strokes, 1);
        assert_eq!(pair.start.strokes[0], s);
        let e = &pair.end.strokes[0];
        assert_eq!(e.fit, s.fit);
        assert!(!e.fit.segments.is_empty());
        assert_eq!(e.samples, row(5, 5, 24));
        assert_eq!(lerp_scene(&pair, 0.5).strokes[0].fit, s.fit);
    }

    #[test]
    fn coherent_targets_keep_a_common_shift() {
        let samples = circle([20.0, 20.0], 8.0, 30, 0.0);
        let shifted: Vec<Point> = samples.iter().map(|p| [p[0] + 2.0, p[1] - 3.0]).collect();
        for closed in [false, true] {
            let got = coherent_targets(&samples, &shifted, closed);
            for (g, w) in got.iter().zip(&shifted) {
                assert!(near(*g, *w, 1e-4), "{g:?} vs {w:?}");
            }
        }
        // One stray target is spread over its neighbourhood: 17 samples
        // each way round a loop, fewer at an open chain's end.
        let mut stray = samples.clone();
        stray[0][0] += 17.0;
        let loop_ = coherent_targets(&samples, &stray, true);
        assert!(near(loop_[0], [samples[0][0] + 1.0, samples[0][1]], 1e-4));
        assert!(near(
            loop_[29],
            [samples[29][0] + 1.0, samples[29][1]],
            1e-4
        ));
        assert!(near(loop_[15], samples[15], 1e-4));
        let open = coherent_targets(&samples, &stray, false);
        assert!(near(
            open[0],
            [samples[0][0] + 17.0 / 9.0, samples[0][1]],
            1e-4
        ));
        assert!(near(open[29], samples[29], 1e-4));
    }

    /// Two portraits with every kind of item: a line, a loop, a dot, an
    /// outline and a solid each.
    fn two_portraits() -> (Scene, Scene) {
        // The lines are whole rows of pixels, four rows apart, so each
        // one's nearest ink runs along the other without a jump; the loop,
        // in both, is its own nearest ink.
        let ring = circle([30.5, 45.0], 8.0, 200, 0.0);
        let mut a = Scene::empty(80, 60);
        a.strokes.push(Stroke::detail(row(20, 10, 40), false));
        a.strokes.push(Stroke::detail(ring.clone(), true));
        a.dots.push(SceneDot {
            window: Some(WindowName::RE),
            at: [70.5, 45.5],
            r: 1.5,
            weight: 1.0,
        });
        a.regions.push(region(square(62, 10, 10)));
        a.solids.push(region(square(4, 48, 6)));
        let mut b = Scene::empty(80, 60);
        b.strokes.push(Stroke::detail(row(24, 8, 44), false));
        b.strokes.push(Stroke::detail(ring, true));
        b.dots.push(SceneDot {
            window: Some(WindowName::RE),
            at: [72.5, 47.5],
            r: 0.0,
            weight: 1.0,
        });
        b.regions.push(region(square(60, 8, 14)));
        b.solids.push(region(square(4, 46, 8)));
        (a, b)
    }

    #[test]
    fn the_ends_hold_matching_items_a_at_the_start_and_b_at_the_end() {
        let (a, b) = two_portraits();
        let pair = morph(&a, &b, RegionMotion::Move);
        let (s, e, n) = (&pair.start, &pair.end, pair.from_a);
        assert_eq!(s.strokes.len(), e.strokes.len());
        assert_eq!(s.regions.len(), e.regions.len());
        assert_eq!(s.dots.len(), e.dots.len());
        assert_eq!(s.solids, e.solids);
        assert_eq!(s.solids, [a.solids[0].clone(), b.solids[0].clone()]);
        assert_eq!(n.solids, 1);
        assert!(n.strokes <= s.strokes.len() && n.regions <= s.regions.len());
        assert!(n.dots <= s.dots.len());
        // Strokes that travel without a split are A's and B's own strokes
        // at their own ends.
        assert_eq!(n.strokes, 2);
        assert_eq!(s.strokes[..2], a.strokes[..]);
        assert_eq!(e.strokes[2..], b.strokes[..]);
        assert_eq!(e.strokes[0].samples, row(24, 10, 40));
        assert_eq!(s.strokes[2].samples[..3], [[10.5, 20.5]; 3]);
        assert_eq!(s.dots[0], a.dots[0]);
        assert_eq!(e.dots[n.dots], b.dots[0]);
        assert_eq!(s.tone, a.tone);
        // Every item has the same structure at both ends; what travels
        // lands on the other portrait's ink.
        let (ink_a, ink_b) = (ink_raster(&a), ink_raster(&b));
        for (k, (x, y)) in s.strokes.iter().zip(&e.strokes).enumerate() {
            assert_eq!(x.fit.structure, y.fit.structure);
            assert_eq!(x.fit.segments.len(), y.fit.segments.len());
            assert_eq!(x.samples.len(), y.samples.len());
            let (moved, ink) = if k < n.strokes {
                (y, &ink_b)
            } else {
                (x, &ink_a)
            };
            assert!(moved.samples.iter().all(|&p| on_ink(ink, p)), "stroke {k}");
        }
        for (k, (x, y)) in s.regions.iter().zip(&e.regions).enumerate() {
            assert_eq!(x.fit.structure, y.fit.structure);
            assert_eq!(x.samples.len(), y.samples.len());
            assert_eq!(x.hole, y.hole);
            let (moved, ink) = if k < n.regions {
                (y, &ink_b)
            } else {
                (x, &ink_a)
            };
            assert!(moved.samples.iter().all(|&p| on_ink(ink, p)), "region {k}");
        }
        for (k, (x, y)) in s.dots.iter().zip(&e.dots).enumerate() {
            assert_eq!((x.window, x.r), (y.window, y.r));
            let moved = if k < n.dots { (y, &ink_b) } else { (x, &ink_a) };
            // A dot that fades out stays where it was instead.
            assert!(
                moved.0.weight == 0.0 || on_ink(moved.1, moved.0.at),
                "dot {k}"
            );
        }
        // A region that stays still is the same at both ends.
        let still = morph(&a, &b, RegionMotion::Fade);
        assert_eq!(
            still.start.regions,
            [a.regions[0].clone(), b.regions[0].clone()]
        );
        assert_eq!(still.start.regions, still.end.regions);
        assert_eq!(still.from_a.regions, 1);
    }

    #[test]
    fn the_lerp_starts_at_a_ends_at_b_and_is_linear_between() {
        let (a, b) = two_portraits();
        let pair = morph(&a, &b, RegionMotion::Move);
        assert_eq!(lerp_scene(&pair, 0.0), pair.start);
        let mid = lerp_scene(&pair, 0.5);
        let last = lerp_scene(&pair, 1.0);
        let (s, e) = (&pair.start, &pair.end);
        let pts = |f: &Fit| -> Vec<Point> {
            f.segments
                .iter()
                .flat_map(|c| [c.p0, c.p1, c.p2, c.p3])
                .collect()
        };
        let mean = |p: Point, q: Point| [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
        let check = |x: &[Point], y: &[Point], m: &[Point], l: &[Point], what: &str| {
            assert_eq!(x.len(), y.len());
            assert_eq!(m.len(), x.len());
            assert_eq!(l.len(), x.len());
            for k in 0..x.len() {
                assert!(near(l[k], y[k], 1e-4), "{what}: {:?} vs {:?}", l[k], y[k]);
                assert!(near(m[k], mean(x[k], y[k]), 1e-4), "{what} at 1/2");
            }
        };
        // A chain's samples and its fit's points, at start, end, 1/2 and 1.
        let chain = |c: [(&[Point], &Fit); 4], what: &str| {
            check(c[0].0, c[1].0, c[2].0, c[3].0, what);
            let [x, y, m, l] = c.map(|(_, f)| pts(f));
            check(&x, &y, &m, &l, &format!("{what} fit"));
        };
        for i in 0..s.strokes.len() {
            let four = [
                &s.strokes[i],
                &e.strokes[i],
                &mid.strokes[i],
                &last.strokes[i],
            ];
            chain(four.map(|c| (&c.samples[..], &c.fit)), "stroke");
            assert_eq!(four[3].fit.structure, four[1].fit.structure);
            assert_eq!(four[3].weight, four[1].weight);
        }
        for i in 0..s.regions.len() {
            let four = [
                &s.regions[i],
                &e.regions[i],
                &mid.regions[i],
                &last.regions[i],
            ];
            chain(four.map(|c| (&c.samples[..], &c.fit)), "region");
        }
        let at = |d: &[SceneDot]| d.iter().map(|d| d.at).collect::<Vec<_>>();
        check(
            &at(&s.dots),
            &at(&e.dots),
            &at(&mid.dots),
            &at(&last.dots),
            "dots",
        );
        assert_eq!(last.solids, e.solids);
    }

    #[test]
    fn line_layer_strokes_hand_their_weight_over() {
        let mut a = Scene::empty(60, 60);
        let mut la = Stroke::detail(circle([30.5, 30.5], 10.0, 60, 0.0), true);
        la.strength = Some(vec![0.5; 60]);
        a.strokes.push(la);
        let mut b = Scene::empty(60, 60);
        let mut lb = Stroke::detail(circle([30.5, 30.5], 12.0, 72, 0.0), true);
        lb.strength = Some(vec![0.8; 72]);
        b.strokes.push(lb);
        let pair = morph(&a, &b, RegionMotion::Fade);
        let weights = |s: &Scene| s.strokes.iter().map(|s| s.weight).collect::<Vec<_>>();
        let na = pair.from_a.strokes;
        let n = pair.start.strokes.len();
        let want_start: Vec<f32> = (0..n).map(|i| if i < na { 1.0 } else { 0.0 }).collect();
        let want_end: Vec<f32> = want_start.iter().map(|w| 1.0 - w).collect();
        assert_eq!(weights(&pair.start), want_start);
        assert_eq!(weights(&pair.end), want_end);
        let q: Vec<f32> = want_start
            .iter()
            .map(|w| 0.75 * w + 0.25 * (1.0 - w))
            .collect();
        assert_eq!(weights(&lerp_scene(&pair, 0.25)), q);
        // Each piece keeps the strengths of the samples it took.
        for s in &pair.start.strokes {
            let v = s.strength.as_ref().unwrap();
            assert_eq!(v.len(), s.samples.len());
        }
        let first = &pair.start.strokes[0];
        assert!(first.strength.as_ref().unwrap().iter().all(|&v| v == 0.5));
    }

    #[test]
    fn a_torn_line_layer_stroke_fades_its_single_samples_in_place() {
        // A line-layer stroke midway between two lines of B, the left half
        // nearest the upper one and the right half the lower: where its
        // targets flip it tears, and what is left of a sample alone fades
        // where it is instead of flying across.
        let mut a = Scene::empty(50, 90);
        let mut la = Stroke::detail(row(45, 0, 49), false);
        la.strength = Some(vec![0.5; 50]);
        a.strokes.push(la);
        let mut b = Scene::empty(50, 90);
        for (y, x0, x1) in [(5, 0, 23), (85, 26, 49)] {
            let mut lb = Stroke::detail(row(y, x0, x1), false);
            lb.strength = Some(vec![0.5; x1 - x0 + 1]);
            b.strokes.push(lb);
        }
        let pair = morph(&a, &b, RegionMotion::Fade);
        let n = pair.from_a.dots;
        assert!(n > 0, "no single sample: {:?}", pair.start.strokes.len());
        for (s, e) in pair.start.dots[..n].iter().zip(&pair.end.dots[..n]) {
            assert_eq!((s.weight, e.weight), (1.0, 0.0));
            assert_eq!(s.at, e.at);
        }
        let half = lerp_scene(&pair, 0.5);
        assert!(half.dots[..n].iter().all(|d| d.weight == 0.5));
    }

    #[test]
    fn portraits_must_match_in_size_and_have_ink() {
        let (a, b) = two_portraits();
        let small = Scene::empty(40, 60);
        let p = FitParams::default();
        let f = RegionMotion::Fade;
        assert!(matches!(
            morph_scenes(&a, &small, Metric::L2, &p, f),
            Err(MorphError::SizeMismatch {
                a_width: 80,
                a_height: 60,
                b_width: 40,
                b_height: 60
            })
        ));
        let empty = Scene::empty(80, 60);
        assert!(matches!(
            morph_scenes(&a, &empty, Metric::L2, &p, f),
            Err(MorphError::NoInkB)
        ));
        assert!(matches!(
            morph_scenes(&empty, &b, Metric::L2, &p, f),
            Err(MorphError::NoInkA)
        ));
    }
}
