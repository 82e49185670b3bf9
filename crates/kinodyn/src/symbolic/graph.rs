//! Straight-line code as an expression graph: every node a constant, an
//! input or one arithmetic operation on earlier nodes, each distinct node
//! made once (hash-consing: common subexpressions are shared by
//! construction) and folded where its operands allow (`0 x = 0`, `1 x = x`,
//! `x + 0 = x`, constants combined). A recursion such as Newton–Euler
//! traced through it becomes the customised, unrolled code of one robot:
//! the zeros and ones of its D-H table cost nothing (Khalil & Kleinfinger,
//! "Minimum operations and minimum parameters of the dynamic models of
//! tree structure robots", IEEE J. Robotics and Automation, 1987).

use super::expr::{Expr, Freq, Trig, Var};
use super::rational::Q;
use std::collections::HashMap;

/// A node of a [`Graph`], by index.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug, PartialOrd, Ord)]
pub struct Id(u32);

/// What a generated function reads.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug, PartialOrd, Ord)]
pub enum Input {
    /// `q[j]`.
    Q(u8),
    /// `qd[j]`.
    Qd(u8),
    /// `qdd[j]`.
    Qdd(u8),
    /// `p[i]`.
    Param(u16),
    /// `sin(q[j])`.
    SinQ(u8),
    /// `cos(q[j])`.
    CosQ(u8),
    /// `sign(qd[j])`, 0 at 0.
    SignQd(u8),
}

/// One node.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Node {
    /// A constant (its `f64` bits, so that nodes hash).
    Const(u64),
    /// An input.
    Input(Input),
    /// `a + b` (`a <= b`).
    Add(Id, Id),
    /// `a - b`.
    Sub(Id, Id),
    /// `a * b` (`a <= b`).
    Mul(Id, Id),
    /// `-a`.
    Neg(Id),
}

/// The graph: nodes in an order where operands come first.
#[derive(Clone, Debug, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    index: HashMap<Node, Id>,
    /// `(sin, cos)` of angle combinations made so far.
    trig: HashMap<Freq, (Id, Id)>,
    /// The exact value of each constant that is a rational: constants
    /// fold exactly, so a folded constant is the nearest `f64` to its value.
    exact: HashMap<Id, Q>,
}

/// A 3-vector of nodes.
pub type V3 = [Id; 3];

