//! Seed 003's family of bounded regulators with variable gains, eq. (8):
//! `τ = K_p(q̃, q̇) f(q̃) − K_v(q̃, q̇) f(q̇) + g(q)`, `q̃ = q_d − q`.
//!
//! - Bounded function (9): `f(x_i) = tanh(ψ_i x_i) / √(1 + arctan²(ψ_i x_i))`. The seed's
//!   first row prints `√(1 + arctan(ψ1 x1))` without the square; the text, the other rows and
//!   the definitions after (9) all square it, so Brazo squares it (the unsquared form is not
//!   even defined for `ψ x < −tan 1`).
//! - Its derivative (Property 8, eq. (11)) is printed garbled; Brazo uses the derived
//!   `f'(x) = ψ [sech²u / √(1+atan²u) − tanh u · atan u / ((1+u²)(1+atan²u)^{3/2})]`, `u = ψ x`.
//! - Variable gains (13), (15): `k_pi = k̂_pi cosh(s(q̃_i + q̇_i))`, `k_vi = k̂_vi cosh(s(q̃_i + q̇_i))`
//!   with the shapes `s` of (17) `tanh z`, (18) `arctan z`, (19) `z / √(1+z²)`.
//! - Tuning rule (30): `k̂_pi = 2 δ_i √τ_i^max`, `k̂_vi = γ_i √((2 δ_i √τ_i^max + 1)²)
//!   = γ_i (2 δ_i √τ_i^max + 1)`, for `δ_i ∈ (0, ω_i)`, `ω_i = √τ_i^max / 2`, `γ_i ∈ (0, 1)`.
//!   Note: most of Table II's δ lie **outside** that interval for the Table I torque limits
//!   (e.g. δ = 3 with τ^max = 15 N m gives ω = 1.94); Brazo applies the rule as printed and
//!   reports each violation.
//! - Strict Lyapunov function (23)/(24):
//!   `V = ∫_0^q̃ f(σ)ᵀ K_p(σ, q̇) dσ + ½ wᵀ M w`, `w = q̇ − ε0/(1+‖q̃‖) f(q̃)`; the integral is
//!   computed per joint by 24-point Gauss–Legendre quadrature. `ε0 = 0` gives the energy-like
//!   function `½ q̇ᵀMq̇ + ∫…`. `V̇` is the exact time derivative (Leibniz rule, as in (25)),
//!   the `∂/∂q̇` integral of Definition 4 included, evaluated with the actual `q̈`.
//!   The seed defines `V` for a constant `q_d`; with a moving reference Brazo uses
//!   `d q̃/dt = q̇_d − q̇`.

use super::{ControlInput, ControlLaw, LawInput, LawText, Lyapunov};
use crate::fmath;
use crate::linalg::Vector;
use crate::real::{Fun, Real};

use super::config::vector_of;
use super::{Alternatives, Build, LawSpec};
use crate::error::ConfigError;
use crate::params::{DefaultContext, DefaultRule as D, ParamSet, ParamSpec, Range, Reader, Shape};

/// Shape of the variable gains' argument function, seed 003 eq. (17)–(19).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GainShape {
    /// (17) `tanh(q̃ + q̇)`.
    #[default]
    Tanh,
    /// (18) `arctan(q̃ + q̇)`.
    Atan,
    /// (19) `z / √(1 + z²)`, `z = q̃ + q̇`.
    Algebraic,
}

impl GainShape {
    /// `s(z)`.
    #[inline]
    pub fn value(self, z: f64) -> f64 {
        match self {
            Self::Tanh => fmath::tanh(z),
            Self::Atan => fmath::atan(z),
            Self::Algebraic => z / (1.0 + z * z).sqrt(),
        }
    }

    /// [`Shape::value`] of every element of `z` (the same operations, so the same bits).
    #[inline(always)]
    pub fn value_of<T: Real>(self, z: T) -> T {
        match self {
            Self::Tanh => z.fun(Fun::Tanh),
            Self::Atan => z.fun(Fun::Atan),
            Self::Algebraic => z / (T::splat(1.0) + z * z).sqrt(),
        }
    }

    /// `s'(z)`.
    #[inline]
    pub fn derivative(self, z: f64) -> f64 {
        match self {
            Self::Tanh => {
                let c = fmath::cosh(z);
                1.0 / (c * c)
            }
            Self::Atan => 1.0 / (1.0 + z * z),
            Self::Algebraic => fmath::powf(1.0 + z * z, -1.5),
        }
    }
}

