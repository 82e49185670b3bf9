//! Closed forms as self-contained source code (Rust, C, Python, MATLAB):
//! one function per quantity, its inputs the joint values (and rates,
//! accelerations, parameters where the expressions use them), its output a
//! flat array. Common subexpressions: the sine and cosine of every distinct
//! angle combination are formed once per call and shared by every output,
//! each from a shorter combination by the angle-addition formulas (one
//! `sin_cos` per joint in all), and each output is factored by them
//! (`c3 * (...) + s3 * (...) + (...)`); an output equal to an earlier one
//! (the symmetric half of M) is copied, not computed again. FK, M, g and
//! tau may instead be straight-line code traced from the recursions
//! ([`super::nea`], [`super::graph`]), whichever takes fewer operations.

use super::expr::{Expr, Freq, Monomial, Trig, Var};
use super::graph::{Graph, Id, Input, Node};
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// A target language.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Language {
    /// Rust (a `pub fn` over fixed-size arrays).
    Rust,
    /// C99 (`<math.h>`).
    C,
    /// Python 3 (`math`).
    Python,
    /// MATLAB / Octave (1-based indices).
    Matlab,
}

/// One generated function: `name(inputs) -> outputs`, the outputs in order.
#[derive(Clone, Debug)]
pub struct Function {
    /// Function name (an identifier).
    pub name: String,
    /// What it returns, as a variable name (`mass_matrix`): MATLAB's entry
    /// function names its outputs so.
    pub output: String,
    /// One line on what it computes and its output layout.
    pub doc: String,
    /// The output values, in the order of the output array.
    pub outputs: Vec<Expr>,
    /// Straight-line code for the outputs (a traced recursion), used as the
    /// body instead of the expanded sums when given.
    pub graph: Option<(Graph, Vec<Id>)>,
    /// The outputs as a matrix of this many rows, row-major (1 column: a
    /// vector); MATLAB's entry function reshapes them so.
    pub rows: usize,
}

/// What the generated functions read.
#[derive(Clone, Debug)]
pub struct Signature {
    /// Number of joints.
    pub joints: usize,
    /// Number of parameters (`p`), 0 for none.
    pub params: usize,
    /// The constant angles (rad), at the angle indices after the joints'.
    pub angles: Vec<f64>,
}

/// About how many multiplications and additions the expanded sums of
/// `outputs` take as `function` writes them: per term the coefficient
/// times each variable and the addition, one product per sine or cosine the
/// terms are grouped by, about 3 per angle sum formed from a shorter one,
/// and nothing for an output equal to an earlier one (M's lower half).
fn expanded_operations(outputs: &[Expr]) -> usize {
    let mut sums = std::collections::BTreeSet::new();
    let mut ops = 0;
    for (i, e) in outputs.iter().enumerate() {
        if outputs[..i].contains(e) {
            continue;
        }
        let mut groups = std::collections::BTreeSet::new();
        for (t, _) in e.terms() {
            let degree: usize = t.mono.vars().iter().map(|(_, e)| *e as usize).sum();
            // the coefficient times each variable, and the addition
            ops += 1 + degree;
            if let Trig::Cos(k) | Trig::Sin(k) = t.trig {
                groups.insert(t.trig);
                if k.iter().filter(|&&c| c != 0).count() > 1 || k.iter().any(|&c| c.abs() > 1) {
                    sums.insert(k);
                }
            }
        }
        ops += groups.len();
    }
    ops + 3 * sums.len()
}

