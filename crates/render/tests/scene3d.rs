//! The 3-D view: the orbit camera's maths, and offscreen renders of a buap3-like arm against a
//! committed snapshot, with pixel checks of depth ordering, translucency and the copy into a
//! pass with no depth attachment. `UPDATE_SNAPSHOTS=1` rewrites the snapshot.
// Test helpers: a failed unwrap is a failed test (clippy.toml only exempts #[test] fns).
#![allow(clippy::unwrap_used)]

mod common;

use std::sync::OnceLock;

use brazo_render::{
    ArmPose3d, Box3d, Cylinder3d, Grid3d, Mesh3d, OrbitCamera, Path3d, Rgba, Scene3d,
    Scene3dRenderer, Sphere3d, Triangles, ViewId,
};
use glam::{Vec3, Vec4Swizzles};

const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const SIZE: [u32; 2] = [320, 240];
const VIEW: ViewId = ViewId(7);
const BACKGROUND: Rgba = [0.006, 0.006, 0.008, 1.0];
const LINK: Rgba = [0.017, 0.456, 0.896, 1.0];
const JOINT: Rgba = [0.9, 0.9, 0.9, 1.0];
const TIP_PATH: Rgba = [1.0, 0.72, 0.0, 1.0];
const RED: Rgba = [0.9, 0.02, 0.02, 1.0];
const GREEN: Rgba = [0.02, 0.8, 0.02, 1.0];

struct Gpu {
    device: wgpu::Device,
    queue: wgpu::Queue,
}

fn gpu() -> &'static Gpu {
    static GPU: OnceLock<Gpu> = OnceLock::new();
    GPU.get_or_init(|| {
        let (device, queue) = common::device("brazo-render scene3d tests", |l| l);
        Gpu { device, queue }
    })
}

/// Draws `scene` into a fresh `format` target of `size` and reads it back (RGBA8).
fn render(scene: &Scene3d, format: wgpu::TextureFormat, size: [u32; 2]) -> Vec<u8> {
    let Gpu { device, queue } = gpu();
    let mut renderer = Scene3dRenderer::new(device, format, 4);
    let texture = common::target_texture(device, size, format);
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    renderer.render_to_view(device, queue, &view, size, VIEW, scene);
    common::read_texture(device, queue, &texture)
}

fn at(pixels: &[u8], size: [u32; 2], x: u32, y: u32) -> [u8; 4] {
    let i = ((y * size[0] + x) * 4) as usize;
    pixels[i..i + 4].try_into().unwrap()
}

/// The buap3 surrogate's forward kinematics (base, shoulder on the base's axis, elbow, tip;
/// `q2` from the downward vertical), as `brazo_sim` computes it.
fn buap3_joints(q_deg: [f32; 3]) -> Vec<[f32; 3]> {
    let [q1, q2, q3] = q_deg.map(f32::to_radians);
    let (l2, l3) = (0.45, 0.45);
    let elbow_r = l2 * q2.sin();
    let elbow_z = -l2 * q2.cos();
    let tip_r = elbow_r + l3 * (q2 + q3).sin();
    let tip_z = elbow_z - l3 * (q2 + q3).cos();
    vec![
        [0.0; 3],
        [0.0; 3],
        [elbow_r * q1.cos(), elbow_r * q1.sin(), elbow_z],
        [tip_r * q1.cos(), tip_r * q1.sin(), tip_z],
    ]
}

