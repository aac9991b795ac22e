//! A simulation chosen at run time from a [`Scenario`]: the facade the CLI and the app use.
//! It hides the robot type and joint count behind slices and `Vec`s.

use crate::control::{BuiltController, ControllerConfig};
use crate::error::{ConfigError, SimError};
use crate::integrate::{Integrator, State};
use crate::linalg::Vector;
use crate::metrics::{MetricsAccumulator, MetricsConfig, MetricsReport};
use crate::reference::{Reference, TipCircle};
use crate::robot::{Buap3, Cicese2, Planar2, Robot};
use crate::scenario::{
    range, Elbow, IntegratorKind, ReferenceKind, RobotModel, Scenario, TorqueLimit,
};
use crate::simulation::{DivergenceBounds, Evaluation, LoopSettings, Simulation};
use crate::stiffness::{self, StiffnessEstimate};

/// One output row: the closed loop at one instant (SI units, radians).
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Time (s).
    pub t_s: f64,
    /// Joint angles (rad).
    pub q: Vec<f64>,
    /// Joint speeds (rad/s).
    pub dq: Vec<f64>,
    /// Desired angles (rad).
    pub q_ref: Vec<f64>,
    /// Desired speeds (rad/s).
    pub dq_ref: Vec<f64>,
    /// Controller output (N m).
    pub tau_cmd: Vec<f64>,
    /// Applied torque (N m).
    pub tau: Vec<f64>,
    /// Lyapunov function, where the law defines one.
    pub v: Option<f64>,
    /// Its derivative along the actual closed loop.
    pub vdot: Option<f64>,
    /// Sliding variable `S` (sliding-mode law only).
    pub surface: Option<Vec<f64>>,
}

impl Sample {
    /// Tracking error `e = q − q_ref` (rad).
    pub fn error(&self) -> Vec<f64> {
        self.q.iter().zip(&self.q_ref).map(|(a, b)| a - b).collect()
    }

    /// Velocity error `ė` (rad/s).
    pub fn error_rate(&self) -> Vec<f64> {
        self.dq
            .iter()
            .zip(&self.dq_ref)
            .map(|(a, b)| a - b)
            .collect()
    }
}

// One per session, never in a hot collection: the size difference does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
enum AnySim {
    Planar2(Simulation<Planar2, 2>),
    Cicese2(Simulation<Cicese2, 2>),
    Buap3(Simulation<Buap3, 3>),
}

macro_rules! with_sim {
    ($self:expr, $s:ident => $e:expr) => {
        match $self {
            AnySim::Planar2($s) => $e,
            AnySim::Cicese2($s) => $e,
            AnySim::Buap3($s) => $e,
        }
    };
}

/// A running scenario.
#[derive(Clone, Debug)]
pub struct Session {
    sim: AnySim,
    scenario: Scenario,
    warnings: Vec<String>,
}

fn vec_of<const N: usize>(v: &Vector<N>) -> Vec<f64> {
    v.iter().copied().collect()
}

fn sample_of<R: Robot<N>, const N: usize>(sim: &Simulation<R, N>, e: &Evaluation<N>) -> Sample {
    let (lyap, surface) = sim.lyapunov(e);
    Sample {
        t_s: e.t_s,
        q: vec_of(&e.state.q),
        dq: vec_of(&e.state.dq),
        q_ref: vec_of(&e.reference.q),
        dq_ref: vec_of(&e.reference.dq),
        tau_cmd: vec_of(&e.tau_cmd),
        tau: vec_of(&e.tau),
        v: lyap.map(|l| l.v),
        vdot: lyap.map(|l| l.vdot),
        surface: surface.map(|s| vec_of(&s)),
    }
}

