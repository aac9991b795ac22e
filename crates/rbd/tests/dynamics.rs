//! The tree algorithms against each other, a closed form and the physics they must obey,
//! on random trees (serial and branched, revolute and prismatic, any axes and origins).

// The closed forms are an independent reference: they use the platform's sin and cos.
#![allow(clippy::disallowed_methods)]

use brazo_rbd::{Body, Dual, Joint, JointKind, Model, ModelError, Placement, Tip, MAX_JOINTS};

/// xorshift64*: reproducible random numbers without a dependency.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    fn vec3(&mut self, r: f64) -> [f64; 3] {
        [self.range(-r, r), self.range(-r, r), self.range(-r, r)]
    }
}

fn random_body(rng: &mut Rng) -> Body {
    // Principal moments that satisfy the triangle inequality, turned by a random rotation.
    let (a, b) = (rng.range(0.01, 0.2), rng.range(0.01, 0.2));
    let c = rng.range((a - b).abs() + 1e-3, a + b);
    let r = Placement::from_xyz_rpy([0.0; 3], rng.vec3(3.0)).rotation;
    let d = [a, b, c];
    let inertia =
        [0, 1, 2].map(|i| [0, 1, 2].map(|j| (0..3).map(|k| r[i][k] * d[k] * r[j][k]).sum()));
    Body {
        mass_kg: rng.range(0.2, 3.0),
        com_m: rng.vec3(0.2),
        inertia_kg_m2: inertia,
    }
}

fn random_tree(seed: u64, n: usize, branched: bool) -> Model {
    let mut rng = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let joints = (0..n)
        .map(|k| {
            let parent = match k {
                0 => None,
                _ if branched => {
                    Some((rng.next() * k as f64) as usize).filter(|_| rng.next() > 0.1)
                }
                _ => Some(k - 1),
            };
            Joint {
                name: format!("j{k}"),
                parent,
                kind: if rng.next() < 0.25 {
                    JointKind::Prismatic
                } else {
                    JointKind::Revolute
                },
                origin: Placement::from_xyz_rpy(rng.vec3(0.4), rng.vec3(3.0)),
                axis: rng.vec3(1.0),
                body: random_body(&mut rng),
            }
        })
        .collect();
    Model::new(
        joints,
        [0.0, 0.0, -9.81],
        Tip {
            joint: n - 1,
            point_m: [0.1, 0.0, 0.0],
        },
    )
    .expect("a valid random tree")
}

fn models() -> Vec<Model> {
    let mut out = Vec::new();
    for n in 1..=MAX_JOINTS {
        out.push(random_tree(n as u64, n, false));
        out.push(random_tree(100 + n as u64, n, true));
    }
    out
}

fn state(model: &Model, seed: u64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut rng = Rng(seed | 1);
    let n = model.dof();
    let q = (0..n).map(|_| rng.range(-2.0, 2.0)).collect();
    let dq = (0..n).map(|_| rng.range(-3.0, 3.0)).collect();
    let w = (0..n).map(|_| rng.range(-5.0, 5.0)).collect();
    (q, dq, w)
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, x| a.max(x.abs()))
}

fn close(a: &[f64], b: &[f64], rel: f64, what: &str) {
    let scale = max_abs(a).max(max_abs(b)).max(1.0);
    let err = a
        .iter()
        .zip(b)
        .fold(0.0f64, |e, (x, y)| e.max((x - y).abs()));
    assert!(
        err <= rel * scale,
        "{what}: |Δ| = {err:e} (scale {scale:e})\n{a:?}\n{b:?}"
    );
}

fn mat_vec(m: &[f64], x: &[f64]) -> Vec<f64> {
    let n = x.len();
    (0..n)
        .map(|r| (0..n).map(|c| m[r * n + c] * x[c]).sum())
        .collect()
}

#[test]
fn rnea_is_crba_times_acceleration_plus_bias() {
    for (k, m) in models().iter().enumerate() {
        let (q, dq, ddq) = state(m, k as u64 + 7);
        let tau = m.inverse_dynamics(&q, &dq, &ddq);
        let mut expect = mat_vec(&m.mass_matrix(&q), &ddq);
        for (e, b) in expect.iter_mut().zip(m.bias(&q, &dq)) {
            *e += b;
        }
        close(&tau, &expect, 1e-12, &format!("model {k}"));
    }
}

