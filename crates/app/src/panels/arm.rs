//! The arm's workspace: links, joints, spoon, the desired pose as a ghost, and tip trails.
//!
//! An arm whose base turns about the vertical (buap3) is drawn in 3-D by default (see
//! [`arm3d_ui`]: orbit, pan, zoom, fit), with a "3-D / side" toggle in the view's corner back to
//! the side projection; planar arms are drawn in their plane.

use std::collections::HashMap;

use brazo_render::glam::Vec3;
use brazo_render::{
    ArmPose3d, Box3d, Capsule, Cylinder3d, Disc, Grid3d, Length, Mesh3d, OrbitCamera, Outline,
    Path3d, Rgba, Scene3d, Sphere3d, Triangles, ViewId,
};
use brazo_sim::robot::{PlacedVisual, VisualShape};
use brazo_sim::scenario::RobotModel;
use brazo_sim::session::Session;
use egui::{Align2, Color32, FontId, Pos2, Rect, Sense, Ui, Vec2};

use crate::gpu::{Scene3dCallback, TraceSpec};
use crate::plot::{plot_ui, LegendLayout, PlotSpec, PlotState, MARKER_COLOR};
use crate::runner::project;
use crate::series::{Series, SeriesKey, SeriesStore};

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

/// Draws the arm view into `rect`: in 3-D for an arm whose base turns (unless its toggle shows
/// the side projection), in the plane otherwise.
pub fn arm_ui(ui: &mut Ui, rect: Rect, state: &mut PlotState, runs: &super::Runs<'_>) {
    if !runs.main.session.model().base_rotates() {
        side_ui(ui, rect, state, runs);
        return;
    }
    let id = ui.make_persistent_id("arm 3-D view");
    let mut view: Arm3dView = ui.data_mut(|d| d.remove_temp(id)).unwrap_or_default();
    if view.show_3d {
        arm3d_ui(ui, rect, &mut view, runs);
    } else {
        side_ui(ui, rect, state, runs);
    }
    let has_frames = !runs
        .main
        .session
        .joint_frames(&vec![0.0; runs.main.session.dof()])
        .is_empty();
    view_toggle_ui(ui, rect, &mut view, has_frames);
    ui.data_mut(|d| d.insert_temp(id, view));
}

