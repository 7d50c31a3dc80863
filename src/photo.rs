//! Decoding photographs (JPEG, PNG) into RGB, honouring EXIF orientation.
//!
//! This is the one place that touches encoded image bytes; everything after
//! it works on decoded buffers.

use std::io::Cursor;

use image::{
    DynamicImage, GrayImage, ImageDecoder, ImageError, ImageFormat, ImageReader, Limits, RgbImage,
};

pub use crate::error::Limit;
use crate::Error;

/// Limits applied before any pixel is decoded, so a decompression bomb (a
/// small file declaring a huge image) is refused from its header instead of
/// exhausting memory.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DecodeLimits {
    /// Largest accepted width or height, in pixels.
    pub max_side: u32,
    /// Largest accepted width × height, in pixels.
    pub max_pixels: u64,
    /// Largest allocation the decoder may make, in bytes (also the largest
    /// file the command line reads).
    pub max_alloc: u64,
}

impl DecodeLimits {
    /// The defaults: 16384 pixels a side, 100 megapixels, 1 GiB.
    pub const DEFAULT: DecodeLimits = DecodeLimits {
        max_side: 16_384,
        max_pixels: 100_000_000,
        max_alloc: 1 << 30,
    };

    /// Checks a declared size against the limits: the side, then the pixel
    /// count, then the decoder's buffer (`bytes_per_pixel` as decoded, plus
    /// the 3 bytes of the RGB copy when the decoded format is not RGB8).
    pub fn check(
        &self,
        width: u32,
        height: u32,
        bytes_per_pixel: u64,
        needs_rgb_copy: bool,
    ) -> Result<(), Error> {
        let too_large = |limit| Error::TooLarge {
            width,
            height,
            limit,
        };
        if width.max(height) > self.max_side {
            return Err(too_large(Limit::Side { max: self.max_side }));
        }
        let pixels = width as u64 * height as u64;
        if pixels > self.max_pixels {
            return Err(too_large(Limit::Pixels {
                max: self.max_pixels,
            }));
        }
        let per_pixel = bytes_per_pixel + if needs_rgb_copy { 3 } else { 0 };
        let needed = pixels.saturating_mul(per_pixel);
        if needed > self.max_alloc {
            return Err(too_large(Limit::Alloc {
                needed,
                max: self.max_alloc,
            }));
        }
        Ok(())
    }
}

impl Default for DecodeLimits {
    fn default() -> Self {
        DecodeLimits::DEFAULT
    }
}

/// The smallest photo side the portrait generator accepts, in pixels: below
/// it there is no face to find and the five windows would be a few pixels.
pub const MIN_SIDE: u32 = 32;

/// Decodes a JPEG, PNG, WebP, BMP, TIFF or GIF (its first frame) from memory
/// into 8-bit RGB, rotated or flipped as its EXIF orientation says.
/// Cost: one decode plus one copy when rotated.
///
/// The size the header declares is checked against `limits` before any
/// pixel buffer is allocated ([`Error::TooLarge`]).
///
/// Fails on empty data, unknown formats, corrupt or truncated data (a JPEG
/// without its end-of-image marker is truncated, even where a lenient
/// decoder would fill in the rest), images over `limits`, and images under
/// [`MIN_SIDE`] on either side.
pub fn decode(bytes: &[u8], limits: DecodeLimits) -> Result<RgbImage, Error> {
    if bytes.is_empty() {
        return Err(Error::Decode("the file is empty".into()));
    }
    let reader = ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| Error::Decode(e.to_string()))?;
    let format = match reader.format() {
        Some(
            f @ (ImageFormat::Png
            | ImageFormat::Jpeg
            | ImageFormat::WebP
            | ImageFormat::Bmp
            | ImageFormat::Tiff
            | ImageFormat::Gif),
        ) => f,
        _ => {
            return Err(Error::Decode(
                "not a JPEG, PNG, WebP, BMP, TIFF or GIF image (unrecognised file signature)"
                    .into(),
            ))
        }
    };
    if let Some((width, height)) = png_header_size(bytes).filter(|&(w, h)| w == 0 || h == 0) {
        // The decoder only says "invalid dimensions"; say which.
        return Err(Error::TooSmall { width, height });
    }
    if format == ImageFormat::Jpeg && !jpeg_is_complete(bytes) {
        return Err(Error::Truncated(
            "the JPEG data ends before its end-of-image marker".into(),
        ));
    }
    let mut reader = reader;
    // Only the allocation limit goes to the decoder: the sizes are checked
    // here, from the header, so that the message can say what they are.
    let mut lim = Limits::default();
    lim.max_alloc = Some(limits.max_alloc);
    reader.limits(lim);
    let mut decoder = reader.into_decoder().map_err(image_error)?;
    let (w, h) = decoder.dimensions();
    let color = decoder.color_type();
    limits.check(
        w,
        h,
        color.bytes_per_pixel() as u64,
        color != image::ColorType::Rgb8,
    )?;
    // A broken EXIF block should not make an otherwise good photo unreadable.
    let orientation = decoder
        .orientation()
        .unwrap_or(image::metadata::Orientation::NoTransforms);
    let mut img = DynamicImage::from_decoder(decoder).map_err(image_error)?;
    img.apply_orientation(orientation);
    let rgb = match img {
        DynamicImage::ImageLuma8(grey) => grey_to_rgb(&grey),
        other => other.into_rgb8(),
    };
    if rgb.width() < MIN_SIDE || rgb.height() < MIN_SIDE {
        return Err(Error::TooSmall {
            width: rgb.width(),
            height: rgb.height(),
        });
    }
    Ok(rgb)
}

