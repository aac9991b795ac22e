//! The seeds' findings that Brazo states (`brazo tables`, the Seeds panel, the README), each
//! checked against the runs: a claim that is a number is computed here, not typed.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] fns unwrap too

use brazo_sim::control::{bounded_f, bounded_f_peak, Controller};
use brazo_sim::fmath;
use brazo_sim::linalg::Vector;
use brazo_sim::params::ParamValue;
use brazo_sim::robot::{Buap3, Robot};
use brazo_sim::seeds::{self, CellResult, Quantity, Run, Verdict};
use brazo_sim::{Scenario, Session};

fn preset(name: &'static str) -> Scenario {
    Run::plain(name).scenario().unwrap()
}

fn set(sc: &Scenario, key: &str, v: toml::Value) -> Scenario {
    brazo_sim::compare::set_key(sc, key, v).unwrap()
}

fn list(sc: &Scenario, key: &str) -> Vec<f64> {
    match sc.controller.params.get(key) {
        Some(ParamValue::List(v)) => v.clone(),
        other => panic!("{key}: {other:?}"),
    }
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |m, x| m.max(x.abs()))
}

#[test]
fn printed_21_is_the_gradient_law_at_half_alpha() {
    let printed = preset("seed000_table45_ctrl21");
    let alpha = list(&printed, "alpha");
    let half = toml::Value::Array(alpha.iter().map(|a| toml::Value::Float(a / 2.0)).collect());
    let gradient_half = set(
        &set(&printed, "controller.variant", "gradient".into()),
        "controller.alpha",
        half,
    );
    let gradient_full = set(&printed, "controller.variant", "gradient".into());
    let mut runs = [&printed, &gradient_half, &gradient_full].map(|sc| {
        let sc = set(sc, "duration_s", toml::Value::Float(60.0));
        Session::new(&sc).unwrap()
    });
    let mut errors = [Vec::new(), Vec::new(), Vec::new()];
    for (s, e) in runs.iter_mut().zip(errors.iter_mut()) {
        let mut next = 10.0;
        while !s.finished() {
            let x = s.step_sample().unwrap();
            if x.t_s >= next - 1e-9 {
                e.push(max_abs(&x.error()));
                next += 10.0;
            }
        }
    }
    let ends = runs.map(|s| s.sample().unwrap().q);
    // Bit-identical: the printed law is the gradient law at alpha/2.
    assert_eq!(ends[0], ends[1]);
    assert_eq!(errors[0], errors[1]);
    // Neither stalls: the error keeps falling, the printed law behind the gradient law.
    for e in [&errors[0], &errors[2]] {
        assert!(e.windows(2).all(|w| w[1] < w[0]), "{e:?}");
        assert!(e.len() >= 5, "{e:?}");
        assert!(
            e[4] < 0.75 * e[1],
            "still converging between 20 and 50 s: {e:?}"
        );
    }
    // Half the rate: the printed law at 2t is where the gradient law is at t.
    assert!(
        (errors[0][1] - errors[2][0]).abs() < 1e-3 * errors[2][0],
        "{errors:?}"
    );
    assert!(
        (errors[0][3] - errors[2][1]).abs() < 1e-3 * errors[2][1],
        "{errors:?}"
    );
}

