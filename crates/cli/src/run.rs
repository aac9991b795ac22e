//! `brazo run`.

use std::path::Path;
use std::sync::mpsc;
use std::thread::JoinHandle;

use anyhow::{anyhow, Context as _};
use brazo_sim::metrics::MetricsReport;
use brazo_sim::Sample;

/// Rows travel to the writer thread in batches of this many.
const BATCH: usize = 256;

/// The CSV of a run, written by a thread of its own: formatting a row's 13 numbers costs
/// about as much as 100 steps, and on another core it overlaps the stepping. Rows keep
/// their order; a row handed over before a failure is written.
struct CsvSink {
    batch: Vec<Sample>,
    tx: Option<mpsc::SyncSender<Vec<Sample>>>,
    thread: Option<JoinHandle<anyhow::Result<()>>>,
}

impl CsvSink {
    /// Creates `path`, writes the header for `dof` joints and starts the writer.
    fn create(path: &Path, dof: usize) -> anyhow::Result<Self> {
        let f = std::fs::File::create(path)
            .with_context(|| format!("cannot create {}", path.display()))?;
        let mut w = csv::Writer::from_writer(std::io::BufWriter::new(f));
        w.write_record(brazo_sim::csv_header(dof))?;
        // A few batches in flight: a slow disk holds the simulation back, not memory.
        let (tx, rx) = mpsc::sync_channel::<Vec<Sample>>(4);
        let thread = std::thread::Builder::new()
            .name("brazo-csv".into())
            .spawn(move || -> anyhow::Result<()> {
                for batch in rx {
                    for row in &batch {
                        w.write_record(row.csv_row())?;
                    }
                }
                w.flush()?;
                Ok(())
            })
            .context("cannot start the CSV writer thread")?;
        Ok(Self {
            batch: Vec::with_capacity(BATCH),
            tx: Some(tx),
            thread: Some(thread),
        })
    }

    /// Queues a row.
    fn push(&mut self, row: Sample) -> anyhow::Result<()> {
        self.batch.push(row);
        if self.batch.len() >= BATCH {
            self.send()?;
        }
        Ok(())
    }

    fn send(&mut self) -> anyhow::Result<()> {
        let batch = std::mem::replace(&mut self.batch, Vec::with_capacity(BATCH));
        let sent = self.tx.as_ref().is_some_and(|tx| tx.send(batch).is_ok());
        if sent {
            return Ok(());
        }
        // The writer has stopped: its error says why.
        self.tx = None;
        self.join()?;
        Err(anyhow!("the CSV writer stopped"))
    }

    /// Writes what is queued, flushes and waits for the writer.
    fn finish(mut self) -> anyhow::Result<()> {
        if !self.batch.is_empty() {
            self.send()?;
        }
        self.tx = None;
        self.join()
    }

    fn join(&mut self) -> anyhow::Result<()> {
        match self.thread.take() {
            Some(t) => t
                .join()
                .map_err(|_| anyhow!("the CSV writer thread panicked"))?,
            None => Ok(()),
        }
    }
}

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
    } = crate::source::load_scenario(file)?;
    for w in session.warnings() {
        eprintln!("warning: {w}");
    }
    let mut writer = match csv {
        Some(p) => Some(CsvSink::create(p, session.dof())?),
        None => None,
    };
    let total = session.total_steps();
    let outcome: anyhow::Result<()> = (|| {
        // A row every `every` steps; the steps between at full speed.
        let mut k = 0;
        while k < total {
            let mut n = total - k;
            if let Some(w) = writer.as_mut() {
                w.push(session.step_sample()?)?;
                k += 1;
                n = (every - 1).min(total - k);
            }
            session.step_many(n)?;
            k += n;
        }
        let last = session.finish()?;
        if let Some(w) = writer.as_mut() {
            if total % every == 0 {
                w.push(last)?;
            }
        }
        Ok(())
    })();
    // Rows written before a failure are kept.
    if let Some(w) = writer {
        w.finish().context("writing CSV")?;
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
