//! Linearized modes at the design state (placeholder filled below).
