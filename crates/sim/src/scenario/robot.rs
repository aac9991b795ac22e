//! `[robot]`: the model (a seed arm's closed form, or an arm read from URDF) and its
//! declared parameters.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::params::{DefaultRule as D, ParamSet, ParamSpec, Range, Shape};
use crate::urdf_arm::{UrdfSource, URDF_FILE, URDF_GRAVITY, URDF_LOCK, URDF_TIP};

/// Robot model names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RobotModel {
    /// Seed 000's feeding arm.
    Planar2,
    /// CICESE 2-DOF direct-drive arm.
    Cicese2,
    /// Seed 003's 3-DOF arm (surrogate).
    Buap3,
    /// An arm read from URDF, a file or a bundled arm ([`crate::urdf_arm`]).
    Urdf,
}

impl RobotModel {
    /// The models written in closed form (the seeds' arms); [`Self::Urdf`] reads its arm from
    /// a file.
    pub const ALL: [Self; 3] = [Self::Planar2, Self::Cicese2, Self::Buap3];

    /// Number of joints of a closed-form model; `None` for [`Self::Urdf`], whose joints are
    /// the file's ([`crate::Scenario::dof`]).
    pub fn dof(self) -> Option<usize> {
        match self {
            Self::Planar2 | Self::Cicese2 => Some(2),
            Self::Buap3 => Some(3),
            Self::Urdf => None,
        }
    }

    /// Whether the first joint turns the arm about the vertical axis, so that the arm moves in
    /// 3-D (drawn in perspective) rather than in one plane.
    pub fn base_rotates(self) -> bool {
        match self {
            Self::Planar2 | Self::Cicese2 => false,
            Self::Buap3 | Self::Urdf => true,
        }
    }

    /// Scenario spelling.
    pub fn key(self) -> &'static str {
        match self {
            Self::Planar2 => "planar2",
            Self::Cicese2 => "cicese2",
            Self::Buap3 => "buap3",
            Self::Urdf => "urdf",
        }
    }
}

/// `[robot]`: the model and optional parameter overrides (declared per model by
/// [`RobotModel::params`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotConfig {
    /// Which model.
    pub model: RobotModel,
    /// Overrides of the model's parameters.
    #[serde(flatten)]
    pub params: ParamSet,
    /// The URDF text `urdf = "…"` names, read with the scenario (`model = "urdf"`).
    #[serde(skip)]
    pub source: Option<Arc<UrdfSource>>,
}

impl RobotConfig {
    /// The model with no override.
    pub fn new(model: RobotModel) -> Self {
        Self {
            model,
            params: ParamSet::new(),
            source: None,
        }
    }
}

const LINK1: ParamSpec = ParamSpec::new(
    "l1_m",
    "m",
    Shape::Scalar,
    Range::open(0.0, 10.0),
    D::Model,
    "length of link 1 (shoulder to elbow); seed 000 eq. (1)",
);
const LINK2: ParamSpec = ParamSpec::new(
    "l2_m",
    "m",
    Shape::Scalar,
    Range::open(0.0, 10.0),
    D::Model,
    "length of link 2 (elbow to spoon tip); seed 000 eq. (1)",
);
const GRAVITY: ParamSpec = ParamSpec::new(
    "gravity_m_s2",
    "m/s²",
    Shape::Scalar,
    Range::closed(0.0, 100.0),
    D::Model,
    "gravitational acceleration g (0 = horizontal plane)",
);
const FRICTION: ParamSpec = ParamSpec::new(
    "friction_nm_s_rad",
    "N·m·s/rad",
    Shape::PerJoint,
    Range::closed(0.0, 1.0e4),
    D::Model,
    "viscous friction B of each joint; seed 000 eq. (3), seed 003 eq. (1)",
);
const MOTOR_LIMIT: ParamSpec = ParamSpec::new(
    "torque_limit_nm",
    "N·m",
    Shape::PerJoint,
    Range::open(0.0, 1.0e6),
    D::Model,
    "motor torque limits τ^max, used by torque_limit_nm = \"robot\" and rule (30) (seed 003 Table I)",
);

/// `[robot] coriolis` of `planar2`: the derived matrix or seed 000's printed one.
pub const CORIOLIS_CHOICE: ParamSpec = ParamSpec::new(
    "coriolis",
    "",
    Shape::Choice(&["derived", "printed"]),
    Range::closed(0.0, 0.0),
    D::Word("derived"),
    "Coriolis matrix C: derived from M (Christoffel symbols) or as printed in seed 000 \
     section 2 (wrong: Mdot - 2C is not skew and the free arm's energy drifts)",
);

/// `[robot] dynamics`: the model's closed form or the general tree algorithms.
pub const DYNAMICS_CHOICE: ParamSpec = ParamSpec::new(
    "dynamics",
    "",
    Shape::Choice(&["closed_form", "tree"]),
    Range::closed(0.0, 0.0),
    D::Word("closed_form"),
    "how M, C and g are computed: the model's closed form (fast), or the general tree \
     algorithms (CRBA, RNEA, C by differentiation) on the same arm written as a kinematic \
     tree, the path an arm read from a file takes (equal to rounding, slower)",
);

const PLANAR2_PARAMS: &[ParamSpec] = &[
    LINK1,
    LINK2,
    ParamSpec::new(
        "m1_kg",
        "kg",
        Shape::Scalar,
        Range::open(0.0, 1.0e4),
        D::Model,
        "point mass M1 at the elbow; seed 000 eq. (1)",
    ),
    ParamSpec::new(
        "m2_kg",
        "kg",
        Shape::Scalar,
        Range::open(0.0, 1.0e4),
        D::Model,
        "point mass M2 at the spoon tip; seed 000 eq. (1)",
    ),
    GRAVITY,
    FRICTION,
    MOTOR_LIMIT,
    CORIOLIS_CHOICE,
    DYNAMICS_CHOICE,
];
const CICESE2_PARAMS: &[ParamSpec] = &[
    LINK1,
    LINK2,
    GRAVITY,
    FRICTION,
    MOTOR_LIMIT,
    DYNAMICS_CHOICE,
];
const BUAP3_PARAMS: &[ParamSpec] = &[GRAVITY, FRICTION, MOTOR_LIMIT, DYNAMICS_CHOICE];
const URDF_PARAMS: &[ParamSpec] = &[
    URDF_FILE,
    URDF_GRAVITY,
    URDF_LOCK,
    URDF_TIP,
    FRICTION,
    MOTOR_LIMIT,
];

impl RobotModel {
    /// The parameters a scenario may override for this model.
    pub fn params(self) -> &'static [ParamSpec] {
        match self {
            Self::Planar2 => PLANAR2_PARAMS,
            Self::Cicese2 => CICESE2_PARAMS,
            Self::Buap3 => BUAP3_PARAMS,
            Self::Urdf => URDF_PARAMS,
        }
    }
}
