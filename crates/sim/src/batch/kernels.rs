//! The robots' dynamics and the control laws on lane groups.
//!
//! Each function here performs **the same IEEE operations in the same order** as its scalar
//! counterpart in [`crate::robot`] and [`crate::control`] (nalgebra's products included:
//! `(A x)_i = (A_i0 x_0 + A_i1 x_1) + A_i2 x_2`), so a lane's numbers are the scalar engine's
//! bit for bit; `tests::*_equal_scalar` check every robot and law on random states. A change
//! to a scalar formula must be made here too, and those tests fail until it is.

use super::lanes::{Mask, F, LANES};
use crate::control::{
    bounded_f, log_cosh, BoundedFamily, ComputedTorque, LogCoshVariant, LyapunovCosh,
    LyapunovLogCosh, LyapunovQuadratic, PdGravity, Sliding, Switch,
};
use crate::fmath;
use crate::linalg::{Matrix, Vector};
use crate::robot::{Buap3, Cicese2, Planar2, Robot};

/// `N` joint quantities, one lane group each.
pub type V<const N: usize> = [F; N];
/// Row-major `N × N`.
pub type Mx<const N: usize> = [[F; N]; N];

/// `M`, `C`, `g` of every lane.
#[derive(Clone, Copy)]
pub struct LaneDynamics<const N: usize> {
    pub inertia: Mx<N>,
    pub coriolis: Mx<N>,
    pub gravity: V<N>,
}

/// `[f(0), …, f(N − 1)]`: `core::array::from_fn` for the lane kernels. The standard one
/// runs its closure through iterator adapters that are not `#[inline(always)]`: inside the
/// engine's `#[target_feature]` functions they stay calls (a function without the features
/// cannot inline a closure that has them), each copying its arrays through memory. This loop
/// inlines into its caller, and so does `f`.
#[inline(always)]
pub fn lanes<const N: usize>(mut f: impl FnMut(usize) -> F) -> [F; N] {
    let mut out = [F::zero(); N];
    for (i, o) in out.iter_mut().enumerate() {
        *o = f(i);
    }
    out
}

/// Every lane of a scalar vector.
#[inline(always)]
pub fn splat_v<const N: usize>(v: &Vector<N>) -> V<N> {
    lanes(|i| F::splat(v[i]))
}

/// Every lane of a scalar matrix.
#[inline(always)]
pub fn splat_m<const N: usize>(m: &Matrix<N>) -> Mx<N> {
    let mut out = [[F::zero(); N]; N];
    for (r, row) in out.iter_mut().enumerate() {
        *row = lanes(|c| F::splat(m[(r, c)]));
    }
    out
}

/// `A x`, nalgebra's order.
#[inline(always)]
pub fn mat_vec<const N: usize>(a: &Mx<N>, x: &V<N>) -> V<N> {
    lanes(|r| {
        let mut y = a[r][0] * x[0];
        for c in 1..N {
            y = y + a[r][c] * x[c];
        }
        y
    })
}

#[inline(always)]
fn zip<const N: usize>(a: &V<N>, b: &V<N>, f: impl Fn(F, F) -> F) -> V<N> {
    lanes(|i| f(a[i], b[i]))
}

#[inline(always)]
pub fn add<const N: usize>(a: &V<N>, b: &V<N>) -> V<N> {
    zip(a, b, |x, y| x + y)
}

#[inline(always)]
pub fn sub<const N: usize>(a: &V<N>, b: &V<N>) -> V<N> {
    zip(a, b, |x, y| x - y)
}

#[inline(always)]
pub fn mul<const N: usize>(a: &V<N>, b: &V<N>) -> V<N> {
    zip(a, b, |x, y| x * y)
}

#[inline(always)]
fn scale<const N: usize>(k: f64, a: &V<N>) -> V<N> {
    lanes(|i| F::splat(k) * a[i])
}

/// `(sin qᵢ, cos qᵢ)` of the joints a robot's dynamics read ([`LaneRobot::READS`]; zero
/// for the others), on every lane.
pub type Angles<const N: usize> = [(F, F); N];

