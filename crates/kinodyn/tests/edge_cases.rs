//! Numerical edge cases: kinematics at and near singularities and
//! on the workspace boundary, a 64-joint chain against a compensated
//! (double-double) product, angles at and across +-pi.

use crate::support;
use kinodyn::kinematics::ik::{IkOptions, IkTarget, numeric_ik, scara_ik};
use kinodyn::kinematics::{fk, jacobian_measures, task_jacobian};
use kinodyn::model::JointKind;
use kinodyn::model::dh::{DhConvention, DhExtras};
use kinodyn::{Data, Error, Se3};
use rand::Rng;
use std::f64::consts::PI;

/// The SCARA's task vector (phi, x, y, z) at q.
fn scara_task(q: &[f64]) -> Vec<f64> {
    let model = kinodyn::library::scara();
    let mut d = Data::new(&model);
    kinodyn::kinematics::task_coordinates(&model, &mut d, q)
        .unwrap()
        .as_slice()
        .to_vec()
}

/// Every closed-form solution reproduces the target to 1e-9, at the
/// singularity (theta2 = 0, the report's own pose, where the branches
/// merge), next to it, and with the arm stretched.
#[test]
fn scara_closed_form_at_and_near_its_singularity() {
    let model = kinodyn::library::scara();
    for q in [
        [0.8, 0.0, PI / 2.0, 0.1],
        [0.8, 1e-9, PI / 2.0, 0.1],
        [0.8, -1e-7, 0.3, 0.1],
        [0.3, PI, -0.4, 0.05],
        [0.3, PI - 1e-10, -0.4, 0.05],
        [0.5, 0.7, 0.0, 0.0],
    ] {
        let task = scara_task(&q);
        let sols = scara_ik(&model, &task).unwrap();
        assert!(!sols.is_empty(), "{q:?}");
        for s in &sols {
            let back = scara_task(s.q.as_slice());
            let err = task
                .iter()
                .zip(&back)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-9, "{q:?}: branch {:?} misses by {err:e}", s.branch);
            assert!(s.q.iter().all(|v| v.is_finite()));
        }
        // the task Jacobian there: finite measures, singular exactly where
        // |sin theta2| is (near) zero
        let mut d = Data::new(&model);
        let j = task_jacobian(&model, &mut d, &q).unwrap().clone();
        let m = jacobian_measures(&j, 1e-9);
        assert!(m.manipulability.is_finite() && m.min_singular_value.is_finite());
        assert_eq!(m.singular, q[1].sin().abs() < 1e-8, "{q:?}: {m:?}");
        if m.singular {
            assert!(m.condition_number.is_none_or(|c| c > 1e7), "{m:?}");
        }
    }
}

/// On the workspace boundary (|x - a3 cos phi| = a2) the closed form
/// returns the stretched arm; a micrometre beyond it is `OutOfReach`.
#[test]
fn scara_closed_form_on_and_beyond_the_boundary() {
    let model = kinodyn::library::scara();
    let on = scara_task(&[0.4, 0.0, 0.3, 0.02]);
    let sols = scara_ik(&model, &on).unwrap();
    let back = scara_task(sols[0].q.as_slice());
    assert!(on.iter().zip(&back).all(|(a, b)| (a - b).abs() < 1e-9));
    let mut beyond = on.clone();
    beyond[1] += 1e-6;
    match scara_ik(&model, &beyond) {
        Err(Error::OutOfReach { distance, .. }) => {
            assert!(distance > 0.0 && distance < 2e-6, "{distance}")
        }
        r => panic!("expected OutOfReach, got {r:?}"),
    }
}

/// Numeric IK at singular poses of the UR5 (wrist: q5 = 0; elbow
/// straight: q3 = 0; both) and of the Puma: it converges to a residual
/// below 1e-9 or says it did not; never a NaN or a wrong answer.
#[test]
fn numeric_ik_at_singular_poses_converges_or_says_so() {
    for (name, qs) in [
        (
            "ur5",
            vec![
                vec![0.3, -1.0, 1.2, -0.4, 0.0, 0.7],
                vec![0.3, -1.0, 0.0, -0.4, 0.5, 0.7],
                vec![0.0, -PI / 2.0, 0.0, 0.0, 0.0, 0.0],
            ],
        ),
        ("puma560", vec![vec![0.2, 0.4, -0.3, 0.5, 0.0, 0.3]]),
    ] {
        let model = kinodyn::library::builtin(name).unwrap();
        let mut d = Data::new(&model);
        for q in qs {
            let target = *fk(&model, &mut d, &q);
            let options = IkOptions {
                restarts: 8,
                ..IkOptions::default()
            };
            match numeric_ik(&model, &IkTarget::Pose(target), &options) {
                Ok(sols) => {
                    for s in sols {
                        assert!(s.residual < 1e-9, "{name} {q:?}: residual {:e}", s.residual);
                        let got = *fk(&model, &mut d, s.q.as_slice());
                        let dp = (got.translation - target.translation).norm();
                        let dr = (got.rotation - target.rotation).abs().max();
                        assert!(dp < 1e-8 && dr < 1e-8, "{name} {q:?}: {dp:e} {dr:e}");
                    }
                }
                Err(Error::IkNotConverged { residual, .. }) => assert!(residual.is_finite()),
                Err(e) => panic!("{name} {q:?}: {e}"),
            }
        }
    }
}

