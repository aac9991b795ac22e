//! A simulation chosen at run time from a [`Scenario`]: the facade the CLI and the app use.
//! It hides the robot type and joint count behind slices and `Vec`s.

use crate::control::{BuiltController, ControllerConfig};
use crate::error::{ConfigError, SimError};
use crate::integrate::{Integrator, State};
use crate::linalg::Vector;
use crate::metrics::{MetricsAccumulator, MetricsConfig, MetricsReport};
use crate::params::DefaultContext;
use crate::record::Evaluation;
use crate::reference::{Reference, TipCircle};
use crate::robot::{Buap3, Cicese2, Planar2, Robot, TreeArm, MAX_JOINTS};
use crate::scenario::{IntegratorKind, ReferenceKind, RobotModel, Scenario, TorqueLimit};
use crate::simulation::{DivergenceBounds, LoopSettings, Simulation};
use crate::stiffness::StiffnessEstimate;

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

/// The header of `brazo run --csv` (and of the app's trace export):
/// `t,q1..qn,dq1..dqn,qref1..qrefn,tau_cmd1..n,tau1..n,V,Vdot`.
pub fn csv_header(n: usize) -> Vec<String> {
    let mut h = vec!["t".to_string()];
    for prefix in ["q", "dq", "qref", "tau_cmd", "tau"] {
        h.extend((1..=n).map(|i| format!("{prefix}{i}")));
    }
    h.push("V".into());
    h.push("Vdot".into());
    h
}

