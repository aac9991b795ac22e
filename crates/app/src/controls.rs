//! The side panel: scenario, robot, controller gains, initial conditions, reference,
//! integration, run controls and diagnostics.
//!
//! Every slider is drawn from the parameter's one declaration ([`brazo_sim::params`]): its range,
//! scale, unit and tooltip. Sliders never clamp what they show: a value is only written when the
//! user moves it. The panel emits typed [`Edit`]s; the [`Runner`] owns the scenario.

use brazo_sim::control::{ControllerConfig, ControllerKind};
use brazo_sim::params::{DefaultContext, ParamSet, ParamSpec, ParamValue, Reader, Shape};
use brazo_sim::scenario::{
    IntegratorKind, ReferenceKind, RobotConfig, RobotModel, TorqueLimit, DURATION, INITIAL_PARAMS,
    STEP,
};
use brazo_sim::{presets::PRESETS, Scenario, Session};
use egui::{ComboBox, RichText, Slider, Ui};

use crate::runner::{AtEnd, Edit, Runner, SPEED_RANGE};

mod sections;

pub use sections::fit_to_robot;
use sections::{
    controller_ui, initial_ui, integration_ui, perturbation_ui, reference_ui, scenario_ui,
};

/// The label prefix of a section whose key names repeat another section's (the
/// disturbance's `amplitude` beside the sine reference's, the two noise seeds).
fn section_prefix(section: &str) -> &'static str {
    match section {
        "disturbance" => "d_",
        "sensor_noise" => "noise_",
        _ => "",
    }
}

/// The label of a scalar or choice parameter.
fn scalar_label(section: &str, spec: &ParamSpec) -> String {
    let base = base_name(spec.key);
    match (section, base) {
        // The noise's standard deviations already say what they are.
        ("sensor_noise", b) if b != "seed" => b.to_string(),
        _ => format!("{}{base}", section_prefix(section)),
    }
}

/// The slider's label for joint `joint` (0-based) of a per-joint parameter.
fn joint_label(section: &str, spec: &ParamSpec, joint: usize) -> String {
    if section == "initial" {
        let base = if spec.key.starts_with("dq") {
            "dq"
        } else {
            "q"
        };
        return format!("{base}{}(0)", joint + 1);
    }
    let base = base_name(spec.key);
    let prefix = if section == "sensor_noise" {
        ""
    } else {
        section_prefix(section)
    };
    if base.ends_with(|c: char| c.is_ascii_digit()) {
        format!("{prefix}{base}_{}", joint + 1)
    } else {
        format!("{prefix}{base}{}", joint + 1)
    }
}

/// A key without its unit suffix (`q0_rad` → `q0`, `frequency_hz` → `frequency`).
fn base_name(key: &str) -> &str {
    for suffix in [
        "_rad_s", "_deg_s", "_rad", "_deg", "_hz", "_m", "_s", "_kg", "_pct", "_nm",
    ] {
        if let Some(b) = key.strip_suffix(suffix) {
            return b;
        }
    }
    key
}

/// A slider over a declared parameter, in the unit it is shown in (`scale` = shown per
/// canonical unit). Returns whether the user moved it. A value outside the declared range is
/// shown as it is (and marked), never clamped.
fn param_slider(
    ui: &mut Ui,
    label: &str,
    spec: &ParamSpec,
    unit: &str,
    scale: f64,
    value: &mut f64,
) -> bool {
    let r = spec.range;
    let log = spec.log_scale;
    let (lo, hi, smallest) = match spec.slider {
        Some((a, b, smallest)) => (a * scale, b * scale, (smallest * scale).max(1e-300)),
        None => {
            let mut lo = r.min * scale;
            let hi = r.max * scale;
            if log && lo <= 0.0 {
                // A log slider needs a positive start: a few decades below the top, or the value.
                lo = (hi * 1e-6).min(value.abs().max(f64::MIN_POSITIVE));
            }
            (lo, hi, lo.max(1e-12))
        }
    };
    let outside = !(value.is_finite()
        && *value >= (r.min * scale).min(lo)
        && *value <= (r.max * scale).max(hi));
    let suffix = if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    };
    let mut slider = Slider::new(value, lo..=hi)
        .text(label)
        .suffix(suffix)
        .logarithmic(log)
        .smallest_positive(smallest)
        .clamping(egui::SliderClamping::Never)
        .custom_formatter(|v, _| significant(v));
    if spec.whole {
        slider = slider.integer();
    }
    let response =
        ui.add(slider)
            .on_hover_text(format!("{} — range {}", spec.doc, spec.range.describe()));
    remember_rect(ui, label, response.rect);
    if outside {
        ui.label(
            RichText::new(format!(
                "{label} is outside the slider's range {}",
                r.describe()
            ))
            .small()
            .color(ui.visuals().warn_fg_color),
        );
    }
    response.changed() && value.is_finite()
}

