//! Robot models: rigid-body dynamics `M(q) q̈ + C(q, q̇) q̇ + g(q) + B q̇ = τ`
//! (seed 000 eq. (3), seed 003 eq. (1)) and forward kinematics.
//!
//! Every model gives the inertia matrix, the Coriolis/centrifugal **matrix** built from
//! the Christoffel symbols of `M` (so that `Ṁ − 2C` is skew-symmetric, seed 000 eq. (7)–(9),
//! seed 003 Property 4), gravity as the gradient of the potential energy, viscous friction,
//! torque limits and the positions of every joint and the tool tip.

mod buap3;
mod cicese2;
mod planar2;
mod tree;

pub use brazo_rbd::VisualShape;
pub use buap3::Buap3;
pub use cicese2::Cicese2;
pub use planar2::{printed_coriolis_matrix, printed_coriolis_vector, Planar2};
pub(crate) use tree::tree_solve;
pub use tree::TreeArm;

use crate::linalg::{Matrix, Vector};

/// Everything the plant and the model-based controllers need at one state, computed once
/// per integrator stage (the trigonometric terms are shared).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dynamics<const N: usize> {
    /// Inertia matrix `M(q)`, symmetric positive definite.
    pub inertia: Matrix<N>,
    /// Coriolis/centrifugal matrix `C(q, q̇)` (Christoffel symbols of the first kind).
    pub coriolis: Matrix<N>,
    /// Gravity torques `g(q) = ∂U/∂q`.
    pub gravity: Vector<N>,
    /// The velocity product `C(q, q̇) q̇` (what the plant subtracts): `coriolis · q̇`
    /// ([`Dynamics::new`]), or, in a lean stage that leaves `coriolis` out
    /// ([`Robot::prepared_lean`]), the model's own route to it (RNEA for a tree).
    pub velocity_product: Vector<N>,
}

impl<const N: usize> Dynamics<N> {
    /// The terms at `(q, q̇)`, the velocity product `C q̇` from the matrix.
    #[inline(always)]
    pub fn new(
        inertia: Matrix<N>,
        coriolis: Matrix<N>,
        gravity: Vector<N>,
        dq: &Vector<N>,
    ) -> Self {
        Self {
            inertia,
            coriolis,
            gravity,
            velocity_product: coriolis * dq,
        }
    }
}

/// A visual placed in the world at one pose ([`Robot::visuals`]), for the views.
#[derive(Clone, Debug, PartialEq)]
pub struct PlacedVisual {
    /// Its geometry, in its own frame (URDF's conventions: a box and a cylinder centred, the
    /// cylinder along z).
    pub shape: brazo_rbd::VisualShape,
    /// Its frame's orientation in the world (its coordinates → world), row-major.
    pub rotation: [[f64; 3]; 3],
    /// Its frame's origin in the world (m).
    pub origin_m: [f64; 3],
    /// Its colour (linear RGBA, 0–1), where the file gives one.
    pub rgba: Option<[f64; 4]>,
}

/// A joint's frame placed in the world at one pose ([`Robot::joint_frames`]), for the views.
#[derive(Clone, Debug, PartialEq)]
pub struct JointFrame {
    /// The frame's origin in the world (m): the joint's position.
    pub origin_m: [f64; 3],
    /// The frame's orientation in the world (its coordinates → world), row-major: its x, y
    /// and z axes are the columns.
    pub rotation: [[f64; 3]; 3],
    /// The joint's axis in the world, unit length: the axis it turns about, or slides along.
    pub axis: [f64; 3],
    /// Whether it slides (prismatic) rather than turns.
    pub prismatic: bool,
}

/// Geometry of a planar two-link arm, used by the closed-form inverse kinematics of the
/// `tip_circle` reference. The tip is
/// `x = l1 sin q1 + l2 sin(q1 + q2)`, `y = y_sign · (l1 cos q1 + l2 cos(q1 + q2))`:
/// `y_sign = +1` for angles measured from the upward vertical (seed 000),
/// `−1` for angles from the downward vertical (CICESE arm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoLinkGeometry {
    /// First link length (m).
    pub l1_m: f64,
    /// Second link length, joint 2 to tool tip (m).
    pub l2_m: f64,
    /// +1: angles from the upward vertical; −1: from the downward vertical.
    pub y_sign: f64,
}

