//! Per-joint time plots: `q` vs `q_ref`, `e`, commanded vs applied `τ`.

use brazo_render::ViewId;
use egui::{Rect, Ui};

use crate::gpu::TraceSpec;
use crate::plot::{plot_ui, PlotSpec, PlotState};
use crate::series::SeriesKey;

use super::{joint_color, joint_ref_color};

/// Draws the three joint plots stacked in `rect`; with `spectrum` (the spectra computed so
/// far), the third shows the amplitude spectrum of the applied torque over the newest samples
/// instead of its trace.
pub fn joints_ui(
    ui: &mut Ui,
    rect: Rect,
    states: &mut [PlotState; 3],
    runs: &super::Runs<'_>,
    mut spectrum: Option<&mut crate::spectrum::SpectrumCache>,
    only: Option<usize>,
    joint: Option<usize>,
) {
    let runner = runs.main;
    let chosen = chosen_joints(runner.session.dof(), joint);
    let t = runs.time_bounds();
    let keys = |f: &dyn Fn(usize) -> SeriesKey| chosen.iter().map(|&j| f(j)).collect::<Vec<_>>();
    let q_keys = [keys(&SeriesKey::Q), keys(&SeriesKey::QRef)].concat();
    let e_keys = keys(&SeriesKey::Error);
    let tau_keys = [keys(&SeriesKey::TauCmd), keys(&SeriesKey::Tau)].concat();
    let b = |k: &[SeriesKey]| runs.bounds(k).map_or((t, [-1.0, 1.0]), |b| (t, b.1));
    let bounds = [b(&q_keys), b(&e_keys), b(&tau_keys)];
    let markers = runner.retune_times_s();
    let rects = stacked(rect, only);
    let pairs = |a: &dyn Fn(usize) -> SeriesKey, b: Option<&dyn Fn(usize) -> SeriesKey>, w: f32| {
        let mut v = Vec::new();
        if runs.comparing() {
            // Each run's curves in its colour (the reference once, from the selected run).
            let keys: Vec<SeriesKey> = chosen.iter().map(|&j| a(j)).collect();
            v.extend(runs.other_traces(&keys, 1.2));
            if let Some(b) = b.filter(|_| a(0) == SeriesKey::Q(0)) {
                v.extend(
                    chosen
                        .iter()
                        .map(|&j| TraceSpec::own(b(j), [0.6, 0.6, 0.6, 0.8], w + 1.0)),
                );
            }
            let c = runs.main_color(joint_color(0));
            v.extend(keys.iter().map(|k| TraceSpec::own(*k, c, w + 0.3)));
            return v;
        }
        for &j in &chosen {
            if let Some(b) = b {
                v.push(TraceSpec::own(b(j), joint_ref_color(j), w + 1.0));
            }
            v.push(TraceSpec::own(a(j), joint_color(j), w));
        }
        v
    };
    let legend = |a: &str, b: Option<&str>| {
        if runs.comparing() {
            return runs.run_legend();
        }
        let mut v = Vec::new();
        for &j in &chosen {
            v.push((format!("{a}{}", j + 1), joint_color(j)));
            if let Some(b) = b {
                v.push((format!("{b}{}", j + 1), joint_ref_color(j)));
            }
        }
        v
    };
    let limits = plotted_limits(&runner.session.robot_position_limits(), &chosen);
    let specs = [
        (
            if limits.is_empty() {
                "Joints q vs q_ref"
            } else {
                "Joints q vs q_ref (dashed: position limits)"
            },
            "deg",
            pairs(&SeriesKey::Q, Some(&SeriesKey::QRef), 1.5),
            legend("q", Some("q_ref")),
        ),
        (
            "Error e = q − q_ref",
            "deg",
            pairs(&SeriesKey::Error, None, 1.5),
            legend("e", None),
        ),
        (
            "Torque τ applied vs commanded",
            "N·m",
            pairs(&SeriesKey::Tau, Some(&SeriesKey::TauCmd), 1.5),
            legend("τ", Some("τcmd")),
        ),
    ];
    for (i, ((title, unit, traces, legend), state)) in
        specs.into_iter().zip(states.iter_mut()).enumerate()
    {
        if only.is_some_and(|k| k != i) {
            continue;
        }
        if let (Some(cache), 2) = (spectrum.as_deref_mut(), i) {
            spectrum_ui(ui, rects[2], runs, cache, &chosen);
            continue;
        }
        plot_ui(
            ui,
            rects[i],
            state,
            PlotSpec {
                view: ViewId(10 + i as u32),
                title,
                x_label: "t (s)",
                y_label: unit,
                legend,
                traces,
                data_bounds: bounds[i],
                equal_aspect: false,
                markers_x: &markers,
                bands: &[],
                band_rows: &[],
                log_y: false,
            },
            &runner.series,
            |frame, x, _| {
                if i == 0 {
                    frame.polylines.extend(limit_lines(&limits, x));
                }
            },
        );
    }
}