/// A slider's number with up to 4 significant digits (no trailing zeros), scientific beyond
/// 1e-3..1e6.
pub fn significant(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    if !(1e-3..1e6).contains(&a) {
        return format!("{v:.3e}");
    }
    let decimals = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn rect_id(label: &str) -> egui::Id {
    egui::Id::unique(("brazo_widget_rect", label))
}

/// Remembers where a labelled widget was drawn this frame (browser tests find sliders so).
fn remember_rect(ui: &Ui, label: &str, rect: egui::Rect) {
    ui.ctx().data_mut(|d| d.insert_temp(rect_id(label), rect));
}

/// Where the widget labelled `label` was last drawn (points), if it was.
pub fn widget_rect(ctx: &egui::Context, label: &str) -> Option<egui::Rect> {
    ctx.data(|d| d.get_temp::<egui::Rect>(rect_id(label)))
}

/// The first numeric parameter of the controller and its first joint's value (the title shows
/// it), e.g. `("lambda1", 2.0)`.
pub fn first_gain(
    c: &ControllerConfig,
    context: &DefaultContext,
    n: usize,
) -> Option<(String, f64)> {
    let r = c.reader(context);
    c.kind.params().iter().find_map(|spec| match spec.shape {
        Shape::PerJoint => r
            .per_joint(spec.key, n)
            .ok()
            .and_then(|v| v.first().copied())
            .map(|v| (format!("{}1", spec.key), v)),
        Shape::Matrix => r
            .matrix(spec.key, n)
            .ok()
            .and_then(|m| m.first().and_then(|row| row.first()).copied())
            .map(|v| (format!("{}1", spec.key), v)),
        Shape::Scalar => r.scalar(spec.key).ok().map(|v| (spec.key.to_string(), v)),
        Shape::Pair | Shape::Choice(_) | Shape::Text | Shape::Triple | Shape::Words => None,
    })
}

/// State of the side panel kept between frames.
#[derive(Clone, Debug, Default)]
pub struct ControlsState {
    pub preset: Option<usize>,
    /// What the controller section asked of the law editor (the side panel passes it on).
    pub law_editor: LawEditorRequest,
}

/// A request of the controller section to the law editor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LawEditorRequest {
    #[default]
    None,
    /// Open its window.
    Open,
    /// Turn the running built-in law into its text, and open the window.
    AsText,
}

/// The whole side panel.
pub fn controls_ui(ui: &mut Ui, state: &mut ControlsState, runner: &mut Runner) {
    let mut edit: Option<Edit> = None;
    run_ui(ui, runner);
    ui.separator();
    diagnostics_ui(ui, runner);
    ui.separator();
    let preset_before = state.preset;
    let mut preset_chosen = false;
    egui::ScrollArea::vertical().show(ui, |ui| {
        scenario_ui(ui, state, runner, &mut edit);
        preset_chosen = state.preset != preset_before;
        ui.separator();
        controller_ui(ui, runner, &mut edit, &mut state.law_editor);
        ui.separator();
        egui::CollapsingHeader::new("Initial conditions")
            .default_open(true)
            .show(ui, |ui| initial_ui(ui, runner, &mut edit));
        egui::CollapsingHeader::new("Reference")
            .default_open(true)
            .show(ui, |ui| reference_ui(ui, runner, &mut edit));
        egui::CollapsingHeader::new("Integration and control")
            .default_open(true)
            .show(ui, |ui| integration_ui(ui, runner, &mut edit));
        let sc = runner.scenario();
        let active = |set: &ParamSet| if set.is_empty() { "" } else { " (set)" };
        let heads = [
            format!("Plant: simulated arm vs model{}", active(&sc.plant)),
            format!("Disturbance torque{}", active(&sc.disturbance)),
            format!("Sensor noise{}", active(&sc.sensor_noise)),
        ];
        for (i, head) in heads.into_iter().enumerate() {
            egui::CollapsingHeader::new(head)
                .id_salt(("perturbation", i))
                .default_open(false)
                .show(ui, |ui| perturbation_ui(ui, runner, i, &mut edit));
        }
    });
    if let Some(e) = edit {
        let replaces = matches!(e, Edit::Replace { .. });
        let accepted = runner.apply(e);
        if replaces && !preset_chosen && accepted {
            // The scenario is no longer the preset as shipped.
            state.preset = None;
        }
        if preset_chosen && !accepted {
            state.preset = preset_before;
        }
    }
}

