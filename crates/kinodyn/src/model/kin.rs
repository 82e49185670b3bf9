//! The compact per-joint record the kernels iterate over, derived once when a
//! [`Model`](super::Model) is built (see `docs/ARCHITECTURE.md`, "Kernel
//! layout" and "Kernel frames"): the joint's motion specialised by axis, the
//! fused constant placement from the parent's *kernel* frame to the joint
//! frame, the body inertia and the drive constants, side by side in one small
//! struct.
//!
//! # Kernel frames
//! Each body carries a kernel frame `K_i = B_i D_i`: its body frame `B_i`
//! turned by a constant rotation `D_i`, so the origin stays on joint i's axis
//! and `D_i` maps z onto the axis: the joint always moves about or along its
//! kernel z. `D_i`'s x is chosen perpendicular to the axis of the
//! body's child on the tool's path (or its first child), and the rotation
//! about the joint axis that carries the parent's kernel x onto the child's
//! joint-frame x is folded into the joint offset. The constant placement of a
//! child then is `Rx(alpha)` plus a translation, the modified-D-H structure
//! (Craig 3e sec. 3.4): `K_c = K_i F_c Rz(theta_c)` with
//! `F_c = D_i^T t_pj D_c Rz(beta_c)` and `theta_c = +-(sign q + offset) - beta_c`.
//! Where the parent's x cannot also be perpendicular to this child's axis (a
//! second child, a prismatic parent whose x is fixed by its own parent), `beta`
//! still brings the placement to `Rz(gamma) Rx(alpha)` (the classic D-H form,
//! two column turns). Models whose body frames already have this structure
//! (the D-H tables) keep them (`D_i = 1`).

use super::joint::{Jcalc, JointMotion};
use super::{Inertial, Joint, JointKind, ModelParts};
use crate::math::{Mat3, Vec3};
use crate::spatial::real::{self, LANES, M3, Pose, Real, V3};
use crate::spatial::{RigidInertia, Se3};

/// A deviation from a structured rotation (a coordinate axis, an `Rx`, an
/// `Rz Rx`) at most this large is rounding and taken as exact.
const SNAP: f64 = 1e-14;
/// Joint axes closer to parallel than this (`|z x n|`, the rounding of
/// exactly parallel axes) count as parallel.
const PARALLEL: f64 = 1e-15;
/// A vector whose part perpendicular to an axis is shorter than this has no
/// usable perpendicular direction.
const DEGENERATE: f64 = 1e-9;

/// One joint as the kernels need it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct KinJoint {
    pub parent: Option<usize>,
    /// How the kernels step across this joint, classified once (see [`StepShape`]).
    pub shape: StepShape,
    pub revolute: bool,
    /// Motion value `theta = sign * q + offset` about/along the kernel z axis.
    pub sign: f64,
    pub offset: f64,
    /// The motion subspace direction in kernel axes, `sign * z` (the same
    /// vector as the user's `flip`-signed axis).
    pub s: Vec3,
    /// `+1`, or `-1` when the user's axis is the kernel `-z`.
    pub axis_sign: f64,
    /// The kernel frame at `theta = 0` in the parent's kernel frame
    /// (`D_p^T t_joint_link[parent] t_parent_joint D_i Rz(beta_i)`), in the
    /// world frame for a root joint (`t_world_base t_parent_joint D_i`).
    pub t_pj: Fixed,
    /// The link frame in the kernel frame (`D_i^T t_joint_link`); `None` for
    /// the identity.
    pub t_jl: Option<Fixed>,
    /// Body inertia about the kernel (= body) origin, kernel axes.
    pub inertia: RigidInertia,
    pub armature: f64,
    /// Friction terms present (viscous or Coulomb nonzero).
    pub friction: bool,
    pub viscous: f64,
    pub coulomb: f64,
    /// The joint's first configuration and velocity index (the followed
    /// joint's for a mimic joint).
    pub iq: usize,
    pub iv: usize,
    /// The joint's first column of CRBA's joint-space matrix before mimic
    /// joints are folded in (its own velocity coordinates, one for a mimic
    /// joint): `iv` in a model without mimic joints.
    pub ie: usize,
    /// `Some` for a joint outside the z-axis specialisation (see
    /// [`is_z_joint`]): its motion by the joint model, its kernel frame its
    /// body frame. The z-axis fields above are then unused.
    pub jcalc: Option<Jcalc>,
}

