//! `[plant]`, `[disturbance]` and `[sensor_noise]`: all-zero sections change nothing, noise
//! is reproducible from its seed, and the physics the seeds' laws promise holds (or fails)
//! as it should under a mismatched plant.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] fns unwrap too

mod common;

use brazo_sim::linalg::Vector;
use brazo_sim::robot::{Planar2, Robot};
use common::{run_samples, session};

fn preset(name: &str) -> String {
    brazo_sim::presets::preset(name).unwrap().to_string()
}

/// A seed-000 run that holds a setpoint (so a steady error is a steady error).
fn setpoint(controller: &str, extra: &str) -> String {
    format!(
        "name = \"t\"\nduration_s = 10.0\n[robot]\nmodel = \"planar2\"\n[initial]\nq_deg = [20.0, -20.0]\n\
         [reference]\nkind = \"setpoint\"\nq0_deg = [30.0, 30.0]\n[controller]\n{controller}\n\
         [integrator]\nkind = \"rk4\"\nstep_s = 1e-4\n{extra}"
    )
}

#[test]
fn all_zero_sections_give_exactly_the_unperturbed_run() {
    for name in [
        "seed000_table45_sliding",
        "seed000_table45_ctrl23",
        "seed003_table2_tau_a",
    ] {
        let base = preset(name);
        let n = if name.starts_with("seed003") { 3 } else { 2 };
        let zeros = format!("[{}]", vec!["0.0"; n].join(", "));
        let with = format!(
            "{base}\n[plant]\npayload_kg = 0.0\nmass_error_pct = {zeros}\nlength_error_pct = {zeros}\n\
             [disturbance]\nkind = \"noise\"\namplitude_nm = {zeros}\nstart_s = 0.0\nseed = 5\n\
             [sensor_noise]\nq_std_rad = {zeros}\ndq_std_rad_s = {zeros}\nseed = 3\n"
        );
        let short = |t: &str| t.replace("duration_s = 20.0", "duration_s = 2.0");
        let a = run_samples(&short(&base));
        let b = run_samples(&short(&with));
        assert_eq!(a, b, "{name}: zero perturbations changed the run");
    }
}

#[test]
fn noise_is_reproducible_from_its_seed() {
    let base = preset("seed000_table45_sliding").replace("duration_s = 20.0", "duration_s = 1.0");
    let noisy = |seed: u32| {
        format!(
            "{base}\n[sensor_noise]\nq_std_deg = [0.1, 0.1]\nseed = {seed}\n\
             [disturbance]\nkind = \"noise\"\namplitude_nm = [1e-5, 1e-5]\nseed = {seed}\n"
        )
    };
    let a = run_samples(&noisy(1));
    let b = run_samples(&noisy(1));
    let c = run_samples(&noisy(2));
    assert_eq!(a, b, "the same seed must give the same run");
    assert_ne!(
        a.last().unwrap().q,
        c.last().unwrap().q,
        "another seed, another run"
    );
    let clean = run_samples(&base);
    assert_ne!(a.last().unwrap().q, clean.last().unwrap().q);
}

/// Seed 000 eq. (45)–(49): after reaching, `Ṡ = −K sign(S) + M⁻¹ d`, so a matched
/// disturbance with `|M⁻¹ d|_i < k_i` keeps `S` on the surface and the error decays; one
/// larger than the gain pushes `S` off it.
#[test]
fn sliding_law_rejects_a_matched_disturbance_smaller_than_its_gain() {
    let k = 10.0;
    let controller =
        format!("kind = \"sliding\"\nlambda = [2.0, 2.0]\nk = [{k}, {k}]\nswitch = \"sign\"");
    let run = |d: f64| {
        let text = setpoint(
            &controller,
            &format!("[disturbance]\nkind = \"step\"\namplitude_nm = [{d}, {d}]\nstart_s = 0.0\n"),
        );
        run_samples(&text)
    };
    let arm = Planar2::default();
    let small = 3.0e-4;
    let rows = run(small);
    // The premise: |M⁻¹ d| < k everywhere along the run.
    let worst = rows
        .iter()
        .map(|r| {
            let q = Vector::<2>::new(r.q[0], r.q[1]);
            let a = arm.inertia(&q).try_inverse().unwrap() * Vector::<2>::new(small, small);
            a.abs().max()
        })
        .fold(0.0, f64::max);
    assert!(
        worst < 0.8 * k,
        "premise: |M⁻¹d| = {worst} must stay below k = {k}"
    );
    let reach = rows
        .iter()
        .position(|r| r.surface.as_ref().unwrap().iter().all(|s| s.abs() < 1e-2))
        .expect("S reaches the surface");
    let after_reach = &rows[reach + 100..];
    let max_s = after_reach
        .iter()
        .flat_map(|r| r.surface.clone().unwrap())
        .fold(0.0f64, |m, s| m.max(s.abs()));
    assert!(
        max_s < 1e-2,
        "S left the surface under a small disturbance: {max_s}"
    );
    let last = rows.last().unwrap();
    let err = last.error().iter().fold(0.0f64, |m, e| m.max(e.abs()));
    assert!(
        err < 1e-4,
        "final error {err} rad under a rejected disturbance"
    );

    // Ten times the gain: S is pushed off the surface and the error does not vanish.
    let big = 30.0 * small;
    let rows = run(big);
    let last = rows.last().unwrap();
    let s_end = last
        .surface
        .clone()
        .unwrap()
        .iter()
        .fold(0.0f64, |m, s| m.max(s.abs()));
    let err = last.error().iter().fold(0.0f64, |m, e| m.max(e.abs()));
    assert!(
        s_end > 0.1 || err > 1e-2,
        "a disturbance beyond the gain must show: |S| = {s_end}, |e| = {err}"
    );
}

