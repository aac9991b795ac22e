//! The phase-plane recording keeps every control period, so the zig-zag of a sampled sign
//! law across the sliding surface survives (decimation would hide it), and a tanh boundary
//! layer shows none.

use brazo_app::runner::Runner;
use brazo_app::series::SeriesKey;
use brazo_sim::Scenario;

fn scenario(switch: &str) -> Scenario {
    let toml = brazo_sim::presets::PRESETS
        .iter()
        .find(|p| p.0 == "seed000_table2_sliding_k1.toml")
        .map(|p| p.1)
        .expect("preset");
    let mut s = Scenario::from_toml_str(toml).expect("parses");
    s.controller.set("switch", switch);
    if switch != "sign" {
        s.controller.set("phi", 0.05);
    }
    s
}

/// Sign changes of `S = λ e + ė` over the last `n` recorded phase points of joint 1.
fn surface_sign_changes(switch: &str, n: usize) -> (usize, usize) {
    let mut r = Runner::new(scenario(switch)).expect("runner");
    r.step_for(8.0);
    assert!(r.error.is_none(), "{:?}", r.error);
    let store = r.series.lock();
    let pts = &store.series[&SeriesKey::Phase(0)].points;
    let tail = &pts[pts.len() - n..];
    let s: Vec<f64> = tail
        .iter()
        .map(|p| f64::from(p[0]) + f64::from(p[1]))
        .collect();
    let changes = s
        .windows(2)
        .filter(|w| w[0].signum() != w[1].signum())
        .count();
    (changes, pts.len())
}

#[test]
fn sign_law_zig_zags_on_the_surface_and_tanh_does_not() {
    let (sign_changes, recorded) = surface_sign_changes("sign", 1000);
    // One point per control period (1 ms) over 8 s.
    assert!(recorded >= 8000, "recorded {recorded} points");
    let (tanh_changes, _) = surface_sign_changes("tanh", 1000);
    assert!(
        sign_changes > 100,
        "sign law: only {sign_changes} crossings of S = 0 in the last 1000 control periods"
    );
    assert!(
        tanh_changes < sign_changes / 10,
        "tanh: {tanh_changes} crossings vs sign: {sign_changes}"
    );
}
