//! The side panel's scenario sections: the scenario and robot, the controller and its gains,
//! the plant's perturbations, the initial state, the reference and the integration. Each
//! section emits at most one [`Edit`] a frame.

use super::*;

pub(super) fn scenario_ui(
    ui: &mut Ui,
    state: &mut ControlsState,
    runner: &mut Runner,
    edit: &mut Option<Edit>,
) {
    let current = state
        .preset
        .and_then(|i| PRESETS.get(i))
        .map_or("(custom)", |p| p.0);
    ComboBox::from_label("preset")
        .selected_text(current)
        .width(220.0)
        .show_ui(ui, |ui| {
            for (i, (name, toml)) in PRESETS.iter().enumerate() {
                if ui
                    .selectable_label(state.preset == Some(i), *name)
                    .clicked()
                {
                    match brazo_sim::load(toml) {
                        Ok(loaded) => {
                            state.preset = Some(i);
                            *edit = Some(Edit::Replace {
                                scenario: Box::new(loaded.scenario),
                                note: None,
                            });
                        }
                        Err(e) => runner.config_error = Some(format!("{name}: {e}")),
                    }
                }
            }
        });
    ui.label(RichText::new(&runner.scenario().name).small());
    let model = runner.scenario().robot.model;
    let mut new_model = model;
    ComboBox::from_label("robot")
        .selected_text(model.key())
        .show_ui(ui, |ui| {
            for m in RobotModel::ALL {
                ui.selectable_value(&mut new_model, m, m.key());
            }
        });
    // Seed 000's printed Coriolis matrix as a choice (planar2 only; a change restarts the run).
    const CORIOLIS: &[ParamSpec] = &[brazo_sim::scenario::CORIOLIS_CHOICE];
    if model == RobotModel::Planar2 && new_model == model {
        let mut s = runner.scenario().clone();
        let context = runner.session.default_context();
        let n = s.dof();
        if params_ui(ui, "robot", CORIOLIS, &mut s.robot.params, n, &context, &[]) {
            state.preset = None;
            *edit = Some(Edit::Replace {
                scenario: Box::new(s),
                note: None,
            });
        }
    }
    if new_model != model {
        let (scenario, notes) = fit_to_robot(runner.scenario(), new_model);
        state.preset = None;
        *edit = Some(Edit::Replace {
            scenario: Box::new(scenario),
            note: (!notes.is_empty()).then(|| notes.join(" ")),
        });
    }
}

/// Resizes every per-joint list of a parameter set from `from` to `to` joints (repeating the
/// last value) and a gain matrix to its resized diagonal.
fn resize_set(set: &mut ParamSet, from: usize, to: usize) {
    for v in set.values_mut() {
        match v {
            ParamValue::List(l) if l.len() == from && from != to => {
                let last = l.last().copied().unwrap_or(0.0);
                l.resize(to, last);
            }
            ParamValue::Matrix(m) => {
                let d: Vec<f64> = (0..to)
                    .map(|i| m.get(i).and_then(|r| r.get(i)).copied().unwrap_or(0.3))
                    .collect();
                *v = ParamValue::List(d);
            }
            _ => {}
        }
    }
}

