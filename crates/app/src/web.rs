//! Browser entry (wasm32): `new WebHandle().start(canvas)`, like egui's demo app. The page's
//! helpers it and the app share (title, address, downloads) are in [`crate::browser`].

use wasm_bindgen::prelude::*;

use crate::BrazoApp;

impl Default for WebHandle {
    fn default() -> Self {
        Self::new()
    }
}

/// Handle to the running app, for JavaScript.
#[wasm_bindgen]
pub struct WebHandle {
    runner: eframe::WebRunner,
}

#[wasm_bindgen]
impl WebHandle {
    /// Installs the panic handler and logger.
    #[wasm_bindgen(constructor)]
    pub fn new() -> Self {
        if let Err(e) = eframe::WebLogger::init(log::LevelFilter::Warn) {
            // Only fails when a logger is already installed, which then gets this message.
            log::debug!("brazo: logger already set: {e}");
        }
        Self {
            runner: eframe::WebRunner::new(),
        }
    }

    /// Starts the app in `canvas`: WebGPU where available, WebGL2 otherwise.
    #[wasm_bindgen]
    pub async fn start(&self, canvas: web_sys::HtmlCanvasElement) -> Result<(), JsValue> {
        let options = eframe::WebOptions::default();
        self.runner
            .start(
                canvas,
                options,
                Box::new(|cc| {
                    let scenario = crate::default_scenario().map_err(|e| e.to_string())?;
                    let mut app = BrazoApp::new(cc, scenario)?;
                    app.persist = true;
                    // A link wins over the setup kept in localStorage.
                    let hash = crate::browser::location_hash();
                    app.last_hash = hash.clone();
                    if !hash.is_empty() {
                        app.open_link(&hash);
                    } else if let Some(storage) = cc.storage {
                        app.restore(storage);
                    }
                    Ok(Box::new(app))
                }),
            )
            .await
    }

    /// Stops the app and frees the canvas.
    #[wasm_bindgen]
    pub fn destroy(&self) {
        self.runner.destroy();
    }

    /// The number of scenario presets ([`Self::preset_digest`]'s indices).
    #[wasm_bindgen]
    pub fn preset_count(&self) -> usize {
        brazo_sim::presets::PRESETS.len()
    }

    /// Preset `index` run to its end in this page, its line of the determinism digest
    /// ([`brazo_sim::digest::preset_line`]): `scripts/check_determinism.sh` requires every
    /// line to equal the native one, bit for bit. Runs on the page's thread (seconds).
    #[wasm_bindgen]
    pub fn preset_digest(&self, index: usize) -> Option<String> {
        let (name, text) = brazo_sim::presets::PRESETS.get(index)?;
        Some(brazo_sim::digest::preset_line(name, text, None))
    }

    /// Test hook: `[x0, y0, x1, y1]` (CSS pixels) of the widget labelled `label`, if drawn.
    #[wasm_bindgen]
    pub fn widget_rect(&self, label: &str) -> Option<Vec<f32>> {
        let app = self.runner.app_mut::<BrazoApp>()?;
        let ctx = app.egui_ctx.as_ref()?;
        let r = crate::controls::widget_rect(ctx, label)?;
        let zoom = ctx.zoom_factor();
        Some(vec![
            r.min.x * zoom,
            r.min.y * zoom,
            r.max.x * zoom,
            r.max.y * zoom,
        ])
    }

    /// Test hook: opens the compare preset `name` (what the "compare preset" combo box does);
    /// the error, if it cannot.
    #[wasm_bindgen]
    pub fn open_compare_preset(&self, name: &str) -> Option<String> {
        let Some(mut app) = self.runner.app_mut::<BrazoApp>() else {
            return Some("the app is not running".into());
        };
        let file = format!("{}.toml", name.trim_end_matches(".toml"));
        let Some((_, text)) = brazo_sim::presets::COMPARE_PRESETS
            .iter()
            .find(|p| p.0 == file)
        else {
            return Some(format!("no compare preset {name}"));
        };
        crate::compare::comparison_from_presets(text)
            .and_then(|c| app.open_comparison(c))
            .err()
    }

