//! Scan one parameter in the app: runs of the current scenario with one dotted key set to each
//! of N values, computed in the background (worker threads natively; Web Workers in the
//! browser, or time slices within the frame budget where they cannot start), with progress, and any metric plotted
//! against the parameter — the trade-offs of seed 000's conclusion (φ, `Ts`) measured live.
//! The rows are those of `brazo scan` (`value,joint,` then the metrics).

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Mutex;

use brazo_sim::compare::set_number;
use brazo_sim::metrics::{JointMetrics, MetricsReport, METRIC_COLUMNS, METRIC_DOCS};
use brazo_sim::params::{ParamSpec, Shape};
use brazo_sim::{Scenario, Session};
use egui::Ui;
use web_time::{Duration, Instant};

use crate::jobs::{Jobs, Work};
use crate::mini_plot::{mini_plot_ui, Curve, MiniPlot};
use crate::workers::{Answer, Remote};

/// Most values of one scan.
pub const MAX_VALUES: usize = 64;

pub use crate::jobs::slice_budget;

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

/// A set of runs computed off the frame ([`crate::jobs`]: worker threads natively, Web Workers
/// or time slices in the browser).
pub struct Job {
    pub key: String,
    pub values: Vec<f64>,
    jobs: Jobs<Runs>,
    total_steps: u64,
    pub started: Instant,
}

/// The runs of a job, one task each, and their outcomes.
struct Runs {
    /// Each run's session, built once (a scan's while validating its values), taken by the
    /// worker or the time slice that runs it; or why it could not be built.
    sessions: Vec<Slot>,
    /// Each run's scenario in TOML, for Web Workers (in the browser; `None` natively), and
    /// whether the runs count the time with `V̇ > 0`.
    remote: Vec<Option<String>>,
    lyapunov: bool,
    results: Mutex<Vec<Option<Outcome>>>,
    steps_done: AtomicU64,
}

impl Runs {
    fn store(&self, i: usize, o: Outcome) {
        self.results
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)[i] = Some(o);
    }
}

impl Work for Runs {
    type Partial = (usize, Session);

    fn tasks(&self) -> usize {
        self.sessions.len()
    }

    fn run(&self, i: usize, cancel: &AtomicBool) -> bool {
        match take_session(&self.sessions[i]) {
            Ok(mut session) => match advance(&mut session, None, cancel, &self.steps_done) {
                Some(o) => {
                    self.store(i, o);
                    true
                }
                None => false,
            },
            Err(e) => {
                self.store(i, Outcome::failed(e));
                true
            }
        }
    }

    fn begin(&self, i: usize) -> Option<(usize, Session)> {
        match take_session(&self.sessions[i]) {
            Ok(s) => Some((i, s)),
            Err(e) => {
                self.store(i, Outcome::failed(e));
                None
            }
        }
    }

    fn advance(
        &self,
        (i, session): &mut (usize, Session),
        deadline: Instant,
        cancel: &AtomicBool,
    ) -> bool {
        match advance(session, Some(deadline), cancel, &self.steps_done) {
            Some(o) => {
                self.store(*i, o);
                true
            }
            None => false,
        }
    }

    /// Run `i`'s scenario and whether it counts `V̇ > 0` ([`remote_task`]); a run that could
    /// not be built stays on the page's thread (its failure is stored at once).
    fn remote(&self, i: usize) -> Option<Remote> {
        let built = self.sessions.get(i)?.lock().ok()?.as_ref()?.is_ok();
        if !built {
            return None;
        }
        Some(Remote {
            kind: "scan",
            scenario: self.remote.get(i)?.clone()?,
            args: vec![f64::from(u8::from(self.lyapunov))],
        })
    }

    fn accept(&self, i: usize, answer: &Answer) -> Result<(), String> {
        let (steps, outcome) = decode_outcome(answer)?;
        // The worker ran it: the page's session is not needed.
        drop(take_session(&self.sessions[i]));
        self.steps_done.fetch_add(steps, Ordering::Relaxed);
        self.store(i, outcome);
        Ok(())
    }
}

/// A Web Worker's scan task: the run of the scenario `toml` to its end (counting `V̇ > 0` when
/// `args[0]` is 1), as the page's thread runs it; answered as numbers (steps run, whether it
/// failed, the metrics: [`encode_outcome`]) and the failure's message.
///
/// # Errors
/// A scenario that does not read.
pub fn remote_task(toml: &str, args: &[f64]) -> Result<Answer, String> {
    let sc = Scenario::from_toml_str(toml).map_err(|e| e.to_string())?;
    let lyapunov = args.first().is_some_and(|&a| a != 0.0);
    let (never, steps) = (AtomicBool::new(false), AtomicU64::new(0));
    let outcome = match Session::new(&sc) {
        Ok(s) => {
            let mut s = if lyapunov {
                s.with_lyapunov_metric()
            } else {
                s
            };
            // No deadline and no cancel: it runs to its end.
            advance(&mut s, None, &never, &steps)
                .unwrap_or_else(|| Outcome::failed("stopped".into()))
        }
        Err(e) => Outcome::failed(e.to_string()),
    };
    Ok(encode_outcome(steps.load(Ordering::Relaxed), &outcome))
}

