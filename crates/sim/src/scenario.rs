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

/// Robot model names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RobotModel {
    /// Seed 000's feeding arm.
    Planar2,
    /// CICESE 2-DOF direct-drive arm.
    Cicese2,
    /// Seed 003's 3-DOF arm (surrogate).
    Buap3,
}

impl RobotModel {
    /// Every model.
    pub const ALL: [Self; 3] = [Self::Planar2, Self::Cicese2, Self::Buap3];

    /// Number of joints.
    pub fn dof(self) -> usize {
        match self {
            Self::Planar2 | Self::Cicese2 => 2,
            Self::Buap3 => 3,
        }
    }

    /// Scenario spelling.
    pub fn key(self) -> &'static str {
        match self {
            Self::Planar2 => "planar2",
            Self::Cicese2 => "cicese2",
            Self::Buap3 => "buap3",
        }
    }
}

/// `[robot]`: the model and optional parameter overrides.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    /// Which model.
    pub model: RobotModel,
    /// Link 1 length override (m; planar2, cicese2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub l1_m: Option<f64>,
    /// Link 2 length override (m; planar2, cicese2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub l2_m: Option<f64>,
    /// Elbow point mass `M1` (kg; planar2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub m1_kg: Option<f64>,
    /// Tip point mass `M2` (kg; planar2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub m2_kg: Option<f64>,
    /// Gravity (m/s²).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity_m_s2: Option<f64>,
    /// Viscous friction per joint (N m s/rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction_nm_s_rad: Option<Vec<f64>>,
    /// Motor torque limits (N m), used by `torque_limit_nm = "robot"` and rule (30).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_limit_nm: Option<Vec<f64>>,
}

/// `[initial]`: initial joint state (defaults: zeros).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialConfig {
    /// Initial angles (degrees).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q_deg: Option<Vec<f64>>,
    /// Initial angles (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q_rad: Option<Vec<f64>>,
    /// Initial speeds (deg/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dq_deg_s: Option<Vec<f64>>,
    /// Initial speeds (rad/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dq_rad_s: Option<Vec<f64>>,
}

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

impl ReferenceKind {
    /// Keys each kind accepts (besides `kind`).
    pub fn keys(self) -> &'static [&'static str] {
        match self {
            Self::Ramp => &["q0_deg", "q0_rad", "rate_rad_s", "rate_deg_s"],
            Self::Setpoint => &["q0_deg", "q0_rad"],
            Self::Sine => &[
                "q0_deg",
                "q0_rad",
                "amplitude_deg",
                "amplitude_rad",
                "frequency_hz",
                "phase_rad",
            ],
            Self::TipCircle => &["centre_m", "radius_m", "period_s", "phase_rad", "elbow"],
        }
    }
}

/// Elbow branch of the two-link inverse kinematics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Elbow {
    /// `q2 > 0`.
    #[default]
    Up,
    /// `q2 < 0`.
    Down,
}

/// `[reference]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceConfig {
    /// Which trajectory.
    pub kind: ReferenceKind,
    /// Ramp start, setpoint or sine offset (degrees).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q0_deg: Option<Vec<f64>>,
    /// Ramp start, setpoint or sine offset (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q0_rad: Option<Vec<f64>>,
    /// Ramp rate (rad/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_rad_s: Option<Vec<f64>>,
    /// Ramp rate (deg/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_deg_s: Option<Vec<f64>>,
    /// Sine amplitude (degrees).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplitude_deg: Option<Vec<f64>>,
    /// Sine amplitude (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplitude_rad: Option<Vec<f64>>,
    /// Sine frequency per joint (Hz).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frequency_hz: Option<Vec<f64>>,
    /// Sine phase per joint, or circle start angle (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase_rad: Option<Vec<f64>>,
    /// Circle centre in the arm's plane (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub centre_m: Option<[f64; 2]>,
    /// Circle radius (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius_m: Option<f64>,
    /// Circle period (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub period_s: Option<f64>,
    /// Elbow branch for the circle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elbow: Option<Elbow>,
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

fn default_step() -> f64 {
    1e-4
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
    /// Reaching tolerance on `|S_i|`; default 1e-3.
    #[serde(default = "default_reach")]
    pub reach_tolerance: f64,
    /// `T_e` of the L2 norm (s); default: the whole run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub l2_window_s: Option<f64>,
}

fn default_settle() -> f64 {
    0.05
}
fn default_reach() -> f64 {
    1e-3
}

