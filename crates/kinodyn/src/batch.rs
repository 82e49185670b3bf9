//! The kernels over many states at once: [`rnea_batch`],
//! [`lagrange_batch`] (the Euler–Lagrange inverse dynamics), [`aba_batch`]
//! and [`fk_batch`].
//!
//! States come as [`States`]: one flat slice of `dof x len` values, either
//! joint-major (joint `i` of state `k` at `i * len + k`: the layout of
//! [`SampledTrajectory`] and of the study's force columns) or state-major
//! (state `k`'s joints contiguous at `k * dof ..`: row slices). Results go
//! into a caller-provided buffer of either layout ([`StatesMut`]), so a
//! trajectory's joint forces come out as plot-ready columns without a
//! transpose.
//!
//! Work is split into blocks of [`BLOCK`] consecutive states; with at least
//! [`PARALLEL_MIN`] states the blocks run on rayon's current pool (a caller
//! picks the pool with `ThreadPool::install`), with one [`Data`] (or
//! [`LaneWorkspace`]) per worker (`for_each_init`), never parallelising
//! inside one kernel call. Fewer states run in order on the calling thread.
//!
//! RNEA, ABA and FK run a SIMD lane kernel (`batch/lanes.rs`): [`LANES`]
//! states at once, each scalar of the algorithm a `[f64; LANES]`, an AVX2
//! clone picked at run time where the CPU has it. Every lane performs the
//! scalar kernel's floating-point operations in the same order (no FMA), so
//! every result equals [`rnea`], [`aba`] or [`fk()`] of its state bit for bit
//! (tests/batch_lanes.rs), whichever path and thread count; Euler–Lagrange
//! calls [`lagrange::inverse_dynamics`] per state. The `*_with` variants
//! ([`rnea_batch_with`], [`aba_batch_with`], [`fk_batch_with`]) run on the
//! calling thread with a caller-owned [`LaneWorkspace`] and allocate nothing.

use crate::data::Data;
#[cfg(doc)]
use crate::dynamics::rnea;
use crate::dynamics::{aba, lagrange};
use crate::error::{Error, Result};
#[cfg(doc)]
use crate::kinematics::fk;
use crate::model::Model;
use crate::spatial::Se3;
use crate::trajectory::{JointTrajectory, SampledTrajectory};
use rayon::prelude::*;

mod lanes;
pub use lanes::{LANES, LaneWorkspace};

/// States per block of work (one block is one rayon task).
pub const BLOCK: usize = 1024;

/// Below this many states the batch runs on the calling thread.
pub const PARALLEL_MIN: usize = 4 * BLOCK;

/// How `dof x len` values of a batch are laid out in one flat slice.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// Joint `i` of state `k` at `i * len + k` (one column per joint, as in
    /// [`SampledTrajectory`]).
    JointMajor,
    /// Joint `i` of state `k` at `k * dof + i` (one row per state).
    StateMajor,
}

/// Read-only per-state vectors of a batch (q, qd, qdd or tau of `len` states).
#[derive(Clone, Copy, Debug)]
pub struct States<'a> {
    values: &'a [f64],
    dof: usize,
    layout: Layout,
}

impl<'a> States<'a> {
    /// `values` holds `values.len() / dof` states in `layout`.
    pub fn new(values: &'a [f64], dof: usize, layout: Layout) -> Self {
        States {
            values,
            dof,
            layout,
        }
    }
    /// One column per joint: `values[i * len + k]`.
    pub fn joint_major(values: &'a [f64], dof: usize) -> Self {
        Self::new(values, dof, Layout::JointMajor)
    }
    /// One row per state: `values[k * dof + i]`.
    pub fn state_major(values: &'a [f64], dof: usize) -> Self {
        Self::new(values, dof, Layout::StateMajor)
    }
    /// Number of states (0 when `dof` is 0).
    pub fn len(&self) -> usize {
        self.values.len().checked_div(self.dof).unwrap_or(0)
    }
    /// True when there are no states.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Joints per state.
    pub fn dof(&self) -> usize {
        self.dof
    }
    /// The layout.
    pub fn layout(&self) -> Layout {
        self.layout
    }
    /// Copies state `k` into `out` (length `dof`). Panics if `k >= len()`.
    pub fn get(&self, k: usize, out: &mut [f64]) {
        match self.layout {
            Layout::StateMajor => {
                out.copy_from_slice(&self.values[k * self.dof..(k + 1) * self.dof]);
            }
            Layout::JointMajor => {
                let len = self.len();
                for (i, o) in out.iter_mut().enumerate() {
                    *o = self.values[i * len + k];
                }
            }
        }
    }
    fn check(&self, what: &str, dof: usize, len: usize) -> Result<()> {
        if self.dof != dof || self.values.len() != dof * len {
            return Err(Error::InvalidArgument(format!(
                "batch: {what} has {} values for {} joints, expected {dof} joints x {len} states = {}",
                self.values.len(),
                self.dof,
                dof * len
            )));
        }
        Ok(())
    }
}