/// The inputs `f` reads, with their lengths: `q`, then `qd`, `qdd`, `p`
/// where its outputs' variables (or its graph's inputs) use them.
fn function_inputs(f: &Function, sig: &Signature) -> Vec<(&'static str, usize)> {
    let (mut qd, mut qdd, mut p) = (false, false, false);
    let vars = f
        .outputs
        .iter()
        .flat_map(|e| e.terms())
        .flat_map(|(t, _)| t.mono.vars().iter().map(|(v, _)| *v));
    for v in vars {
        match v {
            Var::Qd(_) | Var::SignQd(_) => qd = true,
            Var::Qdd(_) => qdd = true,
            Var::Param(_) => p = true,
            _ => {}
        }
    }
    if let Some((g, ids)) = &f.graph {
        for i in g.inputs(ids) {
            match i {
                Input::Qd(_) | Input::SignQd(_) => qd = true,
                Input::Qdd(_) => qdd = true,
                Input::Param(_) => p = true,
                _ => {}
            }
        }
    }
    let mut args = vec![("q", sig.joints)];
    if qd {
        args.push(("qd", sig.joints));
    }
    if qdd {
        args.push(("qdd", sig.joints));
    }
    if p {
        args.push(("p", sig.params));
    }
    args
}

/// A float literal that reads back to `x` exactly.
fn literal(x: f64) -> String {
    let s = format!("{x:?}");
    if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("NaN") {
        s
    } else {
        format!("{s}.0")
    }
}

impl Language {
    fn index(self, array: &str, i: usize) -> String {
        match self {
            Language::Matlab => format!("{array}({})", i + 1),
            _ => format!("{array}[{i}]"),
        }
    }
    /// `sign(x)`, 0 at 0 (the helper each file defines, or MATLAB's own).
    fn sign(self, x: &str) -> String {
        match self {
            Language::Python => format!("_sign0({x})"),
            Language::Matlab => format!("sign({x})"),
            _ => format!("sign0({x})"),
        }
    }
    /// The statement declaring the local `name = value`.
    fn decl(self, name: &str, value: &str) -> String {
        let ind = "    ";
        match self {
            Language::Rust => format!("{ind}let {name} = {value};\n"),
            Language::C => format!("{ind}const double {name} = {value};\n"),
            Language::Python => format!("{ind}{name} = {value}\n"),
            Language::Matlab => format!("{ind}{name} = {value};\n"),
        }
    }
    fn comment(self) -> &'static str {
        match self {
            Language::Rust | Language::C => "//",
            Language::Python => "#",
            Language::Matlab => "%",
        }
    }
}

/// Emits `functions` in `lang`, with a header comment `title`. MATLAB
/// calls only a file's first function from outside, so there `entry` (the
/// file's name) comes first: it returns every function's outputs, shaped,
/// and the others follow as its local functions.
pub fn emit(
    lang: Language,
    title: &str,
    entry: &str,
    sig: &Signature,
    functions: &[Function],
) -> String {
    let mut out = String::new();
    let c = lang.comment();
    let _ = writeln!(out, "{c} {title}");
    let _ = writeln!(
        out,
        "{c} Generated by kinodyn (`kinodyn symbolic`): exact closed forms, SI units."
    );
    match lang {
        Language::Rust => {
            out += "\n/// `sign(x)`, 0 at 0.\n#[allow(dead_code)]\n#[inline]\nfn sign0(x: f64) -> f64 {\n    if x > 0.0 { 1.0 } else if x < 0.0 { -1.0 } else { 0.0 }\n}\n";
        }
        Language::C => {
            out += "\n#include <math.h>\n\nstatic inline double sign0(double x) { return (double)((x > 0.0) - (x < 0.0)); }\n";
        }
        Language::Python => {
            out += "\nimport math\n\n\ndef _sign0(x):\n    return (x > 0) - (x < 0)\n";
        }
        Language::Matlab => {
            let _ = writeln!(
                out,
                "{c} Save as {entry}.m; the functions after the first are its local functions."
            );
            out += "\n";
            out += &matlab_entry(entry, sig, functions);
        }
    }
    for f in functions {
        out += "\n";
        out += &function(lang, sig, f);
    }
    out
}

/// The angle `k . theta` as code.
fn angle_code(lang: Language, sig: &Signature, k: &Freq) -> String {
    let mut s = String::new();
    for (j, &c) in k.iter().enumerate().filter(|(_, c)| **c != 0) {
        let x = if j < sig.joints {
            lang.index("q", j)
        } else {
            literal(sig.angles.get(j - sig.joints).copied().unwrap_or(f64::NAN))
        };
        let body = match c.unsigned_abs() {
            1 => x,
            m => format!("{m}.0 * {x}"),
        };
        if s.is_empty() {
            s = if c < 0 { format!("-{body}") } else { body };
        } else {
            s += if c < 0 { " - " } else { " + " };
            s += &body;
        }
    }
    s
}

