//! The print PDF: page sizes as the flags ask, and the page, rendered by
//! Poppler (`pdftoppm`), draws what our PNG draws, with no image inside
//! (`pdfimages -list`).
//!
//! The Poppler tests need Debian's `poppler-utils` (`.ci/run` installs it).
//! Without it they are reported as ignored, with the reason, never as
//! passed; with `LINEMORPH_REQUIRE_BROWSER=1` (set by `.ci/run`, which makes
//! every test that plays our outputs in another client required) a missing
//! Poppler fails them instead. The file has its own harness (libtest-mimic)
//! because only a runtime check can tell whether Poppler is there.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{linemorph, ok, sample, scratch};
use libtest_mimic::{Arguments, Failed, Trial};
use linemorph::raster::dt::feature_transform;
use linemorph::raster::Bitmap;

const STYLES: [&str; 3] = ["line-drawing", "pen-and-ink", "two-tone"];

type Test = (&'static str, fn(), bool);

/// Each test, and whether it needs Poppler.
const TESTS: [Test; 4] = [
    (
        "pdf_page_sizes_follow_the_flags",
        page_sizes_follow_the_flags,
        false,
    ),
    ("pdf_flags_are_checked", pdf_flags_are_checked, false),
    (
        "pdf_page_draws_what_our_png_draws",
        pdf_page_draws_what_our_png_draws,
        true,
    ),
    ("pdf_holds_no_images", pdf_holds_no_images, true),
];

const HOW_TO_INSTALL: &str =
    "Poppler's pdftoppm/pdfimages not found (install Debian's package with `apt-get install poppler-utils`)";

fn main() -> std::process::ExitCode {
    let args = Arguments::from_args();
    let required = std::env::var_os("LINEMORPH_REQUIRE_BROWSER").is_some_and(|v| v == "1");
    let missing = find_on_path("pdftoppm").is_none() || find_on_path("pdfimages").is_none();
    if missing && !required {
        eprintln!("tests that need it are ignored: {HOW_TO_INSTALL}");
    }
    let trials = TESTS
        .iter()
        .map(|&(name, test, needs_poppler)| {
            let lacking = needs_poppler && missing;
            Trial::test(name, move || {
                if lacking {
                    return Err(Failed::from(format!(
                        "required (LINEMORPH_REQUIRE_BROWSER=1) but {HOW_TO_INSTALL}"
                    )));
                }
                test();
                Ok(())
            })
            .with_ignored_flag(lacking && !required)
        })
        .collect();
    libtest_mimic::run(&args, trials).exit_code()
}

fn find_on_path(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|dir| dir.join(name))
        .find(|c| c.is_file())
}

/// `portrait` of Grace Hopper in `style` to `out`, with extra flags.
fn portrait(style: &str, out: &Path, extra: &[&str]) {
    let mut args: Vec<std::ffi::OsString> = vec![
        "portrait".into(),
        sample("grace_hopper.jpg").into(),
        "--style".into(),
        style.into(),
        "-o".into(),
        out.into(),
    ];
    args.extend(extra.iter().map(Into::into));
    ok(&args);
}

/// The `/MediaBox` of our one-page PDF, in pt.
fn media_box(pdf: &Path) -> [f64; 4] {
    let text = String::from_utf8_lossy(&std::fs::read(pdf).unwrap()).into_owned();
    let i = text.find("/MediaBox [").expect("a media box") + "/MediaBox [".len();
    let nums: Vec<f64> = text[i..i + text[i..].find(']').unwrap()]
        .split_whitespace()
        .map(|n| n.parse().unwrap())
        .collect();
    [nums[0], nums[1], nums[2], nums[3]]
}

fn close(a: [f64; 4], b: [f64; 4]) -> bool {
    a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 0.01)
}