/// A model-based Lyapunov law (23) computes `g(q)` with the nominal masses: a payload in the
/// spoon is uncompensated gravity, held by the error feedback with a steady error that grows
/// with the payload.
#[test]
fn payload_leaves_a_steady_error_that_grows_with_it() {
    // α = 3 (not the preset's 0.3) so that the nominal run has converged within the 10 s.
    let controller = "kind = \"lyapunov_quadratic\"\nalpha = [3.0, 3.0]";
    let steady = |payload: f64| {
        let text = setpoint(controller, &format!("[plant]\npayload_kg = {payload}\n"));
        let rows = run_samples(&text);
        let tail = &rows[rows.len() - 1000..];
        let first = tail[0].error();
        let last = tail.last().unwrap().error();
        // Steady: the error no longer moves over the last 0.1 s.
        for j in 0..2 {
            assert!(
                (first[j] - last[j]).abs() < 1e-3 * last[j].abs().max(1e-9) + 1e-12,
                "payload {payload}: not steady, joint {}: {} → {}",
                j + 1,
                first[j],
                last[j]
            );
        }
        last.iter().map(|e| e * e).sum::<f64>().sqrt()
    };
    let errs: Vec<f64> = [0.0, 0.005, 0.01, 0.02]
        .iter()
        .map(|p| steady(*p))
        .collect();
    assert!(errs[0] < 1e-9, "no payload, no steady error: {}", errs[0]);
    for w in errs.windows(2) {
        assert!(
            w[1] > w[0] * 1.5,
            "the steady error must grow with the payload: {errs:?}"
        );
    }
}

#[test]
fn a_longer_simulated_arm_is_drawn_longer_and_moves_differently() {
    let base = preset("seed000_table45_ctrl19").replace("duration_s = 20.0", "duration_s = 0.5");
    let long = format!("{base}\n[plant]\nlength_error_pct = [0.0, 20.0]\n");
    let s = session(&long);
    let fk = s.forward_kinematics(&[0.0, 0.0]);
    assert!(
        (fk[2][1] - (0.1 + 0.15 * 1.2)).abs() < 1e-12,
        "tip at {:?}",
        fk[2]
    );
    let a = run_samples(&base);
    let b = run_samples(&long);
    assert_ne!(a.last().unwrap().q, b.last().unwrap().q);
}

#[test]
fn perturbation_errors_name_the_key() {
    let cases = [
        (
            preset("seed003_table2_tau_a") + "\n[plant]\nlength_error_pct = [10.0, 0.0, 0.0]\n",
            "length_error_pct",
        ),
        (
            preset("seed000_table45_sliding")
                + "\n[disturbance]\nkind = \"noise\"\namplitude_nm = [-1.0, 0.0]\n",
            "disturbance.amplitude_nm[0]",
        ),
        (
            preset("seed000_table45_sliding")
                + "\n[sensor_noise]\nq_std_rad = [0.1, 0.1]\nseed = 1.5\n",
            "sensor_noise.seed",
        ),
        (
            preset("seed000_table45_sliding") + "\n[plant]\npayload = 1.0\n",
            "payload",
        ),
        (
            preset("seed000_table45_sliding") + "\n[plant]\nmass_error_pct = [-95.0, 0.0]\n",
            "plant.mass_error_pct[0]",
        ),
        (
            preset("seed000_table45_sliding") + "\n[disturbance]\nkind = \"impulse\"\n",
            "impulse",
        ),
    ];
    for (text, needle) in cases {
        let err = match brazo_sim::load(&text) {
            Ok(_) => panic!("accepted: {needle}"),
            Err(e) => e.to_string(),
        };
        assert!(err.contains(needle), "{needle}: {err}");
        assert!(err.contains("line"), "{needle}: no line in {err}");
    }
}
