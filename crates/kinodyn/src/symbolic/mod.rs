//! Exact closed forms of a D-H robot's kinematics, with no floating-point
//! noise: a small computer algebra core purpose-built for chains
//! ([`expr`]: sums of rational multiples of monomials times sines and
//! cosines of integer combinations of the joint angles, a canonical form in
//! which `sin^2 + cos^2 = 1` and the angle-sum identities hold by
//! construction), exact rationals ([`rational`]), the chain's transforms
//! from its D-H table ([`chain`]) and printing in the report's notation
//! ([`print`]).

pub mod chain;
pub mod code;
pub mod derive;
pub mod expr;
pub mod graph;
pub mod nea;
pub mod print;
pub mod rational;

pub use chain::{
    ConstAngles, DhStep, SymChain, SymSteps, SymTransform, Symbols, sym_chain, sym_steps,
};
pub use derive::{SymDynamics, TaskValue, dynamics, geometric_jacobian, task_space};
pub use expr::{Expr, Freq, MAX_ANGLES, MAX_MONOMIAL_VARS, Monomial, Sum, Term, Trig, Values, Var};
pub use print::{Names, length_unit_scale, text, text_scaled};
pub use rational::Q;
