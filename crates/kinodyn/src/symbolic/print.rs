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
}

impl Names {
    fn var(&self, v: Var) -> String {
        let joint = |j: u8| {
            self.joints
                .get(j as usize)
                .cloned()
                .unwrap_or_else(|| format!("q{}", j + 1))
        };
        match v {
            Var::Q(j) => joint(j),
            Var::Qd(j) => format!("{}'", joint(j)),
            Var::Qdd(j) => format!("{}''", joint(j)),
            Var::SignQd(j) => format!("sign({}')", joint(j)),
            Var::Param(i) => self
                .params
                .get(i as usize)
                .cloned()
                .unwrap_or_else(|| format!("p{i}")),
            Var::Sqrt2 => "sqrt(2)".into(),
            Var::Sqrt3 => "sqrt(3)".into(),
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
                format!("{} deg", short(v.to_degrees()))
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
        m.0.iter()
            .map(|&(v, e)| {
                if e == 1 {
                    self.var(v)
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
    (
        joints.len() as u8,
        joints,
        kind,
        t.mono.0.is_empty(),
        t.mono.clone(),
    )
}

/// `e` as text with `names`; each coefficient multiplied by `scale(term)`
/// (a unit change, e.g. m to mm) first.
pub fn text_scaled(e: &Expr, names: &Names, scale: &dyn Fn(&Term) -> Q) -> String {
    let mut terms: Vec<(&Term, Q)> = e.terms().map(|(t, c)| (t, *c * scale(t))).collect();
    terms.sort_by_key(|a| print_key(a.0));
    let mut out = String::new();
    for (t, c) in terms {
        let factors: Vec<String> = [
            (!t.mono.0.is_empty()).then(|| names.monomial(&t.mono)),
            names.trig(&t.trig),
        ]
        .into_iter()
        .flatten()
        .collect();
        let mag = c.abs();
        let body = match (factors.is_empty(), mag == Q::ONE) {
            (true, _) => mag.to_string(),
            (false, true) => factors.join(" "),
            (false, false) => format!("{mag} {}", factors.join(" ")),
        };
        if out.is_empty() {
            out = if c.is_negative() {
                format!("-{body}")
            } else {
                body
            };
        } else {
            out += if c.is_negative() { " - " } else { " + " };
            out += &body;
        }
    }
    if out.is_empty() { "0".into() } else { out }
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
            .0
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
