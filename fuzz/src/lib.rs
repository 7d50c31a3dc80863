//! The bodies of the fuzz targets, as plain functions of the input bytes,
//! so that `tests/never_panics.rs` can run them too (it includes this file
//! as a module) and a crash found by a fuzzer becomes a regression test.
//! Each panics exactly when its fuzz target would report a crash.

use linemorph::art::{render_svg, SvgLimits};
use linemorph::face::{layout_from_face, Rect};
use linemorph::face::{parse_regions, regions_json};
use linemorph::lines::fit::{fit, FitParams};
use linemorph::lines::outline::trace_outlines;
use linemorph::lines::track::track;
use linemorph::morph::correspondences;
use linemorph::photo::{decode, DecodeLimits};
use linemorph::portrait::{analyze, line_art_scene, portrait_drawing, style_lod, AnalysisOptions};
use linemorph::raster::dt::{feature_transform_metric, Metric};
use linemorph::raster::luma::luma;
use linemorph::raster::thin::thin;
use linemorph::raster::Bitmap;
use linemorph::render::styling::style_scene;
use linemorph::render::svg::to_svg;
use linemorph::render::View;
use linemorph::style::parse_style;
use linemorph::style::Style;

/// Style files: `parse_style` on arbitrary text (invalid UTF-8 replaced),
/// resolving built-in parents only. Errors must render; a style that parses
/// must survive its own `to_toml` round trip, as documented.
pub fn style(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    match parse_style(&text, &mut |_| None) {
        Ok(style) => {
            let toml = style.to_toml();
            let again = parse_style(&toml, &mut |_| None)
                .unwrap_or_else(|e| panic!("to_toml output does not parse: {e}\n{toml}"));
            assert_eq!(again, style, "to_toml round trip changed the style\n{toml}");
        }
        Err(errors) => {
            // The CLI prints these: rendering them must not panic either.
            let _ = errors.to_string();
        }
    }
}

/// Regions files: `parse_regions(text, w, h)` with the photo size from the
/// first four bytes (two little-endian u16) and the rest as text (invalid
/// UTF-8 replaced). A layout that parses must be inside the photo and
/// survive `regions_json` → `parse_regions` unchanged.
pub fn regions(data: &[u8]) {
    if data.len() < 4 {
        return;
    }
    let w = u32::from(u16::from_le_bytes([data[0], data[1]]));
    let h = u32::from(u16::from_le_bytes([data[2], data[3]]));
    let text = String::from_utf8_lossy(&data[4..]);
    if let Ok(layout) = parse_regions(&text, w, h) {
        assert_eq!((layout.width, layout.height), (w, h));
        assert_eq!(layout.windows.len(), 5);
        for win in &layout.windows {
            assert!(win.rect.fits_in(w, h), "{win:?} outside {w}×{h}");
        }
        let json = regions_json(&layout);
        let again = parse_regions(&json, w, h)
            .unwrap_or_else(|e| panic!("regions_json output does not parse: {e}\n{json}"));
        assert_eq!(again, layout);
    }
}

/// Decoded photos larger than this on a side skip the pipeline (speed).
pub const MAX_PIPELINE_SIDE: u32 = 128;

/// Photos: `photo::decode` on arbitrary bytes under small limits; whatever
/// decodes (and is at most 128×128, to keep the target fast) goes through
/// the whole portrait pipeline with a centred face box: luma, layout,
/// analysis, the default-style drawing, SVG.
pub fn photo(data: &[u8]) {
    let limits = DecodeLimits {
        max_side: 512,
        max_alloc: 64 << 20,
        // Any other limit (such as a pixel count) at its default.
        ..DecodeLimits::default()
    };
    let Ok(rgb) = decode(data, limits) else {
        return;
    };
    let (w, h) = rgb.dimensions();
    assert!(
        w <= limits.max_side && h <= limits.max_side,
        "{w}×{h} over the limits"
    );
    if w > MAX_PIPELINE_SIDE || h > MAX_PIPELINE_SIDE {
        return;
    }
    portrait_svg(&luma(&rgb), &Style::default());
}

