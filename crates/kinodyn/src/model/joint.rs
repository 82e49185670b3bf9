//! The joint model: for each joint type its configuration size `nq`, its
//! velocity size `nv`, its motion as a function of `q` with its motion
//! subspace `S` and velocity-product bias `c_J` (Featherstone, *Rigid Body
//! Dynamics Algorithms*, 2008, sec. 4.4 and table 4.1: `jcalc`), and the
//! operations on its configuration manifold: integrate, difference,
//! neutral and random configurations (the Lie-group exponentials of
//! Solà, Deray & Atchuthan, "A micro Lie theory", 2018).
//!
//! Conventions, the same as Pinocchio's except for the quaternion order:
//! - velocities of multi-coordinate joints are in the body (child) frame:
//!   a free-flyer's `v = [vx, vy, vz, wx, wy, wz]` is the velocity of the
//!   body origin and the angular velocity, both in body axes;
//! - quaternions are stored `w, x, y, z` (as MuJoCo and Drake do; Pinocchio
//!   stores `x, y, z, w`): a free-flyer's `q = [x, y, z, qw, qx, qy, qz]`,
//!   a spherical joint's `q = [qw, qx, qy, qz]`;
//! - a planar joint moves in its joint frame's x-y plane:
//!   `q = [x, y, cos(theta), sin(theta)]`, `v = [vx, vy, wz]`;
//! - `S` and `c_J` are in body axes, as spatial vectors `[angular; linear]`.

use crate::math::{Mat3, Vec3, sin_cos, skew};
use crate::spatial::motion::{M6, V6, v6};
use crate::spatial::{AngleAxis, Quaternion, Se3, rotation_about};
use rand::Rng;

/// The type of a joint, with the parameters its motion needs beyond the
/// joint's `axis`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointKind {
    /// Rotation about the axis; one angle (rad).
    Revolute,
    /// Translation along the axis; one length (m).
    Prismatic,
    /// A screw: rotation about the axis by the angle and translation along
    /// it by `pitch` times the angle; one angle (rad).
    Helical {
        /// Translation per radian of rotation, m/rad.
        pitch: f64,
    },
    /// Rotation about the axis, then about `axis2` (in the frame after the
    /// first rotation), e.g. a Cardan joint; two angles (rad).
    Universal {
        /// The second axis, unit, in the frame after the first rotation.
        axis2: Vec3,
    },
    /// Any rotation about the joint origin (a ball joint): a unit
    /// quaternion, nq 4, nv 3.
    Spherical,
    /// Motion in the joint frame's x-y plane: nq 4 (`x, y, cos, sin`), nv 3.
    Planar,
    /// Any rigid motion (a floating base): position and unit quaternion,
    /// nq 7, nv 6.
    FreeFlyer,
    /// Any translation, no rotation: nq = nv = 3.
    Translation,
}

