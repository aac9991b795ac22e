//! The live region-of-attraction map: over initial `(q1, q2)` ∈ [−180°, 180°]² (or any two
//! joints' angles), each cell coloured by the settling time of the current law and gains (the
//! cells of `brazo sweep`, bit for bit, where they are run), diverged and not-settled starts
//! marked.
//!
//! It refines progressively on nested grids ([`brazo_sim::map`]: `2^k + 1` points per axis,
//! 5, 9, 17, … up to the resolution picked, 65 by default; each level computes only the points
//! the coarser ones lack). Past 17 × 17 it follows the basin by default: a point whose coarser
//! neighbours agree in class and in settling time within a tolerance is interpolated, drawn
//! dimmed and counted as such; "exact" runs every point. Its horizon is the scenario's duration
//! unless the panel sets another. It restarts when anything but the start's swept angles
//! changes (the initial velocities included), shows an estimate of the time left, can be
//! cancelled, and never holds up the frame: natively worker threads run the batch engine
//! ([`brazo_sim::batch`], lane groups of 8 starts); in the browser, which has no threads,
//! resumable scalar runs advance within each frame's time slice. Clicking a cell loads that
//! start into the main views.

mod draw;
mod gpu;
mod job;

use brazo_sim::map::{self, points_per_axis, Refinement};
use brazo_sim::sweep::{Axes, SweepCell};
use brazo_sim::Scenario;
use egui::{Color32, Rect, Sense, Ui};
use web_time::{Duration, Instant};

use draw::{axes_ui, diverged_marks, legend, map_axes, paint_cells, pick_ui, start_marker};
pub use draw::{dimmed, settling_colour, DIVERGED, NOT_SETTLED};
pub use job::{remote_task, WORKERS_BATCH};
use job::{Job, MapSpec};

/// How the map is computed: the panel's choices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapSettings {
    /// The finest level: `2^level + 1` points per axis ([`map::LEVELS`]).
    pub level: u32,
    /// Each start's run time (s); `None`: the scenario's duration.
    pub horizon_s: Option<f64>,
    /// Follow the basin past 17 × 17 (else run every point).
    pub basin: bool,
    /// The basin rule's tolerance on settling times (s); `None`: 2 % of the horizon.
    pub tolerance_s: Option<f64>,
    /// Run the map's points on the GPU (natively, where an adapter offers compute and the
    /// scenario has a GPU form; else the map says why and runs on the CPU).
    pub gpu: bool,
}

impl Default for MapSettings {
    fn default() -> Self {
        Self {
            level: map::DEFAULT_LEVEL,
            horizon_s: None,
            basin: true,
            tolerance_s: None,
            gpu: false,
        }
    }
}

impl MapSettings {
    /// Every point run, at the default resolution and horizon.
    pub fn exact() -> Self {
        Self {
            basin: false,
            ..Self::default()
        }
    }

    /// The map of `scenario` these settings ask for, on `axes`.
    fn spec(&self, scenario: &Scenario, axes: Axes) -> MapSpec {
        let mut base = scenario.clone();
        let horizon = self.horizon_s.unwrap_or(scenario.duration_s);
        base.duration_s = horizon;
        let refinement = if self.basin {
            Refinement::Basin {
                tolerance_s: self.tolerance_s.unwrap_or(0.02 * horizon),
            }
        } else {
            Refinement::Exact
        };
        MapSpec {
            base,
            axes,
            finest: self.level.clamp(*map::LEVELS.start(), *map::LEVELS.end()),
            refinement,
            gpu: self.gpu,
        }
    }
}

