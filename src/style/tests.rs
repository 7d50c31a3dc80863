use std::collections::HashMap;

use proptest::prelude::*;

use super::*;

fn parse(text: &str) -> Result<Style, StyleErrors> {
    parse_style(text, &mut |_| None)
}

fn errors(text: &str) -> Vec<StyleError> {
    match parse(text) {
        Ok(s) => panic!("expected errors, parsed {s:?}"),
        Err(e) => {
            assert!(!e.0.is_empty());
            e.0
        }
    }
}

/// The one error of `text`.
fn error(text: &str) -> StyleError {
    let e = errors(text);
    assert_eq!(e.len(), 1, "{e:#?}");
    e.into_iter().next().unwrap()
}

fn with_files(files: &[(&str, &str)]) -> impl FnMut(&str) -> Option<String> {
    let map: HashMap<String, String> = files
        .iter()
        .map(|(k, v)| ((*k).to_owned(), (*v).to_owned()))
        .collect();
    move |name| map.get(name).cloned()
}

#[test]
fn every_builtin_parses() {
    assert_eq!(builtin_names(), ["line-drawing", "pen-and-ink", "two-tone"]);
    for name in builtin_names() {
        let style = builtin(name).unwrap_or_else(|| {
            panic!(
                "{name}: {}",
                parse(builtin_source(name).unwrap()).unwrap_err()
            )
        });
        assert_eq!(style.name, *name);
    }
    assert!(builtin("nope").is_none());
    assert!(builtin_source("nope").is_none());
}

#[test]
fn default_is_line_drawing_and_its_file_is_complete() {
    assert_eq!(builtin("line-drawing").unwrap(), Style::default());
    // line-drawing.toml writes out every key (except min_length, which it
    // leaves to the face-relative default), so the file and the Rust
    // defaults cannot drift apart silently.
    let (layer, errs) = parse_layer(builtin_source("line-drawing").unwrap());
    assert!(errs.is_empty());
    for (spec, v) in SPECS.iter().zip(&layer.values) {
        let left_out = (spec.table, spec.key) == ("detail", "min_length");
        assert_eq!(v.is_some(), !left_out, "[{}] {}", spec.table, spec.key);
    }
}

#[test]
fn builtins_differ_in_kind() {
    let line = builtin("line-drawing").unwrap();
    let pen = builtin("pen-and-ink").unwrap();
    let two = builtin("two-tone").unwrap();

    assert_eq!(line.paper.color, Color::WHITE);
    assert_eq!(line.base.mode, BaseMode::None);
    assert!(line.lines.draw && !two.lines.draw);
    assert_eq!(line.lines.color, Color::BLACK);
    assert!(line.lines.width_max > line.lines.width_min);
    assert_eq!(line.detail.width, 1.0);
    assert_eq!(line.detail.taper, 0.0);
    assert_eq!(line.detail.color, Color::BLACK);

    assert_ne!(pen.paper.color, Color::WHITE);
    assert_eq!(pen.base.mode, BaseMode::None);
    assert!(pen.hatch.draw && !line.hatch.draw && !two.hatch.draw);
    assert!(pen.lines.draw);
    // Full ink everywhere, at a width no renderer loses.
    assert!(pen.hatch.width >= 0.8 && pen.lines.width_min >= 0.8);
    assert_eq!((pen.detail.intensity, pen.lines.intensity), (1.0, 1.0));
    assert!((pen.detail.taper - 0.3).abs() < 0.05);
    assert!((pen.detail.width - 1.4).abs() < 0.2);
    assert!(pen.detail.jitter > 0.0);
    let ink = pen.detail.color;
    assert_ne!(ink, Color::BLACK);
    assert!(ink.r > ink.b && ink.r < 64, "brown-black: {ink}");
    assert!(builtin_source("pen-and-ink")
        .unwrap()
        .contains("extends = \"line-drawing\""));

    assert_eq!(two.base.mode, BaseMode::Fill);
    assert_eq!(two.base.color, Color::BLACK);
    assert!((two.detail.width - 1.2).abs() < 1e-6);
    assert_eq!(two.detail.intensity, 1.0);
}

