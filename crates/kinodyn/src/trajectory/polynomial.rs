//! Rest-to-rest polynomial profiles `s(tau)`, `tau = t / T`, and the joint
//! trajectories `q(t) = q_start + s(t / T) (q_end - q_start)` they give.
//!
//! | profile | `s(tau)` | zero at both ends | peak `s'` | peak `abs(s'')` |
//! |---|---|---|---|---|
//! | cubic | `3 tau^2 - 2 tau^3` | `s'` | `3/2` | `6` |
//! | 3-4-5 | `10 tau^3 - 15 tau^4 + 6 tau^5` | `s'`, `s''` | `15/8` | `10/sqrt(3)` |
//! | 4-5-6-7 | `35 tau^4 - 84 tau^5 + 70 tau^6 - 20 tau^7` | `s'`, `s''`, `s'''` | `35/16` | `84/(5 sqrt(5))` |
//!
//! Source: J. Angeles, *Fundamentals of Robotic Mechanical Systems*, ch. 6
//! (pick-and-place operations: the 3-4-5 and 4-5-6-7 interpolating
//! polynomials); the 4-5-6-7 profile is the seed report's eq 25.

use super::{JointTrajectory, TrajectoryPoint, check_duration, check_endpoints};
use crate::error::Result;
use crate::math::DVec;

/// A normalised rest-to-rest polynomial `s(tau)` on `[0, 1]` with `s(0) = 0`,
/// `s(1) = 1` (Angeles, *Fundamentals of Robotic Mechanical Systems*, ch. 6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PolynomialProfile {
    /// `3 tau^2 - 2 tau^3`: zero velocity at both ends.
    Cubic,
    /// `10 tau^3 - 15 tau^4 + 6 tau^5`: zero velocity and acceleration at both ends.
    Quintic345,
    /// `35 tau^4 - 84 tau^5 + 70 tau^6 - 20 tau^7` (the report's eq 25): zero
    /// velocity, acceleration and jerk at both ends.
    Septic4567,
}

/// Coefficients of `s`, `s'`, `s''`, `s'''` in ascending powers of `tau`.
struct Coeffs {
    s: &'static [f64],
    ds: &'static [f64],
    dds: &'static [f64],
    ddds: &'static [f64],
}

const CUBIC: Coeffs = Coeffs {
    s: &[0.0, 0.0, 3.0, -2.0],
    ds: &[0.0, 6.0, -6.0],
    dds: &[6.0, -12.0],
    ddds: &[-12.0],
};
const QUINTIC: Coeffs = Coeffs {
    s: &[0.0, 0.0, 0.0, 10.0, -15.0, 6.0],
    ds: &[0.0, 0.0, 30.0, -60.0, 30.0],
    dds: &[0.0, 60.0, -180.0, 120.0],
    ddds: &[60.0, -360.0, 360.0],
};
const SEPTIC: Coeffs = Coeffs {
    s: &[0.0, 0.0, 0.0, 0.0, 35.0, -84.0, 70.0, -20.0],
    ds: &[0.0, 0.0, 0.0, 140.0, -420.0, 420.0, -140.0],
    dds: &[0.0, 0.0, 420.0, -1680.0, 2100.0, -840.0],
    ddds: &[0.0, 840.0, -5040.0, 8400.0, -4200.0],
};

/// `sum c_k x^k` by Horner's rule.
#[inline]
fn horner(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &ck| acc * x + ck)
}

impl PolynomialProfile {
    /// Every polynomial profile.
    pub const ALL: [PolynomialProfile; 3] = [
        PolynomialProfile::Cubic,
        PolynomialProfile::Quintic345,
        PolynomialProfile::Septic4567,
    ];

    fn coeffs(self) -> &'static Coeffs {
        match self {
            PolynomialProfile::Cubic => &CUBIC,
            PolynomialProfile::Quintic345 => &QUINTIC,
            PolynomialProfile::Septic4567 => &SEPTIC,
        }
    }

    /// Short name: `cubic`, `345`, `4567`.
    pub fn name(self) -> &'static str {
        match self {
            PolynomialProfile::Cubic => "cubic",
            PolynomialProfile::Quintic345 => "345",
            PolynomialProfile::Septic4567 => "4567",
        }
    }

    /// `[s, s', s'', s''']` at `tau` (derivatives with respect to `tau`), by
    /// Horner's rule. Not clamped: callers pass `tau` in `[0, 1]`.
    ///
    /// ```
    /// use kinodyn::trajectory::PolynomialProfile;
    /// let [s, ds, dds, ddds] = PolynomialProfile::Septic4567.eval(0.5);
    /// assert_eq!((s, ds, dds), (0.5, 35.0 / 16.0, 0.0));
    /// assert_eq!(PolynomialProfile::Septic4567.eval(1.0), [1.0, 0.0, 0.0, 0.0]);
    /// # let _ = ddds;
    /// ```
    #[inline]
    pub fn eval(self, tau: f64) -> [f64; 4] {
        let c = self.coeffs();
        [
            horner(c.s, tau),
            horner(c.ds, tau),
            horner(c.dds, tau),
            horner(c.ddds, tau),
        ]
    }

    /// The exact maximum of `s'(tau)` on `[0, 1]` (reached at `tau = 1/2`).
    pub fn peak_velocity(self) -> f64 {
        match self {
            PolynomialProfile::Cubic => 1.5,
            PolynomialProfile::Quintic345 => 15.0 / 8.0,
            PolynomialProfile::Septic4567 => 35.0 / 16.0,
        }
    }

    /// The exact maximum of `abs(s''(tau))` on `[0, 1]`: 6 at the ends (cubic);
    /// `10/sqrt(3)` at `tau = 1/2 -+ sqrt(3)/6` (3-4-5); `84/(5 sqrt(5))` at
    /// `tau = 1/2 -+ sqrt(5)/10` (4-5-6-7).
    pub fn peak_acceleration(self) -> f64 {
        match self {
            PolynomialProfile::Cubic => 6.0,
            PolynomialProfile::Quintic345 => 10.0 / 3f64.sqrt(),
            PolynomialProfile::Septic4567 => 84.0 / (5.0 * 5f64.sqrt()),
        }
    }

    /// Where `abs(s'')` peaks in the first half, `tau` in `[0, 1/2]`.
    pub fn peak_acceleration_tau(self) -> f64 {
        match self {
            PolynomialProfile::Cubic => 0.0,
            PolynomialProfile::Quintic345 => 0.5 - 3f64.sqrt() / 6.0,
            PolynomialProfile::Septic4567 => 0.5 - 5f64.sqrt() / 10.0,
        }
    }
}

