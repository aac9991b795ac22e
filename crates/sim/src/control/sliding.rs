//! Seed 000 sliding-mode law (49), designed in section 4 (eq. (33)–(48)):
//! `S = Λ e + ė`, reaching law `Ṡ = −K sign(S)` (45)–(46), and
//! `τ = −M (Λ ė − θ̈_d) + g + C θ̇ − M K sign(S)` (+ `B θ̇` when the model has friction, so
//! that the plant's `Φ` of eq. (40) is cancelled exactly). With it, each `S_i` reaches zero
//! at `t_r = |S_i(0)| / k_i` (eq. (36)) and then `e_i` decays as `exp(−λ_i t)` (eq. (51)).
//! `V = ½ SᵀS`, `V̇ = SᵀṠ` with `Ṡ = Λ ė + ë` from the actual acceleration.
//!
//! The switching function is selectable: `sign` (with `sign(0) = 0`) chatters under sampled
//! control; `sat(S/φ)` and `tanh(S/φ)` give a boundary layer of width `φ` (the seed's
//! recommendation in its conclusions).

use super::{ControlInput, ControlLaw, Lyapunov};
use crate::fmath;
use crate::linalg::Vector;

/// Switching function of the discontinuous term.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Switch {
    /// `sign(S)`, `sign(0) = 0`.
    Sign,
    /// `sat(S/φ)`: linear inside `|S| < φ`.
    Sat {
        /// Boundary-layer width `φ > 0`.
        phi: f64,
    },
    /// `tanh(S/φ)`.
    Tanh {
        /// Boundary-layer width `φ > 0`.
        phi: f64,
    },
}

impl Switch {
    /// Applies the switching function to one component.
    #[inline]
    pub fn apply(self, s: f64) -> f64 {
        match self {
            Self::Sign => {
                if s > 0.0 {
                    1.0
                } else if s < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }
            Self::Sat { phi } => (s / phi).clamp(-1.0, 1.0),
            Self::Tanh { phi } => fmath::tanh(s / phi),
        }
    }
}

/// Law (49) with diagonal `Λ` and `K`.
#[derive(Clone, Debug, PartialEq)]
pub struct Sliding<const N: usize> {
    /// Diagonal of `Λ` (1/s), positive.
    pub lambda: Vector<N>,
    /// Diagonal of `K` (rad/s²), positive.
    pub k: Vector<N>,
    /// Switching function.
    pub switch: Switch,
}

impl<const N: usize> Sliding<N> {
    #[inline]
    fn surface(&self, e: &Vector<N>, de: &Vector<N>) -> Vector<N> {
        self.lambda.component_mul(e) + de
    }
}

impl<const N: usize> ControlLaw<N> for Sliding<N> {
    #[inline(always)]
    fn torque(&self, x: &ControlInput<'_, N>) -> Vector<N> {
        let de = x.error_rate();
        let s = self.surface(&x.error(), &de);
        let sw = s.map(|v| self.switch.apply(v));
        let d = x.dynamics;
        let accel = x.reference.ddq - self.lambda.component_mul(&de) - self.k.component_mul(&sw);
        x.plus_friction(d.inertia * accel + d.gravity + d.coriolis * x.dq, x.dq)
    }

    fn lyapunov(&self, x: &ControlInput<'_, N>, ddq: &Vector<N>) -> Option<Lyapunov> {
        let de = x.error_rate();
        let s = self.surface(&x.error(), &de);
        let sdot = self.lambda.component_mul(&de) + (ddq - x.reference.ddq);
        Some(Lyapunov {
            v: 0.5 * s.dot(&s),
            vdot: s.dot(&sdot),
        })
    }

    #[inline]
    fn sliding_surface(&self, x: &ControlInput<'_, N>) -> Option<Vector<N>> {
        Some(self.surface(&x.error(), &x.error_rate()))
    }
}
