//! The law editor (#29): the user's own control law and Lyapunov candidate, typed as text in
//! the law language (`brazo_sim::expr`), with the parameters it declares.
//!
//! Every edit is compiled at once against the running arm: a valid one retunes the run live,
//! as a slider does (the retune a slider sends, no reset); an invalid one keeps the
//! last valid law running, and its error — line, column, what was expected — shows under the
//! text it is in. "Edit as text" turns the running built-in law into its text (the same
//! trajectory; bit for bit for PD + gravity, computed torque, sliding mode and law (23)).

use brazo_sim::control::{ControllerConfig, ControllerKind, UserParam};
use brazo_sim::params::ParamValue;
use brazo_sim::ConfigError;
use egui::{RichText, TextEdit, Ui};

use crate::runner::Runner;

/// One declared parameter as typed (any text; checked when the law is compiled).
#[derive(Clone, Debug, Default, PartialEq)]
struct ParamDraft {
    name: String,
    /// `10` (every joint) or `10, 5` (one a joint).
    value: String,
    min: String,
    max: String,
    unit: String,
}

/// The law as typed.
#[derive(Clone, Debug, Default, PartialEq)]
struct Draft {
    tau: String,
    v: String,
    params: Vec<ParamDraft>,
}

/// Where an error belongs.
#[derive(Clone, Debug, PartialEq)]
enum Field {
    Tau,
    V,
    Param(String),
    Other,
}

/// State of the law editor window.
#[derive(Default)]
pub struct LawEditorUi {
    pub open: bool,
    draft: Draft,
    /// The law the draft was last loaded from or turned into (what runs while the draft is
    /// valid); `None` before the first load.
    shown: Option<ControllerConfig>,
    /// The draft's error, and the field it is in.
    error: Option<(Field, String)>,
    /// Why the running built-in law has no text (after "edit as text").
    no_text: Option<String>,
    /// "Edit as text" was asked from the side panel: done at the window's next frame.
    pub as_text_asked: bool,
}

fn number(v: f64) -> String {
    // The shortest text that reads back to the same f64.
    format!("{v:?}").trim_end_matches(".0").to_string()
}

fn value_text(v: &ParamValue) -> String {
    match v {
        ParamValue::Number(x) => number(*x),
        ParamValue::List(l) => l.iter().map(|x| number(*x)).collect::<Vec<_>>().join(", "),
        other => format!("{other:?}"),
    }
}

impl Draft {
    fn of(c: &ControllerConfig) -> Self {
        let text = |key: &str| match c.params.get(key) {
            Some(ParamValue::Word(t)) => t.clone(),
            _ => String::new(),
        };
        Self {
            tau: text("tau"),
            v: text("v"),
            params: c
                .param
                .iter()
                .map(|(name, p)| ParamDraft {
                    name: name.clone(),
                    value: value_text(&p.value),
                    min: p.min.map(number).unwrap_or_default(),
                    max: p.max.map(number).unwrap_or_default(),
                    unit: p.unit.clone().unwrap_or_default(),
                })
                .collect(),
        }
    }

    /// The law this draft declares (its texts not yet compiled).
    fn config(&self) -> Result<ControllerConfig, (Field, String)> {
        let mut c = ControllerConfig::new(ControllerKind::Custom).with("tau", self.tau.as_str());
        if !self.v.trim().is_empty() {
            c = c.with("v", self.v.as_str());
        }
        for p in &self.params {
            let name = p.name.trim();
            let field = Field::Param(name.to_string());
            let valid_name = name.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
                && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
            if !valid_name {
                return Err((
                    field,
                    format!("`{name}` is not a name: a letter, then letters, digits or _"),
                ));
            }
            if c.param.contains_key(name) {
                return Err((field, format!("`{name}` is declared twice")));
            }
            let bound = |text: &str, which: &str| -> Result<Option<f64>, (Field, String)> {
                let t = text.trim();
                if t.is_empty() {
                    return Ok(None);
                }
                t.parse::<f64>().map(Some).map_err(|_| {
                    (
                        Field::Param(name.to_string()),
                        format!("{which} of `{name}`: `{t}` is not a number"),
                    )
                })
            };
            let values: Result<Vec<f64>, _> = p
                .value
                .split(',')
                .map(|s| s.trim().parse::<f64>())
                .collect();
            let values = values.map_err(|_| {
                (
                    Field::Param(name.to_string()),
                    format!(
                        "the value of `{name}`: `{}` is not a number or a list `a, b, …`",
                        p.value.trim()
                    ),
                )
            })?;
            let value = match values.as_slice() {
                [one] => ParamValue::Number(*one),
                _ => ParamValue::List(values),
            };
            let unit = p.unit.trim();
            c.param.insert(
                name.to_string(),
                UserParam {
                    value,
                    min: bound(&p.min, "min")?,
                    max: bound(&p.max, "max")?,
                    unit: (!unit.is_empty()).then(|| unit.to_string()),
                },
            );
        }
        Ok(c)
    }
}

