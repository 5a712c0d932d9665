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

/// How a [`FaceRenderer`]'s colour target is made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderTarget {
    /// Pixels, width × height.
    pub size: (u32, u32),
    /// Multisample count: 1 (none) or 4 (what every WebGPU device supports).
    pub sample_count: u32,
    /// Make the image samplable through an `Rgba8Unorm` view holding sRGB-encoded values, the form egui-wgpu shows
    /// native textures in ([`FaceRenderer::display_view`]). Needs `format` [`COLOR_FORMAT`].
    pub display: bool,
    /// The colour target's format: [`COLOR_FORMAT`] (RGBA, what the readback returns), or the other 8-bit sRGB
    /// format, `Bgra8UnormSrgb`, for an app that copies [`FaceRenderer::color_texture`] into a surface that only
    /// takes BGRA (X11 swapchains).
    pub format: wgpu::TextureFormat,
}

impl RenderTarget {
    /// A plain offscreen target of `size` for readback (no MSAA).
    pub fn offscreen(size: (u32, u32)) -> RenderTarget {
        RenderTarget {
            size,
            sample_count: 1,
            display: false,
            format: COLOR_FORMAT,
        }
    }
}

struct Targets {
    color: wgpu::Texture,
    color_view: wgpu::TextureView,
    display_view: Option<wgpu::TextureView>,
    msaa_view: Option<wgpu::TextureView>,
    depth_view: wgpu::TextureView,
    /// One readback buffer per frame in flight.
    readback: [wgpu::Buffer; FRAMES_IN_FLIGHT],
    padded_row: u32,
}

/// How many frames [`FaceRenderer::submit_frame`] keeps in flight before one must be read.
pub const FRAMES_IN_FLIGHT: usize = 2;

/// The colour target's format: an app that presents the face copies [`FaceRenderer::color_texture`] into a surface
/// of this format.
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

fn make_targets(device: &wgpu::Device, t: &RenderTarget) -> Result<Targets, GpuError> {
    let (w, h) = t.size;
    let max = device.limits().max_texture_dimension_2d;
    if w == 0 || h == 0 || w > max || h > max {
        return Err(GpuError::TooLarge(format!("render target {w}x{h} (max {max})")));
    }
    if t.sample_count != 1 && t.sample_count != 4 {
        return Err(GpuError::TooLarge(format!(
            "multisample count {} (1 or 4)",
            t.sample_count
        )));
    }
    if !matches!(
        t.format,
        wgpu::TextureFormat::Rgba8UnormSrgb | wgpu::TextureFormat::Bgra8UnormSrgb
    ) || (t.display && t.format != COLOR_FORMAT)
    {
        return Err(GpuError::TooLarge(format!(
            "colour format {:?}{} (Rgba8UnormSrgb, or Bgra8UnormSrgb without display)",
            t.format,
            if t.display { " for display" } else { "" }
        )));
    }
    let extent = wgpu::Extent3d {
        width: w,
        height: h,
        depth_or_array_layers: 1,
    };
    let mut usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC;
    if t.display {
        usage |= wgpu::TextureUsages::TEXTURE_BINDING;
    }
    let view_formats: &[wgpu::TextureFormat] = if t.display {
        &[wgpu::TextureFormat::Rgba8Unorm]
    } else {
        &[]
    };
    let color = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("colour"),
        size: extent,
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: t.format,
        usage,
        view_formats,
    });
    let display_view = t.display.then(|| {
        color.create_view(&wgpu::TextureViewDescriptor {
            format: Some(wgpu::TextureFormat::Rgba8Unorm),
            ..Default::default()
        })
    });
    let msaa_view = (t.sample_count > 1).then(|| {
        device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some("colour (multisampled)"),
                size: extent,
                mip_level_count: 1,
                sample_count: t.sample_count,
                dimension: wgpu::TextureDimension::D2,
                format: t.format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            })
            .create_view(&Default::default())
    });
    let depth = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("depth"),
        size: extent,
        mip_level_count: 1,
        sample_count: t.sample_count,
        dimension: wgpu::TextureDimension::D2,
        format: DEPTH_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
        view_formats: &[],
    });
    let padded_row = (w * 4).div_ceil(256) * 256;
    let readback = std::array::from_fn(|_| {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("pixels"),
            size: padded_row as u64 * h as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    });
    Ok(Targets {
        color_view: color.create_view(&Default::default()),
        color,
        display_view,
        msaa_view,
        depth_view: depth.create_view(&Default::default()),
        readback,
        padded_row,
    })
}

/// Draws one deformed mesh into its own colour target (offscreen for video files, or a texture a UI shows).
///
/// Per-vertex colours are linear RGB; alpha is the material's gloss in [0, 1] (0 matte skin … 1 wet eye), which
/// sets the strength and sharpness of the key light's highlight.
pub struct FaceRenderer {
    pipeline: wgpu::RenderPipeline,
    /// The same with back faces culled, for the closed prefix of the mesh.
    culled_pipeline: wgpu::RenderPipeline,
    /// Triangles at the start of the index buffer that form closed, outward-wound surfaces.
    closed_triangles: u32,
    bind_group: wgpu::BindGroup,
    camera: wgpu::Buffer,
    colors: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
    target: RenderTarget,
    targets: Targets,
    last_camera: Option<RenderCamera>,
    /// Submitted frames not read yet: readback slot and submission, oldest first.
    in_flight: std::collections::VecDeque<(usize, wgpu::SubmissionIndex)>,
    next_slot: usize,
}

