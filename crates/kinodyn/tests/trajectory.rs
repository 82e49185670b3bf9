//! Trajectories: boundary conditions, derivatives against finite differences,
//! the report's sampled motion, via points, LSPB, time scaling, Cartesian
//! lines, and the CSV files.
#![allow(clippy::needless_range_loop)] // joint-indexed loops over parallel arrays read clearer

use crate::support::rng;
use kinodyn::Error;
use kinodyn::io::trajectory_csv::{
    parse_time_series_csv, parse_trajectory_csv, read_time_series_csv, read_trajectory_csv,
    trajectory_csv_header, write_trajectory_csv,
};
use kinodyn::kinematics::ik::IkOptions;
use kinodyn::kinematics::{fk, task_coordinates};
use kinodyn::library::scara;
use kinodyn::trajectory::{
    JointTrajectory, LspbTrajectory, PolynomialProfile, PolynomialTrajectory, SampledTrajectory,
    TrajectoryPoint, ViaPointPath, cartesian_line, lspb_min_duration, polynomial_min_duration,
    sample, sample_into,
};
use kinodyn::{Data, Model};
use rand::Rng;
use std::f64::consts::{FRAC_PI_3, FRAC_PI_6};

const Q_END: [f64; 4] = [0.5, FRAC_PI_3, -FRAC_PI_6, -0.05];

fn at(tr: &dyn JointTrajectory, t: f64) -> TrajectoryPoint {
    let mut p = TrajectoryPoint::zeros(tr.dof());
    tr.eval(t, &mut p);
    p
}

fn random_q(r: &mut impl Rng, n: usize) -> Vec<f64> {
    (0..n).map(|_| r.random_range(-2.0..2.0)).collect()
}

#[test]
fn polynomial_profiles_meet_their_boundary_conditions_exactly() {
    for p in PolynomialProfile::ALL {
        assert_eq!(p.eval(0.0)[0], 0.0);
        assert_eq!(p.eval(1.0)[0], 1.0);
        assert_eq!(p.eval(0.0)[1], 0.0, "{p:?}");
        assert_eq!(p.eval(1.0)[1], 0.0, "{p:?}");
        let zero_acc = p != PolynomialProfile::Cubic;
        let zero_jerk = p == PolynomialProfile::Septic4567;
        if zero_acc {
            assert_eq!(p.eval(0.0)[2], 0.0, "{p:?}");
            assert_eq!(p.eval(1.0)[2], 0.0, "{p:?}");
        }
        if zero_jerk {
            assert_eq!(p.eval(0.0)[3], 0.0);
            assert_eq!(p.eval(1.0)[3], 0.0);
        }
        let mut r = rng(7);
        for _ in 0..20 {
            let (a, b) = (random_q(&mut r, 3), random_q(&mut r, 3));
            let tt = r.random_range(0.1..5.0);
            let tr = PolynomialTrajectory::new(p, &a, &b, tt).unwrap();
            let (p0, p1) = (at(&tr, 0.0), at(&tr, tt));
            for i in 0..3 {
                assert_eq!(p0.q[i], a[i]);
                assert!((p1.q[i] - b[i]).abs() <= 1e-15 * b[i].abs().max(1.0));
                assert_eq!((p0.qd[i], p1.qd[i]), (0.0, 0.0));
                if zero_acc {
                    assert_eq!((p0.qdd[i], p1.qdd[i]), (0.0, 0.0));
                }
                if zero_jerk {
                    assert_eq!((p0.jerk[i], p1.jerk[i]), (0.0, 0.0));
                }
            }
            // outside [0, T] the motion rests at its ends
            let (before, after) = (at(&tr, -1.0), at(&tr, tt + 1.0));
            assert_eq!(before.q, p0.q);
            assert_eq!(after.q, p1.q);
            assert!(after.qd.iter().chain(after.qdd.iter()).all(|v| *v == 0.0));
        }
    }
}

#[test]
fn profile_peaks_are_exact() {
    for p in PolynomialProfile::ALL {
        assert_eq!(p.eval(0.5)[1], p.peak_velocity(), "{p:?}");
        let a = p.eval(p.peak_acceleration_tau())[2];
        assert!((a - p.peak_acceleration()).abs() < 1e-13, "{p:?}: {a}");
        let sampled = (0..=100_000)
            .map(|k| p.eval(k as f64 / 1e5)[2].abs())
            .fold(0.0, f64::max);
        assert!(sampled <= p.peak_acceleration() + 1e-12);
        assert!(sampled > p.peak_acceleration() - 1e-6);
    }
}

