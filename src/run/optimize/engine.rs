//! The methods of a run behind one ask/tell trait: the enum names them for the checkpoint,
//! the loop sees only [`AskTell`].

use serde::{Deserialize, Serialize};

use super::{Method, OptimizeError, OptimizeSpec, Problem};
use crate::model::params::RODS;
use crate::search::cmaes::{Cmaes, CmaesConfig};
use crate::search::goal::Goal;
use crate::search::nsga2::{Nsga2, Nsga2Config};
use crate::search::{AskTell, Instances, SearchError, instance_seed};

/// The instances of one method.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum Engine {
    Cmaes(Instances<Cmaes>),
    Nsga2(Instances<Nsga2>),
    Goal(Goal),
}

impl Engine {
    /// `instances` instances of `method`, seeded from the spec's seed.
    pub fn new(
        method: Method,
        spec: &OptimizeSpec,
        instances: usize,
    ) -> Result<Self, OptimizeError> {
        let seed = |i| instance_seed(spec.seed, i);
        Ok(match method {
            Method::Cmaes => Engine::Cmaes(Instances(
                (0..instances)
                    .map(|i| Cmaes::new(CmaesConfig::default(), RODS, seed(i)))
                    .collect::<Result<_, _>>()
                    .map_err(SearchError::from)?,
            )),
            Method::Nsga2 => {
                let config = Nsga2Config {
                    population: spec.population,
                    ..Nsga2Config::default()
                };
                Engine::Nsga2(Instances(
                    (0..instances)
                        .map(|i| Nsga2::new(config.clone(), RODS, seed(i)))
                        .collect::<Result<_, _>>()
                        .map_err(SearchError::from)?,
                ))
            }
            Method::Goal => Engine::Goal(Goal::new(spec.seed, instances, spec.fd_step)),
        })
    }

    /// Gives the engine what of the problem it keeps out of the checkpoint (goal
    /// attainment's goals, weights and first start): needed before the first ask, and after
    /// a restore.
    pub fn bind(&mut self, problem: &Problem) {
        if let Engine::Goal(g) = self {
            g.bind(problem.goal_targets());
        }
    }

    /// The method as an ask/tell optimizer.
    pub fn optimizer(&mut self) -> &mut dyn AskTell {
        match self {
            Engine::Cmaes(o) => o,
            Engine::Nsga2(o) => o,
            Engine::Goal(o) => o,
        }
    }

    /// The size of the first generation of a fresh engine of `instances` instances: what a
    /// budget must cover at least. CMA-ES and NSGA-II are asked on a copy; goal attainment's
    /// first batch is each start's point and its neighbours in the five rods.
    pub fn first_batch(&self, instances: usize) -> usize {
        match self {
            Engine::Goal(_) => instances * (1 + RODS),
            other => other.clone().optimizer().ask().len(),
        }
    }

    /// Whether the method has nothing more to ask.
    pub fn finished(&self) -> bool {
        match self {
            Engine::Cmaes(o) => o.finished(),
            Engine::Nsga2(o) => o.finished(),
            Engine::Goal(o) => o.finished(),
        }
    }
}
