//! A joint's parent-to-body transform at `q` as the elementary turns of
//! [`spatial::elementary`](crate::spatial::elementary), and its motion
//! subspace's projection `S^T f`: what CRBA and ABA read off the model's
//! per-joint records (kept here, so `spatial` does not import `model`).

use crate::math::sin_cos;
use crate::model::kin::{Axis, FixedRotation, KinJoint};
use crate::spatial::elementary::{Pair, Step, Turn};
use crate::spatial::rotation_about;

/// `S^T f` for joint `k`'s motion subspace `S` (a force's component along
/// the joint: the joint force of CRBA's entries and ABA's `u`).
#[inline(always)]
pub(crate) fn subspace_dot(k: &KinJoint, f: &Pair) -> f64 {
    match (k.revolute, k.axis) {
        (true, Axis::Z) => k.sign * f[0].z,
        (false, Axis::Z) => k.sign * f[1].z,
        (true, _) => k.s.dot(&f[0]),
        (false, _) => k.s.dot(&f[1]),
    }
}

impl Step {
    /// Joint `k` at position `q` (its body frame in the parent's body frame,
    /// in the world for a root joint): the same pose as `k.moved(&k.t_pj.t, q)`.
    #[inline(always)]
    pub(crate) fn of_joint(k: &KinJoint, q: f64) -> Self {
        let theta = k.sign * q + k.offset;
        let fixed = match k.t_pj.kind {
            FixedRotation::Identity => Turn::Identity,
            FixedRotation::X { c, s } => Turn::X { c, s },
            // two turns or an axis permutation: one general product
            FixedRotation::ZX { .. } | FixedRotation::Axes { .. } | FixedRotation::General => {
                Turn::General(k.t_pj.t.rotation)
            }
        };
        if k.revolute {
            let (s, c) = sin_cos(theta);
            let motion = match k.axis {
                Axis::X => Turn::X { c, s },
                Axis::Y => Turn::Y { c, s },
                Axis::Z => Turn::Z { c, s },
                Axis::General(a) => Turn::General(rotation_about(&a, theta)),
            };
            Step {
                motion,
                fixed,
                p: k.t_pj.t.translation,
            }
        } else {
            Step {
                motion: Turn::Identity,
                fixed,
                p: k.t_pj.t.translation + fixed.apply(&(k.axis.unit() * theta)),
            }
        }
    }
}
