//! Tone as nested hatching, after Winkenbach and Salesin (1994: tone is the
//! fraction of area covered by ink) and Praun et al. (2001: every stroke of
//! a lighter tone is also in every darker tone).
//!
//! The hatch lines of all levels belong to fixed families of parallel
//! lines across the whole picture: level 0 takes every other line of the
//! first direction, level 1 the lines in between, level 2 every other line
//! of the second direction (cross-hatching), level 3 those in between, and
//! so on. A level's lines are drawn where the tone is darker than its
//! threshold, so the ink of a darker tone contains the ink of every lighter
//! one, and a change of tone (between two photos, or two frames) adds or
//! removes lines without moving the others: nothing is re-laid, nothing
//! flickers. Each line is full ink at one width, so tone comes from the
//! density of lines alone and every renderer and printer shows the same
//! picture.
//!
//! Pure geometry: a tone map in, cubic chains out.

use rayon::prelude::*;

use super::styling::pen_scale;
use crate::face::Similarity;
use crate::lines::bezier::Point;
use crate::raster::GrayF;

/// The photo's tone: its luma (`0..=1`, 0 black) blurred at the scale of
/// the face's shading, on a grid of `unit` photo pixels per cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Tone {
    /// The blurred luma.
    pub map: GrayF,
    /// Photo pixels per cell of `map`.
    pub unit: f32,
    /// The width of the face it was made for, photo pixels.
    pub face_width: f32,
}

/// The thinnest a hatch line is drawn however small the face, pixels:
/// Skia (Chromium) draws strokes of a pixel or less as hairlines, a third
/// lighter than their geometry, where librsvg draws what the geometry
/// says, and a hatch's tone is nothing but that coverage.
pub const MIN_WIDTH: f32 = 1.2;

impl Tone {
    /// The factor on the hatching's spacing and width for this face, for a
    /// style whose lines are `width` wide: the face's size against
    /// [`PEN_FACE`](super::styling::PEN_FACE) ([`pen_scale`]), so a face
    /// of any size has as many hatch lines across it, but never so small
    /// that a line would be thinner than [`MIN_WIDTH`] (so the tone a level
    /// draws stays the same).
    pub fn hatch_scale(&self, width: f32) -> f32 {
        pen_scale(self.face_width).max((MIN_WIDTH / width.max(1e-3)).min(1.0))
    }
}

impl Tone {
    /// The blurred luma at photo point `p`, bilinear, clamped at the
    /// borders; 1 (paper) for an empty map.
    pub fn at(&self, p: Point) -> f32 {
        let (w, h) = (self.map.width(), self.map.height());
        if w == 0 || h == 0 {
            return 1.0;
        }
        let x = (p[0] / self.unit - 0.5).clamp(0.0, (w - 1) as f32);
        let y = (p[1] / self.unit - 0.5).clamp(0.0, (h - 1) as f32);
        let (x0, y0) = (x as usize, y as usize);
        let (x1, y1) = ((x0 + 1).min(w - 1), (y0 + 1).min(h - 1));
        let (fx, fy) = (x - x0 as f32, y - y0 as f32);
        let g = |x, y| self.map.get(x, y);
        let top = g(x0, y0) + fx * (g(x1, y0) - g(x0, y0));
        let bot = g(x0, y1) + fx * (g(x1, y1) - g(x0, y1));
        top + fy * (bot - top)
    }
}

impl Tone {
    /// This tone carried by the similarity `m` into a `width × height`
    /// frame: the map resampled (bilinear) on a grid scaled like the face,
    /// so the hatching keeps its density on the face; cells that come from
    /// outside the photo this tone was made from are paper (1), so nothing
    /// is hatched there. Cost: O(cells of the new map).
    pub fn transformed(&self, m: &Similarity, width: u32, height: u32) -> Tone {
        let unit = (self.unit * m.scale).max(1e-3);
        let (tw, th) = (
            ((width as f32 / unit).round() as usize).clamp(1, 1 << 14),
            ((height as f32 / unit).round() as usize).clamp(1, 1 << 14),
        );
        let unit = width.max(1) as f32 / tw as f32;
        let (bw, bh) = (
            self.map.width() as f32 * self.unit,
            self.map.height() as f32 * self.unit,
        );
        let map = GrayF::from_fn(tw, th, |x, y| {
            let b = m.invert([(x as f32 + 0.5) * unit, (y as f32 + 0.5) * unit]);
            if b[0] < 0.0 || b[1] < 0.0 || b[0] >= bw || b[1] >= bh {
                1.0
            } else {
                self.at(b)
            }
        });
        Tone {
            map,
            unit,
            face_width: self.face_width * m.scale,
        }
    }
}

