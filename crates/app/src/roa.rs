//! The live region-of-attraction map: over initial `(q1, q2)` ∈ [−180°, 180°]², each cell
//! coloured by the settling time of the current law and gains (the cells of `brazo sweep`,
//! bit for bit), diverged and not-settled starts marked.
//!
//! It refines progressively on nested grids (`2^k + 1` points per axis: 5, 9, 17, 33, 65;
//! each level computes only the points the coarser ones lack), restarts when anything but
//! the start's `(q1, q2)` changes (the initial velocities included), and never holds up the frame: natively worker threads run the
//! batch engine ([`brazo_sim::batch`], lane groups of 8 starts); in the browser, which has no
//! threads, resumable scalar runs advance within each frame's time slice. Clicking a cell
//! loads that start into the main views.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

use brazo_sim::sweep::{point_scenario_on, Axes, SweepCell};
use brazo_sim::{Scenario, Session};
use egui::{Color32, Rect, Sense, Ui};
use web_time::{Duration, Instant};

use crate::jobs::{Jobs, Work};

/// Finest grid: `2^LEVELS + 1` points per axis.
pub const LEVELS: u32 = 6;
/// Coarsest grid shown: `2^FIRST_LEVEL + 1` points per axis.
pub const FIRST_LEVEL: u32 = 2;

/// Points per axis of level `k`.
pub fn points_per_axis(k: u32) -> usize {
    (1 << k) + 1
}

/// Index on the finest axis of point `i` of level `k`.
fn fine_index(k: u32, i: usize) -> usize {
    i << (LEVELS - k)
}

/// Angle (degrees) of index `i` on the finest axis.
pub fn angle_deg(i: usize) -> f64 {
    let n = points_per_axis(LEVELS);
    -180.0 + 360.0 * i as f64 / (n - 1) as f64
}

/// The finest-grid indices `(i, j)` (`q1 = angle(i)`, `q2 = angle(j)`) that level `k` adds to
/// the coarser levels, in row-major order.
pub fn new_points(k: u32) -> Vec<(usize, usize)> {
    let n = points_per_axis(k);
    let mut out = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let coarser = k > FIRST_LEVEL && i % 2 == 0 && j % 2 == 0;
            if !coarser {
                out.push((fine_index(k, i), fine_index(k, j)));
            }
        }
    }
    out
}

/// What the map's computation depends on: the scenario with the two swept initial angles
/// set aside (every cell sets them), but every other part of the start — the initial
/// velocities, the third joint's angle — kept, since each cell starts from them.
fn signature(sc: &Scenario, axes: Axes) -> Scenario {
    let mut s = point_scenario_on(sc, axes, 0.0, 0.0);
    s.name = String::new();
    s.description = None;
    s
}

/// Starts per task: whole lane groups of the batch engine.
const TASK: usize = 2 * brazo_sim::batch::LANES;

/// The background computation of one map ([`crate::jobs`]).
struct Job {
    jobs: Jobs<MapWork>,
    started: Instant,
    finished_at: Option<Duration>,
    engine: &'static str,
}

/// A map's work: the starts in computing order (level by level, coarse first), `TASK` of them
/// a task, and the cells they give.
struct MapWork {
    base: Scenario,
    /// The joints the map's axes are.
    axes: Axes,
    order: Vec<(usize, usize)>,
    /// Cells on the finest grid (row-major in `q1`), `None` until computed.
    cells: Mutex<Vec<Option<SweepCell>>>,
    done: AtomicUsize,
    /// The batch engine for the base scenario, natively where it applies.
    batch: Option<brazo_sim::batch::Batch>,
}

/// A task begun on the frame's thread: its next start and that start's run, if begun.
struct MapTask {
    task: usize,
    next: usize,
    run: Option<Session>,
}

impl MapWork {
    fn store(&self, at: (usize, usize), cell: SweepCell) {
        let n = points_per_axis(LEVELS);
        self.cells
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)[at.0 * n + at.1] = Some(cell);
        self.done.fetch_add(1, Ordering::Relaxed);
    }

    /// The starts of task `t`.
    fn task(&self, t: usize) -> &[(usize, usize)] {
        &self.order[t * TASK..((t + 1) * TASK).min(self.order.len())]
    }
}

impl Work for MapWork {
    type Partial = MapTask;

    fn tasks(&self) -> usize {
        self.order.len().div_ceil(TASK)
    }

