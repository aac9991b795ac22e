//! An arm's URDF dropped on the window (or opened with Open…, the same path) against the real
//! app (`egui_kittest`): a first scenario on that arm replaces the run, the file carried in
//! it, and the arm runs; a scenario file dropped opens as before; a broken URDF says where it
//! is wrong and leaves the run as it was.

mod common;

use common::{harness, preset};

/// A file dropped on the window, as the native integration hands it over.
#[derive(Debug)]
struct Dropped {
    path: std::path::PathBuf,
    text: String,
}

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &std::path::Path {
        &self.path
    }
    fn bytes(&self) -> Result<Vec<u8>, String> {
        Ok(self.text.as_bytes().to_vec())
    }
}

fn drop_file(h: &mut egui_kittest::Harness<'static, brazo_app::BrazoApp>, name: &str, text: &str) {
    h.input_mut()
        .dropped_files
        .push(std::sync::Arc::new(Dropped {
            path: name.into(),
            text: text.into(),
        }));
    h.run_steps(3);
}

#[test]
fn a_dropped_urdf_starts_a_scenario_on_that_arm() {
    let mut h = harness(preset("seed003_pd.toml"));
    h.run();
    let ur5 = brazo_rbd_text("ur5");
    drop_file(&mut h, "my_ur5.urdf", &ur5);
    let app = h.state();
    let sc = app.runner.scenario();
    assert_eq!(sc.dof(), 6, "{:?}", app.share.message);
    assert_eq!(
        sc.files.get("my_ur5.urdf"),
        Some(&ur5),
        "the file is carried"
    );
    assert!(sc.name.contains("my_ur5.urdf"), "{}", sc.name);
    let session = &mut h.state_mut().runner.session;
    session.step_many(400).expect("the arm runs");
    assert!(
        session.time_s() > 0.19,
        "the arm runs: t = {}",
        session.time_s()
    );
    // A broken URDF: the message names the file and the line; the run stays.
    drop_file(
        &mut h,
        "broken.urdf",
        "<robot name=\"x\">\n  <link name=\"a\"\n",
    );
    let app = h.state();
    let (message, is_error) = app.share.message.clone().expect("a message");
    assert!(
        is_error && message.contains("broken.urdf") && message.contains("line"),
        "{message}"
    );
    assert_eq!(app.runner.scenario().dof(), 6, "the UR5 still runs");
    // A scenario dropped opens as a scenario.
    let text = brazo_sim::presets::preset("seed000_sliding_sat").unwrap();
    drop_file(&mut h, "sliding.toml", text);
    assert_eq!(h.state().runner.scenario().dof(), 2);
}

/// The bundled arm's URDF text, as a user's file would hold it.
fn brazo_rbd_text(name: &str) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/robots")
        .join(format!("{name}.urdf"));
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// An arm of more than three joints: the joints view offers one joint or all; picking joint 3
/// draws joint 3's curves alone (`chosen_joints`), picking "all joints" every joint again.
#[test]
fn the_joints_view_draws_one_joint_of_many() {
    use egui_kittest::kittest::Queryable as _;
    let mut h = harness(preset("urdf_panda_computed_torque.toml"));
    h.run();
    h.get_by_label("plotted").click();
    h.run();
    h.get_by_label("joint 3").click();
    h.run_steps(2);
    let joint = h
        .state()
        .views
        .get::<brazo_app::views::JointsView>()
        .expect("the joints view")
        .joint;
    assert_eq!(joint, Some(2));
    assert_eq!(brazo_app::panels::joints::chosen_joints(7, joint), vec![2]);
    h.get_by_label("plotted").click();
    h.run();
    h.get_by_label("all joints").click();
    h.run_steps(2);
    let joint = h
        .state()
        .views
        .get::<brazo_app::views::JointsView>()
        .unwrap()
        .joint;
    assert_eq!(joint, None);
    assert_eq!(
        brazo_app::panels::joints::chosen_joints(7, joint),
        (0..7).collect::<Vec<_>>()
    );
    // A joint past the arm's last (another arm was loaded) falls back to all.
    assert_eq!(
        brazo_app::panels::joints::chosen_joints(2, Some(5)),
        vec![0, 1]
    );
}

/// An arm of more than three joints has its sliders grouped by joint: "Joint 1" open, the
/// others closed until clicked; a slider moved under "Joint 2" retunes that joint's gain alone.
#[test]
fn the_sliders_of_many_joints_come_grouped_by_joint() {
    use egui_kittest::kittest::Queryable as _;
    let mut h = harness(preset("urdf_ur5_pd_gravity.toml"));
    h.run();
    assert!(h.query_all_by_label("kp1").count() > 0, "joint 1 open");
    assert_eq!(h.query_all_by_label("kp2").count(), 0, "joint 2 closed");
    let before = h.state().runner.scenario().controller.params.clone();
    // The controller's (the initial conditions' come next, with their own headers).
    h.get_all_by_label("Joint 2")
        .next()
        .expect("a header")
        .click();
    h.run();
    // The slider (its value box has the same label).
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "kp2")
        .increment_accesskit();
    h.run_steps(3);
    let after = h.state().runner.scenario().controller.params.clone();
    let list = |p: &brazo_sim::params::ParamSet| match p.get("kp") {
        Some(brazo_sim::params::ParamValue::List(l)) => l.clone(),
        other => panic!("kp: {other:?}"),
    };
    let (a, b) = (list(&before), list(&after));
    assert!(b[1] > a[1], "kp2 {} → {}", a[1], b[1]);
    for j in [0, 2, 3, 4, 5] {
        assert_eq!(a[j], b[j], "kp{} unchanged", j + 1);
    }
}