#[test]
fn printed_coriolis_makes_the_free_arm_drift() {
    let printed = preset("seed000_printed_coriolis_free");
    let derived = set(&printed, "robot.coriolis", "derived".into());
    let drift = |sc: &Scenario| {
        let mut s = Session::new(sc).unwrap();
        let v0 = s.sample().unwrap().v.unwrap();
        let mut worst = 0.0_f64;
        let mut vdot_worst = 0.0_f64;
        while !s.finished() {
            let x = s.step_sample().unwrap();
            worst = worst.max((x.v.unwrap() - v0).abs() / v0);
            vdot_worst = vdot_worst.max(x.vdot.unwrap().abs());
        }
        (worst, vdot_worst)
    };
    let (p, p_rate) = drift(&printed);
    let (d, d_rate) = drift(&derived);
    assert!(
        d < 1e-9 && d_rate < 1e-9,
        "derived C: drift {d:e}, |Vdot| {d_rate:e}"
    );
    assert!(
        p > 1e-2 && p_rate > 1e-3,
        "printed C: drift {p:e}, |Vdot| {p_rate:e}"
    );
    // Only the seed-000 arm has a printed matrix.
    let cicese = preset("cicese2_computed_torque");
    let err = match brazo_sim::compare::set_key(&cicese, "robot.coriolis", "printed".into()) {
        Err(e) => e.to_string(),
        Ok(sc) => Session::new(&sc).unwrap_err().to_string(),
    };
    assert!(err.contains("coriolis"), "{err}");
    let err = brazo_sim::compare::set_key(&printed, "robot.coriolis", "christoffel".into())
        .unwrap_err()
        .to_string();
    assert!(err.contains("derived | printed"), "{err}");
}

#[test]
fn continuous_sign_reaching_uses_a_tolerance_that_scales_with_k_h() {
    let base = set(
        &preset("seed000_table2_sliding_k50"),
        "control.period_s",
        toml::Value::Float(0.0),
    );
    let scaled = Session::new(&base).unwrap().run_to_end().unwrap();
    let s0 = [std::f64::consts::PI + 0.2, std::f64::consts::PI - 0.2];
    for (j, m) in scaled.joints.iter().enumerate() {
        let t = m.reaching_s.expect("reached");
        let law = s0[j] / 50.0;
        assert!(
            (t - law).abs() < 0.02 * law,
            "joint {}: {t} vs {law}",
            j + 1
        );
    }
    let fixed = set(&base, "metrics.reach_tolerance", toml::Value::Float(1e-3));
    let m = Session::new(&fixed).unwrap().run_to_end().unwrap();
    assert!(
        m.joints.iter().all(|j| j.reaching_s.is_none()),
        "S rests near k h = 5e-3 without changing sign: a 1e-3 tolerance misses it"
    );
    // Retuning k live rescales the tolerance: k = 1 retuned to 50 at t = 0 reaches like k = 50.
    let k1 = set(&base, "controller.k", toml::Value::Float(1.0));
    let mut s = Session::new(&k1).unwrap();
    let mut config = k1.controller.clone();
    config.params.insert(
        "k".into(),
        brazo_sim::params::ParamValue::List(vec![50.0, 50.0]),
    );
    s.set_controller(&config).unwrap();
    let retuned = s.run_to_end().unwrap();
    for (j, m) in retuned.joints.iter().enumerate() {
        let law = s0[j] / 50.0;
        let t = m.reaching_s.expect("reached after the retune");
        assert!(
            (t - law).abs() < 0.02 * law,
            "joint {}: {t} vs {law}",
            j + 1
        );
    }
    // Sampled control keeps the fixed tolerance (S changes sign).
    let sampled = Session::new(&preset("seed000_table2_sliding_k50"))
        .unwrap()
        .run_to_end()
        .unwrap();
    assert!(sampled.joints.iter().all(|j| j.reaching_s.is_some()));
}

#[test]
fn strict_lyapunov_function_rises_at_rest_for_every_table2_case() {
    let cases = seeds::strict_vdot_at_rest().unwrap();
    assert_eq!(cases.len(), 5);
    for c in &cases {
        assert!(
            c.epsilon0_upper > 0.0 && c.epsilon0_upper.is_finite(),
            "{c:?}"
        );
        for v in c.vdot {
            assert!(v > 1e-3, "{}: Vdot(0) = {v}", c.label);
        }
    }
}

