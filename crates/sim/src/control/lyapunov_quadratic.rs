//! Seed 000 Lyapunov law (23), from the candidate (22):
//! `V = ½ ėᵀ M ė + eᵀ α e`, `τ = M θ̈_d + C θ̇_d + g − 2 α e − ė`.
//! Consistent as printed (for symmetric `α`): nominal `V̇ = −ėᵀė`.

use super::{ControlInput, ControlLaw, LawInput, LawText, Lyapunov};
use crate::linalg::{Matrix, Vector};
use crate::real::{gain_vec, scale, sub, Real};

use super::lyapunov_cosh::ALPHA;
use super::{Build, LawSpec};
use crate::error::ConfigError;

/// Law (23).
#[derive(Clone, Debug, PartialEq)]
pub struct LyapunovQuadratic<const N: usize> {
    /// `α`, symmetric positive definite.
    pub alpha: Matrix<N>,
}

impl<const N: usize> ControlLaw<N> for LyapunovQuadratic<N> {
    fn as_text(&self, joints: usize) -> Result<LawText, String> {
        use super::text::{TRACKING_FEEDFORWARD as FF, TRACKING_KINETIC as VK};
        LawText::new(&format!("{FF} - 2*alpha*e - de"))
            .v(&format!("{VK} + dot(e, alpha*e)"))
            .diagonal("alpha", &self.alpha, joints, "N·m")
    }

    #[inline(always)]
    fn torque<T: Real>(&self, x: &LawInput<'_, T, N>) -> [T; N] {
        let ae = scale(2.0, &gain_vec(&self.alpha, &x.error()));
        sub(&sub(&x.tracking_feedforward(), &ae), &x.error_rate())
    }

    fn lyapunov(&self, x: &ControlInput<'_, N>, ddq: &Vector<N>) -> Option<Lyapunov> {
        let e = x.error();
        let ae = self.alpha * e;
        let (vk, vkdot) = x.tracking_kinetic(ddq);
        Some(Lyapunov {
            v: vk + e.dot(&ae),
            vdot: vkdot + 2.0 * ae.dot(&x.error_rate()),
        })
    }
}

/// Law (23) in the registry.
pub(super) const SPEC: LawSpec = LawSpec {
    key: "lyapunov_quadratic",
    label: "Lyapunov quadratic (23)",
    params: &[ALPHA],
    surface_slope: None,
    alternatives: None,
};

impl<const N: usize> LyapunovQuadratic<N> {
    pub(super) fn build(b: &mut Build<'_, N>) -> Result<Self, ConfigError> {
        Ok(Self {
            alpha: b.spd_matrix("alpha")?,
        })
    }
}
