//! Bad scenario input gets a clear error naming the key, with line and column, and never a
//! panic (property test over random parameter sets within and around the documented ranges).
#![allow(clippy::unwrap_used)] // test helpers outside #[test] fns unwrap too

mod common;

use brazo_sim::fmath;
use brazo_sim::{ConfigError, Scenario, Session};
use proptest::prelude::*;

const GOOD: &str = r#"name = "ok"
duration_s = 1.0
[robot]
model = "planar2"
[initial]
q_deg = [30.0, -60.0]
[reference]
kind = "ramp"
q0_deg = [0.0, 0.0]
rate_rad_s = [0.2, 0.2]
[controller]
kind = "lyapunov_cosh"
alpha = [0.29, 0.29]
[integrator]
kind = "rk4"
step_s = 1e-4
[control]
period_s = 0.0
torque_limit_nm = []
"#;

fn err(text: &str) -> String {
    match brazo_sim::load(text) {
        Ok(_) => panic!("expected an error for\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn the_issue_example_parses() {
    let sc = Scenario::from_toml_str(GOOD).unwrap();
    assert_eq!(sc.dof(), 2);
    Session::new(&sc).unwrap();
}

#[test]
fn malformed_toml_says_line_and_column() {
    let e = err(&GOOD.replace("duration_s = 1.0", "duration_s = = 1.0"));
    assert!(e.starts_with("line 2, column "), "{e}");
}

#[test]
fn unknown_keys_are_rejected_with_their_location() {
    let e = err(&GOOD.replace("kind = \"rk4\"", "kind = \"rk4\"\nstpe_s = 1e-4"));
    assert!(e.contains("line 16") && e.contains("stpe_s"), "{e}");
    let e = err(&GOOD.replace("alpha = [0.29, 0.29]", "alpha = [0.29, 0.29]\nlambda = 3.0"));
    assert!(
        e.contains("controller.lambda") && e.contains("does not apply"),
        "{e}"
    );
}

#[test]
fn wrong_enum_values_name_the_choices() {
    let e = err(&GOOD.replace("model = \"planar2\"", "model = \"planar3\""));
    assert!(e.contains("line 4") && e.contains("planar2"), "{e}");
}

#[test]
fn out_of_range_values_name_the_key_and_line() {
    let e = err(&GOOD.replace("step_s = 1e-4", "step_s = -1e-4"));
    assert!(
        e.contains("integrator.step_s")
            && e.contains("line 16, column 1")
            && e.contains("out of range"),
        "{e}"
    );
    let e = err(&GOOD.replace("alpha = [0.29, 0.29]", "alpha = [0.29, -0.29]"));
    assert!(
        e.contains("controller.alpha") && e.contains("positive definite"),
        "{e}"
    );
    let e = err(&GOOD.replace("q_deg = [30.0, -60.0]", "q_deg = [30.0, -60.0, 5.0]"));
    assert!(
        e.contains("initial.q_deg") && e.contains("3 entries") && e.contains("line 6"),
        "{e}"
    );
    let e = err(&GOOD.replace("period_s = 0.0", "period_s = 1.5e-4"));
    assert!(e.contains("whole multiple"), "{e}");
    let e = err(&GOOD
        .replace("duration_s = 1.0", "duration_s = 1e5")
        .replace("step_s = 1e-4", "step_s = 1e-7"));
    assert!(e.contains("exceeds the limit"), "{e}");
    let e = err(&GOOD.replace(
        "model = \"planar2\"",
        "model = \"planar2\"\nfriction_nm_s_rad = [0.1, -2.0]",
    ));
    assert!(
        e.contains("robot.friction_nm_s_rad") && e.contains("line 5"),
        "{e}"
    );
    let e = err(&GOOD.replace("model = \"planar2\"", "model = \"buap3\"\nl1_m = 0.3"));
    assert!(
        e.contains("robot.l1_m") && e.contains("not a parameter"),
        "{e}"
    );
    let e = err(&GOOD.replace("torque_limit_nm = []", "torque_limit_nm = \"motor\""));
    assert!(e.contains("torque_limit_nm"), "{e}");
    let e = err(&GOOD
        .replace("kind = \"ramp\"", "kind = \"tip_circle\"")
        .replace(
            "q0_deg = [0.0, 0.0]\nrate_rad_s = [0.2, 0.2]",
            "radius_m = 5.0",
        ));
    assert!(e.contains("workspace"), "{e}");
}

#[test]
fn errors_are_typed() {
    match Scenario::from_toml_str(&GOOD.replace("step_s = 1e-4", "step_s = 0.5")) {
        Err(ConfigError::OutOfRange { key, value, .. }) => {
            assert_eq!(key, "integrator.step_s");
            assert_eq!(value, 0.5);
        }
        other => panic!("{other:?}"),
    }
}

fn scenario_text(
    kind: usize,
    model: usize,
    q: (f64, f64),
    gain: f64,
    step_exp: f64,
    period_mult: u32,
    sat: bool,
) -> String {
    let models = ["planar2", "cicese2", "buap3"];
    let model = models[model];
    let n = if model == "buap3" { 3 } else { 2 };
    let v = |x: f64| format!("[{}]", vec![format!("{x:?}"); n].join(", "));
    let mut qv = vec![q.0, q.1];
    if n == 3 {
        qv.push(q.0 / 2.0);
    }
    let qs = format!(
        "[{}]",
        qv.iter()
            .map(|x| format!("{x:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let controller = match kind {
        0 => format!("kind = \"lyapunov_cosh\"\nalpha = {}", v(gain)),
        1 => format!(
            "kind = \"lyapunov_logcosh\"\nalpha = {}\nvariant = \"gradient\"",
            v(gain)
        ),
        2 => format!("kind = \"lyapunov_quadratic\"\nalpha = {}", v(gain)),
        3 => format!(
            "kind = \"sliding\"\nlambda = {}\nk = {}\nswitch = \"sign\"",
            v(gain),
            v(gain * 10.0)
        ),
        4 => format!(
            "kind = \"bounded_family\"\nkp_hat = {}\nkv_hat = {}\npsi = {}",
            v(gain * 10.0),
            v(gain),
            v(1.0 + gain)
        ),
        5 => format!(
            "kind = \"pd_gravity\"\nkp = {}\nkv = {}",
            v(gain * 100.0),
            v(gain)
        ),
        6 => format!(
            "kind = \"computed_torque\"\nkp = {}\nkv = {}",
            v(gain * 100.0),
            v(gain * 10.0)
        ),
        7 => format!(
            "kind = \"super_twisting\"\nlambda = {}\nk1 = {}\nk2 = {}",
            v(gain),
            v(gain * 3.0),
            v(gain * 2.0)
        ),
        _ => format!(
            "kind = \"pid_gravity\"\nkp = {}\nki = {}\nkv = {}\ni_max = {}",
            v(gain * 100.0),
            v(gain * 10.0),
            v(gain),
            v(gain * 5.0)
        ),
    };
    let step = fmath::powf(10.0, step_exp);
    format!(
        "duration_s = 0.05\n[robot]\nmodel = \"{model}\"\n[initial]\nq_deg = {qs}\n[reference]\nkind = \"setpoint\"\nq0_deg = {}\n\
         [controller]\n{controller}\n[integrator]\nstep_s = {step:e}\n[control]\nperiod_s = {:e}\ntorque_limit_nm = {}\n",
        v(10.0),
        step * f64::from(period_mult),
        if sat { "\"robot\"" } else { "[]" }
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, .. ProptestConfig::default() })]

    /// Any parameter set — inside the documented ranges or past them — either runs to a finite
    /// end or fails with a typed error; nothing panics or hangs.
    #[test]
    fn random_parameter_sets_never_panic(
        kind in 0usize..9,
        model in 0usize..3,
        q in (-720.0f64..720.0, -720.0f64..720.0),
        gain in prop_oneof![1e-6f64..1e-3, 1e-3f64..10.0, 10.0f64..2e4, Just(0.0), Just(-1.0)],
        step_exp in -6.0f64..-2.0,
        period_mult in prop_oneof![Just(0u32), 1u32..20],
        sat in any::<bool>(),
    ) {
        let text = scenario_text(kind, model, q, gain, step_exp, period_mult, sat);
        match Scenario::from_toml_str(&text) {
            Ok(sc) => {
                // A negative gain is out of range for every law: it never gets this far.
                prop_assert!(gain >= 0.0, "gain {gain} accepted:\n{text}");
                match Session::new(&sc) {
                    Ok(mut s) => match s.run_to_end() {
                        Ok(m) => {
                            prop_assert!(m.joints.iter().all(|j| j.effort_nm2_s.is_finite()));
                            let last = s.sample();
                            prop_assert!(last.is_ok());
                        }
                        Err(e) => prop_assert!(
                            e.to_string().contains("t = ") && e.time_s().is_finite(),
                            "a run's error says when: {e}"
                        ),
                    },
                    Err(e) => prop_assert!(!e.to_string().is_empty()),
                }
            }
            // Every refusal of these texts is a parameter out of its declared range or in
            // conflict with another: typed, naming the section and key.
            Err(e) => {
                let message = e.to_string();
                prop_assert!(
                    matches!(e, ConfigError::OutOfRange { .. } | ConfigError::Invalid { .. }),
                    "untyped refusal {e:?}\n{text}"
                );
                prop_assert!(
                    ["controller.", "integrator.", "control."]
                        .iter()
                        .any(|section| message.contains(section)),
                    "the refusal names no key: {message}\n{text}"
                );
            }
        }
    }
}