#[test]
fn empty_file_gives_defaults_without_a_name() {
    let style = parse("").unwrap();
    assert_eq!(
        style,
        Style {
            name: String::new(),
            ..Style::default()
        }
    );
    assert!(style.detail.min_length.is_unset());
}

#[test]
fn one_key_over_pen_and_ink_changes_only_that_key() {
    let pen = builtin("pen-and-ink").unwrap();
    let pack = "name = \"pen-and-ink\"\nextends = \"pen-and-ink\"\n[hatch]\nspacing = 5\n";
    let style = parse(pack).unwrap();
    let mut expected = pen.clone();
    expected.hatch.spacing = 5.0;
    assert_eq!(style, expected);
    // And in the written-out form exactly one line differs.
    let (a, b) = (pen.to_toml(), style.to_toml());
    let diff: Vec<_> = a.lines().zip(b.lines()).filter(|(x, y)| x != y).collect();
    assert_eq!(diff, [("spacing = 6.2", "spacing = 5.0")]);
}

#[test]
fn child_overrides_key_by_key_across_generations() {
    let mut resolve = with_files(&[
        ("a.toml", "extends = \"b.toml\"\n[detail]\nwidth = 3\n"),
        (
            "b.toml",
            "extends = \"two-tone\"\n[detail]\nwidth = 2\ntaper = 0.1\n",
        ),
    ]);
    let s = parse_style(
        "extends = \"a.toml\"\n[paper]\ncolor = \"#eee\"\n",
        &mut resolve,
    )
    .unwrap();
    assert_eq!(s.paper.color, Color::new(0xee, 0xee, 0xee));
    assert_eq!(s.detail.width, 3.0);
    assert_eq!(s.detail.taper, 0.1);
    assert_eq!(s.base.mode, BaseMode::Fill);
    assert_eq!(s.name, "");
}

#[test]
fn resolver_is_asked_before_the_builtins() {
    let mut asked = Vec::new();
    let mut resolve = |name: &str| {
        asked.push(name.to_owned());
        (name == "two-tone").then(|| "[detail]\nwidth = 9\n".to_owned())
    };
    let s = parse_style("extends = \"two-tone\"", &mut resolve).unwrap();
    assert_eq!(s.detail.width, 9.0);
    assert_eq!(s.base.mode, BaseMode::None); // the override has no extends
    assert_eq!(asked, ["two-tone"]);
}

#[test]
fn all_errors_are_reported_with_positions() {
    let text = "name = \"bad\"\n[detail]\nwidht = 2\nintensity = 1.5\n[base]\ncolor = \"red\"\n";
    let e = errors(text);
    assert_eq!(e.len(), 3, "{e:#?}");
    assert_eq!((e[0].line, e[0].column), (3, 1));
    assert!(e[0].message.contains("widht"));
    assert_eq!((e[1].line, e[1].column), (4, 13));
    assert!(e[1].message.contains("between 0 and 1"), "{}", e[1].message);
    assert_eq!((e[2].line, e[2].column), (6, 9));
    assert!(e[2].message.contains("#rrggbb"));
    // Display: one error per line.
    let shown = StyleErrors(e).to_string();
    assert_eq!(shown.lines().count(), 3);
    assert!(shown.starts_with("line 3, column 1: unknown key `widht` in [detail]"));
}

#[test]
fn typo_suggestions() {
    let e = error("[detail]\nwidht = 2\n");
    assert_eq!(e.suggestion.as_deref(), Some("width"));
    assert!(e.to_string().ends_with("(did you mean `width`?)"), "{e}");

    let e = error("[detial]\nwidth = 2\n");
    assert_eq!((e.line, e.column), (1, 2));
    assert!(
        e.message.starts_with("unknown table `detial`"),
        "{}",
        e.message
    );
    assert_eq!(e.suggestion.as_deref(), Some("detail"));

    let e = error("[fit]\ntol = 1\n");
    assert_eq!(e.suggestion.as_deref(), Some("tolerance"));

    let e = error("[base]\nmode = \"hatched\"\n");
    assert_eq!(e.suggestion.as_deref(), Some("hatch"));
    assert!(e
        .message
        .contains("\"fill\", \"outline\", \"hatch\", \"none\""));

    // A key in the wrong table points to where it belongs.
    let e = error("width = 1\n");
    assert_eq!(e.suggestion.as_deref(), Some("[detail] width"));
    let e = error("[base]\nwidth = 1\n");
    assert_eq!(e.suggestion.as_deref(), Some("[detail] width"));

    let e = error("[detail]\nmin_length = { le = 3 }\n");
    assert_eq!(e.suggestion.as_deref(), Some("LE"));

    let e = error("extnds = \"two-tone\"\n");
    assert_eq!(e.suggestion.as_deref(), Some("extends"));

    // Nothing close: no suggestion.
    let e = error("[detail]\nzzzzzz = 1\n");
    assert_eq!(e.suggestion, None);
}

