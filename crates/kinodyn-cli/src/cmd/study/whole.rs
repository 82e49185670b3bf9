//! `kinodyn study` with plots: the study's pipeline as one block of every
//! sample ([`whole_block`]), whose results this observer keeps to write
//! every file and plot as soon as its data exist, each on its own thread:
//! the robot's stills from the start (they need only the two poses),
//! `trajectory.csv` and the motion plot once the trajectory is sampled,
//! `torques.csv`, the force plot and the viewer once both methods' forces
//! are known (while the simulation still runs on its thread),
//! `simulation.csv` once the block is done and the tracking plot once the
//! statistics are final.

use super::columns::torques_header;
use super::progress::{FILES, PLOTS, Progress};
use crate::cmd::sim_csv::{effort_unit, tau_name, write_simulation_csv};
use anyhow::Context;
use kinodyn::Model;
use kinodyn::io::columns::{SharedColumns, write_columns_csv_shared};
use kinodyn::io::trajectory_csv::write_trajectory_csv;
use kinodyn::study::{
    ForcesBlock, StudyBlock, StudyObserver, StudySpec, StudyStage, StudyStats, StudySummary,
    TrajectoryBlock, run_study_observed, whole_block,
};
use kinodyn::trajectory::SampledTrajectory;
use kinodyn_viz::{
    BitmapPool, Compared, DEFAULT_HEIGHT, DEFAULT_WIDTH, Figure, Panel, Series, SeriesStyle,
    comparison_figure, write_both_pooled,
};
use std::path::Path;
use std::sync::{Arc, Mutex};
use std::thread::{Scope, ScopedJoinHandle};
use std::time::Instant;

/// The CSV files (trajectory, torques, simulation) and the plots (three
/// figures and the robot views), for the bar's counts.
const N_FILES: usize = 3;
const N_PLOTS: usize = 4;

/// Runs the study of `spec` into `dir`, every file and plot; returns its
/// summary and the wall time from the first to the last file and from the
/// first to the last plot written (s).
pub fn run(
    model: &Model,
    spec: &StudySpec,
    base: Option<&Path>,
    dir: &Path,
    progress: &Progress<'_>,
) -> anyhow::Result<(StudySummary, f64, f64)> {
    let outputs = Outputs {
        model,
        spec,
        dir,
        progress,
        pool: BitmapPool::new(),
        shared: SharedColumns::new(),
        files: Mutex::default(),
        plots: Mutex::default(),
    };
    let summary = std::thread::scope(|s| -> anyhow::Result<StudySummary> {
        let mut observer = Keep {
            scope: s,
            outputs: &outputs,
            stills: Some(s.spawn(move || render_stills(model, spec, base))),
            tasks: Vec::new(),
            done: None,
        };
        // on an error the scope waits for the tasks under way, whose results
        // do not matter then
        let summary = run_study_observed(model, spec, whole_block(spec), &mut observer)?;
        let block = observer
            .done
            .take()
            .context("the study ended without its samples")?;
        let stats = summary.stats.clone();
        observer.spawn("tracking plot", PLOTS, move |o| {
            o.plot(&tracking_figure(o.model, &block, &stats), "tracking")
        });
        for (what, task) in observer.tasks {
            task.join()
                .map_err(|_| anyhow::anyhow!("the {what} thread panicked"))??;
        }
        Ok(summary)
    })?;
    let secs = |span: Mutex<Span>| span.into_inner().map_or(0.0, |s| s.secs());
    Ok((summary, secs(outputs.files), secs(outputs.plots)))
}

/// What every writing task needs.
struct Outputs<'a> {
    model: &'a Model,
    spec: &'a StudySpec,
    dir: &'a Path,
    progress: &'a Progress<'a>,
    /// The figures' bitmaps, reused when one figure ends before another starts.
    pool: BitmapPool,
    /// The text of the columns two CSV files share.
    shared: SharedColumns,
    /// When the files were written, and the plots.
    files: Mutex<Span>,
    plots: Mutex<Span>,
}

