//! The problem as the run layer sees it: the models of the study's events, the objectives,
//! the baseline C0's criteria on each event, and how a point becomes a design and a design's
//! evaluations on the events a method's score (MODEL.md 5, 5.2).
//!
//! With several events a design's criteria are its *effective* criteria: a K&C criterion as
//! it is, an event criterion as its aggregate ratio a_i (the mean or the worst of
//! c_e(k) / c_e(C0) over the events) times its value at C0 on the first event, so that every
//! ratio to [`Problem::c0`] (gamma, the front, goal attainment's constraints) is a_i. With
//! one event they are the event's criteria, unchanged.

use super::{OptimizeError, OptimizeFile};
use crate::backend::{Backend, BackendError, Evaluation, NoProgress};
use crate::model::criteria::Source;
use crate::model::objectives::{Aggregate, Criteria, CriterionId, Objectives};
use crate::model::{Design, Model};
use crate::search::goal::Targets;

/// One event of the problem: its name, its share p_e, its model and C0's criteria on it.
#[derive(Clone, Debug)]
pub struct ProblemEvent {
    pub name: String,
    pub share: f64,
    pub model: Model,
    pub c0: Criteria,
}

/// A design's evaluations on every event of the problem and its effective criteria (None
/// where an event diverged).
#[derive(Clone, Debug)]
pub struct Evaluated {
    /// One per event, in the problem's order.
    pub per_event: Vec<Evaluation>,
    pub criteria: Option<Criteria>,
}

/// The problem as the run layer sees it: the models, the objectives, the baseline's criteria.
#[derive(Clone, Debug)]
pub struct Problem {
    pub objectives: Objectives,
    /// The study's events, at least one.
    pub events: Vec<ProblemEvent>,
}

impl Problem {
    /// The problem of `model`'s one event and `objectives`, its baseline evaluated on
    /// `backend`.
    pub fn new(
        model: Model,
        objectives: Objectives,
        backend: &mut dyn Backend,
    ) -> Result<Self, OptimizeError> {
        Self::of_events(vec![("event".into(), 1.0, model)], objectives, backend)
    }

    /// The problem of `file`: its events' models and objectives, C0 evaluated on `backend`.
    pub fn of_file(file: &OptimizeFile, backend: &mut dyn Backend) -> Result<Self, OptimizeError> {
        let events = file
            .scenario
            .event_models()
            .map_err(|e| OptimizeError::Scenario {
                origin: file.origin.clone(),
                message: e.to_string(),
            })?
            .into_iter()
            .map(|(e, m)| (e.name, e.share, m))
            .collect();
        Self::of_events(events, file.scenario.objectives.clone(), backend)
    }

    /// The problem over `events` (name, share, model; at least one) and `objectives`, the
    /// baseline evaluated on every event on `backend`.
    pub fn of_events(
        events: Vec<(String, f64, Model)>,
        objectives: Objectives,
        backend: &mut dyn Backend,
    ) -> Result<Self, OptimizeError> {
        assert!(!events.is_empty(), "a problem has at least one event");
        let mut out = Vec::with_capacity(events.len());
        for (name, share, model) in events {
            let c0 = Design::baseline(&model.params.design);
            let e = backend.evaluate(&model, &[c0], &NoProgress)?;
            let c0 = e[0].criteria(&model).ok_or(OptimizeError::Baseline)?;
            out.push(ProblemEvent {
                name,
                share,
                model,
                c0,
            });
        }
        let problem = Self {
            objectives,
            events: out,
        };
        problem.check_baseline()?;
        Ok(problem)
    }

