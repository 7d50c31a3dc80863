//! The morph on the bundled expression pair, through the real binary and
//! the library: end frames equal the portraits, outputs decode, and the
//! stroke mode keeps lines whole.

mod common;

use common::{linemorph, ok, sample, scratch};

use linemorph::morph::{correspondences, frame_bilevel};
use linemorph::raster::dt::Metric;
use linemorph::raster::Bitmap;

fn os(s: &str) -> &std::ffi::OsStr {
    s.as_ref()
}

/// Renders SVG text with resvg at its own size.
fn render_svg(text: &str) -> image::RgbaImage {
    let tree = usvg::Tree::from_str(text, &usvg::Options::default()).expect("SVG parses");
    let s = tree.size();
    let (w, h) = (s.width().round() as u32, s.height().round() as u32);
    let mut pixmap = resvg::tiny_skia::Pixmap::new(w, h).unwrap();
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::default(),
        &mut pixmap.as_mut(),
    );
    image::RgbaImage::from_raw(w, h, pixmap.data().to_vec()).unwrap()
}

/// Ink (dark) pixels of an image.
fn ink(img: &image::RgbaImage) -> Bitmap {
    Bitmap::from_fn(img.width() as usize, img.height() as usize, |x, y| {
        img.get_pixel(x as u32, y as u32).0[0] < 128
    })
}

/// The pixels a viewer sees as a line: at least a quarter covered. A line
/// of the line layer thins as it hands its weight over in a morph, and a
/// half-covered threshold would cut a faint line that is plainly there
/// into dashes.
fn seen_ink(img: &image::RgbaImage) -> Bitmap {
    Bitmap::from_fn(img.width() as usize, img.height() as usize, |x, y| {
        img.get_pixel(x as u32, y as u32).0[0] < 192
    })
}

/// How well two drawings' ink agrees, both ways: the fraction of `a`'s
/// ink (as [`seen_ink`] sees it) within 1.5 px of `b`'s, and of `b`'s
/// within 1.5 px of `a`'s. A frame with no ink scores 0 against a drawing
/// with some, however little ink the drawing has.
fn agreement(a: &image::RgbaImage, b: &image::RgbaImage) -> (f64, f64) {
    assert_eq!(a.dimensions(), b.dimensions());
    let (ia, ib) = (seen_ink(a), seen_ink(b));
    (near(&ia, &ib, 1.5), near(&ib, &ia, 1.5))
}

/// The fraction of `a`'s ink within `r` px of `b`'s (0 when `b` has none
/// and `a` has some; 1 when `a` has none).
fn near(a: &Bitmap, b: &Bitmap, r: f32) -> f64 {
    let ink: Vec<(usize, usize)> = a.ink_pixels().collect();
    if ink.is_empty() {
        return 1.0;
    }
    let Ok(ft) = linemorph::raster::dt::feature_transform(b) else {
        return 0.0;
    };
    let hit = ink
        .iter()
        .filter(|&&(x, y)| ft.dist2(x, y) as f32 <= r * r)
        .count();
    hit as f64 / ink.len() as f64
}

/// Both ways of [`agreement`] at least `bound`.
fn agrees(a: &image::RgbaImage, b: &image::RgbaImage, bound: f64, what: &str) {
    let (ab, ba) = agreement(a, b);
    eprintln!("{what}: {ab:.4} of the frame's ink near the portrait's, {ba:.4} the other way");
    assert!(ab >= bound && ba >= bound, "{what}: {ab:.4} / {ba:.4}");
}

