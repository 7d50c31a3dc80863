//! Where the parts of a face are, for the filters that treat them apart:
//! soft rectangles placed below the eyes found in the photo and sized by
//! the face box ([`nose_zone`], [`mouth_zone`]).

use crate::face::{Rect, EYE_SPACING};

/// Where the nose is (photo pixels), with `d` the eyes' distance the face
/// box assumes ([`EYE_SPACING`] of its width): below the midpoint of the
/// two eye windows' centres, from 0.3 to 0.7 `d` (to the nostrils;
/// further down the upper lip's shading would be drawn as a moustache), and
/// 0.32 `d` to each side (the wings span about 0.55 `d` on an adult face).
/// Placed by the eyes, which are found in the photo, so that a tilted or
/// upturned face keeps the zone on its nose; sized by the face box, which
/// is steadier than the eyes' own distance (an eye window drawn to a brow
/// or a lash shadow moves by up to 8 % of the face, and so would shrink
/// the zone off the nose; the midpoint moves half as far). `None` unless
/// there are two eyes and a face box.
pub fn nose_zone(face: Rect, eyes: &[Rect]) -> Option<Zone> {
    below_the_eyes(face, eyes, 0.32, (0.3, 0.7), 0.08)
}

/// Where the lips are (photo pixels), placed and sized as [`nose_zone`]
/// is, with `d` the eyes' distance: from 0.64 to 1.45 `d` below the eyes'
/// midpoint and 0.6 `d` to each side, with a soft edge of 0.1 `d`. On an
/// adult face the mouth is about `d` wide and its slit about 1.1 `d` below
/// the eyes; the zone's depth takes a smile's raised corners and the lower
/// lip of an open mouth, and its top the nostrils' lower edge (their
/// redness sets them off from the upper lip). `None` unless there are two
/// eyes and a face box.
pub fn mouth_zone(face: Rect, eyes: &[Rect]) -> Option<Zone> {
    below_the_eyes(face, eyes, 0.6, (0.64, 1.45), 0.1)
}

/// Where the brows are (photo pixels), one zone above each eye window's
/// centre: 0.45 `d` to each side and from 0.6 to 0.1 `d` above it, with a
/// soft edge of 0.05 `d` (`d` as for [`nose_zone`]). On the samples' faces
/// the brows lie from 0.07 to 0.5 `d` above the eyes and reach 0.44 `d`
/// to either side; a face looking down has them highest. The lash line
/// below is left out: filled in, it drew a little less of the lids. Placed by each
/// eye as it is found, so one eye is enough for its brow.
pub fn brow_zones(face: Rect, eyes: &[Rect]) -> Vec<Zone> {
    let d = EYE_SPACING * face.w as f32;
    if d < 1.0 {
        return Vec::new();
    }
    eyes.iter()
        .map(|e| {
            let (cx, cy) = (e.x as f32 + e.w as f32 / 2.0, e.y as f32 + e.h as f32 / 2.0);
            Zone {
                x0: cx - 0.45 * d,
                x1: cx + 0.45 * d,
                y0: cy - 0.6 * d,
                y1: cy - 0.1 * d,
                feather: 0.05 * d,
            }
        })
        .collect()
}

/// The zone `half_width · d` to each side of the midpoint of the two eye
/// windows' centres and from `depth.0 · d` to `depth.1 · d` below it,
/// feathered by `feather · d`, with `d` = [`EYE_SPACING`] of the face width.
fn below_the_eyes(
    face: Rect,
    eyes: &[Rect],
    half_width: f32,
    depth: (f32, f32),
    feather: f32,
) -> Option<Zone> {
    let [a, b] = eyes else {
        return None;
    };
    let d = EYE_SPACING * face.w as f32;
    if d < 1.0 {
        return None;
    }
    let centre = |r: &Rect| [r.x as f32 + r.w as f32 / 2.0, r.y as f32 + r.h as f32 / 2.0];
    let (a, b) = (centre(a), centre(b));
    let (cx, cy) = ((a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0);
    Some(Zone {
        x0: cx - half_width * d,
        x1: cx + half_width * d,
        y0: cy + depth.0 * d,
        y1: cy + depth.1 * d,
        feather: feather * d,
    })
}

/// A rectangle of the photo with a soft edge, photo pixels: where a part
/// of the face is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Zone {
    /// Left edge.
    pub x0: f32,
    /// Top edge.
    pub y0: f32,
    /// Right edge.
    pub x1: f32,
    /// Bottom edge.
    pub y1: f32,
    /// How far outside the rectangle its weight falls from 1 to 0.
    pub feather: f32,
}

impl Zone {
    /// The zone's weight at a photo point: 1 inside, falling linearly to 0
    /// at `feather` outside (by the larger of the distances on the axes).
    pub fn weight(&self, x: f32, y: f32) -> f32 {
        let out = (self.x0 - x)
            .max(x - self.x1)
            .max(self.y0 - y)
            .max(y - self.y1);
        (1.0 - out.max(0.0) / self.soft_edge()).clamp(0.0, 1.0)
    }

    /// The feather as [`Zone::weight`] and [`Zone::pixels`] read it: never
    /// quite zero, so that a hard-edged zone still has its rectangle.
    fn soft_edge(&self) -> f32 {
        self.feather.max(1e-3)
    }

