//! Throughput measurements, candidates per second, with every ratio measured within one run:
//! the CPU reference on one thread against all, the vector CPU backend against the reference,
//! and a GPU against the CPU reference.

use serde::Serialize;

use super::row::{ResultRow, Source};
use super::timed;
use super::verify::agreement;
use crate::backend::vector::lanes;
use crate::backend::{
    Backend, BackendError, CpuBackend, Evaluation, GpuBackend, NoProgress, Precision, Progress,
    VectorBackend,
};
use std::time::Instant;

use crate::model::{Design, Model};

/// The CPU reference on one thread against all threads.
#[derive(Clone, Debug, Serialize)]
pub struct ThreadScaling {
    pub backend: &'static str,
    pub n: usize,
    pub threads: usize,
    pub candidates_per_s_1_thread: f64,
    pub candidates_per_s_all_threads: f64,
    pub rounds: usize,
    /// All threads over one: the median, over the slices, of the two's ratio on each slice.
    pub ratio: f64,
}

/// A rayon pool of one thread, for the one-thread rates.
fn one_thread() -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool can be built")
}

/// Designs per slice of a paired measurement. The paths take turns on each slice (a few
/// seconds for all of them on a CPU), so the load from elsewhere on a shared machine, which
/// comes and goes, falls on the paths of a slice alike; a ratio is the median over the slices
/// of the paths' ratio on each. (At 64 designs, 16 packs, two threads lost a tenth to their
/// start and tail: 1.65 against 1.96 for whole batches, same machine and hour.)
pub const SLICE: usize = 128;

/// The median of `v` (not empty).
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Items per second over paired slices (`sizes[s]` items in `seconds[s]`), the median.
fn median_rate(sizes: &[usize], seconds: &[f64]) -> f64 {
    median(
        sizes
            .iter()
            .zip(seconds)
            .map(|(&n, t)| n as f64 / t.max(1e-12))
            .collect(),
    )
}

/// `a[s] / b[s]` over paired slices, the median.
fn median_ratio(a: &[f64], b: &[f64]) -> f64 {
    median(a.iter().zip(b).map(|(x, y)| x / y.max(1e-12)).collect())
}

/// Reports a slice's progress as part of a whole round's.
struct Part<'a> {
    round: &'a dyn Progress,
    before: u64,
    total: u64,
}

impl Progress for Part<'_> {
    fn update(&self, done: u64, _: u64) {
        self.round.update(self.before + done, self.total);
    }
}

/// Per-slice times of a paired measurement: `seconds[p][s]` is path p's on slice s (the
/// slices of every round in turn), `last[p]` path p's evaluations in the last round.
struct Slices {
    seconds: Vec<Vec<f64>>,
    last: Vec<Vec<Evaluation>>,
    sizes: Vec<usize>,
}

impl Slices {
    /// Path `a`'s time over path `b`'s (b's rate over a's), the median over the slices.
    fn ratio(&self, a: usize, b: usize) -> f64 {
        median_ratio(&self.seconds[a], &self.seconds[b])
    }
    /// Path `p`'s candidates per second, the median over the slices.
    fn rate(&self, p: usize) -> f64 {
        median_rate(&self.sizes, &self.seconds[p])
    }
}

/// Runs each path, (backend index, one thread or all), on each slice of `designs` in turn,
/// `rounds` times over; one progress sink per round.
fn paired_slices(
    model: &Model,
    designs: &[Design],
    rounds: usize,
    backends: &mut [&mut (dyn Backend + Send)],
    paths: &[(usize, bool)],
    progress: &dyn Fn(&str) -> Box<dyn Progress>,
) -> Result<Slices, BackendError> {
    let pool = one_thread();
    let threads = rayon::current_num_threads();
    let names: Vec<String> = paths
        .iter()
        .map(|&(b, one)| {
            let on = if one { 1 } else { threads };
            format!("{} on {on}", backends[b].describe())
        })
        .collect();
    let mut out = Slices {
        seconds: vec![Vec::new(); paths.len()],
        last: vec![Vec::new(); paths.len()],
        sizes: Vec::new(),
    };
    let total = (designs.len() * paths.len()) as u64;
    for round in 1..=rounds {
        let bar = progress(&format!("round {round}/{rounds}: {}", names.join(", ")));
        let mut before = 0;
        for p in out.last.iter_mut() {
            p.clear();
        }
        for slice in designs.chunks(SLICE) {
            out.sizes.push(slice.len());
            for (p, &(b, one)) in paths.iter().enumerate() {
                let part = Part {
                    round: &*bar,
                    before,
                    total,
                };
                let backend = &mut *backends[b];
                let t = if one {
                    pool.install(|| timed(backend, model, slice, &part))?
                } else {
                    timed(backend, model, slice, &part)?
                };
                out.seconds[p].push(t.seconds);
                out.last[p].extend(t.evaluations);
                before += slice.len() as u64;
            }
        }
    }
    Ok(out)
}

