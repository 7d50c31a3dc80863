//! The pen-plotter SVG: strokes only, millimetres, a layer per pen, and an
//! order that cuts the pen's travel in the air.

mod common;

use common::{linemorph, ok, sample, scratch};

/// The pen-down and pen-up lengths the command prints, metres.
fn lengths(stderr: &[u8]) -> (f64, f64) {
    let text = String::from_utf8_lossy(stderr);
    let grab = |key: &str| -> f64 {
        let i = text
            .find(key)
            .unwrap_or_else(|| panic!("no {key:?} in {text}"))
            + key.len();
        text[i..]
            .trim_start()
            .split(' ')
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    (grab("pen down"), grab("pen up"))
}

#[test]
fn plotter_svg_is_strokes_in_mm_on_layers_in_a_short_order() {
    let dir = scratch("plotter");
    let photo = sample("grace_hopper.jpg");
    let run = |order: &str, name: &str| {
        let out = dir.join(name);
        let o = ok(&[
            "portrait".as_ref(),
            photo.as_os_str(),
            "--style".as_ref(),
            "pen-and-ink".as_ref(),
            "--plotter".as_ref(),
            "--paper".as_ref(),
            "A4".as_ref(),
            "--plot-order".as_ref(),
            order.as_ref(),
            "-o".as_ref(),
            out.as_os_str(),
        ]);
        (std::fs::read_to_string(out).unwrap(), lengths(&o.stderr))
    };
    let (svg, (down, up)) = run("optimized", "p.svg");
    let (_, (down0, up0)) = run("none", "p0.svg");
    let (_, (down1, up1)) = run("greedy", "p1.svg");
    assert!(svg.contains("width=\"210mm\" height=\"297mm\" viewBox=\"0 0 210 297\""));
    assert!(svg.contains("inkscape:groupmode=\"layer\" inkscape:label=\"1 #1c1611\""));
    // Nothing a pen cannot draw: no fills, no curves, no images.
    assert!(!svg.contains("fill=\"#") && svg.contains("fill=\"none\""));
    assert!(!svg.contains(" C") && !svg.contains("<image"));
    // Every point on the sheet.
    for d in svg.split("d=\"").skip(1) {
        let d = &d[..d.find('"').unwrap()];
        for n in d.split(['M', 'L', ' ']).filter(|s| !s.is_empty()) {
            let v: f64 = n.parse().unwrap();
            assert!((0.0..=297.0).contains(&v), "{v}");
        }
    }
    // The same ink, far less travel; 2-opt never worse than greedy.
    assert!((down - down0).abs() < 0.01 * down0, "{down} vs {down0}");
    assert!((down1 - down).abs() < 1e-6 + 0.001 * down);
    assert!(up < up0 / 10.0, "ordered {up} m against {up0} m");
    assert!(up <= up1, "2-opt {up} against greedy {up1}");
    eprintln!("pen down {down} m; pen up: as listed {up0} m, greedy {up1} m, 2-opt {up} m");
}

#[test]
fn plotter_flags_are_checked() {
    let dir = scratch("plotter-bad");
    let photo = sample("grace_hopper.jpg");
    for (flags, msg) in [
        (vec!["--plotter", "-o", "x.png"], "--plotter writes an SVG"),
        (
            vec!["--plotter", "--paper", "B9", "-o", "x.svg"],
            "--paper B9",
        ),
        (
            vec!["--plotter", "--margin", "200", "-o", "x.svg"],
            "margins narrower",
        ),
        (vec!["--paper", "A3", "-o", "x.svg"], "--plotter"),
    ] {
        let mut args: Vec<std::ffi::OsString> = vec!["portrait".into(), photo.clone().into()];
        for f in flags {
            args.push(if f.starts_with('x') {
                dir.join(f).into()
            } else {
                f.into()
            });
        }
        let o = linemorph(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(msg), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}
