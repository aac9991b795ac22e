//! Steps the simulation within a wall-clock budget and records what the panels draw.
//!
//! The runner owns the one scenario of the app — the session's — and changes it only through
//! typed [`Edit`]s: a retune or new torque limits act live, anything else starts the run again
//! from `t = 0`. A rejected edit leaves the running scenario as it was and says why.

use brazo_sim::control::ControllerConfig;
use brazo_sim::scenario::{RobotModel, TorqueLimit};
use brazo_sim::trace::TraceStore;
use brazo_sim::{Sample, Scenario, Session};
use web_time::{Duration, Instant};

use crate::series::{SeriesKey, SeriesStore, SharedSeries};

/// Check the clock every this many steps.
const CLOCK_CHECK_STEPS: u64 = 256;

/// Speed range (simulated seconds per wall second).
pub const SPEED_RANGE: (f64, f64) = (0.1, 1000.0);

/// Share of the wall time between frames that the simulation may take, and its bounds: the
/// simulation gets half of a slow frame (a CPU rasteriser) as well as of a fast one, so the
/// real-time factor does not collapse when drawing is slow, and the UI keeps the other half.
pub const SIM_SHARE: f64 = 0.5;
/// Smallest simulation budget per frame.
pub const MIN_BUDGET: Duration = Duration::from_millis(4);
/// Largest simulation budget per frame (keeps the UI responsive whatever the frame rate).
pub const MAX_BUDGET: Duration = Duration::from_millis(50);

/// Steps/s and real-time factor, averaged over about half a second of wall time.
#[derive(Clone, Copy, Debug, Default)]
pub struct RateStats {
    window_wall_s: f64,
    window_steps: u64,
    window_sim_s: f64,
    /// Steps per wall second.
    pub steps_per_s: f64,
    /// Simulated seconds per wall second.
    pub real_time_factor: f64,
}

impl RateStats {
    fn add(&mut self, wall_s: f64, steps: u64, sim_s: f64) {
        self.window_wall_s += wall_s;
        self.window_steps += steps;
        self.window_sim_s += sim_s;
        if self.window_wall_s >= 0.5 {
            self.steps_per_s = self.window_steps as f64 / self.window_wall_s;
            self.real_time_factor = self.window_sim_s / self.window_wall_s;
            *self = Self {
                steps_per_s: self.steps_per_s,
                real_time_factor: self.real_time_factor,
                ..Self::default()
            };
        }
    }
}

/// What happens when the run reaches `duration_s`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AtEnd {
    /// Pause with the final state shown.
    #[default]
    Pause,
    /// Keep simulating past the duration.
    Continue,
    /// Start again from `t = 0`.
    Loop,
}

/// A typed change of the scenario.
#[derive(Clone, Debug, PartialEq)]
pub enum Edit {
    /// New controller parameters (or law): live, at the next control sample.
    Retune(ControllerConfig),
    /// New saturation: live, at once.
    TorqueLimit(TorqueLimit),
    /// A new scenario, run from `t = 0`; `note` tells the user what the edit dropped or
    /// adjusted to keep the scenario valid.
    Replace {
        scenario: Box<Scenario>,
        note: Option<String>,
    },
}

/// The planar projection of a 3-D point used by the arm view: planar arms as they are
/// (x, y up); the 3-D `buap3` and arms read from URDF as a side view (radial distance, z up).
pub fn project(model: RobotModel, p: [f64; 3]) -> [f64; 2] {
    match model {
        RobotModel::Buap3 | RobotModel::Urdf => [p[0].hypot(p[1]), p[2]],
        RobotModel::Planar2 | RobotModel::Cicese2 => [p[0], p[1]],
    }
}

/// Most rows [`TraceRecord`] keeps; past it, every other row is dropped and the stride doubles
/// (a run of any length costs at most this much memory: 29 MB for three joints).
pub const MAX_TRACE_ROWS: usize = 200_000;