/// `None` as NaN.
fn opt(x: Option<f64>) -> f64 {
    x.unwrap_or(f64::NAN)
}

fn unopt(x: f64) -> Option<f64> {
    (!x.is_nan()).then_some(x)
}

/// Numbers of a joint's metrics.
const JOINT_NUMBERS: usize = 9;

/// An outcome as numbers: steps run, failed (1 or 0), the report's six, the joints' count,
/// then nine a joint; the failure's message as the text.
fn encode_outcome(steps: u64, o: &Outcome) -> Answer {
    let r = &o.report;
    let mut numbers = vec![
        steps as f64,
        f64::from(u8::from(o.error.is_some())),
        r.duration_s,
        r.l2_rad,
        r.l2_window_s,
        r.settle_threshold_rad,
        r.effort_window_s,
        opt(r.vdot_positive_s),
        r.joints.len() as f64,
    ];
    for j in &r.joints {
        numbers.extend([
            j.effort_nm2_s,
            opt(j.reaching_s),
            opt(j.settling_s),
            j.peak_tau_nm,
            j.peak_tau_cmd_nm,
            j.saturated_share,
            opt(j.s_sign_changes_per_s),
            j.tau_variation_nm_per_s,
            j.final_error_rad,
        ]);
    }
    Answer {
        numbers,
        text: o.error.clone().unwrap_or_default(),
    }
}

