//! Exact Euclidean distance and feature transforms.
//!
//! P. Felzenszwalb and D. Huttenlocher, "Distance Transforms of Sampled
//! Functions", Theory of Computing 8 (2012): a column pass gives each pixel
//! its squared distance to the nearest foreground pixel of its own column;
//! a row pass takes the lower envelope of the parabolas `g(q) + (x − q)²`.
//! Keeping the argmin of both passes gives the feature transform (a nearest
//! foreground pixel itself) at no extra asymptotic cost: O(width × height).
//!
//! Written by hand rather than taken from a crate because the morph rests on
//! it: every ink pixel travels to the pixel this returns, so it must be exact
//! (not a chamfer approximation) and its ties must be deterministic.

use super::Bitmap;

/// The exact Euclidean distance transform of a bitmap together with its
/// feature transform.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FeatureTransform {
    width: usize,
    height: usize,
    dist2: Vec<u32>,
    nearest: Vec<u32>,
}

/// Why a transform could not be computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum DtError {
    /// The bitmap has no foreground pixel, so no distance is defined.
    #[error("the image has no ink pixel to measure distances to")]
    NoForeground,
    /// The image is too large for 32-bit squared distances and indices.
    #[error("the image is too large for the distance transform ({0} pixels)")]
    TooLarge(usize),
}

impl FeatureTransform {
    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Squared Euclidean distance (pixels²) from `(x, y)` to the nearest
    /// foreground pixel.
    #[inline]
    pub fn dist2(&self, x: usize, y: usize) -> u32 {
        self.dist2[y * self.width + x]
    }

    /// Euclidean distance in pixels from `(x, y)` to the nearest foreground
    /// pixel.
    #[inline]
    pub fn distance(&self, x: usize, y: usize) -> f32 {
        (self.dist2(x, y) as f32).sqrt()
    }

    /// A nearest foreground pixel of `(x, y)`. Among equally near pixels the
    /// choice is deterministic (it depends only on the bitmap).
    #[inline]
    pub fn nearest(&self, x: usize, y: usize) -> (usize, usize) {
        let i = self.nearest[y * self.width + x] as usize;
        (i % self.width, i / self.width)
    }
}

