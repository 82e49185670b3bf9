//! Numeric inverse kinematics for any chain: Levenberg–Marquardt (damped
//! least squares) with adaptive damping and seeded restarts.
//!
//! # Method
//! At each iterate `q` with error `e(q)` (`m` rows) and Jacobian `J = de/dq`
//! (with a minus sign: `e(q + dq) ~ e - J dq`), the step is the damped
//! least-squares solution (Nakamura & Hanafusa 1986; Buss 2004, sec. 5)
//!
//! ```text
//! dq = (J^T J + lambda I)^-1 J^T e = sum_i  sigma_i / (sigma_i^2 + lambda)  v_i u_i^T e
//! ```
//!
//! computed from the SVD of `J`, with `lambda = mu |e|^2` (Sugihara 2011's
//! error-scaled damping). A step is accepted if it lowers `|e|`; `mu` then
//! follows Nielsen's rule from the gain ratio `rho` (actual over predicted
//! decrease of `|e|^2`): `mu *= max(1/3, 1 - (2 rho - 1)^3)`; a rejected
//! step multiplies `mu` by `nu` and doubles `nu` (Madsen, Nielsen &
//! Tingleff 2004, sec. 3.2). As `|e| -> 0` the damping vanishes, so the
//! method ends as Gauss–Newton with quadratic convergence.
//!
//! # Joint limits
//! With limits respected, a step that would carry a joint out of its limits
//! is recomputed with that joint moved to its bound and frozen (its column
//! removed, its move taken out of the error), until no free joint leaves its
//! limits (the clamping loop of Baerlocher & Boulic 2004). A revolute angle
//! that leaves its limits but fits them after a turn of `2 pi` is turned
//! instead (the same pose; the UR5's +-360 deg, the Puma's +-266 deg wrist).
//!
//! # Stopping rules (per start)
//! - converged: `|e| < tolerance`, then a polish of Gauss–Newton steps while
//!   each at least halves `|e|` (one at a regular root, more at a singular
//!   one, where convergence is only linear);
//! - stuck: `mu > 1e12` after rejections (a local minimum, often with joints
//!   on their limits), or less than 10 % gained over 10 iterations;
//! - `max_iterations` trials (accepted or rejected).
//!
//! A failed start costs little, so the restarts (`initial`, the mid-range
//! posture, then seeded random postures inside the limits) are what finds the
//! hard targets: poses whose only solutions inside the limits are reached
//! from few starts.
//!
//! # Null-space objective
//! With [`IkOptions::rest`](super::IkOptions::rest) on a redundant chain (more
//! joints than error rows), a converged start continues with
//! `dq = J# e + (I - J# J) k (q_rest - q)` (`J#` the damped pseudo-inverse,
//! Siciliano et al. 2009, sec. 3.5), which slides along the self-motion
//! toward the rest posture while holding the pose, until the null-space move
//! is below 1e-8 (each move followed by Gauss–Newton corrections of the
//! pose); then a polish. The result is kept only if it is converged
//! and closer to the rest posture than where the phase began.
//!
//! # Errors and Jacobians
//! - pose target: `e = [p_target - p; log(R_target R^T)]` (rotation vector,
//!   through [`AngleAxis`](crate::spatial::AngleAxis), robust at `pi`), rows
//!   `vx .. wz` selected by the mask; `J` = the tool Jacobian in world axes;
//! - task target: `e = target - task(q)` (angles wrapped), `J` = the task Jacobian.
//!
//! # Symbols
//! `e` error, `j` Jacobian (masked rows), `mu` damping scale, `lambda` damping.

use super::{
    IkOptions, IkSolution, IkTarget, check_options, check_target, joint_distance, normalize_q,
    pose_error, residual_at, sort_solutions, within_limits,
};
use crate::data::Data;
use crate::error::{Error, Result};
use crate::kinematics::ReferenceFrame;
use crate::kinematics::fk::{fk, task_coordinates};
use crate::kinematics::jacobian::{task_jacobian, tool_jacobian};
use crate::math::{DMat, DVec, wrap_angle};
use crate::model::{JointKind, Model};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{PI, TAU};

