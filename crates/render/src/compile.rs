//! The frame compiler: a [`Frame`] (what a view shows, in world coordinates) turned into one
//! view's draw list and the bytes of its buffers — shape instances, polyline vertices, draw
//! uniforms — clipped, bounded and colour-encoded for the target, without touching the GPU.
//! [`crate::Renderer`] uploads what it compiles and records the draws.

use bytemuck::{Pod, Zeroable};

use crate::frame::{Frame, Grid, Length, Outline, Rgba, Transform2};
use crate::trace::{TraceId, TraceSet};

/// Most grid lines a frame draws on one axis (also at most one every 2 px).
pub const MAX_GRID_LINES_PER_AXIS: usize = 4096;

/// Per-draw uniform; one 256-byte-aligned slot per draw call (dynamic offset).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub(crate) struct DrawUniform {
    pub(crate) scale_offset: [f32; 4],
    pub(crate) color: [f32; 4],
    pub(crate) params: [f32; 4],
    pub(crate) extra: [f32; 4],
}

/// One shape instance, in pixels.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub(crate) struct ShapeInstance {
    a: [f32; 2],
    b: [f32; 2],
    /// radius px, outline width px, kind (0 capsule, 1 rectangle), unused.
    shape: [f32; 4],
    fill: [f32; 4],
    outline: [f32; 4],
}

const KIND_CAPSULE: f32 = 0.0;
const KIND_RECT: f32 = 1.0;

/// Bytes of one immediate polyline vertex, `[x_px, y_px, distance_px]`.
pub(crate) const POLY_VERTEX_BYTES: u64 = 12;
/// Each viewport side is clamped to `1..=MAX_VIEWPORT_PX` (larger than any wgpu texture).
const MAX_VIEWPORT_PX: f32 = 65536.0;
/// Background strips reach this far (px) beyond the viewport's edges; what lies farther out is
/// clipped off.
const FRINGE_PX: f32 = 4.0;
/// Disc and capsule radii are clamped to this (px), so that the shader's squared distances stay
/// finite in f32.
const MAX_RADIUS_PX: f32 = 1.0e6;
/// Line half widths are clamped to this (px), for the same reason.
const MAX_HALF_WIDTH_PX: f32 = 1.0e4;

#[derive(Clone, Debug)]
pub(crate) enum DrawCmd {
    Shapes {
        slot: u32,
        instances: std::ops::Range<u32>,
    },
    Polyline {
        slot: u32,
        first_vertex: u64,
        segments: u32,
    },
    Trace {
        slot: u32,
        id: TraceId,
        level: usize,
        first_point: u64,
        segments: u32,
    },
}

/// One view's frame being assembled, with the limits that keep its buffers valid.
pub(crate) struct Batch {
    /// Viewport size in px, each side in `1..=MAX_VIEWPORT_PX`.
    vp: [f32; 2],
    pub(crate) uniforms: Vec<DrawUniform>,
    pub(crate) shapes: Vec<ShapeInstance>,
    pub(crate) poly_vertices: Vec<[f32; 3]>,
    pub(crate) draws: Vec<DrawCmd>,
    max_uniforms: usize,
    max_shapes: usize,
    max_poly_vertices: usize,
}

impl Batch {
    fn new(vp: [f32; 2], max_buffer_bytes: u64, uniform_stride: u64) -> Self {
        let count = |bytes: u64, item: u64| {
            usize::try_from((bytes / item).min(u64::from(u32::MAX))).unwrap_or(usize::MAX)
        };
        Self {
            vp,
            uniforms: Vec::new(),
            shapes: Vec::new(),
            poly_vertices: Vec::new(),
            draws: Vec::new(),
            // Dynamic offsets are u32.
            max_uniforms: count(max_buffer_bytes.min(u64::from(u32::MAX)), uniform_stride),
            max_shapes: count(max_buffer_bytes, size_of::<ShapeInstance>() as u64),
            max_poly_vertices: count(max_buffer_bytes, POLY_VERTEX_BYTES),
        }
    }

    /// Adds a shape instance unless the shape buffer is full.
    fn push_shape(&mut self, shape: ShapeInstance) {
        if self.shapes.len() < self.max_shapes {
            self.shapes.push(shape);
        }
    }

