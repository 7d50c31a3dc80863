//! The vector portrait: the SVG parses back (usvg), renders (resvg) to what
//! our tiny-skia renderer draws, and carries what viewers need; the SVGZ is
//! the SVG gzipped; the traced two-tone fill matches the bitmap.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{ok as run, sample, scratch};

use linemorph::lines::fit::FitParams;
use linemorph::lines::outline::remove_small_regions;
use linemorph::lines::FlRec;
use linemorph::photo::{decode, DecodeLimits};
use linemorph::raster::luma::luma;
use linemorph::raster::otsu::{histogram, otsu_threshold, two_tone};
use linemorph::render::paint::render_drawing;
use linemorph::render::styling::style_scene;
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

/// Writes expected | difference | actual beside the test's outputs, so a
/// failure can be looked at.
fn write_diff(dir: &Path, a: &[u8], b: &[u8], w: u32, h: u32) -> PathBuf {
    let mut img = image::RgbImage::new(3 * w, h);
    for y in 0..h {
        for x in 0..w {
            let i = ((y * w + x) * 4) as usize;
            let pa = image::Rgb([a[i], a[i + 1], a[i + 2]]);
            let pb = image::Rgb([b[i], b[i + 1], b[i + 2]]);
            let d = (0..3).map(|c| a[i + c].abs_diff(b[i + c])).max().unwrap();
            img.put_pixel(x, y, pa);
            img.put_pixel(x + w, y, image::Rgb([d, d, d]));
            img.put_pixel(x + 2 * w, y, pb);
        }
    }
    let p = dir.join("diff.png");
    img.save(&p).unwrap();
    p
}

/// Averages each 2×2 block of an RGBA image of size (2w, 2h), rounding as
/// the PNG writer does.
fn reduce_2x2(big: &[u8], w: u32, h: u32) -> Vec<u8> {
    let (w, h) = (w as usize, h as usize);
    let mut out = vec![0u8; w * h * 4];
    for y in 0..h {
        for x in 0..w {
            for c in 0..4 {
                let at =
                    |dx: usize, dy: usize| big[((2 * y + dy) * 2 * w + 2 * x + dx) * 4 + c] as u32;
                let sum = at(0, 0) + at(1, 0) + at(0, 1) + at(1, 1);
                out[(y * w + x) * 4 + c] = ((sum + 2) / 4) as u8;
            }
        }
    }
    out
}

#[test]
fn svg_and_raster_renderers_agree() {
    let dir = scratch("agree");
    for photo in ["grace_hopper.jpg", "woman_smile.png", "freckles.jpg"] {
        for style in ["line-drawing", "pen-and-ink", "two-tone"] {
            let svg_path = dir.join("p.svg");
            let png_path = dir.join("p.png");
            for out in [&svg_path, &png_path] {
                run(&[
                    "portrait".as_ref(),
                    sample(photo).as_os_str(),
                    "--style".as_ref(),
                    style.as_ref(),
                    "-o".as_ref(),
                    out.as_os_str(),
                ]);
            }
            let text = std::fs::read_to_string(&svg_path).unwrap();
            let tree =
                usvg::Tree::from_str(&text, &usvg::Options::default()).expect("our SVG parses");
            let ours = image::open(&png_path).unwrap().to_rgba8();
            let (w, h) = ours.dimensions();
            let size = tree.size();
            assert_eq!(
                (size.width().round() as u32, size.height().round() as u32),
                (w, h)
            );
            // Our PNG is drawn at twice its size and reduced 2×2, so thin
            // lines keep their coverage; resvg draws the SVG the same way,
            // which makes this a test of the geometry, not of two
            // anti-aliasing rules (the browser tests compare those).
            let mut pixmap = resvg::tiny_skia::Pixmap::new(2 * w, 2 * h).unwrap();
            resvg::render(
                &tree,
                resvg::tiny_skia::Transform::from_scale(2.0, 2.0),
                &mut pixmap.as_mut(),
            );
            let theirs = &reduce_2x2(pixmap.data(), w, h);
            let total = (w * h) as usize;
            let close = ours
                .as_raw()
                .chunks_exact(4)
                .zip(theirs.chunks_exact(4))
                .filter(|(a, b)| (0..3).all(|c| a[c].abs_diff(b[c]) <= 24))
                .count();
            let frac = close as f64 / total as f64;
            eprintln!("{photo} {style}: resvg vs tiny-skia agree on {frac:.4} of pixels");
            if frac < 0.99 {
                let p = write_diff(&dir, ours.as_raw(), theirs, w, h);
                panic!(
                    "{photo} {style}: only {:.3} of pixels agree; see {}",
                    frac,
                    p.display()
                );
            }
        }
    }
}

