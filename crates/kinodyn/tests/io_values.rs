//! Command-line values against models loaded from files.

use kinodyn::Data;
use kinodyn::io::{parse_joint_vector, parse_task_target};
use kinodyn::kinematics::fk;
use kinodyn::library::load_robot;
use std::f64::consts::FRAC_PI_2;

#[test]
fn report_pose_from_text_arguments() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/scara.toml");
    let m = load_robot(path).unwrap();
    let q = parse_joint_vector("800mm,0,90deg,100mm", &m).unwrap();
    assert_eq!(q.as_slice(), &[0.8, 0.0, FRAC_PI_2, 0.1]);
    let target = parse_task_target("x=400mm,y=-157.7mm,z=1050mm,phi=90deg", &m).unwrap();
    assert_eq!(target.as_slice(), &[FRAC_PI_2, 0.4, -0.1577, 1.05]);
    let mut data = Data::new(&m);
    let t = fk(&m, &mut data, q.as_slice());
    assert!((t.translation - kinodyn::math::Vec3::new(0.4, -0.1577, 1.05)).norm() < 1e-12);
}

#[test]
fn malformed_numbers_and_nameless_task_items_are_named() {
    let m = kinodyn::library::scara();
    for bad in ["1.2.3", "1 2", "1e", "1e+", "0x10", "1-2"] {
        let e = parse_joint_vector(&format!("{bad},0,0,0"), &m)
            .unwrap_err()
            .to_string();
        assert!(
            e.ends_with(&format!(
                "joint 1 (b1): \"{bad}\" is not a number (expected a length such as \"800 mm\")"
            )),
            "{bad}: {e}"
        );
    }
    // a real unit after an exponent still reads
    let q = parse_joint_vector("1e2mm,0,0,0", &m).unwrap();
    assert_eq!(q[0], 0.1);
    let e = parse_task_target("=1,y=0,z=1,phi=0", &m)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "task target item \"=1\" has no name before `=` (coordinates: phi, x, y, z)"
    );
}
