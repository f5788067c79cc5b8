//! The GPU backend: `shaders/bump.wgsl` on wgpu, one candidate per invocation.
//!
//! The context (device, pipelines) is built once and reused; buffers grow as needed; a batch
//! is split into sub-batches that fit the device's limits, and each sub-batch's event into
//! chunks of steps, one submission each, sized to stay well under a driver watchdog.

pub mod layout;

use std::sync::{Arc, Mutex, mpsc};
use std::time::Instant;

use wgpu::util::DeviceExt;

use super::{Backend, BackendError, Evaluation, Progress};
use crate::model::{Design, Model, kc};
use layout::{GpuChunk, GpuClock, GpuDesign, GpuKc, GpuParams, GpuState, MAX_RAYS, WORKGROUP_SIZE};

/// Samples an event may have on the GPU: its statistics count them in f32, exact below 2^24.
pub const MAX_SAMPLES: u32 = 1 << 24;

/// Most steps one submission holds (the size of the clock buffer).
pub const MAX_STEPS_PER_SUBMIT: u32 = 10_000;

/// The kernel source, compiled into the binary.
pub const SHADER: &str = include_str!("../../../shaders/bump.wgsl");

/// Which adapters may be used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AdapterPolicy {
    /// Hardware GPUs only (what `--backend auto` takes).
    HardwareOnly,
    /// Any adapter, software rasterizers such as lavapipe included.
    AnyAdapter,
}

/// Why the GPU backend could not run.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    #[error("no GPU adapter found (is a Vulkan driver installed? on Debian: mesa-vulkan-drivers)")]
    NoAdapter,
    #[error(
        "only a software adapter is available ({0}); `--backend gpu` accepts it, `auto` does not"
    )]
    SoftwareOnly(String),
    #[error("requesting the GPU device failed: {0}")]
    Device(String),
    #[error("the GPU device reported an error: {0}")]
    Runtime(String),
    #[error("reading results back from the GPU failed: {0}")]
    Map(String),
    #[error("the scenario has {0} tire rays; the kernel holds at most {MAX_RAYS}")]
    TooManyRays(usize),
    #[error(
        "candidate {index} came back with {got} of {want} samples: the device cut the kernel short"
    )]
    Incomplete { index: usize, got: u64, want: u64 },
    #[error("the six element lines are linearly dependent: the K&C rig has no dual basis")]
    DependentLines,
    #[error(
        "the event has {0} steps; the f32 kernel counts samples exactly only below {MAX_SAMPLES}"
    )]
    TooManySteps(u32),
}

/// Tuning of the submission pattern; the defaults suit any device.
#[derive(Clone, Debug)]
pub struct GpuOptions {
    /// Fixed steps per submission; None adapts it to about `target_submit_s` of GPU work.
    pub steps_per_submit: Option<u32>,
    /// Target wall time of one submission when adapting, s.
    pub target_submit_s: f64,
    /// Cap on candidates per sub-batch (below the device's own limits).
    pub max_batch: Option<usize>,
    /// Evaluate the K&C criteria in the kernel (f32); else on the CPU in f64.
    pub kc_on_gpu: bool,
    /// Lift the steps-per-submission cap of software adapters (only to test that a cut-short
    /// run is detected).
    pub ignore_software_limit: bool,
}

impl Default for GpuOptions {
    fn default() -> Self {
        Self {
            steps_per_submit: None,
            target_submit_s: 0.2,
            max_batch: None,
            kc_on_gpu: true,
            ignore_software_limit: false,
        }
    }
}

/// Loop iterations llvmpipe (lavapipe) lets one invocation run per dispatch: its loop limiter
/// counts every iteration of every loop in a shader invocation against one budget of 65535
/// and silently leaves the loop when it runs out (Mesa 22). Measured here: a 300-step chunk
/// stopped after about 215 samples.
const SOFTWARE_LOOP_BUDGET: u32 = 65_535;