/// A monomial's factors as code (empty for 1), its square roots folded into
/// the returned coefficient factor.
fn monomial_code(lang: Language, m: &Monomial) -> (Vec<String>, f64) {
    let mut factors = Vec::new();
    let mut k = 1.0;
    for &(v, e) in m.vars() {
        let x = match v {
            Var::Q(j) => lang.index("q", j as usize),
            Var::Qd(j) => lang.index("qd", j as usize),
            Var::Qdd(j) => lang.index("qdd", j as usize),
            Var::Param(i) => lang.index("p", i as usize),
            Var::SignQd(j) => lang.sign(&lang.index("qd", j as usize)),
            Var::Sqrt2 => {
                k *= std::f64::consts::SQRT_2.powi(e as i32);
                continue;
            }
            Var::Sqrt3 => {
                k *= 3f64.sqrt().powi(e as i32);
                continue;
            }
        };
        for _ in 0..e {
            factors.push(x.clone());
        }
    }
    (factors, k)
}

/// How one angle combination's sine and cosine are formed.
enum Recipe {
    /// `sin`/`cos` of the angle itself (one joint, or a constant).
    Direct,
    /// `k = p + e_j` by the angle-addition formulas from `p` (its sine
    /// negated when `negated`: `p` is the canonical `-p`) and joint `j`.
    Sum {
        parent: Freq,
        negated: bool,
        unit: Freq,
    },
}