/// Every recorded row at full precision, as `brazo run --csv --every stride` writes them (the
/// panels' series are decimated `f32`; exports read this): a [`TraceStore`] (brazo-sim's bounded
/// table) of the rows offered at every multiple of the recording stride.
#[derive(Clone, Debug)]
pub struct TraceRecord {
    /// Joints.
    pub dof: usize,
    /// Steps between offered rows (the runner's recording stride).
    base_stride: u64,
    /// Row-major values under [`brazo_sim::csv_header`]; `NaN` stands for an empty `V`/`Vdot`.
    store: TraceStore,
    /// The step of the last row offered (a paused run's final row is the first of its
    /// continuation: it is offered once).
    last_step: Option<u64>,
    /// The row being written (no allocation a row).
    row: Vec<f64>,
}

impl TraceRecord {
    fn new(dof: usize, base_stride: u64) -> Self {
        Self {
            dof,
            base_stride: base_stride.max(1),
            store: TraceStore::new(1 + 5 * dof + 2, MAX_TRACE_ROWS),
            last_step: None,
            row: Vec::new(),
        }
    }

    /// Steps between the rows kept: the recording stride times a power of two (doubled each
    /// time the table was full).
    pub fn stride(&self) -> u64 {
        self.base_stride * self.store.stride()
    }

    /// Rows recorded.
    pub fn len(&self) -> usize {
        self.store.len()
    }

    /// Whether no row is recorded.
    pub fn is_empty(&self) -> bool {
        self.store.is_empty()
    }

    /// Offers the row of step `step`: kept when it falls on the table's stride; a step off
    /// the recording stride, or offered before, is ignored.
    fn offer(&mut self, step: u64, s: &Sample) {
        if self.last_step == Some(step) || !step.is_multiple_of(self.base_stride) {
            return;
        }
        self.last_step = Some(step);
        self.row.clear();
        self.row.push(s.t_s);
        for v in [&s.q, &s.dq, &s.q_ref, &s.tau_cmd, &s.tau] {
            self.row.extend(v.iter().copied());
        }
        self.row.push(s.v.unwrap_or(f64::NAN));
        self.row.push(s.vdot.unwrap_or(f64::NAN));
        // The width is the store's own: every field above has one entry a joint.
        let kept = self.store.push(&self.row);
        debug_assert!(kept, "a trace row of the wrong width");
    }

    /// The CSV text: `brazo run`'s header, then one line per row with the same numbers
    /// (shortest round-trip decimals).
    pub fn to_csv(&self) -> String {
        let mut out = brazo_sim::csv_header(self.dof).join(",");
        out.push('\n');
        for row in (0..self.store.len()).filter_map(|i| self.store.row(i)) {
            for (i, v) in row.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                if !v.is_nan() {
                    out.push_str(&v.to_string());
                }
            }
            out.push('\n');
        }
        out
    }
}

/// A session plus its recording and the run controls' state.
pub struct Runner {
    /// The simulation; its scenario is the app's only copy.
    pub session: Session,
    pub running: bool,
    /// Simulated seconds per wall second.
    pub speed: f64,
    /// What happens at `duration_s`.
    pub at_end: AtEnd,
    /// The error that stopped the run (a `SimError`'s full explanation), if any.
    pub error: Option<String>,
    /// A rejected edit (configuration error); the run goes on with the previous values.
    pub config_error: Option<String>,
    /// What the last edit dropped or adjusted to stay valid.
    pub notice: Option<String>,
    /// Warnings of the current controller and scenario.
    pub warnings: Vec<String>,
    pub series: SharedSeries,
    /// The recorded rows at full precision (exports).
    pub trace: TraceRecord,
    pub stats: RateStats,
    /// Record one sample every this many steps (1 ms of simulated time, or the control period).
    base_stride: u64,
    carry_steps: f64,
    last_frame: Option<Instant>,
}

impl Runner {
    /// A runner for `scenario`, running from t = 0 with the initial state recorded.
    pub fn new(scenario: Scenario) -> Result<Self, brazo_sim::ConfigError> {
        Ok(Self::from_session(build(&scenario)?))
    }

