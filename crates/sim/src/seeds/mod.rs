//! The seeds against Brazo: every cell of seed 000's Tables 1–5 and of seed 003's L2 comparison
//! (31), the seed's printed value beside Brazo's with a verdict, and the findings drawn from
//! them — the one source for `brazo tables`, the app's Seeds panel and the README.
//!
//! A cell names a [`Run`] (a preset, optionally with dotted-key overrides) and a [`Quantity`].
//! [`runs`] lists the runs a set of cells needs, [`cells`] turns their metrics into verdicts,
//! and [`findings`] states, with the computed numbers, what the cells show. Nothing a finding
//! says is typed by hand: a finding that is a number is computed from the cells.
//!
//! ## Verdicts
//! A printed value `s` and Brazo's `o` **agree** when `|o − s|` is within half a unit of the
//! seed's last printed digit or 3 % of `|s|`, whichever is larger; they are **close** within
//! 10 %; otherwise they **differ**. A printed range `a to b` agrees when `o` lies in it, a
//! bound `<= b` when `o ≤ b`, and a dash (the seed prints "-") when Brazo has no value either.

use std::collections::BTreeMap;
use std::f64::consts::PI;

use crate::compare::set_key;
use crate::fmath;
use crate::metrics::MetricsReport;
use crate::{presets, Scenario, Session};

mod checks;
mod errata;
mod findings;
mod items;
mod tables;

pub use checks::*;
pub use errata::*;
pub use findings::findings;
pub use items::*;
pub use tables::specs;

/// One run a cell needs: a preset and dotted-key overrides.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    /// Preset name (see [`presets::preset`]).
    pub preset: &'static str,
    /// `(dotted key, number)` overrides.
    pub set: Vec<(&'static str, f64)>,
}

impl Run {
    /// The preset as it is.
    pub fn plain(preset: &'static str) -> Self {
        Self {
            preset,
            set: Vec::new(),
        }
    }

    /// The preset with one number set.
    pub fn with(preset: &'static str, key: &'static str, value: f64) -> Self {
        Self {
            preset,
            set: vec![(key, value)],
        }
    }

    /// A stable key for maps of results.
    pub fn id(&self) -> String {
        let mut s = self.preset.to_string();
        for (k, v) in &self.set {
            s.push_str(&format!(" {k}={v}"));
        }
        s
    }

    /// The scenario of this run.
    ///
    /// # Errors
    /// A missing preset or an override the scenario refuses.
    pub fn scenario(&self) -> Result<Scenario, String> {
        let text = presets::preset(self.preset)
            .ok_or_else(|| format!("preset {} is missing", self.preset))?;
        let mut sc = crate::load(text)
            .map_err(|e| format!("{}: {e}", self.preset))?
            .scenario;
        for (k, v) in &self.set {
            sc = set_key(&sc, k, toml::Value::Float(*v)).map_err(|e| format!("{k}: {e}"))?;
        }
        Ok(sc)
    }

    /// Runs to the end (metrics up to a failure are kept by the caller's choice: a failure is
    /// an `Err` here).
    ///
    /// # Errors
    /// The scenario's or the simulation's error.
    pub fn run(&self) -> Result<MetricsReport, String> {
        let sc = self.scenario()?;
        let mut s = Session::new(&sc).map_err(|e| e.to_string())?;
        s.run_to_end().map_err(|e| e.to_string())
    }
}

/// What one cell measures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Quantity {
    /// `E_τi = ∫ τ_i² dt` of joint `i` (0-based) over the run's effort window.
    Effort(usize),
    /// Reaching time of joint `i`.
    Reaching(usize),
    /// Settling time of joint `i`.
    Settling(usize),
    /// `L2[q̃]` (31) in degrees.
    L2Deg,
    /// `T · τ_i(0)²`: the effort a torque held at its initial value would give over the
    /// horizon `T` (s). No run needed.
    HeldStartEffort { joint: usize, horizon_s: f64 },
    /// Peak commanded `|τ_i|` as a percentage of the motor limit of joint `i`.
    PeakCommandPct(usize),
}

