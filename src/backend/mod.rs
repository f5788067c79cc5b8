//! Batch evaluation of many designs for one scenario: the CPU reference (rayon) and the GPU
//! kernel (wgpu) behind one [`Backend`] trait, and the choice between them.

pub mod cpu;
pub mod gpu;

use crate::model::kc::{self, KcResult};
use crate::model::{Design, Model, Outcome};

pub use cpu::{CpuBackend, Precision};
pub use gpu::{GpuBackend, GpuError};

/// One design's full evaluation: the K&C criteria and the bump event.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evaluation {
    pub design: Design,
    pub kc: KcResult,
    pub dynamic: Outcome,
}

impl Evaluation {
    /// The criteria vector r = [r1, r2, r3, r4, r5] (deg^2, deg^2, deg^2, (m/s^2)^2, deg^2).
    pub fn criteria(&self) -> [f64; 5] {
        let [r1, r2, r3, r5] = self.kc.residuals();
        [r1, r2, r3, self.dynamic.r4, r5]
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

/// Why a whole batch failed: only what the caller can't prevent (device lost, out of memory).
/// A diverged candidate is never an error; it is a status in its outcome.
#[derive(Debug, thiserror::Error)]
pub enum BackendError {
    #[error(transparent)]
    Gpu(#[from] GpuError),
}

/// Evaluates batches of designs; one outcome per design, in order.
pub trait Backend {
    /// What runs the batch, e.g. `cpu (rayon, f64, 2 threads)` or the GPU adapter.
    fn describe(&self) -> String;

    /// Evaluates every design of `designs` for `model`.
    fn evaluate(
        &mut self,
        model: &Model,
        designs: &[Design],
        progress: &dyn Progress,
    ) -> Result<Vec<Evaluation>, BackendError>;
}

/// Which backend a command should use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum BackendChoice {
    /// A hardware GPU when there is one, else the CPU.
    Auto,
    /// A GPU adapter, software (lavapipe) accepted; an error when none exists.
    Gpu,
    /// The CPU reference (f64, rayon).
    Cpu,
}

/// Builds the chosen backend. `auto` never takes a software adapter.
pub fn select(choice: BackendChoice) -> Result<Box<dyn Backend>, GpuError> {
    match choice {
        BackendChoice::Cpu => Ok(Box::new(CpuBackend::new(Precision::F64))),
        BackendChoice::Gpu => Ok(Box::new(GpuBackend::new(gpu::AdapterPolicy::AnyAdapter)?)),
        BackendChoice::Auto => match GpuBackend::new(gpu::AdapterPolicy::HardwareOnly) {
            Ok(g) => Ok(Box::new(g)),
            Err(_) => Ok(Box::new(CpuBackend::new(Precision::F64))),
        },
    }
}

/// K&C criteria of a batch on the CPU in f64 (rayon); cheap next to the bump event.
pub fn kc_batch(model: &Model, designs: &[Design]) -> Vec<KcResult> {
    use rayon::prelude::*;
    designs.par_iter().map(|d| kc::evaluate(model, d)).collect()
}