impl JointKind {
    /// The name in model files: `"revolute"`, `"prismatic"`, `"helical"`,
    /// `"universal"`, `"spherical"`, `"planar"`, `"free_flyer"`, `"translation"`.
    pub fn as_str(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Prismatic => "prismatic",
            JointKind::Helical { .. } => "helical",
            JointKind::Universal { .. } => "universal",
            JointKind::Spherical => "spherical",
            JointKind::Planar => "planar",
            JointKind::FreeFlyer => "free_flyer",
            JointKind::Translation => "translation",
        }
    }

    /// One letter for tables of joint types: R, P, H, U, S, E (planar), F, T.
    pub fn letter(self) -> char {
        match self {
            JointKind::Revolute => 'R',
            JointKind::Prismatic => 'P',
            JointKind::Helical { .. } => 'H',
            JointKind::Universal { .. } => 'U',
            JointKind::Spherical => 'S',
            JointKind::Planar => 'E',
            JointKind::FreeFlyer => 'F',
            JointKind::Translation => 'T',
        }
    }

    /// The motion of a one-coordinate joint by `value` (rad or m) about or
    /// along the unit `axis` (`jcalc`'s transform); the identity for a joint
    /// of more coordinates, which has no single motion value.
    pub fn motion(self, axis: &Vec3, value: f64) -> Se3 {
        if self.is_scalar() {
            jcalc(self, axis, 1.0, 0.0, &[value], &[0.0]).t
        } else {
            Se3::identity()
        }
    }

    /// Configuration size.
    pub fn nq(self) -> usize {
        match self {
            JointKind::Revolute | JointKind::Prismatic | JointKind::Helical { .. } => 1,
            JointKind::Universal { .. } => 2,
            JointKind::Translation => 3,
            JointKind::Spherical | JointKind::Planar => 4,
            JointKind::FreeFlyer => 7,
        }
    }

    /// Velocity size (degrees of freedom).
    pub fn nv(self) -> usize {
        match self {
            JointKind::Revolute | JointKind::Prismatic | JointKind::Helical { .. } => 1,
            JointKind::Universal { .. } => 2,
            JointKind::Spherical | JointKind::Planar | JointKind::Translation => 3,
            JointKind::FreeFlyer => 6,
        }
    }

    /// One coordinate, its velocity its derivative: revolute, prismatic, helical.
    pub fn is_scalar(self) -> bool {
        self.nq() == 1
    }

    /// The configuration lies on a manifold other than a vector space
    /// (`nq != nv`: a quaternion or a unit circle).
    pub fn has_manifold(self) -> bool {
        self.nq() != self.nv()
    }

    /// The SI unit of the first coordinate for a one-coordinate joint: `"rad"`
    /// or `"m"` (see [`JointKind::coordinate_unit`] for every coordinate).
    pub fn si_unit(self) -> &'static str {
        self.coordinate_unit(0)
    }

    /// The SI unit of configuration coordinate `k` (`""` for quaternion and
    /// unit-circle components).
    pub fn coordinate_unit(self, k: usize) -> &'static str {
        match self {
            JointKind::Revolute | JointKind::Helical { .. } | JointKind::Universal { .. } => "rad",
            JointKind::Prismatic | JointKind::Translation => "m",
            JointKind::Spherical => "",
            JointKind::Planar => {
                if k < 2 {
                    "m"
                } else {
                    ""
                }
            }
            JointKind::FreeFlyer => {
                if k < 3 {
                    "m"
                } else {
                    ""
                }
            }
        }
    }

    /// The names of the configuration coordinates, appended to the joint's
    /// name in tables (`base.x`, `base.qw`); empty for one coordinate.
    pub fn coordinate_names(self) -> &'static [&'static str] {
        match self {
            JointKind::Revolute | JointKind::Prismatic | JointKind::Helical { .. } => &[],
            JointKind::Universal { .. } => &["1", "2"],
            JointKind::Translation => &["x", "y", "z"],
            JointKind::Spherical => &["qw", "qx", "qy", "qz"],
            JointKind::Planar => &["x", "y", "cos", "sin"],
            JointKind::FreeFlyer => &["x", "y", "z", "qw", "qx", "qy", "qz"],
        }
    }

    /// The names of the velocity coordinates (as [`JointKind::coordinate_names`]).
    pub fn velocity_names(self) -> &'static [&'static str] {
        match self {
            JointKind::Revolute | JointKind::Prismatic | JointKind::Helical { .. } => &[],
            JointKind::Universal { .. } => &["1", "2"],
            JointKind::Translation => &["vx", "vy", "vz"],
            JointKind::Spherical => &["wx", "wy", "wz"],
            JointKind::Planar => &["vx", "vy", "wz"],
            JointKind::FreeFlyer => &["vx", "vy", "vz", "wx", "wy", "wz"],
        }
    }

    /// The unit of velocity coordinate `k`: `"rad/s"` or `"m/s"`.
    pub fn velocity_unit(self, k: usize) -> &'static str {
        let angular = match self {
            JointKind::Revolute
            | JointKind::Helical { .. }
            | JointKind::Universal { .. }
            | JointKind::Spherical => true,
            JointKind::Prismatic | JointKind::Translation => false,
            JointKind::Planar => k == 2,
            JointKind::FreeFlyer => k >= 3,
        };
        if angular { "rad/s" } else { "m/s" }
    }
}

/// A joint whose coordinate follows another's: `q = multiplier * q_joint +
/// offset` (URDF's `<mimic>`, a gripper's second finger). It has no
/// coordinate or velocity of its own; its force adds, times the multiplier,
/// to the followed joint's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mimic {
    /// Index of the joint it follows (a one-coordinate joint that is no mimic).
    pub joint: usize,
    /// Factor on the followed joint's coordinate.
    pub multiplier: f64,
    /// Constant added, m or rad.
    pub offset: f64,
}

/// A joint's motion at one configuration and velocity (Featherstone's
/// `jcalc`): the body frame in the joint frame, the motion subspace (the
/// first `nv` columns of `s`, body axes) and the bias `c_J = (dS/dt) qd`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct JointMotion {
    pub t: Se3,
    pub s: M6,
    pub c: V6,
}

