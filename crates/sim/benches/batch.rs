//! The batch engine against the scalar engine and a hand-written loop, in one run:
//! `cargo bench -p brazo-sim --bench batch`.
//!
//! The workload is `assets/bench/seed000_sweep_pd_1ms.toml` (seed-000 arm, PD + gravity, RK4
//! at h = 1 ms, 10 s = 10,000 steps) from a grid of initial `(q1, q2)`, as `brazo sweep`
//! runs it. Printed: M steps/s on one thread for
//! - the batch engine with the best instruction set of this CPU, and with the baseline one;
//! - the scalar engine (`Session::run_to_end`, one trajectory at a time);
//! - a hand-written closed-form scalar loop of the same law (the platform's `sin`);
//!
//! then the batch engine on every thread, and each figure's ratio to the batch engine.
#![allow(clippy::disallowed_methods)]

use std::hint::black_box;
use std::time::Instant;

use brazo_sim::batch::Batch;
use brazo_sim::sweep::{batch_for, grid, point_scenario, run_points};
use brazo_sim::{Scenario, Session};
use rayon::prelude::*;

const SCENARIO: &str = include_str!("../../../assets/bench/seed000_sweep_pd_1ms.toml");
const GRID: u32 = 12;

/// Best of `reps` wall-clock timings of `f` (s).
fn best_of(reps: usize, mut f: impl FnMut()) -> f64 {
    (0..reps)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

/// The seed-000 arm under PD + gravity, closed form, RK4 with the law in every stage.
fn hand_trajectory(q0: [f64; 2], steps: u64, h: f64) -> [f64; 2] {
    const L1: f64 = 0.1;
    const L2: f64 = 0.15;
    const M1: f64 = 0.05;
    const M2: f64 = 0.03;
    const G: f64 = 9.81;
    const RATE: f64 = 0.2;
    let accel = |t: f64, q: [f64; 2], w: [f64; 2]| -> [f64; 2] {
        let (s2, c2) = q[1].sin_cos();
        let s1 = q[0].sin();
        let s12 = (q[0] + q[1]).sin();
        let d4 = M2 * L2 * L2;
        let d2 = d4 + M2 * L1 * L2 * c2;
        let d1 = (M1 + M2) * L1 * L1 + d4 + 2.0 * M2 * L1 * L2 * c2;
        let hh = M2 * L1 * L2 * s2;
        let cw = [
            -hh * w[1] * w[0] - hh * (w[0] + w[1]) * w[1],
            hh * w[0] * w[0],
        ];
        let g2 = -M2 * G * L2 * s12;
        let g1 = -(M1 + M2) * G * L1 * s1 + g2;
        let qd = RATE * t;
        let tau = [
            0.5 * (qd - q[0]) + 0.05 * (RATE - w[0]) + g1,
            0.5 * (qd - q[1]) + 0.05 * (RATE - w[1]) + g2,
        ];
        let r = [tau[0] - cw[0] - g1, tau[1] - cw[1] - g2];
        let det = d1 * d4 - d2 * d2;
        [(d4 * r[0] - d2 * r[1]) / det, (d1 * r[1] - d2 * r[0]) / det]
    };
    let (mut q, mut w) = (q0, [0.0; 2]);
    for k in 0..steps {
        let t = k as f64 * h;
        let a1 = accel(t, q, w);
        let q2 = [q[0] + 0.5 * h * w[0], q[1] + 0.5 * h * w[1]];
        let w2 = [w[0] + 0.5 * h * a1[0], w[1] + 0.5 * h * a1[1]];
        let a2 = accel(t + 0.5 * h, q2, w2);
        let q3 = [q[0] + 0.5 * h * w2[0], q[1] + 0.5 * h * w2[1]];
        let w3 = [w[0] + 0.5 * h * a2[0], w[1] + 0.5 * h * a2[1]];
        let a3 = accel(t + 0.5 * h, q3, w3);
        let q4 = [q[0] + h * w3[0], q[1] + h * w3[1]];
        let w4 = [w[0] + h * a3[0], w[1] + h * a3[1]];
        let a4 = accel(t + h, q4, w4);
        for i in 0..2 {
            q[i] += h / 6.0 * (w[i] + 2.0 * w2[i] + 2.0 * w3[i] + w4[i]);
            w[i] += h / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
        }
    }
    q
}

fn main() {
    let base = Scenario::from_toml_str(SCENARIO).expect("bench scenario");
    let points = grid(GRID);
    let steps = base.step_count();
    let h = base.integrator.step_s;
    let total_steps = points.len() as f64 * steps as f64;
    let batch = batch_for(&base).expect("the batch engine runs the bench scenario");
    let starts: Vec<(Vec<f64>, Vec<f64>)> = points
        .iter()
        .map(|&(a, b)| {
            let row = Session::new(&point_scenario(&base, a, b))
                .expect("builds")
                .sample()
                .expect("row");
            (row.q, row.dq)
        })
        .collect();
    let mps = |secs: f64| total_steps / secs / 1e6;

    // Same map from both engines first (the bench measures equal work).
    let scalar_cells: Vec<_> = points
        .iter()
        .map(|&(a, b)| brazo_sim::sweep::run_point(&base, a, b))
        .collect();
    assert_eq!(
        run_points(&batch, &base, &points),
        scalar_cells,
        "maps differ"
    );

    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    let n = rayon::current_num_threads();
    let reps = 5;
    let t_best = best_of(reps, || {
        black_box(batch.run(&starts));
    });
    let t_base = best_of(reps, || {
        black_box(batch.run_baseline(&starts));
    });
    let t_scalar = best_of(3, || {
        for (a, b) in &points {
            let mut s = Session::new(&point_scenario(&base, *a, *b)).expect("builds");
            black_box(s.run_to_end().ok());
        }
    });
    let t_hand = best_of(3, || {
        for (a, b) in &points {
            black_box(hand_trajectory([a.to_radians(), b.to_radians()], steps, h));
        }
    });
    let chunk = (starts.len() / (4 * n)).max(8);
    let t_all = best_of(reps, || {
        black_box(
            starts
                .par_chunks(chunk)
                .map(|c| batch.run(c).len())
                .sum::<usize>(),
        );
    });
    let t_map = best_of(3, || {
        one.install(|| black_box(run_points(&batch, &base, &points)));
    });
    println!(
        "\n== {} trajectories x {steps} RK4 steps (h = {h} s), seed-000 arm, PD + gravity ==",
        points.len()
    );
    println!(
        "{:<44} {:>10} {:>12}",
        "engine (1 thread unless said)", "M steps/s", "vs batch"
    );
    let row = |name: &str, secs: f64| {
        println!("{name:<44} {:>10.2} {:>11.2}x", mps(secs), t_best / secs);
    };
    row(&format!("batch, {}", Batch::instruction_set()), t_best);
    row("batch, baseline (SSE2)", t_base);
    row("batch via sweep::run_points (starts read too)", t_map);
    row("scalar engine (Session::run_to_end)", t_scalar);
    row("hand-written scalar loop (platform sin)", t_hand);
    row(&format!("batch, {n} threads"), t_all);
    trig();
}

/// `sin_cos` on lane groups against `fmath::sin_cos` one value at a time.
fn trig() {
    use brazo_sim::batch::lanes::{sin_cos, F, LANES};
    let xs: Vec<f64> = (0..4096)
        .map(|k| -7.0 + 14.0 * f64::from(k) / 4096.0)
        .collect();
    let reps = 200;
    let calls = (xs.len() * reps) as f64;
    let t_lanes = best_of(5, || {
        let mut acc = F::zero();
        for _ in 0..reps {
            for c in xs.chunks_exact(LANES) {
                let (s, co) = sin_cos(F(c.try_into().expect("lane group")));
                acc = acc + s + co;
            }
        }
        black_box(acc);
    });
    let t_scalar = best_of(5, || {
        let mut acc = 0.0;
        for _ in 0..reps {
            for &x in &xs {
                let (s, c) = brazo_sim::fmath::sin_cos(x);
                acc += s + c;
            }
        }
        black_box(acc);
    });
    println!(
        "\nsin_cos: lanes {:.1} ns per value, libm {:.1} ns per value ({:.2}x)",
        t_lanes / calls * 1e9,
        t_scalar / calls * 1e9,
        t_scalar / t_lanes
    );
}