/// The field a build error of the law is in.
fn field_of(e: &ConfigError) -> (Field, String) {
    match e {
        ConfigError::Invalid { key, message } => {
            let field = match key.as_str() {
                "controller.tau" => Field::Tau,
                "controller.v" => Field::V,
                k => match k.strip_prefix("controller.param.") {
                    Some(name) => Field::Param(name.to_string()),
                    None => Field::Other,
                },
            };
            (field, message.clone())
        }
        other => (Field::Other, other.to_string()),
    }
}

impl LawEditorUi {
    /// Loads the running law into the draft when it changed elsewhere (a slider, a preset, a
    /// switch) and the draft holds no error the user is mending.
    fn follow(&mut self, running: &ControllerConfig) {
        if running.kind != ControllerKind::Custom || self.shown.as_ref() == Some(running) {
            return;
        }
        if self.error.is_none() || self.shown.is_none() {
            self.draft = Draft::of(running);
            self.shown = Some(running.clone());
            self.error = None;
        }
    }

    /// Compiles the draft against the running arm: the retune to ask for, or the error kept.
    fn compile(&mut self, runner: &Runner) -> Option<ControllerConfig> {
        let config = match self.draft.config() {
            Ok(c) => c,
            Err(e) => {
                self.error = Some(e);
                return None;
            }
        };
        match runner.session.check_controller(&config) {
            Ok(_) => {
                self.error = None;
                self.shown = Some(config.clone());
                Some(config)
            }
            Err(e) => {
                self.error = Some(field_of(&e));
                None
            }
        }
    }

    /// Turns the running law into text (or says why it has none) and runs it.
    fn as_text(&mut self, runner: &Runner) -> Option<ControllerConfig> {
        match runner.session.controller_as_text() {
            Ok(config) => {
                self.no_text = None;
                self.draft = Draft::of(&config);
                self.error = None;
                self.shown = Some(config.clone());
                Some(config)
            }
            Err(why) => {
                self.no_text = Some(why);
                None
            }
        }
    }

    fn error_ui(&self, ui: &mut Ui, field: &Field) {
        if let Some((f, message)) = &self.error {
            if f == field {
                ui.label(
                    RichText::new(format!("{message} — the last valid law keeps running"))
                        .color(ui.visuals().error_fg_color),
                );
            }
        }
    }

    /// The window's contents; what it asks of the app.
    pub fn ui(&mut self, ui: &mut Ui, runner: &Runner) -> Option<ControllerConfig> {
        let running = &runner.scenario().controller;
        self.follow(running);
        let mut action = None;
        if std::mem::take(&mut self.as_text_asked) && running.kind != ControllerKind::Custom {
            return self.as_text(runner);
        }
        if running.kind != ControllerKind::Custom {
            ui.label(format!(
                "The run's law is built in: {}.",
                running.kind.label()
            ));
            ui.horizontal_wrapped(|ui| {
                if ui
                    .button("Edit as text")
                    .on_hover_text("the running law, gains as they are, written in the law language (the same run)")
                    .clicked()
                {
                    action = self.as_text(runner);
                }
                if ui
                    .button("Start from PD + gravity")
                    .on_hover_text("-kp*e - kv*de + g, with its energy function as V")
                    .clicked()
                {
                    let starter = brazo_sim::control::custom_starter();
                    self.draft = Draft::of(&starter);
                    action = self.compile(runner);
                }
            });
            if let Some(why) = &self.no_text {
                ui.label(RichText::new(why).color(ui.visuals().warn_fg_color));
            }
            return action;
        }
        let mut changed = false;
        changed |= code_field(ui, "τ = (one entry a joint)", &mut self.draft.tau, 4);
        self.error_ui(ui, &Field::Tau);
        changed |= code_field(
            ui,
            "V = (optional Lyapunov candidate; V̇ is computed)",
            &mut self.draft.v,
            2,
        );
        self.error_ui(ui, &Field::V);
        ui.label(RichText::new("Parameters (a slider each in the side panel)").strong());
        changed |= self.params_ui(ui);
        self.error_ui(ui, &Field::Other);
        if self.error.is_some() && ui.button("Back to the running law").clicked() {
            self.error = None;
            self.shown = None;
            self.follow(running);
        }
        if changed {
            action = self.compile(runner);
        }
        egui::CollapsingHeader::new("The law language")
            .default_open(false)
            .show(ui, |ui| {
                ui.label(LANGUAGE_HELP);
            });
        action
    }