/// A caller-provided output buffer for per-state vectors, in either [`Layout`].
#[derive(Debug)]
pub struct StatesMut<'a> {
    values: &'a mut [f64],
    dof: usize,
    layout: Layout,
}

impl<'a> StatesMut<'a> {
    /// `values` receives `values.len() / dof` states in `layout`.
    pub fn new(values: &'a mut [f64], dof: usize, layout: Layout) -> Self {
        StatesMut {
            values,
            dof,
            layout,
        }
    }
    /// One column per joint: `values[i * len + k]`.
    pub fn joint_major(values: &'a mut [f64], dof: usize) -> Self {
        Self::new(values, dof, Layout::JointMajor)
    }
    /// One row per state: `values[k * dof + i]`.
    pub fn state_major(values: &'a mut [f64], dof: usize) -> Self {
        Self::new(values, dof, Layout::StateMajor)
    }
    /// Number of states.
    pub fn len(&self) -> usize {
        self.values.len().checked_div(self.dof).unwrap_or(0)
    }
    /// True when there are no states.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    fn check(&self, what: &str, dof: usize, len: usize) -> Result<()> {
        States::new(self.values, self.dof, self.layout).check(what, dof, len)
    }
    /// The whole buffer as one block of `len` states (no allocation).
    fn whole(self, len: usize) -> OutBlock<'a> {
        match self.layout {
            Layout::StateMajor => OutBlock::Rows(self.values),
            Layout::JointMajor => OutBlock::AllColumns {
                values: self.values,
                len,
            },
        }
    }
    /// The buffer cut into blocks of [`BLOCK`] states, each writable on its own.
    fn blocks(self) -> Vec<OutBlock<'a>> {
        let len = self.len();
        match self.layout {
            Layout::StateMajor => self
                .values
                .chunks_mut((BLOCK * self.dof).max(1))
                .map(OutBlock::Rows)
                .collect(),
            Layout::JointMajor => {
                let mut blocks: Vec<Vec<&'a mut [f64]>> = (0..len.div_ceil(BLOCK))
                    .map(|_| Vec::with_capacity(self.dof))
                    .collect();
                for column in self.values.chunks_mut(len.max(1)) {
                    for (b, piece) in column.chunks_mut(BLOCK).enumerate() {
                        blocks[b].push(piece);
                    }
                }
                blocks.into_iter().map(OutBlock::Columns).collect()
            }
        }
    }
}

/// One block of an output buffer.
enum OutBlock<'a> {
    /// Consecutive rows (state-major).
    Rows(&'a mut [f64]),
    /// One piece per joint column (joint-major).
    Columns(Vec<&'a mut [f64]>),
    /// A whole joint-major buffer of `len` states (no piece list to allocate).
    AllColumns { values: &'a mut [f64], len: usize },
}

impl OutBlock<'_> {
    /// Writes the block's `r`-th state.
    fn set(&mut self, r: usize, values: &[f64]) {
        match self {
            OutBlock::Rows(rows) => {
                let n = values.len();
                rows[r * n..(r + 1) * n].copy_from_slice(values);
            }
            OutBlock::Columns(cols) => {
                for (c, v) in cols.iter_mut().zip(values) {
                    c[r] = *v;
                }
            }
            OutBlock::AllColumns { values: out, len } => {
                for (i, v) in values.iter().enumerate() {
                    out[i * *len + r] = *v;
                }
            }
        }
    }

    /// Writes the first `valid` lanes of `lanes` (one per joint) as the
    /// block's states `r .. r + valid`.
    #[inline(always)]
    fn set_lanes(&mut self, r: usize, lanes: &[[f64; LANES]], valid: usize) {
        match self {
            OutBlock::Rows(rows) => {
                let n = lanes.len();
                for (i, lane) in lanes.iter().enumerate() {
                    for (l, v) in lane[..valid].iter().enumerate() {
                        rows[(r + l) * n + i] = *v;
                    }
                }
            }
            // a whole lane group is a fixed-size copy (no memcpy call)
            OutBlock::Columns(cols) => {
                for (c, lane) in cols.iter_mut().zip(lanes) {
                    if valid == LANES {
                        c[r..r + LANES].copy_from_slice(lane);
                    } else {
                        c[r..r + valid].copy_from_slice(&lane[..valid]);
                    }
                }
            }
            OutBlock::AllColumns { values, len } => {
                for (i, lane) in lanes.iter().enumerate() {
                    let at = i * *len + r;
                    if valid == LANES {
                        values[at..at + LANES].copy_from_slice(lane);
                    } else {
                        values[at..at + valid].copy_from_slice(&lane[..valid]);
                    }
                }
            }
        }
    }
}

/// Per-worker state: the algorithms' buffers and one state's inputs.
#[derive(Clone, Debug)]
pub(super) struct Worker {
    data: Data,
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
}

impl Worker {
    pub(super) fn new(model: &Model) -> Self {
        let n = model.dof();
        Worker {
            data: Data::new(model),
            a: vec![0.0; n],
            b: vec![0.0; n],
            c: vec![0.0; n],
        }
    }
}

/// Runs `work(worker, first_state, block)` over every block, in parallel
/// with at least [`PARALLEL_MIN`] states, one `init()` worker per rayon task
/// split (never per state).
fn run_blocks<W, B, I, F>(len: usize, blocks: Vec<B>, init: I, work: F)
where
    B: Send,
    I: Fn() -> W + Sync + Send,
    F: Fn(&mut W, usize, &mut B) + Sync,
{
    if len < PARALLEL_MIN {
        let mut w = init();
        for (b, mut block) in blocks.into_iter().enumerate() {
            work(&mut w, b * BLOCK, &mut block);
        }
    } else {
        blocks
            .into_par_iter()
            .enumerate()
            .for_each_init(init, |w, (b, mut block)| work(w, b * BLOCK, &mut block));
    }
}

/// A kernel of three per-state inputs writing one per-state vector.
type Kernel3 = for<'d> fn(&Model, &'d mut Data, &[f64], &[f64], &[f64]) -> &'d crate::math::DVec;