/// Computes the exact Euclidean distance and feature transform of the
/// foreground (`true`) pixels. Cost: O(pixels) time, 12 bytes per pixel.
pub fn feature_transform(fg: &Bitmap) -> Result<FeatureTransform, DtError> {
    let (w, h) = (fg.width(), fg.height());
    // Squared distances up to w² + h² and indices up to w·h must fit in u32.
    if w >= 1 << 15 || h >= 1 << 15 {
        return Err(DtError::TooLarge(w * h));
    }
    if fg.count_ink() == 0 {
        return Err(DtError::NoForeground);
    }
    const INF: u32 = u32::MAX;
    let bits = fg.as_slice();

    // Column pass: squared vertical distance and the row of the nearest
    // foreground pixel in the same column.
    let mut col_d2 = vec![INF; w * h];
    let mut col_row = vec![0u32; w * h];
    for x in 0..w {
        let mut last: Option<usize> = None;
        for y in 0..h {
            if bits[y * w + x] {
                last = Some(y);
            }
            if let Some(r) = last {
                col_d2[y * w + x] = ((y - r) * (y - r)) as u32;
                col_row[y * w + x] = r as u32;
            }
        }
        let mut next: Option<usize> = None;
        for y in (0..h).rev() {
            if bits[y * w + x] {
                next = Some(y);
            }
            if let Some(r) = next {
                let d = ((r - y) * (r - y)) as u32;
                // Strict `<` keeps the upper pixel on ties: deterministic.
                if d < col_d2[y * w + x] {
                    col_d2[y * w + x] = d;
                    col_row[y * w + x] = r as u32;
                }
            }
        }
    }

    // Row pass: lower envelope of parabolas over the columns that have a
    // foreground pixel at all (an infinite parabola never wins).
    let mut dist2 = vec![0u32; w * h];
    let mut nearest = vec![0u32; w * h];
    let mut v = vec![0usize; w]; // columns of the envelope's parabolas
    let mut z = vec![0f64; w + 1]; // boundaries between them
    for y in 0..h {
        let g = &col_d2[y * w..(y + 1) * w];
        let mut k: isize = -1;
        for q in 0..w {
            if g[q] == INF {
                continue;
            }
            let fq = g[q] as f64 + (q * q) as f64;
            loop {
                if k < 0 {
                    k = 0;
                    v[0] = q;
                    z[0] = f64::NEG_INFINITY;
                    z[1] = f64::INFINITY;
                    break;
                }
                let p = v[k as usize];
                let fp = g[p] as f64 + (p * p) as f64;
                let s = (fq - fp) / (2.0 * (q as f64 - p as f64));
                if s <= z[k as usize] {
                    k -= 1;
                } else {
                    k += 1;
                    v[k as usize] = q;
                    z[k as usize] = s;
                    z[k as usize + 1] = f64::INFINITY;
                    break;
                }
            }
        }
        // k >= 0 here: the bitmap has foreground, so every column pass row
        // has at least one finite entry in some column.
        let mut j = 0usize;
        for x in 0..w {
            while z[j + 1] < x as f64 {
                j += 1;
            }
            let q = v[j];
            let dx = x.abs_diff(q);
            dist2[y * w + x] = (dx * dx) as u32 + g[q];
            nearest[y * w + x] = col_row[y * w + q] * w as u32 + q as u32;
        }
    }
    Ok(FeatureTransform {
        width: w,
        height: h,
        dist2,
        nearest,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn brute_d2(fg: &Bitmap, x: usize, y: usize) -> u32 {
        fg.ink_pixels()
            .map(|(px, py)| (px.abs_diff(x).pow(2) + py.abs_diff(y).pow(2)) as u32)
            .min()
            .unwrap()
    }

    fn check_against_brute_force(fg: &Bitmap) {
        let ft = feature_transform(fg).unwrap();
        for y in 0..fg.height() {
            for x in 0..fg.width() {
                let d2 = brute_d2(fg, x, y);
                assert_eq!(ft.dist2(x, y), d2, "at ({x},{y})");
                let (nx, ny) = ft.nearest(x, y);
                assert!(fg.get(nx, ny), "feature of ({x},{y}) is not foreground");
                assert_eq!((nx.abs_diff(x).pow(2) + ny.abs_diff(y).pow(2)) as u32, d2);
            }
        }
    }

    #[test]
    fn empty_image_is_an_error() {
        assert_eq!(
            feature_transform(&Bitmap::new(4, 3)),
            Err(DtError::NoForeground)
        );
        assert_eq!(
            feature_transform(&Bitmap::new(0, 0)),
            Err(DtError::NoForeground)
        );
    }

    #[test]
    fn single_pixel() {
        let mut b = Bitmap::new(7, 5);
        b.set(2, 3, true);
        let ft = feature_transform(&b).unwrap();
        assert_eq!(ft.dist2(6, 0), 16 + 9);
        assert_eq!(ft.nearest(0, 0), (2, 3));
        check_against_brute_force(&b);
    }

    #[test]
    fn full_image_and_thin_images() {
        let full = Bitmap::from_fn(5, 4, |_, _| true);
        let ft = feature_transform(&full).unwrap();
        assert!((0..4).all(|y| (0..5).all(|x| ft.dist2(x, y) == 0 && ft.nearest(x, y) == (x, y))));
        check_against_brute_force(&Bitmap::from_fn(9, 1, |x, _| x == 6));
        check_against_brute_force(&Bitmap::from_fn(1, 9, |_, y| y == 0 || y == 8));
    }

    proptest! {
        #[test]
        fn exact_on_random_images(w in 1usize..20, h in 1usize..20, seed in any::<u64>(), density in 0.01f64..0.6) {
            let mut s = seed | 1;
            let mut b = Bitmap::from_fn(w, h, |_, _| {
                s ^= s << 13; s ^= s >> 7; s ^= s << 17;
                (s % 10_000) as f64 / 10_000.0 < density
            });
            if b.count_ink() == 0 { b.set(w / 2, h / 2, true); }
            check_against_brute_force(&b);
        }
    }
}
