//! Expressions as text in the report's notation: `400 cos(theta2) + 250
//! cos(theta2 + theta3)`, `b4 - 257.7`, joint rates `b1'` and accelerations
//! `b1''`, `sqrt(2)`; terms ordered polynomial part first (variables before
//! the constant), then by the joints their angles involve.

use super::expr::{Expr, Freq, Monomial, Term, Trig, Var};
use super::rational::Q;

/// Names for printing: the joints' and the parameters', and the constant
/// angles' values.
#[derive(Clone, Debug)]
pub struct Names {
    /// Joint names, by index (`b1`, `theta2`, ...).
    pub joints: Vec<String>,
    /// Parameter names, by index (`m1`, `a2`, ...).
    pub params: Vec<String>,
    /// Constant angles (rad), at the angle indices after the joints'.
    pub angles: Vec<f64>,
    /// Typeset as LaTeX (`\theta_{2}`, `\cos`, `\dot{b}_{1}`) instead of text.
    pub latex: bool,
}

/// `theta2` as `\theta_{2}`, `I2xx` as `I_{2xx}`, `b1` as `b_{1}`.
fn latex_name(name: &str) -> String {
    const GREEK: [&str; 16] = [
        "alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota", "kappa",
        "lambda", "mu", "nu", "phi", "psi", "omega",
    ];
    let split = name
        .find(|c: char| c.is_ascii_digit())
        .unwrap_or(name.len());
    let (base, sub) = name.split_at(split);
    let base = if GREEK.contains(&base) {
        format!("\\{base}")
    } else {
        base.replace('_', "\\_")
    };
    if sub.is_empty() {
        base
    } else {
        format!("{base}_{{{sub}}}")
    }
}

