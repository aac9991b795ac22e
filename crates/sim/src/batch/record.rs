//! What a lane loop keeps besides its state: the reference sampled once a time, the first
//! failure of each lane, the settling time (`MetricsAccumulator::record`), and the outcomes
//! they make at the end.

use super::kernels::V;
use super::lanes::{Mask, F};
use super::{LaneFailure, LaneOutcome, LANES};
use crate::real::{splat as splat_v, sub};
use crate::reference::{Reference, ReferenceSample};

/// The reference at one time, on every lane.
#[derive(Clone, Copy)]
pub(super) struct RefLanes<const N: usize> {
    pub(super) t_s: f64,
    pub(super) q: V<N>,
    pub(super) dq: V<N>,
    pub(super) ddq: V<N>,
}

impl<const N: usize> RefLanes<N> {
    /// `r` at `t`: sampled once (a step samples the times `t`, `t + h/2` and `t + h`
    /// once each, not once per stage and once more for the metrics).
    #[inline(always)]
    pub(super) fn at(r: &Reference<N>, t: f64) -> Self {
        let s: ReferenceSample<N> = r.sample(t);
        Self {
            t_s: t,
            q: splat_v(&s.q),
            dq: splat_v(&s.dq),
            ddq: splat_v(&s.ddq),
        }
    }
}

/// Per-lane record of the first failure.
pub(super) struct Failures<const N: usize> {
    pub(super) alive: Mask,
    pub(super) first: [Option<LaneFailure>; LANES],
}

impl<const N: usize> Failures<N> {
    #[inline(always)]
    pub(super) fn mark(
        &mut self,
        bad: Mask,
        t_s: f64,
        step: u64,
        joint: Option<usize>,
        quantity: &'static str,
    ) {
        let new = bad.and(self.alive);
        if !new.any() {
            return;
        }
        for l in 0..LANES {
            if new.get(l) {
                self.first[l] = Some(LaneFailure {
                    t_s,
                    step,
                    joint,
                    quantity,
                });
            }
        }
        self.alive = self.alive.and(new.invert());
    }
}

/// Settling on lanes (`MetricsAccumulator::record`): the time `|e_i|` last came below the
/// threshold, NaN while above; "above" starts set, which is what `first` does there.
pub(super) struct Settling<const N: usize> {
    threshold: F,
    candidate: V<N>,
    above: [Mask; N],
}

impl<const N: usize> Settling<N> {
    #[inline(always)]
    pub(super) fn new(threshold_rad: f64) -> Self {
        Self {
            threshold: F::splat(threshold_rad),
            candidate: [F::splat(f64::NAN); N],
            above: [Mask::splat(true); N],
        }
    }

    /// The row at `t`: positions `q`, reference `rq`.
    #[inline(always)]
    pub(super) fn record(&mut self, q: &V<N>, rq: &V<N>, t: f64) {
        let err = sub(q, rq);
        for i in 0..N {
            let over = err[i].abs().gt(self.threshold);
            let came_below = self.above[i].and(over.invert());
            self.candidate[i] = over.select(
                F::splat(f64::NAN),
                came_below.select(F::splat(t), self.candidate[i]),
            );
            self.above[i] = over;
        }
    }
}

/// Each lane's outcome: its final state `q`, `dq`, settling times and first failure.
pub(super) fn outcomes<const N: usize>(
    q: &V<N>,
    dq: &V<N>,
    settling: &Settling<N>,
    mut fail: Failures<N>,
) -> Vec<LaneOutcome> {
    (0..LANES)
        .map(|l| LaneOutcome {
            q: (0..N).map(|i| q[i].0[l]).collect(),
            dq: (0..N).map(|i| dq[i].0[l]).collect(),
            settling_s: (0..N)
                .map(|i| Some(settling.candidate[i].0[l]).filter(|t| !t.is_nan()))
                .collect(),
            failure: fail.first[l].take(),
        })
        .collect()
}
