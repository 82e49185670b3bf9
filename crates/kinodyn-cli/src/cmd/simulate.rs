//! `kinodyn simulate`: forward simulation under a torque file, a tracking
//! controller or no torque; summary, JSON and a CSV file.

use super::fk::header;
use super::load_robot;
use super::progress_bar;
use super::sim_csv::{
    all_samples, coordinate_columns, effort_unit, velocity_columns, write_simulation_csv,
};
use crate::cli::{ControllerArg, IntegratorArg, SimulateArgs};
use crate::output::{Display, Table, num, print, print_json, sci};
use anyhow::{Context, bail};
use kinodyn::Model;
use kinodyn::io::trajectory_csv::{read_time_series_csv, read_trajectory_csv};
use kinodyn::io::{parse_joint_rates, parse_joint_vector};
use kinodyn::simulation::{
    ComputedTorque, Controller, FeedForward, Integrator, LimitEventKind, LimitSide, Outputs, Pd,
    SeriesInterpolation, SimOptions, SimResult, TorqueSeries, ZeroTorque, simulate_with_progress,
};
use kinodyn::trajectory::{JointTrajectory, SampledTrajectory, TrajectoryPoint};
use kinodyn::units::{Dimension, parse as parse_quantity};
use serde_json::json;

/// Default step of the fixed-step integrators, s.
const DEFAULT_DT: f64 = 1e-3;
/// Default tolerances of Dormand-Prince.
const DEFAULT_RTOL: f64 = 1e-9;
const DEFAULT_ATOL: f64 = 1e-12;
/// Default natural frequency of computed torque, rad/s.
const DEFAULT_OMEGA: f64 = 20.0;

/// What drives the robot, as given on the command line.
enum Input {
    Passive,
    Torques(TorqueSeries),
    Track(SampledTrajectory),
}

/// Gains: one value for every joint or one per joint, plain SI numbers.
fn parse_gains(flag: &str, text: &str, n: usize) -> anyhow::Result<Vec<f64>> {
    let values = text
        .split(',')
        .map(|s| {
            let s = s.trim();
            s.parse::<f64>()
                .map_err(|_| anyhow::anyhow!("{flag}: `{s}` is not a number"))
        })
        .collect::<anyhow::Result<Vec<f64>>>()?;
    if let Some(g) = values.iter().find(|g| !(g.is_finite() && **g >= 0.0)) {
        bail!("{flag}: gains must be finite and >= 0, got {g}");
    }
    match values.len() {
        1 => Ok(vec![values[0]; n]),
        m if m == n => Ok(values),
        m => bail!("{flag} has {m} gains: give one for all joints or one per joint ({n})"),
    }
}

/// A positive time with units (`--duration`, `--dt`).
fn positive_time(flag: &str, text: &str) -> anyhow::Result<f64> {
    let t = parse_quantity(text, Dimension::Time).with_context(|| flag.to_string())?;
    if !(t.is_finite() && t > 0.0) {
        bail!("{flag} must be > 0 s, got {text}");
    }
    Ok(t)
}

fn positive_tolerance(flag: &str, v: Option<f64>, default: f64) -> anyhow::Result<f64> {
    let v = v.unwrap_or(default);
    if !(v.is_finite() && v > 0.0) {
        // as short as typed: 0, -1e-9, NaN
        let shown = if v == 0.0 || !v.is_finite() {
            format!("{v}")
        } else {
            format!("{v:e}")
        };
        bail!("{flag} must be finite and > 0, got {shown}");
    }
    Ok(v)
}

fn integrator(args: &SimulateArgs) -> anyhow::Result<Integrator> {
    let dp = args.integrator == IntegratorArg::Dp;
    if dp && args.dt.is_some() {
        bail!(
            "--dt is the step of --integrator rk4 or euler; dp chooses its steps from --rtol and --atol"
        );
    }
    if !dp && (args.rtol.is_some() || args.atol.is_some()) {
        bail!("--rtol and --atol apply to --integrator dp; rk4 and euler take a fixed --dt");
    }
    let dt = match &args.dt {
        Some(text) => positive_time("--dt", text)?,
        None => DEFAULT_DT,
    };
    let integrator = match args.integrator {
        IntegratorArg::Dp => Integrator::dormand_prince(
            positive_tolerance("--rtol", args.rtol, DEFAULT_RTOL)?,
            positive_tolerance("--atol", args.atol, DEFAULT_ATOL)?,
        ),
        IntegratorArg::Rk4 => Integrator::Rk4 { dt },
        IntegratorArg::Euler => Integrator::SemiImplicitEuler { dt },
    };
    integrator.validate()?;
    Ok(integrator)
}

