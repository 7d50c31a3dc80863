//! Helpers shared by the integration tests: the bundled samples, scratch
//! folders, and running the real binary.

// Each test binary uses its own subset.
#![allow(dead_code)]

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

/// A bundled sample photo.
pub fn sample(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("samples")
        .join(name)
}

/// A fresh, empty scratch folder for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("linemorph-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs the binary; whatever the outcome, it must not have panicked.
pub fn linemorph<S: AsRef<OsStr>>(args: &[S]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_linemorph"))
        .args(args)
        .output()
        .expect("the binary runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    out
}

/// Runs the binary and requires success.
pub fn ok<S: AsRef<OsStr>>(args: &[S]) -> Output {
    let out = linemorph(args);
    assert!(
        out.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The number of frames of a GIF file, decoding each.
pub fn gif_frames(path: &Path) -> usize {
    let file = std::fs::File::open(path).unwrap();
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::Indexed);
    let mut dec = opts.read_info(file).unwrap();
    let mut frames = 0;
    while dec.read_next_frame().unwrap().is_some() {
        frames += 1;
    }
    frames
}

/// The face box and the windows of a regions or record JSON, by name, as
/// `[x, y, w, h]`.
pub fn boxes(v: &Value) -> Vec<(String, [f64; 4])> {
    let rect = |r: &Value| ["x", "y", "w", "h"].map(|k| r[k].as_f64().unwrap());
    let mut out: Vec<(String, [f64; 4])> = v["windows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| (w["name"].as_str().unwrap().to_owned(), rect(w)))
        .collect();
    if !v["face"].is_null() {
        out.push(("face".to_owned(), rect(&v["face"])));
    }
    out
}

/// A record has lines in every window, every point of a line lies inside the window of
/// `windows` it names, and every dot inside its window too or, for a
/// freckle (a dot with a radius), inside `freckles`
/// (dots are not checked when that is `None`).
pub fn assert_lines_inside(
    rec: &Value,
    windows: &[(String, [f64; 4])],
    freckles: Option<[f64; 4]>,
) {
    let window = |name: &Value| {
        let name = name.as_str().unwrap();
        windows
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("no window {name}"))
            .1
    };
    let inside =
        |[x, y, w, h]: [f64; 4], px: f64, py: f64| px >= x && py >= y && px < x + w && py < y + h;
    let lines = rec["lines"].as_array().unwrap();
    for w in rec["windows"].as_array().unwrap() {
        assert!(
            lines.iter().any(|l| l["window"] == w["name"]),
            "no line in {w}"
        );
    }
    for line in lines {
        let r = window(&line["window"]);
        for p in line["points"].as_array().unwrap() {
            let (px, py) = (p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
            assert!(
                inside(r, px, py),
                "({px},{py}) outside {} {r:?}",
                line["window"]
            );
        }
    }
    let Some(freckles) = freckles else {
        return;
    };
    for dot in rec["dots"].as_array().into_iter().flatten() {
        let r = window(&dot["window"]);
        let (px, py) = (dot["x"].as_f64().unwrap(), dot["y"].as_f64().unwrap());
        let freckle = dot["r"].as_f64().is_some_and(|r| r > 0.0);
        assert!(
            inside(r, px, py) || (freckle && inside(freckles, px, py)),
            "dot {dot} outside {} {r:?}",
            dot["window"]
        );
    }
}
