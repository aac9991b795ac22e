//! Offscreen rendering against committed snapshots, plus content checks and upload accounting.
//!
//! Needs a wgpu adapter: on a headless Linux box `mesa-vulkan-drivers libvulkan1 libgl1-mesa-dri
//! libegl1` give Vulkan/lavapipe or GL/llvmpipe. With no adapter at all the tests fail loudly.
//! `UPDATE_SNAPSHOTS=1` rewrites the snapshots.
// Test helpers: a failed unwrap is a failed test (clippy.toml only exempts #[test] fns).
#![allow(clippy::unwrap_used)]

mod common;

use std::sync::OnceLock;

use brazo_render::{
    Band, Capsule, Disc, Frame, Grid, Length, Marker, Outline, Polyline, Renderer, TraceDraw,
    Transform2, ViewId,
};

const SIZE: u32 = 256;
const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const CLEAR: [f64; 4] = [0.02, 0.02, 0.03, 1.0];
const VIEW: ViewId = ViewId(0);

struct Gpu {
    device: wgpu::Device,
    queue: wgpu::Queue,
}

fn gpu() -> &'static Gpu {
    static GPU: OnceLock<Gpu> = OnceLock::new();
    GPU.get_or_init(|| {
        let (device, queue) = common::device("brazo-render tests", |l| l);
        Gpu { device, queue }
    })
}

/// RGBA8 pixels, row-major, top row first.
struct Image {
    pixels: Vec<u8>,
}

impl Image {
    fn at(&self, x: u32, y: u32) -> [u8; 4] {
        let i = ((y * SIZE + x) * 4) as usize;
        self.pixels[i..i + 4].try_into().unwrap()
    }
}

fn render(renderer: &mut Renderer, frame: &Frame) -> Image {
    let Gpu { device, queue } = gpu();
    let texture = common::target_texture(device, [SIZE, SIZE], FORMAT);
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    renderer.render_to_view(device, queue, &view, CLEAR, VIEW, frame);
    Image {
        pixels: common::read_texture(device, queue, &texture),
    }
}

/// Compares with `tests/snapshots/{name}.png` ([`common::check_snapshot`]).
fn check_snapshot(name: &str, image: &Image) {
    common::check_snapshot(name, [SIZE, SIZE], &image.pixels);
}

/// sRGB-encoded 8-bit value of a linear channel, as the `Rgba8UnormSrgb` target stores it.
fn srgb8(c: f64) -> u8 {
    let s = if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round() as u8
}

fn near(p: [u8; 4], q: [u8; 4], tol: u8) -> bool {
    p.iter().zip(q).all(|(a, b)| a.abs_diff(b) <= tol)
}

fn clear8() -> [u8; 4] {
    [srgb8(CLEAR[0]), srgb8(CLEAR[1]), srgb8(CLEAR[2]), 255]
}

fn new_renderer() -> Renderer {
    Renderer::new(&gpu().device, FORMAT, 1)
}

const ORANGE: [f32; 4] = [1.0, 0.35, 0.05, 1.0];
const CYAN: [f32; 4] = [0.1, 0.7, 1.0, 1.0];
const ORANGE8: [u8; 4] = [255, 160, 63, 255];

fn assert_corners_clear(image: &Image) {
    for (x, y) in [(0, 0), (SIZE - 1, 0), (0, SIZE - 1), (SIZE - 1, SIZE - 1)] {
        assert!(
            near(image.at(x, y), clear8(), 2),
            "corner ({x},{y}) = {:?}",
            image.at(x, y)
        );
    }
}

