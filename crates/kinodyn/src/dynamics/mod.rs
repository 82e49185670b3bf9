//! Rigid-body dynamics, two independent ways.
//!
//! The equation of motion of a tree of rigid bodies (Featherstone, *Rigid
//! Body Dynamics Algorithms*, 2008, ch. 5–7; Spong, Hutchinson & Vidyasagar
//! 2e, ch. 6):
//!
//! `tau = M(q) qdd + C(q, qd) qd + g(q) + friction(qd)`
//!
//! - recursive (Newton–Euler family, body frames, O(n)): [`rnea`] (inverse
//!   dynamics), [`crba`] (mass matrix), [`aba`] (forward dynamics), and the
//!   energies;
//! - Euler–Lagrange ([`lagrange`]): M from the link Jacobians, C from the
//!   Christoffel symbols of the analytic dM/dq, g from the gradient of the
//!   potential energy; it shares only forward kinematics with the recursive
//!   algorithms, so the two check each other.
//!
//! `g(q)` is the force that *holds* the robot still against gravity
//! (`rnea(q, 0, 0)`). Joint drives add `armature qdd` and friction to every
//! method (see [`Drive`](crate::model::Drive)); both are off by default.
//!
//! Every kernel takes a configuration of length `model.nq()` and velocity-sized
//! slices of length `model.nv()`, and panics on another
//! length (a programmer error; the CLI checks input first); none allocates.
//! A model whose M(q) is singular (a joint that moves no mass and has no
//! rotor) makes [`aba`] and [`forward_dynamics_cholesky`] return non-finite
//! accelerations: [`check_mass`] finds such joints up front.

pub(crate) mod aba;
mod crba;
mod energy;
mod joint_step;
pub mod lagrange;
pub(crate) mod rnea;

pub use aba::{aba, forward_dynamics_cholesky};
pub use crba::crba;
pub use energy::{kinetic_energy, potential_energy};
pub use rnea::{gravity_torques, nonlinear_effects, rnea, rnea_with_wrench};

use crate::data::Data;
use crate::error::{Error, Result};
use crate::model::Model;

/// Inverse dynamics: the joint forces for `(q, qd, qdd)`; equals [`rnea`].
pub fn inverse_dynamics<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> &'a crate::math::DVec {
    rnea(model, data, q, qd, qdd)
}

/// Forward dynamics: the joint accelerations for `(q, qd, tau)`; equals [`aba`].
pub fn forward_dynamics<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> &'a crate::math::DVec {
    aba(model, data, q, qd, tau)
}

/// The joint-space mass matrix M(q); equals [`crba`].
pub fn mass_matrix<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> &'a crate::math::DMat {
    crba(model, data, q)
}

/// An error naming the first joint whose subtree has no mass and whose drive
/// has no rotor inertia: M(q) is singular for such a model and forward
/// dynamics is undefined. (A revolute joint whose subtree's mass lies on its
/// axis with zero inertia about it is singular too; [`aba`] then returns
/// non-finite values, which the simulator reports.)
pub fn check_mass(model: &Model) -> Result<()> {
    let n = model.n_joints();
    let mut subtree = vec![0.0; n];
    for i in (0..n).rev() {
        subtree[i] += model.link_inertial(i).mass;
        if let Some(p) = model.joints()[i].parent {
            subtree[p] += subtree[i];
        }
    }
    for (i, j) in model.joints().iter().enumerate() {
        if subtree[i] == 0.0 && j.drive.armature() == 0.0 && j.mimic.is_none() {
            return Err(Error::model(
                format!("joint {} ({})", i + 1, j.name),
                "moves no mass and has no rotor inertia, so M(q) is singular: give its links an inertial or its drive a rotor_inertia",
            ));
        }
    }
    Ok(())
}