/// A grey image as RGB, each level three times: what the image crate's
/// `into_rgb8` makes of it, without its general colour conversion, which
/// goes through floats and costs six times as long (line images and many
/// scans are grey). Cost: one pass.
fn grey_to_rgb(grey: &GrayImage) -> RgbImage {
    let (w, h) = grey.dimensions();
    let mut raw = Vec::with_capacity(grey.as_raw().len() * 3);
    for &v in grey.as_raw() {
        raw.extend_from_slice(&[v, v, v]);
    }
    RgbImage::from_raw(w, h, raw).expect("three bytes a pixel")
}

/// The image crate's error as ours: running out of data is a truncated
/// file; the rest keep the decoder's words.
fn image_error(e: ImageError) -> Error {
    match e {
        ImageError::IoError(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
            Error::Truncated("the image data ends early".into())
        }
        ImageError::Limits(l) => Error::Decode(format!(
            "{l} (the decoder needs more memory than the allocation limit allows)"
        )),
        e => Error::Decode(e.to_string()),
    }
}

/// The width and height a PNG's IHDR chunk declares, if the data starts
/// with one.
fn png_header_size(bytes: &[u8]) -> Option<(u32, u32)> {
    if bytes.len() < 24 || &bytes[..8] != b"\x89PNG\r\n\x1a\n" || &bytes[12..16] != b"IHDR" {
        return None;
    }
    let be = |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    Some((be(16), be(20)))
}

/// Whether a JPEG's data reaches its end-of-image marker: the segments
/// before the first scan are skipped by their lengths (so an EXIF thumbnail's
/// own marker is not mistaken for it), then `FF D9` is looked for in the
/// rest, where the entropy-coded data cannot contain it (a data `FF` is
/// always followed by `00` or a restart marker).
fn jpeg_is_complete(bytes: &[u8]) -> bool {
    if bytes.len() < 4 || bytes[0] != 0xFF || bytes[1] != 0xD8 {
        return true; // not ours to judge: the decoder reports it.
    }
    let mut i = 2;
    loop {
        // Skip anything up to a marker, then its fill bytes.
        while i < bytes.len() && bytes[i] != 0xFF {
            i += 1;
        }
        while i < bytes.len() && bytes[i] == 0xFF {
            i += 1;
        }
        let Some(&marker) = bytes.get(i) else {
            return false;
        };
        i += 1;
        match marker {
            0xD9 => return true,
            0x01 | 0xD0..=0xD7 => continue,
            _ => {
                let Some(len) = bytes.get(i..i + 2) else {
                    return false;
                };
                let len = u16::from_be_bytes([len[0], len[1]]) as usize;
                if len < 2 {
                    return true; // malformed: the decoder reports it.
                }
                i += len;
                if i > bytes.len() {
                    return false;
                }
                if marker == 0xDA {
                    return bytes[i..].windows(2).any(|w| w == [0xFF, 0xD9]);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_name_the_size_and_the_limit() {
        let l = DecodeLimits::default();
        let e = l.check(100_000, 100_000, 3, false).unwrap_err().to_string();
        assert!(e.contains("100000×100000") && e.contains("16384"), "{e}");
        let e = l.check(12_000, 12_000, 3, false).unwrap_err().to_string();
        assert!(e.contains("100 megapixels"), "{e}");
        let e = l.check(10_000, 10_000, 8, true).unwrap_err().to_string();
        assert!(e.contains("MiB"), "{e}");
        assert!(l.check(4000, 3000, 3, false).is_ok());
    }

    #[test]
    fn grey_is_expanded_as_the_image_crate_expands_it() {
        let grey = GrayImage::from_fn(37, 41, |x, y| image::Luma([(x * 7 + y * 31) as u8]));
        let theirs = DynamicImage::ImageLuma8(grey.clone()).into_rgb8();
        assert_eq!(grey_to_rgb(&grey), theirs);
        // And a grey PNG decodes to it.
        let mut png = Vec::new();
        grey.write_to(&mut Cursor::new(&mut png), ImageFormat::Png)
            .unwrap();
        assert_eq!(decode(&png, DecodeLimits::default()).unwrap(), theirs);
    }

    #[test]
    fn a_jpeg_without_its_end_marker_is_truncated() {
        let mut jpg = Vec::new();
        image::RgbImage::from_pixel(40, 40, image::Rgb([90, 120, 200]))
            .write_to(&mut Cursor::new(&mut jpg), ImageFormat::Jpeg)
            .unwrap();
        assert!(decode(&jpg, DecodeLimits::default()).is_ok());
        for cut in [jpg.len() - 2, jpg.len() / 2, 30, 3] {
            assert!(
                matches!(
                    decode(&jpg[..cut], DecodeLimits::default()),
                    Err(Error::Truncated(_)) | Err(Error::Decode(_))
                ),
                "cut at {cut}"
            );
        }
        assert!(matches!(
            decode(&[], DecodeLimits::default()),
            Err(Error::Decode(_))
        ));
    }
}
