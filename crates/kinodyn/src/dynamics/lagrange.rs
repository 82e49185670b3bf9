//! The Euler–Lagrange model, built the report's way and independently of the
//! recursive algorithms (it shares only forward kinematics with them).
//!
//! With `J_v,i` and `J_w,i` the Jacobians of link i's centre of mass and
//! angular velocity (world axes) and `I_i = R_i I_c,i R_i^T` its world inertia
//! (Spong, Hutchinson & Vidyasagar 2e, sec. 6.3):
//!
//! - `M(q) = sum_i m_i J_v,i^T J_v,i + J_w,i^T I_i J_w,i` (+ the drives' armature);
//! - `dM/dq_k` analytically, from the derivatives of the Jacobian columns: for
//!   joints j, k supporting link i, with `w_k = s_k z_k` for a revolute k (0
//!   for a prismatic one), `d(col_j)/dq_k = w_k x col_j` when k is an ancestor
//!   of j, and `d(J_v col_j)/dq_k = J_w col_j x J_v col_k` otherwise (Bruyninckx &
//!   De Schutter 1996; the derivative of a geometric Jacobian); `dI_i/dq_k = [w_k]x I_i - I_i [w_k]x`;
//! - `C_ij = sum_k c_ijk qd_k` with the Christoffel symbols
//!   `c_ijk = 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i)` (Spong eq 6.61);
//! - `g_j = dV/dq_j = -sum_i m_i g . J_v,i[:, j]`, the gradient of `V = -sum m_i g . c_i`.
//!
//! Cost O(n^4) for C (fine for arms, the reference rather than the fast path).
//! [`inverse_dynamics`] needs only `C(q, qd) qd`, which it forms in O(n^2)
//! from velocity-level quantities (`Mdot qd - dT/dq`, see there);
//! [`inverse_dynamics_christoffel`] is the O(n^4) route through C.
//! No allocation after `Data::new`.

use crate::data::{Data, JointRates};
use crate::kinematics::fk;
use crate::kinematics::jacobian::zx_pose;
use crate::math::{DMat, DVec, Vec3, skew};
use crate::model::kin::{KinJoint, StepShape};
use crate::model::{JointKind, Model};
use crate::spatial::Se3;
use crate::spatial::elementary::{TWIST_ANY, TWIST_NONE, TWIST_QUARTER};
use multiversion::multiversion;

/// `w_k = s_k z_k` of a revolute joint k (world), 0 for a prismatic one. Needs `fk`.
fn joint_omega(model: &Model, data: &Data, k: usize) -> Vec3 {
    match model.joints()[k].kind {
        JointKind::Prismatic => Vec3::zeros(),
        _ => data.axis_world[k] * model.joints()[k].sign(),
    }
}

/// Fills the centre-of-mass Jacobians `lag_jv[i]`, `lag_jw[i]` (columns as
/// 3-vectors; only the columns of joints supporting link i are nonzero) and
/// world inertias `lag_iw[i]` of every link. Runs `fk`.
fn link_jacobians(model: &Model, data: &mut Data, q: &[f64]) {
    fk::fk(model, data, q);
    for i in 0..model.dof() {
        let b = model.link_inertial(i);
        let t = data.t_world_link[i];
        let c = t.transform_point(&b.com);
        data.lag_iw[i] = t.rotation * b.inertia * t.rotation.transpose();
        for &j in &data.support[i] {
            let joint = &model.joints()[j];
            let z = data.axis_world[j] * joint.sign();
            let (v, w) = match joint.kind {
                JointKind::Prismatic => (z, Vec3::zeros()),
                // a screw: the turn's velocity and the slide's
                JointKind::Helical { pitch } => (
                    z.cross(&(c - data.t_world_body[j].translation)) + z * pitch,
                    z,
                ),
                _ => (z.cross(&(c - data.t_world_body[j].translation)), z),
            };
            data.lag_jv[i][j] = v;
            data.lag_jw[i][j] = w;
        }
    }
}

/// Copies the upper triangle of the square `m` onto its lower triangle.
fn mirror_upper(m: &mut DMat) {
    let n = m.nrows();
    for c in 0..n {
        for r in c + 1..n {
            m[(r, c)] = m[(c, r)];
        }
    }
}

