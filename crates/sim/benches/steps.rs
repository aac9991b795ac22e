//! Steps per second of the seed-000 arm under every controller (RK4, control evaluated in
//! every stage), beside a minimal hand-written closed-form loop of the same law measured in
//! the same run; and the sweep's throughput on one thread and on all threads.
//!
//! `cargo bench -p brazo-sim --bench steps` — criterion timings, then a summary of ratios.
//!
//! The hand-written loop calls the platform's `sin`, `tanh`, … (glibc natively), not
//! `brazo_sim::fmath` (libm): its ratio to Brazo includes what the portable functions cost.
#![allow(clippy::disallowed_methods)]

use std::hint::black_box;
use std::time::Instant;

use brazo_sim::control::{ControllerConfig, ControllerKind};
use brazo_sim::{Scenario, Session};
use criterion::{criterion_group, Criterion};
use rayon::prelude::*;

const H: f64 = 1e-4;
const STEPS: usize = 20_000;

/// The seed-000 arm's constants.
const L1: f64 = 0.1;
const L2: f64 = 0.15;
const M1: f64 = 0.05;
const M2: f64 = 0.03;
const G: f64 = 9.81;
const RATE: f64 = 0.2;

fn config(kind: ControllerKind) -> ControllerConfig {
    let mut c = ControllerConfig::new(kind);
    match kind {
        ControllerKind::LyapunovCosh
        | ControllerKind::LyapunovLogcosh
        | ControllerKind::LyapunovQuadratic => {
            c.set("alpha", vec![0.3, 0.3]);
        }
        ControllerKind::Sliding => {
            c.set("lambda", vec![1.0, 1.0]);
            c.set("k", vec![1.0, 1.0]);
            c.set("switch", "sign");
        }
        ControllerKind::BoundedFamily => {
            c.set("kp_hat", vec![0.05, 0.05]);
            c.set("kv_hat", vec![0.01, 0.01]);
            c.set("psi", vec![1.0, 1.0]);
        }
        ControllerKind::PdGravity => {
            c.set("kp", vec![0.5, 0.5]);
            c.set("kv", vec![0.05, 0.05]);
        }
        ControllerKind::ComputedTorque => {
            c.set("kp", vec![100.0, 100.0]);
            c.set("kv", vec![20.0, 20.0]);
        }
    }
    c
}

fn session(kind: ControllerKind) -> Session {
    let text = "duration_s = 1e4\n[robot]\nmodel = \"planar2\"\n[initial]\nq_deg = [30.0, -60.0]\n[reference]\n\
                kind = \"ramp\"\nq0_deg = [0.0, 0.0]\nrate_rad_s = [0.2, 0.2]\n[controller]\nkind = \"pd_gravity\"\n\
                [integrator]\nstep_s = 1e-4\n";
    let mut sc = Scenario::from_toml_str(text).expect("bench scenario");
    sc.controller = config(kind);
    Session::new(&sc).expect("bench session")
}

fn brazo_steps(kind: ControllerKind, steps: usize) -> f64 {
    let mut s = session(kind);
    for _ in 0..steps {
        s.step().expect("bench run diverged");
    }
    s.sample().expect("sample").q[0]
}

