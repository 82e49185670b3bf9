//! Parent-to-body transforms as products of elementary rotations, and the
//! symmetric 3 x 3, rigid and articulated inertias they act on, written out
//! component by component (Featherstone, *Rigid Body Dynamics Algorithms*,
//! 2008, secs. 2.8, 2.13 and 7.3).
//!
//! A D-H joint's parent-to-body transform is `Rx(alpha) Rz(theta)` plus a
//! translation. A rotation about a coordinate axis changes two components of
//! a vector (4 multiplies, not 9) and turns a symmetric 3 x 3 matrix `R S R^T`
//! with 13 multiplies (not 45): the 2 x 2 block in the rotation plane turns
//! by twice the angle, the column out of the plane like a vector.

use crate::math::{Mat3, Vec3};
use crate::spatial::RigidInertia;

/// A spatial vector as its `[angular, linear]` halves.
pub(crate) type Pair = [Vec3; 2];

/// Index of entry `(i, j)` in a [`Sym3`]: `[xx, yy, zz, xy, yz, zx]`.
#[inline(always)]
const fn at(i: usize, j: usize) -> usize {
    if i == j {
        i
    } else if i + j == 1 {
        3
    } else if i + j == 3 {
        4
    } else {
        5
    }
}

/// A symmetric 3 x 3 matrix by its six distinct entries `[xx, yy, zz, xy, yz, zx]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Sym3(pub [f64; 6]);

impl Sym3 {
    /// The upper triangle of `m` (assumed symmetric).
    #[inline(always)]
    pub(crate) fn from_mat3(m: &Mat3) -> Self {
        Sym3([
            m[(0, 0)],
            m[(1, 1)],
            m[(2, 2)],
            m[(0, 1)],
            m[(1, 2)],
            m[(0, 2)],
        ])
    }

    /// Entry `(i, j)`.
    #[inline(always)]
    pub(crate) fn get(&self, i: usize, j: usize) -> f64 {
        self.0[at(i, j)]
    }

    /// `S v`.
    #[inline(always)]
    pub(crate) fn mul(&self, v: &Vec3) -> Vec3 {
        let [xx, yy, zz, xy, yz, zx] = self.0;
        Vec3::new(
            xx * v.x + xy * v.y + zx * v.z,
            xy * v.x + yy * v.y + yz * v.z,
            zx * v.x + yz * v.y + zz * v.z,
        )
    }

    /// Column `j`.
    #[inline(always)]
    pub(crate) fn column(&self, j: usize) -> Vec3 {
        Vec3::new(self.get(0, j), self.get(1, j), self.get(2, j))
    }

    /// `S - k a a^T`.
    #[inline(always)]
    pub(crate) fn minus_outer(&self, a: &Vec3, ka: &Vec3) -> Sym3 {
        let [xx, yy, zz, xy, yz, zx] = self.0;
        Sym3([
            xx - ka.x * a.x,
            yy - ka.y * a.y,
            zz - ka.z * a.z,
            xy - ka.x * a.y,
            yz - ka.y * a.z,
            zx - ka.z * a.x,
        ])
    }

    /// `R S R^T` for `R` the rotation about the axis normal to the plane
    /// `(I, K)` (z: 0, 1; x: 1, 2; y: 2, 0) by the angle of cosine `c` and
    /// sine `s`. With `e = (S_II - S_KK) / 2` and `b = S_IK`, the pair
    /// `(e, b)` turns by twice the angle; `(S_IL, S_KL)` turns by the angle.
    #[inline(always)]
    fn turned<const I: usize, const K: usize, const L: usize>(&self, c: f64, s: f64) -> Sym3 {
        let m = &self.0;
        let (ii, kk, ik) = (m[at(I, I)], m[at(K, K)], m[at(I, K)]);
        let (il, kl) = (m[at(I, L)], m[at(K, L)]);
        let c2 = c * c - s * s;
        let s2 = 2.0 * c * s;
        let mean = 0.5 * (ii + kk);
        let e = 0.5 * (ii - kk);
        let e2 = c2 * e - s2 * ik;
        let mut out = [0.0; 6];
        out[at(I, I)] = mean + e2;
        out[at(K, K)] = mean - e2;
        out[at(I, K)] = s2 * e + c2 * ik;
        out[at(I, L)] = c * il - s * kl;
        out[at(K, L)] = s * il + c * kl;
        out[at(L, L)] = m[at(L, L)];
        Sym3(out)
    }