    /// The photo pixels where the weight is above zero, as `(x0, y0, x1,
    /// y1)` with the ends exclusive, clipped to a `w × h` photo (empty
    /// when the zone lies outside).
    pub fn pixels(&self, w: u32, h: u32) -> (u32, u32, u32, u32) {
        let clip = |v: f32, n: u32| v.clamp(0.0, n as f32) as u32;
        let f = self.soft_edge();
        let (x0, x1) = (
            clip((self.x0 - f).floor(), w),
            clip((self.x1 + f).ceil(), w),
        );
        let (y0, y1) = (
            clip((self.y0 - f).floor(), h),
            clip((self.y1 + f).ceil(), h),
        );
        (x0, y0, x1.max(x0), y1.max(y0))
    }
}

/// A face box 250 px wide at (35, 20), whose eyes it assumes 110 px apart,
/// for tests of what is placed by it.
#[cfg(test)]
pub(crate) const TEST_FACE: Rect = Rect {
    x: 35,
    y: 20,
    w: 250,
    h: 250,
};

/// An 80 × 60 eye window centred at `(cx, cy)`; at (105, 110) and (215, 110)
/// the eyes of [`TEST_FACE`].
#[cfg(test)]
pub(crate) fn test_eye(cx: u32, cy: u32) -> Rect {
    Rect {
        x: cx - 40,
        y: cy - 30,
        w: 80,
        h: 60,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_eye_has_a_brow_zone_above_it() {
        let z = brow_zones(TEST_FACE, &[test_eye(215, 110), test_eye(105, 110)]);
        assert_eq!(z.len(), 2);
        // d = 110: 49.5 px to each side, from 66 to 11 px above the eye.
        let (a, b) = (z[0], z[1]);
        assert_eq!((a.x0, a.x1, a.y0, a.y1), (165.5, 264.5, 44.0, 99.0));
        assert_eq!(a.weight(215.0, 80.0), 1.0);
        assert_eq!(a.weight(215.0, 115.0), 0.0, "the eye itself is not brow");
        assert_eq!(b.weight(105.0, 60.0), 1.0);
        assert!(brow_zones(TEST_FACE, &[]).is_empty());
        let no_face = Rect { w: 0, ..TEST_FACE };
        assert!(brow_zones(no_face, &[test_eye(105, 110)]).is_empty());
    }

    #[test]
    fn the_nose_zone_lies_below_and_between_the_eyes() {
        let (eye, face) = (test_eye, TEST_FACE);
        let z = nose_zone(face, &[eye(215, 110), eye(105, 110)]).unwrap();
        assert_eq!((z.x0, z.x1, z.y0, z.y1), (124.8, 195.2, 143.0, 187.0));
        assert_eq!(z.weight(160.0, 170.0), 1.0);
        assert_eq!(z.weight(124.8, 143.0), 1.0);
        // A feather of 8.8 px: half-way at 4.4 px out, nothing beyond.
        assert!((z.weight(160.0, 191.4) - 0.5).abs() < 1e-4);
        assert_eq!(z.weight(160.0, 196.0), 0.0);
        assert_eq!(z.weight(160.0, 110.0), 0.0);
        assert_eq!(z.weight(60.0, 170.0), 0.0);
        // A tilted pair: the zone follows the midpoint.
        let t = nose_zone(face, &[eye(215, 130), eye(105, 90)]).unwrap();
        assert!(((t.x0 + t.x1) / 2.0 - 160.0).abs() < 1e-4);
        assert!((t.y0 - (110.0 + 0.3 * 110.0)).abs() < 1e-4);
        // An eye window drawn off its eye moves the zone half as far and
        // leaves its size.
        let off = nose_zone(face, &[eye(195, 110), eye(105, 110)]).unwrap();
        assert!(((off.x0 + off.x1) / 2.0 - 150.0).abs() < 1e-4);
        assert!((off.x1 - off.x0 - (z.x1 - z.x0)).abs() < 1e-4);
        // Without two eyes, or without a face, there is no zone.
        assert_eq!(nose_zone(face, &[eye(110, 110)]), None);
        assert_eq!(nose_zone(face, &[]), None);
        let none = Rect { w: 0, ..face };
        assert_eq!(nose_zone(none, &[eye(215, 110), eye(105, 110)]), None);
    }

    #[test]
    fn the_mouth_zone_lies_below_the_nose_zone() {
        let (eye, face) = (test_eye, TEST_FACE);
        let eyes = [eye(215, 110), eye(105, 110)];
        let (m, n) = (
            mouth_zone(face, &eyes).unwrap(),
            nose_zone(face, &eyes).unwrap(),
        );
        // d = 110: the mouth from 70.4 to 159.5 px below the eyes, 132 px
        // wide, centred under them; it takes in the nostrils' lower edge,
        // where the nose zone ends.
        assert!((m.y0 - 180.4).abs() < 1e-3 && (m.y1 - 269.5).abs() < 1e-3);
        assert!((m.x0 - 94.0).abs() < 1e-3 && (m.x1 - 226.0).abs() < 1e-3);
        assert!(m.y0 < n.y1 && n.y1 < m.y1);
        assert_eq!(mouth_zone(face, &eyes[..1]), None);
        // Its pixels run one feather (11 px) beyond it, clipped to the photo.
        assert_eq!(m.pixels(400, 400), (83, 169, 237, 281));
        assert_eq!(m.pixels(200, 250), (83, 169, 200, 250));
        assert_eq!(m.pixels(50, 50), (50, 50, 50, 50));
    }
}
