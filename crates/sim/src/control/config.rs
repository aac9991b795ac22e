//! The `[controller]` table of a scenario (and what the app's sliders edit): the law's kind and
//! its written parameters, checked against the one declaration of each law's parameters
//! ([`ControllerKind::params`]) and turned into a typed [`Controller`].

use serde::{Deserialize, Serialize};

use super::{
    BoundedFamily, ComputedTorque, Controller, GainShape, LogCoshVariant, LyapunovCosh,
    LyapunovLogCosh, LyapunovQuadratic, PdGravity, Sliding, Switch, TuningRule,
};
use crate::error::ConfigError;
use crate::linalg::{Matrix, Vector};
use crate::params::{
    DefaultContext, DefaultRule as D, ParamSet, ParamSpec, ParamValue, Range, Reader, Shape,
};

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

const ALPHA: ParamSpec = ParamSpec::new(
    "alpha",
    "N·m",
    Shape::Matrix,
    Range::open(0.0, 1.0e4),
    D::Value(0.3),
    "gain α of the potential term, symmetric positive definite; seed 000 eqs. (10), (20), (22), default 0.3 I (section 5.3)",
)
.log();

const LYAPUNOV_PARAMS: &[ParamSpec] = &[ALPHA];

const LOGCOSH_PARAMS: &[ParamSpec] = &[
    ALPHA,
    ParamSpec::new(
        "variant",
        "",
        Shape::Choice(&["printed", "gradient"]),
        Range::closed(0.0, 0.0),
        D::Word("printed"),
        "law (21) as printed, or with the factor 2 of the gradient of (20)",
    ),
];

const SLIDING_PARAMS: &[ParamSpec] = &[
    ParamSpec::new(
        "lambda",
        "1/s",
        Shape::PerJoint,
        Range::open(0.0, 1.0e3),
        D::Value(1.0),
        "slope λ_i of the sliding surface S = Λe + ė; seed 000 eq. (33)",
    )
    .log(),
    ParamSpec::new(
        "k",
        "rad/s²",
        Shape::PerJoint,
        Range::open(0.0, 1.0e4),
        D::Value(1.0),
        "reaching gain k_i of dS/dt = −K sign(S), t_r = |S(0)|/k; seed 000 eqs. (36), (45)",
    )
    .log(),
    ParamSpec::new(
        "switch",
        "",
        Shape::Choice(&["sign", "sat", "tanh"]),
        Range::closed(0.0, 0.0),
        D::Word("sign"),
        "switching function of law (49): sign chatters; sat/tanh add a boundary layer φ (seed 000, conclusions)",
    ),
    ParamSpec::new(
        "phi",
        "rad/s",
        Shape::Scalar,
        Range::open(0.0, 10.0),
        D::Value(0.05),
        "boundary-layer width φ of sat(S/φ) and tanh(S/φ)",
    )
    .log(),
];

const BOUNDED_PARAMS: &[ParamSpec] = &[
    ParamSpec::new(
        "shape",
        "",
        Shape::Choice(&["tanh", "atan", "algebraic"]),
        Range::closed(0.0, 0.0),
        D::Word("tanh"),
        "shape s of the variable gains; seed 003 eqs. (17) tanh, (18) atan, (19) algebraic",
    ),
    ParamSpec::new(
        "psi",
        "1/rad",
        Shape::PerJoint,
        Range::open(0.0, 100.0),
        D::Value(1.0),
        "slope ψ_i of the bounded function f; seed 003 eq. (9)",
    )
    .log(),
    ParamSpec::new(
        "delta",
        "",
        Shape::PerJoint,
        Range::open(0.0, 100.0),
        D::Rule30Delta,
        "δ_i of tuning rule (30), kp_hat = 2δ√τmax, in (0, √τmax/2); default 0.85 √τmax/2 (seed 003)",
    )
    .log(),
    ParamSpec::new(
        "gamma",
        "",
        Shape::PerJoint,
        Range::open(0.0, 10.0),
        D::Value(0.8),
        "γ_i of tuning rule (30), kv_hat = γ(2δ√τmax + 1), in (0, 1); seed 003",
    ),
    ParamSpec::new(
        "kp_hat",
        "N·m",
        Shape::PerJoint,
        Range::open(0.0, 1.0e4),
        D::Unset,
        "kp_hat_i of the variable gain (13), given directly instead of rule (30); seed 003",
    )
    .log(),
    ParamSpec::new(
        "kv_hat",
        "N·m",
        Shape::PerJoint,
        Range::open(0.0, 1.0e4),
        D::Unset,
        "kv_hat_i of the variable gain (15), given directly instead of rule (30); seed 003",
    )
    .log(),
    ParamSpec::new(
        "epsilon0",
        "",
        Shape::Scalar,
        Range::closed(0.0, 10.0),
        D::Value(0.0),
        "ε0 of the strict Lyapunov function (23)–(24); 0 gives the energy-like function (seed 003)",
    ),
];

