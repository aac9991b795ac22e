//! Steps per second of the seed-000 arm under every controller, with the setup of
//! `benches/steps.rs` (planar2, RK4 with the law in every stage, h = 0.1 ms, ramp reference
//! from q = (30°, −60°)), as a plain program that also builds for `wasm32-wasip1`:
//! `scripts/bench_wasm.sh` runs it natively and under Node's WASI and prints both.
//!
//! `cargo run --release -p brazo-sim --example steps_per_law [-- --steps N] [--law KEY]
//! [--hand | --hand-runtime | --text] [--run-steps R]`. With `--text`, each law runs written
//! as text (`kind = "custom"`, its "edit as text" form: the same run), labelled `text:KEY`. With `--hand`, the bench's minimal
//! hand-written loop of the same law (`common::hand_rk4` with `brazo_sim::fmath`, its plant and gains folded in as
//! constants) runs instead of the engine; with `--hand-runtime`, the same loop reading them
//! from memory (`common::hand_rk4_runtime`). Baselines for the web build or an instruction
//! count (`valgrind --tool=callgrind`).
//! One line a law on stdout: `law steps_per_s steps q1_bits`, where `q1_bits` is the final
//! `q[0]`'s `f64` bits (hex; the same on every platform, so the two builds can be checked to
//! have done the same work). Each law runs a warm-up of a tenth of its steps first, then its
//! steps, timed with `std::time::Instant`. Without `--steps`, each law's count is sized to take
//! about 0.5–1 s natively on an idle machine.
//!
//! The steps are taken as runs of the bench's length, 20,000 steps (`--run-steps R`), each
//! from the bench's start on a fresh session (or hand loop): the reference is a ramp, so a
//! single run of millions of steps would take the joints to tens of radians, where every
//! `sin` pays for a longer argument reduction (libm's `rem_pio2`) and the loop measured is no
//! longer the bench's. One run of 3 M steps of law (23) ran at 2.4 M steps/s (engine) and
//! 3.4 M (hand loop), runs of 20,000 at 3.5 M and 6.2 M: the same per-step work as the bench.

use std::process::ExitCode;
use std::time::Instant;

#[path = "../benches/common/mod.rs"]
mod common;

use brazo_sim::control::{ControllerConfig, ControllerKind};
use brazo_sim::{Scenario, Session};

/// The controller settings of `benches/steps.rs` (its `common` module, shared).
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

/// The scenario of `benches/steps.rs` (long enough for any step count used here).
fn session(kind: ControllerKind) -> Result<Session, String> {
    let text = "duration_s = 1e4\n[robot]\nmodel = \"planar2\"\n[initial]\nq_deg = [30.0, -60.0]\n[reference]\n\
                kind = \"ramp\"\nq0_deg = [0.0, 0.0]\nrate_rad_s = [0.2, 0.2]\n[controller]\nkind = \"pd_gravity\"\n\
                [integrator]\nstep_s = 1e-4\n";
    let mut sc = Scenario::from_toml_str(text).map_err(|e| format!("scenario: {e}"))?;
    sc.controller = config(kind);
    Session::new(&sc).map_err(|e| format!("{}: session: {e}", kind.key()))
}

/// The session of [`session`] with its law written as text (`kind = "custom"`: what the
/// app's "edit as text" gives, the same run).
fn as_text(s: Session, kind: ControllerKind) -> Result<Session, String> {
    let config = s
        .controller_as_text()
        .map_err(|e| format!("{}: no text: {e}", kind.key()))?;
    let mut sc = s.scenario().clone();
    sc.controller = config;
    Session::new(&sc).map_err(|e| format!("{} as text: session: {e}", kind.key()))
}

/// Steps of each law without `--steps`: about 0.5–1 s natively at the rates of
/// `benches/steps.rs` on an idle machine (TOOLCHAIN.md, 2026-12-15).
fn default_steps(kind: ControllerKind) -> u64 {
    match kind {
        ControllerKind::LyapunovCosh => 2_000_000,
        ControllerKind::LyapunovLogcosh => 1_500_000,
        ControllerKind::BoundedFamily => 1_000_000,
        _ => 3_000_000,
    }
}

/// The length of the steps bench's runs (`benches/steps.rs`'s `STEPS`).
const BENCH_RUN_STEPS: u64 = 20_000;

/// `total` steps as runs of `run` steps (the last one shorter when it does not divide).
fn run_lengths(total: u64, run: u64) -> impl Iterator<Item = u64> {
    (0..total.div_ceil(run)).map(move |i| run.min(total - i * run))
}

/// Runs `steps` steps (`Session::step_many`, as the app and `brazo run` do); the final `q[0]`.
fn run(s: &mut Session, kind: ControllerKind, steps: u64) -> Result<f64, String> {
    s.step_many(steps)
        .map_err(|e| format!("{}: step {}: {e}", kind.key(), s.steps()))?;
    Ok(s.sample().map_err(|e| format!("{}: {e}", kind.key()))?.q[0])
}

