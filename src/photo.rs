//! Decoding photographs (JPEG, PNG) into RGB, honouring EXIF orientation.
//!
//! This is the one place that touches encoded image bytes; everything after
//! it works on decoded buffers.

use std::io::Cursor;

use image::{ImageDecoder, ImageReader, Limits, RgbImage};

use crate::Error;

/// Limits applied before any pixel is decoded, so a decompression bomb (a
/// small file declaring a huge image) is refused instead of exhausting memory.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DecodeLimits {
    /// Largest accepted width or height, in pixels.
    pub max_side: u32,
    /// Largest allocation the decoder may make, in bytes.
    pub max_alloc: u64,
}

impl Default for DecodeLimits {
    fn default() -> Self {
        DecodeLimits {
            max_side: 16_384,
            max_alloc: 1 << 30,
        }
    }
}

/// The smallest photo side the portrait generator accepts, in pixels: below
/// it there is no face to find and the five windows would be a few pixels.
pub const MIN_SIDE: u32 = 32;

/// Decodes a JPEG or PNG from memory into 8-bit RGB, rotated or flipped as
/// its EXIF orientation says. Cost: one decode plus one copy when rotated.
///
/// Fails on unknown formats, corrupt or truncated data, images over
/// `limits`, and images under [`MIN_SIDE`] on either side.
pub fn decode(bytes: &[u8], limits: DecodeLimits) -> Result<RgbImage, Error> {
    let reader = ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| Error::Decode(e.to_string()))?;
    if reader.format().is_none() {
        return Err(Error::Decode(
            "not a JPEG or PNG image (unrecognised file signature)".into(),
        ));
    }
    let mut reader = reader;
    let mut lim = Limits::default();
    lim.max_image_width = Some(limits.max_side);
    lim.max_image_height = Some(limits.max_side);
    lim.max_alloc = Some(limits.max_alloc);
    reader.limits(lim);
    let mut decoder = reader
        .into_decoder()
        .map_err(|e| Error::Decode(e.to_string()))?;
    // A broken EXIF block should not make an otherwise good photo unreadable.
    let orientation = decoder
        .orientation()
        .unwrap_or(image::metadata::Orientation::NoTransforms);
    let mut img =
        image::DynamicImage::from_decoder(decoder).map_err(|e| Error::Decode(e.to_string()))?;
    img.apply_orientation(orientation);
    let rgb = img.into_rgb8();
    if rgb.width() < MIN_SIDE || rgb.height() < MIN_SIDE {
        return Err(Error::TooSmall {
            width: rgb.width(),
            height: rgb.height(),
        });
    }
    Ok(rgb)
}
