//! `kinodyn study --no-plots`: the study's pipeline in blocks of
//! [`DEFAULT_BLOCK`] samples, each block appended to `trajectory.csv`,
//! `torques.csv` and `simulation.csv` as its results come, so memory stays
//! bounded however many samples there are. The files are byte for byte
//! those of the study in one block (with plots, `whole.rs`).

use super::columns::torques_header;
use super::progress::{FILES, Progress};
use crate::cmd::sim_csv::simulation_header;
use kinodyn::Model;
use kinodyn::io::columns::ColumnsWriter;
use kinodyn::io::trajectory_csv::trajectory_csv_header;
use kinodyn::study::{
    DEFAULT_BLOCK, ForcesBlock, StudyBlock, StudyObserver, StudySpec, StudyStage, StudySummary,
    TrajectoryBlock, run_study_observed,
};
use std::path::Path;
use std::time::Instant;

/// Runs the study of `spec` into `dir` (the three CSV files); returns its
/// summary and the time spent writing, s.
pub fn run(
    model: &Model,
    spec: &StudySpec,
    dir: &Path,
    progress: &Progress<'_>,
) -> anyhow::Result<(StudySummary, f64)> {
    let n = model.dof();
    let mut files = Files {
        n,
        samples: spec.samples,
        progress,
        trajectory: ColumnsWriter::create(
            &dir.join("trajectory.csv"),
            &trajectory_csv_header(model),
            1 + 4 * n,
            false,
        )?,
        torques: ColumnsWriter::create(
            &dir.join("torques.csv"),
            &torques_header(model),
            1 + 3 * n,
            false,
        )?,
        simulation: ColumnsWriter::create(
            &dir.join("simulation.csv"),
            &simulation_header(model, true),
            1 + 4 * n,
            false,
        )?,
        columns: Vec::new(),
        writing: 0.0,
    };
    let summary = run_study_observed(model, spec, DEFAULT_BLOCK, &mut files)?;
    let clock = Instant::now();
    files.trajectory.finish()?;
    files.torques.finish()?;
    files.simulation.finish()?;
    Ok((summary, files.writing + clock.elapsed().as_secs_f64()))
}

/// The three files, a block of rows at a time.
struct Files<'a> {
    n: usize,
    samples: usize,
    progress: &'a Progress<'a>,
    trajectory: ColumnsWriter,
    torques: ColumnsWriter,
    simulation: ColumnsWriter,
    /// A block's columns that the study does not store as columns: the
    /// difference of the methods' forces, the simulation's (stored by
    /// sample) transposed.
    columns: Vec<f64>,
    /// Time spent writing, s.
    writing: f64,
}

impl StudyObserver for Files<'_> {
    fn progress(&mut self, stage: StudyStage, fraction: f64) {
        self.progress.stage(stage, fraction);
    }

    fn trajectory_block(&mut self, b: &TrajectoryBlock) -> kinodyn::Result<()> {
        let clock = Instant::now();
        let (n, traj) = (self.n, &b.trajectory);
        let mut cols: Vec<&[f64]> = vec![traj.times()];
        cols.extend((0..n).map(|j| traj.q(j)));
        cols.extend((0..n).map(|j| traj.qd(j)));
        cols.extend((0..n).map(|j| traj.qdd(j)));
        cols.extend((0..n).map(|j| traj.jerk(j)));
        self.trajectory.write_rows(&cols)?;
        self.writing += clock.elapsed().as_secs_f64();
        Ok(())
    }

    fn forces_block(&mut self, b: &ForcesBlock) -> kinodyn::Result<()> {
        let clock = Instant::now();
        let n = self.n;
        self.columns.clear();
        self.columns.extend(
            b.tau_rnea
                .iter()
                .zip(b.tau_lagrange.iter())
                .map(|(r, l)| r - l),
        );
        let mut cols: Vec<&[f64]> = vec![b.trajectory.times()];
        cols.extend((0..n).map(|j| b.joint(&b.tau_rnea, j)));
        cols.extend((0..n).map(|j| b.joint(&b.tau_lagrange, j)));
        cols.extend(self.columns.chunks_exact(b.len()));
        self.torques.write_rows(&cols)?;
        self.writing += clock.elapsed().as_secs_f64();
        Ok(())
    }

    fn block_done(&mut self, b: &StudyBlock) -> kinodyn::Result<()> {
        let clock = Instant::now();
        let (n, len, sim) = (self.n, b.len(), &b.simulation);
        self.columns.clear();
        for flat in [&sim.q, &sim.qd, &sim.tau] {
            for j in 0..n {
                self.columns.extend((0..len).map(|k| flat[k * n + j]));
            }
        }
        let mut cols: Vec<&[f64]> = vec![&sim.times];
        cols.extend(self.columns.chunks_exact(len));
        cols.extend((0..n).map(|j| b.joint(&b.tracking_error, j)));
        self.simulation.write_rows(&cols)?;
        self.writing += clock.elapsed().as_secs_f64();
        let done = (b.first() + len) as f64 / self.samples as f64;
        self.progress.set(FILES, "files", done);
        Ok(())
    }
}