#[test]
fn colours() {
    let c: Color = "#1A2b3C".parse().unwrap();
    assert_eq!(c, Color::new(0x1a, 0x2b, 0x3c));
    assert_eq!(c.to_hex(), "#1a2b3c");
    assert_eq!(c.to_string(), "#1a2b3c");
    assert_eq!("#abc".parse::<Color>().unwrap().to_hex(), "#aabbcc");
    for bad in [
        "#000000\" onload=\"x",
        "#12345",
        "red",
        "",
        "#",
        "#gggggg",
        " #000000",
        "#000000 ",
        "#0000000",
        "000000",
        "#+12345",
        "#１２３",
    ] {
        assert!(bad.parse::<Color>().is_err(), "{bad:?}");
        let text = format!("[paper]\ncolor = {:?}\n", bad);
        let e = error(&text);
        assert_eq!((e.line, e.column), (2, 9), "{bad:?}");
        assert!(e.message.contains("#rrggbb"), "{}", e.message);
    }
    let e = error("[detail]\ncolor = 0x000000\n");
    assert!(e.message.contains("found an integer"), "{}", e.message);
}

#[test]
fn numbers_out_of_range() {
    let e = error("[detail]\nwidth = -1\n");
    assert_eq!((e.line, e.column), (2, 9));
    assert_eq!(
        e.message, "`width` must be between 0.05 and 50 px, found -1",
        "{}",
        e.message
    );
    let e = error("[detail]\nintensity = 1.01\n");
    assert!(e.message.contains("between 0 and 1"), "{}", e.message);
    for bad in [
        "[detail]\nwidth = nan\n",
        "[detail]\nwidth = inf\n",
        "[detail]\nwidth = -inf\n",
        "[detail]\nwidth = 1e40\n",
        "[detail]\ntaper = 0.51\n",
        "[detail]\njitter = 6\n",
        "[detail]\ndot_radius = -0.1\n",
        "[detail]\nseed = -1\n",
        "[base]\nmin_area = -4\n",
        "[base]\nmin_area = 1_000_001\n",
        "[base]\nopacity = 2\n",
        "[base]\nhatch_angle = 181\n",
        "[base]\nhatch_spacing = 0.4\n",
        "[base]\nhatch_width = 0\n",
        "[base]\noutline_width = 51\n",
        // A width of 0 is a hairline in tiny-skia and nothing in SVG.
        "[base]\noutline_width = 0\n",
        "[fit]\ntolerance = 0\n",
        "[fit]\ncorner_angle = 180\n",
        "[detail]\nmin_length = 10001\n",
        "[detail]\nmin_length = { FH = -1 }\n",
        "[detail]\nwidth = 99999999999999999999\n",
    ] {
        let e = error(bad);
        assert_eq!(e.line, 2, "{bad}: {e}");
    }
    // The edges of the ranges are allowed; integers are accepted as numbers.
    let s = parse(
        "[base]\nhatch_angle = -180\nmin_area = 1_000_000\nopacity = 0\n\
         [detail]\nwidth = 0.05\ntaper = 0.5\nseed = 0xffff_ffff_ffff_ffff\n\
         [fit]\ncorner_angle = 179\n",
    )
    .unwrap();
    assert_eq!(s.base.hatch_angle, -180.0);
    assert_eq!(s.base.min_area, 1_000_000);
    assert_eq!(s.detail.seed, u64::MAX);
    assert_eq!(s.fit.corner_angle, 179.0);
}

