//! Bringing portrait B into photo A's frame for a morph: B is analysed on
//! its own photo, then its vector scene is scaled and translated so that its
//! face box lands on A's. Nothing is resampled, so nothing is invented
//! outside B's photo.

use super::Rect;

/// Whether two photos are already aligned: the same size, and face boxes
/// whose centres and widths agree within 8 % of A's face width.
pub fn is_aligned(a_size: (u32, u32), a_face: Rect, b_size: (u32, u32), b_face: Rect) -> bool {
    if a_size != b_size {
        return false;
    }
    let tol = 0.08 * a_face.w as f32;
    let c = |r: Rect| (r.x as f32 + r.w as f32 / 2.0, r.y as f32 + r.h as f32 / 2.0);
    let (ca, cb) = (c(a_face), c(b_face));
    (ca.0 - cb.0).abs() <= tol
        && (ca.1 - cb.1).abs() <= tol
        && (a_face.w as f32 - b_face.w as f32).abs() <= tol
}

/// A similarity without rotation, `p ↦ s·p + t`: how B's portrait is
/// brought into A's frame, scaling by the ratio of the face widths and
/// moving B's face centre onto A's. Units: photo pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Similarity {
    /// The scale factor.
    pub scale: f32,
    /// The translation, pixels.
    pub shift: [f32; 2],
}

impl Similarity {
    /// The identity.
    pub const IDENTITY: Similarity = Similarity {
        scale: 1.0,
        shift: [0.0, 0.0],
    };

    /// The map that takes `from`'s face box onto `to`'s: a uniform scale by
    /// the ratio of the face widths, then the face centres made to meet.
    pub fn between(from: Rect, to: Rect) -> Similarity {
        let scale = to.w.max(1) as f32 / from.w.max(1) as f32;
        let c = |r: Rect| [r.x as f32 + r.w as f32 / 2.0, r.y as f32 + r.h as f32 / 2.0];
        let (cf, ct) = (c(from), c(to));
        Similarity {
            scale,
            shift: [ct[0] - scale * cf[0], ct[1] - scale * cf[1]],
        }
    }

    /// Whether this is the identity.
    pub fn is_identity(&self) -> bool {
        *self == Self::IDENTITY
    }

    /// The image of a point.
    #[inline]
    pub fn apply(&self, p: [f32; 2]) -> [f32; 2] {
        [
            self.scale * p[0] + self.shift[0],
            self.scale * p[1] + self.shift[1],
        ]
    }

    /// The point whose image is `p`.
    #[inline]
    pub fn invert(&self, p: [f32; 2]) -> [f32; 2] {
        [
            (p[0] - self.shift[0]) / self.scale,
            (p[1] - self.shift[1]) / self.scale,
        ]
    }

    /// The image of a `width × height` frame at the origin, as
    /// `[x0, y0, x1, y1]`.
    pub fn frame(&self, width: u32, height: u32) -> [f32; 4] {
        let a = self.apply([0.0, 0.0]);
        let b = self.apply([width as f32, height as f32]);
        [a[0], a[1], b[0], b[1]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_half_size_face_is_scaled_onto_the_other() {
        let bf = Rect {
            x: 10,
            y: 10,
            w: 10,
            h: 10,
        };
        let af = Rect {
            x: 30,
            y: 20,
            w: 20,
            h: 20,
        };
        let m = Similarity::between(bf, af);
        assert_eq!(m.scale, 2.0);
        assert_eq!(m.apply([15.0, 15.0]), [40.0, 30.0], "centre onto centre");
        assert_eq!(m.apply([10.0, 10.0]), [30.0, 20.0], "corner onto corner");
        assert_eq!(m.invert(m.apply([3.0, 7.0])), [3.0, 7.0]);
        assert_eq!(m.frame(40, 40), [10.0, 0.0, 90.0, 80.0]);
        assert!(Similarity::between(af, af).is_identity());
        assert!(is_aligned((80, 60), af, (80, 60), af));
        assert!(!is_aligned((80, 60), af, (40, 40), bf));
    }
}
