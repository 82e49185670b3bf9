//! Joint-space trajectories: exact q, qd, qdd and jerk at any time.
//!
//! - [`PolynomialTrajectory`]: rest-to-rest polynomial profiles `s(tau)`
//!   (cubic, 3-4-5, 4-5-6-7; Angeles, *Fundamentals of Robotic Mechanical
//!   Systems*, ch. 6), `q = q_start + s(t/T) (q_end - q_start)`;
//! - [`LspbTrajectory`]: synchronised trapezoidal velocity under per-joint
//!   limits (Biagiotti & Melchiorri, *Trajectory Planning for Automatic
//!   Machines and Robots*, ch. 2-3);
//! - [`ViaPointPath`]: cubic segments through via points with heuristic via
//!   velocities (Craig, *Introduction to Robotics*, ch. 7);
//! - [`cartesian_line`]: the tool on a straight line, solved by IK per sample;
//! - [`polynomial_min_duration`], [`lspb_min_duration`]: time scaling;
//! - [`sample`], [`sample_into`], [`SampledTrajectory`]: samples in flat
//!   columns, read and written as CSV by [`crate::io::trajectory_csv`];
//! - [`plan`]: one call from a [`TrajectorySpec`] to the samples.
//!
//! With `tau = t / T` and `dq = q_end - q_start`, every point-to-point
//! profile gives `qd = s'(tau) dq / T`, `qdd = s''(tau) dq / T^2`,
//! `jerk = s'''(tau) dq / T^3`, evaluated exactly (Horner's rule), without
//! allocating.

mod cartesian;
mod plan;
mod polynomial;
mod sampled;
mod time_scaling;
mod trapezoid;
mod via;

pub use cartesian::cartesian_line;
pub use plan::{DurationSpec, ProfileKind, TrajectorySpec, plan};
pub use polynomial::{PolynomialProfile, PolynomialTrajectory};
pub use sampled::{
    SampledTrajectory, TrajectoryPeaks, even_time, sample, sample_into, sample_range_into,
};
pub use time_scaling::{polynomial_min_duration, velocity_limits};
pub use trapezoid::{LspbTrajectory, lspb_min_duration, lspb_profile};
pub use via::ViaPointPath;

use crate::error::{Error, Result};
use crate::math::DVec;

/// A duration must be finite and > 0.
pub(crate) fn check_duration(duration: f64) -> Result<()> {
    if !(duration.is_finite() && duration > 0.0) {
        return Err(Error::InvalidArgument(format!(
            "a trajectory's duration must be finite and > 0, got {duration} s"
        )));
    }
    Ok(())
}

/// Start and end of the same length, finite.
pub(crate) fn check_endpoints(q_start: &[f64], q_end: &[f64]) -> Result<()> {
    if q_start.len() != q_end.len() {
        return Err(Error::InvalidArgument(format!(
            "q_start has {} joint values, q_end {}",
            q_start.len(),
            q_end.len()
        )));
    }
    for (what, q) in [("q_start", q_start), ("q_end", q_end)] {
        if let Some((i, v)) = q.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Error::NotFinite {
                what: format!("{what} joint {}", i + 1),
                value: *v,
            });
        }
    }
    Ok(())
}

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
