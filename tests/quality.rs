//! Portrait quality against the photo: the default style (line-drawing) on
//! the six bundled samples, scored by the same three measures as the
//! reference tool `quality.py` (features, specks, ink), from face-mesh
//! landmarks computed once with MediaPipe and stored in
//! `tests/data/landmarks/` (see the README there). No Python at test time.
//!
//! The floors hold today with a margin; a change that makes the drawings
//! worse (features lost, clutter on the skin, a blacker face) fails here.

mod common;

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use serde::Deserialize;

/// The landmark groups of `quality.py`, in its order.
const GROUPS: [&str; 5] = ["eyes", "brows", "lips", "nose", "jaw"];

/// Ink is luma below this, as in `quality.py`.
const INK_BELOW: u8 = 128;

/// Today's values per sample (line-drawing, as last measured: when the
/// brows got a ρ of their own; the astronaut's brows then lost three of
/// their 20 points, the other five samples' gained one to three), from
/// which the bounds are
/// derived: mean features, the five groups in `GROUPS` order, specks, ink
/// fraction.
struct Today {
    photo: &'static str,
    features: f64,
    groups: [f64; 5],
    specks: usize,
    ink: f64,
}

const TODAY: [Today; 6] = [
    Today {
        photo: "astronaut.png",
        features: 0.704,
        groups: [0.781, 0.550, 0.800, 0.692, 0.694],
        specks: 2,
        ink: 0.228,
    },
    Today {
        photo: "freckles.jpg",
        features: 0.830,
        groups: [0.938, 0.900, 0.900, 0.692, 0.722],
        // The freckles, drawn as dots, are most of these.
        specks: 28,
        ink: 0.111,
    },
    Today {
        photo: "grace_hopper.jpg",
        features: 0.795,
        groups: [0.906, 0.800, 0.775, 0.769, 0.722],
        specks: 11,
        ink: 0.219,
    },
    Today {
        photo: "woman_crying.png",
        features: 0.750,
        groups: [0.875, 0.900, 0.850, 0.846, 0.278],
        specks: 6,
        ink: 0.122,
    },
    Today {
        photo: "woman_sad.png",
        features: 0.841,
        groups: [0.969, 0.850, 0.950, 0.769, 0.667],
        specks: 1,
        ink: 0.126,
    },
    Today {
        photo: "woman_smile.png",
        features: 0.728,
        groups: [0.719, 0.950, 0.750, 0.692, 0.528],
        specks: 17,
        ink: 0.144,
    },
];

/// How far below today features may fall, on the mean and on each group; a
/// group may always lose one point (the 13 nose points are 0.077 each).
const FEATURES_MARGIN: f64 = 0.05;
/// The most specks inside the face oval, on every sample but freckles.jpg.
const MAX_SPECKS: usize = 25;
/// freckles.jpg keeps its freckles as dots by design: today's count plus this.
const FRECKLES_SPECKS_MARGIN: usize = 10;
/// How far above today the ink fraction of the face box may rise.
const INK_MARGIN: f64 = 0.02;

/// One `tests/data/landmarks/<stem>.json`.
#[derive(Deserialize)]
struct Landmarks {
    width: u32,
    height: u32,
    /// Width of all 468 landmarks (max x − min x).
    face_width: f64,
    /// `[x0, y0, x1, y1]` of all 468 landmarks.
    #[serde(rename = "box")]
    bbox: [f64; 4],
    eyes: Vec<[f64; 2]>,
    brows: Vec<[f64; 2]>,
    lips: Vec<[f64; 2]>,
    nose: Vec<[f64; 2]>,
    jaw: Vec<[f64; 2]>,
    /// The jaw points sorted by angle around their mean: the face oval.
    oval: Vec<[f64; 2]>,
}

impl Landmarks {
    fn load(photo: &str) -> Landmarks {
        let stem = Path::new(photo).file_stem().unwrap().to_str().unwrap();
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/landmarks")
            .join(format!("{stem}.json"));
        let text =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
    }

    /// The landmarks of the photo enlarged `k` times.
    fn scaled(&self, k: f64) -> Landmarks {
        let pts = |v: &[[f64; 2]]| v.iter().map(|p| [p[0] * k, p[1] * k]).collect();
        Landmarks {
            width: (self.width as f64 * k).round() as u32,
            height: (self.height as f64 * k).round() as u32,
            face_width: self.face_width * k,
            bbox: self.bbox.map(|v| v * k),
            eyes: pts(&self.eyes),
            brows: pts(&self.brows),
            lips: pts(&self.lips),
            nose: pts(&self.nose),
            jaw: pts(&self.jaw),
            oval: pts(&self.oval),
        }
    }

