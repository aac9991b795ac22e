//! Scenario files (TOML). The keys are Brazo's public interface: they are extended, never
//! renamed. Unknown keys are rejected; every error names the key and, where it can, the
//! line and column.
//!
//! ```toml
//! name = "Seed 000, Table 5, controller (19)"
//! duration_s = 20.0
//! [robot]
//! model = "planar2"              # planar2 | cicese2 | buap3 ; optional parameter overrides
//! [initial]
//! q_deg = [30.0, -60.0]          # or q_rad
//! dq_deg_s = [0.0, 0.0]          # or dq_rad_s
//! [reference]
//! kind = "ramp"                  # ramp | setpoint | sine | tip_circle
//! q0_deg = [0.0, 0.0]            # ramp start / setpoint (or q0_rad)
//! rate_rad_s = [0.2, 0.2]
//! [controller]
//! kind = "lyapunov_cosh"
//! alpha = [0.29, 0.29]
//! [integrator]
//! kind = "rk4"                   # rk4 | dopri5 ; step_s, or rtol/atol
//! step_s = 1e-4
//! [control]
//! period_s = 0.0                 # 0 = continuous; > 0 = sampled with zero-order hold
//! torque_limit_nm = []           # empty = unlimited; "robot" = the model's motor limits
//! ```

use serde::{Deserialize, Serialize};

use crate::control::ControllerConfig;
use crate::error::ConfigError;
use crate::params::{DefaultContext, DefaultRule as D, ParamSet, ParamSpec, Range, Reader, Shape};

mod robot;
mod starter;

pub use robot::{RobotConfig, RobotModel, CORIOLIS_CHOICE, DYNAMICS_CHOICE};

/// `[initial]`: initial joint state (declared by [`INITIAL_PARAMS`]; unset = zeros).
pub type InitialConfig = ParamSet;

/// The keys of `[initial]`.
pub const INITIAL_PARAMS: &[ParamSpec] = &[
    ParamSpec::new(
        "q_rad",
        "rad",
        Shape::PerJoint,
        Range::closed(-100.0, 100.0),
        D::Value(0.0),
        "initial joint angles q(0)",
    )
    .degrees("q_deg", "°"),
    ParamSpec::new(
        "dq_rad_s",
        "rad/s",
        Shape::PerJoint,
        Range::closed(-1.0e3, 1.0e3),
        D::Value(0.0),
        "initial joint speeds dq/dt(0)",
    )
    .degrees("dq_deg_s", "°/s"),
];

/// Reference kinds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceKind {
    /// `q0 + rate · t`.
    Ramp,
    /// Constant `q0`.
    Setpoint,
    /// Per-joint sinusoid.
    Sine,
    /// Tool-tip circle.
    TipCircle,
}

const REF_Q0: ParamSpec = ParamSpec::new(
    "q0_rad",
    "rad",
    Shape::PerJoint,
    Range::closed(-100.0, 100.0),
    D::Value(0.0),
    "start of the ramp θ_d0 (seed 000 section 5), the setpoint q_d (seed 003), or the sine's offset",
)
.degrees("q0_deg", "°");