/// The animated SVG at its last frame: every animated `d` and `opacity`
/// replaced by its final value (what SMIL shows after `fill="freeze"`).
fn last_frame(svg: &str) -> String {
    let mut out = String::new();
    let mut rest = svg;
    // Each animated element is `<tag ... attr="X" ...><animate
    // attributeName="attr" to="Y" .../>` (or `values="X;Y;X"` in ping-pong,
    // whose last frame is X again).
    while let Some(i) = rest.find("<animate ") {
        let (before, after) = rest.split_at(i);
        let end = after.find("/>").unwrap() + 2;
        let anim = &after[..end];
        let attr = between(anim, "attributeName=\"", "\"");
        let last = if anim.contains(" to=\"") {
            between(anim, " to=\"", "\"")
        } else {
            between(anim, "values=\"", "\"").rsplit(';').next().unwrap()
        };
        // Rewrite the attribute on the element this animate belongs to: the
        // nearest preceding start tag.
        let tag_start = before.rfind('<').unwrap();
        let (head, tag) = before.split_at(tag_start);
        let key = format!("{attr}=\"");
        let tag = match tag.find(&key) {
            Some(k) => {
                let v0 = k + key.len();
                let v1 = v0 + tag[v0..].find('"').unwrap();
                format!("{}{}{}", &tag[..v0], last, &tag[v1..])
            }
            None => tag.replacen('>', &format!(" {attr}=\"{last}\">"), 1),
        };
        out.push_str(head);
        out.push_str(&tag);
        rest = &after[end..];
    }
    out.push_str(rest);
    out
}

/// Each animated `d` of an animated SVG: its base value and its keyframes.
fn animated_paths(svg: &str) -> Vec<(&str, Vec<&str>)> {
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(i) = rest.find("<animate attributeName=\"d\"") {
        let (before, after) = rest.split_at(i);
        let tag = &before[before.rfind("<path ").unwrap()..];
        let anim = &after[..after.find("/>").unwrap()];
        let keys = if anim.contains(" to=\"") {
            vec![between(anim, " to=\"", "\"")]
        } else {
            between(anim, "values=\"", "\"").split(';').collect()
        };
        out.push((between(tag, " d=\"", "\""), keys));
        rest = &after[anim.len()..];
    }
    out
}

/// Path data's structure, which SMIL needs the same at every keyframe to
/// interpolate it: its command letters, and a `#` for every number.
fn path_structure(d: &str) -> String {
    let mut out = String::new();
    // Whether a number is being read, and whether it has its point yet.
    let (mut in_number, mut has_point) = (false, false);
    for c in d.chars() {
        if c.is_ascii_digit() || c == '.' {
            // A second point starts another number (`.5.5` is two).
            if !in_number || (c == '.' && has_point) {
                out.push('#');
                has_point = false;
            }
            in_number = true;
            has_point |= c == '.';
        } else {
            // A letter, a sign or a separator ends a number.
            if c.is_ascii_alphabetic() {
                out.push(c);
            }
            in_number = false;
        }
    }
    out
}

#[test]
fn path_structure_counts_numbers_however_they_are_separated() {
    assert_eq!(path_structure("m1 2c.5.5-1-2 3 4z"), "m##c######z");
    assert_eq!(path_structure("c5.5 6-7.25.5 0 0"), "c######");
    assert_eq!(path_structure("m10-20l.1.2"), "m##l##");
}

fn between<'a>(s: &'a str, a: &str, b: &str) -> &'a str {
    let i = s.find(a).unwrap() + a.len();
    &s[i..i + s[i..].find(b).unwrap()]
}