    /// `R S R^T`, six entries of `(R S) R^T`.
    #[inline(always)]
    fn rotated_by(&self, r: &Mat3) -> Sym3 {
        let a = r * self.full();
        let e = |k: usize, l: usize| {
            a[(k, 0)] * r[(l, 0)] + a[(k, 1)] * r[(l, 1)] + a[(k, 2)] * r[(l, 2)]
        };
        Sym3([e(0, 0), e(1, 1), e(2, 2), e(0, 1), e(1, 2), e(0, 2)])
    }

    /// As a full matrix.
    #[inline(always)]
    pub(crate) fn full(&self) -> Mat3 {
        let [xx, yy, zz, xy, yz, zx] = self.0;
        Mat3::new(xx, xy, zx, xy, yy, yz, zx, yz, zz)
    }
}

impl std::ops::AddAssign for Sym3 {
    #[inline(always)]
    fn add_assign(&mut self, o: Sym3) {
        for k in 0..6 {
            self.0[k] += o.0[k];
        }
    }
}

/// A rotation about a coordinate axis by `(cos, sin)`, or any rotation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Turn {
    Identity,
    X { c: f64, s: f64 },
    Z { c: f64, s: f64 },
    General(Mat3),
}

/// `(v_I, v_K)` turned by `(c, s)`: `(c v_I - s v_K, s v_I + c v_K)`.
#[inline(always)]
fn turn_vec<const I: usize, const K: usize>(v: &Vec3, c: f64, s: f64) -> Vec3 {
    let mut o = *v;
    o[I] = c * v[I] - s * v[K];
    o[K] = s * v[I] + c * v[K];
    o
}

/// Rows `I, K` of `b` turned by `(c, s)` (`R b`), then columns (`(R b) R^T`).
#[inline(always)]
fn turn_general<const I: usize, const K: usize>(
    b: &[[f64; 3]; 3],
    c: f64,
    s: f64,
) -> [[f64; 3]; 3] {
    let mut o = *b;
    for j in 0..3 {
        o[I][j] = c * b[I][j] - s * b[K][j];
        o[K][j] = s * b[I][j] + c * b[K][j];
    }
    for row in &mut o {
        let (ri, rk) = (row[I], row[K]);
        row[I] = c * ri - s * rk;
        row[K] = s * ri + c * rk;
    }
    o
}

impl Turn {
    /// `R v`.
    #[inline(always)]
    pub(crate) fn apply(&self, v: &Vec3) -> Vec3 {
        match *self {
            Turn::Identity => *v,
            Turn::X { c, s } => turn_vec::<1, 2>(v, c, s),
            Turn::Z { c, s } => turn_vec::<0, 1>(v, c, s),
            Turn::General(r) => r * v,
        }
    }

    /// `R^T v`.
    #[inline(always)]
    pub(crate) fn apply_t(&self, v: &Vec3) -> Vec3 {
        match *self {
            Turn::Identity => *v,
            Turn::X { c, s } => turn_vec::<1, 2>(v, c, -s),
            Turn::Z { c, s } => turn_vec::<0, 1>(v, c, -s),
            Turn::General(r) => r.tr_mul(v),
        }
    }

