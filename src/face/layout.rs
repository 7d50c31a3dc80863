//! Placing the five windows from a face box, and refining the eye windows
//! from the photo.

use image::GrayImage;

use super::{rect_clipped, Layout, Rect, Window, WindowName};

/// Window placement as fractions of the face box: `(name, x, y, w, h)`,
/// where `x, y` are the window's top-left corner relative to the box's
/// corner, and everything is in units of the box's width (x, w) and height
/// (y, h). Calibrated on the SeetaFace box, which runs from about the
/// eyebrows to the chin and from cheek to cheek.
const FRACTIONS: [(WindowName, f32, f32, f32, f32); 5] = [
    (WindowName::LE, 0.50, 0.20, 0.44, 0.30),
    (WindowName::RE, 0.06, 0.20, 0.44, 0.30),
    (WindowName::LC, 0.58, 0.50, 0.38, 0.34),
    (WindowName::RC, 0.04, 0.50, 0.38, 0.34),
    (WindowName::FH, 0.14, -0.08, 0.72, 0.28),
];

/// The eye centre assumed by [`FRACTIONS`], relative to the face box: the
/// windows above put the eyes at `(0.28 | 0.72, 0.35)`.
const EYE_Y: f32 = 0.35;
const EYE_DX: f32 = 0.22;

/// The distance between the eyes' centres that the face box assumes, as a
/// fraction of its width.
pub const EYE_SPACING: f32 = 2.0 * EYE_DX;

/// Places the five windows as fixed fractions of `face`, clipped to a
/// `width × height` photo. Cost: constant.
pub fn layout_from_face(face: Rect, width: u32, height: u32) -> Layout {
    let windows = FRACTIONS
        .iter()
        .map(|&(name, fx, fy, fw, fh)| Window {
            name,
            rect: rect_clipped(
                face.x as f32 + fx * face.w as f32,
                face.y as f32 + fy * face.h as f32,
                fw * face.w as f32,
                fh * face.h as f32,
                width,
                height,
            ),
        })
        .collect();
    Layout {
        width,
        height,
        face,
        windows,
    }
}

/// Moves the two eye windows onto the eyes: the darkest blob of each half of
/// the face's eye band, where "darkest" is the contrast of a small box
/// against the box three times its size around it, so that dark hair or a
/// dark background (dark, but with dark surroundings) does not win over an
/// eye (dark, in light skin). The search is confined to where the face box
/// says the eyes are: a window moves by at most 8 % of the face width and
/// height. Cost: O(face box pixels).
pub fn refine_eyes(layout: &Layout, luma: &GrayImage) -> Layout {
    let face = layout.face;
    let (fw, fh) = (face.w as f32, face.h as f32);
    let mut out = layout.clone();
    // About a third of an eye's width: iris and lashes become one blob.
    let radius = ((fw * 0.04).round() as i64).max(1);
    for (name, cx) in [
        (WindowName::LE, 0.5 + EYE_DX),
        (WindowName::RE, 0.5 - EYE_DX),
    ] {
        let ex = face.x as f32 + cx * fw;
        let ey = face.y as f32 + EYE_Y * fh;
        let Some((bx, by)) = darkest_blob(luma, ex, ey, 0.08 * fw, 0.08 * fh, radius) else {
            continue;
        };
        if let Some(win) = out.windows.iter_mut().find(|w| w.name == name) {
            let r = win.rect;
            win.rect = rect_clipped(
                r.x as f32 + (bx - ex),
                r.y as f32 + (by - ey),
                r.w as f32,
                r.h as f32,
                layout.width,
                layout.height,
            );
        }
    }
    out
}

