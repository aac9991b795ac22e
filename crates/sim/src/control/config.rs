//! Run-time controller configuration (the `[controller]` table of a scenario, and what the
//! app's sliders edit), validated and turned into a typed [`Controller`].

use serde::{Deserialize, Serialize};

use super::{
    BoundedFamily, ComputedTorque, Controller, GainShape, LogCoshVariant, LyapunovCosh,
    LyapunovLogCosh, LyapunovQuadratic, PdGravity, Sliding, Switch, TuningRule,
};
use crate::error::ConfigError;
use crate::linalg::{Matrix, Vector};

/// Which law.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// Seed 000 eq. (19).
    LyapunovCosh,
    /// Seed 000 eq. (21).
    LyapunovLogcosh,
    /// Seed 000 eq. (23).
    LyapunovQuadratic,
    /// Seed 000 eq. (49).
    Sliding,
    /// Seed 003 eq. (8).
    BoundedFamily,
    /// PD + gravity compensation.
    PdGravity,
    /// Computed torque.
    ComputedTorque,
}

impl ControllerKind {
    /// Every kind, in display order.
    pub const ALL: [Self; 7] = [
        Self::LyapunovCosh,
        Self::LyapunovLogcosh,
        Self::LyapunovQuadratic,
        Self::Sliding,
        Self::BoundedFamily,
        Self::PdGravity,
        Self::ComputedTorque,
    ];

    /// The scenario-file spelling.
    pub fn key(self) -> &'static str {
        match self {
            Self::LyapunovCosh => "lyapunov_cosh",
            Self::LyapunovLogcosh => "lyapunov_logcosh",
            Self::LyapunovQuadratic => "lyapunov_quadratic",
            Self::Sliding => "sliding",
            Self::BoundedFamily => "bounded_family",
            Self::PdGravity => "pd_gravity",
            Self::ComputedTorque => "computed_torque",
        }
    }

    /// A human label with the seed equation.
    pub fn label(self) -> &'static str {
        match self {
            Self::LyapunovCosh => "Lyapunov cosh (19)",
            Self::LyapunovLogcosh => "Lyapunov log-cosh (21)",
            Self::LyapunovQuadratic => "Lyapunov quadratic (23)",
            Self::Sliding => "Sliding mode (49)",
            Self::BoundedFamily => "Bounded family (8)",
            Self::PdGravity => "PD + gravity",
            Self::ComputedTorque => "Computed torque",
        }
    }

    /// The keys of `[controller]` this kind accepts (besides `kind`).
    pub fn keys(self) -> &'static [&'static str] {
        match self {
            Self::LyapunovCosh | Self::LyapunovQuadratic => &["alpha"],
            Self::LyapunovLogcosh => &["alpha", "variant"],
            Self::Sliding => &["lambda", "k", "switch", "phi"],
            Self::BoundedFamily => &[
                "shape", "psi", "delta", "gamma", "kp_hat", "kv_hat", "epsilon0",
            ],
            Self::PdGravity | Self::ComputedTorque => &["kp", "kv"],
        }
    }
}

/// A gain given as a scalar (times identity), a diagonal, or a full matrix.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum GainMatrix {
    /// `a I`.
    Scalar(f64),
    /// `diag(a_1, …, a_n)`.
    Diagonal(Vec<f64>),
    /// Row-major rows.
    Full(Vec<Vec<f64>>),
}

/// A per-joint value: one number for every joint, or one each.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PerJoint {
    /// The same for every joint.
    Scalar(f64),
    /// One per joint.
    Each(Vec<f64>),
}

impl PerJoint {
    /// Expands to `n` values.
    pub fn values(&self, n: usize) -> Vec<f64> {
        match self {
            Self::Scalar(v) => vec![*v; n],
            Self::Each(v) => v.clone(),
        }
    }
}

impl From<Vec<f64>> for PerJoint {
    fn from(v: Vec<f64>) -> Self {
        Self::Each(v)
    }
}

/// Switching function names of the sliding law.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SwitchKind {
    /// `sign(S)`.
    #[default]
    Sign,
    /// `sat(S/φ)`.
    Sat,
    /// `tanh(S/φ)`.
    Tanh,
}

