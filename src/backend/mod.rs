//! Batch evaluation of many designs for one scenario: the CPU reference (rayon) and the GPU
//! kernel (wgpu) behind one [`Backend`] trait, and the choice between them.

pub mod cars;
pub mod cpu;
pub mod gpu;
pub mod vector;

use crate::model::brake;
use crate::model::kc::{self, KcResult};
use crate::model::{Design, Model, Outcome};

pub use crate::model::Evaluation;
pub use cpu::CpuBackend;
pub use gpu::{AdapterPolicy, GpuBackend, GpuError};
pub use vector::VectorBackend;

/// Float type of an evaluation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    /// The reference.
    F64,
    /// The GPU kernel's, and the CPU's mirror of it.
    F32,
}

impl Precision {
    pub fn name(self) -> &'static str {
        match self {
            Precision::F64 => "f64",
            Precision::F32 => "f32",
        }
    }
}

/// Receives progress as (done, total) work units; units are backend specific (candidates for
/// the CPU, candidate-steps for the GPU), so only the ratio means anything.
pub trait Progress: Sync {
    fn update(&self, done: u64, total: u64);
}

/// Reports nothing.
pub struct NoProgress;

impl Progress for NoProgress {
    fn update(&self, _: u64, _: u64) {}
}

/// The progress of one part of a larger run as the whole's: the part's fraction done, of its
/// `size` units, after the `done` of the run's `total` that came before it.
pub struct Within<'a> {
    pub outer: &'a dyn Progress,
    pub done: usize,
    pub size: usize,
    pub total: usize,
}

impl Progress for Within<'_> {
    fn update(&self, done: u64, total: u64) {
        let fraction = done as f64 / total.max(1) as f64;
        let at = self.done + (fraction * self.size as f64) as usize;
        self.outer.update(at as u64, self.total as u64);
    }
}

/// Why a whole batch failed: only what the caller can't prevent (device lost, out of memory).
/// A diverged candidate is never an error; it is a status in its outcome.
#[derive(Debug, thiserror::Error)]
pub enum BackendError {
    #[error(transparent)]
    Gpu(#[from] GpuError),
}

/// Evaluates batches of designs; one outcome per design, in order.
pub trait Backend {
    /// What runs the batch, e.g. `cpu (rayon, f64)` or the GPU adapter; the
    /// same for any thread count, since it is written into result rows.
    fn describe(&self) -> String;

    /// The float type of its results.
    fn precision(&self) -> Precision;

    /// The CPU threads it evaluates on, where that is what it scales with.
    fn threads(&self) -> Option<usize> {
        None
    }

    /// Evaluates every design of `designs` on every event of `models` (the models of one
    /// study's events), `[e][d]`: the (design, event) pairs as one batch, so that the lanes
    /// and the device see designs x events candidates. Each evaluation is the one
    /// [`Backend::evaluate`] gives, bit for bit; progress counts over the whole batch.
    fn evaluate_events(
        &mut self,
        models: &[&Model],
        designs: &[Design],
        progress: &dyn Progress,
    ) -> Result<Vec<Vec<Evaluation>>, BackendError>;

    /// Evaluates every design of `designs` for `model`: the batch of its one event.
    fn evaluate(
        &mut self,
        model: &Model,
        designs: &[Design],
        progress: &dyn Progress,
    ) -> Result<Vec<Evaluation>, BackendError> {
        let mut out = self.evaluate_events(&[model], designs, progress)?;
        Ok(out.pop().expect("one event"))
    }

    /// The (design, event) pairs a batch should hold to keep this backend busy, where it
    /// needs more than a caller's natural batch (a GPU); callers that can gather work (a
    /// sweep's parts) gather at least this many. None: any batch will do.
    fn preferred_pairs(&self) -> Option<usize> {
        None
    }
}

/// Which backend a command should use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BackendChoice {
    /// A hardware GPU when there is one, else the vector CPU backend in f64.
    Auto,
    /// A GPU adapter, software (lavapipe) accepted; an error when none exists.
    Gpu,
    /// The vector CPU backend in f64 (SIMD lanes, rayon): the reference's results, faster.
    Cpu,
    /// The vector CPU backend in f32 lanes.
    CpuF32,
    /// The scalar CPU reference (f64, rayon), one candidate per task.
    CpuReference,
}