impl Sample {
    /// One row under [`csv_header`]: the shortest decimal that reads back to the same bits, for
    /// every value; `V`, `Vdot` empty where the law defines none. No value needs quoting.
    pub fn csv_row(&self) -> Vec<String> {
        let mut r = vec![self.t_s.to_string()];
        for v in [&self.q, &self.dq, &self.q_ref, &self.tau_cmd, &self.tau] {
            r.extend(v.iter().map(f64::to_string));
        }
        r.push(self.v.map(|v| v.to_string()).unwrap_or_default());
        r.push(self.vdot.map(|v| v.to_string()).unwrap_or_default());
        r
    }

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

/// A tree arm in the simulation compiled once for every joint count (see [`Robot`]).
type TreeSim = Simulation<TreeArm<MAX_JOINTS>, MAX_JOINTS>;

// One per session, never in a hot collection: the size difference does not matter.
/// The session's simulation: a seed arm's closed form, or a tree arm of any joint count
/// ([`crate::robot::TreeArm`], the simulation compiled once for [`MAX_JOINTS`]).
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
enum AnySim {
    Planar2(Simulation<Planar2, 2>),
    Cicese2(Simulation<Cicese2, 2>),
    Buap3(Simulation<Buap3, 3>),
    Tree(TreeSim),
}

/// `match` over the session's simulation, binding it as its own type in every arm.
macro_rules! with_sim {
    ($self_:expr, $s:ident => $e:expr) => {
        match $self_ {
            AnySim::Planar2($s) => $e,
            AnySim::Cicese2($s) => $e,
            AnySim::Buap3($s) => $e,
            AnySim::Tree($s) => $e,
        }
    };
}

/// The simulation of a tree arm of `n ≤ 12` joints.
fn tree_sim<const N: usize>(
    arm: &TreeArm<N>,
    sc: &Scenario,
    warnings: &mut Vec<String>,
) -> Result<AnySim, ConfigError> {
    let built = arm
        .with_capacity::<MAX_JOINTS>()
        .ok_or_else(|| ConfigError::Invalid {
            key: "robot.model".into(),
            message: format!(
                "{} joints: a tree arm has at most {MAX_JOINTS}",
                arm.joints()
            ),
        })?;
    Ok(AnySim::Tree(build_sim(built, sc, warnings)?))
}

/// A running scenario.
#[derive(Clone, Debug)]
pub struct Session {
    sim: AnySim,
    scenario: Scenario,
    warnings: Vec<String>,
}

/// The arm's `n` joints of a vector of the simulation's coordinates (see [`Robot`]).
fn vec_of<const N: usize>(v: &Vector<N>, n: usize) -> Vec<f64> {
    v.iter().take(n).copied().collect()
}

fn sample_of<R: Robot<N>, const N: usize>(sim: &Simulation<R, N>, e: &Evaluation<N>) -> Sample {
    let (lyap, surface) = sim.lyapunov(e);
    let n = sim.joints();
    Sample {
        t_s: e.t_s,
        q: vec_of(&e.state.q, n),
        dq: vec_of(&e.state.dq, n),
        q_ref: vec_of(&e.reference.q, n),
        dq_ref: vec_of(&e.reference.dq, n),
        tau_cmd: vec_of(&e.tau_cmd, n),
        tau: vec_of(&e.tau, n),
        v: lyap.map(|l| l.v),
        vdot: lyap.map(|l| l.vdot),
        surface: surface.map(|s| vec_of(&s, n)),
    }
}

/// `v` in the first coordinates, zeros beyond (the coordinates at rest, see [`Robot`]).
fn vector_of<const N: usize>(v: &[f64]) -> Vector<N> {
    crate::linalg::vector_padded(v, 0.0)
}

/// `v`, one value per joint of an arm of `n` joints, as the simulation's coordinates; `None`
/// for a wrong length.
fn joint_vector<const N: usize>(v: &[f64], n: usize) -> Option<Vector<N>> {
    (v.len() == n && n <= N).then(|| vector_of(v))
}

/// What derived defaults of `robot` depend on.
fn default_context<R: Robot<N>, const N: usize>(robot: &R) -> DefaultContext {
    DefaultContext {
        torque_limits_nm: vec_of(&robot.torque_limits(), robot.joints()),
        two_link: robot
            .two_link_geometry()
            .map(|g| (g.l1_m + g.l2_m, g.y_sign)),
    }
}

fn build_reference<R: Robot<N>, const N: usize>(
    robot: &R,
    sc: &Scenario,
) -> Result<Reference<N>, ConfigError> {
    let ctx = default_context(robot);
    let r = sc.reference_reader(&ctx);
    r.check_keys(&format!("reference kind = \"{}\"", sc.reference.kind.key()))?;
    let n = robot.joints();
    let joints = |key: &str| r.per_joint(key, n).map(|v| vector_of::<N>(&v));
    Ok(match sc.reference.kind {
        ReferenceKind::Ramp => Reference::Ramp {
            q0: joints("q0_rad")?,
            rate: joints("rate_rad_s")?,
        },
        ReferenceKind::Setpoint => Reference::Setpoint {
            q: joints("q0_rad")?,
        },
        ReferenceKind::Sine => Reference::Sine {
            offset: joints("q0_rad")?,
            amplitude: joints("amplitude_rad")?,
            frequency_hz: joints("frequency_hz")?,
            phase: joints("phase_rad")?,
        },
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
            Reference::TipCircle(TipCircle::new(
                geometry,
                r.pair("centre_m")?,
                r.scalar("radius_m")?,
                r.scalar("period_s")?,
                r.scalar("phase_rad")?,
                r.word("elbow")? == "up",
            )?)
        }
    })
}

/// A saturation of the arm's joints; beyond them (no torque there) the last joint's.
fn padded_limit<const N: usize>(v: &[f64]) -> Vector<N> {
    crate::linalg::vector_extended(v, f64::INFINITY)
}