/// The portrait pipeline on `gray` with a centred face box (half the photo),
/// in `style`: layout, analysis, drawing, SVG. Panics unless the SVG starts
/// with `<svg`. Shared with `tests/never_panics.rs`.
pub fn portrait_svg(gray: &image::GrayImage, style: &Style) -> String {
    let (w, h) = gray.dimensions();
    let face = Rect {
        x: w / 4,
        y: h / 4,
        w: (w / 2).max(1),
        h: (h / 2).max(1),
    };
    let layout = layout_from_face(face, w, h);
    let analysis = analyze(gray, None, &layout, &AnalysisOptions::default());
    let lod = style_lod(face.w as f32, style);
    let (_rec, drawing) = portrait_drawing(&analysis, &lod, style);
    let svg = to_svg(&drawing, View::whole(w, h));
    assert!(
        svg.starts_with("<svg"),
        "SVG starts with {:?}",
        &svg[..svg.len().min(40)]
    );
    svg
}

/// SVG line art: `art::render_svg` on arbitrary bytes under small limits
/// (64 KiB, 4096 nodes, depth 64, 256 pixels a side); a drawing that renders
/// goes through the line-art scene, every built-in style, and back to SVG.
/// The rendered size must be within the limits.
pub fn svg(data: &[u8]) {
    let limits = SvgLimits {
        max_bytes: 64 << 10,
        max_nodes: 4096,
        max_depth: 64,
    };
    let size = DecodeLimits {
        max_side: 256,
        ..DecodeLimits::default()
    };
    let Ok(art) = render_svg(data, &limits, &size) else {
        return;
    };
    let (w, h) = art.rgb.dimensions();
    assert!(
        (32..=256).contains(&w) && (32..=256).contains(&h),
        "{w}×{h}"
    );
    let gray = luma(&art.rgb);
    for name in ["line-drawing", "pen-and-ink", "two-tone"] {
        let style = linemorph::style::builtin(name).expect("built-in style");
        let drawing = style_scene(&line_art_scene(&gray, &style), &style);
        let svg = to_svg(&drawing, View::whole(w, h));
        assert!(svg.starts_with("<svg"));
    }
}

/// Largest side of the `bitmap` target's bitmap, pixels.
pub const MAX_SIDE: usize = 48;
/// Header bytes of the `bitmap` target's input, before the pixels.
pub const HEADER: usize = 6;

