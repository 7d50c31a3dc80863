//! Single-channel floating-point images, the working format of the edge
//! operators.

use image::GrayImage;

/// A single-channel `f32` image stored row-major.
///
/// Intensities converted from 8-bit luma are in `0..=1`; filter outputs
/// (gradients, Laplacians) may have any sign and magnitude.
#[derive(Clone, PartialEq, Debug, Default)]
pub struct GrayF {
    width: usize,
    height: usize,
    data: Vec<f32>,
}

impl GrayF {
    /// An all-zero image.
    pub fn new(width: usize, height: usize) -> Self {
        GrayF {
            width,
            height,
            data: vec![0.0; width * height],
        }
    }

    /// Builds an image from `f(x, y)`, row by row.
    pub fn from_fn(width: usize, height: usize, mut f: impl FnMut(usize, usize) -> f32) -> Self {
        let mut data = Vec::with_capacity(width * height);
        for y in 0..height {
            for x in 0..width {
                data.push(f(x, y));
            }
        }
        GrayF {
            width,
            height,
            data,
        }
    }

    /// 8-bit luma scaled to `0..=1`.
    pub fn from_luma(luma: &GrayImage) -> Self {
        GrayF {
            width: luma.width() as usize,
            height: luma.height() as usize,
            data: luma.as_raw().iter().map(|&v| v as f32 / 255.0).collect(),
        }
    }

    /// Back to 8-bit, clamping to `0..=1` first.
    pub fn to_luma(&self) -> GrayImage {
        let raw = self
            .data
            .iter()
            .map(|&v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
            .collect();
        GrayImage::from_raw(self.width as u32, self.height as u32, raw)
            .expect("buffer length matches dimensions")
    }

    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The value at `(x, y)`.
    #[inline]
    pub fn get(&self, x: usize, y: usize) -> f32 {
        self.data[y * self.width + x]
    }

    /// The value at signed `(x, y)` with coordinates clamped to the border
    /// (replicate padding, as OpenCV's `BORDER_REPLICATE`).
    #[inline]
    pub fn get_clamped(&self, x: isize, y: isize) -> f32 {
        let x = x.clamp(0, self.width as isize - 1) as usize;
        let y = y.clamp(0, self.height as isize - 1) as usize;
        self.data[y * self.width + x]
    }

    /// The bilinear interpolation at `(x, y)`, pixel centres at whole
    /// coordinates, the border replicated beyond the image, which must not
    /// be empty. Cost: four reads.
    pub fn sample(&self, x: f32, y: f32) -> f32 {
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (xi, yi) = (x0 as isize, y0 as isize);
        let at = |dx: isize, dy: isize| self.get_clamped(xi + dx, yi + dy);
        let top = at(0, 0) + fx * (at(1, 0) - at(0, 0));
        let bottom = at(0, 1) + fx * (at(1, 1) - at(0, 1));
        top + fy * (bottom - top)
    }

    /// Sets the value at `(x, y)`.
    #[inline]
    pub fn set(&mut self, x: usize, y: usize, v: f32) {
        self.data[y * self.width + x] = v;
    }

    /// The values, row-major.
    pub fn as_slice(&self) -> &[f32] {
        &self.data
    }

    /// The values, row-major, mutable.
    pub fn as_mut_slice(&mut self) -> &mut [f32] {
        &mut self.data
    }

    /// The largest absolute value, or 0 for an empty image.
    pub fn max_abs(&self) -> f32 {
        self.data.iter().fold(0.0f32, |m, &v| m.max(v.abs()))
    }
}
