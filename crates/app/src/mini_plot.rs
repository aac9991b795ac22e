//! A small XY plot drawn by egui's painter, for data of at most a few thousand points that
//! are recomputed rather than streamed (a scan's metric against its parameter, a spectrum):
//! axes, ticks (the same tick rules as the wgpu views), optional log axes, a legend.

use brazo_render::Rgba;
use egui::{Align2, Color32, FontId, Pos2, Rect, Stroke, Ui};

use crate::plot::{nice_step, tick_values, to_color32};

/// One curve: points `(x, y)`, colour, legend label (none when empty); drawn with point
/// markers when `dots`.
pub struct Curve {
    pub points: Vec<[f64; 2]>,
    pub color: Rgba,
    pub label: String,
    pub dots: bool,
}

/// What to draw.
pub struct MiniPlot<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub log_x: bool,
    pub log_y: bool,
    pub curves: Vec<Curve>,
}

fn tr(v: f64, log: bool) -> Option<f64> {
    if log {
        (v > 0.0 && v.is_finite()).then(|| v.log10())
    } else {
        v.is_finite().then_some(v)
    }
}

fn label(v: f64, step: f64, log: bool) -> String {
    if log {
        return format!("1e{v:.0}");
    }
    let a = v.abs();
    if a < step * 1e-6 {
        "0".into()
    } else if (1e-3..1e5).contains(&a) && step >= 1e-3 {
        let d = (-step.log10().floor()).max(0.0) as usize;
        format!("{v:.d$}")
    } else {
        format!("{v:.1e}")
    }
}

/// Draws `plot` into `rect`.
pub fn mini_plot_ui(ui: &mut Ui, rect: Rect, plot: &MiniPlot<'_>) {
    let painter = ui.painter_at(rect);
    let visuals = ui.visuals();
    let text = visuals.text_color();
    let weak = visuals.weak_text_color();
    let bg = if visuals.dark_mode {
        Color32::from_gray(18)
    } else {
        Color32::from_gray(250)
    };
    let inner = Rect::from_min_max(
        rect.min + egui::vec2(54.0, 18.0),
        rect.max - egui::vec2(8.0, 30.0),
    );
    painter.rect_filled(inner, 0.0, bg);
    painter.text(
        rect.min + egui::vec2(2.0, 1.0),
        Align2::LEFT_TOP,
        if plot.y_label.is_empty() {
            plot.title.to_string()
        } else {
            format!("{}  [{}]", plot.title, plot.y_label)
        },
        FontId::proportional(12.0),
        text,
    );
    let pts: Vec<(f64, f64)> = plot
        .curves
        .iter()
        .flat_map(|c| c.points.iter())
        .filter_map(|p| Some((tr(p[0], plot.log_x)?, tr(p[1], plot.log_y)?)))
        .collect();
    if pts.is_empty() || inner.width() < 10.0 || inner.height() < 10.0 {
        painter.text(
            inner.center(),
            Align2::CENTER_CENTER,
            "no data yet",
            FontId::proportional(12.0),
            weak,
        );
        return;
    }
    let ([x0, x1], [y0, y1]) = ranges(&pts);
    let px = |x: f64| inner.left() + ((x - x0) / (x1 - x0)) as f32 * inner.width();
    let py = |y: f64| inner.bottom() - ((y - y0) / (y1 - y0)) as f32 * inner.height();
    let font = FontId::proportional(11.0);
    let xs = if plot.log_x {
        nice_step(x1 - x0, 6.0).max(1.0)
    } else {
        nice_step(x1 - x0, f64::from(inner.width() / 80.0))
    };
    for v in tick_values([x0, x1], xs) {
        let x = px(v);
        painter.line_segment(
            [Pos2::new(x, inner.top()), Pos2::new(x, inner.bottom())],
            Stroke::new(1.0, weak.gamma_multiply(0.3)),
        );
        painter.text(
            Pos2::new(x, inner.bottom() + 4.0),
            Align2::CENTER_TOP,
            label(v, xs, plot.log_x),
            font.clone(),
            text,
        );
    }
    let ys = if plot.log_y {
        nice_step(y1 - y0, 5.0).max(1.0)
    } else {
        nice_step(y1 - y0, f64::from(inner.height() / 28.0))
    };
    for v in tick_values([y0, y1], ys) {
        let y = py(v);
        painter.line_segment(
            [Pos2::new(inner.left(), y), Pos2::new(inner.right(), y)],
            Stroke::new(1.0, weak.gamma_multiply(0.3)),
        );
        painter.text(
            Pos2::new(inner.left() - 4.0, y),
            Align2::RIGHT_CENTER,
            label(v, ys, plot.log_y),
            font.clone(),
            text,
        );
    }
    painter.rect_stroke(inner, 0.0, Stroke::new(1.0, weak), egui::StrokeKind::Inside);
    painter.text(
        Pos2::new(inner.center().x, rect.bottom() - 1.0),
        Align2::CENTER_BOTTOM,
        plot.x_label,
        font.clone(),
        text,
    );
    curves_ui(&painter.with_clip_rect(inner), plot, px, py);
    legend_ui(&painter, rect, inner, plot, text);
}

