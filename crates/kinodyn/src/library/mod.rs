//! Robots by name or file: the built-in models, each citing where its
//! parameters come from, and [`load_robot`], which takes a built-in's name,
//! a TOML model file or a URDF.
//!
//! The SCARA of the seed report is built in Rust (`scara.rs`); the classic
//! arms are model files in this directory (`puma560.toml`, `stanford.toml`,
//! `ur5.toml`, `panda.toml`, `planar2r.toml`), compiled in with
//! `include_str!` and parsed by [`crate::io::parse_model_str`] when built.
//! Each file's comments and `source` field cite the publication of every
//! parameter; `models/` holds byte-identical copies (a test checks them).

mod scara;

use crate::error::{Error, Result};
use crate::io::{UrdfOptions, read_model_file, read_urdf};
use crate::model::Model;
use std::path::Path;

/// What a robot argument names, by the rule [`load_robot_with`] follows:
/// a built-in's name first, then a file by its extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RobotSpec {
    /// A built-in model ([`BUILTINS`]).
    Builtin,
    /// A TOML model file (`.toml`); its validation errors
    /// ([`Error::InvalidModel`]) name the link and field, not the file.
    ModelFile,
    /// A URDF file (`.urdf`); its validation errors name the file too.
    Urdf,
    /// Anything else (an unknown name, or a file of another type).
    Other,
}

impl RobotSpec {
    /// The kind of `spec` (not checking that a file exists).
    pub fn of(spec: &str) -> Self {
        if BUILTINS.iter().any(|b| b.name == spec) {
            return RobotSpec::Builtin;
        }
        let ext = Path::new(spec)
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("toml") => RobotSpec::ModelFile,
            Some("urdf") => RobotSpec::Urdf,
            _ => RobotSpec::Other,
        }
    }
}

/// Options of [`load_robot_with`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LoadOptions {
    /// Options for `.urdf` files (base and tip links, package paths).
    pub urdf: UrdfOptions,
}

/// Resolves a robot given by name or path: a built-in model
/// ([`BUILTINS`]), a `.toml` model file or a `.urdf`
/// file (with default [`UrdfOptions`]). Warnings of a URDF import are dropped;
/// use [`load_robot_with`] to get them.
///
/// ```
/// let m = kinodyn::library::load_robot("scara").unwrap();
/// assert_eq!(m.dof(), 4);
/// ```
///
/// Errors: those of [`load_robot_with`].
pub fn load_robot(spec: &str) -> Result<Model> {
    load_robot_with(spec, &LoadOptions::default()).map(|(m, _)| m)
}

/// [`load_robot`] with options, returning the model and the warnings of a
/// URDF import (empty for the other kinds).
///
/// Errors: a file with an extension other than `.toml` or `.urdf`
/// ([`Error::Unsupported`]); anything else that is neither a built-in nor an
/// existing file ([`Error::InvalidArgument`], naming the built-ins and
/// suggesting the nearest); the errors of [`crate::io::read_model_file`] and
/// [`crate::io::read_urdf`].
pub fn load_robot_with(spec: &str, opts: &LoadOptions) -> Result<(Model, Vec<String>)> {
    let path = Path::new(spec);
    match RobotSpec::of(spec) {
        RobotSpec::Builtin => {
            if let Some(m) = builtin(spec) {
                return Ok((m, Vec::new()));
            }
        }
        RobotSpec::Urdf => {
            let imp = read_urdf(path, &opts.urdf)?;
            return Ok((imp.model, imp.warnings));
        }
        RobotSpec::ModelFile => return read_model_file(path).map(|m| (m, Vec::new())),
        RobotSpec::Other => {}
    }
    let names: Vec<&str> = BUILTINS.iter().map(|b| b.name).collect();
    if path.is_file() {
        return Err(Error::Unsupported(format!(
            "{spec}: unknown model file type (expected a .toml model file or a .urdf file; built-ins: {})",
            names.join(", ")
        )));
    }
    let hint = crate::units::nearest(spec, names.iter().copied())
        .map(|s| format!("; did you mean \"{s}\"?"))
        .unwrap_or_default();
    Err(Error::InvalidArgument(format!(
        "unknown robot \"{spec}\": not a built-in ({}) and no file of that name{hint}",
        names.join(", ")
    )))
}

/// A built-in model: its name, a one-line description, a short source and a
/// constructor.
pub struct Builtin {
    /// Name accepted by `--robot`.
    pub name: &'static str,
    /// One line for `kinodyn robots`.
    pub summary: &'static str,
    /// Where the parameters come from, in a few words (the model's `source`
    /// holds the full citation).
    pub source_short: &'static str,
    /// The model file this built-in is parsed from, if it is one (its text).
    pub toml: Option<&'static str>,
    /// Builds the model.
    pub build: fn() -> Model,
}

