//! Search over the design box: samplers now; the optimizers build on them.

pub mod hypervolume;
pub mod pareto;
pub mod sample;