/// Relative error of a central difference `(f(t+h) - f(t-h)) / 2h` against `d`.
fn check_fd(tr: &dyn JointTrajectory, t: f64, h: f64, scale: &[f64; 3], what: &str) {
    let (pm, p, pp) = (at(tr, t - h), at(tr, t), at(tr, t + h));
    for i in 0..tr.dof() {
        let pairs = [
            (pp.q[i], pm.q[i], p.qd[i], scale[0]),
            (pp.qd[i], pm.qd[i], p.qdd[i], scale[1]),
            (pp.qdd[i], pm.qdd[i], p.jerk[i], scale[2]),
        ];
        for (k, (a, b, d, s)) in pairs.iter().enumerate() {
            let fd = (a - b) / (2.0 * h);
            assert!(
                (fd - d).abs() <= 1e-6 * s.max(1e-300),
                "{what}: derivative {k} of joint {i} at t = {t}: fd {fd} vs {d} (scale {s})"
            );
        }
    }
}

#[test]
fn derivatives_match_central_differences() {
    let mut r = rng(11);
    for p in PolynomialProfile::ALL {
        for _ in 0..30 {
            let (a, b) = (random_q(&mut r, 4), random_q(&mut r, 4));
            let tt = r.random_range(0.2..3.0);
            let tr = PolynomialTrajectory::new(p, &a, &b, tt).unwrap();
            let dq = a
                .iter()
                .zip(&b)
                .map(|(x, y)| (y - x).abs())
                .fold(0.0, f64::max);
            let scale = [dq / tt * 3.0, dq / tt.powi(2) * 8.0, dq / tt.powi(3) * 60.0];
            let t = r.random_range(0.01..0.99) * tt;
            check_fd(&tr, t, 1e-6 * tt, &scale, p.name());
        }
    }
    // via-point paths, away from the knots
    for _ in 0..30 {
        let pts: Vec<Vec<f64>> = (0..4).map(|_| random_q(&mut r, 3)).collect();
        let h: Vec<f64> = (0..3).map(|_| r.random_range(0.3..2.0)).collect();
        let path = ViaPointPath::new(&pts, &h).unwrap();
        let seg = r.random_range(0..3);
        let t = path.knot_times()[seg] + r.random_range(0.05..0.95) * h[seg];
        check_fd(&path, t, 1e-7, &[20.0, 100.0, 1e3], "via");
    }
    // LSPB, inside its phases (jerk 0 there)
    for _ in 0..30 {
        let (a, b) = (random_q(&mut r, 3), random_q(&mut r, 3));
        let v: Vec<f64> = (0..3).map(|_| r.random_range(0.5..3.0)).collect();
        let acc: Vec<f64> = (0..3).map(|_| r.random_range(0.5..5.0)).collect();
        let tr = LspbTrajectory::fastest(&a, &b, &v, &acc).unwrap();
        let (tt, beta) = (tr.duration(), tr.blend_fraction());
        // the middle of each phase (the cruise phase is empty when beta = 1/2)
        let cruise = if beta < 0.45 { 0.5 } else { 0.5 * beta };
        for tau in [0.5 * beta, cruise, 1.0 - 0.5 * beta] {
            check_fd(&tr, tau * tt, 1e-7 * tt, &[3.0, 5.0, 1.0], "lspb");
        }
    }
}

#[test]
fn the_reports_trajectory_has_100001_samples_1e5_apart() {
    let tr =
        PolynomialTrajectory::new(PolynomialProfile::Septic4567, &[0.0; 4], &Q_END, 1.0).unwrap();
    let s = sample(&tr, 100_001).unwrap();
    assert_eq!(s.len(), 100_001);
    let t = s.times();
    for k in 0..t.len() {
        assert_eq!(t[k], k as f64 * 1.0 / 100_000.0, "t_{k}");
        if k > 0 {
            assert!((t[k] - t[k - 1] - 1e-5).abs() < 1e-15, "dt at {k}");
        }
    }
    assert_eq!((t[0], t[50_000], t[100_000]), (0.0, 0.5, 1.0));
    for (i, d) in Q_END.iter().enumerate() {
        assert_eq!(s.q(i)[50_000], 0.5 * d, "joint {i} at t = 0.5");
        assert_eq!(s.q(i)[100_000], *d);
        assert_eq!((s.qd(i)[0], s.qdd(i)[0], s.jerk(i)[0]), (0.0, 0.0, 0.0));
        assert_eq!(s.qd(i)[100_000], 0.0);
        assert_eq!(s.qd(i)[50_000], 35.0 / 16.0 * d);
    }
    // sample_into reuses the buffers and gives the same samples
    let mut again = SampledTrajectory::zeros(4, 100_001);
    sample_into(&tr, &mut again).unwrap();
    assert_eq!(again, s);
    assert!(matches!(sample(&tr, 1), Err(Error::InvalidArgument(_))));
    let mut wrong = SampledTrajectory::zeros(3, 10);
    assert!(sample_into(&tr, &mut wrong).is_err());
}

