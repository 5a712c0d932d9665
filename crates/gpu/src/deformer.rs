//! The GPU deformer: static per-vertex data uploaded once, a few kilobytes of feature points and rigid transforms per
//! frame, two compute passes (`deform_vertices`, `vertex_normals`) into a vertex buffer the renderer draws directly.

use std::num::NonZeroU64;

use glam::Vec3;
use hypoface_core::{Binding, BindingRecord, MeshVertex, NO_PATCH, RigidTransform, VertexRings, WeightEntry};
use wgpu::util::DeviceExt as _;

use crate::GpuError;
use crate::shaders::{DEFORM_VERTICES_WGSL, DeformParams, NormalParams, VERTEX_NORMALS_WGSL};

const WORKGROUP: u32 = 256;
/// Chunks start on multiples of this many vertices, so every bound range starts on a 256-byte boundary.
const BLOCK: usize = 256;
const ALIGN: u64 = 256;

struct Chunk {
    groups: (u32, u32),
    deform: wgpu::BindGroup,
    normals: wgpu::BindGroup,
}

/// Deforms one bound mesh on a caller's device, frame after frame.
pub struct GpuDeformer {
    deform_pipeline: wgpu::ComputePipeline,
    normals_pipeline: wgpu::ComputePipeline,
    points: wgpu::Buffer,
    rigid: wgpu::Buffer,
    vertices: wgpu::Buffer,
    chunks: Vec<Chunk>,
    vertex_count: usize,
    point_count: usize,
    rigid_groups: usize,
    _static: Vec<wgpu::Buffer>,
}

fn bytes_of_len<T: bytemuck::Pod + Default>(v: &[T]) -> Vec<T> {
    if v.is_empty() { vec![T::default()] } else { v.to_vec() }
}

fn range<'a>(buffer: &'a wgpu::Buffer, offset: u64, size: u64) -> wgpu::BindingResource<'a> {
    wgpu::BindingResource::Buffer(wgpu::BufferBinding {
        buffer,
        offset,
        size: NonZeroU64::new(size.max(4)),
    })
}

fn groups_for(n: u32) -> (u32, u32) {
    let g = n.div_ceil(WORKGROUP).max(1);
    if g <= 65535 { (g, 1) } else { (65535, g.div_ceil(65535)) }
}