/// One plot over the whole view when `only` picks it (short views), else three stacked.
fn stacked(rect: Rect, only: Option<usize>) -> [Rect; 3] {
    let h = rect.height() / 3.0;
    std::array::from_fn(|i| match only {
        Some(k) if k == i => rect,
        Some(_) => Rect::NOTHING,
        None => Rect::from_min_size(
            rect.min + egui::vec2(0.0, h * i as f32),
            egui::vec2(rect.width(), h),
        ),
    })
}

/// The plotted joints' position limits (a URDF's), in degrees.
fn plotted_limits(all: &[Option<[f64; 2]>], chosen: &[usize]) -> Vec<(usize, [f64; 2])> {
    chosen
        .iter()
        .filter_map(|&j| all.get(j).copied().flatten().map(|l| (j, l)))
        .map(|(j, l)| (j, l.map(f64::to_degrees)))
        .collect()
}

/// A dashed line across the visible time range at each limit, in its joint's colour.
fn limit_lines(limits: &[(usize, [f64; 2])], x: [f64; 2]) -> Vec<brazo_render::Polyline> {
    limits
        .iter()
        .flat_map(|&(j, l)| l.map(|y| (j, y)))
        .map(|(j, y)| {
            let mut color = joint_color(j);
            color[3] *= 0.7;
            brazo_render::Polyline {
                points: vec![[x[0] as f32, y as f32], [x[1] as f32, y as f32]],
                width_px: 1.2,
                color,
                dash_px: Some(5.0),
            }
        })
        .collect()
}

/// The amplitude spectrum of each joint's applied torque, log scale: in a comparison every
/// run's in its colour, one legend entry a run (its joints in one colour, as in the other
/// joint plots).
fn spectrum_ui(
    ui: &mut Ui,
    rect: Rect,
    runs: &super::Runs<'_>,
    cache: &mut crate::spectrum::SpectrumCache,
    chosen: &[usize],
) {
    let shown: Vec<(&crate::runner::Runner, Option<(brazo_render::Rgba, &str)>)> =
        std::iter::once((runs.main, runs.compare))
            .chain(
                runs.others
                    .iter()
                    .map(|o| (o.runner, Some((o.color, o.label)))),
            )
            .collect();
    let mut curves = Vec::new();
    let mut drawn = Vec::new();
    for (run, colour) in shown {
        let store = run.series.lock();
        for &j in chosen {
            let Some(s) = store.series.get(&SeriesKey::Tau(j)) else {
                continue;
            };
            let (color, label) = match colour {
                Some((c, l)) => (c, if j == 0 { l.to_string() } else { String::new() }),
                None => (joint_color(j), format!("|τ{}(f)|", j + 1)),
            };
            let key = (run.series.id(), j);
            drawn.push(key);
            curves.push(crate::mini_plot::Curve {
                points: cache.spectrum(key, store.generation, s).to_vec(),
                color,
                label,
                dots: false,
            });
        }
    }
    cache.retain(&drawn);
    let title = format!(
        "Spectrum of τ, newest {} samples",
        crate::spectrum::MAX_SAMPLES
    );
    crate::mini_plot::mini_plot_ui(
        ui,
        rect,
        &crate::mini_plot::MiniPlot {
            title: &title,
            x_label: "f (Hz)",
            y_label: "N·m",
            log_x: false,
            log_y: true,
            curves,
        },
    );
}

/// The joints the plots draw: `joint` alone when it is one of the arm's, else every joint.
pub fn chosen_joints(dof: usize, joint: Option<usize>) -> Vec<usize> {
    match joint {
        Some(j) if j < dof => vec![j],
        _ => (0..dof).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each limit becomes a dashed line across the visible time range at its value.
    #[test]
    fn a_joints_limits_are_two_dashed_lines_across_the_plot() {
        let lines = limit_lines(&[(3, [-176.0, -4.0])], [0.5, 2.0]);
        assert_eq!(lines.len(), 2);
        for (line, y) in lines.iter().zip([-176.0f32, -4.0]) {
            assert_eq!(line.points, vec![[0.5, y], [2.0, y]]);
            assert!(line.dash_px.is_some());
            assert_eq!(line.color[..3], joint_color(3)[..3]);
        }
    }
}
