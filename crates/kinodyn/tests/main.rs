//! kinodyn's integration tests: one binary, one module per area.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::print_stdout)]

mod arms;
mod support;

mod batch;
mod batch_lanes;
mod dynamics;
mod edge_cases;
mod fk;
mod frames;
mod front_door;
mod generated;
mod geometry;
mod ik;
mod ik_arms;
mod ik_wrist;
mod io_values;
mod jacobian;
mod joints;
mod lagrange_fast;
mod library;
mod model;
mod model_file;
mod module_cycles;
mod simulation;
mod study;
mod symbolic;
mod trajectory;
mod urdf;
