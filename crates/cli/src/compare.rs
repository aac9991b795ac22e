//! `brazo compare` and `brazo scan`: the per-joint metrics of several runs side by side, or of
//! one parameter varied, in parallel; the same columns as the app's comparison table.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use brazo_sim::compare::{self, RunOutcome};
use brazo_sim::metrics::METRIC_COLUMNS;
use rayon::prelude::*;

/// Runs every scenario (in parallel); a configuration error stops, a diverging run keeps its
/// metrics up to the failure and reports it in `status`.
fn outcomes(runs: &[brazo_sim::Scenario]) -> anyhow::Result<Vec<RunOutcome>> {
    runs.par_iter()
        .map(compare::run_outcome)
        .collect::<Result<Vec<_>, _>>()
        .map_err(anyhow::Error::from)
}

/// One table: `key` column (`scenario` or `value`), `joint`, the metrics, `status`.
struct Table {
    key: &'static str,
    rows: Vec<(String, usize, Vec<Option<f64>>, String)>,
}

impl Table {
    fn new(key: &'static str, keys: &[String], outcomes: &[RunOutcome]) -> Self {
        let mut rows = Vec::new();
        for (k, o) in keys.iter().zip(outcomes) {
            for j in 0..o.report.joints.len() {
                rows.push((k.clone(), j + 1, o.report.values(j), o.status()));
            }
        }
        Self { key, rows }
    }

    fn header(&self) -> Vec<String> {
        let mut h = vec![self.key.to_string(), "joint".to_string()];
        h.extend(METRIC_COLUMNS.iter().map(|c| c.to_string()));
        h.push("status".into());
        h
    }

    fn write_csv(&self, path: &Path) -> anyhow::Result<()> {
        let f = std::fs::File::create(path)
            .with_context(|| format!("cannot create {}", path.display()))?;
        let mut w = csv::Writer::from_writer(std::io::BufWriter::new(f));
        w.write_record(self.header())?;
        for (k, j, values, status) in &self.rows {
            let mut r = vec![k.clone(), j.to_string()];
            r.extend(values.iter().map(|v| compare::cell(*v)));
            r.push(status.clone());
            w.write_record(r)?;
        }
        w.flush()?;
        Ok(())
    }

    fn print(&self, title: &str) -> std::io::Result<()> {
        let mut out = std::io::stdout().lock();
        if !title.is_empty() {
            writeln!(out, "{title}")?;
        }
        let header = self.header();
        let cells: Vec<Vec<String>> = self
            .rows
            .iter()
            .map(|(k, j, values, status)| {
                let mut r = vec![k.clone(), j.to_string()];
                r.extend(values.iter().map(|v| compare::short_number(*v)));
                r.push(status.clone());
                r
            })
            .collect();
        let widths: Vec<usize> = (0..header.len())
            .map(|c| {
                cells
                    .iter()
                    .map(|r| r[c].chars().count())
                    .chain(std::iter::once(header[c].len()))
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let line = |r: &[String]| -> String {
            r.iter()
                .enumerate()
                .map(|(c, s)| {
                    if c == 0 || c + 1 == r.len() {
                        format!("{s:<w$}", w = widths[c])
                    } else {
                        format!("{s:>w$}", w = widths[c])
                    }
                })
                .collect::<Vec<_>>()
                .join("  ")
                .trim_end()
                .to_string()
        };
        writeln!(out, "{}", line(&header))?;
        for r in &cells {
            writeln!(out, "{}", line(r))?;
        }
        Ok(())
    }
}

/// `brazo compare FILE... [--csv OUT]`.
pub fn compare(files: &[PathBuf], csv: Option<&Path>) -> anyhow::Result<()> {
    let c = compare::comparison_from_files(files).map_err(anyhow::Error::msg)?;
    let (title, runs) = (c.title, c.runs);
    let scenarios: Vec<_> = runs.iter().map(|r| r.scenario.clone()).collect();
    let results = outcomes(&scenarios)?;
    let labels: Vec<String> = runs.iter().map(|r| r.label.clone()).collect();
    let table = Table::new("scenario", &labels, &results);
    if let Some(p) = csv {
        table.write_csv(p)?;
    }
    table.print(&title)?;
    Ok(())
}

/// The values of `--values` or `--range LO:HI:N`.
pub fn scan_values(values: Option<&[f64]>, range: Option<&str>) -> anyhow::Result<Vec<f64>> {
    match (values, range) {
        (Some(v), None) => {
            if let Some(bad) = v.iter().find(|x| !x.is_finite()) {
                anyhow::bail!("--values: {bad} is not a finite number");
            }
            Ok(v.to_vec())
        }
        (None, Some(r)) => {
            let parts: Vec<&str> = r.split(':').collect();
            let [lo, hi, n] = parts.as_slice() else {
                anyhow::bail!("--range {r}: expected LO:HI:N, e.g. 0.001:0.1:12");
            };
            let lo: f64 = lo
                .trim()
                .parse()
                .with_context(|| format!("--range {r}: LO"))?;
            let hi: f64 = hi
                .trim()
                .parse()
                .with_context(|| format!("--range {r}: HI"))?;
            let n: usize = n
                .trim()
                .parse()
                .with_context(|| format!("--range {r}: N is a whole number of values"))?;
            if !(lo.is_finite() && hi.is_finite()) {
                anyhow::bail!("--range {r}: LO and HI must be finite");
            }
            if !(1..=10_000).contains(&n) {
                anyhow::bail!("--range {r}: N must be 1 to 10000");
            }
            Ok(compare::linspace(lo, hi, n))
        }
        _ => anyhow::bail!("give exactly one of --values a,b,c or --range LO:HI:N"),
    }
}

/// `brazo scan FILE --param KEY (--values a,b,c | --range LO:HI:N) [--csv OUT]`.
pub fn scan(file: &Path, key: &str, values: &[f64], csv: Option<&Path>) -> anyhow::Result<()> {
    let base = crate::source::load_scenario(file)?.scenario;
    // A law written as text's own parameter is named by `set_number`'s error when undeclared.
    if compare::declaration(&base, key).is_none() && !key.starts_with(compare::USER_PARAM) {
        anyhow::bail!(
            "--param {key}: not a numeric parameter of this scenario (law {}, robot {}, reference {}); `brazo params` lists every key",
            base.controller.kind.key(),
            base.robot.model.key(),
            base.reference.kind.key()
        );
    }
    let scenarios = values
        .iter()
        .map(|v| {
            compare::set_number(&base, key, *v).with_context(|| format!("--param {key} = {v}"))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let started = std::time::Instant::now();
    let results = outcomes(&scenarios)?;
    let keys: Vec<String> = values.iter().map(|v| v.to_string()).collect();
    let table = Table::new("value", &keys, &results);
    if let Some(p) = csv {
        table.write_csv(p)?;
    }
    let name = if base.name.is_empty() {
        file.display().to_string()
    } else {
        base.name.clone()
    };
    table.print(&format!("{name}: scan of {key}"))?;
    eprintln!(
        "{} runs in {:.2} s on {} threads",
        values.len(),
        started.elapsed().as_secs_f64(),
        rayon::current_num_threads()
    );
    Ok(())
}
