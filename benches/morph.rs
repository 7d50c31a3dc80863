//! The morph's heavy steps on a 1024×1024 photo, for comparison with the
//! peers (`shared/peers/bench_peers.py IMAGE --size 1024 --only edt_ft,gif`):
//! the exact Euclidean feature transform of a mask of the 5 % of pixels with
//! the largest Sobel gradient (the peers' `[grad]` mask), the correspondences
//! between two such masks, and encoding 61 frames of the Otsu bitmap, rolled
//! by i pixels, into an animated GIF. Report ratios from one run of both.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use image::imageops::{resize, FilterType};

use linemorph::morph::correspondences;
use linemorph::raster::dt::{feature_transform, feature_transform_metric, Metric};
use linemorph::raster::edges::Gradient;
use linemorph::raster::luma::luma;
use linemorph::raster::otsu::{histogram, otsu_threshold, two_tone};
use linemorph::raster::{Bitmap, GrayF};
use linemorph::render::gif::{GifSink, Repeat};

fn photo_luma() -> image::GrayImage {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/samples/grace_hopper.jpg");
    let rgb = image::open(path).expect("bundled sample").to_rgb8();
    luma(&resize(&rgb, 1024, 1024, FilterType::CatmullRom))
}

/// The `fraction` of pixels with the largest gradient magnitude.
fn gradient_mask(g: &GrayF, fraction: f64) -> Bitmap {
    let mag = Gradient::sobel(g).magnitude();
    let mut sorted: Vec<f32> = mag.as_slice().to_vec();
    sorted.sort_by(|a, b| b.total_cmp(a));
    let cut = sorted[((sorted.len() as f64 * fraction) as usize).min(sorted.len() - 1)];
    Bitmap::from_fn(g.width(), g.height(), |x, y| mag.get(x, y) > cut)
}

fn bench(c: &mut Criterion) {
    let y = photo_luma();
    let g = GrayF::from_luma(&y);
    let mask = gradient_mask(&g, 0.05);
    let shifted = Bitmap::from_fn(1024, 1024, |x, yy| {
        mask.get((x + 7) % 1024, (yy + 5) % 1024)
    });
    let ink = two_tone(&y, otsu_threshold(&histogram(&y, None)));

    let mut group = c.benchmark_group("morph-1024");
    group.sample_size(10);
    group.bench_function("edt+ft l2 [grad]", |b| {
        b.iter(|| feature_transform(black_box(&mask)))
    });
    group.bench_function("edt+ft l1 [grad]", |b| {
        b.iter(|| feature_transform_metric(black_box(&mask), Metric::L1))
    });
    group.bench_function("correspondences [grad]", |b| {
        b.iter(|| correspondences(black_box(&mask), &shifted, Metric::L2))
    });
    group.bench_function("gif 61 frames [otsu]", |b| {
        b.iter(|| {
            let mut sink =
                GifSink::new(Vec::new(), 1024, 1024, [255; 3], [0; 3], 30.0, Repeat::Loop)
                    .expect("valid gif");
            for i in 0..61 {
                let frame = Bitmap::from_fn(1024, 1024, |x, yy| ink.get((x + i) % 1024, yy));
                sink.push_bitmap(&frame).expect("encodes");
            }
            sink.finish().expect("finishes")
        })
    });
    group.finish();
}

/// Two expressions of one face, upscaled to 1024 px wide as a user's photos
/// would be.
fn expression(name: &str) -> linemorph::Portrait {
    let path = format!("{}/samples/{name}", env!("CARGO_MANIFEST_DIR"));
    let rgb = image::open(path).expect("bundled sample").to_rgb8();
    linemorph::Portrait::from_photo(&resize(&rgb, 1024, 576, FilterType::CatmullRom))
}

/// The frames of a whole animation, once the portraits are analysed: 61
/// frames of 1024×576 to a GIF, with strokes moving and with pixels
/// moving (the paper's mode); compare with `shared/peers/ref_morph.py`.
fn frames(c: &mut Criterion) {
    use linemorph::{Animation, AnimationOptions, MorphMode, Shade};
    let keys = [expression("woman_crying.png"), expression("woman_smile.png")];
    let style = linemorph::style::Style::default();
    let mut group = c.benchmark_group("animation-1024");
    group.sample_size(10);
    for (name, mode) in [
        ("61 frames strokes -> gif", MorphMode::Strokes),
        ("61 frames pixels -> gif", MorphMode::Pixels(Shade::Bilevel)),
    ] {
        let opts = AnimationOptions {
            mode,
            ..AnimationOptions::default()
        };
        let anim = Animation::from_portraits(&keys, &style, opts, true).expect("animates");
        group.bench_function(name, |b| {
            b.iter(|| anim.gif(Vec::new(), &mut |_| {}).expect("encodes"))
        });
    }
    group.finish();
}

criterion_group!(benches, bench, frames);
criterion_main!(benches);
