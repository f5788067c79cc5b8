//! Throughput measurements, candidates per second, with every ratio measured within one run:
//! the CPU reference on one thread against all, the vector CPU backend against the reference,
//! and a GPU against the CPU reference.

use serde::Serialize;

use super::row::{ResultRow, Source};
use super::timed;
use super::verify::agreement;
use crate::backend::vector::lanes;
use crate::backend::{
    Backend, BackendError, CpuBackend, GpuBackend, NoProgress, Precision, Progress, VectorBackend,
};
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
    /// All threads over one, the best round of each.
    pub ratio: f64,
}

/// A rayon pool of one thread, for the one-thread rates.
fn one_thread() -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool can be built")
}

/// Thread scaling of the CPU f64 reference over `rounds` rounds that alternate one thread and
/// all, so that load from elsewhere on a shared machine hits both alike; the best round of
/// each counts. `progress` gives a sink per timed run by name.
pub fn cpu_thread_scaling(
    model: &Model,
    designs: &[Design],
    rounds: usize,
    progress: &dyn Fn(&str) -> Box<dyn Progress>,
) -> Result<ThreadScaling, BackendError> {
    let mut cpu = CpuBackend::new(Precision::F64);
    let threads = rayon::current_num_threads();
    let pool = one_thread();
    let (mut one, mut all) = (0.0f64, 0.0f64);
    for round in 1..=rounds {
        let bar = progress(&format!("1 thread {round}/{rounds}"));
        let r = pool.install(|| timed(&mut cpu, model, designs, &*bar))?;
        one = one.max(r.candidates_per_s);
        let label = format!("{threads} threads {round}/{rounds}");
        let r = timed(&mut cpu, model, designs, &*progress(&label))?;
        all = all.max(r.candidates_per_s);
    }
    Ok(ThreadScaling {
        backend: "cpu",
        n: designs.len(),
        threads,
        candidates_per_s_1_thread: one,
        candidates_per_s_all_threads: all,
        rounds,
        ratio: all / one,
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
    /// One thread each, the best round of each.
    pub reference_candidates_per_s_1_thread: f64,
    pub vector_f64_candidates_per_s_1_thread: f64,
    pub vector_f32_candidates_per_s_1_thread: f64,
    /// Vector f64 / f32 over the scalar f64 reference, one thread each.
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
/// vector f64 backend on all threads, over `rounds` rounds that alternate them; the best
/// round of each counts.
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
    let pool = one_thread();
    let (mut r1, mut f64_1, mut f32_1, mut f64_all) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut last = None;
    for round in 1..=rounds {
        let label = |what: &str| format!("{what}, 1 thread {round}/{rounds}");
        let bar = progress(&label("reference f64"));
        let r = pool.install(|| timed(&mut reference, model, designs, &*bar))?;
        r1 = r1.max(r.candidates_per_s);
        let bar = progress(&label("vector f64"));
        let a = pool.install(|| timed(&mut v64, model, designs, &*bar))?;
        f64_1 = f64_1.max(a.candidates_per_s);
        let bar = progress(&label("vector f32"));
        let b = pool.install(|| timed(&mut v32, model, designs, &*bar))?;
        f32_1 = f32_1.max(b.candidates_per_s);
        let label = format!("vector f64, {threads} threads {round}/{rounds}");
        let all = timed(&mut v64, model, designs, &*progress(&label))?;
        f64_all = f64_all.max(all.candidates_per_s);
        last = Some((r, a, b));
    }
    let (r, a, b) = last.expect("at least one round");
    let pairs = || r.evaluations.iter().zip(&a.evaluations);
    let space = &model.params.design;
    let rows = |bk: &dyn Backend, evals| ResultRow::batch(evals, space, &Source::of(bk));
    let f32_agree = agreement(
        &rows(&v32, &b.evaluations),
        &rows(&reference, &r.evaluations),
    );
    Ok(VectorScaling {
        scaling: ThreadScaling {
            backend: "cpu",
            n: designs.len(),
            threads,
            candidates_per_s_1_thread: f64_1,
            candidates_per_s_all_threads: f64_all,
            rounds,
            ratio: f64_all / f64_1,
        },
        isa: v64.isa.name(),
        lanes_f64: lanes(Precision::F64, v64.isa),
        lanes_f32: lanes(Precision::F32, v32.isa),
        reference_candidates_per_s_1_thread: r1,
        vector_f64_candidates_per_s_1_thread: f64_1,
        vector_f32_candidates_per_s_1_thread: f32_1,
        vector_f64_ratio: f64_1 / r1,
        vector_f32_ratio: f32_1 / r1,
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
}

/// Times `gpu` and the CPU reference on `designs`, after warming the GPU's buffers and chunk
/// size on one design.
pub fn gpu_vs_cpu(
    model: &Model,
    designs: &[Design],
    gpu: &mut GpuBackend,
    progress: &dyn Fn(&str) -> Box<dyn Progress>,
) -> Result<GpuVsCpu, BackendError> {
    let mut cpu = CpuBackend::new(Precision::F64);
    gpu.evaluate(model, &designs[..designs.len().min(1)], &NoProgress)?;
    let g = timed(gpu, model, designs, &*progress("gpu"))?;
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
    })
}
