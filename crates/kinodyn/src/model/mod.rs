//! The robot model: an immutable kinematic tree of 1-DoF joints with link
//! inertias, gravity, base and tool transforms, and an optional task space.
//!
//! # Frames of joint `i`
//! - the **joint frame** is placed at `t_parent_joint[i]` in the parent's
//!   *link* frame (the base frame for a root joint);
//! - the joint moves it about (revolute) or along (prismatic) the unit `axis`,
//!   by the joint-space value `theta = sign * q + offset` where `sign` is -1 for
//!   a flipped joint; the moved frame is the joint's **body frame**;
//! - the **link frame** is fixed to the body at `t_joint_link[i]` (for a
//!   standard D-H table it is D-H frame {i}, `Tx(a_i) Rx(alpha_i)` past the
//!   joint; for modified D-H and URDF it is the body frame itself).
//!
//! Link inertias are given in link frames. The world frame is the model's base
//! frame moved by `t_world_base`; the tool is fixed at `t_flange_tool` in the
//! link frame of `tool_link` (the flange; by default the last link).

mod builder;
pub mod dh;
pub mod library;
mod task;

pub use builder::ModelParts;
pub use dh::{DhConvention, DhRow, DhTable};
pub use task::{TaskCoord, TaskEntry, TaskSpace};

use crate::error::{Error, Result};
use crate::math::{DVec, Mat3, Vec3};
use crate::spatial::Se3;
use serde::{Deserialize, Serialize};

/// The kind of a 1-DoF joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JointKind {
    /// Rotation about the axis; the joint variable is an angle (rad).
    Revolute,
    /// Translation along the axis; the joint variable is a length (m).
    Prismatic,
}

impl JointKind {
    /// `"revolute"` or `"prismatic"`.
    pub fn as_str(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Prismatic => "prismatic",
        }
    }
    /// The SI unit of the joint variable, `"rad"` or `"m"`.
    pub fn si_unit(self) -> &'static str {
        match self {
            JointKind::Revolute => "rad",
            JointKind::Prismatic => "m",
        }
    }
}

/// Joint limits in the user's joint variable (SI). `None` means unlimited.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Limits {
    /// `[min, max]` position, m or rad.
    pub position: Option<(f64, f64)>,
    /// Maximum speed magnitude, m/s or rad/s.
    pub velocity: Option<f64>,
    /// Maximum force or torque magnitude, N or N m.
    pub effort: Option<f64>,
}

/// One joint of the tree (see the module docs for its frames).
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Name, unique in the model (e.g. `theta2`, `b1`).
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Index of the parent joint, `None` for a joint on the base.
    pub parent: Option<usize>,
    /// Joint frame in the parent's link frame.
    pub t_parent_joint: Se3,
    /// Unit axis in the joint frame.
    pub axis: Vec3,
    /// `true` when the user's variable is the negative of the motion along
    /// `axis` (the report's joint 4: D-H offset `-b4`).
    pub flip: bool,
    /// Constant added after the sign: `theta = sign * q + offset` (m or rad).
    pub offset: f64,
    /// Limits on the user's variable `q`.
    pub limits: Limits,
}

impl Joint {
    /// `+1`, or `-1` for a flipped joint.
    pub fn sign(&self) -> f64 {
        if self.flip { -1.0 } else { 1.0 }
    }
    /// The motion value along/about `axis` for the user's variable `q`.
    pub fn motion_value(&self, q: f64) -> f64 {
        self.sign() * q + self.offset
    }
}

/// Mass properties of a rigid link: mass, centre of mass and inertia tensor
/// about the centre of mass, both in the link frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertial {
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass in the link frame, m.
    pub com: Vec3,
    /// Inertia tensor about the centre of mass, link-frame axes, kg m^2.
    pub inertia: Mat3,
}

impl Inertial {
    /// Mass properties given in another frame `c` (a CAD frame) fixed to the
    /// link at `t_link_c`: `r = R r_c + p` and `I = R I_c R^T` (report eqs 22-23;
    /// the inertia about the centre of mass only rotates).
    pub fn from_frame(mass: f64, com_c: Vec3, inertia_c: Mat3, t_link_c: &Se3) -> Self {
        let r = &t_link_c.rotation;
        Inertial {
            mass,
            com: t_link_c.transform_point(&com_c),
            inertia: r * inertia_c * r.transpose(),
        }
    }

    /// A point mass-free placeholder: zero mass.
    pub fn zero() -> Self {
        Inertial {
            mass: 0.0,
            com: Vec3::zeros(),
            inertia: Mat3::zeros(),
        }
    }
}