    /// Natively: the batch engine on the task's lane groups (the scalar one where it does
    /// not apply).
    fn run(&self, t: usize, cancel: &AtomicBool) -> bool {
        let task = self.task(t);
        let points: Vec<(f64, f64)> = task
            .iter()
            .map(|&(i, j)| (angle_deg(i), angle_deg(j)))
            .collect();
        let result = match &self.batch {
            Some(b) => brazo_sim::sweep::run_points_on(b, &self.base, self.axes, &points),
            None => points
                .iter()
                .map(|&(a, b)| brazo_sim::sweep::run_point_on(&self.base, self.axes, a, b))
                .collect(),
        };
        if cancel.load(Ordering::Relaxed) {
            return false;
        }
        for (&at, cell) in task.iter().zip(result) {
            self.store(at, cell);
        }
        true
    }

    fn begin(&self, t: usize) -> Option<MapTask> {
        Some(MapTask {
            task: t,
            next: 0,
            run: None,
        })
    }

    /// In the browser: the task's starts one after the other, each a resumable scalar run.
    fn advance(&self, m: &mut MapTask, deadline: Instant, cancel: &AtomicBool) -> bool {
        let task = self.task(m.task);
        while Instant::now() < deadline && !cancel.load(Ordering::Relaxed) {
            let Some(&(i, j)) = task.get(m.next) else {
                return true;
            };
            let (a, b) = (angle_deg(i), angle_deg(j));
            let session = match &mut m.run {
                Some(s) => s,
                None => match Session::new(&point_scenario_on(&self.base, self.axes, a, b)) {
                    Ok(s) => m.run.insert(s),
                    Err(_) => {
                        self.store((i, j), failed(a, b));
                        m.next += 1;
                        continue;
                    }
                },
            };
            let mut failed_run = false;
            while !session.finished() && Instant::now() < deadline {
                if session.step_many(256.min(session.steps_left())).is_err() {
                    failed_run = true;
                    break;
                }
            }
            if failed_run || session.finished() {
                let cell = if failed_run {
                    failed(a, b)
                } else {
                    let m = session.finish().ok().map(|_| session.metrics());
                    SweepCell::from_report(a, b, m.as_ref())
                };
                self.store((i, j), cell);
                m.run = None;
                m.next += 1;
            }
        }
        m.next >= task.len()
    }
}

impl Job {
    fn new(base: Scenario, axes: Axes) -> Self {
        let order: Vec<(usize, usize)> = (FIRST_LEVEL..=LEVELS).flat_map(new_points).collect();
        let n = points_per_axis(LEVELS);
        // The batch engine runs on worker threads; the browser's slices run scalar sessions.
        let batch = if cfg!(target_arch = "wasm32") {
            None
        } else {
            brazo_sim::sweep::batch_for(&base).ok()
        };
        let batched = batch.is_some();
        let work = MapWork {
            base,
            axes,
            order,
            cells: Mutex::new(vec![None; n * n]),
            done: AtomicUsize::new(0),
            batch,
        };
        let jobs = Jobs::start(work, "brazo-roa");
        let engine = match (jobs.threaded(), batched) {
            (true, true) => "batch engine, worker threads",
            (true, false) => "scalar engine, worker threads",
            (false, _) => "scalar engine, time slices",
        };
        Self {
            started: jobs.started,
            jobs,
            finished_at: None,
            engine,
        }
    }

    /// Called every frame: in the browser (or without threads) works within `budget`.
    fn poll(&mut self, budget: Duration) {
        if self.is_finished() {
            if self.finished_at.is_none() {
                self.finished_at = Some(self.started.elapsed());
            }
            return;
        }
        self.jobs.poll(budget);
    }

    /// The starts computed.
    fn done(&self) -> usize {
        self.jobs.work.done.load(Ordering::Relaxed)
    }

    /// The starts in all.
    fn total(&self) -> usize {
        self.jobs.work.order.len()
    }

    fn is_finished(&self) -> bool {
        self.done() >= self.total()
    }

    /// The finest level whose points are all computed, if any.
    fn complete_level(&self) -> Option<u32> {
        let done = self.done();
        let mut total = 0;
        let mut best = None;
        for k in FIRST_LEVEL..=LEVELS {
            total += new_points(k).len();
            if done >= total {
                best = Some(k);
            }
        }
        best
    }
}

/// The cell of a start that diverged or did not build.
fn failed(a: f64, b: f64) -> SweepCell {
    SweepCell::from_report(a, b, None)
}

