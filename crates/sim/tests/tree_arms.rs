//! The seed arms written as kinematic trees (`brazo-rbd`'s general algorithms) against their
//! closed forms: the same `M`, `C`, `g`, `U`, `∂M/∂q` and kinematics to rounding, and every
//! preset on those arms, run with `[robot] dynamics = "tree"`, along the closed form's path.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] fns unwrap too

mod common;

use brazo_sim::batch::Batch;
use brazo_sim::linalg::{Matrix, Vector};
use brazo_sim::params::ParamValue;
use brazo_sim::presets::PRESETS;
use brazo_sim::robot::{Buap3, Cicese2, Planar2, Robot, TreeArm};
use brazo_sim::{Scenario, Session};
use common::Rng;

fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale.max(1.0)
}

fn max_rel<const R: usize, const C: usize>(
    a: &nalgebra::SMatrix<f64, R, C>,
    b: &nalgebra::SMatrix<f64, R, C>,
) -> f64 {
    let scale = a.abs().max().max(b.abs().max());
    (a - b).abs().max() / scale.max(1e-300)
}

fn same_dynamics<R: Robot<N>, const N: usize>(closed: &R, tree: &TreeArm<N>) {
    same_mechanics(closed, tree, |p| p);
    assert_eq!(closed.friction(), tree.friction());
    assert_eq!(closed.torque_limits(), tree.torque_limits());
    assert_eq!(closed.two_link_geometry(), tree.two_link_geometry());
}

/// `M`, `g`, `C`, `∂M/∂q`, `U` to 1e-12 (C to 1e-11 of its scale) on 300 random states, and the
/// joint and tip positions, the tree's point `p` being the closed form's `frame(p)`.
fn same_mechanics<R: Robot<N>, const N: usize>(
    closed: &R,
    tree: &TreeArm<N>,
    frame: impl Fn([f64; 3]) -> [f64; 3],
) {
    let mut rng = Rng::new(0x7EE + N as u64);
    let pi = std::f64::consts::PI;
    for _ in 0..300 {
        let q = Vector::<N>::from_fn(|_, _| rng.uniform(-pi, pi));
        let dq = Vector::<N>::from_fn(|_, _| rng.uniform(-5.0, 5.0));
        let name = closed.name();
        let (a, b) = (closed.dynamics(&q, &dq), tree.dynamics(&q, &dq));
        assert!(
            max_rel(&a.inertia, &b.inertia) < 1e-12,
            "{name}: M {} vs {}",
            a.inertia,
            b.inertia
        );
        assert!(
            max_rel(&a.gravity, &b.gravity) < 1e-12,
            "{name}: g {} vs {}",
            a.gravity,
            b.gravity
        );
        // C scales with |q̇|·|∂M/∂q|: compare against that scale.
        let cscale = a.coriolis.abs().max().max(1e-9 * a.inertia.abs().max());
        let dc = (a.coriolis - b.coriolis).abs().max() / cscale;
        assert!(
            dc < 1e-11,
            "{name}: C {} vs {} ({dc:e})",
            a.coriolis,
            b.coriolis
        );
        let (pa, pb) = (closed.inertia_partials(&q), tree.inertia_partials(&q));
        for k in 0..N {
            let d = (pa[k] - pb[k]).abs().max() / a.inertia.abs().max();
            assert!(d < 1e-12, "{name}: ∂M/∂q{k} {} vs {}", pa[k], pb[k]);
        }
        let (ua, ub) = (closed.potential_energy(&q), tree.potential_energy(&q));
        assert!(rel(ua, ub, ua.abs()) < 1e-12, "{name}: U {ua} vs {ub}");
        let (fa, fb) = (closed.forward_kinematics(&q), tree.forward_kinematics(&q));
        assert_eq!(fa.len(), fb.len(), "{name}: points");
        for (x, y) in fa.iter().zip(&fb) {
            let y = frame(*y);
            for k in 0..3 {
                assert!(
                    (x[k] - y[k]).abs() < 1e-14,
                    "{name}: kinematics {fa:?} vs {fb:?}"
                );
            }
        }
    }
}

