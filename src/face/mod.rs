//! Where the face is: the face box and the five windows of the portrait
//! generator (LE, RE: eye areas; LC, RC: cheeks; FH: forehead).
//!
//! "Left" and "right" are the subject's: the subject's left eye (LE) is on
//! the right-hand side of a frontal photo.

mod align;
mod detect;
mod layout;
mod regions;

pub use align::{is_aligned, Similarity};
pub use detect::detect_face;
pub use layout::{layout_from_face, refine_eyes, EYE_SPACING};
pub use regions::{parse_regions, regions_json};

use serde::{Deserialize, Serialize};

/// An axis-aligned rectangle in photo pixels: `x, y` is the top-left corner.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Rect {
    /// Left edge, pixels.
    pub x: u32,
    /// Top edge, pixels.
    pub y: u32,
    /// Width, pixels.
    pub w: u32,
    /// Height, pixels.
    pub h: u32,
}

impl Rect {
    /// Whether the rectangle is non-empty and lies wholly inside a
    /// `width × height` image.
    pub fn fits_in(&self, width: u32, height: u32) -> bool {
        self.w > 0
            && self.h > 0
            && self.x as u64 + self.w as u64 <= width as u64
            && self.y as u64 + self.h as u64 <= height as u64
    }

    /// The rectangle grown by `fraction` of its size on every side, then
    /// clipped to a `width × height` image.
    pub fn expanded(&self, fraction: f32, width: u32, height: u32) -> Rect {
        let mx = self.w as f32 * fraction;
        let my = self.h as f32 * fraction;
        rect_clipped(
            self.x as f32 - mx,
            self.y as f32 - my,
            self.w as f32 + 2.0 * mx,
            self.h as f32 + 2.0 * my,
            width,
            height,
        )
    }

    /// Whether the point `(x, y)` (pixels, continuous) lies inside.
    pub fn contains(&self, x: f32, y: f32) -> bool {
        x >= self.x as f32
            && y >= self.y as f32
            && x <= (self.x as u64 + self.w as u64) as f32
            && y <= (self.y as u64 + self.h as u64) as f32
    }
}

/// A rectangle from float coordinates, rounded and clipped to the image;
/// at least 1×1 when the image is non-empty.
/// The box assumed when no face is found: a centred square of 60 % of the
/// shorter side.
pub fn centred_box(w: u32, h: u32) -> Rect {
    let side = (w.min(h) as f32 * 0.6).round() as u32;
    Rect {
        x: (w - side.min(w)) / 2,
        y: (h - side.min(h)) / 2,
        w: side.max(1),
        h: side.max(1),
    }
}

pub(crate) fn rect_clipped(x: f32, y: f32, w: f32, h: f32, width: u32, height: u32) -> Rect {
    let x0 = x.round().clamp(0.0, width.saturating_sub(1) as f32) as u32;
    let y0 = y.round().clamp(0.0, height.saturating_sub(1) as f32) as u32;
    let x1 = ((x + w).round().clamp(0.0, width as f32) as u32)
        .max(x0 + 1)
        .min(width);
    let y1 = ((y + h).round().clamp(0.0, height as f32) as u32)
        .max(y0 + 1)
        .min(height);
    Rect {
        x: x0,
        y: y0,
        w: x1.saturating_sub(x0),
        h: y1.saturating_sub(y0),
    }
}

/// The five windows of the paper, in the order they are processed and listed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum WindowName {
    /// The subject's left eye area (right-hand side of the photo).
    LE,
    /// The subject's right eye area (left-hand side of the photo).
    RE,
    /// The subject's left cheek.
    LC,
    /// The subject's right cheek.
    RC,
    /// The forehead.
    FH,
}

impl WindowName {
    /// All five, in the canonical order.
    pub const ALL: [WindowName; 5] = [
        WindowName::LE,
        WindowName::RE,
        WindowName::LC,
        WindowName::RC,
        WindowName::FH,
    ];

    /// The two-letter name, as in the paper.
    pub fn as_str(&self) -> &'static str {
        match self {
            WindowName::LE => "LE",
            WindowName::RE => "RE",
            WindowName::LC => "LC",
            WindowName::RC => "RC",
            WindowName::FH => "FH",
        }
    }

    /// Parses a two-letter name, case-insensitive.
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|w| w.as_str().eq_ignore_ascii_case(s))
    }
}

