//! `kinodyn dynamics`: inverse dynamics two ways, M, C, g and the energies at one state.

use super::fk::{header, joint_list};
use super::load_robot;
use crate::cli::DynamicsArgs;
use crate::output::{Display, Table, json_matrix, matrix_table, num, print, print_json, sci};
use anyhow::Context;
use kinodyn::dynamics::{
    check_mass, crba, gravity_torques, kinetic_energy, lagrange, potential_energy, rnea,
    rnea_with_wrench,
};
use kinodyn::io::{JointQuantity, parse_joint_values};
use kinodyn::math::Vec6;
use kinodyn::units::{Dimension, parse};
use kinodyn::{Data, JointKind};
use serde_json::json;

pub fn run(args: &DynamicsArgs) -> anyhow::Result<()> {
    let model = load_robot(&args.robot)?;
    let q = super::joint_values(&model, &args.joints)?;
    let zeros = || vec!["0"; model.dof()].join(",");
    let rates =
        |text: &Option<String>, what: JointQuantity, flag: &str| -> anyhow::Result<Vec<f64>> {
            let v = parse_joint_values(text.as_deref().unwrap_or(&zeros()), &model, what)
                .with_context(|| flag.to_string())?;
            if let Some(bad) = v.iter().find(|x| !x.is_finite()) {
                anyhow::bail!("{flag}: {bad} is not finite");
            }
            Ok(v.as_slice().to_vec())
        };
    let qd = rates(&args.qd, JointQuantity::Velocity, "--qd")?;
    let qdd = rates(&args.qdd, JointQuantity::Acceleration, "--qdd")?;
    let wrench = match &args.wrench {
        None => None,
        Some(text) => {
            let parts: Vec<&str> = text.split(',').collect();
            if parts.len() != 6 {
                anyhow::bail!(
                    "--wrench: expected six values fx,fy,fz,mx,my,mz (forces, then moments), got {} in `{text}`",
                    parts.len()
                );
            }
            let names = ["fx", "fy", "fz", "mx", "my", "mz"];
            let mut vals = [0.0; 6];
            for (i, part) in parts.iter().enumerate() {
                let dim = if i < 3 {
                    Dimension::Force
                } else {
                    Dimension::Torque
                };
                // the parser refuses NaN and inf
                vals[i] =
                    parse(part.trim(), dim).with_context(|| format!("--wrench {}", names[i]))?;
            }
            Some(Vec6::from_column_slice(&vals))
        }
    };
    check_mass(&model)?;
    let mut data = Data::new(&model);
    let q = q.as_slice();
    let tau_rnea = match &wrench {
        Some(w) => rnea_with_wrench(&model, &mut data, q, &qd, &qdd, w).clone(),
        None => rnea(&model, &mut data, q, &qd, &qdd).clone(),
    };
    if !lagrange::covers(&model) {
        return run_general(args, &model, &mut data, q, &qd, &qdd, &tau_rnea);
    }
    // the Christoffel route: it also leaves C(q, qd) and g(q) in `data`, shown below
    let mut tau_lagrange =
        lagrange::inverse_dynamics_christoffel(&model, &mut data, q, &qd, &qdd).clone();
    if let Some(w) = &wrench {
        let j = kinodyn::kinematics::tool_jacobian(
            &model,
            &mut data,
            q,
            kinodyn::ReferenceFrame::World,
        )
        .clone();
        tau_lagrange -= j.transpose() * kinodyn::math::DVec::from_column_slice(w.as_slice());
    }
    let c = data.coriolis.clone();
    let g = data.gravity.clone();
    let m = crba(&model, &mut data, q).clone();
    let ke = kinetic_energy(&model, &mut data, q, &qd);
    let pe = potential_energy(&model, &mut data, q);
    let diff = &tau_rnea - &tau_lagrange;
    if args.out.json {
        return print_json(&json!({
            "robot": model.name(),
            "q": q, "qd": qd, "qdd": qdd,
            "tau_rnea": tau_rnea.as_slice(),
            "tau_lagrange": tau_lagrange.as_slice(),
            "max_abs_difference": diff.amax(),
            "M": json_matrix(&m),
            "C": json_matrix(&c),
            "g": g.as_slice(),
            "kinetic_energy": ke,
            "potential_energy": pe,
        }));
    }
    let d = Display::new(args.out.si);
    let mut s = format!(
        "{} at q = ({})\n",
        header(&model),
        joint_list(&model, q, &d)
    );
    s += "SI units: forces in N (prismatic joints), torques in N m (revolute joints); M, C in kg, kg m, kg m^2 per joint pair.\n\n";
    let mut t = Table::new([
        "joint",
        "unit",
        "tau (Newton-Euler)",
        "tau (Euler-Lagrange)",
        "difference",
        "g(q)",
    ]);
    for (i, j) in model.joints().iter().enumerate() {
        t.row([
            j.name.clone(),
            if j.kind == JointKind::Revolute {
                "N m"
            } else {
                "N"
            }
            .to_string(),
            num(tau_rnea[i], 9),
            num(tau_lagrange[i], 9),
            sci(diff[i]),
            num(g[i], 9),
        ]);
    }
    s += &t.render();
    let names: Vec<String> = model.joints().iter().map(|j| j.name.clone()).collect();
    s += "\nMass matrix M(q):\n";
    s += &matrix_table(&m, &names, &names, 6);
    s += "\nCoriolis/centrifugal matrix C(q, qd) (Christoffel symbols):\n";
    s += &matrix_table(&c, &names, &names, 6);
    s += &format!(
        "\nkinetic energy    {ke:.9} J\npotential energy  {pe:.9} J (zero at the world origin)\n"
    );
    print(&s)
}

