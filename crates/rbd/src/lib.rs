//! Rigid-body dynamics of any serial or branched arm, read from URDF ([`read_urdf`]) or built, with up to [`MAX_JOINTS`] revolute or
//! prismatic joints: the kinematic tree ([`Model`]), forward kinematics, RNEA, CRBA, ABA and
//! the Christoffel Coriolis matrix `C(q, q̇)` (so that `Ṁ − 2C` is skew-symmetric, the property
//! the Lyapunov laws of both seeds rest on: seed 000 eq. (7)–(9), seed 003 Property 4).
//!
//! The algorithms are Featherstone's (*Rigid Body Dynamics Algorithms*, 2008) in world
//! coordinates, written once over the number type ([`Real`]): `f64` for the values, [`Dual`]
//! for their exact derivatives. Transcendental functions are libm's, so a model gives the same
//! bits natively and in wasm. No dependency on the rest of Brazo: `brazo-sim` wraps a model as
//! one of its robots.

mod algo;
mod bundled;
mod linalg;
mod model;
mod real;
mod spatial;
mod stl;
mod urdf;

pub use algo::Frames;
pub use bundled::{bundled, default_lock, BUNDLED};
pub use linalg::{cholesky, cholesky_solve};
pub use model::{Body, Joint, JointKind, Model, ModelError, Placement, Tip, MAX_JOINTS};
pub use real::{Dual, Real};
pub use spatial::{Force, Inertia, Motion, M3, V3};
pub use stl::{read_stl, MeshError, TriMesh, MAX_TRIANGLES};
pub use urdf::{
    mesh_files, mimic_joints, read_urdf, read_urdf_bytes, JointLimits, Urdf, UrdfError,
    UrdfOptions, Visual, VisualShape,
};
