//! `kinodyn traj`: plan and sample a joint trajectory; summary or CSV file.

use super::fk::header;
use super::load_robot;
use crate::cli::{ProfileArg, TrajArgs};
use crate::output::{Display, Table, num, print, print_json};
use anyhow::{Context, bail};
use kinodyn::Model;
use kinodyn::io::{parse_joint_rates, parse_joint_vector};
use kinodyn::math::DVec;
use kinodyn::trajectory::{
    DurationSpec, JointTrajectory, PolynomialProfile, ProfileKind, SampledTrajectory,
    TrajectorySpec, plan,
};
use kinodyn::units::{Dimension, parse as parse_quantity};
use serde_json::json;

/// The report's motion on the built-in SCARA (shared/case-study/SCARA.md).
const SCARA_FROM: &str = "0,0,0,0";
const SCARA_TO: &str = "500mm,60deg,-30deg,-50mm";

pub fn run(args: &TrajArgs) -> anyhow::Result<()> {
    let model = load_robot(&args.robot)?;
    model.require_simple_joints("kinodyn traj")?;
    let builtin_scara = args.robot.robot == "scara";
    let joints = |flag: &str, text: &str| -> anyhow::Result<DVec> {
        let q = parse_joint_vector(text, &model).with_context(|| flag.to_string())?;
        if args.ignore_limits {
            model.check_q(q.as_slice())?;
        } else {
            model
                .check_q_limits(q.as_slice())
                .with_context(|| flag.to_string())?;
        }
        Ok(q)
    };
    let from = match (&args.from, builtin_scara) {
        (Some(t), _) => joints("--from", t)?,
        (None, true) => joints("--from", SCARA_FROM)?,
        (None, false) => joints("--from", &vec!["0"; model.dof()].join(","))?,
    };
    let to = match (&args.to, builtin_scara) {
        (Some(t), _) => joints("--to", t)?,
        (None, true) => joints("--to", SCARA_TO)?,
        (None, false) => bail!(
            "give the end configuration with --to (one value per joint: {})",
            model.joint_names()
        ),
    };
    let via = args
        .via
        .iter()
        .map(|v| joints("--via", v))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let profile = match args.profile {
        Some(ProfileArg::P4567) => ProfileKind::Polynomial(PolynomialProfile::Septic4567),
        Some(ProfileArg::P345) => ProfileKind::Polynomial(PolynomialProfile::Quintic345),
        Some(ProfileArg::Cubic) => ProfileKind::Polynomial(PolynomialProfile::Cubic),
        Some(ProfileArg::Lspb) => ProfileKind::Lspb,
        None if !via.is_empty() => ProfileKind::Polynomial(PolynomialProfile::Cubic),
        None => ProfileKind::Polynomial(PolynomialProfile::Septic4567),
    };
    let max_velocity = args
        .max_vel
        .as_deref()
        .map(|t| parse_joint_rates(t, &model, 1).context("--max-vel"))
        .transpose()?;
    let max_acceleration = args
        .max_acc
        .as_deref()
        .map(|t| parse_joint_rates(t, &model, 2).context("--max-acc"))
        .transpose()?;
    if profile == ProfileKind::Lspb && max_acceleration.is_none() {
        bail!(
            "--profile lspb needs --max-acc (one acceleration limit per joint, e.g. 2m/s^2,180deg/s^2,...)"
        );
    }
    // each limit > 0 (or inf), named by its flag and joint
    for (flag, limits) in [
        ("--max-vel", &max_velocity),
        ("--max-acc", &max_acceleration),
    ] {
        if let Some(v) = limits {
            if let Some((j, x)) = v.iter().enumerate().find(|(_, x)| x.is_nan() || **x <= 0.0) {
                bail!(
                    "{flag}: the limit of joint {} ({}) is {x}; limits must be > 0 (inf: no limit)",
                    j + 1,
                    model.joints()[j].name
                );
            }
        }
    }
    let limits_given = max_velocity.is_some() || max_acceleration.is_some();
    let duration = match args.duration.as_deref().map(str::trim) {
        Some("auto") => DurationSpec::Shortest,
        Some(text) => {
            let t = parse_quantity(text, Dimension::Time).context("--duration")?;
            if !(t.is_finite() && t > 0.0) {
                bail!("--duration must be > 0 s, got {text}");
            }
            DurationSpec::Fixed(t)
        }
        None if limits_given => DurationSpec::Shortest,
        None => DurationSpec::Fixed(1.0),
    };
    if args.samples < 2 {
        bail!(
            "--samples must be at least 2 (the start and the end), got {}",
            args.samples
        );
    }
    let samples = usize::try_from(args.samples).context("--samples")?;
    let mut spec = TrajectorySpec::new(from.clone(), to.clone(), profile, 1.0, samples);
    spec.via = via;
    spec.duration = duration;
    spec.max_velocity = max_velocity;
    spec.max_acceleration = max_acceleration;
    spec.cartesian = args.cartesian;
    spec.ik.respect_limits = !args.ignore_limits;
    let traj = plan(&model, &spec)?;

    if let Some(path) = &args.out {
        kinodyn::io::write_trajectory_csv(&traj, &model, path, args.force)?;
    }
    let kind = if args.cartesian {
        "Cartesian straight line"
    } else if !spec.via.is_empty() {
        "via points"
    } else {
        "joint space"
    };
    if args.output.json {
        let peaks = traj.peaks();
        let v = json!({
            "robot": model.name(),
            "profile": profile.name(),
            "path": kind,
            "duration": traj.duration(),
            "samples": traj.len(),
            "dt": traj.duration() / (traj.len() - 1) as f64,
            "from": from.as_slice(),
            "to": to.as_slice(),
            "via": spec.via.iter().map(|v| v.as_slice().to_vec()).collect::<Vec<_>>(),
            "joints": model.joints().iter().map(|j| j.name.clone()).collect::<Vec<_>>(),
            "peak_velocity": peaks.velocity,
            "peak_acceleration": peaks.acceleration,
            "peak_jerk": peaks.jerk,
            "out": args.out.as_ref().map(|p| p.display().to_string()),
        });
        return print_json(&v);
    }
    let mut s = String::new();
    if let Some(path) = &args.out {
        s += &format!(
            "wrote {} samples ({} s, {} columns, SI) to {}\n\n",
            traj.len(),
            traj.duration(),
            1 + 4 * model.dof(),
            path.display()
        );
    }
    s += &summary(&model, &traj, profile, kind, &spec, args.output.si);
    print(&s)
}

