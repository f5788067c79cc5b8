//! The GPU backend: the kernel of `shaders/` (`context::SHADER`) on wgpu, one candidate per invocation.
//!
//! The context (device, pipelines) is built once and reused ([`context`]); buffers grow as
//! needed ([`buffers`]); a batch of any mix of cars carries each distinct car once in a
//! storage table ([`car`]), is split into sub-batches that fit the device's limits, and
//! each sub-batch's event into chunks of steps, one submission each, sized to stay well under
//! a driver watchdog ([`schedule`]). Every struct that crosses is in [`layout`] and [`car`].

mod batch;
pub mod buffers;
pub mod car;
pub mod context;
pub mod layout;
pub mod schedule;

use std::ops::Range;
use std::time::Instant;

use rayon::prelude::*;

use super::cars::Cars;
use super::{Backend, BackendError, Evaluation, Precision, Progress};
use crate::model::params::{MAX_RAYS, MAX_STEPS};
use crate::model::road::{ROAD_ARCS, ROAD_SEGMENTS, Road};
use crate::model::{Design, Model};
use batch::Pair;
use buffers::{Capacity, Fixed, MAX_BATCH_EVENTS, PerCandidate, RAY_UNIFORM_SLOTS, read_back};
use car::{CarTable, GpuCar, GpuRay};
use layout::{GpuChunk, GpuDesign, GpuEvent, GpuKc, GpuState};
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
    /// Where the last batch's time went.
    pub last_batch: BatchTimes,
}

