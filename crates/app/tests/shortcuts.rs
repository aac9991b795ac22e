//! Keyboard shortcuts through the real UI: Space plays and pauses, S steps 10 ms, R resets,
//! F1 shows the help listing them; none act while a text field has the keyboard.

mod common;

use common::{harness, preset};
use egui_kittest::kittest::Queryable as _;

#[test]
fn space_s_and_r_drive_the_run_and_f1_lists_them() {
    let mut h = harness(preset("seed000_table45_sliding.toml"));
    h.run();
    assert!(!h.state().runner.running);
    // S: 10 ms of simulated time, paused.
    h.key_press(egui::Key::S);
    h.run();
    let t = h.state().runner.session.time_s();
    assert!((t - 0.01).abs() < 1e-9, "S stepped to {t}");
    h.key_press(egui::Key::S);
    h.run();
    assert!((h.state().runner.session.time_s() - 0.02).abs() < 1e-9);
    // Space: play, then pause (the UI repaints while running: step, not run).
    h.key_press(egui::Key::Space);
    h.step();
    assert!(h.state().runner.running, "Space plays");
    h.key_press(egui::Key::Space);
    h.step();
    assert!(!h.state().runner.running, "Space pauses");
    // R: back to t = 0.
    h.key_press(egui::Key::R);
    h.run();
    assert_eq!(h.state().runner.session.time_s(), 0.0);
    // F1: the help lists every shortcut.
    h.key_press(egui::Key::F1);
    h.run();
    assert!(
        h.state()
            .tools
            .get::<brazo_app::tools::HelpUi>()
            .expect("registered")
            .open
    );
    for (key, what) in brazo_app::controls::SHORTCUTS {
        assert!(h.query_by_label(key).is_some(), "{key} is not listed");
        assert!(h.query_by_label(what).is_some(), "{what} is not listed");
    }
    h.key_press(egui::Key::F1);
    h.run();
    assert!(
        !h.state()
            .tools
            .get::<brazo_app::tools::HelpUi>()
            .expect("registered")
            .open
    );
}

#[test]
fn keys_typed_into_a_text_field_are_not_shortcuts() {
    let mut h = harness(preset("seed000_table45_sliding.toml"));
    h.run();
    h.state_mut().runner.step_for(0.05);
    h.run();
    // Focus the value field of a gain (a DragValue) and type into it.
    let field = h
        .query_all_by_role(egui::accesskit::Role::SpinButton)
        .next()
        .expect("a value field");
    field.click();
    h.run();
    h.key_press(egui::Key::R);
    h.key_press(egui::Key::S);
    h.key_press(egui::Key::Space);
    h.run();
    let app = h.state();
    assert!(!app.runner.running, "Space in a text field does not play");
    assert!(
        (app.runner.session.time_s() - 0.05).abs() < 1e-9,
        "R and S in a text field do not reset or step: t = {}",
        app.runner.session.time_s()
    );
}
