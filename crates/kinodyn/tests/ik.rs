//! Inverse kinematics: the SCARA closed form (report eqs 11-14) and the
//! numeric Levenberg–Marquardt solver, checked by FK(IK(T)) = T.

use crate::support::{random_dh_robot, random_q, rng, scara};
use kinodyn::kinematics::fk::{fk, task_coordinates};
use kinodyn::kinematics::ik::{
    IkMethod, IkOptions, IkSolution, IkTarget, numeric_ik, scara_applies, scara_ik, solve,
};
use kinodyn::math::{DVec, wrap_angle};
use kinodyn::model::dh::{DhConvention, DhExtras, DhRow, DhTable};
use kinodyn::model::scara_task_space;
use kinodyn::{Data, Error, JointKind, Limits, Model, Se3};
use rand::Rng;
use std::f64::consts::{FRAC_PI_2, PI};

/// Largest joint difference, angles modulo 2 pi.
fn joint_distance(model: &Model, a: &[f64], b: &[f64]) -> f64 {
    model
        .joints()
        .iter()
        .zip(a.iter().zip(b))
        .map(|(j, (x, y))| match j.kind {
            JointKind::Prismatic => (x - y).abs(),
            _ => wrap_angle(x - y).abs(),
        })
        .fold(0.0, f64::max)
}

/// A random SCARA configuration inside its limits.
fn scara_q(rng: &mut impl Rng) -> Vec<f64> {
    vec![
        rng.random_range(-0.2..1.5),
        rng.random_range(-PI..PI),
        rng.random_range(-PI..PI),
        rng.random_range(-0.1..0.2),
    ]
}

fn task_of(model: &Model, q: &[f64]) -> DVec {
    let mut data = Data::new(model);
    task_coordinates(model, &mut data, q)
        .expect("task space")
        .clone()
}

/// The SCARA rebuilt from its own D-H table after `edit`.
fn scara_variant(edit: impl FnOnce(&mut DhTable)) -> Model {
    let base = scara();
    let mut table = base.dh_table().expect("scara has a D-H table").clone();
    edit(&mut table);
    let extras = DhExtras {
        name: "scara-variant".into(),
        gravity: base.gravity(),
        task: Some(scara_task_space()),
        ..DhExtras::default()
    };
    table.to_model(extras).expect("valid variant")
}

fn limits(lo: f64, hi: f64) -> Limits {
    Limits {
        position: Some((lo, hi)),
        velocity: None,
        effort: None,
    }
}

#[test]
fn scara_both_branches_round_trip_at_random_targets() {
    let model = scara();
    let mut r = rng(11);
    let mut data = Data::new(&model);
    for _ in 0..500 {
        let q = scara_q(&mut r);
        let target = task_of(&model, &q);
        let sols = scara_ik(&model, target.as_slice()).expect("reachable");
        assert_eq!(sols.len(), 2, "two branches at a generic target");
        assert_eq!(sols[0].branch.as_deref(), Some("elbow+"));
        assert_eq!(sols[1].branch.as_deref(), Some("elbow-"));
        for s in &sols {
            assert!(s.residual < 1e-12, "residual {}", s.residual);
            // The residual is honest: recompute it here.
            let t = task_coordinates(&model, &mut data, s.q.as_slice()).expect("task");
            let d = t - &target;
            let err = (wrap_angle(d[0]).powi(2) + d[1] * d[1] + d[2] * d[2] + d[3] * d[3]).sqrt();
            assert!(err < 1e-12);
            for k in [1, 2] {
                assert!(s.q[k] > -PI && s.q[k] <= PI, "angles wrapped to (-pi, pi]");
            }
        }
        let best = sols
            .iter()
            .map(|s| joint_distance(&model, s.q.as_slice(), &q))
            .fold(f64::INFINITY, f64::min);
        assert!(
            best < 1e-9,
            "one branch is the generating q (distance {best})"
        );
    }
}

