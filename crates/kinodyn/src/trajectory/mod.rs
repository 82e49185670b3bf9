//! Joint-space trajectories: exact q, qd, qdd and jerk at any time.

use crate::math::DVec;

/// Position, velocity, acceleration and jerk of every joint at one time (SI).
#[derive(Clone, Debug, PartialEq)]
pub struct TrajectoryPoint {
    /// Joint positions, m or rad.
    pub q: DVec,
    /// Joint velocities.
    pub qd: DVec,
    /// Joint accelerations.
    pub qdd: DVec,
    /// Joint jerks.
    pub jerk: DVec,
}

impl TrajectoryPoint {
    /// Zeros for `n` joints.
    pub fn zeros(n: usize) -> Self {
        TrajectoryPoint {
            q: DVec::zeros(n),
            qd: DVec::zeros(n),
            qdd: DVec::zeros(n),
            jerk: DVec::zeros(n),
        }
    }
}

/// A joint-space motion over `[0, duration]`, evaluated exactly (no numeric
/// differentiation) at any time.
pub trait JointTrajectory: Send + Sync {
    /// Number of joints.
    fn dof(&self) -> usize;
    /// Duration, s; the motion is defined on `[0, duration]`.
    fn duration(&self) -> f64;
    /// Writes the state at `t` into `out` (sized `dof`) without allocating.
    /// Before 0 and after `duration` the trajectory holds its end states
    /// (zero velocity, acceleration and jerk where the profile ends at rest).
    fn eval(&self, t: f64, out: &mut TrajectoryPoint);
}
