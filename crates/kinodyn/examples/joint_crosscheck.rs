//! kinodyn's results on models with every joint type, for the cross-check
//! against Pinocchio (`scripts/pinocchio_joints.py`, run by
//! `scripts/pinocchio-crosscheck.sh`).
//!
//! ```text
//! cargo run -p kinodyn --example joint_crosscheck -- OUTDIR [--models N] [--states S] [--seed K]
//!     [--urdf NAME=FILE.urdf ...] [--corpus DIR] [--package-path NAME=DIR ...]
//! ```
//!
//! Writes `OUTDIR/mixed-<k>.json` for N random trees of 1 to 12 joints
//! mixing every joint type (revolute, prismatic, helical, universal,
//! spherical, planar, free-flyer, translation, mimic; floating and fixed
//! roots, branches), each with its joints described as Pinocchio builds
//! them (placements with the joint offsets folded in, flipped axes, body
//! inertias in body frames), and `OUTDIR/<NAME>.json` for each URDF, loaded
//! with a floating base; `--corpus DIR` adds every URDF below DIR, those
//! kinodyn refuses listed (`refused:`) and left out. Per state: `q` and `v` in kinodyn's order and
//! conventions, and kinodyn's tool pose, tool Jacobian (world axes at the
//! tool point), M, RNEA and forward dynamics (ABA, or the Cholesky route
//! with mimic joints).
#![allow(clippy::print_stdout, clippy::print_stderr, clippy::expect_used)]

#[path = "../tests/support.rs"]
mod support;

use kinodyn::dynamics::{aba, crba, rnea};
use kinodyn::io::urdf::{UrdfOptions, read_urdf};
use kinodyn::kinematics::{fk, tool_jacobian};
use kinodyn::math::{DMat, DVec};
use kinodyn::{Data, JointKind, Model, ReferenceFrame, Se3};
use rand::Rng;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn mat(m: &DMat) -> Value {
    json!(
        (0..m.nrows())
            .map(|r| (0..m.ncols()).map(|c| m[(r, c)]).collect::<Vec<_>>())
            .collect::<Vec<_>>()
    )
}

fn pose(t: &Se3) -> Value {
    let h = t.to_homogeneous();
    json!(
        (0..4)
            .map(|r| (0..4).map(|c| h[(r, c)]).collect::<Vec<_>>())
            .collect::<Vec<_>>()
    )
}

/// The joints as Pinocchio builds them (see the module docs).
fn describe_joints(m: &Model) -> Value {
    let p = m.parts();
    let joints: Vec<Value> = p
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| {
            let t_parent = match j.parent {
                Some(k) => p.links[k].t_joint_link * j.t_parent_joint,
                None => *m.t_world_base() * j.t_parent_joint,
            };
            let placement = t_parent * j.kind.motion(&j.axis, j.offset);
            let body = m.link_inertial(i).transformed(&p.links[i].t_joint_link);
            let mut d = json!({
                "name": j.name,
                "type": j.kind.as_str(),
                "parent": j.parent.map_or(-1, |k| k as i64),
                "placement": pose(&placement),
                "axis": (j.axis * j.sign()).as_slice(),
                "mass": body.mass,
                "com": body.com.as_slice(),
                "inertia": mat(&DMat::from_fn(3, 3, |r, c| body.inertia[(r, c)])),
            });
            match j.kind {
                JointKind::Helical { pitch } => d["pitch"] = json!(pitch),
                JointKind::Universal { axis2 } => d["axis2"] = json!(axis2.as_slice()),
                _ => {}
            }
            if let Some(mm) = &j.mimic {
                d["mimic"] = json!({
                    "joint": mm.joint,
                    "multiplier": mm.multiplier,
                    "offset": mm.offset,
                });
            }
            d
        })
        .collect();
    json!(joints)
}

