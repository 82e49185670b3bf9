//! Forward kinematics: the report's numbers, the Pinocchio oracle, and a
//! direct product of D-H matrices on random robots.

use crate::support::{random_dh_robot, random_q, rng, scara};
use kinodyn::kinematics::{fk, task_coordinates};
use kinodyn::math::Mat4;
use kinodyn::model::dh::DhConvention;
use kinodyn::{AngleAxis, Data, JointKind, Model, Quaternion, Se3};
use rand::Rng;
use std::f64::consts::{FRAC_PI_2, PI};

fn oracle() -> serde_json::Value {
    serde_json::from_str(include_str!("fixtures/scara_pinocchio.json")).expect("fixture parses")
}

fn mat(v: &serde_json::Value) -> Vec<Vec<f64>> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|r| {
            r.as_array()
                .expect("row")
                .iter()
                .map(|x| x.as_f64().expect("number"))
                .collect()
        })
        .collect()
}

/// Provenance: SCARA.md, "Results the report states": T at (800 mm, 0, 90 deg, 100 mm).
#[test]
fn report_initial_pose_t_is_exact() {
    let m = scara();
    let mut d = Data::new(&m);
    let t = fk(&m, &mut d, &[0.8, 0.0, FRAC_PI_2, 0.1]).to_homogeneous();
    let expected = Mat4::new(
        0.0, 1.0, 0.0, 0.4, 0.0, 0.0, 1.0, -0.1577, 1.0, 0.0, 0.0, 1.05, 0.0, 0.0, 0.0, 1.0,
    );
    // rotation exact (no 1e-17 noise from cos(90 deg)); translation to the last bit or two
    for r in 0..3 {
        for c in 0..3 {
            assert_eq!(t[(r, c)], expected[(r, c)], "R[{r}][{c}]");
        }
        assert!(
            (t[(r, 3)] - expected[(r, 3)]).abs() < 1e-15,
            "p[{r}] = {}",
            t[(r, 3)]
        );
    }
}

/// Provenance: SCARA.md eqs 5-8, angle-axis eq 4/10 (120 deg at the initial pose).
#[test]
fn report_closed_form_and_angle_axis() {
    let m = scara();
    let mut d = Data::new(&m);
    let mut r = rng(5);
    for _ in 0..500 {
        let q = [
            r.random_range(-0.5..1.5),
            r.random_range(-PI..PI),
            r.random_range(-PI..PI),
            r.random_range(-0.1..0.2),
        ];
        let task = task_coordinates(&m, &mut d, &q)
            .expect("scara has a task space")
            .clone();
        let (b1, t2, t3, b4) = (q[0], q[1], q[2], q[3]);
        let x = 0.4 * t2.cos() + 0.25 * (t2 + t3).cos();
        let y = b4 - 0.2577;
        let z = b1 + 0.4 * t2.sin() + 0.25 * (t2 + t3).sin();
        let phi = kinodyn::math::wrap_angle(t2 + t3);
        // task order is the report's eq 16: phi, x, y, z
        assert!(
            (task[1] - x).abs() < 1e-14
                && (task[2] - y).abs() < 1e-14
                && (task[3] - z).abs() < 1e-14
        );
        assert!(
            (kinodyn::math::wrap_angle(task[0] - phi)).abs() < 1e-13,
            "phi {} vs {}",
            task[0],
            phi
        );
    }
    fk(&m, &mut d, &[0.8, 0.0, FRAC_PI_2, 0.1]);
    let aa = AngleAxis::from_rotation(&d.t_world_tool.rotation);
    assert!(
        (aa.angle.to_degrees() - 120.0).abs() < 1e-12,
        "{}",
        aa.angle.to_degrees()
    );
    let task = task_coordinates(&m, &mut d, &[0.8, 0.0, FRAC_PI_2, 0.1]).expect("task");
    assert_eq!(
        task[0], FRAC_PI_2,
        "planar phi is 90 deg, not the angle-axis 120 deg"
    );
}