/// The bounded function `f` of seed 003 eq. (9) for one joint.
#[inline]
pub fn bounded_f(psi: f64, x: f64) -> f64 {
    let u = psi * x;
    let a = fmath::atan(u);
    fmath::tanh(u) / (1.0 + a * a).sqrt()
}

/// [`bounded_f`] of every element of `x` (the same operations, so the same bits).
#[inline(always)]
pub fn bounded_f_of<T: Real>(psi: f64, x: T) -> T {
    let u = T::splat(psi) * x;
    let a = u.fun(Fun::Atan);
    u.fun(Fun::Tanh) / (T::splat(1.0) + a * a).sqrt()
}

/// `df/dx` of [`bounded_f`] (derived; seed 003 eq. (11) is misprinted).
#[inline]
pub fn bounded_f_derivative(psi: f64, x: f64) -> f64 {
    let u = psi * x;
    let a = fmath::atan(u);
    let w = 1.0 + a * a;
    let c = fmath::cosh(u);
    psi * (1.0 / (c * c * w.sqrt()) - fmath::tanh(u) * a / ((1.0 + u * u) * w * w.sqrt()))
}

/// How `k̂_p`, `k̂_v` were obtained.
#[derive(Clone, Debug, PartialEq)]
pub struct TuningRule {
    /// `δ_i`.
    pub delta: Vec<f64>,
    /// `γ_i`.
    pub gamma: Vec<f64>,
    /// The torque limits the rule used (N m).
    pub torque_max_nm: Vec<f64>,
}

impl TuningRule {
    /// Rule (30): `(k̂_p, k̂_v)` per joint, and a warning for every `δ_i ∉ (0, ω_i)` or
    /// `γ_i ∉ (0, 1)`.
    pub fn gains(&self) -> (Vec<f64>, Vec<f64>, Vec<String>) {
        let mut kp = Vec::new();
        let mut kv = Vec::new();
        let mut warnings = Vec::new();
        for (i, ((&d, &g), &t)) in self
            .delta
            .iter()
            .zip(&self.gamma)
            .zip(&self.torque_max_nm)
            .enumerate()
        {
            let root = t.sqrt();
            let omega = root / 2.0;
            if !(d > 0.0 && d < omega) {
                warnings.push(format!(
                    "joint {}: delta = {d} lies outside rule (30)'s interval (0, {omega:.3}) for \
                     tau_max = {t} N m (omega = sqrt(tau_max)/2); the rule no longer guarantees \
                     unsaturated torques",
                    i + 1
                ));
            }
            if !(g > 0.0 && g < 1.0) {
                warnings.push(format!(
                    "joint {}: gamma = {g} lies outside rule (30)'s interval (0, 1)",
                    i + 1
                ));
            }
            let kp_i = 2.0 * d * root;
            kp.push(kp_i);
            kv.push(g * (kp_i + 1.0));
        }
        (kp, kv, warnings)
    }
}

/// Law (8) with per-joint `ψ`, `k̂_p`, `k̂_v`, gain shape and `ε0`.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundedFamily<const N: usize> {
    /// `ψ_i > 0` of (9).
    pub psi: Vector<N>,
    /// `k̂_pi > 0` of (13).
    pub kp_hat: Vector<N>,
    /// `k̂_vi > 0` of (15).
    pub kv_hat: Vector<N>,
    /// Gain shape (17)–(19).
    pub shape: GainShape,
    /// `ε0 ≥ 0` of the strict Lyapunov function (23).
    pub epsilon0: f64,
}

/// 24-point Gauss–Legendre nodes and weights on [−1, 1] (positive half; symmetric).
const GL_NODES: [f64; 12] = [
    0.064_056_892_862_605_63,
    0.191_118_867_473_616_3,
    0.315_042_679_696_163_4,
    0.433_793_507_626_045_1,
    0.545_421_471_388_839_5,
    0.648_093_651_936_975_6,
    0.740_124_191_578_554_4,
    0.820_001_985_973_903,
    0.886_415_527_004_401,
    0.938_274_552_002_732_8,
    0.974_728_555_971_309_5,
    0.995_187_219_997_021_4,
];
const GL_WEIGHTS: [f64; 12] = [
    0.127_938_195_346_752_2,
    0.125_837_456_346_828_3,
    0.121_670_472_927_803_4,
    0.115_505_668_053_725_6,
    0.107_444_270_115_965_6,
    0.097_618_652_104_113_9,
    0.086_190_161_531_953_3,
    0.073_346_481_411_080_3,
    0.059_298_584_915_436_8,
    0.044_277_438_817_419_8,
    0.028_531_388_628_933_7,
    0.012_341_229_799_987_2,
];

