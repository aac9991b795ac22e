//! The central area: a registry of views and the grid that lays them out.
//!
//! A view is one [`View`]: its name (the PNG export's and the test hooks'), a header with its
//! own toggles, and its body. [`Views::default`] lists the four of the product (arm, phase
//! plane, Lyapunov, joints); the layout reads only the list, so a fifth view is one type that
//! implements [`View`] and one line in that list.

use crate::any::AsAny;

use egui::{Rect, Ui, UiBuilder};

use crate::panels::{self, Runs};
use crate::plot::PlotState;
use crate::runner::Runner;
use crate::series::SeriesKey;
use crate::spectrum::SpectrumCache;

/// Below this height (points) the joints view shows one of its three plots at a time.
pub const JOINT_PLOTS_MIN_HEIGHT: f32 = 300.0;

/// Narrower than this (points), the central area lays its views out in one column.
pub const ONE_COLUMN_WIDTH: f32 = 560.0;

/// What a view is given each frame.
pub struct ViewContext<'a, 'r> {
    /// The selected run and, in compare mode, the others.
    pub runs: &'a Runs<'r>,
    /// The view's cell is narrow: its header drops its hints and may wrap.
    pub compact: bool,
}

/// One view of the central area.
pub trait View: AsAny {
    /// Its name: the PNG export's file suffix and the test hooks' (`"arm"`, `"phase"`, …).
    fn name(&self) -> &'static str;
    /// The header row: the view's title and its own toggles. `body` is where the view
    /// will draw this frame (a view that adapts to its height reads it).
    fn header(&mut self, ui: &mut Ui, body: Rect, cx: &ViewContext<'_, '_>);
    /// The view itself, in `rect`.
    fn show(&mut self, ui: &mut Ui, rect: Rect, cx: &ViewContext<'_, '_>);
    /// Back to fitting its data (a new scenario or comparison); the view's toggles stay.
    fn fit(&mut self);
}

/// The views in their order on screen (row by row), and where each was drawn last frame.
pub struct Views {
    list: Vec<Box<dyn View>>,
    /// Where each view was drawn last frame (points), in the list's order;
    /// [`Rect::NOTHING`] when the area was too small to draw any.
    pub rects: Vec<Rect>,
}

impl Default for Views {
    /// The product's four views: arm, phase plane, Lyapunov, joints.
    fn default() -> Self {
        Self::new(vec![
            Box::new(ArmView::default()),
            Box::new(PhaseView::default()),
            Box::new(LyapunovView::default()),
            Box::new(JointsView::default()),
        ])
    }
}

impl Views {
    /// The views `list`, in their order on screen.
    pub fn new(list: Vec<Box<dyn View>>) -> Self {
        let rects = vec![Rect::NOTHING; list.len()];
        Self { list, rects }
    }

    /// The views' names, in order.
    pub fn names(&self) -> Vec<&'static str> {
        self.list.iter().map(|v| v.name()).collect()
    }

    /// Where the view `name` was drawn last frame.
    pub fn rect_of(&self, name: &str) -> Option<Rect> {
        let i = self.list.iter().position(|v| v.name() == name)?;
        self.rects.get(i).copied()
    }

    /// The view of type `V`, if listed.
    pub fn get<V: View>(&self) -> Option<&V> {
        self.list.iter().find_map(|v| (**v).as_any().downcast_ref())
    }

    /// The view of type `V`, if listed.
    pub fn get_mut<V: View>(&mut self) -> Option<&mut V> {
        self.list
            .iter_mut()
            .find_map(|v| (**v).as_any_mut().downcast_mut())
    }

    /// Every view back to fitting its data.
    pub fn fit_all(&mut self) {
        for v in &mut self.list {
            v.fit();
        }
    }

    /// Lays out and draws every view in the space `ui` has left.
    pub fn ui(&mut self, ui: &mut Ui, runs: &Runs<'_>) {
        let full = ui.available_rect_before_wrap();
        self.rects = grid(full, self.list.len());
        let Some(first) = self.rects.first() else {
            return;
        };
        if *first == Rect::NOTHING {
            return;
        }
        let compact = first.width() < 400.0;
        // Headers wrap onto a second line in narrow cells.
        let header = if compact { 40.0 } else { 20.0 };
        let cx = ViewContext { runs, compact };
        for (view, rect) in self.list.iter_mut().zip(&self.rects) {
            let head = Rect::from_min_size(rect.min, egui::vec2(rect.width(), header));
            let body = Rect::from_min_max(rect.min + egui::vec2(0.0, header), rect.max);
            ui.scope_builder(UiBuilder::new().max_rect(head), |ui| {
                ui.horizontal_wrapped(|ui| view.header(ui, body, &cx));
            });
            view.show(ui, body, &cx);
        }
    }
}

