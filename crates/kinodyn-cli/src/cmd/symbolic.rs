//! `kinodyn symbolic`: exact closed forms of a D-H robot's FK, Jacobians or
//! dynamics, as text, LaTeX or source code (`kinodyn::symbolic`).

use super::fk::header;
use super::load_robot;
use super::sim_csv::tau_name;
use crate::cli::{SymbolicArgs, SymbolicFormat, SymbolicWhat};
use crate::output::print;
use kinodyn::symbolic::code::{Language, Quantities, generate};
use kinodyn::symbolic::{
    Expr, Names, Q, SymChain, Symbols, TaskValue, Term, Var, dynamics, geometric_jacobian,
    length_unit_scale, sym_chain, task_space, text_scaled,
};
use kinodyn::{JointKind, Model};

/// One printed line: a name, its expression and its length dimension (1: a
/// length, shown in mm unless --si; 0: a ratio or an angle).
struct Line {
    name: String,
    expr: Expr,
    length_dim: i32,
}

pub fn run(args: &SymbolicArgs) -> anyhow::Result<()> {
    let model = load_robot(&args.robot)?;
    if args.what == SymbolicWhat::Dynamics && model.dof() >= 7 {
        // the expanded sums swell with the joints: the Panda's C holds
        // 364 k terms
        crate::output::warn(&format!(
            "the closed-form dynamics of a {}-joint chain are large (the Panda's: a few seconds, 40 MB of text, 14 MB of code)",
            model.dof()
        ));
    }
    let mut symbols = if args.symbolic_params {
        Symbols::symbolic()
    } else {
        Symbols::numeric()
    };
    let language = match args.format {
        SymbolicFormat::Text | SymbolicFormat::Latex => None,
        SymbolicFormat::Rust => Some(Language::Rust),
        SymbolicFormat::C => Some(Language::C),
        SymbolicFormat::Python => Some(Language::Python),
        SymbolicFormat::Matlab => Some(Language::Matlab),
    };
    let what = match args.what {
        SymbolicWhat::Fk => "forward kinematics",
        SymbolicWhat::Jacobian => "Jacobians",
        SymbolicWhat::Dynamics => "Euler–Lagrange dynamics",
    };
    let text = if let Some(lang) = language {
        let quantities = match args.what {
            SymbolicWhat::Fk => Quantities::Fk,
            SymbolicWhat::Jacobian => Quantities::Jacobian,
            SymbolicWhat::Dynamics => Quantities::Dynamics,
        };
        if let (Language::Matlab, Some(out)) = (lang, &args.out) {
            let entry = kinodyn::symbolic::code::entry_name(model.name(), &[quantities]);
            if out.file_stem().and_then(|s| s.to_str()) != Some(entry.as_str()) {
                crate::output::warn(&format!(
                    "MATLAB calls a function file by its name: this one's function is `{entry}`, so save it as {entry}.m to call it"
                ));
            }
        }
        generate(&model, lang, &[quantities], &mut symbols)?
    } else {
        let chain = sym_chain(&model, &mut symbols)?;
        let task = model
            .task_space()
            .map(|_| task_space(&model, &chain))
            .transpose()?;
        let lines = lines(&model, &chain, &mut symbols, args.what, task.as_deref())?;
        let latex = args.format == SymbolicFormat::Latex;
        let names = Names {
            joints: model.joints().iter().map(|j| j.name.clone()).collect(),
            params: symbols.names.clone(),
            angles: chain.dh.angles.values.clone(),
            latex,
        };
        let metres = args.si || args.what == SymbolicWhat::Dynamics;
        let units = if args.what == SymbolicWhat::Dynamics {
            "SI units (m, rad, kg, s; forces in N, torques in N m)"
        } else if metres {
            "lengths in m, angles in rad"
        } else {
            "lengths in mm (prismatic joint values too), angles in rad"
        };
        render(
            &model,
            &lines,
            &names,
            &symbols,
            metres,
            latex,
            &format!("{what}, {units}"),
        )
    };
    match &args.out {
        Some(path) => {
            kinodyn::io::write_text_file(path, &text, args.force)?;
            print(&format!("wrote {}\n", path.display()))
        }
        None => print(&text),
    }
}

