//! Steps per second of the seed-000 arm under every controller (RK4, control evaluated in
//! every stage), beside a minimal hand-written closed-form loop of the same law measured in
//! the same run; and the sweep's throughput on one thread and on all threads.
//!
//! `cargo bench -p brazo-sim --bench steps` — criterion timings, then a summary of ratios.
//!
//! The hand-written loop (`common::hand_rk4`) is run twice: with `brazo_sim::fmath` (libm,
//! the functions Brazo computes with, so native and wasm agree bit for bit) — the loop Brazo
//! is measured against — and with the platform's `sin`, `tanh`, … (glibc natively), which
//! shows what the portable functions cost. A third run reads the hand loop's plant and
//! gains from memory (`common::hand_rk4_runtime`, the same arithmetic, bit for bit), as the
//! engine must: the part of the gap that constant folding gives the hand loop.
#![allow(clippy::disallowed_methods)]

mod common;

use std::hint::black_box;

use brazo_sim::control::{ControllerConfig, ControllerKind};
use brazo_sim::{Scenario, Session};
use criterion::{criterion_group, Criterion};
use rayon::prelude::*;

use common::{best_of, hand_rk4, hand_rk4_runtime, Platform, Portable};

const H: f64 = 1e-4;
const STEPS: usize = 20_000;

fn config(kind: ControllerKind) -> ControllerConfig {
    let mut c = ControllerConfig::new(kind);
    for (key, values) in common::gains(kind) {
        c.set(key, values.to_vec());
    }
    if kind == ControllerKind::Sliding {
        c.set("switch", "sign");
    }
    c
}

fn session_with(controller: ControllerConfig) -> Session {
    let text = "duration_s = 1e4\n[robot]\nmodel = \"planar2\"\n[initial]\nq_deg = [30.0, -60.0]\n[reference]\n\
                kind = \"ramp\"\nq0_deg = [0.0, 0.0]\nrate_rad_s = [0.2, 0.2]\n[controller]\nkind = \"pd_gravity\"\n\
                [integrator]\nstep_s = 1e-4\n";
    let mut sc = Scenario::from_toml_str(text).expect("bench scenario");
    sc.controller = controller;
    Session::new(&sc).expect("bench session")
}

fn session(kind: ControllerKind) -> Session {
    session_with(config(kind))
}

/// The built-in laws (the law written as text is measured as each one's text).
fn built_in() -> impl Iterator<Item = ControllerKind> {
    ControllerKind::ALL
        .into_iter()
        .filter(|k| *k != ControllerKind::Custom)
}

/// `kind`'s bench law written as text ("edit as text": the same run), if it has one.
fn text_config(kind: ControllerKind) -> Option<ControllerConfig> {
    session(kind).controller_as_text().ok()
}

fn text_steps(config: &ControllerConfig, steps: usize) -> f64 {
    let mut s = session_with(config.clone());
    s.step_many(steps as u64).expect("bench run diverged");
    s.sample().expect("sample").q[0]
}

/// `Session::step_many`: how `brazo run`, sweeps, scans and the app advance a run.
fn brazo_steps(kind: ControllerKind, steps: usize) -> f64 {
    let mut s = session(kind);
    s.step_many(steps as u64).expect("bench run diverged");
    s.sample().expect("sample").q[0]
}

/// One `Session::step` call a step (where each row is wanted).
fn brazo_single_steps(kind: ControllerKind, steps: usize) -> f64 {
    let mut s = session(kind);
    for _ in 0..steps {
        s.step().expect("bench run diverged");
    }
    s.sample().expect("sample").q[0]
}

fn hand_steps<X: common::Math>(kind: ControllerKind, steps: usize) -> f64 {
    let q0 = [30f64.to_radians(), -60f64.to_radians()];
    hand_rk4::<X>(kind, q0, steps as u64, H)[0]
}

fn hand_runtime_steps(kind: ControllerKind, steps: usize) -> f64 {
    let q0 = [30f64.to_radians(), -60f64.to_radians()];
    hand_rk4_runtime::<Portable>(kind, q0, steps as u64, H)[0]
}

fn bench_steps(c: &mut Criterion) {
    let mut group = c.benchmark_group("planar2_rk4_20k_steps");
    group.sample_size(20);
    for kind in built_in() {
        if let Some(text) = text_config(kind) {
            group.bench_function(format!("text/{}", kind.key()), |b| {
                b.iter(|| black_box(text_steps(&text, STEPS)))
            });
        }
        group.bench_function(format!("brazo/{}", kind.key()), |b| {
            b.iter(|| black_box(brazo_steps(kind, STEPS)))
        });
        group.bench_function(format!("brazo_step/{}", kind.key()), |b| {
            b.iter(|| black_box(brazo_single_steps(kind, STEPS)))
        });
        if !common::has_hand_loop(kind) {
            continue;
        }
        group.bench_function(format!("hand/{}", kind.key()), |b| {
            b.iter(|| black_box(hand_steps::<Portable>(kind, STEPS)))
        });
        group.bench_function(format!("hand_platform/{}", kind.key()), |b| {
            b.iter(|| black_box(hand_steps::<Platform>(kind, STEPS)))
        });
        group.bench_function(format!("hand_runtime/{}", kind.key()), |b| {
            b.iter(|| black_box(hand_runtime_steps(kind, STEPS)))
        });
    }
    group.finish();
}

