//! The 2-D renderer's GPU side: its pipelines, the GPU-resident traces and each view's
//! per-frame buffers. [`Renderer::prepare`] compiles a frame ([`crate::compile`], GPU-free)
//! and uploads it; [`Renderer::paint`] records its draws into a render pass.

use std::collections::HashMap;

use crate::compile::{Batch, DrawCmd, DrawUniform, FrameCompiler, ShapeInstance};
use crate::frame::{Frame, ViewId};
use crate::pipeline::{instance_layout, uniform_bind_group, PipelineSpec};
use crate::trace::{AppendStats, TraceId, TraceSet};

const LINES_WGSL: &str = include_str!("shaders/lines.wgsl");
const SHAPES_WGSL: &str = include_str!("shaders/shapes.wgsl");

/// A buffer that is rewritten every frame and reallocated when too small.
pub(crate) struct FrameBuffer {
    pub(crate) buffer: wgpu::Buffer,
    size: u64,
    /// The device's `max_buffer_size`: growth stops there (callers never write more).
    max_size: u64,
    usage: wgpu::BufferUsages,
    label: &'static str,
}

impl FrameBuffer {
    pub(crate) fn new(
        device: &wgpu::Device,
        label: &'static str,
        usage: wgpu::BufferUsages,
        size: u64,
        max_size: u64,
    ) -> Self {
        let usage = usage | wgpu::BufferUsages::COPY_DST;
        let size = size.max(256).min(max_size);
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage,
            mapped_at_creation: false,
        });
        Self {
            buffer,
            size,
            max_size,
            usage,
            label,
        }
    }

    /// Uploads `data`; returns true when the buffer was reallocated.
    pub(crate) fn write(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        data: &[u8],
    ) -> bool {
        let needed = (data.len() as u64).next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT);
        let grew = needed > self.size;
        if grew {
            debug_assert!(needed <= self.max_size, "{}: {needed} bytes", self.label);
            let size = needed.next_power_of_two().min(self.max_size).max(needed);
            *self = Self::new(device, self.label, self.usage, size, self.max_size);
        }
        if !data.is_empty() {
            if data.len() as u64 == needed {
                queue.write_buffer(&self.buffer, 0, data);
            } else {
                let mut padded = data.to_vec();
                padded.resize(needed as usize, 0);
                queue.write_buffer(&self.buffer, 0, &padded);
            }
        }
        grew
    }
}

struct ViewGpu {
    uniforms: FrameBuffer,
    bind_group: wgpu::BindGroup,
    shapes: FrameBuffer,
    polylines: FrameBuffer,
    draws: Vec<DrawCmd>,
}

/// The renderer: pipelines for one device and target format, GPU-resident traces and each
/// view's per-frame buffers.
pub struct Renderer {
    trace_pipeline: wgpu::RenderPipeline,
    polyline_pipeline: wgpu::RenderPipeline,
    shape_pipeline: wgpu::RenderPipeline,
    bind_group_layout: wgpu::BindGroupLayout,
    target_format: wgpu::TextureFormat,
    sample_count: u32,
    /// The target's colour encoding and the device's limits.
    compiler: FrameCompiler,
    traces: TraceSet,
    views: HashMap<ViewId, ViewGpu>,
}

impl Renderer {
    /// Most grid lines [`Self::prepare`] draws on one axis (also at most one every 2 px).
    pub const MAX_GRID_LINES_PER_AXIS: usize = crate::compile::MAX_GRID_LINES_PER_AXIS;

