//! Search over the unit cube of the design box: samplers, Pareto tools and ask/tell optimizers.

pub mod cmaes;
pub mod hypervolume;
pub mod nsga2;
pub mod pareto;
pub mod sample;
pub mod stream;
