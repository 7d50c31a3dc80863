//! Streaming animated GIF export of morph frames with a fixed palette.
//!
//! GIF (CompuServe, "Graphics Interchange Format 89a", 1990) stores each
//! frame as indices into a colour table of at most 256 entries. A general
//! encoder must quantize true colour into such a table (the `gif` crate uses
//! NeuQuant); line art needs none: every pixel is a mix of one paper colour
//! and one ink colour, so one global table of 16 levels,
//! `paper + (j/15)(ink − paper)` for `j = 0..=15`, serves every frame, and a
//! coverage `c` maps to index `round(15 c)`. The frames are therefore
//! deterministic, cheap (no per-frame palette search), and identical in
//! colour from frame to frame (no palette flicker).
//!
//! Written by hand over the `gif` crate's LZW encoder because the palette is
//! the point: a quantizer would be slower and would perturb the greys
//! differently in every frame.
//!
//! Frames are encoded and written as they arrive ([`GifSink::push_coverage`],
//! [`GifSink::push_bitmap`], [`GifSink::push_levels`]): memory is two
//! frames' index buffers, never the whole animation. After the first, each
//! frame is only the rectangle that changed since the previous one, drawn
//! over it (disposal "keep"), with its unchanged pixels transparent: in a
//! morph most of the canvas is still from frame to frame, and long runs of
//! one index are what LZW compresses best, so this cuts the encoding work
//! and the file together. [`encode_delta`] is the pure step, for callers
//! that encode frames in parallel and push them in order with
//! [`GifSink::push_encoded`].

use std::io::Write;

use crate::raster::{Bitmap, GrayF};

/// Number of grey levels between paper (index 0) and ink (index 15).
pub const LEVELS: usize = 16;

/// The palette index of "unchanged since the previous frame", after the
/// grey levels.
pub const TRANSPARENT: u8 = LEVELS as u8;

/// Entries of the global colour table: the levels and the transparent
/// index, rounded up to GIF's power of two.
const TABLE: usize = 32;

/// Whether the animation plays once or loops forever. A ping-pong animation
/// is the caller's frame order (push the frames forwards then backwards).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Repeat {
    /// Play once and stop on the last frame (no looping extension written).
    Once,
    /// Loop forever (the NETSCAPE2.0 extension with a loop count of 0).
    Loop,
}

/// Why a GIF could not be written.
#[derive(Debug, thiserror::Error)]
pub enum GifError {
    /// The frame rate is zero, negative, infinite or NaN.
    #[error("the frame rate must be a positive finite number of frames per second, got {0}")]
    BadFps(f32),
    /// A side is zero or larger than GIF's 16-bit limit.
    #[error(
        "a GIF frame must be 1 to 65535 pixels on each side, got {width}×{height}; \
         scale the drawing to fit"
    )]
    BadSize {
        /// Width asked for, pixels.
        width: usize,
        /// Height asked for, pixels.
        height: usize,
    },
    /// A pushed frame differs in size from the animation.
    #[error(
        "frame {index} is {got_width}×{got_height} pixels but the animation is \
         {width}×{height}; every frame must have the animation's size"
    )]
    FrameSize {
        /// Zero-based index of the rejected frame.
        index: usize,
        /// The frame's width, pixels.
        got_width: usize,
        /// The frame's height, pixels.
        got_height: usize,
        /// The animation's width, pixels.
        width: u16,
        /// The animation's height, pixels.
        height: u16,
    },
    /// An earlier write to the output failed, so the file is incomplete.
    #[error(
        "an earlier write of this GIF failed, so no more frames can be added; start a new file"
    )]
    Broken,
    /// `finish` was called before any frame was pushed.
    #[error("the animation has no frame; push at least one frame before finishing")]
    NoFrames,
    /// Writing or encoding failed (usually an I/O error from the writer).
    #[error("could not write the GIF: {0}")]
    Encode(#[from] gif::EncodingError),
}

