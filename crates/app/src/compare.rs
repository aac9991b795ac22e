//! Compare mode: up to [`MAX_RUNS`] runs side by side, each its own [`Runner`] and colour,
//! overlaid in every view; the side panel edits the selected run (the app's `runner`), the
//! others keep running. A live table gives each run's per-joint metrics
//! ([`brazo_sim::metrics::METRIC_COLUMNS`], the columns of `brazo compare`), copied as CSV.

use brazo_sim::compare::{CompareRun, Comparison, MAX_RUNS};
use brazo_sim::metrics::METRIC_COLUMNS;
use brazo_sim::Scenario;
use egui::Ui;

use crate::panels::{run_color, Overlay, Runs};
use crate::runner::{AtEnd, Runner};

/// A run of the comparison other than the selected one.
pub struct Slot {
    pub label: String,
    /// Index into [`crate::panels::RUN_COLORS`].
    pub color: usize,
    pub runner: Runner,
}

/// The comparison around the app's selected run.
pub struct CompareState {
    pub title: String,
    pub description: Option<String>,
    /// Label and colour of the selected run (the app's `runner`).
    pub main_label: String,
    pub main_color: usize,
    pub others: Vec<Slot>,
    /// The selected run's step count last frame (a drop means it was reset: reset all).
    last_main_steps: u64,
    /// A message about the last add/duplicate/remove that could not be done.
    pub message: Option<String>,
}

/// The views' runs: the selected one and, in compare mode, the others.
pub fn runs<'a>(main: &'a Runner, compare: Option<&'a CompareState>) -> Runs<'a> {
    match compare {
        None => Runs::single(main),
        Some(c) => Runs {
            main,
            compare: Some((run_color(c.main_color), c.main_label.as_str())),
            others: c
                .others
                .iter()
                .map(|s| Overlay {
                    runner: &s.runner,
                    color: run_color(s.color),
                    label: s.label.as_str(),
                })
                .collect(),
        },
    }
}

impl CompareState {
    /// Builds the runners of `comparison`; the first run becomes the selected one (returned).
    ///
    /// # Errors
    /// A run whose scenario does not build (its label and why).
    pub fn open(comparison: Comparison) -> Result<(Runner, Self), String> {
        let mut runs = comparison.runs.into_iter();
        let first = runs.next().ok_or("a comparison needs at least one run")?;
        let main = Runner::new(first.scenario).map_err(|e| format!("{}: {e}", first.label))?;
        let mut others = Vec::new();
        for (i, r) in runs.enumerate() {
            let runner = Runner::new(r.scenario).map_err(|e| format!("{}: {e}", r.label))?;
            others.push(Slot {
                label: r.label,
                color: i + 1,
                runner,
            });
        }
        Ok((
            main,
            Self {
                title: comparison.title,
                description: comparison.description,
                main_label: first.label,
                main_color: 0,
                others,
                last_main_steps: 0,
                message: None,
            },
        ))
    }

    /// The comparison as it stands, live edits included: the selected run (`main`) first,
    /// then the others in their order, each with its label (what Save writes).
    pub fn comparison(&self, main: &Runner) -> Comparison {
        let mut runs = vec![CompareRun {
            label: self.main_label.clone(),
            scenario: main.scenario().clone(),
        }];
        runs.extend(self.others.iter().map(|s| CompareRun {
            label: s.label.clone(),
            scenario: s.runner.scenario().clone(),
        }));
        Comparison {
            title: self.title.clone(),
            description: self.description.clone(),
            runs,
        }
    }

    /// Number of runs, the selected one included.
    pub fn len(&self) -> usize {
        self.others.len() + 1
    }

    /// Never empty (the selected run is always there).
    pub fn is_empty(&self) -> bool {
        false
    }

    fn free_color(&self) -> usize {
        (0..MAX_RUNS)
            .find(|c| *c != self.main_color && self.others.iter().all(|s| s.color != *c))
            .unwrap_or(0)
    }

    /// Adds a run of `scenario`.
    pub fn add(&mut self, label: String, scenario: Scenario, like: &Runner) {
        if self.len() >= MAX_RUNS {
            self.message = Some(format!("a comparison holds at most {MAX_RUNS} runs"));
            return;
        }
        match Runner::new(scenario) {
            Ok(mut runner) => {
                runner.speed = like.speed;
                runner.at_end = like.at_end;
                runner.running = like.running;
                let color = self.free_color();
                self.others.push(Slot {
                    label,
                    color,
                    runner,
                });
                self.message = None;
            }
            Err(e) => self.message = Some(format!("{label}: {e}")),
        }
    }

