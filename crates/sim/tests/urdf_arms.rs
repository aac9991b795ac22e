//! `[robot] model = "urdf"`: the bundled arms and a file beside the scenario run as trees of
//! their own joint count through the one simulation compiled for every count; every broken
//! `[robot]` gets its error, naming the key and what to write.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] fns unwrap too

use brazo_sim::{csv_header, load, load_in, Session};

/// A set point run of `arm` under PD + gravity, `n` joints, from 0 to `target` each.
fn pd_scenario(arm: &str, n: usize, kp: f64, kv: f64, target: f64) -> String {
    let list = |v: f64| vec![v.to_string(); n].join(", ");
    format!(
        "name = \"{arm} PD + gravity\"\nduration_s = 1.5\n[robot]\nmodel = \"urdf\"\nurdf = \"{arm}\"\n\
         [reference]\nkind = \"setpoint\"\nq0_rad = [{}]\n[controller]\nkind = \"pd_gravity\"\n\
         kp = {kp}\nkv = {kv}\n[integrator]\nkind = \"rk4\"\nstep_s = 2e-4\n",
        list(target)
    )
}

/// `V` of the session's law now.
fn v_now(s: &Session) -> f64 {
    s.sample().unwrap().v.unwrap()
}

/// Every bundled arm, its joints counted from the file (Panda's fingers locked by default):
/// PD + gravity's energy function never rises along the run and falls to under half (its
/// `V̇ = −K_v |q̇|² ≤ 0`), the rows and metrics have one entry a joint, and the CSV header
/// names them.
#[test]
fn every_bundled_arm_runs_under_pd_gravity() {
    for (arm, n, kp, kv) in [
        ("ur5", 6, 200.0, 20.0),
        ("panda", 7, 100.0, 10.0),
        ("so101", 6, 2.0, 0.05),
        ("double_pendulum", 2, 5.0, 0.5),
    ] {
        let text = pd_scenario(arm, n, kp, kv, 0.2);
        let mut s = load(&text).unwrap_or_else(|e| panic!("{arm}: {e}")).session;
        assert_eq!(s.dof(), n, "{arm}");
        let v0 = v_now(&s);
        let mut last = v0;
        for _ in 0..15 {
            s.step_many(500).unwrap_or_else(|e| panic!("{arm}: {e}"));
            let v = v_now(&s);
            assert!(v <= last * (1.0 + 1e-9), "{arm}: V rose from {last} to {v}");
            last = v;
        }
        assert!(last < 0.5 * v0, "{arm}: V from {v0} to {last}");
        let row = s.sample().unwrap();
        assert_eq!((row.q.len(), row.tau.len()), (n, n), "{arm}");
        assert_eq!(s.metrics().joints.len(), n, "{arm}");
        assert_eq!(s.robot_torque_limits().len(), n, "{arm}");
        assert_eq!(csv_header(s.dof()).len(), 1 + 5 * n + 2, "{arm}");
        assert_eq!(s.forward_kinematics(&row.q).len(), n + 1, "{arm}");
    }
}

/// The motor limits are the file's efforts (UR5: 150, 150, 150, 28, 28, 28 N m) unless
/// written; rule (30) reads them.
#[test]
fn the_motor_limits_are_the_files_efforts() {
    let s = load(&pd_scenario("ur5", 6, 10.0, 1.0, 0.0))
        .unwrap()
        .session;
    assert_eq!(
        s.robot_torque_limits(),
        vec![150.0, 150.0, 150.0, 28.0, 28.0, 28.0]
    );
    let text = pd_scenario("ur5", 6, 10.0, 1.0, 0.0)
        .replace("urdf = \"ur5\"", "urdf = \"ur5\"\ntorque_limit_nm = 40.0");
    assert_eq!(
        load(&text).unwrap().session.robot_torque_limits(),
        vec![40.0; 6]
    );
}

