//! The region-of-attraction map on the GPU: [`GpuEngine`] runs the compute shader
//! `brazo_sim::batch::Batch::gpu_kernel` writes (the scenario's arm and law traced to WGSL),
//! one trajectory an invocation, in `f32`, with wgpu — Vulkan, Metal or DX12 natively,
//! WebGPU in a browser, lavapipe (Mesa's CPU Vulkan) in CI.
//!
//! The CPU engines stay the reference: the GPU's cells agree with theirs by class and
//! settling time (`tests/map.rs`: ≥ 99 % of cells in the same class, settling times within
//! 1 % or one control period), not bit for bit. Where no adapter offers compute, or the
//! scenario has no GPU form, [`GpuEngine::new`] / `gpu_kernel` say why and the caller runs
//! the CPU engine.

use brazo_sim::batch::gpu::GpuKernel;
use brazo_sim::batch::LaneOutcome;
#[cfg(not(target_arch = "wasm32"))]
use brazo_sim::{
    batch::Batch,
    sweep::{cells_of_starts, point_scenario_on, Axes, SweepCell},
    Scenario,
};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::{Arc, Mutex};
use wgpu::util::DeviceExt as _;

/// RK4 steps each dispatch advances every trajectory (a submission stays well under a
/// desktop driver's watchdog, and progress can be told between them).
pub const STEPS_PER_DISPATCH: u32 = 2000;

/// A wgpu device that runs map kernels.
pub struct GpuEngine {
    device: wgpu::Device,
    queue: wgpu::Queue,
    info: wgpu::AdapterInfo,
    /// Every validation error or loss the device reported (its uncaptured-error handler).
    errors: Arc<Mutex<Vec<String>>>,
}

