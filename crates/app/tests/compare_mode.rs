//! Compare mode driven through the real UI: a compare preset overlays its runs, the side
//! panel retunes only the selected run, runs are duplicated, selected and removed, and the
//! live table has the columns of `brazo compare`. Also the plant / disturbance / noise groups.

mod common;

use brazo_app::BrazoApp;
use common::{harness, harness_sized, preset};
use egui::accesskit::Role;
use egui_kittest::kittest::Queryable as _;
use egui_kittest::Harness;

fn open_compare_preset(h: &mut Harness<'static, BrazoApp>, name: &str) {
    h.get_by_label("compare preset").click();
    h.run();
    h.get_by_label(name).click();
    h.run();
}

/// A harness in compare mode: compare preset `name` opened over the feeding circle, every
/// run advanced `sim_s` seconds of simulated time.
fn compare_harness(name: &str, sim_s: f64) -> Harness<'static, BrazoApp> {
    let mut h = harness(preset("feeding_circle.toml"));
    h.run();
    open_compare_preset(&mut h, name);
    step_all(&mut h, sim_s);
    h
}

fn step_all(h: &mut Harness<'static, BrazoApp>, sim_s: f64) {
    let app = h.state_mut();
    let main = &mut app.runner;
    app.compare
        .as_mut()
        .expect("comparing")
        .step_all(main, sim_s);
    h.run();
}

#[test]
fn a_compare_preset_opens_every_run_and_a_live_table() {
    let mut h = harness(preset("feeding_circle.toml"));
    h.run();
    open_compare_preset(&mut h, "compare_seed000_tables45_laws");
    let c = h.state().compare.as_ref().expect("compare mode");
    assert_eq!(c.len(), 4);
    assert_eq!(
        h.state().runner.scenario().controller.kind.key(),
        "lyapunov_cosh"
    );
    step_all(&mut h, 0.5);
    let app = h.state();
    let c = app.compare.as_ref().expect("compare mode");
    let times: Vec<f64> = c
        .ordered(&app.runner)
        .iter()
        .map(|r| r.2.session.time_s())
        .collect();
    assert!(
        times.iter().all(|t| (t - 0.5).abs() < 1e-9),
        "runs at one time: {times:?}"
    );
    let csv = c.table_csv(&app.runner);
    let mut lines = csv.lines();
    let header = lines.next().expect("header");
    assert!(
        header.starts_with("scenario,joint,effort_nm2_s,reach_s,settle_s,l2_rad,peak_tau_nm,"),
        "{header}"
    );
    assert_eq!(lines.count(), 8, "four runs, two joints");
    // The same numbers as a headless run of the same preset to the same time.
    let mut alone = brazo_sim::Session::new(&preset("seed000_table45_sliding.toml")).unwrap();
    for _ in 0..5000 {
        alone.step().unwrap();
    }
    let effort = alone.metrics().joints[0].effort_nm2_s;
    let row = csv
        .lines()
        .find(|l| l.starts_with("(49) sliding,1,"))
        .expect("sliding row");
    let cell: f64 = row.split(',').nth(2).unwrap().parse().unwrap();
    assert!(
        (cell - effort).abs() <= 1e-12 * effort.abs(),
        "{cell} vs {effort}"
    );
    // The table and the legends name the runs.
    assert!(h.query_all_by_label("(49) sliding").count() >= 2);
}

#[test]
fn the_side_panel_retunes_only_the_selected_run() {
    let mut h = harness(preset("feeding_circle.toml"));
    h.run();
    h.get_by_label("Compare").click();
    h.run();
    assert_eq!(h.state().compare.as_ref().expect("comparing").len(), 2);
    step_all(&mut h, 0.2);
    let rect = h.get_by_role_and_label(Role::Slider, "k1").rect();
    let start = egui::pos2(rect.left() + 30.0, rect.center().y);
    h.drag_at(start);
    h.run();
    h.hover_at(start + egui::vec2(40.0, 0.0));
    h.run();
    h.drop_at(start + egui::vec2(40.0, 0.0));
    h.run();
    step_all(&mut h, 0.3);
    let app = h.state();
    let other = &app.compare.as_ref().expect("comparing").others[0].runner;
    assert_ne!(
        app.runner.scenario().controller,
        other.scenario().controller
    );
    assert_eq!(app.runner.session.retune_steps().len(), 1);
    assert!(other.session.retune_steps().is_empty());
    let (a, b) = (
        app.runner.session.sample().unwrap().q,
        other.session.sample().unwrap().q,
    );
    assert!(
        (a[0] - b[0]).abs() + (a[1] - b[1]).abs() > 1e-9,
        "{a:?} {b:?}"
    );
}

