//! Native entry: `brazo-app [--scenario FILE.toml|PRESET | --compare FILE...] [--speed X]
//! [--seeds [ITEM]] [--figures] [--roa] [--link URL] [--no-restore] [--size WxH]
//! [--frames N [--screenshot OUT.png] [--save-scenario OUT.toml] [--export-csv OUT.csv]]`.
//!
//! Without `--scenario`, `--compare`, `--link` or `--frames`, the setup of the last session is
//! restored (`--no-restore`: the default preset); scripted runs (`--frames`) neither restore nor
//! keep anything.
//!
//! On wasm32 this binary is empty: the browser entry is `brazo_app::web::WebHandle`.

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    native::main()
}

#[cfg(target_arch = "wasm32")]
fn main() {}

#[cfg(not(target_arch = "wasm32"))]
mod native {
    use std::path::PathBuf;
    use std::process::ExitCode;

    use brazo_app::runner::AtEnd;
    use brazo_app::{BrazoApp, ScreenshotPlan};

    struct Args {
        scenario: Option<PathBuf>,
        compare: Vec<PathBuf>,
        frames: Option<u64>,
        screenshot: Option<PathBuf>,
        save_scenario: Option<PathBuf>,
        export_csv: Option<PathBuf>,
        link: Option<String>,
        no_restore: bool,
        /// Inner window size (points).
        size: [f32; 2],
        speed: Option<f64>,
        at_end: Option<AtEnd>,
        prerun_s: Option<f64>,
        stats: bool,
        /// Open the Seeds window, with this item (its name, e.g. "Table 5") selected.
        seeds: Option<Option<String>>,
        figures: bool,
        roa: bool,
    }

    const USAGE: &str =
        "usage: brazo-app [--scenario FILE.toml|PRESET | --compare FILE...] [--speed X] \
                         [--at-end pause|continue|loop] [--prerun-s T] [--stats] \
                         [--seeds [ITEM]] [--figures] [--roa] [--link URL] [--no-restore] [--size WxH] \
                         [--frames N [--screenshot OUT.png] [--save-scenario OUT.toml] \
                         [--export-csv OUT.csv]]";