/// The arm in its plane (planar arms) or projected on its vertical plane (buap3's side view).
fn side_ui(ui: &mut Ui, rect: Rect, state: &mut PlotState, runs: &super::Runs<'_>) {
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
        RobotModel::Buap3 => ("Arm (side view)", "radial distance (m)"),
        _ => ("Arm", "x (m)"),
    };
    let spec = PlotSpec {
        view: ViewId(1),
        title,
        x_label,
        y_label: "m",
        legend: arm_legend(runs),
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
        markers_x: &[],
        bands: &[],
        band_rows: &[],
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

/// The 3-D view's own state, kept in egui's memory between frames.
#[derive(Clone, Debug)]
struct Arm3dView {
    /// 3-D (true) or the side projection.
    show_3d: bool,
    camera: OrbitCamera,
    /// Fit the camera to the workspace every frame (until the user pans or zooms).
    auto_fit: bool,
    /// Draw each joint's frame and axis (arms that have them: those read from URDF).
    frames: bool,
    /// Per recording (store id): its tip paths in 3-D.
    paths: HashMap<u64, TipPaths3d>,
}

impl Default for Arm3dView {
    fn default() -> Self {
        Self {
            show_3d: true,
            camera: OrbitCamera::default(),
            auto_fit: true,
            frames: true,
            paths: HashMap::new(),
        }
    }
}

/// A run's actual and desired tip paths in 3-D, computed from the recorded joint angles with the
/// run's forward kinematics, appended as samples are recorded and recomputed after a reset or a
/// compaction. The recording keeps the tip only in the view's projection, so this is the one
/// place the 3-D path exists; its older, compacted part pairs each joint's group extremes (an
/// approximation), the newest half is exact.
#[derive(Clone, Debug, Default)]
struct TipPaths3d {
    generation: u64,
    compactions: u64,
    tip: Vec<[f32; 3]>,
    tip_ref: Vec<[f32; 3]>,
}

impl TipPaths3d {
    fn sync(&mut self, session: &Session, store: &SeriesStore) {
        let curves = |key: fn(usize) -> SeriesKey| -> Option<Vec<&Series>> {
            (0..session.dof())
                .map(|j| store.series.get(&key(j)))
                .collect()
        };
        let q = curves(SeriesKey::Q);
        let q_ref = curves(SeriesKey::QRef);
        let compactions = q
            .as_ref()
            .and_then(|c| c.first())
            .map_or(0, |s| s.compactions);
        let len = |c: &Option<Vec<&Series>>| {
            c.as_ref()
                .and_then(|c| c.iter().map(|s| s.points.len()).min())
                .unwrap_or(0)
        };
        let (n, n_ref) = (len(&q), len(&q_ref));
        if store.generation != self.generation
            || compactions != self.compactions
            || n < self.tip.len()
            || n_ref < self.tip_ref.len()
        {
            *self = Self {
                generation: store.generation,
                compactions,
                ..Self::default()
            };
        }
        for (path, curves, n) in [(&mut self.tip, &q, n), (&mut self.tip_ref, &q_ref, n_ref)] {
            if let Some(curves) = curves {
                let from = path.len();
                path.extend((from..n).map(|i| tip_at(session, curves, i)));
            }
        }
    }
}

/// The tip at recorded sample `i` of the joint-angle curves (degrees); NaN where there is none.
fn tip_at(session: &Session, curves: &[&Series], i: usize) -> [f32; 3] {
    let q: Vec<f64> = curves
        .iter()
        .map(|s| f64::from(s.points[i][1]).to_radians())
        .collect();
    session
        .forward_kinematics(&q)
        .last()
        .map_or([f32::NAN; 3], |p| p.map(|v| v as f32))
}

fn joints_f32(session: &Session, q: &[f64]) -> Vec<[f32; 3]> {
    session
        .forward_kinematics(q)
        .into_iter()
        .map(|p| p.map(|v| v as f32))
        .collect()
}

/// Linear RGBA of an egui colour.
fn linear(c: Color32) -> Rgba {
    egui::Rgba::from(c).to_array()
}

const TITLE_PX: f32 = 18.0;

/// The arm views' legend: each run in compare mode, else the tip, its reference and the pose.
fn arm_legend(runs: &super::Runs<'_>) -> Vec<(String, Rgba)> {
    if runs.comparing() {
        runs.run_legend()
    } else {
        vec![
            ("tip".into(), TIP_TRAIL_COLOR),
            ("desired tip".into(), TIP_REF_TRAIL_COLOR),
            ("desired pose".into(), [0.7, 0.7, 0.7, 1.0]),
        ]
    }
}
const ARM3D_TITLE: &str = "Arm (3-D)  [m, grid 0.1 m]";

/// The arm in 3-D: drag orbits, right/middle-drag or Shift-drag pans, scroll zooms, a
/// double-click fits the workspace again.
fn arm3d_ui(ui: &mut Ui, rect: Rect, view: &mut Arm3dView, runs: &super::Runs<'_>) {
    let legend = LegendLayout::new(ui.painter(), rect, ARM3D_TITLE, &arm_legend(runs));
    let inner = Rect::from_min_max(
        rect.min + Vec2::new(2.0, TITLE_PX + legend.extra_top()),
        rect.max - Vec2::new(2.0, 2.0),
    );
    let response = ui.interact(
        inner,
        ui.make_persistent_id("arm 3-D drag"),
        Sense::click_and_drag(),
    );
    camera_input(ui, &response, inner, view);

    let scene = scene(ui, runs, view, inner);
    let painter = ui.painter_at(rect);
    painter.add(egui_wgpu::Callback::new_paint_callback(
        inner,
        Scene3dCallback {
            view: ViewId(1),
            rect: inner,
            scene,
        },
    ));

    let visuals = ui.visuals();
    let text_color = visuals.text_color();
    painter.text(
        Pos2::new(rect.left() + 2.0, rect.top() + 1.0),
        Align2::LEFT_TOP,
        ARM3D_TITLE,
        FontId::proportional(12.0),
        text_color,
    );
    painter.text(
        inner.left_bottom() + Vec2::new(4.0, -4.0),
        Align2::LEFT_BOTTOM,
        "drag: orbit · right-drag: pan · scroll: zoom · double-click: fit",
        FontId::proportional(10.0),
        visuals.weak_text_color(),
    );
    legend.paint(&painter, text_color);
}

fn camera_input(ui: &Ui, response: &egui::Response, inner: Rect, view: &mut Arm3dView) {
    let camera = &mut view.camera;
    if response.double_clicked() {
        view.auto_fit = true;
    }
    let d = response.drag_delta();
    if d != Vec2::ZERO {
        let shift = ui.input(|i| i.modifiers.shift);
        let pan = response.dragged_by(egui::PointerButton::Secondary)
            || response.dragged_by(egui::PointerButton::Middle)
            || (shift && response.dragged_by(egui::PointerButton::Primary));
        if pan {
            view.auto_fit = false;
            let m = camera.metres_per_px([inner.width(), inner.height()]);
            camera.pan(-d.x * m, d.y * m);
        } else if response.dragged_by(egui::PointerButton::Primary) {
            camera.orbit(-d.x * 0.01, d.y * 0.01);
        }
    }
    if response.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y + i.smooth_scroll_delta.x);
        let factor = ui.input(egui::InputState::zoom_delta) * (scroll * 0.002).exp();
        if (factor - 1.0).abs() > 1e-6 {
            view.auto_fit = false;
            camera.zoom(factor);
        }
    }
}

