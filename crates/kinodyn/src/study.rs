//! The case study of the seed report as one library call (its Sections
//! VI–VII): plan a point-to-point trajectory, compute the joint forces along
//! it by Newton–Euler (RNEA) and by Euler–Lagrange, compare them, and close
//! the loop with a forward simulation driven by those feed-forward forces.
//!
//! The stages run once, in one pipeline ([`run_study_observed`]), a block
//! of samples at a time, handing each block's results to a
//! [`StudyObserver`] as they come: in blocks of [`DEFAULT_BLOCK`] samples
//! an observer writes a study of any length in bounded memory, and in one
//! block of every sample ([`whole_block`]) it keeps every sample, as plots
//! need and as [`run_study`] does. The CLI's `kinodyn study` is such an
//! observer: it writes the files and plots of the report.

use crate::dynamics::check_mass;
use crate::error::{Error, Result};
use crate::math::DVec;
use crate::model::Model;
use crate::simulation::SimResult;
use crate::trajectory::{
    JointTrajectory, PolynomialProfile, PolynomialTrajectory, SampledTrajectory,
};
use std::sync::Arc;

mod pipeline;
pub use pipeline::{
    DEFAULT_BLOCK, ForcesBlock, SimSamples, StudyBlock, StudyObserver, StudySummary,
    TrajectoryBlock, run_study_observed, whole_block,
};

/// What to study. [`StudySpec::report`] is `shared/case-study/SCARA.md`'s case.
#[derive(Clone, Debug, PartialEq)]
pub struct StudySpec {
    /// Start configuration (SI).
    pub q_start: DVec,
    /// End configuration (SI).
    pub q_end: DVec,
    /// The point-to-point profile.
    pub profile: PolynomialProfile,
    /// Duration of the motion, s (> 0).
    pub duration: f64,
    /// Number of samples over `[0, duration]`, both ends included (>= 2).
    pub samples: usize,
    /// Relative tolerance of the Dormand–Prince simulation.
    pub rtol: f64,
    /// Absolute tolerance of the Dormand–Prince simulation.
    pub atol: f64,
}

impl StudySpec {
    /// The report's pick-and-place motion for a 4-joint model (SCARA.md):
    /// 4-5-6-7 profile from `(0, 0, 0, 0)` to `(0.5 m, pi/3, -pi/6, -0.05 m)`
    /// in 1 s, 100001 samples; the simulation at `rtol = 1e-11`, `atol = 1e-13`.
    pub fn report() -> Self {
        use std::f64::consts::{FRAC_PI_3, FRAC_PI_6};
        StudySpec {
            q_start: DVec::zeros(4),
            q_end: DVec::from_column_slice(&[0.5, FRAC_PI_3, -FRAC_PI_6, -0.05]),
            profile: PolynomialProfile::Septic4567,
            duration: 1.0,
            samples: 100_001,
            rtol: 1e-11,
            atol: 1e-13,
        }
    }
}

/// A stage of the study, for progress reports and timings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StudyStage {
    /// Sampling the trajectory.
    Trajectory,
    /// Inverse dynamics by RNEA at every sample.
    NewtonEuler,
    /// Inverse dynamics by Euler–Lagrange at every sample.
    Lagrange,
    /// The forward simulation.
    Simulation,
    /// Peaks, RMS values, differences, tracking errors.
    Statistics,
}

impl StudyStage {
    /// Every stage, in order.
    pub const ALL: [StudyStage; 5] = [
        StudyStage::Trajectory,
        StudyStage::NewtonEuler,
        StudyStage::Lagrange,
        StudyStage::Simulation,
        StudyStage::Statistics,
    ];
    /// The stage's position in [`StudyStage::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
    /// A short name (`trajectory`, `rnea`, `lagrange`, `simulation`, `statistics`).
    pub fn name(self) -> &'static str {
        match self {
            StudyStage::Trajectory => "trajectory",
            StudyStage::NewtonEuler => "rnea",
            StudyStage::Lagrange => "lagrange",
            StudyStage::Simulation => "simulation",
            StudyStage::Statistics => "statistics",
        }
    }
}

/// Per-joint statistics of the study.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyStats {
    /// max |tau| per joint, RNEA.
    pub peak_abs_tau_rnea: Vec<f64>,
    /// max |tau| per joint, Euler–Lagrange.
    pub peak_abs_tau_lagrange: Vec<f64>,
    /// RMS of tau over the samples per joint, RNEA.
    pub rms_tau_rnea: Vec<f64>,
    /// RMS of tau over the samples per joint, Euler–Lagrange.
    pub rms_tau_lagrange: Vec<f64>,
    /// max |tau_rnea - tau_lagrange| per joint.
    pub max_abs_difference: Vec<f64>,
    /// max |q_simulated - q_planned| per joint over the simulation's samples.
    pub max_tracking_error: Vec<f64>,
}

