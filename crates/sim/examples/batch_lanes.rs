//! The batch engine's best instruction set against its baseline copy, the same starts, the
//! same run: natively (AVX-512 / AVX2 against SSE2) and in wasm (`simd128` against plain
//! `f64`, built as the web build builds it for wasm32-wasip1 and run under Node by
//! `scripts/bench_wasm.sh --lanes [PRESET]`).
//! The outcomes of both copies must be equal bit for bit (it exits non-zero when not).
//!
//! ```text
//! cargo run --release -p brazo-sim --example batch_lanes -- [PRESET] [--starts N]
//!     [--duration S] [--reps R]
//! ```
//!
//! Prints one line per copy: its name, the best seconds of R repetitions, M steps/s, and the
//! ratio to the baseline.

use std::process::ExitCode;
use std::time::Instant;

use brazo_sim::batch::Batch;
use brazo_sim::{Scenario, Session};

fn main() -> ExitCode {
    let mut preset = String::from("feeding_circle");
    let (mut starts, mut duration_s, mut reps) = (256_usize, 1.0_f64, 3_usize);
    let mut it = std::env::args().skip(1);
    while let Some(arg) = it.next() {
        let mut value = |name: &str| -> Result<f64, String> {
            it.next()
                .ok_or(format!("{name} needs a value"))?
                .parse::<f64>()
                .map_err(|e| format!("{name}: {e}"))
        };
        let parsed = match arg.as_str() {
            "--starts" => value("--starts").map(|v| starts = v.max(1.0) as usize),
            "--duration" => value("--duration").map(|v| duration_s = v),
            "--reps" => value("--reps").map(|v| reps = v.max(1.0) as usize),
            _ => {
                preset = arg;
                Ok(())
            }
        };
        if let Err(e) = parsed {
            eprintln!("batch_lanes: {e}");
            return ExitCode::FAILURE;
        }
    }
    let Some(text) = brazo_sim::presets::preset(&preset) else {
        eprintln!("batch_lanes: no preset {preset}");
        return ExitCode::FAILURE;
    };
    let built = Scenario::from_toml_str(text).and_then(|mut sc| {
        sc.duration_s = duration_s;
        Session::new(&sc).map(|s| (sc, s))
    });
    let (sc, session) = match built {
        Ok(b) => b,
        Err(e) => {
            eprintln!("batch_lanes: {preset}: {e}");
            return ExitCode::FAILURE;
        }
    };
    let batch = match Batch::new(&session) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("batch_lanes: {preset}: {e}");
            return ExitCode::FAILURE;
        }
    };
    // Starts spread over ±90° of the first two joints, the others as the scenario has them.
    let Some((q0, dq0)) = batch.start_of(&sc) else {
        eprintln!("batch_lanes: {preset}: its own start does not build");
        return ExitCode::FAILURE;
    };
    let side = (starts as f64).sqrt().ceil() as usize;
    let points: Vec<(Vec<f64>, Vec<f64>)> = (0..starts)
        .map(|k| {
            let mut q = q0.clone();
            let frac = |i: usize| i as f64 / (side.max(2) - 1) as f64 - 0.5;
            q[0] += std::f64::consts::PI * frac(k % side);
            if q.len() > 1 {
                q[1] += std::f64::consts::PI * frac(k / side);
            }
            (q, dq0.clone())
        })
        .collect();
    let steps = (duration_s / sc.integrator.step_s).round() * starts as f64;
    let best = Batch::instruction_set();
    let mut times = [f64::INFINITY; 2];
    let mut outcomes = [Vec::new(), Vec::new()];
    for _ in 0..reps {
        for (i, time) in times.iter_mut().enumerate() {
            let t = Instant::now();
            outcomes[i] = if i == 0 {
                batch.run(&points)
            } else {
                batch.run_baseline(&points)
            };
            *time = time.min(t.elapsed().as_secs_f64());
        }
    }
    println!(
        "{preset}: {starts} starts of {duration_s} s at h = {} s",
        sc.integrator.step_s
    );
    for (name, t) in [(best, times[0]), ("baseline", times[1])] {
        println!(
            "{name:<10} {t:>8.3} s {:>8.2} M steps/s {:>6.2}x",
            steps / t / 1e6,
            times[1] / t
        );
    }
    let bits = |o: &[brazo_sim::batch::LaneOutcome]| -> Vec<u64> {
        o.iter()
            .flat_map(|l| l.q.iter().chain(&l.dq).map(|v| v.to_bits()))
            .collect()
    };
    if outcomes[0] != outcomes[1] || bits(&outcomes[0]) != bits(&outcomes[1]) {
        eprintln!("batch_lanes: {best} and the baseline copy gave different outcomes");
        return ExitCode::FAILURE;
    }
    println!("the outcomes of {best} and the baseline copy are equal bit for bit");
    ExitCode::SUCCESS
}