fn mass_matrix_from_jacobians(model: &Model, data: &mut Data) {
    let n = model.dof();
    let mut m = std::mem::take(&mut data.mass_matrix);
    let mut iwj = std::mem::take(&mut data.lag_iwj);
    m.fill(0.0);
    for i in 0..n {
        let mass = model.link_inertial(i).mass;
        let (jv, jw, iw) = (&data.lag_jv[i], &data.lag_jw[i], &data.lag_iw[i]);
        let cols = &data.support[i];
        for &c in cols {
            iwj[c] = iw * jw[c];
        }
        // M is symmetric: the upper triangle (cols ascend), mirrored below
        for (a, &r) in cols.iter().enumerate() {
            for &c in &cols[a..] {
                m[(r, c)] += mass * jv[r].dot(&jv[c]) + jw[r].dot(&iwj[c]);
            }
        }
    }
    mirror_upper(&mut m);
    for (i, j) in model.joints().iter().enumerate() {
        m[(i, i)] += j.drive.armature();
    }
    data.mass_matrix = m;
    data.lag_iwj = iwj;
}

/// The mass matrix `M(q) = sum_i m_i J_v,i^T J_v,i + J_w,i^T I_i J_w,i` plus
/// the armature, from the link Jacobians. Writes and returns `data.mass_matrix`.
///
/// # Panics
/// If `q.len() != model.dof()`, or the model is not one [`covers`].
pub fn mass_matrix<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> &'a DMat {
    assert_lagrange_model(model);
    link_jacobians(model, data, q);
    mass_matrix_from_jacobians(model, data);
    &data.mass_matrix
}

/// The analytic partial derivatives `dM/dq_k` for every k, into `data.lag_dm[k]`.
/// Needs `link_jacobians`.
fn mass_matrix_derivatives(model: &Model, data: &mut Data) {
    let n = model.dof();
    let mut dm = std::mem::take(&mut data.lag_dm);
    let mut djv = std::mem::take(&mut data.lag_djv);
    let mut djw = std::mem::take(&mut data.lag_djw);
    let mut iwj = std::mem::take(&mut data.lag_iwj);
    let mut diwj = std::mem::take(&mut data.lag_diwj);
    for d in dm.iter_mut() {
        d.fill(0.0);
    }
    for i in 0..n {
        let mass = model.link_inertial(i).mass;
        let (jv, jw, iw) = (&data.lag_jv[i], &data.lag_jw[i], data.lag_iw[i]);
        let cols = &data.support[i];
        for &c in cols {
            iwj[c] = iw * jw[c];
        }
        for &k in cols {
            let wk = joint_omega(model, data, k);
            for &j in cols {
                if data.ancestor[k * n + j] {
                    djv[j] = wk.cross(&jv[j]);
                    djw[j] = wk.cross(&jw[j]);
                } else {
                    djv[j] = jw[j].cross(&jv[k]);
                    djw[j] = Vec3::zeros();
                }
            }
            let sk = skew(&wk);
            let diw = sk * iw - iw * sk;
            for &c in cols {
                diwj[c] = diw * jw[c];
            }
            // d/dq_k of m Jv^T Jv + Jw^T I Jw, term by term; dM/dq_k is
            // symmetric, so the upper triangle only (mirrored below)
            let out = &mut dm[k];
            for (a, &r) in cols.iter().enumerate() {
                for &c in &cols[a..] {
                    out[(r, c)] += mass * (djv[r].dot(&jv[c]) + jv[r].dot(&djv[c]))
                        + djw[r].dot(&iwj[c])
                        + jw[r].dot(&diwj[c])
                        + iwj[r].dot(&djw[c]);
                }
            }
        }
    }
    for d in dm.iter_mut() {
        mirror_upper(d);
    }
    data.lag_dm = dm;
    data.lag_djv = djv;
    data.lag_djw = djw;
    data.lag_iwj = iwj;
    data.lag_diwj = diwj;
}

/// The partial derivatives `dM/dq_k` (n matrices of n x n), analytic.
/// Returns `data`'s buffer (entry k is `dM/dq_k`); runs [`mass_matrix`] too.
///
/// # Panics
/// If `q.len() != model.dof()`, or the model is not one [`covers`].
pub fn mass_matrix_partials<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> &'a [DMat] {
    assert_lagrange_model(model);
    link_jacobians(model, data, q);
    mass_matrix_from_jacobians(model, data);
    mass_matrix_derivatives(model, data);
    &data.lag_dm
}