    /// `R S R^T` of a symmetric `S`.
    #[inline(always)]
    pub(crate) fn sandwich(&self, m: &Sym3) -> Sym3 {
        match *self {
            Turn::Identity => *m,
            Turn::X { c, s } => m.turned::<1, 2, 0>(c, s),
            Turn::Z { c, s } => m.turned::<0, 1, 2>(c, s),
            Turn::General(r) => m.rotated_by(&r),
        }
    }

    /// `R B R^T` of any `B` (row-major).
    #[inline(always)]
    pub(crate) fn sandwich_general(&self, b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
        match *self {
            Turn::Identity => *b,
            Turn::X { c, s } => turn_general::<1, 2>(b, c, s),
            Turn::Z { c, s } => turn_general::<0, 1>(b, c, s),
            Turn::General(r) => {
                let m = r * Mat3::from_fn(|i, j| b[i][j]) * r.transpose();
                std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
            }
        }
    }
}

/// The transform from a body's parent frame to the body frame: rotation
/// `R = fixed * motion` (the constant placement's, then the joint's),
/// body origin at `p` in the parent. Force and inertia go body -> parent,
/// motion parent -> body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Step {
    pub motion: Turn,
    pub fixed: Turn,
    pub p: Vec3,
}

impl Default for Step {
    fn default() -> Self {
        Step {
            motion: Turn::Identity,
            fixed: Turn::Identity,
            p: Vec3::zeros(),
        }
    }
}

/// A parent-to-body transform: rotation `R` (body axes in the parent) and
/// the body origin `p` in the parent; force and inertia go body -> parent,
/// motion parent -> body. Implemented by the general [`Step`] and by the
/// D-H shape [`ZxStep`], so each kernel is compiled for both.
pub(crate) trait Transport {
    /// `R v`, body axes to parent axes.
    fn rotate(&self, v: &Vec3) -> Vec3;
    /// `R^T v`, parent axes to body axes.
    fn rotate_t(&self, v: &Vec3) -> Vec3;
    /// `R S R^T` of a symmetric `S`.
    fn sandwich(&self, m: &Sym3) -> Sym3;
    /// `R B R^T` of any `B` (row-major).
    fn sandwich_general(&self, b: &[[f64; 3]; 3]) -> [[f64; 3]; 3];
    /// The body origin in the parent.
    fn p(&self) -> &Vec3;

    /// A motion `(w, v)` of the parent in body coordinates: `(R^T w, R^T (v + w x p))`.
    #[inline(always)]
    fn motion_to_body(&self, m: &Pair) -> Pair {
        [
            self.rotate_t(&m[0]),
            self.rotate_t(&(m[1] + m[0].cross(self.p()))),
        ]
    }

    /// A force `(n, f)` of the body in parent coordinates: `(R n + p x R f, R f)`.
    #[inline(always)]
    fn force_to_parent(&self, f: &Pair) -> Pair {
        let rf = self.rotate(&f[1]);
        [self.rotate(&f[0]) + self.p().cross(&rf), rf]
    }

    /// A rigid inertia of the body in parent coordinates (Featherstone eq.
    /// 2.66): `h' = R h + m p`, `I' = R I R^T + d 1 - (p u^T + u p^T)` with
    /// `u = R h + m p / 2`, `d = 2 (R h) . p + m |p|^2`.
    #[inline(always)]
    fn inertia_to_parent(&self, b: &CompactInertia) -> CompactInertia {
        let p = self.p();
        let rh = self.rotate(&b.h);
        let ri = self.sandwich(&b.i);
        let u = rh + p * (0.5 * b.mass);
        let d = 2.0 * rh.dot(p) + b.mass * p.norm_squared();
        let [xx, yy, zz, xy, yz, zx] = ri.0;
        CompactInertia {
            mass: b.mass,
            h: rh + p * b.mass,
            i: Sym3([
                xx + d - 2.0 * p.x * u.x,
                yy + d - 2.0 * p.y * u.y,
                zz + d - 2.0 * p.z * u.z,
                xy - (p.x * u.y + u.x * p.y),
                yz - (p.y * u.z + u.y * p.z),
                zx - (p.z * u.x + u.z * p.x),
            ]),
        }
    }