/// `kinodyn dynamics` for a model with joints the Euler–Lagrange route does
/// not cover (helical, universal, spherical, planar, free-flyer,
/// translation or mimic joints): the Newton–Euler forces, g(q), M(q) and
/// the energies, per velocity coordinate.
fn run_general(
    args: &DynamicsArgs,
    model: &kinodyn::Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    tau_rnea: &kinodyn::math::DVec,
) -> anyhow::Result<()> {
    let g = gravity_torques(model, data, q).clone();
    let m = crba(model, data, q).clone();
    let ke = kinetic_energy(model, data, q, qd);
    let pe = potential_energy(model, data, q);
    let names = model.velocity_names();
    if args.out.json {
        return print_json(&json!({
            "robot": model.name(),
            "q": q, "qd": qd, "qdd": qdd,
            "velocity_names": names,
            "tau_rnea": tau_rnea.as_slice(),
            "tau_lagrange": null,
            "max_abs_difference": null,
            "M": json_matrix(&m),
            "C": null,
            "g": g.as_slice(),
            "kinetic_energy": ke,
            "potential_energy": pe,
        }));
    }
    let d = Display::new(args.out.si);
    let mut s = format!("{} at q = ({})\n", header(model), joint_list(model, q, &d));
    s += "SI units: forces in N, torques in N m (per velocity coordinate); the Euler–Lagrange route covers revolute, prismatic and helical joints only, so the Newton–Euler forces are shown alone.\n\n";
    let mut t = Table::new(["coordinate", "unit", "tau (Newton-Euler)", "g(q)"]);
    let mut k = 0;
    for j in model.joints().iter().filter(|j| j.mimic.is_none()) {
        for c in 0..j.kind.nv() {
            let unit = if j.kind.velocity_unit(c) == "rad/s" {
                "N m"
            } else {
                "N"
            };
            t.row([
                names[k].clone(),
                unit.to_string(),
                num(tau_rnea[k], 9),
                num(g[k], 9),
            ]);
            k += 1;
        }
    }
    s += &t.render();
    s += "\nMass matrix M(q):\n";
    s += &matrix_table(&m, &names, &names, 6);
    s += &format!(
        "\nkinetic energy    {ke:.9} J\npotential energy  {pe:.9} J (zero at the world origin)\n"
    );
    print(&s)
}
