//! A **surrogate** for seed 003's 3-DOF direct-drive arm (BUAP; base, shoulder, elbow).
//!
//! The seed gives only the link length (0.4 m), the torque limits of its Table I and none
//! of the identified dynamic parameters, so Brazo models a plausible arm of the same
//! structure: joint 1 turns about the vertical axis; joints 2 and 3 turn about a horizontal
//! axis perpendicular to the arm's vertical plane; the shoulder lies on the base axis (no
//! offset); `q2` is measured from the downward vertical and `q3` relative to link 2; `q = 0`
//! hangs at rest. Links 2 and 3 carry the CICESE arm's values (`l2 = 0.45 m`, `lc2 = 0.091 m`,
//! `lc3 = 0.048 m`, `m = 23.902, 3.880 kg`, `I = 1.266, 0.093 kg m²`), each link's inertia
//! `I` being the same about both axes perpendicular to the link and 0 about its axis; the
//! base has 1.0 kg m² about the vertical (assumed). Friction 1.0, 2.288, 0.175 N m s/rad;
//! torque limits 15, 50, 5 N m (seed 003 Table I).
//!
//! With `s2 = sin q2`, `s23 = sin(q2+q3)`, the horizontal reach of link 3's centre of mass
//! `ρ3 = l2 s2 + lc3 s23`:
//! ```text
//! M11 = I1 + (I2 + m2 lc2²) s2² + I3 s23² + m3 ρ3²,  M12 = M13 = 0
//! M[2..3, 2..3] = the CICESE planar inertia matrix in (q2, q3)
//! U = −g [m2 lc2 cos q2 + m3 (l2 cos q2 + lc3 cos(q2+q3))]
//! ```
//! `C` follows from the Christoffel symbols of `M` (default [`Robot::coriolis`]).

use super::{Robot, STANDARD_GRAVITY_M_S2};
use crate::fmath;
use crate::linalg::{Matrix, Vector};
use crate::perturb::{link_with_payload, scaled_link};

/// Parameters of the 3-DOF surrogate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Buap3 {
    /// Base inertia about the vertical axis (kg m²), assumed.
    pub base_inertia_kg_m2: f64,
    /// Link 2 (upper arm) length (m).
    pub l2_m: f64,
    /// Link 3 (forearm) length, to the tool tip (m).
    pub l3_m: f64,
    /// Shoulder to link 2's centre of mass (m).
    pub lc2_m: f64,
    /// Elbow to link 3's centre of mass (m).
    pub lc3_m: f64,
    /// Masses of links 2 and 3 (kg).
    pub m_kg: [f64; 2],
    /// Inertias of links 2 and 3 about their centres of mass, perpendicular to the link (kg m²).
    pub inertia_kg_m2: [f64; 2],
    /// Viscous friction (N m s/rad).
    pub friction_nm_s_rad: [f64; 3],
    /// Torque limits (N m), seed 003 Table I.
    pub torque_limit_nm: [f64; 3],
    /// Gravity (m/s²).
    pub gravity_m_s2: f64,
}

impl Default for Buap3 {
    fn default() -> Self {
        Self {
            base_inertia_kg_m2: 1.0,
            l2_m: 0.45,
            l3_m: 0.45,
            lc2_m: 0.091,
            lc3_m: 0.048,
            m_kg: [23.902, 3.880],
            inertia_kg_m2: [1.266, 0.093],
            friction_nm_s_rad: [1.0, 2.288, 0.175],
            torque_limit_nm: [15.0, 50.0, 5.0],
            gravity_m_s2: STANDARD_GRAVITY_M_S2,
        }
    }
}