/// The trigonometry the robots' dynamics use: a lane `sin_cos` compiled for the caller's
/// instruction set, and whether it is the fast one ([`super::Numerics`]).
#[derive(Clone, Copy)]
pub struct LaneTrig<S> {
    /// [`super::lanes::sin_cos`] or [`super::lanes::sin_cos_fast`].
    pub sin_cos: S,
    /// [`super::Numerics::Fast`]: angle sums by the addition formulas, not a third
    /// evaluation, and an RK4 stage's angles rotated from the step's start.
    pub fast: bool,
}

impl<S: Fn(F) -> (F, F)> LaneTrig<S> {
    /// `(sin x, cos x)`.
    #[inline(always)]
    pub fn sin_cos(&self, x: F) -> (F, F) {
        (self.sin_cos)(x)
    }

    /// The angles `reads` at `q`, evaluated.
    #[inline(always)]
    pub fn angles<const N: usize>(&self, q: &V<N>, reads: &[bool; N]) -> Angles<N> {
        let mut out = [(F::zero(), F::zero()); N];
        for i in 0..N {
            if reads[i] {
                out[i] = self.sin_cos(q[i]);
            }
        }
        out
    }

    /// The angles `reads` at an RK4 stage's `q`, given those at the step's start `q0`.
    /// Exact: evaluated, as the scalar engine does. Fast: a joint whose increment
    /// `qᵢ − q0ᵢ` is within [`super::lanes::SMALL_ANGLE`] rotates the start's values by it
    /// ([`super::lanes::rotate`], within two ulps, a fifth of an evaluation's cost); a lane
    /// with a larger increment (a fast-spinning or diverging arm) or NaN takes the
    /// evaluated values, which are computed only when some lane needs them.
    #[inline(always)]
    pub fn angles_from<const N: usize>(
        &self,
        q: &V<N>,
        q0: &V<N>,
        at_q0: &Angles<N>,
        reads: &[bool; N],
    ) -> Angles<N> {
        if !self.fast {
            return self.angles(q, reads);
        }
        let mut out = [(F::zero(), F::zero()); N];
        for i in 0..N {
            if reads[i] {
                let d = q[i] - q0[i];
                let turned = super::lanes::rotate(at_q0[i], d);
                // Per lane, so that a lane's bits never depend on the lanes beside it (a
                // shard's lane groups differ from the whole sweep's).
                let large = d.abs().le(F::splat(super::lanes::SMALL_ANGLE)).invert();
                out[i] = if large.any() {
                    let (s, c) = self.sin_cos(q[i]);
                    (large.select(s, turned.0), large.select(c, turned.1))
                } else {
                    turned
                };
            }
        }
        out
    }

    /// `(sin(a + b), cos(a + b))`, given `(sin a, cos a)` and `(sin b, cos b)`. Exact: the
    /// scalar code's `sin(a + b)`, the sum rounded first. Fast: the addition formulas
    /// (within a few ulps, one evaluation fewer).
    #[inline(always)]
    pub fn sin_cos_sum(&self, a: F, b: F, (sa, ca): (F, F), (sb, cb): (F, F)) -> (F, F) {
        if self.fast {
            (sa * cb + ca * sb, ca * cb - sa * sb)
        } else {
            (self.sin_cos)(a + b)
        }
    }
}

/// What a two-link arm's dynamics read: `sin q1`, `sin q2`, `cos q2`, `sin(q1 + q2)`.
struct TwoLinkTrig {
    s1: F,
    s2: F,
    c2: F,
    s12: F,
}

impl<S: Fn(F) -> (F, F)> LaneTrig<S> {
    /// The sines and cosines of [`Planar2`]'s and [`Cicese2`]'s dynamics.
    #[inline(always)]
    fn two_link(&self, q: &V<2>, angles: &Angles<2>) -> TwoLinkTrig {
        let [sc1, (s2, c2)] = *angles;
        let s12 = self.sin_cos_sum(q[0], q[1], sc1, (s2, c2)).0;
        TwoLinkTrig {
            s1: sc1.0,
            s2,
            c2,
            s12,
        }
    }
}

/// Dynamics of one robot model on lane groups.
pub trait LaneRobot<const N: usize>: Robot<N> {
    /// The joints whose sine and cosine the dynamics read.
    const READS: [bool; N];

