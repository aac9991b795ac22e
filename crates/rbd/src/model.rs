//! A kinematic tree: movable joints (revolute or prismatic), each moving one rigid body, each
//! hanging from the base or from an earlier joint's body. Fixed joints are folded into their
//! parent body before a model is built ([`Body::fold`]), so every joint here is a degree of
//! freedom and joint `i` is coordinate `qᵢ`.

use thiserror::Error;

/// The most joints a model may have.
pub const MAX_JOINTS: usize = 12;

/// How a joint moves its body.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// A rotation by `q` (rad) about the axis.
    Revolute,
    /// A translation by `q` (m) along the axis.
    Prismatic,
}

/// A rigid transform: the frame's axes (columns of `rotation`) and origin in the parent frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// Rotation from the frame's coordinates to the parent's.
    pub rotation: [[f64; 3]; 3],
    /// The frame's origin in the parent's coordinates (m).
    pub translation: [f64; 3],
}

impl Placement {
    /// No displacement.
    pub const IDENTITY: Self = Self {
        rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        translation: [0.0; 3],
    };

    /// A translation only.
    pub fn translation(xyz: [f64; 3]) -> Self {
        Self {
            translation: xyz,
            ..Self::IDENTITY
        }
    }

    /// URDF's `<origin xyz rpy>`: `R = Rz(yaw) Ry(pitch) Rx(roll)` (fixed axes).
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let (sr, cr) = libm::sincos(rpy[0]);
        let (sp, cp) = libm::sincos(rpy[1]);
        let (sy, cy) = libm::sincos(rpy[2]);
        Self {
            rotation: [
                [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                [-sp, cp * sr, cp * cr],
            ],
            translation: xyz,
        }
    }

    /// A point of this frame in the parent's coordinates.
    pub fn point(&self, p: [f64; 3]) -> [f64; 3] {
        let r = &self.rotation;
        [0, 1, 2].map(|i| r[i][0] * p[0] + r[i][1] * p[1] + r[i][2] * p[2] + self.translation[i])
    }

    /// A direction of this frame in the parent's coordinates.
    pub fn direction(&self, d: [f64; 3]) -> [f64; 3] {
        let r = &self.rotation;
        [0, 1, 2].map(|i| r[i][0] * d[0] + r[i][1] * d[1] + r[i][2] * d[2])
    }

    /// `self ∘ child`: the child frame's placement in this frame's parent.
    pub fn then(&self, child: &Self) -> Self {
        let r = &self.rotation;
        let c = &child.rotation;
        Self {
            rotation: [0, 1, 2].map(|i| {
                [0, 1, 2].map(|j| r[i][0] * c[0][j] + r[i][1] * c[1][j] + r[i][2] * c[2][j])
            }),
            translation: self.point(child.translation),
        }
    }
}

/// A rigid body's mass properties in its own frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body {
    /// Mass (kg).
    pub mass_kg: f64,
    /// Centre of mass (m).
    pub com_m: [f64; 3],
    /// Rotational inertia about the centre of mass, in the body's axes (kg m²).
    pub inertia_kg_m2: [[f64; 3]; 3],
}

impl Body {
    /// No mass.
    pub const MASSLESS: Self = Self {
        mass_kg: 0.0,
        com_m: [0.0; 3],
        inertia_kg_m2: [[0.0; 3]; 3],
    };

    /// A point mass at `at`.
    pub fn point(mass_kg: f64, at: [f64; 3]) -> Self {
        Self {
            mass_kg,
            com_m: at,
            ..Self::MASSLESS
        }
    }

