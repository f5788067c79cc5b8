//! Scheduling one sub-batch's event on the device: chunks of steps, one submission each,
//! sized adaptively to about `GpuOptions::target_submit_s` of work and capped where a software
//! adapter would cut a long invocation short.

use std::time::Instant;

use super::buffers::{Fixed, MAX_STEPS_PER_SUBMIT, PerCandidate, STEP_TABLE_ENTRIES, map_read};
use super::context::GpuContext;
use super::layout::{ChunkMode, GpuChunk, GpuControl, GpuStep, WORKGROUP_SIZE};
use super::{GpuError, GpuOptions};
use crate::backend::Progress;
use crate::model::Model;

/// Loop iterations llvmpipe (lavapipe) lets one invocation run per dispatch: its loop limiter
/// counts every iteration of every loop in a shader invocation against one budget of 65535
/// and silently leaves the loop when it runs out (Mesa 22). Measured here: a 300-step chunk
/// stopped after about 215 samples.
const SOFTWARE_LOOP_BUDGET: u32 = 65_535;

/// Most steps one submission may hold on a software adapter, each step budgeted as one that
/// reaches the road (`road`) or as a flat-road step: the loop iterations of one step must fit
/// the budget, with a margin of 2. Per right-hand side (four a step): the flat-road walk (at
/// most every ray of one side and the centre), the `once` loop of the bump and, reaching the
/// road, its band (at most every ray, each looping over the road's `pieces`, its segments
/// and arcs), and the element loop; per sample the divergence check's element loop and the
/// statistics loop. Without the road's pieces in the count, a road of 4 segments and 5 arcs
/// lost 135 of 10,001 samples on lavapipe (caught as [`GpuError::Incomplete`]).
pub fn software_steps_limit(ray_count: usize, pieces: usize, road: bool) -> u32 {
    let rays = ray_count as u32;
    let band = if road { rays * (1 + pieces as u32) } else { 0 };
    let per_rhs = (rays / 2 + 1) + 1 + band + 6;
    let per_step = 4 * per_rhs + 6 + 5 + 1;
    (SOFTWARE_LOOP_BUDGET / per_step / 2).max(1)
}

/// Records one dispatch of `pipeline` over the first `chunk.count` candidates and waits for it.
pub(super) fn dispatch(
    ctx: &GpuContext,
    fixed: &Fixed,
    per: &PerCandidate,
    pipeline: &wgpu::ComputePipeline,
    chunk: GpuChunk,
) -> Result<(), GpuError> {
    submit(ctx, fixed, per, pipeline, chunk, false)
}

/// [`dispatch`] on a software adapter, with what the submission reports ([`GpuControl`]),
/// copied for reading in the same submission.
fn dispatch_reporting(
    ctx: &GpuContext,
    fixed: &Fixed,
    per: &PerCandidate,
    pipeline: &wgpu::ComputePipeline,
    chunk: GpuChunk,
) -> Result<GpuControl, GpuError> {
    ctx.queue
        .write_buffer(&fixed.control, 0, bytemuck::bytes_of(&GpuControl::CLEAR));
    submit(ctx, fixed, per, pipeline, chunk, true)?;
    Ok(map_read::<GpuControl>(ctx, &fixed.read_control, 1)?[0])
}

/// One submission of `pipeline` over `chunk`, with the control words copied into their
/// mappable twin where `report`, and the wait for it.
fn submit(
    ctx: &GpuContext,
    fixed: &Fixed,
    per: &PerCandidate,
    pipeline: &wgpu::ComputePipeline,
    chunk: GpuChunk,
    report: bool,
) -> Result<(), GpuError> {
    ctx.queue
        .write_buffer(&fixed.chunk, 0, bytemuck::bytes_of(&chunk));
    let mut enc = ctx
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
    {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: None,
            timestamp_writes: None,
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &per.bind_group, &[]);
        pass.dispatch_workgroups(chunk.count.div_ceil(WORKGROUP_SIZE), 1, 1);
    }
    if report {
        let size = std::mem::size_of::<GpuControl>() as u64;
        enc.copy_buffer_to_buffer(&fixed.control, 0, &fixed.read_control, 0, size);
    }
    ctx.queue.submit([enc.finish()]);
    ctx.wait()
}

/// Chunk sizing that carries over from one sub-batch to the next, in candidate-steps: a
/// submission's time is learned per step at the number of candidates it ran, so a batch of
/// another size starts from what its own size takes, not from another size's step count (a
/// 1-design warm-up once taught 10,000 steps, which a later batch of a million took as one
/// submission seconds long).
pub(super) struct Scheduler {
    /// Seconds per step of the last adaptive submission and the candidates it ran.
    pub last: Option<(f64, u32)>,
    /// Segments and arcs of the road table uploaded with the model's parameters (what each
    /// ray's hit loops over: [`software_steps_limit`]).
    pub road_pieces: usize,
}

/// Candidate-steps of the first submission before anything is learned.
const FIRST_CANDIDATE_STEPS: u64 = 65_536;

impl Scheduler {
    pub fn new() -> Self {
        Self {
            last: None,
            road_pieces: 0,
        }
    }

    /// Steps of the first submission of `count` candidates aiming at `target_s` seconds: from
    /// the last submission's time per step, taken as at least as long per step for fewer
    /// candidates and as growing with the count for more (so the estimate errs short), or
    /// [`FIRST_CANDIDATE_STEPS`] over the count before any.
    fn first_steps(&self, count: u32, target_s: f64) -> f64 {
        let count = count.max(1);
        match self.last {
            Some((per_step, at)) => {
                let scale = (f64::from(count) / f64::from(at.max(1))).max(1.0);
                target_s / (per_step * scale).max(1e-9)
            }
            None => (FIRST_CANDIDATE_STEPS / u64::from(count)).max(1) as f64,
        }
    }
}

