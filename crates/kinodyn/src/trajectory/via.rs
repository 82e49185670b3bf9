//! Multi-segment joint paths through via points: one cubic per segment, with
//! continuous position and velocity (acceleration jumps at the via points).
//!
//! Segment `k` runs from point `k` to point `k + 1` over `h_k` seconds. Its
//! end velocities are chosen by the usual heuristic (J. J. Craig,
//! *Introduction to Robotics*, ch. 7, "cubic polynomials for a path with via
//! points"; Biagiotti & Melchiorri, *Trajectory Planning for Automatic
//! Machines and Robots*, ch. 4): with the slopes `d_k = (q_{k+1} - q_k) / h_k`,
//! the velocity at an inner point is `(d_{k-1} + d_k) / 2` when both slopes
//! have the same sign and 0 where the direction changes (or a slope is 0);
//! it is 0 at both ends. Each segment is then the cubic Hermite polynomial
//! with those end positions and velocities, in local time `u = t - t_k`:
//!
//! ```text
//! q = q_k + v_k u + c2 u^2 + c3 u^3
//! c2 = (3 d_k - 2 v_k - v_{k+1}) / h_k,   c3 = (v_k + v_{k+1} - 2 d_k) / h_k^2
//! ```

use super::{JointTrajectory, TrajectoryPoint};
use crate::error::{Error, Result};

/// A joint path through via points with cubic segments and heuristic via
/// velocities (Craig, *Introduction to Robotics*, ch. 7); see the module docs.
#[derive(Clone, Debug, PartialEq)]
pub struct ViaPointPath {
    dof: usize,
    /// Knot times `t_0 = 0 < t_1 < ... < t_m`, s.
    times: Vec<f64>,
    /// Positions at the knots, row `k` = point `k` (`(m + 1) x dof`, row-major).
    points: Vec<f64>,
    /// Velocities at the knots, same layout.
    velocities: Vec<f64>,
}

impl ViaPointPath {
    /// The path through `points` (start, via points..., end; at least 2, each
    /// of the same length), segment `k` lasting `durations[k]` s
    /// (`durations.len() == points.len() - 1`, each finite and > 0).
    ///
    /// Errors ([`Error::InvalidArgument`], [`Error::NotFinite`]): fewer than 2
    /// points, a count mismatch, vectors of different lengths, a duration not
    /// > 0, a non-finite value.
    ///
    /// ```
    /// use kinodyn::trajectory::{JointTrajectory, TrajectoryPoint, ViaPointPath};
    /// let path = ViaPointPath::new(&[vec![0.0], vec![1.0], vec![3.0]], &[1.0, 1.0])?;
    /// let mut p = TrajectoryPoint::zeros(1);
    /// path.eval(1.0, &mut p);
    /// assert_eq!((p.q[0], p.qd[0]), (1.0, 1.5)); // the average of the slopes 1 and 2
    /// # Ok::<(), kinodyn::Error>(())
    /// ```
    pub fn new<P: AsRef<[f64]>>(points: &[P], durations: &[f64]) -> Result<Self> {
        if points.len() < 2 {
            return Err(Error::InvalidArgument(format!(
                "a via-point path needs at least 2 points (start and end), got {}",
                points.len()
            )));
        }
        if durations.len() + 1 != points.len() {
            return Err(Error::InvalidArgument(format!(
                "{} points need {} segment durations, got {}",
                points.len(),
                points.len() - 1,
                durations.len()
            )));
        }
        let dof = points[0].as_ref().len();
        let mut flat = Vec::with_capacity(points.len() * dof);
        for (k, p) in points.iter().enumerate() {
            let p = p.as_ref();
            if p.len() != dof {
                return Err(Error::InvalidArgument(format!(
                    "point {k} has {} joint values, point 0 has {dof}",
                    p.len()
                )));
            }
            if let Some((i, v)) = p.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(Error::NotFinite {
                    what: format!("joint {} of point {k}", i + 1),
                    value: *v,
                });
            }
            flat.extend_from_slice(p);
        }
        let mut times = Vec::with_capacity(points.len());
        times.push(0.0);
        for (k, h) in durations.iter().enumerate() {
            super::check_duration(*h).map_err(|_| {
                Error::InvalidArgument(format!(
                    "segment {} lasts {h} s; durations must be finite and > 0",
                    k + 1
                ))
            })?;
            times.push(times[k] + h);
        }
        let m = durations.len();
        let mut velocities = vec![0.0; flat.len()];
        for k in 1..m {
            for i in 0..dof {
                let d0 = (flat[k * dof + i] - flat[(k - 1) * dof + i]) / durations[k - 1];
                let d1 = (flat[(k + 1) * dof + i] - flat[k * dof + i]) / durations[k];
                velocities[k * dof + i] = if d0 * d1 > 0.0 { 0.5 * (d0 + d1) } else { 0.0 };
            }
        }
        Ok(ViaPointPath {
            dof,
            times,
            points: flat,
            velocities,
        })
    }

    /// The knot times (s): 0, the via times, the duration.
    pub fn knot_times(&self) -> &[f64] {
        &self.times
    }

    /// The velocity assigned at knot `k` (joint order).
    ///
    /// # Panics
    /// If `k >= knot_times().len()`.
    pub fn knot_velocity(&self, k: usize) -> &[f64] {
        &self.velocities[k * self.dof..(k + 1) * self.dof]
    }
}

impl JointTrajectory for ViaPointPath {
    fn dof(&self) -> usize {
        self.dof
    }
    fn duration(&self) -> f64 {
        self.times[self.times.len() - 1]
    }
    fn eval(&self, t: f64, out: &mut TrajectoryPoint) {
        let n = self.dof;
        let last = self.times.len() - 1;
        if t < 0.0 || t > self.times[last] {
            let k = if t < 0.0 { 0 } else { last };
            for i in 0..n {
                out.q[i] = self.points[k * n + i];
                out.qd[i] = 0.0;
                out.qdd[i] = 0.0;
                out.jerk[i] = 0.0;
            }
            return;
        }
        // segment k with t_k <= t < t_{k+1}; t = T belongs to the last segment
        let k = (self.times.partition_point(|&tk| tk <= t).max(1) - 1).min(last - 1);
        let h = self.times[k + 1] - self.times[k];
        let u = t - self.times[k];
        for i in 0..n {
            let (q0, q1) = (self.points[k * n + i], self.points[(k + 1) * n + i]);
            let (v0, v1) = (self.velocities[k * n + i], self.velocities[(k + 1) * n + i]);
            let d = (q1 - q0) / h;
            let c2 = (3.0 * d - 2.0 * v0 - v1) / h;
            let c3 = (v0 + v1 - 2.0 * d) / (h * h);
            out.q[i] = q0 + u * (v0 + u * (c2 + u * c3));
            out.qd[i] = v0 + u * (2.0 * c2 + 3.0 * c3 * u);
            out.qdd[i] = 2.0 * c2 + 6.0 * c3 * u;
            out.jerk[i] = 6.0 * c3;
        }
    }
}
