//! Desired trajectories `q_d(t)` with their velocities and accelerations.
//!
//! - [`Reference::Ramp`]: `θ_d(t) = θ_d0 + w t` — seed 000's straight-line joint
//!   trajectories ("movimiento circular uniforme para cada una de las articulaciones").
//! - [`Reference::Setpoint`]: constant `q_d` (seed 003's regulation problem).
//! - [`Reference::Sine`]: `q_d,i = c_i + a_i sin(2π f_i t + φ_i)` per joint.
//! - [`Reference::TipCircle`]: a circle of the spoon tip, turned into joint references by
//!   closed-form inverse kinematics (see [`tip_circle`]).

pub mod tip_circle;

use crate::fmath;
use crate::linalg::Vector;
pub use tip_circle::TipCircle;

/// Desired position, velocity and acceleration at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceSample<const N: usize> {
    /// `q_d` (rad).
    pub q: Vector<N>,
    /// `q̇_d` (rad/s).
    pub dq: Vector<N>,
    /// `q̈_d` (rad/s²).
    pub ddq: Vector<N>,
}

impl<const N: usize> ReferenceSample<N> {
    /// Rest at the origin.
    pub fn zeros() -> Self {
        Self {
            q: Vector::<N>::zeros(),
            dq: Vector::<N>::zeros(),
            ddq: Vector::<N>::zeros(),
        }
    }
}

/// A joint-space reference trajectory.
#[derive(Clone, Debug, PartialEq)]
pub enum Reference<const N: usize> {
    /// `q_d(t) = q0 + rate · t`.
    Ramp {
        /// Start (rad).
        q0: Vector<N>,
        /// Constant rate (rad/s).
        rate: Vector<N>,
    },
    /// Constant `q_d`.
    Setpoint {
        /// Target (rad).
        q: Vector<N>,
    },
    /// Per-joint sinusoid.
    Sine {
        /// Offset (rad).
        offset: Vector<N>,
        /// Amplitude (rad).
        amplitude: Vector<N>,
        /// Frequency (Hz).
        frequency_hz: Vector<N>,
        /// Phase (rad).
        phase: Vector<N>,
    },
    /// A circle of the tool tip (planar two-link arms only).
    TipCircle(TipCircle),
}

impl<const N: usize> Reference<N> {
    /// Evaluates the reference at `t_s` (the straight lines inline, in every stage).
    #[inline(always)]
    pub fn sample(&self, t_s: f64) -> ReferenceSample<N> {
        match self {
            Self::Ramp { q0, rate } => ReferenceSample {
                q: q0 + rate * t_s,
                dq: *rate,
                ddq: Vector::<N>::zeros(),
            },
            Self::Setpoint { q } => ReferenceSample {
                q: *q,
                dq: Vector::<N>::zeros(),
                ddq: Vector::<N>::zeros(),
            },
            Self::Sine {
                offset,
                amplitude,
                frequency_hz,
                phase,
            } => sine_sample(offset, amplitude, frequency_hz, phase, t_s),
            Self::TipCircle(c) => tip_circle_sample(c, t_s),
        }
    }
}

/// [`Reference::Sine`] at `t_s` (a call: it costs trigonometry anyway).
#[inline(never)]
fn sine_sample<const N: usize>(
    offset: &Vector<N>,
    amplitude: &Vector<N>,
    frequency_hz: &Vector<N>,
    phase: &Vector<N>,
    t_s: f64,
) -> ReferenceSample<N> {
    let mut s = ReferenceSample {
        q: *offset,
        dq: Vector::<N>::zeros(),
        ddq: Vector::<N>::zeros(),
    };
    for i in 0..N {
        let w = std::f64::consts::TAU * frequency_hz[i];
        let (sn, cs) = fmath::sin_cos(w * t_s + phase[i]);
        s.q[i] += amplitude[i] * sn;
        s.dq[i] = amplitude[i] * w * cs;
        s.ddq[i] = -amplitude[i] * w * w * sn;
    }
    s
}

/// [`Reference::TipCircle`] at `t_s`, in its first two joints (a call, as above).
#[inline(never)]
fn tip_circle_sample<const N: usize>(c: &TipCircle, t_s: f64) -> ReferenceSample<N> {
    let (q, dq, ddq) = c.joint_sample(t_s);
    let mut s = ReferenceSample {
        q: Vector::<N>::zeros(),
        dq: Vector::<N>::zeros(),
        ddq: Vector::<N>::zeros(),
    };
    for i in 0..N.min(2) {
        s.q[i] = q[i];
        s.dq[i] = dq[i];
        s.ddq[i] = ddq[i];
    }
    s
}
