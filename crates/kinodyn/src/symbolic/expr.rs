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
use std::cmp::Ordering;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hash, Hasher};

/// Most angles an expression can hold: the joints' and the constant angles
/// (D-H offsets and twists that are not multiples of 15 degrees) after them.
pub const MAX_ANGLES: usize = 32;

/// Most distinct variables in one monomial. A product that would hold more
/// makes its coefficient the overflow state ([`Expr::overflowed`]).
pub const MAX_MONOMIAL_VARS: usize = 12;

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

impl Var {
    /// A number unique to the variable, for hashing.
    fn code(self) -> u64 {
        let (kind, i) = match self {
            Var::Param(i) => (0, i as u64),
            Var::Sqrt2 => (1, 0),
            Var::Sqrt3 => (2, 0),
            Var::Q(j) => (3, j as u64),
            Var::Qd(j) => (4, j as u64),
            Var::Qdd(j) => (5, j as u64),
            Var::SignQd(j) => (6, j as u64),
        };
        (kind << 16) | i
    }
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

/// A product of powers of variables, sorted by variable, exponents > 0,
/// held inline (no allocation per term).
#[derive(Clone, Copy, Debug)]
pub struct Monomial {
    len: u8,
    vars: [(Var, u8); MAX_MONOMIAL_VARS],
}

impl Default for Monomial {
    fn default() -> Self {
        Monomial {
            len: 0,
            vars: [(Var::Param(0), 0); MAX_MONOMIAL_VARS],
        }
    }
}

impl PartialEq for Monomial {
    fn eq(&self, o: &Self) -> bool {
        self.vars() == o.vars()
    }
}
impl Eq for Monomial {}
impl PartialOrd for Monomial {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Monomial {
    /// Lexicographic in the sorted `(variable, exponent)` list.
    fn cmp(&self, o: &Self) -> Ordering {
        self.vars().cmp(o.vars())
    }
}
impl Hash for Monomial {
    fn hash<H: Hasher>(&self, h: &mut H) {
        for &(v, e) in self.vars() {
            h.write_u64((v.code() << 8) | e as u64);
        }
    }
}

/// One term's variable part.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug)]
pub struct Term {
    /// The trigonometric factor.
    pub trig: Trig,
    /// The polynomial factor.
    pub mono: Monomial,
}

impl Hash for Term {
    fn hash<H: Hasher>(&self, h: &mut H) {
        let (tag, k) = match &self.trig {
            Trig::One => (0u64, None),
            Trig::Cos(k) => (1, Some(k)),
            Trig::Sin(k) => (2, Some(k)),
        };
        h.write_u64(tag);
        if let Some(k) = k {
            for w in k.chunks_exact(8) {
                let b: [u8; 8] = std::array::from_fn(|i| w[i] as u8);
                h.write_u64(u64::from_le_bytes(b));
            }
        }
        self.mono.hash(h);
    }
}

/// A multiply-rotate hash of the 64-bit words [`Term`] feeds it: the terms
/// are no adversary's input, so no keyed hash is needed.
#[derive(Default, Clone, Copy)]
struct TermHasher(u64);

impl Hasher for TermHasher {
    fn finish(&self) -> u64 {
        let h = self.0;
        (h ^ (h >> 31)).wrapping_mul(0x94d0_49bb_1331_11eb)
    }
    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.write_u64(*b as u64);
        }
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(23) ^ x).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }
}

