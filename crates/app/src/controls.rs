//! The side panel: scenario, robot, controller gains, initial conditions, reference,
//! integration, run controls and diagnostics.

use brazo_sim::control::{
    key_range, ControllerConfig, ControllerKind, GainMatrix, PerJoint, SwitchKind,
};
use brazo_sim::scenario::{IntegratorKind, ReferenceConfig, ReferenceKind, RobotModel};
use brazo_sim::{presets::PRESETS, Scenario};
use egui::{ComboBox, RichText, Slider, Ui};

use crate::runner::{Runner, SPEED_RANGE};

/// Unit of a controller key, as shown after its slider value.
pub fn key_unit(key: &str) -> &'static str {
    match key {
        "lambda" => " 1/s",
        "k" => " rad/s²",
        "phi" => " rad/s",
        "delta" => " N·m",
        "kp" | "kp_hat" => " N·m/rad",
        "kv" | "kv_hat" => " N·m·s/rad",
        "alpha" => " 1/s",
        _ => "",
    }
}

/// The controller's per-joint field named `key`.
fn per_joint_field<'a>(c: &'a mut ControllerConfig, key: &str) -> Option<&'a mut Option<PerJoint>> {
    Some(match key {
        "lambda" => &mut c.lambda,
        "k" => &mut c.k,
        "psi" => &mut c.psi,
        "delta" => &mut c.delta,
        "gamma" => &mut c.gamma,
        "kp_hat" => &mut c.kp_hat,
        "kv_hat" => &mut c.kv_hat,
        "kp" => &mut c.kp,
        "kv" => &mut c.kv,
        _ => return None,
    })
}

/// The first numeric gain of a filled configuration and its first joint's value (the title
/// shows it).
pub fn first_gain(c: &ControllerConfig, n: usize) -> Option<(String, f64)> {
    let mut c = c.clone();
    for key in c.kind.keys() {
        if *key == "alpha" {
            let v = match &c.alpha {
                Some(GainMatrix::Scalar(a)) => Some(*a),
                Some(GainMatrix::Diagonal(d)) => d.first().copied(),
                Some(GainMatrix::Full(m)) => m.first().and_then(|r| r.first()).copied(),
                None => None,
            };
            return v.map(|v| ("alpha1".to_string(), v));
        }
        if let Some(Some(p)) = per_joint_field(&mut c, key) {
            return p.values(n).first().map(|v| (format!("{key}1"), *v));
        }
    }
    None
}