    /// Refuses a problem whose baseline has a non-finite effective criterion (an event
    /// criterion that is 0 at C0 on some event: its ratio there is 0 / 0) or gamma (a chosen
    /// criterion 0 at C0): every design's score would be non-finite too.
    fn check_baseline(&self) -> Result<(), OptimizeError> {
        let per_event: Vec<Criteria> = self.events.iter().map(|e| e.c0).collect();
        let r = self.effective(&per_event);
        let names = |bad: &dyn Fn(&ProblemEvent) -> bool| -> Vec<String> {
            let named: Vec<String> = self
                .events
                .iter()
                .filter(|e| bad(e))
                .map(|e| e.name.clone())
                .collect();
            if named.is_empty() {
                self.events.iter().map(|e| e.name.clone()).collect()
            } else {
                named
            }
        };
        if let Some(c) = CriterionId::ALL
            .into_iter()
            .find(|c| c.computed(self.model()) && !r[c.index()].is_finite())
        {
            let i = c.index();
            return Err(OptimizeError::BaselineNotFinite {
                what: format!("{} of {c}", self.objectives.aggregate.name()),
                value: r[i],
                // Its ratio to itself, 0 / 0, is what is not finite.
                events: names(&|e| e.c0[i] == 0.0),
            });
        }
        let gamma = self.gamma(&r);
        if !gamma.is_finite() {
            let zero: Vec<CriterionId> = self
                .objectives
                .criteria
                .iter()
                .copied()
                .filter(|c| !(r[c.index()] / self.c0()[c.index()]).is_finite())
                .collect();
            let listed: Vec<&str> = zero.iter().map(|c| c.name()).collect();
            return Err(OptimizeError::BaselineNotFinite {
                what: format!("gamma (the ratio to C0 of {})", listed.join(", ")),
                value: gamma,
                events: names(&|e| zero.iter().any(|c| e.c0[c.index()] == 0.0)),
            });
        }
        Ok(())
    }

    /// The first event's model (the design space and the K&C rig are every event's).
    pub fn model(&self) -> &Model {
        &self.events[0].model
    }

    /// Every criterion at C0 on the first event, the normalization of every criterion.
    pub fn c0(&self) -> &Criteria {
        &self.events[0].c0
    }

    /// Evaluates `designs` on every event on `backend`, the (design, event) pairs as one
    /// batch.
    pub fn evaluate(
        &self,
        backend: &mut dyn Backend,
        designs: &[Design],
    ) -> Result<Vec<Evaluated>, BackendError> {
        let models: Vec<&Model> = self.events.iter().map(|e| &e.model).collect();
        let by_event = backend.evaluate_events(&models, designs, &NoProgress)?;
        Ok((0..designs.len())
            .map(|n| {
                let per_event: Vec<Evaluation> =
                    by_event.iter().map(|evals| evals[n].clone()).collect();
                let criteria = self.criteria(&per_event);
                Evaluated {
                    per_event,
                    criteria,
                }
            })
            .collect())
    }

    /// The effective criteria of a design's evaluations on every event (module doc); None
    /// where an event diverged, or where an effective criterion or gamma is not finite: such
    /// a design is infeasible, never a number that an optimizer or the archive could rank.
    pub fn criteria(&self, per_event: &[Evaluation]) -> Option<Criteria> {
        let r: Vec<Criteria> = per_event
            .iter()
            .zip(&self.events)
            .map(|(e, ev)| e.criteria(&ev.model))
            .collect::<Option<_>>()?;
        self.admissible(self.effective(&r))
    }

    /// Effective criteria `r` where every one the model computes and their gamma are finite,
    /// else None.
    fn admissible(&self, r: Criteria) -> Option<Criteria> {
        let finite = crate::model::criteria::finite(&r, self.model());
        (finite && self.gamma(&r).is_finite()).then_some(r)
    }

    /// The effective criteria of per-event criteria `r` (one per event, in order): with one
    /// event `r[0]` unchanged; else a K&C criterion as on the first event, an event criterion
    /// as its aggregate ratio times [`Problem::c0`].
    pub fn effective(&self, r: &[Criteria]) -> Criteria {
        if r.len() == 1 {
            return r[0];
        }
        let shares: Vec<f64> = self.events.iter().map(|e| e.share).collect();
        std::array::from_fn(|i| match CriterionId::ALL[i].entry().source {
            Source::Kc => r[0][i],
            _ => {
                let q: Vec<f64> = r
                    .iter()
                    .zip(&self.events)
                    .map(|(r, ev)| r[i] / ev.c0[i])
                    .collect();
                self.objectives.aggregate.of(&q, &shares) * self.c0()[i]
            }
        })
    }

