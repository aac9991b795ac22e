//! `Renderer::prepare` is bounded for any frame: huge offsets with tiny ranges, NaN and infinite
//! ranges, zero, negative, NaN or denormal grid spacings, huge viewports and non-finite shapes
//! all return, with a shape and draw count bounded by the frame's own contents, and no wgpu
//! validation error when the frame is drawn.
//!
//! The regression: a plot of values near 3e9 over a range of 1e-6 made the grid loop
//! `while k * spacing <= hi { k += 1.0 }` spin forever (`k + 1 == k` beyond 2^53) and the app ran
//! out of memory.
//!
//! Needs a wgpu adapter, like `offscreen.rs` (Vulkan/lavapipe or GL/llvmpipe will do).
// Test helpers: a failed unwrap is a failed test (clippy.toml only exempts #[test] fns).
#![allow(clippy::unwrap_used)]

mod common;

use std::sync::{Mutex, OnceLock};

use brazo_render::{
    Band, Capsule, Disc, Frame, Grid, Length, Marker, Outline, Polyline, Renderer, TraceDraw,
    TraceId, Transform2, ViewId,
};
use proptest::prelude::*;

const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const VIEW: ViewId = ViewId(7);
/// The draw target: small, whatever the frame's viewport (the shaders scale to it).
const TARGET_PX: u32 = 64;
const TRACE_POINTS: usize = 5000;

struct Gpu {
    device: wgpu::Device,
    queue: wgpu::Queue,
    target: wgpu::TextureView,
}

fn gpu() -> &'static Gpu {
    static GPU: OnceLock<Gpu> = OnceLock::new();
    GPU.get_or_init(|| {
        let (device, queue) = common::device("brazo-render frame bounds", |l| l);
        let target = device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some("frame bounds target"),
                size: wgpu::Extent3d {
                    width: TARGET_PX,
                    height: TARGET_PX,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            })
            .create_view(&wgpu::TextureViewDescriptor::default());
        Gpu {
            device,
            queue,
            target,
        }
    })
}

/// One renderer for all cases (views and buffers are reused as in the app), with one monotonic
/// and one non-monotonic trace.
fn renderer() -> &'static Mutex<(Renderer, [TraceId; 2])> {
    static RENDERER: OnceLock<Mutex<(Renderer, [TraceId; 2])>> = OnceLock::new();
    RENDERER.get_or_init(|| {
        let Gpu { device, queue, .. } = gpu();
        let mut renderer = Renderer::new(device, FORMAT, 1);
        let sine: Vec<[f32; 2]> = (0..TRACE_POINTS)
            .map(|i| {
                let x = i as f32 * 1e-3;
                [x, (x * 40.0).sin()]
            })
            .collect();
        let zigzag: Vec<[f32; 2]> = sine.iter().map(|p| [p[1], p[0]]).collect();
        let monotonic = renderer.create_trace(device, TRACE_POINTS);
        renderer.append_trace(device, queue, monotonic, &sine);
        let xy = renderer.create_trace(device, TRACE_POINTS);
        renderer.append_trace(device, queue, xy, &zigzag);
        Mutex::new((renderer, [monotonic, xy]))
    })
}

/// Draws `frame` and returns `(shapes, draws, polyline segments, trace segments)`; fails on a
/// wgpu validation error.
fn draw(frame: &Frame) -> (usize, usize, u64, u64) {
    let gpu = gpu();
    let mut guard = renderer()
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    let renderer = &mut guard.0;
    let scope = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
    renderer.render_to_view(
        &gpu.device,
        &gpu.queue,
        &gpu.target,
        [0.0, 0.0, 0.0, 1.0],
        VIEW,
        frame,
    );
    if let Some(error) = pollster::block_on(scope.pop()) {
        panic!("wgpu validation error: {error}\nframe: {frame:?}");
    }
    gpu.device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("poll");
    (
        renderer.shape_count(VIEW),
        renderer.draw_count(VIEW),
        renderer.polyline_segments(VIEW),
        renderer.trace_segments(VIEW),
    )
}

