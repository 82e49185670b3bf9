//! Forward dynamics: the articulated-body algorithm (Featherstone 1983;
//! *Rigid Body Dynamics Algorithms* 2008, sec. 7.3, table 7.1), and the
//! mass-matrix route `M qdd = tau - C qd - g` by Cholesky.
//!
//! Spatial vectors are `[angular; linear]` in body axes at the body origin.
//! Symbols as in Featherstone: `x` the parent-to-body motion transform, `c`
//! the velocity-product acceleration, `ia`/`pa` articulated inertia and bias
//! force, `uvec = ia s`, `d = s^T uvec (+ armature)`, `u = tau - s^T pa`.

use super::joint_step::subspace_dot;
use super::{crba, nonlinear_effects};
use crate::data::Data;
use crate::math::{DVec, Vec3};
use crate::model::Model;
use crate::model::kin::KinJoint;
use crate::spatial::elementary::{ArticulatedInertia, Pair, Step, Transport, with_transport};
use crate::spatial::motion::{
    M6, V6, ang, cross_force, cross_motion, force_to_parent, inertia_matrix, inertia_to_parent,
    lin, motion_to_body, v6,
};

/// `(U, S^T U)` with `U = I S` for joint `k`'s motion subspace `S` (its
/// kernel z, signed): for a revolute joint `sign` times column z of A and
/// row z of B, for a prismatic one `(B s, C s)`.
#[inline(always)]
fn subspace_force(k: &KinJoint, ia: &ArticulatedInertia) -> (Pair, f64) {
    if k.revolute {
        let b = &ia.b[2];
        (
            [
                ia.a.column(2) * k.sign,
                Vec3::new(b[0], b[1], b[2]) * k.sign,
            ],
            ia.a.get(2, 2),
        )
    } else {
        let u1 = ia.c.mul(&k.s);
        ([ia.b_mul(&k.s), u1], k.s.dot(&u1))
    }
}

/// Forward dynamics by the articulated-body algorithm: the joint
/// accelerations `qdd` with `M(q) qdd + C(q, qd) qd + g(q) + friction(qd) = tau`.
///
/// `q` has `model.nq()` values, `qd` and `tau` `model.nv()`, SI. Writes and
/// returns `data.qdd`. Cost
/// O(n); no allocation. For a singular M(q) (see
/// [`check_mass`](super::check_mass)) the result is not finite.
///
/// For revolute and prismatic joints, spatial quantities are kept as
/// 3-vector halves, symmetric and general 3 x 3 blocks, every
/// parent-to-body transform as elementary rotations and a translation
/// (`Step`), and a joint's motion subspace is its kernel z, so no 6 x 6
/// product is formed; other joint types run Featherstone's table 7.1 with
/// 6 x 6 articulated inertias, and models with mimic joints the Cholesky
/// route.
///
/// # Panics
/// If `q` is not of length `model.nq()` or another slice not of length
/// `model.nv()`.
pub fn aba<'a>(model: &Model, data: &'a mut Data, q: &[f64], qd: &[f64], tau: &[f64]) -> &'a DVec {
    assert!(
        q.len() == model.nq() && qd.len() == model.nv() && tau.len() == model.nv(),
        "aba: q, qd or tau has the wrong length"
    );
    if model.general {
        if model.joints().iter().any(|j| j.mimic.is_some()) {
            // a mimic joint couples two joints' accelerations: no
            // articulated-body recursion; the mass-matrix route instead
            return forward_dynamics_cholesky(model, data, q, qd, tau);
        }
        aba_general(model, data, q, qd, tau);
        return &data.qdd;
    }
    let n = model.dof();
    let kin = &model.kin[..n];
    let zero = Vec3::zeros();
    // pass 1: velocities, velocity-product accelerations, rigid-body inertias and bias forces
    for i in 0..n {
        let k = &kin[i];
        let step = Step::of_joint(k, q[i]);
        data.aba_step[i] = step;
        let sq = k.s * qd[i];
        let mut v = match k.parent {
            Some(p) => with_transport!(step, |t| t.motion_to_body(&data.aba_a[p])),
            None => [zero, zero],
        };
        // c = v x vJ (Featherstone eq 2.31 with vJ = S qd)
        let c = if k.revolute {
            let r = sq.z;
            let c = [
                Vec3::new(v[0].y * r, -v[0].x * r, 0.0),
                Vec3::new(v[1].y * r, -v[1].x * r, 0.0),
            ];
            v[0].z += r;
            c
        } else {
            let c = [zero, v[0].cross(&sq)];
            v[1] += sq;
            c
        };
        // aba_a holds velocities during this pass; accelerations in pass 3
        data.aba_a[i] = v;
        data.aba_c[i] = c;
        let b = &k.inertia;
        let (hw, hv) = b.momentum(&v[0], &v[1]);
        // v x* (I v) (eq 2.32)
        data.aba_pa[i] = [v[0].cross(&hw) + v[1].cross(&hv), v[0].cross(&hv)];
        data.aba_ia[i] = ArticulatedInertia::rigid(b);
    }
    // pass 2: articulated inertias, tip to base
    for i in (0..n).rev() {
        let k = &kin[i];
        let ia = data.aba_ia[i];
        let pa = data.aba_pa[i];
        // U = IA S, d = S^T U, u = tau - S^T pA
        let (uvec, d) = subspace_force(k, &ia);
        let d = d + k.armature;
        let u = tau[i] - k.friction(qd[i]) - subspace_dot(k, &pa);
        data.aba_uvec[i] = uvec;
        data.aba_d[i] = d;
        data.aba_u[i] = u;
        if let Some(p) = k.parent {
            let inv = 1.0 / d;
            // Ia = IA - U U^T / d, pa = pA + Ia c + U u / d (eqs 7.40-7.41)
            let ia2 = ia.minus_outer(&uvec, inv);
            let cc = data.aba_c[i];
            let ic = if k.revolute {
                ia2.mul_planar(&cc)
            } else {
                ia2.mul(&cc)
            };
            let ui = u * inv;
            let pa2 = [pa[0] + ic[0] + uvec[0] * ui, pa[1] + ic[1] + uvec[1] * ui];
            let step = &data.aba_step[i];
            let (moved, fp) = with_transport!(*step, |t| (
                t.articulated_to_parent(&ia2),
                t.force_to_parent(&pa2)
            ));
            data.aba_ia[p] += moved;
            data.aba_pa[p][0] += fp[0];
            data.aba_pa[p][1] += fp[1];
        }
    }
    // pass 3: accelerations, base to tip; gravity as a base acceleration -g
    let a0 = [zero, -model.gravity()];
    for i in 0..n {
        let k = &kin[i];
        let step = &data.aba_step[i];
        let parent = match k.parent {
            Some(p) => &data.aba_a[p],
            None => &a0,
        };
        let ap = with_transport!(*step, |t| t.motion_to_body(parent));
        let c = data.aba_c[i];
        let mut a = [ap[0] + c[0], ap[1] + c[1]];
        let uv = data.aba_uvec[i];
        let qdd = (data.aba_u[i] - uv[0].dot(&a[0]) - uv[1].dot(&a[1])) / data.aba_d[i];
        data.qdd[i] = qdd;
        if k.revolute {
            a[0] += k.s * qdd;
        } else {
            a[1] += k.s * qdd;
        }
        data.aba_a[i] = a;
    }
    &data.qdd
}

