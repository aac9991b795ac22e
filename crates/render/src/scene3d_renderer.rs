//! The GPU side of [`Scene3d`]: unit meshes, pipelines, per-view buffers and attachments.
//!
//! [`Scene3dRenderer::encode`] draws a scene into any colour target of the renderer's format,
//! with a depth buffer (and a multisampled colour buffer) of its own, sized to the target. For
//! a pass that has no depth attachment (an egui paint callback), [`Scene3dRenderer::prepare`]
//! draws into a texture of the view's own and [`Scene3dRenderer::paint`] copies it into the pass.

use std::collections::HashMap;

use bytemuck::{Pod, Zeroable};

use crate::compile::srgb_from_linear;
use crate::file_mesh::{self, FileMeshes};
use crate::pipeline::{pipeline_layout, shader, PipelineSpec};
use crate::renderer::FrameBuffer;
use crate::scene3d::{Geometry, LineInstance, MeshInstance, MeshVertex, Scene3d, Scene3dStats};
use crate::ViewId;

const SCENE3D_WGSL: &str = include_str!("shaders/scene3d.wgsl");
const BLIT_WGSL: &str = include_str!("shaders/blit.wgsl");

/// Supported by WebGL2 and every wgpu backend.
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth24Plus;
/// Sides of the cylinder mesh; sphere meshes have this many segments and half as many rings.
const SEGMENTS: u32 = 24;
/// Ambient share of the lighting.
const AMBIENT: f32 = 0.3;

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Globals {
    clip_from_world: [[f32; 4]; 4],
    light: [f32; 4],
    viewport: [f32; 4],
}

/// A unit mesh's vertex and index buffers.
struct Mesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
}

impl Mesh {
    fn new(device: &wgpu::Device, label: &str, vertices: &[MeshVertex], indices: &[u16]) -> Self {
        use wgpu::util::DeviceExt;
        let vertex_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytemuck::cast_slice(vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        // Index data padded to 4 bytes (COPY_BUFFER_ALIGNMENT).
        let mut padded = indices.to_vec();
        if padded.len() % 2 == 1 {
            padded.push(0);
        }
        let index_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytemuck::cast_slice(&padded),
            usage: wgpu::BufferUsages::INDEX,
        });
        Self {
            vertices: vertex_buffer,
            indices: index_buffer,
            index_count: indices.len() as u32,
        }
    }
}

/// The copy of an offscreen-drawn scene into a pass: the texture and sampler's bind group
/// layout, the full-screen pipeline (premultiplied alpha over the pass) and the sampler.
fn blit(
    device: &wgpu::Device,
    target_format: wgpu::TextureFormat,
) -> (wgpu::BindGroupLayout, wgpu::RenderPipeline, wgpu::Sampler) {
    let blit_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("brazo-render scene3d blit"),
        entries: &[
            wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: true },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 1,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                count: None,
            },
        ],
    });
    let blit_module = shader(device, "brazo-render blit.wgsl", BLIT_WGSL);
    let blit_pipeline_layout =
        pipeline_layout(device, "brazo-render scene3d blit", &[&blit_layout]);
    let blit_pipeline = PipelineSpec {
        label: "brazo-render scene3d blit",
        layout: &blit_pipeline_layout,
        module: &blit_module,
        vertex: "vs_main",
        fragment: "fs_main",
        buffers: &[],
        topology: wgpu::PrimitiveTopology::TriangleList,
        cull: None,
        depth: None,
        sample_count: 1,
        format: target_format,
        blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
    }
    .build(device);
    let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("brazo-render scene3d blit"),
        mag_filter: wgpu::FilterMode::Nearest,
        min_filter: wgpu::FilterMode::Nearest,
        ..wgpu::SamplerDescriptor::default()
    });

    (blit_layout, blit_pipeline, sampler)
}

