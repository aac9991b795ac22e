//! Any arm written as a kinematic tree ([`brazo_rbd::Model`]): `M` by CRBA, `g` and `C q̇` by
//! RNEA and the Christoffel `C(q, q̇)` in O(n²) (see `brazo-rbd`); the integrator stages of a
//! law that does not read `C` leave the matrix out ([`Robot::prepared_lean`]). The
//! number of joints `n` is the tree's, known when the tree is built (from a file); a
//! `TreeArm<N>` holds any tree of `n ≤ N` joints, the coordinates beyond `n` at rest (see
//! [`Robot`]): the session runs every tree in one simulation compiled for
//! [`super::MAX_JOINTS`] (1 to 12 joints, natively and in the browser).
//!
//! The seed arms are trees too ([`TreeArm::planar2`], [`TreeArm::cicese2`],
//! [`TreeArm::buap3`]): `[robot] dynamics = "tree"` runs them on these general algorithms
//! instead of their closed forms, which stay the fast path. Both agree to rounding
//! (`tests/tree_arms.rs`: `M`, `C`, `g`, `U` and the tip to 1e-12 on random states, and every
//! closed-loop run to 1e-9).

use std::sync::Arc;

use brazo_rbd::{Body, Joint, JointKind, Model, Placement, Tip, Visual, M3, V3};

use super::{Buap3, Cicese2, Dynamics, PlacedVisual, Planar2, Robot, TwoLinkGeometry, MAX_JOINTS};
use crate::linalg::{Matrix, Vector};
use crate::perturb::PlantChange;
use crate::real::{Cond, Real};

/// A tree arm of `n ≤ N` joints, its motors' friction and limits.
#[derive(Clone, Debug, PartialEq)]
pub struct TreeArm<const N: usize> {
    model: Arc<Model>,
    /// The tree's joints `n`.
    n: usize,
    name: &'static str,
    /// Per coordinate; 0 beyond `n`.
    friction: [f64; N],
    /// Per coordinate; beyond `n` the last joint's (a valid limit for the laws that read it,
    /// tuning rule (30); the torque there is zero whatever it is).
    torque_limit: [f64; N],
    geometry: Option<TwoLinkGeometry>,
    /// Each joint's position limits, where it has them (empty: none known).
    position_limits: Vec<Option<[f64; 2]>>,
    /// The file's visuals, on their bodies (empty: none known).
    visuals: Arc<[Visual]>,
}

/// The `n × n` row-major `flat` in the top-left corner of an `N × N` matrix, `rest` on the
/// diagonal beyond it (1 for `M`: the coordinates at rest have unit inertia; 0 for `C`, `∂M`).
fn matrix<const N: usize>(flat: &[f64], n: usize, rest: f64) -> Matrix<N> {
    Matrix::<N>::from_fn(|r, c| {
        if r < n && c < n {
            flat[r * n + c]
        } else if r == c {
            rest
        } else {
            0.0
        }
    })
}

/// `v` (`n` values), zeros beyond.
fn vector<const N: usize>(v: &[f64]) -> Vector<N> {
    Vector::<N>::from_fn(|i, _| v.get(i).copied().unwrap_or(0.0))
}

fn diag(x: f64, y: f64, z: f64) -> [[f64; 3]; 3] {
    [[x, 0.0, 0.0], [0.0, y, 0.0], [0.0, 0.0, z]]
}

fn revolute(name: &str, parent: Option<usize>, at: [f64; 3], axis: [f64; 3], body: Body) -> Joint {
    Joint {
        name: name.into(),
        parent,
        kind: JointKind::Revolute,
        origin: Placement::translation(at),
        axis,
        body,
    }
}

fn built(joints: Vec<Joint>, gravity: [f64; 3], tip: Tip) -> Model {
    // The seed arms' parameters are checked where they are read; a tree of them is valid.
    match Model::new(joints, gravity, tip) {
        Ok(m) => m,
        Err(e) => unreachable!("a seed arm as a tree: {e}"),
    }
}

