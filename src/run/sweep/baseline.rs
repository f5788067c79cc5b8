//! The scenario's baseline C0 on each of a sweep's events, evaluated by the CPU reference in
//! f64, for the explorer's reference marks. Whatever could not be evaluated is said in a note.

use crate::backend::{Backend, CpuBackend, NoProgress, Precision};
use crate::model::criteria::CriterionId;
use crate::model::{Design, Model};

/// C0 on the sweep's events.
#[derive(Clone, Debug, Default)]
pub struct Baseline {
    pub k_kn_per_mm: [f64; 5],
    /// One per event whose evaluation ran, in event order.
    pub events: Vec<BaselineOnEvent>,
    /// What could not be evaluated, in words.
    pub notes: Vec<String>,
}

/// C0 on one event: the criteria asked for with a finite value (the K&C criteria are the same
/// on every event).
#[derive(Clone, Debug)]
pub struct BaselineOnEvent {
    /// The event's position in the sweep.
    pub event: usize,
    pub criteria: Vec<(CriterionId, f64)>,
}

/// C0 of `models` (the sweep's, one per event; C0 is the first's baseline) on every event,
/// over `criteria`; `event_names` name the events in the notes where given.
pub fn on_events(models: &[Model], criteria: &[CriterionId], event_names: &[String]) -> Baseline {
    let mut cpu = CpuBackend::new(Precision::F64);
    on_events_by(&mut cpu, models, criteria, event_names)
}

/// [`on_events`] evaluated by `cpu`.
fn on_events_by(
    cpu: &mut dyn Backend,
    models: &[Model],
    criteria: &[CriterionId],
    event_names: &[String],
) -> Baseline {
    let Some(first) = models.first() else {
        return Baseline::default();
    };
    let design = Design::baseline(&first.params.design);
    let mut out = Baseline {
        k_kn_per_mm: design.kn_per_mm(),
        ..Baseline::default()
    };
    let name = |e: usize| match event_names.get(e) {
        Some(n) => format!("event {e} ({n})"),
        None => format!("event {e}"),
    };
    for (e, model) in models.iter().enumerate() {
        let eval = match cpu.evaluate(model, std::slice::from_ref(&design), &NoProgress) {
            Ok(mut evals) if !evals.is_empty() => evals.swap_remove(0),
            Ok(_) => {
                out.notes.push(format!(
                    "C0 on {} not shown: the CPU reference returned no evaluation",
                    name(e)
                ));
                continue;
            }
            Err(err) => {
                out.notes.push(format!(
                    "C0 on {} not shown: the CPU reference could not evaluate it: {err}",
                    name(e)
                ));
                continue;
            }
        };
        let (finite, other): (Vec<_>, Vec<_>) = criteria
            .iter()
            .map(|&c| (c, c.value(&eval, model)))
            .partition(|(_, v)| v.is_finite());
        if !other.is_empty() {
            let names: Vec<&str> = other.iter().map(|(c, _)| c.name()).collect();
            out.notes.push(format!(
                "C0's {} on {} not shown: not finite (its event did not finish)",
                names.join(", "),
                name(e)
            ));
        }
        out.events.push(BaselineOnEvent {
            event: e,
            criteria: finite,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::{BackendError, Evaluation, GpuError, Progress};
    use crate::model::{Divergence, DivergenceReason, Outcome, Params};

    /// The CPU reference, but event `fails` is refused and event `diverges` diverges.
    struct Failing {
        cpu: CpuBackend,
        batch: usize,
        fails: usize,
        diverges: usize,
    }

    impl Backend for Failing {
        fn describe(&self) -> String {
            self.cpu.describe()
        }

        fn precision(&self) -> Precision {
            self.cpu.precision()
        }

        fn evaluate_events(
            &mut self,
            models: &[&Model],
            designs: &[Design],
            progress: &dyn Progress,
        ) -> Result<Vec<Vec<Evaluation>>, BackendError> {
            let e = self.batch;
            self.batch += 1;
            if e == self.fails {
                return Err(GpuError::Runtime("lost".into()).into());
            }
            let mut out = self.cpu.evaluate_events(models, designs, progress)?;
            if e == self.diverges {
                for ev in out.iter_mut().flatten() {
                    ev.dynamic = Outcome::Diverged(Divergence {
                        step: 3,
                        reason: Some(DivergenceReason::BodyTravel),
                    });
                }
            }
            Ok(out)
        }
    }

    /// C0 that cannot be evaluated on an event, or whose event diverges, is said in a note
    /// naming the event, and the other events keep their C0.
    #[test]
    fn a_c0_that_cannot_be_evaluated_is_a_note_naming_its_event() {
        let model = Model::new(Params::default()).unwrap();
        let models = vec![model.clone(), model.clone(), model];
        let names = ["bump".to_string(), "lost".into(), "wild".into()];
        let mut backend = Failing {
            cpu: CpuBackend::new(Precision::F64),
            batch: 0,
            fails: 1,
            diverges: 2,
        };
        let criteria = [CriterionId::R1, CriterionId::R4];
        let b = on_events_by(&mut backend, &models, &criteria, &names);
        assert_eq!(b.notes.len(), 2, "{:?}", b.notes);
        assert!(
            b.notes[0].starts_with(
                "C0 on event 1 (lost) not shown: the CPU reference could not evaluate it"
            ) && b.notes[0].contains("lost"),
            "{}",
            b.notes[0]
        );
        assert_eq!(
            b.notes[1],
            "C0's r4 on event 2 (wild) not shown: not finite (its event did not finish)"
        );
        let events: Vec<usize> = b.events.iter().map(|e| e.event).collect();
        assert_eq!(events, [0, 2]);
        assert_eq!(b.events[0].criteria.len(), 2);
        // On the diverged event only the K&C criterion is kept.
        assert_eq!(b.events[1].criteria.len(), 1);
        assert_eq!(b.events[1].criteria[0].0, CriterionId::R1);
        // Every event evaluated: no note.
        let clean = on_events(&models[..1], &criteria, &names);
        assert!(clean.notes.is_empty(), "{:?}", clean.notes);
    }
}