/// The `[controller]` table. Keys that do not apply to `kind` are rejected.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerConfig {
    /// Which law.
    pub kind: ControllerKind,
    /// `α` of laws (19), (21), (23); default `0.3 I` (seed 000 section 5.3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha: Option<GainMatrix>,
    /// Law (21): `printed` (default) or `gradient`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variant: Option<LogCoshVariant>,
    /// Sliding `λ_i` (1/s); default 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lambda: Option<PerJoint>,
    /// Sliding `k_i` (rad/s²); default 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k: Option<PerJoint>,
    /// Sliding switching function; default `sign`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub switch: Option<SwitchKind>,
    /// Boundary layer `φ` of `sat`/`tanh`; default 0.05.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phi: Option<f64>,
    /// Bounded family gain shape: `tanh` (17), `atan` (18), `algebraic` (19).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape: Option<GainShape>,
    /// Bounded family `ψ_i`; default 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub psi: Option<PerJoint>,
    /// Rule (30) `δ_i`; default `0.85 ω_i` (the seed's recommendation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delta: Option<PerJoint>,
    /// Rule (30) `γ_i`; default 0.8.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma: Option<PerJoint>,
    /// `k̂_pi` given directly (instead of rule (30)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kp_hat: Option<PerJoint>,
    /// `k̂_vi` given directly (instead of rule (30)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kv_hat: Option<PerJoint>,
    /// `ε0` of the strict Lyapunov function (23); default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub epsilon0: Option<f64>,
    /// PD / computed-torque proportional gains.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kp: Option<PerJoint>,
    /// PD / computed-torque derivative gains.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kv: Option<PerJoint>,
}

/// A built controller and the non-fatal findings about its parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct BuiltController<const N: usize> {
    /// The law.
    pub controller: Controller<N>,
    /// Warnings (e.g. tuning rule (30) intervals violated).
    pub warnings: Vec<String>,
}

/// Documented ranges: (key, min, max, min inclusive).
const RANGES: &[(&str, f64, f64, bool)] = &[
    ("lambda", 0.0, 1.0e3, false),
    ("k", 0.0, 1.0e4, false),
    ("phi", 0.0, 10.0, false),
    ("psi", 0.0, 100.0, false),
    ("delta", 0.0, 100.0, false),
    ("gamma", 0.0, 10.0, false),
    ("kp_hat", 0.0, 1.0e4, false),
    ("kv_hat", 0.0, 1.0e4, false),
    ("epsilon0", 0.0, 10.0, true),
    ("kp", 0.0, 1.0e6, true),
    ("kv", 0.0, 1.0e5, true),
];

/// Largest magnitude accepted in `α`.
pub const ALPHA_MAX: f64 = 1.0e4;

/// The documented range of a per-joint or scalar key: `(min, max, min inclusive)`.
pub fn key_range(key: &str) -> Option<(f64, f64, bool)> {
    if key == "alpha" {
        return Some((0.0, ALPHA_MAX, false));
    }
    RANGES.iter().find(|r| r.0 == key).map(|r| (r.1, r.2, r.3))
}

fn check_value(key: &str, v: f64) -> Result<f64, ConfigError> {
    let Some((lo, hi, lo_inclusive)) = key_range(key) else {
        return Ok(v);
    };
    let ok = v.is_finite() && v <= hi && (v > lo || (lo_inclusive && v == lo));
    if ok {
        Ok(v)
    } else {
        let open = if lo_inclusive { "[" } else { "(" };
        Err(ConfigError::out_of_range(
            &format!("controller.{key}"),
            v,
            &format!("a number in {open}{lo}, {hi}]"),
        ))
    }
}

fn per_joint<const N: usize>(
    key: &str,
    value: Option<&PerJoint>,
    default: f64,
) -> Result<Vector<N>, ConfigError> {
    let values = value.map_or_else(|| vec![default; N], |p| p.values(N));
    if values.len() != N {
        return Err(ConfigError::wrong_length(
            &format!("controller.{key}"),
            values.len(),
            N,
        ));
    }
    let mut out = Vector::<N>::zeros();
    for (o, v) in out.iter_mut().zip(values) {
        *o = check_value(key, v)?;
    }
    Ok(out)
}

fn alpha_matrix<const N: usize>(value: Option<&GainMatrix>) -> Result<Matrix<N>, ConfigError> {
    let key = "controller.alpha";
    let m = match value {
        None => Matrix::<N>::identity() * 0.3,
        Some(GainMatrix::Scalar(a)) => Matrix::<N>::identity() * *a,
        Some(GainMatrix::Diagonal(d)) => {
            if d.len() != N {
                return Err(ConfigError::wrong_length(key, d.len(), N));
            }
            Matrix::<N>::from_diagonal(&Vector::<N>::from_column_slice(d))
        }
        Some(GainMatrix::Full(rows)) => {
            if rows.len() != N {
                return Err(ConfigError::wrong_length(key, rows.len(), N));
            }
            let mut m = Matrix::<N>::zeros();
            for (i, row) in rows.iter().enumerate() {
                if row.len() != N {
                    return Err(ConfigError::wrong_length(
                        &format!("{key}[{i}]"),
                        row.len(),
                        N,
                    ));
                }
                for (j, v) in row.iter().enumerate() {
                    m[(i, j)] = *v;
                }
            }
            m
        }
    };
    if let Some(bad) = m.iter().find(|v| !v.is_finite() || v.abs() > ALPHA_MAX) {
        return Err(ConfigError::out_of_range(
            key,
            *bad,
            &format!("finite entries with |a| <= {ALPHA_MAX}"),
        ));
    }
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
    Ok(m)
}