/// A quaternion `w, x, y, z` (not necessarily unit) as a rotation matrix.
fn quat_rotation(q: &[f64]) -> Mat3 {
    Quaternion {
        w: q[0],
        x: q[1],
        y: q[2],
        z: q[3],
    }
    .to_rotation()
}

/// The rotation by `angle` about the unit `axis`: `Rz` written out for the z
/// axis (whose entries Rodrigues' formula would round), else Rodrigues.
fn rotation(axis: &Vec3, angle: f64) -> Mat3 {
    if *axis == Vec3::z() {
        Se3::rot_z(angle).rotation
    } else {
        rotation_about(axis, angle)
    }
}

/// Joint motion for the joint's coordinates `q` (`nq` values, the user's
/// variables) and velocity `qd` (`nv` values): for a one-coordinate joint
/// the motion value is `sign * q + offset` about or along the unit `axis`.
pub(crate) fn jcalc(
    kind: JointKind,
    axis: &Vec3,
    sign: f64,
    offset: f64,
    q: &[f64],
    qd: &[f64],
) -> JointMotion {
    let mut s = M6::zeros();
    let mut c = V6::zeros();
    let col = |s: &mut M6, j: usize, a: &Vec3, l: &Vec3| {
        s.set_column(j, &v6(a, l));
    };
    let zero = Vec3::zeros();
    let t = match kind {
        JointKind::Revolute => {
            col(&mut s, 0, &(axis * sign), &zero);
            Se3::from_rotation(rotation(axis, sign * q[0] + offset))
        }
        JointKind::Prismatic => {
            col(&mut s, 0, &zero, &(axis * sign));
            Se3::from_translation(axis * (sign * q[0] + offset))
        }
        JointKind::Helical { pitch } => {
            let theta = sign * q[0] + offset;
            col(&mut s, 0, &(axis * sign), &(axis * (sign * pitch)));
            Se3::new(rotation(axis, theta), axis * (pitch * theta))
        }
        JointKind::Universal { axis2 } => {
            let r1 = rotation_about(axis, q[0]);
            let r2 = rotation_about(&axis2, q[1]);
            let a1 = r2.tr_mul(axis);
            col(&mut s, 0, &a1, &zero);
            col(&mut s, 1, &axis2, &zero);
            c = v6(&(a1 * qd[0]).cross(&(axis2 * qd[1])), &zero);
            Se3::from_rotation(r1 * r2)
        }
        JointKind::Spherical => {
            for k in 0..3 {
                s[(k, k)] = 1.0;
            }
            Se3::from_rotation(quat_rotation(&q[0..4]))
        }
        JointKind::Planar => {
            s[(3, 0)] = 1.0;
            s[(4, 1)] = 1.0;
            s[(2, 2)] = 1.0;
            let h = q[2].hypot(q[3]);
            let (co, si) = (q[2] / h, q[3] / h);
            Se3::new(
                Mat3::new(co, -si, 0.0, si, co, 0.0, 0.0, 0.0, 1.0),
                Vec3::new(q[0], q[1], 0.0),
            )
        }
        JointKind::FreeFlyer => {
            for k in 0..3 {
                s[(3 + k, k)] = 1.0;
                s[(k, 3 + k)] = 1.0;
            }
            Se3::new(quat_rotation(&q[3..7]), Vec3::new(q[0], q[1], q[2]))
        }
        JointKind::Translation => {
            for k in 0..3 {
                s[(3 + k, k)] = 1.0;
            }
            Se3::from_translation(Vec3::new(q[0], q[1], q[2]))
        }
    };
    JointMotion { t, s, c }
}

/// `exp([w]x)`, the rotation by the rotation vector `w`.
pub(crate) fn exp3(w: &Vec3) -> Mat3 {
    let theta = w.norm();
    if theta < 1e-8 {
        let k = skew(w);
        Mat3::identity() + k + k * k * 0.5
    } else {
        rotation_about(&(w / theta), theta)
    }
}

/// The rotation vector of `r` (the log map of SO(3)), accurate near 0 and pi.
pub(crate) fn log3(r: &Mat3) -> Vec3 {
    AngleAxis::from_rotation(r).rotation_vector()
}

