//! The table of bad inputs (README, "Errors"), each through the real binary:
//! the exit code, one line on stderr starting `linemorph: ` that says what
//! is wrong, no panic, and nothing lost — no partial output, no temporary
//! file, a pre-existing output unchanged. Then the degenerate photos that
//! succeed, and determinism.

mod common;

use std::collections::BTreeMap;
use std::ffi::{OsStr, OsString};
use std::os::unix::ffi::{OsStrExt, OsStringExt};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// What an existing output holds before a failing run; it must survive.
const PREVIOUS: &[u8] = b"previous output, must survive\n";

fn sample(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("samples")
        .join(name)
}

/// A fresh folder for one test, holding an existing `out.svg`, `out.png`
/// and `out.gif` (the outputs the failing commands name).
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("linemorph-bad-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for out in ["out.svg", "out.png", "out.gif"] {
        std::fs::write(dir.join(out), PREVIOUS).unwrap();
    }
    dir
}

/// Every file under `dir` with its bytes (folders as empty entries marked
/// by a trailing `/`).
fn snapshot(dir: &Path) -> BTreeMap<OsString, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, into: &mut BTreeMap<OsString, Vec<u8>>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            let rel = p.strip_prefix(root).unwrap().as_os_str().to_os_string();
            if p.is_dir() {
                let mut k = rel;
                k.push("/");
                into.insert(k, Vec::new());
                walk(root, &p, into);
            } else {
                into.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    let mut m = BTreeMap::new();
    walk(dir, dir, &mut m);
    m
}

