//! `kinodyn study`: the report's case study end to end, written to a folder.
//!
//! Files: `trajectory.csv`, `torques.csv`, `simulation.csv`, `summary.json`,
//! and plots `trajectory`, `torques` (the report's Fig. 6) and `tracking` as
//! PNG and SVG. Everything is written into `<out>.partial-<pid>` first and
//! renamed to `<out>` at the end, so an interrupted run never leaves a
//! half-written `<out>`.

use super::fk::header;
use super::load_robot;
use super::sim_csv::{effort_unit, tau_name, write_simulation_csv};
use crate::cli::{ProfileArg, StudyArgs};
use crate::output::{Table, num, print, print_json, sci};
use anyhow::Context;
use kinodyn::Model;
use kinodyn::batch::{lagrange_batch, rnea_batch};
use kinodyn::io::columns::{SharedColumns, write_columns_csv_shared};
use kinodyn::io::parse_joint_vector;
use kinodyn::io::trajectory_csv::write_trajectory_csv;
use kinodyn::simulation::{SimResult, StepStats};
use kinodyn::study::{
    StudyReport, StudySpec, StudyStage, StudyStats, StudySummary, check_study, joint_force_columns,
    plan_study, simulate_study, study_statistics, tracking_errors,
};
use kinodyn::trajectory::PolynomialProfile;
use kinodyn::trajectory::SampledTrajectory;
use kinodyn::units::{Dimension, parse};
use kinodyn_viz::{
    BitmapPool, Compared, DEFAULT_HEIGHT, DEFAULT_WIDTH, Figure, Panel, Series, SeriesStyle,
    comparison_figure, write_both_pooled,
};
use serde_json::json;
use std::path::Path;
use std::time::Instant;

/// The study's specification from the command line (defaults: SCARA.md).
fn spec_from_args(model: &Model, args: &StudyArgs) -> anyhow::Result<StudySpec> {
    let mut spec = StudySpec::report();
    if model.dof() != spec.q_start.len() && (args.from.is_none() || args.to.is_none()) {
        anyhow::bail!(
            "model `{}` has {} joints: give --from and --to (the default motion is the report's, for its 4-joint SCARA)",
            model.name(),
            model.dof()
        );
    }
    if let Some(f) = &args.from {
        spec.q_start = parse_joint_vector(f, model).context("--from")?;
    }
    if let Some(t) = &args.to {
        spec.q_end = parse_joint_vector(t, model).context("--to")?;
    }
    spec.profile = match args.profile {
        ProfileArg::P4567 => PolynomialProfile::Septic4567,
        ProfileArg::P345 => PolynomialProfile::Quintic345,
        ProfileArg::Cubic => PolynomialProfile::Cubic,
        ProfileArg::Lspb => anyhow::bail!(
            "--profile lspb: the study needs a profile with continuous acceleration (4567, 345 or cubic); use `kinodyn traj` for LSPB"
        ),
    };
    if let Some(d) = &args.duration {
        spec.duration = parse(d, Dimension::Time).context("--duration")?;
        if !(spec.duration.is_finite() && spec.duration > 0.0) {
            anyhow::bail!("--duration must be > 0 s, got {d}");
        }
    }
    if args.samples < 2 {
        anyhow::bail!(
            "--samples must be at least 2 (the start and the end), got {}",
            args.samples
        );
    }
    spec.samples = args.samples as usize;
    Ok(spec)
}

/// A progress bar on stderr (hidden when stderr is not a terminal).
pub(super) fn progress_bar() -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(1000);
    let style = indicatif::ProgressStyle::with_template(
        "{spinner} {msg:<12} [{bar:40}] {percent:>3}%  {elapsed_precise}",
    )
    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
    .progress_chars("=> ");
    bar.set_style(style);
    bar
}

