//! The GPU the solver runs on: a wgpu instance on Vulkan, its adapter (a real GPU where
//! there is one, else a CPU one such as Mesa's lavapipe) and a device with the adapter's own
//! limits, so that grids as large as its storage buffers allow fit.

use wgpu::{Backends, DeviceType, Instance, InstanceDescriptor, PowerPreference};

/// Why the GPU path cannot start: the CLI says so and runs on the CPU.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    #[error(
        "no Vulkan adapter was found ({0}); install a Vulkan driver (on a machine without a GPU, \
         Mesa's lavapipe: apt-get install mesa-vulkan-drivers libvulkan1)"
    )]
    NoAdapter(String),
    #[error("the adapter '{adapter}' refused a device: {reason}")]
    NoDevice { adapter: String, reason: String },
    #[error(
        "the grid needs a buffer of {need} bytes; the adapter '{adapter}' allows {limit} per buffer"
    )]
    TooLarge {
        adapter: String,
        need: u64,
        limit: u64,
    },
    #[error("reading back from the GPU failed: {0}")]
    Readback(String),
}

/// An adapter and its device and queue.
pub struct Gpu {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    pub limits: wgpu::Limits,
}

impl Gpu {
    /// The high-performance Vulkan adapter (a real GPU before a CPU one), with a device.
    pub fn new() -> Result<Gpu, GpuError> {
        let mut desc = InstanceDescriptor::new_without_display_handle();
        desc.backends = Backends::VULKAN;
        let instance = Instance::new(desc);
        let adapter = futures_lite::future::block_on(instance.request_adapter(
            &wgpu::RequestAdapterOptions {
                power_preference: PowerPreference::HighPerformance,
                force_fallback_adapter: false,
                compatible_surface: None,
            },
        ))
        .map_err(|e| GpuError::NoAdapter(e.to_string()))?;
        let info = adapter.get_info();
        let limits = adapter.limits();
        let (device, queue) =
            futures_lite::future::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
                label: Some("repose solver"),
                required_limits: limits.clone(),
                ..Default::default()
            }))
            .map_err(|e| GpuError::NoDevice {
                adapter: info.name.clone(),
                reason: e.to_string(),
            })?;
        Ok(Gpu {
            device,
            queue,
            info,
            limits,
        })
    }

    /// Whether the adapter runs on the CPU (lavapipe, SwiftShader): correct, not fast.
    pub fn is_software(&self) -> bool {
        self.info.device_type == DeviceType::Cpu
    }

    /// "name (type, driver)", for the CLI and the bench table.
    pub fn describe(&self) -> String {
        format!(
            "{} ({:?}, {} {})",
            self.info.name, self.info.device_type, self.info.driver, self.info.driver_info
        )
    }

    /// Refuses a buffer of `bytes` beyond the device's limits.
    pub(crate) fn check_size(&self, bytes: u64) -> Result<(), GpuError> {
        let limit = self
            .limits
            .max_storage_buffer_binding_size
            .min(self.limits.max_buffer_size);
        if bytes > limit {
            return Err(GpuError::TooLarge {
                adapter: self.info.name.clone(),
                need: bytes,
                limit,
            });
        }
        Ok(())
    }

    /// Copies `bytes` bytes of `src` back to the host (a staging buffer, mapped once the
    /// queue is done).
    pub(crate) fn read(&self, src: &wgpu::Buffer, bytes: u64) -> Result<Vec<u8>, GpuError> {
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = self.device.create_command_encoder(&Default::default());
        enc.copy_buffer_to_buffer(src, 0, &staging, 0, bytes);
        self.queue.submit([enc.finish()]);
        let (tx, rx) = std::sync::mpsc::channel();
        staging
            .slice(..)
            .map_async(wgpu::MapMode::Read, move |r| drop(tx.send(r)));
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::Readback(e.to_string()))?;
        rx.recv()
            .map_err(|e| GpuError::Readback(e.to_string()))?
            .map_err(|e| GpuError::Readback(e.to_string()))?;
        let out = staging.slice(..).get_mapped_range().to_vec();
        staging.unmap();
        Ok(out)
    }
}