    /// An articulated inertia of the body in parent coordinates, `X^* I X`
    /// (Featherstone eq. 7.39's `^i X_lambda^T I^a_i ^i X_lambda`): the three
    /// blocks turned, `A' = R A R^T` (likewise B', C'), then moved by `p`
    /// with `P = [p]x`: `C'' = C'`, `B'' = B' + P C'`, `A'' = A' + W + W^T`
    /// with `W = P (B' + P C' / 2)^T`.
    #[inline(always)]
    fn articulated_to_parent(&self, ia: &ArticulatedInertia) -> ArticulatedInertia {
        let a = self.sandwich(&ia.a);
        let b = self.sandwich_general(&ia.b);
        let c = self.sandwich(&ia.c);
        let p = self.p();
        // E = P C, column j = p x C[:, j]; B'' = B' + E; X = B' + E / 2
        let mut bb = b;
        let mut x = b;
        for j in 0..3 {
            let cj = c.column(j);
            let e = p.cross(&cj);
            for r in 0..3 {
                bb[r][j] += e[r];
                x[r][j] += 0.5 * e[r];
            }
        }
        // W = P X^T, column j = p x (row j of X)
        let w: [Vec3; 3] = std::array::from_fn(|j| p.cross(&Vec3::new(x[j][0], x[j][1], x[j][2])));
        let [xx, yy, zz, xy, yz, zx] = a.0;
        // W[r][j] = w[j][r]
        ArticulatedInertia {
            a: Sym3([
                xx + 2.0 * w[0][0],
                yy + 2.0 * w[1][1],
                zz + 2.0 * w[2][2],
                xy + w[1][0] + w[0][1],
                yz + w[2][1] + w[1][2],
                zx + w[0][2] + w[2][0],
            ]),
            b: bb,
            c,
        }
    }
}

impl Transport for Step {
    #[inline(always)]
    fn rotate(&self, v: &Vec3) -> Vec3 {
        self.fixed.apply(&self.motion.apply(v))
    }
    #[inline(always)]
    fn rotate_t(&self, v: &Vec3) -> Vec3 {
        self.motion.apply_t(&self.fixed.apply_t(v))
    }
    #[inline(always)]
    fn sandwich(&self, m: &Sym3) -> Sym3 {
        self.fixed.sandwich(&self.motion.sandwich(m))
    }
    #[inline(always)]
    fn sandwich_general(&self, b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
        self.fixed
            .sandwich_general(&self.motion.sandwich_general(b))
    }
    #[inline(always)]
    fn p(&self) -> &Vec3 {
        &self.p
    }
}

/// The twist `Rx(alpha)` of a [`ZxStep`]: any angle.
pub(crate) const TWIST_ANY: u8 = 0;
/// No twist (`alpha = 0`).
pub(crate) const TWIST_NONE: u8 = 1;
/// A quarter turn (`alpha = +-90 deg`, `cos = 0`, `sin = +-1` exactly): the
/// twist swaps two components and flips a sign, no multiply.
pub(crate) const TWIST_QUARTER: u8 = 2;

/// The D-H shape of a [`Step`]: `R = Rx(alpha) Rz(theta)` by the cosines and
/// sines `(ca, sa)` and `(c, s)`, body origin at `p` in the parent; `TWIST`
/// says which products the twist needs (see [`TWIST_ANY`]). With `TURN`
/// false the joint turn is the identity (`c = 1`, `s = 0`: a prismatic
/// joint along z, its travel in `p`) and its products are skipped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ZxStep<const TWIST: u8, const TURN: bool = true> {
    pub c: f64,
    pub s: f64,
    pub ca: f64,
    pub sa: f64,
    pub p: Vec3,
}