    fn parse_args() -> Result<Args, String> {
        let mut args = Args {
            scenario: None,
            compare: Vec::new(),
            frames: None,
            screenshot: None,
            save_scenario: None,
            export_csv: None,
            link: None,
            no_restore: false,
            size: [1280.0, 800.0],
            speed: None,
            at_end: None,
            prerun_s: None,
            stats: false,
            seeds: None,
            figures: false,
            roa: false,
        };
        let mut it = std::env::args().skip(1).peekable();
        while let Some(a) = it.next() {
            if a == "--compare" {
                while let Some(f) = it.next_if(|v| !v.starts_with("--")) {
                    args.compare.push(f.into());
                }
                if args.compare.is_empty() {
                    return Err(format!(
                        "--compare needs at least one file or preset\n{USAGE}"
                    ));
                }
                continue;
            }
            if a == "--seeds" {
                let item = it.next_if(|v| !v.starts_with("--"));
                if let Some(name) = &item {
                    if !brazo_sim::seeds::ITEMS
                        .iter()
                        .any(|i| i.name == name.as_str())
                    {
                        let names: Vec<&str> =
                            brazo_sim::seeds::ITEMS.iter().map(|i| i.name).collect();
                        return Err(format!(
                            "--seeds {name}: no such table or figure; one of: {}",
                            names.join(", ")
                        ));
                    }
                }
                args.seeds = Some(item);
                continue;
            }
            let mut value = |name: &str| it.next().ok_or(format!("{name} needs a value\n{USAGE}"));
            match a.as_str() {
                "--scenario" => args.scenario = Some(value("--scenario")?.into()),
                "--screenshot" => args.screenshot = Some(value("--screenshot")?.into()),
                "--save-scenario" => {
                    args.save_scenario = Some(value("--save-scenario")?.into());
                }
                "--export-csv" => args.export_csv = Some(value("--export-csv")?.into()),
                "--link" => args.link = Some(value("--link")?),
                "--no-restore" => args.no_restore = true,
                "--size" => {
                    let v = value("--size")?;
                    let parsed = v
                        .split_once('x')
                        .and_then(|(w, h)| Some([w.parse::<f32>().ok()?, h.parse::<f32>().ok()?]));
                    match parsed {
                        Some([w, h])
                            if (200.0..=8000.0).contains(&w) && (200.0..=8000.0).contains(&h) =>
                        {
                            args.size = [w, h];
                        }
                        _ => {
                            return Err(format!(
                            "--size {v}: expected WxH in points, 200 to 8000 each (e.g. 390x844)"
                        ))
                        }
                    }
                }
                "--frames" => {
                    let v = value("--frames")?;
                    args.frames = Some(v.parse().map_err(|e| format!("--frames {v}: {e}"))?);
                }
                "--speed" => {
                    let v = value("--speed")?;
                    let speed: f64 = v.parse().map_err(|e| format!("--speed {v}: {e}"))?;
                    let (lo, hi) = brazo_app::runner::SPEED_RANGE;
                    if !(speed.is_finite() && (lo..=hi).contains(&speed)) {
                        return Err(format!("--speed {v}: expected a number in [{lo}, {hi}]"));
                    }
                    args.speed = Some(speed);
                }
                "--at-end" => {
                    args.at_end = Some(match value("--at-end")?.as_str() {
                        "pause" => AtEnd::Pause,
                        "continue" => AtEnd::Continue,
                        "loop" => AtEnd::Loop,
                        other => {
                            return Err(format!(
                                "--at-end {other}: expected pause, continue or loop"
                            ))
                        }
                    });
                }
                "--prerun-s" => {
                    let v = value("--prerun-s")?;
                    let t: f64 = v.parse().map_err(|e| format!("--prerun-s {v}: {e}"))?;
                    if !(t.is_finite() && (0.0..=1.0e5).contains(&t)) {
                        return Err(format!("--prerun-s {v}: expected seconds in [0, 1e5]"));
                    }
                    args.prerun_s = Some(t);
                }
                "--stats" => args.stats = true,
                "--figures" => args.figures = true,
                "--roa" => args.roa = true,
                "-h" | "--help" => return Err(USAGE.into()),
                other => return Err(format!("unknown argument {other}\n{USAGE}")),
            }
        }
        let sources = usize::from(args.scenario.is_some())
            + usize::from(!args.compare.is_empty())
            + usize::from(args.link.is_some());
        if sources > 1 {
            return Err(format!(
                "give one of --scenario, --compare and --link\n{USAGE}"
            ));
        }
        let wants_frames =
            args.screenshot.is_some() || args.save_scenario.is_some() || args.export_csv.is_some();
        if wants_frames != args.frames.is_some() {
            return Err(format!(
                "--frames goes with --screenshot, --save-scenario and/or --export-csv\n{USAGE}"
            ));
        }
        Ok(args)
    }

    /// `frames N, frame interval p50/p95/max ms, simulated t s, recorded points` on stderr.
    fn print_stats(slot: &std::sync::Mutex<Option<(Vec<f64>, f64, u64)>>) {
        let Some((mut v, t_s, points)) = slot
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .take()
        else {
            return;
        };
        v.sort_by(f64::total_cmp);
        let q = |p: f64| {
            v.get(((v.len() as f64 - 1.0) * p).round() as usize)
                .copied()
                .unwrap_or(0.0)
                * 1e3
        };
        eprintln!(
            "stats: frames {} frame_ms p50 {:.1} p95 {:.1} max {:.1} sim_t_s {t_s:.1} recorded_points {points}",
            v.len() + 1,
            q(0.5),
            q(0.95),
            q(1.0)
        );
    }