impl<const N: usize> TreeArm<N> {
    /// A tree with its motors' friction and torque limits, one per joint. `None` when the
    /// tree has more than `N` joints or a slice is not one per joint.
    pub fn new(
        model: impl Into<Arc<Model>>,
        name: &'static str,
        friction: &[f64],
        torque_limit: &[f64],
    ) -> Option<Self> {
        let model = model.into();
        let n = model.dof();
        if n > N || friction.len() != n || torque_limit.len() != n {
            return None;
        }
        let last_limit = *torque_limit.last()?;
        Some(Self {
            model,
            n,
            name,
            friction: std::array::from_fn(|i| friction.get(i).copied().unwrap_or(0.0)),
            torque_limit: std::array::from_fn(|i| {
                torque_limit.get(i).copied().unwrap_or(last_limit)
            }),
            geometry: None,
            position_limits: Vec::new(),
            visuals: Arc::from(Vec::new()),
        })
    }

    /// A seed arm's tree, `N` joints by construction.
    fn seed(model: Model, name: &'static str, friction: [f64; N], torque_limit: [f64; N]) -> Self {
        match Self::new(model, name, &friction, &torque_limit) {
            Some(arm) => arm,
            None => unreachable!("{name} as a tree has {N} joints"),
        }
    }

    /// The same tree and motors in a simulation of capacity `M ≥ n` (the session runs every
    /// tree at [`super::MAX_JOINTS`]).
    pub fn with_capacity<const M: usize>(&self) -> Option<TreeArm<M>> {
        let n = self.n;
        let mut arm = TreeArm::<M>::new(
            Arc::clone(&self.model),
            self.name,
            &self.friction[..n],
            &self.torque_limit[..n],
        )?;
        arm.geometry = self.geometry;
        arm.position_limits.clone_from(&self.position_limits);
        arm.visuals = Arc::clone(&self.visuals);
        Some(arm)
    }

    /// The joint positions and speeds of the tree (the first `n` coordinates).
    #[inline(always)]
    fn joint_slice<'a>(&self, v: &'a Vector<N>) -> &'a [f64] {
        &v.as_slice()[..self.n]
    }

    /// The tree.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// This arm with each joint's position limits (one entry a joint; `None` where a joint
    /// has none). Shown in the views, not enforced: the URDF's limits are the arm's stops only
    /// where the scenario's laws keep it inside them.
    pub fn with_position_limits(mut self, limits: Vec<Option<[f64; 2]>>) -> Self {
        if limits.len() == self.n {
            self.position_limits = limits;
        }
        self
    }

    /// This arm with the visuals it is drawn with (a URDF's, each on the body it moves with).
    pub fn with_visuals(mut self, visuals: Vec<Visual>) -> Self {
        self.visuals = visuals.into();
        self
    }

    /// This arm, planar with two links of this geometry (the `tip_circle` reference reads it).
    pub fn with_two_link_geometry(mut self, g: TwoLinkGeometry) -> Self {
        self.geometry = Some(g);
        self
    }
}

impl TreeArm<2> {
    /// Seed 000's arm as a tree: joints about `−z` (angles from the upward vertical, the
    /// plane z = 0, y up), point masses at the elbow and the spoon tip.
    pub fn planar2(arm: &Planar2) -> Self {
        let down = [0.0, 0.0, -1.0];
        let model = built(
            vec![
                revolute(
                    "shoulder",
                    None,
                    [0.0; 3],
                    down,
                    Body::point(arm.m1_kg, [0.0, arm.l1_m, 0.0]),
                ),
                revolute(
                    "elbow",
                    Some(0),
                    [0.0, arm.l1_m, 0.0],
                    down,
                    Body::point(arm.m2_kg, [0.0, arm.l2_m, 0.0]),
                ),
            ],
            [0.0, -arm.gravity_m_s2, 0.0],
            Tip {
                joint: 1,
                point_m: [0.0, arm.l2_m, 0.0],
            },
        );
        Self::seed(model, "planar2", arm.friction_nm_s_rad, arm.torque_limit_nm)
            .with_two_link_geometry(TwoLinkGeometry {
                l1_m: arm.l1_m,
                l2_m: arm.l2_m,
                y_sign: 1.0,
            })
    }