/// Each joint's name, type and first indices in `q` and `v` (mimic joints left out).
fn index_map(m: &Model) -> Value {
    json!(
        m.joints()
            .iter()
            .enumerate()
            .filter(|(_, j)| j.mimic.is_none())
            .map(|(i, j)| json!({
                "name": j.name,
                "type": j.kind.as_str(),
                "idx_q": m.idx_q(i),
                "idx_v": m.idx_v(i),
            }))
            .collect::<Vec<_>>()
    )
}

fn states(m: &Model, count: usize, rng: &mut impl Rng) -> Value {
    let mut d = Data::new(m);
    let nv = m.nv();
    let mut out = Vec::new();
    for _ in 0..count {
        let q = m.random_configuration(rng);
        let v = DVec::from_fn(nv, |_, _| rng.random_range(-2.0..2.0));
        let a = DVec::from_fn(nv, |_, _| rng.random_range(-5.0..5.0));
        let tau = DVec::from_fn(nv, |_, _| rng.random_range(-5.0..5.0));
        let tool = *fk(m, &mut d, q.as_slice());
        let jac = tool_jacobian(m, &mut d, q.as_slice(), ReferenceFrame::World).clone();
        let mass = crba(m, &mut d, q.as_slice()).clone();
        let id = rnea(m, &mut d, q.as_slice(), v.as_slice(), a.as_slice()).clone();
        let fd = aba(m, &mut d, q.as_slice(), v.as_slice(), tau.as_slice()).clone();
        out.push(json!({
            "q": q.as_slice(),
            "v": v.as_slice(),
            "a": a.as_slice(),
            "tau": tau.as_slice(),
            "tool_pose": pose(&tool),
            "jacobian": mat(&jac),
            "mass_matrix": mat(&mass),
            "rnea": id.as_slice(),
            "aba": fd.as_slice(),
        }));
    }
    json!(out)
}

fn write(dir: &Path, name: &str, doc: &Value) -> Result<(), String> {
    let path = dir.join(format!("{name}.json"));
    let text = serde_json::to_string(doc).map_err(|e| e.to_string())?;
    std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))
}