#[test]
fn animated_svg_starts_at_a_and_ends_at_b() {
    let dir = scratch("svg");
    let (a, b) = (sample("woman_crying.png"), sample("woman_smile.png"));
    for style in ["line-drawing", "two-tone", "pen-and-ink"] {
        let anim = dir.join("anim.svg");
        let (sa, sb) = (dir.join("a.svg"), dir.join("b.svg"));
        ok(&[
            os("animate"),
            a.as_os_str(),
            b.as_os_str(),
            os("--no-align"),
            os("--style"),
            os(style),
            os("-o"),
            anim.as_os_str(),
        ]);
        ok(&[
            os("portrait"),
            a.as_os_str(),
            os("--style"),
            os(style),
            os("-o"),
            sa.as_os_str(),
        ]);
        ok(&[
            os("portrait"),
            b.as_os_str(),
            os("--style"),
            os(style),
            os("-o"),
            sb.as_os_str(),
        ]);
        let text = std::fs::read_to_string(&anim).unwrap();
        assert!(text.contains("<animate") && text.contains("attributeName=\"d\""));
        // Every keyframe of a path has its base's structure: else SMIL
        // jumps between them instead of moving the strokes.
        let paths = animated_paths(&text);
        assert!(!paths.is_empty());
        for (base, keys) in paths {
            for key in keys {
                assert_eq!(path_structure(key), path_structure(base), "{style}");
            }
        }
        assert!(
            text.contains("repeatCount=\"indefinite\"") && text.contains("dur=\"2s\""),
            "k 60 at 30 fps"
        );
        let first = render_svg(&text);
        let last = render_svg(&last_frame(&text));
        let static_a = render_svg(&std::fs::read_to_string(&sa).unwrap());
        let static_b = render_svg(&std::fs::read_to_string(&sb).unwrap());
        agrees(
            &first,
            &static_a,
            0.99,
            &format!("{style}: first frame vs A"),
        );
        agrees(&last, &static_b, 0.99, &format!("{style}: last frame vs B"));
    }
}

#[test]
fn gif_and_frames_have_the_right_count_and_timing() {
    let dir = scratch("gif");
    let (a, b) = (sample("woman_crying.png"), sample("woman_smile.png"));
    for (repeat, frames) in [("loop", 11), ("pingpong", 20), ("once", 11)] {
        let gif = dir.join("a.gif");
        ok(&[
            os("animate"),
            a.as_os_str(),
            b.as_os_str(),
            os("-k"),
            os("10"),
            os("--fps"),
            os("25"),
            os("--repeat"),
            os(repeat),
            os("-o"),
            gif.as_os_str(),
        ]);
        let mut opts = gif::DecodeOptions::new();
        opts.set_color_output(gif::ColorOutput::RGBA);
        let mut dec = opts.read_info(std::fs::File::open(&gif).unwrap()).unwrap();
        assert_eq!((dec.width(), dec.height()), (640, 360));
        let mut n = 0;
        while let Some(f) = dec.read_next_frame().unwrap() {
            assert_eq!(f.delay, 4, "25 fps is 4 cs");
            n += 1;
        }
        assert_eq!(n, frames, "{repeat}");
        assert_eq!(dec.repeat() == gif::Repeat::Infinite, repeat != "once");
    }
    let folder = dir.join("frames/");
    ok(&[
        os("animate"),
        a.as_os_str(),
        b.as_os_str(),
        os("-k"),
        os("6"),
        os("-o"),
        folder.as_os_str(),
    ]);
    let mut names: Vec<String> = std::fs::read_dir(&folder)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        (0..=6)
            .map(|i| format!("frame_{i:03}.png"))
            .collect::<Vec<_>>()
    );
    // The first frame is the static portrait of A.
    let sa = dir.join("a.png");
    ok(&[os("portrait"), a.as_os_str(), os("-o"), sa.as_os_str()]);
    let f0 = image::open(folder.join("frame_000.png"))
        .unwrap()
        .to_rgba8();
    let pa = image::open(&sa).unwrap().to_rgba8();
    // B's strokes, collapsed onto A's ink, add a few marks of their own.
    agrees(&f0, &pa, 0.99, "frame 0 vs A");
}

