//! The map on the GPU (the panel's "GPU"): the scenario's kernel (`Batch::gpu_kernel`, its
//! law and arm traced to WGSL) run by `brazo-gpu`. Natively a level's points run on a worker
//! thread, which waits for the GPU; in the browser the adapter (WebGPU) comes
//! asynchronously and a level's dispatches are submitted a few a frame ([`GpuLevel`]), the
//! page's thread never waiting. Where there is no adapter with compute (WebGL2 only), no GPU
//! form, or the GPU fails, the map runs on the CPU and says why.

use std::sync::Arc;

use brazo_gpu::{GpuEngine, GpuRun};
use brazo_sim::batch::gpu::GpuKernel;
use brazo_sim::batch::Batch;
use brazo_sim::sweep::{cells_of_starts, point_scenario_on, Axes, SweepCell};
use brazo_sim::Scenario;

/// A GPU that runs the map, the scenario's kernel, and its batch engine (which reads the
/// starts).
#[derive(Clone)]
pub struct Gpu {
    pub engine: Arc<GpuEngine>,
    pub kernel: Arc<GpuKernel>,
    pub batch: Arc<Batch>,
}

/// Where the map's GPU stands.
pub enum GpuState {
    /// Not used: why (empty where the map did not ask for it).
    Off(String),
    /// The browser's adapter is being asked for.
    Pending {
        kernel: Arc<GpuKernel>,
        batch: Arc<Batch>,
    },
    Ready(Gpu),
}

impl GpuState {
    /// The GPU for `base`'s map where `wanted`; `batch`: its batch engine where the caller
    /// has one (else it is built here).
    pub fn new(wanted: bool, base: &Scenario, batch: Option<&Arc<Batch>>) -> Self {
        if !wanted {
            return Self::Off(String::new());
        }
        let batch = match batch {
            Some(b) => b.clone(),
            None => match brazo_sim::sweep::batch_for(base) {
                Ok(b) => Arc::new(b),
                Err(e) => return Self::Off(e),
            },
        };
        let kernel = match batch.gpu_kernel() {
            Ok(k) => Arc::new(k),
            Err(e) => return Self::Off(format!("no GPU form: {e}")),
        };
        let mut state = Self::Pending { kernel, batch };
        state.poll();
        state
    }

    /// Takes the adapter once the browser has given it (natively at once).
    pub fn poll(&mut self) {
        let Self::Pending { kernel, batch } = self else {
            return;
        };
        match engine() {
            None => {}
            Some(Ok(engine)) => {
                *self = Self::Ready(Gpu {
                    engine,
                    kernel: kernel.clone(),
                    batch: batch.clone(),
                });
            }
            Some(Err(e)) => *self = Self::Off(e),
        }
    }

    pub fn ready(&self) -> Option<&Gpu> {
        match self {
            Self::Ready(g) => Some(g),
            _ => None,
        }
    }

    pub fn pending(&self) -> bool {
        matches!(self, Self::Pending { .. })
    }

    /// Why the map asked for the GPU and does not use it.
    pub fn why_not(&self) -> Option<&str> {
        match self {
            Self::Off(why) if !why.is_empty() => Some(why),
            _ => None,
        }
    }
}

/// The GPU device, made once: `None` while the browser is still answering.
#[cfg(not(target_arch = "wasm32"))]
fn engine() -> Option<Result<Arc<GpuEngine>, String>> {
    static ENGINE: std::sync::OnceLock<Result<Arc<GpuEngine>, String>> = std::sync::OnceLock::new();
    Some(
        ENGINE
            .get_or_init(|| GpuEngine::new().map(Arc::new))
            .clone(),
    )
}

/// The GPU device, made once: `None` while the browser is still answering.
#[cfg(target_arch = "wasm32")]
fn engine() -> Option<Result<Arc<GpuEngine>, String>> {
    use std::cell::RefCell;
    use std::rc::Rc;
    type Slot = Rc<RefCell<Option<Result<Arc<GpuEngine>, String>>>>;
    thread_local! {
        static SLOT: RefCell<Option<Slot>> = const { RefCell::new(None) };
    }
    SLOT.with(|s| {
        let mut s = s.borrow_mut();
        let slot = s.get_or_insert_with(|| {
            let slot: Slot = Rc::new(RefCell::new(None));
            let fill = slot.clone();
            wasm_bindgen_futures::spawn_local(async move {
                let made = GpuEngine::new_async().await.map(Arc::new);
                *fill.borrow_mut() = Some(made);
            });
            slot
        });
        let answer = slot.borrow().clone();
        answer
    })
}

/// One level's points on the GPU, submitted a few dispatches at a time without waiting.
pub struct GpuLevel {
    run: GpuRun,
    points: Vec<(f64, f64)>,
    starts: Vec<Option<(Vec<f64>, Vec<f64>)>>,
}

/// Dispatches a frame submits (each [`brazo_gpu::STEPS_PER_DISPATCH`] steps; at most two are
/// queued).
const DISPATCHES_PER_FRAME: u32 = 2;

impl GpuLevel {
    /// Starts `points` (degrees of joints `axes`) of `base`.
    pub fn start(gpu: &Gpu, base: &Scenario, axes: Axes, points: Vec<(f64, f64)>) -> Self {
        let starts: Vec<Option<(Vec<f64>, Vec<f64>)>> = points
            .iter()
            .map(|&(a, b)| gpu.batch.start_of(&point_scenario_on(base, axes, a, b)))
            .collect();
        let runnable: Vec<(Vec<f64>, Vec<f64>)> = starts.iter().flatten().cloned().collect();
        let run = gpu.engine.start(&gpu.kernel, &runnable);
        Self {
            run,
            points,
            starts,
        }
    }

    /// Submits this frame's dispatches; the level's cells once the GPU has run them all.
    pub fn poll(&mut self, gpu: &Gpu) -> Option<Result<Vec<SweepCell>, String>> {
        self.run.advance(&gpu.engine, DISPATCHES_PER_FRAME);
        let outcomes = match self.run.finish(&gpu.engine)? {
            Ok(o) => o,
            Err(e) => return Some(Err(e)),
        };
        Some(Ok(cells_of_starts(&self.points, &self.starts, |_| {
            outcomes
        })))
    }

    /// The share of the level's steps submitted (0–1).
    pub fn progress(&self) -> f64 {
        self.run.progress()
    }
}
