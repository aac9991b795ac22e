//! brazo-rbd against Pinocchio 4.1 (`tests/pinocchio/reference.py` wrote the values with
//! Pinocchio's own model-building API): 25 trees — a double pendulum, serial and branched
//! random trees of 1 to 12 revolute and prismatic joints about any axis — at 4 states each:
//! `M`, the bias, `g`, ABA's `q̈`, the Coriolis matrix (both the Christoffel one) and the
//! potential energy to 1e-10 relative (seen: 8e-14, 2026-12-21). The trees are in depth-first
//! order, which Pinocchio's algorithms assume (a URDF's order).

use brazo_rbd::{Body, Joint, JointKind, Model, Placement, Tip};
use serde_json::Value;

mod reference;

use reference::{check, floats, mat3, matrix, vec3};

const REFERENCE: &str = include_str!("pinocchio/reference.json");

fn model(m: &Value) -> Model {
    let joints: Vec<Joint> = m["joints"]
        .as_array()
        .expect("joints")
        .iter()
        .map(|j| Joint {
            name: j["name"].as_str().expect("a name").into(),
            parent: usize::try_from(j["parent"].as_i64().expect("a parent")).ok(),
            kind: match j["kind"].as_str() {
                Some("prismatic") => JointKind::Prismatic,
                _ => JointKind::Revolute,
            },
            origin: Placement {
                rotation: mat3(&j["rotation"]),
                translation: vec3(&j["translation"]),
            },
            axis: vec3(&j["axis"]),
            body: Body {
                mass_kg: j["mass"].as_f64().expect("a mass"),
                com_m: vec3(&j["com"]),
                inertia_kg_m2: mat3(&j["inertia"]),
            },
        })
        .collect();
    let n = joints.len();
    Model::new(
        joints,
        vec3(&m["gravity"]),
        Tip {
            joint: n - 1,
            point_m: [0.0; 3],
        },
    )
    .expect("a valid tree")
}

#[test]
fn dynamics_equal_pinocchios() {
    let doc: Value = serde_json::from_str(REFERENCE).expect("reference.json parses");
    let models = doc["models"].as_array().expect("models");
    assert_eq!(models.len(), 25);
    let mut worst = 0.0f64;
    for m in models {
        let name = m["name"].as_str().expect("a name");
        let model = model(m);
        for (k, s) in m["states"].as_array().expect("states").iter().enumerate() {
            let (q, dq, tau) = (floats(&s["q"]), floats(&s["dq"]), floats(&s["tau"]));
            let at = |what: &str| format!("{name} state {k}: {what}");
            worst = worst.max(check(
                &at("M"),
                &model.mass_matrix(&q),
                &matrix(&s["m"]),
                1e-10,
            ));
            worst = worst.max(check(
                &at("bias"),
                &model.bias(&q, &dq),
                &floats(&s["bias"]),
                1e-10,
            ));
            worst = worst.max(check(
                &at("g"),
                &model.gravity_torques(&q),
                &floats(&s["g"]),
                1e-10,
            ));
            worst = worst.max(check(
                &at("ABA"),
                &model.aba(&q, &dq, &tau),
                &floats(&s["ddq"]),
                1e-10,
            ));
            let u = model.potential_energy(&q);
            worst = worst.max(check(
                &at("U"),
                &[u],
                &[s["potential"].as_f64().expect("U")],
                1e-10,
            ));
            // Both are the Christoffel matrix (Pinocchio's `computeCoriolisMatrix`).
            let c = model.coriolis_matrix(&q, &dq);
            worst = worst.max(check(&at("C"), &c, &matrix(&s["c"]), 1e-10));
        }
    }
    println!(
        "worst relative error against Pinocchio: {worst:e} (M, bias, g, ABA, C, U; 100 states)"
    );
}
