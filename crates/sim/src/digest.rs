//! The determinism digest: every preset run to its end, one line a preset with the exact
//! bits (`f64::to_bits`, hex) of the final state — time, `q`, `dq`, reference, commanded and
//! applied torque, `V`, `V̇` — and of every metric. The `preset_digest` example prints it
//! natively, the web app computes it in the browser (`WebHandle::preset_digest`), and
//! `scripts/check_determinism.sh` requires the two to be identical and the native one to
//! equal the committed `tests/golden/preset_digest.txt`. The time with `V̇ > 0` is counted
//! ([`crate::Session::with_lyapunov_metric`]), so every law's `V` is evaluated too.

use crate::metrics::{MetricsReport, METRIC_COLUMNS};
use crate::Sample;

/// Where [`fnv1a`] starts.
pub const FNV1A_START: u64 = 0xcbf2_9ce4_8422_2325;

/// Preset `name`'s line: `<name> <run_preset(text)>`.
pub fn preset_line(name: &str, text: &str, max_steps: Option<u64>) -> String {
    format!("{name} {}", run_preset(text, max_steps))
}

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

/// Runs one preset (its TOML `text`) to its end, or for at most `max_steps` steps; its
/// line without the name: the steps run, then the final sample's and every metric's bits,
/// or `load-error …` / `sim-error …`.
pub fn run_preset(text: &str, max_steps: Option<u64>) -> String {
    let mut session = match crate::load(text) {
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

/// 64-bit FNV-1a of `bytes`, continuing from `hash` (start from [`FNV1A_START`]).
pub fn fnv1a(hash: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(hash, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}