/// `V̇` at rest is `ρᵀ M⁻¹ K_p f(q̃) − ε0/(1+‖q̃‖) f(q̃)ᵀ K_p f(q̃)`, with `ρ` integrated here by
/// Simpson's rule: the `K_p` form, not the `K_v` of the printed (26).
#[test]
fn vdot_at_rest_is_the_kp_form_not_the_printed_kv() {
    let eps0 = 0.05;
    let base = preset("seed003_table2_tau_a");
    let sc = set(
        &set(&base, "controller.epsilon0", toml::Value::Float(eps0)),
        "control.torque_limit_nm",
        toml::Value::Array(Vec::new()),
    );
    let (law, robot) = seeds::bounded_law(&sc).unwrap();
    let s0 = Session::new(&sc).unwrap().sample().unwrap();
    let q = Vector::<3>::from_column_slice(&s0.q);
    let qt = Vector::<3>::from_fn(|i, _| s0.q_ref[i] - s0.q[i]);
    let m = robot.inertia(&q);
    let f = Vector::<3>::from_fn(|i, _| bounded_f(law.psi[i], qt[i]));
    let kp = Vector::<3>::from_fn(|i, _| law.kp(i, qt[i], 0.0));
    let kv = Vector::<3>::from_fn(|i, _| law.kv(i, qt[i], 0.0));
    // ρ_i = ∫_0^q̃i f(σ) ∂k_p(σ, q̇)/∂q̇ dσ at q̇ = 0, by Simpson with 2000 intervals.
    let shape = law.shape;
    let rho = Vector::<3>::from_fn(|i, _| {
        let n = 2000;
        let h = qt[i] / f64::from(n);
        let g = |s: f64| {
            let dz = 1e-6;
            let dk = (law.kp_hat[i] * fmath::cosh(shape.value(s + dz))
                - law.kp_hat[i] * fmath::cosh(shape.value(s - dz)))
                / (2.0 * dz);
            bounded_f(law.psi[i], s) * dk
        };
        let mut acc = g(0.0) + g(qt[i]);
        for k in 1..n {
            acc += g(f64::from(k) * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
        }
        acc * h / 3.0
    });
    let a = eps0 / (1.0 + qt.norm());
    let form = |k: &Vector<3>| {
        let kf = k.component_mul(&f);
        rho.dot(&(m.try_inverse().unwrap() * kf)) - a * f.dot(&kf)
    };
    let exact = s0.vdot.unwrap();
    let with_kp = form(&kp);
    let with_kv = form(&kv);
    assert!(
        (exact - with_kp).abs() < 1e-5 * exact.abs(),
        "exact {exact} vs K_p form {with_kp}"
    );
    assert!(
        (exact - with_kv).abs() > 0.05 * exact.abs(),
        "the printed K_v form {with_kv} should differ from {exact}"
    );
}

#[test]
fn law_23_has_no_minus_e_squared_term() {
    // ė(0) = 0 with e(0) ≠ 0: V̇ = −ėᵀė = 0, not ≤ −|e|² as seed 000's argument needs.
    let sc = set(
        &preset("seed000_table45_ctrl23"),
        "initial.dq_rad_s",
        toml::Value::Array(vec![0.2.into(), 0.2.into()]),
    );
    let s0 = Session::new(&sc).unwrap().sample().unwrap();
    let e2: f64 = s0.error().iter().map(|e| e * e).sum();
    let vdot = s0.vdot.unwrap();
    assert!(e2 > 0.1);
    assert!(
        vdot.abs() < 1e-12 && vdot > -e2,
        "Vdot = {vdot}, |e|^2 = {e2}"
    );
}

#[test]
fn bounded_f_is_not_monotone() {
    let (peak, at) = bounded_f_peak();
    assert!((peak - 0.6487).abs() < 5e-5, "{peak}");
    assert!((at - 1.735).abs() < 5e-3, "{at}");
    let half_pi = std::f64::consts::FRAC_PI_2;
    let limit = 1.0 / (1.0 + half_pi * half_pi).sqrt();
    assert!((bounded_f(1.0, 1e6) - limit).abs() < 1e-6);
    assert!((limit - 0.5370).abs() < 1e-4);
    assert!(bounded_f(1.0, 5.0) < peak - 0.05);
}

#[test]
fn damping_criterion_of_section_5a_cannot_hold() {
    let limits = Buap3::default().torque_limits();
    let mut smallest = f64::INFINITY;
    for (label, name) in seeds::TABLE2_CASES {
        let sc = preset(name);
        let (delta, gamma) = (list(&sc, "delta"), list(&sc, "gamma"));
        for i in 0..3 {
            let threshold = 1.3 * delta[i] * limits[i].sqrt();
            smallest = smallest.min(threshold);
            assert!(
                gamma[i] < 1.0 && gamma[i] < threshold,
                "{label} joint {}",
                i + 1
            );
        }
    }
    assert!(smallest > 5.0, "{smallest}");
}

#[test]
fn recommended_delta_presets_and_the_linearised_pd() {
    let limits = Buap3::default().torque_limits();
    for name in [
        "seed003_rule30_delta085_so_sub",
        "seed003_rule30_delta085_a",
        "seed003_rule30_delta085_b",
        "seed003_rule30_delta085_c",
    ] {
        let delta = list(&preset(name), "delta");
        for i in 0..3 {
            let want = 0.85 * limits[i].sqrt() / 2.0;
            assert!((delta[i] - want).abs() < 1e-9, "{name} joint {}", i + 1);
        }
        let s = Session::new(&preset(name)).unwrap();
        assert!(
            !s.warnings().iter().any(|w| w.contains("rule (30)")),
            "{name}: {:?}",
            s.warnings()
        );
    }
    // The PD preset's gains are tau_so's at the origin: kp = kp_hat psi, kv = kv_hat psi.
    let (so, _) = seeds::bounded_law(&preset("seed003_table2_tau_so")).unwrap();
    let pd = preset("seed003_pd_linearised_so");
    let (kp, kv) = (list(&pd, "kp"), list(&pd, "kv"));
    for i in 0..3 {
        // d/dq~ of k_p(q~, 0) f(q~) at 0, by central differences.
        let d = 1e-6;
        let slope = |k: &dyn Fn(f64) -> f64| {
            (k(d) * bounded_f(so.psi[i], d) - k(-d) * bounded_f(so.psi[i], -d)) / (2.0 * d)
        };
        let kp_lin = slope(&|x| so.kp(i, x, 0.0));
        let kv_lin = slope(&|x| so.kv(i, x, 0.0));
        assert!(
            (kp[i] - kp_lin).abs() < 1e-6 * kp_lin,
            "kp{}: {} vs {kp_lin}",
            i + 1,
            kp[i]
        );
        assert!(
            (kv[i] - kv_lin).abs() < 1e-6 * kv_lin,
            "kv{}: {} vs {kv_lin}",
            i + 1,
            kv[i]
        );
    }
    let _ = Controller::<3>::BoundedFamily(so);
}

fn cells() -> Vec<CellResult> {
    let specs = seeds::specs();
    let reports = seeds::run_all(&specs);
    seeds::cells(specs, &reports).unwrap()
}

fn cell<'a>(cells: &'a [CellResult], table: &str, row: &str, column: &str) -> &'a CellResult {
    cells
        .iter()
        .find(|c| c.spec.table == table && c.spec.row == row && c.spec.column == column)
        .unwrap_or_else(|| panic!("{table} / {row} / {column}"))
}

