//! One call from a description of a motion to its samples: what `kinodyn
//! traj` (and the case study) asks for.

use super::JointTrajectory;
use super::cartesian::cartesian_line;
use super::polynomial::{PolynomialProfile, PolynomialTrajectory};
use super::sampled::{SampledTrajectory, sample};
use super::time_scaling::{polynomial_min_duration, velocity_limits};
use super::trapezoid::LspbTrajectory;
use super::via::ViaPointPath;
use crate::error::{Error, Result};
use crate::kinematics::ik::IkOptions;
use crate::math::DVec;
use crate::model::Model;

/// The time law of a point-to-point motion.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProfileKind {
    /// A polynomial `s(tau)` ([`PolynomialProfile`]).
    Polynomial(PolynomialProfile),
    /// Synchronised trapezoidal velocity ([`LspbTrajectory`]).
    Lspb,
}

impl ProfileKind {
    /// `cubic`, `345`, `4567` or `lspb`.
    pub fn name(self) -> &'static str {
        match self {
            ProfileKind::Polynomial(p) => p.name(),
            ProfileKind::Lspb => "lspb",
        }
    }
}

/// How long the motion takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DurationSpec {
    /// This many seconds (finite, > 0).
    Fixed(f64),
    /// The shortest duration within the limits ([`polynomial_min_duration`],
    /// [`super::lspb_min_duration`]).
    Shortest,
}

/// A motion to plan with [`plan`]. Joint values are SI.
#[derive(Clone, Debug, PartialEq)]
pub struct TrajectorySpec {
    /// Start configuration.
    pub q_start: DVec,
    /// End configuration.
    pub q_end: DVec,
    /// Via points between start and end (joint space; may be empty). With via
    /// points the path is a [`ViaPointPath`] of equal-duration cubic segments,
    /// and `profile` must be the cubic.
    pub via: Vec<DVec>,
    /// The time law.
    pub profile: ProfileKind,
    /// Duration.
    pub duration: DurationSpec,
    /// Joint speed limits (m/s, rad/s; `f64::INFINITY` = none); `None`: the
    /// model's [`crate::Limits::velocity`].
    pub max_velocity: Option<DVec>,
    /// Joint acceleration limits (m/s^2, rad/s^2; `f64::INFINITY` = none);
    /// `None`: unlimited.
    pub max_acceleration: Option<DVec>,
    /// Move the tool along a straight line ([`cartesian_line`]) instead of
    /// interpolating the joints (polynomial profiles, fixed duration, no via points).
    pub cartesian: bool,
    /// Number of samples, >= 2.
    pub samples: usize,
    /// Inverse-kinematics options of the Cartesian path.
    pub ik: IkOptions,
}

impl TrajectorySpec {
    /// A joint-space motion from `q_start` to `q_end` with `profile` in
    /// `duration` s and `samples` samples; no via points, the model's limits.
    pub fn new(
        q_start: DVec,
        q_end: DVec,
        profile: ProfileKind,
        duration: f64,
        samples: usize,
    ) -> Self {
        TrajectorySpec {
            q_start,
            q_end,
            via: Vec::new(),
            profile,
            duration: DurationSpec::Fixed(duration),
            max_velocity: None,
            max_acceleration: None,
            cartesian: false,
            samples,
            ik: IkOptions::default(),
        }
    }
}