#[test]
fn invalid_durations_and_sizes_are_errors() {
    for tt in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e =
            PolynomialTrajectory::new(PolynomialProfile::Cubic, &[0.0], &[1.0], tt).unwrap_err();
        assert!(
            e.to_string().contains("duration must be finite and > 0"),
            "{e}"
        );
    }
    assert!(PolynomialTrajectory::new(PolynomialProfile::Cubic, &[0.0], &[1.0, 2.0], 1.0).is_err());
    assert!(matches!(
        PolynomialTrajectory::new(PolynomialProfile::Cubic, &[f64::NAN], &[1.0], 1.0),
        Err(Error::NotFinite { .. })
    ));
}

#[test]
fn sampled_trajectories_interpolate_between_and_hit_their_samples() {
    let tr =
        PolynomialTrajectory::new(PolynomialProfile::Quintic345, &[0.0; 4], &Q_END, 1.0).unwrap();
    let s = sample(&tr, 1001).unwrap();
    let mut p = TrajectoryPoint::zeros(4);
    let mut want = TrajectoryPoint::zeros(4);
    for k in [0, 1, 500, 999, 1000] {
        s.eval(s.times()[k], &mut p);
        s.point(k, &mut want);
        assert_eq!(p, want, "sample {k}");
    }
    let mut r = rng(3);
    for _ in 0..100 {
        let t = r.random_range(0.0..1.0);
        s.eval(t, &mut p);
        tr.eval(t, &mut want);
        for i in 0..4 {
            // Hermite on q: O(dt^4); linear on the rates: O(dt^2)
            assert!((p.q[i] - want.q[i]).abs() < 1e-10, "q at {t}");
            assert!((p.qd[i] - want.qd[i]).abs() < 1e-5, "qd at {t}");
            assert!((p.qdd[i] - want.qdd[i]).abs() < 1e-4, "qdd at {t}");
        }
    }
    assert_eq!(s.duration(), 1.0);
}

#[test]
fn via_point_paths_pass_through_their_points_with_continuous_velocity() {
    let mut r = rng(5);
    for _ in 0..30 {
        let m = r.random_range(1..6);
        let pts: Vec<Vec<f64>> = (0..=m).map(|_| random_q(&mut r, 3)).collect();
        let h: Vec<f64> = (0..m).map(|_| r.random_range(0.2..2.0)).collect();
        let path = ViaPointPath::new(&pts, &h).unwrap();
        let knots = path.knot_times().to_vec();
        for (k, tk) in knots.iter().enumerate() {
            let p = at(&path, *tk);
            for i in 0..3 {
                assert!((p.q[i] - pts[k][i]).abs() < 1e-12, "point {k}");
            }
            if k == 0 || k == m {
                assert!(p.qd.iter().all(|v| v.abs() < 1e-12), "rest at the ends");
                continue;
            }
            let eps = 1e-9;
            let (left, right) = (at(&path, tk - eps), at(&path, tk + eps));
            for i in 0..3 {
                assert!((left.q[i] - right.q[i]).abs() < 1e-7);
                assert!(
                    (left.qd[i] - right.qd[i]).abs() < 1e-6,
                    "qd jumps at via {k}"
                );
                assert!((p.qd[i] - path.knot_velocity(k)[i]).abs() < 1e-12);
                // the heuristic: 0 where the direction changes, else the average slope
                let d0 = (pts[k][i] - pts[k - 1][i]) / h[k - 1];
                let d1 = (pts[k + 1][i] - pts[k][i]) / h[k];
                let want = if d0 * d1 > 0.0 { 0.5 * (d0 + d1) } else { 0.0 };
                assert_eq!(path.knot_velocity(k)[i], want);
            }
        }
    }
    assert!(ViaPointPath::new(&[vec![0.0]], &[]).is_err());
    assert!(ViaPointPath::new(&[vec![0.0], vec![1.0]], &[0.0]).is_err());
    assert!(ViaPointPath::new(&[vec![0.0], vec![1.0, 2.0]], &[1.0]).is_err());
}