    fn group(&self, name: &str) -> &[[f64; 2]] {
        match name {
            "eyes" => &self.eyes,
            "brows" => &self.brows,
            "lips" => &self.lips,
            "nose" => &self.nose,
            "jaw" => &self.jaw,
            _ => unreachable!("{name}"),
        }
    }
}

/// The ink mask of a rendering: luma as Pillow's `convert("L")` computes it.
struct Ink {
    width: usize,
    height: usize,
    ink: Vec<bool>,
}

impl Ink {
    fn read(path: &Path) -> Ink {
        let img = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let (width, height) = (img.width() as usize, img.height() as usize);
        let luma: Vec<u8> = match img {
            image::DynamicImage::ImageLuma8(g) => g.into_raw(),
            image::DynamicImage::ImageLumaA8(g) => g.pixels().map(|p| p.0[0]).collect(),
            other => other
                .to_rgb8()
                .pixels()
                .map(|p| {
                    let [r, g, b] = p.0.map(u32::from);
                    // Pillow's ITU-R 601-2 luma transform, in 16-bit fixed point.
                    ((r * 19595 + g * 38470 + b * 7471 + 0x8000) >> 16) as u8
                })
                .collect(),
        };
        Ink {
            width,
            height,
            ink: luma.iter().map(|&l| l < INK_BELOW).collect(),
        }
    }

    fn at(&self, x: usize, y: usize) -> bool {
        self.ink[y * self.width + x]
    }
}

/// The three measures of `quality.py` on one rendering.
struct Measures {
    groups: [f64; 5],
    /// Points per group, for the one-point slack of the floors.
    points: [usize; 5],
    specks: usize,
    ink: f64,
}

impl Measures {
    fn features(&self) -> f64 {
        self.groups.iter().sum::<f64>() / self.groups.len() as f64
    }
}

/// Fraction of `points` with an ink pixel within `r` (Euclidean, between
/// pixel centres) of the pixel the point rounds to — what `quality.py`
/// reads from the distance transform of the background.
fn coverage(ink: &Ink, points: &[[f64; 2]], r: f64) -> f64 {
    let reach = r.floor() as i64;
    let (w, h) = (ink.width as i64, ink.height as i64);
    let hits = points
        .iter()
        .filter(|&&[x, y]| {
            // np.rint rounds half to even.
            let px = (x.round_ties_even() as i64).clamp(0, w - 1);
            let py = (y.round_ties_even() as i64).clamp(0, h - 1);
            (py - reach..=py + reach)
                .filter(|qy| (0..h).contains(qy))
                .any(|qy| {
                    (px - reach..=px + reach)
                        .filter(|qx| (0..w).contains(qx))
                        .any(|qx| {
                            let d2 = ((qx - px).pow(2) + (qy - py).pow(2)) as f64;
                            d2.sqrt() <= r && ink.at(qx as usize, qy as usize)
                        })
                })
        })
        .count();
    hits as f64 / points.len() as f64
}

