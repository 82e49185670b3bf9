//! Forward simulation of a robot (or any [`MechanicalSystem`]) under a
//! [`Controller`], with joint position limits as hard stops.
//!
//! The state is `x = (q, qd)` and `xdot = (qd, FD(q, qd, tau(t, q, qd)))`,
//! integrated by one of the [`Integrator`]s (fixed-step RK4, semi-implicit
//! Euler, adaptive Dormand–Prince 5(4) with dense output; see
//! [`integrators`]). Outputs are reported at requested times from each
//! method's interpolant; steps are never forced onto them.
//!
//! # Hard stops
//! When a free joint crosses a position limit during a step, the crossing time
//! is located on the step's interpolant (bisection), the state there is taken,
//! the joint is clamped to the limit and its velocity into the limit removed
//! by a perfectly plastic impact: the joint-space impulse `M^-1 e_j Lambda`
//! that zeroes `qd_j` (and keeps already stopped joints at rest), so the other
//! joints' velocities change as momentum requires (Featherstone, *Rigid Body
//! Dynamics Algorithms*, sec. 11.2, impulsive dynamics). The integrator then
//! restarts from the clamped state. While a stopped joint is pressed into its
//! limit it stays locked: its acceleration is held at zero by the constraint
//! force that `qdd` is affine in (`qdd = FD(tau) + M^-1 E lambda`, with the
//! columns of `M^-1` from extra forward-dynamics calls); when that force would
//! have to pull, the release time is located and the joint is freed. Every
//! stop and release is a [`LimitEvent`] in the result.
//!
//! Crossings are detected by checking the interpolant at four points of each
//! step (a quarter, half, three quarters, the end): an excursion beyond a
//! limit shorter than a quarter step can be missed (keep `h_max` or `dt` below
//! the shortest excursion of interest). When a stop's impulse would push
//! another joint resting on its limit into it, that joint is stopped by the
//! same impact (and a locked joint the impulse would pull is freed), so
//! coupled joints on their stops do not chatter.

pub mod control;
pub mod integrators;
mod system;

pub use control::{
    ComputedTorque, Controller, FeedForward, Pd, SeriesInterpolation, TorqueSeries, ZeroTorque,
};
pub use integrators::{
    DormandPrinceStepper, Integrator, OdeSolution, OdeSystem, Rk4Stepper, SemiImplicitEulerStepper,
    StepStats, Stepper, solve_ode,
};
pub use system::{MechanicalSystem, RobotSystem};

use crate::error::{Error, Result};
use crate::model::Model;
use crate::trajectory::{JointTrajectory, TrajectoryPoint};

/// Which output times a simulation reports.
#[derive(Clone, Debug, PartialEq)]
pub enum Outputs {
    /// `n >= 2` evenly spaced times from 0 to `t_end`, both included:
    /// `k * t_end / (n - 1)`, the times [`crate::trajectory::sample`] takes.
    Count(usize),
    /// These times (non-decreasing, in `[0, t_end]`).
    Times(Vec<f64>),
}

/// Settings of [`simulate_system`].
#[derive(Clone, Debug, PartialEq)]
pub struct SimOptions {
    /// Integration method and its steps or tolerances.
    pub integrator: Integrator,
    /// End time, s (> 0); the simulation starts at 0.
    pub t_end: f64,
    /// Output times.
    pub outputs: Outputs,
    /// Treat position limits as hard stops (`false`: ignore them).
    pub hard_stops: bool,
    /// Most accepted steps before [`Error::TooManySteps`].
    pub max_steps: usize,
    /// A joint exactly on its limit moving slower than this (m/s or rad/s)
    /// right after a stop or release is held there if the stop would push
    /// (resting contact; see the module docs). Default `1e-6`.
    pub capture_velocity: f64,
}

impl SimOptions {
    /// `integrator` until `t_end`, 101 outputs, hard stops on, at most 10^7 steps.
    pub fn new(integrator: Integrator, t_end: f64) -> Self {
        SimOptions {
            integrator,
            t_end,
            outputs: Outputs::Count(101),
            hard_stops: true,
            max_steps: 10_000_000,
            capture_velocity: 1e-6,
        }
    }

    /// The output times, checked: evenly spaced ones are computed when
    /// asked ([`OutputGrid::at`]), not stored.
    fn output_grid(&self) -> Result<OutputGrid<'_>> {
        if !(self.t_end.is_finite() && self.t_end > 0.0) {
            return Err(Error::InvalidArgument(format!(
                "the end time must be finite and > 0 s, got {}",
                self.t_end
            )));
        }
        match &self.outputs {
            Outputs::Count(n) => {
                if *n < 2 {
                    return Err(Error::InvalidArgument(format!(
                        "need at least 2 output samples, got {n}"
                    )));
                }
                Ok(OutputGrid::Even {
                    n: *n,
                    t_end: self.t_end,
                })
            }
            Outputs::Times(times) => {
                integrators::check_output_times(0.0, times)?;
                if let Some(&last) = times.last() {
                    if last > self.t_end {
                        return Err(Error::InvalidArgument(format!(
                            "output time {last} s is after the end time {} s",
                            self.t_end
                        )));
                    }
                }
                Ok(OutputGrid::Given(times))
            }
        }
    }
}

/// A simulation's output times.
#[derive(Clone, Copy, Debug)]
enum OutputGrid<'a> {
    /// `n` evenly spaced times from 0 to `t_end`, both included.
    Even { n: usize, t_end: f64 },
    /// These times.
    Given(&'a [f64]),
}