/// The Coriolis/centrifugal matrix `C(q, qd)` from the Christoffel symbols
/// of the analytic `dM/dq`, so that `M_dot - 2 C` is skew-symmetric. Writes
/// `data.coriolis` (and `data.mass_matrix`) and returns `data.coriolis`.
///
/// # Panics
/// If a slice is not of length `model.dof()`.
pub fn coriolis_matrix<'a>(model: &Model, data: &'a mut Data, q: &[f64], qd: &[f64]) -> &'a DMat {
    assert_lagrange_model(model);
    let n = model.dof();
    assert_eq!(qd.len(), n, "coriolis_matrix: qd has the wrong length");
    mass_matrix_partials(model, data, q);
    for i in 0..n {
        for j in 0..n {
            let mut c = 0.0;
            for (k, qdk) in qd.iter().enumerate() {
                c += 0.5
                    * (data.lag_dm[k][(i, j)] + data.lag_dm[j][(i, k)] - data.lag_dm[i][(j, k)])
                    * qdk;
            }
            data.coriolis[(i, j)] = c;
        }
    }
    &data.coriolis
}

/// The gravity vector `g(q) = dV/dq = -sum_i m_i J_v,i^T g`, the joint forces
/// that hold the robot still. Writes and returns `data.gravity`.
///
/// # Panics
/// If `q.len() != model.dof()`, or the model is not one [`covers`].
pub fn gravity_vector<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> &'a DVec {
    assert_lagrange_model(model);
    link_jacobians(model, data, q);
    gravity_from_jacobians(model, data);
    &data.gravity
}

fn gravity_from_jacobians(model: &Model, data: &mut Data) {
    let g = model.gravity();
    data.gravity.fill(0.0);
    for i in 0..model.dof() {
        let mg = g * model.link_inertial(i).mass;
        for &j in &data.support[i] {
            data.gravity[j] -= mg.dot(&data.lag_jv[i][j]);
        }
    }
}

/// What link i contributes to every joint supporting it: its centre of mass
/// `c_i`, its velocity `v_i`, `f_i = m_i (a_i - g)`, `m_i v_i`,
/// `h_i = I_i w_i` and `e_i = I_i alpha_i + w_i x I_i w_i` (world axes).
struct LinkTerms {
    c: Vec3,
    v: Vec3,
    f: Vec3,
    mv: Vec3,
    h: Vec3,
    e: Vec3,
}

/// Link i's share of `tau_j` for a joint j supporting it:
/// `(M qdd + Mdot qd)_j - dT/dq_j + dV/dq_j` (the terms of [`inverse_dynamics`]).
/// `rel` is the velocity of `c_i` relative to the motion of j's parent body,
/// `v_i - (W_p(j) x c_i + U_p(j))`; returns the share and `J_v,i col_j`.
/// The products with `m_i v_i` are triple products `x . (y x m v) = (x x y) . m v`.
#[inline(always)]
fn pair_share(j: &JointRates, qd_j: f64, l: &LinkTerms, rel: &Vec3) -> (f64, Vec3) {
    if j.revolute {
        let jv = j.w.cross(&l.c) + j.u;
        let jv_mv = jv.cross(&l.mv);
        // (w_j x rel) . m v, in both d(J_v,i col_j)/dt . m v and dv_i/dq_j . m v
        let w_rel_mv = j.w.dot(&rel.cross(&l.mv));
        // (M qdd + Mdot qd)_j + dV/dq_j: J_v col_j . m (a - g) + d(J_v col_j)/dt . m v
        // + J_w col_j . e + d(J_w col_j)/dt . h, d(J_v col_j)/dt = W_p x J_v col_j + w_j x rel
        let m_terms =
            jv.dot(&l.f) + (j.wparent.dot(&jv_mv) + w_rel_mv) + j.w.dot(&l.e) + j.wdot.dot(&l.h);
        // dT/dq_j = m v . dv/dq_j + h . dw/dq_j + 1/2 w . dI/dq_j w, with
        // dv/dq_j = w_j x (rel - qd_j J_v col_j) + W_j x J_v col_j
        let dt_dq = (w_rel_mv - qd_j * j.w.dot(&jv_mv) + j.wsum.dot(&jv_mv)) - l.h.dot(&j.wxw);
        (m_terms - dt_dq, jv)
    } else {
        // w_j = 0: J_v,i col_j = u_j, d(J_v,i col_j)/dt = W_p(j) x u_j,
        // dv_i/dq_j = W_j x u_j, and no rotational terms
        let u_mv = j.u.cross(&l.mv);
        let m_terms = j.u.dot(&l.f) + j.wparent.dot(&u_mv);
        let dt_dq = j.wsum.dot(&u_mv);
        (m_terms - dt_dq, j.u)
    }
}

