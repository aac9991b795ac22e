//! The step loop of [`Simulation`]: one step, many steps (with the law dispatched once for
//! all of them, and the plain RK4 loop), the integrator stages and the divergence checks.

use super::{DivergenceBounds, Evaluation, Simulation};
use crate::control::{dispatch, ControlLaw, Controller};
use crate::error::SimError;
use crate::integrate::{
    dopri5_step, rk4_step, Derivative, Dopri5Failure, Dopri5State, Field, Integrator, State,
};
use crate::linalg::{finite, Vector};
use crate::reference::ReferenceSample;
use crate::robot::{Dynamics, Robot};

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
    const MOVES_Z: bool = L::STATEFUL;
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
pub(super) struct Singular(pub(super) f64);

impl Singular {
    fn error(self) -> SimError {
        SimError::SingularInertia { t_s: self.0 }
    }
}

impl<R: Robot<N>, const N: usize> Simulation<R, N> {
    /// Takes one step of size `h`; returns the evaluation at the state the step started from.
    pub fn step(&mut self) -> Result<Evaluation<N>, SimError> {
        self.control_update();
        // The law is dispatched once a step, not in every stage: each variant gets its own
        // copy of the stages with the law inlined.
        let (e0, next, dopri) = if R::INLINE_LAW {
            dispatch!(&self.controller, law => self.advance::<_, false>(law))?
        } else {
            self.advance::<Controller<N>, false>(&self.controller)?
        };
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
        if R::INLINE_LAW {
            dispatch!(&controller, law => self.steps_with(law, n))
        } else {
            self.steps_with(&controller, n)
        }
    }

    /// `n` steps with `law`, which is the controller in effect (no retune is pending, and
    /// none can be asked for while this runs).
    fn steps_with<L: ControlLaw<N>>(&mut self, law: &L, n: u64) -> Result<(), SimError> {
        if R::INLINE_LAW && self.is_plain() && self.settings.integrator == Integrator::Rk4 {
            self.plain_rk4_steps(law, n)
        } else if cfg!(target_arch = "wasm32") || !R::INLINE_LAW {
            // The web build keeps two copies of the step per law, not three or four (the
            // general one is `step`'s): each costs about 100 kB of gzipped wasm. A plain run
            // under DOPRI5 takes the general step there. An arm whose stages are its dynamics
            // (`Robot::INLINE_LAW` false, a tree) takes only the general step everywhere: the
            // plain copies save a few branches a stage, nothing beside the tree algorithms.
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
                let k1 = this.first_stage::<L, true>(law, &e0);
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
                let (surface, vdot) = this.metric_inputs_with(law, &e0);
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
        let k1 = self.first_stage::<L, PLAIN>(law, &e0);
        let mut dopri = self.dopri;
        let next = match self.settings.integrator {
            // A law that does not read `C` on an arm that can leave it out: the later stages
            // without it (the row's evaluation above has it).
            Integrator::Rk4 if !R::INLINE_LAW && !law.reads_coriolis() => rk4_step(
                t,
                &x,
                &k1,
                h,
                Stages::<_, _, _, N, PLAIN>::new(self, law, &self.robot.prepared_lean()),
            )
            .map_err(Singular::error)?,
            Integrator::Rk4 => rk4_step(
                t,
                &x,
                &k1,
                h,
                Stages::<_, _, _, N, PLAIN>::new(self, law, &model),
            )
            .map_err(Singular::error)?,
            Integrator::Dopri5 { rtol, atol } => {
                let r = dopri5_step(
                    t,
                    &x,
                    &k1,
                    h,
                    rtol,
                    atol,
                    &mut dopri,
                    L::STATEFUL,
                    |tt, s| self.derivative_seeing::<L, PLAIN>(law, &model, tt, s, None),
                );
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
        self.metric_inputs_with(&self.controller, e)
    }

    /// [`Self::metric_inputs`] with the law given: the controller, or its variant once
    /// dispatched (the plain loop's, whose surface is then inlined, not matched a step).
    #[inline(always)]
    fn metric_inputs_with<L: ControlLaw<N>>(
        &self,
        law: &L,
        e: &Evaluation<N>,
    ) -> (Option<Vector<N>>, Option<(f64, f64)>) {
        // Only the laws with a sliding surface record it (not a call per step for the others).
        let sliding = if self.has_surface {
            law.sliding_surface(&self.input_at(e))
        } else {
            None
        };
        let vdot = if self.lyapunov_metric {
            law.lyapunov(&self.lyapunov_input_at(e), &e.ddq)
                .map(|l| (l.v, l.vdot))
        } else {
            None
        };
        (sliding, vdot)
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
        let mut advice = match self.stiffness() {
            Some(est) => est.advice(self.settings.step_s, self.settings.control_period_steps, self.settings.integrator),
            None => "The closed-loop Jacobian could not be estimated at the last good state; reduce step_s \
                     or the gains."
                .to_string(),
        };
        if quantity == "torque" {
            // The law's own account of its non-finite command (a law written as text names
            // the sub-expression), at the state where the run stopped.
            let (t, x) = (self.time_s(), &self.state);
            let dynamics = self.robot.dynamics(&x.q, &x.dq);
            let reference = self.reference.sample(t);
            if let Some(why) = self
                .controller
                .explain_fault(&self.input(t, x, &reference, &dynamics))
            {
                advice = format!("{why}. {advice}");
            }
        }
        SimError::Diverged {
            t_s,
            step: self.step,
            joint: joint + 1,
            quantity,
            value,
            advice,
        }
    }
}

/// Why a plain run's loop stopped early (the error is built once its state is written back).
enum Failure {
    Error(SimError),
    /// Diverged at this time: the joint, the quantity and its value.
    Diverged(f64, (usize, &'static str, f64)),
}

/// The first joint whose command is not finite (the cause: one joint's NaN torque makes
/// every coupled joint's acceleration NaN), else the first whose acceleration is not: the
/// joint, which of the two and its value.
#[inline(always)]
fn torque_fault<const N: usize>(e: &Evaluation<N>) -> Option<(usize, &'static str, f64)> {
    if (0..N).all(|i| finite(e.tau_cmd[i]) && finite(e.ddq[i])) {
        return None;
    }
    fault_of(e)
}

#[cold]
#[inline(never)]
fn fault_of<const N: usize>(e: &Evaluation<N>) -> Option<(usize, &'static str, f64)> {
    if let Some(i) = (0..N).find(|&i| !finite(e.tau_cmd[i])) {
        return Some((i, "torque", e.tau_cmd[i]));
    }
    let i = (0..N).find(|&i| !finite(e.ddq[i]))?;
    Some((i, "acceleration", e.ddq[i]))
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
