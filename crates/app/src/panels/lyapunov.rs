//! `V(t)` (linear or log10) and `V̇(t)`, with the intervals where `V̇ > 0` shaded.

use brazo_render::ViewId;
use egui::{Rect, Ui};

use crate::gpu::TraceSpec;
use crate::plot::{plot_ui, PlotSpec, PlotState};
use crate::series::SeriesKey;

/// `V` colour (linear).
pub const V_COLOR: [f32; 4] = [0.6, 0.2, 0.95, 1.0];
/// `V̇` colour (linear).
pub const VDOT_COLOR: [f32; 4] = [0.0, 0.7, 0.7, 1.0];

/// Draws the two Lyapunov plots stacked in `rect`.
pub fn lyapunov_ui(
    ui: &mut Ui,
    rect: Rect,
    states: &mut [PlotState; 2],
    runs: &super::Runs<'_>,
    log_v: bool,
) {
    let runner = runs.main;
    let v_key = if log_v {
        SeriesKey::VLog10
    } else {
        SeriesKey::V
    };
    let t = runs.time_bounds();
    let v_bounds = runs.bounds(&[v_key]).map(|b| (t, b.1));
    let vdot_bounds = runs.bounds(&[SeriesKey::Vdot]).map(|b| (t, b.1));
    // One run: its `V̇ > 0` intervals shaded over the whole height. A comparison: each run's
    // in a row of strips of its colour along the top edge (one shading could not tell whose).
    let (bands, band_rows) = if runs.comparing() {
        (Vec::new(), runs.vdot_positive_rows())
    } else {
        (runner.series.lock().vdot_positive.clone(), Vec::new())
    };
    let v_color = runs.main_color(V_COLOR);
    let vdot_color = runs.main_color(VDOT_COLOR);
    let (v_legend, vdot_legend) = if runs.comparing() {
        (runs.run_legend(), runs.run_legend())
    } else {
        (
            vec![
                ("V".into(), V_COLOR),
                ("dV/dt > 0".into(), crate::plot::BAND_COLOR),
            ],
            vec![("dV/dt".into(), VDOT_COLOR)],
        )
    };
    let Some(v_bounds) = v_bounds else {
        ui.painter().text(
            rect.center(),
            egui::Align2::CENTER_CENTER,
            format!(
                "{} defines no Lyapunov function V",
                runner.scenario().controller.kind.label()
            ),
            egui::FontId::proportional(13.0),
            ui.visuals().weak_text_color(),
        );
        return;
    };
    let markers = runner.retune_times_s();
    let (top, bottom) = rect.split_top_bottom_at_fraction(0.5);
    let [sv, sd] = states;
    plot_ui(
        ui,
        top,
        sv,
        PlotSpec {
            view: ViewId(3),
            title: match (log_v, runs.comparing()) {
                (false, false) => "Lyapunov V",
                (true, false) => "Lyapunov V (log10)",
                (false, true) => "Lyapunov V (strips on top: dV/dt > 0 per run)",
                (true, true) => "Lyapunov V (log10; strips on top: dV/dt > 0 per run)",
            },
            x_label: "t (s)",
            y_label: "V",
            legend: v_legend,
            traces: [
                runs.other_traces(&[v_key], 1.2),
                vec![TraceSpec::own(v_key, v_color, 1.8)],
            ]
            .concat(),
            data_bounds: v_bounds,
            equal_aspect: false,
            markers_x: &markers,
            bands: &bands,
            band_rows: &band_rows,
            log_y: log_v,
        },
        &runner.series,
        |_, _, _| {},
    );
    plot_ui(
        ui,
        bottom,
        sd,
        PlotSpec {
            view: ViewId(4),
            title: "dV/dt",
            x_label: "t (s)",
            y_label: "dV/dt",
            legend: vdot_legend,
            traces: [
                runs.other_traces(&[SeriesKey::Vdot], 1.2),
                vec![TraceSpec::own(SeriesKey::Vdot, vdot_color, 1.8)],
            ]
            .concat(),
            data_bounds: vdot_bounds.unwrap_or((t, [-1.0, 1.0])),
            equal_aspect: false,
            markers_x: &markers,
            bands: &bands,
            band_rows: &band_rows,
            log_y: false,
        },
        &runner.series,
        |_, _, _| {},
    );
}
