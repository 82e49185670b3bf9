//! Closed-form inverse kinematics of the rail-mounted SCARA (P-R-R-P) of the
//! seed report (its eqs 11-14, `shared/case-study/SCARA.md`), written with
//! the model's own D-H parameters.
//!
//! # Symbols
//! Standard D-H, `T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)`, with the
//! structure joint 1 prismatic (`alpha1 = 90 deg`, `a1 = 0`, `theta1 = 0`),
//! joints 2-3 revolute (`alpha = 0`), joint 4 prismatic (`a4 = 0`,
//! `alpha4 = 180 deg`, `theta4 = 0`). `Θ2, Θ3` are the D-H angles and
//! `d1, d4` the D-H offsets of the moving joints, `Θ_i = s_i q_i + o_i`
//! (`s_i = -1` for a flipped joint, `o_i` the row's offset). Forward
//! kinematics in the base frame (report eqs 5-8 with `b` for `d`):
//!
//! ```text
//! phi = Θ2 + Θ3
//! x   = a2 cos Θ2 + a3 cos phi
//! y   = -(d2 + d3 + d4)
//! z   = d1 + a2 sin Θ2 + a3 sin phi
//! ```
//!
//! and its inverse (eqs 11-14): `d4 = -y - d2 - d3` (the report's
//! `b4 = y + 257.7 mm`), `Θ2 = +-arccos((x - a3 cos phi) / a2)`,
//! `d1 = z - a2 sin Θ2 - a3 sin phi`, `Θ3 = phi - Θ2`; then
//! `q_i = s_i (Θ_i - o_i)`.

use super::{
    IkOptions, IkSolution, IkTarget, STRUCT_TOL, near, normalize_q, pose_error, standard_dh_rows,
    task_error_norm, within_limits,
};
use crate::data::Data;
use crate::error::{Error, Result};
use crate::kinematics::fk::{fk, task_coordinates, task_value};
use crate::math::{DVec, sin_cos, wrap_angle};
use crate::model::scara_task_space;
use crate::model::{JointKind, Model};
use crate::spatial::Se3;
use std::f64::consts::{FRAC_PI_2, PI};

/// `|x - a3 cos phi|` may exceed `|a2|` by this much (m) and still count as
/// the stretched/folded arm: round-off of a target computed by FK.
const REACH_TOL: f64 = 1e-12;

/// The D-H numbers the closed form uses.
#[derive(Clone, Copy, Debug)]
struct ScaraParams {
    /// `(sign, offset)` of the four joints: `Θ_i or d_i = sign q_i + offset`.
    joint: [(f64, f64); 4],
    a2: f64,
    a3: f64,
    d2: f64,
    d3: f64,
}

fn unsupported(model: &Model, why: &str) -> Error {
    Error::Unsupported(format!(
        "the closed-form SCARA solver does not apply to model `{}`: {why}; the numeric solver (`--solver numeric`, \
         IkMethod::Numeric) works for any chain",
        model.name()
    ))
}

