//! Reading a photo and resolving its face layout and analysis settings from
//! the flags shared by several commands.

use std::io::Read;
use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use image::{GrayImage, RgbImage};

use linemorph::art::{looks_like_svg, render_svg, SvgLimits};
use linemorph::face::WindowName;
use linemorph::face::{detect_face, layout_from_face, parse_regions, refine_eyes, Layout, Rect};
use linemorph::lines::LevelOfDetail;
use linemorph::photo::{decode, DecodeLimits, Limit};
use linemorph::portrait::{AnalysisOptions, ThresholdSource, DETAIL_FACE};
use linemorph::raster::edges::{EdgeOperator, EdgeParams};
use linemorph::raster::luma::luma;
use linemorph::SvgLimit;

use super::CliError;

/// Where the two-tone histogram is taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ThresholdFrom {
    /// The face box with a margin (robust to dark backgrounds).
    Face,
    /// The whole photo, as the paper did.
    Image,
}

/// The photo and how to find the face in it.
///
/// On the command line it also takes the input limits ([`LimitArgs`]:
/// `--max-pixels`, `--max-side`, `--max-alloc` and the `--max-svg-*`
/// flags), which [`load`] reads under.
#[derive(Debug, Clone)]
pub struct PhotoArgs {
    /// The photograph (JPEG, PNG, WebP, BMP, TIFF or GIF), or SVG line art.
    pub photo: PathBuf,
    /// The face box in photo pixels, instead of automatic detection.
    pub face: Option<Rect>,
    /// The five windows from a JSON file (as written by `linemorph regions --json`).
    pub regions: Option<PathBuf>,
    /// The limits it is read under.
    pub limits: InputLimits,
}

impl PhotoArgs {
    /// A photo read under the default limits, its face found by detection.
    pub fn plain(photo: PathBuf) -> Self {
        PhotoArgs {
            photo,
            face: None,
            regions: None,
            limits: InputLimits::default(),
        }
    }
}

/// What `PhotoArgs` reads from the command line: its fields and the limits.
#[derive(Args, Debug, Clone)]
struct PhotoFlags {
    /// The photograph (JPEG, PNG, WebP, BMP, TIFF or GIF), or a line drawing (SVG) to restyle.
    photo: PathBuf,
    /// The face box in photo pixels, instead of automatic detection.
    #[arg(long, value_name = "X,Y,W,H", value_parser = parse_rect)]
    face: Option<Rect>,
    /// The five windows from a JSON file (as written by `linemorph regions --json`).
    #[arg(long, value_name = "FILE.json")]
    regions: Option<PathBuf>,
    #[command(flatten)]
    limits: LimitArgs,
}

impl clap::FromArgMatches for PhotoArgs {
    fn from_arg_matches(m: &clap::ArgMatches) -> Result<Self, clap::Error> {
        Self::from_arg_matches_mut(&mut m.clone())
    }

    fn from_arg_matches_mut(m: &mut clap::ArgMatches) -> Result<Self, clap::Error> {
        let f = PhotoFlags::from_arg_matches_mut(m)?;
        Ok(PhotoArgs {
            photo: f.photo,
            face: f.face,
            regions: f.regions,
            limits: f.limits.input_limits(),
        })
    }

    fn update_from_arg_matches(&mut self, m: &clap::ArgMatches) -> Result<(), clap::Error> {
        *self = Self::from_arg_matches(m)?;
        Ok(())
    }
}

impl Args for PhotoArgs {
    fn group_id() -> Option<clap::Id> {
        PhotoFlags::group_id()
    }

    fn augment_args(cmd: clap::Command) -> clap::Command {
        let heading = saved_heading(&cmd);
        PhotoFlags::augment_args(cmd).next_help_heading(heading)
    }

    fn augment_args_for_update(cmd: clap::Command) -> clap::Command {
        let heading = saved_heading(&cmd);
        PhotoFlags::augment_args_for_update(cmd).next_help_heading(heading)
    }
}

