//! The tree algorithms, in world coordinates ([`crate::spatial`]), written once over the
//! number type ([`Real`]):
//! - [`Model::frames`]: forward kinematics — every body's placement, joint axis as a spatial
//!   motion `Sᵢ` and inertia;
//! - [`Model::rnea`]: the recursive Newton–Euler algorithm, `τ = M q̈ + C q̇ + g`;
//! - [`Model::crba`]: the composite-rigid-body algorithm, `M`;
//! - [`Model::aba`]: the articulated-body algorithm, `q̈ = M⁻¹ (τ − C q̇ − g)` in O(n);
//! - [`Model::coriolis_matrix`]: `C(q, q̇)` from the Christoffel symbols of `M`, so that
//!   `Ṁ − 2C` is skew-symmetric, in O(n²) from the bodies' velocities and composite
//!   inertias ([`Model::coriolis_from`]), and by forward-mode differentiation ([`Dual`]) of
//!   the same code as its check ([`Model::coriolis_by_differentiation`]).
//!
//! Matrices are row-major `n × n` in a flat `Vec`.

use crate::model::{JointKind, Model, MAX_JOINTS};
use crate::real::{Dual, Real};
use crate::spatial::{Force, Inertia, Motion, M3, V3};

/// Every body's placement and what the algorithms read of it, at one `q`: the first
/// [`Model::dof`] entries of each array (fixed arrays of [`MAX_JOINTS`], so that the
/// algorithms allocate nothing but their result).
#[derive(Clone, Debug)]
pub struct Frames<T> {
    /// Each body's orientation (body → world).
    pub rotation: [M3<T>; MAX_JOINTS],
    /// Each body's origin (the joint's position) in world coordinates.
    pub origin: [V3<T>; MAX_JOINTS],
    /// Each joint's motion subspace `Sᵢ` (world coordinates, about the origin).
    pub axis: [Motion<T>; MAX_JOINTS],
    /// Each body's spatial inertia (world coordinates, about the origin).
    pub inertia: [Inertia<T>; MAX_JOINTS],
}

impl Model {
    /// Forward kinematics at `q` (`q.len()` = [`Model::dof`]).
    pub fn frames<T: Real>(&self, q: &[T]) -> Frames<T> {
        let mut fr = Frames {
            rotation: [M3::identity(); MAX_JOINTS],
            origin: [V3::zero(); MAX_JOINTS],
            axis: [Motion::zero(); MAX_JOINTS],
            inertia: [Inertia::zero(); MAX_JOINTS],
        };
        for (i, j) in self.joints.iter().enumerate() {
            let (rp, pp) = match j.parent {
                Some(p) => (fr.rotation[p], fr.origin[p]),
                None => (M3::identity(), V3::zero()),
            };
            let r0 = rp.times(&M3::cst(j.origin.rotation));
            let mut origin = pp.plus(rp.apply(V3::cst(j.origin.translation)));
            let w = r0.apply(V3::cst(j.axis));
            let (rotation, axis) = match j.kind {
                JointKind::Revolute => (
                    r0.times(&M3::rotation(j.axis, q[i])),
                    Motion {
                        w,
                        v: origin.cross(w),
                    },
                ),
                JointKind::Prismatic => {
                    origin = origin.plus(w.times(q[i]));
                    (
                        r0,
                        Motion {
                            w: V3::zero(),
                            v: w,
                        },
                    )
                }
            };
            let b = &j.body;
            let com = origin.plus(rotation.apply(V3::cst(b.com_m)));
            let ic = rotation
                .times(&M3::cst(b.inertia_kg_m2))
                .times(&rotation.transpose());
            fr.inertia[i] = Inertia::from_com(T::cst(b.mass_kg), com, &ic);
            fr.rotation[i] = rotation;
            fr.origin[i] = origin;
            fr.axis[i] = axis;
        }
        fr
    }

