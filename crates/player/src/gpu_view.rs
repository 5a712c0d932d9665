//! The head in the window: one GPU deformer and two renderers (the main 3-D viewport and the side view of the lips).
//! On a GPU they run on eframe's own wgpu device and egui shows their images as native textures, without a copy. On a
//! software rasterizer (lavapipe) egui's wgpu path costs several times its glow path, so the window runs on glow and
//! the head on a device of its own, its pixels read back and uploaded every frame.

use anyhow::Context as _;
use eframe::{egui, egui_wgpu, wgpu};
use hypoface::core::{Execution, MeshVertex, Vec3, VertexRings, vertex_normals};
use hypoface::gpu::{FaceRenderer, GpuDeformer, HeadlessGpu, RenderCamera, RenderTarget};
use hypoface::{Face, Pose};

/// The device the head is deformed and drawn on.
pub enum HeadDevice {
    /// eframe's wgpu device: egui samples the renderers' textures directly.
    Shared(egui_wgpu::RenderState),
    /// A device of the head's own (the window runs on glow): pixels are read back and uploaded.
    Own(Box<HeadlessGpu>),
}

impl HeadDevice {
    fn device(&self) -> &wgpu::Device {
        match self {
            HeadDevice::Shared(rs) => &rs.device,
            HeadDevice::Own(g) => &g.device,
        }
    }

    fn queue(&self) -> &wgpu::Queue {
        match self {
            HeadDevice::Shared(rs) => &rs.queue,
            HeadDevice::Own(g) => &g.queue,
        }
    }

    fn info(&self) -> wgpu::AdapterInfo {
        match self {
            HeadDevice::Shared(rs) => rs.adapter.get_info(),
            HeadDevice::Own(g) => g.info.clone(),
        }
    }
}

/// A renderer and the egui texture showing its image.
pub struct View {
    /// The renderer.
    pub renderer: FaceRenderer,
    /// Its image in egui.
    pub texture: egui::TextureId,
    /// The uploaded image, on a device of the head's own.
    handle: Option<egui::TextureHandle>,
    /// Its camera.
    pub camera: RenderCamera,
}

/// The CPU twins deforming for a software rasterizer, and their buffers.
struct CpuDeform {
    /// The face, deformed on the CPU with the surfaces its pose already carries.
    face: std::sync::Arc<Face>,
    rings: VertexRings,
    positions: Vec<Vec3>,
    vertices: Vec<MeshVertex>,
    /// A second software device for the side view, so that both views rasterize at once (a software rasterizer
    /// processes one device's vertices on one thread).
    side: Option<(HeadDevice, GpuDeformer)>,
}

/// The device the side view is drawn on: the second software device where there is one.
fn side_device<'a>(device: &'a HeadDevice, cpu: Option<&'a CpuDeform>) -> &'a HeadDevice {
    cpu.and_then(|c| c.side.as_ref()).map_or(device, |s| &s.0)
}

/// GPU state of the window.
pub struct GpuView {
    device: HeadDevice,
    deformer: GpuDeformer,
    /// On a device of the head's own that is a software rasterizer: the CPU twins deform (the WGSL kernels take
    /// several times as long there), the device only draws.
    cpu: Option<CpuDeform>,
    /// The main viewport.
    pub main: View,
    /// The side view of the mouth (the paper's Fig. 11).
    pub side: View,
    /// Adapter name and backend.
    pub adapter: String,
    pixels: Vec<u8>,
}