/// The help heading in force before the limits' own, to restore after them
/// so that it does not carry over to the flags the command adds next. (Built
/// once per run; clap without its `string` feature wants a `'static` str.)
fn saved_heading(cmd: &clap::Command) -> Option<&'static str> {
    cmd.get_next_help_heading()
        .map(|h| &*Box::leak(h.to_string().into_boxed_str()))
}

/// The input limits: for photos, checked from the header before any pixel
/// is decoded; for SVG line art, checked before it is converted or drawn.
#[derive(Args, Debug, Clone, Copy, PartialEq, Eq)]
#[command(next_help_heading = "Limits")]
pub struct LimitArgs {
    /// Refuse photos (and SVG drawings) of more than N pixels (width × height), before decoding.
    #[arg(long, value_name = "N", default_value_t = DecodeLimits::DEFAULT.max_pixels,
          value_parser = |s: &str| parse_limit::<u64>(s, MAX_PIXELS_CEILING))]
    pub max_pixels: u64,
    /// Refuse photos (and SVG drawings) wider or taller than PX pixels, before decoding.
    #[arg(long, value_name = "PX", default_value_t = DecodeLimits::DEFAULT.max_side,
          value_parser = |s: &str| parse_limit::<u32>(s, 65_535))]
    pub max_side: u32,
    /// The most memory decoding a photo may take, in MiB (also the largest photo file read).
    #[arg(long, value_name = "MB", default_value_t = DecodeLimits::DEFAULT.max_alloc >> 20,
          value_parser = |s: &str| parse_limit::<u64>(s, 65_536))]
    pub max_alloc: u64,
    /// Refuse SVG files larger than MB MiB.
    #[arg(long, value_name = "MB", default_value_t = SvgLimits::DEFAULT.max_bytes >> 20,
          value_parser = |s: &str| parse_limit::<u64>(s, 1024))]
    pub max_svg_size: u64,
    /// Refuse SVG files of more than N XML nodes.
    #[arg(long, value_name = "N", default_value_t = SvgLimits::DEFAULT.max_nodes,
          value_parser = |s: &str| parse_limit::<u32>(s, 100_000_000))]
    pub max_svg_nodes: u32,
    /// Refuse SVG files that nest elements more than N deep.
    #[arg(long, value_name = "N", default_value_t = SvgLimits::DEFAULT.max_depth,
          value_parser = |s: &str| parse_limit::<u32>(s, 10_000))]
    pub max_svg_depth: u32,
}

impl Default for LimitArgs {
    fn default() -> Self {
        let (d, s) = (DecodeLimits::DEFAULT, SvgLimits::DEFAULT);
        LimitArgs {
            max_pixels: d.max_pixels,
            max_side: d.max_side,
            max_alloc: d.max_alloc >> 20,
            max_svg_size: s.max_bytes >> 20,
            max_svg_nodes: s.max_nodes,
            max_svg_depth: s.max_depth,
        }
    }
}

/// Every limit on reading an input: photos and SVG line art.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct InputLimits {
    /// Photo decoding, and the rendered size of SVG line art.
    pub decode: DecodeLimits,
    /// SVG documents.
    pub svg: SvgLimits,
    /// Whether they come from the command line's flags, so a message can
    /// name the flag that raises one.
    pub from_flags: bool,
}

impl LimitArgs {
    /// The library's limits these flags describe.
    pub fn input_limits(&self) -> InputLimits {
        InputLimits {
            decode: DecodeLimits {
                max_side: self.max_side,
                max_pixels: self.max_pixels,
                max_alloc: self.max_alloc.saturating_mul(1 << 20),
            },
            svg: SvgLimits {
                max_bytes: self.max_svg_size.saturating_mul(1 << 20),
                max_nodes: self.max_svg_nodes,
                max_depth: self.max_svg_depth,
            },
            from_flags: true,
        }
    }
}

