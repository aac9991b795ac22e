//! `brazo tables`: every cell of seed 000's Tables 1–5 and of seed 003's L2 comparison,
//! the seed's value beside Brazo's, with a reason where they differ.

use std::collections::BTreeMap;

use anyhow::Context as _;
use brazo_sim::metrics::MetricsReport;
use brazo_sim::presets;
use rayon::prelude::*;

/// What one cell measures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Quantity {
    /// `E_τi` of joint `i` (0-based).
    Effort(usize),
    /// Reaching time of joint `i`.
    Reaching(usize),
    /// Settling time of joint `i`.
    Settling(usize),
    /// L2 norm in degrees.
    L2Deg,
}

/// One cell of a seed table.
#[derive(Clone, Debug, PartialEq)]
pub struct CellSpec {
    pub table: &'static str,
    pub row: String,
    pub column: &'static str,
    pub preset: String,
    pub quantity: Quantity,
    /// The printed value; `None` where the seed prints "-".
    pub seed: Option<f64>,
}

/// A computed cell.
#[derive(Clone, Debug, PartialEq)]
pub struct CellResult {
    pub spec: CellSpec,
    pub ours: Option<f64>,
    pub verdict: &'static str,
}

fn cell(
    table: &'static str,
    row: String,
    column: &'static str,
    preset: &str,
    quantity: Quantity,
    seed: Option<f64>,
) -> CellSpec {
    CellSpec {
        table,
        row,
        column,
        preset: preset.to_string(),
        quantity,
        seed,
    }
}

