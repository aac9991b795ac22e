//! Brazo's viewer: runs a [`brazo_sim::Session`] within a per-frame budget and shows the arm,
//! the phase plane, the Lyapunov function and the joints, each a wgpu view (`brazo-render`)
//! inside egui, with every gain of the chosen law live-tunable from the side panel.
//!
//! The native entry is `main.rs`; the browser entry is [`web::WebHandle`] (wasm32 only).

#[cfg(target_arch = "wasm32")]
pub mod browser;
pub mod compare;
pub mod contour;
pub mod controls;
pub mod functions_panel;
pub mod gpu;
pub mod mini_plot;
pub mod panels;
pub mod persist;
pub mod plot;
pub mod roa;
pub mod runner;
pub mod scan;
pub mod seeds_panel;
pub mod series;
pub mod share;
pub mod spectrum;
#[cfg(target_arch = "wasm32")]
pub mod web;

use std::sync::{Arc, Mutex};

use brazo_sim::Scenario;
use egui::Ui;

use crate::controls::{first_gain, ControlsState};
use crate::plot::PlotState;
use crate::runner::Runner;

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

/// Zoom/pan state of every plot.
#[derive(Default)]
pub struct Plots {
    pub arm: PlotState,
    pub phase: PlotState,
    pub lyapunov: [PlotState; 2],
    pub joints: [PlotState; 3],
}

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

/// The app.
pub struct BrazoApp {
    pub runner: Runner,
    pub controls: ControlsState,
    pub plots: Plots,
    pub phase_joint: usize,
    pub log_v: bool,
    /// The joints view shows the spectrum of τ instead of its trace.
    pub spectrum: bool,
    /// The τ spectra drawn, kept until their curves change.
    pub spectrum_cache: spectrum::SpectrumCache,
    /// The phase plane shows level curves of the law's V.
    pub phase_levels: bool,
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
    /// Where each view was drawn last frame: arm, phase, lyapunov, joints (points).
    pub view_rects: [egui::Rect; 4],
    /// Compare mode: the other runs around `runner` (the selected one).
    pub compare: Option<compare::CompareState>,
    /// The scan window and its background job.
    pub scan: scan::ScanUi,
    /// The region-of-attraction map and its background job.
    pub roa: roa::RoaUi,
    /// The Seeds window: every table and figure of both seeds.
    pub seeds: seeds_panel::SeedsUi,
    /// Seed 003's Figures 1-2 with the current parameters.
    pub functions: functions_panel::FunctionsUi,
    /// The keyboard shortcuts' help window.
    pub help_open: bool,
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
    /// Which of the joints view's plots a short view shows (q, e, τ).
    pub joints_shown: usize,
    title: String,
}

/// Below this width (points) the window is "narrow": the views fill it in one column and the
/// controls open over them from a bar at the top.
pub const NARROW_WIDTH: f32 = 760.0;

