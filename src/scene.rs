//! The portrait as a vector scene, before styling: Bézier detail strokes
//! fitted to the tracked lines, dots, and the two-tone regions traced into
//! closed Bézier paths.

use crate::face::{Similarity, WindowName};
use crate::lines::bezier::{Cubic, Point};
use crate::lines::coherent::{band_strength, split_ink, LineLayer, SplitInk};
use crate::lines::fit::{densified, fit, Fit, FitParams};
use crate::lines::outline::trace_outlines;
use crate::lines::track::{chain_length, track};
use crate::lines::FlRec;
use crate::raster::dt::feature_transform;
use crate::raster::thin::thin;
use crate::raster::Bitmap;
use crate::render::hatch::Tone;

/// One detail stroke: a tracked line fitted with cubic Béziers.
#[derive(Clone, Debug, PartialEq)]
pub struct Stroke {
    /// The face window it came from; `None` for a line of line art, which
    /// belongs to no window and is always drawn.
    pub window: Option<WindowName>,
    /// Its length in photo pixels (from the record).
    pub length: f32,
    /// Whether it is a closed loop.
    pub closed: bool,
    /// The samples it was fitted to: the skeleton pixels' centres, photo
    /// pixels (for a line of the line layer, with the staircase smoothed
    /// out). The morph moves these and refits with the same structure.
    pub samples: Vec<Point>,
    /// The fit: cubic segments and the structure that produced them.
    pub fit: Fit,
    /// For a line of the line layer, its strength (`0..=1`) at each sample,
    /// which sets its width; `None` for a detail stroke or a line of line
    /// art, drawn at the style's constant detail width.
    pub strength: Option<Vec<f32>>,
    /// Whether its first and last sample are free ends, where a tapered
    /// style narrows it; an end that meets other lines at a junction keeps
    /// its width, so the lines join without a gap.
    pub free_ends: [bool; 2],
    /// A factor on a line-layer stroke's width, `0..=1`: 1 in a portrait;
    /// in a morph, a line fades to 0 as it arrives in the other portrait.
    pub weight: f32,
}

#[cfg(test)]
impl Stroke {
    /// A detail stroke of the left eye's window through `samples`, fitted
    /// with the default parameters, its length the sample count: for tests.
    pub(crate) fn detail(samples: Vec<Point>, closed: bool) -> Stroke {
        Stroke {
            window: Some(WindowName::LE),
            length: samples.len() as f32,
            closed,
            fit: fit(&samples, closed, &FitParams::default()),
            samples,
            strength: None,
            free_ends: [true; 2],
            weight: 1.0,
        }
    }
}

/// A dot (freckle), photo pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneDot {
    /// The face window it came from; `None` for line art.
    pub window: Option<WindowName>,
    /// Centre, photo pixels.
    pub at: Point,
    /// The mark's radius, photo pixels; 0 for one drawn at the style's dot
    /// radius.
    pub r: f32,
    /// How much of it is drawn (`0..=1`, scaling its radius): 1 but where a
    /// morph makes it vanish on the way.
    pub weight: f32,
}

/// One boundary of the two-tone illustration, fitted: closed as traced, or
/// an open piece of one while it morphs.
#[derive(Clone, Debug, PartialEq)]
pub struct Region {
    /// Whether it bounds a hole.
    pub hole: bool,
    /// Whether it is a closed boundary (always, unless split by a morph).
    pub closed: bool,
    /// The crack-midpoint polygon it was fitted to, photo pixels.
    pub samples: Vec<Point>,
    /// The closed fit.
    pub fit: Fit,
}

/// The unstyled vector portrait in photo pixel coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// Photo width, pixels.
    pub width: u32,
    /// Photo height, pixels.
    pub height: u32,
    /// The two-tone regions' boundaries (fill them even-odd).
    pub regions: Vec<Region>,
    /// The strokes: detail strokes, the line layer's lines, line art's
    /// lines.
    pub strokes: Vec<Stroke>,
    /// The dots.
    pub dots: Vec<SceneDot>,
    /// The line layer's solid areas (brows, lash lines, dark hair), filled
    /// even-odd in the line colour.
    pub solids: Vec<Region>,
    /// The photo's tone, for a style that hatches it.
    pub tone: Option<Tone>,
    /// The width of the face box, photo pixels, that the pen is sized by
    /// (see [`crate::render::styling::pen_scale`]); 0 where there is no
    /// face (line art), which draws with the style's sizes as written.
    pub face_width: f32,
}

impl Scene {
    /// A scene of nothing on a `width × height` photo.
    pub fn empty(width: u32, height: u32) -> Scene {
        Scene {
            width,
            height,
            regions: vec![],
            strokes: vec![],
            dots: vec![],
            solids: vec![],
            tone: None,
            face_width: 0.0,
        }
    }

