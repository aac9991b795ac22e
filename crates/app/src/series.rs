//! Recorded samples of a run, kept on the CPU in world units, shared with the GPU upload.
//!
//! Every series is append-only until a reset; the paint callbacks upload only the samples
//! added since their last upload (see [`crate::gpu`]).

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex, MutexGuard};

/// One recorded curve.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum SeriesKey {
    /// Joint angle (deg) over time.
    Q(usize),
    /// Desired angle (deg) over time.
    QRef(usize),
    /// Tracking error `e = q − q_ref` (deg) over time.
    Error(usize),
    /// Commanded torque (N m) over time.
    TauCmd(usize),
    /// Applied torque (N m) over time.
    Tau(usize),
    /// Phase plane: `(e, ė)` in (deg, deg/s).
    Phase(usize),
    /// Lyapunov function over time.
    V,
    /// `log10 V` over time.
    VLog10,
    /// `V̇` over time.
    Vdot,
    /// Spoon-tip path, actual (m, in the arm view's projection).
    Tip,
    /// Spoon-tip path, desired.
    TipRef,
}

/// A curve's samples and bounds.
#[derive(Clone, Debug, Default)]
pub struct Series {
    pub points: Vec<[f32; 2]>,
    pub min: [f32; 2],
    pub max: [f32; 2],
}

impl Series {
    fn push(&mut self, p: [f32; 2]) {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return;
        }
        if self.points.is_empty() {
            self.min = p;
            self.max = p;
        } else {
            for i in 0..2 {
                self.min[i] = self.min[i].min(p[i]);
                self.max[i] = self.max[i].max(p[i]);
            }
        }
        self.points.push(p);
    }
}

/// All curves of a run, with a generation counter bumped at every reset.
#[derive(Debug, Default)]
pub struct SeriesStore {
    pub generation: u64,
    pub series: BTreeMap<SeriesKey, Series>,
    /// Intervals `[t0, t1]` (s) where `V̇ > 0`; the last one may still be open.
    pub vdot_positive: Vec<[f64; 2]>,
    vdot_open: bool,
}

impl SeriesStore {
    /// Forgets everything (a reset).
    pub fn clear(&mut self) {
        self.generation += 1;
        self.series.clear();
        self.vdot_positive.clear();
        self.vdot_open = false;
    }

    /// Appends one point to a curve (non-finite points are skipped).
    pub fn push(&mut self, key: SeriesKey, p: [f32; 2]) {
        self.series.entry(key).or_default().push(p);
    }

    /// Records the sign of `V̇` at time `t_s`.
    pub fn push_vdot_sign(&mut self, t_s: f64, positive: bool) {
        match (positive, self.vdot_open) {
            (true, false) => {
                self.vdot_positive.push([t_s, t_s]);
                self.vdot_open = true;
            }
            (true, true) => {
                if let Some(last) = self.vdot_positive.last_mut() {
                    last[1] = t_s;
                }
            }
            (false, true) => {
                if let Some(last) = self.vdot_positive.last_mut() {
                    last[1] = t_s;
                }
                self.vdot_open = false;
            }
            (false, false) => {}
        }
    }

    /// Number of samples of a curve.
    pub fn len(&self, key: SeriesKey) -> usize {
        self.series.get(&key).map_or(0, |s| s.points.len())
    }

    /// Bounds of a curve, if it has samples.
    pub fn bounds(&self, key: SeriesKey) -> Option<([f32; 2], [f32; 2])> {
        self.series
            .get(&key)
            .filter(|s| !s.points.is_empty())
            .map(|s| (s.min, s.max))
    }

    /// The last sample of a curve.
    pub fn last(&self, key: SeriesKey) -> Option<[f32; 2]> {
        self.series.get(&key).and_then(|s| s.points.last().copied())
    }
}

/// The store shared by the app and the paint callbacks.
#[derive(Clone, Debug, Default)]
pub struct SharedSeries(Arc<Mutex<SeriesStore>>);

impl SharedSeries {
    /// Locks the store (a poisoned lock still holds valid data: every write is one push).
    pub fn lock(&self) -> MutexGuard<'_, SeriesStore> {
        self.0
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}
