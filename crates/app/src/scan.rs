//! Scan one parameter in the app: runs of the current scenario with one dotted key set to each
//! of N values, computed in the background (worker threads natively; time slices within the
//! frame budget in the browser, which has no threads), with progress, and any metric plotted
//! against the parameter — the trade-offs of seed 000's conclusion (φ, `Ts`) measured live.
//! The rows are those of `brazo scan` (`value,joint,` then the metrics).

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use brazo_sim::compare::set_number;
use brazo_sim::metrics::{MetricsReport, METRIC_COLUMNS, METRIC_DOCS};
use brazo_sim::params::{ParamSpec, Shape};
use brazo_sim::{Scenario, Session};
use egui::Ui;
use web_time::{Duration, Instant};

use crate::mini_plot::{mini_plot_ui, Curve, MiniPlot};

/// Most values of one scan.
pub const MAX_VALUES: usize = 64;

/// Starts worker threads — one per core but the UI's, at most `tasks` — that take task
/// indices `0..tasks` in order and run `work` on each, until the tasks are done, `cancel` is
/// set, or `work` returns `false` (cancelled mid-task). The background frame of the scan and
/// the region-of-attraction map. `false`: no thread could be started (the caller's frame
/// time slices do the work instead).
#[cfg(not(target_arch = "wasm32"))]
pub fn spawn_workers(
    name: &str,
    tasks: usize,
    cancel: &Arc<AtomicBool>,
    work: impl Fn(usize) -> bool + Send + Sync + 'static,
) -> bool {
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get().saturating_sub(1))
        .clamp(1, tasks.max(1));
    let next = Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let work = Arc::new(work);
    for _ in 0..workers {
        let (next, cancel, work) = (next.clone(), cancel.clone(), work.clone());
        let spawned = std::thread::Builder::new()
            .name(name.into())
            .spawn(move || loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= tasks || cancel.load(Ordering::Relaxed) || !work(i) {
                    break;
                }
            });
        if spawned.is_err() {
            return false;
        }
    }
    true
}

/// The wasm time slice of a frame that came `frame_dt_s` after the previous one: 30 % of it,
/// 2–100 ms.
pub fn slice_budget(frame_dt_s: f64) -> Duration {
    let s = if frame_dt_s.is_finite() {
        0.3 * frame_dt_s
    } else {
        0.0
    };
    Duration::from_secs_f64(s.clamp(0.002, 0.1))
}

/// What a finished run gave: its metrics (up to a failure) and the failure.
#[derive(Clone, Debug)]
pub struct Outcome {
    pub report: MetricsReport,
    pub error: Option<String>,
}

impl Outcome {
    /// A run that could not start.
    fn failed(error: String) -> Self {
        Self {
            report: MetricsReport {
                duration_s: 0.0,
                joints: Vec::new(),
                l2_rad: 0.0,
                l2_window_s: 0.0,
                settle_threshold_rad: 0.0,
                effort_window_s: 0.0,
                vdot_positive_s: None,
            },
            error: Some(error),
        }
    }
}

/// Steps between checks of the cancel flag and the deadline.
const CHUNK_STEPS: u64 = 1024;

/// A set of runs computed off the frame: by worker threads natively, by time slices on wasm.
pub struct Job {
    pub key: String,
    pub values: Vec<f64>,
    /// Each run's session, built once (a scan's while validating its values), taken by the
    /// worker or the time slice that runs it; or why it could not be built.
    sessions: Arc<Vec<Slot>>,
    results: Arc<Mutex<Vec<Option<Outcome>>>>,
    cancel: Arc<AtomicBool>,
    steps_done: Arc<AtomicU64>,
    total_steps: u64,
    /// Time-sliced state (wasm): the next run to start and the one in progress.
    next: usize,
    current: Option<(usize, Session)>,
    threaded: bool,
    pub started: Instant,
}