/// Where a sub-batch's progress is counted: candidate-steps done of the batch's total.
pub(super) struct Tally<'a> {
    pub done: u64,
    pub total: u64,
    pub progress: &'a dyn Progress,
}

impl Scheduler {
    /// Integrates the events of the `count` candidates already in `per` (of the uploaded
    /// events `models`) over their first `samples` samples, chunk by chunk, with `bump`
    /// (the event's pipeline for where the sub-batch's rays are: `GpuContext::bump`); returns
    /// the submissions it took.
    #[allow(clippy::too_many_arguments)]
    pub fn run_event(
        &mut self,
        ctx: &GpuContext,
        bump: &wgpu::ComputePipeline,
        fixed: &Fixed,
        per: &PerCandidate,
        options: &GpuOptions,
        models: &[&Model],
        samples: u32,
        count: u32,
        tally: &mut Tally<'_>,
    ) -> Result<usize, GpuError> {
        // The step table holds every event's rows of one submission.
        let table_cap = (STEP_TABLE_ENTRIES / models.len().max(1) as u32).max(1);
        let rays = models[0].params.tire.ray_count;
        let cap = |mode: ChunkMode| {
            match mode {
                ChunkMode::Free => MAX_STEPS_PER_SUBMIT,
                ChunkMode::Flat => software_steps_limit(rays, self.road_pieces, false),
                ChunkMode::Road => software_steps_limit(rays, self.road_pieces, true),
            }
            .min(table_cap)
        };
        // A software adapter's loop limiter is met by budgeting each chunk: flat-road chunks
        // until a pair's next step could reach the road, then chunks that reach it until no
        // pair's last step did. The paper's event runs 470 of its 10,001 steps in chunks that
        // reach the road: 133 submissions, where the road's budget for every step took 1,001.
        let mut mode = if ctx.is_software() && !options.ignore_software_limit {
            ChunkMode::Flat
        } else {
            ChunkMode::Free
        };
        let mut steps = match options.steps_per_submit {
            Some(n) => n,
            None => self
                .first_steps(count, options.target_submit_s)
                .clamp(1.0, f64::from(cap(mode))) as u32,
        };
        let mut first = 0u32;
        let mut submissions = 0;
        while first < samples {
            submissions += 1;
            let end = first.saturating_add(steps.clamp(1, cap(mode))).min(samples);
            let table: Vec<GpuStep> = models
                .iter()
                .flat_map(|m| GpuStep::chunk(m, first, end))
                .collect();
            ctx.queue
                .write_buffer(&fixed.steps, 0, bytemuck::cast_slice(&table));
            let chunk = GpuChunk {
                first_step: first,
                end_step: end,
                count,
                stride: end - first,
                mode: mode as u32,
                ..GpuChunk::default()
            };
            let t0 = Instant::now();
            // Where every pair has got to, and the next chunk's budget.
            let (reached, next_mode) = match mode {
                ChunkMode::Free => {
                    dispatch(ctx, fixed, per, bump, chunk)?;
                    (end, ChunkMode::Free)
                }
                ChunkMode::Flat => {
                    let report = dispatch_reporting(ctx, fixed, per, bump, chunk)?;
                    if report.stopped_at < end {
                        (report.stopped_at.max(first), ChunkMode::Road)
                    } else {
                        (end, ChunkMode::Flat)
                    }
                }
                ChunkMode::Road => {
                    let report = dispatch_reporting(ctx, fixed, per, bump, chunk)?;
                    let next = if report.reaching != 0 {
                        ChunkMode::Road
                    } else {
                        ChunkMode::Flat
                    };
                    (end, next)
                }
            };
            let elapsed = t0.elapsed().as_secs_f64();
            tally.done += u64::from(reached - first) * u64::from(count);
            tally.progress.update(tally.done, tally.total);
            if options.steps_per_submit.is_none() {
                let per_step = elapsed.max(1e-6) / f64::from(end - first);
                self.last = Some((per_step, count));
                let next = (options.target_submit_s / per_step).clamp(1.0, f64::from(cap(mode)));
                // Grow at most 4x per submission so one slow chunk is never a surprise.
                steps = (next as u32).min(steps.saturating_mul(4)).max(1);
            }
            first = reached;
            mode = next_mode;
        }
        Ok(submissions)
    }
}

#[cfg(test)]
mod first_submission_tests {
    use super::*;

    #[test]
    fn a_batch_starts_from_the_candidate_steps_it_can_take_in_the_target_time() {
        let fresh = Scheduler::new();
        // Before anything is learned: 65,536 candidate-steps.
        assert_eq!(fresh.first_steps(1_000_000, 0.2), 1.0);
        assert_eq!(fresh.first_steps(4096, 0.2), 16.0);
        // Learned: 1 ms a step at 1,000 candidates.
        let s = Scheduler {
            last: Some((1e-3, 1000)),
            ..Scheduler::new()
        };
        assert!((s.first_steps(1000, 0.2) - 200.0).abs() < 1e-9);
        // Four times the candidates: a quarter of the steps.
        assert!((s.first_steps(4000, 0.2) - 50.0).abs() < 1e-9);
        // A warm-up of one design teaches nothing that lengthens a larger batch's first
        // submission, and a smaller batch is not assumed faster a step.
        assert!((s.first_steps(10, 0.2) - 200.0).abs() < 1e-9);
        let warm = Scheduler {
            last: Some((2e-5, 1)),
            ..Scheduler::new()
        };
        let steps = warm.first_steps(1_000_000, 0.2);
        assert!(steps * 2e-5 * 1e6 <= 0.2 + 1e-9, "{steps} steps");
    }
}
