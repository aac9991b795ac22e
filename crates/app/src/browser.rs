//! The page's helpers (wasm32): the document's title, the address bar (links) and downloads.
//! A leaf: it knows nothing of the app, which calls it, like the browser entry
//! ([`crate::web`]).

use wasm_bindgen::prelude::*;

/// Sets `document.title` (the browser test reads it after a slider drag).
pub fn set_document_title(title: &str) {
    if let Some(doc) = web_sys::window().and_then(|w| w.document()) {
        doc.set_title(title);
    }
}

/// The page's fragment without `#` (empty when none).
pub fn location_hash() -> String {
    web_sys::window()
        .and_then(|w| w.location().hash().ok())
        .map(|h| h.trim_start_matches('#').to_string())
        .unwrap_or_default()
}

/// The page's address without its fragment (the base of the links it gives).
pub fn page_base() -> String {
    web_sys::window()
        .and_then(|w| w.location().href().ok())
        .map(|h| h.split('#').next().unwrap_or_default().to_string())
        .unwrap_or_else(|| brazo_sim::link::DEFAULT_BASE.to_string())
}

/// Puts `fragment` in the address bar without a new history entry or a reload.
pub fn replace_hash(fragment: &str) {
    let Some(w) = web_sys::window() else { return };
    if let Ok(history) = w.history() {
        let url = format!("{}#{fragment}", page_base());
        if let Err(e) = history.replace_state_with_url(&JsValue::NULL, "", Some(&url)) {
            log::warn!("brazo: cannot set the address: {e:?}");
        }
    }
}

/// Offers `bytes` as a download named `name`.
///
/// # Errors
/// When the page has no document or the browser refuses the blob.
pub fn download(name: &str, bytes: &[u8]) -> Result<(), String> {
    let err = |e: JsValue| format!("download of {name} failed: {e:?}");
    let doc = web_sys::window()
        .and_then(|w| w.document())
        .ok_or("no document")?;
    let array = js_sys::Uint8Array::from(bytes);
    let parts = js_sys::Array::of1(&array);
    let props = web_sys::BlobPropertyBag::new();
    props.set_type("application/octet-stream");
    let blob =
        web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &props).map_err(err)?;
    let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(err)?;
    let a: web_sys::HtmlAnchorElement = doc
        .create_element("a")
        .map_err(err)?
        .dyn_into()
        .map_err(|_| "not an anchor".to_string())?;
    a.set_href(&url);
    a.set_download(name);
    a.click();
    web_sys::Url::revoke_object_url(&url).map_err(err)?;
    Ok(())
}