    /// `M`, `C`, `g` at every lane's state, as [`Robot::dynamics`] (bit for bit with the
    /// exact trigonometry), given `angles` at `q` ([`LaneTrig::angles`] of [`Self::READS`]).
    fn lane_dynamics<S: Fn(F) -> (F, F)>(
        &self,
        q: &V<N>,
        dq: &V<N>,
        angles: &Angles<N>,
        trig: &LaneTrig<S>,
    ) -> LaneDynamics<N>;
}

/// `h [[−q̇2, −(q̇1+q̇2)], [q̇1, 0]]`, as [`crate::robot::two_link_coriolis`].
#[inline(always)]
fn two_link_coriolis(h: F, dq: &V<2>) -> Mx<2> {
    [[-h * dq[1], -h * (dq[0] + dq[1])], [h * dq[0], F::zero()]]
}

impl LaneRobot<2> for Planar2 {
    const READS: [bool; 2] = [true, true];

    #[inline(always)]
    fn lane_dynamics<S: Fn(F) -> (F, F)>(
        &self,
        q: &V<2>,
        dq: &V<2>,
        angles: &Angles<2>,
        trig: &LaneTrig<S>,
    ) -> LaneDynamics<2> {
        let (l1, l2, m1, m2) = (self.l1_m, self.l2_m, self.m1_kg, self.m2_kg);
        let TwoLinkTrig { s1, s2, c2, s12 } = trig.two_link(q, angles);
        // The scalar code's products associate left to right, so their constant prefixes
        // are computed once in f64 with the same bits.
        let d4 = m2 * l2 * l2;
        let d2 = F::splat(d4) + F::splat(m2 * l1 * l2) * c2;
        let d1 = F::splat((m1 + m2) * l1 * l1 + d4) + F::splat(2.0 * m2 * l1 * l2) * c2;
        let h = F::splat(m2 * l1 * l2) * s2;
        let coriolis = if self.printed_coriolis {
            [[-h * (dq[0] + dq[1]), -h * dq[0]], [F::zero(), -h * dq[0]]]
        } else {
            two_link_coriolis(h, dq)
        };
        let g = self.gravity_m_s2;
        let g2 = F::splat(-m2 * g * l2) * s12;
        let g1 = F::splat(-(m1 + m2) * g * l1) * s1 + g2;
        LaneDynamics {
            inertia: [[d1, d2], [d2, F::splat(d4)]],
            coriolis,
            gravity: [g1, g2],
        }
    }
}

impl LaneRobot<2> for Cicese2 {
    const READS: [bool; 2] = [true, true];

    #[inline(always)]
    fn lane_dynamics<S: Fn(F) -> (F, F)>(
        &self,
        q: &V<2>,
        dq: &V<2>,
        angles: &Angles<2>,
        trig: &LaneTrig<S>,
    ) -> LaneDynamics<2> {
        let [m1, m2] = self.m_kg;
        let [i1, i2] = self.inertia_kg_m2;
        let (l1, lc1, lc2) = (self.l1_m, self.lc1_m, self.lc2_m);
        let TwoLinkTrig { s1, s2, c2, s12 } = trig.two_link(q, angles);
        let m22 = m2 * lc2 * lc2 + i2;
        let m12 = F::splat(m22) + F::splat(m2 * l1 * lc2) * c2;
        let inner = F::splat(l1 * l1 + lc2 * lc2) + F::splat(2.0 * l1 * lc2) * c2;
        let m11 = F::splat(m1 * lc1 * lc1) + F::splat(m2) * inner + F::splat(i1) + F::splat(i2);
        let h = F::splat(m2 * l1 * lc2) * s2;
        let g = self.gravity_m_s2;
        let g2 = F::splat(m2 * lc2 * g) * s12;
        let g1 = F::splat((m1 * lc1 + m2 * l1) * g) * s1 + g2;
        LaneDynamics {
            inertia: [[m11, m12], [m12, F::splat(m22)]],
            coriolis: two_link_coriolis(h, dq),
            gravity: [g1, g2],
        }
    }
}

impl LaneRobot<3> for Buap3 {
    const READS: [bool; 3] = [false, true, true];