impl Robot<3> for Buap3 {
    fn name(&self) -> &'static str {
        "buap3"
    }

    fn inertia(&self, q: &Vector<3>) -> Matrix<3> {
        let [m2, m3] = self.m_kg;
        let [i2, i3] = self.inertia_kg_m2;
        let (l2, lc2, lc3) = (self.l2_m, self.lc2_m, self.lc3_m);
        let s2 = fmath::sin(q[1]);
        let s23 = fmath::sin(q[1] + q[2]);
        let c3 = fmath::cos(q[2]);
        let rho3 = l2 * s2 + lc3 * s23;
        let m11 = self.base_inertia_kg_m2
            + (i2 + m2 * lc2 * lc2) * s2 * s2
            + i3 * s23 * s23
            + m3 * rho3 * rho3;
        let m33 = m3 * lc3 * lc3 + i3;
        let m23 = m33 + m3 * l2 * lc3 * c3;
        let m22 = m2 * lc2 * lc2 + m3 * (l2 * l2 + lc3 * lc3 + 2.0 * l2 * lc3 * c3) + i2 + i3;
        Matrix::<3>::new(m11, 0.0, 0.0, 0.0, m22, m23, 0.0, m23, m33)
    }

    fn inertia_partials(&self, q: &Vector<3>) -> [Matrix<3>; 3] {
        let [m2, m3] = self.m_kg;
        let [i2, i3] = self.inertia_kg_m2;
        let (l2, lc2, lc3) = (self.l2_m, self.lc2_m, self.lc3_m);
        let (s2, c2) = fmath::sin_cos(q[1]);
        let (s23, c23) = fmath::sin_cos(q[1] + q[2]);
        let s3 = fmath::sin(q[2]);
        let rho3 = l2 * s2 + lc3 * s23;
        let d11_d2 = 2.0 * (i2 + m2 * lc2 * lc2) * s2 * c2
            + 2.0 * i3 * s23 * c23
            + 2.0 * m3 * rho3 * (l2 * c2 + lc3 * c23);
        let d11_d3 = 2.0 * i3 * s23 * c23 + 2.0 * m3 * rho3 * lc3 * c23;
        let k = -m3 * l2 * lc3 * s3;
        let mut p2 = Matrix::<3>::zeros();
        p2[(0, 0)] = d11_d2;
        let mut p3 = Matrix::<3>::zeros();
        p3[(0, 0)] = d11_d3;
        p3[(1, 1)] = 2.0 * k;
        p3[(1, 2)] = k;
        p3[(2, 1)] = k;
        [Matrix::<3>::zeros(), p2, p3]
    }

    fn gravity(&self, q: &Vector<3>) -> Vector<3> {
        let [m2, m3] = self.m_kg;
        let g = self.gravity_m_s2;
        let s2 = fmath::sin(q[1]);
        let s23 = fmath::sin(q[1] + q[2]);
        let g3 = g * m3 * self.lc3_m * s23;
        Vector::<3>::new(0.0, g * (m2 * self.lc2_m + m3 * self.l2_m) * s2 + g3, g3)
    }

    fn potential_energy(&self, q: &Vector<3>) -> f64 {
        let [m2, m3] = self.m_kg;
        -self.gravity_m_s2
            * (m2 * self.lc2_m * fmath::cos(q[1])
                + m3 * (self.l2_m * fmath::cos(q[1]) + self.lc3_m * fmath::cos(q[1] + q[2])))
    }

    fn friction(&self) -> Vector<3> {
        Vector::<3>::from(self.friction_nm_s_rad)
    }

    fn torque_limits(&self) -> Vector<3> {
        Vector::<3>::from(self.torque_limit_nm)
    }

    /// Link 1 is the base (inertia `I1 ← I1·s_m1`; it has no length, so its length error must
    /// be 0); links 2 and 3: `m ← m·s_m`, `I ← I·s_m·s_l²`, `l, lc ← ·s_l`; then the payload
    /// joins link 3 at its tip (parallel-axis theorem; a point on the link's axis adds nothing
    /// about that axis, as the model assumes).
    fn perturbed(&self, change: &crate::perturb::PlantChange) -> Result<Self, String> {
        let (ms, ls) = (&change.mass_scale, &change.length_scale);
        if ls[0] != 1.0 {
            return Err(
                "length_error_pct[0] must be 0 for buap3: link 1 is the base turning about its own axis, it has no length"
                    .into(),
            );
        }
        let [m2, i2, l2, lc2] = scaled_link(
            [self.m_kg[0], self.inertia_kg_m2[0], self.l2_m, self.lc2_m],
            ms[1],
            ls[1],
        );
        let [m3, i3, l3, lc3] = scaled_link(
            [self.m_kg[1], self.inertia_kg_m2[1], self.l3_m, self.lc3_m],
            ms[2],
            ls[2],
        );
        let (m3, lc3, i3) = link_with_payload(m3, lc3, i3, l3, change.payload_kg);
        Ok(Self {
            base_inertia_kg_m2: self.base_inertia_kg_m2 * ms[0],
            l2_m: l2,
            l3_m: l3,
            lc2_m: lc2,
            lc3_m: lc3,
            m_kg: [m2, m3],
            inertia_kg_m2: [i2, i3],
            ..*self
        })
    }

    /// Base, shoulder (on the base axis, so the same point), elbow and tip, with z up.
    fn forward_kinematics(&self, q: &Vector<3>) -> Vec<[f64; 3]> {
        let (s1, c1) = fmath::sin_cos(q[0]);
        let (s2, c2) = fmath::sin_cos(q[1]);
        let (s23, c23) = fmath::sin_cos(q[1] + q[2]);
        let elbow_r = self.l2_m * s2;
        let elbow_z = -self.l2_m * c2;
        let tip_r = elbow_r + self.l3_m * s23;
        let tip_z = elbow_z - self.l3_m * c23;
        vec![
            [0.0; 3],
            [0.0; 3],
            [elbow_r * c1, elbow_r * s1, elbow_z],
            [tip_r * c1, tip_r * s1, tip_z],
        ]
    }
}
