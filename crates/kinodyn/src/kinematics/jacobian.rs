//! Geometric and task Jacobians, and the measures derived from them.
//!
//! Column `i` of the geometric Jacobian of a point `p` on a body moved by joint
//! `i` (Spong 2e sec. 4.6; Siciliano et al., *Robotics*, eq 3.30): with `z_i`
//! the joint axis in the world, `o_i` a point on it and `s_i = +-1` the flip,
//! - revolute: `[v; w] = s_i [z_i x (p - o_i); z_i]`,
//! - prismatic: `[v; w] = s_i [z_i; 0]`,
//!
//! and zero for joints that do not move the body. Rows are `vx vy vz wx wy wz`
//! (linear first, as RTB, Pinocchio and MATLAB print them); columns are per
//! joint in the user's variables, flips included.

use super::ReferenceFrame;
#[cfg(doc)]
use super::fk::fk;
use super::fk::task_value;
use crate::data::Data;
use crate::error::{Error, Result};
use crate::math::{DMat, Mat3, Vec3, sin_cos};
use crate::model::joint::Jcalc;
use crate::model::kin::{Fixed, KinJoint, StepShape};
use crate::model::{Model, TaskCoord};
use crate::spatial::Se3;
use crate::spatial::elementary::{TWIST_ANY, TWIST_NONE, TWIST_QUARTER};
use serde::Serialize;

/// The pose in the world of the frame fixed at `t_kernel_frame` in the
/// kernel frame of `link`, and `out` (6 x n) filled with the Jacobian of its
/// origin, world axes. One pass from the root down the joints that move
/// `link` (`data.support[link]`; each one's parent is the one before)
/// composes their kernel frames (a turn about x, and z, for the placement,
/// one about z for the joint: `model::kin`, "Kernel frames") and writes each
/// revolute column's direction `s z` (z the kernel z) and, for now, the
/// kernel origin `o` (on the axis); once the point `p` is known a second,
/// light pass writes `v = s z x (p - o)` over `o`. A prismatic column is
/// `[s z; 0]`. A joint moved by its joint model adds its columns last, from
/// its body pose (kept in `data.t_world_body`, the only other field written).
fn chain_jacobian<const GENERAL: bool>(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    link: usize,
    t_kernel_frame: &Fixed,
    out: &mut DMat,
) -> Se3 {
    let chain = std::mem::take(&mut data.support[link]);
    if GENERAL || chain.len() < model.nv() {
        out.fill(0.0);
    }
    // column-major 6 x n: column j is cols[6 j..6 j + 6]
    let cols = out.as_mut_slice();
    let mut body = Se3::identity();
    for &i in &chain {
        let k = &model.kin[i];
        let z;
        (body, z) = match (k.parent.is_some(), k.shape) {
            (true, StepShape::RevoluteZ(TWIST_NONE)) => {
                zx_pose::<TWIST_NONE, true>(k, &body, q[k.iq])
            }
            (true, StepShape::RevoluteZ(TWIST_QUARTER)) => {
                zx_pose::<TWIST_QUARTER, true>(k, &body, q[k.iq])
            }
            (true, StepShape::RevoluteZ(_)) => zx_pose::<TWIST_ANY, true>(k, &body, q[k.iq]),
            (true, StepShape::PrismaticZ(TWIST_NONE)) => {
                zx_pose::<TWIST_NONE, false>(k, &body, q[k.iq])
            }
            (true, StepShape::PrismaticZ(TWIST_QUARTER)) => {
                zx_pose::<TWIST_QUARTER, false>(k, &body, q[k.iq])
            }
            (true, StepShape::PrismaticZ(_)) => zx_pose::<TWIST_ANY, false>(k, &body, q[k.iq]),
            (has_parent, _) => {
                // a joint moved by its joint model: its columns come last
                if let Some(g) = k.jcalc.as_ref().filter(|_| GENERAL) {
                    let b = jcalc_body(k, g, &body, q);
                    data.t_world_body[i] = b;
                    body = b;
                    continue;
                }
                let t_world_joint = if has_parent {
                    k.t_pj.after(&body)
                } else {
                    k.t_pj.t
                };
                let z = t_world_joint.rotation.column(2) * k.sign;
                (k.moved(&t_world_joint, q[k.iq]), z)
            }
        };
        let col = &mut cols[6 * k.iv..6 * k.iv + 6];
        if k.revolute {
            // the origin for now; `s z x (p - o)` once p is known
            let o = &body.translation;
            col.copy_from_slice(&[o.x, o.y, o.z, z.x, z.y, z.z]);
        } else {
            col.copy_from_slice(&[z.x, z.y, z.z, 0.0, 0.0, 0.0]);
        }
    }
    let frame = t_kernel_frame.after(&body);
    let p = frame.translation;
    for &i in &chain {
        let k = &model.kin[i];
        if k.revolute {
            let col = &mut cols[6 * k.iv..6 * k.iv + 6];
            let r = p - Vec3::new(col[0], col[1], col[2]);
            let v = Vec3::new(col[3], col[4], col[5]).cross(&r);
            col[..3].copy_from_slice(v.as_slice());
        }
    }
    // joints moved by their joint model: column `iv + c` is the motion
    // subspace's column c (body axes, at the body origin `o`) in the world,
    // its linear part moved to `p`, `[R v + R w x (p - o); R w]`, times a
    // mimic joint's multiplier (added: a mimic joint shares its column)
    if GENERAL {
        for &i in &chain {
            let k = &model.kin[i];
            let Some(g) = &k.jcalc else { continue };
            let body = &data.t_world_body[i];
            let s = k.jcalc_at(g, q).s;
            let scale = g.scale();
            for c in 0..g.nv() {
                let sc = s.column(c);
                let w = body.rotation * Vec3::new(sc[0], sc[1], sc[2]) * scale;
                let v = body.rotation * Vec3::new(sc[3], sc[4], sc[5]) * scale
                    + w.cross(&(p - body.translation));
                let col = &mut cols[6 * (k.iv + c)..6 * (k.iv + c) + 6];
                for a in 0..3 {
                    col[a] += v[a];
                    col[a + 3] += w[a];
                }
            }
        }
    }
    data.support[link] = chain;
    frame
}