fn sweep_base() -> Scenario {
    let text = brazo_sim::presets::preset("seed000_ic_sweep_ctrl23").expect("preset");
    let mut sc = Scenario::from_toml_str(text).expect("preset parses");
    sc.duration_s = 0.5;
    sc
}

fn sweep_once(pool: &rayon::ThreadPool, base: &Scenario) -> usize {
    pool.install(|| {
        brazo_sim::sweep::grid(6)
            .par_iter()
            .map(|&(a, b)| brazo_sim::sweep::run_point(base, a, b))
            .filter(|c| c.settled)
            .count()
    })
}

fn bench_sweep(c: &mut Criterion) {
    let base = sweep_base();
    let mut group = c.benchmark_group("sweep_6x6_0_5s");
    group.sample_size(10);
    for threads in [1, rayon::current_num_threads()] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        group.bench_function(format!("threads_{threads}"), |b| {
            b.iter(|| black_box(sweep_once(&pool, &base)))
        });
    }
    group.finish();
}

fn summary() {
    println!(
        "\n== steps/s, seed-000 arm, RK4, control in every stage (best of 15 x {STEPS} steps, interleaved) =="
    );
    println!(
        "{:<20} {:>11} {:>11} {:>11} {:>7} {:>11} {:>7} {:>11} {:>7}",
        "law (M steps/s)",
        "step_many",
        "step()",
        "hand",
        "ratio",
        "hand glibc",
        "ratio",
        "hand rt",
        "ratio"
    );
    for kind in built_in() {
        let hand_loop = common::has_hand_loop(kind);
        // Interleaved, best of 15 each: the machine's speed drifts between runs.
        let mut best = [f64::INFINITY; 5];
        for _ in 0..15 {
            let runs: [&dyn Fn(); 5] = [
                &|| {
                    black_box(brazo_steps(kind, STEPS));
                },
                &|| {
                    black_box(brazo_single_steps(kind, STEPS));
                },
                &|| {
                    black_box(hand_steps::<Portable>(kind, STEPS));
                },
                &|| {
                    black_box(hand_steps::<Platform>(kind, STEPS));
                },
                &|| {
                    black_box(hand_runtime_steps(kind, STEPS));
                },
            ];
            let runs = if hand_loop { &runs[..] } else { &runs[..2] };
            for (b, run) in best.iter_mut().zip(runs) {
                *b = b.min(best_of(1, run));
            }
        }
        let [many, single, hand, glibc, runtime] = best;
        let mps = |secs: f64| STEPS as f64 / secs / 1e6;
        if !hand_loop {
            println!(
                "{:<20} {:>11.3} {:>11.3} {:>11} (no hand loop of this law)",
                kind.key(),
                mps(many),
                mps(single),
                "-"
            );
            continue;
        }
        println!(
            "{:<20} {:>11.3} {:>11.3} {:>11.3} {:>7.3} {:>11.3} {:>7.3} {:>11.3} {:>7.3}",
            kind.key(),
            mps(many),
            mps(single),
            mps(hand),
            hand / many,
            mps(glibc),
            glibc / many,
            mps(runtime),
            runtime / many
        );
    }
    text_summary();
    let base = sweep_base();
    let n = rayon::current_num_threads();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    let all = rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .expect("pool");
    let t1 = best_of(3, || {
        black_box(sweep_once(&one, &base));
    });
    let tn = best_of(3, || {
        black_box(sweep_once(&all, &base));
    });
    println!("\n== sweep 6x6, 0.5 s runs ==");
    println!(
        "1 thread: {:.1} runs/s; {n} threads: {:.1} runs/s; speed-up {:.2}x",
        36.0 / t1,
        36.0 / tn,
        t1 / tn
    );
}

/// Each built-in law against itself written as text (`kind = "custom"`, the same run),
/// interleaved in the same run: the cost of the law language's evaluation.
fn text_summary() {
    println!("\n== laws written as text: step_many, M steps/s (best of 15 x {STEPS} steps, interleaved) ==");
    println!(
        "{:<20} {:>11} {:>11} {:>7}",
        "law", "built-in", "as text", "ratio"
    );
    for kind in built_in() {
        let Some(text) = text_config(kind) else {
            println!("{:<20} (no text: a state of its own)", kind.key());
            continue;
        };
        let mut best = [f64::INFINITY; 2];
        for _ in 0..15 {
            best[0] = best[0].min(best_of(1, || {
                black_box(brazo_steps(kind, STEPS));
            }));
            best[1] = best[1].min(best_of(1, || {
                black_box(text_steps(&text, STEPS));
            }));
        }
        let mps = |secs: f64| STEPS as f64 / secs / 1e6;
        println!(
            "{:<20} {:>11.3} {:>11.3} {:>7.3}",
            kind.key(),
            mps(best[0]),
            mps(best[1]),
            best[0] / best[1]
        );
    }
}

criterion_group!(benches, bench_steps, bench_sweep);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    summary();
}
