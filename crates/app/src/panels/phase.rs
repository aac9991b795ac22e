//! Phase plane `(e_i, ė_i)` of one joint, with the sliding surface `S_i = λ_i e + ė = 0`.

use brazo_render::{Disc, Length, Polyline, ViewId};
use egui::{Rect, Ui};

use crate::gpu::TraceSpec;
use crate::plot::{plot_ui, PlotSpec, PlotState, MARKER_COLOR};
use crate::series::SeriesKey;

/// Colour of the Lyapunov level curves.
pub const LEVEL_COLOR: [f32; 4] = [0.6, 0.2, 0.95, 0.7];

/// Grid of the level curves over the visible phase plane.
const LEVEL_GRID: [usize; 2] = [56, 40];

/// Level curves `V = V(t)·4^k`, `k = −2…2`, of the law's `V` over the visible `(e_j, ė_j)`
/// (degrees), the other joints held at their current state: the current point lies on the
/// middle curve, and a decreasing `V` crosses them inward.
fn level_lines(
    runner: &crate::runner::Runner,
    s: &brazo_sim::Sample,
    joint: usize,
    x: [f64; 2],
    y: [f64; 2],
    v0: f64,
) -> Vec<Polyline> {
    let [nx, ny] = LEVEL_GRID;
    let step = [
        (x[1] - x[0]) / (nx - 1) as f64,
        (y[1] - y[0]) / (ny - 1) as f64,
    ];
    if !(step[0] > 0.0 && step[1] > 0.0 && step.iter().all(|v| v.is_finite())) {
        return Vec::new();
    }
    let (mut q, mut dq) = (s.q.clone(), s.dq.clone());
    let values: Vec<Vec<f64>> = (0..ny)
        .map(|j| {
            (0..nx)
                .map(|i| {
                    let e = (x[0] + i as f64 * step[0]).to_radians();
                    let de = (y[0] + j as f64 * step[1]).to_radians();
                    q[joint] = s.q_ref[joint] + e;
                    dq[joint] = s.dq_ref[joint] + de;
                    runner.session.lyapunov_value(&q, &dq).unwrap_or(f64::NAN)
                })
                .collect()
        })
        .collect();
    let mut out = Vec::new();
    for k in -2..=2 {
        let level = v0 * 4f64.powi(k);
        let alpha = if k == 0 { 0.9 } else { 0.45 };
        for seg in crate::contour::level_segments(&values, [x[0], y[0]], step, level) {
            out.push(Polyline {
                points: seg.iter().map(|p| [p[0] as f32, p[1] as f32]).collect(),
                width_px: if k == 0 { 1.5 } else { 1.0 },
                color: [LEVEL_COLOR[0], LEVEL_COLOR[1], LEVEL_COLOR[2], alpha],
                dash_px: None,
            });
        }
    }
    out
}

/// Colour of the sliding surface line.
pub const SURFACE_COLOR: [f32; 4] = [0.85, 0.85, 0.2, 0.9];

/// Draws joint `joint`'s phase plane into `rect`.
pub fn phase_ui(
    ui: &mut Ui,
    rect: Rect,
    state: &mut PlotState,
    runs: &super::Runs<'_>,
    joint: usize,
    levels: bool,
) {
    let runner = runs.main;
    let sample = runner.session.sample().ok();
    let v_now = sample
        .as_ref()
        .and_then(|s| runner.session.lyapunov_value(&s.q, &s.dq))
        .filter(|v| v.is_finite() && *v > 0.0);
    let key = SeriesKey::Phase(joint);
    let bounds = runs.bounds(&[key]).unwrap_or(([-1.0, 1.0], [-1.0, 1.0]));
    let store = runner.series.lock();
    let last = store.last(key);
    let marks = super::retune_points(&runner.retune_times_s(), &store, key);
    drop(store);
    let controller = &runner.scenario().controller;
    let context = runner.session.default_context();
    // The sliding surface's slope, for the laws that have one (their registry entry names it).
    let lambda = controller
        .kind
        .spec()
        .surface_slope
        .and_then(|key| {
            controller
                .reader(&context)
                .per_joint(key, runner.session.dof())
                .ok()
        })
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
    if levels && v_now.is_some() {
        legend.push(("V = V(t)·4^k".into(), LEVEL_COLOR));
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
        markers_x: &[],
        bands: &[],
        band_rows: &[],
        log_y: false,
    };
    plot_ui(ui, rect, state, spec, &runner.series, |frame, x, y| {
        if let (true, Some(s), Some(v0)) = (levels, &sample, v_now) {
            frame
                .polylines
                .extend(level_lines(runner, s, joint, x, y, v0));
        }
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