/// A buap3-like scene: the arm with its base turned 30°, the desired pose as a ghost, a helix
/// of tip positions, the base and a ground grid under the reach.
fn arm_scene() -> Scene3d {
    let reach = 0.9;
    let floor_z = -reach * 1.05;
    let helix = (0..=600)
        .map(|i| {
            let s = i as f32 / 600.0;
            let a = s * 3.0 * std::f32::consts::TAU;
            [0.45 * a.cos(), 0.45 * a.sin(), -0.75 + 0.4 * s]
        })
        .collect();
    let mut camera = OrbitCamera::fitted([-reach, -reach, floor_z], [reach, reach, 0.1]);
    camera.zoom(1.3);
    Scene3d {
        camera,
        background: BACKGROUND,
        arms: vec![
            ArmPose3d {
                joints_m: buap3_joints([30.0, 60.0, 45.0]),
                link_radius_m: 0.03,
                joint_radius_m: 0.04,
                link_color: LINK,
                joint_color: JOINT,
            },
            ArmPose3d::ghost(
                buap3_joints([-25.0, 35.0, 75.0]),
                [0.7, 0.7, 0.7, 1.0],
                0.03,
            ),
        ],
        cylinders: vec![Cylinder3d {
            a_m: [0.0, 0.0, 0.0],
            b_m: [0.0, 0.0, 0.08],
            radius_m: 0.06,
            color: [0.25, 0.25, 0.25, 1.0],
        }],
        spheres: Vec::new(),
        boxes: Vec::new(),
        meshes: Vec::new(),
        paths: vec![Path3d {
            points_m: helix,
            color: TIP_PATH,
            width_px: 2.0,
        }],
        grid: Some(Grid3d {
            centre_m: [0.0, 0.0],
            z_m: floor_z,
            half_extent_m: 1.0,
            spacing_m: 0.1,
            color: [0.08, 0.08, 0.09, 1.0],
            axis_color: [0.2, 0.2, 0.22, 1.0],
            width_px: 1.0,
        }),
    }
}

fn ndc(camera: &OrbitCamera, aspect: f32, p: [f32; 3]) -> Vec3 {
    let c = camera.view_proj(aspect) * Vec3::from(p).extend(1.0);
    c.xyz() / c.w
}

/// The pixel of `pixels` (a square render of `size`) where `camera` projects the point `p`.
fn pixel_of(pixels: &[u8], size: [u32; 2], camera: &OrbitCamera, p: [f32; 3]) -> [u8; 4] {
    let n = ndc(camera, 1.0, p);
    let x = ((n.x + 1.0) * 0.5 * size[0] as f32) as u32;
    let y = ((1.0 - n.y) * 0.5 * size[1] as f32) as u32;
    at(pixels, size, x, y)
}

#[test]
fn the_target_projects_to_the_centre() {
    let mut camera = OrbitCamera::fitted([-0.5, -0.2, -1.0], [0.3, 0.4, 0.2]);
    for (yaw, pitch) in [(0.0, 0.0), (1.0, 0.5), (-2.0, -1.2), (3.0, 1.5)] {
        camera.orbit(yaw, pitch);
        for aspect in [0.5, 1.0, 16.0 / 9.0] {
            let p = ndc(&camera, aspect, camera.target);
            assert!(p.x.abs() < 1e-5 && p.y.abs() < 1e-5, "{p}");
            assert!(p.z > 0.0 && p.z < 1.0, "{p}");
        }
    }
}

#[test]
fn orbit_keeps_the_distance_and_clamps_the_pitch() {
    let mut camera = OrbitCamera::fitted([-1.0; 3], [1.0; 3]);
    let d = camera.distance_m;
    for step in [0.3f32, -1.7, 2.9, 40.0, f32::NAN] {
        camera.orbit(step, step);
        let eye = Vec3::from(camera.eye());
        assert!((eye.distance(Vec3::from(camera.target)) - d).abs() < 1e-4 * d);
        assert!(camera.pitch_rad.abs() <= OrbitCamera::MAX_PITCH_RAD);
        assert!(camera.yaw_rad.is_finite());
    }
    camera.orbit(0.0, 100.0);
    assert_eq!(camera.pitch_rad, OrbitCamera::MAX_PITCH_RAD);
    // Looking straight down is still a valid projection.
    assert!(camera.view_proj(1.0).is_finite());
}

#[test]
fn zoom_clamps_and_ignores_bad_factors() {
    let mut camera = OrbitCamera::default();
    let d = camera.distance_m;
    camera.zoom(2.0);
    assert!((camera.distance_m - d / 2.0).abs() < 1e-6);
    camera.zoom(1e12);
    assert_eq!(camera.distance_m, OrbitCamera::MIN_DISTANCE_M);
    camera.zoom(1e-12);
    assert_eq!(camera.distance_m, OrbitCamera::MAX_DISTANCE_M);
    for bad in [0.0, -1.0, f32::NAN, f32::INFINITY] {
        camera.zoom(bad);
        assert_eq!(camera.distance_m, OrbitCamera::MAX_DISTANCE_M);
    }
}

