//! CPU time to prepare and encode one frame with 12 traces of 10k, 100k and 1M points, beside
//! `egui_plot` laying out and tessellating the same points (its CPU work before any upload).
//!
//! `cargo bench -p brazo-render --bench traces`; a ratio summary is printed at the end.

use std::hint::black_box;
use std::time::{Duration, Instant};

use brazo_render::{Frame, Renderer, TraceDraw, ViewId};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use egui_plot::{Line, Plot, PlotPoint};

const TRACES: usize = 12;
const SIZES: [usize; 3] = [10_000, 100_000, 1_000_000];
const VIEWPORT: [f32; 2] = [1024.0, 256.0];
const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const X_MAX: f64 = 10.0;

fn samples(n: usize, k: usize) -> Vec<[f32; 2]> {
    (0..n)
        .map(|i| {
            let x = i as f64 / (n - 1) as f64 * X_MAX;
            let y = (x * (1.0 + k as f64 * 0.3) + k as f64).sin() + 0.1 * (x * 37.0).sin();
            [x as f32, y as f32]
        })
        .collect()
}

struct Brazo {
    device: wgpu::Device,
    queue: wgpu::Queue,
    renderer: Renderer,
    target: wgpu::TextureView,
    frame: Frame,
}

impl Brazo {
    fn new(n: usize) -> Self {
        let (device, queue) = pollster::block_on(async {
            let instance = wgpu::Instance::new(
                wgpu::InstanceDescriptor::new_without_display_handle_from_env(),
            );
            let adapter = wgpu::util::initialize_adapter_from_env_or_default(&instance, None)
                .await
                .expect("no wgpu adapter (install mesa-vulkan-drivers libvulkan1)");
            adapter
                .request_device(&wgpu::DeviceDescriptor::default())
                .await
                .expect("request_device")
        });
        let mut renderer = Renderer::new(&device, FORMAT, 1);
        let mut frame = Frame::new(VIEWPORT, 1.0, [0.0, X_MAX], [-1.5, 1.5]);
        for k in 0..TRACES {
            let id = renderer.create_trace(&device, n);
            renderer.append_trace(&device, &queue, id, &samples(n, k));
            frame
                .traces
                .push(TraceDraw::new(id, [0.2, 0.6, 1.0, 1.0], 1.5));
        }
        queue.submit([]);
        let target = device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some("bench target"),
                size: wgpu::Extent3d {
                    width: VIEWPORT[0] as u32,
                    height: VIEWPORT[1] as u32,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            })
            .create_view(&wgpu::TextureViewDescriptor::default());
        Self {
            device,
            queue,
            renderer,
            target,
            frame,
        }
    }

    /// `prepare` + record the render pass + finish the command buffer (not executed: the
    /// software rasteriser's time is not the renderer's CPU cost). The empty submit flushes the
    /// staged uniform writes.
    fn frame(&mut self) -> wgpu::CommandBuffer {
        let view = ViewId(0);
        self.renderer
            .prepare(&self.device, &self.queue, view, &self.frame);
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: None,
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &self.target,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            self.renderer.paint(&mut pass, view);
        }
        let commands = encoder.finish();
        self.queue.submit([]);
        commands
    }
}

struct EguiPlot {
    ctx: egui::Context,
    data: Vec<Vec<PlotPoint>>,
}

impl EguiPlot {
    fn new(n: usize) -> Self {
        let data = (0..TRACES)
            .map(|k| {
                samples(n, k)
                    .iter()
                    .map(|p| PlotPoint::new(f64::from(p[0]), f64::from(p[1])))
                    .collect()
            })
            .collect();
        let mut s = Self {
            ctx: egui::Context::default(),
            data,
        };
        black_box(s.frame()); // fonts and plot memory
        s
    }

    /// One egui frame with the plot, then tessellation: the CPU work before the mesh upload.
    fn frame(&mut self) -> usize {
        let input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(VIEWPORT[0], VIEWPORT[1]),
            )),
            ..egui::RawInput::default()
        };
        let data = &self.data;
        let output = self.ctx.run_ui(input, |ui| {
            Plot::new("bench")
                .include_x(0.0)
                .include_x(X_MAX)
                .show(ui, |plot_ui| {
                    for (k, points) in data.iter().enumerate() {
                        plot_ui.line(Line::new(format!("trace {k}"), points.as_slice()));
                    }
                });
        });
        let primitives = self.ctx.tessellate(output.shapes, output.pixels_per_point);
        primitives.len()
    }
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("frame_12_traces");
    group.sample_size(10);
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(3));
    for n in SIZES {
        let mut brazo = Brazo::new(n);
        group.bench_with_input(BenchmarkId::new("brazo_render", n), &n, |b, _| {
            b.iter(|| black_box(brazo.frame()));
        });
        drop(brazo);
        let mut plot = EguiPlot::new(n);
        group.bench_with_input(BenchmarkId::new("egui_plot", n), &n, |b, _| {
            b.iter(|| black_box(plot.frame()));
        });
    }
    group.finish();

    // Ratio summary (median of a few frames each).
    println!(
        "\nframe with {TRACES} traces, {}x{} px:",
        VIEWPORT[0], VIEWPORT[1]
    );
    println!(
        "{:>10} {:>14} {:>14} {:>8}",
        "points", "brazo-render", "egui_plot", "ratio"
    );
    for n in SIZES {
        let mut brazo = Brazo::new(n);
        let t_brazo = median_time(9, || {
            black_box(brazo.frame());
        });
        let segments = brazo.renderer.trace_segments(ViewId(0));
        drop(brazo);
        let mut plot = EguiPlot::new(n);
        let t_egui = median_time(3, || {
            black_box(plot.frame());
        });
        println!(
            "{n:>10} {:>11.3} ms {:>11.3} ms {:>7.0}x   ({segments} GPU segments drawn)",
            t_brazo.as_secs_f64() * 1e3,
            t_egui.as_secs_f64() * 1e3,
            t_egui.as_secs_f64() / t_brazo.as_secs_f64()
        );
    }
}

fn median_time(runs: usize, mut f: impl FnMut()) -> Duration {
    let mut times: Vec<Duration> = (0..runs)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed()
        })
        .collect();
    times.sort();
    times[runs / 2]
}

criterion_group!(benches, bench);
criterion_main!(benches);