/// A rigid link, moved by the joint of the same index.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// Name, unique in the model.
    pub name: String,
    /// The link frame in the joint's body frame.
    pub t_joint_link: Se3,
    /// Mass properties in the link frame; `None` when not given (massless).
    pub inertial: Option<Inertial>,
}

/// A validated, immutable robot model. Build one with [`Model::from_parts`],
/// [`DhTable::to_model`] or a model file; read it through the accessors.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    pub(crate) parts: ModelParts,
    pub(crate) dh: Option<DhTable>,
}

impl Model {
    /// Validates `parts` and builds the model (see [`ModelParts`]).
    pub fn from_parts(parts: ModelParts) -> Result<Model> {
        builder::validate(&parts)?;
        Ok(Model { parts, dh: None })
    }

    /// The parts the model was built from, for editing and rebuilding.
    pub fn parts(&self) -> &ModelParts {
        &self.parts
    }

    /// Name of the model.
    pub fn name(&self) -> &str {
        &self.parts.name
    }
    /// Free-text description (may be empty).
    pub fn description(&self) -> &str {
        &self.parts.description
    }
    /// Where the parameters come from (may be empty).
    pub fn source(&self) -> &str {
        &self.parts.source
    }
    /// Number of joints (degrees of freedom).
    pub fn dof(&self) -> usize {
        self.parts.joints.len()
    }
    /// The joints, in tree order (each parent before its children).
    pub fn joints(&self) -> &[Joint] {
        &self.parts.joints
    }
    /// The links; link `i` is moved by joint `i`.
    pub fn links(&self) -> &[Link] {
        &self.parts.links
    }
    /// Gravity acceleration in the world frame, m/s^2.
    pub fn gravity(&self) -> Vec3 {
        self.parts.gravity
    }
    /// Base frame in the world frame.
    pub fn t_world_base(&self) -> &Se3 {
        &self.parts.t_world_base
    }
    /// Tool frame in the flange (link frame of [`Model::tool_link`]).
    pub fn t_flange_tool(&self) -> &Se3 {
        &self.parts.t_flange_tool
    }
    /// The link the tool is attached to.
    pub fn tool_link(&self) -> usize {
        self.parts.tool_link
    }
    /// The task space, if the model declares one.
    pub fn task_space(&self) -> Option<&TaskSpace> {
        self.parts.task.as_ref()
    }
    /// The D-H table the model was built from, if any.
    pub fn dh_table(&self) -> Option<&DhTable> {
        self.dh.as_ref()
    }
    /// Joint names joined by `", "`.
    pub fn joint_names(&self) -> String {
        self.parts
            .joints
            .iter()
            .map(|j| j.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    }
    /// Joint indices from the root to `link` inclusive (the joints that move it).
    pub fn support(&self, link: usize) -> Vec<usize> {
        let mut chain = Vec::new();
        let mut cur = Some(link);
        while let Some(i) = cur {
            chain.push(i);
            cur = self.parts.joints[i].parent;
        }
        chain.reverse();
        chain
    }

    /// Checks a joint vector: length and finiteness (an error names the joint).
    pub fn check_q(&self, q: &[f64]) -> Result<()> {
        self.check_len(q.len())?;
        for (i, (v, j)) in q.iter().zip(&self.parts.joints).enumerate() {
            if !v.is_finite() {
                return Err(Error::NotFinite {
                    what: format!("joint {} ({})", i + 1, j.name),
                    value: *v,
                });
            }
        }
        Ok(())
    }

    /// Checks a joint vector like [`Model::check_q`] and against position limits.
    pub fn check_q_limits(&self, q: &[f64]) -> Result<()> {
        self.check_q(q)?;
        for (i, (v, j)) in q.iter().zip(&self.parts.joints).enumerate() {
            if let Some((min, max)) = j.limits.position {
                if *v < min || *v > max {
                    return Err(Error::JointLimit {
                        joint: i + 1,
                        name: j.name.clone(),
                        value: *v,
                        min,
                        max,
                    });
                }
            }
        }
        Ok(())
    }

    /// An error unless `n` equals the number of joints.
    pub fn check_len(&self, n: usize) -> Result<()> {
        if n != self.dof() {
            return Err(Error::JointCount {
                expected: self.dof(),
                got: n,
                names: self.joint_names(),
            });
        }
        Ok(())
    }

    /// A joint vector of zeros.
    pub fn zero_q(&self) -> DVec {
        DVec::zeros(self.dof())
    }

    /// The middle of each joint's position range (0 where unlimited).
    pub fn neutral_q(&self) -> DVec {
        DVec::from_iterator(
            self.dof(),
            self.parts
                .joints
                .iter()
                .map(|j| j.limits.position.map(|(a, b)| 0.5 * (a + b)).unwrap_or(0.0)),
        )
    }
}
