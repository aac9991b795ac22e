//! The law editor (#29) against the real app (`egui_kittest`): "edit as text" turns the running
//! built-in law into its text and the run goes on as before, bit for bit; a broken edit keeps
//! the last valid law running and says where the text is wrong; a valid edit retunes live; the
//! declared parameters get sliders.

mod common;

use brazo_sim::params::ParamValue;
use brazo_sim::Session;
use common::{harness, preset};
use egui::accesskit::Role;
use egui_kittest::kittest::Queryable as _;
use egui_kittest::Harness;

use brazo_app::BrazoApp;

fn tau(h: &Harness<'static, BrazoApp>) -> String {
    match h.state().runner.scenario().controller.params.get("tau") {
        Some(ParamValue::Word(t)) => t.clone(),
        other => panic!("no text: {other:?}"),
    }
}

/// Types `text` at the end of the editor's torque field.
fn type_into_tau(h: &mut Harness<'static, BrazoApp>, text: &str) {
    let field = h
        .query_all_by_role(Role::MultilineTextInput)
        .next()
        .expect("the torque's text field");
    field.focus();
    h.run();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::End);
    h.run();
    h.query_all_by_role(Role::MultilineTextInput)
        .next()
        .expect("the torque's text field")
        .type_text(text);
    h.run_steps(3);
}

#[test]
fn edit_as_text_then_break_and_mend_the_law() {
    let sc = preset("seed003_pd.toml");
    let mut h = harness(sc.clone());
    h.run();
    h.get_by_label("Edit as text…").click();
    h.run_steps(3);
    let app = h.state();
    let c = &app.runner.scenario().controller;
    assert_eq!(c.kind.key(), "custom");
    assert_eq!(tau(&h), "-kp*e - kv*de + g");
    assert_eq!(
        c.param["kp"].value,
        ParamValue::List(vec![12.0, 40.0, 3.0]),
        "the preset's gains"
    );
    assert!(
        h.query_by_label("Your own law").is_some(),
        "the window opened"
    );
    // The declared parameters have sliders.
    for label in ["kp[1]", "kp[3]", "kv[2]"] {
        assert!(
            h.query_by_role_and_label(Role::Slider, label).is_some(),
            "no slider {label}"
        );
    }
    // The run goes on as the built-in law's, bit for bit.
    h.state_mut().runner.step_for(0.5);
    let mut built_in = Session::new(&sc).expect("builds");
    built_in
        .step_many(h.state().runner.session.steps())
        .expect("runs");
    let (a, b) = (
        h.state().runner.session.sample().expect("row"),
        built_in.sample().expect("row"),
    );
    assert_eq!(
        a.q.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        b.q.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );

    // A broken edit: the law that ran keeps running, the error says where.
    type_into_tau(&mut h, " +");
    assert_eq!(
        tau(&h),
        "-kp*e - kv*de + g",
        "the broken text was not installed"
    );
    assert!(
        h.query_by_label_contains("line 1, column").is_some()
            && h.query_by_label_contains("the last valid law keeps running")
                .is_some(),
        "the error under the text"
    );
    // Mended: the new law runs at once, without a reset.
    let t = h.state().runner.session.time_s();
    type_into_tau(&mut h, " 0.5*g");
    assert_eq!(tau(&h), "-kp*e - kv*de + g + 0.5*g");
    assert!(h.query_by_label_contains("line 1, column").is_none());
    assert_eq!(
        h.state().runner.session.time_s(),
        t,
        "a retune, not a reset"
    );
}

#[test]
fn a_law_with_a_state_of_its_own_says_why_it_has_no_text() {
    let mut h = harness(preset("seed000_super_twisting.toml"));
    h.run();
    h.get_by_label("Edit as text…").click();
    h.run_steps(3);
    assert_eq!(
        h.state().runner.scenario().controller.kind.key(),
        "super_twisting",
        "the law is kept"
    );
    assert!(h
        .query_by_label_contains("a state of its own (an integral)")
        .is_some());
}