/// Where one batch's time went on the host and the device, s (`GpuBackend::last_batch`):
/// what distinct cars cost against the event itself.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct BatchTimes {
    /// Deriving the batch's distinct cars in f64 (`Cars::of`) and their records
    /// (`CarTable::new`) on the host.
    pub cars_s: f64,
    /// Building the sub-batches' car tables and pairs (`GpuDesign`, with their static
    /// deflections) and writing them to the device's queue.
    pub upload_s: f64,
    /// The whole batch, these included.
    pub total_s: f64,
    /// Car records in the batch's table, their distinct ray tables, and (design, event)
    /// pairs run.
    pub records: usize,
    pub ray_tables: usize,
    pub pairs: usize,
    /// Submissions of the events' chunks (each a dispatch and a wait).
    pub submissions: usize,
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
            last_batch: BatchTimes::default(),
        }
    }

    /// Candidates per sub-batch: the device's limit, or the option's cap.
    pub fn batch_limit(&self) -> usize {
        let dev = self.ctx.device_batch_limit();
        self.options.max_batch.map_or(dev, |m| m.clamp(1, dev))
    }

    /// What one sub-batch may hold: candidates ([`Self::batch_limit`]), and the car records
    /// and rays one storage binding takes.
    fn fit(&self) -> Capacity {
        Capacity {
            candidates: self.batch_limit(),
            cars: self.ctx.storage_items(std::mem::size_of::<GpuCar>()),
            rays: self.ctx.storage_items(std::mem::size_of::<GpuRay>()),
        }
    }

    fn ensure_capacity(&mut self, need: Capacity) {
        let old = self
            .per
            .as_ref()
            .map_or(Capacity::default(), |b| b.capacity);
        if self.per.is_some() && old.holds(&need) {
            return;
        }
        // Grow geometrically so a sweep of rising batch sizes reallocates rarely.
        let grow = |n: usize, old: usize, most: usize| {
            if n <= old {
                old
            } else {
                n.max(old * 2).min(most.max(n))
            }
        };
        let fit = self.fit();
        let cap = Capacity {
            candidates: grow(need.candidates, old.candidates, fit.candidates),
            cars: grow(need.cars, old.cars, fit.cars),
            rays: grow(need.rays, old.rays, fit.rays),
        };
        self.per = Some(PerCandidate::new(&self.ctx, &self.fixed, cap));
    }

    /// Uploads the events' table of `models` (one group, at most [`MAX_BATCH_EVENTS`]).
    fn upload_events(&mut self, models: &[&Model]) -> Result<(), BackendError> {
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
        queue.write_buffer(&self.fixed.events, 0, bytemuck::cast_slice(&events));
        Ok(())
    }

    /// Runs one sub-batch of `pairs` that fits the device, their events those of the
    /// `models` uploaded, their cars those of `table`: the car table of the records they use,
    /// the K&C rig, then the events chunk by chunk.
    fn run_sub_batch(
        &mut self,
        models: &[&Model],
        pairs: &[Pair],
        designs: &[Design],
        table: &CarTable,
        tally: &mut Tally<'_>,
    ) -> Result<(Vec<GpuState>, Vec<GpuKc>), GpuError> {
        let n = pairs.len();
        let t0 = Instant::now();
        let (used, local) = batch::local_records(pairs, table.len());
        let (cars, rays) = table.upload(&used);
        let uniform_rays = rays.len() <= RAY_UNIFORM_SLOTS;
        self.ensure_capacity(Capacity {
            candidates: n,
            cars: cars.len(),
            rays: if uniform_rays { 0 } else { rays.len() },
        });
        let per = self.per.as_ref().expect("allocated");
        let gd: Vec<GpuDesign> = pairs
            .par_iter()
            .zip(local.par_iter())
            .map(|(p, &car)| GpuDesign::new(p.car, &designs[p.design], p.event, car, p.reach))
            .collect();
        let init = vec![GpuState::initial(); n];
        let queue = &self.ctx.queue;
        queue.write_buffer(&per.cars, 0, bytemuck::cast_slice(&cars));
        let ray_table = if uniform_rays {
            &self.fixed.rays_uniform
        } else {
            &per.rays
        };
        queue.write_buffer(ray_table, 0, bytemuck::cast_slice(&rays));
        queue.write_buffer(&per.designs, 0, bytemuck::cast_slice(&gd));
        queue.write_buffer(&per.states, 0, bytemuck::cast_slice(&init));
        self.last_batch.upload_s += t0.elapsed().as_secs_f64();
        let count = n as u32;
        // With progressive bushings the K&C rig is solved on the host (`batch::Host`).
        if !models[0].progressive() {
            let kc_chunk = GpuChunk {
                count,
                ..Default::default()
            };
            dispatch(&self.ctx, &self.fixed, per, &self.ctx.kc, kc_chunk)?;
        }
        let samples = sub_batch_samples(models, pairs);
        self.last_batch.submissions += self.scheduler.run_event(
            &self.ctx,
            self.ctx.bump(uniform_rays),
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
        for (index, (s, p)) in states.iter().zip(pairs).enumerate() {
            let want = models[p.event as usize].params.event.steps as u64 + 1;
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

    /// Every design of `designs` on every model of `models`, `[e][d]`, each on its own car
    /// (MODEL.md 2.1): the batch's distinct cars derived once each on the host
    /// ([`CarTable`]), the pairs of up to [`MAX_BATCH_EVENTS`] events flattened event by event
    /// into one batch of any mix of cars, cut into sub-batches only where the device's limits
    /// (or `max_batch`) require; K&C under progression and brake_band on the host in f64, on
    /// its own thread while the device runs the events ([`batch::Host`]).
    fn run_events(
        &mut self,
        models: &[&Model],
        designs: &[Design],
        progress: &dyn Progress,
    ) -> Result<Vec<Vec<Evaluation>>, BackendError> {
        for model in models {
            let (rays, steps) = (model.params.tire.ray_count, model.params.event.steps);
            if rays > MAX_RAYS || steps > MAX_STEPS {
                return Err(GpuError::TooLarge { rays, steps }.into());
            }
        }
        if designs.is_empty() {
            return Ok(vec![Vec::new(); models.len()]);
        }
        let t0 = Instant::now();
        let cars: Vec<Cars> = models.iter().map(|m| Cars::of(m, designs)).collect();
        let table = CarTable::new(&cars);
        self.last_batch = BatchTimes {
            cars_s: t0.elapsed().as_secs_f64(),
            records: table.len(),
            ray_tables: table.ray_sets(),
            ..BatchTimes::default()
        };
        let events: Vec<usize> = (0..models.len()).collect();
        let groups: Vec<Vec<usize>> = events.chunks(MAX_BATCH_EVENTS).map(<[_]>::to_vec).collect();
        let pairs: Vec<Vec<Pair>> = groups
            .iter()
            .map(|g| batch::pairs(g, &cars, &table))
            .collect();
        let fit = self.fit();
        let subs: Vec<Vec<Range<usize>>> =
            pairs.iter().map(|p| batch::cut(p, &table, fit)).collect();
        // The work as the sub-batches will run it: each one's samples count to the end of
        // its longest event.
        let mut total = 0u64;
        for ((g, p), ranges) in groups.iter().zip(&pairs).zip(&subs) {
            let ms: Vec<&Model> = g.iter().map(|&e| models[e]).collect();
            for r in ranges {
                total += r.len() as u64 * u64::from(sub_batch_samples(&ms, &p[r.clone()]));
            }
        }
        let mut tally = Tally {
            done: 0,
            total,
            progress,
        };
        let (host, ran) = std::thread::scope(|scope| {
            let host = scope.spawn(|| batch::Host::new(models, designs, &cars));
            let mut ran = || -> Result<Vec<Vec<batch::Ran>>, BackendError> {
                let mut out = Vec::with_capacity(groups.len());
                for ((g, p), ranges) in groups.iter().zip(&pairs).zip(&subs) {
                    let ms: Vec<&Model> = g.iter().map(|&e| models[e]).collect();
                    self.upload_events(&ms)?;
                    let mut per_group = Vec::with_capacity(ranges.len());
                    for r in ranges {
                        let sub = &p[r.clone()];
                        let (states, kc) =
                            self.run_sub_batch(&ms, sub, designs, &table, &mut tally)?;
                        per_group.push(batch::Ran {
                            range: r.clone(),
                            states,
                            kc,
                        });
                    }
                    out.push(per_group);
                }
                Ok(out)
            };
            let ran = ran();
            let host = host.join().expect("the host's thread does not panic");
            (host, ran)
        });
        let out = batch::join(models, designs, &cars, &host, &groups, &pairs, ran?);
        self.last_batch.pairs = pairs.iter().map(Vec::len).sum();
        self.last_batch.total_s = t0.elapsed().as_secs_f64();
        Ok(out)
    }
}

/// Samples of the longest event among `pairs` (in event order).
fn sub_batch_samples(models: &[&Model], pairs: &[Pair]) -> u32 {
    let (lo, hi) = (pairs[0].event, pairs[pairs.len() - 1].event);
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
