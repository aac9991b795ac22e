//! `brazo`: Brazo's headless command line.
//!
//! - `brazo run FILE.toml [--csv OUT.csv] [--every N]`
//! - `brazo tables [--findings | --errata]`
//! - `brazo sweep FILE.toml --grid N [--shard I/S] [--csv OUT.csv] [--threads T] [--engine auto|batch|scalar|cpu|gpu] [--numerics exact|fast]`
//! - `brazo merge A.csv B.csv... [--csv OUT.csv]`
//! - `brazo link FILE [--base URL]`, `brazo link --decode LINK`
//! - `brazo params [--markdown]`
//! - `brazo compare FILE... [--csv OUT]`
//! - `brazo scan FILE --param KEY (--values a,b,c | --range LO:HI:N) [--csv OUT]`

mod compare;
mod dynamics;
mod params;
mod run;
mod source;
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
    /// Reprint every cell of seed 000's Tables 1-5 and seed 003's L2 comparison beside ours,
    /// with verdicts, findings and checks.
    Tables {
        /// Print only the findings, as the README's Markdown list.
        #[arg(long, conflicts_with = "errata")]
        findings: bool,
        /// Print only the errata checked against the seed texts (docs/seeds.md's list).
        #[arg(long)]
        errata: bool,
    },
    /// Every scenario key: unit, physical range, default and meaning, from the declarations.
    Params {
        /// As a Markdown table.
        #[arg(long)]
        markdown: bool,
    },
    /// Several runs side by side: per-joint metrics of each scenario or comparison file.
    Compare {
        /// Scenario files, comparison files (with a [compare] table) or preset names.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Write the table as CSV: scenario,joint, then the metrics, then status.
        #[arg(long)]
        csv: Option<PathBuf>,
    },
    /// One parameter varied: per-joint metrics for each value, runs in parallel.
    Scan {
        /// Scenario file (TOML), or a preset name.
        file: PathBuf,
        /// Dotted scenario key: `controller.k`, `controller.phi`, `control.period_s`, `plant.payload_kg`...
        #[arg(long)]
        param: String,
        /// The values, comma separated.
        #[arg(
            long,
            value_delimiter = ',',
            allow_negative_numbers = true,
            conflicts_with = "range"
        )]
        values: Option<Vec<f64>>,
        /// LO:HI:N, N evenly spaced values from LO to HI inclusive.
        #[arg(long, allow_hyphen_values = true)]
        range: Option<String>,
        /// Write the table as CSV: value,joint, then the metrics, then status.
        #[arg(long)]
        csv: Option<PathBuf>,
    },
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
        /// Compute only shard I of S (I from 0): a contiguous block of the row-major cells.
        /// The shards' CSVs concatenated in order (header once) are the whole map; `brazo
        /// merge` checks and joins them.
        #[arg(long, value_parser = parse_shard)]
        shard: Option<sweep::Shard>,
        /// `batch`: 8 trajectories per SIMD lane group (the same map, bit for bit);
        /// `scalar`: one at a time; `auto`: batch where the scenario allows it.
        #[arg(long, value_enum, default_value_t = sweep::Engine::Auto)]
        engine: sweep::Engine,
        /// The batch engine's rounding: `exact` (every cell the scalar engine's bit for bit)
        /// or `fast` (fast sines and cosines, one division per inertia solve: about 2.5 times
        /// the speed; trajectories within 1e-12 where the flow contracts, not bit for bit).
        #[arg(long, value_enum, default_value_t = sweep::NumericsArg::Exact)]
        numerics: sweep::NumericsArg,
        /// The map's two axes: joints I,J (from 1; default 1,2), every other joint starting
        /// where the scenario starts it. The CSV's first two columns are then `qI_0`, `qJ_0`.
        #[arg(long, value_name = "I,J", value_parser = sweep::parse_joints)]
        joints: Option<brazo_sim::sweep::Axes>,
    },
    /// Print the link (URL with `#v1=…`) that opens a scenario in the web app, exactly.
    Link {
        /// Scenario file (TOML), or a preset name.
        #[arg(required_unless_present = "decode")]
        file: Option<PathBuf>,
        /// The web app's address (the link's part before `#`).
        #[arg(long, default_value = brazo_sim::link::DEFAULT_BASE)]
        base: String,
        /// Instead: print the scenario TOML that LINK carries (after checking it).
        #[arg(long, value_name = "LINK", conflicts_with_all = ["file", "base"])]
        decode: Option<String>,
    },
    /// Rigid-body dynamics of a URDF arm at one state, as JSON: `{"joints", "m", "bias", "g",
    /// "ddq"}` (SI units; `bias` = `C(q, dq) dq + g`, `ddq` by ABA under `--tau`), gravity
    /// `[0, 0, -9.81]`.
    Dynamics {
        /// URDF file, or the name of a bundled arm (`ur5`, `panda`, `so101`, `double_pendulum`, and the seeds' `planar2`, `cicese2`, `buap3`).
        file: PathBuf,
        /// Joint positions (rad or m), comma separated in the order of "joints"; zero if omitted.
        #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
        q: Option<Vec<f64>>,
        /// Joint speeds, as --q.
        #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
        dq: Option<Vec<f64>>,
        /// Joint torques (N m or N), as --q.
        #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
        tau: Option<Vec<f64>>,
        /// Joints held at a value and folded into their parent's body: NAME=VALUE, comma
        /// separated (a bundled Panda locks its fingers at 0 unless this is given).
        #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
        lock: Option<Vec<String>>,
    },
    /// Join the CSVs of `brazo sweep --shard` into the whole map, checking gaps and overlaps.
    Merge {
        /// Shard CSVs, in any order.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Write the merged map here (stdout without it).
        #[arg(long)]
        csv: Option<PathBuf>,
    },
}

