//! Forward dynamics: the articulated-body algorithm (Featherstone 1983;
//! *Rigid Body Dynamics Algorithms* 2008, sec. 7.3, table 7.1), and the
//! mass-matrix route `M qdd = tau - C qd - g` by Cholesky.
//!
//! Spatial vectors are `[angular; linear]` in body axes at the body origin.
//! Symbols as in Featherstone: `x` the parent-to-body motion transform, `c`
//! the velocity-product acceleration, `ia`/`pa` articulated inertia and bias
//! force, `uvec = ia s`, `d = s^T uvec (+ armature)`, `u = tau - s^T pa`.

use super::{crba, nonlinear_effects, parent_body_transforms, subspace};
use crate::data::Data;
use crate::math::{DVec, skew};
use crate::model::Model;
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// The spatial motion transform from the parent's coordinates to the body's,
/// for a body at pose `(r, p)` in its parent: `[[R^T, 0], [-R^T [p]x, R^T]]`.
fn motion_transform(r: &Matrix3<f64>, p: &Vector3<f64>) -> Matrix6<f64> {
    let rt = r.transpose();
    let mut x = Matrix6::zeros();
    x.fixed_view_mut::<3, 3>(0, 0).copy_from(&rt);
    x.fixed_view_mut::<3, 3>(3, 3).copy_from(&rt);
    x.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-rt * skew(p)));
    x
}

/// Motion cross product `v x m` (Featherstone eq 2.31).
fn cross_motion(v: &Vector6<f64>, m: &Vector6<f64>) -> Vector6<f64> {
    let (w, vl) = (v.fixed_rows::<3>(0), v.fixed_rows::<3>(3));
    let (mw, mv) = (m.fixed_rows::<3>(0), m.fixed_rows::<3>(3));
    let a = w.cross(&mw);
    let b = w.cross(&mv) + vl.cross(&mw);
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

/// Force cross product `v x* f` (Featherstone eq 2.32).
fn cross_force(v: &Vector6<f64>, f: &Vector6<f64>) -> Vector6<f64> {
    let (w, vl) = (v.fixed_rows::<3>(0), v.fixed_rows::<3>(3));
    let (fn_, ff) = (f.fixed_rows::<3>(0), f.fixed_rows::<3>(3));
    let a = w.cross(&fn_) + vl.cross(&ff);
    let b = w.cross(&ff);
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

fn subspace6(model: &Model, i: usize) -> Vector6<f64> {
    let (w, v) = subspace(model, i);
    Vector6::new(w.x, w.y, w.z, v.x, v.y, v.z)
}

/// Forward dynamics by the articulated-body algorithm: the joint
/// accelerations `qdd` with `M(q) qdd + C(q, qd) qd + g(q) + friction(qd) = tau`.
///
/// Inputs length `n = model.dof()`, SI. Writes and returns `data.qdd`. Cost
/// O(n); no allocation. For a singular M(q) (see
/// [`check_mass`](super::check_mass)) the result is not finite.
///
/// # Panics
/// If a slice is not of length `model.dof()`.
pub fn aba<'a>(model: &Model, data: &'a mut Data, q: &[f64], qd: &[f64], tau: &[f64]) -> &'a DVec {
    let n = model.dof();
    assert!(
        qd.len() == n && tau.len() == n,
        "aba: qd or tau has the wrong length"
    );
    parent_body_transforms(model, data, q);
    // pass 1: velocities, velocity-product accelerations, rigid-body inertias and bias forces
    for i in 0..n {
        let t = data.t_parent_body[i];
        let x = motion_transform(&t.rotation, &t.translation);
        let s = subspace6(model, i);
        let vj = s * qd[i];
        let v = match model.joints()[i].parent {
            Some(p) => x * data.aba_a[p] + vj,
            None => vj,
        };
        // aba_a holds velocities during this pass; accelerations in pass 3
        data.aba_a[i] = v;
        data.aba_c[i] = cross_motion(&v, &vj);
        let ib = model.body_inertia(i).to_matrix6();
        data.aba_ia[i] = ib;
        data.aba_pa[i] = cross_force(&v, &(ib * v));
        data.aba_x[i] = x;
    }
    // pass 2: articulated inertias, tip to base
    for i in (0..n).rev() {
        let s = subspace6(model, i);
        let drive = &model.joints()[i].drive;
        let uvec = data.aba_ia[i] * s;
        let d = s.dot(&uvec) + drive.armature();
        let u = tau[i] - drive.friction(qd[i]) - s.dot(&data.aba_pa[i]);
        data.aba_uvec[i] = uvec;
        data.aba_d[i] = d;
        data.aba_u[i] = u;
        if let Some(p) = model.joints()[i].parent {
            let ia = data.aba_ia[i] - uvec * uvec.transpose() / d;
            let pa = data.aba_pa[i] + ia * data.aba_c[i] + uvec * (u / d);
            let x = data.aba_x[i];
            data.aba_ia[p] += x.transpose() * ia * x;
            data.aba_pa[p] += x.transpose() * pa;
        }
    }
    // pass 3: accelerations, base to tip; gravity as a base acceleration -g
    let g = model.gravity();
    let a0 = Vector6::new(0.0, 0.0, 0.0, -g.x, -g.y, -g.z);
    for i in 0..n {
        let s = subspace6(model, i);
        let x = data.aba_x[i];
        let ap = match model.joints()[i].parent {
            Some(p) => x * data.aba_a[p],
            None => x * a0,
        };
        let a_prime = ap + data.aba_c[i];
        let qdd = (data.aba_u[i] - data.aba_uvec[i].dot(&a_prime)) / data.aba_d[i];
        data.qdd[i] = qdd;
        data.aba_a[i] = a_prime + s * qdd;
    }
    &data.qdd
}

/// Forward dynamics through the mass matrix: `M(q) qdd = tau - nle(q, qd)`
/// with M from [`crba`] and `nle = rnea(q, qd, 0)`, solved by an in-place
/// Cholesky factorisation `M = L L^T` (Golub & Van Loan 4e, alg. 4.2.1).
/// Writes and returns `data.qdd` (also fills `data.mass_matrix` and
/// `data.tau` with the nonlinear effects). Cost O(n^3); no allocation.
/// For an M(q) that is not positive definite the result is not finite.
///
/// # Panics
/// If a slice is not of length `model.dof()`.
pub fn forward_dynamics_cholesky<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> &'a DVec {
    let n = model.dof();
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
