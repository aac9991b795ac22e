//! Typed errors: configuration problems (bad scenario values) and simulation failures.

use thiserror::Error;

/// A scenario or parameter set that cannot be simulated as given.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum ConfigError {
    /// The TOML text does not parse or does not match the schema; the message carries the
    /// line and column.
    #[error("{0}")]
    Parse(String),
    /// A value outside its documented range.
    #[error("{location}`{key}` = {shown} is out of range: expected {expected}", shown = show_number(*.value))]
    OutOfRange {
        /// Dotted key, e.g. `controller.alpha`.
        key: String,
        /// The offending value.
        value: f64,
        /// The accepted range, in words.
        expected: String,
        /// `"line L, column C: "` when known, else empty.
        location: String,
    },
    /// A vector with the wrong number of entries for the robot.
    #[error("{location}`{key}` has {found} entries but the robot has {expected} joints")]
    WrongLength {
        /// Dotted key.
        key: String,
        /// Entries given.
        found: usize,
        /// Joints of the robot.
        expected: usize,
        /// `"line L, column C: "` when known, else empty.
        location: String,
    },
    /// Any other inconsistency, explained.
    #[error("`{key}`: {message}")]
    Invalid {
        /// Dotted key.
        key: String,
        /// What is wrong and what to do.
        message: String,
    },
}

/// A number as a user wrote it: plain for ordinary magnitudes, scientific otherwise.
pub fn show_number(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-4..1e7).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

impl ConfigError {
    /// An [`ConfigError::OutOfRange`] without a source location.
    pub fn out_of_range(key: &str, value: f64, expected: &str) -> Self {
        Self::OutOfRange {
            key: key.into(),
            value,
            expected: expected.into(),
            location: String::new(),
        }
    }

    /// A [`ConfigError::WrongLength`] without a source location.
    pub fn wrong_length(key: &str, found: usize, expected: usize) -> Self {
        Self::WrongLength {
            key: key.into(),
            found,
            expected,
            location: String::new(),
        }
    }

    /// The dotted key this error is about, when it has one.
    pub fn key(&self) -> Option<&str> {
        match self {
            Self::Parse(_) => None,
            Self::OutOfRange { key, .. }
            | Self::WrongLength { key, .. }
            | Self::Invalid { key, .. } => Some(key),
        }
    }

    /// Attaches a `line L, column C` location to the error (used by the scenario loader).
    pub fn with_location(mut self, line: usize, column: usize) -> Self {
        let loc = format!("line {line}, column {column}: ");
        match &mut self {
            Self::OutOfRange { location, .. } | Self::WrongLength { location, .. } => {
                *location = loc
            }
            Self::Invalid { message, .. } => {
                *message = format!("{message} (at {})", loc.trim_end_matches(": "))
            }
            Self::Parse(_) => {}
        }
        self
    }
}

/// What went wrong during a run.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum SimError {
    /// The state left every physical bound (or became NaN/∞).
    #[error(
        "simulation diverged at t = {t_s:.6} s (step {step}): joint {joint} {quantity} = {value:.3e}. {advice}"
    )]
    Diverged {
        /// Time of the first bad state (s).
        t_s: f64,
        /// Integrator step index.
        step: u64,
        /// Joint number, 1-based.
        joint: usize,
        /// `"position"`, `"velocity"` or `"torque"`.
        quantity: &'static str,
        /// The offending value.
        value: f64,
        /// What to change, e.g. the step against the fastest closed-loop pole.
        advice: String,
    },
    /// The inertia matrix could not be inverted.
    #[error("inertia matrix singular at t = {t_s:.6} s; check the robot's masses and inertias")]
    SingularInertia {
        /// Time (s).
        t_s: f64,
    },
    /// The adaptive integrator could not meet its tolerance.
    #[error(
        "dopri5 could not meet its tolerance at t = {t_s:.6} s (sub-step {min_step_s:.1e} s, or more than \
         20000 sub-steps in one step): the dynamics are too stiff or discontinuous for dopri5 at rtol/atol — use rk4 with a small step_s, sampled control \
         (period_s > 0), or a smooth switching law (sat/tanh)"
    )]
    StepSizeUnderflow {
        /// Time (s).
        t_s: f64,
        /// The step at which it gave up (s).
        min_step_s: f64,
    },
}

impl SimError {
    /// Time at which the run failed (s).
    pub fn time_s(&self) -> f64 {
        match self {
            Self::Diverged { t_s, .. }
            | Self::SingularInertia { t_s }
            | Self::StepSizeUnderflow { t_s, .. } => *t_s,
        }
    }
}
