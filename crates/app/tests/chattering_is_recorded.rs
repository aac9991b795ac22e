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

/// The τ spectrum of the last recorded samples of joint 1: the summed amplitude above
/// `cutoff_hz`, and the number of `S = 0` crossings in the last `n` phase points.
fn high_frequency_torque(scenario: Scenario, cutoff_hz: f64, n: usize) -> (f64, usize) {
    let mut r = Runner::new(scenario).expect("runner");
    r.step_for(8.0);
    assert!(r.error.is_none(), "{:?}", r.error);
    let store = r.series.lock();
    let tau = &store.series[&SeriesKey::TauCmd(0)].points;
    let spectrum = brazo_app::spectrum::amplitude_spectrum(tau);
    assert!(spectrum.len() > 100, "{} spectrum lines", spectrum.len());
    let high = spectrum
        .iter()
        .filter(|p| p[0] > cutoff_hz)
        .map(|p| p[1])
        .sum();
    let pts = &store.series[&SeriesKey::Phase(0)].points;
    let s: Vec<f64> = pts[pts.len() - n..]
        .iter()
        .map(|p| f64::from(p[0]) + f64::from(p[1]))
        .collect();
    let crossings = s
        .windows(2)
        .filter(|w| w[0].signum() != w[1].signum())
        .count();
    (high, crossings)
}

/// Super-twisting against sign, sat and tanh under the same 1 ms hold, as the Spectrum view
/// shows them: its torque carries a small part of sign's content above 50 Hz (the sign law's
/// chattering is a square wave at the sample rate), like the boundary layers, while its
/// surface is reached exactly, not within a layer.
#[test]
fn super_twisting_has_the_torque_spectrum_of_a_boundary_layer() {
    let st = Scenario::from_toml_str(
        brazo_sim::presets::preset("seed000_super_twisting").expect("preset"),
    )
    .expect("parses");
    let (sign, sign_crossings) = high_frequency_torque(scenario("sign"), 50.0, 1000);
    let (twisting, _) = high_frequency_torque(st, 50.0, 1000);
    for switch in ["sat", "tanh"] {
        let (layer, _) = high_frequency_torque(scenario(switch), 50.0, 1000);
        assert!(
            layer < 0.1 * sign,
            "{switch}: {layer} against sign's {sign}"
        );
    }
    assert!(sign_crossings > 100, "sign: {sign_crossings} crossings");
    assert!(
        twisting < 0.1 * sign,
        "super-twisting's τ above 50 Hz: {twisting} against sign's {sign}"
    );
}
