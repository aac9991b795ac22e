//! Performance metrics with the seeds' definitions, accumulated while the simulation runs
//! (no trace needed, memory constant).
//!
//! - Effort `E_τi = ∫ τ_i² dt` of the applied torque over `[0, T_E]` (seed 000 Tables 1, 2,
//!   4; `T_E` = `effort_window_s`, the whole run when unset): composite trapezoid for
//!   continuous control, exact rectangle sum for a zero-order hold.
//! - Reaching time `t_r,i`: first instant with `|S_i| ≤ tol_i` or a sign change of `S_i`
//!   (seed 000 eq. (36), Tables 2–3; sliding-mode law only). Under continuous sign control
//!   the RK4 stages' signs cancel and `S_i` comes to rest within about `±k_i h` of the surface
//!   without changing sign, so a fixed `tol` misses the reaching for large `k·h` (k = 50,
//!   h = 0.1 ms: `S` rests near 5e-3). Unless `reach_tolerance` is set, `tol_i =
//!   max(1e-3, 2 k_i h)` there ([`MetricsAccumulator::with_reach_tolerance`]).
//! - Settling time: the first instant after which `|e_i|` stays below a threshold
//!   (seed 000 Tables 3, 5).
//! - `L2[q̃] = √(1/T_e ∫_0^{T_e} ‖q̃‖² dt)` (seed 003 eq. (31)), rectangle rule.
//! - Peak `|τ|`, share of samples where the command exceeded the limit, and a chattering
//!   index: sign changes of `S_i` per second and total variation of `τ_i` per second.
//! - Time with `V̇ > 0` (laws with a Lyapunov function): the time the law's own certificate
//!   is violated along the actual closed loop (saturation, sampling, a perturbed plant).
//!   A sample counts when `V̇ > 1e-12·(1 + |V|)` (rounding of a vanishing `V̇` does not).

use crate::linalg::Vector;
use crate::record::Evaluation;

/// Whether a sample counts as `V̇ > 0`: above `1e-12·(1 + |V|)`, so that the rounding of a
/// vanishing `V̇` (a conservative loop) does not. The metric and the views' shading use it.
#[inline]
pub fn vdot_is_positive(v: f64, vdot: f64) -> bool {
    vdot > 1e-12 * (1.0 + v.abs())
}

/// Thresholds and windows of the metrics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetricsConfig {
    /// Settling threshold on `|e_i|` (rad).
    pub settle_threshold_rad: f64,
    /// Reaching tolerance on `|S_i|` (all joints; see
    /// [`MetricsAccumulator::with_reach_tolerance`] for one per joint).
    pub reach_tolerance: f64,
    /// `T_e` of the L2 norm (s); the whole run when `None`.
    pub l2_window_s: Option<f64>,
    /// `T_E` of the effort integral (s); the whole run when `None`.
    pub effort_window_s: Option<f64>,
    /// Simulation step (s).
    pub step_s: f64,
    /// Torques are held between samples (zero-order hold).
    pub zero_order_hold: bool,
}

/// Per-joint results.
#[derive(Clone, Debug, PartialEq)]
pub struct JointMetrics {
    /// `∫ τ_i² dt` ((N m)² s).
    pub effort_nm2_s: f64,
    /// Reaching time (s), sliding-mode law only.
    pub reaching_s: Option<f64>,
    /// Settling time (s); `None` if `|e_i|` was above the threshold at the end.
    pub settling_s: Option<f64>,
    /// Peak applied `|τ_i|` (N m).
    pub peak_tau_nm: f64,
    /// Peak commanded `|τ_i|` (N m).
    pub peak_tau_cmd_nm: f64,
    /// Share of samples whose command exceeded the limit.
    pub saturated_share: f64,
    /// Sign changes of `S_i` per second (sliding-mode law only).
    pub s_sign_changes_per_s: Option<f64>,
    /// Total variation of applied `τ_i` per second (N m/s).
    pub tau_variation_nm_per_s: f64,
    /// Final `|e_i|` (rad).
    pub final_error_rad: f64,
}

