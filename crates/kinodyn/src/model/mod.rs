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
pub(crate) mod kin;
mod task;

pub use builder::ModelParts;
pub(crate) use builder::check_inertial;
pub use dh::{DhConvention, DhRow, DhTable};
pub use task::{TaskCoord, TaskEntry, TaskSpace, scara_task_space};
// A link's mass properties are the model's vocabulary too (`Link::inertial`).
pub use crate::spatial::Inertial;

use crate::error::{Error, Result};
use crate::math::{DVec, Vec3};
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

/// The drive of a joint: motor rotor inertia through a gear, and friction.
/// All zero by default (the report has none).
///
/// The reflected rotor inertia `gear_ratio^2 * rotor_inertia` (the armature)
/// adds to the joint's diagonal of M(q) (Spong, Hutchinson & Vidyasagar 2e,
/// sec. 6.7, the gyroscopic coupling of the rotor neglected); friction
/// `viscous * qd + coulomb * sign(qd)` adds to the joint's force (sign(0) = 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drive {
    /// Rotor inertia about its axis, kg m^2 (kg for a linear motor).
    pub rotor_inertia: f64,
    /// Gear ratio, motor speed over joint speed (1 for direct drive).
    pub gear_ratio: f64,
    /// Viscous friction coefficient at the joint, N m s/rad or N s/m.
    pub viscous: f64,
    /// Coulomb friction at the joint, N m or N.
    pub coulomb: f64,
}

impl Default for Drive {
    fn default() -> Self {
        Drive {
            rotor_inertia: 0.0,
            gear_ratio: 1.0,
            viscous: 0.0,
            coulomb: 0.0,
        }
    }
}

impl Drive {
    /// The reflected rotor inertia `gear_ratio^2 * rotor_inertia` at the joint.
    pub fn armature(&self) -> f64 {
        self.gear_ratio * self.gear_ratio * self.rotor_inertia
    }
    /// The friction force or torque at joint rate `qd`.
    pub fn friction(&self, qd: f64) -> f64 {
        let sign = if qd > 0.0 {
            1.0
        } else if qd < 0.0 {
            -1.0
        } else {
            0.0
        };
        self.viscous * qd + self.coulomb * sign
    }
    /// True when the drive adds nothing (no armature, no friction).
    pub fn is_ideal(&self) -> bool {
        self.armature() == 0.0 && self.viscous == 0.0 && self.coulomb == 0.0
    }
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
    /// Rotor inertia, gear and friction (ideal by default).
    pub drive: Drive,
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

/// A rigid link, moved by the joint of the same index.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// Name, unique in the model.
    pub name: String,
    /// The link frame in the joint's body frame.
    pub t_joint_link: Se3,
    /// Mass properties in the link frame; `None` when not given (massless).
    pub inertial: Option<Inertial>,
    /// Shapes in the link frame; empty for the defaults
    /// ([`crate::visuals::default_visuals`]).
    pub visuals: Vec<crate::geometry::Visual>,
}

/// A named frame fixed to a link (or to the base): a sensor, a mounting
/// point, or a fixed link of a URDF file. Frames carry no mass and no
/// shapes; they can be chosen as the tool ([`Model::with_tool_frame`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Name, unique among the frames and the link names.
    pub name: String,
    /// The link it is fixed to; `None` for a frame fixed to the base.
    pub link: Option<usize>,
    /// The frame in the link frame (the base frame when `link` is `None`).
    pub t_link_frame: Se3,
}

/// A validated, immutable robot model. Build one with [`Model::from_parts`],
/// [`DhTable::to_model`] or a model file; read it through the accessors.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    pub(crate) parts: ModelParts,
    pub(crate) dh: Option<DhTable>,
    /// Mass properties of each link in its link frame, the payload merged
    /// into the tool's link; zero for massless links. Derived from `parts`.
    pub(crate) link_inertials: Vec<Inertial>,
    /// The per-joint records the kernels iterate over, in canonical kernel
    /// frames (`kin` module docs). Derived from `parts` and `link_inertials`
    /// (a function of them, so it needs no comparing, but derives `PartialEq`
    /// with the rest).
    pub(crate) kin: Vec<kin::KinJoint>,
    /// The tool frame in the kernel frame of the tool link (see `kin`).
    pub(crate) kin_tool: kin::Fixed,
}

impl Model {
    /// Validates `parts` and builds the model (see [`ModelParts`]).
    pub fn from_parts(parts: ModelParts) -> Result<Model> {
        builder::validate(&parts)?;
        let mut link_inertials: Vec<Inertial> = parts
            .links
            .iter()
            .map(|l| l.inertial.unwrap_or_else(Inertial::zero))
            .collect();
        if let Some(payload) = &parts.payload {
            let tool = parts.tool_link;
            link_inertials[tool] =
                link_inertials[tool].combined(&payload.transformed(&parts.t_flange_tool));
        }
        let (kin, kin_tool) = kin::kernel_joints(&parts, &link_inertials);
        Ok(Model {
            parts,
            dh: None,
            link_inertials,
            kin,
            kin_tool,
        })
    }