/// Plans and samples the motion `spec` describes for `model`: a polynomial,
/// LSPB, via-point or Cartesian trajectory, sampled at `spec.samples` times
/// `t_k = k T / (N - 1)`.
///
/// Errors: [`Error::InvalidArgument`] for combinations that do not apply
/// (via points with a non-cubic profile or a shortest duration; a Cartesian
/// LSPB, via points or shortest duration; LSPB without acceleration limits;
/// no limits for a shortest duration), limits that cannot reach within a
/// fixed duration, `samples < 2`, a duration not > 0; the errors of
/// [`Model::check_q`] and [`cartesian_line`].
///
/// ```
/// use kinodyn::trajectory::{plan, ProfileKind, PolynomialProfile, TrajectorySpec};
/// use kinodyn::math::DVec;
/// let m = kinodyn::library::scara();
/// let spec = TrajectorySpec::new(
///     DVec::zeros(4),
///     DVec::from_column_slice(&[0.5, std::f64::consts::FRAC_PI_3, -std::f64::consts::FRAC_PI_6, -0.05]),
///     ProfileKind::Polynomial(PolynomialProfile::Septic4567),
///     1.0,
///     100001,
/// );
/// let tr = plan(&m, &spec)?;
/// assert_eq!((tr.len(), tr.times()[1]), (100001, 1e-5));
/// # Ok::<(), kinodyn::Error>(())
/// ```
pub fn plan(model: &Model, spec: &TrajectorySpec) -> Result<SampledTrajectory> {
    let n = model.dof();
    model.check_q(spec.q_start.as_slice())?;
    model.check_q(spec.q_end.as_slice())?;
    for v in &spec.via {
        model.check_q(v.as_slice())?;
    }
    let vmax = match &spec.max_velocity {
        Some(v) => {
            model.check_len(v.len())?;
            v.clone()
        }
        None => velocity_limits(model),
    };
    let amax = match &spec.max_acceleration {
        Some(a) => {
            model.check_len(a.len())?;
            a.clone()
        }
        None => DVec::from_element(n, f64::INFINITY),
    };
    let (a, b) = (spec.q_start.as_slice(), spec.q_end.as_slice());
    if spec.cartesian {
        let ProfileKind::Polynomial(p) = spec.profile else {
            return Err(Error::InvalidArgument(
                "a Cartesian path takes a polynomial profile (4567, 345, cubic), not LSPB".into(),
            ));
        };
        if !spec.via.is_empty() {
            return Err(Error::InvalidArgument(
                "a Cartesian path runs straight from start to end; it takes no via points".into(),
            ));
        }
        let DurationSpec::Fixed(tt) = spec.duration else {
            return Err(Error::InvalidArgument(
                "a Cartesian path needs a fixed duration (joint limits do not bound its time in closed form)".into(),
            ));
        };
        return cartesian_line(model, a, b, p, tt, spec.samples, &spec.ik);
    }
    if !spec.via.is_empty() {
        if spec.profile != ProfileKind::Polynomial(PolynomialProfile::Cubic) {
            return Err(Error::InvalidArgument(format!(
                "via-point paths use cubic segments with heuristic via velocities; the {} profile does not apply",
                spec.profile.name()
            )));
        }
        let DurationSpec::Fixed(tt) = spec.duration else {
            return Err(Error::InvalidArgument(
                "a via-point path needs a fixed duration (split equally over its segments)".into(),
            ));
        };
        super::check_duration(tt)?;
        let mut points: Vec<&[f64]> = vec![a];
        points.extend(spec.via.iter().map(|v| v.as_slice()));
        points.push(b);
        let m = points.len() - 1;
        let path = ViaPointPath::new(&points, &vec![tt / m as f64; m])?;
        return sample(&path, spec.samples);
    }
    let traj: Box<dyn JointTrajectory> = match (spec.profile, spec.duration) {
        (ProfileKind::Polynomial(p), DurationSpec::Fixed(tt)) => {
            Box::new(PolynomialTrajectory::new(p, a, b, tt)?)
        }
        (ProfileKind::Polynomial(p), DurationSpec::Shortest) => {
            let tt = polynomial_min_duration(p, a, b, vmax.as_slice(), amax.as_slice())?;
            Box::new(PolynomialTrajectory::new(p, a, b, tt)?)
        }
        (ProfileKind::Lspb, DurationSpec::Fixed(tt)) => Box::new(LspbTrajectory::new(
            a,
            b,
            tt,
            vmax.as_slice(),
            amax.as_slice(),
        )?),
        (ProfileKind::Lspb, DurationSpec::Shortest) => Box::new(LspbTrajectory::fastest(
            a,
            b,
            vmax.as_slice(),
            amax.as_slice(),
        )?),
    };
    sample(traj.as_ref(), spec.samples)
}