impl OutputGrid<'_> {
    fn len(&self) -> usize {
        match self {
            OutputGrid::Even { n, .. } => *n,
            OutputGrid::Given(t) => t.len(),
        }
    }
    /// Output time `k`: `k * t_end / (n - 1)`, the last exactly `t_end`,
    /// as [`crate::trajectory::sample`] places its samples.
    fn at(&self, k: usize) -> f64 {
        match self {
            OutputGrid::Even { n, t_end } => crate::trajectory::even_time(k, *n, *t_end),
            OutputGrid::Given(t) => t[k],
        }
    }
}

/// Which position limit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LimitSide {
    /// The minimum.
    Lower,
    /// The maximum.
    Upper,
}

/// What happened at a limit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LimitEventKind {
    /// The joint hit the stop (its velocity into the limit was removed).
    Stop,
    /// The joint left the stop (the constraint force would have had to pull).
    Release,
}

/// A hard-stop event.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LimitEvent {
    /// Joint index, 0-based.
    pub joint: usize,
    /// Time, s.
    pub time: f64,
    /// Which limit.
    pub side: LimitSide,
    /// Stop or release.
    pub kind: LimitEventKind,
    /// The limit value, m or rad.
    pub position: f64,
    /// The joint velocity just before the event (the impact speed of a stop).
    pub velocity: f64,
}

/// A simulation's output samples, limit events and counters. Samples are
/// stored flat by sample: coordinate `j` at sample `k` is `q[k * nq + j]`,
/// `qd[k * dof + j]`, `tau[k * dof + j]`.
#[derive(Clone, Debug, PartialEq)]
pub struct SimResult {
    /// Number of joints (velocity coordinates).
    pub dof: usize,
    /// Configuration size (`dof` unless a joint has a quaternion).
    pub nq: usize,
    /// Output times, s.
    pub times: Vec<f64>,
    /// Joint positions per sample.
    pub q: Vec<f64>,
    /// Joint velocities per sample.
    pub qd: Vec<f64>,
    /// The controller's torques per sample (without stop forces).
    pub tau: Vec<f64>,
    /// Every stop and release, in time order.
    pub events: Vec<LimitEvent>,
    /// Step counters.
    pub stats: StepStats,
}

impl SimResult {
    /// Positions at sample `k`.
    pub fn q_at(&self, k: usize) -> &[f64] {
        &self.q[k * self.nq..(k + 1) * self.nq]
    }
    /// Velocities at sample `k`.
    pub fn qd_at(&self, k: usize) -> &[f64] {
        &self.qd[k * self.dof..(k + 1) * self.dof]
    }
    /// Torques at sample `k`.
    pub fn tau_at(&self, k: usize) -> &[f64] {
        &self.tau[k * self.dof..(k + 1) * self.dof]
    }
    /// Number of output samples.
    pub fn len(&self) -> usize {
        self.times.len()
    }
    /// `true` when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// Largest `|q_j(t_k) - q_ref_j(t_k)|` over the samples, per joint.
    pub fn tracking_error(&self, reference: &dyn JointTrajectory) -> Result<Vec<f64>> {
        if reference.dof() != self.dof || self.nq != self.dof {
            return Err(Error::InvalidArgument(format!(
                "the reference has {} joints, the simulation {}",
                reference.dof(),
                self.dof
            )));
        }
        let mut p = TrajectoryPoint::zeros(self.dof);
        let mut err = vec![0.0_f64; self.dof];
        for (k, &t) in self.times.iter().enumerate() {
            reference.eval(t, &mut p);
            for (j, e) in err.iter_mut().enumerate() {
                *e = e.max((self.q_at(k)[j] - p.q[j]).abs());
            }
        }
        Ok(err)
    }

    /// `q_j(t_k) - q_ref_j(t_k)` at every sample, one column per joint
    /// (`columns[j][k]`), m or rad; [`SimResult::tracking_error`] is the
    /// largest magnitude of each column.
    pub fn tracking_error_columns(&self, reference: &dyn JointTrajectory) -> Result<Vec<Vec<f64>>> {
        if reference.dof() != self.dof || self.nq != self.dof {
            return Err(Error::InvalidArgument(format!(
                "the reference has {} joints, the simulation {}",
                reference.dof(),
                self.dof
            )));
        }
        let mut p = TrajectoryPoint::zeros(self.dof);
        let mut cols = vec![Vec::with_capacity(self.len()); self.dof];
        for (k, &t) in self.times.iter().enumerate() {
            reference.eval(t, &mut p);
            for (j, c) in cols.iter_mut().enumerate() {
                c.push(self.q_at(k)[j] - p.q[j]);
            }
        }
        Ok(cols)
    }

    /// Joint `j`'s values of a per-sample quantity (`self.q`, `self.qd` or
    /// `self.tau`) as one column over the samples.
    pub fn joint_column(&self, values: &[f64], j: usize) -> Vec<f64> {
        (0..self.len()).map(|k| values[k * self.dof + j]).collect()
    }

    /// Total energy at every sample, where the system knows it.
    pub fn energies(&self, system: &mut dyn MechanicalSystem) -> Result<Option<Vec<f64>>> {
        let mut out = Vec::with_capacity(self.len());
        for k in 0..self.len() {
            match system.energy(self.q_at(k), self.qd_at(k))? {
                Some(e) => out.push(e),
                None => return Ok(None),
            }
        }
        Ok(Some(out))
    }
}

