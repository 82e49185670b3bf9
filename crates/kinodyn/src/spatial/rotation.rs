//! Rotation representations: angle-axis (eq 4 of the report), unit
//! quaternion, and roll-pitch-yaw. Each converts from a rotation matrix
//! robustly (no division by `sin(angle)`) and back.

use crate::math::{Mat3, Vec3, sin_cos, skew};
use serde::{Deserialize, Serialize};

/// Rotation by `angle` about the unit `axis` (Rodrigues' formula,
/// `R = I + sin(a) [k]x + (1 - cos(a)) [k]x^2`); exact at multiples of 90 deg.
pub fn rotation_about(axis: &Vec3, angle: f64) -> Mat3 {
    let (s, c) = sin_cos(angle);
    let k = skew(axis);
    Mat3::identity() + k * s + k * k * (1.0 - c)
}

/// A unit quaternion `w + x i + y j + z k` with `w >= 0`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// Scalar part, `cos(angle / 2)`, never negative.
    pub w: f64,
    /// Vector part x.
    pub x: f64,
    /// Vector part y.
    pub y: f64,
    /// Vector part z.
    pub z: f64,
}

impl Quaternion {
    /// The quaternion of a rotation matrix, by Shepperd's method: the largest of
    /// `w, x, y, z` is found from the trace and diagonal first, then the others
    /// from off-diagonal sums, so no step divides by a small number.
    pub fn from_rotation(r: &Mat3) -> Self {
        let tr = r.trace();
        let (d0, d1, d2) = (r[(0, 0)], r[(1, 1)], r[(2, 2)]);
        let (w, x, y, z);
        if tr >= d0 && tr >= d1 && tr >= d2 {
            let s = (1.0 + tr).sqrt() * 2.0; // 4w
            w = 0.25 * s;
            x = (r[(2, 1)] - r[(1, 2)]) / s;
            y = (r[(0, 2)] - r[(2, 0)]) / s;
            z = (r[(1, 0)] - r[(0, 1)]) / s;
        } else if d0 >= d1 && d0 >= d2 {
            let s = (1.0 + d0 - d1 - d2).sqrt() * 2.0; // 4x
            w = (r[(2, 1)] - r[(1, 2)]) / s;
            x = 0.25 * s;
            y = (r[(0, 1)] + r[(1, 0)]) / s;
            z = (r[(0, 2)] + r[(2, 0)]) / s;
        } else if d1 >= d2 {
            let s = (1.0 + d1 - d0 - d2).sqrt() * 2.0; // 4y
            w = (r[(0, 2)] - r[(2, 0)]) / s;
            x = (r[(0, 1)] + r[(1, 0)]) / s;
            y = 0.25 * s;
            z = (r[(1, 2)] + r[(2, 1)]) / s;
        } else {
            let s = (1.0 + d2 - d0 - d1).sqrt() * 2.0; // 4z
            w = (r[(1, 0)] - r[(0, 1)]) / s;
            x = (r[(0, 2)] + r[(2, 0)]) / s;
            y = (r[(1, 2)] + r[(2, 1)]) / s;
            z = 0.25 * s;
        }
        let n = (w * w + x * x + y * y + z * z).sqrt();
        let sign = if w < 0.0 { -1.0 } else { 1.0 };
        let q = Quaternion {
            w: sign * w / n,
            x: sign * x / n,
            y: sign * y / n,
            z: sign * z / n,
        };
        // -0.0 prints badly; a zero part is +0.
        Quaternion {
            w: q.w + 0.0,
            x: q.x + 0.0,
            y: q.y + 0.0,
            z: q.z + 0.0,
        }
    }

    /// The rotation matrix of this (normalised) quaternion.
    pub fn to_rotation(&self) -> Mat3 {
        let n = (self.w * self.w + self.x * self.x + self.y * self.y + self.z * self.z).sqrt();
        let (w, x, y, z) = (self.w / n, self.x / n, self.y / n, self.z / n);
        Mat3::new(
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        )
    }

    /// `[w, x, y, z]`.
    pub fn to_array(&self) -> [f64; 4] {
        [self.w, self.x, self.y, self.z]
    }
}

/// Rotation as an angle in `[0, pi]` about a unit axis (the report's eq 4:
/// `cos(angle) = (tr R - 1) / 2`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AngleAxis {
    /// Rotation angle in radians, in `[0, pi]`.
    pub angle: f64,
    /// Unit axis. At angle 0 the axis is undefined and reported as `(0, 0, 1)`.
    pub axis: [f64; 3],
}

