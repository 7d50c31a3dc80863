//! Compares our outline tracing of the two-tone bitmap with potrace's.
//!
//! For every photo in `samples/`, the whole-image Otsu bitmap is traced two
//! ways:
//!
//! * **ours**: `build_scene` (outline tracing and Bézier fitting of the ink
//!   regions) with the built-in `two-tone` style, then `style_scene` and
//!   `to_svg`; rendered at 1× with `render_drawing`;
//! * **potrace**: the bitmap written as a PBM and traced by the `potrace`
//!   binary (`-s`, turdsize `min_area - 1`, 1 pt per pixel); its SVG
//!   rendered at 1× with resvg on white paper.
//!
//! Measured per tracer: *agreement*, the fraction of pixels where the
//! rendering is dark (luma < 128) exactly where the bitmap has ink, against
//! the raw bitmap and against `remove_small_regions(bitmap, min_area)`;
//! *segments*, the path segments in the SVG path data (curves + lines,
//! implicit repetitions counted; for ours only the `base` layer); the SVG
//! size in bytes; and the wall time of the tracing (ours: `build_scene` +
//! `style_scene` + `to_svg` in process; potrace: the whole process, PBM
//! parsing and SVG writing included), the best of a few runs.
//!
//! Needs `potrace` on the `PATH`. Run from the crate root with
//!
//! ```text
//! cargo run --release --example trace_compare
//! ```
//!
//! `-- --min-area N` overrides the style's `min_area` (for both tracers and
//! the cleaned reference); any other arguments are passed on to potrace
//! after ours (e.g. `-- -z black` for 8-connected ink like our tracer, or
//! `-- -a 0` for polygons). Prints
//! a markdown table; the PBMs and both SVGs are left in a temporary
//! directory, printed at the end, for inspection.

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use linemorph::lines::fit::FitParams;
use linemorph::lines::outline::remove_small_regions;
use linemorph::lines::FlRec;
use linemorph::photo::{decode, DecodeLimits};
use linemorph::raster::luma::luma;
use linemorph::raster::otsu::{histogram, otsu_threshold, two_tone};
use linemorph::raster::Bitmap;
use linemorph::render::paint::render_drawing;
use linemorph::render::styling::style_scene;
use linemorph::render::svg::to_svg;
use linemorph::render::View;
use linemorph::scene::build_scene;
use linemorph::style::builtin;

const SAMPLES: [&str; 6] = [
    "astronaut.png",
    "freckles.jpg",
    "grace_hopper.jpg",
    "woman_crying.png",
    "woman_sad.png",
    "woman_smile.png",
];

/// Timed runs per tracer and photo; the fastest is reported.
const RUNS: usize = 5;

/// What one tracer produced for one photo.
struct Measure {
    agree_raw: f64,
    agree_clean: f64,
    curves: usize,
    lines: usize,
    bytes: usize,
    time: Duration,
}

