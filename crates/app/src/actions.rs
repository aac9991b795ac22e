//! What the app does on behalf of its buttons, shortcuts, tool windows and links: load a
//! scenario, a comparison or a Seeds item, open a file's text, export a PNG, copy a link.

use brazo_sim::Scenario;

use crate::{compare, controls, default_scenario, preset_index, runner, share, BrazoApp};

impl BrazoApp {
    /// Replaces the run with `scenario` (leaving compare mode); false, with the reason in
    /// `runner.config_error`, when it does not build.
    pub fn load_scenario(&mut self, scenario: Scenario) -> bool {
        self.compare = None;
        let ok = self.runner.apply(runner::Edit::Replace {
            scenario: Box::new(scenario),
            note: None,
        });
        if ok {
            self.controls.preset = preset_index(self.runner.scenario());
            self.origin_preset = self.controls.preset.or(self.origin_preset);
            self.views.fit_all();
        }
        ok
    }

    /// The file name stem of the current scenario.
    pub(crate) fn stem(&self) -> String {
        share::file_stem(&self.runner.scenario().name)
    }

    /// The text of an opened or dropped file: a scenario (or a comparison of presets) replaces
    /// the run; an arm's URDF (`.urdf`, or XML whose root is `<robot>`) starts a first scenario
    /// on it ([`Scenario::starter_for_urdf`]: PD + gravity, the file carried). A
    /// scenario's own files (`[robot] urdf = "arm.urdf"`) are read beside it natively.
    /// An arm's URDF takes its STL meshes from `meshes` (files opened with it) or, natively,
    /// from the disk beside it ([`brazo_sim::urdf_mesh::gather`]).
    fn open_text(&mut self, name: &str, text: &str, meshes: &[share::NamedBytes]) {
        if !is_urdf(std::path::Path::new(name), text) && brazo_sim::compare::is_comparison(text) {
            match compare::comparison_from_presets(text).and_then(|c| self.open_comparison(c)) {
                Ok(()) => self.share.message = Some((format!("opened {name}"), false)),
                Err(e) => self.share.message = Some((format!("{name}: {e}"), true)),
            }
            return;
        }
        let opened = scenario_from_files(name, text, meshes).and_then(|(sc, arm)| {
            if self.load_scenario(sc) {
                Ok(arm)
            } else {
                let e = self.runner.config_error.take().unwrap_or_default();
                Err(format!("{name}: {e}"))
            }
        });
        self.share.message = Some(match opened {
            Ok(Some(file)) => (
                format!(
                    "opened the arm {file}: PD + gravity to a set point, edit as you like{}",
                    self.mesh_summary()
                ),
                false,
            ),
            Ok(None) => (format!("opened {name}"), false),
            Err(e) => (e, true),
        });
    }

    /// Files opened together (a drop, or a pick of several in the browser): each scenario or
    /// URDF among them opened, a URDF with the STL meshes among them; meshes alone join the
    /// open arm's.
    pub(crate) fn open_files(&mut self, files: Vec<share::NamedBytes>) {
        let (meshes, others): (Vec<_>, Vec<_>) =
            files.into_iter().partition(|(name, _)| is_mesh_file(name));
        if others.is_empty() {
            if !meshes.is_empty() {
                self.add_meshes(&meshes);
            }
            return;
        }
        for (name, bytes) in others {
            match file_text(&bytes) {
                Ok(text) => self.open_text(&name, &text, &meshes),
                Err(e) => self.share.message = Some((format!("{name}: {e}"), true)),
            }
        }
    }

