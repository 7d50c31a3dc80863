//! Ordering 20,000 plotter lines (the hatching of a dense portrait is of
//! that order): merging, greedy nearest-neighbour and 2-opt.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};

use linemorph::render::plotter::{order, travel, Order, Polyline};

/// 20,000 short hatch-like strokes at random places and angles on a
/// 1000×1000 sheet, in random order.
fn lines() -> Vec<Polyline> {
    let mut s = 12345u64;
    let mut next = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 33) as f32 / (1u64 << 31) as f32
    };
    (0..20_000)
        .map(|_| {
            let (x, y, a, l) = (
                1000.0 * next(),
                1000.0 * next(),
                std::f32::consts::TAU * next(),
                2.0 + 20.0 * next(),
            );
            vec![[x, y], [x + l * a.cos(), y + l * a.sin()]]
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let input = lines();
    let mut group = c.benchmark_group("plotter-order-20000");
    group.sample_size(10);
    for (name, how) in [
        ("greedy", Order::Greedy),
        ("greedy + 2-opt", Order::Optimized),
    ] {
        let ordered = order(input.clone(), [0.0, 0.0], how);
        let (_, up) = travel(&ordered, [0.0, 0.0]);
        eprintln!(
            "{name}: pen up {up:.0} (as given: {:.0})",
            travel(&input, [0.0, 0.0]).1
        );
        group.bench_function(name, |b| {
            b.iter(|| order(black_box(input.clone()), [0.0, 0.0], how))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
