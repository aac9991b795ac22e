//! `brazo`: Brazo's headless command line.
//!
//! - `brazo run FILE.toml [--csv OUT.csv] [--every N]`
//! - `brazo tables`
//! - `brazo sweep FILE.toml --grid N [--csv OUT.csv] [--threads T]`

mod run;
mod sweep;
mod tables;

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "brazo",
    version,
    about = "Simulate robot arms under the seeds' nonlinear controllers, headless"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario and print its metrics per joint.
    Run {
        /// Scenario file (TOML), or the name of a preset in assets/scenarios.
        file: PathBuf,
        /// Write the trajectory as CSV.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Write one CSV row every N steps (t = 0 included).
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
        every: u64,
    },
    /// Reprint every cell of seed 000's Tables 1-5 and seed 003's L2 comparison beside ours.
    Tables,
    /// Region of attraction: settle or not from an N x N grid of initial (q1, q2).
    Sweep {
        /// Scenario file (TOML), or a preset name.
        file: PathBuf,
        /// Grid points per axis over [-180, 180] degrees.
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1000))]
        grid: u32,
        /// Write the map as CSV (stdout without it).
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
}

/// Reads a scenario from a file, or from the embedded presets by name.
pub(crate) fn load_scenario(path: &std::path::Path) -> anyhow::Result<brazo_sim::Scenario> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(err) => match path.to_str().and_then(brazo_sim::presets::preset) {
            Some(t) => t.to_string(),
            None => return Err(err).with_context(|| format!("cannot read {}", path.display())),
        },
    };
    brazo_sim::Scenario::from_toml_str(&text).with_context(|| format!("{}", path.display()))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run { file, csv, every } => run::run(&file, csv.as_deref(), every),
        Command::Tables => tables::tables(),
        Command::Sweep {
            file,
            grid,
            csv,
            threads,
        } => sweep::sweep(&file, grid, csv.as_deref(), threads),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::FAILURE
        }
    }
}
