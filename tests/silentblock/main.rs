//! silentblock's integration tests: one binary, one module per area.

mod again;
mod aggregate;
mod batch;
mod brake;
mod cli;
mod common;
mod deflection;
mod docs;
mod evaluate;
mod explore;
mod figures;
mod fuzz;
mod gpu;
mod integrity;
mod kernel;
mod lane_cars;
mod lanes;
mod optimize;
mod own_front;
mod pairs;
mod physics;
mod pipes;
mod progressive;
mod results_dir;
mod roads;
mod sweep;