/// A closed cylinder of radius 1 from z = 0 to z = 1: flat-shaded caps, smooth sides.
fn cylinder_mesh() -> (Vec<MeshVertex>, Vec<u16>) {
    let mut v = Vec::new();
    let mut idx = Vec::new();
    let ring = |i: u32| {
        let a = std::f32::consts::TAU * i as f32 / SEGMENTS as f32;
        (a.cos(), a.sin())
    };
    // Sides: pairs (bottom, top) per segment boundary.
    for i in 0..=SEGMENTS {
        let (c, s) = ring(i);
        v.push(MeshVertex {
            position: [c, s, 0.0],
            normal: [c, s, 0.0],
        });
        v.push(MeshVertex {
            position: [c, s, 1.0],
            normal: [c, s, 0.0],
        });
    }
    for i in 0..SEGMENTS as u16 {
        let (b0, t0, b1, t1) = (2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3);
        idx.extend_from_slice(&[b0, b1, t1, b0, t1, t0]);
    }
    // Caps: a centre and a ring each.
    for (z, nz) in [(0.0f32, -1.0f32), (1.0, 1.0)] {
        let centre = v.len() as u16;
        v.push(MeshVertex {
            position: [0.0, 0.0, z],
            normal: [0.0, 0.0, nz],
        });
        for i in 0..SEGMENTS {
            let (c, s) = ring(i);
            v.push(MeshVertex {
                position: [c, s, z],
                normal: [0.0, 0.0, nz],
            });
        }
        for i in 0..SEGMENTS as u16 {
            let a = centre + 1 + i;
            let b = centre + 1 + (i + 1) % SEGMENTS as u16;
            // Counter-clockwise seen from outside.
            if nz > 0.0 {
                idx.extend_from_slice(&[centre, a, b]);
            } else {
                idx.extend_from_slice(&[centre, b, a]);
            }
        }
    }
    (v, idx)
}

/// The unit cube centred on the origin (edges 1): flat-shaded faces.
fn box_mesh() -> (Vec<MeshVertex>, Vec<u16>) {
    let mut v = Vec::new();
    let mut idx = Vec::new();
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let mut n = [0.0; 3];
            n[axis] = sign;
            // The face's two in-plane axes, ordered so that (u, w, n) is right-handed.
            let (u, w) = ((axis + 1) % 3, (axis + 2) % 3);
            let base = v.len() as u16;
            for (a, b) in [(-0.5f32, -0.5f32), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)] {
                let mut p = [0.0; 3];
                p[axis] = 0.5 * sign;
                p[u] = a;
                p[w] = b * sign;
                v.push(MeshVertex {
                    position: p,
                    normal: n,
                });
            }
            idx.extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
        }
    }
    (v, idx)
}

/// A UV sphere of radius 1.
fn sphere_mesh() -> (Vec<MeshVertex>, Vec<u16>) {
    let rings = SEGMENTS / 2;
    let mut v = Vec::new();
    let mut idx = Vec::new();
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        let (st, ct) = theta.sin_cos();
        for s in 0..=SEGMENTS {
            let phi = std::f32::consts::TAU * s as f32 / SEGMENTS as f32;
            let (sp, cp) = phi.sin_cos();
            let p = [st * cp, st * sp, ct];
            v.push(MeshVertex {
                position: p,
                normal: p,
            });
        }
    }
    let row = SEGMENTS as u16 + 1;
    for r in 0..rings as u16 {
        for s in 0..SEGMENTS as u16 {
            let (a, b) = (r * row + s, r * row + s + 1);
            let (c, d) = (a + row, b + row);
            // Counter-clockwise seen from outside (z down the rows, phi around).
            idx.extend_from_slice(&[a, c, b, b, c, d]);
        }
    }
    (v, idx)
}

/// A frame's file meshes to draw: the uploaded meshes, the draws, and the instance buffer whose
/// `first` instance is the first draw's.
struct FileDraws<'a> {
    meshes: &'a FileMeshes,
    draws: &'a [FileDraw],
    instances: &'a wgpu::Buffer,
    first: u64,
}