/// Every cell of the seeds' tables.
pub fn specs() -> Vec<CellSpec> {
    let mut v = Vec::new();
    // Table 1: efforts for alpha = 0.29, 2.9, 29, from [-180, 180] deg.
    let t1: [(&str, &str, [[f64; 2]; 3]); 3] = [
        (
            "19",
            "Ctrl 1 (19)",
            [[1.6e4, 1.6e4], [1.8e6, 1.8e6], [1.9e8, 2.0e8]],
        ),
        (
            "21",
            "Ctrl 2 (21)",
            [[72.1, 20.3], [547.8, 513.0], [5.5e4, 5.6e4]],
        ),
        (
            "23",
            "Ctrl 3 (23)",
            [[119.2, 46.8], [3.4e3, 3.5e3], [3.8e5, 3.9e5]],
        ),
    ];
    for (eq, label, rows) in t1 {
        for (k, (alpha, tag)) in [(0.29, "0_29"), (2.9, "2_9"), (29.0, "29")]
            .iter()
            .enumerate()
        {
            let preset = format!("seed000_table1_ctrl{eq}_alpha{tag}");
            for (j, seed) in rows[k].iter().enumerate() {
                let col = if j == 0 {
                    "E_tau1 (Nm)^2"
                } else {
                    "E_tau2 (Nm)^2"
                };
                v.push(cell(
                    "Seed 000 Table 1",
                    format!("{label}, alpha = {alpha}"),
                    col,
                    &preset,
                    Quantity::Effort(j),
                    Some(*seed),
                ));
            }
        }
    }
    // Table 2: k sweep.
    for (k, e1, e2, r1, r2) in [
        (1, 6.5, 1.8, 2.9, 3.2),
        (3, 9.7, 2.4, 0.9, 1.1),
        (10, 24.4, 14.6, 0.3, 0.3),
        (50, 548.1, 188.0, 0.07, 0.06),
    ] {
        let preset = format!("seed000_table2_sliding_k{k}");
        let row = format!("k = {k}");
        v.push(cell(
            "Seed 000 Table 2",
            row.clone(),
            "E_tau1 (Nm)^2",
            &preset,
            Quantity::Effort(0),
            Some(e1),
        ));
        v.push(cell(
            "Seed 000 Table 2",
            row.clone(),
            "E_tau2 (Nm)^2",
            &preset,
            Quantity::Effort(1),
            Some(e2),
        ));
        v.push(cell(
            "Seed 000 Table 2",
            row.clone(),
            "t_r1 (s)",
            &preset,
            Quantity::Reaching(0),
            Some(r1),
        ));
        v.push(cell(
            "Seed 000 Table 2",
            row,
            "t_r2 (s)",
            &preset,
            Quantity::Reaching(1),
            Some(r2),
        ));
    }
    // Table 3: lambda sweep.
    for (lam, tag, r1, r2, t1, t2) in [
        (0.1, "0_1", 0.5, 0.2, None, None),
        (0.5, "0_5", 1.8, 1.3, Some(9.3), Some(8.9)),
        (1.0, "1", 3.2, 2.9, Some(6.2), Some(5.9)),
        (1.5, "1_5", 4.8, 4.5, Some(6.3), Some(6.0)),
    ] {
        let preset = format!("seed000_table3_sliding_lambda{tag}");
        let row = format!("lambda = {lam}");
        v.push(cell(
            "Seed 000 Table 3",
            row.clone(),
            "t_r1 (s)",
            &preset,
            Quantity::Reaching(0),
            Some(r1),
        ));
        v.push(cell(
            "Seed 000 Table 3",
            row.clone(),
            "t_r2 (s)",
            &preset,
            Quantity::Reaching(1),
            Some(r2),
        ));
        v.push(cell(
            "Seed 000 Table 3",
            row.clone(),
            "t_1 (s)",
            &preset,
            Quantity::Settling(0),
            t1,
        ));
        v.push(cell(
            "Seed 000 Table 3",
            row,
            "t_2 (s)",
            &preset,
            Quantity::Settling(1),
            t2,
        ));
    }
    // Tables 4 and 5: from [30, -60] deg.
    let t45 = [
        (
            "seed000_table45_ctrl19",
            "Ctrl 1 (19)",
            86.3,
            18.2,
            10.9,
            12.7,
        ),
        (
            "seed000_table45_ctrl23",
            "Ctrl 3 (23)",
            75.4,
            17.9,
            5.6,
            6.9,
        ),
        (
            "seed000_table45_sliding",
            "Sliding (49)",
            26.4,
            6.0,
            3.04,
            4.7,
        ),
    ];
    for (preset, label, e1, e2, _, _) in t45 {
        v.push(cell(
            "Seed 000 Table 4",
            label.into(),
            "E_tau1 (Nm)^2",
            preset,
            Quantity::Effort(0),
            Some(e1),
        ));
        v.push(cell(
            "Seed 000 Table 4",
            label.into(),
            "E_tau2 (Nm)^2",
            preset,
            Quantity::Effort(1),
            Some(e2),
        ));
    }
    for (preset, label, _, _, t1, t2) in t45 {
        v.push(cell(
            "Seed 000 Table 5",
            label.into(),
            "t_1 (s)",
            preset,
            Quantity::Settling(0),
            Some(t1),
        ));
        v.push(cell(
            "Seed 000 Table 5",
            label.into(),
            "t_2 (s)",
            preset,
            Quantity::Settling(1),
            Some(t2),
        ));
    }
    // Seed 003: L2 norms, T_e = 10 s.
    for (preset, label, l2) in [
        ("seed003_pd", "PD", 31.451),
        ("seed003_table2_tau_so", "tau_so", 30.014),
        ("seed003_table2_tau_b", "tau_b", 28.860),
        ("seed003_table2_tau_a", "tau_a", 25.460),
        ("seed003_table2_tau_c", "tau_c", 25.236),
        ("seed003_table2_tau_sub", "tau_sub", 21.076),
    ] {
        v.push(cell(
            "Seed 003 L2 norm (31)",
            label.into(),
            "L2[q~] (deg)",
            preset,
            Quantity::L2Deg,
            Some(l2),
        ));
    }
    v
}

fn value(m: &MetricsReport, q: Quantity) -> Option<f64> {
    match q {
        Quantity::Effort(j) => Some(m.joints[j].effort_nm2_s),
        Quantity::Reaching(j) => m.joints[j].reaching_s,
        Quantity::Settling(j) => m.joints[j].settling_s,
        Quantity::L2Deg => Some(m.l2_deg()),
    }
}