/// A [`ZxStep`] by the shape of its twist.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum ZxTransport {
    Any(ZxStep<TWIST_ANY>),
    None(ZxStep<TWIST_NONE>),
    Quarter(ZxStep<TWIST_QUARTER>),
}

impl ZxTransport {
    /// From the joint turn `(c, s)`, the twist `(ca, sa)` and the origin `p`.
    #[inline(always)]
    pub(crate) fn new(c: f64, s: f64, ca: f64, sa: f64, p: Vec3) -> Self {
        if sa == 0.0 && ca == 1.0 {
            ZxTransport::None(ZxStep { c, s, ca, sa, p })
        } else if ca == 0.0 && (sa == 1.0 || sa == -1.0) {
            ZxTransport::Quarter(ZxStep { c, s, ca, sa, p })
        } else {
            ZxTransport::Any(ZxStep { c, s, ca, sa, p })
        }
    }
}

/// `$body` with `$t` bound to the D-H shape of the [`Step`] `$step` when it
/// has one (each shape compiled separately), else to `$step` itself.
macro_rules! with_transport {
    ($step:expr, |$t:ident| $body:expr) => {
        match $step.as_dh() {
            Some($crate::spatial::elementary::ZxTransport::Any($t)) => $body,
            Some($crate::spatial::elementary::ZxTransport::None($t)) => $body,
            Some($crate::spatial::elementary::ZxTransport::Quarter($t)) => $body,
            None => {
                let $t = $step;
                $body
            }
        }
    };
}
pub(crate) use with_transport;

impl Step {
    /// The D-H shape of this step, if it has it.
    #[inline(always)]
    pub(crate) fn as_dh(&self) -> Option<ZxTransport> {
        match (self.motion, self.fixed) {
            (Turn::Z { c, s }, Turn::X { c: ca, s: sa }) => {
                Some(ZxTransport::new(c, s, ca, sa, self.p))
            }
            (Turn::Z { c, s }, Turn::Identity) => Some(ZxTransport::new(c, s, 1.0, 0.0, self.p)),
            _ => None,
        }
    }
}

/// `Rx(+-90 deg) v` for `sa = +-1`: `(x, -sa z, sa y)`.
#[inline(always)]
fn quarter_vec(v: &Vec3, sa: f64) -> Vec3 {
    Vec3::new(v.x, -sa * v.z, sa * v.y)
}

impl<const TWIST: u8, const TURN: bool> Transport for ZxStep<TWIST, TURN> {
    #[inline(always)]
    fn rotate(&self, v: &Vec3) -> Vec3 {
        let v = if TURN {
            turn_vec::<0, 1>(v, self.c, self.s)
        } else {
            *v
        };
        match TWIST {
            TWIST_NONE => v,
            TWIST_QUARTER => quarter_vec(&v, self.sa),
            _ => turn_vec::<1, 2>(&v, self.ca, self.sa),
        }
    }
    #[inline(always)]
    fn rotate_t(&self, v: &Vec3) -> Vec3 {
        let v = match TWIST {
            TWIST_NONE => *v,
            TWIST_QUARTER => quarter_vec(v, -self.sa),
            _ => turn_vec::<1, 2>(v, self.ca, -self.sa),
        };
        if TURN {
            turn_vec::<0, 1>(&v, self.c, -self.s)
        } else {
            v
        }
    }
    #[inline(always)]
    fn sandwich(&self, m: &Sym3) -> Sym3 {
        let m = if TURN {
            m.turned::<0, 1, 2>(self.c, self.s)
        } else {
            *m
        };
        match TWIST {
            TWIST_NONE => m,
            TWIST_QUARTER => {
                // yy <-> zz, yz -> -yz, (xy, zx) -> (-sa zx, sa xy)
                let [xx, yy, zz, xy, yz, zx] = m.0;
                let sa = self.sa;
                Sym3([xx, zz, yy, -sa * zx, -yz, sa * xy])
            }
            _ => m.turned::<1, 2, 0>(self.ca, self.sa),
        }
    }
    #[inline(always)]
    fn sandwich_general(&self, b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
        let b = if TURN {
            turn_general::<0, 1>(b, self.c, self.s)
        } else {
            *b
        };
        match TWIST {
            TWIST_NONE => b,
            TWIST_QUARTER => {
                // rows (1, 2) -> (-sa row 2, sa row 1), then columns likewise
                let sa = self.sa;
                let r: [[f64; 3]; 3] = [b[0], b[2].map(|x| -sa * x), b[1].map(|x| sa * x)];
                r.map(|row| [row[0], -sa * row[2], sa * row[1]])
            }
            _ => turn_general::<1, 2>(&b, self.ca, self.sa),
        }
    }
    #[inline(always)]
    fn p(&self) -> &Vec3 {
        &self.p
    }
}

