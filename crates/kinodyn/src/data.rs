//! `Data`: every per-state result and scratch buffer of the algorithms,
//! allocated once by [`Data::new`] for one model.

use crate::math::{DMat, DVec, Mat3, Vec3};
use crate::model::Model;
use crate::spatial::Se3;
use crate::spatial::elementary::{ArticulatedInertia, CompactInertia, Pair, Step};
use crate::spatial::motion::M6;
use crate::spatial::real::{M3, V3};

/// One body of the one-coordinate RNEA over any scalar ([`Real`]): its pose
/// in its parent's kernel frame, angular velocity and acceleration, the
/// classical acceleration of its origin, and the force and moment (about
/// the origin) its parent exerts on it, all in body axes.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct NeBody<T> {
    pub r: M3<T>,
    pub p: V3<T>,
    pub w: V3<T>,
    pub dw: V3<T>,
    pub dv: V3<T>,
    pub f: V3<T>,
    pub n: V3<T>,
}

/// Per-state results of the algorithms, sized for one [`Model`]. Algorithms
/// are free functions that write into the fields named in their docs.
#[derive(Clone, Debug)]
pub struct Data {
    /// Kernel frame of each body in the world, from `fk`: the body frame
    /// (joint frame after its motion) turned by a constant rotation so that
    /// its z is the joint axis; same origin, on the axis (see
    /// `docs/ARCHITECTURE.md`, "Kernel frames"). D-H models: the body frame.
    pub t_world_body: Vec<Se3>,
    /// Link frame of each link in the world (D-H frame {i} for D-H models), from `fk`.
    pub t_world_link: Vec<Se3>,
    /// Tool frame in the world, from `fk`.
    pub t_world_tool: Se3,
    /// Each joint's axis in world coordinates, from `fk`.
    pub axis_world: Vec<Vec3>,
    /// Geometric Jacobian, 6 x n, rows `vx vy vz wx wy wz`, from the Jacobian functions.
    pub jacobian: DMat,
    /// Task coordinates, from `task_coordinates`.
    pub task: DVec,
    /// Task Jacobian, (task dim) x n, from `task_jacobian`.
    pub task_jacobian: DMat,

    /// Joint forces/torques, from `rnea` (N or N m per joint).
    pub tau: DVec,
    /// Joint forces/torques of the Euler–Lagrange model, from `lagrange::inverse_dynamics`.
    pub tau_lagrange: DVec,
    /// Joint accelerations, from `aba` or `forward_dynamics_cholesky`.
    pub qdd: DVec,
    /// Joint-space mass matrix M(q), n x n, from `crba` or `lagrange::mass_matrix`.
    pub mass_matrix: DMat,
    /// Coriolis/centrifugal matrix C(q, qd), n x n, from `lagrange::coriolis_matrix`.
    pub coriolis: DMat,
    /// Gravity vector g(q), from `gravity_torques` or `lagrange::gravity_vector`.
    pub gravity: DVec,