    /// A runner for a built session.
    pub fn from_session(session: Session) -> Self {
        let mut runner = Self {
            warnings: session.warnings().to_vec(),
            session,
            running: true,
            speed: 1.0,
            at_end: AtEnd::Pause,
            error: None,
            config_error: None,
            notice: None,
            series: SharedSeries::default(),
            trace: TraceRecord::new(0, 1),
            stats: RateStats::default(),
            base_stride: 1,
            carry_steps: 0.0,
            last_frame: None,
        };
        runner.after_new_session();
        runner
    }

    /// The scenario being run (with every live edit applied).
    pub fn scenario(&self) -> &Scenario {
        self.session.scenario()
    }

    fn after_new_session(&mut self) {
        let sc = self.session.scenario();
        let period = sc.control_period_steps();
        let h = self.session.step_s();
        self.base_stride = if period > 0 {
            period
        } else {
            ((1e-3 / h).round() as u64).max(1)
        };
        self.carry_steps = 0.0;
        self.error = None;
        self.trace = TraceRecord::new(self.session.dof(), self.base_stride);
        self.series.lock().clear();
        match self.session.sample() {
            Ok(s) => {
                let series = self.series.clone();
                record(&mut series.lock(), &self.session, &s);
            }
            Err(e) => self.stop_with(&e),
        }
    }

    fn stop_with(&mut self, e: &brazo_sim::SimError) {
        self.error = Some(e.to_string());
        self.running = false;
    }

    /// Starts again from `t = 0` with the current scenario (live edits included).
    pub fn reset(&mut self) {
        let scenario = self.scenario().clone();
        match build(&scenario) {
            Ok(session) => self.install(session),
            Err(e) => self.config_error = Some(e.to_string()),
        }
    }

    fn install(&mut self, session: Session) {
        self.warnings = session.warnings().to_vec();
        self.session = session;
        self.config_error = None;
        self.after_new_session();
    }

    /// Applies a typed edit. Returns whether it was accepted; a rejected edit keeps the
    /// running scenario and sets [`Self::config_error`].
    pub fn apply(&mut self, edit: Edit) -> bool {
        let result = match edit {
            Edit::Retune(config) => self.session.set_controller(&config).map(|w| {
                self.warnings = w;
                self.notice = None;
            }),
            Edit::TorqueLimit(limit) => self.session.set_torque_limit(limit),
            Edit::Replace { scenario, note } => build(&scenario).map(|session| {
                self.install(session);
                self.notice = note;
            }),
        };
        match result {
            Ok(()) => {
                self.config_error = None;
                true
            }
            Err(e) => {
                self.config_error = Some(e.to_string());
                false
            }
        }
    }

    /// Replaces the scenario and resets; a rejected scenario keeps the current run.
    pub fn apply_scenario(&mut self, scenario: Scenario) -> bool {
        self.apply(Edit::Replace {
            scenario: Box::new(scenario),
            note: None,
        })
    }

    /// Live retune: the new law takes effect at the next control sample, without a reset.
    pub fn retune(&mut self, config: &ControllerConfig) -> bool {
        self.apply(Edit::Retune(config.clone()))
    }

    /// Times (s) at which a retune took effect, one mark per gesture: a slider drag retunes
    /// every frame, so a retune within `max(0.25 s, 0.5 % of the run)` of the previous
    /// one belongs to the same gesture and is marked at the gesture's start.
    pub fn retune_times_s(&self) -> Vec<f64> {
        let h = self.session.step_s();
        let gap = (0.005 * self.session.time_s()).max(0.25);
        let mut marks: Vec<f64> = Vec::new();
        let mut previous: Option<f64> = None;
        for t in self.session.retune_steps().iter().map(|k| *k as f64 * h) {
            if previous.is_none_or(|p| t - p > gap) {
                marks.push(t);
            }
            previous = Some(t);
        }
        marks
    }