/// A slider for one gain, its range and scale taken from the documented `key_range`.
fn gain_slider(ui: &mut Ui, label: &str, key: &str, value: &mut f64) -> bool {
    let (lo, hi, lo_inclusive) = key_range(key).unwrap_or((0.0, 1.0e3, true));
    let lo_eff = if lo_inclusive { lo } else { lo.max(1e-3) };
    let log = hi / lo_eff.max(1e-3) > 100.0;
    if !value.is_finite() {
        *value = lo_eff;
    }
    let slider = Slider::new(value, lo_eff..=hi)
        .text(label)
        .suffix(key_unit(key))
        .logarithmic(log)
        .smallest_positive(1e-3)
        .clamping(egui::SliderClamping::Always);
    let response = ui.add(slider);
    remember_rect(ui, label, response.rect);
    response.changed()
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

/// Outcome of the side panel for this frame.
#[derive(Default)]
pub struct ControlsOutput {
    /// A new scenario to run from t = 0.
    pub new_scenario: Option<Scenario>,
    /// A retuned controller to apply live.
    pub retune: Option<ControllerConfig>,
}

/// State of the side panel kept between frames.
#[derive(Clone, Debug, Default)]
pub struct ControlsState {
    pub preset: Option<usize>,
}

/// The whole side panel.
pub fn controls_ui(ui: &mut Ui, state: &mut ControlsState, runner: &mut Runner) {
    let mut out = ControlsOutput::default();
    run_ui(ui, runner);
    ui.separator();
    diagnostics_ui(ui, runner);
    ui.separator();
    egui::ScrollArea::vertical().show(ui, |ui| {
        scenario_ui(ui, state, runner, &mut out);
        ui.separator();
        controller_ui(ui, runner, &mut out);
        ui.separator();
        egui::CollapsingHeader::new("Initial conditions")
            .default_open(true)
            .show(ui, |ui| initial_ui(ui, runner, &mut out));
        egui::CollapsingHeader::new("Reference")
            .default_open(true)
            .show(ui, |ui| reference_ui(ui, runner, &mut out));
        egui::CollapsingHeader::new("Integration and control")
            .default_open(true)
            .show(ui, |ui| integration_ui(ui, runner, &mut out));
    });
    if let Some(c) = out.retune {
        runner.retune(&c);
    }
    if let Some(s) = out.new_scenario {
        runner.apply_scenario(s);
    }
}

fn run_ui(ui: &mut Ui, runner: &mut Runner) {
    ui.horizontal(|ui| {
        let label = if runner.running { "Pause" } else { "Play" };
        if ui.button(label).clicked() {
            runner.running = !runner.running;
        }
        if ui
            .button("Step")
            .on_hover_text("Advance 10 ms of simulated time")
            .clicked()
        {
            runner.running = false;
            runner.step_for(0.01);
        }
        if ui.button("Reset").clicked() {
            runner.reset();
        }
    });
    ui.add(
        Slider::new(&mut runner.speed, SPEED_RANGE.0..=SPEED_RANGE.1)
            .logarithmic(true)
            .text("speed")
            .prefix("×"),
    );
    let s = &runner.stats;
    ui.label(format!(
        "t = {:.3} s   steps/s = {:.0}   real-time ×{:.2}",
        runner.session.time_s(),
        s.steps_per_s,
        s.real_time_factor
    ));
    if runner.running && s.real_time_factor > 0.0 && s.real_time_factor < 0.9 * runner.speed {
        ui.label(RichText::new("(the frame budget limits the speed)").small());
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
        ui.label(RichText::new(format!("Rejected: {e}")).color(ui.visuals().warn_fg_color));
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

fn resize(v: &mut Option<Vec<f64>>, n: usize, fill: f64) {
    if let Some(v) = v {
        v.resize(n, fill);
    }
}

fn resize_per_joint(p: &mut Option<PerJoint>, n: usize) {
    if let Some(PerJoint::Each(v)) = p {
        let last = v.last().copied().unwrap_or(1.0);
        v.resize(n, last);
    }
}

fn scenario_ui(
    ui: &mut Ui,
    state: &mut ControlsState,
    runner: &mut Runner,
    out: &mut ControlsOutput,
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
                    match Scenario::from_toml_str(toml) {
                        Ok(s) => {
                            state.preset = Some(i);
                            out.new_scenario = Some(s);
                        }
                        Err(e) => runner.config_error = Some(format!("{name}: {e}")),
                    }
                }
            }
        });
    ui.label(RichText::new(&runner.scenario.name).small());
    let model = runner.scenario.robot.model;
    let mut new_model = model;
    ComboBox::from_label("robot")
        .selected_text(model.key())
        .show_ui(ui, |ui| {
            for m in RobotModel::ALL {
                ui.selectable_value(&mut new_model, m, m.key());
            }
        });
    if new_model != model {
        let mut s = runner.scenario.clone();
        let n = new_model.dof();
        s.robot.model = new_model;
        s.robot.torque_limit_nm = None;
        s.robot.friction_nm_s_rad = None;
        resize(&mut s.initial.q_deg, n, 0.0);
        resize(&mut s.initial.q_rad, n, 0.0);
        resize(&mut s.initial.dq_deg_s, n, 0.0);
        resize(&mut s.initial.dq_rad_s, n, 0.0);
        let r = &mut s.reference;
        for v in [
            &mut r.q0_deg,
            &mut r.q0_rad,
            &mut r.rate_rad_s,
            &mut r.rate_deg_s,
            &mut r.amplitude_deg,
            &mut r.amplitude_rad,
            &mut r.frequency_hz,
            &mut r.phase_rad,
        ] {
            resize(v, n, 0.0);
        }
        if n != 2 && r.kind == ReferenceKind::TipCircle {
            *r = reference_of_kind(r, ReferenceKind::Sine);
        }
        let c = &mut s.controller;
        for key in [
            "lambda", "k", "psi", "delta", "gamma", "kp_hat", "kv_hat", "kp", "kv",
        ] {
            if let Some(p) = per_joint_field(c, key) {
                resize_per_joint(p, n);
            }
        }
        if let Some(GainMatrix::Diagonal(d)) = &mut c.alpha {
            let last = d.last().copied().unwrap_or(0.3);
            d.resize(n, last);
        }
        if let Some(GainMatrix::Full(m)) = &c.alpha {
            let d: Vec<f64> = (0..n)
                .map(|i| m.get(i).and_then(|r| r.get(i)).copied().unwrap_or(0.3))
                .collect();
            c.alpha = Some(GainMatrix::Diagonal(d));
        }
        if let brazo_sim::scenario::TorqueLimit::Values(v) = &mut s.control.torque_limit_nm {
            if !v.is_empty() {
                let last = v.last().copied().unwrap_or(1.0);
                v.resize(n, last);
            }
        }
        state.preset = None;
        out.new_scenario = Some(s);
    }
}

