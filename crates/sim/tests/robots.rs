//! Physics invariants of every robot model, an independent Newton–Euler cross-check, and the
//! demonstration that seed 000's printed Coriolis terms are wrong.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] fns unwrap too

mod common;

use brazo_sim::fmath;
use brazo_sim::integrate::{rk4_step, Derivative, State};
use brazo_sim::linalg::{solve_spd, Matrix, Vector};
use brazo_sim::robot::{
    christoffel_coriolis, inertia_rate, printed_coriolis_matrix, printed_coriolis_vector, Buap3,
    Cicese2, Planar2, Robot,
};
use common::rne::{terms, Link};
use common::Rng;
use nalgebra::{Matrix3, Vector3};

fn random_state<const N: usize>(rng: &mut Rng) -> (Vector<N>, Vector<N>) {
    (
        Vector::<N>::from_fn(|_, _| rng.uniform(-std::f64::consts::PI, std::f64::consts::PI)),
        Vector::<N>::from_fn(|_, _| rng.uniform(-5.0, 5.0)),
    )
}

fn check_invariants<R: Robot<N>, const N: usize>(robot: &R) {
    let mut rng = Rng::new(0xB0A2 + N as u64);
    for _ in 0..500 {
        let (q, dq) = random_state::<N>(&mut rng);
        let m = robot.inertia(&q);
        // Symmetric positive definite.
        assert!(
            (m - m.transpose()).abs().max() < 1e-14,
            "{}: M not symmetric",
            robot.name()
        );
        assert!(
            m.cholesky().is_some(),
            "{}: M not positive definite at {q:?}",
            robot.name()
        );
        // Ṁ by central finite differences along q̇; Ṁ − 2C skew-symmetric.
        let h = 1e-6;
        let mdot = (robot.inertia(&(q + dq * h)) - robot.inertia(&(q - dq * h))) / (2.0 * h);
        let c = robot.coriolis(&q, &dq);
        let n = mdot - 2.0 * c;
        // Finite-difference round-off is about eps·|M|/h.
        let scale = mdot.abs().max().max(1e-9) + 1e-3 * m.abs().max();
        assert!(
            (n + n.transpose()).abs().max() < 1e-6 * scale,
            "{}: Ṁ − 2C not skew: {n}",
            robot.name()
        );
        // The analytic partials agree with finite differences.
        assert!(
            (inertia_rate(&robot.inertia_partials(&q), &dq) - mdot)
                .abs()
                .max()
                < 1e-6 * scale
        );
        // Any closed-form C equals the Christoffel one.
        let cc = christoffel_coriolis(&robot.inertia_partials(&q), &dq);
        assert!((cc - c).abs().max() < 1e-12 * c.abs().max().max(1.0));
        // g = ∇U.
        let g = robot.gravity(&q);
        for i in 0..N {
            let mut e = Vector::<N>::zeros();
            e[i] = 1e-6;
            let fd = (robot.potential_energy(&(q + e)) - robot.potential_energy(&(q - e))) / 2e-6;
            assert!(
                (fd - g[i]).abs() < 1e-6 * (1.0 + g.abs().max()),
                "{}: g[{i}] = {} but dU/dq = {fd}",
                robot.name(),
                g[i]
            );
        }
        // dynamics() agrees with the separate functions.
        let d = robot.dynamics(&q, &dq);
        assert_eq!(d.inertia, m);
        assert!((d.coriolis - c).abs().max() < 1e-15);
        assert!((d.gravity - g).abs().max() < 1e-15);
    }
}

#[test]
fn planar2_invariants() {
    check_invariants(&Planar2::default());
}

#[test]
fn cicese2_invariants() {
    check_invariants(&Cicese2::default());
}

#[test]
fn buap3_invariants() {
    check_invariants(&Buap3::default());
}

fn total_energy<R: Robot<N>, const N: usize>(r: &R, x: &State<N>) -> f64 {
    r.kinetic_energy(&x.q, &x.dq) + r.potential_energy(&x.q)
}

