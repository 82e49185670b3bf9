//! RNEA, ABA and FK over [`LANES`] states at once, in structure-of-arrays
//! lanes: every scalar of [`crate::dynamics::rnea`] (and of `fk`)
//! becomes a `[f64; LANES]` of the same quantity in `LANES` different
//! states, while the joint structure (parent, axis, joint kind, constants)
//! is shared by all lanes, so every branch stays scalar and every arithmetic
//! step is one packed operation (Featherstone 2008 sec. 5.3 and 7.3, as the
//! scalar kernels).
//!
//! **Bit for bit the scalar kernels.** Each lane performs exactly the
//! floating-point operations of `rnea_impl` (`fk`) in the same order
//! (nalgebra's `a.dot(b)` is `(a0 b0 + a1 b1) + a2 b2`, `m * v` sums the
//! columns in order, `a * b` is `a` times each column of `b`, `a.cross(b)` is
//! `a_y b_z - a_z b_y, ...`), and Rust never contracts a multiply and an add
//! into an FMA, so every lane equals the scalar kernel of its state bit for
//! bit (tests/batch_lanes.rs checks it on random D-H robots, trees with
//! general axes, drives with friction and armature; NaN payloads aside,
//! which IEEE leaves open). The sines and cosines are
//! [`crate::math::sin_cos`] lane by lane (libm is scalar); a revolute joint
//! about a general axis builds its rotation lane by lane with the scalar
//! [`KinJoint::moved`], the only per-state fallback. A change to the
//! operation order of a scalar kernel must be mirrored here (the tests
//! catch any difference).
//!
//! **SIMD.** The lane loops are plain `[f64; 4]` loops that LLVM turns into
//! packed instructions: SSE2 (2 wide) on the default x86-64 target, and the
//! block functions are compiled a second time for AVX2 (4 wide) by the
//! `multiversion` crate, which picks the clone at run time by CPU feature
//! detection (safe code; no `unsafe` in this crate). Only AVX2 is enabled, not
//! FMA, though even then LLVM would not fuse without fast-math flags. On an
//! AVX2 machine the tests run the AVX2 clone only; the SSE2 one is the same
//! source.

use super::{OutBlock, States, Worker};
use crate::math::{Mat3, Vec3, sin_cos_lanes};
use crate::model::Model;
use crate::model::kin::{Fixed, FixedRotation, KinJoint};
use crate::spatial::Se3;
use multiversion::multiversion;

/// States per lane group (one AVX2 register per lane vector).
pub const LANES: usize = 4;

/// One scalar in [`LANES`] states.
type Lane = [f64; LANES];

#[inline(always)]
fn lanes(f: impl Fn(usize) -> f64) -> Lane {
    std::array::from_fn(f)
}

#[inline(always)]
fn add(a: Lane, b: Lane) -> Lane {
    lanes(|l| a[l] + b[l])
}

#[inline(always)]
fn sub(a: Lane, b: Lane) -> Lane {
    lanes(|l| a[l] - b[l])
}

#[inline(always)]
fn mul(a: Lane, b: Lane) -> Lane {
    lanes(|l| a[l] * b[l])
}

/// `c a` for a constant `c`.
#[inline(always)]
fn scale(c: f64, a: Lane) -> Lane {
    lanes(|l| c * a[l])
}

/// A 3-vector in [`LANES`] states.
#[derive(Clone, Copy, Debug, Default)]
struct V3 {
    x: Lane,
    y: Lane,
    z: Lane,
}

impl V3 {
    #[inline(always)]
    fn splat(v: &Vec3) -> Self {
        V3 {
            x: [v.x; LANES],
            y: [v.y; LANES],
            z: [v.z; LANES],
        }
    }
    #[inline(always)]
    fn add(self, o: V3) -> V3 {
        V3 {
            x: add(self.x, o.x),
            y: add(self.y, o.y),
            z: add(self.z, o.z),
        }
    }
    /// `self * c` (a vector times a constant).
    #[inline(always)]
    fn times_c(self, c: f64) -> V3 {
        V3 {
            x: scale(c, self.x),
            y: scale(c, self.y),
            z: scale(c, self.z),
        }
    }
    /// `self x o`, nalgebra's operation order.
    #[inline(always)]
    fn cross(self, o: V3) -> V3 {
        V3 {
            x: sub(mul(self.y, o.z), mul(self.z, o.y)),
            y: sub(mul(self.z, o.x), mul(self.x, o.z)),
            z: sub(mul(self.x, o.y), mul(self.y, o.x)),
        }
    }
    /// `self x c` for a constant `c`.
    #[inline(always)]
    fn cross_c(self, c: &Vec3) -> V3 {
        V3 {
            x: sub(scale(c.z, self.y), scale(c.y, self.z)),
            y: sub(scale(c.x, self.z), scale(c.z, self.x)),
            z: sub(scale(c.y, self.x), scale(c.x, self.y)),
        }
    }
}

