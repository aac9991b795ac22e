//! The offscreen device every renderer test draws on.
//!
//! Needs a wgpu adapter: on a headless Linux box `mesa-vulkan-drivers libvulkan1 libgl1-mesa-dri
//! libegl1` give Vulkan/lavapipe or GL/llvmpipe. With no adapter at all the tests fail loudly.
#![allow(clippy::unwrap_used, dead_code)]

/// A device and queue with WebGL2's limits (what fits here fits in the browser), adjusted by
/// `limits` (e.g. a small `max_buffer_size`).
pub fn device(
    label: &str,
    limits: impl FnOnce(wgpu::Limits) -> wgpu::Limits,
) -> (wgpu::Device, wgpu::Queue) {
    pollster::block_on(async {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        if std::env::var_os("WGPU_BACKEND").is_none() {
            desc.backends = wgpu::Backends::all();
        }
        let instance = wgpu::Instance::new(desc);
        let adapter =
            match wgpu::util::initialize_adapter_from_env_or_default(&instance, None).await {
                Ok(a) => a,
                Err(first) => instance
                    .request_adapter(&wgpu::RequestAdapterOptions {
                        power_preference: wgpu::PowerPreference::None,
                        force_fallback_adapter: true,
                        compatible_surface: None,
                        apply_limit_buckets: false,
                    })
                    .await
                    .unwrap_or_else(|second| {
                        panic!(
                            "\n\n*** NO WGPU ADAPTER: offscreen render tests cannot run. ***\n\
                         Install mesa-vulkan-drivers libvulkan1 libgl1-mesa-dri libegl1.\n\
                         default: {first}\nfallback: {second}\n"
                        )
                    }),
            };
        eprintln!("{label} on {:?}", adapter.get_info());
        let required_limits =
            limits(wgpu::Limits::downlevel_webgl2_defaults().using_resolution(adapter.limits()));
        adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some(label),
                required_limits,
                ..wgpu::DeviceDescriptor::default()
            })
            .await
            .expect("request_device")
    })
}

/// A texture to draw into and read back: `RENDER_ATTACHMENT | COPY_SRC`.
pub fn target_texture(
    device: &wgpu::Device,
    size: [u32; 2],
    format: wgpu::TextureFormat,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("target"),
        size: wgpu::Extent3d {
            width: size[0],
            height: size[1],
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

/// The RGBA8 pixels of `texture` (4 bytes a pixel, row-major, top row first).
pub fn read_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
) -> Vec<u8> {
    let (w, h) = (texture.width(), texture.height());
    let row = (w * 4).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: u64::from(row * h),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &readback,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: Some(h),
            },
        },
        texture.size(),
    );
    queue.submit(Some(encoder.finish()));
    readback.map_async(wgpu::MapMode::Read, .., |r| r.expect("map readback"));
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("poll");
    let data = readback.get_mapped_range(..).expect("mapped range");
    data.chunks(row as usize)
        .flat_map(|r| &r[..(w * 4) as usize])
        .copied()
        .collect()
}

/// Writes RGBA8 `pixels` of a `size` image as a PNG.
pub fn write_png(path: &std::path::Path, size: [u32; 2], pixels: &[u8]) {
    let file = std::fs::File::create(path).unwrap();
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), size[0], size[1]);
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    encoder
        .write_header()
        .unwrap()
        .write_image_data(pixels)
        .unwrap();
}

/// Compares RGBA8 `pixels` with `tests/snapshots/{name}.png` as `offscreen.rs` does: a pixel
/// differs when a channel differs by more than 24 (of 255), and at most 0.5 % may differ. On
/// failure writes `{name}-actual.png` and `{name}-diff.png`; `UPDATE_SNAPSHOTS=1` writes the
/// snapshot instead. A missing snapshot fails (it writes `{name}-actual.png` to look at): a test
/// that writes its own expectation checks nothing.
pub fn check_snapshot(name: &str, size: [u32; 2], pixels: &[u8]) {
    const CHANNEL_TOLERANCE: u8 = 24;
    const MAX_DIFFERING_SHARE: f64 = 0.005;
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots");
    let expected_path = dir.join(format!("{name}.png"));
    let actual_path = dir.join(format!("{name}-actual.png"));
    let diff_path = dir.join(format!("{name}-diff.png"));
    if std::env::var_os("UPDATE_SNAPSHOTS").is_some_and(|v| v == "1") {
        std::fs::create_dir_all(&dir).unwrap();
        write_png(&expected_path, size, pixels);
        eprintln!("wrote snapshot {}", expected_path.display());
        return;
    }
    if !expected_path.exists() {
        std::fs::create_dir_all(&dir).unwrap();
        write_png(&actual_path, size, pixels);
        panic!(
            "{name}: no snapshot {}; wrote {} — look at it, then run with UPDATE_SNAPSHOTS=1 to \
             keep it",
            expected_path.display(),
            actual_path.display()
        );
    }
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(&expected_path).unwrap(),
    ));
    let mut reader = decoder.read_info().unwrap();
    let mut expected = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut expected).unwrap();
    assert_eq!((info.width, info.height), (size[0], size[1]), "{name}");
    assert_eq!(info.color_type, png::ColorType::Rgba, "{name}");
    expected.truncate(info.buffer_size());
    let mut diff = vec![0u8; expected.len()];
    let mut differing = 0usize;
    for (i, (e, a)) in expected.chunks(4).zip(pixels.chunks(4)).enumerate() {
        let bad = e
            .iter()
            .zip(a)
            .any(|(x, y)| x.abs_diff(*y) > CHANNEL_TOLERANCE);
        let out = &mut diff[i * 4..i * 4 + 4];
        if bad {
            differing += 1;
            out.copy_from_slice(&[255, 0, 255, 255]);
        } else {
            let grey = ((u16::from(e[0]) + u16::from(e[1]) + u16::from(e[2])) / 9) as u8;
            out.copy_from_slice(&[grey, grey, grey, 255]);
        }
    }
    let share = differing as f64 / f64::from(size[0] * size[1]);
    if share > MAX_DIFFERING_SHARE {
        write_png(&actual_path, size, pixels);
        write_png(&diff_path, size, &diff);
        panic!(
            "{name}: {differing} pixels ({:.2} %) differ by more than {CHANNEL_TOLERANCE}; wrote {} and {}",
            share * 100.0,
            actual_path.display(),
            diff_path.display()
        );
    }
    for p in [actual_path, diff_path] {
        if let Err(e) = std::fs::remove_file(&p) {
            assert_eq!(
                e.kind(),
                std::io::ErrorKind::NotFound,
                "{}: {e}",
                p.display()
            );
        }
    }
}