    /// This body with `other`, placed at `at` in this body's frame, rigidly attached (a fixed
    /// joint folded in; the parallel-axis theorem moves both inertias to the joint centre of mass).
    pub fn fold(&self, other: &Body, at: &Placement) -> Body {
        let m = self.mass_kg + other.mass_kg;
        if m == 0.0 {
            return *self;
        }
        let oc = at.point(other.com_m);
        let com = [0, 1, 2].map(|i| (self.mass_kg * self.com_m[i] + other.mass_kg * oc[i]) / m);
        // The other's inertia in this frame's axes: R I Rᵀ.
        let r = &at.rotation;
        let io = &other.inertia_kg_m2;
        let rotated: [[f64; 3]; 3] = [0, 1, 2].map(|i| {
            [0, 1, 2].map(|j| {
                let mut s = 0.0;
                for k in 0..3 {
                    for l in 0..3 {
                        s += r[i][k] * io[k][l] * r[j][l];
                    }
                }
                s
            })
        });
        let shift = |mass: f64, c: [f64; 3]| -> [[f64; 3]; 3] {
            let d = [c[0] - com[0], c[1] - com[1], c[2] - com[2]];
            let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            [0, 1, 2]
                .map(|i| [0, 1, 2].map(|j| mass * (if i == j { dd } else { 0.0 } - d[i] * d[j])))
        };
        let (s1, s2) = (shift(self.mass_kg, self.com_m), shift(other.mass_kg, oc));
        let inertia = [0, 1, 2].map(|i| {
            [0, 1, 2].map(|j| self.inertia_kg_m2[i][j] + s1[i][j] + rotated[i][j] + s2[i][j])
        });
        Body {
            mass_kg: m,
            com_m: com,
            inertia_kg_m2: inertia,
        }
    }
}

/// A movable joint and the body it moves.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Its name (URDF's), for messages and the views.
    pub name: String,
    /// The joint whose body this one hangs from; `None`: the base.
    pub parent: Option<usize>,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// The joint frame in the parent body's frame (at `q = 0`).
    pub origin: Placement,
    /// The axis in the joint frame, unit length.
    pub axis: [f64; 3],
    /// The body the joint moves, in the joint frame.
    pub body: Body,
}

/// A point of a body whose path the views draw (the tool tip).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tip {
    /// The joint whose body carries it.
    pub joint: usize,
    /// The point in that body's frame (m).
    pub point_m: [f64; 3],
}

/// Why a model cannot be built.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum ModelError {
    /// Too few or too many joints.
    #[error("{count} movable joints: a model has 1 to {MAX_JOINTS}")]
    JointCount {
        /// How many there were.
        count: usize,
    },
    /// A parent after its child, or itself.
    #[error("joint `{joint}`: its parent must be an earlier joint (index {parent} is not)")]
    Parent {
        /// The joint.
        joint: String,
        /// The parent index given.
        parent: usize,
    },
    /// A zero or non-finite axis.
    #[error("joint `{joint}`: the axis {axis:?} has no direction")]
    Axis {
        /// The joint.
        joint: String,
        /// The axis given.
        axis: [f64; 3],
    },
    /// A non-finite number.
    #[error("joint `{joint}`: {what} is not a finite number")]
    NonFinite {
        /// The joint.
        joint: String,
        /// Which quantity.
        what: &'static str,
    },
    /// A negative mass.
    #[error("joint `{joint}`: its body's mass {mass_kg} kg is negative")]
    Mass {
        /// The joint.
        joint: String,
        /// The mass.
        mass_kg: f64,
    },
    /// An impossible inertia tensor.
    #[error("joint `{joint}`: its body's inertia {why}")]
    Inertia {
        /// The joint.
        joint: String,
        /// What is wrong with it.
        why: String,
    },
    /// `M(0)` is singular: a joint moves nothing with mass.
    #[error("the inertia matrix is singular at q = 0 (joint `{joint}` moves no mass or no inertia about its axis)")]
    Singular {
        /// The first joint whose pivot vanishes.
        joint: String,
    },
    /// The tip names no joint.
    #[error("the tip is on joint {joint}, but the model has {count}")]
    Tip {
        /// The index given.
        joint: usize,
        /// The number of joints.
        count: usize,
    },
}

/// A validated kinematic tree with its gravity and tip.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    pub(crate) joints: Vec<Joint>,
    pub(crate) gravity: [f64; 3],
    pub(crate) tip: Tip,
}

fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn check_inertia(j: &Joint) -> Result<(), ModelError> {
    j.body.check().map_err(|why| ModelError::Inertia {
        joint: j.name.clone(),
        why,
    })
}

