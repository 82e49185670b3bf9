//! Kinetic and potential energy of the robot.

use super::parent_body_transforms;
use crate::data::Data;
use crate::kinematics::fk;
use crate::math::Vec3;
use crate::model::Model;
use crate::spatial::motion::{V6, ang, lin, motion_to_body};

/// Kinetic energy `1/2 qd^T M(q) qd`, computed from the body velocities:
/// `sum_i 1/2 (w^T i_o w + 2 v . (w x h) + m v . v)` plus the rotors'
/// `1/2 armature qd^2`. J. Cost O(n), no allocation.
///
/// # Panics
/// If `q` is not of length `model.nq()` or another slice not of length
/// `model.nv()`.
pub fn kinetic_energy(model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) -> f64 {
    let n = model.dof();
    assert_eq!(qd.len(), n, "kinetic_energy: qd has the wrong length");
    if model.general {
        return kinetic_energy_general(model, data, q, qd);
    }
    parent_body_transforms(model, data, q);
    let mut e = 0.0;
    for (i, k) in model.kin[..n].iter().enumerate() {
        let t = data.t_parent_body[i];
        let (mut w, mut v) = match k.parent {
            Some(p) => {
                let (wp, vp) = (data.w[p], data.v[p]);
                (
                    t.rotation.tr_mul(&wp),
                    t.rotation.tr_mul(&(vp + wp.cross(&t.translation))),
                )
            }
            None => (Vec3::zeros(), Vec3::zeros()),
        };
        if k.revolute {
            w += k.s * qd[i];
        } else {
            v += k.s * qd[i];
        }
        data.w[i] = w;
        data.v[i] = v;
        let b = &k.inertia;
        e += 0.5 * w.dot(&(b.i_o * w)) + v.dot(&w.cross(&b.h)) + 0.5 * b.mass * v.dot(&v);
        e += 0.5 * k.armature * qd[i] * qd[i];
    }
    e
}

/// Potential energy in gravity, `-sum_i m_i g . c_i` (c_i the world centre
/// of mass of link i), zero at the world origin, J. Runs `fk`.
///
/// # Panics
/// If `q.len() != model.dof()`.
pub fn potential_energy(model: &Model, data: &mut Data, q: &[f64]) -> f64 {
    fk::fk(model, data, q);
    let g = model.gravity();
    (0..model.n_joints())
        .map(|i| {
            let b = model.link_inertial(i);
            -b.mass * g.dot(&data.t_world_link[i].transform_point(&b.com))
        })
        .sum()
}

/// [`kinetic_energy`] over every joint type: `sum_i 1/2 v_i . I_i v_i` with
/// the spatial body velocities `v_i = X_i v_p + S_i qd_i`, plus the rotors'.
fn kinetic_energy_general(model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) -> f64 {
    assert_eq!(
        q.len(),
        model.nq(),
        "kinetic_energy: q has the wrong length"
    );
    let mut e = 0.0;
    for (i, r) in model.records.iter().enumerate() {
        let m = r.motion_at(q);
        let x = r.t_pj * m.t;
        let mut vj = [0.0; 6];
        let nv = r.coordinates(qd, &mut vj);
        let mut v = match r.parent {
            Some(p) => motion_to_body(&x, &data.gen_v[p]),
            None => V6::zeros(),
        };
        for c in 0..nv {
            v += m.s.column(c) * vj[c];
        }
        data.gen_v[i] = v;
        let (hw, hv) = r.inertia.momentum(&ang(&v), &lin(&v));
        e += 0.5 * (ang(&v).dot(&hw) + lin(&v).dot(&hv));
        if r.kind.is_scalar() {
            e += 0.5 * r.drive.armature() * vj[0] * vj[0];
        }
    }
    e
}