impl Outputs<'_> {
    /// `work`, one of the tasks of `part` (files or plots): timed into the
    /// span of its kind and counted on the bar.
    fn timed(&self, part: usize, work: impl FnOnce() -> anyhow::Result<()>) -> anyhow::Result<()> {
        let start = Instant::now();
        let r = work();
        let (span, of) = if part == FILES {
            (&self.files, N_FILES)
        } else {
            (&self.plots, N_PLOTS)
        };
        span.lock()
            .unwrap_or_else(|e| e.into_inner())
            .add(start, Instant::now());
        self.progress.task_done(part, of);
        r
    }

    /// A figure as `<dir>/<name>.png` and `.svg`.
    fn plot(&self, figure: &Figure<'_>, name: &str) -> anyhow::Result<()> {
        plot(figure, self.dir, name, &self.pool)
    }
}

/// When the writing tasks of one kind (files or plots) started and ended.
#[derive(Default)]
struct Span {
    first: Option<Instant>,
    last: Option<Instant>,
}

impl Span {
    fn add(&mut self, start: Instant, end: Instant) {
        self.first = Some(self.first.map_or(start, |f| f.min(start)));
        self.last = Some(self.last.map_or(end, |l| l.max(end)));
    }
    fn secs(&self) -> f64 {
        match (self.first, self.last) {
            (Some(f), Some(l)) => (l - f).as_secs_f64(),
            _ => 0.0,
        }
    }
}

type Task<'scope> = ScopedJoinHandle<'scope, anyhow::Result<()>>;

/// The observer that keeps the study's one block and starts the writing
/// tasks in `scope` as its parts come.
struct Keep<'s, 'e> {
    scope: &'s Scope<'s, 'e>,
    outputs: &'e Outputs<'e>,
    /// The stills, drawn while the study runs.
    stills: Option<ScopedJoinHandle<'s, anyhow::Result<Stills>>>,
    tasks: Vec<(&'static str, Task<'s>)>,
    /// The complete block, for the tracking plot.
    done: Option<StudyBlock>,
}

impl<'s, 'e> Keep<'s, 'e> {
    /// Starts `work`, a task of `part` (files or plots) named `what`.
    fn spawn(
        &mut self,
        what: &'static str,
        part: usize,
        work: impl FnOnce(&Outputs<'e>) -> anyhow::Result<()> + Send + 's,
    ) {
        let outputs = self.outputs;
        let task = self
            .scope
            .spawn(move || outputs.timed(part, || work(outputs)));
        self.tasks.push((what, task));
    }

    /// Refuses a block that is not every sample (the plots need them all).
    fn whole(&self, first: usize, len: usize) -> kinodyn::Result<()> {
        let samples = self.outputs.spec.samples;
        if first != 0 || len != samples {
            return Err(kinodyn::Error::InvalidArgument(format!(
                "the plots need the study in one block of {samples} samples, got samples {first}..{}",
                first + len
            )));
        }
        Ok(())
    }
}

impl StudyObserver for Keep<'_, '_> {
    fn progress(&mut self, stage: StudyStage, fraction: f64) {
        self.outputs.progress.stage(stage, fraction);
    }

    fn trajectory_block(&mut self, b: &TrajectoryBlock) -> kinodyn::Result<()> {
        self.whole(b.first, b.len())?;
        let traj = Arc::clone(&b.trajectory);
        self.spawn("trajectory.csv", FILES, move |o| {
            write_trajectory_csv(&traj, o.model, &o.dir.join("trajectory.csv"), false)?;
            Ok(())
        });
        let traj = Arc::clone(&b.trajectory);
        self.spawn("trajectory plot", PLOTS, move |o| {
            o.plot(&motion_figure(o.model, &traj, o.spec), "trajectory")
        });
        Ok(())
    }

    fn forces_block(&mut self, b: &ForcesBlock) -> kinodyn::Result<()> {
        self.whole(b.first, b.len())?;
        let forces = b.clone();
        self.spawn("torques.csv", FILES, move |o| {
            write_torques_csv(o.model, &Forces::of(&forces), o.dir, &o.shared)
        });
        let forces = b.clone();
        self.spawn("torques plot", PLOTS, move |o| {
            plot_torques(o.model, &Forces::of(&forces), o.dir, &o.pool)
        });
        let forces = b.clone();
        let stills = self.stills.take();
        self.spawn("robot views", PLOTS, move |o| {
            let stills = stills
                .context("the stills were taken before")?
                .join()
                .map_err(|_| anyhow::anyhow!("the stills thread panicked"))??;
            write_robot_views(
                o.model,
                &forces.trajectory,
                &Forces::of(&forces),
                o.dir,
                &stills,
            )
        });
        Ok(())
    }

