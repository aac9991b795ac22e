//! A diverging run stops with a typed error that says when, which joint and what to change —
//! never NaNs, never a hang.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] fns unwrap too

mod common;

use brazo_sim::SimError;
use common::{planar2, session};

#[test]
fn rk4_at_one_millisecond_diverges_for_law_19_and_says_why() {
    // TOOLCHAIN fact: the seed-000 arm's Lyapunov laws have a pole near −1e4 1/s.
    let text = planar2(
        "kind = \"lyapunov_cosh\"\nalpha = [0.3, 0.3]",
        [30.0, -60.0],
        5.0,
        1e-3,
        0.0,
    );
    let sc = common::scenario(&text);
    let mut s = brazo_sim::Session::new(&sc).unwrap();
    assert!(
        s.warnings().iter().any(|w| w.contains("stability region")),
        "{:?}",
        s.warnings()
    );
    let err = s.run_to_end().unwrap_err();
    match &err {
        SimError::Diverged {
            t_s, joint, advice, ..
        } => {
            assert!(
                *t_s > 0.0 && *t_s < 1.0,
                "diverges within the first second, at {t_s}"
            );
            assert!((1..=2).contains(joint));
            assert!(advice.contains("step_s <"), "{advice}");
        }
        other => panic!("expected Diverged, got {other:?}"),
    }
    let msg = err.to_string();
    assert!(
        msg.contains("diverged at t =")
            && msg.contains("joint")
            && msg.contains("RK4 needs step_s <"),
        "{msg}"
    );
    // The state kept is the last finite one.
    let last = s.sample().unwrap();
    assert!(last.q.iter().chain(&last.dq).all(|v| v.is_finite()));
}

#[test]
fn sampled_control_too_slow_for_the_arm_diverges_with_advice_on_the_period() {
    let text = planar2(
        "kind = \"lyapunov_quadratic\"\nalpha = [0.3, 0.3]",
        [30.0, -60.0],
        2.0,
        1e-4,
        1e-3,
    );
    let err = session(&text).run_to_end().unwrap_err();
    assert!(err.to_string().contains("period_s"), "{err}");
}

#[test]
fn dopri5_with_the_sign_law_and_continuous_control_fails_cleanly_or_finishes() {
    let text = planar2(
        "kind = \"sliding\"\nswitch = \"sign\"\nk = [50.0, 50.0]",
        [30.0, -60.0],
        0.5,
        1e-3,
        0.0,
    )
    .replace(
        "kind = \"rk4\"",
        "kind = \"dopri5\"\nrtol = 1e-10\natol = 1e-12",
    );
    match session(&text).run_to_end() {
        Ok(m) => assert!(m.joints.iter().all(|j| j.final_error_rad.is_finite())),
        Err(e) => assert!(matches!(e, SimError::StepSizeUnderflow { .. }), "{e}"),
    }
}
