//! Our outputs in the real clients that play them: the HTML viewer and the
//! animated SVG in headless Chromium, driven from its command line
//! (`--dump-dom`, `--screenshot`) with no network and a fresh profile per
//! run, and portraits rasterised by librsvg (`rsvg-convert`) and Chromium
//! against our own renderer.
//!
//! Lottie documents are played by lottie-web (its SVG renderer) in the
//! same headless Chromium.
//!
//! These tests need Debian's `chromium` and `librsvg2-bin`, and lottie-web
//! from the npm registry in `.ci/node` (`.ci/run` installs all three; the
//! tests never fetch anything). Without them they are reported as ignored, with the
//! reason, never as passed; with `LINEMORPH_REQUIRE_BROWSER=1` (set by
//! `.ci/run`) a missing client fails them instead. The file has its own
//! harness (libtest-mimic) because only a runtime check can tell whether
//! the clients are there.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{ok as linemorph, sample, scratch};
use libtest_mimic::{Arguments, Failed, Trial};
use linemorph::raster::dt::feature_transform;
use linemorph::raster::Bitmap;

/// A program a test needs.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Client {
    Chromium,
    Rsvg,
    LottieWeb,
}

impl Client {
    fn found(self) -> bool {
        match self {
            Client::Chromium => find_chromium().is_some(),
            Client::Rsvg => find_on_path(&["rsvg-convert"]).is_some(),
            Client::LottieWeb => lottie_web().is_file(),
        }
    }

    fn how_to_install(self) -> &'static str {
        match self {
            Client::Chromium => {
                "Chromium not found (install Debian's package with `apt-get install chromium`, \
                 or set CHROMIUM to its path)"
            }
            Client::Rsvg => {
                "rsvg-convert not found (install Debian's package with \
                 `apt-get install librsvg2-bin`)"
            }
            Client::LottieWeb => {
                "lottie-web not found (install it from the npm registry with \
                 `npm install --prefix .ci/node lottie-web@5`, as .ci/run does)"
            }
        }
    }
}

type Test = (&'static str, fn(), &'static [Client]);

const TESTS: [Test; 5] = [
    (
        "viewer_shows_more_lines_when_zoomed",
        viewer_shows_more_lines_when_zoomed,
        &[Client::Chromium],
    ),
    (
        "animated_svg_in_the_browser_matches_the_end_frames",
        animated_svg_in_the_browser_matches_the_end_frames,
        &[Client::Chromium],
    ),
    (
        "player_page_runs_and_seeks",
        player_page_runs_and_seeks,
        &[Client::Chromium],
    ),
    (
        "pen_and_ink_looks_the_same_in_librsvg_and_chromium",
        pen_and_ink_looks_the_same_in_librsvg_and_chromium,
        &[Client::Rsvg, Client::Chromium],
    ),
    (
        "lottie_in_lottie_web_matches_the_end_frames",
        lottie_in_lottie_web_matches_the_end_frames,
        &[Client::LottieWeb, Client::Chromium],
    ),
];

fn main() -> std::process::ExitCode {
    let args = Arguments::from_args();
    let required = std::env::var_os("LINEMORPH_REQUIRE_BROWSER").is_some_and(|v| v == "1");
    let missing: Vec<Client> = [Client::Chromium, Client::Rsvg, Client::LottieWeb]
        .into_iter()
        .filter(|c| !c.found())
        .collect();
    if !required {
        for c in &missing {
            eprintln!("tests that need it are ignored: {}", c.how_to_install());
        }
    }
    let trials = TESTS
        .iter()
        .map(|&(name, test, needs)| {
            let lacking: Vec<Client> = needs
                .iter()
                .copied()
                .filter(|c| missing.contains(c))
                .collect();
            let ignored = !lacking.is_empty() && !required;
            Trial::test(name, move || {
                if let Some(c) = lacking.first() {
                    return Err(Failed::from(format!(
                        "required (LINEMORPH_REQUIRE_BROWSER=1) but {}",
                        c.how_to_install()
                    )));
                }
                test();
                Ok(())
            })
            .with_ignored_flag(ignored)
        })
        .collect();
    libtest_mimic::run(&args, trials).exit_code()
}