impl Quantity {
    /// Whether the cell needs the run's metrics (else only its state at t = 0).
    pub fn needs_run(self) -> bool {
        !matches!(self, Self::HeldStartEffort { .. })
    }
}

/// What the seed prints in a cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Printed {
    /// A number, and half a unit of its last printed digit.
    Value { value: f64, half_unit: f64 },
    /// A range `lo to hi`.
    Range(f64, f64),
    /// An upper bound.
    AtMost(f64),
    /// "-": the seed gives no value.
    Dash,
}

impl Printed {
    /// Reads `"3.04"`, `"1.6e4"`, `"80 to 85"`, `"<= 100"` or `"-"`.
    pub fn parse(text: &str) -> Option<Self> {
        let t = text.trim();
        if t == "-" {
            return Some(Self::Dash);
        }
        if let Some(b) = t.strip_prefix("<=") {
            return b.trim().parse().ok().map(Self::AtMost);
        }
        if let Some((a, b)) = t.split_once(" to ") {
            return Some(Self::Range(a.trim().parse().ok()?, b.trim().parse().ok()?));
        }
        let value: f64 = t.parse().ok()?;
        let (mantissa, exp) = match t.split_once(['e', 'E']) {
            Some((m, e)) => (m, e.parse::<i32>().ok()?),
            None => (t, 0),
        };
        let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
        Some(Self::Value {
            value,
            half_unit: 0.5 * fmath::powi(10.0, exp - decimals),
        })
    }
}

/// A verdict on one cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    Agrees,
    Close,
    Differs,
    /// The seed has no such cell (a column or row Brazo adds).
    BrazoOnly,
}

impl Verdict {
    /// The word printed.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Agrees => "agrees",
            Self::Close => "close",
            Self::Differs => "differs",
            Self::BrazoOnly => "Brazo only",
        }
    }
}

/// The verdict rule of the module documentation.
pub fn judge(printed: Option<&str>, ours: Option<f64>) -> Verdict {
    let Some(p) = printed.and_then(Printed::parse) else {
        return Verdict::BrazoOnly;
    };
    match (p, ours) {
        (Printed::Dash, None) => Verdict::Agrees,
        (Printed::Dash, Some(_)) | (_, None) => Verdict::Differs,
        (Printed::Value { value, half_unit }, Some(o)) => {
            let d = (o - value).abs();
            if d <= half_unit.max(0.03 * value.abs()) {
                Verdict::Agrees
            } else if d <= 0.10 * value.abs() {
                Verdict::Close
            } else {
                Verdict::Differs
            }
        }
        (Printed::Range(lo, hi), Some(o)) => {
            if (lo..=hi).contains(&o) {
                Verdict::Agrees
            } else if o >= 0.9 * lo && o <= 1.1 * hi {
                Verdict::Close
            } else {
                Verdict::Differs
            }
        }
        (Printed::AtMost(b), Some(o)) => {
            if o <= b {
                Verdict::Agrees
            } else {
                Verdict::Differs
            }
        }
    }
}

/// One cell of a seed table.
#[derive(Clone, Debug, PartialEq)]
pub struct CellSpec {
    pub table: &'static str,
    pub row: String,
    pub column: String,
    pub run: Run,
    pub quantity: Quantity,
    /// The printed text; `None` for a cell only Brazo has.
    pub seed: Option<&'static str>,
}

/// A computed cell.
#[derive(Clone, Debug, PartialEq)]
pub struct CellResult {
    pub spec: CellSpec,
    pub ours: Option<f64>,
    pub verdict: Verdict,
}

impl CellResult {
    /// The printed number (the middle of a range).
    pub fn seed_value(&self) -> Option<f64> {
        match self.spec.seed.and_then(Printed::parse)? {
            Printed::Value { value, .. } => Some(value),
            Printed::Range(a, b) => Some(0.5 * (a + b)),
            Printed::AtMost(b) => Some(b),
            Printed::Dash => None,
        }
    }