/// A point-to-point joint motion with a polynomial profile:
/// `q = q_start + s(tau) dq`, `qd = s'(tau) dq / T`, `qdd = s''(tau) dq / T^2`,
/// `jerk = s'''(tau) dq / T^3`, `tau = t / T`, `dq = q_end - q_start`
/// (Angeles, *Fundamentals of Robotic Mechanical Systems*, ch. 6).
#[derive(Clone, Debug, PartialEq)]
pub struct PolynomialTrajectory {
    profile: PolynomialProfile,
    q_start: DVec,
    delta: DVec,
    duration: f64,
}

impl PolynomialTrajectory {
    /// From `q_start` to `q_end` (same length, finite, SI) in `duration` s.
    ///
    /// Errors: [`crate::Error::InvalidArgument`] for vectors of different
    /// lengths or a duration that is not finite and > 0;
    /// [`crate::Error::NotFinite`] for a non-finite joint value.
    ///
    /// ```
    /// use kinodyn::trajectory::{JointTrajectory, PolynomialProfile, PolynomialTrajectory, TrajectoryPoint};
    /// let tr = PolynomialTrajectory::new(PolynomialProfile::Septic4567, &[0.0, 0.0], &[0.5, 1.0], 1.0)?;
    /// let mut p = TrajectoryPoint::zeros(2);
    /// tr.eval(0.5, &mut p);
    /// assert_eq!(p.q.as_slice(), &[0.25, 0.5]);
    /// tr.eval(1.0, &mut p);
    /// assert_eq!((p.q[1], p.qd[1], p.qdd[1], p.jerk[1]), (1.0, 0.0, 0.0, 0.0));
    /// # Ok::<(), kinodyn::Error>(())
    /// ```
    pub fn new(
        profile: PolynomialProfile,
        q_start: &[f64],
        q_end: &[f64],
        duration: f64,
    ) -> Result<Self> {
        check_endpoints(q_start, q_end)?;
        check_duration(duration)?;
        Ok(PolynomialTrajectory {
            profile,
            q_start: DVec::from_column_slice(q_start),
            delta: DVec::from_iterator(
                q_start.len(),
                q_end.iter().zip(q_start).map(|(b, a)| b - a),
            ),
            duration,
        })
    }

    /// The profile.
    pub fn profile(&self) -> PolynomialProfile {
        self.profile
    }
    /// Start configuration.
    pub fn q_start(&self) -> &DVec {
        &self.q_start
    }
    /// `q_end - q_start`.
    pub fn delta(&self) -> &DVec {
        &self.delta
    }
}

impl JointTrajectory for PolynomialTrajectory {
    fn dof(&self) -> usize {
        self.q_start.len()
    }
    fn duration(&self) -> f64 {
        self.duration
    }
    fn eval(&self, t: f64, out: &mut TrajectoryPoint) {
        let tt = self.duration;
        if t < 0.0 || t > tt {
            let s = if t > tt { 1.0 } else { 0.0 };
            hold(&self.q_start, &self.delta, s, out);
            return;
        }
        let [s, ds, dds, ddds] = self.profile.eval(t / tt);
        let (v, a, j) = (ds / tt, dds / (tt * tt), ddds / (tt * tt * tt));
        scale_into(&self.q_start, &self.delta, [s, v, a, j], out);
    }
}

/// `q = q0 + f[0] d`, `qd = f[1] d`, `qdd = f[2] d`, `jerk = f[3] d`.
#[inline]
pub(crate) fn scale_into(q0: &DVec, d: &DVec, f: [f64; 4], out: &mut TrajectoryPoint) {
    for i in 0..q0.len() {
        let di = d[i];
        out.q[i] = q0[i] + f[0] * di;
        // `+ 0.0` turns the -0.0 of a zero rate on a falling joint into 0.0
        out.qd[i] = f[1] * di + 0.0;
        out.qdd[i] = f[2] * di + 0.0;
        out.jerk[i] = f[3] * di + 0.0;
    }
}

/// At rest at `q0 + s d` (`s` is 0 or 1; `s = 1` gives `q_end` as `q0 + d`).
#[inline]
pub(crate) fn hold(q0: &DVec, d: &DVec, s: f64, out: &mut TrajectoryPoint) {
    scale_into(q0, d, [s, 0.0, 0.0, 0.0], out);
}