#[test]
fn wrong_types() {
    let cases = [
        (
            "[detail]\nwidth = \"x\"\n",
            "must be a number (between 0.05 and 50 px), found a string",
        ),
        (
            "[detail]\ndots = 1\n",
            "must be one of \"freckles\", \"all\", \"none\", found an integer",
        ),
        (
            "[lines]\ndraw = 1\n",
            "must be true or false, found an integer",
        ),
        (
            "[detail]\ncap = 3\n",
            "must be one of \"butt\", \"round\", \"square\"",
        ),
        (
            "[detail]\nseed = 1.5\n",
            "must be an integer 0 or more, found a float",
        ),
        (
            "[base]\nmin_area = 4.0\n",
            "must be an integer between 0 and 1000000 square px",
        ),
        ("[base]\ncross_hatch = \"yes\"\n", "found a string"),
        ("[detail]\nwidth = [1, 2]\n", "found an array"),
        ("[detail]\nwidth = 1979-05-27\n", "found a date-time"),
        ("[detail]\nwidth = { px = 1 }\n", "found a table"),
        ("[detail]\nmin_length = \"x\"\n", "or a table of windows"),
    ];
    for (text, want) in cases {
        let e = error(text);
        assert_eq!(e.line, 2, "{text}");
        assert!(e.message.contains(want), "{text}: {}", e.message);
    }
    let e = error("paper = 5\n");
    assert!(
        e.message.contains("`paper` must be a table"),
        "{}",
        e.message
    );
    let e = error("name = 3\n");
    assert!(e.message.contains("`name` must be a string"));
    let e = error("extends = true\n");
    assert!(e.message.contains("`extends` must be a string"));
    let e = error("name = \"a<b\"\n");
    assert!(e.message.contains("letters, digits"));
    let e = error("extends = \"\"\n");
    assert!(e.message.contains("1 to 1024"));
}

#[test]
fn unknown_table() {
    let e = error("[colours]\npaper = \"#fff\"\n");
    assert_eq!((e.line, e.column), (1, 2));
    assert!(
        e.message.starts_with("unknown table `colours`"),
        "{}",
        e.message
    );
    assert_eq!(e.suggestion, None);
    let e = error("[base.hatch]\nangle = 3\n");
    assert!(
        e.message.contains("unknown key `hatch` in [base]"),
        "{}",
        e.message
    );
    assert_eq!(e.suggestion.as_deref(), Some("hatch_angle"));
}

#[test]
fn extends_cycle() {
    let mut resolve = with_files(&[("a", "extends = \"b\"\n"), ("b", "extends = \"a\"\n")]);
    let e = parse_style("name = \"x\"\nextends = \"a\"\n", &mut resolve).unwrap_err();
    assert_eq!(e.0.len(), 1, "{e}");
    let e = &e.0[0];
    assert_eq!((e.line, e.column), (2, 11));
    assert!(
        e.message.contains("cycle: \"a\" -> \"b\" -> \"a\""),
        "{}",
        e.message
    );
    // A file extending itself.
    let mut resolve = with_files(&[("self", "extends = \"self\"\n")]);
    let e = parse_style("extends = \"self\"", &mut resolve).unwrap_err();
    assert!(e.to_string().contains("cycle"));
}

#[test]
fn extends_depth_limit() {
    // s1 extends s2 ... extends s{n}; s{n} extends nothing.
    let files = |n: usize| -> Vec<(String, String)> {
        (1..=n)
            .map(|i| {
                let text = if i < n {
                    format!("extends = \"s{}\"\n[detail]\nwidth = {i}\n", i + 1)
                } else {
                    "[detail]\ntaper = 0.2\n".to_owned()
                };
                (format!("s{i}"), text)
            })
            .collect()
    };
    let run = |n: usize| {
        let f = files(n);
        let refs: Vec<(&str, &str)> = f.iter().map(|(a, b)| (a.as_str(), b.as_str())).collect();
        parse_style("extends = \"s1\"\n", &mut with_files(&refs))
    };
    let s = run(MAX_EXTENDS_DEPTH).unwrap();
    assert_eq!(s.detail.width, 1.0);
    assert_eq!(s.detail.taper, 0.2);
    let e = run(MAX_EXTENDS_DEPTH + 1).unwrap_err();
    assert_eq!(e.0.len(), 1);
    assert!(e.0[0].message.contains("deeper than 8"), "{e}");
    assert!(e.0[0].message.contains("\"s9\""), "{e}");
}