/// `∫_0^x h(σ) dσ` by 24-point Gauss–Legendre.
fn integrate_0_to(x: f64, h: impl Fn(f64) -> f64) -> f64 {
    let half = 0.5 * x;
    let mut s = 0.0;
    for (node, w) in GL_NODES.iter().zip(GL_WEIGHTS.iter()) {
        s += w * (h(half * (1.0 + node)) + h(half * (1.0 - node)));
    }
    s * half
}

impl<const N: usize> BoundedFamily<N> {
    /// `k_p,i(q̃_i, q̇_i)` of eq. (13).
    #[inline]
    pub fn kp(&self, i: usize, qt: f64, dq: f64) -> f64 {
        self.kp_hat[i] * fmath::cosh(self.shape.value(qt + dq))
    }

    /// `k_v,i(q̃_i, q̇_i)` of eq. (15).
    #[inline]
    pub fn kv(&self, i: usize, qt: f64, dq: f64) -> f64 {
        self.kv_hat[i] * fmath::cosh(self.shape.value(qt + dq))
    }

    /// Largest `|τ_i − g_i|` the law can command (N m): `(k̂_p + k̂_v) cosh(s_max) f_max`.
    pub fn torque_bound(&self, i: usize) -> f64 {
        let s_max: f64 = match self.shape {
            GainShape::Tanh | GainShape::Algebraic => 1.0,
            GainShape::Atan => std::f64::consts::FRAC_PI_2,
        };
        // max over u of tanh u / sqrt(1 + atan² u), found numerically once.
        let f_max = (1..4000)
            .map(|k| bounded_f(1.0, f64::from(k) * 0.002))
            .fold(0.0_f64, f64::max);
        (self.kp_hat[i] + self.kv_hat[i]) * fmath::cosh(s_max) * f_max
    }
}

impl<const N: usize> ControlLaw<N> for BoundedFamily<N> {
    /// The torque as text (bit for bit); its strict Lyapunov function (23) is an integral,
    /// which the law language does not write, so the text has no `V`.
    fn as_text(&self, joints: usize) -> Result<LawText, String> {
        let shape = match self.shape {
            GainShape::Tanh => "tanh(z)",
            GainShape::Atan => "atan(z)",
            GainShape::Algebraic => "z/sqrt(1 + z*z)",
        };
        let tau = format!(
            "# seed 003 (13), (15) with f of (9): f(x) = tanh(psi x) / sqrt(1 + atan(psi x)^2)\n\
             let qt = qr - q;\n\
             let u = psi*qt; let a = atan(u); let fq = tanh(u)/sqrt(1 + a*a);\n\
             let w = psi*dq; let b = atan(w); let fv = tanh(w)/sqrt(1 + b*b);\n\
             let z = qt + dq;\n\
             g + cosh({shape})*(kp_hat*fq - kv_hat*fv)"
        );
        Ok(LawText::new(&tau)
            .gain("psi", &self.psi, joints, "1/rad")
            .gain("kp_hat", &self.kp_hat, joints, "N·m")
            .gain("kv_hat", &self.kv_hat, joints, "N·m"))
    }

    /// `τ` reads `g` and the errors, never `C`.
    #[inline(always)]
    fn reads_coriolis(&self) -> bool {
        false
    }

    #[inline(always)]
    fn torque<T: Real>(&self, x: &LawInput<'_, T, N>) -> [T; N] {
        // A loop, not `real::each`: LLVM does not inline a closure of this size, and the
        // call would cost 7 % of a scalar step (and lose the batch engine's features).
        let mut tau = *x.gravity;
        for i in 0..N {
            let qt = x.rq[i] - x.q[i];
            let dq = x.dq[i];
            let psi = self.psi[i];
            let gain = self.shape.value_of(qt + dq).fun(Fun::Cosh);
            let pull = T::splat(self.kp_hat[i]) * bounded_f_of(psi, qt)
                - T::splat(self.kv_hat[i]) * bounded_f_of(psi, dq);
            tau[i] = tau[i] + gain * pull;
        }
        tau
    }