/// The first-order system of a controlled mechanical system with locked
/// (stopped) joints. Buffers are allocated once.
struct Plant<'s, 'c> {
    system: &'s mut dyn MechanicalSystem,
    controller: &'c mut dyn Controller,
    /// Velocity coordinates; configuration size.
    n: usize,
    nq: usize,
    /// Per velocity coordinate: its configuration index where it has one
    /// (`MechanicalSystem::position_index`), for its stops.
    qi: Vec<usize>,
    tau: Vec<f64>,
    tau_probe: Vec<f64>,
    qdd: Vec<f64>,
    qdd_probe: Vec<f64>,
    /// Lock state per joint.
    locked: Vec<Option<LimitSide>>,
    /// Indices of locked joints (capacity n).
    idx: Vec<usize>,
    /// Columns of `M^-1` for `idx`, column `l` at `cols[l * n..]`.
    cols: Vec<f64>,
    /// The `|idx| x |idx|` block of `M^-1`, row-major.
    block: Vec<f64>,
    /// Constraint forces (or impulses) of the locked joints, in `idx` order.
    lambda: Vec<f64>,
    /// Lock state before an impact.
    locked_before: Vec<Option<LimitSide>>,
    /// Velocities before an impact.
    qd_pre: Vec<f64>,
}

impl Plant<'_, '_> {
    fn refresh_idx(&mut self) {
        self.idx.clear();
        for (j, l) in self.locked.iter().enumerate() {
            if l.is_some() {
                self.idx.push(j);
            }
        }
    }

    /// Columns of `M^-1` for the joints in `idx` at `(q, qd)`, from the
    /// affinity of forward dynamics in `tau` (base `qdd` is `FD(q, qd, tau)`).
    fn inverse_mass_columns(&mut self, q: &[f64], qd: &[f64]) -> Result<()> {
        let n = self.n;
        let scale = self.tau.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
        for l in 0..self.idx.len() {
            let j = self.idx[l];
            self.tau_probe.copy_from_slice(&self.tau);
            self.tau_probe[j] += scale;
            self.system
                .forward_dynamics(q, qd, &self.tau_probe, &mut self.qdd_probe)?;
            for i in 0..n {
                self.cols[l * n + i] = (self.qdd_probe[i] - self.qdd[i]) / scale;
            }
        }
        let m = self.idx.len();
        for a in 0..m {
            for b in 0..m {
                self.block[a * m + b] = self.cols[b * n + self.idx[a]];
            }
        }
        Ok(())
    }

    /// Solves `block * lambda = rhs` (rhs given in `lambda`) in place.
    fn solve_block(&mut self) -> Result<()> {
        let m = self.idx.len();
        if solve_dense(&mut self.block[..m * m], &mut self.lambda[..m], m) {
            Ok(())
        } else {
            Err(Error::Unsupported(
                "the stopped joints' inverse inertia block is singular".into(),
            ))
        }
    }

    /// `tau`, `qdd` (constrained) and `lambda` at `(t, q, qd)`.
    fn dynamics(&mut self, t: f64, q: &[f64], qd: &[f64]) -> Result<()> {
        self.controller
            .torque(&mut *self.system, t, q, qd, &mut self.tau)?;
        self.system
            .forward_dynamics(q, qd, &self.tau, &mut self.qdd)?;
        if self.idx.is_empty() {
            return Ok(());
        }
        self.inverse_mass_columns(q, qd)?;
        let m = self.idx.len();
        for l in 0..m {
            self.lambda[l] = -self.qdd[self.idx[l]];
        }
        self.solve_block()?;
        let n = self.n;
        for l in 0..m {
            for i in 0..n {
                self.qdd[i] += self.cols[l * n + i] * self.lambda[l];
            }
        }
        for &j in &self.idx {
            self.qdd[j] = 0.0;
        }
        Ok(())
    }

    /// The locked joint (position in `idx`) whose constraint force pulls, if any.
    fn pulling(&self) -> Option<usize> {
        (0..self.idx.len()).find(|&l| {
            let lam = self.lambda[l];
            match self.locked[self.idx[l]] {
                Some(LimitSide::Upper) => lam > 0.0,
                Some(LimitSide::Lower) => lam < 0.0,
                None => false,
            }
        })
    }

    /// Plastic impact: zeroes the velocities of all locked joints by a
    /// joint-space impulse through `M^-1` (qd modified in place).
    fn impact(&mut self, t: f64, q: &[f64], qd: &mut [f64]) -> Result<()> {
        self.controller
            .torque(&mut *self.system, t, q, qd, &mut self.tau)?;
        self.system
            .forward_dynamics(q, qd, &self.tau, &mut self.qdd)?;
        self.inverse_mass_columns(q, qd)?;
        let m = self.idx.len();
        for l in 0..m {
            self.lambda[l] = -qd[self.idx[l]];
        }
        self.solve_block()?;
        let n = self.n;
        for l in 0..m {
            for (i, v) in qd.iter_mut().enumerate().take(n) {
                *v += self.cols[l * n + i] * self.lambda[l];
            }
        }
        for &j in &self.idx {
            qd[j] = 0.0;
        }
        Ok(())
    }
}

impl OdeSystem for Plant<'_, '_> {
    fn dim(&self) -> usize {
        self.nq + self.n
    }
    fn rhs(&mut self, t: f64, x: &[f64], xdot: &mut [f64]) -> Result<()> {
        let nq = self.nq;
        let (q, qd) = x.split_at(nq);
        self.dynamics(t, q, qd)?;
        self.system.q_rate(q, qd, &mut xdot[..nq]);
        xdot[nq..].copy_from_slice(&self.qdd);
        for &j in &self.idx {
            xdot[self.qi[j]] = 0.0;
        }
        Ok(())
    }
}

