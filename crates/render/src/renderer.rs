//! Pipelines, per-view buffers and draw recording.

use std::collections::HashMap;

use bytemuck::{Pod, Zeroable};

use crate::frame::{Frame, Outline, Rgba, ViewId};
use crate::trace::{AppendStats, TraceId, TraceSet};

const LINES_WGSL: &str = include_str!("shaders/lines.wgsl");
const SHAPES_WGSL: &str = include_str!("shaders/shapes.wgsl");

/// Per-draw uniform; one 256-byte-aligned slot per draw call (dynamic offset).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct DrawUniform {
    scale_offset: [f32; 4],
    color: [f32; 4],
    params: [f32; 4],
    extra: [f32; 4],
}

/// One shape instance, in pixels.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct ShapeInstance {
    a: [f32; 2],
    b: [f32; 2],
    /// radius px, outline width px, kind (0 capsule, 1 rectangle), unused.
    shape: [f32; 4],
    fill: [f32; 4],
    outline: [f32; 4],
}

const KIND_CAPSULE: f32 = 0.0;
const KIND_RECT: f32 = 1.0;

#[derive(Clone, Debug)]
enum DrawCmd {
    Shapes {
        slot: u32,
        instances: std::ops::Range<u32>,
    },
    Polyline {
        slot: u32,
        first_vertex: u64,
        segments: u32,
    },
    Trace {
        slot: u32,
        id: TraceId,
        level: usize,
        first_point: u64,
        segments: u32,
    },
}

/// A buffer that is rewritten every frame and reallocated when too small.
struct FrameBuffer {
    buffer: wgpu::Buffer,
    size: u64,
    usage: wgpu::BufferUsages,
    label: &'static str,
}

impl FrameBuffer {
    fn new(
        device: &wgpu::Device,
        label: &'static str,
        usage: wgpu::BufferUsages,
        size: u64,
    ) -> Self {
        let usage = usage | wgpu::BufferUsages::COPY_DST;
        let size = size.max(256);
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage,
            mapped_at_creation: false,
        });
        Self {
            buffer,
            size,
            usage,
            label,
        }
    }

    /// Uploads `data`; returns true when the buffer was reallocated.
    fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, data: &[u8]) -> bool {
        let needed = (data.len() as u64).next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT);
        let grew = needed > self.size;
        if grew {
            *self = Self::new(device, self.label, self.usage, needed.next_power_of_two());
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
    uniform_stride: u64,
    target_format: wgpu::TextureFormat,
    sample_count: u32,
    /// Colours are given in linear space; a non-sRGB target gets them sRGB-encoded.
    encode_srgb: bool,
    traces: TraceSet,
    views: HashMap<ViewId, ViewGpu>,
}