    #[inline(always)]
    fn lane_dynamics<S: Fn(F) -> (F, F)>(
        &self,
        q: &V<3>,
        dq: &V<3>,
        angles: &Angles<3>,
        trig: &LaneTrig<S>,
    ) -> LaneDynamics<3> {
        let [m2, m3] = self.m_kg;
        let [i2, i3] = self.inertia_kg_m2;
        let (l2, lc2, lc3) = (self.l2_m, self.lc2_m, self.lc3_m);
        let [_, sc2, sc3] = *angles;
        let (s23, c23) = trig.sin_cos_sum(q[1], q[2], sc2, sc3);
        let ((s2, c2), (s3, c3)) = (sc2, sc3);
        let sp = |v: f64| F::splat(v);
        // Inertia (Buap3::inertia).
        let rho3 = sp(l2) * s2 + sp(lc3) * s23;
        let m11 = sp(self.base_inertia_kg_m2)
            + sp(i2 + m2 * lc2 * lc2) * s2 * s2
            + sp(i3) * s23 * s23
            + sp(m3) * rho3 * rho3;
        let m33 = m3 * lc3 * lc3 + i3;
        let m23 = sp(m33) + sp(m3 * l2 * lc3) * c3;
        let m22 = sp(m2 * lc2 * lc2)
            + sp(m3) * (sp(l2 * l2 + lc3 * lc3) + sp(2.0 * l2 * lc3) * c3)
            + sp(i2)
            + sp(i3);
        let z = F::zero();
        let inertia = [[m11, z, z], [z, m22, m23], [z, m23, sp(m33)]];
        // ∂M/∂q (Buap3::inertia_partials), then Christoffel's C.
        let d11_d2 = sp(2.0 * (i2 + m2 * lc2 * lc2)) * s2 * c2
            + sp(2.0 * i3) * s23 * c23
            + sp(2.0 * m3) * rho3 * (sp(l2) * c2 + sp(lc3) * c23);
        let d11_d3 = sp(2.0 * i3) * s23 * c23 + sp(2.0 * m3) * rho3 * sp(lc3) * c23;
        let k = sp(-m3 * l2 * lc3) * s3;
        let zero = [[z; 3]; 3];
        let mut p2 = zero;
        p2[0][0] = d11_d2;
        let mut p3 = zero;
        p3[0][0] = d11_d3;
        p3[1][1] = sp(2.0) * k;
        p3[1][2] = k;
        p3[2][1] = k;
        let partials = [zero, p2, p3];
        let coriolis = christoffel(&partials, dq);
        // Gravity (Buap3::gravity).
        let g = self.gravity_m_s2;
        let g3 = sp(g * m3 * lc3) * s23;
        let g2 = sp(g * (m2 * lc2 + m3 * l2)) * s2 + g3;
        LaneDynamics {
            inertia,
            coriolis,
            gravity: [z, g2, g3],
        }
    }
}

/// [`crate::robot::christoffel_coriolis`] on lanes.
#[inline(always)]
fn christoffel<const N: usize>(partials: &[Mx<N>; N], dq: &V<N>) -> Mx<N> {
    let mut c = [[F::zero(); N]; N];
    for k in 0..N {
        for j in 0..N {
            let mut s = F::zero();
            for i in 0..N {
                s = s + F::splat(0.5)
                    * (partials[i][k][j] + partials[j][k][i] - partials[k][i][j])
                    * dq[i];
            }
            c[k][j] = s;
        }
    }
    c
}

