//! Throughput measurements, candidates per second, with every ratio measured within one run:
//! the CPU reference on one thread against all, and a GPU against the CPU reference.

use serde::Serialize;

use super::row::{ResultRow, Source};
use super::timed;
use super::verify::agreement;
use crate::backend::{
    Backend, BackendError, CpuBackend, GpuBackend, NoProgress, Precision, Progress,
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
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool can be built");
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
