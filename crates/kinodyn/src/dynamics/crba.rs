//! Composite-rigid-body algorithm for the mass matrix (Walker & Orin 1982;
//! Featherstone, *Rigid Body Dynamics Algorithms*, 2008, sec. 6.2, table
//! 6.2), in body frames with every transform a product of elementary
//! rotations (see [`elementary`](crate::spatial::elementary)).
//!
//! A D-H body's transform to its parent is `Rx(alpha) Rz(theta)` and a
//! translation: the composite inertia moves to the parent by two symmetric
//! sandwiches of 13 multiplies each and a rank-2 shift, a force column by
//! four 2-component turns and a cross product; the force column of a
//! z-axis revolute joint is a column of the composite inertia.

use crate::data::Data;
use crate::math::{DMat, Vec3, sin_cos_unbranched};
use crate::model::Model;
use crate::model::joint::Jcalc;
use crate::model::kin::{KinJoint, StepShape};
use crate::spatial::elementary::{
    CompactInertia, Pair, Step, TWIST_ANY, TWIST_NONE, TWIST_QUARTER, Transport, Turn, ZxStep,
};
use multiversion::multiversion;
use std::marker::PhantomData;

/// A joint's motion subspace `S` as CRBA uses it: the force column
/// `F = I S` (Featherstone eq. 6.13's `F_i = I^c_i S_i`) and `S^T f`.
/// Implemented once per [`StepShape`], so each is compiled without branches.
trait Subspace {
    fn column(k: &KinJoint, ic: &CompactInertia) -> Pair;
    fn dot(k: &KinJoint, f: &Pair) -> f64;
    /// `S^T (X^* f)`: the entry of a force moved to this joint's body by
    /// `t`, without forming the components the entry does not read.
    #[inline(always)]
    fn dot_moved<T: Transport>(k: &KinJoint, t: &T, f: &Pair) -> f64 {
        Self::dot(k, &t.force_to_parent(f))
    }
}

/// Revolute about z: `F = sign (I e_z, e_z x h)`, `S^T f = sign n_z`.
struct RevoluteZ;
/// Prismatic along z: `F = sign (h x e_z, m e_z)`, `S^T f = sign f_z`.
struct PrismaticZ;

impl Subspace for RevoluteZ {
    #[inline(always)]
    fn column(k: &KinJoint, ic: &CompactInertia) -> Pair {
        let h = &ic.h;
        [
            ic.i.column(2) * k.sign,
            Vec3::new(-h.y * k.sign, h.x * k.sign, 0.0),
        ]
    }
    #[inline(always)]
    fn dot(k: &KinJoint, f: &Pair) -> f64 {
        k.sign * f[0].z
    }
    /// `sign ((R n)_z + (p x R f)_z)`.
    #[inline(always)]
    fn dot_moved<T: Transport>(k: &KinJoint, t: &T, f: &Pair) -> f64 {
        let (rn, rf, p) = (t.rotate(&f[0]), t.rotate(&f[1]), t.p());
        k.sign * (rn.z + (p.x * rf.y - p.y * rf.x))
    }
}

impl Subspace for PrismaticZ {
    #[inline(always)]
    fn column(k: &KinJoint, ic: &CompactInertia) -> Pair {
        let h = &ic.h;
        [
            Vec3::new(h.y * k.sign, -h.x * k.sign, 0.0),
            Vec3::new(0.0, 0.0, ic.mass * k.sign),
        ]
    }
    #[inline(always)]
    fn dot(k: &KinJoint, f: &Pair) -> f64 {
        k.sign * f[1].z
    }
    /// `sign (R f)_z`.
    #[inline(always)]
    fn dot_moved<T: Transport>(k: &KinJoint, t: &T, f: &Pair) -> f64 {
        k.sign * t.rotate(&f[1]).z
    }
}

