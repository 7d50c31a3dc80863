//! Styling: a vector scene and a style become a drawing. This is the only
//! place where style settings turn into geometry (tapered outlines, hatch
//! lines, jitter), so the SVG and raster outputs, which both draw the
//! result, cannot disagree about them.

use lyon::algorithms::hatching::{HatchSegment, Hatcher, HatchingOptions, RegularHatchingPattern};
use lyon::math::{point, Angle};
use lyon::path::Path as LyonPath;

use super::drawing::{Drawing, Item, Layer, LineCap, LineJoin, Paint, SubPath};
use crate::face::WindowName;
use crate::lines::bezier::{Cubic, Point};
use crate::scene::{Scene, Stroke};
use crate::style::{BaseMode, Cap, Color, Join, Style};

fn rgb(c: Color) -> [u8; 3] {
    [c.r, c.g, c.b]
}

fn cap(c: Cap) -> LineCap {
    match c {
        Cap::Butt => LineCap::Butt,
        Cap::Round => LineCap::Round,
        Cap::Square => LineCap::Square,
    }
}

fn join(j: Join) -> LineJoin {
    match j {
        Join::Miter => LineJoin::Miter,
        Join::Round => LineJoin::Round,
        Join::Bevel => LineJoin::Bevel,
    }
}

/// A small, fast, seedable generator (SplitMix64): the jitter must be the
/// same on every run and platform, and needs no statistical finesse.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        // Uniform in [-1, 1).
        (z >> 40) as f32 / (1u64 << 23) as f32 - 1.0
    }

    fn offset(&mut self, amp: f32) -> Point {
        [self.next() * amp, self.next() * amp]
    }
}

fn add(a: Point, b: Point) -> Point {
    [a[0] + b[0], a[1] + b[1]]
}

/// A stroke's cubics with a seeded wobble: segment ends move by one shared
/// offset (so the chain stays connected), control points by their own.
fn jittered(cubics: &[Cubic], amp: f32, rng: &mut SplitMix) -> Vec<Cubic> {
    if amp <= 0.0 {
        return cubics.to_vec();
    }
    let mut prev_end = rng.offset(amp);
    cubics
        .iter()
        .map(|c| {
            let end = rng.offset(amp);
            let out = Cubic {
                p0: add(c.p0, prev_end),
                p1: add(c.p1, rng.offset(amp)),
                p2: add(c.p2, rng.offset(amp)),
                p3: add(c.p3, end),
            };
            prev_end = end;
            out
        })
        .collect()
}

/// Points per cubic segment of a tapered outline. A fixed count, not a
/// flattening tolerance: the outlines of a stroke's start and end shapes in
/// a morph then have the same number of vertices, so SMIL can interpolate
/// them.
const TAPER_STEPS: usize = 8;

