//! What a Web Worker runs ([`crate::workers`]): a task's kind names the function, natively
//! too (the tests send tasks through it).

/// What a Web Worker runs for a [`crate::workers::Remote`] task.
///
/// # Errors
/// An unknown kind, a scenario that does not read, numbers that are not such a task's.
pub fn worker_task(kind: &str, scenario: &str, args: &[f64]) -> Result<Vec<f64>, String> {
    match kind {
        "map" => crate::roa::remote_task(scenario, args),
        _ => Err(format!("no task of kind {kind:?}")),
    }
}

/// The worker's side: runs one task (`web/worker.js` calls it with a message's fields).
///
/// # Errors
/// What [`worker_task`] returns: an unknown task or a scenario that does not read.
#[cfg(target_arch = "wasm32")]
#[wasm_bindgen::prelude::wasm_bindgen]
pub fn brazo_worker_task(
    kind: &str,
    scenario: &str,
    args: &[f64],
) -> Result<Vec<f64>, wasm_bindgen::JsValue> {
    worker_task(kind, scenario, args).map_err(|e| wasm_bindgen::JsValue::from_str(&e))
}
