//! Exact closed forms of a D-H robot's kinematics and dynamics, with no
//! floating-point noise: a small computer algebra core purpose-built for
//! chains ([`Expr`]: sums of rational multiples of monomials times sines
//! and cosines of integer combinations of the joint angles, a canonical form
//! in which `sin^2 + cos^2 = 1` and the angle-sum identities hold by
//! construction), exact rationals ([`Q`]), the chain's transforms from its
//! D-H table ([`sym_chain`]), printing in the report's notation ([`text`])
//! and code generation ([`code`]).
//!
//! The algebra's representation (monomials, trigonometric factors, the
//! expression graph of the generated code) is internal; `graph` and `nea`
//! are reachable only for the integration test that checks the traced code
//! against the numeric algorithms, and are not part of the API.

mod chain;
pub mod code;
mod derive;
mod expr;
#[doc(hidden)]
pub mod graph;
#[doc(hidden)]
pub mod nea;
mod print;
mod rational;

#[doc(hidden)]
pub use chain::sym_steps;
pub use chain::{SymChain, Symbols, sym_chain};
pub use derive::{SymDynamics, TaskValue, dynamics, geometric_jacobian, task_space};
pub use expr::{Expr, MAX_ANGLES, MAX_MONOMIAL_VARS, Sum, Term, Values, Var};
pub use print::{Names, length_unit_scale, text, text_scaled};
pub use rational::Q;
