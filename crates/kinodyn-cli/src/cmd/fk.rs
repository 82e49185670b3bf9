//! `kinodyn fk`: forward kinematics.

use super::load_robot;
use crate::cli::FkArgs;
use crate::output::{Display, Table, json_matrix, num, print, print_json};
use kinodyn::kinematics::{fk, task_coordinates};
use kinodyn::math::DMat;
use kinodyn::{AngleAxis, Data, Model, Quaternion, Rpy, Se3};
use serde_json::{Value, json};

pub fn run(args: &FkArgs) -> anyhow::Result<()> {
    let model = load_robot(&args.robot)?;
    let q = super::joint_values(&model, &args.joints)?;
    let mut data = Data::new(&model);
    let task = match model.task_space() {
        Some(_) => Some(task_coordinates(&model, &mut data, q.as_slice())?.clone()),
        None => {
            fk(&model, &mut data, q.as_slice());
            None
        }
    };
    let t = data.t_world_tool;
    let aa = AngleAxis::from_rotation(&t.rotation);
    let quat = Quaternion::from_rotation(&t.rotation);
    let rpy = Rpy::from_rotation(&t.rotation);
    if args.out.json {
        let mut v = json!({
            "robot": model.name(),
            "q": q.as_slice(),
            "T": json_matrix(&DMat::from_iterator(4, 4, t.to_homogeneous().iter().cloned())),
            "position": [t.translation.x + 0.0, t.translation.y + 0.0, t.translation.z + 0.0],
            "rotation": json_matrix(&DMat::from_iterator(3, 3, t.rotation.iter().cloned())),
            "angle_axis": {"angle": aa.angle, "axis": aa.axis},
            "quaternion": quat.to_array(),
            "rpy": rpy.to_array(),
            "links": model.links().iter().zip(&data.t_world_link).map(|(l, tl)| json!({
                "name": l.name,
                "T": json_matrix(&DMat::from_iterator(4, 4, tl.to_homogeneous().iter().cloned())),
            })).collect::<Vec<_>>(),
        });
        if let (Some(ts), Some(task)) = (model.task_space(), &task) {
            let obj: serde_json::Map<String, Value> = ts
                .coords
                .iter()
                .zip(task.iter())
                .map(|(e, v)| (e.name.clone(), json!(v + 0.0)))
                .collect();
            v["task"] = Value::Object(obj);
        }
        return print_json(&v);
    }
    let d = Display::new(args.out.si);
    let mut s = String::new();
    s += &format!(
        "{} at q = ({})\n\n",
        header(&model),
        joint_list(&model, q.as_slice(), &d)
    );
    s += &format!(
        "Tool pose T = t_base_tool (rotation | translation in {}):\n",
        d.length_unit
    );
    s += &pose_block(&t, &d);
    s += "\n";
    let u = d.angle_unit();
    let mut tab = Table::new(["quantity", "value"]);
    tab.row([
        "position".to_string(),
        format!(
            "x {}  y {}  z {} {}",
            num(d.length(t.translation.x), 4),
            num(d.length(t.translation.y), 4),
            num(d.length(t.translation.z), 4),
            d.length_unit
        ),
    ]);
    tab.row([
        "angle-axis".to_string(),
        format!(
            "{} {u} about ({}, {}, {})",
            num(d.angle(aa.angle), 4),
            num(aa.axis[0], 6),
            num(aa.axis[1], 6),
            num(aa.axis[2], 6)
        ),
    ]);
    tab.row([
        "quaternion".to_string(),
        format!(
            "w {}  x {}  y {}  z {}",
            num(quat.w, 6),
            num(quat.x, 6),
            num(quat.y, 6),
            num(quat.z, 6)
        ),
    ]);
    tab.row([
        "rpy".to_string(),
        format!(
            "roll {}  pitch {}  yaw {} {u}  (R = Rz(yaw) Ry(pitch) Rx(roll))",
            num(d.angle(rpy.roll), 4),
            num(d.angle(rpy.pitch), 4),
            num(d.angle(rpy.yaw), 4)
        ),
    ]);
    if let (Some(ts), Some(task)) = (model.task_space(), &task) {
        let parts: Vec<String> = ts
            .coords
            .iter()
            .enumerate()
            .map(|(k, e)| {
                if ts.is_angle(k) {
                    format!("{} {} {u}", e.name, num(d.angle(task[k]), 4))
                } else {
                    format!("{} {} {}", e.name, num(d.length(task[k]), 4), d.length_unit)
                }
            })
            .collect();
        tab.row(["task".to_string(), parts.join("  ")]);
    }
    s += &tab.render();
    s += &format!(
        "\nLink frames in the base frame (position in {}, rpy in {u}):\n",
        d.length_unit
    );
    let mut lt = Table::new(["link", "x", "y", "z", "roll", "pitch", "yaw"]);
    for (l, tl) in model.links().iter().zip(&data.t_world_link) {
        let r = Rpy::from_rotation(&tl.rotation);
        lt.row([
            l.name.clone(),
            num(d.length(tl.translation.x), 4),
            num(d.length(tl.translation.y), 4),
            num(d.length(tl.translation.z), 4),
            num(d.angle(r.roll), 4),
            num(d.angle(r.pitch), 4),
            num(d.angle(r.yaw), 4),
        ]);
    }
    s += &lt.render();
    print(&s)
}