/// Whether every number in `text` has at most `most` decimals, including
/// numbers written without a leading zero (`.5`, `-.05`), as compact path
/// data writes them.
fn at_most_decimals(text: &str, most: usize) -> Result<(), String> {
    let bytes = text.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'.' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit) {
            let digits = bytes[i + 1..]
                .iter()
                .take_while(|c| c.is_ascii_digit())
                .count();
            if digits > most {
                let end = (i + 1 + digits).min(text.len());
                return Err(text[i.saturating_sub(8)..end].to_owned());
            }
            i += 1 + digits;
        } else {
            i += 1;
        }
    }
    Ok(())
}

/// Path data (every `d="…"`) has at most one decimal, tenths of a photo
/// pixel at 1×; every other number at most two.
fn short_numbers(text: &str) -> Result<(), String> {
    at_most_decimals(text, 2)?;
    for d in text.split(" d=\"").skip(1) {
        at_most_decimals(&d[..d.find('"').unwrap_or(d.len())], 1)?;
    }
    Ok(())
}

#[test]
fn decimals_are_checked_in_every_spelling() {
    assert!(at_most_decimals("M1 2.25L.5-.05 3.1z", 2).is_ok());
    assert!(at_most_decimals("M1 2L.125 3", 2).is_err());
    assert!(at_most_decimals("l-.005 1", 2).is_err());
    assert!(at_most_decimals("h12.345", 2).is_err());
    assert!(at_most_decimals("v1.", 2).is_ok());
    assert!(at_most_decimals("m1.5.5-2.5", 1).is_ok());
    assert!(at_most_decimals("m1.5.25", 1).is_err());
    assert!(short_numbers(r#"<path d="m1 2.5" stroke-width="1.25"/>"#).is_ok());
    assert!(short_numbers(r#"<path d="m1 2.25" stroke-width="1.25"/>"#).is_err());
}

#[test]
fn svg_has_windows_lengths_and_short_numbers() {
    let dir = scratch("svg");
    let out = dir.join("p.svg");
    run(&[
        "portrait".as_ref(),
        sample("grace_hopper.jpg").as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
    ]);
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("viewBox=\"0 0 512 600\""));
    assert!(text.contains("<g id=\"lines\""), "the line layer");
    if let Err(e) = short_numbers(&text) {
        panic!("a number with too many decimals: {e}");
    }
    // Without a line layer (two-tone), every line of the record is drawn,
    // as a stroke of its window carrying its length.
    let (tt, rec_path) = (dir.join("tt.svg"), dir.join("rec.json"));
    run(&[
        "portrait".as_ref(),
        sample("grace_hopper.jpg").as_os_str(),
        "--style".as_ref(),
        "two-tone".as_ref(),
        "-o".as_ref(),
        tt.as_os_str(),
        "--flrec".as_ref(),
        rec_path.as_os_str(),
    ]);
    let text = std::fs::read_to_string(&tt).unwrap();
    for id in ["base", "LE", "RE", "LC", "RC", "FH"] {
        assert!(text.contains(&format!("<g id=\"{id}\"")), "group {id}");
    }
    if let Err(e) = short_numbers(&text) {
        panic!("a number with too many decimals: {e}");
    }
    let rec: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(rec_path).unwrap()).unwrap();
    let mut drawn: Vec<f64> = text
        .split("data-length=\"")
        .skip(1)
        .map(|t| t[..t.find('"').unwrap()].parse().unwrap())
        .collect();
    let mut recorded: Vec<f64> = rec["lines"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["length"].as_f64().unwrap())
        .collect();
    assert!(recorded.len() >= 10, "{} lines", recorded.len());
    drawn.sort_by(f64::total_cmp);
    recorded.sort_by(f64::total_cmp);
    assert_eq!(drawn.len(), recorded.len(), "one stroke per line");
    for (d, r) in drawn.iter().zip(&recorded) {
        assert!((d - r).abs() <= 0.006, "drawn length {d}, recorded {r}");
    }
}

/// `-o x.svgz` is `-o x.svg` gzipped, in every style.
#[test]
fn svgz_gunzips_to_the_svg() {
    use std::io::Read;
    let dir = scratch("svgz");
    for style in ["line-drawing", "pen-and-ink", "two-tone"] {
        let (svg, svgz) = (dir.join("p.svg"), dir.join("p.SVGZ"));
        for out in [&svg, &svgz] {
            run(&[
                "portrait".as_ref(),
                sample("grace_hopper.jpg").as_os_str(),
                "--style".as_ref(),
                style.as_ref(),
                "-o".as_ref(),
                out.as_os_str(),
            ]);
        }
        let (text, z) = (
            std::fs::read_to_string(&svg).unwrap(),
            std::fs::read(&svgz).unwrap(),
        );
        let mut back = String::new();
        flate2::read::GzDecoder::new(&z[..])
            .read_to_string(&mut back)
            .expect("a gzip stream");
        assert!(back == text, "{style}: the .svgz holds another SVG");
        eprintln!("{style}: SVG {} bytes, SVGZ {} bytes", text.len(), z.len());
        assert!(z.len() * 2 < text.len(), "{style}: {} bytes", z.len());
    }
}

#[test]
fn traced_fill_agrees_with_the_two_tone_bitmap() {
    let style = builtin("two-tone").unwrap();
    let min_area = style.base.min_area as usize;
    for name in SAMPLES {
        let rgb = decode(
            &std::fs::read(sample(name)).unwrap(),
            DecodeLimits::default(),
        )
        .unwrap();
        let y = luma(&rgb);
        let tt = two_tone(&y, otsu_threshold(&histogram(&y, None)));
        let (w, h) = (tt.width() as u32, tt.height() as u32);
        let empty = FlRec {
            width: w,
            height: h,
            scale: 2.0,
            windows: vec![],
            lines: vec![],
            dots: vec![],
        };
        let scene = build_scene(&tt, &empty, min_area, &FitParams::default(), false);
        let drawing = style_scene(&scene, &style);
        let pixmap = render_drawing(&drawing, View::whole(w, h)).unwrap();
        let reference = remove_small_regions(&tt, min_area);
        let agree = pixmap
            .data()
            .chunks_exact(4)
            .zip(reference.as_slice())
            .filter(|(p, &ink)| (p[0] < 128) == ink)
            .count();
        let frac = agree as f64 / (w * h) as f64;
        assert!(
            frac >= 0.98,
            "{name}: traced fill agrees on {frac:.4} of pixels"
        );
        let against_raw = pixmap
            .data()
            .chunks_exact(4)
            .zip(tt.as_slice())
            .filter(|(p, &ink)| (p[0] < 128) == ink)
            .count();
        assert!(
            against_raw as f64 / (w * h) as f64 >= 0.98,
            "{name}: vs the unfiltered bitmap"
        );
    }
}

#[test]
fn style_commands() {
    let dir = scratch("style");
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        "extends = \"pen-and-ink\"\n[detail]\nwidht = 2\ncolor = \"#12345\"\n",
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_linemorph"))
        .args(["style", "check"])
        .arg(&bad)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains(":3:") && err.contains("did you mean `width`"),
        "{err}"
    );
    assert!(err.contains(":4:"), "{err}");
    let good = dir.join("good.toml");
    std::fs::write(
        &good,
        "name = \"thick\"\nextends = \"pen-and-ink\"\n[detail]\nwidth = 2.5\n",
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_linemorph"))
        .args(["style", "check"])
        .arg(&good)
        .output()
        .unwrap();
    assert!(out.status.success());
    let list = Command::new(env!("CARGO_BIN_EXE_linemorph"))
        .args(["style", "list"])
        .arg(&dir)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&list.stdout);
    assert!(
        text.contains("pen-and-ink") && text.contains("ok (thick)") && text.contains("2 error(s)"),
        "{text}"
    );
    let sheet = dir.join("sheet.png");
    run(&[
        "style".as_ref(),
        "preview".as_ref(),
        good.as_os_str(),
        sample("grace_hopper.jpg").as_os_str(),
        "-o".as_ref(),
        sheet.as_os_str(),
    ]);
    assert!(image::open(&sheet).unwrap().width() > 400);
    // A bad style given to portrait is one line, with the count of the rest.
    let out = Command::new(env!("CARGO_BIN_EXE_linemorph"))
        .arg("portrait")
        .arg(sample("astronaut.png"))
        .arg("--style")
        .arg(&bad)
        .arg("-o")
        .arg(dir.join("x.svg"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("and 1 more"), "{err}");
    assert!(!dir.join("x.svg").exists());
}
