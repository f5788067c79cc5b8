//! Reports: K&C tables, event traces (CSV) and plots (PNG/SVG).

pub mod plot;
pub mod trace;
