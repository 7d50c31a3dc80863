//! The animation front door: portraits of two or more expressions of one
//! face, brought into the first one's frame and morphed leg by leg (A → B,
//! B → C, …) with no control points; played as raster frames, an animated
//! GIF or an animated SVG.
//!
//! A leg is one stroke-mode morph ([`morph_scenes`]: every stroke travels
//! to its nearest counterpart) split into the parts that move and the parts
//! that cross-fade, or, in pixel mode, the paper's pixel correspondences.
//! Consecutive legs share their keyframe exactly: the last frame of a leg
//! is its end portrait, which is the first frame of the next.
//!
//! Frames are rendered in parallel in chunks into reused canvases and
//! handed on in order, so the output does not depend on the thread count.
//!
//! ```no_run
//! use linemorph::{style::Style, Animation, AnimationOptions, Portrait};
//! let a = Portrait::from_photo(&image::open("a.jpg").unwrap().to_rgb8());
//! let b = Portrait::from_photo(&image::open("b.jpg").unwrap().to_rgb8());
//! let anim = Animation::from_portraits(&[a, b], &Style::default(), AnimationOptions::default(), true).unwrap();
//! let gif = anim.gif(Vec::new(), &mut |_| {}).unwrap();
//! ```

use std::io::Write;

use rayon::prelude::*;
use tiny_skia::Pixmap;

use crate::face::{is_aligned, Similarity};
use crate::morph::{
    correspondences, frame_bilevel_into, splat_grey, Correspondences, MorphError, GREY_ONE,
};
use crate::portrait::{fit_params, Portrait};
use crate::raster::dt::Metric;
use crate::raster::luma::luma_of;
use crate::raster::{round_u8, Bitmap};
use crate::render::coverage::{render_frame, Coverage, LumaCanvas, Surface};
use crate::render::drawing::Drawing;
use crate::render::gif::{encode_delta, GifError, GifSink, Repeat, LEVELS};
use crate::render::lottie::{lottie_json, tgs, LottieTiming, TgsError};
use crate::render::paint::{encode_grey_png, encode_png};
use crate::render::smil::{animated_svg, MorphPart, RepeatMode, Timing};
use crate::render::styling::{portrait_style, style_scene};
use crate::scene::Scene;
use crate::stroke_morph::{lerp_scene, morph_scenes, Counts, RegionMotion, ScenePair};
use crate::style::{BaseMode, Style};

/// The most steps a leg may have: 1000 in-betweens are over half a minute
/// at 30 fps.
pub const MAX_STEPS: usize = 1000;

/// How pixel-mode frames are shaded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shade {
    /// Each moving pixel lands on the nearest pixel: black on white.
    Bilevel,
    /// Each moving pixel is splatted with bilinear coverage: anti-aliased.
    Grey,
}

/// What moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MorphMode {
    /// Strokes stay curves while they move (vector and raster outputs).
    Strokes,
    /// Every ink pixel moves alone, as in the paper (raster outputs only).
    Pixels(Shade),
}

/// Settings of an animation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnimationOptions {
    /// Steps per leg: a leg has `steps + 1` frames, the last shared with
    /// the next leg. `1..=MAX_STEPS`.
    pub steps: usize,
    /// Frames per second, `(0, 100]`.
    pub fps: f32,
    /// Whether it plays once, loops, or goes back and forth.
    pub repeat: RepeatMode,
    /// What moves.
    pub mode: MorphMode,
    /// The metric of "nearest".
    pub metric: Metric,
    /// A's strokes fade out while B's fade in, instead of moving.
    pub crossfade: bool,
    /// Compute the pixel correspondences of every leg even in stroke mode
    /// (to write them out).
    pub pixel_pairs: bool,
}

impl Default for AnimationOptions {
    fn default() -> Self {
        AnimationOptions {
            steps: 60,
            fps: 30.0,
            repeat: RepeatMode::Loop,
            mode: MorphMode::Strokes,
            metric: Metric::L2,
            crossfade: false,
            pixel_pairs: false,
        }
    }
}

