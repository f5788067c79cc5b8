//! `cmaes`: goal attainment's gamma minimized by CMA-ES with IPOP restarts, several runs side
//! by side sharing each batch.

use super::{Optimizer, by_backend};
use crate::run::optimize::problem::Evaluated;
use crate::run::optimize::{OptimizeError, OptimizeSpec, Problem};
use crate::search::cmaes::{Cmaes, CmaesConfig};
use crate::search::{Instances, Score, SearchError, instance_seed};

/// The runs side by side.
pub type State = Instances<Cmaes>;

impl Optimizer for State {
    const DOC: &'static str = "Goal attainment (gamma) by CMA-ES with IPOP restarts";

    fn new(spec: &OptimizeSpec, instances: usize, dims: usize) -> Result<Self, OptimizeError> {
        let runs = (0..instances)
            .map(|i| Cmaes::new(CmaesConfig::default(), dims, instance_seed(spec.seed, i)))
            .collect::<Result<_, _>>()
            .map_err(SearchError::from)?;
        Ok(Instances(runs))
    }

    /// A small generation is evaluated in tens of milliseconds on the CPU, against which the
    /// optimizer's own work would not be small: a few runs side by side give each batch some
    /// 32 to 100 events. On a GPU, enough for a batch of thousands.
    fn default_instances(spec: &OptimizeSpec, gpu: bool) -> usize {
        by_backend(spec, gpu, 4, 256)
    }

    fn score(problem: &Problem, _spec: &OptimizeSpec, e: &Evaluated) -> Option<Score> {
        Some(Score::feasible(vec![problem.gamma(&e.criteria?)]))
    }
}
