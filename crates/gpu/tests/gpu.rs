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

/// The synthetic head's triangles (the scene's grid, without its teeth arch).
fn synthetic_triangles() -> hypoface_core::SyntheticHead {
    hypoface_core::synthetic_head(&hypoface_core::SyntheticHeadOptions {
        vertices: 4_000,
        ..Default::default()
    })
}

/// The 4 000-vertex synthetic scene, its GPU deformer, and a renderer of `size` drawing its head in one skin colour
/// with gloss `gloss`.
fn synthetic_renderer(
    gpu: &HeadlessGpu,
    gloss: f32,
    size: (u32, u32),
) -> (hypoface_gpu::Scene, GpuDeformer, hypoface_gpu::FaceRenderer) {
    let s = scene(4_000, 0).unwrap();
    let b = s.deformer.binding();
    let d = GpuDeformer::new(&gpu.device, b, &s.rings, s.points.len(), 1).unwrap();
    let colors = vec![[0.8f32, 0.55, 0.42, gloss]; b.records.len()];
    let r = hypoface_gpu::FaceRenderer::new(&gpu.device, &colors, &synthetic_triangles().triangles, size).unwrap();
    (s, d, r)
}

#[test]
fn the_face_renderer_draws_the_deformed_mesh_offscreen() {
    let Some(gpu) = gpu() else { return };
    let (s, d, mut r) = synthetic_renderer(&gpu, 1.0, (160, 120));
    let b = s.deformer.binding();
    let head = synthetic_triangles();
    let colors = vec![[0.8f32, 0.55, 0.42, 1.0]; b.records.len()];
    let cam = hypoface_gpu::RenderCamera {
        yaw_deg: 0.0,
        target: hypoface_core::Vec3::new(0.0, 0.0, 0.0),
        distance: 600.0,
        fov_deg: 30.0,
    };
    r.set_camera(&gpu.queue, &cam);
    let rgb = r.frame_rgb(&gpu.device, &gpu.queue, &d, &s.points, &[]).unwrap();
    assert_eq!(rgb.len(), 160 * 120 * 3);
    let px = |x: usize, y: usize| &rgb[(y * 160 + x) * 3..(y * 160 + x) * 3 + 3];
    // The face covers the centre; the corner shows the background.
    assert_ne!(px(80, 60), px(0, 0), "nothing drawn");
    assert!(px(80, 60)[0] > 100, "{:?}", px(80, 60));
    assert!(FaceRendererSize::bad(&gpu));

    // The window's target: 4x MSAA resolved into a texture with an Rgba8Unorm view for egui. Same picture, smoother
    // edges; resizing keeps the camera.
    let mut w = hypoface_gpu::FaceRenderer::with_target(
        &gpu.device,
        &colors,
        &head.triangles,
        hypoface_gpu::RenderTarget {
            size: (80, 60),
            sample_count: 4,
            display: true,
            format: hypoface_gpu::COLOR_FORMAT,
        },
    )
    .unwrap();
    assert!(w.display_view().is_some());
    assert!(r.display_view().is_none());
    w.set_camera(&gpu.queue, &cam);
    w.resize(&gpu.device, &gpu.queue, (160, 120)).unwrap();
    assert_eq!(w.size(), (160, 120));
    let msaa = w.frame_rgb(&gpu.device, &gpu.queue, &d, &s.points, &[]).unwrap();
    assert_eq!(msaa.len(), rgb.len());
    let mean_diff = rgb.iter().zip(&msaa).map(|(a, b)| a.abs_diff(*b) as f64).sum::<f64>() / rgb.len() as f64;
    assert!(mean_diff < 4.0, "MSAA picture differs from the plain one: {mean_diff}");
    // Edges differ (anti-aliased), interiors do not.
    assert_eq!(&msaa[(60 * 160 + 80) * 3..(60 * 160 + 80) * 3 + 3], px(80, 60));
    assert!(rgb != msaa, "MSAA changed nothing");
    let bad_samples = hypoface_gpu::RenderTarget {
        size: (8, 8),
        sample_count: 3,
        ..hypoface_gpu::RenderTarget::offscreen((8, 8))
    };
    assert!(hypoface_gpu::FaceRenderer::with_target(&gpu.device, &colors, &head.triangles, bad_samples).is_err());
    // A BGRA target (what X11 swapchains take) draws the same picture, its bytes in BGRA order; formats that are not
    // 8-bit sRGB, and BGRA for egui's display view, are refused.
    let bgra = hypoface_gpu::RenderTarget {
        format: wgpu::TextureFormat::Bgra8UnormSrgb,
        ..hypoface_gpu::RenderTarget::offscreen((160, 120))
    };
    let mut b = hypoface_gpu::FaceRenderer::with_target(&gpu.device, &colors, &head.triangles, bgra).unwrap();
    b.set_camera(&gpu.queue, &cam);
    let swapped = b.frame_rgb(&gpu.device, &gpu.queue, &d, &s.points, &[]).unwrap();
    let plain = r.frame_rgb(&gpu.device, &gpu.queue, &d, &s.points, &[]).unwrap();
    assert_eq!(swapped.len(), plain.len());
    assert!(
        swapped
            .chunks(3)
            .zip(plain.chunks(3))
            .all(|(x, y)| (x[0], x[1], x[2]) == (y[2], y[1], y[0]))
    );
    for bad in [
        hypoface_gpu::RenderTarget {
            format: wgpu::TextureFormat::Rgba16Float,
            ..hypoface_gpu::RenderTarget::offscreen((8, 8))
        },
        hypoface_gpu::RenderTarget { display: true, ..bgra },
    ] {
        assert!(hypoface_gpu::FaceRenderer::with_target(&gpu.device, &colors, &head.triangles, bad).is_err());
    }
}

