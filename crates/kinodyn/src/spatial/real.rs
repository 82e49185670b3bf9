//! 3-vectors, 3 x 3 matrices and poses over a scalar that is one state
//! (`f64`) or [`LANES`] states at once ([`Lane`], structure of arrays), so
//! that a kernel written once over [`Real`] runs one state or a lane group:
//! the operations are the same, in the same order, per lane.
//!
//! **Bit for bit.** Every operation is IEEE addition, subtraction or
//! multiplication in a fixed order (nalgebra's: `a.dot(b)` is `(a0 b0 + a1
//! b1) + a2 b2`, `m * v` sums the columns in order, `a.cross(b)` is `a_y b_z
//! - a_z b_y, ...`), and Rust never contracts a multiply and an add into an
//! FMA, so a lane of a [`Lane`] kernel equals the `f64` kernel of its state
//! bit for bit (NaN payloads aside, which IEEE leaves open). The sines and
//! cosines are [`crate::math::sin_cos`], lane by lane.
//!
//! **SIMD.** A [`Lane`] operation is a plain `[f64; 4]` loop that LLVM turns
//! into packed instructions (SSE2 on the default x86-64 target; the batch
//! kernels are compiled a second time for AVX2 by `multiversion`).

use crate::math::{Mat3, Vec3, sin_cos, sin_cos_lanes};
use crate::spatial::Se3;

/// States per lane group (one AVX2 register per lane vector).
pub const LANES: usize = 4;

/// One scalar in [`LANES`] states.
pub(crate) type Lane = [f64; LANES];

/// A scalar of one state or of a lane group.
pub(crate) trait Real: Copy + Default + std::fmt::Debug {
    /// The same value in every state.
    fn splat(x: f64) -> Self;
    fn add(self, o: Self) -> Self;
    fn sub(self, o: Self) -> Self;
    fn mul(self, o: Self) -> Self;
    /// `c * self` for a constant `c`.
    fn scale(self, c: f64) -> Self;
    /// `f` of each state's value.
    fn map(self, f: impl Fn(f64) -> f64) -> Self;
    /// `f` of each state's values of `self` and `o`.
    fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self;
    /// `(sin, cos)` by [`crate::math::sin_cos`].
    fn sin_cos(self) -> (Self, Self);
    /// States held (1 or [`LANES`]).
    const WIDTH: usize;
    /// The value in state `l`.
    fn lane(self, l: usize) -> f64;
    /// The scalar whose state `l` is `f(l)`.
    fn from_lanes(f: impl Fn(usize) -> f64) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        self + o
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        self - o
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        self * o
    }
    #[inline(always)]
    fn scale(self, c: f64) -> Self {
        c * self
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        f(self)
    }
    #[inline(always)]
    fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        f(self, o)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        sin_cos(self)
    }
    const WIDTH: usize = 1;
    #[inline(always)]
    fn lane(self, _: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn from_lanes(f: impl Fn(usize) -> f64) -> Self {
        f(0)
    }
}

impl Real for Lane {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        [x; LANES]
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        std::array::from_fn(|l| self[l] + o[l])
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        std::array::from_fn(|l| self[l] - o[l])
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        std::array::from_fn(|l| self[l] * o[l])
    }
    #[inline(always)]
    fn scale(self, c: f64) -> Self {
        std::array::from_fn(|l| c * self[l])
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        std::array::from_fn(|l| f(self[l]))
    }
    #[inline(always)]
    fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        std::array::from_fn(|l| f(self[l], o[l]))
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        sin_cos_lanes(self)
    }
    const WIDTH: usize = LANES;
    #[inline(always)]
    fn lane(self, l: usize) -> f64 {
        self[l]
    }
    #[inline(always)]
    fn from_lanes(f: impl Fn(usize) -> f64) -> Self {
        std::array::from_fn(f)
    }
}

/// A 3-vector.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct V3<T> {
    pub x: T,
    pub y: T,
    pub z: T,
}

impl<T: Real> V3<T> {
    /// The vector whose state `l` is `v[l]`.
    #[inline(always)]
    pub(crate) fn gather(v: &[Vec3]) -> Self {
        V3 {
            x: T::from_lanes(|l| v[l].x),
            y: T::from_lanes(|l| v[l].y),
            z: T::from_lanes(|l| v[l].z),
        }
    }
}

