//! Search over the design box: samplers now; the optimizers build on them.

pub mod pareto;
pub mod sample;
