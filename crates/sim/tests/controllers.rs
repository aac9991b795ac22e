//! Controllers: V̇ is the exact derivative of V along the closed loop, the seed-000 nominal
//! identities, the reaching-time law, chattering, convergence claims of both seeds.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] fns unwrap too

mod common;

use brazo_sim::control::{
    bounded_f, bounded_f_derivative, ControllerConfig, ControllerKind, TuningRule,
};
use brazo_sim::fmath;
use brazo_sim::linalg::Vector;
use brazo_sim::Sample;
use common::{planar2, run_samples, session};

/// Central finite difference of V against the reported V̇ at every interior sample after
/// the first 20 ms (the seed-000 arm's fast pole, ~1e4 1/s, makes a finite difference at
/// h = 0.1 ms meaningless during the initial transient).
fn assert_vdot_is_derivative(samples: &[Sample], rel_tol: f64, what: &str) {
    let h = samples[1].t_s - samples[0].t_s;
    let mut worst: f64 = 0.0;
    let samples: Vec<&Sample> = samples.iter().filter(|s| s.t_s >= 0.02).collect();
    let scale = samples
        .iter()
        .filter_map(|s| s.vdot)
        .map(f64::abs)
        .fold(0.0, f64::max)
        .max(1e-12);
    for w in samples.windows(3) {
        let (a, b, c) = (&w[0], &w[1], &w[2]);
        let fd = (c.v.unwrap() - a.v.unwrap()) / (2.0 * h);
        worst = worst.max((fd - b.vdot.unwrap()).abs() / scale);
    }
    assert!(
        worst < rel_tol,
        "{what}: max |dV/dt (finite diff) − V̇| / max|V̇| = {worst:e}"
    );
}

#[test]
fn vdot_is_the_derivative_of_v_for_every_law() {
    let laws = [
        "kind = \"lyapunov_cosh\"\nalpha = [0.3, 0.3]",
        "kind = \"lyapunov_logcosh\"\nalpha = [0.3, 0.3]\nvariant = \"printed\"",
        "kind = \"lyapunov_logcosh\"\nalpha = [0.3, 0.3]\nvariant = \"gradient\"",
        "kind = \"lyapunov_quadratic\"\nalpha = [[0.3, 0.1], [0.1, 0.4]]",
        "kind = \"sliding\"\nlambda = [1.0, 2.0]\nk = [1.0, 1.0]\nswitch = \"tanh\"\nphi = 0.1",
        "kind = \"computed_torque\"\nkp = [25.0, 25.0]\nkv = [10.0, 10.0]",
        "kind = \"pd_gravity\"\nkp = [0.5, 0.5]\nkv = [0.05, 0.05]",
    ];
    for law in laws {
        let samples = run_samples(&planar2(law, [30.0, -60.0], 0.5, 1e-4, 0.0));
        assert_vdot_is_derivative(&samples, 1e-5, law);
    }
    // Seed 003 family with the strict Lyapunov function (ε0 > 0), saturated torques and friction.
    for eps in ["0.0", "0.2"] {
        let text = format!(
            "duration_s = 0.5\n[robot]\nmodel = \"buap3\"\n[initial]\nq_deg = [10.0, -20.0, 5.0]\n[reference]\nkind = \"setpoint\"\n\
             q0_deg = [45.0, 45.0, 90.0]\n[controller]\nkind = \"bounded_family\"\nshape = \"atan\"\npsi = [2.0, 2.0, 2.0]\n\
             delta = [1.5, 3.0, 0.9]\ngamma = [0.5, 0.5, 0.5]\nepsilon0 = {eps}\n[integrator]\nstep_s = 1e-4\n[control]\ntorque_limit_nm = \"robot\"\n"
        );
        let samples = run_samples(&text);
        assert_vdot_is_derivative(&samples, 1e-5, &format!("bounded family eps0 = {eps}"));
        // V falls along the run. (V̇ itself is not sign-definite here: the torques saturate, and
        // the ∂/∂q̇ integral term ρᵀq̈ of (25) has no sign; the seed's bound (27) assumes neither.)
        assert!(samples.last().unwrap().v.unwrap() < samples[0].v.unwrap());
    }
}

fn error_rate_sq(s: &Sample) -> f64 {
    s.error_rate().iter().map(|v| v * v).sum()
}

