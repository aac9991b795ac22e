//! The Seeds window driven through the real UI: every table and figure is listed, a click
//! loads it (a family of runs through compare mode), and the cells shown are those of
//! `brazo tables` (`brazo_sim::seeds`); seed 003's Figures 1-2 open the functions panel.

mod common;

use brazo_app::BrazoApp;
use common::{harness_sized, preset};
use egui_kittest::kittest::Queryable as _;
use egui_kittest::Harness;

fn open_seeds(h: &mut Harness<'static, BrazoApp>) {
    h.get_by_label("Seeds…").click();
    h.run();
}

/// Steps frames until the selected item's table and finding are computed (worker threads).
fn wait_done(h: &mut Harness<'static, BrazoApp>) {
    let start = std::time::Instant::now();
    while !h
        .state()
        .tools
        .get::<brazo_app::seeds_panel::SeedsUi>()
        .expect("registered")
        .selected_done()
    {
        assert!(
            start.elapsed().as_secs() < 120,
            "the seed table was not computed"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
        h.step();
    }
    h.step();
    h.step();
}

/// Clicks an item of the list (the window keeps repainting while its table computes).
fn click(h: &mut Harness<'static, BrazoApp>, item: &brazo_sim::seeds::Item) {
    let label = format!("{}: {}", item.name, item.title);
    h.get_by_label(&label).scroll_to_me();
    // Let the scroll animation finish before clicking where the item now is.
    h.run_steps(40);
    h.get_by_label(&label).click();
    h.step();
    h.step();
}

#[test]
fn table_5_loads_the_laws_and_shows_the_cells_of_brazo_tables() {
    let mut h = harness_sized(preset("feeding_circle.toml"), [1400.0, 1500.0]);
    h.run();
    open_seeds(&mut h);
    // Both seeds' items are listed.
    for item in brazo_sim::seeds::ITEMS {
        let label = format!("{}: {}", item.name, item.title);
        assert!(h.query_by_label(&label).is_some(), "{label} is not listed");
    }
    let item = brazo_sim::seeds::ITEMS
        .iter()
        .find(|i| i.name == "Table 5")
        .expect("Table 5");
    click(&mut h, item);
    let c = h.state().compare.as_ref().unwrap_or_else(|| {
        panic!(
            "compare mode opened: selected {:?}, error {:?}",
            h.state()
                .tools
                .get::<brazo_app::seeds_panel::SeedsUi>()
                .expect("registered")
                .selected,
            h.state().runner.config_error
        )
    });
    assert_eq!(c.len(), 4, "the four laws of Tables 4-5");
    wait_done(&mut h);
    // The cells equal the sim crate's computation of the same table.
    let specs: Vec<_> = brazo_sim::seeds::specs()
        .into_iter()
        .filter(|s| s.table == brazo_sim::seeds::T5)
        .collect();
    let reports = brazo_sim::seeds::run_all(&specs);
    let want = brazo_sim::seeds::cells(specs, &reports).unwrap();
    let got = h
        .state()
        .tools
        .get::<brazo_app::seeds_panel::SeedsUi>()
        .expect("registered")
        .selected_cells()
        .expect("cells");
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(&want) {
        assert_eq!(g.ours, w.ours, "{} {}", w.spec.row, w.spec.column);
        assert_eq!(g.verdict, w.verdict);
    }
    // The verdicts and the finding are on screen.
    assert!(h.query_all_by_label("differs").count() >= 1);
    assert!(h
        .query_by_label_contains("sliding law's t_1 is a real difference")
        .is_some());
}

#[test]
fn a_check_and_the_functions_panel() {
    let mut h = harness_sized(preset("feeding_circle.toml"), [1400.0, 1500.0]);
    h.run();
    open_seeds(&mut h);
    let item = brazo_sim::seeds::ITEMS
        .iter()
        .find(|i| i.name == "Section 2 erratum")
        .expect("Coriolis item");
    click(&mut h, item);
    assert_eq!(h.state().compare.as_ref().map(|c| c.len()), Some(2));
    wait_done(&mut h);
    assert!(h
        .query_by_label_contains("with the printed C and")
        .is_some());
    // Seed 003's Figures 1-2 open the functions panel; with a bounded case loaded it shows the
    // P/D terms and the per-joint limits.
    let item = brazo_sim::seeds::ITEMS
        .iter()
        .find(|i| i.name == "Section IV")
        .expect("strict Lyapunov item");
    click(&mut h, item);
    assert_eq!(
        h.state().runner.scenario().controller.kind.key(),
        "bounded_family",
        "selected {:?}, error {:?}",
        h.state()
            .tools
            .get::<brazo_app::seeds_panel::SeedsUi>()
            .expect("registered")
            .selected,
        h.state().runner.config_error
    );
    wait_done(&mut h);
    assert!(h
        .query_by_label_contains("V is not decreasing at the start")
        .is_some());
    let item = brazo_sim::seeds::ITEMS
        .iter()
        .find(|i| i.name == "Figures 1-2")
        .expect("Figures 1-2");
    click(&mut h, item);
    assert!(
        h.state()
            .tools
            .get::<brazo_app::functions_panel::FunctionsUi>()
            .expect("registered")
            .open
    );
    assert!(h
        .query_by_label_contains("Per joint: rule (30) and the motor limits")
        .is_some());
    assert!(h.query_by_label_contains("f is not monotone").is_some());
}