/// Thread scaling of the CPU f64 reference over `rounds` rounds: on each slice of the designs
/// in turn, one thread and all (see [`SLICE`]). `progress` gives a sink per round by name.
pub fn cpu_thread_scaling(
    model: &Model,
    designs: &[Design],
    rounds: usize,
    progress: &dyn Fn(&str) -> Box<dyn Progress>,
) -> Result<ThreadScaling, BackendError> {
    let mut cpu = CpuBackend::new(Precision::F64);
    let threads = rayon::current_num_threads();
    let s = paired_slices(
        model,
        designs,
        rounds,
        &mut [&mut cpu],
        &[(0, true), (0, false)],
        progress,
    )?;
    Ok(ThreadScaling {
        backend: "cpu",
        n: designs.len(),
        threads,
        candidates_per_s_1_thread: s.rate(0),
        candidates_per_s_all_threads: s.rate(1),
        rounds,
        ratio: s.ratio(0, 1),
    })
}

/// The vector CPU backend against the scalar reference: each on one thread, and the vector
/// f64 backend on all threads. Its JSON starts with the fields of [`ThreadScaling`], for the
/// vector f64 backend (the default CPU path).
#[derive(Clone, Debug, Serialize)]
pub struct VectorScaling {
    #[serde(flatten)]
    pub scaling: ThreadScaling,
    /// The instruction set the lanes ran in (`avx2` or `baseline`).
    pub isa: &'static str,
    pub lanes_f64: usize,
    pub lanes_f32: usize,
    /// One thread each, the median over the slices.
    pub reference_candidates_per_s_1_thread: f64,
    pub vector_f64_candidates_per_s_1_thread: f64,
    pub vector_f32_candidates_per_s_1_thread: f64,
    /// Vector f64 / f32 over the scalar f64 reference, one thread each: the median over the
    /// slices of the ratio on each.
    pub vector_f64_ratio: f64,
    pub vector_f32_ratio: f64,
    /// Designs whose vector f64 outcome is the reference's bit for bit, and the largest
    /// relative difference of any output of any design.
    pub vector_f64_bitwise_equal: usize,
    pub vector_f64_max_rel_diff: f64,
    /// Whether the f32 lanes agree with the reference within `verify`'s tolerances.
    pub vector_f32_agrees: bool,
}

/// The largest relative difference between two outcomes' outputs (0 for the same divergence,
/// infinite for different statuses).
pub fn outcome_rel_diff(a: &crate::model::Outcome, b: &crate::model::Outcome) -> f64 {
    match (a.outputs(), b.outputs()) {
        (Some(x), Some(y)) => x
            .numbers()
            .iter()
            .zip(y.numbers().iter())
            .map(|((_, p), (_, q))| {
                if p == q {
                    0.0
                } else {
                    (p - q).abs() / p.abs().max(q.abs())
                }
            })
            .fold(0.0, f64::max),
        (None, None) if a == b => 0.0,
        _ => f64::INFINITY,
    }
}

