//! Computed torque (inverse dynamics) tracking control:
//! `τ = M (q̈_d − K_v ė − K_p e) + C q̇ + g + B q̇`, `e = q − q_d`, which makes
//! `ë + K_v ė + K_p e = 0`. Not in the seeds; a reference point for the others.
//! `V = ½ ėᵀė + ½ eᵀ K_p e`, nominal `V̇ = −ėᵀ K_v ė`.

use super::{ControlInput, ControlLaw, LawInput, LawText, Lyapunov};
use crate::linalg::Vector;
use crate::real::{add, diag, mat_vec, sub, Real};

use super::{Build, LawSpec};
use crate::error::ConfigError;
use crate::params::{DefaultRule as D, ParamSpec, Range, Shape};

/// Computed torque with diagonal gains.
#[derive(Clone, Debug, PartialEq)]
pub struct ComputedTorque<const N: usize> {
    /// Proportional gains (1/s²).
    pub kp: Vector<N>,
    /// Derivative gains (1/s).
    pub kv: Vector<N>,
}

impl<const N: usize> ControlLaw<N> for ComputedTorque<N> {
    fn as_text(&self, joints: usize) -> Result<LawText, String> {
        Ok(LawText::new("M*(ddqr - kv*de - kp*e) + C*dq + g + B*dq")
            .v("0.5*dot(de, de) + 0.5*dot(e, kp*e)")
            .gain("kp", &self.kp, joints, "1/s²")
            .gain("kv", &self.kv, joints, "1/s"))
    }

    #[inline(always)]
    fn torque<T: Real>(&self, x: &LawInput<'_, T, N>) -> [T; N] {
        let a = sub(
            &sub(x.rddq, &diag(&self.kv, &x.error_rate())),
            &diag(&self.kp, &x.error()),
        );
        let m = add(&mat_vec(x.inertia, &a), &mat_vec(x.coriolis, x.dq));
        x.plus_friction(add(&m, x.gravity), x.dq)
    }

    fn lyapunov(&self, x: &ControlInput<'_, N>, ddq: &Vector<N>) -> Option<Lyapunov> {
        let e = x.error();
        let de = x.error_rate();
        let dde = ddq - x.reference.ddq;
        let ke = self.kp.component_mul(&e);
        Some(Lyapunov {
            v: 0.5 * de.dot(&de) + 0.5 * e.dot(&ke),
            vdot: de.dot(&dde) + ke.dot(&de),
        })
    }
}

const PARAMS: &[ParamSpec] = &[
    ParamSpec::new(
        "kp",
        "1/s²",
        Shape::PerJoint,
        Range::closed(0.0, 1.0e6),
        D::Value(100.0),
        "proportional gain of computed torque τ = M(d²q_d/dt² − Kv ė − Kp e) + C dq/dt + g",
    )
    .log(),
    ParamSpec::new(
        "kv",
        "1/s",
        Shape::PerJoint,
        Range::closed(0.0, 1.0e5),
        D::Value(20.0),
        "derivative gain of computed torque",
    )
    .log(),
];

/// Computed torque in the registry.
pub(super) const SPEC: LawSpec = LawSpec {
    key: "computed_torque",
    label: "Computed torque",
    params: PARAMS,
    surface_slope: None,
    alternatives: None,
};

impl<const N: usize> ComputedTorque<N> {
    pub(super) fn build(b: &mut Build<'_, N>) -> Result<Self, ConfigError> {
        Ok(Self {
            kp: b.joints("kp")?,
            kv: b.joints("kv")?,
        })
    }
}