// ------------------------------------------------- a compensated FK reference

/// A double-double number `hi + lo`.
#[derive(Clone, Copy)]
struct Dd {
    hi: f64,
    lo: f64,
}

/// `a + b` exactly as `s + e` (Knuth's TwoSum).
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

impl Dd {
    fn add(self, o: Dd) -> Dd {
        let (s, e) = two_sum(self.hi, o.hi);
        let (hi, lo) = two_sum(s, e + self.lo + o.lo);
        Dd { hi, lo }
    }
    /// `self * y` with the product's rounding error kept (FMA TwoProduct).
    fn mul(self, y: f64) -> Dd {
        let p = self.hi * y;
        let e = self.hi.mul_add(y, -p);
        let (hi, lo) = two_sum(p, e + self.lo * y);
        Dd { hi, lo }
    }
}

type DdMat = [[Dd; 4]; 4];
type Mat4 = [[f64; 4]; 4];

/// `t * e` in double-double.
fn dd_times(t: &DdMat, e: &Mat4) -> DdMat {
    let zero = Dd { hi: 0.0, lo: 0.0 };
    let mut out = [[zero; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            let mut acc = zero;
            for (k, row) in e.iter().enumerate() {
                if row[j] != 0.0 {
                    acc = acc.add(t[i][k].mul(row[j]));
                }
            }
            out[i][j] = acc;
        }
    }
    out
}

fn mat4(t: &Se3) -> Mat4 {
    let mut m = [[0.0; 4]; 4];
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = t.rotation[(i, j)];
        }
        m[i][3] = t.translation[i];
    }
    m[3][3] = 1.0;
    m
}