impl GpuEngine {
    /// The first adapter that offers compute (`WGPU_BACKEND`, `WGPU_ADAPTER_NAME` choose,
    /// as in wgpu's examples; else any, a software one last).
    ///
    /// # Errors
    /// No adapter, or none with compute shaders (a WebGL2-only one).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn new() -> Result<Self, String> {
        pollster::block_on(Self::new_async())
    }

    /// [`GpuEngine::new`], awaited (the browser's form).
    ///
    /// # Errors
    /// As [`GpuEngine::new`].
    pub async fn new_async() -> Result<Self, String> {
        if cfg!(target_arch = "wasm32") && !wgpu::util::is_browser_webgpu_supported().await {
            return Err("this browser offers no WebGPU (WebGL2 has no compute)".into());
        }
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        if cfg!(target_arch = "wasm32") {
            // Compute needs WebGPU: WebGL2 has none.
            desc.backends = wgpu::Backends::BROWSER_WEBGPU;
        } else if std::env::var_os("WGPU_BACKEND").is_none() {
            desc.backends = wgpu::Backends::all();
        }
        let instance = wgpu::Instance::new(desc);
        let adapter =
            match wgpu::util::initialize_adapter_from_env_or_default(&instance, None).await {
                Ok(a) => a,
                Err(first) => instance
                    .request_adapter(&wgpu::RequestAdapterOptions {
                        power_preference: wgpu::PowerPreference::HighPerformance,
                        force_fallback_adapter: true,
                        compatible_surface: None,
                        apply_limit_buckets: false,
                    })
                    .await
                    .map_err(|second| format!("no GPU adapter ({first}; fallback: {second})"))?,
            };
        let info = adapter.get_info();
        if !adapter
            .get_downlevel_capabilities()
            .flags
            .contains(wgpu::DownlevelFlags::COMPUTE_SHADERS)
        {
            return Err(format!(
                "the adapter {} ({:?}) has no compute shaders",
                info.name, info.backend
            ));
        }
        let limits = adapter.limits();
        let required_limits = wgpu::Limits {
            max_storage_buffer_binding_size: limits.max_storage_buffer_binding_size,
            max_buffer_size: limits.max_buffer_size,
            ..wgpu::Limits::downlevel_defaults()
        };
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("brazo map"),
                required_limits,
                ..wgpu::DeviceDescriptor::default()
            })
            .await
            .map_err(|e| format!("the adapter {} gave no device: {e}", info.name))?;
        let errors = Arc::new(Mutex::new(Vec::new()));
        let sink = errors.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            lock(&sink).push(e.to_string())
        }));
        Ok(Self {
            device,
            queue,
            info,
            errors,
        })
    }

    /// The adapter, as the map names it: "NAME (BACKEND)".
    pub fn adapter(&self) -> String {
        // A browser's WebGPU may keep the adapter's name to itself.
        let name = if self.info.name.is_empty() {
            "unnamed adapter"
        } else {
            &self.info.name
        };
        format!("{name} ({:?})", self.info.backend)
    }

    /// Runs every start `(q, q̇)` of `kernel`'s scenario to its end, waiting for the GPU
    /// (natively); `progress` hears the share done after each dispatch.
    ///
    /// # Errors
    /// As [`GpuRun::finish`].
    #[cfg(not(target_arch = "wasm32"))]
    pub fn run(
        &self,
        kernel: &Arc<GpuKernel>,
        starts: &[(Vec<f64>, Vec<f64>)],
        mut progress: impl FnMut(f64),
    ) -> Result<Vec<LaneOutcome>, String> {
        let mut run = self.start(kernel, starts);
        loop {
            run.advance(self, 1);
            self.device
                .poll(wgpu::PollType::wait_indefinitely())
                .map_err(|e| format!("the GPU: {e}"))?;
            progress(run.progress());
            if let Some(done) = run.finish(self) {
                return done;
            }
        }
    }

    /// Starts the trajectories of `starts` without waiting: [`GpuRun::advance`] submits
    /// the dispatches, [`GpuRun::finish`] gives the outcomes once read back. The browser's
    /// form (a frame submits a few dispatches), and what [`GpuEngine::run`] loops over.
    pub fn start(&self, kernel: &Arc<GpuKernel>, starts: &[(Vec<f64>, Vec<f64>)]) -> GpuRun {
        let device = &self.device;
        let count = u32::try_from(starts.len()).unwrap_or(u32::MAX);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("brazo map kernel"),
            source: wgpu::ShaderSource::Wgsl(kernel.wgsl.as_str().into()),
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("brazo map"),
            layout: None,
            module: &module,
            entry_point: Some("main"),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            cache: None,
        });
        // At least one float each: a buffer may not be empty.
        let mut state = kernel.initial_state(starts);
        let lanes_floats = state.len();
        state.resize(state.len().max(1), 0.0);
        let state_bytes = (state.len() * 4) as u64;
        let lanes = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("lanes"),
            contents: bytemuck::cast_slice(&state),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        });
        let refs = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("reference"),
            contents: bytemuck::cast_slice(&kernel.reference),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let params = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("params"),
            size: 16,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: state_bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("brazo map"),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: params.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: refs.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: lanes.as_entire_binding(),
                },
            ],
        });
        GpuRun {
            kernel: kernel.clone(),
            pipeline,
            bind,
            params,
            lanes,
            readback,
            count,
            lanes_floats,
            state_bytes,
            step0: 0,
            copied: false,
            mapped: Arc::new(Mutex::new(None)),
            errors_before: self.errors(),
            in_flight: Arc::new(AtomicU32::new(0)),
        }
    }

    /// Errors the device has reported so far.
    fn errors(&self) -> usize {
        lock(&self.errors).len()
    }
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Trajectories on their way through the GPU ([`GpuEngine::start`]).
pub struct GpuRun {
    kernel: Arc<GpuKernel>,
    pipeline: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
    params: wgpu::Buffer,
    lanes: wgpu::Buffer,
    readback: wgpu::Buffer,
    count: u32,
    lanes_floats: usize,
    state_bytes: u64,
    /// Steps submitted.
    step0: u64,
    /// The state's copy to `readback` submitted and its mapping asked for.
    copied: bool,
    /// The mapping's result, once the GPU has given it.
    mapped: Arc<Mutex<Option<Result<(), String>>>>,
    /// The device's error count when this run began: a later one is this run's.
    errors_before: usize,
    /// Submissions the GPU has not finished.
    in_flight: Arc<AtomicU32>,
}

/// Submissions a run keeps queued at most (the browser's frames stay free of a long queue).
const MAX_IN_FLIGHT: u32 = 2;

