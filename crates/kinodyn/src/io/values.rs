//! Parsers for values given on a command line: joint vectors, task-space
//! targets, poses and 3-vectors, each value with optional units.

use crate::error::{Error, Result};
use crate::math::{DVec, Vec3};
use crate::model::{JointKind, Model};
use crate::spatial::{Quaternion, Rpy, Se3};
use crate::units::{self, Dimension};

/// Splits `"a, b ,c"` into trimmed items; optional surrounding `[...]` or `(...)`.
fn items(input: &str) -> Vec<&str> {
    let t = input.trim();
    let t = t
        .strip_prefix('[')
        .and_then(|s| s.strip_suffix(']'))
        .or_else(|| t.strip_prefix('(').and_then(|s| s.strip_suffix(')')))
        .unwrap_or(t);
    if t.trim().is_empty() {
        return Vec::new();
    }
    t.split(',').map(str::trim).collect()
}

/// The message of a quantity error, without the `cannot read` wrapper.
fn quantity_msg(e: Error) -> String {
    match e {
        Error::Quantity { msg, .. } => msg,
        other => other.to_string(),
    }
}

/// Parses `text` as `dim`; an error becomes `Error::Quantity` on the whole
/// `input` with `what: ` in front of the reason.
fn value(text: &str, dim: Dimension, input: &str, what: &str) -> Result<f64> {
    units::parse(text, dim).map_err(|e| Error::Quantity {
        input: input.to_string(),
        msg: format!("{what}: {}", quantity_msg(e)),
    })
}

/// The dimension of a one-coordinate joint's variable: a length for a
/// prismatic joint, an angle for a revolute or helical one (see
/// [`coordinate_dimension`] for every coordinate).
pub fn joint_dimension(kind: JointKind) -> Dimension {
    coordinate_dimension(kind, 0)
}

/// The dimension of configuration coordinate `k` of a joint: a length, an
/// angle, or a pure number (quaternion and `cos`, `sin` components).
pub fn coordinate_dimension(kind: JointKind, k: usize) -> Dimension {
    match kind.coordinate_unit(k) {
        "m" => Dimension::Length,
        "rad" => Dimension::Angle,
        _ => Dimension::Dimensionless,
    }
}

/// Which joint-space quantity a list of values is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointQuantity {
    /// Positions: m or rad.
    Position,
    /// Velocities: m/s or rad/s.
    Velocity,
    /// Accelerations: m/s^2 or rad/s^2.
    Acceleration,
    /// Forces or torques: N or N m.
    Effort,
}

impl JointQuantity {
    /// The dimension of this quantity for a one-coordinate joint of `kind`.
    pub fn dimension(self, kind: JointKind) -> Dimension {
        self.coordinate_dimension(kind, 0)
    }

    /// The dimension of this quantity's coordinate `k` for a joint of
    /// `kind` (a configuration coordinate for positions, a velocity
    /// coordinate otherwise).
    pub fn coordinate_dimension(self, kind: JointKind, k: usize) -> Dimension {
        if self == JointQuantity::Position {
            return coordinate_dimension(kind, k);
        }
        let angular = kind.velocity_unit(k) == "rad/s";
        match (self, angular) {
            (JointQuantity::Velocity, true) => Dimension::AngularVelocity,
            (JointQuantity::Velocity, false) => Dimension::LinearVelocity,
            (JointQuantity::Acceleration, true) => Dimension::AngularAcceleration,
            (JointQuantity::Acceleration, false) => Dimension::Acceleration,
            (_, true) => Dimension::Torque,
            (_, false) => Dimension::Force,
        }
    }

    /// The size of a vector of this quantity: `nq` for positions, else `nv`.
    fn len(self, model: &Model) -> usize {
        if self == JointQuantity::Position {
            model.nq()
        } else {
            model.nv()
        }
    }
}

/// Parses one value per joint of the given quantity (e.g. velocities
/// `"0.5m/s,90deg/s,0,0"`, accelerations `"1m/s^2,2rad/s^2,0,0"`, efforts
/// `"10N,2Nm,0,0"`); bare numbers are SI. Errors as [`parse_joint_vector`].
pub fn parse_joint_values(input: &str, model: &Model, quantity: JointQuantity) -> Result<DVec> {
    joint_values(input, model, quantity, false)
}

