//! Native entry: `brazo-app [--scenario FILE.toml|PRESET] [--speed X] [--frames N
//! [--screenshot OUT.png] [--save-scenario OUT.toml]]`.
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

    use brazo_app::{BrazoApp, ScreenshotPlan};

    struct Args {
        scenario: Option<PathBuf>,
        frames: Option<u64>,
        screenshot: Option<PathBuf>,
        save_scenario: Option<PathBuf>,
        speed: Option<f64>,
    }

    const USAGE: &str = "usage: brazo-app [--scenario FILE.toml|PRESET] [--speed X] \
                         [--frames N [--screenshot OUT.png] [--save-scenario OUT.toml]]";

    fn parse_args() -> Result<Args, String> {
        let mut args = Args {
            scenario: None,
            frames: None,
            screenshot: None,
            save_scenario: None,
            speed: None,
        };
        let mut it = std::env::args().skip(1);
        while let Some(a) = it.next() {
            let mut value = |name: &str| it.next().ok_or(format!("{name} needs a value\n{USAGE}"));
            match a.as_str() {
                "--scenario" => args.scenario = Some(value("--scenario")?.into()),
                "--screenshot" => args.screenshot = Some(value("--screenshot")?.into()),
                "--save-scenario" => {
                    args.save_scenario = Some(value("--save-scenario")?.into());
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
                "-h" | "--help" => return Err(USAGE.into()),
                other => return Err(format!("unknown argument {other}\n{USAGE}")),
            }
        }
        let wants_frames = args.screenshot.is_some() || args.save_scenario.is_some();
        if wants_frames != args.frames.is_some() {
            return Err(format!(
                "--frames goes with --screenshot and/or --save-scenario\n{USAGE}"
            ));
        }
        Ok(args)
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
        let result_slot = std::sync::Arc::new(std::sync::Mutex::new(None));
        let plan = args.frames.map(|n| ScreenshotPlan {
            after_frames: n,
            path: args.screenshot.clone(),
            save_scenario: args.save_scenario.clone(),
            image: Default::default(),
            requested: false,
            result: result_slot.clone(),
        });
        let wants_shot = plan.is_some();
        let options = eframe::NativeOptions {
            viewport: egui::ViewportBuilder::default()
                .with_inner_size([1280.0, 800.0])
                .with_title("Brazo"),
            ..Default::default()
        };
        let speed = args.speed;
        let run = eframe::run_native(
            "Brazo",
            options,
            Box::new(move |cc| {
                let mut app = BrazoApp::new(cc, scenario)?;
                if let Some(s) = speed {
                    app.runner.speed = s;
                }
                app.screenshot = plan;
                Ok(Box::new(app))
            }),
        );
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
