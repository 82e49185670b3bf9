//! RNEA and FK over [`LANES`] states at once: the one-coordinate kernels of
//! [`crate::dynamics::rnea`] and [`crate::kinematics::fk`] are written once
//! over [`Real`] (`spatial::real`), and run here with the scalar
//! [`Lane`] (`[f64; LANES]`, structure of arrays) while the joint structure
//! (parent, joint kind, constants) is shared by all lanes: every branch
//! stays scalar and every arithmetic step is one packed operation. A lane's
//! result equals the one-state kernel's bit for bit by construction
//! (`spatial::real` says why; `tests/batch_lanes.rs` checks it).
//!
//! **SIMD.** The block functions are compiled a second time for AVX2 (4
//! wide) by the `multiversion` crate, which picks the clone at run time by
//! CPU feature detection (safe code; no `unsafe` in this crate); the default
//! x86-64 target packs two lanes per SSE2 instruction. Only AVX2 is enabled,
//! not FMA (LLVM would not fuse without fast-math flags anyway).

use super::{OutBlock, States, Worker};
use crate::data::NeBody;
use crate::dynamics::rnea::rnea_passes;
use crate::model::Model;
use crate::spatial::Se3;
use crate::spatial::real::{Lane, Pose};
use multiversion::multiversion;

pub use crate::spatial::real::LANES;

/// `lanes(f)`: the lane group `[f(0), f(1), ...]`.
#[inline(always)]
fn lanes(f: impl Fn(usize) -> f64) -> Lane {
    std::array::from_fn(f)
}

/// The preallocated buffers of the lane kernels (per joint: one lane group's
/// inputs, outputs and per-body quantities): one per thread, made once by
/// [`LaneWorkspace::new`] for a model; `rnea_batch_with`, `aba_batch_with`
/// and `fk_batch_with` then allocate nothing.
#[derive(Clone, Debug)]
pub struct LaneWorkspace {
    dof: usize,
    bodies: Vec<NeBody<Lane>>,
    /// Per joint: q, qd, qdd of the current lane group, then tau.
    q: Vec<Lane>,
    qd: Vec<Lane>,
    qdd: Vec<Lane>,
    tau: Vec<Lane>,
    /// Body poses in the world frame (forward kinematics).
    world: Vec<Pose<Lane>>,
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
            bodies: vec![NeBody::default(); n],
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
        let n = ws.dof;
        let passes = if model.general {
            rnea_passes::<Lane, true>
        } else {
            rnea_passes::<Lane, false>
        };
        passes(
            &model.kin[..n],
            &model.gravity(),
            [&ws.q[..n], &ws.qd[..n], &ws.qdd[..n]],
            &mut ws.sc[..n],
            &mut ws.bodies[..n],
            &mut ws.tau[..n],
            None,
        );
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
fn fk_lanes(model: &Model, ws: &mut LaneWorkspace) -> Pose<Lane> {
    let n = ws.dof;
    let kin = &model.kin[..n];
    // the batch kernels take one-coordinate joints only (`batch` checks)
    for (k, (q, sc)) in kin.iter().zip(ws.q.iter().zip(&mut ws.sc)) {
        *sc = k.sin_cos_of(*q);
    }
    let world = &mut ws.world[..n];
    for i in 0..n {
        let k = &kin[i];
        let joint = match k.parent {
            Some(p) => k.t_pj.after_pose(&world[p]),
            None => Pose::splat(&k.t_pj.t),
        };
        world[i] = k.body_pose::<Lane, false>(&joint, &ws.q, ws.q[i], ws.sc[i]);
    }
    let b = model.tool_link();
    let link = match &kin[b].t_jl {
        Some(t) => t.after_pose(&world[b]),
        None => world[b],
    };
    link.times(model.t_flange_tool())
}
