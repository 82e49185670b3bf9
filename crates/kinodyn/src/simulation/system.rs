//! The mechanical system a simulation integrates: `M(q) qdd + h(q, qd) = tau`,
//! seen through its forward and inverse dynamics.

use crate::error::Result;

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
    /// Total energy `T(q, qd) + V(q)`, where the system knows it (`None` otherwise).
    fn energy(&mut self, _q: &[f64], _qd: &[f64]) -> Result<Option<f64>> {
        Ok(None)
    }
}
