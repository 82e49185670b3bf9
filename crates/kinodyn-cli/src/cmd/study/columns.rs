//! The column names of `torques.csv`, which both ways of writing the study
//! use (`whole.rs` and `stream.rs`).

use crate::cmd::sim_csv::{effort_unit, tau_name};
use kinodyn::Model;

/// `torques.csv`'s header: `t [s]`, then per joint its RNEA forces, its
/// Euler–Lagrange forces, their difference (`tau2 theta2 rnea [N m]`).
pub fn torques_header(model: &Model) -> String {
    let mut header = vec!["t [s]".to_string()];
    for label in ["rnea", "lagrange", "difference"] {
        for (j, joint) in model.joints().iter().enumerate() {
            header.push(format!(
                "{} {} {label} [{}]",
                tau_name(j, joint.kind),
                joint.name,
                effort_unit(joint.kind)
            ));
        }
    }
    header.join(",")
}
