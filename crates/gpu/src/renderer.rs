//! Offscreen rendering of the deformed head: draws [`crate::GpuDeformer::vertex_buffer`] directly (no readback of
//! vertices) into an sRGB colour target with a depth buffer, and reads the pixels back for video files.

use std::num::NonZeroU64;

use glam::{Mat4, Vec3};
use wgpu::util::DeviceExt as _;

use crate::shaders::{CameraUniform, RENDER_FACE_WGSL};
use crate::{GpuDeformer, GpuError};

/// A camera orbiting the head: `yaw_deg` 0 looks at the face from the front, 90 from its left.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderCamera {
    /// Rotation about +y, degrees.
    pub yaw_deg: f32,
    /// Point looked at (model units).
    pub target: Vec3,
    /// Distance from the target.
    pub distance: f32,
    /// Vertical field of view, degrees.
    pub fov_deg: f32,
}

impl RenderCamera {
    /// The uniform for an image of `aspect` = width / height.
    pub fn uniform(&self, aspect: f32) -> CameraUniform {
        let yaw = self.yaw_deg.to_radians();
        let eye = self.target + Vec3::new(yaw.sin(), 0.05, yaw.cos()) * self.distance;
        let view = Mat4::look_at_rh(eye, self.target, Vec3::Y);
        let proj = Mat4::perspective_rh(self.fov_deg.to_radians(), aspect, 10.0, 5000.0);
        let rot = Mat4::from_rotation_y(yaw);
        let dir = |d: Vec3, i: f32| {
            let v = rot.transform_vector3(d.normalize());
            [v.x, v.y, v.z, i]
        };
        CameraUniform {
            clip_from_model: (proj * view).to_cols_array_2d(),
            eye_in_model: [eye.x, eye.y, eye.z, 1.0],
            key_dir: dir(Vec3::new(0.5, 0.6, 0.8), 0.85),
            fill_dir: dir(Vec3::new(-0.7, 0.1, 0.5), 0.35),
            rim_dir: dir(Vec3::new(0.0, 0.4, -1.0), 0.25),
        }
    }
}

/// Draws one deformed mesh offscreen.
pub struct FaceRenderer {
    pipeline: wgpu::RenderPipeline,
    bind_group: wgpu::BindGroup,
    camera: wgpu::Buffer,
    colors: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
    color_view: wgpu::TextureView,
    color: wgpu::Texture,
    depth_view: wgpu::TextureView,
    readback: wgpu::Buffer,
    size: (u32, u32),
    padded_row: u32,
}

impl FaceRenderer {
    /// A renderer for a mesh with per-vertex linear `colors` (RGBA) and `triangles`, into `size` pixels.
    pub fn new(
        device: &wgpu::Device,
        colors: &[[f32; 4]],
        triangles: &[[u32; 3]],
        size: (u32, u32),
    ) -> Result<Self, GpuError> {
        let (w, h) = size;
        let max = device.limits().max_texture_dimension_2d;
        if w == 0 || h == 0 || w > max || h > max || triangles.is_empty() || colors.is_empty() {
            return Err(GpuError::TooLarge(format!(
                "render target {w}x{h} (max {max}) or an empty mesh"
            )));
        }
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("render_face.wgsl"),
            source: wgpu::ShaderSource::Wgsl(RENDER_FACE_WGSL.into()),
        });
        let format = wgpu::TextureFormat::Rgba8UnormSrgb;
        let colors_layout = wgpu::VertexBufferLayout {
            array_stride: 16,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &[wgpu::VertexAttribute {
                format: wgpu::VertexFormat::Float32x4,
                offset: 0,
                shader_location: 2,
            }],
        };
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("render_face"),
            layout: None,
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("render_face_vs"),
                compilation_options: Default::default(),
                buffers: &[Some(GpuDeformer::vertex_buffer_layout()), Some(colors_layout)],
            },
            primitive: wgpu::PrimitiveState {
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: wgpu::TextureFormat::Depth32Float,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("render_face_fs"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let camera = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("camera"),
            size: size_of::<CameraUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("render_face"),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &camera,
                    offset: 0,
                    size: NonZeroU64::new(size_of::<CameraUniform>() as u64),
                }),
            }],
        });
        let colors = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("vertex colours"),
            contents: bytemuck::cast_slice(colors),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("indices"),
            contents: bytemuck::cast_slice(triangles),
            usage: wgpu::BufferUsages::INDEX,
        });
        let extent = wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        };
        let color = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("colour"),
            size: extent,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let depth = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("depth"),
            size: extent,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Depth32Float,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        });
        let padded_row = (w * 4).div_ceil(256) * 256;
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("pixels"),
            size: padded_row as u64 * h as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Ok(FaceRenderer {
            pipeline,
            bind_group,
            camera,
            colors,
            indices,
            index_count: triangles.len() as u32 * 3,
            color_view: color.create_view(&Default::default()),
            color,
            depth_view: depth.create_view(&Default::default()),
            readback,
            size,
            padded_row,
        })
    }

    /// Sets the camera.
    pub fn set_camera(&self, queue: &wgpu::Queue, camera: &RenderCamera) {
        let u = camera.uniform(self.size.0 as f32 / self.size.1 as f32);
        queue.write_buffer(&self.camera, 0, bytemuck::bytes_of(&u));
    }

    /// Records drawing `deformer`'s vertices and copying the image into the readback buffer.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, deformer: &GpuDeformer) {
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("render_face"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &self.color_view,
                    resolve_target: None,
                    depth_slice: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: 0.02,
                            g: 0.025,
                            b: 0.04,
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &self.bind_group, &[]);
            pass.set_vertex_buffer(0, deformer.vertex_buffer().slice(..));
            pass.set_vertex_buffer(1, self.colors.slice(..));
            pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..self.index_count, 0, 0..1);
        }
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.color,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.size.1),
                },
            },
            wgpu::Extent3d {
                width: self.size.0,
                height: self.size.1,
                depth_or_array_layers: 1,
            },
        );
    }

    /// Deforms and draws one frame and returns its pixels as tightly packed sRGB RGB bytes (row 0 at the top).
    pub fn frame_rgb(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        deformer: &GpuDeformer,
        points: &[Vec3],
        rigid: &[hypoface_core::RigidTransform],
    ) -> Result<Vec<u8>, GpuError> {
        deformer.update(queue, points, rigid)?;
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        deformer.encode(&mut encoder);
        self.encode(&mut encoder, deformer);
        queue.submit([encoder.finish()]);
        let slice = self.readback.slice(..);
        crate::deformer::map_for_reading(device, &slice)?;
        let (w, h) = self.size;
        let mut out = Vec::with_capacity((w * h * 3) as usize);
        {
            let view = slice
                .get_mapped_range()
                .map_err(|e| GpuError::Readback(e.to_string()))?;
            for row in view.chunks(self.padded_row as usize).take(h as usize) {
                for px in row[..(w * 4) as usize].chunks_exact(4) {
                    out.extend_from_slice(&px[..3]);
                }
            }
        }
        self.readback.unmap();
        Ok(out)
    }
}