/// The first of `names` found on the `PATH`.
fn find_on_path(names: &[&str]) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|dir| names.iter().map(move |n| dir.join(n)))
        .find(|c| c.is_file())
}

/// Chromium's path: `$CHROMIUM`, else `chromium` or `chromium-browser` on
/// the `PATH`.
fn find_chromium() -> Option<PathBuf> {
    if let Some(c) = std::env::var_os("CHROMIUM").filter(|c| !c.is_empty()) {
        return Some(PathBuf::from(c)).filter(|c| c.exists());
    }
    find_on_path(&["chromium", "chromium-browser"])
}

/// lottie-web's player script, where `.ci/run` installs it.
fn lottie_web() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(".ci/node/node_modules/lottie-web/build/player/lottie.min.js")
}

fn chromium() -> PathBuf {
    find_chromium().expect("checked before the tests run")
}

/// Runs headless Chromium on a URL with extra flags; returns stdout and
/// stderr (where console messages are logged). Both go to files rather
/// than pipes: Chromium's helper processes can outlive it holding a pipe
/// open, and reading to its end would wait for them.
fn browse(dir: &Path, url: &str, extra: &[String]) -> (String, String) {
    // Headless Chromium now and then never finishes a run (seen with a
    // virtual-time budget on an animated page, on a loaded machine), so
    // each run has a deadline and is retried a few times.
    for _attempt in 0..3 {
        if let Some(out) = browse_once(dir, url, extra, BROWSER_DEADLINE) {
            return out;
        }
        eprintln!("chromium did not finish {url} within {BROWSER_DEADLINE:?}; retrying");
    }
    panic!("chromium did not finish {url} in three attempts of {BROWSER_DEADLINE:?}");
}

/// How long one headless Chromium run may take; a normal one takes 1–3 s.
const BROWSER_DEADLINE: std::time::Duration = std::time::Duration::from_secs(60);

/// One Chromium run; `None` when it had to be killed at the deadline.
fn browse_once(
    dir: &Path,
    url: &str,
    extra: &[String],
    deadline: std::time::Duration,
) -> Option<(String, String)> {
    let n = rand_suffix();
    let profile = dir.join(format!("profile-{n}"));
    let (out_path, err_path) = (
        dir.join(format!("stdout-{n}.txt")),
        dir.join(format!("stderr-{n}.txt")),
    );
    let mut child = Command::new(chromium())
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--disable-quic",
            "--hide-scrollbars",
            // A screenshot waits for every tile to be rastered: without it,
            // on a loaded machine, a corner of the page came out blank (a
            // lottie-web frame missed the lower right of the face, three
            // tries alike).
            "--run-all-compositor-stages-before-draw",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(url)
        .stdin(std::process::Stdio::null())
        .stdout(std::fs::File::create(&out_path).unwrap())
        .stderr(std::fs::File::create(&err_path).unwrap())
        .spawn()
        .expect("chromium runs");
    let started = std::time::Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if started.elapsed() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            let _ = std::fs::remove_dir_all(&profile);
            return None;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    };
    assert!(status.success(), "chromium failed on {url}: {status}");
    let _ = std::fs::remove_dir_all(&profile);
    let read = |p: &Path| std::fs::read_to_string(p).unwrap_or_default();
    Some((read(&out_path), read(&err_path)))
}

fn rand_suffix() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static N: AtomicU64 = AtomicU64::new(0);
    N.fetch_add(1, Ordering::Relaxed)
}

fn url(p: &Path) -> String {
    format!("file://{}", p.display())
}

/// Console errors from Chromium's log (uncaught exceptions, console.error).
fn console_errors(stderr: &str) -> Vec<&str> {
    stderr
        .lines()
        .filter(|l| {
            l.contains("CONSOLE")
                && (l.contains("Uncaught") || l.contains("Error") || l.contains("error"))
        })
        .collect()
}

fn attr<'a>(text: &'a str, name: &str) -> Option<&'a str> {
    let key = format!("{name}=\"");
    let i = text.find(&key)? + key.len();
    Some(&text[i..i + text[i..].find('"')?])
}

