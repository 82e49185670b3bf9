//! Denavit–Hartenberg tables in the standard (distal) and modified
//! (proximal) conventions, and their conversion to a [`Model`].
//!
//! - Standard (Denavit–Hartenberg 1955; Spong, Hutchinson & Vidyasagar,
//!   *Robot Modeling and Control* 2e, sec. 3.2; Angeles, *Fundamentals of
//!   Robotic Mechanical Systems* 4e, sec. 4.2 (who writes `b` for `d`); Corke,
//!   *Robotics, Vision and Control* 3e, sec. 7.5):
//!   `T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)`; frame {i} sits at the
//!   distal end of link i.
//! - Modified (Craig, *Introduction to Robotics* 3e, sec. 3.4):
//!   `T_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)`; row i holds
//!   `alpha_{i-1}, a_{i-1}, theta_i, d_i` and frame {i} sits on joint i.
//!
//! The joint variable of a revolute row is `theta = sign * q + theta_row`, of a
//! prismatic row `d = sign * q + d_row`: the row's value in the variable's
//! column is the joint's constant offset.

use super::{Drive, Frame, Inertial, Joint, JointKind, Limits, Link, Model, ModelParts, TaskSpace};
use crate::error::{Error, Result};
use crate::math::Vec3;
use crate::spatial::Se3;

/// Which D-H convention a table is written in. Always stated, never implied.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DhConvention {
    /// Distal: `Rz(theta) Tz(d) Tx(a) Rx(alpha)`.
    Standard,
    /// Proximal (Craig): `Rx(alpha) Tx(a) Rz(theta) Tz(d)`.
    Modified,
}

impl DhConvention {
    /// `"standard"` or `"modified"`.
    pub fn as_str(self) -> &'static str {
        match self {
            DhConvention::Standard => "standard",
            DhConvention::Modified => "modified",
        }
    }
}

/// One row of a D-H table with the joint and link it describes.
#[derive(Clone, Debug, PartialEq)]
pub struct DhRow {
    /// Joint name (the user's variable, e.g. `b1`, `theta2`).
    pub joint_name: String,
    /// Link name.
    pub link_name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Link length, m.
    pub a: f64,
    /// Link twist, rad.
    pub alpha: f64,
    /// Link offset, m (the constant offset when prismatic).
    pub d: f64,
    /// Joint angle, rad (the constant offset when revolute).
    pub theta: f64,
    /// The user's variable is the negative of the D-H variable.
    pub flip: bool,
    /// Limits on the user's variable.
    pub limits: Limits,
    /// Mass properties in the link's D-H frame {i}.
    pub inertial: Option<Inertial>,
    /// Rotor inertia, gear and friction of the joint.
    pub drive: Drive,
    /// Shapes in the link's D-H frame {i}; empty for the defaults.
    pub visuals: Vec<crate::geometry::Visual>,
}

/// A D-H table: convention and rows.
#[derive(Clone, Debug, PartialEq)]
pub struct DhTable {
    /// The convention the rows are written in.
    pub convention: DhConvention,
    /// One row per joint, base to tip.
    pub rows: Vec<DhRow>,
}

/// The model-level settings a D-H table does not hold.
#[derive(Clone, Debug, PartialEq)]
pub struct DhExtras {
    /// Model name.
    pub name: String,
    /// Free-text description.
    pub description: String,
    /// Citation of the parameters.
    pub source: String,
    /// Gravity in the world frame, m/s^2.
    pub gravity: Vec3,
    /// Base frame in the world frame.
    pub t_world_base: Se3,
    /// Tool frame in D-H frame {n}.
    pub t_flange_tool: Se3,
    /// Optional task space.
    pub task: Option<TaskSpace>,
    /// Optional payload at the tool, in the tool frame.
    pub payload: Option<Inertial>,
    /// Named frames fixed to links (by row index) or to the base.
    pub frames: Vec<Frame>,
    /// Shapes fixed to the base, in the base frame (empty: derived ones).
    pub base_visuals: Vec<crate::geometry::Visual>,
}

impl Default for DhExtras {
    fn default() -> Self {
        DhExtras {
            name: "robot".into(),
            description: String::new(),
            source: String::new(),
            gravity: Vec3::new(0.0, 0.0, -9.81),
            t_world_base: Se3::identity(),
            t_flange_tool: Se3::identity(),
            task: None,
            payload: None,
            frames: Vec::new(),
            base_visuals: Vec::new(),
        }
    }
}

impl DhRow {
    /// The constant offset of the joint variable (`theta` or `d` of the row).
    pub fn offset(&self) -> f64 {
        match self.kind {
            JointKind::Prismatic => self.d,
            _ => self.theta,
        }
    }
}

impl DhTable {
    /// Builds and validates the serial-chain model of this table.
    pub fn to_model(&self, extras: DhExtras) -> Result<Model> {
        if self.rows.is_empty() {
            return Err(Error::model("D-H table", "has no rows"));
        }
        for (i, r) in self.rows.iter().enumerate() {
            if !matches!(r.kind, JointKind::Revolute | JointKind::Prismatic) {
                return Err(Error::model(
                    format!("joint {} ({})", i + 1, r.joint_name),
                    format!(
                        "a D-H row is revolute or prismatic, not {}",
                        r.kind.as_str()
                    ),
                ));
            }
            for (field, v) in [
                ("a", r.a),
                ("alpha", r.alpha),
                ("d", r.d),
                ("theta", r.theta),
            ] {
                if !v.is_finite() {
                    return Err(Error::model(
                        format!("joint {} ({})", i + 1, r.joint_name),
                        format!("{field} is not finite ({v})"),
                    ));
                }
            }
        }
        let mut joints = Vec::with_capacity(self.rows.len());
        let mut links = Vec::with_capacity(self.rows.len());
        for (i, r) in self.rows.iter().enumerate() {
            // The fixed motion about/along z that is not the joint variable.
            let fixed_z = match r.kind {
                JointKind::Prismatic => Se3::rot_z(r.theta),
                _ => Se3::trans_z(r.d),
            };
            let (t_parent_joint, t_joint_link) = match self.convention {
                DhConvention::Standard => (fixed_z, Se3::trans_x(r.a) * Se3::rot_x(r.alpha)),
                DhConvention::Modified => (
                    Se3::rot_x(r.alpha) * Se3::trans_x(r.a) * fixed_z,
                    Se3::identity(),
                ),
            };
            joints.push(Joint {
                name: r.joint_name.clone(),
                kind: r.kind,
                parent: i.checked_sub(1),
                t_parent_joint,
                axis: Vec3::z(),
                flip: r.flip,
                offset: r.offset(),
                limits: r.limits,
                drive: r.drive,
                mimic: None,
            });
            links.push(Link {
                name: r.link_name.clone(),
                t_joint_link,
                inertial: r.inertial,
                visuals: r.visuals.clone(),
            });
        }
        let parts = ModelParts {
            name: extras.name,
            description: extras.description,
            source: extras.source,
            joints,
            links,
            gravity: extras.gravity,
            t_world_base: extras.t_world_base,
            t_flange_tool: extras.t_flange_tool,
            tool_link: self.rows.len() - 1,
            task: extras.task,
            payload: extras.payload,
            frames: extras.frames,
            base_visuals: extras.base_visuals,
        };
        let mut model = Model::from_parts(parts)?;
        model.dh = Some(self.clone());
        Ok(model)
    }
}
