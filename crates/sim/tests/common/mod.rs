//! Shared helpers of the integration tests.
#![allow(dead_code)]

pub mod rne;

use brazo_sim::{Sample, Scenario, Session};

/// A small deterministic pseudo-random generator (xorshift64*), so tests need no seed crate.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed.max(1))
    }
    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// Parses a scenario or panics with the error (tests only).
pub fn scenario(text: &str) -> Scenario {
    Scenario::from_toml_str(text).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

pub fn session(text: &str) -> Session {
    Session::new(&scenario(text)).unwrap()
}

/// Every output row of a whole run, the final state included.
pub fn run_samples(text: &str) -> Vec<Sample> {
    let mut s = session(text);
    let mut out = Vec::new();
    while !s.finished() {
        out.push(s.step_sample().unwrap());
    }
    out.push(s.finish().unwrap());
    out
}

/// A seed-000 scenario with the given controller table body and control period.
pub fn planar2(
    controller: &str,
    q_deg: [f64; 2],
    duration_s: f64,
    step_s: f64,
    period_s: f64,
) -> String {
    format!(
        "name = \"test\"\nduration_s = {duration_s}\n[robot]\nmodel = \"planar2\"\n[initial]\nq_deg = [{}, {}]\n\
         [reference]\nkind = \"ramp\"\nq0_deg = [0.0, 0.0]\nrate_rad_s = [0.2, 0.2]\n[controller]\n{controller}\n\
         [integrator]\nkind = \"rk4\"\nstep_s = {step_s}\n[control]\nperiod_s = {period_s}\n",
        q_deg[0], q_deg[1]
    )
}
