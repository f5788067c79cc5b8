//! silentblock: design-space exploration of the rod-bushing stiffnesses of a 5-rod front
//! suspension, with a CPU reference (f64, rayon) and a WGSL kernel (wgpu) for large batches.
//!
//! Layers, lowest first: [`model`] (physics, CPU reference) -> [`backend`] (batch evaluation
//! on CPU or GPU) -> [`search`] (samplers) -> [`run`] (verification, timed runs) ->
//! [`report`] (traces, plots) -> [`cli`]. [`scenario`] reads parameter files for the model;
//! [`files`] replaces files atomically for every layer.
//! Nothing lower imports anything higher.

pub mod backend;
pub mod cli;
pub mod files;
pub mod model;
pub mod report;
pub mod run;
pub mod scenario;
pub mod search;
