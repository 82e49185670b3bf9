//! `kinodyn model`: show a model, or write it as a model file.

use super::fk::header;
use super::load_robot_showing;
use crate::cli::ModelArgs;
use crate::output::{Display, Table, num, print, print_json};
use kinodyn::model::TaskCoord;
use kinodyn::{JointKind, Model, Rpy, Se3};
use serde_json::{Value, json};

pub fn run(args: &ModelArgs) -> anyhow::Result<()> {
    let model = load_robot_showing(&args.robot.robot, &args.robot.opts, usize::MAX)?;
    if let Some(path) = &args.write {
        kinodyn::io::write_model_file(&model, path, args.force)?;
        return print(&format!(
            "wrote {} ({}) to {}\n",
            model.name(),
            header(&model),
            path.display()
        ));
    }
    if args.out.json {
        return print_json(&model_json(&model));
    }
    let d = Display::new(args.out.si);
    let (lu, au) = (d.length_unit, d.angle_unit());
    let mut s = format!("{}\n", header(&model));
    if !model.description().is_empty() {
        s += &format!("{}\n", model.description());
    }
    if !model.source().is_empty() {
        s += &format!("Source: {}\n", model.source());
    }
    if let Some(table) = model.dh_table() {
        s += &format!(
            "\nD-H table, {} convention ({}); the joint variable's column shows `q` (+ offset), `-q` when flipped:\n",
            table.convention.as_str(),
            match table.convention {
                kinodyn::DhConvention::Standard => "T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)",
                kinodyn::DhConvention::Modified =>
                    "T_i = Rx(alpha_i-1) Tx(a_i-1) Rz(theta_i) Tz(d_i)",
            }
        );
        let mut t = Table::new([
            "i".to_string(),
            "joint".into(),
            "type".into(),
            format!("a ({lu})"),
            format!("alpha ({au})"),
            format!("d ({lu})"),
            format!("theta ({au})"),
        ]);
        for (i, r) in table.rows.iter().enumerate() {
            let var = |offset: f64, shown: f64| {
                let q = if r.flip { "-q" } else { "q" };
                if offset == 0.0 {
                    q.to_string()
                } else {
                    format!("{q} + {}", num(shown, 4))
                }
            };
            let (dcol, tcol) = match r.kind {
                JointKind::Prismatic => (var(r.d, d.length(r.d)), num(d.angle(r.theta), 4)),
                _ => (num(d.length(r.d), 4), var(r.theta, d.angle(r.theta))),
            };
            t.row([
                (i + 1).to_string(),
                r.joint_name.clone(),
                r.kind.as_str().to_string(),
                num(d.length(r.a), 4),
                num(d.angle(r.alpha), 4),
                dcol,
                tcol,
            ]);
        }
        s += &t.render();
    }
    s += "\nJoints (limits on the user's variable):\n";
    let mut t = Table::new([
        "i", "joint", "type", "parent", "flip", "offset", "min", "max", "velocity", "effort",
    ]);
    for (i, j) in model.joints().iter().enumerate() {
        let u = d.joint_unit(j.kind);
        let (lo, hi) = j
            .limits
            .position
            .map_or(("-".into(), "-".into()), |(a, b)| {
                (
                    format!("{} {u}", num(d.joint(j.kind, a), 4)),
                    format!("{} {u}", num(d.joint(j.kind, b), 4)),
                )
            });
        let vel_unit = format!("{u}/s");
        t.row([
            (i + 1).to_string(),
            j.name.clone(),
            match &j.mimic {
                None => j.kind.as_str().to_string(),
                Some(m) => format!(
                    "{} (mimics {}: {} q + {} {u})",
                    j.kind.as_str(),
                    model.joints()[m.joint].name,
                    num(m.multiplier, 4),
                    num(d.joint(j.kind, m.offset), 4)
                ),
            },
            j.parent
                .map_or("base".to_string(), |p| model.joints()[p].name.clone()),
            if !j.kind.is_scalar() {
                "-"
            } else if j.flip {
                "yes"
            } else {
                "no"
            }
            .to_string(),
            if j.kind.is_scalar() {
                format!("{} {u}", num(d.joint(j.kind, j.offset), 4))
            } else {
                "-".to_string()
            },
            lo,
            hi,
            j.limits.velocity.map_or("-".into(), |v| {
                format!("{} {vel_unit}", num(d.joint(j.kind, v), 4))
            }),
            j.limits.effort.map_or("-".into(), |v| {
                format!(
                    "{} {}",
                    num(v, 4),
                    if j.kind == JointKind::Prismatic {
                        "N"
                    } else {
                        "N m"
                    }
                )
            }),
        ]);
    }
    s += &t.render();
    s += "\nLink inertias (SI: kg, m, kg m^2; centre of mass and inertia about it, in the link frame):\n";
    let mut t = Table::new([
        "i", "link", "mass", "com x", "com y", "com z", "Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz",
    ]);
    for (i, l) in model.links().iter().enumerate() {
        match &l.inertial {
            Some(inr) => {
                let m = &inr.inertia;
                t.row([
                    (i + 1).to_string(),
                    l.name.clone(),
                    num(inr.mass, 4),
                    num(inr.com.x, 4),
                    num(inr.com.y, 4),
                    num(inr.com.z, 4),
                    sci0(m[(0, 0)]),
                    sci0(m[(1, 1)]),
                    sci0(m[(2, 2)]),
                    sci0(m[(0, 1)]),
                    sci0(m[(0, 2)]),
                    sci0(m[(1, 2)]),
                ]);
            }
            None => t.row([(i + 1).to_string(), l.name.clone(), "massless".into()]),
        }
    }
    s += &t.render();
    if let Some(p) = model.payload() {
        s += &format!(
            "Payload at the tool: {} kg, centre of mass ({}, {}, {}) m in the tool frame\n",
            num(p.mass, 4),
            num(p.com.x, 4),
            num(p.com.y, 4),
            num(p.com.z, 4)
        );
    }
    if model.joints().iter().any(|j| !j.drive.is_ideal()) {
        s += "\nDrives (reflected rotor inertia G^2 J_m adds to M's diagonal; friction to the joint force):\n";
        let mut t = Table::new([
            "joint",
            "rotor inertia",
            "gear ratio",
            "armature",
            "viscous",
            "coulomb",
        ]);
        for j in model.joints() {
            let d = &j.drive;
            t.row([
                j.name.clone(),
                sci0(d.rotor_inertia),
                num(d.gear_ratio, 3),
                sci0(d.armature()),
                sci0(d.viscous),
                sci0(d.coulomb),
            ]);
        }
        s += &t.render();
    } else {
        s += "Drives: ideal (no rotor inertia, no friction)\n";
    }
    let g = model.gravity();
    s += &format!(
        "\nGravity (world frame): ({}, {}, {}) m/s^2\n",
        num(g.x, 4),
        num(g.y, 4),
        num(g.z, 4)
    );
    s += &format!(
        "Base transform t_world_base: {}\n",
        pose_line(model.t_world_base(), &d)
    );
    s += &format!(
        "Tool transform t_flange_tool: {} (flange = link {} frame)\n",
        pose_line(model.t_flange_tool(), &d),
        model.tool_link() + 1
    );
    if let Some(ts) = model.task_space() {
        let names: Vec<String> = ts
            .coords
            .iter()
            .map(|e| match &e.coord {
                TaskCoord::Position(k) => {
                    format!("{} (tool {} position)", e.name, ["x", "y", "z"][*k])
                }
                TaskCoord::Angle { axis, .. } => {
                    format!(
                        "{} (angle about ({}, {}, {}))",
                        e.name,
                        num(axis.x, 3),
                        num(axis.y, 3),
                        num(axis.z, 3)
                    )
                }
            })
            .collect();
        s += &format!("Task space: {}\n", names.join(", "));
    }
    print(&s)
}