/// Runs `session` for at most `budget_steps` steps or until `deadline`; `Some` when the run
/// ended (its outcome).
fn advance(
    session: &mut Session,
    deadline: Option<Instant>,
    cancel: &AtomicBool,
    steps_done: &AtomicU64,
) -> Option<Outcome> {
    loop {
        let before = session.steps();
        let result = session.step_many(CHUNK_STEPS.min(session.steps_left()));
        let k = session.steps() - before;
        if let Err(e) = result {
            steps_done.fetch_add(k, Ordering::Relaxed);
            return Some(Outcome {
                report: session.metrics(),
                error: Some(e.to_string().lines().next().unwrap_or("failed").to_string()),
            });
        }
        steps_done.fetch_add(k, Ordering::Relaxed);
        if session.finished() {
            let error = session.finish().err().map(|e| e.to_string());
            return Some(Outcome {
                report: session.metrics(),
                error,
            });
        }
        if cancel.load(Ordering::Relaxed) || deadline.is_some_and(|d| Instant::now() >= d) {
            return None;
        }
    }
}

/// A run of a job: its built session until a worker takes it, or why it could not be built.
type Slot = Mutex<Option<Result<Session, String>>>;

/// The session of a job's slot (each is run once: a second take is a failed outcome).
fn take_session(slot: &Slot) -> Result<Session, String> {
    slot.lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
        .take()
        .unwrap_or_else(|| Err("already run".into()))
}

impl Job {
    /// The runs of `base` with `key` set to each of `values`; every value is validated first.
    ///
    /// # Errors
    /// The first value the scenario refuses, with the reason.
    pub fn new(base: &Scenario, key: &str, values: Vec<f64>) -> Result<Self, String> {
        if values.is_empty() || values.len() > MAX_VALUES {
            return Err(format!("a scan takes 1 to {MAX_VALUES} values"));
        }
        let sessions = values
            .iter()
            .map(|v| {
                let sc = set_number(base, key, *v).map_err(|e| format!("{key} = {v}: {e}"))?;
                Session::new(&sc)
                    .map(Session::with_lyapunov_metric)
                    .map_err(|e| format!("{key} = {v}: {e}"))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self::from_sessions(
            key,
            values,
            sessions.into_iter().map(Ok).collect(),
        ))
    }

    /// Runs of any scenarios (the Seeds panel's table cells), each to its end; `values` are
    /// the indices. Scenarios that do not build end as failed outcomes.
    pub fn runs(scenarios: Vec<Scenario>) -> Self {
        let values = (0..scenarios.len()).map(|i| i as f64).collect();
        let sessions = scenarios
            .iter()
            .map(|sc| Session::new(sc).map_err(|e| e.to_string()))
            .collect();
        Self::from_sessions("", values, sessions)
    }

    /// A job of sessions built beforehand (those of a scan count the time with `V̇ > 0`,
    /// which costs up to 11× a step; a table's do not).
    fn from_sessions(key: &str, values: Vec<f64>, sessions: Vec<Result<Session, String>>) -> Self {
        let total_steps = sessions
            .iter()
            .map(|s| s.as_ref().map_or(0, Session::steps_left))
            .sum();
        let n = sessions.len();
        let mut job = Self {
            key: key.to_string(),
            values,
            sessions: Arc::new(sessions.into_iter().map(|s| Mutex::new(Some(s))).collect()),
            results: Arc::new(Mutex::new(vec![None; n])),
            cancel: Arc::new(AtomicBool::new(false)),
            steps_done: Arc::new(AtomicU64::new(0)),
            total_steps,
            next: 0,
            current: None,
            threaded: false,
            started: Instant::now(),
        };
        job.spawn_workers();
        job
    }

    /// Native: one worker per core but one (the UI keeps it), each taking the next run.
    #[cfg(not(target_arch = "wasm32"))]
    fn spawn_workers(&mut self) {
        let (sessions, results, cancel, steps) = (
            self.sessions.clone(),
            self.results.clone(),
            self.cancel.clone(),
            self.steps_done.clone(),
        );
        let store = move |i: usize, o: Outcome| {
            results
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)[i] = Some(o);
        };
        self.threaded = spawn_workers("brazo-scan", self.sessions.len(), &self.cancel, move |i| {
            match take_session(&sessions[i]) {
                Ok(mut session) => match advance(&mut session, None, &cancel, &steps) {
                    Some(o) => {
                        store(i, o);
                        true
                    }
                    None => false,
                },
                Err(e) => {
                    store(i, Outcome::failed(e));
                    true
                }
            }
        });
    }

