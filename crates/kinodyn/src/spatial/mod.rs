//! Rigid-body poses and rotation representations.
//!
//! Poses are named `t_a_b`: the pose of frame `b` expressed in frame `a`, so
//! that `p_a = t_a_b * p_b` and `t_a_c = t_a_b * t_b_c`.

pub(crate) mod elementary;
mod inertia;
pub(crate) mod motion;
pub(crate) mod real;
mod rotation;
mod se3;

pub use inertia::{Inertial, RigidInertia};

pub use rotation::{AngleAxis, Quaternion, Rpy, rotation_about};
pub use se3::Se3;