    /// Adds a draw uniform; its slot, or `None` when the uniform buffer is full.
    fn push_uniform(&mut self, uniform: DrawUniform) -> Option<u32> {
        if self.uniforms.len() >= self.max_uniforms {
            return None;
        }
        self.uniforms.push(uniform);
        u32::try_from(self.uniforms.len() - 1).ok()
    }

    /// Records one draw of the shape instances pushed since `start`, if any.
    fn shapes_draw(&mut self, start: usize) {
        let (start, end) = (start as u32, self.shapes.len() as u32);
        if end > start {
            self.draws.push(DrawCmd::Shapes {
                slot: 0,
                instances: start..end,
            });
        }
    }
}

/// What a frame is compiled for: the target's colour encoding and the device's limits.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FrameCompiler {
    /// Colours are given in linear space; a non-sRGB target gets them sRGB-encoded.
    pub(crate) encode_srgb: bool,
    /// The device's `max_buffer_size`: no per-frame buffer grows beyond it.
    pub(crate) max_buffer_bytes: u64,
    /// Bytes between draw uniforms (the device's uniform offset alignment).
    pub(crate) uniform_stride: u64,
}

impl FrameCompiler {
    /// One view's frame, compiled: its draws and the contents of its buffers. `traces` are
    /// the GPU-resident traces the frame's [`crate::TraceDraw`]s name (only their CPU-side
    /// extents are read).
    pub(crate) fn compile(&self, frame: &Frame, traces: &TraceSet) -> Batch {
        let vp = [
            viewport_side_px(frame.viewport_px[0]),
            viewport_side_px(frame.viewport_px[1]),
        ];
        let mut batch = Batch::new(vp, self.max_buffer_bytes, self.uniform_stride);
        // Slot 0: shapes (already in pixels).
        batch.push_uniform(DrawUniform {
            scale_offset: [1.0, 1.0, 0.0, 0.0],
            color: [0.0; 4],
            params: [vp[0], vp[1], 0.0, 0.0],
            extra: [1.0, 0.0, 0.0, 0.0],
        });
        self.background(frame, &mut batch);
        self.trace_draws(frame, traces, &mut batch);
        self.polyline_draws(frame, &mut batch);
        self.foreground(frame, &mut batch);
        batch
    }

    /// Background shapes: bands, grid, markers (one draw).
    fn background(&self, frame: &Frame, batch: &mut Batch) {
        let t = &frame.screen_from_world;
        let vp = batch.vp;
        for band in &frame.bands {
            let x0 = t.apply([band.x0, 0.0])[0] as f32;
            let x1 = t.apply([band.x1, 0.0])[0] as f32;
            let shape = strip(0, x0, x1, vp, self.color(band.color));
            if let Some(s) = band
                .y_px
                .map_or(shape, |rows| shape.and_then(|s| in_rows(s, rows, vp)))
            {
                batch.push_shape(s);
            }
        }
        if let Some(grid) = &frame.grid {
            self.grid(grid, t, batch);
        }
        for marker in &frame.markers {
            let x = t.apply([marker.x, 0.0])[0] as f32;
            let r = 0.5 * marker.width_px;
            if !r.is_finite() {
                continue;
            }
            if let Some(s) = strip(0, x - r, x + r, vp, self.color(marker.color)) {
                batch.push_shape(s);
            }
        }
        batch.shapes_draw(0);
    }

    /// Grid lines at the multiples of the spacing inside the view, on each axis.
    fn grid(&self, grid: &Grid, t: &Transform2, batch: &mut Batch) {
        let vp = batch.vp;
        let r = 0.5 * grid.width_px;
        if !r.is_finite() {
            return;
        }
        let c = self.color(grid.color);
        let world_lo = t.invert([0.0, f64::from(vp[1])]);
        let world_hi = t.invert([f64::from(vp[0]), 0.0]);
        for axis in 0..2 {
            let lo = world_lo[axis].min(world_hi[axis]);
            let hi = world_lo[axis].max(world_hi[axis]);
            // At most one line every 2 px: a denser grid would only fill the view.
            let max_lines = ((vp[axis] / 2.0) as usize).clamp(1, MAX_GRID_LINES_PER_AXIS);
            for p in grid_positions(lo, hi, grid.spacing[axis], max_lines) {
                let mut world = [0.0; 2];
                world[axis] = p;
                let px = t.apply(world)[axis] as f32;
                if let Some(s) = strip(axis, px - r, px + r, vp, c) {
                    batch.push_shape(s);
                }
            }
        }
    }