/// A rigid inertia about the body origin, body axes (as [`RigidInertia`]),
/// with the rotational inertia by its six distinct entries.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct CompactInertia {
    pub mass: f64,
    pub h: Vec3,
    pub i: Sym3,
}

impl CompactInertia {
    #[inline(always)]
    pub(crate) fn of(b: &RigidInertia) -> Self {
        CompactInertia {
            mass: b.mass,
            h: b.h,
            i: Sym3::from_mat3(&b.i_o),
        }
    }
}

impl std::ops::AddAssign for CompactInertia {
    #[inline(always)]
    fn add_assign(&mut self, o: CompactInertia) {
        self.mass += o.mass;
        self.h += o.h;
        self.i += o.i;
    }
}

/// An articulated-body inertia `[[A, B], [B^T, C]]` acting on `[w; v]`
/// (Featherstone sec. 7.1), A and C symmetric, B row-major.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct ArticulatedInertia {
    pub a: Sym3,
    pub b: [[f64; 3]; 3],
    pub c: Sym3,
}

impl ArticulatedInertia {
    /// A rigid body's: `A = I_o`, `B = [h]x`, `C = m 1`.
    #[inline(always)]
    pub(crate) fn rigid(r: &RigidInertia) -> Self {
        let h = &r.h;
        let m = r.mass;
        ArticulatedInertia {
            a: Sym3::from_mat3(&r.i_o),
            b: [[0.0, -h.z, h.y], [h.z, 0.0, -h.x], [-h.y, h.x, 0.0]],
            c: Sym3([m, m, m, 0.0, 0.0, 0.0]),
        }
    }

    /// `B v`.
    #[inline(always)]
    pub(crate) fn b_mul(&self, v: &Vec3) -> Vec3 {
        let b = &self.b;
        Vec3::new(
            b[0][0] * v.x + b[0][1] * v.y + b[0][2] * v.z,
            b[1][0] * v.x + b[1][1] * v.y + b[1][2] * v.z,
            b[2][0] * v.x + b[2][1] * v.y + b[2][2] * v.z,
        )
    }

    /// `B^T v`.
    #[inline(always)]
    pub(crate) fn bt_mul(&self, v: &Vec3) -> Vec3 {
        let b = &self.b;
        Vec3::new(
            b[0][0] * v.x + b[1][0] * v.y + b[2][0] * v.z,
            b[0][1] * v.x + b[1][1] * v.y + b[2][1] * v.z,
            b[0][2] * v.x + b[1][2] * v.y + b[2][2] * v.z,
        )
    }

    /// `I m` of a motion `m = (w, v)`: `(A w + B v, B^T w + C v)`.
    #[inline(always)]
    pub(crate) fn mul(&self, m: &Pair) -> Pair {
        [
            self.a.mul(&m[0]) + self.b_mul(&m[1]),
            self.bt_mul(&m[0]) + self.c.mul(&m[1]),
        ]
    }

