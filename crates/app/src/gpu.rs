//! The wgpu side: one [`brazo_render::Renderer`] in egui-wgpu's callback resources, and a
//! paint callback per view that uploads only the new trace samples, then draws. A curve whose
//! older points were compacted (see [`crate::series::Series`]) is uploaded again as a whole: at
//! most [`crate::series::SERIES_CAPACITY`] points, about once every quarter-capacity of pushes.

use std::collections::HashMap;

use brazo_render::{Frame, Renderer, Rgba, TraceDraw, TraceId, ViewId};

use crate::series::{Series, SeriesKey, SharedSeries};

/// Lives in `egui_wgpu::CallbackResources`.
pub struct GpuState {
    renderer: Renderer,
    /// Per curve: its GPU trace and what of the curve it holds.
    traces: HashMap<SeriesKey, Upload>,
    generation: u64,
}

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
        let renderer = Renderer::new(&render_state.device, render_state.target_format, 1);
        render_state
            .renderer
            .write()
            .callback_resources
            .insert(Self {
                renderer,
                traces: HashMap::new(),
                generation: u64::MAX,
            });
    }
}

/// A trace to draw in a view.
#[derive(Clone, Copy, Debug)]
pub struct TraceSpec {
    pub key: SeriesKey,
    pub color: Rgba,
    pub width_px: f32,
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
        let store = self.series.lock();
        if store.generation != gpu.generation {
            for upload in gpu.traces.values_mut() {
                gpu.renderer.clear_trace(upload.id);
                upload.uploaded = 0;
                upload.compactions = 0;
            }
            gpu.generation = store.generation;
        }
        let mut frame = self.frame.clone();
        for spec in &self.traces {
            let upload = gpu.traces.entry(spec.key).or_insert_with(|| Upload {
                id: gpu.renderer.create_trace(device, 1 << 14),
                uploaded: 0,
                compactions: 0,
            });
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
        drop(store);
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