/// Checks that `width × height` fits a GIF canvas (1..=65535 a side) and
/// converts it. Use it to turn a [`Bitmap`] or [`GrayF`] size into the
/// arguments of [`GifSink::new`].
pub fn gif_size(width: usize, height: usize) -> Result<(u16, u16), GifError> {
    match (u16::try_from(width), u16::try_from(height)) {
        (Ok(w), Ok(h)) if w > 0 && h > 0 => Ok((w, h)),
        _ => Err(GifError::BadSize { width, height }),
    }
}

/// The frame delay in centiseconds (GIF's unit) for `fps` frames per second:
/// `round(100 / fps)`, at least 2 because browsers replace delays of 0 or 1
/// by about 10 (so 60 fps would play at 10 fps), and at most 65535 (GIF's
/// limit, about 11 minutes). The real rate is therefore `100 / delay` fps:
/// 25 fps is exact, 30 fps becomes 33.3, anything above 50 becomes 50.
pub fn delay_centiseconds(fps: f32) -> Result<u16, GifError> {
    if !(fps.is_finite() && fps > 0.0) {
        return Err(GifError::BadFps(fps));
    }
    let d = (100.0f64 / fps as f64).round();
    Ok(d.clamp(2.0, u16::MAX as f64) as u16)
}

/// The 16-entry palette `paper + (j/15)(ink − paper)`, `j = 0..=15`, as
/// `[r, g, b, ...]`, rounded to the nearest 8-bit value. Entry 0 is exactly
/// `paper` and entry 15 exactly `ink`.
pub fn palette(paper: [u8; 3], ink: [u8; 3]) -> [u8; 3 * LEVELS] {
    let mut p = [0u8; 3 * LEVELS];
    for j in 0..LEVELS {
        for ch in 0..3 {
            let (a, b) = (paper[ch] as i32, ink[ch] as i32);
            // a(15 − j) + b j ≥ 0 over 15, rounded to nearest in integers
            // (15 is odd, so there are no halves); exact at both ends.
            let num = a * (15 - j as i32) + b * j as i32;
            p[3 * j + ch] = ((num + 7) / 15).clamp(0, 255) as u8;
        }
    }
    p
}

/// Palette index for ink coverage `c` (0 = paper, 1 = ink): `round(15 c)`,
/// clamped; NaN is paper.
#[inline]
fn level(c: f32) -> u8 {
    if c > 0.0 {
        // `c > 0` excludes NaN.
        (c.min(1.0) * (LEVELS - 1) as f32).round() as u8
    } else {
        0
    }
}

/// The caller's writer, shielded so that a failed write cannot panic.
///
/// `gif::Encoder` writes the trailer when dropped and, unless the `gif`
/// crate's `raii_no_panic` feature is on, unwraps that write: a writer that
/// has failed once (disk full, closed pipe) would panic in `drop`. So the
/// first error is passed on to the encoder and remembered, and every later
/// write is swallowed; [`GifSink`] then refuses further frames.
struct Shield<W: Write> {
    inner: W,
    failed: bool,
}

impl<W: Write> Write for Shield<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if self.failed {
            return Ok(buf.len());
        }
        self.inner.write(buf).inspect_err(|_| self.failed = true)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        if self.failed {
            return Ok(());
        }
        self.inner.flush().inspect_err(|_| self.failed = true)
    }
}

/// An animated GIF being written frame by frame to `W`.
///
/// Wrap a file in a `BufWriter`: the encoder writes many small blocks.
/// Dropping a sink without [`finish`](Self::finish) still writes the
/// trailer (the `gif` encoder does so), but ignores any error doing it.
pub struct GifSink<W: Write> {
    encoder: gif::Encoder<Shield<W>>,
    width: u16,
    height: u16,
    delay: u16,
    frames: usize,
    /// The index buffer, reused from frame to frame.
    buffer: Vec<u8>,
    /// The last frame's indices (empty before the first).
    previous: Vec<u8>,
}