/// The data's ranges, widened where they are degenerate, with 5 % room above and below.
fn ranges(pts: &[(f64, f64)]) -> ([f64; 2], [f64; 2]) {
    let (mut x0, mut x1, mut y0, mut y1) = pts.iter().fold(
        (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ),
        |(a, b, c, d), (x, y)| (a.min(*x), b.max(*x), c.min(*y), d.max(*y)),
    );
    if x1 - x0 < 1e-12 {
        x0 -= 0.5;
        x1 += 0.5;
    }
    if y1 - y0 < 1e-12 * y1.abs().max(1.0) {
        y0 -= 0.5 * y0.abs().max(1e-9);
        y1 += 0.5 * y1.abs().max(1e-9);
    }
    let pad = 0.05 * (y1 - y0);
    ([x0, x1], [y0 - pad, y1 + pad])
}

/// Each curve's line (and dots), clipped to the plot.
fn curves_ui(
    clip: &egui::Painter,
    plot: &MiniPlot<'_>,
    px: impl Fn(f64) -> f32,
    py: impl Fn(f64) -> f32,
) {
    for c in &plot.curves {
        let color = to_color32(c.color);
        let line: Vec<Pos2> = c
            .points
            .iter()
            .filter_map(|p| {
                Some(Pos2::new(
                    px(tr(p[0], plot.log_x)?),
                    py(tr(p[1], plot.log_y)?),
                ))
            })
            .collect();
        if line.len() > 1 {
            clip.add(egui::Shape::line(line.clone(), Stroke::new(1.5, color)));
        }
        if c.dots {
            for p in &line {
                clip.circle_filled(*p, 3.0, color);
            }
        }
    }
}

/// The legend, right-aligned on the plot's top edge.
fn legend_ui(painter: &egui::Painter, rect: Rect, inner: Rect, plot: &MiniPlot<'_>, text: Color32) {
    let font = FontId::proportional(11.0);
    let mut lx = rect.right() - 8.0;
    // Curves with an empty label share the entry of one before them.
    for c in plot.curves.iter().rev().filter(|c| !c.label.is_empty()) {
        let g = painter.layout_no_wrap(c.label.clone(), font.clone(), text);
        lx -= g.size().x;
        painter.galley(Pos2::new(lx, inner.top() + 2.0), g, text);
        lx -= 16.0;
        painter.line_segment(
            [
                Pos2::new(lx, inner.top() + 8.0),
                Pos2::new(lx + 12.0, inner.top() + 8.0),
            ],
            Stroke::new(3.0, to_color32(c.color)),
        );
        lx -= 10.0;
    }
}