/// Parses a built-in model file. The files are fixed and every one is parsed
/// by the tests, so a failure is a bug in this crate.
fn from_toml(text: &str, file: &str) -> Model {
    match crate::io::parse_model_str(text, file) {
        Ok(m) => m,
        Err(e) => unreachable!("the built-in model file {file} is valid: {e}"),
    }
}

const PUMA560: &str = include_str!("puma560.toml");
const STANFORD: &str = include_str!("stanford.toml");
const UR5: &str = include_str!("ur5.toml");
const PANDA: &str = include_str!("panda.toml");
const PLANAR2R: &str = include_str!("planar2r.toml");

/// Every built-in model.
pub const BUILTINS: &[Builtin] = &[
    Builtin {
        name: "scara",
        summary: "rail-mounted SCARA arm of the seed report",
        source_short: "the report's Table I; kinodyn's masses",
        toml: None,
        build: scara::scara,
    },
    Builtin {
        name: "puma560",
        summary: "Unimation PUMA 560, with drives and friction",
        source_short: "Armstrong et al. 1986 via Corke's mdl_puma560",
        toml: Some(PUMA560),
        build: puma560,
    },
    Builtin {
        name: "stanford",
        summary: "Stanford (Scheinman) arm",
        source_short: "Paul 1981, Bejczy 1974 via Corke's mdl_stanford",
        toml: Some(STANFORD),
        build: stanford,
    },
    Builtin {
        name: "ur5",
        summary: "Universal Robots UR5 (CB3)",
        source_short: "Universal Robots' D-H page; cylinder inertias",
        toml: Some(UR5),
        build: ur5,
    },
    Builtin {
        name: "panda",
        summary: "Franka Emika Panda, to the flange",
        source_short: "Franka FCI docs; Gaz et al., RA-L 2019",
        toml: Some(PANDA),
        build: panda,
    },
    Builtin {
        name: "planar2r",
        summary: "planar 2R arm: uniform 1 m, 1 kg rods",
        source_short: "textbook example (Spong et al.), chosen",
        toml: Some(PLANAR2R),
        build: planar2r,
    },
];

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

/// The Unimation PUMA 560 (`puma560.toml`): standard D-H, Armstrong, Khatib &
/// Burdick's dynamics as tabulated by Corke, with motor inertias, gear ratios
/// and friction.
pub fn puma560() -> Model {
    from_toml(PUMA560, "puma560.toml")
}

/// The Stanford arm (`stanford.toml`), R-R-P-R-R-R, standard D-H, as in
/// Corke's `mdl_stanford`.
pub fn stanford() -> Model {
    from_toml(STANFORD, "stanford.toml")
}

/// The Universal Robots UR5 (`ur5.toml`), UR's published D-H, masses and
/// centres of mass, cylinder-approximation inertias.
pub fn ur5() -> Model {
    from_toml(UR5, "ur5.toml")
}

/// The Franka Emika Panda (`panda.toml`), modified D-H, flange as tool,
/// Gaz et al.'s identified inertial parameters.
pub fn panda() -> Model {
    from_toml(PANDA, "panda.toml")
}

/// The planar 2R teaching arm (`planar2r.toml`): two uniform 1 m, 1 kg rods,
/// gravity `-y` in the plane of motion.
pub fn planar2r() -> Model {
    from_toml(PLANAR2R, "planar2r.toml")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_builds() {
        for b in super::BUILTINS {
            let m = (b.build)();
            assert_eq!(m.name(), b.name);
        }
    }

    #[test]
    fn load_robot_resolves_builtins_and_explains_the_rest() {
        assert_eq!(load_robot("scara").unwrap(), scara());
        assert_eq!(load_robot("puma560").unwrap().dof(), 6);
        assert_eq!(
            load_robot("scar").unwrap_err().to_string(),
            "unknown robot \"scar\": not a built-in (scara, puma560, stanford, ur5, panda, planar2r) and no file of that name; did you mean \"scara\"?"
        );
        assert_eq!(
            load_robot("puma600").unwrap_err().to_string(),
            "unknown robot \"puma600\": not a built-in (scara, puma560, stanford, ur5, panda, planar2r) and no file of that name; did you mean \"puma560\"?"
        );
        assert_eq!(
            load_robot("kuka").unwrap_err().to_string(),
            "unknown robot \"kuka\": not a built-in (scara, puma560, stanford, ur5, panda, planar2r) and no file of that name"
        );
        let e = load_robot("/nonexistent/robots/arm.urdf").unwrap_err();
        assert!(matches!(e, Error::Io { .. }), "{e}");
        assert!(e.to_string().starts_with("/nonexistent/robots/arm.urdf: "));
        let e = load_robot("/nonexistent/dir/arm.toml").unwrap_err();
        assert!(matches!(e, Error::Io { .. }), "{e}");
        assert!(e.to_string().starts_with("/nonexistent/dir/arm.toml: "));
    }
}
