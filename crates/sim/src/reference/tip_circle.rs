//! Spoon-tip circle turned into joint references by closed-form inverse kinematics.
//!
//! The tip moves on `p(t) = c + r (cos φ(t), sin φ(t))`, `φ = φ0 + 2π t / T`. For the planar
//! two-link geometry `x = l1 sin q1 + l2 sin(q1+q2)`, `y = σ (l1 cos q1 + l2 cos(q1+q2))`
//! (σ = +1 seed 000, −1 CICESE), with `y' = σ y`:
//! `cos q2 = (x² + y'² − l1² − l2²) / (2 l1 l2)`, `q2 = ±acos(·)` (elbow sign), and
//! `q1 = atan2(x, y') − atan2(l2 sin q2, l1 + l2 cos q2)`.
//! Velocities and accelerations follow from the Jacobian: `q̇ = J⁻¹ ṗ`,
//! `q̈ = J⁻¹ (p̈ − J̇ q̇)`.

use crate::error::ConfigError;
use crate::fmath;
use crate::robot::TwoLinkGeometry;

/// A circular tip trajectory for a planar two-link arm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TipCircle {
    geometry: TwoLinkGeometry,
    centre_m: [f64; 2],
    radius_m: f64,
    period_s: f64,
    phase_rad: f64,
    elbow_sign: f64,
}

impl TipCircle {
    /// Builds the reference, checking that the whole circle is reachable away from the
    /// singular (stretched or folded) configurations.
    pub fn new(
        geometry: TwoLinkGeometry,
        centre_m: [f64; 2],
        radius_m: f64,
        period_s: f64,
        phase_rad: f64,
        elbow_up: bool,
    ) -> Result<Self, ConfigError> {
        if !(radius_m > 0.0 && radius_m.is_finite()) {
            return Err(ConfigError::out_of_range(
                "reference.radius_m",
                radius_m,
                "> 0",
            ));
        }
        if !(period_s > 0.0 && period_s.is_finite()) {
            return Err(ConfigError::out_of_range(
                "reference.period_s",
                period_s,
                "> 0",
            ));
        }
        let d = (centre_m[0] * centre_m[0] + centre_m[1] * centre_m[1]).sqrt();
        let (l1, l2) = (geometry.l1_m, geometry.l2_m);
        let (reach_min, reach_max) = ((l1 - l2).abs(), l1 + l2);
        // 2 % margin keeps the Jacobian well conditioned.
        if d + radius_m > 0.98 * reach_max || d - radius_m < reach_min + 0.02 * reach_max {
            return Err(ConfigError::Invalid {
                key: "reference.centre_m".into(),
                message: format!(
                    "the circle (centre distance {d:.3} m, radius {radius_m:.3} m) leaves the \
                     workspace annulus [{reach_min:.3}, {reach_max:.3}] m of this arm (with a \
                     2 % margin from the singular poses); move the centre or shrink the radius"
                ),
            });
        }
        Ok(Self {
            geometry,
            centre_m,
            radius_m,
            period_s,
            phase_rad,
            elbow_sign: if elbow_up { 1.0 } else { -1.0 },
        })
    }

    /// Desired tip position (m), in the robot's own x-y plane, at `t_s`.
    pub fn tip(&self, t_s: f64) -> [f64; 2] {
        let phi = self.phase_rad + std::f64::consts::TAU * t_s / self.period_s;
        [
            self.centre_m[0] + self.radius_m * fmath::cos(phi),
            self.centre_m[1] + self.radius_m * fmath::sin(phi),
        ]
    }

    /// Joint position, velocity and acceleration at `t_s`.
    pub fn joint_sample(&self, t_s: f64) -> ([f64; 2], [f64; 2], [f64; 2]) {
        let w = std::f64::consts::TAU / self.period_s;
        let phi = self.phase_rad + w * t_s;
        let (sp, cp) = fmath::sin_cos(phi);
        let sigma = self.geometry.y_sign;
        let (l1, l2) = (self.geometry.l1_m, self.geometry.l2_m);
        // Work in the seed-000 frame (y' = σ y).
        let x = self.centre_m[0] + self.radius_m * cp;
        let y = sigma * (self.centre_m[1] + self.radius_m * sp);
        let vx = -self.radius_m * w * sp;
        let vy = sigma * self.radius_m * w * cp;
        let ax = -self.radius_m * w * w * cp;
        let ay = sigma * -self.radius_m * w * w * sp;

        let c2 = ((x * x + y * y - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
        let q2 = self.elbow_sign * fmath::acos(c2);
        let s2 = fmath::sin(q2);
        let q1 = fmath::atan2(x, y) - fmath::atan2(l2 * s2, l1 + l2 * c2);

        // J for x = l1 s1 + l2 s12, y = l1 c1 + l2 c12.
        let (s1, c1) = fmath::sin_cos(q1);
        let (s12, c12) = fmath::sin_cos(q1 + q2);
        let j = [
            [l1 * c1 + l2 * c12, l2 * c12],
            [-l1 * s1 - l2 * s12, -l2 * s12],
        ];
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        let solve = |b: [f64; 2]| {
            [
                (j[1][1] * b[0] - j[0][1] * b[1]) / det,
                (-j[1][0] * b[0] + j[0][0] * b[1]) / det,
            ]
        };
        let dq = solve([vx, vy]);
        let w1 = dq[0];
        let w12 = dq[0] + dq[1];
        // J̇ q̇ for this geometry.
        let jdot_dq = [
            -l1 * s1 * w1 * w1 - l2 * s12 * w12 * w12,
            -l1 * c1 * w1 * w1 - l2 * c12 * w12 * w12,
        ];
        let ddq = solve([ax - jdot_dq[0], ay - jdot_dq[1]]);
        ([q1, q2], dq, ddq)
    }
}
