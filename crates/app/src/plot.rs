//! A plot: egui-drawn axes, ticks, labels and legend around a wgpu paint callback, with
//! zoom (scroll; Shift: x only), pan (drag) and double-click to fit the data again.

use brazo_render::{Band, Frame, Grid, Marker, Rgba, ViewId};
use egui::{Align2, Color32, FontId, Pos2, Rect, Sense, Stroke, Ui, Vec2};

use crate::gpu::{TraceSpec, ViewCallback};
use crate::series::SharedSeries;

const LEFT_PX: f32 = 54.0;
const BOTTOM_PX: f32 = 30.0;
const TOP_PX: f32 = 18.0;
const RIGHT_PX: f32 = 8.0;

/// Zoom/pan state of one plot.
#[derive(Clone, Debug)]
pub struct PlotState {
    pub x: [f64; 2],
    pub y: [f64; 2],
    /// Follow the data (until the user zooms or pans).
    pub auto: bool,
}

impl Default for PlotState {
    fn default() -> Self {
        Self {
            x: [0.0, 1.0],
            y: [-1.0, 1.0],
            auto: true,
        }
    }
}

/// What a plot shows.
pub struct PlotSpec<'a> {
    pub view: ViewId,
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    /// Legend entries (label, colour).
    pub legend: Vec<(String, Rgba)>,
    pub traces: Vec<TraceSpec>,
    /// The data's bounds for auto-fit: `(x, y)`.
    pub data_bounds: ([f64; 2], [f64; 2]),
    /// One world unit the same length on both axes (the arm's workspace).
    pub equal_aspect: bool,
    /// Vertical lines (x in world units), e.g. retune moments.
    pub markers_x: &'a [f64],
    /// Shaded x intervals, e.g. where V̇ > 0.
    pub bands: &'a [[f64; 2]],
    /// Rows of strips along the top edge, one per run in a comparison (colour, x intervals):
    /// each run's own intervals where one shading for all could not tell them apart.
    pub band_rows: &'a [(Rgba, Vec<[f64; 2]>)],
    /// Tick labels of the y axis are powers of ten of the value (a log10 axis).
    pub log_y: bool,
}

/// Marker and band colours (linear RGBA).
pub const MARKER_COLOR: Rgba = [1.0, 0.55, 0.0, 0.9];
pub const BAND_COLOR: Rgba = [0.8, 0.05, 0.05, 0.22];

/// Linear RGBA to an egui colour (sRGB) for legends drawn by egui.
pub fn to_color32(c: Rgba) -> Color32 {
    let e = |v: f32| {
        let v = v.clamp(0.0, 1.0);
        let s = if v <= 0.003_130_8 {
            12.92 * v
        } else {
            1.055 * v.powf(1.0 / 2.4) - 0.055
        };
        (s * 255.0).round() as u8
    };
    Color32::from_rgba_unmultiplied(e(c[0]), e(c[1]), e(c[2]), (c[3] * 255.0) as u8)
}

/// Height of one row of [`PlotSpec::band_rows`], the gap under it and the first row's
/// distance from the top edge (logical px).
const BAND_ROW_PX: f32 = 4.0;
const BAND_ROW_GAP_PX: f32 = 2.0;
const BAND_ROWS_TOP_PX: f32 = 2.0;

/// The bands of [`PlotSpec::band_rows`]: row `k` is a strip `BAND_ROW_PX` high, under the
/// rows before it, in its run's colour.
pub fn row_bands(rows: &[(Rgba, Vec<[f64; 2]>)], pixels_per_point: f32) -> Vec<Band> {
    rows.iter()
        .enumerate()
        .flat_map(|(k, (color, intervals))| {
            let top =
                (BAND_ROWS_TOP_PX + k as f32 * (BAND_ROW_PX + BAND_ROW_GAP_PX)) * pixels_per_point;
            let y_px = Some([top, top + BAND_ROW_PX * pixels_per_point]);
            let color = [color[0], color[1], color[2], 0.9];
            intervals.iter().map(move |b| Band {
                x0: b[0],
                x1: b[1],
                color,
                y_px,
            })
        })
        .collect()
}