/// Numbers every angle combination `freqs` uses, and the ones their
/// angle-addition chains pass through, and writes their sines and cosines
/// into `body`: one `sin_cos` per joint (or constant angle), every sum from
/// a shorter one by `cos(p + e) = cos p cos e - sin p sin e` and
/// `sin(p + e) = sin p cos e + cos p sin e` (four multiplications, not a
/// call). Only what is used is written (`used`: sine, cosine per number of
/// `freqs`). Returns the numbering of every combination written.
fn trig_prelude(
    lang: Language,
    sig: &Signature,
    freqs: &BTreeMap<Freq, usize>,
    used: &[(bool, bool)],
    body: &mut String,
) -> BTreeMap<Freq, usize> {
    let mut plan: Vec<(Freq, Recipe)> = Vec::new();
    let mut index: BTreeMap<Freq, usize> = BTreeMap::new();
    fn ensure(k: Freq, plan: &mut Vec<(Freq, Recipe)>, index: &mut BTreeMap<Freq, usize>) -> usize {
        if let Some(&i) = index.get(&k) {
            return i;
        }
        let nonzero: Vec<usize> = (0..k.len()).filter(|&j| k[j] != 0).collect();
        let recipe = if nonzero.len() == 1 && k[nonzero[0]] == 1 {
            Recipe::Direct
        } else {
            // canonical: the first entry is positive; take one step of it off
            let j = nonzero[0];
            let mut unit = [0i8; super::expr::MAX_ANGLES];
            unit[j] = 1;
            let mut parent = k;
            parent[j] -= 1;
            let negated = parent.iter().find(|&&x| x != 0).is_some_and(|&x| x < 0);
            if negated {
                for x in parent.iter_mut() {
                    *x = -*x;
                }
            }
            ensure(parent, plan, index);
            ensure(unit, plan, index);
            Recipe::Sum {
                parent,
                negated,
                unit,
            }
        };
        plan.push((k, recipe));
        let i = plan.len() - 1;
        index.insert(k, i);
        i
    }
    for k in freqs.keys() {
        ensure(*k, &mut plan, &mut index);
    }
    // what is needed: the outputs' uses, and all of every link of a chain
    let mut need = vec![(false, false); plan.len()];
    for (k, i) in freqs {
        need[index[k]] = used[*i];
    }
    for i in (0..plan.len()).rev() {
        if let (Recipe::Sum { parent, unit, .. }, (true, _) | (_, true)) = (&plan[i].1, need[i]) {
            need[index[parent]] = (true, true);
            need[index[unit]] = (true, true);
        }
    }
    let ind = "    ";
    let decl = |name: String, value: String| lang.decl(&name, &value);
    let (sin, cos) = match lang {
        Language::Rust => ("", ""),
        Language::C | Language::Matlab => ("sin", "cos"),
        Language::Python => ("math.sin", "math.cos"),
    };
    for (i, (k, recipe)) in plan.iter().enumerate() {
        let (ns, nc) = need[i];
        match recipe {
            Recipe::Direct => {
                let a = angle_code(lang, sig, k);
                let j = k.iter().position(|&x| x != 0).unwrap_or(0);
                if j >= sig.joints {
                    // a constant angle: its values
                    let v = sig.angles.get(j - sig.joints).copied().unwrap_or(f64::NAN);
                    if ns {
                        *body += &decl(format!("s{i}"), literal(v.sin()));
                    }
                    if nc {
                        *body += &decl(format!("c{i}"), literal(v.cos()));
                    }
                } else if lang == Language::Rust && ns && nc {
                    *body += &format!("{ind}let (s{i}, c{i}) = {a}.sin_cos();\n");
                } else if lang == Language::Rust {
                    if ns {
                        *body += &decl(format!("s{i}"), format!("{a}.sin()"));
                    }
                    if nc {
                        *body += &decl(format!("c{i}"), format!("{a}.cos()"));
                    }
                } else {
                    if ns {
                        *body += &decl(format!("s{i}"), format!("{sin}({a})"));
                    }
                    if nc {
                        *body += &decl(format!("c{i}"), format!("{cos}({a})"));
                    }
                }
            }
            Recipe::Sum {
                parent,
                negated,
                unit,
            } => {
                let (p, e) = (index[parent], index[unit]);
                // sin p is -s_p when negated
                let minus = if *negated { " + " } else { " - " };
                if nc {
                    *body += &decl(format!("c{i}"), format!("c{p} * c{e}{minus}s{p} * s{e}"));
                }
                if ns {
                    let lead = if *negated { "-" } else { "" };
                    *body += &decl(format!("s{i}"), format!("{lead}s{p} * c{e} + c{p} * s{e}"));
                }
            }
        }
    }
    index
}

/// Terms of code: a coefficient and the factors it multiplies.
type CodeTerms = Vec<(f64, Vec<String>)>;

/// A matrix of expressions, row by row.
pub type ExprRows = [Vec<Expr>];

/// A sum of `coefficient * factors` as code.
fn sum_code(terms: &[(f64, Vec<String>)]) -> String {
    let mut s = String::new();
    for (c, factors) in terms {
        let mag = c.abs();
        let body = if factors.is_empty() {
            literal(mag)
        } else if mag == 1.0 {
            factors.join(" * ")
        } else {
            format!("{} * {}", literal(mag), factors.join(" * "))
        };
        if s.is_empty() {
            s = if *c < 0.0 { format!("-{body}") } else { body };
        } else {
            s += if *c < 0.0 { " - " } else { " + " };
            s += &body;
        }
    }
    if s.is_empty() { "0.0".into() } else { s }
}

/// MATLAB's entry function: `[a, b, ...] = entry(q, qd, qdd, p)`, one
/// output per function, each reshaped to its rows.
fn matlab_entry(entry: &str, sig: &Signature, functions: &[Function]) -> String {
    let mut list: Vec<&str> = Vec::new();
    for a in ["q", "qd", "qdd", "p"] {
        if functions
            .iter()
            .any(|f| function_inputs(f, sig).iter().any(|(x, _)| *x == a))
        {
            list.push(a);
        }
    }
    let names: Vec<&str> = functions.iter().map(|f| f.output.as_str()).collect();
    let mut s = format!(
        "function [{}] = {entry}({})\n",
        names.join(", "),
        list.join(", ")
    );
    for (f, out) in functions.iter().zip(&names) {
        let args: Vec<&str> = function_inputs(f, sig).iter().map(|(a, _)| *a).collect();
        let call = format!("{}({})", f.name, args.join(", "));
        let cols = f.outputs.len() / f.rows.max(1);
        let _ = if cols > 1 {
            writeln!(s, "    {out} = reshape({call}, {cols}, {}).';", f.rows)
        } else {
            writeln!(s, "    {out} = {call};")
        };
    }
    s += "end\n";
    s
}