impl BackendChoice {
    /// The adapters a choice accepts; None for the CPU. `auto` never takes a software adapter.
    pub fn adapter_policy(self) -> Option<AdapterPolicy> {
        match self {
            BackendChoice::Auto => Some(AdapterPolicy::HardwareOnly),
            BackendChoice::Gpu => Some(AdapterPolicy::AnyAdapter),
            BackendChoice::Cpu | BackendChoice::CpuF32 | BackendChoice::CpuReference => None,
        }
    }
}

/// Builds the chosen backend: `auto` falls back to the vector CPU backend when no hardware
/// GPU exists.
pub fn select(choice: BackendChoice) -> Result<Box<dyn Backend>, GpuError> {
    let cpu = || Box::new(VectorBackend::new(Precision::F64)) as Box<dyn Backend>;
    match choice.adapter_policy() {
        None if choice == BackendChoice::CpuReference => {
            Ok(Box::new(CpuBackend::new(Precision::F64)))
        }
        None if choice == BackendChoice::CpuF32 => Ok(Box::new(VectorBackend::new(Precision::F32))),
        None => Ok(cpu()),
        Some(policy) => match GpuBackend::new(policy) {
            Ok(g) => Ok(Box::new(g)),
            Err(_) if choice == BackendChoice::Auto => Ok(cpu()),
            Err(e) => Err(e),
        },
    }
}

/// The evaluations `[e][d]` of `designs` on every event of `models` from their events'
/// outcomes `dynamic` (`[e][d]`), each joined with its K&C results in `precision`, and with
/// brake_band where the study asks for it ([`brake_once`]).
fn with_kc(
    models: &[&Model],
    designs: &[Design],
    dynamic: Vec<Vec<Outcome>>,
    precision: Precision,
) -> Vec<Vec<Evaluation>> {
    let mut out: Vec<Vec<Evaluation>> = models
        .iter()
        .zip(dynamic)
        .map(|(model, dynamic)| {
            Evaluation::zip(designs, kc_batch_in(model, designs, precision), dynamic)
        })
        .collect();
    Evaluation::with_brake(&mut out, brake_once(models, designs));
    out
}

/// brake_band of `designs` where the study of `models` (its events) asks for it (MODEL.md
/// 5.1): on the host in f64 on every backend, once per design, not per (design, event), with
/// the first event's model (H1 at rest; the event's speed enters through the wheel's
/// gyroscopic coupling); None where the study does not ask for it.
pub fn brake_once(models: &[&Model], designs: &[Design]) -> Option<Vec<brake::BrakeBand>> {
    models.first().and_then(|m| brake::batch(m, designs))
}

/// K&C criteria of a batch on the CPU in f64 (rayon); cheap next to the bump event.
pub fn kc_batch(model: &Model, designs: &[Design]) -> Vec<KcResult> {
    use rayon::prelude::*;
    designs.par_iter().map(|d| kc::evaluate(model, d)).collect()
}

/// K&C criteria of a batch on the CPU in `precision`: f64 as [`kc_batch`], f32 by the
/// kernel's dual basis in f32 (the CPU backends' mirror of the kernel). With progressive
/// bushings every precision takes the f64 Newton at the load, as the GPU backend does on the
/// host: f32 cannot reach its residual bound of 1e-10 |w|.
pub fn kc_batch_in(model: &Model, designs: &[Design], precision: Precision) -> Vec<KcResult> {
    if model.progressive() || precision == Precision::F64 {
        return kc_batch(model, designs);
    }
    designs.iter().map(|d| kc_in(model, d, precision)).collect()
}

/// The K&C criteria of one design in `precision`, as [`kc_batch_in`] gives them.
pub fn kc_in(model: &Model, d: &Design, precision: Precision) -> KcResult {
    match precision {
        _ if model.progressive() => kc::evaluate(model, d),
        Precision::F64 => kc::evaluate(model, d),
        Precision::F32 => kc::from_dual(model, &model.basis.solve::<f32>(&d.k().map(|k| k as f32))),
    }
}