    /// `ours / seed − 1` in percent.
    pub fn diff_pct(&self) -> Option<f64> {
        let s = self.seed_value()?;
        let o = self.ours?;
        (s != 0.0).then(|| 100.0 * (o / s - 1.0))
    }
}

pub const T1: &str = "Seed 000 Table 1";
pub const T2: &str = "Seed 000 Table 2";
pub const T3: &str = "Seed 000 Table 3";
pub const T4: &str = "Seed 000 Table 4";
pub const T5: &str = "Seed 000 Table 5";
pub const L2: &str = "Seed 003 L2 norm (31)";
pub const RULE30: &str = "Seed 003 rule (30), delta = 0.85 omega";
/// Topics of the checks (findings that are not table cells).
pub const STRICT: &str = "Seed 003 strict Lyapunov function (23)";
pub const LAW21: &str = "Seed 000 law (21)";
pub const CORIOLIS: &str = "Seed 000 Coriolis matrix";
pub const REACHING: &str = "Reaching time, continuous sign control";

/// The seed's horizon for Table 1 (its figures 14–16 run 10 s).
pub const TABLE1_HORIZON_S: f64 = 10.0;
/// The horizon of Tables 4–5's runs (the seed gives none; its `t_2 = 12.7 s` exceeds 10 s).
pub const TABLE45_HORIZON_S: f64 = 20.0;
/// The caption's threshold of Table 3, 0.05°, in radians.
pub const CAPTION_005_DEG_RAD: f64 = 0.05 * std::f64::consts::PI / 180.0;

fn spec(
    table: &'static str,
    row: impl Into<String>,
    column: impl Into<String>,
    run: Run,
    quantity: Quantity,
    seed: Option<&'static str>,
) -> CellSpec {
    CellSpec {
        table,
        row: row.into(),
        column: column.into(),
        run,
        quantity,
        seed,
    }
}

/// The runs `specs` need, each once, in first-use order.
pub fn runs(specs: &[CellSpec]) -> Vec<Run> {
    let mut out: Vec<Run> = Vec::new();
    for s in specs.iter().filter(|s| s.quantity.needs_run()) {
        if !out.iter().any(|r| r.id() == s.run.id()) {
            out.push(s.run.clone());
        }
    }
    out
}

/// Results of runs by [`Run::id`].
pub type Reports = BTreeMap<String, Result<MetricsReport, String>>;

/// Runs every run of `specs` one after the other (callers with threads use [`runs`] and
/// [`Run::run`] in parallel instead).
pub fn run_all(specs: &[CellSpec]) -> Reports {
    runs(specs).iter().map(|r| (r.id(), r.run())).collect()
}

fn value(spec: &CellSpec, reports: &Reports) -> Result<Option<f64>, String> {
    if let Quantity::HeldStartEffort { joint, horizon_s } = spec.quantity {
        let sc = spec.run.scenario()?;
        let s = Session::new(&sc).map_err(|e| e.to_string())?;
        let tau = s.sample().map_err(|e| e.to_string())?.tau_cmd[joint];
        return Ok(Some(horizon_s * tau * tau));
    }
    let m = match reports.get(&spec.run.id()) {
        Some(Ok(m)) => m,
        Some(Err(e)) => return Err(format!("{}: {e}", spec.run.id())),
        None => return Err(format!("{} was not run", spec.run.id())),
    };
    Ok(match spec.quantity {
        Quantity::Effort(j) => Some(m.joints[j].effort_nm2_s),
        Quantity::Reaching(j) => m.joints[j].reaching_s,
        Quantity::Settling(j) => m.joints[j].settling_s,
        Quantity::L2Deg => Some(m.l2_deg()),
        Quantity::PeakCommandPct(j) => {
            let sc = spec.run.scenario()?;
            let limits = Session::new(&sc)
                .map_err(|e| e.to_string())?
                .robot_torque_limits();
            Some(100.0 * m.joints[j].peak_tau_cmd_nm / limits[j])
        }
        Quantity::HeldStartEffort { .. } => None,
    })
}

