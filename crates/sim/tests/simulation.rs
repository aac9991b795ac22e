//! The simulation loop: determinism, sampled control, saturation, live retuning, the
//! adaptive integrator, bounded traces, and every preset running at its default step.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] fns unwrap too

mod common;

use brazo_sim::control::{ControllerConfig, ControllerKind};
use brazo_sim::trace::TraceStore;
use brazo_sim::{presets, Sample, Scenario, Session};
use common::{planar2, run_samples as rows, scenario, session};

fn bits(s: &Sample) -> Vec<u64> {
    let mut v = vec![s.t_s.to_bits()];
    for x in [&s.q, &s.dq, &s.q_ref, &s.tau_cmd, &s.tau] {
        v.extend(x.iter().map(|f| f.to_bits()));
    }
    v.push(s.v.unwrap_or(f64::NAN).to_bits());
    v.push(s.vdot.unwrap_or(f64::NAN).to_bits());
    v
}

#[test]
fn same_scenario_twice_is_bit_identical() {
    for name in [
        "seed000_table45_sliding",
        "seed003_table2_tau_c",
        "feeding_circle",
    ] {
        let mut sc = scenario(presets::preset(name).unwrap());
        sc.duration_s = 1.0;
        let text = sc.to_toml_string().unwrap();
        let a: Vec<Vec<u64>> = rows(&text).iter().map(bits).collect();
        let b: Vec<Vec<u64>> = rows(&text).iter().map(bits).collect();
        assert_eq!(a, b, "{name}");
        // The serialised scenario reads back identically.
        assert_eq!(Scenario::from_toml_str(&text).unwrap(), sc);
    }
}

#[test]
fn every_preset_runs_to_the_end_at_its_default_step() {
    for (name, text) in presets::PRESETS {
        let sc = Scenario::from_toml_str(text).unwrap_or_else(|e| panic!("{name}: {e}"));
        let mut s = Session::new(&sc).unwrap_or_else(|e| panic!("{name}: {e}"));
        let m = s.run_to_end().unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            m.joints.iter().all(|j| j.effort_nm2_s.is_finite()),
            "{name}"
        );
        assert!((s.time_s() - sc.duration_s).abs() < 1e-9, "{name}");
    }
}