impl Renderer {
    pub fn new(
        device: &wgpu::Device,
        target_format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Self {
        let bind_group_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("brazo-render draw uniform"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: true,
                    min_binding_size: wgpu::BufferSize::new(size_of::<DrawUniform>() as u64),
                },
                count: None,
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("brazo-render"),
            bind_group_layouts: &[Some(&bind_group_layout)],
            immediate_size: 0,
        });
        let lines = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("brazo-render lines.wgsl"),
            source: wgpu::ShaderSource::Wgsl(LINES_WGSL.into()),
        });
        let shapes = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("brazo-render shapes.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SHAPES_WGSL.into()),
        });

        let trace_attr0 = [wgpu::VertexAttribute {
            format: wgpu::VertexFormat::Float32x2,
            offset: 0,
            shader_location: 0,
        }];
        let trace_attr1 = [wgpu::VertexAttribute {
            format: wgpu::VertexFormat::Float32x2,
            offset: 0,
            shader_location: 1,
        }];
        let trace_buffers = [
            Some(instance_layout(8, &trace_attr0)),
            Some(instance_layout(8, &trace_attr1)),
        ];
        let poly_attr0 = [wgpu::VertexAttribute {
            format: wgpu::VertexFormat::Float32x3,
            offset: 0,
            shader_location: 0,
        }];
        let poly_attr1 = [wgpu::VertexAttribute {
            format: wgpu::VertexFormat::Float32x3,
            offset: 0,
            shader_location: 1,
        }];
        let poly_buffers = [
            Some(instance_layout(12, &poly_attr0)),
            Some(instance_layout(12, &poly_attr1)),
        ];
        let shape_attrs = wgpu::vertex_attr_array![
            0 => Float32x2, 1 => Float32x2, 2 => Float32x4, 3 => Float32x4, 4 => Float32x4
        ];
        let shape_buffers = [Some(instance_layout(
            size_of::<ShapeInstance>() as u64,
            &shape_attrs,
        ))];

        let make = |label: &str,
                    module: &wgpu::ShaderModule,
                    vs: &str,
                    buffers: &[Option<wgpu::VertexBufferLayout<'_>>]| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module,
                    entry_point: Some(vs),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    buffers,
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleStrip,
                    ..wgpu::PrimitiveState::default()
                },
                depth_stencil: None,
                multisample: wgpu::MultisampleState {
                    count: sample_count,
                    ..wgpu::MultisampleState::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module,
                    entry_point: Some("fs_main"),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: target_format,
                        blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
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
        let uniform_stride = (size_of::<DrawUniform>() as u64).next_multiple_of(align.max(16));
        Self {
            trace_pipeline,
            polyline_pipeline,
            shape_pipeline,
            bind_group_layout,
            uniform_stride,
            target_format,
            sample_count,
            encode_srgb: !target_format.is_srgb(),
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
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        view: ViewId,
        frame: &Frame,
    ) {
        let vp = [frame.viewport_px[0].max(1.0), frame.viewport_px[1].max(1.0)];
        let t = &frame.screen_from_world;
        let mut uniforms: Vec<DrawUniform> = Vec::new();
        let mut shapes: Vec<ShapeInstance> = Vec::new();
        let mut poly_vertices: Vec<[f32; 3]> = Vec::new();
        let mut draws: Vec<DrawCmd> = Vec::new();
        let base = DrawUniform {
            scale_offset: [1.0, 1.0, 0.0, 0.0],
            color: [0.0; 4],
            params: [vp[0], vp[1], 0.0, 0.0],
            extra: [1.0, 0.0, 0.0, 0.0],
        };
        uniforms.push(base); // slot 0: shapes

        // Background shapes: bands, grid, markers.
        let world_lo = t.invert([0.0, f64::from(vp[1])]);
        let world_hi = t.invert([f64::from(vp[0]), 0.0]);
        let fringe = 4.0;
        for band in &frame.bands {
            let x0 = t.apply([band.x0, 0.0])[0] as f32;
            let x1 = t.apply([band.x1, 0.0])[0] as f32;
            let c = self.color(band.color);
            shapes.push(rect([x0.min(x1), -fringe], [x0.max(x1), vp[1] + fringe], c));
        }
        if let Some(grid) = &frame.grid {
            let c = self.color(grid.color);
            let r = 0.5 * grid.width_px;
            for axis in 0..2 {
                let spacing = grid.spacing[axis];
                let (lo, hi) = (
                    world_lo[axis].min(world_hi[axis]),
                    world_lo[axis].max(world_hi[axis]),
                );
                if spacing <= 0.0
                    || !spacing.is_finite()
                    || (hi - lo) / spacing > f64::from(vp[axis])
                {
                    continue;
                }
                let mut k = (lo / spacing).ceil();
                while k * spacing <= hi {
                    let mut p = [0.0; 2];
                    p[axis] = k * spacing;
                    let px = t.apply(p)[axis] as f32;
                    let (a, b) = if axis == 0 {
                        ([px - r, -fringe], [px + r, vp[1] + fringe])
                    } else {
                        ([-fringe, px - r], [vp[0] + fringe, px + r])
                    };
                    shapes.push(rect(a, b, c));
                    k += 1.0;
                }
            }
        }
        for marker in &frame.markers {
            let x = t.apply([marker.x, 0.0])[0] as f32;
            let r = 0.5 * marker.width_px;
            shapes.push(rect(
                [x - r, -fringe],
                [x + r, vp[1] + fringe],
                self.color(marker.color),
            ));
        }
        let background = shapes.len() as u32;
        if background > 0 {
            draws.push(DrawCmd::Shapes {
                slot: 0,
                instances: 0..background,
            });
        }

        // Traces.
        for td in &frame.traces {
            let Some(trace) = self.traces.get(td.id) else {
                continue;
            };
            // px = local_x * sx + ox for trace-local x, composed in f64.
            let sx = td.x_scale * t.scale[0];
            let ox =
                (f64::from(trace.origin[0]) * td.x_scale + td.x_offset) * t.scale[0] + t.offset[0];
            let sy = t.scale[1];
            let oy = f64::from(trace.origin[1]) * sy + t.offset[1];
            let local_x0 = (0.0 - ox) / sx;
            let local_x1 = (f64::from(vp[0]) - ox) / sx;
            let Some(span) = trace.span(local_x0, local_x1, sx) else {
                continue;
            };
            let slot = uniforms.len() as u32;
            let (half_width, coverage) = line_width(td.width_px);
            uniforms.push(DrawUniform {
                scale_offset: [sx as f32, sy as f32, ox as f32, oy as f32],
                color: self.color(td.color),
                params: [vp[0], vp[1], half_width, 0.0],
                extra: [coverage, 0.0, 0.0, 0.0],
            });
            draws.push(DrawCmd::Trace {
                slot,
                id: td.id,
                level: span.level,
                first_point: span.points.start,
                segments: (span.points.end - span.points.start - 1) as u32,
            });
        }

        // Immediate polylines, transformed to pixels here (with the distance along the line).
        for line in &frame.polylines {
            if line.points.len() < 2 {
                continue;
            }
            let first_vertex = poly_vertices.len() as u64;
            let mut dist = 0.0f32;
            let mut prev: Option<[f32; 2]> = None;
            for p in &line.points {
                let q = t.apply_f32(*p);
                if let Some(pr) = prev {
                    dist += glam::Vec2::from(q).distance(glam::Vec2::from(pr));
                }
                poly_vertices.push([q[0], q[1], dist]);
                prev = Some(q);
            }
            let slot = uniforms.len() as u32;
            let (half_width, coverage) = line_width(line.width_px);
            uniforms.push(DrawUniform {
                scale_offset: [1.0, 1.0, 0.0, 0.0],
                color: self.color(line.color),
                params: [
                    vp[0],
                    vp[1],
                    half_width,
                    line.dash_px.unwrap_or(0.0).max(0.0),
                ],
                extra: [coverage, 0.0, 0.0, 0.0],
            });
            draws.push(DrawCmd::Polyline {
                slot,
                first_vertex,
                segments: line.points.len() as u32 - 1,
            });
        }

        // Foreground shapes: capsules, then discs.
        let fg_start = shapes.len() as u32;
        for c in &frame.capsules {
            let r = c.radius.to_px(t);
            shapes.push(self.capsule(t.apply_f32(c.a), t.apply_f32(c.b), r, c.color, c.outline));
        }
        for d in &frame.discs {
            let p = t.apply_f32(d.centre);
            let r = d.radius.to_px(t);
            shapes.push(self.capsule(p, p, r, d.fill, d.outline));
        }
        let fg_end = shapes.len() as u32;
        if fg_end > fg_start {
            draws.push(DrawCmd::Shapes {
                slot: 0,
                instances: fg_start..fg_end,
            });
        }

        // Upload.
        let stride = self.uniform_stride as usize;
        let mut uniform_bytes = vec![0u8; stride * uniforms.len()];
        for (i, u) in uniforms.iter().enumerate() {
            uniform_bytes[i * stride..i * stride + size_of::<DrawUniform>()]
                .copy_from_slice(bytemuck::bytes_of(u));
        }
        let layout = &self.bind_group_layout;
        let view_gpu = self.views.entry(view).or_insert_with(|| {
            let uniforms = FrameBuffer::new(
                device,
                "brazo-render uniforms",
                wgpu::BufferUsages::UNIFORM,
                4096,
            );
            let bind_group = uniform_bind_group(device, layout, &uniforms.buffer);
            ViewGpu {
                bind_group,
                uniforms,
                shapes: FrameBuffer::new(
                    device,
                    "brazo-render shapes",
                    wgpu::BufferUsages::VERTEX,
                    4096,
                ),
                polylines: FrameBuffer::new(
                    device,
                    "brazo-render polylines",
                    wgpu::BufferUsages::VERTEX,
                    4096,
                ),
                draws: Vec::new(),
            }
        });
        if view_gpu.uniforms.write(device, queue, &uniform_bytes) {
            view_gpu.bind_group = uniform_bind_group(device, layout, &view_gpu.uniforms.buffer);
        }
        view_gpu
            .shapes
            .write(device, queue, bytemuck::cast_slice(&shapes));
        view_gpu
            .polylines
            .write(device, queue, bytemuck::cast_slice(&poly_vertices));
        view_gpu.draws = draws;
    }

    /// Record draw commands for a view into an existing render pass. The caller sets the viewport
    /// (and scissor) to the area described by the frame's `viewport_px`.
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>, view: ViewId) {
        let Some(v) = self.views.get(&view) else {
            return;
        };
        let stride = self.uniform_stride;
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

    fn color(&self, c: Rgba) -> [f32; 4] {
        if self.encode_srgb {
            [
                srgb_from_linear(c[0]),
                srgb_from_linear(c[1]),
                srgb_from_linear(c[2]),
                c[3],
            ]
        } else {
            c
        }
    }

    fn capsule(
        &self,
        a: [f32; 2],
        b: [f32; 2],
        radius_px: f32,
        fill: Rgba,
        outline: Option<Outline>,
    ) -> ShapeInstance {
        let (ow, oc) = outline.map_or((0.0, [0.0; 4]), |o| (o.width_px.max(0.0), o.color));
        ShapeInstance {
            a,
            b,
            shape: [radius_px.max(0.0), ow, KIND_CAPSULE, 0.0],
            fill: self.color(fill),
            outline: self.color(oc),
        }
    }
}

fn rect(a: [f32; 2], b: [f32; 2], color: [f32; 4]) -> ShapeInstance {
    ShapeInstance {
        a,
        b,
        shape: [0.0, 0.0, KIND_RECT, 0.0],
        fill: color,
        outline: [0.0; 4],
    }
}

/// Half width in px and coverage scale: lines thinner than 1 px are drawn 1 px wide, fainter.
fn line_width(width_px: f32) -> (f32, f32) {
    let w = width_px.max(0.0);
    if w < 1.0 {
        (0.5, w)
    } else {
        (0.5 * w, 1.0)
    }
}

fn srgb_from_linear(c: f32) -> f32 {
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

fn instance_layout<'a>(
    stride: u64,
    attributes: &'a [wgpu::VertexAttribute],
) -> wgpu::VertexBufferLayout<'a> {
    wgpu::VertexBufferLayout {
        array_stride: stride,
        step_mode: wgpu::VertexStepMode::Instance,
        attributes,
    }
}

fn uniform_bind_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    buffer: &wgpu::Buffer,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("brazo-render uniforms"),
        layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                buffer,
                offset: 0,
                size: wgpu::BufferSize::new(size_of::<DrawUniform>() as u64),
            }),
        }],
    })
}
