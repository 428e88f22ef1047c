//! A headless GPU device: any adapter wgpu finds, a software one (lavapipe) included.

use super::RenderError;

/// Instance, adapter, device and queue for offscreen work.
pub struct GpuContext {
    /// The adapter's name and back end, for reports.
    pub adapter_info: wgpu::AdapterInfo,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
}

/// The back ends Sylva draws with: Vulkan (lavapipe where there is no GPU), unless
/// `WGPU_BACKEND` names others. GL is compiled in (the editor's UI tests turn it on, see
/// Cargo.toml) but must not be fallen back to: a GL adapter cannot draw every target format the
/// renderer uses (the sky test's Rgba32Float). The offscreen renderer and the editor's window
/// both ask for these.
pub fn backends() -> wgpu::Backends {
    wgpu::Backends::from_env().unwrap_or(wgpu::Backends::VULKAN)
}

impl GpuContext {
    /// Opens the first adapter that works, preferring a real GPU, falling back to a CPU one.
    pub fn headless() -> Result<Self, RenderError> {
        let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        descriptor.backends = backends();
        let instance = wgpu::Instance::new(descriptor);
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: None,
            apply_limit_buckets: false,
        }))
        .map_err(|_| RenderError::NoAdapter)?;
        let adapter_info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("sylva headless"),
            required_features: wgpu::Features::empty(),
            // The adapter's texture sizes and buffer size: large images read back in one buffer.
            required_limits: wgpu::Limits {
                max_buffer_size: adapter.limits().max_buffer_size,
                ..wgpu::Limits::default().using_resolution(adapter.limits())
            },
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|source| RenderError::Device {
            adapter: adapter_info.name.clone(),
            source,
        })?;
        Ok(Self {
            adapter_info,
            device,
            queue,
        })
    }

    /// Blocks until every submitted command buffer has finished.
    pub fn wait_idle(&self) -> Result<(), RenderError> {
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: None,
            })
            .map(|_| ())
            .map_err(|e| RenderError::Gpu(e.to_string()))
    }
}