/// `scenario` moved to robot `model`: the overrides of the old model are dropped, per-joint
/// values resized, a reference the new arm cannot follow replaced, and what cannot be kept
/// reset to defaults. The result always builds; the notes say what changed.
pub fn fit_to_robot(scenario: &Scenario, model: RobotModel) -> (Scenario, Vec<String>) {
    let mut s = scenario.clone();
    let mut notes = Vec::new();
    // The app switches between the closed-form models; an arm read from a file keeps its
    // joints until its file is read.
    let (from, to) = (scenario.dof(), model.dof().unwrap_or(scenario.dof()));
    if !s.robot.params.is_empty() {
        notes.push(format!(
            "The overrides of {} were dropped ({}).",
            scenario.robot.model.key(),
            s.robot
                .params
                .keys()
                .cloned()
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    s.robot = RobotConfig::new(model);
    resize_set(&mut s.initial, from, to);
    resize_set(&mut s.reference.params, from, to);
    resize_set(&mut s.controller.params, from, to);
    for p in s.controller.param.values_mut() {
        if let ParamValue::List(l) = &mut p.value {
            if l.len() == from && from != to {
                let last = l.last().copied().unwrap_or(0.0);
                l.resize(to, last);
            }
        }
    }
    if let TorqueLimit::Values(v) = &mut s.control.torque_limit_nm {
        if !v.is_empty() {
            let last = v.last().copied().unwrap_or(1.0);
            v.resize(to, last);
        }
    }
    if Session::new(&s).is_err() && s.reference.kind == ReferenceKind::TipCircle {
        let (r, _) = s.reference.converted(ReferenceKind::Setpoint);
        s.reference = r;
        notes.push(format!(
            "{} cannot follow a tip circle: the reference is now a setpoint.",
            model.key()
        ));
    }
    if let Err(e) = Session::new(&s) {
        if s.controller.kind == ControllerKind::Custom {
            s.controller = brazo_sim::control::custom_starter();
            notes.push(format!(
                "Your law was replaced by the PD + gravity text ({e})."
            ));
        } else {
            s.controller = ControllerConfig::new(s.controller.kind);
            notes.push(format!(
                "The controller's gains were reset to their defaults ({e})."
            ));
        }
    }
    if let Err(e) = Session::new(&s) {
        s.reference = brazo_sim::scenario::ReferenceConfig::new(ReferenceKind::Setpoint);
        s.initial = ParamSet::new();
        notes.push(format!("The reference and initial state were reset ({e})."));
    }
    (s, notes)
}

/// The sliders of the parameters a law written as text declares: one a value (one a joint for
/// a list), over `[min, max]` as declared (a declared bound is a hard one: the law refuses a
/// value outside it), logarithmic when `max/min ≥ 100`; whether any moved.
fn declared_params_ui(ui: &mut Ui, c: &mut ControllerConfig) -> bool {
    let mut changed = false;
    for (name, p) in c.param.iter_mut() {
        let values: Vec<f64> = match &p.value {
            ParamValue::Number(v) => vec![*v],
            ParamValue::List(l) => l.clone(),
            _ => continue,
        };
        let top = values.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let lo = p.min.unwrap_or(if values.iter().any(|v| *v < 0.0) {
            -10.0 * top
        } else {
            0.0
        });
        let hi = p.max.unwrap_or((10.0 * top).max(lo + 1.0));
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            continue;
        }
        let log = lo >= 0.0 && (lo == 0.0 || hi / lo >= 100.0);
        let unit = p.unit.as_deref().map_or(String::new(), |u| format!(" {u}"));
        let mut shown = values.clone();
        let mut any = false;
        for (j, v) in shown.iter_mut().enumerate() {
            let label = if values.len() == 1 {
                name.clone()
            } else {
                format!("{name}[{}]", j + 1)
            };
            let response = ui
                .add(
                    Slider::new(v, lo..=hi)
                        .text(&label)
                        .suffix(&unit)
                        .logarithmic(log)
                        .smallest_positive((hi * 1e-6).max(1e-12))
                        .clamping(egui::SliderClamping::Always)
                        .custom_formatter(|v, _| significant(v)),
                )
                .on_hover_text(format!(
                    "declared under [controller.param.{name}]: {lo} to {hi}{unit}"
                ));
            remember_rect(ui, &label, response.rect);
            any |= response.changed();
        }
        if any {
            p.value = match shown.as_slice() {
                [one] => ParamValue::Number(*one),
                l => ParamValue::List(l.to_vec()),
            };
            changed = true;
        }
    }
    changed
}

pub(super) fn controller_ui(
    ui: &mut Ui,
    runner: &mut Runner,
    edit: &mut Option<Edit>,
    editor: &mut LawEditorRequest,
) {
    let context = runner.session.default_context();
    let n = runner.session.dof();
    let current = runner.scenario().controller.clone();
    let mut kind = current.kind;
    ui.label(RichText::new("Controller (live: no reset)").strong());
    ComboBox::from_label("controller")
        .selected_text(kind.label())
        .width(200.0)
        .show_ui(ui, |ui| {
            for k in ControllerKind::ALL {
                ui.selectable_value(&mut kind, k, k.label());
            }
        });
    if kind != current.kind {
        // Keep what the new law declares too (α between the Lyapunov laws).
        let mut c = ControllerConfig::new(kind);
        for (k, v) in &current.params {
            if brazo_sim::params::find(kind.params(), k).is_some() {
                c.params.insert(k.clone(), v.clone());
            }
        }
        if kind == ControllerKind::Custom {
            c = brazo_sim::control::custom_starter();
        }
        *edit = Some(Edit::Retune(c));
        return;
    }
    let mut c = current.clone();
    // A law with two groups of parameters that exclude each other shows one at a time.
    let alternatives = kind.spec().alternatives;
    let explicit = c.explicit_gains();
    let skip: &[&str] = match alternatives {
        Some(a) if explicit => a.default,
        Some(a) => a.other,
        None => &[],
    };
    let mut changed = params_ui(
        ui,
        "controller",
        kind.params(),
        &mut c.params,
        n,
        &context,
        skip,
    );
    if kind == ControllerKind::Custom {
        changed |= declared_params_ui(ui, &mut c);
        if ui
            .button("Edit the law's text…")
            .on_hover_text("τ, V and the parameters in the law editor")
            .clicked()
        {
            *editor = LawEditorRequest::Open;
        }
    } else if ui
        .small_button("Edit as text…")
        .on_hover_text("this law, gains as they are, written in the law language (the law editor)")
        .clicked()
    {
        *editor = LawEditorRequest::AsText;
    }
    if let Some(a) = alternatives {
        let mut on = explicit;
        if ui.checkbox(&mut on, a.switch_label).changed() {
            for key in a.default.iter().chain(a.other) {
                c.params.remove(*key);
            }
            if on && kind == ControllerKind::BoundedFamily {
                // Start from the gains rule (30) gives now, so the law does not jump.
                if let Ok((kp, kv)) = current.rule30_gains(&context.torque_limits_nm) {
                    c.set("kp_hat", kp).set("kv_hat", kv);
                }
            }
            changed = true;
        }
    }
    let limits = runner.session.robot_torque_limits();
    let mut limits_on = runner.scenario().control.torque_limit_nm.is_limited();
    if ui
        .checkbox(&mut limits_on, format!("torque limits {limits:.2?} N·m"))
        .changed()
    {
        *edit = Some(Edit::TorqueLimit(if limits_on {
            TorqueLimit::Named("robot".into())
        } else {
            TorqueLimit::Values(Vec::new())
        }));
    }
    if changed {
        *edit = Some(Edit::Retune(c));
    }
}

/// `[plant]` (0), `[disturbance]` (1) or `[sensor_noise]` (2): one slider per declaration;
/// a change restarts the run (a different plant is a different experiment).
pub(super) fn perturbation_ui(ui: &mut Ui, runner: &Runner, which: usize, edit: &mut Option<Edit>) {
    use brazo_sim::perturb::{DISTURBANCE_PARAMS, PLANT_PARAMS, SENSOR_NOISE_PARAMS};
    let n = runner.scenario().dof();
    let context = runner.session.default_context();
    let mut s = runner.scenario().clone();
    let (section, specs, set, note) = match which {
        0 => (
            "plant",
            PLANT_PARAMS,
            &mut s.plant,
            "The controller keeps its model; the simulated arm carries the payload and errors.",
        ),
        1 => (
            "disturbance",
            DISTURBANCE_PARAMS,
            &mut s.disturbance,
            "External torque d(t) on the joints: a step, a sine, or Gaussian noise (σ = amplitude).",
        ),
        _ => (
            "sensor_noise",
            SENSOR_NOISE_PARAMS,
            &mut s.sensor_noise,
            "The controller sees q and dq/dt with Gaussian noise; the same seed, the same noise.",
        ),
    };
    ui.label(RichText::new(note).small().weak());
    let changed = params_ui(ui, section, specs, set, n, &context, &[]);
    let clear = !set.is_empty() && ui.button("Clear").clicked();
    if clear {
        set.clear();
    }
    if changed || clear {
        *edit = Some(Edit::Replace {
            scenario: Box::new(s),
            note: None,
        });
    }
}

pub(super) fn initial_ui(ui: &mut Ui, runner: &Runner, edit: &mut Option<Edit>) {
    let n = runner.scenario().dof();
    let context = runner.session.default_context();
    let mut s = runner.scenario().clone();
    if params_ui(
        ui,
        "initial",
        INITIAL_PARAMS,
        &mut s.initial,
        n,
        &context,
        &[],
    ) {
        *edit = Some(Edit::Replace {
            scenario: Box::new(s),
            note: None,
        });
    }
}

pub(super) fn reference_ui(ui: &mut Ui, runner: &Runner, edit: &mut Option<Edit>) {
    let n = runner.scenario().dof();
    let context = runner.session.default_context();
    let mut s = runner.scenario().clone();
    let mut kind = s.reference.kind;
    let two_link = context.two_link.is_some();
    ComboBox::from_label("reference")
        .selected_text(kind.key())
        .show_ui(ui, |ui| {
            for k in ReferenceKind::ALL {
                // A tip circle is offered only to arms that can follow one.
                if k != ReferenceKind::TipCircle || two_link {
                    ui.selectable_value(&mut kind, k, k.key());
                }
            }
        });
    if kind != s.reference.kind {
        let (r, dropped) = s.reference.converted(kind);
        s.reference = r;
        let mut note = (!dropped.is_empty())
            .then(|| format!("Dropped for {}: {}.", kind.key(), dropped.join(", ")));
        if let Err(e) = Session::new(&s) {
            s.reference = brazo_sim::scenario::ReferenceConfig::new(kind);
            note = Some(format!(
                "The kept values did not fit {} ({e}); it starts from its defaults.",
                kind.key()
            ));
        }
        *edit = Some(Edit::Replace {
            scenario: Box::new(s),
            note,
        });
        return;
    }
    let specs = kind.params();
    if params_ui(
        ui,
        "reference",
        specs,
        &mut s.reference.params,
        n,
        &context,
        &[],
    ) {
        *edit = Some(Edit::Replace {
            scenario: Box::new(s),
            note: None,
        });
    }
}

pub(super) fn integration_ui(ui: &mut Ui, runner: &Runner, edit: &mut Option<Edit>) {
    let mut s = runner.scenario().clone();
    let mut changed = false;
    let mut note = None;
    let mut kind = s.integrator.kind;
    ComboBox::from_label("integrator")
        .selected_text(match kind {
            IntegratorKind::Rk4 => "rk4",
            IntegratorKind::Dopri5 => "dopri5",
        })
        .show_ui(ui, |ui| {
            ui.selectable_value(&mut kind, IntegratorKind::Rk4, "rk4");
            ui.selectable_value(&mut kind, IntegratorKind::Dopri5, "dopri5");
        });
    if kind != s.integrator.kind {
        s.integrator.kind = kind;
        if kind == IntegratorKind::Rk4 {
            s.integrator.rtol = None;
            s.integrator.atol = None;
        }
        changed = true;
    }
    let period_steps = s.control_period_steps();
    let mut h = s.integrator.step_s;
    if param_slider(ui, "step h", &STEP, "s", 1.0, &mut h) {
        s.integrator.step_s = h;
        if period_steps > 0 {
            // Keep Ts where it was, as the nearest whole multiple of the new step.
            let ts = s.control.period_s;
            let m = (ts / h).round().max(1.0);
            s.control.period_s = m * h;
            if (s.control.period_s - ts).abs() > 1e-12 * ts {
                note = Some(format!(
                    "Ts moved from {ts:.3e} s to {:.3e} s = {m} × h (it must be a whole multiple of h).",
                    s.control.period_s
                ));
            }
        }
        changed = true;
    }
    // Ts is chosen as a multiple of h: every position of this slider is a valid scenario.
    let mut m = period_steps as f64;
    let h_now = s.integrator.step_s;
    let max_m = (0.05 / h_now).floor().max(1.0).max(m);
    let response = ui
        .add(
            Slider::new(&mut m, 0.0..=max_m)
                .logarithmic(max_m > 100.0)
                .integer()
                .text("Ts / h (0 = continuous)")
                .custom_formatter(move |v, _| {
                    if v < 0.5 {
                        "continuous".to_string()
                    } else {
                        format!("{v:.0}, Ts = {:.2e} s", v.round() * h_now)
                    }
                }),
        )
        .on_hover_text(brazo_sim::scenario::PERIOD.doc);
    remember_rect(ui, "Ts / h", response.rect);
    if response.changed() && m.is_finite() {
        s.control.period_s = m.round().max(0.0) * h_now;
        changed = true;
    }
    let mut d = s.duration_s;
    if param_slider(ui, "duration", &DURATION, "s", 1.0, &mut d) {
        s.duration_s = d;
        changed = true;
    }
    if changed {
        *edit = Some(Edit::Replace {
            scenario: Box::new(s),
            note,
        });
    }
}
