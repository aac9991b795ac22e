//! `brazo sweep`: region-of-attraction map over initial `(q1, q2)`, whole or one shard of it;
//! `brazo merge`: the shards' CSVs back into the whole map, checked for gaps and overlaps.
//! `--joints I,J` maps any two joints of the arm (the others start where the scenario starts
//! them); the CSV's first two columns then name them (`qI_0`, `qJ_0`).
//!
//! The map's cells are numbered row-major in `q1` (`cell = i·N + j` for `q1 = axis[i]`,
//! `q2 = axis[j]`). Shard `I/S` (`I` from 0) computes the contiguous cells
//! `[⌊I·N²/S⌋, ⌊(I+1)·N²/S⌋)`, so the shards' CSVs, concatenated in shard order with the header
//! once, are byte for byte the unsharded CSV; `brazo merge` accepts them in any order.

use std::io::{IsTerminal as _, Write as _};
use std::path::Path;

use anyhow::Context as _;
use brazo_sim::batch::Numerics;
use brazo_sim::sweep::{grid, run_point_on, run_points_on, Axes, SweepCell};
use rayon::prelude::*;

/// The sweep CSV's header: the map, then each row's cell index and the grid size (what
/// `brazo merge` checks).
pub const HEADER: [&str; 6] = ["q1_0", "q2_0", "settled", "settling_s", "cell", "grid"];

/// The header of a sweep of the joints `axes` (today's [`HEADER`] for joints 1 and 2).
pub fn header(axes: Axes) -> Vec<String> {
    let [a, b] = axes.columns();
    let mut h = vec![a, b];
    h.extend(HEADER[2..].iter().map(|s| (*s).to_string()));
    h
}

/// Reads `--joints I,J` (from 1) into the map's [`Axes`] (checked against the arm later).
///
/// # Errors
/// Anything but two whole numbers from 1, different.
pub fn parse_joints(text: &str) -> Result<Axes, String> {
    let bad = || format!("expected I,J: two different joints, numbered from 1 (got `{text}`)");
    let (a, b) = text.split_once(',').ok_or_else(bad)?;
    let one = |v: &str| {
        v.trim()
            .parse::<usize>()
            .ok()
            .filter(|&j| j >= 1)
            .ok_or_else(bad)
    };
    let (a, b) = (one(a)?, one(b)?);
    if a == b {
        return Err(bad());
    }
    Ok(Axes(a - 1, b - 1))
}

/// How a sweep's cells are computed: the engine, its numerics and the map's joints.
#[derive(Clone, Copy, Debug)]
pub struct Method {
    pub engine: Engine,
    pub numerics: Numerics,
    /// `None`: joints 1 and 2.
    pub axes: Option<Axes>,
}

/// `I/S`: shard `I` (from 0) of `S`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl Shard {
    /// Reads `I/S`.
    ///
    /// # Errors
    /// Anything but two whole numbers with `S ≥ 1` and `0 ≤ I < S`.
    pub fn parse(text: &str) -> anyhow::Result<Self> {
        let bad = || {
            anyhow::anyhow!(
                "--shard {text}: expected I/S with whole numbers 0 <= I < S (shard I of S, from 0)"
            )
        };
        let (i, s) = text.split_once('/').ok_or_else(bad)?;
        let index: u64 = i.trim().parse().map_err(|_| bad())?;
        let count: u64 = s.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }

    /// The cells `[start, end)` of this shard out of `total`.
    pub fn cells(self, total: u64) -> std::ops::Range<u64> {
        let at = |k: u64| (u128::from(k) * u128::from(total) / u128::from(self.count)) as u64;
        at(self.index)..at(self.index + 1)
    }
}

/// Which engine runs the trajectories.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Engine {
    /// The batch engine where it runs the scenario, the scalar one otherwise.
    Auto,
    /// The batch engine (an error where it does not run the scenario).
    Batch,
    /// One trajectory at a time.
    Scalar,
    /// The CPU engines: the batch engine where it runs the scenario, the scalar one
    /// otherwise (as `auto`).
    Cpu,
    /// The GPU (wgpu compute, `f32`): the map's cells within the CPU's by class and
    /// settling time, not bit for bit; an error where no adapter offers compute or the
    /// scenario has no GPU form.
    Gpu,
}

/// `--numerics`: [`brazo_sim::batch::Numerics`] on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum NumericsArg {
    /// musl's sine and cosine: the batch engine's cells are the scalar engine's bit for bit.
    Exact,
    /// Fast lane sine and cosine (within an ulp), angle sums by the addition formulas, RK4
    /// stages' angles turned from the step's start, one division per inertia solve: not
    /// bit for bit.
    Fast,
}