impl GpuRun {
    /// Submits up to `dispatches` more dispatches of [`STEPS_PER_DISPATCH`] steps (after the
    /// last, the copy back and its mapping), while fewer than two are queued. Returns at once.
    pub fn advance(&mut self, engine: &GpuEngine, dispatches: u32) {
        let total = self.kernel.total_steps;
        for _ in 0..dispatches {
            if self.copied || self.in_flight.load(Ordering::Acquire) >= MAX_IN_FLIGHT {
                return;
            }
            let mut encoder =
                engine
                    .device
                    .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                        label: Some("brazo map"),
                    });
            if self.step0 < total && self.count > 0 {
                let steps = (total - self.step0).min(u64::from(STEPS_PER_DISPATCH));
                let words: [u32; 4] = [self.step0 as u32, steps as u32, self.count, 0];
                engine
                    .queue
                    .write_buffer(&self.params, 0, bytemuck::cast_slice(&words));
                {
                    let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                        label: Some("brazo map"),
                        timestamp_writes: None,
                    });
                    pass.set_pipeline(&self.pipeline);
                    pass.set_bind_group(0, &self.bind, &[]);
                    pass.dispatch_workgroups(self.count.div_ceil(GpuKernel::WORKGROUP), 1, 1);
                }
                self.step0 += steps;
            } else {
                self.step0 = total;
            }
            let last = self.step0 >= total;
            if last {
                encoder.copy_buffer_to_buffer(&self.lanes, 0, &self.readback, 0, self.state_bytes);
            }
            engine.queue.submit(Some(encoder.finish()));
            self.in_flight.fetch_add(1, Ordering::AcqRel);
            let in_flight = self.in_flight.clone();
            engine.queue.on_submitted_work_done(move || {
                in_flight.fetch_sub(1, Ordering::AcqRel);
            });
            if last {
                let mapped = self.mapped.clone();
                self.readback.map_async(wgpu::MapMode::Read, .., move |r| {
                    *lock(&mapped) = Some(r.map_err(|e| format!("reading the map back: {e}")));
                });
                self.copied = true;
            }
        }
    }

    /// The share of the steps submitted (0–1).
    pub fn progress(&self) -> f64 {
        let total = self.kernel.total_steps.max(1);
        self.step0.min(total) as f64 / total as f64
    }

    /// The outcomes, once the GPU has run every step and the state is read back (`None`
    /// before: it does not wait; natively the caller polls the device).
    ///
    /// # Errors
    /// The shader did not compile or a buffer is larger than the device allows (wgpu's
    /// validation message), the device was lost, or the state could not be read back.
    pub fn finish(&mut self, engine: &GpuEngine) -> Option<Result<Vec<LaneOutcome>, String>> {
        if let Some(e) = lock(&engine.errors).get(self.errors_before) {
            return Some(Err(format!("the map's GPU kernel: {e}")));
        }
        if !cfg!(target_arch = "wasm32") {
            // Natively the callbacks run in poll; the browser runs them itself.
            let _polled = engine.device.poll(wgpu::PollType::Poll);
        }
        let mapped = lock(&self.mapped).take()?;
        if let Err(e) = mapped {
            return Some(Err(e));
        }
        let out: Vec<f32> = match self.readback.get_mapped_range(..) {
            Ok(data) => bytemuck::cast_slice(&data)[..self.lanes_floats].to_vec(),
            Err(e) => return Some(Err(format!("reading the map back: {e}"))),
        };
        self.readback.unmap();
        Some(Ok(self.kernel.outcomes(&out)))
    }
}

/// The cells of `points` (degrees of joints `axes`) of `base`, run on the GPU:
/// [`brazo_sim::sweep::run_points_on`]'s cells, from the GPU's trajectories.
///
/// # Errors
/// As [`GpuEngine::run`].
#[cfg(not(target_arch = "wasm32"))]
pub fn run_points_on(
    engine: &GpuEngine,
    batch: &Batch,
    kernel: &Arc<GpuKernel>,
    base: &Scenario,
    axes: Axes,
    points: &[(f64, f64)],
    progress: impl FnMut(f64),
) -> Result<Vec<SweepCell>, String> {
    let starts: Vec<Option<(Vec<f64>, Vec<f64>)>> = points
        .iter()
        .map(|&(a, b)| batch.start_of(&point_scenario_on(base, axes, a, b)))
        .collect();
    let runnable: Vec<(Vec<f64>, Vec<f64>)> = starts.iter().flatten().cloned().collect();
    let outcomes = engine.run(kernel, &runnable, progress)?;
    Ok(cells_of_starts(points, &starts, |_| outcomes))
}