/// The map window's state.
#[derive(Default)]
pub struct RoaUi {
    pub open: bool,
    job: Option<Job>,
    /// What the job was started for ([`signature`]).
    for_scenario: Option<(Scenario, Axes)>,
    /// The joints along the map's axes (the first two unless the user picks others; an arm of
    /// more than two joints offers the choice).
    pub axes: Axes,
    /// Why there is no map (fewer than two joints).
    pub note: Option<String>,
    /// Where the map was drawn last (tests click in it).
    pub map_rect: Option<Rect>,
    /// The map's pixels on the GPU.
    texture: Option<egui::TextureHandle>,
    /// Counts the jobs started: with the points done and the background colour, what the
    /// texture and `shown_cells` were made from (they are remade only when it changes).
    generation: u64,
    shown: Option<(u64, usize, Color32)>,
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
    /// Starts (or restarts) the map when the scenario's physics changed; works a time slice
    /// on wasm. Returns whether the map is still computing (the app repaints then).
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
        let sig = (signature(scenario, self.axes), self.axes);
        if self.for_scenario.as_ref() != Some(&sig) {
            self.job = Some(Job::new(scenario.clone(), self.axes));
            self.for_scenario = Some(sig);
            self.generation += 1;
            self.longest_slice = Duration::ZERO;
        }
        match &mut self.job {
            Some(job) => {
                let start = Instant::now();
                job.poll(budget);
                self.longest_slice = self.longest_slice.max(start.elapsed());
                !job.is_finished()
            }
            None => false,
        }
    }

    /// Share of the points computed (0–1).
    pub fn progress(&self) -> f64 {
        self.job
            .as_ref()
            .map_or(0.0, |j| j.done() as f64 / j.total().max(1) as f64)
    }

    /// The computed cells (finest grid, row-major in `q1`).
    pub fn cells(&self) -> Vec<Option<SweepCell>> {
        self.job.as_ref().map_or_else(Vec::new, |j| {
            j.jobs
                .work
                .cells
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .clone()
        })
    }
}