/// The map window's state.
#[derive(Default)]
pub struct RoaUi {
    pub open: bool,
    job: Option<Job>,
    /// What the job was started for ([`MapSpec::signature`]).
    for_spec: Option<MapSpec>,
    /// The joints along the map's axes (the first two unless the user picks others; an arm of
    /// more than two joints offers the choice).
    pub axes: Axes,
    /// Resolution, horizon and refinement.
    pub settings: MapSettings,
    /// Interpolated cells drawn dimmed (else in their interpolated colour, like the others).
    pub mark_interpolated: bool,
    /// Why there is no map (fewer than two joints).
    pub note: Option<String>,
    /// Where the map was drawn last (tests click in it).
    pub map_rect: Option<Rect>,
    /// The map's pixels on the GPU.
    texture: Option<egui::TextureHandle>,
    /// Counts the jobs started: with the points done and the background colour, what the
    /// texture and `shown_cells` were made from (they are remade only when it changes).
    generation: u64,
    shown: Option<(u64, usize, Color32, bool)>,
    /// The cells the texture shows, and their largest settling time.
    shown_cells: Vec<Option<SweepCell>>,
    shown_t_max: f64,
    /// How many times the texture was made (tests).
    remakes: u64,
    /// The longest time one [`Self::poll`] spent in the job since it started: on wasm, a
    /// frame's slice of the map (at most its budget, plus the end of the run in hand).
    pub(crate) longest_slice: Duration,
}

/// What the window asks of the app.
pub enum RoaAction {
    /// Load this start into the main views.
    Start(Scenario),
}

impl RoaUi {
    /// Starts (or restarts) the map when the scenario's physics or the map's settings
    /// changed; works a time slice on wasm. Returns whether the map is still computing (the
    /// app repaints then).
    pub fn poll(&mut self, scenario: &Scenario, budget: Duration) -> bool {
        if !self.open {
            return false;
        }
        if scenario.dof() < 2 {
            self.job = None;
            self.note = Some("the map needs at least two joints".into());
            return false;
        }
        self.note = None;
        if self.axes.check(scenario.dof()).is_err() {
            // An arm of fewer joints than the axes chosen (another robot was loaded).
            self.axes = Axes::default();
        }
        let spec = self.settings.spec(scenario, self.axes);
        let sig = spec.signature();
        if self.for_spec.as_ref() != Some(&sig) {
            self.job = Some(Job::new(spec));
            self.for_spec = Some(sig);
            self.generation += 1;
            self.longest_slice = Duration::ZERO;
        }
        match &mut self.job {
            Some(job) => {
                let start = Instant::now();
                job.poll(budget);
                self.longest_slice = self.longest_slice.max(start.elapsed());
                !job.is_finished() && !job.cancelled
            }
            None => false,
        }
    }

    /// Stops the map where it is (its known cells stay shown).
    pub fn cancel(&mut self) {
        if let Some(job) = &mut self.job {
            job.cancel();
        }
    }

    /// Whether the map was cancelled before it finished.
    pub fn cancelled(&self) -> bool {
        self.job.as_ref().is_some_and(|j| j.cancelled)
    }

    /// Computes the map anew (after a cancel).
    pub fn restart(&mut self) {
        self.for_spec = None;
    }

    /// Share of the cells known, run or interpolated (0–1).
    pub fn progress(&self) -> f64 {
        self.job
            .as_ref()
            .map_or(0.0, |j| j.done() as f64 / j.total().max(1) as f64)
    }

    /// The cells run and the cells interpolated so far.
    pub fn counts(&self) -> (usize, usize) {
        self.job
            .as_ref()
            .map_or((0, 0), |j| (j.computed(), j.interpolated_count()))
    }

    /// What computes the map (or computed it).
    pub fn engine(&self) -> Option<String> {
        self.job.as_ref().map(|j| j.engine.clone())
    }

    /// Seconds left, estimated.
    pub fn eta_s(&self) -> Option<f64> {
        self.job.as_ref().and_then(Job::eta_s)
    }

    /// The known cells (finest grid, row-major in the first axis).
    pub fn cells(&self) -> Vec<Option<SweepCell>> {
        self.job.as_ref().map_or_else(Vec::new, Job::cells)
    }

