//! The batch engine against the scalar one: every lane's final state, settling times and
//! divergence equal `Session`'s for every preset it runs, bit for bit, with every instruction
//! set this CPU has (`Numerics::Exact`; `Numerics::Fast` is held to 1e-12).

use brazo_sim::batch::{Batch, LaneOutcome, Numerics, LANES};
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

/// Why the batch engine must refuse this scenario, if it must (what `Batch::new` names).
fn must_refuse(sc: &Scenario) -> Option<&'static str> {
    use brazo_sim::scenario::IntegratorKind;
    if !sc.sensor_noise.is_empty() {
        Some("[sensor_noise]")
    } else if sc.integrator.kind == IntegratorKind::Dopri5 {
        Some("Dormand-Prince")
    } else {
        None
    }
}

/// An arm on the tree algorithms (read from URDF, or a seed arm with `dynamics = "tree"`).
fn is_tree(sc: &Scenario) -> bool {
    sc.robot.model == brazo_sim::scenario::RobotModel::Urdf
        || sc.robot.params.get("dynamics")
            == Some(&brazo_sim::params::ParamValue::Word("tree".into()))
}

/// The presets of two or more joints that the batch engine runs, shortened to 1.5 s: long
/// enough to settle or diverge in most, short enough for a test. Every other preset is one the
/// engine must refuse, refused for that reason.
fn batch_presets() -> Vec<(&'static str, Scenario, Batch)> {
    PRESETS
        .iter()
        .filter_map(|(name, text)| {
            let mut sc = brazo_sim::load(text).expect("loads").scenario;
            if sc.dof() < 2 {
                return None;
            }
            sc.duration_s = sc.duration_s.min(1.5);
            match (
                Batch::new(&Session::new(&sc).expect("builds")),
                must_refuse(&sc),
            ) {
                (Ok(batch), None) => Some((*name, sc, batch)),
                (Err(e), Some(why)) => {
                    assert!(e.to_string().contains(why), "{name}: refused with {e}");
                    None
                }
                (Ok(_), Some(why)) => panic!("{name}: the batch engine runs it ({why})"),
                (Err(e), None) => panic!("{name}: {e}"),
            }
        })
        .collect()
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
fn every_lane_equals_the_scalar_engine_bit_for_bit_on_every_preset() {
    let (mut ran, mut trees) = (0, 0);
    let mut diverged = 0;
    let mut lanes = 0;
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for (name, sc, batch) in batch_presets() {
        ran += 1;
        trees += usize::from(is_tree(&sc));
        let st = starts(&sc);
        let states: Vec<_> = st.iter().map(|s| s.state(&sc)).collect();
        let best = batch.run(&states);
        let baseline = batch.run_baseline(&states);
        assert_eq!(best, baseline, "{name}: instruction sets disagree");
        for (l, (start, got)) in st.iter().zip(&best).enumerate() {
            let want = scalar(&sc, start);
            assert_same(name, l, got, &want);
            lanes += 1;
            match (&got.failure, &want.failure) {
                (Some(g), Some(w)) => {
                    diverged += 1;
                    assert_eq!(
                        g.t_s.to_bits(),
                        w.t_s.to_bits(),
                        "{name} lane {l}: failure time {} against the scalar {}",
                        g.t_s,
                        w.t_s
                    );
                }
                _ => assert_eq!(
                    (bits(&got.q), bits(&got.dq)),
                    (bits(&want.q), bits(&want.dq)),
                    "{name} lane {l}: final state {:?} {:?} is not the scalar engine's {:?} {:?} bit for bit",
                    got.q,
                    got.dq,
                    want.q,
                    want.dq
                ),
            }
        }
    }
    assert!(ran >= 20, "only {ran} presets ran in the batch engine");
    assert!(trees >= 4, "only {trees} arms on the tree algorithms ran");
    assert!(
        diverged >= 1,
        "no lane diverged: the failure path went untested"
    );
    eprintln!(
        "{ran} presets ({trees} on the tree algorithms), {lanes} lanes: {diverged} diverged at the same step and time, the other {} \
         ended bit-identical to the scalar engine ({})",
        lanes - diverged,
        Batch::instruction_set()
    );
}

#[test]
fn a_full_lane_group_and_a_partial_one_give_the_same_lanes() {
    let mut sc = Scenario::from_toml_str(include_str!(
        "../../../assets/bench/seed000_sweep_pd_1ms.toml"
    ))
    .expect("bench scenario");
    // 200 steps: long enough for the lanes to round differently with the two numerics, too
    // short for the flow to wash a difference out of the final state.
    sc.duration_s = 0.2;
    let session = Session::new(&sc).expect("builds");
    let exact = Batch::new(&session).expect("runs in the batch engine");
    let row = session.sample().expect("row");
    // One violent start in the first group: its RK4 increments are too large for the fast
    // numerics' rotated angles, which the other lanes of its group still take.
    let starts: Vec<_> = (0..LANES + 3)
        .map(|k| {
            let mut q = row.q.clone();
            q[0] += 0.1 * k as f64;
            let mut dq = row.dq.clone();
            if k == 2 {
                dq[0] = 800.0;
            }
            (q, dq)
        })
        .collect();
    let fast = exact.clone().with_numerics(Numerics::Fast);
    let differ = (exact.run(&starts).iter().zip(fast.run(&starts)))
        .filter(|(a, b)| *a != b)
        .count();
    // Most lanes round alike in so few steps; some do not.
    assert!(
        differ >= 2,
        "the two numerics differ on only {differ} lanes"
    );
    for batch in [exact, fast] {
        let all = batch.run(&starts);
        assert_eq!(all.len(), starts.len());
        for (k, s) in starts.iter().enumerate() {
            assert_eq!(
                batch.run(std::slice::from_ref(s))[0],
                all[k],
                "{:?}: start {k}",
                batch.numerics()
            );
        }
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
        (
            format!("{base}\n[sensor_noise]\nq_std_rad = [0.001, 0.001]\n"),
            "[sensor_noise]",
        ),
    ] {
        let loaded = brazo_sim::load(&text).expect("loads");
        let session = Session::new(&loaded.scenario).expect("builds");
        let err = Batch::new(&session).expect_err("unsupported");
        assert!(err.to_string().contains(words), "{err}");
    }
}

/// The largest relative difference of two final states.
fn deviation(got: &LaneOutcome, want: &LaneOutcome) -> f64 {
    got.q
        .iter()
        .chain(&got.dq)
        .zip(want.q.iter().chain(&want.dq))
        .map(|(a, b)| (a - b).abs() / (1.0 + b.abs()))
        .fold(0.0, f64::max)
}

#[test]
fn fast_numerics_lanes_stay_within_1e_12_of_the_scalar_engine() {
    // `Numerics::Fast` is not bit for bit: its rounding differs by an ulp an evaluation. Where
    // the flow contracts (every preset's own start and the starts around it) the final
    // state stays within 1e-12 of the scalar engine's, with the same settling times and
    // failures. The violent start (800 rad/s on the first joint) spins the 3-DOF arm
    // chaotically: there the two engines' rounding makes two different trajectories, so
    // only the outcome's kind (failed or not, and how) is compared.
    let (mut ran, mut differ, mut worst, mut chaotic_worst) = (0, 0, 0.0_f64, 0.0_f64);
    for (name, sc, exact) in batch_presets() {
        let batch = exact.clone().with_numerics(Numerics::Fast);
        if is_tree(&sc) {
            // The tree algorithms have no fast form: such a batch stays exact.
            assert_eq!(batch.numerics(), Numerics::Exact, "{name}");
            continue;
        }
        ran += 1;
        let st = starts(&sc);
        let states: Vec<_> = st.iter().map(|s| s.state(&sc)).collect();
        let best = batch.run(&states);
        assert_eq!(
            best,
            batch.run_baseline(&states),
            "{name}: instruction sets disagree"
        );
        let exact = exact.run(&states);
        let (wild, regular) = best.split_last().expect("starts");
        for (l, (start, got)) in st.iter().zip(regular).enumerate() {
            let want = scalar(&sc, start);
            assert_same(name, l, got, &want);
            differ += usize::from(got != &exact[l]);
            if want.failure.is_none() {
                worst = worst.max(deviation(got, &want));
            }
        }
        let want = scalar(&sc, st.last().expect("wild"));
        match (&wild.failure, &want.failure) {
            (None, None) => chaotic_worst = chaotic_worst.max(deviation(wild, &want)),
            (Some(g), Some(w)) => assert_eq!(
                (g.joint, g.quantity),
                (w.joint, w.quantity),
                "{name}: the violent start fails otherwise"
            ),
            (g, w) => panic!("{name}: the violent start: fast {g:?}, scalar {w:?}"),
        }
    }
    assert!(ran >= 20, "only {ran} presets ran in the batch engine");
    // Most lanes round differently somewhere (the rest are equal by chance).
    assert!(
        differ >= 2 * ran,
        "Numerics::Fast changed only {differ} lanes"
    );
    eprintln!(
        "Numerics::Fast on {ran} presets: {differ} lanes not bit-identical to Numerics::Exact, largest relative difference {worst:.1e} (the violent \
         start: {chaotic_worst:.1e})"
    );
}

#[test]
fn fast_numerics_draws_the_same_map_as_exact_on_the_bench_sweep() {
    let base = Scenario::from_toml_str(include_str!(
        "../../../assets/bench/seed000_sweep_pd_1ms.toml"
    ))
    .expect("bench scenario");
    let points = brazo_sim::sweep::grid(12);
    let exact = brazo_sim::sweep::batch_for(&base).expect("batch");
    let fast = exact.clone().with_numerics(Numerics::Fast);
    let cells = brazo_sim::sweep::run_points(&exact, &base, &points);
    assert_eq!(cells, brazo_sim::sweep::run_points(&fast, &base, &points));
}

#[test]
fn laws_with_state_of_their_own_run_on_lanes_bit_for_bit() {
    use brazo_sim::presets::preset;
    let pid = preset("seed003_pid_payload")
        .expect("preset")
        .replace("[plant]\npayload_kg = 0.2\n", "");
    let twisting = preset("seed000_super_twisting")
        .expect("preset")
        .to_string();
    let cases = [
        ("PID + gravity, 2.5 ms hold", pid.clone()),
        (
            "PID + gravity, continuous",
            pid.replace("period_s = 2.5e-3", "period_s = 0.0"),
        ),
        ("super-twisting, 1 ms hold", twisting.clone()),
        (
            "super-twisting, continuous",
            twisting.replace("period_s = 1e-3", "period_s = 0.0"),
        ),
    ];
    let mut integral_checked = false;
    for (name, text) in cases {
        let mut sc = brazo_sim::load(&text).expect("loads").scenario;
        sc.duration_s = 2.0;
        let batch = Batch::new(&Session::new(&sc).expect("builds")).expect("runs on lanes");
        let st = starts(&sc);
        let states: Vec<_> = st.iter().map(|s| s.state(&sc)).collect();
        let lanes = batch.run(&states);
        assert_eq!(lanes, batch.run_baseline(&states), "{name}");
        for (l, (start, got)) in st.iter().zip(&lanes).enumerate() {
            let want = scalar(&sc, start);
            assert_same(name, l, got, &want);
            if want.failure.is_none() {
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    (bits(&got.q), bits(&got.dq)),
                    (bits(&want.q), bits(&want.dq)),
                    "{name} lane {l}"
                );
            }
        }
        // The law's state did act: without it (a fresh law each step) the run differs.
        if name.starts_with("PID") {
            let mut pd = sc.clone();
            pd.controller.set("ki", vec![0.0, 0.0, 0.0]);
            let no_integral = Batch::new(&Session::new(&pd).expect("builds"))
                .expect("runs")
                .run(&states);
            assert_ne!(no_integral, lanes, "{name}: the integral changed nothing");
            integral_checked = true;
        }
    }
    assert!(integral_checked);
}

