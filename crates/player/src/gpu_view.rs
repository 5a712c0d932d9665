//! The head on eframe's wgpu device: one GPU deformer and two renderers (the main 3-D viewport and the side view of
//! the lips), their images registered with egui as native textures.

use anyhow::Context as _;
use eframe::{egui, egui_wgpu, wgpu};
use hypoface_core::{RigidTransform, Vec3, VertexRings};
use hypoface_gpu::{FaceRenderer, GpuDeformer, RenderCamera, RenderTarget};
use hypoface_head_gen::HeadRig;

/// A renderer and the egui texture showing its image.
pub struct View {
    /// The renderer.
    pub renderer: FaceRenderer,
    /// Its image in egui.
    pub texture: egui::TextureId,
    /// Its camera.
    pub camera: RenderCamera,
}

/// GPU state of the window.
pub struct GpuView {
    deformer: GpuDeformer,
    /// The main viewport.
    pub main: View,
    /// The side view of the mouth (the paper's Fig. 11).
    pub side: View,
    /// Adapter name and backend.
    pub adapter: String,
}

impl View {
    fn new(
        rs: &egui_wgpu::RenderState,
        rig: &HeadRig,
        size: (u32, u32),
        camera: RenderCamera,
        sample_count: u32,
    ) -> anyhow::Result<View> {
        let mut renderer = FaceRenderer::with_target(
            &rs.device,
            &rig.head.materials(),
            &rig.head.mesh.all_triangles(),
            RenderTarget {
                size,
                sample_count,
                display: true,
            },
        )?;
        renderer.set_closed_triangles(rig.head.skin_triangles());
        renderer.set_camera(&rs.queue, &camera);
        let view = renderer.display_view().context("display view")?;
        let texture = rs
            .renderer
            .write()
            .register_native_texture(&rs.device, view, wgpu::FilterMode::Linear);
        Ok(View {
            renderer,
            texture,
            camera,
        })
    }

    /// Resizes the image (physical pixels) and re-registers it with egui.
    pub fn resize(&mut self, rs: &egui_wgpu::RenderState, size: (u32, u32)) -> anyhow::Result<()> {
        let size = (size.0.clamp(16, 4096), size.1.clamp(16, 4096));
        if size == self.renderer.size() {
            return Ok(());
        }
        self.renderer.resize(&rs.device, &rs.queue, size)?;
        let view = self.renderer.display_view().context("display view")?;
        rs.renderer.write().update_egui_texture_from_wgpu_texture(
            &rs.device,
            view,
            wgpu::FilterMode::Linear,
            self.texture,
        );
        Ok(())
    }

    /// Sets the camera.
    pub fn set_camera(&mut self, queue: &wgpu::Queue, camera: RenderCamera) {
        if camera != self.camera {
            self.camera = camera;
            self.renderer.set_camera(queue, &camera);
        }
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
    /// Uploads the rig to eframe's device.
    /// `msaa`: the multisample count (1 or 4); `None` picks 4 on a GPU and 1 on a software rasterizer.
    pub fn new(rs: &egui_wgpu::RenderState, rig: &HeadRig, msaa: Option<u32>) -> anyhow::Result<GpuView> {
        let tris = rig.head.mesh.all_triangles();
        let rings = VertexRings::from_triangles(rig.head.mesh.positions.len(), &tris)?;
        let deformer = GpuDeformer::new(&rs.device, &rig.binding, &rings, rig.head.net.points.len(), 4)?;
        let info = rs.adapter.get_info();
        let msaa = msaa.unwrap_or(if info.device_type == wgpu::DeviceType::Cpu {
            1
        } else {
            4
        });
        Ok(GpuView {
            deformer,
            main: View::new(rs, rig, (960, 720), front_camera(), msaa)?,
            side: View::new(rs, rig, (320, 320), side_camera(), msaa)?,
            adapter: format!("{} ({:?}, MSAA {msaa}x)", info.name, info.backend),
        })
    }

    /// Deforms the head on the GPU and draws both views (the side one when `side`), before egui paints this frame.
    pub fn draw(
        &self,
        rs: &egui_wgpu::RenderState,
        points: &[Vec3],
        rigid: &[RigidTransform],
        side: bool,
    ) -> anyhow::Result<()> {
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
        Ok(())
    }
}