/// A sum of terms with non-zero coefficients, in canonical form: sorted by
/// term, each term once.
#[derive(Clone, PartialEq, Eq, Debug, Default)]
pub struct Expr {
    terms: Vec<(Term, Q)>,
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

/// The product of two trig factors as a sum of at most two `(trig, sign)`
/// pairs, each to be multiplied by `1/2` when `halved`; sign 0: no term.
fn trig_product(a: Trig, b: Trig) -> (bool, [(Trig, i32); 2]) {
    let none = (Trig::One, 0);
    let pair = |cos: bool, k: Freq, s: i32| {
        let (t, t_sign) = trig_of(cos, k);
        (t, s * t_sign)
    };
    match (a, b) {
        (Trig::One, t) | (t, Trig::One) => (false, [(t, 1), none]),
        (Trig::Cos(x), Trig::Cos(y)) => (
            true,
            [
                pair(true, add_freq(&x, &y, -1), 1),
                pair(true, add_freq(&x, &y, 1), 1),
            ],
        ),
        (Trig::Sin(x), Trig::Sin(y)) => (
            true,
            [
                pair(true, add_freq(&x, &y, -1), 1),
                pair(true, add_freq(&x, &y, 1), -1),
            ],
        ),
        (Trig::Sin(x), Trig::Cos(y)) => (
            true,
            [
                pair(false, add_freq(&x, &y, 1), 1),
                pair(false, add_freq(&x, &y, -1), 1),
            ],
        ),
        (Trig::Cos(x), Trig::Sin(y)) => (
            true,
            [
                pair(false, add_freq(&x, &y, 1), 1),
                pair(false, add_freq(&x, &y, -1), -1),
            ],
        ),
    }
}

impl Monomial {
    /// The variable `v`.
    pub fn var(v: Var) -> Monomial {
        let mut m = Monomial::default();
        m.push(v, 1);
        m
    }
    /// The `(variable, exponent)` pairs, sorted by variable.
    pub fn vars(&self) -> &[(Var, u8)] {
        &self.vars[..self.len as usize]
    }
    /// `true` for the monomial 1.
    pub fn is_one(&self) -> bool {
        self.len == 0
    }
    /// Appends `v^e` (`v` after every variable held; there must be room).
    fn push(&mut self, v: Var, e: u8) {
        self.vars[self.len as usize] = (v, e);
        self.len += 1;
    }
    /// The variables `keep` holds and the others, each a monomial.
    pub fn split(&self, keep: impl Fn(Var) -> bool) -> (Monomial, Monomial) {
        let (mut a, mut b) = (Monomial::default(), Monomial::default());
        for &(v, e) in self.vars() {
            if keep(v) { a.push(v, e) } else { b.push(v, e) }
        }
        (a, b)
    }
    /// `self * other`, with `sqrt(2)^2 = 2` and `sqrt(3)^2 = 3` reduced:
    /// the product and the integer that reduction gave; `None` when the
    /// product holds more than [`MAX_MONOMIAL_VARS`] variables or an
    /// exponent passes 255.
    fn times(&self, other: &Monomial) -> Option<(Monomial, i128)> {
        let (a, b) = (self.vars(), other.vars());
        if b.is_empty() {
            return Some((*self, 1));
        }
        if a.is_empty() {
            return Some((*other, 1));
        }
        let mut out = Monomial::default();
        let mut factor = 1i128;
        let (mut i, mut j) = (0, 0);
        while i < a.len() || j < b.len() {
            let (v, e) = if j == b.len() || (i < a.len() && a[i].0 < b[j].0) {
                i += 1;
                a[i - 1]
            } else if i == a.len() || b[j].0 < a[i].0 {
                j += 1;
                b[j - 1]
            } else {
                i += 1;
                j += 1;
                (a[i - 1].0, a[i - 1].1.checked_add(b[j - 1].1)?)
            };
            let (v, e) = match v {
                Var::Sqrt2 | Var::Sqrt3 => {
                    let base: i128 = if v == Var::Sqrt2 { 2 } else { 3 };
                    factor = factor.checked_mul(base.checked_pow(e as u32 / 2)?)?;
                    (v, e % 2)
                }
                _ => (v, e),
            };
            if e > 0 {
                if out.len as usize == MAX_MONOMIAL_VARS {
                    return None;
                }
                out.push(v, e);
            }
        }
        Some((out, factor))
    }
    /// The exponent of `v`.
    pub fn exponent(&self, v: Var) -> u8 {
        self.vars()
            .iter()
            .find(|(w, _)| *w == v)
            .map_or(0, |(_, e)| *e)
    }
    /// `self` with the exponent of `v` lowered by one (it must be > 0).
    fn without_one(&self, v: Var) -> Monomial {
        let mut m = Monomial::default();
        for &(w, e) in self.vars() {
            match (w == v, e) {
                (true, 1) => {}
                (true, e) => m.push(w, e - 1),
                (false, e) => m.push(w, e),
            }
        }
        m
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

/// A sum being built: terms gathered in a hash map, sorted once by
/// [`Sum::finish`]. Products and sums of many expressions go through it.
#[derive(Clone, Debug, Default)]
pub struct Sum {
    terms: HashMap<Term, Q, BuildHasherDefault<TermHasher>>,
}

impl Sum {
    /// 0.
    pub fn new() -> Sum {
        Sum::default()
    }
    fn add_term(&mut self, t: Term, c: Q) {
        if c.is_zero() {
            return;
        }
        match self.terms.entry(t) {
            std::collections::hash_map::Entry::Vacant(v) => {
                v.insert(c);
            }
            std::collections::hash_map::Entry::Occupied(mut o) => {
                let s = *o.get() + c;
                if s.is_zero() {
                    o.remove();
                } else {
                    *o.get_mut() = s;
                }
            }
        }
    }
    /// `+= e`.
    pub fn add(&mut self, e: &Expr) {
        self.add_scaled(e, Q::ONE);
    }
    /// `+= c e`.
    pub fn add_scaled(&mut self, e: &Expr, c: Q) {
        self.terms.reserve(e.terms.len());
        for (t, k) in &e.terms {
            self.add_term(*t, *k * c);
        }
    }
    /// `+= a b`.
    pub fn add_product(&mut self, a: &Expr, b: &Expr) {
        self.add_product_scaled(a, b, Q::ONE);
    }
    /// `+= c a b`.
    pub fn add_product_scaled(&mut self, a: &Expr, b: &Expr, c: Q) {
        let half = Q::new(1, 2);
        for (ta, ca) in &a.terms {
            let ca = *ca * c;
            for (tb, cb) in &b.terms {
                let (mono, f) = match ta.mono.times(&tb.mono) {
                    Some(m) => m,
                    None => (ta.mono, 0),
                };
                let mut k = ca * *cb;
                if f == 0 {
                    k = Q::OVERFLOW;
                } else if f != 1 {
                    k = k * Q::int(f);
                }
                let (halved, pairs) = trig_product(ta.trig, tb.trig);
                if halved {
                    k = k * half;
                }
                for (trig, s) in pairs {
                    match s {
                        0 => {}
                        1 => self.add_term(Term { trig, mono }, k),
                        _ => self.add_term(Term { trig, mono }, -k),
                    }
                }
            }
        }
    }
    /// The canonical expression.
    pub fn finish(self) -> Expr {
        let mut terms: Vec<(Term, Q)> = self.terms.into_iter().collect();
        terms.sort_unstable_by_key(|t| t.0);
        Expr { terms }
    }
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
        Expr::term(Q::ONE, Trig::One, Monomial::var(v))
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
        if c.is_zero() {
            return Expr::zero();
        }
        Expr {
            terms: vec![(Term { trig, mono }, c)],
        }
    }
    /// The canonical sum of `terms`, which may repeat and be in any order.
    fn from_terms(mut terms: Vec<(Term, Q)>) -> Expr {
        terms.sort_unstable_by_key(|t| t.0);
        let mut out: Vec<(Term, Q)> = Vec::with_capacity(terms.len());
        for (t, c) in terms {
            match out.last_mut() {
                Some((last, k)) if *last == t => *k = *k + c,
                _ => out.push((t, c)),
            }
        }
        out.retain(|(_, c)| !c.is_zero());
        Expr { terms: out }
    }

    /// The terms and their coefficients, in canonical order.
    pub fn terms(&self) -> impl Iterator<Item = (&Term, &Q)> {
        self.terms.iter().map(|(t, c)| (t, c))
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
        match self.terms.as_slice() {
            [] => Some(Q::ZERO),
            [(t, c)] if t.trig == Trig::One && t.mono.is_one() => Some(*c),
            _ => None,
        }
    }
    /// `true` when a coefficient overflowed `i128` on the way here, or a
    /// product held more than [`MAX_MONOMIAL_VARS`] variables.
    pub fn overflowed(&self) -> bool {
        self.terms.iter().any(|(_, c)| c.is_overflow())
    }

    /// `self + s o` by merging the sorted term lists.
    fn merge(&self, o: &Expr, negate: bool) -> Expr {
        let (a, b) = (&self.terms, &o.terms);
        let mut out = Vec::with_capacity(a.len() + b.len());
        let (mut i, mut j) = (0, 0);
        let sign = |c: Q| if negate { -c } else { c };
        while i < a.len() && j < b.len() {
            match a[i].0.cmp(&b[j].0) {
                Ordering::Less => {
                    out.push(a[i]);
                    i += 1;
                }
                Ordering::Greater => {
                    out.push((b[j].0, sign(b[j].1)));
                    j += 1;
                }
                Ordering::Equal => {
                    let c = a[i].1 + sign(b[j].1);
                    if !c.is_zero() {
                        out.push((a[i].0, c));
                    }
                    i += 1;
                    j += 1;
                }
            }
        }
        out.extend_from_slice(&a[i..]);
        out.extend(b[j..].iter().map(|(t, c)| (*t, sign(*c))));
        Expr { terms: out }
    }
    /// `self + o`.
    pub fn add(&self, o: &Expr) -> Expr {
        self.merge(o, false)
    }
    /// `self - o`.
    pub fn sub(&self, o: &Expr) -> Expr {
        self.merge(o, true)
    }
    /// `c * self`.
    pub fn scale(&self, c: Q) -> Expr {
        if c.is_zero() {
            return Expr::zero();
        }
        Expr {
            terms: self.terms.iter().map(|(t, k)| (*t, *k * c)).collect(),
        }
    }
    /// `-self`.
    pub fn neg(&self) -> Expr {
        self.scale(Q::int(-1))
    }
    /// `self * o`.
    pub fn mul(&self, o: &Expr) -> Expr {
        let mut s = Sum::new();
        s.add_product(self, o);
        s.finish()
    }

    /// `d self / d q_j`: through the angles of a revolute joint `j` in the
    /// trig factors and through `Var::Q(j)` in the monomials.
    pub fn diff_q(&self, j: usize) -> Expr {
        let mut out = Vec::new();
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
                out.push((
                    Term { trig, mono: t.mono },
                    *c * Q::int((s * kj as i32) as i128),
                ));
            }
            diff_mono(&mut out, t, *c, v);
        }
        Expr::from_terms(out)
    }
    /// `d self / d v` for a polynomial variable `v` (a rate, an
    /// acceleration, a parameter).
    pub fn diff_var(&self, v: Var) -> Expr {
        let mut out = Vec::new();
        for (t, c) in &self.terms {
            diff_mono(&mut out, t, *c, v);
        }
        Expr::from_terms(out)
    }