/// `c x v` for a constant `c`.
#[inline(always)]
fn c_cross(c: &Vec3, v: V3) -> V3 {
    V3 {
        x: sub(scale(c.y, v.z), scale(c.z, v.y)),
        y: sub(scale(c.z, v.x), scale(c.x, v.z)),
        z: sub(scale(c.x, v.y), scale(c.y, v.x)),
    }
}

/// `c * v` for a constant matrix: the columns summed in order.
#[inline(always)]
fn c_mul(m: &Mat3, v: V3) -> V3 {
    let row = |j: usize| {
        add(
            add(scale(m[(j, 0)], v.x), scale(m[(j, 1)], v.y)),
            scale(m[(j, 2)], v.z),
        )
    };
    V3 {
        x: row(0),
        y: row(1),
        z: row(2),
    }
}

/// A 3 x 3 matrix in [`LANES`] states, by columns.
#[derive(Clone, Copy, Debug, Default)]
struct M3 {
    c: [V3; 3],
}

impl M3 {
    #[inline(always)]
    fn splat(m: &Mat3) -> Self {
        let col = |j: usize| V3 {
            x: [m[(0, j)]; LANES],
            y: [m[(1, j)]; LANES],
            z: [m[(2, j)]; LANES],
        };
        M3 {
            c: [col(0), col(1), col(2)],
        }
    }
    /// `self^T v`: component `i` is column `i` dotted with `v`.
    #[inline(always)]
    fn tr_mul(&self, v: V3) -> V3 {
        let dot = |a: &V3| add(add(mul(a.x, v.x), mul(a.y, v.y)), mul(a.z, v.z));
        V3 {
            x: dot(&self.c[0]),
            y: dot(&self.c[1]),
            z: dot(&self.c[2]),
        }
    }
    /// `self v`: the columns scaled by `v` and summed in order.
    #[inline(always)]
    fn mul(&self, v: V3) -> V3 {
        let [a, b, c] = &self.c;
        V3 {
            x: add(add(mul(a.x, v.x), mul(b.x, v.y)), mul(c.x, v.z)),
            y: add(add(mul(a.y, v.x), mul(b.y, v.y)), mul(c.y, v.z)),
            z: add(add(mul(a.z, v.x), mul(b.z, v.y)), mul(c.z, v.z)),
        }
    }
}

/// `r * rot(e, theta)` for a coordinate axis, as `kin::turn`: column I ->
/// `c col_I + s col_K`, column K -> `c col_K - s col_I`.
#[inline(always)]
fn turn<const I: usize, const K: usize>(r: &M3, c: Lane, s: Lane) -> M3 {
    let mut out = *r;
    let (ci, ck) = (r.c[I], r.c[K]);
    let plus = |a: &Lane, b: &Lane| lanes(|l| a[l] * c[l] + b[l] * s[l]);
    let minus = |a: &Lane, b: &Lane| lanes(|l| a[l] * c[l] - b[l] * s[l]);
    out.c[I] = V3 {
        x: plus(&ci.x, &ck.x),
        y: plus(&ci.y, &ck.y),
        z: plus(&ci.z, &ck.z),
    };
    out.c[K] = V3 {
        x: minus(&ck.x, &ci.x),
        y: minus(&ck.y, &ci.y),
        z: minus(&ck.z, &ci.z),
    };
    out
}

/// `m * a` for a constant vector: the columns scaled and summed in order.
#[inline(always)]
fn mul_c(m: &M3, a: &Vec3) -> V3 {
    let [c0, c1, c2] = &m.c;
    V3 {
        x: add(add(scale(a.x, c0.x), scale(a.y, c1.x)), scale(a.z, c2.x)),
        y: add(add(scale(a.x, c0.y), scale(a.y, c1.y)), scale(a.z, c2.y)),
        z: add(add(scale(a.x, c0.z), scale(a.y, c1.z)), scale(a.z, c2.z)),
    }
}