/// Zero torque, no friction: relative energy drift over 10 s with RK4 at a tight step,
/// optionally with a replacement Coriolis vector.
fn free_energy_drift<R: Robot<N>, const N: usize>(
    robot: &R,
    q0: Vector<N>,
    step_s: f64,
    coriolis: impl Fn(&Vector<N>, &Vector<N>) -> Vector<N>,
) -> f64 {
    let f = |_t: f64, x: &State<N>| -> Result<Derivative<N>, ()> {
        let m: Matrix<N> = robot.inertia(&x.q);
        let rhs = -coriolis(&x.q, &x.dq) - robot.gravity(&x.q);
        Ok(Derivative::new(x.dq, solve_spd(&m, &rhs).ok_or(())?))
    };
    let mut x = State::new(q0, Vector::<N>::zeros());
    let e0 = total_energy(robot, &x);
    let scale = e0.abs().max(robot.potential_energy(&q0).abs()).max(1e-12);
    let steps = (10.0 / step_s).round() as usize;
    let mut worst: f64 = 0.0;
    for k in 0..steps {
        let t = k as f64 * step_s;
        // A blow-up (non-finite state, singular solve) counts as infinite drift.
        let Ok(k1) = f(t, &x) else {
            return f64::INFINITY;
        };
        let Ok(next) = rk4_step(t, &x, &k1, step_s, f) else {
            return f64::INFINITY;
        };
        x = next;
        worst = worst.max((total_energy(robot, &x) - e0).abs() / scale);
        if !worst.is_finite() {
            return f64::INFINITY;
        }
    }
    worst
}

#[test]
fn free_arms_conserve_energy() {
    let p = Planar2::default();
    let drift = free_energy_drift(&p, Vector::<2>::new(0.3, 0.5), 1e-5, |q, dq| {
        p.coriolis(q, dq) * dq
    });
    assert!(drift <= 1e-9, "planar2 energy drift {drift:e}");
    let c = Cicese2 {
        friction_nm_s_rad: [0.0; 2],
        ..Cicese2::default()
    };
    let drift = free_energy_drift(&c, Vector::<2>::new(1.0, -0.8), 1e-4, |q, dq| {
        c.coriolis(q, dq) * dq
    });
    assert!(drift <= 1e-9, "cicese2 energy drift {drift:e}");
    let b = Buap3 {
        friction_nm_s_rad: [0.0; 3],
        ..Buap3::default()
    };
    // Start spinning about the base so all three joints couple.
    let f = |_t: f64, x: &State<3>| -> Result<Derivative<3>, ()> {
        let rhs = -b.coriolis(&x.q, &x.dq) * x.dq - b.gravity(&x.q);
        Ok(Derivative::new(
            x.dq,
            solve_spd(&b.inertia(&x.q), &rhs).ok_or(())?,
        ))
    };
    let mut x = State::new(
        Vector::<3>::new(0.0, 1.0, -0.5),
        Vector::<3>::new(2.0, 0.0, 0.5),
    );
    let e0 = total_energy(&b, &x);
    let h = 1e-4;
    let mut worst: f64 = 0.0;
    for k in 0..100_000 {
        let t = k as f64 * h;
        let k1 = f(t, &x).unwrap();
        x = rk4_step(t, &x, &k1, h, f).unwrap();
        worst = worst.max((total_energy(&b, &x) - e0).abs() / e0.abs());
    }
    assert!(worst <= 1e-9, "buap3 energy drift {worst:e}");
}