/// Most steps one submission may hold on a software adapter: the loop iterations of one step
/// must fit the budget, with a margin of 2. Per right-hand side (four a step): the flat-road
/// walk and the bump walk over at most every ray of one side, the `once` loop between them and
/// the element loop; per sample the divergence check and the statistics loops.
pub fn software_steps_limit(ray_count: usize) -> u32 {
    let per_rhs = 2 * (ray_count as u32 / 2 + 2) + 1 + 6;
    let per_step = 4 * per_rhs + 6 + 5 + 1;
    (SOFTWARE_LOOP_BUDGET / per_step / 2).max(1)
}

/// Device, queue and pipelines, built once.
pub struct GpuContext {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    pub limits: wgpu::Limits,
    layout: wgpu::BindGroupLayout,
    bump: wgpu::ComputePipeline,
    kc: wgpu::ComputePipeline,
    error: Arc<Mutex<Option<String>>>,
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
            label: Some("bump.wgsl"),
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
                entry(0, wgpu::BufferBindingType::Uniform),
                entry(1, wgpu::BufferBindingType::Uniform),
                entry(2, storage(true)),
                entry(3, storage(false)),
                entry(4, storage(false)),
                entry(5, storage(true)),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("silentblock"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = |entry: &str| {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(entry),
                layout: Some(&pipeline_layout),
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            })
        };
        let bump = pipeline("bump_main");
        let kc = pipeline("kc_main");
        let limits = device.limits();
        Self {
            device,
            queue,
            info,
            limits,
            layout,
            bump,
            kc,
            error,
        }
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

    fn check(&self) -> Result<(), GpuError> {
        let mut slot = self.error.lock().unwrap_or_else(|p| p.into_inner());
        match slot.take() {
            Some(e) => Err(GpuError::Runtime(e)),
            None => Ok(()),
        }
    }

    fn wait(&self) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::Runtime(e.to_string()))?;
        self.check()
    }

    /// Most candidates one sub-batch can hold on this device.
    pub fn device_batch_limit(&self) -> usize {
        let per = std::mem::size_of::<GpuState>() as u64;
        let binding = self.limits.max_storage_buffer_binding_size;
        let buffer = self.limits.max_buffer_size;
        let by_memory = (binding.min(buffer) / per) as usize;
        let by_dispatch =
            self.limits.max_compute_workgroups_per_dimension as usize * WORKGROUP_SIZE as usize;
        by_memory.min(by_dispatch).max(1)
    }
}

/// Buffers for up to `capacity` candidates.
struct Buffers {
    capacity: usize,
    designs: wgpu::Buffer,
    states: wgpu::Buffer,
    kc: wgpu::Buffer,
    read_states: wgpu::Buffer,
    read_kc: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

/// Evaluates batches with the kernel.
pub struct GpuBackend {
    pub ctx: GpuContext,
    pub options: GpuOptions,
    params: wgpu::Buffer,
    chunk: wgpu::Buffer,
    clock: wgpu::Buffer,
    buffers: Option<Buffers>,
    /// Steps per submission found by the last adaptive run (kept as the next start).
    adapted_steps: u32,
}

impl GpuBackend {
    pub fn new(policy: AdapterPolicy) -> Result<Self, GpuError> {
        Ok(Self::with_context(
            GpuContext::new(policy)?,
            GpuOptions::default(),
        ))
    }