/// Reads a per-joint vector given in degrees or radians.
fn angles<const N: usize>(
    key_deg: &str,
    deg: Option<&Vec<f64>>,
    key_rad: &str,
    rad: Option<&Vec<f64>>,
    max_abs_rad: f64,
) -> Result<Vector<N>, ConfigError> {
    let (key, values, scale) = match (deg, rad) {
        (Some(_), Some(_)) => {
            return Err(ConfigError::Invalid {
                key: key_rad.into(),
                message: format!("give either {key_deg} or {key_rad}, not both"),
            })
        }
        (Some(d), None) => (key_deg, d.clone(), std::f64::consts::PI / 180.0),
        (None, Some(r)) => (key_rad, r.clone(), 1.0),
        (None, None) => return Ok(Vector::<N>::zeros()),
    };
    if values.len() != N {
        return Err(ConfigError::wrong_length(key, values.len(), N));
    }
    let mut out = Vector::<N>::zeros();
    for (o, v) in out.iter_mut().zip(values) {
        let r = v * scale;
        if !(r.is_finite() && r.abs() <= max_abs_rad) {
            return Err(ConfigError::out_of_range(
                key,
                v,
                &format!("|value| <= {} (in its unit)", max_abs_rad / scale),
            ));
        }
        *o = r;
    }
    Ok(out)
}

fn per_joint_values<const N: usize>(
    key: &str,
    v: &[f64],
    lo: f64,
    hi: f64,
    lo_inclusive: bool,
) -> Result<[f64; N], ConfigError> {
    if v.len() != N {
        return Err(ConfigError::wrong_length(key, v.len(), N));
    }
    let mut out = [0.0; N];
    for (o, x) in out.iter_mut().zip(v) {
        *o = range(key, *x, lo, hi, lo_inclusive)?;
    }
    Ok(out)
}

fn build_reference<R: Robot<N>, const N: usize>(
    robot: &R,
    sc: &Scenario,
) -> Result<Reference<N>, ConfigError> {
    let r = &sc.reference;
    let set: [(&str, bool); 12] = [
        ("q0_deg", r.q0_deg.is_some()),
        ("q0_rad", r.q0_rad.is_some()),
        ("rate_rad_s", r.rate_rad_s.is_some()),
        ("rate_deg_s", r.rate_deg_s.is_some()),
        ("amplitude_deg", r.amplitude_deg.is_some()),
        ("amplitude_rad", r.amplitude_rad.is_some()),
        ("frequency_hz", r.frequency_hz.is_some()),
        ("phase_rad", r.phase_rad.is_some()),
        ("centre_m", r.centre_m.is_some()),
        ("radius_m", r.radius_m.is_some()),
        ("period_s", r.period_s.is_some()),
        ("elbow", r.elbow.is_some()),
    ];
    if let Some((k, _)) = set.iter().find(|(k, on)| *on && !r.kind.keys().contains(k)) {
        return Err(ConfigError::Invalid {
            key: format!("reference.{k}"),
            message: format!(
                "does not apply to this reference kind (its keys: {})",
                r.kind.keys().join(", ")
            ),
        });
    }
    let big = 1.0e3;
    let q0 = || {
        angles::<N>(
            "reference.q0_deg",
            r.q0_deg.as_ref(),
            "reference.q0_rad",
            r.q0_rad.as_ref(),
            big,
        )
    };
    Ok(match r.kind {
        ReferenceKind::Ramp => Reference::Ramp {
            q0: q0()?,
            rate: angles::<N>(
                "reference.rate_deg_s",
                r.rate_deg_s.as_ref(),
                "reference.rate_rad_s",
                r.rate_rad_s.as_ref(),
                100.0,
            )?,
        },
        ReferenceKind::Setpoint => Reference::Setpoint { q: q0()? },
        ReferenceKind::Sine => {
            let freq = match &r.frequency_hz {
                Some(f) => per_joint_values::<N>("reference.frequency_hz", f, 0.0, 100.0, true)?,
                None => [0.1; N],
            };
            let phase = match &r.phase_rad {
                Some(p) => per_joint_values::<N>("reference.phase_rad", p, -1.0e3, 1.0e3, true)?,
                None => [0.0; N],
            };
            Reference::Sine {
                offset: q0()?,
                amplitude: angles::<N>(
                    "reference.amplitude_deg",
                    r.amplitude_deg.as_ref(),
                    "reference.amplitude_rad",
                    r.amplitude_rad.as_ref(),
                    10.0,
                )?,
                frequency_hz: Vector::<N>::from(freq),
                phase: Vector::<N>::from(phase),
            }
        }
        ReferenceKind::TipCircle => {
            let geometry = robot
                .two_link_geometry()
                .ok_or_else(|| ConfigError::Invalid {
                    key: "reference.kind".into(),
                    message: format!(
                        "tip_circle needs a planar two-link arm; {} is not one",
                        robot.name()
                    ),
                })?;
            let reach = geometry.l1_m + geometry.l2_m;
            let default_centre = [0.0, geometry.y_sign * 0.6 * reach];
            let phase = match &r.phase_rad {
                Some(p) if p.len() == 1 => p[0],
                Some(p) => {
                    return Err(ConfigError::wrong_length("reference.phase_rad", p.len(), 1))
                }
                None => 0.0,
            };
            Reference::TipCircle(TipCircle::new(
                geometry,
                r.centre_m.unwrap_or(default_centre),
                r.radius_m.unwrap_or(0.2 * reach),
                r.period_s.unwrap_or(10.0),
                phase,
                r.elbow.unwrap_or_default() == Elbow::Up,
            )?)
        }
    })
}