/// The CSV columns of one joint's metrics (units in the names), in the order of
/// [`JointMetrics::values`]; `brazo compare` and `brazo scan` print them after their key
/// columns, the app's comparison table shows the same.
pub const METRIC_COLUMNS: &[&str] = &[
    "effort_nm2_s",
    "reach_s",
    "settle_s",
    "l2_rad",
    "peak_tau_nm",
    "saturated_pct",
    "s_sign_changes_per_s",
    "tau_variation_nm_per_s",
    "vdot_positive_s",
    "final_error_rad",
];

/// One line per [`METRIC_COLUMNS`] entry: what it measures.
pub const METRIC_DOCS: &[&str] = &[
    "effort ∫τ² dt of the applied torque over the effort window (seed 000 Tables 1, 2, 4)",
    "reaching time: first |S| ≤ tolerance or sign change of S (sliding law; seed 000 eq. (36))",
    "settling time: |e| stays below the threshold from then on (seed 000 Tables 3, 5)",
    "L2 norm of the error over its window (seed 003 eq. (31)), the same for every joint",
    "peak applied |τ|",
    "share of samples whose command exceeded the torque limit, %",
    "sign changes of S per second (chattering; sliding law)",
    "total variation of τ per second (chattering)",
    "time with dV/dt > 0 along the actual closed loop (laws with a V)",
    "|e| at the end of what ran",
];

impl MetricsReport {
    /// The values of [`METRIC_COLUMNS`] for joint `joint` (0-based); `None` = not defined
    /// (no reaching for a law without `S`, not settled, no `V`).
    pub fn values(&self, joint: usize) -> Vec<Option<f64>> {
        let Some(j) = self.joints.get(joint) else {
            return vec![None; METRIC_COLUMNS.len()];
        };
        vec![
            Some(j.effort_nm2_s),
            j.reaching_s,
            j.settling_s,
            Some(self.l2_rad),
            Some(j.peak_tau_nm),
            Some(100.0 * j.saturated_share),
            j.s_sign_changes_per_s,
            Some(j.tau_variation_nm_per_s),
            self.vdot_positive_s,
            Some(j.final_error_rad),
        ]
    }
}

/// All results of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct MetricsReport {
    /// Simulated time (s).
    pub duration_s: f64,
    /// Per joint.
    pub joints: Vec<JointMetrics>,
    /// `L2[q̃]` (rad).
    pub l2_rad: f64,
    /// `T_e` used (s).
    pub l2_window_s: f64,
    /// Settling threshold used (rad).
    pub settle_threshold_rad: f64,
    /// `T_E` of the effort (s).
    pub effort_window_s: f64,
    /// Time with `V̇ > 0` (s); `None` for a law without a Lyapunov function, or when the
    /// session does not count it ([`crate::Session::with_lyapunov_metric`]).
    pub vdot_positive_s: Option<f64>,
}

impl MetricsReport {
    /// `L2[q̃]` in degrees (the unit of seed 003's figures).
    pub fn l2_deg(&self) -> f64 {
        self.l2_rad.to_degrees()
    }
}

/// `f64::max(peak, x)` for a `peak` that is never NaN (a running peak of magnitudes from
/// +0): `x` when it is larger, else `peak` (NaN `x` keeps `peak`, as `max` does), in one
/// compare-and-select where `max` also tests `peak` for NaN.
#[inline(always)]
fn larger(peak: f64, x: f64) -> f64 {
    if x > peak {
        x
    } else {
        peak
    }
}