    /// One draw per visible GPU-resident trace.
    fn trace_draws(&self, frame: &Frame, traces: &TraceSet, batch: &mut Batch) {
        let t = &frame.screen_from_world;
        let vp = batch.vp;
        for td in &frame.traces {
            let Some(trace) = traces.get(td.id) else {
                continue;
            };
            // px = local_x * sx + ox for trace-local x, composed in f64.
            let sx = td.x_scale * t.scale[0];
            let ox =
                (f64::from(trace.origin[0]) * td.x_scale + td.x_offset) * t.scale[0] + t.offset[0];
            let sy = t.scale[1];
            let oy = f64::from(trace.origin[1]) * sy + t.offset[1];
            let scale_offset = [sx as f32, sy as f32, ox as f32, oy as f32];
            if !(scale_offset.iter().all(|v| v.is_finite()) && td.width_px.is_finite()) {
                continue;
            }
            let local_x0 = (0.0 - ox) / sx;
            let local_x1 = (f64::from(vp[0]) - ox) / sx;
            let Some(span) = trace.span(local_x0, local_x1, sx) else {
                continue;
            };
            let (half_width, coverage) = line_width(td.width_px);
            let Some(slot) = batch.push_uniform(DrawUniform {
                scale_offset,
                color: self.color(td.color),
                params: [vp[0], vp[1], half_width, 0.0],
                extra: [coverage, 0.0, 0.0, 0.0],
            }) else {
                return;
            };
            let segments = span.points.end - span.points.start - 1;
            batch.draws.push(DrawCmd::Trace {
                slot,
                id: td.id,
                level: span.level,
                first_point: span.points.start,
                segments: u32::try_from(segments).unwrap_or(u32::MAX),
            });
        }
    }

    /// Immediate polylines, transformed to pixels here (with the distance along the line); one
    /// draw per run of segments inside the view.
    fn polyline_draws(&self, frame: &Frame, batch: &mut Batch) {
        let t = &frame.screen_from_world;
        let vp = batch.vp;
        for line in &frame.polylines {
            if line.points.len() < 2 || !line.width_px.is_finite() {
                continue;
            }
            // A clipped polyline writes at most two vertices a segment.
            if batch.poly_vertices.len() + 2 * line.points.len() > batch.max_poly_vertices {
                continue;
            }
            let (half_width, coverage) = line_width(line.width_px);
            let dash_px = line
                .dash_px
                .filter(|d| d.is_finite())
                .unwrap_or(0.0)
                .max(0.0);
            let Some(slot) = batch.push_uniform(DrawUniform {
                scale_offset: [1.0, 1.0, 0.0, 0.0],
                color: self.color(line.color),
                params: [vp[0], vp[1], half_width, dash_px],
                extra: [coverage, 0.0, 0.0, 0.0],
            }) else {
                return;
            };
            let runs = push_polyline(
                t,
                &line.points,
                vp,
                f64::from(half_width) + 2.0,
                2.0 * f64::from(dash_px),
                &mut batch.poly_vertices,
            );
            for (first_vertex, segments) in runs {
                batch.draws.push(DrawCmd::Polyline {
                    slot,
                    first_vertex,
                    segments,
                });
            }
        }
    }

    /// Foreground shapes: capsules, then discs (one draw).
    fn foreground(&self, frame: &Frame, batch: &mut Batch) {
        let t = &frame.screen_from_world;
        let vp = batch.vp;
        let start = batch.shapes.len();
        for c in &frame.capsules {
            if let Some(s) = self.clipped_capsule(t, [c.a, c.b], c.radius, c.color, c.outline, vp) {
                batch.push_shape(s);
            }
        }
        for d in &frame.discs {
            let ends = [d.centre, d.centre];
            if let Some(s) = self.clipped_capsule(t, ends, d.radius, d.fill, d.outline, vp) {
                batch.push_shape(s);
            }
        }
        batch.shapes_draw(start);
    }

