//! The robots' dynamics on lane groups.
//!
//! The control laws have no copy here: they are written once over the number type
//! ([`crate::real::Real`]) and the batch engine runs them on lanes ([`super::Batch`]). The
//! closed-form dynamics below perform **the same IEEE operations in the same order** as
//! their scalar counterparts in [`crate::robot`] (with the exact trigonometry), so a lane's
//! numbers are the scalar engine's bit for bit; `tests/batch.rs` checks every preset. A
//! change to a scalar formula must be made here too, and that test fails until it is.

use super::lanes::{Mask, F};
use crate::real::{mat_vec, Jm, Real};
use crate::robot::{tree_solve, Buap3, Cicese2, Planar2, Robot, TreeArm, MAX_JOINTS};

/// `N` joint quantities, one lane group each.
pub type V<const N: usize> = [F; N];
/// `N × N`, column-major ([`Jm`]).
pub type Mx<const N: usize> = Jm<F, N>;

/// The numbers the lane kernels run on: the laws' ([`Real`]) and the tree algorithms'
/// ([`brazo_rbd::Real`]) — a lane group, or the GPU's tracer ([`crate::wgsl::Sym`]).
pub trait LaneReal: Real + brazo_rbd::Real {}
impl<T: Real + brazo_rbd::Real> LaneReal for T {}

/// `M`, `C`, `g` and `C q̇` of every lane (`T`: a lane group, or the GPU's tracer,
/// [`crate::wgsl`]), as [`crate::robot::Dynamics`].
#[derive(Clone, Copy)]
pub struct LaneDynamics<T, const N: usize> {
    pub inertia: Jm<T, N>,
    /// Zero where the stage asked for the lean terms (a tree's later stages, for a law that
    /// does not read it).
    pub coriolis: Jm<T, N>,
    pub gravity: [T; N],
    /// `C q̇`: the matrix's product, or a tree's RNEA in its lean stages.
    pub velocity_product: [T; N],
}

impl<T: Real, const N: usize> LaneDynamics<T, N> {
    /// The terms with `C q̇` from the matrix ([`crate::robot::Dynamics::new`]).
    #[inline(always)]
    fn new(inertia: Jm<T, N>, coriolis: Jm<T, N>, gravity: [T; N], dq: &[T; N]) -> Self {
        Self {
            inertia,
            velocity_product: mat_vec(&coriolis, dq),
            coriolis,
            gravity,
        }
    }
}

/// A matrix written row by row, stored column-major.
#[inline(always)]
fn from_rows<T: Real, const N: usize>(rows: [[T; N]; N]) -> Jm<T, N> {
    let mut out = [[T::zero(); N]; N];
    for (r, row) in rows.iter().enumerate() {
        for (c, v) in row.iter().enumerate() {
            out[c][r] = *v;
        }
    }
    out
}

/// `(sin qᵢ, cos qᵢ)` of the joints a robot's dynamics read ([`LaneRobot::READS`]; zero
/// for the others), on every lane.
pub type Angles<T, const N: usize> = [(T, T); N];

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

impl<S> LaneTrig<S> {
    /// `(sin x, cos x)`.
    #[inline(always)]
    pub fn sin_cos<T>(&self, x: T) -> (T, T)
    where
        S: Fn(T) -> (T, T),
    {
        (self.sin_cos)(x)
    }

    /// The angles `reads` at `q`, evaluated.
    #[inline(always)]
    pub fn angles<T: Real, const N: usize>(&self, q: &[T; N], reads: &[bool; N]) -> Angles<T, N>
    where
        S: Fn(T) -> (T, T),
    {
        let mut out = [(T::zero(), T::zero()); N];
        for i in 0..N {
            if reads[i] {
                out[i] = self.sin_cos(q[i]);
            }
        }
        out
    }

    /// `(sin(a + b), cos(a + b))`, given `(sin a, cos a)` and `(sin b, cos b)`. Exact: the
    /// scalar code's `sin(a + b)`, the sum rounded first. Fast: the addition formulas
    /// (within a few ulps, one evaluation fewer).
    #[inline(always)]
    pub fn sin_cos_sum<T: Real>(&self, a: T, b: T, (sa, ca): (T, T), (sb, cb): (T, T)) -> (T, T)
    where
        S: Fn(T) -> (T, T),
    {
        if self.fast {
            (sa * cb + ca * sb, ca * cb - sa * sb)
        } else {
            (self.sin_cos)(a + b)
        }
    }

