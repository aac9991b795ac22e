//! Random edit sequences against the real app (`egui_kittest`): drags of any slider to its
//! extremes and past them, robot / controller / reference switches, presets, the step and
//! control period, stepping. After every edit the frame finishes, the scenario the app holds
//! builds, survives a save/load round trip, and nothing was changed that the user did not edit.

mod common;

use std::time::{Duration, Instant};

use brazo_app::runner::Edit;
use brazo_app::BrazoApp;
use brazo_sim::control::ControllerKind;
use brazo_sim::scenario::{ReferenceKind, RobotModel};
use brazo_sim::{Scenario, Session};
use common::harness;
use egui::accesskit::Role;
use egui_kittest::kittest::Queryable as _;
use egui_kittest::Harness;
use proptest::prelude::*;

/// No frame may take longer (a hang or a runaway loop, not a speed claim: frames here take
/// milliseconds to a few hundred on a CPU rasteriser).
const FRAME_BOUND: Duration = Duration::from_secs(20);

fn preset(i: usize) -> Scenario {
    let p = brazo_sim::presets::PRESETS;
    brazo_sim::load(p[i % p.len()].1)
        .expect("presets load")
        .scenario
}

#[derive(Clone, Debug)]
enum Op {
    /// Drag the `index`-th slider (modulo their number) by `dx` points.
    Drag {
        index: usize,
        dx: f32,
    },
    Robot(usize),
    Controller(usize),
    Reference(usize),
    Preset(usize),
    Step,
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        6 => (0usize..64, prop_oneof![-2000.0f32..-200.0, -60.0f32..60.0, 200.0f32..2000.0])
            .prop_map(|(index, dx)| Op::Drag { index, dx }),
        1 => (0usize..3).prop_map(Op::Robot),
        1 => (0usize..ControllerKind::ALL.len()).prop_map(Op::Controller),
        1 => (0usize..4).prop_map(Op::Reference),
        1 => (0usize..64).prop_map(Op::Preset),
        1 => Just(Op::Step),
    ]
}

fn timed_run(h: &mut Harness<'static, BrazoApp>) -> Result<(), TestCaseError> {
    let started = Instant::now();
    // A retune marks the trace; the app settles within a few passes when paused.
    h.run_steps(3);
    prop_assert!(
        started.elapsed() < FRAME_BOUND,
        "frames took {:?}",
        started.elapsed()
    );
    Ok(())
}

/// Opens the combo box `combo` and picks `item` if it is offered; closes it otherwise.
fn pick(h: &mut Harness<'static, BrazoApp>, combo: &str, item: &str) -> Result<(), TestCaseError> {
    h.get_by_label(combo).click();
    timed_run(h)?;
    // A long list scrolls: an item below its end is scrolled to before the click (a click at
    // its clipped place would land on whatever lies under the popup).
    let Some(node) = h.query_by_label(item) else {
        h.key_press(egui::Key::Escape);
        return timed_run(h);
    };
    node.scroll_to_me();
    timed_run(h)?;
    match h.query_by_label(item) {
        Some(node) => node.click(),
        None => h.key_press(egui::Key::Escape),
    }
    timed_run(h)
}

fn apply(h: &mut Harness<'static, BrazoApp>, op: &Op) -> Result<(), TestCaseError> {
    match op {
        Op::Drag { index, dx } => {
            let rects: Vec<egui::Rect> = h
                .query_all_by_role(Role::Slider)
                .map(|n| n.rect())
                .collect();
            if rects.is_empty() {
                return Ok(());
            }
            let rect = rects[index % rects.len()];
            let start = rect.center();
            h.drag_at(start);
            timed_run(h)?;
            h.hover_at(start + egui::vec2(dx * 0.5, 0.0));
            timed_run(h)?;
            h.hover_at(start + egui::vec2(*dx, 0.0));
            timed_run(h)?;
            h.drop_at(start + egui::vec2(*dx, 0.0));
            timed_run(h)
        }
        Op::Robot(i) => pick(h, "robot", RobotModel::ALL[*i].key()),
        Op::Controller(i) => pick(h, "controller", ControllerKind::ALL[*i].label()),
        Op::Reference(i) => pick(h, "reference", ReferenceKind::ALL[*i].key()),
        Op::Preset(i) => {
            h.state_mut().runner.apply(Edit::Replace {
                scenario: Box::new(preset(*i)),
                note: None,
            });
            timed_run(h)
        }
        Op::Step => {
            h.state_mut().runner.step_for(0.02);
            timed_run(h)
        }
    }
}