impl GpuDeformer {
    /// Uploads a binding (from [`hypoface_core::Binding`], world residuals), the mesh's vertex rings (for normals), room
    /// for `point_count` feature points and `rigid_groups` rigid transforms.
    pub fn new(
        device: &wgpu::Device,
        binding: &Binding,
        rings: &VertexRings,
        point_count: usize,
        rigid_groups: usize,
    ) -> Result<GpuDeformer, GpuError> {
        let n = binding.records.len();
        if n == 0 {
            return Err(hypoface_core::CoreError::EmptyMesh.into());
        }
        if binding.residual_frame != hypoface_core::ResidualFrame::World {
            return Err(hypoface_core::CoreError::LinearNeedsWorldResiduals.into());
        }
        if rings.offsets.len() != n + 1 {
            return Err(hypoface_core::CoreError::InvalidMesh {
                what: format!(
                    "vertex rings for {} vertices, binding has {n}",
                    rings.offsets.len().saturating_sub(1)
                ),
            }
            .into());
        }
        let limits = device.limits();
        let max_binding = limits.max_storage_buffer_binding_size;
        if u64::from(limits.min_storage_buffer_offset_alignment) > ALIGN {
            return Err(GpuError::TooLarge(format!(
                "storage offset alignment {} > {ALIGN}",
                limits.min_storage_buffer_offset_alignment
            )));
        }
        let positions_bytes = n as u64 * 12;
        if positions_bytes > max_binding {
            return Err(GpuError::TooLarge(format!(
                "{n} vertices need a {positions_bytes}-byte position binding; the device allows {max_binding}"
            )));
        }
        let max_buffer = limits.max_buffer_size;
        for (what, bytes) in [
            ("binding records", n as u64 * 32),
            ("weights", binding.weights.len() as u64 * 8),
            ("ring pairs", rings.pairs.len() as u64 * 8),
            ("vertices", n as u64 * 24),
        ] {
            if bytes > max_buffer {
                return Err(GpuError::TooLarge(format!(
                    "{what}: {bytes} bytes > max buffer {max_buffer}"
                )));
            }
        }

        let storage = |label: &str, contents: &[u8], extra: wgpu::BufferUsages| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage: wgpu::BufferUsages::STORAGE | extra,
            })
        };
        let records = storage(
            "hypoface binding records",
            bytemuck::cast_slice(&binding.records),
            wgpu::BufferUsages::empty(),
        );
        let weights = storage(
            "hypoface weights",
            bytemuck::cast_slice(&bytes_of_len::<WeightEntry>(&binding.weights)),
            wgpu::BufferUsages::empty(),
        );
        let offsets = storage(
            "hypoface ring offsets",
            bytemuck::cast_slice(&rings.offsets),
            wgpu::BufferUsages::empty(),
        );
        let pairs = storage(
            "hypoface ring pairs",
            bytemuck::cast_slice(&bytes_of_len::<[u32; 2]>(&rings.pairs)),
            wgpu::BufferUsages::empty(),
        );
        let points = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("hypoface feature points"),
            size: (point_count.max(1) * 16) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let identity = vec![glam::Mat4::IDENTITY.to_cols_array(); rigid_groups.max(1)];
        let rigid = storage(
            "hypoface rigid transforms",
            bytemuck::cast_slice(&identity),
            wgpu::BufferUsages::COPY_DST,
        );
        let positions = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("hypoface positions"),
            size: positions_bytes,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let vertices = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("hypoface vertices"),
            size: n as u64 * 24,
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::VERTEX
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });

        let module = |label: &str, src: &str| {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Wgsl(src.into()),
            })
        };
        let pipeline = |label: &str, m: &wgpu::ShaderModule, entry: &str| {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(label),
                layout: None,
                module: m,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            })
        };
        let deform_pipeline = pipeline(
            "deform_vertices",
            &module("deform_vertices.wgsl", DEFORM_VERTICES_WGSL),
            "deform_vertices",
        );
        let normals_pipeline = pipeline(
            "vertex_normals",
            &module("vertex_normals.wgsl", VERTEX_NORMALS_WGSL),
            "vertex_normals",
        );
        let deform_layout = deform_pipeline.get_bind_group_layout(0);
        let normals_layout = normals_pipeline.get_bind_group_layout(0);

        // Weight spans of bound vertices are increasing in vertex order; per block: (first, end).
        let block_weights: Vec<Option<(u32, u32)>> = binding
            .records
            .chunks(BLOCK)
            .map(|b| {
                let mut it = b.iter().filter(|r| r.patch != NO_PATCH && r.weight_count > 0);
                let first = it.next()?;
                let last = it.next_back().unwrap_or(first);
                Some((first.first_weight, last.first_weight + last.weight_count))
            })
            .collect();

        let mut chunks = Vec::new();
        let mut statics = Vec::new();
        let mut v0 = 0usize;
        while v0 < n {
            let mut v1 = v0;
            let mut w: Option<(u32, u32)> = None;
            loop {
                if v1 >= n {
                    break;
                }
                let b = v1 / BLOCK;
                let nv1 = (v1 + BLOCK).min(n);
                let nw = match (w, block_weights[b]) {
                    (Some((a, _)), Some((_, e))) => Some((a, e)),
                    (None, x) | (x, None) => x,
                };
                let wbytes = nw.map(|(a, e)| (e as u64 - (a as u64 / 32 * 32)) * 8).unwrap_or(8);
                let pbytes = (rings.offsets[nv1] as u64 - rings.offsets[v0] as u64 / 32 * 32) * 8;
                let fits = ((nv1 - v0) as u64 * 32)
                    .max(wbytes)
                    .max(pbytes)
                    .max((nv1 - v0) as u64 * 24)
                    <= max_binding;
                if !fits {
                    if v1 == v0 {
                        return Err(GpuError::TooLarge(format!(
                            "{BLOCK} vertices from {v0} need more than one {max_binding}-byte binding"
                        )));
                    }
                    break;
                }
                v1 = nv1;
                w = nw;
            }
            let count = (v1 - v0) as u32;
            let (w_first, w_end) = w.unwrap_or((0, 1));
            let weight_base = w_first / 32 * 32;
            let pair_base = rings.offsets[v0] / 32 * 32;
            let pair_end = rings.offsets[v1];
            let dp = DeformParams {
                vertex_start: v0 as u32,
                vertex_count: count,
                weight_base,
                rigid_count: rigid_groups as u32,
            };
            let np = NormalParams {
                vertex_start: v0 as u32,
                vertex_count: count,
                pair_base,
                _pad: 0,
            };
            let uniform = |label: &str, bytes: &[u8]| {
                device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(label),
                    contents: bytes,
                    usage: wgpu::BufferUsages::UNIFORM,
                })
            };
            let du = uniform("deform params", bytemuck::bytes_of(&dp));
            let nu = uniform("normal params", bytemuck::bytes_of(&np));
            let weights_len = (binding.weights.len().max(1)) as u64 * 8;
            let w_off = weight_base as u64 * 8;
            let w_size = ((w_end as u64 * 8).min(weights_len) - w_off).max(8);
            let pairs_len = rings.pairs.len().max(1) as u64 * 8;
            let p_off = pair_base as u64 * 8;
            let p_size = ((pair_end as u64 * 8).min(pairs_len).saturating_sub(p_off))
                .max(8)
                .min(pairs_len - p_off);
            let deform = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("deform_vertices chunk"),
                layout: &deform_layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: du.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: range(&records, v0 as u64 * 32, count as u64 * 32),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: range(&weights, w_off, w_size),
                    },
                    wgpu::BindGroupEntry {
                        binding: 3,
                        resource: points.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 4,
                        resource: rigid.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 5,
                        resource: positions.as_entire_binding(),
                    },
                ],
            });
            let normals = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("vertex_normals chunk"),
                layout: &normals_layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: nu.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: positions.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: range(&offsets, v0 as u64 * 4, (count as u64 + 1) * 4),
                    },
                    wgpu::BindGroupEntry {
                        binding: 3,
                        resource: range(&pairs, p_off, p_size),
                    },
                    wgpu::BindGroupEntry {
                        binding: 4,
                        resource: range(&vertices, v0 as u64 * 24, count as u64 * 24),
                    },
                ],
            });
            statics.push(du);
            statics.push(nu);
            chunks.push(Chunk {
                groups: groups_for(count),
                deform,
                normals,
            });
            v0 = v1;
        }
        statics.extend([records, weights, offsets, pairs, positions]);
        Ok(GpuDeformer {
            deform_pipeline,
            normals_pipeline,
            points,
            rigid,
            vertices,
            chunks,
            vertex_count: n,
            point_count,
            rigid_groups,
            _static: statics,
        })
    }

    /// Vertices deformed.
    pub fn vertex_count(&self) -> usize {
        self.vertex_count
    }

    /// How many dispatches each pass needs (meshes beyond one storage binding are split).
    pub fn chunk_count(&self) -> usize {
        self.chunks.len()
    }

    /// The output: one [`MeshVertex`] (position, normal; 24 bytes) per vertex, usable as STORAGE and VERTEX.
    pub fn vertex_buffer(&self) -> &wgpu::Buffer {
        &self.vertices
    }

    /// The layout of [`GpuDeformer::vertex_buffer`] for a render pipeline: position at location 0, normal at 1.
    pub fn vertex_buffer_layout() -> wgpu::VertexBufferLayout<'static> {
        const ATTRS: [wgpu::VertexAttribute; 2] = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        wgpu::VertexBufferLayout {
            array_stride: size_of::<MeshVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &ATTRS,
        }
    }

    /// Uploads one frame's feature points (net order) and rigid transforms (missing ones are identity).
    pub fn update(&self, queue: &wgpu::Queue, points: &[Vec3], rigid: &[RigidTransform]) -> Result<(), GpuError> {
        if points.len() != self.point_count {
            return Err(hypoface_core::CoreError::PointCount {
                expected: self.point_count,
                found: points.len(),
            }
            .into());
        }
        if let Some(i) = points.iter().position(|p| !p.is_finite()) {
            return Err(hypoface_core::CoreError::NonFinitePoint { point: format!("#{i}") }.into());
        }
        let p4: Vec<[f32; 4]> = points.iter().map(|p| [p.x, p.y, p.z, 1.0]).collect();
        if !p4.is_empty() {
            queue.write_buffer(&self.points, 0, bytemuck::cast_slice(&p4));
        }
        let mut r = vec![glam::Mat4::IDENTITY.to_cols_array(); self.rigid_groups.max(1)];
        for (slot, m) in r.iter_mut().zip(rigid) {
            *slot = *m;
        }
        queue.write_buffer(&self.rigid, 0, bytemuck::cast_slice(&r));
        Ok(())
    }

    /// Writes vertices deformed elsewhere (the CPU twins `deform_vertices` and `vertex_normals`) into
    /// [`GpuDeformer::vertex_buffer`], for devices where the CPU is the faster deformer (a software rasterizer);
    /// renderers then draw them as if the kernels had run.
    pub fn upload_vertices(&self, queue: &wgpu::Queue, vertices: &[MeshVertex]) -> Result<(), GpuError> {
        if vertices.len() != self.vertex_count {
            return Err(hypoface_core::CoreError::OutputSize {
                expected: self.vertex_count,
                found: vertices.len(),
            }
            .into());
        }
        queue.write_buffer(&self.vertices, 0, bytemuck::cast_slice(vertices));
        Ok(())
    }

    /// Records both passes into `encoder`.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder) {
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("deform_vertices"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.deform_pipeline);
            for c in &self.chunks {
                pass.set_bind_group(0, &c.deform, &[]);
                pass.dispatch_workgroups(c.groups.0, c.groups.1, 1);
            }
        }
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("vertex_normals"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&self.normals_pipeline);
        for c in &self.chunks {
            pass.set_bind_group(0, &c.normals, &[]);
            pass.dispatch_workgroups(c.groups.0, c.groups.1, 1);
        }
    }

    /// Uploads, dispatches and waits for one frame (no readback).
    pub fn run_frame(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        points: &[Vec3],
        rigid: &[RigidTransform],
    ) -> Result<(), GpuError> {
        self.update(queue, points, rigid)?;
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("hypoface frame"),
        });
        self.encode(&mut encoder);
        queue.submit([encoder.finish()]);
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::Device(e.to_string()))?;
        Ok(())
    }

    /// Copies the vertex buffer back (tests and tools; the render path never reads back).
    pub fn read_vertices(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<Vec<MeshVertex>, GpuError> {
        let size = self.vertices.size();
        let staging = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("hypoface readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("readback"),
        });
        encoder.copy_buffer_to_buffer(&self.vertices, 0, &staging, 0, size);
        queue.submit([encoder.finish()]);
        let slice = staging.slice(..);
        map_for_reading(device, &slice, None)?;
        let out = {
            let view = slice
                .get_mapped_range()
                .map_err(|e| GpuError::Readback(e.to_string()))?;
            bytemuck::cast_slice::<u8, MeshVertex>(&view).to_vec()
        };
        staging.unmap();
        Ok(out)
    }
}

/// Maps `slice` for reading and waits until it is mapped.
/// Maps `slice` for reading, waiting for `submission` (or for all work submitted so far).
pub(crate) fn map_for_reading(
    device: &wgpu::Device,
    slice: &wgpu::BufferSlice<'_>,
    submission: Option<wgpu::SubmissionIndex>,
) -> Result<(), GpuError> {
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    device
        .poll(wgpu::PollType::Wait {
            submission_index: submission,
            timeout: None,
        })
        .map_err(|e| GpuError::Readback(e.to_string()))?;
    rx.recv()
        .map_err(|e| GpuError::Readback(e.to_string()))?
        .map_err(|e| GpuError::Readback(e.to_string()))
}

/// The record layout the shader reads, for the reflection test.
pub const RECORD_SIZE: usize = size_of::<BindingRecord>();