/// `m * b` for a constant matrix, column by column (nalgebra's gemm).
#[inline(always)]
fn mul_cm(m: &M3, b: &Mat3) -> M3 {
    let col = |j: usize| mul_c(m, &b.column(j).into_owned());
    M3 {
        c: [col(0), col(1), col(2)],
    }
}

/// A pose in [`LANES`] states.
#[derive(Clone, Copy, Debug, Default)]
struct Pose {
    r: M3,
    p: V3,
}

impl Pose {
    #[inline(always)]
    fn splat(t: &Se3) -> Self {
        Pose {
            r: M3::splat(&t.rotation),
            p: V3::splat(&t.translation),
        }
    }
    /// Lane `l` as an `Se3`.
    #[inline(always)]
    fn get(&self, l: usize) -> Se3 {
        let mut t = Se3::identity();
        for (j, col) in self.r.c.iter().enumerate() {
            t.rotation[(0, j)] = col.x[l];
            t.rotation[(1, j)] = col.y[l];
            t.rotation[(2, j)] = col.z[l];
        }
        t.translation = Vec3::new(self.p.x[l], self.p.y[l], self.p.z[l]);
        t
    }
    /// `self * t` (`Se3`'s product) for a constant `t`.
    #[inline(always)]
    fn times(&self, t: &Se3) -> Pose {
        Pose {
            r: mul_cm(&self.r, &t.rotation),
            p: mul_c(&self.r, &t.translation).add(self.p),
        }
    }
    /// `Fixed::after`: `self * f` with `f`'s rotation classified.
    #[inline(always)]
    fn then_fixed(&self, f: &Fixed) -> Pose {
        let p = if f.moves {
            mul_c(&self.r, &f.t.translation).add(self.p)
        } else {
            self.p
        };
        let r = match f.kind {
            FixedRotation::Identity => self.r,
            FixedRotation::X { c, s } => turn::<1, 2>(&self.r, [c; LANES], [s; LANES]),
            FixedRotation::ZX { cz, sz, cx, sx } => turn::<1, 2>(
                &turn::<0, 1>(&self.r, [cz; LANES], [sz; LANES]),
                [cx; LANES],
                [sx; LANES],
            ),
            FixedRotation::Axes { cols, signs } => M3 {
                c: [0, 1, 2].map(|j| self.r.c[cols[j]].times_c(signs[j])),
            },
            FixedRotation::General => mul_cm(&self.r, &f.t.rotation),
        };
        Pose { r, p }
    }
    /// `KinJoint::moved(self, q)` lane by lane: the body pose from the joint
    /// frame's (a turn about or a slide along the kernel z). `[s, c]` are the
    /// joint's [`joint_sin_cos`], computed up front.
    #[inline(always)]
    fn moved(&self, k: &KinJoint, q: Lane, [s, c]: [Lane; 2]) -> Pose {
        let theta = lanes(|l| k.sign * q[l] + k.offset);
        if k.revolute {
            Pose {
                r: turn::<0, 1>(&self.r, c, s),
                p: self.p,
            }
        } else {
            let a = self.r.c[2];
            let p = V3 {
                x: add(self.p.x, mul(a.x, theta)),
                y: add(self.p.y, mul(a.y, theta)),
                z: add(self.p.z, mul(a.z, theta)),
            };
            Pose { r: self.r, p }
        }
    }
}

/// `sin_cos(theta)` lane by lane for a revolute joint (what
/// `KinJoint::moved` computes), zeros otherwise. Computed for all
/// joints before the arithmetic pass (`math::sin_cos` is inline, but its
/// branches and the arithmetic pass's vector registers do not mix well).
#[inline(always)]
fn joint_sin_cos(k: &KinJoint, q: Lane) -> [Lane; 2] {
    let (mut s, mut c) = ([0.0; LANES], [0.0; LANES]);
    if k.revolute {
        let theta = lanes(|l| k.sign * q[l] + k.offset);
        (s, c) = sin_cos_lanes(theta);
    }
    [s, c]
}

/// [`joint_sin_cos`] of every joint of the lane group in `ws.q`.
#[inline(always)]
fn all_sin_cos(model: &Model, ws: &mut LaneWorkspace) {
    for ((k, q), sc) in model.kin[..ws.dof].iter().zip(&ws.q).zip(&mut ws.sc) {
        *sc = joint_sin_cos(k, *q);
    }
}

/// One body's quantities in [`LANES`] states (the lane form of `Data`'s
/// per-body rows that RNEA uses).
#[derive(Clone, Copy, Debug, Default)]
struct BodyLanes {
    /// Rotation and translation of the body in its parent's body frame.
    r: M3,
    p: V3,
    w: V3,
    dw: V3,
    dv: V3,
    f: V3,
    n: V3,
}