#[test]
fn scara_report_target_has_one_solution() {
    // Report: x = 400 mm, y = -157.7 mm, z = 1050 mm, phi = 90 deg <- q = (800 mm, 0, 90 deg, 100 mm).
    let model = scara();
    let target = [FRAC_PI_2, 0.4, -0.1577, 1.05];
    let sols = scara_ik(&model, &target).expect("reachable");
    assert_eq!(
        sols.len(),
        1,
        "the arm is stretched: the two branches coincide"
    );
    let s = &sols[0];
    assert_eq!(s.branch.as_deref(), Some("elbow+-"));
    let expected = [0.8, 0.0, FRAC_PI_2, 0.1];
    for (a, b) in s.q.iter().zip(expected) {
        assert!((a - b).abs() < 1e-12, "{:?} vs {expected:?}", s.q);
    }
    assert!(s.within_limits);
    assert!(s.residual < 1e-12);
    // Through the dispatcher, with a task and with a pose target.
    let opts = IkOptions::default();
    let via_task = solve(
        &model,
        &IkTarget::Task(DVec::from_column_slice(&target)),
        IkMethod::Auto,
        &opts,
    )
    .expect("ok");
    assert_eq!(via_task.len(), 1);
    let mut data = Data::new(&model);
    let pose = *fk(&model, &mut data, &expected);
    let via_pose = solve(&model, &IkTarget::Pose(pose), IkMethod::Auto, &opts).expect("ok");
    assert_eq!(via_pose.len(), 1);
    assert!(via_pose[0].residual < 1e-12);
}

#[test]
fn scara_out_of_reach_says_how_far() {
    let model = scara();
    // phi = 0: x - a3 cos phi = 0.7 - 0.25 = 0.45 m > a2 = 0.4 m, by 0.05 m.
    let err = scara_ik(&model, &[0.0, 0.7, 0.0, 0.5]).expect_err("out of reach");
    match &err {
        Error::OutOfReach { distance, msg } => {
            assert!((distance - 0.05).abs() < 1e-12, "distance {distance}");
            assert!(msg.contains("exceeds the upper-arm length"), "{msg}");
        }
        other => panic!("unexpected {other:?}"),
    }
    let text = err.to_string();
    assert!(
        text.starts_with("target is out of reach by 0.050000 m"),
        "{text}"
    );
    assert!(text.contains("|x - a3 cos(phi)| = 0.450000 m"), "{text}");
    // Auto does not fall back to the numeric solver: the closed form is definitive.
    let t = IkTarget::Task(DVec::from_column_slice(&[0.0, 0.7, 0.0, 0.5]));
    assert!(matches!(
        solve(&model, &t, IkMethod::Auto, &IkOptions::default()),
        Err(Error::OutOfReach { .. })
    ));
}

#[test]
fn scara_limits_filter_branches() {
    // theta2 limited to [0, pi]: only the elbow+ branch of a target with theta2 = 0.5 survives.
    let model = scara_variant(|t| t.rows[1].limits = limits(0.0, PI));
    let q = [0.6, 0.5, 0.7, 0.05];
    let target = IkTarget::Task(task_of(&model, &q));
    let all = scara_ik(
        &model,
        match &target {
            IkTarget::Task(x) => x.as_slice(),
            IkTarget::Pose(_) => unreachable!(),
        },
    )
    .expect("reachable");
    assert_eq!(all.len(), 2);
    assert_eq!(all.iter().filter(|s| s.within_limits).count(), 1);
    let kept = solve(&model, &target, IkMethod::Analytic, &IkOptions::default())
        .expect("one within limits");
    assert_eq!(kept.len(), 1);
    assert_eq!(kept[0].branch.as_deref(), Some("elbow+"));
    assert!(joint_distance(&model, kept[0].q.as_slice(), &q) < 1e-9);
    // Not respecting limits returns both.
    let opts = IkOptions {
        respect_limits: false,
        ..IkOptions::default()
    };
    assert_eq!(
        solve(&model, &target, IkMethod::Analytic, &opts)
            .expect("both")
            .len(),
        2
    );

    // theta2 limited to [1, 2]: neither branch (+0.5, or negative) fits.
    let model = scara_variant(|t| t.rows[1].limits = limits(1.0, 2.0));
    let err =
        solve(&model, &target, IkMethod::Auto, &IkOptions::default()).expect_err("no solution");
    let text = err.to_string();
    assert!(matches!(err, Error::NoSolutionWithinLimits { .. }));
    assert!(
        text.starts_with("no inverse-kinematics solution within the joint limits"),
        "{text}"
    );
    assert!(
        text.contains("branch elbow+: joint 2 (theta2) = 0.500000 rad is outside [1, 2]"),
        "{text}"
    );
    assert!(
        text.contains("branch elbow-: joint 2 (theta2) = -"),
        "{text}"
    );
}

