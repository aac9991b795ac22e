//! `brazo dynamics`: `M`, the bias, `g` and ABA's `q̈` of a URDF arm at one state, as JSON.

use anyhow::{bail, Context as _};
use brazo_rbd::{read_urdf_bytes, UrdfOptions};

/// Joints held at a value, by name.
type Locks = Vec<(String, f64)>;

/// The URDF of `file`: a path that exists, else a bundled arm's name; and the joints it locks.
fn source(file: &std::path::Path) -> anyhow::Result<(Vec<u8>, Locks)> {
    if file.exists() {
        let bytes =
            std::fs::read(file).with_context(|| format!("cannot read {}", file.display()))?;
        return Ok((bytes, Vec::new()));
    }
    let name = file.to_string_lossy();
    match brazo_rbd::bundled(&name) {
        Some(text) if file.components().count() == 1 => {
            Ok((text.as_bytes().to_vec(), brazo_rbd::default_lock(&name)))
        }
        _ => {
            let names: Vec<&str> = brazo_rbd::BUNDLED.iter().map(|(n, _)| *n).collect();
            bail!(
                "{}: no such file, and no bundled arm of that name (bundled: {})",
                file.display(),
                names.join(", ")
            )
        }
    }
}

fn locks(given: Option<Vec<String>>, default: Locks) -> anyhow::Result<Locks> {
    let Some(given) = given else {
        return Ok(default);
    };
    given
        .iter()
        .map(|item| {
            let (name, value) = item
                .split_once('=')
                .with_context(|| format!("--lock {item}: expected NAME=VALUE"))?;
            let v: f64 = value
                .trim()
                .parse()
                .ok()
                .filter(|v: &f64| v.is_finite())
                .with_context(|| format!("--lock {item}: `{value}` is not a finite number"))?;
            Ok((name.trim().to_string(), v))
        })
        .collect()
}

/// `brazo dynamics FILE [--q] [--dq] [--tau] [--lock]`.
pub fn dynamics(
    file: &std::path::Path,
    vectors: [Option<Vec<f64>>; 3],
    lock: Option<Vec<String>>,
) -> anyhow::Result<()> {
    let (bytes, default) = source(file)?;
    let options = UrdfOptions {
        lock: locks(lock, default)?,
        ..UrdfOptions::default()
    };
    let urdf = read_urdf_bytes(&bytes, &options).with_context(|| format!("{}", file.display()))?;
    let model = &urdf.model;
    let n = model.dof();
    let names: Vec<&str> = model.joints().iter().map(|j| j.name.as_str()).collect();
    let [q, dq, tau] = vectors;
    let read = |flag: &str, v: Option<Vec<f64>>| -> anyhow::Result<Vec<f64>> {
        let v = v.unwrap_or_else(|| vec![0.0; n]);
        if v.len() != n {
            bail!(
                "--{flag} has {} values; {} has {n} joints: {}",
                v.len(),
                file.display(),
                names.join(", ")
            );
        }
        if let Some(k) = v.iter().position(|x| !x.is_finite()) {
            bail!(
                "--{flag}: value {} (joint {}) is not a finite number",
                k + 1,
                names[k]
            );
        }
        Ok(v)
    };
    let (q, dq, tau) = (read("q", q)?, read("dq", dq)?, read("tau", tau)?);
    let m = model.mass_matrix(&q);
    let rows: Vec<&[f64]> = m.chunks(n).collect();
    let out = serde_json::json!({
        "joints": names,
        "m": rows,
        "bias": model.bias(&q, &dq),
        "g": model.gravity_torques(&q),
        "ddq": model.aba(&q, &dq, &tau),
    });
    println!("{out}");
    Ok(())
}