fn viewer_shows_more_lines_when_zoomed() {
    let dir = scratch("viewer");
    let html = dir.join("portrait.html");
    linemorph(&[
        "portrait".as_ref(),
        sample("grace_hopper.jpg").as_os_str(),
        "-o".as_ref(),
        html.as_os_str(),
    ]);
    let page = std::fs::read_to_string(&html).unwrap();
    assert!(
        !page.contains("src=\"http") && !page.contains("href=\"http"),
        "no network resources"
    );

    // The count the page should show at zoom 1: strokes with data-length ≥ their window's threshold.
    let thresholds: Vec<(String, f64)> = ["le", "re", "lc", "rc", "fh"]
        .iter()
        .map(|w| {
            (
                w.to_uppercase(),
                attr(&page, &format!("data-lod-{w}"))
                    .unwrap()
                    .parse()
                    .unwrap(),
            )
        })
        .collect();
    let mut expected = 0;
    let mut rest = page.as_str();
    while let Some(i) = rest.find("data-length=\"") {
        let tag_start = rest[..i].rfind('<').unwrap();
        let tag = &rest[tag_start..i + rest[i..].find('>').unwrap()];
        let len: f64 = attr(tag, "data-length").unwrap().parse().unwrap();
        let w = attr(tag, "data-window").unwrap();
        let t = thresholds.iter().find(|(n, _)| n == w).unwrap().1;
        if len >= t - 0.005 {
            expected += 1;
        }
        rest = &rest[i + 13..];
    }

    let size = "--window-size=900,1000".to_string();
    let budget = "--virtual-time-budget=2000".to_string();
    let (dom, log) = browse(&dir, &url(&html), &[budget.clone(), "--dump-dom".into()]);
    assert!(
        console_errors(&log).is_empty(),
        "console errors: {:?}",
        console_errors(&log)
    );
    let visible: usize = attr(&dom, "data-visible")
        .expect("the viewer ran")
        .parse()
        .unwrap();
    assert_eq!(visible, expected, "visible strokes at zoom 1");

    // ×4 into the LE window (from the regions JSON).
    let regions = dir.join("r.json");
    linemorph(&[
        "regions".as_ref(),
        sample("grace_hopper.jpg").as_os_str(),
        "-o".as_ref(),
        dir.join("r.png").as_os_str(),
        "--json".as_ref(),
        regions.as_os_str(),
    ]);
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&regions).unwrap()).unwrap();
    let le = &r["windows"][0];
    let (x, y, w) = (
        le["x"].as_f64().unwrap(),
        le["y"].as_f64().unwrap(),
        512.0 / 4.0,
    );
    let zoomed_url = format!("{}#view={x},{y},{w}", url(&html));
    let (dom4, log4) = browse(&dir, &zoomed_url, &[budget.clone(), "--dump-dom".into()]);
    assert!(
        console_errors(&log4).is_empty(),
        "{:?}",
        console_errors(&log4)
    );
    let visible4: usize = attr(&dom4, "data-visible").unwrap().parse().unwrap();
    let zoom: f64 = attr(&dom4, "data-zoom").unwrap().parse().unwrap();
    assert!((zoom - 4.0).abs() < 1e-6, "zoom {zoom}");
    assert!(
        visible4 > visible,
        "zoomed: {visible4} strokes, unzoomed: {visible}"
    );

    let (s1, s4) = (dir.join("zoom1.png"), dir.join("zoom4.png"));
    browse(
        &dir,
        &url(&html),
        &[
            size.clone(),
            budget.clone(),
            format!("--screenshot={}", s1.display()),
        ],
    );
    browse(
        &dir,
        &zoomed_url,
        &[size, budget, format!("--screenshot={}", s4.display())],
    );
    let (a, b) = (
        image::open(&s1).unwrap().to_rgb8(),
        image::open(&s4).unwrap().to_rgb8(),
    );
    let differing = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
    assert!(
        differing > 1000,
        "the zoomed view differs from the unzoomed one ({differing} pixels)"
    );
}

