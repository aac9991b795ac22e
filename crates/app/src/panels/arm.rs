//! The arm's workspace: links, joints, spoon, the desired pose as a ghost, and tip trails.

use brazo_render::{Capsule, Disc, Length, Outline, Rgba, ViewId};
use egui::{Rect, Ui};

use crate::gpu::TraceSpec;
use crate::plot::{plot_ui, PlotSpec, PlotState, MARKER_COLOR};
use crate::runner::project;
use crate::series::SeriesKey;

/// Link colour (linear); distinctive, so tests can count its pixels (sRGB ≈ 36, 180, 243).
pub const LINK_COLOR: Rgba = [0.017, 0.456, 0.896, 1.0];
/// Joint disc colour.
pub const JOINT_COLOR: Rgba = [0.9, 0.9, 0.9, 1.0];
/// The actual tip trail (sRGB ≈ 255, 221, 0).
pub const TIP_TRAIL_COLOR: Rgba = [1.0, 0.72, 0.0, 1.0];
/// The desired tip trail.
pub const TIP_REF_TRAIL_COLOR: Rgba = [0.6, 0.6, 0.6, 0.8];
const GHOST_COLOR: Rgba = [0.7, 0.7, 0.7, 0.28];
const SPOON_COLOR: Rgba = [0.75, 0.75, 0.8, 1.0];

fn pose_shapes(
    points: &[[f64; 2]],
    link: Rgba,
    joint: Rgba,
    radius_m: f32,
) -> (Vec<Capsule>, Vec<Disc>) {
    let mut capsules = Vec::new();
    let mut discs = Vec::new();
    let f = |p: [f64; 2]| [p[0] as f32, p[1] as f32];
    for w in points.windows(2) {
        capsules.push(Capsule {
            a: f(w[0]),
            b: f(w[1]),
            radius: Length::World(radius_m),
            color: link,
            outline: None,
        });
    }
    for p in &points[..points.len().saturating_sub(1)] {
        discs.push(Disc {
            centre: f(*p),
            radius: Length::World(radius_m * 0.8),
            fill: joint,
            outline: Some(Outline {
                color: [0.1, 0.1, 0.1, joint[3]],
                width_px: 1.0,
            }),
        });
    }
    // The spoon: a handle along the last link and a bowl beyond the tip.
    if let [.., a, b] = points {
        let d = [b[0] - a[0], b[1] - a[1]];
        let n = d[0].hypot(d[1]).max(1e-9);
        let u = [d[0] / n, d[1] / n];
        let l = f64::from(radius_m) * 3.0;
        let bowl = [b[0] + u[0] * l, b[1] + u[1] * l];
        capsules.push(Capsule {
            a: f(*b),
            b: f(bowl),
            radius: Length::World(radius_m * 0.3),
            color: [SPOON_COLOR[0], SPOON_COLOR[1], SPOON_COLOR[2], link[3]],
            outline: None,
        });
        discs.push(Disc {
            centre: f([bowl[0] + u[0] * l * 0.3, bowl[1] + u[1] * l * 0.3]),
            radius: Length::World(radius_m * 0.9),
            fill: [SPOON_COLOR[0], SPOON_COLOR[1], SPOON_COLOR[2], link[3]],
            outline: None,
        });
    }
    (capsules, discs)
}

/// Draws the arm view into `rect`.
pub fn arm_ui(ui: &mut Ui, rect: Rect, state: &mut PlotState, runs: &super::Runs<'_>) {
    let runner = runs.main;
    let session = &runner.session;
    let model = session.model();
    let (q, q_ref) = match session.sample() {
        Ok(s) => (s.q, s.q_ref),
        Err(_) => (vec![0.0; session.dof()], vec![0.0; session.dof()]),
    };
    let pts: Vec<[f64; 2]> = session
        .forward_kinematics(&q)
        .into_iter()
        .map(|p| project(model, p))
        .collect();
    let ghost: Vec<[f64; 2]> = session
        .forward_kinematics(&q_ref)
        .into_iter()
        .map(|p| project(model, p))
        .collect();
    let reach: f64 = pts
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum::<f64>()
        .max(0.05);
    let radius_m = (reach * 0.025) as f32;
    let store = runner.series.lock();
    let marks = super::retune_points(&runner.retune_times_s(), &store, SeriesKey::Tip);
    drop(store);
    let (title, x_label) = match model {
        brazo_sim::scenario::RobotModel::Buap3 => ("Arm (side view)", "radial distance (m)"),
        _ => ("Arm", "x (m)"),
    };
    let spec = PlotSpec {
        view: ViewId(1),
        title,
        x_label,
        y_label: "m",
        legend: if runs.comparing() {
            runs.run_legend()
        } else {
            vec![
                ("tip".into(), TIP_TRAIL_COLOR),
                ("desired tip".into(), TIP_REF_TRAIL_COLOR),
                ("desired pose".into(), [0.7, 0.7, 0.7, 1.0]),
            ]
        },
        traces: [
            vec![TraceSpec::own(SeriesKey::TipRef, TIP_REF_TRAIL_COLOR, 1.5)],
            runs.other_traces(&[SeriesKey::Tip], 1.5),
            vec![TraceSpec::own(
                SeriesKey::Tip,
                runs.main_color(TIP_TRAIL_COLOR),
                2.0,
            )],
        ]
        .concat(),
        data_bounds: ([-reach * 1.1, reach * 1.1], [-reach * 1.1, reach * 1.1]),
        equal_aspect: true,
        markers_x: Vec::new(),
        bands: Vec::new(),
        log_y: false,
    };
    // The other runs' arms, translucent in their colours (same robot model only).
    let others: Vec<(Vec<[f64; 2]>, Rgba)> = runs
        .others
        .iter()
        .filter(|o| o.runner.session.model() == model)
        .filter_map(|o| {
            let s = o.runner.session.sample().ok()?;
            let p = o
                .runner
                .session
                .forward_kinematics(&s.q)
                .into_iter()
                .map(|p| project(model, p))
                .collect();
            Some((p, [o.color[0], o.color[1], o.color[2], 0.55]))
        })
        .collect();
    plot_ui(ui, rect, state, spec, &runner.series, |frame, _, _| {
        for (p, c) in &others {
            let (oc, od) = pose_shapes(p, *c, [0.9, 0.9, 0.9, 0.55], radius_m * 0.8);
            frame.capsules.extend(oc);
            frame.discs.extend(od);
        }
        let (gc, gd) = pose_shapes(&ghost, GHOST_COLOR, GHOST_COLOR, radius_m);
        let (c, d) = pose_shapes(&pts, runs.main_color(LINK_COLOR), JOINT_COLOR, radius_m);
        // The base.
        frame.discs.push(Disc {
            centre: [0.0, 0.0],
            radius: Length::World(radius_m * 1.4),
            fill: [0.25, 0.25, 0.25, 1.0],
            outline: None,
        });
        frame.capsules.extend(gc);
        frame.capsules.extend(c);
        frame.discs.extend(gd);
        frame.discs.extend(d);
        frame.discs.extend(marks.iter().map(|p| Disc {
            centre: *p,
            radius: Length::Px(4.0),
            fill: MARKER_COLOR,
            outline: None,
        }));
    });
}