/// The cells of `count` views in `full`: two columns (one where `full` is narrower than
/// [`ONE_COLUMN_WIDTH`], a phone held upright), filled row by row, a last lone view spanning
/// its row. Every cell is [`Rect::NOTHING`] where `full` is too small to draw in.
pub fn grid(full: Rect, count: usize) -> Vec<Rect> {
    if count == 0 || full.width() < 120.0 || full.height() < 120.0 {
        return vec![Rect::NOTHING; count];
    }
    let gap = 6.0;
    let columns = if full.width() < ONE_COLUMN_WIDTH || count == 1 {
        1
    } else {
        2
    };
    let rows = count.div_ceil(columns);
    let cell_w = (full.width() - gap * (columns - 1) as f32) / columns as f32;
    let cell_h = (full.height() - gap * (rows - 1) as f32) / rows as f32;
    (0..count)
        .map(|k| {
            let (i, j) = (k % columns, k / columns);
            let min = full.min + egui::vec2(i as f32 * (cell_w + gap), j as f32 * (cell_h + gap));
            let lone = k + 1 == count && i == 0 && columns > 1;
            let w = if lone { full.width() } else { cell_w };
            Rect::from_min_size(min, egui::vec2(w, cell_h))
        })
        .collect()
}

/// The arm: links, the tip's path and the target (in 3-D for an arm whose base turns).
#[derive(Default)]
pub struct ArmView {
    pub plot: PlotState,
}

impl View for ArmView {
    fn name(&self) -> &'static str {
        "arm"
    }

    fn header(&mut self, ui: &mut Ui, _body: Rect, cx: &ViewContext<'_, '_>) {
        let hint = "scroll: zoom · drag: pan · double-click: fit";
        ui.strong("Arm").on_hover_text(hint);
        if !cx.compact {
            ui.weak(hint);
        }
    }

    fn show(&mut self, ui: &mut Ui, rect: Rect, cx: &ViewContext<'_, '_>) {
        panels::arm::arm_ui(ui, rect, &mut self.plot, cx.runs);
    }

    fn fit(&mut self) {
        self.plot = PlotState::default();
    }
}

/// The phase plane `(e, ė)` of one joint, with the sliding surface and the level sets of V.
pub struct PhaseView {
    pub plot: PlotState,
    /// The joint shown (0-based).
    pub joint: usize,
    /// Level curves of the law's V through the current state.
    pub levels: bool,
}

impl Default for PhaseView {
    fn default() -> Self {
        Self {
            plot: PlotState::default(),
            joint: 0,
            levels: true,
        }
    }
}