/// The cells from the runs' results.
///
/// # Errors
/// A run that failed or is missing.
pub fn cells(specs: Vec<CellSpec>, reports: &Reports) -> Result<Vec<CellResult>, String> {
    specs
        .into_iter()
        .map(|spec| {
            let ours = value(&spec, reports)?;
            let verdict = judge(spec.seed, ours);
            Ok(CellResult {
                spec,
                ours,
                verdict,
            })
        })
        .collect()
}

/// A finding: what a table (or a check) shows, with the computed numbers.
#[derive(Clone, Debug, PartialEq)]
pub struct Finding {
    /// The table or topic it is about.
    pub topic: &'static str,
    pub text: String,
}

/// A number as the findings print it (4 significant digits, no trailing zeros).
pub fn num(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if !(1e-3..1e5).contains(&a) {
        return format!("{x:.3e}");
    }
    let digits = (3 - fmath::log10(a).floor() as i32).max(0) as usize;
    let s = format!("{x:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn find<'a>(
    cells: &'a [CellResult],
    table: &str,
    row: &str,
    column: &str,
) -> Option<&'a CellResult> {
    cells
        .iter()
        .find(|c| c.spec.table == table && c.spec.row == row && c.spec.column == column)
}

fn range_of(xs: &[f64]) -> String {
    let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if xs.is_empty() {
        "-".into()
    } else if (hi - lo).abs() <= 1e-3 * hi.abs() {
        num(lo)
    } else {
        format!("{}–{}", num(lo), num(hi))
    }
}

/// `seed / ours` of the given cells.
fn ratios<'a>(cells: impl Iterator<Item = &'a CellResult>) -> Vec<f64> {
    cells
        .filter_map(|c| Some(c.seed_value()? / c.ours?))
        .filter(|r| r.is_finite() && *r > 0.0)
        .collect()
}

/// The largest gravity torque of the seed-000 arm (joint 1, arm horizontal).
fn planar2_gravity_max() -> f64 {
    let arm = crate::robot::Planar2::default();
    ((arm.m1_kg + arm.m2_kg) * arm.l1_m + arm.m2_kg * arm.l2_m) * arm.gravity_m_s2
}

/// The largest eigenvalue of the seed-000 arm's `M(θ)` over `θ2`.
fn planar2_lambda_max() -> f64 {
    use crate::robot::Robot as _;
    let arm = crate::robot::Planar2::default();
    (0..=360)
        .map(|k| {
            let q = crate::linalg::Vector::<2>::new(0.0, f64::from(k).to_radians());
            let m = arm.inertia(&q);
            let (a, b, d) = (m[(0, 0)], m[(0, 1)], m[(1, 1)]);
            0.5 * (a + d) + (0.25 * (a - d) * (a - d) + b * b).sqrt()
        })
        .fold(0.0, f64::max)
}

/// The `kp`, `kv` of a PD preset, printed.
fn pd_gains(preset: &'static str) -> (String, String) {
    let show = |sc: &Scenario, key: &str| match sc.controller.params.get(key) {
        Some(crate::params::ParamValue::List(v)) => {
            v.iter().map(|x| num(*x)).collect::<Vec<_>>().join(", ")
        }
        Some(crate::params::ParamValue::Number(x)) => num(*x),
        _ => "-".into(),
    };
    match Run::plain(preset).scenario() {
        Ok(sc) => (show(&sc, "kp"), show(&sc, "kv")),
        Err(_) => ("-".into(), "-".into()),
    }
}

fn list_or_none(v: &[String]) -> String {
    if v.is_empty() {
        "none".into()
    } else {
        v.join(", ")
    }
}
