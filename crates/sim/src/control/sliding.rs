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

use super::{ControlInput, ControlLaw, LawInput, LawText, Lyapunov};
use crate::linalg::Vector;
use crate::real::{add, diag, each, sub, Fun, Real};

use super::{Build, LawSpec};
use crate::error::ConfigError;
use crate::params::{DefaultRule as D, ParamSpec, Range, Shape};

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
    #[inline(always)]
    pub fn apply<T: Real>(self, s: T) -> T {
        match self {
            Self::Sign => s.sign(),
            Self::Sat { phi } => (s / T::splat(phi)).clamp(T::splat(-1.0), T::splat(1.0)),
            Self::Tanh { phi } => (s / T::splat(phi)).fun(Fun::Tanh),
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
    fn as_text(&self, joints: usize) -> Result<LawText, String> {
        let (switch, phi) = match self.switch {
            Switch::Sign => ("sign(s)", None),
            Switch::Sat { phi } => ("sat(s, phi)", Some(phi)),
            Switch::Tanh { phi } => ("tanh(s/phi)", Some(phi)),
        };
        let tau = format!(
            "let s = lambda*e + de;  # the surface (33)\n\
             M*(ddqr - lambda*de - k*{switch}) + g + C*dq + B*dq"
        );
        let mut t = LawText::new(&tau)
            .v("let s = lambda*e + de;\n0.5*dot(s, s)")
            .gain("lambda", &self.lambda, joints, "1/s")
            .gain("k", &self.k, joints, "rad/s²");
        if let Some(phi) = phi {
            t = t.param("phi", &[phi], "rad/s");
        }
        Ok(t)
    }

    #[inline(always)]
    fn torque<T: Real>(&self, x: &LawInput<'_, T, N>) -> [T; N] {
        let de = x.error_rate();
        let s = add(&diag(&self.lambda, &x.error()), &de);
        let sw: [T; N] = each(|i| self.switch.apply(s[i]));
        let accel = sub(&sub(x.rddq, &diag(&self.lambda, &de)), &diag(&self.k, &sw));
        x.sliding_dynamics(&accel)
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
        "k",
        "rad/s²",
        Shape::PerJoint,
        Range::open(0.0, 1.0e4),
        D::Value(1.0),
        "reaching gain k_i of dS/dt = −K sign(S), t_r = |S(0)|/k; seed 000 eqs. (36), (45)",
    )
    .log(),
    ParamSpec::new(
        "switch",
        "",
        Shape::Choice(&["sign", "sat", "tanh"]),
        Range::closed(0.0, 0.0),
        D::Word("sign"),
        "switching function of law (49): sign chatters; sat/tanh add a boundary layer φ (seed 000, conclusions)",
    ),
    ParamSpec::new(
        "phi",
        "rad/s",
        Shape::Scalar,
        Range::open(0.0, 10.0),
        D::Value(0.05),
        "boundary-layer width φ of sat(S/φ) and tanh(S/φ)",
    )
    .log(),
];

/// Law (49) in the registry.
pub(super) const SPEC: LawSpec = LawSpec {
    key: "sliding",
    label: "Sliding mode (49)",
    params: PARAMS,
    surface_slope: Some("lambda"),
    alternatives: None,
};

impl<const N: usize> Sliding<N> {
    pub(super) fn build(b: &mut Build<'_, N>) -> Result<Self, ConfigError> {
        let phi = b.scalar("phi")?;
        Ok(Self {
            lambda: b.joints("lambda")?,
            k: b.joints("k")?,
            switch: match b.word("switch")? {
                "sat" => Switch::Sat { phi },
                "tanh" => Switch::Tanh { phi },
                _ => Switch::Sign,
            },
        })
    }
}