/// One value of `quantity` per joint; `inf`/`infinity`/`none` read as
/// `f64::INFINITY` (no limit) when `allow_unlimited`.
fn joint_values(
    input: &str,
    model: &Model,
    quantity: JointQuantity,
    allow_unlimited: bool,
) -> Result<DVec> {
    let parts = items(input);
    if quantity == JointQuantity::Position {
        model.check_len(parts.len())?;
    } else {
        model.check_v_len(parts.len())?;
    }
    debug_assert_eq!(parts.len(), quantity.len(model));
    // (joint number, joint, coordinate) of each value
    let mut slots = Vec::with_capacity(parts.len());
    for (i, joint) in model.joints().iter().enumerate() {
        if joint.mimic.is_some() {
            continue;
        }
        let n = if quantity == JointQuantity::Position {
            joint.kind.nq()
        } else {
            joint.kind.nv()
        };
        slots.extend((0..n).map(|k| (i, joint, k)));
    }
    let mut v = DVec::zeros(parts.len());
    for (x, (text, (i, joint, k))) in parts.iter().zip(slots).enumerate() {
        let unlimited = matches!(
            text.to_ascii_lowercase().as_str(),
            "inf" | "infinity" | "none"
        );
        let names = if quantity == JointQuantity::Position {
            joint.kind.coordinate_names()
        } else {
            joint.kind.velocity_names()
        };
        let what = if names.is_empty() {
            format!("joint {} ({})", i + 1, joint.name)
        } else {
            format!("joint {} ({}.{})", i + 1, joint.name, names[k])
        };
        v[x] = if allow_unlimited && unlimited {
            f64::INFINITY
        } else {
            value(
                text,
                quantity.coordinate_dimension(joint.kind, k),
                input,
                &what,
            )?
        };
    }
    Ok(v)
}

/// Parses a joint vector: comma-separated values, one per joint, each a
/// length (prismatic) or an angle (revolute); bare numbers are SI.
///
/// ```
/// let m = kinodyn::library::scara();
/// let q = kinodyn::io::parse_joint_vector("800mm,0,90deg,100mm", &m).unwrap();
/// assert_eq!(q.as_slice(), &[0.8, 0.0, std::f64::consts::FRAC_PI_2, 0.1]);
/// ```
///
/// Errors: [`Error::JointCount`] for the wrong number of values; an
/// [`Error::Quantity`] naming the joint for a bad value
/// (`joint 3 (theta3): "800 mm" is a length, but an angle is expected`).
pub fn parse_joint_vector(input: &str, model: &Model) -> Result<DVec> {
    parse_joint_values(input, model, JointQuantity::Position)
}

/// Parses joint rates: one value per joint, the `order`-th time derivative
/// of the joint variable: 1 a speed (`m/s`, `mm/s` for a prismatic joint;
/// `rad/s`, `deg/s`, `rpm` for a revolute one), 2 an acceleration (`m/s^2`,
/// `mm/s^2`, `g0`; `rad/s^2`, `deg/s^2`). Bare numbers are SI. `inf` means
/// unlimited where the caller allows it.
///
/// ```
/// let m = kinodyn::library::scara();
/// let v = kinodyn::io::parse_joint_rates("1m/s,180deg/s,180deg/s,500mm/s", &m, 1).unwrap();
/// assert_eq!(v.as_slice(), &[1.0, std::f64::consts::PI, std::f64::consts::PI, 0.5]);
/// ```
///
/// Errors: [`Error::JointCount`]; an [`Error::Quantity`] naming the joint;
/// [`Error::InvalidArgument`] for an `order` other than 1 or 2.
pub fn parse_joint_rates(input: &str, model: &Model, order: u8) -> Result<DVec> {
    let quantity = match order {
        1 => JointQuantity::Velocity,
        2 => JointQuantity::Acceleration,
        _ => {
            return Err(Error::InvalidArgument(format!(
                "joint rates of order {order} are not supported (1: speed, 2: acceleration)"
            )));
        }
    };
    joint_values(input, model, quantity, true)
}