/// ABA over every joint type (Featherstone 2008 table 7.1) with 6 x 6
/// articulated inertias and a joint's `nv x nv` block `D = S^T U`:
/// `U = I^A S`, `u = tau - S^T p^A`, `I^a = I^A - U D^-1 U^T`,
/// `p^a = p^A + I^a c + U D^-1 u`; then `qdd = D^-1 (u - U^T a')` with
/// `a' = X a_p + c`. For a singular `D` the result is not finite.
fn aba_general(model: &Model, data: &mut Data, q: &[f64], qd: &[f64], tau: &[f64]) {
    let records = &model.records;
    for (i, r) in records.iter().enumerate() {
        let m = r.motion(q, qd);
        let x = r.t_pj * m.t;
        let mut vj = [0.0; 6];
        let nv = r.coordinates(qd, &mut vj);
        let mut sv = V6::zeros();
        for c in 0..nv {
            sv += m.s.column(c) * vj[c];
        }
        let vp = match r.parent {
            Some(p) => data.gen_v[p],
            None => V6::zeros(),
        };
        let v = motion_to_body(&x, &vp) + sv;
        data.gen_c[i] = m.c + cross_motion(&v, &sv);
        let b = &r.inertia;
        let (hw, hv) = b.momentum(&ang(&v), &lin(&v));
        data.gen_pa[i] = cross_force(&v, &v6(&hw, &hv));
        data.gen_i[i] = inertia_matrix(b);
        data.gen_x[i] = x;
        data.gen_s[i] = m.s;
        data.gen_v[i] = v;
    }
    for i in (0..records.len()).rev() {
        let r = &records[i];
        let nv = r.nv();
        let s = data.gen_s[i];
        let ia = data.gen_i[i];
        let pa = data.gen_pa[i];
        let u_mat = ia * s;
        let mut d = [[0.0; 6]; 6];
        let mut u = [0.0; 6];
        for a in 0..nv {
            for b in 0..nv {
                d[a][b] = s.column(a).dot(&u_mat.column(b));
            }
            u[a] = tau[r.iv + a] - s.column(a).dot(&pa);
        }
        if r.kind.is_scalar() {
            d[0][0] += r.drive.armature();
            u[0] -= r.drive.friction(qd[r.iv]);
        }
        let dinv = small_inverse(&d, nv);
        data.gen_u[i] = u_mat;
        data.gen_dinv[i] = dinv;
        data.gen_uu[i] = u;
        if let Some(p) = r.parent {
            // U D^-1 (columns 0..nv), then I^a and p^a
            let mut ud = M6::zeros();
            for b in 0..nv {
                for a in 0..nv {
                    ud.set_column(b, &(ud.column(b) + u_mat.column(a) * dinv[(a, b)]));
                }
            }
            let mut ia2 = ia;
            let mut udu = V6::zeros();
            for b in 0..nv {
                ia2 -= ud.column(b) * u_mat.column(b).transpose();
                udu += ud.column(b) * u[b];
            }
            let pa2 = pa + ia2 * data.gen_c[i] + udu;
            let x = data.gen_x[i];
            let moved = inertia_to_parent(&x, &ia2);
            data.gen_i[p] += moved;
            data.gen_pa[p] += force_to_parent(&x, &pa2);
        }
    }
    let a0 = v6(&Vec3::zeros(), &-model.gravity());
    for (i, r) in records.iter().enumerate() {
        let nv = r.nv();
        let ap = match r.parent {
            Some(p) => data.gen_a[p],
            None => a0,
        };
        let mut a = motion_to_body(&data.gen_x[i], &ap) + data.gen_c[i];
        let u_mat = &data.gen_u[i];
        let mut rhs = [0.0; 6];
        for b in 0..nv {
            rhs[b] = data.gen_uu[i][b] - u_mat.column(b).dot(&a);
        }
        for b in 0..nv {
            let mut qdd = 0.0;
            for c in 0..nv {
                qdd += data.gen_dinv[i][(b, c)] * rhs[c];
            }
            data.qdd[r.iv + b] = qdd;
            a += data.gen_s[i].column(b) * qdd;
        }
        data.gen_a[i] = a;
    }
}