/// The preallocated buffers of the lane kernels (per joint: one lane group's
/// inputs, outputs and per-body quantities): one per thread, made once by
/// [`LaneWorkspace::new`] for a model; `rnea_batch_with`, `aba_batch_with`
/// and `fk_batch_with` then allocate nothing.
#[derive(Clone, Debug)]
pub struct LaneWorkspace {
    dof: usize,
    bodies: Vec<BodyLanes>,
    /// Per joint: q, qd, qdd of the current lane group, then tau.
    q: Vec<Lane>,
    qd: Vec<Lane>,
    qdd: Vec<Lane>,
    tau: Vec<Lane>,
    /// Body poses in the world frame (forward kinematics).
    world: Vec<Pose>,
    /// The scalar kernels' buffers, for `aba_batch_with` (ABA runs state by
    /// state: its kernel is not mirrored in lanes) and one state's rows.
    pub(super) scalar: Worker,
    /// Per joint: the sines and cosines of the lane group.
    sc: Vec<[Lane; 2]>,
}

impl LaneWorkspace {
    /// Buffers for `model`'s joints.
    pub fn new(model: &Model) -> Self {
        let n = model.dof();
        LaneWorkspace {
            dof: n,
            bodies: vec![BodyLanes::default(); n],
            q: vec![[0.0; LANES]; n],
            qd: vec![[0.0; LANES]; n],
            qdd: vec![[0.0; LANES]; n],
            tau: vec![[0.0; LANES]; n],
            world: vec![Pose::default(); n],
            scalar: Worker::new(model),
            sc: vec![[[0.0; LANES]; 2]; n],
        }
    }
    /// Joints the buffers are for.
    pub fn dof(&self) -> usize {
        self.dof
    }
}

/// Joint `i` of states `k .. k + LANES` of `x` into `out`; lanes past the
/// end repeat the last state (their results are discarded).
#[inline(always)]
fn load(x: &States<'_>, k: usize, out: &mut [Lane]) {
    let len = x.len();
    let last = len - 1;
    match x.layout {
        super::Layout::JointMajor => {
            for (i, o) in out.iter_mut().enumerate() {
                let col = &x.values[i * len..(i + 1) * len];
                if k + LANES <= len {
                    o.copy_from_slice(&col[k..k + LANES]);
                } else {
                    *o = lanes(|l| col[(k + l).min(last)]);
                }
            }
        }
        super::Layout::StateMajor => {
            let n = x.dof;
            for (i, o) in out.iter_mut().enumerate() {
                *o = lanes(|l| x.values[(k + l).min(last) * n + i]);
            }
        }
    }
}

/// RNEA of the states `first .. first + count` of `q`, `qd`, `qdd` (sizes
/// already checked), written to `out` from its row 0. Dispatched at run time
/// to an AVX2 clone where the CPU has it.
#[multiversion(targets("x86_64+avx2"))]
pub(super) fn rnea_block<'a, 'b>(
    model: &Model,
    ws: &mut LaneWorkspace,
    inputs: [&States<'a>; 3],
    first: usize,
    count: usize,
    out: &mut OutBlock<'b>,
) {
    let [q, qd, qdd] = inputs;
    let mut r = 0;
    while r < count {
        let k = first + r;
        load(q, k, &mut ws.q);
        load(qd, k, &mut ws.qd);
        load(qdd, k, &mut ws.qdd);
        rnea_lanes(model, ws);
        out.set_lanes(r, &ws.tau, (count - r).min(LANES));
        r += LANES;
    }
}

/// Forward kinematics of the states `first .. first + tool.len()` of `q`
/// (size already checked): the tool pose of each into `tool`, equal to
/// [`crate::kinematics::fk`]'s bit for bit. Dispatched as [`rnea_block`].
#[multiversion(targets("x86_64+avx2"))]
pub(super) fn fk_block<'a>(
    model: &Model,
    ws: &mut LaneWorkspace,
    q: &States<'a>,
    first: usize,
    tool: &mut [Se3],
) {
    let mut r = 0;
    while r < tool.len() {
        load(q, first + r, &mut ws.q);
        let pose = fk_lanes(model, ws);
        for (l, t) in tool[r..].iter_mut().take(LANES).enumerate() {
            *t = pose.get(l);
        }
        r += LANES;
    }
}