fn function(lang: Language, sig: &Signature, f: &Function) -> String {
    let body = match &f.graph {
        Some((g, ids)) => graph_body(lang, g, ids),
        None => sums_body(lang, sig, f),
    };
    wrap(lang, sig, f, &body)
}

/// The statements of a graph-bodied function: the joints' sines and
/// cosines, one temporary per operation node, the outputs.
fn graph_body(lang: Language, g: &Graph, outs: &[Id]) -> String {
    let ind = "    ";
    let end = match lang {
        Language::Python => "",
        _ => ";",
    };
    let decl = |name: &str, value: &str| lang.decl(name, value);
    let mut body = String::new();
    let inputs = g.inputs(outs);
    for i in &inputs {
        let (j, sin) = match *i {
            Input::SinQ(j) => (j, true),
            Input::CosQ(j) => (j, false),
            _ => continue,
        };
        let q = lang.index("q", j as usize);
        let (name, call) = match (lang, sin) {
            (Language::Rust, true) => (format!("s{j}"), format!("{q}.sin()")),
            (Language::Rust, false) => (format!("c{j}"), format!("{q}.cos()")),
            (Language::Python, true) => (format!("s{j}"), format!("math.sin({q})")),
            (Language::Python, false) => (format!("c{j}"), format!("math.cos({q})")),
            (_, true) => (format!("s{j}"), format!("sin({q})")),
            (_, false) => (format!("c{j}"), format!("cos({q})")),
        };
        body += &decl(&name, &call);
    }
    let operand = |id: Id| -> String {
        match g.node(id) {
            Node::Const(b) => {
                let x = f64::from_bits(b);
                if x < 0.0 {
                    format!("({})", literal(x))
                } else {
                    literal(x)
                }
            }
            Node::Input(i) => match i {
                Input::Q(j) => lang.index("q", j as usize),
                Input::Qd(j) => lang.index("qd", j as usize),
                Input::Qdd(j) => lang.index("qdd", j as usize),
                Input::Param(k) => lang.index("p", k as usize),
                Input::SinQ(j) => format!("s{j}"),
                Input::CosQ(j) => format!("c{j}"),
                Input::SignQd(j) => lang.sign(&lang.index("qd", j as usize)),
            },
            _ => format!("t{}", id.index()),
        }
    };
    let order = g.live(outs);
    for id in order {
        let value = match g.node(id) {
            Node::Add(a, b) => format!("{} + {}", operand(a), operand(b)),
            Node::Sub(a, b) => format!("{} - {}", operand(a), operand(b)),
            Node::Mul(a, b) => format!("{} * {}", operand(a), operand(b)),
            Node::Neg(a) => format!("-{}", operand(a)),
            Node::Const(_) | Node::Input(_) => continue,
        };
        body += &decl(&format!("t{}", id.index()), &value);
    }
    for (o, id) in outs.iter().enumerate() {
        // a constant output needs no parentheses
        let value = match g.as_const(*id) {
            Some(x) => literal(x),
            None => operand(*id),
        };
        let _ = writeln!(body, "{ind}{} = {value}{end}", lang.index("out", o));
    }
    body
}

