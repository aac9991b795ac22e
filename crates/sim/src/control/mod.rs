//! Controllers of both seeds, generic over the number of joints `N`.
//!
//! Each law lives in its own file and cites its seed equations. Every law returns the
//! commanded torque and, where one is defined, its Lyapunov function `V` and the exact
//! derivative `V̇` along the actual closed loop (evaluated with the plant's acceleration
//! under the applied — possibly saturated — torque, so it is what a finite difference of
//! `V` along the trajectory gives).
//!
//! Error conventions follow the seeds: seed 000 uses `e = θ − θ_d`; seed 003 uses
//! `q̃ = q_d − q`.

mod bounded_family;
mod computed_torque;
mod config;
mod lyapunov_cosh;
mod lyapunov_logcosh;
mod lyapunov_quadratic;
mod pd_gravity;
mod sliding;

pub use bounded_family::{
    bounded_f, bounded_f_derivative, bounded_f_peak, BoundedFamily, GainShape, StrictBound,
    TuningRule,
};
pub use computed_torque::ComputedTorque;
pub use config::{key_spec, BuiltController, ControllerConfig, ControllerKind};
pub use lyapunov_cosh::LyapunovCosh;
pub(crate) use lyapunov_logcosh::log_cosh;
pub use lyapunov_logcosh::{LogCoshVariant, LyapunovLogCosh};
pub use lyapunov_quadratic::LyapunovQuadratic;
pub use pd_gravity::PdGravity;
pub use sliding::{Sliding, Switch};

use crate::linalg::{Matrix, Vector};
use crate::reference::ReferenceSample;
use crate::robot::Dynamics;

/// Everything a control law may read at one instant.
#[derive(Clone, Copy, Debug)]
pub struct ControlInput<'a, const N: usize> {
    /// Time (s).
    pub t_s: f64,
    /// Joint positions (rad).
    pub q: &'a Vector<N>,
    /// Joint velocities (rad/s).
    pub dq: &'a Vector<N>,
    /// Desired trajectory at `t_s`.
    pub reference: &'a ReferenceSample<N>,
    /// `M`, `C`, `g` of the model at `(q, q̇)`.
    pub dynamics: &'a Dynamics<N>,
    /// Diagonal of the model's viscous friction `B`; `None` when the model has none (the
    /// seeds' arms), so that the laws skip its terms.
    pub friction: Option<&'a Vector<N>>,
    /// `Ṁ` when `C` is not built from the Christoffel symbols of `M` (the printed seed-000
    /// matrix), so that `Ṁ = C + Cᵀ` does not hold; `None` otherwise.
    pub mdot: Option<Matrix<N>>,
}

impl<const N: usize> ControlInput<'_, N> {
    /// Seed 000's tracking error `e = θ − θ_d`.
    #[inline]
    pub fn error(&self) -> Vector<N> {
        self.q - self.reference.q
    }

    /// Seed 000's velocity error `ė = θ̇ − θ̇_d`.
    #[inline]
    pub fn error_rate(&self) -> Vector<N> {
        self.dq - self.reference.dq
    }

    /// `Ṁ = C + Cᵀ` (seed 000 eq. (8), seed 003 eq. (3)), exact for Christoffel `C`; the
    /// model's own `Ṁ` where `C` is not one ([`ControlInput::mdot`]).
    #[inline]
    pub fn inertia_rate(&self) -> Matrix<N> {
        match self.mdot {
            Some(m) => m,
            None => self.dynamics.coriolis + self.dynamics.coriolis.transpose(),
        }
    }

    /// Model feedforward of seed 000's Lyapunov laws: `M q̈_d + C q̇_d + g + B q̇_d`
    /// (the `B q̇_d` term is zero for the seed's frictionless arm; with friction it keeps
    /// the tracking error dynamics of eq. (25) plus a dissipative `−B ė`).
    #[inline]
    pub fn tracking_feedforward(&self) -> Vector<N> {
        let d = self.dynamics;
        self.plus_friction(
            d.inertia * self.reference.ddq + d.coriolis * self.reference.dq + d.gravity,
            &self.reference.dq,
        )
    }

    /// `sum + B rate` (`sum` when the model has no friction).
    #[inline(always)]
    pub fn plus_friction(&self, sum: Vector<N>, rate: &Vector<N>) -> Vector<N> {
        match self.friction {
            Some(b) => sum + b.component_mul(rate),
            None => sum,
        }
    }

    /// Kinetic term of seed 000's Lyapunov functions: `(½ ėᵀ M ė, d/dt of it)` given the
    /// actual acceleration `q̈`.
    #[inline]
    pub fn tracking_kinetic(&self, ddq: &Vector<N>) -> (f64, f64) {
        let de = self.error_rate();
        let dde = ddq - self.reference.ddq;
        let m = &self.dynamics.inertia;
        let v = 0.5 * de.dot(&(m * de));
        let vdot = de.dot(&(m * dde)) + 0.5 * de.dot(&(self.inertia_rate() * de));
        (v, vdot)
    }
}

