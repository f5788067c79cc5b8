//! `basins`: the whole box screened in one batch, its distinct basins found there, and the
//! best of them polished by SLSQP goal attainment side by side (`search::basins`).

use super::{Optimizer, by_backend};
use crate::run::optimize::problem::Evaluated;
use crate::run::optimize::{OptimizeError, OptimizeSpec, Problem};
use crate::search::Score;
use crate::search::basins::{Basins, BasinsConfig};

/// The screen, its basins and their polish.
pub type State = Basins;

/// Screened points per instance: 512 on the CPU (4 instances), 32,768 on a GPU (256).
pub const SCREEN_PER_INSTANCE: usize = 128;

/// The share of each k's range, at either end, that the screen puts on the bound
/// (`search::basins::on_faces`): the robust studies' best basin lies where three k are at
/// their upper bound, which an interior screen of 512 points found for half the seeds.
/// More on the faces (0.3) fills the best quarter with points of a k at its lower bound,
/// gamma 8 to 120, poor starts.
pub const FACES: f64 = 0.15;

/// Polishes that have stalled for this many evaluations (5 SLSQP iterations in 5-D) are
/// stopped: on the robust problem a polish is within 1e-5 of its end after 42 to 72
/// evaluations and went on to 200 without a gain.
pub const STALL: usize = 30;

/// Starts (and basins polished) per instance: 16 on the CPU.
pub const STARTS_PER_INSTANCE: usize = 4;

/// Polishes side by side per instance: 8 on the CPU, so that a polish batch holds 48
/// designs while starts remain (with 4, stopped polishes left batches of 16 designs on
/// average, and a design cost 10 % more than in `goal`'s full batches of 24).
pub const PARALLEL_PER_INSTANCE: usize = 2;

impl Optimizer for State {
    const DOC: &'static str = "Screens the box in one batch, polishes its best basins by SLSQP goal attainment, reports them";

    /// [`PARALLEL_PER_INSTANCE`] polishes per instance side by side, of
    /// [`STARTS_PER_INSTANCE`] per instance basins
    /// (the screen's minima, else its best points away from them), after a screen of
    /// [`SCREEN_PER_INSTANCE`] points each, the best quarter of it clustered.
    fn new(spec: &OptimizeSpec, instances: usize, _dims: usize) -> Result<Self, OptimizeError> {
        let screen = SCREEN_PER_INSTANCE * instances;
        Ok(Basins::new(BasinsConfig {
            screen,
            keep: screen / 4,
            polish: STARTS_PER_INSTANCE * instances,
            parallel: PARALLEL_PER_INSTANCE * instances,
            fd_step: spec.fd_step,
            seed: spec.seed,
            faces: FACES,
            stall: STALL,
            starts: STARTS_PER_INSTANCE * instances,
        }))
    }

    fn default_instances(spec: &OptimizeSpec, gpu: bool) -> usize {
        by_backend(spec, gpu, 4, 256)
    }

    /// The chosen criteria relative to C0 ([`Problem::goal_point`]), as for `goal`.
    fn score(problem: &Problem, _spec: &OptimizeSpec, e: &Evaluated) -> Option<Score> {
        Some(Score::feasible(problem.goal_point(e)?))
    }

    /// The goals, the weights and the dimension, which the checkpoint does not hold.
    fn bind(&mut self, problem: &Problem) {
        Basins::bind(self, problem.goal_targets());
    }

    /// The screen.
    fn first_batch(&self, instances: usize, _dims: usize) -> usize {
        SCREEN_PER_INSTANCE * instances
    }

    /// The distinct polished basins, best first.
    fn basins(&self) -> Vec<crate::search::basins::Basin> {
        self.found()
    }
}