#[test]
fn thick_polyline_zigzag() {
    // World = pixels with y up: x in [0, 256], y in [0, 256].
    let mut frame = Frame::new([256.0, 256.0], 1.0, [0.0, 256.0], [0.0, 256.0]);
    frame.polylines.push(Polyline {
        points: vec![[32.0, 64.0], [96.0, 192.0], [160.0, 64.0], [224.0, 192.0]],
        width_px: 16.0,
        color: ORANGE,
        dash_px: None,
    });
    frame.polylines.push(Polyline {
        points: vec![[24.0, 32.0], [232.0, 32.0]],
        width_px: 3.0,
        color: CYAN,
        dash_px: Some(10.0),
    });
    let image = render(&mut new_renderer(), &frame);
    assert_corners_clear(&image);
    assert_eq!(ORANGE8[0], srgb8(1.0));
    let orange = [srgb8(1.0), srgb8(0.35), srgb8(0.05), 255];
    // Middle of the first segment, world (64, 128) = pixel (64, 128), and the joints (round joins:
    // full colour at the vertex itself and half a width beyond it).
    for (x, y) in [(64, 128), (96, 64), (96, 58), (160, 192), (160, 198)] {
        assert!(
            near(image.at(x, y), orange, 2),
            "({x},{y}) = {:?}",
            image.at(x, y)
        );
    }
    // Outside the 16 px line: clear.
    assert!(near(image.at(64, 100), clear8(), 2));
    // The dashed line at pixel row 224: some pixels on, some off.
    let row: Vec<bool> = (30..226).map(|x| image.at(x, 224)[2] > 200).collect();
    let on = row.iter().filter(|&&b| b).count();
    assert!(on > 70 && on < 130, "dash coverage {on} of {}", row.len());
    check_snapshot("zigzag", &image);
}

#[test]
fn two_link_arm() {
    let gpu = gpu();
    let mut renderer = new_renderer();
    let vp = [256.0, 256.0];
    let t = Transform2::from_data_rect_equal_aspect([-0.5, 0.5], [-0.5, 0.5], vp);
    let mut frame = Frame {
        viewport_px: vp,
        pixels_per_point: 1.0,
        screen_from_world: t,
        ..Frame::default()
    };
    let (l1, l2) = (0.25f32, 0.2f32);
    let (q1, q2) = (0.6f32, 0.9f32);
    let elbow = [l1 * q1.cos(), l1 * q1.sin()];
    let tip = [
        elbow[0] + l2 * (q1 + q2).cos(),
        elbow[1] + l2 * (q1 + q2).sin(),
    ];
    let link = [0.55, 0.6, 0.7, 1.0];
    frame.capsules.push(Capsule {
        a: [0.0, 0.0],
        b: elbow,
        radius: Length::World(0.03),
        color: link,
        outline: Some(Outline {
            color: [0.9, 0.9, 0.95, 1.0],
            width_px: 2.0,
        }),
    });
    frame.capsules.push(Capsule {
        a: elbow,
        b: tip,
        radius: Length::World(0.022),
        color: link,
        outline: None,
    });
    for c in [[0.0, 0.0], elbow] {
        frame.discs.push(Disc {
            centre: c,
            radius: Length::Px(6.0),
            fill: [0.05, 0.05, 0.05, 1.0],
            outline: Some(Outline {
                color: ORANGE,
                width_px: 2.0,
            }),
        });
    }
    frame.discs.push(Disc {
        centre: tip,
        radius: Length::Px(5.0),
        fill: [1.0, 0.1, 0.1, 0.8],
        outline: None,
    });
    // The tip's path as a GPU trace that is not monotonic in x (an arc around the base).
    let path = renderer.create_trace(&gpu.device, 16);
    let arc: Vec<[f32; 2]> = (0..200)
        .map(|i| {
            let a = i as f32 / 199.0 * 3.0;
            [0.4 * a.cos(), 0.4 * a.sin()]
        })
        .collect();
    renderer.append_trace(&gpu.device, &gpu.queue, path, &arc);
    assert!(!renderer.traces().is_monotonic(path));
    frame
        .traces
        .push(TraceDraw::new(path, [0.2, 0.9, 0.3, 0.7], 2.0));

    let image = render(&mut renderer, &frame);
    assert_corners_clear(&image);
    let px = |p: [f32; 2]| {
        let q = t.apply([f64::from(p[0]), f64::from(p[1])]);
        (q[0].round() as u32, q[1].round() as u32)
    };
    // Joint centres are the dark fill; the link midpoint is the link colour.
    let (bx, by) = px([0.0, 0.0]);
    assert!(near(
        image.at(bx, by),
        [srgb8(0.05), srgb8(0.05), srgb8(0.05), 255],
        3
    ));
    let (mx, my) = px([0.5 * elbow[0], 0.5 * elbow[1]]);
    assert!(
        near(
            image.at(mx, my),
            [srgb8(0.55), srgb8(0.6), srgb8(0.7), 255],
            3
        ),
        "{:?}",
        image.at(mx, my)
    );
    // The arc passes through world (0, 0.4): green dominates there.
    let (ax, ay) = px([0.0, 0.4]);
    let p = image.at(ax, ay);
    assert!(p[1] > p[0] + 60 && p[1] > p[2] + 40, "arc pixel {p:?}");
    check_snapshot("arm", &image);
}