/// [`encode_outcome`] read back: the steps run and the outcome.
fn decode_outcome(a: &Answer) -> Result<(u64, Outcome), String> {
    let n = &a.numbers;
    let bad = || format!("a scan answer of {} numbers", n.len());
    let [steps, failed, duration_s, l2_rad, l2_window_s, settle, effort_window_s, vdot, joints, rest @ ..] =
        n.as_slice()
    else {
        return Err(bad());
    };
    if rest.len() != *joints as usize * JOINT_NUMBERS {
        return Err(bad());
    }
    let joints = rest
        .chunks_exact(JOINT_NUMBERS)
        .map(|j| JointMetrics {
            effort_nm2_s: j[0],
            reaching_s: unopt(j[1]),
            settling_s: unopt(j[2]),
            peak_tau_nm: j[3],
            peak_tau_cmd_nm: j[4],
            saturated_share: j[5],
            s_sign_changes_per_s: unopt(j[6]),
            tau_variation_nm_per_s: j[7],
            final_error_rad: j[8],
        })
        .collect();
    let report = MetricsReport {
        duration_s: *duration_s,
        joints,
        l2_rad: *l2_rad,
        l2_window_s: *l2_window_s,
        settle_threshold_rad: *settle,
        effort_window_s: *effort_window_s,
        vdot_positive_s: unopt(*vdot),
    };
    let error = (*failed != 0.0).then(|| a.text.clone());
    Ok((*steps as u64, Outcome { report, error }))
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
        let (scenarios, sessions): (Vec<Scenario>, Vec<Session>) = values
            .iter()
            .map(|v| {
                let sc = set_number(base, key, *v).map_err(|e| format!("{key} = {v}: {e}"))?;
                let session = Session::new(&sc)
                    .map(Session::with_lyapunov_metric)
                    .map_err(|e| format!("{key} = {v}: {e}"))?;
                Ok((sc, session))
            })
            .collect::<Result<Vec<_>, String>>()?
            .into_iter()
            .unzip();
        Ok(Self::from_sessions(
            key,
            values,
            (&scenarios, true),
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
        Self::from_sessions("", values, (&scenarios, false), sessions)
    }

    /// A job of sessions built beforehand (those of a scan count the time with `V̇ > 0`,
    /// which costs up to 11× a step; a table's do not).
    /// `scenarios`: the runs' scenarios (sent to Web Workers in the browser) and whether the
    /// sessions count `V̇ > 0`.
    fn from_sessions(
        key: &str,
        values: Vec<f64>,
        (scenarios, lyapunov): (&[Scenario], bool),
        sessions: Vec<Result<Session, String>>,
    ) -> Self {
        let total_steps = sessions
            .iter()
            .map(|s| s.as_ref().map_or(0, Session::steps_left))
            .sum();
        let n = sessions.len();
        let remote = scenarios
            .iter()
            .map(|sc| {
                if cfg!(target_arch = "wasm32") {
                    sc.to_toml_string_for_running().ok()
                } else {
                    None
                }
            })
            .collect();
        let runs = Runs {
            sessions: sessions.into_iter().map(|s| Mutex::new(Some(s))).collect(),
            remote,
            lyapunov,
            results: Mutex::new(vec![None; n]),
            steps_done: AtomicU64::new(0),
        };
        let jobs = Jobs::start(runs, "brazo-scan");
        Self {
            key: key.to_string(),
            values,
            started: jobs.started,
            jobs,
            total_steps,
        }
    }

    /// Called every frame: in the browser, works within `budget`; natively the workers do.
    pub fn poll(&mut self, budget: Duration) {
        if !self.finished() {
            self.jobs.poll(budget);
        }
    }

    /// Where the runs are computed.
    pub fn runs_on(&self) -> crate::jobs::RunsOn {
        self.jobs.runs_on()
    }

    /// Share of the steps done (0–1).
    pub fn progress(&self) -> f64 {
        if self.total_steps == 0 {
            return 1.0;
        }
        (self.jobs.work.steps_done.load(Ordering::Relaxed) as f64 / self.total_steps as f64)
            .min(1.0)
    }

    /// The outcomes so far (`None`: not done yet).
    pub fn results(&self) -> Vec<Option<Outcome>> {
        self.jobs
            .work
            .results
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .clone()
    }

    /// Whether every run has ended.
    pub fn finished(&self) -> bool {
        self.jobs
            .work
            .results
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .iter()
            .all(Option::is_some)
    }

    /// Stops the work (the workers end at their next check).
    pub fn cancel(&self) {
        self.jobs.cancel();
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
    for name in scenario.controller.param.keys() {
        let key = format!("{}{name}", brazo_sim::compare::USER_PARAM);
        if let Some(s) = brazo_sim::compare::declaration(scenario, &key) {
            out.push((key, s));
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

/// The scan's settings: the key (every scannable key of `base`), its span and spacing.
fn settings_ui(ui: &mut Ui, scan: &mut ScanUi, base: &Scenario) {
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
}

fn scan_ui(ui: &mut Ui, scan: &mut ScanUi, base: &Scenario) {
    settings_ui(ui, scan, base);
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A scan's runs sent to a Web Worker — each message through `worker_task`, each answer
    /// through `accept` — give the outcomes the worker threads compute, bit for bit, with the
    /// steps counted: a scan of the sliding law's gain (counting `V̇ > 0`), a run that fails
    /// (a diverging one, its message kept) and a table's runs. A short answer is refused.
    #[test]
    fn runs_sent_to_a_web_worker_give_the_outcomes_of_the_threads() {
        let text = brazo_sim::presets::preset("seed000_table2_sliding_k3").expect("preset");
        let mut base = Scenario::from_toml_str(text).expect("parses");
        base.duration_s = 0.3;
        // One that does not build (its control period is not a multiple of its step) and one
        // that diverges.
        let mut unbuilt = base.clone();
        unbuilt.integrator.step_s = 1e-2;
        let mut wild = base.clone();
        wild.controller.set("k", vec![1e9, 1e9]);
        // The threads' outcomes.
        let threads = [
            Job::new(&base, "controller.k", vec![1.0, 5.0]).expect("a scan"),
            Job::runs(vec![base.clone(), unbuilt.clone(), wild.clone()]),
        ];
        for job in &threads {
            let deadline = Instant::now() + Duration::from_secs(120);
            while !job.finished() {
                assert!(Instant::now() < deadline, "the runs did not end");
                std::thread::sleep(Duration::from_millis(5));
            }
        }
        // The same runs through messages.
        let scenarios = [
            vec![
                set_number(&base, "controller.k", 1.0).expect("sets"),
                set_number(&base, "controller.k", 5.0).expect("sets"),
            ],
            vec![base.clone(), unbuilt.clone(), wild.clone()],
        ];
        for ((job, scs), lyapunov) in threads.iter().zip(&scenarios).zip([true, false]) {
            let runs = Runs {
                sessions: scs
                    .iter()
                    .map(|sc| Mutex::new(Some(Session::new(sc).map_err(|e| e.to_string()))))
                    .collect(),
                remote: scs.iter().map(|sc| sc.to_toml_string().ok()).collect(),
                lyapunov,
                results: Mutex::new(vec![None; scs.len()]),
                steps_done: AtomicU64::new(0),
            };
            for i in 0..scs.len() {
                match runs.remote(i) {
                    Some(m) => {
                        let answer =
                            crate::tasks::worker_task(m.kind, &m.scenario, &m.args).expect("runs");
                        runs.accept(i, &answer).expect("an answer");
                    }
                    // A run that could not be built is not sent.
                    None => assert!(runs.run(i, &AtomicBool::new(false))),
                }
            }
            let got = runs
                .results
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .clone();
            let want = job.results();
            for (w, g) in want.iter().zip(&got) {
                let (w, g) = (w.as_ref().expect("ran"), g.as_ref().expect("ran"));
                assert_eq!(w.report, g.report);
                assert_eq!(w.error, g.error);
            }
            assert_eq!(
                runs.steps_done.load(Ordering::Relaxed),
                job.jobs.work.steps_done.load(Ordering::Relaxed)
            );
        }
        for k in [1, 2] {
            let failed = threads[1].results()[k].clone().expect("ran");
            assert!(failed.error.is_some(), "run {k} fails: {failed:?}");
        }
        let short = Answer {
            numbers: vec![0.0; 5],
            text: String::new(),
        };
        assert!(decode_outcome(&short).is_err());
    }
}