/// Parses a task-space target `"x=400mm,y=-157.7mm,z=1050mm,phi=90deg"` into
/// a vector in the model's task-space order (angles for angle coordinates,
/// lengths for the others). Every coordinate must be given exactly once.
///
/// Errors: the model declares no task space ([`Error::Unsupported`]); an item
/// without `=`, an unknown name (the nearest valid name is suggested), a
/// duplicate, missing names (listed) ([`Error::InvalidArgument`]); a bad value
/// ([`Error::Quantity`] naming the coordinate).
pub fn parse_task_target(input: &str, model: &Model) -> Result<DVec> {
    let Some(task) = model.task_space() else {
        return Err(Error::Unsupported(format!(
            "model \"{}\" declares no task space; give a pose (x,y,z,roll,pitch,yaw) instead",
            model.name()
        )));
    };
    let names: Vec<&str> = task.coords.iter().map(|e| e.name.as_str()).collect();
    let mut out: Vec<Option<f64>> = vec![None; task.len()];
    for item in items(input) {
        let Some((name, text)) = item.split_once('=') else {
            return Err(Error::InvalidArgument(format!(
                "task target item \"{item}\" is not name=value (coordinates: {})",
                names.join(", ")
            )));
        };
        let name = name.trim();
        if name.is_empty() {
            return Err(Error::InvalidArgument(format!(
                "task target item \"{item}\" has no name before `=` (coordinates: {})",
                names.join(", ")
            )));
        }
        let Some(k) = task.index_of(name) else {
            let hint = units::nearest(name, names.iter().copied())
                .map(|s| format!("; did you mean \"{s}\"?"))
                .unwrap_or_default();
            return Err(Error::InvalidArgument(format!(
                "unknown task coordinate \"{name}\"{hint} (coordinates of \"{}\": {})",
                model.name(),
                names.join(", ")
            )));
        };
        if out[k].is_some() {
            return Err(Error::InvalidArgument(format!(
                "task coordinate \"{name}\" is given twice"
            )));
        }
        let dim = if task.is_angle(k) {
            Dimension::Angle
        } else {
            Dimension::Length
        };
        out[k] = Some(value(text, dim, input, name)?);
    }
    let missing: Vec<&str> = names
        .iter()
        .zip(&out)
        .filter(|(_, v)| v.is_none())
        .map(|(n, _)| *n)
        .collect();
    if !missing.is_empty() {
        return Err(Error::InvalidArgument(format!(
            "task target is missing {} (give all of {})",
            missing.join(", "),
            names.join(", ")
        )));
    }
    Ok(DVec::from_iterator(
        out.len(),
        out.into_iter().map(|v| v.unwrap_or(0.0)),
    ))
}

/// Parses a pose: 6 values `x,y,z,roll,pitch,yaw` (lengths, then angles;
/// `R = Rz(yaw) Ry(pitch) Rx(roll)`, see [`Rpy`]) or 7 values
/// `x,y,z,qw,qx,qy,qz` (a quaternion, normalised; the zero quaternion is an error).
///
/// ```
/// let t = kinodyn::io::parse_pose("400mm,0,1m,0,0,90deg").unwrap();
/// assert_eq!(t.translation, kinodyn::math::Vec3::new(0.4, 0.0, 1.0));
/// ```
pub fn parse_pose(input: &str) -> Result<Se3> {
    let parts = items(input);
    if parts.len() != 6 && parts.len() != 7 {
        return Err(Error::InvalidArgument(format!(
            "a pose needs 6 values (x,y,z,roll,pitch,yaw) or 7 (x,y,z,qw,qx,qy,qz), got {}",
            parts.len()
        )));
    }
    let mut p = Vec3::zeros();
    for (k, name) in ["x", "y", "z"].iter().enumerate() {
        p[k] = value(parts[k], Dimension::Length, input, name)?;
    }
    let rotation = if parts.len() == 6 {
        let mut a = [0.0; 3];
        for (k, name) in ["roll", "pitch", "yaw"].iter().enumerate() {
            a[k] = value(parts[3 + k], Dimension::Angle, input, name)?;
        }
        Rpy {
            roll: a[0],
            pitch: a[1],
            yaw: a[2],
        }
        .to_rotation()
    } else {
        let mut c = [0.0; 4];
        for (k, name) in ["qw", "qx", "qy", "qz"].iter().enumerate() {
            c[k] = value(parts[3 + k], Dimension::Dimensionless, input, name)?;
        }
        let n = c.iter().map(|x| x * x).sum::<f64>().sqrt();
        if !(n > 1e-12 && n.is_finite()) {
            return Err(Error::InvalidArgument(format!(
                "the quaternion ({}, {}, {}, {}) has zero length; it cannot describe a rotation",
                c[0], c[1], c[2], c[3]
            )));
        }
        Quaternion {
            w: c[0] / n,
            x: c[1] / n,
            y: c[2] / n,
            z: c[3] / n,
        }
        .to_rotation()
    };
    Ok(Se3::new(rotation, p))
}

