//! Recursive Newton–Euler inverse dynamics (Luh, Walker & Paul 1980; Craig
//! 3e sec. 6.5; Featherstone 2008 sec. 5.3), in body frames with rotations
//! and translations, no 6 x 6 matrices.
//!
//! Symbols (body i's axes): `w`, `dw` angular velocity and acceleration;
//! `v`, `dv` velocity and classical acceleration of the body origin; `f`, `n`
//! force and moment (about the origin) that the parent exerts through joint i.
//! Gravity enters as a base acceleration `-g` (Featherstone sec. 5.3).

use crate::data::{Data, NeBody};
use crate::kinematics::fk;
use crate::math::{DVec, Vec3, Vec6};
use crate::model::Model;
use crate::model::kin::KinJoint;
use crate::spatial::motion::{
    V6, ang, cross_force, cross_motion, force_to_parent, lin, motion_to_body, v6,
};
use crate::spatial::real::{Pose, Real, V3, c_cross, c_mul};

/// Inverse dynamics `tau = M(q) qdd + C(q, qd) qd + g(q) + friction(qd)` by
/// the recursive Newton–Euler algorithm.
///
/// `q` has `model.nq()` values, `qd` and `qdd` `model.nv()`, SI, in the
/// user's joint variables.
/// Writes and returns `data.tau` (N for prismatic, N m for revolute joints).
/// Cost O(n); no allocation.
///
/// # Panics
/// If `q` is not of length `model.nq()` or another slice not of length
/// `model.nv()`.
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
    assert!(
        q.len() == model.nq() && qd.len() == model.nv() && qdd.len() == model.nv(),
        "rnea: q, qd or qdd has the wrong length"
    );
    if model.general {
        rnea_general(model, data, q, qd, qdd, wrench);
        return;
    }
    let n = model.dof();
    let kin = &model.kin[..n];
    let bodies = &mut data.ne_bodies[..n];
    rnea_forward(
        kin,
        &model.gravity(),
        q,
        qd,
        qdd,
        &mut data.ne_sc[..n],
        bodies,
    );
    if let Some(wr) = wrench {
        let (b, force, moment) = tool_wrench_in_body(model, data, q, wr);
        let nb = &mut data.ne_bodies[b];
        nb.f = V3::splat(&(nb.f.to_vec3() - force));
        nb.n = V3::splat(&(nb.n.to_vec3() - moment));
    }
    rnea_backward(
        kin,
        qd,
        qdd,
        &mut data.ne_bodies[..n],
        &mut data.tau.as_mut_slice()[..n],
    );
}

/// The wrench the environment exerts on the tool (`[force; moment]`, world
/// axes, the moment about the tool point) as the force and the moment about
/// the origin of the tool link's body, in its axes: `(link, R^T f, R^T (m +
/// r x f))` with `r` from the body origin to the tool point. Runs `fk`.
fn tool_wrench_in_body(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    wr: &Vec6,
) -> (usize, Vec3, Vec3) {
    fk::fk(model, data, q);
    let b = model.tool_link();
    let body = data.t_world_body[b];
    let force = Vec3::new(wr[0], wr[1], wr[2]);
    let moment = Vec3::new(wr[3], wr[4], wr[5]);
    let r = data.t_world_tool.translation - body.translation;
    let rt = body.rotation.transpose();
    (b, rt * force, rt * (moment + r.cross(&force)))
}

/// RNEA's forward pass over one state (`T = f64`) or a lane group: each
/// body's velocity and accelerations from its parent's (gravity as the base
/// acceleration `-g`), then the force it needs, Newton–Euler about the body
/// origin: `f = m dv + dw x h + w x (w x h)`, `n = I_o dw + w x I_o w + h x
/// dv`. `sc` receives the joints' sines and cosines, formed first.
#[inline(always)]
pub(crate) fn rnea_forward<T: Real>(
    kin: &[KinJoint],
    gravity: &Vec3,
    q: &[T],
    qd: &[T],
    qdd: &[T],
    sc: &mut [[T; 2]],
    bodies: &mut [NeBody<T>],
) {
    for ((k, q), sc) in kin.iter().zip(q).zip(sc.iter_mut()) {
        *sc = k.sin_cos_of(*q);
    }
    let minus_g = -gravity;
    let zero = V3::default();
    for i in 0..kin.len() {
        let k = &kin[i];
        let (qi, qdi, qddi) = (q[i], qd[i], qdd[i]);
        let Pose { r, p } = k.moved_pose(&Pose::splat(&k.t_pj.t), qi, sc[i]);
        let (w_in, dw_in, dv_in) = match k.parent {
            Some(pi) => {
                let b = &bodies[pi];
                let (wp, dwp) = (b.w, b.dw);
                let a = b.dv.add(dwp.cross(p)).add(wp.cross(wp.cross(p)));
                (r.tr_mul(wp), r.tr_mul(dwp), r.tr_mul(a))
            }
            None => (zero, zero, r.tr_mul(V3::splat(&minus_g))),
        };
        let (rate, acc) = (qdi.scale(k.sign), qddi.scale(k.sign));
        let (mut w, mut dw, mut dv) = (w_in, dw_in, dv_in);
        if k.revolute {
            // w += rate z; dw += w_in x (rate z) + acc z
            w.z = w.z.add(rate);
            dw.x = dw.x.add(w_in.y.mul(rate));
            dw.y = dw.y.sub(w_in.x.mul(rate));
            dw.z = dw.z.add(acc);
        } else {
            // dv += 2 w_in x (rate z) + acc z
            let r2 = rate.scale(2.0);
            dv.x = dv.x.add(w_in.y.mul(r2));
            dv.y = dv.y.sub(w_in.x.mul(r2));
            dv.z = dv.z.add(acc);
        }
        let ib = &k.inertia;
        let f = dv
            .times_c(ib.mass)
            .add(dw.cross_c(&ib.h))
            .add(w.cross(w.cross_c(&ib.h)));
        let nm = c_mul(&ib.i_o, dw)
            .add(w.cross(c_mul(&ib.i_o, w)))
            .add(c_cross(&ib.h, dv));
        bodies[i] = NeBody {
            r,
            p,
            w,
            dw,
            dv,
            f,
            n: nm,
        };
    }
}