/// Reads the SCARA's parameters from the model's D-H table, or says why it
/// is not a SCARA.
fn scara_params(model: &Model) -> Result<ScaraParams> {
    let rows = standard_dh_rows(model, 4, "the SCARA has 4 (P-R-R-P)", unsupported)?;
    let kinds: String = rows
        .iter()
        .map(|r| {
            if r.kind == JointKind::Prismatic {
                'P'
            } else {
                'R'
            }
        })
        .collect();
    if kinds != "PRRP" {
        return Err(unsupported(
            model,
            &format!("its joints are {kinds}, the SCARA's are PRRP"),
        ));
    }
    let (r1, r2, r3, r4) = (&rows[0], &rows[1], &rows[2], &rows[3]);
    let checks = [
        (near(r1.alpha, FRAC_PI_2), "joint 1 needs alpha = 90 deg"),
        (near(r1.a, 0.0), "joint 1 needs a = 0"),
        (near(r1.theta, 0.0), "joint 1 needs theta = 0"),
        (near(r2.alpha, 0.0), "joint 2 needs alpha = 0"),
        (near(r3.alpha, 0.0), "joint 3 needs alpha = 0"),
        (
            r2.a.abs() > STRUCT_TOL,
            "joint 2 needs a link length a != 0",
        ),
        (near(r4.a, 0.0), "joint 4 needs a = 0"),
        (near(r4.alpha.abs(), PI), "joint 4 needs alpha = 180 deg"),
        (near(r4.theta, 0.0), "joint 4 needs theta = 0"),
        (
            model.t_world_base().max_abs_diff(&Se3::identity()) <= STRUCT_TOL,
            "its base transform is not the identity",
        ),
        (
            model.t_flange_tool().max_abs_diff(&Se3::identity()) <= STRUCT_TOL,
            "its tool transform is not the identity",
        ),
        (
            model.task_space() == Some(&scara_task_space()),
            "its task space is not the SCARA's (phi, x, y, z)",
        ),
    ];
    if let Some((_, why)) = checks.iter().find(|(ok, _)| !ok) {
        return Err(unsupported(model, why));
    }
    let sign = |flip: bool| if flip { -1.0 } else { 1.0 };
    Ok(ScaraParams {
        joint: [
            (sign(r1.flip), r1.offset()),
            (sign(r2.flip), r2.offset()),
            (sign(r3.flip), r3.offset()),
            (sign(r4.flip), r4.offset()),
        ],
        a2: r2.a,
        a3: r3.a,
        d2: r2.d,
        d3: r3.d,
    })
}

/// `Ok(())` when the SCARA closed form applies to `model` (standard D-H
/// P-R-R-P with the SCARA's structure, identity base and tool transforms and
/// the `(phi, x, y, z)` task space), else [`Error::Unsupported`] saying why.
pub fn scara_applies(model: &Model) -> Result<()> {
    scara_params(model).map(|_| ())
}

