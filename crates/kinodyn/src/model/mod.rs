//! The robot model: an immutable kinematic tree of joints of every type
//! (the joint model, [`JointKind`]: revolute, prismatic, helical, universal,
//! spherical, planar, free-flyer, translation; mimic joints) with link
//! inertias, gravity, base and tool transforms, and an optional task space.
//! Its configuration has [`Model::nq`] values, its velocity [`Model::nv`].
//!
//! # Frames of joint `i`
//! - the **joint frame** is placed at `t_parent_joint[i]` in the parent's
//!   *link* frame (the base frame for a root joint);
//! - the joint moves it by its motion at `q`: a one-coordinate joint about
//!   (revolute) or along (prismatic) the unit `axis` by the joint-space value
//!   `theta = sign * q + offset` where `sign` is -1 for a flipped joint; the
//!   moved frame is the joint's **body frame**;
//! - the **link frame** is fixed to the body at `t_joint_link[i]` (for a
//!   standard D-H table it is D-H frame {i}, `Tx(a_i) Rx(alpha_i)` past the
//!   joint; for modified D-H and URDF it is the body frame itself).
//!
//! Link inertias are given in link frames. The world frame is the model's base
//! frame moved by `t_world_base`; the tool is fixed at `t_flange_tool` in the
//! link frame of `tool_link` (the flange; by default the last link).

mod builder;
pub mod dh;
pub(crate) mod joint;
pub(crate) mod kin;
mod task;

pub use builder::ModelParts;
pub(crate) use builder::{check_inertial_physical, check_inertial_values};
pub use dh::{DhConvention, DhRow, DhTable};
pub use joint::{JointKind, Mimic};
pub use task::{TaskCoord, TaskEntry, TaskSpace, scara_task_space};
// A link's mass properties are the model's vocabulary too (`Link::inertial`).
pub use crate::spatial::Inertial;

use crate::error::{Error, Result};
use crate::math::{DVec, Vec3};
use crate::spatial::Se3;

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
    /// The joint type (see [`JointKind`]).
    pub kind: JointKind,
    /// Index of the parent joint, `None` for a joint on the base.
    pub parent: Option<usize>,
    /// Joint frame in the parent's link frame.
    pub t_parent_joint: Se3,
    /// Unit axis in the joint frame (the first axis of a universal joint;
    /// unused by spherical, planar, free-flyer and translation joints).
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
    /// The joint this one follows, if it is a mimic joint (then it has no
    /// coordinate of its own).
    pub mimic: Option<Mimic>,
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
    /// Configuration size (the sum of the joints' `nq`; mimic joints add none).
    pub(crate) nq: usize,
    /// Velocity size, the degrees of freedom (the sum of the joints' `nv`).
    pub(crate) nv: usize,
    /// Each joint's first configuration index (the followed joint's for a mimic joint).
    pub(crate) idx_q: Vec<usize>,
    /// Each joint's first velocity index (the followed joint's for a mimic joint).
    pub(crate) idx_v: Vec<usize>,
    /// Some joint is outside the kernels' z-axis specialisation (not
    /// revolute or prismatic, or a mimic joint): its kernel record has a
    /// [`joint::Jcalc`].
    pub(crate) general: bool,
}

impl Model {
    /// Validates `parts` and builds the model (see [`ModelParts`]).
    pub fn from_parts(parts: ModelParts) -> Result<Model> {
        builder::validate(&parts, true)?;
        Model::build(parts)
    }

    /// [`Model::from_parts`] that accepts link inertias which no rigid body
    /// has (not positive semi-definite, or breaking the triangle inequality
    /// of the principal moments), as real robot files hold as placeholders:
    /// the algorithms compute with them as given, as Pinocchio does. The
    /// caller says so (the URDF importer warns, naming the link). Masses,
    /// centres of mass and symmetry are checked as ever.
    pub fn from_parts_lenient(parts: ModelParts) -> Result<Model> {
        builder::validate(&parts, false)?;
        Model::build(parts)
    }

    fn build(parts: ModelParts) -> Result<Model> {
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
        let general = parts.joints.iter().any(|j| {
            j.mimic.is_some() || !matches!(j.kind, JointKind::Revolute | JointKind::Prismatic)
        });
        let (mut nq, mut nv) = (0, 0);
        let n = parts.joints.len();
        let (mut idx_q, mut idx_v) = (vec![0; n], vec![0; n]);
        for (i, j) in parts.joints.iter().enumerate() {
            if j.mimic.is_none() {
                idx_q[i] = nq;
                idx_v[i] = nv;
                nq += j.kind.nq();
                nv += j.kind.nv();
            }
        }
        for (i, j) in parts.joints.iter().enumerate() {
            if let Some(m) = j.mimic {
                idx_q[i] = idx_q[m.joint];
                idx_v[i] = idx_v[m.joint];
            }
        }
        let (kin, kin_tool) = kin::kernel_joints(&parts, &link_inertials, &idx_q, &idx_v, true);
        Ok(Model {
            parts,
            dh: None,
            link_inertials,
            kin,
            kin_tool,
            nq,
            nv,
            idx_q,
            idx_v,
            general,
        })
    }

