//! Pixel algorithms: luma, Otsu, edges, thinning, distance transforms.

pub mod bitmap;
pub mod blobs;
pub mod boundary;
pub mod dt;
pub mod edges;
pub mod flow;
pub mod gray;
pub mod luma;
pub mod otsu;
pub mod resize;
pub mod thin;

pub use bitmap::Bitmap;
pub use gray::GrayF;