#[test]
fn nominal_lyapunov_laws_give_vdot_minus_edot_squared() {
    for law in [
        "kind = \"lyapunov_cosh\"\nalpha = [0.3, 0.3]",
        "kind = \"lyapunov_quadratic\"\nalpha = [0.3, 0.3]",
        "kind = \"lyapunov_logcosh\"\nalpha = [0.3, 0.3]\nvariant = \"gradient\"",
    ] {
        for s in run_samples(&planar2(law, [-180.0, 180.0], 0.2, 1e-4, 0.0)) {
            let target = -error_rate_sq(&s);
            assert!(
                (s.vdot.unwrap() - target).abs() <= 1e-9 * (1.0 + target.abs()),
                "{law}: V̇ = {} vs −ėᵀė = {target}",
                s.vdot.unwrap()
            );
        }
    }
    // The printed (21) lacks the factor 2 of ∇V: V̇ ≠ −ėᵀė, and V grows at times.
    let samples = run_samples(&planar2(
        "kind = \"lyapunov_logcosh\"\nalpha = [0.3, 0.3]\nvariant = \"printed\"",
        [-180.0, 180.0],
        0.2,
        1e-4,
        0.0,
    ));
    let worst = samples
        .iter()
        .map(|s| (s.vdot.unwrap() + error_rate_sq(s)).abs())
        .fold(0.0, f64::max);
    assert!(
        worst > 1e-3,
        "printed (21) should not give V̇ = −ėᵀė (worst gap {worst:e})"
    );
}

#[test]
fn sliding_mode_reaches_at_s0_over_k_then_decays_at_lambda() {
    for k in [1.0, 3.0, 10.0] {
        let law =
            format!("kind = \"sliding\"\nlambda = [1.0, 1.0]\nk = [{k}, {k}]\nswitch = \"sign\"");
        let mut s = session(&planar2(&law, [-180.0, 180.0], 6.0, 1e-4, 0.0));
        let first = s.sample().unwrap();
        let s0 = first.surface.clone().unwrap();
        let m = s.run_to_end().unwrap();
        for i in 0..2 {
            let predicted = s0[i].abs() / k;
            let got = m.joints[i].reaching_s.unwrap();
            assert!(
                (got - predicted).abs() < 0.01 * predicted + 2e-4,
                "k = {k}, joint {i}: t_r = {got}, |S(0)|/k = {predicted}"
            );
        }
    }
    // After reaching, e decays as exp(−λ t) (seed eq. (51)).
    let lam = 1.5;
    let samples = run_samples(&planar2(&format!("kind = \"sliding\"\nlambda = [{lam}, {lam}]\nk = [10.0, 10.0]\nswitch = \"sat\"\nphi = 1e-3"), [-60.0, 60.0], 5.0, 1e-4, 0.0));
    let at = |t: f64| samples.iter().find(|s| s.t_s >= t).unwrap().error();
    let (e2, e4) = (at(2.0), at(4.0));
    for i in 0..2 {
        let rate = fmath::ln(e2[i] / e4[i]) / 2.0;
        assert!(
            (rate - lam).abs() < 0.02 * lam,
            "joint {i}: decay rate {rate} vs lambda {lam}"
        );
    }
}

#[test]
fn sign_law_chatters_under_sampling_and_boundary_layers_smooth_it() {
    let run = |switch: &str| {
        let law = format!("kind = \"sliding\"\nlambda = [1.0, 1.0]\nk = [1.0, 1.0]\nswitch = \"{switch}\"\nphi = 0.05");
        session(&planar2(&law, [30.0, -60.0], 10.0, 1e-4, 1e-3))
            .run_to_end()
            .unwrap()
    };
    let sign = run("sign");
    let sat = run("sat");
    let tanh = run("tanh");
    for i in 0..2 {
        let flips = sign.joints[i].s_sign_changes_per_s.unwrap();
        assert!(
            flips > 100.0,
            "sign at Ts = 1 ms must zig-zag across S = 0: {flips} flips/s"
        );
        for smooth in [&sat, &tanh] {
            assert!(smooth.joints[i].s_sign_changes_per_s.unwrap() < 2.0);
            assert!(
                smooth.joints[i].tau_variation_nm_per_s
                    < 0.2 * sign.joints[i].tau_variation_nm_per_s
            );
        }
    }
}

