//! Super-twisting sliding mode on seed 000's surface `S = Λe + ė` (eq. (33)), the standard
//! second-order remedy for the chattering of law (49): the discontinuity moves from the
//! command into the derivative of the law's own state, so the command is continuous.
//!
//! `τ = −M (Λ ė − θ̈_d) + g + C θ̇ + M u` (+ `B θ̇` with friction), law (49) with its
//! `−K sign(S)` replaced by the super-twisting term, per joint,
//! `u = −k1 |S|^½ sign(S) + v`, `v̇ = −k2 sign(S)`, with `v` the law's own state. With the
//! model exact, `Ṡ = u`: the unperturbed super-twisting algorithm, which brings `S` and `Ṡ` to
//! zero in finite time for any `k1, k2 > 0` (Levant 1993), and under a perturbation of
//! Lipschitz constant `L` for `k2 > L`, `k1` large enough (`k1 = 1.5 √L`, `k2 = 1.1 L` is the
//! usual choice). On the surface `e` then decays as `exp(−λ t)`, as with (49).
//!
//! `V` is Moreno and Osorio's (2008) strict Lyapunov function of the algorithm, joint by
//! joint, `V = Σ 2 k2 |S| + ½ v² + ½ (k1 |S|^½ sign S − v)²`, and `V̇` its exact derivative along
//! the actual closed loop (`Ṡ = Λ ė + ë` from the plant's acceleration, `v̇ = −k2 sign S`).
//! `V` is not differentiable at `S = 0`: there the `∂V/∂S` term of that joint is left out
//! (a set of zero measure in time, except once on the surface, where `Ṡ = 0` too).

use super::{Build, ControlInput, ControlLaw, LawInput, LawSpec, LawText, Lyapunov};
use crate::error::ConfigError;
use crate::linalg::Vector;
use crate::params::{DefaultRule as D, ParamSpec, Range, Shape};
use crate::real::{add, diag, each, sub, Real};

/// Super-twisting with diagonal `Λ` and per-joint gains.
#[derive(Clone, Debug, PartialEq)]
pub struct SuperTwisting<const N: usize> {
    /// Diagonal of `Λ` (1/s), positive.
    pub lambda: Vector<N>,
    /// `k1 > 0`, the gain of `|S|^½ sign(S)`.
    pub k1: Vector<N>,
    /// `k2 > 0`, the gain of `v̇ = −k2 sign(S)` (rad/s³).
    pub k2: Vector<N>,
}

/// `sign(x)` with `sign(0) = 0`.
#[inline(always)]
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl<const N: usize> SuperTwisting<N> {
    #[inline(always)]
    fn surface(&self, x: &ControlInput<'_, N>) -> Vector<N> {
        self.lambda.component_mul(&x.error()) + x.error_rate()
    }
}

impl<const N: usize> ControlLaw<N> for SuperTwisting<N> {
    fn as_text(&self, _joints: usize) -> Result<LawText, String> {
        Err(
            "this law has a state of its own (an integral), which a law written as text \
             does not have"
                .into(),
        )
    }

    const STATEFUL: bool = true;

    #[inline(always)]
    fn torque<T: Real>(&self, x: &LawInput<'_, T, N>) -> [T; N] {
        let de = x.error_rate();
        let s = add(&diag(&self.lambda, &x.error()), &de);
        let u: [T; N] = each(|i| T::splat(-self.k1[i]) * s[i].abs().sqrt() * s[i].sign() + x.z[i]);
        let accel = add(&sub(x.rddq, &diag(&self.lambda, &de)), &u);
        x.sliding_dynamics(&accel)
    }

    /// `v̇ = −k2 sign(S)`.
    #[inline(always)]
    fn state_rate<T: Real>(&self, x: &LawInput<'_, T, N>) -> [T; N] {
        let s = add(&diag(&self.lambda, &x.error()), &x.error_rate());
        each(|i| T::splat(-self.k2[i]) * s[i].sign())
    }

    fn lyapunov(&self, x: &ControlInput<'_, N>, ddq: &Vector<N>) -> Option<Lyapunov> {
        let s = self.surface(x);
        let sdot = self.lambda.component_mul(&x.error_rate()) + (ddq - x.reference.ddq);
        let (mut v, mut vdot) = (0.0, 0.0);
        for i in 0..N {
            let (k1, k2, vi) = (self.k1[i], self.k2[i], x.z[i]);
            let root = s[i].abs().sqrt();
            let phi = k1 * root * sign(s[i]) - vi;
            v += 2.0 * k2 * s[i].abs() + 0.5 * vi * vi + 0.5 * phi * phi;
            let vi_dot = -k2 * sign(s[i]);
            if s[i] != 0.0 {
                let dv_ds = 2.0 * k2 * sign(s[i]) + phi * k1 / (2.0 * root);
                vdot += dv_ds * sdot[i];
            }
            vdot += (vi - phi) * vi_dot;
        }
        Some(Lyapunov { v, vdot })
    }

    #[inline]
    fn sliding_surface(&self, x: &ControlInput<'_, N>) -> Option<Vector<N>> {
        Some(self.surface(x))
    }
}

const PARAMS: &[ParamSpec] = &[
    ParamSpec::new(
        "lambda",
        "1/s",
        Shape::PerJoint,
        Range::open(0.0, 1.0e3),
        D::Value(1.0),
        "slope λ_i of the sliding surface S = Λe + ė; seed 000 eq. (33)",
    )
    .log(),
    ParamSpec::new(
        "k1",
        "rad^½/s^1.5",
        Shape::PerJoint,
        Range::open(0.0, 1.0e4),
        D::Value(1.5),
        "gain k1 of u = −k1 |S|^½ sign(S) + v (super-twisting; k1 = 1.5 √L for a perturbation of Lipschitz constant L)",
    )
    .log(),
    ParamSpec::new(
        "k2",
        "rad/s³",
        Shape::PerJoint,
        Range::open(0.0, 1.0e5),
        D::Value(1.1),
        "gain k2 of dv/dt = −k2 sign(S) (super-twisting; k2 = 1.1 L)",
    )
    .log(),
];

/// Super-twisting in the registry.
pub(super) const SPEC: LawSpec = LawSpec {
    key: "super_twisting",
    label: "Super-twisting sliding mode",
    params: PARAMS,
    surface_slope: Some("lambda"),
    alternatives: None,
};

impl<const N: usize> SuperTwisting<N> {
    pub(super) fn build(b: &mut Build<'_, N>) -> Result<Self, ConfigError> {
        Ok(Self {
            lambda: b.joints("lambda")?,
            k1: b.joints("k1")?,
            k2: b.joints("k2")?,
        })
    }
}
