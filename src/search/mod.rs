//! Search over the unit cube of the design box: samplers, Pareto tools and ask/tell optimizers.

pub mod ask_tell;
pub mod basins;
pub mod cmaes;
pub mod error;
pub mod goal;
pub mod hypervolume;
pub mod nsga2;
pub mod pareto;
pub mod sample;
pub mod sensitivity;
pub mod stream;

pub use ask_tell::{AskTell, Instances, Score, SearchError, instance_seed};