impl<T: Real> V3<T> {
    #[inline(always)]
    pub(crate) fn splat(v: &Vec3) -> Self {
        V3 {
            x: T::splat(v.x),
            y: T::splat(v.y),
            z: T::splat(v.z),
        }
    }
    #[inline(always)]
    pub(crate) fn add(self, o: V3<T>) -> V3<T> {
        V3 {
            x: self.x.add(o.x),
            y: self.y.add(o.y),
            z: self.z.add(o.z),
        }
    }
    /// `self * c` for a constant `c`.
    #[inline(always)]
    pub(crate) fn times_c(self, c: f64) -> V3<T> {
        V3 {
            x: self.x.scale(c),
            y: self.y.scale(c),
            z: self.z.scale(c),
        }
    }
    /// `self x o`.
    #[inline(always)]
    pub(crate) fn cross(self, o: V3<T>) -> V3<T> {
        V3 {
            x: self.y.mul(o.z).sub(self.z.mul(o.y)),
            y: self.z.mul(o.x).sub(self.x.mul(o.z)),
            z: self.x.mul(o.y).sub(self.y.mul(o.x)),
        }
    }
    /// `self x c` for a constant `c`.
    #[inline(always)]
    pub(crate) fn cross_c(self, c: &Vec3) -> V3<T> {
        V3 {
            x: self.y.scale(c.z).sub(self.z.scale(c.y)),
            y: self.z.scale(c.x).sub(self.x.scale(c.z)),
            z: self.x.scale(c.y).sub(self.y.scale(c.x)),
        }
    }
}

impl V3<f64> {
    #[inline(always)]
    pub(crate) fn to_vec3(self) -> Vec3 {
        Vec3::new(self.x, self.y, self.z)
    }
}

/// `c x v` for a constant `c`.
#[inline(always)]
pub(crate) fn c_cross<T: Real>(c: &Vec3, v: V3<T>) -> V3<T> {
    V3 {
        x: v.z.scale(c.y).sub(v.y.scale(c.z)),
        y: v.x.scale(c.z).sub(v.z.scale(c.x)),
        z: v.y.scale(c.x).sub(v.x.scale(c.y)),
    }
}

/// `m * v` for a constant matrix: the columns summed in order.
#[inline(always)]
pub(crate) fn c_mul<T: Real>(m: &Mat3, v: V3<T>) -> V3<T> {
    let row = |j: usize| {
        v.x.scale(m[(j, 0)])
            .add(v.y.scale(m[(j, 1)]))
            .add(v.z.scale(m[(j, 2)]))
    };
    V3 {
        x: row(0),
        y: row(1),
        z: row(2),
    }
}

/// A 3 x 3 matrix, by columns.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct M3<T> {
    pub c: [V3<T>; 3],
}

impl<T: Real> M3<T> {
    #[inline(always)]
    pub(crate) fn splat(m: &Mat3) -> Self {
        let col = |j: usize| V3 {
            x: T::splat(m[(0, j)]),
            y: T::splat(m[(1, j)]),
            z: T::splat(m[(2, j)]),
        };
        M3 {
            c: [col(0), col(1), col(2)],
        }
    }
    /// `self^T v`: component `i` is column `i` dotted with `v`.
    #[inline(always)]
    pub(crate) fn tr_mul(&self, v: V3<T>) -> V3<T> {
        let dot = |a: &V3<T>| a.x.mul(v.x).add(a.y.mul(v.y)).add(a.z.mul(v.z));
        V3 {
            x: dot(&self.c[0]),
            y: dot(&self.c[1]),
            z: dot(&self.c[2]),
        }
    }
    /// `self v`: the columns scaled by `v` and summed in order.
    #[inline(always)]
    pub(crate) fn mul(&self, v: V3<T>) -> V3<T> {
        let [a, b, c] = &self.c;
        V3 {
            x: a.x.mul(v.x).add(b.x.mul(v.y)).add(c.x.mul(v.z)),
            y: a.y.mul(v.x).add(b.y.mul(v.y)).add(c.y.mul(v.z)),
            z: a.z.mul(v.x).add(b.z.mul(v.y)).add(c.z.mul(v.z)),
        }
    }
}