/// Even-odd point-in-polygon test (the polygon is closed implicitly).
fn inside(poly: &[[f64; 2]], x: f64, y: f64) -> bool {
    let mut is_in = false;
    let mut j = poly.len() - 1;
    for i in 0..poly.len() {
        let ([xi, yi], [xj, yj]) = (poly[i], poly[j]);
        if (yi > y) != (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi {
            is_in = !is_in;
        }
        j = i;
    }
    is_in
}

/// Number of 8-connected ink components inside the oval (by pixel centre)
/// with fewer than `(0.006 · face width)² + 1` pixels.
fn specks(ink: &Ink, oval: &[[f64; 2]], face_width: f64) -> usize {
    let (w, h) = (ink.width, ink.height);
    let limit = (0.006 * face_width).powi(2) + 1.0;
    // Only the rows and columns the oval spans can be inside it.
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for &[x, y] in oval {
        (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
    }
    let cols = (x0.floor().max(0.0) as usize)..(x1.ceil().max(0.0) as usize).min(w);
    let rows = (y0.floor().max(0.0) as usize)..(y1.ceil().max(0.0) as usize).min(h);
    let mut mask = vec![false; w * h];
    for y in rows.clone() {
        for x in cols.clone() {
            mask[y * w + x] = ink.at(x, y) && inside(oval, x as f64 + 0.5, y as f64 + 0.5);
        }
    }
    let mut seen = vec![false; w * h];
    let mut stack = Vec::new();
    let mut count = 0;
    for y in rows {
        for x in cols.clone() {
            if !mask[y * w + x] || seen[y * w + x] {
                continue;
            }
            seen[y * w + x] = true;
            stack.push((x, y));
            let mut size = 0usize;
            while let Some((cx, cy)) = stack.pop() {
                size += 1;
                for ny in cy.saturating_sub(1)..=(cy + 1).min(h - 1) {
                    for nx in cx.saturating_sub(1)..=(cx + 1).min(w - 1) {
                        let k = ny * w + nx;
                        if mask[k] && !seen[k] {
                            seen[k] = true;
                            stack.push((nx, ny));
                        }
                    }
                }
            }
            if (size as f64) < limit {
                count += 1;
            }
        }
    }
    count
}

/// Fraction of ink in the landmark box, over `[int(y0), int(y1))` ×
/// `[int(x0), int(x1))` as `quality.py` slices it.
fn ink_fraction(ink: &Ink, [x0, y0, x1, y1]: [f64; 4]) -> f64 {
    let cut = |v: f64, n: usize| (v.trunc().max(0.0) as usize).min(n);
    let (x0, x1) = (cut(x0, ink.width), cut(x1, ink.width));
    let (y0, y1) = (cut(y0, ink.height), cut(y1, ink.height));
    let area = (x1 - x0) * (y1 - y0);
    assert!(area > 0, "empty face box");
    let dark = (y0..y1)
        .flat_map(|y| (x0..x1).map(move |x| (x, y)))
        .filter(|&(x, y)| ink.at(x, y))
        .count();
    dark as f64 / area as f64
}

/// What each sample must keep: the floors of features, the most specks and ink.
struct Bounds {
    features: f64,
    groups: [f64; 5],
    specks: usize,
    ink: f64,
}

impl Bounds {
    fn of(t: &Today, points: [usize; 5]) -> Bounds {
        let mut groups = t.groups;
        for (floor, n) in groups.iter_mut().zip(points) {
            *floor -= FEATURES_MARGIN.max(1.0 / n as f64) + 1e-9;
        }
        Bounds {
            features: t.features - FEATURES_MARGIN,
            groups,
            specks: if t.photo == "freckles.jpg" {
                t.specks + FRECKLES_SPECKS_MARGIN
            } else {
                MAX_SPECKS
            },
            ink: t.ink + INK_MARGIN,
        }
    }
}

fn measure(render: &Path, lm: &Landmarks) -> Measures {
    let ink = Ink::read(render);
    assert_eq!(
        (ink.width, ink.height),
        (lm.width as usize, lm.height as usize),
        "{}: the rendering must have the photo's size",
        render.display()
    );
    // The stored points are a subset of the 468 landmarks.
    let xs = GROUPS.iter().flat_map(|g| lm.group(g)).map(|p| p[0]);
    let span = xs.clone().fold(f64::MIN, f64::max) - xs.fold(f64::MAX, f64::min);
    assert!(span <= lm.face_width + 0.01, "landmark file inconsistent");

    let r = 0.015 * lm.face_width;
    Measures {
        groups: GROUPS.map(|g| coverage(&ink, lm.group(g), r)),
        points: GROUPS.map(|g| lm.group(g).len()),
        specks: specks(&ink, &lm.oval, lm.face_width),
        ink: ink_fraction(&ink, lm.bbox),
    }
}

/// Renders every sample once (in parallel) and measures it; prints the table.
fn results() -> &'static BTreeMap<&'static str, Measures> {
    static RESULTS: OnceLock<BTreeMap<&'static str, Measures>> = OnceLock::new();
    RESULTS.get_or_init(|| {
        let dir = common::scratch("quality");
        let all: BTreeMap<&'static str, Measures> = std::thread::scope(|s| {
            let jobs: Vec<_> = TODAY
                .iter()
                .map(|t| {
                    let dir = &dir;
                    s.spawn(move || {
                        let out: PathBuf = dir.join(t.photo).with_extension("png");
                        let photo = common::sample(t.photo);
                        common::ok(&[
                            "portrait".as_ref(),
                            photo.as_os_str(),
                            "-o".as_ref(),
                            out.as_os_str(),
                        ]);
                        (t.photo, measure(&out, &Landmarks::load(t.photo)))
                    })
                })
                .collect();
            jobs.into_iter().map(|j| j.join().unwrap()).collect()
        });
        // Straight to stderr, past the test harness's capture, so the table
        // is in the log of a passing run too.
        let mut log = std::io::stderr().lock();
        let _ = writeln!(
            log,
            "quality of the line-drawing style (renders in {}); bounds: features and groups >=, specks and ink <=",
            dir.display()
        );
        let _ = writeln!(
            log,
            "{:<17} {:>8} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6}",
            "sample", "features", "eyes", "brows", "lips", "nose", "jaw", "specks", "ink"
        );
        for t in &TODAY {
            let m = &all[t.photo];
            let b = Bounds::of(t, m.points);
            let row = |f: f64, g: [f64; 5], s: usize, i: f64| {
                let [ge, gb, gl, gn, gj] = g;
                format!("{f:>8.3} {ge:>6.3} {gb:>6.3} {gl:>6.3} {gn:>6.3} {gj:>6.3} {s:>6} {i:>6.3}")
            };
            let _ = writeln!(
                log,
                "{:<17} {}",
                t.photo,
                row(m.features(), m.groups, m.specks, m.ink)
            );
            let _ = writeln!(
                log,
                "{:<17} {}",
                "  bound",
                row(b.features, b.groups, b.specks, b.ink)
            );
        }
        all
    })
}

