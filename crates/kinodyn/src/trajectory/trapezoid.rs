//! Trapezoidal velocity (linear segment with parabolic blends, LSPB),
//! synchronised over all joints.
//!
//! Every joint follows the same normalised profile `s(tau)` with blend
//! fraction `beta = t_blend / T` in `(0, 1/2]`, so the joints start and finish
//! together and move along a straight line in joint space:
//!
//! ```text
//! c = 1 / (beta (1 - beta))                      (peak s'')
//! s = c tau^2 / 2                 0 <= tau < beta         s' = c tau,      s'' = c
//! s = (tau - beta/2) / (1 - beta) beta <= tau <= 1 - beta s' = 1/(1-beta), s'' = 0
//! s = 1 - c (1 - tau)^2 / 2       1 - beta < tau <= 1     s' = c (1-tau),  s'' = -c
//! ```
//!
//! Jerk is 0 inside every phase and reported as 0; it is impulsive (a Dirac
//! pulse) at the phase boundaries, where the acceleration jumps. At a
//! boundary time the acceleration of the phase that starts there is reported
//! (at `t = T`, that of the last phase).
//!
//! Source: L. Biagiotti & C. Melchiorri, *Trajectory Planning for Automatic
//! Machines and Robots*, ch. 2-3 (trapezoidal velocity profile, its
//! constraints and the synchronisation of multi-axis motions).

use super::polynomial::{hold, scale_into};
use super::{JointTrajectory, TrajectoryPoint, check_duration, check_endpoints};
use crate::error::{Error, Result};
use crate::math::DVec;

/// The normalised LSPB `[s, s', s'', s''']` at `tau` in `[0, 1]` for blend fraction `beta`.
#[inline]
pub fn lspb_profile(beta: f64, tau: f64) -> [f64; 4] {
    let c = 1.0 / (beta * (1.0 - beta));
    if tau < beta {
        [0.5 * c * tau * tau, c * tau, c, 0.0]
    } else if tau <= 1.0 - beta {
        [
            (tau - 0.5 * beta) / (1.0 - beta),
            1.0 / (1.0 - beta),
            0.0,
            0.0,
        ]
    } else {
        let r = 1.0 - tau;
        [1.0 - 0.5 * c * r * r, c * r, -c, 0.0]
    }
}

/// A synchronised trapezoidal-velocity (LSPB) motion from `q_start` to
/// `q_end` in a given duration under per-joint speed and acceleration limits
/// (Biagiotti & Melchiorri, *Trajectory Planning for Automatic Machines and
/// Robots*, ch. 2-3). See the module docs for the profile.
#[derive(Clone, Debug, PartialEq)]
pub struct LspbTrajectory {
    q_start: DVec,
    delta: DVec,
    duration: f64,
    beta: f64,
}

/// Checks limits: one per joint, each > 0 (infinity allowed: unlimited).
pub(crate) fn check_limits(n: usize, max_velocity: &[f64], max_acceleration: &[f64]) -> Result<()> {
    for (what, v) in [
        ("the velocity limit", max_velocity),
        ("the acceleration limit", max_acceleration),
    ] {
        if v.len() != n {
            return Err(Error::InvalidArgument(format!(
                "{what} has {} values for {n} joints",
                v.len()
            )));
        }
        if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| x.is_nan() || **x <= 0.0) {
            return Err(Error::InvalidArgument(format!(
                "{what} of joint {} is {x}; limits must be > 0",
                i + 1
            )));
        }
    }
    Ok(())
}

/// LSPB blends need a finite acceleration limit on every joint.
fn check_finite_acceleration(max_acceleration: &[f64]) -> Result<()> {
    match max_acceleration.iter().position(|a| !a.is_finite()) {
        Some(i) => Err(Error::InvalidArgument(format!(
            "the trapezoidal profile needs a finite acceleration limit for every joint; joint {} has none",
            i + 1
        ))),
        None => Ok(()),
    }
}