    /// The same model with every joint moved by its joint model, none by
    /// the kernels' z-axis specialisation (for tests that compare the two).
    #[doc(hidden)]
    pub fn with_general_algorithms(&self) -> Model {
        let mut m = self.clone();
        (m.kin, m.kin_tool) =
            kin::kernel_joints(&m.parts, &m.link_inertials, &m.idx_q, &m.idx_v, false);
        m.general = true;
        m
    }

    /// The algorithms run over the general joint model (see
    /// [`Model::with_general_algorithms`]).
    #[doc(hidden)]
    pub fn uses_general_algorithms(&self) -> bool {
        self.general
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
    /// Degrees of freedom: the velocity size [`Model::nv`].
    pub fn dof(&self) -> usize {
        self.nv
    }
    /// Configuration size: the length of `q` (7 for a free-flyer, 4 for a
    /// spherical joint, 1 for a revolute one; 0 for a mimic joint).
    pub fn nq(&self) -> usize {
        self.nq
    }
    /// Velocity size: the length of `qd`, `qdd` and `tau`.
    pub fn nv(&self) -> usize {
        self.nv
    }
    /// Number of joints (and links).
    pub fn n_joints(&self) -> usize {
        self.parts.joints.len()
    }
    /// Joint `i`'s first index in `q` (the followed joint's for a mimic joint).
    pub fn idx_q(&self, i: usize) -> usize {
        self.idx_q[i]
    }
    /// Joint `i`'s first index in `qd` (the followed joint's for a mimic joint).
    pub fn idx_v(&self, i: usize) -> usize {
        self.idx_v[i]
    }
    /// Every joint has one coordinate of its own (revolute, prismatic or
    /// helical, no mimic joints): `q`, `qd` and the joints line up one to one.
    pub fn is_one_coordinate(&self) -> bool {
        self.parts
            .joints
            .iter()
            .all(|j| j.kind.is_scalar() && j.mimic.is_none())
    }
    /// An error naming the first joint that is not revolute or prismatic or
    /// is a mimic joint, for the computations written for those joints only
    /// (the Euler–Lagrange route, trajectories, simulation, IK); `what`
    /// names the computation.
    pub fn require_simple_joints(&self, what: &str) -> Result<()> {
        match self.parts.joints.iter().find(|j| {
            j.mimic.is_some() || !matches!(j.kind, JointKind::Revolute | JointKind::Prismatic)
        }) {
            None => Ok(()),
            Some(j) => Err(Error::Unsupported(format!(
                "{what} covers revolute and prismatic joints, but joint \"{}\" is {}; fk, jacobian and dynamics take every joint type",
                j.name,
                if j.mimic.is_some() {
                    "a mimic joint".to_string()
                } else {
                    format!(
                        "{} (nq {}, nv {})",
                        j.kind.as_str(),
                        j.kind.nq(),
                        j.kind.nv()
                    )
                }
            ))),
        }
    }
    /// The configuration coordinates' names: the joint's name for one
    /// coordinate, `joint.x`, `joint.qw`, ... for more (mimic joints have none).
    pub fn coordinate_names(&self) -> Vec<String> {
        self.names_by(|k| k.coordinate_names())
    }
    /// The velocity coordinates' names, as [`Model::coordinate_names`].
    pub fn velocity_names(&self) -> Vec<String> {
        self.names_by(|k| k.velocity_names())
    }
    fn names_by(&self, f: impl Fn(JointKind) -> &'static [&'static str]) -> Vec<String> {
        let mut out = Vec::new();
        for j in self.parts.joints.iter().filter(|j| j.mimic.is_none()) {
            let parts = f(j.kind);
            if parts.is_empty() {
                out.push(j.name.clone());
            } else {
                out.extend(parts.iter().map(|p| format!("{}.{p}", j.name)));
            }
        }
        out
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
        let mut m = Model::from_parts_lenient(parts)?;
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

    /// Checks a configuration: length [`Model::nq`], finiteness (an error
    /// names the coordinate) and, for quaternions and planar joints' `(cos,
    /// sin)`, a norm within 1e-3 of 1 (it is normalised where it is used).
    pub fn check_q(&self, q: &[f64]) -> Result<()> {
        self.check_len(q.len())?;
        if let Some(k) = q.iter().position(|v| !v.is_finite()) {
            return Err(Error::NotFinite {
                what: format!("joint coordinate {}", self.coordinate_names()[k]),
                value: q[k],
            });
        }
        for (i, j) in self.parts.joints.iter().enumerate() {
            if j.mimic.is_some() {
                continue;
            }
            if let Some((at, len, what)) = joint::unit_part(j.kind) {
                let a = self.idx_q[i] + at;
                let norm = q[a..a + len].iter().map(|x| x * x).sum::<f64>().sqrt();
                if (norm - 1.0).abs() > joint::UNIT_NORM_TOLERANCE {
                    return Err(Error::InvalidArgument(format!(
                        "joint \"{}\": the {what} has norm {norm}, not 1",
                        j.name
                    )));
                }
            }
        }
        Ok(())
    }

    /// Checks a velocity (or acceleration, or force) vector: length
    /// [`Model::nv`] and finiteness.
    pub fn check_v(&self, v: &[f64]) -> Result<()> {
        self.check_v_len(v.len())?;
        if let Some(k) = v.iter().position(|x| !x.is_finite()) {
            return Err(Error::NotFinite {
                what: format!("joint velocity {}", self.velocity_names()[k]),
                value: v[k],
            });
        }
        Ok(())
    }

    /// Checks a configuration like [`Model::check_q`] and against position limits.
    pub fn check_q_limits(&self, q: &[f64]) -> Result<()> {
        self.check_q(q)?;
        for (i, j) in self.parts.joints.iter().enumerate() {
            if j.mimic.is_some() || !j.kind.is_scalar() {
                continue;
            }
            let v = q[self.idx_q[i]];
            if let Some((min, max)) = j.limits.position {
                if v < min || v > max {
                    return Err(Error::JointLimit {
                        joint: i + 1,
                        name: j.name.clone(),
                        value: v,
                        min,
                        max,
                    });
                }
            }
        }
        Ok(())
    }

    /// An error unless `n` equals the configuration size [`Model::nq`].
    pub fn check_len(&self, n: usize) -> Result<()> {
        if n != self.nq {
            return Err(Error::JointCount {
                expected: self.nq,
                got: n,
                names: self.coordinate_names().join(", "),
                per_coordinate: self.general,
            });
        }
        Ok(())
    }

    /// An error unless `n` equals the velocity size [`Model::nv`].
    pub fn check_v_len(&self, n: usize) -> Result<()> {
        if n != self.nv {
            return Err(Error::JointCount {
                expected: self.nv,
                got: n,
                names: self.velocity_names().join(", "),
                per_coordinate: self.general,
            });
        }
        Ok(())
    }

    /// A velocity-sized vector of zeros (`nv`); for one-coordinate models
    /// also the zero configuration.
    pub fn zero_q(&self) -> DVec {
        DVec::zeros(self.nv)
    }

    /// The neutral configuration: the middle of each one-coordinate joint's
    /// position range (0 where unlimited), the identity rotation and zero
    /// translation of the others.
    pub fn neutral_q(&self) -> DVec {
        let mut q = DVec::zeros(self.nq);
        for (i, j) in self.parts.joints.iter().enumerate() {
            if j.mimic.is_some() {
                continue;
            }
            let a = self.idx_q[i];
            let out = &mut q.as_mut_slice()[a..a + j.kind.nq()];
            joint::neutral(j.kind, out);
            if j.kind.is_scalar() {
                out[0] = j.limits.position.map(|(a, b)| 0.5 * (a + b)).unwrap_or(0.0);
            }
        }
        q
    }

    /// A random configuration: uniform within each one-coordinate joint's
    /// limits (revolute and helical joints without limits in [-pi, pi],
    /// prismatic ones in [-1, 1] m), uniform rotations, translations uniform
    /// in [-1, 1] m.
    pub fn random_configuration(&self, rng: &mut impl rand::Rng) -> DVec {
        let mut q = DVec::zeros(self.nq);
        for (i, j) in self.parts.joints.iter().enumerate() {
            if j.mimic.is_some() {
                continue;
            }
            let a = self.idx_q[i];
            let pi = std::f64::consts::PI;
            let range = j.limits.position.unwrap_or(match j.kind {
                JointKind::Prismatic => (-1.0, 1.0),
                _ => (-pi, pi),
            });
            joint::random(
                j.kind,
                range,
                rng,
                &mut q.as_mut_slice()[a..a + j.kind.nq()],
            );
        }
        q
    }

    /// `q (+) v dt`: the configuration reached from `q` moving with velocity
    /// `v` for time `dt`, on each joint's manifold (quaternions stay unit;
    /// see the `joint` module docs for the conventions).
    ///
    /// # Panics
    /// If `q.len() != nq` or `v.len() != nv`.
    pub fn integrate(&self, q: &[f64], v: &[f64], dt: f64) -> DVec {
        let mut out = DVec::zeros(self.nq);
        self.integrate_into(q, v, dt, out.as_mut_slice());
        out
    }

    /// [`Model::integrate`] into `out` (length `nq`), without allocating
    /// (up to a free-flyer's 6 velocity values are scaled on the stack).
    pub fn integrate_into(&self, q: &[f64], v: &[f64], dt: f64, out: &mut [f64]) {
        assert!(
            q.len() == self.nq && v.len() == self.nv && out.len() == self.nq,
            "integrate: q, v or out has the wrong length"
        );
        for (i, j) in self.parts.joints.iter().enumerate() {
            if j.mimic.is_some() {
                continue;
            }
            let (a, b) = (self.idx_q[i], self.idx_v[i]);
            let (nq, nv) = (j.kind.nq(), j.kind.nv());
            let mut vdt = [0.0; 6];
            for k in 0..nv {
                vdt[k] = v[b + k] * dt;
            }
            joint::integrate(j.kind, &q[a..a + nq], &vdt[..nv], &mut out[a..a + nq]);
        }
    }

    /// `dq/dt` at `q` moving with velocity `v` (`q' = N(q) v`, the joint
    /// model's `q_rate`: `v` itself for one-coordinate joints, a
    /// quaternion's derivative `q (x) (0, w) / 2` for a body angular
    /// velocity `w`), into `out` (length `nq`): what a simulation integrates
    /// the configuration by. Allocates nothing.
    ///
    /// # Panics
    /// If `q.len() != nq`, `v.len() != nv` or `out.len() != nq`.
    pub fn q_rate_into(&self, q: &[f64], v: &[f64], out: &mut [f64]) {
        assert!(
            q.len() == self.nq && v.len() == self.nv && out.len() == self.nq,
            "q_rate: q, v or out has the wrong length"
        );
        for (i, j) in self.parts.joints.iter().enumerate() {
            if j.mimic.is_none() {
                let (a, b) = (self.idx_q[i], self.idx_v[i]);
                let (nq, nv) = (j.kind.nq(), j.kind.nv());
                joint::q_rate(j.kind, &q[a..a + nq], &v[b..b + nv], &mut out[a..a + nq]);
            }
        }
    }

    /// Scales every quaternion (and planar `(cos, sin)`) of `q` back to unit
    /// norm, in place.
    pub fn normalize(&self, q: &mut [f64]) {
        for (i, j) in self.parts.joints.iter().enumerate() {
            if j.mimic.is_none() {
                let a = self.idx_q[i];
                joint::normalize(j.kind, &mut q[a..a + j.kind.nq()]);
            }
        }
    }

    /// The one-coordinate joint (no mimic) whose velocity is coordinate `v`.
    pub fn joint_of_velocity(&self, v: usize) -> Option<usize> {
        self.parts
            .joints
            .iter()
            .enumerate()
            .position(|(i, j)| j.mimic.is_none() && j.kind.is_scalar() && self.idx_v[i] == v)
    }

    /// The configuration index of velocity coordinate `v`, when it is the
    /// one coordinate of a one-coordinate joint (whose rate it is).
    pub fn coordinate_of_velocity(&self, v: usize) -> Option<usize> {
        self.joint_of_velocity(v).map(|i| self.idx_q[i])
    }

    /// `q1 (-) q0`: the velocity that [`Model::integrate`] holds for unit
    /// time to go from `q0` to `q1` (the log map on each joint's manifold).
    ///
    /// # Panics
    /// If `q0` or `q1` is not of length `nq`.
    pub fn difference(&self, q0: &[f64], q1: &[f64]) -> DVec {
        assert!(
            q0.len() == self.nq && q1.len() == self.nq,
            "difference: q0 or q1 has the wrong length"
        );
        let mut out = DVec::zeros(self.nv);
        for (i, j) in self.parts.joints.iter().enumerate() {
            if j.mimic.is_some() {
                continue;
            }
            let (a, b) = (self.idx_q[i], self.idx_v[i]);
            let (nq, nv) = (j.kind.nq(), j.kind.nv());
            joint::difference(
                j.kind,
                &q0[a..a + nq],
                &q1[a..a + nq],
                &mut out.as_mut_slice()[b..b + nv],
            );
        }
        out
    }
}
