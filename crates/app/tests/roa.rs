//! The region-of-attraction window through the real app: opened from the side panel, it
//! computes in the background while frames go on, and a click on a cell loads that start
//! into the main views.

mod common;

use common::{harness_sized, preset};
use egui_kittest::kittest::Queryable as _;

#[test]
fn the_map_computes_in_the_background_and_a_click_runs_that_start() {
    let mut sc = preset("seed000_ic_sweep_sliding.toml");
    sc.duration_s = 0.2;
    let mut h = harness_sized(sc, [1280.0, 1000.0]);
    h.run();
    h.get_by_label("Region of attraction…").click();
    h.run();
    assert!(
        h.state()
            .tools
            .get::<brazo_app::roa::RoaUi>()
            .expect("registered")
            .open
    );
    // Frames go on while the workers compute; the map finishes.
    let started = std::time::Instant::now();
    while h
        .state()
        .tools
        .get::<brazo_app::roa::RoaUi>()
        .expect("registered")
        .progress()
        < 1.0
    {
        assert!(
            started.elapsed().as_secs() < 240,
            "the map did not finish: {:.0} %",
            100.0
                * h.state()
                    .tools
                    .get::<brazo_app::roa::RoaUi>()
                    .expect("registered")
                    .progress()
        );
        h.step();
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    h.step();
    let cells = h
        .state()
        .tools
        .get::<brazo_app::roa::RoaUi>()
        .expect("registered")
        .cells();
    assert!(cells.iter().all(Option::is_some));
    assert!(cells.iter().flatten().any(|c| c.settled));
    // A click in the map's lower-left quarter loads that start: q1(0), q2(0) ≈ −90°.
    let map = h
        .state()
        .tools
        .get::<brazo_app::roa::RoaUi>()
        .expect("registered")
        .map_rect
        .expect("the map is drawn");
    let at = egui::pos2(
        map.left() + 0.25 * map.width(),
        map.bottom() - 0.25 * map.height(),
    );
    h.hover_at(at);
    h.step();
    h.drag_at(at); // press
    h.step();
    h.drop_at(at); // release: a click
    h.step();
    h.step();
    let q: Vec<f64> = h
        .state()
        .runner
        .scenario()
        .initial_q_rad()
        .iter()
        .map(|v| v.to_degrees())
        .collect();
    assert!(
        (q[0] + 90.0).abs() < 6.0 && (q[1] + 90.0).abs() < 6.0,
        "start {q:?}"
    );
    // The map is kept: only the start changed.
    assert!(
        (h.state()
            .tools
            .get::<brazo_app::roa::RoaUi>()
            .expect("registered")
            .progress()
            - 1.0)
            .abs()
            < 1e-12
    );
}