impl ControllerConfig {
    /// A configuration of `kind` with every parameter at its default.
    pub fn new(kind: ControllerKind) -> Self {
        Self {
            kind,
            alpha: None,
            variant: None,
            lambda: None,
            k: None,
            switch: None,
            phi: None,
            shape: None,
            psi: None,
            delta: None,
            gamma: None,
            kp_hat: None,
            kv_hat: None,
            epsilon0: None,
            kp: None,
            kv: None,
        }
    }

    /// A copy with every key of `kind` set, the unset ones at their defaults (what a UI shows
    /// as slider values). `torque_limits` are the robot's motor limits (for rule (30)'s
    /// default `δ = 0.85 ω`).
    pub fn filled(&self, torque_limits: &[f64]) -> Self {
        let n = torque_limits.len();
        let each = |v: &Option<PerJoint>, d: f64| {
            Some(PerJoint::Each(
                v.as_ref().map_or_else(|| vec![d; n], |p| p.values(n)),
            ))
        };
        let mut c = Self::new(self.kind);
        match self.kind {
            ControllerKind::LyapunovCosh
            | ControllerKind::LyapunovQuadratic
            | ControllerKind::LyapunovLogcosh => {
                c.alpha = Some(
                    self.alpha
                        .clone()
                        .unwrap_or_else(|| GainMatrix::Diagonal(vec![0.3; n])),
                );
                if self.kind == ControllerKind::LyapunovLogcosh {
                    c.variant = Some(self.variant.unwrap_or_default());
                }
            }
            ControllerKind::Sliding => {
                c.lambda = each(&self.lambda, 1.0);
                c.k = each(&self.k, 1.0);
                c.switch = Some(self.switch.unwrap_or_default());
                c.phi = Some(self.phi.unwrap_or(0.05));
            }
            ControllerKind::BoundedFamily => {
                c.shape = Some(self.shape.unwrap_or_default());
                c.psi = each(&self.psi, 1.0);
                c.epsilon0 = Some(self.epsilon0.unwrap_or(0.0));
                if self.kp_hat.is_some() || self.kv_hat.is_some() {
                    c.kp_hat = each(&self.kp_hat, 1.0);
                    c.kv_hat = each(&self.kv_hat, 1.0);
                } else {
                    let delta = self.delta.as_ref().map_or_else(
                        || {
                            torque_limits
                                .iter()
                                .map(|t| 0.85 * t.sqrt() / 2.0)
                                .collect()
                        },
                        |p| p.values(n),
                    );
                    c.delta = Some(PerJoint::Each(delta));
                    c.gamma = each(&self.gamma, 0.8);
                }
            }
            ControllerKind::PdGravity => {
                c.kp = each(&self.kp, 10.0);
                c.kv = each(&self.kv, 2.0);
            }
            ControllerKind::ComputedTorque => {
                c.kp = each(&self.kp, 100.0);
                c.kv = each(&self.kv, 20.0);
            }
        }
        c
    }

    /// Names of the keys that are set but do not belong to `kind`.
    pub fn foreign_keys(&self) -> Vec<&'static str> {
        let set: [(&'static str, bool); 15] = [
            ("alpha", self.alpha.is_some()),
            ("variant", self.variant.is_some()),
            ("lambda", self.lambda.is_some()),
            ("k", self.k.is_some()),
            ("switch", self.switch.is_some()),
            ("phi", self.phi.is_some()),
            ("shape", self.shape.is_some()),
            ("psi", self.psi.is_some()),
            ("delta", self.delta.is_some()),
            ("gamma", self.gamma.is_some()),
            ("kp_hat", self.kp_hat.is_some()),
            ("kv_hat", self.kv_hat.is_some()),
            ("epsilon0", self.epsilon0.is_some()),
            ("kp", self.kp.is_some()),
            ("kv", self.kv.is_some()),
        ];
        let allowed = self.kind.keys();
        set.iter()
            .filter(|(k, on)| *on && !allowed.contains(k))
            .map(|(k, _)| *k)
            .collect()
    }

