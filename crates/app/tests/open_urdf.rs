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
    bytes: Vec<u8>,
}

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &std::path::Path {
        &self.path
    }
    fn bytes(&self) -> Result<Vec<u8>, String> {
        Ok(self.bytes.clone())
    }
}

fn drop_file(h: &mut egui_kittest::Harness<'static, brazo_app::BrazoApp>, name: &str, text: &str) {
    drop_files(h, &[(name, text.as_bytes())]);
}

/// Files dropped together, in one frame.
fn drop_files(
    h: &mut egui_kittest::Harness<'static, brazo_app::BrazoApp>,
    files: &[(&str, &[u8])],
) {
    for (name, bytes) in files {
        h.input_mut()
            .dropped_files
            .push(std::sync::Arc::new(Dropped {
                path: name.into(),
                bytes: bytes.to_vec(),
            }));
    }
    h.run_steps(3);
}

/// A one-joint arm drawn by an STL mesh and a COLLADA one.
const MESHED: &str = r#"<robot name="meshed"><link name="base"/>
<link name="arm"><inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01"/></inertial>
<visual><geometry><mesh filename="package://meshed/meshes/arm.stl"/></geometry></visual>
<visual><geometry><mesh filename="package://meshed/meshes/cover.dae"/></geometry></visual></link>
<joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 1 0"/><limit effort="20" lower="-3" upper="3"/></joint>
</robot>"#;

/// A binary STL of one triangle.
fn one_triangle_stl() -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend_from_slice(&1u32.to_le_bytes());
    for x in [
        0.0f32, 0.0, 1.0, 0.0, 0.0, 0.0, 0.3, 0.0, 0.0, 0.0, 0.0, 0.05,
    ] {
        b.extend_from_slice(&x.to_le_bytes());
    }
    b.extend_from_slice(&[0, 0]);
    b
}

/// A URDF dropped with its STL mesh carries it into its first scenario and says what is drawn
/// (the COLLADA mesh is not, and says why); an STL dropped alone joins the open arm's meshes,
/// and one the arm does not name is refused with its name.
#[test]
fn a_urdf_dropped_with_its_meshes_carries_them() {
    let mut h = harness(preset("seed003_pd.toml"));
    h.run();
    let stl = one_triangle_stl();
    drop_files(
        &mut h,
        &[("meshed.urdf", MESHED.as_bytes()), ("arm.stl", &stl)],
    );
    let app = h.state();
    let (message, is_error) = app.share.message.clone().expect("a message");
    assert!(
        !is_error && message.contains("1 of 2 meshes drawn") && message.contains(".dae"),
        "{message}"
    );
    let sc = app.runner.scenario();
    assert_eq!(
        sc.binary_files.keys().collect::<Vec<_>>(),
        ["package://meshed/meshes/arm.stl"]
    );
    assert!(app
        .runner
        .session
        .robot_mesh("package://meshed/meshes/arm.stl")
        .is_some());
    // The URDF alone, then its mesh: the mesh joins it.
    drop_file(&mut h, "meshed.urdf", MESHED);
    assert!(h.state().runner.scenario().binary_files.is_empty());
    drop_files(&mut h, &[("ARM.STL", &stl)]);
    let app = h.state();
    assert_eq!(
        app.runner.scenario().binary_files.len(),
        1,
        "{:?}",
        app.share.message
    );
    assert_eq!(app.runner.scenario().dof(), 1);
    // A mesh the arm does not name.
    drop_files(&mut h, &[("other.stl", &stl)]);
    let (message, is_error) = h.state().share.message.clone().expect("a message");
    assert!(is_error && message.contains("other.stl"), "{message}");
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
