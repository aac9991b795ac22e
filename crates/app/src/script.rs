//! Scripted runs of the native app (`--frames N` with `--screenshot`, `--save-scenario`,
//! `--export-csv`): what to write after how many frames, and the frame that writes it.

use std::sync::{Arc, Mutex};

use brazo_sim::Scenario;

use crate::{share, BrazoApp};

/// A request to act after some frames, then close: save the window's image and/or the
/// current scenario (in the format `brazo run` reads).
pub struct ScreenshotPlan {
    pub after_frames: u64,
    /// Where to write the window's PNG, if anywhere.
    pub path: Option<std::path::PathBuf>,
    /// Where to write the current scenario's TOML, if anywhere.
    pub save_scenario: Option<std::path::PathBuf>,
    /// Where to write the recorded traces as CSV (`brazo run`'s header), if anywhere.
    pub export_csv: Option<std::path::PathBuf>,
    /// Filled by the screenshot callback.
    pub image: Arc<Mutex<Option<Arc<egui::ColorImage>>>>,
    pub requested: bool,
    /// Set once the file is written (or failed, with the message).
    pub result: Arc<Mutex<Option<Result<(), String>>>>,
}

/// Where the native entry collects `--stats`: frame intervals (s), simulated time (s) and
/// the number of recorded points.
pub type FrameStatsSlot = Arc<Mutex<Option<(Vec<f64>, f64, u64)>>>;

impl BrazoApp {
    /// After the plan's frames: writes what it names, then closes the window.
    pub(crate) fn screenshot_step(&mut self, ctx: &egui::Context) {
        let Some(plan) = &mut self.screenshot else {
            return;
        };
        if !plan.requested && self.frames >= plan.after_frames {
            plan.requested = true;
            let saved = plan
                .save_scenario
                .as_ref()
                .map(|p| match &self.compare {
                    Some(c) => c
                        .comparison(&self.runner)
                        .to_toml_string()
                        .map_err(|e| e.to_string())
                        .and_then(|t| save_text(p, &t)),
                    None => save_scenario(p, self.runner.scenario()),
                })
                .unwrap_or(Ok(()))
                .and_then(|()| match &plan.export_csv {
                    Some(p) => save_text(p, &self.runner.trace.to_csv()),
                    None => Ok(()),
                });
            if let Err(e) = saved {
                *plan
                    .result
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner) = Some(Err(e));
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                return;
            }
            if plan.path.is_none() {
                *plan
                    .result
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner) = Some(Ok(()));
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                return;
            }
            let slot = plan.image.clone();
            ctx.request_screenshot(move |img| {
                *slot
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner) = Some(img);
            });
        }
        let image = plan
            .image
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .take();
        if let (Some(img), Some(path)) = (image, &plan.path) {
            let res = write_png(path, &img);
            *plan
                .result
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner) = Some(res);
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
    }
}

/// Writes `scenario` as TOML (what `brazo run` and `--scenario` read back, the same run).
fn save_scenario(path: &std::path::Path, scenario: &Scenario) -> Result<(), String> {
    let text = scenario.to_toml_string().map_err(|e| e.to_string())?;
    save_bytes(path, text.as_bytes())
}

/// Writes `text` to `path`.
fn save_text(path: &std::path::Path, text: &str) -> Result<(), String> {
    save_bytes(path, text.as_bytes())
}

/// Writes an egui image as an RGBA PNG ([`share::encode_png`]).
fn write_png(path: &std::path::Path, img: &egui::ColorImage) -> Result<(), String> {
    save_bytes(path, &share::encode_png(img)?)
}

/// Writes `bytes` to `path` (the native app's `--frames` outputs).
#[cfg(not(target_arch = "wasm32"))]
fn save_bytes(path: &std::path::Path, bytes: &[u8]) -> Result<(), String> {
    match share::write_file(path, bytes) {
        share::Outcome::Failed(e) => Err(e),
        _ => Ok(()),
    }
}

#[cfg(target_arch = "wasm32")]
fn save_bytes(_path: &std::path::Path, _bytes: &[u8]) -> Result<(), String> {
    Err("files are written by the native app only".into())
}