/// Joint `k`'s D-H-shaped step at `q` (its [`StepShape`] says it has one): the
/// turn `Rz(theta)` of sine and cosine `(s, c)` when `TURN`, else the travel
/// `theta` along the body z, after the twist `Rx(alpha)`.
#[inline(always)]
fn zx_transport<const TWIST: u8, const TURN: bool>(
    k: &KinJoint,
    q: f64,
    (s, c): (f64, f64),
) -> ZxStep<TWIST, TURN> {
    let (ca, sa) = k.twist();
    let theta = k.sign * q + k.offset;
    let t = &k.t_pj.t.translation;
    if TURN {
        ZxStep {
            c,
            s,
            ca,
            sa,
            p: *t,
        }
    } else {
        // Rx(alpha) (theta e_z)
        let p = Vec3::new(t.x, t.y - sa * theta, t.z + ca * theta);
        ZxStep {
            c: 1.0,
            s: 0.0,
            ca,
            sa,
            p,
        }
    }
}

/// The joint-space mass matrix M(q) (n x n, symmetric positive definite for
/// a model with mass), including each drive's reflected rotor inertia on the
/// diagonal. Writes and returns `data.mass_matrix` (both triangles).
///
/// Featherstone 2008 table 6.2, in body coordinates, tip to base over body i:
///
/// 1. the composite inertia `Ic_i` (body i's inertia plus its children's,
///    already moved into body i's frame) gives the force column
///    `F_i = Ic_i S_i`;
/// 2. every column `F_k` of the subtree of i (k = i or a descendant, each
///    already moved into body i's frame) gives `M_ik = M_ki = S_i^T F_k`
///    (plus the drive's armature on the diagonal), and is moved on to the
///    parent, `F_k <- X^* F_k`;
/// 3. `Ic_parent += X^* Ic_i X` (eq. 2.66, two elementary sandwiches and a shift).
///
/// Cost O(n d), d the depth of the tree; no allocation.
///
/// # Panics
/// If `q.len() != model.nq()`.
pub fn crba<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> &'a DMat {
    assert_eq!(q.len(), model.nq(), "crba: q has the wrong length");
    if model.general {
        crba_kernel::<true>(model, data, q);
    } else {
        crba_kernel::<false>(model, data, q);
    }
    if data.crba_expanded.nrows() > 0 {
        fold_mimic_joints(model, data);
    }
    &data.mass_matrix
}

/// `M = G^T M~ G` from CRBA's matrix `M~` over every joint's own
/// coordinates (`data.crba_expanded`), `G` the map from the model's
/// velocities to them: a mimic joint's column is its followed joint's
/// velocity times the multiplier.
fn fold_mimic_joints(model: &Model, data: &mut Data) {
    let mm = &mut data.mass_matrix;
    mm.fill(0.0);
    let e = &data.crba_expanded;
    for a in &model.kin {
        let (na, ka) = slots(a);
        for b in &model.kin {
            let (nb, kb) = slots(b);
            for i in 0..na {
                for j in 0..nb {
                    mm[(a.iv + i, b.iv + j)] += ka * kb * e[(a.ie + i, b.ie + j)];
                }
            }
        }
    }
}

/// A joint's CRBA columns and the factor from the model's velocity to
/// them (a mimic joint's multiplier).
fn slots(k: &KinJoint) -> (usize, f64) {
    k.jcalc.map_or((1, 1.0), |g| (g.own_sizes().1, g.scale()))
}

