//! A 3-D scene (z up, metres): an orbit camera and the CPU-side description of what to draw —
//! arm poses (links as cylinders, joints as spheres), free spheres and cylinders, 3-D line
//! strips (tip paths) and a ground grid. [`crate::Scene3dRenderer`] draws it with a depth buffer.
//!
//! Everything here is plain data, rebuilt every frame by the app; [`Scene3d::geometry`] turns it
//! into instances, skipping what cannot be drawn (non-finite points, zero-length links,
//! non-positive radii) and bounding what could grow without limit (see the `MAX_*` constants).

use std::sync::Arc;

use glam::{Mat4, Vec3};

use crate::Rgba;

/// An orbit camera around `target`: `yaw_rad` about the world z axis (0 looks from +x towards
/// the target), `pitch_rad` above the horizontal plane (positive looks down onto the scene),
/// `distance_m` from the target. Right-handed, z up; perspective with [`Self::FOV_RAD`] across
/// the shorter side of the view.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct OrbitCamera {
    pub target: [f32; 3],
    pub yaw_rad: f32,
    pub pitch_rad: f32,
    pub distance_m: f32,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        Self {
            target: [0.0; 3],
            yaw_rad: -60f32.to_radians(),
            pitch_rad: 25f32.to_radians(),
            distance_m: 2.0,
        }
    }
}

impl OrbitCamera {
    /// Field of view across the shorter side of the view (vertical in a wide view).
    pub const FOV_RAD: f32 = 40.0 * std::f32::consts::PI / 180.0;
    /// The pitch stays within ± this (just short of the poles, where "up" is undefined).
    pub const MAX_PITCH_RAD: f32 = 89.0 * std::f32::consts::PI / 180.0;
    /// [`Self::zoom`] keeps the distance in `MIN_DISTANCE_M..=MAX_DISTANCE_M`.
    pub const MIN_DISTANCE_M: f32 = 0.01;
    pub const MAX_DISTANCE_M: f32 = 1000.0;

    /// A camera looking at the middle of the box `lo`–`hi` from the default direction, at the
    /// distance where the box's bounding sphere fills the view (see [`Self::fit`]).
    pub fn fitted(lo: [f32; 3], hi: [f32; 3]) -> Self {
        let mut c = Self::default();
        c.fit(lo, hi);
        c
    }

    /// Turns the camera about the target: `d_yaw_rad` about the vertical, `d_pitch_rad` up or
    /// down (clamped to ± [`Self::MAX_PITCH_RAD`]). The distance to the target is unchanged.
    /// Non-finite inputs are ignored.
    pub fn orbit(&mut self, d_yaw_rad: f32, d_pitch_rad: f32) {
        if d_yaw_rad.is_finite() {
            self.yaw_rad = (self.yaw_rad + d_yaw_rad).rem_euclid(std::f32::consts::TAU);
        }
        if d_pitch_rad.is_finite() {
            self.pitch_rad =
                (self.pitch_rad + d_pitch_rad).clamp(-Self::MAX_PITCH_RAD, Self::MAX_PITCH_RAD);
        }
    }

    /// Moves towards the target by `factor` (> 1 zooms in, < 1 out): the distance becomes
    /// `distance / factor`, clamped to `MIN_DISTANCE_M..=MAX_DISTANCE_M`. A factor that is not
    /// positive and finite is ignored.
    pub fn zoom(&mut self, factor: f32) {
        if factor > 0.0 && factor.is_finite() {
            self.distance_m =
                (self.distance_m / factor).clamp(Self::MIN_DISTANCE_M, Self::MAX_DISTANCE_M);
        }
    }

    /// Moves the target (and the camera with it) in the view plane: `right_m` along the view's
    /// right, `up_m` along its up (world units; see [`Self::metres_per_px`] for a drag in
    /// pixels). Non-finite inputs are ignored.
    pub fn pan(&mut self, right_m: f32, up_m: f32) {
        if !(right_m.is_finite() && up_m.is_finite()) {
            return;
        }
        let (right, up) = self.right_up();
        let t = Vec3::from(self.target) + right * right_m + up * up_m;
        if t.is_finite() {
            self.target = t.into();
        }
    }

