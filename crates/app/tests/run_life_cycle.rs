//! A run has a life cycle (it ends at `duration_s`: pause, continue or loop) and its recording
//! stays bounded however long it runs.

use brazo_app::runner::{AtEnd, Runner};
use brazo_app::series::{SeriesKey, SERIES_CAPACITY};
use brazo_sim::Scenario;

fn scenario(duration_s: f64) -> Scenario {
    let text = format!(
        "duration_s = {duration_s}\n[robot]\nmodel = \"planar2\"\n[initial]\nq_deg = [30.0, -60.0]\n\
         [reference]\nkind = \"setpoint\"\n[controller]\nkind = \"sliding\"\nk = [3.0, 3.0]\n\
         [integrator]\nstep_s = 1e-3\n[control]\nperiod_s = 1e-3\n"
    );
    brazo_sim::load(&text).expect("scenario").scenario
}

#[test]
fn the_run_pauses_at_its_duration_with_the_final_state_shown() {
    let mut r = Runner::new(scenario(0.5)).expect("runner");
    r.step_for(2.0);
    assert!(
        (r.session.time_s() - 0.5).abs() < 1e-12,
        "{}",
        r.session.time_s()
    );
    assert!(!r.running);
    assert!(r.at_duration());
    let store = r.series.lock();
    let last = store.last(SeriesKey::Q(0)).expect("recorded");
    assert!(
        (f64::from(last[0]) - 0.5).abs() < 1e-6,
        "last sample at t = {}",
        last[0]
    );
}

#[test]
fn continue_goes_past_the_duration_and_loop_starts_again() {
    let mut r = Runner::new(scenario(0.5)).expect("runner");
    r.at_end = AtEnd::Continue;
    r.step_for(1.0);
    assert!(r.session.time_s() > 0.99);
    assert!(r.running);

    let mut r = Runner::new(scenario(0.5)).expect("runner");
    r.at_end = AtEnd::Loop;
    r.step_for(0.5);
    assert!(r.running);
    // At the end: the next stepping starts from t = 0 again.
    r.step_for(0.2);
    assert!(r.session.time_s() < 0.5, "{}", r.session.time_s());
    assert!(r.running);
}

#[test]
fn an_hour_long_recording_stays_bounded() {
    let mut r = Runner::new(scenario(3600.0)).expect("runner");
    r.step_for(3600.0);
    assert!(r.error.is_none(), "{:?}", r.error);
    let store = r.series.lock();
    for (key, s) in &store.series {
        assert!(
            s.points.len() <= SERIES_CAPACITY,
            "{key:?}: {}",
            s.points.len()
        );
    }
    // The whole hour is still there, from t = 0 to the end.
    let q = &store.series[&SeriesKey::Q(0)].points;
    assert_eq!(q.first().map(|p| p[0]), Some(0.0));
    assert!(q.last().is_some_and(|p| p[0] > 3599.0));
    assert!(store.vdot_positive.len() <= 4096);
}