/// The aligned summary: duration, samples, and per joint start, end, peak |qd| and |qdd|.
fn summary(
    model: &Model,
    traj: &SampledTrajectory,
    profile: ProfileKind,
    kind: &str,
    spec: &TrajectorySpec,
    si: bool,
) -> String {
    let d = Display::new(si);
    let dt = traj.duration() / (traj.len() - 1) as f64;
    let mut s = format!(
        "{}: {kind} trajectory, profile {}\n",
        header(model),
        profile.name()
    );
    s += &format!(
        "duration {} s, {} samples, dt {} s{}\n\n",
        traj.duration(),
        traj.len(),
        dt,
        if spec.via.is_empty() {
            String::new()
        } else {
            format!(", {} via points", spec.via.len())
        }
    );
    let peaks = traj.peaks();
    let mut t = Table::new(["joint", "from", "to", "peak |qd|", "peak |qdd|"]);
    for (i, j) in model.joints().iter().enumerate() {
        let u = d.joint_unit(j.kind);
        let rate = |v: f64| d.joint(j.kind, v);
        let last = traj.len() - 1;
        t.row([
            j.name.clone(),
            format!("{} {u}", num(rate(traj.q(i)[0]), 4)),
            format!("{} {u}", num(rate(traj.q(i)[last]), 4)),
            format!("{} {u}/s", num(rate(peaks.velocity[i]), 4)),
            format!("{} {u}/s^2", num(rate(peaks.acceleration[i]), 4)),
        ]);
    }
    s += &t.render();
    s += &format!(
        "\nLengths in {}, angles in {}{}.\n",
        d.length_unit,
        d.angle_unit(),
        if si { "" } else { " (--si for m and rad)" }
    );
    s
}
