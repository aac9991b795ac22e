//! Laws written as text (`kind = "custom"`, #29): the built-in laws typed in the law language
//! give the built-in runs bit for bit, their `V̇` is the closed form's, and every broken
//! `[controller]` is refused with the key, the line and the column.

use brazo_sim::presets::preset;
use brazo_sim::{Scenario, Session};

fn scenario(text: &str) -> Scenario {
    brazo_sim::load(text)
        .unwrap_or_else(|e| panic!("{e}"))
        .scenario
}

/// Runs `sc` for at most `seconds` and returns its rows' `(q, dq, tau, V, V̇)` bits, every
/// 50th step, and the metrics report's text.
fn run(sc: &Scenario, seconds: f64) -> (Vec<Vec<u64>>, String) {
    let mut sc = sc.clone();
    sc.duration_s = sc.duration_s.min(seconds);
    let mut s = Session::new(&sc).expect("builds");
    let mut rows = Vec::new();
    while s.steps_left() > 0 {
        let row = s.sample().expect("row");
        let mut bits: Vec<u64> = row
            .q
            .iter()
            .chain(&row.dq)
            .chain(&row.tau)
            .map(|x| x.to_bits())
            .collect();
        bits.extend(row.v.map(f64::to_bits));
        rows.push(bits);
        s.step_many(50.min(s.steps_left())).expect("steps");
    }
    let mut report = s.run_to_end().expect("ends");
    // What only a law with a sliding surface records (the built-in sliding law's reaching
    // time and S sign changes), and the V̇ counter, aside.
    for j in &mut report.joints {
        j.reaching_s = None;
        j.s_sign_changes_per_s = None;
    }
    report.vdot_positive_s = None;
    (rows, format!("{report:?}"))
}

#[test]
fn the_built_in_laws_written_as_text_run_bit_for_bit() {
    for (custom, built_in) in [
        ("custom_pd_gravity", "seed003_pd"),
        ("custom_computed_torque", "cicese2_computed_torque"),
        ("custom_sliding_sat", "seed000_sliding_sat"),
        ("custom_ctrl23", "seed000_table45_ctrl23"),
    ] {
        let a = scenario(preset(custom).expect("preset"));
        let b = scenario(preset(built_in).expect("preset"));
        let (rows_a, report_a) = run(&a, 3.0);
        let (rows_b, report_b) = run(&b, 3.0);
        assert!(rows_a.len() > 50, "{custom}: {} rows", rows_a.len());
        for (k, (ra, rb)) in rows_a.iter().zip(&rows_b).enumerate() {
            let n = rb.len().min(ra.len());
            assert_eq!(ra[..n], rb[..n], "{custom} against {built_in}: row {k}");
        }
        assert_eq!(report_a, report_b, "{custom}: the metrics");
    }
}

#[test]
fn v_dot_of_the_energy_function_is_minus_the_damping_along_the_run() {
    // Continuous control, no saturation, a set point: V̇ = −Σ (kv_i + B_i) q̇_i² exactly (B the
    // arm's viscous friction).
    let text = preset("custom_pd_gravity")
        .expect("preset")
        .replace("period_s = 2.5e-3", "period_s = 0.0")
        .replace("torque_limit_nm = \"robot\"", "torque_limit_nm = []");
    let sc = scenario(&text);
    let kv = [3.0 + 1.0, 8.0 + 2.288, 0.6 + 0.175];
    let mut s = Session::new(&sc).expect("builds");
    let mut checked = 0;
    while s.time_s() < 4.0 {
        let row = s.sample().expect("row");
        let want: f64 = -(0..3).map(|i| kv[i] * row.dq[i] * row.dq[i]).sum::<f64>();
        let got = row.vdot.expect("V̇");
        assert!(
            (got - want).abs() <= 1e-9 * (1.0 + want.abs()),
            "t = {}: V̇ = {got}, −Σ kv q̇² = {want}",
            row.t_s
        );
        checked += 1;
        s.step_many(100).expect("steps");
    }
    assert!(checked > 100);
}

