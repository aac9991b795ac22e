//! The map's background computation: level by level ([`brazo_sim::map`]), each level's points
//! to run a [`Work`] on the app's job engine, the points the basin rule interpolates stored
//! at once when the level is planned.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use brazo_sim::map::{self, angle_deg, new_points, points_per_axis, Refinement};
use brazo_sim::sweep::{point_scenario_on, Axes, SweepCell};
use brazo_sim::{Scenario, Session};
use web_time::{Duration, Instant};

use super::gpu::{Gpu, GpuLevel, GpuState};
use crate::jobs::{Jobs, RunsOn, Work};
use crate::workers::{Answer, Remote};

/// Starts per task: whole lane groups of the batch engine.
const TASK: usize = 2 * brazo_sim::batch::LANES;

/// What a map is computed for: the scenario (its duration the map's horizon), the joints of
/// its axes, its finest level and its refinement.
#[derive(Clone, Debug, PartialEq)]
pub struct MapSpec {
    pub base: Scenario,
    pub axes: Axes,
    pub finest: u32,
    pub refinement: Refinement,
    /// Run the points on the GPU where it can ([`super::gpu`]).
    pub gpu: bool,
}

impl MapSpec {
    /// What the map's cells depend on: the spec with the two swept initial angles set aside
    /// (every cell sets them) and the names, but every other part of the start — the initial
    /// velocities, the other joints' angles — kept, since each cell starts from them.
    pub fn signature(&self) -> Self {
        let mut s = self.clone();
        s.base = point_scenario_on(&self.base, self.axes, 0.0, 0.0);
        s.base.name = String::new();
        s.base.description = None;
        s
    }

    /// Points per axis.
    pub fn n(&self) -> usize {
        points_per_axis(self.finest)
    }
}

/// One map being computed.
pub struct Job {
    pub spec: MapSpec,
    /// Cells on the finest grid (row-major in the first axis), `None` until known.
    cells: Arc<Mutex<Vec<Option<SweepCell>>>>,
    /// Which known cells were interpolated, not run.
    interpolated: Vec<bool>,
    interpolated_count: usize,
    /// The level in progress (past the finest: finished) and its points' work.
    level: u32,
    jobs: Option<Jobs<MapWork>>,
    /// Points run in the levels before the one in progress.
    computed_before: usize,
    /// Of the last level the basin rule planned, the share it runs (for the estimate).
    run_share: f64,
    /// The batch engine for the base scenario, natively where it applies.
    batch: Option<Arc<brazo_sim::batch::Batch>>,
    /// The GPU where the spec asks for it and it runs the scenario; why not where it does
    /// not (the CPU runs the map).
    gpu: GpuState,
    /// The browser's level in progress on the GPU.
    gpu_level: Option<(GpuLevel, MapWork)>,
    /// A level waiting for the browser's adapter.
    waiting: Option<MapWork>,
    /// The base scenario in TOML, for Web Workers (in the browser).
    base_toml: Option<String>,
    pub started: Instant,
    pub finished_at: Option<Duration>,
    pub cancelled: bool,
    pub engine: String,
    /// Where the work ran when `engine` was written (it is rewritten only when that changes).
    noted: Option<RunsOn>,
}

/// One level's points to run, `TASK` of them a task, and the cells they give.
struct MapWork {
    base: Scenario,
    /// The base scenario as a Web Worker reads it (`None`: it does not write as TOML, and
    /// the page's thread computes).
    base_toml: Option<String>,
    axes: Axes,
    n: usize,
    order: Vec<(usize, usize)>,
    cells: Arc<Mutex<Vec<Option<SweepCell>>>>,
    done: AtomicUsize,
    batch: Option<Arc<brazo_sim::batch::Batch>>,
    /// The GPU and the scenario's kernel: the level runs there as one task.
    gpu: Option<Gpu>,
    /// Why the GPU gave up on this level (the CPU ran it).
    gpu_failure: Mutex<Option<String>>,
}

/// A task begun on the frame's thread: its next start and that start's run, if begun.
struct MapTask {
    task: usize,
    next: usize,
    run: Option<Session>,
}

