//! Runs every scenario preset to its end (as `brazo run` does) and prints one line per preset
//! ([`brazo_sim::digest`]: its name, the steps run and the exact bits of the final state and of
//! every metric), then a digest line over all of them. `scripts/check_determinism.sh` runs it
//! and compares its lines with the browser's and with `tests/golden/preset_digest.txt`.
//!
//! `cargo run --release -p brazo-sim --example preset_digest`. `BRAZO_DIGEST_MAX_STEPS=N` stops
//! each run after at most `N` steps (for a quick look; the check runs every preset to its end).
//! Timings go to stderr, so that stdout depends only on the arithmetic.

use std::io::Write as _;
use std::process::ExitCode;
use std::time::Instant;

use brazo_sim::digest::{fnv1a, preset_line, FNV1A_START};
use brazo_sim::presets::PRESETS;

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
    let mut hash = FNV1A_START;
    let started = Instant::now();
    for (name, text) in PRESETS {
        let t = Instant::now();
        let line = preset_line(name, text, max_steps);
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