impl Graph {
    /// An empty graph.
    pub fn new() -> Graph {
        Graph::default()
    }
    /// The nodes, operands before their uses.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }
    /// Node `id`.
    pub fn node(&self, id: Id) -> Node {
        self.nodes[id.0 as usize]
    }
    fn intern(&mut self, n: Node) -> Id {
        if let Some(&id) = self.index.get(&n) {
            return id;
        }
        let id = Id(self.nodes.len() as u32);
        self.nodes.push(n);
        self.index.insert(n, id);
        id
    }
    /// The constant `x` (`-0.0` is 0).
    pub fn constant(&mut self, x: f64) -> Id {
        let x = if x == 0.0 { 0.0 } else { x };
        let id = self.intern(Node::Const(x.to_bits()));
        // the small integers the recursions use (signs, 2 w x v) are exact
        if [0.0, 1.0, -1.0, 2.0].contains(&x) {
            self.exact.insert(id, Q::int(x as i128));
        }
        id
    }
    /// The exact constant `q`.
    pub fn rational(&mut self, q: Q) -> Id {
        if q.is_overflow() {
            return self.constant(f64::NAN);
        }
        let id = self.constant(q.to_f64());
        self.exact.insert(id, q);
        id
    }
    /// `op` of two constants: exactly when both are exact rationals.
    fn fold(
        &mut self,
        a: Id,
        b: Id,
        exact: fn(Q, Q) -> Q,
        float: fn(f64, f64) -> f64,
    ) -> Option<Id> {
        let (x, y) = (self.as_const(a)?, self.as_const(b)?);
        if let (Some(&p), Some(&q)) = (self.exact.get(&a), self.exact.get(&b)) {
            let r = exact(p, q);
            if !r.is_overflow() {
                return Some(self.rational(r));
            }
        }
        Some(self.constant(float(x, y)))
    }
    /// The input `i`.
    pub fn input(&mut self, i: Input) -> Id {
        self.intern(Node::Input(i))
    }
    /// The constant `id` holds, if it is one.
    pub fn as_const(&self, id: Id) -> Option<f64> {
        match self.node(id) {
            Node::Const(b) => Some(f64::from_bits(b)),
            _ => None,
        }
    }
    /// `a + b`.
    pub fn add(&mut self, a: Id, b: Id) -> Id {
        if let Some(c) = self.fold(a, b, |p, q| p + q, |x, y| x + y) {
            return c;
        }
        match (self.as_const(a), self.as_const(b)) {
            (Some(0.0), _) => b,
            (_, Some(0.0)) => a,
            _ => match (self.node(a), self.node(b)) {
                // x + (-y) = x - y
                (_, Node::Neg(y)) => self.sub(a, y),
                (Node::Neg(x), _) => self.sub(b, x),
                _ => self.intern(Node::Add(a.min(b), a.max(b))),
            },
        }
    }
    /// `a - b`.
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        if a == b {
            return self.constant(0.0);
        }
        if let Some(c) = self.fold(a, b, |p, q| p - q, |x, y| x - y) {
            return c;
        }
        match (self.as_const(a), self.as_const(b)) {
            (Some(0.0), _) => self.neg(b),
            (_, Some(0.0)) => a,
            _ => match self.node(b) {
                Node::Neg(y) => self.add(a, y),
                _ => self.intern(Node::Sub(a, b)),
            },
        }
    }
    /// `-a`.
    pub fn neg(&mut self, a: Id) -> Id {
        if let Some(&q) = self.exact.get(&a) {
            return self.rational(-q);
        }
        match self.node(a) {
            Node::Const(b) => self.constant(-f64::from_bits(b)),
            Node::Neg(x) => x,
            Node::Sub(x, y) => self.intern(Node::Sub(y, x)),
            _ => self.intern(Node::Neg(a)),
        }
    }
    /// `a * b`.
    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        if let Some(c) = self.fold(a, b, |p, q| p * q, |x, y| x * y) {
            return c;
        }
        match (self.as_const(a), self.as_const(b)) {
            (Some(0.0), _) | (_, Some(0.0)) => self.constant(0.0),
            (Some(1.0), _) => b,
            (_, Some(1.0)) => a,
            (Some(-1.0), _) => self.neg(b),
            (_, Some(-1.0)) => self.neg(a),
            _ => match (self.node(a), self.node(b)) {
                // signs outside products, so that x y and (-x) y share
                (Node::Neg(x), Node::Neg(y)) => self.mul(x, y),
                (Node::Neg(x), _) => {
                    let p = self.mul(x, b);
                    self.neg(p)
                }
                (_, Node::Neg(y)) => {
                    let p = self.mul(a, y);
                    self.neg(p)
                }
                _ => self.intern(Node::Mul(a.min(b), a.max(b))),
            },
        }
    }
    /// The sum of `terms`.
    pub fn sum(&mut self, terms: &[Id]) -> Id {
        let mut s = self.constant(0.0);
        for &t in terms {
            s = self.add(s, t);
        }
        s
    }

    /// `a . b`.
    pub fn dot(&mut self, a: &V3, b: &V3) -> Id {
        let p: Vec<Id> = (0..3).map(|k| self.mul(a[k], b[k])).collect();
        self.sum(&p)
    }
    /// `a x b`.
    pub fn cross(&mut self, a: &V3, b: &V3) -> V3 {
        let mut out = [a[0]; 3];
        for (i, o) in out.iter_mut().enumerate() {
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            let x = self.mul(a[j], b[k]);
            let y = self.mul(a[k], b[j]);
            *o = self.sub(x, y);
        }
        out
    }
    /// `a + b`.
    pub fn add3(&mut self, a: &V3, b: &V3) -> V3 {
        [
            self.add(a[0], b[0]),
            self.add(a[1], b[1]),
            self.add(a[2], b[2]),
        ]
    }
    /// `r v` (`r` row-major), or `r^T v` when `transpose`.
    pub fn rotate(&mut self, r: &[V3; 3], v: &V3, transpose: bool) -> V3 {
        let mut out = [v[0]; 3];
        for (i, o) in out.iter_mut().enumerate() {
            let row: V3 = if transpose {
                [r[0][i], r[1][i], r[2][i]]
            } else {
                r[i]
            };
            *o = self.dot(&row, v);
        }
        out
    }

    /// `(sin, cos)` of `k . theta`: joint angles from the inputs, constant
    /// angles (`angles`, after the `joints`) as constants, sums by the
    /// angle-addition formulas from a shorter sum.
    fn sin_cos(&mut self, k: &Freq, joints: usize, angles: &[f64]) -> (Id, Id) {
        if let Some(&sc) = self.trig.get(k) {
            return sc;
        }
        let Some(i) = k.iter().position(|&c| c != 0) else {
            let (zero, one) = (self.constant(0.0), self.constant(1.0));
            return (zero, one);
        };
        let step = k[i].signum();
        let mut rest = *k;
        rest[i] -= step;
        let (s1, c1) = if i < joints {
            let (s, c) = (
                self.input(Input::SinQ(i as u8)),
                self.input(Input::CosQ(i as u8)),
            );
            if step > 0 { (s, c) } else { (self.neg(s), c) }
        } else {
            let a = angles.get(i - joints).copied().unwrap_or(f64::NAN) * step as f64;
            (self.constant(a.sin()), self.constant(a.cos()))
        };
        let (s0, c0) = self.sin_cos(&rest, joints, angles);
        // sin(x + y) = s0 c1 + c0 s1, cos(x + y) = c0 c1 - s0 s1
        let (a, b) = (self.mul(s0, c1), self.mul(c0, s1));
        let s = self.add(a, b);
        let (a, b) = (self.mul(c0, c1), self.mul(s0, s1));
        let c = self.sub(a, b);
        self.trig.insert(*k, (s, c));
        (s, c)
    }

    /// `e` as a node: each term's coefficient, variables and sine or cosine
    /// multiplied out, the terms summed (`angles`: the constant angles'
    /// values after the `joints`).
    pub fn from_expr(&mut self, e: &Expr, joints: usize, angles: &[f64]) -> Id {
        let mut terms = Vec::with_capacity(e.len());
        for (t, c) in e.terms() {
            let mut x = self.rational(*c);
            for &(v, p) in t.mono.vars() {
                let y = match v {
                    Var::Param(i) => self.input(Input::Param(i)),
                    Var::Sqrt2 => self.constant(std::f64::consts::SQRT_2),
                    Var::Sqrt3 => self.constant(3f64.sqrt()),
                    Var::Q(j) => self.input(Input::Q(j)),
                    Var::Qd(j) => self.input(Input::Qd(j)),
                    Var::Qdd(j) => self.input(Input::Qdd(j)),
                    Var::SignQd(j) => self.input(Input::SignQd(j)),
                };
                for _ in 0..p {
                    x = self.mul(x, y);
                }
            }
            match &t.trig {
                Trig::One => {}
                Trig::Cos(k) => {
                    let (_, c) = self.sin_cos(k, joints, angles);
                    x = self.mul(x, c);
                }
                Trig::Sin(k) => {
                    let (s, _) = self.sin_cos(k, joints, angles);
                    x = self.mul(x, s);
                }
            }
            terms.push(x);
        }
        self.sum(&terms)
    }

    /// The value of every node reachable from `outputs`, inputs from
    /// `input`; the outputs' values.
    pub fn eval(&self, outputs: &[Id], input: impl Fn(Input) -> f64) -> Vec<f64> {
        let mut v = vec![0.0; self.nodes.len()];
        for (i, n) in self.nodes.iter().enumerate() {
            let at = |id: Id| v[id.0 as usize];
            v[i] = match *n {
                Node::Const(b) => f64::from_bits(b),
                Node::Input(x) => input(x),
                Node::Add(a, b) => at(a) + at(b),
                Node::Sub(a, b) => at(a) - at(b),
                Node::Mul(a, b) => at(a) * at(b),
                Node::Neg(a) => -at(a),
            };
        }
        outputs.iter().map(|id| v[id.0 as usize]).collect()
    }

    /// Which nodes `outputs` need: the outputs and, transitively, their
    /// operands.
    fn needed(&self, outputs: &[Id]) -> Vec<bool> {
        let mut needed = vec![false; self.nodes.len()];
        for o in outputs {
            needed[o.index()] = true;
        }
        // operands come before their uses
        for i in (0..self.nodes.len()).rev() {
            if !needed[i] {
                continue;
            }
            match self.nodes[i] {
                Node::Add(a, b) | Node::Sub(a, b) | Node::Mul(a, b) => {
                    needed[a.index()] = true;
                    needed[b.index()] = true;
                }
                Node::Neg(a) => needed[a.index()] = true,
                Node::Const(_) | Node::Input(_) => {}
            }
        }
        needed
    }

    /// The operation nodes `outputs` need, in order (constants and inputs
    /// are not counted).
    pub fn live(&self, outputs: &[Id]) -> Vec<Id> {
        let needed = self.needed(outputs);
        (0..self.nodes.len())
            .filter(|&i| needed[i] && !matches!(self.nodes[i], Node::Const(_) | Node::Input(_)))
            .map(|i| Id(i as u32))
            .collect()
    }

    /// The inputs `outputs` read, sorted.
    pub fn inputs(&self, outputs: &[Id]) -> Vec<Input> {
        let needed = self.needed(outputs);
        let mut v: Vec<Input> = self
            .nodes
            .iter()
            .zip(&needed)
            .filter_map(|(n, &used)| match n {
                Node::Input(i) if used => Some(*i),
                _ => None,
            })
            .collect();
        v.sort();
        v
    }
}

impl Id {
    /// The node's index.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}
