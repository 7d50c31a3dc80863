//! Boundaries of the two-tone illustration, and the removal of detail edges
//! that merely repeat them (the eye, mouth and nose contours).

use super::dt::feature_transform;
use super::Bitmap;

/// The pixels on either side of an ink/paper boundary: every pixel with a
/// 4-neighbour of the other tone. The image border is not a boundary.
/// Cost: one pass.
pub fn boundary(two_tone: &Bitmap) -> Bitmap {
    let (w, h) = (two_tone.width(), two_tone.height());
    Bitmap::from_fn(w, h, |x, y| {
        let v = two_tone.get(x, y);
        let (x, y) = (x as isize, y as isize);
        [(1, 0), (-1, 0), (0, 1), (0, -1)].iter().any(|&(dx, dy)| {
            let (nx, ny) = (x + dx, y + dy);
            nx >= 0
                && ny >= 0
                && (nx as usize) < w
                && (ny as usize) < h
                && two_tone.get(nx as usize, ny as usize) != v
        })
    })
}

/// For every photo pixel, whether it lies within `margin` pixels (Euclidean,
/// exact) of a two-tone boundary. With no boundary at all (a blank or
/// all-ink illustration) nothing is near one. Cost: O(pixels).
pub fn near_boundary(two_tone: &Bitmap, margin: f32) -> Bitmap {
    let b = boundary(two_tone);
    let (w, h) = (b.width(), b.height());
    match feature_transform(&b) {
        Ok(ft) => {
            let m2 = margin.max(0.0) * margin.max(0.0);
            Bitmap::from_fn(w, h, |x, y| ft.dist2(x, y) as f32 <= m2)
        }
        Err(_) => Bitmap::new(w, h),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boundary_of_a_square_is_its_rim_on_both_sides() {
        let sq = Bitmap::from_fn(10, 10, |x, y| (3..7).contains(&x) && (3..7).contains(&y));
        let b = boundary(&sq);
        assert!(b.get(3, 3) && b.get(2, 4) && b.get(6, 5) && b.get(7, 5));
        assert!(!b.get(4, 4) && !b.get(0, 0) && !b.get(2, 2));
        let near = near_boundary(&sq, 2.0);
        assert!(near.get(0, 4) && !near.get(0, 0) && near.get(5, 5));
        assert_eq!(near_boundary(&Bitmap::new(5, 5), 3.0).count_ink(), 0);
    }
}
