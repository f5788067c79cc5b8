//! The GPU backend: `shaders/bump.wgsl` on wgpu, one candidate per invocation.
//!
//! The context (device, pipelines) is built once and reused ([`context`]); buffers grow as
//! needed ([`buffers`]); a batch is split into sub-batches that fit the device's limits, and
//! each sub-batch's event into chunks of steps, one submission each, sized to stay well under
//! a driver watchdog ([`schedule`]). Every struct that crosses is in [`layout`].

pub mod buffers;
pub mod context;
pub mod layout;
pub mod schedule;

use super::{Backend, BackendError, Evaluation, Precision, Progress};
use crate::model::params::{MAX_RAYS, MAX_STEPS};
use crate::model::road::{ROAD_ARCS, ROAD_SEGMENTS, Road};
use crate::model::{Design, Model, kc};
use buffers::{Fixed, PerCandidate, read_back};
use layout::{GpuChunk, GpuDesign, GpuKc, GpuParams, GpuState};
use schedule::{Scheduler, Tally, dispatch};

pub use context::{AdapterPolicy, GpuContext, SHADER};
pub use schedule::software_steps_limit;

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
    #[error(
        "the model has {rays} tire rays and {steps} steps; the kernel holds at most {MAX_RAYS} rays and {MAX_STEPS} steps (the scenario's own limits: build models from validated scenarios)"
    )]
    TooLarge { rays: usize, steps: u32 },
    #[error(
        "the road has {segments} segments and {arcs} arcs; the kernel's road table holds at most {ROAD_SEGMENTS} and {ROAD_ARCS}"
    )]
    RoadTooLarge { segments: usize, arcs: usize },
    #[error(
        "candidate {index} came back with {got} of {want} samples: the device cut the kernel short"
    )]
    Incomplete { index: usize, got: u64, want: u64 },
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
            ignore_software_limit: false,
        }
    }
}

/// Evaluates batches with the kernel: the K&C rig and the bump event, both in f32.
pub struct GpuBackend {
    pub ctx: GpuContext,
    pub options: GpuOptions,
    fixed: Fixed,
    per: Option<PerCandidate>,
    scheduler: Scheduler,
}

impl GpuBackend {
    pub fn new(policy: AdapterPolicy) -> Result<Self, GpuError> {
        Ok(Self::with_context(
            GpuContext::new(policy)?,
            GpuOptions::default(),
        ))
    }

    pub fn with_context(ctx: GpuContext, options: GpuOptions) -> Self {
        let fixed = Fixed::new(&ctx);
        Self {
            ctx,
            options,
            fixed,
            per: None,
            scheduler: Scheduler::new(),
        }
    }

    /// Candidates per sub-batch: the device's limit, or the option's cap.
    pub fn batch_limit(&self) -> usize {
        let dev = self.ctx.device_batch_limit();
        self.options.max_batch.map_or(dev, |m| m.clamp(1, dev))
    }

    fn ensure_capacity(&mut self, n: usize) {
        if self.per.as_ref().is_some_and(|b| b.capacity >= n) {
            return;
        }
        // Grow geometrically so a sweep of rising batch sizes reallocates rarely.
        let cap = n
            .max(self.per.as_ref().map_or(0, |b| b.capacity * 2))
            .min(self.ctx.device_batch_limit().max(n));
        self.per = Some(PerCandidate::new(&self.ctx, &self.fixed, cap));
    }

    fn upload_params(&mut self, model: &Model) -> Result<(), BackendError> {
        let (rays, steps) = (model.params.tire.ray_count, model.params.event.steps);
        if rays > MAX_RAYS || steps > MAX_STEPS {
            return Err(GpuError::TooLarge { rays, steps }.into());
        }
        let basis = kc::DualBasis::new(model).ok_or(BackendError::DependentLines)?;
        let params = GpuParams::new(model, &basis).ok_or_else(|| {
            let road = Road::of_event(&model.params.event);
            GpuError::RoadTooLarge {
                segments: road.as_ref().map_or(0, |r| r.segments.len()),
                arcs: road.as_ref().map_or(0, |r| r.arcs.len()),
            }
        })?;
        self.scheduler.road_pieces = (params.road.segment_count + params.road.arc_count) as usize;
        self.ctx
            .queue
            .write_buffer(&self.fixed.params, 0, bytemuck::bytes_of(&params));
        Ok(())
    }

    /// Runs one sub-batch that fits the device: the K&C rig, then the event chunk by chunk.
    fn run_sub_batch(
        &mut self,
        model: &Model,
        designs: &[Design],
        tally: &mut Tally<'_>,
    ) -> Result<(Vec<GpuState>, Vec<GpuKc>), GpuError> {
        let n = designs.len();
        self.ensure_capacity(n);
        let per = self.per.as_ref().expect("allocated");
        let gd: Vec<GpuDesign> = designs.iter().map(|d| GpuDesign::new(model, d)).collect();
        let init = vec![GpuState::initial(); n];
        let queue = &self.ctx.queue;
        queue.write_buffer(&per.designs, 0, bytemuck::cast_slice(&gd));
        queue.write_buffer(&per.states, 0, bytemuck::cast_slice(&init));
        let count = n as u32;
        let kc_chunk = GpuChunk {
            count,
            ..Default::default()
        };
        dispatch(&self.ctx, &self.fixed, per, &self.ctx.kc, kc_chunk)?;
        self.scheduler.run_event(
            &self.ctx,
            &self.fixed,
            per,
            &self.options,
            model,
            count,
            tally,
        )?;
        let states = read_back::<GpuState>(&self.ctx, &per.states, &per.read_states, n)?;
        // Every candidate that did not diverge must have taken every sample.
        let samples = model.params.event.steps as u64 + 1;
        for (index, s) in states.iter().enumerate() {
            if s.status == 0 && s.samples() != samples {
                return Err(GpuError::Incomplete {
                    index,
                    got: s.samples(),
                    want: samples,
                });
            }
        }
        let kc = read_back::<GpuKc>(&self.ctx, &per.kc, &per.read_kc, n)?;
        Ok((states, kc))
    }
}

impl Backend for GpuBackend {
    fn describe(&self) -> String {
        format!("gpu (wgpu, f32): {}", self.ctx.describe())
    }

    fn precision(&self) -> Precision {
        Precision::F32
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
        let mut tally = Tally {
            done: 0,
            total: designs.len() as u64 * (model.params.event.steps as u64 + 1),
            progress,
        };
        let mut out = Vec::with_capacity(designs.len());
        let limit = self.batch_limit();
        for sub in designs.chunks(limit) {
            let (states, kc) = self.run_sub_batch(model, sub, &mut tally)?;
            for ((d, s), k) in sub.iter().zip(&states).zip(&kc) {
                out.push(Evaluation {
                    design: *d,
                    kc: k.result(model),
                    dynamic: s.outcome(model),
                });
            }
        }
        Ok(out)
    }
}