/// The `.toml` file names of an asset folder, sorted.
fn toml_files(folder: &str) -> Vec<String> {
    let dir = format!("{}/../../assets/{folder}", env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_asset_file_is_an_embedded_preset() {
    let embedded: Vec<&str> = presets::PRESETS.iter().map(|(n, _)| *n).collect();
    assert_eq!(
        toml_files("scenarios"),
        embedded,
        "regenerate crates/sim/src/presets.rs"
    );
    let files = toml_files("compare");
    let embedded: Vec<&str> = presets::COMPARE_PRESETS.iter().map(|(n, _)| *n).collect();
    assert_eq!(files, embedded, "regenerate crates/sim/src/presets.rs");
    assert!(files.iter().all(|f| f.contains("compare")));
}

#[test]
fn zero_order_hold_holds_the_torque_for_one_period() {
    let r = rows(&planar2(
        "kind = \"sliding\"\nswitch = \"sign\"",
        [30.0, -60.0],
        0.05,
        1e-4,
        1e-3,
    ));
    for chunk in r.chunks(10).filter(|c| c.len() == 10) {
        assert!(
            chunk.iter().all(|s| s.tau_cmd == chunk[0].tau_cmd),
            "torque changed inside a control period"
        );
    }
    // And it does change between periods.
    assert!(r
        .chunks(10)
        .zip(r.chunks(10).skip(1))
        .any(|(a, b)| a[0].tau_cmd != b[0].tau_cmd));
}

#[test]
fn saturation_limits_the_applied_torque_only() {
    let text = planar2(
        "kind = \"lyapunov_quadratic\"\nalpha = [0.3, 0.3]",
        [30.0, -60.0],
        0.05,
        1e-4,
        0.0,
    ) + "torque_limit_nm = [0.05, 0.02]\n"; // [control] is the last table
    let r = rows(&text);
    let mut clipped = 0;
    for s in &r {
        for (i, lim) in [0.05, 0.02].iter().enumerate() {
            assert_eq!(s.tau[i], s.tau_cmd[i].clamp(-lim, *lim));
            clipped += usize::from(s.tau_cmd[i].abs() > *lim);
        }
    }
    assert!(clipped > 0, "the test should exercise the limit");
}

/// The retune tests' scenario: sampled (1 ms) sliding mode with `sat`, k = 1.
fn retune_scenario() -> String {
    planar2(
        "kind = \"sliding\"\nk = [1.0, 1.0]\nswitch = \"sat\"\nphi = 0.5",
        [30.0, -60.0],
        1.0,
        1e-4,
        1e-3,
    )
}

/// The retune tests' new gains: k = 10.
fn retuned_gains() -> ControllerConfig {
    let mut cfg = ControllerConfig::new(ControllerKind::Sliding);
    cfg.set("k", vec![10.0, 10.0])
        .set("switch", "sat")
        .set("phi", 0.5);
    cfg
}

#[test]
fn live_retuning_takes_effect_at_the_next_control_sample() {
    let text = retune_scenario();
    let mut a = session(&text);
    let mut b = session(&text);
    for _ in 0..25 {
        a.step().unwrap();
        b.step().unwrap();
    }
    let cfg = retuned_gains();
    b.set_controller(&cfg).unwrap();
    // Steps 25..29 still run on the held old torque; the new law acts from step 30 (t = 3 ms).
    let mut ra = Vec::new();
    let mut rb = Vec::new();
    for _ in 0..20 {
        ra.push(a.step_sample().unwrap());
        rb.push(b.step_sample().unwrap());
    }
    for k in 0..5 {
        assert_eq!(
            bits(&ra[k]),
            bits(&rb[k]),
            "before the next sample nothing changes"
        );
    }
    assert_ne!(
        ra[5].tau_cmd, rb[5].tau_cmd,
        "at the next sample the new gain acts"
    );
    assert_eq!(b.retune_steps(), &[30]);
    assert_eq!(b.scenario().controller, cfg);
}

#[test]
fn dopri5_agrees_with_rk4_on_a_smooth_run() {
    let base = presets::preset("cicese2_computed_torque").unwrap();
    let mut sc = scenario(base);
    sc.duration_s = 2.0;
    sc.integrator.step_s = 1e-4;
    let mut rk = Session::new(&sc).unwrap();
    rk.run_to_end().unwrap();
    sc.integrator.kind = brazo_sim::scenario::IntegratorKind::Dopri5;
    sc.integrator.step_s = 1e-2;
    sc.integrator.rtol = Some(1e-10);
    sc.integrator.atol = Some(1e-12);
    let mut dp = Session::new(&sc).unwrap();
    dp.run_to_end().unwrap();
    let (a, b) = (rk.sample().unwrap(), dp.sample().unwrap());
    for i in 0..2 {
        assert!(
            (a.q[i] - b.q[i]).abs() < 1e-7,
            "joint {i}: rk4 {} dopri5 {}",
            a.q[i],
            b.q[i]
        );
    }
}

#[test]
fn trace_store_stays_bounded_and_keeps_the_whole_history() {
    let mut t = TraceStore::new(2, 1000);
    for k in 0..1_000_000u64 {
        assert!(t.push(&[k as f64, 0.0]));
    }
    assert!(t.len() <= 1000 && t.len() >= 500, "{}", t.len());
    let times: Vec<f64> = t.column(0).collect();
    assert_eq!(times[0], 0.0);
    assert!(*times.last().unwrap() > 990_000.0);
    let stride = t.stride() as f64;
    assert!(
        times.windows(2).all(|w| w[1] - w[0] == stride),
        "uniform spacing"
    );
    assert!(!t.push(&[1.0]), "a row of the wrong width is refused");
}

/// `Session::step_many(n)` is `n` calls of `step` bit for bit: every preset in uneven
/// chunks (its state, its metrics, and its error where it fails), a retune asked for between
/// chunks, and a run that diverges inside a chunk (same step, joint and quantity).
#[test]
fn step_many_is_n_steps_bit_for_bit() {
    let chunks = [1_u64, 7, 100, 3, 512, 29];
    let check = |name: &str, mut one: Session, mut many: Session, steps: u64| {
        let mut err_one = None;
        for _ in 0..steps {
            if let Err(e) = one.step() {
                err_one = Some(e.to_string());
                break;
            }
        }
        let mut err_many = None;
        let mut k = 0;
        for n in chunks.iter().cycle() {
            if k >= steps {
                break;
            }
            let n = (*n).min(steps - k);
            if let Err(e) = many.step_many(n) {
                err_many = Some(e.to_string());
                break;
            }
            k += n;
        }
        assert_eq!(err_one, err_many, "{name}: errors");
        assert_eq!(one.steps(), many.steps(), "{name}: steps");
        assert_eq!(
            bits(&one.sample().unwrap()),
            bits(&many.sample().unwrap()),
            "{name}: state"
        );
        assert_eq!(one.metrics(), many.metrics(), "{name}: metrics");
        err_one
    };
    for (name, text) in presets::PRESETS {
        let sc = scenario(text);
        let steps = sc.step_count().min(3000);
        check(
            name,
            Session::new(&sc).unwrap(),
            Session::new(&sc).unwrap(),
            steps,
        );
    }
    // With the metrics' time with V̇ > 0 counted (what comparisons, scans and the app show):
    // the free arm under the printed Coriolis matrix gains energy at times, so the count is
    // not zero, and step_many must record it as step does.
    let printed = presets::preset("seed000_printed_coriolis_free").unwrap();
    let tracked = || session(printed).with_lyapunov_metric();
    check("V̇ > 0 counted", tracked(), tracked(), 5000);
    let vdot = tracked().run_to_end().unwrap().vdot_positive_s;
    assert!(
        vdot.is_some_and(|s| s > 0.1),
        "the printed C shows V̇ > 0: {vdot:?}"
    );
    // A retune between chunks takes effect at the same sample.
    let text = retune_scenario();
    let (mut a, mut b) = (session(&text), session(&text));
    a.step_many(25).unwrap();
    for _ in 0..25 {
        b.step().unwrap();
    }
    let cfg = retuned_gains();
    a.set_controller(&cfg).unwrap();
    b.set_controller(&cfg).unwrap();
    a.step_many(40).unwrap();
    for _ in 0..40 {
        b.step().unwrap();
    }
    assert_eq!(a.retune_steps(), b.retune_steps());
    assert_eq!(bits(&a.sample().unwrap()), bits(&b.sample().unwrap()));
    // Law (23) at h = 1 ms diverges in a few ms (the stiff seed-000 arm).
    let stiff = planar2(
        "kind = \"lyapunov_quadratic\"",
        [30.0, -60.0],
        1.0,
        1e-3,
        0.0,
    );
    let err = check("stiff", session(&stiff), session(&stiff), 1000);
    assert!(
        err.is_some_and(|e| e.contains("diverged")),
        "the stiff run diverges"
    );
}
