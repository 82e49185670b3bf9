//! kinodyn's integration tests: one binary, one module per area.

mod support;

mod fk;
mod jacobian;
mod model;
