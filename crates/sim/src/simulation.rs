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
use crate::integrate::{
    dopri5_step, rk4_step, Derivative, Dopri5Failure, Dopri5State, Field, Integrator, State,
};
use crate::linalg::{finite, solve_spd, Vector};
use crate::metrics::MetricsAccumulator;
use crate::perturb::{Disturbance, SensorNoise};
pub use crate::record::Evaluation;
use crate::reference::{Reference, ReferenceSample};
use crate::robot::{Dynamics, Robot};
use crate::stiffness::{self, StiffnessEstimate};

/// The loop's vector field for RK4: its stages inline into the step (a closure of this
/// size is called, not inlined, three times a step).
struct Stages<'a, R: Robot<N>, L, M, const N: usize, const PLAIN: bool> {
    sim: &'a Simulation<R, N>,
    law: &'a L,
    model: &'a M,
    /// The reference sample of the last stage: RK4's second and third stages are at the
    /// same `t + h/2`, so the reference (sines, or the tip circle's inverse kinematics, for
    /// some kinds) is sampled three times a step, not four.
    last: ReferenceSample<N>,
}

impl<'a, R: Robot<N>, L, M, const N: usize, const PLAIN: bool> Stages<'a, R, L, M, N, PLAIN> {
    #[inline(always)]
    fn new(sim: &'a Simulation<R, N>, law: &'a L, model: &'a M) -> Self {
        Self {
            sim,
            law,
            model,
            last: ReferenceSample::zeros(),
        }
    }
}

impl<R, L, M, const N: usize, const PLAIN: bool> Field<N> for Stages<'_, R, L, M, N, PLAIN>
where
    R: Robot<N>,
    L: ControlLaw<N>,
    M: Fn(&Vector<N>, &Vector<N>) -> Dynamics<N>,
{
    type Error = Singular;
    #[inline(always)]
    fn at(&mut self, t_s: f64, x: &State<N>) -> Result<Derivative<N>, Singular> {
        let sim = self.sim;
        if !PLAIN && sim.is_sampled() {
            return sim.derivative_seeing::<L, PLAIN>(self.law, self.model, t_s, x, None);
        }
        self.last = sim.reference.sample(t_s);
        sim.derivative_seeing::<L, PLAIN>(self.law, self.model, t_s, x, Some(&self.last))
    }
    #[inline(always)]
    fn at_same_time(&mut self, t_s: f64, x: &State<N>) -> Result<Derivative<N>, Singular> {
        let sim = self.sim;
        if !PLAIN && sim.is_sampled() {
            return sim.derivative_seeing::<L, PLAIN>(self.law, self.model, t_s, x, None);
        }
        sim.derivative_seeing::<L, PLAIN>(self.law, self.model, t_s, x, Some(&self.last))
    }
}

/// An integrator stage found the inertia singular at this time (s).
#[derive(Clone, Copy, Debug)]
struct Singular(f64);