fn sine(n: usize, x_max: f64) -> Vec<[f32; 2]> {
    (0..n)
        .map(|i| {
            let x = i as f64 / (n - 1) as f64 * x_max;
            [x as f32, (std::f64::consts::TAU * x).sin() as f32]
        })
        .collect()
}

#[test]
fn million_point_sine_is_decimated() {
    let gpu = gpu();
    let mut renderer = new_renderer();
    let samples = sine(1_000_000, 4.0);
    // Appended in chunks with a small capacity hint: exercises incremental LOD and GPU growth.
    let id = renderer.create_trace(&gpu.device, 1000);
    for chunk in samples.chunks(4999) {
        renderer.append_trace(&gpu.device, &gpu.queue, id, chunk);
    }
    assert_eq!(renderer.trace_len(id), 1_000_000);
    let mut frame = Frame::new([256.0, 256.0], 1.0, [0.0, 4.0], [-1.25, 1.25]);
    frame.traces.push(TraceDraw::new(id, ORANGE, 2.0));
    let image = render(&mut renderer, &frame);
    let segments = renderer.trace_segments(VIEW);
    assert!(
        segments < 4 * 2 * 256,
        "decimation drew {segments} segments for 256 px"
    );
    assert!(segments > 256, "too few segments: {segments}");
    assert_corners_clear(&image);
    // Peaks at x = 0.25 + k: pixel column 16 + 64 k, row for y = 1 is 256 * (1.25 - 1) / 2.5 = 25.6.
    for k in 0..4 {
        let x = 16 + 64 * k;
        let top = (0..SIZE).find(|&y| image.at(x, y)[0] > 128).unwrap();
        assert!((23..=27).contains(&top), "column {x}: first lit row {top}");
    }
    // Every column is lit somewhere (the curve has no gaps).
    for x in 2..SIZE - 2 {
        assert!(
            (0..SIZE).any(|y| image.at(x, y)[0] > 128),
            "column {x} is empty"
        );
    }

    // The same curve from a fresh trace in one append, and from a dense raw (level 0) polyline:
    // the decimated image matches both.
    let mut one_shot = new_renderer();
    let id2 = one_shot.create_trace(&gpu.device, samples.len());
    one_shot.append_trace(&gpu.device, &gpu.queue, id2, &samples);
    let mut frame2 = frame.clone();
    frame2.traces[0].id = id2;
    let image2 = render(&mut one_shot, &frame2);
    assert_eq!(
        image.pixels, image2.pixels,
        "chunked and one-shot appends must render identically"
    );

    let mut reference = new_renderer();
    let dense = reference.create_trace(&gpu.device, 4096);
    reference.append_trace(&gpu.device, &gpu.queue, dense, &sine(2048, 4.0));
    let mut frame3 = frame.clone();
    frame3.traces[0].id = dense;
    let image3 = render(&mut reference, &frame3);
    let differing = image
        .pixels
        .chunks(4)
        .zip(image3.pixels.chunks(4))
        .filter(|(a, b)| a.iter().zip(b.iter()).any(|(x, y)| x.abs_diff(*y) > 96))
        .count();
    assert!(
        differing < 400,
        "decimated vs raw: {differing} pixels differ"
    );
    check_snapshot("sine_1m", &image);
}

