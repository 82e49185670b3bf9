//! Cartesian straight-line paths, solved by inverse kinematics sample by sample.
//!
//! The tool moves from its pose at `q_start` to its pose at `q_end` along a
//! straight line, timed by a polynomial profile `s(tau)`:
//!
//! - **task space** (models whose task space has one coordinate per joint,
//!   such as the SCARA's `(phi, x, y, z)`): the task coordinates are
//!   interpolated linearly, `x(s) = x_0 + s dx` (angle differences wrapped to
//!   `(-pi, pi]`); for the SCARA this is the straight line of the tool point
//!   and the slerp of its rotation, which turns about the fixed revolute axis;
//! - **pose** (any other model): `p(s) = p_0 + s dp` and
//!   `R(s) = R_0 exp(s [r])` with `r = log(R_0^T R_1)` (slerp).
//!
//! Each sample is solved by [`crate::kinematics::ik::solve`]: the closed form
//! where the model has one, choosing the branch nearest the previous sample,
//! else the numeric solver seeded with the previous sample. The first sample
//! is `q_start` itself. Joint rates come from the Jacobian relation, not from
//! finite differences of the samples: `qd = J^+ xd` and
//! `qdd = J^+ (xdd - Jdot qd)` with `J^+` the SVD pseudo-inverse (the inverse
//! where `J` is square and regular), the task Jacobian (or the 6 x n
//! geometric one in world axes at the tool point), and `Jdot qd` the
//! directional derivative of `J` along `qd`, by a central difference of `J`
//! with a joint step of `1e-6` (m or rad) along `qd`. The jerk is the central
//! finite difference of the sampled `qdd` (one-sided at the ends).
//!
//! Source: B. Siciliano, L. Sciavicco, L. Villani, G. Oriolo, *Robotics:
//! Modelling, Planning and Control*, ch. 4 (operational-space trajectories)
//! and ch. 3 (differential kinematics, `qd = J^-1 v`, `qdd = J^-1 (a - Jdot qd)`).

use super::polynomial::PolynomialProfile;
use super::sampled::SampledTrajectory;
use super::{TrajectoryPoint, check_duration};
use crate::data::Data;
use crate::error::{Error, Result};
use crate::kinematics::ik::{IkMethod, IkOptions, IkTarget, joint_distance, solve};
use crate::kinematics::{ReferenceFrame, fk, task_coordinates, task_jacobian, tool_jacobian};
use crate::math::{DMat, DVec, Vec3, wrap_angle};
use crate::model::{JointKind, Model};
use crate::spatial::{AngleAxis, Rpy, Se3, rotation_about};
use std::f64::consts::TAU;

/// What is interpolated along the line.
enum Line {
    /// Task coordinates `x0 + s dx`.
    Task { x0: DVec, dx: DVec },
    /// Pose: position `p0 + s dp`, rotation `R0 exp(s [r])`.
    Pose { t0: Se3, dp: Vec3, r: Vec3 },
}

impl Line {
    fn target(&self, model: &Model, s: f64) -> IkTarget {
        match self {
            Line::Task { x0, dx } => {
                let mut x = x0 + dx * s;
                if let Some(ts) = model.task_space() {
                    for k in 0..x.len() {
                        if ts.is_angle(k) {
                            x[k] = wrap_angle(x[k]);
                        }
                    }
                }
                IkTarget::Task(x)
            }
            Line::Pose { t0, dp, r } => IkTarget::Pose(pose_at(t0, dp, r, s)),
        }
    }

    /// The rate of the interpolated quantity per unit `s`: `dx`, or `[dp; R0 r]`.
    fn direction(&self) -> DVec {
        match self {
            Line::Task { dx, .. } => dx.clone(),
            Line::Pose { t0, dp, r } => {
                let w = t0.rotation * r;
                DVec::from_column_slice(&[dp.x, dp.y, dp.z, w.x, w.y, w.z])
            }
        }
    }
}

fn pose_at(t0: &Se3, dp: &Vec3, r: &Vec3, s: f64) -> Se3 {
    let angle = r.norm();
    let rot = if angle == 0.0 {
        t0.rotation
    } else {
        t0.rotation * rotation_about(&(r / angle), s * angle)
    };
    Se3::new(rot, t0.translation + dp * s)
}