/// Why an animation could not be made or written.
#[derive(Debug, thiserror::Error)]
pub enum AnimationError {
    /// Fewer than two keyframes.
    #[error("an animation needs at least two portraits, got {0}")]
    TooFewKeys(usize),
    /// A keyframe's scene differs in size from the first.
    #[error(
        "portrait {index} is {width}×{height} pixels but the first is {first_width}×{first_height}; \
         align the portraits (or give photos of one size)"
    )]
    SizeMismatch {
        /// Zero-based index of the keyframe.
        index: usize,
        /// Its width, pixels.
        width: u32,
        /// Its height, pixels.
        height: u32,
        /// The first keyframe's width, pixels.
        first_width: u32,
        /// The first keyframe's height, pixels.
        first_height: u32,
    },
    /// A keyframe draws no ink.
    #[error(
        "portrait {0} draws no ink, so there is nothing to morph to or from; \
         check that the photo shows a face, or try another style"
    )]
    NoInk(usize),
    /// `steps` outside `1..=MAX_STEPS`.
    #[error("the number of steps must be within 1..={MAX_STEPS}, got {0}")]
    BadSteps(usize),
    /// `fps` outside `(0, 100]`.
    #[error("the frame rate must be within (0, 100] frames per second, got {0}")]
    BadFps(f32),
    /// A vector output of a pixel-mode animation.
    #[error(
        "pixel mode draws raster frames only; write a GIF or PNG frames, or morph strokes for SVG"
    )]
    NoVector,
    /// The canvas is too large to render.
    #[error("the {0}×{1} canvas is too large to render")]
    Canvas(u32, u32),
    /// Writing the GIF failed.
    #[error(transparent)]
    Gif(#[from] GifError),
    /// Writing the animated PNG failed.
    #[error("could not write the animated PNG: {0}")]
    Png(String),
    /// A frame could not be encoded as PNG.
    #[error("could not encode frame {0} as PNG")]
    FramePng(usize),
    /// The animation does not fit Telegram's sticker limits.
    #[error(transparent)]
    Tgs(#[from] TgsError),
}

/// One part of a leg: a scene pair drawn in order, with its cross-fade
/// opacities `(at A, at B)` if it fades.
#[derive(Clone, Debug)]
struct Part {
    pair: ScenePair,
    fade: Option<(f32, f32)>,
    /// The part styled at both ends (what the vector outputs write).
    ends: (Drawing, Drawing),
    /// Whether the two ends have one structure (every item a counterpart
    /// whose paths interpolate): the in-betweens are then the ends
    /// interpolated, as the animated SVG and Lottie play them, not styled
    /// again frame by frame.
    lerps: bool,
}

impl Part {
    /// The part of `pair` with `fade`, its ends styled with `style`.
    fn new(pair: ScenePair, fade: Option<(f32, f32)>, style: &Style) -> Part {
        let ends = rayon::join(
            || style_scene(&pair.start, style),
            || style_scene(&pair.end, style),
        );
        let lerps = ends.0.interpolates_to(&ends.1);
        Part {
            pair,
            fade,
            ends,
            lerps,
        }
    }
}

/// One leg, from one keyframe to the next.
struct Leg {
    parts: Vec<Part>,
    pixels: Option<Correspondences>,
}

/// An animation through two or more keyframes of one size.
pub struct Animation {
    width: u32,
    height: u32,
    style: Style,
    opts: AnimationOptions,
    keys: Vec<Scene>,
    legs: Vec<Leg>,
    paper: [u8; 3],
    ink: [u8; 3],
}

/// Which items of one kind a part takes.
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
        face_width: s.face_width,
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

/// The parts of a leg, drawn in order, with their cross-fades: the whole
/// morph, with the line layer's solid areas (and the regions, when they
/// fade) of A fading out and B's fading in under the moving strokes; or,
/// with `crossfade`, A's half fading out and B's fading in.
fn parts(pair: &ScenePair, motion: RegionMotion, crossfade: bool, style: &Style) -> Vec<Part> {
    use Side::*;
    if crossfade {
        return vec![
            Part::new(subset(pair, A, A, A, A), Some((1.0, 0.0)), style),
            Part::new(subset(pair, B, B, B, B), Some((0.0, 1.0)), style),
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
    out.retain(|(p, _): &(ScenePair, _)| {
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
    out.into_iter()
        .map(|(p, fade)| Part::new(p, fade, style))
        .collect()
}

fn with_opacity(mut d: Drawing, f: f32) -> Drawing {
    for l in &mut d.layers {
        for it in &mut l.items {
            it.opacity *= f;
        }
    }
    d
}

fn rgb(c: crate::style::Color) -> [u8; 3] {
    [c.r, c.g, c.b]
}

/// Maps a canvas's pixels to palette levels `0..LEVELS` by how far their
/// luma lies from the paper's towards the ink's, through a table on the
/// 8-bit luma (a division per pixel would cost more than the rest).
struct LevelMap {
    /// The paper's luma.
    paper: i32,
    /// Paper minus ink luma (negative for light ink on dark paper), never 0.
    span: i32,
    table: [u8; 256],
}

impl LevelMap {
    fn new(paper: [u8; 3], ink: [u8; 3]) -> Self {
        let p = luma_of(paper[0], paper[1], paper[2]) as i32;
        let i = luma_of(ink[0], ink[1], ink[2]) as i32;
        // Ink as light as the paper still gets levels: one grey level apart.
        let span = if p == i { 1 } else { p - i };
        let top = (LEVELS - 1) as i32;
        let mut table = [0u8; 256];
        for (l, v) in table.iter_mut().enumerate() {
            // round(top · (paper − l) / span), clamped to 0..=top; the
            // signs are moved to the numerator so the rounding divides by a
            // positive number.
            let d = (p - l as i32) * top * span.signum();
            let s = span.abs();
            *v = ((2 * d + s).div_euclid(2 * s)).clamp(0, top) as u8;
        }
        LevelMap {
            paper: p,
            span,
            table,
        }
    }

    /// The levels of a grey canvas into `out`, reused.
    fn levels(&self, canvas: &LumaCanvas, out: &mut Vec<u8>) {
        out.clear();
        out.extend(canvas.data().iter().map(|&l| self.table[l as usize]));
    }

    /// The ink set of a grey canvas: pixels at least half-way to the ink.
    fn ink(&self, canvas: &LumaCanvas) -> Bitmap {
        let w = canvas.width();
        let d = canvas.data();
        Bitmap::from_fn(w, d.len() / w.max(1), |x, y| {
            2 * (self.paper - d[y * w + x] as i32) * self.span.signum() >= self.span.abs()
        })
    }
}

/// A reusable canvas and the scratch of a pixel-mode frame.
struct Canvas<S> {
    surface: S,
    cov: Coverage,
    /// The coverage of a grey pixel-mode frame ([`splat_grey`]), all zero
    /// between frames: it is cleared as it is read.
    grey: Vec<u16>,
    bits: Bitmap,
}

impl<S: Surface> Canvas<S> {
    fn new(w: u32, h: u32) -> Result<Canvas<S>, AnimationError> {
        Ok(Canvas {
            surface: S::new(w, h).ok_or(AnimationError::Canvas(w, h))?,
            cov: Coverage::new(w as usize, h as usize),
            grey: Vec::new(),
            bits: Bitmap::new(0, 0),
        })
    }
}

impl Animation {
    /// An animation through `keys`, scenes of one size (photo pixels) in
    /// play order, styled by `style`. Errors: fewer than two keys, sizes
    /// that differ, a key with no ink, options out of range. Cost: one
    /// stroke morph per leg (two feature transforms each, O(pixels)), and
    /// in pixel mode a render and the correspondences per leg.
    pub fn new(
        keys: Vec<Scene>,
        style: &Style,
        opts: AnimationOptions,
    ) -> Result<Animation, AnimationError> {
        Animation::build(keys, None, style, opts)
    }

    /// An animation through line images given as ink (one size, in play
    /// order), morphed directly as the paper defines it: in pixel mode the
    /// ink pixels themselves travel; in stroke mode each image is first
    /// traced and fitted into strokes, fills and dots
    /// ([`crate::scene::art_scene`]). Errors as [`new`](Self::new).
    /// Cost: the tracing, then as `new`.
    pub fn from_ink(
        inks: Vec<Bitmap>,
        style: &Style,
        opts: AnimationOptions,
    ) -> Result<Animation, AnimationError> {
        let params = fit_params(style);
        let keys = inks
            .par_iter()
            .map(|ink| {
                // Pixel mode moves the ink itself: nothing to trace.
                if matches!(opts.mode, MorphMode::Pixels(_)) {
                    return Scene::empty(ink.width() as u32, ink.height() as u32);
                }
                crate::scene::art_scene(
                    ink,
                    style.base.min_area as usize,
                    &params,
                    style.base.mode == BaseMode::Outline,
                )
            })
            .collect();
        Animation::build(keys, Some(inks), style, opts)
    }

    fn build(
        keys: Vec<Scene>,
        given_ink: Option<Vec<Bitmap>>,
        style: &Style,
        opts: AnimationOptions,
    ) -> Result<Animation, AnimationError> {
        if keys.len() < 2 {
            return Err(AnimationError::TooFewKeys(keys.len()));
        }
        if opts.steps == 0 || opts.steps > MAX_STEPS {
            return Err(AnimationError::BadSteps(opts.steps));
        }
        if !(opts.fps > 0.0 && opts.fps <= 100.0) {
            return Err(AnimationError::BadFps(opts.fps));
        }
        let (width, height) = (keys[0].width, keys[0].height);
        if let Some((index, s)) = keys
            .iter()
            .enumerate()
            .find(|(_, s)| (s.width, s.height) != (width, height))
        {
            return Err(AnimationError::SizeMismatch {
                index,
                width: s.width,
                height: s.height,
                first_width: width,
                first_height: height,
            });
        }
        // One pen for every frame: the first key's, as its portrait has it.
        let style = &*portrait_style(&keys[0], style);
        let paper = rgb(style.paper.color);
        let ink = rgb(style.detail.color);
        let levels = LevelMap::new(paper, ink);
        let params = fit_params(style);
        let motion = match style.base.mode {
            BaseMode::Outline | BaseMode::None => RegionMotion::Move,
            BaseMode::Fill | BaseMode::Hatch => RegionMotion::Fade,
        };
        let pixel_mode = matches!(opts.mode, MorphMode::Pixels(_));
        // The ink of each key as drawn, when pixels move or are asked for.
        let inks: Option<Vec<Bitmap>> = if given_ink.is_some() {
            given_ink
        } else if pixel_mode || opts.pixel_pairs {
            let mut canvas = Canvas::<LumaCanvas>::new(width, height)?;
            Some(
                keys.iter()
                    .map(|s| {
                        render_frame(&style_scene(s, style), &mut canvas.surface, &mut canvas.cov);
                        levels.ink(&canvas.surface)
                    })
                    .collect(),
            )
        } else {
            None
        };
        let morph_err = |leg: usize, e: MorphError| match e {
            MorphError::NoInkA => AnimationError::NoInk(leg),
            _ => AnimationError::NoInk(leg + 1),
        };
        let legs = (0..keys.len() - 1)
            .into_par_iter()
            .map(|i| -> Result<Leg, AnimationError> {
                let pixels = match &inks {
                    Some(inks) => Some(
                        correspondences(&inks[i], &inks[i + 1], opts.metric)
                            .map_err(|e| morph_err(i, e))?,
                    ),
                    None => None,
                };
                let parts = if pixel_mode {
                    Vec::new()
                } else {
                    let pair = morph_scenes(&keys[i], &keys[i + 1], opts.metric, &params, motion)
                        .map_err(|e| morph_err(i, e))?;
                    parts(&pair, motion, opts.crossfade, style)
                };
                Ok(Leg { parts, pixels })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Animation {
            width,
            height,
            style: style.clone(),
            opts,
            keys,
            legs,
            paper,
            ink,
        })
    }

    /// An animation through portraits in play order: each drawn on its own
    /// photo, then (with `align`) scaled and moved so that its face box
    /// lands on the first one's, unless the two already agree (see
    /// [`is_aligned`]). Without `align` every photo must have the first's
    /// size. The portraits are analysed in parallel. Errors as
    /// [`new`](Self::new). Cost: one analysis per portrait, then `new`.
    pub fn from_portraits(
        portraits: &[Portrait],
        style: &Style,
        opts: AnimationOptions,
        align: bool,
    ) -> Result<Animation, AnimationError> {
        let Some(first) = portraits.first() else {
            return Err(AnimationError::TooFewKeys(0));
        };
        let (w, h) = first.size();
        let face = first.layout().face;
        let keys = portraits
            .par_iter()
            .map(|p| {
                let scene = p.scene(style);
                if !align || is_aligned((w, h), face, p.size(), p.layout().face) {
                    return scene;
                }
                scene.transformed(&Similarity::between(p.layout().face, face), w, h)
            })
            .collect();
        Animation::new(keys, style, opts)
    }

    /// Width and height of every frame, pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The options it was made with.
    pub fn options(&self) -> &AnimationOptions {
        &self.opts
    }

    /// The keyframes' scenes, aligned, in play order.
    pub fn keys(&self) -> &[Scene] {
        &self.keys
    }

    /// The pixel correspondences of each leg, when pixel mode or
    /// [`AnimationOptions::pixel_pairs`] asked for them.
    pub fn correspondences(&self) -> Vec<&Correspondences> {
        self.legs.iter().filter_map(|l| l.pixels.as_ref()).collect()
    }

    /// Frames from the first keyframe to the last: `steps` per leg, plus
    /// the first.
    fn forward_frames(&self) -> usize {
        self.legs.len() * self.opts.steps + 1
    }

    /// Number of frames in play order: the forward frames, and for
    /// ping-pong the way back without repeating either end.
    pub fn frame_count(&self) -> usize {
        let n = self.forward_frames();
        match self.opts.repeat {
            RepeatMode::PingPong => (2 * n).saturating_sub(2).max(1),
            _ => n,
        }
    }

    /// The frame indices (play order, going forward) of the keyframes.
    pub fn keyframe_frames(&self) -> Vec<usize> {
        (0..=self.legs.len()).map(|i| i * self.opts.steps).collect()
    }

    /// Leg and parameter `t ∈ [0, 1]` of frame `i` in play order (clamped
    /// to the last frame).
    fn at(&self, i: usize) -> (usize, f32) {
        let n = self.forward_frames();
        let i = i.min(self.frame_count() - 1);
        let j = if i < n { i } else { 2 * n - 2 - i };
        let k = self.opts.steps;
        let leg = (j / k).min(self.legs.len() - 1);
        (leg, (j - leg * k) as f32 / k as f32)
    }

    /// The styled drawings of a stroke-mode frame, one per part (its styled
    /// ends interpolated where they can be, else its scenes interpolated
    /// and styled), with the parts' cross-fade opacities applied, merged
    /// into one drawing.
    fn frame_drawing(&self, leg: usize, t: f32) -> Drawing {
        let mut merged: Option<Drawing> = None;
        for p in &self.legs[leg].parts {
            let (a, b) = &p.ends;
            let d = p.lerps.then(|| a.lerp(b, t)).flatten();
            let d = d.unwrap_or_else(|| style_scene(&lerp_scene(&p.pair, t), &self.style));
            let d = match p.fade {
                Some((o0, o1)) => with_opacity(d, o0 + t * (o1 - o0)),
                None => d,
            };
            match &mut merged {
                None => merged = Some(d),
                Some(m) => m.layers.extend(d.layers),
            }
        }
        merged.unwrap_or_else(|| style_scene(&self.keys[leg], &self.style))
    }

    /// Draws frame `i` (play order) into `canvas`.
    fn draw<S: Surface>(&self, i: usize, canvas: &mut Canvas<S>) {
        let (leg, t) = self.at(i);
        let l = &self.legs[leg];
        match (self.opts.mode, &l.pixels) {
            (MorphMode::Pixels(shade), Some(c)) => {
                let mix = |c: f32| {
                    let c = c.clamp(0.0, 1.0);
                    let ch = |i: usize| {
                        round_u8(
                            self.paper[i] as f32 + c * (self.ink[i] as f32 - self.paper[i] as f32),
                        )
                    };
                    [ch(0), ch(1), ch(2)]
                };
                let surface = &mut canvas.surface;
                match shade {
                    // Most of a frame is bare paper: the canvas is cleared
                    // to it at once, and only the ink is painted.
                    Shade::Bilevel => {
                        frame_bilevel_into(c, t, &mut canvas.bits);
                        let (on, off) = (mix(1.0), mix(0.0));
                        surface.clear(off);
                        for (k, &b) in canvas.bits.as_slice().iter().enumerate() {
                            if b {
                                surface.set(k, on);
                            }
                        }
                    }
                    Shade::Grey => {
                        let n = c.width as usize * c.height as usize;
                        if canvas.grey.len() != n {
                            canvas.grey = vec![0; n];
                        }
                        splat_grey(c, t, &mut canvas.grey);
                        // The ink saturates: only the grey between is mixed,
                        // from a table of its levels.
                        let one = GREY_ONE as usize;
                        let shades: [[u8; 3]; GREY_ONE as usize + 1] =
                            std::array::from_fn(|g| mix(g as f32 / one as f32));
                        surface.paint_levels(&mut canvas.grey, &shades);
                    }
                }
            }
            // A keyframe is drawn as its own portrait: the morph's ends
            // hold the other portrait's strokes collapsed onto this one's
            // lines, at no width, which rasterizers would leave as specks.
            _ => {
                let drawing = if t <= 0.0 {
                    style_scene(&self.keys[leg], &self.style)
                } else if t >= 1.0 {
                    style_scene(&self.keys[leg + 1], &self.style)
                } else {
                    self.frame_drawing(leg, t)
                };
                render_frame(&drawing, &mut canvas.surface, &mut canvas.cov)
            }
        }
    }

    /// Frame `i` (play order) as RGB. Cost: one render.
    pub fn frame(&self, i: usize) -> Result<image::RgbImage, AnimationError> {
        let mut canvas = Canvas::<Pixmap>::new(self.width, self.height)?;
        self.draw(i, &mut canvas);
        Ok(crate::render::paint::to_rgb(&canvas.surface))
    }

    /// Every frame in play order, rendered in parallel: `work(i, rgba, out)`
    /// runs on a worker for frame `i` with its canvas (RGBA, opaque) and a
    /// reused output buffer of its own; `sink(i, out)` then runs on the
    /// calling thread for each frame in order. Canvases and buffers are
    /// reused from chunk to chunk, so memory is a few frames whatever the
    /// length, and the result does not depend on the thread count.
    /// Stops at the first error of `sink`. Cost: one render per frame.
    pub fn for_each_frame<S, E>(
        &self,
        work: impl Fn(usize, &Pixmap, &mut S) + Sync,
        sink: impl FnMut(usize, &mut S) -> Result<(), E>,
    ) -> Result<(), E>
    where
        S: Default + Send,
        E: From<AnimationError>,
    {
        self.each_frame(work, sink)
    }

    /// Every frame in play order as the bytes of a PNG file (fast
    /// compression), rendered and encoded in parallel; `sink(i, png)` runs
    /// on the calling thread for each frame in order. 8-bit grey when the
    /// style's paper and inks are all grey, as a black-and-white style's
    /// are: those frames are rendered straight to grey (a quarter of the
    /// bytes of RGBA to paint, and no pass to find them grey), the same
    /// bytes as [`encode_png`] of the RGBA canvas. Else RGB, as
    /// [`encode_png`] writes it. Errors: `sink`'s, and an encoding failure.
    /// Cost: one render and one PNG encoding per frame.
    pub fn for_each_frame_png<E>(
        &self,
        mut sink: impl FnMut(usize, &[u8]) -> Result<(), E>,
    ) -> Result<(), E>
    where
        E: From<AnimationError>,
    {
        let checked = |i: usize, png: &mut Vec<u8>| {
            if png.is_empty() {
                return Err(AnimationError::FramePng(i).into());
            }
            sink(i, png)
        };
        // An in-memory encoding of a valid canvas does not fail; if it
        // did, the buffer is left empty and `checked` reports it.
        if self.is_grey() {
            let (w, h) = (self.width, self.height);
            self.each_frame(
                |_, canvas: &LumaCanvas, png: &mut Vec<u8>| {
                    if encode_grey_png(canvas.data(), w, h, true, png).is_err() {
                        png.clear();
                    }
                },
                checked,
            )
        } else {
            self.each_frame(
                |_, pixmap: &Pixmap, png: &mut Vec<u8>| {
                    if encode_png(pixmap, true, png).is_err() {
                        png.clear();
                    }
                },
                checked,
            )
        }
    }

    /// Whether every colour the frames can hold is grey: the paper and each
    /// ink of the style (a grey blended over grey stays grey; the paper and
    /// the ink of pixel mode are the style's too).
    fn is_grey(&self) -> bool {
        let s = &self.style;
        [
            s.paper.color,
            s.base.color,
            s.lines.color,
            s.hatch.color,
            s.detail.color,
        ]
        .iter()
        .all(|c| c.r == c.g && c.g == c.b)
    }

    /// [`Animation::for_each_frame`] on any kind of canvas.
    fn each_frame<C, S, E>(
        &self,
        work: impl Fn(usize, &C, &mut S) + Sync,
        mut sink: impl FnMut(usize, &mut S) -> Result<(), E>,
    ) -> Result<(), E>
    where
        C: Surface,
        S: Default + Send,
        E: From<AnimationError>,
    {
        let n = self.frame_count();
        let chunk = (2 * rayon::current_num_threads()).clamp(2, 16).min(n);
        let mut slots: Vec<(Canvas<C>, S)> = (0..chunk)
            .map(|_| Ok((Canvas::new(self.width, self.height)?, S::default())))
            .collect::<Result<_, AnimationError>>()?;
        for start in (0..n).step_by(chunk) {
            let m = chunk.min(n - start);
            slots[..m]
                .par_iter_mut()
                .enumerate()
                .for_each(|(j, (canvas, out))| {
                    self.draw(start + j, canvas);
                    work(start + j, &canvas.surface, out);
                });
            for (j, (_, out)) in slots[..m].iter_mut().enumerate() {
                sink(start + j, out)?;
            }
        }
        Ok(())
    }

    /// The animation as a GIF on `out`: the 16-level palette from paper to
    /// the detail ink, each frame after the first only the rectangle that
    /// changed (levels and LZW computed in parallel). `progress(frames
    /// written)` is called after each frame. Returns the writer, flushed.
    /// Errors: a canvas over GIF's 65535 px a side, write failures.
    /// Cost: one render and one LZW pass per frame.
    pub fn gif<W: Write>(
        &self,
        out: W,
        progress: &mut dyn FnMut(usize),
    ) -> Result<W, AnimationError> {
        let (gw, gh) = crate::render::gif::gif_size(self.width as usize, self.height as usize)?;
        let repeat = if self.opts.repeat == RepeatMode::Once {
            Repeat::Once
        } else {
            Repeat::Loop
        };
        let mut sink = GifSink::new(out, gw, gh, self.paper, self.ink, self.opts.fps, repeat)?;
        let levels = LevelMap::new(self.paper, self.ink);
        // Each slot keeps its frame's levels and its encoding; the levels of
        // the frame before a chunk are kept to encode its first frame.
        #[derive(Default)]
        struct Slot {
            levels: Vec<u8>,
            encoded: Option<crate::render::gif::EncodedFrame>,
        }
        let n = self.frame_count();
        let chunk = (2 * rayon::current_num_threads()).clamp(2, 16).min(n);
        let mut canvases: Vec<Canvas<LumaCanvas>> = (0..chunk)
            .map(|_| Canvas::new(self.width, self.height))
            .collect::<Result<_, _>>()?;
        let mut slots: Vec<Slot> = (0..chunk).map(|_| Slot::default()).collect();
        let mut previous: Vec<u8> = Vec::new();
        for start in (0..n).step_by(chunk) {
            let m = chunk.min(n - start);
            canvases[..m]
                .par_iter_mut()
                .zip(&mut slots[..m])
                .enumerate()
                .for_each(|(j, (canvas, slot))| {
                    self.draw(start + j, canvas);
                    levels.levels(&canvas.surface, &mut slot.levels);
                });
            let encoded: Vec<Result<_, GifError>> = (0..m)
                .into_par_iter()
                .map(|j| {
                    let prev = if j > 0 {
                        Some(slots[j - 1].levels.as_slice())
                    } else {
                        (!previous.is_empty()).then_some(previous.as_slice())
                    };
                    encode_delta(prev, &slots[j].levels, gw, gh)
                })
                .collect();
            for (j, e) in encoded.into_iter().enumerate() {
                slots[j].encoded = Some(e?);
            }
            for (j, slot) in slots[..m].iter_mut().enumerate() {
                if let Some(e) = slot.encoded.take() {
                    sink.push_encoded(e)?;
                }
                progress(start + j + 1);
            }
            std::mem::swap(&mut previous, &mut slots[m - 1].levels);
        }
        Ok(sink.finish()?)
    }

    /// The animation as an animated PNG (APNG) on `out`: a 4-bit palette
    /// PNG of 15 levels from paper to ink and a transparent index; after the first
    /// frame, each frame is the rectangle that changed, blended over the
    /// last (so it plays in every browser, and as its first frame in any PNG
    /// viewer). Loops forever unless the animation plays once. Frames are
    /// rendered in parallel, compressed in order; the writer is flushed at
    /// the end. `progress(frames written)` after each frame. Cost: one render and one deflate of the
    /// changed rectangle per frame.
    pub fn apng<W: Write>(
        &self,
        out: W,
        progress: &mut dyn FnMut(usize),
    ) -> Result<(), AnimationError> {
        use crate::render::gif::changed_rect;
        let png_err = |e: png::EncodingError| AnimationError::Png(e.to_string());
        let (w, h) = (self.width, self.height);
        let n = self.frame_count();
        // Fifteen levels and a transparent index fit four bits, two pixels
        // a byte, which deflate packs tighter than the GIF's LZW packs its
        // sixteen levels (a seventeenth, transparent, index would need
        // eight bits and come out larger than the GIF).
        const STEPS: u32 = 14;
        const CLEAR: u8 = 15;
        let mut table = Vec::with_capacity(48);
        for j in 0..=STEPS {
            for c in 0..3 {
                let (a, b) = (self.paper[c] as u32, self.ink[c] as u32);
                table.push(((a * (STEPS - j) + b * j + STEPS / 2) / STEPS) as u8);
            }
        }
        table.extend_from_slice(&self.paper);
        let mut alpha = vec![255u8; CLEAR as usize];
        alpha.push(0);
        let top = (LEVELS - 1) as u32;
        let to4: Vec<u8> = (0..=top)
            .map(|l| ((l * STEPS + top / 2) / top) as u8)
            .collect();
        let mut enc = png::Encoder::new(out, w, h);
        enc.set_color(png::ColorType::Indexed);
        enc.set_depth(png::BitDepth::Four);
        enc.set_palette(table);
        enc.set_trns(alpha);
        // Palette indices have no gradient for a filter to predict; the
        // unchanged pixels are long runs of the transparent index.
        enc.set_filter(png::Filter::NoFilter);
        enc.set_deflate_compression(png::DeflateCompression::Level(9));
        let plays = if self.opts.repeat == RepeatMode::Once {
            1
        } else {
            0
        };
        enc.set_animated(n as u32, plays).map_err(png_err)?;
        // 1/fps seconds as a fraction of 16-bit parts; fps is at most 100.
        enc.set_frame_delay(
            100,
            (self.opts.fps * 100.0).round().clamp(1.0, 10_000.0) as u16,
        )
        .map_err(png_err)?;
        let mut writer = enc.write_header().map_err(png_err)?;
        let levels = LevelMap::new(self.paper, self.ink);
        let mut previous: Vec<u8> = Vec::new();
        let mut packed: Vec<u8> = Vec::new();
        let w = w as usize;
        self.each_frame(
            |_, canvas: &LumaCanvas, out: &mut Vec<u8>| {
                levels.levels(canvas, out);
                for v in out.iter_mut() {
                    *v = to4[*v as usize];
                }
            },
            |i, cur: &mut Vec<u8>| -> Result<(), AnimationError> {
                let rect = if previous.is_empty() {
                    Some([0, 0, w, h as usize])
                } else {
                    changed_rect(&previous, cur, w, h as usize)
                };
                packed.clear();
                // A frame carries time: an unchanged one is a transparent pixel.
                let [x, y, rw, rh] =
                    match rect {
                        Some(r) => {
                            let [x, y, rw, rh] = r;
                            for row in y..y + rh {
                                let span = row * w + x..row * w + x + rw;
                                let c = &cur[span.clone()];
                                let p = previous.get(span).unwrap_or(&[]);
                                let px = |k: usize| match p.get(k) {
                                    Some(&q) if q == c[k] => CLEAR,
                                    _ => c[k],
                                };
                                packed.extend((0..rw).step_by(2).map(|k| {
                                    (px(k) << 4) | if k + 1 < rw { px(k + 1) } else { 0 }
                                }));
                            }
                            r
                        }
                        None => {
                            packed.push(CLEAR << 4);
                            [0, 0, 1, 1]
                        }
                    };
                writer.set_frame_position(0, 0).map_err(png_err)?;
                writer
                    .set_frame_dimension(rw as u32, rh as u32)
                    .map_err(png_err)?;
                writer
                    .set_frame_position(x as u32, y as u32)
                    .map_err(png_err)?;
                writer
                    .set_blend_op(if i == 0 {
                        png::BlendOp::Source
                    } else {
                        png::BlendOp::Over
                    })
                    .map_err(png_err)?;
                writer
                    .set_dispose_op(png::DisposeOp::None)
                    .map_err(png_err)?;
                writer.write_image_data(&packed).map_err(png_err)?;
                std::mem::swap(&mut previous, cur);
                progress(i + 1);
                Ok(())
            },
        )?;
        writer.finish().map_err(png_err)
    }

    /// The styled ends of every part of every leg, for vector outputs.
    /// Errors: [`AnimationError::NoVector`] in pixel mode.
    pub fn styled_legs(&self) -> Result<Vec<Vec<MorphPart>>, AnimationError> {
        if matches!(self.opts.mode, MorphMode::Pixels(_)) {
            return Err(AnimationError::NoVector);
        }
        Ok(self
            .legs
            .iter()
            .map(|l| {
                l.parts
                    .iter()
                    .map(|p| (p.ends.0.clone(), p.ends.1.clone(), p.fade))
                    .collect()
            })
            .collect())
    }

    /// The SMIL timing: seconds per leg and the repeat mode.
    pub fn timing(&self) -> Timing {
        Timing {
            seconds: self.opts.steps as f32 / self.opts.fps,
            repeat: self.opts.repeat,
        }
    }

    /// The animation as an animated SVG that plays in a browser with no
    /// script; a static renderer shows the first keyframe. Errors:
    /// [`AnimationError::NoVector`] in pixel mode. Cost: linear in the
    /// path data.
    pub fn svg(&self) -> Result<String, AnimationError> {
        Ok(animated_svg(&self.styled_legs()?, self.timing()))
    }

    /// The Lottie timing: the animation's frame rate, `steps` frames per
    /// leg and its repeat mode.
    pub fn lottie_timing(&self) -> LottieTiming {
        LottieTiming {
            fps: self.opts.fps,
            frames_per_leg: self.opts.steps.min(u32::MAX as usize) as u32,
            repeat: self.opts.repeat,
        }
    }

    /// The animation as a Lottie (Bodymovin) document, compact JSON, its
    /// frame `i` at the moment of raster frame `i` (at a keyframe it shows
    /// the leg's end drawing, as [`Animation::svg`] does, not the
    /// keyframe's own portrait). Errors:
    /// [`AnimationError::NoVector`] in pixel mode. Cost: linear in the
    /// path data.
    pub fn lottie(&self) -> Result<String, AnimationError> {
        Ok(lottie_json(&self.styled_legs()?, self.lottie_timing()))
    }

    /// The animation as a Telegram sticker (`.tgs`, gzipped): 512×512,
    /// 60 fps, at most 3 s and 64 KB. Errors:
    /// [`AnimationError::NoVector`] in pixel mode,
    /// [`AnimationError::Tgs`] beyond Telegram's limits. Cost: linear in
    /// the path data, plus a gzip pass.
    pub fn tgs(&self) -> Result<Vec<u8>, AnimationError> {
        Ok(tgs(&self.styled_legs()?, self.lottie_timing())?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lines::fit::fit;
    use crate::raster::GrayF;

    #[test]
    fn level_map_runs_from_paper_to_ink_either_way_round() {
        let px = |l: u8| {
            let mut c = LumaCanvas::new(1, 1).unwrap();
            c.clear([l; 3]);
            c
        };
        let top = LEVELS as u8 - 1;
        let mut out = Vec::new();
        // Black ink on white paper, and white ink on black paper: the paper
        // is level 0 and the ink the top level, and only the ink is ink.
        for (paper, ink) in [(255u8, 0u8), (0, 255)] {
            let lm = LevelMap::new([paper; 3], [ink; 3]);
            lm.levels(&px(paper), &mut out);
            assert_eq!(out, [0]);
            lm.levels(&px(ink), &mut out);
            assert_eq!(out, [top]);
            assert!(!lm.ink(&px(paper)).get(0, 0));
            assert!(lm.ink(&px(ink)).get(0, 0));
        }
        // Ink the colour of the paper: no division by zero, paper is level 0.
        let lm = LevelMap::new([128; 3], [128; 3]);
        lm.levels(&px(128), &mut out);
        assert_eq!(out, [0]);
    }

    /// A scene of one horizontal line at height `y`.
    fn line_at(y: f32) -> Scene {
        let samples: Vec<[f32; 2]> = (10..50).map(|x| [x as f32 + 0.5, y]).collect();
        let params = crate::lines::fit::FitParams {
            tolerance: 0.8,
            corner_angle: 60.0,
        };
        let f = fit(&samples, false, &params);
        Scene {
            width: 60,
            height: 40,
            regions: Vec::new(),
            strokes: vec![crate::scene::Stroke {
                window: None,
                length: 40.0,
                closed: false,
                samples,
                fit: f,
                strength: None,
                free_ends: [true, true],
                weight: 1.0,
            }],
            dots: Vec::new(),
            solids: Vec::new(),
            tone: None,
            face_width: 0.0,
        }
    }

    fn opts(steps: usize, repeat: RepeatMode) -> AnimationOptions {
        AnimationOptions {
            steps,
            repeat,
            ..AnimationOptions::default()
        }
    }

    #[test]
    fn legs_share_their_keyframes_and_ping_pong_comes_back() {
        let style = Style::default();
        let keys = vec![line_at(10.5), line_at(20.5), line_at(30.5)];
        let anim = Animation::new(keys.clone(), &style, opts(4, RepeatMode::Loop)).unwrap();
        assert_eq!(anim.frame_count(), 9);
        assert_eq!(anim.keyframe_frames(), vec![0, 4, 8]);
        let lm = LevelMap::new(anim.paper, anim.ink);
        let key = |s: &Scene| {
            let mut c = Canvas::<LumaCanvas>::new(60, 40).unwrap();
            render_frame(&style_scene(s, &style), &mut c.surface, &mut c.cov);
            lm.ink(&c.surface)
        };
        let frame = |a: &Animation, i| {
            let mut c = Canvas::<LumaCanvas>::new(60, 40).unwrap();
            a.draw(i, &mut c);
            lm.ink(&c.surface)
        };
        // The same ink within a pixel, both ways (the other end's strokes,
        // collapsed onto this one's, may widen a line by a fraction).
        let near = |a: &Bitmap, b: &Bitmap| {
            let covered = |a: &Bitmap, b: &Bitmap| {
                (0..40).all(|y| {
                    (0..60).all(|x| {
                        !a.get(x, y)
                            || (y.saturating_sub(1)..=(y + 1).min(39)).any(|v| {
                                (x.saturating_sub(1)..=(x + 1).min(59)).any(|u| b.get(u, v))
                            })
                    })
                })
            };
            a.count_ink() > 0 && covered(a, b) && covered(b, a)
        };
        assert!(
            near(&frame(&anim, 0), &key(&keys[0])),
            "the first frame is A"
        );
        assert!(near(&frame(&anim, 4), &key(&keys[1])), "frame 4 is B");
        assert!(
            near(&frame(&anim, 8), &key(&keys[2])),
            "the last frame is C"
        );
        assert!(
            !near(&frame(&anim, 2), &key(&keys[0])),
            "frame 2 is between"
        );
        let pp = Animation::new(keys.clone(), &style, opts(4, RepeatMode::PingPong)).unwrap();
        assert_eq!(pp.frame_count(), 16);
        assert_eq!(pp.at(8), (1, 1.0));
        assert_eq!(pp.at(9), (1, 0.75));
        assert_eq!(pp.at(15), (0, 0.25));
        assert!(near(&frame(&pp, 12), &key(&keys[1])), "back through B");
    }

    #[test]
    fn every_frame_draws_with_the_pen_of_the_first_keys_portrait() {
        // Pen-and-ink keys with a face 100 px wide, their tone all paper (no
        // hatching): the portrait draws the strokes with a finer pen, and
        // so must the animation's end frames.
        let style = crate::style::builtin("pen-and-ink").unwrap();
        let small = |mut s: Scene| {
            s.tone = Some(crate::render::hatch::Tone {
                map: GrayF::from_fn(1, 1, |_, _| 1.0),
                unit: 60.0,
                face_width: 100.0,
            });
            s.face_width = 100.0;
            s
        };
        let keys = vec![small(line_at(10.5)), small(line_at(20.5))];
        let anim = Animation::new(keys.clone(), &style, opts(4, RepeatMode::Once)).unwrap();
        let pixels = |d: &Drawing| {
            let mut c = Canvas::<LumaCanvas>::new(60, 40).unwrap();
            render_frame(d, &mut c.surface, &mut c.cov);
            c.surface.data().to_vec()
        };
        let frame = |i| {
            let mut c = Canvas::<LumaCanvas>::new(60, 40).unwrap();
            anim.draw(i, &mut c);
            c.surface.data().to_vec()
        };
        let portrait = |k: &Scene| pixels(&crate::render::styling::style_portrait(k, &style));
        assert_eq!(frame(0), portrait(&keys[0]));
        assert_eq!(frame(4), portrait(&keys[1]));
        // The style's own pen draws the key differently.
        assert_ne!(frame(0), pixels(&style_scene(&keys[0], &style)));
    }

    #[test]
    fn gif_frames_are_the_rendered_frames() {
        let style = Style::default();
        let keys = vec![line_at(10.5), line_at(30.5)];
        let anim = Animation::new(keys, &style, opts(5, RepeatMode::Once)).unwrap();
        let bytes = anim.gif(Vec::new(), &mut |_| {}).unwrap();
        let mut d = gif::DecodeOptions::new();
        d.set_color_output(gif::ColorOutput::Indexed);
        let mut d = d.read_info(&bytes[..]).unwrap();
        let mut canvas = vec![0u8; 60 * 40];
        let lm = LevelMap::new(anim.paper, anim.ink);
        let mut i = 0;
        while let Some(f) = d.read_next_frame().unwrap() {
            for (j, &v) in f.buffer.iter().enumerate() {
                let (x, y) = (
                    f.left as usize + j % f.width as usize,
                    f.top as usize + j / f.width as usize,
                );
                if Some(v) != f.transparent {
                    canvas[y * 60 + x] = v;
                }
            }
            let mut c = Canvas::<LumaCanvas>::new(60, 40).unwrap();
            anim.draw(i, &mut c);
            let mut want = Vec::new();
            lm.levels(&c.surface, &mut want);
            assert_eq!(canvas, want, "frame {i}");
            i += 1;
        }
        assert_eq!(i, 6);
    }

    #[test]
    fn bad_requests_are_refused() {
        let style = Style::default();
        let a = line_at(10.5);
        assert!(matches!(
            Animation::new(vec![a.clone()], &style, opts(4, RepeatMode::Loop)),
            Err(AnimationError::TooFewKeys(1))
        ));
        assert!(matches!(
            Animation::new(
                vec![a.clone(), a.clone()],
                &style,
                opts(0, RepeatMode::Loop)
            ),
            Err(AnimationError::BadSteps(0))
        ));
        let mut small = a.clone();
        small.width = 30;
        assert!(matches!(
            Animation::new(vec![a.clone(), small], &style, opts(4, RepeatMode::Loop)),
            Err(AnimationError::SizeMismatch { index: 1, .. })
        ));
        let mut empty = a.clone();
        empty.strokes.clear();
        let e = Animation::new(
            vec![a.clone(), a.clone(), empty],
            &style,
            opts(4, RepeatMode::Loop),
        )
        .err()
        .unwrap();
        assert!(matches!(e, AnimationError::NoInk(2)), "{e}");
        let pixels = AnimationOptions {
            mode: MorphMode::Pixels(Shade::Grey),
            ..opts(4, RepeatMode::Loop)
        };
        let anim = Animation::new(vec![a.clone(), line_at(20.5)], &style, pixels).unwrap();
        assert!(matches!(anim.svg(), Err(AnimationError::NoVector)));
        assert_eq!(anim.correspondences().len(), 1);
    }
}
