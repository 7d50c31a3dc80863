//! The stroke-mode morph: every stroke, region boundary and dot of portrait
//! A travels to the nearest ink of B, and every one of B comes from the
//! nearest ink of A, as whole curves rather than scattered pixels.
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

use crate::lines::bezier::{Cubic, Point};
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
    /// The last frame: A's curves moved onto B's ink, and B's curves.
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
/// strokes; `motion` says whether region boundaries move or stay. Cost: two feature transforms, O(pixels), plus the refits,
/// linear in the samples.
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
    let ink_a = ink_raster(a);
    let ink_b = ink_raster(b);
    let ft_b = feature_transform_metric(&ink_b, metric).map_err(|_| MorphError::NoInkB)?;
    let ft_a = feature_transform_metric(&ink_a, metric).map_err(|_| MorphError::NoInkA)?;

    let mut start = Scene {
        width: a.width,
        height: a.height,
        regions: vec![],
        strokes: vec![],
        dots: vec![],
        solids: vec![],
        tone: a.tone.clone(),
    };
    let mut end = Scene {
        tone: b.tone.clone(),
        ..start.clone()
    };
    // Pass 0 moves A's curves onto B; pass 1 brings B's curves from A.
    let mut from_a = Counts::default();
    for (pass, (src, ft)) in [(a, &ft_b), (b, &ft_a)].into_iter().enumerate() {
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
            loose.extend(singles.into_iter().map(|(p, q)| (s.window, p, q)));
            for e in ends {
                let fixed = Stroke {
                    window: s.window,
                    length: s.length,
                    closed: e.closed,
                    strength: s.strength.as_deref().map(|v| e.take(v)),
                    free_ends: e.free_ends(s.free_ends, s.samples.len(), s.closed),
                    weight: s.weight,
                    samples: e.fixed_samples,
                    fit: e.fixed.clone(),
                };
                // A line of the line layer hands its weight over: it is
                // drawn at no width where it arrives in the other
                // portrait, whose own line there takes over, so the first
                // frame is exactly A and the last exactly B.
                let moved = Stroke {
                    samples: e.moved_samples,
                    fit: moved_fit(&e.fixed, e.moved),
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
                let fixed = Region {
                    hole: r.hole,
                    closed: e.closed,
                    samples: e.fixed_samples,
                    fit: e.fixed.clone(),
                };
                let moved = Region {
                    samples: e.moved_samples,
                    fit: moved_fit(&e.fixed, e.moved),
                    ..fixed.clone()
                };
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
        for (window, p, q) in loose {
            let dot = |at| SceneDot { window, at, r: 0.0 };
            dots.push((dot(p), dot(q)));
        }
        for (fixed, moved) in dots {
            push_ends(pass, fixed, moved, &mut start.dots, &mut end.dots);
        }
        // Solid areas stay where they are, for the caller to cross-fade.
        for r in &src.solids {
            start.solids.push(r.clone());
            end.solids.push(r.clone());
        }
        if pass == 0 {
            from_a = Counts {
                strokes: start.strokes.len(),
                regions: start.regions.len(),
                dots: start.dots.len(),
                solids: start.solids.len(),
            };
        }
    }
    Ok(ScenePair { start, end, from_a })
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

fn lerp_pt(a: Point, b: Point, t: f32) -> Point {
    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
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
    let lerp_samples =
        |sa: &[Point], sb: &[Point]| sa.iter().zip(sb).map(|(&p, &q)| lerp_pt(p, q, t)).collect();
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
                at: lerp_pt(x.at, y.at, t),
                ..*x
            })
            .collect(),
        solids: a.solids.clone(),
        tone: a.tone.clone(),
    }
}