impl FileDraws<'_> {
    /// Draws the opaque or the translucent ones, with `pipeline`, one draw a mesh (instance
    /// ranges by buffer offset: WebGL2 has no base instance).
    fn draw(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        pipeline: &wgpu::RenderPipeline,
        translucent: bool,
    ) {
        let stride = size_of::<MeshInstance>() as u64;
        let mut set = false;
        for (i, d) in self.draws.iter().enumerate() {
            let Some((vertices, n)) = self
                .meshes
                .get(d.key)
                .filter(|_| d.translucent == translucent)
            else {
                continue;
            };
            if !set {
                pass.set_pipeline(pipeline);
                set = true;
            }
            let start = (self.first + i as u64) * stride;
            pass.set_vertex_buffer(0, vertices.slice(..));
            pass.set_vertex_buffer(1, self.instances.slice(start..start + stride));
            pass.draw(0..n, 0..1);
        }
    }
}

/// Depth (and multisampled colour) attachments of one size.
struct Attachments {
    size: [u32; 2],
    depth: wgpu::TextureView,
    msaa: Option<wgpu::TextureView>,
}

/// The colour texture a view is drawn into by `prepare`, and its bind group for the copy.
struct Offscreen {
    size: [u32; 2],
    view: wgpu::TextureView,
    bind_group: wgpu::BindGroup,
}

/// Instance ranges of one frame, in drawing order.
#[derive(Clone, Copy, Default)]
struct Counts {
    opaque_cylinders: u32,
    opaque_spheres: u32,
    lines: u32,
    translucent_cylinders: u32,
    translucent_spheres: u32,
    opaque_boxes: u32,
    translucent_boxes: u32,
}

impl Counts {
    /// The instances of the unit meshes, before those of the file meshes.
    fn unit_meshes(&self) -> u64 {
        [
            self.opaque_cylinders,
            self.opaque_spheres,
            self.opaque_boxes,
            self.translucent_cylinders,
            self.translucent_spheres,
            self.translucent_boxes,
        ]
        .iter()
        .map(|&n| u64::from(n))
        .sum()
    }
}

/// One file mesh's draw: its key in [`FileMeshes`] and whether it is translucent; its instance
/// follows the unit meshes' in the view's instance buffer, in the order of the draws.
#[derive(Clone, Copy)]
struct FileDraw {
    key: usize,
    translucent: bool,
}

struct ViewGpu {
    globals: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    meshes: FrameBuffer,
    lines: FrameBuffer,
    attachments: Option<Attachments>,
    offscreen: Option<Offscreen>,
}

/// Draws [`Scene3d`]s: pipelines for one device, colour format and sample count, and each view's
/// buffers and attachments.
pub struct Scene3dRenderer {
    opaque_pipeline: wgpu::RenderPipeline,
    translucent_pipeline: wgpu::RenderPipeline,
    file_opaque_pipeline: wgpu::RenderPipeline,
    file_translucent_pipeline: wgpu::RenderPipeline,
    line_pipeline: wgpu::RenderPipeline,
    blit_pipeline: wgpu::RenderPipeline,
    globals_layout: wgpu::BindGroupLayout,
    blit_layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    cylinder: Mesh,
    sphere: Mesh,
    cube: Mesh,
    target_format: wgpu::TextureFormat,
    sample_count: u32,
    encode_srgb: bool,
    max_buffer_bytes: u64,
    files: FileMeshes,
    views: HashMap<ViewId, ViewGpu>,
}