#[test]
fn pixel_frames_start_at_a_and_end_at_b_and_strokes_stay_whole() {
    let dir = scratch("pixels");
    let (a, b) = (sample("woman_crying.png"), sample("woman_smile.png"));
    let (pa, pb) = (dir.join("a.png"), dir.join("b.png"));
    ok(&[os("portrait"), a.as_os_str(), os("-o"), pa.as_os_str()]);
    ok(&[os("portrait"), b.as_os_str(), os("-o"), pb.as_os_str()]);
    let (ia, ib) = (
        ink(&image::open(&pa).unwrap().to_rgba8()),
        ink(&image::open(&pb).unwrap().to_rgba8()),
    );
    let k = 60;
    let c = correspondences(&ia, &ib, Metric::L2).unwrap();
    assert_eq!(c.pairs.len(), ia.count_ink() + ib.count_ink());
    assert_eq!(frame_bilevel(&c, 0, k), ia, "S_0 is A");
    assert_eq!(frame_bilevel(&c, k, k), ib, "S_k is B");
    let pixel_mid = frame_bilevel(&c, k / 2, k).count_components8();

    // The stroke mode at t = 0.5 keeps lines whole.
    let folder = dir.join("strokes/");
    ok(&[
        os("animate"),
        a.as_os_str(),
        b.as_os_str(),
        os("--no-align"),
        os("-k"),
        os("2"),
        os("-o"),
        folder.as_os_str(),
    ]);
    let comps = |name: &str| {
        seen_ink(&image::open(folder.join(name)).unwrap().to_rgba8()).count_components8()
    };
    let (c0, c1, c2) = (
        comps("frame_000.png"),
        comps("frame_001.png"),
        comps("frame_002.png"),
    );
    let ends = (c0 + c2) as f64 / 2.0;
    eprintln!(
        "components: A {}, B {}, pixel-mode middle {pixel_mid} ({:.2}× the ends), stroke-mode frames {c0} {c1} {c2} (middle {:.2}× the ends)",
        ia.count_components8(),
        ib.count_components8(),
        pixel_mid as f64 / ends,
        c1 as f64 / ends
    );
    // DESIGN.md's aim: in-betweens with at most 1.5× the end frames' components.
    assert!(
        (c1 as f64) <= 1.5 * ends,
        "stroke-mode middle frame has {c1} components, ends {ends}"
    );

    // The correspondences JSON and the pixel-mode GIF.
    let json = dir.join("pairs.json");
    let gif = dir.join("p.gif");
    ok(&[
        os("animate"),
        a.as_os_str(),
        b.as_os_str(),
        os("--mode"),
        os("pixels"),
        os("-k"),
        os("4"),
        os("--correspondences"),
        json.as_os_str(),
        os("-o"),
        gif.as_os_str(),
    ]);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let (na, nb) = (
        v["from_a"].as_u64().unwrap() as usize,
        v["from_b"].as_u64().unwrap() as usize,
    );
    assert_eq!(v["pairs"].as_array().unwrap().len(), na + nb);
    assert_eq!(v["metric"], "l2");
}