impl From<NumericsArg> for Numerics {
    fn from(t: NumericsArg) -> Self {
        match t {
            NumericsArg::Exact => Numerics::Exact,
            NumericsArg::Fast => Numerics::Fast,
        }
    }
}

/// Points per parallel task of the batch engine (whole lane groups).
const BATCH_CHUNK: usize = 8 * brazo_sim::batch::LANES;

/// Runs the cells `range` of the `n × n` sweep (in parallel on the current rayon pool),
/// ticking `progress` as cells finish. `base` has been validated and built once by the
/// caller. Returns the cells and the engine that ran them.
///
/// # Errors
/// `Engine::Batch` for a scenario the batch engine does not run.
pub fn run_cells(
    base: &brazo_sim::Scenario,
    n: u32,
    range: std::ops::Range<u64>,
    progress: &indicatif::ProgressBar,
    method: Method,
) -> anyhow::Result<(Vec<SweepCell>, String)> {
    let Method {
        engine,
        numerics,
        axes,
    } = method;
    let axes = axes.unwrap_or_default();
    let points = grid(n);
    let start = range.start as usize;
    let end = (range.end as usize).min(points.len());
    let points = &points[start.min(end)..end];
    if engine == Engine::Scalar && numerics == Numerics::Fast {
        anyhow::bail!("--numerics fast is the batch engine's: use --engine batch or auto");
    }
    if engine == Engine::Gpu {
        return run_cells_on_gpu(base, points, axes, progress, numerics);
    }
    let batch = match engine {
        Engine::Scalar | Engine::Gpu => Err("--engine scalar".to_string()),
        Engine::Batch => brazo_sim::sweep::batch_for(base).map(|b| b.with_numerics(numerics)),
        Engine::Auto | Engine::Cpu => {
            brazo_sim::sweep::cpu_batch_for(base).map(|b| b.with_numerics(numerics))
        }
    };
    match batch {
        Ok(batch) => {
            let cells = points
                .par_chunks(BATCH_CHUNK)
                .flat_map_iter(|chunk| {
                    let c = run_points_on(&batch, base, axes, chunk);
                    progress.inc(chunk.len() as u64);
                    c
                })
                .collect();
            let name = format!(
                "batch engine, {} lanes, {}{}",
                brazo_sim::batch::LANES,
                batch.lanes_instruction_set(),
                match (numerics, batch.numerics()) {
                    (_, Numerics::Fast) => ", fast numerics",
                    (Numerics::Fast, Numerics::Exact) => {
                        ", exact numerics (the tree algorithms have no fast form)"
                    }
                    _ => "",
                }
            );
            Ok((cells, name))
        }
        Err(why) if engine == Engine::Batch => anyhow::bail!("--engine batch: {why}"),
        Err(why) => {
            let cells = points
                .par_iter()
                .map(|&(a, b)| {
                    let c = run_point_on(base, axes, a, b);
                    progress.inc(1);
                    c
                })
                .collect();
            let name = match (engine, numerics) {
                (Engine::Scalar, _) => "scalar engine".to_string(),
                (_, Numerics::Exact) => format!("scalar engine ({why})"),
                (_, Numerics::Fast) => {
                    format!("scalar engine ({why}; --numerics fast is the batch engine's)")
                }
            };
            Ok((cells, name))
        }
    }
}

/// `--engine gpu`: the points on the GPU, one trajectory an invocation.
fn run_cells_on_gpu(
    base: &brazo_sim::Scenario,
    points: &[(f64, f64)],
    axes: brazo_sim::sweep::Axes,
    progress: &indicatif::ProgressBar,
    numerics: Numerics,
) -> anyhow::Result<(Vec<SweepCell>, String)> {
    if numerics == Numerics::Fast {
        anyhow::bail!("--numerics fast is the CPU batch engine's: the GPU has its own (f32)");
    }
    let batch = brazo_sim::sweep::batch_for(base)
        .map_err(|why| anyhow::anyhow!("--engine gpu: {why} (use --engine cpu)"))?;
    let kernel = batch
        .gpu_kernel()
        .map(std::sync::Arc::new)
        .map_err(|why| anyhow::anyhow!("--engine gpu: no GPU form: {why} (use --engine cpu)"))?;
    let gpu = brazo_gpu::GpuEngine::new()
        .map_err(|why| anyhow::anyhow!("--engine gpu: {why} (use --engine cpu)"))?;
    let total = points.len() as u64;
    let cells = brazo_gpu::run_points_on(&gpu, &batch, &kernel, base, axes, points, |done| {
        progress.set_position((done * total as f64) as u64);
    })
    .map_err(|why| anyhow::anyhow!("--engine gpu: {why}"))?;
    Ok((cells, format!("GPU, {}, f32", gpu.adapter())))
}

