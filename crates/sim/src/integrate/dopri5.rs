//! Dormand–Prince 5(4) with embedded error estimate, used to advance over one simulation
//! step `h` in as many accepted sub-steps as the tolerance needs.

use super::{Derivative, State};
use crate::fmath;
use crate::linalg::Vector;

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

fn combo<const N: usize>(
    x: &State<N>,
    h: f64,
    terms: &[(f64, &Derivative<N>)],
    moves_z: bool,
) -> State<N> {
    let mut out = *x;
    for (c, d) in terms {
        out.q += d.dq * (h * c);
        out.dq += d.ddq * (h * c);
        if moves_z {
            out.z += d.dz * (h * c);
        }
    }
    out
}

/// The largest local error of one part of the state over the joints, each scaled by its
/// tolerance `atol + rtol · max(|x0|, |x1|)`: `k` holds that part of the derivatives at the
/// stages the error estimate weighs (1, 3, 4, 5, 6, 7).
#[inline(always)]
fn scaled_error<const N: usize>(
    dt: f64,
    k: [&Vector<N>; 6],
    x0: &Vector<N>,
    x1: &Vector<N>,
    atol: f64,
    rtol: f64,
) -> f64 {
    let mut err: f64 = 0.0;
    for i in 0..N {
        let e = dt
            * (E1 * k[0][i]
                + E3 * k[1][i]
                + E4 * k[2][i]
                + E5 * k[3][i]
                + E6 * k[4][i]
                + E7 * k[5][i]);
        let s = atol + rtol * x0[i].abs().max(x1[i].abs());
        err = err.max((e / s).abs());
    }
    err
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
/// derivative `k1` at `(t, x)`. `moves_z`: the control law has state of its own
/// ([`super::Field::MOVES_Z`]), integrated and error-controlled with the plant's.
#[allow(clippy::too_many_arguments)]
pub fn dopri5_step<const N: usize, E>(
    t: f64,
    x: &State<N>,
    k1: &Derivative<N>,
    h: f64,
    rtol: f64,
    atol: f64,
    st: &mut Dopri5State,
    moves_z: bool,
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
            let k2 = ev(
                &combo(&xc, dt, &[(A21, &k1c)], moves_z),
                tc + C2 * dt,
                &mut f,
            )?;
            let k3 = ev(
                &combo(&xc, dt, &[(A31, &k1c), (A32, &k2)], moves_z),
                tc + C3 * dt,
                &mut f,
            )?;
            let k4 = ev(
                &combo(&xc, dt, &[(A41, &k1c), (A42, &k2), (A43, &k3)], moves_z),
                tc + C4 * dt,
                &mut f,
            )?;
            let k5 = ev(
                &combo(
                    &xc,
                    dt,
                    &[(A51, &k1c), (A52, &k2), (A53, &k3), (A54, &k4)],
                    moves_z,
                ),
                tc + C5 * dt,
                &mut f,
            )?;
            let k6 = ev(
                &combo(
                    &xc,
                    dt,
                    &[(A61, &k1c), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)],
                    moves_z,
                ),
                tc + dt,
                &mut f,
            )?;
            let x_new = combo(
                &xc,
                dt,
                &[(B1, &k1c), (B3, &k3), (B4, &k4), (B5, &k5), (B6, &k6)],
                moves_z,
            );
            let k7 = ev(&x_new, tc + dt, &mut f)?;
            let k = |f: fn(&Derivative<N>) -> &Vector<N>| {
                [f(&k1c), f(&k3), f(&k4), f(&k5), f(&k6), f(&k7)]
            };
            let mut err = scaled_error(dt, k(|d| &d.dq), &xc.q, &x_new.q, atol, rtol).max(
                scaled_error(dt, k(|d| &d.ddq), &xc.dq, &x_new.dq, atol, rtol),
            );
            if moves_z {
                err = err.max(scaled_error(dt, k(|d| &d.dz), &xc.z, &x_new.z, atol, rtol));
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