impl Names {
    fn var(&self, v: Var) -> String {
        let joint = |j: u8| {
            let name = self
                .joints
                .get(j as usize)
                .cloned()
                .unwrap_or_else(|| format!("q{}", j + 1));
            if self.latex { latex_name(&name) } else { name }
        };
        // `\dot{b}_{1}` from `b_{1}`
        let dotted = |j: u8, dots: &str| {
            let name = joint(j);
            match name.split_once('_') {
                Some((base, sub)) => format!("\\{dots}{{{base}}}_{sub}"),
                None => format!("\\{dots}{{{name}}}"),
            }
        };
        match (v, self.latex) {
            (Var::Q(j), _) => joint(j),
            (Var::Qd(j), false) => format!("{}'", joint(j)),
            (Var::Qdd(j), false) => format!("{}''", joint(j)),
            (Var::SignQd(j), false) => format!("sign({}')", joint(j)),
            (Var::Qd(j), true) => dotted(j, "dot"),
            (Var::Qdd(j), true) => dotted(j, "ddot"),
            (Var::SignQd(j), true) => format!("\\operatorname{{sign}}({})", dotted(j, "dot")),
            (Var::Param(i), _) => {
                let name = self
                    .params
                    .get(i as usize)
                    .cloned()
                    .unwrap_or_else(|| format!("p{i}"));
                if self.latex { latex_name(&name) } else { name }
            }
            (Var::Sqrt2, false) => "sqrt(2)".into(),
            (Var::Sqrt3, false) => "sqrt(3)".into(),
            (Var::Sqrt2, true) => "\\sqrt{2}".into(),
            (Var::Sqrt3, true) => "\\sqrt{3}".into(),
        }
    }
    /// `theta2 + theta3`, `2 theta2 - theta3`.
    fn angle(&self, k: &Freq) -> String {
        let mut s = String::new();
        for (j, &c) in k.iter().enumerate().filter(|(_, c)| **c != 0) {
            let name = if j < self.joints.len() {
                self.var(Var::Q(j as u8))
            } else {
                // a constant angle, in degrees
                let v = self
                    .angles
                    .get(j - self.joints.len())
                    .copied()
                    .unwrap_or(f64::NAN);
                if self.latex {
                    format!("{}^\\circ", short(v.to_degrees()))
                } else {
                    format!("{} deg", short(v.to_degrees()))
                }
            };
            let mag = c.unsigned_abs();
            let body = if mag == 1 {
                name
            } else {
                format!("{mag} {name}")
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
    fn monomial(&self, m: &Monomial) -> String {
        m.vars()
            .iter()
            .map(|&(v, e)| {
                if e == 1 {
                    self.var(v)
                } else if self.latex {
                    format!("{}^{{{e}}}", self.var(v))
                } else {
                    format!("{}^{e}", self.var(v))
                }
            })
            .collect::<Vec<_>>()
            .join(" ")
    }
    fn trig(&self, t: &Trig) -> Option<String> {
        match t {
            Trig::One => None,
            Trig::Cos(k) if self.latex => Some(format!("\\cos({})", self.angle(k))),
            Trig::Sin(k) if self.latex => Some(format!("\\sin({})", self.angle(k))),
            Trig::Cos(k) => Some(format!("cos({})", self.angle(k))),
            Trig::Sin(k) => Some(format!("sin({})", self.angle(k))),
        }
    }
}

/// The order terms are printed in: polynomial part first (a constant last
/// among them), then by how many joints the angle involves and which.
fn print_key(t: &Term) -> (u8, Vec<(usize, i8)>, u8, bool, Monomial) {
    let (kind, k) = match &t.trig {
        Trig::One => (0, None),
        Trig::Cos(k) => (1, Some(k)),
        Trig::Sin(k) => (2, Some(k)),
    };
    let joints: Vec<(usize, i8)> = k.map_or(Vec::new(), |k| {
        k.iter()
            .enumerate()
            .filter(|(_, c)| **c != 0)
            .map(|(j, c)| (j, *c))
            .collect()
    });
    (joints.len() as u8, joints, kind, t.mono.is_one(), t.mono)
}

/// `e` as text with `names`; each coefficient multiplied by `scale(term)`
/// (a unit change, e.g. m to mm) first. Terms that differ only in their
/// parameters are collected: `(m1 + m2 + m3 + m4) b1''`.
pub fn text_scaled(e: &Expr, names: &Names, scale: &dyn Fn(&Term) -> Q) -> String {
    // group by the trig factor and the joint variables; parameters inside
    let mut groups: Vec<(Term, Vec<(Q, Monomial)>)> = Vec::new();
    let mut index: std::collections::HashMap<Term, usize> = std::collections::HashMap::new();
    for (t, c) in e.terms() {
        let c = *c * scale(t);
        let (params, rest) = t
            .mono
            .split(|v| matches!(v, Var::Param(_) | Var::Sqrt2 | Var::Sqrt3));
        let key = Term {
            trig: t.trig,
            mono: rest,
        };
        match index.entry(key) {
            std::collections::hash_map::Entry::Occupied(i) => groups[*i.get()].1.push((c, params)),
            std::collections::hash_map::Entry::Vacant(v) => {
                v.insert(groups.len());
                groups.push((key, vec![(c, params)]));
            }
        }
    }
    groups.sort_by_cached_key(|(k, _)| print_key(k));
    let mut out = String::new();
    let sep = if names.latex { " \\, " } else { " " };
    for (key, members) in groups {
        let rest: Vec<String> = [
            (!key.mono.is_one()).then(|| names.monomial(&key.mono)),
            names.trig(&key.trig),
        ]
        .into_iter()
        .flatten()
        .collect();
        let (negative, body) = if members.len() == 1 {
            let (c, params) = &members[0];
            let mut factors: Vec<String> = Vec::new();
            if !params.is_one() {
                factors.push(names.monomial(params));
            }
            factors.extend(rest);
            (c.is_negative(), product(names, c.abs(), &factors, sep))
        } else {
            // all negative: the sign goes in front of the parentheses
            let flip = members.iter().all(|(c, _)| c.is_negative());
            let sum = members
                .iter()
                .map(|(c, params)| (if flip { -*c } else { *c }, params))
                .map(|(c, params)| {
                    let factors = if params.is_one() {
                        Vec::new()
                    } else {
                        vec![names.monomial(params)]
                    };
                    (c.is_negative(), product(names, c.abs(), &factors, sep))
                })
                .fold(String::new(), |acc, (neg, t)| signed(acc, neg, &t));
            let inner = if rest.is_empty() {
                sum
            } else {
                let (open, close) = if names.latex {
                    ("\\left(", "\\right)")
                } else {
                    ("(", ")")
                };
                format!("{open}{sum}{close}{sep}{}", rest.join(sep))
            };
            (flip, inner)
        };
        out = signed(out, negative, &body);
    }
    if out.is_empty() { "0".into() } else { out }
}

/// `acc + t` or `acc - t` (`-t` when `acc` is empty).
fn signed(acc: String, negative: bool, t: &str) -> String {
    // appended in place: a sum of 10^5 terms must not be copied per term
    let mut acc = acc;
    acc += match (acc.is_empty(), negative) {
        (true, false) => "",
        (true, true) => "-",
        (false, false) => " + ",
        (false, true) => " - ",
    };
    acc += t;
    acc
}

/// `mag factors...`, the magnitude omitted when 1 and factors follow.
fn product(names: &Names, mag: Q, factors: &[String], sep: &str) -> String {
    let number = if names.latex && mag.to_string().contains('/') {
        format!("\\frac{{{}}}{{{}}}", mag.num(), mag.den())
    } else {
        mag.to_string()
    };
    match (factors.is_empty(), mag == Q::ONE) {
        (true, _) => number,
        (false, true) => factors.join(sep),
        (false, false) => format!("{number}{sep}{}", factors.join(sep)),
    }
}

/// The factor per term that shows an expression of length dimension `dim`
/// (1 for a position, 0 for a ratio such as a prismatic joint's Jacobian
/// column) in a unit of `per_metre` per metre (1000: mm): each power of a
/// length variable (`is_length`) in a term carries that much of the unit.
pub fn length_unit_scale(
    dim: i32,
    per_metre: Q,
    is_length: impl Fn(Var) -> bool,
) -> impl Fn(&Term) -> Q {
    move |t: &Term| {
        let carried: i32 = t
            .mono
            .vars()
            .iter()
            .filter(|(v, _)| is_length(*v))
            .map(|(_, e)| *e as i32)
            .sum();
        let p = dim - carried;
        let mut f = Q::ONE;
        for _ in 0..p.unsigned_abs() {
            f = if p > 0 { f * per_metre } else { f / per_metre };
        }
        f
    }
}

/// `e` as text with `names`.
pub fn text(e: &Expr, names: &Names) -> String {
    text_scaled(e, names, &|_| Q::ONE)
}

/// A number in at most 12 significant digits, without trailing zeros.
pub(crate) fn short(v: f64) -> String {
    let s = format!("{v:.12}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}