fn pad(r: [f64; 2], frac: f64, min_span: f64) -> [f64; 2] {
    let mut span = r[1] - r[0];
    let mut mid = 0.5 * (r[0] + r[1]);
    if !span.is_finite() || !mid.is_finite() {
        return [-1.0, 1.0];
    }
    if span < min_span {
        span = min_span;
    }
    if mid.abs() > 1e15 {
        mid = 0.0;
    }
    [
        mid - 0.5 * span * (1.0 + frac),
        mid + 0.5 * span * (1.0 + frac),
    ]
}

/// A "nice" tick step (1, 2 or 5 times a power of ten) for about `target` ticks over `span`.
pub fn nice_step(span: f64, target: f64) -> f64 {
    if !(span.is_finite() && span > 0.0) {
        return 1.0;
    }
    let raw = span / target.max(1.0);
    let mag = 10f64.powf(raw.log10().floor());
    let norm = raw / mag;
    let m = if norm < 1.5 {
        1.0
    } else if norm < 3.5 {
        2.0
    } else if norm < 7.5 {
        5.0
    } else {
        10.0
    };
    m * mag
}

fn format_tick(v: f64, step: f64, log: bool) -> String {
    if log {
        return format!("1e{v:.0}");
    }
    let v = if v.abs() < step * 1e-6 { 0.0 } else { v };
    if step >= 1.0 && v.abs() < 1e6 {
        format!("{v:.0}")
    } else if step >= 1e-3 && v.abs() < 1e6 {
        let decimals = (-step.log10().floor()) as usize;
        format!("{v:.decimals$}")
    } else {
        // Enough significant digits that neighbouring ticks differ (a tiny range far from 0),
        // up to what the recorded f32 data resolve; equal neighbours are drawn once.
        let digits = if v.abs() > step {
            ((v.abs() / step).log10().ceil() as usize).clamp(1, 6)
        } else {
            1
        };
        format!("{v:.digits$e}")
    }
}

/// Most tick labels on one axis.
pub const MAX_TICKS: usize = 64;

/// The tick positions `k · step` inside `range`, for any input: none when the step is not
/// positive and finite, when there would be more than [`MAX_TICKS`], or when the values are so
/// large relative to the step that consecutive ticks are the same number (a range of 1e-6
/// around 3e9).
pub fn tick_values(range: [f64; 2], step: f64) -> Vec<f64> {
    let (lo, hi) = (range[0].min(range[1]), range[0].max(range[1]));
    if !(step.is_finite() && step > 0.0 && lo.is_finite() && hi.is_finite()) {
        return Vec::new();
    }
    let first = (lo / step).ceil();
    let last = (hi / step).floor();
    let count = last - first + 1.0;
    if !(count.is_finite() && count >= 1.0 && count <= MAX_TICKS as f64)
        || first.abs() >= 2f64.powi(52)
        || last.abs() >= 2f64.powi(52)
    {
        return Vec::new();
    }
    let out: Vec<f64> = (0..count as usize)
        .map(|i| (first + i as f64) * step)
        .filter(|v| *v >= lo && *v <= hi)
        .collect();
    // Distinct values only (at extreme offsets the products can coincide).
    let mut dedup = out;
    dedup.dedup();
    dedup
}