#[test]
fn lspb_peaks_equal_the_limits() {
    let mut r = rng(9);
    for _ in 0..50 {
        let (a, b) = (random_q(&mut r, 4), random_q(&mut r, 4));
        let v: Vec<f64> = (0..4).map(|_| r.random_range(0.2..3.0)).collect();
        let acc: Vec<f64> = (0..4).map(|_| r.random_range(0.2..5.0)).collect();
        let tr = LspbTrajectory::fastest(&a, &b, &v, &acc).unwrap();
        assert_eq!(tr.duration(), lspb_min_duration(&a, &b, &v, &acc).unwrap());
        let s = sample(&tr, 20_001).unwrap();
        let peaks = s.peaks();
        let h: Vec<f64> = a.iter().zip(&b).map(|(x, y)| (y - x).abs()).collect();
        let iv = (0..4)
            .max_by(|&i, &j| (h[i] / v[i]).total_cmp(&(h[j] / v[j])))
            .unwrap();
        let ia = (0..4)
            .max_by(|&i, &j| (h[i] / acc[i]).total_cmp(&(h[j] / acc[j])))
            .unwrap();
        for i in 0..4 {
            assert!(peaks.velocity[i] <= v[i] * (1.0 + 1e-12));
            assert!(peaks.acceleration[i] <= acc[i] * (1.0 + 1e-12));
        }
        assert!((peaks.acceleration[ia] - acc[ia]).abs() < 1e-9 * acc[ia]);
        if tr.blend_fraction() < 0.5 {
            assert!(
                (peaks.velocity[iv] - v[iv]).abs() < 1e-9 * v[iv],
                "cruise at the limit"
            );
        }
        let end = at(&tr, tr.duration());
        for i in 0..4 {
            assert!((end.q[i] - b[i]).abs() < 1e-12);
        }
        // a fixed, longer duration: the acceleration-binding joint blends at its limit
        let slow = LspbTrajectory::new(&a, &b, 1.5 * tr.duration(), &v, &acc).unwrap();
        let p = at(&slow, 0.0);
        assert!((p.qdd[ia].abs() - acc[ia]).abs() < 1e-9 * acc[ia]);
        // too short: an error that gives the shortest duration
        let e = LspbTrajectory::new(&a, &b, 0.9 * tr.duration(), &v, &acc).unwrap_err();
        assert!(
            e.to_string()
                .contains("the shortest duration they allow is"),
            "{e}"
        );
    }
    for bad in [0.0, -1.0, f64::NAN] {
        assert!(LspbTrajectory::new(&[0.0], &[1.0], 2.0, &[bad], &[1.0]).is_err());
        assert!(LspbTrajectory::new(&[0.0], &[1.0], 2.0, &[1.0], &[bad]).is_err());
    }
    // single joint, textbook numbers: T = h/v + v/a = 2 + 0.5
    let tr = LspbTrajectory::fastest(&[0.0], &[2.0], &[1.0], &[2.0]).unwrap();
    assert_eq!((tr.duration(), tr.blend_fraction()), (2.5, 0.2));
}

