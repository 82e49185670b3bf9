//! Cross-check of kinodyn against Pinocchio on the same URDF files.
//!
//! ```text
//! cargo run -p kinodyn --example crosscheck -- [--tol 1e-9] DIR_OR_JSON...
//! cargo run -p kinodyn --example crosscheck -- --export NAME OUT.urdf
//! ```
//!
//! Reads the reference files `scripts/pinocchio_crosscheck.py` writes (one
//! per robot: the URDF, the import options, the joints in Pinocchio's order
//! and, per state, q, v, a, tau and Pinocchio's results), loads each URDF with
//! [`kinodyn::io::urdf::read_urdf`], maps the joints by name, evaluates
//! kinodyn's tool pose, tool Jacobian (world axes, the tool point: Pinocchio's
//! `LOCAL_WORLD_ALIGNED`), mass matrix, RNEA and ABA, and prints the largest
//! errors per robot and quantity. For a file made from a built-in model
//! (`options.builtin`), the built-in model itself is checked too.
//!
//! Tolerance rule, per element: `|kinodyn - pinocchio| <= tol * max(1, |pinocchio|)`
//! (`tol` = 1e-9 by default). Exit status: 0 all agree, 1 a value disagrees or
//! kinodyn cannot load a model, 2 usage or unreadable reference files.
//!
//! `--export NAME OUT.urdf` writes the built-in model NAME as URDF with
//! [`kinodyn::io::urdf::model_to_urdf`] (what `kinodyn convert` does).
#![allow(clippy::print_stdout, clippy::print_stderr)]

use kinodyn::dynamics::{aba, crba, rnea};
use kinodyn::io::urdf::{UrdfOptions, model_to_urdf, read_urdf};
use kinodyn::kinematics::{fk, tool_jacobian};
use kinodyn::library::builtin;
use kinodyn::math::Vec3;
use kinodyn::{Data, Model, ReferenceFrame};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The quantities compared, in table order.
const QUANTITIES: [&str; 6] = [
    "tool position",
    "tool rotation",
    "jacobian",
    "mass matrix",
    "rnea",
    "aba",
];

/// Largest errors of one quantity over all states and elements.
#[derive(Clone, Copy, Default)]
struct Errors {
    count: usize,
    max_abs: f64,
    max_rel: f64,
}

impl Errors {
    fn add(&mut self, ours: f64, reference: f64) {
        let abs = (ours - reference).abs();
        // NaN compares false: make it count as the worst possible error.
        let abs = if abs.is_nan() { f64::INFINITY } else { abs };
        self.count += 1;
        self.max_abs = self.max_abs.max(abs);
        self.max_rel = self.max_rel.max(abs / reference.abs().max(1.0));
    }
}

/// One row group of the report: a robot and its errors per quantity.
struct Outcome {
    robot: String,
    states: usize,
    errors: [Errors; 6],
}

/// An error in the reference file (exit 2) or from kinodyn (exit 1).
enum Failure {
    Input(String),
    Kinodyn(String),
}

fn input(msg: impl Into<String>) -> Failure {
    Failure::Input(msg.into())
}

fn get<'a>(v: &'a Value, key: &str, what: &str) -> Result<&'a Value, Failure> {
    v.get(key)
        .ok_or_else(|| input(format!("{what}: missing key `{key}`")))
}

fn f64s(v: &Value, what: &str) -> Result<Vec<f64>, Failure> {
    v.as_array()
        .ok_or_else(|| input(format!("{what}: not an array")))?
        .iter()
        .map(|x| {
            x.as_f64()
                .ok_or_else(|| input(format!("{what}: not a number: {x}")))
        })
        .collect()
}

fn rows(v: &Value, nrows: usize, ncols: usize, what: &str) -> Result<Vec<Vec<f64>>, Failure> {
    let out: Vec<Vec<f64>> = v
        .as_array()
        .ok_or_else(|| input(format!("{what}: not an array of rows")))?
        .iter()
        .map(|r| f64s(r, what))
        .collect::<Result<_, _>>()?;
    if out.len() != nrows || out.iter().any(|r| r.len() != ncols) {
        return Err(input(format!("{what}: expected {nrows} x {ncols}")));
    }
    Ok(out)
}