/// The statements of a function of expanded sums.
fn sums_body(lang: Language, sig: &Signature, f: &Function) -> String {
    // the distinct angle combinations, numbered
    let mut freqs: BTreeMap<Freq, usize> = BTreeMap::new();
    // whether each one's sine and cosine are used
    let mut used: Vec<(bool, bool)> = Vec::new();
    for e in &f.outputs {
        for (t, _) in e.terms() {
            if let Trig::Cos(k) | Trig::Sin(k) = t.trig {
                let next = freqs.len();
                let i = *freqs.entry(k).or_insert(next);
                if i == used.len() {
                    used.push((false, false));
                }
                match t.trig {
                    Trig::Sin(_) => used[i].0 = true,
                    _ => used[i].1 = true,
                }
            }
        }
    }
    let mut body = String::new();
    let ind = "    ";
    let end = match lang {
        Language::Rust | Language::C | Language::Matlab => ";",
        Language::Python => "",
    };
    let freqs = trig_prelude(lang, sig, &freqs, &used, &mut body);
    for (o, e) in f.outputs.iter().enumerate() {
        // an output equal to an earlier one (M's symmetric half) is copied
        if let Some(first) = f.outputs[..o].iter().position(|x| x == e && !x.is_zero()) {
            let _ = writeln!(
                body,
                "{ind}{} = {}{end}",
                lang.index("out", o),
                lang.index("out", first)
            );
            continue;
        }
        // factored by the trig factors: the polynomial part of each
        let mut groups: BTreeMap<(u8, usize), CodeTerms> = BTreeMap::new();
        for (t, c) in e.terms() {
            let key = match t.trig {
                Trig::One => (0, 0),
                Trig::Cos(k) => (1, freqs[&k]),
                Trig::Sin(k) => (2, freqs[&k]),
            };
            let (factors, root) = monomial_code(lang, &t.mono);
            groups
                .entry(key)
                .or_default()
                .push((c.to_f64() * root, factors));
        }
        let mut parts = Vec::new();
        for ((kind, i), terms) in &groups {
            let sum = sum_code(terms);
            parts.push(match kind {
                0 => sum,
                _ => {
                    let t = if *kind == 1 {
                        format!("c{i}")
                    } else {
                        format!("s{i}")
                    };
                    if terms.len() == 1 {
                        let (c, factors) = &terms[0];
                        let mut fs = vec![t];
                        fs.extend(factors.iter().cloned());
                        sum_code(&[(*c, fs)])
                    } else {
                        format!("{t} * ({sum})")
                    }
                }
            });
        }
        let value = if parts.is_empty() {
            "0.0".to_string()
        } else {
            parts.join(" + ").replace("+ -", "- ")
        };
        let _ = writeln!(body, "{ind}{} = {value}{end}", lang.index("out", o));
    }
    body
}

/// `f` with `body` as a function of `lang`.
fn wrap(lang: Language, sig: &Signature, f: &Function, body: &str) -> String {
    let m = f.outputs.len();
    let args = function_inputs(f, sig);
    let mut s = String::new();
    let name = &f.name;
    match lang {
        Language::Rust => {
            let _ = writeln!(s, "/// {}", f.doc);
            let list: Vec<String> = args
                .iter()
                .map(|(a, k)| format!("{a}: &[f64; {k}]"))
                .collect();
            let _ = writeln!(
                s,
                "#[allow(clippy::all, unused_variables, non_snake_case)]\n#[inline]\npub fn {name}({}, out: &mut [f64; {m}]) {{",
                list.join(", ")
            );
            s += body;
            s += "}\n";
        }
        Language::C => {
            let _ = writeln!(s, "/* {} */", f.doc);
            let list: Vec<String> = args
                .iter()
                .map(|(a, k)| format!("const double {a}[{k}]"))
                .collect();
            let _ = writeln!(s, "void {name}({}, double out[{m}]) {{", list.join(", "));
            s += body;
            s += "}\n";
        }
        Language::Python => {
            let list: Vec<&str> = args.iter().map(|(a, _)| *a).collect();
            let _ = writeln!(
                s,
                "\ndef {name}({}):\n    \"\"\"{}\"\"\"",
                list.join(", "),
                f.doc
            );
            let _ = writeln!(s, "    out = [0.0] * {m}");
            s += body;
            s += "    return out\n";
        }
        Language::Matlab => {
            let list: Vec<&str> = args.iter().map(|(a, _)| *a).collect();
            let _ = writeln!(
                s,
                "function out = {name}({})\n    % {}",
                list.join(", "),
                f.doc
            );
            let _ = writeln!(s, "    out = zeros({m}, 1);");
            s += body;
            s += "end\n";
        }
    }
    s
}