fn build_sim<R: Robot<N>, const N: usize>(
    robot: R,
    sc: &Scenario,
    warnings: &mut Vec<String>,
) -> Result<Simulation<R, N>, ConfigError> {
    let limits = robot.torque_limits();
    let n = robot.joints();
    let BuiltController {
        controller,
        warnings: w,
    } = sc.controller.build_for::<N>(&limits, n)?;
    warnings.extend(w);
    let reference = build_reference(&robot, sc)?;
    let ctx = default_context(&robot);
    let init = sc.initial_reader(&ctx);
    let initial = State::new(
        vector_of::<N>(&init.per_joint("q_rad", n)?),
        vector_of::<N>(&init.per_joint("dq_rad_s", n)?),
    );
    let torque_limit = sc
        .torque_limit(Some(&vec_of(&limits, n)))?
        .map(|v| padded_limit::<N>(&v));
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
        reach_tolerance: sc
            .metrics
            .reach_tolerance
            .unwrap_or(crate::scenario::DEFAULT_REACH_TOLERANCE),
        l2_window_s: sc.metrics.l2_window_s,
        effort_window_s: sc.metrics.effort_window_s,
        step_s: sc.integrator.step_s,
        zero_order_hold: settings.control_period_steps > 0,
    });
    let metrics = match scaled_reach_tolerance(&controller, sc) {
        Some(tol) => metrics.with_reach_tolerance(tol),
        None => metrics,
    };
    let plant = match crate::perturb::plant_change(&sc.plant, n)? {
        Some(change) => Some(
            robot
                .perturbed(&change)
                .map_err(|message| ConfigError::Invalid {
                    key: "plant.length_error_pct".into(),
                    message,
                })?,
        ),
        None => None,
    };
    let disturbance = crate::perturb::disturbance::<N>(&sc.disturbance, n)?;
    let sensor = crate::perturb::sensor_noise::<N>(&sc.sensor_noise, n)?;
    let mut sim = Simulation::new(
        robot,
        controller,
        reference,
        initial,
        settings,
        torque_limit,
        metrics,
    );
    if let Some(p) = plant {
        sim = sim.with_plant(p);
    }
    if let Some(d) = disturbance {
        sim = sim.with_disturbance(d);
    }
    if let Some(n) = sensor {
        sim = sim.with_sensor_noise(n);
    }
    if let Some(est) = sim.stiffness() {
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

/// Continuous sign control: `S` rests within about `k·h` of the surface, so the reaching
/// tolerance is `max(1e-3, 2 k_i h)` unless `metrics.reach_tolerance` is set (see `metrics`).
fn scaled_reach_tolerance<const N: usize>(
    controller: &crate::control::Controller<N>,
    sc: &Scenario,
) -> Option<[f64; N]> {
    match (controller, sc.metrics.reach_tolerance) {
        (crate::control::Controller::Sliding(law), None) if sc.control_period_steps() == 0 => {
            let mut tol = [crate::scenario::DEFAULT_REACH_TOLERANCE; N];
            for (t, k) in tol.iter_mut().zip(law.k.iter()) {
                *t = t.max(2.0 * k * sc.integrator.step_s);
            }
            Some(tol)
        }
        _ => None,
    }
}

/// Applies the scenario's overrides of the model's parameters (declared by
/// [`RobotModel::params`]).
fn overrides(sc: &Scenario) -> Result<Overrides, ConfigError> {
    let ctx = DefaultContext::default();
    let r = sc.robot_reader(&ctx);
    r.check_keys(&format!("model = \"{}\"", sc.robot.model.key()))?;
    let n = sc.dof();
    if sc.robot.model == RobotModel::Urdf {
        // An arm read from a file reads its keys itself (`urdf_arm::tree_arm`).
        return Ok(Overrides::default());
    }
    Ok(Overrides {
        l1_m: r.scalar_opt("l1_m")?,
        l2_m: r.scalar_opt("l2_m")?,
        m1_kg: r.scalar_opt("m1_kg")?,
        m2_kg: r.scalar_opt("m2_kg")?,
        gravity_m_s2: r.scalar_opt("gravity_m_s2")?,
        friction: r.per_joint_opt("friction_nm_s_rad", n)?,
        torque_limit: r.per_joint_opt("torque_limit_nm", n)?,
        printed_coriolis: sc.robot.model == RobotModel::Planar2 && r.word("coriolis")? == "printed",
        tree: r.word("dynamics")? == "tree",
    })
}

/// The checked overrides of `[robot]`.
#[derive(Default)]
struct Overrides {
    l1_m: Option<f64>,
    l2_m: Option<f64>,
    m1_kg: Option<f64>,
    m2_kg: Option<f64>,
    gravity_m_s2: Option<f64>,
    friction: Option<Vec<f64>>,
    torque_limit: Option<Vec<f64>>,
    /// `coriolis = "printed"` (planar2 only).
    printed_coriolis: bool,
    /// `dynamics = "tree"`: the general tree algorithms instead of the closed form.
    tree: bool,
}

impl Overrides {
    fn motors<const N: usize>(&self, friction: &mut [f64; N], limits: &mut [f64; N]) {
        if let Some(v) = &self.friction {
            friction.copy_from_slice(v);
        }
        if let Some(v) = &self.torque_limit {
            limits.copy_from_slice(v);
        }
    }
}

/// A scenario parsed and built once: what the CLI and the app open.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The scenario as written.
    pub scenario: Scenario,
    /// Its simulation at t = 0.
    pub session: Session,
}