    /// STL files opened without a URDF: those the open arm's URDF names (by file name) are
    /// carried in its scenario from now on and drawn.
    fn add_meshes(&mut self, meshes: &[share::NamedBytes]) {
        let mut sc = self.runner.scenario().clone();
        let Some(src) = sc.robot.source.clone() else {
            self.share.message = Some((
                "an STL mesh draws an arm read from URDF: open the URDF with its meshes".into(),
                true,
            ));
            return;
        };
        let found = brazo_sim::urdf_mesh::gather(&src.text, meshes, None);
        if found.is_empty() {
            let names: Vec<&str> = meshes.iter().map(|(n, _)| n.as_str()).collect();
            self.share.message = Some((
                format!("{} names none of {}", src.name, names.join(", ")),
                true,
            ));
            return;
        }
        let n = found.len();
        sc.binary_files.extend(found);
        // The URDF carried, so that the scenario reads it again wherever it came from.
        sc.files
            .entry(src.name.clone())
            .or_insert_with(|| src.text.to_string());
        let read = sc.read_files(None).map_err(|e| e.to_string());
        match read.map(|()| self.load_scenario(sc)) {
            Ok(true) => {
                self.share.message = Some((
                    format!("added {n} mesh(es) to {}{}", src.name, self.mesh_summary()),
                    false,
                ));
            }
            Ok(false) => {
                let e = self.runner.config_error.take().unwrap_or_default();
                self.share.message = Some((e, true));
            }
            Err(e) => self.share.message = Some((e, true)),
        }
    }

    /// What became of the open arm's meshes, for a message: how many are drawn and why the
    /// others are not; empty for an arm that names none.
    pub(crate) fn mesh_summary(&self) -> String {
        let report = self.runner.session.robot_mesh_report();
        if report.is_empty() {
            return String::new();
        }
        let drawn = report.iter().filter(|(_, r)| r.is_ok()).count();
        let mut out = format!("; {drawn} of {} meshes drawn", report.len());
        if let Some(why) = report.iter().find_map(|(_, r)| r.as_ref().err()) {
            out.push_str(&format!(" ({why}"));
            let more = report.len() - drawn - 1;
            if more > 0 {
                out.push_str(&format!("; {more} more not drawn"));
            }
            out.push(')');
        }
        out
    }

    /// Files dropped on the window, opened together as Open… opens one (a scenario, a
    /// comparison or an arm's URDF, with the STL meshes dropped with it); while files hover
    /// over the window, a line says what a drop does.
    pub(crate) fn take_dropped_files(&mut self, ctx: &egui::Context) {
        let (hovered, dropped) =
            ctx.input(|i| (!i.raw.hovered_files.is_empty(), i.raw.dropped_files.clone()));
        if hovered {
            egui::Area::new(egui::Id::unique("drop-hint"))
                .anchor(egui::Align2::CENTER_CENTER, egui::Vec2::ZERO)
                .show(ctx, |ui| {
                    egui::Frame::popup(ui.style()).show(ui, |ui| {
                        ui.heading(
                            "Drop a scenario (TOML), or an arm (URDF, with its STL meshes), to open it",
                        );
                    });
                });
        }
        if dropped.is_empty() {
            return;
        }
        #[cfg(not(target_arch = "wasm32"))]
        {
            let mut files = Vec::with_capacity(dropped.len());
            for f in dropped {
                let name = f.path().display().to_string();
                match f.bytes() {
                    Ok(b) => files.push((name, b.into())),
                    Err(e) => self.share.message = Some((format!("{name}: {e}"), true)),
                }
            }
            self.open_files(files);
        }
        #[cfg(target_arch = "wasm32")]
        {
            // The browser reads files asynchronously: they arrive together, as opened files do.
            let tx = self.share.sender();
            let ctx = ctx.clone();
            wasm_bindgen_futures::spawn_local(async move {
                let mut files = Vec::with_capacity(dropped.len());
                for f in dropped {
                    let name = f.path().display().to_string();
                    match f.bytes_async().await {
                        Ok(b) => files.push((name, b.into())),
                        Err(e) => {
                            tx.send(share::Outcome::Failed(format!("{name}: {e}"))).ok();
                        }
                    }
                }
                tx.send(share::Outcome::Files(files)).ok();
                ctx.request_repaint();
            });
        }
    }

    /// The preset the setup came from, loaded again (the default preset when none).
    pub fn reset_to_preset(&mut self) {
        let text = self
            .origin_preset
            .and_then(|i| brazo_sim::presets::PRESETS.get(i))
            .map(|p| p.1);
        let sc = match text {
            Some(t) => Scenario::from_toml_str(t),
            None => default_scenario(),
        };
        match sc {
            Ok(sc) => {
                self.load_scenario(sc);
                self.banner = None;
            }
            Err(e) => self.share.message = Some((e.to_string(), true)),
        }
    }