    /// `I m` of a motion `m = (w, v)` whose z components are zero (the
    /// velocity product `v x S qd` of a z-axis revolute joint): columns x, y only.
    #[inline(always)]
    pub(crate) fn mul_planar(&self, m: &Pair) -> Pair {
        let (a, b, c) = (&self.a.0, &self.b, &self.c.0);
        let [wx, wy, _] = [m[0].x, m[0].y, m[0].z];
        let [vx, vy, _] = [m[1].x, m[1].y, m[1].z];
        // Sym3 order [xx, yy, zz, xy, yz, zx]
        [
            Vec3::new(
                a[0] * wx + a[3] * wy + b[0][0] * vx + b[0][1] * vy,
                a[3] * wx + a[1] * wy + b[1][0] * vx + b[1][1] * vy,
                a[5] * wx + a[4] * wy + b[2][0] * vx + b[2][1] * vy,
            ),
            Vec3::new(
                b[0][0] * wx + b[1][0] * wy + c[0] * vx + c[3] * vy,
                b[0][1] * wx + b[1][1] * wy + c[3] * vx + c[1] * vy,
                b[0][2] * wx + b[1][2] * wy + c[5] * vx + c[4] * vy,
            ),
        ]
    }

    /// `I - U (k U)^T` for `U = (u0, u1)` (the rank-1 update of eq. 7.40 with `k = 1 / D`).
    #[inline(always)]
    pub(crate) fn minus_outer(&self, u: &Pair, k: f64) -> Self {
        let (k0, k1) = (u[0] * k, u[1] * k);
        let mut b = self.b;
        for (r, row) in b.iter_mut().enumerate() {
            for (j, e) in row.iter_mut().enumerate() {
                *e -= k0[r] * u[1][j];
            }
        }
        ArticulatedInertia {
            a: self.a.minus_outer(&u[0], &k0),
            b,
            c: self.c.minus_outer(&u[1], &k1),
        }
    }
}