const RAMP_PARAMS: &[ParamSpec] = &[
    REF_Q0,
    ParamSpec::new(
        "rate_rad_s",
        "rad/s",
        Shape::PerJoint,
        Range::closed(-100.0, 100.0),
        D::Value(0.0),
        "rate w of θ_d(t) = θ_d0 + w t; seed 000 section 5 uses 0.2 rad/s",
    )
    .degrees("rate_deg_s", "°/s"),
];
const SETPOINT_PARAMS: &[ParamSpec] = &[REF_Q0];
const SINE_PARAMS: &[ParamSpec] = &[
    REF_Q0,
    ParamSpec::new(
        "amplitude_rad",
        "rad",
        Shape::PerJoint,
        Range::closed(0.0, 10.0),
        D::Value(0.0),
        "amplitude a_i of q_d,i = c_i + a_i sin(2π f_i t + φ_i)",
    )
    .degrees("amplitude_deg", "°"),
    ParamSpec::new(
        "frequency_hz",
        "Hz",
        Shape::PerJoint,
        Range::closed(0.0, 100.0),
        D::Value(0.1),
        "frequency f_i of the sine",
    ),
    ParamSpec::new(
        "phase_rad",
        "rad",
        Shape::PerJoint,
        Range::closed(-100.0, 100.0),
        D::Value(0.0),
        "phase φ_i of the sine",
    ),
];
const TIP_CIRCLE_PARAMS: &[ParamSpec] = &[
    ParamSpec::new(
        "centre_m",
        "m",
        Shape::Pair,
        Range::closed(-10.0, 10.0),
        D::TipCentre,
        "centre of the spoon-tip circle in the arm's plane; default (0, 0.6 reach)",
    ),
    ParamSpec::new(
        "radius_m",
        "m",
        Shape::Scalar,
        Range::open(0.0, 10.0),
        D::TipRadius,
        "radius of the spoon-tip circle; default 0.2 reach",
    )
    .log(),
    ParamSpec::new(
        "period_s",
        "s",
        Shape::Scalar,
        Range::closed(0.05, 1.0e4),
        D::Value(10.0),
        "time for one turn of the circle (closed-form inverse kinematics)",
    )
    .log(),
    ParamSpec::new(
        "phase_rad",
        "rad",
        Shape::Scalar,
        Range::closed(-100.0, 100.0),
        D::Value(0.0),
        "start angle on the circle",
    ),
    ParamSpec::new(
        "elbow",
        "",
        Shape::Choice(&["up", "down"]),
        Range::closed(0.0, 0.0),
        D::Word("up"),
        "branch of the two-link inverse kinematics (up: q2 > 0)",
    ),
];

impl ReferenceKind {
    /// Every kind, in display order.
    pub const ALL: [Self; 4] = [Self::Ramp, Self::Setpoint, Self::Sine, Self::TipCircle];

    /// Scenario spelling.
    pub fn key(self) -> &'static str {
        match self {
            Self::Ramp => "ramp",
            Self::Setpoint => "setpoint",
            Self::Sine => "sine",
            Self::TipCircle => "tip_circle",
        }
    }

    /// The declaration of this kind's parameters.
    pub fn params(self) -> &'static [ParamSpec] {
        match self {
            Self::Ramp => RAMP_PARAMS,
            Self::Setpoint => SETPOINT_PARAMS,
            Self::Sine => SINE_PARAMS,
            Self::TipCircle => TIP_CIRCLE_PARAMS,
        }
    }
}

/// `[reference]`: the kind and its written parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReferenceConfig {
    /// Which trajectory.
    pub kind: ReferenceKind,
    /// The written parameters; unset ones take their declared default.
    #[serde(flatten)]
    pub params: ParamSet,
}

impl ReferenceConfig {
    /// A reference of `kind` with every parameter at its default.
    pub fn new(kind: ReferenceKind) -> Self {
        Self {
            kind,
            params: ParamSet::new(),
        }
    }

    /// This reference changed to `kind`: the parameters the new kind declares are kept, the
    /// others dropped (their keys are returned, to tell the user).
    pub fn converted(&self, kind: ReferenceKind) -> (Self, Vec<String>) {
        let mut out = Self::new(kind);
        let mut dropped = Vec::new();
        for (k, v) in &self.params {
            if crate::params::find(kind.params(), k).is_some() {
                out.params.insert(k.clone(), v.clone());
            } else {
                dropped.push(k.clone());
            }
        }
        (out, dropped)
    }
}

/// Integrator names.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorKind {
    /// Fixed-step RK4.
    #[default]
    Rk4,
    /// Adaptive Dormand–Prince 5(4).
    Dopri5,
}

