//! Phase plane `(e_i, ė_i)` of one joint, with the sliding surface `S_i = λ_i e + ė = 0`.

use brazo_render::{Disc, Length, Polyline, ViewId};
use brazo_sim::control::ControllerKind;
use egui::{Rect, Ui};

use crate::gpu::TraceSpec;
use crate::plot::{plot_ui, PlotSpec, PlotState, MARKER_COLOR};
use crate::series::SeriesKey;

/// Colour of the sliding surface line.
pub const SURFACE_COLOR: [f32; 4] = [0.85, 0.85, 0.2, 0.9];

/// Draws joint `joint`'s phase plane into `rect`.
pub fn phase_ui(
    ui: &mut Ui,
    rect: Rect,
    state: &mut PlotState,
    runs: &super::Runs<'_>,
    joint: usize,
) {
    let runner = runs.main;
    let key = SeriesKey::Phase(joint);
    let bounds = runs.bounds(&[key]).unwrap_or(([-1.0, 1.0], [-1.0, 1.0]));
    let store = runner.series.lock();
    let last = store.last(key);
    let marks = super::retune_points(&runner.retune_times_s(), &store, key);
    drop(store);
    let controller = &runner.scenario().controller;
    let context = runner.session.default_context();
    let lambda = (controller.kind == ControllerKind::Sliding)
        .then(|| {
            controller
                .reader(&context)
                .per_joint("lambda", runner.session.dof())
                .ok()
        })
        .flatten()
        .and_then(|l| l.get(joint).copied());
    let color = runs.main_color(super::joint_color(joint));
    let mut legend = if runs.comparing() {
        runs.run_legend()
    } else {
        vec![(format!("(e{0}, ė{0})", joint + 1), color)]
    };
    if let Some(l) = lambda {
        legend.push((format!("S{} = {l:.2}·e + ė = 0", joint + 1), SURFACE_COLOR));
    }
    let spec = PlotSpec {
        view: ViewId(2),
        title: "Phase plane",
        x_label: "e (deg)",
        y_label: "ė (deg/s)",
        legend,
        traces: [
            runs.other_traces(&[key], 1.2),
            vec![TraceSpec::own(key, color, 1.8)],
        ]
        .concat(),
        data_bounds: bounds,
        equal_aspect: false,
        markers_x: Vec::new(),
        bands: Vec::new(),
        log_y: false,
    };
    plot_ui(ui, rect, state, spec, &runner.series, |frame, x, _y| {
        if let Some(l) = lambda {
            let pts = [x[0], x[1]].map(|e| [e as f32, (-l * e) as f32]);
            frame.polylines.push(Polyline {
                points: pts.to_vec(),
                width_px: 1.5,
                color: SURFACE_COLOR,
                dash_px: Some(6.0),
            });
        }
        frame.discs.extend(marks.iter().map(|p| Disc {
            centre: *p,
            radius: Length::Px(4.0),
            fill: MARKER_COLOR,
            outline: None,
        }));
        if let Some(p) = last {
            frame.discs.push(Disc {
                centre: p,
                radius: Length::Px(4.0),
                fill: color,
                outline: None,
            });
        }
    });
}