    /// Which cells were interpolated (finest grid).
    pub fn interpolated(&self) -> Vec<bool> {
        self.job
            .as_ref()
            .map_or_else(Vec::new, |j| j.interpolated().to_vec())
    }

    /// Points per axis of the map being shown.
    pub fn points_per_axis(&self) -> usize {
        self.job
            .as_ref()
            .map_or(points_per_axis(self.settings.level), |j| j.spec.n())
    }
}

/// The map window.
pub fn roa_window(ctx: &egui::Context, roa: &mut RoaUi, scenario: &Scenario) -> Option<RoaAction> {
    let mut open = roa.open;
    let mut action = None;
    egui::Window::new("Region of attraction")
        .open(&mut open)
        .default_size([470.0, 640.0])
        .show(ctx, |ui| action = roa_ui(ui, roa, scenario));
    roa.open = open;
    action
}

fn roa_ui(ui: &mut Ui, roa: &mut RoaUi, scenario: &Scenario) -> Option<RoaAction> {
    if let Some(note) = &roa.note {
        ui.label(note);
        return None;
    }
    if scenario.dof() > 2 {
        axes_ui(ui, &mut roa.axes, scenario.dof());
    }
    settings_ui(
        ui,
        &mut roa.settings,
        &mut roa.mark_interpolated,
        scenario.duration_s,
    );
    progress_ui(ui, roa);
    let axes = roa.axes;
    let Some(job) = &roa.job else {
        ui.label("starting…");
        return None;
    };
    let n = job.spec.n();
    let done = job.done().min(job.total());
    let level = job.complete_level();
    let finest = job.spec.finest;
    let basin = matches!(job.spec.refinement, Refinement::Basin { .. });
    // The cells, their colour scale and the texture are remade only when more points are
    // done (or a new job or theme began): a finished map costs no copy and no upload a frame.
    // `done` was read before the cells: they hold at least that many, and a later point
    // changes `done` again.
    let background = ui.visuals().extreme_bg_color;
    let mark = roa.mark_interpolated && basin;
    let key = (roa.generation, done, background, mark);
    let remake = roa.shown != Some(key) || roa.texture.is_none();
    if remake {
        roa.shown_cells = roa.cells();
        // The colour scale spans the settling times found so far.
        roa.shown_t_max = roa
            .shown_cells
            .iter()
            .flatten()
            .filter_map(|c| c.settling_s)
            .fold(0.0_f64, f64::max);
        roa.shown = Some(key);
        roa.remakes += 1;
    }
    let cells = std::mem::take(&mut roa.shown_cells);
    let interpolated = roa.interpolated();
    let t_max = roa.shown_t_max;
    legend(ui, t_max, mark);
    let margin = egui::vec2(38.0, 16.0);
    let side = (ui.available_width() - margin.x)
        .min(ui.available_height() - margin.y - 4.0)
        .max(120.0);
    let (outer, painter) =
        ui.allocate_painter(egui::vec2(side + margin.x, side + margin.y), Sense::hover());
    let rect = Rect::from_min_size(
        outer.rect.min + egui::vec2(margin.x, 0.0),
        egui::vec2(side, side),
    );
    let resp = ui.interact(rect, outer.id.with("map"), Sense::click());
    roa.map_rect = Some(rect);
    painter.rect_filled(rect, 0.0, background);
    // Each known point paints the block of the finest grid up to its coarser neighbours:
    // a point of the finest complete level k covers 2^(finest-k) cells.
    let block = level.map_or(1, |k| 1 << (finest - k));
    let cell_w = rect.width() / n as f32;
    let to_screen = |i: usize, j: usize| {
        // q1 to the right, q2 up.
        egui::pos2(
            rect.left() + (i as f32 + 0.5) * cell_w,
            rect.bottom() - (j as f32 + 0.5) * cell_w,
        )
    };
    let colour = |c: &SweepCell, guessed: bool| {
        let c0 = match (c.settling_s, c.diverged) {
            (Some(t), _) => settling_colour(t, t_max),
            (None, true) => DIVERGED,
            (None, false) => NOT_SETTLED,
        };
        if guessed && mark {
            dimmed(c0, background)
        } else {
            c0
        }
    };
    // One pixel per finest-grid cell, drawn as a single texture (nearest filtering): the shown
    // level's blocks first, then the finer level's points known so far.
    if remake {
        let mut image = egui::ColorImage::filled([n, n], background);
        paint_cells(&mut image, &cells, &interpolated, n, block, colour);
        upload(&mut roa.texture, ui.ctx(), image);
    }
    let texture = roa.texture.as_ref().expect("made above");
    painter.image(
        texture.id(),
        rect,
        Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
        Color32::WHITE,
    );
    if (block as f32) * cell_w >= 4.0 && n <= 129 {
        diverged_marks(&painter, &cells, n, block, to_screen, cell_w);
    }
    start_marker(&painter, rect, cell_w, n, scenario, axes);
    map_axes(&painter, rect, ui.visuals().text_color(), axes);
    let action = pick_ui(
        &resp,
        rect,
        n,
        block,
        (&cells, &interpolated),
        scenario,
        axes,
    );
    roa.shown_cells = cells;
    action
}