fn run_ui(ui: &mut Ui, runner: &mut Runner) {
    ui.horizontal(|ui| {
        let label = if runner.running { "Pause" } else { "Play" };
        if ui.button(label).on_hover_text("Space").clicked() {
            play_pause(runner);
        }
        if ui
            .button("Step")
            .on_hover_text("Advance 10 ms of simulated time (S)")
            .clicked()
        {
            runner.running = false;
            runner.step_for(0.01);
        }
        if ui.button("Reset").on_hover_text("R").clicked() {
            runner.reset();
        }
        ComboBox::from_label("at the end")
            .selected_text(at_end_label(runner.at_end))
            .show_ui(ui, |ui| {
                for a in [AtEnd::Pause, AtEnd::Continue, AtEnd::Loop] {
                    ui.selectable_value(&mut runner.at_end, a, at_end_label(a));
                }
            });
    });
    let mut speed = runner.speed;
    if ui
        .add(
            Slider::new(&mut speed, SPEED_RANGE.0..=SPEED_RANGE.1)
                .logarithmic(true)
                .text("speed")
                .prefix("×"),
        )
        .changed()
        && speed.is_finite()
    {
        runner.speed = speed.clamp(SPEED_RANGE.0, SPEED_RANGE.1);
    }
    let s = &runner.stats;
    ui.label(format!(
        "t = {:.3} s of {:.3} s   steps/s = {:.0}   real-time ×{:.2}",
        runner.session.time_s(),
        runner.scenario().duration_s,
        s.steps_per_s,
        s.real_time_factor
    ));
    if runner.running && s.real_time_factor > 0.0 && s.real_time_factor < 0.9 * runner.speed {
        ui.label(RichText::new("(the simulation's share of each frame limits the speed)").small());
    }
    if !runner.running && runner.at_duration() && runner.error.is_none() {
        ui.label(RichText::new("Run complete: Play starts it again.").small());
    }
}

/// The keyboard shortcuts, as the help lists them.
pub const SHORTCUTS: [(&str, &str); 4] = [
    ("Space", "play / pause"),
    ("R", "reset to t = 0 (every run in compare mode)"),
    ("S", "step 10 ms of simulated time (paused)"),
    ("F1 or ?", "show / hide this help"),
];

/// What a key asked for this frame (none while a text field has the keyboard).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shortcut {
    PlayPause,
    Reset,
    Step,
    Help,
}

/// The shortcut pressed this frame, if any.
pub fn shortcut(ctx: &egui::Context) -> Option<Shortcut> {
    if ctx.egui_wants_keyboard_input() {
        return None;
    }
    ctx.input(|i| {
        let plain = !i.modifiers.ctrl && !i.modifiers.command && !i.modifiers.alt;
        if !plain {
            return None;
        }
        if i.key_pressed(egui::Key::Space) {
            Some(Shortcut::PlayPause)
        } else if i.key_pressed(egui::Key::R) {
            Some(Shortcut::Reset)
        } else if i.key_pressed(egui::Key::S) {
            Some(Shortcut::Step)
        } else if i.key_pressed(egui::Key::F1) || i.key_pressed(egui::Key::Questionmark) {
            Some(Shortcut::Help)
        } else {
            None
        }
    })
}

/// Play or pause, as the Play/Pause button does (a finished run starts again).
pub fn play_pause(runner: &mut Runner) {
    if !runner.running && runner.at_duration() && runner.at_end != AtEnd::Continue {
        runner.reset();
    }
    runner.running = !runner.running;
}

