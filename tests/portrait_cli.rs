//! The real binary on the bundled samples: `portrait --flrec`, `regions`,
//! `edges`, and the errors a user sees.

mod common;

use std::path::Path;
use std::process::Command;

use common::{assert_lines_inside, boxes, linemorph, ok, sample, scratch};

use serde_json::Value;

fn run_ok(cmd: &mut Command) -> std::process::Output {
    let out = cmd.output().expect("binary runs");
    assert!(
        out.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"));
    out
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_linemorph"))
}

fn flrec(photo: &str, extra: &[&str], dir: &Path) -> Value {
    let json = dir.join("rec.json");
    run_ok(
        bin()
            .arg("portrait")
            .arg(sample(photo))
            .arg("-o")
            .arg(dir.join("p.png"))
            .arg("--flrec")
            .arg(&json)
            .args(extra),
    );
    serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap()
}

#[test]
fn flrec_lines_are_well_formed() {
    let dir = scratch("flrec");
    for photo in ["grace_hopper.jpg", "woman_crying.png"] {
        let rec = flrec(photo, &[], &dir);
        let windows = rec["windows"].as_array().unwrap();
        assert_eq!(windows.len(), 5);
        let names: Vec<&str> = windows
            .iter()
            .map(|w| w["name"].as_str().unwrap())
            .collect();
        assert_eq!(names, ["LE", "RE", "LC", "RC", "FH"]);
        let scale = rec["scale"].as_f64().unwrap();
        assert_eq!(scale, 2.0, "windows are enlarged ×2 by default");
        let lines = rec["lines"].as_array().unwrap();
        assert!(lines.len() >= 10, "{photo}: only {} lines", lines.len());
        for line in lines {
            let w = windows
                .iter()
                .find(|w| w["name"] == line["window"])
                .expect("line names a window");
            let (wx, wy) = (w["x"].as_f64().unwrap(), w["y"].as_f64().unwrap());
            let (ww, wh) = (w["w"].as_f64().unwrap(), w["h"].as_f64().unwrap());
            let pts: Vec<(f64, f64)> = line["points"]
                .as_array()
                .unwrap()
                .iter()
                .map(|p| (p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
                .collect();
            assert!(pts.len() >= 2);
            for &(x, y) in &pts {
                assert!(
                    x >= wx && y >= wy && x < wx + ww && y < wy + wh,
                    "{photo}: ({x},{y}) outside {w}"
                );
            }
            // Adjacent skeleton pixels of the enlarged window are at most √2 / scale apart.
            let mut len = 0.0;
            for p in pts.windows(2) {
                let d = ((p[1].0 - p[0].0).powi(2) + (p[1].1 - p[0].1).powi(2)).sqrt();
                assert!(
                    d > 0.0 && d <= 2f64.sqrt() / scale + 1e-4,
                    "{photo}: step {d}"
                );
                len += d;
            }
            if line["closed"].as_bool().unwrap_or(false) {
                let (a, b) = (pts[0], pts[pts.len() - 1]);
                len += ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
            }
            let recorded = line["length"].as_f64().unwrap();
            assert!(
                (recorded - len).abs() < 1e-2 * len.max(1.0),
                "{photo}: length {recorded} vs {len}"
            );
        }
    }
}

#[test]
fn min_length_filters_lines() {
    let dir = scratch("minlen");
    let rec = flrec("grace_hopper.jpg", &["--min-length", "60"], &dir);
    for line in rec["lines"].as_array().unwrap() {
        assert!(line["length"].as_f64().unwrap() >= 60.0);
    }
    let all = flrec("grace_hopper.jpg", &["--min-length", "0"], &dir);
    let long = rec["lines"].as_array().unwrap().len();
    assert!(all["lines"].as_array().unwrap().len() > long);
}

#[test]
fn zoom_brings_out_finer_lines() {
    let dir = scratch("zoom");
    let base = flrec("grace_hopper.jpg", &[], &dir)["lines"]
        .as_array()
        .unwrap()
        .len();
    let zoomed = flrec(
        "grace_hopper.jpg",
        &["--view", "150,150,200,150", "--zoom", "4"],
        &dir,
    );
    assert!(zoomed["lines"].as_array().unwrap().len() > base);
    let img = image::open(dir.join("p.png")).unwrap();
    assert_eq!((img.width(), img.height()), (800, 600));
}

#[test]
fn no_details_is_exactly_the_two_tone_bitmap() {
    let dir = scratch("nodetails");
    let out = dir.join("tt.png");
    run_ok(
        bin()
            .arg("portrait")
            .arg(sample("astronaut.png"))
            .args(["--threshold-from", "image", "--no-details", "-o"])
            .arg(&out),
    );
    let img = image::open(&out).unwrap().to_luma8();
    let photo = image::open(sample("astronaut.png")).unwrap().to_rgb8();
    let y = linemorph::raster::luma::luma(&photo);
    for (a, b) in img.pixels().zip(y.pixels()) {
        // Otsu on the whole astronaut image is 100 (OpenCV).
        assert_eq!(a.0[0] == 0, b.0[0] <= 100);
        assert!(a.0[0] == 0 || a.0[0] == 255);
    }
}

#[test]
fn regions_round_trip_through_json() {
    let dir = scratch("regions");
    let json = dir.join("r.json");
    run_ok(
        bin()
            .arg("regions")
            .arg(sample("astronaut.png"))
            .arg("-o")
            .arg(dir.join("o.png"))
            .arg("--json")
            .arg(&json),
    );
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["width"], 512);
    assert_eq!(v["windows"].as_array().unwrap().len(), 5);
    // The detected face is the astronaut's: around the centre-left top of the image.
    let f = &v["face"];
    let (fx, fw) = (f["x"].as_f64().unwrap(), f["w"].as_f64().unwrap());
    assert!(fw > 70.0 && fw < 200.0, "face width {fw}");
    assert!(fx > 120.0 && fx + fw < 330.0, "face x {fx}");

    // The same layout moved down onto the suit, clear of every detected
    // box: whatever is drawn or recorded there can only come from the file.
    let mut moved = v.clone();
    let shift = |r: &mut Value| {
        let y = r["y"].as_u64().unwrap();
        r["y"] = (y + REGIONS_SHIFT).into();
    };
    shift(&mut moved["face"]);
    for w in moved["windows"].as_array_mut().unwrap() {
        shift(w);
    }
    let detected = boxes(&v);
    let mut given = boxes(&moved);
    // Freckles are sought a little beyond the face box.
    let freckle_box = grown(given.iter().find(|(n, _)| n == "face").unwrap().1, 0.1);
    given.push(("freckle area".to_owned(), freckle_box));
    for (name, r) in &given {
        assert!(r[1] + r[3] <= 512.0, "{name} {r:?} leaves the photo");
        for (other, d) in &detected {
            assert!(
                disjoint(*r, *d),
                "moved {name} {r:?} meets detected {other} {d:?}"
            );
        }
    }
    let moved_json = dir.join("moved.json");
    std::fs::write(&moved_json, moved.to_string()).unwrap();

    // `regions --regions` lays out what it is given, not what it finds.
    let back = dir.join("back.json");
    run_ok(
        bin()
            .arg("regions")
            .arg(sample("astronaut.png"))
            .arg("--regions")
            .arg(&moved_json)
            .arg("-o")
            .arg(dir.join("o2.png"))
            .arg("--json")
            .arg(&back),
    );
    let back: Value = serde_json::from_str(&std::fs::read_to_string(&back).unwrap()).unwrap();
    assert_eq!(back, moved);

    // The portrait's detail lines are sought in the given windows; the
    // suit has few long ones, so all are kept.
    let rec = flrec(
        "astronaut.png",
        &[
            "--regions",
            moved_json.to_str().unwrap(),
            "--min-length",
            "0",
        ],
        &dir,
    );
    assert_eq!(rec["windows"], moved["windows"]);
    assert_lines_inside(&rec, &boxes(&moved), Some(freckle_box));
}

/// How far down `regions_round_trip_through_json` moves the detected
/// layout, in pixels.
const REGIONS_SHIFT: u64 = 250;

/// `r` grown by `f` of its size on every side.
fn grown([x, y, w, h]: [f64; 4], f: f64) -> [f64; 4] {
    [
        x - f * w,
        y - f * h,
        w * (1.0 + 2.0 * f),
        h * (1.0 + 2.0 * f),
    ]
}

fn disjoint(a: [f64; 4], b: [f64; 4]) -> bool {
    a[0] + a[2] <= b[0] || b[0] + b[2] <= a[0] || a[1] + a[3] <= b[1] || b[1] + b[3] <= a[1]
}

#[test]
fn edges_sheet_is_written() {
    let dir = scratch("edges");
    let out = dir.join("sheet.png");
    run_ok(
        bin()
            .arg("edges")
            .arg(sample("grace_hopper.jpg"))
            .args(["--window", "LE", "-o"])
            .arg(&out),
    );
    let img = image::open(&out).unwrap().to_luma8();
    assert!(img.width() > 200 && img.height() > 100);
    // The window and one tile per operator, laid out on a grey ground.
    let tiles = solid_tiles(&img);
    let ops = linemorph::raster::edges::EdgeOperator::ALL.len();
    assert_eq!(tiles.len(), ops, "edge tiles: {tiles:?}");
    let (tw, th) = (tiles[0].2, tiles[0].3);
    assert!(tiles.iter().all(|t| (t.2, t.3) == (tw, th)), "{tiles:?}");
    let mut maps: Vec<Vec<bool>> = Vec::new();
    for &(x0, y0, w, h) in &tiles {
        let ink: Vec<bool> = (y0..y0 + h)
            .flat_map(|y| (x0..x0 + w).map(move |x| (x, y)))
            .map(|(x, y)| img.get_pixel(x, y).0[0] == 0)
            .collect();
        let n = ink.iter().filter(|&&i| i).count();
        // Edges of an eye: some ink, far from all of it.
        assert!(
            n >= 50 && n * 3 < ink.len(),
            "tile at ({x0},{y0}): {n} of {} pixels ink",
            ink.len()
        );
        maps.push(ink);
    }
    maps.sort();
    maps.dedup();
    assert!(
        maps.len() >= ops - 1,
        "only {} different edge maps from {ops} operators",
        maps.len()
    );
    // The window itself comes first, one cell left of the first edge tile
    // of the top row, in grey levels of the photo.
    let (x1, y1, ..) = tiles[0];
    let pitch = tiles[1].0 - x1;
    assert_eq!(tiles[1].1, y1, "the first two edge tiles share a row");
    let x0 = x1.checked_sub(pitch).expect("room for the window tile");
    let mut levels = [false; 256];
    for y in y1..y1 + th {
        for x in x0..x0 + tw {
            levels[img.get_pixel(x, y).0[0] as usize] = true;
        }
    }
    let distinct = levels.iter().filter(|&&l| l).count();
    assert!(distinct >= 32, "the window tile has {distinct} grey levels");
}

/// The edge-map tiles of a contact sheet, as `(x, y, w, h)` in reading
/// order: the 4-connected regions of pure black and white that fill their
/// bounding box and are large. The ground is grey and the labels are small,
/// so neither counts; the photo's tile is not pure black and white.
fn solid_tiles(img: &image::GrayImage) -> Vec<(u32, u32, u32, u32)> {
    let (w, h) = img.dimensions();
    let bw = |x: u32, y: u32| matches!(img.get_pixel(x, y).0[0], 0 | 255);
    let mut seen = vec![false; (w * h) as usize];
    let mut tiles = Vec::new();
    for y in 0..h {
        for x in 0..w {
            if seen[(y * w + x) as usize] || !bw(x, y) {
                continue;
            }
            seen[(y * w + x) as usize] = true;
            let (mut x0, mut y0, mut x1, mut y1, mut n) = (x, y, x, y, 0u64);
            let mut stack = vec![(x, y)];
            while let Some((px, py)) = stack.pop() {
                n += 1;
                (x0, y0, x1, y1) = (x0.min(px), y0.min(py), x1.max(px), y1.max(py));
                let next = [
                    (px.wrapping_sub(1), py),
                    (px + 1, py),
                    (px, py.wrapping_sub(1)),
                    (px, py + 1),
                ];
                for (qx, qy) in next {
                    if qx < w && qy < h && !seen[(qy * w + qx) as usize] && bw(qx, qy) {
                        seen[(qy * w + qx) as usize] = true;
                        stack.push((qx, qy));
                    }
                }
            }
            let (tw, th) = (x1 - x0 + 1, y1 - y0 + 1);
            if n == u64::from(tw) * u64::from(th) && tw >= 20 && th >= 20 {
                tiles.push((x0, y0, tw, th));
            }
        }
    }
    tiles.sort_by_key(|&(x, y, ..)| (y, x));
    tiles
}

fn run_err(args: &[&str]) -> (i32, String) {
    let out = bin().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!err.contains("panicked"), "{err}");
    (out.status.code().unwrap_or(-1), err)
}

#[test]
fn bad_inputs_get_one_line_errors() {
    let dir = scratch("errors");
    let out = dir.join("x.png");
    let out_s = out.to_str().unwrap();
    let text = dir.join("text.png");
    std::fs::write(&text, "not an image").unwrap();
    let truncated = dir.join("trunc.png");
    let bytes = std::fs::read(sample("astronaut.png")).unwrap();
    std::fs::write(&truncated, &bytes[..bytes.len() / 3]).unwrap();
    let tiny = dir.join("tiny.png");
    image::RgbImage::new(8, 8).save(&tiny).unwrap();
    let bad_json = dir.join("bad.json");
    std::fs::write(&bad_json, "{\"width\": 512").unwrap();
    let astro = sample("astronaut.png");
    let astro = astro.to_str().unwrap();
    let cases: Vec<(Vec<&str>, i32, &str)> = vec![
        (
            vec!["portrait", "missing.jpg", "-o", out_s],
            1,
            "cannot read",
        ),
        (
            vec!["portrait", text.to_str().unwrap(), "-o", out_s],
            1,
            "not a JPEG, PNG, WebP, BMP, TIFF or GIF",
        ),
        (
            vec!["portrait", truncated.to_str().unwrap(), "-o", out_s],
            1,
            "cannot decode",
        ),
        (
            vec!["portrait", tiny.to_str().unwrap(), "-o", out_s],
            1,
            "at least 32×32",
        ),
        (
            vec!["portrait", astro, "--face", "500,500,100,100", "-o", out_s],
            2,
            "not inside",
        ),
        (
            vec![
                "portrait",
                astro,
                "--regions",
                bad_json.to_str().unwrap(),
                "-o",
                out_s,
            ],
            1,
            "bad regions file",
        ),
        (vec!["portrait", astro, "-o", astro], 2, "over an input"),
        (
            vec!["portrait", astro, "--edges", "magic", "-o", out_s],
            2,
            "unknown edge operator",
        ),
    ];
    for (args, code, msg) in cases {
        let (got, err) = run_err(&args);
        assert_eq!(got, code, "{args:?}: {err}");
        assert!(err.contains(msg), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} left an output");
    }
}

/// Photos as people have them: WebP, BMP and TIFF of the same pixels give
/// the same portrait as the PNG; a GIF's first frame is read; `-` reads
/// standard input and `-o -` writes standard output.
#[test]
fn other_formats_and_standard_streams() {
    let dir = scratch("formats");
    let rgb = image::open(sample("grace_hopper.jpg")).unwrap().to_rgb8();
    let svg_of = |name: &str| {
        let p = dir.join(name);
        let out = dir.join(format!("{name}.svg"));
        ok(&[
            "portrait".as_ref(),
            p.as_os_str(),
            "-o".as_ref(),
            out.as_os_str(),
        ]);
        std::fs::read_to_string(out).unwrap()
    };
    for (name, fmt) in [
        ("g.png", image::ImageFormat::Png),
        ("g.bmp", image::ImageFormat::Bmp),
        ("g.tiff", image::ImageFormat::Tiff),
        ("g.webp", image::ImageFormat::WebP),
        ("g.gif", image::ImageFormat::Gif),
    ] {
        rgb.save_with_format(dir.join(name), fmt).unwrap();
    }
    let png = svg_of("g.png");
    for name in ["g.bmp", "g.tiff", "g.webp"] {
        assert!(svg_of(name) == png, "{name} draws as the PNG does");
    }
    assert!(svg_of("g.gif").starts_with("<svg"));

    let photo = std::fs::read(dir.join("g.png")).unwrap();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_linemorph"))
        .args(["portrait", "-", "-o", "-", "--format", "svg"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    {
        use std::io::Write;
        child.stdin.take().unwrap().write_all(&photo).unwrap();
    }
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success());
    assert!(
        String::from_utf8(out.stdout).unwrap() == png,
        "stdin to stdout"
    );
    // Standard output needs a format.
    let o = linemorph(&["portrait", "g.png", "-o", "-"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--format"));
}
