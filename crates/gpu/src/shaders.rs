//! The WGSL sources (from the workspace's `shaders/`) and the `#[repr(C)]` structs that mirror their uniforms.

use bytemuck::{Pod, Zeroable};

/// `shaders/deform_vertices.wgsl`.
pub const DEFORM_VERTICES_WGSL: &str = include_str!("../../../shaders/deform_vertices.wgsl");
/// `shaders/vertex_normals.wgsl`.
pub const VERTEX_NORMALS_WGSL: &str = include_str!("../../../shaders/vertex_normals.wgsl");

/// `shaders/render_face.wgsl`.
pub const RENDER_FACE_WGSL: &str = include_str!("../../../shaders/render_face.wgsl");

/// Every shader, by file name.
pub const SHADERS: [(&str, &str); 3] = [
    ("deform_vertices.wgsl", DEFORM_VERTICES_WGSL),
    ("vertex_normals.wgsl", VERTEX_NORMALS_WGSL),
    ("render_face.wgsl", RENDER_FACE_WGSL),
];

/// Mirrors WGSL `struct Camera` in `render_face.wgsl`: directions are unit vectors in model space with the light's
/// intensity in `w`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct CameraUniform {
    /// Model → clip.
    pub clip_from_model: [[f32; 4]; 4],
    /// The eye in model space (w unused).
    pub eye_in_model: [f32; 4],
    /// Key light direction (towards the light) and intensity.
    pub key_dir: [f32; 4],
    /// Fill light.
    pub fill_dir: [f32; 4],
    /// Rim light.
    pub rim_dir: [f32; 4],
}

/// Mirrors WGSL `struct DeformParams` in `deform_vertices.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct DeformParams {
    /// Global index of the chunk's first vertex.
    pub vertex_start: u32,
    /// Vertices in the chunk.
    pub vertex_count: u32,
    /// Global index of the first weight bound for the chunk.
    pub weight_base: u32,
    /// Rigid transforms bound.
    pub rigid_count: u32,
}

/// Mirrors WGSL `struct NormalParams` in `vertex_normals.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct NormalParams {
    /// Global index of the chunk's first vertex.
    pub vertex_start: u32,
    /// Vertices in the chunk.
    pub vertex_count: u32,
    /// Global index of the first ring pair bound for the chunk.
    pub pair_base: u32,
    /// Padding to 16 bytes.
    pub _pad: u32,
}
