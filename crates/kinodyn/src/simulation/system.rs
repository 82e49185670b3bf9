//! The mechanical system a simulation integrates: `M(q) qdd + h(q, qd) = tau`,
//! seen through its forward and inverse dynamics.

use crate::batch::{States, StatesMut, rnea_batch};
use crate::data::Data;
use crate::dynamics::{aba, kinetic_energy, potential_energy, rnea};
use crate::error::Result;
use crate::model::Model;

/// An n-DoF mechanical system `M(q) qdd + h(q, qd) = tau` with optional
/// position stops, its configuration possibly on a manifold (`nq != n`). The robot implementation ([`super::RobotSystem`]) wraps a
/// `Model` and its `Data` and calls ABA and RNEA; tests use small analytic
/// systems (a pendulum, a mass on a spring).
pub trait MechanicalSystem {
    /// Number of joints `n` (velocity coordinates).
    fn dof(&self) -> usize;
    /// Configuration size: `dof()` unless a joint's configuration is not a
    /// vector space (a quaternion: see [`Model::q_rate_into`]).
    fn nq(&self) -> usize {
        self.dof()
    }
    /// `dq/dt` at `q` moving with velocity `v` (`nq` values into `out`): `v`
    /// itself unless `nq() != dof()`.
    fn q_rate(&self, _q: &[f64], v: &[f64], out: &mut [f64]) {
        out.copy_from_slice(v);
    }
    /// Puts `q` back on the configuration manifold (unit quaternions).
    fn normalize(&self, _q: &mut [f64]) {}
    /// The configuration index whose rate is velocity coordinate `j`, when
    /// there is one (a one-coordinate joint's): `j` unless `nq() != dof()`.
    fn position_index(&self, j: usize) -> Option<usize> {
        Some(j)
    }
    /// Position limits `[min, max]` of velocity coordinate `j` (0-based; a
    /// joint's, and its configuration coordinate's, at
    /// [`MechanicalSystem::position_index`]), `None` when unlimited.
    fn position_limits(&self, joint: usize) -> Option<(f64, f64)>;
    /// Forward dynamics: writes `qdd = M(q)^-1 (tau - h(q, qd))` (all of length n).
    fn forward_dynamics(
        &mut self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) -> Result<()>;
    /// Inverse dynamics: writes `tau = M(q) qdd + h(q, qd)` (all of length n).
    fn inverse_dynamics(
        &mut self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: &mut [f64],
    ) -> Result<()>;
    /// [`MechanicalSystem::inverse_dynamics`] at many states at once: `q`,
    /// `qd`, `qdd` and `tau` hold the states one after another (`nq` values
    /// each in `q`, n in the others). The default calls `inverse_dynamics`
    /// per state; a system may batch it, with the same results.
    fn inverse_dynamics_many(
        &mut self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: &mut [f64],
    ) -> Result<()> {
        let n = self.dof().max(1);
        let states = q
            .chunks_exact(self.nq().max(1))
            .zip(qd.chunks_exact(n))
            .zip(qdd.chunks_exact(n));
        for (((q, qd), qdd), tau) in states.zip(tau.chunks_exact_mut(n)) {
            self.inverse_dynamics(q, qd, qdd, tau)?;
        }
        Ok(())
    }
    /// Total energy `T(q, qd) + V(q)`, where the system knows it (`None` otherwise).
    fn energy(&mut self, _q: &[f64], _qd: &[f64]) -> Result<Option<f64>> {
        Ok(None)
    }
}

/// A [`Model`] with its [`Data`] as a [`MechanicalSystem`]: forward dynamics
/// by the articulated-body algorithm ([`aba`]), inverse dynamics by the
/// recursive Newton–Euler algorithm ([`rnea`]), energy `T + V`
/// ([`kinetic_energy`] + [`potential_energy`]), stops from the joints'
/// position limits. Drives (rotor inertia, friction) enter both, as in the
/// dynamics module.
pub struct RobotSystem<'m> {
    model: &'m Model,
    data: Data,
    /// Per velocity coordinate: the one-coordinate joint it belongs to.
    joint_of: Vec<Option<usize>>,
}

impl<'m> RobotSystem<'m> {
    /// The system of `model`; an error when its mass matrix is singular
    /// ([`crate::dynamics::check_mass`]).
    pub fn new(model: &'m Model) -> Result<Self> {
        crate::dynamics::check_mass(model)?;
        let joint_of = (0..model.nv())
            .map(|v| model.joint_of_velocity(v))
            .collect();
        Ok(RobotSystem {
            model,
            data: Data::new(model),
            joint_of,
        })
    }

    /// The model.
    pub fn model(&self) -> &Model {
        self.model
    }
}

impl MechanicalSystem for RobotSystem<'_> {
    fn dof(&self) -> usize {
        self.model.dof()
    }
    fn nq(&self) -> usize {
        self.model.nq()
    }
    fn q_rate(&self, q: &[f64], v: &[f64], out: &mut [f64]) {
        self.model.q_rate_into(q, v, out);
    }
    fn normalize(&self, q: &mut [f64]) {
        self.model.normalize(q);
    }
    fn position_index(&self, j: usize) -> Option<usize> {
        self.joint_of[j].map(|i| self.model.idx_q(i))
    }
    fn position_limits(&self, joint: usize) -> Option<(f64, f64)> {
        self.joint_of[joint].and_then(|i| self.model.joints()[i].limits.position)
    }
    fn forward_dynamics(
        &mut self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) -> Result<()> {
        qdd.copy_from_slice(aba(self.model, &mut self.data, q, qd, tau).as_slice());
        Ok(())
    }
    fn inverse_dynamics(
        &mut self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: &mut [f64],
    ) -> Result<()> {
        tau.copy_from_slice(rnea(self.model, &mut self.data, q, qd, qdd).as_slice());
        Ok(())
    }
    /// By [`rnea_batch`] (the lane kernel, on rayon's threads): each state's
    /// torques equal [`rnea`]'s bit for bit.
    fn inverse_dynamics_many(
        &mut self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: &mut [f64],
    ) -> Result<()> {
        let n = self.model.dof();
        if self.model.uses_general_algorithms() {
            // the lane kernels take one-coordinate joints: state by state
            let nq = self.model.nq();
            let states = q
                .chunks_exact(nq)
                .zip(qd.chunks_exact(n))
                .zip(qdd.chunks_exact(n));
            for (((q, qd), qdd), tau) in states.zip(tau.chunks_exact_mut(n)) {
                self.inverse_dynamics(q, qd, qdd, tau)?;
            }
            return Ok(());
        }
        rnea_batch(
            self.model,
            States::state_major(q, n),
            States::state_major(qd, n),
            States::state_major(qdd, n),
            StatesMut::state_major(tau, n),
        )
    }
    fn energy(&mut self, q: &[f64], qd: &[f64]) -> Result<Option<f64>> {
        let t = kinetic_energy(self.model, &mut self.data, q, qd);
        Ok(Some(t + potential_energy(self.model, &mut self.data, q)))
    }
}
