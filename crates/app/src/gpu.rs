//! The wgpu side: one [`brazo_render::Renderer`] in egui-wgpu's callback resources, and a
//! paint callback per view that uploads only the new trace samples, then draws. A curve whose
//! older points were compacted (see [`crate::series::Series`]) is uploaded again as a whole: at
//! most [`crate::series::SERIES_CAPACITY`] points, about once every quarter-capacity of pushes.
//!
//! The 3-D arm view ([`Scene3dCallback`]) is drawn by a [`Scene3dRenderer`] into a texture of its
//! own in `prepare` (egui's pass has no depth buffer) and copied into egui's pass in `paint`.

use std::collections::HashMap;

use brazo_render::{Frame, Renderer, Rgba, Scene3d, Scene3dRenderer, TraceDraw, TraceId, ViewId};

use crate::series::{Series, SeriesKey, SharedSeries};

/// Lives in `egui_wgpu::CallbackResources`.
pub struct GpuState {
    renderer: Renderer,
    /// Per (store, curve): its GPU trace and what of the curve it holds.
    traces: HashMap<(u64, SeriesKey), Upload>,
    /// Per store: the generation its traces hold, and the prepare call that last drew it.
    stores: HashMap<u64, StoreUse>,
    /// GPU traces of stores no longer drawn, ready for reuse.
    free: Vec<TraceId>,
    prepares: u64,
    /// The 3-D view's renderer, made when first needed (planar arms never need it).
    scene3d: Option<Scene3dRenderer>,
    target_format: wgpu::TextureFormat,
    /// Samples of the 3-D view: 4 where the target and depth formats allow it.
    scene3d_samples: u32,
}

#[derive(Clone, Copy, Debug)]
struct StoreUse {
    generation: u64,
    last_prepare: u64,
}

/// A store not drawn for this many prepare calls (a removed run) gives its traces back.
const STALE_PREPARES: u64 = 600;

/// One curve's GPU trace and how much of the curve it holds.
#[derive(Clone, Copy, Debug)]
struct Upload {
    id: TraceId,
    /// Points of the curve uploaded (the curve's first `uploaded` points).
    uploaded: usize,
    /// The curve's [`Series::compactions`] when they were uploaded.
    compactions: u64,
}

impl Upload {
    /// Brings the trace up to date with `series` (`None`: no points yet): appends the new
    /// points, or uploads all of them again after a compaction (or if the curve shrank).
    fn sync(
        &mut self,
        renderer: &mut Renderer,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        series: Option<&Series>,
    ) {
        let (points, compactions) =
            series.map_or((&[][..], 0), |s| (s.points.as_slice(), s.compactions));
        if compactions != self.compactions || points.len() < self.uploaded {
            renderer.clear_trace(self.id);
            self.uploaded = 0;
            self.compactions = compactions;
        }
        if points.len() > self.uploaded {
            // Points past the trace's `max_len` are dropped by the renderer (never with the
            // bounded series); they count as handled, so they are not offered again.
            renderer.append_trace(device, queue, self.id, &points[self.uploaded..]);
            self.uploaded = points.len();
        }
    }
}

impl GpuState {
    /// Installs the renderer into the render state's callback resources.
    pub fn install(render_state: &egui_wgpu::RenderState) {
        let format = render_state.target_format;
        let renderer = Renderer::new(&render_state.device, format, 1);
        let msaa4 = |f: wgpu::TextureFormat| {
            render_state
                .adapter
                .get_texture_format_features(f)
                .flags
                .sample_count_supported(4)
        };
        let scene3d_samples = if msaa4(format) && msaa4(wgpu::TextureFormat::Depth24Plus) {
            4
        } else {
            1
        };
        render_state
            .renderer
            .write()
            .callback_resources
            .insert(Self {
                renderer,
                traces: HashMap::new(),
                stores: HashMap::new(),
                free: Vec::new(),
                prepares: 0,
                scene3d: None,
                target_format: format,
                scene3d_samples,
            });
    }
}

/// A trace to draw in a view.
#[derive(Clone, Debug)]
pub struct TraceSpec {
    pub key: SeriesKey,
    pub color: Rgba,
    pub width_px: f32,
    /// Another run's store (compare mode); `None`: the view's own.
    pub source: Option<SharedSeries>,
}

impl TraceSpec {
    /// A curve of the view's own run.
    pub fn own(key: SeriesKey, color: Rgba, width_px: f32) -> Self {
        Self {
            key,
            color,
            width_px,
            source: None,
        }
    }
}

