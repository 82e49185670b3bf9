//! `ModelParts` (the open form of a model) and the validation that turns it
//! into a [`Model`](super::Model).

use super::{Drive, Frame, Inertial, Joint, JointKind, Limits, Link, TaskCoord, TaskSpace};
use crate::error::{Error, Result};
use crate::math::{Mat3, Vec3};
use crate::spatial::Se3;

/// Everything a model is made of, with public fields. Fill it in, then call
/// [`Model::from_parts`](super::Model::from_parts), which validates it.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelParts {
    /// Model name.
    pub name: String,
    /// Free-text description.
    pub description: String,
    /// Where the parameters come from (a citation).
    pub source: String,
    /// Joints in tree order: a joint's parent comes before it.
    pub joints: Vec<Joint>,
    /// One link per joint, moved by it.
    pub links: Vec<Link>,
    /// Gravity in the world frame, m/s^2.
    pub gravity: Vec3,
    /// Base frame in the world frame.
    pub t_world_base: Se3,
    /// Tool frame in the flange frame (link frame of `tool_link`).
    pub t_flange_tool: Se3,
    /// Index of the link carrying the tool.
    pub tool_link: usize,
    /// Optional task-space coordinates.
    pub task: Option<TaskSpace>,
    /// Optional payload rigidly held by the tool, in the tool frame.
    pub payload: Option<Inertial>,
    /// Named frames fixed to links or to the base (e.g. the fixed links of a
    /// URDF); their names are unique among the frames and the link names.
    pub frames: Vec<Frame>,
    /// Shapes fixed to the base, in the base frame; empty for the shapes
    /// derived from the kinematics ([`crate::visuals::default_base_visuals`]).
    pub base_visuals: Vec<crate::geometry::Visual>,
}

const ORTHO_TOL: f64 = 1e-9;
const UNIT_TOL: f64 = 1e-9;

fn finite_vec(v: &Vec3, loc: &str, field: &str) -> Result<()> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Error::model(
            loc,
            format!("{field} has a non-finite entry ({}, {}, {})", v.x, v.y, v.z),
        ))
    }
}

fn check_unit(v: &Vec3, loc: &str, field: &str) -> Result<()> {
    finite_vec(v, loc, field)?;
    let n = v.norm();
    if (n - 1.0).abs() > UNIT_TOL {
        return Err(Error::model(
            loc,
            format!("{field} must be a unit vector, its norm is {n}"),
        ));
    }
    Ok(())
}

fn check_pose(t: &Se3, loc: &str, field: &str) -> Result<()> {
    finite_vec(&t.translation, loc, &format!("{field} translation"))?;
    let r = &t.rotation;
    if !r.iter().all(|x| x.is_finite()) {
        return Err(Error::model(
            loc,
            format!("{field} rotation has a non-finite entry"),
        ));
    }
    let err = (r.transpose() * r - Mat3::identity()).abs().max();
    if err > ORTHO_TOL || r.determinant() <= 0.0 {
        return Err(Error::model(
            loc,
            format!(
                "{field} rotation is not a proper rotation (|R^T R - I| = {err:.2e}, det = {:.6})",
                r.determinant()
            ),
        ));
    }
    Ok(())
}

/// Checks mass > 0, finite centre of mass, and an inertia tensor that is
/// symmetric, positive semi-definite and obeys the triangle inequality of its
/// principal moments (`I1 <= I2 + I3` for every permutation).
/// Checks mass properties: [`check_inertial_values`], then
/// [`check_inertial_physical`].
pub(crate) fn check_inertial(inertial: &Inertial, loc: &str) -> Result<()> {
    check_inertial_values(inertial, loc)?;
    check_inertial_physical(inertial, loc)
}

