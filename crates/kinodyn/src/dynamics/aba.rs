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
use crate::model::joint::Jcalc;
use crate::model::kin::KinJoint;
use crate::spatial::elementary::{ArticulatedInertia, Pair, Step, Transport, Turn, with_transport};
use crate::spatial::motion::M6;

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
        aba_passes::<true>(model, data, q, qd, tau);
    } else {
        aba_passes::<false>(model, data, q, qd, tau);
    }
    &data.qdd
}

/// [`aba`]'s three passes; `GENERAL`: some joint is outside the z-axis
/// specialisation.
fn aba_passes<const GENERAL: bool>(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) {
    let n = model.kin.len();
    let kin = &model.kin[..];
    let zero = Vec3::zeros();
    // pass 1: velocities, velocity-product accelerations, rigid-body inertias and bias forces
    for i in 0..n {
        let k = &kin[i];
        if let Some(g) = k.jcalc.as_ref().filter(|_| GENERAL) {
            jcalc_velocity(k, g, i, data, q, qd);
            continue;
        }
        let step = Step::of_joint(k, q[k.iq]);
        data.aba_step[i] = step;
        let sq = k.s * qd[k.iv];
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
        if let Some(g) = k.jcalc.as_ref().filter(|_| GENERAL) {
            jcalc_articulated(k, g, i, data, qd, tau);
            continue;
        }
        let ia = data.aba_ia[i];
        let pa = data.aba_pa[i];
        // U = IA S, d = S^T U, u = tau - S^T pA
        let (uvec, d) = subspace_force(k, &ia);
        let d = d + k.armature;
        let u = tau[k.iv] - k.friction(qd[k.iv]) - subspace_dot(k, &pa);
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
        if let Some(g) = k.jcalc.as_ref().filter(|_| GENERAL) {
            jcalc_acceleration(k, g, i, data, a);
            continue;
        }
        let uv = data.aba_uvec[i];
        let qdd = (data.aba_u[i] - uv[0].dot(&a[0]) - uv[1].dot(&a[1])) / data.aba_d[i];
        data.qdd[k.iv] = qdd;
        if k.revolute {
            a[0] += k.s * qdd;
        } else {
            a[1] += k.s * qdd;
        }
        data.aba_a[i] = a;
    }
}

/// Column `c` of a motion subspace as a [`Pair`] `(angular, linear)`.
#[inline]
fn pair(s: &M6, c: usize) -> Pair {
    let col = s.column(c);
    [
        Vec3::new(col[0], col[1], col[2]),
        Vec3::new(col[3], col[4], col[5]),
    ]
}

#[inline]
fn dot(a: &Pair, b: &Pair) -> f64 {
    a[0].dot(&b[0]) + a[1].dot(&b[1])
}

/// [`aba`]'s pass 1 across a [`Jcalc`] joint `g` (joint `k`, body `i`):
/// `v = X v_p + S qd`, `c = c_J + v x S qd`, `p = v x* I v`, the motion
/// subspace kept in `data.gen_s[i]`.
#[inline(never)]
fn jcalc_velocity(k: &KinJoint, g: &Jcalc, i: usize, data: &mut Data, q: &[f64], qd: &[f64]) {
    let nv = g.nv();
    let m = g.motion(&q[k.iq..], &qd[k.iv..]);
    let x = k.t_pj.t * m.t;
    let step = Step {
        motion: Turn::General(x.rotation),
        fixed: Turn::Identity,
        p: x.translation,
    };
    let mut sv = [Vec3::zeros(); 2];
    for c in 0..nv {
        let s = pair(&m.s, c);
        sv = [sv[0] + s[0] * qd[k.iv + c], sv[1] + s[1] * qd[k.iv + c]];
    }
    let mut v = match k.parent {
        Some(p) => step.motion_to_body(&data.aba_a[p]),
        None => [Vec3::zeros(); 2],
    };
    v = [v[0] + sv[0], v[1] + sv[1]];
    // v x sv (Featherstone eq. 2.31)
    let cross = [v[0].cross(&sv[0]), v[0].cross(&sv[1]) + v[1].cross(&sv[0])];
    data.aba_c[i] = [
        Vec3::new(m.c[0], m.c[1], m.c[2]) + cross[0],
        Vec3::new(m.c[3], m.c[4], m.c[5]) + cross[1],
    ];
    data.aba_step[i] = step;
    data.aba_a[i] = v;
    let b = &k.inertia;
    let (hw, hv) = b.momentum(&v[0], &v[1]);
    data.aba_pa[i] = [v[0].cross(&hw) + v[1].cross(&hv), v[0].cross(&hv)];
    data.aba_ia[i] = ArticulatedInertia::rigid(b);
    data.gen_s[i] = m.s;
}

