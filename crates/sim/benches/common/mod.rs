//! What the benches share: the timing helper and the hand-written closed-form loop of the
//! seed-000 arm that Brazo's engines are measured against.
//!
//! The hand loop is generic over its math library: [`Portable`] calls `brazo_sim::fmath`
//! (libm, the functions Brazo uses so that native and wasm runs agree bit for bit), and
//! [`Platform`] calls the platform's `sin`, `tanh`, … (glibc natively, not portable). The
//! first measures the loop Brazo's engine should match; the second what portability costs.
//!
//! Its plant and gains are a [`HandParams`]: given as the constant [`HandParams::SEED`], the
//! compiler folds them into the loop (the loop the ratios are against); given through
//! `black_box`, they are read at run time as the engine's are (sliders, scenarios), which
//! separates what constant folding gives from what the engine's structure costs.
#![allow(dead_code, clippy::disallowed_methods)]

use std::time::Instant;

use brazo_sim::control::ControllerKind;
use brazo_sim::fmath;

/// Best of `reps` wall-clock timings of `f` (s).
pub fn best_of(reps: usize, mut f: impl FnMut()) -> f64 {
    (0..reps)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

/// The elementary functions the hand loop calls.
pub trait Math {
    fn sin(x: f64) -> f64;
    fn sin_cos(x: f64) -> (f64, f64);
    fn sinh(x: f64) -> f64;
    fn cosh(x: f64) -> f64;
    /// `(sinh x, cosh x)`, the same bits as the two.
    fn sinh_cosh(x: f64) -> (f64, f64);
    fn tanh(x: f64) -> f64;
    fn ln(x: f64) -> f64;
    fn atan(x: f64) -> f64;
}

/// `brazo_sim::fmath` (libm): what Brazo computes with.
pub struct Portable;
/// The platform's functions (glibc natively).
pub struct Platform;

impl Math for Portable {
    #[inline(always)]
    fn sin(x: f64) -> f64 {
        fmath::sin(x)
    }
    #[inline(always)]
    fn sin_cos(x: f64) -> (f64, f64) {
        fmath::sin_cos(x)
    }
    #[inline(always)]
    fn sinh(x: f64) -> f64 {
        fmath::sinh(x)
    }
    #[inline(always)]
    fn cosh(x: f64) -> f64 {
        fmath::cosh(x)
    }
    #[inline(always)]
    fn sinh_cosh(x: f64) -> (f64, f64) {
        fmath::sinh_cosh(x)
    }
    #[inline(always)]
    fn tanh(x: f64) -> f64 {
        fmath::tanh(x)
    }
    #[inline(always)]
    fn ln(x: f64) -> f64 {
        fmath::ln(x)
    }
    #[inline(always)]
    fn atan(x: f64) -> f64 {
        fmath::atan(x)
    }
}

impl Math for Platform {
    #[inline(always)]
    fn sin(x: f64) -> f64 {
        x.sin()
    }
    #[inline(always)]
    fn sin_cos(x: f64) -> (f64, f64) {
        x.sin_cos()
    }
    #[inline(always)]
    fn sinh(x: f64) -> f64 {
        x.sinh()
    }
    #[inline(always)]
    fn cosh(x: f64) -> f64 {
        x.cosh()
    }
    #[inline(always)]
    fn sinh_cosh(x: f64) -> (f64, f64) {
        (x.sinh(), x.cosh())
    }
    #[inline(always)]
    fn tanh(x: f64) -> f64 {
        x.tanh()
    }
    #[inline(always)]
    fn ln(x: f64) -> f64 {
        x.ln()
    }
    #[inline(always)]
    fn atan(x: f64) -> f64 {
        x.atan()
    }
}

/// The hand loop's plant (the seed-000 arm), reference and gains (those of [`gains`]).
#[derive(Clone, Copy, Debug)]
pub struct HandParams {
    pub l1: f64,
    pub l2: f64,
    pub m1: f64,
    pub m2: f64,
    pub g: f64,
    /// The ramp reference's rate (rad/s) on both joints, from 0 at t = 0.
    pub rate: f64,
    /// α of the Lyapunov laws.
    pub alpha: f64,
    /// λ and k of the sliding law.
    pub lambda: f64,
    pub k_switch: f64,
    /// k̂p, k̂v of the bounded family (ψ = 1).
    pub kp_hat: f64,
    pub kv_hat: f64,
    /// kp, kv of PD + gravity.
    pub kp: f64,
    pub kv: f64,
    /// kp, kv of computed torque.
    pub kp_ct: f64,
    pub kv_ct: f64,
}

impl HandParams {
    /// The seed-000 arm and the gains of [`gains`].
    pub const SEED: Self = Self {
        l1: 0.1,
        l2: 0.15,
        m1: 0.05,
        m2: 0.03,
        g: 9.81,
        rate: 0.2,
        alpha: 0.3,
        lambda: 1.0,
        k_switch: 1.0,
        kp_hat: 0.05,
        kv_hat: 0.01,
        kp: 0.5,
        kv: 0.05,
        kp_ct: 100.0,
        kv_ct: 20.0,
    };
}

/// The gains the benches use, per law (the hand loop has them as constants):
/// α = 0.3 (Lyapunov laws); λ = k = 1 with `sign` (sliding); k̂p = 0.05, k̂v = 0.01, ψ = 1
/// (bounded family); kp = 0.5, kv = 0.05 (PD + gravity); kp = 100, kv = 20 (computed torque).
pub fn gains(kind: ControllerKind) -> &'static [(&'static str, &'static [f64])] {
    match kind {
        ControllerKind::LyapunovCosh
        | ControllerKind::LyapunovLogcosh
        | ControllerKind::LyapunovQuadratic => &[("alpha", &[0.3, 0.3])],
        ControllerKind::Sliding => &[("lambda", &[1.0, 1.0]), ("k", &[1.0, 1.0])],
        ControllerKind::BoundedFamily => &[
            ("kp_hat", &[0.05, 0.05]),
            ("kv_hat", &[0.01, 0.01]),
            ("psi", &[1.0, 1.0]),
        ],
        ControllerKind::PdGravity => &[("kp", &[0.5, 0.5]), ("kv", &[0.05, 0.05])],
        ControllerKind::ComputedTorque => &[("kp", &[100.0, 100.0]), ("kv", &[20.0, 20.0])],
        // A law added since: its declared defaults.
        _ => &[],
    }
}