/// A revolute or prismatic joint that is no mimic: moved about or along its
/// kernel z by the kernels' specialisation; every other joint by [`Jcalc`].
pub(crate) fn is_z_joint(j: &Joint) -> bool {
    j.mimic.is_none() && matches!(j.kind, JointKind::Revolute | JointKind::Prismatic)
}

impl KinJoint {
    /// `(cos alpha, sin alpha)` of the placement's turn about x, `(1, 0)`
    /// when there is none: the twist of a joint of [`StepShape`] `RevoluteZ` or
    /// `PrismaticZ`.
    #[inline(always)]
    pub(crate) fn twist(&self) -> (f64, f64) {
        match self.t_pj.kind {
            FixedRotation::X { c, s } => (c, s),
            _ => (1.0, 0.0),
        }
    }

    /// Friction force at rate `qd` (zero for an ideal drive).
    #[inline]
    pub(crate) fn friction(&self, qd: f64) -> f64 {
        if self.friction {
            let sign = if qd > 0.0 {
                1.0
            } else if qd < 0.0 {
                -1.0
            } else {
                0.0
            };
            self.viscous * qd + self.coulomb * sign
        } else {
            0.0
        }
    }

    /// The motion of a [`Jcalc`] joint `g` (this joint's) over any scalar,
    /// state by state: its body pose in its joint frame, its
    /// velocity `S qd` and acceleration `S qdd + c_J` (body axes, `[angular,
    /// linear]`), from the model's vectors `q`, `qd`, `qdd`.
    #[inline(never)]
    pub(crate) fn jcalc_motion<T: Real>(
        &self,
        g: &Jcalc,
        q: &[T],
        qd: &[T],
        qdd: &[T],
    ) -> (Pose<T>, [V3<T>; 2], [V3<T>; 2]) {
        let nv = g.own_sizes().1;
        let k = g.scale();
        let mut t = [Se3::identity(); LANES];
        let mut v = [[Vec3::zeros(); LANES]; 4];
        for l in 0..T::WIDTH {
            let qa = self.own_q(g, q, l);
            let va: [f64; 6] =
                std::array::from_fn(|c| if c < nv { qd[self.iv + c].lane(l) } else { 0.0 });
            let m = g.motion(&qa, &va);
            t[l] = m.t;
            let (mut sv, mut sa) = (crate::spatial::motion::V6::zeros(), m.c);
            for c in 0..g.nv() {
                let col = m.s.column(c);
                sv += col * (k * va[c]);
                sa += col * (k * qdd[self.iv + c].lane(l));
            }
            v[0][l] = Vec3::new(sv[0], sv[1], sv[2]);
            v[1][l] = Vec3::new(sv[3], sv[4], sv[5]);
            v[2][l] = Vec3::new(sa[0], sa[1], sa[2]);
            v[3][l] = Vec3::new(sa[3], sa[4], sa[5]);
        }
        (
            Pose::gather(&t),
            [V3::gather(&v[0]), V3::gather(&v[1])],
            [V3::gather(&v[2]), V3::gather(&v[3])],
        )
    }

    /// Joint `g`'s (this joint's) coordinates in state `l` of the model's
    /// configuration `q`, zero-padded.
    #[inline(always)]
    fn own_q<T: Real>(&self, g: &Jcalc, q: &[T], l: usize) -> [f64; 7] {
        let nq = g.own_sizes().0;
        std::array::from_fn(|c| if c < nq { q[self.iq + c].lane(l) } else { 0.0 })
    }

