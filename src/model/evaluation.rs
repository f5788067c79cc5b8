//! One design's full evaluation: its K&C results and its bump event's outcome, model types
//! only, so that the criteria registry reads it without anything above the model.

use super::brake::BrakeBand;
use super::criteria::Criteria;
use super::kc::KcResult;
use super::{Design, Model, Outcome};

/// One design's full evaluation: the K&C criteria and the bump event.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    pub design: Design,
    pub kc: KcResult,
    pub dynamic: Outcome,
}

impl Evaluation {
    /// The evaluations of `designs`, in order, from their K&C results and event outcomes.
    pub fn zip(designs: &[Design], kc: Vec<KcResult>, dynamic: Vec<Outcome>) -> Vec<Self> {
        designs
            .iter()
            .zip(kc)
            .zip(dynamic)
            .map(|((d, kc), o)| Evaluation {
                design: d.clone(),
                kc,
                dynamic: o,
            })
            .collect()
    }

    /// The evaluations `evals` (`[e][d]`, one list per event of one car) with brake_band
    /// `brake` (one per design, computed once for the car) where it was computed.
    pub fn with_brake(evals: &mut [Vec<Self>], brake: Option<Vec<BrakeBand>>) {
        let Some(brake) = brake else { return };
        for per_event in evals {
            for (e, b) in per_event.iter_mut().zip(&brake) {
                e.kc.brake = Some(*b);
            }
        }
    }

    /// Every criterion of the registry ([`super::criteria`]) for this evaluation of `model`;
    /// None for a candidate whose event diverged or whose K&C solve failed, so a failed
    /// candidate never enters an optimizer or a statistic as a number.
    pub fn criteria(&self, model: &Model) -> Option<Criteria> {
        super::criteria::of(self, model)
    }

    /// The evaluation of `design` by the f64 reference on the CPU: K&C (with brake_band where
    /// the study asks for it) and the bump event, one thread.
    pub fn reference(model: &Model, design: &Design) -> Self {
        Evaluation {
            design: design.clone(),
            kc: super::kc::KcResult {
                brake: super::brake::asked(model, design),
                ..super::kc::evaluate(model, design)
            },
            dynamic: super::event::simulate(
                &super::dynamics::ModelT::<f64>::new(model),
                &super::dynamics::Candidate::new(model, design),
            ),
        }
    }
}