fn opt_str(v: &Value, key: &str) -> Option<String> {
    v.get(key).and_then(Value::as_str).map(str::to_string)
}

/// The import options recorded in the reference file.
fn urdf_options(opts: &Value) -> Result<UrdfOptions, Failure> {
    let mut package_paths = Vec::new();
    if let Some(list) = opts.get("package_paths").and_then(Value::as_array) {
        for p in list {
            match (
                p.get(0).and_then(Value::as_str),
                p.get(1).and_then(Value::as_str),
            ) {
                (Some(name), Some(dir)) => {
                    package_paths.push((name.to_string(), PathBuf::from(dir)))
                }
                _ => return Err(input(format!("options.package_paths: bad entry {p}"))),
            }
        }
    }
    Ok(UrdfOptions {
        base_link: opt_str(opts, "base_link"),
        tip_link: opt_str(opts, "tip_link"),
        package_paths,
        floating_base: opts
            .get("floating_base")
            .and_then(Value::as_bool)
            .unwrap_or(false),
    })
}

/// Compares `model` with the reference states; `perm[k]` is the kinodyn index
/// of Pinocchio's joint `k`.
fn compare(model: &Model, doc: &Value, names: &[String], label: &str) -> Result<Outcome, Failure> {
    let n = names.len();
    if model.dof() != n {
        return Err(Failure::Kinodyn(format!(
            "{label}: kinodyn has {} joints ({}), Pinocchio {n} ({})",
            model.dof(),
            model.joint_names(),
            names.join(", ")
        )));
    }
    let mut perm = Vec::with_capacity(n);
    for name in names {
        let i = model
            .joints()
            .iter()
            .position(|j| &j.name == name)
            .ok_or_else(|| {
                Failure::Kinodyn(format!(
                    "{label}: Pinocchio's joint `{name}` is not in kinodyn's model ({})",
                    model.joint_names()
                ))
            })?;
        perm.push(i);
    }
    let states = get(doc, "states", label)?
        .as_array()
        .ok_or_else(|| input(format!("{label}: `states` is not an array")))?;
    let mut data = Data::new(model);
    let mut errors = [Errors::default(); 6];
    let (mut q, mut v, mut a, mut tau) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for (s, st) in states.iter().enumerate() {
        let what = format!("{label}: state {s}");
        let vector = |key: &str| -> Result<Vec<f64>, Failure> {
            let x = f64s(get(st, key, &what)?, &format!("{what}: {key}"))?;
            if x.len() != n {
                return Err(input(format!(
                    "{what}: {key} has {} values, not {n}",
                    x.len()
                )));
            }
            Ok(x)
        };
        let (q_ref, v_ref, a_ref, tau_ref) =
            (vector("q")?, vector("v")?, vector("a")?, vector("tau")?);
        for k in 0..n {
            q[perm[k]] = q_ref[k];
            v[perm[k]] = v_ref[k];
            a[perm[k]] = a_ref[k];
            tau[perm[k]] = tau_ref[k];
        }
        let pose = rows(
            get(st, "tool_pose", &what)?,
            4,
            4,
            &format!("{what}: tool_pose"),
        )?;
        let jac = rows(
            get(st, "jacobian", &what)?,
            6,
            n,
            &format!("{what}: jacobian"),
        )?;
        let mass = rows(
            get(st, "mass_matrix", &what)?,
            n,
            n,
            &format!("{what}: mass_matrix"),
        )?;
        let id = vector("rnea")?;
        let fd = vector("aba")?;

        let t = fk(model, &mut data, &q);
        for r in 0..3 {
            errors[0].add(t.translation[r], pose[r][3]);
            for c in 0..3 {
                errors[1].add(t.rotation[(r, c)], pose[r][c]);
            }
        }
        // Rows vx vy vz wx wy wz, like Pinocchio's [linear; angular].
        let j = tool_jacobian(model, &mut data, &q, ReferenceFrame::World);
        for r in 0..6 {
            for k in 0..n {
                errors[2].add(j[(r, perm[k])], jac[r][k]);
            }
        }
        let m = crba(model, &mut data, &q);
        for k in 0..n {
            for l in 0..n {
                errors[3].add(m[(perm[k], perm[l])], mass[k][l]);
            }
        }
        let t_id = rnea(model, &mut data, &q, &v, &a);
        for k in 0..n {
            errors[4].add(t_id[perm[k]], id[k]);
        }
        let qdd = aba(model, &mut data, &q, &v, &tau);
        for k in 0..n {
            errors[5].add(qdd[perm[k]], fd[k]);
        }
    }
    Ok(Outcome {
        robot: label.to_string(),
        states: states.len(),
        errors,
    })
}

