//! Seed 000's 2-DOF planar feeding arm (section 2, eq. (3)–(5), tip eq. (50)).
//!
//! Point masses `M1`, `M2` at the link ends; angles measured from the **upward** vertical,
//! so the tip is `x = L1 sin θ1 + L2 sin(θ1+θ2)`, `y = L1 cos θ1 + L2 cos(θ1+θ2)` and the
//! potential energy is `U = g[(M1+M2) L1 cos θ1 + M2 L2 cos(θ1+θ2)]` (zero at the shoulder
//! height). With these, the seed's `M(θ)` (entries `D1…D4`) and `G(θ)` are correct.
//!
//! ## Erratum: the printed Coriolis terms
//! With `h = M2 L1 L2 sin θ2`, the Christoffel symbols of the printed `M` give
//! ```text
//! C = [ −h θ̇2   −h (θ̇1+θ̇2) ]      C θ̇ = [ −h (2 θ̇1 θ̇2 + θ̇2²) ]
//!     [  h θ̇1        0       ]            [          h θ̇1²      ]
//! ```
//! The seed prints `C = [[−h(θ̇1+θ̇2), −h θ̇1], [0, −h θ̇1]]` — every entry differs: C11
//! should carry `θ̇2` only, C12 `θ̇1+θ̇2`, C21 is `+h θ̇1` (not 0), C22 is 0 (not `−h θ̇1`) —
//! and the vector `C θ̇ = [−M2 L2 (2θ̇1θ̇2 + θ̇1²) sin θ2, −M2 L1 L2 θ̇1 θ̇2 sin θ2]`, which
//! drops `L1` in the first row, has `θ̇1²` where `θ̇2²` belongs, and has the wrong second
//! row (it should be the centrifugal `+h θ̇1²`). With the printed terms `Ṁ − 2C` is not
//! skew-symmetric and the free arm's energy drifts (see `tests/robots.rs`). Brazo uses the
//! derived terms by default; `[robot] coriolis = "printed"` ([`Planar2::printed_coriolis`])
//! simulates the arm, and the model-based laws, with the printed matrix so the drift can be
//! seen (`seed000_printed_coriolis_free`). [`printed_coriolis_vector`] keeps the printed
//! vector, which is the printed matrix times `θ̇` with `L1` dropped from its first row.

use super::{
    two_link_coriolis, two_link_inertia_partials, Dynamics, Robot, TwoLinkGeometry,
    STANDARD_GRAVITY_M_S2,
};
use crate::fmath;
use crate::linalg::{Matrix, Vector};

/// The seed-000 arm's parameters (defaults: seed 000 section 5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Planar2 {
    /// Link 1 length `L1` (m).
    pub l1_m: f64,
    /// Link 2 length `L2`, elbow to spoon tip (m).
    pub l2_m: f64,
    /// Point mass at the elbow `M1` (kg).
    pub m1_kg: f64,
    /// Point mass at the spoon tip `M2` (kg).
    pub m2_kg: f64,
    /// Gravity (m/s²).
    pub gravity_m_s2: f64,
    /// Viscous friction per joint (N m s/rad); the seed has none.
    pub friction_nm_s_rad: [f64; 2],
    /// Torque limits (N m). The seed states none; these are hobby-servo sized.
    pub torque_limit_nm: [f64; 2],
    /// Use the Coriolis matrix as printed in seed 000 section 2 instead of the derived one
    /// (`[robot] coriolis = "printed"`). Wrong on purpose: it shows the erratum.
    pub printed_coriolis: bool,
}

impl Default for Planar2 {
    fn default() -> Self {
        Self {
            l1_m: 0.1,
            l2_m: 0.15,
            m1_kg: 0.05,
            m2_kg: 0.03,
            gravity_m_s2: STANDARD_GRAVITY_M_S2,
            friction_nm_s_rad: [0.0, 0.0],
            torque_limit_nm: [1.0, 1.0],
            printed_coriolis: false,
        }
    }
}