    #[cfg(target_arch = "wasm32")]
    fn spawn_workers(&mut self) {}

    /// Called every frame: on wasm, works within `budget`; natively the workers do.
    pub fn poll(&mut self, budget: Duration) {
        if self.threaded || self.finished() || self.cancel.load(Ordering::Relaxed) {
            return;
        }
        let deadline = Instant::now() + budget;
        while Instant::now() < deadline {
            if self.current.is_none() {
                let Some(slot) = self.sessions.get(self.next) else {
                    return;
                };
                let i = self.next;
                self.next += 1;
                match take_session(slot) {
                    Ok(s) => self.current = Some((i, s)),
                    Err(e) => {
                        self.results
                            .lock()
                            .unwrap_or_else(std::sync::PoisonError::into_inner)[i] =
                            Some(Outcome::failed(e));
                        continue;
                    }
                }
            }
            let Some((i, session)) = self.current.as_mut() else {
                return;
            };
            if let Some(o) = advance(session, Some(deadline), &self.cancel, &self.steps_done) {
                let i = *i;
                self.results
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner)[i] = Some(o);
                self.current = None;
            }
        }
    }

    /// Share of the steps done (0–1).
    pub fn progress(&self) -> f64 {
        if self.total_steps == 0 {
            return 1.0;
        }
        (self.steps_done.load(Ordering::Relaxed) as f64 / self.total_steps as f64).min(1.0)
    }

    /// The outcomes so far (`None`: not done yet).
    pub fn results(&self) -> Vec<Option<Outcome>> {
        self.results
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .clone()
    }

    /// Whether every run has ended.
    pub fn finished(&self) -> bool {
        self.results
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .iter()
            .all(Option::is_some)
    }

    /// Stops the work (the workers end at their next check).
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// The rows of `brazo scan`: `value,joint,` then [`METRIC_COLUMNS`], then `status`.
    pub fn csv(&self) -> String {
        let mut out = format!("value,joint,{},status\n", METRIC_COLUMNS.join(","));
        for (v, r) in self.values.iter().zip(self.results()) {
            let Some(o) = r else { continue };
            for j in 0..o.report.joints.len() {
                let cells: Vec<String> = o
                    .report
                    .values(j)
                    .iter()
                    .map(|x| brazo_sim::compare::cell(*x))
                    .collect();
                let status = o.error.as_deref().unwrap_or("ok").replace(',', ";");
                out.push_str(&format!("{v},{},{},{status}\n", j + 1, cells.join(",")));
            }
        }
        out
    }
}

impl Drop for Job {
    fn drop(&mut self) {
        self.cancel();
    }
}

/// The numeric keys a scan can vary in `scenario` (dotted, canonical unit).
pub fn scannable_keys(scenario: &Scenario) -> Vec<(String, ParamSpec)> {
    let mut out = Vec::new();
    let numeric =
        |s: &ParamSpec| matches!(s.shape, Shape::Scalar | Shape::PerJoint | Shape::Matrix);
    let sections: [(&str, &[ParamSpec]); 6] = [
        ("controller", scenario.controller.kind.params()),
        ("reference", scenario.reference.kind.params()),
        ("initial", brazo_sim::scenario::INITIAL_PARAMS),
        ("plant", brazo_sim::perturb::PLANT_PARAMS),
        ("disturbance", brazo_sim::perturb::DISTURBANCE_PARAMS),
        ("sensor_noise", brazo_sim::perturb::SENSOR_NOISE_PARAMS),
    ];
    for (section, specs) in sections {
        for s in specs.iter().filter(|s| numeric(s)) {
            out.push((format!("{section}.{}", s.key), *s));
        }
    }
    for (section, s) in brazo_sim::scenario::RUN_PARAMS {
        if numeric(s) && !section.is_empty() && s.key != "torque_limit_nm" {
            out.push((format!("{section}.{}", s.key), *s));
        }
    }
    out
}