/// Gaussian elimination with partial pivoting on a row-major `m x m` matrix;
/// `false` when singular. Allocation-free.
fn solve_dense(a: &mut [f64], b: &mut [f64], m: usize) -> bool {
    for c in 0..m {
        let p = (c..m).fold(c, |best, r| {
            if a[r * m + c].abs() > a[best * m + c].abs() {
                r
            } else {
                best
            }
        });
        if a[p * m + c] == 0.0 || !a[p * m + c].is_finite() {
            return false;
        }
        if p != c {
            for k in 0..m {
                a.swap(c * m + k, p * m + k);
            }
            b.swap(c, p);
        }
        for r in c + 1..m {
            let f = a[r * m + c] / a[c * m + c];
            for k in c..m {
                a[r * m + k] -= f * a[c * m + k];
            }
            b[r] -= f * b[c];
        }
    }
    for c in (0..m).rev() {
        let mut s = b[c];
        for k in c + 1..m {
            s -= a[c * m + k] * b[k];
        }
        b[c] = s / a[c * m + c];
    }
    true
}

/// Bisection for the first time in `(a, b]` where `g > 0`, given `g(a) <= 0 < g(b)`.
/// Returns a time where `g > 0`, within a few ulps of the crossing.
fn bisect(mut a: f64, mut b: f64, mut g: impl FnMut(f64) -> Result<bool>) -> Result<f64> {
    for _ in 0..200 {
        let mid = 0.5 * (a + b);
        if mid <= a || mid >= b {
            break;
        }
        if g(mid)? {
            b = mid;
        } else {
            a = mid;
        }
    }
    Ok(b)
}

/// Points per step at which the interpolant is checked against the limits.
const CROSSING_PROBES: usize = 4;

enum Candidate {
    Cross(usize, LimitSide, f64),
    Release(usize),
}

/// Simulates `model` (rigid-body dynamics by ABA, see [`RobotSystem`]) under
/// `controller` from `(q0, qd0)` at t = 0; see [`simulate_system`].
pub fn simulate(
    model: &Model,
    controller: &mut dyn Controller,
    q0: &[f64],
    qd0: &[f64],
    options: &SimOptions,
) -> Result<SimResult> {
    simulate_with_progress(model, controller, q0, qd0, options, None)
}

/// [`simulate`] with a progress callback (fraction of time done, 0..=1).
pub fn simulate_with_progress(
    model: &Model,
    controller: &mut dyn Controller,
    q0: &[f64],
    qd0: &[f64],
    options: &SimOptions,
    progress: Option<&mut dyn FnMut(f64)>,
) -> Result<SimResult> {
    let mut system = robot_system(model, q0, qd0, options)?;
    simulate_system(&mut system, controller, q0, qd0, options, progress)
}

/// `model` as a [`RobotSystem`], once the start state is checked against it
/// (sizes, finite values, the limits when they are hard stops).
fn robot_system<'m>(
    model: &'m Model,
    q0: &[f64],
    qd0: &[f64],
    options: &SimOptions,
) -> Result<RobotSystem<'m>> {
    model.check_q(q0)?;
    model.check_v(qd0)?;
    if options.hard_stops {
        model.check_q_limits(q0)?;
    }
    RobotSystem::new(model)
}

/// Simulates `system` driven by `controller` from `(q0, qd0)` at t = 0 to
/// `options.t_end`, reporting the state and the controller's torques at the
/// output times, and every hard-stop event (see the module docs). `progress`
/// is called with the fraction of time done (0..=1) about every 1 %.
///
/// A state that stops being finite is an [`Error::NonFiniteState`] naming the
/// joint ([`crate::error::StateComponent`]: the position, velocity or
/// acceleration of a joint).
pub fn simulate_system(
    system: &mut dyn MechanicalSystem,
    controller: &mut dyn Controller,
    q0: &[f64],
    qd0: &[f64],
    options: &SimOptions,
    progress: Option<&mut dyn FnMut(f64)>,
) -> Result<SimResult> {
    let n = system.dof();
    let grid = options.output_grid()?;
    let len = grid.len();
    let mut whole = WholeRun {
        result: SimResult {
            dof: n,
            nq: system.nq(),
            times: (0..len).map(|k| grid.at(k)).collect(),
            q: vec![0.0; system.nq() * len],
            qd: vec![0.0; n * len],
            tau: vec![0.0; n * len],
            events: Vec::new(),
            stats: StepStats::default(),
        },
    };
    let (events, stats) =
        simulate_named(system, controller, q0, qd0, options, progress, &mut whole)?;
    let mut result = whole.result;
    result.events = events;
    result.stats = stats;
    Ok(result)
}

/// A block of consecutive output samples of [`simulate_chunked`], stored
/// flat by sample as in [`SimResult`]: coordinate `j` at the block's sample
/// `k` is `q[k * nq + j]`, output sample `first + k` of the run.
#[derive(Clone, Copy, Debug)]
pub struct SimChunk<'a> {
    /// Index of the block's first sample among all output samples.
    pub first: usize,
    /// Output times, s.
    pub times: &'a [f64],
    /// Joint positions per sample.
    pub q: &'a [f64],
    /// Joint velocities per sample.
    pub qd: &'a [f64],
    /// The controller's torques per sample.
    pub tau: &'a [f64],
}

