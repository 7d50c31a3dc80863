//! The library's error type.

/// Everything that can go wrong in the library, with messages a user can act
/// on. File names are added by the caller, which knows them.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The bytes are not a decodable JPEG or PNG, or exceed the limits.
    #[error("cannot decode the image: {0}")]
    Decode(String),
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
    /// Encoding an output image failed.
    #[error("cannot encode the image: {0}")]
    Encode(String),
}
