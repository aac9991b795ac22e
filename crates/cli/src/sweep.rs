//! `brazo sweep`: region-of-attraction map over initial `(q1, q2)`.

use std::io::Write as _;
use std::path::Path;

use anyhow::Context as _;
use brazo_sim::Session;
use rayon::prelude::*;

/// One grid point's outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    pub q1_0_deg: f64,
    pub q2_0_deg: f64,
    /// Every joint below the settling threshold at the end of the run.
    pub settled: bool,
    /// Largest per-joint settling time (s), when settled.
    pub settling_s: Option<f64>,
}

/// Grid coordinates: `n` points over [−180°, 180°], ends included (0 for `n = 1`).
pub fn axis(n: u32) -> Vec<f64> {
    if n == 1 {
        return vec![0.0];
    }
    (0..n).map(|i| -180.0 + 360.0 * f64::from(i) / f64::from(n - 1)).collect()
}

/// Runs the sweep (in parallel on the current rayon pool).
pub fn run_grid(base: &brazo_sim::Scenario, n: u32) -> anyhow::Result<Vec<Cell>> {
    let dof = base.dof();
    // Validate once so a bad file fails with its own message, not N² times.
    Session::new(base)?;
    let ax = axis(n);
    let points: Vec<(f64, f64)> = ax.iter().flat_map(|&a| ax.iter().map(move |&b| (a, b))).collect();
    let cells = points
        .par_iter()
        .map(|&(a, b)| {
            let mut sc = base.clone();
            let mut q = match (&sc.initial.q_deg, &sc.initial.q_rad) {
                (Some(d), _) => d.clone(),
                (None, Some(r)) => r.iter().map(|v| v.to_degrees()).collect(),
                (None, None) => vec![0.0; dof],
            };
            q[0] = a;
            q[1] = b;
            sc.initial.q_deg = Some(q);
            sc.initial.q_rad = None;
            let outcome = Session::new(&sc).map_err(anyhow::Error::from).and_then(|mut s| Ok(s.run_to_end()?));
            let (settled, settling_s) = match outcome {
                Ok(m) => {
                    let settled = m.joints.iter().all(|j| j.settling_s.is_some());
                    let t = m.joints.iter().filter_map(|j| j.settling_s).fold(0.0_f64, f64::max);
                    (settled, settled.then_some(t))
                }
                Err(_) => (false, None),
            };
            Cell {
                q1_0_deg: a,
                q2_0_deg: b,
                settled,
                settling_s,
            }
        })
        .collect();
    Ok(cells)
}

pub fn sweep(file: &Path, grid: u32, csv: Option<&Path>, threads: Option<usize>) -> anyhow::Result<()> {
    let scenario = crate::load_scenario(file)?;
    if scenario.dof() < 2 {
        anyhow::bail!("sweep needs at least two joints");
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .context("starting worker threads")?;
    let started = std::time::Instant::now();
    let cells = pool.install(|| run_grid(&scenario, grid))?;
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
