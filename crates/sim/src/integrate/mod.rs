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

/// Joint positions and velocities.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State<const N: usize> {
    /// `q` (rad).
    pub q: Vector<N>,
    /// `q̇` (rad/s).
    pub dq: Vector<N>,
}

impl<const N: usize> State<N> {
    /// `self + h · d`.
    #[inline]
    pub fn add_scaled(&self, d: &Derivative<N>, h: f64) -> Self {
        Self {
            q: self.q + d.dq * h,
            dq: self.dq + d.ddq * h,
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
