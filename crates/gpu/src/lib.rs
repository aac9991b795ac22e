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
use brazo_sim::batch::{Batch, LaneOutcome};
use brazo_sim::sweep::{cells_of_starts, point_scenario_on, Axes, SweepCell};
use brazo_sim::Scenario;
use wgpu::util::DeviceExt as _;

/// RK4 steps each dispatch advances every trajectory (a submission stays well under a
/// desktop driver's watchdog, and progress can be told between them).
pub const STEPS_PER_DISPATCH: u32 = 2000;

/// A wgpu device that runs map kernels.
pub struct GpuEngine {
    device: wgpu::Device,
    queue: wgpu::Queue,
    info: wgpu::AdapterInfo,
}

impl GpuEngine {
    /// The first adapter that offers compute (`WGPU_BACKEND`, `WGPU_ADAPTER_NAME` choose,
    /// as in wgpu's examples; else any, a software one last).
    ///
    /// # Errors
    /// No adapter, or none with compute shaders (a WebGL2-only one).
    pub fn new() -> Result<Self, String> {
        pollster::block_on(Self::new_async())
    }

    /// [`GpuEngine::new`], awaited (the browser's form).
    ///
    /// # Errors
    /// As [`GpuEngine::new`].
    pub async fn new_async() -> Result<Self, String> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        if std::env::var_os("WGPU_BACKEND").is_none() {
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
        Ok(Self {
            device,
            queue,
            info,
        })
    }

    /// The adapter, as the map names it: "NAME (BACKEND)".
    pub fn adapter(&self) -> String {
        format!("{} ({:?})", self.info.name, self.info.backend)
    }

    /// Runs every start `(q, q̇)` of `kernel`'s scenario to its end; `progress` hears the
    /// share done after each dispatch.
    ///
    /// # Errors
    /// The shader did not compile or a buffer is larger than the device allows (a wgpu
    /// validation error, with its message), or the device was lost.
    pub fn run(
        &self,
        kernel: &GpuKernel,
        starts: &[(Vec<f64>, Vec<f64>)],
        mut progress: impl FnMut(f64),
    ) -> Result<Vec<LaneOutcome>, String> {
        if starts.is_empty() {
            return Ok(Vec::new());
        }
        let device = &self.device;
        let count = u32::try_from(starts.len()).map_err(|_| "too many starts".to_string())?;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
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
        let state = kernel.initial_state(starts);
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
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(format!("the map's GPU kernel: {e}"));
        }
        let groups = count.div_ceil(GpuKernel::WORKGROUP);
        let total = kernel.total_steps;
        let mut step0 = 0_u64;
        while step0 < total {
            let steps = (total - step0).min(u64::from(STEPS_PER_DISPATCH));
            let words: [u32; 4] = [step0 as u32, steps as u32, count, 0];
            self.queue
                .write_buffer(&params, 0, bytemuck::cast_slice(&words));
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("brazo map"),
            });
            {
                let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("brazo map"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(&pipeline);
                pass.set_bind_group(0, &bind, &[]);
                pass.dispatch_workgroups(groups, 1, 1);
            }
            if step0 + steps >= total {
                encoder.copy_buffer_to_buffer(&lanes, 0, &readback, 0, state_bytes);
            }
            self.queue.submit(Some(encoder.finish()));
            device
                .poll(wgpu::PollType::wait_indefinitely())
                .map_err(|e| format!("the GPU: {e}"))?;
            step0 += steps;
            progress(step0 as f64 / total as f64);
        }
        if total == 0 {
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("brazo map"),
            });
            encoder.copy_buffer_to_buffer(&lanes, 0, &readback, 0, state_bytes);
            self.queue.submit(Some(encoder.finish()));
        }
        readback.map_async(wgpu::MapMode::Read, .., |_| {});
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| format!("the GPU: {e}"))?;
        let out: Vec<f32> = {
            let data = readback
                .get_mapped_range(..)
                .map_err(|e| format!("reading the map back: {e}"))?;
            bytemuck::cast_slice(&data).to_vec()
        };
        readback.unmap();
        Ok(kernel.outcomes(&out))
    }
}

/// The cells of `points` (degrees of joints `axes`) of `base`, run on the GPU:
/// [`brazo_sim::sweep::run_points_on`]'s cells, from the GPU's trajectories.
///
/// # Errors
/// As [`GpuEngine::run`].
pub fn run_points_on(
    engine: &GpuEngine,
    batch: &Batch,
    kernel: &GpuKernel,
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
