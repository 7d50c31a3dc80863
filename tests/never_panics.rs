//! Bounded stand-ins for the fuzzers in `fuzz/`: random small inputs through
//! the decode-free pipeline (analysis, drawing in every style and in random
//! styles, SVG, and in random styles the raster too) and through the bitmap
//! algorithms. They assert little more than "does not panic"; the fuzz
//! targets' own checks come along by running their bodies (`fuzz/src/lib.rs`, included below). Inputs that
//! once crashed a fuzzer are kept in `tests/data/fuzz/<target>-<n>.bin` and
//! replayed by [`fuzz_crash_inputs_do_not_panic`].

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use image::GrayImage;
use proptest::prelude::*;

use linemorph::face::{layout_from_face, Layout, Rect};
use linemorph::style::{
    builtin, builtin_names, parse_style, BaseMode, Cap, Color, Dots, Join, Style,
};
use linemorph::Portrait;

#[allow(dead_code)]
#[path = "../fuzz/src/lib.rs"]
mod fuzz_bodies;

// ---------------------------------------------------------------------------
// The portrait pipeline
// ---------------------------------------------------------------------------

/// A `n × n` photo: random pixels, all black, all white, or random 8×8
/// blocks (large flat regions with edges between them, closer to a photo).
fn photo() -> impl Strategy<Value = GrayImage> {
    (8u32..=64).prop_flat_map(|n| {
        let len = (n * n) as usize;
        prop_oneof![
            proptest::collection::vec(any::<u8>(), len)
                .prop_map(move |px| GrayImage::from_raw(n, n, px).unwrap()),
            Just(GrayImage::from_pixel(n, n, image::Luma([0]))),
            Just(GrayImage::from_pixel(n, n, image::Luma([255]))),
            proptest::collection::vec(any::<u8>(), 64).prop_map(move |blocks| {
                GrayImage::from_fn(n, n, |x, y| {
                    let (bx, by) = ((x * 8 / n) as usize, (y * 8 / n) as usize);
                    image::Luma([blocks[by * 8 + bx]])
                })
            }),
        ]
    })
}

fn color() -> impl Strategy<Value = Color> {
    any::<[u8; 3]>().prop_map(|[r, g, b]| Color::new(r, g, b))
}

/// A style with every field set to a random value inside its documented
/// range, starting from pen-and-ink.
fn style() -> impl Strategy<Value = Style> {
    let base = (
        prop_oneof![
            Just(BaseMode::Fill),
            Just(BaseMode::Outline),
            Just(BaseMode::Hatch),
            Just(BaseMode::None),
        ],
        color(),
        0.0f32..=1.0,
        0.0f32..=50.0,
        -180.0f32..=180.0,
        0.5f32..=100.0,
        0.05f32..=20.0,
        any::<bool>(),
        prop_oneof![0u32..=64, 0u32..=1_000_000],
    );
    let detail = (
        0.05f32..=50.0,
        0.0f32..=1.0,
        color(),
        0.0f32..=0.5,
        prop_oneof![Just(Cap::Butt), Just(Cap::Round), Just(Cap::Square)],
        prop_oneof![Just(Join::Miter), Just(Join::Round), Just(Join::Bevel)],
        proptest::array::uniform5(proptest::option::of(prop_oneof![
            0.0f32..=20.0,
            0.0f32..=10_000.0
        ])),
        prop_oneof![Just(Dots::Freckles), Just(Dots::All), Just(Dots::None)],
        0.0f32..=20.0,
        0.0f32..=5.0,
        any::<u64>(),
    );
    let fit = (0.05f32..=10.0, 1.0f32..=179.0);
    let lines = (
        any::<bool>(),
        0.0f32..=1.0,
        0.1f32..=20.0,
        0.1f32..=20.0,
        0.0f32..=0.5,
        prop_oneof![0.0f32..=20.0, 0.0f32..=10_000.0],
        (0.3f32..=10.0, 0.5f32..=20.0, 0.5f32..=1.0),
        (0.01f32..=1.0, 0.01f32..=1.0, 1u32..=4),
    );
    (color(), base, detail, fit, lines).prop_map(|(paper, b, d, f, l)| {
        let mut s = builtin("pen-and-ink").expect("built-in style");
        s.paper.color = paper;
        s.base.mode = b.0;
        s.base.color = b.1;
        s.base.opacity = b.2;
        s.base.outline_width = b.3;
        s.base.hatch_angle = b.4;
        s.base.hatch_spacing = b.5;
        s.base.hatch_width = b.6;
        s.base.cross_hatch = b.7;
        s.base.min_area = b.8;
        s.detail.width = d.0;
        s.detail.intensity = d.1;
        s.detail.color = d.2;
        s.detail.taper = d.3;
        s.detail.cap = d.4;
        s.detail.join = d.5;
        s.detail.min_length.per_window = d.6;
        s.detail.dots = d.7;
        s.detail.dot_radius = d.8;
        s.detail.jitter = d.9;
        s.detail.seed = d.10;
        s.fit.tolerance = f.0;
        s.fit.corner_angle = f.1;
        s.lines.draw = l.0;
        s.lines.intensity = l.1;
        s.lines.width_min = l.2;
        s.lines.width_max = l.3;
        s.lines.taper = l.4;
        s.lines.min_length = l.5;
        (s.lines.sigma_c, s.lines.sigma_m, s.lines.rho) = l.6;
        (s.lines.tau, s.lines.tau_low, s.lines.passes) = l.7;
        s
    })
}