    fn block_done(&mut self, b: &StudyBlock) -> kinodyn::Result<()> {
        self.whole(b.first(), b.len())?;
        let block = b.clone();
        self.spawn("simulation.csv", FILES, move |o| {
            let n = o.model.dof();
            let errors: Vec<&[f64]> = (0..n)
                .map(|j| block.joint(&block.tracking_error, j))
                .collect();
            write_simulation_csv(
                o.model,
                block.simulation.chunk(0),
                Some(&errors),
                &o.dir.join("simulation.csv"),
                false,
                Some(&o.shared),
            )
        });
        self.done = Some(b.clone());
        Ok(())
    }
}

/// Both methods' joint forces at the samples, joint-major.
#[derive(Clone, Copy)]
struct Forces<'a> {
    times: &'a [f64],
    rnea: &'a [f64],
    lagrange: &'a [f64],
    samples: usize,
}

impl<'a> Forces<'a> {
    fn of(b: &'a ForcesBlock) -> Self {
        Forces {
            times: b.trajectory.times(),
            rnea: &b.tau_rnea,
            lagrange: &b.tau_lagrange,
            samples: b.len(),
        }
    }
    fn rnea(&self, j: usize) -> &'a [f64] {
        &self.rnea[j * self.samples..(j + 1) * self.samples]
    }
    fn lagrange(&self, j: usize) -> &'a [f64] {
        &self.lagrange[j * self.samples..(j + 1) * self.samples]
    }
}

/// A figure as `<dir>/<name>.png` and `.svg`, drawn in a buffer of `pool`.
fn plot(figure: &Figure<'_>, dir: &Path, name: &str, pool: &BitmapPool) -> anyhow::Result<()> {
    write_both_pooled(figure, &dir.join(name), DEFAULT_WIDTH, DEFAULT_HEIGHT, pool)?;
    Ok(())
}

/// `torques.csv`: time, then both methods' forces and their difference per
/// joint; the time and Newton–Euler columns' text shared with
/// `simulation.csv` (its applied forces are the same numbers).
fn write_torques_csv(
    model: &Model,
    r: &Forces<'_>,
    dir: &Path,
    shared: &SharedColumns,
) -> anyhow::Result<()> {
    let n = model.dof();
    let diffs: Vec<Vec<f64>> = (0..n)
        .map(|j| {
            r.rnea(j)
                .iter()
                .zip(r.lagrange(j))
                .map(|(a, b)| a - b)
                .collect()
        })
        .collect();
    let mut cols: Vec<&[f64]> = vec![r.times];
    for get in 0..3 {
        for j in 0..n {
            cols.push(match get {
                0 => r.rnea(j),
                1 => r.lagrange(j),
                _ => &diffs[j],
            });
        }
    }
    let which: Vec<usize> = (0..=n).collect();
    write_columns_csv_shared(
        &dir.join("torques.csv"),
        &torques_header(model),
        &cols,
        Some((shared, &which)),
        false,
    )?;
    Ok(())
}