/// The most shapes and draws `prepare` may record for `frame`.
fn bounds(frame: &Frame) -> (usize, usize, u64, u64) {
    let side = |v: f32| {
        if v.is_nan() {
            1.0
        } else {
            v.clamp(1.0, 65536.0)
        }
    };
    let grid_lines: usize = frame.grid.map_or(0, |_| {
        frame
            .viewport_px
            .iter()
            .map(|&v| ((side(v) / 2.0) as usize).clamp(1, Renderer::MAX_GRID_LINES_PER_AXIS) + 1)
            .sum()
    });
    let shapes = frame.bands.len()
        + frame.markers.len()
        + frame.capsules.len()
        + frame.discs.len()
        + grid_lines;
    let polyline_points: usize = frame.polylines.iter().map(|l| l.points.len()).sum();
    let draws = 2 + frame.traces.len() + polyline_points;
    let trace_segments = (frame.traces.len() * TRACE_POINTS) as u64;
    (shapes, draws, polyline_points as u64, trace_segments)
}

fn check(frame: &Frame) {
    let (shapes, draws, poly, traces) = draw(frame);
    let (max_shapes, max_draws, max_poly, max_traces) = bounds(frame);
    assert!(shapes <= max_shapes, "{shapes} shapes > {max_shapes}");
    assert!(draws <= max_draws, "{draws} draws > {max_draws}");
    assert!(poly <= max_poly, "{poly} polyline segments > {max_poly}");
    assert!(
        traces <= max_traces,
        "{traces} trace segments > {max_traces}"
    );
}

/// f64s an adversary would pick, and ordinary ones.
fn wild_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -1e3f64..1e3,
        1 => proptest::num::f64::ANY,
        1 => prop::sample::select(vec![
            0.0,
            -0.0,
            1e-300,
            -1e-300,
            1e-6,
            3e9,
            1e15,
            -1e15,
            1e300,
            f64::MAX,
            f64::MIN_POSITIVE,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ]),
    ]
}

fn wild_f32() -> impl Strategy<Value = f32> {
    prop_oneof![
        4 => -1e3f32..1e3,
        1 => proptest::num::f32::ANY,
        1 => prop::sample::select(vec![
            0.0,
            1e-30,
            1e6,
            3e38,
            -3e38,
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
        ]),
    ]
}

/// A data range: an offset plus a span (tiny, huge, zero, reversed, non-finite), or two wild ends.
fn range() -> impl Strategy<Value = [f64; 2]> {
    let offset = prop::sample::select(vec![0.0, 3e9, 1e15, -1e15, 1e300]);
    let span = prop::sample::select(vec![
        1e-300,
        1e-6,
        1.0,
        1e3,
        -1.0,
        0.0,
        f64::NAN,
        f64::INFINITY,
    ]);
    prop_oneof![
        (offset, span).prop_map(|(o, s)| [o, o + s]),
        (wild_f64(), wild_f64()).prop_map(|(a, b)| [a, b]),
    ]
}

fn spacing() -> impl Strategy<Value = f64> {
    prop_oneof![
        prop::sample::select(vec![
            0.0,
            -1.0,
            1e-300,
            f64::NAN,
            f64::INFINITY,
            1e-7,
            0.1,
            1.0
        ]),
        wild_f64(),
    ]
}

fn point() -> impl Strategy<Value = [f32; 2]> {
    (wild_f32(), wild_f32()).prop_map(|(x, y)| [x, y])
}

fn length() -> impl Strategy<Value = Length> {
    prop_oneof![
        wild_f32().prop_map(Length::Px),
        wild_f32().prop_map(Length::World)
    ]
}

fn outline() -> impl Strategy<Value = Option<Outline>> {
    prop::option::of(wild_f32().prop_map(|width_px| Outline {
        color: [1.0, 1.0, 1.0, 1.0],
        width_px,
    }))
}

const COLOR: [f32; 4] = [0.5, 0.6, 0.7, 0.8];