/// The measures and bounds of every sample.
fn checked() -> impl Iterator<Item = (&'static str, &'static Measures, Bounds)> {
    TODAY.iter().map(|t| {
        let m = &results()[t.photo];
        (t.photo, m, Bounds::of(t, m.points))
    })
}

#[test]
fn drawings_show_the_facial_features() {
    let mut fails = Vec::new();
    for (photo, m, b) in checked() {
        if m.features() < b.features {
            fails.push(format!(
                "{photo}: features {:.3} < {:.3}",
                m.features(),
                b.features
            ));
        }
        for (i, g) in GROUPS.iter().enumerate() {
            if m.groups[i] < b.groups[i] {
                fails.push(format!(
                    "{photo}: {g} {:.3} < {:.3}",
                    m.groups[i], b.groups[i]
                ));
            }
        }
    }
    assert!(fails.is_empty(), "features lost:\n{}", fails.join("\n"));
}

#[test]
fn skin_inside_the_face_oval_has_few_specks() {
    let mut fails = Vec::new();
    for (photo, m, b) in checked() {
        if m.specks > b.specks {
            fails.push(format!("{photo}: {} specks > {}", m.specks, b.specks));
        }
    }
    assert!(
        fails.is_empty(),
        "clutter on the skin:\n{}",
        fails.join("\n")
    );
}

#[test]
fn face_box_is_not_overinked() {
    let mut fails = Vec::new();
    for (photo, m, b) in checked() {
        if m.ink > b.ink {
            fails.push(format!("{photo}: ink {:.3} > {:.3}", m.ink, b.ink));
        }
    }
    assert!(fails.is_empty(), "too much ink:\n{}", fails.join("\n"));
}

/// A photo twice as large draws the same portrait twice as large: the pen
/// grows with the face, so the face box holds as much ink and the features
/// are drawn as well (a fixed pen drew a large photo in hairlines, with a
/// little over half the ink, and kept its skin's specks as lines).
#[test]
fn a_larger_photo_draws_the_same_portrait_larger() {
    let dir = common::scratch("quality-2x");
    for photo in ["woman_sad.png", "woman_smile.png"] {
        let small = &results()[photo];
        let rgb = image::open(common::sample(photo)).unwrap().to_rgb8();
        let (w, h) = rgb.dimensions();
        let big =
            image::imageops::resize(&rgb, 2 * w, 2 * h, image::imageops::FilterType::CatmullRom);
        let input = dir.join(photo);
        big.save(&input).unwrap();
        let out = dir.join(format!("{photo}.2x.png"));
        common::ok(&[
            "portrait".as_ref(),
            input.as_os_str(),
            "-o".as_ref(),
            out.as_os_str(),
        ]);
        let m = measure(&out, &Landmarks::load(photo).scaled(2.0));
        let ratio = m.ink / small.ink;
        assert!(
            (0.8..=1.25).contains(&ratio),
            "{photo}: face-box ink {:.3} at twice the size, {:.3} at its own",
            m.ink,
            small.ink
        );
        assert!(
            m.features() >= small.features() - FEATURES_MARGIN,
            "{photo}: features {:.3} at twice the size, {:.3} at its own",
            m.features(),
            small.features()
        );
        assert!(m.specks <= MAX_SPECKS, "{photo}: {} specks", m.specks);
    }
}