    /// The CICESE arm as a tree: joints about `+z` (angles from the downward vertical), links
    /// along `−y` with their inertia about the joint axes.
    pub fn cicese2(arm: &Cicese2) -> Self {
        let z = [0.0, 0.0, 1.0];
        let link = |m: f64, lc: f64, i: f64| Body {
            mass_kg: m,
            com_m: [0.0, -lc, 0.0],
            inertia_kg_m2: diag(i, 0.0, i),
        };
        let model = built(
            vec![
                revolute(
                    "shoulder",
                    None,
                    [0.0; 3],
                    z,
                    link(arm.m_kg[0], arm.lc1_m, arm.inertia_kg_m2[0]),
                ),
                revolute(
                    "elbow",
                    Some(0),
                    [0.0, -arm.l1_m, 0.0],
                    z,
                    link(arm.m_kg[1], arm.lc2_m, arm.inertia_kg_m2[1]),
                ),
            ],
            [0.0, -arm.gravity_m_s2, 0.0],
            Tip {
                joint: 1,
                point_m: [0.0, -arm.l2_m, 0.0],
            },
        );
        Self::seed(model, "cicese2", arm.friction_nm_s_rad, arm.torque_limit_nm)
            .with_two_link_geometry(TwoLinkGeometry {
                l1_m: arm.l1_m,
                l2_m: arm.l2_m,
                y_sign: -1.0,
            })
    }
}

impl TreeArm<3> {
    /// Seed 003's arm (the surrogate) as a tree: the base about `+z`, shoulder and elbow about
    /// `−y` (angles from the downward vertical), links along `−z`, z up.
    pub fn buap3(arm: &Buap3) -> Self {
        let across = [0.0, -1.0, 0.0];
        let link = |m: f64, lc: f64, i: f64| Body {
            mass_kg: m,
            com_m: [0.0, 0.0, -lc],
            inertia_kg_m2: diag(i, i, 0.0),
        };
        let i1 = arm.base_inertia_kg_m2;
        let model = built(
            vec![
                revolute(
                    "base",
                    None,
                    [0.0; 3],
                    [0.0, 0.0, 1.0],
                    Body {
                        inertia_kg_m2: diag(0.5 * i1, 0.5 * i1, i1),
                        ..Body::MASSLESS
                    },
                ),
                revolute(
                    "shoulder",
                    Some(0),
                    [0.0; 3],
                    across,
                    link(arm.m_kg[0], arm.lc2_m, arm.inertia_kg_m2[0]),
                ),
                revolute(
                    "elbow",
                    Some(1),
                    [0.0, 0.0, -arm.l2_m],
                    across,
                    link(arm.m_kg[1], arm.lc3_m, arm.inertia_kg_m2[1]),
                ),
            ],
            [0.0, 0.0, -arm.gravity_m_s2],
            Tip {
                joint: 2,
                point_m: [0.0, 0.0, -arm.l3_m],
            },
        );
        Self::seed(model, "buap3", arm.friction_nm_s_rad, arm.torque_limit_nm)
    }
}

impl<const N: usize> Robot<N> for TreeArm<N> {
    const INLINE_LAW: bool = false;

