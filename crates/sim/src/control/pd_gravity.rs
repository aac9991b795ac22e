//! PD with gravity compensation, seed 003's baseline ("PD clásico"):
//! `τ = K_p q̃ + K_v (q̇_d − q̇) + g(q)` with `q̃ = q_d − q` (for a setpoint, `q̇_d = 0` and this
//! is the classical `K_p q̃ − K_v q̇ + g`). Energy function (Takegaki–Arimoto, seed 003 ref. [23]):
//! `V = ½ q̇ᵀ M q̇ + ½ q̃ᵀ K_p q̃`; nominal `V̇ = −q̇ᵀ (K_v + B) q̇` for a setpoint.

use super::{ControlInput, ControlLaw, Lyapunov};
use crate::linalg::Vector;

/// PD + gravity with diagonal gains.
#[derive(Clone, Debug, PartialEq)]
pub struct PdGravity<const N: usize> {
    /// Proportional gains (N m/rad).
    pub kp: Vector<N>,
    /// Derivative gains (N m s/rad).
    pub kv: Vector<N>,
}

impl<const N: usize> ControlLaw<N> for PdGravity<N> {
    #[inline(always)]
    fn torque(&self, x: &ControlInput<'_, N>) -> Vector<N> {
        let qt = x.reference.q - x.q;
        let dqt = x.reference.dq - x.dq;
        self.kp.component_mul(&qt) + self.kv.component_mul(&dqt) + x.dynamics.gravity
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