/// One window: a name and where it is in the photo.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Window {
    /// Which of the five it is.
    pub name: WindowName,
    /// Its rectangle in photo pixels.
    pub rect: Rect,
}

/// The face box and the five windows, for a photo of a given size.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Photo width, pixels.
    pub width: u32,
    /// Photo height, pixels.
    pub height: u32,
    /// The face box, pixels.
    pub face: Rect,
    /// The five windows, one of each name, in [`WindowName::ALL`] order.
    pub windows: Vec<Window>,
}

impl Layout {
    /// The window with the given name.
    pub fn window(&self, name: WindowName) -> Option<&Window> {
        self.windows.iter().find(|w| w.name == name)
    }

    /// Whether this layout can be used on a `width × height` photo: made
    /// for that size, its face box and every window non-empty and inside
    /// the photo, and each of the five windows present once. The message
    /// says what is wrong. Cost: constant.
    pub fn check(&self, width: u32, height: u32) -> Result<(), String> {
        if (self.width, self.height) != (width, height) {
            return Err(format!(
                "the layout is for a {}×{} photo, not {width}×{height}",
                self.width, self.height
            ));
        }
        let outside = |r: &Rect| {
            format!(
                "{},{},{},{} is empty or not inside the {width}×{height} photo",
                r.x, r.y, r.w, r.h
            )
        };
        if !self.face.fits_in(width, height) {
            return Err(format!("the face box {}", outside(&self.face)));
        }
        for name in WindowName::ALL {
            let mut found = self.windows.iter().filter(|w| w.name == name);
            match (found.next(), found.next()) {
                (None, _) => return Err(format!("the {} window is missing", name.as_str())),
                (Some(_), Some(_)) => {
                    return Err(format!("the {} window appears twice", name.as_str()))
                }
                (Some(w), None) if !w.rect.fits_in(width, height) => {
                    return Err(format!("the {} window {}", name.as_str(), outside(&w.rect)))
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// This layout for a `width × height` photo with its face box and
    /// windows clipped to it (as [`Rect::expanded`] clips: at least a pixel,
    /// at the nearest edge), so that reading the photo through it stays in
    /// bounds.
    pub fn clipped(&self, width: u32, height: u32) -> Layout {
        let clip = |r: Rect| r.expanded(0.0, width, height);
        Layout {
            width,
            height,
            face: clip(self.face),
            windows: self
                .windows
                .iter()
                .map(|w| Window {
                    name: w.name,
                    rect: clip(w.rect),
                })
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_at_the_end_of_the_coordinate_range_contains_its_points() {
        // x + w overflows u32: the box must still contain its own centre.
        let r = Rect {
            x: u32::MAX - 10,
            y: 5,
            w: 100,
            h: 10,
        };
        assert!(r.contains(u32::MAX as f32 - 5.0, 10.0));
        assert!(!r.fits_in(u32::MAX, 100));
    }

    #[test]
    fn layouts_are_checked_and_clipped() {
        let face = Rect {
            x: 10,
            y: 10,
            w: 100,
            h: 100,
        };
        let good = layout_from_face(face, 200, 150);
        assert_eq!(good.check(200, 150), Ok(()));
        assert!(good.check(100, 150).unwrap_err().contains("200×150"));
        let mut bad = good.clone();
        bad.windows[2].rect.x = 190;
        let e = bad.check(200, 150).unwrap_err();
        assert!(e.contains("window") && e.contains("190,"), "{e}");
        let clipped = bad.clipped(200, 150);
        assert_eq!(clipped.check(200, 150), Ok(()));
        let mut twice = good.clone();
        twice.windows[1].name = twice.windows[0].name;
        assert!(twice.check(200, 150).unwrap_err().contains("twice"));
        twice.windows.pop();
        assert!(twice.check(200, 150).is_err());
        // Even a layout wholly outside a tiny photo clips to something usable.
        let far = Layout {
            width: 5,
            height: 5,
            face: Rect {
                x: 900,
                y: 900,
                w: 0,
                h: 0,
            },
            windows: good.windows.clone(),
        };
        assert_eq!(far.clipped(5, 5).check(5, 5), Ok(()));
    }
}
