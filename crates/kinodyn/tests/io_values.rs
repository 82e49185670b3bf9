//! Command-line values against models loaded from files.

use kinodyn::Data;
use kinodyn::io::{load_robot, parse_joint_vector, parse_task_target};
use kinodyn::kinematics::fk;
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