#[test]
fn grid_band_marker() {
    let gpu = gpu();
    let mut renderer = new_renderer();
    let mut frame = Frame::new([256.0, 256.0], 1.0, [0.0, 10.0], [-2.0, 2.0]);
    frame.grid = Some(Grid {
        spacing: [1.0, 0.5],
        color: [0.2, 0.2, 0.25, 1.0],
        width_px: 1.0,
    });
    frame.bands.push(Band {
        x0: 2.0,
        x1: 4.0,
        color: [0.1, 0.8, 0.2, 0.25],
        y_px: None,
    });
    frame.markers.push(Marker {
        x: 7.0,
        color: [1.0, 1.0, 0.0, 1.0],
        width_px: 2.0,
    });
    let id = renderer.create_trace(&gpu.device, 1024);
    let data: Vec<[f32; 2]> = (0..1000)
        .map(|i| {
            let x = i as f32 / 100.0;
            [x, (x * 1.3).sin() * 1.2 + 0.3 * (x * 17.0).sin()]
        })
        .collect();
    renderer.append_trace(&gpu.device, &gpu.queue, id, &data);
    frame.traces.push(TraceDraw::new(id, CYAN, 1.5));
    let image = render(&mut renderer, &frame);
    // Marker at x = 7 -> pixel column 179.2: yellow near the top (no trace there).
    let m = image.at(179, 3);
    assert!(m[0] > 200 && m[1] > 200 && m[2] < 100, "marker pixel {m:?}");
    // The band (x in [2, 4] -> columns 51..102) is green-tinted against the background.
    let inside = image.at(77, 250);
    let outside = image.at(120, 250);
    assert!(
        inside[1] > outside[1] + 20,
        "band {inside:?} vs {outside:?}"
    );
    // A grid line at x = 5 -> column 128; y = 0 -> row 128; cells between are background.
    assert!(image.at(128, 250)[2] > clear8()[2] + 20);
    assert!(near(image.at(140, 250), clear8(), 2));
    check_snapshot("plot", &image);
}

#[test]
fn appending_uploads_only_new_samples() {
    let gpu = gpu();
    let mut renderer = new_renderer();
    let id = renderer.create_trace(&gpu.device, 100);
    let samples = sine(20_000, 4.0);

    let first = renderer.append_trace(&gpu.device, &gpu.queue, id, &samples[..50]);
    assert_eq!(first.raw_bytes_written, 50 * 8);
    assert_eq!(first.buffers_grown, 0);

    // 1,000 appends of one sample: each writes 8 raw bytes plus at most one block per level.
    let mut grown = 0;
    let mut raw_grown = false;
    for (i, p) in samples[50..1050].iter().enumerate() {
        let s = renderer.append_trace(&gpu.device, &gpu.queue, id, std::slice::from_ref(p));
        assert_eq!(s.raw_bytes_written, 8, "append {i}");
        assert!(
            s.lod_bytes_written <= 16 * brazo_render::LOD_LEVELS as u64,
            "append {i}: {s:?}"
        );
        if s.buffers_grown > 0 {
            grown += 1;
            // Growth moves history on the GPU, never through the CPU.
            assert!(s.gpu_bytes_copied > 0, "append {i}: {s:?}");
            // The raw buffer's history (50 + i samples) moved as a whole.
            raw_grown |= s.gpu_bytes_copied >= (50 + i as u64) * 8;
        } else {
            assert_eq!(s.gpu_bytes_copied, 0);
        }
    }
    assert!(
        grown >= 1 && raw_grown,
        "the raw buffer (capacity 100) must have grown"
    );
    // A large append: raw bytes are exactly the new samples; LOD bytes are bounded by them.
    let big = renderer.append_trace(&gpu.device, &gpu.queue, id, &samples[1050..]);
    let n = (samples.len() - 1050) as u64;
    assert_eq!(big.raw_bytes_written, n * 8);
    assert!(
        big.lod_bytes_written <= n * 16 / 3 + 2 * 16 * brazo_render::LOD_LEVELS as u64,
        "{big:?}"
    );
    let stats = renderer.traces().stats();
    assert_eq!(stats.raw_bytes_written, samples.len() as u64 * 8);

    // History survived the GPU copies: same image as a trace that never grew.
    let mut frame = Frame::new([256.0, 256.0], 1.0, [0.0, 4.0], [-1.25, 1.25]);
    frame.traces.push(TraceDraw::new(id, ORANGE, 2.0));
    let grown_image = render(&mut renderer, &frame);
    let mut fresh = new_renderer();
    let id2 = fresh.create_trace(&gpu.device, samples.len());
    let s = fresh.append_trace(&gpu.device, &gpu.queue, id2, &samples);
    assert_eq!(s.buffers_grown, 0);
    frame.traces[0].id = id2;
    assert_eq!(grown_image.pixels, render(&mut fresh, &frame).pixels);

    renderer.clear_trace(id);
    assert_eq!(renderer.trace_len(id), 0);
}
