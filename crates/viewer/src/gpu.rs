//! A GPU device without a window, for screenshots and tests.

use egui_wgpu::wgpu;

/// A device and queue with the adapter they came from.
pub struct Gpu {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// What the adapter is (name, backend, type).
    pub info: wgpu::AdapterInfo,
}

/// Which adapter to take.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AdapterChoice {
    /// The system's preferred adapter (a real GPU when there is one).
    Default,
    /// A software rasterizer only (lavapipe / llvmpipe): what the tests
    /// pin, so that their images do not depend on the machine's GPU.
    Software,
}

impl Gpu {
    /// Opens a device. Backends follow `WGPU_BACKEND` when it is set
    /// (e.g. `gl`), else Vulkan, Metal and DX12.
    ///
    /// # Errors
    /// When no adapter of the asked kind exists, or the device cannot be
    /// opened.
    pub fn headless(choice: AdapterChoice) -> Result<Self, String> {
        let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        if std::env::var_os("WGPU_BACKEND").is_none() {
            descriptor.backends = wgpu::Backends::PRIMARY;
        }
        let backends = descriptor.backends;
        let instance = wgpu::Instance::new(descriptor);
        let adapter = match choice {
            AdapterChoice::Software => {
                let adapters = pollster::block_on(instance.enumerate_adapters(backends));
                adapters
                    .into_iter()
                    .find(|a| a.get_info().device_type == wgpu::DeviceType::Cpu)
                    .ok_or_else(|| {
                        "no software GPU adapter (install mesa-vulkan-drivers for lavapipe)"
                            .to_owned()
                    })?
            }
            AdapterChoice::Default => {
                pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::HighPerformance,
                    compatible_surface: None,
                    force_fallback_adapter: false,
                    apply_limit_buckets: false,
                }))
                .map_err(|e| format!("no GPU adapter: {e}"))?
            }
        };
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("viewer"),
            required_limits: adapter.limits(),
            ..wgpu::DeviceDescriptor::default()
        }))
        .map_err(|e| format!("cannot open the GPU {}: {e}", info.name))?;
        Ok(Self {
            device,
            queue,
            info,
        })
    }
}