    /// Asks for a PNG of the window or of one view.
    pub fn request_png(&mut self, ctx: &egui::Context, part: share::PngPart) {
        let (rect, suffix) = match part {
            share::PngPart::Window => (ctx.content_rect(), "window".to_string()),
            share::PngPart::View(i) => (
                self.views
                    .rects
                    .get(i)
                    .copied()
                    .unwrap_or(egui::Rect::NOTHING),
                self.views
                    .names()
                    .get(i)
                    .copied()
                    .unwrap_or("view")
                    .to_string(),
            ),
        };
        let name = format!("{}_{suffix}.png", self.stem());
        self.share.request_png(part, rect, name);
        ctx.request_repaint();
    }

    /// Copies the run's link to the clipboard (and, in the browser, puts it in the address bar).
    pub fn copy_link(&mut self, ctx: &egui::Context) {
        #[cfg(target_arch = "wasm32")]
        let base = crate::browser::page_base();
        #[cfg(not(target_arch = "wasm32"))]
        let base = brazo_sim::link::DEFAULT_BASE.to_string();
        match self.link(&base) {
            Ok(link) => {
                self.share.message =
                    Some((format!("link copied ({} characters)", link.len()), false));
                #[cfg(target_arch = "wasm32")]
                if let Some((_, fragment)) = link.split_once('#') {
                    crate::browser::replace_hash(fragment);
                    self.last_hash = fragment.to_string();
                }
                ctx.copy_text(link);
            }
            Err(e) => self.share.message = Some((e, true)),
        }
    }

    /// Opens compare mode on `comparison` (its first run selected).
    ///
    /// # Errors
    /// A run that does not build; the current run is kept.
    pub fn open_comparison(
        &mut self,
        comparison: brazo_sim::compare::Comparison,
    ) -> Result<(), String> {
        let (main, state) = compare::CompareState::open(comparison)?;
        let (speed, at_end, running) = (self.runner.speed, self.runner.at_end, self.runner.running);
        self.runner = main;
        self.runner.speed = speed;
        self.runner.at_end = at_end;
        self.runner.running = running;
        for s in &mut self.compare.insert(state).others {
            s.runner.speed = speed;
            s.runner.at_end = at_end;
        }
        self.controls.preset = preset_index(self.runner.scenario());
        self.views.fit_all();
        Ok(())
    }

    /// Acts on a keyboard shortcut (the same as the buttons it names).
    pub fn apply_shortcut(&mut self, key: controls::Shortcut) {
        use controls::Shortcut;
        match key {
            Shortcut::PlayPause => controls::play_pause(&mut self.runner),
            Shortcut::Reset => match &mut self.compare {
                Some(c) => {
                    let running = self.runner.running;
                    c.reset_all(&mut self.runner);
                    self.runner.running = running;
                }
                None => self.runner.reset(),
            },
            Shortcut::Step => {
                self.runner.running = false;
                match &mut self.compare {
                    Some(c) => c.step_all(&mut self.runner, 0.01),
                    None => {
                        self.runner.step_for(0.01);
                    }
                }
            }
            Shortcut::Help => {
                if let Some(help) = self.tools.get_mut::<crate::tools::HelpUi>() {
                    help.open = !help.open;
                }
            }
        }
    }

    /// Loads what a Seeds item names: a preset, a comparison preset or the functions panel.
    pub fn load_seed_item(&mut self, load: brazo_sim::seeds::Load) {
        use brazo_sim::seeds::Load;
        let result = match load {
            Load::Scenario(name) => match brazo_sim::presets::preset(name)
                .ok_or_else(|| format!("preset {name} is missing"))
                .and_then(|t| Scenario::from_toml_str(t).map_err(|e| e.to_string()))
            {
                Ok(sc) => {
                    if self.load_scenario(sc) {
                        Ok(())
                    } else {
                        Err(self.runner.config_error.clone().unwrap_or_default())
                    }
                }
                Err(e) => Err(e),
            },
            Load::Compare(name) => brazo_sim::presets::preset(name)
                .ok_or_else(|| format!("comparison {name} is missing"))
                .and_then(compare::comparison_from_presets)
                .and_then(|c| self.open_comparison(c)),
            Load::Functions => {
                self.tools.open::<crate::functions_panel::FunctionsUi>();
                Ok(())
            }
            Load::Nothing => Ok(()),
        };
        if let Err(e) = result {
            self.runner.config_error = Some(e);
        }
    }