/// RNEA's backward pass: each joint's force `S^T f` plus its drive's
/// armature and friction into `tau`, and each body's force and moment moved
/// to its parent.
#[inline(always)]
pub(crate) fn rnea_backward<T: Real>(
    kin: &[KinJoint],
    qd: &[T],
    qdd: &[T],
    bodies: &mut [NeBody<T>],
    tau: &mut [T],
) {
    for i in (0..kin.len()).rev() {
        let k = &kin[i];
        let (f, nm) = (bodies[i].f, bodies[i].n);
        let along = if k.revolute {
            nm.z.scale(k.sign)
        } else {
            f.z.scale(k.sign)
        };
        let drive = along.add(qdd[i].scale(k.armature));
        tau[i] = if k.friction {
            drive.zip(qd[i], |d, x| {
                let sign = if x > 0.0 {
                    1.0
                } else if x < 0.0 {
                    -1.0
                } else {
                    0.0
                };
                d + (k.viscous * x + k.coulomb * sign)
            })
        } else {
            // an ideal drive's friction is 0.0 (which turns -0 into +0)
            drive.map(|d| d + 0.0)
        };
        if let Some(pi) = k.parent {
            let b = &bodies[i];
            let rf = b.r.mul(f);
            let rn = b.r.mul(nm).add(b.p.cross(rf));
            let parent = &mut bodies[pi];
            parent.f = parent.f.add(rf);
            parent.n = parent.n.add(rn);
        }
    }
}

/// RNEA over every joint type (Featherstone 2008 table 5.1), spatial vectors
/// `[angular; linear]` in body axes: `v_i = X_i v_p + S_i qd_i`,
/// `a_i = X_i a_p + S_i qdd_i + c_J + v_i x S_i qd_i`, `f_i = I_i a_i + v_i
/// x* I_i v_i`, then `tau_i = S_i^T f_i` and `f_p += X_i^* f_i` from the tips.
/// A mimic joint's subspace is scaled by its multiplier and its force adds
/// to the followed joint's.
fn rnea_general(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    wrench: Option<&Vec6>,
) {
    let base_acc = v6(&Vec3::zeros(), &-model.gravity());
    for (i, r) in model.records.iter().enumerate() {
        let m = r.motion(q, qd);
        let x = r.t_pj * m.t;
        let (mut vj, mut aj) = ([0.0; 6], [0.0; 6]);
        let nv = r.coordinates(qd, &mut vj);
        r.coordinates(qdd, &mut aj);
        let (mut sv, mut sa) = (V6::zeros(), V6::zeros());
        for c in 0..nv {
            sv += m.s.column(c) * vj[c];
            sa += m.s.column(c) * aj[c];
        }
        let (vp, ap) = match r.parent {
            Some(p) => (data.gen_v[p], data.gen_a[p]),
            None => (V6::zeros(), base_acc),
        };
        let v = motion_to_body(&x, &vp) + sv;
        let a = motion_to_body(&x, &ap) + sa + m.c + cross_motion(&v, &sv);
        let b = &r.inertia;
        let (hw, hv) = b.momentum(&ang(&v), &lin(&v));
        let (iaw, iav) = b.momentum(&ang(&a), &lin(&a));
        data.gen_f[i] = v6(&iaw, &iav) + cross_force(&v, &v6(&hw, &hv));
        data.gen_x[i] = x;
        data.gen_s[i] = m.s;
        data.gen_v[i] = v;
        data.gen_a[i] = a;
    }
    if let Some(wr) = wrench {
        let (b, force, moment) = tool_wrench_in_body(model, data, q, wr);
        data.gen_f[b] -= v6(&moment, &force);
    }
    data.tau.fill(0.0);
    for i in (0..model.records.len()).rev() {
        let r = &model.records[i];
        let f = data.gen_f[i];
        let k = r.scale();
        for c in 0..r.nv() {
            data.tau[r.iv + c] += k * data.gen_s[i].column(c).dot(&f);
        }
        if r.kind.is_scalar() {
            let (rate, acc) = (k * qd[r.iv], k * qdd[r.iv]);
            data.tau[r.iv] += k * (r.drive.armature() * acc + r.drive.friction(rate));
        }
        if let Some(p) = r.parent {
            let fp = force_to_parent(&data.gen_x[i], &f);
            data.gen_f[p] += fp;
        }
    }
}