/// The robot's meshes and its initial and final stills as PNG bytes.
struct Stills {
    meshes: crate::scene::LinkMeshes,
    pngs: Vec<(&'static str, Vec<u8>)>,
}

/// The meshes and the stills `initial.png` and `final.png` (the report's Fig. 4).
fn render_stills(model: &Model, spec: &StudySpec, base: Option<&Path>) -> anyhow::Result<Stills> {
    let meshes = crate::scene::robot_meshes(model, base)?;
    let names = ["initial.png", "final.png"];
    let views: Vec<_> = [(&spec.q_start, "initial"), (&spec.q_end, "final")]
        .into_iter()
        .map(|(q, when)| {
            crate::scene::still_scene(
                model,
                &meshes,
                q.as_slice(),
                &format!("{}: {when} pose", model.name()),
                crate::scene::CameraView::Iso,
            )
        })
        .collect();
    let scenes: Vec<_> = views.iter().map(|(s, c)| (s, c)).collect();
    // both in the same buffers
    let pngs = names
        .into_iter()
        .zip(kinodyn_viz::render_scene_pngs(&scenes, 1200, 900)?)
        .collect();
    Ok(Stills { meshes, pngs })
}

/// The viewer page (at most 1001 frames, every one a sample time, with the
/// joint forces of both methods) and the stills drawn earlier.
fn write_robot_views(
    model: &Model,
    trajectory: &SampledTrajectory,
    r: &Forces<'_>,
    dir: &Path,
    stills: &Stills,
) -> anyhow::Result<()> {
    for (name, png) in &stills.pngs {
        // The whole folder is renamed into place at the end: no temporary name here.
        std::fs::write(dir.join(name), png).with_context(|| format!("writing {name}"))?;
    }
    let frames = crate::scene::frame_indices(trajectory.len(), 1001);
    let pick = |v: &[f64]| -> Vec<f64> { frames.iter().map(|&k| v[k]).collect() };
    let plots = model
        .joints()
        .iter()
        .enumerate()
        .map(|(j, joint)| kinodyn_viz::ViewerPlot {
            title: format!("{} {}: RNEA", tau_name(j, joint.kind), joint.name),
            unit: effort_unit(joint.kind).to_string(),
            values: pick(r.rnea(j)),
            second: Some(("Euler–Lagrange".to_string(), pick(r.lagrange(j)))),
        })
        .collect();
    let scene = crate::scene::viewer_scene(model, &stills.meshes, trajectory, &frames, plots);
    kinodyn_viz::write_viewer(&scene, &dir.join("viewer.html"))?;
    Ok(())
}

/// The planned motion: position, velocity and acceleration of every joint.
fn motion_figure<'a>(model: &Model, traj: &'a SampledTrajectory, spec: &StudySpec) -> Figure<'a> {
    let t = traj.times();
    let mut panels = Vec::new();
    for (j, joint) in model.joints().iter().enumerate() {
        let u = joint.kind.si_unit();
        for (what, y, unit) in [
            ("position", traj.q(j), u.to_string()),
            ("velocity", traj.qd(j), format!("{u}/s")),
            ("acceleration", traj.qdd(j), format!("{u}/s^2")),
        ] {
            panels.push(Panel::new(
                format!("{} {what}", joint.name),
                format!("{} [{unit}]", joint.name),
                vec![Series::new(joint.name.clone(), t, y, SeriesStyle::solid(j))],
            ));
        }
    }
    let profile = spec.profile.name();
    Figure::new(
        format!("Planned motion ({profile} profile, {} samples)", traj.len()),
        "t [s]",
        panels,
        3,
    )
}

fn figure_columns(model: &Model) -> usize {
    if model.dof() > 1 { 2 } else { 1 }
}

/// The report's Fig. 6: both methods' joint forces, and their difference,
/// as `<dir>/torques.png` and `.svg`.
fn plot_torques(
    model: &Model,
    r: &Forces<'_>,
    dir: &Path,
    pool: &BitmapPool,
) -> anyhow::Result<()> {
    let names: Vec<String> = model
        .joints()
        .iter()
        .enumerate()
        .map(|(j, jt)| tau_name(j, jt.kind))
        .collect();
    let quantities: Vec<Compared> = model
        .joints()
        .iter()
        .enumerate()
        .map(|(j, jt)| Compared {
            name: &names[j],
            unit: effort_unit(jt.kind),
            a: r.lagrange(j),
            b: r.rnea(j),
        })
        .collect();
    let figure = comparison_figure(
        "Joint forces and torques: Euler–Lagrange vs Newton–Euler (RNEA)",
        "t [s]",
        r.times,
        "Euler–Lagrange",
        "RNEA",
        &quantities,
        figure_columns(model),
    )?;
    plot(&figure, dir, "torques", pool)
}

/// The simulation's tracking error per joint, over the one block of every sample.
fn tracking_figure<'a>(model: &Model, block: &'a StudyBlock, stats: &StudyStats) -> Figure<'a> {
    let panels: Vec<Panel> = model
        .joints()
        .iter()
        .enumerate()
        .map(|(j, joint)| {
            let mut p = Panel::new(
                format!("{}: simulated - planned", joint.name),
                format!("error [{}]", joint.kind.si_unit()),
                vec![Series::new(
                    joint.name.clone(),
                    &block.simulation.times[..],
                    block.joint(&block.tracking_error, j),
                    SeriesStyle::solid(j),
                )],
            );
            p.y_ticks = kinodyn_viz::TickFormat::Scientific;
            p.note = Some(format!("max |error| = {:.1e}", stats.max_tracking_error[j]));
            p
        })
        .collect();
    Figure::new(
        "Forward simulation driven by the feed-forward torques (Dormand–Prince): tracking error",
        "t [s]",
        panels,
        figure_columns(model),
    )
}