/// Streaming accumulator.
#[derive(Clone, Debug, PartialEq)]
pub struct MetricsAccumulator<const N: usize> {
    cfg: MetricsConfig,
    samples: u64,
    t_last: f64,
    tau2_sum: [f64; N],
    tau2_first: [f64; N],
    tau2_last: [f64; N],
    l2_sum: f64,
    l2_samples: u64,
    peak_tau: [f64; N],
    peak_cmd: [f64; N],
    saturated: [u64; N],
    reach_s: [Option<f64>; N],
    /// The last sample's sliding surface (read only once `has_surface`: a sample had one).
    prev_s: [f64; N],
    sign_changes: [u64; N],
    has_surface: bool,
    settle_candidate: [Option<f64>; N],
    above: [bool; N],
    tv: [f64; N],
    /// The last sample's applied torque (read only after the first sample).
    prev_tau: [f64; N],
    final_err: [f64; N],
    effort_samples: u64,
    vdot_positive: u64,
    has_lyapunov: bool,
    reach_tol: [f64; N],
    /// The arm's joints, `≤ N` (the report's per-joint entries; see [`crate::robot::Robot`]).
    joints: usize,
}

impl<const N: usize> MetricsAccumulator<N> {
    /// An empty accumulator.
    pub fn new(cfg: MetricsConfig) -> Self {
        Self {
            cfg,
            samples: 0,
            t_last: 0.0,
            tau2_sum: [0.0; N],
            tau2_first: [0.0; N],
            tau2_last: [0.0; N],
            l2_sum: 0.0,
            l2_samples: 0,
            peak_tau: [0.0; N],
            peak_cmd: [0.0; N],
            saturated: [0; N],
            reach_s: [None; N],
            prev_s: [0.0; N],
            sign_changes: [0; N],
            has_surface: false,
            settle_candidate: [Some(0.0); N],
            above: [false; N],
            tv: [0.0; N],
            prev_tau: [0.0; N],
            final_err: [0.0; N],
            effort_samples: 0,
            vdot_positive: 0,
            has_lyapunov: false,
            reach_tol: [cfg.reach_tolerance; N],
            joints: N,
        }
    }

    /// The same accumulator reporting the first `n` joints (an arm of `n < N` joints).
    #[must_use]
    pub fn with_joints(mut self, n: usize) -> Self {
        self.joints = n.min(N);
        self
    }

    /// One reaching tolerance per joint (the sliding law under continuous control:
    /// `max(1e-3, 2 k_i h)`, see the module documentation).
    #[must_use]
    pub fn with_reach_tolerance(mut self, tol: [f64; N]) -> Self {
        self.reach_tol = tol;
        self
    }

    /// The reaching tolerance of each joint.
    pub fn reach_tolerance(&self) -> [f64; N] {
        self.reach_tol
    }

    /// The configuration.
    pub fn config(&self) -> &MetricsConfig {
        &self.cfg
    }