impl MapWork {
    /// Natively: the points on the GPU, waiting for it (`None`: no GPU, or it failed and
    /// said why in `gpu_failure`).
    #[cfg(not(target_arch = "wasm32"))]
    fn on_gpu(&self, points: &[(f64, f64)]) -> Option<Vec<SweepCell>> {
        let g = self.gpu.as_ref()?;
        brazo_gpu::run_points_on(
            &g.engine,
            &g.batch,
            &g.kernel,
            &self.base,
            self.axes,
            points,
            |_| {},
        )
        .map_err(|e| *lock(&self.gpu_failure) = Some(e))
        .ok()
    }

    /// In the browser the job drives the GPU ([`GpuLevel`]), not the tasks.
    #[cfg(target_arch = "wasm32")]
    fn on_gpu(&self, _points: &[(f64, f64)]) -> Option<Vec<SweepCell>> {
        None
    }

    fn store(&self, at: (usize, usize), cell: SweepCell) {
        lock(&self.cells)[at.0 * self.n + at.1] = Some(cell);
        self.done.fetch_add(1, Ordering::Relaxed);
    }

    /// The starts of task `t` (on the GPU, the level is one task).
    fn task(&self, t: usize) -> &[(usize, usize)] {
        let size = if self.gpu.is_some() {
            self.order.len().max(1)
        } else {
            TASK
        };
        &self.order[t * size..((t + 1) * size).min(self.order.len())]
    }

    fn angles(&self, (i, j): (usize, usize)) -> (f64, f64) {
        (angle_deg(i, self.n), angle_deg(j, self.n))
    }
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

impl Work for MapWork {
    type Partial = MapTask;

    fn tasks(&self) -> usize {
        if self.gpu.is_some() {
            return usize::from(!self.order.is_empty());
        }
        self.order.len().div_ceil(TASK)
    }

    /// Natively: the batch engine on the task's lane groups (the scalar one where it does
    /// not apply).
    fn run(&self, t: usize, cancel: &AtomicBool) -> bool {
        let task = self.task(t);
        let points: Vec<(f64, f64)> = task.iter().map(|&p| self.angles(p)).collect();
        let on_gpu = self.on_gpu(&points);
        let result = match (on_gpu, &self.batch) {
            (Some(cells), _) => cells,
            (None, Some(b)) if self.gpu.is_some() => points
                .chunks(TASK)
                .flat_map(|c| brazo_sim::sweep::run_points_on(b, &self.base, self.axes, c))
                .collect(),
            (None, Some(b)) => brazo_sim::sweep::run_points_on(b, &self.base, self.axes, &points),
            (None, None) => points
                .iter()
                .map(|&(a, b)| brazo_sim::sweep::run_point_on(&self.base, self.axes, a, b))
                .collect(),
        };
        if cancel.load(Ordering::Relaxed) {
            return false;
        }
        for (&at, cell) in task.iter().zip(result) {
            self.store(at, cell);
        }
        true
    }

    fn begin(&self, t: usize) -> Option<MapTask> {
        Some(MapTask {
            task: t,
            next: 0,
            run: None,
        })
    }

    /// In the browser: the task's starts one after the other, each a resumable scalar run.
    fn advance(&self, m: &mut MapTask, deadline: Instant, cancel: &AtomicBool) -> bool {
        let task = self.task(m.task);
        while Instant::now() < deadline && !cancel.load(Ordering::Relaxed) {
            let Some(&at) = task.get(m.next) else {
                return true;
            };
            let (a, b) = self.angles(at);
            let session = match &mut m.run {
                Some(s) => s,
                None => match Session::new(&point_scenario_on(&self.base, self.axes, a, b)) {
                    Ok(s) => m.run.insert(s),
                    Err(_) => {
                        self.store(at, SweepCell::from_report(a, b, None));
                        m.next += 1;
                        continue;
                    }
                },
            };
            let mut failed_run = false;
            while !session.finished() && Instant::now() < deadline {
                if session.step_many(256.min(session.steps_left())).is_err() {
                    failed_run = true;
                    break;
                }
            }
            if failed_run || session.finished() {
                let report = if failed_run {
                    None
                } else {
                    session.finish().ok().map(|_| session.metrics())
                };
                self.store(at, SweepCell::from_report(a, b, report.as_ref()));
                m.run = None;
                m.next += 1;
            }
        }
        m.next >= task.len()
    }