/// Below this height (points) the joints view shows one of its three plots at a time.
pub const JOINT_PLOTS_MIN_HEIGHT: f32 = 300.0;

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
            controls: ControlsState { preset },
            plots: Plots::default(),
            phase_joint: 0,
            log_v: false,
            spectrum: false,
            spectrum_cache: spectrum::SpectrumCache::default(),
            phase_levels: true,
            realtime: true,
            frames: 0,
            frame_intervals_s: None,
            last_frame_at: None,
            on_exit_stats: None,
            screenshot: None,
            egui_ctx: None,
            view_rects: [egui::Rect::NOTHING; 4],
            compare: None,
            scan: scan::ScanUi::default(),
            roa: roa::RoaUi::default(),
            seeds: seeds_panel::SeedsUi::default(),
            functions: functions_panel::FunctionsUi::default(),
            help_open: false,
            share: share::ShareUi::default(),
            origin_preset: preset,
            persist: false,
            banner: None,
            last_hash: String::new(),
            linked_scenario: None,
            controls_open: false,
            joints_shown: 0,
            title: String::new(),
        })
    }

    /// Replaces the run with `scenario` (leaving compare mode); false, with the reason in
    /// `runner.config_error`, when it does not build.
    pub fn load_scenario(&mut self, scenario: Scenario) -> bool {
        self.compare = None;
        let ok = self.runner.apply(runner::Edit::Replace {
            scenario: Box::new(scenario),
            note: None,
        });
        if ok {
            self.controls.preset = preset_index(self.runner.scenario());
            self.origin_preset = self.controls.preset.or(self.origin_preset);
            self.plots = Plots::default();
        }
        ok
    }

    /// The file name stem of the current scenario.
    fn stem(&self) -> String {
        share::file_stem(&self.runner.scenario().name)
    }

    /// The text of an opened file: a scenario (or a comparison of presets) replaces the run.
    fn open_text(&mut self, name: &str, text: &str) {
        if brazo_sim::compare::is_comparison(text) {
            match compare::comparison_from_presets(text).and_then(|c| self.open_comparison(c)) {
                Ok(()) => self.share.message = Some((format!("opened {name}"), false)),
                Err(e) => self.share.message = Some((format!("{name}: {e}"), true)),
            }
            return;
        }
        match brazo_sim::load(text) {
            Ok(l) => {
                if self.load_scenario(l.scenario) {
                    self.share.message = Some((format!("opened {name}"), false));
                } else {
                    let e = self.runner.config_error.take().unwrap_or_default();
                    self.share.message = Some((format!("{name}: {e}"), true));
                }
            }
            Err(e) => self.share.message = Some((format!("{name}: {e}"), true)),
        }
    }

    /// The preset the setup came from, loaded again (the default preset when none).
    pub fn reset_to_preset(&mut self) {
        let text = self
            .origin_preset
            .and_then(|i| brazo_sim::presets::PRESETS.get(i))
            .map(|p| p.1);
        let sc = match text {
            Some(t) => Scenario::from_toml_str(t),
            None => default_scenario(),
        };
        match sc {
            Ok(sc) => {
                self.load_scenario(sc);
                self.banner = None;
            }
            Err(e) => self.share.message = Some((e.to_string(), true)),
        }
    }

    /// The side panel: file, tools, compare and every control.
    fn side_panel_ui(&mut self, ui: &mut Ui) {
        ui.heading("Brazo");
        egui::CollapsingHeader::new("File")
            .default_open(true)
            .show(ui, |ui| self.file_section(ui));
        ui.horizontal_wrapped(|ui| {
            if ui
                .button("Seeds…")
                .on_hover_text("every table and figure of both seeds: load one, see the seed's numbers beside Brazo's")
                .clicked()
            {
                self.seeds.open = true;
            }
            if ui
                .button("Scan a parameter…")
                .on_hover_text("run this scenario for N values of one key, in the background, and plot a metric against it")
                .clicked()
            {
                self.scan.open = true;
            }
            if ui
                .button("Region of attraction…")
                .on_hover_text("settling time from every initial (q1, q2), computed live for the current law and gains; click a cell to run that start")
                .clicked()
            {
                self.roa.open = true;
            }
            if ui
                .button("Shortcuts")
                .on_hover_text("the keyboard shortcuts (F1 or ?)")
                .clicked()
            {
                self.help_open = !self.help_open;
            }
            if ui
                .button("Figures 1-2…")
                .on_hover_text("seed 003: the bounded function f, the gain shapes (17)-(19) and the P/D terms with the current parameters; peak torques against the motor limits")
                .clicked()
            {
                self.functions.open = true;
            }
        });
        egui::CollapsingHeader::new("Compare runs")
            .default_open(true)
            .show(ui, |ui| self.compare_section(ui));
        controls::controls_ui(ui, &mut self.controls, &mut self.runner);
    }

    /// The bar of a narrow window (a phone): the controls' toggle and the run's buttons,
    /// sized for touch.
    fn narrow_bar(&mut self, ui: &mut Ui) {
        ui.spacing_mut().interact_size.y = 34.0;
        ui.spacing_mut().button_padding = egui::vec2(10.0, 6.0);
        ui.horizontal_wrapped(|ui| {
            let label = if self.controls_open {
                "Views"
            } else {
                "Controls"
            };
            if ui
                .button(label)
                .on_hover_text("the controls over the whole window, or the views")
                .clicked()
            {
                self.controls_open = !self.controls_open;
            }
            let play = if self.runner.running { "Pause" } else { "Play" };
            if ui.button(play).clicked() {
                self.apply_shortcut(controls::Shortcut::PlayPause);
            }
            if ui.button("Reset").clicked() {
                self.apply_shortcut(controls::Shortcut::Reset);
            }
            ui.label(format!("t = {:.2} s", self.runner.session.time_s()));
        });
    }

    /// The "File" section: open, save, link, export, reset.
    fn file_section(&mut self, ui: &mut Ui) {
        for (name, text) in self.share.poll() {
            self.open_text(&name, &text);
        }
        let busy = self.share.busy;
        ui.horizontal_wrapped(|ui| {
            if ui
                .add_enabled(!busy, egui::Button::new("Open…"))
                .on_hover_text("open a scenario TOML (what brazo run reads); a comparison of presets opens compare mode")
                .clicked()
            {
                self.share.open();
            }
            let save_hint = if self.compare.is_some() {
                "save the comparison, every run with its live edits and label, as one comparison TOML (Open or brazo compare reads it)"
            } else {
                "save the whole setup, live edits included, as the scenario TOML"
            };
            if ui
                .add_enabled(!busy, egui::Button::new("Save…"))
                .on_hover_text(save_hint)
                .clicked()
            {
                let (stem, text) = match &self.compare {
                    Some(c) => (
                        share::file_stem(&c.title),
                        c.comparison(&self.runner).to_toml_string(),
                    ),
                    None => (self.stem(), self.runner.scenario().to_toml_string()),
                };
                match text {
                    Ok(t) => self.share.save(&format!("{stem}.toml"), t.into_bytes()),
                    Err(e) => self.share.message = Some((e.to_string(), true)),
                }
            }
            if ui
                .button("Copy link")
                .on_hover_text("a link that opens this exact run in the browser (brazo link FILE prints the same)")
                .clicked()
            {
                self.copy_link(ui.ctx());
            }
            if ui
                .button("Reset to preset")
                .on_hover_text("drop every edit: the preset chosen last, as shipped (the default preset when none)")
                .clicked()
            {
                self.reset_to_preset();
            }
        });
        ui.horizontal_wrapped(|ui| {
            ui.label("Export:");
            if ui
                .add_enabled(!busy, egui::Button::new("traces CSV"))
                .on_hover_text(format!(
                    "the recorded rows at full precision, with brazo run's header ({} rows, one every {} steps)",
                    self.runner.trace.len(),
                    self.runner.trace.stride()
                ))
                .clicked()
            {
                let csv = self.runner.trace.to_csv();
                self.share.save(&format!("{}.csv", self.stem()), csv.into_bytes());
            }
            let mut part = None;
            egui::ComboBox::from_label("PNG")
                .selected_text("image of…")
                .width(80.0)
                .show_ui(ui, |ui| {
                    if ui.selectable_label(false, "whole window").clicked() {
                        part = Some(share::PngPart::Window);
                    }
                    for (i, name) in share::VIEW_NAMES.iter().enumerate() {
                        if ui.selectable_label(false, format!("{name} view")).clicked() {
                            part = Some(share::PngPart::View(i));
                        }
                    }
                });
            if let Some(part) = part.filter(|_| !busy) {
                self.request_png(ui.ctx(), part);
            }
        });
        if let Some((text, is_error)) = &self.share.message {
            let color = if *is_error {
                ui.visuals().error_fg_color
            } else {
                ui.visuals().weak_text_color()
            };
            ui.label(egui::RichText::new(text).color(color).small());
        }
    }

    /// Asks for a PNG of the window or of one view.
    pub fn request_png(&mut self, ctx: &egui::Context, part: share::PngPart) {
        let (rect, suffix) = match part {
            share::PngPart::Window => (ctx.content_rect(), "window".to_string()),
            share::PngPart::View(i) => (
                self.view_rects
                    .get(i)
                    .copied()
                    .unwrap_or(egui::Rect::NOTHING),
                share::VIEW_NAMES
                    .get(i)
                    .copied()
                    .unwrap_or("view")
                    .to_string(),
            ),
        };
        let name = format!("{}_{suffix}.png", self.stem());
        self.share.request_png(part, rect, name);
        ctx.request_repaint();
    }

    /// Copies the run's link to the clipboard (and, in the browser, puts it in the address bar).
    pub fn copy_link(&mut self, ctx: &egui::Context) {
        #[cfg(target_arch = "wasm32")]
        let base = browser::page_base();
        #[cfg(not(target_arch = "wasm32"))]
        let base = brazo_sim::link::DEFAULT_BASE.to_string();
        match self.link(&base) {
            Ok(link) => {
                self.share.message =
                    Some((format!("link copied ({} characters)", link.len()), false));
                #[cfg(target_arch = "wasm32")]
                if let Some((_, fragment)) = link.split_once('#') {
                    browser::replace_hash(fragment);
                    self.last_hash = fragment.to_string();
                }
                ctx.copy_text(link);
            }
            Err(e) => self.share.message = Some((e, true)),
        }
    }

    /// Opens compare mode on `comparison` (its first run selected).
    ///
    /// # Errors
    /// A run that does not build; the current run is kept.
    pub fn open_comparison(
        &mut self,
        comparison: brazo_sim::compare::Comparison,
    ) -> Result<(), String> {
        let (main, state) = compare::CompareState::open(comparison)?;
        let (speed, at_end, running) = (self.runner.speed, self.runner.at_end, self.runner.running);
        self.runner = main;
        self.runner.speed = speed;
        self.runner.at_end = at_end;
        self.runner.running = running;
        for s in &mut self.compare.insert(state).others {
            s.runner.speed = speed;
            s.runner.at_end = at_end;
        }
        self.controls.preset = preset_index(self.runner.scenario());
        self.plots = Plots::default();
        Ok(())
    }

    /// Acts on a keyboard shortcut (the same as the buttons it names).
    pub fn apply_shortcut(&mut self, key: controls::Shortcut) {
        use controls::Shortcut;
        match key {
            Shortcut::PlayPause => controls::play_pause(&mut self.runner),
            Shortcut::Reset => match &mut self.compare {
                Some(c) => {
                    let running = self.runner.running;
                    c.reset_all(&mut self.runner);
                    self.runner.running = running;
                }
                None => self.runner.reset(),
            },
            Shortcut::Step => {
                self.runner.running = false;
                match &mut self.compare {
                    Some(c) => c.step_all(&mut self.runner, 0.01),
                    None => {
                        self.runner.step_for(0.01);
                    }
                }
            }
            Shortcut::Help => self.help_open = !self.help_open,
        }
    }

    /// Loads what a Seeds item names: a preset, a comparison preset or the functions panel.
    pub fn load_seed_item(&mut self, load: brazo_sim::seeds::Load) {
        use brazo_sim::seeds::Load;
        let result = match load {
            Load::Scenario(name) => match brazo_sim::presets::preset(name)
                .ok_or_else(|| format!("preset {name} is missing"))
                .and_then(|t| Scenario::from_toml_str(t).map_err(|e| e.to_string()))
            {
                Ok(sc) => {
                    if self.load_scenario(sc) {
                        Ok(())
                    } else {
                        Err(self.runner.config_error.clone().unwrap_or_default())
                    }
                }
                Err(e) => Err(e),
            },
            Load::Compare(name) => brazo_sim::presets::preset(name)
                .ok_or_else(|| format!("comparison {name} is missing"))
                .and_then(compare::comparison_from_presets)
                .and_then(|c| self.open_comparison(c)),
            Load::Functions => {
                self.functions.open = true;
                Ok(())
            }
            Load::Nothing => Ok(()),
        };
        if let Err(e) = result {
            self.runner.config_error = Some(e);
        }
    }

    /// Compare mode with the current run and a copy of it.
    pub fn start_comparing(&mut self) {
        if self.compare.is_some() {
            return;
        }
        let sc = self.runner.scenario().clone();
        let label = if sc.name.is_empty() {
            "run 1".to_string()
        } else {
            sc.name.clone()
        };
        let c = brazo_sim::compare::Comparison {
            title: "comparison".into(),
            description: None,
            runs: vec![
                brazo_sim::compare::CompareRun {
                    label: label.clone(),
                    scenario: sc.clone(),
                },
                brazo_sim::compare::CompareRun {
                    label: format!("{label} (copy)"),
                    scenario: sc,
                },
            ],
        };
        if let Err(e) = self.open_comparison(c) {
            self.runner.config_error = Some(e);
        }
    }

    fn compare_section(&mut self, ui: &mut Ui) {
        match &self.compare {
            None => {
                ui.horizontal(|ui| {
                    if ui
                        .button("Compare")
                        .on_hover_text("run this scenario beside a copy of it, to retune one")
                        .clicked()
                    {
                        self.start_comparing();
                    }
                    let mut open = None;
                    egui::ComboBox::from_label("compare preset")
                        .selected_text("open…")
                        .width(120.0)
                        .height(600.0)
                        .show_ui(ui, |ui| {
                            for (i, (name, _)) in
                                brazo_sim::presets::COMPARE_PRESETS.iter().enumerate()
                            {
                                if ui
                                    .selectable_label(false, name.trim_end_matches(".toml"))
                                    .clicked()
                                {
                                    open = Some(i);
                                }
                            }
                        });
                    if let Some((_, text)) =
                        open.and_then(|i| brazo_sim::presets::COMPARE_PRESETS.get(i))
                    {
                        let result = compare::comparison_from_presets(text)
                            .and_then(|c| self.open_comparison(c));
                        if let Err(e) = result {
                            self.runner.config_error = Some(e);
                        }
                    }
                });
            }
            Some(c) => {
                let action = compare::runs_ui(ui, c, &self.runner);
                let Some(c) = &mut self.compare else { return };
                match action {
                    Some(compare::CompareAction::Select(i)) => c.select(&mut self.runner, i),
                    Some(compare::CompareAction::Duplicate) => {
                        let label = format!("{} (copy)", c.main_label);
                        c.add(label, self.runner.scenario().clone(), &self.runner);
                    }
                    Some(compare::CompareAction::Remove) => c.remove_selected(&mut self.runner),
                    Some(compare::CompareAction::ResetAll) => c.reset_all(&mut self.runner),
                    Some(compare::CompareAction::Leave) => self.compare = None,
                    Some(compare::CompareAction::AddPreset(i)) => {
                        if let Some((name, text)) = brazo_sim::presets::PRESETS.get(i) {
                            match Scenario::from_toml_str(text) {
                                Ok(sc) => {
                                    let label = name.trim_end_matches(".toml").to_string();
                                    c.add(label, sc, &self.runner);
                                }
                                Err(e) => c.message = Some(e.to_string()),
                            }
                        }
                    }
                    None => {}
                }
            }
        }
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

    fn screenshot_step(&mut self, ctx: &egui::Context) {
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

    /// The central area: four views in a 2 × 2 grid, or in one column when the area is narrow
    /// (a phone held upright).
    fn views_ui(&mut self, ui: &mut Ui) {
        let full = ui.available_rect_before_wrap();
        if full.width() < 120.0 || full.height() < 120.0 {
            self.view_rects = [egui::Rect::NOTHING; 4];
            return;
        }
        let gap = 6.0;
        let columns = if full.width() < 560.0 { 1 } else { 2 };
        let rows = 4 / columns;
        let cell_w = (full.width() - gap * (columns - 1) as f32) / columns as f32;
        let cell_h = (full.height() - gap * (rows - 1) as f32) / rows as f32;
        let at = |k: usize| {
            let (i, j) = (k % columns, k / columns);
            egui::Rect::from_min_size(
                full.min + egui::vec2(i as f32 * (cell_w + gap), j as f32 * (cell_h + gap)),
                egui::vec2(cell_w, cell_h),
            )
        };
        let cell = |i: usize, j: usize| at(j * 2 + i);
        self.view_rects = [cell(0, 0), cell(1, 0), cell(0, 1), cell(1, 1)];
        // Headers wrap onto a second line in narrow cells.
        let compact = cell_w < 400.0;
        let header = if compact { 40.0 } else { 20.0 };
        let split = |r: egui::Rect| {
            (
                egui::Rect::from_min_size(r.min, egui::vec2(r.width(), header)),
                egui::Rect::from_min_max(r.min + egui::vec2(0.0, header), r.max),
            )
        };
        let (arm_head, arm_body) = split(cell(0, 0));
        ui.scope_builder(egui::UiBuilder::new().max_rect(arm_head), |ui| {
            ui.horizontal_wrapped(|ui| {
                let hint = "scroll: zoom · drag: pan · double-click: fit";
                ui.strong("Arm").on_hover_text(hint);
                if !compact {
                    ui.weak(hint);
                }
            });
        });
        let runs = compare::runs(&self.runner, self.compare.as_ref());
        panels::arm::arm_ui(ui, arm_body, &mut self.plots.arm, &runs);

        let (ph_head, ph_body) = split(cell(1, 0));
        let dof = self.runner.session.dof();
        self.phase_joint = self.phase_joint.min(dof.saturating_sub(1));
        ui.scope_builder(egui::UiBuilder::new().max_rect(ph_head), |ui| {
            ui.horizontal_wrapped(|ui| {
                ui.strong("Phase plane");
                for j in 0..dof {
                    ui.selectable_value(&mut self.phase_joint, j, format!("joint {}", j + 1));
                }
                ui.checkbox(&mut self.phase_levels, "V levels")
                    .on_hover_text("level curves of the law's Lyapunov function V through the current state (other joints held)");
                let sliding = self
                    .runner
                    .scenario()
                    .controller
                    .kind
                    .spec()
                    .surface_slope
                    .is_some();
                if sliding
                    && ui
                        .button("zoom on S = 0")
                        .on_hover_text("zoom onto the sliding surface at the newest point (double-click the plot: fit again)")
                        .clicked()
                {
                    zoom_on_surface(&mut self.plots.phase, &self.runner, self.phase_joint);
                }
            });
        });
        panels::phase::phase_ui(
            ui,
            ph_body,
            &mut self.plots.phase,
            &runs,
            self.phase_joint,
            self.phase_levels,
        );

        let (ly_head, ly_body) = split(cell(0, 1));
        ui.scope_builder(egui::UiBuilder::new().max_rect(ly_head), |ui| {
            ui.horizontal_wrapped(|ui| {
                ui.strong("Lyapunov");
                if ui.checkbox(&mut self.log_v, "log V").changed() {
                    self.plots.lyapunov[0].auto = true;
                }
            });
        });
        panels::lyapunov::lyapunov_ui(ui, ly_body, &mut self.plots.lyapunov, &runs, self.log_v);

        let (jo_head, jo_body) = split(cell(1, 1));
        // Too short for three plots (a phone): one at a time.
        let one_plot = jo_body.height() < JOINT_PLOTS_MIN_HEIGHT;
        ui.scope_builder(egui::UiBuilder::new().max_rect(jo_head), |ui| {
            ui.horizontal_wrapped(|ui| {
                ui.strong("Joints");
                if one_plot {
                    for (k, name) in ["q", "e", "τ"].into_iter().enumerate() {
                        ui.selectable_value(&mut self.joints_shown, k, name);
                    }
                }
                ui.checkbox(&mut self.spectrum, "τ spectrum")
                    .on_hover_text("amplitude spectrum of the applied torque over the newest samples: chattering is a peak at high frequency");
            });
        });
        let only = one_plot.then_some(self.joints_shown.min(2));
        panels::joints::joints_ui(
            ui,
            jo_body,
            &mut self.plots.joints,
            &runs,
            self.spectrum.then_some(&mut self.spectrum_cache),
            only,
        );
    }
}

/// Zooms the phase plane of `joint` onto the newest point, wide enough for the spread of the
/// newest 200 samples (the chattering band across `S = 0`).
pub fn zoom_on_surface(state: &mut plot::PlotState, runner: &runner::Runner, joint: usize) {
    let store = runner.series.lock();
    let Some(s) = store.series.get(&series::SeriesKey::Phase(joint)) else {
        return;
    };
    let tail = &s.points[s.points.len().saturating_sub(200)..];
    let Some(last) = tail.last() else {
        return;
    };
    let spread = |i: usize| {
        let (lo, hi) = tail
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), p| {
                (a.min(p[i]), b.max(p[i]))
            });
        f64::from(hi - lo)
    };
    let (c, w) = (
        [f64::from(last[0]), f64::from(last[1])],
        [spread(0), spread(1)],
    );
    let half = |w: f64, c: f64| (2.0 * w).max(1e-6 * c.abs()).max(1e-9);
    let (hx, hy) = (half(w[0], c[0]), half(w[1], c[1]));
    state.auto = false;
    state.x = [c[0] - hx, c[0] + hx];
    state.y = [c[1] - hy, c[1] + hy];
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

