//! What a model looks like: default link shapes drawn from the kinematics,
//! and every link's (and the base's) meshes in its own frame, for viewers.
//! The shapes, meshes and their mass properties are [`crate::geometry`]'s.

use crate::error::Result;
use crate::geometry::{Shape, TriMesh, Visual};
use crate::math::{Mat3, Vec3};
use crate::model::{JointKind, Model};
use crate::spatial::{Se3, rotation_about};
use std::path::Path;

/// Sides of a tessellated cylinder or sphere in [`link_meshes`].
const SEGMENTS: usize = 32;

const PALETTE: [[f32; 3]; 8] = [
    [0.90, 0.49, 0.13],
    [0.20, 0.47, 0.75],
    [0.35, 0.70, 0.35],
    [0.80, 0.30, 0.35],
    [0.55, 0.42, 0.75],
    [0.95, 0.77, 0.25],
    [0.30, 0.68, 0.72],
    [0.60, 0.60, 0.62],
];

/// The default colour of link `i` (a palette of 8, repeating).
pub fn palette_color(i: usize) -> [f32; 3] {
    PALETTE[i % PALETTE.len()]
}

/// The rotation taking z onto the unit direction `d`.
fn z_onto(d: &Vec3) -> Mat3 {
    let z = Vec3::z();
    let c = z.dot(d).clamp(-1.0, 1.0);
    let axis = z.cross(d);
    if axis.norm() < 1e-12 {
        if c > 0.0 {
            Mat3::identity()
        } else {
            Se3::rot_x(std::f64::consts::PI).rotation
        }
    } else {
        rotation_about(&axis.normalize(), c.acos())
    }
}

/// A cylinder of `radius` from `p` to `q` (none when they coincide).
fn rod(p: &Vec3, q: &Vec3, radius: f64) -> Option<Visual> {
    let d = q - p;
    let length = d.norm();
    (length > 1e-9).then(|| Visual {
        shape: Shape::Cylinder { radius, length },
        origin: Se3::new(z_onto(&(d / length)), (p + q) / 2.0),
        color: None,
    })
}

/// The default shapes of every link, in link frames (one list per link).
///
/// Sizes follow the robot: `r` is 5 % of the longest offset between frames
/// (joint to link frame, link frame to child joint, flange to tool; 0.05 m
/// when all are zero). Each link gets a rod (radius `r`) from its joint to its
/// link frame (a D-H link's `a`, along its -x) and from its link frame to each
/// child joint (the child's `d`/`b`, along the child's axis), and a thinner rod
/// to the tool on the flange. At the joint, a D-H model (built from a D-H
/// table) gets a drum (radius `1.5 r`, length `2.5 r`, on the axis) for a
/// revolute joint, and for a prismatic one a carriage (a `3 r` cube) with a
/// ram (a box along the axis, as long as the joint's travel
/// `max - min`, `6 r` without limits) trailing behind it, so that the ram
/// covers the joint's stroke; any other model gets a sphere (radius `1.5 r`)
/// at each joint. The base has no shapes of its own.
pub fn default_visuals(model: &Model) -> Vec<Vec<Visual>> {
    let joints = model.joints();
    let links = model.links();
    let mut longest: f64 = 0.0;
    for (j, l) in joints.iter().zip(links) {
        longest = longest
            .max(j.t_parent_joint.translation.norm())
            .max(l.t_joint_link.translation.norm());
    }
    longest = longest.max(model.t_flange_tool().translation.norm());
    let r = if longest > 0.0 { 0.05 * longest } else { 0.05 };
    let dh = model.dh_table().is_some();
    let mut out = Vec::with_capacity(joints.len());
    for (i, (j, l)) in joints.iter().zip(links).enumerate() {
        let mut v = Vec::new();
        let t_link_joint = l.t_joint_link.inverse();
        let pj = t_link_joint.translation;
        let axis = (t_link_joint.rotation * j.axis).normalize();
        let on_axis = z_onto(&axis);
        if !dh {
            v.push(Visual {
                shape: Shape::Sphere { radius: 1.5 * r },
                origin: Se3::from_translation(pj),
                color: None,
            });
        } else {
            match j.kind {
                JointKind::Revolute => v.push(Visual {
                    shape: Shape::Cylinder {
                        radius: 1.5 * r,
                        length: 2.5 * r,
                    },
                    origin: Se3::new(on_axis, pj),
                    color: None,
                }),
                JointKind::Prismatic => {
                    let travel = j
                        .limits
                        .position
                        .map(|(lo, hi)| hi - lo)
                        .filter(|t| t.is_finite() && *t > 0.0)
                        .unwrap_or(6.0 * r);
                    v.push(Visual {
                        shape: Shape::Box {
                            size: Vec3::repeat(3.0 * r),
                        },
                        origin: Se3::new(on_axis, pj),
                        color: None,
                    });
                    // the body moves by sign * q along the axis; the ram trails
                    // behind. A joint on the base slides on a fixed rail instead
                    // (see [`default_base_visuals`]).
                    if j.parent.is_some() {
                        let back = axis * (-j.sign() * travel / 2.0);
                        v.push(Visual {
                            shape: Shape::Box {
                                size: Vec3::new(1.4 * r, 1.4 * r, travel),
                            },
                            origin: Se3::new(on_axis, pj + back),
                            color: None,
                        });
                    }
                }
                _ => v.push(Visual {
                    shape: Shape::Sphere { radius: 1.5 * r },
                    origin: Se3::from_translation(pj),
                    color: None,
                }),
            }
        }
        v.extend(rod(&pj, &Vec3::zeros(), r));
        for c in joints.iter().filter(|c| c.parent == Some(i)) {
            v.extend(rod(&Vec3::zeros(), &c.t_parent_joint.translation, r));
        }
        if i == model.tool_link() {
            v.extend(rod(
                &Vec3::zeros(),
                &model.t_flange_tool().translation,
                0.6 * r,
            ));
        }
        out.push(v);
    }
    out
}

