//! `kinodyn study --no-plots`: the study a block of samples at a time
//! ([`kinodyn::study::run_study_streaming`]), each block appended to
//! `trajectory.csv`, `torques.csv` and `simulation.csv` as it is computed,
//! so memory stays bounded however many samples there are. The files are
//! byte for byte those of the run that keeps every sample (with plots).

use super::sim_csv::simulation_header;
use super::study::{FILES, Progress, torques_header};
use kinodyn::Model;
use kinodyn::io::columns::ColumnsWriter;
use kinodyn::io::trajectory_csv::trajectory_csv_header;
use kinodyn::study::{DEFAULT_BLOCK, StudyBlock, StudySpec, StudySummary, run_study_streaming};
use std::path::Path;
use std::time::Instant;

/// Runs the study of `spec` into `dir` (the three CSV files); returns its
/// summary and the time spent writing, s.
pub fn stream_pipeline(
    model: &Model,
    spec: &StudySpec,
    dir: &Path,
    progress: &Progress<'_>,
) -> anyhow::Result<(StudySummary, f64)> {
    let n = model.dof();
    let mut trajectory = ColumnsWriter::create(
        &dir.join("trajectory.csv"),
        &trajectory_csv_header(model),
        1 + 4 * n,
        false,
    )?;
    let mut torques = ColumnsWriter::create(
        &dir.join("torques.csv"),
        &torques_header(model),
        1 + 3 * n,
        false,
    )?;
    let mut simulation = ColumnsWriter::create(
        &dir.join("simulation.csv"),
        &simulation_header(model, true),
        1 + 4 * n,
        false,
    )?;
    let mut columns = BlockColumns::default();
    let mut writing = 0.0;
    let samples = spec.samples;
    let mut sink = |b: &StudyBlock<'_>| -> kinodyn::Result<()> {
        let clock = Instant::now();
        columns.fill(n, b);
        let t = b.trajectory.times();
        let traj = b.trajectory;
        let mut cols: Vec<&[f64]> = vec![t];
        cols.extend((0..n).map(|j| traj.q(j)));
        cols.extend((0..n).map(|j| traj.qd(j)));
        cols.extend((0..n).map(|j| traj.qdd(j)));
        cols.extend((0..n).map(|j| traj.jerk(j)));
        trajectory.write_rows(&cols)?;
        let mut cols: Vec<&[f64]> = vec![t];
        cols.extend((0..n).map(|j| b.joint(b.tau_rnea, j)));
        cols.extend((0..n).map(|j| b.joint(b.tau_lagrange, j)));
        cols.extend(columns.difference.chunks_exact(b.len()));
        torques.write_rows(&cols)?;
        let mut cols: Vec<&[f64]> = vec![b.simulation.times];
        cols.extend(columns.simulated.chunks_exact(b.len()));
        cols.extend((0..n).map(|j| b.joint(b.tracking_error, j)));
        simulation.write_rows(&cols)?;
        writing += clock.elapsed().as_secs_f64();
        progress.set(FILES, "files", (b.first + b.len()) as f64 / samples as f64);
        Ok(())
    };
    let summary = run_study_streaming(
        model,
        spec,
        DEFAULT_BLOCK,
        &|stage, f| progress.stage(stage, f),
        &mut sink,
    )?;
    let clock = Instant::now();
    trajectory.finish()?;
    torques.finish()?;
    simulation.finish()?;
    Ok((summary, writing + clock.elapsed().as_secs_f64()))
}

/// A block's columns that are not stored as columns: the simulation's
/// (stored by sample) and the difference of the methods' forces.
#[derive(Default)]
struct BlockColumns {
    /// `q`, `qd`, then the applied forces, one column per joint each.
    simulated: Vec<f64>,
    /// `tau_rnea - tau_lagrange` per joint.
    difference: Vec<f64>,
}

impl BlockColumns {
    fn fill(&mut self, n: usize, b: &StudyBlock<'_>) {
        let len = b.len();
        self.simulated.clear();
        for flat in [b.simulation.q, b.simulation.qd, b.simulation.tau] {
            for j in 0..n {
                self.simulated.extend((0..len).map(|k| flat[k * n + j]));
            }
        }
        self.difference.clear();
        self.difference
            .extend(b.tau_rnea.iter().zip(b.tau_lagrange).map(|(r, l)| r - l));
    }
}
