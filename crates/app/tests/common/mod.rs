//! The real app in a headless `egui_kittest` harness (wgpu software rendering), stepped by the
//! tests rather than by the wall clock.
#![allow(dead_code)]

use brazo_app::BrazoApp;
use brazo_sim::Scenario;
use egui_kittest::Harness;

/// A preset by file name, loaded (and built) once.
pub fn preset(name: &str) -> Scenario {
    let toml = brazo_sim::presets::PRESETS
        .iter()
        .find(|p| p.0 == name)
        .map(|p| p.1)
        .expect("preset exists");
    brazo_sim::load(toml).expect("preset loads").scenario
}

/// The app on `scenario`, paused, with no wall-clock stepping (deterministic).
pub fn harness(scenario: Scenario) -> Harness<'static, BrazoApp> {
    harness_sized(scenario, [1280.0, 800.0])
}

/// [`harness`] in a window of `size` points (a tall one shows the whole side panel).
pub fn harness_sized(scenario: Scenario, size: [f32; 2]) -> Harness<'static, BrazoApp> {
    Harness::builder()
        .with_size(size)
        .wgpu()
        .build_eframe(move |cc| {
            let mut app = BrazoApp::new(cc, scenario).expect("app starts");
            app.realtime = false;
            app.runner.running = false;
            app
        })
}
