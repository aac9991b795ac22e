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
/// Samples a pair of compacted points stands for at first (the first compaction reduces every
/// 4 consecutive samples to 2 points).
const FIRST_GROUP: usize = 4;
/// The compacted history holds at most this many points.
const OLD_CAPACITY: usize = SERIES_CAPACITY / 4;
/// Samples a compacted pair stands for stop doubling here, so that one compaction always ages at
/// least one whole group (it ages `SERIES_CAPACITY / 2 - OLD_CAPACITY` samples or more).
const MAX_GROUP: usize = SERIES_CAPACITY / 4;
const _: () = assert!(SERIES_CAPACITY / 2 - OLD_CAPACITY >= MAX_GROUP && OLD_CAPACITY >= 4);

impl SeriesKey {
    /// Whether the curve's x is the run's time (monotonic), as opposed to an XY curve (the phase
    /// plane, the tip paths).
    pub fn is_time_series(self) -> bool {
        !matches!(self, Self::Phase(_) | Self::Tip | Self::TipRef)
    }
}

/// A curve's samples and bounds, bounded by design: at most [`SERIES_CAPACITY`] points.
///
/// The points are the compacted history (at most a quarter of the capacity) followed by the
/// newest samples exactly as pushed. When a push finds the curve full, the samples older than
/// the newest [`SERIES_CAPACITY`]` / 2` are compacted into the history, so the last half-capacity
/// of samples is always kept exactly (chattering in the last seconds stays as recorded), and
/// the history keeps one resolution over the whole run: each pair of its points stands for a
/// group of `g` samples (4 at first). A time series keeps the lowest and the highest sample of
/// each group in time order (the first and the last when the group is level), so the envelope
/// of a chattering torque survives; an XY curve keeps every `g / 2`-th sample. When the history
/// outgrows its quarter it is halved the same way (2 points of every 4) and `g` doubles; past
/// `g` = [`SERIES_CAPACITY`]` / 4` (some 10^8 samples) `g` stays, and each halving coarsens the
/// older history by 2. Both kinds keep the same number of points, so curves pushed together keep
/// equal lengths and an index still names the same group of samples in each of them.
///
/// `min` and `max` stay the bounds of everything pushed since the last reset.
#[derive(Clone, Debug, Default)]
pub struct Series {
    pub points: Vec<[f32; 2]>,
    pub min: [f32; 2],
    pub max: [f32; 2],
    /// Bumped at every compaction, i.e. whenever points already handed out (uploaded) change:
    /// a consumer that saw another value must read the curve again from the start.
    pub compactions: u64,
    /// How groups are reduced (see [`SeriesKey::is_time_series`]).
    time_series: bool,
    /// `points[..history_len]` is the compacted history.
    history_len: usize,
    /// Samples each pair of history points stands for (0 before the first compaction).
    group: usize,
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

    /// Moves the exact samples older than the newest half into the history (see [`Series`]).
    /// O(capacity), and it frees nearly an eighth of the capacity or more: O(1) a push, amortised.
    fn compact(&mut self) {
        let group = self.group.max(FIRST_GROUP);
        let exact_start = self.history_len;
        let exact_len = self.points.len() - exact_start;
        let aged = exact_len.saturating_sub(SERIES_CAPACITY / 2) / group * group;
        // In place: pair k is written at or before the group it comes from.
        let mut end = exact_start;
        for start in (exact_start..exact_start + aged).step_by(group) {
            let pair = reduce(self.time_series, &self.points[start..start + group]);
            self.points[end..end + 2].copy_from_slice(&pair);
            end += 2;
        }
        self.points.drain(end..exact_start + aged);
        self.history_len = end;
        self.group = group;
        while self.history_len > OLD_CAPACITY {
            self.halve_history();
        }
        self.compactions += 1;
    }

    /// Reduces every 4 history points (two groups) to 2; a remainder of 2 stays as it is.
    fn halve_history(&mut self) {
        let quads = self.history_len / 4;
        for k in 0..quads {
            let pair = reduce(self.time_series, &self.points[4 * k..4 * k + 4]);
            self.points[2 * k..2 * k + 2].copy_from_slice(&pair);
        }
        self.points.drain(2 * quads..4 * quads);
        self.history_len -= 2 * quads;
        if self.group < MAX_GROUP {
            self.group *= 2;
        }
    }
}