/// `duration_s`.
pub const DURATION: ParamSpec = ParamSpec::new(
    "duration_s",
    "s",
    Shape::Scalar,
    Range::open(0.0, 1.0e5),
    D::Unset,
    "simulated time of the run; the run pauses there (seed 000 simulates 10–20 s)",
)
.log();
/// `integrator.step_s`.
pub const STEP: ParamSpec = ParamSpec::new(
    "step_s",
    "s",
    Shape::Scalar,
    Range::closed(1.0e-7, 0.1),
    D::Value(1.0e-4),
    "integration step h (RK4's step, dopri5's output grid); the seed-000 arm needs h ≤ 2.5e-4 s",
)
.log();
/// `integrator.rtol`.
pub const RTOL: ParamSpec = ParamSpec::new(
    "rtol",
    "",
    Shape::Scalar,
    Range::closed(1.0e-14, 1.0),
    D::Value(1.0e-8),
    "relative tolerance of dopri5",
)
.log();
/// `integrator.atol`.
pub const ATOL: ParamSpec = ParamSpec::new(
    "atol",
    "",
    Shape::Scalar,
    Range::closed(1.0e-16, 1.0),
    D::Value(1.0e-10),
    "absolute tolerance of dopri5",
)
.log();
/// `control.period_s`.
pub const PERIOD: ParamSpec = ParamSpec::new(
    "period_s",
    "s",
    Shape::Scalar,
    Range::closed(0.0, 10.0),
    D::Value(0.0),
    "control period Ts of the zero-order hold, a whole multiple of step_s; 0 = continuous control",
);
/// `control.torque_limit_nm`.
pub const TORQUE_LIMIT: ParamSpec = ParamSpec::new(
    "torque_limit_nm",
    "N·m",
    Shape::PerJoint,
    Range::open(0.0, 1.0e6),
    D::Unset,
    "saturation between controller and plant: [] unlimited, one limit per joint, or \"robot\"",
);
/// `metrics.settle_threshold_rad`.
pub const SETTLE: ParamSpec = ParamSpec::new(
    "settle_threshold_rad",
    "rad",
    Shape::Scalar,
    Range::open(0.0, 10.0),
    D::Value(0.05),
    "settling threshold on |e_i| (seed 000 Tables 3, 5)",
)
.log();
/// `metrics.reach_tolerance`.
pub const REACH: ParamSpec = ParamSpec::new(
    "reach_tolerance",
    "rad/s",
    Shape::Scalar,
    Range::open(0.0, 10.0),
    D::Unset,
    "reaching tolerance on |S_i| (seed 000 eq. (36)); unset = 1e-3, or max(1e-3, 2 k_i h) for \
     the sliding law under continuous control, where S rests within about k h of the surface",
)
.log();
/// `metrics.l2_window_s`.
pub const L2_WINDOW: ParamSpec = ParamSpec::new(
    "l2_window_s",
    "s",
    Shape::Scalar,
    Range::open(0.0, 1.0e5),
    D::Unset,
    "window T_e of the L2 norm (31) of seed 003, at least one step; unset = the whole run",
);

/// `metrics.effort_window_s`.
pub const EFFORT_WINDOW: ParamSpec = ParamSpec::new(
    "effort_window_s",
    "s",
    Shape::Scalar,
    Range::open(0.0, 1.0e5),
    D::Unset,
    "window T_E of the effort ∫τ² dt (seed 000 Tables 1, 2, 4 integrate over the simulated horizon); unset = the whole run",
);

/// Every run setting with its dotted section (`""` for top-level keys), for UIs and docs.
pub const RUN_PARAMS: &[(&str, ParamSpec)] = &[
    ("", DURATION),
    ("integrator", STEP),
    ("integrator", RTOL),
    ("integrator", ATOL),
    ("control", PERIOD),
    ("control", TORQUE_LIMIT),
    ("metrics", SETTLE),
    ("metrics", REACH),
    ("metrics", L2_WINDOW),
    ("metrics", EFFORT_WINDOW),
];

fn default_step() -> f64 {
    match STEP.default {
        D::Value(v) => v,
        _ => 1.0e-4,
    }
}

