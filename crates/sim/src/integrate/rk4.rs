//! Classical fourth-order Runge–Kutta. Linear stability: `|h λ| ≲ 2.78` on the negative
//! real axis — the bound that decides the step for the stiff seed-000 arm.

use super::{Derivative, Field, State};

/// One RK4 step of size `h` from `(t, x)` whose first-stage derivative `k1` the caller has
/// already evaluated (it doubles as the output sample at `t`). `f.at(t, x)` evaluates the
/// closed-loop derivative.
#[inline(always)]
pub fn rk4_step<const N: usize, E, F: Field<N, Error = E>>(
    t: f64,
    x: &State<N>,
    k1: &Derivative<N>,
    h: f64,
    mut f: F,
) -> Result<State<N>, E> {
    let moves_z = F::MOVES_Z;
    let half = 0.5 * h;
    let k2 = f.at(t + half, &x.add_scaled(k1, half, moves_z))?;
    let k3 = f.at_same_time(t + half, &x.add_scaled(&k2, half, moves_z))?;
    let k4 = f.at(t + h, &x.add_scaled(&k3, h, moves_z))?;
    let w = h / 6.0;
    Ok(State {
        q: x.q + (k1.dq + (k2.dq + k3.dq) * 2.0 + k4.dq) * w,
        dq: x.dq + (k1.ddq + (k2.ddq + k3.ddq) * 2.0 + k4.ddq) * w,
        z: if moves_z {
            x.z + (k1.dz + (k2.dz + k3.dz) * 2.0 + k4.dz) * w
        } else {
            x.z
        },
    })
}