impl eframe::App for BrazoApp {
    fn ui(&mut self, ui: &mut Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        if let Some(key) = controls::shortcut(&ctx) {
            self.apply_shortcut(key);
        }
        if self.realtime {
            match &mut self.compare {
                Some(c) => c.frame(&mut self.runner),
                None => self.runner.frame(),
            }
        }
        let screen = ctx.content_rect();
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
            self.views_ui(ui);
        });
        if self.scan.open {
            let scenario = self.runner.scenario().clone();
            scan::scan_window(&ctx, &mut self.scan, &scenario);
        }
        if self.roa.open {
            let scenario = self.runner.scenario().clone();
            let dt = self
                .last_frame_at
                .map_or(0.0, |l| l.elapsed().as_secs_f64());
            if self.roa.poll(&scenario, scan::slice_budget(dt)) {
                // Natively the workers compute: look again in a while, not every frame; in the
                // browser every frame brings a time slice.
                if cfg!(target_arch = "wasm32") {
                    ctx.request_repaint();
                } else {
                    ctx.request_repaint_after(std::time::Duration::from_millis(100));
                }
            }
            if let Some(roa::RoaAction::Start(sc)) = roa::roa_window(&ctx, &mut self.roa, &scenario)
            {
                self.load_scenario(sc);
            }
        }
        if self.seeds.open {
            if let Some(seeds_panel::SeedsAction::Load(load)) =
                seeds_panel::seeds_window(&ctx, &mut self.seeds)
            {
                self.load_seed_item(load);
            }
        }
        {
            let dt = self
                .last_frame_at
                .map_or(0.0, |l| l.elapsed().as_secs_f64());
            if self.seeds.poll(scan::slice_budget(dt)) {
                ctx.request_repaint();
            }
        }
        if self.help_open {
            let mut open = self.help_open;
            egui::Window::new("Keyboard shortcuts")
                .open(&mut open)
                .resizable(false)
                .show(&ctx, |ui| {
                    egui::Grid::new("shortcuts").num_columns(2).show(ui, |ui| {
                        for (key, what) in controls::SHORTCUTS {
                            ui.label(egui::RichText::new(key).strong());
                            ui.label(what);
                            ui.end_row();
                        }
                    });
                    ui.weak("Keys act when no text field has the keyboard.");
                });
            self.help_open = open;
        }
        if self.functions.open {
            functions_panel::functions_window(&ctx, &mut self.functions, &self.runner);
        }
        if let Some(job) = &mut self.scan.job {
            // Time slices (wasm): 30 % of the frame interval, 2–100 ms (with the simulation's
            // half, a frame stays under twice what drawing alone costs).
            let dt = self
                .last_frame_at
                .map_or(0.0, |l| l.elapsed().as_secs_f64());
            job.poll(scan::slice_budget(dt));
            if !job.finished() {
                ctx.request_repaint();
            }
        }
        if self.share.busy {
            // A dialog's answer arrives on another thread (or future): look again soon.
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
        }
        self.share.png_step(&ctx);
        #[cfg(target_arch = "wasm32")]
        {
            // A link pasted into the same tab changes only the fragment (no reload).
            let hash = browser::location_hash();
            if hash != self.last_hash {
                self.last_hash = hash.clone();
                if !hash.is_empty() {
                    self.open_link(&hash);
                }
            }
            // A page opened from a link keeps its address a link to what it shows: after an
            // edit (or a broken link's default) the fragment follows, so a reload or a copy of
            // the address bar reproduces the current setup.
            if !self.last_hash.is_empty()
                && self.linked_scenario.as_ref() != Some(self.runner.scenario())
            {
                self.linked_scenario = Some(self.runner.scenario().clone());
                if let Ok(fragment) = brazo_sim::link::encode_fragment(self.runner.scenario()) {
                    if fragment != self.last_hash {
                        browser::replace_hash(&fragment);
                        self.last_hash = fragment;
                    }
                }
            }
        }
        self.update_title(&ctx);
        self.frames += 1;
        let now = web_time::Instant::now();
        if let (Some(v), Some(last)) = (&mut self.frame_intervals_s, self.last_frame_at) {
            if v.len() < v.capacity() {
                v.push(now.duration_since(last).as_secs_f64());
            }
        }
        self.last_frame_at = Some(now);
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
