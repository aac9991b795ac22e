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