    /// Makes run `i` of [`Self::others`] the selected one (swapping it with `main`).
    pub fn select(&mut self, main: &mut Runner, i: usize) {
        let Some(slot) = self.others.get_mut(i) else {
            return;
        };
        let running = main.running;
        std::mem::swap(main, &mut slot.runner);
        main.running = running;
        std::mem::swap(&mut self.main_label, &mut slot.label);
        std::mem::swap(&mut self.main_color, &mut slot.color);
        self.last_main_steps = main.session.steps();
    }

    /// Removes the selected run (the next one becomes selected); the last run stays.
    pub fn remove_selected(&mut self, main: &mut Runner) {
        if self.others.is_empty() {
            self.message = Some("the last run stays: leave compare mode instead".into());
            return;
        }
        let next = self.others.remove(0);
        let running = main.running;
        *main = next.runner;
        main.running = running;
        self.main_label = next.label;
        self.main_color = next.color;
        self.last_main_steps = main.session.steps();
    }

    /// Advances every run once a frame, sharing the simulation budget: the selected run moves
    /// at its speed, the others follow it to the same simulated time (and on to their own end
    /// once it has reached its end); pause, speed, end behaviour and reset follow the selected run.
    pub fn frame(&mut self, main: &mut Runner) {
        let share = 1.0 / self.len() as f64;
        let reset = main.session.steps() < self.last_main_steps;
        let budget = Runner::budget_for(main.last_frame_interval_s()).mul_f64(share);
        main.frame_in(share);
        let finished = main.at_duration() && main.at_end == AtEnd::Pause;
        let target = if finished {
            f64::INFINITY
        } else {
            main.session.time_s()
        };
        for s in &mut self.others {
            if reset {
                s.runner.reset();
            }
            s.runner.speed = main.speed;
            s.runner.at_end = main.at_end;
            // The others follow the selected run's time (a Step while paused included).
            s.runner.running = s.runner.error.is_none();
            s.runner.advance_to(target, budget);
        }
        self.last_main_steps = main.session.steps();
    }

    /// Advances the selected run by `sim_s` simulated seconds and every other run to the same
    /// time, regardless of the clock (the Step button, tests).
    pub fn step_all(&mut self, main: &mut Runner, sim_s: f64) {
        main.step_for(sim_s);
        let t = main.session.time_s();
        for s in &mut self.others {
            let was = s.runner.running;
            s.runner.running = true;
            s.runner.advance_to(t, web_time::Duration::from_secs(3600));
            s.runner.running = was && s.runner.error.is_none();
        }
        self.last_main_steps = main.session.steps();
    }

    /// Starts every run again from `t = 0`.
    pub fn reset_all(&mut self, main: &mut Runner) {
        main.reset();
        main.running = true;
        for s in &mut self.others {
            s.runner.reset();
            s.runner.running = true;
        }
        self.last_main_steps = 0;
    }

    /// The runs in colour order (a stable order while the selection moves): label, runner.
    pub fn ordered<'a>(&'a self, main: &'a Runner) -> Vec<(&'a str, usize, &'a Runner, bool)> {
        let mut v: Vec<(&str, usize, &Runner, bool)> = self
            .others
            .iter()
            .map(|s| (s.label.as_str(), s.color, &s.runner, false))
            .collect();
        v.push((self.main_label.as_str(), self.main_color, main, true));
        v.sort_by_key(|r| r.1);
        v
    }

    /// The metrics table as CSV: `scenario,joint,` then [`METRIC_COLUMNS`], then `t_s`
    /// (the simulated time the live metrics cover) and `status`.
    pub fn table_csv(&self, main: &Runner) -> String {
        let mut out = String::from("scenario,joint,");
        out.push_str(&METRIC_COLUMNS.join(","));
        out.push_str(",t_s,status\n");
        for (label, _, runner, _) in self.ordered(main) {
            let m = runner.session.metrics();
            let status = runner.error.as_deref().map_or("ok".to_string(), |e| {
                e.lines().next().unwrap_or("error").to_string()
            });
            for j in 0..m.joints.len() {
                let cells: Vec<String> = m
                    .values(j)
                    .iter()
                    .map(|v| brazo_sim::compare::cell(*v))
                    .collect();
                out.push_str(&format!(
                    "{},{},{},{},{}\n",
                    csv_field(label),
                    j + 1,
                    cells.join(","),
                    runner.session.time_s(),
                    csv_field(&status)
                ));
            }
        }
        out
    }
}

/// A CSV field, quoted when it holds a comma, a quote or a line break.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The short column titles of the table (units in the CSV names).
const SHORT: [&str; 10] = [
    "effort N²m²s",
    "reach s",
    "settle s",
    "L2 rad",
    "peak |τ| N·m",
    "sat %",
    "S flips/s",
    "TV τ N·m/s",
    "dV/dt>0 s",
    "|e| end rad",
];