/// Initial damping scale (Sugihara's `lambda = |e|^2 / 2`).
const MU_START: f64 = 0.5;
/// Floor and ceiling of the damping scale; above the ceiling a start is stuck.
const MU_MIN: f64 = 1e-9;
const MU_MAX: f64 = 1e12;
/// After convergence, polishing continues while a step cuts the error at least this much.
const POLISH_RATIO: f64 = 0.5;
/// Singular values below this fraction of the largest are treated as zero.
const RCOND: f64 = 1e-12;
/// A start that gains less than this factor over `STALL_WINDOW` iterations is abandoned.
const STALL_RATIO: f64 = 0.9;
const STALL_WINDOW: usize = 10;
/// The null-space phase ends when its move is below this (rad or m, largest joint).
const NULL_STEP_TOL: f64 = 1e-8;
/// The null-space phase gives up when its step had to shrink below this fraction.
const NULL_MIN_SCALE: f64 = 1e-6;
/// Gauss–Newton corrections of the pose after each null-space move, at most.
const NULL_CORRECTIONS: usize = 5;
/// Damping of the null-space phase's pseudo-inverse, relative to `sigma_max`.
const NULL_DAMPING: f64 = 1e-3;

/// The farthest the tool point can be from the first joint's origin, and
/// that origin (world frame): by the triangle inequality at most the sum of
/// the lengths of the fixed placements along the tool's chain, each
/// prismatic joint's largest travel and the tool offset. `None` when a
/// prismatic joint on the chain has no position limits, and for models
/// with other joint types.
pub fn reach_bound(model: &Model) -> Option<(f64, crate::math::Vec3)> {
    if model.uses_general_algorithms() {
        return None;
    }
    let mut chain = Vec::new();
    let mut j = Some(model.tool_link());
    while let Some(i) = j {
        chain.push(i);
        j = model.kin[i].parent;
    }
    let root = *chain.last()?;
    let mut reach = model.kin_tool.t.translation.norm();
    for &i in &chain {
        let k = &model.kin[i];
        if i != root {
            reach += k.t_pj.t.translation.norm();
        }
        if !k.revolute {
            let (lo, hi) = model.joints()[i].limits.position?;
            let theta = |q: f64| (k.sign * q + k.offset).abs();
            reach += theta(lo).max(theta(hi));
        }
    }
    Some((reach, model.kin[root].t_pj.t.translation))
}

/// [`Error::OutOfReach`] when the target's position (its masked
/// components) is farther from the first joint's origin than
/// [`reach_bound`]: no start could converge, so none is tried.
fn check_reach(model: &Model, target: &IkTarget, options: &IkOptions) -> Result<()> {
    let (IkTarget::Pose(t), Some((reach, origin))) = (target, reach_bound(model)) else {
        return Ok(());
    };
    let d = t.translation - origin;
    let masked: f64 = (0..3)
        .filter(|&k| options.mask[k])
        .map(|k| d[k] * d[k])
        .sum::<f64>()
        .sqrt();
    // by more than a micrometre (the message's resolution): a target just
    // past a stretched arm is left to the solver, which reports it
    if masked - reach > 1e-6 {
        return Err(Error::OutOfReach {
            distance: masked - reach,
            msg: format!(
                "the target position is {masked:.6} m from the first joint's origin, and the chain reaches at most {reach:.6} m (the sum of its link lengths and travels)"
            ),
        });
    }
    Ok(())
}

