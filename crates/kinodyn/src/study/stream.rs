//! The study in bounded memory: the same stages as [`super::run_study`],
//! a block of samples at a time. The simulation runs on its own thread a
//! block or two ahead; each block's trajectory, joint forces (both
//! methods), simulated samples and tracking errors are handed to a sink
//! (which writes them out) and then dropped, and the statistics are
//! accumulated as the blocks pass. The numbers are those of
//! [`super::run_study`], bit for bit, whatever the block size.

use super::{
    StudySpec, StudyStage, StudyStats, StudyStatsAccumulator, check_study, reference_trajectory,
    tracking_errors_into,
};
use crate::batch::{StatesMut, lagrange_batch, rnea_batch, trajectory_states};
use crate::error::{Error, Result};
use crate::model::Model;
use crate::simulation::{
    FeedForward, Integrator, Outputs, SimChunk, SimOptions, SimSummary, simulate_chunked,
};
use crate::trajectory::{SampledTrajectory, sample_range_into};
use std::sync::mpsc;
use std::time::Instant;

/// Samples per block of `kinodyn study` (about 6 MB of columns for a
/// 4-joint arm).
pub const DEFAULT_BLOCK: usize = 16_384;

/// One block of a streamed study: samples `first .. first + len` of every
/// per-sample quantity. Joint-major columns hold joint `j` at the block's
/// sample `k` at `x[j * len + k]`; the simulation's are flat by sample.
#[derive(Clone, Copy, Debug)]
pub struct StudyBlock<'a> {
    /// Index of the block's first sample.
    pub first: usize,
    /// The planned trajectory at the block's samples (its own times).
    pub trajectory: &'a SampledTrajectory,
    /// RNEA joint forces, joint-major.
    pub tau_rnea: &'a [f64],
    /// Euler–Lagrange joint forces, joint-major.
    pub tau_lagrange: &'a [f64],
    /// The simulation at the block's sample times.
    pub simulation: SimChunk<'a>,
    /// `q_simulated - q_planned`, joint-major.
    pub tracking_error: &'a [f64],
}

impl StudyBlock<'_> {
    /// Number of samples in the block.
    pub fn len(&self) -> usize {
        self.trajectory.len()
    }
    /// `true` for a block without samples (never handed to a sink).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Joint `j`'s values in a joint-major column of the block.
    pub fn joint<'b>(&self, column: &'b [f64], j: usize) -> &'b [f64] {
        let len = self.len();
        &column[j * len..(j + 1) * len]
    }
}

/// What a streamed study leaves once its blocks are handed over.
#[derive(Clone, Debug)]
pub struct StudySummary {
    /// The specification studied.
    pub spec: StudySpec,
    /// Number of samples.
    pub samples: usize,
    /// Summary statistics.
    pub stats: StudyStats,
    /// The simulation's step counters and limit events.
    pub simulation: SimSummary,
    /// Wall time of each stage, s, summed over the blocks (the simulation
    /// runs beside the others).
    pub timings: Vec<(StudyStage, f64)>,
}

/// A simulation block's samples, sent from the simulation thread.
#[derive(Default)]
struct SimBlock {
    first: usize,
    times: Vec<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    tau: Vec<f64>,
}

