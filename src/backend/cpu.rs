//! The CPU backends: one candidate per rayon task, in f64 (the reference) or in f32 as the
//! exact mirror of the kernel (its K&C by the kernel's dual basis, in f32).

use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;

use super::{Backend, BackendError, Evaluation, Precision, Progress};
use crate::model::dynamics::{Candidate, ModelT};
use crate::model::event::simulate;
use crate::model::kc::{self, DualBasis};
use crate::model::real::Real;
use crate::model::{Design, Model, Outcome};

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
        // No thread count: the text goes into every result row, and rows must not depend on
        // how many threads computed them.
        format!("cpu (rayon, {})", self.precision.name())
    }

    fn threads(&self) -> Option<usize> {
        Some(rayon::current_num_threads())
    }

    fn precision(&self) -> Precision {
        self.precision
    }

    fn evaluate(
        &mut self,
        model: &Model,
        designs: &[Design],
        progress: &dyn Progress,
    ) -> Result<Vec<Evaluation>, BackendError> {
        let (dynamic, kc) = match self.precision {
            Precision::F64 => (
                simulate_batch::<f64>(model, designs, progress),
                super::kc_batch(model, designs),
            ),
            Precision::F32 => {
                let basis = DualBasis::new(model).ok_or(BackendError::DependentLines)?;
                let kc = designs
                    .iter()
                    .map(|d| kc::from_dual(model, &basis.solve::<f32>(&d.k().map(|k| k as f32))))
                    .collect();
                (simulate_batch::<f32>(model, designs, progress), kc)
            }
        };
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