fn run(dir: &Path, args: &[&OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_linemorph"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("the binary runs")
}

fn os(s: &str) -> &OsStr {
    OsStr::new(s)
}

/// Checks stderr: exactly one line, `linemorph: ` then `prefix` (the file,
/// when the error is about one), containing every needle, and no panic.
fn check_stderr(stderr: &[u8], prefix: &str, needles: &[&str]) -> String {
    let text = String::from_utf8_lossy(stderr).into_owned();
    let line = text.strip_suffix('\n').unwrap_or(&text);
    assert!(!line.is_empty(), "nothing on stderr");
    assert!(
        !line.contains('\n'),
        "more than one line on stderr:\n{text}"
    );
    assert!(
        line.starts_with(&format!("linemorph: {prefix}")),
        "stderr does not start with `linemorph: {prefix}`: {line}"
    );
    assert!(!line.contains("panicked"), "{line}");
    assert!(!line.contains("internal error"), "{line}");
    for n in needles {
        assert!(line.contains(n), "`{n}` missing from: {line}");
    }
    line.to_string()
}

/// Runs a command that must fail with `code`, its one line on stderr
/// starting with `prefix` and containing `needles`, leaving `dir` exactly as
/// it was (no output, no temporary, the existing outputs unchanged).
fn refused(dir: &Path, args: &[&OsStr], code: i32, prefix: &str, needles: &[&str]) -> String {
    let before = snapshot(dir);
    let out = run(dir, args);
    let line = check_stderr(&out.stderr, prefix, needles);
    assert_eq!(
        out.status.code(),
        Some(code),
        "exit code of {args:?}; stderr: {line}"
    );
    assert!(out.stdout.is_empty(), "stdout: {:?}", out.stdout);
    let after = snapshot(dir);
    assert_eq!(
        before.keys().collect::<Vec<_>>(),
        after.keys().collect::<Vec<_>>(),
        "files appeared or vanished"
    );
    assert!(before == after, "a file changed");
    line
}

/// `refused` for `portrait PHOTO -o out.svg` (and `-o out.png`).
fn portrait_refused(dir: &Path, photo: &OsStr, code: i32, needles: &[&str]) {
    let prefix = format!("{}: ", Path::new(photo).display());
    for out in ["out.svg", "out.png"] {
        refused(
            dir,
            &[os("portrait"), photo, os("-o"), os(out)],
            code,
            &prefix,
            needles,
        );
    }
}

// ----- hand-made PNG -------------------------------------------------------

/// CRC-32 (IEEE, reflected, as PNG uses), bit by bit.
fn crc32(data: &[u8]) -> u32 {
    let mut crc = 0xFFFF_FFFFu32;
    for &b in data {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

fn chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
    out.extend_from_slice(&(data.len() as u32).to_be_bytes());
    let mut body = kind.to_vec();
    body.extend_from_slice(data);
    out.extend_from_slice(&body);
    out.extend_from_slice(&crc32(&body).to_be_bytes());
}

/// A PNG whose IHDR declares `w`×`h` RGB8, with one small IDAT (a zlib
/// stream of one stored block of zeros) and IEND: a valid header over far
/// too little data.
fn png_header_only(w: u32, h: u32) -> Vec<u8> {
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = Vec::new();
    ihdr.extend_from_slice(&w.to_be_bytes());
    ihdr.extend_from_slice(&h.to_be_bytes());
    ihdr.extend_from_slice(&[8, 2, 0, 0, 0]); // 8-bit RGB, deflate, no filter/interlace
    chunk(&mut png, b"IHDR", &ihdr);
    // zlib: header 78 01, stored final block of 16 zero bytes, Adler-32 of them (1).
    let mut idat = vec![0x78, 0x01, 0x01, 16, 0, !16u8, 0xFF];
    idat.extend_from_slice(&[0; 16]);
    idat.extend_from_slice(&1u32.to_be_bytes());
    chunk(&mut png, b"IDAT", &idat);
    chunk(&mut png, b"IEND", &[]);
    png
}

#[test]
fn crc32_matches_the_png_specification() {
    // The CRC of an IEND chunk, as in every PNG file.
    assert_eq!(crc32(b"IEND"), 0xAE42_6082);
    assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
}

fn write_png(path: &Path, img: &image::RgbImage) {
    img.save_with_format(path, image::ImageFormat::Png).unwrap();
}

// ----- the photo -----------------------------------------------------------

#[test]
fn empty_file() {
    let dir = scratch("empty");
    std::fs::write(dir.join("empty.png"), b"").unwrap();
    std::fs::write(dir.join("empty.jpg"), b"").unwrap();
    portrait_refused(&dir, os("empty.png"), 1, &["the file is empty"]);
    portrait_refused(&dir, os("empty.jpg"), 1, &["the file is empty"]);
}

#[test]
fn truncated_jpeg() {
    let dir = scratch("truncjpg");
    let jpg = std::fs::read(sample("grace_hopper.jpg")).unwrap();
    // Mid-scan, just before the end marker, and inside the headers.
    for (i, cut) in [jpg.len() / 2, jpg.len() - 2, 600, 40]
        .into_iter()
        .enumerate()
    {
        let name = format!("cut{i}.jpg");
        std::fs::write(dir.join(&name), &jpg[..cut]).unwrap();
        portrait_refused(&dir, os(&name), 1, &[]);
    }
    portrait_refused(&dir, os("cut0.jpg"), 1, &["truncated"]);
}

#[test]
fn truncated_png() {
    let dir = scratch("truncpng");
    let png = std::fs::read(sample("woman_smile.png")).unwrap();
    for (i, cut) in [png.len() / 2, 100, 30, 9].into_iter().enumerate() {
        let name = format!("cut{i}.png");
        std::fs::write(dir.join(&name), &png[..cut]).unwrap();
        portrait_refused(&dir, os(&name), 1, &[]);
    }
    portrait_refused(&dir, os("cut0.png"), 1, &["truncated"]);
}

#[test]
fn text_file_named_png() {
    let dir = scratch("text");
    std::fs::write(dir.join("notes.png"), "this is not a picture\n").unwrap();
    portrait_refused(
        &dir,
        os("notes.png"),
        1,
        &["not a JPEG, PNG, WebP, BMP, TIFF or GIF"],
    );
}

#[test]
fn zero_by_zero_png() {
    // The image crate will not encode 0×0; the header is written by hand.
    let dir = scratch("zero");
    std::fs::write(dir.join("zero.png"), png_header_only(0, 0)).unwrap();
    portrait_refused(&dir, os("zero.png"), 1, &["0×0", "32×32"]);
}

#[test]
fn one_by_one_png() {
    let dir = scratch("one");
    write_png(
        &dir.join("one.png"),
        &image::RgbImage::from_pixel(1, 1, image::Rgb([128, 128, 128])),
    );
    portrait_refused(&dir, os("one.png"), 1, &["1×1", "32×32"]);
}

#[test]
fn png_header_declaring_100000_by_100000() {
    let dir = scratch("huge");
    std::fs::write(dir.join("huge.png"), png_header_only(100_000, 100_000)).unwrap();
    let t = std::time::Instant::now();
    // Each limit in turn, each refused from the header alone.
    let p = "huge.png: ";
    let base = [os("portrait"), os("huge.png"), os("-o"), os("out.png")];
    refused(&dir, &base, 1, p, &["100000×100000", "16384", "--max-side"]);
    // A side of 100000 is past the flag's ceiling: a usage error.
    let mut a = base.to_vec();
    a.extend([os("--max-side"), os("100000")]);
    refused(&dir, &a, 2, "", &["--max-side", "at most 65535"]);
    // Within the ceilings, each limit in turn: 30000×30000 is 900
    // megapixels, 2.5 GiB of RGB.
    std::fs::write(dir.join("big.png"), png_header_only(30_000, 30_000)).unwrap();
    let mut a = [os("portrait"), os("big.png"), os("-o"), os("out.png")].to_vec();
    a.extend([os("--max-side"), os("30000")]);
    refused(&dir, &a, 1, "big.png: ", &["30000×30000", "--max-pixels"]);
    a.extend([os("--max-pixels"), os("900000000")]);
    refused(
        &dir,
        &a,
        1,
        "big.png: ",
        &["30000×30000", "MiB", "--max-alloc"],
    );
    // The other commands that read a photo.
    for cmd in [
        vec!["regions", "huge.png", "-o", "out.png"],
        vec!["edges", "huge.png", "--window", "LE", "-o", "out.png"],
    ] {
        let cmd: Vec<&OsStr> = cmd.into_iter().map(os).collect();
        refused(&dir, &cmd, 1, p, &["100000×100000", "--max-side"]);
    }
    let smile = sample("woman_smile.png");
    refused(
        &dir,
        &[
            os("animate"),
            os("huge.png"),
            smile.as_os_str(),
            os("-k"),
            os("2"),
            os("-o"),
            os("out.svg"),
        ],
        1,
        p,
        // The limits reach animate as they reach portrait, flags named.
        &["100000×100000", "--max-side"],
    );
    refused(
        &dir,
        &[
            os("morph"),
            os("huge.png"),
            smile.as_os_str(),
            os("-o"),
            os("out.svg"),
        ],
        1,
        p,
        &["100000×100000", "--max-side"],
    );
    assert!(
        t.elapsed().as_secs() < 30,
        "refusing from the header should be instant"
    );
}

#[test]
fn jpeg_header_declaring_60000_by_60000() {
    // A real 40×40 JPEG whose frame header (SOF0) is patched to 60000×60000.
    let dir = scratch("hugejpg");
    let mut jpg = Vec::new();
    image::RgbImage::from_pixel(40, 40, image::Rgb([200, 150, 100]))
        .write_to(
            &mut std::io::Cursor::new(&mut jpg),
            image::ImageFormat::Jpeg,
        )
        .unwrap();
    let sof = jpg
        .windows(2)
        .position(|w| w == [0xFF, 0xC0])
        .expect("a baseline frame header");
    let side = 60_000u16.to_be_bytes();
    jpg[sof + 5..sof + 7].copy_from_slice(&side); // height
    jpg[sof + 7..sof + 9].copy_from_slice(&side); // width
    std::fs::write(dir.join("huge.jpg"), &jpg).unwrap();
    portrait_refused(
        &dir,
        os("huge.jpg"),
        1,
        &["60000×60000", "16384", "--max-side"],
    );
}

#[test]
fn limit_flags_apply_to_real_photos() {
    let dir = scratch("limits");
    let photo = sample("woman_smile.png"); // 640×360
    let p = format!("{}: ", photo.display());
    let with = |flags: &[&'static str]| {
        let mut a = vec![os("portrait"), photo.as_os_str(), os("-o"), os("out.svg")];
        a.extend(flags.iter().map(|f| os(f)));
        a
    };
    refused(
        &dir,
        &with(&["--max-pixels", "230000"]),
        1,
        &p,
        &["640×360", "230000 pixels", "--max-pixels"],
    );
    refused(
        &dir,
        &with(&["--max-side", "600"]),
        1,
        &p,
        &["640×360", "600 pixels", "--max-side"],
    );
    // A 1024×1024 photo needs 3 MiB: over a 2 MiB limit, and the file itself
    // is read under the limit too.
    write_png(
        &dir.join("big.png"),
        &image::RgbImage::from_fn(1024, 1024, |x, y| image::Rgb([x as u8, y as u8, 7])),
    );
    refused(
        &dir,
        &[
            os("portrait"),
            os("big.png"),
            os("-o"),
            os("out.svg"),
            os("--max-alloc"),
            os("2"),
        ],
        1,
        "big.png: ",
        &["MiB", "--max-alloc"],
    );
    // A file larger than any photo within the pixel limit could be (8 bytes
    // a pixel, plus 16 MiB of metadata) is refused from its size, without
    // being read whole, and the message names the flag to raise.
    std::fs::write(dir.join("huge.jpg"), vec![0u8; 18 << 20]).unwrap();
    refused(
        &dir,
        &[
            os("portrait"),
            os("huge.jpg"),
            os("-o"),
            os("out.svg"),
            os("--max-pixels"),
            os("1000"),
        ],
        1,
        "huge.jpg: ",
        &["the file is larger than", "17 MiB", "--max-pixels"],
    );
    std::fs::remove_file(dir.join("huge.jpg")).unwrap();
    // Bad limit values are usage errors.
    for bad in [
        ["--max-pixels", "0"],
        ["--max-side", "abc"],
        ["--max-alloc", "1.5"],
        // Each limit has a ceiling, so sizes stay inside their integer types.
        ["--max-pixels", "1000000001"],
        ["--max-side", "65536"],
        ["--max-alloc", "65537"],
        ["--max-svg-size", "1025"],
    ] {
        let mut a = with(&[]);
        a.push(os(bad[0]));
        a.push(os(bad[1]));
        refused(&dir, &a, 2, "", &[bad[0]]);
    }
    // Within the limits the photo renders.
    let out = run(
        &dir,
        &with(&["--max-pixels", "230400", "--max-side", "640"]),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

// ----- paths ---------------------------------------------------------------

#[test]
fn missing_photo() {
    let dir = scratch("missing");
    portrait_refused(&dir, os("no-such-photo.jpg"), 1, &["cannot read"]);
    portrait_refused(&dir, os("no-such-folder/photo.png"), 1, &["cannot read"]);
    // A folder is not a photo.
    std::fs::create_dir(dir.join("folder.png")).unwrap();
    portrait_refused(&dir, os("folder.png"), 1, &["folder"]);
}

#[test]
fn non_utf8_paths_work() {
    let dir = scratch("nonutf8");
    let photo = OsStr::from_bytes(b"ph\xffoto.png");
    let output = OsStr::from_bytes(b"\xffportrait.svg");
    std::fs::copy(sample("woman_smile.png"), dir.join(photo)).unwrap();
    let out = run(&dir, &[os("portrait"), photo, os("-o"), output]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let svg = std::fs::read(dir.join(output)).unwrap();
    assert!(svg.starts_with(b"<svg") && svg.trim_ascii_end().ends_with(b"</svg>"));
    let names: Vec<Vec<u8>> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_vec())
        .collect();
    assert!(
        !names.iter().any(|n| n.windows(5).any(|w| w == b".tmp-")),
        "a temporary was left: {names:?}"
    );
    // A missing non-UTF-8 path fails cleanly, naming it (lossily).
    let missing = OsStr::from_bytes(b"gone\xfe.png");
    refused(
        &dir,
        &[os("portrait"), missing, os("-o"), os("out.svg")],
        1,
        "gone\u{FFFD}.png: ",
        &["cannot read"],
    );
}

#[test]
fn unwritable_output_location() {
    // Under a regular file: fails for root too, unlike a 0o555 folder.
    let dir = scratch("unwritable");
    std::fs::write(dir.join("somefile.txt"), "a file, not a folder\n").unwrap();
    let photo = sample("woman_smile.png");
    let p = photo.as_os_str();
    for (args, prefix, needle) in [
        (
            vec![os("portrait"), p, os("-o"), os("somefile.txt/out.png")],
            "somefile.txt/out.png: ",
            "somefile.txt is not a folder",
        ),
        (
            vec![os("portrait"), p, os("-o"), os("no-folder/out.svg")],
            "no-folder/out.svg: ",
            "does not exist",
        ),
        (
            vec![os("regions"), p, os("-o"), os("somefile.txt/r.png")],
            "somefile.txt/r.png: ",
            "not a folder",
        ),
        (
            vec![
                os("animate"),
                p,
                p,
                os("-k"),
                os("2"),
                os("-o"),
                os("somefile.txt/out.gif"),
            ],
            "somefile.txt/out.gif: ",
            "not a folder",
        ),
        (
            vec![
                os("animate"),
                p,
                p,
                os("-k"),
                os("2"),
                os("-o"),
                os("somefile.txt/frames/"),
            ],
            "somefile.txt/frames/: ",
            "not a folder",
        ),
        // A second output that cannot be written: refused before the
        // first is written, so the existing out.svg / out.gif survive.
        (
            vec![
                os("portrait"),
                p,
                os("-o"),
                os("out.svg"),
                os("--flrec"),
                os("somefile.txt/rec.json"),
            ],
            "somefile.txt/rec.json: ",
            "not a folder",
        ),
        (
            vec![
                os("animate"),
                p,
                p,
                os("-k"),
                os("2"),
                os("-o"),
                os("out.gif"),
                os("--correspondences"),
                os("no-folder/c.json"),
            ],
            "no-folder/c.json: ",
            "does not exist",
        ),
    ] {
        refused(&dir, &args, 1, prefix, &["cannot write", needle]);
    }
    // An output that is an existing folder.
    std::fs::create_dir(dir.join("taken.svg")).unwrap();
    refused(
        &dir,
        &[os("portrait"), p, os("-o"), os("taken.svg")],
        1,
        "taken.svg: ",
        &["cannot write", "folder"],
    );
}

#[test]
fn output_equal_to_an_input() {
    let dir = scratch("same");
    std::fs::copy(sample("woman_smile.png"), dir.join("photo.png")).unwrap();
    for (args, prefix) in [
        (
            vec!["portrait", "photo.png", "-o", "photo.png"],
            "photo.png: ",
        ),
        (
            vec!["portrait", "photo.png", "-o", "./photo.png"],
            "./photo.png: ",
        ),
        (
            vec![
                "portrait",
                "photo.png",
                "-o",
                "out.svg",
                "--flrec",
                "photo.png",
            ],
            "photo.png: ",
        ),
        (
            vec!["regions", "photo.png", "-o", "photo.png"],
            "photo.png: ",
        ),
    ] {
        let args: Vec<&OsStr> = args.into_iter().map(os).collect();
        refused(&dir, &args, 2, prefix, &["over an input"]);
    }
}

// ----- style files ---------------------------------------------------------

fn style_refused(name: &str, files: &[(&str, &str)], needles: &[&str]) {
    let dir = scratch(name);
    for (f, text) in files {
        std::fs::write(dir.join(f), text).unwrap();
    }
    let photo = sample("grace_hopper.jpg");
    let style = files[0].0;
    refused(
        &dir,
        &[
            os("portrait"),
            photo.as_os_str(),
            os("--style"),
            os(style),
            os("-o"),
            os("out.svg"),
        ],
        1,
        &format!("{style}: "),
        needles,
    );
}

#[test]
fn style_with_a_misspelt_key() {
    style_refused(
        "style-typo",
        &[("typo.toml", "[detail]\nwidht = 1.0\n")],
        &["line 2", "widht", "did you mean `width`"],
    );
}

#[test]
fn style_with_a_bad_colour() {
    style_refused(
        "style-colour",
        &[("colour.toml", "[detail]\ncolor = \"#12345g\"\n")],
        &["line 2", "#rrggbb"],
    );
}

#[test]
fn style_with_a_negative_width() {
    style_refused(
        "style-width",
        &[("width.toml", "[detail]\nwidth = -1.0\n")],
        &["line 2", "width", "-1"],
    );
}

#[test]
fn style_extends_cycle() {
    style_refused(
        "style-cycle",
        &[
            ("a.toml", "extends = \"b.toml\"\n"),
            ("b.toml", "extends = \"a.toml\"\n"),
        ],
        &["cycle"],
    );
}

#[test]
fn style_that_does_not_exist() {
    let dir = scratch("style-none");
    refused(
        &dir,
        &[
            os("portrait"),
            sample("grace_hopper.jpg").as_os_str(),
            os("--style"),
            os("nosuch.toml"),
            os("-o"),
            os("out.svg"),
        ],
        2,
        "",
        &["no style", "nosuch.toml"],
    );
}

// ----- regions files -------------------------------------------------------

/// The regions file of grace_hopper.jpg (512×600), as detection lays it
/// out, with window `i` replaced.
fn regions_json(window: Option<(usize, &str)>) -> String {
    let mut windows = [
        r#"{"name":"LE","x":263,"y":156,"w":93,"h":64}"#,
        r#"{"name":"RE","x":172,"y":159,"w":93,"h":64}"#,
        r#"{"name":"LC","x":292,"y":217,"w":81,"h":72}"#,
        r#"{"name":"RC","x":177,"y":217,"w":81,"h":72}"#,
        r#"{"name":"FH","x":199,"y":94,"w":152,"h":59}"#,
    ];
    if let Some((i, w)) = window {
        windows[i] = w;
    }
    format!(
        r#"{{"width":512,"height":600,"face":{{"x":169,"y":111,"w":212,"h":212}},"windows":[{}]}}"#,
        windows.join(",")
    )
}

fn regions_refused(name: &str, text: &str, needles: &[&str]) {
    let dir = scratch(name);
    std::fs::write(dir.join("r.json"), text).unwrap();
    let photo = sample("grace_hopper.jpg");
    refused(
        &dir,
        &[
            os("portrait"),
            photo.as_os_str(),
            os("--regions"),
            os("r.json"),
            os("-o"),
            os("out.svg"),
        ],
        1,
        "r.json: ",
        needles,
    );
}

/// A regions file that parses is what the portrait is analysed with: moved
/// 270 px down from where the face is, onto the uniform (clear of every
/// detected box), the record holds those windows and its lines lie in them.
/// The uniform has few long lines, so all are kept.
#[test]
fn regions_file_that_parses_is_accepted() {
    let dir = scratch("regions-ok");
    let text = regions_json(None);
    let mut moved: serde_json::Value = serde_json::from_str(&text).unwrap();
    let down = |r: &mut serde_json::Value| r["y"] = (r["y"].as_u64().unwrap() + 270).into();
    down(&mut moved["face"]);
    for w in moved["windows"].as_array_mut().unwrap() {
        down(w);
    }
    std::fs::write(dir.join("r.json"), moved.to_string()).unwrap();
    let out = run(
        &dir,
        &[
            os("portrait"),
            sample("grace_hopper.jpg").as_os_str(),
            os("--regions"),
            os("r.json"),
            os("--flrec"),
            os("rec.json"),
            os("--min-length"),
            os("0"),
            os("-o"),
            os("new.svg"),
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rec: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("rec.json")).unwrap()).unwrap();
    assert_eq!(rec["windows"], moved["windows"]);
    common::assert_lines_inside(&rec, &common::boxes(&moved), None);
}

#[test]
fn regions_malformed_json() {
    regions_refused(
        "regions-bad",
        &regions_json(None)[..40],
        &["bad regions file"],
    );
}

#[test]
fn regions_window_outside_the_photo() {
    regions_refused(
        "regions-outside",
        &regions_json(Some((0, r#"{"name":"LE","x":500,"y":156,"w":93,"h":64}"#))),
        &["bad regions file", "LE", "outside"],
    );
}

#[test]
fn regions_zero_size_window() {
    regions_refused(
        "regions-empty",
        &regions_json(Some((1, r#"{"name":"RE","x":172,"y":159,"w":0,"h":64}"#))),
        &["bad regions file", "RE", "empty"],
    );
}

// ----- animate -------------------------------------------------------------

fn animate_refused(name: &str, a: &str, b: &str, flags: &[&str], needles: &[&str]) {
    let dir = scratch(name);
    let (a, b) = (sample(a), sample(b));
    for out in ["out.svg", "out.gif"] {
        let mut args = vec![os("animate"), a.as_os_str(), b.as_os_str()];
        args.extend(flags.iter().map(|f| os(f)));
        args.extend([os("-o"), os(out)]);
        refused(&dir, &args, 2, "", needles);
    }
}

#[test]
fn animate_no_align_with_different_sizes() {
    animate_refused(
        "animate-sizes",
        "grace_hopper.jpg",
        "woman_smile.png",
        &["--no-align", "-k", "2"],
        &["--no-align", "same size", "512×600", "640×360"],
    );
}

#[test]
fn animate_zero_steps() {
    animate_refused(
        "animate-k0",
        "woman_crying.png",
        "woman_smile.png",
        &["-k", "0"],
        &["-k must be within 1..=1000", "got 0"],
    );
}

#[test]
fn animate_a_million_steps() {
    animate_refused(
        "animate-kbig",
        "woman_crying.png",
        "woman_smile.png",
        &["-k", "1000000"],
        &["-k must be within 1..=1000"],
    );
}

#[test]
fn animate_zero_fps() {
    animate_refused(
        "animate-fps0",
        "woman_crying.png",
        "woman_smile.png",
        &["-k", "2", "--fps", "0"],
        &["--fps"],
    );
}

// ----- usage ---------------------------------------------------------------

#[test]
fn usage_errors_are_one_line_too() {
    let dir = scratch("usage");
    let photo = sample("woman_smile.png");
    let p = photo.as_os_str();
    refused(&dir, &[os("portrait"), p], 2, "", &["--output"]);
    refused(&dir, &[], 2, "", &["no command"]);
    refused(
        &dir,
        &[os("portrait"), p, os("-o"), os("out.svg"), os("--bogus")],
        2,
        "",
        &["--bogus"],
    );
    refused(
        &dir,
        &[
            os("portrait"),
            p,
            os("-o"),
            os("out.svg"),
            os("--zoom"),
            os("x"),
        ],
        2,
        "",
        &["--zoom"],
    );
    refused(
        &dir,
        &[os("portrait"), p, os("-o"), os("out.bmp")],
        2,
        "out.bmp: ",
        &["unknown output type"],
    );
}

// ----- degenerate photos that succeed --------------------------------------

/// Renders `photo` into `name` and returns the output and stderr.
fn render(dir: &Path, photo: &str, name: &str, flags: &[&str]) -> (Vec<u8>, String) {
    let mut args = vec![os("portrait"), os(photo), os("-o"), os(name)];
    args.extend(flags.iter().map(|f| os(f)));
    let out = run(dir, &args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{photo} -> {name}: {stderr}");
    (std::fs::read(dir.join(name)).unwrap(), stderr)
}

fn dark_fraction(png: &[u8]) -> f64 {
    let img = image::load_from_memory(png).unwrap().into_luma8();
    assert_eq!(img.dimensions(), (64, 64));
    img.pixels().filter(|p| p.0[0] < 128).count() as f64 / (64.0 * 64.0)
}

/// An all-white and an all-black photo: Otsu has one grey level, there is
/// no face. Both are valid portraits, with a warning about the face: blank
/// paper for white; for black everything is ink, which a filled style
/// shows and an outline style does not (the photo's edge is not a contour).
#[test]
fn uniform_photos_give_blank_or_solid_portraits_with_a_warning() {
    let dir = scratch("uniform");
    for (name, v) in [("white.png", 255u8), ("black.png", 0u8)] {
        write_png(
            &dir.join(name),
            &image::RgbImage::from_pixel(64, 64, image::Rgb([v, v, v])),
        );
    }
    for photo in ["white.png", "black.png"] {
        let (svg, err) = render(&dir, photo, "p.svg", &[]);
        check_stderr(err.as_bytes(), &format!("{photo}: "), &["no face found"]);
        let svg = String::from_utf8(svg).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains(r#"viewBox="0 0 64 64""#), "{svg}");
        let (png, _) = render(&dir, photo, "p.png", &[]);
        assert_eq!(dark_fraction(&png), 0.0, "{photo}: line-drawing is blank");
    }
    let (png, _) = render(&dir, "white.png", "t.png", &["--no-details"]);
    assert_eq!(dark_fraction(&png), 0.0, "white: no ink");
    let (png, _) = render(&dir, "black.png", "t.png", &["--no-details"]);
    assert_eq!(dark_fraction(&png), 1.0, "black: all ink");
    let (png, _) = render(&dir, "black.png", "t.png", &["--style", "two-tone"]);
    assert!(dark_fraction(&png) > 0.95, "black, two-tone: solid ink");
}

/// Runs the binary in `dir` with its stdout and stderr pipes closed at once
/// (`linemorph … 2>&1 | head -0`): a message it cannot print must not stop
/// the job, nor hang it. Waits at most a minute.
fn run_unread(dir: &Path, args: &[&str]) -> std::process::ExitStatus {
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_linemorph"))
        .current_dir(dir)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    drop(child.stdout.take());
    drop(child.stderr.take());
    for _ in 0..600 {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let _ = child.kill();
    panic!("{args:?} still runs a minute after its output pipes closed");
}

/// A warning (no face in a white photo) and a listing, with nobody reading:
/// the portrait is written and both exit 0. A panic while reporting used
/// to deadlock on the lock its own report took.
#[test]
fn closed_output_pipes_lose_messages_not_work() {
    let dir = scratch("closed-pipes");
    write_png(
        &dir.join("white.png"),
        &image::RgbImage::from_pixel(64, 64, image::Rgb([255, 255, 255])),
    );
    let status = run_unread(&dir, &["portrait", "white.png", "-o", "p.svg"]);
    assert!(status.success(), "{status}");
    let svg = std::fs::read_to_string(dir.join("p.svg")).unwrap();
    assert!(svg.trim_end().ends_with("</svg>"));
    assert!(run_unread(&dir, &["style", "list"]).success());
    let status = run_unread(&dir, &["portrait", "missing.png", "-o", "q.svg"]);
    assert_eq!(status.code(), Some(1), "the error's exit code survives");
}

// ----- determinism ---------------------------------------------------------

#[test]
fn the_same_inputs_give_byte_identical_outputs() {
    let dir = scratch("determinism");
    let photo = sample("grace_hopper.jpg");
    let (a, b) = (sample("woman_crying.png"), sample("woman_smile.png"));
    let twice = |args: &dyn Fn(&str) -> Vec<OsString>, ext: &str| {
        let outs: Vec<Vec<u8>> = ["one", "two"]
            .iter()
            .map(|n| {
                let name = format!("{n}.{ext}");
                let out = Command::new(env!("CARGO_BIN_EXE_linemorph"))
                    .current_dir(&dir)
                    .args(args(&name))
                    .output()
                    .unwrap();
                assert!(
                    out.status.success(),
                    "{}",
                    String::from_utf8_lossy(&out.stderr)
                );
                std::fs::read(dir.join(&name)).unwrap()
            })
            .collect();
        assert!(!outs[0].is_empty());
        assert!(outs[0] == outs[1], "two runs differ ({ext})");
    };
    for ext in ["svg", "png"] {
        twice(
            &|out| {
                vec![
                    "portrait".into(),
                    photo.clone().into(),
                    "--style".into(),
                    "pen-and-ink".into(),
                    "-o".into(),
                    out.into(),
                ]
            },
            ext,
        );
    }
    for ext in ["svg", "gif"] {
        twice(
            &|out| {
                vec![
                    "animate".into(),
                    a.clone().into(),
                    b.clone().into(),
                    "-k".into(),
                    "3".into(),
                    "-o".into(),
                    out.into(),
                ]
            },
            ext,
        );
    }
}

// SVG line art as input

/// Writes `text` as `name` in `dir`, returning the name.
fn put<'a>(dir: &Path, name: &'a str, text: &str) -> &'a str {
    std::fs::write(dir.join(name), text).unwrap();
    name
}

#[test]
fn svg_that_is_malformed() {
    let dir = scratch("svg-malformed");
    let f = put(
        &dir,
        "broken.svg",
        r#"<svg xmlns="http://www.w3.org/2000/svg"><g></svg>"#,
    );
    portrait_refused(&dir, os(f), 1, &["not well-formed XML", "at 1:44"]);
    let f = put(&dir, "page.svg", "<html><body/></html>");
    portrait_refused(&dir, os(f), 1, &["root element is <html>, not <svg>"]);
    let f = put(
        &dir,
        "nosize.svg",
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="0" height="10"/>"#,
    );
    portrait_refused(&dir, os(f), 1, &["no usable size"]);
    // Sniffed by content under a photo's name, and refused as SVG.
    let f = put(&dir, "drawing.png", "  <svg");
    portrait_refused(&dir, os(f), 1, &["not well-formed XML"]);
}

#[test]
fn flrec_with_line_art() {
    let dir = scratch("svg-flrec");
    let f = put(
        &dir,
        "art.svg",
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="64" height="64"><path d="M8 32H56" stroke="black"/></svg>"#,
    );
    refused(
        &dir,
        &[
            os("portrait"),
            os(f),
            os("-o"),
            os("out.svg"),
            os("--flrec"),
            os("r.json"),
        ],
        2,
        "r.json: ",
        &["line art has no feature-line record; --flrec needs a photo"],
    );
}

#[test]
fn svg_nested_10000_deep() {
    let dir = scratch("svg-deep");
    let n = 10_000;
    let text = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="64" height="64">{}<rect width="9" height="9"/>{}</svg>"#,
        "<g>".repeat(n),
        "</g>".repeat(n)
    );
    let f = put(&dir, "deep.svg", &text);
    portrait_refused(&dir, os(f), 1, &["nests elements more than 256 deep"]);
    let line = refused(
        &dir,
        &[
            os("portrait"),
            os(f),
            os("-o"),
            os("out.svg"),
            os("--max-svg-depth"),
            os("100"),
        ],
        1,
        "deep.svg: ",
        &["more than 100 deep"],
    );
    assert!(line.contains("--max-svg-depth"), "{line}");
}

#[test]
fn svg_over_the_size_and_node_limits() {
    let dir = scratch("svg-limits");
    let rects = "<rect width=\"1\" height=\"1\"/>".repeat(2000);
    let text =
        format!(r#"<svg xmlns="http://www.w3.org/2000/svg" width="64" height="64">{rects}</svg>"#);
    let f = put(&dir, "many.svg", &text);
    refused(
        &dir,
        &[
            os("portrait"),
            os(f),
            os("-o"),
            os("out.svg"),
            os("--max-svg-nodes"),
            os("1000"),
        ],
        1,
        "many.svg: ",
        &["more than 1000 XML nodes", "--max-svg-nodes"],
    );
    let big = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="64" height="64"><!--{}--></svg>"#,
        "x".repeat(1 << 20)
    );
    let f = put(&dir, "big.svg", &big);
    refused(
        &dir,
        &[
            os("portrait"),
            os(f),
            os("-o"),
            os("out.svg"),
            os("--max-svg-size"),
            os("1"),
        ],
        1,
        "big.svg: ",
        &["larger than the limit of 1 MiB", "--max-svg-size"],
    );
    let f = put(
        &dir,
        "huge.svg",
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="100000" height="100000"/>"#,
    );
    portrait_refused(
        &dir,
        os(f),
        1,
        &["100000×100000", "longest side accepted is 16384"],
    );
    let bomb = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/use-bomb.svg"),
    )
    .unwrap();
    let f = put(&dir, "bomb.svg", &bomb);
    portrait_refused(
        &dir,
        os(f),
        1,
        &[
            "once its references",
            "the most accepted is 1000000",
            "--max-svg-nodes",
        ],
    );
    let f = put(
        &dir,
        "tile.svg",
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="64" height="64"><defs><pattern id="p" width="100000" height="100000" patternUnits="userSpaceOnUse"><rect width="1" height="1"/></pattern></defs><rect width="64" height="64" fill="url(#p)"/></svg>"#,
    );
    portrait_refused(
        &dir,
        os(f),
        1,
        &[
            "pattern whose tile would be drawn at 100000×100000 pixels",
            "16384 pixels a side",
        ],
    );
    // 2000 translucent full-canvas layers: minutes to draw, refused.
    let layers = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="1024" height="1024">{}</svg>"#,
        r#"<rect width="1024" height="1024" fill="gray" opacity="0.5"/>"#.repeat(2000)
    );
    let f = put(&dir, "layers.svg", &layers);
    portrait_refused(
        &dir,
        os(f),
        1,
        &["4000 times its canvas", "the most drawn is 64 times"],
    );
    // A bug inside usvg (an overflow in its mask arithmetic), caught.
    let f = put(
        &dir,
        "mask.svg",
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="64" height="64"><mask id="m" width="1e38" height="1e38"><circle r="24.5"/></mask><rect width="90" height="90" mask="url(#m)"/></svg>"#,
    );
    portrait_refused(&dir, os(f), 1, &["the SVG renderer failed converting it"]);
    let f = put(
        &dir,
        "far.svg",
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="64" height="64"><circle r="1e10"/></svg>"#,
    );
    portrait_refused(
        &dir,
        os(f),
        1,
        &["reaching 10000000000 px", "most drawn is 1000000 px"],
    );
    let f = put(
        &dir,
        "tiny.svg",
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="8" height="8"/>"#,
    );
    portrait_refused(&dir, os(f), 1, &["at least 32×32"]);
    let f = put(
        &dir,
        "dtd.svg",
        r#"<!DOCTYPE svg [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;">]><svg xmlns="http://www.w3.org/2000/svg" width="64" height="64"><text>&b;</text></svg>"#,
    );
    portrait_refused(&dir, os(f), 1, &["DTD", "remove it"]);
}

#[test]
fn svg_that_references_an_external_file() {
    // The linked image is a black square over the whole drawing: were it
    // read, the portrait would be solid ink. It is not read, a warning says
    // so, and the portrait of the one thin line in the drawing is made.
    let dir = scratch("svg-external");
    let black = image::RgbImage::from_pixel(64, 64, image::Rgb([0, 0, 0]));
    write_png(&dir.join("black.png"), &black);
    let abs = dir.join("black.png");
    let text = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" width="64" height="64">
             <image width="64" height="64" xlink:href="black.png"/>
             <image width="64" height="64" href="{}"/>
             <image width="64" height="64" href="https://example.com/x.png"/>
             <path d="M8 32H56" stroke="black" stroke-width="2"/></svg>"#,
        abs.display()
    );
    put(&dir, "linked.svg", &text);
    let out = run(
        &dir,
        &[os("portrait"), os("linked.svg"), os("-o"), os("out.png")],
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    check_stderr(
        &out.stderr,
        "linked.svg: warning: ",
        &["3 <image> elements not drawn", "not read"],
    );
    let png = std::fs::read(dir.join("out.png")).unwrap();
    let dark = dark_fraction(&png);
    assert!(dark > 0.0 && dark < 0.1, "dark fraction {dark}");
}

#[test]
fn a_second_output_that_cannot_be_written_leaves_the_first_untouched() {
    // The record's path is a folder: found only when it is written, after
    // the portrait is ready. Neither output may change.
    let dir = scratch("staged");
    std::fs::create_dir(dir.join("taken")).unwrap();
    let photo = sample("woman_smile.png");
    let p = photo.as_os_str();
    refused(
        &dir,
        &[
            os("portrait"),
            p,
            os("-o"),
            os("out.svg"),
            os("--flrec"),
            os("taken"),
        ],
        1,
        "taken: ",
        &["cannot write"],
    );
    refused(
        &dir,
        &[
            os("regions"),
            p,
            os("-o"),
            os("out.png"),
            os("--json"),
            os("taken"),
        ],
        1,
        "taken: ",
        &["cannot write"],
    );
    refused(
        &dir,
        &[
            os("animate"),
            p,
            p,
            os("-k"),
            os("2"),
            os("-o"),
            os("out.gif"),
            os("--correspondences"),
            os("taken"),
        ],
        1,
        "taken: ",
        &["cannot write"],
    );
    // Two outputs naming one file are refused before any work, whether it
    // exists or not.
    for name in ["out.svg", "new.svg"] {
        let other = format!("./{name}");
        refused(
            &dir,
            &[
                os("portrait"),
                p,
                os("-o"),
                os(name),
                os("--flrec"),
                os(&other),
            ],
            2,
            &format!("{other}: "),
            &["two outputs name the same file"],
        );
    }
}