/// [`crba`]'s steps 1 to 3 for a [`Jcalc`] joint `g` (joint `k`, body `i`)
/// with composite inertia `ic` and `nv` columns: `F = Ic S`, the block `S^T
/// F` (+ armature), the entries `S^T F_j` of every subtree column, the
/// columns moved to the parent and `Ic` in the parent's frame (returned;
/// zero for a root).
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn jcalc_body(
    k: &KinJoint,
    g: &Jcalc,
    q: &[f64],
    ic: &CompactInertia,
    i: usize,
    columns: &mut [Pair],
    m: &mut [f64],
    subtree: &[bool],
) -> CompactInertia {
    let ns = columns.len();
    let motion = k.jcalc_at(g, q);
    let nv = g.own_sizes().1;
    let s: [Pair; 6] = std::array::from_fn(|c| {
        let col = motion.s.column(c);
        [
            Vec3::new(col[0], col[1], col[2]),
            Vec3::new(col[3], col[4], col[5]),
        ]
    });
    let dot = |a: &Pair, b: &Pair| a[0].dot(&b[0]) + a[1].dot(&b[1]);
    // I S = (I_o w + h x v, m v - h x w)
    let i_o = ic.i.full();
    for c in 0..nv {
        let [w, v] = s[c];
        columns[k.ie + c] = [i_o * w + ic.h.cross(&v), v * ic.mass - ic.h.cross(&w)];
    }
    for a in 0..nv {
        for b in 0..nv {
            let x = dot(&s[a], &columns[k.ie + b]);
            m[(k.ie + a) * ns + k.ie + b] = x;
        }
        if g.kind.is_scalar() {
            m[(k.ie + a) * ns + k.ie + a] += k.armature;
        }
        for j in k.ie + nv..ns {
            if subtree[i * ns + j] {
                let x = dot(&s[a], &columns[j]);
                m[(k.ie + a) * ns + j] = x;
                m[j * ns + k.ie + a] = x;
            }
        }
    }
    if k.parent.is_none() {
        return CompactInertia::default();
    }
    let x = k.t_pj.t * motion.t;
    let step = Step {
        motion: Turn::General(x.rotation),
        fixed: Turn::Identity,
        p: x.translation,
    };
    for j in k.ie..ns {
        if j < k.ie + nv || subtree[i * ns + j] {
            columns[j] = step.force_to_parent(&columns[j]);
        }
    }
    step.inertia_to_parent(ic)
}

#[multiversion(targets("x86_64+avx2"))]
fn crba_kernel<const GENERAL: bool>(model: &Model, data: &mut Data, q: &[f64]) {
    let n = model.kin.len();
    let kin = &model.kin[..];
    let composite = &mut data.crba_ic[..n];
    let columns = &mut data.crba_f[..];
    let subtree = &data.crba_subtree[..];
    let chain = data.chain;
    // column-major n x n; every ancestor pair is written with its mirror, the
    // rest (pairs on different branches) stays zero. In a chain the composite
    // inertia passes from child to parent in `carry`; in a tree it is summed
    // per parent in `composite`.
    let m = if data.crba_expanded.nrows() > 0 {
        &mut data.crba_expanded
    } else {
        &mut data.mass_matrix
    };
    if !chain {
        m.fill(0.0);
        composite.fill(CompactInertia::default());
    }
    // every revolute joint's turn first: independent of each other, off the
    // path the composite inertia takes from the tip to the base, and with no
    // branch to mispredict on random states
    let sc = &mut data.crba_sc[..n];
    for (k, sc) in kin.iter().zip(sc.iter_mut()) {
        if k.revolute {
            *sc = sin_cos_unbranched(k.sign * q[k.iq] + k.offset);
        }
    }
    let sc = &*sc;
    let mut carry = CompactInertia::default();
    let m = m.as_mut_slice();
    for i in (0..n).rev() {
        let k = &kin[i];
        let mut ic = CompactInertia::of(&k.inertia);
        ic += if chain { carry } else { composite[i] };
        if let Some(g) = k.jcalc.as_ref().filter(|_| GENERAL) {
            let moved = jcalc_body(k, g, q, &ic, i, columns, m, subtree);
            if let Some(p) = k.parent {
                composite[p] += moved;
            }
            continue;
        }
        let body = Body {
            k,
            i,
            ic: &ic,
            columns: &mut *columns,
            m: &mut *m,
            subtree,
            chain,
        };
        let Some(p) = k.parent else {
            // in a chain the root's entries were written by its child
            if !(chain && i + 1 < n) {
                body.root();
            }
            continue;
        };
        let kp = &kin[p];
        if chain && kp.parent.is_none() {
            // the parent is the chain's root: its row and diagonal are read
            // off here, and nothing moves on
            let _ = match kp.shape {
                StepShape::RevoluteZ(_) => with_step(
                    k,
                    q[k.iq],
                    sc[i],
                    Lift::<Root<RevoluteZ>>(body, kp, PhantomData),
                ),
                StepShape::PrismaticZ(_) => with_step(
                    k,
                    q[k.iq],
                    sc[i],
                    Lift::<Root<PrismaticZ>>(body, kp, PhantomData),
                ),
                StepShape::General if kp.revolute => with_step(
                    k,
                    q[k.iq],
                    sc[i],
                    Lift::<Root<RevoluteZ>>(body, kp, PhantomData),
                ),
                StepShape::General => with_step(
                    k,
                    q[k.iq],
                    sc[i],
                    Lift::<Root<PrismaticZ>>(body, kp, PhantomData),
                ),
            };
            continue;
        }
        let moved = with_step(k, q[k.iq], sc[i], Lift::<Moves>(body, kp, PhantomData));
        if chain {
            carry = moved;
        } else {
            composite[p] += moved;
        }
    }
}