    /// World length of one pixel at the target's depth, in a view `viewport_px` large.
    pub fn metres_per_px(&self, viewport_px: [f32; 2]) -> f32 {
        let short = viewport_px[0].min(viewport_px[1]).max(1.0);
        2.0 * self.distance_m * (0.5 * Self::FOV_RAD).tan() / short
    }

    /// Looks at the middle of the box `lo`–`hi` from the current direction, at the distance where
    /// its bounding sphere just fits the view's shorter side. Non-finite or inverted boxes are
    /// ignored; an empty box (a point) gets a radius of 0.05 m.
    pub fn fit(&mut self, lo: [f32; 3], hi: [f32; 3]) {
        let (lo, hi) = (Vec3::from(lo), Vec3::from(hi));
        if !(lo.is_finite() && hi.is_finite() && lo.cmple(hi).all()) {
            return;
        }
        let radius = (0.5 * (hi - lo).length()).max(0.05);
        self.target = (0.5 * (lo + hi)).into();
        self.distance_m = (radius / (0.5 * Self::FOV_RAD).sin())
            .clamp(Self::MIN_DISTANCE_M, Self::MAX_DISTANCE_M);
    }

    /// The camera's position.
    pub fn eye(&self) -> [f32; 3] {
        (Vec3::from(self.target) + self.back() * self.distance_m).into()
    }

    /// Unit vector from the target towards the camera.
    fn back(&self) -> Vec3 {
        let finite = |v: f32| if v.is_finite() { v } else { 0.0 };
        let (sy, cy) = finite(self.yaw_rad).sin_cos();
        let pitch = finite(self.pitch_rad).clamp(-Self::MAX_PITCH_RAD, Self::MAX_PITCH_RAD);
        let (sp, cp) = pitch.sin_cos();
        Vec3::new(cp * cy, cp * sy, sp)
    }

    /// The view's right and up unit vectors in world space.
    fn right_up(&self) -> (Vec3, Vec3) {
        let back = self.back();
        let right = Vec3::Z.cross(back).normalize_or(Vec3::Y);
        (right, back.cross(right))
    }

    /// `clip_from_world` for a view of `aspect` = width / height: right-handed, depth 0 (near)
    /// to 1 (far), z up. Near and far planes follow the distance (1/50 and 50 times it).
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        let aspect = if aspect > 0.0 && aspect.is_finite() {
            aspect
        } else {
            1.0
        };
        let half = 0.5 * Self::FOV_RAD;
        // The field of view spans the shorter side: narrow views widen their vertical one.
        let fov_y = if aspect >= 1.0 {
            Self::FOV_RAD
        } else {
            2.0 * (half.tan() / aspect).atan()
        };
        let d = self
            .distance_m
            .clamp(Self::MIN_DISTANCE_M, Self::MAX_DISTANCE_M);
        let target = Vec3::from(self.target);
        let view = glam::camera::rh::view::look_at_mat4(target + self.back() * d, target, Vec3::Z);
        // wgpu's clip space: depth 0..1, y up (Direct3D's convention).
        glam::camera::rh::proj::directx::perspective(fov_y, aspect, d / 50.0, d * 50.0) * view
    }

    /// Unit vector from the scene towards the key light: above, to the left of and behind the
    /// camera, so the side of every shape that faces the viewer is lit.
    pub fn light_dir(&self) -> [f32; 3] {
        let (right, up) = self.right_up();
        (0.6 * self.back() - 0.45 * right + 0.65 * up)
            .normalize_or(Vec3::Z)
            .into()
    }
}

