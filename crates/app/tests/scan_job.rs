//! The app's background scan: the same metrics as a headless run of each value, the rows of
//! `brazo scan`, bad values refused up front, and the window driven through the UI.

mod common;

use brazo_app::scan::Job;
use common::{harness, preset};
use egui_kittest::kittest::Queryable as _;

fn short(name: &str, duration_s: f64) -> brazo_sim::Scenario {
    let mut sc = preset(name);
    sc.duration_s = duration_s;
    sc
}

fn wait(job: &mut Job) {
    let start = std::time::Instant::now();
    while !job.finished() {
        job.poll(web_time::Duration::from_millis(20));
        std::thread::sleep(std::time::Duration::from_millis(2));
        assert!(start.elapsed().as_secs() < 120, "scan did not finish");
    }
}

#[test]
fn a_scan_gives_the_metrics_of_each_run_alone() {
    let base = short("seed000_sliding_sat.toml", 1.0);
    let values = vec![0.01, 0.05, 0.2];
    let mut job = Job::new(&base, "controller.phi", values.clone()).expect("valid scan");
    wait(&mut job);
    assert!((job.progress() - 1.0).abs() < 1e-12);
    for (v, r) in values.iter().zip(job.results()) {
        let sc = brazo_sim::compare::set_number(&base, "controller.phi", *v).unwrap();
        let alone = brazo_sim::compare::run_outcome(&sc).unwrap();
        let got = r.expect("done");
        assert_eq!(got.report, alone.report, "phi = {v}");
        assert!(got.error.is_none());
    }
    let csv = job.csv();
    let mut lines = csv.lines();
    assert!(lines
        .next()
        .unwrap()
        .starts_with("value,joint,effort_nm2_s,"));
    assert_eq!(lines.count(), 6);
}

#[test]
fn a_bad_value_is_refused_before_anything_runs() {
    let base = short("seed000_table45_sliding.toml", 0.1);
    let err = Job::new(&base, "control.period_s", vec![1e-3, 1.5e-4])
        .err()
        .expect("refused");
    assert!(
        err.contains("0.00015") && err.contains("whole multiple"),
        "{err}"
    );
    assert!(Job::new(&base, "controller.k", vec![]).is_err());
}

#[test]
fn the_scan_window_runs_a_scan_from_the_ui() {
    let mut h = harness(short("seed000_table45_sliding.toml", 0.5));
    h.run();
    h.get_by_label("Scan a parameter…").click();
    h.run();
    h.get_by_label("Run scan").click();
    // The window repaints while the scan runs: step frames rather than wait for quiet.
    h.step();
    h.step();
    let job = h
        .state_mut()
        .tools
        .get_mut::<brazo_app::scan::ScanUi>()
        .expect("registered")
        .job
        .as_mut()
        .expect("a scan started");
    wait(job);
    h.step();
    h.run();
    h.get_by_label("Copy CSV");
    let job = h
        .state()
        .tools
        .get::<brazo_app::scan::ScanUi>()
        .expect("registered")
        .job
        .as_ref()
        .unwrap();
    assert_eq!(job.key, "controller.lambda");
    assert_eq!(job.results().len(), 8);
}
