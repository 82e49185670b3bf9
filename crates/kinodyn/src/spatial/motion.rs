//! Spatial vectors as 6-vectors `[angular; linear]` and spatial inertias as
//! 6 x 6 matrices, with the cross products and frame changes of Featherstone,
//! *Rigid Body Dynamics Algorithms* (2008), secs. 2.8–2.13: what the
//! algorithms over every joint type are written in.
//!
//! A motion vector `[w; v]` in a frame is the angular velocity and the
//! velocity of the point at the frame's origin, in the frame's axes; a force
//! vector `[n; f]` the moment about the origin and the force. `x` below is a
//! body's pose in its parent (`R` the body's axes in the parent, `p` its
//! origin).

use crate::math::{Vec3, skew};
use crate::spatial::{RigidInertia, Se3};

/// A spatial motion or force vector, `[angular; linear]`.
pub(crate) type V6 = nalgebra::Vector6<f64>;
/// A spatial inertia or a 6 x 6 operator on spatial vectors.
pub(crate) type M6 = nalgebra::Matrix6<f64>;

#[inline]
pub(crate) fn v6(a: &Vec3, l: &Vec3) -> V6 {
    V6::new(a.x, a.y, a.z, l.x, l.y, l.z)
}

#[inline]
pub(crate) fn ang(m: &V6) -> Vec3 {
    Vec3::new(m[0], m[1], m[2])
}

#[inline]
pub(crate) fn lin(m: &V6) -> Vec3 {
    Vec3::new(m[3], m[4], m[5])
}

/// A body's force vector in its parent's frame: `[R n + p x R f; R f]`.
#[inline]
pub(crate) fn force_to_parent(x: &Se3, f: &V6) -> V6 {
    let rf = x.rotation * lin(f);
    v6(&(x.rotation * ang(f) + x.translation.cross(&rf)), &rf)
}

/// The motion transform from the parent to the body as a matrix,
/// `X = [[R^T, 0], [-R^T [p]x, R^T]]` (eq. 2.24 with `E = R^T`).
pub(crate) fn motion_matrix(x: &Se3) -> M6 {
    let rt = x.rotation.transpose();
    let mut m = M6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&rt);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&rt);
    m.fixed_view_mut::<3, 3>(3, 0)
        .copy_from(&(-rt * skew(&x.translation)));
    m
}

/// A body's spatial inertia (or articulated inertia) in its parent's frame,
/// `X^T I X` (eq. 2.66 for a rigid inertia, 7.39 for an articulated one).
pub(crate) fn inertia_to_parent(x: &Se3, i: &M6) -> M6 {
    let m = motion_matrix(x);
    m.transpose() * i * m
}

/// The 6 x 6 form `[[i_o, [h]x], [[h]x^T, m 1]]` of a rigid inertia.
pub(crate) fn inertia_matrix(b: &RigidInertia) -> M6 {
    b.to_matrix6()
}