#[test]
fn seed000_convergence_claims() {
    // Laws (19), (23) and sliding mode converge from [30, -60] deg (seed Tables 4-5, fig. 34-35).
    for law in [
        "kind = \"lyapunov_cosh\"\nalpha = [0.3, 0.3]",
        "kind = \"lyapunov_quadratic\"\nalpha = [0.3, 0.3]",
        "kind = \"sliding\"\nlambda = [1.0, 1.0]\nk = [1.0, 1.0]\nswitch = \"sign\"",
    ] {
        let m = session(&planar2(law, [30.0, -60.0], 20.0, 1e-4, 0.0))
            .run_to_end()
            .unwrap();
        for j in &m.joints {
            assert!(
                j.final_error_rad < 0.02 && j.settling_s.is_some(),
                "{law}: {j:?}"
            );
        }
    }
    // Law (19) converges even from [-180, 180] deg (seed section 5.1).
    let m = session(&planar2(
        "kind = \"lyapunov_cosh\"\nalpha = [0.3, 0.3]",
        [-180.0, 180.0],
        20.0,
        1e-4,
        0.0,
    ))
    .run_to_end()
    .unwrap();
    assert!(m.joints.iter().all(|j| j.final_error_rad < 0.05));
    // The printed law (21) is slow, not stalled: still far from zero at 20 s (it is the
    // gradient law at alpha/2 with a cubic feedback near 0; tests/seed_findings.rs).
    let printed = session(&planar2(
        "kind = \"lyapunov_logcosh\"\nalpha = [0.3, 0.3]\nvariant = \"printed\"",
        [30.0, -60.0],
        20.0,
        1e-4,
        0.0,
    ))
    .run_to_end()
    .unwrap();
    assert!(
        printed.joints.iter().any(|j| j.final_error_rad > 0.1),
        "printed (21) should still be far from zero at 20 s: {printed:?}"
    );
}

#[test]
fn seed003_family_regulates_every_table2_case_within_limits() {
    for name in [
        "seed003_table2_tau_so",
        "seed003_table2_tau_sub",
        "seed003_table2_tau_a",
        "seed003_table2_tau_b",
        "seed003_table2_tau_c",
        "seed003_pd",
    ] {
        let text = brazo_sim::presets::preset(name).unwrap();
        let mut s = session(text);
        let m = s.run_to_end().unwrap();
        for (i, j) in m.joints.iter().enumerate() {
            assert!(
                j.final_error_rad < 0.02,
                "{name} joint {}: final error {}",
                i + 1,
                j.final_error_rad
            );
            let limit = s.robot_torque_limits()[i];
            assert!(
                j.peak_tau_nm <= limit + 1e-12,
                "{name}: applied torque above the motor limit"
            );
        }
    }
}

#[test]
fn bounded_function_and_tuning_rule() {
    // f is odd, bounded by about 0.65, and f' matches finite differences.
    for psi in [1.0, 2.0, 5.0] {
        for k in -400..=400 {
            let x = f64::from(k) * 0.02;
            let f = bounded_f(psi, x);
            assert!((f + bounded_f(psi, -x)).abs() < 1e-15);
            assert!(f.abs() < 0.65);
            let fd = (bounded_f(psi, x + 1e-6) - bounded_f(psi, x - 1e-6)) / 2e-6;
            assert!((fd - bounded_f_derivative(psi, x)).abs() < 1e-7 * (1.0 + fd.abs()));
        }
    }
    let rule = TuningRule {
        delta: vec![1.0, 3.0],
        gamma: vec![0.8, 1.2],
        torque_max_nm: vec![16.0, 50.0],
    };
    let (kp, kv, warnings) = rule.gains();
    assert_eq!(kp[0], 8.0); // 2 δ √τmax = 2·1·4
    assert_eq!(kv[0], 0.8 * 9.0); // γ (2 δ √τmax + 1)
                                  // Joint 2: δ = 3 < ω = √50/2 = 3.54 is fine, γ = 1.2 is not.
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(warnings[0].contains("gamma"));
    // Table II's τ_so uses δ = 3 for every joint: outside (0, ω) for the 15 and 5 N m motors.
    let mut cfg = ControllerConfig::new(ControllerKind::BoundedFamily);
    cfg.set("delta", vec![3.0, 3.0, 3.0]);
    cfg.set("gamma", vec![0.8, 0.8, 0.8]);
    let built = cfg.build::<3>(&Vector::<3>::new(15.0, 50.0, 5.0)).unwrap();
    assert_eq!(
        built
            .warnings
            .iter()
            .filter(|w| w.contains("delta = 3"))
            .count(),
        2,
        "{:?}",
        built.warnings
    );
}