    /// This scene carried by the similarity `m` into a `width × height`
    /// frame: every sample, curve, dot and solid moved and scaled, lengths
    /// and dot radii scaled, the tone resampled. The drawing is the same
    /// drawing, only placed elsewhere: a morph's end frame is B's portrait
    /// as analysed on B's own photo. Cost: linear in the scene.
    pub fn transformed(&self, m: &Similarity, width: u32, height: u32) -> Scene {
        let pts = |v: &[Point]| v.iter().map(|&p| m.apply(p)).collect::<Vec<_>>();
        let fit = |f: &Fit| Fit {
            segments: f
                .segments
                .iter()
                .map(|c| Cubic {
                    p0: m.apply(c.p0),
                    p1: m.apply(c.p1),
                    p2: m.apply(c.p2),
                    p3: m.apply(c.p3),
                })
                .collect(),
            structure: f.structure.clone(),
        };
        let region = |r: &Region| Region {
            samples: pts(&r.samples),
            fit: fit(&r.fit),
            ..r.clone()
        };
        Scene {
            width,
            height,
            regions: self.regions.iter().map(region).collect(),
            strokes: self
                .strokes
                .iter()
                .map(|s| Stroke {
                    length: s.length * m.scale,
                    samples: pts(&s.samples),
                    fit: fit(&s.fit),
                    ..s.clone()
                })
                .collect(),
            dots: self
                .dots
                .iter()
                .map(|d| SceneDot {
                    at: m.apply(d.at),
                    r: d.r * m.scale,
                    ..*d
                })
                .collect(),
            solids: self.solids.iter().map(region).collect(),
            tone: self.tone.as_ref().map(|t| t.transformed(m, width, height)),
            face_width: self.face_width * m.scale,
        }
    }
}

/// Fits every line of `rec` (already filtered by level of detail) into a
/// stroke, and traces and fits the two-tone regions of at least `min_area`
/// pixels. With `open_at_border`, boundaries are cut where they run along
/// the image border, so drawn as outlines they do not frame the picture;
/// the pieces are open. Cost: O(photo pixels) for tracing plus the fits,
/// roughly linear in the number of samples.
pub fn build_scene(
    two_tone: &Bitmap,
    rec: &FlRec,
    min_area: usize,
    params: &FitParams,
    open_at_border: bool,
) -> Scene {
    let c = 0.5 / rec.scale.max(1e-3);
    let strokes = rec
        .lines
        .iter()
        .map(|l| {
            let samples: Vec<Point> = l.points.iter().map(|p| [p[0] + c, p[1] + c]).collect();
            let f = fit(&samples, l.closed, params);
            Stroke {
                window: Some(l.window),
                length: l.length,
                closed: l.closed,
                samples,
                fit: f,
                strength: None,
                free_ends: [true; 2],
                weight: 1.0,
            }
        })
        .collect();
    let dots = rec
        .dots
        .iter()
        .map(|d| SceneDot {
            window: Some(d.window),
            // A freckle's centre is already a pixel centre.
            at: if d.r > 0.0 {
                [d.x + 0.5, d.y + 0.5]
            } else {
                [d.x + c, d.y + c]
            },
            r: d.r,
            weight: 1.0,
        })
        .collect();
    let regions = fitted_regions(two_tone, min_area, params, open_at_border);
    Scene {
        width: rec.width,
        height: rec.height,
        regions,
        strokes,
        dots,
        solids: Vec::new(),
        tone: None,
        face_width: 0.0,
    }
}

/// Adds a line layer to a scene: every line at least `min_length` photo
/// pixels long as a stroke with its strengths (before the detail strokes,
/// so details draw on top), and the solid areas. Cost: the fits, linear in
/// the samples.
pub fn add_line_layer(scene: &mut Scene, layer: &LineLayer, min_length: f32, params: &FitParams) {
    let lines = layer
        .lines
        .iter()
        .filter(|l| l.length >= min_length && l.points.len() >= 2)
        .map(|l| Stroke {
            window: None,
            length: l.length,
            closed: l.closed,
            fit: fit(&l.points, l.closed, params),
            samples: l.points.clone(),
            strength: Some(l.strength.clone()),
            free_ends: l.free_ends,
            weight: 1.0,
        });
    let details = std::mem::take(&mut scene.strokes);
    scene.strokes = lines.chain(details).collect();
    scene.solids = layer
        .solids
        .iter()
        .map(|c| {
            let samples = densified(&c.points, true);
            Region {
                hole: c.hole,
                closed: true,
                fit: fit(&samples, true, params),
                samples,
            }
        })
        .collect();
}

