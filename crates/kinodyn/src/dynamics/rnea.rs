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
use crate::model::joint::Jcalc;
use crate::model::kin::KinJoint;
use crate::spatial::real::{M3, Pose, Real, V3, c_cross, c_mul};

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
    let wrench = wrench.map(|wr| tool_wrench_in_body(model, data, q, wr));
    let n = model.kin.len();
    let (kin, g, sc) = (&model.kin[..], &model.gravity(), &mut data.ne_sc[..n]);
    let (bodies, tau) = (&mut data.ne_bodies[..n], data.tau.as_mut_slice());
    if model.general {
        rnea_passes::<f64, true>(kin, g, [q, qd, qdd], sc, bodies, tau, wrench);
    } else {
        rnea_passes::<f64, false>(kin, g, [q, qd, qdd], sc, bodies, tau, wrench);
    }
}

/// RNEA's two passes over one state (`T = f64`) or a lane group, with an
/// external wrench on body `b` (`(b, force, moment)`, body axes, the moment
/// about its origin) between them. `GENERAL`: some joint is outside the
/// z-axis specialisation (compiled without the joint model otherwise).
#[inline(always)]
pub(crate) fn rnea_passes<T: Real, const GENERAL: bool>(
    kin: &[KinJoint],
    gravity: &Vec3,
    [q, qd, qdd]: [&[T]; 3],
    sc: &mut [[T; 2]],
    bodies: &mut [NeBody<T>],
    tau: &mut [T],
    wrench: Option<(usize, Vec3, Vec3)>,
) {
    rnea_forward::<T, GENERAL>(kin, gravity, q, qd, qdd, sc, bodies);
    if let Some((b, force, moment)) = wrench {
        let nb = &mut bodies[b];
        nb.f = nb.f.add(V3::splat(&-force));
        nb.n = nb.n.add(V3::splat(&-moment));
    }
    rnea_backward::<T, GENERAL>(kin, q, qd, qdd, bodies, tau);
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
fn rnea_forward<T: Real, const GENERAL: bool>(
    kin: &[KinJoint],
    gravity: &Vec3,
    q: &[T],
    qd: &[T],
    qdd: &[T],
    sc: &mut [[T; 2]],
    bodies: &mut [NeBody<T>],
) {
    for (i, (k, sc)) in kin.iter().zip(sc.iter_mut()).enumerate() {
        *sc = k.sin_cos_of(q[if GENERAL { k.iq } else { i }]);
    }
    let minus_g = V3::splat(&-gravity);
    for i in 0..kin.len() {
        let k = &kin[i];
        if let Some(g) = k.jcalc.as_ref().filter(|_| GENERAL) {
            // out of line, so the z-axis step below keeps its registers
            jcalc_body(k, g, i, q, qd, qdd, bodies, minus_g);
            continue;
        }
        // a model of z-axis joints only has one coordinate per joint
        let (iq, iv) = if GENERAL { (k.iq, k.iv) } else { (i, i) };
        let Pose { r, p } = k.moved_pose(&Pose::splat(&k.t_pj.t), q[iq], sc[i]);
        let (w_in, dw_in, dv_in) = carried(bodies, k.parent, &r, p, minus_g);
        let (mut w, mut dw, mut dv) = (w_in, dw_in, dv_in);
        let (rate, acc) = (qd[iv].scale(k.sign), qdd[iv].scale(k.sign));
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
        bodies[i] = newton_euler(k, Pose { r, p }, [w, dw, dv]);
    }
}

/// Body `k`'s [`NeBody`] at pose `pose` in its parent's frame with velocity
/// and accelerations `[w, dw, dv]`: the force and moment it needs.
#[inline(always)]
fn newton_euler<T: Real>(k: &KinJoint, pose: Pose<T>, [w, dw, dv]: [V3<T>; 3]) -> NeBody<T> {
    let ib = &k.inertia;
    let f = dv
        .times_c(ib.mass)
        .add(dw.cross_c(&ib.h))
        .add(w.cross(w.cross_c(&ib.h)));
    let n = c_mul(&ib.i_o, dw)
        .add(w.cross(c_mul(&ib.i_o, w)))
        .add(c_cross(&ib.h, dv));
    NeBody {
        r: pose.r,
        p: pose.p,
        w,
        dw,
        dv,
        f,
        n,
    }
}

/// Body velocity and accelerations `(w, dw, dv)` carried from the parent's
/// (`None`: the base, at rest, accelerating by `-g`) to the body of pose
/// `(r, p)` in the parent's frame, before the joint's own motion.
#[inline(always)]
fn carried<T: Real>(
    bodies: &[NeBody<T>],
    parent: Option<usize>,
    r: &M3<T>,
    p: V3<T>,
    minus_g: V3<T>,
) -> (V3<T>, V3<T>, V3<T>) {
    match parent {
        Some(pi) => {
            let b = &bodies[pi];
            let (wp, dwp) = (b.w, b.dw);
            let a = b.dv.add(dwp.cross(p)).add(wp.cross(wp.cross(p)));
            (r.tr_mul(wp), r.tr_mul(dwp), r.tr_mul(a))
        }
        None => (V3::default(), V3::default(), r.tr_mul(minus_g)),
    }
}

/// [`rnea_forward`]'s step across a [`Jcalc`] joint `g` (joint `k`, body
/// `i`): its pose in the parent's frame and the body's `[w, dw, dv]` with
/// the joint's velocity `(wJ, uJ) = S qd` and acceleration `(awJ, auJ) = S
/// qdd + c_J`: `w = w_in + wJ`, `dw = dw_in + awJ + w_in x wJ`,
/// `dv = dv_in + auJ + 2 w_in x uJ + wJ x uJ` (classical accelerations of
/// the body origin), then its force.
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn jcalc_body<T: Real>(
    k: &KinJoint,
    g: &Jcalc,
    i: usize,
    q: &[T],
    qd: &[T],
    qdd: &[T],
    bodies: &mut [NeBody<T>],
    minus_g: V3<T>,
) {
    let (m, [wj, uj], [awj, auj]) = k.jcalc_motion(g, q, qd, qdd);
    let pose = Pose::splat(&k.t_pj.t).compose(&m);
    let (w_in, dw_in, dv_in) = carried(bodies, k.parent, &pose.r, pose.p, minus_g);
    let w = w_in.add(wj);
    let dw = dw_in.add(awj).add(w_in.cross(wj));
    let dv = dv_in
        .add(auj)
        .add(w_in.cross(uj).times_c(2.0))
        .add(wj.cross(uj));
    bodies[i] = newton_euler(k, pose, [w, dw, dv]);
}

/// RNEA's backward pass: each joint's force `S^T f` plus its drive's
/// armature and friction into `tau`, and each body's force and moment moved
/// to its parent. With `GENERAL` (joints outside the z-axis
/// specialisation, whose forces may add to another joint's: a mimic
/// joint's) `tau` is zeroed and every joint's force added; else each is
/// written.
#[inline(always)]
fn rnea_backward<T: Real, const GENERAL: bool>(
    kin: &[KinJoint],
    q: &[T],
    qd: &[T],
    qdd: &[T],
    bodies: &mut [NeBody<T>],
    tau: &mut [T],
) {
    if GENERAL {
        for t in tau.iter_mut() {
            *t = T::default();
        }
    }
    for i in (0..kin.len()).rev() {
        let k = &kin[i];
        if let Some(g) = k.jcalc.as_ref().filter(|_| GENERAL) {
            k.jcalc_force(g, q, qd, qdd, [bodies[i].n, bodies[i].f], tau);
        } else {
            let (f, nm) = (bodies[i].f, bodies[i].n);
            let along = if k.revolute {
                nm.z.scale(k.sign)
            } else {
                f.z.scale(k.sign)
            };
            let iv = if GENERAL { k.iv } else { i };
            let (qd, qdd) = (qd[iv], qdd[iv]);
            let drive = along.add(qdd.scale(k.armature));
            let joint = if k.friction {
                drive.zip(qd, |d, x| {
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
            tau[iv] = if GENERAL { tau[iv].add(joint) } else { joint };
        }
        if let Some(pi) = k.parent {
            let b = &bodies[i];
            let rf = b.r.mul(b.f);
            let rn = b.r.mul(b.n).add(b.p.cross(rf));
            let parent = &mut bodies[pi];
            parent.f = parent.f.add(rf);
            parent.n = parent.n.add(rn);
        }
    }
}
