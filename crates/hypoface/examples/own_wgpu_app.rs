//! An app that owns its wgpu device: it opens the device itself (headless here; a windowed app passes the device of
//! its surface the same way), then deforms and draws a speaking face on it with the library's WGSL kernels and
//! renderer, and reads the frames back.
//!
//! `cargo run --release -p hypoface --example own_wgpu_app`
use hypoface::gpu::{RenderCamera, RenderTarget};
use hypoface::{Face, Performance, SpeakSettings, wgpu};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // The app's own device: any adapter (a GPU, or lavapipe where there is none).
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle());
    let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions::default()))?;
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        required_limits: adapter.limits(),
        ..Default::default()
    }))?;

    let face = Face::default_head()?;
    let deformer = face.gpu_deformer(&device)?;
    let mut renderer = face.gpu_renderer(&device, RenderTarget::offscreen((320, 320)))?;
    renderer.set_camera(
        &queue,
        &RenderCamera {
            yaw_deg: 0.0,
            target: glam::Vec3::new(0.0, -60.0, 60.0),
            distance: 260.0,
            fov_deg: 24.0,
        },
    );
    // Speech alone (no blinks, nods or gaze), so what changes on screen is the mouth.
    let settings = SpeakSettings {
        behaviour: false,
        ..SpeakSettings::default()
    };
    let performance = Performance::speak("Hello, world.", &settings, &face.geometry)?;
    let neutral = face.neutral_pose()?;
    let still = renderer.frame_rgb(&device, &queue, &deformer, &neutral.points, &neutral.rigid)?;
    let mut most_changed = 0usize;
    for frame in &performance.stream.frames {
        let pose = face.pose(frame)?;
        let pixels = renderer.frame_rgb(&device, &queue, &deformer, &pose.points, &pose.rigid)?;
        let changed = pixels.chunks(3).zip(still.chunks(3)).filter(|(a, b)| a != b).count();
        most_changed = most_changed.max(changed);
    }
    println!(
        "{} frames drawn on {} ({:?}); at most {most_changed} of {} pixels differ from the neutral face",
        performance.stream.frames.len(),
        adapter.get_info().name,
        adapter.get_info().backend,
        320 * 320
    );
    if most_changed == 0 {
        return Err("the face did not move on screen".into());
    }
    Ok(())
}