/// What [`simulate_chunked`] returns once its samples are handed over.
#[derive(Clone, Debug, PartialEq)]
pub struct SimSummary {
    /// Number of output samples handed over.
    pub samples: usize,
    /// Every stop and release, in time order.
    pub events: Vec<LimitEvent>,
    /// Step counters.
    pub stats: StepStats,
}

/// [`simulate_system`] handing its output samples to `sink` in blocks of
/// `chunk` samples (the last may be shorter) as the run reaches them,
/// instead of keeping them: memory stays bounded however many output
/// samples there are. The samples are those [`simulate_system`] returns,
/// bit for bit. An error from `sink` stops the run and is returned.
#[allow(clippy::too_many_arguments)]
pub fn simulate_system_chunked(
    system: &mut dyn MechanicalSystem,
    controller: &mut dyn Controller,
    q0: &[f64],
    qd0: &[f64],
    options: &SimOptions,
    chunk: usize,
    progress: Option<&mut dyn FnMut(f64)>,
    sink: &mut dyn FnMut(SimChunk<'_>) -> Result<()>,
) -> Result<SimSummary> {
    if chunk == 0 {
        return Err(Error::InvalidArgument(
            "the block size of a chunked simulation must be > 0".into(),
        ));
    }
    let n = system.dof();
    let grid = options.output_grid()?;
    let size = chunk.min(grid.len());
    let mut blocks = Blocks {
        n,
        chunk: size,
        first: 0,
        times: Vec::with_capacity(size),
        q: Vec::with_capacity(system.nq() * size),
        qd: Vec::with_capacity(n * size),
        tau: vec![0.0; n * size],
        clamped: Vec::with_capacity(size),
        sink,
    };
    let (events, stats) =
        simulate_named(system, controller, q0, qd0, options, progress, &mut blocks)?;
    Ok(SimSummary {
        samples: grid.len(),
        events,
        stats,
    })
}

/// [`simulate_system_chunked`] of `model` (by ABA, see [`RobotSystem`]),
/// checked as [`simulate`] checks.
#[allow(clippy::too_many_arguments)]
pub fn simulate_chunked(
    model: &Model,
    controller: &mut dyn Controller,
    q0: &[f64],
    qd0: &[f64],
    options: &SimOptions,
    chunk: usize,
    progress: Option<&mut dyn FnMut(f64)>,
    sink: &mut dyn FnMut(SimChunk<'_>) -> Result<()>,
) -> Result<SimSummary> {
    let mut system = robot_system(model, q0, qd0, options)?;
    simulate_system_chunked(
        &mut system,
        controller,
        q0,
        qd0,
        options,
        chunk,
        progress,
        sink,
    )
}

/// [`simulate_inner`] with the state components of its errors named.
fn simulate_named(
    system: &mut dyn MechanicalSystem,
    controller: &mut dyn Controller,
    q0: &[f64],
    qd0: &[f64],
    options: &SimOptions,
    progress: Option<&mut dyn FnMut(f64)>,
    recorder: &mut dyn Recorder,
) -> Result<(Vec<LimitEvent>, StepStats)> {
    let n = system.dof();
    simulate_inner(system, controller, q0, qd0, options, progress, recorder).map_err(|e| match e {
        Error::NonFiniteState { t, what, value } => Error::NonFiniteState {
            t,
            what: what.of_joints(n),
            value,
        },
        e => e,
    })
}

/// Where a run's output samples go.
trait Recorder {
    /// The state `x = [q; qd]` at output sample `k` (time `t`), in order
    /// (`q` recorded back on its manifold).
    fn record(&mut self, plant: &mut Plant<'_, '_>, k: usize, t: f64, x: &[f64]) -> Result<()>;
    /// Every sample is recorded.
    fn finish(&mut self, plant: &mut Plant<'_, '_>) -> Result<()>;
}

/// The samples the controller's torques are taken at: those at or before
/// the start at t = 0, as the state is.
fn torque_time(t: f64) -> f64 {
    if t <= 0.0 { 0.0 } else { t }
}

/// Every sample kept in a [`SimResult`]; the controller's torques taken at
/// the end, all at once ([`Controller::torques_at`]).
struct WholeRun {
    result: SimResult,
}

impl Recorder for WholeRun {
    fn record(&mut self, plant: &mut Plant<'_, '_>, k: usize, _t: f64, x: &[f64]) -> Result<()> {
        let (n, nq) = (plant.n, plant.nq);
        let (q, qd) = x.split_at(nq);
        let out = &mut self.result.q[k * nq..(k + 1) * nq];
        out.copy_from_slice(q);
        plant.system.normalize(out);
        self.result.qd[k * n..(k + 1) * n].copy_from_slice(qd);
        Ok(())
    }
    fn finish(&mut self, plant: &mut Plant<'_, '_>) -> Result<()> {
        let r = &mut self.result;
        let sample_times: Vec<f64> = r.times.iter().map(|&t| torque_time(t)).collect();
        plant
            .controller
            .torques_at(&mut *plant.system, &sample_times, &r.q, &r.qd, &mut r.tau)
    }
}

/// Samples gathered in blocks and handed to a sink, the controller's
/// torques taken per block.
struct Blocks<'s> {
    n: usize,
    chunk: usize,
    first: usize,
    times: Vec<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    tau: Vec<f64>,
    clamped: Vec<f64>,
    sink: &'s mut dyn FnMut(SimChunk<'_>) -> Result<()>,
}

