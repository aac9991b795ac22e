//! Time per call of the rigid-body algorithms (`brazo-rbd`) on the bundled UR5 and Panda
//! (its fingers locked at 0: 7 joints), and of the seed-000 arm's general path (its tree's
//! `M`, `C`, `g`, what a simulation stage reads) beside its closed form. What
//! `scripts/bench_dynamics.sh` prints beside Pinocchio's C++ on the same arms and states.
//!
//! `cargo run --release -p brazo-sim --example bench_dynamics [-- --calls N]`. One line a
//! measurement on stdout: `arm algorithm ns_per_call checksum` (best of 7 rounds of N calls;
//! the checksum, a sum of the outputs, keeps the work from being optimised away and lets the
//! script check both sides computed the same values). The states are those of
//! `bench_dynamics.cpp`: `q_i = 0.3 + 0.1 i`, `q̇_i = 0.5 − 0.2 i`, `τ_i = 1 + 0.5 i`.

use std::hint::black_box;
use std::process::ExitCode;
use std::time::Instant;

use brazo_rbd::{read_urdf, Model, UrdfOptions};
use brazo_sim::linalg::Vector;
use brazo_sim::robot::{Planar2, Robot, TreeArm};

/// One timed call, returning the sum of its output.
type Call<'a> = Box<dyn Fn() -> f64 + 'a>;

fn state(n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let f = |a: f64, b: f64| (0..n).map(|i| a + b * i as f64).collect::<Vec<_>>();
    (f(0.3, 0.1), f(0.5, -0.2), f(1.0, 0.5))
}

/// Best of 7 rounds of `calls` calls of `f`, in ns a call, and the last output's sum.
fn time(calls: u32, mut f: impl FnMut() -> f64) -> (f64, f64) {
    let mut best = f64::INFINITY;
    let mut sum = 0.0;
    for _ in 0..7 {
        let t = Instant::now();
        for _ in 0..calls {
            sum = black_box(f());
        }
        best = best.min(t.elapsed().as_secs_f64() * 1e9 / f64::from(calls));
    }
    (best, sum)
}

fn arm(name: &str) -> Result<Model, String> {
    let text = brazo_rbd::bundled(name).ok_or(format!("{name} is not bundled"))?;
    let options = UrdfOptions {
        lock: brazo_rbd::default_lock(name),
        ..UrdfOptions::default()
    };
    read_urdf(text, &options)
        .map(|u| u.model)
        .map_err(|e| format!("{name}: {e}"))
}

fn run(calls: u32) -> Result<(), String> {
    for name in ["ur5", "panda"] {
        let model = arm(name)?;
        let (q, dq, tau) = state(model.dof());
        let (q, dq, tau) = (black_box(q), black_box(dq), black_box(tau));
        let rows: [(&str, Call<'_>); 4] = [
            ("rnea", Box::new(|| model.bias(&q, &dq).iter().sum())),
            ("crba", Box::new(|| model.mass_matrix(&q).iter().sum())),
            ("aba", Box::new(|| model.aba(&q, &dq, &tau).iter().sum())),
            (
                "coriolis",
                Box::new(|| model.coriolis_matrix(&q, &dq).iter().sum()),
            ),
        ];
        for (algo, f) in rows {
            let (ns, sum) = time(calls, f);
            println!("{name} {algo} {ns:.1} {sum:.12e}");
        }
    }
    // The seed-000 arm: the closed form and the tree (M, C, g: a stage's dynamics).
    let closed = Planar2::default();
    let tree = TreeArm::planar2(&closed);
    let q = black_box(Vector::<2>::new(0.3, 0.4));
    let dq = black_box(Vector::<2>::new(0.5, 0.3));
    let sum =
        |d: brazo_sim::robot::Dynamics<2>| d.inertia.sum() + d.coriolis.sum() + d.gravity.sum();
    let (ns, s) = time(calls, || sum(closed.dynamics(&q, &dq)));
    println!("planar2 closed_form_m_c_g {ns:.1} {s:.12e}");
    let (ns, s) = time(calls, || sum(tree.dynamics(&q, &dq)));
    println!("planar2 tree_m_c_g {ns:.1} {s:.12e}");
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let calls = match args.as_slice() {
        [] => 200_000,
        [flag, n] if flag == "--calls" => match n.parse() {
            Ok(n) if n > 0 => n,
            _ => {
                eprintln!("--calls: expected a whole number > 0, got `{n}`");
                return ExitCode::FAILURE;
            }
        },
        _ => {
            eprintln!("usage: bench_dynamics [--calls N]");
            return ExitCode::FAILURE;
        }
    };
    match run(calls) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("bench_dynamics: {e}");
            ExitCode::FAILURE
        }
    }
}