/// Parses, validates and builds a scenario once; every error carries its key, line and column.
/// A file the scenario names (`[robot] urdf`) is read from the working directory: a scenario
/// read from a file is loaded with [`load_in`].
pub fn load(src: &str) -> Result<Loaded, ConfigError> {
    load_in(src, None)
}

/// [`load`] for a scenario file in the directory `base`, from which the files it names are
/// read (`[robot] urdf = "arm.urdf"` is `base/arm.urdf`).
pub fn load_in(src: &str, base: Option<&std::path::Path>) -> Result<Loaded, ConfigError> {
    let spans = crate::spans::SpanIndex::parse(src)?;
    let mut scenario: Scenario =
        toml::from_str(src).map_err(|e| crate::spans::toml_error(src, &e))?;
    scenario.read_files(base).map_err(|e| spans.locate(e))?;
    let session = Session::new(&scenario).map_err(|e| spans.locate(e))?;
    Ok(Loaded { scenario, session })
}

/// The buap3 model with the scenario's `[robot]` overrides (gravity, friction, motor limits).
fn buap3_arm(o: &Overrides) -> Buap3 {
    let mut arm = Buap3::default();
    arm.gravity_m_s2 = o.gravity_m_s2.unwrap_or(arm.gravity_m_s2);
    o.motors(&mut arm.friction_nm_s_rad, &mut arm.torque_limit_nm);
    arm
}

/// The controller's model of a buap3 scenario, `[robot]` overrides applied, as a run builds it
/// (what rule (30) and the bounds of (29) read).
///
/// # Errors
/// An invalid scenario or one of another robot.
pub fn buap3_model(scenario: &Scenario) -> Result<Buap3, ConfigError> {
    if scenario.robot.model != RobotModel::Buap3 {
        return Err(ConfigError::Invalid {
            key: "robot.model".into(),
            message: format!("expected buap3, got {}", scenario.robot.model.key()),
        });
    }
    scenario.validate()?;
    Ok(buap3_arm(&overrides(scenario)?))
}

impl Session {
    /// Validates a scenario and builds its simulation at t = 0.
    pub fn new(scenario: &Scenario) -> Result<Self, ConfigError> {
        scenario.validate()?;
        let mut warnings = Vec::new();
        let o = overrides(scenario)?;
        if o.tree && o.printed_coriolis {
            return Err(ConfigError::Invalid {
                key: "robot.dynamics".into(),
                message: "the tree algorithms compute the Christoffel C; coriolis = \"printed\" needs dynamics = \"closed_form\"".into(),
            });
        }
        let sim = match scenario.robot.model {
            RobotModel::Planar2 => {
                let mut arm = Planar2::default();
                arm.l1_m = o.l1_m.unwrap_or(arm.l1_m);
                arm.l2_m = o.l2_m.unwrap_or(arm.l2_m);
                arm.m1_kg = o.m1_kg.unwrap_or(arm.m1_kg);
                arm.m2_kg = o.m2_kg.unwrap_or(arm.m2_kg);
                arm.gravity_m_s2 = o.gravity_m_s2.unwrap_or(arm.gravity_m_s2);
                arm.printed_coriolis = o.printed_coriolis;
                o.motors(&mut arm.friction_nm_s_rad, &mut arm.torque_limit_nm);
                if o.tree {
                    tree_sim(&TreeArm::planar2(&arm), scenario, &mut warnings)?
                } else {
                    AnySim::Planar2(build_sim(arm, scenario, &mut warnings)?)
                }
            }
            RobotModel::Cicese2 => {
                let mut arm = Cicese2::default();
                arm.l1_m = o.l1_m.unwrap_or(arm.l1_m);
                arm.l2_m = o.l2_m.unwrap_or(arm.l2_m);
                arm.gravity_m_s2 = o.gravity_m_s2.unwrap_or(arm.gravity_m_s2);
                o.motors(&mut arm.friction_nm_s_rad, &mut arm.torque_limit_nm);
                if o.tree {
                    tree_sim(&TreeArm::cicese2(&arm), scenario, &mut warnings)?
                } else {
                    AnySim::Cicese2(build_sim(arm, scenario, &mut warnings)?)
                }
            }
            RobotModel::Urdf => {
                let ctx = DefaultContext::default();
                let r = scenario.robot_reader(&ctx);
                let arm = crate::urdf_arm::tree_arm(&r, scenario.robot.source.as_deref())?;
                tree_sim(&arm, scenario, &mut warnings)?
            }
            RobotModel::Buap3 => {
                let arm = buap3_arm(&o);
                if o.tree {
                    tree_sim(&TreeArm::buap3(&arm), scenario, &mut warnings)?
                } else {
                    AnySim::Buap3(build_sim(arm, scenario, &mut warnings)?)
                }
            }
        };
        Ok(Self {
            sim,
            scenario: scenario.clone(),
            warnings,
        })
    }