/// A robot arm whose simulation is compiled for `N` joint coordinates.
///
/// **The joint count is the arm's, known at run time:** an arm of `n = joints() ≤ N` joints
/// (a tree read from a file, [`TreeArm`]) runs in the first `n` coordinates of a simulation
/// compiled once for the capacity `N` ([`MAX_JOINTS`] for trees). The `N − n` coordinates
/// beyond them are at rest by construction: unit inertia, coupled to nothing, no gravity, no
/// friction, and no torque ([`Robot::hold_rest`]), so they start at 0 and stay there exactly;
/// everything the simulation shows (rows, metrics, limits) is cut to the first `n`. The seed
/// arms' closed forms fill their `N` (`joints() = N`), and `hold_rest` is empty for them.
pub trait Robot<const N: usize>: Clone + Send + Sync + 'static {
    /// Whether the loop takes a copy of its stages per law, the law inlined (dispatched once
    /// a step). True for the seed arms' closed forms, whose stages are a few hundred
    /// instructions; an arm whose dynamics dominate a stage (a tree: a microsecond of
    /// kinematics, CRBA, RNEA and `C` for 7 joints) sets it false and runs every law through one copy of
    /// the loop, the law chosen in each stage — a ninth of the code (a copy of a 12-joint
    /// loop per law was 276 kB of gzipped wasm), no measurable cost.
    const INLINE_LAW: bool = true;

    /// Model name as used in scenario files (`planar2`, `cicese2`, `buap3`).
    fn name(&self) -> &'static str;

    /// The arm's number of joints `n ≤ N` (see the trait's documentation).
    #[inline(always)]
    fn joints(&self) -> usize {
        N
    }

    /// Zeroes the torque of the coordinates beyond [`Robot::joints`] (the simulation applies
    /// it to every command, before the plant), so that a law's output there — whatever the
    /// law — never moves them. Empty for arms that fill their `N`.
    #[inline(always)]
    fn hold_rest(&self, _tau: &mut Vector<N>) {}

    /// Inertia matrix `M(q)`.
    fn inertia(&self, q: &Vector<N>) -> Matrix<N>;

    /// Partial derivatives `∂M/∂q_i`, one matrix per joint.
    fn inertia_partials(&self, q: &Vector<N>) -> [Matrix<N>; N];

    /// Coriolis matrix from the Christoffel symbols:
    /// `C_kj = Σ_i ½ (∂M_kj/∂q_i + ∂M_ki/∂q_j − ∂M_ij/∂q_k) q̇_i`.
    /// Models may override this with an equal closed form.
    fn coriolis(&self, q: &Vector<N>, dq: &Vector<N>) -> Matrix<N> {
        christoffel_coriolis(&self.inertia_partials(q), dq)
    }

    /// Whether [`Robot::coriolis`] is built from the Christoffel symbols of `M` (so that
    /// `Ṁ = C + Cᵀ`); only a deliberately wrong matrix (the printed seed-000 one) is not.
    fn coriolis_is_christoffel(&self) -> bool {
        true
    }

    /// Gravity vector `g(q) = ∂U/∂q`.
    fn gravity(&self, q: &Vector<N>) -> Vector<N>;

    /// Potential energy `U(q)` (J), with the same zero as the model's documentation.
    fn potential_energy(&self, q: &Vector<N>) -> f64;

    /// Diagonal of the viscous friction matrix `B` (N m s/rad).
    fn friction(&self) -> Vector<N>;

    /// Motor torque limits (N m), positive.
    fn torque_limits(&self) -> Vector<N>;

    /// Each joint's position limits `[lower, upper]` (rad, or m for a prismatic joint), where
    /// the arm has them (a URDF's `<limit lower upper>`; the views draw them): one entry a
    /// joint, or none at all (the seed arms).
    fn position_limits(&self) -> Vec<Option<[f64; 2]>> {
        Vec::new()
    }

    /// World positions (m) of every joint (joint 1 at the base first) and of the tool tip:
    /// `N + 1` points. Planar arms lie in the z = 0 plane with y up; spatial arms use z up.
    fn forward_kinematics(&self, q: &Vector<N>) -> Vec<[f64; 3]>;

    /// The same arm with its links' masses and lengths scaled and a point mass at the tool tip
    /// (the `[plant]` section: the simulated arm against the controller's model). Inertias
    /// scale with mass and with length squared (uniformly scaled links); the payload joins the
    /// last link by the parallel-axis theorem. `Err` says why a change cannot apply.
    fn perturbed(&self, change: &crate::perturb::PlantChange) -> Result<Self, String>;

    /// The arm's visuals (a URDF's `<visual>`s) placed in the world at `q`; none for the seed
    /// arms' closed forms, which the views draw from [`Robot::forward_kinematics`] alone.
    fn visuals(&self, q: &Vector<N>) -> Vec<PlacedVisual> {
        let _ = q;
        Vec::new()
    }

    /// Every joint's frame and axis placed in the world at `q`, joint 1 first; none for the
    /// seed arms' closed forms.
    fn joint_frames(&self, q: &Vector<N>) -> Vec<JointFrame> {
        let _ = q;
        Vec::new()
    }

    /// Planar two-link geometry, when the arm is one.
    fn two_link_geometry(&self) -> Option<TwoLinkGeometry> {
        None
    }

    /// [`Robot::dynamics`] with the model's constant products computed once: the loop asks
    /// for it once a step and evaluates it in every integrator stage. It must give exactly
    /// what `dynamics` gives (models that override it hoist only whole left-hand prefixes of
    /// `dynamics`' products, which leaves every rounding where it was).
    #[inline(always)]
    fn prepared(&self) -> impl Fn(&Vector<N>, &Vector<N>) -> Dynamics<N> + '_ {
        move |q, dq| self.dynamics(q, dq)
    }

    /// [`Robot::prepared`] for the integrator stages of a law that does not read `C`
    /// ([`crate::control::ControlLaw::reads_coriolis`]): a model may leave
    /// [`Dynamics::coriolis`] zero there, its [`Dynamics::velocity_product`] still `C q̇` (a
    /// tree's RNEA, a third of the stage's work for 7 joints). The seed arms' closed forms
    /// compute all of it (their `C` is a few products).
    #[inline(always)]
    fn prepared_lean(&self) -> impl Fn(&Vector<N>, &Vector<N>) -> Dynamics<N> + '_ {
        self.prepared()
    }

    /// `M⁻¹ b` for this arm's inertia `m`; `None` when it is singular or not finite. The
    /// whole matrix for the seed arms ([`crate::linalg::solve_spd`]); a tree solves its
    /// `n × n` block (beyond it `M` is the identity).
    #[inline(always)]
    fn solve_inertia(&self, m: &Matrix<N>, b: &Vector<N>) -> Option<Vector<N>> {
        crate::linalg::solve_spd(m, b)
    }

    /// `M`, `C` and `g` at one state. Models override this to share trigonometry.
    fn dynamics(&self, q: &Vector<N>, dq: &Vector<N>) -> Dynamics<N> {
        Dynamics::new(self.inertia(q), self.coriolis(q, dq), self.gravity(q), dq)
    }

    /// Kinetic energy `½ q̇ᵀ M q̇`.
    fn kinetic_energy(&self, q: &Vector<N>, dq: &Vector<N>) -> f64 {
        0.5 * dq.dot(&(self.inertia(q) * dq))
    }
}

