//! The simulation loop, monomorphised per robot and joint count.
//!
//! Each step evaluates the closed loop at the current state first; that evaluation is both
//! RK4's first stage and the output row for the current instant (so a row's torque is the
//! controller output at that row's state, at no extra cost). Control is either continuous
//! (evaluated at every integrator stage) or sampled with period `Ts` and a zero-order hold
//! (`Ts` a multiple of the step `h`); saturation acts between the controller and the plant.
//! A gain change requested while running takes effect at the next control sample.

use crate::control::{ControlInput, ControlLaw, Controller, Lyapunov};
use crate::error::SimError;
use crate::integrate::{Derivative, Dopri5State, Integrator, State};
use crate::linalg::Vector;
use crate::metrics::MetricsAccumulator;
use crate::perturb::{Disturbance, SensorNoise};
pub use crate::record::Evaluation;
use crate::reference::{Reference, ReferenceSample};
use crate::robot::{Dynamics, Robot};
use crate::stiffness::{self, StiffnessEstimate};

mod stepping;

use stepping::Singular;

/// Bounds past which a run is declared diverged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DivergenceBounds {
    /// Largest plausible joint speed (rad/s).
    pub max_speed_rad_s: f64,
    /// Largest plausible joint angle magnitude (rad).
    pub max_angle_rad: f64,
}

impl Default for DivergenceBounds {
    fn default() -> Self {
        Self {
            max_speed_rad_s: 1.0e4,
            max_angle_rad: 1.0e4,
        }
    }
}

/// Settings of a run that do not depend on the joint count.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoopSettings {
    /// Simulation step `h` (s).
    pub step_s: f64,
    /// Integrator.
    pub integrator: Integrator,
    /// Control period in steps; 0 = continuous.
    pub control_period_steps: u64,
    /// Divergence bounds.
    pub bounds: DivergenceBounds,
}

/// A running simulation of robot `R` with `N` joints.
#[derive(Clone, Debug)]
pub struct Simulation<R: Robot<N>, const N: usize> {
    robot: R,
    friction: Vector<N>,
    /// `B = 0` (its terms are skipped: `x ± 0·y` is `x`).
    frictionless: bool,
    controller: Controller<N>,
    /// The controller has a sliding surface (its registry entry names one): the metrics
    /// record `S` (a field, so that the others pay one test a step).
    has_surface: bool,
    pending: Option<Controller<N>>,
    reference: Reference<N>,
    settings: LoopSettings,
    torque_limit: Option<Vector<N>>,
    state: State<N>,
    step: u64,
    held_cmd: Vector<N>,
    /// The step whose control update (held command, noise) has run.
    updated_step: Option<u64>,
    dopri: Dopri5State,
    metrics: MetricsAccumulator<N>,
    /// Steps at which a new controller took effect.
    retunes: Vec<u64>,
    /// The simulated arm when it differs from the controller's model (`[plant]`).
    plant: Option<R>,
    /// External joint torque (`[disturbance]`).
    disturbance: Option<Disturbance<N>>,
    /// The disturbance noise of the current step.
    held_noise: Vector<N>,
    /// Measurement noise (`[sensor_noise]`).
    sensor: Option<SensorNoise<N>>,
    /// The measurement offsets `(n_q, n_q̇)` of the current control update.
    held_offsets: (Vector<N>, Vector<N>),
    /// Evaluate `V̇` at every step for the metrics' time with `V̇ > 0` (off by default: it
    /// costs a Lyapunov evaluation a step, 10–20 % for seed 000's laws and about 10× for
    /// seed 003's, whose `V` holds an integral).
    lyapunov_metric: bool,
}