    /// Adds the evaluation at one grid point (every step, in order). Not inlined: inlined
    /// into the step loop it left the loop's registers to spill (callgrind,
    /// `examples/steps_per_law --steps 44000`, 2026-12-24: PD + gravity 63.74 → 62.81 M
    /// instructions, every law 0.1–1.5 % fewer).
    #[inline(never)]
    pub fn record(
        &mut self,
        e: &Evaluation<N>,
        surface: Option<&Vector<N>>,
        lyapunov: Option<(f64, f64)>,
        limit: Option<&Vector<N>>,
    ) {
        let t = e.t_s;
        let first = self.samples == 0;
        let eps = 1e-9 * self.cfg.step_s;
        let in_effort = self.cfg.effort_window_s.is_none_or(|w| t <= w + eps);
        if in_effort {
            self.effort_samples += 1;
        }
        if let Some((v, vdot)) = lyapunov {
            self.has_lyapunov = true;
            if vdot_is_positive(v, vdot) {
                self.vdot_positive += 1;
            }
        }
        let err = e.state.q - e.reference.q;
        let in_window = self
            .cfg
            .l2_window_s
            .is_none_or(|w| t < w - 1e-9 * self.cfg.step_s);
        if in_window {
            self.l2_sum += err.norm_squared();
            self.l2_samples += 1;
        }
        let mut tau_now = [0.0; N];
        for i in 0..N {
            let tau = e.tau[i];
            tau_now[i] = tau;
            let t2 = tau * tau;
            if in_effort {
                self.tau2_sum[i] += t2;
                if first {
                    self.tau2_first[i] = t2;
                }
                self.tau2_last[i] = t2;
            }
            self.peak_tau[i] = larger(self.peak_tau[i], tau.abs());
            self.peak_cmd[i] = larger(self.peak_cmd[i], e.tau_cmd[i].abs());
            if let Some(l) = limit {
                if e.tau_cmd[i].abs() > l[i] {
                    self.saturated[i] += 1;
                }
            }
            let ae = err[i].abs();
            self.final_err[i] = ae;
            if ae > self.cfg.settle_threshold_rad {
                self.above[i] = true;
                self.settle_candidate[i] = None;
            } else if self.above[i] || first {
                self.above[i] = false;
                self.settle_candidate[i] = Some(t);
            }
        }
        if !first {
            for i in 0..N {
                self.tv[i] += (tau_now[i] - self.prev_tau[i]).abs();
            }
        }
        self.prev_tau = tau_now;
        if let Some(s) = surface {
            let had_surface = self.has_surface;
            self.has_surface = true;
            let mut now = [0.0; N];
            for i in 0..N {
                now[i] = s[i];
                let crossed = had_surface && self.prev_s[i] * s[i] < 0.0;
                if self.reach_s[i].is_none() && (s[i].abs() <= self.reach_tol[i] || crossed) {
                    self.reach_s[i] = Some(t);
                }
                if crossed {
                    self.sign_changes[i] += 1;
                }
            }
            self.prev_s = now;
        }
        self.samples += 1;
        self.t_last = t;
    }

    /// The results so far.
    pub fn report(&self) -> MetricsReport {
        let h = self.cfg.step_s;
        let duration = self.t_last;
        let per_s = |x: f64| if duration > 0.0 { x / duration } else { 0.0 };
        let joints = (0..self.joints)
            .map(|i| {
                let effort = if self.effort_samples < 2 {
                    0.0
                } else if self.cfg.zero_order_hold {
                    h * (self.tau2_sum[i] - self.tau2_last[i])
                } else {
                    h * (self.tau2_sum[i] - 0.5 * (self.tau2_first[i] + self.tau2_last[i]))
                };
                JointMetrics {
                    effort_nm2_s: effort,
                    reaching_s: self.reach_s[i],
                    settling_s: self.settle_candidate[i],
                    peak_tau_nm: self.peak_tau[i],
                    peak_tau_cmd_nm: self.peak_cmd[i],
                    saturated_share: if self.samples > 0 {
                        self.saturated[i] as f64 / self.samples as f64
                    } else {
                        0.0
                    },
                    s_sign_changes_per_s: self
                        .has_surface
                        .then(|| per_s(self.sign_changes[i] as f64)),
                    tau_variation_nm_per_s: per_s(self.tv[i]),
                    final_error_rad: self.final_err[i],
                }
            })
            .collect();
        let window = self
            .cfg
            .l2_window_s
            .unwrap_or(duration)
            .min(duration.max(h));
        let l2 = if window > 0.0 {
            (self.l2_sum * h / window).sqrt()
        } else {
            0.0
        };
        let effort_window = self.cfg.effort_window_s.unwrap_or(duration).min(duration);
        MetricsReport {
            duration_s: duration,
            joints,
            l2_rad: l2,
            l2_window_s: window,
            settle_threshold_rad: self.cfg.settle_threshold_rad,
            effort_window_s: effort_window,
            vdot_positive_s: self.has_lyapunov.then(|| {
                // Each sample stands for one step of the run (the last one for none).
                (self.vdot_positive.min(self.samples.saturating_sub(1))) as f64 * h
            }),
        }
    }
}