fn page_sizes_follow_the_flags() {
    let dir = scratch("pdf-sizes");
    let out = dir.join("p.pdf");
    // 512×600 px at 96 dpi: 384×450 pt.
    portrait("line-drawing", &out, &[]);
    let bytes = std::fs::read(&out).unwrap();
    assert!(bytes.starts_with(b"%PDF-"));
    assert!(close(media_box(&out), [0.0, 0.0, 384.0, 450.0]));
    // A margin of 10 mm (28.35 pt) around it.
    portrait("line-drawing", &out, &["--margin", "10"]);
    let m = 10.0 * 72.0 / 25.4;
    assert!(close(
        media_box(&out),
        [0.0, 0.0, 384.0 + 2.0 * m, 450.0 + 2.0 * m]
    ));
    // Sheets: A4 upright for an upright photo, a custom size in mm.
    portrait("line-drawing", &out, &["--paper", "A4"]);
    assert!(close(media_box(&out), [0.0, 0.0, 595.2756, 841.8898]));
    portrait(
        "line-drawing",
        &out,
        &["--paper", "100x150mm", "--margin", "0"],
    );
    assert!(close(
        media_box(&out),
        [0.0, 0.0, 100.0 * 72.0 / 25.4, 150.0 * 72.0 / 25.4]
    ));
}

