//! The portrait as a vector scene, before styling: Bézier detail strokes
//! fitted to the tracked lines, dots, and the two-tone regions traced into
//! closed Bézier paths.

use crate::face::WindowName;
use crate::lines::bezier::{Cubic, Point};
use crate::lines::fit::{fit, Fit, FitParams};
use crate::lines::outline::trace_outlines;
use crate::lines::FlRec;
use crate::raster::Bitmap;

/// One detail stroke: a tracked line fitted with cubic Béziers.
#[derive(Clone, Debug, PartialEq)]
pub struct Stroke {
    /// The window it came from.
    pub window: WindowName,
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
    /// The window it came from.
    pub window: WindowName,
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
                window: l.window,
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
            window: d.window,
            at: [d.x + c, d.y + c],
        })
        .collect();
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
    Scene {
        width: rec.width,
        height: rec.height,
        regions,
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