/// Settings of the hatching (the style's `[hatch]` table).
#[derive(Clone, Debug, PartialEq)]
pub struct HatchParams {
    /// Luma thresholds from light to dark; level `i` is drawn where the
    /// tone is darker than `levels[i]`.
    pub levels: Vec<f32>,
    /// Directions in degrees (0 horizontal, positive counter-clockwise on
    /// screen); direction `k` serves levels `2k` and `2k + 1`.
    pub angles: Vec<f32>,
    /// Spacing of level 0's lines, pixels.
    pub spacing: f32,
    /// How far a line runs past the end of its tone region, pixels.
    pub overshoot: f32,
    /// Amplitude of the wobble across a line, pixels.
    pub wobble: f32,
    /// The tone curve's exponent: tone is `luma^gamma`.
    pub gamma: f32,
    /// The shortest line drawn, pixels.
    pub min_length: f32,
    /// The width lines are drawn at, pixels (it bounds how fine the
    /// hatching of a small face gets, see [`Tone::hatch_scale`]).
    pub line_width: f32,
}

/// One hatch line: the run of one family line through a tone region.
#[derive(Clone, Debug, PartialEq)]
pub struct HatchRun {
    /// Its level (0 the lightest).
    pub level: usize,
    /// Its centre line, a polyline, pixels. Straight pieces, not curves:
    /// every renderer draws a straight piece on the same pixels, while each
    /// flattens a curve its own way, and a hatch's tone is its pixels.
    pub points: Vec<Point>,
    /// Its length, pixels.
    pub length: f32,
}

/// Spacing of the sampling along a line, pixels.
const STEP: f32 = 0.5;
/// The wobble's wavelength along a line, pixels.
const WAVELENGTH: f32 = 24.0;
/// The polyline's pieces per wavelength.
const PIECES_PER_WAVE: f32 = 3.0;

/// The hatch lines of `tone` over a `width × height` picture. Cost: one
/// tone sample every half pixel along every line of every level, about
/// `levels × area / spacing × 2` samples (a few million for a 1024²
/// portrait), plus the runs.
pub fn hatch(tone: &Tone, width: u32, height: u32, p: &HatchParams) -> Vec<HatchRun> {
    let (w, h) = (width as f32, height as f32);
    let spacing = (p.spacing * tone.hatch_scale(p.line_width)).max(0.5);
    let gamma = if p.gamma.is_finite() && p.gamma > 0.0 {
        p.gamma
    } else {
        1.0
    };
    let na = p.angles.len().max(1);
    // The levels are laid side by side and joined in order, so the runs are
    // the same for any number of threads.
    let level_runs = |(level, &limit): (usize, &f32)| {
        let mut out = Vec::new();
        // The luma below which the tone is darker than this level.
        let limit = limit.clamp(0.0, 1.0).powf(1.0 / gamma);
        let family = (level / 2) % na;
        let half = (level % 2) as f32 * 0.5;
        // Past two levels per direction, a quarter step shifts the lines so
        // they fall between those already drawn.
        let quarter = (level / (2 * na)) as f32 * 0.25;
        let angle = p.angles.get(family).copied().unwrap_or(45.0).to_radians();
        let d = [angle.cos(), -angle.sin()];
        let n = [-d[1], d[0]];
        // The range of offsets (along n) and of positions (along d) that
        // reach the picture.
        let corners = [[0.0, 0.0], [w, 0.0], [0.0, h], [w, h]];
        let along = |q: &Point, v: &Point| q[0] * v[0] + q[1] * v[1];
        let (omin, omax) = min_max(corners.iter().map(|c| along(c, &n)));
        let (tmin, tmax) = min_max(corners.iter().map(|c| along(c, &d)));
        let first = (omin / spacing - half - quarter).floor() as i64;
        let last = (omax / spacing - half - quarter).ceil() as i64;
        for j in first..=last {
            let o = (j as f32 + half + quarter) * spacing;
            let base = [n[0] * o, n[1] * o];
            let point = |t: f32| [base[0] + d[0] * t, base[1] + d[1] * t];
            let inside_picture = |q: Point| q[0] >= 0.0 && q[1] >= 0.0 && q[0] <= w && q[1] <= h;
            let seed = hash(level as u64, j as u64);
            let mut t = tmin;
            let mut run: Option<f32> = None;
            while t <= tmax + STEP {
                let q = point(t);
                let dark = t <= tmax && inside_picture(q) && tone.at(q) < limit;
                match (dark, run) {
                    (true, None) => run = Some(t),
                    (false, Some(t0)) => {
                        let (a, b) = (t0 - p.overshoot, t - STEP + p.overshoot);
                        if let Some(r) =
                            make_run(level, &point, &inside_picture, (a, b), n, p, seed)
                        {
                            out.push(r);
                        }
                        run = None;
                    }
                    _ => {}
                }
                t += STEP;
            }
        }
        out
    };
    p.levels
        .par_iter()
        .enumerate()
        .map(level_runs)
        .collect::<Vec<_>>()
        .concat()
}