/// Runs the study of `spec` on `model` a block of `block` samples at a
/// time, handing each block to `sink` in order; memory is bounded by the
/// block size, not the number of samples. `progress(stage, fraction)` is
/// called from this thread and the simulation's. An error from `sink` stops
/// the study (the simulation thread too) and is returned; errors as
/// [`super::run_study`] otherwise.
pub fn run_study_streaming(
    model: &Model,
    spec: &StudySpec,
    block: usize,
    progress: &(dyn Fn(StudyStage, f64) + Sync),
    sink: &mut dyn FnMut(&StudyBlock<'_>) -> Result<()>,
) -> Result<StudySummary> {
    check_study(model, spec)?;
    if block == 0 {
        return Err(Error::InvalidArgument(
            "the study's block size must be > 0".into(),
        ));
    }
    let n = model.dof();
    let samples = spec.samples;
    let block = block.min(samples);
    let reference = reference_trajectory(spec)?;
    let mut options = SimOptions::new(
        Integrator::dormand_prince(spec.rtol, spec.atol),
        spec.duration,
    );
    // the trajectory's sample times (`Count` places them as `sample` does)
    options.outputs = Outputs::Count(samples);

    let (to_main, from_sim) = mpsc::sync_channel::<SimBlock>(2);
    let (to_sim, returned) = mpsc::channel::<SimBlock>();
    let mut timings = [0.0; 5];
    let mut stats = StudyStatsAccumulator::new(n);
    std::thread::scope(|s| -> Result<StudySummary> {
        let reference = &reference;
        let options = &options;
        let simulation = s.spawn(move || {
            progress(StudyStage::Simulation, 0.0);
            let clock = Instant::now();
            let mut controller = FeedForward::new(reference);
            let mut report = |f: f64| progress(StudyStage::Simulation, f);
            let mut send = |c: SimChunk<'_>| -> Result<()> {
                let mut b = returned.try_recv().unwrap_or_default();
                b.first = c.first;
                for (dst, src) in [
                    (&mut b.times, c.times),
                    (&mut b.q, c.q),
                    (&mut b.qd, c.qd),
                    (&mut b.tau, c.tau),
                ] {
                    dst.clear();
                    dst.extend_from_slice(src);
                }
                // the other side has stopped: stop too
                to_main.send(b).map_err(|_| Error::Interrupted)
            };
            let summary = simulate_chunked(
                model,
                &mut controller,
                spec.q_start.as_slice(),
                &vec![0.0; n],
                options,
                block,
                Some(&mut report),
                &mut send,
            );
            progress(StudyStage::Simulation, 1.0);
            summary.map(|s| (s, clock.elapsed().as_secs_f64()))
        });

        let mut traj = SampledTrajectory::zeros(n, block);
        let mut tau_rnea = vec![0.0; n * block];
        let mut tau_lagrange = vec![0.0; n * block];
        let mut error = vec![0.0; n * block];
        let mut lap = |stage: StudyStage, clock: &mut Instant| {
            timings[stage.index()] += clock.elapsed().as_secs_f64();
            *clock = Instant::now();
        };
        let mut first = 0;
        let outcome = (|| -> Result<()> {
            while first < samples {
                let len = block.min(samples - first);
                if traj.len() != len {
                    traj = SampledTrajectory::zeros(n, len);
                }
                let fraction = (first + len) as f64 / samples as f64;
                let mut clock = Instant::now();
                sample_range_into(reference, samples, first, &mut traj)?;
                progress(StudyStage::Trajectory, fraction);
                lap(StudyStage::Trajectory, &mut clock);
                let [q, qd, qdd] = trajectory_states(&traj);
                let tau = StatesMut::joint_major(&mut tau_rnea[..n * len], n);
                rnea_batch(model, q, qd, qdd, tau)?;
                progress(StudyStage::NewtonEuler, fraction);
                lap(StudyStage::NewtonEuler, &mut clock);
                let tau = StatesMut::joint_major(&mut tau_lagrange[..n * len], n);
                lagrange_batch(model, q, qd, qdd, tau)?;
                progress(StudyStage::Lagrange, fraction);
                lap(StudyStage::Lagrange, &mut clock);
                // the simulation thread ended early: its error is returned below
                let Ok(sim) = from_sim.recv() else {
                    return Ok(());
                };
                if sim.first != first || sim.times.len() != len {
                    return Err(Error::InvalidArgument(format!(
                        "the simulation sent samples {}..{}, the study expected {first}..{}",
                        sim.first,
                        sim.first + sim.times.len(),
                        first + len
                    )));
                }
                let mut clock = Instant::now();
                let error = &mut error[..n * len];
                tracking_errors_into(&traj, &sim.q, error);
                stats.add(&tau_rnea[..n * len], &tau_lagrange[..n * len], error);
                progress(StudyStage::Statistics, fraction);
                lap(StudyStage::Statistics, &mut clock);
                sink(&StudyBlock {
                    first,
                    trajectory: &traj,
                    tau_rnea: &tau_rnea[..n * len],
                    tau_lagrange: &tau_lagrange[..n * len],
                    simulation: SimChunk {
                        first,
                        times: &sim.times,
                        q: &sim.q,
                        qd: &sim.qd,
                        tau: &sim.tau,
                    },
                    tracking_error: error,
                })?;
                // the buffers go back to be refilled (the simulation may have ended)
                let _ = to_sim.send(sim);
                first += len;
            }
            Ok(())
        })();
        // on an error here, the simulation stops at its next block
        drop(from_sim);
        let simulated = simulation
            .join()
            .map_err(|_| Error::InvalidArgument("the simulation thread panicked".into()))?;
        outcome?;
        let (simulation, sim_s) = simulated?;
        if first < samples {
            return Err(Error::InvalidArgument(format!(
                "the simulation ended after {first} of {samples} samples"
            )));
        }
        timings[StudyStage::Simulation.index()] = sim_s;
        Ok(StudySummary {
            spec: spec.clone(),
            samples,
            stats: stats.finish(),
            simulation,
            timings: StudyStage::ALL.iter().copied().zip(timings).collect(),
        })
    })
}
