//! Built-in robot models, each citing where its parameters come from.

mod scara;

use super::Model;

/// A built-in model: its name, a one-line description and a constructor.
pub struct Builtin {
    /// Name accepted by `--robot`.
    pub name: &'static str,
    /// One line for `kinodyn robots`.
    pub summary: &'static str,
    /// Builds the model.
    pub build: fn() -> Model,
}

/// Every built-in model.
pub const BUILTINS: &[Builtin] = &[Builtin {
    name: "scara",
    summary: "rail-mounted SCARA (P-R-R-P) of the seed report, standard D-H",
    build: scara::scara,
}];

/// The built-in model called `name`, if there is one.
pub fn builtin(name: &str) -> Option<Model> {
    BUILTINS
        .iter()
        .find(|b| b.name == name)
        .map(|b| (b.build)())
}

/// The built-in SCARA of `shared/case-study/SCARA.md`.
pub fn scara() -> Model {
    scara::scara()
}
