//! The batch engine: many trajectories of one scenario, differing only in their initial
//! state, advanced together — [`LANES`] at a time in SIMD registers (structure of arrays,
//! one `f64` lane per trajectory).
//!
//! It runs what [`crate::Simulation`] runs — every closed-form robot and every control law
//! (their own code, written over [`crate::real::Real`], with the law's own state integrated
//! on lanes), RK4, continuous or sampled (zero-order hold) control, torque saturation,
//! divergence and singular-inertia checks per lane, and the settling metric — and every
//! lane's trajectory is the scalar engine's **bit for bit** (`tests/batch.rs`): the arms'
//! kernels repeat the scalar formulas' IEEE operations in the same order ([`kernels`]), and
//! `sin`/`cos` are musl's algorithm on lanes ([`lanes::sin_cos`]). A diverging lane stops
//! (its failure is kept) while the others go on.
//!
//! The lane loop is compiled once per arm, numerics and instruction set, with the law
//! matched in each stage ([`Controller`] as the law), not once per law too: brazo-sim's dev
//! build from scratch took 87 s with one copy where the 63 copies of a law each took most
//! of 256 s; the match costs 0.5–5 % more instructions a lane step on the seed-000 arm and
//! 14 % on seed 003's PD (callgrind, `brazo sweep --grid 4`, baseline code, 2026-12-21).
//!
//! [`Numerics::Fast`] (opt-in: `brazo sweep --numerics fast`) trades the bits for speed: one
//! argument reduction for every lane, its polynomials by fused multiply-adds, angle sums
//! by the addition formulas, and each RK4 stage's angles turned from the step's start by
//! the stage's small increment ([`lanes::rotate`]). Its lanes stay within 1e-12 of the scalar engine where
//! the flow contracts, and draw the same map on the benchmark sweep (`tests/batch.rs`); its
//! fused operations round once on every target ([`F::mul_add`]), so every instruction set
//! gives the same bits and sharded sweeps on different machines agree.
//!
//! A `[plant]` that differs from the model runs as in the scalar engine: the law computes
//! with the model's terms, the plant's own terms (the perturbed arm's, at the same angles)
//! give `q̈`. So does a `[disturbance]`: the same torque on every lane, computed once a stage
//! as the scalar engine computes it (its noise held through the step).
//!
//! What it does not run, [`Batch::new`] names, and callers fall back to the scalar engine:
//! the adaptive Dormand–Prince integrator (its step differs per lane) and `[sensor_noise]`.
//!
//! An arm on the tree algorithms (read from URDF, or `dynamics = "tree"`) runs on lanes
//! through brazo-rbd's code over the lane type ([`kernels::LaneRobot::TREE`]), each lane the
//! scalar tree's bit for bit; it is what its GPU form is traced from, but a CPU map takes the
//! scalar engine for it ([`Batch::faster_than_scalar`]).
//!
//! On x86-64 the lane loop is compiled three times — AVX-512, AVX2 + FMA (Rust does not
//! contract `a * b + c`: only the fast numerics' explicit `mul_add` fuses) and the
//! baseline — and the best one the CPU has is picked at run time; other targets use the
//! baseline.

pub mod gpu;
pub mod kernels;
pub mod lanes;
mod record;
mod tree;

use kernels::{lane_solve, tree_engine, Angles, LaneDynamics, LaneRobot, LaneTrig, V};
pub use lanes::LANES;
use lanes::{Mask, F};
use record::{outcomes, Failures, RefLanes, Settling};
use tree::TreeEngine;

use crate::control::{ControlLaw, Controller, LawInput};
use crate::integrate::Integrator;
use crate::linalg::Vector;
use crate::params::DefaultContext;
use crate::perturb::Disturbance;
use crate::real::{each as lanes, splat as splat_v};
use crate::reference::Reference;
use crate::robot::{Buap3, Cicese2, Planar2};
use crate::scenario::Scenario;
use crate::session::Session;
use crate::simulation::{DivergenceBounds, Simulation};

