//! `goal`: the paper's method, SLSQP on min t s.t. r_i / r_i(C0) - w_i t <= g_i with
//! forward-difference gradients, several starts side by side (the first at C0).

use super::Optimizer;
use crate::run::optimize::problem::Evaluated;
use crate::run::optimize::{OptimizeError, OptimizeSpec, Problem};
use crate::search::Score;

/// The starts side by side.
pub type State = crate::search::goal::Goal;

impl Optimizer for State {
    const DOC: &'static str =
        "The paper's: SLSQP goal attainment with finite-difference gradients, several starts";

    fn new(spec: &OptimizeSpec, instances: usize, _dims: usize) -> Result<Self, OptimizeError> {
        Ok(State::new(spec.seed, instances, spec.fd_step))
    }

    /// The file's `starts`, else its `instances`, else 8 on the CPU and 64 on a GPU.
    fn default_instances(spec: &OptimizeSpec, gpu: bool) -> usize {
        spec.starts
            .unwrap_or_else(|| super::by_backend(spec, gpu, 8, 64))
    }

    /// The chosen criteria relative to C0 ([`Problem::goal_point`]).
    fn score(problem: &Problem, _spec: &OptimizeSpec, e: &Evaluated) -> Option<Score> {
        Some(Score::feasible(problem.goal_point(e)?))
    }

    /// The goals, the weights and the first start (C0), which the checkpoint does not hold.
    fn bind(&mut self, problem: &Problem) {
        State::bind(self, problem.goal_targets());
    }

    /// Each start's point and its neighbours in every dimension.
    fn first_batch(&self, instances: usize, dims: usize) -> usize {
        instances * (1 + dims)
    }
}