/// `V(w) = I + (1 - cos t)/t^2 [w]x + (t - sin t)/t^3 [w]x^2`, t = |w|: the
/// translation part of SE(3)'s exponential, `p = V(w) v`.
fn se3_v(w: &Vec3) -> Mat3 {
    let t2 = w.norm_squared();
    let t = t2.sqrt();
    let (b, c) = if t < 1e-4 {
        (0.5 - t2 / 24.0, 1.0 / 6.0 - t2 / 120.0)
    } else {
        let (s, co) = sin_cos(t);
        ((1.0 - co) / t2, (t - s) / (t2 * t))
    };
    let k = skew(w);
    Mat3::identity() + k * b + k * k * c
}

/// `V(w)^-1 = I - [w]x / 2 + (1 - t sin t / (2 (1 - cos t))) / t^2 [w]x^2`.
fn se3_v_inv(w: &Vec3) -> Mat3 {
    let t2 = w.norm_squared();
    let t = t2.sqrt();
    let e = if t < 1e-4 {
        1.0 / 12.0 + t2 / 720.0
    } else {
        let (s, co) = sin_cos(t);
        (1.0 - t * s / (2.0 * (1.0 - co))) / t2
    };
    let k = skew(w);
    Mat3::identity() - k * 0.5 + k * k * e
}

/// A unit quaternion `w, x, y, z` of a rotation matrix, written into `out`.
fn write_quat(r: &Mat3, out: &mut [f64]) {
    let q = Quaternion::from_rotation(r);
    out.copy_from_slice(&[q.w, q.x, q.y, q.z]);
}

/// `q (+) v`: the configuration reached from `q` by the velocity `v` held
/// for unit time (the exponential map of the joint's manifold: `q + v` on
/// vector spaces, `R exp(w)` on SO(3), `M exp(v)` on SE(2) and SE(3) with
/// `v` in body coordinates). Writes `out` (`nq` values).
pub(crate) fn integrate(kind: JointKind, q: &[f64], v: &[f64], out: &mut [f64]) {
    match kind {
        JointKind::Spherical => {
            let r = quat_rotation(q) * exp3(&Vec3::new(v[0], v[1], v[2]));
            write_quat(&r, out);
        }
        JointKind::Planar => {
            let (x, y) = (q[0], q[1]);
            let h = q[2].hypot(q[3]);
            let (co, si) = (q[2] / h, q[3] / h);
            let (vx, vy, w) = (v[0], v[1], v[2]);
            // SE(2): p' = p + R(theta) V2(w) [vx, vy]
            let (s, c) = sin_cos(w);
            let (a, b) = if w.abs() < 1e-8 {
                (1.0 - w * w / 6.0, 0.5 * w)
            } else {
                (s / w, (1.0 - c) / w)
            };
            let (lx, ly) = (a * vx - b * vy, b * vx + a * vy);
            out[0] = x + co * lx - si * ly;
            out[1] = y + si * lx + co * ly;
            out[2] = co * c - si * s;
            out[3] = si * c + co * s;
        }
        JointKind::FreeFlyer => {
            let r = quat_rotation(&q[3..7]);
            let w = Vec3::new(v[3], v[4], v[5]);
            let p = Vec3::new(q[0], q[1], q[2]) + r * (se3_v(&w) * Vec3::new(v[0], v[1], v[2]));
            out[..3].copy_from_slice(p.as_slice());
            write_quat(&(r * exp3(&w)), &mut out[3..7]);
        }
        _ => {
            for k in 0..q.len() {
                out[k] = q[k] + v[k];
            }
        }
    }
}

/// `dq/dt` of the configuration `q` moving with velocity `v` (the
/// derivative of `integrate(q, v t)` at `t = 0`, `q' = N(q) v`): `v` on
/// vector spaces, `q' = q (x) (0, w) / 2` for a quaternion with the body
/// angular velocity `w`, `p' = R v` for a free-flyer's position, `(x, y)' =
/// R(theta) (vx, vy)` and `(cos, sin)' = w (-sin, cos)` for a planar joint.
/// Writes `out` (`nq` values).
pub(crate) fn q_rate(kind: JointKind, q: &[f64], v: &[f64], out: &mut [f64]) {
    // q (x) (0, w) / 2 for q = (qw, qx, qy, qz)
    let quat_rate = |q: &[f64], w: &[f64], out: &mut [f64]| {
        let (qw, qx, qy, qz) = (q[0], q[1], q[2], q[3]);
        let (wx, wy, wz) = (w[0], w[1], w[2]);
        out[0] = 0.5 * (-qx * wx - qy * wy - qz * wz);
        out[1] = 0.5 * (qw * wx + qy * wz - qz * wy);
        out[2] = 0.5 * (qw * wy + qz * wx - qx * wz);
        out[3] = 0.5 * (qw * wz + qx * wy - qy * wx);
    };
    match kind {
        JointKind::Spherical => quat_rate(q, v, out),
        JointKind::FreeFlyer => {
            let p = quat_rotation(&q[3..7]) * Vec3::new(v[0], v[1], v[2]);
            out[..3].copy_from_slice(p.as_slice());
            quat_rate(&q[3..7], &v[3..6], &mut out[3..7]);
        }
        JointKind::Planar => {
            let h = q[2].hypot(q[3]);
            let (co, si) = (q[2] / h, q[3] / h);
            out[0] = co * v[0] - si * v[1];
            out[1] = si * v[0] + co * v[1];
            out[2] = -q[3] * v[2];
            out[3] = q[2] * v[2];
        }
        _ => out.copy_from_slice(&v[..out.len()]),
    }
}