/// One arm's pose: links as cylinders between consecutive points, a sphere at every point but
/// the last (the tip). A colour with alpha below 1 is drawn translucent (a ghost).
#[derive(Clone, PartialEq, Debug)]
pub struct ArmPose3d {
    /// Joint positions, base first, tip last (m).
    pub joints_m: Vec<[f32; 3]>,
    pub link_radius_m: f32,
    pub joint_radius_m: f32,
    pub link_color: Rgba,
    pub joint_color: Rgba,
}

impl ArmPose3d {
    /// The desired pose drawn as a ghost: lighter than `color` and translucent.
    pub fn ghost(joints_m: Vec<[f32; 3]>, color: Rgba, link_radius_m: f32) -> Self {
        let light = |c: f32| c + (1.0 - c) * 0.6;
        let c = [light(color[0]), light(color[1]), light(color[2]), 0.45];
        Self {
            joints_m,
            link_radius_m,
            joint_radius_m: link_radius_m * 1.25,
            link_color: c,
            joint_color: c,
        }
    }
}

/// A sphere (a marker, the spoon's bowl).
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct Sphere3d {
    pub centre_m: [f32; 3],
    pub radius_m: f32,
    pub color: Rgba,
}

/// A closed cylinder from `a_m` to `b_m` (the base, the spoon's handle).
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct Cylinder3d {
    pub a_m: [f32; 3],
    pub b_m: [f32; 3],
    pub radius_m: f32,
    pub color: Rgba,
}

/// A box (a URDF visual): its centre, its axes in the world (`rotation`, row-major: the
/// box's coordinates → world) and its edge lengths along them.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct Box3d {
    pub centre_m: [f32; 3],
    pub rotation: [[f32; 3]; 3],
    pub size_m: [f32; 3],
    pub color: Rgba,
}

/// Triangles shared by the scenes that draw them and the renderer's GPU copy of them (one a
/// distinct `Arc`, uploaded once). Two are equal when they are the same `Arc`.
#[derive(Clone, Debug)]
pub struct Triangles(pub Arc<[[[f32; 3]; 3]]>);

impl PartialEq for Triangles {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

/// A triangle mesh (a URDF visual's STL file) placed in the world: a corner `p` of the mesh is
/// drawn at `origin_m + rotation · (scale ∘ p)` (`rotation` row-major, as [`Box3d`]'s). Both
/// sides of its triangles are lit (files do not all wind them alike).
#[derive(Clone, PartialEq, Debug)]
pub struct Mesh3d {
    pub triangles: Triangles,
    pub scale: [f32; 3],
    pub rotation: [[f32; 3]; 3],
    pub origin_m: [f32; 3],
    pub color: Rgba,
}

/// A 3-D line strip of constant width in pixels (a tip path), depth tested. A non-finite point
/// breaks the strip; a strip of more than [`Scene3d::MAX_PATH_POINTS`] points is decimated.
#[derive(Clone, PartialEq, Debug)]
pub struct Path3d {
    pub points_m: Vec<[f32; 3]>,
    pub color: Rgba,
    pub width_px: f32,
}

/// Ground grid: lines parallel to x and y at multiples of `spacing_m` from `centre_m`, out to
/// `half_extent_m` on each side, in the horizontal plane `z = z_m`. At most
/// [`Scene3d::MAX_GRID_LINES_PER_AXIS`] lines per axis: a denser grid has its spacing multiplied
/// by the smallest integer that fits.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct Grid3d {
    pub centre_m: [f32; 2],
    pub z_m: f32,
    pub half_extent_m: f32,
    pub spacing_m: f32,
    pub color: Rgba,
    /// The two lines through `centre_m` (the axes).
    pub axis_color: Rgba,
    pub width_px: f32,
}

