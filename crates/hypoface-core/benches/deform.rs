//! Deformation and binding benchmarks (divan). `cargo bench -p hypoface-core`.
//! The headline numbers (vertices per second, ratio to dense blend shapes) come from `hypoface bench deform`.

#![allow(clippy::expect_used, missing_docs, reason = "benchmark set-up")]

use divan::Bencher;
use hypoface_core::{BindOptions, DeformForm, Deformer, DenseBlendShapes, SyntheticHeadOptions, Vec3, synthetic_head};

fn main() {
    divan::main();
}

fn setup(vertices: usize) -> (Deformer, Vec<Vec3>, usize) {
    let head = synthetic_head(&SyntheticHeadOptions {
        vertices,
        ..Default::default()
    });
    let b = head.bind(&BindOptions::default()).expect("binds");
    let moved = head
        .neutral_points
        .iter()
        .enumerate()
        .map(|(i, p)| *p + Vec3::new((i as f32).sin(), (i as f32).cos(), 0.5) * 3.0)
        .collect();
    let n = head.positions.len();
    (Deformer::new(head.net, b), moved, n)
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool")
}

#[divan::bench(args = [10_000, 100_000, 1_000_000], consts = [1, 2])]
fn deform_direct<const T: usize>(bencher: Bencher, n: usize) {
    let (mut d, moved, n) = setup(n);
    let mut out = vec![Vec3::ZERO; n];
    let pool = pool(T);
    bencher.counter(divan::counter::ItemsCount::new(n)).bench_local(|| {
        pool.install(|| {
            d.deform(
                &moved,
                DeformForm::Direct,
                hypoface_core::Execution::for_threads(T),
                &mut out,
            )
            .expect("deforms")
        })
    });
}

#[divan::bench(args = [10_000, 100_000, 1_000_000], consts = [1, 2])]
fn deform_linear<const T: usize>(bencher: Bencher, n: usize) {
    let (mut d, moved, n) = setup(n);
    let mut out = vec![Vec3::ZERO; n];
    let pool = pool(T);
    bencher.counter(divan::counter::ItemsCount::new(n)).bench_local(|| {
        pool.install(|| {
            d.deform(
                &moved,
                DeformForm::Linear,
                hypoface_core::Execution::for_threads(T),
                &mut out,
            )
            .expect("deforms")
        })
    });
}

#[divan::bench(args = [10_000, 100_000, 1_000_000], consts = [1, 2])]
fn dense_blendshape52<const T: usize>(bencher: Bencher, n: usize) {
    let base = vec![Vec3::ONE; n];
    let targets = (0..52).map(|t| vec![Vec3::splat(t as f32 * 1e-3); n]).collect();
    let bs = DenseBlendShapes { base, targets };
    let w: Vec<f32> = (0..52).map(|t| 0.01 + t as f32 / 52.0).collect();
    let mut out = vec![Vec3::ZERO; n];
    let pool = pool(T);
    bencher
        .counter(divan::counter::ItemsCount::new(n))
        .bench_local(|| pool.install(|| bs.eval(&w, hypoface_core::Execution::for_threads(T), &mut out)));
}

#[divan::bench(sample_count = 5)]
fn bind_100k(bencher: Bencher) {
    let head = synthetic_head(&SyntheticHeadOptions {
        vertices: 100_000,
        ..Default::default()
    });
    bencher.bench_local(|| head.bind(&BindOptions::default()).expect("binds"));
}
