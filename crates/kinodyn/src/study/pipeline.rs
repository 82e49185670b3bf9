//! The study's one pipeline: its stages run a block of samples at a time,
//! and a [`StudyObserver`] is handed each block's results as they come.
//!
//! For every block the calling thread samples the trajectory, computes the
//! joint forces by RNEA and by Euler–Lagrange (on rayon's pool), then takes
//! the block's samples from the simulation, which runs on its own thread a
//! few blocks ahead, and derives the tracking errors and the statistics.
//! The observer sees the trajectory as soon as it is sampled
//! ([`StudyObserver::trajectory_block`]), the forces as soon as both methods
//! have run ([`StudyObserver::forces_block`]) and the complete block last
//! ([`StudyObserver::block_done`]), all on the calling thread.
//!
//! The block size sets how the pipeline is used. A block of
//! [`DEFAULT_BLOCK`] samples keeps memory bounded however many samples
//! there are, as long as the observer lets go of each block (it writes it
//! out). A block of every sample ([`whole_block`]) hands each stage's
//! results over once, whole, which is what plots need, and lets an observer
//! start on the trajectory while the forces are computed and on the forces
//! while the simulation ends ([`super::run_study`] is this use). The
//! numbers are the same, bit for bit, whatever the block size.
//!
//! The block's buffers are shared with the observer through [`Arc`]s: an
//! observer that keeps a block clones them, and the pipeline fills new
//! buffers for the next block; an observer that does not keep them leaves
//! the pipeline to refill the same buffers, so nothing is allocated after
//! the first block.

use super::{
    StudySpec, StudyStage, StudyStats, StudyStatsAccumulator, check_study, reference_trajectory,
    tracking_errors_into,
};
use crate::batch::{StatesMut, lagrange_batch, rnea_batch, trajectory_states};
use crate::error::{Error, Result};
use crate::model::Model;
use crate::simulation::{
    FeedForward, Integrator, Outputs, SimChunk, SimOptions, SimSummary, simulate_chunked,
    simulate_with_progress,
};
use crate::trajectory::{SampledTrajectory, sample_range_into};
use std::collections::VecDeque;
use std::sync::{Arc, mpsc};
use std::time::Instant;

/// Samples per block of a study in bounded memory (about 6 MB of columns
/// for a 4-joint arm).
pub const DEFAULT_BLOCK: usize = 16_384;

/// The block size that runs `spec` as a single block of every sample.
pub fn whole_block(spec: &StudySpec) -> usize {
    spec.samples.max(1)
}

/// Blocks of simulated samples in circulation between the simulation
/// thread and the pipeline: the simulation runs at most this many blocks,
/// less the one being studied, ahead. (A study in one block simulates
/// into the block's own buffers.)
const SIMULATION_BLOCKS: usize = 4;

/// What a study's observer is told, in this order for each block:
/// [`trajectory_block`](Self::trajectory_block),
/// [`forces_block`](Self::forces_block), [`block_done`](Self::block_done),
/// with [`progress`](Self::progress) in between. Every method is called on
/// the thread that runs the study. An error from a method stops the study
/// (its simulation thread too) and is what the study returns.
///
/// The blocks' columns are [`Arc`]s: clone one to keep it beyond the call.
pub trait StudyObserver {
    /// `stage` is `fraction` done (0 when it starts, 1 when it ends). The
    /// simulation's progress is forwarded from its thread between stages.
    fn progress(&mut self, stage: StudyStage, fraction: f64) {
        let _ = (stage, fraction);
    }

    /// The planned trajectory at the block's samples, just sampled.
    fn trajectory_block(&mut self, block: &TrajectoryBlock) -> Result<()> {
        let _ = block;
        Ok(())
    }

    /// Both methods' joint forces at the block's samples, just computed.
    fn forces_block(&mut self, block: &ForcesBlock) -> Result<()> {
        let _ = block;
        Ok(())
    }

    /// The whole block: the trajectory, the forces, the simulated samples
    /// and the tracking errors (the statistics include it now).
    fn block_done(&mut self, block: &StudyBlock) -> Result<()> {
        let _ = block;
        Ok(())
    }
}

/// Samples `first .. first + len` of the planned trajectory.
#[derive(Clone, Debug)]
pub struct TrajectoryBlock {
    /// Index of the block's first sample.
    pub first: usize,
    /// The planned trajectory at the block's samples (its own times).
    pub trajectory: Arc<SampledTrajectory>,
}