#[test]
fn unknown_parent() {
    let e = error("extends = \"pen-and-inc\"\n");
    assert_eq!((e.line, e.column), (1, 11));
    assert!(
        e.message.contains("unknown parent style \"pen-and-inc\""),
        "{}",
        e.message
    );
    assert_eq!(e.suggestion.as_deref(), Some("pen-and-ink"));
    // Unknown grandparent.
    let mut resolve = with_files(&[("p", "extends = \"gone\"\n")]);
    let e = parse_style("extends = \"p\"\n", &mut resolve).unwrap_err();
    assert!(e.to_string().contains("\"p\" -> \"gone\""), "{e}");
}

#[test]
fn errors_in_a_parent_are_reported_at_extends() {
    let mut resolve = with_files(&[("p.toml", "[detail]\nwidht = 1\nwidth = -3\n")]);
    let e = parse_style("name = \"c\"\n\nextends = \"p.toml\"\n", &mut resolve).unwrap_err();
    assert_eq!(e.0.len(), 2, "{e}");
    for err in &e.0 {
        assert_eq!((err.line, err.column), (3, 11));
        assert!(
            err.message.starts_with("in parent \"p.toml\", line "),
            "{}",
            err.message
        );
    }
    assert!(e.0.iter().any(|x| x.suggestion.as_deref() == Some("width")));
    assert!(e.0.iter().any(|x| x.message.contains("line 3, column 9")));
}

#[test]
fn size_limit() {
    let line = "# padding padding padding padding padding padding padding padding\n";
    let mut text = String::new();
    while text.len() + line.len() <= MAX_STYLE_BYTES {
        text.push_str(line);
    }
    text.push_str(&"#".repeat(MAX_STYLE_BYTES - text.len()));
    assert_eq!(text.len(), MAX_STYLE_BYTES);
    assert!(parse(&text).is_ok());
    text.push('\n');
    let e = error(&text);
    assert_eq!((e.line, e.column), (1, 1));
    assert!(e.message.contains("256 KiB"), "{}", e.message);
    // Also for a parent.
    let mut resolve = move |_: &str| Some(text.clone());
    let e = parse_style("extends = \"big\"", &mut resolve).unwrap_err();
    assert!(e.to_string().contains("256 KiB"));
}

#[test]
fn min_length_as_number_and_table() {
    let s = parse("[detail]\nmin_length = 7\n").unwrap();
    assert_eq!(s.detail.min_length, MinLength::uniform(7.0));
    let s = parse("[detail]\nmin_length = 0.0\n").unwrap();
    assert_eq!(s.detail.min_length.per_window, [Some(0.0); 5]);

    let s = parse("[detail]\nmin_length = { LE = 5, RC = 12.5 }\n").unwrap();
    assert_eq!(
        s.detail.min_length.per_window,
        [Some(5.0), None, None, Some(12.5), None]
    );
    assert_eq!(
        s.detail.min_length.resolve([1.0, 2.0, 3.0, 4.0, 5.0]),
        [5.0, 2.0, 3.0, 12.5, 5.0]
    );

    let s = parse("[detail.min_length]\nFH = 8\nLC = 12\n").unwrap();
    assert_eq!(
        s.detail.min_length.per_window,
        [None, None, Some(12.0), None, Some(8.0)]
    );
    let s = parse("[detail]\nmin_length = {}\n").unwrap();
    assert!(s.detail.min_length.is_unset());

    // A child's min_length replaces the parent's whole.
    let mut resolve = with_files(&[("p", "[detail]\nmin_length = 3\n")]);
    let s = parse_style(
        "extends = \"p\"\n[detail]\nmin_length = { LE = 5 }\n",
        &mut resolve,
    )
    .unwrap();
    assert_eq!(
        s.detail.min_length.per_window,
        [Some(5.0), None, None, None, None]
    );

    // Every bad window is reported.
    let e = errors("[detail]\nmin_length = { LE = -1, XX = 2, FH = \"a\" }\n");
    assert_eq!(e.len(), 3, "{e:#?}");
    assert!(e.iter().all(|x| x.line == 2));
    assert!(e.iter().any(|x| x.message.contains("unknown window `XX`")));
}