#[test]
fn pan_moves_in_the_view_plane() {
    let mut camera = OrbitCamera::fitted([-1.0; 3], [1.0; 3]);
    camera.orbit(0.7, 0.4);
    let before = camera;
    camera.pan(0.3, -0.2);
    let moved = Vec3::from(camera.target) - Vec3::from(before.target);
    let back = (Vec3::from(before.eye()) - Vec3::from(before.target)).normalize();
    assert!((moved.length() - 0.3f32.hypot(0.2)).abs() < 1e-5);
    assert!(moved.dot(back).abs() < 1e-5);
    assert_eq!(camera.distance_m, before.distance_m);
    // Panning right moves the old target to the left of the view, up moves it down.
    camera.pan(0.0, 0.2);
    let p = ndc(&camera, 1.0, before.target);
    assert!(p.x < 0.0 && p.y.abs() < 1e-4, "{p}");
    camera.pan(f32::NAN, 1.0);
    assert!(Vec3::from(camera.target).is_finite());
}

#[test]
fn fit_shows_the_whole_box_at_any_aspect() {
    let (lo, hi) = ([-0.9, -0.9, -0.95], [0.9, 0.9, 0.1]);
    let mut camera = OrbitCamera::fitted(lo, hi);
    for (yaw, pitch) in [(0.0, 0.0), (0.8, 0.6), (2.0, -1.0)] {
        camera.orbit(yaw, pitch);
        for aspect in [0.3, 1.0, 3.0] {
            for i in 0..8 {
                let corner = [0, 1, 2].map(|k| if i >> k & 1 == 1 { hi[k] } else { lo[k] });
                let p = ndc(&camera, aspect, corner);
                assert!(
                    p.x.abs() <= 1.0 && p.y.abs() <= 1.0,
                    "{corner:?} {aspect}: {p}"
                );
                assert!(p.z > 0.0 && p.z < 1.0, "{corner:?}: {p}");
            }
        }
    }
    // Bad boxes leave the camera as it was.
    let before = camera;
    camera.fit([f32::NAN; 3], [1.0; 3]);
    camera.fit([1.0; 3], [0.0; 3]);
    assert_eq!(camera, before);
}

#[test]
fn buap3_arm_in_3d_snapshot() {
    let scene = arm_scene();
    let stats = scene.stats();
    // Links 2 and 3 and the base (link 1 has zero length), and the ghost's two links.
    assert_eq!(stats.cylinders, 5);
    let pixels = render(&scene, FORMAT, SIZE);
    common::check_snapshot("arm3d", SIZE, &pixels);

    // The arm, lit: link pixels in its blue, some brighter (facing the light) than others.
    let blue: Vec<[u8; 4]> = pixels
        .chunks(4)
        .map(|p| [p[0], p[1], p[2], p[3]])
        .filter(|p| p[2] > 120 && p[2] > p[0].saturating_add(60) && p[1] > p[0])
        .collect();
    assert!(blue.len() > 300, "{} link pixels", blue.len());
    let (dim, bright) = blue
        .iter()
        .fold((255u8, 0u8), |(lo, hi), p| (lo.min(p[2]), hi.max(p[2])));
    assert!(bright - dim > 40, "shading from {dim} to {bright}");
    // The tip path, and the grid receding (in perspective: its lines converge).
    let orange = pixels
        .chunks(4)
        .filter(|p| p[0] > 200 && p[1] > 120 && p[1] < 235 && p[2] < 80)
        .count();
    assert!(orange > 300, "{orange} tip path pixels");
    let corners = [(0, 0), (SIZE[0] - 1, 0)];
    for (x, y) in corners {
        let p = at(&pixels, SIZE, x, y);
        assert!(
            p[0] < 30 && p[1] < 30 && p[2] < 30,
            "background at ({x}, {y}): {p:?}"
        );
    }
}

