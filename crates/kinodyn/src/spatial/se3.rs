//! `Se3`: a rigid transform stored as rotation + translation (never a 4 x 4 product).

use crate::math::{Mat3, Mat4, Vec3, sin_cos};

/// A rigid-body pose `t_a_b`: rotation `R_a_b` (columns = b's axes in a) and
/// translation `p_a_b` (b's origin in a). Acts on points as `R p + t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Se3 {
    /// Rotation matrix, orthonormal with determinant +1.
    pub rotation: Mat3,
    /// Translation, metres.
    pub translation: Vec3,
}

impl Default for Se3 {
    fn default() -> Self {
        Self::identity()
    }
}

impl Se3 {
    /// The identity pose.
    pub fn identity() -> Self {
        Se3 {
            rotation: Mat3::identity(),
            translation: Vec3::zeros(),
        }
    }

    /// A pose from its parts.
    pub fn new(rotation: Mat3, translation: Vec3) -> Self {
        Se3 {
            rotation,
            translation,
        }
    }

    /// A pure translation.
    pub fn from_translation(translation: Vec3) -> Self {
        Se3 {
            rotation: Mat3::identity(),
            translation,
        }
    }

    /// A pure rotation.
    pub fn from_rotation(rotation: Mat3) -> Self {
        Se3 {
            rotation,
            translation: Vec3::zeros(),
        }
    }

    /// Rotation about x by `angle` (radians); exact at multiples of 90 deg.
    pub fn rot_x(angle: f64) -> Self {
        let (s, c) = sin_cos(angle);
        Self::from_rotation(Mat3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c))
    }

    /// Rotation about y by `angle` (radians); exact at multiples of 90 deg.
    pub fn rot_y(angle: f64) -> Self {
        let (s, c) = sin_cos(angle);
        Self::from_rotation(Mat3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c))
    }

    /// Rotation about z by `angle` (radians); exact at multiples of 90 deg.
    pub fn rot_z(angle: f64) -> Self {
        let (s, c) = sin_cos(angle);
        Self::from_rotation(Mat3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0))
    }

    /// Translation along x.
    pub fn trans_x(d: f64) -> Self {
        Self::from_translation(Vec3::new(d, 0.0, 0.0))
    }

    /// Translation along z.
    pub fn trans_z(d: f64) -> Self {
        Self::from_translation(Vec3::new(0.0, 0.0, d))
    }

    /// The inverse pose `t_b_a` of `t_a_b`.
    pub fn inverse(&self) -> Self {
        let rt = self.rotation.transpose();
        Se3 {
            rotation: rt,
            translation: -(rt * self.translation),
        }
    }

    /// Maps a point of frame b into frame a.
    pub fn transform_point(&self, p: &Vec3) -> Vec3 {
        self.rotation * p + self.translation
    }

    /// Maps a direction of frame b into frame a (rotation only).
    pub fn transform_vector(&self, v: &Vec3) -> Vec3 {
        self.rotation * v
    }

    /// The 4 x 4 homogeneous matrix `[R p; 0 1]`.
    pub fn to_homogeneous(&self) -> Mat4 {
        let mut m = Mat4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.translation);
        m
    }

    /// The pose of a 4 x 4 homogeneous matrix (the bottom row is not checked).
    pub fn from_homogeneous(m: &Mat4) -> Self {
        Se3 {
            rotation: m.fixed_view::<3, 3>(0, 0).into_owned(),
            translation: m.fixed_view::<3, 1>(0, 3).into_owned(),
        }
    }

    /// Largest absolute entry difference of rotations and of translations.
    pub fn max_abs_diff(&self, other: &Se3) -> f64 {
        let r = (self.rotation - other.rotation).abs().max();
        let t = (self.translation - other.translation).abs().max();
        r.max(t)
    }
}

impl std::ops::Mul for Se3 {
    type Output = Se3;
    /// `t_a_c = t_a_b * t_b_c`.
    fn mul(self, rhs: Se3) -> Se3 {
        Se3 {
            rotation: self.rotation * rhs.rotation,
            translation: self.rotation * rhs.translation + self.translation,
        }
    }
}

impl std::ops::Mul<&Se3> for &Se3 {
    type Output = Se3;
    /// `t_a_c = t_a_b * t_b_c`.
    fn mul(self, rhs: &Se3) -> Se3 {
        *self * *rhs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_a_b_naming_composes_left_to_right() {
        // t_a_b: b is 1 m along a's x and rotated 90 deg about z.
        let t_a_b = Se3::trans_x(1.0) * Se3::rot_z(std::f64::consts::FRAC_PI_2);
        // a point 1 m along b's x is at (1, 1, 0) in a.
        let p_b = Vec3::new(1.0, 0.0, 0.0);
        let p_a = t_a_b.transform_point(&p_b);
        assert_eq!(p_a, Vec3::new(1.0, 1.0, 0.0));
        let back = t_a_b.inverse().transform_point(&p_a);
        assert!((back - p_b).norm() < 1e-15);
        let h = t_a_b.to_homogeneous();
        assert_eq!(Se3::from_homogeneous(&h), t_a_b);
    }
}