/// Why a table's cells differ: the analysis behind each verdict, with the seed/ours ratio
/// range of the cells that differ.
pub fn reason(table: &str, cells: &[CellResult]) -> String {
    let ratios: Vec<f64> = cells
        .iter()
        .filter(|c| c.spec.table == table && c.verdict != "agrees")
        .filter_map(|c| Some(c.spec.seed? / c.ours?))
        .filter(|r| r.is_finite() && *r > 0.0)
        .collect();
    let lo = ratios.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = ratios.iter().copied().fold(0.0_f64, f64::max);
    let span = if ratios.is_empty() {
        String::new()
    } else {
        format!(" (seed/Brazo ratio of the differing cells: {lo:.3}..{hi:.3})")
    };
    let why = match table {
        "Seed 000 Table 1" | "Seed 000 Table 4" => {
            "efforts not reproducible: the ratio varies by orders of magnitude between cells, so it is no units or \
             time-step factor; a torque of the size the seed implies (|tau| ~ 40 N m for seconds) would accelerate \
             this 1e-4 kg m^2 arm at ~1e5 rad/s^2. The seed does not say over which horizon or which signal it \
             integrated; Brazo integrates the applied torque squared over the 20 s run"
        }
        "Seed 000 Table 2" => {
            "efforts not reproducible (see Table 1). Reaching times follow t_r = |S(0)|/k (eq. 36): \
             |S(0)| = |lambda e(0) + de(0)| = [3.34, 2.94] for e(0) = [-pi, pi], de(0) = -0.2. The seed's k = 1 row \
             (t_r1, t_r2 = 2.9, 3.2) is the same run as Table 3's lambda = 1 row, where it prints 3.2, 2.9: \
             Table 2's reaching columns are swapped"
        }
        "Seed 000 Table 3" => {
            "for lambda = 0.1, |S2(0)| = 0.1 pi - 0.2 = 0.114 gives t_r2 = 0.11 s by eq. (36); the seed's 0.2 s is \
             not what its own reaching law gives"
        }
        "Seed 000 Table 5" => "within the resolution of the seed's threshold (|e| < 0.02 rad) and plots",
        _ => {
            "surrogate robot: the BUAP arm's identified parameters are not public, so the L2 norms cannot match; \
             compare the ranking instead (the seed: every bounded case beats PD, tau_sub best)"
        }
    };
    format!("{why}{span}.")
}

fn verdict(seed: Option<f64>, ours: Option<f64>) -> &'static str {
    match (seed, ours) {
        (None, None) => "agrees",
        (None, Some(_)) => "differs",
        (Some(_), None) => "differs",
        (Some(s), Some(o)) => {
            let rel = (o - s).abs() / s.abs().max(1e-12);
            if rel <= 0.15 || (o - s).abs() <= 0.05 {
                "agrees"
            } else if rel <= 0.5 {
                "close"
            } else {
                "differs"
            }
        }
    }
}

/// Runs every preset the tables need (in parallel) and computes the cells.
pub fn compute() -> anyhow::Result<Vec<CellResult>> {
    let specs = specs();
    let mut names: Vec<String> = specs.iter().map(|s| s.preset.clone()).collect();
    names.sort_unstable();
    names.dedup();
    let runs: Vec<(String, anyhow::Result<MetricsReport>)> = names
        .par_iter()
        .map(|name| {
            let out = (|| {
                let text =
                    presets::preset(name).with_context(|| format!("preset {name} is missing"))?;
                let mut s = brazo_sim::load(text)
                    .with_context(|| name.to_string())?
                    .session;
                s.run_to_end().with_context(|| name.to_string())
            })();
            (name.clone(), out)
        })
        .collect();
    let mut by_name = BTreeMap::new();
    for (name, r) in runs {
        by_name.insert(name, r?);
    }
    Ok(specs
        .into_iter()
        .map(|spec| {
            let ours = value(&by_name[&spec.preset], spec.quantity);
            let verdict = verdict(spec.seed, ours);
            CellResult {
                spec,
                ours,
                verdict,
            }
        })
        .collect())
}

fn show(v: Option<f64>) -> String {
    match v {
        None => "-".into(),
        Some(x) if x.abs() >= 1e4 || (x != 0.0 && x.abs() < 1e-2) => format!("{x:.3e}"),
        Some(x) => format!("{x:.3}"),
    }
}

pub fn tables() -> anyhow::Result<()> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    let cells = compute()?;
    let mut current = "";
    for c in &cells {
        if c.spec.table != current {
            current = c.spec.table;
            writeln!(out, "\n== {current} ==")?;
            writeln!(
                out,
                "{:<26} {:<15} {:>12} {:>12}  verdict",
                "row", "column", "seed", "Brazo"
            )?;
        }
        writeln!(
            out,
            "{:<26} {:<15} {:>12} {:>12}  {}",
            c.spec.row,
            c.spec.column,
            show(c.spec.seed),
            show(c.ours),
            c.verdict
        )?;
    }
    writeln!(out, "\nReasons where cells differ:")?;
    let mut seen = Vec::new();
    for c in &cells {
        if c.verdict != "agrees" && !seen.contains(&c.spec.table) {
            seen.push(c.spec.table);
            writeln!(out, "- {}: {}", c.spec.table, reason(c.spec.table, &cells))?;
        }
    }
    writeln!(
        out,
        "\nNotes: reference theta_d = 0.2 t rad from [0, 0] (the seed gives no rate; 0.2 rad/s fits Tables 3 and 5); \
         settling in Table 3 uses 0.05 rad (not the 0.05 deg of its caption, which no run reaches within 20 s), \
         Table 5 uses 0.02 rad; sliding runs use sign() with a 1 ms zero-order hold."
    )?;
    Ok(())
}
