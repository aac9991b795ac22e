//! The batch engine against the scalar one: every lane's trajectory, settling times and
//! divergence equal `Session`'s for every preset it runs (bit for bit; the contract is
//! 1e-12), with every instruction set this CPU has.

use brazo_sim::batch::{Batch, LaneOutcome, LANES};
use brazo_sim::presets::PRESETS;
use brazo_sim::{Scenario, Session, SimError};

/// A start, given as the scenario keys `q_deg` and `dq_rad_s`.
struct Start {
    q_deg: Vec<f64>,
    dq: Vec<f64>,
}

impl Start {
    fn scenario(&self, sc: &Scenario) -> Scenario {
        let mut sc = sc.clone();
        sc.set_initial_q_deg(self.q_deg.clone());
        sc.set_initial_dq(self.dq.clone());
        sc
    }

    /// The exact initial state the scalar engine starts from.
    fn state(&self, sc: &Scenario) -> (Vec<f64>, Vec<f64>) {
        let row = Session::new(&self.scenario(sc))
            .expect("builds")
            .sample()
            .expect("row");
        (row.q, row.dq)
    }
}

/// The scalar engine's outcome from a start.
fn scalar(sc: &Scenario, start: &Start) -> LaneOutcome {
    let mut s = Session::new(&start.scenario(sc)).expect("builds");
    match s.run_to_end() {
        Ok(m) => {
            let row = s.sample().expect("final row");
            LaneOutcome {
                q: row.q,
                dq: row.dq,
                settling_s: m.joints.iter().map(|j| j.settling_s).collect(),
                failure: None,
            }
        }
        Err(e) => {
            let (joint, quantity) = match &e {
                SimError::Diverged {
                    joint, quantity, ..
                } => (Some(*joint), *quantity),
                SimError::SingularInertia { .. } => (None, "singular inertia"),
                other => panic!("unexpected {other}"),
            };
            LaneOutcome {
                q: vec![],
                dq: vec![],
                settling_s: vec![],
                failure: Some(brazo_sim::batch::LaneFailure {
                    t_s: e.time_s(),
                    step: s.steps(),
                    joint,
                    quantity,
                }),
            }
        }
    }
}

/// Starts around the preset's own: itself, ±20° and ±90° on the first two joints, near the
/// top, and a violent one that diverges for most laws.
fn starts(sc: &Scenario) -> Vec<Start> {
    let q_deg: Vec<f64> = sc.initial_q_rad().iter().map(|v| v.to_degrees()).collect();
    let dq = Session::new(sc).expect("builds").sample().expect("row").dq;
    let mut out = Vec::new();
    for (a, b) in [
        (0.0, 0.0),
        (20.0_f64, -20.0_f64),
        (-90.0, 90.0),
        (170.0, -45.0),
    ] {
        let mut q = q_deg.clone();
        q[0] += a;
        q[1] += b;
        out.push(Start {
            q_deg: q,
            dq: dq.clone(),
        });
    }
    let mut wild = dq.clone();
    wild[0] = 800.0;
    out.push(Start {
        q_deg: q_deg.clone(),
        dq: wild,
    });
    out
}

fn assert_same(name: &str, lane: usize, got: &LaneOutcome, want: &LaneOutcome) {
    match (&got.failure, &want.failure) {
        (None, None) => {
            for (a, b) in got
                .q
                .iter()
                .chain(&got.dq)
                .zip(want.q.iter().chain(&want.dq))
            {
                assert!(
                    (a - b).abs() <= 1e-12 * (1.0 + b.abs()),
                    "{name} lane {lane}: final state {:?} {:?} against the scalar {:?} {:?}",
                    got.q,
                    got.dq,
                    want.q,
                    want.dq
                );
            }
            assert_eq!(
                got.settling_s, want.settling_s,
                "{name} lane {lane}: settling"
            );
        }
        (Some(g), Some(w)) => {
            assert_eq!(
                (g.step, g.joint, g.quantity),
                (w.step, w.joint, w.quantity),
                "{name} lane {lane}: failure"
            );
            assert!(
                (g.t_s - w.t_s).abs() < 1e-12,
                "{name} lane {lane}: failure time"
            );
        }
        _ => panic!(
            "{name} lane {lane}: batch {:?}, scalar {:?}",
            got.failure, want.failure
        ),
    }
}

#[test]
fn every_lane_equals_the_scalar_engine_on_every_preset() {
    let mut ran = 0;
    let mut bits_equal = 0;
    let mut diverged = 0;
    let mut lanes = 0;
    for (name, text) in PRESETS {
        let mut sc = brazo_sim::load(text).expect("loads").scenario;
        if sc.dof() < 2 {
            continue;
        }
        // Long enough to settle or diverge in most presets, short enough for a test.
        sc.duration_s = sc.duration_s.min(1.5);
        let session = Session::new(&sc).expect("builds");
        let Ok(batch) = Batch::new(&session) else {
            continue;
        };
        ran += 1;
        let st = starts(&sc);
        let states: Vec<_> = st.iter().map(|s| s.state(&sc)).collect();
        let best = batch.run(&states);
        let baseline = batch.run_baseline(&states);
        assert_eq!(best, baseline, "{name}: instruction sets disagree");
        for (l, (start, got)) in st.iter().zip(&best).enumerate() {
            let want = scalar(&sc, start);
            assert_same(name, l, got, &want);
            lanes += 1;
            if want.failure.is_some() {
                diverged += 1;
            } else if got.q == want.q && got.dq == want.dq {
                bits_equal += 1;
            }
        }
    }
    assert!(ran >= 20, "only {ran} presets ran in the batch engine");
    assert!(
        diverged >= 1,
        "no lane diverged: the failure path went untested"
    );
    eprintln!(
        "{ran} presets, {lanes} lanes: {diverged} diverged at the same step, {bits_equal} of the \
         others ended bit-identical ({})",
        Batch::instruction_set()
    );
}

#[test]
fn a_full_lane_group_and_a_partial_one_give_the_same_lanes() {
    let sc =
        brazo_sim::load(brazo_sim::presets::preset("seed000_ic_sweep_ctrl23").expect("preset"))
            .expect("loads")
            .scenario;
    let session = Session::new(&sc).expect("builds");
    let batch = Batch::new(&session).expect("runs in the batch engine");
    let row = session.sample().expect("row");
    let starts: Vec<_> = (0..LANES + 3)
        .map(|k| {
            let mut q = row.q.clone();
            q[0] += 0.1 * k as f64;
            (q, row.dq.clone())
        })
        .collect();
    let all = batch.run(&starts);
    assert_eq!(all.len(), starts.len());
    for (k, s) in starts.iter().enumerate() {
        assert_eq!(batch.run(std::slice::from_ref(s))[0], all[k], "start {k}");
    }
}

#[test]
fn what_the_batch_engine_does_not_run_is_named() {
    let base = brazo_sim::presets::preset("seed000_ic_sweep_ctrl23").expect("preset");
    for (text, words) in [
        (
            base.replace("kind = \"rk4\"", "kind = \"dopri5\""),
            "Dormand-Prince",
        ),
        (format!("{base}\n[plant]\npayload_kg = 0.01\n"), "[plant]"),
    ] {
        let loaded = brazo_sim::load(&text).expect("loads");
        let session = Session::new(&loaded.scenario).expect("builds");
        let err = Batch::new(&session).expect_err("unsupported");
        assert!(err.to_string().contains(words), "{err}");
    }
}
