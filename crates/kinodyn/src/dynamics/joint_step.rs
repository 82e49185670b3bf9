//! A joint's parent-to-body transform at `q` as the elementary turns of
//! [`spatial::elementary`](crate::spatial::elementary), and its motion
//! subspace's projection `S^T f`: what CRBA and ABA read off the model's
//! per-joint records (kept here, so `spatial` does not import `model`).

use crate::math::{Vec3, sin_cos};
use crate::model::kin::{FixedRotation, KinJoint};
use crate::spatial::elementary::{Pair, Step, Turn};

/// `S^T f` for joint `k`'s motion subspace `S` (a force's component along
/// the joint: the joint force of CRBA's entries and ABA's `u`).
#[inline(always)]
pub(crate) fn subspace_dot(k: &KinJoint, f: &Pair) -> f64 {
    if k.revolute {
        k.sign * f[0].z
    } else {
        k.sign * f[1].z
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
            Step {
                motion: Turn::Z { c, s },
                fixed,
                p: k.t_pj.t.translation,
            }
        } else {
            Step {
                motion: Turn::Identity,
                fixed,
                p: k.t_pj.t.translation + fixed.apply(&(Vec3::z() * theta)),
            }
        }
    }
}
