//! `linemorph animate`: two photos of one face, morphed with no control
//! points, as animated SVG, animated GIF or a folder of PNG frames.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use linemorph::face::{align_to, is_aligned, layout_from_face, refine_eyes, Outside};
use linemorph::morph::{correspondences, frame_bilevel, frame_grey};
use linemorph::portrait::{
    analyze, fit_params, line_art_scene, portrait_scene, style_lod, styled_record, AnalysisOptions,
};
use linemorph::raster::dt::Metric;
use linemorph::raster::luma::luma;
use linemorph::raster::{Bitmap, GrayF};
use linemorph::render::drawing::Drawing;
use linemorph::render::gif::{GifSink, Repeat};
use linemorph::render::html::player_html;
use linemorph::render::paint::{render_frame, to_rgb};
use linemorph::render::smil::{animated_svg, MorphPart, RepeatMode, Timing};
use linemorph::render::styling::style_scene;
use linemorph::render::View;
use linemorph::scene::Scene;
use linemorph::stroke_morph::{lerp_scene, morph_scenes, Counts, RegionMotion, ScenePair};
use linemorph::style::{BaseMode, Style};

use super::input::{load_with, LimitArgs, LoadedPhoto, PhotoArgs};
use super::output::{check_distinct, check_not_input, png_bytes, AtomicFile, FrameFolder, Staged};
use super::style::load_style;
use super::CliError;