    /// Compare mode with the current run and a copy of it.
    pub fn start_comparing(&mut self) {
        if self.compare.is_some() {
            return;
        }
        let sc = self.runner.scenario().clone();
        let label = if sc.name.is_empty() {
            "run 1".to_string()
        } else {
            sc.name.clone()
        };
        let c = brazo_sim::compare::Comparison {
            title: "comparison".into(),
            description: None,
            runs: vec![
                brazo_sim::compare::CompareRun {
                    label: label.clone(),
                    scenario: sc.clone(),
                },
                brazo_sim::compare::CompareRun {
                    label: format!("{label} (copy)"),
                    scenario: sc,
                },
            ],
        };
        if let Err(e) = self.open_comparison(c) {
            self.runner.config_error = Some(e);
        }
    }
}

/// The scenario of a file's text: an arm's URDF ([`is_urdf`]) starts a first scenario on it
/// ([`Scenario::starter_for_urdf`]), given with the arm's file name; a scenario TOML reads its
/// own files (`[robot] urdf = "arm.urdf"`) beside it. What Open…, a drop and `brazo-app
/// --scenario FILE` read. `Err` says what is wrong, after the file's name.
///
/// # Errors
/// The file is neither a scenario nor an arm Brazo reads.
pub fn scenario_from_file(name: &str, text: &str) -> Result<(Scenario, Option<String>), String> {
    scenario_from_files(name, text, &[])
}

/// [`scenario_from_file`], an arm's URDF carrying in its first scenario (`[binary_files]`) the
/// STL meshes it names: those among `meshes` (files opened with it, matched by file name), else
/// those found on disk beside `name` ([`brazo_sim::urdf_mesh::gather`]).
///
/// # Errors
/// As [`scenario_from_file`].
pub fn scenario_from_files(
    name: &str,
    text: &str,
    meshes: &[share::NamedBytes],
) -> Result<(Scenario, Option<String>), String> {
    let path = std::path::Path::new(name);
    if is_urdf(path, text) {
        let file = path
            .file_name()
            .map_or_else(|| name.to_string(), |f| f.to_string_lossy().into_owned());
        let mut sc = Scenario::starter_for_urdf(&file, text).map_err(|e| format!("{name}: {e}"))?;
        let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
        sc.binary_files = brazo_sim::urdf_mesh::gather(text, meshes, dir);
        if !sc.binary_files.is_empty() {
            sc.read_files(None).map_err(|e| format!("{name}: {e}"))?;
        }
        return Ok((sc, Some(file)));
    }
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
    brazo_sim::load_in(text, dir)
        .map(|l| (l.scenario, None))
        .map_err(|e| format!("{name}: {e}"))
}

/// Whether an opened file is an arm's URDF rather than a scenario: its name says `.urdf`, or it
/// is XML whose root element is `<robot>` (a scenario is TOML).
fn is_urdf(path: &std::path::Path, text: &str) -> bool {
    let by_name = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("urdf"));
    // No TOML text starts with `<`.
    by_name || (text.trim_start().starts_with('<') && text.contains("<robot"))
}

/// Whether an opened file is an arm's mesh (by its extension: STL, which Brazo draws, or
/// COLLADA and OBJ, which it names as not drawn) rather than a scenario or a URDF.
fn is_mesh_file(name: &str) -> bool {
    std::path::Path::new(name).extension().is_some_and(|e| {
        ["stl", "dae", "obj"]
            .iter()
            .any(|m| e.eq_ignore_ascii_case(m))
    })
}

/// A file's bytes as text (a scenario and a URDF are both text).
fn file_text(bytes: &[u8]) -> Result<String, String> {
    String::from_utf8(bytes.to_vec())
        .map_err(|_| "not a text file (a scenario is TOML, an arm URDF)".to_string())
}