/// Scales the unit part of a configuration (a quaternion, a planar joint's
/// `(cos, sin)`) back to unit norm, in place.
pub(crate) fn normalize(kind: JointKind, q: &mut [f64]) {
    if let Some((first, len, _)) = unit_part(kind) {
        let part = &mut q[first..first + len];
        let norm = part.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm > 0.0 {
            part.iter_mut().for_each(|x| *x /= norm);
        }
    }
}

/// `q1 (-) q0`: the velocity that [`integrate`] takes from `q0` to `q1` in
/// unit time (the log map). Writes `out` (`nv` values).
pub(crate) fn difference(kind: JointKind, q0: &[f64], q1: &[f64], out: &mut [f64]) {
    match kind {
        JointKind::Spherical => {
            let w = log3(&quat_rotation(q0).tr_mul(&quat_rotation(q1)));
            out.copy_from_slice(w.as_slice());
        }
        JointKind::Planar => {
            let n0 = q0[2].hypot(q0[3]);
            let n1 = q1[2].hypot(q1[3]);
            let (c0, s0) = (q0[2] / n0, q0[3] / n0);
            let (c1, s1) = (q1[2] / n1, q1[3] / n1);
            // relative rotation and translation in frame 0
            let w = (c0 * s1 - s0 * c1).atan2(c0 * c1 + s0 * s1);
            let (dx, dy) = (q1[0] - q0[0], q1[1] - q0[1]);
            let (lx, ly) = (c0 * dx + s0 * dy, -s0 * dx + c0 * dy);
            // invert V2(w): [[a, -b], [b, a]]^-1 = [[a, b], [-b, a]] / (a^2 + b^2)
            let (s, c) = sin_cos(w);
            let (a, b) = if w.abs() < 1e-8 {
                (1.0 - w * w / 6.0, 0.5 * w)
            } else {
                (s / w, (1.0 - c) / w)
            };
            let d = a * a + b * b;
            out[0] = (a * lx + b * ly) / d;
            out[1] = (-b * lx + a * ly) / d;
            out[2] = w;
        }
        JointKind::FreeFlyer => {
            let r0 = quat_rotation(&q0[3..7]);
            let r1 = quat_rotation(&q1[3..7]);
            let w = log3(&r0.tr_mul(&r1));
            let dp = Vec3::new(q1[0] - q0[0], q1[1] - q0[1], q1[2] - q0[2]);
            let v = se3_v_inv(&w) * r0.tr_mul(&dp);
            out[..3].copy_from_slice(v.as_slice());
            out[3..].copy_from_slice(w.as_slice());
        }
        _ => {
            for k in 0..q0.len() {
                out[k] = q1[k] - q0[k];
            }
        }
    }
}

/// The neutral configuration: zero, the identity rotation (`qw = 1`),
/// `cos = 1` for a planar joint. Writes `out` (`nq` values).
pub(crate) fn neutral(kind: JointKind, out: &mut [f64]) {
    out.fill(0.0);
    match kind {
        JointKind::Spherical => out[0] = 1.0,
        JointKind::Planar => out[2] = 1.0,
        JointKind::FreeFlyer => out[3] = 1.0,
        _ => {}
    }
}

/// A uniformly random unit quaternion `w, x, y, z` (Shoemake 1992).
fn random_quat(rng: &mut impl Rng, out: &mut [f64]) {
    let (u1, u2, u3): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
    let tau = std::f64::consts::TAU;
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    out.copy_from_slice(&[
        b * (tau * u3).cos(),
        a * (tau * u2).sin(),
        a * (tau * u2).cos(),
        b * (tau * u3).sin(),
    ]);
}