    /// Whether the run has reached its duration.
    pub fn at_duration(&self) -> bool {
        self.session.finished()
    }

    /// The simulation budget of a frame that came `frame_dt_s` after the previous one.
    pub fn budget_for(frame_dt_s: f64) -> Duration {
        let share = Duration::from_secs_f64((SIM_SHARE * frame_dt_s).clamp(0.0, 1.0));
        share.clamp(MIN_BUDGET, MAX_BUDGET)
    }

    /// Called once a frame: advances the simulation by `speed × wall dt`, within a budget of
    /// [`SIM_SHARE`] of the frame interval (the remainder is dropped, so a slow machine runs
    /// slower, never lags).
    pub fn frame(&mut self) {
        self.frame_in(1.0);
    }

    /// [`Self::frame`] with `share` (0–1] of the budget (compare mode splits it between runs).
    pub fn frame_in(&mut self, share: f64) {
        let now = Instant::now();
        let dt = self
            .last_frame
            .map_or(0.0, |last| now.duration_since(last).as_secs_f64())
            .min(0.25);
        self.last_frame = Some(now);
        if !self.running || self.error.is_some() {
            self.stats.add(dt, 0, 0.0);
            return;
        }
        let h = self.session.step_s();
        let speed = if self.speed.is_finite() {
            self.speed.clamp(SPEED_RANGE.0, SPEED_RANGE.1)
        } else {
            1.0
        };
        let want = speed * dt / h + self.carry_steps;
        let n = want.floor().max(0.0);
        self.carry_steps = want - n;
        let share = if share.is_finite() {
            share.clamp(0.01, 1.0)
        } else {
            1.0
        };
        let budget = Self::budget_for(dt).mul_f64(share);
        let done = self.run_steps(n as u64, Some(now + budget));
        if done < n as u64 {
            self.carry_steps = 0.0;
        }
        self.stats.add(dt, done, done as f64 * h);
    }

    /// Wall time since the last frame (s), at most 0.25.
    pub fn last_frame_interval_s(&self) -> f64 {
        self.last_frame
            .map_or(0.0, |l| l.elapsed().as_secs_f64())
            .min(0.25)
    }

    /// Advances until the simulated time reaches `t_s` (or the run's end, an error, or
    /// `budget` of wall time), regardless of speed: how compare mode keeps every run at the
    /// selected run's time. Returns the steps taken.
    pub fn advance_to(&mut self, t_s: f64, budget: Duration) -> u64 {
        let started = Instant::now();
        self.last_frame = Some(started);
        if self.error.is_some() || !self.running {
            return 0;
        }
        let h = self.session.step_s();
        let behind = (t_s - self.session.time_s()) / h;
        if behind.is_nan() || behind < 1.0 {
            return 0;
        }
        let n = if behind.is_finite() {
            behind.floor() as u64
        } else {
            u64::MAX
        };
        let done = self.run_steps(n, Some(started + budget));
        let wall = started.elapsed().as_secs_f64();
        self.stats.add(wall, done, done as f64 * h);
        done
    }

    /// Advances by about `sim_s` simulated seconds regardless of the clock (the Step button,
    /// tests). Returns the steps taken.
    pub fn step_for(&mut self, sim_s: f64) -> u64 {
        if self.error.is_some() {
            return 0;
        }
        let n = (sim_s / self.session.step_s()).round().max(1.0) as u64;
        self.run_steps(n, None)
    }

    /// Steps left before the run's end, or `None` when it goes on past it.
    fn steps_to_end(&self) -> Option<u64> {
        match self.at_end {
            AtEnd::Continue => None,
            AtEnd::Pause | AtEnd::Loop => Some(
                self.session
                    .total_steps()
                    .saturating_sub(self.session.steps()),
            ),
        }
    }