/// Provenance: tests/fixtures/scara_pinocchio.json (Pinocchio 4.1.0).
#[test]
fn scara_matches_pinocchio_oracle() {
    let o = oracle();
    let m = scara();
    let mut d = Data::new(&m);
    for case in o["kinematics"].as_array().expect("cases") {
        let q: Vec<f64> = case["q"]
            .as_array()
            .expect("q")
            .iter()
            .map(|x| x.as_f64().expect("f64"))
            .collect();
        let t = fk(&m, &mut d, &q).to_homogeneous();
        let want = mat(&case["T_tool"]);
        for r in 0..4 {
            for c in 0..4 {
                assert!(
                    (t[(r, c)] - want[r][c]).abs() < 1e-12,
                    "{}: T[{r}][{c}]",
                    case["name"]
                );
            }
        }
        let qx = case["quaternion_xyzw"].as_array().expect("quat");
        let quat = Quaternion::from_rotation(&d.t_world_tool.rotation);
        let (x, y, z, w) = (
            qx[0].as_f64().unwrap(),
            qx[1].as_f64().unwrap(),
            qx[2].as_f64().unwrap(),
            qx[3].as_f64().unwrap(),
        );
        let s = if w < 0.0 { -1.0 } else { 1.0 };
        assert!((quat.w - s * w).abs() < 1e-12 && (quat.x - s * x).abs() < 1e-12);
        assert!((quat.y - s * y).abs() < 1e-12 && (quat.z - s * z).abs() < 1e-12);
        let aa = AngleAxis::from_rotation(&d.t_world_tool.rotation);
        assert!((aa.angle - case["phi_angle_axis_rad"].as_f64().unwrap()).abs() < 1e-12);
        let task = task_coordinates(&m, &mut d, &q).expect("task");
        let phi = case["phi_planar_rad"].as_f64().unwrap();
        assert!(
            kinodyn::math::wrap_angle(task[0] - phi).abs() < 1e-12,
            "{}",
            case["name"]
        );
    }
}

/// An independent FK: the product of the 4 x 4 D-H matrices written out.
fn dh_product(model: &Model, q: &[f64]) -> Mat4 {
    let table = model.dh_table().expect("D-H model");
    let mut t = model.t_world_base().to_homogeneous();
    for (row, qi) in table.rows.iter().zip(q) {
        let s = if row.flip { -1.0 } else { 1.0 };
        let (theta, d) = match row.kind {
            JointKind::Prismatic => (row.theta, s * qi + row.d),
            _ => (s * qi + row.theta, row.d),
        };
        let (st, ct, sa, ca, a) = (
            theta.sin(),
            theta.cos(),
            row.alpha.sin(),
            row.alpha.cos(),
            row.a,
        );
        let a_i = match table.convention {
            // Spong 2e eq 3.10
            DhConvention::Standard => Mat4::new(
                ct,
                -st * ca,
                st * sa,
                a * ct,
                st,
                ct * ca,
                -ct * sa,
                a * st,
                0.0,
                sa,
                ca,
                d,
                0.0,
                0.0,
                0.0,
                1.0,
            ),
            // Craig 3e eq 3.6
            DhConvention::Modified => Mat4::new(
                ct,
                -st,
                0.0,
                a,
                st * ca,
                ct * ca,
                -sa,
                -sa * d,
                st * sa,
                ct * sa,
                ca,
                ca * d,
                0.0,
                0.0,
                0.0,
                1.0,
            ),
        };
        t *= a_i;
    }
    t * model.t_flange_tool().to_homogeneous()
}

#[test]
fn fk_equals_direct_dh_product_on_random_robots() {
    let mut r = rng(11);
    for case in 0..400 {
        let conv = if case % 2 == 0 {
            DhConvention::Standard
        } else {
            DhConvention::Modified
        };
        let n = r.random_range(1..=8);
        let m = random_dh_robot(&mut r, n, conv);
        let mut d = Data::new(&m);
        for _ in 0..5 {
            let q = random_q(&mut r, &m);
            let t = fk(&m, &mut d, &q).to_homogeneous();
            let want = dh_product(&m, &q);
            assert!(
                (t - want).abs().max() < 1e-12,
                "{conv:?} n={n}: {t} vs {want}"
            );
            // every link frame is the partial product (flange when it is the last)
            let last = d.t_world_link[n - 1] * *m.t_flange_tool();
            assert!((last.to_homogeneous() - want).abs().max() < 1e-12);
        }
    }
}

#[test]
fn t_a_b_naming_is_pinned_by_the_tool_composition() {
    let m = scara();
    let mut d = Data::new(&m);
    fk(&m, &mut d, &[0.3, 0.2, -0.4, 0.05]);
    let t_world_flange = d.t_world_link[m.tool_link()];
    let t_world_tool: Se3 = t_world_flange * *m.t_flange_tool();
    assert_eq!(t_world_tool, d.t_world_tool);
}