/// What the findings say about each table holds for the computed cells.
#[test]
fn table_findings_hold_for_the_computed_cells() {
    let cells = cells();
    // Table 1: the held-torque model T·τ(0)² explains (19) at every alpha and (21), (23) at
    // alpha = 2.9 and 29 (seed / model within 0.75–1.35); not (21), (23) at 0.29.
    for c in cells.iter().filter(|c| {
        c.spec.table == seeds::T1 && matches!(c.spec.quantity, Quantity::HeldStartEffort { .. })
    }) {
        let ratio = c.seed_value().unwrap() / c.ours.unwrap();
        let fits = c.spec.row.starts_with("(19)") || !c.spec.row.ends_with("0.29");
        if fits {
            assert!((0.75..1.35).contains(&ratio), "{}: {ratio}", c.spec.row);
        } else {
            assert!(!(0.75..1.35).contains(&ratio), "{}: {ratio}", c.spec.row);
        }
    }
    // Table 2: the reaching columns are swapped for k = 1 and 3 only.
    for (k, swapped) in [("1", true), ("3", true), ("10", false), ("50", false)] {
        let row = format!("k = {k}");
        let a = cell(&cells, seeds::T2, &row, "t_r1 (s)");
        let b = cell(&cells, seeds::T2, &row, "t_r2 (s)");
        let (s1, s2) = (a.seed_value().unwrap(), b.seed_value().unwrap());
        let (o1, o2) = (a.ours.unwrap(), b.ours.unwrap());
        if k == "10" {
            assert_eq!(s1, s2);
        } else {
            assert_eq!((s1 < s2) != (o1 < o2), swapped, "k = {k}");
        }
    }
    // Table 3: 0.05 rad reproduces the times; the caption's 0.05 deg gives 1.4–2.0x.
    for c in cells
        .iter()
        .filter(|c| c.spec.table == seeds::T3 && c.spec.column.starts_with("t_"))
    {
        let (Some(o), Some(s)) = (c.ours, c.seed_value()) else {
            continue;
        };
        if c.spec.column.contains("0.05 rad") {
            assert!(
                (o / s - 1.0).abs() < 0.1,
                "{} {}: {o} vs {s}",
                c.spec.row,
                c.spec.column
            );
        } else if c.spec.column.contains("0.05 deg") {
            assert!(
                (1.4..2.0).contains(&(o / s)),
                "{} {}: {o} vs {s}",
                c.spec.row,
                c.spec.column
            );
        }
    }
    // Table 5: the Lyapunov laws agree; the sliding law's t_1 does not.
    assert_eq!(
        cell(&cells, seeds::T5, "(19)", "t_1 (s)").verdict,
        Verdict::Agrees
    );
    assert_eq!(
        cell(&cells, seeds::T5, "(23)", "t_1 (s)").verdict,
        Verdict::Agrees
    );
    assert_eq!(
        cell(&cells, seeds::T5, "sliding (49)", "t_1 (s)").verdict,
        Verdict::Differs
    );
    assert_eq!(
        cell(&cells, seeds::T5, "sliding (49)", "t_2 (s)").verdict,
        Verdict::Agrees
    );
    // Seed 003: the preset PD beats some bounded cases, so the seed's ranking is not reproduced.
    let l2 = |row: &str| cell(&cells, seeds::L2, row, "L2[q~] (deg)").ours.unwrap();
    let pd = l2("PD (preset gains)");
    let beaten = ["tau_so", "tau_sub", "tau_a", "tau_b", "tau_c"]
        .iter()
        .filter(|r| l2(r) > pd)
        .count();
    assert!(beaten >= 1, "PD {pd}");
    // Every finding is stated, with numbers in it.
    let findings = seeds::findings(&cells);
    for t in [
        seeds::T1,
        seeds::T2,
        seeds::T3,
        seeds::T4,
        seeds::T5,
        seeds::L2,
        seeds::RULE30,
    ] {
        let f = findings.iter().find(|f| f.topic == t).unwrap();
        assert!(f.text.chars().any(|c| c.is_ascii_digit()), "{t}");
    }
}