/// Draws a plot in the whole of `rect`. `extra` adds immediate geometry to the frame (world
/// units), given the visible x and y ranges.
pub fn plot_ui(
    ui: &mut Ui,
    rect: Rect,
    state: &mut PlotState,
    mut spec: PlotSpec<'_>,
    series: &SharedSeries,
    extra: impl FnOnce(&mut Frame, [f64; 2], [f64; 2]),
) -> egui::Response {
    let legend = LegendLayout::new(
        ui.painter(),
        rect,
        &format!("{}  [{}]", spec.title, spec.y_label),
        &spec.legend,
    );
    let inner = Rect::from_min_max(
        rect.min + Vec2::new(LEFT_PX, TOP_PX + legend.extra_top()),
        rect.max - Vec2::new(RIGHT_PX, BOTTOM_PX),
    );
    let id = ui.scope_id().with(("plot", spec.view.0));
    let response = ui.interact(inner, id, Sense::click_and_drag());
    pan_and_zoom(ui, &response, inner, state);
    let (x, y) = visible_ranges(state, &spec, inner);

    let painter = ui.painter_at(rect);
    let visuals = ui.visuals();
    let bg = if visuals.dark_mode {
        Color32::from_gray(18)
    } else {
        Color32::from_gray(250)
    };
    let text_color = visuals.text_color();
    let axis_color = visuals.weak_text_color();
    painter.rect_filled(inner, 0.0, bg);
    let xstep = nice_step(x[1] - x[0], f64::from(inner.width() / 80.0));
    let ystep = nice_step(y[1] - y[0], f64::from(inner.height() / 28.0));
    let dark = visuals.dark_mode;
    let frame = view_frame(ui, inner, &spec, [x, y], [xstep, ystep], dark, extra);
    painter.add(egui_wgpu::Callback::new_paint_callback(
        inner,
        ViewCallback {
            view: spec.view,
            frame,
            traces: std::mem::take(&mut spec.traces),
            series: series.clone(),
        },
    ));
    let colors = [text_color, axis_color];
    axes(&painter, rect, inner, &spec, [x, y], [xstep, ystep], colors);
    legend.paint(&painter, text_color);
    response
}

/// Drag: pan; scroll or pinch: zoom about the pointer (shift: x only); double-click: fit.
fn pan_and_zoom(ui: &Ui, response: &egui::Response, inner: Rect, state: &mut PlotState) {
    let inner_w = f64::from(inner.width().max(1.0));
    let inner_h = f64::from(inner.height().max(1.0));
    if response.double_clicked() {
        state.auto = true;
    } else if response.dragged() {
        let d = response.drag_delta();
        if d != Vec2::ZERO {
            state.auto = false;
            let sx = (state.x[1] - state.x[0]) / inner_w;
            let sy = (state.y[1] - state.y[0]) / inner_h;
            let dx = -f64::from(d.x) * sx;
            let dy = f64::from(d.y) * sy;
            state.x = [state.x[0] + dx, state.x[1] + dx];
            state.y = [state.y[0] + dy, state.y[1] + dy];
        }
    }
    if response.hovered() {
        let (scroll, shift, pointer) = ui.input(|i| {
            (
                i.smooth_scroll_delta.y + i.smooth_scroll_delta.x,
                i.modifiers.shift,
                i.pointer.hover_pos(),
            )
        });
        let zoom = ui.input(egui::InputState::zoom_delta);
        let factor = f64::from(zoom) * (f64::from(scroll) * 0.002).exp();
        if (factor - 1.0).abs() > 1e-6 {
            state.auto = false;
            let p = pointer.unwrap_or(inner.center());
            let fx = f64::from((p.x - inner.left()) / inner.width().max(1.0));
            let fy = f64::from((inner.bottom() - p.y) / inner.height().max(1.0));
            let cx = state.x[0] + fx * (state.x[1] - state.x[0]);
            let cy = state.y[0] + fy * (state.y[1] - state.y[0]);
            let zx = |v: f64| cx + (v - cx) / factor;
            let zy = |v: f64| cy + (v - cy) / factor;
            state.x = [zx(state.x[0]), zx(state.x[1])];
            if !shift {
                state.y = [zy(state.y[0]), zy(state.y[1])];
            }
        }
    }
}