#[test]
fn a_broken_law_is_refused_with_its_key_line_and_column() {
    let base = preset("custom_pd_gravity").expect("preset");
    for (from, to, words) in [
        (
            "tau = \"-kp*e - kv*de + g\"",
            "tau = \"-kp*e - kvv*de + g\"",
            "`controller.tau`: line 1, column 9: unknown name `kvv` (did you mean `kv`?)",
        ),
        (
            "tau = \"-kp*e - kv*de + g\"",
            "tau = \"-kp*e - kv*de + [1, 2]\"",
            "dimension mismatch: the sum of a 3-vector and a 2-vector",
        ),
        (
            "tau = \"-kp*e - kv*de + g\"",
            "tau = \"-kp*e +* g\"",
            "line 1, column 8: expected a number, a name",
        ),
        (
            "tau = \"-kp*e - kv*de + g\"\n",
            "",
            "needs its torque as text",
        ),
        (
            "v = \"0.5*dot(dq, M*dq) + 0.5*dot(e, kp*e)\"",
            "v = \"dot(g, dq)\"",
            "`controller.v`: line 1, column 1: V reads `g`",
        ),
        (
            "value = [12.0, 40.0, 3.0]",
            "value = [12.0, 40.0]",
            "`controller.param.kp`: 2 values",
        ),
        (
            "value = [12.0, 40.0, 3.0]",
            "value = [12.0, 4000.0, 3.0]",
            "4000 is outside [0, 1000]",
        ),
        ("kind = \"custom\"", "kind = \"pd_gravity\"", "controller"),
    ] {
        assert!(base.contains(from), "{from}");
        let text = base.replacen(from, to, 1);
        let err = match brazo_sim::load(&text) {
            Err(e) => e.to_string(),
            Ok(l) => Session::new(&l.scenario).expect_err(to).to_string(),
        };
        assert!(err.contains(words), "{to}: {err}");
    }
}

/// "Edit as text" (`Session::controller_as_text`) on every preset: the text builds, and its
/// run is the built-in law's — bit for bit for the laws whose text repeats their operations,
/// to 1e-9 rad for laws (19) and (21) (the text computes `sinh`/`cosh` and `ln cosh` apart);
/// the laws with a state of their own say why they have no text.
#[test]
fn every_built_in_law_edited_as_text_runs_as_itself() {
    let mut seen = std::collections::BTreeMap::<&str, usize>::new();
    for (name, text) in brazo_sim::presets::PRESETS {
        let sc = scenario(text);
        let kind = sc.controller.kind;
        if kind.key() == "custom" {
            continue;
        }
        let session = Session::new(&sc).expect("builds");
        let config = match session.controller_as_text() {
            Ok(c) => c,
            Err(why) => {
                assert!(
                    ["pid_gravity", "super_twisting"].contains(&kind.key())
                        || why.contains("off its diagonal"),
                    "{name}: {why}"
                );
                continue;
            }
        };
        *seen.entry(kind.key()).or_default() += 1;
        let mut as_text = sc.clone();
        as_text.controller = config;
        // The text reads back from its own file.
        let toml = as_text.to_toml_string().expect("writes");
        assert_eq!(scenario(&toml), as_text, "{name}: the file\n{toml}");
        let (a, _) = run(&sc, 2.0);
        let (b, _) = run(&as_text, 2.0);
        assert_eq!(a.len(), b.len(), "{name}");
        let exact = !["lyapunov_cosh", "lyapunov_logcosh"].contains(&kind.key());
        let n = sc.dof();
        for (k, (ra, rb)) in a.iter().zip(&b).enumerate() {
            // q, dq and tau (V is the text's own candidate).
            let m = 3 * n;
            if exact {
                assert_eq!(ra[..m], rb[..m], "{name}: row {k}");
            } else {
                for (x, y) in ra[..2 * n].iter().zip(&rb[..2 * n]) {
                    let (x, y) = (f64::from_bits(*x), f64::from_bits(*y));
                    assert!(
                        (x - y).abs() <= 1e-9 * (1.0 + x.abs()),
                        "{name}: row {k}: {x} against {y}"
                    );
                }
            }
        }
    }
    for key in [
        "pd_gravity",
        "computed_torque",
        "sliding",
        "lyapunov_quadratic",
        "lyapunov_cosh",
        "lyapunov_logcosh",
        "bounded_family",
    ] {
        assert!(
            seen.contains_key(key),
            "no preset of {key} was edited as text: {seen:?}"
        );
    }
}

/// A law written as text whose value stops being finite: the run stops at that time, on that
/// joint, and names the sub-expression that gave the NaN.
#[test]
fn a_nan_in_the_text_is_reported_with_its_time_joint_and_sub_expression() {
    let text = preset("custom_pd_gravity").expect("preset").replace(
        "tau = \"-kp*e - kv*de + g\"",
        "tau = \"-kp*e - kv*de + g + [0, 0.1*sqrt(0.2 - t), 0]\"",
    );
    let mut s = Session::new(&scenario(&text)).expect("builds");
    let e = s.run_to_end().expect_err("diverges").to_string();
    for words in [
        "joint 2 torque = NaN",
        "at t = 0.2",
        "line 1, column 29: `sqrt(0.2 - t), 0]`",
    ] {
        assert!(e.contains(words), "{words:?} not in: {e}");
    }
}
