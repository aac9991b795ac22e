//! The `[controller]` table of a scenario (and what the app's sliders edit): the law's kind and
//! its written parameters, checked against the one declaration of each law's parameters
//! ([`super::LawSpec::params`]) and turned into a typed [`Controller`] by the law's own `build`.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::{bounded_family, Controller, ControllerKind};
use crate::error::ConfigError;
use crate::linalg::{Matrix, Vector};
use crate::params::{DefaultContext, ParamSet, ParamSpec, ParamValue, Reader};

/// A parameter that a law written as text declares (`[controller.param.NAME]`): its value
/// (one, or one a joint), the slider's range and its unit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UserParam {
    /// One number, or one a joint.
    pub value: ParamValue,
    /// The least value (the slider's lower end).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    /// The largest value.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
    /// Its unit, as shown.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
}

/// The `[controller]` table: the law and the parameters written for it. Keys that the law
/// does not declare are rejected by [`ControllerConfig::build`] (and by scenario validation).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControllerConfig {
    /// Which law.
    pub kind: ControllerKind,
    /// The parameters a law written as text declares (`kind = "custom"`).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub param: BTreeMap<String, UserParam>,
    /// The written parameters; unset ones take their declared default.
    #[serde(flatten)]
    pub params: ParamSet,
}

/// A built controller and the non-fatal findings about its parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct BuiltController<const N: usize> {
    /// The law.
    pub controller: Controller<N>,
    /// Warnings (e.g. tuning rule (30) intervals violated).
    pub warnings: Vec<String>,
}

/// What a law's `build` reads: its written parameters against its declaration, the
/// robot's motor torque limits (tuning rule (30)) and where its warnings go.
pub struct Build<'a, const N: usize> {
    /// The parameters, read against the law's declaration.
    pub reader: Reader<'a>,
    /// Motor torque limits (N m), one per coordinate.
    pub torque_limits: &'a Vector<N>,
    /// The arm's joints `n ≤ N`: a per-joint parameter has `n` values (see
    /// [`crate::robot::Robot`] for the coordinates beyond).
    pub joints: usize,
    /// The parameters a law written as text declares.
    pub declared: &'a BTreeMap<String, UserParam>,
    /// Non-fatal findings about the parameters.
    pub warnings: Vec<String>,
}

impl<const N: usize> Build<'_, N> {
    /// A per-joint parameter: `n` values written (or one for all); the coordinates at rest
    /// beyond `n` repeat the last joint's value, a valid one, so that no law divides by zero
    /// there (their torque is not applied).
    pub fn joints(&self, key: &str) -> Result<Vector<N>, ConfigError> {
        self.reader
            .per_joint(key, self.joints)
            .map(|v| vector_of::<N>(&v))
    }

    /// A scalar parameter.
    pub fn scalar(&self, key: &str) -> Result<f64, ConfigError> {
        self.reader.scalar(key)
    }

    /// A choice among words.
    pub fn word(&self, key: &str) -> Result<&str, ConfigError> {
        self.reader.word(key)
    }

    /// Whether `key` is written.
    pub fn is_set(&self, key: &str) -> bool {
        self.reader.is_set(key)
    }

    /// A matrix parameter that must be symmetric positive definite (the Lyapunov laws' `α`).
    ///
    /// `n × n` values written; the identity beyond (the coordinates at rest).
    pub fn spd_matrix(&self, key: &str) -> Result<Matrix<N>, ConfigError> {
        let n = self.joints;
        let rows = self.reader.matrix(key, n)?;
        let m = Matrix::<N>::from_fn(|i, j| {
            if i < n && j < n {
                rows[i][j]
            } else if i == j {
                1.0
            } else {
                0.0
            }
        });
        check_spd(&format!("controller.{key}"), &m)?;
        Ok(m)
    }
}

/// `v` in the first coordinates, its last value repeated beyond (see [`Build::joints`]).
pub(super) fn vector_of<const N: usize>(v: &[f64]) -> Vector<N> {
    crate::linalg::vector_extended(v, 0.0)
}

