//! From pixels to lines: skeleton tracking into the feature-line record.

pub mod bezier;
pub mod coherent;
pub mod contrast;
pub mod fit;
pub mod flrec;
pub mod join;
pub mod lips;
pub mod outline;
pub mod teeth;
pub mod track;
pub mod zones;

pub use flrec::{Dot, FeatureLine, FlRec, LevelOfDetail, RecordWindow};
