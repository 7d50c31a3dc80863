//! The portrait analysis on a 1024×1024 photo, whole and step by step, for
//! comparison with the peers (`shared/peers/bench_peers.py IMAGE --size
//! 1024`, which resizes the same way and times OpenCV and scikit-image on
//! the same steps). Report ratios from one run of both, never absolute times.
//!
//! The coherent-lines steps (ETF, FDoG) are timed on one core, in a rayon
//! pool of one thread, as the peers run; the whole analysis uses every
//! core, as the program does.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use image::imageops::{resize, FilterType};

use linemorph::face::{detect_face, layout_from_face, refine_eyes};
use linemorph::portrait::{analyze, AnalysisOptions};
use linemorph::raster::edges::{canny, log_edges, EdgeParams};
use linemorph::raster::flow::{flow_dog, tangent_flow, FdogParams, FlowParams};
use linemorph::raster::luma::{luma, redness};
use linemorph::raster::otsu::{histogram, otsu_threshold, two_tone};
use linemorph::raster::thin::thin;
use linemorph::raster::GrayF;

fn photo() -> image::RgbImage {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/samples/grace_hopper.jpg");
    let rgb = image::open(path).expect("bundled sample").to_rgb8();
    resize(&rgb, 1024, 1024, FilterType::CatmullRom)
}

fn bench(c: &mut Criterion) {
    let rgb = photo();
    let y = luma(&rgb);
    let red = redness(&rgb);
    let face = detect_face(&y).expect("a face in the sample");
    let layout = refine_eyes(&layout_from_face(face, 1024, 1024), &y);
    let opts = AnalysisOptions::default();
    let p = EdgeParams::default();
    let g = GrayF::from_luma(&y);
    let t = otsu_threshold(&histogram(&y, None));
    let canny_edges = canny(&g, p.canny_sigma, p.canny_low, p.canny_high);
    let ink = two_tone(&y, t);

    let mut group = c.benchmark_group("analysis-1024");
    group.sample_size(10);
    group.bench_function("whole analysis (layout given)", |b| {
        b.iter(|| analyze(black_box(&y), Some(&red), &layout, &opts))
    });
    group.bench_function("face detection", |b| b.iter(|| detect_face(black_box(&y))));
    group.bench_function("luma", |b| b.iter(|| luma(black_box(&rgb))));
    group.bench_function("otsu + two-tone", |b| {
        b.iter(|| two_tone(&y, otsu_threshold(&histogram(black_box(&y), None))))
    });
    group.bench_function("canny", |b| {
        b.iter(|| canny(black_box(&g), p.canny_sigma, p.canny_low, p.canny_high))
    });
    group.bench_function("log zero crossings", |b| {
        b.iter(|| log_edges(black_box(&g), 2.0, p.log_slope))
    });
    let one_core = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a pool of one thread");
    let flow = tangent_flow(&g, &FlowParams::default());
    let fdog = FdogParams::default();
    group.bench_function("etf + fdog (one core)", |b| {
        b.iter(|| {
            one_core.install(|| {
                let flow = tangent_flow(black_box(&g), &FlowParams::default());
                flow_dog(&g, &flow, &fdog)
            })
        })
    });
    group.bench_function("etf (one core)", |b| {
        b.iter(|| one_core.install(|| tangent_flow(black_box(&g), &FlowParams::default())))
    });
    group.bench_function("fdog given the etf (one core)", |b| {
        b.iter(|| one_core.install(|| flow_dog(black_box(&g), &flow, &fdog)))
    });
    group.bench_function("thin [canny]", |b| b.iter(|| thin(black_box(&canny_edges))));
    group.bench_function("thin [otsu_fg]", |b| b.iter(|| thin(black_box(&ink))));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