fn batch3(
    model: &Model,
    names: [&str; 4],
    inputs: [States<'_>; 3],
    out: StatesMut<'_>,
    kernel: Kernel3,
) -> Result<()> {
    let len = check3(model, names, [&inputs[0], &inputs[1], &inputs[2]], &out)?;
    let [x, y, z] = inputs;
    run_blocks(
        len,
        out.blocks(),
        || Worker::new(model),
        |w, first, block| {
            per_state(
                model,
                w,
                [&x, &y, &z],
                first,
                (first + BLOCK).min(len),
                block,
                kernel,
            );
        },
    );
    Ok(())
}

/// `kernel` at the states `first..end`, one call each, into `out` from its row 0.
fn per_state(
    model: &Model,
    w: &mut Worker,
    [x, y, z]: [&States<'_>; 3],
    first: usize,
    end: usize,
    out: &mut OutBlock<'_>,
    kernel: Kernel3,
) {
    for k in first..end {
        x.get(k, &mut w.a);
        y.get(k, &mut w.b);
        z.get(k, &mut w.c);
        let r = kernel(model, &mut w.data, &w.a, &w.b, &w.c);
        out.set(k - first, r.as_slice());
    }
}

/// The signature of [`rnea_batch`] and [`lagrange_batch`].
pub type InverseDynamicsBatch =
    fn(&Model, States<'_>, States<'_>, States<'_>, StatesMut<'_>) -> Result<()>;

/// Inverse dynamics by RNEA at every state: `tau[k] = rnea(q[k], qd[k], qdd[k])`.
///
/// `q`, `qd`, `qdd` and `tau` hold the same number of states of
/// `model.dof()` joints, each in any [`Layout`]. Errors:
/// [`Error::InvalidArgument`] for mismatched sizes (nothing is written).
///
/// Runs the lane kernel (see [`LaneWorkspace`]): [`LANES`] states at a time
/// in SIMD lanes, reading joint-major columns in place; every result equals
/// the scalar [`rnea`] of its state bit for bit.
pub fn rnea_batch(
    model: &Model,
    q: States<'_>,
    qd: States<'_>,
    qdd: States<'_>,
    tau: StatesMut<'_>,
) -> Result<()> {
    let len = check3(model, ["q", "qd", "qdd", "tau"], [&q, &qd, &qdd], &tau)?;
    let inputs = [&q, &qd, &qdd];
    run_blocks(
        len,
        tau.blocks(),
        || LaneWorkspace::new(model),
        |ws, first, block| {
            lanes::rnea_block(model, ws, inputs, first, BLOCK.min(len - first), block);
        },
    );
    Ok(())
}

/// [`rnea_batch`] on the calling thread with caller-owned buffers: no
/// allocation, no rayon (one [`LaneWorkspace`] per thread, made once).
/// Errors: as [`rnea_batch`], and for a workspace made for another `dof`.
pub fn rnea_batch_with(
    model: &Model,
    ws: &mut LaneWorkspace,
    q: States<'_>,
    qd: States<'_>,
    qdd: States<'_>,
    tau: StatesMut<'_>,
) -> Result<()> {
    let len = check3(model, ["q", "qd", "qdd", "tau"], [&q, &qd, &qdd], &tau)?;
    check_workspace(model, ws)?;
    let mut out = tau.whole(len);
    lanes::rnea_block(model, ws, [&q, &qd, &qdd], 0, len, &mut out);
    Ok(())
}

/// Checks three inputs and an output of `model.dof()` joints against each
/// other; the number of states.
fn check3(
    model: &Model,
    names: [&str; 4],
    inputs: [&States<'_>; 3],
    out: &StatesMut<'_>,
) -> Result<usize> {
    model.require_simple_joints("the batch kernels")?;
    let (n, len) = (model.dof(), inputs[0].len());
    for (x, name) in inputs.iter().zip(names) {
        x.check(name, n, len)?;
    }
    out.check(names[3], n, len)?;
    Ok(len)
}

/// Inverse dynamics by Euler–Lagrange ([`lagrange::inverse_dynamics`]) at
/// every state; sizes as in [`rnea_batch`].
pub fn lagrange_batch(
    model: &Model,
    q: States<'_>,
    qd: States<'_>,
    qdd: States<'_>,
    tau: StatesMut<'_>,
) -> Result<()> {
    batch3(
        model,
        ["q", "qd", "qdd", "tau"],
        [q, qd, qdd],
        tau,
        lagrange::inverse_dynamics,
    )
}

/// Forward dynamics by ABA at every state: `qdd[k] = aba(q[k], qd[k], tau[k])`;
/// sizes as in [`rnea_batch`]. One scalar [`aba`] call per state (ABA has no
/// lane kernel: its scalar kernel is already built from elementary turns,
/// which do not vectorise across states as RNEA's products do), in parallel
/// blocks as [`lagrange_batch`].
pub fn aba_batch(
    model: &Model,
    q: States<'_>,
    qd: States<'_>,
    tau: States<'_>,
    qdd: StatesMut<'_>,
) -> Result<()> {
    batch3(model, ["q", "qd", "tau", "qdd"], [q, qd, tau], qdd, aba)
}

/// [`aba_batch`] on the calling thread with a caller-owned workspace: no
/// allocation. Errors: as [`aba_batch`], and for a workspace of another `dof`.
pub fn aba_batch_with(
    model: &Model,
    ws: &mut LaneWorkspace,
    q: States<'_>,
    qd: States<'_>,
    tau: States<'_>,
    qdd: StatesMut<'_>,
) -> Result<()> {
    let len = check3(model, ["q", "qd", "tau", "qdd"], [&q, &qd, &tau], &qdd)?;
    check_workspace(model, ws)?;
    let mut out = qdd.whole(len);
    per_state(
        model,
        &mut ws.scalar,
        [&q, &qd, &tau],
        0,
        len,
        &mut out,
        aba,
    );
    Ok(())
}

/// The tool pose at every state: `tool[k] = fk(q[k])`. `tool` has one entry
/// per state. Errors: [`Error::InvalidArgument`] for mismatched sizes.
///
/// Runs the lane kernel ([`LANES`] states at a time, as [`rnea_batch`]);
/// every pose equals [`fk()`]'s bit for bit.
pub fn fk_batch(model: &Model, q: States<'_>, tool: &mut [Se3]) -> Result<()> {
    model.require_simple_joints("the batch kernels")?;
    let (n, len) = (model.dof(), tool.len());
    q.check("q", n, len)?;
    let blocks: Vec<&mut [Se3]> = tool.chunks_mut(BLOCK).collect();
    run_blocks(
        len,
        blocks,
        || LaneWorkspace::new(model),
        |ws, first, block| lanes::fk_block(model, ws, &q, first, block),
    );
    Ok(())
}

/// [`fk_batch`] on the calling thread with a caller-owned workspace: no
/// allocation. Errors: as [`fk_batch`], and for a workspace of another `dof`.
pub fn fk_batch_with(
    model: &Model,
    ws: &mut LaneWorkspace,
    q: States<'_>,
    tool: &mut [Se3],
) -> Result<()> {
    model.require_simple_joints("the batch kernels")?;
    q.check("q", model.dof(), tool.len())?;
    check_workspace(model, ws)?;
    lanes::fk_block(model, ws, &q, 0, tool);
    Ok(())
}

fn check_workspace(model: &Model, ws: &LaneWorkspace) -> Result<()> {
    if ws.dof() != model.dof() {
        return Err(Error::InvalidArgument(format!(
            "batch: the workspace is for {} joints, the model has {}",
            ws.dof(),
            model.dof()
        )));
    }
    Ok(())
}

/// The q, qd and qdd columns of a sampled trajectory as batch inputs.
pub fn trajectory_states(traj: &SampledTrajectory) -> [States<'_>; 3] {
    let n = traj.dof();
    let (q, qd, qdd) = traj.columns();
    [
        States::joint_major(q, n),
        States::joint_major(qd, n),
        States::joint_major(qdd, n),
    ]
}