/// The hand loop of `kind` (`runtime`: its plant and gains read from memory) from `q0`, `steps`
/// steps of 0.1 ms; the final joint angles. Each law is its own copy with the law a constant,
/// as in the steps bench, so that no dispatch on the law is left inside the stages.
fn hand_loop(kind: ControllerKind, runtime: bool, q0: [f64; 2], steps: u64) -> [f64; 2] {
    use common::{hand_rk4, hand_rk4_runtime, Portable};
    use ControllerKind as K;
    macro_rules! law {
        ($k:expr) => {
            if runtime {
                hand_rk4_runtime::<Portable>($k, q0, steps, 1e-4)
            } else {
                hand_rk4::<Portable>($k, q0, steps, 1e-4)
            }
        };
    }
    match kind {
        K::LyapunovCosh => law!(K::LyapunovCosh),
        K::LyapunovLogcosh => law!(K::LyapunovLogcosh),
        K::LyapunovQuadratic => law!(K::LyapunovQuadratic),
        K::Sliding => law!(K::Sliding),
        K::BoundedFamily => law!(K::BoundedFamily),
        K::PdGravity => law!(K::PdGravity),
        K::ComputedTorque => law!(K::ComputedTorque),
        // No hand loop of a law added since (`main` skips it).
        _ => [f64::NAN; 2],
    }
}

fn main() -> ExitCode {
    let mut steps: Option<u64> = None;
    let mut only: Option<String> = None;
    // `Some(runtime)`: the hand loop instead of the engine.
    let mut hand: Option<bool> = None;
    let mut run_steps = BENCH_RUN_STEPS;
    // Each law written as text instead (`text:KEY`); the laws without a text are skipped.
    let mut text = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--steps" => match args.next().map(|v| v.parse::<u64>()) {
                Some(Ok(n)) if n > 0 => steps = Some(n),
                _ => {
                    eprintln!("--steps needs a positive integer");
                    return ExitCode::FAILURE;
                }
            },
            "--law" => only = args.next(),
            "--run-steps" => match args.next().map(|v| v.parse::<u64>()) {
                Some(Ok(n)) if n > 0 => run_steps = n,
                _ => {
                    eprintln!("--run-steps needs a positive integer");
                    return ExitCode::FAILURE;
                }
            },
            "--text" => text = true,
            "--hand" => hand = Some(false),
            "--hand-runtime" => hand = Some(true),
            other => {
                eprintln!(
                    "unknown argument {other:?} (use --steps N, --law KEY, --hand, --hand-runtime, --text, --run-steps R)"
                );
                return ExitCode::FAILURE;
            }
        }
    }
    let mut ran = 0;
    // The law written as text is measured as each built-in law's text (`--text`).
    for kind in ControllerKind::ALL
        .into_iter()
        .filter(|k| *k != ControllerKind::Custom)
    {
        if only.as_deref().is_some_and(|k| k != kind.key()) {
            continue;
        }
        if text && (hand.is_some() || session(kind).and_then(|s| as_text(s, kind)).is_err()) {
            continue;
        }
        if hand.is_some() && !common::has_hand_loop(kind) {
            continue;
        }
        ran += 1;
        let n = steps.unwrap_or_else(|| default_steps(kind));
        // One run of `len` steps from the bench's start: a copy of a fresh session, or the
        // hand loop; its final `q[0]`.
        let start = match hand {
            Some(_) => None,
            None => match session(kind).and_then(|s| if text { as_text(s, kind) } else { Ok(s) }) {
                Ok(s) => Some(s),
                Err(e) => {
                    eprintln!("{e}");
                    return ExitCode::FAILURE;
                }
            },
        };
        let q0 = [30f64.to_radians(), -60f64.to_radians()];
        let one_run = |len: u64| match &start {
            Some(s) => run(&mut s.clone(), kind, len),
            None => Ok(std::hint::black_box(hand_loop(kind, hand == Some(true), q0, len))[0]),
        };
        let runs = |total: u64| run_lengths(total, run_steps).try_fold(0.0, |_, len| one_run(len));
        let measured = runs((n / 10).max(1)).and_then(|_| {
            let t = Instant::now();
            let q = runs(n)?;
            Ok((t.elapsed().as_secs_f64(), q))
        });
        match measured {
            Ok((secs, q)) => println!(
                "{}{} {:.0} {n} {:016x}",
                if text { "text:" } else { "" },
                kind.key(),
                n as f64 / secs,
                q.to_bits()
            ),
            Err(e) => {
                eprintln!("{e}");
                return ExitCode::FAILURE;
            }
        }
    }
    if ran == 0 {
        eprintln!("no law named {:?}", only.unwrap_or_default());
        return ExitCode::FAILURE;
    }
    ExitCode::SUCCESS
}