/// The run from `t = a` to `t = b` along a family line (cut to the
/// picture), wobbling across it, if it is long enough.
fn make_run(
    level: usize,
    point: &impl Fn(f32) -> Point,
    inside: &impl Fn(Point) -> bool,
    (mut a, mut b): (f32, f32),
    n: Point,
    p: &HatchParams,
    seed: u64,
) -> Option<HatchRun> {
    // The overshoot may leave the picture: step back in.
    while a < b && !inside(point(a)) {
        a += STEP;
    }
    while b > a && !inside(point(b)) {
        b -= STEP;
    }
    let length = b - a;
    if length.is_nan() || length < p.min_length.max(STEP) {
        return None;
    }
    let at = |t: f32| {
        let q = point(t);
        let off = p.wobble * noise(seed, t / WAVELENGTH);
        [q[0] + n[0] * off, q[1] + n[1] * off]
    };
    let pieces = if p.wobble > 0.0 {
        (length * PIECES_PER_WAVE / WAVELENGTH).ceil().max(1.0) as usize
    } else {
        1
    };
    let step = length / pieces as f32;
    let points = (0..=pieces).map(|k| at(a + k as f32 * step)).collect();
    Some(HatchRun {
        level,
        points,
        length,
    })
}

fn min_max(v: impl Iterator<Item = f32>) -> (f32, f32) {
    v.fold((f32::MAX, f32::MIN), |(a, b), x| (a.min(x), b.max(x)))
}