/// Numeric IK of `target` by Levenberg–Marquardt (module docs; Sugihara 2011)
/// from the starts `options.initial` (if given), `model.neutral_q()`, then
/// seeded random configurations (inside the limits, or angles in
/// `(-pi, pi)` and lengths in `(-1, 1)` m where unlimited), `1 +
/// options.restarts` starts in all. Returns the distinct converged solutions
/// (residual below `options.tolerance`; angles compared modulo `2 pi`),
/// sorted by residual (by distance to `options.rest` when given), revolute
/// angles wrapped to `(-pi, pi]`; with `options.max_solutions`, the starts
/// stop once that many are found. One [`Data`]
/// per call; cost O(starts x iterations x n^3).
///
/// Errors: [`Error::OutOfReach`] when the target's position is beyond
/// [`reach_bound`] by more than 1 um (no start is tried);
/// [`Error::IkNotConverged`] with the best residual and configuration when
/// no start converges; [`Error::InvalidArgument`],
/// [`Error::Unsupported`] (task target on a model without a task space) for
/// malformed input.
pub fn numeric_ik(
    model: &Model,
    target: &IkTarget,
    options: &IkOptions,
) -> Result<Vec<IkSolution>> {
    check_target(model, target)?;
    check_options(model, options)?;
    check_reach(model, target, options)?;
    let n = model.dof();
    let rows: Vec<usize> = match target {
        IkTarget::Pose(_) => (0..6).filter(|r| options.mask[*r]).collect(),
        IkTarget::Task(x) => (0..x.len()).collect(),
    };
    let mut solver = Solver {
        model,
        target,
        options,
        rows,
        data: Data::new(model),
        e: DVec::zeros(0),
        j: DMat::zeros(0, n),
    };
    solver.e = DVec::zeros(solver.rows.len());
    solver.j = DMat::zeros(solver.rows.len(), n);

    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    let starts = 1 + options.restarts;
    let mut found: Vec<IkSolution> = Vec::new();
    let mut best: Option<(f64, DVec)> = None;
    let mut fixed = options
        .initial
        .iter()
        .cloned()
        .chain(std::iter::once(model.neutral_q()));
    let mut total_iterations = 0;
    for start in 0..starts {
        let seed = fixed.next().unwrap_or_else(|| random_q(model, &mut rng));
        let (mut q, residual, iterations) = solver.run(seed)?;
        total_iterations += iterations;
        normalize_q(model, &mut q);
        if residual < options.tolerance {
            // Recompute honestly after wrapping (a turn of 2 pi changes nothing but round-off).
            let residual =
                residual_at(model, &mut solver.data, q.as_slice(), target, &options.mask)?;
            let sol = IkSolution {
                within_limits: within_limits(model, q.as_slice()),
                q,
                branch: None,
                residual,
                iterations,
                start,
                total_iterations,
            };
            match found
                .iter_mut()
                .find(|s| joint_distance(model, &s.q, &sol.q) <= options.distinct_tolerance)
            {
                Some(s) if s.residual <= sol.residual => {}
                Some(s) => *s = sol,
                None => found.push(sol),
            }
            if let Some(k) = options.max_solutions {
                let usable = found
                    .iter()
                    .filter(|s| s.within_limits || !options.respect_limits)
                    .count();
                if usable >= k {
                    break;
                }
            }
        } else if best.as_ref().is_none_or(|(r, _)| residual < *r) {
            best = Some((residual, q));
        }
    }
    if found.is_empty() {
        let (residual, best_q) = best.unwrap_or((f64::INFINITY, model.neutral_q()));
        return Err(Error::IkNotConverged {
            residual,
            tolerance: options.tolerance,
            best_q: best_q.iter().copied().collect(),
            restarts: starts,
        });
    }
    sort_solutions(model, &mut found, options);
    Ok(found)
}

/// A random start: inside the limits where there are some, else angles in
/// `(-pi, pi)` and lengths in `(-1, 1)` m.
fn random_q(model: &Model, rng: &mut ChaCha8Rng) -> DVec {
    DVec::from_iterator(
        model.dof(),
        model
            .joints()
            .iter()
            .map(|j| match (j.limits.position, j.kind) {
                (Some((lo, hi)), _) if hi > lo => rng.random_range(lo..hi),
                (Some((lo, _)), _) => lo,
                (None, JointKind::Prismatic) => rng.random_range(-1.0..1.0),
                (None, _) => rng.random_range(-PI..PI),
            }),
    )
}