    /// Inverse dynamics by RNEA: `M q̈ + C q̇ + g` (with `gravity`), or `M q̈ + C q̇` without.
    pub fn rnea<T: Real>(&self, fr: &Frames<T>, dq: &[T], ddq: &[T], gravity: bool) -> Vec<T> {
        let n = self.dof();
        let a0 = Motion {
            w: V3::zero(),
            v: if gravity {
                V3::cst(self.gravity.map(|g| -g))
            } else {
                V3::zero()
            },
        };
        let mut v = [Motion::zero(); MAX_JOINTS];
        let mut f = [Force::zero(); MAX_JOINTS];
        let mut a = [Motion::zero(); MAX_JOINTS];
        for (i, j) in self.joints.iter().enumerate() {
            let (vp, ap) = match j.parent {
                Some(p) => (v[p], a[p]),
                None => (Motion::zero(), a0),
            };
            let s = fr.axis[i];
            let vi = vp.plus(s.times(dq[i]));
            let ai = ap
                .plus(s.times(ddq[i]))
                .plus(vi.cross_motion(s.times(dq[i])));
            let inertia = &fr.inertia[i];
            f[i] = inertia.apply(ai).plus(vi.cross_force(inertia.apply(vi)));
            v[i] = vi;
            a[i] = ai;
        }
        let mut tau = vec![T::cst(0.0); n];
        for i in (0..n).rev() {
            tau[i] = fr.axis[i].dot(&f[i]);
            if let Some(p) = self.joints[i].parent {
                f[p] = f[p].plus(f[i]);
            }
        }
        tau
    }

    /// `g(q)` and the velocity product `C(q, q̇) q̇` in one RNEA sweep (no joint acceleration:
    /// each body's force splits into the gravity part `Iᵢ a₀` and the velocity part
    /// `Iᵢ cᵢ + vᵢ ×* Iᵢ vᵢ`, summed over subtrees apart).
    pub fn gravity_and_velocity_product<T: Real>(
        &self,
        fr: &Frames<T>,
        dq: &[T],
    ) -> (Vec<T>, Vec<T>) {
        let n = self.dof();
        let a0 = Motion {
            w: V3::zero(),
            v: V3::cst(self.gravity.map(|g| -g)),
        };
        let mut v = [Motion::zero(); MAX_JOINTS];
        let mut a = [Motion::zero(); MAX_JOINTS];
        let mut fg = [Force::zero(); MAX_JOINTS];
        let mut fv = [Force::zero(); MAX_JOINTS];
        for (i, j) in self.joints.iter().enumerate() {
            let (vp, ap) = match j.parent {
                Some(p) => (v[p], a[p]),
                None => (Motion::zero(), Motion::zero()),
            };
            let s = fr.axis[i].times(dq[i]);
            let vi = vp.plus(s);
            let ai = ap.plus(vi.cross_motion(s));
            let inertia = &fr.inertia[i];
            fg[i] = inertia.apply(a0);
            fv[i] = inertia.apply(ai).plus(vi.cross_force(inertia.apply(vi)));
            v[i] = vi;
            a[i] = ai;
        }
        let (mut g, mut vq) = (vec![T::cst(0.0); n], vec![T::cst(0.0); n]);
        for i in (0..n).rev() {
            g[i] = fr.axis[i].dot(&fg[i]);
            vq[i] = fr.axis[i].dot(&fv[i]);
            if let Some(p) = self.joints[i].parent {
                fg[p] = fg[p].plus(fg[i]);
                fv[p] = fv[p].plus(fv[i]);
            }
        }
        (g, vq)
    }

