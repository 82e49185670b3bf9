//! `kinodyn ik`: inverse kinematics.

use super::fk::{header, joint_list};
use super::load_robot;
use crate::cli::{IkArgs, SolverArg};
use crate::output::{Display, Table, num, print, print_json, sci};
use anyhow::Context;
use kinodyn::kinematics::ik::{IkMethod, IkOptions, IkTarget, solve};
use serde_json::json;

/// `x,y,z,rx,ry,rz` (any subset) to a row mask of the pose error.
fn parse_mask(text: &str) -> anyhow::Result<[bool; 6]> {
    const NAMES: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];
    let mut mask = [false; 6];
    for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let k = NAMES.iter().position(|n| *n == part).with_context(|| {
            format!("--mask: unknown component `{part}` (use a subset of x,y,z,rx,ry,rz)")
        })?;
        mask[k] = true;
    }
    if !mask.iter().any(|m| *m) {
        anyhow::bail!("--mask selects no component (use a subset of x,y,z,rx,ry,rz)");
    }
    Ok(mask)
}

pub fn run(args: &IkArgs) -> anyhow::Result<()> {
    let model = load_robot(&args.robot)?;
    model.require_simple_joints("kinodyn ik")?;
    let target = match (&args.task, &args.pose) {
        (Some(t), _) => {
            IkTarget::Task(kinodyn::io::parse_task_target(t, &model).context("--task")?)
        }
        (None, Some(p)) => IkTarget::Pose(kinodyn::io::parse_pose(p).context("--pose")?),
        (None, None) => anyhow::bail!("give a target with --task or --pose"),
    };
    if !(args.tolerance.is_finite() && args.tolerance > 0.0) {
        anyhow::bail!(
            "--tolerance must be a finite number > 0, got {}",
            args.tolerance
        );
    }
    let mut options = IkOptions {
        tolerance: args.tolerance,
        restarts: args.restarts,
        seed: args.seed,
        respect_limits: !args.ignore_limits,
        ..IkOptions::default()
    };
    if let Some(m) = &args.mask {
        options.mask = parse_mask(m)?;
    }
    if let Some(init) = &args.initial {
        let q0 = kinodyn::io::parse_joint_vector(init, &model).context("--initial")?;
        model.check_q(q0.as_slice()).context("--initial")?;
        options.initial = Some(q0);
    }
    if let Some(rest) = &args.rest {
        let r = kinodyn::io::parse_joint_vector(rest, &model).context("--rest")?;
        model.check_q(r.as_slice()).context("--rest")?;
        options.rest = Some(r);
    }
    if !(args.rest_gain > 0.0 && args.rest_gain <= 1.0) {
        anyhow::bail!("--rest-gain must be in (0, 1], got {}", args.rest_gain);
    }
    options.rest_gain = args.rest_gain;
    let method = match args.solver {
        SolverArg::Auto => IkMethod::Auto,
        SolverArg::Analytic => IkMethod::Analytic,
        SolverArg::Numeric => IkMethod::Numeric,
    };
    let solutions = solve(&model, &target, method, &options)?;
    if args.out.json {
        let v = json!({
            "robot": model.name(),
            "solutions": solutions.iter().map(|s| json!({
                "q": s.q.as_slice(),
                "branch": s.branch,
                "residual": s.residual,
                "within_limits": s.within_limits,
                "iterations": s.iterations,
                "start": s.start,
                "total_iterations": s.total_iterations,
            })).collect::<Vec<_>>(),
        });
        return print_json(&v);
    }
    let d = Display::new(args.out.si);
    let mut s = format!("{}: {} solution(s)\n\n", header(&model), solutions.len());
    let mut t = Table::new(
        std::iter::once("branch".to_string())
            .chain(
                model
                    .joints()
                    .iter()
                    .map(|j| format!("{} ({})", j.name, d.joint_unit(j.kind))),
            )
            .chain(["residual".to_string(), "in limits".to_string()]),
    );
    for sol in &solutions {
        t.row(
            std::iter::once(sol.branch.clone().unwrap_or_else(|| "numeric".into()))
                .chain(
                    model
                        .joints()
                        .iter()
                        .zip(sol.q.iter())
                        .map(|(j, v)| num(d.joint(j.kind, *v), 4)),
                )
                .chain([
                    sci(sol.residual),
                    if sol.within_limits { "yes" } else { "NO" }.to_string(),
                ]),
        );
    }
    s += &t.render();
    if let Some(best) = solutions.first() {
        s += &format!(
            "\nfirst solution: q = ({})\n",
            joint_list(&model, best.q.as_slice(), &d)
        );
    }
    s += "residual: norm of the task (or masked pose) error of FK(q) against the target, SI (m, rad)\n";
    print(&s)
}
