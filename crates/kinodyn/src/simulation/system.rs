//! The mechanical system a simulation integrates: `M(q) qdd + h(q, qd) = tau`,
//! seen through its forward and inverse dynamics.

use crate::batch::{States, StatesMut, rnea_batch};
use crate::data::Data;
use crate::dynamics::{aba, kinetic_energy, potential_energy, rnea};
use crate::error::Result;
use crate::model::Model;

/// An n-DoF mechanical system `M(q) qdd + h(q, qd) = tau` with optional
/// position stops. The robot implementation ([`super::RobotSystem`]) wraps a
/// `Model` and its `Data` and calls ABA and RNEA; tests use small analytic
/// systems (a pendulum, a mass on a spring).
pub trait MechanicalSystem {
    /// Number of joints `n`.
    fn dof(&self) -> usize;
    /// Position limits `[min, max]` of joint `j` (0-based), `None` when unlimited.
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
    /// `qd`, `qdd` and `tau` hold the states one after another (n values
    /// each). The default calls `inverse_dynamics` per state; a system may
    /// batch it, with the same results.
    fn inverse_dynamics_many(
        &mut self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: &mut [f64],
    ) -> Result<()> {
        let n = self.dof().max(1);
        let states = q
            .chunks_exact(n)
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
}

impl<'m> RobotSystem<'m> {
    /// The system of `model`; an error when its mass matrix is singular
    /// ([`crate::dynamics::check_mass`]).
    pub fn new(model: &'m Model) -> Result<Self> {
        crate::dynamics::check_mass(model)?;
        Ok(RobotSystem {
            model,
            data: Data::new(model),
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
    fn position_limits(&self, joint: usize) -> Option<(f64, f64)> {
        self.model.joints()[joint].limits.position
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