/// A computation over joint `k`'s subspace and its parent-to-body step,
/// compiled once per [`StepShape`] by [`with_step`].
trait Visit {
    fn visit<S: Subspace, T: Transport>(self, t: &T) -> CompactInertia;
}

/// `v` with joint `k`'s subspace and its step at `q`, by the joint's shape.
#[inline(always)]
fn with_step<V: Visit>(k: &KinJoint, q: f64, sc: (f64, f64), v: V) -> CompactInertia {
    match k.shape {
        StepShape::RevoluteZ(TWIST_NONE) => {
            v.visit::<RevoluteZ, _>(&zx_transport::<TWIST_NONE, true>(k, q, sc))
        }
        StepShape::RevoluteZ(TWIST_QUARTER) => {
            v.visit::<RevoluteZ, _>(&zx_transport::<TWIST_QUARTER, true>(k, q, sc))
        }
        StepShape::RevoluteZ(_) => {
            v.visit::<RevoluteZ, _>(&zx_transport::<TWIST_ANY, true>(k, q, sc))
        }
        StepShape::PrismaticZ(TWIST_NONE) => {
            v.visit::<PrismaticZ, _>(&zx_transport::<TWIST_NONE, false>(k, q, sc))
        }
        StepShape::PrismaticZ(TWIST_QUARTER) => {
            v.visit::<PrismaticZ, _>(&zx_transport::<TWIST_QUARTER, false>(k, q, sc))
        }
        StepShape::PrismaticZ(_) => {
            v.visit::<PrismaticZ, _>(&zx_transport::<TWIST_ANY, false>(k, q, sc))
        }
        StepShape::General if k.revolute => v.visit::<RevoluteZ, _>(&Step::of_joint(k, q)),
        StepShape::General => v.visit::<PrismaticZ, _>(&Step::of_joint(k, q)),
    }
}

/// Body `i` of [`crba`] with its composite inertia `ic`, the force columns
/// and M being filled.
struct Body<'a> {
    k: &'a KinJoint,
    i: usize,
    ic: &'a CompactInertia,
    columns: &'a mut [Pair],
    m: &'a mut [f64],
    subtree: &'a [bool],
    chain: bool,
}

impl Body<'_> {
    /// Column j belongs to body i's subtree (j > i's own).
    #[inline(always)]
    fn subtree(&self, j: usize) -> bool {
        self.chain || self.subtree[self.i * self.columns.len() + j]
    }

    /// Steps 1 and 2 of [`crba`] for a root body: its force column's
    /// entry and row i of M.
    #[inline(always)]
    fn root(self) {
        match self.k.shape {
            StepShape::RevoluteZ(_) => self.root_as::<RevoluteZ>(),
            StepShape::PrismaticZ(_) => self.root_as::<PrismaticZ>(),
            StepShape::General if self.k.revolute => self.root_as::<RevoluteZ>(),
            StepShape::General => self.root_as::<PrismaticZ>(),
        }
    }

    #[inline(always)]
    fn root_as<S: Subspace>(self) {
        let (k, i, n) = (self.k, self.k.ie, self.columns.len());
        self.m[i * n + i] = S::dot(k, &S::column(k, self.ic)) + k.armature;
        for j in i + 1..n {
            if self.subtree(j) {
                let x = S::dot(k, &self.columns[j]);
                self.m[i * n + j] = x;
                self.m[j * n + i] = x;
            }
        }
    }
}