/// [`aba`]'s pass 2 across a [`Jcalc`] joint with `nv` columns: `U = I^A
/// S`, `D = S^T U` (+ armature), `u = tau - S^T p^A` (- friction), factored
/// as `D = L L^T`, `U' = U L^-T`, `u' = L^-1 u`, so `I^a = I^A - sum U'_c
/// U'_c^T` and `p^a = p^A + I^a c + sum U'_c u'_c` (eqs. 7.40-7.41); `U'`,
/// `u'`, `L` kept in `data.gen_u`, `gen_uu`, `gen_dinv` for pass 3. A
/// singular `D` makes the result not finite.
#[inline(never)]
fn jcalc_articulated(k: &KinJoint, g: &Jcalc, i: usize, data: &mut Data, qd: &[f64], tau: &[f64]) {
    let nv = g.nv();
    let ia = data.aba_ia[i];
    let pa = data.aba_pa[i];
    let s = data.gen_s[i];
    let mut uc = [[Vec3::zeros(); 2]; 6];
    let mut u = [0.0; 6];
    for c in 0..nv {
        uc[c] = ia.mul(&pair(&s, c));
        u[c] = tau[k.iv + c] - dot(&pair(&s, c), &pa);
    }
    let mut d = [[0.0; 6]; 6];
    for a in 0..nv {
        for b in 0..nv {
            d[a][b] = dot(&pair(&s, a), &uc[b]);
        }
    }
    if g.kind.is_scalar() {
        d[0][0] += k.armature;
        u[0] -= k.friction(qd[k.iv]);
    }
    // L L^T = D (Golub & Van Loan 4e, alg. 4.2.1), then U' and u'
    let mut l = [[0.0; 6]; 6];
    let (mut up, mut uu) = ([[Vec3::zeros(); 2]; 6], [0.0; 6]);
    for c in 0..nv {
        let mut e = d[c][c];
        for b in 0..c {
            e -= l[c][b] * l[c][b];
        }
        l[c][c] = if e > 0.0 { e.sqrt() } else { f64::NAN };
        for r in c + 1..nv {
            let mut e = d[r][c];
            for b in 0..c {
                e -= l[r][b] * l[c][b];
            }
            l[r][c] = e / l[c][c];
        }
        let (mut col, mut x) = (uc[c], u[c]);
        for b in 0..c {
            col = [col[0] - up[b][0] * l[c][b], col[1] - up[b][1] * l[c][b]];
            x -= l[c][b] * uu[b];
        }
        up[c] = [col[0] / l[c][c], col[1] / l[c][c]];
        uu[c] = x / l[c][c];
    }
    for c in 0..nv {
        let col = &mut data.gen_u[i].column_mut(c);
        for r in 0..3 {
            col[r] = up[c][0][r];
            col[r + 3] = up[c][1][r];
        }
        data.gen_uu[i][c] = uu[c];
        for b in 0..nv {
            data.gen_dinv[i][(c, b)] = l[c][b];
        }
    }
    if let Some(p) = k.parent {
        let mut ia2 = ia;
        let mut pa2 = pa;
        for c in 0..nv {
            ia2 = ia2.minus_outer(&up[c], 1.0);
        }
        let ic = ia2.mul(&data.aba_c[i]);
        pa2 = [pa2[0] + ic[0], pa2[1] + ic[1]];
        for c in 0..nv {
            pa2 = [pa2[0] + up[c][0] * uu[c], pa2[1] + up[c][1] * uu[c]];
        }
        let step = data.aba_step[i];
        data.aba_ia[p] += step.articulated_to_parent(&ia2);
        let fp = step.force_to_parent(&pa2);
        data.aba_pa[p][0] += fp[0];
        data.aba_pa[p][1] += fp[1];
    }
}

/// [`aba`]'s pass 3 across a [`Jcalc`] joint, from `a' = X a_p + c`:
/// `qdd = L^-T (u' - U'^T a')` (`= D^-1 (u - U^T a')`), `a = a' + S qdd`.
#[inline(never)]
fn jcalc_acceleration(k: &KinJoint, g: &Jcalc, i: usize, data: &mut Data, a: Pair) {
    let nv = g.nv();
    let l = &data.gen_dinv[i];
    let mut y = [0.0; 6];
    for c in 0..nv {
        let col = data.gen_u[i].column(c);
        let up = [
            Vec3::new(col[0], col[1], col[2]),
            Vec3::new(col[3], col[4], col[5]),
        ];
        y[c] = data.gen_uu[i][c] - dot(&up, &a);
    }
    let mut qdd = [0.0; 6];
    for c in (0..nv).rev() {
        let mut e = y[c];
        for b in c + 1..nv {
            e -= l[(b, c)] * qdd[b];
        }
        qdd[c] = e / l[(c, c)];
    }
    let mut a = a;
    for c in 0..nv {
        let s = pair(&data.gen_s[i], c);
        a = [a[0] + s[0] * qdd[c], a[1] + s[1] * qdd[c]];
        data.qdd[k.iv + c] = qdd[c];
    }
    data.aba_a[i] = a;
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