impl View for PhaseView {
    fn name(&self) -> &'static str {
        "phase"
    }

    fn header(&mut self, ui: &mut Ui, _body: Rect, cx: &ViewContext<'_, '_>) {
        let runner = cx.runs.main;
        let dof = runner.session.dof();
        self.joint = self.joint.min(dof.saturating_sub(1));
        ui.strong("Phase plane");
        if dof <= 3 {
            for j in 0..dof {
                ui.selectable_value(&mut self.joint, j, format!("joint {}", j + 1));
            }
        } else {
            // An arm of many joints (read from URDF, up to 12): a list, so that the header
            // stays one line at any joint count.
            egui::ComboBox::from_id_salt("phase_joint")
                .selected_text(format!("joint {}", self.joint + 1))
                .show_ui(ui, |ui| {
                    for j in 0..dof {
                        ui.selectable_value(&mut self.joint, j, format!("joint {}", j + 1));
                    }
                })
                .response
                .on_hover_text("the joint whose (e, ė) the phase plane shows");
        }
        ui.checkbox(&mut self.levels, "V levels").on_hover_text(
            "level curves of the law's Lyapunov function V through the current state (other joints held)",
        );
        let sliding = runner
            .scenario()
            .controller
            .kind
            .spec()
            .surface_slope
            .is_some();
        if sliding
            && ui
                .button("zoom on S = 0")
                .on_hover_text("zoom onto the sliding surface at the newest point (double-click the plot: fit again)")
                .clicked()
        {
            zoom_on_surface(&mut self.plot, runner, self.joint);
        }
    }

    fn show(&mut self, ui: &mut Ui, rect: Rect, cx: &ViewContext<'_, '_>) {
        panels::phase::phase_ui(ui, rect, &mut self.plot, cx.runs, self.joint, self.levels);
    }

    fn fit(&mut self) {
        self.plot = PlotState::default();
    }
}

/// The Lyapunov function V and its derivative V̇ along the run, with V̇ > 0 shaded.
#[derive(Default)]
pub struct LyapunovView {
    pub plots: [PlotState; 2],
    /// V on a log scale.
    pub log_v: bool,
}

impl View for LyapunovView {
    fn name(&self) -> &'static str {
        "lyapunov"
    }

    fn header(&mut self, ui: &mut Ui, _body: Rect, _cx: &ViewContext<'_, '_>) {
        ui.strong("Lyapunov");
        if ui.checkbox(&mut self.log_v, "log V").changed() {
            self.plots[0].auto = true;
        }
    }

    fn show(&mut self, ui: &mut Ui, rect: Rect, cx: &ViewContext<'_, '_>) {
        panels::lyapunov::lyapunov_ui(ui, rect, &mut self.plots, cx.runs, self.log_v);
    }

    fn fit(&mut self) {
        self.plots = Default::default();
    }
}

/// Per-joint time plots: `q` against the reference, `e`, and `τ` (or its spectrum).
#[derive(Default)]
pub struct JointsView {
    pub plots: [PlotState; 3],
    /// Show the spectrum of τ instead of its trace.
    pub spectrum: bool,
    /// The τ spectra drawn, kept until their curves change.
    pub spectrum_cache: SpectrumCache,
    /// Which plot a short view shows (q, e, τ).
    pub shown: usize,
    /// The joint the plots draw alone (`None`: every joint); offered for more than three.
    pub joint: Option<usize>,
}

impl View for JointsView {
    fn name(&self) -> &'static str {
        "joints"
    }

    fn header(&mut self, ui: &mut Ui, body: Rect, cx: &ViewContext<'_, '_>) {
        ui.strong("Joints");
        let dof = cx.runs.main.session.dof();
        if dof > 3 {
            // An arm of many joints (read from URDF, up to 12): one joint, or all of them.
            let shown = |j: Option<usize>| {
                j.map_or("all joints".to_string(), |j| format!("joint {}", j + 1))
            };
            egui::ComboBox::from_label("plotted")
                .selected_text(shown(self.joint.filter(|&j| j < dof)))
                .show_ui(ui, |ui| {
                    ui.selectable_value(&mut self.joint, None, shown(None));
                    for j in 0..dof {
                        ui.selectable_value(&mut self.joint, Some(j), shown(Some(j)));
                    }
                })
                .response
                .on_hover_text("the joint whose q, e and τ the plots draw, or every joint");
        }
        // Too short for three plots (a phone): one at a time.
        if body.height() < JOINT_PLOTS_MIN_HEIGHT {
            for (k, name) in ["q", "e", "τ"].into_iter().enumerate() {
                ui.selectable_value(&mut self.shown, k, name);
            }
        }
        ui.checkbox(&mut self.spectrum, "τ spectrum").on_hover_text(
            "amplitude spectrum of the applied torque over the newest samples: chattering is a peak at high frequency",
        );
    }

    fn show(&mut self, ui: &mut Ui, rect: Rect, cx: &ViewContext<'_, '_>) {
        let only = (rect.height() < JOINT_PLOTS_MIN_HEIGHT).then_some(self.shown.min(2));
        panels::joints::joints_ui(
            ui,
            rect,
            &mut self.plots,
            cx.runs,
            self.spectrum.then_some(&mut self.spectrum_cache),
            only,
            self.joint,
        );
    }

    fn fit(&mut self) {
        self.plots = Default::default();
    }
}

