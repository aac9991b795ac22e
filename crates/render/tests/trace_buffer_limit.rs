//! A trace never grows a buffer beyond the device's `max_buffer_size`: on a device that allows
//! 64 KiB buffers (8192 points) the samples past the limit are dropped and counted, with no panic
//! and no wgpu validation error, and the stored ones still draw.
//!
//! Needs a wgpu adapter, like `offscreen.rs`.
// Test helpers: a failed unwrap is a failed test (clippy.toml only exempts #[test] fns).
#![allow(clippy::unwrap_used)]

mod common;

use brazo_render::{Frame, Renderer, TraceDraw, ViewId};

const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const MAX_BUFFER_BYTES: u64 = 64 << 10;
const MAX_POINTS: usize = (MAX_BUFFER_BYTES / 8) as usize;

fn small_device() -> (wgpu::Device, wgpu::Queue) {
    common::device("brazo-render small buffers", |l| wgpu::Limits {
        max_buffer_size: MAX_BUFFER_BYTES,
        ..l
    })
}

#[test]
fn appends_past_max_buffer_size_are_dropped_and_counted() {
    let (device, queue) = small_device();
    assert_eq!(device.limits().max_buffer_size, MAX_BUFFER_BYTES);
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);

    let mut renderer = Renderer::new(&device, FORMAT, 1);
    // A capacity hint far beyond the limit is clamped, not allocated.
    let id = renderer.create_trace(&device, usize::MAX / 2);
    assert_eq!(renderer.traces().max_len(id), MAX_POINTS);
    let samples: Vec<[f32; 2]> = (0..10_000)
        .map(|i| [i as f32 * 1e-3, (i as f32 * 0.01).sin()])
        .collect();

    // Chunks that fit, then one that straddles the limit, then one past it.
    let mut dropped = 0;
    for chunk in samples.chunks(3000) {
        let s = renderer.append_trace(&device, &queue, id, chunk);
        dropped += s.points_dropped;
        assert_eq!(
            s.raw_bytes_written + s.points_dropped * 8,
            chunk.len() as u64 * 8,
            "{s:?}"
        );
    }
    assert_eq!(renderer.trace_len(id), MAX_POINTS);
    assert_eq!(dropped, (samples.len() - MAX_POINTS) as u64);
    let late = renderer.append_trace(&device, &queue, id, &samples[..10]);
    assert_eq!((late.points_dropped, late.raw_bytes_written), (10, 0));
    assert_eq!(
        renderer.traces().stats().points_dropped,
        dropped + late.points_dropped
    );

    // What was stored draws (and decimates) as usual.
    let target = device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some("target"),
            size: wgpu::Extent3d {
                width: 64,
                height: 64,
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
    let mut frame = Frame::new([64.0, 64.0], 1.0, [0.0, 10.0], [-1.0, 1.0]);
    frame.traces.push(TraceDraw::new(id, [1.0; 4], 1.0));
    renderer.render_to_view(&device, &queue, &target, [0.0; 4], ViewId(0), &frame);
    let segments = renderer.trace_segments(ViewId(0));
    assert!(segments > 0 && segments < MAX_POINTS as u64, "{segments}");

    // A non-monotonic trace (no LOD) is held to the same limit; clearing makes room again.
    let xy = renderer.create_trace(&device, 16);
    let zigzag: Vec<[f32; 2]> = samples.iter().map(|p| [p[1], p[0]]).collect();
    let s = renderer.append_trace(&device, &queue, xy, &zigzag);
    assert_eq!(s.points_dropped, (samples.len() - MAX_POINTS) as u64);
    renderer.clear_trace(xy);
    let s = renderer.append_trace(&device, &queue, xy, &zigzag[..100]);
    assert_eq!((s.points_dropped, renderer.trace_len(xy)), (0, 100));

    queue.submit([]);
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("poll");
    if let Some(error) = pollster::block_on(scope.pop()) {
        panic!("wgpu validation error: {error}");
    }
}