/// The two-tone regions of at least `min_area` pixels, traced and fitted;
/// with `open_at_border`, cut where they run along the image border.
fn fitted_regions(
    two_tone: &Bitmap,
    min_area: usize,
    params: &FitParams,
    open_at_border: bool,
) -> Vec<Region> {
    let (w, h) = (two_tone.width() as f32, two_tone.height() as f32);
    let on_border = |p: &Point| p[0] <= 0.0 || p[1] <= 0.0 || p[0] >= w || p[1] >= h;
    let mut regions = Vec::new();
    for contour in trace_outlines(two_tone, min_area) {
        let points = densified(&contour.points, true);
        let pieces = if open_at_border {
            border_cuts(&points, on_border)
        } else {
            None
        };
        match pieces {
            None => {
                let f = fit(&points, true, params);
                regions.push(Region {
                    hole: contour.hole,
                    closed: true,
                    samples: points,
                    fit: f,
                });
            }
            Some(runs) => {
                for samples in runs.into_iter().filter(|r| r.len() >= 2) {
                    let f = fit(&samples, false, params);
                    regions.push(Region {
                        hole: contour.hole,
                        closed: false,
                        samples,
                        fit: f,
                    });
                }
            }
        }
    }
    regions
}

/// How wide a line of line art may be before it counts as a filled area:
/// ink more than this many pixels from paper is the core of a fill. On the
/// pixel grid that makes ink up to 4 pixels across a line (its middle is at
/// most 2 pixels from paper) and ink 5 or more across a fill; a line drawn
/// 4 px wide between pixel rows inks 5 and so counts as fill.
pub const ART_LINE_RADIUS: f32 = 2.5;

/// The scene of line art (ink on paper, as rendered from an SVG drawing):
/// filled areas (ink deeper than [`ART_LINE_RADIUS`], and the ink within
/// one pixel more than that radius of it: an opening that keeps a fill's
/// anti-aliased rim) become regions, and the rest, the lines, are thinned,
/// tracked and fitted into strokes that belong to no window, with the
/// width of their ink as their strength (so a style that draws a line
/// layer redraws them as wide as they were).
/// Slivers the opening leaves at a fill's corners (chains shorter than two
/// radii and dots, touching a fill) are dropped. Cost: three exact distance
/// transforms, thinning and tracing, O(pixels), plus the fits.
pub fn art_scene(ink: &Bitmap, min_area: usize, params: &FitParams, open_at_border: bool) -> Scene {
    let (w, h) = (ink.width(), ink.height());
    let SplitInk {
        solid,
        lines,
        depth,
    } = split_ink(ink, ART_LINE_RADIUS);
    // Distances to the solid areas, to drop the slivers beside them.
    let to_solid = feature_transform(&solid).ok();
    let solid_dist2 = |x: usize, y: usize| to_solid.as_ref().map_or(u32::MAX, |ft| ft.dist2(x, y));
    let skeleton = thin(&lines);
    let tracks = track(&skeleton);
    // How deep in ink each skeleton pixel lies: the line's own width, which
    // the line layer's styling reproduces.
    let strength_at = |(x, y): (u32, u32)| {
        depth
            .as_ref()
            .map_or(0.0, |ft| band_strength(ft.distance(x as usize, y as usize)))
    };
    let free = |p: Option<&(u32, u32)>| {
        p.is_some_and(|&(x, y)| skeleton.ink_neighbours8(x as usize, y as usize) <= 1)
    };
    let centre = |(x, y): (u32, u32)| [x as f32 + 0.5, y as f32 + 0.5];
    // Touching a solid area (8-adjacent to it).
    let near2 = 2.0f32;
    let beside_fill = |(x, y): (u32, u32)| solid_dist2(x as usize, y as usize) as f32 <= near2;
    let min_len = 2.0 * ART_LINE_RADIUS as f64;
    let strokes = tracks
        .lines
        .into_iter()
        .filter_map(|chain| {
            let length = chain_length(&chain.points, chain.closed);
            if length < min_len && chain.points.iter().any(|&p| beside_fill(p)) {
                return None;
            }
            let samples: Vec<Point> = chain.points.iter().map(|&p| centre(p)).collect();
            let fit = fit(&samples, chain.closed, params);
            Some(Stroke {
                window: None,
                length: length as f32,
                closed: chain.closed,
                samples,
                fit,
                strength: Some(chain.points.iter().map(|&p| strength_at(p)).collect()),
                free_ends: if chain.closed {
                    [false; 2]
                } else {
                    [free(chain.points.first()), free(chain.points.last())]
                },
                weight: 1.0,
            })
        })
        .collect();
    let dots = tracks
        .dots
        .into_iter()
        .filter(|&p| !beside_fill(p))
        .map(|p| SceneDot {
            window: None,
            at: centre(p),
            r: 0.0,
            weight: 1.0,
        })
        .collect();
    // The fills are the drawing's solid areas: drawn filled by a style with
    // a line layer, and as its base regions by one without.
    Scene {
        width: w as u32,
        height: h as u32,
        regions: Vec::new(),
        strokes,
        dots,
        solids: fitted_regions(&solid, min_area, params, open_at_border),
        tone: None,
        face_width: 0.0,
    }
}