/// A whole 3-D view: camera, background and contents. Drawing order: opaque shapes, lines,
/// translucent shapes (colour alpha < 1), all depth tested.
#[derive(Clone, PartialEq, Debug, Default)]
pub struct Scene3d {
    pub camera: OrbitCamera,
    /// Linear RGBA the view is cleared to.
    pub background: Rgba,
    pub arms: Vec<ArmPose3d>,
    pub spheres: Vec<Sphere3d>,
    pub cylinders: Vec<Cylinder3d>,
    pub boxes: Vec<Box3d>,
    pub meshes: Vec<Mesh3d>,
    pub paths: Vec<Path3d>,
    pub grid: Option<Grid3d>,
}

/// What a scene's geometry came to (after skipping and decimation).
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
pub struct Scene3dStats {
    pub cylinders: usize,
    pub spheres: usize,
    pub boxes: usize,
    /// Triangle meshes, and their triangles.
    pub meshes: usize,
    pub mesh_triangles: usize,
    pub line_segments: usize,
}

/// One cylinder or sphere: `world_from_unit` (columns) and the colour (linear, straight alpha).
#[repr(C)]
#[derive(Clone, Copy, PartialEq, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct MeshInstance {
    pub model: [[f32; 4]; 4],
    pub color: [f32; 4],
}

/// One line segment: `a` (xyz, half width px), `b` (xyz, unused), colour (linear, straight).
#[repr(C)]
#[derive(Clone, Copy, PartialEq, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct LineInstance {
    pub a: [f32; 4],
    pub b: [f32; 4],
    pub color: [f32; 4],
}

/// A vertex of a lit mesh: its position and normal (the unit meshes', and the file meshes',
/// which carry their triangle's normal).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct MeshVertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
}

/// One placed triangle mesh: its triangles and its instance (`world_from_mesh`, colour).
#[derive(Clone, Debug)]
pub(crate) struct PlacedMesh {
    pub triangles: Triangles,
    pub instance: MeshInstance,
}

/// A scene turned into instances, in drawing order.
#[derive(Clone, Debug, Default)]
pub(crate) struct Geometry {
    pub opaque_cylinders: Vec<MeshInstance>,
    pub opaque_spheres: Vec<MeshInstance>,
    pub translucent_cylinders: Vec<MeshInstance>,
    pub translucent_spheres: Vec<MeshInstance>,
    pub opaque_boxes: Vec<MeshInstance>,
    pub translucent_boxes: Vec<MeshInstance>,
    pub opaque_meshes: Vec<PlacedMesh>,
    pub translucent_meshes: Vec<PlacedMesh>,
    pub lines: Vec<LineInstance>,
}

impl Geometry {
    pub fn stats(&self) -> Scene3dStats {
        Scene3dStats {
            cylinders: self.opaque_cylinders.len() + self.translucent_cylinders.len(),
            spheres: self.opaque_spheres.len() + self.translucent_spheres.len(),
            boxes: self.opaque_boxes.len() + self.translucent_boxes.len(),
            meshes: self.opaque_meshes.len() + self.translucent_meshes.len(),
            mesh_triangles: self
                .opaque_meshes
                .iter()
                .chain(&self.translucent_meshes)
                .map(|m| m.triangles.0.len())
                .sum(),
            line_segments: self.lines.len(),
        }
    }

    fn mesh_count(&self) -> usize {
        self.opaque_cylinders.len()
            + self.opaque_spheres.len()
            + self.translucent_cylinders.len()
            + self.translucent_spheres.len()
            + self.opaque_boxes.len()
            + self.translucent_boxes.len()
            + self.opaque_meshes.len()
            + self.translucent_meshes.len()
    }