impl Scene3dRenderer {
    /// Pipelines for targets of `target_format`. The scene is drawn with `sample_count` samples
    /// (1, or 4 where the format allows it) and resolved into the target; [`Self::paint`] draws
    /// into single-sampled passes with no depth attachment.
    pub fn new(
        device: &wgpu::Device,
        target_format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Self {
        let globals_layout = crate::pipeline::uniform_layout(
            device,
            "brazo-render scene3d globals",
            size_of::<Globals>() as u64,
            false,
        );
        let scene_module = shader(device, "brazo-render scene3d.wgsl", SCENE3D_WGSL);
        let scene_layout = pipeline_layout(device, "brazo-render scene3d", &[&globals_layout]);

        let mesh_vertex_attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        let mesh_instance_attrs = wgpu::vertex_attr_array![
            2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4, 6 => Float32x4
        ];
        let mesh_buffers = [
            Some(wgpu::VertexBufferLayout {
                array_stride: size_of::<MeshVertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &mesh_vertex_attrs,
            }),
            Some(wgpu::VertexBufferLayout {
                array_stride: size_of::<MeshInstance>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &mesh_instance_attrs,
            }),
        ];
        let line_attrs = wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32x4];
        let line_buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: size_of::<LineInstance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &line_attrs,
        })];

        let blend = Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING);
        let triangles = wgpu::PrimitiveTopology::TriangleList;
        let back = Some(wgpu::Face::Back);
        let spec = PipelineSpec {
            label: "brazo-render scene3d opaque",
            layout: &scene_layout,
            module: &scene_module,
            vertex: "vs_mesh",
            fragment: "fs_mesh",
            buffers: &mesh_buffers,
            topology: triangles,
            cull: back,
            depth: Some((DEPTH_FORMAT, true)),
            sample_count,
            format: target_format,
            blend: None,
        };
        let opaque_pipeline = spec.build(device);
        let translucent_pipeline = PipelineSpec {
            label: "brazo-render scene3d translucent",
            depth: Some((DEPTH_FORMAT, false)),
            blend,
            ..spec
        }
        .build(device);
        // File meshes: both sides drawn (and lit), since files do not all wind alike.
        let file_opaque_pipeline = PipelineSpec {
            label: "brazo-render scene3d file meshes",
            vertex: "vs_file_mesh",
            fragment: "fs_two_sided",
            cull: None,
            ..spec
        }
        .build(device);
        let file_translucent_pipeline = PipelineSpec {
            label: "brazo-render scene3d translucent file meshes",
            vertex: "vs_file_mesh",
            fragment: "fs_two_sided",
            cull: None,
            depth: Some((DEPTH_FORMAT, false)),
            blend,
            ..spec
        }
        .build(device);
        let line_pipeline = PipelineSpec {
            label: "brazo-render scene3d lines",
            vertex: "vs_line",
            fragment: "fs_line",
            buffers: &line_buffers,
            topology: wgpu::PrimitiveTopology::TriangleStrip,
            cull: None,
            depth: Some((DEPTH_FORMAT, false)),
            blend,
            ..spec
        }
        .build(device);
        let (blit_layout, blit_pipeline, sampler) = blit(device, target_format);

        let (cv, ci) = cylinder_mesh();
        let (sv, si) = sphere_mesh();
        let (bv, bi) = box_mesh();
        Self {
            opaque_pipeline,
            translucent_pipeline,
            file_opaque_pipeline,
            file_translucent_pipeline,
            line_pipeline,
            blit_pipeline,
            globals_layout,
            blit_layout,
            sampler,
            cylinder: Mesh::new(device, "brazo-render cylinder", &cv, &ci),
            sphere: Mesh::new(device, "brazo-render sphere", &sv, &si),
            cube: Mesh::new(device, "brazo-render box", &bv, &bi),
            target_format,
            sample_count: sample_count.max(1),
            encode_srgb: !target_format.is_srgb(),
            max_buffer_bytes: device.limits().max_buffer_size,
            files: FileMeshes::default(),
            views: HashMap::new(),
        }
    }

    /// Records the drawing of `scene` into `target` (the renderer's format, `size_px` large,
    /// single-sampled), cleared to the scene's background first. The view's depth and
    /// multisampled attachments are kept and reallocated when the size changes; its buffers are
    /// rewritten, so two views drawn in one submission need two `view` ids.
    #[allow(clippy::too_many_arguments)]
    pub fn encode(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        size_px: [u32; 2],
        view: ViewId,
        scene: &Scene3d,
    ) -> Scene3dStats {
        let size = [size_px[0].max(1), size_px[1].max(1)];
        let geometry = scene.geometry();
        let stats = geometry.stats();
        let (counts, file_draws) = self.upload(device, queue, view, size, scene, &geometry);
        let sample_count = self.sample_count;
        let format = self.target_format;
        let Some(v) = self.views.get_mut(&view) else {
            return stats;
        };
        if v.attachments.as_ref().is_none_or(|a| a.size != size) {
            v.attachments = Some(attachments(device, format, sample_count, size));
        }
        let Some(att) = v.attachments.as_ref() else {
            return stats;
        };
        let bg = scene
            .background
            .map(|c| if c.is_finite() { c } else { 0.0 });
        let rgb = |c: f32| {
            f64::from(if self.encode_srgb {
                srgb_from_linear(c)
            } else {
                c
            })
        };
        let a = f64::from(bg[3].clamp(0.0, 1.0));
        let clear = wgpu::Color {
            r: rgb(bg[0]) * a,
            g: rgb(bg[1]) * a,
            b: rgb(bg[2]) * a,
            a,
        };
        let (color_view, resolve) = match &att.msaa {
            Some(m) => (m, Some(target)),
            None => (target, None),
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("brazo-render scene3d"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: color_view,
                depth_slice: None,
                resolve_target: resolve,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(clear),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &att.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &v.bind_group, &[]);
        let mesh_stride = size_of::<MeshInstance>() as u64;
        let mut first = 0u64;
        let mut meshes = |pass: &mut wgpu::RenderPass<'_>, mesh: &Mesh, n: u32| {
            if n > 0 {
                // Instance ranges by buffer offset: WebGL2 has no base instance.
                let start = first * mesh_stride;
                let end = (first + u64::from(n)) * mesh_stride;
                pass.set_vertex_buffer(0, mesh.vertices.slice(..));
                pass.set_vertex_buffer(1, v.meshes.buffer.slice(start..end));
                pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint16);
                pass.draw_indexed(0..mesh.index_count, 0, 0..n);
            }
            first += u64::from(n);
        };
        pass.set_pipeline(&self.opaque_pipeline);
        meshes(&mut pass, &self.cylinder, counts.opaque_cylinders);
        meshes(&mut pass, &self.sphere, counts.opaque_spheres);
        meshes(&mut pass, &self.cube, counts.opaque_boxes);
        let files = FileDraws {
            meshes: &self.files,
            draws: &file_draws,
            instances: &v.meshes.buffer,
            first: counts.unit_meshes(),
        };
        files.draw(&mut pass, &self.file_opaque_pipeline, false);
        if counts.lines > 0 {
            pass.set_pipeline(&self.line_pipeline);
            let end = u64::from(counts.lines) * size_of::<LineInstance>() as u64;
            pass.set_vertex_buffer(0, v.lines.buffer.slice(..end));
            pass.draw(0..4, 0..counts.lines);
        }
        pass.set_pipeline(&self.translucent_pipeline);
        meshes(&mut pass, &self.cylinder, counts.translucent_cylinders);
        meshes(&mut pass, &self.sphere, counts.translucent_spheres);
        meshes(&mut pass, &self.cube, counts.translucent_boxes);
        files.draw(&mut pass, &self.file_translucent_pipeline, true);
        stats
    }

    /// [`Self::encode`] in an encoder of its own, submitted (tests and screenshots).
    pub fn render_to_view(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        target: &wgpu::TextureView,
        size_px: [u32; 2],
        view: ViewId,
        scene: &Scene3d,
    ) -> Scene3dStats {
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("brazo-render scene3d render_to_view"),
        });
        let stats = self.encode(device, queue, &mut encoder, target, size_px, view, scene);
        queue.submit(Some(encoder.finish()));
        stats
    }

    /// Draws `scene` into the view's own texture (`size_px` large, reallocated when that
    /// changes), recorded into `encoder`; [`Self::paint`] then copies it into a pass. Fits an
    /// `egui_wgpu` callback's `prepare`, whose encoder runs before egui's render pass.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        size_px: [u32; 2],
        view: ViewId,
        scene: &Scene3d,
    ) -> Scene3dStats {
        let size = [size_px[0].max(1), size_px[1].max(1)];
        self.view_gpu(device, view);
        let (format, layout, sampler) = (self.target_format, &self.blit_layout, &self.sampler);
        let Some(v) = self.views.get_mut(&view) else {
            return Scene3dStats::default();
        };
        if v.offscreen.as_ref().is_none_or(|o| o.size != size) {
            v.offscreen = Some(offscreen(device, format, size, layout, sampler));
        }
        let Some(target) = v.offscreen.as_ref().map(|o| o.view.clone()) else {
            return Scene3dStats::default();
        };
        self.encode(device, queue, encoder, &target, size, view, scene)
    }

    /// Copies the view's texture drawn by the last [`Self::prepare`] onto the pass's viewport
    /// (set by the caller to the view's area, the same size). The pass must be single-sampled,
    /// of the renderer's format, with no depth attachment.
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>, view: ViewId) {
        let Some(o) = self.views.get(&view).and_then(|v| v.offscreen.as_ref()) else {
            return;
        };
        pass.set_pipeline(&self.blit_pipeline);
        pass.set_bind_group(0, &o.bind_group, &[]);
        pass.draw(0..3, 0..1);
    }

    /// The renderer's colour format.
    pub fn target_format(&self) -> wgpu::TextureFormat {
        self.target_format
    }

    fn view_gpu(&mut self, device: &wgpu::Device, view: ViewId) {
        let (layout, max) = (&self.globals_layout, self.max_buffer_bytes);
        self.views.entry(view).or_insert_with(|| {
            let globals = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("brazo-render scene3d globals"),
                size: size_of::<Globals>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("brazo-render scene3d globals"),
                layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: globals.as_entire_binding(),
                }],
            });
            let vertex = wgpu::BufferUsages::VERTEX;
            ViewGpu {
                globals,
                bind_group,
                meshes: FrameBuffer::new(device, "brazo-render scene3d meshes", vertex, 4096, max),
                lines: FrameBuffer::new(device, "brazo-render scene3d lines", vertex, 4096, max),
                attachments: None,
                offscreen: None,
            }
        });
    }

    /// Writes the view's uniforms and instances, and uploads the file meshes not yet on the GPU;
    /// what would not fit the device's largest buffer is left out.
    fn upload(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        view: ViewId,
        size: [u32; 2],
        scene: &Scene3d,
        g: &Geometry,
    ) -> (Counts, Vec<FileDraw>) {
        self.view_gpu(device, view);
        let placed = || g.opaque_meshes.iter().chain(&g.translucent_meshes);
        self.files.prepare(
            device,
            self.max_buffer_bytes,
            placed().map(|m| &m.triangles),
        );
        let camera = &scene.camera;
        let light = camera.light_dir();
        let globals = Globals {
            clip_from_world: camera
                .view_proj(size[0] as f32 / size[1] as f32)
                .to_cols_array_2d(),
            light: [light[0], light[1], light[2], AMBIENT],
            viewport: [
                size[0] as f32,
                size[1] as f32,
                if self.encode_srgb { 1.0 } else { 0.0 },
                0.0,
            ],
        };
        let max_meshes = (self.max_buffer_bytes / size_of::<MeshInstance>() as u64) as usize;
        let max_lines = (self.max_buffer_bytes / size_of::<LineInstance>() as u64) as usize;
        let mut meshes = Vec::new();
        let mut take = |list: &[MeshInstance]| {
            let n = list.len().min(max_meshes.saturating_sub(meshes.len()));
            meshes.extend_from_slice(&list[..n]);
            n as u32
        };
        let counts = Counts {
            opaque_cylinders: take(&g.opaque_cylinders),
            opaque_spheres: take(&g.opaque_spheres),
            opaque_boxes: take(&g.opaque_boxes),
            translucent_cylinders: take(&g.translucent_cylinders),
            translucent_spheres: take(&g.translucent_spheres),
            translucent_boxes: take(&g.translucent_boxes),
            lines: g.lines.len().min(max_lines) as u32,
        };
        let mut file_draws = Vec::new();
        for (m, translucent) in g
            .opaque_meshes
            .iter()
            .map(|m| (m, false))
            .chain(g.translucent_meshes.iter().map(|m| (m, true)))
        {
            let key = file_mesh::key(&m.triangles);
            if meshes.len() < max_meshes && self.files.get(key).is_some() {
                meshes.push(m.instance);
                file_draws.push(FileDraw { key, translucent });
            }
        }
        let Some(v) = self.views.get_mut(&view) else {
            return (Counts::default(), Vec::new());
        };
        queue.write_buffer(&v.globals, 0, bytemuck::bytes_of(&globals));
        v.meshes.write(device, queue, bytemuck::cast_slice(&meshes));
        v.lines.write(
            device,
            queue,
            bytemuck::cast_slice(&g.lines[..counts.lines as usize]),
        );
        (counts, file_draws)
    }
}

