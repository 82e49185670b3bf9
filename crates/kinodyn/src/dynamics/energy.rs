//! Kinetic and potential energy of the robot.

use crate::data::Data;
use crate::kinematics::fk;
use crate::math::Vec3;
use crate::model::Model;
use crate::spatial::real::Pose;

/// Kinetic energy `1/2 qd^T M(q) qd`, computed from the body velocities
/// (`w`, and `v` of the body origin, body axes; Featherstone 2008 eq. 2.76):
/// `sum_i 1/2 (w^T i_o w + 2 v . (w x h) + m v . v)` plus the rotors'
/// `1/2 armature qd^2`. J. Cost O(n), no allocation.
///
/// # Panics
/// If `q` is not of length `model.nq()` or another slice not of length
/// `model.nv()`.
pub fn kinetic_energy(model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) -> f64 {
    assert!(
        q.len() == model.nq() && qd.len() == model.nv(),
        "kinetic_energy: q or qd has the wrong length"
    );
    let zeros = std::mem::take(&mut data.zeros);
    let mut e = 0.0;
    for (i, k) in model.kin.iter().enumerate() {
        let joint = Pose::splat(&k.t_pj.t);
        let (t, joint_velocity) = match &k.jcalc {
            None => {
                let qi = q[k.iq];
                (
                    k.body_pose::<f64, false>(&joint, q, qi, k.sin_cos_of(qi)),
                    None,
                )
            }
            Some(g) => {
                let (m, v, _) = k.jcalc_motion(g, q, qd, zeros.as_slice());
                (joint.compose(&m), Some(v))
            }
        };
        let t = t.to_se3();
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
        let rate = match (joint_velocity, &k.jcalc) {
            (Some([wj, uj]), Some(g)) => {
                w += wj.to_vec3();
                v += uj.to_vec3();
                g.kind.is_scalar().then(|| g.scale() * qd[k.iv])
            }
            _ => {
                if k.revolute {
                    w += k.s * qd[k.iv];
                } else {
                    v += k.s * qd[k.iv];
                }
                Some(qd[k.iv])
            }
        };
        data.w[i] = w;
        data.v[i] = v;
        let b = &k.inertia;
        e += 0.5 * w.dot(&(b.i_o * w)) + v.dot(&w.cross(&b.h)) + 0.5 * b.mass * v.dot(&v);
        if let Some(rate) = rate {
            e += 0.5 * k.armature * rate * rate;
        }
    }
    data.zeros = zeros;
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