/// A random configuration: uniform within `[lo, hi]` for one-coordinate
/// joints (given by the caller from the limits), uniform rotations, and
/// positions uniform in [-1, 1] m for the translation coordinates of
/// planar, translation and free-flyer joints. Writes `out` (`nq` values).
pub(crate) fn random(kind: JointKind, (lo, hi): (f64, f64), rng: &mut impl Rng, out: &mut [f64]) {
    let pi = std::f64::consts::PI;
    let mut uniform = |a: f64, b: f64| a + (b - a) * rng.random::<f64>();
    match kind {
        JointKind::Revolute | JointKind::Prismatic | JointKind::Helical { .. } => {
            out[0] = uniform(lo, hi);
        }
        JointKind::Universal { .. } => {
            out[0] = uniform(-pi, pi);
            out[1] = uniform(-pi, pi);
        }
        JointKind::Translation => {
            for v in out.iter_mut() {
                *v = uniform(-1.0, 1.0);
            }
        }
        JointKind::Planar => {
            out[0] = uniform(-1.0, 1.0);
            out[1] = uniform(-1.0, 1.0);
            let (s, c) = uniform(-pi, pi).sin_cos();
            out[2] = c;
            out[3] = s;
        }
        JointKind::Spherical => random_quat(rng, out),
        JointKind::FreeFlyer => {
            for v in out[..3].iter_mut() {
                *v = uniform(-1.0, 1.0);
            }
            random_quat(rng, &mut out[3..7]);
        }
    }
}

/// How far from unit a quaternion or a planar joint's `(cos, sin)` may be
/// and still be taken as meant to be unit (four-digit values like
/// `0.7071, 0, 0, 0.7071` are): it is normalised where it is used.
pub(crate) const UNIT_NORM_TOLERANCE: f64 = 1e-3;

/// The part of a configuration that must have unit norm, as `(first index,
/// length, what)`: the quaternion of a spherical or free-flyer joint, the
/// `(cos, sin)` of a planar one.
pub(crate) fn unit_part(kind: JointKind) -> Option<(usize, usize, &'static str)> {
    match kind {
        JointKind::Spherical => Some((0, 4, "quaternion (qw, qx, qy, qz)")),
        JointKind::FreeFlyer => Some((3, 4, "quaternion (qw, qx, qy, qz)")),
        JointKind::Planar => Some((2, 2, "(cos, sin)")),
        _ => None,
    }
}

/// A joint outside the kernels' z-axis specialisation (every type but a
/// revolute or prismatic joint that is no mimic), moved by [`jcalc`] in its
/// body frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Jcalc {
    pub kind: JointKind,
    /// The joint axis in the body frame (unit).
    pub axis: Vec3,
    /// `-1` for a flipped one-coordinate joint, else `+1`.
    pub sign: f64,
    pub offset: f64,
    /// `(multiplier, offset)` of a mimic joint.
    pub mimic: Option<(f64, f64)>,
}

impl Jcalc {
    /// Velocity size of the joint's own motion (1 for a mimic joint: the
    /// followed joint's velocity, scaled).
    #[inline]
    pub(crate) fn nv(&self) -> usize {
        self.kind.nv()
    }

    /// How many of the model's configuration and velocity coordinates the
    /// joint reads from its first indices (one each for a mimic joint).
    #[inline]
    pub(crate) fn own_sizes(&self) -> (usize, usize) {
        match self.mimic {
            Some(_) => (1, 1),
            None => (self.kind.nq(), self.kind.nv()),
        }
    }

    /// The factor from the model's velocity coordinates at the joint's
    /// index to its own: the multiplier of a mimic joint, else 1.
    #[inline]
    pub(crate) fn scale(&self) -> f64 {
        self.mimic.map_or(1.0, |(m, _)| m)
    }

    /// [`jcalc`] at the joint's own coordinates `q` (from its first index;
    /// the followed joint's one for a mimic joint) and velocities `qd`.
    #[inline]
    pub(crate) fn motion(&self, q: &[f64], qd: &[f64]) -> JointMotion {
        match self.mimic {
            Some((m, o)) => jcalc(
                self.kind,
                &self.axis,
                self.sign,
                self.offset,
                &[m * q[0] + o],
                &[m * qd[0]],
            ),
            None => jcalc(
                self.kind,
                &self.axis,
                self.sign,
                self.offset,
                &q[..self.kind.nq()],
                &qd[..self.kind.nv()],
            ),
        }
    }
}