fn parse_shard(s: &str) -> Result<sweep::Shard, String> {
    sweep::Shard::parse(s).map_err(|e| e.to_string())
}

/// `brazo link`: the link of a scenario, or (`--decode`) the scenario of a link.
fn link(file: Option<&std::path::Path>, base: &str, decode: Option<&str>) -> anyhow::Result<()> {
    if let Some(l) = decode {
        let toml = brazo_sim::link::decode_toml(l)?;
        brazo_sim::load(&toml).context("the link's scenario")?;
        print!("{toml}");
        return Ok(());
    }
    let path = file.context("give a scenario file or preset name")?;
    let brazo_sim::Loaded { scenario, .. } = source::load_scenario(path)?;
    println!("{}", brazo_sim::link::encode_link(base, &scenario)?);
    Ok(())
}

/// Whether an error chain ends in a closed output pipe (`brazo tables | head -1`).
fn is_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|e| {
        e.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
            || e.downcast_ref::<csv::Error>().is_some_and(|c| {
                matches!(c.kind(), csv::ErrorKind::Io(io) if io.kind() == std::io::ErrorKind::BrokenPipe)
            })
    })
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run { file, csv, every } => run::run(&file, csv.as_deref(), every),
        Command::Tables { findings, errata } => tables::tables(findings, errata),
        Command::Params { markdown } => params::params(markdown),
        Command::Sweep {
            file,
            grid,
            csv,
            threads,
            shard,
            engine,
            numerics,
            joints,
        } => sweep::sweep(
            &file,
            grid,
            csv.as_deref(),
            threads,
            shard,
            sweep::Method {
                engine,
                numerics: numerics.into(),
                axes: joints,
            },
        ),
        Command::Link { file, base, decode } => link(file.as_deref(), &base, decode.as_deref()),
        Command::Merge { files, csv } => sweep::merge(&files, csv.as_deref()),
        Command::Dynamics {
            file,
            q,
            dq,
            tau,
            lock,
        } => dynamics::dynamics(&file, [q, dq, tau], lock),
        Command::Compare { files, csv } => compare::compare(&files, csv.as_deref()),
        Command::Scan {
            file,
            param,
            values,
            range,
            csv,
        } => compare::scan_values(values.as_deref(), range.as_deref())
            .and_then(|v| compare::scan(&file, &param, &v, csv.as_deref())),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // A reader that stopped early (`| head`) is not an error.
        Err(err) if is_broken_pipe(&err) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::FAILURE
        }
    }
}