fn animated_svg_in_the_browser_matches_the_end_frames() {
    let dir = scratch("anim");
    let (a, b) = (sample("woman_crying.png"), sample("woman_smile.png"));
    // Played once: a screenshot of a long animation right after load is at its
    // start; a 0.01 s one is frozen at its end by the time of the screenshot
    // (an <img>'s animation clock runs in real time, not virtual time: a
    // 0.1 s one was caught before its end on a loaded machine).
    let animation = |k: &str, fps: &str, out: &Path| {
        linemorph(&[
            "animate".as_ref(),
            a.as_os_str(),
            b.as_os_str(),
            "--no-align".as_ref(),
            "-k".as_ref(),
            k.as_ref(),
            "--fps".as_ref(),
            fps.as_ref(),
            "--repeat".as_ref(),
            "once".as_ref(),
            "-o".as_ref(),
            out.as_os_str(),
        ])
    };
    let (long, short) = (dir.join("long.svg"), dir.join("short.svg"));
    // 600 s: however slow the machine, a screenshot after load is at t ≈ 0.
    animation("600", "1", &long);
    animation("1", "100", &short);
    let frames = dir.join("frames/");
    animation("1", "30", &frames);
    let s0 = image::open(frames.join("frame_000.png")).unwrap().to_rgb8();
    let sk = image::open(frames.join("frame_001.png")).unwrap().to_rgb8();
    let (w, h) = s0.dimensions();

    for (name, svg, budget, expected) in [("start", &long, 50, &s0), ("end", &short, 5_000, &sk)] {
        let file = svg.file_name().unwrap().to_string_lossy().into_owned();
        let page = dir.join(format!("img-{name}.html"));
        std::fs::write(
            &page,
            format!("<!DOCTYPE html><html><body style=\"margin:0\"><img src=\"{file}\" style=\"display:block\"></body></html>"),
        )
        .unwrap();
        for (how, target) in [("document", url(svg)), ("img", url(&page))] {
            let shot = dir.join(format!("{how}-{name}.png"));
            // Now and then, in a whole test run, headless Chromium shows an
            // SVG `<img>` at its start however long the virtual-time budget
            // (its animations never ran; the same file passes on the next
            // run): a few attempts, and every one must show the end for the
            // test to fail.
            let mut agree = 0.0;
            for attempt in 1..=3 {
                let (_, log) = browse(
                    &dir,
                    &target,
                    &[
                        format!("--window-size={w},{h}"),
                        format!("--virtual-time-budget={budget}"),
                        format!("--screenshot={}", shot.display()),
                    ],
                );
                assert!(
                    console_errors(&log).is_empty(),
                    "{:?}",
                    console_errors(&log)
                );
                let got = image::open(&shot).unwrap().to_rgb8();
                assert_eq!(got.dimensions(), (w, h));
                // Both ways, so an empty screenshot fails however little ink
                // the frame has.
                agree = ink_agreement(&ink_of(&got), &ink_of(expected));
                eprintln!("{how} at its {name}, attempt {attempt}: {agree:.4} of the ink agrees with our raster frame, both ways");
                if agree >= 0.98 {
                    break;
                }
            }
            assert!(
                agree >= 0.98,
                "{how} at its {name}: only {agree:.4} agree; see {}",
                shot.display()
            );
        }
    }
}

fn player_page_runs_and_seeks() {
    let dir = scratch("player");
    let html = dir.join("player.html");
    linemorph(&[
        "animate".as_ref(),
        sample("woman_crying.png").as_os_str(),
        sample("woman_smile.png").as_os_str(),
        "-k".as_ref(),
        "10".as_ref(),
        "-o".as_ref(),
        html.as_os_str(),
    ]);
    let page = std::fs::read_to_string(&html).unwrap();
    assert!(
        page.contains("id=\"play\"")
            && page.contains("id=\"scrub\"")
            && page.contains("id=\"speed\"")
            && page.contains("id=\"repeat\"")
    );
    let budget = "--virtual-time-budget=1000".to_string();
    let (shots, mut logs) = (Vec::new(), Vec::new());
    let mut shots = shots;
    for t in ["0", "1"] {
        let shot = dir.join(format!("t{t}.png"));
        let (_, log) = browse(
            &dir,
            &format!("{}#t={t}", url(&html)),
            &[
                "--window-size=800,600".into(),
                budget.clone(),
                format!("--screenshot={}", shot.display()),
            ],
        );
        logs.push(log);
        shots.push(image::open(&shot).unwrap().to_rgb8());
    }
    for log in &logs {
        assert!(console_errors(log).is_empty(), "{:?}", console_errors(log));
    }
    let differing = shots[0]
        .pixels()
        .zip(shots[1].pixels())
        .filter(|(p, q)| p != q)
        .count();
    assert!(
        differing > 1000,
        "seeking to B changes the picture ({differing} pixels)"
    );
}

