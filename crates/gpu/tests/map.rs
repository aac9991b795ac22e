//! The GPU map against the CPU map (the batch engine, itself the scalar engine's cells bit
//! for bit) on the seeds' presets, on whatever adapter wgpu finds — lavapipe in CI. The
//! GPU runs in `f32`: at least 99 % of cells must be in the CPU's class (settled, not
//! settled, diverged) and the settled ones' settling times within 1 % or one control
//! period (or one step under continuous control); the cells that disagree are listed.
#![allow(clippy::unwrap_used)]

use brazo_gpu::{run_points_on, GpuEngine};
use brazo_sim::map::{angle_deg, points_per_axis, Class};
use brazo_sim::sweep::{batch_for, run_points_on as cpu_points, Axes, SweepCell};
use brazo_sim::Scenario;

fn engine() -> GpuEngine {
    GpuEngine::new().unwrap_or_else(|e| {
        panic!(
            "\n\n*** NO WGPU ADAPTER WITH COMPUTE: the GPU map cannot be checked. ***\n\
             Install mesa-vulkan-drivers libvulkan1 (lavapipe).\n{e}\n"
        )
    })
}

/// One scenario's map on both, `level` (`2^level + 1` points a side): the number of cells,
/// those that disagree, the CPU's classes and the GPU's cells.
fn compare(
    gpu: &GpuEngine,
    preset: &str,
    sc: &Scenario,
    level: u32,
) -> (usize, Vec<String>, String, Vec<SweepCell>) {
    let sc = sc.clone();
    let n = points_per_axis(level);
    let points: Vec<(f64, f64)> = (0..n * n)
        .map(|k| (angle_deg(k / n, n), angle_deg(k % n, n)))
        .collect();
    let batch = batch_for(&sc).unwrap();
    let kernel = batch
        .gpu_kernel()
        .map(std::sync::Arc::new)
        .unwrap_or_else(|e| panic!("{preset}: no GPU form: {e}"));
    let cpu = cpu_points(&batch, &sc, Axes::default(), &points);
    let on_gpu = run_points_on(gpu, &batch, &kernel, &sc, Axes::default(), &points, |_| {})
        .unwrap_or_else(|e| panic!("{preset}: {e}"));
    let period_s = sc.integrator.step_s * (sc.control_period_steps().max(1) as f64);
    let mut differ = Vec::new();
    for (c, g) in cpu.iter().zip(&on_gpu) {
        if let Some(why) = disagreement(c, g, period_s) {
            differ.push(format!("({:.1}°, {:.1}°): {why}", c.q1_0_deg, c.q2_0_deg));
        }
    }
    let count = |k: Class| cpu.iter().filter(|c| Class::of(c) == k).count();
    let classes = format!(
        "CPU: {} settled, {} not settled, {} diverged",
        count(Class::Settled),
        count(Class::NotSettled),
        count(Class::Diverged)
    );
    (cpu.len(), differ, classes, on_gpu)
}

fn disagreement(c: &SweepCell, g: &SweepCell, period_s: f64) -> Option<String> {
    let (cc, gc) = (Class::of(c), Class::of(g));
    if cc != gc {
        return Some(format!("CPU {cc:?}, GPU {gc:?}"));
    }
    match (c.settling_s, g.settling_s) {
        (Some(a), Some(b)) if (a - b).abs() > (0.01 * a).max(period_s) + 1e-9 => Some(format!(
            "settled at {a:.4} s on the CPU, {b:.4} s on the GPU"
        )),
        _ => None,
    }
}

fn check(preset: &str, level: u32, horizon_s: f64) {
    check_at(preset, level, horizon_s, None);
}

/// A preset at `horizon_s` (its own where 0) and the step `step_s` (its own where `None`).
fn preset_at(preset: &str, horizon_s: f64, step_s: Option<f64>) -> Scenario {
    let mut sc = Scenario::from_toml_str(brazo_sim::presets::preset(preset).unwrap()).unwrap();
    if horizon_s > 0.0 {
        sc.duration_s = horizon_s;
    }
    if let Some(h) = step_s {
        sc.integrator.step_s = h;
    }
    sc
}

fn check_at(preset: &str, level: u32, horizon_s: f64, step_s: Option<f64>) -> String {
    check_scenario(preset, &preset_at(preset, horizon_s, step_s), level).0
}

/// The map of `sc` (named `preset`) on both: the CPU's classes and the GPU's cells.
fn check_scenario(preset: &str, sc: &Scenario, level: u32) -> (String, Vec<SweepCell>) {
    let gpu = engine();
    let (cells, differ, classes, on_gpu) = compare(&gpu, preset, sc, level);
    eprintln!(
        "{preset}: {} of {cells} cells disagree on {} ({classes})",
        differ.len(),
        gpu.adapter()
    );
    for d in &differ {
        eprintln!("  {d}");
    }
    assert!(
        differ.len() * 100 <= cells,
        "{preset}: {} of {cells} cells disagree (more than 1 %):\n{}",
        differ.len(),
        differ.join("\n")
    );
    (classes, on_gpu)
}