/// Settling time `t` of `0..=t_max` as a colour: bright and warm for fast, dark blue for slow.
pub fn settling_colour(t: f64, t_max: f64) -> Color32 {
    let x = if t_max > 0.0 {
        (t / t_max).clamp(0.0, 1.0)
    } else {
        0.0
    };
    // A viridis-like ramp through four stops.
    let stops = [
        (253.0, 231.0, 37.0),
        (94.0, 201.0, 98.0),
        (33.0, 145.0, 140.0),
        (59.0, 82.0, 139.0),
        (68.0, 1.0, 84.0),
    ];
    let f = x * (stops.len() - 1) as f64;
    let k = (f.floor() as usize).min(stops.len() - 2);
    let u = f - k as f64;
    let lerp = |a: f64, b: f64| (a + (b - a) * u).round() as u8;
    let (a, b) = (stops[k], stops[k + 1]);
    Color32::from_rgb(lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

/// Not settled by the end (no divergence).
pub const NOT_SETTLED: Color32 = Color32::from_rgb(150, 150, 150);
/// Diverged.
pub const DIVERGED: Color32 = Color32::from_rgb(200, 40, 40);

/// The map window.
pub fn roa_window(ctx: &egui::Context, roa: &mut RoaUi, scenario: &Scenario) -> Option<RoaAction> {
    let mut open = roa.open;
    let mut action = None;
    egui::Window::new("Region of attraction")
        .open(&mut open)
        .default_size([470.0, 600.0])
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
    let axes = roa.axes;
    let Some(job) = &roa.job else {
        ui.label("starting…");
        return None;
    };
    let total = job.total();
    let done = job.done().min(total);
    let level = job.complete_level();
    status_ui(ui, job, total, done, level);
    ui.add(egui::ProgressBar::new(done as f32 / total.max(1) as f32).desired_height(6.0));
    // The cells, their colour scale and the texture are remade only when more points are
    // done (or a new job or theme began): a finished map costs no copy and no upload a frame.
    // `done` was read before the cells: they hold at least that many, and a later point
    // changes `done` again.
    let background = ui.visuals().extreme_bg_color;
    let key = (roa.generation, done, background);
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
    let t_max = roa.shown_t_max;
    legend(ui, t_max);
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
    painter.rect_filled(rect, 0.0, ui.visuals().extreme_bg_color);
    let n = points_per_axis(LEVELS);
    // Each computed point paints the block of the finest grid up to its coarser neighbours:
    // a point of the finest complete level k covers 2^(LEVELS-k) cells.
    let block = level.map_or(1, |k| 1 << (LEVELS - k));
    let cell_w = rect.width() / n as f32;
    let to_screen = |i: usize, j: usize| {
        // q1 to the right, q2 up.
        egui::pos2(
            rect.left() + (i as f32 + 0.5) * cell_w,
            rect.bottom() - (j as f32 + 0.5) * cell_w,
        )
    };
    let colour = |c: &SweepCell| match (c.settling_s, c.diverged) {
        (Some(t), _) => settling_colour(t, t_max),
        (None, true) => DIVERGED,
        (None, false) => NOT_SETTLED,
    };
    // One pixel per finest-grid cell, drawn as a single texture (nearest filtering): the shown
    // level's blocks first, then the finer level's points computed so far.
    if remake {
        let mut image = egui::ColorImage::filled([n, n], background);
        paint_cells(&mut image, &cells, n, block, colour);
        match &mut roa.texture {
            Some(t) => t.set(image, egui::TextureOptions::NEAREST),
            None => {
                roa.texture = Some(ui.ctx().load_texture(
                    "roa-map",
                    image,
                    egui::TextureOptions::NEAREST,
                ));
            }
        }
    }
    let texture = roa.texture.as_ref().expect("made above");
    painter.image(
        texture.id(),
        rect,
        Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
        Color32::WHITE,
    );
    if block <= 4 {
        diverged_marks(&painter, &cells, n, block, to_screen, cell_w);
    }
    start_marker(&painter, rect, cell_w, n, scenario, axes);
    map_axes(&painter, rect, ui.visuals().text_color(), axes);
    let action = pick_ui(&resp, rect, n, block, &cells, scenario, axes);
    roa.shown_cells = cells;
    action
}

/// The map's status line: how far it is, on which grid, how long it took, on which engine.
fn status_ui(ui: &mut Ui, job: &Job, total: usize, done: usize, level: Option<u32>) {
    ui.horizontal_wrapped(|ui| {
        let grid = level.map_or("—".to_string(), |k| {
            let n = points_per_axis(k);
            format!("{n} × {n}")
        });
        match job.finished_at {
            Some(t) => ui.label(format!(
                "{total} starts, grid {grid}, in {:.1} s ({})",
                t.as_secs_f64(),
                job.engine
            )),
            None => ui.label(format!(
                "computing: {done} of {total} starts ({:.0} %), grid {grid} shown, {:.1} s ({})",
                100.0 * done as f64 / total.max(1) as f64,
                job.started.elapsed().as_secs_f64(),
                job.engine
            )),
        };
    });
}

/// A cross on every diverged point of the shown level (the colour alone is not enough for
/// everyone).
fn diverged_marks(
    painter: &egui::Painter,
    cells: &[Option<SweepCell>],
    n: usize,
    block: usize,
    to_screen: impl Fn(usize, usize) -> egui::Pos2,
    cell_w: f32,
) {
    let stroke = egui::Stroke::new(1.0, Color32::BLACK);
    for i in (0..n).step_by(block) {
        for j in (0..n).step_by(block) {
            if let Some(c) = &cells[i * n + j] {
                if c.diverged {
                    let p = to_screen(i, j);
                    let d = (block as f32 * cell_w * 0.3).max(1.5);
                    painter.line_segment([p + egui::vec2(-d, -d), p + egui::vec2(d, d)], stroke);
                    painter.line_segment([p + egui::vec2(-d, d), p + egui::vec2(d, -d)], stroke);
                }
            }
        }
    }
}

/// The current start, ringed.
fn start_marker(
    painter: &egui::Painter,
    rect: Rect,
    cell_w: f32,
    n: usize,
    scenario: &Scenario,
    axes: Axes,
) {
    let q = scenario.initial_q_rad();
    if axes.0 < q.len() && axes.1 < q.len() {
        let f = |deg: f64| ((deg + 180.0) / 360.0 * (n - 1) as f64) as f32;
        let p = egui::pos2(
            rect.left() + (f(q[axes.0].to_degrees()) + 0.5) * cell_w,
            rect.bottom() - (f(q[axes.1].to_degrees()) + 0.5) * cell_w,
        );
        painter.circle_stroke(p, 5.0, egui::Stroke::new(2.0, Color32::WHITE));
        painter.circle_stroke(p, 6.5, egui::Stroke::new(1.0, Color32::BLACK));
    }
}

/// The two joints along the map's axes, picked from the arm's (the others start where the
/// scenario starts them).
fn axes_ui(ui: &mut Ui, axes: &mut Axes, dof: usize) {
    ui.horizontal(|ui| {
        ui.label("Axes: joint");
        let pick = |ui: &mut Ui, id: &str, value: &mut usize, other: usize| {
            egui::ComboBox::from_id_salt(id)
                .selected_text(format!("q{}", *value + 1))
                .width(48.0)
                .show_ui(ui, |ui| {
                    for j in (0..dof).filter(|&j| j != other) {
                        ui.selectable_value(value, j, format!("q{}", j + 1));
                    }
                })
                .response
                .on_hover_text("the joint whose initial angle this axis sweeps");
        };
        let Axes(mut a, mut b) = *axes;
        pick(ui, "roa-axis-x", &mut a, b);
        ui.label("across, joint");
        pick(ui, "roa-axis-y", &mut b, a);
        ui.label("up; the others start as the scenario starts them");
        *axes = Axes(a, b);
    });
}

/// Axes: the first joint's initial angle along the bottom, the second's up the left side
/// (`q1(0)`, `q2(0)` unless others are picked), from −180° to 180°.
fn map_axes(painter: &egui::Painter, rect: Rect, ink: Color32, axes: Axes) {
    let font = egui::FontId::proportional(11.0);
    for (k, label) in ["−180°", "0°", "180°"].into_iter().enumerate() {
        let frac = 0.5 * k as f32;
        let ax = [egui::Align::Min, egui::Align::Center, egui::Align::Max][k];
        let ay = [egui::Align::Max, egui::Align::Center, egui::Align::Min][k];
        painter.text(
            egui::pos2(rect.left() + frac * rect.width(), rect.bottom() + 2.0),
            egui::Align2([ax, egui::Align::Min]),
            label,
            font.clone(),
            ink,
        );
        painter.text(
            egui::pos2(rect.left() - 3.0, rect.bottom() - frac * rect.height()),
            egui::Align2([egui::Align::Max, ay]),
            label,
            font.clone(),
            ink,
        );
    }
    painter.text(
        egui::pos2(rect.left() + 0.75 * rect.width(), rect.bottom() + 2.0),
        egui::Align2::CENTER_TOP,
        format!("q{}(0)", axes.0 + 1),
        font.clone(),
        ink,
    );
    painter.text(
        egui::pos2(rect.left() - 3.0, rect.top() + 0.25 * rect.height()),
        egui::Align2::RIGHT_CENTER,
        format!("q{}(0)", axes.1 + 1),
        font,
        ink,
    );
}

/// The map's hover text (the start under the pointer and what it gives) and click (run that
/// start): the nearest computed point of the shown level, `block` cells apart.
fn pick_ui(
    resp: &egui::Response,
    rect: Rect,
    n: usize,
    block: usize,
    cells: &[Option<SweepCell>],
    scenario: &Scenario,
    axes: Axes,
) -> Option<RoaAction> {
    let cell_w = rect.width() / n as f32;
    let pick = |pos: egui::Pos2| {
        let i = ((pos.x - rect.left()) / cell_w)
            .floor()
            .clamp(0.0, (n - 1) as f32) as usize;
        let j = ((rect.bottom() - pos.y) / cell_w)
            .floor()
            .clamp(0.0, (n - 1) as f32) as usize;
        // The nearest computed point of the shown level.
        let snap = |v: usize| ((v + block / 2) / block * block).min(n - 1);
        (snap(i), snap(j))
    };
    let mut action = None;
    if let Some(pos) = resp.hover_pos() {
        let (i, j) = pick(pos);
        let text = match &cells[i * n + j] {
            Some(c) => match (c.settling_s, c.diverged) {
                (Some(t), _) => format!("settles in {t:.3} s"),
                (None, true) => "diverges".into(),
                (None, false) => "does not settle by the end".into(),
            },
            None => "not computed yet".into(),
        };
        resp.clone().on_hover_text(format!(
            "q{}(0) = {:.1}°, q{}(0) = {:.1}°: {text}\nclick: run this start",
            axes.0 + 1,
            angle_deg(i),
            axes.1 + 1,
            angle_deg(j)
        ));
    }
    if resp.clicked() {
        if let Some(pos) = resp.interact_pointer_pos() {
            let (i, j) = pick(pos);
            action = Some(RoaAction::Start(point_scenario_on(
                scenario,
                axes,
                angle_deg(i),
                angle_deg(j),
            )));
        }
    }
    action
}

/// The computed cells into the map's image: each point of the shown level (`block` apart)
/// fills its block, then the finer level's points computed so far their own pixel.
fn paint_cells(
    image: &mut egui::ColorImage,
    cells: &[Option<SweepCell>],
    n: usize,
    block: usize,
    colour: impl Fn(&SweepCell) -> Color32,
) {
    for pass_on_level in [true, false] {
        for i in 0..n {
            for j in 0..n {
                let Some(c) = &cells[i * n + j] else { continue };
                let on_level = i % block == 0 && j % block == 0;
                if on_level != pass_on_level {
                    continue;
                }
                let (reach, fill) = if on_level {
                    (block / 2, colour(c))
                } else {
                    (0, colour(c))
                };
                for x in i.saturating_sub(reach)..=(i + reach).min(n - 1) {
                    for y in j.saturating_sub(reach)..=(j + reach).min(n - 1) {
                        // Rows from the top: q2 grows upwards.
                        image[(x, n - 1 - y)] = fill;
                    }
                }
            }
        }
    }
}

fn legend(ui: &mut Ui, t_max: f64) {
    ui.horizontal_wrapped(|ui| {
        ui.label("settling time");
        let (r, p) = ui.allocate_painter(egui::vec2(120.0, 12.0), Sense::hover());
        let steps = 24;
        for k in 0..steps {
            let x0 = r.rect.left() + r.rect.width() * k as f32 / steps as f32;
            let x1 = r.rect.left() + r.rect.width() * (k + 1) as f32 / steps as f32;
            let c = settling_colour(t_max * (k as f64 + 0.5) / steps as f64, t_max);
            p.rect_filled(Rect::from_x_y_ranges(x0..=x1, r.rect.y_range()), 0.0, c);
        }
        ui.label(format!("0 … {t_max:.2} s"));
        let swatch = |ui: &mut Ui, c: Color32, text: &str| {
            let (r, p) = ui.allocate_painter(egui::vec2(12.0, 12.0), Sense::hover());
            p.rect_filled(r.rect, 2.0, c);
            ui.label(text);
        };
        swatch(ui, NOT_SETTLED, "not settled");
        swatch(ui, DIVERGED, "diverged (×)");
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use brazo_sim::sweep::point_scenario;

    /// The map of `seed000_ic_sweep_ctrl23` shortened to `duration_s`, computed to the end.
    fn finished_map(duration_s: f64) -> (Scenario, RoaUi) {
        let text = brazo_sim::presets::preset("seed000_ic_sweep_ctrl23").expect("preset");
        let mut sc = Scenario::from_toml_str(text).expect("parses");
        sc.duration_s = duration_s;
        let mut roa = RoaUi {
            open: true,
            ..RoaUi::default()
        };
        let deadline = Instant::now() + Duration::from_secs(120);
        while roa.poll(&sc, Duration::from_millis(20)) {
            assert!(Instant::now() < deadline, "the map did not finish");
            std::thread::sleep(Duration::from_millis(5));
        }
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
    fn the_levels_cover_the_finest_grid_once() {
        let n = points_per_axis(LEVELS);
        let mut seen = vec![0; n * n];
        for k in FIRST_LEVEL..=LEVELS {
            for (i, j) in new_points(k) {
                seen[i * n + j] += 1;
            }
        }
        assert!(seen.iter().all(|&c| c == 1));
        assert_eq!(angle_deg(0), -180.0);
        assert_eq!(angle_deg(n - 1), 180.0);
        assert_eq!(angle_deg(n / 2), 0.0);
    }

    #[test]
    fn the_map_equals_brazo_sweep_and_restarts_on_a_gain_change() {
        let (sc, mut roa) = finished_map(0.3);
        let cells = roa.cells();
        let n = points_per_axis(LEVELS);
        // Spot checks against the scalar engine, cell for cell.
        for &(i, j) in &[(0, 0), (n / 2, n / 2), (5, 40), (63, 1), (17, 33)] {
            let want = brazo_sim::sweep::run_point(&sc, angle_deg(i), angle_deg(j));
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
            ..RoaUi::default()
        };
        let deadline = Instant::now() + Duration::from_secs(300);
        while roa.poll(&sc, Duration::from_millis(20)) {
            assert!(Instant::now() < deadline, "the map did not finish");
            std::thread::sleep(Duration::from_millis(5));
        }
        let cells = roa.cells();
        let n = points_per_axis(LEVELS);
        for &(i, j) in &[(0, 0), (n / 2, n / 2), (5, 40), (63, 1), (17, 33)] {
            let want = brazo_sim::sweep::run_point_on(&sc, Axes(0, 2), angle_deg(i), angle_deg(j));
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
}
