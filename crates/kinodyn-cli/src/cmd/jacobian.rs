//! `kinodyn jacobian`: geometric and task Jacobians with their measures.

use super::fk::{header, joint_list};
use super::load_robot;
use crate::cli::{FrameArg, JacobianArgs};
use crate::output::{Display, json_matrix, matrix_table, num, print, print_json, sci};
use kinodyn::kinematics::{
    JacobianMeasures, jacobian_measures, link_jacobian, task_jacobian, tool_jacobian,
};
use kinodyn::{Data, ReferenceFrame};
use serde_json::json;

const ROWS: [&str; 6] = ["vx", "vy", "vz", "wx", "wy", "wz"];

pub fn run(args: &JacobianArgs) -> anyhow::Result<()> {
    let model = load_robot(&args.robot)?;
    let q = super::joint_values(&model, &args.joints)?;
    if !(args.tolerance.is_finite() && args.tolerance >= 0.0) {
        anyhow::bail!(
            "--tolerance must be a finite number >= 0, got {}",
            args.tolerance
        );
    }
    let link = match args.link {
        Some(n) if n == 0 || n > model.n_joints() => {
            anyhow::bail!(
                "--link {n} does not exist: links are numbered 1 to {}",
                model.n_joints()
            )
        }
        Some(n) => Some(n - 1),
        None => None,
    };
    let mut data = Data::new(&model);
    let mut geometric = |frame| match link {
        Some(l) => link_jacobian(&model, &mut data, q.as_slice(), l, frame).clone(),
        None => tool_jacobian(&model, &mut data, q.as_slice(), frame).clone(),
    };
    let j_base = geometric(ReferenceFrame::World);
    let j_tool = geometric(ReferenceFrame::Local);
    let task = match (model.task_space(), link) {
        (Some(_), None) => Some(task_jacobian(&model, &mut data, q.as_slice())?.clone()),
        _ => None,
    };
    let (measured_on, measures) = match &task {
        Some(jt) => ("task", jacobian_measures(jt, args.tolerance)),
        None => ("geometric", jacobian_measures(&j_base, args.tolerance)),
    };
    let target = match link {
        Some(l) => format!("link {} ({})", l + 1, model.links()[l].name),
        None => "tool".to_string(),
    };
    let columns = model.velocity_names();
    if args.out.json {
        let mut v = json!({
            "robot": model.name(),
            "q": q.as_slice(),
            "of": target,
            "rows": ROWS,
            "columns": columns,
            "geometric": json_matrix(&j_base),
            "geometric_tool_frame": json_matrix(&j_tool),
            "measured_on": measured_on,
            "measures": measures_json(&measures),
        });
        if let (Some(jt), Some(ts)) = (&task, model.task_space()) {
            v["task"] = json_matrix(jt);
            v["task_rows"] = json!(ts.coords.iter().map(|e| e.name.clone()).collect::<Vec<_>>());
        }
        return print_json(&v);
    }
    let d = Display::new(args.out.si);
    let rows: Vec<String> = ROWS.iter().map(|s| s.to_string()).collect();
    let mut s = format!(
        "{} at q = ({})\n",
        header(&model),
        joint_list(&model, q.as_slice(), &d)
    );
    s += "Jacobians are in SI: linear rows in m/s and angular rows in rad/s, per m/s or rad/s of each joint.\n\n";
    if matches!(args.frame, FrameArg::Base | FrameArg::Both) {
        s += &format!("Geometric Jacobian of the {target}, base axes at its origin:\n");
        s += &matrix_table(&j_base, &rows, &columns, 6);
        s += "\n";
    }
    if matches!(args.frame, FrameArg::Tool | FrameArg::Both) {
        s += &format!("Geometric Jacobian of the {target}, in its own axes:\n");
        s += &matrix_table(&j_tool, &rows, &columns, 6);
        s += "\n";
    }
    if let (Some(jt), Some(ts)) = (&task, model.task_space()) {
        let trows: Vec<String> = ts.coords.iter().map(|e| e.name.clone()).collect();
        s += "Task Jacobian d(task)/dq:\n";
        s += &matrix_table(jt, &trows, &columns, 6);
        s += "\n";
    }
    s += &format!("Measures of the {measured_on} Jacobian:\n");
    if let Some(det) = measures.determinant {
        s += &format!("  determinant       {}\n", sci(det));
    }
    s += &format!("  manipulability    {}\n", sci(measures.manipulability));
    s += &format!(
        "  condition number  {}\n",
        measures
            .condition_number
            .map_or("infinite (rank-deficient)".to_string(), |c| num(c, 6))
    );
    s += &format!(
        "  singular values   min {}  max {}\n",
        sci(measures.min_singular_value),
        sci(measures.max_singular_value)
    );
    s += &format!(
        "  singular          {} (sigma_min <= {} * max(1, sigma_max))\n",
        if measures.singular { "YES" } else { "no" },
        sci(measures.tolerance)
    );
    print(&s)
}

fn measures_json(m: &JacobianMeasures) -> serde_json::Value {
    json!({
        "determinant": m.determinant,
        "manipulability": m.manipulability,
        "condition_number": m.condition_number,
        "min_singular_value": m.min_singular_value,
        "max_singular_value": m.max_singular_value,
        "singular": m.singular,
        "tolerance": m.tolerance,
    })
}
