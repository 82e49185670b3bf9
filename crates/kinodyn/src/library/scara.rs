//! The rail-mounted SCARA (P-R-R-P) of the seed report.
//!
//! Kinematics: the report's Table I (standard D-H in J. Angeles' notation,
//! `b` for `d`), joint 4 flipped (D-H offset `-b4`). Masses, centres of mass,
//! inertias, gravity and limits: this project's canonical choice, recorded in
//! `shared/case-study/SCARA.md` (the report gives only `m4`); position limits
//! are the project's choice too (the report gives none).

use crate::math::{Mat3, Vec3};
use crate::model::dh::{DhConvention, DhExtras, DhRow, DhTable};
use crate::model::{Inertial, JointKind, Limits, Model, scara_task_space};
use crate::spatial::Se3;
use std::f64::consts::{FRAC_PI_2, PI};

fn inertial(mass: f64, com: [f64; 3], diag: [f64; 3]) -> Option<Inertial> {
    Some(Inertial {
        mass,
        com: Vec3::from(com),
        inertia: Mat3::from_diagonal(&Vec3::from(diag)),
    })
}

/// The SCARA's D-H table (standard convention).
pub fn scara_table() -> DhTable {
    let limits = |lo: f64, hi: f64| Limits {
        position: Some((lo, hi)),
        velocity: None,
        effort: None,
    };
    let row = |joint: &str, link: &str, kind, a, alpha, d, flip, limits, inertial| DhRow {
        joint_name: joint.into(),
        link_name: link.into(),
        kind,
        a,
        alpha,
        d,
        theta: 0.0,
        flip,
        limits,
        inertial,
        drive: Default::default(),
        visuals: Vec::new(),
    };
    use JointKind::{Prismatic, Revolute};
    DhTable {
        convention: DhConvention::Standard,
        rows: vec![
            row(
                "b1",
                "carriage",
                Prismatic,
                0.0,
                FRAC_PI_2,
                0.0,
                false,
                limits(-0.2, 1.5),
                inertial(4.0, [0.0, 0.0, -0.05], [0.0167, 0.0167, 0.0267]),
            ),
            row(
                "theta2",
                "upper_arm",
                Revolute,
                0.4,
                0.0,
                0.2577,
                false,
                limits(-PI, PI),
                inertial(2.0, [-0.2, 0.0, 0.0], [0.002, 0.02667, 0.02667]),
            ),
            row(
                "theta3",
                "forearm",
                Revolute,
                0.25,
                0.0,
                0.0,
                false,
                limits(-PI, PI),
                inertial(1.2, [-0.125, 0.0, 0.0], [0.0006, 0.00625, 0.00625]),
            ),
            row(
                "b4",
                "quill",
                Prismatic,
                0.0,
                PI,
                0.0,
                true,
                limits(-0.1, 0.2),
                inertial(0.15, [0.0, 0.0, -0.1], [5.04e-4, 5.04e-4, 7.5e-6]),
            ),
        ],
    }
}

/// Builds the SCARA model.
pub fn scara() -> Model {
    let extras = DhExtras {
        name: "scara".into(),
        description: "Rail-mounted SCARA arm (P-R-R-P) of the seed report; base frame F1 with y1 pointing down"
            .into(),
        source: "Kinematics: the report's Table I (standard D-H, Angeles' notation). Masses, inertias, gravity \
                 and limits: kinodyn's canonical choice (shared/case-study/SCARA.md)."
            .into(),
        gravity: Vec3::new(0.0, 9.81, 0.0),
        t_world_base: Se3::identity(),
        t_flange_tool: Se3::identity(),
        task: Some(scara_task_space()),
        payload: None,
        frames: Vec::new(),
        base_visuals: Vec::new(),
    };
    match scara_table().to_model(extras) {
        Ok(m) => m,
        // The table above is fixed and covered by the test below.
        Err(e) => unreachable!("the built-in SCARA is valid: {e}"),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn builds() {
        let m = super::scara();
        assert_eq!(m.dof(), 4);
        assert_eq!(m.joint_names(), "b1, theta2, theta3, b4");
    }
}