impl View {
    /// `within`: draw only the triangles whose neutral corners all lie inside this box (min, max), for a view that
    /// frames part of the head; `None` draws everything.
    fn new(
        device: &HeadDevice,
        ctx: &egui::Context,
        face: &Face,
        within: Option<(Vec3, Vec3)>,
        size: (u32, u32),
        camera: RenderCamera,
        sample_count: u32,
    ) -> anyhow::Result<View> {
        let shared = matches!(device, HeadDevice::Shared(_));
        // The skin first (drawn with back faces culled), then the rest, as in the full mesh.
        let all = &face.mesh.triangles;
        let skin = face.mesh.closed_triangles;
        let p = &face.mesh.positions;
        let keep = |t: &[u32; 3]| match within {
            None => true,
            Some((lo, hi)) => t.iter().all(|&v| {
                let q = p[v as usize];
                q.cmpge(lo).all() && q.cmple(hi).all()
            }),
        };
        let skin_tris: Vec<[u32; 3]> = all[..skin].iter().filter(|t| keep(t)).copied().collect();
        let closed = skin_tris.len();
        let tris: Vec<[u32; 3]> = skin_tris
            .into_iter()
            .chain(all[skin..].iter().filter(|t| keep(t)).copied())
            .collect();
        let mut renderer = FaceRenderer::with_target(
            device.device(),
            &face.mesh.materials,
            &tris,
            RenderTarget {
                size,
                sample_count,
                display: shared,
                ..RenderTarget::offscreen(size)
            },
        )?;
        renderer.set_closed_triangles(closed);
        renderer.set_camera(device.queue(), &camera);
        let (texture, handle) = match device {
            HeadDevice::Shared(rs) => {
                let view = renderer.display_view().context("display view")?;
                let id = rs
                    .renderer
                    .write()
                    .register_native_texture(&rs.device, view, wgpu::FilterMode::Linear);
                (id, None)
            }
            HeadDevice::Own(_) => {
                let image = egui::ColorImage::filled([size.0 as usize, size.1 as usize], egui::Color32::BLACK);
                let h = ctx.load_texture("head", image, egui::TextureOptions::LINEAR);
                (h.id(), Some(h))
            }
        };
        Ok(View {
            renderer,
            texture,
            handle,
            camera,
        })
    }

    /// Resizes the image (physical pixels); on the shared device it is registered with egui again.
    pub fn resize(&mut self, device: &HeadDevice, size: (u32, u32)) -> anyhow::Result<()> {
        let size = (size.0.clamp(16, 4096), size.1.clamp(16, 4096));
        if size == self.renderer.size() {
            return Ok(());
        }
        self.renderer.resize(device.device(), device.queue(), size)?;
        if let HeadDevice::Shared(rs) = device {
            let view = self.renderer.display_view().context("display view")?;
            rs.renderer.write().update_egui_texture_from_wgpu_texture(
                &rs.device,
                view,
                wgpu::FilterMode::Linear,
                self.texture,
            );
        }
        Ok(())
    }

    /// Sets the camera.
    pub fn set_camera(&mut self, device: &HeadDevice, camera: RenderCamera) {
        if camera != self.camera {
            self.camera = camera;
            self.renderer.set_camera(device.queue(), &camera);
        }
    }

    /// Reads the frame drawn last and shows it (own device only).
    /// Reads the oldest frame in flight and shows it; `false` when there was none to read (or no texture of its
    /// own to show it in).
    fn upload(&mut self, device: &HeadDevice, pixels: &mut Vec<u8>) -> anyhow::Result<bool> {
        let Some(h) = &mut self.handle else { return Ok(false) };
        if !self.renderer.read_frame_rgba(device.device(), pixels)? {
            return Ok(false);
        }
        let (w, hgt) = self.renderer.size();
        if pixels.len() == w as usize * hgt as usize * 4 {
            // The renderer writes alpha 1 everywhere, so its RGBA is already premultiplied.
            let image = egui::ColorImage::from_rgba_premultiplied([w as usize, hgt as usize], pixels);
            h.set(image, egui::TextureOptions::LINEAR);
        }
        Ok(true)
    }

    /// Projects a model-space point into this view's image of `rect` (points): `None` behind the camera.
    pub fn project(&self, p: Vec3, rect: egui::Rect) -> Option<egui::Pos2> {
        let aspect = rect.width() / rect.height().max(1.0);
        let m = glam::Mat4::from_cols_array_2d(&self.camera.uniform(aspect).clip_from_model);
        let c = m * p.extend(1.0);
        if c.w <= 1e-3 {
            return None;
        }
        let (x, y) = (c.x / c.w, c.y / c.w);
        Some(egui::pos2(
            rect.left() + (x * 0.5 + 0.5) * rect.width(),
            rect.top() + (0.5 - y * 0.5) * rect.height(),
        ))
    }

