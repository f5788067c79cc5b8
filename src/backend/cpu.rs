//! The CPU reference backend: one candidate per rayon task, f64 (or f32 to mirror the kernel).

use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;

use super::{Backend, BackendError, Evaluation, Progress};
use crate::model::dynamics::{Candidate, ModelT, simulate};
use crate::model::real::Real;
use crate::model::{Design, Model, Outcome};

/// Float type of the bump-event integration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    /// The reference.
    F64,
    /// The same code in f32, to separate the kernel's rounding from translation errors.
    F32,
}

/// Evaluates batches on the current rayon pool (all cores unless run inside another pool).
#[derive(Clone, Debug)]
pub struct CpuBackend {
    pub precision: Precision,
}

impl CpuBackend {
    pub fn new(precision: Precision) -> Self {
        Self { precision }
    }
}

/// Bump events of a batch in float type T; the model is cast once, each design is a task.
pub fn simulate_batch<T: Real>(
    model: &Model,
    designs: &[Design],
    progress: &dyn Progress,
) -> Vec<Outcome> {
    let m = ModelT::<T>::new(model);
    let total = designs.len() as u64;
    let done = AtomicU64::new(0);
    designs
        .par_iter()
        .map(|d| {
            let out = simulate(&m, &Candidate::new(model, d));
            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
            progress.update(n, total);
            out
        })
        .collect()
}

impl Backend for CpuBackend {
    fn describe(&self) -> String {
        let p = match self.precision {
            Precision::F64 => "f64",
            Precision::F32 => "f32",
        };
        format!("cpu (rayon, {p}, {} threads)", rayon::current_num_threads())
    }

    fn evaluate(
        &mut self,
        model: &Model,
        designs: &[Design],
        progress: &dyn Progress,
    ) -> Result<Vec<Evaluation>, BackendError> {
        let dynamic = match self.precision {
            Precision::F64 => simulate_batch::<f64>(model, designs, progress),
            Precision::F32 => simulate_batch::<f32>(model, designs, progress),
        };
        let kc = super::kc_batch(model, designs);
        Ok(designs
            .iter()
            .zip(kc)
            .zip(dynamic)
            .map(|((d, kc), o)| Evaluation {
                design: *d,
                kc,
                dynamic: o,
            })
            .collect())
    }
}