fn at_end_label(a: AtEnd) -> &'static str {
    match a {
        AtEnd::Pause => "pause",
        AtEnd::Continue => "continue",
        AtEnd::Loop => "loop",
    }
}

fn diagnostics_ui(ui: &mut Ui, runner: &mut Runner) {
    if let Some(e) = &runner.error {
        ui.label(
            RichText::new("Simulation stopped")
                .strong()
                .color(ui.visuals().error_fg_color),
        );
        ui.label(RichText::new(e).color(ui.visuals().error_fg_color));
        ui.label("Change the parameters, then press Reset.");
    }
    if let Some(e) = &runner.config_error {
        ui.label(
            RichText::new(format!("Rejected (the run goes on unchanged): {e}"))
                .color(ui.visuals().warn_fg_color),
        );
    }
    if let Some(n) = &runner.notice {
        ui.label(RichText::new(n).small());
    }
    for w in &runner.warnings {
        ui.label(RichText::new(format!("warning: {w}")).color(ui.visuals().warn_fg_color));
    }
    if let Some(st) = runner.session.stiffness() {
        ui.label(
            RichText::new(format!(
                "fastest pole ≈ {:.0} 1/s; RK4 stable for h ≤ {:.2e} s",
                st.fastest_pole_per_s,
                st.max_rk4_step_s()
            ))
            .small(),
        );
    }
}

/// Edits the parameters of one section (`specs` against `set`) with one widget per
/// declaration; returns whether anything was moved. `skip` names keys drawn elsewhere.
fn params_ui(
    ui: &mut Ui,
    section: &str,
    specs: &'static [ParamSpec],
    set: &mut ParamSet,
    n: usize,
    context: &DefaultContext,
    skip: &[&str],
) -> bool {
    let mut changed = false;
    // An arm of many joints: its per-joint sliders grouped under one header a joint.
    let grouped = n > GROUP_JOINTS_ABOVE;
    let mut deferred: Vec<Deferred> = Vec::new();
    for spec in specs {
        if skip.contains(&spec.key) {
            continue;
        }
        let reader = Reader {
            section,
            specs,
            set,
            context,
        };
        // Angles are shown in degrees, written under the degree spelling.
        let (key, unit, scale) = match spec.alt {
            Some(a) if a.unit.starts_with('°') => (a.key, a.unit, 1.0 / a.scale),
            _ => (spec.key, spec.unit, 1.0),
        };
        let written = match spec.shape {
            Shape::Choice(choices) => {
                let Ok(current) = reader.word(spec.key).map(str::to_string) else {
                    continue;
                };
                let mut v = current.clone();
                ComboBox::from_label(scalar_label(section, spec))
                    .selected_text(&v)
                    .show_ui(ui, |ui| {
                        for c in choices {
                            ui.selectable_value(&mut v, (*c).to_string(), *c);
                        }
                    })
                    .response
                    .on_hover_text(spec.doc);
                (v != current).then_some(ParamValue::Word(v))
            }
            Shape::Scalar => match reader.scalar(spec.key) {
                Ok(v) => {
                    let mut shown = v * scale;
                    param_slider(
                        ui,
                        &scalar_label(section, spec),
                        spec,
                        unit,
                        scale,
                        &mut shown,
                    )
                    .then_some(ParamValue::Number(shown))
                }
                Err(_) => None,
            },
            Shape::Pair => match reader.pair(spec.key) {
                Ok(p) => {
                    let mut p = p.map(|x| x * scale);
                    let base = base_name(spec.key);
                    let a = param_slider(ui, &format!("{base} x"), spec, unit, scale, &mut p[0]);
                    let b = param_slider(ui, &format!("{base} y"), spec, unit, scale, &mut p[1]);
                    (a || b).then(|| ParamValue::List(p.to_vec()))
                }
                Err(_) => None,
            },
            Shape::PerJoint => {
                let Ok(values) = reader.per_joint(spec.key, n) else {
                    continue;
                };
                if values.is_empty() {
                    continue;
                }
                let mut shown: Vec<f64> = values.iter().map(|v| v * scale).collect();
                if grouped {
                    deferred.push(Deferred {
                        spec,
                        key,
                        unit,
                        scale,
                        values: shown,
                    });
                    continue;
                }
                let mut any = false;
                for (j, v) in shown.iter_mut().enumerate() {
                    any |= param_slider(ui, &joint_label(section, spec, j), spec, unit, scale, v);
                }
                any.then_some(ParamValue::List(shown))
            }
            Shape::Matrix => matrix_ui(ui, spec, &reader, n),
            // The file, the gravity and the locked joints of an arm read from URDF are the
            // scenario's, shown as written (the file is read with the scenario).
            Shape::Text | Shape::Triple | Shape::Words => {
                if let Some(v) = set.get(spec.key) {
                    ui.label(format!("{} = {}", spec.key, written_text(v)))
                        .on_hover_text(spec.doc);
                }
                None
            }
        };
        if let Some(v) = written {
            write(set, spec, key, v);
            changed = true;
        }
    }
    for (d, v) in per_joint_groups_ui(ui, section, deferred, n) {
        write(set, d.spec, d.key, v);
        changed = true;
    }
    changed
}

