//! Seed 003's Figures 1–2 with the current parameters: (a) the bounded function `f(x)` of (9)
//! for several `ψ`, (b) the variable-gain shapes `cosh(s(z))` of (13), (15) with the functions
//! (17)–(19), and (Figure 2) the i-th proportional and derivative terms of (21) for the
//! current law; beside them, per joint, the tuning rule (30) and the peak commanded torque of
//! the current run against the motor limit.

use brazo_render::Rgba;
use brazo_sim::control::{bounded_f, bounded_f_peak, BoundedFamily, GainShape};
use brazo_sim::params::ParamValue;
use egui::{Color32, RichText, Ui};

use crate::mini_plot::{mini_plot_ui, Curve, MiniPlot};
use crate::panels::RUN_COLORS;
use crate::runner::Runner;

/// State of the functions window.
#[derive(Default)]
pub struct FunctionsUi {
    pub open: bool,
    /// The joint whose P/D terms (21) are drawn (0-based).
    pub joint: usize,
}

fn color(i: usize) -> Rgba {
    RUN_COLORS[i % RUN_COLORS.len()]
}

fn samples(lo: f64, hi: f64, n: usize, f: impl Fn(f64) -> f64) -> Vec<[f64; 2]> {
    (0..=n)
        .map(|k| {
            let x = lo + (hi - lo) * k as f64 / n as f64;
            [x, f(x)]
        })
        .collect()
}

fn shape_name(s: GainShape) -> &'static str {
    match s {
        GainShape::Tanh => "(17) tanh",
        GainShape::Atan => "(18) arctan",
        GainShape::Algebraic => "(19) z/sqrt(1+z^2)",
    }
}

/// The bounded-family law of the current run, if it is one.
fn current_law(runner: &Runner) -> Option<BoundedFamily<3>> {
    brazo_sim::seeds::bounded_law(runner.scenario())
        .ok()
        .map(|(law, _)| law)
}

/// The window.
pub fn functions_window(ctx: &egui::Context, st: &mut FunctionsUi, runner: &Runner) {
    let mut open = st.open;
    egui::Window::new("Seed 003, Figures 1-2")
        .open(&mut open)
        .default_size([620.0, 640.0])
        .show(ctx, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| functions_ui(ui, st, runner));
        });
    st.open = open;
}

fn plot(ui: &mut Ui, height: f32, p: &MiniPlot<'_>) {
    let w = ui.available_width();
    let (rect, _) = ui.allocate_exact_size(egui::vec2(w, height), egui::Sense::hover());
    mini_plot_ui(ui, rect, p);
}

fn functions_ui(ui: &mut Ui, st: &mut FunctionsUi, runner: &Runner) {
    let law = current_law(runner);
    if let Some(law) = &law {
        per_joint_ui(ui, law, runner);
        ui.separator();
    }
    let (peak, at) = bounded_f_peak();
    let limit = 1.0 / (1.0 + std::f64::consts::FRAC_PI_2.powi(2)).sqrt();
    // (a) f(x) for several ψ (and the current law's).
    let mut psis = vec![1.0, 2.0, 4.0];
    if let Some(l) = &law {
        for p in l.psi.iter() {
            if !psis.iter().any(|q| (q - p).abs() < 1e-12) {
                psis.push(*p);
            }
        }
    }
    let curves = psis
        .iter()
        .enumerate()
        .map(|(i, &psi)| Curve {
            points: samples(-3.0, 3.0, 400, |x| bounded_f(psi, x)),
            color: color(i),
            label: format!("psi = {}", brazo_sim::seeds::num(psi)),
            dots: false,
        })
        .collect();
    plot(
        ui,
        170.0,
        &MiniPlot {
            title: "Fig. 1a: f(x) = tanh(psi x) / sqrt(1 + atan^2(psi x))  (9)",
            x_label: "x",
            y_label: "f",
            log_x: false,
            log_y: false,
            curves,
        },
    );
    ui.weak(format!(
        "f is not monotone: it peaks at {} at psi x = {} and falls to {} (kappa_psi = {}).",
        brazo_sim::seeds::num(peak),
        brazo_sim::seeds::num(at),
        brazo_sim::seeds::num(limit),
        brazo_sim::seeds::num(peak),
    ));
    // (b) the gain shapes.
    let current_shape = law.as_ref().map(|l| l.shape);
    let curves = [GainShape::Tanh, GainShape::Atan, GainShape::Algebraic]
        .iter()
        .enumerate()
        .map(|(i, &s)| Curve {
            points: samples(-4.0, 4.0, 400, |z| s.value(z).cosh()),
            color: color(i),
            label: format!(
                "{}{}",
                shape_name(s),
                if current_shape == Some(s) {
                    " (current)"
                } else {
                    ""
                }
            ),
            dots: false,
        })
        .collect();
    plot(
        ui,
        150.0,
        &MiniPlot {
            title: "Fig. 1b: k_p / k_p^ = cosh(s(q~ + dq))  (13), (17)-(19)",
            x_label: "q~ + dq",
            y_label: "gain / k^",
            log_x: false,
            log_y: false,
            curves,
        },
    );
    let Some(law) = law else {
        ui.label("Load a seed 003 case (Seeds window, or a seed003_ preset) to see its P/D terms and torques.");
        return;
    };
    fig2_ui(ui, st, &law);
}