/// Everything the 3-D view shows, in metres, z up, the base at the origin.
fn scene(ui: &Ui, runs: &super::Runs<'_>, view: &mut Arm3dView, inner: Rect) -> Scene3d {
    let runner = runs.main;
    let session = &runner.session;
    let (q, q_ref) = match session.sample() {
        Ok(s) => (s.q, s.q_ref),
        Err(_) => (vec![0.0; session.dof()], vec![0.0; session.dof()]),
    };
    let joints = joints_f32(session, &q);
    let arm_visuals = session.robot_visuals(&q);
    // The chain's length, or the farthest corner of its meshes where they reach farther.
    let reach = joints
        .windows(2)
        .map(|w| Vec3::from(w[0]).distance(Vec3::from(w[1])))
        .sum::<f32>()
        .max(mesh_reach(session, &arm_visuals))
        .max(0.05);
    let radius_m = reach * 0.03;
    // The floor lies under everything the arm can reach (buap3 hangs from its base).
    let floor_z = -reach * 1.05;
    let base_top = reach * 0.09;
    // The seed arms hang from their base or lie in a plane; an arm read from URDF may stand
    // up to its full reach (the double pendulum's links point up at q = 0).
    let top = if session.scenario().robot.source.is_some() {
        reach
    } else {
        base_top
    };
    if view.auto_fit {
        view.camera
            .fit([-reach, -reach, floor_z], [reach, reach, top]);
        view.camera.zoom(1.3);
    }
    let visuals = ui.visuals();
    let (background, grid, axis) = if visuals.dark_mode {
        (
            Color32::from_gray(18),
            [0.05, 0.05, 0.055, 1.0],
            [0.13, 0.13, 0.14, 1.0],
        )
    } else {
        (
            Color32::from_gray(250),
            [0.7, 0.7, 0.7, 1.0],
            [0.45, 0.45, 0.45, 1.0],
        )
    };
    let mut scene = Scene3d {
        camera: view.camera,
        background: linear(background),
        grid: Some(Grid3d {
            centre_m: [0.0, 0.0],
            z_m: floor_z,
            half_extent_m: (reach * 1.2 * 10.0).ceil() / 10.0,
            spacing_m: 0.1,
            color: grid,
            axis_color: axis,
            width_px: 1.0,
        }),
        ..Scene3d::default()
    };
    // The base: a motor housing above the shoulder; for an arm whose first joint stands away
    // from its root's origin (an arm read from URDF: the Panda's shoulder 0.333 m up), a column
    // from the origin to that joint, so that the arm stands on its base.
    let first = joints.first().copied().unwrap_or([0.0; 3]);
    let top = if Vec3::from(first).length() > base_top {
        first
    } else {
        [0.0, 0.0, base_top]
    };
    scene.cylinders.push(Cylinder3d {
        a_m: [0.0, 0.0, 0.0],
        b_m: top,
        radius_m: radius_m * 2.2,
        color: [0.25, 0.25, 0.25, 1.0],
    });

    let link_px = 2.0 * radius_m / view.camera.metres_per_px([inner.width(), inner.height()]);
    shadow(
        &mut scene,
        &joints,
        floor_z + 0.002 * reach,
        link_px,
        visuals.dark_mode,
    );
    run_paths(&mut scene, view, runs, radius_m);

    // The arm (its file's visuals where it has them), the spoon, the ghost.
    spoon(&mut scene, &joints, radius_m);
    let visuals = arm_visuals;
    let link_color = runs.main_color(LINK_COLOR);
    let drawn = push_visuals(&mut scene, session, &visuals, link_color, !runs.comparing());
    // The links as capsules, unless the file's visuals draw them all (a mesh whose file was not
    // found or not read is not drawn: an arm with one keeps its capsules).
    let capsules = visuals.is_empty() || drawn < visuals.len();
    scene.arms.push(ArmPose3d {
        joints_m: joints,
        link_radius_m: radius_m,
        joint_radius_m: radius_m * 1.3,
        link_color: if capsules { link_color } else { [0.0; 4] },
        joint_color: JOINT_COLOR,
    });
    if view.frames {
        joint_frames(&mut scene, &session.joint_frames(&q), reach);
    }
    scene.arms.push(ArmPose3d::ghost(
        joints_f32(session, &q_ref),
        [0.7, 0.7, 0.7, 1.0],
        radius_m,
    ));
    scene
}