/// Above this many joints the per-joint sliders come grouped by joint.
const GROUP_JOINTS_ABOVE: usize = 3;

/// A per-joint parameter whose sliders are drawn under the joints' headers.
struct Deferred {
    spec: &'static ParamSpec,
    key: &'static str,
    unit: &'static str,
    scale: f64,
    /// As shown (scaled).
    values: Vec<f64>,
}

/// Writes `v` under `key` (the spelling shown), replacing the spec's key and its alternative.
fn write(set: &mut ParamSet, spec: &ParamSpec, key: &str, v: ParamValue) {
    set.remove(spec.key);
    if let Some(a) = spec.alt {
        set.remove(a.key);
    }
    set.insert(key.to_string(), v);
}

/// One collapsing header a joint ("joint 1" open, the others closed), each holding that
/// joint's slider of every deferred parameter; returns the parameters changed, with their lists.
fn per_joint_groups_ui(
    ui: &mut Ui,
    section: &str,
    mut deferred: Vec<Deferred>,
    n: usize,
) -> Vec<(Deferred, ParamValue)> {
    if deferred.is_empty() {
        return Vec::new();
    }
    let mut touched = vec![false; deferred.len()];
    for j in 0..n {
        egui::CollapsingHeader::new(format!("Joint {}", j + 1))
            .id_salt((section, "joint", j))
            .default_open(j == 0)
            .show(ui, |ui| {
                for (d, t) in deferred.iter_mut().zip(touched.iter_mut()) {
                    let label = joint_label(section, d.spec, j);
                    *t |= param_slider(ui, &label, d.spec, d.unit, d.scale, &mut d.values[j]);
                }
            });
    }
    deferred
        .into_iter()
        .zip(touched)
        .filter(|(_, t)| *t)
        .map(|(d, _)| {
            let v = ParamValue::List(d.values.clone());
            (d, v)
        })
        .collect()
}

/// A gain matrix: one slider per diagonal entry; off-diagonal entries are kept as loaded.
fn matrix_ui(ui: &mut Ui, spec: &ParamSpec, reader: &Reader<'_>, n: usize) -> Option<ParamValue> {
    let mut m = reader.matrix(spec.key, n).ok()?;
    let mut changed = false;
    for i in 0..n {
        changed |= param_slider(
            ui,
            &format!("{}{}", spec.key, i + 1),
            spec,
            spec.unit,
            1.0,
            &mut m[i][i],
        );
    }
    let diagonal = (0..n).all(|i| (0..n).all(|j| i == j || m[i][j] == 0.0));
    if !diagonal {
        ui.label(RichText::new("α has off-diagonal entries (kept as loaded)").small());
    }
    changed.then(|| {
        if diagonal {
            ParamValue::List((0..n).map(|i| m[i][i]).collect())
        } else {
            ParamValue::Matrix(m)
        }
    })
}

/// A value as the scenario file writes it.
fn written_text(v: &ParamValue) -> String {
    match v {
        ParamValue::Number(x) => x.to_string(),
        ParamValue::List(l) => format!("{l:?}"),
        ParamValue::Matrix(m) => format!("{m:?}"),
        ParamValue::Word(w) => format!("\"{w}\""),
        ParamValue::Words(w) => format!("{w:?}"),
    }
}