/// The body pose of a [`Jcalc`] joint `g` (joint `k`) below its parent's
/// body pose `parent` (ignored for a root): out of line, so the z-axis
/// steps of [`chain_jacobian`] keep their registers.
#[inline(never)]
fn jcalc_body(k: &KinJoint, g: &Jcalc, parent: &Se3, q: &[f64]) -> Se3 {
    let t_world_joint = match k.parent {
        Some(_) => k.t_pj.after(parent),
        None => k.t_pj.t,
    };
    t_world_joint * k.jcalc_at(g, q).t
}

/// Joint `k` (of [`StepShape`] `RevoluteZ` or `PrismaticZ` with twist code
/// `TWIST`, `TURN` for revolute) below the body pose `body`: its body pose
/// and `s z` (z its kernel z axis in the world). The placement is
/// `Rx(alpha)` and a translation, the motion `Rz(theta)` or `theta` along z:
/// `Fixed::after` and `KinJoint::moved` without their matches.
#[inline(always)]
pub(crate) fn zx_pose<const TWIST: u8, const TURN: bool>(
    k: &KinJoint,
    body: &Se3,
    q: f64,
) -> (Se3, Vec3) {
    let r = &body.rotation;
    let (c0, c1, c2) = (r.column(0), r.column(1), r.column(2));
    let (ca, sa) = k.twist();
    // the joint frame's y and z columns: Rx(alpha) turns y towards z
    let (y, z) = match TWIST {
        TWIST_NONE => (c1.into_owned(), c2.into_owned()),
        TWIST_QUARTER => (c2 * sa, c1 * -sa),
        _ => (c1 * ca + c2 * sa, c2 * ca - c1 * sa),
    };
    let origin = if k.t_pj.moves {
        r * k.t_pj.t.translation + body.translation
    } else {
        body.translation
    };
    let theta = k.sign * q + k.offset;
    let pose = if TURN {
        let (s, c) = sin_cos(theta);
        let x = c0.into_owned();
        Se3 {
            rotation: Mat3::from_columns(&[x * c + y * s, y * c - x * s, z]),
            translation: origin,
        }
    } else {
        Se3 {
            rotation: Mat3::from_columns(&[c0.into_owned(), y, z]),
            translation: origin + z * theta,
        }
    };
    (pose, z * k.sign)
}

/// Re-expresses a world-axes Jacobian in the axes of a frame with rotation `r_world_frame`.
fn rotate_to_local(j: &mut DMat, r_world_frame: &Mat3) {
    let rt = r_world_frame.transpose();
    for c in 0..j.ncols() {
        let v = rt * Vec3::new(j[(0, c)], j[(1, c)], j[(2, c)]);
        let w = rt * Vec3::new(j[(3, c)], j[(4, c)], j[(5, c)]);
        for r in 0..3 {
            j[(r, c)] = v[r];
            j[(r + 3, c)] = w[r];
        }
    }
}

/// Geometric Jacobian of the tool frame at `q`: `[v; w] = J qd` with `v` the
/// velocity of the tool point. Writes and returns `data.jacobian` (6 x n;
/// zero columns for joints that do not move the tool), and writes
/// `data.t_world_tool`, but none of the other [`fk`] results (call [`fk`]
/// for the link frames). One pass down the tool's chain; cost O(depth).
///
/// # Panics
/// If `q.len() != model.nq()`.
pub fn tool_jacobian<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    frame: ReferenceFrame,
) -> &'a DMat {
    assert_eq!(q.len(), model.nq(), "tool_jacobian: q has the wrong length");
    let mut j = std::mem::take(&mut data.jacobian);
    let tool = model.tool_link();
    data.t_world_tool = if model.general {
        chain_jacobian::<true>(model, data, q, tool, &model.kin_tool, &mut j)
    } else {
        chain_jacobian::<false>(model, data, q, tool, &model.kin_tool, &mut j)
    };
    if frame == ReferenceFrame::Local {
        rotate_to_local(&mut j, &data.t_world_tool.rotation);
    }
    data.jacobian = j;
    &data.jacobian
}