    fn push_mesh(&mut self, m: &Mesh3d) {
        if self.mesh_count() >= Scene3d::MAX_MESH_INSTANCES || !visible(m.color) {
            return;
        }
        let c = Vec3::from(m.origin_m);
        let r = m.rotation;
        let scaled = m.scale.iter().all(|s| s.is_finite() && *s != 0.0);
        let finite = r.iter().flatten().all(|x| x.is_finite());
        if !(c.is_finite() && scaled && finite) || m.triangles.0.is_empty() {
            return;
        }
        let axis = |k: usize| Vec3::new(r[0][k], r[1][k], r[2][k]) * m.scale[k];
        let model = [
            axis(0).extend(0.0).into(),
            axis(1).extend(0.0).into(),
            axis(2).extend(0.0).into(),
            c.extend(1.0).into(),
        ];
        let placed = PlacedMesh {
            triangles: m.triangles.clone(),
            instance: MeshInstance {
                model,
                color: m.color,
            },
        };
        if m.color[3] < 1.0 {
            self.translucent_meshes.push(placed);
        } else {
            self.opaque_meshes.push(placed);
        }
    }

    fn push_box(&mut self, b: &Box3d) {
        if self.mesh_count() >= Scene3d::MAX_MESH_INSTANCES || !visible(b.color) {
            return;
        }
        let c = Vec3::from(b.centre_m);
        let r = b.rotation;
        let sized = b.size_m.iter().all(|s| radius_ok(*s));
        if !(c.is_finite() && sized && r.iter().flatten().all(|x| x.is_finite())) {
            return;
        }
        // Columns: the box's axes scaled by its edges (the unit cube is centred).
        let axis = |k: usize| Vec3::new(r[0][k], r[1][k], r[2][k]) * b.size_m[k];
        let model = [
            axis(0).extend(0.0).into(),
            axis(1).extend(0.0).into(),
            axis(2).extend(0.0).into(),
            c.extend(1.0).into(),
        ];
        let inst = MeshInstance {
            model,
            color: b.color,
        };
        if b.color[3] < 1.0 {
            self.translucent_boxes.push(inst);
        } else {
            self.opaque_boxes.push(inst);
        }
    }

    fn push_cylinder(&mut self, a: [f32; 3], b: [f32; 3], radius_m: f32, color: Rgba) {
        if self.mesh_count() >= Scene3d::MAX_MESH_INSTANCES || !visible(color) {
            return;
        }
        let (a, b) = (Vec3::from(a), Vec3::from(b));
        let axis = b - a;
        let length = axis.length();
        if !(a.is_finite() && b.is_finite() && radius_ok(radius_m) && length > MIN_LENGTH_M) {
            return;
        }
        let (x, y) = (axis / length).any_orthonormal_pair();
        let model = [
            (x * radius_m).extend(0.0).into(),
            (y * radius_m).extend(0.0).into(),
            axis.extend(0.0).into(),
            a.extend(1.0).into(),
        ];
        let inst = MeshInstance { model, color };
        if color[3] < 1.0 {
            self.translucent_cylinders.push(inst);
        } else {
            self.opaque_cylinders.push(inst);
        }
    }

    fn push_sphere(&mut self, centre: [f32; 3], radius_m: f32, color: Rgba) {
        if self.mesh_count() >= Scene3d::MAX_MESH_INSTANCES || !visible(color) {
            return;
        }
        let c = Vec3::from(centre);
        if !(c.is_finite() && radius_ok(radius_m)) {
            return;
        }
        let r = radius_m;
        let model = [
            [r, 0.0, 0.0, 0.0],
            [0.0, r, 0.0, 0.0],
            [0.0, 0.0, r, 0.0],
            c.extend(1.0).into(),
        ];
        let inst = MeshInstance { model, color };
        if color[3] < 1.0 {
            self.translucent_spheres.push(inst);
        } else {
            self.opaque_spheres.push(inst);
        }
    }

    fn push_segment(&mut self, a: Vec3, b: Vec3, half_width_px: f32, color: Rgba) {
        if self.lines.len() < Scene3d::MAX_LINE_SEGMENTS && a.is_finite() && b.is_finite() {
            self.lines.push(LineInstance {
                a: a.extend(half_width_px).into(),
                b: b.extend(0.0).into(),
                color,
            });
        }
    }