    /// Validates the parameters and builds the law for an `N`-joint robot whose motor torque
    /// limits are `torque_limits` (used by tuning rule (30)).
    pub fn build<const N: usize>(
        &self,
        torque_limits: &Vector<N>,
    ) -> Result<BuiltController<N>, ConfigError> {
        if let Some(k) = self.foreign_keys().first() {
            return Err(ConfigError::Invalid {
                key: format!("controller.{k}"),
                message: format!(
                    "does not apply to kind = \"{}\" (its keys: {})",
                    self.kind.key(),
                    self.kind.keys().join(", ")
                ),
            });
        }
        let mut warnings = Vec::new();
        let controller = match self.kind {
            ControllerKind::LyapunovCosh => Controller::LyapunovCosh(LyapunovCosh {
                alpha: alpha_matrix(self.alpha.as_ref())?,
            }),
            ControllerKind::LyapunovLogcosh => Controller::LyapunovLogCosh(LyapunovLogCosh {
                alpha: alpha_matrix(self.alpha.as_ref())?,
                variant: self.variant.unwrap_or_default(),
            }),
            ControllerKind::LyapunovQuadratic => Controller::LyapunovQuadratic(LyapunovQuadratic {
                alpha: alpha_matrix(self.alpha.as_ref())?,
            }),
            ControllerKind::Sliding => {
                let phi = check_value("phi", self.phi.unwrap_or(0.05))?;
                Controller::Sliding(Sliding {
                    lambda: per_joint("lambda", self.lambda.as_ref(), 1.0)?,
                    k: per_joint("k", self.k.as_ref(), 1.0)?,
                    switch: match self.switch.unwrap_or_default() {
                        SwitchKind::Sign => Switch::Sign,
                        SwitchKind::Sat => Switch::Sat { phi },
                        SwitchKind::Tanh => Switch::Tanh { phi },
                    },
                })
            }
            ControllerKind::BoundedFamily => {
                let psi = per_joint("psi", self.psi.as_ref(), 1.0)?;
                let (kp_hat, kv_hat) = match (&self.kp_hat, &self.kv_hat) {
                    (Some(kp), Some(kv)) => {
                        if self.delta.is_some() || self.gamma.is_some() {
                            return Err(ConfigError::Invalid {
                                key: "controller.kp_hat".into(),
                                message: "give either kp_hat and kv_hat, or delta and gamma (rule 30), not both".into(),
                            });
                        }
                        (
                            per_joint("kp_hat", Some(kp), 0.0)?,
                            per_joint("kv_hat", Some(kv), 0.0)?,
                        )
                    }
                    (None, None) => {
                        let omega: Vec<f64> = torque_limits
                            .iter()
                            .map(|t| 0.85 * t.sqrt() / 2.0)
                            .collect();
                        let delta = match &self.delta {
                            Some(d) => per_joint::<N>("delta", Some(d), 0.0)?,
                            None => Vector::<N>::from_column_slice(&omega),
                        };
                        let gamma = per_joint::<N>("gamma", self.gamma.as_ref(), 0.8)?;
                        let rule = TuningRule {
                            delta: delta.iter().copied().collect(),
                            gamma: gamma.iter().copied().collect(),
                            torque_max_nm: torque_limits.iter().copied().collect(),
                        };
                        let (kp, kv, w) = rule.gains();
                        warnings.extend(w);
                        (
                            Vector::<N>::from_column_slice(&kp),
                            Vector::<N>::from_column_slice(&kv),
                        )
                    }
                    _ => {
                        return Err(ConfigError::Invalid {
                            key: "controller.kp_hat".into(),
                            message: "kp_hat and kv_hat must be given together".into(),
                        })
                    }
                };
                let law = BoundedFamily {
                    psi,
                    kp_hat,
                    kv_hat,
                    shape: self.shape.unwrap_or_default(),
                    epsilon0: check_value("epsilon0", self.epsilon0.unwrap_or(0.0))?,
                };
                for i in 0..N {
                    let bound = law.torque_bound(i);
                    if bound > torque_limits[i] {
                        warnings.push(format!(
                            "joint {}: the bounded law can command up to {bound:.2} N m beyond gravity, \
                             above the motor limit {:.2} N m",
                            i + 1,
                            torque_limits[i]
                        ));
                    }
                }
                Controller::BoundedFamily(law)
            }
            ControllerKind::PdGravity => Controller::PdGravity(PdGravity {
                kp: per_joint("kp", self.kp.as_ref(), 10.0)?,
                kv: per_joint("kv", self.kv.as_ref(), 2.0)?,
            }),
            ControllerKind::ComputedTorque => Controller::ComputedTorque(ComputedTorque {
                kp: per_joint("kp", self.kp.as_ref(), 100.0)?,
                kv: per_joint("kv", self.kv.as_ref(), 20.0)?,
            }),
        };
        Ok(BuiltController {
            controller,
            warnings,
        })
    }
}
