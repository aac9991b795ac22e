//! Runs every scenario preset to its end (as `brazo run` does) and prints one line per preset:
//! its name, the steps run and the exact bits (`f64::to_bits`, hex) of the final state — time,
//! `q`, `dq`, reference, commanded and applied torque, `V`, `V̇` — and of every metric; then a
//! digest line over all of them. `scripts/check_determinism.sh` builds it natively and for
//! `wasm32-wasip1` and requires the two outputs to be identical.
//!
//! `cargo run --release -p brazo-sim --example preset_digest`. `BRAZO_DIGEST_MAX_STEPS=N` stops
//! each run after at most `N` steps (for a quick look; the check runs every preset to its end).
//! Timings go to stderr, so that stdout depends only on the arithmetic. The time with `V̇ > 0`
//! is counted ([`brazo_sim::Session::with_lyapunov_metric`]), so every law's `V` is evaluated too.

use std::io::Write as _;
use std::process::ExitCode;
use std::time::Instant;

use brazo_sim::metrics::{MetricsReport, METRIC_COLUMNS};
use brazo_sim::presets::PRESETS;
use brazo_sim::Sample;

/// Hex bits of each value, comma-separated.
fn bits(values: &[f64]) -> String {
    values
        .iter()
        .map(|v| format!("{:016x}", v.to_bits()))
        .collect::<Vec<_>>()
        .join(",")
}

fn opt_bits(v: Option<f64>) -> String {
    v.map_or_else(|| "-".to_string(), |x| format!("{:016x}", x.to_bits()))
}

fn sample_fields(s: &Sample) -> String {
    let mut out = format!("t={}", bits(&[s.t_s]));
    for (key, v) in [
        ("q", &s.q),
        ("dq", &s.dq),
        ("q_ref", &s.q_ref),
        ("dq_ref", &s.dq_ref),
        ("tau_cmd", &s.tau_cmd),
        ("tau", &s.tau),
    ] {
        out.push_str(&format!(" {key}={}", bits(v)));
    }
    out.push_str(&format!(" v={} vdot={}", opt_bits(s.v), opt_bits(s.vdot)));
    if let Some(surface) = &s.surface {
        out.push_str(&format!(" s={}", bits(surface)));
    }
    out
}

/// The run's windows and thresholds, then each of [`METRIC_COLUMNS`] with one value a joint.
fn metric_fields(m: &MetricsReport) -> String {
    let mut out = format!(
        "duration_s={} l2_window_s={} settle_threshold_rad={} effort_window_s={}",
        bits(&[m.duration_s]),
        bits(&[m.l2_window_s]),
        bits(&[m.settle_threshold_rad]),
        bits(&[m.effort_window_s])
    );
    let per_joint: Vec<Vec<Option<f64>>> = (0..m.joints.len()).map(|j| m.values(j)).collect();
    for (c, column) in METRIC_COLUMNS.iter().enumerate() {
        let values: Vec<String> = per_joint.iter().map(|v| opt_bits(v[c])).collect();
        out.push_str(&format!(" {column}={}", values.join(",")));
    }
    out
}

/// Runs one preset; the line without its name.
fn run_preset(text: &str, max_steps: Option<u64>) -> String {
    let mut session = match brazo_sim::load(text) {
        Ok(loaded) => loaded.session.with_lyapunov_metric(),
        Err(e) => return format!("load-error {e}"),
    };
    let total = max_steps.map_or(session.total_steps(), |n| n.min(session.total_steps()));
    for _ in 0..total {
        if let Err(e) = session.step() {
            return format!("steps={} sim-error {e}", session.steps());
        }
    }
    match session.finish() {
        Ok(last) => format!(
            "steps={} {} {}",
            session.steps(),
            sample_fields(&last),
            metric_fields(&session.metrics())
        ),
        Err(e) => format!("steps={} sim-error {e}", session.steps()),
    }
}

/// 64-bit FNV-1a.
fn fnv1a(hash: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(hash, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn main() -> ExitCode {
    let max_steps = match std::env::var("BRAZO_DIGEST_MAX_STEPS") {
        Ok(v) => match v.parse::<u64>() {
            Ok(n) => Some(n),
            Err(e) => {
                eprintln!("BRAZO_DIGEST_MAX_STEPS={v}: {e}");
                return ExitCode::FAILURE;
            }
        },
        Err(_) => None,
    };
    let mut out = std::io::stdout().lock();
    let mut hash = 0xcbf2_9ce4_8422_2325_u64;
    let started = Instant::now();
    for (name, text) in PRESETS {
        let t = Instant::now();
        let line = format!("{name} {}", run_preset(text, max_steps));
        eprintln!("{name}: {:.2} s", t.elapsed().as_secs_f64());
        hash = fnv1a(hash, line.as_bytes());
        hash = fnv1a(hash, b"\n");
        if let Err(e) = writeln!(out, "{line}") {
            eprintln!("stdout: {e}");
            return ExitCode::FAILURE;
        }
    }
    eprintln!(
        "{} presets in {:.2} s",
        PRESETS.len(),
        started.elapsed().as_secs_f64()
    );
    match writeln!(out, "digest presets={} fnv1a64={hash:016x}", PRESETS.len()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("stdout: {e}");
            ExitCode::FAILURE
        }
    }
}