fn run(args: &[String]) -> Result<(), String> {
    let mut dir: Option<PathBuf> = None;
    let (mut models, mut count, mut seed) = (120usize, 100usize, 20261218u64);
    let mut urdfs: Vec<(String, PathBuf)> = Vec::new();
    let mut packages: Vec<(String, PathBuf)> = Vec::new();
    let mut corpus = false;
    let mut refused: Vec<String> = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = || {
            it.next()
                .cloned()
                .ok_or_else(|| format!("{a} needs a value"))
        };
        match a.as_str() {
            "--models" => models = value()?.parse().map_err(|e| format!("--models: {e}"))?,
            "--states" => count = value()?.parse().map_err(|e| format!("--states: {e}"))?,
            "--seed" => seed = value()?.parse().map_err(|e| format!("--seed: {e}"))?,
            "--urdf" => {
                let v = value()?;
                let (n, f) = v.split_once('=').ok_or("--urdf takes NAME=FILE.urdf")?;
                urdfs.push((n.to_string(), PathBuf::from(f)));
            }
            "--corpus" => {
                // every .urdf below a folder, named after its folder and file
                let dir = PathBuf::from(value()?);
                corpus = true;
                let mut files = Vec::new();
                collect_urdfs(&dir, &mut files).map_err(|e| format!("{}: {e}", dir.display()))?;
                files.sort();
                for f in files {
                    let name = |p: Option<&Path>| {
                        p.and_then(|p| p.file_stem())
                            .map(|s| s.to_string_lossy().to_string())
                            .unwrap_or_default()
                    };
                    let package = name(f.parent().and_then(|p| p.parent()));
                    urdfs.push((format!("erd-{package}-{}", name(Some(&f))), f));
                }
            }
            "--package-path" => {
                let v = value()?;
                let (n, f) = v.split_once('=').ok_or("--package-path takes NAME=DIR")?;
                packages.push((n.to_string(), PathBuf::from(f)));
            }
            other if dir.is_none() && !other.starts_with("--") => dir = Some(PathBuf::from(other)),
            other => return Err(format!("unknown argument {other}")),
        }
    }
    let dir = dir.ok_or(
        "usage: joint_crosscheck OUTDIR [--models N] [--states S] [--seed K] [--urdf NAME=FILE]",
    )?;
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut rng = support::rng(seed);
    for k in 0..models {
        let n = 1 + k % 12;
        let root = match k % 4 {
            0 => Some(JointKind::FreeFlyer),
            1 => Some(JointKind::Planar),
            _ => None,
        };
        // Pinocchio 4.1 crashes on a mimic of a helical joint: none here
        let m = loop {
            let m = support::random_mixed_robot(&mut rng, n, root, true, false);
            let helical_mimic = m
                .joints()
                .iter()
                .any(|j| j.mimic.is_some() && matches!(j.kind, JointKind::Helical { .. }));
            if !helical_mimic {
                break m;
            }
        };
        let tool = m.tool_link();
        let t_body_tool = m.parts().links[tool].t_joint_link * *m.t_flange_tool();
        let doc = json!({
            "kind": "mixed",
            "gravity": m.gravity().as_slice(),
            "joints": describe_joints(&m),
            "index": index_map(&m),
            "tool_body": tool,
            "tool_placement": pose(&t_body_tool),
            "nq": m.nq(),
            "nv": m.nv(),
            "states": states(&m, count, &mut rng),
        });
        write(&dir, &format!("mixed-{k:03}"), &doc)?;
    }
    for (name, path) in &urdfs {
        let opts = UrdfOptions {
            floating_base: true,
            package_paths: packages.clone(),
            ..UrdfOptions::default()
        };
        let m = match read_urdf(path, &opts) {
            Ok(import) => import.model,
            // a file kinodyn refuses is counted, not compared (its error
            // names the feature; real-robot files are their own issue)
            Err(e) if corpus => {
                refused.push(format!("{name}: {e}"));
                continue;
            }
            Err(e) => return Err(format!("{name}: {e}")),
        };
        let mimic = m.joints().iter().any(|j| j.mimic.is_some());
        // a joint that moves no mass: M is singular, forward dynamics undefined
        let singular = kinodyn::dynamics::check_mass(&m).is_err();
        let tool = m
            .frames()
            .iter()
            .find(|f| f.link == Some(m.tool_link()) && f.t_link_frame == *m.t_flange_tool())
            .map(|f| f.name.clone())
            .unwrap_or_else(|| m.links()[m.tool_link()].name.clone());
        let doc = json!({
            "kind": "urdf",
            "urdf": std::fs::canonicalize(path).map_err(|e| e.to_string())?,
            "package_paths": packages
                .iter()
                .map(|(n, d)| format!("{n}={}", d.display()))
                .collect::<Vec<_>>(),
            "gravity": m.gravity().as_slice(),
            "index": index_map(&m),
            "tool_frame": tool,
            "mimic": mimic,
            "singular_mass": singular,
            "nq": m.nq(),
            "nv": m.nv(),
            "states": states(&m, count, &mut rng),
        });
        write(&dir, name, &doc)?;
    }
    println!(
        "joint_crosscheck: {models} mixed models and {} URDF robots, {count} states each, in {}",
        urdfs.len() - refused.len(),
        dir.display()
    );
    for r in &refused {
        println!("  refused: {r}");
    }
    Ok(())
}

/// Every `.urdf` file below `dir`.
fn collect_urdfs(dir: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
    for e in std::fs::read_dir(dir)? {
        let p = e?.path();
        if p.is_dir() {
            collect_urdfs(&p, out)?;
        } else if p.extension().is_some_and(|x| x == "urdf") {
            out.push(p);
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("joint_crosscheck: {e}");
            ExitCode::from(2)
        }
    }
}
