//! `brazo sweep`: region-of-attraction map over initial `(q1, q2)`.

use std::io::Write as _;
use std::path::Path;

use anyhow::Context as _;
use brazo_sim::sweep::{grid, run_point, SweepCell};
use rayon::prelude::*;

/// Runs the sweep (in parallel on the current rayon pool).
/// `base` has been validated and built once by the caller.
pub fn run_grid(base: &brazo_sim::Scenario, n: u32) -> Vec<SweepCell> {
    grid(n)
        .par_iter()
        .map(|&(a, b)| run_point(base, a, b))
        .collect()
}

pub fn sweep(
    file: &Path,
    grid: u32,
    csv: Option<&Path>,
    threads: Option<usize>,
) -> anyhow::Result<()> {
    let scenario = crate::load_scenario(file)?.scenario;
    if scenario.dof() < 2 {
        anyhow::bail!("sweep needs at least two joints");
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .context("starting worker threads")?;
    let started = std::time::Instant::now();
    let cells = pool.install(|| run_grid(&scenario, grid));
    let elapsed = started.elapsed().as_secs_f64();
    let out: Box<dyn std::io::Write> = match csv {
        Some(p) => Box::new(std::io::BufWriter::new(
            std::fs::File::create(p).with_context(|| format!("cannot create {}", p.display()))?,
        )),
        None => Box::new(std::io::stdout().lock()),
    };
    let mut w = csv::Writer::from_writer(out);
    w.write_record(["q1_0", "q2_0", "settled", "settling_s"])?;
    for c in &cells {
        w.write_record([
            c.q1_0_deg.to_string(),
            c.q2_0_deg.to_string(),
            c.settled.to_string(),
            c.settling_s.map(|t| t.to_string()).unwrap_or_default(),
        ])?;
    }
    w.flush()?;
    let settled = cells.iter().filter(|c| c.settled).count();
    let mut err = std::io::stderr().lock();
    writeln!(
        err,
        "{settled} of {} initial conditions settled (|e| < {} rad at the end); {:.1} runs/s on {} threads",
        cells.len(),
        scenario.metrics.settle_threshold_rad,
        cells.len() as f64 / elapsed.max(1e-9),
        pool.current_num_threads()
    )?;
    Ok(())
}