#[test]
fn controller_parameters_are_range_checked() {
    let limits = Vector::<2>::new(1.0, 1.0);
    let mut cfg = ControllerConfig::new(ControllerKind::Sliding);
    cfg.set("k", vec![-1.0, 1.0]);
    let err = cfg.build::<2>(&limits).unwrap_err().to_string();
    assert!(
        err.contains("controller.k") && err.contains("out of range"),
        "{err}"
    );
    let mut cfg = ControllerConfig::new(ControllerKind::LyapunovCosh);
    cfg.set("alpha", vec![vec![1.0, 2.0], vec![2.0, 1.0]]);
    let err = cfg.build::<2>(&limits).unwrap_err().to_string();
    assert!(err.contains("positive definite"), "{err}");
    cfg.set("alpha", vec![vec![1.0, 0.2], vec![0.0, 1.0]]);
    assert!(cfg
        .build::<2>(&limits)
        .unwrap_err()
        .to_string()
        .contains("symmetric"));
    let mut cfg = ControllerConfig::new(ControllerKind::PdGravity);
    cfg.set("lambda", vec![1.0, 1.0]);
    assert!(cfg
        .build::<2>(&limits)
        .unwrap_err()
        .to_string()
        .contains("does not apply"));
}

/// The registry: every law's key, label and parameter keys are its own, its kind reads back
/// from its key, and every law builds from its declared defaults on every arm and runs (a law
/// written as text from the app's starter text).
#[test]
fn every_registered_law_builds_from_its_defaults_and_runs_on_every_arm() {
    let mut keys: Vec<&str> = ControllerKind::ALL.iter().map(|k| k.key()).collect();
    keys.sort_unstable();
    keys.dedup();
    assert_eq!(keys.len(), ControllerKind::ALL.len(), "duplicate law keys");
    for kind in ControllerKind::ALL {
        assert_eq!(ControllerKind::from_key(kind.key()), Some(kind));
        let mut params: Vec<&str> = kind.params().iter().map(|p| p.key).collect();
        params.sort_unstable();
        params.dedup();
        assert_eq!(
            params.len(),
            kind.params().len(),
            "{}: a key declared twice",
            kind.key()
        );
        if let Some(key) = kind.spec().surface_slope {
            assert!(
                kind.params().iter().any(|p| p.key == key),
                "{}: {key}",
                kind.key()
            );
        }
        for (model, q) in [
            ("planar2", "[30.0, -60.0]"),
            ("cicese2", "[10.0, 20.0]"),
            ("buap3", "[10.0, 20.0, 30.0]"),
        ] {
            // A law written as text has no default text: the app's starter (PD + gravity).
            let text_law = if kind == ControllerKind::Custom {
                "tau = \"-kp*e - kv*de + g\"\n[controller.param.kp]\nvalue = 10.0\n\
                 [controller.param.kv]\nvalue = 2.0\n"
            } else {
                ""
            };
            let text = format!(
                "duration_s = 0.05\n[robot]\nmodel = \"{model}\"\n[initial]\nq_deg = {q}\n[reference]\nkind = \"setpoint\"\n\
                 [controller]\nkind = \"{}\"\n{text_law}[integrator]\nstep_s = 1e-5\n",
                kind.key()
            );
            let mut s = session(&text);
            let m = s
                .run_to_end()
                .unwrap_or_else(|e| panic!("{} on {model}: {e}", kind.key()));
            assert!(
                m.joints.iter().all(|j| j.effort_nm2_s.is_finite()),
                "{} on {model}",
                kind.key()
            );
        }
    }
    // An unknown law names every known one.
    let e = brazo_sim::load(&planar2("kind = \"pid\"", [0.0, 0.0], 1.0, 1e-4, 0.0))
        .err()
        .unwrap()
        .to_string();
    for kind in ControllerKind::ALL {
        assert!(e.contains(kind.key()), "{e}");
    }
}