/// The parts of a scenario that one edit may change, by name.
fn sections(sc: &Scenario) -> Vec<(&'static str, String)> {
    vec![
        ("name", format!("{:?}", (&sc.name, &sc.description))),
        ("duration", format!("{:?}", sc.duration_s.to_bits())),
        ("robot", format!("{:?}", sc.robot)),
        ("initial", format!("{:?}", sc.initial)),
        ("reference", format!("{:?}", sc.reference)),
        ("controller", format!("{:?}", sc.controller)),
        ("integrator", format!("{:?}", sc.integrator)),
        ("control", format!("{:?}", sc.control)),
        ("metrics", format!("{:?}", sc.metrics)),
        ("plant", format!("{:?}", sc.plant)),
        ("disturbance", format!("{:?}", sc.disturbance)),
        ("sensor_noise", format!("{:?}", sc.sensor_noise)),
    ]
}

/// What each operation may change: a step nothing; a slider one section (its own; the step h
/// the control period with it); a switch of
/// the law only the controller; a switch of the reference only the reference; a switch of the
/// robot the robot and what has one entry a joint (the start, the reference, the gains); a
/// preset anything. And a switch that took effect selected what was picked.
fn only_the_edit_changed(
    op: &Op,
    before: &Scenario,
    after: &Scenario,
) -> Result<(), TestCaseError> {
    let changed: Vec<&str> = sections(before)
        .into_iter()
        .zip(sections(after))
        .filter(|(a, b)| a.1 != b.1)
        .map(|(a, _)| a.0)
        .collect();
    let allowed: &[&str] = match op {
        Op::Step => &[],
        Op::Drag { .. } => {
            // The step slider moves Ts with h (Ts stays a whole multiple of h, with a note).
            prop_assert!(
                changed.len() <= 1 || changed == ["integrator", "control"],
                "{op:?} changed {changed:?}"
            );
            return Ok(());
        }
        Op::Controller(i) => {
            if !changed.is_empty() {
                prop_assert_eq!(after.controller.kind, ControllerKind::ALL[*i]);
            }
            &["controller"]
        }
        Op::Reference(i) => {
            if !changed.is_empty() {
                prop_assert_eq!(after.reference.kind, ReferenceKind::ALL[*i]);
            }
            &["reference"]
        }
        Op::Robot(i) => {
            if !changed.is_empty() {
                prop_assert_eq!(after.robot.model, RobotModel::ALL[*i]);
            }
            &[
                "robot",
                "initial",
                "reference",
                "controller",
                "control",
                "plant",
                "disturbance",
                "sensor_noise",
            ]
        }
        Op::Preset(_) => return Ok(()),
    };
    let extra: Vec<&&str> = changed.iter().filter(|c| !allowed.contains(c)).collect();
    prop_assert!(
        extra.is_empty(),
        "{op:?} also changed {extra:?} (changed: {changed:?})"
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10, max_shrink_iters: 20, .. ProptestConfig::default() })]

    #[test]
    fn random_edits_keep_the_scenario_valid_and_every_frame_bounded(
        start in 0usize..64,
        ops in prop::collection::vec(op(), 1..10),
    ) {
        let mut h = harness(preset(start));
        timed_run(&mut h)?;
        for op in &ops {
            let before = h.state().runner.scenario().clone();
            apply(&mut h, op)?;
            let app = h.state();
            let sc = app.runner.scenario();
            // The scenario the app holds always builds...
            prop_assert!(Session::new(sc).is_ok(), "{op:?} left an invalid scenario: {:?}", Session::new(sc).err());
            // ... reads back from its own file ...
            let text = sc.to_toml_string().map_err(|e| TestCaseError::fail(e.to_string()))?;
            let back = brazo_sim::load(&text).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
            prop_assert_eq!(&back.scenario, sc);
            // ... and only what the user edited changed.
            only_the_edit_changed(op, &before, sc)?;
            // A switch never leaves a permanent rejection behind.
            if matches!(op, Op::Robot(_) | Op::Reference(_) | Op::Controller(_)) {
                prop_assert!(app.runner.config_error.is_none(), "{op:?}: {:?}", app.runner.config_error);
            }
        }
    }
}

/// Loading a scenario whose values sit anywhere in their ranges and drawing it changes nothing:
/// the sliders show what was loaded, unclamped.
#[test]
fn drawing_the_panel_never_changes_a_loaded_scenario() {
    for (name, text) in brazo_sim::presets::PRESETS {
        let scenario = brazo_sim::load(text).expect("preset").scenario;
        let mut h = harness(scenario.clone());
        h.run_steps(3);
        assert_eq!(h.state().runner.scenario(), &scenario, "{name}");
    }
    // A value far outside a slider's usual span (but physical) is kept as loaded.
    let mut s = preset(0);
    s.duration_s = 9.0e4;
    let mut h = harness(s.clone());
    h.run_steps(3);
    assert_eq!(h.state().runner.scenario(), &s);
}

