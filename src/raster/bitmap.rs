//! Bi-level images: the two-tone illustration, edge maps and skeletons.

/// A bi-level image stored row-major; `true` is ink (foreground).
///
/// Coordinates are pixels, `x` to the right, `y` down. Memory: one byte per
/// pixel, which keeps neighbourhood tests in thinning and tracking branch-free
/// and cheap to index.
#[derive(Clone, PartialEq, Eq, Debug, Default)]
pub struct Bitmap {
    width: usize,
    height: usize,
    bits: Vec<bool>,
}

impl Bitmap {
    /// An all-paper (all `false`) bitmap of the given size.
    pub fn new(width: usize, height: usize) -> Self {
        Bitmap {
            width,
            height,
            bits: vec![false; width * height],
        }
    }

    /// Builds a bitmap by asking `f(x, y)` for every pixel, row by row.
    pub fn from_fn(width: usize, height: usize, mut f: impl FnMut(usize, usize) -> bool) -> Self {
        let mut bits = Vec::with_capacity(width * height);
        for y in 0..height {
            for x in 0..width {
                bits.push(f(x, y));
            }
        }
        Bitmap {
            width,
            height,
            bits,
        }
    }

    /// Wraps row-major pixels; `None` when the length is not `width × height`.
    pub fn from_vec(width: usize, height: usize, bits: Vec<bool>) -> Option<Self> {
        (bits.len() == width * height).then_some(Bitmap {
            width,
            height,
            bits,
        })
    }

    /// The `w × h` part whose top-left corner is `(x, y)`; pixels outside
    /// the bitmap are paper. Cost: O(w × h).
    pub fn crop(&self, x: usize, y: usize, w: usize, h: usize) -> Bitmap {
        Bitmap::from_fn(w, h, |cx, cy| {
            self.get_or_paper((x + cx) as isize, (y + cy) as isize)
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The pixel at `(x, y)`. Panics when out of bounds, like slice indexing.
    #[inline]
    pub fn get(&self, x: usize, y: usize) -> bool {
        // Checked in release too: an x past the width would silently read
        // the next row. A bad index is a bug in the caller; panicking
        // names it, where a wrong pixel would hide it.
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) outside the {}×{} bitmap",
            self.width,
            self.height
        );
        self.bits[y * self.width + x]
    }

    /// The pixel at signed `(x, y)`, or `false` (paper) outside the image.
    #[inline]
    pub fn get_or_paper(&self, x: isize, y: isize) -> bool {
        if x < 0 || y < 0 || x as usize >= self.width || y as usize >= self.height {
            false
        } else {
            self.bits[y as usize * self.width + x as usize]
        }
    }

    /// Sets the pixel at `(x, y)`.
    #[inline]
    pub fn set(&mut self, x: usize, y: usize, value: bool) {
        debug_assert!(x < self.width && y < self.height);
        self.bits[y * self.width + x] = value;
    }

    /// The pixels, row-major.
    pub fn as_slice(&self) -> &[bool] {
        &self.bits
    }

    /// The pixels, row-major, mutable.
    pub fn as_mut_slice(&mut self) -> &mut [bool] {
        &mut self.bits
    }

    /// Number of ink pixels. Cost: one pass.
    pub fn count_ink(&self) -> usize {
        self.bits.iter().filter(|&&b| b).count()
    }

    /// Iterates over the coordinates of ink pixels, row by row.
    pub fn ink_pixels(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let w = self.width.max(1);
        self.bits
            .iter()
            .enumerate()
            .filter(|(_, &b)| b)
            .map(move |(i, _)| (i % w, i / w))
    }

    /// Pixel-wise union with another bitmap of the same size.
    ///
    /// Panics if the sizes differ (a programming error, not an input error).
    pub fn union_with(&mut self, other: &Bitmap) {
        assert_eq!((self.width, self.height), (other.width, other.height));
        for (a, &b) in self.bits.iter_mut().zip(&other.bits) {
            *a |= b;
        }
    }

    /// The 8-neighbour offsets in clockwise order starting east
    /// (E, SE, S, SW, W, NW, N, NE), with `y` pointing down.
    pub const NEIGHBOURS8: [(isize, isize); 8] = [
        (1, 0),
        (1, 1),
        (0, 1),
        (-1, 1),
        (-1, 0),
        (-1, -1),
        (0, -1),
        (1, -1),
    ];

    /// Number of 8-neighbours of `(x, y)` that are ink.
    #[inline]
    pub fn ink_neighbours8(&self, x: usize, y: usize) -> usize {
        Self::NEIGHBOURS8
            .iter()
            .filter(|(dx, dy)| self.get_or_paper(x as isize + dx, y as isize + dy))
            .count()
    }

    /// Number of 8-connected components of ink. Cost: O(pixels), one scratch
    /// label buffer.
    pub fn count_components8(&self) -> usize {
        let mut seen = vec![false; self.bits.len()];
        let mut stack = Vec::new();
        let mut count = 0;
        for start in 0..self.bits.len() {
            if !self.bits[start] || seen[start] {
                continue;
            }
            count += 1;
            seen[start] = true;
            stack.push(start);
            while let Some(i) = stack.pop() {
                let (x, y) = ((i % self.width) as isize, (i / self.width) as isize);
                for (dx, dy) in Self::NEIGHBOURS8 {
                    let (nx, ny) = (x + dx, y + dy);
                    if self.get_or_paper(nx, ny) {
                        let j = ny as usize * self.width + nx as usize;
                        if !seen[j] {
                            seen[j] = true;
                            stack.push(j);
                        }
                    }
                }
            }
        }
        count
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn components_of_two_blobs_and_a_diagonal() {
        let b = Bitmap::from_fn(8, 4, |x, y| {
            (x < 2 && y < 2) || (x == 5 && y == 1) || (x == 6 && y == 2)
        });
        assert_eq!(b.count_components8(), 2);
        assert_eq!(b.count_ink(), 6);
        assert_eq!(b.ink_pixels().next(), Some((0, 0)));
    }

    #[test]
    fn outside_is_paper() {
        let b = Bitmap::from_fn(2, 2, |_, _| true);
        assert!(!b.get_or_paper(-1, 0));
        assert!(!b.get_or_paper(0, 2));
        assert_eq!(b.ink_neighbours8(0, 0), 3);
    }
}