/// The checks without which no computation is meaningful: a finite mass
/// above zero, a finite centre of mass, a finite symmetric inertia tensor.
pub(crate) fn check_inertial_values(inertial: &Inertial, loc: &str) -> Result<()> {
    let m = inertial.mass;
    if !m.is_finite() {
        return Err(Error::model(loc, format!("mass is not finite ({m})")));
    }
    if m <= 0.0 {
        return Err(Error::model(loc, format!("mass must be > 0 kg, got {m}")));
    }
    finite_vec(&inertial.com, loc, "centre of mass")?;
    let i = &inertial.inertia;
    if !i.iter().all(|x| x.is_finite()) {
        return Err(Error::model(loc, "inertia has a non-finite entry"));
    }
    let scale = i.abs().max().max(f64::MIN_POSITIVE);
    let asym = (i - i.transpose()).abs().max();
    if asym > 1e-12 * scale {
        return Err(Error::model(
            loc,
            format!("inertia is not symmetric (largest |I - I^T| entry {asym:.3e} kg m^2)"),
        ));
    }
    Ok(())
}

/// The inertia tensor of a rigid body: positive semi-definite and within the
/// triangle inequality of its principal moments. Real robot files break
/// this with dummy values; their importers accept them with a warning
/// ([`Model::from_parts_lenient`](super::Model::from_parts_lenient)).
pub(crate) fn check_inertial_physical(inertial: &Inertial, loc: &str) -> Result<()> {
    let i = &inertial.inertia;
    let scale = i.abs().max().max(f64::MIN_POSITIVE);
    let eig = i.symmetric_eigenvalues();
    let tol = 1e-12 * scale;
    let (e0, e1, e2) = (eig[0], eig[1], eig[2]);
    let min = e0.min(e1).min(e2);
    if min < -tol {
        return Err(Error::model(
            loc,
            format!(
                "inertia is not positive semi-definite (principal moment {min:.6e} kg m^2 < 0)"
            ),
        ));
    }
    for (a, b, c) in [(e0, e1, e2), (e1, e0, e2), (e2, e0, e1)] {
        if a > b + c + tol {
            return Err(Error::model(
                loc,
                format!(
                    "inertia breaks the triangle inequality: principal moment {a:.6e} > {b:.6e} + {c:.6e} kg m^2 (no rigid body has it)"
                ),
            ));
        }
    }
    Ok(())
}

fn check_visuals(visuals: &[crate::geometry::Visual], owner: &str) -> Result<()> {
    for (k, v) in visuals.iter().enumerate() {
        let at = format!("{owner} visual {}", k + 1);
        v.shape
            .validate()
            .map_err(|e| Error::model(at.clone(), e.to_string()))?;
        check_pose(&v.origin, &at, "origin")?;
        if let Some(c) = v.color {
            if c.iter().any(|x| !(0.0..=1.0).contains(x)) {
                return Err(Error::model(at, "color channels must be in [0, 1]"));
            }
        }
    }
    Ok(())
}

fn check_task(task: &TaskSpace) -> Result<()> {
    if task.coords.is_empty() {
        return Err(Error::model("task space", "declares no coordinates"));
    }
    for (k, e) in task.coords.iter().enumerate() {
        let loc = format!("task coordinate `{}`", e.name);
        if e.name.trim().is_empty() {
            return Err(Error::model(
                "task space",
                format!("coordinate {} has an empty name", k + 1),
            ));
        }
        check_name(&format!("task coordinate {}", k + 1), &e.name, true)?;
        if task.coords[..k].iter().any(|o| o.name == e.name) {
            return Err(Error::model(loc, "name is used twice"));
        }
        if let TaskCoord::Angle {
            axis,
            reference,
            tool_axis,
        } = &e.coord
        {
            check_unit(axis, &loc, "axis")?;
            check_unit(reference, &loc, "reference")?;
            check_unit(tool_axis, &loc, "tool_axis")?;
            if axis.dot(reference).abs() > 1e-9 {
                return Err(Error::model(loc, "reference must be perpendicular to axis"));
            }
        }
    }
    Ok(())
}