    // Scratch of the recursive algorithms (body axes, per joint).
    pub(crate) w: Vec<Vec3>,
    pub(crate) v: Vec<Vec3>,
    /// RNEA's bodies and the joints' sines and cosines (one-coordinate kernels).
    pub(crate) ne_bodies: Vec<NeBody<f64>>,
    pub(crate) ne_sc: Vec<[f64; 2]>,
    // Branch `crba`: scratch of `crba` and `aba` in body frames (per joint):
    // composite inertias, force columns, parent-to-body steps, articulated inertias.
    pub(crate) crba_ic: Vec<CompactInertia>,
    pub(crate) crba_f: Vec<Pair>,
    /// CRBA's joint turns `(sin, cos)` (revolute joints), formed before its pass.
    pub(crate) crba_sc: Vec<(f64, f64)>,
    pub(crate) aba_step: Vec<Step>,
    pub(crate) aba_ia: Vec<ArticulatedInertia>,
    /// Every joint's parent is the joint before it (no branches), and every
    /// joint is in the kernels' z-axis specialisation.
    pub(crate) chain: bool,
    /// `crba_subtree[k * slots + s]`: CRBA's column `s` (see `KinJoint::ie`)
    /// belongs to a strict descendant of joint k.
    pub(crate) crba_subtree: Vec<bool>,
    /// CRBA's matrix before mimic joints are folded in (`M~`, with `M = G^T
    /// M~ G`); empty for a model without them.
    pub(crate) crba_expanded: DMat,
    pub(crate) aba_pa: Vec<Pair>,
    pub(crate) aba_c: Vec<Pair>,
    pub(crate) aba_uvec: Vec<Pair>,
    pub(crate) aba_d: Vec<f64>,
    pub(crate) aba_u: Vec<f64>,
    pub(crate) aba_a: Vec<Pair>,
    pub(crate) chol: DMat,
    pub(crate) zeros: DVec,
    pub(crate) rhs: DVec,
    // Scratch of the Euler-Lagrange model (world axes, per link).
    pub(crate) lag_jv: Vec<Vec<Vec3>>,
    pub(crate) lag_jw: Vec<Vec<Vec3>>,
    pub(crate) lag_iw: Vec<Mat3>,
    pub(crate) lag_djv: Vec<Vec3>,
    pub(crate) lag_djw: Vec<Vec3>,
    pub(crate) lag_iwj: Vec<Vec3>,
    pub(crate) lag_diwj: Vec<Vec3>,
    /// `support[i]`: the joints that move link i, root first.
    pub(crate) support: Vec<Vec<usize>>,
    pub(crate) lag_dm: Vec<DMat>,
    /// `ancestor[k * n + j]`: joint k is a strict ancestor of joint j.
    pub(crate) ancestor: Vec<bool>,
    // --- branch `lagrange`: scratch of the O(n^2) Euler-Lagrange inverse
    // dynamics (`lagrange::inverse_dynamics`), world axes ---
    /// Per joint: `w_j`, `u_j` and the prefix sums along the chain.
    pub(crate) lag_rates: Vec<JointRates>,
    // --- end of branch `lagrange` ---
    // ABA's scratch for joints outside the z-axis specialisation (per
    // joint, body axes; empty unless the model has them): the motion
    // subspace, `U' = U L^-T`, `L` (`D = L L^T`) and `u' = L^-1 u`.
    pub(crate) gen_s: Vec<M6>,
    pub(crate) gen_u: Vec<M6>,
    pub(crate) gen_dinv: Vec<M6>,
    pub(crate) gen_uu: Vec<[f64; 6]>,
}