#[test]
fn scara_closed_form_uses_flips_and_offsets() {
    // Flip joint 2, give joints 1-3 constant offsets and change d2, d3: still exact.
    let model = scara_variant(|t| {
        t.rows[0].d = 0.1;
        t.rows[1].flip = true;
        t.rows[1].theta = 0.3;
        t.rows[1].d = 0.2;
        t.rows[2].theta = -0.7;
        t.rows[2].d = 0.05;
        t.rows[3].d = 0.02;
        for row in &mut t.rows {
            row.limits = Limits::default();
        }
    });
    scara_applies(&model).expect("still a SCARA");
    let mut r = rng(12);
    for _ in 0..200 {
        let q = scara_q(&mut r);
        let target = task_of(&model, &q);
        let sols = scara_ik(&model, target.as_slice()).expect("reachable");
        assert_eq!(sols.len(), 2);
        assert!(sols.iter().all(|s| s.residual < 1e-12));
        let best = sols
            .iter()
            .map(|s| joint_distance(&model, s.q.as_slice(), &q))
            .fold(f64::INFINITY, f64::min);
        assert!(best < 1e-9);
    }
}

#[test]
fn scara_unreachable_orientation_is_reported() {
    let model = scara();
    let mut data = Data::new(&model);
    let pose = *fk(&model, &mut data, &[0.5, 0.3, 0.4, 0.05]);
    let tilted = pose * Se3::rot_x(0.2);
    let err = solve(
        &model,
        &IkTarget::Pose(tilted),
        IkMethod::Auto,
        &IkOptions::default(),
    )
    .expect_err("tilted");
    match &err {
        Error::UnreachableOrientation { angle, .. } => {
            assert!((angle - 0.2).abs() < 1e-9, "angle {angle}")
        }
        other => panic!("unexpected {other:?}"),
    }
    assert!(
        err.to_string()
            .starts_with("target orientation is out of reach by 0.200000 rad"),
        "{err}"
    );
}

#[test]
fn closed_form_refuses_other_models() {
    let model = random_dh_robot(&mut rng(3), 4, DhConvention::Standard);
    let err = scara_ik(&model, &[0.0, 0.1, 0.2, 0.3]).expect_err("not a SCARA");
    let text = err.to_string();
    assert!(matches!(err, Error::Unsupported(_)));
    assert!(
        text.contains("the closed-form SCARA solver does not apply to model `random4`"),
        "{text}"
    );
    assert!(text.contains("--solver numeric"), "{text}");
    let mut data = Data::new(&model);
    let pose = *fk(&model, &mut data, &[0.1, 0.2, 0.3, 0.4]);
    let err = solve(
        &model,
        &IkTarget::Pose(pose),
        IkMethod::Analytic,
        &IkOptions::default(),
    )
    .expect_err("no closed form");
    assert!(matches!(err, Error::Unsupported(_)));
    // A SCARA with a tool offset is no longer the closed form's SCARA.
    let base = scara();
    let mut parts = base.dh_table().expect("table").clone();
    parts.rows[3].a = 0.05;
    let shifted = parts
        .to_model(DhExtras {
            task: Some(scara_task_space()),
            ..DhExtras::default()
        })
        .expect("valid");
    let text = scara_applies(&shifted).expect_err("a4 != 0").to_string();
    assert!(text.contains("joint 4 needs a = 0"), "{text}");
}

#[test]
#[allow(clippy::print_stderr)]
fn numeric_converges_on_random_dh_robots_from_perturbed_seeds() {
    let mut r = rng(2024);
    let cases = 1000;
    let mut worst: f64 = 0.0;
    let mut iterations = Vec::with_capacity(cases);
    for case in 0..cases {
        let n = 2 + case % 6;
        let convention = if case % 2 == 0 {
            DhConvention::Standard
        } else {
            DhConvention::Modified
        };
        let model = random_dh_robot(&mut r, n, convention);
        let q = random_q(&mut r, &model);
        let mut data = Data::new(&model);
        let pose = *fk(&model, &mut data, &q);
        let seed = DVec::from_iterator(
            n,
            model.joints().iter().zip(&q).map(|(j, v)| match j.kind {
                JointKind::Prismatic => v + r.random_range(-0.02..0.02),
                _ => v + r.random_range(-0.1..0.1),
            }),
        );
        // The full 6-row pose for every n (overdetermined but consistent when n < 6).
        let opts = IkOptions {
            initial: Some(seed),
            restarts: 0,
            ..IkOptions::default()
        };
        let sols = numeric_ik(&model, &IkTarget::Pose(pose), &opts)
            .unwrap_or_else(|e| panic!("case {case} (n = {n}, {convention:?}): {e}"));
        let s: &IkSolution = &sols[0];
        assert!(s.residual < 1e-10, "case {case}: residual {}", s.residual);
        let check = *fk(&model, &mut data, s.q.as_slice());
        assert!(
            check.max_abs_diff(&pose) < 1e-9,
            "case {case}: FK(IK(T)) != T"
        );
        worst = worst.max(s.residual);
        iterations.push(s.iterations);
    }
    iterations.sort_unstable();
    eprintln!(
        "numeric IK: {cases} random D-H robots, worst residual {worst:.2e}, median iterations {}, max {}",
        iterations[cases / 2],
        iterations[cases - 1]
    );
}