#[test]
fn bad_animation_requests_are_refused() {
    let dir = scratch("bad");
    let (a, b) = (sample("woman_crying.png"), sample("woman_smile.png"));
    let out = dir.join("x.gif");
    for (extra, msg) in [
        (vec!["-k", "0"], "-k must be"),
        (vec!["-k", "1000000"], "-k must be"),
        (vec!["--fps", "0"], "--fps must be"),
    ] {
        let mut args = vec![
            os("animate"),
            a.as_os_str(),
            b.as_os_str(),
            os("-o"),
            out.as_os_str(),
        ];
        args.extend(extra.iter().map(|s| os(s)));
        let o = linemorph(&args);
        assert_eq!(o.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&o.stderr).contains(msg));
        assert!(!out.exists());
    }
    let svg = dir.join("x.svg");
    let o = linemorph(&[
        os("animate"),
        a.as_os_str(),
        b.as_os_str(),
        os("--mode"),
        os("pixels"),
        os("-o"),
        svg.as_os_str(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!svg.exists());
    // No temporary is left behind by the refused runs.
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}

/// The product's promise: an animated SVG weighs a fraction of the GIF of
/// the same morph, and a fraction again gzipped, as a web server sends it.
/// Sizes of the demo pair (default k = 60, loop), in each built-in style,
/// measured in the same run. The GIF holds only what changes from frame
/// to frame.
#[test]
fn animated_svg_is_a_fraction_of_the_gif() {
    let dir = scratch("sizes");
    let (a, b) = (sample("woman_crying.png"), sample("woman_smile.png"));
    let mut failed = Vec::new();
    for (style, most, most_gz) in [
        ("line-drawing", 0.3, 0.07),
        ("pen-and-ink", 0.28, 0.07),
        ("two-tone", 0.35, 0.06),
    ] {
        let size = |name: &str| {
            let out = dir.join(name);
            ok(&[
                os("animate"),
                a.as_os_str(),
                b.as_os_str(),
                os("-s"),
                os(style),
                os("-o"),
                out.as_os_str(),
            ]);
            std::fs::metadata(&out).unwrap().len() as f64
        };
        let (svg, svgz, gif) = (size("m.svg"), size("m.svgz"), size("m.gif"));
        let (ratio, ratio_gz) = (svg / gif, svgz / gif);
        eprintln!(
            "{style}: animated SVG {:.0} KB, gzipped {:.0} KB, GIF {:.0} KB; ratios {ratio:.3}, {ratio_gz:.3}",
            svg / 1e3,
            svgz / 1e3,
            gif / 1e3
        );
        if ratio > most || ratio_gz > most_gz {
            failed.push(format!(
                "{style}: SVG/GIF = {ratio:.3}, SVGZ/GIF = {ratio_gz:.3}"
            ));
        }
    }
    assert!(failed.is_empty(), "{failed:?}");
}

/// A GIF's frames as shown: each frame's rectangle drawn over the last,
/// transparent pixels left as they were; grey levels of the palette.
fn gif_shown(path: &std::path::Path) -> Vec<image::GrayImage> {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::Indexed);
    let mut d = opts.read_info(std::fs::File::open(path).unwrap()).unwrap();
    let pal = d.global_palette().unwrap().to_vec();
    let (w, h) = (d.width() as usize, d.height() as usize);
    let mut canvas = vec![0u8; w * h];
    let mut out = Vec::new();
    while let Some(f) = d.read_next_frame().unwrap() {
        for (i, &v) in f.buffer.iter().enumerate() {
            let (x, y) = (
                f.left as usize + i % f.width as usize,
                f.top as usize + i / f.width as usize,
            );
            if Some(v) != f.transparent {
                canvas[y * w + x] = v;
            }
        }
        out.push(image::GrayImage::from_fn(w as u32, h as u32, |x, y| {
            image::Luma([pal[3 * canvas[y as usize * w + x as usize] as usize]])
        }));
    }
    out
}