    /// The task's scenario, axes and starts: `[axis_a, axis_b, a0, b0, a1, b1, …]`.
    fn remote(&self, t: usize) -> Option<Remote> {
        let batch = f64::from(u8::from(WORKERS_BATCH.load(Ordering::Relaxed)));
        let mut args = vec![self.axes.0 as f64, self.axes.1 as f64, batch];
        for &p in self.task(t) {
            let (a, b) = self.angles(p);
            args.extend([a, b]);
        }
        Some(Remote {
            kind: "map",
            scenario: self.base_toml.clone()?,
            args,
        })
    }

    /// Three numbers a start ([`remote_task`]).
    fn accept(&self, t: usize, answer: &Answer) -> Result<(), String> {
        let answer = &answer.numbers;
        let task = self.task(t);
        if answer.len() != 3 * task.len() {
            return Err(format!(
                "{} numbers for {} starts",
                answer.len(),
                task.len()
            ));
        }
        for (&at, c) in task.iter().zip(answer.chunks_exact(3)) {
            let (a, b) = self.angles(at);
            self.store(at, decode(a, b, c));
        }
        Ok(())
    }
}

/// Whether Web Workers run the map's starts on the batch engine (where it applies) or on the
/// scalar one: the same cells either way; the map bench measures both.
pub static WORKERS_BATCH: AtomicBool = AtomicBool::new(true);

/// A Web Worker's map task: the cells of the starts in `args` (`[axis_a, axis_b, batch, a0,
/// b0, …]`, degrees) of the scenario `toml`, on the batch engine where it applies when `batch`
/// is 1 (else the scalar one), three numbers a cell: its settling time (NaN: none), settled,
/// diverged (1 or 0).
///
/// # Errors
/// A scenario that does not read, axes that are not two of its joints, an odd count of angles.
pub fn remote_task(toml: &str, args: &[f64]) -> Result<Vec<f64>, String> {
    let base = Scenario::from_toml_str(toml).map_err(|e| e.to_string())?;
    let [a, b, batched, angles @ ..] = args else {
        return Err("a map task names its two axes and its engine".into());
    };
    if angles.len() % 2 != 0 {
        return Err("a map task's angles come in pairs".into());
    }
    let axes = Axes(*a as usize, *b as usize).check(base.dof())?;
    let points: Vec<(f64, f64)> = angles.chunks_exact(2).map(|p| (p[0], p[1])).collect();
    let batch = if *batched != 0.0 {
        brazo_sim::sweep::cpu_batch_for(&base).ok()
    } else {
        None
    };
    let cells: Vec<SweepCell> = match batch {
        Some(batch) => brazo_sim::sweep::run_points_on(&batch, &base, axes, &points),
        None => points
            .iter()
            .map(|&(a, b)| brazo_sim::sweep::run_point_on(&base, axes, a, b))
            .collect(),
    };
    Ok(cells
        .iter()
        .flat_map(|c| {
            [
                c.settling_s.unwrap_or(f64::NAN),
                f64::from(u8::from(c.settled)),
                f64::from(u8::from(c.diverged)),
            ]
        })
        .collect())
}

/// A cell from [`remote_task`]'s three numbers.
fn decode(a: f64, b: f64, c: &[f64]) -> SweepCell {
    SweepCell {
        q1_0_deg: a,
        q2_0_deg: b,
        settling_s: (!c[0].is_nan()).then_some(c[0]),
        settled: c[1] != 0.0,
        diverged: c[2] != 0.0,
    }
}

impl Job {
    pub fn new(spec: MapSpec) -> Self {
        let n = spec.n();
        // The batch engine runs on worker threads; the browser's slices run scalar sessions.
        let batch = if cfg!(target_arch = "wasm32") {
            None
        } else {
            brazo_sim::sweep::cpu_batch_for(&spec.base)
                .ok()
                .map(Arc::new)
        };
        let gpu = GpuState::new(spec.gpu, &spec.base, batch.as_ref());
        let base_toml = if cfg!(target_arch = "wasm32") {
            spec.base.to_toml_string_for_running().ok()
        } else {
            None
        };
        let mut job = Self {
            spec,
            cells: Arc::new(Mutex::new(vec![None; n * n])),
            interpolated: vec![false; n * n],
            interpolated_count: 0,
            level: map::FIRST_LEVEL,
            jobs: None,
            computed_before: 0,
            run_share: 0.5,
            batch,
            gpu,
            gpu_level: None,
            waiting: None,
            base_toml,
            started: Instant::now(),
            finished_at: None,
            cancelled: false,
            engine: String::new(),
            noted: None,
        };
        job.start_level();
        job.note_engine();
        job
    }

