//! Brazo's viewer: runs a [`brazo_sim::Session`] within a per-frame budget and shows the arm,
//! the phase plane, the Lyapunov function and the joints, each a wgpu view (`brazo-render`)
//! inside egui, with every gain of the chosen law live-tunable from the side panel.
//!
//! This file assembles the app: its state ([`BrazoApp`]) and the frame loop. The parts plug
//! in from their own modules: the views ([`views::Views`], a registry the layout reads), the
//! tool windows ([`tools::Tools`]: open, poll, show → action), the side panel
//! (`side_panel.rs`), what the buttons do (`actions.rs`), persistence and links
//! (`persist.rs`), scripted screenshots (`script.rs`) and the browser's helpers
//! (`browser.rs`).
//!
//! The native entry is `main.rs`; the browser entry is [`web::WebHandle`] (wasm32 only).

mod actions;
pub mod any;
#[cfg(target_arch = "wasm32")]
pub mod browser;
pub mod compare;
pub mod contour;
pub mod controls;
pub mod functions_panel;
pub mod gpu;
pub mod jobs;
pub mod law_editor;
pub mod mini_plot;
pub mod panels;
pub mod persist;
pub mod plot;
pub mod roa;
pub mod runner;
pub mod scan;
pub mod script;
pub mod seeds_panel;
pub mod series;
pub mod share;
mod side_panel;
pub mod spectrum;
pub mod tasks;
pub mod tools;
pub mod views;
#[cfg(target_arch = "wasm32")]
pub mod web;
pub mod workers;

use brazo_sim::Scenario;
use egui::Ui;

pub use crate::actions::{scenario_from_file, scenario_from_files};
use crate::controls::{first_gain, ControlsState};
use crate::runner::Runner;
pub use crate::script::{FrameStatsSlot, ScreenshotPlan};
pub use crate::views::{zoom_on_surface, JOINT_PLOTS_MIN_HEIGHT};

/// The scenario opened by default (the feeding motion).
pub const DEFAULT_PRESET: &str = "feeding_circle.toml";

/// The default scenario, from the embedded presets.
pub fn default_scenario() -> Result<Scenario, brazo_sim::ConfigError> {
    let toml = brazo_sim::presets::PRESETS
        .iter()
        .find(|p| p.0 == DEFAULT_PRESET)
        .or(brazo_sim::presets::PRESETS.first())
        .map_or("", |p| p.1);
    Scenario::from_toml_str(toml)
}

/// The index of the preset whose file is exactly `scenario`, if any (parsed once, at start).
fn preset_index(scenario: &Scenario) -> Option<usize> {
    brazo_sim::presets::PRESETS
        .iter()
        .position(|p| Scenario::from_toml_str(p.1).is_ok_and(|s| &s == scenario))
}

/// The app.
pub struct BrazoApp {
    pub runner: Runner,
    pub controls: ControlsState,
    /// The central area's views and where each was drawn last frame.
    pub views: views::Views,
    /// The tool windows (seeds, scan, region of attraction, shortcuts, figures).
    pub tools: tools::Tools,
    /// Run the simulation from the wall clock each frame (off in tests: they step explicitly).
    pub realtime: bool,
    pub frames: u64,
    /// Wall time between consecutive frames (s), recorded when `Some` (the `--stats` flag);
    /// bounded by the caller's capacity.
    pub frame_intervals_s: Option<Vec<f64>>,
    last_frame_at: Option<web_time::Instant>,
    /// Filled at exit with (frame intervals, simulated time, recorded points) for `--stats`.
    pub on_exit_stats: Option<FrameStatsSlot>,
    pub screenshot: Option<ScreenshotPlan>,
    /// The egui context (for test hooks such as [`controls::widget_rect`]).
    pub egui_ctx: Option<egui::Context>,
    /// Compare mode: the other runs around `runner` (the selected one).
    pub compare: Option<compare::CompareState>,
    /// Save, open, links and exports.
    pub share: share::ShareUi,
    /// The preset the current setup came from ("Reset to preset" loads it again).
    pub origin_preset: Option<usize>,
    /// Keep the setup for the next start (off for scripted runs and tests).
    pub persist: bool,
    /// A message over the views until dismissed (a broken link, an unreadable saved setup).
    pub banner: Option<String>,
    /// The fragment last read from or written to the address bar (browser).
    pub last_hash: String,
    /// The scenario the address bar's link was last made for (browser).
    pub linked_scenario: Option<Scenario>,
    /// In a narrow window: the controls are shown (over the views).
    pub controls_open: bool,
    title: String,
}