const PD_PARAMS: &[ParamSpec] = &[
    ParamSpec::new(
        "kp",
        "N·m/rad",
        Shape::PerJoint,
        Range::closed(0.0, 1.0e6),
        D::Value(10.0),
        "proportional gain of τ = Kp (q_d − q) − Kv dq/dt + g(q) (classical PD + gravity, seed 003's baseline)",
    )
    .log(),
    ParamSpec::new(
        "kv",
        "N·m·s/rad",
        Shape::PerJoint,
        Range::closed(0.0, 1.0e5),
        D::Value(2.0),
        "derivative gain of PD + gravity",
    )
    .log(),
];

const CT_PARAMS: &[ParamSpec] = &[
    ParamSpec::new(
        "kp",
        "1/s²",
        Shape::PerJoint,
        Range::closed(0.0, 1.0e6),
        D::Value(100.0),
        "proportional gain of computed torque τ = M(d²q_d/dt² − Kv ė − Kp e) + C dq/dt + g",
    )
    .log(),
    ParamSpec::new(
        "kv",
        "1/s",
        Shape::PerJoint,
        Range::closed(0.0, 1.0e5),
        D::Value(20.0),
        "derivative gain of computed torque",
    )
    .log(),
];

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

    /// The declaration of this law's parameters (the keys of `[controller]` besides `kind`).
    pub fn params(self) -> &'static [ParamSpec] {
        match self {
            Self::LyapunovCosh | Self::LyapunovQuadratic => LYAPUNOV_PARAMS,
            Self::LyapunovLogcosh => LOGCOSH_PARAMS,
            Self::Sliding => SLIDING_PARAMS,
            Self::BoundedFamily => BOUNDED_PARAMS,
            Self::PdGravity => PD_PARAMS,
            Self::ComputedTorque => CT_PARAMS,
        }
    }

    /// The keys of `[controller]` this kind accepts (besides `kind`).
    pub fn keys(self) -> Vec<&'static str> {
        self.params().iter().map(|p| p.key).collect()
    }
}

/// The `[controller]` table: the law and the parameters written for it. Keys that the law
/// does not declare are rejected by [`ControllerConfig::build`] (and by scenario validation).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControllerConfig {
    /// Which law.
    pub kind: ControllerKind,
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

fn matrix_of<const N: usize>(rows: &[Vec<f64>]) -> Matrix<N> {
    Matrix::<N>::from_fn(|i, j| rows[i][j])
}

fn vector_of<const N: usize>(v: &[f64]) -> Vector<N> {
    Vector::<N>::from_fn(|i, _| v[i])
}

