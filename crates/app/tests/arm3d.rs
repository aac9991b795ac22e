//! The arm view of an arm whose base turns (buap3) in 3-D, through the real app: drawn with
//! shaded links, orbited by a drag, switched to the side view and back by its "3-D / side"
//! toggle (keeping the camera); planar arms have no toggle; an arm read from URDF draws its
//! visuals, meshes and joint frames.

mod common;

use common::{harness, preset};
use egui_kittest::kittest::Queryable as _;
use egui_kittest::Harness;

/// The arm view's pixels (RGBA8, the harness renders at 1 point per pixel).
fn arm_pixels(h: &mut Harness<'static, brazo_app::BrazoApp>) -> image::RgbaImage {
    let image = h.render().expect("render");
    let rect = h.state().views.rects[0];
    let (x, y) = (rect.left() as u32, rect.top() as u32);
    let w = (rect.width() as u32).min(image.width() - x);
    let hgt = (rect.height() as u32).min(image.height() - y);
    image::imageops::crop_imm(&image, x, y, w, hgt).to_image()
}

/// Pixels in the links' blue, whatever their shading.
fn link_pixels(img: &image::RgbaImage) -> Vec<[u8; 3]> {
    img.pixels()
        .map(|p| [p[0], p[1], p[2]])
        .filter(|p| p[2] > 100 && p[2] > p[0].saturating_add(70) && p[1] > p[0].saturating_add(30))
        .collect()
}

fn differing(a: &image::RgbaImage, b: &image::RgbaImage) -> usize {
    a.pixels()
        .zip(b.pixels())
        .filter(|(p, q)| p.0.iter().zip(q.0).any(|(x, y)| x.abs_diff(y) > 24))
        .count()
}

#[test]
fn buap3_is_drawn_in_3d_orbits_and_toggles_to_the_side_view() {
    let mut h = harness(preset("seed003_pd.toml"));
    h.run();
    h.state_mut().runner.step_for(0.5);
    h.run();
    let first = arm_pixels(&mut h);
    let blue = link_pixels(&first);
    assert!(blue.len() > 150, "{} link pixels", blue.len());
    // Lit: the links' blue comes in many shades (the flat 2-D view has one and its edges).
    let (lo, hi) = blue
        .iter()
        .fold((255u8, 0u8), |(lo, hi), p| (lo.min(p[2]), hi.max(p[2])));
    assert!(hi - lo > 40, "blue from {lo} to {hi}");

    // A drag across the view orbits the camera: the picture changes.
    let rect = h.state().views.rects[0];
    let start = rect.center();
    h.drag_at(start);
    h.run();
    h.hover_at(start + egui::vec2(120.0, 30.0));
    h.run();
    h.drop_at(start + egui::vec2(120.0, 30.0));
    h.run();
    // The pointer stays there (drawn), also when the view comes back below.
    let rest = start + egui::vec2(120.0, 30.0);
    h.hover_at(rest);
    h.run();
    let orbited = arm_pixels(&mut h);
    assert!(
        differing(&first, &orbited) > 500,
        "{} pixels changed",
        differing(&first, &orbited)
    );

    // The side view, then back to the same 3-D view.
    h.get_by_label("side").click();
    h.run();
    let side = arm_pixels(&mut h);
    assert!(differing(&orbited, &side) > 500);
    h.get_by_label("3-D").click();
    h.run();
    // The pointer where it was when `orbited` was taken (off the toggle's hover highlight).
    h.hover_at(rest);
    h.run();
    let back = arm_pixels(&mut h);
    assert!(
        differing(&orbited, &back) < 50,
        "{} pixels differ after the round trip",
        differing(&orbited, &back)
    );
}

#[test]
fn planar_arms_have_no_3d_toggle() {
    let mut h = harness(preset("feeding_circle.toml"));
    h.run();
    assert!(h.query_by_label("3-D").is_none());
    assert!(h.query_by_label("side").is_none());
}

/// Pixels of a clear red, whatever their shading.
fn red_pixels(img: &image::RgbaImage) -> usize {
    img.pixels()
        .filter(|p| p[0] > 120 && p[0] > p[1].saturating_add(80) && p[0] > p[2].saturating_add(80))
        .count()
}

