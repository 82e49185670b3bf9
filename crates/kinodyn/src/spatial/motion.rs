//! Spatial vectors as 6-vectors `[angular; linear]` (Featherstone, *Rigid
//! Body Dynamics Algorithms*, 2008, sec. 2.8): how the joint model gives a
//! joint's motion subspace (6 x nv, in a 6 x 6 matrix) and its bias.
//!
//! A motion vector `[w; v]` in a frame is the angular velocity and the
//! velocity of the point at the frame's origin, in the frame's axes; a force
//! vector `[n; f]` the moment about the origin and the force.

use crate::math::Vec3;

/// A spatial motion or force vector, `[angular; linear]`.
pub(crate) type V6 = nalgebra::Vector6<f64>;
/// A spatial inertia or a 6 x 6 operator on spatial vectors.
pub(crate) type M6 = nalgebra::Matrix6<f64>;

#[inline]
pub(crate) fn v6(a: &Vec3, l: &Vec3) -> V6 {
    V6::new(a.x, a.y, a.z, l.x, l.y, l.z)
}