fn pdf_flags_are_checked() {
    let dir = scratch("pdf-flags");
    for (out, flags, msg) in [
        ("x.pdf", vec!["--paper", "B9"], "--paper B9"),
        (
            "x.pdf",
            vec!["--paper", "A4", "--margin", "200"],
            "margins narrower",
        ),
        ("x.pdf", vec!["--margin=-1"], "--margin"),
        ("x.svg", vec!["--margin", "5"], "--plotter"),
        ("x.png", vec!["--paper", "A4"], ".pdf"),
        ("x.pdf", vec!["--plotter"], "--plotter writes an SVG"),
    ] {
        let mut args: Vec<std::ffi::OsString> = vec![
            "portrait".into(),
            sample("grace_hopper.jpg").into(),
            "-o".into(),
            dir.join(out).into(),
        ];
        args.extend(flags.iter().map(Into::into));
        let o = linemorph(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{flags:?}: {err}");
        assert!(err.contains(msg), "{flags:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(!dir.join(out).exists());
    }
}

/// Ink of a grey image: pixels darker than mid-grey.
fn ink(img: &image::GrayImage) -> Bitmap {
    Bitmap::from_fn(img.width() as usize, img.height() as usize, |x, y| {
        img.get_pixel(x as u32, y as u32).0[0] < 128
    })
}

/// The fraction of `a`'s ink within `r` px of `b`'s; 0 when `b` has none.
fn near(a: &Bitmap, b: &Bitmap, r: f32) -> f64 {
    let Ok(ft) = feature_transform(b) else {
        return 0.0;
    };
    let (mut n, mut hit) = (0usize, 0usize);
    for y in 0..a.height() {
        for x in 0..a.width() {
            if a.get(x, y) {
                n += 1;
                hit += usize::from(ft.dist2(x, y) as f32 <= r * r);
            }
        }
    }
    if b.count_ink() == 0 {
        0.0
    } else {
        hit as f64 / n.max(1) as f64
    }
}

/// The image at half its size, each pixel the mean of a 2×2 block.
fn reduce_2x2(big: &image::GrayImage) -> image::GrayImage {
    image::GrayImage::from_fn(big.width() / 2, big.height() / 2, |x, y| {
        let at = |dx, dy| big.get_pixel(2 * x + dx, 2 * y + dy).0[0] as u32;
        image::Luma([((at(0, 0) + at(1, 0) + at(0, 1) + at(1, 1) + 2) / 4) as u8])
    })
}

/// The fraction of pixels of `a` and `b` within 24 grey levels, and of
/// each one's ink within 1 px of the other's.
fn agreement(a: &image::GrayImage, b: &image::GrayImage) -> (f64, f64, f64) {
    let total = (a.width() * a.height()) as f64;
    let grey = a
        .pixels()
        .zip(b.pixels())
        .filter(|(p, q)| p.0[0].abs_diff(q.0[0]) <= 24)
        .count() as f64
        / total;
    let (ia, ib) = (ink(a), ink(b));
    (grey, near(&ia, &ib, 1.0), near(&ib, &ia, 1.0))
}

/// Our PNG beside Poppler's rendering of our PDF, at the same size: the
/// fraction of pixels within 24 grey levels, and the ink of each near the
/// other's (within 1 px) both ways. A blank page, or one drawn in the
/// wrong place, fails the ink test even where most of a portrait is paper.
fn pdf_page_draws_what_our_png_draws() {
    let dir = scratch("pdf-poppler");
    for style in STYLES {
        let (pdf, png) = (
            dir.join(format!("{style}.pdf")),
            dir.join(format!("{style}.png")),
        );
        portrait(style, &pdf, &[]);
        portrait(style, &png, &[]);
        // 192 dpi makes one page point 192/72 px: twice the photo's size.
        // Our PNG is drawn at twice its size and reduced 2×2; so is the
        // page, which makes this a test of the geometry, not of two
        // anti-aliasing rules.
        // pdftoppm -singlefile names its page BASE.png.
        let base = dir.join(format!("{style}-poppler"));
        let page = dir.join(format!("{style}-poppler.png"));
        let st = Command::new("pdftoppm")
            .args(["-r", "192", "-png", "-gray", "-singlefile"])
            .arg(&pdf)
            .arg(&base)
            .status()
            .unwrap();
        assert!(st.success(), "pdftoppm failed on {}", pdf.display());
        let theirs = reduce_2x2(&image::open(&page).unwrap().to_luma8());
        let ours = image::open(&png).unwrap().to_luma8();
        assert_eq!(theirs.dimensions(), ours.dimensions(), "{style}");
        let (grey, ours_near, theirs_near) = agreement(&ours, &theirs);
        let mean = ours
            .pixels()
            .zip(theirs.pixels())
            .map(|(a, b)| a.0[0].abs_diff(b.0[0]) as f64)
            .sum::<f64>()
            / (ours.width() * ours.height()) as f64;
        eprintln!(
            "{style}: {grey:.4} of pixels within 24 grey levels (mean difference {mean:.2}); ink near the other's: ours {ours_near:.4}, Poppler's {theirs_near:.4}"
        );
        // The measure can fail: a blank page, or the drawing 3 px off.
        let blank = image::GrayImage::from_pixel(ours.width(), ours.height(), image::Luma([255]));
        let shifted = image::GrayImage::from_fn(ours.width(), ours.height(), |x, y| {
            *theirs.get_pixel(x.saturating_sub(3), y)
        });
        for (what, other) in [("a blank page", &blank), ("a shifted page", &shifted)] {
            let (g, a, b) = agreement(&ours, other);
            assert!(
                g < 0.98 || a < 0.98 || b < 0.98,
                "{style}: {what} passes ({g:.3}, {a:.3}, {b:.3})"
            );
        }
        assert!(
            grey >= 0.98 && ours_near >= 0.98 && theirs_near >= 0.98,
            "{style}: Poppler's page and our PNG differ; see {} and {}",
            page.display(),
            png.display()
        );
    }
}

fn pdf_holds_no_images() {
    let dir = scratch("pdf-images");
    for style in STYLES {
        let pdf = dir.join(format!("{style}.pdf"));
        portrait(style, &pdf, &["--paper", "A4"]);
        let out = Command::new("pdfimages")
            .arg("-list")
            .arg(&pdf)
            .output()
            .unwrap();
        assert!(out.status.success());
        let text = String::from_utf8_lossy(&out.stdout);
        // A header line and a rule, then one line per image.
        assert!(
            text.lines().next().unwrap_or("").starts_with("page"),
            "{text}"
        );
        assert_eq!(
            text.lines().count(),
            2,
            "{style}: images in the PDF:\n{text}"
        );
    }
}