#[test]
fn runs_are_duplicated_selected_removed_and_compare_mode_left() {
    let mut h = harness(preset("seed000_table45_sliding.toml"));
    h.run();
    open_compare_preset(&mut h, "compare_seed000_fig29_sliding_k");
    assert_eq!(h.state().compare.as_ref().unwrap().len(), 4);
    h.get_by_label("Duplicate").click();
    h.run();
    let c = h.state().compare.as_ref().unwrap();
    assert_eq!(c.len(), 5);
    assert!(c.others.iter().any(|s| s.label == "k = 1 (copy)"));
    // Select another run by its name: the side panel now edits it.
    // The runs list of the side panel comes first (the table names the runs too).
    h.query_all_by_label("k = 50")
        .next()
        .expect("listed")
        .click();
    h.run();
    assert_eq!(h.state().compare.as_ref().unwrap().main_label, "k = 50");
    let k: Vec<f64> = {
        let app = h.state();
        let ctx = app.runner.session.default_context();
        app.runner
            .scenario()
            .controller
            .reader(&ctx)
            .per_joint("k", 2)
            .unwrap()
    };
    assert_eq!(k, vec![50.0, 50.0]);
    h.get_by_label("Remove").click();
    h.run();
    let c = h.state().compare.as_ref().unwrap();
    assert_eq!(c.len(), 4);
    assert!(c.ordered(&h.state().runner).iter().all(|r| r.0 != "k = 50"));
    h.get_by_label("Leave compare").click();
    h.run();
    assert!(h.state().compare.is_none());
}

#[test]
fn the_plant_group_sets_a_payload_and_clears_it() {
    let mut h = harness_sized(preset("seed000_table45_ctrl23.toml"), [1280.0, 1800.0]);
    h.run();
    h.state_mut().runner.step_for(0.1);
    h.run();
    h.get_by_label("Plant: simulated arm vs model").click();
    h.run();
    let rect = h.get_by_role_and_label(Role::Slider, "payload").rect();
    let start = egui::pos2(rect.left() + 2.0, rect.center().y);
    h.drag_at(start);
    h.run();
    h.hover_at(start + egui::vec2(60.0, 0.0));
    h.run();
    h.drop_at(start + egui::vec2(60.0, 0.0));
    h.run();
    let app = h.state();
    let payload = app.runner.scenario().plant.get("payload_kg").cloned();
    assert!(
        matches!(payload, Some(brazo_sim::params::ParamValue::Number(p)) if p > 0.0),
        "{payload:?} ({:?})",
        app.runner.config_error
    );
    assert_eq!(
        app.runner.session.time_s(),
        0.0,
        "a new plant restarts the run"
    );
    h.get_by_label("Plant: simulated arm vs model (set)");
    h.get_by_label("Clear").click();
    h.run();
    h.run();
    let app = h.state();
    assert!(
        app.runner.scenario().plant.is_empty(),
        "{:?} {:?}",
        app.runner.scenario().plant,
        app.runner.config_error
    );
}

#[test]
fn the_disturbance_and_noise_groups_show_their_sliders() {
    let mut h = harness_sized(preset("seed000_table45_sliding.toml"), [1280.0, 2400.0]);
    h.run();
    h.get_by_label("Disturbance torque").click();
    h.run();
    h.get_by_label("Sensor noise").click();
    h.run();
    for label in [
        "d_amplitude1",
        "d_amplitude2",
        "d_start",
        "d_frequency",
        "d_seed",
        "q_std1",
        "dq_std2",
        "noise_seed",
    ] {
        h.get_by_role_and_label(Role::Slider, label);
    }
    h.get_by_label("d_kind");
}

/// The views shade `V̇ > 0` where the metric counts it: the free arm with the printed
/// Coriolis matrix gains energy at times, the derived one conserves it (its `V̇` only rounding),
/// so only the first run has intervals, and both runs' agree with their `dV/dt>0 s` cells.
#[test]
fn vdot_positive_intervals_are_the_metrics_own() {
    let h = compare_harness("compare_seed000_coriolis_printed", 2.0);
    let app = h.state();
    let c = app.compare.as_ref().expect("compare mode");
    for (label, _, runner, _) in c.ordered(&app.runner) {
        let intervals = runner.series.lock().vdot_positive.clone();
        let shaded: f64 = intervals.iter().map(|i| i[1] - i[0]).sum();
        let metric = runner
            .session
            .metrics()
            .vdot_positive_s
            .expect("a law with V");
        match label {
            "printed C" => {
                assert!(metric > 0.1, "{label}: {metric} s with V̇ > 0");
                // The shading spans the counted time, to a recorded sample per interval.
                let slack = 1e-3 * (intervals.len() as f64 + 1.0);
                assert!(
                    (shaded - metric).abs() <= slack,
                    "{label}: {shaded} vs {metric}"
                );
            }
            "derived C" => {
                assert_eq!(metric, 0.0, "{label}");
                assert!(intervals.is_empty(), "{label}: {intervals:?}");
            }
            other => panic!("unexpected run {other}"),
        }
    }
}

