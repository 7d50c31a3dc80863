//! Outline tracing of 1024×1024 two-tone images: a blobby one, as a
//! portrait's two-tone illustration is, with and without the `min_area`
//! clean-up; and a checkerboard, the worst case, where every paper pixel
//! inside is a hole of its own (half a million contours).

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};

use linemorph::lines::outline::trace_outlines;
use linemorph::raster::Bitmap;

/// A blobby two-tone image: thresholded bilinear value noise of two octaves
/// (cells of `cell` and `cell / 4` pixels), from a xorshift generator so
/// every run traces the same image.
fn blobby(w: usize, h: usize, cell: usize, seed: u64) -> Bitmap {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 40) as f32 / (1u64 << 24) as f32
    };
    let mut octave = |cell: usize| {
        let (gw, gh) = (w / cell + 2, h / cell + 2);
        let grid: Vec<f32> = (0..gw * gh).map(|_| next()).collect();
        move |x: usize, y: usize| {
            let (fx, fy) = (x as f32 / cell as f32, y as f32 / cell as f32);
            let (ix, iy) = (fx as usize, fy as usize);
            let (tx, ty) = (fx - ix as f32, fy - iy as f32);
            let g = |i: usize, j: usize| grid[j * gw + i];
            let top = g(ix, iy) * (1.0 - tx) + g(ix + 1, iy) * tx;
            let bot = g(ix, iy + 1) * (1.0 - tx) + g(ix + 1, iy + 1) * tx;
            top * (1.0 - ty) + bot * ty
        }
    };
    let coarse = octave(cell.max(1));
    let fine = octave((cell / 4).max(1));
    Bitmap::from_fn(w, h, |x, y| coarse(x, y) + 0.3 * fine(x, y) > 0.65)
}

fn bench(c: &mut Criterion) {
    let blobs = blobby(1024, 1024, 48, 7);
    let checkerboard = Bitmap::from_fn(1024, 1024, |x, y| (x + y) % 2 == 0);
    let mut group = c.benchmark_group("outline-1024");
    group.sample_size(10);
    for min_area in [0, 4] {
        group.bench_function(format!("blobby, min_area {min_area}"), |b| {
            b.iter(|| trace_outlines(black_box(&blobs), min_area))
        });
    }
    group.bench_function("checkerboard", |b| {
        b.iter(|| trace_outlines(black_box(&checkerboard), 0))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
