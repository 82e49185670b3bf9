//! `kinodyn study`: the report's case study end to end, written to a folder.
//!
//! Files: `trajectory.csv`, `torques.csv`, `simulation.csv`, `summary.json`,
//! and plots `trajectory`, `torques` (the report's Fig. 6) and `tracking` as
//! PNG and SVG. Everything is written into `<out>.partial-<pid>` first and
//! renamed to `<out>` at the end, so an interrupted run never leaves a
//! half-written `<out>`.
//!
//! The study itself is the library's pipeline
//! ([`kinodyn::study::run_study_observed`]); this command is one of two
//! observers of it, which only write and report: `whole.rs` keeps the study
//! as one block of every sample and writes the files and plots, `stream.rs`
//! (`--no-plots`) appends each block of [`kinodyn::study::DEFAULT_BLOCK`]
//! samples to the files in bounded memory. `folder.rs` stages the folder,
//! `progress.rs` is the bar both observers advance.

mod columns;
mod folder;
mod progress;
mod stream;
mod whole;

pub use folder::abandon_on_interrupt;

use super::fk::header;
use super::load_robot;
use super::sim_csv::effort_unit;
use crate::cli::{ProfileArg, StudyArgs};
use crate::output::{Table, num, print, print_json, sci};
use anyhow::Context;
use kinodyn::Model;
use kinodyn::io::parse_joint_vector;
use kinodyn::study::{StudySpec, StudySummary, check_study};
use kinodyn::trajectory::PolynomialProfile;
use kinodyn::units::{Dimension, parse};
use progress::Progress;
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
    let bar = super::progress_bar();
    let progress = Progress::new(&bar, !args.no_plots);
    let staging = folder::Staging::create(&out, &bar)?;
    let base = super::model_dir(&args.robot.robot);
    let dir = staging.dir();
    // Without plots nothing needs every sample at once: the study streams
    // its blocks to the files in bounded memory. The plots need whole
    // columns: the study runs as one block, kept in memory.
    let done = if args.no_plots {
        stream::run(&model, &spec, dir, &progress).map(|(s, files_s)| (s, files_s, 0.0))
    } else {
        whole::run(&model, &spec, base, dir, &progress)
    };
    let (outcome, files_s, plots_s) = match done {
        Ok(done) => done,
        Err(e) => {
            // nothing half-written is left behind
            drop(staging);
            bar.finish_and_clear();
            return Err(e);
        }
    };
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

/// This process's peak resident memory, bytes (Linux: `VmHWM`).
fn peak_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

fn summary_json(
    model: &Model,
    r: &StudySummary,
    files_s: f64,
    plots_s: f64,
    total_s: f64,
) -> serde_json::Value {
    let s = &r.stats;
    let mut timings = serde_json::Map::new();
    for (stage, secs) in &r.timings {
        timings.insert(stage.name().to_string(), json!(secs));
    }
    timings.insert("files".into(), json!(files_s));
    timings.insert("plots".into(), json!(plots_s));
    timings.insert("total".into(), json!(total_s));
    let st = &r.simulation.stats;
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
            "limit_events": r.simulation.events.len(),
        },
        "wall_time_s": timings,
        "peak_memory_bytes": peak_rss_bytes(),
    })
}

fn summary_text(
    model: &Model,
    r: &StudySummary,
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
    let st = &r.simulation.stats;
    text += &format!(
        "\nsimulation: Dormand-Prince 5(4), rtol {:.0e}, atol {:.0e}: {} steps accepted, {} rejected, {} limit events\n",
        r.spec.rtol,
        r.spec.atol,
        st.accepted,
        st.rejected,
        r.simulation.events.len()
    );
    let mut tt = Table::new(["stage", "wall time [ms]"]);
    for (stage, secs) in &r.timings {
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