    /// Test hook: selects the Seeds item named `name` (what a click in the Seeds window does)
    /// and loads it; the error, if it cannot.
    #[wasm_bindgen]
    pub fn open_seed_item(&self, name: &str) -> Option<String> {
        let Some(mut app) = self.runner.app_mut::<BrazoApp>() else {
            return Some("the app is not running".into());
        };
        let Some(i) = brazo_sim::seeds::ITEMS
            .iter()
            .position(|it| it.name == name)
        else {
            return Some(format!("no seed item {name}"));
        };
        let seeds = app.tools.get_mut::<crate::seeds_panel::SeedsUi>()?;
        seeds.open = true;
        if let Some(crate::seeds_panel::SeedsAction::Load(load)) = seeds.select(i) {
            app.load_seed_item(load);
        }
        app.runner.config_error.clone()
    }

    /// Test hook: the selected Seeds item's verdicts, comma separated, once computed (empty
    /// before).
    #[wasm_bindgen]
    pub fn seed_verdicts(&self) -> String {
        self.runner
            .app_mut::<BrazoApp>()
            .and_then(|app| {
                let seeds = app.tools.get::<crate::seeds_panel::SeedsUi>()?;
                seeds.selected_cells().map(|cells| {
                    cells
                        .iter()
                        .map(|c| c.verdict.as_str())
                        .collect::<Vec<_>>()
                        .join(",")
                })
            })
            .unwrap_or_default()
    }

    /// Test hook: the number of runs shown (1 outside compare mode).
    #[wasm_bindgen]
    pub fn run_count(&self) -> usize {
        self.runner.app_mut::<BrazoApp>().map_or(0, |app| {
            app.compare
                .as_ref()
                .map_or(1, crate::compare::CompareState::len)
        })
    }

    /// Test hook: starts a scan of `key` over `n` values from `lo` to `hi` (what the scan
    /// window's "Run scan" does); the error, if it cannot.
    #[wasm_bindgen]
    pub fn start_scan(&self, key: &str, lo: f64, hi: f64, n: usize) -> Option<String> {
        let mut app = self.runner.app_mut::<BrazoApp>()?;
        let base = app.runner.scenario().clone();
        let scan = app.tools.get_mut::<crate::scan::ScanUi>()?;
        scan.open = true;
        scan.key = key.to_string();
        scan.lo = lo;
        scan.hi = hi;
        scan.n = n;
        scan.start(&base);
        scan.error.clone()
    }

    /// Test hook: the running scan's progress (0–1), or -1 without one.
    #[wasm_bindgen]
    pub fn scan_progress(&self) -> f64 {
        self.runner
            .app_mut::<BrazoApp>()
            .and_then(|app| {
                let scan = app.tools.get::<crate::scan::ScanUi>()?;
                scan.job.as_ref().map(crate::scan::Job::progress)
            })
            .unwrap_or(-1.0)
    }

    /// Test hook: where the running scan computes ("Web Workers (N)", "time slices",
    /// "threads"), empty without one.
    #[wasm_bindgen]
    pub fn scan_engine(&self) -> String {
        self.runner
            .app_mut::<BrazoApp>()
            .and_then(|app| {
                let scan = app.tools.get::<crate::scan::ScanUi>()?;
                Some(match scan.job.as_ref()?.runs_on() {
                    crate::jobs::RunsOn::WebWorkers(n) => format!("Web Workers ({n})"),
                    crate::jobs::RunsOn::Slices => "time slices".into(),
                    crate::jobs::RunsOn::Threads => "threads".into(),
                })
            })
            .unwrap_or_default()
    }

    /// Test hook: the recorded traces as CSV (`brazo run`'s header and numbers).
    #[wasm_bindgen]
    pub fn export_csv(&self) -> String {
        self.runner
            .app_mut::<BrazoApp>()
            .map(|app| app.runner.trace.to_csv())
            .unwrap_or_default()
    }

    /// Test hook: steps between the rows of [`Self::export_csv`].
    #[wasm_bindgen]
    pub fn trace_stride(&self) -> u64 {
        self.runner
            .app_mut::<BrazoApp>()
            .map_or(0, |app| app.runner.trace.stride())
    }

    /// Test hook: the views' rects (CSS pixels), `[x0, y0, x1, y1]` each, flattened.
    #[wasm_bindgen]
    pub fn view_rects(&self) -> Vec<f32> {
        let Some(app) = self.runner.app_mut::<BrazoApp>() else {
            return Vec::new();
        };
        let zoom = app
            .egui_ctx
            .as_ref()
            .map_or(1.0, egui::Context::zoom_factor);
        app.views
            .rects
            .iter()
            .flat_map(|r| [r.min.x, r.min.y, r.max.x, r.max.y])
            .map(|v| v * zoom)
            .collect()
    }