/// Settings of the two-tone illustration and of the detail-line analysis.
#[derive(Args, Debug, Clone)]
pub struct AnalysisArgs {
    /// Where the Otsu histogram is taken.
    #[arg(long, value_enum, default_value = "face")]
    pub threshold_from: ThresholdFrom,
    /// A fixed two-tone threshold (ink is luma <= N), instead of Otsu's.
    #[arg(long, value_name = "N")]
    pub threshold: Option<u8>,
    /// Edge operator for the detail lines.
    #[arg(long, value_name = "OP", default_value = "log+canny", value_parser = parse_operator)]
    pub edges: EdgeOperator,
    /// Enlargement of each window before edge detection [default: 2, less
    /// for a face wider than 320 px, so that it is 640 px wide enlarged].
    #[arg(long, value_name = "FACTOR")]
    pub enlarge: Option<f32>,
    /// Detail edges within this many photo pixels of a two-tone boundary are dropped.
    #[arg(long, value_name = "PX", default_value_t = 2.0)]
    pub contour_margin: f32,
    /// Gaussian sigma of the LoG, in enlarged-window pixels.
    #[arg(long, value_name = "SIGMA")]
    pub log_sigma: Option<f32>,
    /// LoG slope threshold, relative to the largest |LoG| (0..1).
    #[arg(long, value_name = "T")]
    pub log_slope: Option<f32>,
    /// Gaussian sigma of Canny, in enlarged-window pixels.
    #[arg(long, value_name = "SIGMA")]
    pub canny_sigma: Option<f32>,
    /// Canny's low hysteresis threshold, relative to the largest gradient (0..1).
    #[arg(long, value_name = "T")]
    pub canny_low: Option<f32>,
    /// Canny's high hysteresis threshold, relative to the largest gradient (0..1).
    #[arg(long, value_name = "T")]
    pub canny_high: Option<f32>,
    /// Gradient-magnitude threshold of Sobel, Prewitt and Roberts (default: automatic).
    #[arg(long, value_name = "T")]
    pub gradient_threshold: Option<f32>,
}

/// Level-of-detail flags.
#[derive(Args, Debug, Clone)]
pub struct LodArgs {
    /// Minimum line length in photo pixels, for every window (default: relative to the face size).
    #[arg(long, value_name = "PX")]
    pub min_length: Option<f32>,
    /// Minimum line length for one window, e.g. `--window-min-length LC=60`; repeatable.
    #[arg(long, value_name = "NAME=PX", value_parser = parse_window_length)]
    pub window_min_length: Vec<(WindowName, f32)>,
    /// Leave out the isolated dots (freckles, pores).
    #[arg(long)]
    pub no_dots: bool,
}

/// A whole number >= 1.
/// The ceiling of `--max-pixels`: a billion pixels (64 GB of work at the
/// promised 64 bytes a pixel), so that pixel counts and offsets stay far
/// inside every integer type they pass through.
pub const MAX_PIXELS_CEILING: u64 = 1_000_000_000;

/// A limit flag's value: a whole number from 1 to `max`.
fn parse_limit<T: TryFrom<u64>>(s: &str, max: u64) -> Result<T, String> {
    let v: u64 = parse_positive(s)?;
    match T::try_from(v) {
        Ok(t) if v <= max => Ok(t),
        _ => Err(format!("must be at most {max}")),
    }
}

fn parse_positive<T>(s: &str) -> Result<T, String>
where
    T: std::str::FromStr + PartialOrd + From<u8>,
{
    match s.trim().parse::<T>() {
        Ok(v) if v >= T::from(1) => Ok(v),
        Ok(_) => Err("must be at least 1".into()),
        Err(_) => Err(format!("`{s}` is not a whole number")),
    }
}

fn parse_rect(s: &str) -> Result<Rect, String> {
    let v: Vec<&str> = s.split(',').map(str::trim).collect();
    let nums: Result<Vec<u32>, _> = v.iter().map(|p| p.parse::<u32>()).collect();
    match nums.as_deref() {
        Ok(&[x, y, w, h]) => Ok(Rect { x, y, w, h }),
        _ => Err(format!(
            "expected four non-negative integers X,Y,W,H (pixels), got `{s}`"
        )),
    }
}

/// Parses `X,Y,W,H` as floats (for `--view`).
pub fn parse_frect(s: &str) -> Result<[f32; 4], String> {
    let v: Result<Vec<f32>, _> = s.split(',').map(|p| p.trim().parse::<f32>()).collect();
    match v.as_deref() {
        Ok(&[x, y, w, h]) if [x, y, w, h].iter().all(|v| v.is_finite()) && w > 0.0 && h > 0.0 => {
            Ok([x, y, w, h])
        }
        _ => Err(format!(
            "expected X,Y,W,H in pixels with W and H > 0, got `{s}`"
        )),
    }
}

