//! The map's drawing: the colour scale, the cells into a texture, the marks, the axes, the
//! legend, and the hover and click that name and run a start.

use brazo_sim::map::angle_deg;
use brazo_sim::sweep::{point_scenario_on, Axes, SweepCell};
use brazo_sim::Scenario;
use egui::{Color32, Rect, Sense, Ui};

use super::RoaAction;

/// Settling time `t` of `0..=t_max` as a colour: bright and warm for fast, dark blue for slow.
pub fn settling_colour(t: f64, t_max: f64) -> Color32 {
    let x = if t_max > 0.0 {
        (t / t_max).clamp(0.0, 1.0)
    } else {
        0.0
    };
    // A viridis-like ramp through four stops.
    let stops = [
        (253.0, 231.0, 37.0),
        (94.0, 201.0, 98.0),
        (33.0, 145.0, 140.0),
        (59.0, 82.0, 139.0),
        (68.0, 1.0, 84.0),
    ];
    let f = x * (stops.len() - 1) as f64;
    let k = (f.floor() as usize).min(stops.len() - 2);
    let u = f - k as f64;
    let lerp = |a: f64, b: f64| (a + (b - a) * u).round() as u8;
    let (a, b) = (stops[k], stops[k + 1]);
    Color32::from_rgb(lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

/// Not settled by the end (no divergence).
pub const NOT_SETTLED: Color32 = Color32::from_rgb(150, 150, 150);
/// Diverged.
pub const DIVERGED: Color32 = Color32::from_rgb(200, 40, 40);

/// everyone).
pub(super) fn diverged_marks(
    painter: &egui::Painter,
    cells: &[Option<SweepCell>],
    n: usize,
    block: usize,
    to_screen: impl Fn(usize, usize) -> egui::Pos2,
    cell_w: f32,
) {
    let stroke = egui::Stroke::new(1.0, Color32::BLACK);
    for i in (0..n).step_by(block) {
        for j in (0..n).step_by(block) {
            if let Some(c) = &cells[i * n + j] {
                if c.diverged {
                    let p = to_screen(i, j);
                    let d = (block as f32 * cell_w * 0.3).max(1.5);
                    painter.line_segment([p + egui::vec2(-d, -d), p + egui::vec2(d, d)], stroke);
                    painter.line_segment([p + egui::vec2(-d, d), p + egui::vec2(d, -d)], stroke);
                }
            }
        }
    }
}

/// The current start, ringed.
pub(super) fn start_marker(
    painter: &egui::Painter,
    rect: Rect,
    cell_w: f32,
    n: usize,
    scenario: &Scenario,
    axes: Axes,
) {
    let q = scenario.initial_q_rad();
    if axes.0 < q.len() && axes.1 < q.len() {
        let f = |deg: f64| ((deg + 180.0) / 360.0 * (n - 1) as f64) as f32;
        let p = egui::pos2(
            rect.left() + (f(q[axes.0].to_degrees()) + 0.5) * cell_w,
            rect.bottom() - (f(q[axes.1].to_degrees()) + 0.5) * cell_w,
        );
        painter.circle_stroke(p, 5.0, egui::Stroke::new(2.0, Color32::WHITE));
        painter.circle_stroke(p, 6.5, egui::Stroke::new(1.0, Color32::BLACK));
    }
}

/// The two joints along the map's axes, picked from the arm's (the others start where the
/// scenario starts them).
pub(super) fn axes_ui(ui: &mut Ui, axes: &mut Axes, dof: usize) {
    ui.horizontal(|ui| {
        ui.label("Axes: joint");
        let pick = |ui: &mut Ui, id: &str, value: &mut usize, other: usize| {
            egui::ComboBox::from_id_salt(id)
                .selected_text(format!("q{}", *value + 1))
                .width(48.0)
                .show_ui(ui, |ui| {
                    for j in (0..dof).filter(|&j| j != other) {
                        ui.selectable_value(value, j, format!("q{}", j + 1));
                    }
                })
                .response
                .on_hover_text("the joint whose initial angle this axis sweeps");
        };
        let Axes(mut a, mut b) = *axes;
        pick(ui, "roa-axis-x", &mut a, b);
        ui.label("across, joint");
        pick(ui, "roa-axis-y", &mut b, a);
        ui.label("up; the others start as the scenario starts them");
        *axes = Axes(a, b);
    });
}

/// Axes: the first joint's initial angle along the bottom, the second's up the left side
/// (`q1(0)`, `q2(0)` unless others are picked), from −180° to 180°.
pub(super) fn map_axes(painter: &egui::Painter, rect: Rect, ink: Color32, axes: Axes) {
    let font = egui::FontId::proportional(11.0);
    for (k, label) in ["−180°", "0°", "180°"].into_iter().enumerate() {
        let frac = 0.5 * k as f32;
        let ax = [egui::Align::Min, egui::Align::Center, egui::Align::Max][k];
        let ay = [egui::Align::Max, egui::Align::Center, egui::Align::Min][k];
        painter.text(
            egui::pos2(rect.left() + frac * rect.width(), rect.bottom() + 2.0),
            egui::Align2([ax, egui::Align::Min]),
            label,
            font.clone(),
            ink,
        );
        painter.text(
            egui::pos2(rect.left() - 3.0, rect.bottom() - frac * rect.height()),
            egui::Align2([egui::Align::Max, ay]),
            label,
            font.clone(),
            ink,
        );
    }
    painter.text(
        egui::pos2(rect.left() + 0.75 * rect.width(), rect.bottom() + 2.0),
        egui::Align2::CENTER_TOP,
        format!("q{}(0)", axes.0 + 1),
        font.clone(),
        ink,
    );
    painter.text(
        egui::pos2(rect.left() - 3.0, rect.top() + 0.25 * rect.height()),
        egui::Align2::RIGHT_CENTER,
        format!("q{}(0)", axes.1 + 1),
        font,
        ink,
    );
}

/// The map's hover text (the start under the pointer and what it gives) and click (run that
/// start): the nearest computed point of the shown level, `block` cells apart.
pub(super) fn pick_ui(
    resp: &egui::Response,
    rect: Rect,
    n: usize,
    block: usize,
    (cells, interpolated): (&[Option<SweepCell>], &[bool]),
    scenario: &Scenario,
    axes: Axes,
) -> Option<RoaAction> {
    let cell_w = rect.width() / n as f32;
    let pick = |pos: egui::Pos2| {
        let i = ((pos.x - rect.left()) / cell_w)
            .floor()
            .clamp(0.0, (n - 1) as f32) as usize;
        let j = ((rect.bottom() - pos.y) / cell_w)
            .floor()
            .clamp(0.0, (n - 1) as f32) as usize;
        // The nearest computed point of the shown level.
        let snap = |v: usize| ((v + block / 2) / block * block).min(n - 1);
        (snap(i), snap(j))
    };
    let mut action = None;
    if let Some(pos) = resp.hover_pos() {
        let (i, j) = pick(pos);
        let guessed = interpolated.get(i * n + j).copied().unwrap_or(false);
        let text = match &cells[i * n + j] {
            Some(c) => match (c.settling_s, c.diverged, guessed) {
                (Some(t), _, false) => format!("settles in {t:.3} s"),
                (Some(t), _, true) => format!("interpolated: settles in about {t:.2} s"),
                (None, true, false) => "diverges".into(),
                (None, true, true) => "interpolated: diverges".into(),
                (None, false, false) => "does not settle by the end".into(),
                (None, false, true) => "interpolated: does not settle by the end".into(),
            },
            None => "not computed yet".into(),
        };
        resp.clone().on_hover_text(format!(
            "q{}(0) = {:.1}°, q{}(0) = {:.1}°: {text}\nclick: run this start",
            axes.0 + 1,
            angle_deg(i, n),
            axes.1 + 1,
            angle_deg(j, n)
        ));
    }
    if resp.clicked() {
        if let Some(pos) = resp.interact_pointer_pos() {
            let (i, j) = pick(pos);
            action = Some(RoaAction::Start(point_scenario_on(
                scenario,
                axes,
                angle_deg(i, n),
                angle_deg(j, n),
            )));
        }
    }
    action
}

/// The known cells into the map's image: each point of the shown level (`block` apart)
/// fills its block, then the finer level's points known so far their own pixel; `colour`
/// is told whether a cell was interpolated.
pub(super) fn paint_cells(
    image: &mut egui::ColorImage,
    cells: &[Option<SweepCell>],
    interpolated: &[bool],
    n: usize,
    block: usize,
    colour: impl Fn(&SweepCell, bool) -> Color32,
) {
    for pass_on_level in [true, false] {
        for i in 0..n {
            for j in 0..n {
                let Some(c) = &cells[i * n + j] else { continue };
                let on_level = i % block == 0 && j % block == 0;
                if on_level != pass_on_level {
                    continue;
                }
                let reach = if on_level { block / 2 } else { 0 };
                let fill = colour(c, interpolated.get(i * n + j).copied().unwrap_or(false));
                for x in i.saturating_sub(reach)..=(i + reach).min(n - 1) {
                    for y in j.saturating_sub(reach)..=(j + reach).min(n - 1) {
                        // Rows from the top: q2 grows upwards.
                        image[(x, n - 1 - y)] = fill;
                    }
                }
            }
        }
    }
}

/// An interpolated cell's colour: its class's, a third of the way to the background.
pub fn dimmed(c: Color32, background: Color32) -> Color32 {
    let mix = |a: u8, b: u8| ((2 * u16::from(a) + u16::from(b)) / 3) as u8;
    Color32::from_rgb(
        mix(c.r(), background.r()),
        mix(c.g(), background.g()),
        mix(c.b(), background.b()),
    )
}

pub(super) fn legend(ui: &mut Ui, t_max: f64, marked: bool) {
    ui.horizontal_wrapped(|ui| {
        ui.label("settling time");
        let (r, p) = ui.allocate_painter(egui::vec2(100.0, 12.0), Sense::hover());
        let steps = 24;
        for k in 0..steps {
            let x0 = r.rect.left() + r.rect.width() * k as f32 / steps as f32;
            let x1 = r.rect.left() + r.rect.width() * (k + 1) as f32 / steps as f32;
            let c = settling_colour(t_max * (k as f64 + 0.5) / steps as f64, t_max);
            p.rect_filled(Rect::from_x_y_ranges(x0..=x1, r.rect.y_range()), 0.0, c);
        }
        ui.label(format!("0 … {t_max:.2} s"));
        // A swatch and its label wrap as one.
        let swatch = |ui: &mut Ui, c: Color32, text: &str| {
            ui.horizontal(|ui| {
                let (r, p) = ui.allocate_painter(egui::vec2(12.0, 12.0), Sense::hover());
                p.rect_filled(r.rect, 2.0, c);
                ui.add(egui::Label::new(text).extend());
            });
        };
        swatch(ui, NOT_SETTLED, "not settled");
        swatch(ui, DIVERGED, "diverged (×)");
        if marked {
            let bg = ui.visuals().extreme_bg_color;
            swatch(
                ui,
                dimmed(settling_colour(0.0, 1.0), bg),
                "dimmed: interpolated",
            );
        }
    });
}