/// The Jacobian the line is differentiated with: the task Jacobian, or the
/// 6 x n geometric one (world axes, tool point).
fn jacobian(model: &Model, data: &mut Data, q: &[f64], task: bool) -> Result<DMat> {
    Ok(if task {
        task_jacobian(model, data, q)?.clone()
    } else {
        tool_jacobian(model, data, q, ReferenceFrame::World).clone()
    })
}

/// The straight-line Cartesian path from the tool pose at `q_start` to the
/// one at `q_end` in `duration` s with `profile`, solved by inverse
/// kinematics at `samples` evenly spaced times `t_k = k T / (N - 1)`; see the
/// module docs for the interpolation, the IK seeding and how qd, qdd and
/// jerk are obtained.
///
/// `ik` sets the solver's tolerance, limits handling and method (its
/// `initial` and `restarts` are overridden per sample: the previous solution,
/// no restarts).
///
/// Errors: [`Error::UnreachablePathSample`] at the first sample inverse
/// kinematics cannot reach (out of reach, outside the joint limits, not
/// converged), naming its time and pose; [`Error::InvalidArgument`] for
/// `samples < 2` or a duration not > 0; the errors of [`Model::check_q`].
///
/// ```
/// use kinodyn::trajectory::{cartesian_line, PolynomialProfile};
/// use kinodyn::kinematics::ik::IkOptions;
/// let m = kinodyn::library::scara();
/// let (a, b) = ([0.5, 0.6, 0.9, 0.0], [0.8, 0.9, 0.7, 0.05]);
/// let path = cartesian_line(&m, &a, &b, PolynomialProfile::Quintic345, 1.0, 11, &IkOptions::default())?;
/// assert_eq!(path.len(), 11);
/// assert!((path.q(0)[10] - b[0]).abs() < 1e-9);
/// # Ok::<(), kinodyn::Error>(())
/// ```
pub fn cartesian_line(
    model: &Model,
    q_start: &[f64],
    q_end: &[f64],
    profile: PolynomialProfile,
    duration: f64,
    samples: usize,
    ik: &IkOptions,
) -> Result<SampledTrajectory> {
    model.check_q(q_start)?;
    model.check_q(q_end)?;
    check_duration(duration)?;
    if samples < 2 {
        return Err(Error::InvalidArgument(format!(
            "a trajectory needs at least 2 samples (its start and end), got {samples}"
        )));
    }
    let n = model.dof();
    let mut data = Data::new(model);
    let task = model.task_space().is_some_and(|t| t.len() == n);
    let line = if task {
        let x0 = task_coordinates(model, &mut data, q_start)?.clone();
        let x1 = task_coordinates(model, &mut data, q_end)?.clone();
        let mut dx = &x1 - &x0;
        if let Some(ts) = model.task_space() {
            for k in 0..dx.len() {
                if ts.is_angle(k) {
                    dx[k] = wrap_angle(dx[k]);
                }
            }
        }
        Line::Task { x0, dx }
    } else {
        let t0 = *fk(model, &mut data, q_start);
        let t1 = *fk(model, &mut data, q_end);
        let r =
            AngleAxis::from_rotation(&(t0.rotation.transpose() * t1.rotation)).rotation_vector();
        Line::Pose {
            dp: t1.translation - t0.translation,
            t0,
            r,
        }
    };
    let dir = line.direction();
    let q_lin = |s: f64| -> DVec {
        DVec::from_iterator(n, q_start.iter().zip(q_end).map(|(a, b)| a + s * (b - a)))
    };

    let mut out = SampledTrajectory::zeros(n, samples);
    let mut p = TrajectoryPoint::zeros(n);
    let mut prev = DVec::from_column_slice(q_start);
    let last = (samples - 1) as f64;
    let mut options = ik.clone();
    options.restarts = 0;
    for k in 0..samples {
        let t = if k == samples - 1 {
            duration
        } else {
            k as f64 * duration / last
        };
        let [s, ds, dds, _] = profile.eval(t / duration);
        let q = if k == 0 {
            prev.clone()
        } else {
            let target = line.target(model, s);
            options.initial = Some(prev.clone());
            let sols = solve(model, &target, IkMethod::Auto, &options)
                .map_err(|cause| unreachable(model, &line, k, t, s, cause))?;
            let guide = q_lin(s);
            let mut best = None;
            let mut best_d = f64::INFINITY;
            for sol in sols {
                let mut q = sol.q;
                unwrap_towards(model, &mut q, &prev, options.respect_limits);
                // nearest the previous sample; the joint-space line breaks ties
                let d = joint_distance(model, &q, &prev) + 1e-9 * joint_distance(model, &q, &guide);
                if d < best_d {
                    best_d = d;
                    best = Some(q);
                }
            }
            match best {
                Some(q) => q,
                None => {
                    return Err(unreachable(
                        model,
                        &line,
                        k,
                        t,
                        s,
                        Error::InvalidArgument("no solution".into()),
                    ));
                }
            }
        };
        // qd = J^+ xd, qdd = J^+ (xdd - Jdot qd)
        let j = jacobian(model, &mut data, q.as_slice(), task)?;
        let svd = j.svd(true, true);
        let xd = &dir * (ds / duration);
        let qd = svd
            .solve(&xd, 1e-12)
            .map_err(|m| Error::InvalidArgument(m.to_string()))?;
        let qd_max = qd.amax();
        let jdot_qd = if qd_max > 0.0 {
            let eps = 1e-6 / qd_max;
            let qp = &q + &qd * eps;
            let qm = &q - &qd * eps;
            let jp = jacobian(model, &mut data, qp.as_slice(), task)?;
            let jm = jacobian(model, &mut data, qm.as_slice(), task)?;
            (jp - jm) * &qd / (2.0 * eps)
        } else {
            DVec::zeros(dir.len())
        };
        let rhs = &dir * (dds / (duration * duration)) - jdot_qd;
        let qdd = svd
            .solve(&rhs, 1e-12)
            .map_err(|m| Error::InvalidArgument(m.to_string()))?;
        p.q.copy_from(&q);
        p.qd.copy_from(&qd);
        p.qdd.copy_from(&qdd);
        p.jerk.fill(0.0);
        out.set_point(k, t, &p);
        prev = q;
    }
    out.jerk_from_differences();
    Ok(out)
}