/// The scan window's settings and its job.
pub struct ScanUi {
    pub open: bool,
    pub key: String,
    pub lo: f64,
    pub hi: f64,
    pub n: usize,
    pub log_spacing: bool,
    /// Index into [`METRIC_COLUMNS`].
    pub metric: usize,
    pub log_y: bool,
    pub job: Option<Job>,
    pub error: Option<String>,
}

impl Default for ScanUi {
    fn default() -> Self {
        Self {
            open: false,
            key: String::new(),
            lo: 0.0,
            hi: 1.0,
            n: 8,
            log_spacing: false,
            metric: METRIC_COLUMNS
                .iter()
                .position(|c| *c == "tau_variation_nm_per_s")
                .unwrap_or(0),
            log_y: false,
            job: None,
            error: None,
        }
    }
}

/// `n` values from `lo` to `hi`, evenly or logarithmically spaced.
pub fn scan_values(lo: f64, hi: f64, n: usize, log: bool) -> Vec<f64> {
    if log && lo > 0.0 && hi > 0.0 {
        brazo_sim::compare::linspace(lo.ln(), hi.ln(), n)
            .into_iter()
            .map(f64::exp)
            .collect()
    } else {
        brazo_sim::compare::linspace(lo, hi, n)
    }
}

impl ScanUi {
    /// Picks `key` with a starting span around its current value.
    pub fn choose(&mut self, scenario: &Scenario, key: &str, spec: &ParamSpec) {
        self.key = key.to_string();
        let current = brazo_sim::compare::current_number(scenario, key).unwrap_or(0.0);
        let (lo, hi) = match spec.slider {
            _ if current > 0.0 => (current * 0.25, current * 4.0),
            Some((a, b, _)) => (a, b),
            None => (spec.range.min.max(-1.0), spec.range.max.min(1.0)),
        };
        self.lo = lo;
        self.hi = hi;
        self.log_spacing = spec.log_scale || (lo > 0.0 && hi / lo >= 10.0);
    }

    /// Starts a scan of the current settings on `base`.
    pub fn start(&mut self, base: &Scenario) {
        let values = scan_values(self.lo, self.hi, self.n, self.log_spacing);
        match Job::new(base, &self.key, values) {
            Ok(job) => {
                self.job = Some(job);
                self.error = None;
            }
            Err(e) => self.error = Some(e),
        }
    }
}

/// The scan window.
pub fn scan_window(ctx: &egui::Context, scan: &mut ScanUi, base: &Scenario) {
    let mut open = scan.open;
    egui::Window::new("Scan a parameter")
        .open(&mut open)
        .default_size([520.0, 420.0])
        .show(ctx, |ui| scan_ui(ui, scan, base));
    scan.open = open;
}