/// `r * rot(e, theta)` for the coordinate axis e that turns column I
/// towards column K, by the angle's cosine `c` and sine `s`: column I ->
/// `c col_I + s col_K`, column K -> `c col_K - s col_I` (z: I, K = 0, 1;
/// x: 1, 2).
#[inline(always)]
pub(crate) fn turn<T: Real, const I: usize, const K: usize>(r: &M3<T>, c: T, s: T) -> M3<T> {
    let mut out = *r;
    let (ci, ck) = (r.c[I], r.c[K]);
    let plus = |a: T, b: T| a.mul(c).add(b.mul(s));
    let minus = |a: T, b: T| a.mul(c).sub(b.mul(s));
    out.c[I] = V3 {
        x: plus(ci.x, ck.x),
        y: plus(ci.y, ck.y),
        z: plus(ci.z, ck.z),
    };
    out.c[K] = V3 {
        x: minus(ck.x, ci.x),
        y: minus(ck.y, ci.y),
        z: minus(ck.z, ci.z),
    };
    out
}

/// `m * a` for a constant vector: the columns scaled and summed in order.
#[inline(always)]
pub(crate) fn mul_c<T: Real>(m: &M3<T>, a: &Vec3) -> V3<T> {
    let [c0, c1, c2] = &m.c;
    V3 {
        x: c0.x.scale(a.x).add(c1.x.scale(a.y)).add(c2.x.scale(a.z)),
        y: c0.y.scale(a.x).add(c1.y.scale(a.y)).add(c2.y.scale(a.z)),
        z: c0.z.scale(a.x).add(c1.z.scale(a.y)).add(c2.z.scale(a.z)),
    }
}

/// `m * b` for a constant matrix, column by column (nalgebra's gemm).
#[inline(always)]
pub(crate) fn mul_cm<T: Real>(m: &M3<T>, b: &Mat3) -> M3<T> {
    let col = |j: usize| mul_c(m, &b.column(j).into_owned());
    M3 {
        c: [col(0), col(1), col(2)],
    }
}

/// A pose: rotation and translation.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Pose<T> {
    pub r: M3<T>,
    pub p: V3<T>,
}

impl<T: Real> Pose<T> {
    #[inline(always)]
    pub(crate) fn splat(t: &Se3) -> Self {
        Pose {
            r: M3::splat(&t.rotation),
            p: V3::splat(&t.translation),
        }
    }
    /// The pose whose state `l` is `t[l]`.
    #[inline(always)]
    pub(crate) fn gather(t: &[Se3]) -> Self {
        let col = |j: usize| V3 {
            x: T::from_lanes(|l| t[l].rotation[(0, j)]),
            y: T::from_lanes(|l| t[l].rotation[(1, j)]),
            z: T::from_lanes(|l| t[l].rotation[(2, j)]),
        };
        Pose {
            r: M3 {
                c: [col(0), col(1), col(2)],
            },
            p: V3 {
                x: T::from_lanes(|l| t[l].translation.x),
                y: T::from_lanes(|l| t[l].translation.y),
                z: T::from_lanes(|l| t[l].translation.z),
            },
        }
    }
    /// `self * o`.
    #[inline(always)]
    pub(crate) fn compose(&self, o: &Pose<T>) -> Pose<T> {
        Pose {
            r: M3 {
                c: o.r.c.map(|c| self.r.mul(c)),
            },
            p: self.r.mul(o.p).add(self.p),
        }
    }
    /// `self * t` (`Se3`'s product) for a constant `t`.
    #[inline(always)]
    pub(crate) fn times(&self, t: &Se3) -> Pose<T> {
        Pose {
            r: mul_cm(&self.r, &t.rotation),
            p: mul_c(&self.r, &t.translation).add(self.p),
        }
    }
}

impl Pose<f64> {
    #[inline(always)]
    pub(crate) fn from_se3(t: &Se3) -> Self {
        Pose::splat(t)
    }
    #[inline(always)]
    pub(crate) fn to_se3(self) -> Se3 {
        let c = |v: V3<f64>| Vec3::new(v.x, v.y, v.z);
        Se3 {
            rotation: Mat3::from_columns(&[c(self.r.c[0]), c(self.r.c[1]), c(self.r.c[2])]),
            translation: c(self.p),
        }
    }
}

impl Pose<Lane> {
    /// Lane `l` as an `Se3`.
    #[inline(always)]
    pub(crate) fn get(&self, l: usize) -> Se3 {
        let mut t = Se3::identity();
        for (j, col) in self.r.c.iter().enumerate() {
            t.rotation[(0, j)] = col.x[l];
            t.rotation[(1, j)] = col.y[l];
            t.rotation[(2, j)] = col.z[l];
        }
        t.translation = Vec3::new(self.p.x[l], self.p.y[l], self.p.z[l]);
        t
    }
}