    fn lyapunov(&self, x: &ControlInput<'_, N>, ddq: &Vector<N>) -> Option<Lyapunov> {
        let qt: Vector<N> = x.reference.q - x.q;
        let dqt: Vector<N> = x.reference.dq - x.dq;
        let m = &x.dynamics.inertia;
        let mut integral = 0.0;
        let mut integral_rate = 0.0;
        let mut f = Vector::<N>::zeros();
        let mut gamma = Vector::<N>::zeros();
        for i in 0..N {
            let (psi, dqi) = (self.psi[i], x.dq[i]);
            f[i] = bounded_f(psi, qt[i]);
            gamma[i] = bounded_f_derivative(psi, qt[i]);
            integral += integrate_0_to(qt[i], |s| bounded_f(psi, s) * self.kp(i, s, dqi));
            // ∂/∂q̇_i of the integral (Definition 4).
            let rho = integrate_0_to(qt[i], |s| {
                let z = s + dqi;
                bounded_f(psi, s)
                    * self.kp_hat[i]
                    * fmath::sinh(self.shape.value(z))
                    * self.shape.derivative(z)
            });
            integral_rate += f[i] * self.kp(i, qt[i], dqi) * dqt[i] + rho * ddq[i];
        }
        let norm = qt.norm();
        let a = self.epsilon0 / (1.0 + norm);
        let a_dot = if norm > 0.0 {
            -self.epsilon0 * qt.dot(&dqt) / (norm * (1.0 + norm) * (1.0 + norm))
        } else {
            0.0
        };
        let w = x.dq - a * f;
        let w_dot = ddq - a_dot * f - a * gamma.component_mul(&dqt);
        Some(Lyapunov {
            v: integral + 0.5 * w.dot(&(m * w)),
            vdot: integral_rate + w.dot(&(m * w_dot)) + 0.5 * w.dot(&(x.inertia_rate() * w)),
        })
    }
}

/// The constants of seed 003's bound (27) and ε0 interval (29) for one arm and one law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrictBound {
    /// `n`, the number of joints.
    pub n: f64,
    /// `ρ_l` of Property 7 (10): the largest `ρ` with `ρ |x| / (1 + |x|) ≤ |f(x)|` for every
    /// joint's `ψ` (scalar form), found numerically. The same `f` serves `q̃` and `q̇`, so
    /// `ρ_pl = ρ_vl`.
    pub rho_l: f64,
    /// `κ_ψ = sup |f|` (10) = 0.6487 (at `ψ x ≈ 1.735`; `f` is not monotone).
    pub kappa: f64,
    /// `μ_ψ = sup |f'|` (11) = `max ψ_i` (at `x = 0`).
    pub mu: f64,
    /// `k_c` with `‖C(q, v)‖ ≤ k_c ‖v‖` (spectral norm, sampled over `q` and unit `v`).
    pub k_c: f64,
    /// `β = λ_max M(q)` (sampled over `q`).
    pub beta: f64,
    /// `λ_min B`, `λ_max B` (viscous friction).
    pub b_min: f64,
    pub b_max: f64,
}

/// The largest eigenvalue of a symmetric positive semidefinite matrix, by power iteration.
fn largest_eigenvalue_psd<const N: usize>(m: &crate::linalg::Matrix<N>) -> f64 {
    let mut v = Vector::<N>::from_element(1.0);
    let mut lambda = 0.0;
    for _ in 0..200 {
        let w = m * v;
        let norm = w.norm();
        if norm == 0.0 {
            return 0.0;
        }
        lambda = v.dot(&w) / v.dot(&v);
        v = w / norm;
    }
    lambda.max(0.0)
}

/// `sup_x |f(x)|` of (9) (independent of `ψ`), and the `u = ψ x` where it is reached.
pub fn bounded_f_peak() -> (f64, f64) {
    let mut best = (0.0, 0.0);
    let mut u = 0.0;
    while u < 10.0 {
        let f = bounded_f(1.0, u);
        if f > best.0 {
            best = (f, u);
        }
        u += 1e-4;
    }
    best
}