/// Every map a test computes: 17 × 17 starts over ±180°, the horizon short enough for
/// lavapipe (a software Vulkan) and long enough for most starts to settle or diverge.
macro_rules! gpu_map {
    ($($name:ident: $preset:literal, $horizon:expr;)*) => {
        $(
            #[test]
            fn $name() {
                check($preset, 4, $horizon);
            }
        )*
    };
}

gpu_map! {
    feeding_circle: "feeding_circle", 0.0;
    seed000_ctrl19: "seed000_ic_sweep_ctrl19", 0.0;
    seed000_ctrl21: "seed000_ic_sweep_ctrl21", 0.0;
    seed000_ctrl23: "seed000_ic_sweep_ctrl23", 0.0;
    seed000_sliding: "seed000_ic_sweep_sliding", 0.0;
    seed000_sliding_sat_sampled: "seed000_sliding_sat", 0.0;
    seed000_super_twisting: "seed000_super_twisting", 0.0;
    seed003_pd: "seed003_pd", 0.0;
    seed003_bounded_tau_b: "seed003_table2_tau_b", 0.0;
    seed003_rule30: "seed003_rule30_delta085_a", 0.0;
    cicese2_computed_torque: "cicese2_computed_torque", 0.0;
    users_law_sliding_sat: "custom_sliding_sat", 0.0;
    users_law_ctrl23: "custom_ctrl23", 0.0;
    seed003_pid_payload_plant: "seed003_pid_payload", 0.0;
}

/// A `[plant]` unlike the controller's model runs on the GPU (its terms traced beside the
/// model's): the seed-000 arm under law (23) with a payload and mass and length errors the law
/// does not know (small enough that the starts still settle, so that their times are
/// compared), the CPU's classes and times, and settling times unlike the nominal arm's; a
/// `[disturbance]` has no GPU form yet and says so.
#[test]
fn a_plant_unlike_the_model_runs_on_the_gpu() {
    let nominal = preset_at("seed000_ic_sweep_ctrl23", 0.0, None);
    let text = format!(
        "{}\n[plant]\npayload_kg = 0.002\nmass_error_pct = [20.0, -10.0]\nlength_error_pct = [3.0, 3.0]\n",
        brazo_sim::presets::preset("seed000_ic_sweep_ctrl23").unwrap()
    );
    let mut perturbed = Scenario::from_toml_str(&text).unwrap();
    perturbed.duration_s = nominal.duration_s;
    let (_, plain) = check_scenario("law (23), nominal", &nominal, 4);
    let (classes, mismatched) = check_scenario("law (23), plant unlike the model", &perturbed, 4);
    let moved = plain
        .iter()
        .zip(&mismatched)
        .filter(|(a, b)| a.settling_s != b.settling_s || a.diverged != b.diverged)
        .count();
    eprintln!(
        "the plant moved {moved} of {} cells ({classes})",
        plain.len()
    );
    assert!(
        moved * 4 >= plain.len(),
        "the plant changed only {moved} cells"
    );
    let disturbed = Scenario::from_toml_str(&format!(
        "{text}[disturbance]\nkind = \"step\"\namplitude_nm = [0.1, 0.0]\n"
    ))
    .unwrap();
    let err = batch_for(&disturbed).unwrap().gpu_kernel().unwrap_err();
    assert!(err.contains("[disturbance]"), "{err}");
}

/// Arms read from URDF: their tree algorithms (brazo-rbd's kinematics, CRBA, RNEA and the
/// Cholesky solve) traced to WGSL, as the laws are. 9 × 9 starts of 1 s (a 6- or 7-joint
/// tree's stage is some thousand operations: lavapipe's budget in CI).
macro_rules! gpu_tree_map {
    ($($name:ident: $preset:literal;)*) => {
        $(
            #[test]
            fn $name() {
                check($preset, 3, 1.0);
            }
        )*
    };
}

gpu_tree_map! {
    urdf_ur5_pd_gravity: "urdf_ur5_pd_gravity";
    urdf_ur5_bounded_rule30: "urdf_ur5_bounded_rule30";
    urdf_panda_computed_torque: "urdf_panda_computed_torque";
    urdf_so101_pd_gravity: "urdf_so101_pd_gravity";
}

/// Near RK4's stability limit (law (19) at 0.55 ms, its preset's step ×2.75) half the
/// starts settle and the rest are still moving after 10 s; at 0.65 ms nearly every start
/// diverges — the divergence checks on the GPU find the same ones. (Between the two, at
/// 0.6 ms, which starts diverge is chaotic: 35 of 289 cells are diverged on one engine and
/// not settled on the other, both ways; `f32` does not decide that edge as `f64` does.)
#[test]
fn near_rk4s_stability_limit_the_gpu_finds_the_cpus_classes() {
    let mixed = check_at("seed000_ic_sweep_ctrl19", 4, 10.0, Some(5.5e-4));
    assert!(
        !mixed.contains(" 0 settled") && !mixed.contains(" 0 not settled"),
        "the map should hold settled and unsettled starts: {mixed}"
    );
    let diverging = check_at("seed000_ic_sweep_ctrl19", 4, 10.0, Some(6.5e-4));
    assert!(
        !diverging.contains(" 0 diverged"),
        "the map should hold diverging starts: {diverging}"
    );
}