/// The live metrics table (in a bottom panel), with "Copy CSV" and "Save CSV…"; returns
/// whether "Save CSV…" was clicked.
pub fn table_ui(ui: &mut Ui, compare: &CompareState, main: &Runner) -> bool {
    let mut save = false;
    ui.horizontal(|ui| {
        ui.strong(format!("Metrics ({} runs, live)", compare.len()));
        if ui
            .button("Copy CSV")
            .on_hover_text("scenario,joint, then the metrics of brazo compare")
            .clicked()
        {
            ui.ctx().copy_text(compare.table_csv(main));
        }
        save = ui
            .button("Save CSV…")
            .on_hover_text("the same table as a file (a download in the browser)")
            .clicked();
        ui.weak(&compare.title);
    });
    egui::ScrollArea::both().show(ui, |ui| {
        egui::Grid::new("compare_table")
            .striped(true)
            .num_columns(SHORT.len() + 3)
            .show(ui, |ui| {
                ui.strong("run");
                ui.strong("joint");
                for h in SHORT {
                    ui.strong(h);
                }
                ui.strong("t s");
                ui.end_row();
                for (label, color, runner, selected) in compare.ordered(main) {
                    let m = runner.session.metrics();
                    for j in 0..m.joints.len() {
                        let c = crate::plot::to_color32(run_color(color));
                        let text = egui::RichText::new(label).color(c);
                        ui.label(if selected { text.strong() } else { text });
                        ui.label(format!("{}", j + 1));
                        for v in m.values(j) {
                            ui.label(brazo_sim::compare::short_number(v));
                        }
                        ui.label(format!("{:.2}", runner.session.time_s()));
                        ui.end_row();
                    }
                }
            });
    });
    save
}

/// What the compare section of the side panel asked for.
pub enum CompareAction {
    Select(usize),
    Duplicate,
    Remove,
    ResetAll,
    Leave,
    AddPreset(usize),
}

/// The side panel's compare section: the runs (click to edit one), add, duplicate, remove.
pub fn runs_ui(ui: &mut Ui, compare: &CompareState, main: &Runner) -> Option<CompareAction> {
    let mut action = None;
    if let Some(d) = &compare.description {
        ui.label(egui::RichText::new(d).small().weak());
    }
    let ordered = compare.ordered(main);
    for (label, color, runner, selected) in &ordered {
        ui.horizontal(|ui| {
            let c = crate::plot::to_color32(run_color(*color));
            let (r, _) = ui.allocate_exact_size(egui::vec2(12.0, 12.0), egui::Sense::hover());
            ui.painter().rect_filled(r, 2.0, c);
            let text = if runner.error.is_some() {
                format!("{label} (stopped)")
            } else {
                (*label).to_string()
            };
            if ui.selectable_label(*selected, text).clicked() && !selected {
                if let Some(i) = compare.others.iter().position(|s| s.color == *color) {
                    action = Some(CompareAction::Select(i));
                }
            }
        });
    }
    ui.horizontal_wrapped(|ui| {
        if ui
            .button("Duplicate")
            .on_hover_text("a copy of the selected run, to retune")
            .clicked()
        {
            action = Some(CompareAction::Duplicate);
        }
        if ui.button("Remove").clicked() {
            action = Some(CompareAction::Remove);
        }
        if ui.button("Reset all").clicked() {
            action = Some(CompareAction::ResetAll);
        }
        if ui.button("Leave compare").clicked() {
            action = Some(CompareAction::Leave);
        }
    });
    egui::ComboBox::from_label("add a run")
        .selected_text("preset…")
        .width(180.0)
        .height(600.0)
        .show_ui(ui, |ui| {
            for (i, (name, _)) in brazo_sim::presets::PRESETS.iter().enumerate() {
                if ui
                    .selectable_label(false, name.trim_end_matches(".toml"))
                    .clicked()
                {
                    action = Some(CompareAction::AddPreset(i));
                }
            }
        });
    if let Some(m) = &compare.message {
        ui.colored_label(ui.visuals().warn_fg_color, m);
    }
    action
}

/// Reads a comparison from embedded presets only (what the browser can open).
///
/// # Errors
/// A malformed comparison, or a run naming no preset.
pub fn comparison_from_presets(text: &str) -> Result<Comparison, String> {
    brazo_sim::compare::comparison_from_presets(text).map_err(|e| e.to_string())
}

/// The comparison of the files named on the command line (see
/// [`brazo_sim::compare::comparison_from_files`]), at most [`MAX_RUNS`] runs.
///
/// # Errors
/// A file that cannot be read or parsed, or more than [`MAX_RUNS`] runs in all.
#[cfg(not(target_arch = "wasm32"))]
pub fn comparison_from_files(files: &[std::path::PathBuf]) -> Result<Comparison, String> {
    let c = brazo_sim::compare::comparison_from_files(files)?;
    if c.runs.len() > MAX_RUNS {
        return Err(format!(
            "{} runs; the app compares at most {MAX_RUNS} at once",
            c.runs.len()
        ));
    }
    Ok(c)
}
