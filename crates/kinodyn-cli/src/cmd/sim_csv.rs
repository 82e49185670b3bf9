//! Column names and the simulation CSV shared by `kinodyn study` and `kinodyn simulate`.

use kinodyn::io::columns::{SharedColumns, write_columns_csv_shared};
use kinodyn::simulation::{SimChunk, SimResult};
use kinodyn::{JointKind, Model};
use std::path::Path;

/// The unit of a joint's force: N for a prismatic joint, N m for a revolute one.
pub fn effort_unit(kind: JointKind) -> &'static str {
    match kind {
        JointKind::Prismatic => "N",
        _ => "N m",
    }
}

/// `tau<i>` for a revolute joint, `f<i>` for a prismatic one (`j` 0-based).
pub fn tau_name(j: usize, kind: JointKind) -> String {
    match kind {
        JointKind::Prismatic => format!("f{}", j + 1),
        _ => format!("tau{}", j + 1),
    }
}

/// Every sample of `sim` as one [`SimChunk`] (for [`write_simulation_csv`]).
pub fn all_samples(sim: &SimResult) -> SimChunk<'_> {
    SimChunk {
        first: 0,
        times: &sim.times,
        q: &sim.q,
        qd: &sim.qd,
        tau: &sim.tau,
    }
}

/// Writes a simulation's samples as CSV (SI): `t [s]`, `q<i> <name> [unit]`,
/// `qd<i> <name> [unit/s]`, `tau<i>|f<i> <name> applied [N m|N]` and, with
/// `errors` (one column per joint), `error<i> <name> [unit]`. Refuses to
/// replace `path` unless `overwrite`; written atomically. With `shared`, the
/// time and applied-force columns' text comes from (or goes into) it.
pub fn write_simulation_csv(
    model: &Model,
    sim: SimChunk<'_>,
    errors: Option<&[&[f64]]>,
    path: &Path,
    overwrite: bool,
    shared: Option<&SharedColumns>,
) -> anyhow::Result<()> {
    let (n, nq) = (model.dof(), model.nq());
    let len = sim.times.len();
    let column = |flat: &[f64], stride: usize, j: usize| -> Vec<f64> {
        (0..len).map(|k| flat[k * stride + j]).collect()
    };
    let q: Vec<Vec<f64>> = (0..nq).map(|j| column(sim.q, nq, j)).collect();
    let qd: Vec<Vec<f64>> = (0..n).map(|j| column(sim.qd, n, j)).collect();
    let tau: Vec<Vec<f64>> = (0..n).map(|j| column(sim.tau, n, j)).collect();
    let mut cols: Vec<&[f64]> = vec![sim.times];
    cols.extend(q.iter().map(Vec::as_slice));
    cols.extend(qd.iter().map(Vec::as_slice));
    cols.extend(tau.iter().map(Vec::as_slice));
    if let Some(errors) = errors {
        anyhow::ensure!(
            errors.len() == n,
            "{} tracking-error columns for {n} joints",
            errors.len()
        );
        cols.extend_from_slice(errors);
    }
    let header = simulation_header(model, errors.is_some());
    // the time and the applied forces: 0 and 1 + nq + n .. 1 + nq + 2n
    let which: Vec<usize> = std::iter::once(0)
        .chain(1 + nq + n..1 + nq + 2 * n)
        .collect();
    let shared = shared.map(|s| (s, which.as_slice()));
    write_columns_csv_shared(path, &header, &cols, shared, overwrite)?;
    Ok(())
}

/// The simulation CSV's header (see [`write_simulation_csv`]), with the
/// tracking-error columns when `errors`.
pub fn simulation_header(model: &Model, errors: bool) -> String {
    if model.uses_general_algorithms() {
        return coordinate_header(model);
    }
    let joints = model.joints();
    let mut header = vec!["t [s]".to_string()];
    for (j, joint) in joints.iter().enumerate() {
        header.push(format!(
            "q{} {} [{}]",
            j + 1,
            joint.name,
            joint.kind.si_unit()
        ));
    }
    for (j, joint) in joints.iter().enumerate() {
        header.push(format!(
            "qd{} {} [{}/s]",
            j + 1,
            joint.name,
            joint.kind.si_unit()
        ));
    }
    for (j, joint) in joints.iter().enumerate() {
        header.push(format!(
            "{} {} applied [{}]",
            tau_name(j, joint.kind),
            joint.name,
            effort_unit(joint.kind)
        ));
    }
    if errors {
        for (j, joint) in joints.iter().enumerate() {
            header.push(format!(
                "error{} {} [{}]",
                j + 1,
                joint.name,
                joint.kind.si_unit()
            ));
        }
    }
    header.join(",")
}

/// `unit(kind, k)` of each of the `size(kind)` coordinates of every joint
/// but a mimic one, in the model's order.
fn units_of(
    model: &Model,
    size: fn(JointKind) -> usize,
    unit: fn(JointKind, usize) -> &'static str,
) -> impl Iterator<Item = &'static str> + '_ {
    model
        .joints()
        .iter()
        .filter(|j| j.mimic.is_none())
        .flat_map(move |j| (0..size(j.kind)).map(move |k| unit(j.kind, k)))
}

/// Per configuration coordinate of `model`: its name and SI unit (`1` for
/// a quaternion's or a planar joint's unit-norm parts).
pub fn coordinate_columns(model: &Model) -> Vec<(String, &'static str)> {
    let units = units_of(model, JointKind::nq, JointKind::coordinate_unit);
    (model.coordinate_names().into_iter().zip(units))
        .map(|(n, u)| (n, if u.is_empty() { "1" } else { u }))
        .collect()
}

/// Per velocity coordinate of `model`: its name, the unit of its
/// coordinate's rate (`m/s`, `rad/s`) and of its force (`N`, `N m`).
pub fn velocity_columns(model: &Model) -> Vec<(String, &'static str, &'static str)> {
    let units = units_of(model, JointKind::nv, JointKind::velocity_unit);
    (model.velocity_names().into_iter().zip(units))
        .map(|(n, u)| (n, u, if u == "m/s" { "N" } else { "N m" }))
        .collect()
}

/// The simulation CSV's header for a model with multi-coordinate or mimic
/// joints: a column per configuration coordinate, then per velocity
/// coordinate its rate and applied force.
fn coordinate_header(model: &Model) -> String {
    let mut header = vec!["t [s]".to_string()];
    for (k, (name, unit)) in coordinate_columns(model).into_iter().enumerate() {
        header.push(format!("q{} {name} [{unit}]", k + 1));
    }
    let velocities = velocity_columns(model);
    for (k, (name, unit, _)) in velocities.iter().enumerate() {
        header.push(format!("qd{} {name} [{unit}]", k + 1));
    }
    for (k, (name, _, effort)) in velocities.iter().enumerate() {
        header.push(format!("tau{} {name} applied [{effort}]", k + 1));
    }
    header.join(",")
}