pub fn run(args: &StudyArgs) -> anyhow::Result<()> {
    let started = Instant::now();
    let model = load_robot(&args.robot)?;
    model.require_simple_joints("kinodyn study")?;
    let spec = spec_from_args(&model, args)?;
    let out = args.out.clone();
    if out.exists() && !out.is_dir() {
        anyhow::bail!(
            "--out {}: a file of that name exists; --out names the folder the study writes",
            out.display()
        );
    }
    if out.exists() {
        let non_empty = std::fs::read_dir(&out)
            .map(|mut d| d.next().is_some())
            .unwrap_or(true);
        if non_empty && !args.force {
            anyhow::bail!(
                "{} exists and is not empty; pass --force to replace it (or --out another folder)",
                out.display()
            );
        }
    }
    check_study(&model, &spec)?;
    if !args.no_plots && spec.samples > 1_000_001 {
        // about 650 bytes per sample for a 4-joint arm, measured
        let bytes = spec.samples as f64 * (60.0 + 150.0 * model.dof() as f64);
        crate::output::warn(&format!(
            "the plots need all {} samples in memory at once (about {:.1} GB); --no-plots streams the files in bounded memory",
            spec.samples,
            bytes / 1e9
        ));
    }
    let bar = progress_bar();
    let progress = Progress::new(&bar, !args.no_plots);
    let staging = super::study_folder::Staging::create(&out, &bar)?;
    let base = super::model_dir(&args.robot.robot);
    let dir = staging.dir();
    // Without plots nothing needs every sample at once: the study streams
    // its blocks to the files in bounded memory. The plots need whole
    // columns: the study is kept in memory.
    let done = if args.no_plots {
        super::study_stream::stream_pipeline(&model, &spec, dir, &progress)
            .map(|(s, files_s)| (Finished::Streamed(Box::new(s)), files_s, 0.0))
    } else {
        pipeline(&model, &spec, base, dir, &progress)
            .map(|(r, files_s, plots_s)| (Finished::Whole(Box::new(r)), files_s, plots_s))
    };
    let (finished, files_s, plots_s) = match done {
        Ok(done) => done,
        Err(e) => {
            // nothing half-written is left behind
            drop(staging);
            bar.finish_and_clear();
            return Err(e);
        }
    };
    let outcome = finished.outcome();
    let summary = summary_json(
        &model,
        &outcome,
        files_s,
        plots_s,
        started.elapsed().as_secs_f64(),
    );
    let text = serde_json::to_string_pretty(&summary)? + "\n";
    let written = std::fs::write(dir.join("summary.json"), text).context("writing summary.json");
    if let Err(e) = written {
        drop(staging);
        bar.finish_and_clear();
        return Err(e);
    }
    staging.commit(args.force)?;
    bar.finish_and_clear();
    if args.json {
        return print_json(&summary);
    }
    print(&summary_text(
        &model,
        &outcome,
        &out,
        files_s,
        plots_s,
        started.elapsed().as_secs_f64(),
        args.no_plots,
    ))
}

/// The study's results, kept whole (with plots) or streamed (without).
enum Finished {
    Whole(Box<StudyReport>),
    Streamed(Box<StudySummary>),
}

/// What the summary reports, from either kind of run.
struct Outcome<'a> {
    spec: &'a StudySpec,
    samples: usize,
    stats: &'a StudyStats,
    steps: StepStats,
    events: usize,
    timings: &'a [(StudyStage, f64)],
}

impl Finished {
    fn outcome(&self) -> Outcome<'_> {
        match self {
            Finished::Whole(r) => Outcome {
                spec: &r.spec,
                samples: r.samples(),
                stats: &r.stats,
                steps: r.simulation.stats,
                events: r.simulation.events.len(),
                timings: &r.timings,
            },
            Finished::Streamed(s) => Outcome {
                spec: &s.spec,
                samples: s.samples,
                stats: &s.stats,
                steps: s.simulation.stats,
                events: s.simulation.events.len(),
                timings: &s.timings,
            },
        }
    }
}

/// This process's peak resident memory, bytes (Linux: `VmHWM`).
fn peak_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// The progress bar over every part of the run: the five stages (some of
/// which overlap), the files and the plots, each counting 1.
pub(super) struct Progress<'a> {
    bar: &'a indicatif::ProgressBar,
    parts: std::sync::Mutex<[f64; 7]>,
}

/// The bar's part for the CSV files and for the plots.
pub(super) const FILES: usize = 5;
const PLOTS: usize = 6;