#[test]
fn aba_inverts_rnea_and_equals_the_inertia_solve() {
    for (k, m) in models().iter().enumerate() {
        let n = m.dof();
        let (q, dq, tau) = state(m, k as u64 + 11);
        let ddq = m.aba(&q, &dq, &tau);
        close(
            &m.inverse_dynamics(&q, &dq, &ddq),
            &tau,
            1e-10,
            &format!("model {k}: RNEA(ABA)"),
        );
        let l = brazo_rbd::cholesky(&m.mass_matrix(&q), n).unwrap();
        let rhs: Vec<f64> = tau
            .iter()
            .zip(m.bias(&q, &dq))
            .map(|(t, b)| t - b)
            .collect();
        close(
            &ddq,
            &brazo_rbd::cholesky_solve(&l, n, &rhs),
            1e-9,
            &format!("model {k}: M⁻¹(τ − b)"),
        );
    }
}

#[test]
fn inertia_is_symmetric_positive_definite() {
    for (k, m) in models().iter().enumerate() {
        let n = m.dof();
        let (q, _, _) = state(m, k as u64 + 3);
        let mm = m.mass_matrix(&q);
        for r in 0..n {
            for c in 0..n {
                assert_eq!(mm[r * n + c], mm[c * n + r], "model {k}");
            }
        }
        assert!(brazo_rbd::cholesky(&mm, n).is_ok(), "model {k}");
    }
}

#[test]
fn coriolis_matrix_gives_the_bias_and_a_skew_symmetric_mdot_minus_2c() {
    for (k, m) in models().iter().enumerate() {
        let n = m.dof();
        let (q, dq, _) = state(m, k as u64 + 5);
        let (_, c, g) = m.dynamics(&q, &dq);
        let cdq: Vec<f64> = mat_vec(&c, &dq)
            .iter()
            .zip(&g)
            .map(|(x, y)| x + y)
            .collect();
        close(
            &cdq,
            &m.bias(&q, &dq),
            1e-11,
            &format!("model {k}: C q̇ + g"),
        );
        // Ṁ by central differences along q̇: an independent route to the derivative.
        let eps = 1e-6;
        let shifted = |s: f64| -> Vec<f64> {
            let qs: Vec<f64> = q.iter().zip(&dq).map(|(a, b)| a + s * eps * b).collect();
            m.mass_matrix(&qs)
        };
        let (plus, minus) = (shifted(1.0), shifted(-1.0));
        let mdot: Vec<f64> = plus
            .iter()
            .zip(&minus)
            .map(|(a, b)| (a - b) / (2.0 * eps))
            .collect();
        let scale = max_abs(&mdot).max(1.0);
        for r in 0..n {
            for s in 0..n {
                let a = mdot[r * n + s] - 2.0 * c[r * n + s];
                let b = mdot[s * n + r] - 2.0 * c[s * n + r];
                assert!(
                    (a + b).abs() < 1e-6 * scale,
                    "model {k}: Ṁ − 2C not skew at ({r},{s}): {}",
                    a + b
                );
            }
        }
        // The partials give the same Ṁ.
        let partials = m.inertia_partials(&q);
        let mut from_partials = vec![0.0; n * n];
        for (p, v) in partials.iter().zip(&dq) {
            for (o, x) in from_partials.iter_mut().zip(p) {
                *o += x * v;
            }
        }
        close(
            &from_partials,
            &mdot,
            1e-6,
            &format!("model {k}: Σ ∂M/∂qᵢ q̇ᵢ"),
        );
    }
}

#[test]
fn gravity_is_the_gradient_of_the_potential() {
    for (k, m) in models().iter().enumerate() {
        let n = m.dof();
        let (q, _, _) = state(m, k as u64 + 9);
        let grad: Vec<f64> = (0..n)
            .map(|i| {
                let qd: Vec<Dual> = (0..n)
                    .map(|j| Dual::new(q[j], if i == j { 1.0 } else { 0.0 }))
                    .collect();
                m.potential_energy(&qd).du
            })
            .collect();
        close(&m.gravity_torques(&q), &grad, 1e-12, &format!("model {k}"));
    }
}

