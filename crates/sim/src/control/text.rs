//! A built-in law written in the law language ([`crate::expr`]): what the app's "edit as
//! text" turns the running law into, and what `tests/custom_laws.rs` runs against the law
//! itself. Each law's file says how it is written ([`super::ControlLaw::as_text`]); the texts
//! repeat the laws' order of operations, so that PD + gravity, computed torque, sliding mode
//! (49) and law (23) give their runs bit for bit, and laws (19), (21) to rounding (their
//! `sinh`/`cosh` and `ln cosh` are computed apart in the text).

use super::{ControllerConfig, ControllerKind, UserParam};
use crate::linalg::{Matrix, Vector};
use crate::params::ParamValue;

/// A law as text: its torque, its Lyapunov candidate and the parameters they read.
#[derive(Clone, Debug, PartialEq)]
pub struct LawText {
    /// `τ`, one entry a joint.
    pub tau: String,
    /// `V`, when the law has one.
    pub v: Option<String>,
    /// `(name, values (one, or one a joint), unit)`.
    pub params: Vec<(String, Vec<f64>, String)>,
}

impl LawText {
    /// The torque `tau` with no parameters yet.
    pub fn new(tau: &str) -> Self {
        Self {
            tau: tau.to_string(),
            v: None,
            params: Vec::new(),
        }
    }

    /// With the Lyapunov candidate `v`.
    pub fn v(mut self, v: &str) -> Self {
        self.v = Some(v.to_string());
        self
    }

    /// With the parameter `name` of values `values` (the first `joints` of a law's gain
    /// vector; written once when they are all equal).
    pub fn param(mut self, name: &str, values: &[f64], unit: &str) -> Self {
        let values = match values {
            [first, rest @ ..] if rest.iter().all(|v| v.to_bits() == first.to_bits()) => {
                vec![*first]
            }
            v => v.to_vec(),
        };
        self.params
            .push((name.to_string(), values, unit.to_string()));
        self
    }

    /// With the per-joint gain `name`: `v`'s first `joints` entries.
    pub fn gain<const N: usize>(
        self,
        name: &str,
        v: &Vector<N>,
        joints: usize,
        unit: &str,
    ) -> Self {
        let values: Vec<f64> = v.iter().take(joints).copied().collect();
        self.param(name, &values, unit)
    }

    /// With the gain matrix `name` as its diagonal; an error when it has an entry off it (a
    /// parameter of the law language is a number or one a joint).
    pub fn diagonal<const N: usize>(
        self,
        name: &str,
        m: &Matrix<N>,
        joints: usize,
        unit: &str,
    ) -> Result<Self, String> {
        for r in 0..joints {
            for c in 0..joints {
                if r != c && m[(r, c)] != 0.0 {
                    return Err(format!(
                        "{name} has entries off its diagonal ({name}[{}, {}] = {}): the law \
                         language's parameters are numbers or one a joint",
                        r + 1,
                        c + 1,
                        m[(r, c)]
                    ));
                }
            }
        }
        let d: Vec<f64> = (0..joints).map(|i| m[(i, i)]).collect();
        Ok(self.param(name, &d, unit))
    }

    /// The `[controller]` table of this law (`kind = "custom"`); each parameter's slider
    /// runs from 0 to the power of ten at or above ten times its largest value.
    pub fn config(&self) -> ControllerConfig {
        let mut c = ControllerConfig::new(ControllerKind::Custom).with("tau", self.tau.as_str());
        if let Some(v) = &self.v {
            c = c.with("v", v.as_str());
        }
        for (name, values, unit) in &self.params {
            let top = values.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let max = if top > 0.0 {
                crate::fmath::powf(10.0, crate::fmath::log10(10.0 * top).ceil())
            } else {
                1.0
            };
            c.param.insert(
                name.clone(),
                UserParam {
                    value: match values.as_slice() {
                        [one] => ParamValue::Number(*one),
                        v => ParamValue::List(v.to_vec()),
                    },
                    min: Some(if values.iter().any(|v| *v < 0.0) {
                        -max
                    } else {
                        0.0
                    }),
                    max: Some(max),
                    unit: (!unit.is_empty()).then(|| unit.clone()),
                },
            );
        }
        c
    }
}

/// The model feedforward of seed 000's Lyapunov laws, as written by
/// [`super::LawInput::tracking_feedforward`].
pub(super) const TRACKING_FEEDFORWARD: &str = "M*ddqr + C*dqr + g + B*dqr";

/// `½ ėᵀ M ė`, the kinetic part of seed 000's candidates.
pub(super) const TRACKING_KINETIC: &str = "0.5*dot(de, M*de)";