    /// The joint-space inertia matrix `M(q)` by CRBA.
    pub fn crba<T: Real>(&self, fr: &Frames<T>) -> Vec<T> {
        let n = self.dof();
        let mut composite = fr.inertia;
        for i in (0..n).rev() {
            if let Some(p) = self.joints[i].parent {
                composite[p] = composite[p].plus(&composite[i]);
            }
        }
        let mut m = vec![T::cst(0.0); n * n];
        for i in 0..n {
            let force = composite[i].apply(fr.axis[i]);
            m[i * n + i] = fr.axis[i].dot(&force);
            let mut j = self.joints[i].parent;
            while let Some(k) = j {
                let mij = fr.axis[k].dot(&force);
                m[i * n + k] = mij;
                m[k * n + i] = mij;
                j = self.joints[k].parent;
            }
        }
        m
    }

    /// `M(q)`.
    pub fn mass_matrix(&self, q: &[f64]) -> Vec<f64> {
        self.crba(&self.frames(q))
    }

    /// The bias `C(q, q̇) q̇ + g(q)`.
    pub fn bias(&self, q: &[f64], dq: &[f64]) -> Vec<f64> {
        self.rnea(&self.frames(q), dq, &vec![0.0; self.dof()], true)
    }

    /// Gravity torques `g(q) = ∂U/∂q`.
    pub fn gravity_torques(&self, q: &[f64]) -> Vec<f64> {
        let z = vec![0.0; self.dof()];
        self.rnea(&self.frames(q), &z, &z, true)
    }

    /// Inverse dynamics `M q̈ + C q̇ + g`.
    pub fn inverse_dynamics(&self, q: &[f64], dq: &[f64], ddq: &[f64]) -> Vec<f64> {
        self.rnea(&self.frames(q), dq, ddq, true)
    }

    /// `M`, `C` and `g` at one state, sharing the kinematics (one [`Model::frames`] for all
    /// three; `C` by [`Model::coriolis_from`]).
    pub fn dynamics(&self, q: &[f64], dq: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let n = self.dof();
        let fr = self.frames(q);
        let m = self.crba(&fr);
        let z = [0.0; MAX_JOINTS];
        let g = self.rnea(&fr, &z[..n], &z[..n], true);
        (m, self.coriolis_from(&fr, dq), g)
    }

    /// `C(q, q̇)` (Christoffel symbols of the first kind), see [`Model::coriolis_from`].
    pub fn coriolis_matrix(&self, q: &[f64], dq: &[f64]) -> Vec<f64> {
        self.coriolis_from(&self.frames(q), dq)
    }

