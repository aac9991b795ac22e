//! `brazo tables [--findings]`: every cell of seed 000's Tables 1–5 and of seed 003's L2
//! comparison, the seed's value beside Brazo's with a verdict, then the findings and checks —
//! all from `brazo_sim::seeds`, the source the app's Seeds panel and the README share.

use std::io::Write as _;

use brazo_sim::seeds::{self, CellResult, Finding, Reports};
use rayon::prelude::*;

/// Runs every run the tables need, in parallel, and computes the cells.
pub fn compute() -> anyhow::Result<Vec<CellResult>> {
    let specs = seeds::specs();
    let reports: Reports = seeds::runs(&specs)
        .par_iter()
        .map(|r| (r.id(), r.run()))
        .collect();
    seeds::cells(specs, &reports).map_err(anyhow::Error::msg)
}

/// The findings of the cells, then the checks (computed in parallel).
pub fn all_findings(cells: &[CellResult]) -> anyhow::Result<Vec<Finding>> {
    let mut out = seeds::findings(cells);
    let checks: Vec<Result<Finding, String>> =
        seeds::CHECKS.par_iter().map(|(_, check)| check()).collect();
    for c in checks {
        out.push(c.map_err(anyhow::Error::msg)?);
    }
    Ok(out)
}

/// The findings as the README's Markdown list (one bullet per finding).
pub fn findings_markdown(findings: &[Finding]) -> String {
    let mut s = String::new();
    for f in findings {
        s.push_str(&format!("- **{}.** {}\n", f.topic, f.text));
    }
    s
}

fn show(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), seeds::num)
}

/// The errata checked against the seed texts, as `docs/seeds.md`'s Markdown list.
pub fn errata_markdown() -> String {
    let mut s = String::new();
    for e in seeds::ERRATA {
        s.push_str(&format!(
            "- **Seed {}, {}** ({}). {}\n",
            e.seed,
            e.place,
            if e.holds { "holds" } else { "does not hold" },
            e.text
        ));
    }
    s
}

pub fn tables(findings_only: bool, errata_only: bool) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    if errata_only {
        write!(out, "{}", errata_markdown())?;
        return Ok(());
    }
    let cells = compute()?;
    let findings = all_findings(&cells)?;
    if findings_only {
        write!(out, "{}", findings_markdown(&findings))?;
        return Ok(());
    }
    let mut current = "";
    for c in &cells {
        if c.spec.table != current {
            current = c.spec.table;
            writeln!(out, "\n== {current} ==")?;
            writeln!(
                out,
                "{:<24} {:<34} {:>10} {:>10} {:>8}  verdict",
                "row", "column", "seed", "Brazo", "diff"
            )?;
        }
        writeln!(
            out,
            "{:<24} {:<34} {:>10} {:>10} {:>8}  {}",
            c.spec.row,
            c.spec.column,
            c.spec.seed.unwrap_or("-"),
            show(c.ours),
            c.diff_pct().map_or("".into(), |d| format!("{d:+.0}%")),
            c.verdict.as_str()
        )?;
    }
    writeln!(
        out,
        "\nVerdicts: agrees = within half a unit of the seed's last printed digit or 3 %; close = \
         within 10 %; a range agrees when Brazo's value lies in it."
    )?;
    writeln!(out, "\nFindings:")?;
    for f in &findings {
        writeln!(out, "- {}: {}", f.topic, f.text)?;
    }
    writeln!(
        out,
        "\nSetup: reference theta_d = 0.2 t rad from [0, 0] (the seed gives no rate; 0.2 rad/s fits \
         Tables 3 and 5); Table 1's efforts over the seed's 10 s ([metrics] effort_window_s), the \
         others over the 20 s runs; sliding runs use sign() with a 1 ms zero-order hold. Errata \
         checked against the seed texts: docs/seeds.md."
    )?;
    Ok(())
}