impl TrajectoryBlock {
    /// Number of samples in the block.
    pub fn len(&self) -> usize {
        self.trajectory.len()
    }
    /// `true` for a block without samples (never handed to an observer).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Both methods' joint forces at samples `first .. first + len`, in
/// joint-major columns: joint `j` at the block's sample `k` is
/// `x[j * len + k]` ([`ForcesBlock::joint`]).
#[derive(Clone, Debug)]
pub struct ForcesBlock {
    /// Index of the block's first sample.
    pub first: usize,
    /// The planned trajectory the forces are computed along.
    pub trajectory: Arc<SampledTrajectory>,
    /// RNEA joint forces (N or N m), joint-major.
    pub tau_rnea: Arc<[f64]>,
    /// Euler–Lagrange joint forces, joint-major.
    pub tau_lagrange: Arc<[f64]>,
}

impl ForcesBlock {
    /// Number of samples in the block.
    pub fn len(&self) -> usize {
        self.trajectory.len()
    }
    /// `true` for a block without samples (never handed to an observer).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Joint `j`'s values in a joint-major column of the block.
    pub fn joint<'b>(&self, column: &'b [f64], j: usize) -> &'b [f64] {
        joint_of(column, self.len(), j)
    }
}

/// The simulation at a block's sample times, stored flat by sample as in
/// [`crate::simulation::SimResult`]: joint `j` at the block's sample `k` is
/// `q[k * dof + j]`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SimSamples {
    /// Output times, s (the trajectory's sample times).
    pub times: Vec<f64>,
    /// Joint positions per sample.
    pub q: Vec<f64>,
    /// Joint velocities per sample.
    pub qd: Vec<f64>,
    /// The feed-forward forces applied, per sample.
    pub tau: Vec<f64>,
}

impl SimSamples {
    /// The samples as a [`SimChunk`] whose first sample is `first`.
    pub fn chunk(&self, first: usize) -> SimChunk<'_> {
        SimChunk {
            first,
            times: &self.times,
            q: &self.q,
            qd: &self.qd,
            tau: &self.tau,
        }
    }
}

/// One block of a study, complete: the block's trajectory and forces, the
/// simulation at its sample times (flat by sample) and the tracking error
/// (joint-major, [`StudyBlock::joint`]).
#[derive(Clone, Debug)]
pub struct StudyBlock {
    /// The trajectory and both methods' forces, as [`StudyObserver::forces_block`] had them.
    pub forces: ForcesBlock,
    /// The simulation at the block's sample times.
    pub simulation: Arc<SimSamples>,
    /// `q_simulated - q_planned`, joint-major.
    pub tracking_error: Arc<[f64]>,
}

impl StudyBlock {
    /// Index of the block's first sample.
    pub fn first(&self) -> usize {
        self.forces.first
    }
    /// Number of samples in the block.
    pub fn len(&self) -> usize {
        self.forces.len()
    }
    /// `true` for a block without samples (never handed to an observer).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Joint `j`'s values in a joint-major column of the block.
    pub fn joint<'b>(&self, column: &'b [f64], j: usize) -> &'b [f64] {
        self.forces.joint(column, j)
    }
}

fn joint_of(column: &[f64], len: usize, j: usize) -> &[f64] {
    &column[j * len..(j + 1) * len]
}

/// What a study leaves once its blocks are handed over.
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
    /// runs beside the others), without the observer's time.
    pub timings: Vec<(StudyStage, f64)>,
}

/// What the simulation thread sends: its progress and its blocks.
enum FromSimulation {
    Progress(f64),
    Block(usize, SimSamples),
}

/// The pipeline's end of the simulation thread's channel: blocks that
/// arrive while progress is forwarded wait here until they are wanted.
struct Simulated {
    from: mpsc::Receiver<FromSimulation>,
    waiting: VecDeque<(usize, SimSamples)>,
}

impl Simulated {
    /// Forwards the simulation's progress so far to `observer`.
    fn forward_progress(&mut self, observer: &mut dyn StudyObserver) {
        while let Ok(message) = self.from.try_recv() {
            self.take(message, observer);
        }
    }

    /// The next block of simulated samples, forwarding progress while it
    /// waits; `None` once the simulation has ended without it.
    fn next(&mut self, observer: &mut dyn StudyObserver) -> Option<(usize, SimSamples)> {
        loop {
            if let Some(block) = self.waiting.pop_front() {
                return Some(block);
            }
            let message = self.from.recv().ok()?;
            self.take(message, observer);
        }
    }