/// A seeded hash of a level and a line (SplitMix64's finaliser).
fn hash(a: u64, b: u64) -> u64 {
    let mut z = a.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ b.wrapping_add(0x632B_E59B_D9B4_E019);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Smooth value noise in `-1..=1` along a line: seeded values at integer
/// `x`, eased between. The same line wobbles the same way in every picture
/// it is drawn in, so a line that stays in an animation stays still.
fn noise(seed: u64, x: f32) -> f32 {
    let i = x.floor();
    let f = x - i;
    let v = |k: f32| (hash(seed, k as i64 as u64) >> 40) as f32 / (1u64 << 23) as f32 - 1.0;
    let s = f * f * (3.0 - 2.0 * f);
    v(i) + s * (v(i + 1.0) - v(i))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> HatchParams {
        HatchParams {
            levels: vec![0.85, 0.65, 0.45, 0.25],
            angles: vec![45.0, -45.0],
            spacing: 4.0,
            overshoot: 0.0,
            wobble: 0.0,
            gamma: 1.0,
            min_length: 1.0,
            line_width: 1.0,
        }
    }

    /// A tone map that darkens from left (white) to right (black).
    fn ramp() -> Tone {
        Tone {
            map: GrayF::from_fn(100, 40, |x, _| 1.0 - x as f32 / 99.0),
            unit: 1.0,
            face_width: 500.0,
        }
    }

    /// Ink coverage of the runs of levels `0..=upto` in a column strip.
    fn density(runs: &[HatchRun], x0: f32, x1: f32) -> f32 {
        runs.iter()
            .flat_map(|r| r.points.windows(2))
            .map(|c| {
                let (a, b) = (c[0], c[1]);
                let len = (b[0] - a[0]).hypot(b[1] - a[1]);
                let inside = ((a[0] + b[0]) / 2.0 >= x0 && (a[0] + b[0]) / 2.0 < x1) as u8 as f32;
                len * inside
            })
            .sum()
    }

    #[test]
    fn the_levels_laid_in_parallel_come_out_in_order() {
        let with = |threads| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| hatch(&ramp(), 100, 40, &params()))
        };
        let one = with(1);
        assert!(one.windows(2).all(|r| r[0].level <= r[1].level));
        assert_eq!(one, with(3));
    }

    #[test]
    fn darker_tone_gets_more_lines_and_levels_nest() {
        let runs = hatch(&ramp(), 100, 40, &params());
        let (light, dark) = (density(&runs, 20.0, 30.0), density(&runs, 85.0, 95.0));
        assert!(dark > 2.5 * light, "{light} vs {dark}");
        assert!(density(&runs, 0.0, 10.0) == 0.0, "white is paper");
        // Every level's lines lie in the region of the level before.
        for r in &runs {
            let limit = params().levels[r.level];
            for c in r.points.windows(2) {
                let mid = [(c[0][0] + c[1][0]) / 2.0, (c[0][1] + c[1][1]) / 2.0];
                assert!(
                    ramp().at(mid) < limit + 0.05,
                    "level {} at {mid:?}",
                    r.level
                );
            }
        }
        // Four levels: two directions.
        let dirs: Vec<bool> = runs
            .iter()
            .map(|r| {
                let (a, b) = (r.points[0], r.points[r.points.len() - 1]);
                (b[0] - a[0]) * (b[1] - a[1]) < 0.0
            })
            .collect();
        assert!(dirs.iter().any(|&x| x) && dirs.iter().any(|&x| !x));
    }

    #[test]
    fn a_lighter_levels_lines_are_in_every_darker_picture() {
        // Darker everywhere: each run of the lighter picture is covered by a
        // run of the same level in the darker one.
        let light = ramp();
        let dark = Tone {
            map: GrayF::from_fn(100, 40, |x, y| light.map.get(x, y) * 0.8),
            unit: 1.0,
            face_width: 500.0,
        };
        let (a, b) = (
            hatch(&light, 100, 40, &params()),
            hatch(&dark, 100, 40, &params()),
        );
        for r in &a {
            let (x, y) = (r.points[0], r.points[r.points.len() - 1]);
            let mid = [(x[0] + y[0]) / 2.0, (x[1] + y[1]) / 2.0];
            let found = b.iter().any(|s| {
                s.level == r.level
                    && s.points.windows(2).any(|c| {
                        let (p, q) = (c[0], c[1]);
                        let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
                        let t = ((mid[0] - p[0]) * dx + (mid[1] - p[1]) * dy) / (dx * dx + dy * dy);
                        let e = [p[0] + t * dx - mid[0], p[1] + t * dy - mid[1]];
                        (-0.01..=1.01).contains(&t) && e[0].hypot(e[1]) < 0.01
                    })
            });
            assert!(found, "level {} run at {mid:?} lost", r.level);
        }
        assert!(b.len() > a.len());
    }

    #[test]
    fn runs_stay_in_the_picture_and_wobble_is_bounded() {
        let mut p = params();
        p.overshoot = 3.0;
        p.wobble = 0.5;
        let tone = Tone {
            map: GrayF::from_fn(10, 10, |_, _| 0.1),
            unit: 5.0,
            face_width: 500.0,
        };
        let runs = hatch(&tone, 50, 50, &p);
        assert!(!runs.is_empty());
        for r in &runs {
            for q in &r.points {
                assert!(
                    (-0.6..=50.6).contains(&q[0]) && (-0.6..=50.6).contains(&q[1]),
                    "{q:?}"
                );
            }
        }
        assert!(hatch(
            &Tone {
                map: GrayF::new(0, 0),
                unit: 1.0,
                face_width: 500.0,
            },
            50,
            50,
            &p
        )
        .is_empty());
        assert!(hatch(&tone, 0, 0, &p).is_empty());
    }

    #[test]
    fn a_small_face_gets_finer_hatching_but_never_thin_lines() {
        let tone = |face_width| Tone {
            map: GrayF::new(1, 1),
            unit: 1.0,
            face_width,
        };
        // In proportion to the face, larger or smaller than 250 px.
        assert_eq!(tone(250.0).hatch_scale(1.5), 1.0);
        assert_eq!(tone(600.0).hatch_scale(1.5), 2.4);
        assert!((tone(200.0).hatch_scale(1.5) - 0.8).abs() < 1e-6);
        // 1.5 px lines go no thinner than MIN_WIDTH.
        assert!((tone(50.0).hatch_scale(1.5) * 1.5 - MIN_WIDTH).abs() < 1e-6);
        // A style that asks for thin lines keeps them (scale 1 at most).
        assert_eq!(tone(50.0).hatch_scale(0.5), 1.0);
    }
}