/// Every text a declaration shows (docs in tooltips, units after values) can be drawn with the
/// app's fonts: the harness panics on a missing glyph, and so would a user see tofu.
#[test]
fn every_declared_text_has_glyphs() {
    let mut h = harness(preset(0));
    h.run();
    let mut texts: Vec<String> = Vec::new();
    let mut add = |specs: &[brazo_sim::params::ParamSpec]| {
        for s in specs {
            texts.push(s.doc.to_string());
            texts.push(s.unit.to_string());
            if let Some(a) = s.alt {
                texts.push(a.unit.to_string());
            }
        }
    };
    for k in ControllerKind::ALL {
        add(k.params());
    }
    for k in ReferenceKind::ALL {
        add(k.params());
    }
    for m in RobotModel::ALL.into_iter().chain([RobotModel::Urdf]) {
        add(m.params());
    }
    add(brazo_sim::scenario::INITIAL_PARAMS);
    add(brazo_sim::perturb::PLANT_PARAMS);
    add(brazo_sim::perturb::DISTURBANCE_PARAMS);
    add(brazo_sim::perturb::SENSOR_NOISE_PARAMS);
    let run: Vec<_> = brazo_sim::scenario::RUN_PARAMS
        .iter()
        .map(|p| p.1)
        .collect();
    add(&run);
    texts.extend(
        brazo_sim::metrics::METRIC_DOCS
            .iter()
            .map(|d| d.to_string()),
    );
    // The Seeds window's list and errata.
    for i in brazo_sim::seeds::ITEMS {
        texts.push(format!("{}: {}", i.name, i.title));
    }
    for e in brazo_sim::seeds::ERRATA {
        texts.push(format!("{} {}", e.place, e.text));
    }
    let font = egui::FontId::proportional(12.0);
    let ctx = h.ctx.clone();
    for t in texts {
        let missing: Vec<char> =
            ctx.fonts_mut(|f| t.chars().filter(|c| !f.has_glyph(&font, *c)).collect());
        assert!(missing.is_empty(), "{t:?}: no glyph for {missing:?}");
    }
}

/// The drags above reach the sliders: dragging every slider far right changes the scenario
/// (or the speed) for nearly all of them, and the result still builds.
#[test]
fn dragging_every_slider_to_its_extreme_edits_and_stays_valid() {
    // Tall enough that the whole side panel is on screen (drags land on every slider).
    let mut h = common::harness_sized(preset(1), [1280.0, 1800.0]);
    h.run_steps(3);
    let count = h.query_all_by_role(Role::Slider).count();
    assert!(count > 10, "{count} sliders");
    let mut changed = 0;
    for i in 0..count {
        let before = (h.state().runner.scenario().clone(), h.state().runner.speed);
        apply(
            &mut h,
            &Op::Drag {
                index: i,
                dx: 3000.0,
            },
        )
        .expect("frames finish");
        let after = (h.state().runner.scenario().clone(), h.state().runner.speed);
        if after != before {
            changed += 1;
        }
        assert!(
            Session::new(&after.0).is_ok(),
            "slider {i}: {:?}",
            h.state().runner.config_error
        );
    }
    assert!(
        changed * 4 >= count * 3,
        "only {changed} of {count} sliders changed anything"
    );
}

/// A sequence the property once shrank to (a clean-clone CI run: "frames took 26 s"): sliding
/// mode with a saturated switch on the 3-joint arm, a slider dragged far past its end.
#[test]
fn the_sequence_that_once_took_26_seconds_a_frame_is_bounded() {
    let start = brazo_sim::presets::PRESETS
        .iter()
        .position(|(name, _)| *name == "seed000_sliding_sat.toml")
        .expect("preset");
    let ops = [
        Op::Robot(2),
        Op::Drag { index: 9, dx: 41.2 },
        Op::Step,
        Op::Reference(3),
        Op::Drag {
            index: 0,
            dx: -1853.0,
        },
        Op::Step,
        Op::Drag {
            index: 18,
            dx: 31.7,
        },
    ];
    let mut h = harness(preset(start));
    timed_run(&mut h).unwrap();
    for op in &ops {
        let t = Instant::now();
        apply(&mut h, op).unwrap();
        eprintln!("{op:?}: {:?}", t.elapsed());
    }
}