/// Bitmap algorithms on a small bitmap (at most 48×48) made from the bytes:
/// thinning, tracking, outline tracing, the feature transform in every
/// metric, Bézier fitting of the tracked chains, and the morph
/// correspondences of the bitmap with a shifted copy of itself.
///
/// Input layout: byte 0 → width (0..=48), byte 1 → height (0..=48),
/// byte 2 → outline `min_area`, byte 3 → shift (dx, dy in -8..=7),
/// bytes 4, 5 → fit tolerance and corner angle, then the pixels, one bit
/// each, row-major, least significant bit first (missing bytes are paper).
/// Documented invariants are checked where they are cheap.
pub fn bitmap(data: &[u8]) {
    if data.len() < HEADER {
        return;
    }
    let w = data[0] as usize % (MAX_SIDE + 1);
    let h = data[1] as usize % (MAX_SIDE + 1);
    let min_area = data[2] as usize;
    let dx = (data[3] & 0x0f) as isize - 8;
    let dy = (data[3] >> 4) as isize - 8;
    let tolerance = data[4] as f32 / 25.0; // 0..=10.2 px
    let corner_angle = data[5] as f32 * (180.0 / 255.0);
    let pixels = &data[HEADER..];
    let bit = |i: usize| pixels.get(i / 8).is_some_and(|b| b >> (i % 8) & 1 == 1);
    let bitmap = Bitmap::from_fn(w, h, |x, y| bit(y * w + x));

    // Thinning: a subset of the input, and idempotent.
    let skeleton = thin(&bitmap);
    assert_eq!((skeleton.width(), skeleton.height()), (w, h));
    for (x, y) in skeleton.ink_pixels() {
        assert!(bitmap.get(x, y), "thin added ink at ({x}, {y})");
    }
    assert_eq!(thin(&skeleton), skeleton, "thin is not idempotent");

    // Tracking: every ink pixel exactly once, chains 8-adjacent.
    for input in [&skeleton, &bitmap] {
        let tracks = track(input);
        let mut seen = vec![0u8; w * h];
        for chain in &tracks.lines {
            assert!(
                chain.points.len() >= 2,
                "chain of {} points",
                chain.points.len()
            );
            for pair in chain.points.windows(2) {
                let (a, b) = (pair[0], pair[1]);
                assert!(
                    a.0.abs_diff(b.0) <= 1 && a.1.abs_diff(b.1) <= 1 && a != b,
                    "chain step {a:?} → {b:?} is not 8-adjacent"
                );
            }
            for &(x, y) in &chain.points {
                seen[y as usize * w + x as usize] += 1;
            }
        }
        for &(x, y) in &tracks.dots {
            seen[y as usize * w + x as usize] += 1;
        }
        for (i, (&n, &ink)) in seen.iter().zip(input.as_slice()).enumerate() {
            assert_eq!(n, u8::from(ink), "pixel {i} tracked {n} times (ink: {ink})");
        }

        // Fitting the chains, at default and at fuzzed parameters.
        let fuzzed = FitParams {
            tolerance,
            corner_angle,
        };
        for chain in &tracks.lines {
            let points: Vec<[f32; 2]> = chain
                .points
                .iter()
                .map(|&(x, y)| [x as f32, y as f32])
                .collect();
            for params in [FitParams::default(), fuzzed] {
                let f = fit(&points, chain.closed, &params);
                assert!(
                    !f.segments.is_empty(),
                    "fit of {} points is empty",
                    points.len()
                );
            }
        }
    }

    // Outlines: at least three points per contour.
    for contour in trace_outlines(&bitmap, min_area) {
        assert!(
            contour.points.len() >= 3,
            "contour of {} points",
            contour.points.len()
        );
    }

    // Feature transform: the nearest pixel is ink, ink is at distance 0.
    for metric in Metric::ALL {
        let Ok(ft) = feature_transform_metric(&bitmap, metric) else {
            continue;
        };
        for y in 0..h {
            for x in 0..w {
                let (nx, ny) = ft.nearest(x, y);
                assert!(
                    bitmap.get(nx, ny),
                    "{metric}: nearest of ({x}, {y}) is paper"
                );
                if bitmap.get(x, y) {
                    assert_eq!(ft.raw(x, y), 0, "{metric}: ink at ({x}, {y}) not at 0");
                }
                let raw = metric.raw(x.abs_diff(nx), y.abs_diff(ny));
                assert_eq!(ft.raw(x, y), raw, "{metric}: distance of ({x}, {y})");
            }
        }
    }

    // Morph correspondences with a shifted copy (ink shifted out is lost).
    let shifted = Bitmap::from_fn(w, h, |x, y| {
        bitmap.get_or_paper(x as isize - dx, y as isize - dy)
    });
    for metric in Metric::ALL {
        if let Ok(c) = correspondences(&bitmap, &shifted, metric) {
            assert_eq!(c.pairs.len(), c.from_a + c.from_b);
            for &[ux, uy, vx, vy] in &c.pairs {
                assert!(bitmap.get(ux as usize, uy as usize), "pair starts on paper");
                assert!(shifted.get(vx as usize, vy as usize), "pair ends on paper");
            }
        }
    }
}