/// Everything the study computed. Per-sample columns are joint-major: joint
/// `j` at sample `k` is `x[j * samples + k]` (use the accessors).
#[derive(Clone, Debug)]
pub struct StudyReport {
    /// The specification studied.
    pub spec: StudySpec,
    /// The planned trajectory at the samples.
    pub trajectory: SampledTrajectory,
    tau_rnea: Arc<[f64]>,
    tau_lagrange: Arc<[f64]>,
    /// The forward simulation at the same sample times.
    pub simulation: SimResult,
    sim_error: Arc<[f64]>,
    /// Summary statistics.
    pub stats: StudyStats,
    /// Wall time of each stage, s.
    pub timings: Vec<(StudyStage, f64)>,
}

impl StudyReport {
    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.trajectory.dof()
    }
    /// Number of samples.
    pub fn samples(&self) -> usize {
        self.trajectory.len()
    }
    fn column<'a>(&self, v: &'a [f64], j: usize) -> &'a [f64] {
        let n = self.samples();
        &v[j * n..(j + 1) * n]
    }
    /// RNEA joint forces of joint `j` at every sample (N or N m).
    pub fn tau_rnea(&self, j: usize) -> &[f64] {
        self.column(&self.tau_rnea, j)
    }
    /// Euler–Lagrange joint forces of joint `j` at every sample.
    pub fn tau_lagrange(&self, j: usize) -> &[f64] {
        self.column(&self.tau_lagrange, j)
    }
    /// `q_simulated - q_planned` of joint `j` at every sample (m or rad).
    pub fn tracking_error(&self, j: usize) -> &[f64] {
        self.column(&self.sim_error, j)
    }
    /// Total wall time of the stages, s.
    pub fn total_time(&self) -> f64 {
        self.timings.iter().map(|(_, t)| t).sum()
    }
}

/// Checks `spec` against `model` before a study: the start and end within
/// the joint limits, at least 2 samples, a regular mass matrix.
pub fn check_study(model: &Model, spec: &StudySpec) -> Result<()> {
    model.check_q_limits(spec.q_start.as_slice())?;
    model.check_q_limits(spec.q_end.as_slice())?;
    if spec.samples < 2 {
        return Err(Error::InvalidArgument(format!(
            "a study needs at least 2 samples, got {}",
            spec.samples
        )));
    }
    check_mass(model)
}

/// `q_simulated - q_planned` at the samples of `trajectory` into the
/// joint-major `sim_error`, from simulated positions stored by sample
/// (`q[k * dof + j]`, as in [`SimResult`]).
///
/// # Panics
/// If `q` or `sim_error` does not hold `dof * len` values.
pub fn tracking_errors_into(trajectory: &SampledTrajectory, q: &[f64], sim_error: &mut [f64]) {
    let (n, len) = (trajectory.dof(), trajectory.len());
    assert!(
        q.len() == n * len && sim_error.len() == n * len,
        "tracking_errors_into: buffers of the wrong length"
    );
    for j in 0..n {
        let planned = trajectory.q(j);
        for k in 0..len {
            sim_error[j * len + k] = q[k * n + j] - planned[k];
        }
    }
}

/// The [`StudyStage::Statistics`] stage's numbers from the joint-major
/// columns of `n` joints (peaks, RMS values, differences, tracking errors).
pub fn study_statistics(
    n: usize,
    tau_rnea: &[f64],
    tau_lagrange: &[f64],
    sim_error: &[f64],
) -> StudyStats {
    let mut acc = StudyStatsAccumulator::new(n);
    acc.add(tau_rnea, tau_lagrange, sim_error);
    acc.finish()
}

/// [`StudyStats`] gathered a block of samples at a time: the same numbers,
/// bit for bit, however the samples are split (sums run in sample order).
/// The sums of squares are compensated (Neumaier's variant of Kahan
/// summation), so an RMS over 10^7 samples keeps its last digits.
#[derive(Clone, Debug)]
pub struct StudyStatsAccumulator {
    n: usize,
    samples: usize,
    peak_rnea: Vec<f64>,
    peak_lagrange: Vec<f64>,
    squares_rnea: Vec<Compensated>,
    squares_lagrange: Vec<Compensated>,
    difference: Vec<f64>,
    tracking: Vec<f64>,
}

/// A running sum and the low-order part its additions lost.
#[derive(Clone, Copy, Debug, Default)]
struct Compensated {
    sum: f64,
    lost: f64,
}

impl Compensated {
    /// Adds `x` (Neumaier, 1974).
    fn add(&mut self, x: f64) {
        let t = self.sum + x;
        self.lost += if self.sum.abs() >= x.abs() {
            (self.sum - t) + x
        } else {
            (x - t) + self.sum
        };
        self.sum = t;
    }
    fn value(&self) -> f64 {
        self.sum + self.lost
    }
}