impl AngleAxis {
    /// The angle-axis of a rotation matrix, through its quaternion
    /// (`angle = 2 atan2(|v|, w)`), which stays accurate at angle 0 and pi where
    /// the textbook `axis = vee(R - R^T) / (2 sin(angle))` divides by zero.
    pub fn from_rotation(r: &Mat3) -> Self {
        let q = Quaternion::from_rotation(r);
        let v = Vec3::new(q.x, q.y, q.z);
        let s = v.norm();
        if s == 0.0 {
            return AngleAxis {
                angle: 0.0,
                axis: [0.0, 0.0, 1.0],
            };
        }
        let angle = 2.0 * s.atan2(q.w);
        let k = v / s;
        AngleAxis {
            angle,
            axis: [k.x + 0.0, k.y + 0.0, k.z + 0.0],
        }
    }

    /// The rotation matrix `rot(axis, angle)`.
    pub fn to_rotation(&self) -> Mat3 {
        let k = Vec3::from(self.axis);
        rotation_about(&(k / k.norm()), self.angle)
    }

    /// The rotation vector `angle * axis` (the log map of SO(3)).
    pub fn rotation_vector(&self) -> Vec3 {
        Vec3::from(self.axis) * self.angle
    }
}

/// Roll-pitch-yaw angles: `R = Rz(yaw) Ry(pitch) Rx(roll)` (rotations about
/// the fixed x, y, z axes in that order; the URDF/ROS `rpy` convention).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Rpy {
    /// Rotation about x, radians.
    pub roll: f64,
    /// Rotation about y, radians, in `[-pi/2, pi/2]`.
    pub pitch: f64,
    /// Rotation about z, radians.
    pub yaw: f64,
}

impl Rpy {
    /// The angles of a rotation matrix. At gimbal lock (`|pitch| = pi/2`),
    /// roll is set to 0 and yaw carries the whole rotation about z.
    pub fn from_rotation(r: &Mat3) -> Self {
        let cp = (r[(0, 0)] * r[(0, 0)] + r[(1, 0)] * r[(1, 0)]).sqrt();
        let pitch = (-r[(2, 0)]).atan2(cp);
        if cp > 1e-12 {
            Rpy {
                roll: r[(2, 1)].atan2(r[(2, 2)]) + 0.0,
                pitch: pitch + 0.0,
                yaw: r[(1, 0)].atan2(r[(0, 0)]) + 0.0,
            }
        } else {
            Rpy {
                roll: 0.0,
                pitch: pitch + 0.0,
                yaw: (-r[(0, 1)]).atan2(r[(1, 1)]) + 0.0,
            }
        }
    }

    /// `Rz(yaw) Ry(pitch) Rx(roll)`.
    pub fn to_rotation(&self) -> Mat3 {
        let rx = rotation_about(&Vec3::x(), self.roll);
        let ry = rotation_about(&Vec3::y(), self.pitch);
        let rz = rotation_about(&Vec3::z(), self.yaw);
        rz * ry * rx
    }

    /// `[roll, pitch, yaw]`.
    pub fn to_array(&self) -> [f64; 3] {
        [self.roll, self.pitch, self.yaw]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use std::f64::consts::PI;

    fn random_rotation(rng: &mut impl Rng) -> Mat3 {
        let axis = Vec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        rotation_about(&axis.normalize(), rng.random_range(-PI..PI))
    }

    #[test]
    fn round_trips_on_random_rotations() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..1000 {
            let r = random_rotation(&mut rng);
            assert!(
                (Quaternion::from_rotation(&r).to_rotation() - r)
                    .abs()
                    .max()
                    < 1e-14
            );
            assert!((AngleAxis::from_rotation(&r).to_rotation() - r).abs().max() < 1e-14);
            assert!((Rpy::from_rotation(&r).to_rotation() - r).abs().max() < 1e-14);
        }
    }

    #[test]
    fn angle_axis_is_robust_at_zero_and_pi() {
        let aa = AngleAxis::from_rotation(&Mat3::identity());
        assert_eq!(aa.angle, 0.0);
        for axis in [
            Vec3::x(),
            Vec3::y(),
            Vec3::z(),
            Vec3::new(1.0, -2.0, 0.5).normalize(),
        ] {
            for angle in [PI, PI - 1e-9, 1e-9] {
                let r = rotation_about(&axis, angle);
                let aa = AngleAxis::from_rotation(&r);
                assert!((aa.angle - angle).abs() < 1e-12, "{angle} -> {}", aa.angle);
                let k = Vec3::from(aa.axis);
                // at pi, axis and -axis are the same rotation
                assert!((k - axis).norm() < 1e-7 || (angle == PI && (k + axis).norm() < 1e-7));
                assert!((aa.to_rotation() - r).abs().max() < 1e-14);
            }
        }
    }

    #[test]
    fn rpy_at_gimbal_lock() {
        for pitch in [PI / 2.0, -PI / 2.0] {
            let r = Rpy {
                roll: 0.3,
                pitch,
                yaw: -0.7,
            }
            .to_rotation();
            let rpy = Rpy::from_rotation(&r);
            assert!((rpy.to_rotation() - r).abs().max() < 1e-12);
            assert!((rpy.pitch - pitch).abs() < 1e-7);
        }
    }
}