/// In compare mode the τ spectrum shows every run's, in its colour (`BRAZO_TEST_PNG=DIR`
/// keeps the picture to look at).
#[test]
fn the_spectrum_shows_every_run() {
    let mut h = compare_harness("compare_seed000_fig29_sliding_k", 1.0);
    h.get_by_label("τ spectrum").click();
    // A short joints view shows one plot at a time: the third.
    h.state_mut()
        .views
        .get_mut::<brazo_app::views::JointsView>()
        .expect("registered")
        .shown = 2;
    h.run();
    assert!(
        h.state()
            .views
            .get::<brazo_app::views::JointsView>()
            .expect("registered")
            .spectrum
    );
    let image = h.render().expect("render");
    if let Some(dir) = std::env::var_os("BRAZO_TEST_PNG") {
        image
            .save(std::path::Path::new(&dir).join("compare_spectrum.png"))
            .expect("save");
    }
    let view = h.state().views.rects[3];
    let app = h.state();
    let colours: Vec<[u8; 3]> = app
        .compare
        .as_ref()
        .expect("compare mode")
        .ordered(&app.runner)
        .iter()
        .map(|r| {
            let c = brazo_app::plot::to_color32(brazo_app::panels::run_color(r.1));
            [c.r(), c.g(), c.b()]
        })
        .collect();
    assert_eq!(colours.len(), 4);
    for c in colours {
        let n = (view.top() as u32..(view.bottom() as u32).min(image.height()))
            .flat_map(|y| {
                (view.left() as u32..(view.right() as u32).min(image.width())).map(move |x| (x, y))
            })
            .filter(|&(x, y)| {
                let p = image.get_pixel(x, y).0;
                (0..3).all(|k| p[k].abs_diff(c[k]) <= 24)
            })
            .count();
        assert!(
            n >= 100,
            "run colour {c:?}: {n} pixels in the spectrum view"
        );
    }
}

/// The compare limit itself: a comparison grown to eight runs holds eight, each in its own
/// colour, all stepped together and listed in the live table; a ninth is refused with the
/// limit named, and so is a comparison file of nine runs.
#[test]
fn eight_runs_are_compared_and_a_ninth_is_refused() {
    let mut h = harness(preset("seed000_table45_sliding.toml"));
    h.run();
    open_compare_preset(&mut h, "compare_seed000_fig29_sliding_k");
    while h.state().compare.as_ref().unwrap().len() < brazo_sim::compare::MAX_RUNS {
        let before = h.state().compare.as_ref().unwrap().len();
        h.get_by_label("Duplicate").click();
        h.run();
        assert_eq!(h.state().compare.as_ref().unwrap().len(), before + 1);
    }
    assert_eq!(brazo_sim::compare::MAX_RUNS, 8);
    {
        let c = h.state().compare.as_ref().unwrap();
        let mut colors: Vec<usize> = c.others.iter().map(|s| s.color).collect();
        colors.push(c.main_color);
        colors.sort_unstable();
        colors.dedup();
        assert_eq!(colors.len(), 8, "eight runs, eight colours: {colors:?}");
    }
    step_all(&mut h, 0.05);
    {
        let app = h.state();
        let c = app.compare.as_ref().unwrap();
        let t_main = app.runner.session.time_s();
        assert!(t_main >= 0.05 - 1e-9, "the selected run is at {t_main} s");
        for s in &c.others {
            assert_eq!(
                s.runner.session.time_s().to_bits(),
                t_main.to_bits(),
                "{} is not at the selected run's time",
                s.label
            );
        }
        assert_eq!(c.ordered(&app.runner).len(), 8);
    }
    // The table lists every run by its label: the copies have their own.
    assert!(h.query_all_by_label("k = 1 (copy)").count() >= 1);
    // A ninth: refused, the limit named, nothing lost.
    h.get_by_label("Duplicate").click();
    h.run();
    let c = h.state().compare.as_ref().unwrap();
    assert_eq!(c.len(), 8);
    assert_eq!(
        c.message.as_deref(),
        Some("a comparison holds at most 8 runs")
    );
    assert!(h
        .query_by_label("a comparison holds at most 8 runs")
        .is_some());
    // Nine runs from files: refused before anything opens.
    let dir = std::env::temp_dir().join(format!("brazo-nine-runs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("nine.toml");
    let runs: String = (1..=9)
        .map(|i| format!("[[compare.run]]\nlabel = \"run {i}\"\nscenario = \"feeding_circle\"\n"))
        .collect();
    std::fs::write(&file, format!("[compare]\ntitle = \"nine\"\n{runs}")).unwrap();
    let err = brazo_app::compare::comparison_from_files(&[file]).expect_err("nine runs");
    assert!(err.contains("at most 8"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}
