//! Expressions of robot chains in one canonical form: a finite sum of
//! `coefficient * monomial * trig`, where the coefficient is an exact
//! rational ([`Q`]), the monomial a product of powers of polynomial
//! variables ([`Var`]: prismatic joint values, joint rates and
//! accelerations, named parameters, `sqrt(2)`, `sqrt(3)`), and `trig` is 1
//! or the cosine or sine of an integer combination of the revolute joint
//! angles (`cos(theta2 + theta3)`).
//!
//! Products of sines and cosines are turned into sums by the product-to-sum
//! identities (`cos a cos b = (cos(a - b) + cos(a + b)) / 2`, ...), so the
//! form is unique: two expressions are equal as functions exactly when
//! their terms are equal, and `sin^2 + cos^2 = 1` or
//! `c2 c3 - s2 s3 = cos(theta2 + theta3)` hold by construction, with no
//! simplification pass and no floating-point noise (the trigonometric
//! polynomials in the angles form a ring with the basis
//! `{cos(k . theta), sin(k . theta)}`).

use super::rational::Q;
use std::collections::BTreeMap;

/// Most angles an expression can hold: the joints' and the constant angles
/// (D-H offsets and twists that are not multiples of 15 degrees) after them.
pub const MAX_ANGLES: usize = 32;

/// A polynomial variable, ordered constants first (as they print).
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub enum Var {
    /// A named parameter, by its index in the derivation's [`Symbols`](super::Symbols).
    Param(u16),
    /// `sqrt(2)` (its square is reduced to 2).
    Sqrt2,
    /// `sqrt(3)` (its square is reduced to 3).
    Sqrt3,
    /// Joint `j`'s value `q_j` (0-based): a prismatic joint's position, or a
    /// revolute joint's angle where it stands outside sin and cos (`phi`).
    Q(u8),
    /// Joint `j`'s rate `qd_j`.
    Qd(u8),
    /// Joint `j`'s acceleration `qdd_j`.
    Qdd(u8),
    /// `sign(qd_j)` (0 at rest), for Coulomb friction.
    SignQd(u8),
}

/// Integer multiples of the angles: the joints' (0 for prismatic) at their
/// indices, then the constant angles.
pub type Freq = [i8; MAX_ANGLES];

/// 1, or the cosine or sine of `k . theta`.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub enum Trig {
    /// The constant 1.
    One,
    /// `cos(k . theta)`, `k` with its first non-zero entry positive.
    Cos(Freq),
    /// `sin(k . theta)`, `k` with its first non-zero entry positive.
    Sin(Freq),
}

/// A product of powers of variables, sorted by variable, exponents > 0.
#[derive(Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Debug, Default)]
pub struct Monomial(pub Vec<(Var, u8)>);

/// One term's variable part.
#[derive(Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub struct Term {
    /// The trigonometric factor.
    pub trig: Trig,
    /// The polynomial factor.
    pub mono: Monomial,
}

/// A sum of terms with non-zero coefficients, in canonical form.
#[derive(Clone, PartialEq, Eq, Debug, Default)]
pub struct Expr {
    terms: BTreeMap<Term, Q>,
}

/// `k` with its first non-zero entry positive, and the sign that took.
fn normalize(mut k: Freq) -> (Freq, i32) {
    match k.iter().find(|&&x| x != 0) {
        None => (k, 0),
        Some(&x) if x > 0 => (k, 1),
        Some(_) => {
            for x in k.iter_mut() {
                *x = -*x;
            }
            (k, -1)
        }
    }
}

fn add_freq(a: &Freq, b: &Freq, sign: i8) -> Freq {
    let mut k = [0i8; MAX_ANGLES];
    for i in 0..MAX_ANGLES {
        k[i] = a[i].saturating_add(sign.saturating_mul(b[i]));
    }
    k
}

/// `cos(k . theta)` (sign +1 or 0) or `sin` in canonical form: the trig
/// factor and the sign of its coefficient (0: the term vanishes).
fn trig_of(cos: bool, k: Freq) -> (Trig, i32) {
    let (k, s) = normalize(k);
    match (cos, s) {
        (true, 0) => (Trig::One, 1),
        (false, 0) => (Trig::One, 0),
        (true, _) => (Trig::Cos(k), 1),
        (false, s) => (Trig::Sin(k), s),
    }
}