    /// Test hook: what "Open…" does (the browser's file input; rfd shows its own overlay when
    /// the page has no user activation).
    #[wasm_bindgen]
    pub fn open_file(&self) {
        if let Some(mut app) = self.runner.app_mut::<BrazoApp>() {
            app.share.open();
        }
    }

    /// Test hook: what the File section's buttons do — `"scenario"` (Save…), `"traces"`
    /// (traces CSV), `"window"` or a view's name (PNG): a download, or the error.
    #[wasm_bindgen]
    pub fn export(&self, kind: &str) -> Option<String> {
        let mut app = self.runner.app_mut::<BrazoApp>()?;
        let stem = crate::share::file_stem(&app.runner.scenario().name);
        match kind {
            "scenario" => match app.runner.scenario().to_toml_string() {
                Ok(t) => app.share.save(&format!("{stem}.toml"), t.into_bytes()),
                Err(e) => return Some(e.to_string()),
            },
            "traces" => {
                let csv = app.runner.trace.to_csv();
                app.share.save(&format!("{stem}.csv"), csv.into_bytes());
            }
            "window" => {
                let ctx = app.egui_ctx.clone()?;
                app.request_png(&ctx, crate::share::PngPart::Window);
            }
            view => {
                let i = app.views.names().iter().position(|v| *v == view)?;
                let ctx = app.egui_ctx.clone()?;
                app.request_png(&ctx, crate::share::PngPart::View(i));
            }
        }
        None
    }

    /// Test hook: the File section's last message (e.g. "saved …"), empty when none.
    #[wasm_bindgen]
    pub fn file_message(&self) -> String {
        self.runner
            .app_mut::<BrazoApp>()
            .and_then(|app| app.share.message.clone().map(|m| m.0))
            .unwrap_or_default()
    }

    /// Test hook: the message over the views (a broken link), empty when none.
    #[wasm_bindgen]
    pub fn banner(&self) -> String {
        self.runner
            .app_mut::<BrazoApp>()
            .and_then(|app| app.banner.clone())
            .unwrap_or_default()
    }

    /// Test hook: the current scenario's name.
    #[wasm_bindgen]
    pub fn scenario_name(&self) -> String {
        self.runner
            .app_mut::<BrazoApp>()
            .map(|app| app.runner.scenario().name.clone())
            .unwrap_or_default()
    }

    /// Test hook: opens (the map computes) or closes the region-of-attraction window.
    #[wasm_bindgen]
    pub fn set_roa_open(&self, open: bool) {
        if let Some(mut app) = self.runner.app_mut::<BrazoApp>() {
            // The app may be idle (its run ended): a frame polls the map.
            if let Some(ctx) = &app.egui_ctx {
                ctx.request_repaint();
            }
            if let Some(roa) = app.tools.get_mut::<crate::roa::RoaUi>() {
                roa.open = open;
            }
        }
    }

    /// Test hook: share of the region-of-attraction map computed (0–1).
    #[wasm_bindgen]
    pub fn roa_progress(&self) -> f64 {
        self.runner
            .app_mut::<BrazoApp>()
            .and_then(|app| {
                app.tools
                    .get::<crate::roa::RoaUi>()
                    .map(crate::roa::RoaUi::progress)
            })
            .unwrap_or(0.0)
    }

    /// Test hook (the map bench): the map's finest level (`2^level + 1` points per axis), its
    /// horizon (s; 0 or less: the scenario's duration) and whether it runs every point.
    #[wasm_bindgen]
    pub fn set_roa_settings(&self, level: u32, horizon_s: f64, exact: bool) {
        if let Some(mut app) = self.runner.app_mut::<BrazoApp>() {
            // The app may be idle (its run ended): a frame polls the map.
            if let Some(ctx) = &app.egui_ctx {
                ctx.request_repaint();
            }
            if let Some(roa) = app.tools.get_mut::<crate::roa::RoaUi>() {
                roa.settings = crate::roa::MapSettings {
                    level,
                    horizon_s: (horizon_s > 0.0).then_some(horizon_s),
                    basin: !exact,
                    tolerance_s: None,
                    gpu: roa.settings.gpu,
                };
            }
        }
    }