impl Blocks<'_> {
    fn flush(&mut self, plant: &mut Plant<'_, '_>) -> Result<()> {
        let len = self.times.len();
        if len == 0 {
            return Ok(());
        }
        self.clamped.clear();
        self.clamped
            .extend(self.times.iter().map(|&t| torque_time(t)));
        let tau = &mut self.tau[..len * self.n];
        plant
            .controller
            .torques_at(&mut *plant.system, &self.clamped, &self.q, &self.qd, tau)?;
        (self.sink)(SimChunk {
            first: self.first,
            times: &self.times,
            q: &self.q,
            qd: &self.qd,
            tau,
        })?;
        self.first += len;
        self.times.clear();
        self.q.clear();
        self.qd.clear();
        Ok(())
    }
}

impl Recorder for Blocks<'_> {
    fn record(&mut self, plant: &mut Plant<'_, '_>, _k: usize, t: f64, x: &[f64]) -> Result<()> {
        let (q, qd) = x.split_at(plant.nq);
        self.times.push(t);
        let at = self.q.len();
        self.q.extend_from_slice(q);
        plant.system.normalize(&mut self.q[at..]);
        self.qd.extend_from_slice(qd);
        if self.times.len() == self.chunk {
            self.flush(plant)?;
        }
        Ok(())
    }
    fn finish(&mut self, plant: &mut Plant<'_, '_>) -> Result<()> {
        self.flush(plant)
    }
}