/// Parses three comma-separated values of dimension `dim` (`"0,9.81,0"`,
/// `"0, 0, -1 g0"`).
pub fn parse_vec3(input: &str, dim: Dimension) -> Result<Vec3> {
    let parts = items(input);
    if parts.len() != 3 {
        return Err(Error::InvalidArgument(format!(
            "expected 3 comma-separated values ({}), got {} in \"{input}\"",
            dim.name(),
            parts.len()
        )));
    }
    let mut v = Vec3::zeros();
    for (k, name) in ["x", "y", "z"].iter().enumerate() {
        v[k] = value(parts[k], dim, input, name)?;
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::library::scara;
    use std::f64::consts::FRAC_PI_2;

    fn err(r: Result<impl std::fmt::Debug>) -> String {
        r.unwrap_err().to_string()
    }

    #[test]
    fn joint_vectors() {
        let m = scara();
        let q = parse_joint_vector("800mm,0,90deg,100mm", &m).unwrap();
        assert_eq!(q.as_slice(), &[0.8, 0.0, FRAC_PI_2, 0.1]);
        let q = parse_joint_vector(" [0.8, 0.1 rad , 90 °, 0.1] ", &m).unwrap();
        assert_eq!(q.as_slice(), &[0.8, 0.1, FRAC_PI_2, 0.1]);
        assert_eq!(
            err(parse_joint_vector("0,0,0", &m)),
            "expected 4 joint values (b1, theta2, theta3, b4), got 3"
        );
        assert!(matches!(
            parse_joint_vector("", &m),
            Err(Error::JointCount { got: 0, .. })
        ));
        assert_eq!(
            err(parse_joint_vector("0,0,800 mm,0", &m)),
            "cannot read `0,0,800 mm,0`: joint 3 (theta3): \"800 mm\" is a length, but an angle is expected"
        );
        assert!(
            err(parse_joint_vector("0,x,0,0", &m))
                .contains("joint 2 (theta2): \"x\" is not a number")
        );
        assert!(
            err(parse_joint_vector("0,0,0,1 mmm", &m))
                .contains("joint 4 (b4): unknown unit \"mmm\"")
        );
    }

    #[test]
    fn task_targets() {
        let m = scara();
        let t = parse_task_target("x=400mm,y=-157.7mm,z=1050mm,phi=90deg", &m).unwrap();
        assert_eq!(t.as_slice(), &[FRAC_PI_2, 0.4, -0.1577, 1.05]);
        assert_eq!(
            err(parse_task_target("x=0,y=0,z=0,ph=0", &m)),
            "unknown task coordinate \"ph\"; did you mean \"phi\"? (coordinates of \"scara\": phi, x, y, z)"
        );
        assert_eq!(
            err(parse_task_target("x=0,y=0", &m)),
            "task target is missing phi, z (give all of phi, x, y, z)"
        );
        assert_eq!(
            err(parse_task_target("x=0,x=1,y=0,z=0,phi=0", &m)),
            "task coordinate \"x\" is given twice"
        );
        assert!(err(parse_task_target("x0", &m)).contains("\"x0\" is not name=value"));
        assert!(
            err(parse_task_target("x=1 deg,y=0,z=0,phi=0", &m))
                .ends_with("x: \"1 deg\" is an angle, but a length is expected")
        );
        let mut parts = m.parts().clone();
        parts.task = None;
        let bare = Model::from_parts(parts).unwrap();
        assert_eq!(
            err(parse_task_target("x=0", &bare)),
            "model \"scara\" declares no task space; give a pose (x,y,z,roll,pitch,yaw) instead"
        );
    }

    #[test]
    fn poses() {
        let t = parse_pose("400mm,0,1m,0,0,90deg").unwrap();
        assert_eq!(t.translation, Vec3::new(0.4, 0.0, 1.0));
        assert_eq!(
            t.rotation,
            Rpy {
                roll: 0.0,
                pitch: 0.0,
                yaw: FRAC_PI_2
            }
            .to_rotation()
        );
        let q = parse_pose("0,0,0,2,0,0,2").unwrap();
        let half = std::f64::consts::FRAC_1_SQRT_2;
        let want = Quaternion {
            w: half,
            x: 0.0,
            y: 0.0,
            z: half,
        }
        .to_rotation();
        assert!((q.rotation - want).abs().max() < 1e-15);
        assert_eq!(
            err(parse_pose("0,0,0,0,0,0,0")),
            "the quaternion (0, 0, 0, 0) has zero length; it cannot describe a rotation"
        );
        assert_eq!(
            err(parse_pose("1,2,3")),
            "a pose needs 6 values (x,y,z,roll,pitch,yaw) or 7 (x,y,z,qw,qx,qy,qz), got 3"
        );
        assert!(
            err(parse_pose("0,0,0,1 mm,0,0"))
                .contains("roll: \"1 mm\" is a length, but an angle is expected")
        );
        assert!(
            err(parse_pose("0,0,0,1 deg,0,0,0"))
                .contains("qw: \"1 deg\" is an angle, but a plain number")
        );
    }

    #[test]
    fn vec3() {
        assert_eq!(
            parse_vec3("0,9.81,0", Dimension::Acceleration).unwrap(),
            Vec3::new(0.0, 9.81, 0.0)
        );
        assert_eq!(
            parse_vec3("0, 0, -1 g0", Dimension::Acceleration).unwrap(),
            Vec3::new(0.0, 0.0, -9.80665)
        );
        assert_eq!(
            err(parse_vec3("1,2", Dimension::Length)),
            "expected 3 comma-separated values (a length), got 2 in \"1,2\""
        );
        assert!(err(parse_vec3("1,2,3 kg", Dimension::Length)).contains("z: \"3 kg\" is a mass"));
    }
}