/// Body i's kernel frame in the world and its joint's `s z` (`fk`'s step:
/// the D-H shapes by `jacobian::zx_pose`, any other joint by its placement and motion).
#[inline(always)]
fn body_step(k: &KinJoint, bodies: &[Se3], q_all: &[f64], q: f64) -> (Se3, Vec3) {
    if let Some(g) = &k.jcalc {
        // a helical joint, moved by the joint model
        let t_world_joint = match k.parent {
            Some(p) => k.t_pj.after(&bodies[p]),
            None => k.t_pj.t,
        };
        let z = t_world_joint.rotation * g.axis * g.sign;
        return (t_world_joint * k.jcalc_at(g, q_all).t, z);
    }
    match (k.parent, k.shape) {
        (Some(p), StepShape::RevoluteZ(TWIST_NONE)) => {
            zx_pose::<TWIST_NONE, true>(k, &bodies[p], q)
        }
        (Some(p), StepShape::RevoluteZ(TWIST_QUARTER)) => {
            zx_pose::<TWIST_QUARTER, true>(k, &bodies[p], q)
        }
        (Some(p), StepShape::RevoluteZ(_)) => zx_pose::<TWIST_ANY, true>(k, &bodies[p], q),
        (Some(p), StepShape::PrismaticZ(TWIST_NONE)) => {
            zx_pose::<TWIST_NONE, false>(k, &bodies[p], q)
        }
        (Some(p), StepShape::PrismaticZ(TWIST_QUARTER)) => {
            zx_pose::<TWIST_QUARTER, false>(k, &bodies[p], q)
        }
        (Some(p), StepShape::PrismaticZ(_)) => zx_pose::<TWIST_ANY, false>(k, &bodies[p], q),
        (parent, _) => {
            let t_world_joint = match parent {
                Some(p) => k.t_pj.after(&bodies[p]),
                None => k.t_pj.t,
            };
            let z = t_world_joint.rotation.column(2) * k.sign;
            (k.moved(&t_world_joint, q), z)
        }
    }
}