fn controller_ui(ui: &mut Ui, runner: &mut Runner, out: &mut ControlsOutput) {
    let limits = runner.session.robot_torque_limits();
    let n = runner.session.dof();
    let current = runner.scenario.controller.clone();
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
        out.retune = Some(ControllerConfig::new(kind).filled(&limits));
        return;
    }
    let mut c = current.filled(&limits);
    let mut changed = false;
    for key in kind.keys() {
        match *key {
            "alpha" => changed |= alpha_ui(ui, &mut c.alpha, n),
            "variant" => {
                let mut v = c.variant.unwrap_or_default();
                let before = v;
                ComboBox::from_label("variant")
                    .selected_text(format!("{v:?}").to_lowercase())
                    .show_ui(ui, |ui| {
                        for o in [
                            brazo_sim::control::LogCoshVariant::Printed,
                            brazo_sim::control::LogCoshVariant::Gradient,
                        ] {
                            ui.selectable_value(&mut v, o, format!("{o:?}").to_lowercase());
                        }
                    });
                if v != before {
                    c.variant = Some(v);
                    changed = true;
                }
            }
            "switch" => {
                let mut v = c.switch.unwrap_or_default();
                let before = v;
                ComboBox::from_label("switch")
                    .selected_text(format!("{v:?}").to_lowercase())
                    .show_ui(ui, |ui| {
                        for o in [SwitchKind::Sign, SwitchKind::Sat, SwitchKind::Tanh] {
                            ui.selectable_value(&mut v, o, format!("{o:?}").to_lowercase());
                        }
                    });
                if v != before {
                    c.switch = Some(v);
                    changed = true;
                }
            }
            "shape" => {
                let mut v = c.shape.unwrap_or_default();
                let before = v;
                ComboBox::from_label("shape")
                    .selected_text(format!("{v:?}").to_lowercase())
                    .show_ui(ui, |ui| {
                        for o in [
                            brazo_sim::control::GainShape::Tanh,
                            brazo_sim::control::GainShape::Atan,
                            brazo_sim::control::GainShape::Algebraic,
                        ] {
                            ui.selectable_value(&mut v, o, format!("{o:?}").to_lowercase());
                        }
                    });
                if v != before {
                    c.shape = Some(v);
                    changed = true;
                }
            }
            "phi" | "epsilon0" => {
                let slot = if *key == "phi" {
                    &mut c.phi
                } else {
                    &mut c.epsilon0
                };
                let mut v = slot.unwrap_or(0.0);
                if gain_slider(ui, key, key, &mut v) {
                    *slot = Some(v);
                    changed = true;
                }
            }
            "delta" | "gamma" if c.kp_hat.is_some() => {}
            "kp_hat" | "kv_hat" if c.kp_hat.is_none() => {}
            _ => {
                if let Some(field) = per_joint_field(&mut c, key) {
                    let mut values = field.as_ref().map_or_else(|| vec![1.0; n], |p| p.values(n));
                    let mut any = false;
                    for (j, v) in values.iter_mut().enumerate() {
                        any |= gain_slider(ui, &format!("{key}{}", j + 1), key, v);
                    }
                    if any {
                        *field = Some(PerJoint::Each(values));
                        changed = true;
                    }
                }
            }
        }
    }
    if kind == ControllerKind::BoundedFamily {
        let mut explicit = c.kp_hat.is_some();
        if ui
            .checkbox(
                &mut explicit,
                "explicit kp_hat, kv_hat (instead of rule (30) delta, gamma)",
            )
            .changed()
        {
            let mut fresh = c.clone();
            if explicit {
                fresh.delta = None;
                fresh.gamma = None;
                fresh.kp_hat = Some(PerJoint::Each(vec![1.0; n]));
                fresh.kv_hat = Some(PerJoint::Each(vec![1.0; n]));
            } else {
                fresh.kp_hat = None;
                fresh.kv_hat = None;
            }
            c = fresh.filled(&limits);
            changed = true;
        }
    }
    let mut limits_on = match &runner.scenario.control.torque_limit_nm {
        brazo_sim::scenario::TorqueLimit::Values(v) => !v.is_empty(),
        brazo_sim::scenario::TorqueLimit::Named(_) => true,
    };
    if ui
        .checkbox(&mut limits_on, format!("torque limits {limits:.2?} N·m"))
        .changed()
    {
        runner.set_torque_limits(limits_on);
    }
    if changed {
        out.retune = Some(c);
    }
}

