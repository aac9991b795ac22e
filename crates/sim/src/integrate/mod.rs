//! Plant integrators: classical fixed-step RK4 and adaptive Dormand–Prince 5(4).
//!
//! Both advance the state over one simulation step `h`; the adaptive one subdivides that
//! step as its error control requires, so every run has the same output grid.

mod dopri5;
mod rk4;

pub use dopri5::{dopri5_step, Dopri5Failure, Dopri5State};
pub use rk4::rk4_step;

use crate::linalg::Vector;

/// A closed-loop vector field: what an integrator evaluates at each stage. Closures are
/// fields; the simulation loop has its own, whose stages inline into the step.
pub trait Field<const N: usize> {
    /// Whether the state's `z` (the control law's own state) moves: only then do the
    /// integrators combine it (a law without state of its own pays nothing for it).
    const MOVES_Z: bool = false;
    /// Why an evaluation failed.
    type Error;
    /// The derivative at `(t_s, x)`.
    fn at(&mut self, t_s: f64, x: &State<N>) -> Result<Derivative<N>, Self::Error>;
    /// The derivative at `(t_s, x)` where `t_s` is the time of the previous call (RK4's
    /// second and third stages): a field can reuse what depends on time alone.
    #[inline(always)]
    fn at_same_time(&mut self, t_s: f64, x: &State<N>) -> Result<Derivative<N>, Self::Error> {
        self.at(t_s, x)
    }
}

impl<const N: usize, E, F: FnMut(f64, &State<N>) -> Result<Derivative<N>, E>> Field<N> for F {
    type Error = E;
    #[inline(always)]
    fn at(&mut self, t_s: f64, x: &State<N>) -> Result<Derivative<N>, E> {
        self(t_s, x)
    }
}

/// Joint positions and velocities, and the control law's own state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State<const N: usize> {
    /// `q` (rad).
    pub q: Vector<N>,
    /// `q̇` (rad/s).
    pub dq: Vector<N>,
    /// The control law's own state, one entry a joint, integrated with the plant (the
    /// integral of PID + gravity, the `v` of super-twisting); zero, and never moved, for the
    /// laws without one.
    pub z: Vector<N>,
}

impl<const N: usize> State<N> {
    /// `(q, q̇)` with the law's state at zero.
    #[inline]
    pub fn new(q: Vector<N>, dq: Vector<N>) -> Self {
        Self {
            q,
            dq,
            z: Vector::<N>::zeros(),
        }
    }

    /// `self + h · d`; the law's state too when `moves_z` (a [`Field::MOVES_Z`], a constant
    /// wherever this inlines).
    #[inline(always)]
    pub fn add_scaled(&self, d: &Derivative<N>, h: f64, moves_z: bool) -> Self {
        Self {
            q: self.q + d.dq * h,
            dq: self.dq + d.ddq * h,
            z: if moves_z { self.z + d.dz * h } else { self.z },
        }
    }
}

/// Time derivative of a [`State`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Derivative<const N: usize> {
    /// `q̇`.
    pub dq: Vector<N>,
    /// `q̈`.
    pub ddq: Vector<N>,
    /// `ż`, the law's own state's rate (zero for the laws without one).
    pub dz: Vector<N>,
}

impl<const N: usize> Derivative<N> {
    /// `(q̇, q̈)` with a law without state of its own.
    #[inline(always)]
    pub fn new(dq: Vector<N>, ddq: Vector<N>) -> Self {
        Self {
            dq,
            ddq,
            dz: Vector::<N>::zeros(),
        }
    }
}

/// Which integrator, with its settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Integrator {
    /// Classical 4th-order Runge–Kutta with fixed step.
    Rk4,
    /// Dormand–Prince 5(4), adaptive inside each simulation step.
    Dopri5 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
}