    /// The ray (origin, direction; model space) under a point of this view's image of `rect` (points).
    pub fn ray(&self, at: egui::Pos2, rect: egui::Rect) -> Option<(Vec3, Vec3)> {
        let aspect = rect.width() / rect.height().max(1.0);
        let m = glam::Mat4::from_cols_array_2d(&self.camera.uniform(aspect).clip_from_model).inverse();
        let x = (at.x - rect.left()) / rect.width().max(1.0) * 2.0 - 1.0;
        let y = 1.0 - (at.y - rect.top()) / rect.height().max(1.0) * 2.0;
        // Two depths inside the clip volume: the line through them is the pixel's ray.
        let near = m.project_point3(Vec3::new(x, y, 0.25));
        let far = m.project_point3(Vec3::new(x, y, 0.75));
        let direction = (far - near).normalize_or_zero();
        (near.is_finite() && far.is_finite() && direction != Vec3::ZERO).then_some((near, direction))
    }

    /// Where the camera is, model space.
    pub fn eye(&self) -> Vec3 {
        let yaw = self.camera.yaw_deg.to_radians();
        self.camera.target + Vec3::new(yaw.sin(), 0.05, yaw.cos()) * self.camera.distance
    }
}

/// The front camera the window opens with.
pub fn front_camera() -> RenderCamera {
    RenderCamera {
        yaw_deg: 0.0,
        target: Vec3::new(0.0, -25.0, 30.0),
        distance: 560.0,
        fov_deg: 30.0,
    }
}

/// The side camera on the mouth (lip extrusion).
pub fn side_camera() -> RenderCamera {
    RenderCamera {
        yaw_deg: 90.0,
        target: Vec3::new(0.0, -70.0, 60.0),
        distance: 260.0,
        fov_deg: 30.0,
    }
}

impl GpuView {
    /// Uploads the rig to `device`. `msaa`: the multisample count (1 or 4); `None` picks 4 on a GPU and 1 on a
    /// software rasterizer.
    pub fn new(
        device: HeadDevice,
        ctx: &egui::Context,
        face: &std::sync::Arc<Face>,
        msaa: Option<u32>,
    ) -> anyhow::Result<GpuView> {
        let rings = VertexRings::from_triangles(face.mesh.positions.len(), &face.mesh.triangles)?;
        let deformer = face.gpu_deformer(device.device())?;
        let info = device.info();
        let msaa = msaa.unwrap_or(if info.device_type == wgpu::DeviceType::Cpu {
            1
        } else {
            4
        });
        let software = info.device_type == wgpu::DeviceType::Cpu;
        let cpu = (matches!(device, HeadDevice::Own(_)) && software).then(|| {
            let side = HeadlessGpu::new().ok().and_then(|g| {
                let d = face.gpu_deformer(&g.device).ok()?;
                Some((HeadDevice::Own(Box::new(g)), d))
            });
            CpuDeform {
                face: face.clone(),
                positions: vec![Vec3::ZERO; face.mesh.positions.len()],
                vertices: vec![MeshVertex::default(); face.mesh.positions.len()],
                rings: rings.clone(),
                side,
            }
        });
        let side_device = side_device(&device, cpu.as_ref());
        let path = match (&device, &cpu) {
            (HeadDevice::Shared(_), _) => "shared with egui",
            (HeadDevice::Own(_), None) => "own device, egui on glow",
            (HeadDevice::Own(_), Some(c)) if c.side.is_some() => {
                "own devices for the main and side views, CPU deform, egui on glow"
            }
            (HeadDevice::Own(_), Some(_)) => "own device, CPU deform, egui on glow",
        };
        Ok(GpuView {
            main: View::new(&device, ctx, face, None, (960, 720), front_camera(), msaa)?,
            // The side view frames nose to chin: it draws the front of the lower face (with room for the jaw to
            // open and the lips to push out), a fraction of the head's triangles.
            side: View::new(
                side_device,
                ctx,
                face,
                Some((Vec3::new(-90.0, -170.0, -20.0), Vec3::new(90.0, 10.0, 200.0))),
                (320, 320),
                side_camera(),
                msaa,
            )?,
            adapter: format!("{} ({:?}, MSAA {msaa}x, {path})", info.name, info.backend),
            deformer,
            cpu,
            device,
            pixels: Vec::new(),
        })
    }

