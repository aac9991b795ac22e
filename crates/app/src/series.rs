//! Recorded samples of a run, kept on the CPU in world units, shared with the GPU upload.
//!
//! Bounded by design: a curve keeps at most [`SERIES_CAPACITY`] points (its oldest half is
//! compacted when it is full, see [`Series`]) and the `V̇ > 0` intervals at most
//! [`VDOT_INTERVALS_CAPACITY`], so an hour-long run at any speed holds a few MiB. Between
//! compactions a curve is append-only: the paint callbacks upload only the samples added since
//! their last upload, and a whole curve again after its [`Series::compactions`] changed (see
//! [`crate::gpu`]).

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

/// Most points a curve keeps; see [`Series`] for what happens when it is full.
pub const SERIES_CAPACITY: usize = 1 << 16;
/// Most `V̇ > 0` intervals kept; see [`SeriesStore::vdot_positive`].
pub const VDOT_INTERVALS_CAPACITY: usize = 4096;
/// Consecutive points reduced to two when the oldest half of a curve is compacted.
const GROUP: usize = 4;
const _: () = assert!((SERIES_CAPACITY / 2).is_multiple_of(GROUP) && SERIES_CAPACITY >= 2 * GROUP);

impl SeriesKey {
    /// Whether the curve's x is the run's time (monotonic), as opposed to an XY curve (the phase
    /// plane, the tip paths).
    pub fn is_time_series(self) -> bool {
        !matches!(self, Self::Phase(_) | Self::Tip | Self::TipRef)
    }
}

/// A curve's samples and bounds, bounded by design: at most [`SERIES_CAPACITY`] points.
///
/// When a push finds the curve full, its oldest half is compacted to a quarter of the capacity
/// and the newest half stays at full resolution, so that the last [`SERIES_CAPACITY`]` / 2` points
/// pushed are always kept exactly (chattering in the last seconds stays visible as recorded).
/// A time series keeps, of every 4 consecutive old points, the lowest and the highest one in time
/// order (the first and last when all 4 are level), so that the envelope survives any number of
/// compactions; an XY curve keeps every other old point. Both keep 2 points of every 4, so curves
/// pushed together keep equal lengths and an index still names the same group of samples in each
/// of them, to within the group. Older history thus gets coarser by halves; `min` and `max` stay
/// the bounds of everything pushed since the last reset.
#[derive(Clone, Debug, Default)]
pub struct Series {
    pub points: Vec<[f32; 2]>,
    pub min: [f32; 2],
    pub max: [f32; 2],
    /// Bumped at every compaction, i.e. whenever points already handed out (uploaded) change:
    /// a consumer that saw another value must read the curve again from the start.
    pub compactions: u64,
    /// How the oldest half is compacted (see [`SeriesKey::is_time_series`]).
    time_series: bool,
}

impl Series {
    /// An empty curve, compacted as `key` requires.
    pub fn for_key(key: SeriesKey) -> Self {
        Self {
            time_series: key.is_time_series(),
            ..Self::default()
        }
    }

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
        if self.points.len() >= SERIES_CAPACITY {
            self.compact();
        }
        self.points.push(p);
    }

    /// Halves the oldest half of the points (see [`Series`]); O(capacity), once every
    /// `SERIES_CAPACITY / 4` pushes.
    fn compact(&mut self) {
        let half = self.points.len() / 2 / GROUP * GROUP;
        let mut kept = 0;
        for g in 0..half / GROUP {
            let start = g * GROUP;
            let mut group = [[0.0f32; 2]; GROUP];
            group.copy_from_slice(&self.points[start..start + GROUP]);
            let pair = if self.time_series {
                min_max_in_order(&group)
            } else {
                [group[0], group[2]]
            };
            self.points[kept..kept + 2].copy_from_slice(&pair);
            kept += 2;
        }
        self.points.drain(kept..half);
        self.compactions += 1;
    }
}

/// The lowest and the highest point of a group in the order they occurred; the first and the
/// last when the group is level.
fn min_max_in_order(group: &[[f32; 2]; GROUP]) -> [[f32; 2]; 2] {
    let (mut lo, mut hi) = (0, 0);
    for (i, p) in group.iter().enumerate() {
        if p[1] < group[lo][1] {
            lo = i;
        }
        if p[1] > group[hi][1] {
            hi = i;
        }
    }
    if lo == hi {
        (lo, hi) = (0, GROUP - 1);
    }
    [group[lo.min(hi)], group[lo.max(hi)]]
}