/// [`crate::linalg::solve_spd`] on lanes: the solution, and the lanes where `M` was singular
/// (where the scalar function returns `None`). `FAST` ([`super::Numerics::Fast`]) divides once,
/// by the determinant, and multiplies by its reciprocal (within an ulp of the quotients;
/// the exact form divides every entry, as the scalar code does).
#[inline(always)]
pub fn solve_spd<const N: usize, const FAST: bool>(m: &Mx<N>, b: &V<N>) -> (V<N>, Mask) {
    let mut x = [F::zero(); N];
    let over = |num: F, det: F, inv: F| if FAST { num * inv } else { num / det };
    if N == 2 {
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        let ok = det.is_finite().and(det.gt(F::zero()));
        let inv = if FAST { F::splat(1.0) / det } else { det };
        x[0] = over(m[1][1] * b[0] - m[0][1] * b[1], det, inv);
        x[1] = over(m[0][0] * b[1] - m[1][0] * b[0], det, inv);
        (x, ok.invert())
    } else if N == 3 {
        // nalgebra's 3 × 3 `try_inverse`, then `inverse · b`.
        let (m11, m12, m13) = (m[0][0], m[0][1], m[0][2]);
        let (m21, m22, m23) = (m[1][0], m[1][1], m[1][2]);
        let (m31, m32, m33) = (m[2][0], m[2][1], m[2][2]);
        let minor_m12_m23 = m22 * m33 - m32 * m23;
        let minor_m11_m23 = m21 * m33 - m31 * m23;
        let minor_m11_m22 = m21 * m32 - m31 * m22;
        let det = m11 * minor_m12_m23 - m12 * minor_m11_m23 + m13 * minor_m11_m22;
        // `det.is_zero()`: ±0 only (a NaN determinant goes on, as in nalgebra).
        let singular = det.le(F::zero()).and(F::zero().le(det));
        let inv = if FAST { F::splat(1.0) / det } else { det };
        let d = |num: F| over(num, det, inv);
        let inv = [
            [
                d(minor_m12_m23),
                d(m13 * m32 - m33 * m12),
                d(m12 * m23 - m22 * m13),
            ],
            [
                d(-minor_m11_m23),
                d(m11 * m33 - m31 * m13),
                d(m13 * m21 - m23 * m11),
            ],
            [
                d(minor_m11_m22),
                d(m12 * m31 - m32 * m11),
                d(m11 * m22 - m21 * m12),
            ],
        ];
        let y: V<3> = mat_vec(&inv, &[b[0], b[1], b[2]]);
        x[..3].copy_from_slice(&y);
        (x, singular)
    } else {
        unreachable!("the batch engine supports 2 and 3 joints")
    }
}

/// What a law reads, on lanes (the reference is the same for every lane).
pub struct LaneInput<'a, const N: usize> {
    pub q: &'a V<N>,
    pub dq: &'a V<N>,
    pub rq: V<N>,
    pub rdq: V<N>,
    pub rddq: V<N>,
    pub dynamics: &'a LaneDynamics<N>,
    pub friction: &'a V<N>,
}

impl<const N: usize> LaneInput<'_, N> {
    #[inline(always)]
    fn error(&self) -> V<N> {
        sub(self.q, &self.rq)
    }

    #[inline(always)]
    fn error_rate(&self) -> V<N> {
        sub(self.dq, &self.rdq)
    }

    /// `((M q̈_d + C q̇_d) + g) + B q̇_d`.
    #[inline(always)]
    fn tracking_feedforward(&self) -> V<N> {
        let d = self.dynamics;
        let a = add(
            &mat_vec(&d.inertia, &self.rddq),
            &mat_vec(&d.coriolis, &self.rdq),
        );
        add(&add(&a, &d.gravity), &mul(self.friction, &self.rdq))
    }

    /// `((M a + C q̇) + g) + B q̇` (computed torque).
    #[inline(always)]
    fn inverse_dynamics(&self, accel: &V<N>) -> V<N> {
        let d = self.dynamics;
        let a = add(&mat_vec(&d.inertia, accel), &mat_vec(&d.coriolis, self.dq));
        add(&add(&a, &d.gravity), &mul(self.friction, self.dq))
    }
}