    /// Each event's criteria of `per_event` relative to C0's on that event; None where an
    /// event diverged.
    pub fn per_event_relative(&self, per_event: &[Evaluation]) -> Option<Vec<Criteria>> {
        per_event
            .iter()
            .zip(&self.events)
            .map(|(e, ev)| {
                let r = e.criteria(&ev.model)?;
                Some(std::array::from_fn(|i| r[i] / ev.c0[i]))
            })
            .collect()
    }

    /// The design factors' names (MODEL.md 2.1), in file order.
    pub fn factor_names(&self) -> Vec<String> {
        let space = &self.model().params.design;
        space.factors.iter().map(|f| f.name.clone()).collect()
    }

    /// The design at unit-cube point `u` (log scale over the design box, then the design
    /// factors on their own scales).
    pub fn design(&self, u: &[f64]) -> Design {
        Design::from_unit(u, &self.model().params.design)
    }

    /// r_i / r_i(C0) for every criterion.
    pub fn relative(&self, r: &Criteria) -> Criteria {
        std::array::from_fn(|i| r[i] / self.c0()[i])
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
        self.objectives.attainment(r, self.c0())
    }

    /// The chosen criteria relative to C0: the space of the archive's front and hypervolume.
    pub fn front_point(&self, r: &Criteria) -> Vec<f64> {
        self.objectives
            .criteria
            .iter()
            .map(|c| r[c.index()] / self.c0()[c.index()])
            .collect()
    }

    /// Whether chosen criterion `c` enters goal attainment as one constraint per event: an
    /// event criterion whose aggregate is the worst case over several events. max_e q_e -
    /// w gamma <= g is the E smooth constraints q_e - w gamma <= g, which SLSQP's
    /// linearization can follow where the max's kinks would stall it.
    pub fn per_event_constraints(&self, c: CriterionId) -> bool {
        self.events.len() > 1
            && self.objectives.aggregate == Aggregate::Worst
            && c.entry().source != Source::Kc
    }

    /// What goal attainment needs of the problem: the goal and weight of each constraint (in
    /// the order of [`Problem::goal_point`], its scores), and C0 as the first start.
    pub fn goal_targets(&self) -> Targets {
        let o = &self.objectives;
        let space = &self.model().params.design;
        let mut objectives = Vec::new();
        for c in &o.criteria {
            let n = if self.per_event_constraints(*c) {
                self.events.len()
            } else {
                1
            };
            objectives.extend(std::iter::repeat_n(
                (o.goals[c.index()], o.weights[c.index()]),
                n,
            ));
        }
        Targets {
            objectives,
            first_start: Design::baseline(space).to_unit(space).to_vec(),
        }
    }

