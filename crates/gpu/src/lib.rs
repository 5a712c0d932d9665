//! The hypothetical face's deformation on the GPU: WGSL compute kernels (`shaders/deform_vertices.wgsl`,
//! `shaders/vertex_normals.wgsl`, each the twin of a CPU function in hypoface-core with the same name and bindings)
//! and a wgpu engine that takes the caller's `&Device`/`&Queue` (eframe's, an application's, or [`HeadlessGpu`]'s).
//!
//! Per frame only the feature points and rigid transforms travel (a few kilobytes); the output buffer is both STORAGE
//! and VERTEX, so a renderer draws it without a readback. Meshes larger than one storage binding (128 MiB on
//! lavapipe) are split into chunks bound by ranges.
//!
//! # Example
//! ```
//! use hypoface_core::{Binding, BindOptions, VertexRings, synthetic_head, SyntheticHeadOptions};
//! use hypoface_gpu::{GpuDeformer, HeadlessGpu};
//!
//! let head = synthetic_head(&SyntheticHeadOptions::default());
//! let binding = head.bind(&BindOptions::default())?;
//! let rings = VertexRings::from_triangles(head.positions.len(), &head.triangles)?;
//! let gpu = HeadlessGpu::new()?;
//! let deformer = GpuDeformer::new(&gpu.device, &binding, &rings, head.neutral_points.len(), 0)?;
//! deformer.run_frame(&gpu.device, &gpu.queue, &head.neutral_points, &[])?;
//! let vertices = deformer.read_vertices(&gpu.device, &gpu.queue)?;
//! assert_eq!(vertices.len(), head.positions.len());
//! # Ok::<(), hypoface_gpu::GpuError>(())
//! ```

mod deformer;
mod device;
mod error;
mod harness;
mod renderer;
mod shaders;

pub use deformer::{GpuDeformer, RECORD_SIZE};
pub use device::HeadlessGpu;
pub use error::GpuError;
pub use harness::{GpuCheckReport, Scene, compare, compare_with, motion, scene};
pub use renderer::{COLOR_FORMAT, FRAMES_IN_FLIGHT, FaceRenderer, RenderCamera, RenderTarget};
pub use shaders::{
    CameraUniform, DEFORM_VERTICES_WGSL, DeformParams, NormalParams, RENDER_FACE_WGSL, SHADERS, VERTEX_NORMALS_WGSL,
};
