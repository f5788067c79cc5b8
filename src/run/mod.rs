//! Loops over batches: the result row every output is made of, the Parquet results store,
//! global sweeps, verification of the GPU kernel against the CPU reference, and the
//! throughput measurements of `bench`.

pub mod bench;
pub mod lock;
pub mod optimize;
pub mod parts;
pub mod row;
pub mod sealed;
pub mod store;
pub mod sweep;
pub mod verify;

use std::time::Instant;

use crate::backend::{Backend, BackendError, Evaluation, Progress};
use crate::model::{Design, Model};

/// FNV-1a 64 of `text`, as 16 hex digits: the fingerprint of a run's inputs in its results
/// directory (stable across versions of Rust, unlike `DefaultHasher`).
pub fn fingerprint_of(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for byte in text.bytes() {
        h ^= u64::from(byte);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// A timed batch: its evaluations and the throughput, candidates per second.
pub struct Timed {
    pub evaluations: Vec<Evaluation>,
    pub seconds: f64,
    pub candidates_per_s: f64,
}

/// Evaluates `designs` once on `backend` and times it (wall clock).
pub fn timed(
    backend: &mut dyn Backend,
    model: &Model,
    designs: &[Design],
    progress: &dyn Progress,
) -> Result<Timed, BackendError> {
    let t0 = Instant::now();
    let evaluations = backend.evaluate(model, designs, progress)?;
    let seconds = t0.elapsed().as_secs_f64();
    Ok(Timed {
        evaluations,
        seconds,
        candidates_per_s: designs.len() as f64 / seconds.max(1e-12),
    })
}