/// Lyapunov function value and its time derivative.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lyapunov {
    /// `V`.
    pub v: f64,
    /// `V̇` along the actual closed loop.
    pub vdot: f64,
}

/// The interface every control law implements.
pub trait ControlLaw<const N: usize> {
    /// Commanded torque `τ` (N m), before saturation.
    fn torque(&self, x: &ControlInput<'_, N>) -> Vector<N>;

    /// `V` and `V̇` at this state given the actual joint acceleration `ddq`; `None` when the
    /// law defines no Lyapunov function.
    fn lyapunov(&self, x: &ControlInput<'_, N>, ddq: &Vector<N>) -> Option<Lyapunov>;

    /// The sliding variable `S` (sliding-mode laws only).
    fn sliding_surface(&self, _x: &ControlInput<'_, N>) -> Option<Vector<N>> {
        None
    }
}

/// A built controller: one of the laws, chosen at run time.
#[derive(Clone, Debug, PartialEq)]
pub enum Controller<const N: usize> {
    /// Seed 000 eq. (19).
    LyapunovCosh(LyapunovCosh<N>),
    /// Seed 000 eq. (21).
    LyapunovLogCosh(LyapunovLogCosh<N>),
    /// Seed 000 eq. (23).
    LyapunovQuadratic(LyapunovQuadratic<N>),
    /// Seed 000 eq. (49).
    Sliding(Sliding<N>),
    /// Seed 003 eq. (8).
    BoundedFamily(BoundedFamily<N>),
    /// PD with gravity compensation (seed 003's baseline).
    PdGravity(PdGravity<N>),
    /// Computed torque.
    ComputedTorque(ComputedTorque<N>),
}

macro_rules! dispatch {
    ($self:ident, $law:ident => $e:expr) => {
        match $self {
            Controller::LyapunovCosh($law) => $e,
            Controller::LyapunovLogCosh($law) => $e,
            Controller::LyapunovQuadratic($law) => $e,
            Controller::Sliding($law) => $e,
            Controller::BoundedFamily($law) => $e,
            Controller::PdGravity($law) => $e,
            Controller::ComputedTorque($law) => $e,
        }
    };
}

impl<const N: usize> ControlLaw<N> for Controller<N> {
    #[inline]
    fn torque(&self, x: &ControlInput<'_, N>) -> Vector<N> {
        dispatch!(self, law => law.torque(x))
    }

    fn lyapunov(&self, x: &ControlInput<'_, N>, ddq: &Vector<N>) -> Option<Lyapunov> {
        dispatch!(self, law => law.lyapunov(x, ddq))
    }

    #[inline]
    fn sliding_surface(&self, x: &ControlInput<'_, N>) -> Option<Vector<N>> {
        dispatch!(self, law => law.sliding_surface(x))
    }
}