/// Merges the intervals separated by the smallest gaps until at most `target` remain; the union
/// only grows, so every instant covered before is covered after. Intervals must be sorted.
fn merge_closest(intervals: &mut Vec<[f64; 2]>, target: usize) {
    let n = intervals.len();
    if n <= target || n < 2 {
        return;
    }
    let merges = n - target.max(1);
    // Gap i lies between intervals i and i + 1; ties go to the older gap.
    let mut gaps: Vec<(f64, usize)> = intervals
        .windows(2)
        .enumerate()
        .map(|(i, w)| (w[1][0] - w[0][1], i))
        .collect();
    gaps.select_nth_unstable_by(merges - 1, |a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut merge_into_previous = vec![false; n];
    for &(_, i) in &gaps[..merges] {
        merge_into_previous[i + 1] = true;
    }
    let mut merged: Vec<[f64; 2]> = Vec::with_capacity(target);
    for (interval, merge) in intervals.iter().zip(merge_into_previous) {
        match merged.last_mut() {
            Some(last) if merge => last[1] = last[1].max(interval[1]),
            _ => merged.push(*interval),
        }
    }
    *intervals = merged;
}

/// All curves of a run, with a generation counter bumped at every reset.
#[derive(Debug, Default)]
pub struct SeriesStore {
    pub generation: u64,
    pub series: BTreeMap<SeriesKey, Series>,
    /// Intervals `[t0, t1]` (s) where `V̇ > 0`, sorted; the last one may still be open. At most
    /// [`VDOT_INTERVALS_CAPACITY`]: when full, the intervals separated by the smallest gaps are
    /// merged down to half of it (their union still covers every instant where `V̇ > 0`).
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
        self.series
            .entry(key)
            .or_insert_with(|| Series::for_key(key))
            .push(p);
    }

    /// Records the sign of `V̇` at time `t_s` (a non-finite time is ignored).
    pub fn push_vdot_sign(&mut self, t_s: f64, positive: bool) {
        if !t_s.is_finite() {
            return;
        }
        match (positive, self.vdot_open) {
            (true, false) => {
                if self.vdot_positive.len() >= VDOT_INTERVALS_CAPACITY {
                    merge_closest(&mut self.vdot_positive, VDOT_INTERVALS_CAPACITY / 2);
                }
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

    /// Number of points a curve holds (at most [`SERIES_CAPACITY`]).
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic chattering torque: a slow sine plus a ±1 switching term whose sign
    /// changes at irregular steps.
    fn chatter(i: usize) -> f32 {
        let t = i as f32 * 1e-3;
        let switching = if (i * 7919 / 3).is_multiple_of(2) {
            1.0
        } else {
            -1.0
        };
        0.5 * (0.1 * t).sin() + switching * (1.0 + (i % 13) as f32 * 0.01)
    }

    #[test]
    fn ten_million_points_stay_bounded_with_exact_bounds_and_an_exact_tail() {
        let mut store = SeriesStore::default();
        let n = 10_000_000;
        let key = SeriesKey::Tau(0);
        let mut lo = [f32::INFINITY; 2];
        let mut hi = [f32::NEG_INFINITY; 2];
        let mut max_len = 0;
        for i in 0..n {
            let p = [i as f32 * 1e-3, chatter(i)];
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
            store.push(key, p);
            max_len = max_len.max(store.len(key));
        }
        assert!(max_len <= SERIES_CAPACITY, "{max_len}");
        assert_eq!(store.bounds(key), Some((lo, hi)));
        let s = &store.series[&key];
        assert!(s.compactions > 100, "{}", s.compactions);
        // The newest half is exactly the last points pushed.
        let half = SERIES_CAPACITY / 2;
        let tail: Vec<[f32; 2]> = (n - half..n)
            .map(|i| [i as f32 * 1e-3, chatter(i)])
            .collect();
        assert_eq!(&s.points[s.points.len() - half..], &tail[..]);
        // Still in time order; the oldest point is still the first one pushed.
        assert!(s.points.windows(2).all(|w| w[0][0] <= w[1][0]));
        assert_eq!(s.points[0], [0.0, chatter(0)]);
        assert_eq!(store.last(key), tail.last().copied());
    }

    #[test]
    fn the_envelope_of_chattering_survives_compaction() {
        let mut series = Series::for_key(SeriesKey::TauCmd(1));
        let n = 20 * SERIES_CAPACITY;
        let points: Vec<[f32; 2]> = (0..n).map(|i| [i as f32 * 1e-3, chatter(i)]).collect();
        for p in &points {
            series.push(*p);
        }
        // Over every stretch of old history, the kept points reach the same extremes as the
        // pushed ones: compare per block of 4096 pushed samples.
        let block = 4096;
        let oldest_raw = n - SERIES_CAPACITY / 2;
        for b in 0..oldest_raw / block {
            let (t0, t1) = (points[b * block][0], points[(b + 1) * block - 1][0]);
            let extremes = |pts: &mut dyn Iterator<Item = f32>| {
                pts.fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), y| {
                    (lo.min(y), hi.max(y))
                })
            };
            let pushed = extremes(&mut points[b * block..(b + 1) * block].iter().map(|p| p[1]));
            let kept = extremes(
                &mut series
                    .points
                    .iter()
                    .filter(|p| p[0] >= t0 && p[0] <= t1)
                    .map(|p| p[1]),
            );
            assert_eq!(kept, pushed, "block {b}");
        }
        assert_eq!(
            series.min[1],
            points.iter().map(|p| p[1]).fold(f32::INFINITY, f32::min)
        );
    }

    #[test]
    fn xy_curves_keep_every_other_old_point_and_stay_aligned_with_time_series() {
        let mut store = SeriesStore::default();
        let n = SERIES_CAPACITY + 1;
        for i in 0..n {
            let t = i as f32;
            store.push(SeriesKey::Q(0), [t, chatter(i)]);
            store.push(SeriesKey::Phase(0), [chatter(i), t]);
        }
        let phase = &store.series[&SeriesKey::Phase(0)];
        assert_eq!(phase.compactions, 1);
        assert_eq!(store.len(SeriesKey::Phase(0)), store.len(SeriesKey::Q(0)));
        let quarter = SERIES_CAPACITY / 4;
        for (j, p) in phase.points[..quarter].iter().enumerate() {
            assert_eq!(p[1], (2 * j) as f32, "kept point {j}");
        }
        assert_eq!(phase.points[quarter][1], (SERIES_CAPACITY / 2) as f32);
        // Index j of the time series lies in the same group of 4 samples.
        let q = &store.series[&SeriesKey::Q(0)];
        for j in 0..quarter {
            assert_eq!(q.points[j][0] as usize / 4, j / 2, "index {j}");
        }
    }

    #[test]
    fn level_groups_keep_their_first_and_last_point() {
        let group = [[0.0, 5.0], [1.0, 5.0], [2.0, 5.0], [3.0, 5.0]];
        assert_eq!(min_max_in_order(&group), [[0.0, 5.0], [3.0, 5.0]]);
        let group = [[0.0, 1.0], [1.0, 9.0], [2.0, -3.0], [3.0, 2.0]];
        assert_eq!(min_max_in_order(&group), [[1.0, 9.0], [2.0, -3.0]]);
    }

    #[test]
    fn keys_know_whether_they_are_time_series() {
        assert!(SeriesKey::Q(0).is_time_series() && SeriesKey::VLog10.is_time_series());
        assert!(!SeriesKey::Phase(1).is_time_series());
        assert!(!SeriesKey::Tip.is_time_series() && !SeriesKey::TipRef.is_time_series());
    }

    #[test]
    fn vdot_intervals_stay_bounded_and_cover_every_positive_instant() {
        let mut store = SeriesStore::default();
        let mut positive_times = Vec::new();
        let mut max_len = 0;
        for i in 0..2_000_000usize {
            let t_s = i as f64 * 1e-3;
            // Chattering sign with gaps of varied length.
            let positive = (i * 7919 / 3 + i / 1000).is_multiple_of(2);
            if positive {
                positive_times.push(t_s);
            }
            store.push_vdot_sign(t_s, positive);
            max_len = max_len.max(store.vdot_positive.len());
        }
        assert!(max_len <= VDOT_INTERVALS_CAPACITY, "{max_len}");
        let iv = &store.vdot_positive;
        assert!(iv.len() > 100);
        assert!(iv.iter().all(|[a, b]| a <= b));
        assert!(iv.windows(2).all(|w| w[0][1] < w[1][0]), "sorted, disjoint");
        for t in positive_times {
            let k = iv.partition_point(|v| v[1] < t);
            assert!(k < iv.len() && iv[k][0] <= t, "{t} s is not covered");
        }
    }

    #[test]
    fn merging_picks_the_smallest_gaps() {
        let mut iv = vec![[0.0, 1.0], [1.1, 2.0], [5.0, 6.0], [6.5, 7.0], [20.0, 21.0]];
        merge_closest(&mut iv, 3);
        assert_eq!(iv, vec![[0.0, 2.0], [5.0, 7.0], [20.0, 21.0]]);
        merge_closest(&mut iv, 1);
        assert_eq!(iv, vec![[0.0, 21.0]]);
    }
}
