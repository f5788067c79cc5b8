//! `nsga2`: NSGA-II over the file's objectives relative to C0, with the K&C ranges as a
//! constraint where the file asks; islands side by side share each batch.

use super::{Optimizer, by_backend};
use crate::model::Evaluation;
use crate::run::optimize::problem::Evaluated;
use crate::run::optimize::{OptimizeError, OptimizeFile, OptimizeSpec, Problem};
use crate::search::nsga2::{Nsga2, Nsga2Config};
use crate::search::{Instances, Score, SearchError, instance_seed};

/// The islands side by side.
pub type State = Instances<Nsga2>;

impl Optimizer for State {
    const DOC: &'static str = "NSGA-II over the objectives, with the file's constraints";

    fn new(spec: &OptimizeSpec, instances: usize, dims: usize) -> Result<Self, OptimizeError> {
        let config = Nsga2Config {
            population: spec.population,
            ..Nsga2Config::default()
        };
        let islands = (0..instances)
            .map(|i| Nsga2::new(config.clone(), dims, instance_seed(spec.seed, i)))
            .collect::<Result<_, _>>()
            .map_err(SearchError::from)?;
        Ok(Instances(islands))
    }

    fn default_instances(spec: &OptimizeSpec, gpu: bool) -> usize {
        by_backend(spec, gpu, 1, 32)
    }

    fn score(problem: &Problem, spec: &OptimizeSpec, e: &Evaluated) -> Option<Score> {
        let r = e.criteria?;
        let objectives = spec
            .objectives
            .iter()
            .map(|c| r[c.index()] / problem.c0()[c.index()])
            .collect();
        Some(Score {
            objectives,
            violation: violation(spec, &e.per_event[0]),
        })
    }

    fn check(file: &OptimizeFile) -> Result<(), OptimizeError> {
        if file.spec.objectives.len() >= 2 {
            return Ok(());
        }
        Err(OptimizeError::Setting {
            origin: file.origin.clone(),
            field: "[optimize] objectives".into(),
            value: format!("{:?}", file.spec.objectives.iter().map(|o| o.name()).collect::<Vec<_>>()),
            rule: "NSGA-II needs at least two objectives (by default the [objectives] criteria); set [optimize] objectives, e.g. [\"r4\", \"compliance\"]".into(),
        })
    }
}

/// The K&C ranges' total violation of evaluation `e` in degrees, when constrained.
fn violation(spec: &OptimizeSpec, e: &Evaluation) -> f64 {
    if !spec.kc_in_range {
        return 0.0;
    }
    [&e.kc.r1, &e.kc.r2, &e.kc.r3, &e.kc.r5]
        .iter()
        .map(|c| {
            let [lo, hi] = c.range;
            (lo - c.response).max(c.response - hi).max(0.0).to_degrees()
        })
        .sum()
}
