//! Candidates with cars of their own (MODEL.md 2.1): a batch's distinct cars, derived once
//! each on the host in f64, and the evaluation of a batch car by car for backends that run
//! one car per batch.

use std::borrow::Cow;
use std::collections::HashMap;

use rayon::prelude::*;

use super::{BackendError, Evaluation, Precision, Progress, Within};
use crate::model::brake::{self, BrakeBand};
use crate::model::kc::{self, KcResult};
use crate::model::{Design, Model, ModelError, Outcome};

/// The distinct cars of a batch on one event, and each design's.
pub struct Cars<'a> {
    /// The distinct cars, in the order their first design comes; an error is a car with no
    /// solution.
    pub cars: Vec<Result<Cow<'a, Model>, ModelError>>,
    /// Each design's car, an index into `cars`.
    pub of: Vec<usize>,
}

/// The bits of a design's factor values: designs with equal keys share a car.
fn key(model: &Model, d: &Design) -> Vec<u64> {
    d.factor_values(&model.params.design)
        .map(f64::to_bits)
        .collect()
}

/// Whether some design of `designs` has a car other than the scenario's of `model`.
pub fn any_own(model: &Model, designs: &[Design]) -> bool {
    let space = &model.params.design;
    !space.factors.is_empty()
        && designs.iter().any(|d| {
            d.factor_values(space)
                .zip(&space.factors)
                .any(|(x, f)| !f.at_baseline(x))
        })
}

impl<'a> Cars<'a> {
    /// Every design's car on `model`, each distinct car derived once (in parallel).
    pub fn of(model: &'a Model, designs: &[Design]) -> Self {
        let mut first = HashMap::new();
        let mut reps = Vec::new();
        let of = designs
            .iter()
            .enumerate()
            .map(|(i, d)| {
                *first.entry(key(model, d)).or_insert_with(|| {
                    reps.push(i);
                    reps.len() - 1
                })
            })
            .collect();
        let cars = reps.par_iter().map(|&i| model.car(&designs[i])).collect();
        Self { cars, of }
    }

    /// The car of design `i`.
    pub fn car(&self, i: usize) -> Result<&Model, &ModelError> {
        self.cars[self.of[i]].as_deref()
    }
}

/// The evaluation of a candidate whose car has no solution: no event, NaN K&C.
pub fn no_car(model: &Model, design: &Design, err: &ModelError) -> Evaluation {
    Evaluation {
        design: design.clone(),
        kc: failed_kc(model),
        dynamic: Outcome::no_car(err.car_fault()),
    }
}

/// The K&C results of a car with no solution: every response NaN.
fn failed_kc(model: &Model) -> KcResult {
    kc::from_displacements(model, &[[f64::NAN; 6]; 3])
}

/// Evaluates `designs` on every event of `models`, `[e][d]`, car by car: the designs that
/// share a car as one batch of `run` on that car's models (one per event), and a design
/// whose car has no solution on any event flagged without running. Each evaluation is the
/// one its car alone gives, so grouping changes no number.
pub fn by_car(
    models: &[&Model],
    designs: &[Design],
    progress: &dyn Progress,
    mut run: impl FnMut(
        &[&Model],
        &[Design],
        &dyn Progress,
    ) -> Result<Vec<Vec<Evaluation>>, BackendError>,
) -> Result<Vec<Vec<Evaluation>>, BackendError> {
    let cars: Vec<Cars> = models.iter().map(|m| Cars::of(m, designs)).collect();
    let Some(first) = cars.first() else {
        return Ok(Vec::new());
    };
    // Designs share a car on every event when they share it on the first (same factors).
    let mut groups: Vec<Vec<usize>> = vec![Vec::new(); first.cars.len()];
    for (i, &c) in first.of.iter().enumerate() {
        groups[c].push(i);
    }
    let mut out: Vec<Vec<Option<Evaluation>>> = vec![vec![None; designs.len()]; models.len()];
    let total = designs.len() * models.len();
    let mut done = 0;
    for group in groups {
        let per_event: Result<Vec<&Model>, &ModelError> = cars
            .iter()
            .map(|cs| cs.cars[cs.of[group[0]]].as_deref())
            .collect();
        let ds: Vec<Design> = group.iter().map(|&i| designs[i].clone()).collect();
        let pairs = ds.len() * models.len();
        match per_event {
            Ok(ms) => {
                let sub = Within {
                    outer: progress,
                    done,
                    size: pairs,
                    total,
                };
                for (e, evals) in run(&ms, &ds, &sub)?.into_iter().enumerate() {
                    for (&i, ev) in group.iter().zip(evals) {
                        out[e][i] = Some(ev);
                    }
                }
            }
            Err(any) => {
                for (e, cs) in cars.iter().enumerate() {
                    // Its own event's fault, else the fault of the event that has one.
                    let err = cs.cars[cs.of[group[0]]].as_ref().err().unwrap_or(any);
                    for &i in &group {
                        out[e][i] = Some(no_car(models[e], &designs[i], err));
                    }
                }
            }
        }
        done += pairs;
        progress.update(done as u64, total as u64);
    }
    Ok(out
        .into_iter()
        .map(|per| {
            per.into_iter()
                .map(|e| e.expect("every design evaluated"))
                .collect()
        })
        .collect())
}

/// The evaluations `[e][d]` of designs on their own cars `cars` (one `Cars` per event of
/// `models`) from their events' outcomes `dynamic` (`[e][d]`, None where the car has no
/// solution): each joined with its car's K&C in `precision` and, where the study asks for it,
/// brake_band from its car on the first event (as `super::brake_once`); a design whose car
/// has no solution flagged by [`no_car`]. The CPU reference's (`cpu::evaluate_own_cars`).
pub fn own_evaluations(
    models: &[&Model],
    designs: &[Design],
    cars: &[Cars],
    dynamic: Vec<Vec<Option<Outcome>>>,
    precision: Precision,
) -> Vec<Vec<Evaluation>> {
    let brake: Vec<Option<BrakeBand>> = designs
        .par_iter()
        .enumerate()
        .map(|(d, design)| cars[0].car(d).ok().and_then(|m| brake::asked(m, design)))
        .collect();
    models
        .iter()
        .zip(cars)
        .zip(dynamic)
        .map(|((model, cs), dynamic)| {
            dynamic
                .into_par_iter()
                .enumerate()
                .map(|(d, out)| {
                    let design = &designs[d];
                    match (cs.car(d), out) {
                        (Ok(car), Some(dynamic)) => Evaluation {
                            design: design.clone(),
                            kc: KcResult {
                                brake: brake[d],
                                ..super::kc_in(car, design, precision)
                            },
                            dynamic,
                        },
                        (Err(err), _) => no_car(model, design, err),
                        (Ok(_), None) => unreachable!("a design with a car has its event"),
                    }
                })
                .collect()
        })
        .collect()
}