#[test]
fn time_scaling_meets_the_binding_limit_exactly() {
    let mut r = rng(13);
    for p in PolynomialProfile::ALL {
        for _ in 0..40 {
            let (a, b) = (random_q(&mut r, 4), random_q(&mut r, 4));
            let v: Vec<f64> = (0..4).map(|_| r.random_range(0.2..3.0)).collect();
            let acc: Vec<f64> = (0..4).map(|_| r.random_range(0.2..8.0)).collect();
            let tt = polynomial_min_duration(p, &a, &b, &v, &acc).unwrap();
            let tr = PolynomialTrajectory::new(p, &a, &b, tt).unwrap();
            let pv = at(&tr, 0.5 * tt);
            let pa = at(&tr, p.peak_acceleration_tau() * tt);
            // 2001 samples include tau = 1/2 (the speed peak) and tau = 0
            let peaks = sample(&tr, 2001).unwrap().peaks();
            let mut binding = 0;
            for i in 0..4 {
                let (rv, ra) = (pv.qd[i].abs() / v[i], pa.qdd[i].abs() / acc[i]);
                assert!(
                    rv <= 1.0 + 1e-12 && ra <= 1.0 + 1e-12,
                    "{p:?} joint {i}: {rv} {ra}"
                );
                if (rv - 1.0).abs() < 1e-9 {
                    binding += 1;
                    assert!(
                        (peaks.velocity[i] / v[i] - 1.0).abs() < 1e-9,
                        "sampled speed peak"
                    );
                }
                if (ra - 1.0).abs() < 1e-9 {
                    binding += 1;
                    if p == PolynomialProfile::Cubic {
                        assert!((peaks.acceleration[i] / acc[i] - 1.0).abs() < 1e-9);
                    }
                }
                // the samples never exceed the limits
                assert!(peaks.velocity[i] <= v[i] * (1.0 + 1e-12));
                assert!(peaks.acceleration[i] <= acc[i] * (1.0 + 1e-12));
            }
            assert!(binding >= 1, "{p:?}: no joint meets its limit");
        }
    }
    // unlimited joints are skipped; nothing to bound is an error
    let inf = f64::INFINITY;
    let t = polynomial_min_duration(
        PolynomialProfile::Cubic,
        &[0.0, 0.0],
        &[1.0, 1.0],
        &[inf, 2.0],
        &[inf, inf],
    )
    .unwrap();
    assert_eq!(t, 0.75);
    assert!(
        polynomial_min_duration(PolynomialProfile::Cubic, &[0.0], &[1.0], &[inf], &[inf]).is_err()
    );
    assert!(
        polynomial_min_duration(PolynomialProfile::Cubic, &[0.0], &[0.0], &[1.0], &[1.0]).is_err()
    );
}

/// The SCARA without its task space: the numeric solver on full poses.
fn scara_without_task_space() -> Model {
    let mut parts = scara().parts().clone();
    parts.task = None;
    Model::from_parts(parts).unwrap()
}

#[test]
fn cartesian_lines_stay_on_the_line() {
    let a = [0.5, 30f64.to_radians(), 60f64.to_radians(), 0.0];
    let b = [0.7, 50f64.to_radians(), 40f64.to_radians(), 0.05];
    for (model, samples) in [(scara(), 2001), (scara_without_task_space(), 201)] {
        let mut data = Data::new(&model);
        let p0 = fk(&model, &mut data, &a).translation;
        let p1 = fk(&model, &mut data, &b).translation;
        let r0 = fk(&model, &mut data, &a).rotation;
        let path = cartesian_line(
            &model,
            &a,
            &b,
            PolynomialProfile::Septic4567,
            1.0,
            samples,
            &IkOptions::default(),
        )
        .unwrap();
        let mut p = TrajectoryPoint::zeros(4);
        for k in 0..path.len() {
            path.point(k, &mut p);
            let t = fk(&model, &mut data, p.q.as_slice());
            let s = PolynomialProfile::Septic4567.eval(path.times()[k])[0];
            let want = p0 + (p1 - p0) * s;
            assert!(
                (t.translation - want).norm() < 1e-9,
                "sample {k}: {}",
                (t.translation - want).norm()
            );
            // the orientation turns about the revolute axis (-y) only
            let rel = r0.transpose() * t.rotation;
            assert!((rel[(1, 1)] - 1.0).abs() < 1e-9, "sample {k}");
        }
        for i in 0..4 {
            assert!((path.q(i)[path.len() - 1] - b[i]).abs() < 1e-9);
            assert_eq!(path.qd(i)[0], 0.0);
        }
        // qd (from the Jacobian) agrees with the central difference of q
        let dt = path.times()[1];
        for k in [path.len() / 4, path.len() / 2, 3 * path.len() / 4] {
            for i in 0..4 {
                let fd = (path.q(i)[k + 1] - path.q(i)[k - 1]) / (2.0 * dt);
                assert!(
                    (fd - path.qd(i)[k]).abs() < 1e-3 * path.qd(i)[k].abs().max(1e-3),
                    "qd {i} at {k}"
                );
                let fd = (path.qd(i)[k + 1] - path.qd(i)[k - 1]) / (2.0 * dt);
                assert!(
                    (fd - path.qdd(i)[k]).abs() < 1e-2 * path.qdd(i)[k].abs().max(1e-2),
                    "qdd {i} at {k}"
                );
            }
        }
    }
    // the task coordinates move linearly too
    let model = scara();
    let mut data = Data::new(&model);
    let path = cartesian_line(
        &model,
        &a,
        &b,
        PolynomialProfile::Cubic,
        2.0,
        11,
        &IkOptions::default(),
    )
    .unwrap();
    let x0 = task_coordinates(&model, &mut data, &a).unwrap().clone();
    let x1 = task_coordinates(&model, &mut data, &b).unwrap().clone();
    let mut p = TrajectoryPoint::zeros(4);
    path.point(5, &mut p);
    let x = task_coordinates(&model, &mut data, p.q.as_slice()).unwrap();
    for c in 0..4 {
        assert!((x[c] - 0.5 * (x0[c] + x1[c])).abs() < 1e-9);
    }
}