    /// A capsule in pixels, its segment clipped to the viewport grown by the radius and the
    /// anti-aliasing fringe (the part cut off is invisible); `None` when it is out of view or
    /// a coordinate or the radius is not finite. Radii are clamped to `MAX_RADIUS_PX`.
    fn clipped_capsule(
        &self,
        t: &Transform2,
        ends: [[f32; 2]; 2],
        radius: Length,
        fill: Rgba,
        outline: Option<Outline>,
        vp: [f32; 2],
    ) -> Option<ShapeInstance> {
        let r = radius.to_px(t);
        if !r.is_finite() {
            return None;
        }
        let r = r.clamp(0.0, MAX_RADIUS_PX);
        let a = t.apply([f64::from(ends[0][0]), f64::from(ends[0][1])]);
        let b = t.apply([f64::from(ends[1][0]), f64::from(ends[1][1])]);
        let m = f64::from(r) + 2.0;
        let (t0, t1) = clip_segment(a, b, [-m, -m], [f64::from(vp[0]) + m, f64::from(vp[1]) + m])?;
        let pa = px_f32(lerp(a, b, t0))?;
        let pb = px_f32(lerp(a, b, t1))?;
        Some(self.capsule(pa, pb, r, fill, outline))
    }

    fn color(&self, c: Rgba) -> [f32; 4] {
        if self.encode_srgb {
            [
                srgb_from_linear(c[0]),
                srgb_from_linear(c[1]),
                srgb_from_linear(c[2]),
                c[3],
            ]
        } else {
            c
        }
    }

    fn capsule(
        &self,
        a: [f32; 2],
        b: [f32; 2],
        radius_px: f32,
        fill: Rgba,
        outline: Option<Outline>,
    ) -> ShapeInstance {
        // An outline wider than the radius plus the fringe covers the whole shape anyway.
        let (ow, oc) = outline.map_or((0.0, [0.0; 4]), |o| {
            (o.width_px.max(0.0).min(radius_px + 1.0), o.color)
        });
        ShapeInstance {
            a,
            b,
            shape: [radius_px.max(0.0), ow, KIND_CAPSULE, 0.0],
            fill: self.color(fill),
            outline: self.color(oc),
        }
    }
}

fn rect(a: [f32; 2], b: [f32; 2], color: [f32; 4]) -> ShapeInstance {
    ShapeInstance {
        a,
        b,
        shape: [0.0, 0.0, KIND_RECT, 0.0],
        fill: color,
        outline: [0.0; 4],
    }
}

/// Half width in px and coverage scale: lines thinner than 1 px are drawn 1 px wide, fainter.
fn line_width(width_px: f32) -> (f32, f32) {
    let w = if width_px.is_nan() {
        0.0
    } else {
        width_px.clamp(0.0, 2.0 * MAX_HALF_WIDTH_PX)
    };
    if w < 1.0 {
        (0.5, w)
    } else {
        (0.5 * w, 1.0)
    }
}

/// A viewport side in px, in `1..=MAX_VIEWPORT_PX` (NaN gives 1).
fn viewport_side_px(side_px: f32) -> f32 {
    if side_px.is_nan() {
        1.0
    } else {
        side_px.clamp(1.0, MAX_VIEWPORT_PX)
    }
}

/// A full-height (`axis` 0) or full-width (`axis` 1) strip between the pixel coordinates `c0` and
/// `c1` on that axis, clipped to the viewport plus [`FRINGE_PX`]; `None` when it lies outside or
/// a coordinate is NaN.
fn strip(axis: usize, c0: f32, c1: f32, vp: [f32; 2], color: [f32; 4]) -> Option<ShapeInstance> {
    if c0.is_nan() || c1.is_nan() {
        return None;
    }
    let lo = c0.min(c1).max(-FRINGE_PX);
    let hi = c0.max(c1).min(vp[axis] + FRINGE_PX);
    if lo > hi {
        return None;
    }
    Some(if axis == 0 {
        rect([lo, -FRINGE_PX], [hi, vp[1] + FRINGE_PX], color)
    } else {
        rect([-FRINGE_PX, lo], [vp[0] + FRINGE_PX, hi], color)
    })
}