#[test]
fn seed000_printed_coriolis_is_wrong() {
    let arm = Planar2::default();
    let mut rng = Rng::new(7);
    let mut worst_skew: f64 = 0.0;
    for _ in 0..100 {
        let (q, dq) = random_state::<2>(&mut rng);
        let h = 1e-6;
        let mdot = (arm.inertia(&(q + dq * h)) - arm.inertia(&(q - dq * h))) / (2.0 * h);
        let n = mdot - 2.0 * printed_coriolis_matrix(&arm, &q, &dq);
        worst_skew = worst_skew.max((n + n.transpose()).abs().max() / mdot.abs().max().max(1e-12));
        // Printed matrix times q̇ equals the printed vector up to the missing L1 in row 1.
        let pv = printed_coriolis_vector(&arm, &q, &dq);
        let pm = printed_coriolis_matrix(&arm, &q, &dq) * dq;
        assert!((pm[0] * 1.0 - pv[0] * arm.l1_m).abs() < 1e-12);
        assert!((pm[1] - pv[1]).abs() < 1e-12);
    }
    assert!(
        worst_skew > 0.5,
        "the printed C should break skew-symmetry, worst {worst_skew}"
    );
    let q0 = Vector::<2>::new(0.3, 0.5);
    let good = free_energy_drift(&arm, q0, 1e-5, |q, dq| arm.coriolis(q, dq) * dq);
    let printed_matrix = free_energy_drift(&arm, q0, 1e-5, |q, dq| {
        printed_coriolis_matrix(&arm, q, dq) * dq
    });
    let printed_vector =
        free_energy_drift(&arm, q0, 1e-5, |q, dq| printed_coriolis_vector(&arm, q, dq));
    assert!(good < 1e-9);
    assert!(
        printed_matrix > 1e-3,
        "printed C matrix drift {printed_matrix:e}"
    );
    assert!(
        printed_vector > 1e-3,
        "printed C vector drift {printed_vector:e}"
    );
}

fn compare_with_rne<R: Robot<N>, const N: usize>(robot: &R, links: &[Link], gravity: Vector3<f64>) {
    let mut rng = Rng::new(99 + N as u64);
    for _ in 0..200 {
        let (q, dq) = random_state::<N>(&mut rng);
        let (m, cq, g) = terms(links, gravity, q.as_slice(), dq.as_slice());
        let ours_m = robot.inertia(&q);
        let ours_cq = robot.coriolis(&q, &dq) * dq;
        let ours_g = robot.gravity(&q);
        let tol = 1e-10 * (1.0 + ours_m.abs().max() + ours_g.abs().max() + ours_cq.abs().max());
        for i in 0..N {
            for j in 0..N {
                assert!(
                    (m[i][j] - ours_m[(i, j)]).abs() < tol,
                    "{} M[{i}][{j}]: rne {} ours {}",
                    robot.name(),
                    m[i][j],
                    ours_m[(i, j)]
                );
            }
            assert!(
                (cq[i] - ours_cq[i]).abs() < tol,
                "{} Cq̇[{i}]: rne {} ours {}",
                robot.name(),
                cq[i],
                ours_cq[i]
            );
            assert!(
                (g[i] - ours_g[i]).abs() < tol,
                "{} g[{i}]: rne {} ours {}",
                robot.name(),
                g[i],
                ours_g[i]
            );
        }
    }
}

#[test]
fn planar2_matches_newton_euler() {
    let a = Planar2::default();
    let links = [
        Link {
            axis: -Vector3::z(),
            offset: Vector3::zeros(),
            com: Vector3::new(0.0, a.l1_m, 0.0),
            mass: a.m1_kg,
            inertia: Matrix3::zeros(),
        },
        Link {
            axis: -Vector3::z(),
            offset: Vector3::new(0.0, a.l1_m, 0.0),
            com: Vector3::new(0.0, a.l2_m, 0.0),
            mass: a.m2_kg,
            inertia: Matrix3::zeros(),
        },
    ];
    compare_with_rne(&a, &links, Vector3::new(0.0, -a.gravity_m_s2, 0.0));
}

#[test]
fn cicese2_matches_newton_euler() {
    let a = Cicese2::default();
    let links = [
        Link {
            axis: Vector3::z(),
            offset: Vector3::zeros(),
            com: Vector3::new(0.0, -a.lc1_m, 0.0),
            mass: a.m_kg[0],
            inertia: Matrix3::identity() * a.inertia_kg_m2[0],
        },
        Link {
            axis: Vector3::z(),
            offset: Vector3::new(0.0, -a.l1_m, 0.0),
            com: Vector3::new(0.0, -a.lc2_m, 0.0),
            mass: a.m_kg[1],
            inertia: Matrix3::identity() * a.inertia_kg_m2[1],
        },
    ];
    compare_with_rne(&a, &links, Vector3::new(0.0, -a.gravity_m_s2, 0.0));
}