fn attachments(
    device: &wgpu::Device,
    format: wgpu::TextureFormat,
    sample_count: u32,
    size: [u32; 2],
) -> Attachments {
    let texture = |label, format, sample_count| {
        device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width: size[0],
                    height: size[1],
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            })
            .create_view(&wgpu::TextureViewDescriptor::default())
    };
    Attachments {
        size,
        depth: texture("brazo-render scene3d depth", DEPTH_FORMAT, sample_count),
        msaa: (sample_count > 1)
            .then(|| texture("brazo-render scene3d msaa", format, sample_count)),
    }
}

fn offscreen(
    device: &wgpu::Device,
    format: wgpu::TextureFormat,
    size: [u32; 2],
    layout: &wgpu::BindGroupLayout,
    sampler: &wgpu::Sampler,
) -> Offscreen {
    let view = device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some("brazo-render scene3d colour"),
            size: wgpu::Extent3d {
                width: size[0],
                height: size[1],
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        })
        .create_view(&wgpu::TextureViewDescriptor::default());
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("brazo-render scene3d blit"),
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&view),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::Sampler(sampler),
            },
        ],
    });
    Offscreen {
        size,
        view,
        bind_group,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every triangle of a closed unit mesh winds counter-clockwise seen from outside: its
    /// normal points away from the axis (cylinder) or the centre (sphere).
    fn outward(vertices: &[MeshVertex], indices: &[u16], centre: impl Fn([f32; 3]) -> glam::Vec3) {
        for t in indices.chunks(3) {
            let p = |i: u16| glam::Vec3::from(vertices[i as usize].position);
            let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
            let n = (b - a).cross(c - a);
            if n.length() < 1e-6 {
                continue; // Degenerate triangles at the sphere's poles.
            }
            let mid = (a + b + c) / 3.0;
            assert!(n.dot(mid - centre(mid.into())) > 0.0, "{t:?}");
        }
    }

    #[test]
    fn meshes_wind_counter_clockwise_from_outside() {
        let (v, i) = cylinder_mesh();
        outward(&v, &i, |p| {
            glam::Vec3::new(0.0, 0.0, p[2].clamp(0.25, 0.75))
        });
        let (v, i) = sphere_mesh();
        outward(&v, &i, |_| glam::Vec3::ZERO);
        let (v, i) = box_mesh();
        assert_eq!((v.len(), i.len()), (24, 36));
        outward(&v, &i, |_| glam::Vec3::ZERO);
    }
}