    /// `C(q, q̇)` from the Christoffel symbols of `M`, in O(n²) (Echeandia and Wensing, 2021,
    /// "Numerical methods to compute the Coriolis matrix and Christoffel symbols for
    /// rigid-body systems"), in world coordinates. With every body's Jacobian `J_k` (columns
    /// `S_j` of its ancestors), `M = Σ_k J_kᵀ I_k J_k`, and
    /// `C = Σ_k J_kᵀ (I_k J̇_k + B_k J_k)` with `Ṡ_j = v_j × S_j` and the body's
    /// `B_k = ½ (v_k ×* I_k − I_k v_k × + (I_k v_k) ×̄*)`, where `(f ×̄*) u = u ×* f`:
    /// `B_k + B_kᵀ = İ_k` (so `C + Cᵀ = Ṁ`), `B_k v_k = v_k ×* I_k v_k` (so `C q̇` is RNEA's
    /// bias), and the symmetric part is the one of the Christoffel symbols. A tree's terms
    /// gather over subtrees: for `j` an ancestor of `i` (or `i`),
    /// `C_ji = S_jᵀ (Iᶜ_i Ṡ_i + Bᶜ_i S_i)` and `C_ij = Ṡ_jᵀ Iᶜ_i S_i + S_jᵀ Bᶜ_iᵀ S_i`, with
    /// `Iᶜ`, `Bᶜ` the subtree sums; `C_ij = 0` across branches.
    /// [`Model::coriolis_by_differentiation`] is the same matrix by another route (the tests
    /// hold the two together to rounding).
    pub fn coriolis_from<T: Real>(&self, fr: &Frames<T>, dq: &[T]) -> Vec<T> {
        let n = self.dof();
        let z = T::cst(0.0);
        let mut sdot = [[z; 6]; MAX_JOINTS];
        let mut ic = [[[z; 6]; 6]; MAX_JOINTS];
        let mut bc = [[[z; 6]; 6]; MAX_JOINTS];
        let mut v = [Motion::zero(); MAX_JOINTS];
        for (i, j) in self.joints.iter().enumerate() {
            let vp = j.parent.map_or(Motion::zero(), |p| v[p]);
            let s = fr.axis[i];
            let vi = vp.plus(s.times(dq[i]));
            v[i] = vi;
            sdot[i] = motion6(&vi.cross_motion(s));
            let inertia = &fr.inertia[i];
            ic[i] = inertia.matrix();
            bc[i] = body_coriolis(&ic[i], &vi, &inertia.apply(vi));
        }
        for i in (0..n).rev() {
            if let Some(p) = self.joints[i].parent {
                for r in 0..6 {
                    for k in 0..6 {
                        ic[p][r][k] += ic[i][r][k];
                        bc[p][r][k] += bc[i][r][k];
                    }
                }
            }
        }
        let mut c = vec![z; n * n];
        for i in 0..n {
            let s = motion6(&fr.axis[i]);
            let a = mat6_vec(&ic[i], &sdot[i]);
            let b = mat6_vec(&bc[i], &s);
            let f1: [T; 6] = std::array::from_fn(|r| a[r] + b[r]);
            let f2 = mat6_vec(&ic[i], &s);
            let f3: [T; 6] = std::array::from_fn(|k| sum((0..6).map(|r| bc[i][r][k] * s[r])));
            c[i * n + i] = dot6(&s, &f1);
            let mut up = self.joints[i].parent;
            while let Some(j) = up {
                let sj = motion6(&fr.axis[j]);
                c[j * n + i] = dot6(&sj, &f1);
                c[i * n + j] = dot6(&sdot[j], &f2) + dot6(&sj, &f3);
                up = self.joints[j].parent;
            }
        }
        c
    }

    /// `C(q, q̇)` from the Christoffel symbols by forward-mode differentiation ([`Dual`]):
    /// `C = ½ (Ṁ + J − Jᵀ)` with `Ṁ = Σᵢ ∂M/∂qᵢ q̇ᵢ` and `J = ∂(M q̇)/∂q`, both by
    /// differentiating CRBA and RNEA (one pass along `q̇`, one a joint): the definition,
    /// `n + 1` times the work of [`Model::coriolis_from`], kept as its check.
    pub fn coriolis_by_differentiation(&self, q: &[f64], dq: &[f64]) -> Vec<f64> {
        let n = self.dof();
        let along = |dir: &dyn Fn(usize) -> f64| -> Vec<Dual> {
            (0..n).map(|i| Dual::new(q[i], dir(i))).collect()
        };
        let mdot: Vec<f64> = self
            .crba(&self.frames(&along(&|i| dq[i])))
            .iter()
            .map(|d| d.du)
            .collect();
        let zero = vec![Dual::default(); n];
        let dqd: Vec<Dual> = dq.iter().map(|&v| Dual::cst(v)).collect();
        // J[:, k] = ∂(M q̇)/∂q_k: RNEA with q̈ = q̇, no velocity and no gravity gives M q̇.
        let mut jac = vec![0.0; n * n];
        for k in 0..n {
            let col = self.rnea(
                &self.frames(&along(&|i| if i == k { 1.0 } else { 0.0 })),
                &zero,
                &dqd,
                false,
            );
            for r in 0..n {
                jac[r * n + k] = col[r].du;
            }
        }
        let mut c = vec![0.0; n * n];
        for r in 0..n {
            for k in 0..n {
                c[r * n + k] = 0.5 * (mdot[r * n + k] + jac[r * n + k] - jac[k * n + r]);
            }
        }
        c
    }