impl FaceRenderer {
    /// A renderer for a mesh with per-vertex `colors` (linear RGB + gloss) and `triangles`, into `size` pixels for
    /// readback ([`RenderTarget::offscreen`]).
    pub fn new(
        device: &wgpu::Device,
        colors: &[[f32; 4]],
        triangles: &[[u32; 3]],
        size: (u32, u32),
    ) -> Result<Self, GpuError> {
        Self::with_target(device, colors, triangles, RenderTarget::offscreen(size))
    }

    /// A renderer into the colour target `target` describes.
    pub fn with_target(
        device: &wgpu::Device,
        colors: &[[f32; 4]],
        triangles: &[[u32; 3]],
        target: RenderTarget,
    ) -> Result<Self, GpuError> {
        if triangles.is_empty() || colors.is_empty() {
            return Err(GpuError::TooLarge("an empty mesh".into()));
        }
        let targets = make_targets(device, &target)?;
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("render_face.wgsl"),
            source: wgpu::ShaderSource::Wgsl(RENDER_FACE_WGSL.into()),
        });
        let colors_layout = wgpu::VertexBufferLayout {
            array_stride: 16,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &[wgpu::VertexAttribute {
                format: wgpu::VertexFormat::Float32x4,
                offset: 0,
                shader_location: 2,
            }],
        };
        // One explicit layout, so the camera's bind group fits both pipelines.
        let camera_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("render_face camera"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: NonZeroU64::new(size_of::<CameraUniform>() as u64),
                },
                count: None,
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("render_face"),
            bind_group_layouts: &[Some(&camera_layout)],
            immediate_size: 0,
        });
        let make_pipeline = |cull: Option<wgpu::Face>| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("render_face"),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("render_face_vs"),
                    compilation_options: Default::default(),
                    buffers: &[Some(GpuDeformer::vertex_buffer_layout()), Some(colors_layout.clone())],
                },
                primitive: wgpu::PrimitiveState {
                    cull_mode: cull,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(true),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: wgpu::MultisampleState {
                    count: target.sample_count,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("render_face_fs"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: target.format,
                        blend: None,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let pipeline = make_pipeline(None);
        let culled_pipeline = make_pipeline(Some(wgpu::Face::Back));
        let camera = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("camera"),
            size: size_of::<CameraUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("render_face"),
            layout: &camera_layout,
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
        Ok(FaceRenderer {
            pipeline,
            culled_pipeline,
            closed_triangles: 0,
            bind_group,
            camera,
            colors,
            indices,
            index_count: triangles.len() as u32 * 3,
            target,
            targets,
            last_camera: None,
            in_flight: Default::default(),
            next_slot: 0,
        })
    }

    /// Declares the first `triangles` triangles a closed surface wound counter-clockwise seen from outside (the head's
    /// skin): they are drawn with back faces culled, which spares the rasterizer about half of them. The rest (open
    /// parts seen from both sides: mouth, teeth, eyes) stay two-sided. Default 0: everything two-sided.
    pub fn set_closed_triangles(&mut self, triangles: usize) {
        self.closed_triangles = (triangles as u32).min(self.index_count / 3);
    }

    /// The target's size in pixels.
    pub fn size(&self) -> (u32, u32) {
        self.target.size
    }

    /// Changes the target's size (a window's viewport was resized); the camera keeps its settings.
    pub fn resize(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, size: (u32, u32)) -> Result<(), GpuError> {
        if size == self.target.size {
            return Ok(());
        }
        if !self.in_flight.is_empty() {
            return Err(GpuError::Readback(
                "resize with frames in flight: read them first".into(),
            ));
        }
        let target = RenderTarget { size, ..self.target };
        self.targets = make_targets(device, &target)?;
        self.target = target;
        if let Some(c) = self.last_camera {
            self.set_camera(queue, &c);
        }
        Ok(())
    }

    /// The colour image as an `Rgba8Unorm` view of sRGB-encoded values, for egui-wgpu's `register_native_texture`;
    /// `None` unless the target was made with [`RenderTarget::display`].
    pub fn display_view(&self) -> Option<&wgpu::TextureView> {
        self.targets.display_view.as_ref()
    }

    /// The resolved colour target ([`RenderTarget::format`], [`FaceRenderer::size`], `COPY_SRC`), drawn by
    /// [`FaceRenderer::encode_draw`]: an app copies it into its own surface or texture.
    pub fn color_texture(&self) -> &wgpu::Texture {
        &self.targets.color
    }

    /// Sets the camera.
    pub fn set_camera(&mut self, queue: &wgpu::Queue, camera: &RenderCamera) {
        let (w, h) = self.target.size;
        let u = camera.uniform(w as f32 / h as f32);
        queue.write_buffer(&self.camera, 0, bytemuck::bytes_of(&u));
        self.last_camera = Some(*camera);
    }

    /// Records drawing `deformer`'s vertices into the colour target (resolved when multisampled).
    pub fn encode_draw(&self, encoder: &mut wgpu::CommandEncoder, deformer: &GpuDeformer) {
        let t = &self.targets;
        let (view, resolve_target) = match &t.msaa_view {
            Some(m) => (m, Some(&t.color_view)),
            None => (&t.color_view, None),
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("render_face"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                resolve_target,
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
                view: &t.depth_view,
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
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_vertex_buffer(0, deformer.vertex_buffer().slice(..));
        pass.set_vertex_buffer(1, self.colors.slice(..));
        pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
        let split = self.closed_triangles * 3;
        if split > 0 {
            pass.set_pipeline(&self.culled_pipeline);
            pass.draw_indexed(0..split, 0, 0..1);
        }
        if split < self.index_count {
            pass.set_pipeline(&self.pipeline);
            pass.draw_indexed(split..self.index_count, 0, 0..1);
        }
    }

    fn encode_copy(&self, encoder: &mut wgpu::CommandEncoder, slot: usize) {
        let t = &self.targets;
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &t.color,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &t.readback[slot],
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(t.padded_row),
                    rows_per_image: Some(self.target.size.1),
                },
            },
            wgpu::Extent3d {
                width: self.target.size.0,
                height: self.target.size.1,
                depth_or_array_layers: 1,
            },
        );
    }

    /// Deforms and draws one frame and starts copying its pixels out, without waiting: up to
    /// [`FRAMES_IN_FLIGHT`] frames run while the caller reads earlier ones with [`FaceRenderer::read_frame_rgba`].
    pub fn submit_frame(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        deformer: &GpuDeformer,
        points: &[Vec3],
        rigid: &[hypoface_core::RigidTransform],
    ) -> Result<(), GpuError> {
        deformer.update(queue, points, rigid)?;
        self.submit(device, queue, deformer, true)
    }

    /// Like [`FaceRenderer::submit_frame`] for a mesh another renderer has just deformed: draws `deformer`'s current
    /// vertices without running the compute passes again (a second view of the same frame).
    pub fn submit_view(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        deformer: &GpuDeformer,
    ) -> Result<(), GpuError> {
        self.submit(device, queue, deformer, false)
    }

    fn submit(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        deformer: &GpuDeformer,
        deform: bool,
    ) -> Result<(), GpuError> {
        if self.in_flight.len() >= FRAMES_IN_FLIGHT {
            return Err(GpuError::Readback(format!(
                "{FRAMES_IN_FLIGHT} frames in flight: read one before submitting another"
            )));
        }
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        if deform {
            deformer.encode(&mut encoder);
        }
        self.encode_draw(&mut encoder, deformer);
        let slot = self.next_slot;
        self.encode_copy(&mut encoder, slot);
        let index = queue.submit([encoder.finish()]);
        self.in_flight.push_back((slot, index));
        self.next_slot = (slot + 1) % FRAMES_IN_FLIGHT;
        Ok(())
    }

    /// Frames submitted and not read yet.
    pub fn frames_in_flight(&self) -> usize {
        self.in_flight.len()
    }

    /// Waits for the oldest submitted frame and puts its pixels into `out` as tightly packed sRGB RGBA bytes (row 0
    /// at the top). `Ok(false)` when no frame is in flight.
    pub fn read_frame_rgba(&mut self, device: &wgpu::Device, out: &mut Vec<u8>) -> Result<bool, GpuError> {
        let Some((slot, index)) = self.in_flight.pop_front() else {
            return Ok(false);
        };
        let buffer = &self.targets.readback[slot];
        let slice = buffer.slice(..);
        crate::deformer::map_for_reading(device, &slice, Some(index))?;
        let (w, h) = self.target.size;
        let row_bytes = (w * 4) as usize;
        out.clear();
        out.reserve(row_bytes * h as usize);
        {
            let view = slice
                .get_mapped_range()
                .map_err(|e| GpuError::Readback(e.to_string()))?;
            for row in view.chunks(self.targets.padded_row as usize).take(h as usize) {
                out.extend_from_slice(&row[..row_bytes]);
            }
        }
        buffer.unmap();
        Ok(true)
    }

    /// Records drawing `deformer`'s vertices and copying the image into the first readback buffer.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, deformer: &GpuDeformer) {
        self.encode_draw(encoder, deformer);
        self.encode_copy(encoder, 0);
    }

    /// Deforms and draws one frame, waits, and returns its pixels as tightly packed sRGB RGB bytes (row 0 at the
    /// top). Frames still in flight are read (and dropped) first.
    pub fn frame_rgb(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        deformer: &GpuDeformer,
        points: &[Vec3],
        rigid: &[hypoface_core::RigidTransform],
    ) -> Result<Vec<u8>, GpuError> {
        let mut rgba = Vec::new();
        while self.read_frame_rgba(device, &mut rgba)? {}
        self.submit_frame(device, queue, deformer, points, rigid)?;
        self.read_frame_rgba(device, &mut rgba)?;
        Ok(rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect())
    }
}