fn check_alpha<const N: usize>(m: &Matrix<N>) -> Result<(), ConfigError> {
    let key = "controller.alpha";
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

    /// Whether the bounded family's gains are given directly (`kp_hat`, `kv_hat`) rather than
    /// by rule (30).
    pub fn explicit_gains(&self) -> bool {
        self.params.contains_key("kp_hat") || self.params.contains_key("kv_hat")
    }

    /// Validates the parameters and builds the law for an `N`-joint robot whose motor torque
    /// limits are `torque_limits` (used by tuning rule (30)).
    pub fn build<const N: usize>(
        &self,
        torque_limits: &Vector<N>,
    ) -> Result<BuiltController<N>, ConfigError> {
        let context = DefaultContext {
            torque_limits_nm: torque_limits.iter().copied().collect(),
            two_link: None,
        };
        let r = self.reader(&context);
        r.check_keys(&format!("kind = \"{}\"", self.kind.key()))?;
        let mut warnings = Vec::new();
        let alpha = || -> Result<Matrix<N>, ConfigError> {
            let m = matrix_of::<N>(&r.matrix("alpha", N)?);
            check_alpha(&m)?;
            Ok(m)
        };
        let joints = |key: &str| r.per_joint(key, N).map(|v| vector_of::<N>(&v));
        let controller = match self.kind {
            ControllerKind::LyapunovCosh => {
                Controller::LyapunovCosh(LyapunovCosh { alpha: alpha()? })
            }
            ControllerKind::LyapunovLogcosh => Controller::LyapunovLogCosh(LyapunovLogCosh {
                alpha: alpha()?,
                variant: match r.word("variant")? {
                    "gradient" => LogCoshVariant::Gradient,
                    _ => LogCoshVariant::Printed,
                },
            }),
            ControllerKind::LyapunovQuadratic => {
                Controller::LyapunovQuadratic(LyapunovQuadratic { alpha: alpha()? })
            }
            ControllerKind::Sliding => {
                let phi = r.scalar("phi")?;
                Controller::Sliding(Sliding {
                    lambda: joints("lambda")?,
                    k: joints("k")?,
                    switch: match r.word("switch")? {
                        "sat" => Switch::Sat { phi },
                        "tanh" => Switch::Tanh { phi },
                        _ => Switch::Sign,
                    },
                })
            }
            ControllerKind::BoundedFamily => {
                let (kp_hat, kv_hat) = self.bounded_gains::<N>(&r, torque_limits, &mut warnings)?;
                let law = BoundedFamily {
                    psi: joints("psi")?,
                    kp_hat,
                    kv_hat,
                    shape: match r.word("shape")? {
                        "atan" => GainShape::Atan,
                        "algebraic" => GainShape::Algebraic,
                        _ => GainShape::Tanh,
                    },
                    epsilon0: r.scalar("epsilon0")?,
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
                kp: joints("kp")?,
                kv: joints("kv")?,
            }),
            ControllerKind::ComputedTorque => Controller::ComputedTorque(ComputedTorque {
                kp: joints("kp")?,
                kv: joints("kv")?,
            }),
        };
        Ok(BuiltController {
            controller,
            warnings,
        })
    }

    /// `(k̂_p, k̂_v)` that tuning rule (30) gives for this configuration's `δ`, `γ` and the motor
    /// limits `torque_limits_nm` (one per joint).
    pub fn rule30_gains(
        &self,
        torque_limits_nm: &[f64],
    ) -> Result<(Vec<f64>, Vec<f64>), ConfigError> {
        let n = torque_limits_nm.len();
        let context = DefaultContext {
            torque_limits_nm: torque_limits_nm.to_vec(),
            two_link: None,
        };
        let r = Reader {
            section: "controller",
            specs: ControllerKind::BoundedFamily.params(),
            set: &self.params,
            context: &context,
        };
        let rule = TuningRule {
            delta: r.per_joint("delta", n)?,
            gamma: r.per_joint("gamma", n)?,
            torque_max_nm: torque_limits_nm.to_vec(),
        };
        let (kp, kv, _) = rule.gains();
        Ok((kp, kv))
    }

    /// `(k̂_p, k̂_v)` of the bounded family: given directly, or by rule (30).
    fn bounded_gains<const N: usize>(
        &self,
        r: &Reader<'_>,
        torque_limits: &Vector<N>,
        warnings: &mut Vec<String>,
    ) -> Result<(Vector<N>, Vector<N>), ConfigError> {
        let explicit = (r.is_set("kp_hat"), r.is_set("kv_hat"));
        match explicit {
            (true, true) => {
                if r.is_set("delta") || r.is_set("gamma") {
                    return Err(ConfigError::Invalid {
                        key: "controller.kp_hat".into(),
                        message:
                            "give either kp_hat and kv_hat, or delta and gamma (rule 30), not both"
                                .into(),
                    });
                }
                Ok((
                    vector_of::<N>(&r.per_joint("kp_hat", N)?),
                    vector_of::<N>(&r.per_joint("kv_hat", N)?),
                ))
            }
            (false, false) => {
                let rule = TuningRule {
                    delta: r.per_joint("delta", N)?,
                    gamma: r.per_joint("gamma", N)?,
                    torque_max_nm: torque_limits.iter().copied().collect(),
                };
                let (kp, kv, w) = rule.gains();
                warnings.extend(w);
                Ok((vector_of::<N>(&kp), vector_of::<N>(&kv)))
            }
            _ => Err(ConfigError::Invalid {
                key: "controller.kp_hat".into(),
                message: "kp_hat and kv_hat must be given together".into(),
            }),
        }
    }
}

/// The declared range of a key of any law (the first law that declares it).
pub fn key_spec(kind: ControllerKind, key: &str) -> Option<&'static ParamSpec> {
    crate::params::find(kind.params(), key)
}
