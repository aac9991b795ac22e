//! `brazo run`.

use std::path::Path;

use anyhow::Context as _;
use brazo_sim::metrics::MetricsReport;

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "-".to_string(), |x| format!("{x:.digits$}"))
}

/// Prints the metrics table.
pub fn print_metrics(name: &str, m: &MetricsReport) -> std::io::Result<()> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    writeln!(out, "{name}")?;
    writeln!(
        out,
        "simulated {:.3} s; L2[e] over {:.3} s = {:.6} rad ({:.4} deg); settling threshold {} rad",
        m.duration_s,
        m.l2_window_s,
        m.l2_rad,
        m.l2_deg(),
        m.settle_threshold_rad
    )?;
    writeln!(
        out,
        "{:>5} {:>14} {:>10} {:>11} {:>12} {:>12} {:>9} {:>13} {:>14} {:>12}",
        "joint",
        "effort_Nm2s",
        "reach_s",
        "settle_s",
        "peak_tau_Nm",
        "peak_cmd_Nm",
        "sat_%",
        "S_flips_per_s",
        "tau_TV_Nm_per_s",
        "final_e_rad"
    )?;
    for (i, j) in m.joints.iter().enumerate() {
        writeln!(
            out,
            "{:>5} {:>14.6} {:>10} {:>11} {:>12.6} {:>12.6} {:>9.3} {:>13} {:>14.4} {:>12.3e}",
            i + 1,
            j.effort_nm2_s,
            opt(j.reaching_s, 4),
            opt(j.settling_s, 4),
            j.peak_tau_nm,
            j.peak_tau_cmd_nm,
            100.0 * j.saturated_share,
            opt(j.s_sign_changes_per_s, 1),
            j.tau_variation_nm_per_s,
            j.final_error_rad
        )?;
    }
    Ok(())
}

pub fn run(file: &Path, csv: Option<&Path>, every: u64) -> anyhow::Result<()> {
    let brazo_sim::Loaded {
        scenario,
        mut session,
    } = crate::load_scenario(file)?;
    for w in session.warnings() {
        eprintln!("warning: {w}");
    }
    let mut writer = match csv {
        Some(p) => {
            let f = std::fs::File::create(p)
                .with_context(|| format!("cannot create {}", p.display()))?;
            let mut w = csv::Writer::from_writer(std::io::BufWriter::new(f));
            w.write_record(brazo_sim::csv_header(session.dof()))?;
            Some(w)
        }
        None => None,
    };
    let total = session.total_steps();
    let outcome: anyhow::Result<()> = (|| {
        // A row every `every` steps; the steps between at full speed.
        let mut k = 0;
        while k < total {
            let mut n = total - k;
            if let Some(w) = writer.as_mut() {
                w.write_record(session.step_sample()?.csv_row())?;
                k += 1;
                n = (every - 1).min(total - k);
            }
            session.step_many(n)?;
            k += n;
        }
        let last = session.finish()?;
        if let Some(w) = writer.as_mut() {
            if total % every == 0 {
                w.write_record(last.csv_row())?;
            }
        }
        Ok(())
    })();
    // Rows written before a failure are kept.
    if let Some(mut w) = writer {
        w.flush().context("flushing CSV")?;
    }
    match outcome {
        Ok(()) => {
            let name = if scenario.name.is_empty() {
                file.display().to_string()
            } else {
                scenario.name.clone()
            };
            print_metrics(&name, &session.metrics())?;
            Ok(())
        }
        Err(e) => Err(e.context(format!(
            "{} (rows up to the failure were kept{})",
            file.display(),
            if csv.is_some() { " in the CSV" } else { "" }
        ))),
    }
}