impl<'a> Progress<'a> {
    fn new(bar: &'a indicatif::ProgressBar, plots: bool) -> Self {
        let mut parts = [0.0; 7];
        if !plots {
            parts[PLOTS] = 1.0;
        }
        Progress {
            bar,
            parts: std::sync::Mutex::new(parts),
        }
    }
    /// Part `part` is `fraction` done; the bar shows `name`.
    pub(super) fn set(&self, part: usize, name: &str, fraction: f64) {
        let done = {
            let mut parts = self.parts.lock().unwrap_or_else(|e| e.into_inner());
            parts[part] = fraction.clamp(0.0, 1.0);
            parts.iter().sum::<f64>()
        };
        self.bar.set_message(name.to_string());
        self.bar
            .set_position((1000.0 * done / self.parts_len()) as u64);
    }
    pub(super) fn stage(&self, stage: StudyStage, fraction: f64) {
        self.set(stage.index(), stage.name(), fraction);
    }
    /// One more of `of` tasks of `part` (files or plots) is done.
    fn task_done(&self, part: usize, of: usize) {
        let f = self.parts.lock().map_or(0.0, |p| p[part]) + 1.0 / of as f64;
        self.set(part, if part == FILES { "files" } else { "plots" }, f);
    }
    fn parts_len(&self) -> f64 {
        7.0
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

type Task<'scope> = std::thread::ScopedJoinHandle<'scope, anyhow::Result<()>>;

/// Runs the study's stages and writes every file into `dir` as soon as its
/// data exist: the simulation (one core) runs beside the inverse-dynamics
/// stages; `trajectory.csv` and the motion plot start once the trajectory
/// is sampled, `torques.csv`, the force plot and the viewer once both
/// methods' forces are known, `simulation.csv` and the tracking plot after
/// the statistics. Returns the report and the wall time from the first to
/// the last file and plot written (s). (Without plots the study streams
/// instead: `study_stream.rs`.)
fn pipeline(
    model: &Model,
    spec: &StudySpec,
    base: Option<&Path>,
    dir: &Path,
    progress: &Progress<'_>,
) -> anyhow::Result<(StudyReport, f64, f64)> {
    let n = model.dof();
    let mut timings = Vec::new();
    let planned = std::sync::OnceLock::new();

    let files = std::sync::Mutex::new(Span::default());
    let figures = std::sync::Mutex::new(Span::default());
    let tau_rnea = std::sync::OnceLock::new();
    let tau_lagrange = std::sync::OnceLock::new();
    let tracking = std::sync::OnceLock::new();
    // the figures' bitmaps, reused when one figure ends before another starts
    let pool = &BitmapPool::new();
    // the text of the columns two CSV files share
    let shared = &SharedColumns::new();
    let (files_ref, figures_ref) = (&files, &figures);
    // `work` timed into the span of its kind, and counted on the bar
    let timed = move |part: usize, of: usize, work: &dyn Fn() -> anyhow::Result<()>| {
        let start = Instant::now();
        let r = work();
        let span = if part == FILES {
            files_ref
        } else {
            figures_ref
        };
        span.lock()
            .unwrap_or_else(|e| e.into_inner())
            .add(start, Instant::now());
        progress.task_done(part, of);
        r
    };
    // 3 CSV files; 3 figures and the robot views
    let (n_files, n_plots) = (3, 4);
    let simulated = std::thread::scope(|s| -> anyhow::Result<_> {
        let mut tasks: Vec<(&str, Task<'_>)> = Vec::new();
        // The stills need only the model and the two poses: they are drawn
        // on the other core while the trajectory is sampled, and written
        // with the viewer once the forces are known.
        let stills = s.spawn(move || render_stills(model, spec, base));
        progress.stage(StudyStage::Trajectory, 0.0);
        let clock = Instant::now();
        let plan = plan_study(spec)?;
        timings.push((StudyStage::Trajectory, clock.elapsed().as_secs_f64()));
        progress.stage(StudyStage::Trajectory, 1.0);
        let (reference, traj) = {
            let p = planned.get_or_init(|| plan);
            (&p.0, &p.1)
        };
        let simulation = s.spawn(move || {
            progress.stage(StudyStage::Simulation, 0.0);
            let clock = Instant::now();
            let sim = simulate_study(model, spec, reference, traj, &mut |f| {
                progress.stage(StudyStage::Simulation, f)
            });
            progress.stage(StudyStage::Simulation, 1.0);
            sim.map(|sim| (sim, clock.elapsed().as_secs_f64()))
        });
        tasks.push((
            "trajectory.csv",
            s.spawn(move || {
                timed(FILES, n_files, &|| {
                    write_trajectory_csv(traj, model, &dir.join("trajectory.csv"), false)?;
                    Ok(())
                })
            }),
        ));
        tasks.push((
            "trajectory plot",
            s.spawn(move || {
                timed(PLOTS, n_plots, &|| {
                    plot(&motion_figure(model, traj, spec), dir, "trajectory", pool)
                })
            }),
        ));

        progress.stage(StudyStage::NewtonEuler, 0.0);
        let clock = Instant::now();
        let rnea = joint_force_columns(model, traj, rnea_batch)?;
        let rnea: &[f64] = tau_rnea.get_or_init(|| rnea);
        timings.push((StudyStage::NewtonEuler, clock.elapsed().as_secs_f64()));
        progress.stage(StudyStage::NewtonEuler, 1.0);
        progress.stage(StudyStage::Lagrange, 0.0);
        let clock = Instant::now();
        let lagrange = joint_force_columns(model, traj, lagrange_batch)?;
        let lagrange: &[f64] = tau_lagrange.get_or_init(|| lagrange);
        timings.push((StudyStage::Lagrange, clock.elapsed().as_secs_f64()));
        progress.stage(StudyStage::Lagrange, 1.0);
        let forces = Forces {
            times: traj.times(),
            rnea,
            lagrange,
            samples: traj.len(),
        };
        tasks.push((
            "torques.csv",
            s.spawn(move || {
                timed(FILES, n_files, &|| {
                    write_torques_csv(model, &forces, dir, shared)
                })
            }),
        ));
        tasks.push((
            "torques plot",
            s.spawn(move || timed(PLOTS, n_plots, &|| plot_torques(model, &forces, dir, pool))),
        ));
        tasks.push((
            "robot views",
            s.spawn(move || {
                let stills = stills
                    .join()
                    .map_err(|_| anyhow::anyhow!("the stills thread panicked"))??;
                timed(PLOTS, n_plots, &|| {
                    write_robot_views(model, traj, &forces, dir, &stills)
                })
            }),
        ));

        let (simulation, sim_s) = simulation
            .join()
            .map_err(|_| anyhow::anyhow!("the simulation thread panicked"))??;
        timings.push((StudyStage::Simulation, sim_s));
        progress.stage(StudyStage::Statistics, 0.0);
        let clock = Instant::now();
        let sim_error = tracking_errors(traj, &simulation);
        let stats = study_statistics(n, rnea, lagrange, &sim_error);
        timings.push((StudyStage::Statistics, clock.elapsed().as_secs_f64()));
        progress.stage(StudyStage::Statistics, 1.0);
        let (simulation, sim_error, stats) = {
            let t = tracking.get_or_init(|| (simulation, sim_error, stats));
            (&t.0, &t.1, &t.2)
        };
        let samples = traj.len();
        tasks.push((
            "simulation.csv",
            s.spawn(move || {
                timed(FILES, n_files, &|| {
                    let errors: Vec<&[f64]> = (0..n)
                        .map(|j| &sim_error[j * samples..(j + 1) * samples])
                        .collect();
                    write_simulation_csv(
                        model,
                        simulation,
                        Some(&errors),
                        &dir.join("simulation.csv"),
                        false,
                        Some(shared),
                    )
                })
            }),
        ));
        tasks.push((
            "tracking plot",
            s.spawn(move || {
                timed(PLOTS, n_plots, &|| {
                    plot(
                        &tracking_figure(model, simulation, sim_error, stats),
                        dir,
                        "tracking",
                        pool,
                    )
                })
            }),
        ));
        for (what, task) in tasks {
            task.join()
                .map_err(|_| anyhow::anyhow!("the {what} thread panicked"))??;
        }
        Ok(())
    });
    simulated?;
    let (_, trajectory) = planned
        .into_inner()
        .ok_or_else(|| anyhow::anyhow!("the study ended without a trajectory"))?;
    let (simulation, sim_error, stats) = tracking
        .into_inner()
        .ok_or_else(|| anyhow::anyhow!("the study ended without a simulation"))?;
    let take = |cell: std::sync::OnceLock<Vec<f64>>| {
        cell.into_inner()
            .ok_or_else(|| anyhow::anyhow!("the study ended without its joint forces"))
    };
    let report = StudyReport::from_parts(
        spec.clone(),
        trajectory,
        take(tau_rnea)?,
        take(tau_lagrange)?,
        simulation,
        sim_error,
        stats,
        timings,
    );
    let files_s = files.into_inner().map_or(0.0, |s| s.secs());
    let plots_s = figures.into_inner().map_or(0.0, |s| s.secs());
    Ok((report, files_s, plots_s))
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

/// `torques.csv`'s header: `t [s]`, then per joint its RNEA forces, its
/// Euler–Lagrange forces, their difference (`tau2 theta2 rnea [N m]`).
pub(super) fn torques_header(model: &Model) -> String {
    let mut header = vec!["t [s]".to_string()];
    for label in ["rnea", "lagrange", "difference"] {
        for (j, joint) in model.joints().iter().enumerate() {
            header.push(format!(
                "{} {} {label} [{}]",
                tau_name(j, joint.kind),
                joint.name,
                effort_unit(joint.kind)
            ));
        }
    }
    header.join(",")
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

/// The simulation's tracking error per joint.
fn tracking_figure<'a>(
    model: &Model,
    simulation: &'a SimResult,
    sim_error: &'a [f64],
    stats: &StudyStats,
) -> Figure<'a> {
    let samples = simulation.times.len();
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
                    &simulation.times[..],
                    &sim_error[j * samples..(j + 1) * samples],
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

fn summary_json(
    model: &Model,
    r: &Outcome<'_>,
    files_s: f64,
    plots_s: f64,
    total_s: f64,
) -> serde_json::Value {
    let s = &r.stats;
    let mut timings = serde_json::Map::new();
    for (stage, secs) in r.timings {
        timings.insert(stage.name().to_string(), json!(secs));
    }
    timings.insert("files".into(), json!(files_s));
    timings.insert("plots".into(), json!(plots_s));
    timings.insert("total".into(), json!(total_s));
    let st = &r.steps;
    json!({
        "robot": model.name(),
        "joints": model.joints().iter().map(|j| j.name.clone()).collect::<Vec<_>>(),
        "effort_units": model.joints().iter().map(|j| effort_unit(j.kind)).collect::<Vec<_>>(),
        "profile": r.spec.profile.name(),
        "from": r.spec.q_start.as_slice(),
        "to": r.spec.q_end.as_slice(),
        "duration": r.spec.duration,
        "samples": r.samples,
        "dt": r.spec.duration / (r.samples - 1) as f64,
        "peak_abs_tau": {"rnea": s.peak_abs_tau_rnea, "lagrange": s.peak_abs_tau_lagrange},
        "rms_tau": {"rnea": s.rms_tau_rnea, "lagrange": s.rms_tau_lagrange},
        "max_abs_difference": s.max_abs_difference,
        "max_tracking_error": s.max_tracking_error,
        "simulation": {
            "integrator": "Dormand-Prince 5(4), dense output",
            "rtol": r.spec.rtol,
            "atol": r.spec.atol,
            "steps_accepted": st.accepted,
            "steps_rejected": st.rejected,
            "limit_events": r.events,
        },
        "wall_time_s": timings,
        "peak_memory_bytes": peak_rss_bytes(),
    })
}

fn summary_text(
    model: &Model,
    r: &Outcome<'_>,
    out: &Path,
    files_s: f64,
    plots_s: f64,
    total_s: f64,
    streamed: bool,
) -> String {
    let s = &r.stats;
    let mut text = format!(
        "{}: {} profile, {} s, {} samples (dt = {} s)\n\n",
        header(model),
        r.spec.profile.name(),
        r.spec.duration,
        r.samples,
        r.spec.duration / (r.samples - 1) as f64
    );
    let mut t = Table::new([
        "joint",
        "unit",
        "peak |tau| RNEA",
        "peak |tau| Lagrange",
        "RMS RNEA",
        "RMS Lagrange",
        "max |difference|",
        "max tracking error",
    ]);
    for (j, joint) in model.joints().iter().enumerate() {
        t.row([
            joint.name.clone(),
            effort_unit(joint.kind).to_string(),
            num(s.peak_abs_tau_rnea[j], 6),
            num(s.peak_abs_tau_lagrange[j], 6),
            num(s.rms_tau_rnea[j], 6),
            num(s.rms_tau_lagrange[j], 6),
            sci(s.max_abs_difference[j]),
            format!("{} {}", sci(s.max_tracking_error[j]), joint.kind.si_unit()),
        ]);
    }
    text += &t.render();
    let st = &r.steps;
    text += &format!(
        "\nsimulation: Dormand-Prince 5(4), rtol {:.0e}, atol {:.0e}: {} steps accepted, {} rejected, {} limit events\n",
        r.spec.rtol, r.spec.atol, st.accepted, st.rejected, r.events
    );
    let mut tt = Table::new(["stage", "wall time [ms]"]);
    for (stage, secs) in r.timings {
        tt.row([stage.name().to_string(), num(secs * 1e3, 1)]);
    }
    tt.row(["files".to_string(), num(files_s * 1e3, 1)]);
    tt.row(["plots".to_string(), num(plots_s * 1e3, 1)]);
    tt.row(["total".to_string(), num(total_s * 1e3, 1)]);
    text += "\n";
    text += &tt.render();
    if let Some(bytes) = peak_rss_bytes() {
        text += &format!("peak memory: {:.0} MB\n", bytes as f64 / 1e6);
    }
    let files = if streamed {
        "trajectory.csv, torques.csv, simulation.csv, summary.json (streamed, no plots)"
    } else {
        "trajectory.csv, torques.csv, simulation.csv, summary.json, trajectory/torques/tracking .png and .svg, viewer.html, initial.png, final.png"
    };
    text += &format!("\nwrote {}/: {files}\n", out.display());
    text
}
