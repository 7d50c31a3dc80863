//! `linemorph animate` (photos of one face, two or more expressions) and
//! `linemorph morph` (two line images, morphed directly as in the paper):
//! arguments, progress and files. The animation itself is
//! [`linemorph::Animation`].

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use linemorph::morph::Correspondences;
use linemorph::raster::dt::Metric;
use linemorph::raster::Bitmap;
use linemorph::render::html::player_html;
use linemorph::render::smil::{animated_svg, RepeatMode, Timing};
use rayon::prelude::*;

use linemorph::{Animation, AnimationError, AnimationOptions, MorphMode, Shade};

use super::input::{load, read_input, LimitArgs, PhotoArgs};
use super::output::{
    check_distinct, check_not_input, format_name, is_stdio, AtomicFile, FrameFolder, Staged,
};
use super::progress::Progress;
use super::style::StyleArg;
use super::CliError;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum ModeArg {
    /// Strokes stay curves while they move (vector).
    Strokes,
    /// Every ink pixel moves alone, as in the paper (raster only).
    Pixels,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum ShadeArg {
    /// Each moving pixel lands on the nearest pixel: black on white.
    Bilevel,
    /// Each moving pixel is splatted with bilinear coverage: anti-aliased.
    Grey,
}

/// The repeat mode as the library names it (`once`, `loop`, `pingpong`).
fn parse_repeat(s: &str) -> Result<RepeatMode, String> {
    RepeatMode::from_name(s)
        .ok_or_else(|| format!("unknown repeat mode {s:?}; use once, loop or pingpong"))
}

/// The metric's name as the library spells it (`l2`, `l1`, `linf` and
/// their synonyms): one table, in [`Metric::from_name`].
fn parse_metric(s: &str) -> Result<Metric, String> {
    Metric::from_name(s).ok_or_else(|| format!("unknown metric {s:?}; use l2, l1 or linf"))
}

/// What `animate` and `morph` share: the output and how the morph plays.
#[derive(Args, Debug, Clone)]
pub struct MorphFlags {
    /// Output: OUT.svg (animated SVG), OUT.svgz (gzipped), OUT.json (Lottie), OUT.tgs (Telegram sticker: 512×512, 60 fps, at most 3 s and 64 KB), OUT.gif, OUT.apng or OUT.png (animated PNG), OUT.html (a player), or a folder (name ending in / or existing) for PNG frames.
    #[arg(short, long, value_name = "OUT")]
    output: PathBuf,
    /// The output format, whatever the name: svg, svgz, json, tgs, gif, apng or html (needed for -o -, standard output).
    #[arg(long, value_name = "FORMAT")]
    format: Option<String>,
    #[command(flatten)]
    style: StyleArg,
    /// Number of steps from one keyframe to the next (k + 1 frames for two).
    #[arg(short = 'k', long = "steps", value_name = "K", default_value_t = 60)]
    k: usize,
    /// Frames per second.
    #[arg(long, default_value_t = 30.0)]
    fps: f32,
    /// Repeat mode: once, loop or pingpong.
    #[arg(long, value_name = "MODE", default_value = "loop", value_parser = parse_repeat)]
    repeat: RepeatMode,
    /// Morph strokes as curves, or every ink pixel on its own.
    #[arg(long, value_enum, default_value = "strokes")]
    mode: ModeArg,
    /// Shading of pixel-mode frames.
    #[arg(long, value_enum, default_value = "grey")]
    shade: ShadeArg,
    /// The metric of "nearest": l2, l1 or linf.
    #[arg(long, value_name = "METRIC", default_value = "l2", value_parser = parse_metric)]
    metric: Metric,
    /// Cross-fade: A's strokes fade out while B's fade in.
    #[arg(long)]
    crossfade: bool,
    /// Also write the pixel correspondences as JSON (an array, one per leg, for more than two keyframes).
    #[arg(long, value_name = "PAIRS.json")]
    correspondences: Option<PathBuf>,
}

/// Arguments of `linemorph animate`.
#[derive(Args, Debug)]
pub struct AnimateArgs {
    /// Photos of one face in play order (expressions A, B, C, …), or line drawings (SVG).
    #[arg(value_name = "PHOTO", num_args = 2.., required = true)]
    inputs: Vec<PathBuf>,
    #[command(flatten)]
    flags: MorphFlags,
    /// Keep every photo as it is, even when its face box is not where the first one's is.
    #[arg(long)]
    no_align: bool,
    #[command(flatten)]
    limits: LimitArgs,
}

/// Arguments of `linemorph morph`.
#[derive(Args, Debug)]
pub struct MorphArgs {
    /// The first line image: PNG (a pixel darker than mid-grey is ink) or SVG line art.
    a: PathBuf,
    /// The second line image, the same size.
    b: PathBuf,
    #[command(flatten)]
    flags: MorphFlags,
    #[command(flatten)]
    limits: LimitArgs,
}

impl AnimateArgs {
    /// The defaults of `linemorph animate A B -o OUTPUT`.
    pub fn defaults(a: PathBuf, b: PathBuf, output: PathBuf) -> Self {
        AnimateArgs {
            inputs: vec![a, b],
            flags: MorphFlags {
                output,
                format: None,
                style: StyleArg::default(),
                k: 60,
                fps: 30.0,
                repeat: RepeatMode::Loop,
                mode: ModeArg::Strokes,
                shade: ShadeArg::Grey,
                metric: Metric::L2,
                crossfade: false,
                correspondences: None,
            },
            no_align: false,
            limits: LimitArgs::default(),
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Svg,
    Svgz,
    Gif,
    Apng,
    Frames,
    Html,
    Lottie,
    Tgs,
}

fn output_kind(path: &Path, format: Option<&str>) -> Result<Kind, CliError> {
    let name = format_name(path, format, "svg|svgz|json|tgs|gif|apng|html")?;
    if format.is_none() && (path.to_string_lossy().ends_with('/') || path.is_dir()) {
        return Ok(Kind::Frames);
    }
    match name.as_deref() {
        Some("svg") => Ok(Kind::Svg),
        Some("svgz") => Ok(Kind::Svgz),
        Some("gif") => Ok(Kind::Gif),
        Some("apng" | "png") => Ok(Kind::Apng),
        Some("html" | "htm") => Ok(Kind::Html),
        Some("json") => Ok(Kind::Lottie),
        Some("tgs") => Ok(Kind::Tgs),
        _ => Err(CliError::usage_at(
            path,
            "unknown output type; name it .svg, .svgz, .json (Lottie), .tgs (Telegram sticker), .gif, .apng (or .png) or .html, or give a folder (ending in /) for PNG frames".into(),
        )),
    }
}

impl MorphFlags {
    /// The animation options these flags describe, checked for range
    /// before any input is read.
    fn options(&self, inputs: &[PathBuf]) -> Result<(Kind, AnimationOptions), CliError> {
        let kind = output_kind(&self.output, self.format.as_deref())?;
        if self.k == 0 || self.k > linemorph::animation::MAX_STEPS {
            return Err(CliError::usage(format!(
                "-k must be within 1..={}, got {}",
                linemorph::animation::MAX_STEPS,
                self.k
            )));
        }
        if !(self.fps > 0.0 && self.fps <= 100.0) {
            return Err(CliError::usage(format!(
                "--fps must be within (0, 100], got {}",
                self.fps
            )));
        }
        if matches!(
            kind,
            Kind::Svg | Kind::Svgz | Kind::Html | Kind::Lottie | Kind::Tgs
        ) && self.mode == ModeArg::Pixels
        {
            return Err(CliError::usage(
                "pixel mode writes raster frames; name the output .gif or a folder, or use --mode strokes for SVG, Lottie or a sticker".into(),
            ));
        }
        let ins: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
        check_not_input(&self.output, &ins)?;
        if let Some(c) = &self.correspondences {
            check_not_input(c, &ins)?;
            check_distinct(&[&self.output, c])?;
        }
        let opts = AnimationOptions {
            steps: self.k,
            fps: self.fps,
            repeat: self.repeat,
            mode: match (self.mode, self.shade) {
                (ModeArg::Strokes, _) => MorphMode::Strokes,
                (ModeArg::Pixels, ShadeArg::Bilevel) => MorphMode::Pixels(Shade::Bilevel),
                (ModeArg::Pixels, ShadeArg::Grey) => MorphMode::Pixels(Shade::Grey),
            },
            metric: self.metric,
            crossfade: self.crossfade,
            pixel_pairs: self.correspondences.is_some(),
        };
        Ok((kind, opts))
    }
}

/// The library's refusal, blamed on the input it is about.
fn animation_error(e: AnimationError, inputs: &[PathBuf]) -> CliError {
    match &e {
        AnimationError::NoInk(i) | AnimationError::SizeMismatch { index: i, .. } => {
            match inputs.get(*i) {
                Some(p) => CliError::io(p, e.to_string()),
                None => CliError::internal(e.to_string()),
            }
        }
        AnimationError::BadSteps(_)
        | AnimationError::BadFps(_)
        | AnimationError::NoVector
        | AnimationError::Tgs(_) => CliError::usage(e.to_string()),
        _ => CliError::internal(e.to_string()),
    }
}

/// Runs `linemorph animate`.
pub fn run(a: AnimateArgs, quiet: bool) -> Result<(), CliError> {
    let (kind, opts) = a.flags.options(&a.inputs)?;
    let style = a.flags.style.load()?;
    let progress = Progress::new(!quiet, a.inputs.len() as u64, "reading");
    let limits = a.limits.input_limits();
    // The photos are read and their faces found side by side; the first
    // failure in input order is the one reported.
    let loaded: Vec<Result<_, CliError>> = a
        .inputs
        .par_iter()
        .map(|path| {
            let photo = load(&PhotoArgs {
                limits,
                ..PhotoArgs::plain(path.clone())
            })?;
            let portrait = photo.into_portrait(path)?;
            progress.step();
            Ok(portrait)
        })
        .collect();
    let portraits = loaded.into_iter().collect::<Result<Vec<_>, _>>()?;
    if a.no_align {
        let first = portraits[0].size();
        if let Some((i, p)) = portraits
            .iter()
            .enumerate()
            .find(|(_, p)| p.size() != first)
        {
            return Err(CliError::usage(format!(
                "with --no-align all photos must have the same size; {} is {}×{}, {} is {}×{}",
                a.inputs[0].display(),
                first.0,
                first.1,
                a.inputs[i].display(),
                p.size().0,
                p.size().1
            )));
        }
    }
    progress.restart(1, "analysing");
    let anim = Animation::from_portraits(&portraits, &style, opts, !a.no_align)
        .map_err(|e| animation_error(e, &a.inputs))?;
    write_animation(&anim, kind, &a.flags, &a.inputs, &progress)
}

/// Reads a line image as ink: SVG line art rendered on white (ink where at
/// least a quarter covered), or a raster (ink darker than mid-grey).
fn line_image(path: &Path, limits: &LimitArgs) -> Result<Bitmap, CliError> {
    // A line image has no face to find: read it, nothing more.
    let (rgb, art) = read_input(path, limits.input_limits())?;
    let luma = linemorph::raster::luma::luma(&rgb);
    let threshold = if art {
        linemorph::portrait::ART_THRESHOLD
    } else {
        127
    };
    let (w, h) = luma.dimensions();
    let ink = Bitmap::from_fn(w as usize, h as usize, |x, y| {
        luma.get_pixel(x as u32, y as u32).0[0] <= threshold
    });
    if ink.count_ink() == 0 {
        return Err(CliError::io(
            path,
            "has no ink (no pixel darker than mid-grey); give a line drawing, dark lines on a light ground".into(),
        ));
    }
    Ok(ink)
}

/// Runs `linemorph morph`.
pub fn run_morph(a: MorphArgs, quiet: bool) -> Result<(), CliError> {
    let inputs = [a.a.clone(), a.b.clone()];
    let (kind, opts) = a.flags.options(&inputs)?;
    let style = a.flags.style.load()?;
    let progress = Progress::new(!quiet, 2, "reading");
    // The two are read side by side; A's error, if both fail, is the one
    // reported.
    let (ia, ib) = rayon::join(
        || line_image(&a.a, &a.limits),
        || line_image(&a.b, &a.limits),
    );
    let ia = ia?;
    progress.set(1);
    let ib = ib?;
    progress.set(2);
    if (ia.width(), ia.height()) != (ib.width(), ib.height()) {
        return Err(CliError::usage(format!(
            "the two line images must have the same size; {} is {}×{}, {} is {}×{}",
            a.a.display(),
            ia.width(),
            ia.height(),
            a.b.display(),
            ib.width(),
            ib.height()
        )));
    }
    progress.restart(1, "tracing");
    let anim =
        Animation::from_ink(vec![ia, ib], &style, opts).map_err(|e| animation_error(e, &inputs))?;
    write_animation(&anim, kind, &a.flags, &inputs, &progress)
}

fn correspondences_json(all: &[&Correspondences]) -> String {
    match all {
        [one] => one.to_json(),
        many => format!(
            "[{}]",
            many.iter()
                .map(|c| c.to_json())
                .collect::<Vec<_>>()
                .join(",")
        ),
    }
}

/// Writes the animation where the flags say, with its correspondences
/// beside it; all outputs or none.
fn write_animation(
    anim: &Animation,
    kind: Kind,
    flags: &MorphFlags,
    inputs: &[PathBuf],
    progress: &Progress,
) -> Result<(), CliError> {
    let internal = |e: AnimationError| CliError::internal(e.to_string());
    let mut staged = Staged::default();
    if let Some(path) = &flags.correspondences {
        staged.add(
            path,
            correspondences_json(&anim.correspondences()).as_bytes(),
        )?;
    }
    let frames = anim.frame_count();
    match kind {
        Kind::Svg => {
            let text = anim.svg().map_err(internal)?;
            staged.add(&flags.output, text.as_bytes())?;
        }
        Kind::Svgz => {
            let text = anim.svg().map_err(internal)?;
            staged.add(&flags.output, &linemorph::render::svg::gzip(&text))?;
        }
        Kind::Lottie => {
            let text = anim.lottie().map_err(internal)?;
            staged.add(&flags.output, text.as_bytes())?;
        }
        Kind::Tgs => {
            let bytes = anim.tgs().map_err(|e| match e {
                AnimationError::Tgs(t) => CliError::usage_at(&flags.output, t.to_string()),
                e => internal(e),
            })?;
            staged.add(&flags.output, &bytes)?;
        }
        Kind::Html => {
            // The player drives a ping-pong animation with its own clock and
            // shows once, loop or ping-pong from it.
            let legs = anim.styled_legs().map_err(internal)?;
            let timing = anim.timing();
            let svg = animated_svg(
                &legs,
                Timing {
                    repeat: RepeatMode::PingPong,
                    ..timing
                },
            );
            let repeat = anim.options().repeat;
            let name = |p: &Path| {
                p.file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default()
            };
            let title = inputs
                .iter()
                .map(|p| name(p))
                .collect::<Vec<_>>()
                .join(" → ");
            let n = legs.len() as f32;
            let marks: Vec<f32> = (0..=legs.len()).map(|i| i as f32 / n).collect();
            let text = player_html(&title, &svg, timing.seconds * n, repeat, &marks);
            staged.add(&flags.output, text.as_bytes())?;
        }
        Kind::Gif if is_stdio(&flags.output) => {
            progress.restart(frames as u64, "frames");
            let bytes = anim
                .gif(Vec::new(), &mut |i| progress.set(i))
                .map_err(|e| CliError::usage_at(&flags.output, e.to_string()))?;
            staged.add(&flags.output, &bytes)?;
        }
        Kind::Apng if is_stdio(&flags.output) => {
            progress.restart(frames as u64, "frames");
            let mut bytes = Vec::new();
            anim.apng(&mut bytes, &mut |i| progress.set(i))
                .map_err(|e| CliError::io(&flags.output, e.to_string()))?;
            staged.add(&flags.output, &bytes)?;
        }
        Kind::Gif => {
            progress.restart(frames as u64, "frames");
            let mut file = AtomicFile::create(&flags.output)?;
            let out = anim
                .gif(std::io::BufWriter::new(file.file()), &mut |i| {
                    progress.set(i)
                })
                .map_err(|e| match e {
                    AnimationError::Gif(g) => CliError::io(&flags.output, g.to_string()),
                    e => CliError::usage_at(&flags.output, e.to_string()),
                })?;
            out.into_inner()
                .map_err(|e| CliError::io(&flags.output, format!("cannot write: {}", e.error())))?;
            staged.add_file(file);
        }
        Kind::Apng => {
            progress.restart(frames as u64, "frames");
            let mut file = AtomicFile::create(&flags.output)?;
            anim.apng(std::io::BufWriter::new(file.file()), &mut |i| {
                progress.set(i)
            })
            .map_err(|e| CliError::io(&flags.output, e.to_string()))?;
            staged.add_file(file);
        }
        Kind::Frames => {
            progress.restart(frames as u64, "frames");
            let folder = FrameFolder::create(&flags.output)?;
            let digits = (frames.saturating_sub(1)).to_string().len().max(3);
            anim.for_each_frame_png(|i, png| {
                folder.write(&format!("frame_{i:0digits$}.png"), png)?;
                progress.set(i + 1);
                Ok::<(), CliError>(())
            })?;
            staged.add_folder(folder);
        }
    }
    progress.finish();
    staged.commit()
}

impl From<AnimationError> for CliError {
    fn from(e: AnimationError) -> Self {
        CliError::internal(e.to_string())
    }
}
