//! Native entry: `brazo-app [--scenario FILE.toml|FILE.urdf|PRESET | --compare FILE...] [--speed X]
//! [--seeds [ITEM]] [--figures] [--roa] [--law-editor] [--link URL] [--no-restore] [--size WxH]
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
    use brazo_sim::compare::Comparison;
    use brazo_sim::Scenario;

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
        law_editor: bool,
    }

    const USAGE: &str =
        "usage: brazo-app [--scenario FILE.toml|FILE.urdf|PRESET | --compare FILE...] [--speed X] \
                         [--at-end pause|continue|loop] [--prerun-s T] [--stats] \
                         [--seeds [ITEM]] [--figures] [--roa] [--law-editor] [--link URL] [--no-restore] [--size WxH] \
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
            law_editor: false,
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
                    check_seed_item(name)?;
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
                "--size" => args.size = parse_size(&value("--size")?)?,
                "--frames" => {
                    let v = value("--frames")?;
                    args.frames = Some(v.parse().map_err(|e| format!("--frames {v}: {e}"))?);
                }
                "--speed" => {
                    let (lo, hi) = brazo_app::runner::SPEED_RANGE;
                    let what = format!("a number in [{lo}, {hi}]");
                    args.speed = Some(parse_in("--speed", &value("--speed")?, lo..=hi, &what)?);
                }
                "--at-end" => args.at_end = Some(parse_at_end(&value("--at-end")?)?),
                "--prerun-s" => {
                    let v = value("--prerun-s")?;
                    let t = parse_in("--prerun-s", &v, 0.0..=1.0e5, "seconds in [0, 1e5]")?;
                    args.prerun_s = Some(t);
                }
                "--stats" => args.stats = true,
                "--figures" => args.figures = true,
                "--roa" => args.roa = true,
                "--law-editor" => args.law_editor = true,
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

    /// `--size WxH`, in points, 200 to 8000 each.
    fn parse_size(v: &str) -> Result<[f32; 2], String> {
        let parsed = v
            .split_once('x')
            .and_then(|(w, h)| Some([w.parse::<f32>().ok()?, h.parse::<f32>().ok()?]));
        match parsed {
            Some([w, h]) if (200.0..=8000.0).contains(&w) && (200.0..=8000.0).contains(&h) => {
                Ok([w, h])
            }
            _ => Err(format!(
                "--size {v}: expected WxH in points, 200 to 8000 each (e.g. 390x844)"
            )),
        }
    }

    /// A finite number of `range` for flag `flag`; `what` says what is expected.
    fn parse_in(
        flag: &str,
        v: &str,
        range: std::ops::RangeInclusive<f64>,
        what: &str,
    ) -> Result<f64, String> {
        let x: f64 = v.parse().map_err(|e| format!("{flag} {v}: {e}"))?;
        if x.is_finite() && range.contains(&x) {
            Ok(x)
        } else {
            Err(format!("{flag} {v}: expected {what}"))
        }
    }

    fn parse_at_end(v: &str) -> Result<AtEnd, String> {
        match v {
            "pause" => Ok(AtEnd::Pause),
            "continue" => Ok(AtEnd::Continue),
            "loop" => Ok(AtEnd::Loop),
            other => Err(format!(
                "--at-end {other}: expected pause, continue or loop"
            )),
        }
    }

    /// `--seeds ITEM`: ITEM must name a table or figure.
    fn check_seed_item(name: &str) -> Result<(), String> {
        if brazo_sim::seeds::ITEMS.iter().any(|i| i.name == name) {
            return Ok(());
        }
        let names: Vec<&str> = brazo_sim::seeds::ITEMS.iter().map(|i| i.name).collect();
        Err(format!(
            "--seeds {name}: no such table or figure; one of: {}",
            names.join(", ")
        ))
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

    /// The scenario (`--scenario`, or the default preset) and the comparison (`--compare`).
    fn inputs(args: &Args) -> Result<(Scenario, Option<Comparison>), String> {
        let scenario = match &args.scenario {
            // A path that exists is read as a file; a bare name may be a preset. An arm's
            // URDF starts a first scenario on it, as Open… and a drop do.
            Some(path) => brazo_sim::presets::read_scenario_source(path)
                .map_err(|e| e.to_string())
                .and_then(|s| {
                    brazo_app::scenario_from_file(&path.display().to_string(), &s).map(|o| o.0)
                }),
            None => brazo_app::default_scenario().map_err(|e| e.to_string()),
        }?;
        let comparison = if args.compare.is_empty() {
            None
        } else {
            Some(brazo_app::compare::comparison_from_files(&args.compare)?)
        };
        Ok((scenario, comparison))
    }

    /// What the app is set up with before its first frame.
    struct Startup {
        args: Args,
        comparison: Option<Comparison>,
        restore: bool,
        plan: Option<ScreenshotPlan>,
        stats_out: brazo_app::FrameStatsSlot,
    }

    /// The app as the flags ask, before its first frame.
    fn configure(
        app: &mut BrazoApp,
        cc: &eframe::CreationContext<'_>,
        s: Startup,
    ) -> Result<(), String> {
        let args = s.args;
        app.persist = s.plan.is_none();
        if let (true, Some(storage)) = (s.restore, cc.storage) {
            app.restore(storage);
        }
        if let Some(l) = &args.link {
            app.open_link(l);
        }
        if let Some(c) = s.comparison {
            app.open_comparison(c)?;
        }
        if let Some(v) = args.speed {
            app.runner.speed = v;
        }
        if let Some(a) = args.at_end {
            app.runner.at_end = a;
        }
        if let Some(t) = args.prerun_s {
            // Simulate (and record) before the first frame: frame cost against run length.
            app.runner.step_for(t);
        }
        if args.stats {
            app.frame_intervals_s = Some(Vec::with_capacity(100_000));
        }
        if let Some(item) = args.seeds {
            let index =
                item.and_then(|name| brazo_sim::seeds::ITEMS.iter().position(|i| i.name == name));
            let seeds = app.tools.get_mut::<brazo_app::seeds_panel::SeedsUi>();
            let load = seeds.and_then(|s| {
                s.open = true;
                index.and_then(|i| s.select(i))
            });
            if let Some(brazo_app::seeds_panel::SeedsAction::Load(load)) = load {
                app.load_seed_item(load);
            }
        }
        if args.figures {
            app.tools.open::<brazo_app::functions_panel::FunctionsUi>();
        }
        if args.roa {
            app.tools.open::<brazo_app::roa::RoaUi>();
        }
        if args.law_editor {
            app.tools.open::<brazo_app::law_editor::LawEditorUi>();
        }
        app.screenshot = s.plan;
        app.on_exit_stats = Some(s.stats_out);
        Ok(())
    }

    /// The scripted run's outcome: what the frames were to write, written or not.
    fn scripted_result(slot: &std::sync::Mutex<Option<Result<(), String>>>) -> ExitCode {
        let res = slot
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .take();
        match res {
            Some(Ok(())) => ExitCode::SUCCESS,
            Some(Err(e)) => {
                eprintln!("brazo-app: {e}");
                ExitCode::FAILURE
            }
            None => {
                eprintln!("brazo-app: the window closed before the frames were done");
                ExitCode::FAILURE
            }
        }
    }

    pub fn main() -> ExitCode {
        let (args, (scenario, comparison)) = match parse_args().and_then(|a| {
            let inputs = inputs(&a)?;
            Ok((a, inputs))
        }) {
            Ok(x) => x,
            Err(e) => {
                eprintln!("{e}");
                return ExitCode::from(2);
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
        let stats = args.stats;
        let intervals: brazo_app::FrameStatsSlot = Default::default();
        let startup = Startup {
            restore: !explicit && !wants_shot && !args.no_restore,
            args,
            comparison,
            plan,
            stats_out: intervals.clone(),
        };
        let run = eframe::run_native(
            "Brazo",
            options,
            Box::new(move |cc| {
                let mut app = BrazoApp::new(cc, scenario)?;
                configure(&mut app, cc, startup)?;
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
            return scripted_result(&result_slot);
        }
        ExitCode::SUCCESS
    }
}
