//! Time scaling: the shortest duration of a point-to-point profile that keeps
//! every joint within its speed and acceleration limits.
//!
//! For a profile `q = q_start + s(t/T) dq`, joint `i` peaks at
//! `|dq_i| s'_max / T` (speed) and `|dq_i| s''_max / T^2` (acceleration), so
//!
//! ```text
//! T = max_i max(|dq_i| s'_max / v_i, sqrt(|dq_i| s''_max / a_i))
//! ```
//!
//! with the exact peaks of [`PolynomialProfile::peak_velocity`] and
//! [`PolynomialProfile::peak_acceleration`]; the binding joint meets its
//! limit exactly. For the synchronised LSPB see [`super::lspb_min_duration`].
//! Source: Biagiotti & Melchiorri, *Trajectory Planning for Automatic
//! Machines and Robots*, ch. 3 (trajectory scaling in time).

use super::check_endpoints;
use super::polynomial::PolynomialProfile;
use super::trapezoid::check_limits;
use crate::error::{Error, Result};
use crate::math::DVec;
use crate::model::Model;

/// The model's joint speed limits ([`crate::Limits::velocity`], m/s or
/// rad/s), `f64::INFINITY` where a joint has none.
pub fn velocity_limits(model: &Model) -> DVec {
    DVec::from_iterator(
        model.dof(),
        model
            .joints()
            .iter()
            .map(|j| j.limits.velocity.unwrap_or(f64::INFINITY)),
    )
}

/// The shortest duration (s) of `profile` from `q_start` to `q_end` with
/// `|qd_i| <= max_velocity[i]` and `|qdd_i| <= max_acceleration[i]` (SI;
/// `f64::INFINITY` means unlimited). See the module docs for the formula.
///
/// Errors ([`Error::InvalidArgument`]): limits not > 0 or of the wrong
/// length; nothing moves, or no limit bounds a moving joint (the duration
/// would be 0).
///
/// ```
/// use kinodyn::trajectory::{polynomial_min_duration, PolynomialProfile};
/// let p = PolynomialProfile::Cubic;
/// // speed binds: 1.5 * 1 m / 1 m/s
/// let t = polynomial_min_duration(p, &[0.0], &[1.0], &[1.0], &[100.0])?;
/// assert_eq!(t, 1.5);
/// # Ok::<(), kinodyn::Error>(())
/// ```
pub fn polynomial_min_duration(
    profile: PolynomialProfile,
    q_start: &[f64],
    q_end: &[f64],
    max_velocity: &[f64],
    max_acceleration: &[f64],
) -> Result<f64> {
    check_endpoints(q_start, q_end)?;
    check_limits(q_start.len(), max_velocity, max_acceleration)?;
    let (sv, sa) = (profile.peak_velocity(), profile.peak_acceleration());
    let mut tt = 0.0_f64;
    for i in 0..q_start.len() {
        let h = (q_end[i] - q_start[i]).abs();
        tt = tt
            .max(h * sv / max_velocity[i])
            .max((h * sa / max_acceleration[i]).sqrt());
    }
    if tt == 0.0 {
        return Err(Error::InvalidArgument(
            "no duration to scale: nothing moves, or no moving joint has a velocity or acceleration limit".into(),
        ));
    }
    Ok(tt)
}
