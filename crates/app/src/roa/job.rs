//! The map's background computation: level by level ([`brazo_sim::map`]), each level's points
//! to run a [`Work`] on the app's job engine, the points the basin rule interpolates stored
//! at once when the level is planned.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use brazo_sim::map::{self, angle_deg, new_points, points_per_axis, Refinement};
use brazo_sim::sweep::{point_scenario_on, Axes, SweepCell};
use brazo_sim::{Scenario, Session};
use web_time::{Duration, Instant};

use crate::jobs::{Jobs, Work};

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
    pub started: Instant,
    pub finished_at: Option<Duration>,
    pub cancelled: bool,
    pub engine: &'static str,
}

/// One level's points to run, `TASK` of them a task, and the cells they give.
struct MapWork {
    base: Scenario,
    axes: Axes,
    n: usize,
    order: Vec<(usize, usize)>,
    cells: Arc<Mutex<Vec<Option<SweepCell>>>>,
    done: AtomicUsize,
    batch: Option<Arc<brazo_sim::batch::Batch>>,
}

/// A task begun on the frame's thread: its next start and that start's run, if begun.
struct MapTask {
    task: usize,
    next: usize,
    run: Option<Session>,
}

impl MapWork {
    fn store(&self, at: (usize, usize), cell: SweepCell) {
        lock(&self.cells)[at.0 * self.n + at.1] = Some(cell);
        self.done.fetch_add(1, Ordering::Relaxed);
    }

    /// The starts of task `t`.
    fn task(&self, t: usize) -> &[(usize, usize)] {
        &self.order[t * TASK..((t + 1) * TASK).min(self.order.len())]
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
        self.order.len().div_ceil(TASK)
    }

    /// Natively: the batch engine on the task's lane groups (the scalar one where it does
    /// not apply).
    fn run(&self, t: usize, cancel: &AtomicBool) -> bool {
        let task = self.task(t);
        let points: Vec<(f64, f64)> = task.iter().map(|&p| self.angles(p)).collect();
        let result = match &self.batch {
            Some(b) => brazo_sim::sweep::run_points_on(b, &self.base, self.axes, &points),
            None => points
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
}

impl Job {
    pub fn new(spec: MapSpec) -> Self {
        let n = spec.n();
        // The batch engine runs on worker threads; the browser's slices run scalar sessions.
        let batch = if cfg!(target_arch = "wasm32") {
            None
        } else {
            brazo_sim::sweep::batch_for(&spec.base).ok().map(Arc::new)
        };
        let threaded = !cfg!(target_arch = "wasm32");
        let engine = match (threaded, batch.is_some()) {
            (true, true) => "batch engine, worker threads",
            (true, false) => "scalar engine, worker threads",
            (false, _) => "scalar engine, time slices",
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
            started: Instant::now(),
            finished_at: None,
            cancelled: false,
            engine,
        };
        job.start_level();
        job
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
                    axes: self.spec.axes,
                    n,
                    order: plan.compute,
                    cells: self.cells.clone(),
                    done: AtomicUsize::new(0),
                    batch: self.batch.clone(),
                };
                self.jobs = Some(Jobs::start(work, "brazo-roa"));
                return;
            }
            self.level += 1;
        }
        self.jobs = None;
    }

    /// Called every frame: moves on to the next level when one is done; in the browser (or
    /// without threads) works within `budget`.
    pub fn poll(&mut self, budget: Duration) {
        if self.cancelled {
            return;
        }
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
        if self.is_finished() && self.finished_at.is_none() {
            self.finished_at = Some(self.started.elapsed());
        }
    }

    /// Stops the computation; the cells known stay.
    pub fn cancel(&mut self) {
        if let Some(jobs) = &self.jobs {
            jobs.cancel();
        }
        self.cancelled = true;
    }

    /// The points run so far.
    pub fn computed(&self) -> usize {
        self.computed_before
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
