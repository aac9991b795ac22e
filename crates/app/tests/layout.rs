//! Any screen a link is opened on: from a phone (390 × 844) to 2560 × 1440, the four views are
//! on screen without overlapping, every button lies inside the window, and a narrow window
//! shows the views first with the controls one touch away.

mod common;

use common::{harness_sized, preset};
use egui_kittest::kittest::Queryable as _;

const SIZES: [[f32; 2]; 5] = [
    [390.0, 844.0],
    [768.0, 1024.0],
    [1024.0, 640.0],
    [1280.0, 800.0],
    [2560.0, 1440.0],
];

fn buttons_inside(h: &egui_kittest::Harness<'static, brazo_app::BrazoApp>, size: [f32; 2]) {
    for b in h.query_all_by_role(egui::accesskit::Role::Button) {
        let r = b.rect();
        // Buttons inside a scroll area may lie below the fold, never beside the window.
        assert!(
            r.min.x >= -0.5 && r.max.x <= size[0] + 0.5,
            "{size:?}: button {:?} at {r:?} is cut off",
            format!("{b:?}").chars().take(120).collect::<String>()
        );
    }
}

#[test]
fn views_fit_every_window_and_nothing_is_cut_off() {
    for size in SIZES {
        let mut h = harness_sized(preset("feeding_circle.toml"), size);
        h.run();
        let rects = h.state().views.rects.clone();
        for (i, r) in rects.iter().enumerate() {
            assert!(
                r.width() >= 150.0 && r.height() >= 120.0,
                "{size:?}: view {i} is {r:?}"
            );
            assert!(
                r.min.x >= 0.0 && r.min.y >= 0.0 && r.max.x <= size[0] && r.max.y <= size[1],
                "{size:?}: view {i} at {r:?} leaves the window"
            );
            for (j, o) in rects.iter().enumerate().skip(i + 1) {
                assert!(
                    !r.shrink(0.5).intersects(o.shrink(0.5)),
                    "{size:?}: views {i} and {j} overlap"
                );
            }
        }
        buttons_inside(&h, size);
    }
}

#[test]
fn a_phone_shows_the_views_first_and_the_controls_on_demand() {
    let size = [390.0, 844.0];
    let mut h = harness_sized(preset("feeding_circle.toml"), size);
    h.run();
    assert!(
        h.query_by_label("Save…").is_none(),
        "the controls start hidden"
    );
    let arm = h.state().views.rects[0];
    assert!(arm.width() > 350.0, "the views take the width: {arm:?}");
    h.get_by_label("Controls").click();
    h.run();
    assert!(h.state().controls_open);
    let save = h.get_by_label("Save…").rect();
    assert!(save.max.x <= size[0], "{save:?}");
    buttons_inside(&h, size);
    h.get_by_label("Views").click();
    h.run();
    assert!(!h.state().controls_open);
    assert!(h.state().views.rects[0].width() > 350.0);
    // The bar's Play works over the views.
    h.get_by_label("Play").click();
    h.step();
    assert!(h.state().runner.running);
}
