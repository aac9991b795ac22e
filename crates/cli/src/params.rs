//! `brazo params`: every scenario key from its one declaration — section, key (and its other
//! spelling), unit, physical range, default and the seed's reference.

use std::io::Write as _;

use brazo_sim::control::ControllerKind;
use brazo_sim::params::{DefaultRule, ParamSpec, Shape};
use brazo_sim::scenario::{ReferenceKind, RobotModel, INITIAL_PARAMS, RUN_PARAMS};

fn default_text(spec: &ParamSpec) -> String {
    match spec.default {
        DefaultRule::Value(v) => brazo_sim::error::show_number(v),
        DefaultRule::Word(w) => format!("\"{w}\""),
        DefaultRule::Rule30Delta => "0.85·√τmax/2 (rule 30)".into(),
        DefaultRule::TipCentre => "(0, 0.6·reach)".into(),
        DefaultRule::TipRadius => "0.2·reach".into(),
        DefaultRule::Model => "the model's".into(),
        DefaultRule::Unset => "unset".into(),
    }
}

fn shape_text(spec: &ParamSpec) -> String {
    match spec.shape {
        Shape::Scalar => "number".into(),
        Shape::PerJoint => "per joint".into(),
        Shape::Matrix => "matrix".into(),
        Shape::Pair => "[x, y]".into(),
        Shape::Choice(c) => c.join(" | "),
        Shape::Text => "text".into(),
        Shape::Triple => "[x, y, z]".into(),
        Shape::Words => "[names]".into(),
    }
}

fn rows(section: &str, specs: &[ParamSpec], out: &mut Vec<[String; 6]>) {
    for s in specs {
        let key = match s.alt {
            Some(a) => format!("{} | {}", s.key, a.key),
            None => s.key.to_string(),
        };
        let range = if matches!(s.shape, Shape::Choice(_) | Shape::Text | Shape::Words) {
            String::new()
        } else {
            s.range.describe()
        };
        out.push([
            section.to_string(),
            key,
            shape_text(s),
            format!("{range} {}", s.unit).trim().to_string(),
            default_text(s),
            s.doc.to_string(),
        ]);
    }
}

/// All declarations, one row each.
pub fn table() -> Vec<[String; 6]> {
    let mut out = Vec::new();
    for (section, spec) in RUN_PARAMS {
        let s = if section.is_empty() { "(top)" } else { section };
        rows(s, std::slice::from_ref(spec), &mut out);
    }
    rows("initial", INITIAL_PARAMS, &mut out);
    rows("plant", brazo_sim::perturb::PLANT_PARAMS, &mut out);
    rows(
        "disturbance",
        brazo_sim::perturb::DISTURBANCE_PARAMS,
        &mut out,
    );
    rows(
        "sensor_noise",
        brazo_sim::perturb::SENSOR_NOISE_PARAMS,
        &mut out,
    );
    for m in RobotModel::ALL.into_iter().chain([RobotModel::Urdf]) {
        rows(&format!("robot ({})", m.key()), m.params(), &mut out);
    }
    for k in ReferenceKind::ALL {
        rows(&format!("reference ({})", k.key()), k.params(), &mut out);
    }
    for k in ControllerKind::ALL {
        rows(&format!("controller ({})", k.key()), k.params(), &mut out);
    }
    out
}

/// Prints the declarations as text columns, or as a Markdown table.
pub fn params(markdown: bool) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    let t = table();
    if markdown {
        writeln!(out, "| section | key | shape | range | default | meaning |")?;
        writeln!(out, "|---|---|---|---|---|---|")?;
        for r in &t {
            writeln!(out, "| {} |", r.join(" | "))?;
        }
    } else {
        for r in &t {
            writeln!(
                out,
                "{:<30} {:<28} {:<22} {:<26} {:<22} {}",
                r[0], r[1], r[2], r[3], r[4], r[5]
            )?;
        }
    }
    Ok(())
}
