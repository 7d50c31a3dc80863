//! Peak memory of the real binary across the flags that grow its work:
//! every run must stay within a fixed base plus 64 bytes per input pixel
//! (plus 10 bytes per output pixel for raster output, which is drawn whole).
//! The peak is the child's own maximum resident set, from `wait4`, so other
//! tests running beside this one do not count.
#![cfg(target_os = "linux")]

mod common;

use std::path::Path;
use std::process::{Command, Stdio};

use common::{sample, scratch};

/// The binary, the embedded face model and the thread pool.
const BASE_MIB: u64 = 40;
/// The promise, per input pixel.
const PER_INPUT_PIXEL: u64 = 64;
/// A raster output's canvas and encoder, per output pixel.
const PER_OUTPUT_PIXEL: u64 = 10;

/// Runs the binary to completion; its exit status and peak resident set
/// in bytes.
// The child is reaped by `wait4`, which also reports its peak.
#[allow(clippy::zombie_processes)]
fn peak(args: &[&str]) -> (bool, u64) {
    let child = Command::new(env!("CARGO_BIN_EXE_linemorph"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("the binary runs");
    let pid = child.id() as libc::pid_t;
    let mut status = 0;
    // SAFETY: `rusage` is plain data, for which all zeroes is a valid value.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: `pid` is our own child, not yet waited for (`Child` is never
    // waited on: dropping it neither waits nor kills), and both pointers
    // are to live locals.
    let got = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    assert_eq!(got, pid, "wait4 failed");
    let success = libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0;
    // Linux reports ru_maxrss in KiB.
    (success, usage.ru_maxrss as u64 * 1024)
}

/// A sample photo resized to `w × h`, written once into `dir`.
fn photo(dir: &Path, name: &str, from: &str, w: u32, h: u32) -> String {
    let path = dir.join(name);
    let img = image::open(sample(from))
        .expect("the sample decodes")
        .to_rgb8();
    image::imageops::resize(&img, w, h, image::imageops::FilterType::Triangle)
        .save(&path)
        .expect("the photo is written");
    path.to_string_lossy().into_owned()
}

fn check(label: &str, args: &[&str], input_pixels: u64, output_pixels: u64, table: &mut String) {
    let (ok, bytes) = peak(args);
    assert!(ok, "{label}: linemorph {args:?} failed");
    let bound =
        BASE_MIB * 1024 * 1024 + PER_INPUT_PIXEL * input_pixels + PER_OUTPUT_PIXEL * output_pixels;
    table.push_str(&format!(
        "{label:<48} {:>6} MiB (bound {:>4} MiB, {:.0} B per input pixel)\n",
        bytes >> 20,
        bound >> 20,
        bytes as f64 / input_pixels as f64
    ));
    assert!(
        bytes <= bound,
        "{label}: peak {} MiB over the bound {} MiB\n{table}",
        bytes >> 20,
        bound >> 20
    );
}

#[test]
fn peak_memory_stays_within_64_bytes_per_input_pixel() {
    let dir = scratch("memory");
    let (w, h) = (2048u32, 2400u32);
    let big = photo(&dir, "big.png", "grace_hopper.jpg", w, h);
    let n = w as u64 * h as u64;
    let svg = dir.join("out.svg").to_string_lossy().into_owned();
    let png = dir.join("out.png").to_string_lossy().into_owned();
    let mut table = String::new();
    let whole_face = format!("0,0,{w},{h}");
    // The densest hatching a style may ask for.
    let dense = dir.join("dense.toml");
    std::fs::write(
        &dense,
        "name = \"dense\"\nextends = \"pen-and-ink\"\n[hatch]\nspacing = 1.0\n",
    )
    .expect("the style is written");
    let dense = dense.to_string_lossy().into_owned();
    let runs: [(&str, Vec<&str>, u64); 6] = [
        ("portrait", vec!["portrait", &big, "-o", &svg], 0),
        (
            // The windows of a whole-photo face, enlarged 8×, were 1 GB.
            "portrait --face (whole photo) --enlarge 8",
            vec![
                "portrait",
                &big,
                "--face",
                &whole_face,
                "--enlarge",
                "8",
                "-o",
                &svg,
            ],
            0,
        ),
        (
            "portrait --zoom 4",
            vec!["portrait", &big, "--zoom", "4", "-o", &svg],
            0,
        ),
        (
            "portrait -s pen-and-ink",
            vec!["portrait", &big, "-s", "pen-and-ink", "-o", &svg],
            0,
        ),
        (
            "portrait -s (pen-and-ink, hatch spacing 1 px)",
            vec!["portrait", &big, "-s", &dense, "-o", &svg],
            0,
        ),
        (
            "portrait --scale 2 (PNG)",
            vec!["portrait", &big, "--scale", "2", "-o", &png],
            4 * n,
        ),
    ];
    for (label, args, out_px) in &runs {
        check(label, args, n, *out_px, &mut table);
    }

    // An animation: two photos of 1024 × 1200 in, 61 frames of the same
    // size out, drawn one at a time per thread.
    let (aw, ah) = (1024u32, 1200u32);
    let a = photo(&dir, "a.png", "woman_sad.png", aw, ah);
    let b = photo(&dir, "b.png", "woman_smile.png", aw, ah);
    let two = 2 * aw as u64 * ah as u64;
    let gif = dir.join("out.gif").to_string_lossy().into_owned();
    let json = dir.join("c.json").to_string_lossy().into_owned();
    check(
        "animate -k 60 -o x.gif --correspondences",
        &[
            "animate",
            &a,
            &b,
            "-k",
            "60",
            "-o",
            &gif,
            "--correspondences",
            &json,
        ],
        two,
        2 * aw as u64 * ah as u64,
        &mut table,
    );
    check(
        "animate -k 60 -o x.svg",
        &["animate", &a, &b, "-k", "60", "-o", &svg],
        two,
        0,
        &mut table,
    );
    println!("{table}");
    let _ = std::fs::remove_dir_all(&dir);
}
