//! Seed 000 Lyapunov law (21), from the candidate (20):
//! `V = ½ ėᵀ M ė + ln(cosh e)ᵀ α ln(cosh e)`.
//!
//! ## Erratum (both readings offered)
//! `∇_e` of the potential part of (20) is `2 diag(tanh e) α ln cosh e`, but the printed law
//! (21) uses `diag(tanh e) α ln cosh e` — half of it. With the printed law and the full (20),
//! `V̇ = −ėᵀė + ėᵀ diag(tanh e) α ln cosh e`, which is **not** negative semidefinite, so
//! "the analogous reasoning" of the seed does not hold as written. The printed law is,
//! however, exactly the gradient law for the potential `½ ln(cosh e)ᵀ α ln(cosh e)`, i.e. the
//! gradient reading at `α/2` (the runs are bit-identical, test
//! `printed_21_is_the_gradient_law_at_half_alpha`): it does not stall, it converges at half
//! the rate. Both readings converge slowly because the feedback `tanh e · ln cosh e ≈ e³/2`
//! is cubic near `e = 0` (the seed's figures 6 and 9 end before the error is small).
//! [`LogCoshVariant::Gradient`] uses the factor 2 and recovers `V̇ = −ėᵀė` for (20).

use super::{ControlInput, ControlLaw, LawInput, LawText, Lyapunov};
use crate::fmath;
use crate::linalg::{Matrix, Vector};
use crate::real::{each, gain_vec, mul, scale, sub, Fun, Real};

use super::lyapunov_cosh::ALPHA;
use super::{Build, LawSpec};
use crate::error::ConfigError;
use crate::params::{DefaultRule as D, ParamSpec, Range, Shape};

/// Which feedback term law (21) uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LogCoshVariant {
    /// `diag(tanh e) α ln cosh e`, as printed in (21).
    #[default]
    Printed,
    /// `2 diag(tanh e) α ln cosh e`, the gradient of (20).
    Gradient,
}

/// Law (21).
#[derive(Clone, Debug, PartialEq)]
pub struct LyapunovLogCosh<const N: usize> {
    /// `α`, symmetric positive definite.
    pub alpha: Matrix<N>,
    /// Printed or gradient-consistent feedback.
    pub variant: LogCoshVariant,
}

impl<const N: usize> LyapunovLogCosh<N> {
    /// `(diag(tanh e) α ln cosh e, ln cosh e)`.
    #[inline]
    fn half_gradient(&self, e: &Vector<N>) -> (Vector<N>, Vector<N>) {
        let lc = e.map(log_cosh);
        (e.map(fmath::tanh).component_mul(&(self.alpha * lc)), lc)
    }
}

/// [`log_cosh`] of every element of `x` (the same operations, so the same bits).
#[inline(always)]
fn log_cosh_of<T: Real>(x: T) -> T {
    let a = x.abs();
    a + (T::splat(-2.0) * a).fun(Fun::Exp).fun(Fun::Ln1p) - T::splat(std::f64::consts::LN_2)
}

/// `ln cosh x`, accurate for large `|x|` (no overflow).
#[inline]
pub(crate) fn log_cosh(x: f64) -> f64 {
    let a = x.abs();
    a + fmath::ln_1p(fmath::exp(-2.0 * a)) - std::f64::consts::LN_2
}

impl<const N: usize> ControlLaw<N> for LyapunovLogCosh<N> {
    fn as_text(&self, joints: usize) -> Result<LawText, String> {
        use super::text::{TRACKING_FEEDFORWARD as FF, TRACKING_KINETIC as VK};
        let factor = match self.variant {
            LogCoshVariant::Printed => "",
            LogCoshVariant::Gradient => "2*",
        };
        LawText::new(&format!(
            "let lc = ln(cosh(e));\n{FF} - {factor}tanh(e)*(alpha*lc) - de"
        ))
        .v(&format!("let lc = ln(cosh(e));\n{VK} + dot(lc, alpha*lc)"))
        .diagonal("alpha", &self.alpha, joints, "N·m")
    }

    #[inline(always)]
    fn torque<T: Real>(&self, x: &LawInput<'_, T, N>) -> [T; N] {
        let e = x.error();
        let lc: [T; N] = each(|i| log_cosh_of(e[i]));
        let th: [T; N] = each(|i| e[i].fun(Fun::Tanh));
        let half = mul(&th, &gain_vec(&self.alpha, &lc));
        let feedback = match self.variant {
            LogCoshVariant::Printed => half,
            LogCoshVariant::Gradient => scale(2.0, &half),
        };
        sub(&sub(&x.tracking_feedforward(), &feedback), &x.error_rate())
    }

    fn lyapunov(&self, x: &ControlInput<'_, N>, ddq: &Vector<N>) -> Option<Lyapunov> {
        let (half, lc) = self.half_gradient(&x.error());
        let (vk, vkdot) = x.tracking_kinetic(ddq);
        Some(Lyapunov {
            v: vk + lc.dot(&(self.alpha * lc)),
            vdot: vkdot + 2.0 * half.dot(&x.error_rate()),
        })
    }
}

const PARAMS: &[ParamSpec] = &[
    ALPHA,
    ParamSpec::new(
        "variant",
        "",
        Shape::Choice(&["printed", "gradient"]),
        Range::closed(0.0, 0.0),
        D::Word("printed"),
        "law (21) as printed, or with the factor 2 of the gradient of (20)",
    ),
];

/// Law (21) in the registry.
pub(super) const SPEC: LawSpec = LawSpec {
    key: "lyapunov_logcosh",
    label: "Lyapunov log-cosh (21)",
    params: PARAMS,
    surface_slope: None,
    alternatives: None,
};

impl<const N: usize> LyapunovLogCosh<N> {
    pub(super) fn build(b: &mut Build<'_, N>) -> Result<Self, ConfigError> {
        Ok(Self {
            alpha: b.spd_matrix("alpha")?,
            variant: match b.word("variant")? {
                "gradient" => LogCoshVariant::Gradient,
                _ => LogCoshVariant::Printed,
            },
        })
    }
}