impl<R: Robot<N>, const N: usize> Simulation<R, N> {
    /// A simulation starting at `initial` at t = 0.
    pub fn new(
        robot: R,
        controller: Controller<N>,
        reference: Reference<N>,
        initial: State<N>,
        settings: LoopSettings,
        torque_limit: Option<Vector<N>>,
        metrics: MetricsAccumulator<N>,
    ) -> Self {
        let friction = robot.friction();
        let metrics = metrics.with_joints(robot.joints());
        Self {
            robot,
            friction,
            frictionless: friction.iter().all(|b| *b == 0.0),
            has_surface: controller.kind().spec().surface_slope.is_some(),
            controller,
            pending: None,
            reference,
            settings,
            torque_limit,
            state: initial,
            step: 0,
            held_cmd: Vector::<N>::zeros(),
            updated_step: None,
            dopri: Dopri5State::new(settings.step_s),
            metrics,
            retunes: Vec::new(),
            plant: None,
            disturbance: None,
            held_noise: Vector::<N>::zeros(),
            sensor: None,
            held_offsets: (Vector::<N>::zeros(), Vector::<N>::zeros()),
            lyapunov_metric: false,
        }
    }

    /// What of this simulation the batch engine cannot run (`None`: all of it).
    pub(crate) fn batch_unsupported(&self) -> Option<&'static str> {
        if self.sensor.is_some() {
            Some("[sensor_noise]")
        } else if self.pending.is_some() || !self.retunes.is_empty() {
            Some("a retuned controller")
        } else {
            None
        }
    }

    /// Counts the time with `V̇ > 0` in the metrics (a Lyapunov evaluation every step).
    pub fn track_lyapunov(&mut self, on: bool) {
        self.lyapunov_metric = on;
    }

    /// The same simulation with a simulated arm that differs from the controller's model.
    pub fn with_plant(mut self, plant: R) -> Self {
        self.plant = Some(plant);
        self
    }

    /// The same simulation with an external joint torque.
    pub fn with_disturbance(mut self, disturbance: Disturbance<N>) -> Self {
        self.held_noise = disturbance.noise(self.step);
        self.disturbance = Some(disturbance);
        self
    }

    /// The same simulation with noisy measurements.
    pub fn with_sensor_noise(mut self, noise: SensorNoise<N>) -> Self {
        self.held_offsets = noise.offsets(self.step);
        self.sensor = Some(noise);
        self
    }

    /// The simulated arm where `[plant]` makes it differ from the model.
    pub(crate) fn distinct_plant(&self) -> Option<&R> {
        self.plant.as_ref()
    }

    /// The external joint torque (`[disturbance]`), if any.
    pub(crate) fn disturbance(&self) -> Option<&Disturbance<N>> {
        self.disturbance.as_ref()
    }

    /// The simulated arm (the model itself unless `[plant]` changes it).
    pub fn plant(&self) -> &R {
        self.plant.as_ref().unwrap_or(&self.robot)
    }

    /// The robot model.
    pub fn robot(&self) -> &R {
        &self.robot
    }

    /// The arm's number of joints (`≤ N`: see [`Robot`]).
    pub fn joints(&self) -> usize {
        self.robot.joints()
    }

    /// The controller in effect.
    pub fn controller(&self) -> &Controller<N> {
        &self.controller
    }

    /// The reference.
    pub fn reference(&self) -> &Reference<N> {
        &self.reference
    }

    /// Loop settings.
    pub fn settings(&self) -> &LoopSettings {
        &self.settings
    }

    /// Current state.
    pub fn state(&self) -> &State<N> {
        &self.state
    }

    /// An unstarted simulation's start `(q, q̇)` (as long as the joints; the law's own state
    /// zero), as the batch engine's lanes take it.
    #[cfg(any(test, target_arch = "wasm32"))]
    pub(crate) fn set_start(&mut self, q: &[f64], dq: &[f64]) {
        self.state = State {
            q: Vector::<N>::from_fn(|i, _| q.get(i).copied().unwrap_or(0.0)),
            dq: Vector::<N>::from_fn(|i, _| dq.get(i).copied().unwrap_or(0.0)),
            z: Vector::<N>::zeros(),
        };
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// Current time (s), `steps · h` (no accumulated rounding).
    pub fn time_s(&self) -> f64 {
        self.step as f64 * self.settings.step_s
    }

    /// Torque limits in force, if any.
    pub fn torque_limit(&self) -> Option<&Vector<N>> {
        self.torque_limit.as_ref()
    }

    /// Streaming metrics so far.
    pub fn metrics(&self) -> &MetricsAccumulator<N> {
        &self.metrics
    }

    /// Steps at which a retuned controller took effect.
    pub fn retunes(&self) -> &[u64] {
        &self.retunes
    }

    /// Asks for a new controller; it takes effect at the next control sample (the next step
    /// for continuous control).
    pub fn set_controller(&mut self, controller: Controller<N>) {
        self.pending = Some(controller);
    }

    /// Sets the per-joint reaching tolerance of the metrics (a retuned sliding law's `k`).
    pub fn set_reach_tolerance(&mut self, tol: [f64; N]) {
        self.metrics = self.metrics.clone().with_reach_tolerance(tol);
    }

    /// Changes the torque limits at once.
    pub fn set_torque_limit(&mut self, limit: Option<Vector<N>>) {
        self.torque_limit = limit;
    }

    /// What the law reads at `(t_s, x)`.
    #[inline(always)]
    fn input<'a>(
        &'a self,
        t_s: f64,
        x: &'a State<N>,
        reference: &'a ReferenceSample<N>,
        dynamics: &'a Dynamics<N>,
    ) -> ControlInput<'a, N> {
        self.input_as::<false>(t_s, x, reference, dynamics)
    }

    /// [`Self::input`]; `PLAIN` (see [`Self::is_plain`]) knows the arm frictionless.
    #[inline(always)]
    fn input_as<'a, const PLAIN: bool>(
        &'a self,
        t_s: f64,
        x: &'a State<N>,
        reference: &'a ReferenceSample<N>,
        dynamics: &'a Dynamics<N>,
    ) -> ControlInput<'a, N> {
        ControlInput {
            t_s,
            q: &x.q,
            dq: &x.dq,
            z: &x.z,
            reference,
            dynamics,
            friction: (!PLAIN && !self.frictionless).then_some(&self.friction),
            mdot: None,
        }
    }

    /// The command of `law` (the controller, or its variant once dispatched) at `(t_s, x)`.
    #[inline(always)]
    fn command<L: ControlLaw<N>>(
        &self,
        law: &L,
        t_s: f64,
        x: &State<N>,
        reference: &ReferenceSample<N>,
        dynamics: &Dynamics<N>,
    ) -> Vector<N> {
        self.input(t_s, x, reference, dynamics).torque(law)
    }

    /// The controller's command at the true state `x`: it sees `x` plus the held measurement
    /// offsets when sensor noise is on (and evaluates its model there). `PLAIN` (see
    /// [`Self::is_plain`]) knows there is no sensor noise.
    #[inline(always)]
    fn measured_command<L: ControlLaw<N>, const PLAIN: bool>(
        &self,
        law: &L,
        t_s: f64,
        x: &State<N>,
        reference: &ReferenceSample<N>,
        dynamics: &Dynamics<N>,
    ) -> Vector<N> {
        if PLAIN || self.sensor.is_none() {
            return self
                .input_as::<PLAIN>(t_s, x, reference, dynamics)
                .torque(law);
        }
        let seen = State {
            q: x.q + self.held_offsets.0,
            dq: x.dq + self.held_offsets.1,
            z: x.z,
        };
        let model = self.robot.dynamics(&seen.q, &seen.dq);
        self.command(law, t_s, &seen, reference, &model)
    }

    /// The rate of the law's own state at the true state `x`, seen as
    /// [`Self::measured_command`] sees it (with the measurement offsets under sensor noise).
    #[inline(always)]
    fn measured_state_rate<L: ControlLaw<N>, const PLAIN: bool>(
        &self,
        law: &L,
        t_s: f64,
        x: &State<N>,
        reference: &ReferenceSample<N>,
        dynamics: &Dynamics<N>,
    ) -> Vector<N> {
        if PLAIN || self.sensor.is_none() {
            return self
                .input_as::<PLAIN>(t_s, x, reference, dynamics)
                .state_rate(law);
        }
        let seen = State {
            q: x.q + self.held_offsets.0,
            dq: x.dq + self.held_offsets.1,
            z: x.z,
        };
        let model = self.robot.dynamics(&seen.q, &seen.dq);
        self.input(t_s, &seen, reference, &model).state_rate(law)
    }

    /// The plant's acceleration under the applied torque (and the disturbance), with the
    /// simulated arm's terms (`model` when the arm is the model). `PLAIN` knows the plant is
    /// the model, frictionless and undisturbed.
    #[inline(always)]
    fn plant_acceleration<const PLAIN: bool>(
        &self,
        t_s: f64,
        x: &State<N>,
        tau: &Vector<N>,
        model: &Dynamics<N>,
    ) -> Option<Vector<N>> {
        if PLAIN {
            return self.robot.solve_inertia(
                &model.inertia,
                &(tau - model.velocity_product - model.gravity),
            );
        }
        // Two calls, not one on a reference chosen at run time: a pointer to either the
        // model's terms or the plant's would keep both in memory (not registers) in every stage.
        match &self.plant {
            None => self.acceleration_with(t_s, x, tau, model),
            Some(p) => self.acceleration_with(t_s, x, tau, &p.dynamics(&x.q, &x.dq)),
        }
    }

    /// `M⁻¹ (τ − C q̇ − g − B q̇ + τ_d)` with the terms `d`.
    #[inline(always)]
    fn acceleration_with(
        &self,
        t_s: f64,
        x: &State<N>,
        tau: &Vector<N>,
        d: &Dynamics<N>,
    ) -> Option<Vector<N>> {
        let mut rhs = tau - d.velocity_product - d.gravity;
        if !self.frictionless {
            rhs -= self.friction.component_mul(&x.dq);
        }
        if let Some(dist) = &self.disturbance {
            rhs += dist.at(t_s, &self.held_noise);
        }
        self.robot.solve_inertia(&d.inertia, &rhs)
    }

    /// The control input seen at an evaluation.
    #[inline]
    fn input_at<'a>(&'a self, e: &'a Evaluation<N>) -> ControlInput<'a, N> {
        self.input(e.t_s, &e.state, &e.reference, &e.dynamics)
    }

    /// [`Self::input_at`] for `V` and `V̇`: with the model's own `Ṁ` when its `C` is not
    /// Christoffel's (there `Ṁ = C + Cᵀ` fails and `V̇` must show the energy drift).
    fn lyapunov_input_at<'a>(&'a self, e: &'a Evaluation<N>) -> ControlInput<'a, N> {
        let mut input = self.input_at(e);
        if !self.robot.coriolis_is_christoffel() {
            input.mdot = Some(crate::robot::inertia_rate(
                &self.robot.inertia_partials(&e.state.q),
                &e.state.dq,
            ));
        }
        input
    }

    /// The applied torque: the command saturated, and none on the coordinates at rest
    /// ([`Robot::hold_rest`], nothing to do for the seed arms).
    #[inline]
    fn saturate(&self, cmd: &Vector<N>) -> Vector<N> {
        let mut tau = match &self.torque_limit {
            None => *cmd,
            Some(l) => Vector::<N>::from_fn(|i, _| cmd[i].clamp(-l[i], l[i])),
        };
        self.robot.hold_rest(&mut tau);
        tau
    }

    #[inline]
    fn is_sampled(&self) -> bool {
        self.settings.control_period_steps > 0
    }

    /// Plant and (for continuous control) controller at `(t, x)`.
    #[inline(always)]
    fn evaluate_at(&self, t_s: f64, x: &State<N>) -> Result<Evaluation<N>, SimError> {
        self.evaluate_with::<_, false>(&self.controller, &self.robot.prepared(), t_s, x)
    }

    /// [`Self::evaluate_at`] with the law given (`law` is `self.controller` or its variant).
    #[inline(always)]
    fn evaluate_with<L: ControlLaw<N>, const PLAIN: bool>(
        &self,
        law: &L,
        model: &impl Fn(&Vector<N>, &Vector<N>) -> Dynamics<N>,
        t_s: f64,
        x: &State<N>,
    ) -> Result<Evaluation<N>, SimError> {
        let dynamics = model(&x.q, &x.dq);
        let reference = self.reference.sample(t_s);
        let tau_cmd = if !PLAIN && self.is_sampled() {
            self.held_cmd
        } else {
            self.measured_command::<L, PLAIN>(law, t_s, x, &reference, &dynamics)
        };
        let tau = self.saturate(&tau_cmd);
        let ddq = self
            .plant_acceleration::<PLAIN>(t_s, x, &tau, &dynamics)
            .ok_or(SimError::SingularInertia { t_s })?;
        Ok(Evaluation {
            t_s,
            state: *x,
            reference,
            tau_cmd,
            tau,
            ddq,
            dynamics,
        })
    }

    /// RK4's first stage from the step's evaluation `e0`: `(q̇, q̈)` and, for a law with state
    /// of its own, its rate there (the record keeps no `ż`: the other laws pay nothing for it).
    #[inline(always)]
    pub(super) fn first_stage<L: ControlLaw<N>, const PLAIN: bool>(
        &self,
        law: &L,
        e0: &Evaluation<N>,
    ) -> Derivative<N> {
        let dz = if L::STATEFUL {
            self.measured_state_rate::<L, PLAIN>(
                law,
                e0.t_s,
                &e0.state,
                &e0.reference,
                &e0.dynamics,
            )
        } else {
            Vector::<N>::zeros()
        };
        Derivative {
            dq: e0.state.dq,
            ddq: e0.ddq,
            dz,
        }
    }

    /// An integrator stage: only the acceleration, none of the record an [`Evaluation`]
    /// keeps (the same arithmetic as [`Self::evaluate_with`]), with the reference at `t_s`
    /// given (sampled here when `None`; not read under sampled control, whose stages hold the
    /// command). Fails with the time at which the inertia was singular.
    #[inline(always)]
    fn derivative_seeing<L: ControlLaw<N>, const PLAIN: bool>(
        &self,
        law: &L,
        model: &impl Fn(&Vector<N>, &Vector<N>) -> Dynamics<N>,
        t_s: f64,
        x: &State<N>,
        reference: Option<&ReferenceSample<N>>,
    ) -> Result<Derivative<N>, Singular> {
        let dynamics = model(&x.q, &x.dq);
        let sampled = !PLAIN && self.is_sampled();
        let sample = |r: Option<&ReferenceSample<N>>| match r {
            Some(r) => *r,
            None => self.reference.sample(t_s),
        };
        let (tau_cmd, dz) = if sampled {
            let dz = if L::STATEFUL {
                self.measured_state_rate::<L, PLAIN>(law, t_s, x, &sample(reference), &dynamics)
            } else {
                Vector::<N>::zeros()
            };
            (self.held_cmd, dz)
        } else {
            let reference = sample(reference);
            let tau_cmd = self.measured_command::<L, PLAIN>(law, t_s, x, &reference, &dynamics);
            let dz = if L::STATEFUL {
                self.measured_state_rate::<L, PLAIN>(law, t_s, x, &reference, &dynamics)
            } else {
                Vector::<N>::zeros()
            };
            (tau_cmd, dz)
        };
        let tau = self.saturate(&tau_cmd);
        let ddq = self
            .plant_acceleration::<PLAIN>(t_s, x, &tau, &dynamics)
            .ok_or(Singular(t_s))?;
        Ok(Derivative { dq: x.dq, ddq, dz })
    }

    /// Applies a pending controller and refreshes the held torque when a control sample
    /// falls on the current step.
    #[inline]
    fn control_update(&mut self) {
        self.updated_step = Some(self.step);
        if let Some(d) = &self.disturbance {
            self.held_noise = d.noise(self.step);
        }
        let period = self.settings.control_period_steps;
        let at_sample = period == 0 || self.step.is_multiple_of(period);
        if !at_sample {
            return;
        }
        if let Some(n) = &self.sensor {
            self.held_offsets = n.offsets(self.step);
        }
        if self.pending.is_some() {
            if let Some(c) = self.pending.take() {
                // A retune keeps the law's own state (no bump); another law starts from zero.
                if c.kind() != self.controller.kind() {
                    self.state.z = Vector::<N>::zeros();
                }
                self.has_surface = c.kind().spec().surface_slope.is_some();
                self.controller = c;
                self.retunes.push(self.step);
            }
        }
        if period > 0 {
            let t_s = self.time_s();
            let x = self.state;
            let dynamics = self.robot.dynamics(&x.q, &x.dq);
            let reference = self.reference.sample(t_s);
            self.held_cmd =
                self.measured_command::<_, false>(&self.controller, t_s, &x, &reference, &dynamics);
        }
    }

    /// The closed loop at the current state (the output row for now): the row the next step
    /// will start from, its control update (a new zero-order-hold sample, noise) included.
    pub fn evaluate(&self) -> Result<Evaluation<N>, SimError> {
        let nothing_pending = self.settings.control_period_steps == 0
            && self.disturbance.is_none()
            && self.sensor.is_none()
            && self.pending.is_none();
        if nothing_pending || self.updated_step == Some(self.step) {
            return self.evaluate_at(self.time_s(), &self.state);
        }
        let mut next = self.clone();
        next.control_update();
        next.evaluate_at(next.time_s(), &next.state)
    }

    /// `V`, `V̇` (if the law defines them) and the sliding variable at an evaluation.
    pub fn lyapunov(&self, e: &Evaluation<N>) -> (Option<Lyapunov>, Option<Vector<N>>) {
        let input = self.lyapunov_input_at(e);
        (
            self.controller.lyapunov(&input, &e.ddq),
            self.controller.sliding_surface(&input),
        )
    }

    /// The law's `V` at the true state `x` and the current time (its level sets on the phase
    /// plane); `None` when the law defines none.
    pub fn lyapunov_value_at(&self, x: &State<N>) -> Option<f64> {
        let t_s = self.time_s();
        let dynamics = self.robot.dynamics(&x.q, &x.dq);
        let reference = self.reference.sample(t_s);
        // V does not depend on the acceleration (only V̇ does).
        self.controller
            .lyapunov(
                &self.input(t_s, x, &reference, &dynamics),
                &Vector::<N>::zeros(),
            )
            .map(|l| l.v)
    }

    /// The fastest closed-loop pole at the current state (controller evaluated continuously).
    pub fn stiffness(&self) -> Option<StiffnessEstimate> {
        let t_s = self.time_s();
        stiffness::estimate(&self.state, self.joints(), |x| {
            self.continuous_field(t_s, x)
        })
    }

    /// Closed-loop vector field with the controller evaluated continuously (used by the
    /// stiffness estimate).
    pub(crate) fn continuous_field(&self, t_s: f64, x: &State<N>) -> Option<Derivative<N>> {
        let dynamics = self.robot.dynamics(&x.q, &x.dq);
        let reference = self.reference.sample(t_s);
        let cmd = self.command(&self.controller, t_s, x, &reference, &dynamics);
        let tau = self.saturate(&cmd);
        self.plant_acceleration::<false>(t_s, x, &tau, &dynamics)
            .map(|ddq| Derivative::new(x.dq, ddq))
    }
}