/// The last frame is B's portrait, drawn on B's own photo and carried into
/// A's frame by the face boxes' similarity: it equals that portrait pixel
/// for pixel, and nothing is drawn outside where B's photo lands.
#[test]
fn the_last_frame_is_b_aligned_and_nothing_outside_it() {
    use linemorph::face::Similarity;
    use linemorph::render::coverage::{render_frame, Coverage};
    use linemorph::render::paint::to_rgb;
    use linemorph::render::styling::style_scene;
    let dir = scratch("ends");
    // B is her smile seen closer: its centre enlarged 1.25 times, so that
    // its face is larger than A's and its photo lands inside A's frame.
    let a = sample("woman_crying.png");
    let b = dir.join("closer.png");
    let smile = image::open(sample("woman_smile.png")).unwrap().to_rgb8();
    let (sw, sh) = smile.dimensions();
    let (cw, ch) = (sw * 4 / 5, sh * 4 / 5);
    let centre = image::imageops::crop_imm(&smile, (sw - cw) / 2, (sh - ch) / 2, cw, ch).to_image();
    image::imageops::resize(&centre, sw, sh, image::imageops::FilterType::CatmullRom)
        .save(&b)
        .unwrap();
    let folder = dir.join("f/");
    ok(&[
        os("animate"),
        a.as_os_str(),
        b.as_os_str(),
        os("-k"),
        os("3"),
        os("-s"),
        os("line-drawing"),
        os("-o"),
        folder.as_os_str(),
    ]);
    let read = |p: &std::path::Path| image::open(p).unwrap().to_rgb8();
    let pa = linemorph::Portrait::from_photo(&read(&a));
    let pb = linemorph::Portrait::from_photo(&read(&b));
    let (w, h) = pa.size();
    let m = Similarity::between(pb.layout().face, pa.layout().face);
    assert!(
        (m.scale - 1.0).abs() > 0.05,
        "the pair needs aligning: scale {}",
        m.scale
    );
    let style = linemorph::style::Style::default();
    // Drawn as the animation draws its frames.
    let draw = |d: &linemorph::render::drawing::Drawing| {
        let mut pixmap = tiny_skia::Pixmap::new(w, h).unwrap();
        render_frame(d, &mut pixmap, &mut Coverage::new(w as usize, h as usize));
        to_rgb(&pixmap)
    };
    let expect_b = draw(&style_scene(
        &pb.scene(&style).transformed(&m, w, h),
        &style,
    ));
    let expect_a = draw(&pa.drawing(&style));
    let last = read(&folder.join("frame_003.png"));
    assert!(last == expect_b, "the last frame is B's aligned portrait");
    assert!(
        read(&folder.join("frame_000.png")) == expect_a,
        "the first is A's"
    );
    // Where B's photo lands in A's frame; ink only inside it.
    let [x0, y0, x1, y1] = m.frame(pb.size().0, pb.size().1);
    let mut outside = 0;
    for (x, y, p) in last.enumerate_pixels() {
        let (fx, fy) = (x as f32 + 0.5, y as f32 + 0.5);
        let inside = fx >= x0 - 1.0 && fx <= x1 + 1.0 && fy >= y0 - 1.0 && fy <= y1 + 1.0;
        if !inside && p.0[0] < 250 {
            outside += 1;
        }
    }
    assert!(
        x0 > 0.0 || y0 > 0.0 || x1 < w as f32 || y1 < h as f32,
        "B lands inside A's frame"
    );
    assert_eq!(outside, 0, "ink outside B's photo");
}

/// Three keyframes: the animation goes A → B → A, the legs meet exactly at
/// B, and it ends where it started; the GIF shows the same frames as the
/// PNG folder; the player marks the keyframes.
#[test]
fn keyframes_meet_exactly_and_every_output_has_them() {
    let dir = scratch("keys");
    let (a, b) = (sample("woman_crying.png"), sample("woman_smile.png"));
    let args = |out: &std::path::Path| {
        vec![
            os("animate").to_owned(),
            a.clone().into_os_string(),
            b.clone().into_os_string(),
            a.clone().into_os_string(),
            os("-k").to_owned(),
            os("4").to_owned(),
            os("-o").to_owned(),
            out.as_os_str().to_owned(),
        ]
    };
    let folder = dir.join("f/");
    let o = ok(&args(&folder));
    assert!(
        o.stderr.is_empty(),
        "no progress bar off a terminal: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let frame = |i: usize| {
        image::open(folder.join(format!("frame_{i:03}.png")))
            .unwrap()
            .to_rgb8()
    };
    assert_eq!(std::fs::read_dir(&folder).unwrap().count(), 9);
    assert!(frame(0) == frame(8), "A → B → A ends at A");
    assert!(frame(0) != frame(4));
    // The leg into B and the leg out of it meet at B's portrait.
    let single = dir.join("ab/");
    ok(&[
        os("animate"),
        a.as_os_str(),
        b.as_os_str(),
        os("-k"),
        os("4"),
        os("-o"),
        single.as_os_str(),
    ]);
    let b_end = image::open(single.join("frame_004.png")).unwrap().to_rgb8();
    assert!(frame(4) == b_end, "the keyframe is B's portrait");

    let gif = dir.join("k.gif");
    ok(&args(&gif));
    let shown = gif_shown(&gif);
    assert_eq!(shown.len(), 9);
    for (i, g) in shown.iter().enumerate() {
        // The GIF's 16 grey levels against the frame's own.
        let f = frame(i);
        let far = g
            .pixels()
            .zip(f.pixels())
            .filter(|(p, q)| p.0[0].abs_diff(q.0[0]) > 16)
            .count();
        assert!(
            far * 1000 < f.len() / 3,
            "GIF frame {i}: {far} pixels differ"
        );
    }

    let svg = dir.join("k.svg");
    ok(&args(&svg));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert_eq!(text.matches("<g id=\"leg").count(), 2, "two legs");
    assert!(text.contains("keyTimes="));
    let first = render_svg(&text);
    let static_a = dir.join("a.svg");
    ok(&[
        os("portrait"),
        a.as_os_str(),
        os("-o"),
        static_a.as_os_str(),
    ]);
    agrees(
        &first,
        &render_svg(&std::fs::read_to_string(&static_a).unwrap()),
        0.99,
        "a static renderer shows A",
    );

    let html = dir.join("k.html");
    ok(&args(&html));
    let page = std::fs::read_to_string(&html).unwrap();
    assert!(page.contains("<datalist id=\"keys\">"));
    assert_eq!(
        page.matches("<option value=").count(),
        3,
        "three keyframe marks"
    );
    assert!(
        page.contains("data-leg=\"0.267\""),
        "two legs of 4 steps at 30 fps"
    );
}