/// The seed arm `name` read from its bundled URDF (`assets/robots/NAME.urdf`), with the
/// closed form's friction and the file's effort limits, which must be the closed form's.
fn from_urdf<R: Robot<N>, const N: usize>(closed: &R, name: &'static str) -> TreeArm<N> {
    let text = brazo_rbd::bundled(name).unwrap_or_else(|| panic!("{name} is not bundled"));
    let urdf = brazo_rbd::read_urdf(text, &brazo_rbd::UrdfOptions::default()).unwrap();
    let efforts: Vec<f64> = urdf.limits.iter().map(|l| l.effort.unwrap()).collect();
    assert_eq!(
        efforts,
        closed.torque_limits().as_slice(),
        "{name}: efforts"
    );
    let friction = closed.friction();
    TreeArm::new(urdf.model, name, friction.as_slice(), &efforts).unwrap()
}

/// The seeds' three arms written as URDF (`assets/robots/{planar2,cicese2,buap3}.urdf`, z up,
/// URDF's default gravity) are their closed forms: `M`, `C`, `g`, `∂M/∂q`, `U` to 1e-12 and
/// the joints' and tip's positions, the planar arms' plane x-y of the closed form being the
/// file's x-z.
#[test]
fn the_seed_arms_written_as_urdf_equal_their_closed_forms() {
    let plane = |p: [f64; 3]| {
        assert_eq!(p[1], 0.0, "a planar arm leaves its x-z plane: {p:?}");
        [p[0], p[2], 0.0]
    };
    same_mechanics(
        &Planar2::default(),
        &from_urdf(&Planar2::default(), "planar2"),
        plane,
    );
    same_mechanics(
        &Cicese2::default(),
        &from_urdf(&Cicese2::default(), "cicese2"),
        plane,
    );
    same_mechanics(
        &Buap3::default(),
        &from_urdf(&Buap3::default(), "buap3"),
        |p| p,
    );
}

#[test]
fn the_seed_arms_as_trees_equal_their_closed_forms() {
    let p = Planar2::default();
    same_dynamics(&p, &TreeArm::planar2(&p));
    let c = Cicese2::default();
    same_dynamics(&c, &TreeArm::cicese2(&c));
    let b = Buap3::default();
    same_dynamics(&b, &TreeArm::buap3(&b));
}

#[test]
fn perturbed_trees_equal_the_perturbed_closed_forms() {
    let change = brazo_sim::perturb::PlantChange {
        payload_kg: 0.2,
        mass_scale: vec![1.1, 0.8, 1.3],
        length_scale: vec![1.0, 0.9, 1.05],
    };
    let two = brazo_sim::perturb::PlantChange {
        mass_scale: change.mass_scale[..2].to_vec(),
        length_scale: vec![1.05, 0.9],
        ..change.clone()
    };
    let p = Planar2::default();
    same_dynamics(
        &p.perturbed(&two).unwrap(),
        &TreeArm::planar2(&p).perturbed(&two).unwrap(),
    );
    let c = Cicese2::default();
    same_dynamics(
        &c.perturbed(&two).unwrap(),
        &TreeArm::cicese2(&c).perturbed(&two).unwrap(),
    );
    let b = Buap3::default();
    same_dynamics(
        &b.perturbed(&change).unwrap(),
        &TreeArm::buap3(&b).perturbed(&change).unwrap(),
    );
}

fn on_tree(sc: &Scenario) -> Scenario {
    let mut t = sc.clone();
    t.robot
        .params
        .insert("dynamics".into(), ParamValue::Word("tree".into()));
    t
}