impl Body {
    /// Whether this is a body's inertia: symmetric, positive semi-definite, its principal
    /// moments obeying the triangle inequality. `Err` says what is wrong.
    ///
    /// # Errors
    /// The first property that fails, in words.
    pub fn check(&self) -> Result<(), String> {
        let i = &self.inertia_kg_m2;
        let scale = i
            .iter()
            .flatten()
            .fold(0.0f64, |a, x| a.max(x.abs()))
            .max(f64::MIN_POSITIVE);
        for r in 0..3 {
            for c in 0..3 {
                if (i[r][c] - i[c][r]).abs() > 1e-12 * scale {
                    return Err(format!("is not symmetric ({r},{c})"));
                }
            }
        }
        let (a, b, c) = (i[0][0], i[1][1], i[2][2]);
        if a < 0.0 || b < 0.0 || c < 0.0 {
            return Err(format!("has a negative principal moment ({a}, {b}, {c})"));
        }
        // Positive semi-definite: the leading minors, to rounding (a point mass has I = 0).
        let tol = 1e-12 * scale;
        let m2 = a * b - i[0][1] * i[0][1];
        let det = a * (b * c - i[1][2] * i[1][2]) - i[0][1] * (i[0][1] * c - i[1][2] * i[0][2])
            + i[0][2] * (i[0][1] * i[1][2] - b * i[0][2]);
        if m2 < -tol * scale || det < -tol * scale * scale {
            return Err("is not positive semi-definite".into());
        }
        // The triangle inequality of the moments, checked on the diagonal (exact on principal
        // axes, necessary on any).
        if a + b < c - tol || b + c < a - tol || a + c < b - tol {
            return Err(format!("breaks the triangle inequality ({a}, {b}, {c})"));
        }
        Ok(())
    }
}

impl Model {
    /// Checks the tree and builds the model. `gravity_m_s2` is the gravity vector in world
    /// coordinates (URDF's convention: `[0, 0, −9.81]`).
    ///
    /// # Errors
    /// The first thing wrong with it, naming the joint.
    pub fn new(
        mut joints: Vec<Joint>,
        gravity_m_s2: [f64; 3],
        tip: Tip,
    ) -> Result<Self, ModelError> {
        if joints.is_empty() || joints.len() > MAX_JOINTS {
            return Err(ModelError::JointCount {
                count: joints.len(),
            });
        }
        for (k, j) in joints.iter_mut().enumerate() {
            let name = || j.name.clone();
            if let Some(p) = j.parent {
                if p >= k {
                    return Err(ModelError::Parent {
                        joint: name(),
                        parent: p,
                    });
                }
            }
            let nf = |what| ModelError::NonFinite {
                joint: j.name.clone(),
                what,
            };
            if !finite(&j.origin.translation) || !finite(j.origin.rotation.as_flattened()) {
                return Err(nf("the origin"));
            }
            let b = &j.body;
            if !b.mass_kg.is_finite()
                || !finite(&b.com_m)
                || !finite(b.inertia_kg_m2.as_flattened())
            {
                return Err(nf("the body's mass, centre of mass or inertia"));
            }
            if b.mass_kg < 0.0 {
                return Err(ModelError::Mass {
                    joint: name(),
                    mass_kg: b.mass_kg,
                });
            }
            let len =
                (j.axis[0] * j.axis[0] + j.axis[1] * j.axis[1] + j.axis[2] * j.axis[2]).sqrt();
            if !(len.is_finite() && len > 1e-12) {
                return Err(ModelError::Axis {
                    joint: name(),
                    axis: j.axis,
                });
            }
            j.axis = j.axis.map(|x| x / len);
            check_inertia(j)?;
        }
        if !finite(&gravity_m_s2) {
            return Err(ModelError::NonFinite {
                joint: "(gravity)".into(),
                what: "gravity",
            });
        }
        if tip.joint >= joints.len() || !finite(&tip.point_m) {
            return Err(ModelError::Tip {
                joint: tip.joint,
                count: joints.len(),
            });
        }
        let model = Self {
            joints,
            gravity: gravity_m_s2,
            tip,
        };
        let n = model.dof();
        let m = model.mass_matrix(&vec![0.0; n]);
        if let Err(k) = crate::linalg::cholesky(&m, n) {
            return Err(ModelError::Singular {
                joint: model.joints[k].name.clone(),
            });
        }
        Ok(model)
    }

    /// The number of joints (degrees of freedom).
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The joints, in coordinate order.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The gravity vector (m/s², world coordinates).
    pub fn gravity(&self) -> [f64; 3] {
        self.gravity
    }

    /// The tool tip.
    pub fn tip(&self) -> Tip {
        self.tip
    }

    /// The same tree under another gravity vector.
    pub fn with_gravity(mut self, gravity_m_s2: [f64; 3]) -> Self {
        self.gravity = gravity_m_s2;
        self
    }
}
