//! SVG line art as input: our own SVG portraits read back through
//! `portrait` and `animate` reproduce what they draw, as properties of the
//! rendered rasters.

mod common;

use common::{gif_frames, ok, sample, scratch};
use linemorph::raster::dt::feature_transform;
use linemorph::raster::Bitmap;

/// The ink of a PNG: pixels at least a quarter covered, the threshold line
/// art is read with (thin anti-aliased lines stay whole).
fn ink_of(path: &std::path::Path) -> Bitmap {
    let img = image::open(path).unwrap().to_luma8();
    Bitmap::from_fn(img.width() as usize, img.height() as usize, |x, y| {
        img.get_pixel(x as u32, y as u32).0[0] < 192
    })
}

/// The fraction of `a`'s ink within `r` pixels of `b`'s ink.
fn near(a: &Bitmap, b: &Bitmap, r: f32) -> f64 {
    let ft = feature_transform(b).unwrap();
    let (mut n, mut hit) = (0usize, 0usize);
    for y in 0..a.height() {
        for x in 0..a.width() {
            if a.get(x, y) {
                n += 1;
                hit += usize::from(ft.dist2(x, y) as f32 <= r * r);
            }
        }
    }
    hit as f64 / n.max(1) as f64
}

fn agreement(a: &Bitmap, b: &Bitmap) -> f64 {
    let n = a.width() * a.height();
    let same = (0..a.height())
        .flat_map(|y| (0..a.width()).map(move |x| (x, y)))
        .filter(|&(x, y)| a.get(x, y) == b.get(x, y))
        .count();
    same as f64 / n as f64
}

/// Runs `linemorph` with string arguments, requiring success; returns stderr.
fn run(args: &[&str]) -> String {
    String::from_utf8_lossy(&ok(args).stderr).into_owned()
}

#[test]
fn svg_portraits_read_back_as_line_art_draw_the_same() {
    let dir = scratch("line-art");
    let d = |n: &str| dir.join(n).to_string_lossy().into_owned();
    for photo in ["woman_smile.png", "grace_hopper.jpg"] {
        let p = sample(photo).to_string_lossy().into_owned();
        // Two-tone: the fills come back as fills.
        run(&["portrait", &p, "-o", &d("tt.svg"), "--style", "two-tone"]);
        run(&["portrait", &p, "-o", &d("tt.png"), "--style", "two-tone"]);
        let warn = run(&[
            "portrait",
            &d("tt.svg"),
            "-o",
            &d("tt2.png"),
            "--style",
            "two-tone",
        ]);
        assert!(warn.is_empty(), "{warn}");
        let (a, b) = (
            ink_of(dir.join("tt.png").as_path()),
            ink_of(dir.join("tt2.png").as_path()),
        );
        assert_eq!((a.width(), a.height()), (b.width(), b.height()));
        let agree = agreement(&a, &b);
        eprintln!("{photo} two-tone read back: {agree:.4} of pixels agree");
        assert!(agree >= 0.98, "{photo}: {agree}");

        // Line drawing: the lines come back as strokes near the same places.
        run(&["portrait", &p, "-o", &d("ld.svg")]);
        run(&["portrait", &p, "-o", &d("ld.png")]);
        run(&["portrait", &d("ld.svg"), "-o", &d("ld2.png")]);
        run(&["portrait", &d("ld.svg"), "-o", &d("ld2.svg")]);
        let (a, b) = (
            ink_of(dir.join("ld.png").as_path()),
            ink_of(dir.join("ld2.png").as_path()),
        );
        let (ab, ba) = (near(&a, &b, 2.0), near(&b, &a, 2.0));
        eprintln!("{photo} line drawing read back: {ab:.4} of A's ink within 2 px of B's, {ba:.4} the other way");
        // Read back, pieces shorter than the line art's least length (the
        // tips of short background strokes, a star's points) are dropped:
        // a few percent of A's ink, none of B's.
        assert!(ab >= 0.97 && ba >= 0.995, "{photo}: {ab} {ba}");
        // Its strokes belong to no face window, so viewers never hide them.
        let svg = std::fs::read_to_string(dir.join("ld2.svg")).unwrap();
        let tree = usvg::Tree::from_str(&svg, &usvg::Options::default()).unwrap();
        assert!(tree.root().children().len() > 1);
        assert!(svg.contains(r#"<g id="lines">"#), "no lines group");
        assert!(!svg.contains("data-window") && !svg.contains("data-length"));
    }
}

#[test]
fn line_art_restyles_and_animates() {
    let dir = scratch("line-art-animate");
    let d = |n: &str| dir.join(n).to_string_lossy().into_owned();
    let a = sample("woman_crying.png").to_string_lossy().into_owned();
    let b = sample("woman_smile.png").to_string_lossy().into_owned();
    run(&["portrait", &a, "-o", &d("a.svg")]);
    run(&["portrait", &b, "-o", &d("b.svg"), "--style", "pen-and-ink"]);
    for style in ["line-drawing", "pen-and-ink", "two-tone"] {
        run(&[
            "portrait",
            &d("b.svg"),
            "-o",
            &d("b.html"),
            "--style",
            style,
        ]);
        run(&["portrait", &d("b.svg"), "-o", &d("b.png"), "--style", style]);
        let ink = ink_of(dir.join("b.png").as_path()).count_ink();
        assert!(ink > 1000, "{style}: {ink} ink pixels");
    }
    for out in ["ab.gif", "ab.svg"] {
        run(&[
            "animate",
            &d("a.svg"),
            &d("b.svg"),
            "-k",
            "4",
            "-o",
            &d(out),
        ]);
    }
    let frames = gif_frames(&dir.join("ab.gif"));
    assert_eq!(frames, 5);
    let svg = std::fs::read_to_string(dir.join("ab.svg")).unwrap();
    assert!(svg.contains("<animate"));
    usvg::Tree::from_str(&svg, &usvg::Options::default()).unwrap();
    // A photo and a drawing of the same size morph too.
    run(&["animate", &a, &d("b.svg"), "-k", "2", "-o", &d("pb.gif")]);
}
