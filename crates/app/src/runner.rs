//! Steps the simulation within a per-frame time budget and records what the panels draw.

use brazo_sim::scenario::RobotModel;
use brazo_sim::{Sample, Scenario, Session};
use web_time::{Duration, Instant};

use crate::series::{SeriesKey, SeriesStore, SharedSeries};

/// Recorded points per curve after which the recording stride grows (keeps memory bounded at
/// high speeds; the stride stays a multiple of the control period).
const RECORD_SOFT_CAP: usize = 400_000;

/// Check the clock every this many steps.
const CLOCK_CHECK_STEPS: u64 = 256;

/// Speed range (simulated seconds per wall second).
pub const SPEED_RANGE: (f64, f64) = (0.1, 1000.0);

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

/// The planar projection of a 3-D point used by the arm view: planar arms as they are
/// (x, y up); the 3-D `buap3` as a side view (radial distance, z up).
pub fn project(model: RobotModel, p: [f64; 3]) -> [f64; 2] {
    match model {
        RobotModel::Buap3 => [p[0].hypot(p[1]), p[2]],
        RobotModel::Planar2 | RobotModel::Cicese2 => [p[0], p[1]],
    }
}

/// A session plus its recording and the run controls' state.
pub struct Runner {
    /// The scenario as edited in the UI (its controller is the live one).
    pub scenario: Scenario,
    pub session: Session,
    pub running: bool,
    /// Simulated seconds per wall second.
    pub speed: f64,
    /// The error that stopped the run (a `SimError`'s full explanation), if any.
    pub error: Option<String>,
    /// A rejected edit (configuration error); the run goes on with the previous values.
    pub config_error: Option<String>,
    /// Warnings of the current controller and scenario.
    pub warnings: Vec<String>,
    pub series: SharedSeries,
    pub stats: RateStats,
    base_stride: u64,
    carry_steps: f64,
    last_frame: Option<Instant>,
}

impl Runner {
    /// A runner for `scenario`, paused at t = 0 with the initial state recorded.
    pub fn new(scenario: Scenario) -> Result<Self, brazo_sim::ConfigError> {
        let session = Session::new(&scenario)?;
        let mut runner = Self {
            warnings: session.warnings().to_vec(),
            scenario,
            session,
            running: true,
            speed: 1.0,
            error: None,
            config_error: None,
            series: SharedSeries::default(),
            stats: RateStats::default(),
            base_stride: 1,
            carry_steps: 0.0,
            last_frame: None,
        };
        runner.after_new_session();
        Ok(runner)
    }

    fn after_new_session(&mut self) {
        let period = self.scenario.control_period_steps();
        let h = self.session.step_s();
        self.base_stride = if self.scenario.control.period_s > 0.0 {
            period.max(1)
        } else {
            ((1e-3 / h).round() as u64).max(1)
        };
        self.carry_steps = 0.0;
        self.error = None;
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

    /// Starts again from `t = 0` with the current scenario.
    pub fn reset(&mut self) {
        match Session::new(&self.scenario) {
            Ok(session) => {
                self.warnings = session.warnings().to_vec();
                self.session = session;
                self.config_error = None;
                self.after_new_session();
            }
            Err(e) => self.config_error = Some(e.to_string()),
        }
    }

    /// Replaces the scenario and resets; a rejected scenario keeps the current run.
    pub fn apply_scenario(&mut self, scenario: Scenario) -> bool {
        match Session::new(&scenario) {
            Ok(session) => {
                self.warnings = session.warnings().to_vec();
                self.scenario = scenario;
                self.session = session;
                self.config_error = None;
                self.after_new_session();
                true
            }
            Err(e) => {
                self.config_error = Some(e.to_string());
                false
            }
        }
    }

    /// Live retune: the new law takes effect at the next control sample, without a reset.
    pub fn retune(&mut self, config: &brazo_sim::control::ControllerConfig) -> bool {
        match self.session.set_controller(config) {
            Ok(w) => {
                self.scenario.controller = config.clone();
                self.warnings = w;
                self.config_error = None;
                true
            }
            Err(e) => {
                self.config_error = Some(e.to_string());
                false
            }
        }
    }

    /// Torque limits on (the robot's motor limits) or off, at once.
    pub fn set_torque_limits(&mut self, enabled: bool) {
        let limits = self.session.robot_torque_limits();
        let res = self
            .session
            .set_torque_limit(enabled.then_some(limits.as_slice()));
        match res {
            Ok(()) => {
                self.scenario.control.torque_limit_nm =
                    self.session.scenario().control.torque_limit_nm.clone();
                self.config_error = None;
            }
            Err(e) => self.config_error = Some(e.to_string()),
        }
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

    /// Called once a frame: advances the simulation by `speed × wall dt`, stopping early when
    /// `budget` is spent (the remainder is dropped, so a slow machine runs slower, never lags).
    pub fn frame(&mut self, budget: Duration) {
        let now = Instant::now();
        let dt = self
            .last_frame
            .map_or(0.0, |last| now.duration_since(last).as_secs_f64())
            .min(0.1);
        self.last_frame = Some(now);
        if !self.running || self.error.is_some() {
            self.stats.add(dt, 0, 0.0);
            return;
        }
        let h = self.session.step_s();
        let want = self.speed.clamp(SPEED_RANGE.0, SPEED_RANGE.1) * dt / h + self.carry_steps;
        let n = want.floor().max(0.0);
        self.carry_steps = want - n;
        let done = self.run_steps(n as u64, Some(now + budget));
        if done < n as u64 {
            self.carry_steps = 0.0;
        }
        self.stats.add(dt, done, done as f64 * h);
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

    fn stride(&self, recorded: usize) -> u64 {
        self.base_stride * (1 + (recorded / RECORD_SOFT_CAP) as u64)
    }

    /// Runs up to `n` steps, recording every stride-th; stops at an error or the deadline.
    fn run_steps(&mut self, n: u64, deadline: Option<Instant>) -> u64 {
        let series = self.series.clone();
        let mut store = series.lock();
        let mut stride = self.stride(store.len(SeriesKey::Q(0)));
        let mut done = 0;
        while done < n {
            let k = self.session.steps();
            let result = if k.is_multiple_of(stride) {
                self.session.step_sample().map(|s| {
                    record(&mut store, &self.session, &s);
                })
            } else {
                self.session.step()
            };
            if let Err(e) = result {
                drop(store);
                self.stop_with(&e);
                return done;
            }
            done += 1;
            if done.is_multiple_of(CLOCK_CHECK_STEPS) {
                stride = self.stride(store.len(SeriesKey::Q(0)));
                if deadline.is_some_and(|d| Instant::now() >= d) {
                    break;
                }
            }
        }
        done
    }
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
        store.push_vdot_sign(s.t_s, vdot > 0.0);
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
