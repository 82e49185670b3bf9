//! Input and output at the edges: the TOML model format ([`model_file`]),
//! command-line values with units ([`values`]) and [`load_robot`], which
//! resolves a `--robot` argument. These produce models or errors; they never
//! call algorithms.

pub mod model_file;
pub mod values;

pub use model_file::{model_to_toml, parse_model_str, read_model_file, write_model_file};
pub use values::{
    JointQuantity, joint_dimension, parse_joint_values, parse_joint_vector, parse_pose,
    parse_task_target, parse_vec3,
};

use crate::error::{Error, Result};
use crate::model::Model;
use crate::model::library::{BUILTINS, builtin};
use std::path::Path;

/// Resolves a robot given by name or path: a built-in model
/// ([`crate::model::library::BUILTINS`]) or a `.toml` model file.
///
/// ```
/// let m = kinodyn::io::load_robot("scara").unwrap();
/// assert_eq!(m.dof(), 4);
/// ```
///
/// Errors: `.urdf` files ([`Error::Unsupported`], not available yet); a file
/// with another extension ([`Error::Unsupported`]); anything else that is
/// neither a built-in nor an existing file ([`Error::InvalidArgument`], naming
/// the built-ins and suggesting the nearest); the errors of [`read_model_file`].
pub fn load_robot(spec: &str) -> Result<Model> {
    if let Some(m) = builtin(spec) {
        return Ok(m);
    }
    let path = Path::new(spec);
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("urdf") => {
            return Err(Error::Unsupported(format!(
                "URDF import is not available yet ({spec}); write the robot as a TOML model file (docs/model-format.md)"
            )));
        }
        Some("toml") => return read_model_file(path),
        _ => {}
    }
    let names: Vec<&str> = BUILTINS.iter().map(|b| b.name).collect();
    if path.is_file() {
        return Err(Error::Unsupported(format!(
            "{spec}: unknown model file type (expected a .toml model file; built-ins: {})",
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn load_robot_resolves_builtins_and_explains_the_rest() {
        assert_eq!(load_robot("scara").unwrap(), crate::model::library::scara());
        assert_eq!(
            load_robot("scar").unwrap_err().to_string(),
            "unknown robot \"scar\": not a built-in (scara) and no file of that name; did you mean \"scara\"?"
        );
        assert_eq!(
            load_robot("puma560").unwrap_err().to_string(),
            "unknown robot \"puma560\": not a built-in (scara) and no file of that name"
        );
        let e = load_robot("robots/arm.urdf").unwrap_err();
        assert!(matches!(e, Error::Unsupported(_)));
        assert!(
            e.to_string()
                .starts_with("URDF import is not available yet")
        );
        let e = load_robot("/nonexistent/dir/arm.toml").unwrap_err();
        assert!(matches!(e, Error::Io { .. }), "{e}");
        assert!(e.to_string().starts_with("/nonexistent/dir/arm.toml: "));
    }
}
