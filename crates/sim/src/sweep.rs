//! Region-of-attraction sweeps: the outcome of a scenario from a grid of initial `(q1, q2)`.
//! Each point is independent, so callers run them in parallel (the CLI with rayon).

use crate::batch::Batch;
use crate::metrics::MetricsReport;
use crate::scenario::Scenario;
use crate::session::Session;

/// One grid point's outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepCell {
    /// Initial `q1` (degrees).
    pub q1_0_deg: f64,
    /// Initial `q2` (degrees).
    pub q2_0_deg: f64,
    /// Every joint below the settling threshold at the end of the run (and no divergence).
    pub settled: bool,
    /// Largest per-joint settling time (s), when settled.
    pub settling_s: Option<f64>,
    /// The run stopped early: it diverged (or the start did not build).
    pub diverged: bool,
}

/// Grid coordinates: `n` points over [−180°, 180°], ends included (0 for `n = 1`).
pub fn axis(n: u32) -> Vec<f64> {
    if n <= 1 {
        return vec![0.0];
    }
    (0..n)
        .map(|i| -180.0 + 360.0 * f64::from(i) / f64::from(n - 1))
        .collect()
}

/// Every `(q1_0, q2_0)` of an `n × n` grid, row-major in `q1`.
pub fn grid(n: u32) -> Vec<(f64, f64)> {
    let ax = axis(n);
    ax.iter()
        .flat_map(|&a| ax.iter().map(move |&b| (a, b)))
        .collect()
}

/// `base` started from `q = (q1_0, q2_0, rest as in base)` (degrees).
pub fn point_scenario(base: &Scenario, q1_0_deg: f64, q2_0_deg: f64) -> Scenario {
    let mut sc = base.clone();
    let mut q: Vec<f64> = sc.initial_q_rad().iter().map(|v| v.to_degrees()).collect();
    if q.len() >= 2 {
        q[0] = q1_0_deg;
        q[1] = q2_0_deg;
    }
    sc.set_initial_q_deg(q);
    sc
}

impl SweepCell {
    /// The cell of the run from `(q1_0, q2_0)` (degrees) given its metrics at the end;
    /// `None`: it diverged or did not build. Settled means every joint has a settling time;
    /// the cell's settling time is the largest.
    pub fn from_report(q1_0_deg: f64, q2_0_deg: f64, report: Option<&MetricsReport>) -> Self {
        let (settled, settling_s) = match report {
            Some(m) => {
                let settled = m.joints.iter().all(|j| j.settling_s.is_some());
                let t = m
                    .joints
                    .iter()
                    .filter_map(|j| j.settling_s)
                    .fold(0.0_f64, f64::max);
                (settled, settled.then_some(t))
            }
            None => (false, None),
        };
        Self {
            q1_0_deg,
            q2_0_deg,
            settled,
            settling_s,
            diverged: report.is_none(),
        }
    }
}

/// Runs `base` from `q = (q1_0, q2_0, rest as in base)` (degrees) to its end.
pub fn run_point(base: &Scenario, q1_0_deg: f64, q2_0_deg: f64) -> SweepCell {
    let sc = point_scenario(base, q1_0_deg, q2_0_deg);
    let outcome = Session::new(&sc).ok().and_then(|mut s| s.run_to_end().ok());
    SweepCell::from_report(q1_0_deg, q2_0_deg, outcome.as_ref())
}

/// The batch engine for a sweep of `base` (`Err`: run the points with [`run_point`]).
///
/// # Errors
/// The scenario does not build, or the batch engine does not run it.
pub fn batch_for(base: &Scenario) -> Result<Batch, String> {
    let session = Session::new(base).map_err(|e| e.to_string())?;
    Batch::new(&session).map_err(|e| e.to_string())
}

/// [`run_point`] for many points with the batch engine, the same cells bit for bit.
pub fn run_points(batch: &Batch, base: &Scenario, points: &[(f64, f64)]) -> Vec<SweepCell> {
    // Each start is read through the scenario, as the scalar run reads it; a start that does
    // not build is a cell that did not settle.
    let starts: Vec<Option<(Vec<f64>, Vec<f64>)>> = points
        .iter()
        .map(|&(a, b)| batch.start_of(&point_scenario(base, a, b)))
        .collect();
    let runnable: Vec<(Vec<f64>, Vec<f64>)> = starts.iter().flatten().cloned().collect();
    let mut outcomes = batch.run(&runnable).into_iter();
    points
        .iter()
        .zip(&starts)
        .map(|(&(a, b), start)| {
            let outcome = start.as_ref().and_then(|_| outcomes.next());
            let settling_s = outcome.as_ref().and_then(|o| o.settled_s());
            SweepCell {
                q1_0_deg: a,
                q2_0_deg: b,
                settled: settling_s.is_some(),
                settling_s,
                diverged: outcome.is_none_or(|o| o.failure.is_some()),
            }
        })
        .collect()
}
