//! Jacobians: the corrected eq 16, the Pinocchio oracle, and central finite
//! differences of FK on random robots (step 1e-6, tolerance 1e-6 relative).

use crate::support::{random_dh_robot, random_pose, random_q, rng, scara};
use kinodyn::kinematics::{
    fk, jacobian_measures, link_jacobian, task_coordinates, task_jacobian, tool_jacobian,
};
use kinodyn::math::{DMat, Vec3, wrap_angle};
use kinodyn::model::dh::DhConvention;
use kinodyn::{
    AngleAxis, Data, Joint, JointKind, Limits, Link, Model, ModelParts, ReferenceFrame, Se3,
};
use rand::Rng;
use std::f64::consts::{FRAC_PI_2, PI};

const H: f64 = 1e-6;

/// Central finite differences of a frame's pose: linear rows d(p)/dq, angular
/// rows the rotation vector of R(q+h) R(q-h)^T over 2h, world axes.
fn fd_jacobian(model: &Model, q: &[f64], frame: impl Fn(&Data) -> Se3) -> DMat {
    let n = model.dof();
    let mut d = Data::new(model);
    let mut j = DMat::zeros(6, n);
    for c in 0..n {
        let mut qp = q.to_vec();
        let mut qm = q.to_vec();
        qp[c] += H;
        qm[c] -= H;
        fk(model, &mut d, &qp);
        let tp = frame(&d);
        fk(model, &mut d, &qm);
        let tm = frame(&d);
        let v = (tp.translation - tm.translation) / (2.0 * H);
        let w = AngleAxis::from_rotation(&(tp.rotation * tm.rotation.transpose()))
            .rotation_vector()
            / (2.0 * H);
        for r in 0..3 {
            j[(r, c)] = v[r];
            j[(r + 3, c)] = w[r];
        }
    }
    j
}

fn assert_close(a: &DMat, b: &DMat, what: &str) {
    let scale = b.abs().max().max(1.0);
    let err = (a - b).abs().max();
    assert!(
        err < 1e-6 * scale,
        "{what}: error {err:.3e}\n{a}\nvs finite differences\n{b}"
    );
}

#[test]
fn eq16_corrected_task_jacobian() {
    // SCARA.md eq 16 (corrected): rows phi, x, y, z; columns b1', t2', t3', b4'.
    let m = scara();
    let mut d = Data::new(&m);
    let mut r = rng(3);
    for _ in 0..200 {
        let q = [
            r.random_range(-0.2..1.5),
            r.random_range(-PI..PI),
            r.random_range(-PI..PI),
            r.random_range(-0.1..0.2),
        ];
        let j = task_jacobian(&m, &mut d, &q).expect("task").clone();
        let (s2, c2, s23, c23) = (
            q[1].sin(),
            q[1].cos(),
            (q[1] + q[2]).sin(),
            (q[1] + q[2]).cos(),
        );
        let want = DMat::from_row_slice(
            4,
            4,
            &[
                0.0,
                1.0,
                1.0,
                0.0, //
                0.0,
                -0.4 * s2 - 0.25 * s23,
                -0.25 * s23,
                0.0, //
                0.0,
                0.0,
                0.0,
                1.0, //
                1.0,
                0.4 * c2 + 0.25 * c23,
                0.25 * c23,
                0.0,
            ],
        );
        assert!((&j - &want).abs().max() < 1e-14, "{j} vs {want}");
    }
}