/// Two points standing for a group of consecutive ones (at least 2): for a time series its
/// lowest and highest in the order they occurred (the first and the last when it is level), for
/// an XY curve its first and middle ones.
fn reduce(time_series: bool, group: &[[f32; 2]]) -> [[f32; 2]; 2] {
    if !time_series {
        return [group[0], group[group.len() / 2]];
    }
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
        (lo, hi) = (0, group.len() - 1);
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

    /// Samples held over all curves (what memory and the upload scale with).
    pub fn total_points(&self) -> usize {
        self.series.values().map(|s| s.points.len()).sum()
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

/// The store shared by the app and the paint callbacks, with an identity (one per run) that
/// the GPU side keys its traces by.
#[derive(Clone, Debug)]
pub struct SharedSeries {
    store: Arc<Mutex<SeriesStore>>,
    id: u64,
}

impl Default for SharedSeries {
    fn default() -> Self {
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        Self {
            store: Arc::default(),
            id: NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
        }
    }
}

impl SharedSeries {
    /// Locks the store (a poisoned lock still holds valid data: every write is one push).
    pub fn lock(&self) -> MutexGuard<'_, SeriesStore> {
        self.store
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// This store's identity (distinct for every store created).
    pub fn id(&self) -> u64 {
        self.id
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT_S: f32 = 1e-3;

    /// A deterministic chattering torque: a slow sine plus a ±1 switching term whose sign
    /// changes at irregular steps.
    fn chatter(i: usize) -> f32 {
        let switching = if (i * 7919 / 3).is_multiple_of(2) {
            1.0
        } else {
            -1.0
        };
        0.5 * (0.1 * i as f32 * DT_S).sin() + switching * (1.0 + (i % 13) as f32 * 0.01)
    }

    fn sample(i: usize) -> [f32; 2] {
        [i as f32 * DT_S, chatter(i)]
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
            let p = sample(i);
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
        let tail: Vec<[f32; 2]> = (n - half..n).map(sample).collect();
        assert!(s.points.len() >= half + s.history_len);
        assert_eq!(&s.points[s.points.len() - half..], &tail[..]);
        assert_eq!(store.last(key), tail.last().copied());
        // In time order, and the history keeps one resolution over the whole run (no stretch
        // of the early run collapses to a few points): from the first group to the exact tail,
        // consecutive points are at most two groups apart.
        assert!(s.points.windows(2).all(|w| w[0][0] <= w[1][0]));
        let group_s = s.group as f32 * DT_S;
        assert!(s.points[0][0] < group_s, "{:?} vs {group_s}", s.points[0]);
        let widest = s.points[..s.history_len + 1]
            .windows(2)
            .map(|w| w[1][0] - w[0][0])
            .fold(0.0, f32::max);
        assert!(widest < 2.0 * group_s, "gap {widest} s, group {group_s} s");
        assert!(s.history_len > OLD_CAPACITY / 4, "{}", s.history_len);
    }

    #[test]
    fn the_envelope_of_chattering_survives_compaction() {
        let mut series = Series::for_key(SeriesKey::TauCmd(1));
        let n = 20 * SERIES_CAPACITY;
        let points: Vec<[f32; 2]> = (0..n).map(sample).collect();
        for p in &points {
            series.push(*p);
        }
        assert!(series.compactions > 50);
        // Every kept point is a pushed one.
        assert!(series
            .points
            .iter()
            .all(|p| points[(p[0] / DT_S).round() as usize] == *p));
        // Over any stretch of the history, the kept points reach the pushed extremes (to within
        // one group at either end of the stretch).
        let group = series.group;
        let stretch = 4 * group;
        let extremes = |pts: &mut dyn Iterator<Item = f32>| {
            pts.fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), y| {
                (lo.min(y), hi.max(y))
            })
        };
        let history_end = n - SERIES_CAPACITY / 2;
        for b in 1..history_end / stretch - 1 {
            let pushed = extremes(&mut points[b * stretch..(b + 1) * stretch].iter().map(|p| p[1]));
            let (t0, t1) = (
                points[b * stretch - group][0],
                points[(b + 1) * stretch + group][0],
            );
            let kept = extremes(
                &mut series
                    .points
                    .iter()
                    .filter(|p| p[0] >= t0 && p[0] <= t1)
                    .map(|p| p[1]),
            );
            assert!(
                kept.0 <= pushed.0 && kept.1 >= pushed.1,
                "stretch {b}: kept {kept:?}, pushed {pushed:?}"
            );
        }
        let lowest = points.iter().map(|p| p[1]).fold(f32::INFINITY, f32::min);
        let kept_lowest = series
            .points
            .iter()
            .map(|p| p[1])
            .fold(f32::INFINITY, f32::min);
        assert_eq!((series.min[1], kept_lowest), (lowest, lowest));
    }

    #[test]
    fn xy_curves_keep_every_other_old_point_and_stay_aligned_with_time_series() {
        let mut store = SeriesStore::default();
        let n = 10 * SERIES_CAPACITY;
        for i in 0..n {
            let t = i as f32;
            store.push(SeriesKey::Q(0), [t, chatter(i)]);
            store.push(SeriesKey::Phase(0), [chatter(i), t]);
            assert_eq!(store.len(SeriesKey::Phase(0)), store.len(SeriesKey::Q(0)));
            if i == SERIES_CAPACITY {
                // The first compaction: samples 0, 2, 4, ... of the oldest half.
                let phase = &store.series[&SeriesKey::Phase(0)];
                assert_eq!(phase.compactions, 1);
                let quarter = SERIES_CAPACITY / 4;
                for (j, p) in phase.points[..quarter].iter().enumerate() {
                    assert_eq!(p[1], (2 * j) as f32, "kept point {j}");
                }
                assert_eq!(phase.points[quarter][1], (SERIES_CAPACITY / 2) as f32);
            }
        }
        // Index j of both curves lies in the same group of samples.
        let q = &store.series[&SeriesKey::Q(0)];
        let phase = &store.series[&SeriesKey::Phase(0)];
        assert_eq!(q.history_len, phase.history_len);
        for j in 0..q.history_len {
            let (tq, tp) = (q.points[j][0] as usize, phase.points[j][1] as usize);
            assert!(tq.abs_diff(tp) < q.group, "index {j}: {tq} vs {tp}");
        }
    }

    #[test]
    fn groups_reduce_to_their_extremes_in_time_order() {
        let level = [[0.0, 5.0], [1.0, 5.0], [2.0, 5.0], [3.0, 5.0]];
        assert_eq!(reduce(true, &level), [[0.0, 5.0], [3.0, 5.0]]);
        let group = [[0.0, 1.0], [1.0, 9.0], [2.0, -3.0], [3.0, 2.0]];
        assert_eq!(reduce(true, &group), [[1.0, 9.0], [2.0, -3.0]]);
        assert_eq!(reduce(false, &group), [[0.0, 1.0], [2.0, -3.0]]);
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
        store.push_vdot_sign(f64::NAN, true);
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
