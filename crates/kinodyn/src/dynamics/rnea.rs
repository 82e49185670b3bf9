//! Recursive Newton–Euler inverse dynamics (Luh, Walker & Paul 1980; Craig
//! 3e sec. 6.5; Featherstone 2008 sec. 5.3), in body frames with rotations
//! and translations, no 6 x 6 matrices.
//!
//! Symbols (body i's axes): `w`, `dw` angular velocity and acceleration;
//! `v`, `dv` velocity and classical acceleration of the body origin; `f`, `n`
//! force and moment (about the origin) that the parent exerts through joint i.
//! Gravity enters as a base acceleration `-g` (Featherstone sec. 5.3).

use super::{parent_body_transforms, subspace};
use crate::data::Data;
use crate::kinematics::fk;
use crate::math::{DVec, Vec3, Vec6};
use crate::model::{JointKind, Model};

/// Inverse dynamics `tau = M(q) qdd + C(q, qd) qd + g(q) + friction(qd)` by
/// the recursive Newton–Euler algorithm.
///
/// Inputs are length `n = model.dof()`, SI, in the user's joint variables.
/// Writes and returns `data.tau` (N for prismatic, N m for revolute joints).
/// Cost O(n); no allocation.
///
/// # Panics
/// If a slice is not of length `model.dof()`.
pub fn rnea<'a>(model: &Model, data: &'a mut Data, q: &[f64], qd: &[f64], qdd: &[f64]) -> &'a DVec {
    rnea_impl(model, data, q, qd, qdd, None);
    &data.tau
}

/// [`rnea`] with an external wrench `[force; moment]` that the environment
/// exerts on the tool, in world axes with the moment about the tool point
/// (N, N m). The result is `rnea(q, qd, qdd) - J^T wrench`, `J` the tool's
/// geometric Jacobian in world axes.
pub fn rnea_with_wrench<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    wrench: &Vec6,
) -> &'a DVec {
    rnea_impl(model, data, q, qd, qdd, Some(wrench));
    &data.tau
}

/// Gravity torques `g(q) = rnea(q, 0, 0)`: what holds the robot still.
/// Writes `data.gravity` (and `data.tau`) and returns `data.gravity`.
pub fn gravity_torques<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> &'a DVec {
    let z = std::mem::take(&mut data.zeros);
    rnea_impl(model, data, q, z.as_slice(), z.as_slice(), None);
    data.zeros = z;
    data.gravity.copy_from(&data.tau);
    &data.gravity
}

/// Nonlinear effects `C(q, qd) qd + g(q) + friction(qd) = rnea(q, qd, 0)`.
/// Writes and returns `data.tau`.
pub fn nonlinear_effects<'a>(model: &Model, data: &'a mut Data, q: &[f64], qd: &[f64]) -> &'a DVec {
    let z = std::mem::take(&mut data.zeros);
    rnea_impl(model, data, q, qd, z.as_slice(), None);
    data.zeros = z;
    &data.tau
}

fn rnea_impl(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    wrench: Option<&Vec6>,
) {
    let n = model.dof();
    assert!(
        qd.len() == n && qdd.len() == n,
        "rnea: qd or qdd has the wrong length"
    );
    parent_body_transforms(model, data, q);
    let g = model.gravity();
    for i in 0..n {
        let t = data.t_parent_body[i];
        let (wp, vp, dwp, dvp) = match model.joints()[i].parent {
            Some(p) => (data.w[p], data.v[p], data.dw[p], data.dv[p]),
            None => (Vec3::zeros(), Vec3::zeros(), Vec3::zeros(), -g),
        };
        let rt = t.rotation.transpose();
        let p = t.translation;
        let w_in = rt * wp;
        let v_in = rt * (vp + wp.cross(&p));
        let dw_in = rt * dwp;
        let dv_in = rt * (dvp + dwp.cross(&p) + wp.cross(&wp.cross(&p)));
        let (s_w, s_v) = subspace(model, i);
        let (w, v, dw, dv) = match model.joints()[i].kind {
            JointKind::Revolute => {
                let rate = s_w * qd[i];
                (
                    w_in + rate,
                    v_in,
                    dw_in + w_in.cross(&rate) + s_w * qdd[i],
                    dv_in,
                )
            }
            JointKind::Prismatic => {
                let rate = s_v * qd[i];
                (
                    w_in,
                    v_in + rate,
                    dw_in,
                    dv_in + w_in.cross(&rate) * 2.0 + s_v * qdd[i],
                )
            }
        };
        let b = model.body_inertia(i);
        // Newton-Euler about the body origin: f = m a_c, n = i_o dw + w x i_o w + h x dv.
        data.f[i] = dv * b.mass + dw.cross(&b.h) + w.cross(&w.cross(&b.h));
        data.n[i] = b.i_o * dw + w.cross(&(b.i_o * w)) + b.h.cross(&dv);
        data.w[i] = w;
        data.v[i] = v;
        data.dw[i] = dw;
        data.dv[i] = dv;
    }
    if let Some(wr) = wrench {
        fk::fk(model, data, q);
        let b = model.tool_link();
        let body = data.t_world_body[b];
        let force = Vec3::new(wr[0], wr[1], wr[2]);
        let moment = Vec3::new(wr[3], wr[4], wr[5]);
        let r = data.t_world_tool.translation - body.translation;
        let rt = body.rotation.transpose();
        data.f[b] -= rt * force;
        data.n[b] -= rt * (moment + r.cross(&force));
    }
    for i in (0..n).rev() {
        let (s_w, s_v) = subspace(model, i);
        let drive = &model.joints()[i].drive;
        data.tau[i] = s_w.dot(&data.n[i])
            + s_v.dot(&data.f[i])
            + drive.armature() * qdd[i]
            + drive.friction(qd[i]);
        if let Some(p) = model.joints()[i].parent {
            let t = data.t_parent_body[i];
            let f = t.rotation * data.f[i];
            let nm = t.rotation * data.n[i] + t.translation.cross(&f);
            data.f[p] += f;
            data.n[p] += nm;
        }
    }
}