/// The map's image into its texture (made on the first call).
fn upload(texture: &mut Option<egui::TextureHandle>, ctx: &egui::Context, image: egui::ColorImage) {
    match texture {
        Some(t) => t.set(image, egui::TextureOptions::NEAREST),
        None => *texture = Some(ctx.load_texture("roa-map", image, egui::TextureOptions::NEAREST)),
    }
}

/// Resolution, horizon and refinement.
fn settings_ui(ui: &mut Ui, s: &mut MapSettings, mark: &mut bool, scenario_s: f64) {
    ui.horizontal_wrapped(|ui| {
        ui.label("Grid");
        let n = points_per_axis(s.level);
        egui::ComboBox::from_id_salt("roa-grid")
            .selected_text(format!("{n} × {n}"))
            .width(84.0)
            .show_ui(ui, |ui| {
                for k in map::LEVELS {
                    let n = points_per_axis(k);
                    ui.selectable_value(&mut s.level, k, format!("{n} × {n}"));
                }
            })
            .response
            .on_hover_text("points per axis of the finest grid");
        ui.label("horizon");
        let mut horizon = s.horizon_s.unwrap_or(scenario_s);
        let r = ui
            .add(
                egui::DragValue::new(&mut horizon)
                    .range(0.01..=3600.0)
                    .speed(0.1)
                    .suffix(" s"),
            )
            .on_hover_text("how long each start runs (default: the scenario's duration)");
        if r.changed() {
            s.horizon_s = Some(horizon);
        }
        if s.horizon_s.is_some()
            && ui
                .small_button("scenario's")
                .on_hover_text(format!("back to the scenario's duration, {scenario_s} s"))
                .clicked()
        {
            s.horizon_s = None;
        }
    });
    ui.horizontal_wrapped(|ui| {
        ui.label("Refine:");
        ui.radio_value(&mut s.basin, true, "following the basin")
            .on_hover_text(
                "past 17 × 17, run only the points whose coarser neighbours differ in class or \
                 in settling time by more than the tolerance; interpolate (and dim) the others",
            );
        ui.radio_value(&mut s.basin, false, "exact")
            .on_hover_text("run every point");

        if s.basin {
            let horizon = s.horizon_s.unwrap_or(scenario_s);
            let mut tol = s.tolerance_s.unwrap_or(0.02 * horizon);
            ui.label("tolerance");
            if ui
                .add(
                    egui::DragValue::new(&mut tol)
                        .range(0.0..=horizon.max(0.0))
                        .speed(0.01)
                        .suffix(" s"),
                )
                .on_hover_text(
                    "settling times this close count as the same (default: 2 % of the horizon)",
                )
                .changed()
            {
                s.tolerance_s = Some(tol);
            }
            ui.checkbox(mark, "mark interpolated")
                .on_hover_text("draw the cells not run dimmed");
        }
    });
    ui.horizontal_wrapped(|ui| {
        ui.label("Run on:");
        ui.radio_value(&mut s.gpu, false, "CPU")
            .on_hover_text("the batch engine's SIMD lanes (the scalar engine's cells bit for bit)");
        ui.radio_value(&mut s.gpu, true, "GPU").on_hover_text(
            "one start a GPU thread, in f32 (the CPU's classes, settling times within 1 %; \
             WebGPU in a browser); where there is no adapter with compute or the scenario \
             has no GPU form, the map says why and runs on the CPU",
        );
    });
}

