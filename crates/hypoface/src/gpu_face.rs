//! The GPU path: a face's deformer and renderer on the caller's `wgpu::Device`.

use hypoface_core::{RIGID_GROUP_COUNT, VertexRings};
use hypoface_gpu::{FaceRenderer, GpuDeformer, RenderTarget};

use crate::{Error, Face, Pose};

impl Face {
    /// The WGSL compute deformer for this face on `device` (the app's own, eframe's, or
    /// [`hypoface_gpu::HeadlessGpu`]'s). Per frame, [`Pose::upload`] sends a pose and
    /// [`GpuDeformer::encode`]/[`GpuDeformer::run_frame`] deform; the output is a vertex buffer a renderer draws.
    pub fn gpu_deformer(&self, device: &wgpu::Device) -> Result<GpuDeformer, Error> {
        let rings = VertexRings::from_triangles(self.mesh.positions.len(), &self.mesh.triangles)?;
        Ok(GpuDeformer::new(
            device,
            &self.binding,
            &rings,
            self.net.points.len(),
            RIGID_GROUP_COUNT,
        )?)
    }

    /// A renderer of this face's materials and triangles into `target` (offscreen pixels, or a texture egui or the
    /// app shows); the closed skin is drawn with back faces culled.
    pub fn gpu_renderer(&self, device: &wgpu::Device, target: RenderTarget) -> Result<FaceRenderer, Error> {
        let mut r = FaceRenderer::with_target(device, &self.mesh.materials, &self.mesh.triangles, target)?;
        r.set_closed_triangles(self.mesh.closed_triangles);
        Ok(r)
    }
}

impl Pose {
    /// Writes this pose (feature points and rigid transforms) into `deformer`'s buffers; the next dispatch deforms
    /// to it.
    pub fn upload(&self, deformer: &GpuDeformer, queue: &wgpu::Queue) -> Result<(), Error> {
        Ok(deformer.update(queue, &self.points, &self.rigid)?)
    }
}
