//! PID with gravity compensation, the controller every user knows:
//! `τ = K_p q̃ + sat_{i_max}(K_i z) + K_v (q̇_d − q̇) + g(q)`, `q̃ = q_d − q`, with the
//! integral `z = ∫ q̃ dt` as the law's own state (`ż = q̃`), integrated with the plant.
//!
//! Anti-windup by clamping: the integral term `K_i z` is bounded by `i_max` (N m) joint by
//! joint, and the integral stops growing once its term is at the bound and the error still
//! pushes it outward (conditional integration), so that it leaves the bound as soon as the
//! error changes sign, with no wound-up excess to unwind.
//!
//! No Lyapunov function is shown for this law: the strict ones known for PID + gravity hold
//! only under conditions on the gains against bounds of the arm's inertia and Coriolis terms
//! (R. Kelly, 1998), which Brazo does not check; the energy function of PD + gravity is not
//! one once the integral acts. Seed 003 compares its regulators with PD + gravity
//! ([`super::PdGravity`]); this law adds the integral that removes a constant error (a
//! gravity model that is wrong, a `[plant]` payload, a constant `[disturbance]`).

use super::{Build, ControlInput, ControlLaw, LawInput, LawSpec, LawText, Lyapunov};
use crate::error::ConfigError;
use crate::linalg::Vector;
use crate::params::{DefaultRule as D, ParamSpec, Range, Shape};
use crate::real::{add, diag, each, Cond, Real};

/// PID + gravity with diagonal gains and a clamped integral.
#[derive(Clone, Debug, PartialEq)]
pub struct PidGravity<const N: usize> {
    /// Proportional gains (N m/rad).
    pub kp: Vector<N>,
    /// Integral gains (N m/(rad s)).
    pub ki: Vector<N>,
    /// Derivative gains (N m s/rad).
    pub kv: Vector<N>,
    /// Bound of the integral term `|k_i z_i|` (N m).
    pub i_max: Vector<N>,
}

impl<const N: usize> PidGravity<N> {
    /// The integral term `sat(K_i z)`, joint by joint.
    #[inline(always)]
    fn integral_term<T: Real>(&self, z: &[T; N]) -> [T; N] {
        each(|i| {
            (T::splat(self.ki[i]) * z[i]).clamp(T::splat(-self.i_max[i]), T::splat(self.i_max[i]))
        })
    }
}

impl<const N: usize> ControlLaw<N> for PidGravity<N> {
    fn as_text(&self, _joints: usize) -> Result<LawText, String> {
        Err(
            "this law has a state of its own (an integral), which a law written as text \
             does not have"
                .into(),
        )
    }

    const STATEFUL: bool = true;

    /// `τ` reads `g` and the errors, never `C`.
    #[inline(always)]
    fn reads_coriolis(&self) -> bool {
        false
    }

    #[inline(always)]
    fn torque<T: Real>(&self, x: &LawInput<'_, T, N>) -> [T; N] {
        let p = add(
            &diag(&self.kp, &x.position_error()),
            &self.integral_term(x.z),
        );
        let v = diag(&self.kv, &x.velocity_error());
        add(&add(&p, &v), x.gravity)
    }

    /// `ż = q̃`, held where the integral term is at its bound and `q̃` pushes it outward.
    #[inline(always)]
    fn state_rate<T: Real>(&self, x: &LawInput<'_, T, N>) -> [T; N] {
        each(|i| {
            let qt = x.rq[i] - x.q[i];
            let term = T::splat(self.ki[i]) * x.z[i];
            let (bound, zero) = (T::splat(self.i_max[i]), T::zero());
            let outward = (term.ge(bound).and(qt.gt(zero))).or(term.le(-bound).and(qt.lt(zero)));
            T::select(outward, zero, qt)
        })
    }

    fn lyapunov(&self, _x: &ControlInput<'_, N>, _ddq: &Vector<N>) -> Option<Lyapunov> {
        None
    }
}

const PARAMS: &[ParamSpec] = &[
    ParamSpec::new(
        "kp",
        "N·m/rad",
        Shape::PerJoint,
        Range::closed(0.0, 1.0e6),
        D::Value(10.0),
        "proportional gain of τ = Kp (q_d − q) + sat(Ki ∫(q_d − q) dt) − Kv dq/dt + g(q) (PID + gravity)",
    )
    .log(),
    ParamSpec::new(
        "ki",
        "N·m/(rad·s)",
        Shape::PerJoint,
        Range::closed(0.0, 1.0e6),
        D::Value(5.0),
        "integral gain of PID + gravity: removes a constant error (a wrong gravity model, a payload)",
    )
    .log(),
    ParamSpec::new(
        "kv",
        "N·m·s/rad",
        Shape::PerJoint,
        Range::closed(0.0, 1.0e5),
        D::Value(2.0),
        "derivative gain of PID + gravity",
    )
    .log(),
    ParamSpec::new(
        "i_max",
        "N·m",
        Shape::PerJoint,
        Range::closed(0.0, 1.0e6),
        D::Value(1.0),
        "bound of the integral term |Ki ∫e dt| (anti-windup: the integral stops at it while the error pushes outward)",
    )
    .log(),
];

/// PID + gravity in the registry.
pub(super) const SPEC: LawSpec = LawSpec {
    key: "pid_gravity",
    label: "PID + gravity",
    params: PARAMS,
    surface_slope: None,
    alternatives: None,
};

impl<const N: usize> PidGravity<N> {
    pub(super) fn build(b: &mut Build<'_, N>) -> Result<Self, ConfigError> {
        Ok(Self {
            kp: b.joints("kp")?,
            ki: b.joints("ki")?,
            kv: b.joints("kv")?,
            i_max: b.joints("i_max")?,
        })
    }
}