impl std::ops::AddAssign for ArticulatedInertia {
    #[inline(always)]
    fn add_assign(&mut self, o: ArticulatedInertia) {
        self.a += o.a;
        self.c += o.c;
        for r in 0..3 {
            for j in 0..3 {
                self.b[r][j] += o.b[r][j];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::Se3;
    use crate::spatial::rotation_about;

    fn sym() -> Sym3 {
        Sym3([0.3, 0.2, 0.25, 0.01, -0.03, 0.02])
    }

    #[test]
    fn elementary_sandwiches_match_the_matrix_products() {
        let s = sym();
        for (axis, turn) in [
            (
                Vec3::x(),
                Turn::X {
                    c: 0.7f64.cos(),
                    s: 0.7f64.sin(),
                },
            ),
            (
                Vec3::z(),
                Turn::Z {
                    c: 0.7f64.cos(),
                    s: 0.7f64.sin(),
                },
            ),
        ] {
            let r = rotation_about(&axis, 0.7);
            let want = r * s.full() * r.transpose();
            assert!((turn.sandwich(&s).full() - want).abs().max() < 1e-15);
            assert!((Turn::General(r).sandwich(&s).full() - want).abs().max() < 1e-15);
            let b = [[0.1, -0.4, 0.3], [0.7, 0.2, -0.5], [0.6, -0.8, 0.9]];
            let bm = Mat3::from_fn(|i, j| b[i][j]);
            let want = r * bm * r.transpose();
            let got = turn.sandwich_general(&b);
            let got = Mat3::from_fn(|i, j| got[i][j]);
            assert!((got - want).abs().max() < 1e-15);
            let v = Vec3::new(0.3, -1.2, 0.8);
            assert!((turn.apply(&v) - r * v).norm() < 1e-15);
            assert!((turn.apply_t(&v) - r.transpose() * v).norm() < 1e-15);
        }
    }

    #[test]
    fn every_twist_shape_matches_the_general_step() {
        let b = RigidInertia {
            mass: 2.0,
            h: Vec3::new(0.2, -0.4, 0.6),
            i_o: sym().full(),
        };
        let ia = ArticulatedInertia {
            a: sym(),
            b: [[0.1, -0.4, 0.3], [0.7, 0.2, -0.5], [0.6, -0.8, 0.9]],
            c: Sym3([1.3, 1.1, 0.9, 0.05, -0.02, 0.07]),
        };
        let (c, s) = (0.4f64.cos(), 0.4f64.sin());
        let p = Vec3::new(0.5, 0.1, -0.4);
        for (ca, sa) in [
            (1.0, 0.0),
            (0.0, 1.0),
            (0.0, -1.0),
            (0.3f64.cos(), 0.3f64.sin()),
        ] {
            let general = Step {
                motion: Turn::Z { c, s },
                fixed: Turn::General(Mat3::new(1.0, 0.0, 0.0, 0.0, ca, -sa, 0.0, sa, ca)),
                p,
            };
            let step = Step {
                motion: Turn::Z { c, s },
                fixed: Turn::X { c: ca, s: sa },
                p,
            };
            let m = [Vec3::new(0.3, -1.2, 0.8), Vec3::new(-0.5, 0.9, 0.2)];
            with_transport!(step, |t| {
                let (x, y) = (t.motion_to_body(&m), general.motion_to_body(&m));
                assert!((x[0] - y[0]).norm() + (x[1] - y[1]).norm() < 1e-15);
                let (x, y) = (t.force_to_parent(&m), general.force_to_parent(&m));
                assert!((x[0] - y[0]).norm() + (x[1] - y[1]).norm() < 1e-15);
                let (x, y) = (
                    t.inertia_to_parent(&CompactInertia::of(&b)),
                    general.inertia_to_parent(&CompactInertia::of(&b)),
                );
                assert!(
                    (x.h - y.h).norm() < 1e-15 && (x.i.full() - y.i.full()).abs().max() < 1e-15
                );
                let (x, y) = (
                    t.articulated_to_parent(&ia),
                    general.articulated_to_parent(&ia),
                );
                assert!((x.a.full() - y.a.full()).abs().max() < 1e-15);
                assert!((x.c.full() - y.c.full()).abs().max() < 1e-15);
                for i in 0..3 {
                    for j in 0..3 {
                        assert!((x.b[i][j] - y.b[i][j]).abs() < 1e-15);
                    }
                }
            });
        }
    }

    #[test]
    fn inertia_to_parent_matches_the_rigid_transform() {
        let b = RigidInertia {
            mass: 2.0,
            h: Vec3::new(0.2, -0.4, 0.6),
            i_o: sym().full(),
        };
        let step = Step {
            motion: Turn::Z {
                c: 0.4f64.cos(),
                s: 0.4f64.sin(),
            },
            fixed: Turn::X {
                c: (-1.1f64).cos(),
                s: (-1.1f64).sin(),
            },
            p: Vec3::new(0.5, 0.1, -0.4),
        };
        let r = rotation_about(&Vec3::x(), -1.1) * rotation_about(&Vec3::z(), 0.4);
        let want = b.transformed(&Se3::new(r, step.p));
        let got = step.inertia_to_parent(&CompactInertia::of(&b));
        assert!((got.h - want.h).norm() < 1e-15);
        assert!((got.i.full() - want.i_o).abs().max() < 1e-15);
        // the articulated transform of a rigid inertia is the rigid transform
        let art = step.articulated_to_parent(&ArticulatedInertia::rigid(&b));
        let rigid = ArticulatedInertia::rigid(&want);
        assert!((art.a.full() - rigid.a.full()).abs().max() < 1e-15);
        assert!((art.c.full() - rigid.c.full()).abs().max() < 1e-15);
        for i in 0..3 {
            for j in 0..3 {
                assert!((art.b[i][j] - rigid.b[i][j]).abs() < 1e-15);
            }
        }
    }
}