/// `(max_i |dq_i| / v_i, joint)` and `(max_i |dq_i| / a_i, joint)` (0-based joints).
fn binding_ratios(delta: &[f64], vmax: &[f64], amax: &[f64]) -> ((f64, usize), (f64, usize)) {
    let mut dv = (0.0, 0);
    let mut da = (0.0, 0);
    for i in 0..delta.len() {
        let h = delta[i].abs();
        let (rv, ra) = (h / vmax[i], h / amax[i]);
        if rv > dv.0 {
            dv = (rv, i);
        }
        if ra > da.0 {
            da = (ra, i);
        }
    }
    (dv, da)
}

impl LspbTrajectory {
    /// From `q_start` to `q_end` in `duration` s, no joint faster than
    /// `max_velocity[i]` (m/s or rad/s) or accelerating harder than
    /// `max_acceleration[i]` (m/s^2 or rad/s^2); `f64::INFINITY` means
    /// unlimited. The blend is the shortest one the acceleration limits allow,
    /// `beta = (1 - sqrt(1 - 4 A)) / 2` with `A = max_i |dq_i| / (a_i T^2)`,
    /// so the joint with the largest `|dq_i| / a_i` accelerates at its limit.
    ///
    /// Errors ([`Error::InvalidArgument`]): limits that are not > 0 or of the
    /// wrong length; a duration that is not > 0; limits that cannot reach
    /// within `duration` (the message gives the shortest duration they allow,
    /// [`lspb_min_duration`]).
    ///
    /// ```
    /// use kinodyn::trajectory::{JointTrajectory, LspbTrajectory, TrajectoryPoint};
    /// let tr = LspbTrajectory::new(&[0.0], &[1.0], 2.0, &[1.0], &[2.0])?;
    /// let mut p = TrajectoryPoint::zeros(1);
    /// tr.eval(0.0, &mut p);
    /// assert_eq!(p.qdd[0], 2.0); // the acceleration limit
    /// tr.eval(2.0, &mut p);
    /// assert!((p.q[0] - 1.0).abs() < 1e-15 && p.qd[0] == 0.0);
    /// # Ok::<(), kinodyn::Error>(())
    /// ```
    pub fn new(
        q_start: &[f64],
        q_end: &[f64],
        duration: f64,
        max_velocity: &[f64],
        max_acceleration: &[f64],
    ) -> Result<Self> {
        check_endpoints(q_start, q_end)?;
        check_duration(duration)?;
        let n = q_start.len();
        check_limits(n, max_velocity, max_acceleration)?;
        check_finite_acceleration(max_acceleration)?;
        let delta: Vec<f64> = q_end.iter().zip(q_start).map(|(b, a)| b - a).collect();
        let ((dv, _), (da, _)) = binding_ratios(&delta, max_velocity, max_acceleration);
        let tt = duration;
        let a_req = da / (tt * tt);
        let too_short = || {
            let t_min = lspb_min_duration(q_start, q_end, max_velocity, max_acceleration)
                .unwrap_or(f64::NAN);
            Error::InvalidArgument(format!(
                "the trapezoidal profile cannot reach q_end within {tt} s under the given velocity and acceleration limits; \
                 the shortest duration they allow is {t_min} s"
            ))
        };
        let beta = if a_req == 0.0 {
            0.5
        } else if a_req > 0.25 {
            return Err(too_short());
        } else {
            // (1 - sqrt(1 - 4A)) / 2, written without cancellation
            2.0 * a_req / (1.0 + (1.0 - 4.0 * a_req).sqrt())
        };
        // cruise speed of the velocity-binding joint: dv / (T (1 - beta)) <= 1
        if dv > tt * (1.0 - beta) * (1.0 + 1e-12) {
            return Err(too_short());
        }
        Ok(LspbTrajectory {
            q_start: DVec::from_column_slice(q_start),
            delta: DVec::from_vec(delta),
            duration,
            beta,
        })
    }