    /// Calls the function for this session's robot with its simulation (`tree` for a tree arm).
    pub(crate) fn with_any_sim<T>(
        &self,
        planar2: impl FnOnce(&Simulation<Planar2, 2>) -> T,
        cicese2: impl FnOnce(&Simulation<Cicese2, 2>) -> T,
        buap3: impl FnOnce(&Simulation<Buap3, 3>) -> T,
        tree: impl FnOnce(&TreeSim) -> T,
    ) -> T {
        match &self.sim {
            AnySim::Planar2(s) => planar2(s),
            AnySim::Cicese2(s) => cicese2(s),
            AnySim::Buap3(s) => buap3(s),
            AnySim::Tree(s) => tree(s),
        }
    }

    /// What derived defaults depend on for this session's robot (for UIs showing the value an
    /// unset parameter takes).
    pub fn default_context(&self) -> DefaultContext {
        with_sim!(&self.sim, s => default_context(s.robot()))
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

    /// `n` steps: what `n` calls of [`Session::step`] do (past the scenario's end too),
    /// faster — the law is dispatched once for all of them. Stops at the first error.
    pub fn step_many(&mut self, n: u64) -> Result<(), SimError> {
        with_sim!(&mut self.sim, s => s.step_many(n))
    }

    /// Steps left to the scenario's end (0 past it).
    pub fn steps_left(&self) -> u64 {
        self.total_steps().saturating_sub(self.steps())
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
        with_sim!(&self.sim, s => s.stiffness())
    }

    /// Joint and tip positions (m) of the simulated arm (with `[plant]`'s lengths) for joint
    /// angles `q` (rad): `dof + 1` points.
    pub fn forward_kinematics(&self, q: &[f64]) -> Vec<[f64; 3]> {
        with_sim!(&self.sim, s => match joint_vector(q, s.joints()) {
            Some(v) => s.plant().forward_kinematics(&v),
            None => Vec::new(),
        })
    }

    /// The simulated arm's visuals (a URDF's) placed at joint angles `q` (rad); empty for the
    /// seed arms or a wrong length.
    pub fn robot_visuals(&self, q: &[f64]) -> Vec<crate::robot::PlacedVisual> {
        with_sim!(&self.sim, s => match joint_vector(q, s.joints()) {
            Some(v) => s.plant().visuals(&v),
            None => Vec::new(),
        })
    }

    /// The simulated arm's joint frames and axes placed at joint angles `q` (rad); empty for
    /// the seed arms' closed forms or a wrong length.
    pub fn joint_frames(&self, q: &[f64]) -> Vec<crate::robot::JointFrame> {
        with_sim!(&self.sim, s => match joint_vector(q, s.joints()) {
            Some(v) => s.plant().joint_frames(&v),
            None => Vec::new(),
        })
    }

    /// The mesh the arm's URDF names `name` (a visual's `<mesh filename>`), where it was found
    /// and read ([`crate::urdf_mesh`]); `None` for the seed arms.
    pub fn robot_mesh(&self, name: &str) -> Option<std::sync::Arc<brazo_rbd::TriMesh>> {
        self.scenario.robot.source.as_ref()?.mesh(name)
    }

    /// Every mesh the arm's URDF names, and what became of it: its triangle count, or why it
    /// is not drawn.
    pub fn robot_mesh_report(&self) -> Vec<(String, Result<usize, String>)> {
        let Some(src) = self.scenario.robot.source.as_ref() else {
            return Vec::new();
        };
        src.meshes()
            .iter()
            .map(|(k, v)| {
                let r = v.as_ref().map(|m| m.triangles.len()).map_err(Clone::clone);
                (k.clone(), r)
            })
            .collect()
    }

    /// The law's `V` at joint angles `q` and speeds `dq` (rad, rad/s), the current time and
    /// the law's current own state; `None` for a law without one or a wrong length.
    pub fn lyapunov_value(&self, q: &[f64], dq: &[f64]) -> Option<f64> {
        with_sim!(&self.sim, s => {
            let x = State {
                q: joint_vector(q, s.joints())?,
                dq: joint_vector(dq, s.joints())?,
                z: s.state().z,
            };
            s.lyapunov_value_at(&x)
        })
    }

    /// Viscous friction of the model, the diagonal of `B` (N m s/rad).
    pub fn robot_friction(&self) -> Vec<f64> {
        with_sim!(&self.sim, s => vec_of(&s.robot().friction(), s.joints()))
    }

    /// Each joint's position limits `[lower, upper]` (rad), where the arm has them (a URDF's):
    /// one entry a joint, or empty.
    pub fn robot_position_limits(&self) -> Vec<Option<[f64; 2]>> {
        with_sim!(&self.sim, s => s.robot().position_limits())
    }

    /// Motor torque limits of the model (N m).
    pub fn robot_torque_limits(&self) -> Vec<f64> {
        with_sim!(&self.sim, s => vec_of(&s.robot().torque_limits(), s.joints()))
    }

    /// The same session with the metrics' time with `V̇ > 0` counted (a Lyapunov evaluation
    /// every step; what comparisons, scans and the app show). Off by default, so `brazo run`,
    /// sweeps and tables pay nothing for it.
    pub fn with_lyapunov_metric(mut self) -> Self {
        with_sim!(&mut self.sim, s => s.track_lyapunov(true));
        self
    }

    /// Retunes the controller (any kind); it takes effect at the next control sample, without
    /// a reset. Returns the new parameters' warnings.
    pub fn set_controller(
        &mut self,
        config: &ControllerConfig,
    ) -> Result<Vec<String>, ConfigError> {
        let mut scenario = self.scenario.clone();
        scenario.controller = config.clone();
        let warnings = with_sim!(&mut self.sim, s => {
            let built = config.build_for(&s.robot().torque_limits(), s.joints())?;
            if let Some(tol) = scaled_reach_tolerance(&built.controller, &scenario) {
                s.set_reach_tolerance(tol);
            }
            s.set_controller(built.controller);
            built.warnings
        });
        self.scenario.controller = config.clone();
        Ok(warnings)
    }

    /// Whether `config` builds for this session's arm (its joints and motor limits), without
    /// installing it: its warnings, or the error a retune would give.
    pub fn check_controller(&self, config: &ControllerConfig) -> Result<Vec<String>, ConfigError> {
        with_sim!(&self.sim, s => config
            .build_for(&s.robot().torque_limits(), s.joints())
            .map(|b| b.warnings))
    }

    /// The running law, gains as they are, written in the law language (`kind = "custom"`,
    /// the same run: [`crate::control::ControlLaw::as_text`]); or why it has no text.
    pub fn controller_as_text(&self) -> Result<ControllerConfig, String> {
        use crate::control::ControlLaw as _;
        with_sim!(&self.sim, s => s.controller().as_text(s.joints()).map(|t| t.config()))
    }

    /// Changes the saturation at once (`[]` = unlimited, values per joint, or `"robot"`).
    pub fn set_torque_limit(&mut self, limit: TorqueLimit) -> Result<(), ConfigError> {
        let mut scenario = self.scenario.clone();
        scenario.control.torque_limit_nm = limit;
        let robot = self.robot_torque_limits();
        let resolved = scenario.torque_limit(Some(&robot))?;
        with_sim!(&mut self.sim, s => {
            let n = s.joints();
            s.set_torque_limit(resolved.as_deref().and_then(|v| (v.len() == n).then(|| padded_limit(v))));
        });
        self.scenario = scenario;
        Ok(())
    }

    /// Runs the whole scenario headless; returns the final metrics.
    pub fn run_to_end(&mut self) -> Result<MetricsReport, SimError> {
        self.step_many(self.steps_left())?;
        self.finish()?;
        Ok(self.metrics())
    }
}