/// A progress bar on stderr when it is a terminal (hidden otherwise: logs stay clean).
fn progress_bar(len: u64) -> indicatif::ProgressBar {
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} cells, {per_sec}, eta {eta}")
    {
        bar.set_style(style);
    }
    bar
}

fn writer(csv: Option<&Path>) -> anyhow::Result<Box<dyn std::io::Write>> {
    Ok(match csv {
        Some(p) => Box::new(std::io::BufWriter::new(
            std::fs::File::create(p).with_context(|| format!("cannot create {}", p.display()))?,
        )),
        None => Box::new(std::io::stdout().lock()),
    })
}

pub fn sweep(
    file: &Path,
    n: u32,
    csv: Option<&Path>,
    threads: Option<usize>,
    shard: Option<Shard>,
    method: Method,
) -> anyhow::Result<()> {
    let scenario = crate::source::load_scenario(file)?.scenario;
    if scenario.dof() < 2 {
        anyhow::bail!("sweep needs at least two joints");
    }
    let axes = method
        .axes
        .unwrap_or_default()
        .check(scenario.dof())
        .map_err(|e| anyhow::anyhow!("--joints: {e}"))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .context("starting worker threads")?;
    let total = u64::from(n) * u64::from(n);
    let range = shard.map_or(0..total, |s| s.cells(total));
    let bar = progress_bar(range.end - range.start);
    let started = std::time::Instant::now();
    let (cells, engine_name) =
        pool.install(|| run_cells(&scenario, n, range.clone(), &bar, method))?;
    bar.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    let mut w = csv::Writer::from_writer(writer(csv)?);
    w.write_record(header(axes))?;
    for (k, c) in (range.start..).zip(&cells) {
        w.write_record([
            c.q1_0_deg.to_string(),
            c.q2_0_deg.to_string(),
            c.settled.to_string(),
            c.settling_s.map(|t| t.to_string()).unwrap_or_default(),
            k.to_string(),
            n.to_string(),
        ])?;
    }
    w.flush()?;
    let settled = cells.iter().filter(|c| c.settled).count();
    let on = if engine_name.starts_with("GPU") {
        "on the GPU".to_string()
    } else {
        format!("on {} threads", pool.current_num_threads())
    };
    let of = match shard {
        Some(s) => format!(
            " (shard {}/{}: cells {}..{} of {total})",
            s.index, s.count, range.start, range.end
        ),
        None => String::new(),
    };
    writeln!(
        std::io::stderr().lock(),
        "{settled} of {} initial conditions settled (|e| < {} rad at the end){of}; {:.1} runs/s, \
         {:.1} M steps/s {on} ({engine_name})",
        cells.len(),
        scenario.metrics.settle_threshold_rad,
        cells.len() as f64 / elapsed.max(1e-9),
        cells.len() as f64 * scenario.step_count() as f64 / elapsed.max(1e-9) / 1e6,
    )?;
    Ok(())
}

/// One row of a shard: its fields as written, its cell and grid.
struct Row {
    fields: csv::StringRecord,
    file: usize,
}