/// `[integrator]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegratorConfig {
    /// Which integrator.
    #[serde(default)]
    pub kind: IntegratorKind,
    /// Step `h` (s): RK4's step, dopri5's output grid.
    #[serde(default = "default_step")]
    pub step_s: f64,
    /// dopri5 relative tolerance.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rtol: Option<f64>,
    /// dopri5 absolute tolerance.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub atol: Option<f64>,
}

impl Default for IntegratorConfig {
    fn default() -> Self {
        Self {
            kind: IntegratorKind::Rk4,
            step_s: default_step(),
            rtol: None,
            atol: None,
        }
    }
}

/// Torque limits of `[control]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum TorqueLimit {
    /// Explicit limits per joint; empty = unlimited.
    Values(Vec<f64>),
    /// `"robot"`: the model's motor limits.
    Named(String),
}

impl Default for TorqueLimit {
    fn default() -> Self {
        Self::Values(Vec::new())
    }
}

impl TorqueLimit {
    /// Whether a saturation is in force.
    pub fn is_limited(&self) -> bool {
        !matches!(self, Self::Values(v) if v.is_empty())
    }
}

/// `[control]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlConfig {
    /// Control period `Ts` (s); 0 = continuous.
    #[serde(default)]
    pub period_s: f64,
    /// Saturation applied to the plant.
    #[serde(default)]
    pub torque_limit_nm: TorqueLimit,
}

/// `[metrics]`: thresholds of the metrics (extension keys).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricsSettings {
    /// Settling threshold on `|e_i|` (rad); default 0.05.
    #[serde(default = "default_settle")]
    pub settle_threshold_rad: f64,
    /// Reaching tolerance on `|S_i|`; unset: 1e-3, or `max(1e-3, 2 k_i h)` for the sliding
    /// law under continuous control (see `metrics`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reach_tolerance: Option<f64>,
    /// `T_e` of the L2 norm (s); default: the whole run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub l2_window_s: Option<f64>,
    /// `T_E` of the effort integral (s); default: the whole run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub effort_window_s: Option<f64>,
}

fn default_settle() -> f64 {
    match SETTLE.default {
        D::Value(v) => v,
        _ => 0.05,
    }
}
/// The reaching tolerance when `metrics.reach_tolerance` is unset and S does chatter.
pub const DEFAULT_REACH_TOLERANCE: f64 = 1.0e-3;

impl Default for MetricsSettings {
    fn default() -> Self {
        Self {
            settle_threshold_rad: default_settle(),
            reach_tolerance: None,
            l2_window_s: None,
            effort_window_s: None,
        }
    }
}

/// A whole scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Display name.
    #[serde(default)]
    pub name: String,
    /// Free text: where the setting comes from, what to look at.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Simulated time (s).
    pub duration_s: f64,
    /// `[robot]`.
    pub robot: RobotConfig,
    /// `[initial]`.
    #[serde(default)]
    pub initial: InitialConfig,
    /// `[reference]`.
    pub reference: ReferenceConfig,
    /// `[controller]`.
    pub controller: ControllerConfig,
    /// `[integrator]`.
    #[serde(default)]
    pub integrator: IntegratorConfig,
    /// `[control]`.
    #[serde(default)]
    pub control: ControlConfig,
    /// `[metrics]`.
    #[serde(default)]
    pub metrics: MetricsSettings,
    /// `[plant]`: the simulated arm against the controller's model
    /// ([`crate::perturb::PLANT_PARAMS`]).
    #[serde(default, skip_serializing_if = "ParamSet::is_empty")]
    pub plant: ParamSet,
    /// `[disturbance]`: external joint torque ([`crate::perturb::DISTURBANCE_PARAMS`]).
    #[serde(default, skip_serializing_if = "ParamSet::is_empty")]
    pub disturbance: ParamSet,
    /// `[sensor_noise]`: what the controller sees ([`crate::perturb::SENSOR_NOISE_PARAMS`]).
    #[serde(default, skip_serializing_if = "ParamSet::is_empty")]
    pub sensor_noise: ParamSet,
    /// `[files]`: files the scenario carries, by the name it gives them (`"my_arm.urdf" =
    /// "<robot …>"`), read instead of the disk. A link carries the URDF file its scenario
    /// names this way ([`crate::link`]), so that it opens anywhere, the browser included.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub files: std::collections::BTreeMap<String, String>,
    /// `[binary_files]`: binary files the scenario carries (an arm's STL meshes), by the name
    /// the URDF gives them, each in standard base64 (`"package://my_arm/meshes/link1.stl" =
    /// "…"`), read instead of the disk ([`crate::urdf_mesh`]).
    #[serde(
        default,
        skip_serializing_if = "std::collections::BTreeMap::is_empty",
        with = "crate::urdf_mesh::base64_files"
    )]
    pub binary_files: std::collections::BTreeMap<String, std::sync::Arc<[u8]>>,
}