impl Planar2 {
    #[inline]
    fn inertia_from_cos(&self, c2: f64) -> Matrix<2> {
        let (l1, l2, m1, m2) = (self.l1_m, self.l2_m, self.m1_kg, self.m2_kg);
        let d4 = m2 * l2 * l2;
        let d2 = d4 + m2 * l1 * l2 * c2;
        let d1 = (m1 + m2) * l1 * l1 + d4 + 2.0 * m2 * l1 * l2 * c2;
        Matrix::<2>::new(d1, d2, d2, d4)
    }

    #[inline]
    fn coriolis_from_sin(&self, s2: f64, dq: &Vector<2>) -> Matrix<2> {
        let h = self.m2_kg * self.l1_m * self.l2_m * s2;
        if self.printed_coriolis {
            printed_matrix(h, dq)
        } else {
            two_link_coriolis(h, dq)
        }
    }

    #[inline]
    fn gravity_from_sin(&self, s1: f64, s12: f64) -> Vector<2> {
        let g = self.gravity_m_s2;
        let g2 = -self.m2_kg * g * self.l2_m * s12;
        Vector::<2>::new(-(self.m1_kg + self.m2_kg) * g * self.l1_m * s1 + g2, g2)
    }
}

impl Robot<2> for Planar2 {
    fn name(&self) -> &'static str {
        "planar2"
    }

    fn inertia(&self, q: &Vector<2>) -> Matrix<2> {
        self.inertia_from_cos(fmath::cos(q[1]))
    }

    fn inertia_partials(&self, q: &Vector<2>) -> [Matrix<2>; 2] {
        two_link_inertia_partials(-self.m2_kg * self.l1_m * self.l2_m * fmath::sin(q[1]))
    }

    fn coriolis(&self, q: &Vector<2>, dq: &Vector<2>) -> Matrix<2> {
        self.coriolis_from_sin(fmath::sin(q[1]), dq)
    }

    fn coriolis_is_christoffel(&self) -> bool {
        !self.printed_coriolis
    }

    fn gravity(&self, q: &Vector<2>) -> Vector<2> {
        self.gravity_from_sin(fmath::sin(q[0]), fmath::sin(q[0] + q[1]))
    }

    fn potential_energy(&self, q: &Vector<2>) -> f64 {
        self.gravity_m_s2
            * ((self.m1_kg + self.m2_kg) * self.l1_m * fmath::cos(q[0])
                + self.m2_kg * self.l2_m * fmath::cos(q[0] + q[1]))
    }

    fn friction(&self) -> Vector<2> {
        Vector::<2>::from(self.friction_nm_s_rad)
    }

    fn torque_limits(&self) -> Vector<2> {
        Vector::<2>::from(self.torque_limit_nm)
    }

    fn forward_kinematics(&self, q: &Vector<2>) -> Vec<[f64; 3]> {
        let (s1, c1) = fmath::sin_cos(q[0]);
        let (s12, c12) = fmath::sin_cos(q[0] + q[1]);
        let elbow = [self.l1_m * s1, self.l1_m * c1, 0.0];
        let tip = [elbow[0] + self.l2_m * s12, elbow[1] + self.l2_m * c12, 0.0];
        vec![[0.0; 3], elbow, tip]
    }

    /// Point masses: `M1 ← M1·s_m1`, `M2 ← M2·s_m2 + payload` (the spoon's mass sits at the
    /// tip already), `L_i ← L_i·s_li`.
    fn perturbed(&self, change: &crate::perturb::PlantChange) -> Result<Self, String> {
        let (ms, ls) = (&change.mass_scale, &change.length_scale);
        Ok(Self {
            l1_m: self.l1_m * ls[0],
            l2_m: self.l2_m * ls[1],
            m1_kg: self.m1_kg * ms[0],
            m2_kg: self.m2_kg * ms[1] + change.payload_kg,
            ..*self
        })
    }

    fn two_link_geometry(&self) -> Option<TwoLinkGeometry> {
        Some(TwoLinkGeometry {
            l1_m: self.l1_m,
            l2_m: self.l2_m,
            y_sign: 1.0,
        })
    }

    /// The products of `dynamics` that do not depend on the state, once: `d1 = a + b cos θ2`,
    /// `d2 = D4 + k cos θ2`, `h = k sin θ2`, `g2 = c2 sin(θ1+θ2)`, `g1 = c1 sin θ1 + g2` with the
    /// constants grouped as `dynamics` rounds them (each a left prefix of its product).
    #[inline(always)]
    fn prepared(&self) -> impl Fn(&Vector<2>, &Vector<2>) -> Dynamics<2> + '_ {
        let (l1, l2, m1, m2, g) = (
            self.l1_m,
            self.l2_m,
            self.m1_kg,
            self.m2_kg,
            self.gravity_m_s2,
        );
        let d4 = m2 * l2 * l2;
        let k = m2 * l1 * l2;
        let a = (m1 + m2) * l1 * l1 + d4;
        let b = 2.0 * m2 * l1 * l2;
        let c2g = -m2 * g * l2;
        let c1g = -(m1 + m2) * g * l1;
        let printed = self.printed_coriolis;
        move |q, dq| {
            let (s2, c2) = fmath::sin_cos(q[1]);
            let d2 = d4 + k * c2;
            let h = k * s2;
            let g2 = c2g * fmath::sin(q[0] + q[1]);
            Dynamics::new(
                Matrix::<2>::new(a + b * c2, d2, d2, d4),
                if printed {
                    printed_matrix(h, dq)
                } else {
                    two_link_coriolis(h, dq)
                },
                Vector::<2>::new(c1g * fmath::sin(q[0]) + g2, g2),
                dq,
            )
        }
    }

    #[inline(always)]
    fn dynamics(&self, q: &Vector<2>, dq: &Vector<2>) -> Dynamics<2> {
        let (s2, c2) = fmath::sin_cos(q[1]);
        Dynamics::new(
            self.inertia_from_cos(c2),
            self.coriolis_from_sin(s2, dq),
            self.gravity_from_sin(fmath::sin(q[0]), fmath::sin(q[0] + q[1])),
            dq,
        )
    }
}