    /// The pipelines for `target_format` at `sample_count` samples on `device`.
    pub fn new(
        device: &wgpu::Device,
        target_format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Self {
        let bind_group_layout = crate::pipeline::uniform_layout(
            device,
            "brazo-render draw uniform",
            size_of::<DrawUniform>() as u64,
            true,
        );
        let layout =
            crate::pipeline::pipeline_layout(device, "brazo-render", &[&bind_group_layout]);
        let lines = crate::pipeline::shader(device, "brazo-render lines.wgsl", LINES_WGSL);
        let shapes = crate::pipeline::shader(device, "brazo-render shapes.wgsl", SHAPES_WGSL);
        // A segment reads its two end points from one buffer bound twice (at i and i + 1).
        let end = |format, shader_location| {
            [wgpu::VertexAttribute {
                format,
                offset: 0,
                shader_location,
            }]
        };
        let (trace0, trace1) = (
            end(wgpu::VertexFormat::Float32x2, 0),
            end(wgpu::VertexFormat::Float32x2, 1),
        );
        let (poly0, poly1) = (
            end(wgpu::VertexFormat::Float32x3, 0),
            end(wgpu::VertexFormat::Float32x3, 1),
        );
        let trace_buffers = [
            Some(instance_layout(8, &trace0)),
            Some(instance_layout(8, &trace1)),
        ];
        let poly_buffers = [
            Some(instance_layout(12, &poly0)),
            Some(instance_layout(12, &poly1)),
        ];
        let shape_attrs = wgpu::vertex_attr_array![
            0 => Float32x2, 1 => Float32x2, 2 => Float32x4, 3 => Float32x4, 4 => Float32x4
        ];
        let shape_buffers = [Some(instance_layout(
            size_of::<ShapeInstance>() as u64,
            &shape_attrs,
        ))];
        let make = |label, module, vertex, buffers| {
            PipelineSpec {
                label,
                layout: &layout,
                module,
                vertex,
                fragment: "fs_main",
                buffers,
                topology: wgpu::PrimitiveTopology::TriangleStrip,
                cull: None,
                depth: None,
                sample_count,
                format: target_format,
                blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
            }
            .build(device)
        };
        let trace_pipeline = make("brazo-render traces", &lines, "vs_trace", &trace_buffers);
        let polyline_pipeline = make(
            "brazo-render polylines",
            &lines,
            "vs_polyline",
            &poly_buffers,
        );
        let shape_pipeline = make("brazo-render shapes", &shapes, "vs_main", &shape_buffers);

        let align = u64::from(device.limits().min_uniform_buffer_offset_alignment);
        Self {
            trace_pipeline,
            polyline_pipeline,
            shape_pipeline,
            bind_group_layout,
            target_format,
            sample_count,
            compiler: FrameCompiler {
                encode_srgb: !target_format.is_srgb(),
                max_buffer_bytes: device.limits().max_buffer_size,
                uniform_stride: (size_of::<DrawUniform>() as u64).next_multiple_of(align.max(16)),
            },
            traces: TraceSet::default(),
            views: HashMap::new(),
        }
    }

    /// The GPU-resident traces.
    pub fn traces(&mut self) -> &mut TraceSet {
        &mut self.traces
    }

    /// A new trace with room for `capacity_hint` samples before its buffers grow.
    pub fn create_trace(&mut self, device: &wgpu::Device, capacity_hint: usize) -> TraceId {
        self.traces.create(device, capacity_hint)
    }

    /// Appends samples (world coordinates) to a trace; see [`AppendStats`].
    ///
    /// # Panics
    /// If `id` was not created by this renderer.
    pub fn append_trace(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        id: TraceId,
        samples: &[[f32; 2]],
    ) -> AppendStats {
        self.traces.append(device, queue, id, samples)
    }

    /// Forgets a trace's samples (its buffers are kept).
    ///
    /// # Panics
    /// If `id` was not created by this renderer.
    pub fn clear_trace(&mut self, id: TraceId) {
        self.traces.clear(id);
    }

    /// Number of samples in a trace.
    pub fn trace_len(&self, id: TraceId) -> usize {
        self.traces.len(id)
    }

    /// Upload this frame's immediate geometry and view uniforms for one view.
    ///
    /// Bounded for any frame, whatever its numbers: each viewport side is clamped to
    /// `1..=65536` px; a grid draws at most one line every 2 px and at most
    /// [`Self::MAX_GRID_LINES_PER_AXIS`] lines per axis (a denser grid, or one whose lines are no
    /// longer distinct in f64, is not drawn on that axis); bands, markers, grid lines, capsules,
    /// discs and polylines are clipped in f64 to the viewport plus a few pixels before their
    /// conversion to f32 pixels, and skipped where a coordinate, radius or width is not finite;
    /// every per-frame buffer stays within the device's `max_buffer_size` (what would not fit is
    /// left out, the last shapes of the frame first).
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        view: ViewId,
        frame: &Frame,
    ) {
        let batch = self.compiler.compile(frame, &self.traces);
        self.upload(device, queue, view, batch);
    }

    /// Writes a frame's buffers for one view.
    fn upload(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, view: ViewId, batch: Batch) {
        let stride = self.compiler.uniform_stride as usize;
        let mut uniform_bytes = vec![0u8; stride * batch.uniforms.len()];
        for (i, u) in batch.uniforms.iter().enumerate() {
            uniform_bytes[i * stride..i * stride + size_of::<DrawUniform>()]
                .copy_from_slice(bytemuck::bytes_of(u));
        }
        let layout = &self.bind_group_layout;
        let max_bytes = self.compiler.max_buffer_bytes;
        let view_gpu = self.views.entry(view).or_insert_with(|| {
            let new = |label, usage| FrameBuffer::new(device, label, usage, 4096, max_bytes);
            let uniforms = new("brazo-render uniforms", wgpu::BufferUsages::UNIFORM);
            let bind_group = uniform_bind_group(device, layout, &uniforms.buffer);
            ViewGpu {
                bind_group,
                uniforms,
                shapes: new("brazo-render shapes", wgpu::BufferUsages::VERTEX),
                polylines: new("brazo-render polylines", wgpu::BufferUsages::VERTEX),
                draws: Vec::new(),
            }
        });
        if view_gpu.uniforms.write(device, queue, &uniform_bytes) {
            view_gpu.bind_group = uniform_bind_group(device, layout, &view_gpu.uniforms.buffer);
        }
        view_gpu
            .shapes
            .write(device, queue, bytemuck::cast_slice(&batch.shapes));
        view_gpu
            .polylines
            .write(device, queue, bytemuck::cast_slice(&batch.poly_vertices));
        view_gpu.draws = batch.draws;
    }

