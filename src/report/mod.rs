//! Reports: K&C tables, event traces (CSV) and plots (PNG/SVG).

pub mod optimize_plots;
pub mod plot;
pub mod sweep_plots;
pub mod trace;
