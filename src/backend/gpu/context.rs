//! The device side built once: adapter choice, device and queue, the two pipelines and their
//! bind group layout, and the sink for errors the device reports asynchronously.

use std::sync::{Arc, Mutex, OnceLock};

use super::GpuError;
use super::layout::{GpuState, WORKGROUP_SIZE};

/// The kernel source, compiled into the binary: one WGSL module from the files of
/// `shaders/`, each one concern (module-scope declarations need no order).
pub const SHADER: &str = concat!(
    include_str!("../../../shaders/layout.wgsl"),
    include_str!("../../../shaders/kinematics.wgsl"),
    include_str!("../../../shaders/tire.wgsl"),
    include_str!("../../../shaders/rhs.wgsl"),
    include_str!("../../../shaders/bump.wgsl"),
);

/// Which adapters may be used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AdapterPolicy {
    /// Hardware GPUs only (what `--backend auto` takes).
    HardwareOnly,
    /// Any adapter, software rasterizers such as lavapipe included.
    AnyAdapter,
}

/// Device, queue and pipelines, built once.
pub struct GpuContext {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    pub limits: wgpu::Limits,
    pub(super) layout: wgpu::BindGroupLayout,
    /// The event with its cars' rays in the uniform ray table (`RAYS_UNIFORM`).
    bump_uniform: wgpu::ComputePipeline,
    /// The event with its cars' rays in the storage table, made when a batch first needs it.
    bump_stored: OnceLock<wgpu::ComputePipeline>,
    pub(super) kc: wgpu::ComputePipeline,
    module: wgpu::ShaderModule,
    pipeline_layout: wgpu::PipelineLayout,
    error: Arc<Mutex<Option<String>>>,
}

/// The pipeline of `entry`, reading its rays from the uniform table where `uniform_rays`.
fn make_pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    entry: &str,
    uniform_rays: bool,
) -> wgpu::ComputePipeline {
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(entry),
        layout: Some(layout),
        module,
        entry_point: Some(entry),
        compilation_options: wgpu::PipelineCompilationOptions {
            constants: &[("RAYS_UNIFORM", f64::from(u8::from(uniform_rays)))],
            ..Default::default()
        },
        cache: None,
    })
}

fn rank(t: wgpu::DeviceType) -> u32 {
    match t {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    }
}

impl GpuContext {
    /// Finds an adapter by `policy` and builds the context on it.
    pub fn new(policy: AdapterPolicy) -> Result<Self, GpuError> {
        pollster::block_on(Self::new_async(policy))
    }

    async fn new_async(policy: AdapterPolicy) -> Result<Self, GpuError> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let mut adapters = instance.enumerate_adapters(wgpu::Backends::all()).await;
        // Prefer hardware, then Vulkan/Metal/DX12 over GL for compute.
        adapters.sort_by_key(|a| {
            let i = a.get_info();
            (rank(i.device_type), i.backend == wgpu::Backend::Gl)
        });
        let Some(adapter) = adapters.into_iter().next() else {
            return Err(GpuError::NoAdapter);
        };
        let info = adapter.get_info();
        if policy == AdapterPolicy::HardwareOnly && info.device_type == wgpu::DeviceType::Cpu {
            return Err(GpuError::SoftwareOnly(info.name));
        }
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("silentblock"),
                required_limits: adapter.limits(),
                ..Default::default()
            })
            .await
            .map_err(|e| GpuError::Device(e.to_string()))?;
        Ok(Self::from_device(device, queue, info))
    }

    /// Builds the pipelines on a device the caller already has (tests pass their own).
    pub fn from_device(device: wgpu::Device, queue: wgpu::Queue, info: wgpu::AdapterInfo) -> Self {
        let error = Arc::new(Mutex::new(None::<String>));
        let sink = error.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            let mut slot = sink.lock().unwrap_or_else(|p| p.into_inner());
            slot.get_or_insert_with(|| e.to_string());
        }));
        let sink = error.clone();
        device.set_device_lost_callback(move |reason, msg| {
            let mut slot = sink.lock().unwrap_or_else(|p| p.into_inner());
            slot.get_or_insert_with(|| format!("device lost ({reason:?}): {msg}"));
        });
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("silentblock kernel (shaders/*.wgsl)"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let entry = |binding: u32, ty: wgpu::BufferBindingType| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let storage = |read_only| wgpu::BufferBindingType::Storage { read_only };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("silentblock bindings"),
            entries: &[
                entry(0, storage(true)),
                entry(1, wgpu::BufferBindingType::Uniform),
                entry(2, storage(true)),
                entry(3, storage(false)),
                entry(4, storage(false)),
                entry(5, storage(true)),
                entry(6, wgpu::BufferBindingType::Uniform),
                entry(7, storage(true)),
                entry(8, wgpu::BufferBindingType::Uniform),
                entry(9, storage(false)),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("silentblock"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let bump_uniform = make_pipeline(&device, &pipeline_layout, &module, "bump_main", true);
        let kc = make_pipeline(&device, &pipeline_layout, &module, "kc_main", true);
        let limits = device.limits();
        Self {
            device,
            queue,
            info,
            limits,
            layout,
            bump_uniform,
            bump_stored: OnceLock::new(),
            kc,
            module,
            pipeline_layout,
            error,
        }
    }

    /// Makes every pipeline now (a timing run's warm-up), not when a batch first needs it.
    pub fn warm(&self) {
        self.bump(false);
    }

    /// The event's pipeline for a sub-batch whose rays are in the uniform table
    /// (`uniform_rays`) or in the storage table.
    pub(super) fn bump(&self, uniform_rays: bool) -> &wgpu::ComputePipeline {
        if uniform_rays {
            return &self.bump_uniform;
        }
        self.bump_stored.get_or_init(|| {
            make_pipeline(
                &self.device,
                &self.pipeline_layout,
                &self.module,
                "bump_main",
                false,
            )
        })
    }

    /// The adapter in words: name, type and API.
    pub fn describe(&self) -> String {
        format!(
            "{} ({:?}, {:?})",
            self.info.name, self.info.device_type, self.info.backend
        )
    }

    /// Whether the adapter is a software rasterizer (lavapipe).
    pub fn is_software(&self) -> bool {
        self.info.device_type == wgpu::DeviceType::Cpu
    }

    /// The first error the device reported since the last check, if any.
    fn check(&self) -> Result<(), GpuError> {
        let mut slot = self.error.lock().unwrap_or_else(|p| p.into_inner());
        match slot.take() {
            Some(e) => Err(GpuError::Runtime(e)),
            None => Ok(()),
        }
    }

    /// Waits for all submitted work, then checks for errors.
    pub(super) fn wait(&self) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::Runtime(e.to_string()))?;
        self.check()
    }

    /// Most items of `size` bytes one storage binding holds on this device.
    pub fn storage_items(&self, size: usize) -> usize {
        let binding = self.limits.max_storage_buffer_binding_size;
        let buffer = self.limits.max_buffer_size;
        (binding.min(buffer) / size as u64) as usize
    }

    /// Most candidates one sub-batch can hold on this device.
    pub fn device_batch_limit(&self) -> usize {
        let by_memory = self.storage_items(std::mem::size_of::<GpuState>());
        let by_dispatch =
            self.limits.max_compute_workgroups_per_dimension as usize * WORKGROUP_SIZE as usize;
        by_memory.min(by_dispatch).max(1)
    }
}