/// A number as TOML: ordinary, huge, negative, zero, or a special value.
fn toml_number() -> impl Strategy<Value = String> {
    prop_oneof![
        (-1e3f64..1e3).prop_map(|x| format!("{x:?}")),
        any::<f64>().prop_map(|x| format!("{x:e}").replace("NaN", "nan")),
        any::<i64>().prop_map(|x| x.to_string()),
        Just("0".to_owned()),
        Just("-0.0".to_owned()),
        Just("nan".to_owned()),
        Just("inf".to_owned()),
        Just("-inf".to_owned()),
        Just("1e39".to_owned()),
        Just("18446744073709551616".to_owned()),
    ]
}

/// Style file text setting random keys to random numbers (mostly out of
/// range), plus some words and colours, under an optional `extends`.
fn style_text() -> impl Strategy<Value = String> {
    const NUMERIC: [(&str, &str); 17] = [
        ("base", "opacity"),
        ("base", "outline_width"),
        ("base", "hatch_angle"),
        ("base", "hatch_spacing"),
        ("base", "hatch_width"),
        ("base", "min_area"),
        ("detail", "width"),
        ("detail", "intensity"),
        ("detail", "taper"),
        ("detail", "min_length"),
        ("detail", "dot_radius"),
        ("detail", "jitter"),
        ("detail", "seed"),
        ("fit", "tolerance"),
        ("fit", "corner_angle"),
        ("detail", "cap"),
        ("base", "mode"),
    ];
    let entry = (0..NUMERIC.len(), toml_number());
    (
        proptest::option::of(prop_oneof![
            Just("line-drawing"),
            Just("pen-and-ink"),
            Just("two-tone"),
            Just("nonexistent"),
        ]),
        proptest::collection::vec(entry, 0..8),
        proptest::option::of("#[0-9a-fA-F]{0,7}"),
    )
        .prop_map(|(extends, entries, colour)| {
            let mut text = String::new();
            if let Some(parent) = extends {
                text.push_str(&format!("extends = \"{parent}\"\n"));
            }
            for table in ["paper", "base", "detail", "fit"] {
                text.push_str(&format!("[{table}]\n"));
                if table == "paper" {
                    if let Some(c) = &colour {
                        text.push_str(&format!("color = \"{c}\"\n"));
                    }
                }
                let mut seen = Vec::new();
                for (i, value) in &entries {
                    let (t, key) = NUMERIC[*i];
                    if t == table && !seen.contains(&key) {
                        seen.push(key);
                        text.push_str(&format!("{key} = {value}\n"));
                    }
                }
            }
            text
        })
}

/// The layout `fuzz_bodies::portrait_svg` draws with: a face box of half
/// the photo, centred.
fn centred_layout(w: u32, h: u32) -> Layout {
    let face = Rect {
        x: w / 4,
        y: h / 4,
        w: (w / 2).max(1),
        h: (h / 2).max(1),
    };
    layout_from_face(face, w, h)
}