/// Inverse dynamics the Euler–Lagrange way in O(n^2), without C(q, qd):
/// `tau = M qdd + Mdot qd - dT/dq + dV/dq + friction(qd)`, Lagrange's
/// equations `d/dt(dT/dqd) - dT/dq + dV/dq = tau` with `dT/dqd = M qd`
/// (Spong, Hutchinson & Vidyasagar 2e sec. 6.3, eq 6.45; Siciliano et al.
/// sec. 7.1). Returns `data.tau_lagrange`, and leaves `fk`'s body frames
/// `data.t_world_body` in `data` (not the link, axis or tool results).
///
/// With `T = 1/2 sum_i m_i |v_i|^2 + w_i . I_i w_i`, `v_i = J_v,i qd` the
/// velocity of link i's centre of mass `c_i`, `w_i = J_w,i qd` its angular
/// velocity and `I_i = R_i I_c,i R_i^T` its world inertia, every term is formed
/// from velocity-level quantities instead of the n matrices `dM/dq_k`:
///
/// - prefix sums along the chain, `W_j = sum_{k <= j} qd_k w_k` and
///   `U_j = sum_{k <= j} qd_k u_k` (`J_v,i col_k = w_k x c_i + u_k`, with
///   `w_k = s_k z_k`, `u_k = -w_k x p_k` for a revolute k and `w_k = 0`,
///   `u_k = s_k z_k` for a prismatic one), so `v_i = W_i x c_i + U_i`,
///   `w_i = W_i`, and the point `c_i` carried by body j moves at
///   `W_j x c_i + U_j`;
/// - the time derivatives of the Jacobian columns (the derivative of a
///   geometric Jacobian): `d(J_w col_j)/dt = W_p(j) x w_j` and
///   `d(J_v,i col_j)/dt = W_p(j) x J_v,i col_j + w_j x (v_i - W_p(j) x c_i - U_p(j))`;
/// - `M qdd + Mdot qd = sum_i m_i (J_v^T a_i + Jdot_v^T v_i) + J_w^T (I_i alpha_i +
///   w_i x I_i w_i) + Jdot_w^T I_i w_i`, with `a_i = J_v qdd + Jdot_v qd`,
///   `alpha_i = J_w qdd + Jdot_w qd` and `dI_i/dt w_i = w_i x I_i w_i`;
///   summed over the columns (Jacobi's identity on the cross products),
///   `alpha_i = Alpha_i` and `a_i = Alpha_i x c_i + B_i + W_i x v_i` with the
///   prefix sums `Alpha_j = sum_{k <= j} qdd_k w_k + qd_k W_p(k) x w_k` and
///   `B_j = sum_{k <= j} qdd_k u_k + qd_k (W_p(k) x u_k - w_k x U_p(k))`;
/// - `dT/dq_j = sum_i m_i v_i . dv_i/dq_j + I_i w_i . dw_i/dq_j + 1/2 w_i . dI_i/dq_j w_i`
///   with `dv_i/dq_j = w_j x (v_i - W_j x c_i - U_j) + W_j x J_v,i col_j`,
///   `dw_i/dq_j = w_j x (W_i - W_j)` and `1/2 w . dI/dq_j w = -w_j . (w x I w)`
///   (the same column derivatives as [`mass_matrix_partials`], contracted with qd);
/// - `dV/dq_j = -sum_i m_i g . J_v,i col_j`.
///
/// One pass over the joints, parents first: the joint's frames (as `fk`),
/// its prefix sums, then its link's terms for every joint supporting it,
/// each (link, supporting joint) pair O(1); down a chain the parent's point
/// velocity `W_p(j) x c_i + U_p(j)` is carried from joint to joint (it grows
/// by `qd_j J_v,i col_j`). No allocation after `Data::new`.
///
/// # Panics
/// If a slice is not of length `model.dof()`.
pub fn inverse_dynamics<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> &'a DVec {
    assert_lagrange_model(model);
    let n = model.dof();
    assert_eq!(
        q.len(),
        n,
        "lagrange::inverse_dynamics: q has the wrong length"
    );
    assert_eq!(
        qd.len(),
        n,
        "lagrange::inverse_dynamics: qd has the wrong length"
    );
    assert_eq!(
        qdd.len(),
        n,
        "lagrange::inverse_dynamics: qdd has the wrong length"
    );
    inverse_dynamics_kernel(model, data, q, qd, qdd);
    &data.tau_lagrange
}

