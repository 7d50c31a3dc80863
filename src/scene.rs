//! The portrait as a vector scene, before styling: Bézier detail strokes
//! fitted to the tracked lines, dots, and the two-tone regions traced into
//! closed Bézier paths.

use crate::face::WindowName;
use crate::lines::bezier::{Cubic, Point};
use crate::lines::fit::{fit, Fit, FitParams};
use crate::lines::outline::trace_outlines;
use crate::lines::track::{chain_length, track};
use crate::lines::FlRec;
use crate::raster::dt::feature_transform;
use crate::raster::thin::thin;
use crate::raster::Bitmap;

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
    /// pixels. The morph moves these and refits with the same structure.
    pub samples: Vec<Point>,
    /// The fit: cubic segments and the structure that produced them.
    pub fit: Fit,
}

/// A dot (freckle), photo pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneDot {
    /// The face window it came from; `None` for line art.
    pub window: Option<WindowName>,
    /// Centre, photo pixels.
    pub at: Point,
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
    /// The detail strokes.
    pub strokes: Vec<Stroke>,
    /// The dots.
    pub dots: Vec<SceneDot>,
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
            }
        })
        .collect();
    let dots = rec
        .dots
        .iter()
        .map(|d| SceneDot {
            window: Some(d.window),
            at: [d.x + c, d.y + c],
        })
        .collect();
    let regions = fitted_regions(two_tone, min_area, params, open_at_border);
    Scene {
        width: rec.width,
        height: rec.height,
        regions,
        strokes,
        dots,
    }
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
        let pieces = if open_at_border {
            border_cuts(&contour.points, on_border)
        } else {
            None
        };
        match pieces {
            None => {
                let f = fit(&contour.points, true, params);
                regions.push(Region {
                    hole: contour.hole,
                    closed: true,
                    samples: contour.points,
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
/// anti-aliased rim) become regions, and the rest, the lines,
/// are thinned, tracked and fitted into strokes that belong to no window.
/// Slivers the opening leaves at a fill's corners (chains shorter than two
/// radii and dots, within two pixels of a fill's core's reach) are dropped. Cost: two exact distance
/// transforms, thinning and tracing, O(pixels), plus the fits.
pub fn art_scene(ink: &Bitmap, min_area: usize, params: &FitParams, open_at_border: bool) -> Scene {
    let (w, h) = (ink.width(), ink.height());
    let r2 = ART_LINE_RADIUS * ART_LINE_RADIUS;
    let paper = Bitmap::from_fn(w, h, |x, y| !ink.get(x, y));
    let core = match feature_transform(&paper) {
        Ok(ft) => Bitmap::from_fn(w, h, |x, y| ink.get(x, y) && ft.dist2(x, y) as f32 > r2),
        Err(_) => ink.clone(), // no paper at all: everything is fill
    };
    // Distances to the core: a pixel is part of a fill within one pixel more
    // than the radius, so a fill's anti-aliased rim stays with it.
    let to_core = feature_transform(&core).ok();
    let core_dist2 = |x: usize, y: usize| to_core.as_ref().map_or(u32::MAX, |ft| ft.dist2(x, y));
    let grow2 = (ART_LINE_RADIUS + 1.0) * (ART_LINE_RADIUS + 1.0);
    let solid = Bitmap::from_fn(w, h, |x, y| {
        ink.get(x, y) && (core_dist2(x, y) as f32) <= grow2
    });
    let lines = Bitmap::from_fn(w, h, |x, y| ink.get(x, y) && !solid.get(x, y));
    let tracks = track(&thin(&lines));
    let centre = |(x, y): (u32, u32)| [x as f32 + 0.5, y as f32 + 0.5];
    let near2 = (ART_LINE_RADIUS + 2.0) * (ART_LINE_RADIUS + 2.0);
    let beside_fill = |(x, y): (u32, u32)| core_dist2(x as usize, y as usize) as f32 <= near2;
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
        })
        .collect();
    Scene {
        width: w as u32,
        height: h as u32,
        regions: fitted_regions(&solid, min_area, params, open_at_border),
        strokes,
        dots,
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
        assert_eq!(s.regions.len(), 1);
        let xs = s.regions[0].samples.iter().map(|p| p[0]);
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
        assert!(s.regions.is_empty());
        assert_eq!(s.strokes.len(), 1);
        assert!(s.strokes[0].closed);
        let all = Bitmap::from_fn(40, 40, |_, _| true);
        let s = art_scene(&all, 4, &params(), false);
        assert!(s.strokes.is_empty() && s.dots.is_empty());
        assert_eq!(s.regions.len(), 1);
        let none = Bitmap::new(40, 40);
        let s = art_scene(&none, 4, &params(), false);
        assert!(s.strokes.is_empty() && s.regions.is_empty() && s.dots.is_empty());
    }
}