/// Whether the benches have a hand-written loop of `kind` to compare the engine with (the
/// seeds' laws and the two baselines; a law added since runs in the engine only).
pub fn has_hand_loop(kind: ControllerKind) -> bool {
    matches!(
        kind,
        ControllerKind::LyapunovCosh
            | ControllerKind::LyapunovLogcosh
            | ControllerKind::LyapunovQuadratic
            | ControllerKind::Sliding
            | ControllerKind::BoundedFamily
            | ControllerKind::PdGravity
            | ControllerKind::ComputedTorque
    )
}

/// The closed loop's acceleration: scalars only, closed-form `M`, `C`, `g` and law.
#[inline(always)]
pub fn hand_accel<X: Math>(
    kind: ControllerKind,
    p: &HandParams,
    t: f64,
    q: [f64; 2],
    w: [f64; 2],
) -> [f64; 2] {
    let HandParams {
        l1,
        l2,
        m1,
        m2,
        g,
        rate,
        alpha,
        ..
    } = *p;
    let (s2, c2) = X::sin_cos(q[1]);
    let s1 = X::sin(q[0]);
    let s12 = X::sin(q[0] + q[1]);
    let d4 = m2 * l2 * l2;
    let d2 = d4 + m2 * l1 * l2 * c2;
    let d1 = (m1 + m2) * l1 * l1 + d4 + 2.0 * m2 * l1 * l2 * c2;
    let h = m2 * l1 * l2 * s2;
    let (c11, c12, c21) = (-h * w[1], -h * (w[0] + w[1]), h * w[0]);
    let g2 = -m2 * g * l2 * s12;
    let g1 = -(m1 + m2) * g * l1 * s1 + g2;
    let cw = [c11 * w[0] + c12 * w[1], c21 * w[0]];
    let qd = rate * t;
    let e = [q[0] - qd, q[1] - qd];
    let de = [w[0] - rate, w[1] - rate];
    let ff = [c11 * rate + c12 * rate + g1, c21 * rate + g2];
    let tau = match kind {
        ControllerKind::LyapunovCosh => {
            let f = |x: f64| {
                let (sh, ch) = X::sinh_cosh(x);
                alpha * sh * ch
            };
            [ff[0] - f(e[0]) - de[0], ff[1] - f(e[1]) - de[1]]
        }
        ControllerKind::LyapunovLogcosh => {
            let f = |x: f64| alpha * X::tanh(x) * X::ln(X::cosh(x));
            [ff[0] - f(e[0]) - de[0], ff[1] - f(e[1]) - de[1]]
        }
        ControllerKind::LyapunovQuadratic => [
            ff[0] - 2.0 * alpha * e[0] - de[0],
            ff[1] - 2.0 * alpha * e[1] - de[1],
        ],
        ControllerKind::Sliding => {
            let sg = |x: f64| {
                if x > 0.0 {
                    1.0
                } else if x < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            };
            let s = [p.lambda * e[0] + de[0], p.lambda * e[1] + de[1]];
            let a = [
                -p.lambda * de[0] - p.k_switch * sg(s[0]),
                -p.lambda * de[1] - p.k_switch * sg(s[1]),
            ];
            [
                d1 * a[0] + d2 * a[1] + g1 + cw[0],
                d2 * a[0] + d4 * a[1] + g2 + cw[1],
            ]
        }
        ControllerKind::BoundedFamily => {
            let f = |x: f64| X::tanh(x) / (1.0 + X::atan(x) * X::atan(x)).sqrt();
            let mut tau = [g1, g2];
            for i in 0..2 {
                let qt = -e[i];
                let gain = X::cosh(X::tanh(qt + w[i]));
                tau[i] += gain * (p.kp_hat * f(qt) - p.kv_hat * f(w[i]));
            }
            tau
        }
        ControllerKind::PdGravity => [
            p.kp * -e[0] - p.kv * de[0] + g1,
            p.kp * -e[1] - p.kv * de[1] + g2,
        ],
        ControllerKind::ComputedTorque => {
            let a = [
                -p.kv_ct * de[0] - p.kp_ct * e[0],
                -p.kv_ct * de[1] - p.kp_ct * e[1],
            ];
            [
                d1 * a[0] + d2 * a[1] + cw[0] + g1,
                d2 * a[0] + d4 * a[1] + cw[1] + g2,
            ]
        }
        // No hand loop ([`has_hand_loop`]): the benches never run one.
        _ => [f64::NAN; 2],
    };
    let r = [tau[0] - cw[0] - g1, tau[1] - cw[1] - g2];
    let det = d1 * d4 - d2 * d2;
    [
        (d4 * r[0] - d2 * r[1]) / det,
        (-d2 * r[0] + d1 * r[1]) / det,
    ]
}