/// Loads one reference file and checks kinodyn against it (the URDF import,
/// and the built-in model the URDF was exported from, if any).
fn check_file(path: &Path) -> Result<(Vec<Outcome>, Option<Failure>), Failure> {
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| input(format!("{shown}: {e}")))?;
    let doc: Value = serde_json::from_str(&text).map_err(|e| input(format!("{shown}: {e}")))?;
    let label = opt_str(&doc, "robot").unwrap_or_else(|| shown.clone());
    let urdf = opt_str(&doc, "urdf").ok_or_else(|| input(format!("{shown}: no `urdf`")))?;
    let opts = get(&doc, "options", &shown)?;
    let tool = opt_str(opts, "tool").ok_or_else(|| input(format!("{shown}: no options.tool")))?;
    let g = f64s(get(opts, "gravity", &shown)?, "options.gravity")?;
    if g.len() != 3 {
        return Err(input(format!("{shown}: options.gravity needs 3 values")));
    }
    let gravity = Vec3::new(g[0], g[1], g[2]);
    let names: Vec<String> = get(&doc, "joints", &shown)?
        .as_array()
        .ok_or_else(|| input(format!("{shown}: `joints` is not an array")))?
        .iter()
        .map(|x| {
            x.as_str()
                .map(str::to_string)
                .ok_or_else(|| input("joints: not a string"))
        })
        .collect::<Result<_, _>>()?;

    let kd = |e: kinodyn::Error| Failure::Kinodyn(format!("{label}: {e}"));
    let import = read_urdf(Path::new(&urdf), &urdf_options(opts)?).map_err(kd)?;
    // Mostly meshes the viewer cannot show, which do not matter here: a count and the first.
    if let Some(first) = import.warnings.first() {
        eprintln!(
            "crosscheck: {label}: {} URDF warnings, the first: {first}",
            import.warnings.len()
        );
    }
    let model = import
        .model
        .with_tool_frame(&tool)
        .map_err(kd)?
        .with_gravity(gravity)
        .map_err(kd)?;
    let mut out = vec![compare(&model, &doc, &names, &format!("{label} (urdf)"))?];
    let mut failure = None;
    if let Some(name) = opt_str(opts, "builtin") {
        match builtin(&name) {
            Some(m) => match compare(&m, &doc, &names, &format!("{label} (built-in)")) {
                Ok(o) => out.push(o),
                Err(e) => failure = Some(e),
            },
            None => {
                failure = Some(Failure::Kinodyn(format!(
                    "{label}: no built-in model `{name}`"
                )))
            }
        }
    }
    Ok((out, failure))
}

fn reference_files(args: &[String]) -> Result<Vec<PathBuf>, Failure> {
    let mut files = Vec::new();
    for a in args {
        let p = PathBuf::from(a);
        if p.is_dir() {
            let mut here: Vec<PathBuf> = std::fs::read_dir(&p)
                .map_err(|e| input(format!("{a}: {e}")))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "json"))
                .collect();
            here.sort();
            files.extend(here);
        } else {
            files.push(p);
        }
    }
    if files.is_empty() {
        return Err(input("no reference files (*.json) given"));
    }
    Ok(files)
}

