//! The problem as the run layer sees it: the model, the objectives, the baseline C0's
//! criteria, and how a point becomes a design and an evaluation a method's score.

use super::{Method, OptimizeError, OptimizeSpec};
use crate::backend::{Backend, Evaluation, NoProgress};
use crate::model::objectives::{Criteria, CriterionId, Objectives};
use crate::model::{Design, Model};
use crate::search::Score;
use crate::search::goal::Targets;

/// The problem as the run layer sees it: the model, the objectives, the baseline's criteria.
#[derive(Clone, Debug)]
pub struct Problem {
    pub model: Model,
    pub objectives: Objectives,
    /// Every criterion at C0, the normalization of every criterion.
    pub c0: Criteria,
}

impl Problem {
    /// The problem of `model` and `objectives`, its baseline evaluated on `backend`.
    pub fn new(
        model: Model,
        objectives: Objectives,
        backend: &mut dyn Backend,
    ) -> Result<Self, OptimizeError> {
        let c0 = Design::baseline(&model.params.design);
        let e = backend.evaluate(&model, &[c0], &NoProgress)?;
        let r = e[0].criteria(&model).ok_or(OptimizeError::Baseline)?;
        Ok(Self {
            c0: r,
            model,
            objectives,
        })
    }

    /// The design at unit-cube point `u` (log scale over the design box).
    pub fn design(&self, u: &[f64]) -> Design {
        let u: [f64; 5] = std::array::from_fn(|i| u[i]);
        Design::from_unit(&u, &self.model.params.design)
    }

    /// r_i / r_i(C0) for every criterion.
    pub fn relative(&self, r: &Criteria) -> Criteria {
        std::array::from_fn(|i| r[i] / self.c0[i])
    }

    /// The criteria a report shows: MODEL.md 5's defaults and the chosen ones, in registry
    /// order.
    pub fn reported(&self) -> Vec<CriterionId> {
        CriterionId::ALL
            .into_iter()
            .filter(|c| c.entry().default || self.objectives.criteria.contains(c))
            .collect()
    }

    /// The goal-attainment factor of criteria `r`.
    pub fn gamma(&self, r: &Criteria) -> f64 {
        self.objectives.attainment(r, &self.c0)
    }

    /// The chosen criteria relative to C0: the space of the archive's front and hypervolume.
    pub fn front_point(&self, r: &Criteria) -> Vec<f64> {
        self.objectives
            .criteria
            .iter()
            .map(|c| r[c.index()] / self.c0[c.index()])
            .collect()
    }

    /// What goal attainment needs of the problem: the goal and weight of each chosen
    /// criterion (in the order of [`Problem::front_point`], its scores), and C0 as the first
    /// start.
    pub fn goal_targets(&self) -> Targets {
        let o = &self.objectives;
        let space = &self.model.params.design;
        Targets {
            objectives: o
                .criteria
                .iter()
                .map(|c| (o.goals[c.index()], o.weights[c.index()]))
                .collect(),
            first_start: Design::baseline(space).to_unit(space).to_vec(),
        }
    }

    /// What `method` is told of evaluation `e`; None for a diverged event. CMA-ES minimizes
    /// gamma; NSGA-II the file's objectives relative to C0, with the K&C ranges' violation;
    /// goal attainment's constraints are the chosen criteria relative to C0.
    pub fn score(&self, method: Method, spec: &OptimizeSpec, e: &Evaluation) -> Option<Score> {
        let r = e.criteria(&self.model)?;
        Some(match method {
            Method::Cmaes => Score::feasible(vec![self.gamma(&r)]),
            Method::Nsga2 => self.nsga2_score(spec, e, &r),
            Method::Goal => Score::feasible(self.front_point(&r)),
        })
    }

    /// NSGA-II's score of one evaluation of criteria `r`: the objectives relative to C0 and
    /// the K&C ranges' total violation in degrees (when constrained).
    fn nsga2_score(&self, spec: &OptimizeSpec, e: &Evaluation, r: &Criteria) -> Score {
        let objectives = spec
            .objectives
            .iter()
            .map(|c| r[c.index()] / self.c0[c.index()])
            .collect();
        let violation = if spec.kc_in_range {
            [&e.kc.r1, &e.kc.r2, &e.kc.r3, &e.kc.r5]
                .iter()
                .map(|c| {
                    let [lo, hi] = c.range;
                    (lo - c.response).max(c.response - hi).max(0.0).to_degrees()
                })
                .sum()
        } else {
            0.0
        };
        Score {
            objectives,
            violation,
        }
    }
}