/// `steps` RK4 steps of size `h` from `q0` at rest, the law evaluated in every stage, with
/// the constants folded ([`HandParams::SEED`]); returns the final joint angles.
#[inline(always)]
pub fn hand_rk4<X: Math>(kind: ControllerKind, q0: [f64; 2], steps: u64, h: f64) -> [f64; 2] {
    hand_rk4_with::<X>(kind, &HandParams::SEED, q0, steps, h)
}

/// [`hand_rk4`] with the plant and gains read from memory at run time, as the engine's are
/// (the same arithmetic, so the same result to the bit).
#[inline(always)]
pub fn hand_rk4_runtime<X: Math>(
    kind: ControllerKind,
    q0: [f64; 2],
    steps: u64,
    h: f64,
) -> [f64; 2] {
    let p = std::hint::black_box(HandParams::SEED);
    hand_rk4_with::<X>(kind, &p, q0, steps, h)
}

/// [`hand_rk4`] with parameters `p`.
#[inline(always)]
pub fn hand_rk4_with<X: Math>(
    kind: ControllerKind,
    p: &HandParams,
    q0: [f64; 2],
    steps: u64,
    h: f64,
) -> [f64; 2] {
    let (mut q, mut w) = (q0, [0.0; 2]);
    for k in 0..steps {
        let t = k as f64 * h;
        let a1 = hand_accel::<X>(kind, p, t, q, w);
        let q2 = [q[0] + 0.5 * h * w[0], q[1] + 0.5 * h * w[1]];
        let w2 = [w[0] + 0.5 * h * a1[0], w[1] + 0.5 * h * a1[1]];
        let a2 = hand_accel::<X>(kind, p, t + 0.5 * h, q2, w2);
        let q3 = [q[0] + 0.5 * h * w2[0], q[1] + 0.5 * h * w2[1]];
        let w3 = [w[0] + 0.5 * h * a2[0], w[1] + 0.5 * h * a2[1]];
        let a3 = hand_accel::<X>(kind, p, t + 0.5 * h, q3, w3);
        let q4 = [q[0] + h * w3[0], q[1] + h * w3[1]];
        let w4 = [w[0] + h * a3[0], w[1] + h * a3[1]];
        let a4 = hand_accel::<X>(kind, p, t + h, q4, w4);
        for i in 0..2 {
            q[i] += h / 6.0 * (w[i] + 2.0 * w2[i] + 2.0 * w3[i] + w4[i]);
            w[i] += h / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
        }
    }
    q
}
