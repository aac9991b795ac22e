//! What the basin rule saves ([`brazo_sim::map`]): for each preset named, the map of its first
//! two joints (the app's map) computed exactly and under the basin rule, both on the batch
//! engine over every core, timed in the same run; then the cells each ran, the steps saved,
//! the cells whose class differs from the exact map's and the largest settling-time error of an
//! interpolated cell.
//!
//! `cargo run --release -p brazo-sim --example map_refine -- [--level K] [--horizon S]
//! [--tolerance S] PRESET...` (default level 6: 65 × 65; horizon: the preset's duration;
//! tolerance: 2 % of the horizon).

use std::process::ExitCode;
use std::time::Instant;

use brazo_sim::map::{refine_map, RefinedMap, Refinement};
use brazo_sim::sweep::{batch_for, run_point, run_points, SweepCell};
use brazo_sim::Scenario;
use rayon::prelude::*;

struct Args {
    level: u32,
    horizon_s: Option<f64>,
    tolerance_s: Option<f64>,
    presets: Vec<String>,
}

fn parse() -> Result<Args, String> {
    let mut a = Args {
        level: brazo_sim::map::DEFAULT_LEVEL,
        horizon_s: None,
        tolerance_s: None,
        presets: Vec::new(),
    };
    let mut it = std::env::args().skip(1);
    while let Some(arg) = it.next() {
        let mut value = |name: &str| {
            it.next()
                .ok_or(format!("{name} needs a value"))?
                .parse::<f64>()
                .map_err(|e| format!("{name}: {e}"))
        };
        match arg.as_str() {
            "--level" => a.level = value("--level")? as u32,
            "--horizon" => a.horizon_s = Some(value("--horizon")?),
            "--tolerance" => a.tolerance_s = Some(value("--tolerance")?),
            _ => a.presets.push(arg),
        }
    }
    if !brazo_sim::map::LEVELS.contains(&a.level) {
        return Err(format!("--level {} is not one of 3 to 9", a.level));
    }
    if a.presets.is_empty() {
        return Err("name at least one preset".into());
    }
    Ok(a)
}

/// A level's points on every core: lane groups of the batch engine where it runs the
/// scenario, else scalar runs.
fn run_all(sc: &Scenario, points: &[(f64, f64)]) -> Vec<SweepCell> {
    match batch_for(sc) {
        Ok(batch) => points
            .par_chunks(2 * brazo_sim::batch::LANES)
            .flat_map_iter(|chunk| run_points(&batch, sc, chunk))
            .collect(),
        Err(_) => points
            .par_iter()
            .map(|&(a, b)| run_point(sc, a, b))
            .collect(),
    }
}

fn timed(f: impl FnOnce() -> RefinedMap) -> (RefinedMap, f64) {
    let t = Instant::now();
    let m = f();
    (m, t.elapsed().as_secs_f64())
}

fn main() -> ExitCode {
    let args = match parse() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("map_refine: {e}");
            return ExitCode::FAILURE;
        }
    };
    println!(
        "{:<34} {:>7} {:>7} {:>6} {:>9} {:>9} {:>6} {:>7} {:>8}",
        "preset", "cells", "run", "saved", "exact s", "basin s", "ratio", "classes", "max dt s"
    );
    for name in &args.presets {
        let Some(text) = brazo_sim::presets::preset(name) else {
            eprintln!("map_refine: no preset {name}");
            return ExitCode::FAILURE;
        };
        let mut sc = match Scenario::from_toml_str(text) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("map_refine: {name}: {e}");
                return ExitCode::FAILURE;
            }
        };
        if let Some(h) = args.horizon_s {
            sc.duration_s = h;
        }
        let tolerance_s = args.tolerance_s.unwrap_or(0.02 * sc.duration_s);
        let basin_rule = Refinement::Basin { tolerance_s };
        let (exact, t_exact) =
            timed(|| refine_map(args.level, Refinement::Exact, |p| run_all(&sc, p)));
        let (basin, t_basin) = timed(|| refine_map(args.level, basin_rule, |p| run_all(&sc, p)));
        let total = exact.cells.len();
        let run = basin.computed();
        let differ = exact.classes_differing(&basin);
        let max_dt = exact
            .cells
            .iter()
            .zip(&basin.cells)
            .filter_map(|(e, b)| Some((e.settling_s? - b.settling_s?).abs()))
            .fold(0.0_f64, f64::max);
        println!(
            "{:<34} {:>7} {:>7} {:>5.1}% {:>9.2} {:>9.2} {:>6.2} {:>7} {:>8.3}",
            name,
            total,
            run,
            100.0 * (1.0 - run as f64 / total as f64),
            t_exact,
            t_basin,
            t_exact / t_basin,
            differ,
            max_dt
        );
    }
    ExitCode::SUCCESS
}