fn check_spd<const N: usize>(key: &str, m: &Matrix<N>) -> Result<(), ConfigError> {
    let asym = (m - m.transpose()).abs().max();
    if asym > 1e-12 * m.abs().max().max(1.0) {
        return Err(ConfigError::Invalid {
            key: key.into(),
            message: "alpha must be symmetric (the laws use the gradient 2·alpha·e of e^T alpha e)"
                .into(),
        });
    }
    let min_eig = nalgebra::DMatrix::from_iterator(N, N, m.iter().copied())
        .symmetric_eigenvalues()
        .min();
    if min_eig <= 0.0 {
        return Err(ConfigError::out_of_range(
            key,
            min_eig,
            "a positive definite matrix (smallest eigenvalue > 0)",
        ));
    }
    Ok(())
}

impl ControllerConfig {
    /// A configuration of `kind` with every parameter at its default.
    pub fn new(kind: ControllerKind) -> Self {
        Self {
            kind,
            param: BTreeMap::new(),
            params: ParamSet::new(),
        }
    }

    /// Sets a parameter (checked when the controller is built).
    pub fn set(&mut self, key: &str, value: impl Into<ParamValue>) -> &mut Self {
        self.params.insert(key.to_string(), value.into());
        self
    }

    /// The same configuration with `key` set.
    pub fn with(mut self, key: &str, value: impl Into<ParamValue>) -> Self {
        self.set(key, value);
        self
    }

    /// A reader of the parameters against this law's declaration.
    pub fn reader<'a>(&'a self, context: &'a DefaultContext) -> Reader<'a> {
        Reader {
            section: "controller",
            specs: self.kind.params(),
            set: &self.params,
            context,
        }
    }

    /// Whether the law's other group of parameters is chosen ([`super::LawSpec::alternatives`]:
    /// the bounded family's gains given directly, `kp_hat` and `kv_hat`, rather than by rule
    /// (30)).
    pub fn explicit_gains(&self) -> bool {
        self.kind
            .spec()
            .alternatives
            .is_some_and(|a| a.other_chosen(&self.params))
    }

    /// Validates the parameters and builds the law for an `N`-joint robot whose motor torque
    /// limits are `torque_limits` (used by tuning rule (30)).
    pub fn build<const N: usize>(
        &self,
        torque_limits: &Vector<N>,
    ) -> Result<BuiltController<N>, ConfigError> {
        self.build_for(torque_limits, N)
    }

    /// [`Self::build`] for an arm of `joints ≤ N` joints in a simulation of capacity `N`
    /// (see [`crate::robot::Robot`]): `joints` values a per-joint parameter.
    pub fn build_for<const N: usize>(
        &self,
        torque_limits: &Vector<N>,
        joints: usize,
    ) -> Result<BuiltController<N>, ConfigError> {
        let joints = joints.min(N);
        let context = DefaultContext {
            torque_limits_nm: torque_limits.iter().take(joints).copied().collect(),
            two_link: None,
        };
        let reader = self.reader(&context);
        reader.check_keys(&format!("kind = \"{}\"", self.kind.key()))?;
        if self.kind != ControllerKind::Custom && !self.param.is_empty() {
            return Err(ConfigError::Invalid {
                key: "controller.param".into(),
                message: format!(
                    "[controller.param.*] declares the parameters of a law written as text \
                     (kind = \"custom\"); kind = \"{}\" takes its parameters as keys of \
                     [controller]",
                    self.kind.key()
                ),
            });
        }
        let mut b = Build {
            reader,
            torque_limits,
            joints,
            declared: &self.param,
            warnings: Vec::new(),
        };
        let controller = Controller::build(self.kind, &mut b)?;
        Ok(BuiltController {
            controller,
            warnings: b.warnings,
        })
    }

    /// `(k̂_p, k̂_v)` that tuning rule (30) gives for this configuration's `δ`, `γ` and the motor
    /// limits `torque_limits_nm` (one per joint).
    pub fn rule30_gains(
        &self,
        torque_limits_nm: &[f64],
    ) -> Result<(Vec<f64>, Vec<f64>), ConfigError> {
        bounded_family::rule30_gains(&self.params, torque_limits_nm)
    }
}

/// The declared range of a key of any law (the first law that declares it).
pub fn key_spec(kind: ControllerKind, key: &str) -> Option<&'static ParamSpec> {
    crate::params::find(kind.params(), key)
}
