//! The region-of-attraction map's nested grids and their refinement: a map of `2^L + 1`
//! points per axis over [−180°, 180°]² computed level by level (`2^k + 1` points, each level
//! adding only the points the coarser ones lack), and, past the coarse levels, either every
//! point ([`Refinement::Exact`]) or only the points where the basin's picture changes
//! ([`Refinement::Basin`]): a point whose coarser neighbours agree in class (settled, not
//! settled, diverged) and in settling time within a tolerance is interpolated from them, not
//! run. The app's map and [`refine_map`] (tests, the bench) share these rules.

use crate::sweep::SweepCell;

/// The coarsest level: `2^2 + 1 = 5` points per axis.
pub const FIRST_LEVEL: u32 = 2;
/// The finest level [`Refinement::Basin`] still computes whole: `2^4 + 1 = 17` points per axis.
pub const COARSE_LEVEL: u32 = 4;
/// The finest levels offered: 9 to 513 points per axis.
pub const LEVELS: std::ops::RangeInclusive<u32> = 3..=9;
/// The default finest level: 65 points per axis.
pub const DEFAULT_LEVEL: u32 = 6;

/// Points per axis of level `k`.
pub fn points_per_axis(k: u32) -> usize {
    (1 << k) + 1
}

/// Angle (degrees) of index `i` on an axis of `n` points.
pub fn angle_deg(i: usize, n: usize) -> f64 {
    if n <= 1 {
        return 0.0;
    }
    -180.0 + 360.0 * i as f64 / (n - 1) as f64
}

/// The finest-grid indices `(i, j)` that level `k` adds to the coarser levels of a map whose
/// finest level is `finest`, in row-major order (level [`FIRST_LEVEL`] adds all of its own).
pub fn new_points(k: u32, finest: u32) -> Vec<(usize, usize)> {
    let n = points_per_axis(k);
    let shift = finest - k;
    let mut out = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let coarser = k > FIRST_LEVEL && i % 2 == 0 && j % 2 == 0;
            if !coarser {
                out.push((i << shift, j << shift));
            }
        }
    }
    out
}

/// How the levels past [`COARSE_LEVEL`] are computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Refinement {
    /// Every point is run.
    Exact,
    /// A point is run only where its coarser neighbours differ in class, or in settling time
    /// by more than `tolerance_s`; elsewhere it takes their class and mean settling time.
    Basin {
        /// Settling times this close count as the same (s).
        tolerance_s: f64,
    },
}

impl Refinement {
    /// The basin rule with the default tolerance for runs of `horizon_s`: 2 % of it.
    pub fn basin_for(horizon_s: f64) -> Self {
        Self::Basin {
            tolerance_s: 0.02 * horizon_s,
        }
    }
}

/// A point's class: settled, not settled by the end, diverged.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Class {
    /// Every joint settled.
    Settled,
    /// Still moving (or off the target) at the end, without diverging.
    NotSettled,
    /// The run diverged or its start did not build.
    Diverged,
}

impl Class {
    /// The class of a cell.
    pub fn of(c: &SweepCell) -> Self {
        match (c.settling_s, c.diverged) {
            (Some(_), _) => Self::Settled,
            (None, true) => Self::Diverged,
            (None, false) => Self::NotSettled,
        }
    }
}

/// What a level asks for: the points to run, and the others with the cells interpolated for
/// them.
#[derive(Clone, Debug, Default)]
pub struct LevelPlan {
    /// Finest-grid indices to run.
    pub compute: Vec<(usize, usize)>,
    /// Finest-grid indices and their interpolated cells.
    pub interpolate: Vec<((usize, usize), SweepCell)>,
}

