//! GPU against the CPU twins on a real wgpu device (lavapipe where no GPU exists). Under `CI=true` a missing adapter
//! fails; elsewhere these tests print why they skip.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, reason = "test code")]

use hypoface_gpu::{GpuDeformer, HeadlessGpu, compare, scene};

fn gpu() -> Option<HeadlessGpu> {
    match HeadlessGpu::new() {
        Ok(g) => Some(g),
        Err(e) if std::env::var("CI").as_deref() == Ok("true") => panic!("CI=true and no GPU adapter: {e}"),
        Err(e) => {
            eprintln!("skipping GPU test: {e}");
            None
        }
    }
}

#[test]
fn gpu_matches_cpu_per_vertex_over_many_frames() {
    let Some(gpu) = gpu() else { return };
    eprintln!("adapter: {} ({:?})", gpu.info.name, gpu.info.backend);
    let mut s = scene(20_000, 0).unwrap();
    let r = compare(&mut s, &gpu, 40).unwrap();
    assert!(r.max_rel_err < 1e-5, "{r:?}");
    assert!(r.max_normal_err < 1e-3, "{r:?}");
}

#[test]
fn one_million_vertices() {
    let Some(gpu) = gpu() else { return };
    let mut s = scene(20_000, 1_000_000).unwrap();
    let r = compare(&mut s, &gpu, 1).unwrap();
    assert!(r.vertices >= 1_000_000);
    assert!(r.max_rel_err < 1e-5, "{r:?}");
}

#[test]
fn ten_million_vertices_split_across_bindings() {
    let Some(gpu) = gpu() else { return };
    let mut s = scene(20_000, 10_000_000).unwrap();
    let r = compare(&mut s, &gpu, 1).unwrap();
    assert!(r.vertices >= 10_000_000);
    // lavapipe binds at most 128 MiB per storage binding: 10M records (320 MB) need several chunks.
    if gpu.device.limits().max_storage_buffer_binding_size as usize <= 128 << 20 {
        assert!(r.chunks >= 3, "{} chunks", r.chunks);
    }
    assert!(r.max_rel_err < 1e-5, "{r:?}");
}

#[test]
fn devices_on_several_threads() {
    let Some(_) = gpu() else { return };
    let handles: Vec<_> = (0..3)
        .map(|_| {
            std::thread::spawn(|| {
                let gpu = HeadlessGpu::new().unwrap();
                let mut s = scene(3_000, 0).unwrap();
                compare(&mut s, &gpu, 3).unwrap().max_rel_err
            })
        })
        .collect();
    for h in handles {
        assert!(h.join().unwrap() < 1e-5);
    }
}

#[test]
fn bad_updates_are_typed_errors() {
    let Some(gpu) = gpu() else { return };
    let s = scene(2_000, 0).unwrap();
    let d = GpuDeformer::new(&gpu.device, s.deformer.binding(), &s.rings, s.points.len(), 1).unwrap();
    assert!(d.update(&gpu.queue, &s.points[1..], &[]).is_err());
    let mut p = s.points.clone();
    p[0].x = f32::NAN;
    assert!(d.update(&gpu.queue, &p, &[]).is_err());
    let wrong_rings = hypoface_core::VertexRings::default();
    assert!(GpuDeformer::new(&gpu.device, s.deformer.binding(), &wrong_rings, s.points.len(), 1).is_err());
}