/// Moves revolute angles of `q` by whole turns towards `prev` where that
/// stays within the limits (or limits are ignored).
fn unwrap_towards(model: &Model, q: &mut DVec, prev: &DVec, respect_limits: bool) {
    for (i, j) in model.joints().iter().enumerate() {
        if j.kind != JointKind::Revolute {
            continue;
        }
        let turns = ((prev[i] - q[i]) / TAU).round();
        if turns != 0.0 {
            let v = q[i] + turns * TAU;
            let ok = !respect_limits || j.limits.position.is_none_or(|(lo, hi)| v >= lo && v <= hi);
            if ok {
                q[i] = v;
            }
        }
    }
}

fn unreachable(
    model: &Model,
    line: &Line,
    sample: usize,
    time: f64,
    s: f64,
    cause: Error,
) -> Error {
    let pose = match line {
        Line::Pose { t0, dp, r } => pose_at(t0, dp, r, s),
        Line::Task { .. } => {
            // the tool pose of the task target is not known without IK; report
            // the task coordinates as the pose
            let IkTarget::Task(x) = line.target(model, s) else {
                return cause;
            };
            let names = model
                .task_space()
                .map(|ts| ts.coords.iter().map(|e| e.name.clone()).collect::<Vec<_>>())
                .unwrap_or_default();
            let text = names
                .iter()
                .zip(x.iter())
                .enumerate()
                .map(|(k, (nm, v))| {
                    let unit = if model.task_space().is_some_and(|ts| ts.is_angle(k)) {
                        "rad"
                    } else {
                        "m"
                    };
                    format!("{nm} = {v:.6} {unit}")
                })
                .collect::<Vec<_>>()
                .join(", ");
            return Error::UnreachablePathSample {
                sample,
                time,
                pose: format!("task coordinates {text}"),
                cause: Box::new(cause),
            };
        }
    };
    let rpy = Rpy::from_rotation(&pose.rotation);
    let p = pose.translation;
    Error::UnreachablePathSample {
        sample,
        time,
        pose: format!(
            "tool at x = {:.6} m, y = {:.6} m, z = {:.6} m, roll = {:.6} rad, pitch = {:.6} rad, yaw = {:.6} rad",
            p.x, p.y, p.z, rpy.roll, rpy.pitch, rpy.yaw
        ),
        cause: Box::new(cause),
    }
}