/// `C(q, q̇)` from the partial derivatives of `M` (Christoffel symbols of the first kind).
pub fn christoffel_coriolis<const N: usize>(
    partials: &[Matrix<N>; N],
    dq: &Vector<N>,
) -> Matrix<N> {
    let mut c = Matrix::<N>::zeros();
    for k in 0..N {
        for j in 0..N {
            let mut s = 0.0;
            for (i, dm_i) in partials.iter().enumerate() {
                s += 0.5 * (dm_i[(k, j)] + partials[j][(k, i)] - partials[k][(i, j)]) * dq[i];
            }
            c[(k, j)] = s;
        }
    }
    c
}

/// Coriolis matrix of every planar two-link arm, `h [[−q̇2, −(q̇1+q̇2)], [q̇1, 0]]`, where `h` is
/// the coefficient of `−∂M12/∂q2 = h` (`M2 L1 L2 sin q2` for seed 000, `m2 l1 lc2 sin q2` for CICESE).
#[inline]
pub fn two_link_coriolis(h: f64, dq: &Vector<2>) -> Matrix<2> {
    Matrix::<2>::new(-h * dq[1], -h * (dq[0] + dq[1]), h * dq[0], 0.0)
}

/// `[∂M/∂q1, ∂M/∂q2]` of a planar two-link arm with `∂M12/∂q2 = k` (`∂M11/∂q2 = 2k`).
#[inline]
pub fn two_link_inertia_partials(k: f64) -> [Matrix<2>; 2] {
    [Matrix::<2>::zeros(), Matrix::<2>::new(2.0 * k, k, k, 0.0)]
}

/// Time derivative of the inertia matrix along `q̇`: `Ṁ = Σ_i ∂M/∂q_i q̇_i`.
pub fn inertia_rate<const N: usize>(partials: &[Matrix<N>; N], dq: &Vector<N>) -> Matrix<N> {
    partials
        .iter()
        .zip(dq.iter())
        .fold(Matrix::<N>::zeros(), |acc, (p, v)| acc + p * *v)
}

/// The most joints an arm may have (a tree read from a file): the capacity the simulation of
/// tree arms is compiled for.
pub const MAX_JOINTS: usize = brazo_rbd::MAX_JOINTS;

/// Default standard gravity (m/s²) used by every model.
pub const STANDARD_GRAVITY_M_S2: f64 = 9.81;