/// Times the scalar reference and the vector backend in f64 and f32 on one thread, and the
/// vector f64 backend on all threads, over `rounds` rounds: on each slice of the designs in
/// turn (see [`SLICE`]), so every ratio is the median of ratios on the same slice, measured
/// within a second of each other.
pub fn cpu_vector_scaling(
    model: &Model,
    designs: &[Design],
    rounds: usize,
    progress: &dyn Fn(&str) -> Box<dyn Progress>,
) -> Result<VectorScaling, BackendError> {
    let mut reference = CpuBackend::new(Precision::F64);
    let mut v64 = VectorBackend::new(Precision::F64);
    let mut v32 = VectorBackend::new(Precision::F32);
    let threads = rayon::current_num_threads();
    let (isa, lanes_f64, lanes_f32) = (
        v64.isa.name(),
        lanes(Precision::F64, v64.isa),
        lanes(Precision::F32, v32.isa),
    );
    let (src_ref, src_32) = (Source::of(&reference), Source::of(&v32));
    // Paths: 0 reference, 1 f64 lanes, 2 f32 lanes (one thread each), 3 f64 lanes on all.
    let s = paired_slices(
        model,
        designs,
        rounds,
        &mut [&mut reference, &mut v64, &mut v32],
        &[(0, true), (1, true), (2, true), (1, false)],
        progress,
    )?;
    let (r, a, b) = (&s.last[0], &s.last[1], &s.last[2]);
    let pairs = || r.iter().zip(a);
    let space = &model.params.design;
    let f32_agree = agreement(
        &ResultRow::batch(b, space, &src_32),
        &ResultRow::batch(r, space, &src_ref),
    );
    let (r1, f64_1, f32_1) = (s.rate(0), s.rate(1), s.rate(2));
    Ok(VectorScaling {
        scaling: ThreadScaling {
            backend: "cpu",
            n: designs.len(),
            threads,
            candidates_per_s_1_thread: f64_1,
            candidates_per_s_all_threads: s.rate(3),
            rounds,
            ratio: s.ratio(1, 3),
        },
        isa,
        lanes_f64,
        lanes_f32,
        reference_candidates_per_s_1_thread: r1,
        vector_f64_candidates_per_s_1_thread: f64_1,
        vector_f32_candidates_per_s_1_thread: f32_1,
        vector_f64_ratio: s.ratio(0, 1),
        vector_f32_ratio: s.ratio(0, 2),
        vector_f64_bitwise_equal: pairs().filter(|(x, y)| x == y).count(),
        vector_f64_max_rel_diff: pairs()
            .map(|(x, y)| outcome_rel_diff(&x.dynamic, &y.dynamic))
            .fold(0.0, f64::max),
        vector_f32_agrees: f32_agree.passes(),
    })
}

/// A GPU against the CPU f64 reference on the same designs.
#[derive(Clone, Debug, Serialize)]
pub struct GpuVsCpu {
    pub device: String,
    pub device_type: String,
    pub n: usize,
    pub gpu_candidates_per_s: f64,
    pub cpu_candidates_per_s: f64,
    /// GPU over CPU.
    pub ratio: f64,
    pub cpu_threads: usize,
    pub r4_max_rel_err: f64,
    pub kc_max_abs_err_deg: f64,
    /// Whether the two agree within MODEL.md's tolerances.
    pub agree: bool,
    /// Where the GPU batch's time went: its distinct cars' derivation and upload on the
    /// host against the batch.
    pub gpu_batch: crate::backend::gpu::BatchTimes,
}

/// Times `gpu` and the CPU reference on `designs`, after warming the GPU's buffers and chunk
/// size on one design and making its pipelines.
pub fn gpu_vs_cpu(
    model: &Model,
    designs: &[Design],
    gpu: &mut GpuBackend,
    progress: &dyn Fn(&str) -> Box<dyn Progress>,
) -> Result<GpuVsCpu, BackendError> {
    let mut cpu = CpuBackend::new(Precision::F64);
    gpu.evaluate(model, &designs[..designs.len().min(1)], &NoProgress)?;
    gpu.ctx.warm();
    let g = timed(gpu, model, designs, &*progress("gpu"))?;
    let gpu_batch = gpu.last_batch;
    let c = timed(&mut cpu, model, designs, &*progress("cpu"))?;
    let space = &model.params.design;
    let rows = |b: &dyn Backend, evals| {
        let source = Source::of(b);
        ResultRow::batch(evals, space, &source)
    };
    let agree = agreement(&rows(gpu, &g.evaluations), &rows(&cpu, &c.evaluations));
    Ok(GpuVsCpu {
        device: gpu.ctx.describe(),
        device_type: format!("{:?}", gpu.ctx.info.device_type),
        n: designs.len(),
        gpu_candidates_per_s: g.candidates_per_s,
        cpu_candidates_per_s: c.candidates_per_s,
        ratio: g.candidates_per_s / c.candidates_per_s,
        cpu_threads: rayon::current_num_threads(),
        r4_max_rel_err: agree.r4_max_rel_err,
        kc_max_abs_err_deg: agree.kc_max(),
        agree: agree.passes(),
        gpu_batch,
    })
}

