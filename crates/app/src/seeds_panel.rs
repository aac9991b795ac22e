//! The Seeds window: every table and figure of both seeds (`brazo_sim::seeds::ITEMS`). One
//! click loads it (a scenario, or a family of runs through compare mode); the seed's numbers
//! are shown beside Brazo's with the verdict and the finding — the same cells and findings as
//! `brazo tables`, computed here in the background (worker threads natively, frame time slices
//! in the browser) by the scan engine. Seed 003's Figures 1–2 open the functions panel.

use std::collections::BTreeMap;

use brazo_sim::seeds::{self, CellResult, Finding, Item, Load, Reports};
use egui::{Color32, RichText, Ui};

use crate::scan::Job;

/// The cells of one table being computed.
struct TableJob {
    table: &'static str,
    /// The table's cells, as [`seeds::specs`] gives them (kept for when the runs are done).
    specs: Vec<seeds::CellSpec>,
    runs: Vec<seeds::Run>,
    job: Job,
}

/// A computed table: its cells and findings, or why it could not be computed.
type TableResult = Result<(Vec<CellResult>, Vec<Finding>), String>;

/// State of the Seeds window.
#[derive(Default)]
pub struct SeedsUi {
    pub open: bool,
    /// Index into [`seeds::ITEMS`].
    pub selected: Option<usize>,
    job: Option<TableJob>,
    /// Computed cells and findings, per table.
    tables: BTreeMap<&'static str, TableResult>,
    /// Computed checks, per topic.
    checks: BTreeMap<&'static str, Result<Finding, String>>,
    #[cfg(not(target_arch = "wasm32"))]
    check_threads: Vec<std::thread::JoinHandle<(&'static str, Result<Finding, String>)>>,
    /// Show the errata list.
    pub errata: bool,
}

/// What the app should do after the window's frame.
pub enum SeedsAction {
    Load(Load),
}

impl SeedsUi {
    /// Selects item `i`: starts computing its table and its finding.
    pub fn select(&mut self, i: usize) -> Option<SeedsAction> {
        let item = seeds::ITEMS.get(i)?;
        self.selected = Some(i);
        if let Some((table, _)) = item.cells {
            self.compute_table(table);
        }
        if let Some(topic) = item.finding {
            self.compute_check(topic);
        }
        Some(SeedsAction::Load(item.load))
    }

    fn compute_table(&mut self, table: &'static str) {
        if self.tables.contains_key(table) || self.job.as_ref().is_some_and(|j| j.table == table) {
            return;
        }
        let specs: Vec<_> = seeds::specs()
            .into_iter()
            .filter(|c| c.table == table)
            .collect();
        let runs = seeds::runs(&specs);
        let scenarios: Result<Vec<_>, String> = runs.iter().map(seeds::Run::scenario).collect();
        match scenarios {
            Ok(scenarios) => {
                self.job = Some(TableJob {
                    table,
                    specs,
                    runs,
                    job: Job::runs(scenarios),
                });
            }
            Err(e) => {
                self.tables.insert(table, Err(e));
            }
        }
    }

    /// Starts the check behind `topic` (checks are the findings that are not table cells).
    fn compute_check(&mut self, topic: &'static str) {
        if self.checks.contains_key(topic) {
            return;
        }
        let Some((_, check)) = seeds::CHECKS.iter().find(|(name, _)| *name == topic) else {
            return;
        };
        let check = *check;
        #[cfg(not(target_arch = "wasm32"))]
        {
            if self.check_threads.len() < 4 {
                if let Ok(h) = std::thread::Builder::new()
                    .name("brazo-seed-check".into())
                    .spawn(move || (topic, check()))
                {
                    self.checks.insert(topic, Err("computing…".into()));
                    self.check_threads.push(h);
                    return;
                }
            }
        }
        // The browser has no threads: the checks are short (0.1–0.5 s) and run once.
        self.checks.insert(topic, check());
    }