/// Luma of an RGBA image composited over white, as floats.
fn luma_over_white(img: &image::RgbaImage) -> Vec<f32> {
    img.pixels()
        .map(|p| {
            let a = p.0[3] as f32 / 255.0;
            let c = |i: usize| p.0[i] as f32 * a + 255.0 * (1.0 - a);
            0.299 * c(0) + 0.587 * c(1) + 0.114 * c(2)
        })
        .collect()
}

/// A 5×5 box blur of a `w × h` plane (clamped at the borders).
fn box5(v: &[f32], w: usize, h: usize) -> Vec<f32> {
    let at = |x: isize, y: isize| {
        v[(y.clamp(0, h as isize - 1) as usize) * w + x.clamp(0, w as isize - 1) as usize]
    };
    (0..h * w)
        .map(|i| {
            let (x, y) = ((i % w) as isize, (i / w) as isize);
            let mut s = 0.0;
            for dy in -2..=2 {
                for dx in -2..=2 {
                    s += at(x + dx, y + dy);
                }
            }
            s / 25.0
        })
        .collect()
}

/// The share of pixels whose luma agrees within 64 levels, and the mean
/// difference of the 5 px blurred tones, grey levels.
fn compare(ours: &image::RgbaImage, theirs: &image::RgbaImage) -> (f64, f64) {
    assert_eq!(ours.dimensions(), theirs.dimensions());
    let (w, h) = (ours.width() as usize, ours.height() as usize);
    let (a, b) = (luma_over_white(ours), luma_over_white(theirs));
    let agree = a
        .iter()
        .zip(&b)
        .filter(|(p, q)| (*p - *q).abs() <= 64.0)
        .count() as f64
        / a.len() as f64;
    let (ba, bb) = (box5(&a, w, h), box5(&b, w, h));
    let tone = ba
        .iter()
        .zip(&bb)
        .map(|(p, q)| (p - q).abs() as f64)
        .sum::<f64>()
        / ba.len() as f64;
    (agree, tone)
}

/// Pen-and-ink is drawn in full ink at widths no rasteriser loses, so
/// librsvg and Chromium draw our SVG as our own renderer draws the PNG:
/// the same pixels, and the same tone once blurred.
fn pen_and_ink_looks_the_same_in_librsvg_and_chromium() {
    let dir = scratch("renderers");
    for photo in ["grace_hopper.jpg", "woman_smile.png"] {
        let (svg, png) = (dir.join("p.svg"), dir.join("p.png"));
        for out in [&svg, &png] {
            linemorph(&[
                "portrait".as_ref(),
                sample(photo).as_os_str(),
                "--style".as_ref(),
                "pen-and-ink".as_ref(),
                "-o".as_ref(),
                out.as_os_str(),
            ]);
        }
        let ours = image::open(&png).unwrap().to_rgba8();
        let (w, h) = ours.dimensions();
        let rsvg = dir.join("rsvg.png");
        let status = Command::new(find_on_path(&["rsvg-convert"]).unwrap())
            .arg(&svg)
            .arg("-o")
            .arg(&rsvg)
            .status()
            .expect("rsvg-convert runs");
        assert!(status.success());
        let shot = dir.join("chromium.png");
        browse(
            &dir,
            &url(&svg),
            &[
                format!("--window-size={w},{h}"),
                "--virtual-time-budget=500".into(),
                format!("--screenshot={}", shot.display()),
            ],
        );
        for (who, path) in [("librsvg", &rsvg), ("Chromium", &shot)] {
            let theirs = image::open(path).unwrap().to_rgba8();
            let (agree, tone) = compare(&ours, &theirs);
            eprintln!("{photo}: {who} agrees with our PNG on {agree:.4} of pixels; blurred tones differ by {tone:.2} grey levels");
            assert!(
                agree >= 0.98,
                "{photo} in {who}: {agree:.4} of pixels agree"
            );
            assert!(tone <= 3.0, "{photo} in {who}: tones differ by {tone:.2}");
        }
    }
}