fn build_sim<R: Robot<N>, const N: usize>(
    robot: R,
    sc: &Scenario,
    warnings: &mut Vec<String>,
) -> Result<Simulation<R, N>, ConfigError> {
    let limits = robot.torque_limits();
    let BuiltController {
        controller,
        warnings: w,
    } = sc.controller.build::<N>(&limits)?;
    warnings.extend(w);
    let reference = build_reference(&robot, sc)?;
    let i = &sc.initial;
    let initial = State {
        q: angles::<N>(
            "initial.q_deg",
            i.q_deg.as_ref(),
            "initial.q_rad",
            i.q_rad.as_ref(),
            1.0e3,
        )?,
        dq: angles::<N>(
            "initial.dq_deg_s",
            i.dq_deg_s.as_ref(),
            "initial.dq_rad_s",
            i.dq_rad_s.as_ref(),
            1.0e3,
        )?,
    };
    let torque_limit = match &sc.control.torque_limit_nm {
        TorqueLimit::Values(v) if v.is_empty() => None,
        TorqueLimit::Values(v) => Some(Vector::<N>::from(per_joint_values::<N>("control.torque_limit_nm", v, 0.0, 1.0e6, false)?)),
        TorqueLimit::Named(name) if name == "robot" => Some(limits),
        TorqueLimit::Named(name) => {
            return Err(ConfigError::Invalid {
                key: "control.torque_limit_nm".into(),
                message: format!("\"{name}\" is not a limit: use [] (unlimited), a list of N m per joint, or \"robot\""),
            })
        }
    };
    let integrator = match sc.integrator.kind {
        IntegratorKind::Rk4 => Integrator::Rk4,
        IntegratorKind::Dopri5 => Integrator::Dopri5 {
            rtol: sc.integrator.rtol.unwrap_or(1e-8),
            atol: sc.integrator.atol.unwrap_or(1e-10),
        },
    };
    let settings = LoopSettings {
        step_s: sc.integrator.step_s,
        integrator,
        control_period_steps: sc.control_period_steps(),
        bounds: DivergenceBounds::default(),
    };
    let metrics = MetricsAccumulator::new(MetricsConfig {
        settle_threshold_rad: sc.metrics.settle_threshold_rad,
        reach_tolerance: sc.metrics.reach_tolerance,
        l2_window_s: sc.metrics.l2_window_s,
        step_s: sc.integrator.step_s,
        zero_order_hold: settings.control_period_steps > 0,
    });
    let sim = Simulation::new(
        robot,
        controller,
        reference,
        initial,
        settings,
        torque_limit,
        metrics,
    );
    if let Some(est) = stiffness::estimate(&sim, 0.0, sim.state()) {
        if integrator == Integrator::Rk4 && !est.rk4_stable(settings.step_s) {
            warnings.push(format!(
                "step_s = {:.3e} s is outside RK4's stability region at t = 0: {}",
                settings.step_s,
                est.advice(settings.step_s, settings.control_period_steps, integrator)
            ));
        }
    }
    Ok(sim)
}