    /// `∂M/∂qₖ` for every joint `k` (n matrices).
    pub fn inertia_partials(&self, q: &[f64]) -> Vec<Vec<f64>> {
        let n = self.dof();
        (0..n)
            .map(|k| {
                let qd: Vec<Dual> = (0..n)
                    .map(|i| Dual::new(q[i], if i == k { 1.0 } else { 0.0 }))
                    .collect();
                self.crba(&self.frames(&qd)).iter().map(|d| d.du).collect()
            })
            .collect()
    }

    /// Potential energy `U(q) = −Σ mᵢ g · cᵢ` (J; zero with every centre of mass at the origin's height).
    pub fn potential_energy<T: Real>(&self, q: &[T]) -> T {
        let fr = self.frames(q);
        let g = V3::<T>::cst(self.gravity);
        fr.inertia[..self.dof()]
            .iter()
            .fold(T::cst(0.0), |u, b| u - g.dot(b.h))
    }

    /// Kinetic energy `½ q̇ᵀ M q̇`.
    pub fn kinetic_energy(&self, q: &[f64], dq: &[f64]) -> f64 {
        let n = self.dof();
        let m = self.mass_matrix(q);
        let mut e = 0.0;
        for r in 0..n {
            for c in 0..n {
                e += 0.5 * dq[r] * m[r * n + c] * dq[c];
            }
        }
        e
    }

    /// World positions of every joint (in coordinate order) and of the tip: `n + 1` points.
    pub fn joint_positions(&self, q: &[f64]) -> Vec<[f64; 3]> {
        let fr = self.frames(q);
        let mut out: Vec<[f64; 3]> = fr.origin[..self.dof()].iter().map(|o| o.value()).collect();
        let t = self.tip;
        out.push(
            fr.origin[t.joint]
                .plus(fr.rotation[t.joint].apply(V3::cst(t.point_m)))
                .value(),
        );
        out
    }

    /// Forward dynamics by ABA: `q̈` under the joint torques `τ`.
    pub fn aba(&self, q: &[f64], dq: &[f64], tau: &[f64]) -> Vec<f64> {
        let n = self.dof();
        let fr = self.frames(q);
        let mut v = [Motion::zero(); MAX_JOINTS];
        let mut c = [Motion::zero(); MAX_JOINTS];
        let mut ia = [[[0.0; 6]; 6]; MAX_JOINTS];
        let mut pa = [[0.0; 6]; MAX_JOINTS];
        for (i, j) in self.joints.iter().enumerate() {
            let vp = j.parent.map_or(Motion::zero(), |p| v[p]);
            let s = fr.axis[i];
            let vi = vp.plus(s.times(dq[i]));
            c[i] = vi.cross_motion(s.times(dq[i]));
            let inertia = &fr.inertia[i];
            ia[i] = inertia.matrix();
            pa[i] = force6(&vi.cross_force(inertia.apply(vi)));
            v[i] = vi;
        }
        let mut u = [[0.0; 6]; MAX_JOINTS];
        let mut d = [0.0; MAX_JOINTS];
        let mut uu = [0.0; MAX_JOINTS];
        for i in (0..n).rev() {
            let s = motion6(&fr.axis[i]);
            u[i] = mat6_vec(&ia[i], &s);
            d[i] = dot6(&s, &u[i]);
            uu[i] = tau[i] - dot6(&s, &pa[i]);
            if let Some(p) = self.joints[i].parent {
                let mut iai = ia[i];
                for r in 0..6 {
                    for k in 0..6 {
                        iai[r][k] -= u[i][r] * u[i][k] / d[i];
                    }
                }
                let ci = mat6_vec(&iai, &motion6(&c[i]));
                for r in 0..6 {
                    pa[p][r] += pa[i][r] + ci[r] + u[i][r] * uu[i] / d[i];
                    for k in 0..6 {
                        ia[p][r][k] += iai[r][k];
                    }
                }
            }
        }
        let a0 = [
            0.0,
            0.0,
            0.0,
            -self.gravity[0],
            -self.gravity[1],
            -self.gravity[2],
        ];
        let mut a = [[0.0; 6]; MAX_JOINTS];
        let mut ddq = vec![0.0; n];
        for i in 0..n {
            let ap = self.joints[i].parent.map_or(a0, |p| a[p]);
            let ci = motion6(&c[i]);
            let mut ai = [0.0; 6];
            for r in 0..6 {
                ai[r] = ap[r] + ci[r];
            }
            ddq[i] = (uu[i] - dot6(&u[i], &ai)) / d[i];
            let s = motion6(&fr.axis[i]);
            for r in 0..6 {
                ai[r] += s[r] * ddq[i];
            }
            a[i] = ai;
        }
        ddq
    }
}