    /// [`Jcalc::motion`] of joint `g` (this joint's) at the model's
    /// configuration `q` and zero velocity.
    #[inline]
    pub(crate) fn jcalc_at(&self, g: &Jcalc, q: &[f64]) -> JointMotion {
        g.motion(&self.own_q(g, q, 0), &[0.0; 6])
    }

    /// The body pose of a [`Jcalc`] joint `g` (this joint's) in its joint
    /// frame over any scalar, state by state.
    #[inline(never)]
    pub(crate) fn jcalc_pose<T: Real>(&self, g: &Jcalc, q: &[T]) -> Pose<T> {
        let mut t = [Se3::identity(); LANES];
        for (l, t) in t.iter_mut().enumerate().take(T::WIDTH) {
            *t = g.motion(&self.own_q(g, q, l), &[0.0; 6]).t;
        }
        Pose::gather(&t)
    }

    /// The body pose from the joint frame's pose `joint` (in any frame)
    /// over any scalar: the z-axis turn or slide to `qi` (the joint's
    /// coordinate) by `[s, c]` of [`KinJoint::sin_cos_of`], or, with
    /// `GENERAL`, the joint model's motion at the model's `q`.
    #[inline(always)]
    pub(crate) fn body_pose<T: Real, const GENERAL: bool>(
        &self,
        joint: &Pose<T>,
        q: &[T],
        qi: T,
        sc: [T; 2],
    ) -> Pose<T> {
        match self.jcalc.as_ref().filter(|_| GENERAL) {
            None => self.moved_pose(joint, qi, sc),
            Some(g) => joint.compose(&self.jcalc_pose(g, q)),
        }
    }

    /// `tau += G^T (S^T [n; f] + drive)` for a [`Jcalc`] joint `g` (this
    /// joint's) carrying the moment `n` and force `f` (body axes, about the
    /// body origin): its motion subspace's components, and for a
    /// one-coordinate joint its drive's armature and friction, added at its
    /// velocity indices times a mimic joint's multiplier.
    #[inline(never)]
    pub(crate) fn jcalc_force<T: Real>(
        &self,
        g: &Jcalc,
        q: &[T],
        qd: &[T],
        qdd: &[T],
        [n, f]: [V3<T>; 2],
        tau: &mut [T],
    ) {
        let k = g.scale();
        let mut out = [[0.0; LANES]; 6];
        for l in 0..T::WIDTH {
            let qa = self.own_q(g, q, l);
            let m = g.motion(&qa, &[0.0; 6]);
            let force = crate::spatial::motion::v6(
                &Vec3::new(n.x.lane(l), n.y.lane(l), n.z.lane(l)),
                &Vec3::new(f.x.lane(l), f.y.lane(l), f.z.lane(l)),
            );
            for c in 0..g.nv() {
                out[c][l] = k * m.s.column(c).dot(&force);
            }
            if g.kind.is_scalar() {
                let (rate, acc) = (k * qd[self.iv].lane(l), k * qdd[self.iv].lane(l));
                out[0][l] += k * (self.armature * acc + self.friction(rate));
            }
        }
        for c in 0..g.nv() {
            let i = self.iv + c;
            tau[i] = tau[i].add(T::from_lanes(|l| out[c][l]));
        }
    }

    /// `t_a_joint * motion(q)`: the body pose in frame `a` from the joint
    /// frame's pose in `a` ([`KinJoint::moved_pose`] on one state).
    #[inline(always)]
    pub(crate) fn moved(&self, t: &Se3, q: f64) -> Se3 {
        self.moved_pose(&Pose::from_se3(t), q, self.sin_cos_of(q))
            .to_se3()
    }