#[test]
fn a_nearer_sphere_occludes_a_farther_one_whatever_the_order() {
    let camera = OrbitCamera {
        target: [0.0; 3],
        yaw_rad: 0.0,
        pitch_rad: 0.0,
        distance_m: 3.0,
    };
    let sphere = |x: f32, r: f32, color: Rgba| Sphere3d {
        centre_m: [x, 0.0, 0.0],
        radius_m: r,
        color,
    };
    let near = sphere(0.5, 0.2, RED);
    let far = sphere(-0.5, 0.45, GREEN);
    let size = [128, 128];
    for spheres in [vec![near, far], vec![far, near]] {
        let scene = Scene3d {
            camera,
            background: BACKGROUND,
            spheres,
            ..Scene3d::default()
        };
        let pixels = render(&scene, FORMAT, size);
        // The centre: the near red sphere in front of the green one.
        let c = at(&pixels, size, 64, 64);
        assert!(c[0] > 150 && c[1] < 60, "centre {c:?}");
        // Beside the red sphere, still on the green one.
        let g = at(&pixels, size, 64, 64 - 19);
        assert!(g[1] > 120 && g[0] < 60, "green ring {g:?}");
        // Outside both.
        assert!(at(&pixels, size, 4, 4)[1] < 30);
    }

    // A translucent ghost in front lets the red sphere show through, tinted.
    let scene = Scene3d {
        camera,
        background: BACKGROUND,
        spheres: vec![near, sphere(1.0, 0.1, [0.0, 0.0, 1.0, 0.4])],
        ..Scene3d::default()
    };
    let pixels = render(&scene, FORMAT, size);
    let c = at(&pixels, size, 64, 64);
    assert!(
        c[0] > 120 && c[2] > 80,
        "red through translucent blue: {c:?}"
    );
}

/// A box is drawn where its centre, axes and edges put it: a bar tilted 45° about the view
/// axis covers one diagonal of the view and not the other.
#[test]
fn a_box_lies_along_its_axes() {
    let camera = OrbitCamera {
        target: [0.0; 3],
        yaw_rad: 0.0,
        pitch_rad: 0.0,
        distance_m: 3.0,
    };
    let (c, s) = (
        std::f32::consts::FRAC_1_SQRT_2,
        std::f32::consts::FRAC_1_SQRT_2,
    );
    let scene = Scene3d {
        camera,
        background: BACKGROUND,
        // About x by 45°: the box's y axis along (0, c, s).
        boxes: vec![Box3d {
            centre_m: [0.0; 3],
            rotation: [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]],
            size_m: [0.2, 1.2, 0.2],
            color: RED,
        }],
        ..Scene3d::default()
    };
    let size = [128, 128];
    let pixels = render(&scene, FORMAT, size);
    let pixel = |p: [f32; 3]| pixel_of(&pixels, size, &camera, p);
    let red = |p: [u8; 4]| p[0] > 150 && p[1] < 60;
    assert!(red(pixel([0.0; 3])), "centre");
    assert!(red(pixel([0.0, 0.4 * c, 0.4 * s])), "along the bar");
    assert!(!red(pixel([0.0, 0.4 * c, -0.4 * s])), "across the bar");
    assert_eq!(scene.stats().boxes, 1);
}

/// A file mesh (a square of two triangles wound opposite ways, as files sometimes have them)
/// placed by a mirror: both triangles are drawn, lit alike from the side seen, where the
/// placement puts them; a second placement of the same triangles is drawn as well.
#[test]
fn a_file_mesh_is_placed_mirrored_and_lit_on_both_sides() {
    let camera = OrbitCamera {
        target: [0.0; 3],
        yaw_rad: 0.0,
        pitch_rad: 0.0,
        distance_m: 3.0,
    };
    let square: std::sync::Arc<[[[f32; 3]; 3]]> = vec![
        [[0.0, -0.5, -0.5], [0.0, 0.5, -0.5], [0.0, 0.5, 0.5]],
        [[0.0, -0.5, -0.5], [0.0, -0.5, 0.5], [0.0, 0.5, 0.5]],
    ]
    .into();
    let placed = |origin_m: [f32; 3], color: Rgba| Mesh3d {
        triangles: Triangles(square.clone()),
        scale: [1.0, 1.0, -1.0],
        rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        origin_m,
        color,
    };
    let scene = Scene3d {
        camera,
        background: BACKGROUND,
        meshes: vec![placed([0.0; 3], RED), placed([0.0, 0.0, 1.1], GREEN)],
        ..Scene3d::default()
    };
    let size = [128, 128];
    let pixels = render(&scene, FORMAT, size);
    let pixel = |p: [f32; 3]| pixel_of(&pixels, size, &camera, p);
    // The file's (0, 0.3, −0.2) (first triangle) is drawn at z = +0.2, its (0, −0.3, 0.2)
    // (second triangle, wound the other way) at z = −0.2.
    let (first, second) = (pixel([0.0, 0.3, 0.2]), pixel([0.0, -0.3, -0.2]));
    let red = |p: [u8; 4]| p[0] > 80 && p[1] < 40 && p[2] < 40;
    assert!(red(first) && red(second), "{first:?} {second:?}");
    assert!(
        first[0].abs_diff(second[0]) <= 2,
        "both sides lit alike: {first:?} {second:?}"
    );
    let beside = pixel([0.0, 0.8, 0.0]);
    assert!(!red(beside), "beside the square: {beside:?}");
    let green = pixel([0.0, 0.0, 1.1]);
    assert!(
        green[1] > 80 && green[0] < 40,
        "the second placement: {green:?}"
    );
    let stats = scene.stats();
    assert_eq!((stats.meshes, stats.mesh_triangles), (2, 4));
}

