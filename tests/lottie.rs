//! Lottie documents and Telegram stickers from the real binary, read back
//! with an independent Lottie reader (velato): they parse, their frame
//! rate, size and in and out points are what the animation says, and both
//! keyframes of every path have one vertex count. Stickers beyond
//! Telegram's limits are refused with a usage error that says what to do.

mod common;

use std::io::Read;
use std::path::Path;

use common::{linemorph, ok, sample, scratch};
use velato::model::{Content, Geometry, Shape};

fn run(args: &[&str]) {
    ok(args);
}

fn size_of(photo: &str) -> (usize, usize) {
    let (w, h) = image::image_dimensions(sample(photo)).unwrap();
    (w as usize, h as usize)
}

/// Every animated path in the shapes, with its keyframes' vertex counts.
fn vertex_counts(shapes: &[Shape], out: &mut Vec<Vec<usize>>) {
    for s in shapes {
        match s {
            Shape::Group(inner, _) => vertex_counts(inner, out),
            Shape::Geometry(Geometry::Spline(sp)) => out.push(
                sp.values
                    .iter()
                    .map(|v| {
                        let n = v.start.len();
                        if let Some(e) = &v.end {
                            assert_eq!(e.len(), n, "a keyframe's end differs from its start");
                        }
                        n
                    })
                    .collect(),
            ),
            _ => {}
        }
    }
}

/// Reads a document back and checks it: frame rate, size, length, every
/// layer within it, layers covering each frame of it, and every animated
/// path keyed twice with one vertex count. Returns the number of animated
/// paths.
fn check(text: &[u8], fps: f64, size: (usize, usize), frames: f64) -> usize {
    let comp = velato::Composition::from_slice(text).expect("velato reads the document");
    assert_eq!(comp.frame_rate, fps);
    assert_eq!((comp.width, comp.height), size);
    assert_eq!(comp.frames, 0.0..frames);
    assert!(comp.layers.len() >= 2, "paper and drawing");
    let mut animated = Vec::new();
    for l in &comp.layers {
        assert!(
            l.frames.start >= 0.0 && l.frames.end <= frames && l.frames.start < l.frames.end,
            "layer {} at {:?}",
            l.name,
            l.frames
        );
        if let Content::Shape(shapes) = &l.content {
            vertex_counts(shapes, &mut animated);
        }
    }
    // Every frame shows a drawing layer besides the paper.
    for f in 0..frames as usize {
        let f = f as f64;
        let shown = comp
            .layers
            .iter()
            .filter(|l| l.name != "paper" && l.frames.contains(&f))
            .count();
        assert!(shown > 0, "nothing but paper at frame {f}");
    }
    for counts in &animated {
        assert_eq!(counts.len(), 2, "two keyframes");
        assert_eq!(counts[0], counts[1], "one vertex count at both ends");
        assert!(counts[0] >= 1);
    }
    animated.len()
}

fn gunzip(path: &Path) -> Vec<u8> {
    let gz = std::fs::read(path).unwrap();
    assert_eq!(&gz[..2], &[0x1f, 0x8b], "gzipped");
    let mut out = Vec::new();
    flate2::read::GzDecoder::new(&gz[..])
        .read_to_end(&mut out)
        .unwrap();
    out
}