    /// What computes the level in progress (the first level's engine stays named when the
    /// map is done).
    fn note_engine(&mut self) {
        if self.waiting.is_some() {
            self.engine = "GPU: waiting for the browser's WebGPU adapter".into();
            return;
        }
        if self.gpu_level.is_some() {
            if let Some(g) = self.gpu.ready() {
                self.engine = format!("GPU, {}, f32 (WebGPU)", g.engine.adapter());
            }
            return;
        }
        let Some(jobs) = &self.jobs else { return };
        let runs_on = jobs.runs_on();
        let gpu_gave_up = lock(&jobs.work.gpu_failure).is_some() && !self.engine.contains("(GPU: ");
        if self.noted == Some(runs_on) && !gpu_gave_up {
            return;
        }
        self.noted = Some(runs_on);
        let batched = self.batch.is_some();
        let gpu_failure = lock(&jobs.work.gpu_failure).clone();
        if let (true, None) = (jobs.work.gpu.is_some(), &gpu_failure) {
            if let Some(g) = self.gpu.ready() {
                self.engine = format!("GPU, {}, f32", g.engine.adapter());
                return;
            }
        }
        // The GPU asked for and not running: why, after the CPU engine's name.
        let why = match (self.gpu.why_not(), gpu_failure) {
            (_, Some(e)) => format!(" (GPU: {e})"),
            (Some(e), None) => format!(" (GPU: {e})"),
            _ => String::new(),
        };
        // The lanes' instruction set: AVX-512 / AVX2 / baseline natively, simd128 in wasm (the
        // Web Workers run the page's own module).
        let isa = brazo_sim::batch::Batch::instruction_set();
        self.engine = match runs_on {
            RunsOn::Threads if batched => format!("batch engine ({isa}), worker threads"),
            RunsOn::Threads => "scalar engine, worker threads".into(),
            RunsOn::WebWorkers(n) if WORKERS_BATCH.load(Ordering::Relaxed) => {
                format!("Web Workers ({n}), batch engine ({isa}) where it applies")
            }
            RunsOn::WebWorkers(n) => format!("Web Workers ({n}), scalar engine"),
            RunsOn::Slices => match &jobs.remote_failure {
                Some(why) => format!("scalar engine, time slices: {why}"),
                None => "scalar engine, time slices".into(),
            },
        } + &why;
    }

    /// Plans the level in progress, stores what it interpolates and starts its points (the
    /// next level at once where it runs none).
    fn start_level(&mut self) {
        while self.level <= self.spec.finest {
            let plan = {
                let cells = lock(&self.cells);
                map::plan_level(self.level, self.spec.finest, &cells, self.spec.refinement)
            };
            let n = self.spec.n();
            if !plan.interpolate.is_empty() || self.level > map::COARSE_LEVEL {
                let all = plan.compute.len() + plan.interpolate.len();
                self.run_share = plan.compute.len() as f64 / all.max(1) as f64;
            }
            {
                let mut cells = lock(&self.cells);
                for ((i, j), cell) in plan.interpolate {
                    cells[i * n + j] = Some(cell);
                    self.interpolated[i * n + j] = true;
                    self.interpolated_count += 1;
                }
            }
            if !plan.compute.is_empty() {
                let work = MapWork {
                    base: self.spec.base.clone(),
                    base_toml: self.base_toml.clone(),
                    axes: self.spec.axes,
                    n,
                    order: plan.compute,
                    cells: self.cells.clone(),
                    done: AtomicUsize::new(0),
                    batch: self.batch.clone(),
                    // Natively a worker thread runs the level on the GPU, waiting for it.
                    gpu: if cfg!(target_arch = "wasm32") {
                        None
                    } else {
                        self.gpu.ready().cloned()
                    },
                    gpu_failure: Mutex::new(None),
                };
                self.launch(work);
                return;
            }
            self.level += 1;
        }
        self.jobs = None;
    }