    /// Goal attainment's constraint values of a design: each chosen criterion relative to C0
    /// ([`Problem::front_point`]), a worst case over events as its ratio on each event. None
    /// where an event diverged.
    pub fn goal_point(&self, e: &Evaluated) -> Option<Vec<f64>> {
        let r = e.criteria?;
        let per_event = self.per_event_relative(&e.per_event)?;
        let mut out = Vec::new();
        for c in &self.objectives.criteria {
            if self.per_event_constraints(*c) {
                out.extend(per_event.iter().map(|q| q[c.index()]));
            } else {
                out.push(r[c.index()] / self.c0()[c.index()]);
            }
        }
        Some(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Params;
    use crate::model::criteria::COUNT;

    /// A problem over events (name, share, C0's criteria) of the default model.
    fn problem(aggregate: Aggregate, events: &[(&str, f64, Criteria)]) -> Problem {
        let model = Model::new(Params::default()).unwrap();
        Problem {
            objectives: Objectives {
                aggregate,
                ..Objectives::default()
            },
            events: events
                .iter()
                .map(|&(name, share, c0)| ProblemEvent {
                    name: name.into(),
                    share,
                    model: model.clone(),
                    c0,
                })
                .collect(),
        }
    }

    /// Criteria 1 everywhere but r4 = `r4`.
    fn with_r4(r4: f64) -> Criteria {
        let mut c = [1.0; COUNT];
        c[CriterionId::R4.index()] = r4;
        c
    }

    #[test]
    fn huge_and_tiny_shares_give_the_true_mean_and_gamma() {
        // Per-event r4 ratios 2.43 and 1.77 (the probe's): the mean is 2.1 and gamma with it.
        for share in [1e308, 5e-324, 1.0] {
            let p = problem(
                Aggregate::Mean,
                &[("a", share, with_r4(1.0)), ("b", share, with_r4(2.0))],
            );
            p.check_baseline().unwrap();
            let r = p.admissible(p.effective(&[with_r4(2.43), with_r4(3.54)]));
            let r = r.unwrap_or_else(|| panic!("share {share}: refused"));
            let r4 = r[CriterionId::R4.index()];
            assert!((r4 - 2.1).abs() < 1e-12, "share {share}: r4 {r4}");
            assert!((p.gamma(&r) - 2.1).abs() < 1e-12, "share {share}");
        }
    }

    #[test]
    fn a_non_finite_criterion_or_gamma_makes_the_design_infeasible() {
        let p = problem(
            Aggregate::Worst,
            &[("a", 1.0, with_r4(1.0)), ("b", 1.0, with_r4(2.0))],
        );
        assert!(p.admissible(with_r4(f64::NAN)).is_none());
        assert!(p.admissible(with_r4(f64::INFINITY)).is_none());
        let mut r = with_r4(1.0);
        assert!(p.admissible(r).is_some());
        // A criterion not chosen, non-finite: still infeasible.
        r[CriterionId::COMFORT.index()] = f64::NAN;
        assert!(p.admissible(r).is_none());
        // gamma overflows with a tiny weight.
        let mut p = p;
        p.objectives.weights[CriterionId::R1.index()] = 1e-310;
        assert!(!p.gamma(&with_r4(1.0)).is_finite());
        assert!(p.admissible(with_r4(1.0)).is_none());
    }

    #[test]
    fn a_baseline_without_a_finite_aggregate_or_gamma_is_refused_naming_the_events() {
        // r4 = 0 at C0 on "b": its ratio there is 0 / 0.
        let p = problem(
            Aggregate::Mean,
            &[("a", 1.0, with_r4(1.0)), ("b", 1.0, with_r4(0.0))],
        );
        let e = p.check_baseline().unwrap_err();
        assert!(e.is_input());
        let m = e.to_string();
        assert!(
            m.contains("mean of r4") && m.contains("\"b\"") && !m.contains("\"a\""),
            "{m}"
        );
        // r1 = 0 at C0 (a K&C criterion, every event's): gamma is 0 / 0.
        let mut zero = with_r4(1.0);
        zero[CriterionId::R1.index()] = 0.0;
        let p = problem(Aggregate::Worst, &[("a", 1.0, zero), ("b", 1.0, zero)]);
        let m = p.check_baseline().unwrap_err().to_string();
        assert!(
            m.contains("gamma (the ratio to C0 of r1)") && m.contains("\"a\", \"b\""),
            "{m}"
        );
        // One event: its own criteria, gamma checked the same.
        let p = problem(Aggregate::Mean, &[("event", 1.0, zero)]);
        assert!(p.check_baseline().is_err());
        let p = problem(Aggregate::Mean, &[("event", 1.0, with_r4(1.0))]);
        p.check_baseline().unwrap();
    }
}
