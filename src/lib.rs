//! linemorph: line-drawing portraits from face photographs that keep the fine
//! expressive lines of a face, and control-point-free morphs between two
//! portraits by the Euclidean feature transform.
//!
//! The pipeline is a chain of pure functions over plain data; the module
//! list follows the data flow: [`photo`] (decoding), [`art`] (SVG line art
//! as input), [`raster`] (pixel
//! algorithms), [`face`] (where the five windows are), [`lines`] (skeletons
//! into lines), [`portrait`] (the generator), [`render`] (pictures).

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod animation;
pub mod art;
mod error;
pub mod face;
pub mod lines;
pub mod morph;
pub mod photo;
pub mod portrait;
pub mod raster;
pub mod render;
pub mod scene;
pub mod stroke_morph;
pub mod style;

pub use animation::{Animation, AnimationError, AnimationOptions, MorphMode, Shade};
pub use error::{Error, Limit, SvgLimit};
pub use portrait::Portrait;
