//! A tree's batch engine: an arm on brazo-rbd's tree algorithms (read from URDF, or a seed arm
//! with `dynamics = "tree"`).

use super::Engine;
use crate::robot::{TreeArm, MAX_JOINTS};
use crate::simulation::Simulation;

/// A tree's batch engine. Its lanes give the GPU kernel everywhere and run the starts
/// natively; in the web build the unstarted simulation runs them, one start after another —
/// the lane loop cost 116 KB of gzipped wasm there, and a tree's lanes are no faster than
/// the scalar engine ([`super::Batch::faster_than_scalar`]), whose steps they equal bit for
/// bit (checked natively below).
#[derive(Clone, Debug)]
pub(super) struct TreeEngine {
    pub(super) lanes: Engine<TreeArm<MAX_JOINTS>, MAX_JOINTS>,
    #[cfg(any(test, target_arch = "wasm32"))]
    scalar: Simulation<TreeArm<MAX_JOINTS>, MAX_JOINTS>,
}

impl TreeEngine {
    /// The engine of the unstarted simulation `sim`, whose lanes are `lanes`.
    pub(super) fn new(
        lanes: Engine<TreeArm<MAX_JOINTS>, MAX_JOINTS>,
        sim: &Simulation<TreeArm<MAX_JOINTS>, MAX_JOINTS>,
    ) -> Self {
        #[cfg(not(any(test, target_arch = "wasm32")))]
        let _unused = sim;
        Self {
            lanes,
            #[cfg(any(test, target_arch = "wasm32"))]
            scalar: sim.clone(),
        }
    }

    /// Every start on the scalar engine: the lanes' outcome (a failed run keeps the state
    /// its failure was found at, where the lanes keep the last good one).
    #[cfg(any(test, target_arch = "wasm32"))]
    pub(super) fn run_scalar(&self, starts: &[(Vec<f64>, Vec<f64>)]) -> Vec<super::LaneOutcome> {
        use super::{LaneFailure, LaneOutcome};
        starts
            .iter()
            .map(|(q, dq)| {
                let mut sim = self.scalar.clone();
                sim.set_start(q, dq);
                let ran = sim
                    .step_many(self.lanes.total_steps)
                    .and_then(|()| sim.finish());
                let failure = ran.err().map(|e| {
                    let (step, joint, quantity) = match &e {
                        crate::error::SimError::Diverged {
                            step,
                            joint,
                            quantity,
                            ..
                        } => (*step, Some(*joint), *quantity),
                        _ => (sim.steps(), None, "singular inertia"),
                    };
                    LaneFailure {
                        t_s: e.time_s(),
                        step,
                        joint,
                        quantity,
                    }
                });
                let x = sim.state();
                LaneOutcome {
                    q: x.q.iter().copied().collect(),
                    dq: x.dq.iter().copied().collect(),
                    settling_s: sim
                        .metrics()
                        .report()
                        .joints
                        .iter()
                        .map(|j| j.settling_s)
                        .collect(),
                    failure,
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::super::{AnyEngine, Level, Numerics};
    use crate::scenario::Scenario;

    /// The web build's scalar runs are the lanes' outcomes: the same settling times and
    /// failures, and the same final state where no start failed (bit for bit).
    #[test]
    fn a_trees_scalar_runs_equal_its_lanes() {
        let text = crate::presets::preset("urdf_ur5_pd_gravity").expect("the UR5 preset");
        let mut sc = Scenario::from_toml_str(text).expect("the preset reads");
        sc.duration_s = 0.4;
        let batch = crate::sweep::batch_for(&sc).expect("a tree has a batch engine");
        let AnyEngine::Tree(e) = &batch.inner else {
            panic!("the UR5 runs on the tree algorithms");
        };
        let (q0, dq0) = batch.start_of(&sc).expect("the preset's start");
        let pad = |v: &[f64]| {
            let mut v = v.to_vec();
            v.resize(super::MAX_JOINTS, 0.0);
            v
        };
        let mut starts = vec![(pad(&q0), pad(&dq0))];
        let mut moved = q0.clone();
        moved[1] += 0.7;
        moved[2] -= 1.1;
        starts.push((pad(&moved), pad(&dq0)));
        // A start far beyond the velocity bound diverges at once.
        let mut fast = dq0.clone();
        fast[0] = 1e9;
        starts.push((pad(&q0), pad(&fast)));
        // Each cut to the arm's joints, as `Batch::run_at` cuts them.
        let cut = |mut out: Vec<super::super::LaneOutcome>| {
            for o in &mut out {
                o.cut_to(batch.dof);
            }
            out
        };
        let lanes = cut(e.lanes.run(&starts, Level::Baseline, Numerics::Exact));
        let scalar = cut(e.run_scalar(&starts));
        assert_eq!(lanes.len(), scalar.len());
        let mut failed = 0;
        for (i, (l, s)) in lanes.iter().zip(&scalar).enumerate() {
            assert_eq!(l.settling_s, s.settling_s, "start {i}: settling times");
            assert_eq!(l.failure, s.failure, "start {i}: failure");
            if l.failure.is_none() {
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&l.q), bits(&s.q), "start {i}: q");
                assert_eq!(bits(&l.dq), bits(&s.dq), "start {i}: dq");
            } else {
                failed += 1;
            }
        }
        assert_eq!(failed, 1, "only the fast start fails");
    }
}