/// An arm read from URDF is drawn with its file's visuals: a red box on its link shows in
/// the 3-D view, and where its only visual is a mesh (not drawn), the link keeps its capsule.
#[test]
fn a_urdf_arm_is_drawn_with_its_visuals() {
    let arm = |visual: &str| {
        format!(
            r#"<robot name="boxy"><link name="base"/>
<link name="arm"><inertial><origin xyz="0.25 0 0"/><mass value="1"/><inertia ixx="0.01" iyy="0.02" izz="0.02"/></inertial>
<visual><origin xyz="0.25 0 0"/>{visual}<material name="red"><color rgba="0.9 0.05 0.05 1"/></material></visual></link>
<link name="tip"/>
<joint name="j" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit effort="20" lower="-3" upper="3"/></joint>
<joint name="t" type="fixed"><parent link="arm"/><child link="tip"/><origin xyz="0.5 0 0"/></joint>
</robot>"#
        )
    };
    let open = |text: &str| {
        let (scenario, _) = brazo_app::scenario_from_file("boxy.urdf", text).expect("opens");
        let mut h = harness(scenario);
        h.run();
        arm_pixels(&mut h)
    };
    let boxed = open(&arm(r#"<geometry><box size="0.5 0.08 0.08"/></geometry>"#));
    assert!(
        red_pixels(&boxed) > 300,
        "{} red pixels",
        red_pixels(&boxed)
    );
    let mesh_visual = r#"<geometry><mesh filename="package://boxy/meshes/arm.stl" scale="0.5 0.08 0.08"/></geometry>"#;
    let meshed = open(&arm(mesh_visual));
    assert_eq!(red_pixels(&meshed), 0);
    // The capsule's blue (beside the "3-D" toggle's, in both) only where the mesh is.
    let (b, m) = (link_pixels(&boxed).len(), link_pixels(&meshed).len());
    assert!(
        m > b + 1000,
        "no capsule over the box: {b} blue pixels against {m}"
    );
    // The mesh opened with the URDF (a unit cube's STL, scaled by the file to the box): drawn,
    // red as the box is, and no capsule.
    let cube: std::sync::Arc<[u8]> = unit_cube_stl().into_bytes().into();
    let (scenario, _) = brazo_app::scenario_from_files(
        "boxy.urdf",
        &arm(mesh_visual),
        &[("ARM.stl".to_string(), cube)],
    )
    .expect("opens");
    assert_eq!(scenario.binary_files.len(), 1);
    let mut h = harness(scenario);
    h.run();
    let drawn = arm_pixels(&mut h);
    let (red, blue) = (red_pixels(&drawn), link_pixels(&drawn).len());
    assert!(
        red > 300 && blue < m,
        "{red} red pixels (the box's {}), {blue} blue ({m} with the capsule)",
        red_pixels(&boxed)
    );
}

/// An ASCII STL of the unit cube centred at the origin, its faces wound every which way.
fn unit_cube_stl() -> String {
    let mut out = String::from("solid cube\n");
    for axis in 0..3 {
        for side in [-0.5f32, 0.5] {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let corner = |a: f32, b: f32| {
                let mut p = [0.0f32; 3];
                p[axis] = side;
                p[u] = a;
                p[v] = b;
                p
            };
            let quad = [
                corner(-0.5, -0.5),
                corner(0.5, -0.5),
                corner(0.5, 0.5),
                corner(-0.5, 0.5),
            ];
            for tri in [[0, 1, 2], [0, 3, 2]] {
                out.push_str(" facet normal 0 0 0\n  outer loop\n");
                for k in tri {
                    let p = quad[k];
                    out.push_str(&format!("   vertex {} {} {}\n", p[0], p[1], p[2]));
                }
                out.push_str("  endloop\n endfacet\n");
            }
        }
    }
    out.push_str("endsolid cube\n");
    out
}

/// An arm read from URDF shows each joint's frame and axis (the axis magenta) until its
/// "frames" toggle hides them; the seed arm's closed form has no frames and no toggle.
#[test]
fn a_urdf_arms_joint_frames_show_until_toggled_off() {
    let magenta = |img: &image::RgbaImage| {
        img.pixels()
            .filter(|p| p[0] > 170 && p[2] > 170 && p[0] > p[1].saturating_add(50))
            .count()
    };
    let mut h = harness(preset("urdf_ur5_pd_gravity.toml"));
    h.run();
    let on = arm_pixels(&mut h);
    assert!(magenta(&on) > 30, "{} axis pixels", magenta(&on));
    h.get_by_label("frames").click();
    h.run();
    // Off the toggle's hover highlight.
    h.hover_at(h.state().views.rects[0].center());
    h.run();
    let off = arm_pixels(&mut h);
    assert!(
        magenta(&off) < magenta(&on) / 10,
        "{} axis pixels with the frames off, {} on",
        magenta(&off),
        magenta(&on)
    );
    let mut seed = harness(preset("seed003_pd.toml"));
    seed.run();
    assert!(seed.query_by_label("frames").is_none());
}
