//! The CICESE 2-DOF direct-drive arm, angles from the **downward** vertical.
//!
//! Source of the parameter set: F. Reyes and R. Kelly, "Experimental evaluation of model-based
//! controllers on a direct-drive robot arm", *Mechatronics* 11 (2001) 267–282 (`l1 = 0.45 m`,
//! `lc1 = 0.091 m`, `lc2 = 0.048 m`, `m = 23.902, 3.880 kg`, `I = 1.266, 0.093 kg m²`,
//! `b = 2.288, 0.175 N m s/rad`, motors of 150 and 15 N m). It is not the "Pelican" prototype
//! of Kelly, Santibáñez & Loría's textbook *Control of Robot Manipulators in Joint Space*
//! (ch. 5), a smaller CICESE arm with other parameters, which earlier versions cited.
//!
//! ```text
//! M11 = m1 lc1² + m2 (l1² + lc2² + 2 l1 lc2 cos q2) + I1 + I2
//! M12 = m2 (lc2² + l1 lc2 cos q2) + I2,     M22 = m2 lc2² + I2
//! C   = h [[−q̇2, −(q̇1+q̇2)], [q̇1, 0]],    h = m2 l1 lc2 sin q2
//! g1  = (m1 lc1 + m2 l1) g sin q1 + m2 lc2 g sin(q1+q2),   g2 = m2 lc2 g sin(q1+q2)
//! U   = −(m1 lc1 + m2 l1) g cos q1 − m2 lc2 g cos(q1+q2)
//! ```

use super::{
    two_link_coriolis, two_link_inertia_partials, Dynamics, Robot, TwoLinkGeometry,
    STANDARD_GRAVITY_M_S2,
};
use crate::fmath;
use crate::linalg::{Matrix, Vector};
use crate::perturb::{link_with_payload, scaled_link};

/// Parameters of the CICESE arm (defaults: Reyes & Kelly 2001, see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cicese2 {
    /// Link 1 length (m).
    pub l1_m: f64,
    /// Link 2 length, to the tool tip (m).
    pub l2_m: f64,
    /// Distance from joint 1 to link 1's centre of mass (m).
    pub lc1_m: f64,
    /// Distance from joint 2 to link 2's centre of mass (m).
    pub lc2_m: f64,
    /// Link masses (kg).
    pub m_kg: [f64; 2],
    /// Link inertias about their centres of mass (kg m²).
    pub inertia_kg_m2: [f64; 2],
    /// Viscous friction (N m s/rad).
    pub friction_nm_s_rad: [f64; 2],
    /// Torque limits (N m).
    pub torque_limit_nm: [f64; 2],
    /// Gravity (m/s²).
    pub gravity_m_s2: f64,
}

impl Default for Cicese2 {
    fn default() -> Self {
        Self {
            l1_m: 0.45,
            l2_m: 0.45,
            lc1_m: 0.091,
            lc2_m: 0.048,
            m_kg: [23.902, 3.880],
            inertia_kg_m2: [1.266, 0.093],
            friction_nm_s_rad: [2.288, 0.175],
            torque_limit_nm: [150.0, 15.0],
            gravity_m_s2: STANDARD_GRAVITY_M_S2,
        }
    }
}

impl Cicese2 {
    #[inline]
    fn inertia_from_cos(&self, c2: f64) -> Matrix<2> {
        let [m1, m2] = self.m_kg;
        let [i1, i2] = self.inertia_kg_m2;
        let (l1, lc1, lc2) = (self.l1_m, self.lc1_m, self.lc2_m);
        let m22 = m2 * lc2 * lc2 + i2;
        let m12 = m22 + m2 * l1 * lc2 * c2;
        let m11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i1 + i2;
        Matrix::<2>::new(m11, m12, m12, m22)
    }

    #[inline]
    fn coriolis_from_sin(&self, s2: f64, dq: &Vector<2>) -> Matrix<2> {
        two_link_coriolis(self.m_kg[1] * self.l1_m * self.lc2_m * s2, dq)
    }

    #[inline]
    fn gravity_from_sin(&self, s1: f64, s12: f64) -> Vector<2> {
        let g = self.gravity_m_s2;
        let [m1, m2] = self.m_kg;
        let g2 = m2 * self.lc2_m * g * s12;
        Vector::<2>::new((m1 * self.lc1_m + m2 * self.l1_m) * g * s1 + g2, g2)
    }
}

impl Robot<2> for Cicese2 {
    fn name(&self) -> &'static str {
        "cicese2"
    }

    fn inertia(&self, q: &Vector<2>) -> Matrix<2> {
        self.inertia_from_cos(fmath::cos(q[1]))
    }

    fn inertia_partials(&self, q: &Vector<2>) -> [Matrix<2>; 2] {
        two_link_inertia_partials(-self.m_kg[1] * self.l1_m * self.lc2_m * fmath::sin(q[1]))
    }

    fn coriolis(&self, q: &Vector<2>, dq: &Vector<2>) -> Matrix<2> {
        self.coriolis_from_sin(fmath::sin(q[1]), dq)
    }

    fn gravity(&self, q: &Vector<2>) -> Vector<2> {
        self.gravity_from_sin(fmath::sin(q[0]), fmath::sin(q[0] + q[1]))
    }

    fn potential_energy(&self, q: &Vector<2>) -> f64 {
        let [m1, m2] = self.m_kg;
        -self.gravity_m_s2
            * ((m1 * self.lc1_m + m2 * self.l1_m) * fmath::cos(q[0])
                + m2 * self.lc2_m * fmath::cos(q[0] + q[1]))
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
        let elbow = [self.l1_m * s1, -self.l1_m * c1, 0.0];
        let tip = [elbow[0] + self.l2_m * s12, elbow[1] - self.l2_m * c12, 0.0];
        vec![[0.0; 3], elbow, tip]
    }

    /// Link `i`: `m ← m·s_m`, `I ← I·s_m·s_l²`, `l, lc ← ·s_l`; then the payload joins link 2
    /// at its tip (parallel-axis theorem).
    fn perturbed(&self, change: &crate::perturb::PlantChange) -> Result<Self, String> {
        let (ms, ls) = (&change.mass_scale, &change.length_scale);
        let [m1, i1, l1, lc1] = scaled_link(
            [self.m_kg[0], self.inertia_kg_m2[0], self.l1_m, self.lc1_m],
            ms[0],
            ls[0],
        );
        let [m2, i2, l2, lc2] = scaled_link(
            [self.m_kg[1], self.inertia_kg_m2[1], self.l2_m, self.lc2_m],
            ms[1],
            ls[1],
        );
        let (m2, lc2, i2) = link_with_payload(m2, lc2, i2, l2, change.payload_kg);
        Ok(Self {
            l1_m: l1,
            l2_m: l2,
            lc1_m: lc1,
            lc2_m: lc2,
            m_kg: [m1, m2],
            inertia_kg_m2: [i1, i2],
            ..*self
        })
    }

    fn two_link_geometry(&self) -> Option<TwoLinkGeometry> {
        Some(TwoLinkGeometry {
            l1_m: self.l1_m,
            l2_m: self.l2_m,
            y_sign: -1.0,
        })
    }

    #[inline]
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