/// The largest `-k`: 1000 in-betweens are over half a minute at 30 fps.
pub const MAX_K: usize = 1000;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Mode {
    /// Strokes stay curves while they move (vector).
    Strokes,
    /// Every ink pixel moves alone, as in the paper (raster only).
    Pixels,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Shade {
    /// Each moving pixel lands on the nearest pixel: black on white.
    Bilevel,
    /// Each moving pixel is splatted with bilinear coverage: anti-aliased.
    Grey,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum RepeatArg {
    Once,
    Loop,
    Pingpong,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum MetricArg {
    L2,
    L1,
    Linf,
}

/// Arguments of `linemorph animate`.
#[derive(Args, Debug)]
pub struct AnimateArgs {
    /// The first photo (expression A), or a line drawing (SVG).
    a: PathBuf,
    /// The second photo (expression B) of the same person, or a line drawing (SVG).
    b: PathBuf,
    /// Output: OUT.svg (animated SVG), OUT.gif, OUT.html (a player), or a folder (name ending in / or existing) for PNG frames.
    #[arg(short, long, value_name = "OUT")]
    output: PathBuf,
    /// Style: a built-in name or a style file.
    #[arg(long, value_name = "NAME|FILE", default_value = "line-drawing")]
    style: String,
    /// Number of steps from A to B (k + 1 frames).
    #[arg(short = 'k', long = "steps", value_name = "K", default_value_t = 60)]
    k: usize,
    /// Frames per second.
    #[arg(long, default_value_t = 30.0)]
    fps: f32,
    /// Repeat mode.
    #[arg(long, value_enum, default_value = "loop")]
    repeat: RepeatArg,
    /// Morph strokes as curves, or every ink pixel on its own.
    #[arg(long, value_enum, default_value = "strokes")]
    mode: Mode,
    /// Shading of pixel-mode frames.
    #[arg(long, value_enum, default_value = "grey")]
    shade: Shade,
    /// The metric of "nearest".
    #[arg(long, value_enum, default_value = "l2")]
    metric: MetricArg,
    /// Cross-fade: A's strokes fade out while B's fade in.
    #[arg(long)]
    crossfade: bool,
    /// Keep B as it is, even when its face box is not where A's is.
    #[arg(long)]
    no_align: bool,
    #[command(flatten)]
    limits: LimitArgs,
    /// Also write the pixel correspondences as JSON.
    #[arg(long, value_name = "PAIRS.json")]
    correspondences: Option<PathBuf>,
}

impl AnimateArgs {
    /// The defaults of `linemorph animate A B -o OUTPUT`.
    pub fn defaults(a: PathBuf, b: PathBuf, output: PathBuf) -> Self {
        AnimateArgs {
            a,
            b,
            output,
            style: "line-drawing".into(),
            k: 60,
            fps: 30.0,
            repeat: RepeatArg::Loop,
            mode: Mode::Strokes,
            shade: Shade::Grey,
            metric: MetricArg::L2,
            crossfade: false,
            no_align: false,
            limits: LimitArgs::default(),
            correspondences: None,
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Svg,
    Gif,
    Frames,
    Html,
}

fn output_kind(path: &Path) -> Result<Kind, CliError> {
    let s = path.to_string_lossy();
    if s.ends_with('/') || path.is_dir() {
        return Ok(Kind::Frames);
    }
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("svg") => Ok(Kind::Svg),
        Some("gif") => Ok(Kind::Gif),
        Some("html" | "htm") => Ok(Kind::Html),
        _ => Err(CliError::usage_at(
            path,
            "unknown output type; name it .svg, .gif or .html, or give a folder (ending in /) for PNG frames".into(),
        )),
    }
}

/// B brought into A's frame unless the two are already aligned.
fn aligned(a: &LoadedPhoto, b: LoadedPhoto) -> LoadedPhoto {
    let (aw, ah) = a.rgb.dimensions();
    if is_aligned((aw, ah), a.layout.face, b.rgb.dimensions(), b.layout.face) {
        return b;
    }
    // Line art is read on white paper, so that is what surrounds it.
    let outside = if b.art {
        Outside::Paper([255, 255, 255])
    } else {
        Outside::Mirror
    };
    let (rgb, face) = align_to(&b.rgb, b.layout.face, a.layout.face, aw, ah, outside);
    let y = luma(&rgb);
    let layout = refine_eyes(&layout_from_face(face, aw, ah), &y);
    LoadedPhoto {
        rgb,
        luma: y,
        layout,
        art: b.art,
    }
}

fn scene_of(photo: &LoadedPhoto, style: &Style) -> Scene {
    if photo.art {
        return line_art_scene(&photo.luma, style);
    }
    let opts = AnalysisOptions::default().for_style(style);
    let analysis = analyze(&photo.luma, &photo.layout, &opts);
    let lod = style_lod(photo.layout.face.w as f32, style);
    let rec = styled_record(&analysis, &lod, style);
    portrait_scene(&analysis, &rec, &lod, style)
}

/// Which items of one kind a part of the animation takes.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Side {
    None,
    A,
    B,
    All,
}

/// A scene pair restricted to some of its strokes, regions, dots and
/// solids.
fn subset(pair: &ScenePair, strokes: Side, regions: Side, dots: Side, solids: Side) -> ScenePair {
    let n = pair.from_a;
    fn keep<T: Clone>(v: &[T], n: usize, side: Side) -> Vec<T> {
        let n = n.min(v.len());
        match side {
            Side::None => Vec::new(),
            Side::A => v[..n].to_vec(),
            Side::B => v[n..].to_vec(),
            Side::All => v.to_vec(),
        }
    }
    // The tones go with the solids: each portrait's hatching stays where it
    // is and cross-fades with its solid areas.
    let tone = match solids {
        Side::A => pair.start.tone.clone(),
        Side::B => pair.end.tone.clone(),
        Side::None | Side::All => None,
    };
    let pick = |s: &Scene| Scene {
        width: s.width,
        height: s.height,
        strokes: keep(&s.strokes, n.strokes, strokes),
        regions: keep(&s.regions, n.regions, regions),
        dots: keep(&s.dots, n.dots, dots),
        solids: keep(&s.solids, n.solids, solids),
        tone: tone.clone(),
    };
    let count = |side: Side, n: usize| {
        if side == Side::B || side == Side::None {
            0
        } else {
            n
        }
    };
    ScenePair {
        start: pick(&pair.start),
        end: pick(&pair.end),
        from_a: Counts {
            strokes: count(strokes, n.strokes),
            regions: count(regions, n.regions),
            dots: count(dots, n.dots),
            solids: count(solids, n.solids),
        },
    }
}

/// The parts of the animation, drawn in order, with their cross-fades: the
/// whole morph, with the line layer's solid areas (and the regions, when
/// they fade) of A fading out and B's fading in under the moving strokes;
/// or, with `--crossfade`, A's half fading out and B's fading in.
fn parts(
    pair: &ScenePair,
    motion: RegionMotion,
    crossfade: bool,
) -> Vec<(ScenePair, Option<(f32, f32)>)> {
    use Side::*;
    if crossfade {
        return vec![
            (subset(pair, A, A, A, A), Some((1.0, 0.0))),
            (subset(pair, B, B, B, B), Some((0.0, 1.0))),
        ];
    }
    let (fading, moving) = if motion == RegionMotion::Fade {
        ((A, B), None)
    } else {
        ((None, None), All)
    };
    let mut out = vec![
        (subset(pair, None, fading.0, None, A), Some((1.0, 0.0))),
        (subset(pair, None, fading.1, None, B), Some((0.0, 1.0))),
        (subset(pair, All, moving, All, None), Option::None),
    ];
    // A part with nothing in it draws nothing: leave it out.
    out.retain(|(p, _)| {
        let s = &p.start;
        !(s.strokes.is_empty()
            && s.regions.is_empty()
            && s.dots.is_empty()
            && s.solids.is_empty()
            && s.tone.is_none())
    });
    if out.is_empty() {
        out.push((pair.clone(), Option::None));
    }
    out
}

/// The frame parameters `t` in play order: 0..=k, then back for ping-pong.
fn frame_ts(k: usize, repeat: RepeatArg) -> Vec<f32> {
    let mut ts: Vec<f32> = (0..=k).map(|i| i as f32 / k as f32).collect();
    if repeat == RepeatArg::Pingpong {
        ts.extend((1..k).rev().map(|i| i as f32 / k as f32));
    }
    ts
}

fn with_opacity(mut d: Drawing, f: f32) -> Drawing {
    for l in &mut d.layers {
        for it in &mut l.items {
            it.opacity *= f;
        }
    }
    d
}

/// The styled drawings of frame `t`, one per part, with the parts'
/// cross-fade opacities applied.
fn frame_drawings(
    parts: &[(ScenePair, Option<(f32, f32)>)],
    style: &Style,
    t: f32,
) -> Vec<Drawing> {
    parts
        .iter()
        .map(|(p, fade)| {
            let d = style_scene(&lerp_scene(p, t), style);
            match fade {
                Some((o0, o1)) => with_opacity(d, o0 + t * (o1 - o0)),
                None => d,
            }
        })
        .collect()
}

/// Renders drawings over each other (the paper of the first).
fn render_frames(drawings: &[Drawing], w: u32, h: u32) -> Result<image::RgbImage, CliError> {
    let mut merged = drawings[0].clone();
    for d in &drawings[1..] {
        merged.layers.extend(d.layers.iter().cloned());
    }
    let pixmap = render_frame(&merged, View::whole(w, h))
        .ok_or_else(|| CliError::internal("cannot render a frame".into()))?;
    Ok(to_rgb(&pixmap))
}

/// Ink coverage of an RGB frame, 0 on paper and 1 on full ink.
fn coverage(img: &image::RgbImage, paper: [u8; 3], ink: [u8; 3]) -> GrayF {
    let lum = |c: [u8; 3]| 0.299 * c[0] as f32 + 0.587 * c[1] as f32 + 0.114 * c[2] as f32;
    let (lp, li) = (lum(paper), lum(ink));
    let span = if (lp - li).abs() < 1.0 { 1.0 } else { lp - li };
    GrayF::from_fn(img.width() as usize, img.height() as usize, |x, y| {
        ((lp - lum(img.get_pixel(x as u32, y as u32).0)) / span).clamp(0.0, 1.0)
    })
}

fn grey_to_rgb(g: &GrayF, paper: [u8; 3], ink: [u8; 3]) -> image::RgbImage {
    image::RgbImage::from_fn(g.width() as u32, g.height() as u32, |x, y| {
        let c = g.get(x as usize, y as usize).clamp(0.0, 1.0);
        image::Rgb(
            [0, 1, 2]
                .map(|i| (paper[i] as f32 + c * (ink[i] as f32 - paper[i] as f32)).round() as u8),
        )
    })
}

/// Runs `linemorph animate`.
pub fn run(a: AnimateArgs) -> Result<(), CliError> {
    let kind = output_kind(&a.output)?;
    if a.k == 0 || a.k > MAX_K {
        return Err(CliError::usage(format!(
            "-k must be within 1..={MAX_K}, got {}",
            a.k
        )));
    }
    if !(a.fps > 0.0 && a.fps <= 100.0) {
        return Err(CliError::usage(format!(
            "--fps must be within (0, 100], got {}",
            a.fps
        )));
    }
    if matches!(kind, Kind::Svg | Kind::Html) && a.mode == Mode::Pixels {
        return Err(CliError::usage(
            "pixel mode writes raster frames; name the output .gif or a folder, or use --mode strokes for SVG".into(),
        ));
    }
    check_not_input(&a.output, &[a.a.as_path(), a.b.as_path()])?;
    if let Some(c) = &a.correspondences {
        check_not_input(c, &[a.a.as_path(), a.b.as_path()])?;
        check_distinct(&[&a.output, c])?;
    }
    let style = load_style(&a.style)?;
    let load = |photo: &Path| {
        let args = PhotoArgs {
            photo: photo.to_path_buf(),
            face: None,
            regions: None,
        };
        load_with(&args, a.limits.input_limits())
    };
    let (pa, pb) = (load(&a.a)?, load(&a.b)?);
    let pb = if a.no_align {
        if pb.rgb.dimensions() != pa.rgb.dimensions() {
            return Err(CliError::usage(format!(
                "with --no-align both photos must have the same size; A is {}×{}, B is {}×{}",
                pa.rgb.width(),
                pa.rgb.height(),
                pb.rgb.width(),
                pb.rgb.height()
            )));
        }
        pb
    } else {
        aligned(&pa, pb)
    };
    let (w, h) = pa.rgb.dimensions();
    let metric = match a.metric {
        MetricArg::L2 => Metric::L2,
        MetricArg::L1 => Metric::L1,
        MetricArg::Linf => Metric::Linf,
    };
    let (sa, sb) = (scene_of(&pa, &style), scene_of(&pb, &style));
    let paper = [
        style.paper.color.r,
        style.paper.color.g,
        style.paper.color.b,
    ];
    let ink = [
        style.detail.color.r,
        style.detail.color.g,
        style.detail.color.b,
    ];
    let morph_err = |e: linemorph::morph::MorphError| CliError::io(&a.b, e.to_string());

    // Pixel correspondences between the two portraits' ink, as drawn.
    let needs_pixels = a.mode == Mode::Pixels || a.correspondences.is_some();
    let pixel_corr = if needs_pixels {
        let ink_of = |s: &Scene| -> Result<Bitmap, CliError> {
            let img = render_frames(&[style_scene(s, &style)], w, h)?;
            let cov = coverage(&img, paper, ink);
            Ok(Bitmap::from_fn(w as usize, h as usize, |x, y| {
                cov.get(x, y) >= 0.5
            }))
        };
        let c = correspondences(&ink_of(&sa)?, &ink_of(&sb)?, metric).map_err(morph_err)?;
        Some(c)
    } else {
        None
    };

    // The correspondences are written beside the animation and renamed into
    // place with it.
    let mut staged = Staged::default();
    if let (Some(path), Some(c)) = (&a.correspondences, &pixel_corr) {
        staged.add(path, c.to_json().as_bytes())?;
    }

    let ts = frame_ts(a.k, a.repeat);
    let timing = Timing {
        seconds: a.k as f32 / a.fps,
        repeat: match a.repeat {
            RepeatArg::Once => RepeatMode::Once,
            RepeatArg::Loop => RepeatMode::Loop,
            RepeatArg::Pingpong => RepeatMode::PingPong,
        },
    };
    let params = fit_params(&style);
    let motion = match style.base.mode {
        BaseMode::Outline | BaseMode::None => RegionMotion::Move,
        BaseMode::Fill | BaseMode::Hatch => RegionMotion::Fade,
    };
    let parts = if a.mode == Mode::Strokes {
        parts(
            &morph_scenes(&sa, &sb, metric, &params, motion).map_err(morph_err)?,
            motion,
            a.crossfade,
        )
    } else {
        Vec::new()
    };
    // One frame as RGB, by the chosen mode.
    let frame = |t: f32| -> Result<image::RgbImage, CliError> {
        match &pixel_corr {
            Some(c) if a.mode == Mode::Pixels => {
                let i = (t * a.k as f32).round() as usize;
                Ok(match a.shade {
                    Shade::Bilevel => {
                        let b = frame_bilevel(c, i, a.k);
                        grey_to_rgb(
                            &GrayF::from_fn(b.width(), b.height(), |x, y| {
                                if b.get(x, y) {
                                    1.0
                                } else {
                                    0.0
                                }
                            }),
                            paper,
                            ink,
                        )
                    }
                    Shade::Grey => grey_to_rgb(&frame_grey(c, i, a.k), paper, ink),
                })
            }
            _ => render_frames(&frame_drawings(&parts, &style, t), w, h),
        }
    };

    match kind {
        Kind::Svg | Kind::Html => {
            let styled: Vec<MorphPart> = parts
                .iter()
                .map(|(p, fade)| {
                    (
                        style_scene(&p.start, &style),
                        style_scene(&p.end, &style),
                        *fade,
                    )
                })
                .collect();
            let text = if kind == Kind::Svg {
                animated_svg(&styled, timing)
            } else {
                // The player drives a ping-pong animation with its own clock
                // and shows once, loop or ping-pong from it.
                let svg = animated_svg(
                    &styled,
                    Timing {
                        repeat: RepeatMode::PingPong,
                        ..timing
                    },
                );
                let repeat = match a.repeat {
                    RepeatArg::Once => "once",
                    RepeatArg::Loop => "loop",
                    RepeatArg::Pingpong => "pingpong",
                };
                let name = |p: &Path| {
                    p.file_name()
                        .map(|n| n.to_string_lossy().into_owned())
                        .unwrap_or_default()
                };
                let title = format!("{} → {}", name(&a.a), name(&a.b));
                player_html(&title, &svg, timing.seconds, repeat)
            };
            staged.add(&a.output, text.as_bytes())?;
        }
        Kind::Gif => {
            let gw = u16::try_from(w)
                .map_err(|_| CliError::usage("the photo is too wide for a GIF".into()))?;
            let gh = u16::try_from(h)
                .map_err(|_| CliError::usage("the photo is too tall for a GIF".into()))?;
            let repeat = if a.repeat == RepeatArg::Once {
                Repeat::Once
            } else {
                Repeat::Loop
            };
            let mut file = AtomicFile::create(&a.output)?;
            let gif_err =
                |e: linemorph::render::gif::GifError| CliError::io(&a.output, e.to_string());
            {
                let mut sink = GifSink::new(
                    std::io::BufWriter::new(file.file()),
                    gw,
                    gh,
                    paper,
                    ink,
                    a.fps,
                    repeat,
                )
                .map_err(gif_err)?;
                for &t in &ts {
                    sink.push_coverage(&coverage(&frame(t)?, paper, ink))
                        .map_err(gif_err)?;
                }
                let mut out = sink.finish().map_err(gif_err)?;
                std::io::Write::flush(&mut out)
                    .map_err(|e| CliError::io(&a.output, format!("cannot write: {e}")))?;
            }
            staged.add_file(file);
        }
        Kind::Frames => {
            let folder = FrameFolder::create(&a.output)?;
            let digits = (ts.len().saturating_sub(1)).to_string().len().max(3);
            for (i, &t) in ts.iter().enumerate() {
                folder.write(&format!("frame_{i:0digits$}.png"), &png_bytes(&frame(t)?)?)?;
            }
            // A folder cannot be staged like a file: the frames go into
            // place first, then the correspondences.
            folder.commit()?;
        }
    }
    staged.commit()
}