/// The seed arms' presets run on the tree algorithms (`[robot] dynamics = "tree"`): the batch
/// engine's tree lanes (brazo-rbd's code on lane groups) against the scalar tree engine, bit
/// for bit — every law, sampled control, saturation, laws with state, the lean stages of the
/// laws that do not read `C` and the full ones of those that do.
#[test]
fn the_seed_presets_on_the_tree_algorithms_run_on_lanes_bit_for_bit() {
    use brazo_sim::params::ParamValue;
    let (mut ran, mut lanes, mut diverged) = (0, 0, 0);
    for (name, sc, _) in batch_presets() {
        let printed = sc.robot.params.get("coriolis") == Some(&ParamValue::Word("printed".into()));
        if is_tree(&sc) || printed {
            continue;
        }
        let mut sc = sc;
        sc.duration_s = sc.duration_s.min(0.5);
        sc.robot
            .params
            .insert("dynamics".into(), ParamValue::Word("tree".into()));
        let batch = Batch::new(&Session::new(&sc).expect("builds")).expect("runs on lanes");
        assert_eq!(batch.lanes_instruction_set(), "baseline", "{name}");
        let st = starts(&sc);
        let states: Vec<_> = st.iter().map(|s| s.state(&sc)).collect();
        for (l, (start, got)) in st.iter().zip(batch.run(&states)).enumerate() {
            let want = scalar(&sc, start);
            assert_same(name, l, &got, &want);
            if got.failure.is_some() {
                diverged += 1;
            } else {
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    (bits(&got.q), bits(&got.dq)),
                    (bits(&want.q), bits(&want.dq)),
                    "{name} lane {l} on the tree algorithms"
                );
            }
            lanes += 1;
        }
        ran += 1;
    }
    assert!(ran >= 20, "only {ran} presets on the tree algorithms");
    eprintln!("{ran} seed presets on the tree algorithms, {lanes} lanes ({diverged} diverged): bit-identical to the scalar tree engine");
}

