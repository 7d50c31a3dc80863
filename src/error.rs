//! The library's error type.

/// Everything that can go wrong in the library, with messages a user can act
/// on. File names are added by the caller, which knows them.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The bytes are not a decodable photo (JPEG, PNG, WebP, BMP, TIFF, GIF),
    /// or exceed the limits.
    #[error("cannot decode the image: {0}")]
    Decode(String),
    /// The image exceeds a decoding limit; it was refused from its header,
    /// before any pixel was decoded.
    #[error("the image is {width}×{height} pixels; {limit}")]
    TooLarge {
        /// Width in pixels, as the header declares it.
        width: u32,
        /// Height in pixels, as the header declares it.
        height: u32,
        /// Which limit it exceeds.
        limit: Limit,
    },
    /// The data ends before the image does.
    #[error("cannot decode the image: the file is truncated ({0})")]
    Truncated(String),
    /// The photo is too small to hold a face.
    #[error("the image is {width}×{height} pixels; at least 32×32 is needed")]
    TooSmall {
        /// Width in pixels.
        width: u32,
        /// Height in pixels.
        height: u32,
    },
    /// A face box given by the user does not fit the photo.
    #[error("the face box {x},{y},{w},{h} is empty or not inside the {width}×{height} photo")]
    FaceOutside {
        /// Left edge.
        x: u32,
        /// Top edge.
        y: u32,
        /// Width.
        w: u32,
        /// Height.
        h: u32,
        /// Photo width.
        width: u32,
        /// Photo height.
        height: u32,
    },
    /// A regions file is malformed or does not fit the photo.
    #[error("bad regions file: {0}")]
    Regions(String),
    /// An SVG input is malformed or cannot be drawn.
    #[error("{0}")]
    Svg(String),
    /// An SVG input exceeds one of its limits (checked before the work it
    /// protects).
    #[error("{message}")]
    SvgLimit {
        /// Which limit.
        limit: SvgLimit,
        /// What the document has and what is accepted.
        message: String,
    },
    /// Encoding an output image failed.
    #[error("cannot encode the image: {0}")]
    Encode(String),
    /// A morph could not be set up.
    #[error(transparent)]
    Morph(#[from] crate::morph::MorphError),
    /// A distance or feature transform could not be computed.
    #[error(transparent)]
    Transform(#[from] crate::raster::dt::DtError),
    /// A GIF could not be written.
    #[error(transparent)]
    Gif(#[from] crate::render::gif::GifError),
    /// An animation could not be made or written.
    #[error(transparent)]
    Animation(#[from] crate::animation::AnimationError),
    /// A style file is invalid (every problem, one per line).
    #[error(transparent)]
    Style(#[from] crate::style::StyleErrors),
}

/// An SVG limit that a document exceeds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SvgLimit {
    /// The file's size in bytes.
    Bytes,
    /// The number of XML nodes, as written or as `<use>` expands them.
    Nodes,
    /// The nesting depth of elements.
    Depth,
}

/// A decoding limit that an image exceeds, with the limit and what the image
/// would need.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Limit {
    /// A side is longer than the largest accepted side (pixels).
    Side {
        /// The largest accepted width or height.
        max: u32,
    },
    /// Width × height is more than the largest accepted pixel count.
    Pixels {
        /// The largest accepted number of pixels.
        max: u64,
    },
    /// Decoding would allocate more than allowed (bytes).
    Alloc {
        /// What decoding would need, in bytes.
        needed: u64,
        /// The largest accepted allocation, in bytes.
        max: u64,
    },
}

impl std::fmt::Display for Limit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        const MIB: f64 = (1u64 << 20) as f64;
        match *self {
            Limit::Side { max } => write!(f, "the longest side accepted is {max} pixels"),
            Limit::Pixels { max } if max >= 100_000 => write!(
                f,
                "the most accepted is {max} pixels ({} megapixels)",
                fmt_mega(max)
            ),
            Limit::Pixels { max } => write!(f, "the most accepted is {max} pixels"),
            Limit::Alloc { needed, max } => write!(
                f,
                "decoding it needs {:.0} MiB and the most allowed is {:.0} MiB",
                (needed as f64 / MIB).ceil(),
                (max as f64 / MIB).floor()
            ),
        }
    }
}

/// `n / 1e6` with at most one decimal, trailing `.0` dropped.
fn fmt_mega(n: u64) -> String {
    let s = format!("{:.1}", n as f64 / 1e6);
    s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
}

#[cfg(test)]
mod conversion_tests {
    use super::*;

    /// Every layer's error comes into `Error` with `?`, keeping its message.
    #[test]
    fn layer_errors_convert_with_their_messages() {
        let cases: Vec<(Error, &str)> = vec![
            (crate::morph::MorphError::NoInkA.into(), "no ink"),
            (crate::render::gif::GifError::NoFrames.into(), "no frame"),
            (
                crate::animation::AnimationError::TooFewKeys(1).into(),
                "at least two portraits",
            ),
        ];
        for (e, words) in cases {
            assert!(e.to_string().contains(words), "{e}");
        }
    }
}
