//! Forward kinematics: every body, link and tool frame for a joint vector.
//!
//! For each joint in tree order (the recursion of Craig 3e sec. 3.6 /
//! Featherstone, *Rigid Body Dynamics Algorithms*, sec. 4.2):
//! `t_world_joint = t_world_link[parent] * t_parent_joint`,
//! `t_world_body = t_world_joint * motion(axis, sign q + offset)`,
//! `t_world_link = t_world_body * t_joint_link`, and finally
//! `t_world_tool = t_world_link[tool_link] * t_flange_tool`.

use crate::data::Data;
use crate::error::{Error, Result};
use crate::math::DVec;
use crate::model::{Model, TaskCoord};
use crate::spatial::Se3;
use crate::spatial::real::Pose;

/// Forward kinematics for the configuration `q` (length `model.nq()`, SI,
/// the user's variables).
///
/// Writes `data.t_world_body`, `data.t_world_link`, `data.axis_world` and
/// `data.t_world_tool`, and returns the tool pose. Cost O(n).
///
/// # Panics
/// If `q.len() != model.nq()` (call [`Model::check_q`] first on user input).
pub fn fk<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> &'a Se3 {
    assert_eq!(q.len(), model.nq(), "fk: q has the wrong length");
    if model.general {
        // a mimic joint has no coordinate: `q` may be shorter than the joints
        let coords = q.iter().chain(std::iter::repeat(&0.0));
        fk_bodies::<true>(model, data, q, coords);
    } else {
        fk_bodies::<false>(model, data, q, q.iter());
    }
    data.t_world_tool = data.t_world_link[model.tool_link()] * *model.t_flange_tool();
    &data.t_world_tool
}

/// [`fk`]'s body and link frames; `GENERAL`: some joint is outside the
/// z-axis specialisation. Without it joint i's coordinate is the i-th of
/// `coords` (`q`'s values in order).
#[inline(always)]
fn fk_bodies<'q, const GENERAL: bool>(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    coords: impl Iterator<Item = &'q f64>,
) {
    for (i, (k, &qz)) in model.kin.iter().zip(coords).enumerate() {
        let t_world_joint = match k.parent {
            Some(p) => k.t_pj.after(&data.t_world_body[p]),
            None => k.t_pj.t,
        };
        let qi = if GENERAL { q[k.iq] } else { qz };
        let joint = Pose::from_se3(&t_world_joint);
        let body = k
            .body_pose::<f64, GENERAL>(&joint, q, qi, k.sin_cos_of(qi))
            .to_se3();
        data.axis_world[i] = match k.jcalc.as_ref().filter(|_| GENERAL) {
            None => t_world_joint.rotation.column(2) * k.axis_sign,
            Some(g) => t_world_joint.rotation * g.axis,
        };
        data.t_world_link[i] = match &k.t_jl {
            Some(t) => t.after(&body),
            None => body,
        };
        data.t_world_body[i] = body;
    }
}

/// The value of one task coordinate at the tool pose `t_world_tool`.
pub fn task_value(coord: &TaskCoord, t_world_tool: &Se3) -> f64 {
    match coord {
        TaskCoord::Position(k) => t_world_tool.translation[*k],
        TaskCoord::Angle {
            axis,
            reference,
            tool_axis,
        } => {
            let a = t_world_tool.rotation * tool_axis;
            axis.dot(&reference.cross(&a)).atan2(reference.dot(&a))
        }
    }
}

/// The model's task coordinates at `q` (runs [`fk`]); writes `data.task`.
///
/// Errors if the model declares no task space.
///
/// # Panics
/// If `q.len() != model.nq()`.
pub fn task_coordinates<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> Result<&'a DVec> {
    let task = model.task_space().ok_or_else(|| {
        Error::Unsupported(format!("model `{}` declares no task space", model.name()))
    })?;
    fk(model, data, q);
    for (k, e) in task.coords.iter().enumerate() {
        data.task[k] = task_value(&e.coord, &data.t_world_tool);
    }
    Ok(&data.task)
}