/// The product of two trig factors as a sum: `(trig, coefficient)` pairs.
fn trig_product(a: Trig, b: Trig) -> [(Trig, Q); 2] {
    let half = Q::new(1, 2);
    let none = (Trig::One, Q::ZERO);
    let pair = |cos: bool, k: Freq, c: Q| {
        let (t, s) = trig_of(cos, k);
        (t, c * Q::int(s as i128))
    };
    match (a, b) {
        (Trig::One, t) | (t, Trig::One) => [(t, Q::ONE), none],
        (Trig::Cos(x), Trig::Cos(y)) => [
            pair(true, add_freq(&x, &y, -1), half),
            pair(true, add_freq(&x, &y, 1), half),
        ],
        (Trig::Sin(x), Trig::Sin(y)) => [
            pair(true, add_freq(&x, &y, -1), half),
            pair(true, add_freq(&x, &y, 1), -half),
        ],
        (Trig::Sin(x), Trig::Cos(y)) => [
            pair(false, add_freq(&x, &y, 1), half),
            pair(false, add_freq(&x, &y, -1), half),
        ],
        (Trig::Cos(x), Trig::Sin(y)) => [
            pair(false, add_freq(&x, &y, 1), half),
            pair(false, add_freq(&x, &y, -1), -half),
        ],
    }
}

impl Monomial {
    /// `self * other`, with `sqrt(2)^2 = 2` and `sqrt(3)^2 = 3` reduced:
    /// the product and the integer that reduction gave.
    fn times(&self, other: &Monomial) -> (Monomial, i128) {
        let (a, b) = (&self.0, &other.0);
        let mut out = Vec::with_capacity(a.len() + b.len());
        let (mut i, mut j) = (0, 0);
        while i < a.len() || j < b.len() {
            if j == b.len() || (i < a.len() && a[i].0 < b[j].0) {
                out.push(a[i]);
                i += 1;
            } else if i == a.len() || b[j].0 < a[i].0 {
                out.push(b[j]);
                j += 1;
            } else {
                out.push((a[i].0, a[i].1 + b[j].1));
                i += 1;
                j += 1;
            }
        }
        let mut factor = 1i128;
        out.retain_mut(|(v, e)| {
            let base = match v {
                Var::Sqrt2 => 2,
                Var::Sqrt3 => 3,
                _ => return true,
            };
            while *e >= 2 {
                *e -= 2;
                factor *= base;
            }
            *e > 0
        });
        (Monomial(out), factor)
    }
    /// The exponent of `v`.
    pub fn exponent(&self, v: Var) -> u8 {
        self.0.iter().find(|(w, _)| *w == v).map_or(0, |(_, e)| *e)
    }
    /// `self` with the exponent of `v` lowered by one (it must be > 0).
    fn without_one(&self, v: Var) -> Monomial {
        Monomial(
            self.0
                .iter()
                .filter_map(|&(w, e)| match (w == v, e) {
                    (true, 1) => None,
                    (true, e) => Some((w, e - 1)),
                    (false, e) => Some((w, e)),
                })
                .collect(),
        )
    }
}

/// Numeric values of every variable, for [`Expr::eval`].
#[derive(Clone, Debug, Default)]
pub struct Values<'a> {
    /// Joint values (m or rad), one per joint.
    pub q: &'a [f64],
    /// Joint rates.
    pub qd: &'a [f64],
    /// Joint accelerations.
    pub qdd: &'a [f64],
    /// Parameter values, by index.
    pub params: &'a [f64],
    /// The constant angles (rad), at the angle indices after the joints'.
    pub angles: &'a [f64],
}

impl Expr {
    /// 0.
    pub fn zero() -> Expr {
        Expr::default()
    }
    /// The rational constant `c`.
    pub fn constant(c: Q) -> Expr {
        Expr::term(c, Trig::One, Monomial::default())
    }
    /// The integer `n`.
    pub fn int(n: i128) -> Expr {
        Expr::constant(Q::int(n))
    }
    /// The variable `v`.
    pub fn var(v: Var) -> Expr {
        Expr::term(Q::ONE, Trig::One, Monomial(vec![(v, 1)]))
    }
    /// `cos(k . theta)`.
    pub fn cos(k: Freq) -> Expr {
        let (t, s) = trig_of(true, k);
        Expr::term(Q::int(s as i128), t, Monomial::default())
    }
    /// `sin(k . theta)`.
    pub fn sin(k: Freq) -> Expr {
        let (t, s) = trig_of(false, k);
        Expr::term(Q::int(s as i128), t, Monomial::default())
    }
    /// `c * mono * trig`.
    pub fn term(c: Q, trig: Trig, mono: Monomial) -> Expr {
        let mut e = Expr::zero();
        e.add_term(Term { trig, mono }, c);
        e
    }
    fn add_term(&mut self, t: Term, c: Q) {
        if c.is_zero() {
            return;
        }
        match self.terms.entry(t) {
            std::collections::btree_map::Entry::Vacant(v) => {
                v.insert(c);
            }
            std::collections::btree_map::Entry::Occupied(mut o) => {
                let s = *o.get() + c;
                if s.is_zero() {
                    o.remove();
                } else {
                    *o.get_mut() = s;
                }
            }
        }
    }