/// Closed-form IK of the SCARA for task coordinates `task = [phi, x, y, z]`
/// (rad, m; report eqs 11-14, see the module docs): every branch, `elbow+`
/// and `elbow-` for the sign of the arccos, merged into one `elbow+-` when
/// they coincide (arm stretched or folded). Solutions outside the joint
/// limits are kept and flagged (`within_limits = false`); each residual is
/// recomputed by FK. Cost O(1).
///
/// Errors: [`Error::Unsupported`] when the model is not the SCARA (see
/// [`scara_applies`]), [`Error::InvalidArgument`] for a wrong length,
/// [`Error::OutOfReach`] when `|x - a3 cos phi| > |a2|`.
///
/// ```
/// use kinodyn::kinematics::ik::scara_ik;
/// let model = kinodyn::library::scara();
/// // The report's target: phi = 90 deg, x = 400 mm, y = -157.7 mm, z = 1050 mm.
/// let sols = scara_ik(&model, &[std::f64::consts::FRAC_PI_2, 0.4, -0.1577, 1.05])?;
/// assert_eq!(sols.len(), 1); // the arm is stretched: one branch
/// let q = &sols[0].q; // (b1, theta2, theta3, b4) = (0.8 m, 0, 90 deg, 0.1 m)
/// assert!((q[0] - 0.8).abs() < 1e-12 && q[1].abs() < 1e-12 && (q[3] - 0.1).abs() < 1e-12);
/// # Ok::<(), kinodyn::Error>(())
/// ```
pub fn scara_ik(model: &Model, task: &[f64]) -> Result<Vec<IkSolution>> {
    let p = scara_params(model)?;
    if task.len() != 4 {
        return Err(Error::InvalidArgument(format!(
            "the SCARA closed form takes 4 task coordinates (phi, x, y, z), got {}",
            task.len()
        )));
    }
    if let Some(v) = task.iter().find(|v| !v.is_finite()) {
        return Err(Error::NotFinite {
            what: "SCARA task coordinate".into(),
            value: *v,
        });
    }
    let (phi, x, y, z) = (task[0], task[1], task[2], task[3]);
    let (s_phi, c_phi) = sin_cos(phi);
    let reach = x - p.a3 * c_phi;
    let excess = reach.abs() - p.a2.abs();
    if excess > REACH_TOL {
        return Err(Error::OutOfReach {
            distance: excess,
            msg: format!(
                "|x - a3 cos(phi)| = {:.6} m exceeds the upper-arm length |a2| = {:.6} m (theta2 = +-arccos((x - a3 \
                 cos phi) / a2) needs |x - a3 cos phi| <= |a2|)",
                reach.abs(),
                p.a2.abs()
            ),
        });
    }
    let t = (reach / p.a2).clamp(-1.0, 1.0).acos();
    let branches: Vec<(&str, f64)> = if t == 0.0 || t == PI {
        vec![("elbow+-", t)]
    } else {
        vec![("elbow+", t), ("elbow-", -t)]
    };
    let d4 = -y - p.d2 - p.d3;
    let target = DVec::from_column_slice(task);
    let mut data = Data::new(model);
    let mut out = Vec::with_capacity(branches.len());
    for (name, theta2) in branches {
        let (s2, _) = sin_cos(theta2);
        let d1 = z - p.a2 * s2 - p.a3 * s_phi;
        let theta3 = phi - theta2;
        let dh = [d1, theta2, wrap_angle(theta3), d4];
        let mut q = DVec::from_iterator(
            4,
            dh.iter()
                .zip(p.joint)
                .map(|(v, (sign, offset))| sign * (v - offset)),
        );
        normalize_q(model, &mut q);
        let task_q = task_coordinates(model, &mut data, q.as_slice())?;
        let residual = task_error_norm(model, task_q, &target);
        let within = within_limits(model, q.as_slice());
        out.push(IkSolution {
            q,
            branch: Some(name.to_string()),
            residual,
            within_limits: within,
            iterations: 0,
            start: 0,
            total_iterations: 0,
        });
    }
    Ok(out)
}

/// The closed form for [`solve`](super::solve): a task target directly; a
/// pose target through its task coordinates, then checked against the full
/// pose (its orientation must be one the SCARA can reach).
pub(super) fn scara_solve(
    model: &Model,
    target: &IkTarget,
    options: &IkOptions,
) -> Result<Vec<IkSolution>> {
    scara_params(model)?;
    match target {
        IkTarget::Task(x) => scara_ik(model, x.as_slice()),
        IkTarget::Pose(t_target) => {
            if !options.mask.iter().all(|m| *m) {
                return Err(unsupported(
                    model,
                    "a masked pose leaves the closed form underdetermined",
                ));
            }
            let task = scara_task_space();
            let x: Vec<f64> = task
                .coords
                .iter()
                .map(|e| task_value(&e.coord, t_target))
                .collect();
            let mut sols = scara_ik(model, &x)?;
            let mut data = Data::new(model);
            let mut best_angle = f64::INFINITY;
            for s in &mut sols {
                let t = *fk(model, &mut data, s.q.as_slice());
                let e = pose_error(t_target, &t);
                best_angle = best_angle.min((e[3] * e[3] + e[4] * e[4] + e[5] * e[5]).sqrt());
                s.residual = e.iter().map(|v| v * v).sum::<f64>().sqrt();
            }
            if best_angle > options.tolerance.max(1e-12) {
                return Err(Error::UnreachableOrientation {
                    angle: best_angle,
                    msg: "the SCARA's tool only turns about its revolute axes (-y1), with its z axis along +y1; give a \
                          task target (phi, x, y, z) or mask the orientation rows and use the numeric solver"
                        .into(),
                });
            }
            Ok(sols)
        }
    }
}