/// Why a scenario cannot run in the batch engine (run it with [`Session`] instead).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the batch engine does not run {0}")]
pub struct Unsupported(pub &'static str);

/// Where and why a lane stopped (the scalar engine's [`crate::SimError`] at that step).
#[derive(Clone, Debug, PartialEq)]
pub struct LaneFailure {
    /// Time (s) of the failing evaluation or state.
    pub t_s: f64,
    /// Step during which it failed.
    pub step: u64,
    /// Joint, from 1 (`None` for a singular inertia matrix).
    pub joint: Option<usize>,
    /// `"position"`, `"velocity"`, `"torque"`, `"acceleration"` or `"singular inertia"`.
    pub quantity: &'static str,
}

/// One trajectory's end.
#[derive(Clone, Debug, PartialEq)]
pub struct LaneOutcome {
    /// Final joint positions (rad); the last good state when the lane failed.
    pub q: Vec<f64>,
    /// Final joint velocities (rad/s).
    pub dq: Vec<f64>,
    /// Per joint, the settling time as [`crate::metrics::JointMetrics::settling_s`].
    pub settling_s: Vec<Option<f64>>,
    /// The divergence that stopped the lane, if any.
    pub failure: Option<LaneFailure>,
}

impl LaneOutcome {
    /// Only the first `dof` joints (a tree's lanes carry [`crate::robot::MAX_JOINTS`]).
    fn cut_to(&mut self, dof: usize) {
        self.q.truncate(dof);
        self.dq.truncate(dof);
        self.settling_s.truncate(dof);
    }

    /// Settled (every joint) and not diverged: the largest joint settling time.
    pub fn settled_s(&self) -> Option<f64> {
        if self.failure.is_some() {
            return None;
        }
        self.settling_s
            .iter()
            .try_fold(0.0_f64, |acc, s| s.map(|t| acc.max(t)))
    }
}

/// One scenario, ready to run many initial states together.
#[derive(Clone, Debug)]
pub struct Batch {
    inner: AnyEngine,
    dof: usize,
    /// The defaults the session read its `[initial]` with (for [`Batch::start_of`]).
    context: DefaultContext,
    numerics: Numerics,
}

/// How the batch engine rounds: bit for bit the scalar engine, or faster.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Numerics {
    /// The scalar engine's operations in its order, and musl's sine and cosine on lanes
    /// ([`lanes::sin_cos`]): every lane the scalar engine's trajectory bit for bit.
    #[default]
    Exact,
    /// One argument reduction and musl's polynomials, by fused multiply-adds, for every
    /// lane ([`lanes::sin_cos_fast`], within an ulp of the exact values), angle sums by the
    /// addition formulas (two evaluations a stage, not three), the angles of a step's
    /// three later stages turned from its start's by a short series of the increment
    /// ([`lanes::rotate`], within two ulps; a lane whose increment is above
    /// [`lanes::SMALL_ANGLE`] evaluates instead), and one division in the
    /// inertia solve, not one an entry. A lane's trajectory leaves the scalar engine's by
    /// rounding: within 1e-12 where the flow contracts (`tests/batch.rs`), growing where it
    /// does not (a chaotically spinning arm, a diverging run).
    Fast,
}

#[derive(Clone, Debug)]
enum AnyEngine {
    Planar2(Engine<Planar2, 2>),
    Cicese2(Engine<Cicese2, 2>),
    Buap3(Engine<Buap3, 3>),
    /// Any tree of `n ≤` [`crate::robot::MAX_JOINTS`] joints, as the session runs it (the coordinates
    /// beyond `n` at rest).
    Tree(Box<TreeEngine>),
}

#[derive(Clone, Debug)]
struct Engine<R, const N: usize> {
    robot: R,
    /// The simulated arm where it differs from `robot`, the law's model (`[plant]`).
    plant: Option<R>,
    /// The external joint torque (`[disturbance]`).
    disturbance: Option<Disturbance<N>>,
    controller: Controller<N>,
    reference: Reference<N>,
    friction: Vector<N>,
    /// `B = 0`: the laws skip its terms, as in the scalar engine.
    frictionless: bool,
    /// The law has state of its own, integrated with the plant.
    stateful: bool,
    step_s: f64,
    period: u64,
    bounds: DivergenceBounds,
    limit: Option<Vector<N>>,
    settle_rad: f64,
    total_steps: u64,
}

impl AnyEngine {
    /// An arm on the tree algorithms.
    fn is_tree(&self) -> bool {
        matches!(self, Self::Tree(_))
    }
}

impl<R: LaneRobot<N>, const N: usize> Engine<R, N> {
    fn of(sim: &Simulation<R, N>, total_steps: u64) -> Result<Self, Unsupported> {
        if let Some(what) = sim.batch_unsupported() {
            return Err(Unsupported(what));
        }
        let settings = sim.settings();
        if !matches!(settings.integrator, Integrator::Rk4) {
            return Err(Unsupported(
                "the adaptive Dormand-Prince integrator (use rk4)",
            ));
        }
        Ok(Self {
            robot: sim.robot().clone(),
            plant: sim.distinct_plant().cloned(),
            disturbance: sim.disturbance().copied(),
            controller: sim.controller().clone(),
            reference: sim.reference().clone(),
            friction: sim.robot().friction(),
            frictionless: sim.robot().friction().iter().all(|b| *b == 0.0),
            stateful: sim.controller().is_stateful(),
            step_s: settings.step_s,
            period: settings.control_period_steps,
            bounds: settings.bounds,
            limit: sim.torque_limit().copied(),
            settle_rad: sim.metrics().config().settle_threshold_rad,
            total_steps,
        })
    }

