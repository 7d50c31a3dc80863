//! From pixels to lines: skeleton tracking into the feature-line record.

pub mod flrec;
pub mod track;

pub use flrec::{Dot, FeatureLine, FlRec, LevelOfDetail, RecordWindow};