/// The inverse of the leading `n x n` block of `d` (symmetric positive
/// definite) by Cholesky, in the leading block of the result; NaN where `d`
/// is not positive definite.
fn small_inverse(d: &[[f64; 6]; 6], n: usize) -> M6 {
    // L L^T = d
    let mut l = [[0.0; 6]; 6];
    for j in 0..n {
        let mut s = d[j][j];
        for k in 0..j {
            s -= l[j][k] * l[j][k];
        }
        let djj = if s > 0.0 { s.sqrt() } else { f64::NAN };
        l[j][j] = djj;
        for i in j + 1..n {
            let mut s = d[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            l[i][j] = s / djj;
        }
    }
    // columns of d^-1: solve L L^T x = e_c
    let mut out = M6::zeros();
    for c in 0..n {
        let mut y = [0.0; 6];
        for i in 0..n {
            let mut s = if i == c { 1.0 } else { 0.0 };
            for k in 0..i {
                s -= l[i][k] * y[k];
            }
            y[i] = s / l[i][i];
        }
        for i in (0..n).rev() {
            let mut s = y[i];
            for k in i + 1..n {
                s -= l[k][i] * out[(k, c)];
            }
            out[(i, c)] = s / l[i][i];
        }
    }
    out
}

/// Forward dynamics through the mass matrix: `M(q) qdd = tau - nle(q, qd)`
/// with M from [`crba`] and `nle = rnea(q, qd, 0)`, solved by an in-place
/// Cholesky factorisation `M = L L^T` (Golub & Van Loan 4e, alg. 4.2.1).
/// Writes and returns `data.qdd` (also fills `data.mass_matrix` and
/// `data.tau` with the nonlinear effects). Cost O(n^3); no allocation.
/// For an M(q) that is not positive definite the result is not finite.
///
/// # Panics
/// If `q` is not of length `model.nq()` or another slice not of length
/// `model.nv()`.
pub fn forward_dynamics_cholesky<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> &'a DVec {
    let n = model.nv();
    assert_eq!(
        tau.len(),
        n,
        "forward_dynamics_cholesky: tau has the wrong length"
    );
    crba(model, data, q);
    nonlinear_effects(model, data, q, qd);
    for i in 0..n {
        data.rhs[i] = tau[i] - data.tau[i];
    }
    let l = &mut data.chol;
    l.copy_from(&data.mass_matrix);
    for j in 0..n {
        let mut d = l[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        let d = if d > 0.0 { d.sqrt() } else { f64::NAN };
        l[(j, j)] = d;
        for i in j + 1..n {
            let mut s = l[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s / d;
        }
    }
    // L y = rhs, then L^T qdd = y
    for i in 0..n {
        let mut s = data.rhs[i];
        for k in 0..i {
            s -= l[(i, k)] * data.rhs[k];
        }
        data.rhs[i] = s / l[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = data.rhs[i];
        for k in i + 1..n {
            s -= l[(k, i)] * data.qdd[k];
        }
        data.qdd[i] = s / l[(i, i)];
    }
    &data.qdd
}