/// Geometric Jacobian of link frame `link` (0-based) at its origin. Writes
/// and returns `data.jacobian` (6 x n; zero columns for joints that do not
/// move the link), and writes `data.t_world_link[link]`, but none of the
/// other [`fk`] results.
///
/// # Panics
/// If `q.len() != model.nq()` or `link >= model.dof()`.
pub fn link_jacobian<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    link: usize,
    frame: ReferenceFrame,
) -> &'a DMat {
    assert_eq!(q.len(), model.nq(), "link_jacobian: q has the wrong length");
    let mut j = std::mem::take(&mut data.jacobian);
    let identity = Fixed::new(Se3::identity());
    let t_kernel_link = model.kin[link].t_jl.as_ref().unwrap_or(&identity);
    data.t_world_link[link] = if model.general {
        chain_jacobian::<true>(model, data, q, link, t_kernel_link, &mut j)
    } else {
        chain_jacobian::<false>(model, data, q, link, t_kernel_link, &mut j)
    };
    if frame == ReferenceFrame::Local {
        rotate_to_local(&mut j, &data.t_world_link[link].rotation);
    }
    data.jacobian = j;
    &data.jacobian
}

/// Task Jacobian `d(task)/dq` (the SCARA's eq 16, rows in the model's task
/// order): a position row is the matching row of the tool Jacobian's linear
/// part; an angle row about axis `n` is `n^T` times its angular part. Runs
/// [`tool_jacobian`]; writes `data.task`, `data.jacobian` and returns
/// `data.task_jacobian`. Errors if the model declares no task space.
pub fn task_jacobian<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> Result<&'a DMat> {
    let task = model.task_space().ok_or_else(|| {
        Error::Unsupported(format!("model `{}` declares no task space", model.name()))
    })?;
    tool_jacobian(model, data, q, ReferenceFrame::World);
    for (k, e) in task.coords.iter().enumerate() {
        data.task[k] = task_value(&e.coord, &data.t_world_tool);
        for c in 0..model.nv() {
            data.task_jacobian[(k, c)] = match &e.coord {
                TaskCoord::Position(a) => data.jacobian[(*a, c)],
                TaskCoord::Angle { axis, .. } => {
                    axis.x * data.jacobian[(3, c)]
                        + axis.y * data.jacobian[(4, c)]
                        + axis.z * data.jacobian[(5, c)]
                }
            };
        }
    }
    Ok(&data.task_jacobian)
}

/// Measures of a Jacobian `J` (m x n), from its singular values.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct JacobianMeasures {
    /// `det J` where `J` is square, else `None`.
    pub determinant: Option<f64>,
    /// Yoshikawa's manipulability `sqrt(det(J J^T))` for `m <= n`; for a tall
    /// `J` (`m > n`), `sqrt(det(J^T J))`. Both are the product of the singular values.
    pub manipulability: f64,
    /// `sigma_max / sigma_min`; `None` when `sigma_min` is 0 (infinitely ill-conditioned).
    pub condition_number: Option<f64>,
    /// Smallest singular value.
    pub min_singular_value: f64,
    /// Largest singular value.
    pub max_singular_value: f64,
    /// `sigma_min <= tolerance * max(1, sigma_max)`.
    pub singular: bool,
    /// The tolerance used for `singular`.
    pub tolerance: f64,
}

/// Determinant (if square), manipulability, condition number and a
/// singularity flag of `j`, from its SVD. Allocates (an SVD); not a hot kernel.
///
/// Units: a Jacobian mixing lengths and angles (the SCARA's task Jacobian)
/// has a condition number that depends on the unit of length; kinodyn uses SI.
pub fn jacobian_measures(j: &DMat, tolerance: f64) -> JacobianMeasures {
    let sv = j.clone().svd(false, false).singular_values;
    let k = sv.len();
    let max = sv.iter().cloned().fold(0.0, f64::max);
    let min = if k == 0 {
        0.0
    } else {
        sv.iter().cloned().fold(f64::INFINITY, f64::min)
    };
    let manipulability = sv.iter().product::<f64>();
    let determinant = (j.nrows() == j.ncols()).then(|| j.determinant() + 0.0);
    let condition_number = (min > 0.0).then(|| max / min);
    JacobianMeasures {
        determinant,
        manipulability,
        condition_number,
        min_singular_value: min,
        max_singular_value: max,
        singular: min <= tolerance * max.max(1.0),
        tolerance,
    }
}
