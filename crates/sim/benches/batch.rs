//! The batch engine against the scalar engine and a hand-written loop, in one run:
//! `cargo bench -p brazo-sim --bench batch`.
//!
//! The workload is `assets/bench/seed000_sweep_pd_1ms.toml` (seed-000 arm, PD + gravity, RK4
//! at h = 1 ms, 10 s = 10,000 steps) from a grid of initial `(q1, q2)`, as `brazo sweep`
//! runs it. Printed: M steps/s on one thread for
//! - the batch engine with the best instruction set of this CPU (exact trigonometry, then
//!   `Numerics::Fast`, whose map is checked equal first), and with the baseline one;
//! - the batch engine with the same law written as text (`kind = "custom"`; its map checked
//!   equal to the built-in's first);
//! - the scalar engine (`Session::run_to_end`, one trajectory at a time);
//! - a hand-written closed-form scalar loop of the same law (`fmath`'s and glibc's `sin`);
//!
//! then the batch engine on every thread, and each figure's ratio to the batch engine.
#![allow(clippy::disallowed_methods)]

mod common;

use std::hint::black_box;

use brazo_sim::control::ControllerKind;
use common::{best_of, hand_rk4, Platform, Portable};

use brazo_sim::batch::{Batch, Numerics};
use brazo_sim::sweep::{batch_for, grid, point_scenario, run_points};
use brazo_sim::{Scenario, Session};
use rayon::prelude::*;

const SCENARIO: &str = include_str!("../../../assets/bench/seed000_sweep_pd_1ms.toml");
const GRID: u32 = 12;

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
    let fast = batch.clone().with_numerics(Numerics::Fast);
    assert_eq!(
        run_points(&fast, &base, &points),
        scalar_cells,
        "the fast numerics's map differs"
    );
    let t_fast = best_of(reps, || {
        black_box(fast.run(&starts));
    });
    let t_base = best_of(reps, || {
        black_box(batch.run_baseline(&starts));
    });
    // The same law written as text (`kind = "custom"`, "edit as text"): the same map, its
    // program evaluated on the lanes.
    let mut text_base = base.clone();
    text_base.controller = Session::new(&base)
        .expect("builds")
        .controller_as_text()
        .expect("PD + gravity has a text");
    let text_batch = batch_for(&text_base).expect("the batch engine runs a law written as text");
    assert_eq!(
        run_points(&text_batch, &text_base, &points),
        scalar_cells,
        "the law written as text gives another map"
    );
    let t_text = best_of(reps, || {
        black_box(text_batch.run(&starts));
    });
    let t_scalar = best_of(3, || {
        for (a, b) in &points {
            let mut s = Session::new(&point_scenario(&base, *a, *b)).expect("builds");
            black_box(s.run_to_end().ok());
        }
    });
    let hand = |f: fn(ControllerKind, [f64; 2], u64, f64) -> [f64; 2]| {
        best_of(3, || {
            for (a, b) in &points {
                let q0 = [a.to_radians(), b.to_radians()];
                black_box(f(ControllerKind::PdGravity, q0, steps, h));
            }
        })
    };
    let t_hand = hand(hand_rk4::<Portable>);
    let t_hand_glibc = hand(hand_rk4::<Platform>);
    let chunk = (starts.len() / (4 * n)).max(8);
    let t_all = best_of(reps, || {
        black_box(
            starts
                .par_chunks(chunk)
                .map(|c| batch.run(c).len())
                .sum::<usize>(),
        );
    });
    let t_all_fast = best_of(reps, || {
        black_box(
            starts
                .par_chunks(chunk)
                .map(|c| fast.run(c).len())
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
    row(
        &format!("batch, {}, fast numerics", Batch::instruction_set()),
        t_fast,
    );
    row("batch, baseline (SSE2)", t_base);
    row(
        &format!(
            "batch, {}, the law written as text",
            Batch::instruction_set()
        ),
        t_text,
    );
    row("batch via sweep::run_points (starts read too)", t_map);
    row("scalar engine (Session::run_to_end)", t_scalar);
    row("hand-written scalar loop (fmath sin)", t_hand);
    row("hand-written scalar loop (glibc sin)", t_hand_glibc);
    row(&format!("batch, {n} threads"), t_all);
    row(&format!("batch, fast numerics, {n} threads"), t_all_fast);
    trig_cost();
}

/// `sin_cos` on lane groups (with the engine's instruction set) against `fmath::sin_cos`
/// one value at a time.
fn trig_cost() {
    use brazo_sim::batch::lanes::{F, LANES};
    let xs: Vec<f64> = (0..4096)
        .map(|k| -7.0 + 14.0 * f64::from(k) / 4096.0)
        .collect();
    let groups: Vec<F> = xs
        .chunks_exact(LANES)
        .map(|c| F(c.try_into().expect("lane group")))
        .collect();
    let (mut s, mut c) = (groups.clone(), groups.clone());
    let reps = 200;
    let calls = (xs.len() * reps) as f64;
    let lanes = |numerics: Numerics, s: &mut [F], c: &mut [F]| {
        best_of(5, || {
            for _ in 0..reps {
                Batch::sin_cos_lanes(numerics, black_box(&groups), s, c);
                black_box((&*s, &*c));
            }
        })
    };
    let t_lanes = lanes(Numerics::Exact, &mut s, &mut c);
    let t_fast = lanes(Numerics::Fast, &mut s, &mut c);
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
        "\nsin_cos: lanes ({}) {:.1} ns per value, fast lanes {:.1} ns per value, libm {:.1} ns \
         per value (lanes {:.2}x, fast lanes {:.2}x)",
        Batch::instruction_set(),
        t_lanes / calls * 1e9,
        t_fast / calls * 1e9,
        t_scalar / calls * 1e9,
        t_scalar / t_lanes,
        t_scalar / t_fast
    );
}