/// Ink of a screenshot or frame: pixels at least a quarter dark.
fn ink_of(img: &image::RgbImage) -> Bitmap {
    Bitmap::from_fn(img.width() as usize, img.height() as usize, |x, y| {
        let p = img.get_pixel(x as u32, y as u32).0;
        (0.299 * p[0] as f32 + 0.587 * p[1] as f32 + 0.114 * p[2] as f32) < 192.0
    })
}

/// The fraction of `a`'s ink within `r` pixels of `b`'s ink (0 when `a`
/// has none).
fn near(a: &Bitmap, b: &Bitmap, r: f32) -> f64 {
    if a.count_ink() == 0 || b.count_ink() == 0 {
        return 0.0;
    }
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
    hit as f64 / n as f64
}

/// Both ways: the lesser share of one's ink within 2 px of the other's.
fn ink_agreement(a: &Bitmap, b: &Bitmap) -> f64 {
    near(a, b, 2.0).min(near(b, a, 2.0))
}

/// Our Lottie document played by lottie-web's SVG renderer in Chromium,
/// stopped at its first, middle and last frames, draws the ink our own
/// raster frames of the same animation draw; and so do stickers, scaled.
fn lottie_in_lottie_web_matches_the_end_frames() {
    let dir = scratch("lottie-web");
    let (a, b) = (sample("woman_crying.png"), sample("woman_smile.png"));
    let k = 6;
    let animation = |out: &Path| {
        linemorph(&[
            "animate".as_ref(),
            a.as_os_str(),
            b.as_os_str(),
            "-k".as_ref(),
            k.to_string().as_ref(),
            "--repeat".as_ref(),
            "once".as_ref(),
            "--quiet".as_ref(),
            "-o".as_ref(),
            out.as_os_str(),
        ])
    };
    let json = dir.join("ab.json");
    animation(&json);
    let frames = dir.join("frames/");
    animation(&frames);
    let frame = |i: usize| {
        image::open(frames.join(format!("frame_{i:03}.png")))
            .unwrap()
            .to_rgb8()
    };
    let ours = [frame(0), frame(k / 2), frame(k)];
    let (w, h) = ours[0].dimensions();
    let data = std::fs::read_to_string(&json).unwrap();
    let blank = image::RgbImage::from_pixel(w, h, image::Rgb([255, 255, 255]));
    assert!(
        ink_agreement(&ink_of(&blank), &ink_of(&ours[0])) < 0.5,
        "the measure fails a blank page"
    );
    for (name, frame, expected) in [
        ("first", 0, &ours[0]),
        ("middle", k / 2, &ours[1]),
        ("last", k, &ours[2]),
    ] {
        let (t_in_o, o_in_t, shot) = lottie_web_agreement(&dir, name, &data, frame, expected);
        eprintln!(
            "lottie-web at its {name} frame: {t_in_o:.4} of its ink within 2 px of ours, \
             {o_in_t:.4} of ours within 2 px of its"
        );
        assert!(
            t_in_o.min(o_in_t) >= 0.97,
            "lottie-web at its {name} frame: {t_in_o:.4} / {o_in_t:.4}; see {}",
            shot.display()
        );
    }

    // Stickers: 512×512 with the drawing scaled to fit and centred; the
    // two-tone one has its points to a tenth of a pixel, the line drawing
    // (too large for 64 KB so) to whole pixels.
    for style in ["two-tone", "line-drawing"] {
        let sticker = dir.join(format!("{style}.tgs"));
        let styled = |out: &Path| {
            linemorph(&[
                "animate".as_ref(),
                a.as_os_str(),
                b.as_os_str(),
                "-s".as_ref(),
                style.as_ref(),
                "-k".as_ref(),
                k.to_string().as_ref(),
                "--quiet".as_ref(),
                "-o".as_ref(),
                out.as_os_str(),
            ])
        };
        styled(&sticker);
        let style_frames = dir.join(format!("{style}/"));
        styled(&style_frames);
        let mut data = String::new();
        std::io::Read::read_to_string(
            &mut flate2::read::GzDecoder::new(std::fs::File::open(&sticker).unwrap()),
            &mut data,
        )
        .unwrap();
        let frame0 = image::open(style_frames.join("frame_000.png"))
            .unwrap()
            .to_rgb8();
        let s = 512.0 / w.max(h) as f32;
        let (sw, sh) = ((w as f32 * s).round() as u32, (h as f32 * s).round() as u32);
        let small = image::imageops::resize(&frame0, sw, sh, image::imageops::FilterType::Triangle);
        let mut expected = image::RgbImage::from_pixel(512, 512, image::Rgb([255, 255, 255]));
        image::imageops::overlay(
            &mut expected,
            &small,
            ((512 - sw) / 2) as i64,
            ((512 - sh) / 2) as i64,
        );
        let (t_in_o, o_in_t, shot) = lottie_web_agreement(&dir, style, &data, 0, &expected);
        eprintln!(
            "lottie-web, the {style} sticker ({} bytes) at its first frame: {t_in_o:.4} of its \
             ink within 2 px of our frame scaled to fit, {o_in_t:.4} of ours within 2 px of its",
            std::fs::metadata(&sticker).unwrap().len()
        );
        assert!(
            t_in_o.min(o_in_t) >= 0.97,
            "the {style} sticker: {t_in_o:.4} / {o_in_t:.4}; see {}",
            shot.display()
        );
    }
}