fn integrator_json(i: &Integrator) -> serde_json::Value {
    match *i {
        Integrator::Rk4 { dt } => json!({"method": "rk4", "dt": dt}),
        Integrator::SemiImplicitEuler { dt } => json!({"method": "semi-implicit euler", "dt": dt}),
        Integrator::DormandPrince { rtol, atol, .. } => {
            json!({"method": "dormand-prince 5(4)", "rtol": rtol, "atol": atol})
        }
    }
}

fn integrator_text(i: &Integrator) -> String {
    match *i {
        Integrator::Rk4 { dt } => format!("RK4, dt {dt} s"),
        Integrator::SemiImplicitEuler { dt } => format!("semi-implicit Euler, dt {dt} s"),
        Integrator::DormandPrince { rtol, atol, .. } => {
            format!("Dormand-Prince 5(4), rtol {rtol:e}, atol {atol:e}")
        }
    }
}

fn side_name(side: LimitSide) -> &'static str {
    match side {
        LimitSide::Lower => "lower",
        LimitSide::Upper => "upper",
    }
}

fn kind_name(kind: LimitEventKind) -> &'static str {
    match kind {
        LimitEventKind::Stop => "stop",
        LimitEventKind::Release => "release",
    }
}

pub fn run(args: &SimulateArgs) -> anyhow::Result<()> {
    let model = load_robot(&args.robot)?;
    let general = model.uses_general_algorithms();
    if general && args.track.is_some() {
        model.require_simple_joints("kinodyn simulate --track")?;
    }
    let n = model.dof();
    if let Some(path) = &args.out {
        if path.exists() && !args.force {
            // the same error the writer gives, before spending time simulating
            return Err(kinodyn::Error::Io {
                path: path.display().to_string(),
                cause: std::io::Error::new(
                    std::io::ErrorKind::AlreadyExists,
                    "the file exists and was left unchanged",
                ),
            }
            .into());
        }
    }
    let input = if let Some(path) = &args.torques {
        let series = read_time_series_csv(path, n).map_err(|e| match e {
            // name the joints the columns stand for
            kinodyn::Error::ColumnCount {
                file,
                line,
                expected,
                found,
                header,
                ..
            } => kinodyn::Error::ColumnCount {
                file,
                line,
                expected,
                found,
                header,
                columns: Some(format!(
                    "one torque column per joint: {}",
                    model.joint_names()
                )),
            },
            e => e,
        })?;
        let interpolation = if args.hold {
            SeriesInterpolation::ZeroOrderHold
        } else {
            SeriesInterpolation::Linear
        };
        Input::Torques(TorqueSeries::from_time_series(&series, interpolation)?)
    } else if let Some(path) = &args.track {
        Input::Track(read_trajectory_csv(path, &model)?)
    } else {
        Input::Passive
    };
    // --controller, --kp, --kd, --omega and --gravity-compensation require --track (clap)

    let stops = !args.no_stops;
    let q0 = match (&args.from, &input) {
        (Some(text), _) => parse_joint_vector(text, &model).context("--from")?,
        (None, Input::Track(traj)) => {
            let mut p = TrajectoryPoint::zeros(n);
            traj.eval(traj.times()[0], &mut p);
            p.q
        }
        // a floating base starts at the identity rotation
        (None, _) if general => model.neutral_q(),
        (None, _) => kinodyn::math::DVec::zeros(n),
    };
    if stops {
        model.check_q_limits(q0.as_slice()).context("--from")?;
    } else {
        model.check_q(q0.as_slice()).context("--from")?;
    }
    let qd0 = match &args.qd0 {
        Some(text) => parse_joint_rates(text, &model, 1).context("--qd0")?,
        None => kinodyn::math::DVec::zeros(n),
    };
    let duration = match (&args.duration, &input) {
        (Some(text), _) => positive_time("--duration", text)?,
        (None, Input::Passive) => 1.0,
        (None, Input::Torques(s)) => {
            let last = s.times().last().copied().unwrap_or(0.0);
            if last <= 0.0 {
                bail!("the torque file ends at t = {last} s: give --duration");
            }
            last
        }
        (None, Input::Track(traj)) => {
            let d = traj.duration();
            if d <= 0.0 {
                bail!("the trajectory ends at t = {d} s: give --duration");
            }
            d
        }
    };
    if args.samples < 2 {
        bail!(
            "--samples must be at least 2 (the start and the end), got {}",
            args.samples
        );
    }
    let samples = usize::try_from(args.samples).context("--samples")?;
    let integrator = integrator(args)?;
    if args.gravity_compensation && args.controller != Some(ControllerArg::Pd) {
        bail!("--gravity-compensation applies to --controller pd");
    }

    // the controller and a description of it
    let mut gains: Option<(Vec<f64>, Vec<f64>)> = None;
    let (mut controller, label): (Box<dyn Controller + '_>, String) = match &input {
        Input::Passive => (Box::new(ZeroTorque), "passive (zero torque)".into()),
        Input::Torques(series) => (
            Box::new(series.clone()),
            format!(
                "torques from {} ({} rows, {})",
                args.torques
                    .as_ref()
                    .map_or(String::new(), |p| p.display().to_string()),
                series.times().len(),
                if args.hold {
                    "zero-order hold"
                } else {
                    "linear"
                }
            ),
        ),
        Input::Track(traj) => {
            let file = args
                .track
                .as_ref()
                .map_or(String::new(), |p| p.display().to_string());
            match args.controller.unwrap_or(ControllerArg::ComputedTorque) {
                ControllerArg::ComputedTorque => {
                    let (kp, kd) = match (&args.kp, &args.kd) {
                        (None, None) => {
                            let w = match &args.omega {
                                Some(text) => {
                                    let w = parse_quantity(text, Dimension::AngularVelocity)
                                        .context("--omega")?;
                                    if !(w.is_finite() && w > 0.0) {
                                        bail!("--omega must be > 0 rad/s, got {text}");
                                    }
                                    w
                                }
                                None => DEFAULT_OMEGA,
                            };
                            (vec![w * w; n], vec![2.0 * w; n])
                        }
                        (Some(kp), Some(kd)) => {
                            (parse_gains("--kp", kp, n)?, parse_gains("--kd", kd, n)?)
                        }
                        _ => bail!("give both --kp and --kd (or --omega)"),
                    };
                    let c = ComputedTorque::new(traj, &kp, &kd)?;
                    gains = Some((kp, kd));
                    (Box::new(c), format!("tracking {file} by computed torque"))
                }
                ControllerArg::Pd => {
                    if args.omega.is_some() {
                        bail!(
                            "--omega applies to --controller computed-torque; pd takes --kp and --kd"
                        );
                    }
                    let (Some(kp), Some(kd)) = (&args.kp, &args.kd) else {
                        bail!(
                            "--controller pd needs --kp and --kd (N/m or N m/rad, N s/m or N m s/rad)"
                        );
                    };
                    let (kp, kd) = (parse_gains("--kp", kp, n)?, parse_gains("--kd", kd, n)?);
                    let c = Pd::new(traj, &kp, &kd, args.gravity_compensation)?;
                    gains = Some((kp, kd));
                    let g = if args.gravity_compensation {
                        " with gravity compensation"
                    } else {
                        ""
                    };
                    (Box::new(c), format!("tracking {file} by PD{g}"))
                }
                ControllerArg::FeedForward => {
                    if args.kp.is_some() || args.kd.is_some() || args.omega.is_some() {
                        bail!("--controller feed-forward is open loop: it takes no gains");
                    }
                    (
                        Box::new(FeedForward::new(traj)),
                        format!("tracking {file} by feed-forward (open loop)"),
                    )
                }
            }
        }
    };

    let mut options = SimOptions::new(integrator, duration);
    options.outputs = Outputs::Count(samples);
    options.hard_stops = stops;
    let bar = progress_bar();
    bar.set_message("simulate");
    let mut on_progress = |f: f64| bar.set_position((1000.0 * f.clamp(0.0, 1.0)) as u64);
    let result = simulate_with_progress(
        &model,
        controller.as_mut(),
        q0.as_slice(),
        qd0.as_slice(),
        &options,
        Some(&mut on_progress),
    );
    bar.finish_and_clear();
    let sim = result?;
    drop(controller);

    let (errors, max_error) = match &input {
        Input::Track(traj) => {
            let cols = sim.tracking_error_columns(traj)?;
            let max = sim.tracking_error(traj)?;
            (Some(cols), Some(max))
        }
        _ => (None, None),
    };
    if let Some(path) = &args.out {
        let refs: Option<Vec<&[f64]>> = errors
            .as_ref()
            .map(|c| c.iter().map(Vec::as_slice).collect());
        write_simulation_csv(
            &model,
            all_samples(&sim),
            refs.as_deref(),
            path,
            args.force,
            None,
        )?;
    }
    let report = Report {
        model: &model,
        sim: &sim,
        label: &label,
        integrator: &integrator,
        duration,
        stops,
        gains: gains.as_ref(),
        max_error: max_error.as_deref(),
        out: args.out.as_deref(),
    };
    if args.output.json {
        return print_json(&report.json());
    }
    print(&report.text(args.output.si))
}