/// `1.6700e-2`, or `0` for zero.
fn sci0(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else {
        format!("{v:.4e}")
    }
}

fn pose_line(t: &Se3, d: &Display) -> String {
    if *t == Se3::identity() {
        return "identity".into();
    }
    let r = Rpy::from_rotation(&t.rotation);
    format!(
        "xyz ({}, {}, {}) {}, rpy ({}, {}, {}) {}",
        num(d.length(t.translation.x), 4),
        num(d.length(t.translation.y), 4),
        num(d.length(t.translation.z), 4),
        d.length_unit,
        num(d.angle(r.roll), 4),
        num(d.angle(r.pitch), 4),
        num(d.angle(r.yaw), 4),
        d.angle_unit()
    )
}

fn pose_json(t: &Se3) -> Value {
    let r = Rpy::from_rotation(&t.rotation);
    json!({"xyz": [t.translation.x, t.translation.y, t.translation.z], "rpy": r.to_array()})
}

fn model_json(model: &Model) -> Value {
    let joints: Vec<Value> = model
        .joints()
        .iter()
        .zip(model.links())
        .map(|(j, l)| {
            json!({
                "name": j.name,
                "type": j.kind.as_str(),
                "parent": j.parent.map(|p| model.joints()[p].name.clone()),
                "origin": pose_json(&j.t_parent_joint),
                "axis": [j.axis.x, j.axis.y, j.axis.z],
                "flip": j.flip,
                "offset": j.offset,
                "drive": {
                    "rotor_inertia": j.drive.rotor_inertia,
                    "gear_ratio": j.drive.gear_ratio,
                    "viscous": j.drive.viscous,
                    "coulomb": j.drive.coulomb,
                },
                "limits": {
                    "position": j.limits.position.map(|(a, b)| [a, b]),
                    "velocity": j.limits.velocity,
                    "effort": j.limits.effort,
                },
                "link": {
                    "name": l.name,
                    "frame": pose_json(&l.t_joint_link),
                    "inertial": l.inertial.map(|i| json!({
                        "mass": i.mass,
                        "com": [i.com.x, i.com.y, i.com.z],
                        "inertia": (0..3).map(|r| (0..3).map(|c| i.inertia[(r, c)]).collect::<Vec<_>>()).collect::<Vec<_>>(),
                    })),
                },
            })
        })
        .collect();
    let dh = model.dh_table().map(|t| {
        json!({
            "convention": t.convention.as_str(),
            "rows": t.rows.iter().map(|r| json!({
                "joint": r.joint_name, "type": r.kind.as_str(), "a": r.a, "alpha": r.alpha,
                "d": r.d, "theta": r.theta, "flip": r.flip,
            })).collect::<Vec<_>>(),
        })
    });
    let g = model.gravity();
    json!({
        "name": model.name(),
        "description": model.description(),
        "source": model.source(),
        "dof": model.dof(),
        "dh": dh,
        "joints": joints,
        "gravity": [g.x, g.y, g.z],
        "base": pose_json(model.t_world_base()),
        "tool": pose_json(model.t_flange_tool()),
        "tool_link": model.links()[model.tool_link()].name,
        "payload": model.payload().map(|p| json!({"mass": p.mass, "com": [p.com.x, p.com.y, p.com.z]})),
        "task_space": model.task_space().map(|t| t.coords.iter().map(|e| e.name.clone()).collect::<Vec<_>>()),
    })
}