/// RK4 on the free arm (`τ = 0`): the total energy stays.
#[test]
fn free_motion_conserves_energy() {
    for (k, m) in models().iter().enumerate().filter(|(k, _)| k % 3 == 0) {
        let n = m.dof();
        let (mut q, mut dq, _) = state(m, k as u64 + 13);
        let zero = vec![0.0; n];
        let energy = |q: &[f64], dq: &[f64]| m.kinetic_energy(q, dq) + m.potential_energy(q);
        let e0 = energy(&q, &dq);
        let h = 2e-4;
        let f = |q: &[f64], dq: &[f64]| (dq.to_vec(), m.aba(q, dq, &zero));
        let axpy = |x: &[f64], a: f64, y: &[f64]| -> Vec<f64> {
            x.iter().zip(y).map(|(x, y)| x + a * y).collect()
        };
        for _ in 0..1000 {
            let (k1q, k1v) = f(&q, &dq);
            let (k2q, k2v) = f(&axpy(&q, h / 2.0, &k1q), &axpy(&dq, h / 2.0, &k1v));
            let (k3q, k3v) = f(&axpy(&q, h / 2.0, &k2q), &axpy(&dq, h / 2.0, &k2v));
            let (k4q, k4v) = f(&axpy(&q, h, &k3q), &axpy(&dq, h, &k3v));
            for i in 0..n {
                q[i] += h / 6.0 * (k1q[i] + 2.0 * k2q[i] + 2.0 * k3q[i] + k4q[i]);
                dq[i] += h / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]);
            }
        }
        let e1 = energy(&q, &dq);
        let scale = m.kinetic_energy(&q, &dq).abs().max(1.0);
        assert!(
            (e1 - e0).abs() < 1e-6 * scale,
            "model {k} ({n} joints): E {e0} → {e1}"
        );
    }
}

/// The textbook double pendulum (point masses, angles from the downward vertical, in the
/// x-z plane): `M`, `g` and `C` in closed form.
#[test]
fn a_double_pendulum_equals_its_closed_form() {
    let (l1, l2, m1, m2, g) = (0.7, 0.5, 1.3, 0.8, 9.81);
    let hang = |parent, at: f64| Joint {
        name: "j".into(),
        parent,
        kind: JointKind::Revolute,
        origin: Placement::translation([0.0, 0.0, -at]),
        axis: [0.0, 1.0, 0.0],
        body: Body::point(
            if parent.is_none() { m1 } else { m2 },
            [0.0, 0.0, if parent.is_none() { -l1 } else { -l2 }],
        ),
    };
    let model = Model::new(
        vec![hang(None, 0.0), hang(Some(0), l1)],
        [0.0, 0.0, -g],
        Tip {
            joint: 1,
            point_m: [0.0, 0.0, -l2],
        },
    )
    .unwrap();
    let (q, dq) = ([0.4, -1.1], [1.5, -0.7]);
    let (s2, c2) = (f64::sin(q[1]), f64::cos(q[1]));
    let m11 = (m1 + m2) * l1 * l1 + m2 * l2 * l2 + 2.0 * m2 * l1 * l2 * c2;
    let m12 = m2 * l2 * l2 + m2 * l1 * l2 * c2;
    let m22 = m2 * l2 * l2;
    close(&model.mass_matrix(&q), &[m11, m12, m12, m22], 1e-14, "M");
    // Rotating about +y by q takes −z towards −x: the bob at (−l sin q, −l cos q).
    let g1 = (m1 + m2) * g * l1 * f64::sin(q[0]) + m2 * g * l2 * f64::sin(q[0] + q[1]);
    let g2 = m2 * g * l2 * f64::sin(q[0] + q[1]);
    close(&model.gravity_torques(&q), &[g1, g2], 1e-14, "g");
    let h = m2 * l1 * l2 * s2;
    let c = [-h * dq[1], -h * (dq[0] + dq[1]), h * dq[0], 0.0];
    close(&model.coriolis_matrix(&q, &dq), &c, 1e-14, "C");
    let p = model.joint_positions(&q);
    close(
        &p[2],
        &[
            -l1 * f64::sin(q[0]) - l2 * f64::sin(q[0] + q[1]),
            0.0,
            -l1 * f64::cos(q[0]) - l2 * f64::cos(q[0] + q[1]),
        ],
        1e-14,
        "tip",
    );
}

#[test]
fn folding_a_fixed_child_keeps_the_dynamics() {
    // A link split in two bodies joined by a fixed joint, against the same link as one body.
    let mut rng = Rng(77);
    let (a, b) = (random_body(&mut rng), random_body(&mut rng));
    let at = Placement::from_xyz_rpy([0.1, -0.2, 0.05], [0.3, -0.4, 1.0]);
    let folded = a.fold(&b, &at);
    assert!((folded.mass_kg - a.mass_kg - b.mass_kg).abs() < 1e-15);
    // The inertia about the origin must be the sum of the parts' (world = body frame here).
    let about_origin = |body: &Body, place: &Placement| {
        let c = place.point(body.com_m);
        let r = place.rotation;
        let io = body.inertia_kg_m2;
        let cc: f64 = c.iter().map(|x| x * x).sum();
        [0, 1, 2].map(|i| {
            [0, 1, 2].map(|j| {
                let rot: f64 = (0..3)
                    .flat_map(|k| (0..3).map(move |l| (k, l)))
                    .map(|(k, l)| r[i][k] * io[k][l] * r[j][l])
                    .sum();
                rot + body.mass_kg * (if i == j { cc } else { 0.0 } - c[i] * c[j])
            })
        })
    };
    let whole = about_origin(&folded, &Placement::IDENTITY);
    let (pa, pb) = (
        about_origin(&a, &Placement::IDENTITY),
        about_origin(&b, &at),
    );
    for i in 0..3 {
        for j in 0..3 {
            assert!(
                (whole[i][j] - pa[i][j] - pb[i][j]).abs() < 1e-14,
                "({i},{j})"
            );
        }
    }
}