#[test]
fn numeric_task_target_finds_both_scara_branches() {
    let model = scara();
    let q = [0.6, 0.9, -1.2, 0.05];
    let target = task_of(&model, &q);
    let analytic = scara_ik(&model, target.as_slice()).expect("reachable");
    let opts = IkOptions {
        restarts: 16,
        seed: 7,
        ..IkOptions::default()
    };
    let sols = solve(
        &model,
        &IkTarget::Task(target.clone()),
        IkMethod::Numeric,
        &opts,
    )
    .expect("converges");
    assert_eq!(sols.len(), 2, "{sols:?}");
    for s in &sols {
        assert!(s.residual < 1e-10);
        assert!(s.within_limits);
        assert!(s.branch.is_none());
        let d = analytic
            .iter()
            .map(|a| joint_distance(&model, a.q.as_slice(), s.q.as_slice()))
            .fold(f64::INFINITY, f64::min);
        assert!(
            d < 1e-8,
            "numeric solution matches a closed-form branch ({d})"
        );
    }
    assert!(sols[0].residual <= sols[1].residual, "sorted by residual");
}

#[test]
fn numeric_at_the_singular_report_target_gives_one_accurate_solution() {
    // The stretched arm is a singularity (two branches merge): convergence is
    // only linear there, and the polish must still land on one solution.
    let model = scara();
    let target = IkTarget::Task(DVec::from_column_slice(&[FRAC_PI_2, 0.4, -0.1577, 1.05]));
    let opts = IkOptions {
        restarts: 16,
        ..IkOptions::default()
    };
    let sols = solve(&model, &target, IkMethod::Numeric, &opts).expect("converges");
    assert_eq!(sols.len(), 1, "{sols:?}");
    let expected = [0.8, 0.0, FRAC_PI_2, 0.1];
    assert!(
        joint_distance(&model, sols[0].q.as_slice(), &expected) < 1e-7,
        "{:?}",
        sols[0].q
    );
}

#[test]
fn numeric_respects_limits_and_masks() {
    // The SCARA's pose target by the numeric solver stays within its limits.
    let model = scara();
    let mut data = Data::new(&model);
    let q = [1.2, -0.4, 2.0, 0.15];
    let pose = *fk(&model, &mut data, &q);
    let sols = solve(
        &model,
        &IkTarget::Pose(pose),
        IkMethod::Numeric,
        &IkOptions::default(),
    )
    .expect("converges");
    assert!(!sols.is_empty());
    for s in &sols {
        assert!(s.within_limits && s.residual < 1e-10);
    }
    // Position only (mask) on a 3-joint random robot: converges, orientation free.
    let model = random_dh_robot(&mut rng(5), 3, DhConvention::Standard);
    let mut data = Data::new(&model);
    let q = random_q(&mut rng(6), &model);
    let mut target = *fk(&model, &mut data, &q);
    target.rotation = Se3::rot_x(1.0).rotation * target.rotation;
    let opts = IkOptions {
        mask: [true, true, true, false, false, false],
        initial: Some(DVec::from_column_slice(&q)),
        restarts: 0,
        ..IkOptions::default()
    };
    let sols = numeric_ik(&model, &IkTarget::Pose(target), &opts).expect("position reachable");
    let p = fk(&model, &mut data, sols[0].q.as_slice()).translation;
    assert!((p - target.translation).norm() < 1e-10);
}