/// Each joint's frame (its x, y, z axes in light red, green, blue) and its axis (magenta,
/// through the joint), `0.15 reach` long: pale enough that no test or user mistakes them
/// for a link's colour.
fn joint_frames(scene: &mut Scene3d, frames: &[brazo_sim::robot::JointFrame], reach: f32) {
    const AXES: [Rgba; 3] = [
        [0.75, 0.3, 0.3, 1.0],
        [0.3, 0.75, 0.3, 1.0],
        [0.3, 0.4, 0.85, 1.0],
    ];
    let len = 0.15 * reach;
    for f in frames {
        let o = Vec3::from(f.origin_m.map(|x| x as f32));
        let a = Vec3::from(f.axis.map(|x| x as f32));
        // The axis first: the frame's lines are drawn over it.
        scene.paths.push(Path3d {
            points_m: vec![(o - a * len * 1.3).into(), (o + a * len * 1.3).into()],
            color: [0.85, 0.3, 0.85, 1.0],
            width_px: if f.prismatic { 5.0 } else { 3.0 },
        });
        for (k, color) in AXES.iter().enumerate() {
            let r = f.rotation;
            let dir = Vec3::new(r[0][k] as f32, r[1][k] as f32, r[2][k] as f32) * len;
            scene.paths.push(Path3d {
                points_m: vec![o.into(), (o + dir).into()],
                color: *color,
                width_px: 2.0,
            });
        }
    }
}

/// How far from the origin the corners of the boxes around the arm's meshes lie, as placed
/// (0 without meshes).
fn mesh_reach(session: &Session, visuals: &[PlacedVisual]) -> f32 {
    let mut far = 0.0f32;
    for v in visuals {
        let VisualShape::Mesh { filename, scale } = &v.shape else {
            continue;
        };
        let Some(mesh) = session.robot_mesh(filename) else {
            continue;
        };
        let [lo, hi] = mesh.bounds();
        let r = v.rotation.map(|row| Vec3::from(row.map(|x| x as f32)));
        let o = Vec3::from(v.origin_m.map(|x| x as f32));
        for k in 0..8 {
            let c = Vec3::new(
                if k & 1 == 0 { lo[0] } else { hi[0] } * scale[0] as f32,
                if k & 2 == 0 { lo[1] } else { hi[1] } * scale[1] as f32,
                if k & 4 == 0 { lo[2] } else { hi[2] } * scale[2] as f32,
            );
            let p = o + Vec3::new(r[0].dot(c), r[1].dot(c), r[2].dot(c));
            if p.is_finite() {
                far = far.max(p.length());
            }
        }
    }
    far
}