#[test]
fn an_unreachable_cartesian_sample_names_its_time_and_pose() {
    // phi from -80 to 80 deg at x = 400 cos(150 deg): at phi = 0 the elbow cannot reach
    let d = f64::to_radians;
    let a = [0.5, d(150.0), d(130.0), 0.0];
    let b = [0.5, d(150.0), d(-70.0), 0.0];
    let e = cartesian_line(
        &scara(),
        &a,
        &b,
        PolynomialProfile::Quintic345,
        1.0,
        101,
        &IkOptions::default(),
    )
    .unwrap_err();
    let Error::UnreachablePathSample {
        sample,
        time,
        ref pose,
        ..
    } = e
    else {
        panic!("expected an unreachable sample, got {e}");
    };
    assert!(sample > 0 && sample < 50, "{sample}");
    assert_eq!(time, sample as f64 / 100.0);
    let msg = e.to_string();
    assert!(msg.contains(&format!("t = {time} s")), "{msg}");
    assert!(pose.contains("phi = ") && pose.contains("x = "), "{msg}");
    assert!(msg.contains("out of reach"), "{msg}");
}

fn report_samples(n: usize) -> SampledTrajectory {
    let tr =
        PolynomialTrajectory::new(PolynomialProfile::Septic4567, &[0.0; 4], &Q_END, 1.0).unwrap();
    sample(&tr, n).unwrap()
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("kinodyn-traj-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

#[test]
fn csv_round_trip_is_bit_for_bit() {
    let m = scara();
    let mut r = rng(17);
    // random values of every magnitude, negative zeros included
    let n = 50;
    let t: Vec<f64> = (0..n)
        .map(|k| k as f64 * 0.1 + r.random_range(0.0..0.01))
        .collect();
    let col = |r: &mut rand_chacha::ChaCha8Rng| -> Vec<f64> {
        (0..4 * n)
            .map(|k| match k % 5 {
                0 => -0.0,
                1 => r.random_range(-1.0..1.0) * 10f64.powi(r.random_range(-300..300)),
                _ => r.random_range(-5.0..5.0),
            })
            .collect()
    };
    let s =
        SampledTrajectory::from_columns(4, t, col(&mut r), col(&mut r), col(&mut r), col(&mut r))
            .unwrap();
    let path = tmp("round.csv");
    let _ = std::fs::remove_file(&path);
    write_trajectory_csv(&s, &m, &path, false).unwrap();
    let back = read_trajectory_csv(&path, &m).unwrap();
    for i in 0..4 {
        for (x, y) in [
            (s.q(i), back.q(i)),
            (s.qd(i), back.qd(i)),
            (s.qdd(i), back.qdd(i)),
            (s.jerk(i), back.jerk(i)),
        ] {
            assert!(x.iter().zip(y).all(|(a, b)| a.to_bits() == b.to_bits()));
        }
    }
    assert_eq!(back.times(), s.times());
    // never overwritten unless asked
    let e = write_trajectory_csv(&s, &m, &path, false).unwrap_err();
    assert!(
        matches!(&e, Error::Io { cause, .. } if cause.kind() == std::io::ErrorKind::AlreadyExists),
        "{e}"
    );
    write_trajectory_csv(&report_samples(11), &m, &path, true).unwrap();
    assert_eq!(read_trajectory_csv(&path, &m).unwrap(), report_samples(11));
    // the report's 100001 rows
    let big = report_samples(100_001);
    write_trajectory_csv(&big, &m, &path, true).unwrap();
    assert_eq!(read_trajectory_csv(&path, &m).unwrap(), big);
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(text.lines().count(), 100_002);
    assert_eq!(text.lines().next().unwrap(), trajectory_csv_header(&m));
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn csv_header_names_columns_and_units() {
    let h = trajectory_csv_header(&scara());
    assert!(h.starts_with(
        "t [s],q1 b1 [m],q2 theta2 [rad],q3 theta3 [rad],q4 b4 [m],qd1 b1 [m/s],qd2 theta2 [rad/s]"
    ));
    assert!(h.contains("qdd2 theta2 [rad/s^2]") && h.ends_with("jerk4 b4 [m/s^3]"));
}

fn csv_err(text: &str) -> String {
    parse_trajectory_csv(text, "traj.csv", &scara())
        .unwrap_err()
        .to_string()
}

#[test]
fn csv_errors_say_what_and_where() {
    let m = scara();
    let good = {
        let mut out = Vec::new();
        kinodyn::io::trajectory_csv::write_trajectory_csv_to(&report_samples(3), &m, &mut out, "x")
            .unwrap();
        String::from_utf8(out).unwrap()
    };
    let lines: Vec<&str> = good.lines().collect();
    let with = |k: usize, line: &str| {
        let mut l = lines.clone();
        l[k] = line;
        l.join("\n")
    };
    // jerk columns are optional; q/qd/qdd are not
    let no_jerk: String = good
        .lines()
        .map(|l| l.split(',').take(13).collect::<Vec<_>>().join(","))
        .collect::<Vec<_>>()
        .join("\n");
    let s = parse_trajectory_csv(&no_jerk, "traj.csv", &m).unwrap();
    assert!(s.jerk(0).iter().all(|v| *v == 0.0));
    let no_qdd: String = good
        .lines()
        .map(|l| l.split(',').take(11).collect::<Vec<_>>().join(","))
        .collect::<Vec<_>>()
        .join("\n");
    assert_eq!(
        csv_err(&no_qdd),
        "traj.csv:1: missing columns: `qdd3 theta3 [rad/s^2]`, `qdd4 b4 [m/s^2]`"
    );
    let row = lines[2];
    let short = row.rsplit_once(',').unwrap().0;
    assert_eq!(
        csv_err(&with(2, short)),
        "traj.csv:3: 16 cells, but the header (line 1) has 17 columns"
    );
    let bad = {
        let mut cells: Vec<&str> = row.split(',').collect();
        cells[2] = "abc";
        cells.join(",")
    };
    assert_eq!(
        csv_err(&with(2, &bad)),
        "traj.csv:3: column 3 (`q2 theta2 [rad]`): `abc` is not a number"
    );
    for nonfinite in ["NaN", "inf", "-inf"] {
        let mut cells: Vec<&str> = row.split(',').collect();
        cells[5] = nonfinite;
        let e = csv_err(&with(2, &cells.join(",")));
        assert!(
            e.starts_with("traj.csv:3: column 6 (`qd1 b1 [m/s]`): "),
            "{e}"
        );
        assert!(
            e.ends_with("is not finite (NaN and infinity are not allowed)"),
            "{e}"
        );
    }
    let repeat = lines[3].replacen(
        lines[3].split(',').next().unwrap(),
        lines[2].split(',').next().unwrap(),
        1,
    );
    assert_eq!(
        csv_err(&with(3, &repeat)),
        "traj.csv:4: time 0.5 s repeats the time of line 3; times must increase"
    );
    let back = lines[3].replacen("1.0", "0.25", 1);
    assert_eq!(
        csv_err(&with(3, &back)),
        "traj.csv:4: time 0.25 s is earlier than 0.5 s on line 3; times must increase"
    );
    assert_eq!(
        csv_err(&lines[..2].join("\n")),
        "traj.csv: only 1 data row (line 2); a trajectory or time series needs at least 2"
    );
    assert!(csv_err("").contains("the file is empty"));
    let header = |h: &str| csv_err(&with(0, h));
    assert!(
        header(&lines[0].replacen("t [s]", "time [s]", 1))
            .contains("the first column must be the time `t [s]`")
    );
    assert!(header(&lines[0].replacen("t [s]", "t [ms]", 1)).contains("time must be in s"));
    assert_eq!(
        header(&lines[0].replacen("q2 theta2 [rad]", "q2 theta2 [deg]", 1)),
        "traj.csv:1: column 3 (`q2 theta2 [deg]`): the unit must be rad (the file is SI), found [deg]"
    );
    assert!(
        header(&lines[0].replacen("q2 theta2", "q2 elbow", 1))
            .contains("joint 2 of `scara` is `theta2`, not `elbow`")
    );
    assert!(
        header(&lines[0].replacen("q2 theta2", "q5 theta2", 1))
            .contains("is not a trajectory column")
    );
    assert!(
        header(&lines[0].replacen("q2 theta2 [rad]", "q1 [m]", 1)).contains("repeats column 2")
    );
    // comments and blank lines are skipped; a missing file is an Io error
    let commented = format!("# made by hand\n\n{good}");
    assert_eq!(
        parse_trajectory_csv(&commented, "x", &m).unwrap(),
        report_samples(3)
    );
    assert!(matches!(
        read_trajectory_csv(std::path::Path::new("/nonexistent/t.csv"), &m),
        Err(Error::Io { .. })
    ));
}

#[test]
fn time_series_files_for_torque_inputs() {
    let text = "t [s],tau1 [N],tau2 [N m]\n0,1,2\n0.5,3,4\n1.0,5,6\n";
    let ts = parse_time_series_csv(text, "tau.csv", 2).unwrap();
    assert_eq!((ts.len(), ts.columns()), (3, 2));
    assert_eq!(ts.names(), ["tau1 [N]", "tau2 [N m]"]);
    assert_eq!(ts.column(1), [2.0, 4.0, 6.0]);
    let mut v = [0.0; 2];
    ts.value_at(0.25, &mut v);
    assert_eq!(v, [2.0, 3.0]);
    ts.value_at(-1.0, &mut v);
    assert_eq!(v, [1.0, 2.0]);
    ts.value_at(9.0, &mut v);
    assert_eq!(v, [5.0, 6.0]);
    let e = parse_time_series_csv(text, "tau.csv", 4)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "tau.csv:1: expected `t [s]` and 4 value columns, found 2: t [s],tau1 [N],tau2 [N m]"
    );
    let e = parse_time_series_csv("t,a\n0,1\n0,2\n", "tau.csv", 1)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "tau.csv:3: time 0 s repeats the time of line 2; times must increase"
    );
    let e = parse_time_series_csv("t,a\n0,1\n1,x\n", "tau.csv", 1)
        .unwrap_err()
        .to_string();
    assert_eq!(e, "tau.csv:3: column 2 (`a`): `x` is not a number");
    let e = parse_time_series_csv("t,a\n0,1\n1,2,3\n", "tau.csv", 1)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "tau.csv:3: 3 cells, but the header (line 1) has 2 columns"
    );
    let path = tmp("tau.csv");
    std::fs::write(&path, text).unwrap();
    assert_eq!(read_time_series_csv(&path, 2).unwrap(), ts);
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn joint_rates_parse_with_their_units() {
    let m = scara();
    let a = kinodyn::io::parse_joint_rates("2m/s^2,180deg/s^2,1rad/s^2,500mm/s^2", &m, 2).unwrap();
    assert_eq!(a.as_slice(), &[2.0, std::f64::consts::PI, 1.0, 0.5]);
    let v = kinodyn::io::parse_joint_rates("inf,90deg/s,60rpm,0.5", &m, 1).unwrap();
    assert_eq!(
        v.as_slice(),
        &[
            f64::INFINITY,
            std::f64::consts::FRAC_PI_2,
            std::f64::consts::TAU,
            0.5
        ]
    );
    let e = kinodyn::io::parse_joint_rates("1m/s,1,1,1", &m, 2)
        .unwrap_err()
        .to_string();
    assert!(e.contains("joint 1 (b1)"), "{e}");
    assert!(kinodyn::io::parse_joint_rates("1,1,1", &m, 1).is_err());
}

#[test]
fn csv_empty_cells_and_header_only_files_are_named() {
    let m = scara();
    let header = kinodyn::io::trajectory_csv::trajectory_csv_header(&m);
    assert_eq!(
        csv_err(&format!("{header}\n")),
        "traj.csv: only a header line (line 1), no data rows; a trajectory or time series needs at least 2"
    );
    let row = vec!["0"; 17].join(",");
    let empty: Vec<&str> = (0..17).map(|c| if c == 2 { "" } else { "1" }).collect();
    assert_eq!(
        csv_err(&format!("{header}\n{row}\n{}\n", empty.join(","))),
        "traj.csv:3: column 3 (`q2 theta2 [rad]`): the cell is empty (every cell needs a number)"
    );
}
