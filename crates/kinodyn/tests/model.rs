//! Model validation: each violation is an error naming the link or joint and the field.

use crate::support::scara;
use kinodyn::math::{Mat3, Vec3};
use kinodyn::{Error, Inertial, Model, Se3};

fn with_inertial(link: usize, inertial: Inertial) -> kinodyn::Result<Model> {
    let mut parts = scara().parts().clone();
    parts.links[link].inertial = Some(inertial);
    Model::from_parts(parts)
}

fn message(r: kinodyn::Result<Model>) -> String {
    match r {
        Err(e @ Error::InvalidModel { .. }) => e.to_string(),
        Err(e) => panic!("wrong error kind: {e}"),
        Ok(_) => panic!("accepted an invalid model"),
    }
}

fn good() -> Inertial {
    Inertial {
        mass: 2.0,
        com: Vec3::new(-0.2, 0.0, 0.0),
        inertia: Mat3::from_diagonal(&Vec3::new(0.002, 0.02667, 0.02667)),
    }
}

#[test]
fn mass_must_be_positive_and_finite() {
    let m = message(with_inertial(
        1,
        Inertial {
            mass: 0.0,
            ..good()
        },
    ));
    assert_eq!(
        m,
        "invalid model: link 2 (upper_arm): mass must be > 0 kg, got 0"
    );
    let m = message(with_inertial(
        1,
        Inertial {
            mass: -1.0,
            ..good()
        },
    ));
    assert!(
        m.contains("link 2 (upper_arm)") && m.contains("mass must be > 0 kg, got -1"),
        "{m}"
    );
    let m = message(with_inertial(
        2,
        Inertial {
            mass: f64::NAN,
            ..good()
        },
    ));
    assert!(
        m.contains("link 3 (forearm)") && m.contains("mass is not finite"),
        "{m}"
    );
}

#[test]
fn inertia_must_be_symmetric_psd_and_obey_the_triangle_inequality() {
    let mut i = good();
    i.inertia[(0, 1)] = 0.001;
    let m = message(with_inertial(1, i));
    assert!(
        m.contains("link 2 (upper_arm)") && m.contains("inertia is not symmetric"),
        "{m}"
    );
    let i = Inertial {
        inertia: Mat3::from_diagonal(&Vec3::new(-0.001, 0.02, 0.02)),
        ..good()
    };
    let m = message(with_inertial(0, i));
    assert!(
        m.contains("link 1 (carriage)") && m.contains("not positive semi-definite"),
        "{m}"
    );
    let i = Inertial {
        inertia: Mat3::from_diagonal(&Vec3::new(0.1, 0.02, 0.02)),
        ..good()
    };
    let m = message(with_inertial(3, i));
    assert!(
        m.contains("link 4 (quill)") && m.contains("triangle inequality"),
        "{m}"
    );
    let mut i = good();
    i.inertia[(2, 2)] = f64::INFINITY;
    assert!(message(with_inertial(1, i)).contains("inertia has a non-finite entry"));
    let i = Inertial {
        com: Vec3::new(0.0, f64::NAN, 0.0),
        ..good()
    };
    assert!(message(with_inertial(1, i)).contains("centre of mass has a non-finite entry"));
}

#[test]
fn joints_are_checked_by_name_and_field() {
    let mut p = scara().parts().clone();
    p.joints[2].axis = Vec3::new(0.0, 0.0, 2.0);
    let m = message(Model::from_parts(p));
    assert!(
        m.contains("joint 3 (theta3)") && m.contains("axis must be a unit vector"),
        "{m}"
    );
    let mut p = scara().parts().clone();
    p.joints[1].limits.position = Some((1.0, -1.0));
    assert!(
        message(Model::from_parts(p))
            .contains("joint 2 (theta2): position limits [1, -1]: lower is above upper")
    );
    let mut p = scara().parts().clone();
    p.joints[0].offset = f64::NAN;
    assert!(message(Model::from_parts(p)).contains("joint 1 (b1): offset is not finite"));
    let mut p = scara().parts().clone();
    p.joints[3].name = "theta2".into();
    assert!(
        message(Model::from_parts(p))
            .contains("joint 4 (theta2): name is used by an earlier joint")
    );
    let mut p = scara().parts().clone();
    p.joints[1].parent = Some(3);
    assert!(message(Model::from_parts(p)).contains("tree order"));
    let mut p = scara().parts().clone();
    p.joints[1].t_parent_joint = Se3::new(
        Mat3::from_diagonal(&Vec3::new(1.0, 1.0, -1.0)),
        Vec3::zeros(),
    );
    assert!(message(Model::from_parts(p)).contains("not a proper rotation"));
    let mut p = scara().parts().clone();
    p.joints[1].limits.velocity = Some(0.0);
    assert!(message(Model::from_parts(p)).contains("velocity limit must be finite and > 0"));
}

#[test]
fn model_level_fields_are_checked() {
    let mut p = scara().parts().clone();
    p.gravity = Vec3::new(0.0, f64::INFINITY, 0.0);
    assert!(message(Model::from_parts(p)).contains("gravity has a non-finite entry"));
    let mut p = scara().parts().clone();
    p.tool_link = 7;
    assert!(message(Model::from_parts(p)).contains("tool link 8 does not exist"));
    let mut p = scara().parts().clone();
    p.links.pop();
    assert!(message(Model::from_parts(p)).contains("has 4 joints but 3 links"));
    let mut p = scara().parts().clone();
    p.joints.clear();
    p.links.clear();
    assert!(message(Model::from_parts(p)).contains("has no joints"));
}

#[test]
fn inertia_in_a_cad_frame_is_rotated_and_moved() {
    // eqs 22-23: r = R r_c + p, I = R I_c R^T
    let t = Se3::new(
        kinodyn::spatial::rotation_about(&Vec3::z(), std::f64::consts::FRAC_PI_2),
        Vec3::new(0.1, 0.0, 0.0),
    );
    let i = Inertial::from_frame(
        1.0,
        Vec3::new(1.0, 0.0, 0.0),
        Mat3::from_diagonal(&Vec3::new(1.0, 2.0, 3.0)),
        &t,
    );
    assert!((i.com - Vec3::new(0.1, 1.0, 0.0)).norm() < 1e-15);
    assert!(
        (i.inertia - Mat3::from_diagonal(&Vec3::new(2.0, 1.0, 3.0)))
            .abs()
            .max()
            < 1e-15
    );
}

#[test]
fn dh_rows_must_be_finite() {
    let mut t = scara().dh_table().unwrap().clone();
    t.rows[1].a = f64::NAN;
    let e = t.to_model(Default::default()).unwrap_err().to_string();
    assert!(
        e.contains("joint 2 (theta2)") && e.contains("a is not finite"),
        "{e}"
    );
}