#[test]
fn the_bundled_pair_as_lottie_reads_back() {
    let dir = scratch("lottie");
    let (a, b) = (sample("woman_crying.png"), sample("woman_smile.png"));
    let (a, b) = (a.to_str().unwrap(), b.to_str().unwrap());
    let json = dir.join("ab.json");
    run(&["animate", a, b, "--quiet", "-o", json.to_str().unwrap()]);
    let text = std::fs::read(&json).unwrap();
    assert!(!text.contains(&b'\n'), "compact");
    // 60 steps at 30 fps: frames 0..=60.
    let paths = check(&text, 30.0, size_of("woman_crying.png"), 61.0);
    assert!(paths > 100, "{paths} animated paths");

    // Three keyframes, ping-pong: A → B → A and back, 4 × 10 frames.
    let aba = dir.join("aba.json");
    run(&[
        "animate",
        a,
        b,
        a,
        "-k",
        "10",
        "--repeat",
        "pingpong",
        "--quiet",
        "-o",
        aba.to_str().unwrap(),
    ]);
    check(
        &std::fs::read(&aba).unwrap(),
        30.0,
        size_of("woman_crying.png"),
        40.0,
    );
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&aba).unwrap()).unwrap();
    let mut legs: Vec<(String, f64, f64)> = v["layers"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|l| l["nm"].as_str().unwrap().contains("p0"))
        .filter(|l| l["nm"].as_str().unwrap().ends_with("-lines"))
        .map(|l| {
            (
                l["nm"].as_str().unwrap().to_string(),
                l["ip"].as_f64().unwrap(),
                l["op"].as_f64().unwrap(),
            )
        })
        .collect();
    legs.sort_by(|x, y| x.1.total_cmp(&y.1));
    assert_eq!(
        legs,
        [
            ("l0p0-lines".to_string(), 0.0, 10.0),
            ("l1p0-lines".to_string(), 10.0, 20.0),
            ("l1p0r-lines".to_string(), 20.0, 30.0),
            ("l0p0r-lines".to_string(), 30.0, 40.0)
        ]
    );
}

#[test]
fn stickers_read_back_and_are_refused_beyond_telegrams_limits() {
    let dir = scratch("tgs");
    let (a, b) = (sample("woman_crying.png"), sample("woman_smile.png"));
    let (a, b) = (a.to_str().unwrap(), b.to_str().unwrap());
    let tgs = dir.join("ab.tgs");
    run(&[
        "animate",
        a,
        b,
        "-s",
        "two-tone",
        "--quiet",
        "-o",
        tgs.to_str().unwrap(),
    ]);
    let bytes = std::fs::metadata(&tgs).unwrap().len();
    assert!(bytes <= 64 * 1024, "{bytes} bytes");
    let text = gunzip(&tgs);
    // 2 s at 60 fps, plus B's own frame.
    check(&text, 60.0, (512, 512), 121.0);
    let v: serde_json::Value = serde_json::from_slice(&text).unwrap();
    assert_eq!(v["tgs"], 1);

    // Too long: two legs of 2 s, with a remedy named; nothing written.
    let long = dir.join("aba.tgs");
    let out = linemorph(&["animate", a, b, a, "--quiet", "-o", long.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("at most 3 s")
            && err.contains("4.02 s")
            && err.contains("-k")
            && err.contains("--fps"),
        "{err}"
    );
    assert!(!long.exists());

    // The line drawing fits: its visible outlines in tenths of a pixel or,
    // if that is too big, everything in whole pixels.
    let lines = dir.join("lines.tgs");
    run(&["animate", a, b, "--quiet", "-o", lines.to_str().unwrap()]);
    assert!(std::fs::metadata(&lines).unwrap().len() <= 64 * 1024);
    let text = gunzip(&lines);
    check(&text, 60.0, (512, 512), 121.0);

    // Pen-and-ink's hatching fits for two keyframes, but not for three:
    // each keyframe's hatching is its own paths.
    let ink = dir.join("ink.tgs");
    run(&[
        "animate",
        a,
        b,
        "-s",
        "pen-and-ink",
        "--quiet",
        "-o",
        ink.to_str().unwrap(),
    ]);
    assert!(std::fs::metadata(&ink).unwrap().len() <= 64 * 1024);
    let big = dir.join("ink3.tgs");
    let out = linemorph(&[
        "animate",
        a,
        b,
        a,
        "-k",
        "30",
        "-s",
        "pen-and-ink",
        "--quiet",
        "-o",
        big.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains(
            "bytes gzipped even with its points rounded to whole pixels, over Telegram's 65536 (64 KB)"
        ) && err.contains("-s two-tone"),
        "{err}"
    );
    assert!(!big.exists());

    // Pixel mode has no paths to write.
    for name in ["p.json", "p.tgs"] {
        let out = linemorph(&[
            "animate",
            a,
            b,
            "--mode",
            "pixels",
            "--quiet",
            "-o",
            dir.join(name).to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("pixel mode") && err.contains("Lottie"),
            "{err}"
        );
    }
    // An unknown extension names the Lottie outputs among the others.
    let out = linemorph(&["animate", a, b, "-o", dir.join("x.bmp").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(".json (Lottie)") && err.contains(".tgs (Telegram sticker)"),
        "{err}"
    );
}