impl Singular {
    fn error(self) -> SimError {
        SimError::SingularInertia { t_s: self.0 }
    }
}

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
        Self {
            robot,
            friction,
            frictionless: friction.iter().all(|b| *b == 0.0),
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
        if self.plant.is_some() {
            Some("a [plant] that differs from the model")
        } else if self.disturbance.is_some() {
            Some("a [disturbance]")
        } else if self.sensor.is_some() {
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

    /// The simulated arm (the model itself unless `[plant]` changes it).
    pub fn plant(&self) -> &R {
        self.plant.as_ref().unwrap_or(&self.robot)
    }

    /// The robot model.
    pub fn robot(&self) -> &R {
        &self.robot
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
        law.torque(&self.input(t_s, x, reference, dynamics))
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
            return law.torque(&self.input_as::<PLAIN>(t_s, x, reference, dynamics));
        }
        let seen = State {
            q: x.q + self.held_offsets.0,
            dq: x.dq + self.held_offsets.1,
        };
        let model = self.robot.dynamics(&seen.q, &seen.dq);
        self.command(law, t_s, &seen, reference, &model)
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
            return solve_spd(
                &model.inertia,
                &(tau - model.coriolis * x.dq - model.gravity),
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
        let mut rhs = tau - d.coriolis * x.dq - d.gravity;
        if !self.frictionless {
            rhs -= self.friction.component_mul(&x.dq);
        }
        if let Some(dist) = &self.disturbance {
            rhs += dist.at(t_s, &self.held_noise);
        }
        solve_spd(&d.inertia, &rhs)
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

    #[inline]
    fn saturate(&self, cmd: &Vector<N>) -> Vector<N> {
        match &self.torque_limit {
            None => *cmd,
            Some(l) => Vector::<N>::from_fn(|i, _| cmd[i].clamp(-l[i], l[i])),
        }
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
        let tau_cmd = if !PLAIN && self.is_sampled() {
            self.held_cmd
        } else {
            let reference = match reference {
                Some(r) => *r,
                None => self.reference.sample(t_s),
            };
            self.measured_command::<L, PLAIN>(law, t_s, x, &reference, &dynamics)
        };
        let tau = self.saturate(&tau_cmd);
        let ddq = self
            .plant_acceleration::<PLAIN>(t_s, x, &tau, &dynamics)
            .ok_or(Singular(t_s))?;
        Ok(Derivative { dq: x.dq, ddq })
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

    /// Takes one step of size `h`; returns the evaluation at the state the step started from.
    pub fn step(&mut self) -> Result<Evaluation<N>, SimError> {
        self.control_update();
        // The law is dispatched once a step, not in every stage: each variant gets its own
        // copy of the stages with the law inlined.
        let (e0, next, dopri) = match &self.controller {
            Controller::LyapunovCosh(law) => self.advance::<_, false>(law),
            Controller::LyapunovLogCosh(law) => self.advance::<_, false>(law),
            Controller::LyapunovQuadratic(law) => self.advance::<_, false>(law),
            Controller::Sliding(law) => self.advance::<_, false>(law),
            Controller::BoundedFamily(law) => self.advance::<_, false>(law),
            Controller::PdGravity(law) => self.advance::<_, false>(law),
            Controller::ComputedTorque(law) => self.advance::<_, false>(law),
        }?;
        self.commit(&e0, next, dopri)?;
        Ok(e0)
    }

    /// Takes `n` steps, exactly as `n` calls of [`Self::step`] do, with the law dispatched
    /// once for all of them (a gain change asked for before the call takes effect at its
    /// first control sample, as it would step by step).
    pub fn step_many(&mut self, n: u64) -> Result<(), SimError> {
        if self.pending.is_some() {
            // A retune is due: the general path applies it at the right sample.
            for _ in 0..n {
                self.step()?;
            }
            return Ok(());
        }
        let controller = self.controller.clone();
        match &controller {
            Controller::LyapunovCosh(law) => self.steps_with(law, n),
            Controller::LyapunovLogCosh(law) => self.steps_with(law, n),
            Controller::LyapunovQuadratic(law) => self.steps_with(law, n),
            Controller::Sliding(law) => self.steps_with(law, n),
            Controller::BoundedFamily(law) => self.steps_with(law, n),
            Controller::PdGravity(law) => self.steps_with(law, n),
            Controller::ComputedTorque(law) => self.steps_with(law, n),
        }
    }

    /// `n` steps with `law`, which is the controller in effect (no retune is pending, and
    /// none can be asked for while this runs).
    fn steps_with<L: ControlLaw<N>>(&mut self, law: &L, n: u64) -> Result<(), SimError> {
        if self.is_plain() && self.settings.integrator == Integrator::Rk4 {
            self.plain_rk4_steps(law, n)
        } else if cfg!(target_arch = "wasm32") {
            // The web build keeps two copies of the step per law, not three or four (the
            // general one is `step`'s): each costs about 100 kB of gzipped wasm. A plain run
            // under DOPRI5 takes the general step there.
            for _ in 0..n {
                self.step()?;
            }
            Ok(())
        } else if self.is_plain() {
            self.steps_as::<L, true>(law, n)
        } else {
            self.steps_as::<L, false>(law, n)
        }
    }

    /// A run with none of the loop's options that act inside a step: continuous control,
    /// the plant is the model, no friction, no disturbance, no sensor noise. Its steps take
    /// a copy of the loop without those branches (`PLAIN`); the arithmetic is the same.
    fn is_plain(&self) -> bool {
        self.plant.is_none()
            && self.disturbance.is_none()
            && self.sensor.is_none()
            && !self.is_sampled()
            && self.frictionless
    }

    /// [`Self::steps_as`] for a plain run under RK4 (the bench's and most runs' case): the
    /// same steps, the same arithmetic and the same record, with the state, the step count
    /// and the metrics held in locals for the whole call and written back once at its end
    /// (or where a step fails, as [`Self::step`] leaves them), so that they stay in
    /// registers and the stack rather than going through `self` every step.
    ///
    /// Its loop body repeats the RK4 half of [`Self::advance`] (the evaluation, its torque
    /// check, the four stages) on purpose. One function shared by both loops, returning the
    /// evaluation and the next state through a `Result`, was measured at 1–8 % more
    /// instructions a step on every law (callgrind, `examples/steps_per_law`, 44,000 steps,
    /// 2026-12-20: law (23) 1,566 against 1,513, PD 1,359 against 1,288, sliding 1,613 against
    /// 1,510), with its error type a `SimError` or a small `Copy` enum alike. So the two stay
    /// apart, and `step_many_is_n_steps_bit_for_bit` holds them to the same bits.
    fn plain_rk4_steps<L: ControlLaw<N>>(&mut self, law: &L, n: u64) -> Result<(), SimError> {
        if n == 0 {
            return Ok(());
        }
        let h = self.settings.step_s;
        let bounds = self.settings.bounds;
        let limit = self.torque_limit;
        let mut metrics = self.metrics.clone();
        let mut x = self.state;
        let mut step = self.step;
        let end = step + n;
        let mut failure = None;
        {
            let this = &*self;
            let model = this.robot.prepared();
            while step < end {
                let t = step as f64 * h;
                let e0 = match this.evaluate_with::<L, true>(law, &model, t, &x) {
                    Ok(e) => e,
                    Err(err) => {
                        failure = Some(Failure::Error(err));
                        break;
                    }
                };
                if let Some(f) = torque_fault(&e0) {
                    failure = Some(Failure::Diverged(t, f));
                    break;
                }
                let k1 = Derivative {
                    dq: x.dq,
                    ddq: e0.ddq,
                };
                let next = match rk4_step(
                    t,
                    &x,
                    &k1,
                    h,
                    Stages::<_, _, _, N, true>::new(this, law, &model),
                ) {
                    Ok(next) => next,
                    Err(s) => {
                        failure = Some(Failure::Error(s.error()));
                        break;
                    }
                };
                let (surface, vdot) = this.metric_inputs(&e0);
                metrics.record(&e0, surface.as_ref(), vdot, limit.as_ref());
                if let Some(f) = state_fault(&next, &bounds) {
                    failure = Some(Failure::Diverged(t + h, f));
                    break;
                }
                x = next;
                step += 1;
            }
        }
        self.metrics = metrics;
        self.state = x;
        self.step = step;
        self.updated_step = Some(step.min(end - 1));
        match failure {
            None => Ok(()),
            Some(Failure::Error(err)) => Err(err),
            Some(Failure::Diverged(t_s, (joint, quantity, value))) => {
                Err(self.diverged(t_s, joint, quantity, value))
            }
        }
    }

    /// [`Self::steps_with`], `PLAIN` when [`Self::is_plain`].
    fn steps_as<L: ControlLaw<N>, const PLAIN: bool>(
        &mut self,
        law: &L,
        n: u64,
    ) -> Result<(), SimError> {
        for _ in 0..n {
            if !PLAIN {
                self.control_update();
            } else {
                self.updated_step = Some(self.step);
            }
            let (e0, next, dopri) = self.advance::<L, PLAIN>(law)?;
            self.commit(&e0, next, dopri)?;
        }
        Ok(())
    }

    /// Ends a step: the metrics of its first row, the state check, the new state.
    #[inline(always)]
    fn commit(
        &mut self,
        e0: &Evaluation<N>,
        next: State<N>,
        dopri: Dopri5State,
    ) -> Result<(), SimError> {
        self.dopri = dopri;
        self.record_metrics(e0);
        self.check_state(&next, self.time_s() + self.settings.step_s)?;
        self.state = next;
        self.step += 1;
        Ok(())
    }

    /// The step's integration: the evaluation at its start, the state it ends at and the
    /// step-size controller's state after it.
    #[inline(always)]
    fn advance<L: ControlLaw<N>, const PLAIN: bool>(
        &self,
        law: &L,
    ) -> Result<(Evaluation<N>, State<N>, Dopri5State), SimError> {
        let t = self.time_s();
        let h = self.settings.step_s;
        let x = self.state;
        // The model's constant products once a step, for all its stages.
        let model = self.robot.prepared();
        let e0 = self.evaluate_with::<L, PLAIN>(law, &model, t, &x)?;
        self.check_torque(&e0)?;
        let k1 = Derivative {
            dq: x.dq,
            ddq: e0.ddq,
        };
        let mut dopri = self.dopri;
        let next = match self.settings.integrator {
            Integrator::Rk4 => rk4_step(
                t,
                &x,
                &k1,
                h,
                Stages::<_, _, _, N, PLAIN>::new(self, law, &model),
            )
            .map_err(Singular::error)?,
            Integrator::Dopri5 { rtol, atol } => {
                let r = dopri5_step(t, &x, &k1, h, rtol, atol, &mut dopri, |tt, s| {
                    self.derivative_seeing::<L, PLAIN>(law, &model, tt, s, None)
                });
                match r {
                    Ok(s) => s,
                    Err(Dopri5Failure::Derivative(err)) => return Err(err.error()),
                    Err(Dopri5Failure::Underflow { t_s, substep_s }) => {
                        return Err(SimError::StepSizeUnderflow {
                            t_s,
                            min_step_s: substep_s,
                        })
                    }
                }
            }
        };
        Ok((e0, next, dopri))
    }

    #[inline(always)]
    fn record_metrics(&mut self, e: &Evaluation<N>) {
        let (sliding, vdot) = self.metric_inputs(e);
        self.metrics
            .record(e, sliding.as_ref(), vdot, self.torque_limit.as_ref());
    }

    /// What the metrics record beside an evaluation: the sliding variable (the sliding law)
    /// and `(V, V̇)` (when [`Self::track_lyapunov`] is on and the law defines them).
    #[inline(always)]
    fn metric_inputs(&self, e: &Evaluation<N>) -> (Option<Vector<N>>, Option<(f64, f64)>) {
        let sliding = self.controller_surface(e);
        let vdot = if self.lyapunov_metric {
            self.controller
                .lyapunov(&self.lyapunov_input_at(e), &e.ddq)
                .map(|l| (l.v, l.vdot))
        } else {
            None
        };
        (sliding, vdot)
    }

    #[inline]
    fn controller_surface(&self, e: &Evaluation<N>) -> Option<Vector<N>> {
        if !matches!(self.controller, Controller::Sliding(_)) {
            return None;
        }
        self.controller.sliding_surface(&self.input_at(e))
    }

    /// Records the final state into the metrics (call once after the last step).
    pub fn finish(&mut self) -> Result<Evaluation<N>, SimError> {
        self.control_update();
        let e = self.evaluate()?;
        self.record_metrics(&e);
        Ok(e)
    }

    fn check_torque(&self, e: &Evaluation<N>) -> Result<(), SimError> {
        match torque_fault(e) {
            Some((i, quantity, value)) => Err(self.diverged(e.t_s, i, quantity, value)),
            None => Ok(()),
        }
    }

    #[inline(always)]
    fn check_state(&self, next: &State<N>, t_next: f64) -> Result<(), SimError> {
        match state_fault(next, &self.settings.bounds) {
            Some((i, quantity, value)) => Err(self.diverged(t_next, i, quantity, value)),
            None => Ok(()),
        }
    }

    #[cold]
    #[inline(never)]
    fn diverged(&self, t_s: f64, joint: usize, quantity: &'static str, value: f64) -> SimError {
        let advice = match self.stiffness() {
            Some(est) => est.advice(self.settings.step_s, self.settings.control_period_steps, self.settings.integrator),
            None => "The closed-loop Jacobian could not be estimated at the last good state; reduce step_s \
                     or the gains."
                .to_string(),
        };
        SimError::Diverged {
            t_s,
            step: self.step,
            joint: joint + 1,
            quantity,
            value,
            advice,
        }
    }

    /// The fastest closed-loop pole at the current state (controller evaluated continuously).
    pub fn stiffness(&self) -> Option<StiffnessEstimate> {
        let t_s = self.time_s();
        stiffness::estimate(&self.state, |x| self.continuous_field(t_s, x))
    }

    /// Closed-loop vector field with the controller evaluated continuously (used by the
    /// stiffness estimate).
    pub(crate) fn continuous_field(&self, t_s: f64, x: &State<N>) -> Option<Derivative<N>> {
        let dynamics = self.robot.dynamics(&x.q, &x.dq);
        let reference = self.reference.sample(t_s);
        let cmd = self.command(&self.controller, t_s, x, &reference, &dynamics);
        let tau = self.saturate(&cmd);
        self.plant_acceleration::<false>(t_s, x, &tau, &dynamics)
            .map(|ddq| Derivative { dq: x.dq, ddq })
    }
}

/// Why a plain run's loop stopped early (the error is built once its state is written back).
enum Failure {
    Error(SimError),
    /// Diverged at this time: the joint, the quantity and its value.
    Diverged(f64, (usize, &'static str, f64)),
}

/// The first joint whose command or acceleration is not finite: the joint, which of the two
/// and its value.
#[inline(always)]
fn torque_fault<const N: usize>(e: &Evaluation<N>) -> Option<(usize, &'static str, f64)> {
    let i = (0..N).find(|&i| !finite(e.tau_cmd[i]) || !finite(e.ddq[i]))?;
    Some(if e.tau_cmd[i].is_finite() {
        (i, "acceleration", e.ddq[i])
    } else {
        (i, "torque", e.tau_cmd[i])
    })
}

/// The first joint whose angle or speed is not finite or past `bounds`.
#[inline(always)]
fn state_fault<const N: usize>(
    next: &State<N>,
    bounds: &DivergenceBounds,
) -> Option<(usize, &'static str, f64)> {
    for i in 0..N {
        let (p, v) = (next.q[i], next.dq[i]);
        if !(finite(p) && p.abs() <= bounds.max_angle_rad) {
            return Some((i, "position", p));
        }
        if !(finite(v) && v.abs() <= bounds.max_speed_rad_s) {
            return Some((i, "velocity", v));
        }
    }
    None
}