/// Pushes the visuals that can be drawn (boxes, cylinders, spheres, and the meshes whose STL file
/// the session found and read), in the file's colours when `file_colors` (else `fallback`, the
/// run's colour); returns how many.
fn push_visuals(
    scene: &mut Scene3d,
    session: &Session,
    visuals: &[PlacedVisual],
    fallback: Rgba,
    file_colors: bool,
) -> usize {
    let mut drawn = 0;
    for v in visuals {
        let color = match v.rgba.filter(|_| file_colors) {
            // URDF colours are sRGB-like: linearise them as egui does.
            Some(c) => {
                let u = c.map(|x| (x * 255.0).round() as u8);
                egui::Rgba::from(Color32::from_rgba_unmultiplied(u[0], u[1], u[2], u[3])).to_array()
            }
            None => fallback,
        };
        let r = v.rotation.map(|row| row.map(|x| x as f32));
        let o = Vec3::from(v.origin_m.map(|x| x as f32));
        match &v.shape {
            VisualShape::Box { size_m } => scene.boxes.push(Box3d {
                centre_m: o.into(),
                rotation: r,
                size_m: size_m.map(|x| x as f32),
                color,
            }),
            VisualShape::Cylinder { radius_m, length_m } => {
                // URDF's cylinder: along its frame's z, centred.
                let half = Vec3::new(r[0][2], r[1][2], r[2][2]) * (*length_m as f32 * 0.5);
                scene.cylinders.push(Cylinder3d {
                    a_m: (o - half).into(),
                    b_m: (o + half).into(),
                    radius_m: *radius_m as f32,
                    color,
                });
            }
            VisualShape::Sphere { radius_m } => scene.spheres.push(Sphere3d {
                centre_m: o.into(),
                radius_m: *radius_m as f32,
                color,
            }),
            VisualShape::Mesh { filename, scale } => {
                let Some(mesh) = session.robot_mesh(filename) else {
                    continue;
                };
                scene.meshes.push(Mesh3d {
                    triangles: Triangles(mesh.triangles.clone()),
                    scale: scale.map(|x| x as f32),
                    rotation: r,
                    origin_m: o.into(),
                    color,
                });
            }
        }
        drawn += 1;
    }
    drawn
}

/// The arm's shadow on the floor (at `shadow_z`) and a drop line from the tip; pushed before the
/// tip paths, over which it must not be drawn (lines are drawn in order, not depth sorted among
/// themselves).
fn shadow(scene: &mut Scene3d, joints: &[[f32; 3]], shadow_z: f32, link_px: f32, dark_mode: bool) {
    scene.paths.push(Path3d {
        points_m: joints.iter().map(|p| [p[0], p[1], shadow_z]).collect(),
        color: [0.0, 0.0, 0.0, if dark_mode { 0.7 } else { 0.25 }],
        width_px: link_px.clamp(1.0, 40.0),
    });
    if let Some(tip) = joints.last() {
        scene.paths.push(Path3d {
            points_m: vec![*tip, [tip[0], tip[1], shadow_z]],
            color: [0.5, 0.5, 0.5, 0.5],
            width_px: 1.0,
        });
    }
}

