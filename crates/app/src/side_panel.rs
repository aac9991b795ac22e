//! The side panel: the File section (open, save, link, export, reset), the tool windows'
//! launchers, the Compare section and every control; and the bar of a narrow window.

use brazo_sim::Scenario;
use egui::Ui;

use crate::{compare, controls, share, BrazoApp};

impl BrazoApp {
    /// The side panel: file, tools, compare and every control.
    pub(crate) fn side_panel_ui(&mut self, ui: &mut Ui) {
        ui.heading("Brazo");
        egui::CollapsingHeader::new("File")
            .default_open(true)
            .show(ui, |ui| self.file_section(ui));
        self.tools.launchers_ui(ui);
        egui::CollapsingHeader::new("Compare runs")
            .default_open(true)
            .show(ui, |ui| self.compare_section(ui));
        controls::controls_ui(ui, &mut self.controls, &mut self.runner);
        let request = std::mem::take(&mut self.controls.law_editor);
        if request != controls::LawEditorRequest::None {
            if let Some(editor) = self.tools.get_mut::<crate::law_editor::LawEditorUi>() {
                editor.open = true;
                editor.as_text_asked |= request == controls::LawEditorRequest::AsText;
            }
            ui.ctx().request_repaint();
        }
    }

    /// The bar of a narrow window (a phone): the controls' toggle and the run's buttons,
    /// sized for touch.
    pub(crate) fn narrow_bar(&mut self, ui: &mut Ui) {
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
        for files in self.share.poll() {
            self.open_files(files);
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
                    for (i, name) in self.views.names().into_iter().enumerate() {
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
}