/// The outline of an open stroke whose width narrows towards both ends, as
/// a closed polygon. The width profile is
/// `width · √(min(1, s / (taper·L), (L − s) / (taper·L)))` along the arc
/// length `s`: blunt like a pen set down and lifted, not a needle.
/// Its vertex count depends only on the number of segments.
fn tapered_outline(cubics: &[Cubic], width: f32, taper: f32) -> Option<SubPath> {
    let mut pts = vec![cubics.first()?.p0];
    for c in cubics {
        pts.extend((1..=TAPER_STEPS).map(|j| c.eval(j as f32 / TAPER_STEPS as f32)));
    }
    let mut s = vec![0.0f32; pts.len()];
    for i in 1..pts.len() {
        s[i] = s[i - 1] + (pts[i][0] - pts[i - 1][0]).hypot(pts[i][1] - pts[i - 1][1]);
    }
    let total = *s.last()?;
    let ramp = (taper * total).max(1e-3);
    let mut left = Vec::with_capacity(2 * pts.len());
    let mut right = Vec::with_capacity(pts.len());
    for i in 0..pts.len() {
        let (a, b) = (pts[i.saturating_sub(1)], pts[(i + 1).min(pts.len() - 1)]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let n = dx.hypot(dy);
        // A degenerate (zero-length) stretch has no direction: no offset.
        let (nx, ny) = if n > 1e-6 {
            (-dy / n, dx / n)
        } else {
            (0.0, 0.0)
        };
        let f = (s[i] / ramp)
            .min((total - s[i]) / ramp)
            .clamp(0.0, 1.0)
            .sqrt();
        // A hair of width at the tips keeps them visible when rasterized.
        let half = 0.5 * width * f.max(0.08);
        left.push([pts[i][0] + nx * half, pts[i][1] + ny * half]);
        right.push([pts[i][0] - nx * half, pts[i][1] - ny * half]);
    }
    right.reverse();
    left.extend(right);
    SubPath::from_points(&left, true)
}

/// A circle of radius `r` as four cubics.
fn circle(c: Point, r: f32) -> SubPath {
    const K: f32 = 0.552_284_8;
    let p = |dx: f32, dy: f32| [c[0] + dx, c[1] + dy];
    let quarter = |a: Point, b: Point, e: Point| (a, b, e);
    let segs = [
        quarter(p(r, K * r), p(K * r, r), p(0.0, r)),
        quarter(p(-K * r, r), p(-r, K * r), p(-r, 0.0)),
        quarter(p(-r, -K * r), p(-K * r, -r), p(0.0, -r)),
        quarter(p(K * r, -r), p(r, -K * r), p(r, 0.0)),
    ];
    SubPath {
        start: p(r, 0.0),
        segs: segs
            .iter()
            .map(|&(a, b, e)| super::drawing::Seg::Cubic(a, b, e))
            .collect(),
        closed: true,
    }
}

/// Hatch lines inside the regions (even-odd) at `angle` degrees, `spacing`
/// pixels apart, as two-point sub-paths.
fn hatch_lines(scene: &Scene, angle: f32, spacing: f32) -> Vec<SubPath> {
    // lyon's hatcher unwraps its first edge, so it must get at least one:
    // a polygon of non-zero area has edges in every direction.
    let has_area = |pts: &[Point]| {
        let a: f32 = (0..pts.len())
            .map(|i| {
                let (p, q) = (pts[i], pts[(i + 1) % pts.len()]);
                p[0] * q[1] - q[0] * p[1]
            })
            .sum();
        pts.len() >= 3 && a.is_finite() && a.abs() > 1e-3
    };
    let shapes: Vec<&[Point]> = scene
        .regions
        .iter()
        .filter(|r| r.closed && has_area(&r.samples))
        .map(|r| r.samples.as_slice())
        .collect();
    if shapes.is_empty() {
        return Vec::new();
    }
    let mut b = LyonPath::builder();
    for samples in shapes {
        let mut it = samples.iter();
        let Some(&first) = it.next() else { continue };
        b.begin(point(first[0], first[1]));
        for &p in it {
            b.line_to(point(p[0], p[1]));
        }
        b.end(true);
    }
    let path = b.build();
    let mut out = Vec::new();
    let mut hatcher = Hatcher::new();
    // lyon measures the hatch angle y-up; our image frame is y-down.
    let options = HatchingOptions::angle(Angle::degrees(-angle)).with_tolerance(0.1);
    hatcher.hatch_path(
        path.iter(),
        &options,
        &mut RegularHatchingPattern {
            interval: spacing.max(0.5),
            callback: &mut |seg: &HatchSegment| {
                let (a, b) = (seg.a.position, seg.b.position);
                if let Some(sp) = SubPath::from_points(&[[a.x, a.y], [b.x, b.y]], false) {
                    out.push(sp);
                }
            },
        },
    );
    out
}

fn base_layer(scene: &Scene, style: &Style) -> Layer {
    let base = &style.base;
    let color = rgb(base.color);
    // Fills and hatching need closed shapes; an outline draws open pieces too.
    let regions: Vec<SubPath> = scene
        .regions
        .iter()
        .filter(|r| r.closed || base.mode == BaseMode::Outline)
        .filter_map(|r| SubPath::from_cubics(&r.fit.segments, r.closed))
        .collect();
    let item = |paths: Vec<SubPath>, paint: Paint| Item {
        paths,
        paint,
        color,
        opacity: base.opacity,
        window: None,
        length: None,
    };
    let items = match base.mode {
        BaseMode::None => Vec::new(),
        BaseMode::Fill => vec![item(regions, Paint::Fill { even_odd: true })],
        BaseMode::Outline => vec![item(
            regions,
            Paint::Stroke {
                width: base.outline_width,
                cap: LineCap::Round,
                join: LineJoin::Round,
            },
        )],
        BaseMode::Hatch => {
            let paint = Paint::Stroke {
                width: base.hatch_width,
                cap: LineCap::Butt,
                join: LineJoin::Miter,
            };
            let mut items = vec![item(
                hatch_lines(scene, base.hatch_angle, base.hatch_spacing),
                paint,
            )];
            if base.cross_hatch {
                items.push(item(
                    hatch_lines(scene, base.hatch_angle + 90.0, base.hatch_spacing),
                    paint,
                ));
            }
            items
        }
    };
    Layer {
        id: "base".into(),
        items,
    }
}

fn stroke_item(stroke: &Stroke, style: &Style, rng: &mut SplitMix) -> Option<Item> {
    let d = &style.detail;
    let cubics = jittered(&stroke.fit.segments, d.jitter, rng);
    let (path, paint) = if d.taper > 0.0 && !stroke.closed {
        (
            tapered_outline(&cubics, d.width, d.taper)?,
            Paint::Fill { even_odd: false },
        )
    } else {
        (
            SubPath::from_cubics(&cubics, stroke.closed)?,
            Paint::Stroke {
                width: d.width,
                cap: cap(d.cap),
                join: join(d.join),
            },
        )
    };
    Some(Item {
        paths: vec![path],
        paint,
        color: rgb(d.color),
        opacity: d.intensity,
        window: stroke.window,
        // Line art's strokes have no window, so viewers never hide them.
        length: stroke.window.map(|_| stroke.length),
    })
}

/// Applies a style to a scene. Deterministic: the jitter's sequence depends
/// only on the style's seed and the scene. Cost: linear in the scene's
/// segments, plus hatching (linear in hatch lines × region edges crossed).
pub fn style_scene(scene: &Scene, style: &Style) -> Drawing {
    let mut rng = SplitMix(style.detail.seed);
    let mut layers = vec![base_layer(scene, style)];
    // Line art's lines first, in a `lines` group that only line art has;
    // then one group per face window, kept even when empty so a portrait's
    // document always has the same structure.
    let groups = std::iter::once(None).chain(WindowName::ALL.map(Some));
    for window in groups {
        let mut items: Vec<Item> = scene
            .strokes
            .iter()
            .filter(|s| s.window == window)
            .filter_map(|s| stroke_item(s, style, &mut rng))
            .collect();
        if style.detail.dots {
            for dot in scene.dots.iter().filter(|d| d.window == window) {
                items.push(Item {
                    paths: vec![circle(dot.at, style.detail.dot_radius)],
                    paint: Paint::Fill { even_odd: false },
                    color: rgb(style.detail.color),
                    opacity: style.detail.intensity,
                    window,
                    length: None,
                });
            }
        }
        if window.is_none() && items.is_empty() {
            continue;
        }
        layers.push(Layer {
            id: window.map_or("lines", |w| w.as_str()).into(),
            items,
        });
    }
    Drawing {
        width: scene.width,
        height: scene.height,
        paper: rgb(style.paper.color),
        layers,
    }
}