/// `scara (4 joints, standard D-H)`; `solo (13 joints, nq 19, nv 18,
/// kinematic tree)` when the joints and the coordinates differ.
pub fn header(model: &Model) -> String {
    let conv = model.dh_table().map_or("kinematic tree".to_string(), |t| {
        format!("{} D-H", t.convention.as_str())
    });
    if model.is_one_coordinate() {
        format!("{} ({} joints, {conv})", model.name(), model.dof())
    } else {
        format!(
            "{} ({} joints, nq {}, nv {}, {conv})",
            model.name(),
            model.n_joints(),
            model.nq(),
            model.nv()
        )
    }
}

/// `b1 800 mm, theta2 0 deg, ...`; a multi-coordinate joint's coordinates
/// as `base.x 0 mm, ..., base.qw 1` (mimic joints have none).
pub fn joint_list(model: &Model, q: &[f64], d: &Display) -> String {
    let mut out = Vec::new();
    for (i, j) in model.joints().iter().enumerate() {
        if j.mimic.is_some() {
            continue;
        }
        let names = j.kind.coordinate_names();
        for k in 0..j.kind.nq() {
            let v = q[model.idx_q(i) + k];
            let name = if names.is_empty() {
                j.name.clone()
            } else {
                format!("{}.{}", j.name, names[k])
            };
            let unit = d.coordinate_unit(j.kind, k);
            let value = num(
                d.coordinate(j.kind, k, v),
                if unit.is_empty() { 6 } else { 4 },
            );
            out.push(if unit.is_empty() {
                format!("{name} {value}")
            } else {
                format!("{name} {value} {unit}")
            });
        }
    }
    out.join(", ")
}

/// The 3 x 4 block `[R | p]` of a pose, aligned.
pub fn pose_block(t: &Se3, d: &Display) -> String {
    let mut tab = Table::new(["", "", "", "", ""]);
    for r in 0..3 {
        tab.row([
            String::new(),
            num(t.rotation[(r, 0)], 6),
            num(t.rotation[(r, 1)], 6),
            num(t.rotation[(r, 2)], 6),
            num(d.length(t.translation[r]), 4),
        ]);
    }
    tab.row([
        String::new(),
        num(0.0, 6),
        num(0.0, 6),
        num(0.0, 6),
        num(1.0, 4),
    ]);
    // drop the empty header and its rule
    tab.render()
        .lines()
        .skip(2)
        .map(|l| format!("{l}\n"))
        .collect()
}
