//! Reports: K&C tables, event traces (CSV), plots (PNG/SVG) and the explorer page (HTML).

pub mod explore;
pub mod plot;
pub mod trace;