impl<const N: usize> BoundedFamily<N> {
    /// The constants of (27)–(29) for this law on `robot` (friction from the robot, `k_c` and
    /// `β` sampled over 4096 pseudo-random configurations).
    pub fn strict_bound<R: crate::robot::Robot<N>>(&self, robot: &R) -> StrictBound {
        // ρ_l: inf over x > 0 of f(ψ x)(1 + x)/x, every joint's ψ, on a log grid.
        let mut rho_l = f64::INFINITY;
        for i in 0..N {
            for k in 0..=1600 {
                let x = fmath::powf(10.0, -4.0 + f64::from(k) * 0.005);
                rho_l = rho_l.min(bounded_f(self.psi[i], x) * (1.0 + x) / x);
            }
        }
        let mu = self.psi.iter().copied().fold(0.0_f64, f64::max);
        let mut seed: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut uniform = || {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut k_c, mut beta) = (0.0_f64, 0.0_f64);
        for _ in 0..4096 {
            let q = Vector::<N>::from_fn(|_, _| std::f64::consts::PI * (2.0 * uniform() - 1.0));
            let mut v = Vector::<N>::from_fn(|_, _| 2.0 * uniform() - 1.0);
            let norm = v.norm();
            if norm < 1e-6 {
                continue;
            }
            v /= norm;
            let m = robot.inertia(&q);
            beta = beta.max(largest_eigenvalue_psd(&m));
            let c = robot.coriolis(&q, &v);
            k_c = k_c.max(largest_eigenvalue_psd(&(c.transpose() * c)).sqrt());
        }
        let b = robot.friction();
        StrictBound {
            n: robot.joints() as f64,
            rho_l,
            kappa: bounded_f_peak().0,
            mu,
            k_c,
            beta,
            b_min: b.min(),
            b_max: b.max(),
        }
    }

    /// The upper end of seed 003's ε0 interval (29) at `(q̃, q̇)`, as printed:
    /// `ε0 < [n ρ²/(1+‖q̃‖) λ_min(K_p) n1] / [n ρ²/(1+‖q̃‖)² λ_min(K_p) d1 + d2²/4]` with
    /// `n1 = λ_min B + √n ρ/(1+‖q̃‖) λ_min(K_v)`, `d1 = k_c + μ β`,
    /// `d2 = κ √n λ_max B + μ κ λ_max(K_v)`.
    pub fn epsilon0_upper(&self, c: &StrictBound, qt: &Vector<N>, dq: &Vector<N>) -> f64 {
        let (mut kp_min, mut kv_min, mut kv_max) = (f64::INFINITY, f64::INFINITY, 0.0_f64);
        for i in 0..N {
            kp_min = kp_min.min(self.kp(i, qt[i], dq[i]));
            let kv = self.kv(i, qt[i], dq[i]);
            kv_min = kv_min.min(kv);
            kv_max = kv_max.max(kv);
        }
        let r = 1.0 + qt.norm();
        let a = c.n * c.rho_l * c.rho_l * kp_min;
        let n1 = c.b_min + c.n.sqrt() * c.rho_l / r * kv_min;
        let d1 = c.k_c + c.mu * c.beta;
        let d2 = c.kappa * c.n.sqrt() * c.b_max + c.mu * c.kappa * kv_max;
        (a / r * n1) / (a / (r * r) * d1 + 0.25 * d2 * d2)
    }
}

const PARAMS: &[ParamSpec] = &[
    ParamSpec::new(
        "shape",
        "",
        Shape::Choice(&["tanh", "atan", "algebraic"]),
        Range::closed(0.0, 0.0),
        D::Word("tanh"),
        "shape s of the variable gains; seed 003 eqs. (17) tanh, (18) atan, (19) algebraic",
    ),
    ParamSpec::new(
        "psi",
        "1/rad",
        Shape::PerJoint,
        Range::open(0.0, 100.0),
        D::Value(1.0),
        "slope ψ_i of the bounded function f; seed 003 eq. (9)",
    )
    .log(),
    ParamSpec::new(
        "delta",
        "",
        Shape::PerJoint,
        Range::open(0.0, 100.0),
        D::Rule30Delta,
        "δ_i of tuning rule (30), kp_hat = 2δ√τmax, in (0, √τmax/2); default 0.85 √τmax/2 (seed 003)",
    )
    .log(),
    ParamSpec::new(
        "gamma",
        "",
        Shape::PerJoint,
        Range::open(0.0, 10.0),
        D::Value(0.8),
        "γ_i of tuning rule (30), kv_hat = γ(2δ√τmax + 1), in (0, 1); seed 003",
    ),
    ParamSpec::new(
        "kp_hat",
        "N·m",
        Shape::PerJoint,
        Range::open(0.0, 1.0e4),
        D::Unset,
        "kp_hat_i of the variable gain (13), given directly instead of rule (30); seed 003",
    )
    .log(),
    ParamSpec::new(
        "kv_hat",
        "N·m",
        Shape::PerJoint,
        Range::open(0.0, 1.0e4),
        D::Unset,
        "kv_hat_i of the variable gain (15), given directly instead of rule (30); seed 003",
    )
    .log(),
    ParamSpec::new(
        "epsilon0",
        "",
        Shape::Scalar,
        Range::closed(0.0, 10.0),
        D::Value(0.0),
        "ε0 of the strict Lyapunov function (23)–(24); 0 gives the energy-like function (seed 003)",
    ),
];