/// A full-height strip cut to the rows `[top, bottom]` (px from the top edge), clipped to the
/// viewport; `None` when the rows are not finite or fall outside it.
fn in_rows(mut s: ShapeInstance, [top, bottom]: [f32; 2], vp: [f32; 2]) -> Option<ShapeInstance> {
    if !(top.is_finite() && bottom.is_finite()) {
        return None;
    }
    let lo = top.min(bottom).max(-FRINGE_PX);
    let hi = top.max(bottom).min(vp[1] + FRINGE_PX);
    if lo > hi {
        return None;
    }
    s.a[1] = lo;
    s.b[1] = hi;
    Some(s)
}

/// World positions `k · spacing` (integer `k`) of the grid lines in `[lo, hi]`, in increasing
/// order; none when the spacing is not positive and finite, when the range is not finite, when
/// there would be more than `max_lines`, or when `|k|` reaches 2^52 (consecutive lines would no
/// longer be distinct f64 values). The count is computed before any line is made, so this is
/// bounded for any input.
fn grid_positions(lo: f64, hi: f64, spacing: f64, max_lines: usize) -> Vec<f64> {
    if !(spacing > 0.0 && spacing.is_finite() && lo.is_finite() && hi.is_finite() && lo <= hi) {
        return Vec::new();
    }
    let first = (lo / spacing).ceil();
    let last = (hi / spacing).floor();
    let max_index = 2f64.powi(52);
    // Also false for an infinite quotient (a tiny spacing).
    if !(first.abs() < max_index && last.abs() < max_index) {
        return Vec::new();
    }
    let count = last - first + 1.0;
    if count > max_lines as f64 {
        return Vec::new();
    }
    // One candidate more than counted: `hi / spacing` may have rounded down; `k · spacing <= hi`
    // decides, as it did when this was an open loop.
    let candidates = count.max(0.0) as usize + 1;
    (0..candidates)
        .map(|i| (first + i as f64) * spacing)
        .take_while(|&p| p <= hi)
        .collect()
}

