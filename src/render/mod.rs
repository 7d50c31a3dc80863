//! Pictures. The vector path: a [`crate::scene::Scene`] is styled into a
//! [`drawing::Drawing`] ([`styling`]), which is written as SVG ([`svg`]),
//! rendered with tiny-skia ([`paint`]; animation frames by exact-area
//! accumulation, [`coverage`]) or written as a print PDF ([`pdf`]).
//! Also the analysis pictures: the portrait raster of the two-tone bitmap
//! and tracked lines ([`raster`]), the regions overlay and the edge-operator
//! contact sheet. Each returns its result in memory; writing files is the
//! caller's business.

pub mod coverage;
pub mod drawing;
pub mod font;
pub mod gif;
pub mod hatch;
pub mod html;
pub mod lottie;
pub mod lzw;
pub mod overlay;
pub mod paint;
pub mod pdf;
pub mod plotter;
pub mod raster;
pub mod sheet;
pub mod smil;
pub mod styling;
pub mod svg;

pub use overlay::regions_overlay;
pub use raster::{render_two_tone, View};
pub use sheet::edge_sheet;