/// Below this width (points) the window is "narrow": the views fill it in one column and the
/// controls open over them from a bar at the top.
pub const NARROW_WIDTH: f32 = 760.0;

pub use persist::{STORAGE_COMPARISON, STORAGE_ORIGIN, STORAGE_SCENARIO};

impl BrazoApp {
    /// Creates the app for `scenario`, installing the renderer into eframe's wgpu state.
    ///
    /// # Errors
    /// When the scenario is invalid, or eframe runs without wgpu.
    pub fn new(cc: &eframe::CreationContext<'_>, scenario: Scenario) -> Result<Self, String> {
        let render_state = cc
            .wgpu_render_state
            .as_ref()
            .ok_or("Brazo needs eframe's wgpu renderer")?;
        gpu::GpuState::install(render_state);
        let mut app = Self::without_gpu_setup(scenario)?;
        app.egui_ctx = Some(cc.egui_ctx.clone());
        Ok(app)
    }

    /// The app state alone (the renderer must be installed separately).
    ///
    /// # Errors
    /// When the scenario is invalid.
    pub fn without_gpu_setup(scenario: Scenario) -> Result<Self, String> {
        let preset = preset_index(&scenario);
        let runner = Runner::new(scenario).map_err(|e| e.to_string())?;
        Ok(Self {
            runner,
            controls: ControlsState {
                preset,
                ..Default::default()
            },
            views: views::Views::default(),
            tools: tools::Tools::default(),
            realtime: true,
            frames: 0,
            frame_intervals_s: None,
            last_frame_at: None,
            on_exit_stats: None,
            screenshot: None,
            egui_ctx: None,
            compare: None,
            share: share::ShareUi::default(),
            origin_preset: preset,
            persist: false,
            banner: None,
            last_hash: String::new(),
            linked_scenario: None,
            controls_open: false,
            title: String::new(),
        })
    }

    /// The window (and page) title: the scenario's name, the controller kind and its first
    /// gain, e.g. "Brazo — Feeding motion — sliding lambda1=2.00".
    pub fn window_title(&self) -> String {
        let sc = self.runner.scenario();
        let c = &sc.controller;
        let n = self.runner.session.dof();
        let law = match first_gain(c, &self.runner.session.default_context(), n) {
            Some((name, v)) => format!("{} {name}={v:.2}", c.kind.key()),
            None => c.kind.key().to_string(),
        };
        let name = sc.name.trim();
        if name.is_empty() {
            format!("Brazo — {law}")
        } else {
            format!("Brazo — {name} — {law}")
        }
    }

    fn update_title(&mut self, ctx: &egui::Context) {
        let title = self.window_title();
        if title != self.title {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            #[cfg(target_arch = "wasm32")]
            browser::set_document_title(&title);
            self.title = title;
        }
    }

    /// The panels: the narrow window's bar, the side panel, compare mode's table.
    fn panels_ui(&mut self, ui: &mut Ui, screen: egui::Rect) {
        let narrow = screen.width() < NARROW_WIDTH;
        if narrow {
            egui::Panel::top("narrow_bar").show(ui, |ui| self.narrow_bar(ui));
        }
        if !narrow || self.controls_open {
            let panel = egui::Panel::left("controls");
            let panel = if narrow {
                panel.resizable(false).exact_size(screen.width())
            } else {
                panel
                    .resizable(true)
                    .default_size(330.0)
                    .size_range(240.0..=(0.5 * screen.width()).max(240.0))
            };
            panel.show(ui, |ui| self.side_panel_ui(ui));
        }
        if let Some(c) = &self.compare {
            let mut save = false;
            egui::Panel::bottom("compare_table")
                .resizable(true)
                .default_size(150.0)
                .show(ui, |ui| save = compare::table_ui(ui, c, &self.runner));
            if save {
                let csv = c.table_csv(&self.runner);
                self.share.save(
                    &format!("{}_table.csv", share::file_stem(&c.title)),
                    csv.into_bytes(),
                );
            }
        }
    }

