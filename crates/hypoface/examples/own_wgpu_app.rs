//! An app that owns its wgpu device: it opens the device itself, then deforms and draws a speaking face on it with
//! the library's WGSL kernels and renderer. Where a display exists (X11, or XWayland) it presents every frame in a
//! winit window of its own and closes when the sentence ends; without one (or with `--headless`) it reads the frames
//! back and counts the pixels the speech changes.
//!
//! `cargo run --release -p hypoface --example own_wgpu_app [-- --headless]`
use std::sync::Arc;

use hypoface::gpu::{COLOR_FORMAT, FaceRenderer, GpuDeformer, RenderCamera, RenderTarget};
use hypoface::{Face, Performance, SpeakSettings, wgpu};
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::window::{Window, WindowId};

type BoxError = Box<dyn std::error::Error>;

const SIZE: (u32, u32) = (320, 320);

fn camera() -> RenderCamera {
    RenderCamera {
        yaw_deg: 0.0,
        target: glam::Vec3::new(0.0, -60.0, 60.0),
        distance: 260.0,
        fov_deg: 24.0,
    }
}

fn main() -> Result<(), BoxError> {
    let face = Face::default_head()?;
    // Speech alone (no blinks, nods or gaze), so what changes on screen is the mouth.
    let settings = SpeakSettings {
        behaviour: false,
        ..SpeakSettings::default()
    };
    let performance = Performance::speak("Hello, world.", &settings, &face.geometry)?;
    let display = ["DISPLAY", "WAYLAND_DISPLAY"]
        .iter()
        .any(|v| std::env::var_os(v).is_some());
    if display && !std::env::args().any(|a| a == "--headless") {
        windowed(face, performance)
    } else {
        headless(&face, &performance)
    }
}

/// The app's own device: any adapter that can draw to `surface` (a GPU, or lavapipe where there is none).
fn device(
    instance: &wgpu::Instance,
    surface: Option<&wgpu::Surface>,
) -> Result<(wgpu::Adapter, wgpu::Device, wgpu::Queue), BoxError> {
    let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        compatible_surface: surface,
        ..Default::default()
    }))?;
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        required_limits: adapter.limits(),
        ..Default::default()
    }))?;
    Ok((adapter, device, queue))
}

fn headless(face: &Face, performance: &Performance) -> Result<(), BoxError> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle());
    let (adapter, device, queue) = device(&instance, None)?;
    let deformer = face.gpu_deformer(&device)?;
    let mut renderer = face.gpu_renderer(&device, RenderTarget::offscreen(SIZE))?;
    renderer.set_camera(&queue, &camera());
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
        SIZE.0 * SIZE.1
    );
    if most_changed == 0 {
        return Err("the face did not move on screen".into());
    }
    Ok(())
}

/// What the window draws with.
struct Gpu {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    adapter: wgpu::Adapter,
    device: wgpu::Device,
    queue: wgpu::Queue,
    deformer: GpuDeformer,
    renderer: FaceRenderer,
    size: (u32, u32),
}

struct App {
    face: Face,
    performance: Performance,
    gpu: Option<Gpu>,
    presented: usize,
    error: Option<BoxError>,
}

fn windowed(face: Face, performance: Performance) -> Result<(), BoxError> {
    let event_loop = EventLoop::new()?;
    let mut app = App {
        face,
        performance,
        gpu: None,
        presented: 0,
        error: None,
    };
    event_loop.run_app(&mut app)?;
    if let Some(e) = app.error {
        return Err(e);
    }
    let g = app.gpu.as_ref().ok_or("the window never opened")?;
    println!(
        "{} frames presented in a {}x{} window on {} ({:?})",
        app.presented,
        g.size.0,
        g.size.1,
        g.adapter.get_info().name,
        g.adapter.get_info().backend
    );
    if app.presented != app.performance.stream.frames.len() {
        return Err("not every frame was presented".into());
    }
    Ok(())
}

impl App {
    fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<Gpu, BoxError> {
        let attributes = Window::default_attributes()
            .with_title("hypoface: own wgpu app")
            .with_inner_size(winit::dpi::PhysicalSize::new(SIZE.0, SIZE.1))
            .with_resizable(false);
        let window = Arc::new(event_loop.create_window(attributes)?);
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle());
        let surface = instance.create_surface(window.clone())?;
        let (adapter, device, queue) = device(&instance, Some(&surface))?;
        let size = (window.inner_size().width.max(1), window.inner_size().height.max(1));
        // The face renderer draws into its own target, in a format the surface takes (RGBA or BGRA sRGB); each
        // frame is copied into the surface.
        let caps = surface.get_capabilities(&adapter);
        let format = [COLOR_FORMAT, wgpu::TextureFormat::Bgra8UnormSrgb]
            .into_iter()
            .find(|f| caps.formats.contains(f))
            .ok_or_else(|| format!("the window's surface takes no 8-bit sRGB format ({:?})", caps.formats))?;
        if !caps.usages.contains(wgpu::TextureUsages::COPY_DST) {
            return Err("the window's surface takes no copies".into());
        }
        let mut config = surface
            .get_default_config(&adapter, size.0, size.1)
            .ok_or("the adapter cannot present to the window")?;
        config.format = format;
        config.usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_DST;
        surface.configure(&device, &config);
        let deformer = self.face.gpu_deformer(&device)?;
        let target = RenderTarget {
            format,
            ..RenderTarget::offscreen(size)
        };
        let mut renderer = self.face.gpu_renderer(&device, target)?;
        renderer.set_camera(&queue, &camera());
        window.request_redraw();
        Ok(Gpu {
            window,
            surface,
            adapter,
            device,
            queue,
            deformer,
            renderer,
            size,
        })
    }

    /// Deforms and draws the next frame and presents it; true when the sentence is over.
    fn draw(&mut self) -> Result<bool, BoxError> {
        let Some(g) = &self.gpu else { return Ok(false) };
        let Some(frame) = self.performance.stream.frames.get(self.presented) else {
            return Ok(true);
        };
        let output = match g.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            // Not now: try again on the next redraw.
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => {
                g.window.request_redraw();
                return Ok(false);
            }
            other => return Err(format!("the window's surface: {other:?}").into()),
        };
        self.face.pose(frame)?.upload(&g.deformer, &g.queue)?;
        let mut encoder = g
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        g.deformer.encode(&mut encoder);
        g.renderer.encode_draw(&mut encoder, &g.deformer);
        encoder.copy_texture_to_texture(
            g.renderer.color_texture().as_image_copy(),
            output.texture.as_image_copy(),
            wgpu::Extent3d {
                width: g.size.0,
                height: g.size.1,
                depth_or_array_layers: 1,
            },
        );
        g.queue.submit([encoder.finish()]);
        g.window.pre_present_notify();
        g.queue.present(output);
        self.presented += 1;
        g.window.request_redraw();
        Ok(self.presented == self.performance.stream.frames.len())
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gpu.is_some() {
            return;
        }
        match self.open(event_loop) {
            Ok(g) => self.gpu = Some(g),
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::RedrawRequested => match self.draw() {
                Ok(false) => {}
                Ok(true) => event_loop.exit(),
                Err(e) => {
                    self.error = Some(e);
                    event_loop.exit();
                }
            },
            _ => {}
        }
    }
}
