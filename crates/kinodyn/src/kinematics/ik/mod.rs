//! Inverse kinematics: joint vectors that put the tool at a target.
//!
//! Three solvers behind one dispatcher, [`solve`]:
//! - [`scara_ik`]: the closed form of the rail-mounted SCARA (the seed
//!   report's eqs 11-14), every branch, for models whose D-H table has the
//!   SCARA's structure;
//! - [`spherical_wrist_ik`]: the closed form of Puma-class 6R arms with a
//!   spherical wrist (Pieper's decoupling), all 8 branches;
//! - [`numeric_ik`]: damped least squares / Levenberg–Marquardt for any
//!   chain (Buss, "Introduction to inverse kinematics with Jacobian
//!   transpose, pseudoinverse and damped least squares methods", 2004;
//!   Nakamura & Hanafusa, "Inverse kinematic solutions with singularity
//!   robustness for robot manipulator control", 1986; Sugihara, "Solvability-
//!   unconcerned inverse kinematics by the Levenberg–Marquardt method", 2011),
//!   with seeded restarts that collect the distinct solutions.
//!
//! A target is either a tool pose in the world ([`IkTarget::Pose`]) or the
//! model's task coordinates ([`IkTarget::Task`], e.g. the SCARA's
//! `(phi, x, y, z)`). Every solution carries its honest residual (recomputed
//! by forward kinematics) and whether it is inside the joint limits.

mod numeric;
mod scara;
mod spherical_wrist;

pub use numeric::{numeric_ik, reach_bound};
pub use scara::{scara_applies, scara_ik};
pub use spherical_wrist::{spherical_wrist_applies, spherical_wrist_ik};

use crate::data::Data;
use crate::error::{Error, Result};
use crate::math::{DVec, Vec3, wrap_angle};
use crate::model::dh::DhRow;
use crate::model::{DhConvention, JointKind, Model};
use crate::spatial::{AngleAxis, Se3};

use super::fk::{fk, task_coordinates};

/// One inverse-kinematics solution.
#[derive(Clone, Debug, PartialEq)]
pub struct IkSolution {
    /// Joint vector (the user's variables, SI), revolute angles in `(-pi, pi]`
    /// unless a joint's limits need another turn of `2 pi`.
    pub q: DVec,
    /// Name of the closed-form branch (e.g. `elbow+`), `None` for numeric solutions.
    pub branch: Option<String>,
    /// Norm of the error left at `q`, recomputed by forward kinematics: the
    /// masked pose error `[p_target - p; log(R_target R^T)]` (m, rad) for a
    /// pose target, `task(q) - target` (angles wrapped) for a task target.
    pub residual: f64,
    /// `q` is inside every joint's position limits.
    pub within_limits: bool,
    /// Solver iterations spent by the start that found this solution (0 for
    /// the closed form).
    pub iterations: usize,
    /// Which start of the numeric solver found it (0: the first, see
    /// [`IkOptions::restarts`]; 0 for the closed form).
    pub start: usize,
    /// Iterations of every start run up to and including that one: the
    /// solver's work until this solution was in hand (0 for the closed form).
    pub total_iterations: usize,
}

/// What the tool should reach.
#[derive(Clone, Debug, PartialEq)]
pub enum IkTarget {
    /// The tool pose in the world frame, `t_world_tool`.
    Pose(Se3),
    /// The model's task coordinates, in the model's task order (SI).
    Task(DVec),
}

/// Which solver [`solve`] uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum IkMethod {
    /// The closed form when the model has one (the SCARA, full pose or task
    /// target), else the numeric solver.
    #[default]
    Auto,
    /// The closed form; an error when the model has none.
    Analytic,
    /// The numeric solver, for any chain.
    Numeric,
}