/// The pipeline on `luma` with a centred face box, in `style`; the SVG.
fn portrait_svg(luma: &GrayImage, style: &Style) -> String {
    fuzz_bodies::portrait_svg(luma, style)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn portrait_in_every_builtin_style(luma in photo()) {
        for name in builtin_names() {
            portrait_svg(&luma, &builtin(name).expect("built-in style"));
        }
    }

    #[test]
    fn portrait_in_random_styles(luma in photo(), style in style()) {
        portrait_svg(&luma, &style);
        let size = luma.dimensions();
        let layout = centred_layout(size.0, size.1);
        // Its colour, any redness at all: R the luma, G scrambled from it.
        let rgb = image::RgbImage::from_fn(size.0, size.1, |x, y| {
            let l = luma.get_pixel(x, y).0[0];
            image::Rgb([l, l.rotate_left(3), l])
        });
        let raster = Portrait::with_layout(luma, layout)
            .expect("a centred layout fits the photo")
            .with_colour(&rgb)
            .raster(&style)
            .expect("a photo of at most 64×64 has a canvas");
        prop_assert_eq!(raster.dimensions(), size);
    }

    #[test]
    fn out_of_range_style_text(text in style_text(), luma in photo()) {
        // Whatever gets through validation must draw.
        if let Ok(style) = parse_style(&text, &mut |_| None) {
            portrait_svg(&luma, &style);
        }
        fuzz_bodies::style(text.as_bytes());
    }
}

// ---------------------------------------------------------------------------
// The bitmap algorithms
// ---------------------------------------------------------------------------