/// Frames are rendered in parallel, but the output does not depend on the
/// number of threads.
#[test]
fn outputs_do_not_depend_on_the_thread_count() {
    let dir = scratch("threads");
    let (a, b) = (sample("woman_crying.png"), sample("woman_smile.png"));
    let mut outs = Vec::new();
    for threads in ["1", "2", "3"] {
        let out = dir.join(format!("t{threads}.gif"));
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_linemorph"))
            .env("RAYON_NUM_THREADS", threads)
            .args([
                os("animate"),
                a.as_os_str(),
                b.as_os_str(),
                os("-k"),
                os("7"),
                os("-o"),
                out.as_os_str(),
            ])
            .output()
            .unwrap();
        assert!(o.status.success());
        outs.push(std::fs::read(&out).unwrap());
    }
    assert!(outs[0] == outs[1] && outs[1] == outs[2]);
}

/// `linemorph morph`: two line images morphed directly. In pixel mode the
/// ends are the two images' ink exactly; images of two sizes are refused.
#[test]
fn morph_two_line_images() {
    let dir = scratch("morph");
    let (a, b) = (sample("woman_crying.png"), sample("woman_smile.png"));
    let (la, lb) = (dir.join("a.png"), dir.join("b.png"));
    ok(&[os("portrait"), a.as_os_str(), os("-o"), la.as_os_str()]);
    ok(&[os("portrait"), b.as_os_str(), os("-o"), lb.as_os_str()]);
    let gif = dir.join("m.gif");
    ok(&[
        os("morph"),
        la.as_os_str(),
        lb.as_os_str(),
        os("--mode"),
        os("pixels"),
        os("--shade"),
        os("bilevel"),
        os("-k"),
        os("4"),
        os("--quiet"),
        os("-o"),
        gif.as_os_str(),
    ]);
    let shown = gif_shown(&gif);
    assert_eq!(shown.len(), 5);
    let dark = |g: &image::GrayImage| {
        Bitmap::from_fn(g.width() as usize, g.height() as usize, |x, y| {
            g.get_pixel(x as u32, y as u32).0[0] < 128
        })
    };
    let line = |p: &std::path::Path| dark(&image::open(p).unwrap().to_luma8());
    assert_eq!(dark(&shown[0]), line(&la), "S_0 is A's ink");
    assert_eq!(dark(&shown[4]), line(&lb), "S_k is B's ink");
    // As strokes, to an animated SVG.
    let svg = dir.join("m.svg");
    ok(&[
        os("morph"),
        la.as_os_str(),
        lb.as_os_str(),
        os("-o"),
        svg.as_os_str(),
    ]);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("attributeName=\"d\""));
    // Two sizes: a clear refusal.
    let small = dir.join("small.png");
    image::GrayImage::from_pixel(40, 36, image::Luma([0]))
        .save(&small)
        .unwrap();
    let o = linemorph(&[
        os("morph"),
        la.as_os_str(),
        small.as_os_str(),
        os("-o"),
        svg.as_os_str(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("same size") && err.contains("40×36"), "{err}");
    // A blank image has nothing to morph.
    let blank = dir.join("blank.png");
    image::GrayImage::from_pixel(640, 360, image::Luma([255]))
        .save(&blank)
        .unwrap();
    let o = linemorph(&[
        os("morph"),
        la.as_os_str(),
        blank.as_os_str(),
        os("-o"),
        svg.as_os_str(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("blank.png: has no ink"));
}

/// The animated PNG plays the frames (as a browser composites them: each
/// frame's rectangle over the last), loops, and weighs less than the GIF.
#[test]
fn apng_plays_the_frames_and_is_smaller_than_the_gif() {
    use image::AnimationDecoder;
    let dir = scratch("apng");
    let (a, b) = (sample("woman_crying.png"), sample("woman_smile.png"));
    let run = |out: &std::path::Path, k: &str| {
        ok(&[
            os("animate"),
            a.as_os_str(),
            b.as_os_str(),
            os("-k"),
            os(k),
            os("-o"),
            out.as_os_str(),
        ]);
    };
    let (apng, folder) = (dir.join("m.apng"), dir.join("f/"));
    run(&apng, "6");
    run(&folder, "6");
    let dec = image::codecs::png::PngDecoder::new(std::io::BufReader::new(
        std::fs::File::open(&apng).unwrap(),
    ))
    .unwrap();
    assert!(dec.is_apng().unwrap());
    let frames: Vec<image::Frame> = dec.apng().unwrap().into_frames().collect_frames().unwrap();
    assert_eq!(frames.len(), 7);
    for (i, f) in frames.iter().enumerate() {
        let want = image::open(folder.join(format!("frame_{i:03}.png")))
            .unwrap()
            .to_luma8();
        let got = image::DynamicImage::ImageRgba8(f.buffer().clone()).to_luma8();
        let far = got
            .pixels()
            .zip(want.pixels())
            .filter(|(p, q)| p.0[0].abs_diff(q.0[0]) > 20)
            .count();
        assert!(far * 1000 <= want.len(), "frame {i}: {far} pixels differ");
        let (n, d) = f.delay().numer_denom_ms();
        assert!((n as f64 / d as f64 - 1000.0 / 30.0).abs() < 0.5, "30 fps");
    }
    // The default animation: smaller than its GIF.
    let (apng, gif) = (dir.join("d.apng"), dir.join("d.gif"));
    run(&apng, "60");
    run(&gif, "60");
    let size = |p: &std::path::Path| std::fs::metadata(p).unwrap().len();
    eprintln!("APNG {} bytes, GIF {} bytes", size(&apng), size(&gif));
    assert!(size(&apng) < size(&gif));
}

/// `-o -` with `--format` writes the animation to standard output, the
/// same bytes as to a file; without `--format` it is refused.
#[test]
fn animations_go_to_standard_output() {
    let dir = scratch("stdout");
    let (a, b) = (sample("woman_crying.png"), sample("woman_smile.png"));
    for fmt in ["svg", "gif"] {
        let file = dir.join(format!("m.{fmt}"));
        ok(&[
            os("animate"),
            a.as_os_str(),
            b.as_os_str(),
            os("-k"),
            os("4"),
            os("-o"),
            file.as_os_str(),
        ]);
        let o = ok(&[
            os("animate"),
            a.as_os_str(),
            b.as_os_str(),
            os("-k"),
            os("4"),
            os("-o"),
            os("-"),
            os("--format"),
            os(fmt),
        ]);
        assert!(o.stdout == std::fs::read(&file).unwrap(), "{fmt} on stdout");
    }
    let o = linemorph(&[
        os("animate"),
        a.as_os_str(),
        b.as_os_str(),
        os("-o"),
        os("-"),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--format"));
}