    /// Test hook: the map runs on the GPU (WebGPU) or on the CPU; it computes anew.
    #[wasm_bindgen]
    pub fn set_roa_gpu(&self, gpu: bool) {
        if let Some(mut app) = self.runner.app_mut::<BrazoApp>() {
            if let Some(ctx) = &app.egui_ctx {
                ctx.request_repaint();
            }
            if let Some(roa) = app.tools.get_mut::<crate::roa::RoaUi>() {
                roa.settings.gpu = gpu;
            }
        }
    }

    /// Test hook: the map's cells' classes, one letter a cell (row-major): `S` settled, `N`
    /// not settled, `D` diverged, `?` not known yet.
    #[wasm_bindgen]
    pub fn roa_classes(&self) -> String {
        self.runner
            .app_mut::<BrazoApp>()
            .and_then(|app| {
                let roa = app.tools.get::<crate::roa::RoaUi>()?;
                Some(
                    roa.cells()
                        .iter()
                        .map(|c| match c.as_ref().map(brazo_sim::map::Class::of) {
                            Some(brazo_sim::map::Class::Settled) => 'S',
                            Some(brazo_sim::map::Class::NotSettled) => 'N',
                            Some(brazo_sim::map::Class::Diverged) => 'D',
                            None => '?',
                        })
                        .collect(),
                )
            })
            .unwrap_or_default()
    }

    /// Test hook (the map bench): whether the Web Workers run the map on the batch engine or
    /// on the scalar one (the same cells); the map computes anew.
    #[wasm_bindgen]
    pub fn set_roa_workers_batch(&self, batch: bool) {
        crate::roa::WORKERS_BATCH.store(batch, std::sync::atomic::Ordering::Relaxed);
        if let Some(mut app) = self.runner.app_mut::<BrazoApp>() {
            // The app may be idle (its run ended): a frame polls the map.
            if let Some(ctx) = &app.egui_ctx {
                ctx.request_repaint();
            }
            if let Some(roa) = app.tools.get_mut::<crate::roa::RoaUi>() {
                roa.restart();
            }
        }
    }

    /// Test hook: what computes the region-of-attraction map, and its cells run and
    /// interpolated: "ENGINE; RUN; INTERPOLATED".
    #[wasm_bindgen]
    pub fn roa_engine(&self) -> String {
        self.runner
            .app_mut::<BrazoApp>()
            .and_then(|app| {
                let roa = app.tools.get::<crate::roa::RoaUi>()?;
                let (run, guessed) = roa.counts();
                Some(format!("{}; {run}; {guessed}", roa.engine()?))
            })
            .unwrap_or_default()
    }

    /// Test hook: the region-of-attraction map's grid and the digest of its cells
    /// (`brazo_sim::sweep::cells_digest`, their exact bits), `"NxN DIGEST"`, once it is
    /// complete; empty before.
    #[wasm_bindgen]
    pub fn roa_cells_digest(&self) -> String {
        self.runner
            .app_mut::<BrazoApp>()
            .and_then(|app| {
                let roa = app.tools.get::<crate::roa::RoaUi>()?;
                (roa.progress() >= 1.0).then(|| {
                    let n = roa.points_per_axis();
                    format!("{n}x{n} {}", brazo_sim::sweep::cells_digest(&roa.cells()))
                })
            })
            .unwrap_or_default()
    }

    /// Test hook: the longest time one frame spent computing the region-of-attraction map
    /// since it started (ms).
    #[wasm_bindgen]
    pub fn roa_longest_slice_ms(&self) -> f64 {
        self.runner
            .app_mut::<BrazoApp>()
            .and_then(|app| {
                let roa = app.tools.get::<crate::roa::RoaUi>()?;
                Some(roa.longest_slice.as_secs_f64() * 1e3)
            })
            .unwrap_or(0.0)
    }

    /// Test hook: the run's simulated time (s).
    #[wasm_bindgen]
    pub fn sim_time(&self) -> f64 {
        self.runner
            .app_mut::<BrazoApp>()
            .map_or(0.0, |app| app.runner.session.time_s())
    }

    /// Whether the app has panicked.
    #[wasm_bindgen]
    pub fn has_panicked(&self) -> bool {
        self.runner.has_panicked()
    }

    /// The panic message, if it panicked.
    #[wasm_bindgen]
    pub fn panic_message(&self) -> Option<String> {
        self.runner.panic_summary().map(|s| s.message())
    }

    /// The panic's call stack, if it panicked.
    #[wasm_bindgen]
    pub fn panic_callstack(&self) -> Option<String> {
        self.runner.panic_summary().map(|s| s.callstack())
    }
}