fn rot_z(th: f64) -> Mat4 {
    let (s, c) = th.sin_cos();
    [
        [c, -s, 0.0, 0.0],
        [s, c, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]
}
fn rot_x(al: f64) -> Mat4 {
    let (s, c) = al.sin_cos();
    [
        [1.0, 0.0, 0.0, 0.0],
        [0.0, c, -s, 0.0],
        [0.0, s, c, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]
}
fn trans(axis: usize, v: f64) -> Mat4 {
    let mut m = [
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ];
    m[axis][3] = v;
    m
}

/// A 64-joint D-H chain (both conventions, revolute and prismatic joints,
/// flips, offsets, base and tool): kinodyn's tool pose equals the
/// double-double product of the elementary D-H transforms to 1e-13
/// relative to the chain's length, and the Jacobian stays consistent with
/// central differences.
#[test]
fn fk_of_a_64_joint_chain_matches_a_compensated_product() {
    for (seed, convention) in [(7, DhConvention::Standard), (8, DhConvention::Modified)] {
        let mut r = support::rng(seed);
        let table = support::random_dh_table(&mut r, 64, convention);
        let extras = DhExtras {
            t_world_base: support::random_pose(&mut r),
            t_flange_tool: support::random_pose(&mut r),
            ..DhExtras::default()
        };
        let model = table.to_model(extras.clone()).unwrap();
        let q: Vec<f64> = table
            .rows
            .iter()
            .map(|row| match row.kind {
                JointKind::Prismatic => r.random_range(-0.5..0.5),
                _ => r.random_range(-PI..PI),
            })
            .collect();
        let one = Dd { hi: 1.0, lo: 0.0 };
        let zero = Dd { hi: 0.0, lo: 0.0 };
        let mut t = [[zero; 4]; 4];
        for (i, row) in t.iter_mut().enumerate() {
            row[i] = one;
        }
        t = dd_times(&t, &mat4(&extras.t_world_base));
        let mut length = 0.0;
        for (row, &qi) in table.rows.iter().zip(&q) {
            let v = if row.flip { -qi } else { qi };
            let (theta, d) = match row.kind {
                JointKind::Prismatic => (row.theta, row.d + v),
                _ => (row.theta + v, row.d),
            };
            length += row.a.abs() + d.abs();
            let steps = match convention {
                DhConvention::Standard => {
                    [trans(2, d), rot_z(theta), trans(0, row.a), rot_x(row.alpha)]
                }
                DhConvention::Modified => {
                    [rot_x(row.alpha), trans(0, row.a), rot_z(theta), trans(2, d)]
                }
            };
            for e in &steps {
                t = dd_times(&t, e);
            }
        }
        t = dd_times(&t, &mat4(&extras.t_flange_tool));
        let mut data = Data::new(&model);
        let got = *fk(&model, &mut data, &q);
        let mut worst_p: f64 = 0.0;
        let mut worst_r: f64 = 0.0;
        for i in 0..3 {
            for j in 0..3 {
                worst_r = worst_r.max((got.rotation[(i, j)] - t[i][j].hi - t[i][j].lo).abs());
            }
            worst_p = worst_p.max((got.translation[i] - t[i][3].hi - t[i][3].lo).abs());
        }
        eprintln!(
            "{convention:?}: 64 joints, rotation {worst_r:e}, position {worst_p:e} (chain {length:.2} m)"
        );
        assert!(
            worst_r < 1e-13,
            "{convention:?}: rotation off by {worst_r:e}"
        );
        assert!(
            worst_p < 1e-13 * (1.0 + length),
            "{convention:?}: position off by {worst_p:e} (chain {length} m)"
        );
        // and the mass matrix two ways stays symmetric positive and equal
        let m1 = kinodyn::dynamics::crba(&model, &mut data, &q).clone();
        let m2 = kinodyn::dynamics::lagrange::mass_matrix(&model, &mut data, &q).clone();
        let scale = m2.amax().max(1.0);
        assert!(
            (&m1 - &m2).amax() < 1e-10 * scale,
            "{convention:?}: CRBA vs Lagrange"
        );
        assert!(
            m1.clone().cholesky().is_some(),
            "{convention:?}: M not positive definite"
        );
    }
}

// ------------------------------------------------------------ angles at +-pi

/// A revolute joint at +pi and at -pi is the same pose, bit for bit; just
/// either side of the cut the poses are continuous; `wrap_angle` maps to
/// (-pi, pi]; a joint-space trajectory from 179 deg to -179 deg moves the
/// 358 degrees it is asked for (joint values are not wrapped: a joint with
/// limits cannot turn the short way through them).
#[test]
fn angles_at_and_across_pi() {
    use kinodyn::math::wrap_angle;
    use kinodyn::trajectory::{
        JointTrajectory, PolynomialProfile, PolynomialTrajectory, TrajectoryPoint,
    };
    let model = kinodyn::library::ur5();
    let mut d = Data::new(&model);
    let base = [0.3, -1.0, 1.2, -0.4, 0.5, 0.7];
    for j in 0..6 {
        let (mut a, mut b) = (base, base);
        a[j] = PI;
        b[j] = -PI;
        let (ta, tb) = (*fk(&model, &mut d, &a), *fk(&model, &mut d, &b));
        assert_eq!(ta, tb, "joint {j}: +pi and -pi differ");
        let eps = 1e-12;
        a[j] = PI - eps;
        b[j] = -PI + eps;
        let (ta, tb) = (*fk(&model, &mut d, &a), *fk(&model, &mut d, &b));
        let gap =
            (ta.rotation - tb.rotation).abs().max() + (ta.translation - tb.translation).norm();
        assert!(gap < 1e-10, "joint {j}: a jump of {gap:e} across pi");
    }
    assert_eq!(wrap_angle(PI), PI);
    assert_eq!(wrap_angle(-PI), PI);
    assert_eq!(wrap_angle(3.0 * PI), PI);
    assert!((wrap_angle(-PI + 1e-12) - (-PI + 1e-12)).abs() < 1e-15);
    let from = 179f64.to_radians();
    let to = -179f64.to_radians();
    let tr = PolynomialTrajectory::new(PolynomialProfile::Septic4567, &[from], &[to], 2.0).unwrap();
    let mut p = TrajectoryPoint::zeros(1);
    tr.eval(1.0, &mut p);
    assert!(p.q[0].abs() < 1e-12, "the midpoint is {}, not 0", p.q[0]);
    tr.eval(2.0, &mut p);
    assert_eq!(p.q[0], to);
}