    /// The value at `x` (angles of revolute joints in `x.q`).
    pub fn eval(&self, x: &Values<'_>) -> f64 {
        let var = |v: Var| match v {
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
        // every angle by index: the joints', then the constant ones
        let theta: [f64; MAX_ANGLES] = std::array::from_fn(|i| {
            if i < x.q.len() {
                x.q[i]
            } else {
                x.angles.get(i - x.q.len()).copied().unwrap_or(f64::NAN)
            }
        });
        let angle = |k: &Freq| -> f64 {
            k.iter()
                .zip(&theta)
                .filter(|(k, _)| **k != 0)
                .map(|(k, t)| *k as f64 * t)
                .sum()
        };
        // terms sharing a trig factor are adjacent (it sorts first)
        let mut last: Option<(&Trig, f64)> = None;
        let mut sum = 0.0;
        for (t, c) in &self.terms {
            let mut m = c.to_f64();
            for &(v, e) in t.mono.vars() {
                m *= var(v).powi(e as i32);
            }
            let g = match last {
                Some((trig, g)) if *trig == t.trig => g,
                _ => {
                    let g = match &t.trig {
                        Trig::One => 1.0,
                        Trig::Cos(k) => angle(k).cos(),
                        Trig::Sin(k) => angle(k).sin(),
                    };
                    last = Some((&t.trig, g));
                    g
                }
            };
            sum += m * g;
        }
        sum
    }
}

/// Pushes `d (c t) / d v` through `t`'s monomial.
fn diff_mono(out: &mut Vec<(Term, Q)>, t: &Term, c: Q, v: Var) {
    let p = t.mono.exponent(v);
    if p > 0 {
        out.push((
            Term {
                trig: t.trig,
                mono: t.mono.without_one(v),
            },
            c * Q::int(p as i128),
        ));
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