fn parse_operator(s: &str) -> Result<EdgeOperator, String> {
    EdgeOperator::from_name(s).ok_or_else(|| {
        let names: Vec<&str> = EdgeOperator::ALL.iter().map(|o| o.name()).collect();
        format!(
            "unknown edge operator `{s}`; choose one of {}",
            names.join(", ")
        )
    })
}

fn parse_window_length(s: &str) -> Result<(WindowName, f32), String> {
    let (name, px) = s
        .split_once('=')
        .ok_or_else(|| format!("expected NAME=PX such as LC=60, got `{s}`"))?;
    let name = WindowName::from_name(name.trim())
        .ok_or_else(|| format!("unknown window `{name}`; windows are LE, RE, LC, RC, FH"))?;
    let px: f32 = px
        .trim()
        .parse()
        .map_err(|_| format!("`{px}` is not a length in pixels"))?;
    if !(px >= 0.0 && px.is_finite()) {
        return Err(format!(
            "the minimum length must be a number >= 0, got {px}"
        ));
    }
    Ok((name, px))
}

/// A decoded photo (or rendered line art) with its luma and face layout.
pub struct LoadedPhoto {
    /// The photo, EXIF-oriented; or the SVG drawing rendered on white.
    pub rgb: RgbImage,
    /// Its BT.601 luma.
    pub luma: GrayImage,
    /// The face box and the five windows.
    pub layout: Layout,
    /// Whether it is line art read from SVG (its ink is the drawing).
    pub art: bool,
}

impl LoadedPhoto {
    /// The photo's redness, which the line layer reads the lips by; `None`
    /// for line art.
    pub fn red(&self) -> Option<GrayImage> {
        (!self.art).then(|| linemorph::raster::luma::redness(&self.rgb))
    }

    /// The library's portrait of this photo (or line art), read from
    /// `path`.
    pub fn into_portrait(self, path: &Path) -> Result<linemorph::Portrait, CliError> {
        if self.art {
            Ok(linemorph::Portrait::line_art(self.luma, self.layout.face))
        } else {
            linemorph::Portrait::with_layout(self.luma, self.layout)
                .map(|p| p.with_colour(&self.rgb))
                .map_err(|e| CliError::io(path, e.to_string()))
        }
    }
}

/// Whether a path names an SVG file by its extension.
fn is_svg_name(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"))
}