struct FaceRendererSize;
impl FaceRendererSize {
    fn bad(gpu: &HeadlessGpu) -> bool {
        hypoface_gpu::FaceRenderer::new(&gpu.device, &[[1.0; 4]], &[[0, 0, 0]], (0, 10)).is_err()
    }
}

#[test]
fn culling_the_default_heads_skin_changes_no_pixel() {
    let Some(gpu) = gpu() else { return };
    let rig = hypoface_head_gen::HeadRig::default_head().unwrap();
    let tris = rig.head.mesh.all_triangles();
    let rings = hypoface_core::VertexRings::from_triangles(rig.head.mesh.positions.len(), &tris).unwrap();
    let d = GpuDeformer::new(&gpu.device, &rig.binding, &rings, rig.head.net.points.len(), 4).unwrap();
    let materials = rig.head.materials();
    let size = (320, 240);
    let mut two_sided = hypoface_gpu::FaceRenderer::new(&gpu.device, &materials, &tris, size).unwrap();
    let mut culled = hypoface_gpu::FaceRenderer::new(&gpu.device, &materials, &tris, size).unwrap();
    let skin = rig.head.skin_triangles();
    assert!(skin > tris.len() / 2 && skin < tris.len(), "{skin} of {}", tris.len());
    culled.set_closed_triangles(skin);
    // Neutral and a wide-open mouth (jaw down, lips apart), from the front, three-quarter, side and behind.
    let mut open = fap_codec::FapFrame::new();
    for (fap, v) in [(3u8, 600.0f32), (4, 150.0), (5, -150.0)] {
        open.set(fap_codec::FapId::new(fap).unwrap(), v).unwrap();
    }
    for frame in [fap_codec::FapFrame::new(), open] {
        let (points, rigid) = rig.pose(&frame).unwrap();
        for yaw_deg in [0.0, 35.0, 90.0, 180.0] {
            let cam = hypoface_gpu::RenderCamera {
                yaw_deg,
                target: hypoface_core::Vec3::new(0.0, -25.0, 30.0),
                distance: 620.0,
                fov_deg: 30.0,
            };
            two_sided.set_camera(&gpu.queue, &cam);
            culled.set_camera(&gpu.queue, &cam);
            let a = two_sided
                .frame_rgb(&gpu.device, &gpu.queue, &d, &points, &rigid)
                .unwrap();
            let b = culled.frame_rgb(&gpu.device, &gpu.queue, &d, &points, &rigid).unwrap();
            let differing = a.chunks(3).zip(b.chunks(3)).filter(|(p, q)| p != q).count();
            // A pixel or two may flip where a skin triangle is seen edge-on.
            assert!(
                differing <= 4,
                "yaw {yaw_deg}: {differing} pixels differ with the skin culled"
            );
        }
    }
}

#[test]
fn frames_in_flight_come_back_in_order_and_match_one_at_a_time() {
    let Some(gpu) = gpu() else { return };
    let (s, d, mut r) = synthetic_renderer(&gpu, 0.2, (96, 72));
    r.set_camera(
        &gpu.queue,
        &hypoface_gpu::RenderCamera {
            yaw_deg: 20.0,
            target: hypoface_core::Vec3::ZERO,
            distance: 600.0,
            fov_deg: 30.0,
        },
    );
    // Two poses: the neutral points and the same points pushed 30 units sideways.
    let moved: Vec<_> = s
        .points
        .iter()
        .map(|p| *p + hypoface_core::Vec3::new(30.0, 0.0, 0.0))
        .collect();
    let one_a = r.frame_rgb(&gpu.device, &gpu.queue, &d, &s.points, &[]).unwrap();
    let one_b = r.frame_rgb(&gpu.device, &gpu.queue, &d, &moved, &[]).unwrap();
    assert_ne!(one_a, one_b, "the poses draw the same picture");
    r.submit_frame(&gpu.device, &gpu.queue, &d, &s.points, &[]).unwrap();
    r.submit_frame(&gpu.device, &gpu.queue, &d, &moved, &[]).unwrap();
    assert_eq!(r.frames_in_flight(), hypoface_gpu::FRAMES_IN_FLIGHT);
    assert!(r.submit_frame(&gpu.device, &gpu.queue, &d, &s.points, &[]).is_err());
    let rgb = |rgba: &[u8]| -> Vec<u8> { rgba.chunks(4).flat_map(|p| [p[0], p[1], p[2]]).collect() };
    let mut px = Vec::new();
    assert!(r.read_frame_rgba(&gpu.device, &mut px).unwrap());
    assert_eq!(rgb(&px), one_a);
    assert!(px.chunks(4).all(|p| p[3] == 255));
    assert!(r.read_frame_rgba(&gpu.device, &mut px).unwrap());
    assert_eq!(rgb(&px), one_b);
    assert!(!r.read_frame_rgba(&gpu.device, &mut px).unwrap());
}

#[test]
fn vertices_deformed_on_the_cpu_upload_into_the_vertex_buffer() {
    let Some(gpu) = gpu() else { return };
    let s = scene(3_000, 0).unwrap();
    let b = s.deformer.binding();
    let d = GpuDeformer::new(&gpu.device, b, &s.rings, s.points.len(), 0).unwrap();
    let mut cpu = vec![hypoface_core::MeshVertex::default(); b.records.len()];
    for (k, v) in cpu.iter_mut().enumerate() {
        v.position = [k as f32, 1.0, -2.5];
        v.normal = [0.0, 0.0, 1.0];
    }
    d.upload_vertices(&gpu.queue, &cpu).unwrap();
    assert_eq!(d.read_vertices(&gpu.device, &gpu.queue).unwrap(), cpu);
    assert!(d.upload_vertices(&gpu.queue, &cpu[1..]).is_err());
}