/// What body `i` does with a force column after reading its own entry:
/// move it on to the parent ([`Moves`]), or, when the parent is a root
/// with subspace `S0`, read the parent's entry off it ([`Root`]).
trait Onward {
    /// The columns move on (else the parent's entries are read).
    const MOVES: bool;
    /// The parent's entry `S0^T (X^* f)` (only when not `MOVES`).
    fn parent_entry<T: Transport>(kp: &KinJoint, t: &T, f: &Pair) -> f64;
    /// The parent's diagonal entry `S0^T Ic S0` from its composite inertia
    /// `Ic` (only when not `MOVES`).
    fn parent_diagonal(kp: &KinJoint, ic: &CompactInertia) -> f64;
}

/// The parent has a parent: columns move on.
struct Moves;
/// The parent is a root with subspace `S0`.
struct Root<S0>(PhantomData<S0>);

impl Onward for Moves {
    const MOVES: bool = true;
    #[inline(always)]
    fn parent_entry<T: Transport>(_: &KinJoint, _: &T, _: &Pair) -> f64 {
        0.0
    }
    #[inline(always)]
    fn parent_diagonal(_: &KinJoint, _: &CompactInertia) -> f64 {
        0.0
    }
}

impl<S0: Subspace> Onward for Root<S0> {
    const MOVES: bool = false;
    #[inline(always)]
    fn parent_entry<T: Transport>(kp: &KinJoint, t: &T, f: &Pair) -> f64 {
        S0::dot_moved(kp, t, f)
    }
    #[inline(always)]
    fn parent_diagonal(kp: &KinJoint, ic: &CompactInertia) -> f64 {
        S0::dot(kp, &S0::column(kp, ic)) + kp.armature
    }
}

/// Steps 1 to 3 of [`crba`] for body `i` with parent `kp`: row i of M from
/// the subtree's force columns, which move on to the parent, and the
/// composite inertia in the parent's frame; or, when the parent is a
/// chain's root, the root's row and diagonal entry as well.
struct Lift<'a, O>(Body<'a>, &'a KinJoint, PhantomData<O>);

impl<O: Onward> Visit for Lift<'_, O> {
    #[inline(always)]
    fn visit<S: Subspace, T: Transport>(self, t: &T) -> CompactInertia {
        let Lift(body, kp, _) = self;
        let (k, i, n) = (body.k, body.k.ie, body.columns.len());
        let p = kp.ie;
        let f = S::column(k, body.ic);
        body.m[i * n + i] = S::dot(k, &f) + k.armature;
        if O::MOVES {
            body.columns[i] = t.force_to_parent(&f);
        } else {
            let x = O::parent_entry(kp, t, &f);
            body.m[p * n + i] = x;
            body.m[i * n + p] = x;
        }
        for j in i + 1..n {
            if body.subtree(j) {
                let f = &mut body.columns[j];
                let x = S::dot(k, f);
                body.m[i * n + j] = x;
                body.m[j * n + i] = x;
                if O::MOVES {
                    *f = t.force_to_parent(f);
                } else {
                    let y = O::parent_entry(kp, t, f);
                    body.m[p * n + j] = y;
                    body.m[j * n + p] = y;
                }
            }
        }
        let moved = t.inertia_to_parent(body.ic);
        if !O::MOVES {
            // the root of a chain: its composite inertia is its own and the
            // child's (only the components its entry reads are formed)
            let mut ic = CompactInertia::of(&kp.inertia);
            ic += moved;
            body.m[p * n + p] = O::parent_diagonal(kp, &ic);
        }
        moved
    }
}