#[test]
fn syntax_errors_are_reported_once_per_line() {
    let e = errors("[detail]\nwidth = \nintensity = 2\n");
    assert_eq!(e.len(), 2, "{e:#?}");
    assert_eq!(e[0].line, 2);
    assert_eq!(e[1].line, 3);
    let e = error("[detail]\nwidth = 1\nwidth = 2\n");
    assert_eq!(e.line, 3);
    assert!(e.message.contains("duplicate key"), "{}", e.message);
    let e = error("[detail\n");
    assert_eq!(e.line, 1);
}

#[test]
fn pathological_files_are_handled_quickly() {
    let start = std::time::Instant::now();
    // Tens of thousands of errors: unknown keys, bad values, broken lines.
    let mut text = String::from("[detail]\n");
    let mut i = 0;
    while text.len() < MAX_STYLE_BYTES - 64 {
        text.push_str(&match i % 3 {
            0 => format!("widht{i} = 1\n"),
            1 => format!("k{i} = \n"),
            _ => format!("[detail.min_length{i}]\n"),
        });
        i += 1;
    }
    let e = errors(&text);
    assert!(e.len() > 10_000, "{}", e.len());
    // One long line of many errors.
    let mut line = String::from("detail = { ");
    let mut i = 0;
    while line.len() < MAX_STYLE_BYTES - 64 {
        line.push_str(&format!("q{i} = 1, "));
        i += 1;
    }
    line.push_str("width = 1 }\n");
    let e = errors(&line);
    assert!(e.len() > 10_000, "{}", e.len());
    // Deep nesting.
    let deep = format!("x = {}{}\n", "[".repeat(10_000), "]".repeat(10_000));
    assert!(parse(&deep).is_err());
    let deep = format!("x = {}1{}\n", "{a = ".repeat(5_000), "}".repeat(5_000));
    assert!(parse(&deep).is_err());
    assert!(start.elapsed().as_secs() < 20, "{:?}", start.elapsed());
}

#[test]
fn columns_count_characters() {
    let e = error("name = \"é\" # ü\n[detail] # ünïcödé\n  \"wïdth\" = 1\n");
    assert_eq!((e.line, e.column), (3, 3));
}

#[test]
fn messages_do_not_echo_raw_control_characters() {
    let e = error("[paper]\ncolor = \"\\u001b[31m#fff\"\n");
    assert!(!e.message.contains('\u{1b}'), "{:?}", e.message);
    let e = error("[detail]\n\"w\\u001bx\" = 1\n");
    assert!(!e.message.contains('\u{1b}'), "{:?}", e.message);
}

#[test]
fn to_toml_round_trips() {
    for name in builtin_names() {
        let s = builtin(name).unwrap();
        assert_eq!(parse(&s.to_toml()).unwrap(), s, "{name}");
    }
    let mut s = Style {
        name: String::new(),
        ..Style::default()
    };
    s.detail.min_length.per_window = [Some(1.5), None, Some(0.1), None, None];
    s.detail.seed = u64::MAX;
    s.base.hatch_angle = -33.333;
    assert_eq!(parse(&s.to_toml()).unwrap(), s);
    s.detail.min_length = MinLength::uniform(4.0);
    assert!(s.to_toml().contains("min_length = 4.0\n"));
    assert_eq!(parse(&s.to_toml()).unwrap(), s);
}

#[test]
fn readme_documents_every_key() {
    let readme = include_str!("../../styles/README.md");
    for spec in SPECS {
        assert!(
            readme.contains(&format!("| `{}` |", spec.key)),
            "README lacks the row of [{}] {}",
            spec.table,
            spec.key
        );
    }
    for t in TABLES {
        assert!(readme.contains(&format!("[{t}]")), "{t}");
    }
    for cmd in ["style list", "style check", "style preview"] {
        assert!(readme.contains(cmd), "{cmd}");
    }
}