/// Reads an input file: a photo (JPEG, PNG), or SVG line art (by its `.svg`
/// name or its content) rendered on white. A file larger than its limit is
/// refused without being read whole; a photo's decoder limits are checked
/// from its header, an SVG's before it is converted. What an SVG drawing
/// leaves out (images, text) is reported as warnings. Returns the image and
/// whether it is line art.
pub fn read_input(path: &Path, limits: InputLimits) -> Result<(RgbImage, bool), CliError> {
    let cannot = |e: std::io::Error| CliError::io(path, format!("cannot read: {e}"));
    let by_name = is_svg_name(path);
    let photo_cap = photo_file_cap(&limits.decode);
    let cap = if by_name {
        limits.svg.max_bytes
    } else {
        photo_cap.max(limits.svg.max_bytes)
    };
    let mut bytes = Vec::new();
    // `-` is standard input, read under the same cap as a file.
    let source: Box<dyn Read> = if super::output::is_stdio(path) {
        Box::new(std::io::stdin().lock())
    } else {
        let file = std::fs::File::open(path).map_err(cannot)?;
        if file.metadata().map_err(cannot)?.is_dir() {
            return Err(CliError::io(
                path,
                "cannot read: it is a folder, not a photo".into(),
            ));
        }
        Box::new(file)
    };
    source
        .take(cap.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(cannot)?;
    let flag_hint = |flag: &str| {
        if limits.from_flags {
            format!(" (raise it with {flag})")
        } else {
            String::new()
        }
    };
    if by_name || looks_like_svg(&bytes) {
        if bytes.len() as u64 > limits.svg.max_bytes {
            return Err(CliError::io(
                path,
                format!(
                    "the SVG file is larger than the limit of {} MiB{}",
                    limits.svg.max_bytes >> 20,
                    flag_hint("--max-svg-size MB")
                ),
            ));
        }
        let art = render_svg(&bytes, &limits.svg, &limits.decode).map_err(|e| {
            let hint = match &e {
                linemorph::Error::SvgLimit { limit, .. } => flag_hint(match limit {
                    SvgLimit::Bytes => "--max-svg-size MB",
                    SvgLimit::Nodes => "--max-svg-nodes N",
                    SvgLimit::Depth => "--max-svg-depth N",
                }),
                _ => size_hint(&e, &flag_hint),
            };
            CliError::io(path, format!("{e}{hint}"))
        })?;
        for note in &art.notes {
            say!("linemorph: {}: warning: {note}", path.display());
        }
        return Ok((art.rgb, true));
    }
    if bytes.len() as u64 > photo_cap {
        let (limit, flag) = if photo_cap == limits.decode.max_alloc {
            ("the allocation limit", "--max-alloc MB")
        } else {
            (
                "the most a photo within the pixel limit can take",
                "--max-pixels N",
            )
        };
        return Err(CliError::io(
            path,
            format!(
                "the file is larger than {limit}, {} MiB{}",
                photo_cap.div_ceil(1 << 20),
                flag_hint(flag)
            ),
        ));
    }
    decode(&bytes, limits.decode)
        .map(|rgb| (rgb, false))
        .map_err(|e| CliError::io(path, format!("{e}{}", size_hint(&e, &flag_hint))))
}

/// The largest photo file worth reading under `limits`: no more than the
/// allocation limit, nor than the pixel limit's worth of uncompressed
/// 16-bit RGBA (8 bytes a pixel, the most any accepted format stores) plus
/// 16 MiB of metadata (EXIF, ICC profiles, thumbnails).
pub fn photo_file_cap(limits: &DecodeLimits) -> u64 {
    limits
        .max_alloc
        .min(limits.max_pixels.saturating_mul(8).saturating_add(16 << 20))
}

/// The flag that raises the size limit an image exceeded, if any.
fn size_hint(e: &linemorph::Error, flag_hint: &dyn Fn(&str) -> String) -> String {
    match e {
        linemorph::Error::TooLarge { limit, .. } => match limit {
            Limit::Side { .. } => flag_hint("--max-side PX"),
            Limit::Pixels { .. } => flag_hint("--max-pixels N"),
            Limit::Alloc { .. } => flag_hint("--max-alloc MB"),
        },
        _ => String::new(),
    }
}

/// Reads the photo and resolves its layout: `--regions`, else `--face`,
/// else automatic detection, else (with a warning) a centred box.
pub fn load(args: &PhotoArgs) -> Result<LoadedPhoto, CliError> {
    load_with(args, args.limits)
}

/// [`load`] under the given input limits. Line art with no face found
/// takes the whole drawing as its face box, without a warning.
fn load_with(args: &PhotoArgs, limits: InputLimits) -> Result<LoadedPhoto, CliError> {
    let (rgb, art) = read_input(&args.photo, limits)?;
    let luma = luma(&rgb);
    let (w, h) = rgb.dimensions();
    let layout = if let Some(path) = &args.regions {
        let text = std::fs::read_to_string(path)
            .map_err(|e| CliError::io(path, format!("cannot read: {e}")))?;
        parse_regions(&text, w, h).map_err(|e| CliError::io(path, e.to_string()))?
    } else {
        let face = match args.face {
            Some(r) if r.fits_in(w, h) => r,
            Some(r) => {
                return Err(CliError::usage_at(
                    &args.photo,
                    linemorph::Error::FaceOutside {
                        x: r.x,
                        y: r.y,
                        w: r.w,
                        h: r.h,
                        width: w,
                        height: h,
                    }
                    .to_string(),
                ))
            }
            None if art => detect_face(&luma).unwrap_or(Rect { x: 0, y: 0, w, h }),
            None => detect_face(&luma).unwrap_or_else(|| {
                say!(
                    "linemorph: {}: no face found; using a centred box (give --face X,Y,W,H or --regions FILE to place it)",
                    args.photo.display()
                );
                linemorph::face::centred_box(w, h)
            }),
        };
        refine_eyes(&layout_from_face(face, w, h), &luma)
    };
    Ok(LoadedPhoto {
        rgb,
        luma,
        layout,
        art,
    })
}

impl AnalysisArgs {
    /// The analysis options these flags describe, checked for range.
    pub fn options(&self) -> Result<AnalysisOptions, CliError> {
        let mut p = EdgeParams::default();
        let unit = |name: &str, v: Option<f32>, dst: &mut f32| -> Result<(), CliError> {
            if let Some(v) = v {
                if !(0.0..=1.0).contains(&v) {
                    return Err(CliError::usage(format!(
                        "--{name} must be within 0..1, got {v}"
                    )));
                }
                *dst = v;
            }
            Ok(())
        };
        let sigma = |name: &str, v: Option<f32>, dst: &mut f32| -> Result<(), CliError> {
            if let Some(v) = v {
                if !(v > 0.0 && v <= 50.0) {
                    return Err(CliError::usage(format!(
                        "--{name} must be within (0, 50], got {v}"
                    )));
                }
                *dst = v;
            }
            Ok(())
        };
        sigma("log-sigma", self.log_sigma, &mut p.log_sigma)?;
        sigma("canny-sigma", self.canny_sigma, &mut p.canny_sigma)?;
        unit("log-slope", self.log_slope, &mut p.log_slope)?;
        unit("canny-low", self.canny_low, &mut p.canny_low)?;
        unit("canny-high", self.canny_high, &mut p.canny_high)?;
        if p.canny_low > p.canny_high {
            return Err(CliError::usage(format!(
                "--canny-low ({}) must not exceed --canny-high ({})",
                p.canny_low, p.canny_high
            )));
        }
        if let Some(t) = self.gradient_threshold {
            if !(t >= 0.0 && t.is_finite()) {
                return Err(CliError::usage(format!(
                    "--gradient-threshold must be >= 0, got {t}"
                )));
            }
            p.gradient_threshold = Some(t);
        }
        if let Some(e) = self.enlarge.filter(|e| !(*e >= 1.0 && *e <= 8.0)) {
            return Err(CliError::usage(format!(
                "--enlarge must be within 1..8, got {e}"
            )));
        }
        if !(self.contour_margin >= 0.0 && self.contour_margin <= 100.0) {
            return Err(CliError::usage(format!(
                "--contour-margin must be within 0..100 pixels, got {}",
                self.contour_margin
            )));
        }
        Ok(AnalysisOptions {
            operator: self.edges,
            edge_params: p,
            // An enlargement asked for is kept, whatever the face's size.
            enlarge: self.enlarge.unwrap_or(AnalysisOptions::default().enlarge),
            detail_face: self.enlarge.map_or(DETAIL_FACE, |_| f32::INFINITY),
            contour_margin: self.contour_margin,
            threshold: match (self.threshold, self.threshold_from) {
                (Some(t), _) => ThresholdSource::Fixed(t),
                (None, ThresholdFrom::Face) => ThresholdSource::Face,
                (None, ThresholdFrom::Image) => ThresholdSource::Image,
            },
            ..AnalysisOptions::default()
        })
    }
}

impl LodArgs {
    /// `lod` with these flags applied on top: `--min-length` for every
    /// window, then each `--window-min-length`, then `--no-dots`.
    pub fn apply(&self, mut lod: LevelOfDetail) -> Result<LevelOfDetail, CliError> {
        if let Some(m) = self.min_length {
            if !(m >= 0.0 && m.is_finite()) {
                return Err(CliError::usage(format!(
                    "--min-length must be >= 0, got {m}"
                )));
            }
            lod.min_length = [m; 5];
        }
        for &(name, px) in &self.window_min_length {
            let i = WindowName::ALL.iter().position(|&w| w == name).unwrap_or(0);
            lod.min_length[i] = px;
        }
        if self.no_dots {
            lod.keep_dots = false;
        }
        Ok(lod)
    }
}