    /// The sines and cosines of [`Planar2`]'s and [`Cicese2`]'s dynamics.
    #[inline(always)]
    fn two_link<T: Real>(&self, q: &[T; 2], angles: &Angles<T, 2>) -> TwoLinkTrig<T>
    where
        S: Fn(T) -> (T, T),
    {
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

impl<S: Fn(F) -> (F, F)> LaneTrig<S> {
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
        at_q0: &Angles<F, N>,
        reads: &[bool; N],
    ) -> Angles<F, N> {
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
}

/// What a two-link arm's dynamics read: `sin q1`, `sin q2`, `cos q2`, `sin(q1 + q2)`.
struct TwoLinkTrig<T> {
    s1: T,
    s2: T,
    c2: T,
    s12: T,
}

/// Dynamics of one robot model on lane groups.
pub trait LaneRobot<const N: usize>: Robot<N> {
    /// The joints whose sine and cosine the dynamics read.
    const READS: [bool; N];

    /// An arm on the tree algorithms ([`TreeArm`]): its later RK4 stages take the lean terms
    /// for a law that does not read `C` ([`Robot::prepared_lean`]), its `M` is solved by
    /// [`tree_solve`] ([`Robot::solve_inertia`]), the torque beyond its joints is held at zero
    /// ([`Robot::hold_rest`]), and the lane loop has one copy, the baseline instruction set's
    /// with the exact numerics: the tree algorithms are brazo-rbd's functions, not inlined
    /// into the instruction sets' copies, and have no fast form.
    const TREE: bool = false;

    /// `M`, `C`, `g`, `C q̇` at every lane's state, as [`Robot::dynamics`] (bit for bit with
    /// the exact trigonometry), given `angles` at `q` ([`LaneTrig::angles`] of
    /// [`Self::READS`]); `lean`: as [`Robot::prepared_lean`] (`C` may be left zero).
    fn lane_dynamics<T: LaneReal, S: Fn(T) -> (T, T)>(
        &self,
        q: &[T; N],
        dq: &[T; N],
        angles: &Angles<T, N>,
        trig: &LaneTrig<S>,
        lean: bool,
    ) -> LaneDynamics<T, N>;
}

/// The `n × n` row-major `flat` in the top-left corner of an `N × N` column-major matrix,
/// `diag` on the diagonal beyond it (as the scalar tree's `matrix`).
#[inline(always)]
fn padded<T: Real, const N: usize>(flat: &[T], n: usize, diag: T) -> Jm<T, N> {
    let mut out = [[T::zero(); N]; N];
    for (c, col) in out.iter_mut().enumerate() {
        for (r, v) in col.iter_mut().enumerate() {
            if r < n && c < n {
                *v = flat[r * n + c];
            } else if r == c {
                *v = diag;
            }
        }
    }
    out
}

/// `v` (`n` values), zeros beyond.
#[inline(always)]
fn padded_vec<T: Real, const N: usize>(v: &[T]) -> [T; N] {
    let mut out = [T::zero(); N];
    out[..v.len()].copy_from_slice(v);
    out
}

/// [`TreeArm`]'s `dynamics` and `prepared_lean` over lanes (or the tracer): brazo-rbd's
/// algorithms are written over its number type, and lanes are one, so a lane runs the scalar
/// engine's operations in its order (`tests/batch.rs` checks the bits).
impl<const N: usize> LaneRobot<N> for TreeArm<N> {
    const READS: [bool; N] = [false; N];
    const TREE: bool = true;

    fn lane_dynamics<T: LaneReal, S: Fn(T) -> (T, T)>(
        &self,
        q: &[T; N],
        dq: &[T; N],
        _angles: &Angles<T, N>,
        _trig: &LaneTrig<S>,
        lean: bool,
    ) -> LaneDynamics<T, N> {
        let (model, n) = (self.model(), self.joints());
        let fr = model.frames(&q[..n]);
        let inertia = padded(&model.crba(&fr), n, T::splat(1.0));
        if lean {
            let (g, vp) = model.gravity_and_velocity_product(&fr, &dq[..n]);
            return LaneDynamics {
                inertia,
                coriolis: [[T::zero(); N]; N],
                gravity: padded_vec(&g),
                velocity_product: padded_vec(&vp),
            };
        }
        let z = [<T as Real>::zero(); MAX_JOINTS];
        let g = model.rnea(&fr, &z[..n], &z[..n], true);
        let coriolis = padded(&model.coriolis_from(&fr, &dq[..n]), n, T::zero());
        LaneDynamics::new(inertia, coriolis, padded_vec(&g), dq)
    }
}

/// The batch engine of a tree; in the web build with the unstarted simulation beside it,
/// which runs its starts ([`super::TreeEngine`] says why).
pub(super) fn tree_engine(
    total: u64,
) -> impl FnOnce(
    &crate::simulation::Simulation<TreeArm<MAX_JOINTS>, MAX_JOINTS>,
) -> Result<super::AnyEngine, super::Unsupported> {
    move |s| {
        super::Engine::of(s, total)
            .map(|lanes| super::AnyEngine::Tree(Box::new(super::TreeEngine::new(lanes, s))))
    }
}

/// `M x = b` on lanes for `robot`: its own solve for a tree ([`tree_solve`]), else
/// [`solve_spd`]; the lanes where `M` was singular.
#[inline(always)]
pub fn lane_solve<R: LaneRobot<N>, const N: usize, const FAST: bool>(
    robot: &R,
    m: &Mx<N>,
    b: &V<N>,
) -> (V<N>, Mask) {
    if R::TREE {
        let (x, regular) = tree_solve(m, b, robot.joints());
        (x, regular.invert())
    } else {
        solve_spd::<N, FAST>(m, b)
    }
}

/// `h [[−q̇2, −(q̇1+q̇2)], [q̇1, 0]]` (rows), as [`crate::robot::two_link_coriolis`].
#[inline(always)]
fn two_link_coriolis<T: Real>(h: T, dq: &[T; 2]) -> [[T; 2]; 2] {
    [[-h * dq[1], -h * (dq[0] + dq[1])], [h * dq[0], T::zero()]]
}

impl LaneRobot<2> for Planar2 {
    const READS: [bool; 2] = [true, true];

    #[inline(always)]
    fn lane_dynamics<T: LaneReal, S: Fn(T) -> (T, T)>(
        &self,
        q: &[T; 2],
        dq: &[T; 2],
        angles: &Angles<T, 2>,
        trig: &LaneTrig<S>,
        _lean: bool,
    ) -> LaneDynamics<T, 2> {
        let (l1, l2, m1, m2) = (self.l1_m, self.l2_m, self.m1_kg, self.m2_kg);
        let TwoLinkTrig { s1, s2, c2, s12 } = trig.two_link(q, angles);
        // The scalar code's products associate left to right, so their constant prefixes
        // are computed once in f64 with the same bits.
        let d4 = m2 * l2 * l2;
        let d2 = T::splat(d4) + T::splat(m2 * l1 * l2) * c2;
        let d1 = T::splat((m1 + m2) * l1 * l1 + d4) + T::splat(2.0 * m2 * l1 * l2) * c2;
        let h = T::splat(m2 * l1 * l2) * s2;
        let coriolis = if self.printed_coriolis {
            [[-h * (dq[0] + dq[1]), -h * dq[0]], [T::zero(), -h * dq[0]]]
        } else {
            two_link_coriolis(h, dq)
        };
        let g = self.gravity_m_s2;
        let g2 = T::splat(-m2 * g * l2) * s12;
        let g1 = T::splat(-(m1 + m2) * g * l1) * s1 + g2;
        LaneDynamics::new(
            from_rows([[d1, d2], [d2, T::splat(d4)]]),
            from_rows(coriolis),
            [g1, g2],
            dq,
        )
    }
}

impl LaneRobot<2> for Cicese2 {
    const READS: [bool; 2] = [true, true];

    #[inline(always)]
    fn lane_dynamics<T: LaneReal, S: Fn(T) -> (T, T)>(
        &self,
        q: &[T; 2],
        dq: &[T; 2],
        angles: &Angles<T, 2>,
        trig: &LaneTrig<S>,
        _lean: bool,
    ) -> LaneDynamics<T, 2> {
        let [m1, m2] = self.m_kg;
        let [i1, i2] = self.inertia_kg_m2;
        let (l1, lc1, lc2) = (self.l1_m, self.lc1_m, self.lc2_m);
        let TwoLinkTrig { s1, s2, c2, s12 } = trig.two_link(q, angles);
        let m22 = m2 * lc2 * lc2 + i2;
        let m12 = T::splat(m22) + T::splat(m2 * l1 * lc2) * c2;
        let inner = T::splat(l1 * l1 + lc2 * lc2) + T::splat(2.0 * l1 * lc2) * c2;
        let m11 = T::splat(m1 * lc1 * lc1) + T::splat(m2) * inner + T::splat(i1) + T::splat(i2);
        let h = T::splat(m2 * l1 * lc2) * s2;
        let g = self.gravity_m_s2;
        let g2 = T::splat(m2 * lc2 * g) * s12;
        let g1 = T::splat((m1 * lc1 + m2 * l1) * g) * s1 + g2;
        LaneDynamics::new(
            from_rows([[m11, m12], [m12, T::splat(m22)]]),
            from_rows(two_link_coriolis(h, dq)),
            [g1, g2],
            dq,
        )
    }
}

impl LaneRobot<3> for Buap3 {
    const READS: [bool; 3] = [false, true, true];

    #[inline(always)]
    fn lane_dynamics<T: LaneReal, S: Fn(T) -> (T, T)>(
        &self,
        q: &[T; 3],
        dq: &[T; 3],
        angles: &Angles<T, 3>,
        trig: &LaneTrig<S>,
        _lean: bool,
    ) -> LaneDynamics<T, 3> {
        let [m2, m3] = self.m_kg;
        let [i2, i3] = self.inertia_kg_m2;
        let (l2, lc2, lc3) = (self.l2_m, self.lc2_m, self.lc3_m);
        let [_, sc2, sc3] = *angles;
        let (s23, c23) = trig.sin_cos_sum(q[1], q[2], sc2, sc3);
        let ((s2, c2), (s3, c3)) = (sc2, sc3);
        let sp = |v: f64| T::splat(v);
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
        let z = T::zero();
        let inertia = from_rows([[m11, z, z], [z, m22, m23], [z, m23, sp(m33)]]);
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
        LaneDynamics::new(inertia, coriolis, [z, g2, g3], dq)
    }
}

/// [`crate::robot::christoffel_coriolis`] on lanes: `partials[k][i][j] = ∂M_ij/∂q_k`; the
/// result column-major.
#[inline(always)]
fn christoffel<T: Real, const N: usize>(partials: &[[[T; N]; N]; N], dq: &[T; N]) -> Jm<T, N> {
    let mut c = [[T::zero(); N]; N];
    for k in 0..N {
        for j in 0..N {
            let mut s = T::zero();
            for i in 0..N {
                s = s + T::splat(0.5)
                    * (partials[i][k][j] + partials[j][k][i] - partials[k][i][j])
                    * dq[i];
            }
            c[j][k] = s;
        }
    }
    c
}

/// [`crate::linalg::solve_spd`] on lanes: the solution, and the lanes where `M` was singular
/// (where the scalar function returns `None`); `m` is column-major (`m[c][r]` is `M_rc`).
/// `FAST` ([`super::Numerics::Fast`]) divides once, by the determinant, and multiplies by
/// its reciprocal (within an ulp of the quotients; the exact form divides every entry, as
/// the scalar code does).
#[inline(always)]
pub fn solve_spd<const N: usize, const FAST: bool>(m: &Mx<N>, b: &V<N>) -> (V<N>, Mask) {
    let mut x = [F::zero(); N];
    let over = |num: F, det: F, inv: F| if FAST { num * inv } else { num / det };
    if N == 2 {
        let det = m[0][0] * m[1][1] - m[1][0] * m[0][1];
        let ok = det.is_finite().and(det.gt(F::zero()));
        let inv = if FAST { F::splat(1.0) / det } else { det };
        x[0] = over(m[1][1] * b[0] - m[1][0] * b[1], det, inv);
        x[1] = over(m[0][0] * b[1] - m[0][1] * b[0], det, inv);
        (x, ok.invert())
    } else if N == 3 {
        // nalgebra's 3 × 3 `try_inverse`, then `inverse · b`.
        let (m11, m12, m13) = (m[0][0], m[1][0], m[2][0]);
        let (m21, m22, m23) = (m[0][1], m[1][1], m[2][1]);
        let (m31, m32, m33) = (m[0][2], m[1][2], m[2][2]);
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
        let y: V<3> = mat_vec(&from_rows(inv), &[b[0], b[1], b[2]]);
        x[..3].copy_from_slice(&y);
        (x, singular)
    } else {
        unreachable!("the batch engine supports 2 and 3 joints")
    }
}
