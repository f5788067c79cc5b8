//! The CPU backends: one candidate per rayon task, in f64 (the reference) or in f32 as the
//! exact mirror of the kernel (its K&C by the kernel's dual basis, in f32).

use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;

use super::cars::{Cars, any_own, own_evaluations};
use super::{Backend, BackendError, Evaluation, Precision, Progress};
use crate::model::dynamics::{Candidate, ModelT};
use crate::model::event::simulate;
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

/// Bump events of a batch in float type T: the batch of its one event, each design a task.
pub fn simulate_batch<T: Real>(
    model: &Model,
    designs: &[Design],
    progress: &dyn Progress,
) -> Vec<Outcome> {
    let mut out = simulate_events::<T>(&[model], designs, progress);
    out.pop().expect("one event")
}

/// Bump events of every design of `designs` on every event of `models` in float type T,
/// `[e][d]`: each (design, event) pair is a task of one rayon pool.
pub fn simulate_events<T: Real>(
    models: &[&Model],
    designs: &[Design],
    progress: &dyn Progress,
) -> Vec<Vec<Outcome>> {
    let ms: Vec<ModelT<T>> = models.iter().map(|m| ModelT::<T>::new(m)).collect();
    let total = (designs.len() * models.len()) as u64;
    let done = AtomicU64::new(0);
    let flat: Vec<Outcome> = (0..models.len() * designs.len())
        .into_par_iter()
        .map(|p| {
            let (e, d) = (p / designs.len(), p % designs.len());
            let out = simulate(&ms[e], &Candidate::new(models[e], &designs[d]));
            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
            progress.update(n, total);
            out
        })
        .collect();
    flat.chunks(designs.len().max(1))
        .map(<[Outcome]>::to_vec)
        .chain(std::iter::repeat_with(Vec::new))
        .take(models.len())
        .collect()
}

/// Every design of `designs` on every event of `models`, `[e][d]`, in float type T (of
/// `precision`), each on its own car
/// (MODEL.md 2.1): each distinct car derived once per event, each (design, event) pair a
/// task; a design whose car has no solution is flagged in its own evaluation. brake_band,
/// where asked, comes from the design's car on the first event, as [`super::brake_once`].
pub fn evaluate_own_cars<T: Real>(
    models: &[&Model],
    designs: &[Design],
    precision: Precision,
    progress: &dyn Progress,
) -> Vec<Vec<Evaluation>> {
    let cars: Vec<Cars> = models.iter().map(|m| Cars::of(m, designs)).collect();
    let ms: Vec<Vec<Option<ModelT<T>>>> = cars
        .iter()
        .map(|cs| {
            cs.cars
                .iter()
                .map(|c| c.as_ref().ok().map(|m| ModelT::new(m)))
                .collect()
        })
        .collect();
    let total = (designs.len() * models.len()) as u64;
    let done = AtomicU64::new(0);
    let flat: Vec<Option<Outcome>> = (0..models.len() * designs.len())
        .into_par_iter()
        .map(|p| {
            let (e, d) = (p / designs.len(), p % designs.len());
            let out = match (cars[e].car(d), &ms[e][cars[e].of[d]]) {
                (Ok(car), Some(mt)) => Some(simulate(mt, &Candidate::new(car, &designs[d]))),
                _ => None,
            };
            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
            progress.update(n, total);
            out
        })
        .collect();
    let mut it = flat.into_iter();
    let dynamic = (0..models.len())
        .map(|_| it.by_ref().take(designs.len()).collect())
        .collect();
    own_evaluations(models, designs, &cars, dynamic, precision)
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

    fn evaluate_events(
        &mut self,
        models: &[&Model],
        designs: &[Design],
        progress: &dyn Progress,
    ) -> Result<Vec<Vec<Evaluation>>, BackendError> {
        if models.first().is_some_and(|m| any_own(m, designs)) {
            return Ok(match self.precision {
                p @ Precision::F64 => evaluate_own_cars::<f64>(models, designs, p, progress),
                p @ Precision::F32 => evaluate_own_cars::<f32>(models, designs, p, progress),
            });
        }
        let dynamic = match self.precision {
            Precision::F64 => simulate_events::<f64>(models, designs, progress),
            Precision::F32 => simulate_events::<f32>(models, designs, progress),
        };
        Ok(super::with_kc(models, designs, dynamic, self.precision))
    }
}