impl GpuState {
    /// Brings the traces of `series` in line with its generation (a reset clears them).
    fn sync_store(&mut self, series: &SharedSeries, generation: u64) {
        let id = series.id();
        let prepares = self.prepares;
        let entry = self.stores.entry(id).or_insert(StoreUse {
            generation,
            last_prepare: prepares,
        });
        entry.last_prepare = prepares;
        if entry.generation != generation {
            entry.generation = generation;
            for ((sid, _), upload) in self.traces.iter_mut() {
                if *sid == id {
                    self.renderer.clear_trace(upload.id);
                    upload.uploaded = 0;
                    upload.compactions = 0;
                }
            }
        }
    }

    /// Frees the traces of stores not drawn for [`STALE_PREPARES`] calls (removed runs).
    fn collect_stale(&mut self) {
        let now = self.prepares;
        let stale: Vec<u64> = self
            .stores
            .iter()
            .filter(|(_, u)| now.saturating_sub(u.last_prepare) > STALE_PREPARES)
            .map(|(id, _)| *id)
            .collect();
        for id in stale {
            self.stores.remove(&id);
            let keys: Vec<(u64, SeriesKey)> = self
                .traces
                .keys()
                .filter(|(s, _)| *s == id)
                .copied()
                .collect();
            for k in keys {
                if let Some(u) = self.traces.remove(&k) {
                    self.renderer.clear_trace(u.id);
                    self.free.push(u.id);
                }
            }
        }
    }
}

/// One view's frame: uploads the new samples of its traces in `prepare`, draws in `paint`.
pub struct ViewCallback {
    pub view: ViewId,
    pub frame: Frame,
    pub traces: Vec<TraceSpec>,
    pub series: SharedSeries,
}

impl egui_wgpu::CallbackTrait for ViewCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen_descriptor: &egui_wgpu::ScreenDescriptor,
        _egui_encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(gpu) = resources.get_mut::<GpuState>() else {
            return Vec::new();
        };
        gpu.prepares += 1;
        let mut frame = self.frame.clone();
        for spec in &self.traces {
            let series = spec.source.as_ref().unwrap_or(&self.series);
            let store = series.lock();
            gpu.sync_store(series, store.generation);
            let key = (series.id(), spec.key);
            let upload = match gpu.traces.get_mut(&key) {
                Some(u) => u,
                None => {
                    let id = match gpu.free.pop() {
                        Some(id) => id,
                        None => gpu.renderer.create_trace(device, 1 << 14),
                    };
                    gpu.traces.entry(key).or_insert(Upload {
                        id,
                        uploaded: 0,
                        compactions: 0,
                    })
                }
            };
            upload.sync(
                &mut gpu.renderer,
                device,
                queue,
                store.series.get(&spec.key),
            );
            frame
                .traces
                .push(TraceDraw::new(upload.id, spec.color, spec.width_px));
        }
        if gpu.prepares.is_multiple_of(STALE_PREPARES) {
            gpu.collect_stale();
        }
        gpu.renderer.prepare(device, queue, self.view, &frame);
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        render_pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        // egui-wgpu has set the viewport to this callback's rect (in physical pixels).
        if let Some(gpu) = resources.get::<GpuState>() {
            gpu.renderer.paint(render_pass, self.view);
        }
    }
}

/// The 3-D arm view: drawn offscreen with depth in `prepare`, copied into egui's pass in `paint`.
pub struct Scene3dCallback {
    pub view: ViewId,
    /// The callback's rectangle (points), to size the offscreen texture exactly as egui-wgpu
    /// sizes the viewport.
    pub rect: egui::Rect,
    pub scene: Scene3d,
}

impl egui_wgpu::CallbackTrait for Scene3dCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        screen_descriptor: &egui_wgpu::ScreenDescriptor,
        egui_encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(gpu) = resources.get_mut::<GpuState>() else {
            return Vec::new();
        };
        let viewport = egui::epaint::ViewportInPixels::from_points(
            &self.rect,
            screen_descriptor.pixels_per_point,
            screen_descriptor.size_in_pixels,
        );
        let size = [viewport.width_px, viewport.height_px].map(|v| v.max(1) as u32);
        let (format, samples) = (gpu.target_format, gpu.scene3d_samples);
        let renderer = gpu
            .scene3d
            .get_or_insert_with(|| Scene3dRenderer::new(device, format, samples));
        renderer.prepare(device, queue, egui_encoder, size, self.view, &self.scene);
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        render_pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        // egui-wgpu has set the viewport to this callback's rect, the texture's size.
        if let Some(renderer) = resources.get::<GpuState>().and_then(|g| g.scene3d.as_ref()) {
            renderer.paint(render_pass, self.view);
        }
    }
}