/// The ranges shown: the state's (fitted to the data in auto mode, reset where degenerate),
/// one axis widened for an equal aspect where the spec asks.
fn visible_ranges(state: &mut PlotState, spec: &PlotSpec<'_>, inner: Rect) -> ([f64; 2], [f64; 2]) {
    let inner_w = f64::from(inner.width().max(1.0));
    let inner_h = f64::from(inner.height().max(1.0));
    if state.auto {
        let (bx, by) = spec.data_bounds;
        state.x = pad(bx, 0.0, 1e-9);
        state.y = pad(by, 0.1, 1e-6);
    }
    if !(state.x[1] - state.x[0] > 1e-12 && state.x.iter().all(|v| v.is_finite())) {
        state.x = [0.0, 1.0];
    }
    if !(state.y[1] - state.y[0] > 1e-12 && state.y.iter().all(|v| v.is_finite())) {
        state.y = [-1.0, 1.0];
    }
    let (mut x, mut y) = (state.x, state.y);
    if spec.equal_aspect {
        // Widen one axis so that one unit has the same length on screen on both.
        let sx = (x[1] - x[0]) / inner_w;
        let sy = (y[1] - y[0]) / inner_h;
        let s = sx.max(sy);
        let cx = 0.5 * (x[0] + x[1]);
        let cy = 0.5 * (y[0] + y[1]);
        x = [cx - 0.5 * s * inner_w, cx + 0.5 * s * inner_w];
        y = [cy - 0.5 * s * inner_h, cy + 0.5 * s * inner_h];
    }

    (x, y)
}

/// The wgpu view's frame: the grid, markers and bands, then what the caller adds (`extra`).
fn view_frame(
    ui: &Ui,
    inner: Rect,
    spec: &PlotSpec<'_>,
    [x, y]: [[f64; 2]; 2],
    [xstep, ystep]: [f64; 2],
    dark: bool,
    extra: impl FnOnce(&mut Frame, [f64; 2], [f64; 2]),
) -> Frame {
    let ppp = ui.ctx().pixels_per_point();
    let left = (inner.left() * ppp).round();
    let top = (inner.top() * ppp).round();
    let viewport_px = [
        ((inner.right() * ppp).round() - left).max(1.0),
        ((inner.bottom() * ppp).round() - top).max(1.0),
    ];
    let mut frame = Frame::new(viewport_px, ppp, x, y);
    let grid_rgb = if dark { 0.05 } else { 0.75 };
    frame.grid = Some(Grid {
        spacing: [xstep, if spec.log_y { ystep.max(1.0) } else { ystep }],
        color: [grid_rgb, grid_rgb, grid_rgb, 1.0],
        width_px: 1.0,
    });
    frame.markers = spec
        .markers_x
        .iter()
        .map(|&x| Marker {
            x,
            color: MARKER_COLOR,
            width_px: 2.0,
        })
        .collect();
    frame.bands = spec
        .bands
        .iter()
        .map(|b| Band {
            x0: b[0],
            x1: b[1],
            color: BAND_COLOR,
            y_px: None,
        })
        .collect();
    frame.bands.extend(row_bands(spec.band_rows, ppp));
    extra(&mut frame, x, y);
    frame
}

/// The frame, ticks and their labels on both axes, the axis label and the title.
fn axes(
    painter: &egui::Painter,
    rect: Rect,
    inner: Rect,
    spec: &PlotSpec<'_>,
    [x, y]: [[f64; 2]; 2],
    [xstep, ystep]: [f64; 2],
    [text_color, axis_color]: [Color32; 2],
) {
    let inner_w = f64::from(inner.width().max(1.0));
    let inner_h = f64::from(inner.height().max(1.0));
    let font = FontId::proportional(11.0);
    let to_px_x = |v: f64| inner.left() + ((v - x[0]) / (x[1] - x[0]) * inner_w) as f32;
    let to_px_y = |v: f64| inner.bottom() - ((v - y[0]) / (y[1] - y[0]) * inner_h) as f32;
    painter.rect_stroke(
        inner,
        0.0,
        Stroke::new(1.0, axis_color),
        egui::StrokeKind::Inside,
    );
    let mut previous = String::new();
    for v in tick_values(x, xstep) {
        let px = to_px_x(v);
        let label = format_tick(v, xstep, false);
        if label == previous {
            continue;
        }
        painter.line_segment(
            [
                Pos2::new(px, inner.bottom()),
                Pos2::new(px, inner.bottom() + 4.0),
            ],
            Stroke::new(1.0, axis_color),
        );
        painter.text(
            Pos2::new(px, inner.bottom() + 5.0),
            Align2::CENTER_TOP,
            &label,
            font.clone(),
            text_color,
        );
        previous = label;
    }
    let ystep_ticks = if spec.log_y { ystep.max(1.0) } else { ystep };
    let mut previous = String::new();
    for v in tick_values(y, ystep_ticks) {
        let py = to_px_y(v);
        let label = format_tick(v, ystep_ticks, spec.log_y);
        if label == previous {
            continue;
        }
        painter.line_segment(
            [
                Pos2::new(inner.left() - 4.0, py),
                Pos2::new(inner.left(), py),
            ],
            Stroke::new(1.0, axis_color),
        );
        painter.text(
            Pos2::new(inner.left() - 6.0, py),
            Align2::RIGHT_CENTER,
            &label,
            font.clone(),
            text_color,
        );
        previous = label;
    }
    painter.text(
        Pos2::new(inner.center().x, rect.bottom() - 1.0),
        Align2::CENTER_BOTTOM,
        spec.x_label,
        font.clone(),
        text_color,
    );
    painter.text(
        Pos2::new(rect.left() + 2.0, rect.top() + 1.0),
        Align2::LEFT_TOP,
        format!("{}  [{}]", spec.title, spec.y_label),
        FontId::proportional(12.0),
        text_color,
    );
}