#[test]
fn scara_jacobians_match_pinocchio_oracle() {
    let o: serde_json::Value = serde_json::from_str(include_str!("fixtures/scara_pinocchio.json"))
        .expect("fixture parses");
    let m = scara();
    let mut d = Data::new(&m);
    for case in o["kinematics"].as_array().expect("cases") {
        let q: Vec<f64> = case["q"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        for (key, frame) in [
            ("J_tool_local_world_aligned", ReferenceFrame::World),
            ("J_tool_local", ReferenceFrame::Local),
        ] {
            let j = tool_jacobian(&m, &mut d, &q, frame).clone();
            let want = &case[key];
            for r in 0..6 {
                for c in 0..4 {
                    let w = want[r][c].as_f64().unwrap();
                    assert!(
                        (j[(r, c)] - w).abs() < 1e-12,
                        "{} {key}[{r}][{c}]: {} vs {w}",
                        case["name"],
                        j[(r, c)]
                    );
                }
            }
        }
    }
}

#[test]
fn geometric_jacobians_match_finite_differences_on_random_robots() {
    let mut r = rng(21);
    for case in 0..300 {
        let conv = if case % 2 == 0 {
            DhConvention::Standard
        } else {
            DhConvention::Modified
        };
        let n = r.random_range(1..=7);
        let m = random_dh_robot(&mut r, n, conv);
        let mut d = Data::new(&m);
        let q = random_q(&mut r, &m);
        let j = tool_jacobian(&m, &mut d, &q, ReferenceFrame::World).clone();
        let fd = fd_jacobian(&m, &q, |d| d.t_world_tool);
        assert_close(&j, &fd, "tool, world axes");
        // local: the same twist in tool axes
        let jl = tool_jacobian(&m, &mut d, &q, ReferenceFrame::Local).clone();
        let rt = d.t_world_tool.rotation.transpose();
        let mut want = fd.clone();
        for c in 0..n {
            let v = rt * Vec3::new(fd[(0, c)], fd[(1, c)], fd[(2, c)]);
            let w = rt * Vec3::new(fd[(3, c)], fd[(4, c)], fd[(5, c)]);
            for k in 0..3 {
                want[(k, c)] = v[k];
                want[(k + 3, c)] = w[k];
            }
        }
        assert_close(&jl, &want, "tool, local axes");
        let link = r.random_range(0..n);
        let jk = link_jacobian(&m, &mut d, &q, link, ReferenceFrame::World).clone();
        let fdk = fd_jacobian(&m, &q, |d| d.t_world_link[link]);
        assert_close(&jk, &fdk, "link, world axes");
    }
}

/// SCARA-like robots with random lengths, offsets and flips keep a planar
/// task space; their task Jacobian must equal finite differences of the task coordinates.
#[test]
fn task_jacobian_matches_finite_differences() {
    let mut r = rng(8);
    for _ in 0..200 {
        let mut table = kinodyn::library::scara().dh_table().expect("dh").clone();
        table.rows[1].a = r.random_range(0.1..0.8);
        table.rows[2].a = r.random_range(0.1..0.8);
        table.rows[1].d = r.random_range(-0.5..0.5);
        for row in &mut table.rows {
            row.flip = r.random_bool(0.5);
            row.limits = Limits::default();
        }
        table.rows[1].theta = r.random_range(-PI..PI);
        table.rows[3].d = r.random_range(-0.3..0.3);
        let base = kinodyn::library::scara();
        let extras = kinodyn::model::dh::DhExtras {
            name: "scara-like".into(),
            task: base.task_space().cloned(),
            gravity: base.gravity(),
            ..Default::default()
        };
        let m = table.to_model(extras).expect("valid");
        let mut d = Data::new(&m);
        let q = random_q(&mut r, &m);
        let j = task_jacobian(&m, &mut d, &q).expect("task").clone();
        let mut fd = DMat::zeros(4, 4);
        for c in 0..4 {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[c] += H;
            qm[c] -= H;
            let tp = task_coordinates(&m, &mut d, &qp).expect("task").clone();
            let tm = task_coordinates(&m, &mut d, &qm).expect("task").clone();
            for k in 0..4 {
                let diff = if k == 0 {
                    wrap_angle(tp[k] - tm[k])
                } else {
                    tp[k] - tm[k]
                };
                fd[(k, c)] = diff / (2.0 * H);
            }
        }
        assert_close(&j, &fd, "task Jacobian");
    }
}

/// A branched tree: joints that do not support a link give zero columns.
#[test]
fn tree_jacobian_has_zero_columns_off_the_support_path() {
    let mut r = rng(2);
    let joint = |name: &str, parent, axis: Vec3, kind, r: &mut rand_chacha::ChaCha8Rng| Joint {
        name: name.into(),
        kind,
        parent,
        t_parent_joint: random_pose(r),
        axis: axis.normalize(),
        flip: false,
        offset: 0.1,
        limits: Limits::default(),
        drive: Default::default(),
        mimic: None,
    };
    let joints = vec![
        joint(
            "j1",
            None,
            Vec3::new(0.0, 0.0, 1.0),
            JointKind::Revolute,
            &mut r,
        ),
        joint(
            "j2",
            Some(0),
            Vec3::new(1.0, 1.0, 0.0),
            JointKind::Revolute,
            &mut r,
        ),
        joint(
            "j3",
            Some(0),
            Vec3::new(0.2, -1.0, 0.3),
            JointKind::Prismatic,
            &mut r,
        ),
        joint(
            "j4",
            Some(2),
            Vec3::new(1.0, 0.0, 0.0),
            JointKind::Revolute,
            &mut r,
        ),
    ];
    let links = (1..=4)
        .map(|i| Link {
            name: format!("l{i}"),
            t_joint_link: random_pose(&mut r),
            inertial: None,
            visuals: Vec::new(),
        })
        .collect();
    let parts = ModelParts {
        name: "tree".into(),
        description: String::new(),
        source: String::new(),
        joints,
        links,
        gravity: Vec3::new(0.0, 0.0, -9.81),
        t_world_base: Se3::identity(),
        t_flange_tool: Se3::identity(),
        tool_link: 3,
        task: None,
        payload: None,
        frames: Vec::new(),
        base_visuals: Vec::new(),
    };
    let m = Model::from_parts(parts).expect("valid tree");
    assert_eq!(m.support(3), vec![0, 2, 3]);
    let mut d = Data::new(&m);
    let q = random_q(&mut r, &m);
    let j = tool_jacobian(&m, &mut d, &q, ReferenceFrame::World).clone();
    assert!(
        j.column(1).iter().all(|x| *x == 0.0),
        "j2 does not move the tool"
    );
    assert_close(&j, &fd_jacobian(&m, &q, |d| d.t_world_tool), "tree tool");
    let j1 = link_jacobian(&m, &mut d, &q, 1, ReferenceFrame::World).clone();
    assert!(
        j1.column(2)
            .iter()
            .chain(j1.column(3).iter())
            .all(|x| *x == 0.0)
    );
    assert_close(
        &j1,
        &fd_jacobian(&m, &q, |d| d.t_world_link[1]),
        "tree link 2",
    );
}

/// The rail SCARA's task Jacobian (eq 16) has det = a2 sin(theta2) up to sign:
/// the rail takes up what the elbow would, so the singularity is theta2 = 0 or
/// pi (the two IK branches merge; the report's initial pose is one), not the
/// stretched elbow of a fixed-base SCARA.
#[test]
fn measures_flag_the_scara_singularity() {
    let m = scara();
    let mut d = Data::new(&m);
    for q in [[0.8, 0.0, FRAC_PI_2, 0.1], [0.5, PI, -0.4, 0.05]] {
        let j = task_jacobian(&m, &mut d, &q).expect("task").clone();
        let s = jacobian_measures(&j, 1e-9);
        assert!(s.singular, "{q:?}");
        assert!(s.condition_number.is_none_or(|c| c > 1e12));
        assert!(s.determinant.expect("square").abs() < 1e-15);
    }
    let mut r = rng(4);
    for _ in 0..100 {
        let q = [
            r.random_range(-0.2..1.5),
            r.random_range(-PI..PI),
            r.random_range(-PI..PI),
            r.random_range(-0.1..0.2),
        ];
        let j = task_jacobian(&m, &mut d, &q).expect("task").clone();
        let s = jacobian_measures(&j, 1e-9);
        let det = s.determinant.expect("square");
        assert!(
            (det.abs() - 0.4 * q[1].sin().abs()).abs() < 1e-14,
            "{det} at {q:?}"
        );
        assert!((s.manipulability - det.abs()).abs() < 1e-12);
        assert_eq!(
            s.singular,
            s.min_singular_value <= 1e-9 * s.max_singular_value.max(1.0)
        );
    }
    // the stretched elbow (theta3 = 0) is regular when theta2 is not 0 or pi
    let j = task_jacobian(&m, &mut d, &[0.5, 0.7, 0.0, 0.05])
        .expect("task")
        .clone();
    assert!(!jacobian_measures(&j, 1e-9).singular);
}