/// Most steps one run may take (keeps every run bounded in time).
pub const MAX_STEPS: u64 = 400_000_000;

impl Scenario {
    /// Parses a scenario and checks everything that does not need the robot built: every number
    /// finite, every key declared, every value in its physical range, vector lengths, step and
    /// control period. Errors carry the key and its line and column. [`crate::load`] also builds
    /// the simulation (once), which checks what depends on the robot (the tip circle's
    /// workspace, the gain matrix).
    pub fn from_toml_str(src: &str) -> Result<Self, ConfigError> {
        Self::from_toml_str_in(src, None)
    }

    /// [`Self::from_toml_str`] for a scenario file in the directory `base`, where a file the
    /// scenario names (`[robot] urdf`) is read from (the working directory when `None`).
    pub fn from_toml_str_in(
        src: &str,
        base: Option<&std::path::Path>,
    ) -> Result<Self, ConfigError> {
        let spans = crate::spans::SpanIndex::parse(src)?;
        let mut scenario: Self =
            toml::from_str(src).map_err(|e| crate::spans::toml_error(src, &e))?;
        scenario.read_files(base).map_err(|e| spans.locate(e))?;
        scenario.validate().map_err(|e| spans.locate(e))?;
        Ok(scenario)
    }

    /// Reads the files the scenario names (`[robot] urdf`) from `base` (see
    /// [`Self::from_toml_str_in`]).
    pub fn read_files(&mut self, base: Option<&std::path::Path>) -> Result<(), ConfigError> {
        if self.robot.model == RobotModel::Urdf {
            let ctx = DefaultContext::default();
            let name = self.robot_reader(&ctx).text("urdf")?.map(str::to_string);
            if let Some(name) = name {
                let (source, dir) = match self.files.get(&name) {
                    Some(text) => (
                        crate::urdf_arm::UrdfSource::new(&name, text.as_str().into()),
                        base.map(std::path::Path::to_path_buf),
                    ),
                    None => {
                        let s = crate::urdf_arm::read_source(&name, base)?;
                        let dir = s.mesh_places().dir.clone();
                        (s, dir)
                    }
                };
                // Meshes: those the scenario carries first, then the disk beside the file.
                let places = crate::urdf_mesh::MeshPlaces {
                    binary: self.binary_files.clone(),
                    text: self.files.clone(),
                    dir,
                };
                let source = source.with_mesh_places(places);
                self.robot.source = Some(std::sync::Arc::new(source));
            }
        }
        Ok(())
    }

    /// Serialises to TOML (the format [`Self::from_toml_str`] reads).
    pub fn to_toml_string(&self) -> Result<String, ConfigError> {
        toml::to_string(self).map_err(|e| ConfigError::Parse(e.to_string()))
    }