    fn run(
        &self,
        starts: &[(Vec<f64>, Vec<f64>)],
        level: Level,
        numerics: Numerics,
    ) -> Vec<LaneOutcome> {
        let mut out = Vec::with_capacity(starts.len());
        for chunk in starts.chunks(LANES) {
            // Short chunks repeat their last start; those lanes are dropped. A tree's
            // coordinates beyond its joints start (and stay) at rest.
            let pick = |l: usize| &chunk[l.min(chunk.len() - 1)];
            let at = |v: &[f64], i: usize| v.get(i).copied().unwrap_or(0.0);
            let q0: V<N> = core::array::from_fn(|i| F(core::array::from_fn(|l| at(&pick(l).0, i))));
            let dq0: V<N> =
                core::array::from_fn(|i| F(core::array::from_fn(|l| at(&pick(l).1, i))));
            let lanes = run_chunk(self, &self.controller, q0, dq0, level, numerics);
            out.extend(lanes.into_iter().take(chunk.len()));
        }
        out
    }
}

impl Batch {
    /// The batch engine for `session`'s scenario, which must not have started (its initial
    /// state is ignored: every lane brings its own).
    ///
    /// # Errors
    /// What the batch engine does not run ([`Unsupported`]).
    pub fn new(session: &Session) -> Result<Self, Unsupported> {
        if session.steps() > 0 {
            return Err(Unsupported("a session that has already started"));
        }
        let total = session.total_steps();
        let inner = session.with_any_sim(
            |s| Engine::of(s, total).map(AnyEngine::Planar2),
            |s| Engine::of(s, total).map(AnyEngine::Cicese2),
            |s| Engine::of(s, total).map(AnyEngine::Buap3),
            tree_engine(total),
        )?;
        Ok(Self {
            inner,
            dof: session.dof(),
            context: session.default_context(),
            numerics: Numerics::Exact,
        })
    }

    /// This batch with the arithmetic `numerics` ([`Numerics::Exact`] unless set). An arm on
    /// the tree algorithms has no fast form and stays exact ([`Batch::numerics`] says so).
    #[must_use]
    pub fn with_numerics(mut self, numerics: Numerics) -> Self {
        if !self.inner.is_tree() {
            self.numerics = numerics;
        }
        self
    }

    /// The arithmetic this batch runs with.
    pub fn numerics(&self) -> Numerics {
        self.numerics
    }

    /// The start `(q, q̇)` of `scenario` — one that differs from this batch's only in
    /// `[initial]` — read as [`Session::new`] reads it, without building a session; `None`
    /// where `[initial]` does not read (there the session would not build).
    pub fn start_of(&self, scenario: &Scenario) -> Option<(Vec<f64>, Vec<f64>)> {
        let init = scenario.initial_reader(&self.context);
        Some((
            init.per_joint("q_rad", self.dof).ok()?,
            init.per_joint("dq_rad_s", self.dof).ok()?,
        ))
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Runs every start `(q, q̇)` (each `dof` long) to the scenario's end, in the order given.
    ///
    /// # Panics
    /// When a start does not have `dof` values in both vectors.
    pub fn run(&self, starts: &[(Vec<f64>, Vec<f64>)]) -> Vec<LaneOutcome> {
        self.run_at(starts, Level::best())
    }

    /// [`Batch::run`] with the baseline code only (no AVX), for benchmarks and tests.
    pub fn run_baseline(&self, starts: &[(Vec<f64>, Vec<f64>)]) -> Vec<LaneOutcome> {
        self.run_at(starts, Level::Baseline)
    }

    /// The instruction set [`Batch::run`] uses on this CPU.
    pub fn instruction_set() -> &'static str {
        match Level::best() {
            Level::Baseline => "baseline",
            #[cfg(all(target_arch = "x86_64", not(debug_assertions)))]
            Level::Avx2 => "AVX2",
            #[cfg(target_arch = "x86_64")]
            Level::Avx512 => "AVX-512",
            #[cfg(target_arch = "wasm32")]
            Level::Simd128 => "simd128",
        }
    }

