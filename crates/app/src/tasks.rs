//! What a Web Worker runs ([`crate::workers`]): a task's kind names the function, natively
//! too (the tests send tasks through it).

use crate::workers::Answer;

/// What a Web Worker runs for a [`crate::workers::Remote`] task.
///
/// # Errors
/// An unknown kind, a scenario that does not read, numbers that are not such a task's.
pub fn worker_task(kind: &str, scenario: &str, args: &[f64]) -> Result<Answer, String> {
    match kind {
        "map" => crate::roa::remote_task(scenario, args).map(|numbers| Answer {
            numbers,
            text: String::new(),
        }),
        "scan" => crate::scan::remote_task(scenario, args),
        _ => Err(format!("no task of kind {kind:?}")),
    }
}

/// The worker's side: runs one task (`web/worker.js` calls it with a message's fields) and
/// answers `{ numbers: Float64Array, text }`.
///
/// # Errors
/// What [`worker_task`] returns: an unknown task or a scenario that does not read.
#[cfg(target_arch = "wasm32")]
#[wasm_bindgen::prelude::wasm_bindgen]
pub fn brazo_worker_task(
    kind: &str,
    scenario: &str,
    args: &[f64],
) -> Result<wasm_bindgen::JsValue, wasm_bindgen::JsValue> {
    use wasm_bindgen::JsValue;
    let answer = worker_task(kind, scenario, args).map_err(|e| JsValue::from_str(&e))?;
    let out = js_sys::Object::new();
    js_sys::Reflect::set(
        &out,
        &JsValue::from_str("numbers"),
        &js_sys::Float64Array::from(answer.numbers.as_slice()).into(),
    )?;
    js_sys::Reflect::set(
        &out,
        &JsValue::from_str("text"),
        &JsValue::from_str(&answer.text),
    )?;
    Ok(out.into())
}