/// The centre of the most contrasted dark blob within `±max_dx, ±max_dy` of
/// `(cx, cy)`: the point minimising mean(box of `radius`) − mean(box of
/// `3 × radius`), by a summed-area table. `None` when the area is empty.
fn darkest_blob(
    luma: &GrayImage,
    cx: f32,
    cy: f32,
    max_dx: f32,
    max_dy: f32,
    radius: i64,
) -> Option<(f32, f32)> {
    let (w, h) = (luma.width() as i64, luma.height() as i64);
    let outer = 3 * radius;
    let sx0 = ((cx - max_dx).round() as i64).max(0);
    let sx1 = ((cx + max_dx).round() as i64).min(w - 1);
    let sy0 = ((cy - max_dy).round() as i64).max(0);
    let sy1 = ((cy + max_dy).round() as i64).min(h - 1);
    if sx0 > sx1 || sy0 > sy1 {
        return None;
    }
    let (x0, x1) = ((sx0 - outer).max(0), (sx1 + outer).min(w - 1));
    let (y0, y1) = ((sy0 - outer).max(0), (sy1 + outer).min(h - 1));
    let sw = (x1 - x0 + 2) as usize;
    let sh = (y1 - y0 + 2) as usize;
    let mut sat = vec![0u64; sw * sh];
    for y in 0..sh - 1 {
        let mut row = 0u64;
        for x in 0..sw - 1 {
            row += luma
                .get_pixel((x0 + x as i64) as u32, (y0 + y as i64) as u32)
                .0[0] as u64;
            sat[(y + 1) * sw + x + 1] = sat[y * sw + x + 1] + row;
        }
    }
    let mean = |x: i64, y: i64, r: i64| {
        let (ax, bx) = (
            ((x - r).max(x0) - x0) as usize,
            ((x + r).min(x1) - x0 + 1) as usize,
        );
        let (ay, by) = (
            ((y - r).max(y0) - y0) as usize,
            ((y + r).min(y1) - y0 + 1) as usize,
        );
        let sum = sat[by * sw + bx] + sat[ay * sw + ax] - sat[ay * sw + bx] - sat[by * sw + ax];
        sum as f64 / ((bx - ax) * (by - ay)) as f64
    };
    let mut best: Option<(f64, i64, i64)> = None;
    for y in sy0..=sy1 {
        for x in sx0..=sx1 {
            let score = mean(x, y, radius) - mean(x, y, outer);
            if best.is_none_or(|(m, _, _)| score < m) {
                best = Some((score, x, y));
            }
        }
    }
    best.map(|(_, x, y)| (x as f32, y as f32))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_lie_inside_the_photo() {
        let face = Rect {
            x: 2,
            y: 1,
            w: 60,
            h: 70,
        };
        let l = layout_from_face(face, 64, 64);
        assert_eq!(l.windows.len(), 5);
        for w in &l.windows {
            assert!(w.rect.fits_in(64, 64), "{:?}", w);
        }
        // The subject's left eye is on the right of the photo.
        let le = l.window(WindowName::LE).unwrap().rect;
        let re = l.window(WindowName::RE).unwrap().rect;
        assert!(le.x > re.x);
    }

    #[test]
    fn eye_windows_move_onto_dark_blobs() {
        let face = Rect {
            x: 20,
            y: 20,
            w: 100,
            h: 100,
        };
        // Eyes drawn 6 px right of and 4 px below where the box expects them.
        let eyes = [
            (20.0 + 72.0 + 6.0, 20.0 + 35.0 + 4.0),
            (20.0 + 28.0 + 6.0, 20.0 + 35.0 + 4.0),
        ];
        // Smooth blobs, so the darkest point is unique.
        let luma = GrayImage::from_fn(140, 140, |x, y| {
            let dark: f32 = eyes
                .iter()
                .map(|&(ex, ey)| {
                    let d2 = (x as f32 - ex).powi(2) + (y as f32 - ey).powi(2);
                    (-d2 / 18.0).exp()
                })
                .sum();
            image::Luma([(200.0 - 180.0 * dark).round() as u8])
        });
        let l = layout_from_face(face, 140, 140);
        let r = refine_eyes(&l, &luma);
        for name in [WindowName::LE, WindowName::RE] {
            let (a, b) = (l.window(name).unwrap().rect, r.window(name).unwrap().rect);
            assert_eq!(
                (b.x as i32 - a.x as i32, b.y as i32 - a.y as i32),
                (6, 4),
                "{name:?}"
            );
        }
    }
}
