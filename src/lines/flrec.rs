//! The feature-line record (FLRec): the tracked detail lines and dots of a
//! portrait, in photo pixel coordinates, with the window each came from.

use serde::{Deserialize, Serialize};

use crate::face::{Rect, Window, WindowName};

/// One tracked detail line.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FeatureLine {
    /// The window it was found in.
    pub window: WindowName,
    /// Length along the points, in photo pixels (for a closed line,
    /// including the closing segment).
    pub length: f32,
    /// Whether the line is a closed loop (its last point is adjacent to its
    /// first, which is not repeated).
    #[serde(default)]
    pub closed: bool,
    /// The points `[x, y]` in photo pixels; consecutive points are adjacent
    /// skeleton pixels of the enlarged window, `x = x_window + x_local / scale`.
    pub points: Vec<[f32; 2]>,
}

/// A dot: an isolated skeleton pixel (a freckle or a pore), or a freckle
/// found as a dark blob on the skin.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Dot {
    /// The window it was found in.
    pub window: WindowName,
    /// Horizontal position, photo pixels.
    pub x: f32,
    /// Vertical position, photo pixels.
    pub y: f32,
    /// The mark's radius in photo pixels, for a freckle found as a blob;
    /// 0 for a skeleton pixel (drawn at the style's dot radius).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub r: f32,
}

fn is_zero(v: &f32) -> bool {
    *v == 0.0
}

/// A window as it appears in the record.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct RecordWindow {
    /// Which window.
    pub name: WindowName,
    /// Left edge, photo pixels.
    pub x: u32,
    /// Top edge, photo pixels.
    pub y: u32,
    /// Width, photo pixels.
    pub w: u32,
    /// Height, photo pixels.
    pub h: u32,
}

impl From<Window> for RecordWindow {
    fn from(w: Window) -> Self {
        RecordWindow {
            name: w.name,
            x: w.rect.x,
            y: w.rect.y,
            w: w.rect.w,
            h: w.rect.h,
        }
    }
}

impl RecordWindow {
    /// The window's rectangle.
    pub fn rect(&self) -> Rect {
        Rect {
            x: self.x,
            y: self.y,
            w: self.w,
            h: self.h,
        }
    }
}

/// The whole record, serialised as
/// `{"width":W,"height":H,"scale":S,"windows":[..],"lines":[..],"dots":[..]}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FlRec {
    /// Photo width, pixels.
    pub width: u32,
    /// Photo height, pixels.
    pub height: u32,
    /// The enlargement of the windows the lines were traced in: points are
    /// the top-left corners of enlarged pixels, so a point's pixel centre is
    /// `0.5 / scale` further right and down, and consecutive points are at
    /// most `√2 / scale` apart.
    pub scale: f32,
    /// The five windows.
    pub windows: Vec<RecordWindow>,
    /// The detail lines.
    pub lines: Vec<FeatureLine>,
    /// The isolated dots.
    pub dots: Vec<Dot>,
}

impl FlRec {
    /// The record as compact JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("plain data serialises")
    }
}

/// Level of detail: the minimum length a line needs to be drawn, globally
/// and per window, divided by the zoom factor, so zooming in brings out the
/// finer lines (the paper's zoom-dependent level of detail).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LevelOfDetail {
    /// Minimum length in photo pixels for each window, in
    /// [`WindowName::ALL`] order.
    pub min_length: [f32; 5],
    /// Zoom factor (1 = the photo's own size); thresholds shrink by it.
    pub zoom: f32,
    /// Whether isolated dots are kept (they have no length).
    pub keep_dots: bool,
}

/// Default minimum lengths as fractions of the face box width, in
/// [`WindowName::ALL`] order (LE RE LC RC FH). Cheek lines must be longer
/// to count, as in the paper (which keeps cheek lines over 60 px): short
/// marks on a cheek are mostly skin texture, around the eyes they are creases.
pub const DEFAULT_MIN_LENGTH_OF_FACE: [f32; 5] = [0.05, 0.05, 0.10, 0.10, 0.08];

impl LevelOfDetail {
    /// The default level of detail for a face box `face_width` pixels wide,
    /// at zoom 1, dots kept.
    pub fn for_face(face_width: f32) -> Self {
        LevelOfDetail {
            min_length: DEFAULT_MIN_LENGTH_OF_FACE.map(|f| f * face_width),
            zoom: 1.0,
            keep_dots: true,
        }
    }

    /// The minimum length of a line from `window` at this zoom, photo pixels.
    pub fn threshold(&self, window: WindowName) -> f32 {
        let i = WindowName::ALL
            .iter()
            .position(|&w| w == window)
            .unwrap_or(0);
        self.min_length[i] / self.zoom.max(1e-3)
    }

    /// The record with the lines shorter than their window's threshold
    /// removed (and the dots, unless kept). Cost: one pass.
    pub fn apply(&self, rec: &FlRec) -> FlRec {
        FlRec {
            width: rec.width,
            height: rec.height,
            scale: rec.scale,
            windows: rec.windows.clone(),
            lines: rec
                .lines
                .iter()
                .filter(|l| l.length >= self.threshold(l.window))
                .cloned()
                .collect(),
            dots: if self.keep_dots {
                rec.dots.clone()
            } else {
                Vec::new()
            },
        }
    }
}
