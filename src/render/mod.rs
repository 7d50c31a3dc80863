//! Pictures: the portrait raster, the regions overlay and the edge-operator
//! contact sheet. Each returns an image in memory; writing files is the
//! caller's business.

pub mod font;
pub mod overlay;
pub mod raster;
pub mod sheet;

pub use overlay::regions_overlay;
pub use raster::{render_portrait, View};
pub use sheet::edge_sheet;