/// The status line, the progress bar with the time left, and cancel / compute again.
fn progress_ui(ui: &mut Ui, roa: &mut RoaUi) {
    let Some(job) = &roa.job else { return };
    status_ui(ui, job);
    let (total, done) = (job.total(), job.done().min(job.total()));
    let running = !job.is_finished() && !job.cancelled;
    let eta = job.eta_s();
    let cancelled = job.cancelled;
    let mut cancel = false;
    let mut again = false;
    ui.horizontal(|ui| {
        let text = match (running, eta) {
            (true, Some(s)) => format!("about {} left", duration_text(s)),
            (true, None) => "estimating…".into(),
            (false, _) => String::new(),
        };
        let button = if running || cancelled { 130.0 } else { 0.0 };
        let width = (ui.available_width() - button).max(60.0);
        ui.add(
            egui::ProgressBar::new(done as f32 / total.max(1) as f32)
                .desired_width(width)
                .desired_height(14.0)
                .text(text),
        );
        if running {
            cancel = ui
                .button("Cancel")
                .on_hover_text("stop here; the cells known stay")
                .clicked();
        } else if cancelled {
            again = ui.button("Compute again").clicked();
        }
    });
    if cancel {
        roa.cancel();
    }
    if again {
        roa.restart();
    }
}

/// `s` seconds as "12 s", "3 min 20 s" or "2 h 5 min".
fn duration_text(s: f64) -> String {
    let s = s.max(0.0).round() as u64;
    if s < 60 {
        format!("{s} s")
    } else if s < 3600 {
        format!("{} min {} s", s / 60, s % 60)
    } else {
        format!("{} h {} min", s / 3600, (s % 3600) / 60)
    }
}