impl Data {
    /// Buffers sized for `model`.
    pub fn new(model: &Model) -> Self {
        // per joint (body) and per velocity coordinate
        let n = model.n_joints();
        let nv = model.nv();
        let g = if model.general { n } else { 0 };
        // CRBA's columns: the velocity coordinates, and one per mimic joint
        let slots = nv + model.joints().iter().filter(|j| j.mimic.is_some()).count();
        let m = model.task_space().map_or(0, |t| t.len());
        Data {
            t_world_body: vec![Se3::identity(); n],
            t_world_link: vec![Se3::identity(); n],
            t_world_tool: Se3::identity(),
            axis_world: vec![Vec3::zeros(); n],
            jacobian: DMat::zeros(6, nv),
            task: DVec::zeros(m),
            task_jacobian: DMat::zeros(m, nv),
            tau: DVec::zeros(nv),
            tau_lagrange: DVec::zeros(nv),
            qdd: DVec::zeros(nv),
            mass_matrix: DMat::zeros(nv, nv),
            coriolis: DMat::zeros(nv, nv),
            gravity: DVec::zeros(nv),
            w: vec![Vec3::zeros(); n],
            v: vec![Vec3::zeros(); n],
            ne_bodies: vec![NeBody::default(); n],
            ne_sc: vec![[0.0; 2]; n],
            crba_ic: vec![CompactInertia::default(); n],
            crba_f: vec![[Vec3::zeros(); 2]; slots],
            crba_sc: vec![(0.0, 1.0); n],
            aba_step: vec![Step::default(); n],
            aba_ia: vec![ArticulatedInertia::default(); n],
            chain: !model.general && (0..n).all(|i| model.joints()[i].parent == i.checked_sub(1)),
            crba_subtree: crba_subtree(model, slots),
            crba_expanded: DMat::zeros(
                if slots > nv { slots } else { 0 },
                if slots > nv { slots } else { 0 },
            ),
            aba_pa: vec![[Vec3::zeros(); 2]; n],
            aba_c: vec![[Vec3::zeros(); 2]; n],
            aba_uvec: vec![[Vec3::zeros(); 2]; n],
            aba_d: vec![0.0; n],
            aba_u: vec![0.0; n],
            aba_a: vec![[Vec3::zeros(); 2]; n],
            chol: DMat::zeros(nv, nv),
            zeros: DVec::zeros(nv),
            rhs: DVec::zeros(nv),
            lag_jv: vec![vec![Vec3::zeros(); n]; n],
            lag_jw: vec![vec![Vec3::zeros(); n]; n],
            lag_iw: vec![Mat3::zeros(); n],
            lag_djv: vec![Vec3::zeros(); n],
            lag_djw: vec![Vec3::zeros(); n],
            lag_iwj: vec![Vec3::zeros(); n],
            lag_diwj: vec![Vec3::zeros(); n],
            support: (0..n).map(|i| model.support(i)).collect(),
            lag_dm: vec![DMat::zeros(n, n); n],
            ancestor: ancestors(model),
            lag_rates: vec![JointRates::default(); n],
            gen_s: vec![M6::zeros(); g],
            gen_u: vec![M6::zeros(); g],
            gen_dinv: vec![M6::zeros(); g],
            gen_uu: vec![[0.0; 6]; g],
        }
    }
}

/// Velocity-level terms of one joint j for the O(n^2) Euler–Lagrange inverse
/// dynamics (`dynamics::lagrange::inverse_dynamics`, world axes): `w_j`,
/// `u_j` (`J_v col_j = w_j x c + u_j` at a point c moved by j), the prefix
/// sums along the chain `W_j`, `U_j`, `Alpha_j`, `B_j`, those of j's parent,
/// `d(J_w col_j)/dt = W_p(j) x w_j` and `w_j x W_j` (Spong, Hutchinson &
/// Vidyasagar 2e sec. 6.3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct JointRates {
    pub(crate) revolute: bool,
    pub(crate) w: Vec3,
    pub(crate) u: Vec3,
    pub(crate) wsum: Vec3,
    pub(crate) usum: Vec3,
    pub(crate) alpha: Vec3,
    pub(crate) bsum: Vec3,
    pub(crate) wparent: Vec3,
    pub(crate) uparent: Vec3,
    pub(crate) wdot: Vec3,
    pub(crate) wxw: Vec3,
}

impl Default for JointRates {
    fn default() -> Self {
        let z = Vec3::zeros();
        JointRates {
            revolute: true,
            w: z,
            u: z,
            wsum: z,
            usum: z,
            alpha: z,
            bsum: z,
            wparent: z,
            uparent: z,
            wdot: z,
            wxw: z,
        }
    }
}

/// `crba_subtree` of a model whose CRBA has `slots` columns.
fn crba_subtree(model: &Model, slots: usize) -> Vec<bool> {
    let n = model.n_joints();
    let mut a = vec![false; n * slots];
    for (j, kj) in model.kin.iter().enumerate() {
        let own = kj.jcalc.map_or(1, |g| g.own_sizes().1);
        let mut cur = model.joints()[j].parent;
        while let Some(k) = cur {
            for s in kj.ie..kj.ie + own {
                a[k * slots + s] = true;
            }
            cur = model.joints()[k].parent;
        }
    }
    a
}

/// `a[k * n + j]` is true when joint k is a strict ancestor of joint j.
fn ancestors(model: &Model) -> Vec<bool> {
    let n = model.n_joints();
    let mut a = vec![false; n * n];
    for j in 0..n {
        let mut cur = model.joints()[j].parent;
        while let Some(k) = cur {
            a[k * n + j] = true;
            cur = model.joints()[k].parent;
        }
    }
    a
}