    /// Takes a face bound anew over the same mesh (the point editor): its binding goes to the deformers.
    pub fn rebind(&mut self, face: &std::sync::Arc<Face>) -> anyhow::Result<()> {
        self.deformer = face.gpu_deformer(self.device.device())?;
        if let Some(c) = &mut self.cpu {
            c.face = face.clone();
            if let Some((d, def)) = &mut c.side {
                *def = face.gpu_deformer(d.device())?;
            }
        }
        Ok(())
    }

    /// Resizes the main view and the side view (physical pixels).
    pub fn resize(&mut self, main: (u32, u32), side: (u32, u32)) -> anyhow::Result<()> {
        self.main.resize(&self.device, main)?;
        self.side.resize(side_device(&self.device, self.cpu.as_ref()), side)
    }

    /// Sets both cameras.
    pub fn set_cameras(&mut self, main: RenderCamera, side: RenderCamera) {
        self.main.set_camera(&self.device, main);
        self.side.set_camera(side_device(&self.device, self.cpu.as_ref()), side);
    }

    /// Deforms the head on the GPU and draws both views (the side one when `side`) before egui paints this frame.
    pub fn draw(&mut self, pose: &Pose, side: bool) -> anyhow::Result<()> {
        let (points, rigid) = (&pose.points[..], &pose.rigid[..]);
        match &self.device {
            HeadDevice::Shared(rs) => {
                self.deformer.update(&rs.queue, points, rigid)?;
                let mut encoder = rs
                    .device
                    .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("head") });
                self.deformer.encode(&mut encoder);
                self.main.renderer.encode_draw(&mut encoder, &self.deformer);
                if side {
                    self.side.renderer.encode_draw(&mut encoder, &self.deformer);
                }
                rs.queue.submit([encoder.finish()]);
            }
            HeadDevice::Own(g) => {
                match &mut self.cpu {
                    Some(c) => {
                        c.face.deform_with(pose, Execution::Parallel, &mut c.positions)?;
                        vertex_normals(&c.positions, &c.rings, &mut c.vertices)?;
                        self.deformer.upload_vertices(&g.queue, &c.vertices)?;
                        self.main.renderer.submit_view(&g.device, &g.queue, &self.deformer)?;
                    }
                    None => self
                        .main
                        .renderer
                        .submit_frame(&g.device, &g.queue, &self.deformer, points, rigid)?,
                }
                if side {
                    match self.cpu.as_ref().and_then(|c| c.side.as_ref().map(|s| (c, s))) {
                        Some((c, (sd, sdef))) => {
                            sdef.upload_vertices(sd.queue(), &c.vertices)?;
                            self.side.renderer.submit_view(sd.device(), sd.queue(), sdef)?;
                        }
                        _ => self.side.renderer.submit_view(&g.device, &g.queue, &self.deformer)?,
                    }
                }
                // Wait for this frame and show it. (Showing each frame one frame late, so that the head rasterizes
                // while egui paints, measured no faster on 2 cores: both rasterizers share them.)
                while self.main.upload(&self.device, &mut self.pixels)? {}
                let side_dev = side_device(&self.device, self.cpu.as_ref());
                while self.side.upload(side_dev, &mut self.pixels)? {}
            }
        }
        Ok(())
    }
}