/// What the summary and the JSON show.
struct Report<'a> {
    model: &'a Model,
    sim: &'a SimResult,
    label: &'a str,
    integrator: &'a Integrator,
    duration: f64,
    stops: bool,
    gains: Option<&'a (Vec<f64>, Vec<f64>)>,
    max_error: Option<&'a [f64]>,
    out: Option<&'a std::path::Path>,
}

impl Report<'_> {
    fn json(&self) -> serde_json::Value {
        let (sim, model) = (self.sim, self.model);
        let last = sim.len() - 1;
        let st = &sim.stats;
        let events: Vec<serde_json::Value> = sim
            .events
            .iter()
            .map(|e| {
                json!({
                    "joint": e.joint + 1,
                    "name": model.joints()[joint_of(model, e.joint)].name,
                    "time": e.time,
                    "limit": side_name(e.side),
                    "kind": kind_name(e.kind),
                    "position": e.position,
                    "velocity": e.velocity,
                })
            })
            .collect();
        let (joints, efforts): (Vec<String>, Vec<&str>) = if model.uses_general_algorithms() {
            velocity_columns(model)
                .into_iter()
                .map(|(name, _, effort)| (name, effort))
                .unzip()
        } else {
            model
                .joints()
                .iter()
                .map(|j| (j.name.clone(), effort_unit(j.kind)))
                .unzip()
        };
        json!({
            "robot": model.name(),
            "joints": joints,
            "coordinates": model.coordinate_names(),
            "effort_units": efforts,
            "input": self.label,
            "gains": self.gains.map(|(kp, kd)| json!({"kp": kp, "kd": kd})),
            "integrator": integrator_json(self.integrator),
            "duration": self.duration,
            "samples": sim.len(),
            "hard_stops": self.stops,
            "steps": {
                "accepted": st.accepted,
                "rejected": st.rejected,
                "evaluations": st.evaluations,
                "restarts": st.restarts,
            },
            "final": {
                "t": sim.times[last],
                "q": sim.q_at(last),
                "qd": sim.qd_at(last),
                "tau": sim.tau_at(last),
            },
            "max_tracking_error": self.max_error,
            "events": events,
            "out": self.out.map(|p| p.display().to_string()),
        })
    }

    fn text(&self, si: bool) -> String {
        let (sim, model) = (self.sim, self.model);
        let d = Display::new(si);
        let st = &sim.stats;
        let mut s = format!("{}: simulation, {}\n", header(model), self.label);
        s += &format!(
            "t = 0 .. {} s, {} samples, hard stops {}\n",
            self.duration,
            sim.len(),
            if self.stops { "on" } else { "off" }
        );
        s += &format!(
            "{}: {} steps accepted, {} rejected, {} evaluations\n\n",
            integrator_text(self.integrator),
            st.accepted,
            st.rejected,
            st.evaluations
        );
        if model.uses_general_algorithms() {
            s += &coordinate_tables(model, sim);
        } else {
            s += &self.joint_table(&d);
        }
        if sim.events.is_empty() {
            s += &format!(
                "\nno limit events{}\n",
                if self.stops { "" } else { " (--no-stops)" }
            );
        } else {
            s += &format!("\n{} limit events:\n", sim.events.len());
            let mut t = Table::new([
                "time [s]",
                "joint",
                "event",
                "limit",
                "position",
                "speed before",
            ]);
            for e in &sim.events {
                let joint = &model.joints()[joint_of(model, e.joint)];
                let u = d.joint_unit(joint.kind);
                t.row([
                    num(e.time, 6),
                    format!("{} {}", e.joint + 1, joint.name),
                    kind_name(e.kind).to_string(),
                    side_name(e.side).to_string(),
                    format!("{} {u}", num(d.joint(joint.kind, e.position), 4)),
                    format!("{} {u}/s", num(d.joint(joint.kind, e.velocity), 4)),
                ]);
            }
            s += &t.render();
        }
        if model.uses_general_algorithms() {
            s += "\nSI units, as the coordinates' columns say; forces in N and N m.\n";
        } else {
            s += &format!(
                "\nLengths in {}, angles in {}{}; forces in N and N m.\n",
                d.length_unit,
                d.angle_unit(),
                if si { "" } else { " (--si for m and rad)" }
            );
        }
        if let Some(path) = self.out {
            s += &format!(
                "wrote {} samples ({} columns, SI) to {}\n",
                sim.len(),
                1 + model.nq() + model.dof() * if self.max_error.is_some() { 3 } else { 2 },
                path.display()
            );
        }
        s
    }

    /// The final state per joint of a model of one-coordinate joints.
    fn joint_table(&self, d: &Display) -> String {
        let (sim, model) = (self.sim, self.model);
        let last = sim.len() - 1;
        let mut head = vec!["joint", "final q", "final qd", "final force"];
        if self.max_error.is_some() {
            head.push("max |tracking error|");
        }
        let mut t = Table::new(head);
        for (j, joint) in model.joints().iter().enumerate() {
            let u = d.joint_unit(joint.kind);
            let mut row = vec![
                joint.name.clone(),
                format!("{} {u}", num(d.joint(joint.kind, sim.q_at(last)[j]), 4)),
                format!("{} {u}/s", num(d.joint(joint.kind, sim.qd_at(last)[j]), 4)),
                format!(
                    "{} {}",
                    num(sim.tau_at(last)[j], 4),
                    effort_unit(joint.kind)
                ),
            ];
            if let Some(e) = self.max_error {
                row.push(format!("{} {}", sci(e[j]), joint.kind.si_unit()));
            }
            t.row(row);
        }
        t.render()
    }
}