fn simulate_inner(
    system: &mut dyn MechanicalSystem,
    controller: &mut dyn Controller,
    q0: &[f64],
    qd0: &[f64],
    options: &SimOptions,
    mut progress: Option<&mut dyn FnMut(f64)>,
    recorder: &mut dyn Recorder,
) -> Result<(Vec<LimitEvent>, StepStats)> {
    let (n, nq) = (system.dof(), system.nq());
    for (what, v, len) in [("q0", q0, nq), ("qd0", qd0, n)] {
        if v.len() != len {
            return Err(Error::InvalidArgument(format!(
                "{what} has {} entries, the system {len}",
                v.len()
            )));
        }
        if let Some(j) = v.iter().position(|x| !x.is_finite()) {
            return Err(Error::NotFinite {
                what: format!("{what} of joint {}", j + 1),
                value: v[j],
            });
        }
    }
    if let Some(m) = controller.dof() {
        if m != n {
            return Err(Error::InvalidArgument(format!(
                "the controller drives {m} joints, the system has {n}"
            )));
        }
        if nq != n {
            return Err(Error::Unsupported(
                "a controller that follows joint positions needs one coordinate per joint velocity (no quaternion joints)".into(),
            ));
        }
    }
    if !(options.capture_velocity.is_finite() && options.capture_velocity >= 0.0) {
        return Err(Error::InvalidArgument(format!(
            "capture_velocity must be finite and >= 0, got {}",
            options.capture_velocity
        )));
    }
    if options.max_steps == 0 {
        return Err(Error::InvalidArgument("max_steps must be > 0".into()));
    }
    let times = options.output_grid()?;
    let t_end = options.t_end;
    let limits: Vec<Option<(f64, f64)>> = (0..n)
        .map(|j| {
            if options.hard_stops {
                system.position_limits(j)
            } else {
                None
            }
        })
        .collect();
    let qi: Vec<usize> = (0..n)
        .map(|j| system.position_index(j).unwrap_or(usize::MAX))
        .collect();
    let limits: Vec<Option<(f64, f64)>> = limits
        .into_iter()
        .zip(&qi)
        .map(|(lim, &i)| lim.filter(|_| i < nq))
        .collect();
    for (j, lim) in limits.iter().enumerate() {
        if let Some((lo, hi)) = *lim {
            let q = q0[qi[j]];
            if q < lo || q > hi {
                return Err(Error::JointLimit {
                    joint: j + 1,
                    name: format!("joint {}", j + 1),
                    value: q,
                    min: lo,
                    max: hi,
                });
            }
        }
    }
    let mut stepper = options.integrator.stepper(nq + n)?;
    let mut plant = Plant {
        system,
        controller,
        n,
        nq,
        qi,
        tau: vec![0.0; n],
        tau_probe: vec![0.0; n],
        qdd: vec![0.0; n],
        qdd_probe: vec![0.0; n],
        locked: vec![None; n],
        idx: Vec::with_capacity(n),
        cols: vec![0.0; n * n],
        block: vec![0.0; n * n],
        lambda: vec![0.0; n],
        locked_before: vec![None; n],
        qd_pre: vec![0.0; n],
    };
    let mut events = Vec::new();
    let mut x = vec![0.0; nq + n];
    let mut xi = vec![0.0; nq + n];
    let mut xe = vec![0.0; nq + n];
    x[..nq].copy_from_slice(q0);
    x[nq..].copy_from_slice(qd0);

    // Joints that start on a stop, moving into it or at rest: stop them.
    let mut t = 0.0;
    for (j, lim) in limits.iter().enumerate() {
        if let Some((lo, hi)) = *lim {
            let (q, qd) = (x[plant.qi[j]], x[nq + j]);
            let side = if q == hi && qd >= 0.0 {
                Some(LimitSide::Upper)
            } else if q == lo && qd <= 0.0 {
                Some(LimitSide::Lower)
            } else {
                None
            };
            if let Some(side) = side {
                stop_joint(&mut plant, &mut events, &limits, t, &mut x, j, side, false)?;
            }
        }
    }
    settle(
        &mut plant,
        &mut events,
        &limits,
        options.capture_velocity,
        t,
        &mut x,
    )?;
    stepper.start(&mut plant, t, &x)?;

    let mut k_out = 0;
    let mut next_progress = 0.01;
    while k_out < times.len() && times.at(k_out) <= 0.0 {
        recorder.record(&mut plant, k_out, times.at(k_out), &x)?;
        k_out += 1;
    }
    while t < t_end {
        if stepper.stats().accepted >= options.max_steps {
            return Err(Error::TooManySteps {
                t,
                steps: options.max_steps,
            });
        }
        stepper.step(&mut plant, t_end)?;
        let (t_a, t_b) = (stepper.t_prev(), stepper.t());
        // Candidate events in this step.
        let mut first: Option<(f64, Candidate)> = None;
        // Crossings: the step end and three interior points of the
        // interpolant, so that a short excursion beyond a limit is seen too.
        let mut s_prev = t_a;
        for q in 1..=CROSSING_PROBES {
            let s = if q == CROSSING_PROBES {
                t_b
            } else {
                t_a + (t_b - t_a) * (q as f64 / CROSSING_PROBES as f64)
            };
            stepper.interpolate(s, &mut xe);
            if q == CROSSING_PROBES {
                xe.copy_from_slice(stepper.x());
            }
            for (j, lim) in limits.iter().enumerate() {
                let Some((lo, hi)) = *lim else { continue };
                if plant.locked[j].is_some() {
                    continue;
                }
                let qj = plant.qi[j];
                let (side, limit) = if xe[qj] > hi {
                    (LimitSide::Upper, hi)
                } else if xe[qj] < lo {
                    (LimitSide::Lower, lo)
                } else {
                    continue;
                };
                let beyond = |v: f64| match side {
                    LimitSide::Upper => v > limit,
                    LimitSide::Lower => v < limit,
                };
                let tc = bisect(s_prev, s, |s| {
                    stepper.interpolate(s, &mut xi);
                    Ok(beyond(xi[qj]))
                })?;
                if first.as_ref().is_none_or(|(tf, _)| tc < *tf) {
                    first = Some((tc, Candidate::Cross(j, side, limit)));
                }
            }
            if first.is_some() {
                break;
            }
            s_prev = s;
        }
        if !plant.idx.is_empty() {
            xe.copy_from_slice(stepper.x());
            plant.dynamics(t_b, &xe[..nq], &xe[nq..])?;
            if let Some(l) = plant.pulling() {
                let j = plant.idx[l];
                let tr = bisect(t_a, t_b, |s| {
                    stepper.interpolate(s, &mut xi);
                    plant.dynamics(s, &xi[..nq], &xi[nq..])?;
                    Ok(plant.pulling().is_some())
                })?;
                if first.as_ref().is_none_or(|(tf, _)| tr < *tf) {
                    first = Some((tr, Candidate::Release(j)));
                }
            }
        }
        let t_valid = first.as_ref().map_or(t_b, |(te, _)| *te);
        while k_out < times.len() && times.at(k_out) <= t_valid {
            let tk = times.at(k_out);
            stepper.interpolate(tk, &mut xi);
            recorder.record(&mut plant, k_out, tk, &xi)?;
            k_out += 1;
        }
        match first {
            None => {
                t = t_b;
            }
            Some((te, cand)) => {
                t = te;
                stepper.interpolate(te, &mut x);
                match cand {
                    Candidate::Cross(j, side, limit) => {
                        x[plant.qi[j]] = limit;
                        stop_joint(&mut plant, &mut events, &limits, te, &mut x, j, side, true)?;
                    }
                    Candidate::Release(j) => {
                        release_joint(&mut plant, &mut events, te, &x, j);
                    }
                }
                settle(
                    &mut plant,
                    &mut events,
                    &limits,
                    options.capture_velocity,
                    te,
                    &mut x,
                )?;
                stepper.start(&mut plant, te, &x)?;
            }
        }
        if let Some(cb) = progress.as_deref_mut() {
            if t / t_end >= next_progress {
                cb((t / t_end).min(1.0));
                next_progress = (t / t_end + 0.01).min(1.0);
            }
        }
    }
    // Output times equal to t_end are written by the last step; guard rounding.
    while k_out < times.len() {
        let tk = times.at(k_out);
        stepper.interpolate(tk, &mut xi);
        recorder.record(&mut plant, k_out, tk, &xi)?;
        k_out += 1;
    }
    recorder.finish(&mut plant)?;
    if let Some(cb) = progress {
        cb(1.0);
    }
    Ok((events, stepper.stats()))
}