    /// [`Self::to_toml_string`] without `[binary_files]` (an arm's meshes, which only draw
    /// it): what a worker that runs the scenario is sent, and the setup kept for the next start
    /// when its meshes are large. It runs the same, bit for bit.
    ///
    /// # Errors
    /// As [`Self::to_toml_string`].
    pub fn to_toml_string_for_running(&self) -> Result<String, ConfigError> {
        if self.binary_files.is_empty() {
            return self.to_toml_string();
        }
        let mut sc = self.clone();
        sc.binary_files.clear();
        sc.to_toml_string()
    }

    /// The bytes of the meshes the scenario carries (`[binary_files]`).
    pub fn binary_bytes(&self) -> usize {
        self.binary_files.values().map(|b| b.len()).sum()
    }

    /// Number of joints of the chosen robot.
    pub fn dof(&self) -> usize {
        match self.robot.model.dof() {
            Some(n) => n,
            None => {
                let ctx = DefaultContext::default();
                crate::urdf_arm::dof(&self.robot_reader(&ctx), self.robot.source.as_deref())
            }
        }
    }

    /// Number of simulation steps.
    pub fn step_count(&self) -> u64 {
        (self.duration_s / self.integrator.step_s).round() as u64
    }

    /// Control period in steps (0 = continuous).
    pub fn control_period_steps(&self) -> u64 {
        if self.control.period_s > 0.0 {
            (self.control.period_s / self.integrator.step_s).round() as u64
        } else {
            0
        }
    }

    /// Initial angles (rad): as written, zeros where unset or invalid.
    pub fn initial_q_rad(&self) -> Vec<f64> {
        let ctx = DefaultContext::default();
        self.initial_reader(&ctx)
            .per_joint("q_rad", self.dof())
            .unwrap_or_else(|_| vec![0.0; self.dof()])
    }

    /// Sets the initial angles, written in degrees (`q_deg`; `q_rad` is dropped).
    pub fn set_initial_q_deg(&mut self, q_deg: Vec<f64>) {
        self.initial.remove("q_rad");
        self.initial
            .insert("q_deg".into(), crate::params::ParamValue::List(q_deg));
    }

    /// Sets the initial speeds (`dq_rad_s`; `dq_deg_s` is dropped).
    pub fn set_initial_dq(&mut self, dq_rad_s: Vec<f64>) {
        self.initial.remove("dq_deg_s");
        self.initial
            .insert("dq_rad_s".into(), crate::params::ParamValue::List(dq_rad_s));
    }

    /// A reader of `[initial]`.
    pub fn initial_reader<'a>(&'a self, context: &'a DefaultContext) -> Reader<'a> {
        Reader {
            section: "initial",
            specs: INITIAL_PARAMS,
            set: &self.initial,
            context,
        }
    }

    /// A reader of `[reference]`.
    pub fn reference_reader<'a>(&'a self, context: &'a DefaultContext) -> Reader<'a> {
        Reader {
            section: "reference",
            specs: self.reference.kind.params(),
            set: &self.reference.params,
            context,
        }
    }

    /// A reader of `[robot]`'s overrides.
    pub fn robot_reader<'a>(&'a self, context: &'a DefaultContext) -> Reader<'a> {
        Reader {
            section: "robot",
            specs: self.robot.model.params(),
            set: &self.robot.params,
            context,
        }
    }

