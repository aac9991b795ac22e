//! The URDF reader: the bundled arms against Pinocchio's URDF parser (`M`, bias, `g`, ABA to
//! 1e-10 relative; `tests/pinocchio/reference.py` wrote the values), fixed joints and locked
//! joints folded as a rigid body, and every refusal with its line and the link or joint.

use brazo_rbd::{read_urdf, read_urdf_bytes, Urdf, UrdfError, UrdfOptions};
use serde_json::Value;

mod reference;

use reference::{floats, matrix};

const REFERENCE: &str = include_str!("pinocchio/urdf_reference.json");

fn robot_file(name: &str) -> String {
    let path = format!("{}/../../assets/robots/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// [`reference::check`] to 1e-10.
fn check(what: &str, ours: &[f64], theirs: &[f64]) -> f64 {
    reference::check(what, ours, theirs, 1e-10)
}

fn read(file: &str, lock: Vec<(String, f64)>) -> Urdf {
    let options = UrdfOptions {
        lock,
        ..UrdfOptions::default()
    };
    read_urdf(&robot_file(file), &options).unwrap_or_else(|e| panic!("{file}: {e}"))
}

#[test]
fn the_bundled_arms_equal_pinocchios_urdf_models() {
    let doc: Value = serde_json::from_str(REFERENCE).expect("urdf_reference.json parses");
    let mut worst = 0.0f64;
    for r in doc["robots"].as_array().expect("robots") {
        let file = r["file"].as_str().expect("a file");
        let lock: Vec<(String, f64)> = r["lock"]
            .as_array()
            .expect("lock")
            .iter()
            .map(|l| {
                (
                    l[0].as_str().expect("a joint").to_string(),
                    l[1].as_f64().expect("a value"),
                )
            })
            .collect();
        let urdf = read(file, lock);
        let names: Vec<&str> = urdf
            .model
            .joints()
            .iter()
            .map(|j| j.name.as_str())
            .collect();
        let theirs: Vec<&str> = r["joints"]
            .as_array()
            .expect("joints")
            .iter()
            .map(|j| j.as_str().expect("a name"))
            .collect();
        assert_eq!(names, theirs, "{file}: joints in Pinocchio's order");
        assert_eq!(urdf.limits.len(), names.len());
        for (k, s) in r["states"].as_array().expect("states").iter().enumerate() {
            let (q, dq, tau) = (floats(&s["q"]), floats(&s["dq"]), floats(&s["tau"]));
            let m = &urdf.model;
            let at = |what: &str| format!("{file} state {k}: {what}");
            worst = worst.max(check(&at("M"), &m.mass_matrix(&q), &matrix(&s["m"])));
            worst = worst.max(check(&at("bias"), &m.bias(&q, &dq), &floats(&s["bias"])));
            worst = worst.max(check(&at("g"), &m.gravity_torques(&q), &floats(&s["g"])));
            worst = worst.max(check(&at("ABA"), &m.aba(&q, &dq, &tau), &floats(&s["ddq"])));
        }
    }
    println!("bundled arms: worst relative error against Pinocchio {worst:e}");
}

#[test]
fn limits_tip_and_root_are_read() {
    let ur5 = read("ur5.urdf", vec![]);
    assert_eq!(ur5.model.dof(), 6);
    assert_eq!(ur5.root, "world");
    assert_eq!(ur5.limits[0].effort, Some(150.0));
    assert!(ur5
        .limits
        .iter()
        .all(|l| l.lower.is_some() && l.upper.is_some()));
    // The tip is the end of the longest chain, on the last joint's body.
    assert_eq!(ur5.model.tip().joint, 5, "tip `{}`", ur5.tip);
    let so = read("so101.urdf", vec![]);
    assert_eq!(so.model.dof(), 6);
    assert_eq!(
        so.model.joints()[0].name,
        "shoulder_pan",
        "depth-first from the root, whatever the file's order"
    );
    let pendulum = read("double_pendulum.urdf", vec![]);
    assert_eq!(pendulum.model.dof(), 2);
    let chosen = read_urdf(
        &robot_file("ur5.urdf"),
        &UrdfOptions {
            tip: Some("forearm_link".into()),
            ..UrdfOptions::default()
        },
    )
    .unwrap();
    assert_eq!(
        (chosen.tip.as_str(), chosen.model.tip().joint),
        ("forearm_link", 2)
    );
}

#[test]
fn a_mimic_joint_must_be_locked() {
    let e = read_urdf(&robot_file("panda.urdf"), &UrdfOptions::default()).unwrap_err();
    assert!(
        e.message.contains("panda_finger_joint2") && e.message.contains("lock"),
        "{e}"
    );
    assert!(e.line.is_some(), "{e}");
    let panda = read(
        "panda.urdf",
        vec![
            ("panda_finger_joint1".into(), 0.01),
            ("panda_finger_joint2".into(), 0.01),
        ],
    );
    assert_eq!(panda.model.dof(), 7);
}

const FIXED_B: &str = r#"<joint name="f" type="fixed"><parent link="a"/><child link="b"/></joint>"#;

const LINK: &str = r#"<inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01"/></inertial>"#;

fn two_links(joint: &str) -> String {
    format!(
        r#"<robot name="t"><link name="base"/><link name="a">{LINK}</link><link name="b">{LINK}</link>
<joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>
{joint}
</robot>"#
    )
}

#[test]
fn a_fixed_joint_folds_its_child_into_the_parents_body() {
    let fixed = two_links(
        r#"<joint name="f" type="fixed"><parent link="a"/><child link="b"/><origin xyz="0.3 0 0" rpy="0 0 0.5"/></joint>"#,
    );
    let locked = two_links(
        r#"<joint name="f" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0.3 0 0"/><axis xyz="0 0 1"/></joint>"#,
    );
    let a = read_urdf(&fixed, &UrdfOptions::default()).unwrap();
    let b = read_urdf(
        &locked,
        &UrdfOptions {
            lock: vec![("f".into(), 0.5)],
            ..UrdfOptions::default()
        },
    )
    .unwrap();
    assert_eq!((a.model.dof(), b.model.dof()), (1, 1));
    // One body of 2 kg: the first at 0.1 m, the second at 0.3 + 0.1 (turned by 0.5 rad).
    let body = a.model.joints()[0].body;
    assert!((body.mass_kg - 2.0).abs() < 1e-15);
    for q in [0.0, 0.7, -2.0] {
        let (ma, mb) = (a.model.mass_matrix(&[q]), b.model.mass_matrix(&[q]));
        assert!((ma[0] - mb[0]).abs() < 1e-14, "{ma:?} {mb:?}");
    }
    // About the axis: 2 × 0.01 + 1 · 0.1² + 1 · |(0.3, 0) + 0.1 (cos 0.5, sin 0.5)|².
    let far = [0.3 + 0.1 * libm_cos(0.5), 0.1 * libm_sin(0.5)];
    let expect = 0.02 + 0.01 + far[0] * far[0] + far[1] * far[1];
    assert!((a.model.mass_matrix(&[0.0])[0] - expect).abs() < 1e-14);
}

fn libm_cos(x: f64) -> f64 {
    brazo_rbd::Real::sin_cos(x).1
}

fn libm_sin(x: f64) -> f64 {
    brazo_rbd::Real::sin_cos(x).0
}

fn refused(text: &str) -> UrdfError {
    read_urdf(text, &UrdfOptions::default()).expect_err("refused")
}

#[test]
fn broken_files_are_refused_with_the_line_and_the_name() {
    let cases: Vec<(String, &str, Option<u32>)> = vec![
        ("<robot><link name=\"a\"></robot>".into(), "not XML", Some(1)),
        // Cut short: the error is on the last line, where the text ends.
        ("<robot name=\"x\">\n  <link name=\"a\"/>\n  <link name=\"b\"".into(), "ends inside an element", Some(3)),
        ("<model name=\"x\"/>".into(), "not a URDF robot", Some(1)),
        (two_links(r#"<joint name="f" type="fixed"><parent link="a"/><child link="ghost"/></joint>"#), "missing link `ghost`", Some(3)),
        (two_links(r#"<joint name="f" type="fixed"><parent link="base"/><child link="a"/></joint>"#), "link `a` has two parents", Some(3)),
        (two_links(r#"<joint name="f" type="floating"><parent link="a"/><child link="b"/></joint>"#), "joint `f` is floating", Some(3)),
        (two_links(r#"<joint name="f" type="planar"><parent link="a"/><child link="b"/></joint>"#), "joint `f` is planar", Some(3)),
        (two_links(r#"<joint name="f" type="screw"><parent link="a"/><child link="b"/></joint>"#), "unknown type `screw`", Some(3)),
        (two_links(r#"<joint name="f" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/></joint>"#), "joint `f`: the axis", Some(3)),
        (two_links(r#"<joint name="f" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 nan 0"/></joint>"#), "not 3 finite numbers", Some(3)),
        (two_links(r#"<joint name="f" type="revolute"><parent link="a"/><child link="b"/><mimic joint="j1"/></joint>"#), "mimics `j1`", Some(3)),
        (two_links(r#"<joint name="f" type="revolute"><parent link="a"/><child link="b"/><dynamics damping="-0.5"/></joint>"#), "damping=\"-0.5\" is negative", Some(3)),
        (two_links(r#"<joint name="f" type="revolute"><parent link="a"/><child link="b"/><dynamics damping="inf"/></joint>"#), "not a finite number", Some(3)),
        (two_links(r#"<joint name="f" type="fixed"><parent link="a"/><child link="base"/></joint>"#), "cycle", Some(1)),
        (r#"<robot name="t"><link name="base"/><link name="a"><inertial><mass value="-1"/><inertia ixx="1" iyy="1" izz="1"/></inertial></link>
<joint name="j" type="revolute"><parent link="base"/><child link="a"/></joint></robot>"#.into(), "link `a`: the mass -1 kg is negative", Some(1)),
        (r#"<robot name="t"><link name="base"/><link name="a"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.05"/></inertial></link>
<joint name="j" type="revolute"><parent link="base"/><child link="a"/></joint></robot>"#.into(), "triangle inequality", Some(1)),
        (r#"<robot name="t"><link name="base"/><link name="a">
<inertial><mass value="1"/><inertia ixx="1" ixy="2" iyy="1" izz="1"/></inertial></link>
<joint name="j" type="revolute"><parent link="base"/><child link="a"/></joint></robot>"#.into(), "positive semi-definite", Some(2)),
        (r#"<robot name="t"><link name="base"/><link name="a">{LINK}</link>
<joint name="j" type="fixed"><parent link="base"/><child link="a"/></joint></robot>"#.replace("{LINK}", LINK), "no movable joint", Some(1)),
        (r#"<robot name="t"><link name="base"/><link name="a"/><link name="b"/>
<joint name="j" type="revolute"><parent link="base"/><child link="a"/></joint></robot>"#.into(), "separate trees", Some(1)),
        (r#"<robot name="t"><link name="base"/><link name="a"/>
<joint name="j" type="revolute"><parent link="base"/><child link="a"/></joint></robot>"#.into(), "singular", Some(2)),
    ];
    for (text, expect, line) in cases {
        let e = refused(&text);
        assert!(
            e.message.contains(expect),
            "expected `{expect}`, got `{e}`\n{text}"
        );
        assert_eq!(e.line, line, "`{e}`");
    }
    let many: String = (0..13)
        .map(|k| format!(r#"<link name="l{}">{LINK}</link><joint name="j{k}" type="revolute"><parent link="l{k}"/><child link="l{}"/><axis xyz="0 0 1"/></joint>"#, k + 1, k + 1))
        .collect();
    let e = refused(&format!(
        "<robot name=\"t\"><link name=\"l0\"/>{many}</robot>"
    ));
    assert!(e.message.contains("13 movable joints"), "{e}");
    let e = read_urdf_bytes(b"\x7fELF\x02\x01\x01\0\0\0", &UrdfOptions::default()).unwrap_err();
    assert!(e.message.contains("binary"), "{e}");
    let e = read_urdf(
        &two_links(FIXED_B),
        &UrdfOptions {
            lock: vec![("nope".into(), 0.0)],
            ..UrdfOptions::default()
        },
    )
    .unwrap_err();
    assert!(e.message.contains("`nope`"), "{e}");
    let e = read_urdf(
        &two_links(FIXED_B),
        &UrdfOptions {
            tip: Some("nowhere".into()),
            ..UrdfOptions::default()
        },
    )
    .unwrap_err();
    assert!(e.message.contains("`nowhere`"), "{e}");
}

#[test]
fn a_deep_chain_of_fixed_links_neither_overflows_nor_hangs() {
    let links: String = (0..20_000)
        .map(|k| format!(r#"<link name="f{}"/><joint name="x{k}" type="fixed"><parent link="f{k}"/><child link="f{}"/></joint>"#, k + 1, k + 1))
        .collect();
    let text = format!(
        r#"<robot name="t"><link name="base"/><link name="f0">{LINK}</link><joint name="j" type="revolute"><parent link="base"/><child link="f0"/><axis xyz="0 0 1"/></joint>{links}</robot>"#
    );
    let urdf = read_urdf(&text, &UrdfOptions::default()).unwrap();
    assert_eq!(urdf.model.dof(), 1);
    assert_eq!(urdf.tip, "f20000");
}

/// Each link's visuals are read with their geometry, colour and the body they move with: a
/// fixed child's visual lands on its parent's body, placed through the fixed joint; a named
/// material's colour is found; the base's visuals stay on the root.
#[test]
fn visuals_are_read_onto_the_bodies_they_move_with() {
    let text = r#"<robot name="t">
<material name="blue"><color rgba="0 0 1 1"/></material>
<link name="base"><visual><geometry><box size="0.2 0.2 0.1"/></geometry></visual></link>
<link name="a"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01"/></inertial>
  <visual><origin xyz="0 0 0.25"/><geometry><cylinder radius="0.03" length="0.5"/></geometry>
  <material name="blue"/></visual></link>
<link name="tool"><visual><geometry><sphere radius="0.04"/></geometry>
  <material name="red"><color rgba="1 0 0 0.5"/></material></visual>
  <visual><geometry><mesh filename="package://x/tool.stl" scale="0.001 0.001 0.001"/></geometry></visual></link>
<joint name="j" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>
<joint name="f" type="fixed"><parent link="a"/><child link="tool"/><origin xyz="0 0 0.5"/></joint>
</robot>"#;
    let u = read_urdf(text, &UrdfOptions::default()).unwrap();
    let v = &u.visuals;
    assert_eq!(v.len(), 4);
    assert_eq!((v[0].link.as_str(), v[0].body), ("base", None));
    assert_eq!(
        v[0].shape,
        brazo_rbd::VisualShape::Box {
            size_m: [0.2, 0.2, 0.1]
        }
    );
    assert_eq!(
        (v[1].body, v[1].placement.translation),
        (Some(0), [0.0, 0.0, 0.25])
    );
    assert_eq!(v[1].rgba, Some([0.0, 0.0, 1.0, 1.0]));
    assert_eq!(
        v[1].shape,
        brazo_rbd::VisualShape::Cylinder {
            radius_m: 0.03,
            length_m: 0.5
        }
    );
    // The tool is fixed to `a`: its visuals ride on joint 0's body, 0.5 m along z.
    assert_eq!(
        (v[2].body, v[2].placement.translation),
        (Some(0), [0.0, 0.0, 0.5])
    );
    assert_eq!(v[2].rgba, Some([1.0, 0.0, 0.0, 0.5]));
    assert_eq!(
        v[3].shape,
        brazo_rbd::VisualShape::Mesh {
            filename: "package://x/tool.stl".into(),
            scale: [0.001; 3]
        }
    );
    // The seed arms' files draw their links as cylinders.
    let cicese = read_urdf(
        brazo_rbd::bundled("cicese2").unwrap(),
        &UrdfOptions::default(),
    )
    .unwrap();
    let bodies: Vec<Option<usize>> = cicese.visuals.iter().map(|v| v.body).collect();
    assert_eq!(bodies, vec![Some(0), Some(1)]);
    // Broken visuals are refused with their line.
    for (visual, expect) in [
        (
            r#"<visual><geometry><sphere radius="-1"/></geometry></visual>"#,
            "radius -1 is not positive",
        ),
        (
            r#"<visual><geometry></geometry></visual>"#,
            "<geometry> is empty",
        ),
        (
            r#"<visual><geometry><cone radius="1"/></geometry></visual>"#,
            "unknown geometry <cone>",
        ),
        (
            r#"<visual><origin xyz="0 0"/><geometry><sphere radius="1"/></geometry></visual>"#,
            "not 3 finite numbers",
        ),
    ] {
        let text = format!(
            "<robot name=\"t\"><link name=\"base\"/>\n<link name=\"a\">{LINK}{visual}</link>\n\
             <joint name=\"j\" type=\"revolute\"><parent link=\"base\"/><child link=\"a\"/></joint></robot>"
        );
        let e = refused(&text);
        assert!(e.message.contains(expect), "expected `{expect}`, got `{e}`");
        assert_eq!(e.line, Some(2), "`{e}`");
    }
}