fn main() {
    let style = builtin("two-tone").expect("the built-in two-tone style");
    let mut min_area = style.base.min_area as usize;
    let mut potrace_extra = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        if arg == "--min-area" {
            let n = args.next().expect("--min-area needs a value");
            min_area = n.parse().expect("--min-area needs a whole number");
        } else {
            potrace_extra.push(arg);
        }
    }
    let params = FitParams {
        tolerance: style.fit.tolerance,
        corner_angle: style.fit.corner_angle,
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::temp_dir().join(format!("linemorph-trace-compare-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("creating the scratch directory");

    let mut potrace_args: Vec<String> = vec![
        "-s".into(),
        "-t".into(),
        min_area.saturating_sub(1).to_string(),
        "-r".into(),
        "72".into(),
    ];
    potrace_args.extend(potrace_extra);

    println!(
        "two-tone style, min_area {min_area}, fit tolerance {} px, corner angle {}°; \
         potrace {}\n",
        params.tolerance,
        params.corner_angle,
        potrace_args.join(" ")
    );
    println!(
        "| photo | size | tracer | agree (raw) | agree (cleaned) | segments (C + L) | SVG bytes | time ms |"
    );
    println!("|---|---|---|---:|---:|---:|---:|---:|");

    let mut totals = [(0usize, 0usize, Duration::ZERO); 2];
    for name in SAMPLES {
        let bytes = std::fs::read(root.join("samples").join(name)).expect("reading a sample photo");
        let rgb = decode(&bytes, DecodeLimits::default()).expect("decoding a sample photo");
        let y = luma(&rgb);
        let bitmap = two_tone(&y, otsu_threshold(&histogram(&y, None)));
        let (w, h) = (bitmap.width() as u32, bitmap.height() as u32);
        let cleaned = remove_small_regions(&bitmap, min_area);
        let stem = name.split('.').next().unwrap_or(name);

        // Ours.
        let empty = FlRec {
            width: w,
            height: h,
            scale: 2.0,
            windows: vec![],
            lines: vec![],
            dots: vec![],
        };
        let mut best = Duration::MAX;
        let mut ours = None;
        for _ in 0..RUNS {
            let t = Instant::now();
            let scene = build_scene(&bitmap, &empty, min_area, &params, false);
            let drawing = style_scene(&scene, &style);
            let svg = to_svg(&drawing, View::whole(w, h));
            best = best.min(t.elapsed());
            ours = Some((drawing, svg));
        }
        let (drawing, svg) = ours.expect("at least one run");
        std::fs::write(dir.join(format!("{stem}-ours.svg")), &svg).expect("writing our SVG");
        let pixmap = render_drawing(&drawing, View::whole(w, h)).expect("rendering our drawing");
        let (curves, lines) = base_layer_segments(&svg);
        let expected: usize = drawing
            .layers
            .iter()
            .filter(|l| l.id == "base")
            .flat_map(|l| &l.items)
            .flat_map(|i| &i.paths)
            .map(|p| p.segs.len())
            .sum();
        assert_eq!(curves + lines, expected, "{name}: segment count of our SVG");
        let ours = Measure {
            agree_raw: agreement(pixmap.data(), &bitmap),
            agree_clean: agreement(pixmap.data(), &cleaned),
            curves,
            lines,
            bytes: svg.len(),
            time: best,
        };

        // Potrace.
        let pbm = dir.join(format!("{stem}.pbm"));
        std::fs::write(&pbm, to_pbm(&bitmap)).expect("writing the PBM");
        let out = dir.join(format!("{stem}-potrace.svg"));
        let mut best = Duration::MAX;
        for _ in 0..RUNS {
            best = best.min(run_potrace(&potrace_args, &pbm, &out));
        }
        let svg = std::fs::read_to_string(&out).expect("reading potrace's SVG");
        let pixmap = render_svg(&svg, w, h);
        let (curves, lines) = svg_segments(&svg);
        let theirs = Measure {
            agree_raw: agreement(pixmap.data(), &bitmap),
            agree_clean: agreement(pixmap.data(), &cleaned),
            curves,
            lines,
            bytes: svg.len(),
            time: best,
        };

        for (i, (tracer, m)) in [("ours", &ours), ("potrace", &theirs)]
            .into_iter()
            .enumerate()
        {
            let photo = if i == 0 {
                name.to_string()
            } else {
                String::new()
            };
            let size = if i == 0 {
                format!("{w}×{h}")
            } else {
                String::new()
            };
            println!(
                "| {photo} | {size} | {tracer} | {:.4} | {:.4} | {} ({} + {}) | {} | {:.1} |",
                m.agree_raw,
                m.agree_clean,
                m.curves + m.lines,
                m.curves,
                m.lines,
                m.bytes,
                m.time.as_secs_f64() * 1e3
            );
            totals[i].0 += m.curves + m.lines;
            totals[i].1 += m.bytes;
            totals[i].2 += m.time;
        }
    }
    for (i, tracer) in ["ours", "potrace"].into_iter().enumerate() {
        let (segs, bytes, time) = totals[i];
        println!(
            "| **total** | | {tracer} | | | {segs} | {bytes} | {:.1} |",
            time.as_secs_f64() * 1e3
        );
    }
    println!("\nPBMs and SVGs: {}", dir.display());
}

/// Fraction of pixels where the RGBA rendering is dark (Rec. 601 luma
/// below 128) exactly where `bitmap` has ink.
fn agreement(rgba: &[u8], bitmap: &Bitmap) -> f64 {
    let agree = rgba
        .chunks_exact(4)
        .zip(bitmap.as_slice())
        .filter(|(p, &ink)| {
            let y = 0.299 * p[0] as f32 + 0.587 * p[1] as f32 + 0.114 * p[2] as f32;
            (y < 128.0) == ink
        })
        .count();
    agree as f64 / bitmap.as_slice().len() as f64
}

/// The bitmap as a binary PBM (P4): 1 is black, which potrace traces, so
/// ink is 1.
fn to_pbm(bitmap: &Bitmap) -> Vec<u8> {
    let (w, h) = (bitmap.width(), bitmap.height());
    let mut out = format!("P4\n{w} {h}\n").into_bytes();
    for row in bitmap.as_slice().chunks_exact(w.max(1)).take(h) {
        for byte in row.chunks(8) {
            let mut b = 0u8;
            for (k, &ink) in byte.iter().enumerate() {
                if ink {
                    b |= 0x80 >> k;
                }
            }
            out.push(b);
        }
    }
    out
}

/// Runs potrace on `pbm` writing `out`; returns the process's wall time.
fn run_potrace(args: &[String], pbm: &Path, out: &Path) -> Duration {
    let t = Instant::now();
    let result = Command::new("potrace")
        .args(args)
        .arg("-o")
        .arg(out)
        .arg(pbm)
        .output()
        .expect("running potrace (is it installed and on the PATH?)");
    let elapsed = t.elapsed();
    assert!(
        result.status.success(),
        "potrace failed: {}",
        String::from_utf8_lossy(&result.stderr)
    );
    elapsed
}

/// Renders an SVG document at 1 px per user unit on white paper. Potrace
/// gives its size in pt; with usvg at 72 dpi one pt is one pixel, and the
/// document must then be exactly `w × h`.
fn render_svg(text: &str, w: u32, h: u32) -> resvg::tiny_skia::Pixmap {
    let opt = usvg::Options {
        dpi: 72.0,
        ..usvg::Options::default()
    };
    let tree = usvg::Tree::from_str(text, &opt).expect("parsing potrace's SVG");
    let size = tree.size();
    assert!(
        (size.width() - w as f32).abs() < 1e-3 && (size.height() - h as f32).abs() < 1e-3,
        "potrace's SVG is {}×{}, the bitmap {w}×{h}",
        size.width(),
        size.height()
    );
    let mut pixmap = resvg::tiny_skia::Pixmap::new(w, h).expect("a non-empty image");
    pixmap.fill(resvg::tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::identity(),
        &mut pixmap.as_mut(),
    );
    pixmap
}

/// Segments (curves, lines) of the paths in our SVG's `base` group.
fn base_layer_segments(svg: &str) -> (usize, usize) {
    let Some(start) = svg.find("<g id=\"base\"") else {
        return (0, 0);
    };
    let group = &svg[start..];
    let end = group.find("</g>").unwrap_or(group.len());
    svg_segments(&group[..end])
}

/// Segments (curves, lines) in every `d` attribute of `svg`.
fn svg_segments(svg: &str) -> (usize, usize) {
    let mut total = (0, 0);
    let mut rest = svg;
    while let Some(i) = rest.find(" d=\"") {
        rest = &rest[i + 4..];
        let end = rest.find('"').unwrap_or(rest.len());
        let (c, l) = path_segments(&rest[..end]);
        total.0 += c;
        total.1 += l;
        rest = &rest[end..];
    }
    total
}

/// Segments (curves, lines) of SVG path data, implicit repetitions
/// included: `c` with 6·n numbers is n curves, `l` with 2·n numbers n lines,
/// and the pairs after a moveto's first are lines. Curves are C/S/Q/T/A,
/// lines L/H/V; closepaths are not counted.
fn path_segments(d: &str) -> (usize, usize) {
    let mut curves = 0;
    let mut lines = 0;
    let mut flush = |cmd: Option<char>, nums: usize| match cmd.map(|c| c.to_ascii_uppercase()) {
        Some('C') => curves += nums / 6,
        Some('S') | Some('Q') => curves += nums / 4,
        Some('T') => curves += nums / 2,
        Some('A') => curves += nums / 7,
        Some('L') => lines += nums / 2,
        Some('H') | Some('V') => lines += nums,
        Some('M') => lines += (nums / 2).saturating_sub(1),
        _ => {}
    };
    let mut cmd = None;
    let mut nums = 0;
    let b = d.as_bytes();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c.is_ascii_digit() || matches!(c, b'-' | b'+' | b'.') {
            i = number_end(b, i);
            nums += 1;
        } else {
            if c.is_ascii_alphabetic() {
                flush(cmd, nums);
                cmd = Some(c as char);
                nums = 0;
            }
            i += 1;
        }
    }
    flush(cmd, nums);
    (curves, lines)
}

/// The end of the SVG number starting at `i` (sign, digits, at most one
/// point, exponent).
fn number_end(b: &[u8], mut i: usize) -> usize {
    if matches!(b[i], b'-' | b'+') {
        i += 1;
    }
    let mut point = false;
    while i < b.len() && (b[i].is_ascii_digit() || (b[i] == b'.' && !point)) {
        point |= b[i] == b'.';
        i += 1;
    }
    if i < b.len() && matches!(b[i], b'e' | b'E') {
        let mut j = i + 1;
        if j < b.len() && matches!(b[j], b'-' | b'+') {
            j += 1;
        }
        if j < b.len() && b[j].is_ascii_digit() {
            i = j;
            while i < b.len() && b[i].is_ascii_digit() {
                i += 1;
            }
        }
    }
    i
}