/// Throughput with events: one backend on the (design, event) pairs of `models` x designs,
/// three ways on the same pairs, paired slice by slice (see [`SLICE`]).
#[derive(Clone, Debug, Serialize)]
pub struct EventsThroughput {
    pub backend: String,
    pub events: usize,
    /// Designs per slice and pairs per slice (designs times events).
    pub designs_per_slice: usize,
    pub pairs_per_slice: usize,
    pub pairs: usize,
    pub rounds: usize,
    /// Pairs per second: the pairs as one batch (`Backend::evaluate_events`), the same pairs
    /// as one batch per event, and as many designs on the first event alone.
    pub pairs_per_s_one_batch: f64,
    pub pairs_per_s_by_event: f64,
    pub candidates_per_s_first_event_alone: f64,
    /// One batch over one batch per event, and over the first event alone (its steps times
    /// the events' mean steps over its own, so that a ratio of 1 is the same work per step):
    /// the median over the slices of the ratio on each.
    pub one_batch_over_by_event: f64,
    pub one_batch_over_first_event_alone: f64,
    /// Mean steps of the events over the first event's.
    pub steps_ratio: f64,
    /// Whether the one batch gave every pair the evaluation of its event's own batch, bit
    /// for bit.
    pub bitwise_equal: bool,
}

/// Times `backend` on designs x `models` three ways, slice by slice in turn, `rounds` times:
/// one batch of pairs, one batch per event, and the first event alone on as many designs as
/// the slice has pairs. `designs` holds the pairs' designs (a slice holds
/// `SLICE / events` of them, at least one) and at least as many again for the first event
/// alone.
pub fn events_throughput(
    models: &[&Model],
    designs: &[Design],
    rounds: usize,
    backend: &mut dyn Backend,
    progress: &dyn Fn(&str) -> Box<dyn Progress>,
) -> Result<EventsThroughput, BackendError> {
    let e = models.len();
    let per = (SLICE / e).max(1);
    let n = (designs.len() / per).max(1) * per;
    let pairs_designs = &designs[..n.min(designs.len())];
    // Warm buffers and the GPU's chunk size.
    backend.evaluate_events(models, &pairs_designs[..1], &NoProgress)?;
    let mut t = [Vec::new(), Vec::new(), Vec::new()];
    let mut equal = true;
    let mut sizes = Vec::new();
    for round in 1..=rounds {
        let bar = progress(&format!(
            "round {round}/{rounds}: one batch, by event, first alone"
        ));
        let slices: Vec<&[Design]> = pairs_designs.chunks(per).collect();
        for (s, slice) in slices.iter().enumerate() {
            bar.update(s as u64, slices.len() as u64);
            let pairs = slice.len() * e;
            sizes.push(pairs);
            let t0 = Instant::now();
            let one = backend.evaluate_events(models, slice, &NoProgress)?;
            t[0].push(t0.elapsed().as_secs_f64());
            let t0 = Instant::now();
            let mut by_event = Vec::with_capacity(e);
            for m in models {
                by_event.push(backend.evaluate(m, slice, &NoProgress)?);
            }
            t[1].push(t0.elapsed().as_secs_f64());
            // As many designs as the slice has pairs, on the first event.
            let alone: Vec<Design> = (0..pairs)
                .map(|i| designs[i % designs.len()].clone())
                .collect();
            let t0 = Instant::now();
            backend.evaluate(models[0], &alone, &NoProgress)?;
            t[2].push(t0.elapsed().as_secs_f64());
            equal &= one == by_event;
        }
        bar.update(slices.len() as u64, slices.len() as u64);
    }
    let steps = |m: &Model| f64::from(m.params.event.steps + 1);
    let steps_ratio = models.iter().map(|m| steps(m)).sum::<f64>() / e as f64 / steps(models[0]);
    let rate = |p: usize| median_rate(&sizes, &t[p]);
    let ratio = |a: usize, b: usize, scale: f64| scale * median_ratio(&t[b], &t[a]);
    Ok(EventsThroughput {
        backend: backend.describe(),
        events: e,
        designs_per_slice: per,
        pairs_per_slice: per * e,
        pairs: pairs_designs.len() * e,
        rounds,
        pairs_per_s_one_batch: rate(0),
        pairs_per_s_by_event: rate(1),
        candidates_per_s_first_event_alone: rate(2),
        one_batch_over_by_event: ratio(0, 1, 1.0),
        one_batch_over_first_event_alone: ratio(0, 2, steps_ratio),
        steps_ratio,
        bitwise_equal: equal,
    })
}