    /// `(sin, cos)` of every lane of `x` into `s` and `c` (as far as the shortest), with
    /// the instruction set [`Batch::run`] uses and the arithmetic `numerics`: what the
    /// engine's trigonometry costs.
    pub fn sin_cos_lanes(numerics: Numerics, x: &[F], s: &mut [F], c: &mut [F]) {
        match numerics {
            Numerics::Exact => sin_cos_lanes_as::<false>(x, s, c),
            Numerics::Fast => sin_cos_lanes_as::<true>(x, s, c),
        }
    }

    fn run_at(&self, starts: &[(Vec<f64>, Vec<f64>)], level: Level) -> Vec<LaneOutcome> {
        for (q, dq) in starts {
            assert!(
                q.len() == self.dof && dq.len() == self.dof,
                "a start needs {} positions and velocities",
                self.dof
            );
        }
        match &self.inner {
            AnyEngine::Planar2(e) => e.run(starts, level, self.numerics),
            AnyEngine::Cicese2(e) => e.run(starts, level, self.numerics),
            AnyEngine::Buap3(e) => e.run(starts, level, self.numerics),
            AnyEngine::Tree(e) => {
                #[cfg(not(target_arch = "wasm32"))]
                let mut out = e.lanes.run(starts, Level::Baseline, Numerics::Exact);
                #[cfg(target_arch = "wasm32")]
                let mut out = e.run_scalar(starts);
                for o in &mut out {
                    o.cut_to(self.dof);
                }
                out
            }
        }
    }

    /// The instruction set of this batch's lanes (a tree's: the baseline, [`LaneRobot::TREE`]).
    pub fn lanes_instruction_set(&self) -> &'static str {
        if self.inner.is_tree() {
            "baseline"
        } else {
            Self::instruction_set()
        }
    }

    /// Whether the lanes beat the scalar engine (the same cells either way), so that a map
    /// takes them: not for a tree, whose lane groups' working set (6 × 6 matrices a body, 8
    /// lanes deep) leaves L1 — `brazo sweep --grid 8` of the UR5 and Panda presets ran at
    /// 0.6–0.9× the scalar engine, no faster with the algorithms inlined into the AVX-512 copy
    /// (2026-12-25). Its lanes serve [`Batch::gpu_kernel`] and `--engine batch`.
    pub fn faster_than_scalar(&self) -> bool {
        !self.inner.is_tree()
    }
}

/// Which compiled copy of the lane loop runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Level {
    Baseline,
    #[cfg(all(target_arch = "x86_64", not(debug_assertions)))]
    Avx2,
    #[cfg(target_arch = "x86_64")]
    Avx512,
    /// wasm's 128-bit lanes (two `f64` an instruction). wasm has no run-time feature
    /// detection: a module that holds these functions needs a browser with simd128 (every
    /// current one: Chrome 91, Firefox 89, Safari 16.4), and does not load without it.
    #[cfg(target_arch = "wasm32")]
    Simd128,
}

impl Level {
    /// The best copy this CPU runs. Where debug assertions are on (the dev and test profile)
    /// the AVX2 copy is not compiled — on an AVX-512 machine (CI's) the tests never ran it, and
    /// it was a third of the lane loops brazo-sim's test build compiles —: a CPU without
    /// AVX-512 runs the baseline copy there. Optimised builds keep all three.
    fn best() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512dq")
                && std::arch::is_x86_feature_detected!("avx512vl")
            {
                return Self::Avx512;
            }
            #[cfg(not(debug_assertions))]
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                return Self::Avx2;
            }
        }
        #[cfg(target_arch = "wasm32")]
        return Self::Simd128;
        #[cfg(not(target_arch = "wasm32"))]
        Self::Baseline
    }
}

fn sin_cos_lanes_as<const FAST: bool>(x: &[F], s: &mut [F], c: &mut [F]) {
    match Level::best() {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `Level::best` found these features on this CPU.
        #[allow(unsafe_code)]
        Level::Avx512 => unsafe { avx512::sin_cos_slice::<FAST>(x, s, c) },
        #[cfg(all(target_arch = "x86_64", not(debug_assertions)))]
        // SAFETY: as above.
        #[allow(unsafe_code)]
        Level::Avx2 => unsafe { avx2::sin_cos_slice::<FAST>(x, s, c) },
        #[cfg(target_arch = "wasm32")]
        Level::Simd128 => simd128::sin_cos_slice::<FAST>(x, s, c),
        Level::Baseline => baseline::sin_cos_slice::<FAST>(x, s, c),
    }
}