/// The lines of `what`, in order.
fn lines(
    model: &Model,
    chain: &SymChain,
    symbols: &mut Symbols,
    what: SymbolicWhat,
    task: Option<&[(String, TaskValue, Vec<Expr>)]>,
) -> anyhow::Result<Vec<Line>> {
    let n = model.dof();
    let joints = model.joints();
    // a revolute column is a length per radian, a prismatic one a ratio
    let column_dim = |j: usize, row_dim: i32| match joints[j].kind {
        JointKind::Prismatic => row_dim - 1,
        _ => row_dim,
    };
    let mut out = Vec::new();
    let line = |name: String, expr: Expr, length_dim: i32| Line {
        name,
        expr,
        length_dim,
    };
    match what {
        SymbolicWhat::Fk => {
            let t = &chain.t_world_tool;
            for (i, axis) in ["x", "y", "z"].iter().enumerate() {
                out.push(line(axis.to_string(), t.p[i].clone(), 1));
            }
            for (a, row) in t.r.iter().enumerate() {
                for (b, e) in row.iter().enumerate() {
                    out.push(line(format!("R{}{}", a + 1, b + 1), e.clone(), 0));
                }
            }
            // the task coordinates that are not the tool position above
            for (name, value, _) in task.unwrap_or(&[]) {
                let same = match value {
                    TaskValue::Exact(e) => t.p.contains(e),
                    TaskValue::Atan2(..) => false,
                };
                if same {
                    continue;
                }
                match value {
                    TaskValue::Exact(e) => out.push(line(name.clone(), e.clone(), 0)),
                    TaskValue::Atan2(y, x) => {
                        out.push(line(format!("{name} = atan2(y, x), y"), y.clone(), 0));
                        out.push(line(format!("{name} = atan2(y, x), x"), x.clone(), 0));
                    }
                }
            }
        }
        SymbolicWhat::Jacobian => {
            let j = geometric_jacobian(chain, n);
            let rows = ["vx", "vy", "vz", "wx", "wy", "wz"];
            for (r, row) in j.iter().enumerate() {
                for (c, e) in row.iter().enumerate() {
                    let dim = if r < 3 {
                        column_dim(c, 1)
                    } else {
                        column_dim(c, 0)
                    };
                    out.push(line(
                        format!("J[{}, {}]", rows[r], joints[c].name),
                        e.clone(),
                        dim,
                    ));
                }
            }
            for (name, value, row) in task.unwrap_or(&[]) {
                let row_dim = match value {
                    TaskValue::Exact(e) if chain.t_world_tool.p.contains(e) => 1,
                    _ => 0,
                };
                for (c, e) in row.iter().enumerate() {
                    out.push(line(
                        format!("Jtask[{name}, {}]", joints[c].name),
                        e.clone(),
                        column_dim(c, row_dim),
                    ));
                }
            }
        }
        SymbolicWhat::Dynamics => {
            let d = dynamics(model, chain, symbols)?;
            for r in 0..n {
                for c in r..n {
                    out.push(line(
                        format!("M{}{}", r + 1, c + 1),
                        d.mass_matrix[r][c].clone(),
                        0,
                    ));
                }
            }
            for r in 0..n {
                for c in 0..n {
                    out.push(line(
                        format!("C{}{}", r + 1, c + 1),
                        d.coriolis[r][c].clone(),
                        0,
                    ));
                }
            }
            for r in 0..n {
                out.push(line(format!("g{}", r + 1), d.gravity[r].clone(), 0));
            }
            for r in 0..n {
                out.push(line(tau_name(r, joints[r].kind), d.tau[r].clone(), 0));
            }
        }
    }
    Ok(out)
}

/// The lines as text or LaTeX, with the parameters' values.
fn render(
    model: &Model,
    lines: &[Line],
    names: &Names,
    symbols: &Symbols,
    metres: bool,
    latex: bool,
    what: &str,
) -> String {
    let is_length = |v: Var| match v {
        Var::Q(j) => model.joints()[j as usize].kind == JointKind::Prismatic,
        Var::Param(i) => symbols.lengths.get(i as usize).copied().unwrap_or(false),
        _ => false,
    };
    let mut out = if latex {
        format!("% {}: {what}\n\\begin{{align*}}\n", header(model))
    } else {
        format!("{}: {what}\n\n", header(model))
    };
    let shown: Vec<(String, String)> = lines
        .iter()
        .map(|l| {
            let per_metre = if metres { Q::ONE } else { Q::int(1000) };
            let scale = length_unit_scale(l.length_dim, per_metre, is_length);
            let scale = |t: &Term| scale(t);
            (l.name.clone(), text_scaled(&l.expr, names, &scale))
        })
        .collect();
    let width = shown
        .iter()
        .map(|(n, _)| n.chars().count())
        .max()
        .unwrap_or(0);
    for (i, (name, value)) in shown.iter().enumerate() {
        if latex {
            let end = if i + 1 < shown.len() { " \\\\" } else { "" };
            out += &format!(
                "  \\mathrm{{{}}} &= {value}{end}\n",
                name.replace('_', "\\_")
            );
        } else {
            out += &format!("{name:<width$} = {value}\n");
        }
    }
    if latex {
        out += "\\end{align*}\n";
    }
    if !symbols.names.is_empty() {
        let c = if latex { "% " } else { "" };
        out += &format!(
            "\n{c}where (SI{}):\n",
            if symbols.symbolic {
                ""
            } else {
                "; constants with no exact decimal"
            }
        );
        for (name, value) in symbols.names.iter().zip(&symbols.values) {
            out += &format!("{c}  {name} = {value}\n");
        }
    }
    out
}
