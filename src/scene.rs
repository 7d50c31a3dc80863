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
/// pixels. Cost: O(photo pixels) for tracing plus the fits, roughly linear
/// in the number of samples.
pub fn build_scene(two_tone: &Bitmap, rec: &FlRec, min_area: usize, params: &FitParams) -> Scene {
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
    let regions = trace_outlines(two_tone, min_area)
        .into_iter()
        .map(|contour| {
            let f = fit(&contour.points, true, params);
            Region {
                hole: contour.hole,
                closed: true,
                samples: contour.points,
                fit: f,
            }
        })
        .collect();
    Scene {
        width: rec.width,
        height: rec.height,
        regions,
        strokes,
        dots,
    }
}

/// The cubic segments of every region, one closed chain each.
pub fn region_cubics(scene: &Scene) -> impl Iterator<Item = &[Cubic]> {
    scene.regions.iter().map(|r| r.fit.segments.as_slice())
}