/// A `[plant]` that differs from the model (payload, mass and length errors) and a
/// `[disturbance]` of each kind run on lanes as in the scalar engine, bit for bit — on every
/// closed-form arm and on the tree algorithms, continuous and sampled control, a law with state
/// — and they act: the lanes differ from the same scenario's without them.
#[test]
fn a_plant_and_a_disturbance_run_on_lanes_bit_for_bit() {
    use brazo_sim::presets::preset;
    let with = |name: &str, extra: &str| format!("{}\n{extra}", preset(name).expect("preset"));
    let plant2 = "[plant]\npayload_kg = 0.02\nmass_error_pct = [10.0, -5.0]\nlength_error_pct = [3.0, 0.0]\n";
    let sine = "[disturbance]\nkind = \"sine\"\namplitude_nm = [0.05, -0.02]\nstart_s = 0.1\nfrequency_hz = 3.0\n";
    let noise3 = "[disturbance]\nkind = \"noise\"\namplitude_nm = [0.5, 0.5, 0.2]\nseed = 7\n";
    let cases = [
        ("seed-000 arm, law (23), plant", with("seed000_ic_sweep_ctrl23", plant2)),
        (
            "seed-000 arm, sliding mode 1 ms hold, plant + sine",
            with("seed000_table45_sliding", &format!("{plant2}{sine}")),
        ),
        (
            "CICESE arm, computed torque, plant + step",
            with(
                "cicese2_computed_torque",
                "[plant]\nmass_error_pct = [20.0, 20.0]\n[disturbance]\nkind = \"step\"\namplitude_nm = [2.0, -1.0]\nstart_s = 0.3\n",
            ),
        ),
        (
            "seed-003 arm, PID with the payload (the preset's plant) + noise",
            with("seed003_pid_payload", noise3),
        ),
        (
            "seed-003 arm on the tree algorithms, PD, plant + noise",
            with(
                "seed003_pd",
                &format!("[plant]\npayload_kg = 0.1\nmass_error_pct = [0.0, 10.0, 10.0]\n{noise3}"),
            )
            .replace("[robot]\n", "[robot]\ndynamics = \"tree\"\n"),
        ),
    ];
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for (name, text) in cases {
        let mut sc = brazo_sim::load(&text).expect("loads").scenario;
        sc.duration_s = sc
            .duration_s
            .min(if name.contains("tree") { 0.4 } else { 1.5 });
        assert!(!sc.plant.is_empty() || !sc.disturbance.is_empty(), "{name}");
        let batch = Batch::new(&Session::new(&sc).expect("builds")).expect("runs on lanes");
        let st = starts(&sc);
        let states: Vec<_> = st.iter().map(|s| s.state(&sc)).collect();
        let lanes = batch.run(&states);
        assert_eq!(lanes, batch.run_baseline(&states), "{name}");
        let mut settled = 0;
        for (l, (start, got)) in st.iter().zip(&lanes).enumerate() {
            let want = scalar(&sc, start);
            assert_same(name, l, got, &want);
            if want.failure.is_none() {
                settled += 1;
                assert_eq!(
                    (bits(&got.q), bits(&got.dq)),
                    (bits(&want.q), bits(&want.dq)),
                    "{name} lane {l}"
                );
            }
        }
        assert!(settled >= 2, "{name}: only {settled} lanes ran to the end");
        let mut nominal = sc.clone();
        nominal.plant = Default::default();
        nominal.disturbance = Default::default();
        let plain = Batch::new(&Session::new(&nominal).expect("builds"))
            .expect("runs")
            .run(&states);
        assert_ne!(
            plain, lanes,
            "{name}: the plant and the disturbance changed nothing"
        );
    }
}