/// Every preset on a seed arm, for its first second (the whole run where shorter): the tree
/// dynamics follow the closed form's path: every final `q` within 1e-12 rad (seen: at most
/// 1.1e-15, 2026-12-21). A switching law (sign, sampled) may decide a sign from a
/// rounding-level difference and part the paths by up to its chattering band: 1e-6 there.
#[test]
fn every_preset_runs_the_same_on_the_tree_algorithms() {
    let mut report = Vec::new();
    for (name, text) in PRESETS {
        let mut sc = Scenario::from_toml_str(text).unwrap();
        // The printed Coriolis matrix is no tree's; an arm read from URDF is a tree already.
        if sc.robot.params.get("coriolis") == Some(&ParamValue::Word("printed".into()))
            || sc.robot.model == brazo_sim::scenario::RobotModel::Urdf
        {
            continue;
        }
        sc.duration_s = sc.duration_s.min(1.0);
        let (mut a, mut b) = match (Session::new(&sc), Session::new(&on_tree(&sc))) {
            (Ok(a), Ok(b)) => (a, b),
            (Err(e), _) => panic!("{name}: {e}"),
            (_, Err(e)) => panic!("{name} on the tree: {e}"),
        };
        match (a.run_to_end(), b.run_to_end()) {
            (Ok(_), Ok(_)) => {}
            (Err(x), Err(y)) => {
                assert_eq!(
                    x.to_string().split(" at ").next(),
                    y.to_string().split(" at ").next(),
                    "{name}"
                );
                continue;
            }
            (x, y) => panic!("{name}: closed form {x:?}, tree {y:?}"),
        }
        let (sa, sb) = (a.sample().unwrap(), b.sample().unwrap());
        let dq =
            sa.q.iter()
                .zip(&sb.q)
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        let switching = sc.controller.kind.spec().surface_slope.is_some();
        let bound = if switching { 1e-6 } else { 1e-12 };
        report.push(format!("{name}: |Δq| = {dq:.1e}"));
        assert!(dq < bound, "{name}: final q {:?} vs {:?}", sa.q, sb.q);
    }
    println!("{}", report.join("\n"));
    assert!(report.len() > 20, "{} presets compared", report.len());
}

#[test]
fn the_tree_refuses_the_printed_coriolis_and_a_cpu_map_takes_its_scalar_engine() {
    let sc = common::scenario(
        PRESETS
            .iter()
            .find(|(n, _)| n.contains("printed"))
            .unwrap()
            .1,
    );
    let e = Session::new(&on_tree(&sc)).unwrap_err().to_string();
    assert!(
        e.contains("robot.dynamics") && e.contains("closed_form"),
        "{e}"
    );
    let sc = common::scenario(PRESETS[0].1);
    let s = Session::new(&on_tree(&sc)).unwrap();
    // The batch engine runs it (`tests/batch.rs`: bit for bit), but its lanes are no faster.
    assert!(!Batch::new(&s).unwrap().faster_than_scalar());
    let e = brazo_sim::sweep::cpu_batch_for(&on_tree(&sc)).unwrap_err();
    assert!(e.contains("tree algorithms"), "{e}");
    let mut bad = sc.clone();
    bad.robot
        .params
        .insert("dynamics".into(), ParamValue::Word("spline".into()));
    let e = Session::new(&bad).unwrap_err().to_string();
    assert!(e.contains("closed_form") && e.contains("tree"), "{e}");
}

#[test]
fn a_tree_arms_matrices_are_the_closed_forms_type() {
    // The tree arm is a Robot like the others: the generic helpers apply.
    let t = TreeArm::planar2(&Planar2::default());
    let q = Vector::<2>::new(0.3, -0.4);
    let dq = Vector::<2>::new(1.0, 2.0);
    let c: Matrix<2> = brazo_sim::robot::christoffel_coriolis(&t.inertia_partials(&q), &dq);
    assert!(max_rel(&c, &t.coriolis(&q, &dq)) < 1e-12);
}

/// A chain of `n` revolute joints, axes turning between z, y and x, links of 0.3 m along x.
fn chain(n: usize) -> brazo_rbd::Model {
    use brazo_rbd::{Body, Joint, JointKind, Placement, Tip};
    let axes = [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]];
    let joints = (0..n)
        .map(|i| Joint {
            name: format!("j{}", i + 1),
            parent: i.checked_sub(1),
            kind: JointKind::Revolute,
            origin: Placement::translation(if i == 0 { [0.0; 3] } else { [0.3, 0.0, 0.0] }),
            axis: axes[i % 3],
            body: Body {
                mass_kg: 1.0 + 0.1 * i as f64,
                com_m: [0.15, 0.01, 0.0],
                inertia_kg_m2: [[0.05, 0.0, 0.0], [0.0, 0.05, 0.0], [0.0, 0.0, 0.05]],
            },
        })
        .collect();
    let tip = Tip {
        joint: n - 1,
        point_m: [0.3, 0.0, 0.0],
    };
    brazo_rbd::Model::new(joints, [0.0, 0.0, -9.81], tip).unwrap()
}