    /// The parameters' table; whether any entry changed.
    fn params_ui(&mut self, ui: &mut Ui) -> bool {
        let mut changed = false;
        let mut remove = None;
        egui::Grid::new("law params").striped(true).show(ui, |ui| {
            let headers: Vec<egui::Id> = ["name", "value (or a, b, …)", "min", "max", "unit"]
                .into_iter()
                .map(|h| ui.label(RichText::new(h).small()).id)
                .collect();
            ui.end_row();
            for (i, p) in self.draft.params.iter_mut().enumerate() {
                let fields = [
                    (&mut p.name, 60.0),
                    (&mut p.value, 120.0),
                    (&mut p.min, 60.0),
                    (&mut p.max, 60.0),
                    (&mut p.unit, 90.0),
                ];
                for ((text, width), header) in fields.into_iter().zip(&headers) {
                    // Sized, not desired: a grid cell would hold it to its header's width.
                    let height = ui.spacing().interact_size.y;
                    changed |= ui
                        .add_sized([width, height], TextEdit::singleline(text))
                        .labelled_by(*header)
                        .changed();
                }
                if ui.small_button("remove").clicked() {
                    remove = Some(i);
                }
                ui.end_row();
            }
        });
        for p in &self.draft.params {
            self.error_ui(ui, &Field::Param(p.name.trim().to_string()));
        }
        if let Some(i) = remove {
            self.draft.params.remove(i);
            changed = true;
        }
        if ui.button("+ parameter").clicked() {
            let taken = |n: &str| self.draft.params.iter().any(|p| p.name == n);
            let name = (1..)
                .map(|k| format!("p{k}"))
                .find(|n| !taken(n))
                .unwrap_or_default();
            self.draft.params.push(ParamDraft {
                name,
                value: "1".into(),
                min: "0".into(),
                max: "100".into(),
                unit: String::new(),
            });
            changed = true;
        }
        changed
    }
}

/// A text of the law under its title, in the code font; whether it changed.
fn code_field(ui: &mut Ui, title: &str, text: &mut String, rows: usize) -> bool {
    let label = ui.label(RichText::new(title).strong());
    ui.add(
        TextEdit::multiline(text)
            .code_editor()
            .desired_rows(rows)
            .desired_width(f32::INFINITY)
            .id_salt(title),
    )
    .labelled_by(label.id)
    .changed()
}

const LANGUAGE_HELP: &str = "Symbols: t; q, dq; the reference qr, dqr, ddqr; e = q − qr, \
de = dq − dqr; M, C (the matrix C(q, q̇)), g, h = C·dq + g; B (viscous friction); tau_max; n \
(joints); the parameters. q1, e2, … are entries (1-based), q[1] too; [a, b] is a vector.\n\
Operators: + − * / ^ and parentheses, element-wise with scalars broadcast; M * x is the \
matrix product. let name = expr; lines, # comments.\n\
Functions: sin cos tan asin acos atan atan2 sinh cosh tanh exp ln log10 sqrt abs sign min \
max clamp, sat(x, phi), dot, norm, transpose, inverse.";

/// The editor's window.
pub fn law_editor_window(
    ctx: &egui::Context,
    st: &mut LawEditorUi,
    runner: &Runner,
) -> Option<ControllerConfig> {
    let mut open = st.open;
    let mut action = None;
    egui::Window::new("Your own law")
        .open(&mut open)
        // Over the views, beside the side panel whose sliders it retunes.
        .default_pos([410.0, 40.0])
        .default_size([580.0, 520.0])
        .show(ctx, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| action = st.ui(ui, runner));
        });
    st.open = open;
    action
}