/// Tip paths (the desired one, the other runs', the selected run's on top), the other runs'
/// arms and the retune marks.
fn run_paths(scene: &mut Scene3d, view: &mut Arm3dView, runs: &super::Runs<'_>, radius_m: f32) {
    let runner = runs.main;
    let model = runner.session.model();
    let mut seen = Vec::new();
    let mut paths = |r: &crate::runner::Runner| -> (Vec<[f32; 3]>, Vec<[f32; 3]>) {
        let store = r.series.lock();
        let id = r.series.id();
        seen.push(id);
        let p = view.paths.entry(id).or_default();
        p.sync(&r.session, &store);
        (p.tip.clone(), p.tip_ref.clone())
    };
    let (tip, tip_ref) = paths(runner);
    let others: Vec<_> = runs
        .others
        .iter()
        .filter(|o| o.runner.session.model() == model)
        .map(|o| (o, paths(o.runner).0))
        .collect();
    view.paths.retain(|id, _| seen.contains(id));
    scene.paths.push(Path3d {
        points_m: tip_ref,
        color: TIP_REF_TRAIL_COLOR,
        width_px: 1.5,
    });
    for (o, tip) in others {
        scene.paths.push(Path3d {
            points_m: tip,
            color: o.color,
            width_px: 1.5,
        });
        if let Ok(s) = o.runner.session.sample() {
            let (c, j) = (o.color, [0.9, 0.9, 0.9, 0.55]);
            scene.arms.push(ArmPose3d {
                joints_m: joints_f32(&o.runner.session, &s.q),
                link_radius_m: radius_m * 0.8,
                joint_radius_m: radius_m,
                link_color: [c[0], c[1], c[2], 0.55],
                joint_color: j,
            });
        }
    }
    // Retune marks on the tip path.
    let store = runner.series.lock();
    for t in runner.retune_times_s() {
        if let Some(p) = super::sample_index_at(&store, t).and_then(|i| tip.get(i)) {
            scene.spheres.push(Sphere3d {
                centre_m: *p,
                radius_m: radius_m * 0.5,
                color: MARKER_COLOR,
            });
        }
    }
    drop(store);
    scene.paths.push(Path3d {
        points_m: tip,
        color: runs.main_color(TIP_TRAIL_COLOR),
        width_px: 2.0,
    });
}

/// The spoon: a handle along the last link beyond the tip and a bowl at its end.
fn spoon(scene: &mut Scene3d, joints: &[[f32; 3]], radius_m: f32) {
    let [.., a, b] = joints else {
        return;
    };
    let (a, b) = (Vec3::from(*a), Vec3::from(*b));
    let u = (b - a).normalize_or_zero();
    let l = radius_m * 3.0;
    let bowl = b + u * l;
    scene.cylinders.push(Cylinder3d {
        a_m: b.into(),
        b_m: bowl.into(),
        radius_m: radius_m * 0.3,
        color: SPOON_COLOR,
    });
    scene.spheres.push(Sphere3d {
        centre_m: (bowl + u * l * 0.3).into(),
        radius_m: radius_m * 0.9,
        color: SPOON_COLOR,
    });
}

/// The "3-D / side" toggle in the view's bottom-right corner (above the side view's x axis).
fn view_toggle_ui(ui: &mut Ui, rect: Rect, view: &mut Arm3dView, has_frames: bool) {
    let with_frames = has_frames && view.show_3d;
    let size = Vec2::new(if with_frames { 146.0 } else { 84.0 }, 20.0);
    let corner = Rect::from_min_size(rect.right_bottom() - Vec2::new(12.0, 34.0) - size, size);
    let backing = if ui.visuals().dark_mode {
        Color32::from_black_alpha(160)
    } else {
        Color32::from_white_alpha(200)
    };
    ui.painter().rect_filled(corner, 3.0, backing);
    ui.scope_builder(
        egui::UiBuilder::new()
            .max_rect(corner.shrink(1.0))
            .layout(egui::Layout::left_to_right(egui::Align::Center)),
        |ui| {
            ui.spacing_mut().item_spacing.x = 2.0;
            if with_frames {
                ui.toggle_value(&mut view.frames, "frames").on_hover_text(
                    "Each joint's frame (x, y, z: red, green, blue) and its axis (magenta)",
                );
                ui.separator();
            }
            ui.selectable_value(&mut view.show_3d, true, "3-D")
                .on_hover_text(
                    "Perspective view: drag to orbit, right-drag to pan, scroll to zoom",
                );
            ui.selectable_value(&mut view.show_3d, false, "side")
                .on_hover_text("Side view: the arm projected on its vertical plane");
        },
    );
}