/// The cost of progressive bushings (MODEL.md 1.3) on one event: the same designs on the
/// event's progressive model and on its linear twin, paired slice by slice.
#[derive(Clone, Debug, Serialize)]
pub struct ProgressionCost {
    pub event: String,
    pub linear_candidates_per_s: f64,
    pub progressive_candidates_per_s: f64,
    /// Progressive time over linear time, the median over the slices of the ratio on each.
    pub progressive_over_linear: f64,
    /// The K&C rig's Newton at the load alone (`backend::kc_batch`, f64 on every thread: what
    /// the GPU backend runs on the host with progression): designs per second, and its time
    /// over the progressive evaluation's, the median over the slices.
    pub kc_newton_candidates_per_s: f64,
    pub kc_newton_share: f64,
}

/// Times `backend` on `designs` for each event (name, progressive model, linear twin), the
/// two models in turn on each slice (see [`SLICE`]), the order swapped every other slice,
/// `rounds` times over.
pub fn progression_cost(
    events: &[(&str, &Model, &Model)],
    designs: &[Design],
    rounds: usize,
    backend: &mut dyn Backend,
    progress: &dyn Fn(&str) -> Box<dyn Progress>,
) -> Result<Vec<ProgressionCost>, BackendError> {
    let mut out = Vec::with_capacity(events.len());
    for &(name, progressive, linear) in events {
        // Warm buffers and the GPU's chunk size.
        for m in [linear, progressive] {
            backend.evaluate(m, &designs[..1], &NoProgress)?;
        }
        let mut t: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
        let mut sizes = Vec::new();
        for round in 1..=rounds {
            let bar = progress(&format!(
                "{name}, round {round}/{rounds}: linear and progressive"
            ));
            let slices: Vec<&[Design]> = designs.chunks(SLICE).collect();
            for (s, slice) in slices.iter().enumerate() {
                bar.update(s as u64, slices.len() as u64);
                sizes.push(slice.len());
                let order = if s % 2 == 0 { [0, 1] } else { [1, 0] };
                for p in order {
                    let m = [linear, progressive][p];
                    let t0 = Instant::now();
                    backend.evaluate(m, slice, &NoProgress)?;
                    t[p].push(t0.elapsed().as_secs_f64());
                }
                let t0 = Instant::now();
                std::hint::black_box(crate::backend::kc_batch(progressive, slice));
                t[2].push(t0.elapsed().as_secs_f64());
            }
            bar.update(slices.len() as u64, slices.len() as u64);
        }
        let rate = |p: usize| median_rate(&sizes, &t[p]);
        out.push(ProgressionCost {
            event: name.to_string(),
            linear_candidates_per_s: rate(0),
            progressive_candidates_per_s: rate(1),
            progressive_over_linear: median_ratio(&t[1], &t[0]),
            kc_newton_candidates_per_s: rate(2),
            kc_newton_share: median_ratio(&t[2], &t[1]),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratios_pair_the_paths_slice_by_slice() {
        // Path 1 is twice as fast as path 0 on every slice, while the machine's speed swings
        // by 10x between slices: the paired ratio sees 2 exactly.
        let s = Slices {
            seconds: vec![vec![2.0, 20.0, 4.0], vec![1.0, 10.0, 2.0]],
            last: vec![Vec::new(); 2],
            sizes: vec![64, 64, 64],
        };
        assert_eq!(s.ratio(0, 1), 2.0);
        assert_eq!(s.rate(1), 32.0);
        assert_eq!(median(vec![3.0, 1.0, 2.0, 10.0]), 2.5);
    }

    #[test]
    fn every_path_runs_every_slice_of_every_round() {
        let model = Model::paper();
        let designs = crate::search::sample::uniform_log(&model.params.design, SLICE + 3, 1);
        let mut cpu = CpuBackend::new(Precision::F64);
        let progress = |_: &str| -> Box<dyn Progress> { Box::new(NoProgress) };
        let s = paired_slices(
            &model,
            &designs,
            2,
            &mut [&mut cpu],
            &[(0, true), (0, false)],
            &progress,
        )
        .unwrap();
        assert_eq!(s.sizes, vec![SLICE, 3, SLICE, 3]);
        for p in 0..2 {
            assert_eq!(s.seconds[p].len(), 4);
            assert_eq!(s.last[p].len(), SLICE + 3);
        }
        assert_eq!(s.last[0], s.last[1]);
    }
}