    pub fn with_context(ctx: GpuContext, options: GpuOptions) -> Self {
        let params = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("params"),
            size: std::mem::size_of::<GpuParams>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let chunk = ctx
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("chunk"),
                contents: bytemuck::bytes_of(&GpuChunk::default()),
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            });
        let clock = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("clock"),
            size: MAX_STEPS_PER_SUBMIT as u64 * std::mem::size_of::<GpuClock>() as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Self {
            ctx,
            options,
            params,
            chunk,
            clock,
            buffers: None,
            adapted_steps: 16,
        }
    }

    fn ensure_capacity(&mut self, n: usize) {
        if self.buffers.as_ref().is_some_and(|b| b.capacity >= n) {
            return;
        }
        // Grow geometrically so a sweep of rising batch sizes reallocates rarely.
        let cap = n
            .max(self.buffers.as_ref().map_or(0, |b| b.capacity * 2))
            .min(self.ctx.device_batch_limit().max(n));
        let dev = &self.ctx.device;
        let buf = |label: &str, size: usize, usage: wgpu::BufferUsages| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size as u64,
                usage,
                mapped_at_creation: false,
            })
        };
        use wgpu::BufferUsages as U;
        let s_state = cap * std::mem::size_of::<GpuState>();
        let s_kc = cap * std::mem::size_of::<GpuKc>();
        let designs = buf(
            "designs",
            cap * std::mem::size_of::<GpuDesign>(),
            U::STORAGE | U::COPY_DST,
        );
        let states = buf("states", s_state, U::STORAGE | U::COPY_DST | U::COPY_SRC);
        let kc = buf("kc", s_kc, U::STORAGE | U::COPY_SRC);
        let read_states = buf("read states", s_state, U::MAP_READ | U::COPY_DST);
        let read_kc = buf("read kc", s_kc, U::MAP_READ | U::COPY_DST);
        let bind_group = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("silentblock"),
            layout: &self.ctx.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.params.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: self.chunk.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: designs.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: states.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: kc.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 5,
                    resource: self.clock.as_entire_binding(),
                },
            ],
        });
        self.buffers = Some(Buffers {
            capacity: cap,
            designs,
            states,
            kc,
            read_states,
            read_kc,
            bind_group,
        });
    }

    fn dispatch(&self, pipeline: &wgpu::ComputePipeline, chunk: GpuChunk) -> Result<(), GpuError> {
        let b = self
            .buffers
            .as_ref()
            .expect("buffers allocated before dispatch");
        self.ctx
            .queue
            .write_buffer(&self.chunk, 0, bytemuck::bytes_of(&chunk));
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: None,
                timestamp_writes: None,
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &b.bind_group, &[]);
            pass.dispatch_workgroups(chunk.count.div_ceil(WORKGROUP_SIZE), 1, 1);
        }
        self.ctx.queue.submit([enc.finish()]);
        self.ctx.wait()
    }

    fn read_back<T: bytemuck::Pod>(
        &self,
        src: &wgpu::Buffer,
        dst: &wgpu::Buffer,
        n: usize,
    ) -> Result<Vec<T>, GpuError> {
        let size = (n * std::mem::size_of::<T>()) as u64;
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        enc.copy_buffer_to_buffer(src, 0, dst, 0, size);
        self.ctx.queue.submit([enc.finish()]);
        let (tx, rx) = mpsc::channel();
        dst.map_async(wgpu::MapMode::Read, 0..size, move |r| {
            let _ = tx.send(r);
        });
        self.ctx.wait()?;
        rx.recv()
            .map_err(|e| GpuError::Map(e.to_string()))?
            .map_err(|e| GpuError::Map(e.to_string()))?;
        let out = bytemuck::cast_slice::<u8, T>(&dst.get_mapped_range(0..size)).to_vec();
        dst.unmap();
        Ok(out)
    }

    /// Runs one sub-batch that fits the buffers; `done` counts candidate-steps so far.
    fn run_sub_batch(
        &mut self,
        model: &Model,
        designs: &[Design],
        done: &mut u64,
        total: u64,
        progress: &dyn Progress,
    ) -> Result<(Vec<GpuState>, Vec<GpuKc>), GpuError> {
        let n = designs.len();
        self.ensure_capacity(n);
        let b = self.buffers.as_ref().expect("allocated");
        let gd: Vec<GpuDesign> = designs.iter().map(|d| GpuDesign::new(model, d)).collect();
        let init = vec![GpuState::initial(); n];
        self.ctx
            .queue
            .write_buffer(&b.designs, 0, bytemuck::cast_slice(&gd));
        self.ctx
            .queue
            .write_buffer(&b.states, 0, bytemuck::cast_slice(&init));
        let count = n as u32;
        if self.options.kc_on_gpu {
            let kc = &self.ctx.kc;
            self.dispatch(
                kc,
                GpuChunk {
                    count,
                    ..Default::default()
                },
            )?;
        }
        let samples = model.params.event.steps + 1;
        let cap = if self.ctx.is_software() && !self.options.ignore_software_limit {
            software_steps_limit(model.params.tire.ray_count)
        } else {
            MAX_STEPS_PER_SUBMIT
        };
        let mut first = 0u32;
        let mut steps = self
            .options
            .steps_per_submit
            .unwrap_or(self.adapted_steps)
            .clamp(1, cap);
        while first < samples {
            let end = first.saturating_add(steps).min(samples);
            let clock = GpuClock::chunk(model.params.event.step, first, end);
            self.ctx
                .queue
                .write_buffer(&self.clock, 0, bytemuck::cast_slice(&clock));
            let t0 = Instant::now();
            let bump = &self.ctx.bump;
            self.dispatch(
                bump,
                GpuChunk {
                    first_step: first,
                    end_step: end,
                    count,
                    _pad: 0,
                },
            )?;
            let elapsed = t0.elapsed().as_secs_f64();
            *done += (end - first) as u64 * n as u64;
            progress.update(*done, total);
            if self.options.steps_per_submit.is_none() {
                let rate = (end - first) as f64 / elapsed.max(1e-6);
                let next = (rate * self.options.target_submit_s).clamp(1.0, cap as f64);
                // Grow at most 4x per submission so one slow chunk is never a surprise.
                steps = (next as u32).min(steps.saturating_mul(4)).clamp(1, cap);
                self.adapted_steps = steps;
            }
            first = end;
        }
        let b = self.buffers.as_ref().expect("allocated");
        let states = self.read_back::<GpuState>(&b.states, &b.read_states, n)?;
        // Every candidate that did not diverge must have taken every sample.
        for (index, s) in states.iter().enumerate() {
            if s.status == 0 && s.samples() != samples as u64 {
                return Err(GpuError::Incomplete {
                    index,
                    got: s.samples(),
                    want: samples as u64,
                });
            }
        }
        let kc = if self.options.kc_on_gpu {
            self.read_back::<GpuKc>(&b.kc, &b.read_kc, n)?
        } else {
            Vec::new()
        };
        Ok((states, kc))
    }

    fn upload_params(&mut self, model: &Model) -> Result<(), GpuError> {
        let rays = model.params.tire.ray_count;
        if rays > MAX_RAYS {
            return Err(GpuError::TooManyRays(rays));
        }
        if model.params.event.steps >= MAX_SAMPLES {
            return Err(GpuError::TooManySteps(model.params.event.steps));
        }
        let basis = kc::DualBasis::new(model).ok_or(GpuError::DependentLines)?;
        let params = GpuParams::new(model, &basis);
        self.ctx
            .queue
            .write_buffer(&self.params, 0, bytemuck::bytes_of(&params));
        Ok(())
    }

    /// Candidates per sub-batch: the device's limit, or the option's cap.
    pub fn batch_limit(&self) -> usize {
        let dev = self.ctx.device_batch_limit();
        self.options.max_batch.map_or(dev, |m| m.clamp(1, dev))
    }
}

impl Backend for GpuBackend {
    fn describe(&self) -> String {
        format!("gpu (wgpu, f32): {}", self.ctx.describe())
    }

    fn evaluate(
        &mut self,
        model: &Model,
        designs: &[Design],
        progress: &dyn Progress,
    ) -> Result<Vec<Evaluation>, BackendError> {
        if designs.is_empty() {
            return Ok(Vec::new());
        }
        self.upload_params(model)?;
        let total = designs.len() as u64 * (model.params.event.steps as u64 + 1);
        let mut done = 0;
        let mut out = Vec::with_capacity(designs.len());
        let limit = self.batch_limit();
        for sub in designs.chunks(limit) {
            let (states, kc) = self.run_sub_batch(model, sub, &mut done, total, progress)?;
            let kc_cpu = if self.options.kc_on_gpu {
                Vec::new()
            } else {
                super::kc_batch(model, sub)
            };
            for (i, (d, s)) in sub.iter().zip(&states).enumerate() {
                out.push(Evaluation {
                    design: *d,
                    kc: if self.options.kc_on_gpu {
                        kc[i].result(model)
                    } else {
                        kc_cpu[i]
                    },
                    dynamic: s.outcome(model),
                });
            }
        }
        Ok(out)
    }
}