fn scan_ui(ui: &mut Ui, scan: &mut ScanUi, base: &Scenario) {
    let keys = scannable_keys(base);
    if scan.key.is_empty() || !keys.iter().any(|(k, _)| *k == scan.key) {
        if let Some((k, s)) = keys.first() {
            let (k, s) = (k.clone(), *s);
            scan.choose(base, &k, &s);
        }
    }
    let mut chosen = None;
    egui::ComboBox::from_label("parameter")
        .selected_text(&scan.key)
        .height(400.0)
        .show_ui(ui, |ui| {
            for (k, s) in &keys {
                if ui
                    .selectable_label(*k == scan.key, k)
                    .on_hover_text(s.doc)
                    .clicked()
                {
                    chosen = Some((k.clone(), *s));
                }
            }
        });
    if let Some((k, s)) = chosen {
        scan.choose(base, &k, &s);
    }
    let unit = keys
        .iter()
        .find(|(k, _)| *k == scan.key)
        .map_or("", |(_, s)| s.unit);
    ui.horizontal(|ui| {
        ui.add(
            egui::DragValue::new(&mut scan.lo)
                .speed(0.01)
                .prefix("from ")
                .suffix(format!(" {unit}")),
        );
        ui.add(
            egui::DragValue::new(&mut scan.hi)
                .speed(0.01)
                .prefix("to ")
                .suffix(format!(" {unit}")),
        );
        ui.add(
            egui::DragValue::new(&mut scan.n)
                .range(1..=MAX_VALUES)
                .prefix("N = "),
        );
        ui.checkbox(&mut scan.log_spacing, "log spacing");
    });
    ui.horizontal(|ui| {
        let running = scan.job.as_ref().is_some_and(|j| !j.finished());
        if running {
            if ui.button("Cancel").clicked() {
                scan.job = None;
            }
        } else if ui.button("Run scan").clicked() {
            scan.start(base);
        }
        if let Some(job) = &scan.job {
            let p = job.progress();
            ui.add(
                egui::ProgressBar::new(p as f32)
                    .desired_width(160.0)
                    .show_percentage(),
            );
            if job.finished() {
                ui.weak(format!(
                    "{} runs in {:.1} s",
                    job.values.len(),
                    job.started.elapsed().as_secs_f64()
                ));
                if ui
                    .button("Copy CSV")
                    .on_hover_text("the rows of brazo scan")
                    .clicked()
                {
                    ui.ctx().copy_text(job.csv());
                }
            }
        }
    });
    if let Some(e) = &scan.error {
        ui.colored_label(ui.visuals().warn_fg_color, e);
    }
    ui.horizontal(|ui| {
        egui::ComboBox::from_label("metric")
            .selected_text(METRIC_COLUMNS[scan.metric.min(METRIC_COLUMNS.len() - 1)])
            .show_ui(ui, |ui| {
                for (i, c) in METRIC_COLUMNS.iter().enumerate() {
                    ui.selectable_value(&mut scan.metric, i, *c)
                        .on_hover_text(METRIC_DOCS[i]);
                }
            });
        ui.checkbox(&mut scan.log_y, "log y");
    });
    let Some(job) = &scan.job else {
        ui.weak("Choose a parameter and a span, then Run scan.");
        return;
    };
    let results = job.results();
    let n = base.dof();
    let metric = scan.metric.min(METRIC_COLUMNS.len() - 1);
    let curves: Vec<Curve> = (0..n)
        .map(|j| Curve {
            points: job
                .values
                .iter()
                .zip(&results)
                .filter_map(|(v, r)| Some([*v, r.as_ref()?.report.values(j)[metric]?]))
                .collect(),
            color: crate::panels::joint_color(j),
            label: format!("joint {}", j + 1),
            dots: true,
        })
        .collect();
    let failed = results
        .iter()
        .flatten()
        .filter(|o| o.error.is_some())
        .count();
    if failed > 0 {
        ui.colored_label(
            ui.visuals().warn_fg_color,
            format!("{failed} run(s) stopped early (their metrics cover what ran)"),
        );
    }
    let rect = ui.available_rect_before_wrap();
    let rect =
        egui::Rect::from_min_size(rect.min, egui::vec2(rect.width(), rect.height().max(200.0)));
    ui.allocate_rect(rect, egui::Sense::hover());
    mini_plot_ui(
        ui,
        rect,
        &MiniPlot {
            title: METRIC_COLUMNS[metric],
            x_label: &job.key,
            y_label: "",
            log_x: scan.log_spacing && job.values.iter().all(|v| *v > 0.0),
            log_y: scan.log_y,
            curves,
        },
    );
}