/// Applies the scenario's per-joint friction and motor-limit overrides, range-checked.
fn override_motors<const N: usize>(
    friction: &mut [f64; N],
    limits: &mut [f64; N],
    r: &crate::scenario::RobotConfig,
) -> Result<(), ConfigError> {
    if let Some(v) = &r.friction_nm_s_rad {
        *friction = per_joint_values::<N>("robot.friction_nm_s_rad", v, 0.0, 1.0e4, true)?;
    }
    if let Some(v) = &r.torque_limit_nm {
        *limits = per_joint_values::<N>("robot.torque_limit_nm", v, 0.0, 1.0e6, false)?;
    }
    Ok(())
}

fn check_override(key: &str, v: Option<f64>, lo: f64, hi: f64) -> Result<Option<f64>, ConfigError> {
    v.map(|x| range(key, x, lo, hi, false)).transpose()
}

impl Session {
    /// Validates a scenario and builds its simulation at t = 0.
    pub fn new(scenario: &Scenario) -> Result<Self, ConfigError> {
        scenario.validate()?;
        let r = &scenario.robot;
        let mut warnings = Vec::new();
        let gravity = r
            .gravity_m_s2
            .map(|g| range("robot.gravity_m_s2", g, 0.0, 100.0, true))
            .transpose()?;
        let l1 = check_override("robot.l1_m", r.l1_m, 0.0, 10.0)?;
        let l2 = check_override("robot.l2_m", r.l2_m, 0.0, 10.0)?;
        let m1 = check_override("robot.m1_kg", r.m1_kg, 0.0, 1.0e4)?;
        let m2 = check_override("robot.m2_kg", r.m2_kg, 0.0, 1.0e4)?;
        let not_for = |key: &str| ConfigError::Invalid {
            key: format!("robot.{key}"),
            message: format!("is not a parameter of model {}", r.model.key()),
        };
        let sim = match r.model {
            RobotModel::Planar2 => {
                let mut arm = Planar2::default();
                arm.l1_m = l1.unwrap_or(arm.l1_m);
                arm.l2_m = l2.unwrap_or(arm.l2_m);
                arm.m1_kg = m1.unwrap_or(arm.m1_kg);
                arm.m2_kg = m2.unwrap_or(arm.m2_kg);
                arm.gravity_m_s2 = gravity.unwrap_or(arm.gravity_m_s2);
                override_motors(&mut arm.friction_nm_s_rad, &mut arm.torque_limit_nm, r)?;
                AnySim::Planar2(build_sim(arm, scenario, &mut warnings)?)
            }
            RobotModel::Cicese2 => {
                if m1.is_some() {
                    return Err(not_for("m1_kg"));
                }
                if m2.is_some() {
                    return Err(not_for("m2_kg"));
                }
                let mut arm = Cicese2::default();
                arm.l1_m = l1.unwrap_or(arm.l1_m);
                arm.l2_m = l2.unwrap_or(arm.l2_m);
                arm.gravity_m_s2 = gravity.unwrap_or(arm.gravity_m_s2);
                override_motors(&mut arm.friction_nm_s_rad, &mut arm.torque_limit_nm, r)?;
                AnySim::Cicese2(build_sim(arm, scenario, &mut warnings)?)
            }
            RobotModel::Buap3 => {
                for (k, v) in [("l1_m", l1), ("l2_m", l2), ("m1_kg", m1), ("m2_kg", m2)] {
                    if v.is_some() {
                        return Err(not_for(k));
                    }
                }
                let mut arm = Buap3::default();
                arm.gravity_m_s2 = gravity.unwrap_or(arm.gravity_m_s2);
                override_motors(&mut arm.friction_nm_s_rad, &mut arm.torque_limit_nm, r)?;
                AnySim::Buap3(build_sim(arm, scenario, &mut warnings)?)
            }
        };
        Ok(Self {
            sim,
            scenario: scenario.clone(),
            warnings,
        })
    }