/// `brazo merge A.csv B.csv … [--csv OUT]`: the whole map in cell order, header once.
///
/// # Errors
/// A file that cannot be read or is not a sweep CSV, shards of different grids, a cell in two
/// files (overlap) or in none (gap) — each named with its files and cells.
pub fn merge(files: &[std::path::PathBuf], csv: Option<&Path>) -> anyhow::Result<()> {
    let mut grid_size: Option<(u64, usize)> = None;
    let mut rows: Vec<Option<Row>> = Vec::new();
    let mut overlaps = Vec::new();
    let mut axes: Option<(csv::StringRecord, usize)> = None;
    for (fi, path) in files.iter().enumerate() {
        let name = path.display();
        let mut r = csv::Reader::from_path(path).with_context(|| format!("cannot read {name}"))?;
        let header = r
            .headers()
            .with_context(|| format!("{name}: no header"))?
            .clone();
        check_header(&name.to_string(), &header)?;
        match &axes {
            None => axes = Some((header.clone(), fi)),
            Some((h, first)) if *h != header => anyhow::bail!(
                "{name}: a map of {} and {}, but {} maps {} and {}: shards of different sweeps",
                &header[0],
                &header[1],
                files[*first].display(),
                &h[0],
                &h[1]
            ),
            Some(_) => {}
        }
        for (line, rec) in r.records().enumerate() {
            let rec = rec.with_context(|| format!("{name}: row {}", line + 2))?;
            let num = |i: usize, what: &str| -> anyhow::Result<u64> {
                rec.get(i).and_then(|v| v.parse().ok()).with_context(|| {
                    format!("{name}: row {}: `{what}` is not a whole number", line + 2)
                })
            };
            let (cell, n) = (num(4, "cell")?, num(5, "grid")?);
            match grid_size {
                None => {
                    let total = n
                        .checked_mul(n)
                        .filter(|t| *t <= 1_000_000)
                        .with_context(|| format!("{name}: grid {n} is too large"))?;
                    grid_size = Some((n, fi));
                    rows = (0..total).map(|_| None).collect();
                }
                Some((g, first)) if g != n => anyhow::bail!(
                    "{name}: grid {n}, but {} has grid {g}: shards of different sweeps",
                    files[first].display()
                ),
                Some(_) => {}
            }
            let slot = rows.get_mut(cell as usize).with_context(|| {
                format!(
                    "{name}: row {}: cell {cell} is outside the {n} x {n} grid",
                    line + 2
                )
            })?;
            match slot {
                Some(prev) => overlaps.push((cell, prev.file, fi)),
                None => {
                    *slot = Some(Row {
                        fields: rec,
                        file: fi,
                    })
                }
            }
        }
    }
    let Some((n, _)) = grid_size else {
        anyhow::bail!("no rows in {} file(s): nothing to merge", files.len());
    };
    if let Some(&(cell, a, b)) = overlaps.first() {
        anyhow::bail!(
            "{} cell(s) appear twice, the first, cell {cell}, in {} and {}: overlapping shards",
            overlaps.len(),
            files[a].display(),
            files[b].display()
        );
    }
    let gaps = ranges(
        rows.iter()
            .enumerate()
            .filter(|(_, r)| r.is_none())
            .map(|(k, _)| k as u64),
    );
    if !gaps.is_empty() {
        let shown: Vec<String> = gaps
            .iter()
            .take(8)
            .map(|(a, b)| {
                if a == b {
                    format!("{a}")
                } else {
                    format!("{a}-{b}")
                }
            })
            .collect();
        anyhow::bail!(
            "cells missing from the {n} x {n} map: {}{} (a shard was not run or not given)",
            shown.join(", "),
            if gaps.len() > 8 { ", …" } else { "" }
        );
    }
    let mut w = csv::Writer::from_writer(writer(csv)?);
    match &axes {
        Some((h, _)) => w.write_record(h)?,
        None => w.write_record(HEADER)?,
    }
    for r in rows.iter().flatten() {
        w.write_record(&r.fields)?;
    }
    w.flush()?;
    writeln!(
        std::io::stderr().lock(),
        "merged {} cells of the {n} x {n} map from {} file(s)",
        rows.len(),
        files.len()
    )?;
    Ok(())
}

/// A sweep CSV's header: [`HEADER`], or `qI_0,qJ_0` in its first two columns (a map of
/// joints I and J).
fn check_header(name: &str, header: &csv::StringRecord) -> anyhow::Result<()> {
    let is_axis = |f: Option<&str>| {
        f.and_then(|f| f.strip_prefix('q')?.strip_suffix("_0"))
            .is_some_and(|j| j.parse::<usize>().is_ok_and(|j| j >= 1))
    };
    if header.len() != HEADER.len()
        || !is_axis(header.get(0))
        || !is_axis(header.get(1))
        || header.iter().skip(2).ne(HEADER[2..].iter().copied())
    {
        anyhow::bail!(
            "{name}: not a `brazo sweep` CSV (header {:?}, expected {}, or qI_0,qJ_0 first \
             for a map of joints I and J)",
            header.iter().collect::<Vec<_>>(),
            HEADER.join(",")
        );
    }
    Ok(())
}

/// Consecutive runs `(first, last)` of an increasing sequence.
fn ranges(ks: impl Iterator<Item = u64>) -> Vec<(u64, u64)> {
    let mut out: Vec<(u64, u64)> = Vec::new();
    for k in ks {
        match out.last_mut() {
            Some((_, last)) if *last + 1 == k => *last = k,
            _ => out.push((k, k)),
        }
    }
    out
}
