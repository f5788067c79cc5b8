//! Candidates with cars of their own (MODEL.md 2.1): a batch's distinct cars, derived once
//! each on the host in f64, and the evaluations of designs on them.

use std::borrow::Cow;
use std::collections::HashMap;

use rayon::prelude::*;

use super::{Evaluation, Precision};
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
