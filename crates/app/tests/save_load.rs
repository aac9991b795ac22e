//! Save, open, export, links and the kept setup, through the real UI (the file dialogs replaced
//! by a fixed path: the rest is the app's own code).

mod common;

use std::path::PathBuf;
use std::sync::mpsc::Sender;

use brazo_app::share::{Dialogs, Outcome};
use brazo_app::BrazoApp;
use common::{harness_sized, preset};
use eframe::App as _;
use egui_kittest::kittest::Queryable as _;

/// A "dialog" that always picks `path`.
struct FixedPath(PathBuf);

impl Dialogs for FixedPath {
    fn open(&self, tx: Sender<Outcome>) {
        let outcome = match std::fs::read_to_string(&self.0) {
            Ok(text) => Outcome::Opened {
                name: self.0.display().to_string(),
                text,
            },
            Err(e) => Outcome::Failed(e.to_string()),
        };
        tx.send(outcome).expect("the app listens");
    }

    fn save(&self, _suggested: &str, bytes: Vec<u8>, tx: Sender<Outcome>) {
        tx.send(brazo_app::share::write_file(&self.0, &bytes))
            .expect("the app listens");
    }
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("brazo-save-load-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

fn click(h: &mut egui_kittest::Harness<'static, BrazoApp>, label: &str) {
    h.get_by_label(label).click();
    h.run();
    // The dialog's answer is read on the next frame.
    h.run();
}

#[test]
fn save_then_open_restores_the_setup_exactly_and_bad_files_change_nothing() {
    let mut h = harness_sized(preset("seed000_table45_sliding.toml"), [1280.0, 1000.0]);
    h.run();
    // A live edit that the file must keep: a retune.
    let c = brazo_sim::compare::set_number(h.state().runner.scenario(), "controller.k", 7.25)
        .expect("k is a key")
        .controller;
    assert!(
        h.state_mut().runner.retune(&c),
        "{:?}",
        h.state().runner.config_error
    );
    let edited = h.state().runner.scenario().clone();
    let file = temp("saved.toml");
    h.state_mut().share.dialogs = Box::new(FixedPath(file.clone()));
    click(&mut h, "Save…");
    let text = std::fs::read_to_string(&file).expect("saved");
    assert_eq!(
        brazo_sim::Scenario::from_toml_str(&text).expect("reads back"),
        edited
    );
    assert!(h
        .state()
        .share
        .message
        .as_ref()
        .is_some_and(|(m, err)| !err && m.contains("saved")));

    // Something else, then open the file: the same scenario, from t = 0.
    h.state_mut().load_scenario(preset("feeding_circle.toml"));
    h.run();
    click(&mut h, "Open…");
    assert_eq!(h.state().runner.scenario(), &edited);
    assert_eq!(h.state().runner.session.time_s(), 0.0);

    // A malformed file: its line and column are shown, the run is kept.
    std::fs::write(&file, "name = \"x\"\nduration_s = = 3\n").expect("write");
    click(&mut h, "Open…");
    let (msg, is_error) = h.state().share.message.clone().expect("a message");
    assert!(is_error && msg.contains("line 2"), "{msg}");
    assert_eq!(h.state().runner.scenario(), &edited);

    // Reset to preset: the preset last chosen, as shipped.
    click(&mut h, "Reset to preset");
    assert_eq!(h.state().runner.scenario(), &preset("feeding_circle.toml"));
}

#[test]
fn exported_traces_are_brazo_runs_rows() {
    let sc = preset("seed000_table45_ctrl23.toml");
    let mut h = harness_sized(sc.clone(), [1280.0, 1000.0]);
    h.run();
    h.state_mut().runner.step_for(0.2);
    h.run();
    let file = temp("traces.csv");
    h.state_mut().share.dialogs = Box::new(FixedPath(file.clone()));
    click(&mut h, "traces CSV");
    let csv = std::fs::read_to_string(&file).expect("exported");
    let mut lines = csv.lines();
    let stride = h.state().runner.trace.stride();
    assert_eq!(
        lines.next().expect("header"),
        brazo_sim::csv_header(sc.dof()).join(",")
    );
    // What `brazo run --csv --every stride` writes for the same steps.
    let mut session = brazo_sim::Session::new(&sc).expect("builds");
    let rows: Vec<&str> = lines.collect();
    assert!(rows.len() > 10, "{} rows", rows.len());
    for (i, row) in rows.iter().enumerate() {
        let expected = session.step_sample().expect("steps").csv_row().join(",");
        assert_eq!(*row, expected, "row {i}");
        for _ in 1..stride {
            session.step().expect("steps");
        }
    }
}

/// eframe's storage, in memory.
#[derive(Default)]
struct Memory(std::collections::HashMap<String, String>);

impl eframe::Storage for Memory {
    fn get_string(&self, key: &str) -> Option<String> {
        self.0.get(key).cloned()
    }
    fn set_string(&mut self, key: &str, value: String) {
        self.0.insert(key.into(), value);
    }
    fn remove_string(&mut self, key: &str) {
        self.0.remove(key);
    }
    fn flush(&mut self) {}
}

#[test]
fn the_setup_is_kept_for_the_next_start_and_a_broken_one_is_said() {
    let mut h = harness_sized(preset("seed000_table45_sliding.toml"), [1280.0, 1000.0]);
    h.run();
    let c = brazo_sim::compare::set_number(h.state().runner.scenario(), "controller.k", 9.0)
        .expect("k is a key")
        .controller;
    assert!(h.state_mut().runner.retune(&c));
    let edited = h.state().runner.scenario().clone();
    let mut storage = Memory::default();
    h.state_mut().save(&mut storage);
    assert!(storage.0.is_empty(), "tests and scripted runs keep nothing");
    h.state_mut().persist = true;
    h.state_mut().save(&mut storage);

    let mut next = BrazoApp::without_gpu_setup(brazo_app::default_scenario().expect("default"))
        .expect("starts");
    next.restore(&storage);
    assert_eq!(next.runner.scenario(), &edited);
    // Reset to preset knows where the setup came from.
    next.reset_to_preset();
    assert_eq!(
        next.runner.scenario(),
        &preset("seed000_table45_sliding.toml")
    );

    storage
        .0
        .insert(brazo_app::STORAGE_SCENARIO.into(), "duration_s = [".into());
    let mut broken = BrazoApp::without_gpu_setup(brazo_app::default_scenario().expect("default"))
        .expect("starts");
    broken.restore(&storage);
    assert!(broken
        .banner
        .as_ref()
        .is_some_and(|b| b.contains("could not be read")));
    assert_eq!(
        broken.runner.scenario(),
        &brazo_app::default_scenario().expect("default")
    );
}

#[test]
fn links_open_the_same_run_and_broken_ones_load_the_default() {
    let sc = preset("seed003_table2_tau_so.toml");
    let link = brazo_sim::link::encode_link("https://example.invalid/brazo/", &sc).expect("link");
    let mut app = BrazoApp::without_gpu_setup(brazo_app::default_scenario().expect("default"))
        .expect("starts");
    assert!(app.open_link(&link));
    assert_eq!(app.runner.scenario(), &sc);
    assert!(
        app.window_title().contains(&sc.name),
        "{}",
        app.window_title()
    );
    assert_eq!(
        app.link("https://example.invalid/brazo/").expect("link"),
        link
    );

    let default = brazo_app::default_scenario().expect("default");
    for bad in [
        "https://example.invalid/brazo/#v1=AAAA",
        "#v1=",
        "#v9=whatever",
        "#v1=!!!",
        &link[..link.len() - 40],
    ] {
        let mut app = BrazoApp::without_gpu_setup(sc.clone()).expect("starts");
        assert!(!app.open_link(bad), "{bad}");
        let banner = app.banner.clone().unwrap_or_default();
        assert!(banner.contains("could not be opened"), "{bad}: {banner}");
        assert_eq!(app.runner.scenario(), &default, "{bad}");
    }
}

#[test]
fn window_png_and_view_png_are_written() {
    let mut h = harness_sized(preset("feeding_circle.toml"), [1280.0, 1000.0]);
    h.run();
    let file = temp("view.png");
    h.state_mut().share.dialogs = Box::new(FixedPath(file.clone()));
    let ctx = h.ctx.clone();
    h.state_mut()
        .request_png(&ctx, brazo_app::share::PngPart::View(1));
    for _ in 0..6 {
        h.run();
    }
    assert!(!h.state().share.png_pending(), "the screenshot arrived");
    let bytes = std::fs::read(&file).expect("written");
    let img = image::load_from_memory(&bytes).expect("a PNG");
    let r = h.state().views.rects[1];
    let ppp = h.ctx.pixels_per_point();
    assert_eq!(img.width(), (r.width() * ppp).round() as u32);
    assert!(img.height() > 100);
}

/// In compare mode Save writes the whole comparison (every run, its label and its live edits)
/// as one file, and Open brings compare mode back with the same runs.
#[test]
fn compare_mode_saves_every_run_and_open_restores_them() {
    let mut h = harness_sized(preset("seed000_table45_sliding.toml"), [1280.0, 1000.0]);
    h.run();
    h.get_by_label("compare preset").click();
    h.run();
    h.get_by_label("compare_seed000_fig29_sliding_k").click();
    h.run();
    // A live edit of the selected run that the file must keep.
    let c = brazo_sim::compare::set_number(h.state().runner.scenario(), "controller.lambda", 0.75)
        .expect("lambda is a key")
        .controller;
    assert!(h.state_mut().runner.retune(&c));
    let before = {
        let app = h.state();
        app.compare
            .as_ref()
            .expect("compare mode")
            .comparison(&app.runner)
    };
    assert_eq!(before.runs.len(), 4);
    let file = temp("saved_comparison.toml");
    h.state_mut().share.dialogs = Box::new(FixedPath(file.clone()));
    click(&mut h, "Save…");
    let text = std::fs::read_to_string(&file).expect("saved");
    assert!(brazo_sim::compare::is_comparison(&text), "{text}");
    assert!(text.contains("0.75"), "{text}");

    // Leave compare mode, then open the file: the same four runs, the edited one selected.
    h.get_by_label("Leave compare").click();
    h.run();
    assert!(h.state().compare.is_none());
    click(&mut h, "Open…");
    let app = h.state();
    let after = app
        .compare
        .as_ref()
        .expect("the file opens compare mode")
        .comparison(&app.runner);
    assert_eq!(after, before);
    assert_eq!(app.runner.session.time_s(), 0.0);
}

/// A comparison open at exit is open again at the next start: every run with its label and
/// its live edits, the selected run still selected; leaving compare mode forgets it, and a
/// kept comparison that no longer reads is said in the banner and its selected run loads.
#[test]
fn a_comparison_is_kept_for_the_next_start() {
    let mut h = harness_sized(preset("seed000_table45_sliding.toml"), [1280.0, 1000.0]);
    h.run();
    h.get_by_label("compare preset").click();
    h.run();
    h.get_by_label("compare_seed000_fig29_sliding_k").click();
    h.run();
    // Select the third run and retune it: both must survive the restart.
    h.query_all_by_label("k = 10")
        .next()
        .expect("listed")
        .click();
    h.run();
    let c = brazo_sim::compare::set_number(h.state().runner.scenario(), "controller.lambda", 0.6)
        .expect("lambda is a key")
        .controller;
    assert!(h.state_mut().runner.retune(&c));
    let before = {
        let app = h.state();
        app.compare
            .as_ref()
            .expect("compare mode")
            .comparison(&app.runner)
    };
    let mut storage = Memory::default();
    h.state_mut().persist = true;
    h.state_mut().save(&mut storage);

    let start = || {
        BrazoApp::without_gpu_setup(brazo_app::default_scenario().expect("default"))
            .expect("starts")
    };
    let mut next = start();
    next.restore(&storage);
    let c = next.compare.as_ref().expect("compare mode comes back");
    assert_eq!(c.main_label, "k = 10");
    assert_eq!(c.comparison(&next.runner), before);
    assert!(next.banner.is_none(), "{:?}", next.banner);

    // Damaged: the banner says so and the selected run is loaded alone.
    let mut damaged = Memory(storage.0.clone());
    damaged.0.insert(
        brazo_app::STORAGE_COMPARISON.into(),
        "[compare]\ntitle = 3".into(),
    );
    let mut broken = start();
    broken.restore(&damaged);
    assert!(broken.compare.is_none());
    assert!(
        broken
            .banner
            .as_ref()
            .is_some_and(|b| b.contains("comparison kept from the last session")),
        "{:?}",
        broken.banner
    );
    assert_eq!(broken.runner.scenario(), &before.runs[0].scenario);

    // Out of compare mode, nothing of the comparison is kept.
    h.get_by_label("Leave compare").click();
    h.run();
    h.state_mut().save(&mut storage);
    let mut plain = start();
    plain.restore(&storage);
    assert!(plain.compare.is_none());
    assert_eq!(plain.runner.scenario(), &before.runs[0].scenario);
}