    /// Starts a level's work: in the browser on the GPU where it is ready (or waits for its
    /// adapter), else on the job engine.
    fn launch(&mut self, work: MapWork) {
        self.jobs = None;
        if cfg!(target_arch = "wasm32") {
            if self.gpu.pending() {
                self.waiting = Some(work);
                return;
            }
            if let Some(g) = self.gpu.ready() {
                let points = work.order.iter().map(|&p| work.angles(p)).collect();
                self.gpu_level = Some((GpuLevel::start(g, &work.base, work.axes, points), work));
                return;
            }
        }
        self.jobs = Some(Jobs::start(work, "brazo-roa"));
    }

    /// The browser's GPU: its adapter taken when it comes, a level's dispatches submitted,
    /// its cells stored when read back (or, where the GPU failed, the level handed to the
    /// CPU).
    fn poll_gpu(&mut self) {
        self.gpu.poll();
        if !self.gpu.pending() {
            if let Some(work) = self.waiting.take() {
                self.launch(work);
            }
        }
        let Some((level, work)) = &mut self.gpu_level else {
            return;
        };
        let Some(gpu) = self.gpu.ready() else { return };
        match level.poll(gpu) {
            None => {}
            Some(Ok(cells)) => {
                for (&at, cell) in work.order.iter().zip(cells) {
                    work.store(at, cell);
                }
                self.computed_before += work.order.len();
                self.gpu_level = None;
                self.level += 1;
                self.start_level();
            }
            Some(Err(e)) => {
                self.gpu = GpuState::Off(e);
                if let Some((_, work)) = self.gpu_level.take() {
                    self.jobs = Some(Jobs::start(work, "brazo-roa"));
                }
                self.noted = None;
            }
        }
    }

    /// Called every frame: moves on to the next level when one is done; in the browser (or
    /// without threads) works within `budget`.
    pub fn poll(&mut self, budget: Duration) {
        if self.cancelled {
            return;
        }
        self.poll_gpu();
        if let Some(jobs) = &mut self.jobs {
            if jobs.work.done.load(Ordering::Relaxed) < jobs.work.order.len() {
                jobs.poll(budget);
            }
            // A level done: the next one is planned (one a frame, within the frame's budget).
            if jobs.work.done.load(Ordering::Relaxed) >= jobs.work.order.len() {
                self.computed_before += jobs.work.order.len();
                self.level += 1;
                self.start_level();
            }
        }
        self.note_engine();
        if self.is_finished() && self.finished_at.is_none() {
            self.finished_at = Some(self.started.elapsed());
        }
    }

    /// Stops the computation; the cells known stay.
    pub fn cancel(&mut self) {
        if let Some(jobs) = &self.jobs {
            jobs.cancel();
        }
        self.gpu_level = None;
        self.waiting = None;
        self.cancelled = true;
    }

    /// The points run so far.
    pub fn computed(&self) -> usize {
        let on_gpu = self.gpu_level.as_ref().map_or(0, |(level, work)| {
            // Stored when read back: the steps submitted say how far it is.
            ((level.progress() * work.order.len() as f64) as usize).min(work.order.len() - 1)
        });
        self.computed_before
            + on_gpu
            + self
                .jobs
                .as_ref()
                .map_or(0, |j| j.work.done.load(Ordering::Relaxed))
    }

    /// The cells interpolated so far.
    pub fn interpolated_count(&self) -> usize {
        self.interpolated_count
    }

    /// The cells known (run or interpolated).
    pub fn done(&self) -> usize {
        self.computed() + self.interpolated_count
    }

    /// The cells in all.
    pub fn total(&self) -> usize {
        self.spec.n() * self.spec.n()
    }

    pub fn is_finished(&self) -> bool {
        self.level > self.spec.finest
    }

    /// The finest level whose points are all known, if any.
    pub fn complete_level(&self) -> Option<u32> {
        (self.level > map::FIRST_LEVEL).then(|| (self.level - 1).min(self.spec.finest))
    }

    /// Seconds left, estimated from the time a point has taken so far and the points left:
    /// the level in progress's, and the finer levels' (all of them, or under the basin rule
    /// the share of them its last level ran). `None` before a few points are done.
    pub fn eta_s(&self) -> Option<f64> {
        let computed = self.computed();
        if self.is_finished() || self.cancelled || computed < 8 {
            return None;
        }
        let per_point = self.started.elapsed().as_secs_f64() / computed as f64;
        let in_level = self.jobs.as_ref().map_or(0, |j| {
            j.work.order.len() - j.work.done.load(Ordering::Relaxed).min(j.work.order.len())
        });
        let later: f64 = (self.level + 1..=self.spec.finest)
            .map(|k| {
                let share = match self.spec.refinement {
                    Refinement::Basin { .. } if k > map::COARSE_LEVEL => self.run_share,
                    _ => 1.0,
                };
                new_points(k, self.spec.finest).len() as f64 * share
            })
            .sum();
        Some(per_point * (in_level as f64 + later))
    }

