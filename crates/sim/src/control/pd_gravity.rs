//! PD with gravity compensation, seed 003's baseline ("PD clásico"):
//! `τ = K_p q̃ + K_v (q̇_d − q̇) + g(q)` with `q̃ = q_d − q` (for a setpoint, `q̇_d = 0` and this
//! is the classical `K_p q̃ − K_v q̇ + g`). Energy function (Takegaki–Arimoto, seed 003 ref. [23]):
//! `V = ½ q̇ᵀ M q̇ + ½ q̃ᵀ K_p q̃`; nominal `V̇ = −q̇ᵀ (K_v + B) q̇` for a setpoint.

use super::{ControlInput, ControlLaw, LawInput, LawText, Lyapunov};
use crate::linalg::Vector;
use crate::real::{arr, each, Real};

use super::{Build, LawSpec};
use crate::error::ConfigError;
use crate::params::{DefaultRule as D, ParamSpec, Range, Shape};

/// PD + gravity with diagonal gains.
#[derive(Clone, Debug, PartialEq)]
pub struct PdGravity<const N: usize> {
    /// Proportional gains (N m/rad).
    pub kp: Vector<N>,
    /// Derivative gains (N m s/rad).
    pub kv: Vector<N>,
}

impl<const N: usize> ControlLaw<N> for PdGravity<N> {
    /// `-kp*e - kv*de + g`: the same products and sums (`K_p q̃ = −K_p e` exactly).
    fn as_text(&self, joints: usize) -> Result<LawText, String> {
        Ok(LawText::new("-kp*e - kv*de + g")
            .v("0.5*dot(dq, M*dq) + 0.5*dot(e, kp*e)")
            .gain("kp", &self.kp, joints, "N·m/rad")
            .gain("kv", &self.kv, joints, "N·m·s/rad"))
    }

    /// `τ` reads `g` and the errors, never `C`.
    #[inline(always)]
    fn reads_coriolis(&self) -> bool {
        false
    }

    #[inline(always)]
    fn torque<T: Real>(&self, x: &LawInput<'_, T, N>) -> [T; N] {
        let (kp, kv) = (arr(&self.kp), arr(&self.kv));
        each(|i| {
            T::splat(kp[i]) * (x.rq[i] - x.q[i])
                + T::splat(kv[i]) * (x.rdq[i] - x.dq[i])
                + x.gravity[i]
        })
    }

    fn lyapunov(&self, x: &ControlInput<'_, N>, ddq: &Vector<N>) -> Option<Lyapunov> {
        let m = &x.dynamics.inertia;
        let qt = x.reference.q - x.q;
        let dqt = x.reference.dq - x.dq;
        let kq = self.kp.component_mul(&qt);
        Some(Lyapunov {
            v: 0.5 * x.dq.dot(&(m * x.dq)) + 0.5 * qt.dot(&kq),
            vdot: x.dq.dot(&(m * ddq)) + 0.5 * x.dq.dot(&(x.inertia_rate() * x.dq)) + kq.dot(&dqt),
        })
    }
}

const PARAMS: &[ParamSpec] = &[
    ParamSpec::new(
        "kp",
        "N·m/rad",
        Shape::PerJoint,
        Range::closed(0.0, 1.0e6),
        D::Value(10.0),
        "proportional gain of τ = Kp (q_d − q) − Kv dq/dt + g(q) (classical PD + gravity, seed 003's baseline)",
    )
    .log(),
    ParamSpec::new(
        "kv",
        "N·m·s/rad",
        Shape::PerJoint,
        Range::closed(0.0, 1.0e5),
        D::Value(2.0),
        "derivative gain of PD + gravity",
    )
    .log(),
];

/// PD + gravity in the registry.
pub(super) const SPEC: LawSpec = LawSpec {
    key: "pd_gravity",
    label: "PD + gravity",
    params: PARAMS,
    surface_slope: None,
    alternatives: None,
};

impl<const N: usize> PdGravity<N> {
    pub(super) fn build(b: &mut Build<'_, N>) -> Result<Self, ConfigError> {
        Ok(Self {
            kp: b.joints("kp")?,
            kv: b.joints("kv")?,
        })
    }
}
