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
use crate::model::{Design, Model};
use buffers::{Fixed, MAX_BATCH_EVENTS, PerCandidate, read_back};
use layout::{GpuChunk, GpuDesign, GpuEvent, GpuKc, GpuParams, GpuState};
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

/// (design, event) pairs a batch should hold on a hardware GPU: 65,536 pairs in workgroups
/// of 64 give each of an H100's 528 schedulers about two warps; fewer leave most idle.
pub const HARDWARE_BATCH_PAIRS: usize = 65_536;
/// The same on a software adapter (lavapipe), whose threads are the CPU's cores: what keeps
/// them busy, and keeps the work lost to an interrupted sweep small.
pub const SOFTWARE_BATCH_PAIRS: usize = 4_096;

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

    /// Uploads the car of `models` (one group: [`car_groups`]) and their events' table.
    fn upload(&mut self, models: &[&Model]) -> Result<(), BackendError> {
        for model in models {
            let (rays, steps) = (model.params.tire.ray_count, model.params.event.steps);
            if rays > MAX_RAYS || steps > MAX_STEPS {
                return Err(GpuError::TooLarge { rays, steps }.into());
            }
        }
        let params = GpuParams::new(models[0], &models[0].basis);
        let mut events = Vec::with_capacity(models.len());
        for model in models {
            events.push(GpuEvent::new(model).ok_or_else(|| {
                let road = Road::of_event(&model.params.event);
                GpuError::RoadTooLarge {
                    segments: road.as_ref().map_or(0, |r| r.segments.len()),
                    arcs: road.as_ref().map_or(0, |r| r.arcs.len()),
                }
            })?);
        }
        self.scheduler.road_pieces = events
            .iter()
            .map(|e| (e.road.segment_count + e.road.arc_count) as usize)
            .max()
            .unwrap_or(0);
        let queue = &self.ctx.queue;
        queue.write_buffer(&self.fixed.params, 0, bytemuck::bytes_of(&params));
        queue.write_buffer(&self.fixed.events, 0, bytemuck::cast_slice(&events));
        Ok(())
    }

    /// Runs one sub-batch of (event, design) pairs that fits the device, their events those
    /// of the `models` uploaded: the K&C rig, then the events chunk by chunk.
    fn run_sub_batch(
        &mut self,
        models: &[&Model],
        pairs: &[(u32, &Design)],
        tally: &mut Tally<'_>,
    ) -> Result<(Vec<GpuState>, Vec<GpuKc>), GpuError> {
        let n = pairs.len();
        self.ensure_capacity(n);
        let per = self.per.as_ref().expect("allocated");
        let gd: Vec<GpuDesign> = pairs
            .iter()
            .map(|&(e, d)| GpuDesign::new(models[e as usize], d, e))
            .collect();
        let init = vec![GpuState::initial(); n];
        let queue = &self.ctx.queue;
        queue.write_buffer(&per.designs, 0, bytemuck::cast_slice(&gd));
        queue.write_buffer(&per.states, 0, bytemuck::cast_slice(&init));
        let count = n as u32;
        // With progressive bushings the K&C rig is solved on the host (`run_events`).
        if !models[0].progressive() {
            let kc_chunk = GpuChunk {
                count,
                ..Default::default()
            };
            dispatch(&self.ctx, &self.fixed, per, &self.ctx.kc, kc_chunk)?;
        }
        let samples = sub_batch_samples(models, pairs);
        self.scheduler.run_event(
            &self.ctx,
            &self.fixed,
            per,
            &self.options,
            models,
            samples,
            count,
            tally,
        )?;
        let states = read_back::<GpuState>(&self.ctx, &per.states, &per.read_states, n)?;
        // Every candidate that did not diverge must have taken every sample of its event.
        for (index, (s, &(e, _))) in states.iter().zip(pairs).enumerate() {
            let want = models[e as usize].params.event.steps as u64 + 1;
            if s.status == 0 && s.samples() != want {
                return Err(GpuError::Incomplete {
                    index,
                    got: s.samples(),
                    want,
                });
            }
        }
        let kc = read_back::<GpuKc>(&self.ctx, &per.kc, &per.read_kc, n)?;
        Ok((states, kc))
    }

    /// Every design of `designs` on every model of `models`, `[e][d]` ([`Self::run_groups`]),
    /// with brake_band where the study asks for it: on the host in f64, once per design
    /// ([`super::brake_once`]), on its own thread while the device runs the events.
    fn run_events(
        &mut self,
        models: &[&Model],
        designs: &[Design],
        progress: &dyn Progress,
    ) -> Result<Vec<Vec<Evaluation>>, BackendError> {
        let (brake, out) = std::thread::scope(|scope| {
            let host = models
                .first()
                .is_some_and(|m| m.computes_brake_band())
                .then(|| scope.spawn(|| super::brake_once(models, designs)));
            let out = self.run_groups(models, designs, progress);
            let brake = host.and_then(|h| h.join().expect("the brake_band thread does not panic"));
            (brake, out)
        });
        let mut out = out?;
        Evaluation::with_brake(&mut out, brake);
        Ok(out)
    }

    /// Every design of `designs` on every model of `models`, `[e][d]`: the pairs of the
    /// events of one car ([`car_groups`]) flattened event by event into one batch, cut into
    /// sub-batches only where the device's limits (or `max_batch`) require.
    fn run_groups(
        &mut self,
        models: &[&Model],
        designs: &[Design],
        progress: &dyn Progress,
    ) -> Result<Vec<Vec<Evaluation>>, BackendError> {
        let mut out: Vec<Vec<Evaluation>> = vec![Vec::with_capacity(designs.len()); models.len()];
        if designs.is_empty() {
            return Ok(out);
        }
        let limit = self.batch_limit();
        let groups = car_groups(models);
        // The work as the sub-batches will run it: each one's samples count to the end of
        // its longest event.
        let mut total = 0u64;
        for g in &groups {
            let ms: Vec<&Model> = g.iter().map(|&e| models[e]).collect();
            let pairs = flat_pairs(g.len(), designs);
            for sub in pairs.chunks(limit) {
                total += sub.len() as u64 * u64::from(sub_batch_samples(&ms, sub));
            }
        }
        let mut tally = Tally {
            done: 0,
            total,
            progress,
        };
        for g in groups {
            let ms: Vec<&Model> = g.iter().map(|&e| models[e]).collect();
            self.upload(&ms)?;
            // Progressive bushings: the K&C rig's Newton at the load runs on the host in f64,
            // once per design of the car, on its own thread while the device runs the events
            // (f32 cannot reach its residual bound, 1e-10 |w|; docs/architecture.md).
            let pairs = flat_pairs(g.len(), designs);
            let (host_kc, subs) = std::thread::scope(|scope| {
                let host = ms[0]
                    .progressive()
                    .then(|| scope.spawn(|| super::kc_batch(ms[0], designs)));
                let subs: Result<Vec<_>, GpuError> = pairs
                    .chunks(limit)
                    .map(|sub| self.run_sub_batch(&ms, sub, &mut tally))
                    .collect();
                let host = host.map(|h| h.join().expect("the K&C thread does not panic"));
                (host, subs)
            });
            for (c, (sub, (states, kc))) in pairs.chunks(limit).zip(subs?).enumerate() {
                for (i, ((&(e, d), s), k)) in sub.iter().zip(&states).zip(&kc).enumerate() {
                    let model = ms[e as usize];
                    let kc = match &host_kc {
                        Some(host) => host[(c * limit + i) % designs.len()],
                        None => k.result(model),
                    };
                    out[g[e as usize]].push(Evaluation {
                        design: d.clone(),
                        kc,
                        dynamic: s.outcome(model),
                    });
                }
            }
        }
        Ok(out)
    }
}