/// A name that the outputs carry: no control characters (a line break would
/// split a table row, a message or a CSV header), and for a name that heads
/// CSV columns (`csv`: joints, task coordinates) no comma or double quote.
/// `what` is e.g. `joint 2`; the name is shown escaped.
fn check_name(what: &str, name: &str, csv: bool) -> Result<()> {
    let bad = name
        .chars()
        .find(|&c| c.is_control() || (csv && (c == ',' || c == '"')));
    match bad {
        None => Ok(()),
        Some(c) => Err(Error::model(
            format!("{what} ({name:?})"),
            if csv {
                format!(
                    "name contains {c:?}; it heads CSV columns, so it may not contain commas, double quotes or control characters"
                )
            } else {
                format!("name contains the control character {c:?}")
            },
        )),
    }
}

/// The parts of joint `i` that its type constrains: a universal joint's
/// second axis, a helical joint's pitch, nothing that a multi-coordinate
/// joint cannot have (flip, offset, limits, a drive), and a mimic joint's
/// followed joint.
fn check_joint_model(p: &ModelParts, i: usize, jl: &str) -> Result<()> {
    let j = &p.joints[i];
    match j.kind {
        JointKind::Helical { pitch } if !pitch.is_finite() => {
            return Err(Error::model(jl, format!("pitch is not finite ({pitch})")));
        }
        JointKind::Universal { axis2 } => check_unit(&axis2, jl, "axis2")?,
        _ => {}
    }
    if !j.kind.is_scalar() {
        let what = j.kind.as_str();
        if j.flip || j.offset != 0.0 {
            return Err(Error::model(
                jl,
                format!("a {what} joint takes no flip or offset"),
            ));
        }
        if j.limits != Limits::default() {
            return Err(Error::model(jl, format!("a {what} joint takes no limits")));
        }
        if j.drive != Drive::default() {
            return Err(Error::model(jl, format!("a {what} joint takes no drive")));
        }
    }
    if let Some(m) = &j.mimic {
        if !j.kind.is_scalar() {
            return Err(Error::model(
                jl,
                format!("a {} joint cannot be a mimic joint", j.kind.as_str()),
            ));
        }
        if m.joint == i || m.joint >= p.joints.len() {
            return Err(Error::model(
                jl,
                format!("mimics joint {}, which is not another joint", m.joint + 1),
            ));
        }
        let followed = &p.joints[m.joint];
        if !followed.kind.is_scalar() || followed.mimic.is_some() {
            return Err(Error::model(
                jl,
                format!(
                    "mimics joint {} ({}), which is not a one-coordinate joint of its own",
                    m.joint + 1,
                    followed.name
                ),
            ));
        }
        if !m.multiplier.is_finite() || !m.offset.is_finite() {
            return Err(Error::model(
                jl,
                format!(
                    "mimic multiplier {} and offset {} must be finite",
                    m.multiplier, m.offset
                ),
            ));
        }
    }
    Ok(())
}

