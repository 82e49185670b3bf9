//! Rigid-body inertia: mass properties about the centre of mass
//! ([`Inertial`]), and about a frame's origin (mass, first moment and
//! rotational inertia, the 10 inertial parameters) with its 6 x 6 spatial
//! form ([`RigidInertia`]).

use crate::math::{Mat3, Vec3, skew};
use crate::spatial::Se3;

/// Mass properties of a rigid body: mass, centre of mass and inertia tensor
/// about the centre of mass, both in the body's frame (for a model's link,
/// the link frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertial {
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass in the body's frame, m.
    pub com: Vec3,
    /// Inertia tensor about the centre of mass, the body frame's axes, kg m^2.
    pub inertia: Mat3,
}

impl Inertial {
    /// Mass properties given in another frame `c` (a CAD frame) fixed to the
    /// body (a link) at `t_link_c`: `r = R r_c + p` and `I = R I_c R^T` (report eqs 22-23;
    /// the inertia about the centre of mass only rotates).
    pub fn from_frame(mass: f64, com_c: Vec3, inertia_c: Mat3, t_link_c: &Se3) -> Self {
        let r = &t_link_c.rotation;
        Inertial {
            mass,
            com: t_link_c.transform_point(&com_c),
            inertia: r * inertia_c * r.transpose(),
        }
    }

    /// Zero mass (a massless link).
    pub fn zero() -> Self {
        Inertial {
            mass: 0.0,
            com: Vec3::zeros(),
            inertia: Mat3::zeros(),
        }
    }

    /// A point mass at `com`.
    pub fn point_mass(mass: f64, com: Vec3) -> Self {
        Inertial {
            mass,
            com,
            inertia: Mat3::zeros(),
        }
    }

    /// The same body expressed in frame `a`, given `t_a_self` (its frame in `a`).
    pub fn transformed(&self, t_a_self: &Se3) -> Self {
        Inertial::from_frame(self.mass, self.com, self.inertia, t_a_self)
    }

    /// Two rigidly joined bodies in the same frame: masses add, the centre of
    /// mass is the mass-weighted mean, inertias add about it (parallel axes,
    /// `I += m (|d|^2 1 - d d^T)`). Zero total mass gives [`Inertial::zero`].
    pub fn combined(&self, other: &Inertial) -> Self {
        let m = self.mass + other.mass;
        if m == 0.0 {
            return Inertial::zero();
        }
        let c = (self.com * self.mass + other.com * other.mass) / m;
        let shifted = |b: &Inertial| {
            let d = b.com - c;
            b.inertia + (Mat3::identity() * d.norm_squared() - d * d.transpose()) * b.mass
        };
        Inertial {
            mass: m,
            com: c,
            inertia: shifted(self) + shifted(other),
        }
    }
}

/// A rigid body's inertia about the origin of the frame it is expressed in:
/// mass `m`, first moment `h = m c` (c the centre of mass) and rotational
/// inertia about the origin `i_o = I_c - m [c]x^2` (Featherstone, *Rigid Body
/// Dynamics Algorithms*, sec. 2.13).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidInertia {
    /// Mass, kg.
    pub mass: f64,
    /// First moment of mass `m c`, kg m.
    pub h: Vec3,
    /// Rotational inertia about the frame's origin, kg m^2.
    pub i_o: Mat3,
}

impl RigidInertia {
    /// No mass.
    pub fn zero() -> Self {
        RigidInertia {
            mass: 0.0,
            h: Vec3::zeros(),
            i_o: Mat3::zeros(),
        }
    }

    /// From mass, centre of mass and inertia about the centre of mass.
    pub fn from_inertial(b: &Inertial) -> Self {
        let s = skew(&b.com);
        RigidInertia {
            mass: b.mass,
            h: b.com * b.mass,
            i_o: b.inertia - s * s * b.mass,
        }
    }

    /// The same body expressed in frame `a`, given this frame's pose `t_a_b`
    /// in `a`: `h' = R h + m p`, `i_o' = R i_o R^T - [Rh]x[p]x - [p]x[Rh]x - m [p]x^2`.
    pub fn transformed(&self, t_a_b: &Se3) -> Self {
        let r = &t_a_b.rotation;
        let p = &t_a_b.translation;
        let rh = r * self.h;
        // With [a]x [b]x = b a^T - (a . b) 1 the three skew products are
        // 2 (rh . p) 1 - p rh^T - rh p^T + m (|p|^2 1 - p p^T)
        //   = d 1 - (p u^T + u p^T),  u = rh + m p / 2,  d = 2 rh . p + m |p|^2.
        let u = rh + p * (0.5 * self.mass);
        let d = 2.0 * rh.dot(p) + self.mass * p.norm_squared();
        let pu = p * u.transpose();
        let mut i_o = r * self.i_o * r.transpose() - pu - pu.transpose();
        i_o[(0, 0)] += d;
        i_o[(1, 1)] += d;
        i_o[(2, 2)] += d;
        RigidInertia {
            mass: self.mass,
            h: rh + p * self.mass,
            i_o,
        }
    }

    /// Momentum `(angular about the origin, linear)` of the body moving with
    /// angular velocity `w` and origin velocity `v`: `(i_o w + h x v, m v + w x h)`.
    pub fn momentum(&self, w: &Vec3, v: &Vec3) -> (Vec3, Vec3) {
        (
            self.i_o * w + self.h.cross(v),
            v * self.mass + w.cross(&self.h),
        )
    }

    /// The 6 x 6 spatial inertia `[[i_o, [h]x], [[h]x^T, m 1]]` acting on `[w; v]`.
    pub fn to_matrix6(&self) -> nalgebra::Matrix6<f64> {
        let mut m = nalgebra::Matrix6::zeros();
        let sh = skew(&self.h);
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.i_o);
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&sh);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&sh.transpose());
        m.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(Mat3::identity() * self.mass));
        m
    }
}

impl std::ops::AddAssign for RigidInertia {
    fn add_assign(&mut self, o: RigidInertia) {
        self.mass += o.mass;
        self.h += o.h;
        self.i_o += o.i_o;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::rotation_about;

    #[test]
    fn transform_matches_the_parallel_axis_theorem() {
        let b = Inertial {
            mass: 2.0,
            com: Vec3::new(0.1, -0.2, 0.3),
            inertia: Mat3::new(0.3, 0.01, 0.02, 0.01, 0.2, -0.03, 0.02, -0.03, 0.25),
        };
        let t = Se3::new(
            rotation_about(&Vec3::new(1.0, 2.0, -1.0).normalize(), 0.7),
            Vec3::new(0.5, 0.1, -0.4),
        );
        let direct = RigidInertia::from_inertial(&b.transformed(&t));
        let moved = RigidInertia::from_inertial(&b).transformed(&t);
        assert!((direct.h - moved.h).norm() < 1e-15);
        assert!((direct.i_o - moved.i_o).abs().max() < 1e-15);
    }
}