/// The smallest rectangle `[x, y, width, height]` holding every pixel where
/// `current` differs from `previous` (both `w × h`, row-major), or `None`
/// when they are equal. Cost: O(pixels), comparing whole rows first.
pub fn changed_rect(previous: &[u8], current: &[u8], w: usize, h: usize) -> Option<[usize; 4]> {
    let row = |y: usize| current[y * w..(y + 1) * w] != previous[y * w..(y + 1) * w];
    let y0 = (0..h).find(|&y| row(y))?;
    let y1 = (y0..h).rev().find(|&y| row(y)).unwrap_or(y0);
    let (mut x0, mut x1) = (w, 0);
    for y in y0..=y1 {
        let (c, p) = (&current[y * w..(y + 1) * w], &previous[y * w..(y + 1) * w]);
        if let Some(a) = (0..x0.min(w)).find(|&x| c[x] != p[x]) {
            x0 = a;
        }
        if let Some(b) = (x1..w).rev().find(|&x| c[x] != p[x]) {
            x1 = b;
        }
    }
    Some([x0, y0, x1 + 1 - x0, y1 + 1 - y0])
}

/// The pixels of `current` in `rect` (from [`changed_rect`]), row-major,
/// with those equal to `previous` replaced by `transparent` and the rest
/// clamped to `top`.
pub fn delta_pixels(
    previous: &[u8],
    current: &[u8],
    w: usize,
    rect: [usize; 4],
    transparent: u8,
    top: u8,
) -> Vec<u8> {
    let [x0, y0, rw, rh] = rect;
    let mut px = Vec::with_capacity(rw * rh);
    for y in y0..y0 + rh {
        let span = y * w + x0..y * w + x0 + rw;
        let (c, p) = (&current[span.clone()], &previous[span]);
        px.extend(
            c.iter()
                .zip(p)
                .map(|(&c, &p)| if c == p { transparent } else { c.min(top) }),
        );
    }
    px
}