/// Input for the `bitmap` fuzz body: a header (width, height, outline
/// `min_area`, shift, fit tolerance, corner angle) and the pixels, one bit
/// each. Sides 0..=48; ink density from sparse to full.
fn bitmap_input() -> impl Strategy<Value = Vec<u8>> {
    // The tolerance byte (hdr[2]) stays above 0: tolerance 0 once made
    // `fit` hang (bitmap-1), which is replayed below in a child process
    // with a deadline; a hang here would stall the suite instead.
    let header =
        (any::<u8>(), any::<u8>(), 1u8..=255, any::<u8>()).prop_map(|(a, b, c, d)| [a, b, c, d]);
    (0u8..=48, 0u8..=48, header, 0u32..=8).prop_flat_map(|(w, h, hdr, density)| {
        let bits = w as usize * h as usize;
        proptest::collection::vec(proptest::bool::weighted(density as f64 / 8.0), bits).prop_map(
            move |px| {
                let mut bytes = vec![w, h, hdr[0], hdr[1], hdr[2], hdr[3]];
                bytes.resize(6 + bits.div_ceil(8), 0);
                for (i, ink) in px.into_iter().enumerate() {
                    bytes[6 + i / 8] |= u8::from(ink) << (i % 8);
                }
                bytes
            },
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Thinning, tracking, outlines, the feature transform in every metric,
    /// fitting the tracked chains and the morph with a shifted copy.
    #[test]
    fn bitmap_pieces(input in bitmap_input()) {
        fuzz_bodies::bitmap(&input);
    }

    /// Regions text with random numbers for a random photo size.
    #[test]
    fn regions_text(
        w in 0u16..=600,
        h in 0u16..=600,
        nums in proptest::array::uniform26(prop_oneof![0u32..=600, any::<u32>()]),
        same_size in any::<bool>(),
    ) {
        let (fw, fh) = if same_size { (u32::from(w), u32::from(h)) } else { (nums[24], nums[25]) };
        let names = ["LE", "RE", "LC", "RC", "FH"];
        let windows: Vec<String> = names
            .iter()
            .enumerate()
            .map(|(i, n)| {
                let r = &nums[4 + 4 * i..8 + 4 * i];
                format!(r#"{{"name":"{n}","x":{},"y":{},"w":{},"h":{}}}"#, r[0], r[1], r[2], r[3])
            })
            .collect();
        let text = format!(
            r#"{{"width":{fw},"height":{fh},"face":{{"x":{},"y":{},"w":{},"h":{}}},"windows":[{}]}}"#,
            nums[0], nums[1], nums[2], nums[3], windows.join(",")
        );
        let mut data = [w.to_le_bytes(), h.to_le_bytes()].concat();
        data.extend_from_slice(text.as_bytes());
        fuzz_bodies::regions(&data);
    }
}

// ---------------------------------------------------------------------------
// SVG line art
// ---------------------------------------------------------------------------

/// A number as SVG might carry it, ordinary or hostile.
fn svg_number() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => (-20.0f32..120.0).prop_map(|v| format!("{v:.1}")),
        1 => prop::sample::select(vec![
            "0", "-0", "1e38", "-1e38", "1e-40", "NaN", "inf", "", "1e", ".", "5%", "3em",
        ])
        .prop_map(str::to_string),
    ]
}

/// One random element: a shape, a path of random commands, or a group
/// (with a random transform) around more elements.
fn svg_element() -> impl Strategy<Value = String> {
    let shape = prop_oneof![
        (svg_number(), svg_number(), svg_number(), svg_number()).prop_map(|(x, y, w, h)| format!(
            r#"<rect x="{x}" y="{y}" width="{w}" height="{h}"/>"#
        )),
        (svg_number(), svg_number(), svg_number(), svg_number()).prop_map(|(x, y, r, sw)| format!(
            r#"<circle cx="{x}" cy="{y}" r="{r}" fill="none" stroke="black" stroke-width="{sw}"/>"#
        )),
        proptest::collection::vec(
            (
                prop::sample::select(vec!["M", "L", "C", "Q", "A", "Z", "h", "v", "s"]),
                svg_number()
            ),
            0..24
        )
        .prop_map(|cmds| {
            let d: String = cmds.iter().map(|(c, n)| format!("{c}{n} {n} ")).collect();
            format!(
                r#"<path d="{d}" stroke="black" stroke-dasharray="2 {}"/>"#,
                d.len() % 5
            )
        }),
    ];
    shape.prop_recursive(4, 32, 6, |inner| {
        let kids = move || proptest::collection::vec(inner.clone(), 0..6);
        prop_oneof![
            (kids(), svg_number(), svg_number()).prop_map(|(kids, a, b)| {
                format!(
                    r#"<g transform="rotate({a}) scale({b})" opacity="0.7">{}</g>"#,
                    kids.concat()
                )
            }),
            // Paint servers and masks draw their content into canvases of
            // their own, sized by their attributes.
            (kids(), svg_number(), svg_number(), svg_number()).prop_map(|(kids, w, h, s)| {
                format!(
                    r#"<pattern id="p" width="{w}" height="{h}" patternUnits="userSpaceOnUse" patternTransform="scale({s})">{}</pattern><rect width="100" height="100" fill="url(#p)"/>"#,
                    kids.concat()
                )
            }),
            (kids(), svg_number()).prop_map(|(kids, w)| {
                let k = kids.concat();
                format!(
                    r#"<mask id="m" width="{w}" height="{w}">{k}</mask><clipPath id="c">{k}</clipPath><rect width="90" height="90" mask="url(#m)" clip-path="url(#c)"/>"#
                )
            }),
            (kids(), svg_number(), svg_number()).prop_map(|(kids, w, sw)| {
                format!(
                    r#"<marker id="k" markerWidth="{w}" markerHeight="{w}">{}</marker><path d="M5 5L50 50L90 10" stroke="black" stroke-width="{sw}" marker-start="url(#k)" marker-mid="url(#k)"/>"#,
                    kids.concat()
                )
            }),
        ]
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    /// Random drawings through `art::render_svg`, the line-art scene and
    /// every built-in style (the `svg` fuzz body).
    #[test]
    fn svg_line_art(
        w in 24u32..120,
        h in 24u32..120,
        kids in proptest::collection::vec(svg_element(), 0..8),
    ) {
        let doc = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 100 100">{}</svg>"#,
            kids.concat()
        );
        fuzz_bodies::svg(doc.as_bytes());
    }
}

// ---------------------------------------------------------------------------
// Fuzz seeds and crash inputs
// ---------------------------------------------------------------------------

/// Runs the fuzz body named by a file's prefix (`style-3.bin` → `style`).
fn run_fuzz_body(path: &Path) {
    let data = std::fs::read(path).unwrap();
    let name = path.file_name().unwrap().to_string_lossy();
    let target = name.split(['-', '.']).next().unwrap_or_default();
    match target {
        "style" => fuzz_bodies::style(&data),
        "regions" => fuzz_bodies::regions(&data),
        "photo" => fuzz_bodies::photo(&data),
        "bitmap" => fuzz_bodies::bitmap(&data),
        "svg" => fuzz_bodies::svg(&data),
        _ => panic!("{}: no fuzz target named {target:?}", path.display()),
    }
}

/// The environment variable that makes [`replay_one_fuzz_input`] run.
const REPLAY_VAR: &str = "LINEMORPH_REPLAY_FUZZ_INPUT";

/// How long one replayed input may take before it counts as a hang.
const REPLAY_DEADLINE: Duration = Duration::from_secs(10);

/// Helper for [`replay`]: runs the file named by [`REPLAY_VAR`] in this
/// process. Ignored, so a plain `cargo test` never runs it by itself.
#[test]
#[ignore = "run by replay() in a child process"]
fn replay_one_fuzz_input() {
    if let Some(path) = std::env::var_os(REPLAY_VAR) {
        run_fuzz_body(Path::new(&path));
    }
}

/// Runs one saved fuzz input in a child process (this test binary, running
/// only [`replay_one_fuzz_input`]), so that an input that hangs or eats
/// memory — as libFuzzer's timeouts and out-of-memory reports do — fails
/// the test after [`REPLAY_DEADLINE`] instead of hanging the suite or the
/// machine. The child's address space is capped at 4 GiB where `sh` can
/// set it. `Err` says what went wrong.
fn replay(path: &Path) -> Result<(), String> {
    let exe = std::env::current_exe().unwrap();
    let test_args = [
        "replay_one_fuzz_input",
        "--exact",
        "--ignored",
        "--nocapture",
        "--test-threads=1",
    ];
    let mut cmd = if Path::new("/bin/sh").exists() {
        let mut c = Command::new("/bin/sh");
        c.arg("-c")
            .arg(r#"ulimit -v 4194304 2>/dev/null; exec "$0" "$@""#)
            .arg(&exe);
        c
    } else {
        Command::new(&exe)
    };
    let mut child = cmd
        .args(test_args)
        .env(REPLAY_VAR, path)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Drain stderr on a thread, so a chatty child cannot block on a full pipe.
    let mut stderr = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut text = String::new();
        let _ = stderr.read_to_string(&mut text);
        text
    });
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break Some(status);
        }
        if started.elapsed() > REPLAY_DEADLINE {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let text = reader.join().unwrap_or_default();
    let tail: String = {
        let lines: Vec<&str> = text.lines().collect();
        lines[lines.len().saturating_sub(15)..].join("\n")
    };
    match status {
        Some(s) if s.success() => Ok(()),
        Some(s) => Err(format!("{}: failed ({s}):\n{tail}", path.display())),
        None => Err(format!(
            "{}: did not finish within {REPLAY_DEADLINE:?} (hang or runaway memory)\n{tail}",
            path.display()
        )),
    }
}

fn fuzz_data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/fuzz")
        .join(name)
}

/// Inputs with a test of their own below, left out of the sweep.
const NAMED: [&str; 1] = ["bitmap-1.bin"];

/// Found by the `bitmap` fuzz target (minimised by `cargo fuzz tmin`): a
/// 9×7 bitmap whose first 15 pixels are ink, fit tolerance byte 0.
/// `lines::fit::fit` never returned at `tolerance: 0.0` — which `FitParams`
/// documents as valid — on a right-angle chain such as `(0,0) (1,0)
/// (1,1)`: its split stack grew until memory ran out. See `fuzz/README.md`.
#[test]
fn fuzz_bitmap_1_fit_at_zero_tolerance_returns() {
    if let Err(e) = replay(&fuzz_data("bitmap-1.bin")) {
        panic!("{e}");
    }
}

/// Every other input a fuzzer once crashed on, through the same code.
#[test]
fn fuzz_crash_inputs_do_not_panic() {
    let dir = fuzz_data("");
    let entries = std::fs::read_dir(&dir).unwrap_or_else(|e| {
        panic!(
            "cannot read the saved fuzz inputs in {}: {e}",
            dir.display()
        )
    });
    let mut paths: Vec<PathBuf> = entries
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy();
            name.ends_with(".bin") && !NAMED.contains(&name.as_ref())
        })
        .collect();
    paths.sort();
    // An empty sweep would pass whatever the code does.
    assert!(
        !paths.is_empty(),
        "no saved fuzz inputs besides {NAMED:?} in {}",
        dir.display()
    );
    let failures: Vec<String> = paths.iter().filter_map(|p| replay(p).err()).collect();
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

/// The seed corpora of the fuzz targets, through the same code.
#[test]
fn fuzz_seeds_do_not_panic() {
    let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus");
    let mut n = 0;
    for target in ["style", "regions", "photo", "bitmap", "svg"] {
        let folder = corpus.join(target);
        let entries = std::fs::read_dir(&folder).unwrap_or_else(|e| {
            panic!(
                "cannot read the {target} fuzz seeds in {}: {e}",
                folder.display()
            )
        });
        let before = n;
        for entry in entries {
            let path = entry.unwrap().path();
            if !path
                .file_name()
                .is_some_and(|f| f.to_string_lossy().starts_with("seed-"))
            {
                continue;
            }
            let data = std::fs::read(&path).unwrap();
            match target {
                "style" => fuzz_bodies::style(&data),
                "regions" => fuzz_bodies::regions(&data),
                "photo" => fuzz_bodies::photo(&data),
                "svg" => fuzz_bodies::svg(&data),
                _ => fuzz_bodies::bitmap(&data),
            }
            n += 1;
        }
        assert!(n > before, "no seed-* files in {}", folder.display());
    }
}