    /// The fastest synchronised LSPB under the limits: duration from
    /// [`lspb_min_duration`]; the velocity-binding joint cruises at its
    /// speed limit and the acceleration-binding joint blends at its
    /// acceleration limit (a triangular profile, `beta = 1/2`, when the speed
    /// limits are not reached).
    pub fn fastest(
        q_start: &[f64],
        q_end: &[f64],
        max_velocity: &[f64],
        max_acceleration: &[f64],
    ) -> Result<Self> {
        check_endpoints(q_start, q_end)?;
        let n = q_start.len();
        check_limits(n, max_velocity, max_acceleration)?;
        check_finite_acceleration(max_acceleration)?;
        let delta: Vec<f64> = q_end.iter().zip(q_start).map(|(b, a)| b - a).collect();
        let ((dv, _), (da, _)) = binding_ratios(&delta, max_velocity, max_acceleration);
        let (tt, beta) = lspb_times(dv, da)?;
        Ok(LspbTrajectory {
            q_start: DVec::from_column_slice(q_start),
            delta: DVec::from_vec(delta),
            duration: tt,
            beta,
        })
    }

    /// The blend fraction `t_blend / T`, in `(0, 1/2]`.
    pub fn blend_fraction(&self) -> f64 {
        self.beta
    }
}

/// Shortest `(T, beta)` for the ratios `dv = max |dq|/v`, `da = max |dq|/a`:
/// cruise time `T - t_b = max(dv, sqrt(da))`, blend `t_b = da / (T - t_b)`.
fn lspb_times(dv: f64, da: f64) -> Result<(f64, f64)> {
    if da == 0.0 {
        return Err(Error::InvalidArgument(
            "no duration to scale: nothing moves (q_end = q_start)".into(),
        ));
    }
    if !da.is_finite() || !dv.is_finite() {
        return Err(Error::InvalidArgument(format!(
            "the shortest duration is not finite (max |dq|/v = {dv}, max |dq|/a = {da})"
        )));
    }
    let tc = dv.max(da.sqrt());
    let tb = da / tc;
    let tt = tc + tb;
    // dv >= sqrt(da) gives tb <= tc; else triangular: tb = tc exactly
    let beta = if dv > da.sqrt() { tb / tt } else { 0.5 };
    Ok((tt, beta))
}

/// The shortest duration (s) of the synchronised trapezoidal profile
/// ([`LspbTrajectory`]): with `D_v = max_i |dq_i| / v_i` and
/// `D_a = max_i |dq_i| / a_i`, `T = D_v + D_a / D_v` when `D_v >= sqrt(D_a)`
/// (the cruise speed is reached), else `T = 2 sqrt(D_a)` (triangular).
/// Acceleration limits must be finite; speed limits may be infinite.
///
/// ```
/// use kinodyn::trajectory::lspb_min_duration;
/// // one joint: T = h / v + v / a
/// assert_eq!(lspb_min_duration(&[0.0], &[2.0], &[1.0], &[2.0])?, 2.5);
/// # Ok::<(), kinodyn::Error>(())
/// ```
pub fn lspb_min_duration(
    q_start: &[f64],
    q_end: &[f64],
    max_velocity: &[f64],
    max_acceleration: &[f64],
) -> Result<f64> {
    check_endpoints(q_start, q_end)?;
    check_limits(q_start.len(), max_velocity, max_acceleration)?;
    check_finite_acceleration(max_acceleration)?;
    let delta: Vec<f64> = q_end.iter().zip(q_start).map(|(b, a)| b - a).collect();
    let ((dv, _), (da, _)) = binding_ratios(&delta, max_velocity, max_acceleration);
    Ok(lspb_times(dv, da)?.0)
}

impl JointTrajectory for LspbTrajectory {
    fn dof(&self) -> usize {
        self.q_start.len()
    }
    fn duration(&self) -> f64 {
        self.duration
    }
    fn eval(&self, t: f64, out: &mut TrajectoryPoint) {
        let tt = self.duration;
        if t < 0.0 || t > tt {
            hold(
                &self.q_start,
                &self.delta,
                if t > tt { 1.0 } else { 0.0 },
                out,
            );
            return;
        }
        let [s, ds, dds, _] = lspb_profile(self.beta, t / tt);
        scale_into(
            &self.q_start,
            &self.delta,
            [s, ds / tt, dds / (tt * tt), 0.0],
            out,
        );
    }
}
