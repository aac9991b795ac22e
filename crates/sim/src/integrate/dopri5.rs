//! Dormand–Prince 5(4) with embedded error estimate, used to advance over one simulation
//! step `h` in as many accepted sub-steps as the tolerance needs.

use super::{Derivative, State};
use crate::fmath;

/// Carried between simulation steps: the last accepted sub-step size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dopri5State {
    /// Next trial sub-step (s).
    pub substep_s: f64,
    /// Accepted sub-steps so far.
    pub accepted: u64,
    /// Rejected sub-steps so far.
    pub rejected: u64,
}

impl Dopri5State {
    /// Starts with a trial sub-step equal to the simulation step.
    pub fn new(step_s: f64) -> Self {
        Self {
            substep_s: step_s,
            accepted: 0,
            rejected: 0,
        }
    }
}

/// Most sub-steps (accepted or rejected) one simulation step may take.
pub const MAX_SUBSTEPS_PER_STEP: u32 = 20_000;

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// Error coefficients: b (5th order) − b* (4th order).
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

fn combo<const N: usize>(x: &State<N>, h: f64, terms: &[(f64, &Derivative<N>)]) -> State<N> {
    let mut out = *x;
    for (c, d) in terms {
        out.q += d.dq * (h * c);
        out.dq += d.ddq * (h * c);
    }
    out
}

/// Outcome of a failed adaptive step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Dopri5Failure<E> {
    /// The derivative function failed.
    Derivative(E),
    /// The sub-step fell below the minimum at time `t`.
    Underflow {
        /// Time (s).
        t_s: f64,
        /// Sub-step size (s).
        substep_s: f64,
    },
}

/// Advances from `(t, x)` over `[t, t + h]` with tolerances `rtol`, `atol`, given the
/// derivative `k1` at `(t, x)`.
#[allow(clippy::too_many_arguments)]
pub fn dopri5_step<const N: usize, E>(
    t: f64,
    x: &State<N>,
    k1: &Derivative<N>,
    h: f64,
    rtol: f64,
    atol: f64,
    st: &mut Dopri5State,
    mut f: impl FnMut(f64, &State<N>) -> Result<Derivative<N>, E>,
) -> Result<State<N>, Dopri5Failure<E>> {
    let t_end = t + h;
    // A discontinuous right-hand side (e.g. sign() evaluated in every stage) makes the error
    // control shrink the sub-step without end: give up below 1e-9 h or past a sub-step budget.
    let min_step = 1e-9 * h;
    let mut budget: u32 = MAX_SUBSTEPS_PER_STEP;
    let mut tc = t;
    let mut xc = *x;
    let mut k1c = *k1;
    let mut first = true;
    while tc < t_end {
        let remaining = t_end - tc;
        let mut dt = st.substep_s.min(remaining);
        // Avoid a sliver of a last sub-step.
        if remaining - dt < 1e-9 * h {
            dt = remaining;
        }
        if !first {
            k1c = f(tc, &xc).map_err(Dopri5Failure::Derivative)?;
        }
        loop {
            budget = budget.saturating_sub(1);
            if dt < min_step || budget == 0 {
                return Err(Dopri5Failure::Underflow {
                    t_s: tc,
                    substep_s: dt,
                });
            }
            let ev =
                |s: &State<N>,
                 tt: f64,
                 f: &mut dyn FnMut(f64, &State<N>) -> Result<Derivative<N>, E>| {
                    f(tt, s).map_err(Dopri5Failure::Derivative)
                };
            let k2 = ev(&combo(&xc, dt, &[(A21, &k1c)]), tc + C2 * dt, &mut f)?;
            let k3 = ev(
                &combo(&xc, dt, &[(A31, &k1c), (A32, &k2)]),
                tc + C3 * dt,
                &mut f,
            )?;
            let k4 = ev(
                &combo(&xc, dt, &[(A41, &k1c), (A42, &k2), (A43, &k3)]),
                tc + C4 * dt,
                &mut f,
            )?;
            let k5 = ev(
                &combo(&xc, dt, &[(A51, &k1c), (A52, &k2), (A53, &k3), (A54, &k4)]),
                tc + C5 * dt,
                &mut f,
            )?;
            let k6 = ev(
                &combo(
                    &xc,
                    dt,
                    &[(A61, &k1c), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)],
                ),
                tc + dt,
                &mut f,
            )?;
            let x_new = combo(
                &xc,
                dt,
                &[(B1, &k1c), (B3, &k3), (B4, &k4), (B5, &k5), (B6, &k6)],
            );
            let k7 = ev(&x_new, tc + dt, &mut f)?;
            let mut err: f64 = 0.0;
            for i in 0..N {
                let eq = dt
                    * (E1 * k1c.dq[i]
                        + E3 * k3.dq[i]
                        + E4 * k4.dq[i]
                        + E5 * k5.dq[i]
                        + E6 * k6.dq[i]
                        + E7 * k7.dq[i]);
                let ed = dt
                    * (E1 * k1c.ddq[i]
                        + E3 * k3.ddq[i]
                        + E4 * k4.ddq[i]
                        + E5 * k5.ddq[i]
                        + E6 * k6.ddq[i]
                        + E7 * k7.ddq[i]);
                let sq = atol + rtol * xc.q[i].abs().max(x_new.q[i].abs());
                let sd = atol + rtol * xc.dq[i].abs().max(x_new.dq[i].abs());
                err = err.max((eq / sq).abs()).max((ed / sd).abs());
            }
            if !err.is_finite() {
                err = 1e10;
            }
            let factor = if err == 0.0 {
                5.0
            } else {
                (0.9 * fmath::powf(err, -0.2)).clamp(0.2, 5.0)
            };
            if err <= 1.0 {
                st.accepted += 1;
                tc = if dt == remaining { t_end } else { tc + dt };
                xc = x_new;
                st.substep_s = (dt * factor).min(h);
                break;
            }
            st.rejected += 1;
            dt *= factor;
        }
        first = false;
    }
    Ok(xc)
}