    /// Record draw commands for a view into an existing render pass. The caller sets the viewport
    /// (and scissor) to the area described by the frame's `viewport_px`.
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>, view: ViewId) {
        let Some(v) = self.views.get(&view) else {
            return;
        };
        let stride = self.compiler.uniform_stride;
        for draw in &v.draws {
            match draw {
                DrawCmd::Shapes { slot, instances } => {
                    pass.set_pipeline(&self.shape_pipeline);
                    pass.set_bind_group(0, &v.bind_group, &[(u64::from(*slot) * stride) as u32]);
                    pass.set_vertex_buffer(0, v.shapes.buffer.slice(..));
                    pass.draw(0..4, instances.clone());
                }
                DrawCmd::Polyline {
                    slot,
                    first_vertex,
                    segments,
                } => {
                    pass.set_pipeline(&self.polyline_pipeline);
                    pass.set_bind_group(0, &v.bind_group, &[(u64::from(*slot) * stride) as u32]);
                    let s = 12;
                    let buf = &v.polylines.buffer;
                    let n = u64::from(*segments);
                    pass.set_vertex_buffer(0, buf.slice(first_vertex * s..(first_vertex + n) * s));
                    pass.set_vertex_buffer(
                        1,
                        buf.slice((first_vertex + 1) * s..(first_vertex + n + 1) * s),
                    );
                    pass.draw(0..4, 0..*segments);
                }
                DrawCmd::Trace {
                    slot,
                    id,
                    level,
                    first_point,
                    segments,
                } => {
                    let Some(trace) = self.traces.get(*id) else {
                        continue;
                    };
                    let buf = &trace.levels[*level];
                    let n = u64::from(*segments);
                    // The trace may have been cleared since `prepare`.
                    if first_point + n + 1 > buf.len {
                        continue;
                    }
                    pass.set_pipeline(&self.trace_pipeline);
                    pass.set_bind_group(0, &v.bind_group, &[(u64::from(*slot) * stride) as u32]);
                    let s = 8;
                    pass.set_vertex_buffer(
                        0,
                        buf.buffer.slice(first_point * s..(first_point + n) * s),
                    );
                    pass.set_vertex_buffer(
                        1,
                        buf.buffer
                            .slice((first_point + 1) * s..(first_point + n + 1) * s),
                    );
                    pass.draw(0..4, 0..*segments);
                }
            }
        }
    }

    /// Convenience for tests and screenshots: clears `target` and draws one view into it.
    /// `target` must have the renderer's format and `frame.viewport_px` as its size.
    pub fn render_to_view(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        target: &wgpu::TextureView,
        clear: [f64; 4],
        view: ViewId,
        frame: &Frame,
    ) {
        self.prepare(device, queue, view, frame);
        let msaa = (self.sample_count > 1).then(|| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some("brazo-render msaa"),
                    size: wgpu::Extent3d {
                        width: frame.viewport_px[0].max(1.0) as u32,
                        height: frame.viewport_px[1].max(1.0) as u32,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: self.sample_count,
                    dimension: wgpu::TextureDimension::D2,
                    format: self.target_format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                    view_formats: &[],
                })
                .create_view(&wgpu::TextureViewDescriptor::default())
        });
        let (view_tex, resolve) = match &msaa {
            Some(m) => (m, Some(target)),
            None => (target, None),
        };
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("brazo-render render_to_view"),
        });
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("brazo-render render_to_view"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: view_tex,
                    depth_slice: None,
                    resolve_target: resolve,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: clear[0],
                            g: clear[1],
                            b: clear[2],
                            a: clear[3],
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            self.paint(&mut pass, view);
        }
        queue.submit(Some(encoder.finish()));
    }

    /// Number of draw calls recorded for a view by the last `prepare` (for tests and benches).
    pub fn draw_count(&self, view: ViewId) -> usize {
        self.views.get(&view).map_or(0, |v| v.draws.len())
    }

    /// Shape instances (bands, grid lines, markers, capsules, discs) the last `prepare` of a view
    /// will draw (for tests and benches).
    pub fn shape_count(&self, view: ViewId) -> usize {
        self.views.get(&view).map_or(0, |v| {
            v.draws
                .iter()
                .map(|d| match d {
                    DrawCmd::Shapes { instances, .. } => instances.len(),
                    _ => 0,
                })
                .sum()
        })
    }

    /// Segments (instances) the last `prepare` of a view will draw for immediate polylines.
    pub fn polyline_segments(&self, view: ViewId) -> u64 {
        self.views.get(&view).map_or(0, |v| {
            v.draws
                .iter()
                .map(|d| match d {
                    DrawCmd::Polyline { segments, .. } => u64::from(*segments),
                    _ => 0,
                })
                .sum()
        })
    }

    /// Segments (instances) the last `prepare` of a view will draw for traces.
    pub fn trace_segments(&self, view: ViewId) -> u64 {
        self.views.get(&view).map_or(0, |v| {
            v.draws
                .iter()
                .map(|d| match d {
                    DrawCmd::Trace { segments, .. } => u64::from(*segments),
                    _ => 0,
                })
                .sum()
        })
    }
}