#[test]
fn numeric_reports_non_convergence() {
    // A planar 2R arm cannot tilt its tool out of its plane.
    let row = |name: &str, a: f64| DhRow {
        joint_name: name.into(),
        link_name: format!("{name}_link"),
        kind: JointKind::Revolute,
        a,
        alpha: 0.0,
        d: 0.0,
        theta: 0.0,
        flip: false,
        limits: Limits::default(),
        inertial: None,
        drive: Default::default(),
        visuals: Vec::new(),
    };
    let table = DhTable {
        convention: DhConvention::Standard,
        rows: vec![row("q1", 0.5), row("q2", 0.4)],
    };
    let model = table
        .to_model(DhExtras {
            name: "planar2r".into(),
            ..DhExtras::default()
        })
        .expect("valid");
    let mut data = Data::new(&model);
    let pose = *fk(&model, &mut data, &[0.3, 0.6]);
    let target = pose * Se3::rot_x(0.5);
    let err = solve(
        &model,
        &IkTarget::Pose(target),
        IkMethod::Auto,
        &IkOptions::default(),
    )
    .expect_err("unreachable");
    match &err {
        Error::IkNotConverged {
            residual,
            tolerance,
            best_q,
            restarts,
        } => {
            assert!(*residual > 0.4, "the tilt stays: {residual}");
            assert_eq!(*tolerance, 1e-10);
            assert_eq!(best_q.len(), 2);
            assert_eq!(*restarts, 9);
        }
        other => panic!("unexpected {other:?}"),
    }
    let text = err.to_string();
    assert!(
        text.starts_with("inverse kinematics did not converge: best residual"),
        "{text}"
    );
    assert!(
        text.contains("(tolerance 1.0e-10) after 9 starts"),
        "{text}"
    );
}

#[test]
fn ik_rejects_malformed_input() {
    let model = scara();
    let t = IkTarget::Task(DVec::from_column_slice(&[0.0, 0.1]));
    let err = solve(&model, &t, IkMethod::Auto, &IkOptions::default()).expect_err("wrong length");
    assert!(
        err.to_string()
            .contains("expected 4 task coordinates (phi, x, y, z), got 2"),
        "{err}"
    );
    let opts = IkOptions {
        mask: [false; 6],
        ..IkOptions::default()
    };
    let pose = IkTarget::Pose(Se3::identity());
    assert!(matches!(
        solve(&model, &pose, IkMethod::Numeric, &opts),
        Err(Error::InvalidArgument(_))
    ));
}

/// The reach bound holds: the tool point is never farther from the first
/// joint's origin than `reach_bound` (random D-H robots with limits, random
/// tool and base poses, random states within the limits; the built-ins),
/// and the numeric solver refuses a target beyond it at once.
#[test]
fn the_reach_bound_holds_and_refuses_targets_beyond_it() {
    use kinodyn::kinematics::ik::reach_bound;
    let mut rng = rng(4242);
    let mut models: Vec<Model> = ["scara", "puma560", "stanford", "ur5", "panda", "planar2r"]
        .iter()
        .map(|n| kinodyn::library::builtin(n).unwrap())
        .collect();
    for n in 1..=7 {
        for convention in [DhConvention::Standard, DhConvention::Modified] {
            models.push(crate::support::random_full_dh_robot(
                &mut rng, n, convention,
            ));
        }
    }
    let mut bounded = 0;
    for m in &models {
        let Some((reach, origin)) = reach_bound(m) else {
            continue;
        };
        bounded += 1;
        let mut data = Data::new(m);
        for _ in 0..200 {
            let q: Vec<f64> = m
                .joints()
                .iter()
                .map(|j| match j.limits.position {
                    Some((lo, hi)) => rng.random_range(lo..=hi),
                    None => rng.random_range(-PI..PI),
                })
                .collect();
            let d = (fk(m, &mut data, &q).translation - origin).norm();
            assert!(d <= reach * (1.0 + 1e-12), "{}: {d} > {reach}", m.name());
        }
        let far = Se3::new(
            nalgebra::Matrix3::identity(),
            origin + kinodyn::math::Vec3::new(reach + 0.01, 0.0, 0.0),
        );
        let options = IkOptions {
            mask: [true, true, true, false, false, false],
            ..IkOptions::default()
        };
        match numeric_ik(m, &IkTarget::Pose(far), &options) {
            Err(Error::OutOfReach { distance, .. }) => {
                assert!((distance - 0.01).abs() < 1e-9, "{}: {distance}", m.name());
            }
            other => panic!("{}: {other:?}", m.name()),
        }
    }
    assert!(bounded >= 10, "only {bounded} models had a bound");
}