    /// The terms and their coefficients, in canonical order.
    pub fn terms(&self) -> impl Iterator<Item = (&Term, &Q)> {
        self.terms.iter()
    }
    /// Number of terms (0 for the expression 0).
    #[allow(clippy::len_without_is_empty)]
    pub fn len(&self) -> usize {
        self.terms.len()
    }
    /// `true` for 0.
    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }
    /// The constant this is, if it has no variable part.
    pub fn as_constant(&self) -> Option<Q> {
        match self.terms.len() {
            0 => Some(Q::ZERO),
            1 => self
                .terms
                .iter()
                .next()
                .filter(|(t, _)| t.trig == Trig::One && t.mono.0.is_empty())
                .map(|(_, c)| *c),
            _ => None,
        }
    }
    /// `true` when a coefficient overflowed `i128` on the way here.
    pub fn overflowed(&self) -> bool {
        self.terms.values().any(Q::is_overflow)
    }

    /// `self + o`.
    pub fn add(&self, o: &Expr) -> Expr {
        let mut e = self.clone();
        for (t, c) in &o.terms {
            e.add_term(t.clone(), *c);
        }
        e
    }
    /// `self - o`.
    pub fn sub(&self, o: &Expr) -> Expr {
        let mut e = self.clone();
        for (t, c) in &o.terms {
            e.add_term(t.clone(), -*c);
        }
        e
    }
    /// `c * self`.
    pub fn scale(&self, c: Q) -> Expr {
        if c.is_zero() {
            return Expr::zero();
        }
        Expr {
            terms: self
                .terms
                .iter()
                .map(|(t, k)| (t.clone(), *k * c))
                .collect(),
        }
    }
    /// `-self`.
    pub fn neg(&self) -> Expr {
        self.scale(Q::int(-1))
    }
    /// `self * o`.
    pub fn mul(&self, o: &Expr) -> Expr {
        let mut e = Expr::zero();
        for (ta, ca) in &self.terms {
            for (tb, cb) in &o.terms {
                let (mono, f) = ta.mono.times(&tb.mono);
                let c = *ca * *cb * Q::int(f);
                for (trig, k) in trig_product(ta.trig, tb.trig) {
                    if !k.is_zero() {
                        e.add_term(
                            Term {
                                trig,
                                mono: mono.clone(),
                            },
                            c * k,
                        );
                    }
                }
            }
        }
        e
    }

    /// `d self / d q_j`: through the angles of a revolute joint `j` in the
    /// trig factors and through `Var::Q(j)` in the monomials.
    pub fn diff_q(&self, j: usize) -> Expr {
        let mut e = Expr::zero();
        let v = Var::Q(j as u8);
        for (t, c) in &self.terms {
            let kj = match t.trig {
                Trig::Cos(k) | Trig::Sin(k) => k[j],
                Trig::One => 0,
            };
            if kj != 0 {
                // d cos(k.theta) = -k_j sin(k.theta), d sin = k_j cos
                let (trig, s) = match t.trig {
                    Trig::Cos(k) => (Trig::Sin(k), -1),
                    Trig::Sin(k) => (Trig::Cos(k), 1),
                    Trig::One => (Trig::One, 0),
                };
                e.add_term(
                    Term {
                        trig,
                        mono: t.mono.clone(),
                    },
                    *c * Q::int((s * kj as i32) as i128),
                );
            }
            e.add_diff_mono(t, *c, v);
        }
        e
    }
    /// `d self / d v` for a polynomial variable `v` (a rate, an
    /// acceleration, a parameter).
    pub fn diff_var(&self, v: Var) -> Expr {
        let mut e = Expr::zero();
        for (t, c) in &self.terms {
            e.add_diff_mono(t, *c, v);
        }
        e
    }
    fn add_diff_mono(&mut self, t: &Term, c: Q, v: Var) {
        let p = t.mono.exponent(v);
        if p > 0 {
            self.add_term(
                Term {
                    trig: t.trig,
                    mono: t.mono.without_one(v),
                },
                c * Q::int(p as i128),
            );
        }
    }

    /// The value at `x` (angles of revolute joints in `x.q`).
    pub fn eval(&self, x: &Values<'_>) -> f64 {
        let var = |v: &Var| match *v {
            Var::Q(j) => x.q[j as usize],
            Var::Qd(j) => x.qd[j as usize],
            Var::Qdd(j) => x.qdd[j as usize],
            Var::SignQd(j) => {
                let v = x.qd[j as usize];
                if v > 0.0 {
                    1.0
                } else if v < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }
            Var::Param(i) => x.params[i as usize],
            Var::Sqrt2 => std::f64::consts::SQRT_2,
            Var::Sqrt3 => 3f64.sqrt(),
        };
        let angle = |k: &Freq| -> f64 {
            k.iter()
                .enumerate()
                .filter(|(_, k)| **k != 0)
                .map(|(j, k)| {
                    let v = if j < x.q.len() {
                        x.q[j]
                    } else {
                        x.angles.get(j - x.q.len()).copied().unwrap_or(f64::NAN)
                    };
                    *k as f64 * v
                })
                .sum()
        };
        self.terms
            .iter()
            .map(|(t, c)| {
                let m: f64 = t
                    .mono
                    .0
                    .iter()
                    .map(|(v, e)| var(v).powi(*e as i32))
                    .product();
                let g = match &t.trig {
                    Trig::One => 1.0,
                    Trig::Cos(k) => angle(k).cos(),
                    Trig::Sin(k) => angle(k).sin(),
                };
                c.to_f64() * m * g
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn k(pairs: &[(usize, i8)]) -> Freq {
        let mut f = [0; MAX_ANGLES];
        for &(j, v) in pairs {
            f[j] = v;
        }
        f
    }

    #[test]
    fn the_identities_hold_by_construction() {
        let (c2, s2) = (Expr::cos(k(&[(1, 1)])), Expr::sin(k(&[(1, 1)])));
        let (c3, s3) = (Expr::cos(k(&[(2, 1)])), Expr::sin(k(&[(2, 1)])));
        // sin^2 + cos^2 = 1
        assert_eq!(c2.mul(&c2).add(&s2.mul(&s2)), Expr::int(1));
        // c2 c3 - s2 s3 = cos(theta2 + theta3), s2 c3 + c2 s3 = sin(...)
        assert_eq!(
            c2.mul(&c3).sub(&s2.mul(&s3)),
            Expr::cos(k(&[(1, 1), (2, 1)]))
        );
        assert_eq!(
            s2.mul(&c3).add(&c2.mul(&s3)),
            Expr::sin(k(&[(1, 1), (2, 1)]))
        );
        // sin(-x) = -sin(x), cos(-x) = cos(x)
        assert_eq!(Expr::sin(k(&[(1, -1)])), s2.neg());
        assert_eq!(Expr::cos(k(&[(1, -1)])), c2);
        // sqrt(2)^2 = 2
        let r2 = Expr::var(Var::Sqrt2);
        assert_eq!(r2.mul(&r2), Expr::int(2));
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let c23 = Expr::cos(k(&[(1, 1), (2, 1)]));
        let b1 = Expr::var(Var::Q(0));
        let e = c23.mul(&b1).mul(&b1).add(&Expr::sin(k(&[(1, 2)])));
        let q = [0.3, -0.7, 1.1];
        for j in 0..3 {
            let d = e.diff_q(j);
            let h = 1e-6;
            let mut qp = q;
            let mut qm = q;
            qp[j] += h;
            qm[j] -= h;
            let at = |q: &[f64]| {
                e.eval(&Values {
                    q,
                    ..Values::default()
                })
            };
            let fd = (at(&qp) - at(&qm)) / (2.0 * h);
            let exact = d.eval(&Values {
                q: &q,
                ..Values::default()
            });
            assert!((fd - exact).abs() < 1e-8, "joint {j}: {fd} vs {exact}");
        }
    }
}