    pub fn main() -> ExitCode {
        let args = match parse_args() {
            Ok(a) => a,
            Err(e) => {
                eprintln!("{e}");
                return ExitCode::from(2);
            }
        };
        let scenario = match &args.scenario {
            // A path that exists is read as a file; a bare name may be a preset.
            Some(path) => brazo_sim::presets::read_scenario_source(path)
                .map_err(|e| e.to_string())
                .and_then(|s| {
                    brazo_sim::load(&s)
                        .map(|l| l.scenario)
                        .map_err(|e| format!("{}: {e}", path.display()))
                }),
            None => brazo_app::default_scenario().map_err(|e| e.to_string()),
        };
        let scenario = match scenario {
            Ok(s) => s,
            Err(e) => {
                eprintln!("{e}");
                return ExitCode::from(2);
            }
        };
        let comparison = if args.compare.is_empty() {
            None
        } else {
            match brazo_app::compare::comparison_from_files(&args.compare) {
                Ok(c) => Some(c),
                Err(e) => {
                    eprintln!("{e}");
                    return ExitCode::from(2);
                }
            }
        };
        let result_slot = std::sync::Arc::new(std::sync::Mutex::new(None));
        let plan = args.frames.map(|n| ScreenshotPlan {
            after_frames: n,
            path: args.screenshot.clone(),
            save_scenario: args.save_scenario.clone(),
            export_csv: args.export_csv.clone(),
            image: Default::default(),
            requested: false,
            result: result_slot.clone(),
        });
        let wants_shot = plan.is_some();
        let options = eframe::NativeOptions {
            viewport: egui::ViewportBuilder::default()
                .with_inner_size(args.size)
                .with_title("Brazo"),
            // Scripted runs draw at the size asked for, whatever a session left.
            persist_window: !wants_shot,
            ..Default::default()
        };
        let explicit = args.scenario.is_some() || !args.compare.is_empty() || args.link.is_some();
        let restore = !explicit && !wants_shot && !args.no_restore;
        let link = args.link.clone();
        let speed = args.speed;
        let (at_end, prerun_s, stats) = (args.at_end, args.prerun_s, args.stats);
        let (seeds, figures, roa) = (args.seeds.clone(), args.figures, args.roa);
        let intervals: brazo_app::FrameStatsSlot = Default::default();
        let intervals_out = intervals.clone();
        let run = eframe::run_native(
            "Brazo",
            options,
            Box::new(move |cc| {
                let mut app = BrazoApp::new(cc, scenario)?;
                app.persist = !wants_shot;
                if let (true, Some(storage)) = (restore, cc.storage) {
                    app.restore(storage);
                }
                if let Some(l) = &link {
                    app.open_link(l);
                }
                if let Some(c) = comparison {
                    app.open_comparison(c)?;
                }
                if let Some(s) = speed {
                    app.runner.speed = s;
                }
                if let Some(a) = at_end {
                    app.runner.at_end = a;
                }
                if let Some(t) = prerun_s {
                    // Simulate (and record) before the first frame: frame cost against run length.
                    app.runner.step_for(t);
                }
                if stats {
                    app.frame_intervals_s = Some(Vec::with_capacity(100_000));
                }
                if let Some(item) = seeds {
                    app.seeds.open = true;
                    let index = item.and_then(|name| {
                        brazo_sim::seeds::ITEMS.iter().position(|i| i.name == name)
                    });
                    if let Some(brazo_app::seeds_panel::SeedsAction::Load(load)) =
                        index.and_then(|i| app.seeds.select(i))
                    {
                        app.load_seed_item(load);
                    }
                }
                if figures {
                    app.functions.open = true;
                }
                if roa {
                    app.roa.open = true;
                }
                app.screenshot = plan;
                app.on_exit_stats = Some(intervals_out);
                Ok(Box::new(app))
            }),
        );
        if stats {
            print_stats(&intervals);
        }
        if let Err(e) = run {
            eprintln!("brazo-app: {e}");
            return ExitCode::FAILURE;
        }
        if wants_shot {
            let res = result_slot
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .take();
            match res {
                Some(Ok(())) => {}
                Some(Err(e)) => {
                    eprintln!("brazo-app: {e}");
                    return ExitCode::FAILURE;
                }
                None => {
                    eprintln!("brazo-app: the window closed before the frames were done");
                    return ExitCode::FAILURE;
                }
            }
        }
        ExitCode::SUCCESS
    }
}