    fn push_path(&mut self, path: &Path3d) {
        let Some(hw) = half_width_px(path.width_px) else {
            return;
        };
        if !visible(path.color) {
            return;
        }
        let n = path.points_m.len();
        if n < 2 {
            return;
        }
        // Every `stride`-th point, and the last one: at most MAX_PATH_POINTS.
        let stride = (n - 1).div_ceil(Scene3d::MAX_PATH_POINTS - 1).max(1);
        let kept = (0..n)
            .step_by(stride)
            .chain((!(n - 1).is_multiple_of(stride)).then_some(n - 1));
        let mut prev: Option<Vec3> = None;
        for i in kept {
            let p = Vec3::from(path.points_m[i]);
            if !p.is_finite() {
                prev = None;
                continue;
            }
            if let Some(q) = prev {
                self.push_segment(q, p, hw, path.color);
            }
            prev = Some(p);
        }
    }

    fn push_grid(&mut self, g: &Grid3d) {
        let Some(hw) = half_width_px(g.width_px) else {
            return;
        };
        let (cx, cy, z, extent) = (g.centre_m[0], g.centre_m[1], g.z_m, g.half_extent_m);
        if !([cx, cy, z, extent, g.spacing_m]
            .iter()
            .all(|v| v.is_finite())
            && extent > 0.0
            && g.spacing_m > 0.0)
        {
            return;
        }
        let half_lines = (extent / g.spacing_m).floor();
        let max_half = ((Scene3d::MAX_GRID_LINES_PER_AXIS - 1) / 2) as f32;
        let (spacing, half_lines) = if half_lines > max_half {
            let k = (half_lines / max_half).ceil();
            (g.spacing_m * k, (extent / (g.spacing_m * k)).floor())
        } else {
            (g.spacing_m, half_lines)
        };
        let half_lines = half_lines.min(max_half) as i32;
        for i in -half_lines..=half_lines {
            let o = i as f32 * spacing;
            let color = if i == 0 { g.axis_color } else { g.color };
            if !visible(color) {
                continue;
            }
            let x = Vec3::new(cx + o, cy, z);
            let y = Vec3::new(cx, cy + o, z);
            self.push_segment(x - Vec3::Y * extent, x + Vec3::Y * extent, hw, color);
            self.push_segment(y - Vec3::X * extent, y + Vec3::X * extent, hw, color);
        }
    }
}

/// Links shorter than this are not drawn (a shoulder on the base's axis).
const MIN_LENGTH_M: f32 = 1e-7;

fn radius_ok(r: f32) -> bool {
    r > 0.0 && r.is_finite()
}

fn visible(c: Rgba) -> bool {
    c.iter().all(|v| v.is_finite()) && c[3] > 0.0
}

/// Half width in px of a line `width_px` wide, at least half a pixel; `None` when not finite.
fn half_width_px(width_px: f32) -> Option<f32> {
    width_px
        .is_finite()
        .then(|| (0.5 * width_px).clamp(0.5, 64.0))
}

impl Scene3d {
    /// Most points of one path: a longer one keeps every k-th point (and its last), k the
    /// smallest integer that fits.
    pub const MAX_PATH_POINTS: usize = 1 << 14;
    /// Most line segments of a scene (paths and grid together); the rest is left out.
    pub const MAX_LINE_SEGMENTS: usize = 1 << 18;
    /// Most cylinders and spheres of a scene together; the rest is left out.
    pub const MAX_MESH_INSTANCES: usize = 1 << 14;
    /// Most grid lines per axis (odd: the axis line and as many on each side).
    pub const MAX_GRID_LINES_PER_AXIS: usize = 257;