    fn name(&self) -> &'static str {
        self.name
    }

    #[inline(always)]
    fn joints(&self) -> usize {
        self.n
    }

    #[inline(always)]
    fn hold_rest(&self, tau: &mut Vector<N>) {
        for t in tau.iter_mut().skip(self.n) {
            *t = 0.0;
        }
    }

    fn inertia(&self, q: &Vector<N>) -> Matrix<N> {
        matrix(&self.model.mass_matrix(self.joint_slice(q)), self.n, 1.0)
    }

    fn inertia_partials(&self, q: &Vector<N>) -> [Matrix<N>; N] {
        let p = self.model.inertia_partials(self.joint_slice(q));
        std::array::from_fn(|k| match p.get(k) {
            Some(pk) => matrix(pk, self.n, 0.0),
            None => Matrix::<N>::zeros(),
        })
    }

    fn coriolis(&self, q: &Vector<N>, dq: &Vector<N>) -> Matrix<N> {
        let c = self
            .model
            .coriolis_matrix(self.joint_slice(q), self.joint_slice(dq));
        matrix(&c, self.n, 0.0)
    }

    fn gravity(&self, q: &Vector<N>) -> Vector<N> {
        vector(&self.model.gravity_torques(self.joint_slice(q)))
    }

    fn potential_energy(&self, q: &Vector<N>) -> f64 {
        self.model.potential_energy(self.joint_slice(q))
    }

    fn friction(&self) -> Vector<N> {
        Vector::<N>::from(self.friction)
    }

    fn torque_limits(&self) -> Vector<N> {
        Vector::<N>::from(self.torque_limit)
    }

    fn position_limits(&self) -> Vec<Option<[f64; 2]>> {
        self.position_limits.clone()
    }

    /// Each visual's frame: its body's (the world's for the base) times its placement there.
    fn visuals(&self, q: &Vector<N>) -> Vec<PlacedVisual> {
        if self.visuals.is_empty() {
            return Vec::new();
        }
        let fr = self.model.frames(self.joint_slice(q));
        self.visuals
            .iter()
            .map(|v| {
                let (r, o) = match v.body {
                    Some(b) => (fr.rotation[b], fr.origin[b]),
                    None => (M3::identity(), V3::zero()),
                };
                PlacedVisual {
                    shape: v.shape.clone(),
                    rotation: r.times(&M3(v.placement.rotation)).0,
                    origin_m: o.plus(r.apply(V3(v.placement.translation))).0,
                    rgba: v.rgba,
                }
            })
            .collect()
    }

    fn forward_kinematics(&self, q: &Vector<N>) -> Vec<[f64; 3]> {
        self.model.joint_positions(self.joint_slice(q))
    }

    fn joint_frames(&self, q: &Vector<N>) -> Vec<super::JointFrame> {
        let fr = self.model.frames(self.joint_slice(q));
        self.model
            .joints()
            .iter()
            .enumerate()
            .map(|(i, j)| {
                let prismatic = j.kind == brazo_rbd::JointKind::Prismatic;
                let a = if prismatic {
                    fr.axis[i].v
                } else {
                    fr.axis[i].w
                };
                super::JointFrame {
                    origin_m: fr.origin[i].0,
                    rotation: fr.rotation[i].0,
                    axis: a.0,
                    prismatic,
                }
            })
            .collect()
    }

    /// Body `i`: mass `· s_mᵢ`, inertia `· s_mᵢ s_lᵢ²`, centre of mass `· s_lᵢ`; the origins of
    /// the joints it carries and the tip `· s_lᵢ`; then the payload, a point mass at the tip,
    /// folded into the tip's body.
    fn perturbed(&self, change: &PlantChange) -> Result<Self, String> {
        let (ms, ls) = (&change.mass_scale, &change.length_scale);
        let mut joints = self.model.joints().to_vec();
        let parents: Vec<Option<usize>> = joints.iter().map(|j| j.parent).collect();
        for (i, j) in joints.iter_mut().enumerate() {
            let (sm, sl) = (ms[i], ls[i]);
            let b = &mut j.body;
            b.mass_kg *= sm;
            b.com_m = b.com_m.map(|x| x * sl);
            b.inertia_kg_m2 = b.inertia_kg_m2.map(|r| r.map(|x| x * sm * sl * sl));
            if let Some(p) = parents[i] {
                j.origin.translation = j.origin.translation.map(|x| x * ls[p]);
            }
        }
        let mut tip = self.model.tip();
        tip.point_m = tip.point_m.map(|x| x * ls[tip.joint]);
        if change.payload_kg != 0.0 {
            let b = &mut joints[tip.joint].body;
            *b = b.fold(
                &Body::point(change.payload_kg, tip.point_m),
                &Placement::IDENTITY,
            );
        }
        let model = Model::new(joints, self.model.gravity(), tip).map_err(|e| e.to_string())?;
        Ok(Self {
            model: Arc::new(model),
            geometry: self.geometry.map(|g| TwoLinkGeometry {
                l1_m: g.l1_m * ls[0],
                l2_m: g.l2_m * ls[1],
                ..g
            }),
            ..self.clone()
        })
    }

    fn two_link_geometry(&self) -> Option<TwoLinkGeometry> {
        self.geometry
    }

    /// One forward-kinematics pass for `M` (CRBA), `g` (RNEA) and `C` (O(n²), see
    /// [`Model::coriolis_from`]); `C q̇` from the matrix.
    fn dynamics(&self, q: &Vector<N>, dq: &Vector<N>) -> Dynamics<N> {
        let (m, c, g) = self
            .model
            .dynamics(self.joint_slice(q), self.joint_slice(dq));
        Dynamics::new(
            matrix(&m, self.n, 1.0),
            matrix(&c, self.n, 0.0),
            vector(&g),
            dq,
        )
    }

    /// `M`, `g` and `C q̇` (one RNEA sweep for both, [`Model::gravity_and_velocity_product`]),
    /// `C` left zero.
    fn prepared_lean(&self) -> impl Fn(&Vector<N>, &Vector<N>) -> Dynamics<N> + '_ {
        move |q, dq| {
            let fr = self.model.frames(self.joint_slice(q));
            let m = self.model.crba(&fr);
            let (g, vp) = self
                .model
                .gravity_and_velocity_product(&fr, self.joint_slice(dq));
            Dynamics {
                inertia: matrix(&m, self.n, 1.0),
                coriolis: Matrix::<N>::zeros(),
                gravity: vector(&g),
                velocity_product: vector(&vp),
            }
        }
    }

    /// Cholesky of the tree's `n × n` block (the identity beyond it), by [`tree_solve`].
    fn solve_inertia(&self, m: &Matrix<N>, b: &Vector<N>) -> Option<Vector<N>> {
        let (x, regular) = tree_solve(&m.data.0, &b.data.0[0], self.n);
        regular.then(|| Vector::<N>::from(x))
    }
}