/// The numerics are a const parameter of the lane loop in optimised builds (two copies, each
/// with its branches folded: the fast numerics' loop ran 10 % slower, the exact one up to 4 %,
/// with the choice a run-time argument of one copy, by instruction counts of `brazo sweep`),
/// and a run-time argument of one copy where debug assertions are on (the dev and test
/// profile, where brazo-sim is still optimised): half the lane loops to compile — the copies,
/// robots × laws × instruction sets, are most of brazo-sim's compile time — for the same
/// operations in the same order, so the same bits.
fn run_chunk<R: LaneRobot<N>, W: ControlLaw<N>, const N: usize>(
    e: &Engine<R, N>,
    law: &W,
    q0: V<N>,
    dq0: V<N>,
    level: Level,
    numerics: Numerics,
) -> Vec<LaneOutcome> {
    let fast = numerics == Numerics::Fast;
    if R::TREE {
        // One copy (`LaneRobot::TREE` says why).
        return baseline::chunk::<R, W, N, false>(e, law, q0, dq0, false);
    }
    #[cfg(debug_assertions)]
    return run_chunk_as::<R, W, N, false>(e, law, q0, dq0, level, fast);
    #[cfg(not(debug_assertions))]
    if fast {
        run_chunk_as::<R, W, N, true>(e, law, q0, dq0, level, true)
    } else {
        run_chunk_as::<R, W, N, false>(e, law, q0, dq0, level, false)
    }
}

/// The lane loop of `level` (`FAST` and `fast` as [`run_chunk`] says).
fn run_chunk_as<R: LaneRobot<N>, W: ControlLaw<N>, const N: usize, const FAST: bool>(
    e: &Engine<R, N>,
    law: &W,
    q0: V<N>,
    dq0: V<N>,
    level: Level,
    fast: bool,
) -> Vec<LaneOutcome> {
    match level {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `Level::best` found these features on this CPU.
        #[allow(unsafe_code)]
        Level::Avx512 => unsafe { avx512::chunk::<R, W, N, FAST>(e, law, q0, dq0, fast) },
        #[cfg(all(target_arch = "x86_64", not(debug_assertions)))]
        // SAFETY: as above.
        #[allow(unsafe_code)]
        Level::Avx2 => unsafe { avx2::chunk::<R, W, N, FAST>(e, law, q0, dq0, fast) },
        #[cfg(target_arch = "wasm32")]
        Level::Simd128 => simd128::chunk::<R, W, N, FAST>(e, law, q0, dq0, fast),
        Level::Baseline => baseline::chunk::<R, W, N, FAST>(e, law, q0, dq0, fast),
    }
}

/// `x + k h`, per component.
#[inline(always)]
fn axpy<const N: usize>(x: &V<N>, k: &V<N>, h: f64) -> V<N> {
    lanes(|i| x[i] + k[i] * F::splat(h))
}

/// What a step's four evaluations share: the engine, the law, the trigonometry of the
/// chunk's instruction set and the friction on lanes.
struct Stage<'a, R, W, S, const N: usize> {
    e: &'a Engine<R, N>,
    law: &'a W,
    trig: LaneTrig<S>,
    friction: V<N>,
}

/// A lane state: positions, velocities, the law's own state.
#[derive(Clone, Copy)]
struct LaneState<const N: usize> {
    q: V<N>,
    dq: V<N>,
    z: V<N>,
}

/// An evaluation's result: the command, `q̈`, `ż` (zero for a law without state) and the
/// lanes where `M` was singular.
struct Rates<const N: usize> {
    cmd: V<N>,
    ddq: V<N>,
    dz: V<N>,
    singular: Mask,
}