/// Zooms the phase plane of `joint` onto the newest point, wide enough for the spread of the
/// newest 200 samples (the chattering band across `S = 0`).
pub fn zoom_on_surface(state: &mut PlotState, runner: &Runner, joint: usize) {
    let store = runner.series.lock();
    let Some(s) = store.series.get(&SeriesKey::Phase(joint)) else {
        return;
    };
    let tail = &s.points[s.points.len().saturating_sub(200)..];
    let Some(last) = tail.last() else {
        return;
    };
    let spread = |i: usize| {
        let (lo, hi) = tail
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), p| {
                (a.min(p[i]), b.max(p[i]))
            });
        f64::from(hi - lo)
    };
    let (c, w) = (
        [f64::from(last[0]), f64::from(last[1])],
        [spread(0), spread(1)],
    );
    let half = |w: f64, c: f64| (2.0 * w).max(1e-6 * c.abs()).max(1e-9);
    let (hx, hy) = (half(w[0], c[0]), half(w[1], c[1]));
    state.auto = false;
    state.x = [c[0] - hx, c[0] + hx];
    state.y = [c[1] - hy, c[1] + hy];
}
#[cfg(test)]
mod tests {
    use super::*;

    fn area(w: f32, h: f32) -> Rect {
        Rect::from_min_size(egui::pos2(10.0, 20.0), egui::vec2(w, h))
    }

    #[test]
    fn four_views_fill_a_two_by_two_grid_row_by_row() {
        let r = grid(area(1000.0, 806.0), 4);
        assert_eq!(r.len(), 4);
        assert_eq!(r[0].min, egui::pos2(10.0, 20.0));
        assert_eq!(r[1].min.y, r[0].min.y);
        assert!(r[1].min.x > r[0].max.x);
        assert_eq!(r[2].min.x, r[0].min.x);
        assert!(r[2].min.y > r[0].max.y);
        assert!((r[3].max.x - 1010.0).abs() < 1e-3 && (r[3].max.y - 826.0).abs() < 1e-3);
    }

    #[test]
    fn the_registry_finds_each_view_by_its_type() {
        let mut views = Views::default();
        assert_eq!(views.names(), ["arm", "phase", "lyapunov", "joints"]);
        assert!(views.get::<ArmView>().is_some() && views.get::<LyapunovView>().is_some());
        views.get_mut::<JointsView>().expect("listed").shown = 2;
        assert_eq!(views.get::<JointsView>().map(|j| j.shown), Some(2));
        let mut tools = crate::tools::Tools::default();
        tools.open::<crate::roa::RoaUi>();
        assert!(tools.get::<crate::roa::RoaUi>().is_some_and(|r| r.open));
        assert_eq!(
            tools.open_states(),
            [false, false, true, false, false, false]
        );
    }

    #[test]
    fn a_fifth_view_spans_the_last_row_and_a_narrow_area_is_one_column() {
        let r = grid(area(1000.0, 900.0), 5);
        assert!((r[4].width() - 1000.0).abs() < 1e-3);
        assert!(r[4].min.y > r[3].max.y);
        let one = grid(area(400.0, 1200.0), 4);
        assert!(one
            .windows(2)
            .all(|w| w[0].min.x == w[1].min.x && w[1].min.y > w[0].max.y));
        assert!(grid(area(100.0, 100.0), 4)
            .iter()
            .all(|r| *r == Rect::NOTHING));
    }
}