    /// How the kernels apply each joint's constant placement in its parent's
    /// kernel frame (see `docs/ARCHITECTURE.md`, "Kernel frames"): `"identity"`,
    /// `"x"` (one turn about x), `"zx"` (turns about z and x), `"axes"`
    /// (signed coordinate axes) or `"general"` (a 3 x 3 product). For tests
    /// and profiling.
    #[doc(hidden)]
    pub fn kernel_placements(&self) -> Vec<&'static str> {
        self.kin
            .iter()
            .map(|k| match k.t_pj.kind {
                kin::FixedRotation::Identity => "identity",
                kin::FixedRotation::X { .. } => "x",
                kin::FixedRotation::ZX { .. } => "zx",
                kin::FixedRotation::Axes { .. } => "axes",
                kin::FixedRotation::General => "general",
            })
            .collect()
    }

    /// Mass properties of link `i` in its link frame, including the payload
    /// for the tool's link; zero mass for a massless link.
    pub fn link_inertial(&self, i: usize) -> &Inertial {
        &self.link_inertials[i]
    }

    /// The payload at the tool (in the tool frame), if any.
    pub fn payload(&self) -> Option<&Inertial> {
        self.parts.payload.as_ref()
    }

    /// Total mass of the links and the payload, kg.
    pub fn total_mass(&self) -> f64 {
        self.link_inertials.iter().map(|i| i.mass).sum()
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
    /// The named fixed frames.
    pub fn frames(&self) -> &[Frame] {
        &self.parts.frames
    }
    /// Shapes fixed to the base, in the base frame (empty: derived shapes).
    pub fn base_visuals(&self) -> &[crate::geometry::Visual] {
        &self.parts.base_visuals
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

    /// A copy of the model whose tool is the named link (its link frame) or
    /// named [`Frame`] (`tool_link` = the frame's link, `t_flange_tool` = its
    /// pose). The physics does not change: a payload is re-expressed in the
    /// new tool frame when the tool stays on the same link, and otherwise
    /// merged into the old tool link's inertial (the model then has no
    /// payload). A D-H model keeps its table while the tool stays on its last
    /// link.
    ///
    /// Errors: [`Error::InvalidArgument`] for an unknown name (with the
    /// nearest link and frame names) or a frame fixed to the base.
    pub fn with_tool_frame(&self, name: &str) -> Result<Model> {
        let p = &self.parts;
        let (link, t_flange_tool) = if let Some(i) = p.links.iter().position(|l| l.name == name) {
            (i, Se3::identity())
        } else if let Some(f) = p.frames.iter().find(|f| f.name == name) {
            match f.link {
                Some(i) => (i, f.t_link_frame),
                None => {
                    return Err(Error::InvalidArgument(format!(
                        "frame \"{name}\" is fixed to the base and cannot carry the tool (choose a link or a frame on a link)"
                    )));
                }
            }
        } else {
            let names: Vec<&str> = p
                .links
                .iter()
                .map(|l| l.name.as_str())
                .chain(p.frames.iter().map(|f| f.name.as_str()))
                .collect();
            let hint = crate::units::nearest(name, names.iter().copied())
                .map(|s| format!("; did you mean \"{s}\"?"))
                .unwrap_or_default();
            return Err(Error::InvalidArgument(format!(
                "no link or frame is called \"{name}\"{hint} (links and frames: {})",
                names.join(", ")
            )));
        };
        let mut parts = p.clone();
        if let Some(payload) = p.payload {
            if link == p.tool_link {
                let t_new_old = t_flange_tool.inverse() * p.t_flange_tool;
                parts.payload = Some(payload.transformed(&t_new_old));
            } else {
                let old = &mut parts.links[p.tool_link];
                let merged = old
                    .inertial
                    .unwrap_or_else(Inertial::zero)
                    .combined(&payload.transformed(&p.t_flange_tool));
                old.inertial = Some(merged);
                parts.payload = None;
            }
        }
        parts.tool_link = link;
        parts.t_flange_tool = t_flange_tool;
        let keep_dh = link == p.tool_link;
        let mut m = Model::from_parts(parts)?;
        if keep_dh {
            if let Some(dh) = &self.dh {
                m.dh = Some(dh.clone());
            }
        }
        Ok(m)
    }

    /// A copy of the model with gravity `g` (world frame, m/s^2).
    ///
    /// Errors: [`Error::NotFinite`] for a non-finite component.
    pub fn with_gravity(&self, g: Vec3) -> Result<Model> {
        for (k, v) in g.iter().enumerate() {
            if !v.is_finite() {
                return Err(Error::NotFinite {
                    what: format!("gravity[{}]", k + 1),
                    value: *v,
                });
            }
        }
        let mut m = self.clone();
        m.parts.gravity = g;
        Ok(m)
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