impl Default for MetricsSettings {
    fn default() -> Self {
        Self {
            settle_threshold_rad: default_settle(),
            reach_tolerance: default_reach(),
            l2_window_s: None,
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
}

/// Most steps one run may take (keeps every run bounded in time).
pub const MAX_STEPS: u64 = 400_000_000;

impl Scenario {
    /// Parses and validates a scenario (everything [`crate::Session::new`] checks included).
    /// Errors carry the key and, where it can be found, its line and column.
    pub fn from_toml_str(src: &str) -> Result<Self, ConfigError> {
        let scenario: Self = toml::from_str(src).map_err(|e| {
            let msg = e.message().trim().to_string();
            match e.span() {
                Some(span) => {
                    let (line, col) = line_col(src, span.start);
                    ConfigError::Parse(format!("line {line}, column {col}: {msg}"))
                }
                None => ConfigError::Parse(msg),
            }
        })?;
        scenario.validate().map_err(|e| locate(src, e))?;
        // Building the simulation checks everything that depends on the robot (vector
        // lengths, gains, workspace); its errors get the key's location too.
        crate::session::Session::new(&scenario).map_err(|e| locate(src, e))?;
        Ok(scenario)
    }

    /// Serialises to TOML (for saving what the app's user tuned).
    pub fn to_toml_string(&self) -> Result<String, ConfigError> {
        toml::to_string_pretty(self).map_err(|e| ConfigError::Parse(e.to_string()))
    }

    /// Number of joints of the chosen robot.
    pub fn dof(&self) -> usize {
        self.robot.model.dof()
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

    /// Checks ranges and consistency that serde cannot (building the session checks the rest).
    pub fn validate(&self) -> Result<(), ConfigError> {
        range("duration_s", self.duration_s, 0.0, 1.0e5, false)?;
        let h = self.integrator.step_s;
        range("integrator.step_s", h, 1.0e-7, 0.1, true)?;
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
            range("integrator.rtol", r, 1e-14, 1.0, true)?;
        }
        if let Some(a) = self.integrator.atol {
            range("integrator.atol", a, 1e-16, 1.0, true)?;
        }
        if self.integrator.kind == IntegratorKind::Rk4
            && (self.integrator.rtol.is_some() || self.integrator.atol.is_some())
        {
            return Err(ConfigError::Invalid {
                key: "integrator.rtol".into(),
                message: "rtol/atol apply to kind = \"dopri5\" only".into(),
            });
        }
        let ts = self.control.period_s;
        range("control.period_s", ts, 0.0, 10.0, true)?;
        if ts > 0.0 {
            let ratio = ts / h;
            if ratio < 0.999_999 || (ratio - ratio.round()).abs() > 1e-6 * ratio {
                return Err(ConfigError::Invalid {
                    key: "control.period_s".into(),
                    message: format!("period_s = {ts} must be a whole multiple (>= 1) of integrator.step_s = {h}"),
                });
            }
        }
        let m = &self.metrics;
        range(
            "metrics.settle_threshold_rad",
            m.settle_threshold_rad,
            0.0,
            10.0,
            false,
        )?;
        range(
            "metrics.reach_tolerance",
            m.reach_tolerance,
            0.0,
            10.0,
            false,
        )?;
        if let Some(w) = m.l2_window_s {
            range("metrics.l2_window_s", w, 0.0, 1.0e5, false)?;
        }
        Ok(())
    }
}

/// Checks `lo < v <= hi` (or `lo <= v` when `lo_inclusive`).
pub(crate) fn range(
    key: &str,
    v: f64,
    lo: f64,
    hi: f64,
    lo_inclusive: bool,
) -> Result<f64, ConfigError> {
    let ok = v.is_finite() && v <= hi && (v > lo || (lo_inclusive && v == lo));
    if ok {
        Ok(v)
    } else {
        let open = if lo_inclusive { "[" } else { "(" };
        Err(ConfigError::out_of_range(
            key,
            v,
            &format!("a number in {open}{lo}, {hi}]"),
        ))
    }
}

/// 1-based line and column of a byte offset.
pub fn line_col(src: &str, offset: usize) -> (usize, usize) {
    let before = &src[..offset.min(src.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// Adds the line and column of the error's key, found by scanning the TOML text.
pub fn locate(src: &str, err: ConfigError) -> ConfigError {
    let Some(key) = err.key() else { return err };
    let (section, name) = match key.split_once('.') {
        Some((s, n)) => (s, n),
        None => ("", key),
    };
    let name = name.split('[').next().unwrap_or(name);
    let mut current = String::new();
    let mut offset = 0;
    for line in src.split_inclusive('\n') {
        let trimmed = line.trim_start();
        if let Some(rest) = trimmed.strip_prefix('[') {
            current = rest.split(']').next().unwrap_or("").trim().to_string();
        } else if current == section {
            if let Some(rest) = trimmed.strip_prefix(name) {
                if rest.trim_start().starts_with('=') {
                    let col_in_line = line.len() - trimmed.len();
                    let (l, c) = line_col(src, offset + col_in_line);
                    return err.with_location(l, c);
                }
            }
        }
        offset += line.len();
    }
    err
}