    /// The scenario this session was built from (with any live changes applied).
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// Findings that do not stop the run (tuning-rule intervals, step vs stiffness).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.scenario.dof()
    }

    /// The robot model.
    pub fn model(&self) -> RobotModel {
        self.scenario.robot.model
    }

    /// Simulated time (s).
    pub fn time_s(&self) -> f64 {
        with_sim!(&self.sim, s => s.time_s())
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        with_sim!(&self.sim, s => s.steps())
    }

    /// Simulation step `h` (s).
    pub fn step_s(&self) -> f64 {
        self.scenario.integrator.step_s
    }

    /// Steps of the whole scenario.
    pub fn total_steps(&self) -> u64 {
        self.scenario.step_count()
    }

    /// Whether the scenario's duration has been simulated.
    pub fn finished(&self) -> bool {
        self.steps() >= self.total_steps()
    }

    /// Steps at which a retuned controller took effect.
    pub fn retune_steps(&self) -> &[u64] {
        with_sim!(&self.sim, s => s.retunes())
    }

    /// One step, without building a sample (fast path).
    pub fn step(&mut self) -> Result<(), SimError> {
        with_sim!(&mut self.sim, s => s.step().map(|_| ()))
    }

    /// One step; returns the row at the state the step started from.
    pub fn step_sample(&mut self) -> Result<Sample, SimError> {
        with_sim!(&mut self.sim, s => {
            let e = s.step()?;
            Ok(sample_of(s, &e))
        })
    }

    /// Records the final state into the metrics and returns its row (call once at the end).
    pub fn finish(&mut self) -> Result<Sample, SimError> {
        with_sim!(&mut self.sim, s => {
            let e = s.finish()?;
            Ok(sample_of(s, &e))
        })
    }

    /// The row at the current state.
    pub fn sample(&self) -> Result<Sample, SimError> {
        with_sim!(&self.sim, s => {
            let e = s.evaluate()?;
            Ok(sample_of(s, &e))
        })
    }

    /// Metrics so far.
    pub fn metrics(&self) -> MetricsReport {
        with_sim!(&self.sim, s => s.metrics().report())
    }

    /// Fastest closed-loop pole at the current state.
    pub fn stiffness(&self) -> Option<StiffnessEstimate> {
        with_sim!(&self.sim, s => stiffness::estimate(s, s.time_s(), s.state()))
    }

    /// Joint and tip positions (m) for joint angles `q` (rad): `dof + 1` points.
    pub fn forward_kinematics(&self, q: &[f64]) -> Vec<[f64; 3]> {
        with_sim!(&self.sim, s => match crate::linalg::vector_from_slice(q) {
            Some(v) => s.robot().forward_kinematics(&v),
            None => Vec::new(),
        })
    }

    /// Motor torque limits of the model (N m).
    pub fn robot_torque_limits(&self) -> Vec<f64> {
        with_sim!(&self.sim, s => vec_of(&s.robot().torque_limits()))
    }

    /// Retunes the controller (any kind); it takes effect at the next control sample, without
    /// a reset. Returns the new parameters' warnings.
    pub fn set_controller(
        &mut self,
        config: &ControllerConfig,
    ) -> Result<Vec<String>, ConfigError> {
        let warnings = with_sim!(&mut self.sim, s => {
            let built = config.build(&s.robot().torque_limits())?;
            s.set_controller(built.controller);
            built.warnings
        });
        self.scenario.controller = config.clone();
        Ok(warnings)
    }

    /// Changes the torque limits at once (`None` = unlimited).
    pub fn set_torque_limit(&mut self, limit: Option<&[f64]>) -> Result<(), ConfigError> {
        let n = self.dof();
        if let Some(l) = limit {
            if l.len() != n {
                return Err(ConfigError::wrong_length(
                    "control.torque_limit_nm",
                    l.len(),
                    n,
                ));
            }
            for v in l {
                range("control.torque_limit_nm", *v, 0.0, 1.0e6, false)?;
            }
        }
        with_sim!(&mut self.sim, s => s.set_torque_limit(limit.and_then(crate::linalg::vector_from_slice)));
        self.scenario.control.torque_limit_nm =
            TorqueLimit::Values(limit.map(<[f64]>::to_vec).unwrap_or_default());
        Ok(())
    }

    /// Runs the whole scenario headless; returns the final metrics.
    pub fn run_to_end(&mut self) -> Result<MetricsReport, SimError> {
        while !self.finished() {
            self.step()?;
        }
        self.finish()?;
        Ok(self.metrics())
    }
}
