//! The WGSL sources (from the workspace's `shaders/`) and the `#[repr(C)]` structs that mirror their uniforms.

use bytemuck::{Pod, Zeroable};

/// `shaders/deform_vertices.wgsl`.
pub const DEFORM_VERTICES_WGSL: &str = include_str!("../../../shaders/deform_vertices.wgsl");
/// `shaders/vertex_normals.wgsl`.
pub const VERTEX_NORMALS_WGSL: &str = include_str!("../../../shaders/vertex_normals.wgsl");

/// Every shader, by file name.
pub const SHADERS: [(&str, &str); 2] = [
    ("deform_vertices.wgsl", DEFORM_VERTICES_WGSL),
    ("vertex_normals.wgsl", VERTEX_NORMALS_WGSL),
];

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