/// Validates `p`; with `physical_inertias` false, link inertias need only
/// pass [`check_inertial_values`].
pub(crate) fn validate(p: &ModelParts, physical_inertias: bool) -> Result<()> {
    if p.name.trim().is_empty() {
        return Err(Error::model("model", "name is empty"));
    }
    check_name("model", &p.name, false)?;
    if p.joints.is_empty() {
        return Err(Error::model("model", "has no joints"));
    }
    if p.links.len() != p.joints.len() {
        return Err(Error::model(
            "model",
            format!(
                "has {} joints but {} links (one link per joint)",
                p.joints.len(),
                p.links.len()
            ),
        ));
    }
    for (i, (j, l)) in p.joints.iter().zip(&p.links).enumerate() {
        let jl = format!("joint {} ({})", i + 1, j.name);
        if j.name.trim().is_empty() {
            return Err(Error::model(format!("joint {}", i + 1), "name is empty"));
        }
        check_name(&format!("joint {}", i + 1), &j.name, true)?;
        if p.joints[..i].iter().any(|o| o.name == j.name) {
            return Err(Error::model(jl, "name is used by an earlier joint"));
        }
        if let Some(parent) = j.parent {
            if parent >= i {
                return Err(Error::model(
                    jl,
                    format!(
                        "parent {} must come before the joint (tree order)",
                        parent + 1
                    ),
                ));
            }
        }
        check_pose(&j.t_parent_joint, &jl, "placement")?;
        check_unit(&j.axis, &jl, "axis")?;
        check_joint_model(p, i, &jl)?;
        if !j.offset.is_finite() {
            return Err(Error::model(
                jl,
                format!("offset is not finite ({})", j.offset),
            ));
        }
        if let Some((lo, hi)) = j.limits.position {
            if !lo.is_finite() || !hi.is_finite() {
                return Err(Error::model(
                    jl,
                    format!("position limits [{lo}, {hi}] are not finite"),
                ));
            }
            if lo > hi {
                return Err(Error::model(
                    jl,
                    format!("position limits [{lo}, {hi}]: lower is above upper"),
                ));
            }
        }
        for (what, v) in [("velocity", j.limits.velocity), ("effort", j.limits.effort)] {
            if let Some(v) = v {
                if !(v.is_finite() && v > 0.0) {
                    return Err(Error::model(
                        jl.clone(),
                        format!("{what} limit must be finite and > 0, got {v}"),
                    ));
                }
            }
        }
        let d = &j.drive;
        for (what, v) in [
            ("rotor_inertia", d.rotor_inertia),
            ("viscous", d.viscous),
            ("coulomb", d.coulomb),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::model(
                    jl.clone(),
                    format!("drive {what} must be finite and >= 0, got {v}"),
                ));
            }
        }
        if !(d.gear_ratio.is_finite() && d.gear_ratio != 0.0) {
            return Err(Error::model(
                jl,
                format!(
                    "drive gear_ratio must be finite and non-zero, got {}",
                    d.gear_ratio
                ),
            ));
        }
        let ll = format!("link {} ({})", i + 1, l.name);
        if l.name.trim().is_empty() {
            return Err(Error::model(format!("link {}", i + 1), "name is empty"));
        }
        check_name(&format!("link {}", i + 1), &l.name, false)?;
        if p.links[..i].iter().any(|o| o.name == l.name) {
            return Err(Error::model(ll, "name is used by an earlier link"));
        }
        check_pose(&l.t_joint_link, &ll, "link frame")?;
        if let Some(inertial) = &l.inertial {
            if physical_inertias {
                check_inertial(inertial, &ll)?;
            } else {
                check_inertial_values(inertial, &ll)?;
            }
        }
        check_visuals(&l.visuals, &ll)?;
    }
    check_visuals(&p.base_visuals, "base")?;
    for (k, f) in p.frames.iter().enumerate() {
        let fl = format!("frame {} ({})", k + 1, f.name);
        if f.name.trim().is_empty() {
            return Err(Error::model(format!("frame {}", k + 1), "name is empty"));
        }
        check_name(&format!("frame {}", k + 1), &f.name, false)?;
        if p.frames[..k].iter().any(|o| o.name == f.name) {
            return Err(Error::model(fl, "name is used by an earlier frame"));
        }
        if p.links.iter().any(|l| l.name == f.name) {
            return Err(Error::model(fl, "name is used by a link"));
        }
        if let Some(l) = f.link {
            if l >= p.links.len() {
                return Err(Error::model(fl, format!("link {} does not exist", l + 1)));
            }
        }
        check_pose(&f.t_link_frame, &fl, "pose")?;
    }
    finite_vec(&p.gravity, "model", "gravity")?;
    check_pose(&p.t_world_base, "model", "base transform")?;
    check_pose(&p.t_flange_tool, "model", "tool transform")?;
    if p.tool_link >= p.joints.len() {
        return Err(Error::model(
            "model",
            format!("tool link {} does not exist", p.tool_link + 1),
        ));
    }
    if let Some(task) = &p.task {
        check_task(task)?;
    }
    if let Some(payload) = &p.payload {
        check_inertial(payload, "payload")?;
    }
    Ok(())
}