    /// `sin_cos(sign q + offset)` of a revolute joint (what [`KinJoint::moved`]
    /// computes), zeros otherwise: formed for every joint before a kernel's
    /// arithmetic pass (the inline `sin_cos`'s branches and the pass's
    /// vector registers do not mix well).
    #[inline(always)]
    pub(crate) fn sin_cos_of<T: Real>(&self, q: T) -> [T; 2] {
        if self.revolute {
            let (s, c) = q.map(|x| self.sign * x + self.offset).sin_cos();
            [s, c]
        } else {
            [T::default(), T::default()]
        }
    }

    /// The joint's motion over any scalar (one state or a lane group): the
    /// body pose from the joint frame's, a turn about the kernel z (two
    /// columns) or a slide along it (the third column, scaled); `[s, c]`
    /// from [`KinJoint::sin_cos_of`].
    #[inline(always)]
    pub(crate) fn moved_pose<T: Real>(&self, t: &Pose<T>, q: T, [s, c]: [T; 2]) -> Pose<T> {
        if self.revolute {
            Pose {
                r: real::turn::<T, 0, 1>(&t.r, c, s),
                p: t.p,
            }
        } else {
            let theta = q.map(|x| self.sign * x + self.offset);
            let a = t.r.c[2];
            Pose {
                r: t.r,
                p: V3 {
                    x: t.p.x.add(a.x.mul(theta)),
                    y: t.p.y.add(a.y.mul(theta)),
                    z: t.p.z.add(a.z.mul(theta)),
                },
            }
        }
    }
}

/// The rotation of a constant placement, by how a product with it is formed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum FixedRotation {
    Identity,
    /// `Rx(angle)` with its cosine and sine (every D-H twist).
    X {
        c: f64,
        s: f64,
    },
    /// `Rz(gamma) Rx(alpha)` (a classic D-H placement: two column turns).
    ZX {
        cz: f64,
        sz: f64,
        cx: f64,
        sx: f64,
    },
    /// Column `j` is `signs[j]` times the coordinate axis `cols[j]` (a
    /// kernel frame's axes in a URDF body frame).
    Axes {
        cols: [usize; 3],
        signs: [f64; 3],
    },
    General,
}

/// A joint's motion and placement as the kernels take them, classified
/// once when the model is built so each shape is compiled separately.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum StepShape {
    /// Revolute about the kernel z axis, placed by `Rx(alpha)` (or no
    /// rotation); the twist's code is one of `spatial::elementary`'s
    /// `TWIST_*`.
    RevoluteZ(u8),
    /// Prismatic along the kernel z axis, placed as [`StepShape::RevoluteZ`].
    PrismaticZ(u8),
    /// Any other placement (the motion still about or along the kernel z).
    General,
}

impl StepShape {
    /// The shape of a joint placed by `kind`.
    pub(crate) fn of(revolute: bool, kind: FixedRotation) -> StepShape {
        use crate::spatial::elementary::{TWIST_ANY, TWIST_NONE, TWIST_QUARTER};
        let twist = match kind {
            FixedRotation::Identity => TWIST_NONE,
            FixedRotation::X { c, s } if c == 1.0 && s == 0.0 => TWIST_NONE,
            FixedRotation::X { c, s } if c == 0.0 && (s == 1.0 || s == -1.0) => TWIST_QUARTER,
            FixedRotation::X { .. } => TWIST_ANY,
            _ => return StepShape::General,
        };
        if revolute {
            StepShape::RevoluteZ(twist)
        } else {
            StepShape::PrismaticZ(twist)
        }
    }
}

/// A constant placement, with its rotation classified once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Fixed {
    pub t: Se3,
    pub kind: FixedRotation,
    /// The translation is not exactly zero.
    pub moves: bool,
}

