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

const EFFORT_COLUMNS: [&str; 2] = ["E_tau1 (Nm)^2", "E_tau2 (Nm)^2"];

/// Every cell of the seeds' tables, and the columns Brazo adds to explain them.
pub fn specs() -> Vec<CellSpec> {
    let mut v = Vec::new();
    // Table 1: efforts of (19), (21), (23) for alpha = 0.29, 2.9, 29 from [-180, 180] deg.
    let t1: [(&str, &str, [[&str; 2]; 3]); 3] = [
        (
            "19",
            "(19)",
            [["1.6e4", "1.6e4"], ["1.8e6", "1.8e6"], ["1.9e8", "2.0e8"]],
        ),
        (
            "21",
            "(21)",
            [["72.1", "20.3"], ["547.8", "513.0"], ["5.5e4", "5.6e4"]],
        ),
        (
            "23",
            "(23)",
            [["119.2", "46.8"], ["3.4e3", "3.5e3"], ["3.8e5", "3.9e5"]],
        ),
    ];
    let t1_presets: [[&str; 3]; 3] = [
        [
            "seed000_table1_ctrl19_alpha0_29",
            "seed000_table1_ctrl19_alpha2_9",
            "seed000_table1_ctrl19_alpha29",
        ],
        [
            "seed000_table1_ctrl21_alpha0_29",
            "seed000_table1_ctrl21_alpha2_9",
            "seed000_table1_ctrl21_alpha29",
        ],
        [
            "seed000_table1_ctrl23_alpha0_29",
            "seed000_table1_ctrl23_alpha2_9",
            "seed000_table1_ctrl23_alpha29",
        ],
    ];
    for (l, (_, label, rows)) in t1.iter().enumerate() {
        for (k, alpha) in ["0.29", "2.9", "29"].iter().enumerate() {
            let preset = t1_presets[l][k];
            let row = format!("{label}, alpha = {alpha}");
            for j in 0..2 {
                v.push(spec(
                    T1,
                    row.clone(),
                    EFFORT_COLUMNS[j],
                    Run::plain(preset),
                    Quantity::Effort(j),
                    Some(rows[k][j]),
                ));
                v.push(spec(
                    T1,
                    row.clone(),
                    format!("{} as T tau{}(0)^2", EFFORT_COLUMNS[j], j + 1),
                    Run::plain(preset),
                    Quantity::HeldStartEffort {
                        joint: j,
                        horizon_s: TABLE1_HORIZON_S,
                    },
                    Some(rows[k][j]),
                ));
            }
        }
    }
    // Table 2: k sweep from [-180, 180] deg.
    for (k, preset, e1, e2, r1, r2) in [
        (1, "seed000_table2_sliding_k1", "6.5", "1.8", "2.9", "3.2"),
        (3, "seed000_table2_sliding_k3", "9.7", "2.4", "0.9", "1.1"),
        (
            10,
            "seed000_table2_sliding_k10",
            "24.4",
            "14.6",
            "0.3",
            "0.3",
        ),
        (
            50,
            "seed000_table2_sliding_k50",
            "548.1",
            "188.0",
            "0.07",
            "0.06",
        ),
    ] {
        let row = format!("k = {k}");
        let run = Run::plain(preset);
        v.push(spec(
            T2,
            &*row,
            EFFORT_COLUMNS[0],
            run.clone(),
            Quantity::Effort(0),
            Some(e1),
        ));
        v.push(spec(
            T2,
            &*row,
            EFFORT_COLUMNS[1],
            run.clone(),
            Quantity::Effort(1),
            Some(e2),
        ));
        v.push(spec(
            T2,
            &*row,
            "t_r1 (s)",
            run.clone(),
            Quantity::Reaching(0),
            Some(r1),
        ));
        v.push(spec(
            T2,
            &*row,
            "t_r2 (s)",
            run,
            Quantity::Reaching(1),
            Some(r2),
        ));
    }
    // Table 3: lambda sweep; settling to 0.05 rad (what matches) and to the caption's 0.05 deg.
    for (lam, preset, r1, r2, t1, t2) in [
        (
            "0.1",
            "seed000_table3_sliding_lambda0_1",
            "0.5",
            "0.2",
            "-",
            "-",
        ),
        (
            "0.5",
            "seed000_table3_sliding_lambda0_5",
            "1.8",
            "1.3",
            "9.3",
            "8.9",
        ),
        (
            "1",
            "seed000_table3_sliding_lambda1",
            "3.2",
            "2.9",
            "6.2",
            "5.9",
        ),
        (
            "1.5",
            "seed000_table3_sliding_lambda1_5",
            "4.8",
            "4.5",
            "6.3",
            "6.0",
        ),
    ] {
        let row = format!("lambda = {lam}");
        let run = Run::plain(preset);
        let deg = Run::with(preset, "metrics.settle_threshold_rad", CAPTION_005_DEG_RAD);
        v.push(spec(
            T3,
            &*row,
            "t_r1 (s)",
            run.clone(),
            Quantity::Reaching(0),
            Some(r1),
        ));
        v.push(spec(
            T3,
            &*row,
            "t_r2 (s)",
            run.clone(),
            Quantity::Reaching(1),
            Some(r2),
        ));
        v.push(spec(
            T3,
            &*row,
            "t_1 (s), 0.05 rad",
            run.clone(),
            Quantity::Settling(0),
            Some(t1),
        ));
        v.push(spec(
            T3,
            &*row,
            "t_2 (s), 0.05 rad",
            run,
            Quantity::Settling(1),
            Some(t2),
        ));
        v.push(spec(
            T3,
            &*row,
            "t_1 (s), 0.05 deg",
            deg.clone(),
            Quantity::Settling(0),
            Some(t1),
        ));
        v.push(spec(
            T3,
            &*row,
            "t_2 (s), 0.05 deg",
            deg,
            Quantity::Settling(1),
            Some(t2),
        ));
    }
    // Tables 4 and 5: from [30, -60] deg.
    let t45 = [
        (
            "seed000_table45_ctrl19",
            "(19)",
            "86.3",
            "18.2",
            "10.9",
            "12.7",
        ),
        (
            "seed000_table45_ctrl23",
            "(23)",
            "75.4",
            "17.9",
            "5.6",
            "6.9",
        ),
        (
            "seed000_table45_sliding",
            "sliding (49)",
            "26.4",
            "6.0",
            "3.04",
            "4.7",
        ),
    ];
    for (preset, label, e1, e2, _, _) in t45 {
        let run = Run::plain(preset);
        for (j, e) in [e1, e2].into_iter().enumerate() {
            v.push(spec(
                T4,
                label,
                EFFORT_COLUMNS[j],
                run.clone(),
                Quantity::Effort(j),
                Some(e),
            ));
            v.push(spec(
                T4,
                label,
                format!("{} as T tau{}(0)^2", EFFORT_COLUMNS[j], j + 1),
                run.clone(),
                Quantity::HeldStartEffort {
                    joint: j,
                    horizon_s: TABLE45_HORIZON_S,
                },
                Some(e),
            ));
        }
    }
    for (preset, label, _, _, t1, t2) in t45 {
        let run = Run::plain(preset);
        v.push(spec(
            T5,
            label,
            "t_1 (s)",
            run.clone(),
            Quantity::Settling(0),
            Some(t1),
        ));
        v.push(spec(
            T5,
            label,
            "t_2 (s)",
            run,
            Quantity::Settling(1),
            Some(t2),
        ));
    }
    // Seed 003: L2 norms, T_e = 10 s; Brazo adds the PD linearised from tau_so.
    for (preset, label, l2) in [
        ("seed003_pd", "PD (preset gains)", Some("31.451")),
        ("seed003_pd_linearised_so", "PD (linearised tau_so)", None),
        ("seed003_table2_tau_so", "tau_so", Some("30.014")),
        ("seed003_table2_tau_b", "tau_b", Some("28.860")),
        ("seed003_table2_tau_a", "tau_a", Some("25.460")),
        ("seed003_table2_tau_c", "tau_c", Some("25.236")),
        ("seed003_table2_tau_sub", "tau_sub", Some("21.076")),
    ] {
        v.push(spec(
            L2,
            label,
            "L2[q~] (deg)",
            Run::plain(preset),
            Quantity::L2Deg,
            l2,
        ));
    }
    // Seed 003 section V.A: delta = 0.85 omega keeps the motors at 80-85 % of their capacity.
    for (preset, label) in [
        ("seed003_rule30_delta085_so_sub", "so/sub functions"),
        ("seed003_rule30_delta085_a", "tau_a functions"),
        ("seed003_rule30_delta085_b", "tau_b functions"),
        ("seed003_rule30_delta085_c", "tau_c functions"),
    ] {
        for j in 0..3 {
            v.push(spec(
                RULE30,
                label,
                format!("peak |tau{}| (% of limit)", j + 1),
                Run::plain(preset),
                Quantity::PeakCommandPct(j),
                Some("80 to 85"),
            ));
        }
    }
    v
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

/// What the cells show, table by table, with the numbers computed from them.
pub fn findings(cells: &[CellResult]) -> Vec<Finding> {
    let mut out = Vec::new();
    let of = |t: &'static str| cells.iter().filter(move |c| c.spec.table == t);

    // Table 1: the integral does not match; T·τ(0)² explains the seed's numbers.
    let integral = ratios(of(T1).filter(|c| matches!(c.spec.quantity, Quantity::Effort(_))));
    let held = |law: &str, alphas: &[&str]| {
        ratios(of(T1).filter(|c| {
            matches!(c.spec.quantity, Quantity::HeldStartEffort { .. })
                && c.spec.row.starts_with(law)
                && alphas
                    .iter()
                    .any(|a| c.spec.row.ends_with(&format!("= {a}")))
        }))
    };
    let fits = [
        held("(19)", &["0.29", "2.9", "29"]),
        held("(21)", &["2.9", "29"]),
        held("(23)", &["2.9", "29"]),
    ]
    .concat();
    let misfit21 = held("(21)", &["0.29"]);
    let misfit23 = held("(23)", &["0.29"]);
    out.push(Finding {
        topic: T1,
        text: format!(
            "Brazo's effort integral over the seed's {T} s differs from the printed efforts by factors of \
             {} (seed/Brazo), which vary by orders of magnitude between cells: no units or time-step factor. \
             The printed numbers follow T·τ(0)², the effort of a torque held at its initial value for T = {T} s: \
             seed/(T·τ(0)²) = {} for (19) at every alpha and for (21), (23) at alpha = 2.9 and 29. At alpha = 0.29 \
             that model gives {} for (21) and {} for (23): nothing found explains those two rows.",
            range_of(&integral),
            range_of(&fits),
            range_of(&misfit21),
            range_of(&misfit23),
            T = num(TABLE1_HORIZON_S),
        ),
    });

    // Table 2: reaching times follow |S(0)|/k; which rows have their columns swapped.
    let mut swapped = Vec::new();
    let mut in_order = Vec::new();
    let mut ties = Vec::new();
    for k in ["1", "3", "10", "50"] {
        let row = format!("k = {k}");
        let (Some(a), Some(b)) = (
            find(cells, T2, &row, "t_r1 (s)"),
            find(cells, T2, &row, "t_r2 (s)"),
        ) else {
            continue;
        };
        let (Some(s1), Some(s2), Some(o1), Some(o2)) =
            (a.seed_value(), b.seed_value(), a.ours, b.ours)
        else {
            continue;
        };
        if s1 == s2 {
            ties.push(format!(
                "k = {k} ({}, {} against Brazo's {}, {})",
                num(s1),
                num(s2),
                num(o1),
                num(o2)
            ));
        } else if (s1 < s2) != (o1 < o2) {
            swapped.push(format!(
                "k = {k} ({}, {} against Brazo's {}, {})",
                num(s1),
                num(s2),
                num(o1),
                num(o2)
            ));
        } else {
            in_order.push(format!(
                "k = {k} ({}, {} against {}, {})",
                num(s1),
                num(s2),
                num(o1),
                num(o2)
            ));
        }
    }
    out.push(Finding {
        topic: T2,
        text: format!(
            "Reaching times follow t_r = |S(0)|/k (36) with |S(0)| = |lambda e(0) + de(0)| = ({}, {}) for \
             e(0) = (-pi, pi), de(0) = -0.2, lambda = 1. The seed's two reaching columns are swapped for {}; in \
             order for {}; tied for {}. The efforts are not reproducible (see Table 1).",
            num(PI + 0.2),
            num(PI - 0.2),
            list_or_none(&swapped),
            list_or_none(&in_order),
            list_or_none(&ties),
        ),
    });

    // Table 3: 0.05 rad matches; the caption's 0.05 deg gives longer times.
    let t3 = |suffix: &str| {
        ratios(of(T3).filter(move |c| c.spec.column.ends_with(suffix) && c.ours.is_some()))
            .iter()
            .map(|r| 1.0 / r)
            .collect::<Vec<_>>()
    };
    let rad = t3("0.05 rad");
    let deg = t3("0.05 deg");
    let l01 = find(cells, T3, "lambda = 0.1", "t_r2 (s)").and_then(|c| c.ours);
    out.push(Finding {
        topic: T3,
        text: format!(
            "Settling to 0.05 rad gives Brazo/seed = {} of the printed t_1, t_2; settling to the caption's 0.05° \
             ({} rad) gives {}: the times are longer, and the seed's threshold is 0.05 rad, not degrees. \
             For lambda = 0.1 the seed's t_r2 = 0.2 s is not what its reaching law gives: |S2(0)| = 0.1 pi - 0.2 \
             = {}, so t_r2 = {} s (Brazo {}).",
            range_of(&rad),
            num(CAPTION_005_DEG_RAD),
            range_of(&deg),
            num(0.1 * PI - 0.2),
            num(0.1 * PI - 0.2),
            l01.map_or("-".into(), num),
        ),
    });

    // Table 4.
    let t4 = ratios(of(T4).filter(|c| matches!(c.spec.quantity, Quantity::Effort(_))));
    let t4_held =
        ratios(of(T4).filter(|c| matches!(c.spec.quantity, Quantity::HeldStartEffort { .. })));
    // The rms torque the printed efforts imply over the run, and the least acceleration it
    // would give the seed-000 arm (|q''| >= (|tau| - |g|max) / lambda_max(M)).
    let implied: Vec<f64> = of(T4)
        .filter(|c| matches!(c.spec.quantity, Quantity::Effort(_)))
        .filter_map(|c| Some((c.seed_value()? / TABLE45_HORIZON_S).sqrt()))
        .collect();
    let lambda_max = planar2_lambda_max();
    let g_max = planar2_gravity_max();
    let accel: Vec<f64> = implied.iter().map(|t| (t - g_max) / lambda_max).collect();
    out.push(Finding {
        topic: T4,
        text: format!(
            "The efforts differ by seed/Brazo = {}, and the held-torque model of Table 1 does not explain them \
             either: seed/(T·τ(0)²) = {} with T = {} s. They imply rms torques of {} N m over the run, which \
             beyond the largest gravity torque ({} N m) would accelerate this arm (λ_max(M) = {} kg m^2) at \
             {} rad/s^2 or more: they cannot come from the stated model. The caption names controllers 1, 2 and \
             sliding; the columns are 1, 3 and sliding.",
            range_of(&t4),
            range_of(&t4_held),
            num(TABLE45_HORIZON_S),
            range_of(&implied),
            num(g_max),
            num(lambda_max),
            range_of(&accel),
        ),
    });

    // Table 5: verdicts with the differences.
    let lyapunov_worst = of(T5)
        .filter(|c| !c.spec.row.starts_with("sliding"))
        .filter_map(CellResult::diff_pct)
        .fold(0.0_f64, |m, d| m.max(d.abs()));
    let mut parts = Vec::new();
    for c in of(T5) {
        if let (Some(o), Some(s), Some(d)) = (c.ours, c.seed_value(), c.diff_pct()) {
            parts.push(format!(
                "{} {} {} against {} ({:+.0} %, {})",
                c.spec.row,
                c.spec.column.trim_end_matches(" (s)"),
                num(o),
                num(s),
                d,
                c.verdict.as_str()
            ));
        }
    }
    out.push(Finding {
        topic: T5,
        text: format!(
            "Settling to 0.02 rad from (30, -60) deg: {}. The Lyapunov laws are within {:.0} % of the seed; the \
             sliding law's t_1 is a real difference, which Brazo does not explain (its t_2 agrees).",
            parts.join("; "),
            lyapunov_worst
        ),
    });

    // Seed 003: the ranking.
    let mut l2: Vec<(&str, f64)> = of(L2)
        .filter_map(|c| Some((c.spec.row.as_str(), c.ours?)))
        .collect();
    l2.sort_by(|a, b| a.1.total_cmp(&b.1));
    let pd = l2
        .iter()
        .find(|(n, _)| n.starts_with("PD (preset"))
        .map(|p| p.1);
    let pd_lin = l2
        .iter()
        .find(|(n, _)| n.starts_with("PD (linearised"))
        .map(|p| p.1);
    let bounded: Vec<&(&str, f64)> = l2.iter().filter(|(n, _)| !n.starts_with("PD")).collect();
    let behind = |p: Option<f64>| p.map_or(0, |p| bounded.iter().filter(|(_, v)| *v > p).count());
    let ranking: Vec<String> = l2.iter().map(|(n, v)| format!("{n} {}", num(*v))).collect();
    let (kp, kv) = pd_gains("seed003_pd");
    let (kp_lin, kv_lin) = pd_gains("seed003_pd_linearised_so");
    out.push(Finding {
        topic: L2,
        text: format!(
            "On the surrogate arm the seed's ranking (every bounded case beats PD, tau_sub best) is not \
             reproduced. Brazo's L2 (deg): {}. The preset's PD (kp = {kp} N m/rad, kv = {kv} N m s/rad, \
             hand-tuned within the Table I limits because the seed does not give its gains) is ahead of {} of \
             the {} bounded cases. The PD linearised from tau_so (kp = kp_hat psi = {kp_lin}, kv = kv_hat psi = \
             {kv_lin}) is ahead of {} of them{}. The L2 values themselves cannot match: the BUAP arm's \
             identified parameters are not public.",
            ranking.join(", "),
            behind(pd),
            bounded.len(),
            behind(pd_lin),
            match (behind(pd_lin), bounded.first()) {
                (0, Some((best, _))) => format!(
                    ": against that baseline every bounded case wins, as the seed says, but the best is {best}{}",
                    if *best == "tau_sub" { ", as the seed says" } else { ", not tau_sub" }
                ),
                _ => String::new(),
            },
        ),
    });

    // Rule (30) at delta = 0.85 omega.
    let pct: Vec<f64> = of(RULE30).filter_map(|c| c.ours).collect();
    let inside = of(RULE30).filter(|c| c.verdict == Verdict::Agrees).count();
    let over: Vec<String> = of(RULE30)
        .filter(|c| c.ours.is_some_and(|p| p > 100.0))
        .map(|c| {
            format!(
                "{} joint {}",
                c.spec.row,
                c.spec
                    .column
                    .chars()
                    .find(char::is_ascii_digit)
                    .unwrap_or('?')
            )
        })
        .collect();
    out.push(Finding {
        topic: RULE30,
        text: format!(
            "With delta = 0.85 omega the peak commanded torques reach {} % of the Table I limits \
             ({} of {} joint-cases inside the seed's 80-85 %; above the limit, so saturated: {}). The promise \
             depends on the error to be corrected (here q_d = (45, 45, 90) deg) and on the gain functions, \
             which rule (30) does not see.",
            range_of(&pct),
            inside,
            pct.len(),
            list_or_none(&over),
        ),
    });
    out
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

// ---------------------------------------------------------------------------------------------
// Checks: the seeds' claims that are not table cells, each computed by its own small runs.

/// The Table II presets of seed 003.
pub const TABLE2_CASES: [(&str, &str); 5] = [
    ("tau_so", "seed003_table2_tau_so"),
    ("tau_sub", "seed003_table2_tau_sub"),
    ("tau_a", "seed003_table2_tau_a"),
    ("tau_b", "seed003_table2_tau_b"),
    ("tau_c", "seed003_table2_tau_c"),
];

fn session_of(sc: &Scenario) -> Result<Session, String> {
    Session::new(sc).map_err(|e| e.to_string())
}

fn set(sc: &Scenario, key: &str, v: toml::Value) -> Result<Scenario, String> {
    set_key(sc, key, v).map_err(|e| format!("{key}: {e}"))
}

/// The bounded-family law of a seed 003 scenario and the controller's model of its arm, with the
/// scenario's `[robot]` overrides (motor limits, friction, gravity) as a run builds them.
pub fn bounded_law(
    sc: &Scenario,
) -> Result<(crate::control::BoundedFamily<3>, crate::robot::Buap3), String> {
    use crate::robot::Robot as _;
    let robot = crate::session::buap3_model(sc).map_err(|e| e.to_string())?;
    let built = sc
        .controller
        .build::<3>(&robot.torque_limits())
        .map_err(|e| e.to_string())?;
    match built.controller {
        crate::control::Controller::BoundedFamily(law) => Ok((law, robot)),
        _ => Err("not a bounded-family scenario".into()),
    }
}

/// `V̇(0)` of seed 003's strict Lyapunov function (23) for one Table II case.
#[derive(Clone, Debug, PartialEq)]
pub struct VdotAtRest {
    pub label: &'static str,
    /// With saturation at ε0 = 0, at ε0 = half the upper end of (29); then without saturation.
    pub vdot: [f64; 4],
    /// The upper end of the interval (29) at the start.
    pub epsilon0_upper: f64,
}

/// `V̇(0)` for every Table II case (see [`VdotAtRest`]).
///
/// # Errors
/// A preset that fails to load.
pub fn strict_vdot_at_rest() -> Result<Vec<VdotAtRest>, String> {
    let mut out = Vec::new();
    for (label, preset) in TABLE2_CASES {
        let base = Run::plain(preset).scenario()?;
        let (law, robot) = bounded_law(&base)?;
        let bound = law.strict_bound(&robot);
        let s0 = session_of(&base)?.sample().map_err(|e| e.to_string())?;
        let qt = crate::linalg::Vector::<3>::from_fn(|i, _| s0.q_ref[i] - s0.q[i]);
        let dq = crate::linalg::Vector::<3>::from_fn(|i, _| s0.dq[i]);
        let eps_max = law.epsilon0_upper(&bound, &qt, &dq);
        let mut vdot = [0.0; 4];
        let mut k = 0;
        for limit in [None, Some(toml::Value::Array(Vec::new()))] {
            for eps in [0.0, 0.5 * eps_max] {
                let mut sc = set(&base, "controller.epsilon0", toml::Value::Float(eps))?;
                if let Some(l) = &limit {
                    sc = set(&sc, "control.torque_limit_nm", l.clone())?;
                }
                vdot[k] = session_of(&sc)?
                    .sample()
                    .map_err(|e| e.to_string())?
                    .vdot
                    .ok_or("no V")?;
                k += 1;
            }
        }
        out.push(VdotAtRest {
            label,
            vdot,
            epsilon0_upper: eps_max,
        });
    }
    Ok(out)
}

/// Seed 003's strict Lyapunov function (23) at rest: `V̇(0)` for every Table II case, with and
/// without saturation, at `ε0 = 0` and at half the upper end of the interval (29) evaluated
/// at the start; and that interval along the `tau_so` run.
///
/// # Errors
/// A preset that fails to load or run.
pub fn strict_lyapunov_at_rest() -> Result<Finding, String> {
    let mut rows = Vec::new();
    let mut min_vdot = f64::INFINITY;
    for case in strict_vdot_at_rest()? {
        min_vdot = case.vdot.iter().copied().fold(min_vdot, f64::min);
        rows.push(format!(
            "{} {} (eps0 interval (0, {}))",
            case.label,
            range_of(&case.vdot),
            num(case.epsilon0_upper)
        ));
    }
    // The interval along the tau_so run.
    let sc = Run::plain("seed003_table2_tau_so").scenario()?;
    let (law, robot) = bounded_law(&sc)?;
    let bound = law.strict_bound(&robot);
    let mut s = session_of(&sc)?;
    let mut along = Vec::new();
    while !s.finished() {
        s.step_many((40 - s.steps() % 40).min(s.steps_left()))
            .map_err(|e| e.to_string())?;
        if s.steps() % 40 == 0 {
            let x = s.sample().map_err(|e| e.to_string())?;
            let qt = crate::linalg::Vector::<3>::from_fn(|i, _| x.q_ref[i] - x.q[i]);
            let dq = crate::linalg::Vector::<3>::from_fn(|i, _| x.dq[i]);
            along.push(law.epsilon0_upper(&bound, &qt, &dq));
        }
    }
    Ok(Finding {
        topic: STRICT,
        text: format!(
            "V is not decreasing at the start: at rest dV/dt(0) = ρ^Tq'' - eps0/(1+|q~|) f(q~)^T K_p f(q~) > 0, \
             because K_p depends on q~ + dq, so ρ = ∂/∂dq ∫ f(σ)^T K_p(σ, dq) dσ does not vanish at dq = 0, and \
             the bound (27) treats ρ^TM^-1K_p f(q~) as if it did. dV/dt(0) (W) with and without saturation, at eps0 = 0 \
             and at half the upper end of (29): {}. Smallest {}. The interval (29) along the tau_so run: upper \
             end {} (constants: rho_l = {}, kappa = {}, mu = {}, k_c = {}, beta = {}).",
            rows.join("; "),
            num(min_vdot),
            range_of(&along),
            num(bound.rho_l),
            num(bound.kappa),
            num(bound.mu),
            num(bound.k_c),
            num(bound.beta),
        ),
    })
}

/// Seed 000's law (21): the printed reading is the gradient reading at `α/2` (bit-identical
/// runs), and both converge, slowly.
///
/// # Errors
/// A preset that fails to load or run.
pub fn printed_21_is_half_rate() -> Result<Finding, String> {
    let printed = Run::plain("seed000_table45_ctrl21").scenario()?;
    let alpha = match printed.controller.params.get("alpha") {
        Some(crate::params::ParamValue::List(v)) => v.clone(),
        Some(crate::params::ParamValue::Number(x)) => vec![*x; 2],
        _ => return Err("seed000_table45_ctrl21 has no alpha list".into()),
    };
    let half = toml::Value::Array(alpha.iter().map(|a| toml::Value::Float(a / 2.0)).collect());
    let gradient = set(
        &set(
            &printed,
            "controller.variant",
            toml::Value::String("gradient".into()),
        )?,
        "controller.alpha",
        half,
    )?;
    let long = |sc: &Scenario| set(sc, "duration_s", toml::Value::Float(60.0));
    let trace = |sc: Scenario| -> Result<(Vec<f64>, Vec<f64>), String> {
        let mut s = session_of(&sc)?;
        // Every 10 s of simulated time.
        let every = (10.0 / s.step_s()).round() as u64;
        let mut at = Vec::new();
        while !s.finished() {
            s.step_many((every - s.steps() % every).min(s.steps_left()))
                .map_err(|e| e.to_string())?;
            if s.steps() % every == 0 {
                let x = s.sample().map_err(|e| e.to_string())?;
                at.push(x.error().iter().fold(0.0_f64, |m, e| m.max(e.abs())));
            }
        }
        Ok((at, s.sample().map_err(|e| e.to_string())?.q))
    };
    let (p_err, p_end) = trace(long(&printed)?)?;
    let (g_err, g_end) = trace(long(&gradient)?)?;
    let same = p_end == g_end;
    let full = set(
        &printed,
        "controller.variant",
        toml::Value::String("gradient".into()),
    )?;
    let (f_err, _) = trace(long(&full)?)?;
    let show = |v: &[f64]| v.iter().map(|x| num(*x)).collect::<Vec<_>>().join(", ");
    Ok(Finding {
        topic: LAW21,
        text: format!(
            "The printed (21) is the gradient of half the potential (20): the same law as the gradient reading \
             at alpha/2 (final states over 60 s {}). It does not stall, it runs at half the rate: max |e| (rad) \
             from (30, -60) deg every 10 s up to 60 s is {} for the printed law and {} for the gradient law at \
             the same alpha (the arm's inertia is so small that the error follows de/dt = -feedback(e), so half \
             the feedback takes twice the time); both converge slowly because the feedback \
             tanh(e) ln cosh(e) ≈ e³/2 is cubic near 0.",
            if same { "bit-identical" } else { "differ" },
            show(&p_err),
            show(&f_err),
        ),
    })
    .and_then(|f| {
        if g_err == p_err {
            Ok(f)
        } else {
            Err(format!(
                "printed (21) and gradient at alpha/2 differ: {p_err:?} vs {g_err:?}"
            ))
        }
    })
}

/// Seed 000's printed Coriolis matrix: the free arm's energy drift against the derived one.
///
/// # Errors
/// A preset that fails to load or run.
pub fn printed_coriolis_drift() -> Result<Finding, String> {
    let printed = Run::plain("seed000_printed_coriolis_free").scenario()?;
    let derived = set(
        &printed,
        "robot.coriolis",
        toml::Value::String("derived".into()),
    )?;
    let drift = |sc: &Scenario| -> Result<f64, String> {
        let mut s = session_of(sc)?;
        let v0 = s.sample().map_err(|e| e.to_string())?.v.ok_or("no V")?;
        let mut worst = 0.0_f64;
        while !s.finished() {
            s.step_many((10 - s.steps() % 10).min(s.steps_left()))
                .map_err(|e| e.to_string())?;
            if s.steps() % 10 == 0 {
                let v = s.sample().map_err(|e| e.to_string())?.v.ok_or("no V")?;
                worst = worst.max((v - v0).abs() / v0.abs());
            }
        }
        Ok(worst)
    };
    let (p, d) = (drift(&printed)?, drift(&derived)?);
    Ok(Finding {
        topic: CORIOLIS,
        text: format!(
            "The free arm (no torque, no gravity) must keep its energy. Over 10 s its largest relative energy \
             change is {} with the printed C and {} with the derived one (robot.coriolis = \"printed\" | \
             \"derived\"; preset seed000_printed_coriolis_free).",
            num(p),
            num(d)
        ),
    })
}

/// Reaching time under continuous sign control: `S` rests near `k h` without changing sign.
///
/// # Errors
/// A preset that fails to load or run.
pub fn continuous_reaching() -> Result<Finding, String> {
    let base = set(
        &Run::plain("seed000_table2_sliding_k50").scenario()?,
        "control.period_s",
        toml::Value::Float(0.0),
    )?;
    let fixed = set(
        &base,
        "metrics.reach_tolerance",
        toml::Value::Float(crate::scenario::DEFAULT_REACH_TOLERANCE),
    )?;
    let scaled = session_of(&base)?.run_to_end().map_err(|e| e.to_string())?;
    let fixed = session_of(&fixed)?
        .run_to_end()
        .map_err(|e| e.to_string())?;
    let show = |m: &MetricsReport| {
        m.joints
            .iter()
            .map(|j| j.reaching_s.map_or("never".into(), num))
            .collect::<Vec<_>>()
            .join(", ")
    };
    Ok(Finding {
        topic: REACHING,
        text: format!(
            "With sign(S) inside every RK4 stage (no sampling) S comes to rest within about k h of the surface \
             without changing sign. For k = 50, h = 0.1 ms a fixed tolerance of 1e-3 gives t_r = {}; the default \
             tolerance max(1e-3, 2 k h) gives {} s, against |S(0)|/k = {}, {} s.",
            show(&fixed),
            show(&scaled),
            num((PI + 0.2) / 50.0),
            num((PI - 0.2) / 50.0),
        ),
    })
}

/// A check: computes its finding (with its own runs).
pub type Check = fn() -> Result<Finding, String>;

/// Every check, by the topic of its finding (the app computes them one at a time).
pub const CHECKS: &[(&str, Check)] = &[
    (STRICT, strict_lyapunov_at_rest),
    (LAW21, printed_21_is_half_rate),
    (CORIOLIS, printed_coriolis_drift),
    (REACHING, continuous_reaching),
];

// ---------------------------------------------------------------------------------------------
// Errata: what was checked against the seed texts, and whether it holds.

/// One reported erratum, checked against the seed's text.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Erratum {
    /// `"000"` or `"003"`.
    pub seed: &'static str,
    /// Where in the seed.
    pub place: &'static str,
    /// Whether the report holds.
    pub holds: bool,
    /// What the seed prints, what is right, and what Brazo does; the test that shows it.
    pub text: &'static str,
}

/// Every erratum checked, a hand-kept list: `holds` is the reading of the seed's text, and the
/// runs that show it are the tests and checks each entry names (see also the module docs of
/// the robots and laws they concern). Not computed, unlike the findings.
pub const ERRATA: &[Erratum] = &[
    Erratum {
        seed: "000",
        place: "section 2, C(θ, θ') and C θ'",
        holds: true,
        text: "Every entry of the printed Coriolis matrix, and of the printed vector, disagrees with the \
               Christoffel symbols of the printed M; M' - 2C is not skew-symmetric and the free arm's energy \
               drifts. Brazo derives C from M; robot.coriolis = \"printed\" simulates the printed one \
               (tests robots.rs seed000_printed_coriolis_is_wrong, seed_findings.rs).",
    },
    Erratum {
        seed: "000",
        place: "identity before (15), and (15)",
        holds: true,
        text: "The text writes C θ' = -C Δθ' + C θ'_d; since θ' = Δθ' + θ'_d it is +C Δθ' + C θ'_d, and (15) carries \
               the wrong sign (τ + C Δθ' ...). (16) groups -Δθ'^TCΔθ' + ½Δθ'^TM'Δθ' = 0 with the correct sign, so (16) and \
               the laws (19), (21), (23) are unaffected.",
    },
    Erratum {
        seed: "000",
        place: "section 3, exponential stability of (23)",
        holds: true,
        text: "The argument uses dV/dt3 ≤ -(|Δθ|² + |Δθ'|²), but for (22) with (23) dV/dt3 = -Δθ'^TΔθ' exactly: it is 0 \
               wherever Δθ' = 0, whatever Δθ. The -|e|² term is missing, so exponential stability is not shown by \
               this argument (LaSalle still gives asymptotic stability). Test: dV/dt = 0 at Δθ' = 0, Δθ ≠ 0.",
    },
    Erratum {
        seed: "000",
        place: "(20)-(21)",
        holds: true,
        text: "The gradient of the potential of (20) is 2 diag(tanh e) α ln cosh e; (21) prints half of it. The \
               printed law is the gradient law for half the potential, i.e. at α/2 (bit-identical runs): it \
               converges, at half the rate. Both readings are offered (variant = \"printed\" | \"gradient\").",
    },
    Erratum {
        seed: "000",
        place: "(6) and (10)-(23): α",
        holds: true,
        text: "α names both the scalar bound M(θ) ≤ αI of (6) and the gain matrix of (10)-(23) (and section 5.1 \
               then calls the gain's scalar factor α too, 'abusando de la notación'). Brazo's alpha is the gain.",
    },
    Erratum {
        seed: "000",
        place: "Table 4 caption",
        holds: true,
        text: "The caption names controllers 1, 2 and sliding; the table's columns are Ctrl 1, Ctrl 3 and sliding \
               (section 5.3 leaves controller 2 out).",
    },
    Erratum {
        seed: "000",
        place: "Table 3 caption",
        holds: true,
        text: "The caption's threshold 0.05° gives settling times well above the printed ones; 0.05 rad reproduces \
               them (computed in the Table 3 finding).",
    },
    Erratum {
        seed: "000",
        place: "Table 2, reaching columns",
        holds: true,
        text: "For k = 1 and 3 the t_r1 and t_r2 columns are swapped against t_r = |S(0)|/k and against Table 3's \
               λ = 1 row (the same run); k = 50 is in order and k = 10 ties (computed in the Table 2 finding). \
               The effort column is headed E_r where E_τ is meant.",
    },
    Erratum {
        seed: "000",
        place: "text after Figure 17; Figure 22 caption",
        holds: true,
        text: "The text calls controller 3 'ecuación 19' (it is (23)). Figure 22's caption says (23) although it \
               stands between (19)'s Figures 20-21 and (23)'s Figures 24-25: probably (21).",
    },
    Erratum {
        seed: "003",
        place: "(9)-(10), Figure 1a: f",
        holds: true,
        text: "f(x) = tanh(ψx)/√(1 + arctan²(ψx)) is not monotone: it peaks at 0.6487 near ψx = 1.735 and falls to \
               1/√(1 + π²/4) = 0.5370; the text describes it as rising to its bound. The bounds -ρ_l ≤ f ≤ κ_ψ hold \
               with κ_ψ = 0.6487. The first row of (9) also drops the square of arctan (Brazo squares it). \
               Test: seed_findings.rs.",
    },
    Erratum {
        seed: "003",
        place: "(11)",
        holds: true,
        text: "The printed ∂f/∂x is garbled; Brazo uses the derived derivative (checked against finite \
               differences in the tests).",
    },
    Erratum {
        seed: "003",
        place: "(16)",
        holds: true,
        text: "The first line bounds f_pi(q_i, q'_i); the argument is q~_i, as in the other lines.",
    },
    Erratum {
        seed: "003",
        place: "(26)",
        holds: true,
        text: "Substituting q'' of (22) gives -ε0/(1+|q~|) f(q~)^T K_p f(q~) and ρ^TM^-1[K_p f(q~) - ...]; (26) prints K_v in \
               both places. Test: the exact dV/dt at rest equals the K_p form and not the K_v one.",
    },
    Erratum {
        seed: "003",
        place: "(27)-(29), strict Lyapunov function",
        holds: true,
        text: "dV/dt(0) = ρ^Tq'' - ε0/(1+|q~|) f(q~)^TK_p f(q~) > 0 at rest for every Table II case, with or without \
               saturation: the bound (27) treats ρ^TM^-1K_p f(q~), which does not vanish at q' = 0, as if it did \
               (computed in the strict-Lyapunov finding; shown by the dV/dt > 0 shading).",
    },
    Erratum {
        seed: "003",
        place: "section V.A, damping criterion",
        holds: true,
        text: "'Overdamped: γ_i > 1.3 δ_i √τ_i^max' cannot hold with γ_i in (0, 1) unless δ_i √τ_i^max < 0.77; for \
               every Table II case 1.3 δ_i √τ_i^max > 5, so by the criterion every case, τ_so included, is \
               underdamped. Test: seed_findings.rs.",
    },
    Erratum {
        seed: "003",
        place: "rule (30), δ interval",
        holds: true,
        text: "δ_i in (0, ω_i), ω_i = √τ_i^max/2 = (1.94, 3.54, 1.12): most of Table II's δ lie outside it. Brazo \
               applies the rule as printed and warns for each violation.",
    },
    Erratum {
        seed: "003",
        place: "Figure 4 caption",
        holds: true,
        text: "The panel letters repeat: (c) is both τ_sub's torque and τ_a's errors, and (j) and (k) are both \
               'τ_c torque' (one of them is τ_b's).",
    },
    Erratum {
        seed: "003",
        place: "the CICESE parameter set (Brazo's own citation)",
        holds: true,
        text: "The cicese2 model's parameters (l1 = 0.45 m, m = 23.902, 3.880 kg, ...) are Reyes & Kelly, \
               Mechatronics 11 (2001) 267-282, not the Pelican arm of Kelly, Santibáñez & Loría's textbook that \
               the code cited before; the citation is corrected.",
    },
];

// ---------------------------------------------------------------------------------------------
// The seeds' tables and figures, as the app lists them.

/// What selecting an item loads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Load {
    /// A scenario preset.
    Scenario(&'static str),
    /// A comparison preset (a family of runs).
    Compare(&'static str),
    /// Seed 003's Figures 1-2 panel (functions, not runs).
    Functions,
    /// Nothing to run (a photograph).
    Nothing,
}

/// One table or figure of a seed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Item {
    /// `"000"` or `"003"`.
    pub seed: &'static str,
    /// "Table 1", "Figures 5, 8, 11", ...
    pub name: &'static str,
    /// What it shows.
    pub title: &'static str,
    pub load: Load,
    /// The cells shown beside it: `(table, row prefix)`.
    pub cells: Option<(&'static str, &'static str)>,
    /// The topic of the findings shown beside it.
    pub finding: Option<&'static str>,
}

const fn item(
    seed: &'static str,
    name: &'static str,
    title: &'static str,
    load: Load,
    cells: Option<(&'static str, &'static str)>,
    finding: Option<&'static str>,
) -> Item {
    Item {
        seed,
        name,
        title,
        load,
        cells,
        finding,
    }
}

/// Every table and figure of both seeds.
pub const ITEMS: &[Item] = &[
    item(
        "000",
        "Figure 1",
        "prototype of a feeding aid (photograph)",
        Load::Nothing,
        None,
        None,
    ),
    item(
        "000",
        "Figure 2",
        "the two-link planar arm",
        Load::Scenario("seed000_table45_ctrl23"),
        None,
        Some(CORIOLIS),
    ),
    item(
        "000",
        "Figure 3",
        "block diagram of laws (19), (21), (23)",
        Load::Scenario("seed000_table45_ctrl19"),
        None,
        None,
    ),
    item(
        "000",
        "Figure 4",
        "the sliding-mode phase plane (e, e')",
        Load::Scenario("seed000_table45_sliding"),
        None,
        Some(REACHING),
    ),
    item(
        "000",
        "Figures 5, 8, 11",
        "law (19) from six initial conditions",
        Load::Compare("compare_seed000_fig05_ctrl19_initial"),
        None,
        None,
    ),
    item(
        "000",
        "Figures 6, 9, 12",
        "law (21) from six initial conditions",
        Load::Compare("compare_seed000_fig06_ctrl21_initial"),
        None,
        Some(LAW21),
    ),
    item(
        "000",
        "Figures 7, 10, 13",
        "law (23) from six initial conditions",
        Load::Compare("compare_seed000_fig07_ctrl23_initial"),
        None,
        None,
    ),
    item(
        "000",
        "Figure 14",
        "law (19), alpha = 0.29, 2.9, 29",
        Load::Compare("compare_seed000_fig14_ctrl19_alpha"),
        None,
        None,
    ),
    item(
        "000",
        "Figure 15",
        "law (21), alpha = 0.29, 2.9, 29",
        Load::Compare("compare_seed000_fig15_ctrl21_alpha"),
        None,
        None,
    ),
    item(
        "000",
        "Figure 16",
        "law (23), alpha = 0.29, 2.9, 29",
        Load::Compare("compare_seed000_fig16_ctrl23_alpha"),
        None,
        None,
    ),
    item(
        "000",
        "Table 1, law (19)",
        "effort against alpha from (-180, 180) deg",
        Load::Compare("compare_seed000_fig14_ctrl19_alpha"),
        Some((T1, "(19)")),
        Some(T1),
    ),
    item(
        "000",
        "Table 1, law (21)",
        "effort against alpha from (-180, 180) deg",
        Load::Compare("compare_seed000_fig15_ctrl21_alpha"),
        Some((T1, "(21)")),
        Some(T1),
    ),
    item(
        "000",
        "Table 1, law (23)",
        "effort against alpha from (-180, 180) deg",
        Load::Compare("compare_seed000_fig16_ctrl23_alpha"),
        Some((T1, "(23)")),
        Some(T1),
    ),
    item(
        "000",
        "Figures 17-19",
        "V and dV/dt of (19), (21), (23) from (-180, 180) deg",
        Load::Compare("compare_seed000_fig14_ctrl19_alpha"),
        None,
        None,
    ),
    item(
        "000",
        "Figures 20-25",
        "torques and spoon-tip paths of (19), (21), (23)",
        Load::Scenario("seed000_table1_ctrl23_alpha0_29"),
        None,
        None,
    ),
    item(
        "000",
        "Figures 26-28, 31-33",
        "sliding law from six initial conditions",
        Load::Compare("compare_seed000_fig26_sliding_initial"),
        None,
        None,
    ),
    item(
        "000",
        "Figure 29, Table 2",
        "sliding law, k = 1, 3, 10, 50",
        Load::Compare("compare_seed000_fig29_sliding_k"),
        Some((T2, "")),
        Some(T2),
    ),
    item(
        "000",
        "Figure 30, Table 3",
        "sliding law, lambda = 0.1, 0.5, 1, 1.5",
        Load::Compare("compare_seed000_fig30_sliding_lambda"),
        Some((T3, "")),
        Some(T3),
    ),
    item(
        "000",
        "Figures 34-36, Tables 4-5",
        "the laws compared from (30, -60) deg",
        Load::Compare("compare_seed000_tables45_laws"),
        Some((T4, "")),
        Some(T4),
    ),
    item(
        "000",
        "Table 5",
        "settling times to 0.02 rad from (30, -60) deg",
        Load::Compare("compare_seed000_tables45_laws"),
        Some((T5, "")),
        Some(T5),
    ),
    item(
        "000",
        "Conclusion",
        "sign against sat and tanh, and faster sampling",
        Load::Compare("compare_seed000_sliding_switch"),
        None,
        None,
    ),
    item(
        "000",
        "Section 2 erratum",
        "the printed Coriolis matrix: the free arm's energy",
        Load::Compare("compare_seed000_coriolis_printed"),
        None,
        Some(CORIOLIS),
    ),
    item(
        "003",
        "Figures 1-2",
        "the bounded function f, the gain shapes (17)-(19), the P/D term (21)",
        Load::Functions,
        None,
        None,
    ),
    item(
        "003",
        "Figure 3",
        "the BUAP direct-drive arm (photograph; Brazo's surrogate)",
        Load::Scenario("seed003_table2_tau_so"),
        None,
        None,
    ),
    item(
        "003",
        "Figure 4, Table II, (31)",
        "the five bounded cases against PD",
        Load::Compare("compare_seed003_table2_vs_pd"),
        Some((L2, "")),
        Some(L2),
    ),
    item(
        "003",
        "Table I, rule (30)",
        "delta = 0.85 omega against the motor limits",
        Load::Compare("compare_seed003_rule30_delta085"),
        Some((RULE30, "")),
        Some(RULE30),
    ),
    item(
        "003",
        "Section IV",
        "the strict Lyapunov function (23) at rest",
        Load::Scenario("seed003_table2_tau_so"),
        None,
        Some(STRICT),
    ),
];