/// The map's status line: how far it is, on which grid, how many cells were run and
/// interpolated, how long it took, on which engine.
fn status_ui(ui: &mut Ui, job: &Job) {
    let (total, done) = (job.total(), job.done().min(job.total()));
    let grid = job.complete_level().map_or("—".to_string(), |k| {
        let n = points_per_axis(k);
        format!("{n} × {n}")
    });
    let split = if job.interpolated_count() > 0 {
        format!(
            ": {} run, {} interpolated",
            job.computed(),
            job.interpolated_count()
        )
    } else {
        String::new()
    };
    ui.horizontal_wrapped(|ui| {
        match (job.finished_at, job.cancelled) {
            (Some(t), _) => ui.label(format!(
                "{total} cells{split}, in {:.1} s ({})",
                t.as_secs_f64(),
                job.engine
            )),
            (None, true) => ui.label(format!(
                "cancelled at {done} of {total} cells{split}, grid {grid} shown"
            )),
            (None, false) => ui.label(format!(
                "computing: {done} of {total} cells ({:.0} %){split}, grid {grid} shown, {:.1} s ({})",
                100.0 * done as f64 / total.max(1) as f64,
                job.started.elapsed().as_secs_f64(),
                job.engine
            )),
        };
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use brazo_sim::map::angle_deg;
    use brazo_sim::sweep::point_scenario;

    /// The map of `seed000_ic_sweep_ctrl23` shortened to `duration_s`, computed to the end.
    fn finished_map(duration_s: f64) -> (Scenario, RoaUi) {
        let text = brazo_sim::presets::preset("seed000_ic_sweep_ctrl23").expect("preset");
        let mut sc = Scenario::from_toml_str(text).expect("parses");
        sc.duration_s = duration_s;
        let mut roa = RoaUi {
            open: true,
            settings: MapSettings::exact(),
            ..RoaUi::default()
        };
        finish(&mut roa, &sc, 120);
        (sc, roa)
    }

    #[test]
    fn a_finished_map_is_not_remade_each_frame() {
        let (sc, mut roa) = finished_map(0.2);
        let ctx = egui::Context::default();
        let frame = |roa: &mut RoaUi, sc: &Scenario| {
            let mut out = ctx.run_ui(egui::RawInput::default(), |ui| {
                roa_window(ui.ctx(), roa, sc);
            });
            out.textures_delta.clear();
        };
        for _ in 0..3 {
            frame(&mut roa, &sc);
        }
        let made = roa.remakes;
        assert!(made >= 1, "the map was never drawn");
        for _ in 0..5 {
            frame(&mut roa, &sc);
        }
        assert_eq!(roa.remakes, made, "a finished map was remade");
        // A new job draws anew.
        let mut retuned = sc.clone();
        retuned.controller.set("alpha", vec![0.6, 0.6]);
        roa.poll(&retuned, Duration::from_millis(1));
        frame(&mut roa, &retuned);
        assert!(roa.remakes > made, "the new job's map was not drawn");
    }

    #[test]
    fn the_map_equals_brazo_sweep_and_restarts_on_a_gain_change() {
        let (sc, mut roa) = finished_map(0.3);
        let cells = roa.cells();
        let n = roa.points_per_axis();
        // Spot checks against the scalar engine, cell for cell.
        for &(i, j) in &[(0, 0), (n / 2, n / 2), (5, 40), (63, 1), (17, 33)] {
            let want = brazo_sim::sweep::run_point(&sc, angle_deg(i, n), angle_deg(j, n));
            assert_eq!(cells[i * n + j].as_ref(), Some(&want), "cell ({i}, {j})");
        }
        // The initial state is not part of the map: moving it keeps the map.
        let moved = point_scenario(&sc, 10.0, 20.0);
        assert!(!roa.poll(&moved, Duration::from_millis(1)));
        assert!((roa.progress() - 1.0).abs() < 1e-12);
        // A gain change restarts it.
        let mut retuned = sc.clone();
        retuned.controller.set("alpha", vec![0.6, 0.6]);
        assert!(roa.poll(&retuned, Duration::from_millis(1)));
        assert!(roa.progress() < 1.0);
    }

    #[test]
    fn an_initial_velocity_edit_restarts_the_map() {
        let (sc, mut roa) = finished_map(0.3);
        // Every cell starts with the scenario's initial velocities: a new one is a new map.
        let mut pushed = sc.clone();
        pushed.set_initial_dq(vec![0.5, 0.0]);
        assert!(roa.poll(&pushed, Duration::from_millis(1)));
        assert!(roa.progress() < 1.0);
    }

    /// On a three-joint arm the map sweeps the joints picked: its cells are `brazo sweep
    /// --joints 1,3`'s (the scalar engine, spot checks), the joint left out starts where the
    /// scenario starts it (moving it restarts the map, moving a swept one does not), and
    /// picking other joints restarts it.
    #[test]
    fn the_map_sweeps_the_joints_picked() {
        let text = brazo_sim::presets::preset("seed003_table2_tau_b").expect("preset");
        let mut sc = Scenario::from_toml_str(text).expect("parses");
        sc.duration_s = 0.2;
        let mut roa = RoaUi {
            open: true,
            axes: Axes(0, 2),
            settings: MapSettings::exact(),
            ..RoaUi::default()
        };
        finish(&mut roa, &sc, 300);
        let cells = roa.cells();
        let n = roa.points_per_axis();
        for &(i, j) in &[(0, 0), (n / 2, n / 2), (5, 40), (63, 1), (17, 33)] {
            let want =
                brazo_sim::sweep::run_point_on(&sc, Axes(0, 2), angle_deg(i, n), angle_deg(j, n));
            assert_eq!(cells[i * n + j].as_ref(), Some(&want), "cell ({i}, {j})");
        }
        let mut q: Vec<f64> = sc.initial_q_rad().iter().map(|v| v.to_degrees()).collect();
        q[0] += 10.0;
        q[2] -= 20.0;
        let mut swept = sc.clone();
        swept.set_initial_q_deg(q.clone());
        assert!(
            !roa.poll(&swept, Duration::from_millis(1)),
            "moving a swept joint restarted it"
        );
        q[1] += 5.0;
        let mut other = sc.clone();
        other.set_initial_q_deg(q);
        assert!(
            roa.poll(&other, Duration::from_millis(1)),
            "joint 2's start is the map's too"
        );
        roa.axes = Axes(1, 2);
        let before = roa.generation;
        roa.poll(&other, Duration::from_millis(1));
        assert_eq!(roa.generation, before + 1, "new axes, a new map");
    }

    /// `roa` polled until its map is finished (or `limit_s` passes).
    fn finish(roa: &mut RoaUi, sc: &Scenario, limit_s: u64) {
        let deadline = Instant::now() + Duration::from_secs(limit_s);
        while roa.poll(sc, Duration::from_millis(20)) {
            assert!(Instant::now() < deadline, "the map did not finish");
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    /// The basin rule (the default): every cell is known once, run or interpolated; the
    /// cells run are `brazo sweep`'s bit for bit; fewer are run than the exact map runs; the
    /// classes are the exact map's on all but a few cells, and an interpolated settling time
    /// is within the tolerance of the exact one.
    #[test]
    fn the_basin_rule_runs_fewer_points_for_the_same_basin() {
        let text = brazo_sim::presets::preset("seed000_ic_sweep_sliding").expect("preset");
        let sc = Scenario::from_toml_str(text).expect("parses");
        let settings = MapSettings {
            level: 5,
            horizon_s: Some(3.0),
            ..MapSettings::default()
        };
        let mut basin = RoaUi {
            open: true,
            settings,
            ..RoaUi::default()
        };
        finish(&mut basin, &sc, 300);
        let mut exact = RoaUi {
            open: true,
            settings: MapSettings {
                basin: false,
                ..settings
            },
            ..RoaUi::default()
        };
        finish(&mut exact, &sc, 300);
        let (run, guessed) = basin.counts();
        assert_eq!(run + guessed, 33 * 33);
        assert_eq!(exact.counts(), (33 * 33, 0));
        assert!(
            guessed > 0 && run < 33 * 33,
            "{run} run, {guessed} interpolated"
        );
        let flags = basin.interpolated();
        assert_eq!(flags.iter().filter(|&&f| f).count(), guessed);
        let (b, e) = (basin.cells(), exact.cells());
        let mut short = sc.clone();
        short.duration_s = 3.0;
        let mut differ = 0;
        for (k, ((b, e), &f)) in b.iter().zip(&e).zip(&flags).enumerate() {
            let (b, e) = (b.as_ref().expect("known"), e.as_ref().expect("known"));
            if !f {
                assert_eq!(b, e, "cell {k} was run: it is the exact map's");
            } else if map::Class::of(b) != map::Class::of(e) {
                differ += 1;
            } else if let (Some(tb), Some(te)) = (b.settling_s, e.settling_s) {
                assert!((tb - te).abs() <= 0.06 + 1e-9, "cell {k}: {tb} vs {te}");
            }
        }
        assert!(
            differ * 100 <= 33 * 33 * 3,
            "{differ} cells of another class"
        );
        let n = 33;
        let (i, j) = (16, 16);
        let want = brazo_sim::sweep::run_point(&short, angle_deg(i, n), angle_deg(j, n));
        assert_eq!(b[i * n + j].as_ref(), Some(&want), "the centre, run");
        eprintln!("basin: {run} run, {guessed} interpolated, {differ} of another class");
    }

    /// Asked to, the map runs on the GPU (lavapipe here) and names it; its cells are in the
    /// CPU map's classes (f32 trajectories, not bit for bit).
    #[test]
    fn the_map_runs_on_the_gpu_where_asked() {
        let sc = brazo_sim::Scenario::from_toml_str(
            brazo_sim::presets::preset("seed000_ic_sweep_sliding").unwrap(),
        )
        .unwrap();
        let mut cells = Vec::new();
        for gpu in [false, true] {
            let mut roa = RoaUi {
                open: true,
                settings: MapSettings {
                    level: 3,
                    horizon_s: Some(4.0),
                    basin: false,
                    tolerance_s: None,
                    gpu,
                },
                ..RoaUi::default()
            };
            finish(&mut roa, &sc, 120);
            let engine = roa.engine().unwrap_or_default();
            assert_eq!(engine.starts_with("GPU, "), gpu, "{engine}");
            cells.push(roa.cells());
        }
        let class = |c: &Option<SweepCell>| c.as_ref().map(brazo_sim::map::Class::of);
        let same = cells[0]
            .iter()
            .zip(&cells[1])
            .filter(|(a, b)| class(a) == class(b))
            .count();
        assert_eq!(same, 81, "cells of another class on the GPU");
        let settled = cells[0].iter().flatten().filter(|c| c.settled).count();
        assert!(
            settled > 0 && settled < 81,
            "a map of one class proves little: {settled}"
        );
    }

    /// Cancel stops the map where it is (its cells stay, the window stops asking for frames);
    /// "Compute again" starts it anew; a new resolution or horizon is a new map.
    #[test]
    fn the_map_cancels_restarts_and_takes_its_resolution_and_horizon() {
        let text = brazo_sim::presets::preset("seed000_ic_sweep_ctrl23").expect("preset");
        let sc = Scenario::from_toml_str(text).expect("parses");
        let mut roa = RoaUi {
            open: true,
            ..RoaUi::default()
        };
        assert!(roa.poll(&sc, Duration::from_millis(5)));
        roa.cancel();
        assert!(roa.cancelled());
        let at = roa.progress();
        assert!(
            !roa.poll(&sc, Duration::from_millis(5)),
            "a cancelled map computes on"
        );
        std::thread::sleep(Duration::from_millis(50));
        assert!(roa.progress() <= at + 0.05, "the workers went on");
        roa.restart();
        assert!(roa.poll(&sc, Duration::from_millis(5)));
        assert!(!roa.cancelled());
        // 9 × 9 at a horizon of 0.2 s: the scalar engine's cells, for that horizon.
        roa.settings = MapSettings {
            level: 3,
            horizon_s: Some(0.2),
            basin: false,
            tolerance_s: None,
            gpu: false,
        };
        let generation = roa.generation;
        finish(&mut roa, &sc, 120);
        assert_eq!(roa.generation, generation + 1);
        assert_eq!(roa.points_per_axis(), 9);
        let mut short = sc.clone();
        short.duration_s = 0.2;
        let cells = roa.cells();
        assert_eq!(cells.len(), 81);
        for (i, j) in [(0, 0), (4, 4), (8, 3)] {
            let want = brazo_sim::sweep::run_point(&short, angle_deg(i, 9), angle_deg(j, 9));
            assert_eq!(cells[i * 9 + j].as_ref(), Some(&want), "cell ({i}, {j})");
        }
        assert!(roa.eta_s().is_none(), "a finished map has no time left");
    }
}