/// `Rx` from its cosine and sine.
fn rx(c: f64, s: f64) -> Mat3 {
    Mat3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// `Rz` from its cosine and sine.
fn rz(c: f64, s: f64) -> Mat3 {
    Mat3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// The cosine and sine of the angle of the plane vector `(x, y)` (zeros
/// unsigned, so `-0.0` and `0.0` inputs build the same model).
fn unit_pair(x: f64, y: f64) -> (f64, f64) {
    let h = x.hypot(y);
    if h == 0.0 {
        (1.0, 0.0)
    } else {
        (x / h + 0.0, y / h + 0.0)
    }
}

impl Fixed {
    /// Classifies `t`'s rotation exactly (no rounding forgiven).
    pub(crate) fn new(t: Se3) -> Self {
        let r = &t.rotation;
        let kind = if r == &Mat3::identity() {
            FixedRotation::Identity
        } else if r[(0, 0)] == 1.0
            && r[(0, 1)] == 0.0
            && r[(0, 2)] == 0.0
            && r[(1, 0)] == 0.0
            && r[(2, 0)] == 0.0
            && r[(1, 1)] == r[(2, 2)]
            && r[(2, 1)] == -r[(1, 2)]
        {
            FixedRotation::X {
                c: r[(1, 1)],
                s: r[(2, 1)],
            }
        } else if let Some((cols, signs)) = signed_axes(r) {
            FixedRotation::Axes { cols, signs }
        } else {
            FixedRotation::General
        };
        Fixed {
            t,
            kind,
            moves: t.translation != Vec3::zeros(),
        }
    }

    /// Classifies `t`'s rotation forgiving rounding up to [`SNAP`]: a rotation
    /// that close to `1`, an `Rx` or an `Rz Rx` is replaced by it exactly.
    fn snapped(t: Se3) -> Self {
        let r = t.rotation;
        let close = |m: &Mat3| (m - r).abs().max() <= SNAP;
        let (c, s) = unit_pair(r[(1, 1)] + r[(2, 2)], r[(2, 1)] - r[(1, 2)]);
        let (cz, sz) = unit_pair(r[(0, 0)], r[(1, 0)]);
        let (cx, sx) = {
            // rows 1, 2 of Rz(-gamma) r: (.., cos, -sin) and (.., sin, cos)
            let m11 = -sz * r[(0, 1)] + cz * r[(1, 1)];
            let m21 = r[(2, 1)];
            let m12 = -sz * r[(0, 2)] + cz * r[(1, 2)];
            let m22 = r[(2, 2)];
            unit_pair(m11 + m22, m21 - m12)
        };
        let (rotation, kind) = if close(&Mat3::identity()) {
            (Mat3::identity(), FixedRotation::Identity)
        } else if close(&rx(c, s)) {
            (rx(c, s), FixedRotation::X { c, s })
        } else if close(&(rz(cz, sz) * rx(cx, sx))) {
            (
                rz(cz, sz) * rx(cx, sx),
                FixedRotation::ZX { cz, sz, cx, sx },
            )
        } else {
            (r, FixedRotation::General)
        };
        let t = Se3 {
            rotation,
            translation: t.translation,
        };
        Fixed {
            t,
            kind,
            moves: t.translation != Vec3::zeros(),
        }
    }

    /// `a * self`: [`Fixed::after_pose`] on one state (a rotation about x
    /// turns two columns of `a`'s rotation, `Rz Rx` four, signed axes pick
    /// columns).
    #[inline(always)]
    pub(crate) fn after(&self, a: &Se3) -> Se3 {
        self.after_pose(&Pose::from_se3(a)).to_se3()
    }

    /// [`Fixed::after`] over any scalar: `a * self` with the rotation formed
    /// by its kind.
    #[inline(always)]
    pub(crate) fn after_pose<T: Real>(&self, a: &Pose<T>) -> Pose<T> {
        let p = if self.moves {
            real::mul_c(&a.r, &self.t.translation).add(a.p)
        } else {
            a.p
        };
        let r = match self.kind {
            FixedRotation::Identity => a.r,
            FixedRotation::X { c, s } => real::turn::<T, 1, 2>(&a.r, T::splat(c), T::splat(s)),
            FixedRotation::ZX { cz, sz, cx, sx } => real::turn::<T, 1, 2>(
                &real::turn::<T, 0, 1>(&a.r, T::splat(cz), T::splat(sz)),
                T::splat(cx),
                T::splat(sx),
            ),
            FixedRotation::Axes { cols, signs } => M3 {
                c: [0, 1, 2].map(|j| a.r.c[cols[j]].times_c(signs[j])),
            },
            FixedRotation::General => real::mul_cm(&a.r, &self.t.rotation),
        };
        Pose { r, p }
    }
}

/// `(cols, signs)` when every column of `r` is exactly a signed coordinate axis.
fn signed_axes(r: &Mat3) -> Option<([usize; 3], [f64; 3])> {
    let mut cols = [0; 3];
    let mut signs = [0.0; 3];
    for j in 0..3 {
        let col = r.column(j);
        let k = (0..3).find(|&k| col[k] != 0.0)?;
        if col[k].abs() != 1.0 || (0..3).any(|m| m != k && col[m] != 0.0) {
            return None;
        }
        cols[j] = k;
        signs[j] = col[k];
    }
    Some((cols, signs))
}

/// The kernel records of a model's joints, and the tool frame in the tool
/// link's kernel frame (see the module docs, "Kernel frames"). With
/// `specialise` false every joint is moved by its joint model ([`Jcalc`]),
/// none by the z-axis specialisation (for tests that compare the two).
pub(crate) fn kernel_joints(
    parts: &ModelParts,
    link_inertials: &[Inertial],
    idx_q: &[usize],
    idx_v: &[usize],
    specialise: bool,
) -> (Vec<KinJoint>, Fixed) {
    let is_z_joint = |j: &Joint| specialise && is_z_joint(j);
    let (joints, links) = (&parts.joints, &parts.links);
    let n = joints.len();
    // joint i's frame in its parent's body frame (the world for a root)
    let t_pj: Vec<Se3> = joints
        .iter()
        .map(|j| match j.parent {
            Some(p) => links[p].t_joint_link * j.t_parent_joint,
            None => parts.t_world_base * j.t_parent_joint,
        })
        .collect();
    // Body frames that already have the structure (D-H tables) stay.
    let keep = joints.iter().zip(&t_pj).all(|(j, t)| {
        !is_z_joint(j)
            || j.axis.x == 0.0
                && j.axis.y == 0.0
                && j.axis.z.abs() == 1.0
                && (j.parent.is_none() || Fixed::new(*t).kind != FixedRotation::General)
    });
    let d: Vec<Mat3> = if keep {
        vec![Mat3::identity(); n]
    } else {
        kernel_rotations(parts, &t_pj, &is_z_joint)
    };
    let mut out = Vec::with_capacity(n);
    let mut slot = 0;
    for (i, j) in joints.iter().enumerate() {
        let ie = slot;
        slot += if j.mimic.is_some() { 1 } else { j.kind.nv() };
        let revolute = is_z_joint(j) && j.kind == JointKind::Revolute;
        // the kernel z is the user's axis, except that -z stays z
        let axis_sign = if is_z_joint(j) && j.axis == -Vec3::z() {
            -1.0
        } else {
            1.0
        };
        let (placement, beta) = if keep {
            (Fixed::new(t_pj[i]), 0.0)
        } else if !is_z_joint(j) {
            // the kernel frame is the body frame (D_i = 1)
            let t = match j.parent {
                Some(p) => Se3::new(
                    d[p].tr_mul(&t_pj[i].rotation),
                    d[p].tr_mul(&t_pj[i].translation),
                ),
                None => t_pj[i],
            };
            (Fixed::new(t), 0.0)
        } else {
            let (r0, translation) = match j.parent {
                Some(p) => (
                    d[p].tr_mul(&t_pj[i].rotation) * d[i],
                    d[p].tr_mul(&t_pj[i].translation),
                ),
                None => (t_pj[i].rotation * d[i], t_pj[i].translation),
            };
            // beta: the turn about the joint axis that makes the placement Rx
            // (the parent's kernel x is perpendicular to this axis) or else
            // Rz Rx; none for a root or a prismatic joint (it would turn the
            // body's kernel x away from the one chosen for its child).
            let turned = |(cb, sb): (f64, f64)| {
                let t = Se3 {
                    rotation: r0 * rz(cb, sb),
                    translation,
                };
                (Fixed::snapped(t), sb.atan2(cb))
            };
            if j.parent.is_none() {
                (Fixed::new(Se3::new(r0, translation)), 0.0)
            } else if !revolute {
                turned((1.0, 0.0))
            } else {
                // Rx: Rz(beta) e_x is r0's row 0
                let x_form = turned(unit_pair(r0[(0, 0)], r0[(0, 1)]));
                if matches!(
                    x_form.0.kind,
                    FixedRotation::X { .. } | FixedRotation::Identity
                ) {
                    x_form
                } else {
                    // r0 = Rz Rx Rz(eps): row 2 is (sin a sin eps, sin a cos eps, cos a)
                    let (c, s) = unit_pair(r0[(2, 1)], r0[(2, 0)]);
                    turned((c, 0.0 - s))
                }
            }
        };
        let sign = j.sign() * axis_sign;
        let offset = j.offset * axis_sign - beta;
        let t_jl = Se3 {
            rotation: d[i].tr_mul(&links[i].t_joint_link.rotation),
            translation: d[i].tr_mul(&links[i].t_joint_link.translation),
        };
        let t_jl = if keep { links[i].t_joint_link } else { t_jl };
        // the joint moves about or along its kernel z (D-H tables: +-z)
        let inertia = RigidInertia::from_inertial(&link_inertials[i]).transformed(&t_jl);
        out.push(KinJoint {
            parent: j.parent,
            shape: if is_z_joint(j) {
                StepShape::of(revolute, placement.kind)
            } else {
                StepShape::General
            },
            revolute,
            sign,
            offset,
            s: Vec3::z() * sign,
            axis_sign,
            t_pj: placement,
            t_jl: (t_jl != Se3::identity()).then(|| Fixed::new(t_jl)),
            inertia,
            armature: j.drive.armature(),
            friction: j.drive.viscous != 0.0 || j.drive.coulomb != 0.0,
            viscous: j.drive.viscous,
            coulomb: j.drive.coulomb,
            iq: idx_q[i],
            iv: idx_v[i],
            ie,
            jcalc: (!is_z_joint(j)).then(|| Jcalc {
                kind: j.kind,
                axis: j.axis,
                sign: j.sign(),
                offset: j.offset,
                mimic: j.mimic.map(|m| (m.multiplier, m.offset)),
            }),
        });
    }
    let tool = parts.tool_link;
    let t_kernel_tool = match &out[tool].t_jl {
        Some(t) => t.t * parts.t_flange_tool,
        None => parts.t_flange_tool,
    };
    (out, Fixed::new(t_kernel_tool))
}

/// The constant rotations `D_i` from each body frame to its kernel frame:
/// column 2 the joint axis, column 0 chosen as the module docs say.
fn kernel_rotations(
    parts: &ModelParts,
    t_pj: &[Se3],
    is_z_joint: &dyn Fn(&Joint) -> bool,
) -> Vec<Mat3> {
    let joints = &parts.joints;
    let n = joints.len();
    // the child each body's x serves: the one towards the tool, else the first
    let mut on_tool_path = vec![false; n];
    let mut cur = Some(parts.tool_link);
    while let Some(i) = cur {
        on_tool_path[i] = true;
        cur = joints[i].parent;
    }
    let mut child: Vec<Option<usize>> = vec![None; n];
    for (c, j) in joints.iter().enumerate() {
        if let Some(p) = j.parent {
            if child[p].is_none() || (on_tool_path[c] && !on_tool_path[child[p].unwrap_or(c)]) {
                child[p] = Some(c);
            }
        }
    }
    let mut d: Vec<Mat3> = Vec::with_capacity(n);
    for (i, j) in joints.iter().enumerate() {
        if !is_z_joint(j) {
            d.push(Mat3::identity());
            continue;
        }
        let z = if j.axis == -Vec3::z() {
            Vec3::z()
        } else {
            j.axis.normalize()
        };
        // the parent's kernel x and z in joint frame i
        let parent = j.parent.map(|p| {
            let r = t_pj[i].rotation.tr_mul(&d[p]);
            (r.column(0).into_owned(), r.column(2).into_owned())
        });
        // the child's axis and joint origin in body frame i
        let next = child[i].map(|c| (t_pj[c].rotation * joints[c].axis, t_pj[c].translation));
        let x = kernel_x(&z, j.kind == JointKind::Prismatic, parent, next);
        // exactly perpendicular to z (Gram-Schmidt twice), then a coordinate
        // axis where it is one up to rounding
        let mut x = x;
        for _ in 0..2 {
            x -= z * z.dot(&x);
            x /= x.norm();
        }
        let x = snap_axis(x, &z);
        d.push(Mat3::from_columns(&[x, z.cross(&x), z]));
    }
    d
}

/// The kernel x of a body with joint axis `z`: perpendicular to `z` and, where
/// it can be, to the child's axis.
fn kernel_x(
    z: &Vec3,
    prismatic: bool,
    parent: Option<(Vec3, Vec3)>,
    next: Option<(Vec3, Vec3)>,
) -> Vec3 {
    // v's part perpendicular to z, normalised, if it has one
    let perp = |v: &Vec3| -> Option<Vec3> {
        let w = v - z * z.dot(v);
        let nw = w.norm();
        (nw > DEGENERATE).then(|| w / nw)
    };
    if prismatic {
        if let Some((px, pz)) = parent {
            // the parent's x where perpendicular (an Rx placement), else the
            // common normal of the two axes (Rz Rx)
            if px.dot(z).abs() <= SNAP {
                if let Some(x) = perp(&px) {
                    return x;
                }
            }
            if let Some(x) = unit_cross(z, &pz) {
                return x;
            }
        }
    }
    let ex = Vec3::x();
    let perpendicular_to_child = |x: &Vec3| next.is_none_or(|(nc, _)| x.dot(&nc).abs() <= SNAP);
    if ex.dot(z).abs() <= SNAP && perpendicular_to_child(&ex) {
        if let Some(x) = perp(&ex) {
            return x;
        }
    }
    if let Some((nc, pc)) = next {
        if let Some(x) = unit_cross(z, &nc) {
            return x;
        }
        // parallel axes: towards the child's axis
        if let Some(x) = perp(&pc) {
            return x;
        }
    }
    // any perpendicular: the parent's x (no offset turn), else x or y
    [parent.map(|(px, _)| px), Some(ex), Some(Vec3::y())]
        .iter()
        .flatten()
        .find_map(perp)
        .unwrap_or_else(Vec3::x)
}

/// `a x b` normalised, signed so its first nonzero coordinate is positive;
/// `None` for (nearly) parallel vectors.
fn unit_cross(a: &Vec3, b: &Vec3) -> Option<Vec3> {
    let c = a.cross(b);
    let nc = c.norm();
    if nc <= PARALLEL {
        return None;
    }
    let mut x = c / nc;
    if let Some(k) = (0..3).find(|&k| x[k].abs() > SNAP) {
        if x[k] < 0.0 {
            x = -x;
        }
    }
    Some(x)
}

/// `x` replaced by the signed coordinate axis it is within rounding of, when
/// that axis is exactly perpendicular to `z`.
fn snap_axis(x: Vec3, z: &Vec3) -> Vec3 {
    for k in 0..3 {
        let others = (0..3).filter(|&m| m != k).all(|m| x[m].abs() <= SNAP);
        if others && z[k] == 0.0 {
            let mut e = Vec3::zeros();
            e[k] = x[k].signum();
            return e;
        }
    }
    x
}
