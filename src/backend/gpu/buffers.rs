//! The buffers the kernel reads and writes: those of fixed size made once (chunk range, step
//! table, events), those per candidate and the car table grown as batches need, and the
//! read-back path.

use std::sync::mpsc;

use wgpu::util::DeviceExt;

use super::GpuError;
use super::car::{GpuCar, GpuRay};
use super::context::GpuContext;
use super::layout::{GpuChunk, GpuControl, GpuDesign, GpuEvent, GpuKc, GpuState, GpuStep};

/// Most steps one submission holds.
pub const MAX_STEPS_PER_SUBMIT: u32 = 10_000;
/// Entries of the step table: one submission's steps times the batch's events (1 MiB).
pub const STEP_TABLE_ENTRIES: u32 = 65_536;
/// Most events one batch's table holds; a study of more runs as several batches.
pub const MAX_BATCH_EVENTS: usize = 64;
/// Rays the uniform ray table holds (`RAY_UNIFORM_SLOTS` in the WGSL): 64 KiB, the least
/// uniform binding every device has. A sub-batch whose cars' rays fit reads them there.
pub const RAY_UNIFORM_SLOTS: usize = 2048;

/// Buffers of fixed size, made with the backend.
pub(super) struct Fixed {
    pub rays_uniform: wgpu::Buffer,
    pub chunk: wgpu::Buffer,
    pub steps: wgpu::Buffer,
    pub events: wgpu::Buffer,
    /// A software adapter's report of each submission ([`GpuControl`]) and its read-back.
    pub control: wgpu::Buffer,
    pub read_control: wgpu::Buffer,
}

impl Fixed {
    pub fn new(ctx: &GpuContext) -> Self {
        let rays_uniform = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("rays (uniform)"),
            size: (RAY_UNIFORM_SLOTS * std::mem::size_of::<GpuRay>()) as u64,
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
        let steps = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("steps"),
            size: STEP_TABLE_ENTRIES as u64 * std::mem::size_of::<GpuStep>() as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let events = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("events"),
            size: (MAX_BATCH_EVENTS * std::mem::size_of::<GpuEvent>()) as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let control_size = std::mem::size_of::<GpuControl>() as u64;
        let control = ctx
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("control"),
                contents: bytemuck::bytes_of(&GpuControl::CLEAR),
                usage: wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_DST
                    | wgpu::BufferUsages::COPY_SRC,
            });
        let read_control = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("read control"),
            size: control_size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Self {
            rays_uniform,
            chunk,
            steps,
            events,
            control,
            read_control,
        }
    }
}

/// How many candidates, car records and rays the per-candidate buffers hold.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct Capacity {
    pub candidates: usize,
    pub cars: usize,
    pub rays: usize,
}

impl Capacity {
    /// Whether `self` holds `need`.
    pub fn holds(&self, need: &Capacity) -> bool {
        self.candidates >= need.candidates && self.cars >= need.cars && self.rays >= need.rays
    }
}

/// Per-candidate buffers and the car table for up to `capacity`, and their bind group.
pub(super) struct PerCandidate {
    pub capacity: Capacity,
    pub cars: wgpu::Buffer,
    pub rays: wgpu::Buffer,
    pub designs: wgpu::Buffer,
    pub states: wgpu::Buffer,
    pub kc: wgpu::Buffer,
    pub read_states: wgpu::Buffer,
    pub read_kc: wgpu::Buffer,
    pub bind_group: wgpu::BindGroup,
}

impl PerCandidate {
    pub fn new(ctx: &GpuContext, fixed: &Fixed, cap: Capacity) -> Self {
        let dev = &ctx.device;
        let buf = |label: &str, size: usize, usage: wgpu::BufferUsages| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size as u64,
                usage,
                mapped_at_creation: false,
            })
        };
        use wgpu::BufferUsages as U;
        let capacity = cap.candidates;
        let s_state = capacity * std::mem::size_of::<GpuState>();
        let s_kc = capacity * std::mem::size_of::<GpuKc>();
        let cars = buf(
            "cars",
            cap.cars.max(1) * std::mem::size_of::<GpuCar>(),
            U::STORAGE | U::COPY_DST,
        );
        let rays = buf(
            "rays",
            cap.rays.max(1) * std::mem::size_of::<GpuRay>(),
            U::STORAGE | U::COPY_DST,
        );
        let designs = buf(
            "designs",
            capacity * std::mem::size_of::<GpuDesign>(),
            U::STORAGE | U::COPY_DST,
        );
        let states = buf("states", s_state, U::STORAGE | U::COPY_DST | U::COPY_SRC);
        let kc = buf("kc", s_kc, U::STORAGE | U::COPY_SRC);
        let read_states = buf("read states", s_state, U::MAP_READ | U::COPY_DST);
        let read_kc = buf("read kc", s_kc, U::MAP_READ | U::COPY_DST);
        let entries = [
            cars.as_entire_binding(),
            fixed.chunk.as_entire_binding(),
            designs.as_entire_binding(),
            states.as_entire_binding(),
            kc.as_entire_binding(),
            fixed.steps.as_entire_binding(),
            fixed.events.as_entire_binding(),
            rays.as_entire_binding(),
            fixed.rays_uniform.as_entire_binding(),
            fixed.control.as_entire_binding(),
        ];
        let entries: Vec<wgpu::BindGroupEntry> = entries
            .into_iter()
            .enumerate()
            .map(|(binding, resource)| wgpu::BindGroupEntry {
                binding: binding as u32,
                resource,
            })
            .collect();
        let bind_group = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("silentblock"),
            layout: &ctx.layout,
            entries: &entries,
        });
        Self {
            capacity: cap,
            cars,
            rays,
            designs,
            states,
            kc,
            read_states,
            read_kc,
            bind_group,
        }
    }
}

/// Copies the first `n` items of `src` into the mappable `dst` and reads them back.
pub(super) fn read_back<T: bytemuck::Pod>(
    ctx: &GpuContext,
    src: &wgpu::Buffer,
    dst: &wgpu::Buffer,
    n: usize,
) -> Result<Vec<T>, GpuError> {
    let size = (n * std::mem::size_of::<T>()) as u64;
    let mut enc = ctx
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
    enc.copy_buffer_to_buffer(src, 0, dst, 0, size);
    ctx.queue.submit([enc.finish()]);
    map_read(ctx, dst, n)
}

/// The first `n` items of the mappable `dst`, once the work submitted before has copied them
/// there.
pub(super) fn map_read<T: bytemuck::Pod>(
    ctx: &GpuContext,
    dst: &wgpu::Buffer,
    n: usize,
) -> Result<Vec<T>, GpuError> {
    let size = (n * std::mem::size_of::<T>()) as u64;
    let (tx, rx) = mpsc::channel();
    dst.map_async(wgpu::MapMode::Read, 0..size, move |r| {
        let _ = tx.send(r);
    });
    ctx.wait()?;
    rx.recv()
        .map_err(|e| GpuError::Map(e.to_string()))?
        .map_err(|e| GpuError::Map(e.to_string()))?;
    let out = bytemuck::cast_slice::<u8, T>(&dst.get_mapped_range(0..size)).to_vec();
    dst.unmap();
    Ok(out)
}