/// The solver's state for one call: the buffers reused by every start.
struct Solver<'a> {
    model: &'a Model,
    target: &'a IkTarget,
    options: &'a IkOptions,
    /// Rows of the error used (mask for a pose, all for a task target).
    rows: Vec<usize>,
    data: Data,
    /// Error at the current iterate (masked).
    e: DVec,
    /// Jacobian of the error at the current iterate (masked rows), `e(q + dq) ~ e - j dq`.
    j: DMat,
}

impl Solver<'_> {
    /// The joint's limits when they are respected.
    fn limits(&self, i: usize) -> Option<(f64, f64)> {
        if self.options.respect_limits {
            self.model.joints()[i].limits.position
        } else {
            None
        }
    }

    /// `v` for joint `i` if it is inside the limits, else the same angle
    /// turned by a multiple of `2 pi` that is (revolute joints), else `None`.
    fn fit(&self, i: usize, v: f64) -> Option<f64> {
        let Some((lo, hi)) = self.limits(i) else {
            return Some(v);
        };
        if (lo..=hi).contains(&v) {
            return Some(v);
        }
        if self.model.joints()[i].kind != JointKind::Revolute {
            return None;
        }
        // The turn that brings v just above lo; inside when the range allows.
        let turned = v + ((lo - v) / TAU).ceil() * TAU;
        (turned <= hi).then_some(turned)
    }

    /// Brings `q` into the joint limits when they are respected: a revolute
    /// angle outside its limits is first turned by `2 pi` if that fits
    /// (the same pose), else clamped.
    fn project(&self, q: &mut DVec) {
        for i in 0..q.len() {
            if let Some((lo, hi)) = self.limits(i) {
                q[i] = self.fit(i, q[i]).unwrap_or(q[i].clamp(lo, hi));
            }
        }
    }

    /// The step `dq` of `compute(j_free, e_free, free)` with the joint limits
    /// enforced by clamping (Baerlocher & Boulic 2004, "An inverse kinematics
    /// architecture enforcing an arbitrary number of strict priority levels",
    /// sec. 4): a joint that the step would carry out of its limits (and not
    /// into them by a turn of `2 pi`) is moved to its bound and frozen, its
    /// column removed from the Jacobian and its move taken out of the error
    /// (`e - J_c dq_c`), and the step is recomputed for the other joints; at
    /// most `n` rounds. `compute` sees the Jacobian with the frozen columns
    /// zeroed and the free-joint mask, and must leave frozen joints at 0.
    fn clamped_step(
        &self,
        q: &DVec,
        e: &DVec,
        mut compute: impl FnMut(&DMat, &DVec, &[bool]) -> Option<DVec>,
    ) -> Option<DVec> {
        let n = q.len();
        let mut free = vec![true; n];
        let mut fixed = DVec::zeros(n);
        let mut j_free = self.j.clone();
        let mut e_free = e.clone();
        for _ in 0..=n {
            let mut dq = compute(&j_free, &e_free, &free)?;
            let mut clamped = false;
            for i in 0..n {
                if !free[i] {
                    dq[i] = fixed[i];
                    continue;
                }
                let Some((lo, hi)) = self.limits(i) else {
                    continue;
                };
                let v = q[i] + dq[i];
                if self.fit(i, v).is_none() {
                    free[i] = false;
                    fixed[i] = v.clamp(lo, hi) - q[i];
                    clamped = true;
                }
            }
            if !clamped {
                return Some(dq);
            }
            // Rebuild the reduced problem from the frozen joints' moves.
            j_free.copy_from(&self.j);
            e_free.copy_from(e);
            for i in (0..n).filter(|i| !free[*i]) {
                e_free.axpy(-fixed[i], &self.j.column(i), 1.0);
                j_free.column_mut(i).fill(0.0);
            }
            if !free.iter().any(|f| *f) {
                return Some(fixed);
            }
        }
        Some(fixed)
    }

    /// Writes the masked error at `q` into `out`, returns its norm.
    fn error(&mut self, q: &DVec, out: &mut DVec) -> Result<f64> {
        match self.target {
            IkTarget::Pose(t_target) => {
                let t = *fk(self.model, &mut self.data, q.as_slice());
                let full = pose_error(t_target, &t);
                for (k, r) in self.rows.iter().enumerate() {
                    out[k] = full[*r];
                }
            }
            IkTarget::Task(x) => {
                let task = task_coordinates(self.model, &mut self.data, q.as_slice())?;
                let space = self.model.task_space();
                for k in 0..x.len() {
                    let d = x[k] - task[k];
                    out[k] = if space.is_some_and(|s| s.is_angle(k)) {
                        wrap_angle(d)
                    } else {
                        d
                    };
                }
            }
        }
        Ok(out.norm())
    }

    /// Writes the masked Jacobian at `q` into `self.j`.
    fn jacobian(&mut self, q: &DVec) -> Result<()> {
        let n = self.model.dof();
        match self.target {
            IkTarget::Pose(_) => {
                let full = tool_jacobian(
                    self.model,
                    &mut self.data,
                    q.as_slice(),
                    ReferenceFrame::World,
                );
                for (k, r) in self.rows.iter().enumerate() {
                    for c in 0..n {
                        self.j[(k, c)] = full[(*r, c)];
                    }
                }
            }
            IkTarget::Task(_) => {
                let full = task_jacobian(self.model, &mut self.data, q.as_slice())?;
                self.j.copy_from(full);
            }
        }
        Ok(())
    }

    /// One start: Levenberg–Marquardt from `q0` until the error is below the
    /// tolerance (then a polish), the damping at its ceiling (a local
    /// minimum), progress stalls (less than `STALL_RATIO` gained over
    /// `STALL_WINDOW` iterations) or the iteration cap; then, with a rest
    /// posture on a redundant chain, the null-space phase. Returns the last
    /// accepted iterate, its error norm and the number of iterations
    /// (accepted and rejected trials, polish and null-space phase included).
    fn run(&mut self, q0: DVec) -> Result<(DVec, f64, usize)> {
        let mut q = q0;
        self.project(&mut q);
        let mut e = std::mem::take(&mut self.e);
        let mut e_try = e.clone();
        let mut err = self.error(&q, &mut e)?;
        self.jacobian(&q)?;
        let mut mu = MU_START;
        let mut nu = 2.0;
        let mut iterations = 0;
        let mut window = (0, err);
        let tolerance = self.options.tolerance;
        while err >= tolerance && err.is_finite() && iterations < self.options.max_iterations {
            iterations += 1;
            let lambda = mu * err * err;
            let Some(dq) = self.clamped_step(&q, &e, |j, e, _| damped_step(j, e, lambda)) else {
                break;
            };
            // Gain ratio: actual over predicted decrease of |e|^2.
            let predicted = err * err - (&e - &self.j * &dq).norm_squared();
            let mut q_try = &q + &dq;
            self.project(&mut q_try);
            let err_try = self.error(&q_try, &mut e_try)?;
            if err_try < err {
                let rho = if predicted > 0.0 {
                    (err * err - err_try * err_try) / predicted
                } else {
                    1.0
                };
                q = q_try;
                err = err_try;
                std::mem::swap(&mut e, &mut e_try);
                self.jacobian(&q)?;
                // Nielsen's update (Madsen, Nielsen & Tingleff, "Methods for
                // non-linear least squares problems", 2004, sec. 3.2).
                mu = (mu * (1.0 / 3.0f64).max(1.0 - (2.0 * rho - 1.0).powi(3))).max(MU_MIN);
                nu = 2.0;
            } else {
                mu *= nu;
                nu *= 2.0;
                if mu > MU_MAX {
                    break;
                }
            }
            if iterations - window.0 >= STALL_WINDOW {
                if err > STALL_RATIO * window.1 {
                    break;
                }
                window = (iterations, err);
            }
        }
        if err < tolerance {
            iterations += self.polish(&mut q, &mut e, &mut e_try, &mut err)?;
            if let Some(rest) = &self.options.rest {
                if self.rows.len() < q.len() {
                    iterations += self.null_space(&mut q, &mut e, &mut e_try, &mut err, rest)?;
                }
            }
        }
        self.e = e;
        Ok((q, err, iterations))
    }

    /// Past the tolerance, Gauss–Newton steps while each at least halves the
    /// error: one at a regular root (quadratic convergence), more at a
    /// singular one, where convergence is only linear and a residual below
    /// the tolerance leaves q off by ~sqrt(tolerance). Needs `self.j` at `q`;
    /// returns the steps tried.
    fn polish(
        &mut self,
        q: &mut DVec,
        e: &mut DVec,
        e_try: &mut DVec,
        err: &mut f64,
    ) -> Result<usize> {
        let mut steps = 0;
        while steps < self.options.max_iterations {
            steps += 1;
            let lambda = MU_MIN * *err * *err;
            let Some(dq) = self.clamped_step(q, e, |j, e, _| damped_step(j, e, lambda)) else {
                break;
            };
            let mut q_try = &*q + &dq;
            self.project(&mut q_try);
            let err_try = self.error(&q_try, e_try)?;
            if err_try >= *err {
                break;
            }
            let gain = err_try / *err;
            *q = q_try;
            *err = err_try;
            std::mem::swap(e, e_try);
            self.jacobian(q)?;
            if gain > POLISH_RATIO {
                break;
            }
        }
        Ok(steps)
    }

    /// The null-space phase (Siciliano, Sciavicco, Villani & Oriolo,
    /// *Robotics: Modelling, Planning and Control*, 2009, sec. 3.5.1, eq
    /// 3.54 with the damped inverse of sec. 3.5.4; the closed-loop form of
    /// sec. 3.7): from a converged `q`, the steps
    ///
    /// ```text
    /// dq = J# e + (I - J# J) k (q_rest - q),   J# = V diag(s / (s^2 + l^2)) U^T
    /// ```
    ///
    /// move the chain along its self-motion toward `q_rest` (angle
    /// differences wrapped) while the first term holds the pose; `k =
    /// rest_gain`. After each move, Gauss–Newton corrections bring the pose
    /// back below the tolerance (a finite move along a curved self-motion
    /// drifts off it); the step is taken only if they do and `q` got closer
    /// to `q_rest`, else the null-space move is halved and retried. Steps run until the null-space move is
    /// below `NULL_STEP_TOL` (or the iteration cap), then a polish; the
    /// result is kept only if it is still converged and closer to `q_rest`.
    fn null_space(
        &mut self,
        q: &mut DVec,
        e: &mut DVec,
        e_try: &mut DVec,
        err: &mut f64,
        rest: &DVec,
    ) -> Result<usize> {
        let gain = self.options.rest_gain;
        let tolerance = self.options.tolerance;
        let start = (q.clone(), e.clone(), *err, self.rest_distance(q, rest));
        let mut e_c = e.clone();
        let mut steps = 0;
        // Fraction of the null-space move taken: halved when a step loses the
        // pose or does not bring q closer, doubled (up to 1) after a success.
        let mut scale = 1.0;
        while steps < self.options.max_iterations && scale > NULL_MIN_SCALE {
            steps += 1;
            let g = self.rest_direction(q, rest) * (gain * scale);
            let mut null_move = 0.0;
            let Some(dq) = self.clamped_step(q, e, |j, e, free| {
                let (task, null) = null_space_step(j, e, &g, free)?;
                null_move = null.amax();
                Some(task + null)
            }) else {
                break;
            };
            let mut q_try = &*q + &dq;
            self.project(&mut q_try);
            let mut err_try = self.error(&q_try, e_try)?;
            // Back onto the solutions: Gauss–Newton corrections of the
            // pose drift the finite null-space move caused.
            let mut corrections = 0;
            while err_try >= tolerance && corrections < NULL_CORRECTIONS {
                corrections += 1;
                self.jacobian(&q_try)?;
                let lambda = MU_MIN * err_try * err_try;
                let Some(dc) =
                    self.clamped_step(&q_try, e_try, |j, e, _| damped_step(j, e, lambda))
                else {
                    break;
                };
                let mut q_c = &q_try + &dc;
                self.project(&mut q_c);
                let err_c = self.error(&q_c, &mut e_c)?;
                if err_c >= err_try {
                    break;
                }
                q_try = q_c;
                err_try = err_c;
                std::mem::swap(e_try, &mut e_c);
            }
            steps += corrections;
            if err_try >= tolerance
                || self.rest_distance(&q_try, rest) >= self.rest_distance(q, rest)
            {
                scale *= 0.5;
                self.jacobian(q)?;
                continue;
            }
            *q = q_try;
            *err = err_try;
            std::mem::swap(e, e_try);
            self.jacobian(q)?;
            if null_move < NULL_STEP_TOL {
                break;
            }
            scale = (scale * 2.0).min(1.0);
        }
        if *err >= tolerance {
            steps += self.polish(q, e, e_try, err)?;
        }
        if *err >= tolerance || self.rest_distance(q, rest) >= start.3 {
            // Keep the converged posture the phase started from.
            *q = start.0;
            *e = start.1;
            *err = start.2;
            self.jacobian(q)?;
        }
        Ok(steps)
    }

    /// `q_rest - q` with revolute differences wrapped to `(-pi, pi]`.
    fn rest_direction(&self, q: &DVec, rest: &DVec) -> DVec {
        DVec::from_iterator(
            q.len(),
            self.model
                .joints()
                .iter()
                .zip(rest.iter().zip(q.iter()))
                .map(|(j, (r, v))| match j.kind {
                    JointKind::Prismatic => r - v,
                    _ => wrap_angle(r - v),
                }),
        )
    }

    /// `|q_rest - q|` (Euclidean, revolute differences wrapped).
    fn rest_distance(&self, q: &DVec, rest: &DVec) -> f64 {
        self.rest_direction(q, rest).norm()
    }
}