#[test]
fn degenerate_scenes_draw_without_panic() {
    let mut scene = arm_scene();
    scene.arms.push(ArmPose3d {
        joints_m: vec![[f32::NAN; 3], [0.0; 3], [0.0; 3], [f32::INFINITY, 0.0, 0.0]],
        link_radius_m: f32::NAN,
        joint_radius_m: -1.0,
        link_color: LINK,
        joint_color: [f32::NAN; 4],
    });
    scene.paths.push(Path3d {
        points_m: (0..2_000_000)
            .map(|i| {
                let t = i as f32 * 1e-4;
                if i % 1000 == 7 {
                    [f32::NAN; 3]
                } else {
                    [t.cos(), t.sin(), -0.5 + 1e-7 * i as f32]
                }
            })
            .collect(),
        color: RED,
        width_px: 1.0,
    });
    // A path through the camera and behind it (clipped at the near plane).
    let eye = scene.camera.eye();
    scene.paths.push(Path3d {
        points_m: vec![[0.0; 3], eye, [2.0 * eye[0], 2.0 * eye[1], 2.0 * eye[2]]],
        color: GREEN,
        width_px: 3.0,
    });
    let stats = scene.stats();
    assert!(stats.line_segments <= Scene3d::MAX_PATH_POINTS * 3 + 2 * 257);
    let pixels = render(&scene, FORMAT, [64, 48]);
    assert_eq!(pixels.len(), 64 * 48 * 4);
    // An empty scene and a one-pixel target.
    let pixels = render(&Scene3d::default(), FORMAT, [1, 1]);
    assert_eq!(pixels.len(), 4);
}

#[test]
fn a_non_srgb_target_gets_the_same_colours() {
    // Shaded surfaces match; anti-aliased edges and thin lines blend in encoded values on a
    // non-sRGB target (as egui does), so only a small share of edge pixels may differ.
    let mut scene = arm_scene();
    scene.spheres.push(Sphere3d {
        centre_m: scene.camera.target,
        radius_m: 0.3,
        color: RED,
    });
    let srgb = render(&scene, FORMAT, SIZE);
    let unorm = render(&scene, wgpu::TextureFormat::Rgba8Unorm, SIZE);
    let centre = |p: &[u8]| at(p, SIZE, SIZE[0] / 2, SIZE[1] / 2);
    let (a, b) = (centre(&srgb), centre(&unorm));
    assert!(
        a.iter().zip(b).all(|(x, y)| x.abs_diff(y) <= 2),
        "{a:?} {b:?}"
    );
    let differing = srgb
        .chunks(4)
        .zip(unorm.chunks(4))
        .filter(|(a, b)| a.iter().zip(*b).any(|(x, y)| x.abs_diff(*y) > 24))
        .count();
    assert!(differing * 50 < srgb.len() / 4, "{differing} pixels differ");
}

#[test]
fn prepare_and_paint_copy_the_scene_into_a_pass_without_depth() {
    let Gpu { device, queue } = gpu();
    let scene = arm_scene();
    let direct = render(&scene, FORMAT, SIZE);

    let mut renderer = Scene3dRenderer::new(device, FORMAT, 4);
    let texture = common::target_texture(device, SIZE, FORMAT);
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    let stats = renderer.prepare(device, queue, &mut encoder, SIZE, VIEW, &scene);
    assert_eq!(stats, scene.stats());
    {
        // Like egui's pass: colour only, cleared to something else.
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("egui-like pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::WHITE),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        renderer.paint(&mut pass, VIEW);
    }
    queue.submit(Some(encoder.finish()));
    let copied = common::read_texture(device, queue, &texture);
    let differing = direct
        .chunks(4)
        .zip(copied.chunks(4))
        .filter(|(a, b)| a.iter().zip(*b).any(|(x, y)| x.abs_diff(*y) > 2))
        .count();
    assert_eq!(differing, 0);
}
