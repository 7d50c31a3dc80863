//! Bringing photo B into photo A's frame for a morph: scale and translate B
//! so that its face box lands on A's.

use image::{Rgb, RgbImage};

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

/// What fills the part of the frame that B does not cover.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outside {
    /// B mirrored at its border: for photos, whose lines and shading it
    /// continues, so the two-tone image gets no straight edge or streak of
    /// its own there (a solid colour or repeated last row would make one).
    Mirror,
    /// Blank paper of this colour: for line art, which mirroring would
    /// give a second copy of every line near the border.
    Paper([u8; 3]),
}

/// Photo B resampled (bilinear) into a `width × height` frame so that
/// `b_face` lands on `a_face`: a uniform scale by the ratio of the face
/// widths, then a translation of the face centres. Pixels that come from
/// outside B are filled as `outside` says. Returns the image and where B's
/// face now is. Cost: O(output pixels).
pub fn align_to(
    b: &RgbImage,
    b_face: Rect,
    a_face: Rect,
    width: u32,
    height: u32,
    outside: Outside,
) -> (RgbImage, Rect) {
    let s = a_face.w as f32 / b_face.w.max(1) as f32;
    let (acx, acy) = (
        a_face.x as f32 + a_face.w as f32 / 2.0,
        a_face.y as f32 + a_face.h as f32 / 2.0,
    );
    let (bcx, bcy) = (
        b_face.x as f32 + b_face.w as f32 / 2.0,
        b_face.y as f32 + b_face.h as f32 / 2.0,
    );
    let (bw, bh) = (b.width() as f32, b.height() as f32);
    let sample = |x: f32, y: f32, c: usize| -> f32 {
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let reflect = |v: f32, n: f32| {
            let v = if v < 0.0 {
                -v - 1.0
            } else if v >= n {
                2.0 * n - v - 1.0
            } else {
                v
            };
            v.clamp(0.0, n - 1.0) as u32
        };
        let get = |xi: f32, yi: f32| match outside {
            Outside::Paper(p) if xi < 0.0 || yi < 0.0 || xi >= bw || yi >= bh => p[c] as f32,
            _ => b.get_pixel(reflect(xi, bw), reflect(yi, bh)).0[c] as f32,
        };
        let top = get(x0, y0) * (1.0 - fx) + get(x0 + 1.0, y0) * fx;
        let bot = get(x0, y0 + 1.0) * (1.0 - fx) + get(x0 + 1.0, y0 + 1.0) * fx;
        top * (1.0 - fy) + bot * fy
    };
    let img = RgbImage::from_fn(width, height, |x, y| {
        // Pixel centres map to pixel centres.
        let sx = (x as f32 + 0.5 - acx) / s + bcx - 0.5;
        let sy = (y as f32 + 0.5 - acy) / s + bcy - 0.5;
        Rgb([0, 1, 2].map(|c| sample(sx, sy, c).round().clamp(0.0, 255.0) as u8))
    });
    let face = super::rect_clipped(
        acx - b_face.w as f32 * s / 2.0,
        acy - b_face.h as f32 * s / 2.0,
        b_face.w as f32 * s,
        b_face.h as f32 * s,
        width,
        height,
    );
    (img, face)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_half_size_photo_is_scaled_onto_the_face() {
        // B: a 40×40 photo with a dark 10×10 face at (10, 10).
        let b = RgbImage::from_fn(40, 40, |x, y| {
            let inside = (10..20).contains(&x) && (10..20).contains(&y);
            Rgb(if inside { [0, 0, 0] } else { [200, 200, 200] })
        });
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
        let (img, face) = align_to(&b, bf, af, 80, 60, Outside::Mirror);
        assert_eq!(face, af);
        assert_eq!(img.get_pixel(40, 30).0, [0, 0, 0]);
        assert_eq!(img.get_pixel(25, 30).0, [200, 200, 200]);
        assert_eq!(
            img.get_pixel(1, 1).0,
            [200, 200, 200],
            "outside B repeats its border"
        );
        let (paper, _) = align_to(&b, bf, af, 80, 60, Outside::Paper([255, 250, 240]));
        assert_eq!(
            paper.get_pixel(1, 1).0,
            [255, 250, 240],
            "outside B is paper"
        );
        assert_eq!(paper.get_pixel(40, 30).0, [0, 0, 0]);
        assert!(is_aligned((80, 60), af, (80, 60), face));
        assert!(!is_aligned((80, 60), af, (40, 40), bf));
    }
}