/// Liang–Barsky: the parameters `0 <= t0 <= t1 <= 1` of the part of the segment `a`–`b` inside the
/// box `[lo, hi]`, or `None` when it misses the box. Inputs must be finite.
fn clip_segment(a: [f64; 2], b: [f64; 2], lo: [f64; 2], hi: [f64; 2]) -> Option<(f64, f64)> {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for axis in 0..2 {
        let d = b[axis] - a[axis];
        for (p, q) in [(-d, a[axis] - lo[axis]), (d, hi[axis] - a[axis])] {
            if p == 0.0 {
                if q < 0.0 {
                    return None;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
    }
    (t0 <= t1 && t0.is_finite() && t1.is_finite()).then_some((t0, t1))
}

/// The point at parameter `s` on `a`–`b`, exactly `a` at 0 and `b` at 1.
fn lerp(a: [f64; 2], b: [f64; 2], s: f64) -> [f64; 2] {
    if s == 0.0 {
        a
    } else if s == 1.0 {
        b
    } else {
        [a[0] + (b[0] - a[0]) * s, a[1] + (b[1] - a[1]) * s]
    }
}

/// A pixel position in f32, `None` unless both coordinates are finite there.
fn px_f32(p: [f64; 2]) -> Option<[f32; 2]> {
    let q = [p[0] as f32, p[1] as f32];
    (q[0].is_finite() && q[1].is_finite()).then_some(q)
}

fn is_finite2(p: [f64; 2]) -> bool {
    p[0].is_finite() && p[1].is_finite()
}

/// Appends a polyline's pixel-space vertices `[x, y, distance along the line]` to `out`, clipped
/// to the viewport grown by `margin_px`; returns each run's first vertex and segment count.
///
/// A polyline inside the box is one run, its distances summed in f32 from its first point.
/// Otherwise segments are clipped in f64 (non-finite points end a run), a clipped-off part starts
/// a new run, and each run starts at the distance along the whole line reduced modulo the dash
/// period (`dash_period_px`, 0 for solid lines), so that dashes keep their phase and distances stay
/// small. At most two vertices are written per segment.
fn push_polyline(
    t: &Transform2,
    points: &[[f32; 2]],
    vp: [f32; 2],
    margin_px: f64,
    dash_period_px: f64,
    out: &mut Vec<[f32; 3]>,
) -> Vec<(u64, u32)> {
    let px: Vec<[f64; 2]> = points
        .iter()
        .map(|p| t.apply([f64::from(p[0]), f64::from(p[1])]))
        .collect();
    let lo = [-margin_px, -margin_px];
    let hi = [f64::from(vp[0]) + margin_px, f64::from(vp[1]) + margin_px];
    let inside = |p: [f64; 2]| (0..2).all(|i| p[i] >= lo[i] && p[i] <= hi[i]);
    if px.iter().all(|&p| inside(p)) {
        let first = out.len() as u64;
        let mut dist = 0.0f32;
        let mut prev: Option<glam::Vec2> = None;
        for p in points {
            let q = glam::Vec2::from(t.apply_f32(*p));
            if let Some(pr) = prev {
                dist += q.distance(pr);
            }
            out.push([q.x, q.y, dist]);
            prev = Some(q);
        }
        return vec![(first, (px.len() - 1) as u32)];
    }

    let phase = |d: f64| {
        let r = if dash_period_px > 0.0 {
            d.rem_euclid(dash_period_px)
        } else {
            0.0
        };
        if r.is_finite() {
            r
        } else {
            0.0
        }
    };
    let mut runs = Vec::new();
    let mut run_first: Option<usize> = None;
    let mut close = |run_first: &mut Option<usize>, len: usize| {
        if let Some(first) = run_first.take() {
            if len > first + 1 {
                runs.push((first as u64, (len - first - 1) as u32));
            }
        }
    };
    // Distance along the unclipped line at the current segment's start, and at the current
    // run's last vertex; whether that vertex is the current segment's start.
    let mut along = 0.0f64;
    let mut run_dist = 0.0f64;
    let mut continues = false;
    for w in px.windows(2) {
        let (a, b) = (w[0], w[1]);
        let clipped = (is_finite2(a) && is_finite2(b))
            .then(|| clip_segment(a, b, lo, hi))
            .flatten()
            .and_then(|(t0, t1)| {
                let (s, e) = (lerp(a, b, t0), lerp(a, b, t1));
                (is_finite2(s) && is_finite2(e)).then_some((t0, t1, s, e))
            });
        let seg_len = (b[0] - a[0]).hypot(b[1] - a[1]);
        if let Some((t0, t1, s, e)) = clipped {
            if !(continues && t0 == 0.0) {
                close(&mut run_first, out.len());
                run_first = Some(out.len());
                run_dist = phase(along + t0 * seg_len);
                out.push([s[0] as f32, s[1] as f32, run_dist as f32]);
            }
            run_dist += (e[0] - s[0]).hypot(e[1] - s[1]);
            out.push([e[0] as f32, e[1] as f32, run_dist as f32]);
            continues = t1 == 1.0;
        } else {
            close(&mut run_first, out.len());
            continues = false;
        }
        along += seg_len;
        if !along.is_finite() {
            along = 0.0;
        }
    }
    close(&mut run_first, out.len());
    runs
}

pub(crate) fn srgb_from_linear(c: f32) -> f32 {
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_positions_match_the_open_loop_for_ordinary_ranges() {
        for (lo, hi, spacing) in [(0.0f64, 10.0, 1.0), (-2.0, 2.0, 0.5), (0.05, 0.95, 0.1)] {
            let mut expected = Vec::new();
            let mut k = (lo / spacing).ceil();
            while k * spacing <= hi {
                expected.push(k * spacing);
                k += 1.0;
            }
            assert_eq!(grid_positions(lo, hi, spacing, 100), expected);
        }
    }

    #[test]
    fn grid_positions_are_bounded_for_any_input() {
        let values = [
            0.0,
            -0.0,
            1e-300,
            -1e-300,
            1e-6,
            1.0,
            3e9,
            1e15,
            -1e15,
            1e300,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        for &lo in &values {
            for &hi in &values {
                for &spacing in &values {
                    let lines = grid_positions(lo, hi, spacing, 64);
                    assert!(lines.len() <= 65, "{lo} {hi} {spacing}: {}", lines.len());
                    assert!(lines.iter().all(|p| p.is_finite() && *p <= hi));
                }
            }
        }
        // The case that never terminated: values near 3e9, a range of 1e-6 (|k| > 2^53).
        assert!(grid_positions(3e9, 3e9 + 1e-6, 1e-7, 100).is_empty());
        // Too dense: skipped, not truncated.
        assert!(grid_positions(0.0, 1000.0, 1.0, 100).is_empty());
    }

    #[test]
    fn clip_segment_keeps_the_inside_part() {
        let (lo, hi) = ([0.0, 0.0], [10.0, 10.0]);
        assert_eq!(
            clip_segment([1.0, 1.0], [9.0, 9.0], lo, hi),
            Some((0.0, 1.0))
        );
        assert_eq!(
            clip_segment([-10.0, 5.0], [20.0, 5.0], lo, hi),
            Some((1.0 / 3.0, 2.0 / 3.0))
        );
        assert_eq!(clip_segment([-10.0, 20.0], [-5.0, 30.0], lo, hi), None);
        assert_eq!(
            clip_segment([5.0, 5.0], [5.0, 5.0], lo, hi),
            Some((0.0, 1.0))
        );
        assert_eq!(clip_segment([50.0, 5.0], [50.0, 5.0], lo, hi), None);
        let (t0, t1) = clip_segment([-1e300, 5.0], [1e300, 5.0], lo, hi).unwrap();
        assert!(t0 > 0.0 && t1 < 1.0 && t0 <= t1);
    }

    #[test]
    fn strips_are_clipped_and_non_finite_ones_dropped() {
        let vp = [100.0, 50.0];
        let c = [1.0; 4];
        assert!(strip(0, f32::NAN, 3.0, vp, c).is_none());
        assert!(strip(0, -20.0, -10.0, vp, c).is_none());
        assert!(strip(0, f32::INFINITY, f32::INFINITY, vp, c).is_none());
        let s = strip(0, f32::NEG_INFINITY, f32::INFINITY, vp, c).unwrap();
        assert_eq!((s.a, s.b), ([-FRINGE_PX, -FRINGE_PX], [104.0, 54.0]));
        let s = strip(1, 12.0, 10.0, vp, c).unwrap();
        assert_eq!((s.a, s.b), ([-FRINGE_PX, 10.0], [104.0, 12.0]));
        // A band's rows: cut, clipped, or dropped when outside or not finite.
        let full = strip(0, 10.0, 20.0, vp, c).unwrap();
        let s = in_rows(full, [7.0, 3.0], vp).unwrap();
        assert_eq!((s.a, s.b), ([10.0, 3.0], [20.0, 7.0]));
        let s = in_rows(full, [40.0, 1e9], vp).unwrap();
        assert_eq!((s.a, s.b), ([10.0, 40.0], [20.0, 54.0]));
        assert!(in_rows(full, [60.0, 70.0], vp).is_none());
        assert!(in_rows(full, [f32::NAN, 3.0], vp).is_none());
    }

    #[test]
    fn polylines_split_at_non_finite_points_and_clip_far_ones() {
        let t = Transform2::IDENTITY;
        let vp = [100.0, 100.0];
        let mut out = Vec::new();
        let pts = [
            [10.0, 10.0],
            [20.0, 10.0],
            [f32::NAN, 0.0],
            [30.0, 30.0],
            [40.0, 30.0],
        ];
        let runs = push_polyline(&t, &pts, vp, 3.0, 0.0, &mut out);
        assert_eq!(runs, vec![(0, 1), (2, 1)]);
        assert!(out.iter().flatten().all(|v| v.is_finite()));

        out.clear();
        let pts = [[50.0, 50.0], [3e38, 50.0], [-3e38, 50.0], [50.0, 60.0]];
        let runs = push_polyline(&t, &pts, vp, 3.0, 20.0, &mut out);
        assert_eq!(runs.len(), 3);
        assert!(out.iter().flatten().all(|v| v.is_finite() && v.abs() < 1e3));
    }
}