fn one_joint(body: Body, axis: [f64; 3], parent: Option<usize>) -> Joint {
    Joint {
        name: "bad".into(),
        parent,
        kind: JointKind::Revolute,
        origin: Placement::IDENTITY,
        axis,
        body,
    }
}

#[test]
fn impossible_trees_are_refused_by_name() {
    let good = Body {
        mass_kg: 1.0,
        com_m: [0.2, 0.0, 0.0],
        inertia_kg_m2: [[0.01, 0.0, 0.0], [0.0, 0.01, 0.0], [0.0, 0.0, 0.01]],
    };
    let tip = Tip {
        joint: 0,
        point_m: [0.0; 3],
    };
    let g = [0.0, 0.0, -9.81];
    let build = |joints: Vec<Joint>| Model::new(joints, g, tip);
    assert!(matches!(
        build(vec![]),
        Err(ModelError::JointCount { count: 0 })
    ));
    let many = (0..MAX_JOINTS + 1)
        .map(|k| one_joint(good, [0.0, 0.0, 1.0], k.checked_sub(1)))
        .collect();
    assert!(matches!(
        build(many),
        Err(ModelError::JointCount { count: 13 })
    ));
    assert!(matches!(
        build(vec![one_joint(good, [0.0; 3], None)]),
        Err(ModelError::Axis { .. })
    ));
    assert!(matches!(
        build(vec![one_joint(good, [f64::NAN, 0.0, 1.0], None)]),
        Err(ModelError::Axis { .. })
    ));
    assert!(matches!(
        build(vec![one_joint(good, [0.0, 0.0, 1.0], Some(0))]),
        Err(ModelError::Parent { .. })
    ));
    let heavy = Body {
        mass_kg: -1.0,
        ..good
    };
    assert!(matches!(
        build(vec![one_joint(heavy, [0.0, 0.0, 1.0], None)]),
        Err(ModelError::Mass { .. })
    ));
    let nan = Body {
        mass_kg: f64::INFINITY,
        ..good
    };
    assert!(matches!(
        build(vec![one_joint(nan, [0.0, 0.0, 1.0], None)]),
        Err(ModelError::NonFinite { .. })
    ));
    let triangle = Body {
        inertia_kg_m2: [[0.01, 0.0, 0.0], [0.0, 0.01, 0.0], [0.0, 0.0, 0.05]],
        ..good
    };
    let e = build(vec![one_joint(triangle, [0.0, 0.0, 1.0], None)]).unwrap_err();
    assert!(e.to_string().contains("triangle inequality"), "{e}");
    let asym = Body {
        inertia_kg_m2: [[0.01, 0.002, 0.0], [0.0, 0.01, 0.0], [0.0, 0.0, 0.01]],
        ..good
    };
    assert!(build(vec![one_joint(asym, [0.0, 0.0, 1.0], None)])
        .unwrap_err()
        .to_string()
        .contains("symmetric"));
    // A joint that moves a point mass on its own axis: M is singular.
    let on_axis = Body::point(1.0, [0.0, 0.0, 0.3]);
    let e = build(vec![one_joint(on_axis, [0.0, 0.0, 1.0], None)]).unwrap_err();
    assert!(matches!(e, ModelError::Singular { .. }), "{e}");
    assert!(e.to_string().contains("`bad`"), "{e}");
    let far_tip = Tip {
        joint: 3,
        point_m: [0.0; 3],
    };
    assert!(matches!(
        Model::new(vec![one_joint(good, [0.0, 0.0, 1.0], None)], g, far_tip),
        Err(ModelError::Tip { .. })
    ));
}

/// The O(n²) Christoffel matrix equals its definition, differentiated: every model, random
/// states, to rounding.
#[test]
fn the_fast_coriolis_matrix_equals_the_differentiated_one() {
    for (k, m) in models().iter().enumerate() {
        for seed in 0..4 {
            let (q, dq, _) = state(m, 100 + 7 * k as u64 + seed);
            let fast = m.coriolis_matrix(&q, &dq);
            let reference = m.coriolis_by_differentiation(&q, &dq);
            close(
                &fast,
                &reference,
                1e-12,
                &format!("model {k} ({} joints), seed {seed}", m.dof()),
            );
        }
    }
}
