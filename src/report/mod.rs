//! Reports: K&C tables, event traces (CSV), plots (PNG/SVG) and the explorer page (HTML);
//! [`optimize`] and [`sweep`] write everything a run of either kind leaves beside its data.

pub mod explore;
pub mod optimize;
pub mod plot;
pub mod sweep;
pub mod trace;

use std::path::PathBuf;

/// The folder of a run's figures in its results directory.
pub const PLOTS: &str = "_plots";
/// A sweep's summary, as `sweep --json` prints it.
pub const SUMMARY: &str = "_summary.json";
/// A sweep's rows as CSV (`--csv`).
pub const RESULTS_CSV: &str = "_results.csv";

use crate::run::optimize::OptimizeError;
use crate::run::sweep::SweepError;

/// Why a run's figures, summary or explorer could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error(transparent)]
    Plot(#[from] plot::PlotError),
    #[error(transparent)]
    Explore(#[from] explore::ExploreError),
    /// A sweep's explorer refused its rows.
    #[error("{}: {message}", dir.display())]
    Explorer { dir: PathBuf, message: String },
    /// An optimize run's explorer refused its rows (a column missing).
    #[error("{}: {message}", dir.display())]
    Refused { dir: PathBuf, message: String },
    /// An optimize run's directory read back.
    #[error(transparent)]
    Optimize(#[from] OptimizeError),
    /// A sweep's directory read back.
    #[error(transparent)]
    Sweep(#[from] SweepError),
}

impl ReportError {
    /// Whether the error is the input's (the results directory's), not the machine's.
    pub fn is_input(&self) -> bool {
        match self {
            ReportError::Optimize(e) => e.is_input(),
            ReportError::Sweep(e) => e.is_input(),
            ReportError::Refused { .. } => true,
            _ => false,
        }
    }
}