/// `Σ`, as `f64`'s `Iterator::sum` (from `−0`, left to right): the same bits on lanes.
#[inline(always)]
fn sum<T: Real>(terms: impl Iterator<Item = T>) -> T {
    terms.fold(T::splat(-0.0), |a, b| a + b)
}

/// `M x = b` by Cholesky of `m`'s `n × n` block (`m` column-major, `m[c][r]`; `x = b` beyond
/// it), no allocation: the factor's rows packed at stride `n`, each pivot's reciprocal kept
/// (one division a row), and where `M` is regular: every pivot positive and not lost to
/// rounding against the largest diagonal entry (NaN fails). Written over [`Real`], so that
/// the scalar tree ([`Robot::solve_inertia`]) and the batch engine's lanes
/// ([`crate::batch::kernels`]) run one code, and the GPU traces it.
#[inline(always)]
pub(crate) fn tree_solve<T: Real, const N: usize>(
    m: &[[T; N]; N],
    b: &[T; N],
    n: usize,
) -> ([T; N], T::Cond) {
    let n = n.min(N).min(MAX_JOINTS);
    let mut l = [T::zero(); MAX_JOINTS * MAX_JOINTS];
    let mut inv = [T::zero(); MAX_JOINTS];
    // f64::max from 0: a NaN entry is passed over.
    let scale = (0..n).fold(T::zero(), |a, i| {
        let d = m[i][i].abs();
        T::select(d.gt(a), d, a)
    });
    let mut regular = T::zero().le(T::zero());
    for j in 0..n {
        let d = m[j][j] - sum((0..j).map(|k| l[j * n + k] * l[j * n + k]));
        regular = regular.and(d.gt(T::splat(1e-14) * scale));
        let d = d.sqrt();
        let r = T::splat(1.0) / d;
        inv[j] = r;
        l[j * n + j] = d;
        for i in j + 1..n {
            // M is symmetric: row i of column j is column i of row j.
            let s = m[i][j] - sum((0..j).map(|k| l[i * n + k] * l[j * n + k]));
            l[i * n + j] = s * r;
        }
    }
    let mut x = *b;
    for i in 0..n {
        let s = x[i] - sum((0..i).map(|k| l[i * n + k] * x[k]));
        x[i] = s * inv[i];
    }
    for i in (0..n).rev() {
        let s = x[i] - sum((i + 1..n).map(|k| l[k * n + i] * x[k]));
        x[i] = s * inv[i];
    }
    (x, regular)
}