fn motion6<T: Real>(m: &Motion<T>) -> [T; 6] {
    [m.w.0[0], m.w.0[1], m.w.0[2], m.v.0[0], m.v.0[1], m.v.0[2]]
}

fn force6<T: Real>(f: &Force<T>) -> [T; 6] {
    [f.n.0[0], f.n.0[1], f.n.0[2], f.f.0[0], f.f.0[1], f.f.0[2]]
}

/// A body's `B = ½ (X + Xᵀ + (I v) ×̄*)` with `X = v ×* I` (`−I v× = Xᵀ`, `I` symmetric),
/// given `I` as a matrix, `v` and the momentum `h = I v` (see [`Model::coriolis_from`]).
fn body_coriolis<T: Real>(i6: &[[T; 6]; 6], v: &Motion<T>, h: &Force<T>) -> [[T; 6]; 6] {
    // X's columns: v ×* (I's columns).
    let z = T::cst(0.0);
    let mut x = [[z; 6]; 6];
    for c in 0..6 {
        let col = Force {
            n: V3([i6[0][c], i6[1][c], i6[2][c]]),
            f: V3([i6[3][c], i6[4][c], i6[5][c]]),
        };
        let y = force6(&v.cross_force(col));
        for r in 0..6 {
            x[r][c] = y[r];
        }
    }
    // (h ×̄*) u = u ×* h = (ω × n + ν × f, ω × f) = [[−[n]×, −[f]×], [−[f]×, 0]] (ω; ν).
    let [nx, ny, nz] = h.n.0;
    let [fx, fy, fz] = h.f.0;
    let ncross = [[z, -nz, ny], [nz, z, -nx], [-ny, nx, z]];
    let fcross = [[z, -fz, fy], [fz, z, -fx], [-fy, fx, z]];
    let mut b = [[z; 6]; 6];
    for r in 0..6 {
        for c in 0..6 {
            let bar = match (r < 3, c < 3) {
                (true, true) => -ncross[r][c],
                (true, false) => -fcross[r][c - 3],
                (false, true) => -fcross[r - 3][c],
                (false, false) => z,
            };
            b[r][c] = T::cst(0.5) * (x[r][c] + x[c][r] + bar);
        }
    }
    b
}

/// `Σ`, as `f64`'s `Iterator::sum` (from `−0`, left to right): the same bits for every `T`.
fn sum<T: Real>(terms: impl Iterator<Item = T>) -> T {
    terms.fold(T::cst(-0.0), |a, b| a + b)
}

fn dot6<T: Real>(a: &[T; 6], b: &[T; 6]) -> T {
    sum(a.iter().zip(b).map(|(x, y)| *x * *y))
}

fn mat6_vec<T: Real>(m: &[[T; 6]; 6], x: &[T; 6]) -> [T; 6] {
    [
        dot6(&m[0], x),
        dot6(&m[1], x),
        dot6(&m[2], x),
        dot6(&m[3], x),
        dot6(&m[4], x),
        dot6(&m[5], x),
    ]
}