/// The Coriolis matrix **as printed** in seed 000 section 2. Wrong; used only with
/// `coriolis = "printed"` and to show the erratum (see the module documentation).
pub fn printed_coriolis_matrix(arm: &Planar2, q: &Vector<2>, dq: &Vector<2>) -> Matrix<2> {
    printed_matrix(arm.m2_kg * arm.l1_m * arm.l2_m * fmath::sin(q[1]), dq)
}

/// `[[−h(θ̇1+θ̇2), −h θ̇1], [0, −h θ̇1]]`, `h = M2 L1 L2 sin θ2` (seed 000 section 2, as printed).
#[inline]
fn printed_matrix(h: f64, dq: &Vector<2>) -> Matrix<2> {
    Matrix::<2>::new(-h * (dq[0] + dq[1]), -h * dq[0], 0.0, -h * dq[0])
}

/// The Coriolis vector `C(θ, θ̇) θ̇` **as printed** in seed 000 section 2. Wrong; kept only
/// to show the erratum in tests.
pub fn printed_coriolis_vector(arm: &Planar2, q: &Vector<2>, dq: &Vector<2>) -> Vector<2> {
    let s2 = fmath::sin(q[1]);
    Vector::<2>::new(
        -arm.m2_kg * arm.l2_m * (2.0 * dq[0] * dq[1] + dq[0] * dq[0]) * s2,
        -arm.m2_kg * arm.l1_m * arm.l2_m * dq[0] * dq[1] * s2,
    )
}