    /// The scene's instances, skipping what cannot be drawn.
    pub(crate) fn geometry(&self) -> Geometry {
        let mut g = Geometry::default();
        for arm in &self.arms {
            for w in arm.joints_m.windows(2) {
                g.push_cylinder(w[0], w[1], arm.link_radius_m, arm.link_color);
            }
            let joints = &arm.joints_m[..arm.joints_m.len().saturating_sub(1)];
            for (i, p) in joints.iter().enumerate() {
                // Coincident joints (a shoulder on the base) are drawn once.
                if i > 0 && joints[i - 1] == *p {
                    continue;
                }
                g.push_sphere(*p, arm.joint_radius_m, arm.joint_color);
            }
        }
        for c in &self.cylinders {
            g.push_cylinder(c.a_m, c.b_m, c.radius_m, c.color);
        }
        for s in &self.spheres {
            g.push_sphere(s.centre_m, s.radius_m, s.color);
        }
        for b in &self.boxes {
            g.push_box(b);
        }
        for m in &self.meshes {
            g.push_mesh(m);
        }
        if let Some(grid) = &self.grid {
            g.push_grid(grid);
        }
        for p in &self.paths {
            g.push_path(p);
        }
        g
    }

    /// What [`crate::Scene3dRenderer`] would draw of this scene.
    pub fn stats(&self) -> Scene3dStats {
        self.geometry().stats()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const WHITE: Rgba = [1.0; 4];

    #[test]
    fn zero_length_links_and_nan_joints_are_skipped() {
        let scene = Scene3d {
            arms: vec![ArmPose3d {
                joints_m: vec![
                    [0.0; 3],
                    [0.0; 3],
                    [0.3, 0.0, -0.2],
                    [f32::NAN, 0.0, 0.0],
                    [0.5, 0.1, -0.4],
                ],
                link_radius_m: 0.02,
                joint_radius_m: 0.025,
                link_color: WHITE,
                joint_color: WHITE,
            }],
            ..Scene3d::default()
        };
        let s = scene.stats();
        // Links: 0–0 (zero length), 0–a, a–NaN, NaN–tip: only one drawn.
        assert_eq!(s.cylinders, 1);
        // Joints: origin (twice, drawn once), a, NaN; not the tip.
        assert_eq!(s.spheres, 2);
    }

    #[test]
    fn paths_break_at_nan_and_huge_ones_are_decimated() {
        let mut scene = Scene3d::default();
        scene.paths.push(Path3d {
            points_m: vec![
                [0.0; 3],
                [1.0, 0.0, 0.0],
                [f32::NAN; 3],
                [1.0, 1.0, 0.0],
                [0.0; 3],
            ],
            color: WHITE,
            width_px: 2.0,
        });
        assert_eq!(scene.stats().line_segments, 2);
        let n = 1_000_003;
        scene.paths[0].points_m = (0..n).map(|i| [i as f32, 0.0, 0.0]).collect();
        let g = scene.geometry();
        assert!(g.lines.len() < Scene3d::MAX_PATH_POINTS);
        assert!(g.lines.len() > Scene3d::MAX_PATH_POINTS / 2);
        // The path still ends at its last point.
        assert_eq!(g.lines.last().map(|l| l.b[0]), Some((n - 1) as f32));
        assert_eq!(g.lines.first().map(|l| l.a[0]), Some(0.0));
    }

    #[test]
    fn a_dense_grid_is_coarsened() {
        let mut grid = Grid3d {
            centre_m: [0.0; 2],
            z_m: 0.0,
            half_extent_m: 1.0,
            spacing_m: 0.1,
            color: WHITE,
            axis_color: WHITE,
            width_px: 1.0,
        };
        let scene = |g: Grid3d| Scene3d {
            grid: Some(g),
            ..Scene3d::default()
        };
        assert_eq!(scene(grid).stats().line_segments, 2 * 21);
        grid.spacing_m = 1e-9;
        let n = scene(grid).stats().line_segments;
        assert!(n <= 2 * Scene3d::MAX_GRID_LINES_PER_AXIS && n > 100, "{n}");
        for bad in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            grid.spacing_m = bad;
            assert_eq!(scene(grid).stats().line_segments, 0);
        }
    }
}
