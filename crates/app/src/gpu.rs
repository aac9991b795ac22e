//! The wgpu side: one [`brazo_render::Renderer`] in egui-wgpu's callback resources, and a
//! paint callback per view that uploads only the new trace samples, then draws.

use std::collections::HashMap;

use brazo_render::{Frame, Renderer, Rgba, TraceDraw, TraceId, ViewId};

use crate::series::{SeriesKey, SharedSeries};

/// Lives in `egui_wgpu::CallbackResources`.
pub struct GpuState {
    renderer: Renderer,
    /// Per curve: its GPU trace and how many of its samples are uploaded.
    traces: HashMap<SeriesKey, (TraceId, usize)>,
    generation: u64,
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
            for (id, uploaded) in gpu.traces.values_mut() {
                gpu.renderer.clear_trace(*id);
                *uploaded = 0;
            }
            gpu.generation = store.generation;
        }
        let mut frame = self.frame.clone();
        for spec in &self.traces {
            let (id, uploaded) = *gpu
                .traces
                .entry(spec.key)
                .or_insert_with(|| (gpu.renderer.create_trace(device, 1 << 14), 0));
            let points = store
                .series
                .get(&spec.key)
                .map_or(&[][..], |s| s.points.as_slice());
            if points.len() > uploaded {
                gpu.renderer
                    .append_trace(device, queue, id, &points[uploaded..]);
                gpu.traces.insert(spec.key, (id, points.len()));
            }
            frame
                .traces
                .push(TraceDraw::new(id, spec.color, spec.width_px));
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