impl<R: LaneRobot<N>, W: ControlLaw<N>, S: Fn(F) -> (F, F), const N: usize> Stage<'_, R, W, S, N> {
    /// The step's closed-loop evaluation on lanes: the law's command at the reference `r`
    /// (or the one `held` since the control period began), its state's rate, and the plant's
    /// acceleration under the saturated torque and the disturbance `dist` (at the stage's
    /// time), given the `angles` at `q`. Not a
    /// `#[target_feature]` function, so that it inlines into each instruction set's `chunk`
    /// and is compiled with its features; `trig` calls that set's out-of-line `sin_cos`.
    #[inline(always)]
    fn evaluate(
        &self,
        x: &LaneState<N>,
        angles: &Angles<F, N>,
        r: &RefLanes<N>,
        held: Option<&V<N>>,
        dist: Option<&V<N>>,
        lean: bool,
    ) -> Rates<N> {
        let e = self.e;
        let d = e.robot.lane_dynamics(&x.q, &x.dq, angles, &self.trig, lean);
        let input = self.input(x, r, &d);
        let cmd = match held {
            Some(h) => *h,
            None => self.law.torque(&input),
        };
        let dz = if e.stateful {
            self.law.state_rate(&input)
        } else {
            [F::zero(); N]
        };
        let mut tau: V<N> = match &e.limit {
            None => cmd,
            Some(l) => lanes(|i| cmd[i].clamp(F::splat(-l[i]), F::splat(l[i]))),
        };
        // Robot::hold_rest: none on a tree's coordinates beyond its joints.
        for t in tau.iter_mut().skip(e.robot.joints()) {
            *t = F::zero();
        }
        // The simulated arm's terms: the model's, or the plant's own (its full dynamics, as
        // Simulation::plant_acceleration takes them) — two calls, as there, so that the
        // model's case keeps its terms in registers.
        let (ddq, singular) = match &e.plant {
            None => self.acceleration(x, &tau, &d, dist),
            Some(plant) => {
                let p = plant.lane_dynamics(&x.q, &x.dq, angles, &self.trig, false);
                self.acceleration(x, &tau, &p, dist)
            }
        };
        Rates {
            cmd,
            ddq,
            dz,
            singular,
        }
    }

    /// `M⁻¹ (((τ − C q̇) − g) − B q̇ + d)` with the terms `p` (`Simulation::acceleration_with`;
    /// `B q̇` only where there is friction and `d` only where there is a disturbance, as
    /// there), and the lanes where `M` was singular.
    #[inline(always)]
    fn acceleration(
        &self,
        x: &LaneState<N>,
        tau: &V<N>,
        p: &LaneDynamics<F, N>,
        dist: Option<&V<N>>,
    ) -> (V<N>, Mask) {
        let (e, friction) = (self.e, &self.friction);
        let vp = &p.velocity_product;
        let mut rhs: V<N> = if e.frictionless {
            lanes(|i| (tau[i] - vp[i]) - p.gravity[i])
        } else {
            lanes(|i| ((tau[i] - vp[i]) - p.gravity[i]) - friction[i] * x.dq[i])
        };
        if let Some(d) = dist {
            rhs = lanes(|i| rhs[i] + d[i]);
        }
        if self.trig.fast {
            lane_solve::<R, N, true>(&e.robot, &p.inertia, &rhs)
        } else {
            lane_solve::<R, N, false>(&e.robot, &p.inertia, &rhs)
        }
    }

    /// [`Self::evaluate`], inlined, or for a tree ([`LaneRobot::TREE`]: mostly calls of
    /// brazo-rbd's algorithms) a call of its own: one copy of the law's match, not four
    /// (brazo-sim's dev build 2 min 59 s → 2 min 20 s).
    #[inline(always)]
    fn rates(
        &self,
        x: &LaneState<N>,
        angles: &Angles<F, N>,
        r: &RefLanes<N>,
        held: Option<&V<N>>,
        dist: Option<&V<N>>,
        lean: bool,
    ) -> Rates<N> {
        if R::TREE {
            self.evaluate_outlined(x, angles, r, held, dist, lean)
        } else {
            self.evaluate(x, angles, r, held, dist, lean)
        }
    }

    #[inline(never)]
    fn evaluate_outlined(
        &self,
        x: &LaneState<N>,
        angles: &Angles<F, N>,
        r: &RefLanes<N>,
        held: Option<&V<N>>,
        dist: Option<&V<N>>,
        lean: bool,
    ) -> Rates<N> {
        self.evaluate(x, angles, r, held, dist, lean)
    }

    /// What the law reads at `x` and the reference `r`, given the dynamics there.
    #[inline(always)]
    fn input<'a>(
        &'a self,
        x: &'a LaneState<N>,
        r: &'a RefLanes<N>,
        d: &'a LaneDynamics<F, N>,
    ) -> LawInput<'a, F, N> {
        LawInput {
            t_s: r.t_s,
            q: &x.q,
            dq: &x.dq,
            rq: &r.q,
            rdq: &r.dq,
            rddq: &r.ddq,
            z: &x.z,
            inertia: &d.inertia,
            coriolis: &d.coriolis,
            gravity: &d.gravity,
            friction: (!self.e.frictionless).then_some(&self.friction),
        }
    }

    /// The sampled law's command at the start of a control period.
    #[inline(always)]
    fn command(&self, x: &LaneState<N>, angles: &Angles<F, N>, r: &RefLanes<N>) -> V<N> {
        let d = self
            .e
            .robot
            .lane_dynamics(&x.q, &x.dq, angles, &self.trig, false);
        self.law.torque(&self.input(x, r, &d))
    }
}