/// The legend's entries in rows: right-aligned on the title line where they fit beside the
/// title, otherwise in rows of their own under it (the plot starts below them), so that a
/// legend never covers the title or the curves (the plots', and the 3-D arm view's).
pub struct LegendLayout {
    galleys: Vec<(std::sync::Arc<egui::Galley>, Rgba)>,
    rows: Vec<Vec<usize>>,
    on_title_line: bool,
    right: f32,
    top: f32,
}

const LEGEND_ROW_PX: f32 = 14.0;

impl LegendLayout {
    /// The legend `entries` of the view in `rect` whose title line reads `title` (12 px, at the
    /// top left).
    pub fn new(
        painter: &egui::Painter,
        rect: Rect,
        title: &str,
        entries: &[(String, Rgba)],
    ) -> Self {
        let font = FontId::proportional(11.0);
        let text_color = painter.ctx().global_style().visuals.text_color();
        let title_galley =
            painter.layout_no_wrap(title.to_string(), FontId::proportional(12.0), text_color);
        let title_right = rect.left() + 2.0 + title_galley.size().x + 8.0;
        let galleys: Vec<_> = entries
            .iter()
            .map(|(label, color)| {
                (
                    painter.layout_no_wrap(label.clone(), font.clone(), text_color),
                    *color,
                )
            })
            .collect();
        let total: f32 = galleys.iter().map(|(g, _)| Self::entry_w(g)).sum();
        let on_title_line = rect.right() - RIGHT_PX - total >= title_right;
        let max_w = if on_title_line {
            f32::INFINITY
        } else {
            (rect.width() - RIGHT_PX - 4.0).max(40.0)
        };
        let mut rows: Vec<Vec<usize>> = vec![Vec::new()];
        let mut width = 0.0;
        for (i, (g, _)) in galleys.iter().enumerate().rev() {
            let w = Self::entry_w(g);
            if width + w > max_w && !rows.last().is_some_and(Vec::is_empty) {
                rows.push(Vec::new());
                width = 0.0;
            }
            width += w;
            if let Some(r) = rows.last_mut() {
                r.push(i);
            }
        }
        let top = if on_title_line {
            rect.top() + 3.0
        } else {
            rect.top() + TOP_PX
        };
        Self {
            galleys,
            rows,
            on_title_line,
            right: rect.right() - RIGHT_PX,
            top,
        }
    }

    fn entry_w(g: &std::sync::Arc<egui::Galley>) -> f32 {
        g.size().x + 26.0
    }

    /// Height taken from the plot for rows under the title.
    pub fn extra_top(&self) -> f32 {
        if self.on_title_line || self.galleys.is_empty() {
            0.0
        } else {
            LEGEND_ROW_PX * self.rows.len() as f32 + 2.0
        }
    }