/// Figure 2: the i-th P and D terms of (21) for the current parameters.
fn fig2_ui(ui: &mut Ui, st: &mut FunctionsUi, law: &BoundedFamily<3>) {
    ui.horizontal(|ui| {
        ui.label(RichText::new("Fig. 2: P and D terms (21), joint").strong());
        for j in 0..3 {
            ui.selectable_value(&mut st.joint, j, format!("{}", j + 1));
        }
    });
    let j = st.joint.min(2);
    let mut curves: Vec<Curve> = [-1.0, 0.0, 1.0]
        .iter()
        .enumerate()
        .map(|(i, &dq)| Curve {
            points: samples(-3.0, 3.0, 300, |qt| {
                law.kp(j, qt, dq) * bounded_f(law.psi[j], qt)
            }),
            color: color(i),
            label: format!("P, dq = {dq} rad/s"),
            dots: false,
        })
        .collect();
    curves.push(Curve {
        points: samples(-3.0, 3.0, 300, |dq| {
            -law.kv(j, 0.0, dq) * bounded_f(law.psi[j], dq)
        }),
        color: color(4),
        label: "D at q~ = 0 (x = dq)".into(),
        dots: false,
    });
    plot(
        ui,
        170.0,
        &MiniPlot {
            title: "k_p(q~, dq) f(q~) and -k_v(0, dq) f(dq) (N m)",
            x_label: "q~ (rad) or dq (rad/s)",
            y_label: "N m",
            log_x: false,
            log_y: false,
            curves,
        },
    );
}

fn per_joint_ui(ui: &mut Ui, law: &BoundedFamily<3>, runner: &Runner) {
    // Per joint: the tuning rule and the peak commanded torque against the motor limit.
    let limits = runner.session.robot_torque_limits();
    let metrics = runner.session.metrics();
    let delta = match runner.scenario().controller.params.get("delta") {
        Some(ParamValue::List(v)) => Some(v.clone()),
        Some(ParamValue::Number(x)) => Some(vec![*x; 3]),
        _ => None,
    };
    ui.label(RichText::new("Per joint: rule (30) and the motor limits (Table I)").strong());
    egui::Grid::new("per_joint_limits")
        .striped(true)
        .num_columns(7)
        .show(ui, |ui| {
            for h in [
                "joint",
                "k_p^",
                "k_v^",
                "delta",
                "omega",
                "peak |tau_cmd|",
                "of limit",
            ] {
                ui.label(RichText::new(h).strong());
            }
            ui.end_row();
            for i in 0..3 {
                let lim = limits.get(i).copied().unwrap_or(f64::NAN);
                let omega = lim.sqrt() / 2.0;
                ui.label(format!("{}", i + 1));
                ui.label(brazo_sim::seeds::num(law.kp_hat[i]));
                ui.label(brazo_sim::seeds::num(law.kv_hat[i]));
                match delta.as_ref().and_then(|d| d.get(i)) {
                    Some(d) => {
                        let inside = *d > 0.0 && *d < omega;
                        let c = if inside {
                            Color32::from_rgb(90, 180, 90)
                        } else {
                            Color32::from_rgb(220, 90, 80)
                        };
                        ui.colored_label(c, brazo_sim::seeds::num(*d));
                    }
                    None => {
                        ui.label("-");
                    }
                }
                ui.label(brazo_sim::seeds::num(omega));
                let peak = metrics.joints.get(i).map_or(0.0, |m| m.peak_tau_cmd_nm);
                ui.label(format!("{} N m", brazo_sim::seeds::num(peak)));
                let pct = 100.0 * peak / lim;
                let c = if pct > 100.0 {
                    Color32::from_rgb(220, 90, 80)
                } else if (80.0..=85.0).contains(&pct) {
                    Color32::from_rgb(90, 180, 90)
                } else {
                    ui.visuals().text_color()
                };
                ui.colored_label(
                    c,
                    format!("{pct:.0} % of {} N m", brazo_sim::seeds::num(lim)),
                );
                ui.end_row();
            }
        });
    ui.weak(
        "delta in green lies inside rule (30)'s interval (0, omega), omega = sqrt(tau_max)/2. The seed says \
         delta = 0.85 omega keeps the motors at 80-85 % of their capacity (green); red: above the limit \
         (saturated). The peak is over the run so far.",
    );
}