/// `x + k h` (`z` moved only where the law has state), as `State::add_scaled`.
#[inline(always)]
fn stage_state<const N: usize>(
    x: &LaneState<N>,
    dq: &V<N>,
    k: &Rates<N>,
    h: f64,
    moves_z: bool,
) -> LaneState<N> {
    LaneState {
        q: axpy(&x.q, dq, h),
        dq: axpy(&x.dq, &k.ddq, h),
        z: if moves_z { axpy(&x.z, &k.dz, h) } else { x.z },
    }
}

/// The lane loop, compiled once per instruction set: `$features` are enabled for the
/// module's functions, so the lane loops inside become AVX-512 / AVX2 instructions. Only
/// `sin_cos` stays out of line (three calls a stage exact; fast, two at a step's start and
/// none in its later stages while their increments are small); the four stages'
/// evaluations — the robot's dynamics, the law's torque, the solve — inline into `chunk`
/// (`#[inline(always)]` functions without `#[target_feature]`, which take the features of
/// the function they inline into), so a step's state stays in registers: the exact engine
/// ran 30–50 % faster than with `evaluate` a call of its own. Nothing inside may go through
/// `core::array::from_fn` ([`kernels::lanes`] says why).
macro_rules! isa {
    ($module:ident $(, $features:literal)?) => {
        mod $module {
            use super::*;

            $(#[target_feature(enable = $features)])?
            #[inline(never)]
            fn sin_cos(x: F) -> (F, F) {
                lanes::sin_cos(x)
            }

            $(#[target_feature(enable = $features)])?
            #[inline(never)]
            fn sin_cos_fast(x: F) -> (F, F) {
                lanes::sin_cos_fast(x)
            }

            /// [`Batch::sin_cos_lanes`] with this module's instruction set.
            $(#[target_feature(enable = $features)])?
            pub(super) fn sin_cos_slice<const FAST: bool>(x: &[F], s: &mut [F], c: &mut [F]) {
                for ((x, s), c) in x.iter().zip(s.iter_mut()).zip(c.iter_mut()) {
                    (*s, *c) = if FAST { sin_cos_fast(*x) } else { sin_cos(*x) };
                }
            }

/// The lane loop: [`Simulation::step`] for [`LANES`] states at once, then `finish`.
$(#[target_feature(enable = $features)])?
        pub(super) fn chunk<R: LaneRobot<N>, W: ControlLaw<N>, const N: usize, const FAST: bool>(
    e: &Engine<R, N>,
    law: &W,
    q0: V<N>,
    dq0: V<N>,
    fast: bool,
) -> Vec<LaneOutcome> {
    let fast = if cfg!(debug_assertions) { fast } else { FAST }; // `run_chunk` says why
    let stage = Stage {
        e,
        law,
        trig: LaneTrig {
            sin_cos: move |x| if fast { sin_cos_fast(x) } else { sin_cos(x) },
            fast,
        },
        friction: splat_v(&e.friction),
    };
    let (h, half, w) = (e.step_s, 0.5 * e.step_s, e.step_s / 6.0);
    let sampled = e.period > 0;
    let mut x = LaneState { q: q0, dq: dq0, z: [F::zero(); N] };
    let moves_z = e.stateful;
    // A tree's later stages without `C` for a law that does not read it (Simulation::advance).
    let lean = R::TREE && !law.reads_coriolis();
    // The stages need the reference at their times for the law's command, or (sampled
    // control, the command held) for its state's rate only.
    let stage_refs = !sampled || moves_z;
    let mut fail = Failures::<N> {
        alive: Mask::splat(true),
        first: Default::default(),
    };
    let mut held = [F::zero(); N];
    let mut settling = Settling::<N>::new(e.settle_rad);
    let max_q = F::splat(e.bounds.max_angle_rad);
    let max_v = F::splat(e.bounds.max_speed_rad_s);
    for step in 0..e.total_steps {
        let t = step as f64 * h;
        let r0 = RefLanes::at(&e.reference, t);
        let at_q = stage.trig.angles(&x.q, &R::READS);
        if sampled && step.is_multiple_of(e.period) {
            held = stage.command(&x, &at_q, &r0);
        }
        // The stages' references, at t, t + h/2 (twice) and t + h, and commands: the held
        // one, or the law's.
        let (r_half, r_end) = if stage_refs {
            (RefLanes::at(&e.reference, t + half), RefLanes::at(&e.reference, t + h))
        } else {
            (r0, r0)
        };
        let held = sampled.then_some(&held);
        // The disturbance at the stages' times, its noise the step's
        // (Simulation::control_update, acceleration_with).
        let dist = e.disturbance.as_ref().map(|d| {
            let noise = d.noise(step);
            [t, t + half, t + h].map(|ts| splat_v(&d.at(ts, &noise)))
        });
        let dist_at = |k: usize| dist.as_ref().map(|d| &d[k]);
        // First stage: the row at the step's start (Simulation::evaluate_at, check_torque).
        let k1 = stage.rates(&x, &at_q, &r0, held, dist_at(0), false);
        fail.mark(k1.singular, t, step, None, "singular inertia");
        for i in 0..N {
            let bad_cmd = k1.cmd[i].is_finite().invert();
            let bad_acc = k1.ddq[i].is_finite().invert().and(bad_cmd.invert());
            fail.mark(bad_cmd, t, step, Some(i + 1), "torque");
            fail.mark(bad_acc, t, step, Some(i + 1), "acceleration");
        }
        // RK4 (integrate::rk4_step).
        let x2 = stage_state(&x, &x.dq, &k1, half, moves_z);
        let at_q2 = stage.trig.angles_from(&x2.q, &x.q, &at_q, &R::READS);
        let k2 = stage.rates(&x2, &at_q2, &r_half, held, dist_at(1), lean);
        fail.mark(k2.singular, t + half, step, None, "singular inertia");
        let x3 = stage_state(&x, &x2.dq, &k2, half, moves_z);
        let at_q3 = stage.trig.angles_from(&x3.q, &x.q, &at_q, &R::READS);
        let k3 = stage.rates(&x3, &at_q3, &r_half, held, dist_at(1), lean);
        fail.mark(k3.singular, t + half, step, None, "singular inertia");
        let x4 = stage_state(&x, &x3.dq, &k3, h, moves_z);
        let at_q4 = stage.trig.angles_from(&x4.q, &x.q, &at_q, &R::READS);
        let k4 = stage.rates(&x4, &at_q4, &r_end, held, dist_at(2), lean);
        fail.mark(k4.singular, t + h, step, None, "singular inertia");
        let wl = F::splat(w);
        let two = F::splat(2.0);
        let sum = |a: &V<N>, b: &V<N>, c: &V<N>, d: &V<N>, at: &V<N>| -> V<N> {
            lanes(|i| at[i] + (a[i] + (b[i] + c[i]) * two + d[i]) * wl)
        };
        let nq = sum(&x.dq, &x2.dq, &x3.dq, &x4.dq, &x.q);
        let nv = sum(&k1.ddq, &k2.ddq, &k3.ddq, &k4.ddq, &x.dq);
        // Metrics of the row at t (Simulation::record_metrics).
        settling.record(&x.q, &r0.q, t);
        // Simulation::check_state at t + h.
        for i in 0..N {
            let bad_q = nq[i].is_finite().and(nq[i].abs().le(max_q)).invert();
            let bad_v = nv[i].is_finite().and(nv[i].abs().le(max_v)).invert();
            fail.mark(bad_q, t + h, step, Some(i + 1), "position");
            fail.mark(bad_v.and(bad_q.invert()), t + h, step, Some(i + 1), "velocity");
        }
        // Failed lanes keep their last good state (and stop costing NaN arithmetic).
        let alive = fail.alive;
        if moves_z {
            let nz = sum(&k1.dz, &k2.dz, &k3.dz, &k4.dz, &x.z);
            x.z = lanes(|i| alive.select(nz[i], x.z[i]));
        }
        x.q = lanes(|i| alive.select(nq[i], x.q[i]));
        x.dq = lanes(|i| alive.select(nv[i], x.dq[i]));
        if !fail.alive.any() {
            break;
        }
    }
    // Simulation::finish: the final row's metrics.
    let t_end = e.total_steps as f64 * h;
    let rq = splat_v(&e.reference.sample(t_end).q);
    settling.record(&x.q, &rq, t_end);
    outcomes(&x.q, &x.dq, &settling, fail)
}
        }
    };
}

isa!(baseline);
#[cfg(all(target_arch = "x86_64", not(debug_assertions)))]
isa!(avx2, "avx2,fma");
#[cfg(target_arch = "x86_64")]
isa!(avx512, "avx512f,avx512dq,avx512vl,avx2,fma");
#[cfg(target_arch = "wasm32")]
isa!(simd128, "simd128");
