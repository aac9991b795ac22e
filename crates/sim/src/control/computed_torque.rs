//! Computed torque (inverse dynamics) tracking control:
//! `τ = M (q̈_d − K_v ė − K_p e) + C q̇ + g + B q̇`, `e = q − q_d`, which makes
//! `ë + K_v ė + K_p e = 0`. Not in the seeds; a reference point for the others.
//! `V = ½ ėᵀė + ½ eᵀ K_p e`, nominal `V̇ = −ėᵀ K_v ė`.

use super::{ControlInput, ControlLaw, Lyapunov};
use crate::linalg::Vector;

/// Computed torque with diagonal gains.
#[derive(Clone, Debug, PartialEq)]
pub struct ComputedTorque<const N: usize> {
    /// Proportional gains (1/s²).
    pub kp: Vector<N>,
    /// Derivative gains (1/s).
    pub kv: Vector<N>,
}

impl<const N: usize> ControlLaw<N> for ComputedTorque<N> {
    #[inline(always)]
    fn torque(&self, x: &ControlInput<'_, N>) -> Vector<N> {
        let d = x.dynamics;
        let a = x.reference.ddq
            - self.kv.component_mul(&x.error_rate())
            - self.kp.component_mul(&x.error());
        x.plus_friction(d.inertia * a + d.coriolis * x.dq + d.gravity, x.dq)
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