/// Law (8) in the registry: its gains by rule (30) from `δ`, `γ` and the motor limits, or
/// `k̂_p`, `k̂_v` given directly.
pub(super) const SPEC: LawSpec = LawSpec {
    key: "bounded_family",
    label: "Bounded family (8)",
    params: PARAMS,
    surface_slope: None,
    alternatives: Some(Alternatives {
        switch_label: "explicit kp_hat, kv_hat (instead of rule (30) delta, gamma)",
        default: &["delta", "gamma"],
        other: &["kp_hat", "kv_hat"],
    }),
};

/// `(k̂_p, k̂_v)` that tuning rule (30) gives for the written `δ`, `γ` (or their defaults)
/// and the motor limits `torque_limits_nm` (one per joint).
pub(super) fn rule30_gains(
    set: &ParamSet,
    torque_limits_nm: &[f64],
) -> Result<(Vec<f64>, Vec<f64>), ConfigError> {
    let n = torque_limits_nm.len();
    let context = DefaultContext {
        torque_limits_nm: torque_limits_nm.to_vec(),
        two_link: None,
    };
    let r = Reader {
        section: "controller",
        specs: PARAMS,
        set,
        context: &context,
    };
    let rule = TuningRule {
        delta: r.per_joint("delta", n)?,
        gamma: r.per_joint("gamma", n)?,
        torque_max_nm: torque_limits_nm.to_vec(),
    };
    let (kp, kv, _) = rule.gains();
    Ok((kp, kv))
}

impl<const N: usize> BoundedFamily<N> {
    pub(super) fn build(b: &mut Build<'_, N>) -> Result<Self, ConfigError> {
        let (kp_hat, kv_hat) = Self::gains(b)?;
        let law = Self {
            psi: b.joints("psi")?,
            kp_hat,
            kv_hat,
            shape: match b.word("shape")? {
                "atan" => GainShape::Atan,
                "algebraic" => GainShape::Algebraic,
                _ => GainShape::Tanh,
            },
            epsilon0: b.scalar("epsilon0")?,
        };
        for i in 0..b.joints {
            let bound = law.torque_bound(i);
            if bound > b.torque_limits[i] {
                b.warnings.push(format!(
                    "joint {}: the bounded law can command up to {bound:.2} N m beyond gravity, \
                     above the motor limit {:.2} N m",
                    i + 1,
                    b.torque_limits[i]
                ));
            }
        }
        Ok(law)
    }

    /// `(k̂_p, k̂_v)`: given directly, or by rule (30).
    fn gains(b: &mut Build<'_, N>) -> Result<(Vector<N>, Vector<N>), ConfigError> {
        match (b.is_set("kp_hat"), b.is_set("kv_hat")) {
            (true, true) => {
                if b.is_set("delta") || b.is_set("gamma") {
                    return Err(ConfigError::Invalid {
                        key: "controller.kp_hat".into(),
                        message:
                            "give either kp_hat and kv_hat, or delta and gamma (rule 30), not both"
                                .into(),
                    });
                }
                Ok((b.joints("kp_hat")?, b.joints("kv_hat")?))
            }
            (false, false) => {
                let rule = TuningRule {
                    delta: b.reader.per_joint("delta", b.joints)?,
                    gamma: b.reader.per_joint("gamma", b.joints)?,
                    torque_max_nm: b.torque_limits.iter().take(b.joints).copied().collect(),
                };
                let (kp, kv, w) = rule.gains();
                b.warnings.extend(w);
                Ok((vector_of::<N>(&kp), vector_of::<N>(&kv)))
            }
            _ => Err(ConfigError::Invalid {
                key: "controller.kp_hat".into(),
                message: "kp_hat and kv_hat must be given together".into(),
            }),
        }
    }
}