fn sci(x: f64) -> String {
    format!("{x:.2e}")
}

fn export(name: &str, out: &str) -> ExitCode {
    let Some(model) = builtin(name) else {
        eprintln!("crosscheck: no built-in model `{name}`");
        return ExitCode::from(2);
    };
    let text = match model_to_urdf(&model) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("crosscheck: {out}: {e}");
            return ExitCode::from(2);
        }
    };
    match std::fs::write(out, text) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("crosscheck: {out}: {e}");
            ExitCode::from(2)
        }
    }
}

fn main() -> ExitCode {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("--export") {
        if args.len() != 3 {
            eprintln!("usage: crosscheck --export NAME OUT.urdf");
            return ExitCode::from(2);
        }
        return export(&args[1], &args[2]);
    }
    let mut tol = 1e-9;
    if let Some(i) = args.iter().position(|a| a == "--tol") {
        match args.get(i + 1).and_then(|t| t.parse::<f64>().ok()) {
            Some(t) if t > 0.0 => tol = t,
            _ => {
                eprintln!("crosscheck: --tol wants a positive number");
                return ExitCode::from(2);
            }
        }
        args.drain(i..i + 2);
    }
    let files = match reference_files(&args) {
        Ok(f) => f,
        Err(Failure::Input(e) | Failure::Kinodyn(e)) => {
            eprintln!("crosscheck: {e}\nusage: crosscheck [--tol 1e-9] DIR_OR_JSON...");
            return ExitCode::from(2);
        }
    };

    let mut outcomes = Vec::new();
    let mut failed = false;
    let mut bad_input = false;
    for f in &files {
        let (found, failure) = match check_file(f) {
            Ok((o, failure)) => (o, failure),
            Err(e) => (Vec::new(), Some(e)),
        };
        outcomes.extend(found);
        match failure {
            None => {}
            Some(Failure::Kinodyn(e)) => {
                eprintln!("crosscheck: FAILED: {e}");
                failed = true;
            }
            Some(Failure::Input(e)) => {
                eprintln!("crosscheck: {e}");
                bad_input = true;
            }
        }
    }

    let header = [
        "robot",
        "quantity",
        "values",
        "max abs error",
        "max rel error",
        "result",
    ];
    let mut table: Vec<[String; 6]> = Vec::new();
    for o in &outcomes {
        for (q, e) in QUANTITIES.iter().zip(&o.errors) {
            let ok = e.count > 0 && e.max_rel <= tol;
            failed |= !ok;
            table.push([
                o.robot.clone(),
                q.to_string(),
                format!("{} ({} states)", e.count, o.states),
                sci(e.max_abs),
                sci(e.max_rel),
                if ok { "ok" } else { "FAIL" }.to_string(),
            ]);
        }
    }
    let mut width = header.map(str::len);
    for row in &table {
        for (w, c) in width.iter_mut().zip(row) {
            *w = (*w).max(c.len());
        }
    }
    let line = |cells: [&str; 6]| {
        let mut s = String::new();
        for (k, (c, w)) in cells.iter().zip(width).enumerate() {
            if k == 2 || k == 3 || k == 4 {
                s += &format!("{c:>w$}  ");
            } else {
                s += &format!("{c:<w$}  ");
            }
        }
        println!("{}", s.trim_end());
    };
    line(header);
    let mut last = "";
    for row in &table {
        let robot = if row[0] == last { "" } else { row[0].as_str() };
        last = &row[0];
        line([robot, &row[1], &row[2], &row[3], &row[4], &row[5]]);
    }
    println!(
        "tolerance: |kinodyn - pinocchio| <= {tol:e} * max(1, |pinocchio|) per element; {} reference files",
        files.len()
    );
    if failed {
        println!("crosscheck: FAILED");
        ExitCode::from(1)
    } else if bad_input {
        ExitCode::from(2)
    } else {
        println!("crosscheck: all agree");
        ExitCode::SUCCESS
    }
}