/// The position limits are the file's `<limit lower upper>`, one entry a joint; a joint whose
/// limits are equal (the double pendulum's `0 0`) has none; the seed arms' closed forms none.
#[test]
fn the_position_limits_are_the_files() {
    let limits = |arm: &str, n: usize| {
        load(&pd_scenario(arm, n, 10.0, 1.0, 0.0))
            .unwrap()
            .session
            .robot_position_limits()
    };
    let panda = limits("panda", 7);
    assert_eq!(panda.len(), 7);
    assert_eq!(panda[3], Some([-3.0718, -0.0698]));
    assert_eq!(panda[5], Some([-0.0175, 3.7525]));
    assert_eq!(limits("double_pendulum", 2), vec![None, None]);
    let seed = brazo_sim::presets::preset("seed003_pd").unwrap();
    assert!(load(seed)
        .unwrap()
        .session
        .robot_position_limits()
        .is_empty());
}

/// The viscous friction `B` is the file's `<dynamics damping>` (the seed arms' URDF carry
/// their friction so), unless the scenario writes `friction_nm_s_rad`.
#[test]
fn the_friction_is_the_files_damping_unless_written() {
    let arm = |text: &str| load(text).unwrap().session.robot_friction();
    let cicese = pd_scenario("cicese2", 2, 10.0, 1.0, 0.0);
    assert_eq!(arm(&cicese), vec![2.288, 0.175]);
    assert_eq!(arm(&pd_scenario("ur5", 6, 10.0, 1.0, 0.0)), vec![0.0; 6]);
    let written = cicese.replace(
        "urdf = \"cicese2\"",
        "urdf = \"cicese2\"\nfriction_nm_s_rad = [0.5, 0.0]",
    );
    assert_eq!(arm(&written), vec![0.5, 0.0]);
}