impl StudyStatsAccumulator {
    /// No samples yet, for `n` joints.
    pub fn new(n: usize) -> Self {
        StudyStatsAccumulator {
            n,
            samples: 0,
            peak_rnea: vec![0.0; n],
            peak_lagrange: vec![0.0; n],
            squares_rnea: vec![Compensated::default(); n],
            squares_lagrange: vec![Compensated::default(); n],
            difference: vec![0.0; n],
            tracking: vec![0.0; n],
        }
    }

    /// The next samples, as joint-major columns of one length.
    ///
    /// # Panics
    /// If the three buffers are not the same length, a multiple of `n`.
    pub fn add(&mut self, tau_rnea: &[f64], tau_lagrange: &[f64], sim_error: &[f64]) {
        let n = self.n;
        if n == 0 {
            return;
        }
        assert!(
            tau_rnea.len() == tau_lagrange.len()
                && tau_rnea.len() == sim_error.len()
                && tau_rnea.len() % n == 0,
            "StudyStatsAccumulator::add: buffers of different lengths"
        );
        let len = tau_rnea.len() / n;
        for j in 0..n {
            let c = j * len..(j + 1) * len;
            let (r, l, e) = (
                &tau_rnea[c.clone()],
                &tau_lagrange[c.clone()],
                &sim_error[c],
            );
            for k in 0..len {
                self.peak_rnea[j] = self.peak_rnea[j].max(r[k].abs());
                self.peak_lagrange[j] = self.peak_lagrange[j].max(l[k].abs());
                self.squares_rnea[j].add(r[k] * r[k]);
                self.squares_lagrange[j].add(l[k] * l[k]);
                self.difference[j] = self.difference[j].max((r[k] - l[k]).abs());
                self.tracking[j] = self.tracking[j].max(e[k].abs());
            }
        }
        self.samples += len;
    }

    /// The statistics of every sample added.
    pub fn finish(&self) -> StudyStats {
        let rms = |s: &[Compensated]| -> Vec<f64> {
            s.iter()
                .map(|v| (v.value() / self.samples.max(1) as f64).sqrt())
                .collect()
        };
        StudyStats {
            peak_abs_tau_rnea: self.peak_rnea.clone(),
            peak_abs_tau_lagrange: self.peak_lagrange.clone(),
            rms_tau_rnea: rms(&self.squares_rnea),
            rms_tau_lagrange: rms(&self.squares_lagrange),
            max_abs_difference: self.difference.clone(),
            max_tracking_error: self.tracking.clone(),
        }
    }
}

/// Runs the study of `spec` on `model` as one block of every sample (the
/// pipeline of [`run_study_observed`] with [`whole_block`]) and keeps every
/// per-sample result. `progress(stage, fraction)` is called as stages
/// start, advance and end. Errors as [`run_study_observed`]'s.
pub fn run_study(
    model: &Model,
    spec: &StudySpec,
    progress: &mut dyn FnMut(StudyStage, f64),
) -> Result<StudyReport> {
    /// Keeps the one block, and forwards the progress.
    struct Keep<'p> {
        progress: &'p mut dyn FnMut(StudyStage, f64),
        block: Option<StudyBlock>,
    }
    impl StudyObserver for Keep<'_> {
        fn progress(&mut self, stage: StudyStage, fraction: f64) {
            (self.progress)(stage, fraction);
        }
        fn block_done(&mut self, block: &StudyBlock) -> Result<()> {
            self.block = Some(block.clone());
            Ok(())
        }
    }
    let mut keep = Keep {
        progress,
        block: None,
    };
    let summary = run_study_observed(model, spec, whole_block(spec), &mut keep)?;
    let block = keep
        .block
        .ok_or_else(|| Error::InvalidArgument("the study ended without its samples".into()))?;
    // the pipeline has let go of the block: its buffers move, uncopied
    let simulated = Arc::unwrap_or_clone(block.simulation);
    Ok(StudyReport {
        spec: summary.spec,
        trajectory: Arc::unwrap_or_clone(block.forces.trajectory),
        tau_rnea: block.forces.tau_rnea,
        tau_lagrange: block.forces.tau_lagrange,
        simulation: SimResult {
            dof: model.dof(),
            nq: model.nq(),
            times: simulated.times,
            q: simulated.q,
            qd: simulated.qd,
            tau: simulated.tau,
            events: summary.simulation.events,
            stats: summary.simulation.stats,
        },
        sim_error: block.tracking_error,
        stats: summary.stats,
        timings: summary.timings,
    })
}

/// The reference trajectory of a spec, evaluated exactly at any t (what the
/// study samples and what its simulation's feed-forward evaluates).
pub fn reference_trajectory(spec: &StudySpec) -> Result<PolynomialTrajectory> {
    PolynomialTrajectory::new(
        spec.profile,
        spec.q_start.as_slice(),
        spec.q_end.as_slice(),
        spec.duration,
    )
}