/// The functions of `what` for a chain: `fk` (tool position then rotation,
/// row-major: 12 values), `jacobian` (the geometric Jacobian, 6 x n
/// row-major, and the task Jacobian when the model has a task space),
/// `dynamics` (`mass_matrix`, `coriolis`, `gravity`, `inverse_dynamics`).
pub fn functions(
    prefix: &str,
    fk: Option<&super::chain::SymTransform>,
    jacobian: Option<(&ExprRows, Option<&ExprRows>)>,
    dynamics: Option<&super::SymDynamics>,
) -> Vec<Function> {
    let mut out = Vec::new();
    if let Some(t) = fk {
        let mut outputs: Vec<Expr> = t.p.to_vec();
        outputs.extend(t.r.iter().flatten().cloned());
        out.push(Function {
            name: format!("{prefix}fk"),
            output: "fk".into(),
            graph: None,
            rows: 12,
            doc: "Tool pose: out = [x, y, z, R00, R01, R02, R10, ..., R22] (m).".into(),
            outputs,
        });
    }
    if let Some((j, task)) = jacobian {
        out.push(Function {
            name: format!("{prefix}jacobian"),
            output: "jacobian".into(),
            graph: None,
            rows: 6,
            doc: "Geometric Jacobian of the tool, base axes, rows vx vy vz wx wy wz, row-major."
                .into(),
            outputs: j.iter().flatten().cloned().collect(),
        });
        if let Some(task) = task {
            out.push(Function {
                name: format!("{prefix}task_jacobian"),
                output: "task_jacobian".into(),
                graph: None,
                rows: task.len(),
                doc: "Task Jacobian, one row per task coordinate, row-major.".into(),
                outputs: task.iter().flatten().cloned().collect(),
            });
        }
    }
    if let Some(d) = dynamics {
        out.push(Function {
            name: format!("{prefix}mass_matrix"),
            output: "mass_matrix".into(),
            graph: None,
            rows: d.mass_matrix.len(),
            doc: "M(q), row-major.".into(),
            outputs: d.mass_matrix.iter().flatten().cloned().collect(),
        });
        out.push(Function {
            name: format!("{prefix}coriolis"),
            output: "coriolis".into(),
            graph: None,
            rows: d.coriolis.len(),
            doc: "C(q, qd) by Christoffel symbols, row-major.".into(),
            outputs: d.coriolis.iter().flatten().cloned().collect(),
        });
        out.push(Function {
            name: format!("{prefix}gravity"),
            output: "gravity".into(),
            graph: None,
            rows: d.gravity.len(),
            doc: "g(q), N or N m per joint.".into(),
            outputs: d.gravity.clone(),
        });
        out.push(Function {
            name: format!("{prefix}inverse_dynamics"),
            output: "inverse_dynamics".into(),
            graph: None,
            rows: d.tau.len(),
            doc: "tau = M qdd + C qd + g + friction, N or N m per joint.".into(),
            outputs: d.tau.clone(),
        });
    }
    out
}

/// What [`generate`] writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantities {
    /// `<robot>_fk`.
    Fk,
    /// `<robot>_jacobian` and, with a task space, `<robot>_task_jacobian`.
    Jacobian,
    /// `<robot>_mass_matrix`, `_coriolis`, `_gravity`, `_inverse_dynamics`.
    Dynamics,
}

/// `scara` -> `scara`, `my-arm 2` -> `my_arm_2`, `2r` -> `robot_2r`.
pub fn identifier(name: &str) -> String {
    let mut s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect();
    if !s.starts_with(|c: char| c.is_ascii_alphabetic()) {
        s = format!("robot_{s}");
    }
    s
}