/// Super-twisting on seed 000's surface: with the model exact and control in every stage,
/// Moreno and Osorio's `V` never grows (`V̇ = −ζᵀQζ / |S|^½ ≤ 0`), `S` reaches zero in finite
/// time, and then `e` decays as `exp(−λt)`.
#[test]
fn super_twisting_vdot_is_never_positive_and_s_reaches_zero_in_finite_time() {
    let law = "kind = \"super_twisting\"\nlambda = [1.0, 1.0]\nk1 = [1.5, 1.5]\nk2 = [1.1, 1.1]";
    let samples = run_samples(&planar2(law, [30.0, -60.0], 6.0, 1e-4, 0.0));
    let scale = samples[0].v.unwrap();
    for s in &samples {
        let vdot = s.vdot.unwrap();
        assert!(vdot <= 1e-9 * scale, "t = {}: V̇ = {vdot}", s.t_s);
    }
    let reached = samples
        .iter()
        .find(|s| s.surface.as_ref().unwrap().iter().all(|v| v.abs() < 1e-6))
        .map(|s| s.t_s)
        .expect("S reaches zero");
    assert!(reached < 4.0, "S reached zero only at {reached} s");
    // On the surface: ė = −λe, e(t) = e(t_r) exp(−λ (t − t_r)).
    let at = |t: f64| samples.iter().find(|s| s.t_s >= t).unwrap();
    let (a, b) = (at(reached + 0.5), at(reached + 1.5));
    for i in 0..2 {
        let ratio = b.error()[i] / a.error()[i];
        assert!(
            (ratio - fmath::exp(-1.0)).abs() < 1e-3,
            "joint {i}: {ratio}"
        );
    }
}

/// The chattering comparison of seed 000's conclusions, with super-twisting beside sign, sat
/// and tanh under the same 1 ms hold: its torque is continuous (its variation a small part of
/// sign's), and its surface stays closer to zero than sign's chattering band.
#[test]
fn super_twisting_removes_the_chattering_of_sign() {
    let run = |law: &str| {
        session(&planar2(law, [30.0, -60.0], 10.0, 1e-4, 1e-3))
            .run_to_end()
            .unwrap()
    };
    let sign = run("kind = \"sliding\"\nlambda = [1.0, 1.0]\nk = [1.0, 1.0]\nswitch = \"sign\"");
    let st =
        run("kind = \"super_twisting\"\nlambda = [1.0, 1.0]\nk1 = [1.5, 1.5]\nk2 = [1.1, 1.1]");
    for i in 0..2 {
        let (a, b) = (&st.joints[i], &sign.joints[i]);
        assert!(
            a.tau_variation_nm_per_s < 0.05 * b.tau_variation_nm_per_s,
            "joint {i}: τ variation {} against sign's {}",
            a.tau_variation_nm_per_s,
            b.tau_variation_nm_per_s
        );
        assert!(a.settling_s.is_some(), "joint {i} settles");
        eprintln!(
            "joint {i}: S sign changes/s super-twisting {:?} sign {:?}; τ variation {} against {}",
            a.s_sign_changes_per_s,
            b.s_sign_changes_per_s,
            a.tau_variation_nm_per_s,
            b.tau_variation_nm_per_s
        );
    }
}

/// PID + gravity against PD + gravity on seed 003's arm with a payload the model does not
/// know: PD settles with a constant error, the integral removes it, and the integral term
/// never passes its clamp.
#[test]
fn pid_gravity_removes_the_error_pd_leaves_under_an_unmodelled_payload() {
    let text = brazo_sim::presets::preset("seed003_pid_payload").unwrap();
    let pid = run_samples(text);
    let pd = run_samples(&text.replace("ki = [4.0, 40.0, 3.0]", "ki = [0.0, 0.0, 0.0]"));
    let (pid_end, pd_end) = (pid.last().unwrap(), pd.last().unwrap());
    let err = |s: &Sample| s.error().iter().map(|v| v.abs()).fold(0.0, f64::max);
    assert!(
        err(pd_end) > 0.1,
        "PD + gravity's steady error {}",
        err(pd_end)
    );
    assert!(
        err(pid_end) < 0.02 * err(pd_end),
        "PID {} against PD {}",
        err(pid_end),
        err(pd_end)
    );
    // A clamp of zero leaves no integral term: PD + gravity, bit for bit.
    let clamped = run_samples(&text.replace("i_max = [5.0, 5.0, 5.0]", "i_max = [0.0, 0.0, 0.0]"));
    let bits = |s: &Sample| {
        s.q.iter()
            .chain(&s.dq)
            .map(|v| v.to_bits())
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(clamped.last().unwrap()), bits(pd_end));
}