    /// A copy of the cells known.
    pub fn cells(&self) -> Vec<Option<SweepCell>> {
        lock(&self.cells).clone()
    }

    /// Which cells were interpolated.
    pub fn interpolated(&self) -> &[bool] {
        &self.interpolated
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn work(sc: &Scenario, order: &[(usize, usize)], n: usize, toml: bool) -> MapWork {
        MapWork {
            base: sc.clone(),
            base_toml: toml.then(|| sc.to_toml_string().expect("writes")),
            axes: Axes(0, 1),
            n,
            order: order.to_vec(),
            cells: Arc::new(Mutex::new(vec![None; n * n])),
            done: AtomicUsize::new(0),
            batch: brazo_sim::sweep::cpu_batch_for(sc).ok().map(Arc::new),
            gpu: None,
            gpu_failure: Mutex::new(None),
        }
    }

    /// A task sent to a Web Worker — its message through `worker_task`, the answer through
    /// `accept` — gives the cells the worker threads compute, bit for bit: on the seed's arm
    /// (batch engine) and on the UR5 (its URDF named in the message's TOML). Bad messages and
    /// answers are errors.
    #[test]
    fn a_task_sent_to_a_web_worker_gives_the_cells_of_the_threads() {
        let no = AtomicBool::new(false);
        for (name, duration_s) in [
            ("seed000_ic_sweep_sliding", 0.5),
            ("urdf_ur5_pd_gravity", 0.02),
        ] {
            let text = brazo_sim::presets::preset(name).expect("preset");
            let mut sc = Scenario::from_toml_str(text).expect("parses");
            sc.duration_s = duration_s;
            let order = new_points(map::FIRST_LEVEL, 3);
            let (threads, remote) = (work(&sc, &order, 9, false), work(&sc, &order, 9, true));
            assert!(threads.remote(0).is_none(), "no TOML, no message");
            for t in 0..threads.tasks() {
                assert!(threads.run(t, &no));
                let m = remote.remote(t).expect("a message");
                let answer = crate::tasks::worker_task(m.kind, &m.scenario, &m.args).expect("runs");
                // The scalar engine in the worker gives the same numbers.
                let mut scalar = m.args.clone();
                scalar[2] = 0.0;
                let by_scalar =
                    crate::tasks::worker_task(m.kind, &m.scenario, &scalar).expect("runs");
                let bits = |a: &Answer| a.numbers.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    bits(&by_scalar),
                    bits(&answer),
                    "{name}: task {t} on the scalar engine"
                );
                remote.accept(t, &answer).expect("an answer");
            }
            let (a, b) = (lock(&threads.cells).clone(), lock(&remote.cells).clone());
            assert_eq!(a.iter().flatten().count(), 25, "{name}");
            assert_eq!(a, b, "{name}");
            let short = Answer {
                numbers: vec![1.0, 0.0],
                text: String::new(),
            };
            assert!(remote.accept(0, &short).is_err());
        }
        let bad =
            |kind: &str, toml: &str, args: &[f64]| crate::tasks::worker_task(kind, toml, args);
        assert!(bad("what", "", &[]).unwrap_err().contains("no task"));
        assert!(bad("map", "duration_s = [", &[0.0, 1.0]).is_err());
        let toml = Scenario::from_toml_str(
            brazo_sim::presets::preset("seed000_ic_sweep_sliding").expect("preset"),
        )
        .expect("parses")
        .to_toml_string()
        .expect("writes");
        assert!(bad("map", &toml, &[0.0, 1.0, 1.0, 5.0])
            .unwrap_err()
            .contains("pairs"));
        assert!(bad("map", &toml, &[0.0, 4.0, 1.0])
            .unwrap_err()
            .contains("joint 5"));
        assert!(bad("map", &toml, &[0.0, 1.0]).is_err());
    }
}