/// The pass of [`inverse_dynamics`] (lengths checked), with an AVX2 clone.
#[multiversion(targets("x86_64+avx2"))]
fn inverse_dynamics_kernel(model: &Model, data: &mut Data, q: &[f64], qd: &[f64], qdd: &[f64]) {
    let n = model.dof();
    let g = model.gravity();
    let chain = data.chain;
    let kin = &model.kin[..n];
    let inertials = &model.link_inertials[..n];
    let bodies = &mut data.t_world_body[..n];
    let rates = &mut data.lag_rates[..n];
    let tau = &mut data.tau_lagrange.as_mut_slice()[..n];
    let (q, qd, qdd) = (&q[..n], &qd[..n], &qdd[..n]);
    for i in 0..n {
        let k = &kin[i];
        let (qi, qdi, qddi) = (q[i], qd[i], qdd[i]);
        // forward kinematics of body i and link i (`fk`'s step)
        let (body, z) = body_step(k, bodies, q, qi);
        let link = match &k.t_jl {
            Some(t) => t.after(&body),
            None => body,
        };
        bodies[i] = body;
        // joint i: w_i, u_i and the prefix sums, none of which depends on the
        // link; Alpha = J_w qdd + Jdot_w qd, B: a_i = Alpha_i x c_i + B_i + W_i x v_i
        let (wp, up, alp, bp) = match k.parent {
            Some(p) => {
                let r = &rates[p];
                (r.wsum, r.usum, r.alpha, r.bsum)
            }
            None => (Vec3::zeros(), Vec3::zeros(), Vec3::zeros(), Vec3::zeros()),
        };
        let rate = &mut rates[i];
        let pitch = match k.jcalc.map(|g| g.kind) {
            Some(JointKind::Helical { pitch }) => Some(pitch),
            _ => None,
        };
        rate.revolute = k.revolute || pitch.is_some();
        rate.wparent = wp;
        rate.uparent = up;
        if rate.revolute {
            // J_v col = w x c + u: about the axis through the body origin,
            // and along it for a screw
            let (w, u) = (z, -z.cross(&body.translation) + z * pitch.unwrap_or(0.0));
            let wsum = wp + w * qdi;
            let wdot = wp.cross(&w);
            rate.w = w;
            rate.u = u;
            rate.wsum = wsum;
            rate.usum = up + u * qdi;
            rate.alpha = alp + w * qddi + wdot * qdi;
            rate.bsum = bp + u * qddi + (wp.cross(&u) - w.cross(&up)) * qdi;
            rate.wdot = wdot;
            rate.wxw = w.cross(&wsum);
        } else {
            // w = 0: no turn, and W, Alpha as the parent's
            rate.w = Vec3::zeros();
            rate.u = z;
            rate.wsum = wp;
            rate.usum = up + z * qdi;
            rate.alpha = alp;
            rate.bsum = bp + z * qddi + wp.cross(&z) * qdi;
            rate.wdot = Vec3::zeros();
            rate.wxw = Vec3::zeros();
        }
        let rate = &rates[i];
        // friction, and the armature's share of M qdd
        tau[i] = k.friction(qdi) + k.armature * qddi;
        // link i
        let b = &inertials[i];
        let c = link.transform_point(&b.com);
        let v = rate.wsum.cross(&c) + rate.usum;
        let a = rate.alpha.cross(&c) + rate.bsum + rate.wsum.cross(&v);
        // I_i x = R_i I_c,i R_i^T x: h = I_i w_i, e = I_i alpha_i + w_i x I_i w_i
        let rot = &link.rotation;
        let wb = rot.tr_mul(&rate.wsum);
        let hb = b.inertia * wb;
        let eb = b.inertia * rot.tr_mul(&rate.alpha) + wb.cross(&hb);
        let terms = LinkTerms {
            c,
            v,
            f: (a - g) * b.mass,
            mv: v * b.mass,
            h: rot * hb,
            e: rot * eb,
        };
        if chain {
            // down the chain, the parent body of the next joint is this
            // joint's: its point velocity at c_i grows by qd_j J_v,i col_j
            let mut rel = terms.v;
            for ((j, t), &qdj) in rates[..=i].iter().zip(&mut tau[..=i]).zip(&qd[..=i]) {
                let (share, jv) = pair_share(j, qdj, &terms, &rel);
                *t += share;
                rel -= jv * qdj;
            }
        } else {
            let mut j = Some(i);
            while let Some(jj) = j {
                let r = &rates[jj];
                let rel = terms.v - (r.wparent.cross(&terms.c) + r.uparent);
                tau[jj] += pair_share(r, qd[jj], &terms, &rel).0;
                j = kin[jj].parent;
            }
        }
    }
}

/// Inverse dynamics the Euler–Lagrange way through the Christoffel symbols,
/// `tau = M qdd + C qd + g + friction(qd)` with the full `C(q, qd)`
/// (Spong eq 6.61), O(n^4): the reference for [`inverse_dynamics`]. Writes
/// `data.mass_matrix`, `data.coriolis`, `data.gravity` and returns
/// `data.tau_lagrange`.
///
/// # Panics
/// If a slice is not of length `model.dof()`.
pub fn inverse_dynamics_christoffel<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> &'a DVec {
    assert_lagrange_model(model);
    let n = model.dof();
    assert_eq!(
        qdd.len(),
        n,
        "lagrange::inverse_dynamics_christoffel: qdd has the wrong length"
    );
    coriolis_matrix(model, data, q, qd);
    gravity_from_jacobians(model, data);
    for i in 0..n {
        let mut t = data.gravity[i] + model.joints()[i].drive.friction(qd[i]);
        for j in 0..n {
            t += data.mass_matrix[(i, j)] * qdd[j] + data.coriolis[(i, j)] * qd[j];
        }
        data.tau_lagrange[i] = t;
    }
    &data.tau_lagrange
}

/// The Euler–Lagrange route covers the models of [`covers`].
fn assert_lagrange_model(model: &Model) {
    assert!(
        covers(model),
        "lagrange: the Euler–Lagrange route covers revolute, prismatic and helical joints without mimic joints"
    );
}

/// The Euler–Lagrange route covers `model`: every joint is revolute,
/// prismatic or helical (one coordinate, its axis fixed in the parent), none
/// a mimic joint.
pub fn covers(model: &Model) -> bool {
    !model.general
        || model.joints().iter().all(|j| {
            j.mimic.is_none()
                && matches!(
                    j.kind,
                    JointKind::Revolute | JointKind::Prismatic | JointKind::Helical { .. }
                )
        })
}