/// The name of the entry function (and file) MATLAB code of `what` for
/// the robot `name` gets: `scara_dynamics`, `ur5_fk_jacobians`.
pub fn entry_name(name: &str, what: &[Quantities]) -> String {
    let what: Vec<&str> = what
        .iter()
        .map(|w| match w {
            Quantities::Fk => "fk",
            Quantities::Jacobian => "jacobians",
            Quantities::Dynamics => "dynamics",
        })
        .collect();
    format!("{}_{}", identifier(name), what.join("_"))
}

/// The source file of `what` for `model` in `lang`: its functions named
/// after the model (`scara_inverse_dynamics`), the parameters (with
/// `symbols` symbolic, or constants with no exact decimal) listed with
/// their values in the header.
pub fn generate(
    model: &crate::Model,
    lang: Language,
    what: &[Quantities],
    symbols: &mut super::Symbols,
) -> crate::Result<String> {
    let chain = super::sym_chain(model, symbols)?;
    let n = model.dof();
    let has = |q: Quantities| what.contains(&q);
    let jac = has(Quantities::Jacobian).then(|| super::geometric_jacobian(&chain, n));
    let task_rows: Option<Vec<Vec<Expr>>> = match (has(Quantities::Jacobian), model.task_space()) {
        (true, Some(_)) => Some(
            super::task_space(model, &chain)?
                .into_iter()
                .map(|(_, _, row)| row)
                .collect(),
        ),
        _ => None,
    };
    let dy = match has(Quantities::Dynamics) {
        true => Some(super::dynamics(model, &chain, symbols)?),
        false => None,
    };
    let mut fs = functions(
        &format!("{}_", identifier(model.name())),
        has(Quantities::Fk).then_some(&chain.t_world_tool),
        jac.as_deref().map(|j| (j, task_rows.as_deref())),
        dy.as_ref(),
    );
    // FK, M, g and tau as the traced transform products and Newton–Euler
    // recursion where those take fewer operations than the expanded sums
    let steps = &chain.dh;
    for f in fs.iter_mut() {
        let mut g = Graph::new();
        let (outs, how) = match f.output.as_str() {
            "fk" => (
                super::nea::forward_kinematics(steps, &mut g),
                "the transforms multiplied out",
            ),
            "inverse_dynamics" => (
                super::nea::newton_euler(model, steps, symbols, &mut g)?,
                "Newton–Euler traced",
            ),
            "gravity" => (
                super::nea::gravity_torques(model, steps, symbols, &mut g)?,
                "Newton–Euler at rest traced",
            ),
            "mass_matrix" => (
                super::nea::mass_matrix(model, steps, symbols, &mut g)?,
                "Newton–Euler per unit acceleration traced",
            ),
            _ => continue,
        };
        let traced = g.live(&outs).len();
        let expanded = expanded_operations(&f.outputs);
        if traced < expanded {
            f.doc += &format!(
                " Code: {how} for this robot, {traced} operations (the expanded closed form: about {expanded})."
            );
            f.graph = Some((g, outs));
        } else {
            f.doc += &format!(
                " Code: the expanded closed form, about {expanded} operations ({how}: {traced})."
            );
        }
    }
    let sig = Signature {
        joints: n,
        params: symbols.names.len(),
        angles: chain.dh.angles.values.clone(),
    };
    let what_given = what;
    let what: Vec<&str> = what
        .iter()
        .map(|w| match w {
            Quantities::Fk => "forward kinematics",
            Quantities::Jacobian => "Jacobians",
            Quantities::Dynamics => "Euler–Lagrange dynamics",
        })
        .collect();
    let what = what.join(", ");
    let c = lang.comment();
    let mut title = format!(
        "{}: {what} in closed form; q (and qd, qdd) in joint order: {}",
        model.name(),
        model.joint_names()
    );
    for (i, (name, value)) in symbols.names.iter().zip(&symbols.values).enumerate() {
        title += &format!("\n{c} p[{i}] = {name} = {value:?}");
    }
    Ok(emit(
        lang,
        &title,
        &entry_name(model.name(), what_given),
        &sig,
        &fs,
    ))
}