    /// The central area: the banner, if any, over the views.
    fn central_ui(&mut self, ui: &mut Ui) {
        egui::CentralPanel::default().show(ui, |ui| {
            if let Some(text) = &self.banner {
                let mut close = false;
                egui::Frame::new()
                    .fill(ui.visuals().warn_fg_color.gamma_multiply(0.25))
                    .inner_margin(6.0)
                    .show(ui, |ui| {
                        ui.horizontal_wrapped(|ui| {
                            ui.label(text);
                            close = ui.button("OK").clicked();
                        });
                    });
                if close {
                    self.banner = None;
                }
            }
            let runs = compare::runs(&self.runner, self.compare.as_ref());
            self.views.ui(ui, &runs);
        });
    }

    /// Every tool window's frame, and what they ask.
    fn tools_frame(&mut self, ctx: &egui::Context) {
        // The browser's time slices: 30 % of the frame interval, 2–100 ms (with the
        // simulation's half, a frame stays under twice what drawing alone costs).
        let dt = self
            .last_frame_at
            .map_or(0.0, |l| l.elapsed().as_secs_f64());
        let budget = jobs::slice_budget(dt);
        let cx = tools::ToolContext {
            runner: &self.runner,
            budget,
        };
        let (mut actions, repaint) = self.tools.frame(ctx, &cx);
        match repaint {
            tools::Repaint::No => {}
            tools::Repaint::Now => ctx.request_repaint(),
            tools::Repaint::After(d) => ctx.request_repaint_after(d),
        }
        // An action may open another window (a Seeds item opens Figures 1-2): it draws in
        // this frame too, and what it asks is carried out in turn (a few rounds at most: a
        // window is newly opened once).
        for _ in 0..4 {
            if actions.is_empty() {
                break;
            }
            ctx.request_repaint();
            let before = self.tools.open_states();
            for action in actions {
                match action {
                    tools::ToolAction::Load(sc) => {
                        self.load_scenario(*sc);
                    }
                    tools::ToolAction::Seed(load) => self.load_seed_item(load),
                    tools::ToolAction::Retune(config) => {
                        self.runner.apply(runner::Edit::Retune(*config));
                    }
                }
            }
            let cx = tools::ToolContext {
                runner: &self.runner,
                budget,
            };
            actions = self.tools.show_opened(ctx, &cx, &before);
        }
    }

    /// Counts the frame and records its interval (`--stats`).
    fn count_frame(&mut self) {
        self.frames += 1;
        let now = web_time::Instant::now();
        if let (Some(v), Some(last)) = (&mut self.frame_intervals_s, self.last_frame_at) {
            if v.len() < v.capacity() {
                v.push(now.duration_since(last).as_secs_f64());
            }
        }
        self.last_frame_at = Some(now);
    }
}

impl eframe::App for BrazoApp {
    fn ui(&mut self, ui: &mut Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        if let Some(key) = controls::shortcut(&ctx) {
            self.apply_shortcut(key);
        }
        self.take_dropped_files(&ctx);
        if self.realtime {
            match &mut self.compare {
                Some(c) => c.frame(&mut self.runner),
                None => self.runner.frame(),
            }
        }
        self.panels_ui(ui, ctx.content_rect());
        self.central_ui(ui);
        self.tools_frame(&ctx);
        if self.share.busy {
            // A dialog's answer arrives on another thread (or future): look again soon.
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
        }
        self.share.png_step(&ctx);
        #[cfg(target_arch = "wasm32")]
        self.follow_address_bar();
        self.update_title(&ctx);
        self.count_frame();
        self.screenshot_step(&ctx);
        if self.runner.running || self.screenshot.is_some() {
            ctx.request_repaint();
        }
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        self.keep(storage);
    }

    fn persist_egui_memory(&self) -> bool {
        self.persist
    }

    fn on_exit(&mut self) {
        if let (Some(slot), Some(v)) = (&self.on_exit_stats, self.frame_intervals_s.take()) {
            let points = self.runner.series.lock().total_points() as u64;
            *slot
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner) =
                Some((v, self.runner.session.time_s(), points));
        }
    }

    #[cfg(target_arch = "wasm32")]
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(&mut *self)
    }
}