/// A file is read relative to the scenario's directory; the same arm as the bundled one runs
/// the same, bit for bit.
#[test]
fn a_file_beside_the_scenario_is_read_from_its_directory() {
    let dir = std::env::temp_dir().join(format!("brazo-urdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("my_arm.urdf"), brazo_rbd::bundled("ur5").unwrap()).unwrap();
    let text = pd_scenario("ur5", 6, 200.0, 20.0, 0.2);
    let from_file = text.replace("urdf = \"ur5\"", "urdf = \"my_arm.urdf\"");
    let mut a = load_in(&from_file, Some(&dir)).unwrap().session;
    let mut b = load(&text).unwrap().session;
    a.run_to_end().unwrap();
    b.run_to_end().unwrap();
    assert_eq!(a.sample().unwrap(), b.sample().unwrap());
    // Not found where the scenario is: the error says where it looked and what else works.
    let e = load(&from_file).err().unwrap().to_string();
    assert!(
        e.contains("robot.urdf") && e.contains("my_arm.urdf") && e.contains("ur5 | panda"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A comparison's runs read the URDF files they name from where they are written: a run's
/// scenario file from its own folder, the comparison's inline runs from the comparison's,
/// and a scenario named on the command line from its folder — not the working directory.
#[test]
fn a_comparisons_runs_read_their_urdf_beside_their_files() {
    let dir = std::env::temp_dir().join(format!("brazo-urdf-cmp-{}", std::process::id()));
    let sub = dir.join("arms");
    std::fs::create_dir_all(&sub).unwrap();
    std::fs::write(sub.join("my_arm.urdf"), brazo_rbd::bundled("ur5").unwrap()).unwrap();
    std::fs::write(dir.join("near.urdf"), brazo_rbd::bundled("ur5").unwrap()).unwrap();
    let text = pd_scenario("ur5", 6, 200.0, 20.0, 0.2);
    std::fs::write(
        sub.join("arm.toml"),
        text.replace("urdf = \"ur5\"", "urdf = \"my_arm.urdf\""),
    )
    .unwrap();
    // The same scenario as an inline run: its sections under [compare.run.scenario].
    let inline: String = text
        .lines()
        .filter(|l| !l.starts_with("name ="))
        .map(|l| match l.strip_prefix('[') {
            Some(section) if l.ends_with(']') => format!("[compare.run.scenario.{section}\n"),
            _ => format!("{}\n", l.replace("urdf = \"ur5\"", "urdf = \"near.urdf\"")),
        })
        .collect();
    let inline = inline.replacen("duration_s", "[compare.run.scenario]\nduration_s", 1);
    let cmp = format!(
        "[compare]\ntitle = \"files\"\n[[compare.run]]\nscenario = \"arms/arm.toml\"\n\
         label = \"from a file\"\n[[compare.run]]\nscenario = \"arms/arm.toml\"\nlabel = \"set\"\n\
         set = {{ \"controller.kv\" = 20.0 }}\n[[compare.run]]\nlabel = \"inline\"\n{inline}"
    );
    std::fs::write(dir.join("cmp.toml"), cmp).unwrap();
    let c =
        brazo_sim::compare::comparison_from_files(&[dir.join("cmp.toml"), sub.join("arm.toml")])
            .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(c.runs.len(), 4);
    let mut reference = load(&text).unwrap().session;
    reference.run_to_end().unwrap();
    // Every run carries its arm, a run with `set` too: the files are gone before they build.
    std::fs::remove_dir_all(&dir).unwrap();
    for run in &c.runs {
        let mut s = Session::new(&run.scenario).unwrap_or_else(|e| panic!("{}: {e}", run.label));
        s.run_to_end().unwrap();
        assert_eq!(
            s.sample().unwrap(),
            reference.sample().unwrap(),
            "{}",
            run.label
        );
    }
}

/// A link of a scenario whose arm is a URDF file carries the file (`[files]`): decoded where
/// the file is not (here: after it is deleted), it builds the same arm and runs the same, bit
/// for bit; a bundled arm's link carries no file; a link of the decoded scenario is the same.
#[test]
fn a_link_carries_the_urdf_file_its_scenario_names() {
    let dir = std::env::temp_dir().join(format!("brazo-urdf-link-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // The UR5 with a heavier forearm: not a bundled arm.
    let ur5 = brazo_rbd::bundled("ur5").unwrap();
    let text = ur5.replacen("<mass value=\"2.275\"/>", "<mass value=\"3.5\"/>", 1);
    assert_ne!(text, ur5, "the forearm's mass was edited");
    std::fs::write(dir.join("heavy_ur5.urdf"), &text).unwrap();
    let bundled = pd_scenario("ur5", 6, 200.0, 20.0, 0.2);
    let scenario = bundled.replace("urdf = \"ur5\"", "urdf = \"heavy_ur5.urdf\"");
    let loaded = load_in(&scenario, Some(&dir)).unwrap();
    let link = brazo_sim::link::encode_link("http://x/", &loaded.scenario).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    let decoded = brazo_sim::link::decode(&link).unwrap();
    assert_eq!(
        decoded.files.get("heavy_ur5.urdf").map(String::as_str),
        Some(text.as_str())
    );
    let mut a = loaded.session;
    let mut b = Session::new(&decoded).unwrap();
    let mut c = load(&bundled).unwrap().session;
    a.run_to_end().unwrap();
    b.run_to_end().unwrap();
    c.run_to_end().unwrap();
    assert_eq!(
        a.sample().unwrap(),
        b.sample().unwrap(),
        "the link's run is the file's"
    );
    assert_ne!(
        a.sample().unwrap().q,
        c.sample().unwrap().q,
        "and not the bundled UR5's"
    );
    assert_eq!(
        brazo_sim::link::encode_link("http://x/", &decoded).unwrap(),
        link
    );
    let plain = brazo_sim::link::decode(
        &brazo_sim::link::encode_link("http://x/", &load(&bundled).unwrap().scenario).unwrap(),
    )
    .unwrap();
    assert!(
        plain.files.is_empty(),
        "a bundled arm's link carries no file"
    );
}

/// Every broken `[robot]` of an arm read from a file is refused, naming the key and the fix.
#[test]
fn a_broken_urdf_section_gets_its_error() {
    let base = pd_scenario("panda", 7, 10.0, 1.0, 0.0);
    let dir = std::env::temp_dir().join(format!("brazo-urdf-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("broken.urdf"),
        "<robot name=\"x\">\n  <link name=\"a\"\n",
    )
    .unwrap();
    let cases: &[(&str, &str, &[&str])] = &[
        ("urdf = \"panda\"", "", &["robot.urdf", "needs urdf ="]),
        (
            "urdf = \"panda\"",
            "urdf = \"broken.urdf\"",
            &["robot.urdf", "broken.urdf", "line 2", "not XML"],
        ),
        (
            "urdf = \"panda\"",
            "urdf = \"panda\"\nlock = []",
            &["panda_finger_joint2", "lock it"],
        ),
        (
            "urdf = \"panda\"",
            "urdf = \"panda\"\ngravity_m_s2 = [0.0, -9.81]",
            &["robot.gravity_m_s2", "3 numbers"],
        ),
        (
            "urdf = \"panda\"",
            "urdf = \"panda\"\ntip = \"no_such_link\"",
            &["no_such_link"],
        ),
        (
            "urdf = \"panda\"",
            "urdf = \"panda\"\nl1_m = 0.5",
            &["l1_m"],
        ),
        (
            "kp = 10",
            "kp = [1.0, 2.0, 3.0]",
            &["controller.kp", "7 joints"],
        ),
        ("urdf = \"panda\"", "urdf = 3.0", &["robot.urdf", "text"]),
    ];
    for (from, to, needles) in cases {
        let text = base.replacen(from, to, 1);
        assert_ne!(text, base, "{from} is in the scenario");
        let e = match load_in(&text, Some(&dir)) {
            Ok(_) => panic!("{to}: accepted"),
            Err(e) => e.to_string(),
        };
        for n in *needles {
            assert!(e.contains(n), "{to}: {e}");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A URDF file opened as it is (the app's Open… and drag and drop) gets a first scenario that
/// carries it: every bundled arm, under its file name, builds with its joints (Panda's mimic
/// finger locked, the finger it mimics a prismatic joint of its own: 7 + 1), runs 2 s under PD + gravity with its energy function falling, and saves
/// and reads back to the same run; a file that is not an arm gets the reader's message.
#[test]
fn an_opened_urdf_file_gets_a_first_scenario_that_carries_it() {
    for (arm, n) in [
        ("ur5", 6),
        ("panda", 8),
        ("so101", 6),
        ("double_pendulum", 2),
        ("buap3", 3),
    ] {
        let file = format!("my_{arm}.urdf");
        let text = brazo_rbd::bundled(arm).unwrap();
        let sc = brazo_sim::Scenario::starter_for_urdf(&file, text)
            .unwrap_or_else(|e| panic!("{arm}: {e}"));
        assert_eq!(sc.dof(), n, "{arm}");
        assert_eq!(sc.files.get(&file).map(String::as_str), Some(text), "{arm}");
        let again = brazo_sim::Scenario::from_toml_str(&sc.to_toml_string().unwrap()).unwrap();
        let mut a = Session::new(&sc).unwrap();
        let mut b = Session::new(&again).unwrap();
        let v0 = v_now(&a);
        a.step_many(4000).unwrap_or_else(|e| panic!("{arm}: {e}"));
        b.step_many(4000).unwrap();
        assert_eq!(
            a.sample().unwrap(),
            b.sample().unwrap(),
            "{arm}: saved and read back"
        );
        let v = v_now(&a);
        assert!(v < 0.5 * v0, "{arm}: V from {v0} to {v}");
    }
    let e =
        brazo_sim::Scenario::starter_for_urdf("x.urdf", "<robot name=\"x\">\n<link name=\"a\"\n")
            .unwrap_err()
            .to_string();
    assert!(e.contains("x.urdf") && e.contains("line"), "{e}");
}

/// A URDF's visuals move with their bodies: the CICESE arm's two link cylinders stay centred
/// between the joints they join, along the link, at any pose; the seed arms' closed forms
/// have none.
#[test]
fn the_visuals_ride_on_their_links() {
    let s = load(&pd_scenario("cicese2", 2, 10.0, 1.0, 0.0))
        .unwrap()
        .session;
    for q in [[0.0, 0.0], [0.7, -1.2], [-2.5, 3.0]] {
        let points = s.forward_kinematics(&q);
        let visuals = s.robot_visuals(&q);
        assert_eq!(visuals.len(), 2);
        for (k, v) in visuals.iter().enumerate() {
            let (a, b) = (points[k], points[k + 1]);
            let mid: Vec<f64> = (0..3).map(|i| 0.5 * (a[i] + b[i])).collect();
            for i in 0..3 {
                assert!(
                    (v.origin_m[i] - mid[i]).abs() < 1e-12,
                    "{q:?} link {k}: {v:?}"
                );
            }
            // The cylinder's axis (its frame's z) along the link.
            let len = ((0..3).map(|i| (b[i] - a[i]) * (b[i] - a[i])).sum::<f64>()).sqrt();
            let along: f64 = (0..3).map(|i| v.rotation[i][2] * (b[i] - a[i]) / len).sum();
            assert!((along.abs() - 1.0).abs() < 1e-12, "{q:?} link {k}: {along}");
        }
    }
    let seed = brazo_sim::presets::preset("seed003_pd").unwrap();
    assert!(load(seed)
        .unwrap()
        .session
        .robot_visuals(&[0.0; 3])
        .is_empty());
}

/// A one-joint arm whose link is drawn by two meshes: an STL and a COLLADA file.
const MESHED_ARM: &str = r#"<robot name="meshed">
  <link name="base"/>
  <link name="arm">
    <inertial><origin xyz="0.2 0 0"/><mass value="1.0"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><mesh filename="package://toy/meshes/Arm.STL" scale="0.001 0.001 0.001"/></geometry></visual>
    <visual><geometry><mesh filename="package://toy/meshes/cover.dae"/></geometry></visual>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
</robot>
"#;

/// A binary STL of `n` triangles (a fan about the origin).
fn binary_stl(n: u32) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend_from_slice(&n.to_le_bytes());
    for k in 0..n {
        let a = k as f32;
        for v in [
            [0.0, 0.0, 0.0],
            [0.0; 3],
            [1.0, a, 0.0],
            [1.0, a + 1.0, 0.0],
        ] {
            for x in v {
                b.extend_from_slice(&f32::to_le_bytes(x));
            }
        }
        b.extend_from_slice(&[0, 0]);
    }
    b
}

/// An arm's STL meshes travel with its scenario: a mesh dropped with the URDF (matched by its
/// file name, in any case) is carried in `[binary_files]` as base64, read back the same after a
/// save, drawn from there, and left out of a link (which still runs the same arm); the COLLADA
/// mesh, a broken STL and bad base64 each get a reason, and nothing panics.
#[test]
fn an_arms_meshes_travel_with_its_scenario_not_its_link() {
    use std::sync::Arc;
    let stl: Arc<[u8]> = binary_stl(3).into();
    let given = vec![("arm.stl".to_string(), stl.clone())];
    let mut sc = brazo_sim::Scenario::starter_for_urdf("meshed.urdf", MESHED_ARM).unwrap();
    sc.binary_files = brazo_sim::urdf_mesh::gather(MESHED_ARM, &given, None);
    let name = "package://toy/meshes/Arm.STL";
    assert_eq!(sc.binary_files.keys().collect::<Vec<_>>(), [name]);
    sc.read_files(None).unwrap();
    let s = Session::new(&sc).unwrap();
    assert_eq!(s.robot_mesh(name).unwrap().triangles.len(), 3);
    let report = s.robot_mesh_report();
    assert_eq!(report.len(), 2);
    let dae = &report.iter().find(|(n, _)| n.ends_with(".dae")).unwrap().1;
    assert!(dae.as_ref().unwrap_err().contains("STL only"), "{dae:?}");

    let toml = sc.to_toml_string().unwrap();
    assert!(toml.contains("[binary_files]"), "{toml}");
    let again = brazo_sim::Scenario::from_toml_str(&toml).unwrap();
    assert_eq!(again.binary_files, sc.binary_files);
    let again = Session::new(&again).unwrap();
    assert_eq!(again.robot_mesh(name).unwrap().triangles.len(), 3);

    // What a worker is sent: no meshes.
    let running =
        brazo_sim::Scenario::from_toml_str(&sc.to_toml_string_for_running().unwrap()).unwrap();
    assert!(running.binary_files.is_empty() && sc.binary_bytes() == stl.len());
    let link = brazo_sim::link::encode_fragment(&sc).unwrap();
    let opened = brazo_sim::link::decode(&link).unwrap();
    assert!(opened.binary_files.is_empty());
    let mut a = Session::new(&sc).unwrap();
    let mut b = Session::new(&opened).unwrap();
    assert!(b.robot_mesh(name).is_none());
    a.step_many(500).unwrap();
    b.step_many(500).unwrap();
    assert_eq!(a.sample().unwrap(), b.sample().unwrap());

    // A truncated STL: its reason, no mesh, the arm still runs.
    sc.binary_files
        .insert(name.to_string(), stl[..stl.len() - 7].to_vec().into());
    sc.read_files(None).unwrap();
    let mut s = Session::new(&sc).unwrap();
    assert!(s.robot_mesh(name).is_none());
    let why = s.robot_mesh_report();
    assert!(why.iter().all(|(_, r)| r.is_err()), "{why:?}");
    s.step_many(10).unwrap();

    let bad = toml.replace(
        "[binary_files]\n",
        "[binary_files]\n\"x.stl\" = \"not base64!\"\n",
    );
    let e = brazo_sim::Scenario::from_toml_str(&bad)
        .unwrap_err()
        .to_string();
    assert!(e.contains("base64") && e.contains("x.stl"), "{e}");
}

/// Natively, a URDF opened from disk finds its meshes where ROS packages keep them: a
/// `package://` name under the package's directory above the URDF.
#[test]
fn a_urdf_on_disk_finds_its_meshes_in_its_package() {
    let root = std::env::temp_dir().join(format!("brazo-meshes-{}", std::process::id()));
    let urdf_dir = root.join("toy/urdf");
    std::fs::create_dir_all(&urdf_dir).unwrap();
    std::fs::create_dir_all(root.join("toy/meshes")).unwrap();
    std::fs::write(urdf_dir.join("meshed.urdf"), MESHED_ARM).unwrap();
    std::fs::write(root.join("toy/meshes/Arm.STL"), binary_stl(5)).unwrap();
    let text = pd_scenario("toy/urdf/meshed.urdf", 1, 10.0, 1.0, 0.2);
    let s = load_in(&text, Some(&root)).unwrap().session;
    let mesh = s.robot_mesh("package://toy/meshes/Arm.STL").unwrap();
    assert_eq!(mesh.triangles.len(), 5);
    let gathered = brazo_sim::urdf_mesh::gather(MESHED_ARM, &[], Some(&urdf_dir));
    assert_eq!(gathered.len(), 1);
    std::fs::remove_dir_all(&root).ok();
}

/// Each joint's frame, for the 3-D view: its origin is the joint's position, its axes are
/// orthonormal, its axis unit length and fixed by its own joint's rotation (a revolute joint
/// turns about it); the seed arms' closed forms have none.
#[test]
fn joint_frames_sit_on_their_joints_and_turn_about_their_axes() {
    let s = load(&pd_scenario("ur5", 6, 10.0, 1.0, 0.0))
        .unwrap()
        .session;
    let q = [0.3, -1.1, 0.7, 0.2, -0.5, 1.3];
    let frames = s.joint_frames(&q);
    let points = s.forward_kinematics(&q);
    assert_eq!(frames.len(), 6);
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    for (i, f) in frames.iter().enumerate() {
        for k in 0..3 {
            assert!((f.origin_m[k] - points[i][k]).abs() < 1e-12, "joint {i}");
        }
        let col = |c: usize| [f.rotation[0][c], f.rotation[1][c], f.rotation[2][c]];
        for a in 0..3 {
            for b in 0..3 {
                let want = if a == b { 1.0 } else { 0.0 };
                assert!((dot(col(a), col(b)) - want).abs() < 1e-12, "joint {i}");
            }
        }
        assert!((dot(f.axis, f.axis) - 1.0).abs() < 1e-12 && !f.prismatic);
        // Turning joint i alone leaves its own axis where it was.
        let mut turned = q;
        turned[i] += 0.9;
        let g = &s.joint_frames(&turned)[i];
        for k in 0..3 {
            assert!((g.axis[k] - f.axis[k]).abs() < 1e-12, "joint {i}");
            assert!((g.origin_m[k] - f.origin_m[k]).abs() < 1e-12, "joint {i}");
        }
    }
    let seed = load(brazo_sim::presets::preset("seed003_pd").unwrap())
        .unwrap()
        .session;
    assert!(seed.joint_frames(&[0.0; 3]).is_empty());
    assert!(s.joint_frames(&[0.0; 2]).is_empty(), "a wrong length");
}

/// `compare_urdf_panda_payload` tells its runs truly: computed torque with its exact model
/// ends within 1e-8 rad; with 2 kg in the hand that the model does not know it keeps an error
/// (over 0.05 rad on the elbow, joint 4). PD + gravity ends within 0.025 rad without the
/// payload and 0.04 rad with it, and with the payload tracks closer than computed torque does
/// (a smaller L2 norm).
#[test]
fn the_panda_payload_comparison_tells_its_runs_truly() {
    let text = brazo_sim::presets::preset("compare_urdf_panda_payload").unwrap();
    let c = brazo_sim::compare::comparison_from_presets(text).unwrap();
    let reports: Vec<_> = c
        .runs
        .iter()
        .map(|r| {
            let mut s = Session::new(&r.scenario).unwrap();
            assert_eq!(s.dof(), 7, "{}", r.label);
            (r.label.as_str(), s.run_to_end().unwrap())
        })
        .collect();
    let final_error = |i: usize| -> Vec<f64> {
        reports[i]
            .1
            .joints
            .iter()
            .map(|j| j.final_error_rad)
            .collect()
    };
    let largest = |i: usize| final_error(i).into_iter().fold(0.0, f64::max);
    let labels: Vec<&str> = reports.iter().map(|(l, _)| *l).collect();
    assert_eq!(
        labels,
        [
            "computed torque",
            "computed torque, 2 kg payload",
            "PD + gravity",
            "PD + gravity, 2 kg payload"
        ]
    );
    assert!(
        largest(0) < 1e-8,
        "exact computed torque: {:?}",
        final_error(0)
    );
    assert!(
        final_error(1)[3] > 0.05,
        "computed torque, payload: {:?}",
        final_error(1)
    );
    assert!(largest(2) < 0.025, "PD + gravity: {:?}", final_error(2));
    assert!(
        largest(3) < 0.04,
        "PD + gravity, payload: {:?}",
        final_error(3)
    );
    assert!(
        reports[3].1.l2_rad < reports[1].1.l2_rad,
        "with the payload: PD + gravity's L2 {} against computed torque's {}",
        reports[3].1.l2_rad,
        reports[1].1.l2_rad
    );
}