    pub fn paint(&self, painter: &egui::Painter, text_color: Color32) {
        for (r, row) in self.rows.iter().enumerate() {
            let y = self.top + r as f32 * LEGEND_ROW_PX;
            let mut lx = self.right;
            for i in row {
                let (galley, color) = &self.galleys[*i];
                lx -= galley.size().x;
                painter.galley(Pos2::new(lx, y), galley.clone(), text_color);
                lx -= 16.0;
                painter.line_segment(
                    [Pos2::new(lx, y + 6.0), Pos2::new(lx + 12.0, y + 6.0)],
                    Stroke::new(3.0, to_color32(*color)),
                );
                lx -= 10.0;
            }
        }
    }
}

/// Bounds of several curves together (`None` when none has samples).
pub fn union_bounds(
    store: &crate::series::SeriesStore,
    keys: &[crate::series::SeriesKey],
) -> Option<([f64; 2], [f64; 2])> {
    let mut out: Option<([f64; 2], [f64; 2])> = None;
    for k in keys {
        if let Some((lo, hi)) = store.bounds(*k) {
            let b = (
                [f64::from(lo[0]), f64::from(hi[0])],
                [f64::from(lo[1]), f64::from(hi[1])],
            );
            out = Some(match out {
                None => b,
                Some(o) => (
                    [o.0[0].min(b.0[0]), o.0[1].max(b.0[1])],
                    [o.1[0].min(b.1[0]), o.1[1].max(b.1[1])],
                ),
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each run's intervals in a row of its own colour, the rows one under the other and
    /// apart, scaled with the display's pixels per point.
    #[test]
    fn band_rows_stack_one_run_a_row() {
        let a = [1.0, 0.0, 0.0, 1.0];
        let b = [0.0, 0.0, 1.0, 1.0];
        let rows = vec![
            (a, vec![[0.1, 0.2], [0.5, 0.6]]),
            (b, Vec::new()),
            (b, vec![[0.3, 0.4]]),
        ];
        let bands = row_bands(&rows, 2.0);
        assert_eq!(bands.len(), 3);
        assert_eq!(bands[0].y_px, bands[1].y_px);
        let [top0, bottom0] = bands[0].y_px.unwrap();
        let [top2, bottom2] = bands[2].y_px.unwrap();
        assert_eq!(bottom0 - top0, 2.0 * BAND_ROW_PX);
        assert_eq!(bottom2 - top2, 2.0 * BAND_ROW_PX);
        // The third row, under the (empty) second.
        assert_eq!(top2 - top0, 2.0 * 2.0 * (BAND_ROW_PX + BAND_ROW_GAP_PX));
        assert_eq!(&bands[0].color[..3], &a[..3]);
        assert_eq!(&bands[2].color[..3], &b[..3]);
        assert_eq!((bands[2].x0, bands[2].x1), (0.3, 0.4));
    }

    /// A legend that fits beside its title stays on the title line; one too wide for it goes
    /// in rows under the title (the view starts below them), never over it.
    #[test]
    fn a_legend_too_wide_for_its_title_line_goes_under_it() {
        let ctx = egui::Context::default();
        let mut extra = (f32::NAN, f32::NAN, 0);
        let mut output = ctx.run_ui(egui::RawInput::default(), |ui| {
            let painter = ui.painter();
            let rect = Rect::from_min_size(Pos2::ZERO, Vec2::new(450.0, 300.0));
            let title = "Arm (3-D)  [m, grid 0.1 m]";
            let short = LegendLayout::new(painter, rect, title, &[("tip".into(), [1.0; 4])]);
            let runs: Vec<(String, Rgba)> = [
                "computed torque",
                "computed torque, 2 kg payload",
                "PD + gravity",
                "PD + gravity, 2 kg payload",
            ]
            .iter()
            .map(|l| ((*l).to_string(), [1.0; 4]))
            .collect();
            let long = LegendLayout::new(painter, rect, title, &runs);
            extra = (short.extra_top(), long.extra_top(), long.rows.len());
        });
        // The font atlas the layouts made (nothing draws it here).
        output.textures_delta.clear();
        assert_eq!(extra.0, 0.0, "one entry fits beside the title");
        assert!(extra.2 >= 2, "four long labels in {} rows", extra.2);
        assert_eq!(extra.1, LEGEND_ROW_PX * extra.2 as f32 + 2.0);
    }
}