/// `dq = sum_i sigma_i / (sigma_i^2 + lambda) v_i (u_i^T e)` from the SVD of
/// `j`, singular values below `RCOND sigma_max` dropped. `None` if the SVD fails.
fn damped_step(j: &DMat, e: &DVec, lambda: f64) -> Option<DVec> {
    let svd = j.clone().svd(true, true);
    let u = svd.u.as_ref()?;
    let v_t = svd.v_t.as_ref()?;
    let s_max = svd.singular_values.iter().copied().fold(0.0, f64::max);
    let mut dq = DVec::zeros(j.ncols());
    for (i, s) in svd.singular_values.iter().enumerate() {
        if *s <= RCOND * s_max || *s == 0.0 {
            continue;
        }
        let coef = s / (s * s + lambda) * u.column(i).dot(e);
        dq.axpy(coef, &v_t.row(i).transpose(), 1.0);
    }
    Some(dq)
}

/// The two terms of a null-space step for the Jacobian `j` (frozen joints'
/// columns zeroed, `free` false for them): the task step `J# e` and the
/// null-space move `(I - J# J) g` with `g` zeroed at the frozen joints,
/// `J#` the damped pseudo-inverse (damping `NULL_DAMPING^2 sigma_max^2`).
/// `None` if the SVD fails.
fn null_space_step(j: &DMat, e: &DVec, g: &DVec, free: &[bool]) -> Option<(DVec, DVec)> {
    let mut g = g.clone();
    for (v, f) in g.iter_mut().zip(free) {
        if !f {
            *v = 0.0;
        }
    }
    let svd = j.clone().svd(true, true);
    let u = svd.u.as_ref()?;
    let v_t = svd.v_t.as_ref()?;
    let s_max = svd.singular_values.iter().copied().fold(0.0, f64::max);
    let l2 = (NULL_DAMPING * s_max).powi(2);
    let mut task = DVec::zeros(j.ncols());
    // J# J g = sum_i s_i^2 / (s_i^2 + l^2) v_i (v_i^T g).
    let mut range = DVec::zeros(j.ncols());
    for (i, s) in svd.singular_values.iter().enumerate() {
        if *s <= RCOND * s_max || *s == 0.0 {
            continue;
        }
        let v = v_t.row(i).transpose();
        task.axpy(s / (s * s + l2) * u.column(i).dot(e), &v, 1.0);
        range.axpy(s * s / (s * s + l2) * v.dot(&g), &v, 1.0);
    }
    Some((task, g - range))
}
