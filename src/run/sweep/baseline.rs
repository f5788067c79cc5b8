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
    let Some(first) = models.first() else {
        return Baseline::default();
    };
    let design = Design::baseline(&first.params.design);
    let mut cpu = CpuBackend::new(Precision::F64);
    let mut out = Baseline {
        k_kn_per_mm: design.kn_per_mm(),
        ..Baseline::default()
    };
    let name = |e: usize| match event_names.get(e) {
        Some(n) => format!("event {e} ({n})"),
        None => format!("event {e}"),
    };
    for (e, model) in models.iter().enumerate() {
        let eval = match cpu.evaluate(model, &[design], &NoProgress) {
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
