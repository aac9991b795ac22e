//! Seed 000 Lyapunov law (19), from the candidate (10):
//! `V = ½ ėᵀ M ė + ½ cosh(e)ᵀ α cosh(e)`,
//! `τ = M θ̈_d + C θ̇_d + g − diag(sinh e) α cosh e − ė`.
//! The feedback term is exactly `∇_e` of the potential part (for symmetric `α`), so in the
//! nominal case `V̇ = −ėᵀė` (eq. (18)). Note that `V` does not vanish at `e = 0`
//! (`cosh 0 = 1`): its minimum is `½ 1ᵀα1`, as printed.

use super::{ControlInput, ControlLaw, LawInput, LawText, Lyapunov};
use crate::fmath;
use crate::linalg::{Matrix, Vector};
use crate::real::{gain_vec, mul, sub, Real};

use super::{Build, LawSpec};
use crate::error::ConfigError;
use crate::params::{DefaultRule as D, ParamSpec, Range, Shape};

/// Law (19) with a symmetric positive definite gain `α`.
#[derive(Clone, Debug, PartialEq)]
pub struct LyapunovCosh<const N: usize> {
    /// `α`, symmetric positive definite.
    pub alpha: Matrix<N>,
}

impl<const N: usize> LyapunovCosh<N> {
    #[inline(always)]
    fn gradient(&self, e: &Vector<N>) -> (Vector<N>, Vector<N>) {
        let (mut sh, mut ch) = (Vector::<N>::zeros(), Vector::<N>::zeros());
        for i in 0..N {
            (sh[i], ch[i]) = fmath::sinh_cosh(e[i]);
        }
        let grad = sh.component_mul(&(self.alpha * ch));
        (grad, ch)
    }
}

impl<const N: usize> ControlLaw<N> for LyapunovCosh<N> {
    fn as_text(&self, joints: usize) -> Result<LawText, String> {
        use super::text::{TRACKING_FEEDFORWARD as FF, TRACKING_KINETIC as VK};
        LawText::new(&format!("{FF} - sinh(e)*(alpha*cosh(e)) - de"))
            .v(&format!("{VK} + 0.5*dot(cosh(e), alpha*cosh(e))"))
            .diagonal("alpha", &self.alpha, joints, "N·m")
    }

    #[inline(always)]
    fn torque<T: Real>(&self, x: &LawInput<'_, T, N>) -> [T; N] {
        let e = x.error();
        let (mut sh, mut ch) = ([T::zero(); N], [T::zero(); N]);
        for i in 0..N {
            (sh[i], ch[i]) = e[i].sinh_cosh();
        }
        let grad = mul(&sh, &gain_vec(&self.alpha, &ch));
        sub(&sub(&x.tracking_feedforward(), &grad), &x.error_rate())
    }

    fn lyapunov(&self, x: &ControlInput<'_, N>, ddq: &Vector<N>) -> Option<Lyapunov> {
        let e = x.error();
        let (grad, ch) = self.gradient(&e);
        let (vk, vkdot) = x.tracking_kinetic(ddq);
        Some(Lyapunov {
            v: vk + 0.5 * ch.dot(&(self.alpha * ch)),
            vdot: vkdot + grad.dot(&x.error_rate()),
        })
    }
}

pub(super) const ALPHA: ParamSpec = ParamSpec::new(
    "alpha",
    "N·m",
    Shape::Matrix,
    Range::open(0.0, 1.0e4),
    D::Value(0.3),
    "gain α of the potential term, symmetric positive definite; seed 000 eqs. (10), (20), (22), default 0.3 I (section 5.3)",
)
.log();

/// Law (19) in the registry.
pub(super) const SPEC: LawSpec = LawSpec {
    key: "lyapunov_cosh",
    label: "Lyapunov cosh (19)",
    params: &[ALPHA],
    surface_slope: None,
    alternatives: None,
};

impl<const N: usize> LyapunovCosh<N> {
    pub(super) fn build(b: &mut Build<'_, N>) -> Result<Self, ConfigError> {
        Ok(Self {
            alpha: b.spd_matrix("alpha")?,
        })
    }
}
