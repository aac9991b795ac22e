//! Estimates of the fastest closed-loop pole, to choose or explain the integration step.
//!
//! The closed-loop vector field (controller evaluated continuously) is linearised at a
//! state by central finite differences; the spectral radius of that `2N × 2N` Jacobian is
//! the fastest pole `|λ|`. Classical RK4 is stable for `h |λ| ≲ 2.78`; a zero-order-hold
//! controller needs `Ts |λ|` well below 2.

use crate::fmath;
use crate::integrate::{Derivative, Integrator, State};

/// RK4's stability limit on the negative real axis.
pub const RK4_STABILITY_LIMIT: f64 = 2.78;

/// The fastest closed-loop pole at one state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StiffnessEstimate {
    /// Spectral radius `|λ|_max` of the closed-loop Jacobian (1/s).
    pub fastest_pole_per_s: f64,
    /// Real part of that eigenvalue (1/s).
    pub real_part_per_s: f64,
}

impl StiffnessEstimate {
    /// Largest stable RK4 step (s).
    pub fn max_rk4_step_s(&self) -> f64 {
        RK4_STABILITY_LIMIT / self.fastest_pole_per_s
    }

    /// Whether RK4 at `step_s` is inside its stability region for this pole.
    pub fn rk4_stable(&self, step_s: f64) -> bool {
        step_s * self.fastest_pole_per_s < RK4_STABILITY_LIMIT
    }

    /// A sentence saying what to change.
    pub fn advice(&self, step_s: f64, period_steps: u64, integrator: Integrator) -> String {
        let lam = self.fastest_pole_per_s;
        let mut s = format!(
            "The fastest closed-loop pole is about {lam:.3e} 1/s (real part {:.3e}).",
            self.real_part_per_s
        );
        if matches!(integrator, Integrator::Rk4) {
            s.push_str(&format!(
                " RK4 needs step_s < {:.3e} s for it (step_s = {step_s:.3e} s gives h·|λ| = {:.2}, limit {RK4_STABILITY_LIMIT}).",
                self.max_rk4_step_s(),
                step_s * lam
            ));
        }
        if period_steps > 0 {
            let ts = period_steps as f64 * step_s;
            s.push_str(&format!(
                " With sampled control, period_s = {ts:.3e} s gives Ts·|λ| = {:.2}; keep it well below 2 or use continuous control.",
                ts * lam
            ));
        }
        s.push_str(" Reduce step_s (or period_s), or lower the gains / raise the inertia.");
        s
    }
}

/// Linearises the vector field `field` at `x` by central differences in the first `n`
/// joints' coordinates (those beyond are at rest: see [`crate::robot::Robot`]) and returns its
/// fastest eigenvalue; `None` when the field or its Jacobian is not finite there.
pub fn estimate<const N: usize>(
    x: &State<N>,
    n: usize,
    field: impl Fn(&State<N>) -> Option<Derivative<N>>,
) -> Option<StiffnessEstimate> {
    let n = n.min(N);
    let n2 = 2 * n;
    let mut jac = nalgebra::DMatrix::<f64>::zeros(n2, n2);
    for col in 0..n2 {
        let base = if col < n { x.q[col] } else { x.dq[col - n] };
        let eps = 1e-6 * (1.0 + base.abs());
        let mut plus = *x;
        let mut minus = *x;
        if col < n {
            plus.q[col] += eps;
            minus.q[col] -= eps;
        } else {
            plus.dq[col - n] += eps;
            minus.dq[col - n] -= eps;
        }
        let fp = field(&plus)?;
        let fm = field(&minus)?;
        for row in 0..n {
            jac[(row, col)] = (fp.dq[row] - fm.dq[row]) / (2.0 * eps);
            jac[(row + n, col)] = (fp.ddq[row] - fm.ddq[row]) / (2.0 * eps);
        }
    }
    if jac.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let eig = jac.complex_eigenvalues();
    // |λ| through fmath (`Complex::norm` is the platform's `hypot`).
    let modulus = |z: &nalgebra::Complex<f64>| fmath::hypot(z.re, z.im);
    let fastest = eig
        .iter()
        .max_by(|a, b| modulus(a).total_cmp(&modulus(b)))?;
    Some(StiffnessEstimate {
        fastest_pole_per_s: modulus(fastest),
        real_part_per_s: fastest.re,
    })
}
