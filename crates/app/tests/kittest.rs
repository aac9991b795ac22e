//! Drives the real `BrazoApp` headless (`egui_kittest` + wgpu software rendering): picks a
//! controller, drags a gain slider found by its accessible label, steps the simulation and
//! checks the live retune; keeps a snapshot of each view.

mod common;

use brazo_app::BrazoApp;
use brazo_sim::control::ControllerKind;
use common::{harness, preset};
use egui::accesskit::Role;
use egui_kittest::kittest::Queryable as _;
use egui_kittest::SnapshotOptions;

fn gain(app: &BrazoApp, key: &str) -> Vec<f64> {
    let context = app.runner.session.default_context();
    app.runner
        .scenario()
        .controller
        .reader(&context)
        .per_joint(key, app.runner.session.dof())
        .unwrap_or_default()
}

fn final_q(app: &BrazoApp) -> Vec<f64> {
    app.runner.session.sample().expect("sample").q
}

#[test]
fn dragging_a_gain_slider_retunes_live_and_changes_the_trajectory() {
    let scenario = preset("feeding_circle.toml");
    let mut untouched = brazo_app::runner::Runner::new(scenario.clone()).expect("runner");
    untouched.step_for(0.5);

    let mut h = harness(scenario);
    h.run();
    h.state_mut().runner.step_for(0.25);
    h.run();
    let k_before = gain(h.state(), "k");
    let title_before = h.state().window_title();

    // Drag the k1 slider to the right.
    let rect = h.get_by_role_and_label(Role::Slider, "k1").rect();
    let start = egui::pos2(rect.left() + 30.0, rect.center().y);
    h.drag_at(start);
    h.run();
    for dx in [10.0, 20.0, 30.0, 40.0] {
        h.hover_at(start + egui::vec2(dx, 0.0));
        h.run();
    }
    h.drop_at(start + egui::vec2(40.0, 0.0));
    h.run();

    let k_after = gain(h.state(), "k");
    assert_eq!(k_before.len(), 2);
    assert!(
        k_after[0] > k_before[0] * 1.05,
        "k1 should grow: {k_before:?} -> {k_after:?}"
    );
    assert_eq!(k_after[1], k_before[1], "k2 is untouched");
    assert_eq!(
        h.state().runner.session.time_s(),
        0.25,
        "a retune does not reset"
    );
    // The title shows the first gain (lambda1), which this drag leaves alone.
    assert_eq!(h.state().window_title(), title_before);

    h.state_mut().runner.step_for(0.25);
    h.run();
    let app = h.state();
    assert!(app.runner.error.is_none(), "{:?}", app.runner.error);
    assert_eq!(
        app.runner.session.retune_steps().len(),
        1,
        "the retune took effect once (a marker on every trace)"
    );
    let (a, b) = (final_q(app), untouched.session.sample().expect("sample").q);
    let diff: f64 = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).sum();
    assert!(
        diff > 1e-6,
        "trajectory unchanged by the retune: {a:?} vs {b:?}"
    );
}

#[test]
fn choosing_a_controller_in_the_combo_box_switches_the_law() {
    let mut h = harness(preset("feeding_circle.toml"));
    h.run();
    h.get_by_label("controller").click();
    h.run();
    h.get_by_label(ControllerKind::PdGravity.label()).click();
    h.run();
    let app = h.state();
    assert_eq!(
        app.runner.scenario().controller.kind,
        ControllerKind::PdGravity
    );
    assert!(
        app.window_title().contains("pd_gravity"),
        "{}",
        app.window_title()
    );
    // Its gains are now sliders.
    h.get_by_role_and_label(Role::Slider, "kp1");
    h.get_by_role_and_label(Role::Slider, "kv2");
}

#[test]
fn a_diverging_run_shows_the_error_and_keeps_the_ui_alive() {
    // Lyapunov law on the stiff arm with a far too large step: must stop with an explanation.
    let mut s = preset("seed000_table1_ctrl19_alpha2_9.toml");
    s.integrator.step_s = 5e-3;
    let mut h = harness(s);
    h.run();
    h.state_mut().runner.step_for(2.0);
    h.run();
    let app = h.state();
    let err = app
        .runner
        .error
        .clone()
        .expect("the run diverges and says so");
    assert!(!err.is_empty());
    assert!(!app.runner.running);
    // The explanation is on screen (first line is enough to find it).
    let first_line = err.lines().next().unwrap_or_default().to_owned();
    h.get_by_label_contains(&first_line[..first_line.len().min(40)]);
}

#[test]
fn snapshots_of_each_view() {
    let mut h = harness(preset("seed000_table2_sliding_k1.toml"));
    h.run();
    h.state_mut().runner.step_for(2.0);
    h.run();
    let image = h.render().expect("render");
    let ppp = 1.0;
    let options = SnapshotOptions::new()
        .threshold(2.0)
        .max_failed_pixels(2000);
    let names = ["arm", "phase", "lyapunov", "joints"];
    for (name, rect) in names.iter().zip(h.state().views.rects.clone()) {
        let x = (rect.left() * ppp) as u32;
        let y = (rect.top() * ppp) as u32;
        let w = ((rect.width() * ppp) as u32).min(image.width() - x);
        let hgt = ((rect.height() * ppp) as u32).min(image.height() - y);
        let crop = image::imageops::crop_imm(&image, x, y, w, hgt).to_image();
        egui_kittest::image_snapshot_options(&crop, format!("view_{name}"), &options);
    }
}

#[test]
fn every_robot_can_be_chosen_and_runs() {
    let mut h = harness(preset("feeding_circle.toml"));
    h.run();
    for model in brazo_sim::scenario::RobotModel::ALL {
        h.get_by_label("robot").click();
        h.run();
        h.get_by_label(model.key()).click();
        h.run();
        h.state_mut().runner.step_for(0.2);
        h.run();
        let app = h.state();
        assert_eq!(
            app.runner.scenario().robot.model,
            model,
            "{:?}",
            app.runner.config_error
        );
        assert_eq!(Some(app.runner.session.dof()), model.dof());
        assert!(
            app.runner.error.is_none(),
            "{model:?}: {:?}",
            app.runner.error
        );
        assert!(app.runner.session.time_s() > 0.19);
        // One slider per joint for the gains and the initial angles.
        h.get_by_role_and_label(Role::Slider, &format!("q{}(0)", app.runner.session.dof()));
    }
}