    /// Checks keys, finiteness, ranges and lengths against the declarations, and the
    /// consistency of step, period and duration.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.robot.model == RobotModel::Urdf {
            // The arm first: its joints are what every per-joint length is checked against.
            let none = DefaultContext::default();
            crate::urdf_arm::arm(&self.robot_reader(&none), self.robot.source.as_deref())?;
        }
        let n = self.dof();
        DURATION.check("duration_s", self.duration_s)?;
        let h = STEP.check("integrator.step_s", self.integrator.step_s)?;
        if self.step_count() > MAX_STEPS {
            return Err(ConfigError::Invalid {
                key: "duration_s".into(),
                message: format!(
                    "duration_s / step_s = {} steps exceeds the limit of {MAX_STEPS}; shorten the run or raise step_s",
                    self.step_count()
                ),
            });
        }
        if let Some(r) = self.integrator.rtol {
            RTOL.check("integrator.rtol", r)?;
        }
        if let Some(a) = self.integrator.atol {
            ATOL.check("integrator.atol", a)?;
        }
        if self.integrator.kind == IntegratorKind::Rk4
            && (self.integrator.rtol.is_some() || self.integrator.atol.is_some())
        {
            return Err(ConfigError::Invalid {
                key: "integrator.rtol".into(),
                message: "rtol/atol apply to kind = \"dopri5\" only".into(),
            });
        }
        let ts = PERIOD.check("control.period_s", self.control.period_s)?;
        if ts > 0.0 {
            let ratio = ts / h;
            if ratio < 0.999_999 || (ratio - ratio.round()).abs() > 1e-6 * ratio {
                return Err(ConfigError::Invalid {
                    key: "control.period_s".into(),
                    message: format!("period_s = {ts} must be a whole multiple (>= 1) of integrator.step_s = {h}"),
                });
            }
        }
        self.torque_limit(None)?;
        let m = &self.metrics;
        SETTLE.check("metrics.settle_threshold_rad", m.settle_threshold_rad)?;
        if let Some(r) = m.reach_tolerance {
            REACH.check("metrics.reach_tolerance", r)?;
        }
        if let Some(w) = m.l2_window_s {
            L2_WINDOW.check("metrics.l2_window_s", w)?;
            if w < h {
                return Err(ConfigError::out_of_range(
                    "metrics.l2_window_s",
                    w,
                    &format!("at least one step (integrator.step_s = {h} s): the L2 norm (31) averages over the window"),
                ));
            }
        }
        if let Some(w) = m.effort_window_s {
            EFFORT_WINDOW.check("metrics.effort_window_s", w)?;
        }
        let none = DefaultContext::default();
        crate::perturb::plant_change(&self.plant, n)?;
        crate::perturb::disturbance::<{ crate::robot::MAX_JOINTS }>(&self.disturbance, n)?;
        crate::perturb::sensor_noise::<{ crate::robot::MAX_JOINTS }>(&self.sensor_noise, n)?;
        self.robot_reader(&none)
            .check_all(&format!("model = \"{}\"", self.robot.model.key()), n)?;
        self.initial_reader(&none).check_all("[initial]", n)?;
        self.reference_reader(&none).check_all(
            &format!("reference kind = \"{}\"", self.reference.kind.key()),
            n,
        )?;
        let ctx = DefaultContext {
            torque_limits_nm: vec![1.0; n],
            two_link: None,
        };
        self.controller
            .reader(&ctx)
            .check_all(&format!("kind = \"{}\"", self.controller.kind.key()), n)?;
        Ok(())
    }

    /// The saturation in force: `None` = unlimited; `"robot"` takes `robot_limits` (`None`
    /// before the robot is built: then only the spelling is checked).
    pub fn torque_limit(
        &self,
        robot_limits: Option<&[f64]>,
    ) -> Result<Option<Vec<f64>>, ConfigError> {
        let key = "control.torque_limit_nm";
        match &self.control.torque_limit_nm {
            TorqueLimit::Values(v) if v.is_empty() => Ok(None),
            TorqueLimit::Values(v) => {
                if v.len() != self.dof() {
                    return Err(ConfigError::wrong_length(key, v.len(), self.dof()));
                }
                v.iter()
                    .enumerate()
                    .map(|(j, x)| TORQUE_LIMIT.check(&format!("{key}[{j}]"), *x))
                    .collect::<Result<Vec<f64>, _>>()
                    .map(Some)
            }
            TorqueLimit::Named(name) if name == "robot" => {
                Ok(robot_limits.map(<[f64]>::to_vec))
            }
            TorqueLimit::Named(name) => Err(ConfigError::Invalid {
                key: key.into(),
                message: format!("\"{name}\" is not a limit: use [] (unlimited), a list of N m per joint, or \"robot\""),
            }),
        }
    }
}