/// The runs of a closed polygon's vertices that are off the border, each
/// with the border vertices on either side (so a piece reaches the edge);
/// `None` when no vertex is on the border.
fn border_cuts(points: &[Point], on_border: impl Fn(&Point) -> bool) -> Option<Vec<Vec<Point>>> {
    let n = points.len();
    let first = (0..n).find(|&i| on_border(&points[i]))?;
    let mut runs = Vec::new();
    let mut run: Vec<Point> = Vec::new();
    for k in 1..=n {
        let i = (first + k) % n;
        let prev = (i + n - 1) % n;
        if on_border(&points[i]) {
            if !run.is_empty() {
                run.push(points[i]);
                runs.push(std::mem::take(&mut run));
            }
        } else {
            if run.is_empty() {
                run.push(points[prev]);
            }
            run.push(points[i]);
        }
    }
    if !run.is_empty() {
        runs.push(run);
    }
    Some(runs)
}

/// The cubic segments of every region, one closed chain each.
pub fn region_cubics(scene: &Scene) -> impl Iterator<Item = &[Cubic]> {
    scene.regions.iter().map(|r| r.fit.segments.as_slice())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> FitParams {
        FitParams {
            tolerance: 0.8,
            corner_angle: 60.0,
        }
    }

    #[test]
    fn a_thin_bar_is_fitted_without_bulging() {
        // A bar 53 px long and 1 to 4 px thick is traced as its four
        // corners; fitted through them alone, two cubics passed every
        // corner and bulged 13 px off the bar.
        for rows in 1..5 {
            let bar = Bitmap::from_fn(100, 30, |x, y| y < rows && (20..73).contains(&x));
            let regions = fitted_regions(&bar, 0, &FitParams::default(), false);
            assert_eq!(regions.len(), 1);
            let tol = FitParams::default().tolerance + 0.01;
            for c in &regions[0].fit.segments {
                for k in 0..=32 {
                    let [x, y] = c.eval(k as f32 / 32.0);
                    assert!(
                        (20.0 - tol..=73.0 + tol).contains(&x)
                            && (-tol..=rows as f32 + tol).contains(&y),
                        "{rows} rows: ({x}, {y}) off the bar"
                    );
                }
            }
        }
    }

    #[test]
    fn line_art_splits_into_strokes_fills_and_dots() {
        // A 3 px wide horizontal line, a 20×20 filled square, one speck.
        let ink = Bitmap::from_fn(100, 60, |x, y| {
            ((10..70).contains(&x) && (9..12).contains(&y))
                || ((70..90).contains(&x) && (30..50).contains(&y))
                || (x == 20 && y == 40)
        });
        let s = art_scene(&ink, 4, &params(), false);
        assert_eq!(s.strokes.len(), 1, "{:?}", s.strokes.len());
        let st = &s.strokes[0];
        assert!(st.window.is_none() && !st.closed);
        assert!((55.0..=61.0).contains(&st.length), "length {}", st.length);
        assert!(st.samples.iter().all(|p| (p[1] - 10.5).abs() <= 1.0));
        assert!(s.regions.is_empty());
        assert_eq!(s.solids.len(), 1);
        let xs = s.solids[0].samples.iter().map(|p| p[0]);
        let (lo, hi) = xs.fold((f32::MAX, f32::MIN), |(a, b), x| (a.min(x), b.max(x)));
        assert!(lo >= 69.0 && hi <= 91.0, "{lo}..{hi}");
        assert_eq!(s.dots.len(), 1);
        assert_eq!(s.dots[0].at, [20.5, 40.5]);
    }

    #[test]
    fn line_art_of_only_lines_or_only_ink_is_handled() {
        let ring = Bitmap::from_fn(40, 40, |x, y| {
            let d = ((x as f32 - 20.0).powi(2) + (y as f32 - 20.0).powi(2)).sqrt();
            (11.0..13.0).contains(&d)
        });
        let s = art_scene(&ring, 4, &params(), false);
        assert!(s.solids.is_empty());
        assert_eq!(s.strokes.len(), 1);
        assert!(s.strokes[0].closed);
        let all = Bitmap::from_fn(40, 40, |_, _| true);
        let s = art_scene(&all, 4, &params(), false);
        assert!(s.strokes.is_empty() && s.dots.is_empty());
        assert_eq!(s.solids.len(), 1);
        let none = Bitmap::new(40, 40);
        let s = art_scene(&none, 4, &params(), false);
        assert!(s.strokes.is_empty() && s.solids.is_empty() && s.dots.is_empty());
    }
}