    /// Runs up to `n` steps, recording every stride-th; stops at an error, the deadline or
    /// the run's end (where it pauses, loops or goes on, as [`Self::at_end`] says).
    fn run_steps(&mut self, n: u64, deadline: Option<Instant>) -> u64 {
        let mut n = n;
        if let Some(left) = self.steps_to_end() {
            if left == 0 {
                return self.at_the_end();
            }
            n = n.min(left);
        }
        let series = self.series.clone();
        let mut store = series.lock();
        let stride = self.base_stride;
        let mut done = 0;
        while done < n {
            let k = self.session.steps();
            let result = if k.is_multiple_of(stride) {
                self.session.step_sample().map(|s| {
                    record(&mut store, &self.session, &s);
                    self.trace.offer(k, &s);
                })
            } else {
                // The unrecorded steps up to the next recorded one, the frame's last or the
                // next clock check, in one call.
                let m = (stride - k % stride)
                    .min(n - done)
                    .min(CLOCK_CHECK_STEPS - done % CLOCK_CHECK_STEPS);
                self.session.step_many(m)
            };
            let taken = self.session.steps() - k;
            if let Err(e) = result {
                drop(store);
                self.stop_with(&e);
                return done + taken;
            }
            done += taken;
            if done.is_multiple_of(CLOCK_CHECK_STEPS)
                && deadline.is_some_and(|d| Instant::now() >= d)
            {
                break;
            }
        }
        if self.steps_to_end() == Some(0) {
            // Show the final state exactly.
            if let Ok(s) = self.session.sample() {
                record(&mut store, &self.session, &s);
                // The last row of `brazo run --every stride`, when the end falls on the stride.
                self.trace.offer(self.session.steps(), &s);
            }
            drop(store);
            self.at_the_end();
        }
        done
    }

    fn at_the_end(&mut self) -> u64 {
        match self.at_end {
            AtEnd::Pause => self.running = false,
            AtEnd::Loop => {
                self.reset();
                self.running = true;
            }
            AtEnd::Continue => {}
        }
        0
    }
}

/// The app's session of `scenario`: its metrics count the time with `V̇ > 0` (the table shows it).
fn build(scenario: &Scenario) -> Result<Session, brazo_sim::ConfigError> {
    Session::new(scenario).map(Session::with_lyapunov_metric)
}

/// Appends one sample to every curve (degrees for angles, seconds from the run's start).
fn record(store: &mut SeriesStore, session: &Session, s: &Sample) {
    let t = s.t_s as f32;
    let e = s.error();
    let de = s.error_rate();
    for j in 0..s.q.len() {
        store.push(SeriesKey::Q(j), [t, s.q[j].to_degrees() as f32]);
        store.push(SeriesKey::QRef(j), [t, s.q_ref[j].to_degrees() as f32]);
        store.push(SeriesKey::Error(j), [t, e[j].to_degrees() as f32]);
        store.push(
            SeriesKey::Phase(j),
            [e[j].to_degrees() as f32, de[j].to_degrees() as f32],
        );
        store.push(SeriesKey::TauCmd(j), [t, s.tau_cmd[j] as f32]);
        store.push(SeriesKey::Tau(j), [t, s.tau[j] as f32]);
    }
    if let Some(v) = s.v {
        store.push(SeriesKey::V, [t, v as f32]);
        store.push(SeriesKey::VLog10, [t, v.max(1e-30).log10() as f32]);
    }
    if let Some(vdot) = s.vdot {
        store.push(SeriesKey::Vdot, [t, vdot as f32]);
        // The metric's test (the rounding of a vanishing V̇ is not shaded).
        let positive = brazo_sim::metrics::vdot_is_positive(s.v.unwrap_or(0.0), vdot);
        store.push_vdot_sign(s.t_s, positive);
    }
    let model = session.model();
    if let Some(tip) = session.forward_kinematics(&s.q).last() {
        let p = project(model, *tip);
        store.push(SeriesKey::Tip, [p[0] as f32, p[1] as f32]);
    }
    if let Some(tip) = session.forward_kinematics(&s.q_ref).last() {
        let p = project(model, *tip);
        store.push(SeriesKey::TipRef, [p[0] as f32, p[1] as f32]);
    }
}