/// Locks joint `j` (already placed on its limit) and applies the plastic
/// impact. Joints on a limit that the impulse would push into it are locked
/// too, and locked joints that the impulse would have to pull are freed,
/// until the set is consistent; then the changes are recorded as events (the
/// stop of `j` only when `record` or it was moving).
#[allow(clippy::too_many_arguments)]
fn stop_joint(
    plant: &mut Plant<'_, '_>,
    events: &mut Vec<LimitEvent>,
    limits: &[Option<(f64, f64)>],
    t: f64,
    x: &mut [f64],
    j: usize,
    side: LimitSide,
    record: bool,
) -> Result<()> {
    let (n, nq) = (plant.n, plant.nq);
    plant.locked_before.copy_from_slice(&plant.locked);
    plant.qd_pre.copy_from_slice(&x[nq..]);
    plant.locked[j] = Some(side);
    for _ in 0..2 * n + 2 {
        x[nq..].copy_from_slice(&plant.qd_pre);
        plant.refresh_idx();
        {
            let (q, qd) = x.split_at_mut(nq);
            plant.impact(t, q, qd)?;
        }
        if let Some(l) = plant.pulling() {
            let k = plant.idx[l];
            plant.locked[k] = None;
            continue;
        }
        let mut added = false;
        for (k, lim) in limits.iter().enumerate() {
            let Some((lo, hi)) = *lim else { continue };
            if plant.locked[k].is_some() {
                continue;
            }
            let qk = plant.qi[k];
            if x[qk] >= hi && x[nq + k] > 0.0 {
                x[qk] = hi;
                plant.locked[k] = Some(LimitSide::Upper);
                added = true;
            } else if x[qk] <= lo && x[nq + k] < 0.0 {
                x[qk] = lo;
                plant.locked[k] = Some(LimitSide::Lower);
                added = true;
            }
        }
        if !added {
            break;
        }
    }
    plant.refresh_idx();
    for k in 0..n {
        match (plant.locked_before[k], plant.locked[k]) {
            (None, Some(side)) if k != j || record || plant.qd_pre[k] != 0.0 => {
                events.push(LimitEvent {
                    joint: k,
                    time: t,
                    side,
                    kind: LimitEventKind::Stop,
                    position: x[plant.qi[k]],
                    velocity: plant.qd_pre[k],
                });
            }
            (Some(side), None) => events.push(LimitEvent {
                joint: k,
                time: t,
                side,
                kind: LimitEventKind::Release,
                position: x[plant.qi[k]],
                velocity: x[nq + k],
            }),
            _ => {}
        }
    }
    Ok(())
}

fn release_joint(
    plant: &mut Plant<'_, '_>,
    events: &mut Vec<LimitEvent>,
    t: f64,
    x: &[f64],
    j: usize,
) {
    if let Some(side) = plant.locked[j].take() {
        events.push(LimitEvent {
            joint: j,
            time: t,
            side,
            kind: LimitEventKind::Release,
            position: x[plant.qi[j]],
            velocity: x[plant.nq + j],
        });
    }
    plant.refresh_idx();
}

/// Frees, one at a time, locked joints whose constraint force would pull at
/// `(t, x)` (right after a stop the joint may be accelerating away already);
/// then captures free joints resting on a limit (exactly there, speed at most
/// `capture`) that the stop would have to hold: without this, two coupled
/// joints pressed into their stops would trade ever smaller impacts (a Zeno
/// sequence) instead of coming to rest together.
fn settle(
    plant: &mut Plant<'_, '_>,
    events: &mut Vec<LimitEvent>,
    limits: &[Option<(f64, f64)>],
    capture: f64,
    t: f64,
    x: &mut [f64],
) -> Result<()> {
    let nq = plant.nq;
    while !plant.idx.is_empty() {
        plant.dynamics(t, &x[..nq], &x[nq..])?;
        match plant.pulling() {
            Some(l) => {
                let j = plant.idx[l];
                release_joint(plant, events, t, x, j);
            }
            None => break,
        }
    }
    for (k, lim) in limits.iter().enumerate() {
        let Some((lo, hi)) = *lim else { continue };
        if plant.locked[k].is_some() || x[nq + k].abs() > capture {
            continue;
        }
        let qk = plant.qi[k];
        let side = if x[qk] == hi {
            LimitSide::Upper
        } else if x[qk] == lo {
            LimitSide::Lower
        } else {
            continue;
        };
        plant.qd_pre.copy_from_slice(&x[nq..]);
        plant.locked[k] = Some(side);
        plant.refresh_idx();
        {
            let (q, qd) = x.split_at_mut(nq);
            plant.impact(t, q, qd)?;
        }
        plant.dynamics(t, &x[..nq], &x[nq..])?;
        if plant.pulling().is_some() {
            plant.locked[k] = None;
            plant.refresh_idx();
            x[nq..].copy_from_slice(&plant.qd_pre);
        } else {
            events.push(LimitEvent {
                joint: k,
                time: t,
                side,
                kind: LimitEventKind::Stop,
                position: x[qk],
                velocity: plant.qd_pre[k],
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::trajectory::{PolynomialProfile, PolynomialTrajectory};

    #[test]
    fn tracking_error_columns_are_the_differences_per_joint() {
        let reference =
            PolynomialTrajectory::new(PolynomialProfile::Cubic, &[0.0, 1.0], &[1.0, 1.0], 1.0)
                .unwrap();
        let r = SimResult {
            dof: 2,
            nq: 2,
            times: vec![0.0, 0.5, 1.0],
            q: vec![0.5, 1.0, 0.5, 1.5, 1.0, 0.0],
            qd: vec![0.0; 6],
            tau: vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
            events: Vec::new(),
            stats: StepStats::default(),
        };
        let cols = r.tracking_error_columns(&reference).unwrap();
        assert_eq!(cols, vec![vec![0.5, 0.0, 0.0], vec![0.0, 0.5, -1.0]]);
        assert_eq!(r.tracking_error(&reference).unwrap(), vec![0.5, 1.0]);
        assert_eq!(r.joint_column(&r.tau, 1), vec![2.0, 4.0, 6.0]);
        let wrong =
            PolynomialTrajectory::new(PolynomialProfile::Cubic, &[0.0], &[1.0], 1.0).unwrap();
        assert!(r.tracking_error_columns(&wrong).is_err());
    }
}
