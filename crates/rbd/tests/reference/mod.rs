//! What the tests against Pinocchio share: reading its JSON values, comparing with them.
#![allow(dead_code)] // each test binary uses its own part

use serde_json::Value;

pub fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

pub fn vec3(v: &Value) -> [f64; 3] {
    let f = floats(v);
    [f[0], f[1], f[2]]
}

pub fn mat3(v: &Value) -> [[f64; 3]; 3] {
    let rows: Vec<[f64; 3]> = v.as_array().expect("rows").iter().map(vec3).collect();
    [rows[0], rows[1], rows[2]]
}

/// Rows of numbers, flattened row-major.
pub fn matrix(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("rows")
        .iter()
        .flat_map(floats)
        .collect()
}

/// Asserts `ours` within `rel` of `theirs` (relative to `max(1, |theirs|)`); the error.
pub fn check(what: &str, ours: &[f64], theirs: &[f64], rel: f64) -> f64 {
    assert_eq!(ours.len(), theirs.len(), "{what}: lengths");
    let scale = theirs.iter().fold(1.0f64, |a, x| a.max(x.abs()));
    let err = ours
        .iter()
        .zip(theirs)
        .fold(0.0f64, |e, (a, b)| e.max((a - b).abs()))
        / scale;
    assert!(
        err <= rel,
        "{what}: relative error {err:e}\n ours   {ours:?}\n theirs {theirs:?}"
    );
    err
}