fn alpha_ui(ui: &mut Ui, alpha: &mut Option<GainMatrix>, n: usize) -> bool {
    let mut full = match alpha.clone() {
        Some(GainMatrix::Scalar(a)) => {
            let mut m = vec![vec![0.0; n]; n];
            for (i, row) in m.iter_mut().enumerate() {
                row[i] = a;
            }
            m
        }
        Some(GainMatrix::Diagonal(d)) => (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| {
                        if i == j {
                            d.get(i).copied().unwrap_or(0.3)
                        } else {
                            0.0
                        }
                    })
                    .collect()
            })
            .collect(),
        Some(GainMatrix::Full(m)) => m,
        None => (0..n)
            .map(|i| (0..n).map(|j| if i == j { 0.3 } else { 0.0 }).collect())
            .collect(),
    };
    let mut changed = false;
    for i in 0..n.min(full.len()) {
        if let Some(v) = full[i].get_mut(i) {
            changed |= gain_slider(ui, &format!("alpha{}", i + 1), "alpha", v);
        }
    }
    let diagonal = full
        .iter()
        .enumerate()
        .all(|(i, r)| r.iter().enumerate().all(|(j, v)| i == j || *v == 0.0));
    if !diagonal {
        ui.label(RichText::new("α has off-diagonal entries (kept as loaded)").small());
    }
    if changed {
        *alpha = Some(if diagonal {
            GainMatrix::Diagonal((0..n).map(|i| full[i][i]).collect())
        } else {
            GainMatrix::Full(full)
        });
    }
    changed
}

fn initial_ui(ui: &mut Ui, runner: &Runner, out: &mut ControlsOutput) {
    let n = runner.scenario.dof();
    let init = &runner.scenario.initial;
    let mut q = init
        .q_deg
        .clone()
        .or_else(|| {
            init.q_rad
                .as_ref()
                .map(|v| v.iter().map(|r| r.to_degrees()).collect())
        })
        .unwrap_or_else(|| vec![0.0; n]);
    q.resize(n, 0.0);
    let mut changed = false;
    for (j, v) in q.iter_mut().enumerate() {
        changed |= ui
            .add(
                Slider::new(v, -180.0..=180.0)
                    .text(format!("q{}(0)", j + 1))
                    .suffix("°"),
            )
            .changed();
    }
    if changed {
        let mut s = runner.scenario.clone();
        s.initial.q_deg = Some(q);
        s.initial.q_rad = None;
        out.new_scenario = Some(s);
    }
}

/// A copy of `r` changed to `kind`, keeping the keys that kind accepts.
fn reference_of_kind(r: &ReferenceConfig, kind: ReferenceKind) -> ReferenceConfig {
    let keys = kind.keys();
    let keep = |k: &str| keys.contains(&k);
    let mut o = r.clone();
    o.kind = kind;
    macro_rules! clear {
        ($($f:ident),*) => { $( if !keep(stringify!($f)) { o.$f = None; } )* };
    }
    clear!(
        q0_deg,
        q0_rad,
        rate_rad_s,
        rate_deg_s,
        amplitude_deg,
        amplitude_rad,
        frequency_hz,
        phase_rad,
        centre_m,
        radius_m,
        period_s,
        elbow
    );
    o
}

fn vec_sliders(
    ui: &mut Ui,
    name: &str,
    values: &mut Vec<f64>,
    n: usize,
    range: std::ops::RangeInclusive<f64>,
    suffix: &str,
) -> bool {
    values.resize(n, 0.0);
    let mut changed = false;
    for (j, v) in values.iter_mut().enumerate() {
        changed |= ui
            .add(
                Slider::new(v, range.clone())
                    .text(format!("{name}{}", j + 1))
                    .suffix(suffix),
            )
            .changed();
    }
    changed
}