/// Shapes fixed to the base, in the base frame: a rail under every prismatic
/// joint on the base (a D-H model's), along its axis over its whole travel
/// (its position limits, `6 r` without) plus the carriage, grey. Empty for
/// other models.
pub fn default_base_visuals(model: &Model) -> Vec<Visual> {
    if model.dh_table().is_none() {
        return Vec::new();
    }
    let mut longest: f64 = 0.0;
    for (j, l) in model.joints().iter().zip(model.links()) {
        longest = longest
            .max(j.t_parent_joint.translation.norm())
            .max(l.t_joint_link.translation.norm());
    }
    let r = if longest > 0.0 { 0.05 * longest } else { 0.05 };
    let mut out = Vec::new();
    for j in model
        .joints()
        .iter()
        .filter(|j| j.parent.is_none() && j.kind == JointKind::Prismatic)
    {
        // the motion values the joint reaches along its axis
        let (lo, hi) = match j.limits.position {
            Some((a, b)) if a.is_finite() && b.is_finite() => {
                let (va, vb) = (j.motion_value(a), j.motion_value(b));
                (va.min(vb), va.max(vb))
            }
            _ => (j.offset - 3.0 * r, j.offset + 3.0 * r),
        };
        let axis = j.axis.normalize();
        let mid = j
            .t_parent_joint
            .transform_point(&(axis * (0.5 * (lo + hi))));
        let rot = j.t_parent_joint.rotation * z_onto(&axis);
        out.push(Visual {
            shape: Shape::Box {
                size: Vec3::new(1.8 * r, 1.8 * r, hi - lo + 3.0 * r),
            },
            origin: Se3::new(rot, mid),
            color: Some([0.55, 0.57, 0.6]),
        });
    }
    out
}

/// The base's shapes tessellated, in the base frame, with colours: the
/// model's [`Model::base_visuals`], or [`default_base_visuals`] when it has
/// none. Relative mesh paths are taken as they are (see [`base_meshes_in`]).
///
/// Errors: an invalid shape, or a mesh file that cannot be read.
pub fn base_meshes(model: &Model) -> Result<Vec<(TriMesh, [f32; 3])>> {
    base_meshes_in(model, None)
}

/// [`base_meshes`] with relative mesh paths resolved against `base_dir`
/// (the model file's directory) when given.
///
/// Errors: an invalid shape, or a mesh file that cannot be read.
pub fn base_meshes_in(model: &Model, base_dir: Option<&Path>) -> Result<Vec<(TriMesh, [f32; 3])>> {
    let derived;
    let visuals = if model.base_visuals().is_empty() {
        derived = default_base_visuals(model);
        derived.as_slice()
    } else {
        model.base_visuals()
    };
    visuals
        .iter()
        .map(|v| {
            Ok((
                v.shape
                    .tessellate_in(SEGMENTS, base_dir)?
                    .transformed(&v.origin),
                v.color.unwrap_or([0.55, 0.57, 0.6]),
            ))
        })
        .collect()
}

/// Every link's shapes (its visuals, or [`default_visuals`] when it has none)
/// tessellated and moved into the link frame, each with its colour (the
/// visual's, else [`palette_color`] of the link). Relative mesh paths are
/// resolved against `base_dir` (the model file's directory) when given.
///
/// Errors: an invalid shape, or a mesh file that cannot be read.
#[allow(clippy::type_complexity)] // the signature the viewer code is written against
pub fn link_meshes(
    model: &Model,
    base_dir: Option<&Path>,
) -> Result<Vec<Vec<(TriMesh, [f32; 3])>>> {
    let defaults = if model.links().iter().any(|l| l.visuals.is_empty()) {
        default_visuals(model)
    } else {
        Vec::new()
    };
    let mut out = Vec::with_capacity(model.links().len());
    for (i, l) in model.links().iter().enumerate() {
        let visuals = if l.visuals.is_empty() {
            defaults.get(i).map(Vec::as_slice).unwrap_or_default()
        } else {
            l.visuals.as_slice()
        };
        let mut meshes = Vec::with_capacity(visuals.len());
        for v in visuals {
            let mesh = v.shape.tessellate_in(SEGMENTS, base_dir)?;
            meshes.push((
                mesh.transformed(&v.origin),
                v.color.unwrap_or_else(|| palette_color(i)),
            ));
        }
        out.push(meshes);
    }
    Ok(out)
}
