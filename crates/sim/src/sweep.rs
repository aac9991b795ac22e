//! Region-of-attraction sweeps: the outcome of a scenario from a grid of initial `(q1, q2)`,
//! or of any two joints' initial angles ([`Axes`]), the others as the scenario starts them.
//! Each point is independent, so callers run them in parallel (the CLI with rayon).

use crate::batch::Batch;
use crate::metrics::MetricsReport;
use crate::scenario::Scenario;
use crate::session::Session;

/// One grid point's outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepCell {
    /// Initial `q1` (degrees): the first axis's joint ([`Axes`]).
    pub q1_0_deg: f64,
    /// Initial `q2` (degrees): the second axis's joint.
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

/// The two joints a map's axes are (0-based coordinates): the first two by default; any two
/// distinct joints of the arm, the others starting at the scenario's initial values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Axes(pub usize, pub usize);

impl Default for Axes {
    fn default() -> Self {
        Self(0, 1)
    }
}

impl Axes {
    /// Checks the two joints against an arm of `dof` joints.
    ///
    /// # Errors
    /// A joint past the arm's last, or the same joint twice.
    pub fn check(self, dof: usize) -> Result<Self, String> {
        if dof < 2 {
            return Err(format!("a map needs two joints; this arm has {dof}"));
        }
        if self.0 >= dof || self.1 >= dof {
            return Err(format!(
                "joint {} is not one of this arm's joints 1 to {dof}",
                self.0.max(self.1) + 1
            ));
        }
        if self.0 == self.1 {
            return Err(format!(
                "the map's two axes are the same joint ({})",
                self.0 + 1
            ));
        }
        Ok(self)
    }

    /// The column names of the two axes in a sweep's CSV: `q1_0`, `q2_0` for the first two
    /// joints, `qI_0`, `qJ_0` (from 1) for others.
    pub fn columns(self) -> [String; 2] {
        [format!("q{}_0", self.0 + 1), format!("q{}_0", self.1 + 1)]
    }
}

/// `base` started from `q = (q1_0, q2_0, rest as in base)` (degrees).
pub fn point_scenario(base: &Scenario, q1_0_deg: f64, q2_0_deg: f64) -> Scenario {
    point_scenario_on(base, Axes::default(), q1_0_deg, q2_0_deg)
}

/// `base` started with joints `axes` at `(a, b)` (degrees), every other joint as in `base`.
pub fn point_scenario_on(base: &Scenario, axes: Axes, a_deg: f64, b_deg: f64) -> Scenario {
    let mut sc = base.clone();
    let mut q: Vec<f64> = sc.initial_q_rad().iter().map(|v| v.to_degrees()).collect();
    if axes.0 < q.len() && axes.1 < q.len() {
        q[axes.0] = a_deg;
        q[axes.1] = b_deg;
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

/// A map's cells as one 64-bit FNV-1a digest (hex) of their exact bits: each cell's start,
/// class and settling time (`f64::to_bits`), an unknown cell as a marker. Equal digests:
/// the same cells bit for bit; the browser's map is checked against the native one so.
pub fn cells_digest(cells: &[Option<SweepCell>]) -> String {
    use crate::digest::{fnv1a, FNV1A_START};
    let digest = cells.iter().fold(FNV1A_START, |h, cell| match cell {
        None => fnv1a(h, b"?"),
        Some(c) => {
            let mut bytes = Vec::with_capacity(27);
            bytes.extend_from_slice(&c.q1_0_deg.to_bits().to_le_bytes());
            bytes.extend_from_slice(&c.q2_0_deg.to_bits().to_le_bytes());
            bytes.push(u8::from(c.settled));
            bytes.push(u8::from(c.diverged));
            bytes.push(u8::from(c.settling_s.is_some()));
            bytes.extend_from_slice(&c.settling_s.unwrap_or(0.0).to_bits().to_le_bytes());
            fnv1a(h, &bytes)
        }
    });
    format!("{digest:016x}")
}

/// Runs `base` from `q = (q1_0, q2_0, rest as in base)` (degrees) to its end.
pub fn run_point(base: &Scenario, q1_0_deg: f64, q2_0_deg: f64) -> SweepCell {
    run_point_on(base, Axes::default(), q1_0_deg, q2_0_deg)
}

/// Runs `base` with joints `axes` started at `(a, b)` (degrees) to its end; the cell's
/// `q1_0_deg`, `q2_0_deg` are `a`, `b`.
pub fn run_point_on(base: &Scenario, axes: Axes, a_deg: f64, b_deg: f64) -> SweepCell {
    let sc = point_scenario_on(base, axes, a_deg, b_deg);
    let outcome = Session::new(&sc).ok().and_then(|mut s| s.run_to_end().ok());
    SweepCell::from_report(a_deg, b_deg, outcome.as_ref())
}

/// The batch engine for a sweep of `base` (`Err`: run the points with [`run_point`]).
///
/// # Errors
/// The scenario does not build, or the batch engine does not run it.
pub fn batch_for(base: &Scenario) -> Result<Batch, String> {
    let session = Session::new(base).map_err(|e| e.to_string())?;
    Batch::new(&session).map_err(|e| e.to_string())
}

/// [`batch_for`] where its lanes are faster than the scalar engine
/// ([`Batch::faster_than_scalar`]): what a map on the CPU runs with (`Err`: why not).
///
/// # Errors
/// As [`batch_for`], or the lanes would be slower.
pub fn cpu_batch_for(base: &Scenario) -> Result<Batch, String> {
    let batch = batch_for(base)?;
    if batch.faster_than_scalar() {
        Ok(batch)
    } else {
        Err("an arm on the tree algorithms: its lanes are no faster".into())
    }
}

/// [`run_point`] for many points with the batch engine, the same cells bit for bit.
pub fn run_points(batch: &Batch, base: &Scenario, points: &[(f64, f64)]) -> Vec<SweepCell> {
    run_points_on(batch, base, Axes::default(), points)
}

/// [`run_point_on`] for many points with the batch engine, the same cells bit for bit.
pub fn run_points_on(
    batch: &Batch,
    base: &Scenario,
    axes: Axes,
    points: &[(f64, f64)],
) -> Vec<SweepCell> {
    // Each start is read through the scenario, as the scalar run reads it; a start that does
    // not build is a cell that did not settle.
    let starts: Vec<Option<(Vec<f64>, Vec<f64>)>> = points
        .iter()
        .map(|&(a, b)| batch.start_of(&point_scenario_on(base, axes, a, b)))
        .collect();
    cells_of_starts(points, &starts, |runnable| batch.run(runnable))
}

/// The cells of `points` whose starts are `starts` (`None`: the start did not build, a
/// cell that did not settle), the runnable starts run by `run` in order (the batch engine's
/// lanes, or the GPU's trajectories).
pub fn cells_of_starts(
    points: &[(f64, f64)],
    starts: &[Option<(Vec<f64>, Vec<f64>)>],
    run: impl FnOnce(&[(Vec<f64>, Vec<f64>)]) -> Vec<crate::batch::LaneOutcome>,
) -> Vec<SweepCell> {
    let runnable: Vec<(Vec<f64>, Vec<f64>)> = starts.iter().flatten().cloned().collect();
    let mut outcomes = run(&runnable).into_iter();
    points
        .iter()
        .zip(starts)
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