/// A chain of `n` joints in a simulation of capacity `N` under PD + gravity towards 0.3 rad
/// each, from rest at 0, every coordinate beyond `n` started at `rest`.
fn chain_sim<const N: usize>(
    n: usize,
    rest: f64,
) -> brazo_sim::simulation::Simulation<TreeArm<N>, N> {
    use brazo_sim::control::{ControllerConfig, ControllerKind};
    use brazo_sim::integrate::{Integrator, State};
    use brazo_sim::metrics::{MetricsAccumulator, MetricsConfig};
    use brazo_sim::reference::Reference;
    use brazo_sim::simulation::{DivergenceBounds, LoopSettings, Simulation};
    let arm = TreeArm::<N>::new(chain(n), "chain", &vec![0.0; n], &vec![40.0; n]).unwrap();
    let law = ControllerConfig::new(ControllerKind::PdGravity)
        .with("kp", 200.0)
        .with("kv", 40.0)
        .build_for(&arm.torque_limits(), arm.joints())
        .unwrap()
        .controller;
    let target = Vector::<N>::from_fn(|i, _| if i < n { 0.3 } else { 0.0 });
    let start = Vector::<N>::from_fn(|i, _| if i < n { 0.0 } else { rest });
    let settings = LoopSettings {
        step_s: 1e-3,
        integrator: Integrator::Rk4,
        control_period_steps: 0,
        bounds: DivergenceBounds::default(),
    };
    let metrics = MetricsAccumulator::new(MetricsConfig {
        settle_threshold_rad: 0.01,
        reach_tolerance: 1e-3,
        l2_window_s: None,
        effort_window_s: None,
        step_s: 1e-3,
        zero_order_hold: false,
    });
    Simulation::new(
        arm,
        law,
        Reference::Setpoint { q: target },
        State::new(start, Vector::<N>::zeros()),
        settings,
        None,
        metrics,
    )
}

/// The joint count is the tree's, known at run time: chains of 1 to 12 joints run in the one
/// simulation compiled for 12 coordinates. Under PD + gravity the energy function
/// `V = ½ q̇ᵀ M q̇ + ½ eᵀ K_p e` never rises (`V̇ = −K_v |q̇|²`) and falls to under half in
/// 2 s; the coordinates beyond the arm's joints — started away from 0 on purpose, where the
/// law commands a torque — stay exactly where they are (no torque is applied there); the
/// metrics report the arm's joints only. A 4-joint chain there follows the simulation
/// compiled for 4 coordinates to 1e-12.
#[test]
fn trees_of_1_to_12_joints_run_in_one_simulation() {
    use brazo_sim::robot::MAX_JOINTS;
    for n in 1..=MAX_JOINTS {
        let mut sim = chain_sim::<MAX_JOINTS>(n, 0.0);
        assert_eq!(sim.joints(), n);
        let v = |sim: &brazo_sim::simulation::Simulation<TreeArm<MAX_JOINTS>, MAX_JOINTS>| {
            let e = sim.evaluate().unwrap();
            sim.lyapunov(&e).0.unwrap().v
        };
        let v0 = v(&sim);
        let mut last = v0;
        for _ in 0..20 {
            sim.step_many(100).unwrap();
            let now = v(&sim);
            assert!(
                now <= last * (1.0 + 1e-9),
                "n = {n}: V rose from {last} to {now}"
            );
            last = now;
        }
        assert!(last < 0.5 * v0, "n = {n}: V from {v0} to {last}");
        assert_eq!(sim.metrics().report().joints.len(), n);
        let mut held = chain_sim::<MAX_JOINTS>(n, 0.25);
        held.step_many(500).unwrap();
        let x = held.state();
        for i in n..MAX_JOINTS {
            assert_eq!(
                (x.q[i], x.dq[i]),
                (0.25, 0.0),
                "n = {n}: coordinate {i} moved"
            );
        }
    }
    let mut wide = chain_sim::<MAX_JOINTS>(4, 0.0);
    let mut exact = chain_sim::<4>(4, 0.0);
    wide.step_many(2000).unwrap();
    exact.step_many(2000).unwrap();
    for i in 0..4 {
        let (a, b) = (wide.state().q[i], exact.state().q[i]);
        assert!((a - b).abs() < 1e-12, "joint {i}: {a} vs {b}");
    }
}