/// `fk` over the lane group in `ws.q`: the tool pose. Only the tool pose is
/// formed from the body poses (the other link frames are not needed).
#[inline(always)]
fn fk_lanes(model: &Model, ws: &mut LaneWorkspace) -> Pose {
    all_sin_cos(model, ws);
    let n = ws.dof;
    let kin = &model.kin[..n];
    let world = &mut ws.world[..n];
    for i in 0..n {
        let k = &kin[i];
        let joint = match k.parent {
            Some(pi) => world[pi].then_fixed(&k.t_pj),
            None => Pose::splat(&k.t_pj.t),
        };
        world[i] = joint.moved(k, ws.q[i], ws.sc[i]);
    }
    let b = model.tool_link();
    let link = match &kin[b].t_jl {
        Some(t) => world[b].then_fixed(t),
        None => world[b],
    };
    link.times(model.t_flange_tool())
}

/// `rnea_impl` (without a wrench) over the lane group in `ws.q, ws.qd,
/// ws.qdd`, into `ws.tau`.
#[inline(always)]
fn rnea_lanes(model: &Model, ws: &mut LaneWorkspace) {
    all_sin_cos(model, ws);
    let n = ws.dof;
    let kin = &model.kin[..n];
    let minus_g = -model.gravity();
    let zero = V3::default();
    let bodies = &mut ws.bodies[..n];
    for i in 0..n {
        let k = &kin[i];
        let (qi, qdi, qddi) = (ws.q[i], ws.qd[i], ws.qdd[i]);
        let Pose { r, p } = Pose::splat(&k.t_pj.t).moved(k, qi, ws.sc[i]);
        let (w_in, dw_in, dv_in) = match k.parent {
            Some(pi) => {
                let b = &bodies[pi];
                let (wp, dwp) = (b.w, b.dw);
                let a = b.dv.add(dwp.cross(p)).add(wp.cross(wp.cross(p)));
                (r.tr_mul(wp), r.tr_mul(dwp), r.tr_mul(a))
            }
            None => (zero, zero, r.tr_mul(V3::splat(&minus_g))),
        };
        let (rate, acc) = (scale(k.sign, qdi), scale(k.sign, qddi));
        let (mut w, mut dw, mut dv) = (w_in, dw_in, dv_in);
        if k.revolute {
            w.z = add(w.z, rate);
            dw.x = add(dw.x, mul(w_in.y, rate));
            dw.y = sub(dw.y, mul(w_in.x, rate));
            dw.z = add(dw.z, acc);
        } else {
            let r2 = scale(2.0, rate);
            dv.x = add(dv.x, mul(w_in.y, r2));
            dv.y = sub(dv.y, mul(w_in.x, r2));
            dv.z = add(dv.z, acc);
        }
        let ib = &k.inertia;
        let f = dv
            .times_c(ib.mass)
            .add(dw.cross_c(&ib.h))
            .add(w.cross(w.cross_c(&ib.h)));
        let nm = c_mul(&ib.i_o, dw)
            .add(w.cross(c_mul(&ib.i_o, w)))
            .add(c_cross(&ib.h, dv));
        let b = &mut bodies[i];
        b.r = r;
        b.p = p;
        b.w = w;
        b.dw = dw;
        b.dv = dv;
        b.f = f;
        b.n = nm;
    }
    for i in (0..n).rev() {
        let k = &kin[i];
        let (f, nm) = (bodies[i].f, bodies[i].n);
        let along = if k.revolute {
            scale(k.sign, nm.z)
        } else {
            scale(k.sign, f.z)
        };
        let (qdi, qddi) = (ws.qd[i], ws.qdd[i]);
        let drive = add(along, scale(k.armature, qddi));
        ws.tau[i] = if k.friction {
            lanes(|l| {
                let x = qdi[l];
                let sign = if x > 0.0 {
                    1.0
                } else if x < 0.0 {
                    -1.0
                } else {
                    0.0
                };
                drive[l] + (k.viscous * x + k.coulomb * sign)
            })
        } else {
            // the scalar kernel adds friction's 0.0 too (it turns -0 into +0)
            lanes(|l| drive[l] + 0.0)
        };
        if let Some(pi) = k.parent {
            let b = &bodies[i];
            let rf = b.r.mul(f);
            let rn = b.r.mul(nm).add(b.p.cross(rf));
            let parent = &mut bodies[pi];
            parent.f = parent.f.add(rf);
            parent.n = parent.n.add(rn);
        }
    }
}
