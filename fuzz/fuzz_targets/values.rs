//! The command-line value parsers on arbitrary text, with the built-in
//! scara: joint values of every quantity (`--q`, `--qd`, ...), task-space
//! targets, poses, 3-vectors and single quantities of every dimension. Ok or
//! Err, never a panic; accepted values are finite, one per joint.
#![no_main]

use kinodyn::io::{self, JointQuantity};
use kinodyn::units::{self, Dimension};
use libfuzzer_sys::fuzz_target;
use std::sync::OnceLock;

const DIMENSIONS: [Dimension; 13] = [
    Dimension::Length,
    Dimension::Angle,
    Dimension::Mass,
    Dimension::Inertia,
    Dimension::Acceleration,
    Dimension::AngularAcceleration,
    Dimension::LinearVelocity,
    Dimension::AngularVelocity,
    Dimension::Force,
    Dimension::Torque,
    Dimension::Time,
    Dimension::Density,
    Dimension::Dimensionless,
];

fn scara() -> &'static kinodyn::Model {
    static MODEL: OnceLock<kinodyn::Model> = OnceLock::new();
    MODEL.get_or_init(kinodyn::library::scara)
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let model = scara();
    for quantity in [
        JointQuantity::Position,
        JointQuantity::Velocity,
        JointQuantity::Acceleration,
        JointQuantity::Effort,
    ] {
        if let Ok(v) = io::parse_joint_values(text, model, quantity) {
            assert_eq!(v.len(), model.dof());
            assert!(v.iter().all(|x| x.is_finite()), "{text:?} -> {v:?}");
        }
    }
    if let Ok(v) = io::parse_task_target(text, model) {
        assert!(v.iter().all(|x| x.is_finite()), "{text:?} -> {v:?}");
    }
    if let Ok(pose) = io::parse_pose(text) {
        assert!(pose.translation.iter().all(|x| x.is_finite()), "{text:?}");
    }
    for dim in DIMENSIONS {
        if let Ok(x) = units::parse(text, dim) {
            assert!(x.is_finite(), "{text:?} -> {x}");
        }
        if let Ok(v) = io::parse_vec3(text, dim) {
            assert!(v.iter().all(|x| x.is_finite()), "{text:?} -> {v:?}");
        }
    }
});