#[test]
fn suggest_and_distance() {
    assert_eq!(edit_distance("widht", "width"), 1);
    assert_eq!(edit_distance("", "abc"), 3);
    assert_eq!(edit_distance("kitten", "sitting"), 3);
    assert_eq!(suggest("x", &["y", "cap"]), None);
    assert_eq!(
        suggest("colour", &["color", "cap"]).as_deref(),
        Some("color")
    );
    assert_eq!(suggest("", &["a"]), None);
}

/// A TOML value, possibly wrong, for the random style files.
fn any_value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|x| format!("{x:?}")),
        (-1000.0f64..1000.0).prop_map(|x| format!("{x}")),
        any::<i64>().prop_map(|x| x.to_string()),
        (0i64..100).prop_map(|x| x.to_string()),
        any::<bool>().prop_map(|x| x.to_string()),
        "#[0-9a-fA-F]{0,7}".prop_map(|s| format!("\"{s}\"")),
        prop::sample::select(vec![
            "\"fill\"",
            "\"outline\"",
            "\"hatch\"",
            "\"none\"",
            "\"round\"",
            "\"butt\"",
            "\"miter\"",
            "\"bevel\"",
            "\"square\"",
            "\"hatched\"",
            "[1, 2]",
            "{}",
            "{ LE = 5 }",
            "{ LE = 5, FH = -1, zz = 2 }",
            "1979-05-27",
            "nan",
            "-inf",
            "\"#000000\\\" onload=\\\"x\"",
            "\"pen-and-ink\"",
            "\"line-drawing\"",
            "\"two-tone\"",
            "\"nope\"",
            "",
        ])
        .prop_map(str::to_owned),
        "\\PC{0,12}".prop_map(|s| format!("{s:?}")),
    ]
}

fn any_key() -> impl Strategy<Value = String> {
    let mut keys: Vec<&'static str> = SPECS.iter().map(|s| s.key).collect();
    keys.extend([
        "name",
        "extends",
        "widht",
        "LE",
        "FH",
        "x",
        "paper",
        "min_length.LE",
        "\"q r\"",
    ]);
    prop::sample::select(keys).prop_map(str::to_owned)
}

fn any_table() -> impl Strategy<Value = String> {
    prop::sample::select(vec![
        "",
        "[paper]",
        "[base]",
        "[detail]",
        "[fit]",
        "[detial]",
        "[detail.min_length]",
        "[[base]]",
        "[base.x]",
    ])
    .prop_map(str::to_owned)
}

proptest! {
    // 256 cases by default; PROPTEST_CASES=N runs more.

    #[test]
    fn never_panics_on_random_text(text in "\\PC{0,300}") {
        let _ = parse(&text);
    }

    #[test]
    fn never_panics_on_tomlish_text(text in "[a-z_=\\[\\]\"'#{}., \n0-9+-]{0,300}") {
        let _ = parse(&text);
    }

    #[test]
    fn random_key_values_parse_or_report(
        lines in prop::collection::vec((any_table(), any_key(), any_value()), 0..12)
    ) {
        let mut text = String::new();
        for (t, k, v) in &lines {
            if !t.is_empty() {
                text.push_str(t);
                text.push('\n');
            }
            text.push_str(&format!("{k} = {v}\n"));
        }
        let mut resolve = |name: &str| (name == "loop").then(|| "extends = \"loop\"".to_owned());
        match parse_style(&text, &mut resolve) {
            Ok(style) => {
                // A resolved style is always in range: it writes out and
                // reads back unchanged.
                let again = parse(&style.to_toml());
                prop_assert_eq!(again, Ok(style));
            }
            Err(e) => {
                prop_assert!(!e.0.is_empty());
                let lines = text.lines().count().max(1);
                for err in &e.0 {
                    prop_assert!(err.line >= 1 && err.line <= lines + 1, "{}", err);
                    prop_assert!(err.column >= 1);
                    prop_assert!(!err.message.is_empty());
                }
            }
        }
    }

    #[test]
    fn colour_parse_is_total(s in "\\PC{0,10}", r: u8, g: u8, b: u8) {
        let _ = s.parse::<Color>();
        let c = Color::new(r, g, b);
        prop_assert_eq!(c.to_hex().parse::<Color>(), Ok(c));
    }
}
