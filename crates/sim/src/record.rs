//! The record of one closed-loop evaluation: what the loop produces at every step and what
//! the metrics, the traces and the outputs read. A leaf module (no dependency on the loop).

use crate::integrate::State;
use crate::linalg::Vector;
use crate::reference::ReferenceSample;
use crate::robot::Dynamics;

/// The closed loop evaluated at one state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evaluation<const N: usize> {
    /// Time (s).
    pub t_s: f64,
    /// State.
    pub state: State<N>,
    /// Reference at `t_s`.
    pub reference: ReferenceSample<N>,
    /// Controller output (N m).
    pub tau_cmd: Vector<N>,
    /// Torque applied to the plant after saturation (N m).
    pub tau: Vector<N>,
    /// Plant acceleration under `tau`.
    pub ddq: Vector<N>,
    /// Model terms at the state.
    pub dynamics: Dynamics<N>,
}