fn reference_ui(ui: &mut Ui, runner: &Runner, out: &mut ControlsOutput) {
    let n = runner.scenario.dof();
    let r0 = &runner.scenario.reference;
    let mut kind = r0.kind;
    ComboBox::from_label("reference")
        .selected_text(format!("{kind:?}").to_lowercase())
        .show_ui(ui, |ui| {
            for k in [
                ReferenceKind::Ramp,
                ReferenceKind::Setpoint,
                ReferenceKind::Sine,
                ReferenceKind::TipCircle,
            ] {
                ui.selectable_value(&mut kind, k, format!("{k:?}").to_lowercase());
            }
        });
    let mut r = if kind == r0.kind {
        r0.clone()
    } else {
        reference_of_kind(r0, kind)
    };
    let mut changed = kind != r0.kind;
    let deg = |v: &Option<Vec<f64>>, rad: &Option<Vec<f64>>| {
        v.clone()
            .or_else(|| {
                rad.as_ref()
                    .map(|x| x.iter().map(|r| r.to_degrees()).collect())
            })
            .unwrap_or_else(|| vec![0.0; n])
    };
    if matches!(
        kind,
        ReferenceKind::Ramp | ReferenceKind::Setpoint | ReferenceKind::Sine
    ) {
        let mut q0 = deg(&r.q0_deg, &r.q0_rad);
        if vec_sliders(ui, "q0_", &mut q0, n, -180.0..=180.0, "°") {
            r.q0_deg = Some(q0);
            r.q0_rad = None;
            changed = true;
        }
    }
    if kind == ReferenceKind::Ramp {
        let mut rate = r
            .rate_rad_s
            .clone()
            .or_else(|| {
                r.rate_deg_s
                    .as_ref()
                    .map(|x| x.iter().map(|d| d.to_radians()).collect())
            })
            .unwrap_or_else(|| vec![0.0; n]);
        if vec_sliders(ui, "rate", &mut rate, n, -5.0..=5.0, " rad/s") {
            r.rate_rad_s = Some(rate);
            r.rate_deg_s = None;
            changed = true;
        }
    }
    if kind == ReferenceKind::Sine {
        let mut amp = deg(&r.amplitude_deg, &r.amplitude_rad);
        if vec_sliders(ui, "amplitude", &mut amp, n, 0.0..=180.0, "°") {
            r.amplitude_deg = Some(amp);
            r.amplitude_rad = None;
            changed = true;
        }
        let mut f = r.frequency_hz.clone().unwrap_or_else(|| vec![0.2; n]);
        if vec_sliders(ui, "frequency", &mut f, n, 0.0..=10.0, " Hz") {
            r.frequency_hz = Some(f);
            changed = true;
        }
    }
    if kind == ReferenceKind::TipCircle {
        let mut c = r.centre_m.unwrap_or([0.0, 0.15]);
        let mut rad = r.radius_m.unwrap_or(0.05);
        let mut period = r.period_s.unwrap_or(6.0);
        let mut any = ui
            .add(
                Slider::new(&mut c[0], -0.5..=0.5)
                    .text("centre x")
                    .suffix(" m"),
            )
            .changed();
        any |= ui
            .add(
                Slider::new(&mut c[1], -0.5..=0.5)
                    .text("centre y")
                    .suffix(" m"),
            )
            .changed();
        any |= ui
            .add(
                Slider::new(&mut rad, 0.001..=0.3)
                    .text("radius")
                    .suffix(" m"),
            )
            .changed();
        any |= ui
            .add(
                Slider::new(&mut period, 0.1..=60.0)
                    .logarithmic(true)
                    .text("period")
                    .suffix(" s"),
            )
            .changed();
        if any || changed {
            r.centre_m = Some(c);
            r.radius_m = Some(rad);
            r.period_s = Some(period);
            changed = true;
        }
    }
    if changed {
        let mut s = runner.scenario.clone();
        s.reference = r;
        out.new_scenario = Some(s);
    }
}

fn integration_ui(ui: &mut Ui, runner: &Runner, out: &mut ControlsOutput) {
    let mut s = runner.scenario.clone();
    let mut changed = false;
    let mut kind = s.integrator.kind;
    ComboBox::from_label("integrator")
        .selected_text(format!("{kind:?}").to_lowercase())
        .show_ui(ui, |ui| {
            ui.selectable_value(&mut kind, IntegratorKind::Rk4, "rk4");
            ui.selectable_value(&mut kind, IntegratorKind::Dopri5, "dopri5");
        });
    if kind != s.integrator.kind {
        s.integrator.kind = kind;
        changed = true;
    }
    changed |= ui
        .add(
            Slider::new(&mut s.integrator.step_s, 1e-6..=1e-2)
                .logarithmic(true)
                .text("step h")
                .suffix(" s")
                .custom_formatter(|v, _| format!("{v:.2e}")),
        )
        .changed();
    changed |= ui
        .add(
            Slider::new(&mut s.control.period_s, 0.0..=0.05)
                .logarithmic(true)
                .smallest_positive(1e-5)
                .text("control period Ts (0 = continuous)")
                .suffix(" s")
                .custom_formatter(|v, _| format!("{v:.2e}")),
        )
        .changed();
    changed |= ui
        .add(
            Slider::new(&mut s.duration_s, 0.1..=600.0)
                .logarithmic(true)
                .text("duration (metrics)")
                .suffix(" s"),
        )
        .changed();
    if changed {
        out.new_scenario = Some(s);
    }
}