#[test]
fn verdicts_follow_the_printed_precision() {
    use brazo_sim::seeds::judge;
    // 3.37 against 3.04: 11 % is a difference.
    assert_eq!(judge(Some("3.04"), Some(3.37)), Verdict::Differs);
    assert_eq!(judge(Some("3.04"), Some(3.10)), Verdict::Agrees);
    assert_eq!(judge(Some("3.04"), Some(3.25)), Verdict::Close);
    // Half a unit of the last printed digit: 0.3 covers 0.25–0.35.
    assert_eq!(judge(Some("0.3"), Some(0.334)), Verdict::Agrees);
    assert_eq!(judge(Some("0.3"), Some(0.36)), Verdict::Differs);
    assert_eq!(judge(Some("1.6e4"), Some(1.64e4)), Verdict::Agrees);
    assert_eq!(judge(Some("80 to 85"), Some(83.0)), Verdict::Agrees);
    assert_eq!(judge(Some("80 to 85"), Some(60.0)), Verdict::Differs);
    assert_eq!(judge(Some("<= 100"), Some(99.0)), Verdict::Agrees);
    assert_eq!(judge(Some("-"), None), Verdict::Agrees);
    assert_eq!(judge(Some("-"), Some(1.0)), Verdict::Differs);
    assert_eq!(judge(None, Some(1.0)), Verdict::BrazoOnly);
}