/// One frame LZW-encoded by [`encode_delta`], ready for
/// [`GifSink::push_encoded`].
pub struct EncodedFrame(gif::Frame<'static>);

/// The frame that turns `previous` (the last frame's level indices, or
/// `None` for the first frame) into `current` (level indices
/// `0..LEVELS`, row-major, `width × height`): the bounding rectangle of
/// the pixels that changed, unchanged pixels in it [`TRANSPARENT`]; a
/// single transparent pixel when nothing changed (a GIF frame carries the
/// time). Pure, so frames can be encoded in parallel; levels above the
/// last are clamped. Errors: [`GifError::BadSize`] if a buffer is not
/// `width × height`. Cost: O(pixels) to compare, plus LZW over the
/// rectangle.
pub fn encode_delta(
    previous: Option<&[u8]>,
    current: &[u8],
    width: u16,
    height: u16,
) -> Result<EncodedFrame, GifError> {
    let (w, h) = (width as usize, height as usize);
    let bad = || GifError::BadSize {
        width: current.len(),
        height: 1,
    };
    if current.len() != w * h || previous.is_some_and(|p| p.len() != w * h) || w * h == 0 {
        return Err(bad());
    }
    let top = (LEVELS - 1) as u8;
    let mut frame = match previous {
        None => gif::Frame::from_indexed_pixels(
            width,
            height,
            current.iter().map(|&v| v.min(top)).collect::<Vec<u8>>(),
            None,
        ),
        Some(prev) => match changed_rect(prev, current, w, h) {
            None => gif::Frame::from_indexed_pixels(1, 1, vec![TRANSPARENT], Some(TRANSPARENT)),
            Some(r) => {
                let px = delta_pixels(prev, current, w, r, TRANSPARENT, top);
                let mut f = gif::Frame::from_indexed_pixels(
                    r[2] as u16,
                    r[3] as u16,
                    px,
                    Some(TRANSPARENT),
                );
                f.left = r[0] as u16;
                f.top = r[1] as u16;
                f
            }
        },
    };
    frame.dispose = gif::DisposalMethod::Keep;
    // Our own LZW for our 5-bit alphabet (see `lzw`), with a dictionary
    // kept per thread.
    thread_local! {
        static TABLE: std::cell::RefCell<Vec<u16>> = const { std::cell::RefCell::new(Vec::new()) };
    }
    let mut data = Vec::with_capacity(frame.buffer.len() / 4);
    TABLE.with(|t| super::lzw::compress(&frame.buffer, 5, &mut t.borrow_mut(), &mut data));
    frame.buffer = std::borrow::Cow::Owned(data);
    Ok(EncodedFrame(frame))
}

impl<W: Write> GifSink<W> {
    /// Starts an animation of `width × height` pixels on `out` and writes its
    /// header and the 16-level palette from `paper` to `ink` (sRGB bytes).
    /// `fps` must be positive and finite; each frame shows for
    /// [`delay_centiseconds`]`(fps)` hundredths of a second (at least 2).
    ///
    /// Errors: [`GifError::BadFps`], [`GifError::BadSize`] for a zero side,
    /// [`GifError::Encode`] if writing the header fails. Nothing is written
    /// when the arguments are invalid.
    pub fn new(
        out: W,
        width: u16,
        height: u16,
        paper: [u8; 3],
        ink: [u8; 3],
        fps: f32,
        repeat: Repeat,
    ) -> Result<Self, GifError> {
        let delay = delay_centiseconds(fps)?;
        gif_size(width as usize, height as usize)?;
        let out = Shield {
            inner: out,
            failed: false,
        };
        let mut table = [0u8; 3 * TABLE];
        table[..3 * LEVELS].copy_from_slice(&palette(paper, ink));
        let mut encoder = gif::Encoder::new(out, width, height, &table)?;
        if repeat == Repeat::Loop {
            encoder.set_repeat(gif::Repeat::Infinite)?;
        }
        Ok(GifSink {
            encoder,
            width,
            height,
            delay,
            frames: 0,
            buffer: Vec::with_capacity(width as usize * height as usize),
            previous: Vec::new(),
        })
    }

    /// Number of frames written so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// The delay of every frame, centiseconds.
    pub fn delay(&self) -> u16 {
        self.delay
    }

    /// Encodes and writes one frame of ink coverage (0 = paper, 1 = ink;
    /// values outside are clamped, NaN is paper) as palette indices
    /// `round(15 c)`. Errors: [`GifError::FrameSize`] if the size differs
    /// from the animation's (nothing is written), [`GifError::Encode`] on a
    /// write failure. Cost: O(pixels) plus LZW; no allocation after the
    /// first frame beyond the encoder's own.
    pub fn push_coverage(&mut self, coverage: &GrayF) -> Result<(), GifError> {
        self.check(coverage.width(), coverage.height())?;
        let mut buf = std::mem::take(&mut self.buffer);
        buf.clear();
        buf.extend(coverage.as_slice().iter().map(|&c| level(c)));
        self.write(buf)
    }

    /// Encodes and writes one bi-level frame: ink pixels in the ink colour,
    /// the rest paper. Errors as [`push_coverage`](Self::push_coverage).
    pub fn push_bitmap(&mut self, ink: &Bitmap) -> Result<(), GifError> {
        self.check(ink.width(), ink.height())?;
        let mut buf = std::mem::take(&mut self.buffer);
        buf.clear();
        let full = (LEVELS - 1) as u8;
        buf.extend(ink.as_slice().iter().map(|&b| if b { full } else { 0 }));
        self.write(buf)
    }

    /// Writes the GIF trailer and returns the writer (flushed).
    /// Errors: [`GifError::NoFrames`] if no frame was pushed (a GIF without
    /// an image is not displayable), [`GifError::Broken`] if an earlier write
    /// failed, [`GifError::Encode`] on a write failure now.
    pub fn finish(self) -> Result<W, GifError> {
        if self.encoder.get_ref().failed {
            return Err(GifError::Broken);
        }
        if self.frames == 0 {
            return Err(GifError::NoFrames);
        }
        let mut out = self.encoder.into_inner()?;
        out.flush().map_err(gif::EncodingError::from)?;
        if out.failed {
            // Cannot happen (a failure above returned early), but a
            // swallowed write must never pass for success.
            return Err(GifError::Broken);
        }
        Ok(out.inner)
    }

    fn check(&self, w: usize, h: usize) -> Result<(), GifError> {
        if self.encoder.get_ref().failed {
            return Err(GifError::Broken);
        }
        if (w, h) != (self.width as usize, self.height as usize) {
            return Err(GifError::FrameSize {
                index: self.frames,
                got_width: w,
                got_height: h,
                width: self.width,
                height: self.height,
            });
        }
        Ok(())
    }

    /// Writes `indices` (exactly width × height, checked by the callers) as
    /// the next frame, as the change from the previous one, and keeps both
    /// buffers for the next.
    fn write(&mut self, indices: Vec<u8>) -> Result<(), GifError> {
        let prev = (!self.previous.is_empty()).then_some(self.previous.as_slice());
        let frame = encode_delta(prev, &indices, self.width, self.height)?;
        self.buffer = std::mem::replace(&mut self.previous, indices);
        self.push_encoded(frame)
    }

    /// Writes a frame made by [`encode_delta`] from the previous frame
    /// pushed (or from nothing, for the first), with the animation's delay.
    /// Frames must be pushed in the order they were encoded against each
    /// other. Errors: [`GifError::Broken`] after a failed write,
    /// [`GifError::Encode`] on a write failure now.
    pub fn push_encoded(&mut self, frame: EncodedFrame) -> Result<(), GifError> {
        if self.encoder.get_ref().failed {
            return Err(GifError::Broken);
        }
        let mut frame = frame.0;
        frame.delay = self.delay;
        self.encoder.write_lzw_pre_encoded_frame(&frame)?;
        self.frames += 1;
        Ok(())
    }

    /// Encodes and writes one frame of level indices (`0..LEVELS`, row
    /// major; higher values are clamped to ink). Errors as
    /// [`push_coverage`](Self::push_coverage).
    pub fn push_levels(&mut self, levels: &[u8]) -> Result<(), GifError> {
        if levels.len() != self.width as usize * self.height as usize {
            return self.check(levels.len(), 1);
        }
        self.check(self.width as usize, self.height as usize)?;
        let mut buf = std::mem::take(&mut self.buffer);
        buf.clear();
        buf.extend_from_slice(levels);
        self.write(buf)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PAPER: [u8; 3] = [250, 245, 230];
    const INK: [u8; 3] = [20, 30, 60];

    /// The frames as shown: each frame's rectangle drawn over the last,
    /// its transparent pixels left as they were; full-canvas indices.
    fn decode(bytes: &[u8]) -> (gif::Repeat, Vec<gif::Frame<'static>>, Vec<u8>) {
        let mut opts = gif::DecodeOptions::new();
        opts.set_color_output(gif::ColorOutput::Indexed);
        let mut d = opts.read_info(bytes).unwrap();
        let pal = d.global_palette().unwrap().to_vec();
        let (w, h) = (d.width() as usize, d.height() as usize);
        let mut canvas = vec![0u8; w * h];
        let mut frames = Vec::new();
        while let Some(f) = d.read_next_frame().unwrap() {
            assert_eq!(f.dispose, gif::DisposalMethod::Keep);
            for (i, &v) in f.buffer.iter().enumerate() {
                let (x, y) = (
                    f.left as usize + i % f.width as usize,
                    f.top as usize + i / f.width as usize,
                );
                if Some(v) != f.transparent {
                    canvas[y * w + x] = v;
                }
            }
            let mut full = f.clone();
            full.width = w as u16;
            full.height = h as u16;
            full.buffer = canvas.clone().into();
            frames.push(full);
        }
        (d.repeat(), frames, pal)
    }

    fn coverage_frame(shift: usize) -> GrayF {
        GrayF::from_fn(7, 5, |x, y| match (x + shift) % 4 {
            0 => 0.0,
            1 => 1.0,
            2 => 0.5,
            _ => {
                if y == 0 {
                    f32::NAN
                } else {
                    2.0
                }
            }
        })
    }

    #[test]
    fn three_frames_loop_round_trip() {
        let mut sink = GifSink::new(Vec::new(), 7, 5, PAPER, INK, 10.0, Repeat::Loop).unwrap();
        assert_eq!(sink.delay(), 10);
        for s in 0..3 {
            sink.push_coverage(&coverage_frame(s)).unwrap();
        }
        assert_eq!(sink.frames(), 3);
        let bytes = sink.finish().unwrap();
        let (repeat, frames, pal) = decode(&bytes);
        assert_eq!(repeat, gif::Repeat::Infinite);
        assert_eq!(frames.len(), 3);
        assert_eq!(&pal[..3], &PAPER);
        assert_eq!(&pal[45..48], &INK);
        for (s, f) in frames.iter().enumerate() {
            assert_eq!((f.width, f.height, f.delay), (7, 5, 10));
            let want: Vec<u8> = coverage_frame(s)
                .as_slice()
                .iter()
                .map(|&c| level(c))
                .collect();
            assert_eq!(&f.buffer[..], &want[..]);
            for (i, &ix) in f.buffer.iter().enumerate() {
                let (x, y) = (i % 7, i / 7);
                let rgb = &pal[3 * ix as usize..3 * ix as usize + 3];
                match (x + s) % 4 {
                    0 => assert_eq!(rgb, PAPER),
                    1 => assert_eq!(rgb, INK),
                    2 => assert_eq!(ix, 8), // round(7.5) = 8: a mid grey
                    _ if y == 0 => assert_eq!(rgb, PAPER), // NaN is paper
                    _ => assert_eq!(rgb, INK), // clamped
                }
            }
        }
    }

    #[test]
    fn bitmap_frames_play_once_in_rgba() {
        let mut sink = GifSink::new(Vec::new(), 4, 3, PAPER, INK, 60.0, Repeat::Once).unwrap();
        assert_eq!(sink.delay(), 2); // round(1.67) = 2, also the floor
        let frames: Vec<Bitmap> = (0..3)
            .map(|s| Bitmap::from_fn(4, 3, |x, _| x == s))
            .collect();
        for f in &frames {
            sink.push_bitmap(f).unwrap();
        }
        let bytes = sink.finish().unwrap();
        let (repeat, shown, pal) = decode(&bytes);
        let mut n = 0;
        for f in &shown {
            assert_eq!(f.delay, 2);
            for (i, &ix) in f.buffer.iter().enumerate() {
                let want = if frames[n].get(i % 4, i / 4) {
                    INK
                } else {
                    PAPER
                };
                assert_eq!(&pal[3 * ix as usize..3 * ix as usize + 3], want);
            }
            n += 1;
        }
        assert_eq!(n, 3);
        // No looping extension: plays once.
        assert_eq!(repeat, gif::Repeat::Finite(0));
    }

    #[test]
    fn later_frames_are_the_changed_rectangle() {
        let (w, h) = (20u16, 10u16);
        let a = vec![0u8; 200];
        let mut b = a.clone();
        b[3 * 20 + 5] = 15;
        b[6 * 20 + 9] = 7;
        let f = encode_delta(Some(&a), &b, w, h).unwrap().0;
        assert_eq!((f.left, f.top, f.width, f.height), (5, 3, 5, 4));
        assert_eq!(f.transparent, Some(TRANSPARENT));
        let same = encode_delta(Some(&b), &b, w, h).unwrap().0;
        assert_eq!((same.width, same.height), (1, 1), "nothing changed");
        assert!(encode_delta(Some(&a[..10]), &b, w, h).is_err());
        // Played back, the frames are what was pushed.
        let mut sink = GifSink::new(Vec::new(), w, h, PAPER, INK, 10.0, Repeat::Loop).unwrap();
        for f in [&a, &b, &b, &a] {
            sink.push_levels(f).unwrap();
        }
        let (_, shown, _) = decode(&sink.finish().unwrap());
        let got: Vec<Vec<u8>> = shown.iter().map(|f| f.buffer.to_vec()).collect();
        assert_eq!(got, vec![a.clone(), b.clone(), b.clone(), a.clone()]);
    }

    #[test]
    fn delays() {
        assert_eq!(delay_centiseconds(25.0).unwrap(), 4);
        assert_eq!(delay_centiseconds(30.0).unwrap(), 3);
        assert_eq!(delay_centiseconds(1000.0).unwrap(), 2);
        assert_eq!(delay_centiseconds(0.5).unwrap(), 200);
        assert_eq!(delay_centiseconds(1e-9).unwrap(), u16::MAX);
        for bad in [0.0, -1.0, f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            assert!(matches!(delay_centiseconds(bad), Err(GifError::BadFps(_))));
            assert!(matches!(
                GifSink::new(Vec::new(), 2, 2, PAPER, INK, bad, Repeat::Loop),
                Err(GifError::BadFps(_))
            ));
        }
    }

    #[test]
    fn sizes() {
        assert_eq!(gif_size(65535, 1).unwrap(), (65535, 1));
        assert!(matches!(
            gif_size(65536, 1),
            Err(GifError::BadSize { width: 65536, .. })
        ));
        assert!(matches!(gif_size(3, 0), Err(GifError::BadSize { .. })));
        assert!(matches!(
            GifSink::new(Vec::new(), 0, 4, PAPER, INK, 10.0, Repeat::Loop),
            Err(GifError::BadSize { .. })
        ));
        let mut sink = GifSink::new(Vec::new(), 4, 3, PAPER, INK, 10.0, Repeat::Loop).unwrap();
        let e = sink.push_bitmap(&Bitmap::new(3, 4)).unwrap_err();
        assert!(matches!(
            e,
            GifError::FrameSize {
                index: 0,
                got_width: 3,
                got_height: 4,
                ..
            }
        ));
        assert!(e.to_string().contains("3×4") && e.to_string().contains("4×3"));
        assert!(matches!(
            sink.push_coverage(&GrayF::new(70_000, 1)),
            Err(GifError::FrameSize { .. })
        ));
        assert_eq!(sink.frames(), 0);
        assert!(matches!(sink.finish(), Err(GifError::NoFrames)));
    }

    #[test]
    fn palette_ends_are_exact_and_monotone() {
        for (paper, ink) in [
            (PAPER, INK),
            ([255; 3], [0; 3]),
            ([0; 3], [255; 3]),
            ([7; 3], [7; 3]),
        ] {
            let p = palette(paper, ink);
            assert_eq!(&p[..3], &paper);
            assert_eq!(&p[45..], &ink);
            for ch in 0..3 {
                let col: Vec<i32> = (0..LEVELS).map(|j| p[3 * j + ch] as i32).collect();
                let sign = (ink[ch] as i32 - paper[ch] as i32).signum();
                assert!(col.windows(2).all(|w| (w[1] - w[0]).signum() * sign >= 0));
            }
        }
        assert_eq!(palette([255; 3], [0; 3])[3 * 8], 119); // 255·7/15 = 119
    }

    #[test]
    fn write_errors_are_reported() {
        struct Broken;
        impl Write for Broken {
            fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
                Err(std::io::Error::other("disk full"))
            }
            fn flush(&mut self) -> std::io::Result<()> {
                Ok(())
            }
        }
        let e = GifSink::new(Broken, 2, 2, PAPER, INK, 10.0, Repeat::Loop)
            .err()
            .unwrap();
        assert!(matches!(e, GifError::Encode(_)));
        assert!(e.to_string().contains("disk full"), "{e}");

        // A writer that fails after the header: the failing frame reports
        // the I/O error, later frames and `finish` report `Broken`, and
        // dropping the sink does not panic.
        struct FailsAfter(usize);
        impl Write for FailsAfter {
            fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
                if self.0 < buf.len() {
                    return Err(std::io::Error::other("pipe closed"));
                }
                self.0 -= buf.len();
                Ok(buf.len())
            }
            fn flush(&mut self) -> std::io::Result<()> {
                Ok(())
            }
        }
        let frame = Bitmap::from_fn(40, 40, |x, y| (x * y) % 3 == 0);
        let mut sink =
            GifSink::new(FailsAfter(200), 40, 40, PAPER, INK, 10.0, Repeat::Loop).unwrap();
        let mut results = Vec::new();
        for _ in 0..4 {
            results.push(sink.push_bitmap(&frame));
        }
        assert!(results
            .iter()
            .any(|r| matches!(r, Err(GifError::Encode(_)))));
        assert!(matches!(results.last(), Some(Err(GifError::Broken))));
        assert!(matches!(sink.push_bitmap(&frame), Err(GifError::Broken)));
        assert!(matches!(sink.finish(), Err(GifError::Broken)));
        let mut dropped =
            GifSink::new(FailsAfter(200), 40, 40, PAPER, INK, 10.0, Repeat::Loop).unwrap();
        let _ = dropped.push_bitmap(&frame);
        drop(dropped);
    }
}