    /// Called every frame: advances the table job (time slices on wasm), collects results.
    pub fn poll(&mut self, budget: web_time::Duration) -> bool {
        let mut busy = false;
        if let Some(t) = &mut self.job {
            t.job.poll(budget);
            if t.job.finished() {
                let mut reports = Reports::new();
                for (run, outcome) in t.runs.iter().zip(t.job.results()) {
                    let r = match outcome {
                        Some(o) => match o.error {
                            None => Ok(o.report),
                            Some(e) => Err(e),
                        },
                        None => Err("not run".into()),
                    };
                    reports.insert(run.id(), r);
                }
                let table = t.table;
                let result = seeds::cells(std::mem::take(&mut t.specs), &reports).map(|cells| {
                    let findings = seeds::findings(&cells)
                        .into_iter()
                        .filter(|f| f.topic == table)
                        .collect();
                    (cells, findings)
                });
                self.tables.insert(table, result);
                self.job = None;
            } else {
                busy = true;
            }
        }
        #[cfg(not(target_arch = "wasm32"))]
        {
            let mut i = 0;
            while i < self.check_threads.len() {
                if self.check_threads[i].is_finished() {
                    let h = self.check_threads.swap_remove(i);
                    if let Ok((topic, r)) = h.join() {
                        self.checks.insert(topic, r);
                    }
                } else {
                    busy = true;
                    i += 1;
                }
            }
        }
        busy
    }

    /// Progress of the table being computed (0–1), if any.
    pub fn progress(&self) -> Option<f64> {
        self.job.as_ref().map(|t| t.job.progress())
    }

    /// Whether the selected item's table and finding are computed.
    pub fn selected_done(&self) -> bool {
        let Some(item) = self.selected.and_then(|i| seeds::ITEMS.get(i)) else {
            return false;
        };
        let table_done = item.cells.is_none_or(|(t, _)| self.tables.contains_key(t));
        let check_done = item.finding.is_none_or(|topic| {
            seeds::CHECKS.iter().all(|(n, _)| *n != topic)
                || self
                    .checks
                    .get(topic)
                    .is_some_and(|r| !matches!(r, Err(e) if e == "computing…"))
        });
        table_done && check_done
    }

