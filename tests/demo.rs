//! The quick-start command: `linemorph demo` on the bundled samples writes
//! every promised file, and each one decodes.

mod common;

use common::{gif_frames, ok, scratch};

#[test]
fn demo_writes_every_output() {
    let dir = scratch("demo");
    let samples = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("samples");
    let out = ok(&[
        "demo".as_ref(),
        "--samples".as_ref(),
        samples.as_os_str(),
        "-o".as_ref(),
        dir.as_os_str(),
    ]);
    let report = String::from_utf8_lossy(&out.stdout);
    let stems = [
        "astronaut",
        "freckles",
        "grace_hopper",
        "woman_crying",
        "woman_sad",
        "woman_smile",
    ];
    for stem in stems {
        assert!(report.contains(&format!("{stem}: ")), "{report}");
        for style in ["line-drawing", "pen-and-ink", "two-tone"] {
            let svg = std::fs::read_to_string(dir.join(format!("{stem}.{style}.svg"))).unwrap();
            usvg::Tree::from_str(&svg, &usvg::Options::default()).unwrap();
            image::open(dir.join(format!("{stem}.{style}.png"))).unwrap();
        }
        image::open(dir.join(format!("{stem}.regions.png"))).unwrap();
        for json in ["regions.json", "flrec.json"] {
            let text = std::fs::read_to_string(dir.join(format!("{stem}.{json}"))).unwrap();
            serde_json::from_str::<serde_json::Value>(&text).unwrap();
        }
    }
    image::open(dir.join("woman_smile.line-drawing.restyled.png")).unwrap();
    let morph = std::fs::read_to_string(dir.join("morph.svg")).unwrap();
    assert!(morph.contains("<animate"));
    let frames = gif_frames(&dir.join("morph.gif"));
    assert_eq!(frames, 61);
}

/// The front-door example, built and run as a user would: a portrait and an
/// animation through the public API.
#[test]
fn the_front_door_example_runs() {
    let dir = scratch("example");
    let status = std::process::Command::new(env!("CARGO"))
        .args([
            "run",
            "--release",
            "--quiet",
            "--example",
            "front_door",
            "--",
        ])
        .arg(common::sample("woman_crying.png"))
        .arg(common::sample("woman_smile.png"))
        .arg(&dir)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .status()
        .expect("cargo runs");
    assert!(status.success());
    for f in ["portrait.svg", "portrait.png", "morph.svg", "morph.gif"] {
        let len = std::fs::metadata(dir.join(f)).map(|m| m.len()).unwrap_or(0);
        assert!(len > 1000, "{f}: {len} bytes");
    }
    assert_eq!(gif_frames(&dir.join("morph.gif")), 21);
    let png = image::open(dir.join("portrait.png")).unwrap().to_luma8();
    let ink = png.pixels().filter(|p| p.0[0] < 128).count();
    assert!(
        ink * 50 > png.len() && ink * 4 < png.len(),
        "a drawing, not a blank or black page"
    );
}