/// Settings of the solvers. `IkOptions::default()` suits most uses.
#[derive(Clone, Debug, PartialEq)]
pub struct IkOptions {
    /// Residual below which a numeric solution counts as converged (default `1e-10`).
    pub tolerance: f64,
    /// Iteration cap per start of the numeric solver (default 100).
    pub max_iterations: usize,
    /// Starts after the first one (default 8): the sequence is `initial` (if
    /// given), `model.neutral_q()`, then seeded random configurations; the
    /// solver tries the first `1 + restarts` of it.
    pub restarts: usize,
    /// Seed of the random starts (ChaCha8), so results are reproducible.
    pub seed: u64,
    /// Keep the numeric iterates inside the joint limits, and make [`solve`]
    /// drop solutions outside them (default `true`).
    pub respect_limits: bool,
    /// Rows of the pose error used, in the order `vx vy vz wx wy wz` (default
    /// all). Ignored for task targets.
    pub mask: [bool; 6],
    /// Initial guess of the numeric solver.
    pub initial: Option<DVec>,
    /// Two solutions are the same when no joint differs by more than this
    /// (rad or m; angles compared modulo `2 pi`; default `1e-6`).
    pub distinct_tolerance: f64,
    /// Stop the numeric solver's restarts once this many distinct converged
    /// solutions (inside the limits, when they are respected) are found;
    /// `None` (the default) runs every start to collect the distinct solutions.
    pub max_solutions: Option<usize>,
    /// Rest posture of the null-space objective (redundant chains: more
    /// joints than error rows): once a start has converged, the numeric
    /// solver moves within the Jacobian's null space toward it, keeping the
    /// pose (Siciliano et al. 2009, sec. 3.5). `None` (default): no secondary
    /// objective. Ignored when the chain has no redundancy.
    pub rest: Option<DVec>,
    /// Fraction of the (null-space projected) distance to `rest` moved per
    /// null-space step, in `(0, 1]` (default `1`: the whole projected
    /// distance, which a curved self-motion then shortens by halving).
    pub rest_gain: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        IkOptions {
            tolerance: 1e-10,
            max_iterations: 100,
            restarts: 8,
            seed: 0,
            respect_limits: true,
            mask: [true; 6],
            initial: None,
            distinct_tolerance: 1e-6,
            max_solutions: None,
            rest: None,
            rest_gain: 1.0,
        }
    }
}

/// Inverse kinematics of `target` with `method`: the solutions sorted by
/// residual, or by distance to `options.rest` when one is given (all
/// closed-form branches, or the distinct numeric ones).
///
/// `Auto` uses a closed form when one applies: [`scara_ik`] (task target or
/// full pose) for the SCARA's structure, [`spherical_wrist_ik`] (full pose)
/// for a Puma-class arm; otherwise, and for masked poses, [`numeric_ik`].
///
/// With `options.respect_limits`, solutions outside the joint limits are
/// dropped, and [`Error::NoSolutionWithinLimits`] (naming which solution
/// breaks which limit) is returned when none is left. Other errors:
/// [`Error::OutOfReach`] / [`Error::UnreachableOrientation`] from the closed
/// form, [`Error::IkNotConverged`] from the numeric solver,
/// [`Error::Unsupported`] when `Analytic` is asked of a model without a
/// closed form, [`Error::InvalidArgument`] for malformed targets or options.
///
/// ```
/// use kinodyn::kinematics::ik::{solve, IkMethod, IkOptions, IkTarget};
/// use kinodyn::{Data, kinematics::fk};
/// let model = kinodyn::library::scara();
/// let mut data = Data::new(&model);
/// let target = *fk(&model, &mut data, &[0.6, 0.9, -1.2, 0.05]);
/// for method in [IkMethod::Auto, IkMethod::Numeric] {
///     let sols = solve(&model, &IkTarget::Pose(target), method, &IkOptions::default())?;
///     for s in &sols {
///         assert!(s.residual < 1e-10 && s.within_limits);
///         assert!(fk(&model, &mut data, s.q.as_slice()).max_abs_diff(&target) < 1e-9);
///     }
/// }
/// # Ok::<(), kinodyn::Error>(())
/// ```
pub fn solve(
    model: &Model,
    target: &IkTarget,
    method: IkMethod,
    options: &IkOptions,
) -> Result<Vec<IkSolution>> {
    check_target(model, target)?;
    check_options(model, options)?;
    let closed_form = closed_form_for(model);
    let analytic = match method {
        IkMethod::Analytic => true,
        IkMethod::Numeric => false,
        IkMethod::Auto => closed_form.is_some_and(|c| analytic_target_ok(c, target, options)),
    };
    let mut solutions = match (analytic, closed_form) {
        (false, _) => numeric_ik(model, target, options)?,
        (true, Some(ClosedForm::Scara)) => scara::scara_solve(model, target, options)?,
        (true, Some(ClosedForm::SphericalWrist)) => match target {
            IkTarget::Pose(t) if options.mask.iter().all(|m| *m) => spherical_wrist_ik(model, t)?,
            _ => {
                return Err(Error::Unsupported(format!(
                    "the closed-form spherical-wrist solver of model `{}` takes a full pose target (no task \
                     target, no mask); the numeric solver (`--solver numeric`) takes any",
                    model.name()
                )));
            }
        },
        (true, None) => {
            // Say why neither closed form applies.
            let why_scara = scara_applies(model)
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default();
            let why_wrist = spherical_wrist_applies(model)
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default();
            return Err(Error::Unsupported(format!("{why_scara}; {why_wrist}")));
        }
    };
    if options.respect_limits {
        let broken: Vec<String> = solutions
            .iter()
            .filter(|s| !s.within_limits)
            .map(|s| limit_report(model, s))
            .collect();
        solutions.retain(|s| s.within_limits);
        if solutions.is_empty() {
            return Err(Error::NoSolutionWithinLimits {
                msg: broken.join("; "),
            });
        }
    }
    sort_solutions(model, &mut solutions, options);
    Ok(solutions)
}