/// The hand-written loop: scalars only, closed-form M, C, g and law, RK4 with the law in
/// every stage.
#[inline(always)]
fn hand_accel(kind: ControllerKind, t: f64, q: [f64; 2], w: [f64; 2]) -> [f64; 2] {
    let (s2, c2) = q[1].sin_cos();
    let s1 = q[0].sin();
    let s12 = (q[0] + q[1]).sin();
    let d4 = M2 * L2 * L2;
    let d2 = d4 + M2 * L1 * L2 * c2;
    let d1 = (M1 + M2) * L1 * L1 + d4 + 2.0 * M2 * L1 * L2 * c2;
    let h = M2 * L1 * L2 * s2;
    let (c11, c12, c21) = (-h * w[1], -h * (w[0] + w[1]), h * w[0]);
    let g2 = -M2 * G * L2 * s12;
    let g1 = -(M1 + M2) * G * L1 * s1 + g2;
    let cw = [c11 * w[0] + c12 * w[1], c21 * w[0]];
    let qd = RATE * t;
    let e = [q[0] - qd, q[1] - qd];
    let de = [w[0] - RATE, w[1] - RATE];
    let ff = [c11 * RATE + c12 * RATE + g1, c21 * RATE + g2];
    let alpha = 0.3;
    let tau = match kind {
        ControllerKind::LyapunovCosh => {
            let f = |x: f64| alpha * x.sinh() * x.cosh();
            [ff[0] - f(e[0]) - de[0], ff[1] - f(e[1]) - de[1]]
        }
        ControllerKind::LyapunovLogcosh => {
            let f = |x: f64| alpha * x.tanh() * x.cosh().ln();
            [ff[0] - f(e[0]) - de[0], ff[1] - f(e[1]) - de[1]]
        }
        ControllerKind::LyapunovQuadratic => [
            ff[0] - 2.0 * alpha * e[0] - de[0],
            ff[1] - 2.0 * alpha * e[1] - de[1],
        ],
        ControllerKind::Sliding => {
            let sg = |x: f64| {
                if x > 0.0 {
                    1.0
                } else if x < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            };
            let a = [-de[0] - sg(e[0] + de[0]), -de[1] - sg(e[1] + de[1])];
            [
                d1 * a[0] + d2 * a[1] + g1 + cw[0],
                d2 * a[0] + d4 * a[1] + g2 + cw[1],
            ]
        }
        ControllerKind::BoundedFamily => {
            let f = |x: f64| x.tanh() / (1.0 + x.atan() * x.atan()).sqrt();
            let mut tau = [g1, g2];
            for i in 0..2 {
                let qt = -e[i];
                let gain = (qt + w[i]).tanh().cosh();
                tau[i] += gain * (0.05 * f(qt) - 0.01 * f(w[i]));
            }
            tau
        }
        ControllerKind::PdGravity => [
            0.5 * -e[0] - 0.05 * de[0] + g1,
            0.5 * -e[1] - 0.05 * de[1] + g2,
        ],
        ControllerKind::ComputedTorque => {
            let a = [-20.0 * de[0] - 100.0 * e[0], -20.0 * de[1] - 100.0 * e[1]];
            [
                d1 * a[0] + d2 * a[1] + cw[0] + g1,
                d2 * a[0] + d4 * a[1] + cw[1] + g2,
            ]
        }
    };
    let r = [tau[0] - cw[0] - g1, tau[1] - cw[1] - g2];
    let det = d1 * d4 - d2 * d2;
    [
        (d4 * r[0] - d2 * r[1]) / det,
        (-d2 * r[0] + d1 * r[1]) / det,
    ]
}

fn hand_steps(kind: ControllerKind, steps: usize) -> f64 {
    let mut q = [30f64.to_radians(), -60f64.to_radians()];
    let mut w = [0.0, 0.0];
    for k in 0..steps {
        let t = k as f64 * H;
        let a1 = hand_accel(kind, t, q, w);
        let (q2, w2) = (
            [q[0] + 0.5 * H * w[0], q[1] + 0.5 * H * w[1]],
            [w[0] + 0.5 * H * a1[0], w[1] + 0.5 * H * a1[1]],
        );
        let a2 = hand_accel(kind, t + 0.5 * H, q2, w2);
        let (q3, w3) = (
            [q[0] + 0.5 * H * w2[0], q[1] + 0.5 * H * w2[1]],
            [w[0] + 0.5 * H * a2[0], w[1] + 0.5 * H * a2[1]],
        );
        let a3 = hand_accel(kind, t + 0.5 * H, q3, w3);
        let (q4, w4) = (
            [q[0] + H * w3[0], q[1] + H * w3[1]],
            [w[0] + H * a3[0], w[1] + H * a3[1]],
        );
        let a4 = hand_accel(kind, t + H, q4, w4);
        for i in 0..2 {
            q[i] += H / 6.0 * (w[i] + 2.0 * w2[i] + 2.0 * w3[i] + w4[i]);
            w[i] += H / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
        }
    }
    q[0]
}

fn bench_steps(c: &mut Criterion) {
    let mut group = c.benchmark_group("planar2_rk4_20k_steps");
    group.sample_size(20);
    for kind in ControllerKind::ALL {
        group.bench_function(format!("brazo/{}", kind.key()), |b| {
            b.iter(|| black_box(brazo_steps(kind, STEPS)))
        });
        group.bench_function(format!("hand/{}", kind.key()), |b| {
            b.iter(|| black_box(hand_steps(kind, STEPS)))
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

fn summary() {
    println!(
        "\n== steps/s, seed-000 arm, RK4, control in every stage (best of 7 x {STEPS} steps) =="
    );
    println!(
        "{:<20} {:>14} {:>14} {:>8}",
        "law", "brazo (M/s)", "hand (M/s)", "ratio"
    );
    for kind in ControllerKind::ALL {
        let b = best_of(7, || {
            black_box(brazo_steps(kind, STEPS));
        });
        let h = best_of(7, || {
            black_box(hand_steps(kind, STEPS));
        });
        println!(
            "{:<20} {:>14.3} {:>14.3} {:>8.3}",
            kind.key(),
            STEPS as f64 / b / 1e6,
            STEPS as f64 / h / 1e6,
            h / b
        );
    }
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

criterion_group!(benches, bench_steps, bench_sweep);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    summary();
}