#[test]
fn buap3_matches_newton_euler() {
    let a = Buap3::default();
    let perp = |i: f64| Matrix3::from_diagonal(&Vector3::new(i, i, 0.0));
    let links = [
        Link {
            axis: Vector3::z(),
            offset: Vector3::zeros(),
            com: Vector3::zeros(),
            mass: 0.0,
            inertia: Matrix3::from_diagonal(&Vector3::new(0.0, 0.0, a.base_inertia_kg_m2)),
        },
        Link {
            axis: -Vector3::y(),
            offset: Vector3::zeros(),
            com: Vector3::new(0.0, 0.0, -a.lc2_m),
            mass: a.m_kg[0],
            inertia: perp(a.inertia_kg_m2[0]),
        },
        Link {
            axis: -Vector3::y(),
            offset: Vector3::new(0.0, 0.0, -a.l2_m),
            com: Vector3::new(0.0, 0.0, -a.lc3_m),
            mass: a.m_kg[1],
            inertia: perp(a.inertia_kg_m2[1]),
        },
    ];
    compare_with_rne(&a, &links, Vector3::new(0.0, 0.0, -a.gravity_m_s2));
}

#[test]
fn forward_kinematics_matches_seed_eq_50() {
    let a = Planar2::default();
    let (t1, t2) = (0.4_f64, -1.1_f64);
    let p = a.forward_kinematics(&Vector::<2>::new(t1, t2));
    assert_eq!(p.len(), 3);
    let x = a.l1_m * fmath::sin(t1) + a.l2_m * fmath::sin(t1 + t2);
    let y = a.l1_m * fmath::cos(t1) + a.l2_m * fmath::cos(t1 + t2);
    assert!((p[2][0] - x).abs() < 1e-15 && (p[2][1] - y).abs() < 1e-15);
    let b = Buap3::default();
    let p = b.forward_kinematics(&Vector::<3>::zeros());
    assert_eq!(p.len(), 4);
    assert!(
        (p[3][2] + b.l2_m + b.l3_m).abs() < 1e-15,
        "q = 0 hangs straight down"
    );
}

/// `Robot::prepared` (the loop's dynamics, constants hoisted) equals `Robot::dynamics` bit for
/// bit, for every model and for seed 000's arm with other parameters and the printed C.
#[test]
fn prepared_dynamics_equal_dynamics_bit_for_bit() {
    fn check<R: Robot<N>, const N: usize>(robot: &R, rng: &mut Rng) {
        let prepared = robot.prepared();
        for _ in 0..2000 {
            let (mut q, dq) = random_state::<N>(rng);
            q *= 1.0 + 50.0 * rng.uniform(0.0, 1.0); // far angles too
            let (a, b) = (prepared(&q, &dq), robot.dynamics(&q, &dq));
            let bits = |m: &[f64]| m.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(
                bits(a.inertia.as_slice()),
                bits(b.inertia.as_slice()),
                "{}: M",
                robot.name()
            );
            assert_eq!(
                bits(a.coriolis.as_slice()),
                bits(b.coriolis.as_slice()),
                "C"
            );
            assert_eq!(bits(a.gravity.as_slice()), bits(b.gravity.as_slice()), "g");
        }
    }
    let mut rng = Rng::new(0x9E9A);
    check(&Planar2::default(), &mut rng);
    for _ in 0..20 {
        let arm = Planar2 {
            l1_m: rng.uniform(0.01, 2.0),
            l2_m: rng.uniform(0.01, 2.0),
            m1_kg: rng.uniform(0.001, 5.0),
            m2_kg: rng.uniform(0.001, 5.0),
            gravity_m_s2: rng.uniform(0.0, 20.0),
            printed_coriolis: rng.uniform(0.0, 1.0) < 0.5,
            ..Planar2::default()
        };
        check(&arm, &mut rng);
    }
    check(&Cicese2::default(), &mut rng);
    check(&Buap3::default(), &mut rng);
}