/// Tolerance of the closed forms' structural checks on D-H constants (rad or m).
const STRUCT_TOL: f64 = 1e-12;

/// `|a - b| <= STRUCT_TOL`.
fn near(a: f64, b: f64) -> bool {
    (a - b).abs() <= STRUCT_TOL
}

/// The rows of `model`'s D-H table when it is in the standard convention
/// with `joints` rows (what a closed form is written for), else why not, as
/// the solver's `unsupported` error; `count` completes "it has N joints, ...".
fn standard_dh_rows<'m>(
    model: &'m Model,
    joints: usize,
    count: &str,
    unsupported: fn(&Model, &str) -> Error,
) -> Result<&'m [DhRow]> {
    let dh = model
        .dh_table()
        .ok_or_else(|| unsupported(model, "it was not built from a D-H table"))?;
    if dh.convention != DhConvention::Standard {
        return Err(unsupported(
            model,
            "its D-H table is in the modified convention (the closed form is written for standard D-H)",
        ));
    }
    if dh.rows.len() != joints {
        return Err(unsupported(
            model,
            &format!("it has {} joints, {count}", dh.rows.len()),
        ));
    }
    Ok(&dh.rows)
}

/// Sorts by residual, or, with a rest posture, by the distance to it
/// (revolute differences wrapped), nearest first.
pub(crate) fn sort_solutions(model: &Model, solutions: &mut [IkSolution], options: &IkOptions) {
    match &options.rest {
        Some(rest) => {
            let key = |s: &IkSolution| rest_distance(model, &s.q, rest);
            solutions.sort_by(|a, b| key(a).total_cmp(&key(b)));
        }
        None => solutions.sort_by(|a, b| a.residual.total_cmp(&b.residual)),
    }
}

/// `|q - rest|`, revolute differences wrapped to `(-pi, pi]`.
pub(crate) fn rest_distance(model: &Model, q: &DVec, rest: &DVec) -> f64 {
    model
        .joints()
        .iter()
        .zip(q.iter().zip(rest.iter()))
        .map(|(j, (a, b))| match j.kind {
            JointKind::Prismatic => a - b,
            _ => wrap_angle(a - b),
        })
        .map(|d| d * d)
        .sum::<f64>()
        .sqrt()
}

/// The closed forms kinodyn has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum ClosedForm {
    Scara,
    SphericalWrist,
}