    /// The cells of the selected item, once computed.
    pub fn selected_cells(&self) -> Option<Vec<&CellResult>> {
        let item = seeds::ITEMS.get(self.selected?)?;
        let (table, prefix) = item.cells?;
        let (cells, _) = self.tables.get(table)?.as_ref().ok()?;
        Some(
            cells
                .iter()
                .filter(|c| c.spec.row.starts_with(prefix))
                .collect(),
        )
    }
}

fn verdict_color(v: seeds::Verdict) -> Color32 {
    match v {
        seeds::Verdict::Agrees => Color32::from_rgb(90, 180, 90),
        seeds::Verdict::Close => Color32::from_rgb(210, 170, 60),
        seeds::Verdict::Differs => Color32::from_rgb(220, 90, 80),
        seeds::Verdict::BrazoOnly => Color32::GRAY,
    }
}

/// The window; returns what to load when an item was clicked.
pub fn seeds_window(ctx: &egui::Context, ui_state: &mut SeedsUi) -> Option<SeedsAction> {
    let mut open = ui_state.open;
    let mut action = None;
    let screen = ctx.content_rect();
    egui::Window::new("Seeds")
        .open(&mut open)
        .default_size([660.0, (screen.height() - 80.0).clamp(300.0, 1100.0)])
        .vscroll(false)
        .show(ctx, |ui| action = seeds_ui(ui, ui_state));
    ui_state.open = open;
    action
}

fn seeds_ui(ui: &mut Ui, st: &mut SeedsUi) -> Option<SeedsAction> {
    let mut clicked = None;
    ui.horizontal(|ui| {
        ui.label("The tables and figures of both seeds: click one to load it.");
        ui.toggle_value(&mut st.errata, "errata checked");
    });
    let list_height = (ui.available_height() * 0.55).clamp(120.0, 620.0);
    egui::ScrollArea::vertical()
        .id_salt("seed_items")
        .max_height(list_height)
        .show(ui, |ui| {
            for seed in ["000", "003"] {
                ui.label(RichText::new(format!("Seed {seed}")).strong());
                for (i, item) in seeds::ITEMS.iter().enumerate() {
                    if item.seed != seed {
                        continue;
                    }
                    let text = format!("{}: {}", item.name, item.title);
                    if ui
                        .selectable_label(st.selected == Some(i), text)
                        .on_hover_text(load_text(item))
                        .clicked()
                    {
                        clicked = Some(i);
                    }
                }
            }
        });
    ui.separator();
    egui::ScrollArea::vertical()
        .id_salt("seed_detail")
        .show(ui, |ui| {
            if st.errata {
                errata_ui(ui);
            } else {
                detail_ui(ui, st);
            }
        });
    clicked.and_then(|i| st.select(i))
}

fn load_text(item: &Item) -> String {
    match item.load {
        Load::Scenario(p) => format!("loads the preset {p}"),
        Load::Compare(p) => format!("opens compare mode with {p}"),
        Load::Functions => "opens the functions panel (f, gain shapes, P/D term)".into(),
        Load::Nothing => "a photograph: nothing to simulate".into(),
    }
}

fn detail_ui(ui: &mut Ui, st: &SeedsUi) {
    let Some(item) = st.selected.and_then(|i| seeds::ITEMS.get(i)) else {
        ui.weak("Select a table or figure.");
        return;
    };
    ui.label(RichText::new(format!("Seed {} {}: {}", item.seed, item.name, item.title)).strong());
    ui.weak(load_text(item));
    if let Some((table, _)) = item.cells {
        match st.tables.get(table) {
            None => {
                let p = st.progress().unwrap_or(0.0);
                ui.add(egui::ProgressBar::new(p as f32).text(format!("computing {table}…")));
            }
            Some(Err(e)) => {
                ui.colored_label(Color32::from_rgb(220, 90, 80), e);
            }
            Some(Ok((_, findings))) => {
                if let Some(cells) = st.selected_cells() {
                    cells_grid(ui, &cells);
                }
                for f in findings {
                    ui.add_space(4.0);
                    ui.label(&f.text);
                }
            }
        }
    }
    if let Some(topic) = item.finding {
        if let Some(r) = st.checks.get(topic) {
            ui.add_space(4.0);
            match r {
                Ok(f) => {
                    ui.label(RichText::new(f.topic).strong());
                    ui.label(&f.text);
                }
                Err(e) if e == "computing…" => {
                    ui.spinner();
                }
                Err(e) => {
                    ui.colored_label(Color32::from_rgb(220, 90, 80), e);
                }
            }
        }
    }
    ui.add_space(4.0);
    ui.weak(
        "agrees: within half a unit of the seed's last printed digit or 3 %; close: within 10 %. \
         The same cells and findings as `brazo tables`.",
    );
}

fn cells_grid(ui: &mut Ui, cells: &[&CellResult]) {
    egui::Grid::new("seed_cells")
        .striped(true)
        .num_columns(6)
        .show(ui, |ui| {
            for h in ["row", "column", "seed", "Brazo", "diff", "verdict"] {
                ui.label(RichText::new(h).strong());
            }
            ui.end_row();
            for c in cells {
                ui.label(&c.spec.row);
                ui.label(&c.spec.column);
                ui.label(c.spec.seed.unwrap_or("-"));
                ui.label(c.ours.map_or_else(|| "-".into(), seeds::num));
                ui.label(c.diff_pct().map_or(String::new(), |d| format!("{d:+.0} %")));
                ui.colored_label(verdict_color(c.verdict), c.verdict.as_str());
                ui.end_row();
            }
        });
}

fn errata_ui(ui: &mut Ui) {
    for e in seeds::ERRATA {
        ui.label(
            RichText::new(format!(
                "Seed {}, {}: {}",
                e.seed,
                e.place,
                if e.holds { "holds" } else { "does not hold" }
            ))
            .strong(),
        );
        ui.label(e.text);
        ui.add_space(4.0);
    }
}