prop_compose! {
    fn frame()(
        viewport_px in (1.0f32..4000.0, 1.0f32..4000.0),
        x in range(),
        y in range(),
        // Sometimes a transform of wild numbers instead of one fitted to the ranges.
        raw_transform in prop::option::weighted(0.2, (wild_f64(), wild_f64(), wild_f64(), wild_f64())),
        grid in prop::option::of((spacing(), spacing(), wild_f32())),
        markers in prop::collection::vec((wild_f64(), wild_f32()), 0..6),
        bands in prop::collection::vec((wild_f64(), wild_f64(), prop::option::of((wild_f32(), wild_f32()))), 0..6),
        polylines in prop::collection::vec(
            (prop::collection::vec(point(), 0..12), wild_f32(), prop::option::of(wild_f32())),
            0..4,
        ),
        discs in prop::collection::vec((point(), length(), outline()), 0..6),
        capsules in prop::collection::vec((point(), point(), length(), outline()), 0..6),
        traces in prop::collection::vec((0usize..2, wild_f64(), wild_f64(), wild_f32()), 0..3),
    ) -> Frame {
        let viewport = [viewport_px.0, viewport_px.1];
        let mut frame = Frame::new(viewport, 1.0, x, y);
        if let Some((sx, sy, ox, oy)) = raw_transform {
            frame.screen_from_world = Transform2 { scale: [sx, sy], offset: [ox, oy] };
        }
        frame.grid = grid.map(|(sx, sy, width_px)| Grid {
            spacing: [sx, sy],
            color: COLOR,
            width_px,
        });
        frame.markers = markers
            .into_iter()
            .map(|(x, width_px)| Marker { x, color: COLOR, width_px })
            .collect();
        frame.bands = bands
            .into_iter()
            .map(|(x0, x1, rows)| Band { x0, x1, color: COLOR, y_px: rows.map(|(a, b)| [a, b]) })
            .collect();
        frame.polylines = polylines
            .into_iter()
            .map(|(points, width_px, dash_px)| Polyline { points, width_px, color: COLOR, dash_px })
            .collect();
        frame.discs = discs
            .into_iter()
            .map(|(centre, radius, outline)| Disc { centre, radius, fill: COLOR, outline })
            .collect();
        frame.capsules = capsules
            .into_iter()
            .map(|(a, b, radius, outline)| Capsule { a, b, radius, color: COLOR, outline })
            .collect();
        let ids = renderer()
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .1;
        frame.traces = traces
            .into_iter()
            .map(|(which, x_offset, x_scale, width_px)| TraceDraw {
                x_offset,
                x_scale,
                ..TraceDraw::new(ids[which], COLOR, width_px)
            })
            .collect();
        frame
    }
}

proptest! {
    // Each case draws on a CPU rasteriser: few cases, still many shapes each.
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn prepare_is_bounded_for_any_frame(frame in frame()) {
        check(&frame);
    }
}

#[test]
fn huge_offset_tiny_range_grid_terminates() {
    for spacing in [1e-7, 1e-6, 1e-300, 0.0, -1e-7, f64::NAN] {
        let mut frame = Frame::new([800.0, 300.0], 1.0, [3e9, 3e9 + 1e-6], [3e9, 3e9 + 1e-6]);
        frame.grid = Some(Grid {
            spacing: [spacing, spacing],
            color: COLOR,
            width_px: 1.0,
        });
        check(&frame);
    }
}

#[test]
fn huge_viewport_draws_a_bounded_grid() {
    for viewport in [[1e9, 1e9], [f32::INFINITY, f32::NAN], [4000.0, 1.0]] {
        let mut frame = Frame::new(viewport, 1.0, [0.0, 1e6], [0.0, 1e6]);
        frame.grid = Some(Grid {
            spacing: [1.0, 1.0],
            color: COLOR,
            width_px: 1.0,
        });
        let (shapes, ..) = draw(&frame);
        assert!(
            shapes <= 2 * Renderer::MAX_GRID_LINES_PER_AXIS + 2,
            "{viewport:?}: {shapes} shapes"
        );
    }
}

#[test]
fn ordinary_grid_is_unchanged() {
    // 10 units over 256 px with spacing 1, and 4 units with spacing 0.5: 11 + 9 lines.
    let mut frame = Frame::new([256.0, 256.0], 1.0, [0.0, 10.0], [-2.0, 2.0]);
    frame.grid = Some(Grid {
        spacing: [1.0, 0.5],
        color: COLOR,
        width_px: 1.0,
    });
    let (shapes, draws, ..) = draw(&frame);
    assert_eq!((shapes, draws), (20, 1));
}