/// The closed form that applies to `model`, if any.
fn closed_form_for(model: &Model) -> Option<ClosedForm> {
    if scara_applies(model).is_ok() {
        Some(ClosedForm::Scara)
    } else if spherical_wrist_applies(model).is_ok() {
        Some(ClosedForm::SphericalWrist)
    } else {
        None
    }
}

/// The closed forms need all six pose rows; the SCARA's also takes a task
/// target, the spherical wrist's only a pose.
fn analytic_target_ok(closed: ClosedForm, target: &IkTarget, options: &IkOptions) -> bool {
    let full = options.mask.iter().all(|m| *m);
    match (closed, target) {
        (ClosedForm::Scara, IkTarget::Task(_)) => true,
        (ClosedForm::SphericalWrist, IkTarget::Task(_)) => false,
        (_, IkTarget::Pose(_)) => full,
    }
}

/// Sizes and finiteness of a target.
pub(crate) fn check_target(model: &Model, target: &IkTarget) -> Result<()> {
    match target {
        IkTarget::Pose(t) => {
            if !t
                .translation
                .iter()
                .chain(t.rotation.iter())
                .all(|v| v.is_finite())
            {
                return Err(Error::InvalidArgument(
                    "IK target pose has a non-finite entry".into(),
                ));
            }
            let err = (t.rotation.transpose() * t.rotation - crate::math::Mat3::identity())
                .abs()
                .max();
            if err > 1e-6 || t.rotation.determinant() <= 0.0 {
                return Err(Error::InvalidArgument(format!(
                    "IK target rotation is not a proper rotation (|R^T R - I| = {err:.2e})"
                )));
            }
        }
        IkTarget::Task(x) => {
            let task = model.task_space().ok_or_else(|| {
                Error::Unsupported(format!(
                    "model `{}` declares no task space; give the target as a tool pose",
                    model.name()
                ))
            })?;
            if x.len() != task.len() {
                let names: Vec<&str> = task.coords.iter().map(|e| e.name.as_str()).collect();
                return Err(Error::InvalidArgument(format!(
                    "expected {} task coordinates ({}), got {}",
                    task.len(),
                    names.join(", "),
                    x.len()
                )));
            }
            if let Some((k, v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(Error::NotFinite {
                    what: format!("task coordinate `{}`", task.coords[k].name),
                    value: *v,
                });
            }
        }
    }
    Ok(())
}

/// Option sanity.
pub(crate) fn check_options(model: &Model, options: &IkOptions) -> Result<()> {
    if !(options.tolerance.is_finite() && options.tolerance > 0.0) {
        return Err(Error::InvalidArgument(format!(
            "IK tolerance must be > 0, got {}",
            options.tolerance
        )));
    }
    if !(options.distinct_tolerance.is_finite() && options.distinct_tolerance >= 0.0) {
        return Err(Error::InvalidArgument(format!(
            "IK distinct_tolerance must be >= 0, got {}",
            options.distinct_tolerance
        )));
    }
    if !options.mask.iter().any(|m| *m) {
        return Err(Error::InvalidArgument(
            "IK mask selects no rows of the pose error".into(),
        ));
    }
    if let Some(q0) = &options.initial {
        model.check_q(q0.as_slice())?;
    }
    if let Some(rest) = &options.rest {
        model.check_q(rest.as_slice())?;
    }
    if !(options.rest_gain > 0.0 && options.rest_gain <= 1.0) {
        return Err(Error::InvalidArgument(format!(
            "IK rest_gain must be in (0, 1], got {}",
            options.rest_gain
        )));
    }
    Ok(())
}

/// `q` inside every joint's position limits.
pub(crate) fn within_limits(model: &Model, q: &[f64]) -> bool {
    model.joints().iter().zip(q).all(|(j, v)| {
        j.limits
            .position
            .is_none_or(|(lo, hi)| *v >= lo && *v <= hi)
    })
}

/// Wraps revolute angles to `(-pi, pi]`; a limited joint whose wrapped
/// angle is outside its limits gets the turn `+-2 pi` that fits, if one does.
/// An angle already in `(-pi, pi]` is kept bit for bit, and so is one inside
/// its limits whose wrapped value would leave them by round-off (a joint
/// exactly on its bound stays there).
pub(crate) fn normalize_q(model: &Model, q: &mut DVec) {
    use std::f64::consts::{PI, TAU};
    for (j, v) in model.joints().iter().zip(q.iter_mut()) {
        if j.kind != JointKind::Revolute {
            continue;
        }
        let w = if *v > -PI && *v <= PI {
            *v
        } else {
            wrap_angle(*v)
        };
        *v = match j.limits.position {
            Some((lo, hi)) if !(lo..=hi).contains(&w) => {
                [*v, w + TAU, w - TAU, w + 2.0 * TAU, w - 2.0 * TAU]
                    .into_iter()
                    .find(|c| (lo..=hi).contains(c))
                    .unwrap_or(w)
            }
            _ => w,
        };
    }
}

/// The largest joint difference of two joint vectors, angles modulo `2 pi`.
pub(crate) fn joint_distance(model: &Model, a: &DVec, b: &DVec) -> f64 {
    model
        .joints()
        .iter()
        .zip(a.iter().zip(b.iter()))
        .map(|(j, (x, y))| match j.kind {
            JointKind::Prismatic => (x - y).abs(),
            _ => wrap_angle(x - y).abs(),
        })
        .fold(0.0, f64::max)
}

/// The full pose error `[p_target - p; log(R_target R^T)]` (rows `vx .. wz`)
/// of the tool pose `t` against `target`.
pub(crate) fn pose_error(target: &Se3, t: &Se3) -> [f64; 6] {
    let dp: Vec3 = target.translation - t.translation;
    let dw =
        AngleAxis::from_rotation(&(target.rotation * t.rotation.transpose())).rotation_vector();
    [dp.x, dp.y, dp.z, dw.x, dw.y, dw.z]
}

/// Norm of the target error at `q` (masked pose error, or wrapped task error). Runs FK.
pub(crate) fn residual_at(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    target: &IkTarget,
    mask: &[bool; 6],
) -> Result<f64> {
    match target {
        IkTarget::Pose(t_target) => {
            let t = *fk(model, data, q);
            let e = pose_error(t_target, &t);
            Ok(e.iter()
                .zip(mask)
                .filter(|(_, m)| **m)
                .map(|(v, _)| v * v)
                .sum::<f64>()
                .sqrt())
        }
        IkTarget::Task(x) => {
            let task = task_coordinates(model, data, q)?;
            Ok(task_error_norm(model, task, x))
        }
    }
}

/// `|task - target|` with angle coordinates wrapped to `(-pi, pi]`.
pub(crate) fn task_error_norm(model: &Model, task: &DVec, target: &DVec) -> f64 {
    let Some(space) = model.task_space() else {
        return f64::INFINITY;
    };
    (0..task.len())
        .map(|k| {
            let d = target[k] - task[k];
            if space.is_angle(k) { wrap_angle(d) } else { d }
        })
        .map(|d| d * d)
        .sum::<f64>()
        .sqrt()
}

/// "branch elbow+: joint 2 (theta2) = 3.2 outside [-1, 1]" for each broken limit of `s`.
fn limit_report(model: &Model, s: &IkSolution) -> String {
    let who = match &s.branch {
        Some(b) => format!("branch {b}"),
        None => "solution".to_string(),
    };
    let broken: Vec<String> = model
        .joints()
        .iter()
        .zip(s.q.iter())
        .enumerate()
        .filter_map(|(i, (j, v))| {
            let (lo, hi) = j.limits.position?;
            (*v < lo || *v > hi).then(|| {
                format!(
                    "joint {} ({}) = {:.6} {} is outside [{lo}, {hi}]",
                    i + 1,
                    j.name,
                    v,
                    j.kind.si_unit()
                )
            })
        })
        .collect();
    format!("{who}: {}", broken.join(", "))
}