/// A control law's torque on lanes, as [`crate::control::ControlLaw::torque`].
pub trait LaneLaw<const N: usize> {
    fn lane_torque(&self, x: &LaneInput<'_, N>) -> V<N>;
}

impl<const N: usize> LaneLaw<N> for PdGravity<N> {
    #[inline(always)]
    fn lane_torque(&self, x: &LaneInput<'_, N>) -> V<N> {
        let qt = sub(&x.rq, x.q);
        let dqt = sub(&x.rdq, x.dq);
        let p = add(
            &mul(&splat_v(&self.kp), &qt),
            &mul(&splat_v(&self.kv), &dqt),
        );
        add(&p, &x.dynamics.gravity)
    }
}

impl<const N: usize> LaneLaw<N> for LyapunovQuadratic<N> {
    #[inline(always)]
    fn lane_torque(&self, x: &LaneInput<'_, N>) -> V<N> {
        let ae = scale(2.0, &mat_vec(&splat_m(&self.alpha), &x.error()));
        sub(&sub(&x.tracking_feedforward(), &ae), &x.error_rate())
    }
}

impl<const N: usize> LaneLaw<N> for LyapunovCosh<N> {
    #[inline(always)]
    fn lane_torque(&self, x: &LaneInput<'_, N>) -> V<N> {
        let e = x.error();
        let (mut sh, mut ch) = ([F::zero(); N], [F::zero(); N]);
        for i in 0..N {
            for l in 0..LANES {
                (sh[i].0[l], ch[i].0[l]) = fmath::sinh_cosh(e[i].0[l]);
            }
        }
        let grad = mul(&sh, &mat_vec(&splat_m(&self.alpha), &ch));
        sub(&sub(&x.tracking_feedforward(), &grad), &x.error_rate())
    }
}

impl<const N: usize> LaneLaw<N> for LyapunovLogCosh<N> {
    #[inline(always)]
    fn lane_torque(&self, x: &LaneInput<'_, N>) -> V<N> {
        let e = x.error();
        let lc: V<N> = lanes(|i| e[i].map(log_cosh));
        let th: V<N> = lanes(|i| e[i].map(fmath::tanh));
        let half = mul(&th, &mat_vec(&splat_m(&self.alpha), &lc));
        let feedback = match self.variant {
            LogCoshVariant::Printed => half,
            LogCoshVariant::Gradient => scale(2.0, &half),
        };
        sub(&sub(&x.tracking_feedforward(), &feedback), &x.error_rate())
    }
}

/// [`Switch::apply`] on lanes.
#[inline(always)]
fn switch(sw: Switch, s: F) -> F {
    match sw {
        Switch::Sign => {
            let pos = s.gt(F::zero());
            let neg = s.lt(F::zero());
            pos.select(F::splat(1.0), neg.select(F::splat(-1.0), F::zero()))
        }
        Switch::Sat { phi } => (s / F::splat(phi)).clamp(F::splat(-1.0), F::splat(1.0)),
        Switch::Tanh { phi } => (s / F::splat(phi)).map(fmath::tanh),
    }
}

impl<const N: usize> LaneLaw<N> for Sliding<N> {
    #[inline(always)]
    fn lane_torque(&self, x: &LaneInput<'_, N>) -> V<N> {
        let de = x.error_rate();
        let lambda = splat_v(&self.lambda);
        let s = add(&mul(&lambda, &x.error()), &de);
        let sw: V<N> = lanes(|i| switch(self.switch, s[i]));
        let accel = sub(
            &sub(&x.rddq, &mul(&lambda, &de)),
            &mul(&splat_v(&self.k), &sw),
        );
        // (M a + g) + C q̇, then + B q̇: the scalar law's order.
        let d = x.dynamics;
        let a = add(&mat_vec(&d.inertia, &accel), &d.gravity);
        add(
            &add(&a, &mat_vec(&d.coriolis, x.dq)),
            &mul(x.friction, x.dq),
        )
    }
}

impl<const N: usize> LaneLaw<N> for ComputedTorque<N> {
    #[inline(always)]
    fn lane_torque(&self, x: &LaneInput<'_, N>) -> V<N> {
        let a = sub(
            &sub(&x.rddq, &mul(&splat_v(&self.kv), &x.error_rate())),
            &mul(&splat_v(&self.kp), &x.error()),
        );
        x.inverse_dynamics(&a)
    }
}

impl<const N: usize> LaneLaw<N> for BoundedFamily<N> {
    #[inline(always)]
    fn lane_torque(&self, x: &LaneInput<'_, N>) -> V<N> {
        let mut tau = x.dynamics.gravity;
        for i in 0..N {
            let mut add_i = [0.0; LANES];
            for l in 0..LANES {
                let qt = x.rq[i].0[l] - x.q[i].0[l];
                let dq = x.dq[i].0[l];
                let gain = fmath::cosh(self.shape.value(qt + dq));
                add_i[l] = gain
                    * (self.kp_hat[i] * bounded_f(self.psi[i], qt)
                        - self.kv_hat[i] * bounded_f(self.psi[i], dq));
            }
            tau[i] = tau[i] + F(add_i);
        }
        tau
    }
}
