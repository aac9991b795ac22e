//! Reference trajectories: the tip circle's inverse kinematics puts the tip on the circle,
//! and every reference's velocity and acceleration are the derivatives of its position.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] fns unwrap too

use brazo_sim::linalg::Vector;
use brazo_sim::reference::{Reference, TipCircle};
use brazo_sim::robot::{Cicese2, Planar2, Robot};

fn check_derivatives(r: &Reference<2>, what: &str) {
    let h = 1e-5;
    for k in 0..200 {
        let t = 0.05 * f64::from(k);
        let (a, b, c) = (r.sample(t - h), r.sample(t), r.sample(t + h));
        for i in 0..2 {
            let dq = (c.q[i] - a.q[i]) / (2.0 * h);
            let ddq = (c.dq[i] - a.dq[i]) / (2.0 * h);
            assert!(
                (dq - b.dq[i]).abs() < 1e-6 * (1.0 + dq.abs()),
                "{what} t = {t}: dq {dq} vs {}",
                b.dq[i]
            );
            assert!(
                (ddq - b.ddq[i]).abs() < 1e-5 * (1.0 + ddq.abs()),
                "{what} t = {t}: ddq {ddq} vs {}",
                b.ddq[i]
            );
        }
    }
}

fn circle_on<R: Robot<2>>(robot: &R, centre: [f64; 2], radius: f64, elbow_up: bool) {
    let c = TipCircle::new(
        robot.two_link_geometry().unwrap(),
        centre,
        radius,
        4.0,
        0.3,
        elbow_up,
    )
    .unwrap();
    let r = Reference::<2>::TipCircle(c);
    for k in 0..100 {
        let t = 0.04 * f64::from(k);
        let s = r.sample(t);
        let tip = robot.forward_kinematics(&Vector::<2>::new(s.q[0], s.q[1]))[2];
        let want = c.tip(t);
        assert!(
            (tip[0] - want[0]).abs() < 1e-12 && (tip[1] - want[1]).abs() < 1e-12,
            "{}: FK(IK) = {tip:?}, want {want:?}",
            robot.name()
        );
        assert!(s.q[1].signum() == if elbow_up { 1.0 } else { -1.0 } || s.q[1] == 0.0);
    }
    check_derivatives(&r, robot.name());
}

#[test]
fn tip_circle_inverse_kinematics_is_exact() {
    circle_on(&Planar2::default(), [0.0, 0.15], 0.05, true);
    circle_on(&Planar2::default(), [0.05, 0.12], 0.04, false);
    circle_on(&Cicese2::default(), [0.2, -0.5], 0.15, true);
}

#[test]
fn unreachable_circles_are_rejected() {
    let g = Planar2::default().two_link_geometry().unwrap();
    assert!(
        TipCircle::new(g, [0.0, 0.2], 0.1, 4.0, 0.0, true).is_err(),
        "leaves the outer reach"
    );
    assert!(
        TipCircle::new(g, [0.0, 0.05], 0.02, 4.0, 0.0, true).is_err(),
        "enters the inner hole"
    );
    assert!(
        TipCircle::new(g, [0.0, 0.15], 0.05, 0.0, 0.0, true).is_err(),
        "zero period"
    );
}

#[test]
fn sine_and_ramp_derivatives() {
    check_derivatives(
        &Reference::Sine {
            offset: Vector::<2>::new(0.1, -0.2),
            amplitude: Vector::<2>::new(0.5, 0.3),
            frequency_hz: Vector::<2>::new(0.25, 1.0),
            phase: Vector::<2>::new(0.0, 1.0),
        },
        "sine",
    );
    check_derivatives(
        &Reference::Ramp {
            q0: Vector::<2>::new(0.0, 0.0),
            rate: Vector::<2>::new(0.2, 0.2),
        },
        "ramp",
    );
}