    fn take(&mut self, message: FromSimulation, observer: &mut dyn StudyObserver) {
        match message {
            FromSimulation::Progress(f) => observer.progress(StudyStage::Simulation, f),
            FromSimulation::Block(first, samples) => self.waiting.push_back((first, samples)),
        }
    }
}

/// `slot`'s values to overwrite, `size` of them: its own buffer when nobody
/// else holds it, a new one otherwise.
fn writable(slot: &mut Arc<[f64]>, size: usize) -> &mut [f64] {
    if slot.len() != size || Arc::get_mut(slot).is_none() {
        *slot = vec![0.0; size].into();
    }
    // unique now: nothing is copied
    Arc::make_mut(slot)
}

/// `slot`'s trajectory buffer to overwrite, for `len` samples of `n` joints.
fn writable_trajectory(
    slot: &mut Arc<SampledTrajectory>,
    n: usize,
    len: usize,
) -> &mut SampledTrajectory {
    if slot.len() != len || Arc::get_mut(slot).is_none() {
        *slot = Arc::new(SampledTrajectory::zeros(n, len));
    }
    Arc::make_mut(slot)
}

/// Runs the study of `spec` on `model` a block of `block` samples at a
/// time (see the module docs: [`DEFAULT_BLOCK`] for bounded memory,
/// [`whole_block`] for one block of every sample), telling `observer` each
/// block's results in order. The statistics are those of every sample, bit
/// for bit whatever the block size.
///
/// Errors: an invalid spec (sizes, limits, durations, tolerances), a block
/// size of 0, a model whose mass matrix is singular, a simulation that
/// fails (the error says when and why), or an error of the observer.
pub fn run_study_observed(
    model: &Model,
    spec: &StudySpec,
    block: usize,
    observer: &mut dyn StudyObserver,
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

    let (to_pipeline, from_simulation) = mpsc::channel::<FromSimulation>();
    let (to_simulation, buffers) = mpsc::channel::<SimSamples>();
    for _ in 0..SIMULATION_BLOCKS {
        // the receiver is alive: this cannot fail
        let _ = to_simulation.send(SimSamples::default());
    }
    let mut timings = [0.0; 5];
    let mut stats = StudyStatsAccumulator::new(n);
    std::thread::scope(|s| -> Result<StudySummary> {
        let reference = &reference;
        let options = &options;
        observer.progress(StudyStage::Simulation, 0.0);
        let simulation = s.spawn(move || {
            let clock = Instant::now();
            let to_pipeline = &to_pipeline;
            let mut controller = FeedForward::new(reference);
            let mut report = |f: f64| {
                // a pipeline that has stopped no longer listens
                let _ = to_pipeline.send(FromSimulation::Progress(f));
            };
            let mut send = |c: SimChunk<'_>| -> Result<()> {
                // the pipeline has stopped: stop too
                let mut b = buffers.recv().map_err(|_| Error::Interrupted)?;
                for (dst, src) in [
                    (&mut b.times, c.times),
                    (&mut b.q, c.q),
                    (&mut b.qd, c.qd),
                    (&mut b.tau, c.tau),
                ] {
                    dst.clear();
                    dst.extend_from_slice(src);
                }
                to_pipeline
                    .send(FromSimulation::Block(c.first, b))
                    .map_err(|_| Error::Interrupted)
            };
            let summary = if block == samples {
                // one block: the simulation's own buffers become it, uncopied
                simulate_with_progress(
                    model,
                    &mut controller,
                    spec.q_start.as_slice(),
                    &vec![0.0; n],
                    options,
                    Some(&mut report),
                )
                .and_then(|r| {
                    let summary = SimSummary {
                        samples: r.len(),
                        events: r.events,
                        stats: r.stats,
                    };
                    let all = SimSamples {
                        times: r.times,
                        q: r.q,
                        qd: r.qd,
                        tau: r.tau,
                    };
                    to_pipeline
                        .send(FromSimulation::Block(0, all))
                        .map_err(|_| Error::Interrupted)?;
                    Ok(summary)
                })
            } else {
                simulate_chunked(
                    model,
                    &mut controller,
                    spec.q_start.as_slice(),
                    &vec![0.0; n],
                    options,
                    block,
                    Some(&mut report),
                    &mut send,
                )
            };
            summary.map(|s| (s, clock.elapsed().as_secs_f64()))
        });

        let mut simulated = Simulated {
            from: from_simulation,
            waiting: VecDeque::new(),
        };
        let empty = || -> Arc<[f64]> { Arc::new([]) };
        let mut traj = Arc::new(SampledTrajectory::zeros(n, 0));
        let (mut tau_rnea, mut tau_lagrange, mut error) = (empty(), empty(), empty());
        let mut lap = |stage: StudyStage, clock: &mut Instant| {
            timings[stage.index()] += clock.elapsed().as_secs_f64();
            *clock = Instant::now();
        };
        let mut first = 0;
        let outcome = (|| -> Result<()> {
            while first < samples {
                let len = block.min(samples - first);
                let fraction = (first + len) as f64 / samples as f64;
                let starts = |stage: StudyStage, observer: &mut dyn StudyObserver| {
                    if first == 0 {
                        observer.progress(stage, 0.0);
                    }
                };

                starts(StudyStage::Trajectory, observer);
                let mut clock = Instant::now();
                sample_range_into(
                    reference,
                    samples,
                    first,
                    writable_trajectory(&mut traj, n, len),
                )?;
                lap(StudyStage::Trajectory, &mut clock);
                observer.progress(StudyStage::Trajectory, fraction);
                simulated.forward_progress(observer);
                observer.trajectory_block(&TrajectoryBlock {
                    first,
                    trajectory: Arc::clone(&traj),
                })?;

                starts(StudyStage::NewtonEuler, observer);
                let mut clock = Instant::now();
                let [q, qd, qdd] = trajectory_states(&traj);
                let tau = writable(&mut tau_rnea, n * len);
                rnea_batch(model, q, qd, qdd, StatesMut::joint_major(tau, n))?;
                lap(StudyStage::NewtonEuler, &mut clock);
                observer.progress(StudyStage::NewtonEuler, fraction);
                starts(StudyStage::Lagrange, observer);
                let mut clock = Instant::now();
                let tau = writable(&mut tau_lagrange, n * len);
                lagrange_batch(model, q, qd, qdd, StatesMut::joint_major(tau, n))?;
                lap(StudyStage::Lagrange, &mut clock);
                observer.progress(StudyStage::Lagrange, fraction);
                simulated.forward_progress(observer);
                let forces = ForcesBlock {
                    first,
                    trajectory: Arc::clone(&traj),
                    tau_rnea: Arc::clone(&tau_rnea),
                    tau_lagrange: Arc::clone(&tau_lagrange),
                };
                observer.forces_block(&forces)?;

                // the simulation thread ended early: its error is returned below
                let Some((sim_first, sim)) = simulated.next(observer) else {
                    return Ok(());
                };
                if sim_first != first || sim.times.len() != len {
                    return Err(Error::InvalidArgument(format!(
                        "the simulation sent samples {sim_first}..{}, the study expected {first}..{}",
                        sim_first + sim.times.len(),
                        first + len
                    )));
                }
                starts(StudyStage::Statistics, observer);
                let mut clock = Instant::now();
                let e = writable(&mut error, n * len);
                tracking_errors_into(&traj, &sim.q, e);
                stats.add(&tau_rnea, &tau_lagrange, e);
                lap(StudyStage::Statistics, &mut clock);
                observer.progress(StudyStage::Statistics, fraction);
                let sim = Arc::new(sim);
                observer.block_done(&StudyBlock {
                    forces,
                    simulation: Arc::clone(&sim),
                    tracking_error: Arc::clone(&error),
                })?;
                // the buffers go back to be refilled, new ones if the observer
                // keeps them (the simulation may have ended: nobody to send to)
                let _ = to_simulation.send(Arc::try_unwrap(sim).unwrap_or_default());
                first += len;
            }
            Ok(())
        })();
        // on an error here, the simulation stops at its next block
        drop(to_simulation);
        simulated.forward_progress(observer);
        drop(simulated);
        let finished = simulation
            .join()
            .map_err(|_| Error::InvalidArgument("the simulation thread panicked".into()))?;
        outcome?;
        let (simulation, sim_s) = finished?;
        if first < samples {
            return Err(Error::InvalidArgument(format!(
                "the simulation ended after {first} of {samples} samples"
            )));
        }
        observer.progress(StudyStage::Simulation, 1.0);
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