#[test]
fn every_item_loads_what_it_names() {
    for item in seeds::ITEMS {
        match item.load {
            // A scenario item names a scenario that loads; a comparison item a comparison.
            seeds::Load::Scenario(p) => assert!(
                brazo_sim::presets::preset(p).is_some_and(|t| brazo_sim::load(t).is_ok()),
                "{} {}: {p}",
                item.seed,
                item.name
            ),
            seeds::Load::Compare(p) => assert!(
                brazo_sim::presets::preset(p).is_some_and(brazo_sim::compare::is_comparison),
                "{} {}: {p}",
                item.seed,
                item.name
            ),
            seeds::Load::Functions | seeds::Load::Nothing => {}
        }
        if let Some((table, row)) = item.cells {
            assert!(
                seeds::specs()
                    .iter()
                    .any(|c| c.table == table && c.row.starts_with(row)),
                "{}: no cells",
                item.name
            );
        }
    }
    // Every table of both seeds is listed.
    for t in [
        "Table 1",
        "Table 2",
        "Table 3",
        "Tables 4-5",
        "Table 5",
        "Table II",
        "Table I",
    ] {
        assert!(seeds::ITEMS.iter().any(|i| i.name.contains(t)), "{t}");
    }
    for n in 1..=36 {
        let listed = seeds::ITEMS
            .iter()
            .any(|i| i.seed == "000" && figure_numbers(i.name).contains(&n));
        assert!(listed, "seed 000 Figure {n} is not listed");
    }
}

/// "Figures 5, 8, 11" → [5, 8, 11]; "Figures 17-19" → [17, 18, 19].
fn figure_numbers(name: &str) -> Vec<u32> {
    let Some(rest) = name
        .strip_prefix("Figures ")
        .or_else(|| name.strip_prefix("Figure "))
    else {
        return Vec::new();
    };
    let rest = rest.split(',').collect::<Vec<_>>();
    let mut out = Vec::new();
    for part in rest {
        let part = part.trim();
        let part = part.split_whitespace().next().unwrap_or("");
        if let Some((a, b)) = part.split_once('-') {
            if let (Ok(a), Ok(b)) = (a.parse::<u32>(), b.parse::<u32>()) {
                out.extend(a..=b);
            }
        } else if let Ok(n) = part.parse() {
            out.push(n);
        }
    }
    out
}

/// The Figures 1-2 panel and the (29) constants read the scenario's own arm: overridden motor
/// limits change rule (30)'s ω (the default arm would ignore them).
#[test]
fn bounded_law_reads_the_scenarios_robot_overrides() {
    let base = preset("seed003_table2_tau_so");
    let (_, robot) = seeds::bounded_law(&base).unwrap();
    assert_eq!(robot.torque_limits(), Buap3::default().torque_limits());
    let limits = toml::Value::Array(vec![
        toml::Value::Float(30.0),
        toml::Value::Float(60.0),
        toml::Value::Float(9.0),
    ]);
    let sc = set(&base, "robot.torque_limit_nm", limits);
    let (_, robot) = seeds::bounded_law(&sc).unwrap();
    assert_eq!(robot.torque_limits().as_slice(), &[30.0, 60.0, 9.0]);
    assert!(seeds::bounded_law(&preset("seed000_table45_ctrl19")).is_err());
}