/// How well lottie-web's picture of `frame` agrees with `expected` (of
/// the page's size): the shares of its ink near ours and of ours near its,
/// and the screenshot. Chromium now and then takes a screenshot of a large
/// SVG before every tile is drawn (a corner left blank), so a frame gets
/// up to three tries and the best is kept; a blank or wrong page fails all.
fn lottie_web_agreement(
    dir: &Path,
    name: &str,
    data: &str,
    frame: usize,
    expected: &image::RgbImage,
) -> (f64, f64, PathBuf) {
    let mine = ink_of(expected);
    let mut best = (0.0f64, 0.0f64, PathBuf::new());
    for attempt in 0..3 {
        let shot = lottie_web_frame(
            dir,
            &format!("{name}-{attempt}"),
            data,
            frame,
            expected.dimensions(),
        );
        let got = image::open(&shot).unwrap().to_rgb8();
        assert_eq!(got.dimensions(), expected.dimensions());
        let theirs = ink_of(&got);
        let (t_in_o, o_in_t) = (near(&theirs, &mine, 2.0), near(&mine, &theirs, 2.0));
        if t_in_o.min(o_in_t) > best.0.min(best.1) || best.2.as_os_str().is_empty() {
            best = (t_in_o, o_in_t, shot);
        }
        if best.0.min(best.1) >= 0.97 {
            break;
        }
        eprintln!("lottie-web at {name}, try {attempt}: {t_in_o:.4} / {o_in_t:.4}");
    }
    best
}

/// lottie-web's SVG renderer in Chromium showing frame `frame` of the
/// Lottie document `data` on a page of `size`; returns the screenshot's
/// path. Fails on console errors.
fn lottie_web_frame(
    dir: &Path,
    name: &str,
    data: &str,
    frame: usize,
    (w, h): (u32, u32),
) -> PathBuf {
    let page = dir.join(format!("{name}.html"));
    std::fs::write(
        &page,
        format!(
            "<!DOCTYPE html><html><body style=\"margin:0;background:#fff\">\
             <div id=\"a\" style=\"width:{w}px;height:{h}px\"></div>\
             <script src=\"{}\"></script><script>\
             var anim = lottie.loadAnimation({{container: document.getElementById('a'), \
             renderer: 'svg', loop: false, autoplay: false, animationData: {data}}});\
             function show() {{ anim.goToAndStop({frame}, true); }}\
             anim.addEventListener('DOMLoaded', show); show();\
             </script></body></html>",
            url(&lottie_web())
        ),
    )
    .unwrap();
    let shot = dir.join(format!("{name}.png"));
    let (_, log) = browse(
        dir,
        &url(&page),
        &[
            format!("--window-size={w},{h}"),
            "--virtual-time-budget=3000".into(),
            format!("--screenshot={}", shot.display()),
        ],
    );
    assert!(
        console_errors(&log).is_empty(),
        "{:?}",
        console_errors(&log)
    );
    shot
}