/// The plan of level `k` of a map of finest level `finest`, given the cells of the coarser
/// levels (`cells`, finest grid, row-major in the first axis).
///
/// # Panics
/// When a coarser level's cell is missing (the levels are planned in order).
pub fn plan_level(
    k: u32,
    finest: u32,
    cells: &[Option<SweepCell>],
    refinement: Refinement,
) -> LevelPlan {
    let points = new_points(k, finest);
    let tolerance_s = match refinement {
        Refinement::Basin { tolerance_s } if k > COARSE_LEVEL => tolerance_s,
        _ => {
            return LevelPlan {
                compute: points,
                interpolate: Vec::new(),
            }
        }
    };
    let n = points_per_axis(finest);
    let h = 1 << (finest - k);
    let mut plan = LevelPlan::default();
    for (i, j) in points {
        // The coarser level's points around (i, j): two along an edge, four at a centre.
        let di: &[isize] = if (i / h) % 2 == 1 { &[-1, 1] } else { &[0] };
        let dj: &[isize] = if (j / h) % 2 == 1 { &[-1, 1] } else { &[0] };
        let mut parents = Vec::with_capacity(4);
        for &a in di {
            for &b in dj {
                let (pi, pj) = (
                    i.wrapping_add_signed(a * h as isize),
                    j.wrapping_add_signed(b * h as isize),
                );
                let cell = cells[pi * n + pj]
                    .as_ref()
                    .expect("the coarser levels are complete");
                parents.push(cell);
            }
        }
        match agreeing(&parents, tolerance_s) {
            Some((diverged, settling_s)) => {
                let (a, b) = (angle_deg(i, n), angle_deg(j, n));
                plan.interpolate.push((
                    (i, j),
                    SweepCell {
                        q1_0_deg: a,
                        q2_0_deg: b,
                        settled: settling_s.is_some(),
                        settling_s,
                        diverged,
                    },
                ));
            }
            None => plan.compute.push((i, j)),
        }
    }
    plan
}

/// Whether `parents` agree (one class, settling times within `tolerance_s`): then the class's
/// `diverged` and the mean settling time.
fn agreeing(parents: &[&SweepCell], tolerance_s: f64) -> Option<(bool, Option<f64>)> {
    let first = parents.first()?;
    let class = Class::of(first);
    if parents.iter().any(|c| Class::of(c) != class) {
        return None;
    }
    let times: Vec<f64> = parents.iter().filter_map(|c| c.settling_s).collect();
    let settling_s = if times.is_empty() {
        None
    } else {
        let (lo, hi) = times
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &t| {
                (lo.min(t), hi.max(t))
            });
        if hi - lo > tolerance_s {
            return None;
        }
        Some(times.iter().sum::<f64>() / times.len() as f64)
    };
    Some((class == Class::Diverged, settling_s))
}

/// A whole map, refined.
#[derive(Clone, Debug)]
pub struct RefinedMap {
    /// Points per axis.
    pub n: usize,
    /// Every cell (row-major in the first axis).
    pub cells: Vec<SweepCell>,
    /// Which cells were interpolated, not run.
    pub interpolated: Vec<bool>,
}

impl RefinedMap {
    /// The cells run.
    pub fn computed(&self) -> usize {
        self.interpolated.iter().filter(|&&i| !i).count()
    }

    /// The cells whose class differs from `other`'s (a map of the same grid).
    pub fn classes_differing(&self, other: &Self) -> usize {
        self.cells
            .iter()
            .zip(&other.cells)
            .filter(|(a, b)| Class::of(a) != Class::of(b))
            .count()
    }
}

/// The map of finest level `finest` under `refinement`, level by level; `run` computes a
/// level's points (angles in degrees) in their order.
pub fn refine_map(
    finest: u32,
    refinement: Refinement,
    mut run: impl FnMut(&[(f64, f64)]) -> Vec<SweepCell>,
) -> RefinedMap {
    let n = points_per_axis(finest);
    let mut cells: Vec<Option<SweepCell>> = vec![None; n * n];
    let mut interpolated = vec![false; n * n];
    for k in FIRST_LEVEL..=finest {
        let plan = plan_level(k, finest, &cells, refinement);
        let angles: Vec<(f64, f64)> = plan
            .compute
            .iter()
            .map(|&(i, j)| (angle_deg(i, n), angle_deg(j, n)))
            .collect();
        for (&(i, j), cell) in plan.compute.iter().zip(run(&angles)) {
            cells[i * n + j] = Some(cell);
        }
        for ((i, j), cell) in plan.interpolate {
            cells[i * n + j] = Some(cell);
            interpolated[i * n + j] = true;
        }
    }
    RefinedMap {
        n,
        cells: cells
            .into_iter()
            .map(|c| c.expect("every level planned"))
            .collect(),
        interpolated,
    }
}