/// The joint of a stop event's velocity coordinate `v` (stops act on
/// one-coordinate joints only).
fn joint_of(model: &Model, v: usize) -> usize {
    model.joint_of_velocity(v).unwrap_or(v)
}

/// The final state of a model with multi-coordinate joints: its
/// configuration coordinates, then per velocity coordinate its rate and
/// force, SI.
fn coordinate_tables(model: &Model, sim: &SimResult) -> String {
    let last = sim.len() - 1;
    let mut t = Table::new(["coordinate", "final q"]);
    for ((name, unit), q) in coordinate_columns(model).iter().zip(sim.q_at(last)) {
        let unit = if *unit == "1" { "" } else { unit };
        t.row([
            name.clone(),
            format!("{} {unit}", num(*q, 6)).trim_end().to_string(),
        ]);
    }
    let mut s = t.render();
    s += "\n";
    let mut t = Table::new(["velocity", "final qd", "final force"]);
    let columns = velocity_columns(model);
    for (k, (name, unit, effort)) in columns.iter().enumerate() {
        t.row([
            name.clone(),
            format!("{} {unit}", num(sim.qd_at(last)[k], 4)),
            format!("{} {effort}", num(sim.tau_at(last)[k], 4)),
        ]);
    }
    s += &t.render();
    s
}