/// The events of `models` in groups that share one car (the same kernel parameters: every
/// number but the event's), in order, at most [`MAX_BATCH_EVENTS`] a group: each group is
/// one batch. The events of one study are one group.
pub fn car_groups(models: &[&Model]) -> Vec<Vec<usize>> {
    let mut keys: Vec<Vec<u8>> = Vec::new();
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for (e, model) in models.iter().enumerate() {
        let key = bytemuck::bytes_of(&GpuParams::new(model, &model.basis)).to_vec();
        let found = keys
            .iter()
            .zip(&groups)
            .position(|(k, g)| *k == key && g.len() < MAX_BATCH_EVENTS);
        match found {
            Some(i) => groups[i].push(e),
            None => {
                keys.push(key);
                groups.push(vec![e]);
            }
        }
    }
    groups
}

/// The (event, design) pairs of `events` events and `designs`, event by event (neighbouring
/// invocations on one road take the same branches).
fn flat_pairs(events: usize, designs: &[Design]) -> Vec<(u32, &Design)> {
    (0..events as u32)
        .flat_map(|e| designs.iter().map(move |d| (e, d)))
        .collect()
}

/// Samples of the longest event among `pairs`.
fn sub_batch_samples(models: &[&Model], pairs: &[(u32, &Design)]) -> u32 {
    let (lo, hi) = (pairs[0].0, pairs[pairs.len() - 1].0);
    (lo..=hi)
        .map(|e| models[e as usize].params.event.steps + 1)
        .max()
        .unwrap_or(1)
}

impl Backend for GpuBackend {
    fn describe(&self) -> String {
        format!("gpu (wgpu, f32): {}", self.ctx.describe())
    }

    fn precision(&self) -> Precision {
        Precision::F32
    }

    fn evaluate_events(
        &mut self,
        models: &[&Model],
        designs: &[Design],
        progress: &dyn Progress,
    ) -> Result<Vec<Vec<Evaluation>>, BackendError> {
        if models
            .first()
            .is_some_and(|m| crate::backend::cars::any_own(m, designs))
        {
            return crate::backend::cars::by_car(models, designs, progress, |m, d, p| {
                self.evaluate_events(m, d, p)
            });
        }
        self.run_events(models, designs, progress)
    }

    fn preferred_pairs(&self) -> Option<usize> {
        Some(if self.ctx.is_software() {
            SOFTWARE_BATCH_PAIRS
        } else {
            HARDWARE_BATCH_PAIRS
        })
    }
}
