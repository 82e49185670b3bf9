//! The TOML model format (documented in `docs/model-format.md`): reading with
//! precise errors (file, line, key path, nearest valid key), and lossless
//! writing (`parse_model_str(&model_to_toml(&m))` equals `m`).
//!
//! Two forms: with a `[dh]` table, the `[[joints]]` are D-H rows (standard or
//! modified) and the model is built by [`DhTable::to_model`]; without it, each
//! joint is placed explicitly in its parent's link frame (the general tree
//! form, like URDF) and the model is built by [`Model::from_parts`].

use crate::error::{Error, Result};
use crate::geometry::{Shape, Visual, visuals_inertial};
use crate::math::{Mat3, Vec3};
use crate::model::dh::DhExtras;
use crate::model::{
    DhConvention, DhRow, DhTable, Drive, Frame, Inertial, Joint, JointKind, Limits, Link, Mimic,
    Model, ModelParts, TaskCoord, TaskEntry, TaskSpace,
};
use crate::spatial::{Rpy, Se3};
use crate::units::{self, Dimension};
use std::fmt::Write as _;
use std::ops::Range;
use std::path::Path;
use toml::Spanned;
use toml::de::{DeArray, DeTable, DeValue};

type Val<'i> = Spanned<DeValue<'i>>;

const ROOT_KEYS: &[&str] = &[
    "name",
    "description",
    "source",
    "gravity",
    "base",
    "tool",
    "tool_link",
    "dh",
    "joints",
    "task_space",
    "payload",
    "frames",
    "base_visual",
];
const FRAME_KEYS: &[&str] = &["name", "link", "origin"];
const DH_KEYS: &[&str] = &["convention"];
const DH_JOINT_KEYS: &[&str] = &[
    "name", "link", "type", "a", "alpha", "d", "theta", "offset", "flip", "limits", "inertial",
    "drive", "visual",
];
const TREE_JOINT_KEYS: &[&str] = &[
    "name",
    "link",
    "type",
    "parent",
    "origin",
    "axis",
    "link_frame",
    "offset",
    "flip",
    "limits",
    "inertial",
    "drive",
    "visual",
    "pitch",
    "axis2",
    "mimic",
];
const MIMIC_KEYS: &[&str] = &["joint", "multiplier", "offset"];
/// The joint types of the general form, in the order messages list them.
const JOINT_TYPES: &[&str] = &[
    "revolute",
    "prismatic",
    "helical",
    "universal",
    "spherical",
    "planar",
    "free_flyer",
    "translation",
];
const VISUAL_KEYS: &[&str] = &[
    "type", "size", "radius", "length", "file", "scale", "origin", "color",
];
const POSE_KEYS: &[&str] = &["xyz", "rpy", "rotation"];
const DRIVE_KEYS: &[&str] = &["rotor_inertia", "gear_ratio", "viscous", "coulomb"];
const LIMIT_KEYS: &[&str] = &["position", "velocity", "effort"];
const INERTIAL_KEYS: &[&str] = &["mass", "com", "inertia", "frame", "density"];
const INERTIA_KEYS: &[&str] = &["xx", "yy", "zz", "xy", "xz", "yz", "yx", "zx", "zy"];
/// How far from orthonormal a `rotation` matrix may be (as model validation).
const ROTATION_TOL: f64 = 1e-9;
const ANGLE_COORD_KEYS: &[&str] = &["type", "axis", "reference", "tool_axis"];
const POSITION_COORD_KEYS: &[&str] = &["type", "axis"];

/// The valid key nearest to a mistyped one: within a small edit distance
/// ([`units::nearest`]), or else the only key that the typed one (3 letters
/// or more) begins (`gear` for `gear_ratio`).
fn nearest_key<'k>(key: &str, allowed: &[&'k str]) -> Option<&'k str> {
    units::nearest(key, allowed.iter().copied()).or_else(|| {
        if key.chars().count() < 3 {
            return None;
        }
        let mut longer = allowed.iter().filter(|a| a.starts_with(key));
        match (longer.next(), longer.next()) {
            (Some(a), None) => Some(*a),
            _ => None,
        }
    })
}

/// The text being read, for error positions.
struct Ctx<'a> {
    file: &'a str,
    text: &'a str,
    /// Directory that relative mesh paths are resolved against.
    base_dir: Option<&'a Path>,
}

impl Ctx<'_> {
    fn line(&self, span: &Range<usize>) -> usize {
        let end = span.start.min(self.text.len());
        self.text.as_bytes()[..end]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1
    }
    /// A value as written in the file (`"170 deg"` with its quotes, `0.5`), for messages.
    fn source(&self, v: &Val) -> &str {
        self.text.get(v.span()).map_or("", str::trim)
    }
    fn err(&self, span: Option<&Range<usize>>, msg: impl Into<String>) -> Error {
        Error::Parse {
            file: self.file.to_string(),
            line: span.map(|s| self.line(s)),
            msg: msg.into(),
        }
    }
}

/// A table of the document with its key path (`joints[2].inertial`).
struct Tab<'a, 'i> {
    ctx: &'a Ctx<'a>,
    path: String,
    map: &'a DeTable<'i>,
    span: Option<Range<usize>>,
}

fn quantity_msg(e: Error) -> String {
    match e {
        Error::Quantity { msg, .. } => msg,
        other => other.to_string(),
    }
}

impl<'a, 'i> Tab<'a, 'i> {
    fn key_path(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.path)
        }
    }

    fn where_(&self) -> String {
        if self.path.is_empty() {
            "at the top level".to_string()
        } else {
            format!("in {}", self.path)
        }
    }

    /// Rejects keys outside `allowed`; `hint` may explain a known misplaced key.
    fn check_keys(&self, allowed: &[&str], hint: impl Fn(&str) -> Option<String>) -> Result<()> {
        for (k, _) in self.map.iter() {
            let key: &str = k.get_ref();
            if allowed.contains(&key) {
                continue;
            }
            // the nearest valid key when it is a plausible typo, and always
            // the accepted keys (the near one may not be the one meant)
            let accepted = format!(" (accepted: {})", allowed.join(", "));
            let extra = match hint(key) {
                Some(h) => format!("; {h}"),
                None if !self.path.is_empty() && ROOT_KEYS.contains(&key) => format!(
                    "; \"{key}\" is a top-level key, and top-level keys must come before the first [table] header{accepted}"
                ),
                None => match nearest_key(key, allowed) {
                    Some(s) => format!("; did you mean \"{s}\"?{accepted}"),
                    None => accepted,
                },
            };
            return Err(self.ctx.err(
                Some(&k.span()),
                format!("unknown key \"{key}\" {}{extra}", self.where_()),
            ));
        }
        Ok(())
    }

    fn get(&self, key: &str) -> Option<&'a Val<'i>> {
        self.map.get(key)
    }

    fn missing(&self, key: &str, what: &str) -> Error {
        let prefix = if self.path.is_empty() {
            String::new()
        } else {
            format!("{}: ", self.path)
        };
        self.ctx.err(
            self.span.as_ref(),
            format!("{prefix}missing required key \"{key}\" ({what})"),
        )
    }

    fn wrong_type(&self, key: &str, v: &Val<'i>, expected: &str) -> Error {
        self.ctx.err(
            Some(&v.span()),
            format!(
                "{}: expected {expected}, found {}",
                self.key_path(key),
                v.get_ref().type_str()
            ),
        )
    }

    fn string(&self, key: &str) -> Result<Option<String>> {
        match self.get(key) {
            None => Ok(None),
            Some(v) => match v.get_ref() {
                DeValue::String(s) => Ok(Some(s.to_string())),
                _ => Err(self.wrong_type(key, v, "a string")),
            },
        }
    }

    fn req_string(&self, key: &str, what: &str) -> Result<String> {
        self.string(key)?.ok_or_else(|| self.missing(key, what))
    }

    fn bool(&self, key: &str) -> Result<Option<bool>> {
        match self.get(key) {
            None => Ok(None),
            Some(v) => match v.get_ref() {
                DeValue::Boolean(b) => Ok(Some(*b)),
                _ => Err(self.wrong_type(key, v, "true or false")),
            },
        }
    }

    fn quantity(&self, key: &str, dim: Dimension) -> Result<Option<f64>> {
        self.get(key)
            .map(|v| quantity(self.ctx, &self.key_path(key), v, dim))
            .transpose()
    }

    fn array(&self, key: &str) -> Result<Option<&'a DeArray<'i>>> {
        match self.get(key) {
            None => Ok(None),
            Some(v) => match v.get_ref() {
                DeValue::Array(a) => Ok(Some(a)),
                _ => Err(self.wrong_type(key, v, "an array")),
            },
        }
    }

    fn vec3(&self, key: &str, dim: Dimension) -> Result<Option<Vec3>> {
        match self.get(key) {
            None => Ok(None),
            Some(v) => vec3(self.ctx, &self.key_path(key), v, dim).map(Some),
        }
    }

    fn req_vec3(&self, key: &str, dim: Dimension, what: &str) -> Result<Vec3> {
        self.vec3(key, dim)?.ok_or_else(|| self.missing(key, what))
    }

    fn table(&self, key: &str) -> Result<Option<Tab<'a, 'i>>> {
        match self.get(key) {
            None => Ok(None),
            Some(v) => match v.get_ref() {
                DeValue::Table(t) => Ok(Some(Tab {
                    ctx: self.ctx,
                    path: self.key_path(key),
                    map: t,
                    span: Some(v.span()),
                })),
                _ => Err(self.wrong_type(key, v, "a table")),
            },
        }
    }

    /// A transform `{ xyz = [...], rpy = [...] }` or `{ xyz, rotation = [[..], [..], [..]] }`.
    fn pose(&self, key: &str) -> Result<Option<Se3>> {
        let Some(t) = self.table(key)? else {
            return Ok(None);
        };
        t.check_keys(POSE_KEYS, |_| None)?;
        let xyz = t
            .vec3("xyz", Dimension::Length)?
            .unwrap_or_else(Vec3::zeros);
        let rpy = t.vec3("rpy", Dimension::Angle)?;
        let rotation = match (rpy, t.get("rotation")) {
            (Some(_), Some(v)) => {
                return Err(self.ctx.err(
                    Some(&v.span()),
                    format!("{}: give either rpy or rotation, not both", t.path),
                ));
            }
            (Some(a), None) => Rpy {
                roll: a.x,
                pitch: a.y,
                yaw: a.z,
            }
            .to_rotation(),
            (None, Some(v)) => {
                let rows_path = t.key_path("rotation");
                let bad = || {
                    self.ctx.err(
                        Some(&v.span()),
                        format!("{rows_path}: expected 3 rows of 3 numbers"),
                    )
                };
                let DeValue::Array(rows) = v.get_ref() else {
                    return Err(bad());
                };
                if rows.len() != 3 {
                    return Err(bad());
                }
                let mut m = Mat3::zeros();
                for (i, row) in rows.iter().enumerate() {
                    let r = vec3(
                        self.ctx,
                        &format!("{rows_path}[{}]", i + 1),
                        row,
                        Dimension::Dimensionless,
                    )?;
                    for j in 0..3 {
                        m[(i, j)] = r[j];
                    }
                }
                let off = (m.transpose() * m - Mat3::identity()).abs().max();
                let det = m.determinant();
                if off > ROTATION_TOL || det <= 0.0 {
                    return Err(self.ctx.err(
                        Some(&v.span()),
                        format!(
                            "{rows_path}: not a proper rotation (|R^T R - I| = {off:.2e}, det = {det:.6}); the rows must be orthonormal to 1e-9 with determinant +1"
                        ),
                    ));
                }
                m
            }
            (None, None) => Mat3::identity(),
        };
        Ok(Some(Se3::new(rotation, xyz)))
    }
}

/// A number (bare = SI) or a string with units.
fn quantity(ctx: &Ctx, path: &str, v: &Val, dim: Dimension) -> Result<f64> {
    let text: String = match v.get_ref() {
        DeValue::String(s) => s.to_string(),
        DeValue::Float(f) => f.as_str().replace('_', ""),
        DeValue::Integer(i) if i.radix() == 10 => i.as_str().replace('_', ""),
        DeValue::Integer(i) => match i64::from_str_radix(i.as_str(), i.radix()) {
            Ok(n) => format_int(n),
            Err(_) => return Err(ctx.err(Some(&v.span()), format!("{path}: integer out of range"))),
        },
        other if dim == Dimension::Dimensionless => {
            return Err(ctx.err(
                Some(&v.span()),
                format!("{path}: expected a number, found {}", other.type_str()),
            ));
        }
        other => {
            return Err(ctx.err(
                Some(&v.span()),
                format!(
                    "{path}: expected {} (a number, or a string with a unit such as \"{}\"), found {}",
                    dim.name(),
                    units::example(dim),
                    other.type_str()
                ),
            ));
        }
    };
    units::parse(&text, dim)
        .map_err(|e| ctx.err(Some(&v.span()), format!("{path}: {}", quantity_msg(e))))
}

fn format_int(n: i64) -> String {
    n.to_string()
}

fn vec3(ctx: &Ctx, path: &str, v: &Val, dim: Dimension) -> Result<Vec3> {
    let DeValue::Array(a) = v.get_ref() else {
        return Err(ctx.err(
            Some(&v.span()),
            format!(
                "{path}: expected an array of 3 values, each {}, found {}",
                dim.name(),
                v.get_ref().type_str()
            ),
        ));
    };
    if a.len() != 3 {
        return Err(ctx.err(
            Some(&v.span()),
            format!("{path}: expected 3 values, found {}", a.len()),
        ));
    }
    let mut out = Vec3::zeros();
    for (k, item) in a.iter().enumerate() {
        out[k] = quantity(ctx, &format!("{path}[{}]", k + 1), item, dim)?;
    }
    Ok(out)
}

fn joint_dim(kind: JointKind) -> Dimension {
    crate::io::values::joint_dimension(kind)
}

fn rate_dims(kind: JointKind) -> (Dimension, Dimension) {
    match kind {
        JointKind::Prismatic => (Dimension::LinearVelocity, Dimension::Force),
        _ => (Dimension::AngularVelocity, Dimension::Torque),
    }
}

/// The common part of a `[[joints]]` entry.
struct JointCommon {
    name: String,
    link: String,
    kind: JointKind,
    flip: bool,
    offset: f64,
    limits: Limits,
    inertial: Option<Inertial>,
    drive: Drive,
    visuals: Vec<Visual>,
}

/// The joint type: `"revolute"` or `"prismatic"` in a D-H table (`dh`),
/// any of [`JOINT_TYPES`] in the general form, with a helical joint's
/// `pitch` (a length per radian) and a universal joint's `axis2`.
fn joint_kind(t: &Tab, dh: bool) -> Result<JointKind> {
    let allowed: &[&str] = if dh { &JOINT_TYPES[..2] } else { JOINT_TYPES };
    let expected = if dh {
        "\"revolute\" or \"prismatic\"".to_string()
    } else {
        let quoted: Vec<String> = allowed.iter().map(|k| format!("\"{k}\"")).collect();
        format!("one of {}", quoted.join(", "))
    };
    let v = t.get("type").ok_or_else(|| t.missing("type", &expected))?;
    let s = t.req_string("type", &expected)?;
    let kind = match s.as_str() {
        "revolute" => JointKind::Revolute,
        "prismatic" => JointKind::Prismatic,
        "helical" if !dh => JointKind::Helical {
            pitch: t.quantity("pitch", Dimension::Length)?.ok_or_else(|| {
                t.missing("pitch", "the translation per radian of a helical joint")
            })?,
        },
        "universal" if !dh => JointKind::Universal {
            axis2: t.req_vec3(
                "axis2",
                Dimension::Dimensionless,
                "the universal joint's second axis [x, y, z]",
            )?,
        },
        "spherical" if !dh => JointKind::Spherical,
        "planar" if !dh => JointKind::Planar,
        "free_flyer" | "floating" if !dh => JointKind::FreeFlyer,
        "translation" if !dh => JointKind::Translation,
        other => {
            let hint = if dh && JOINT_TYPES.contains(&other) {
                format!("; a {other} joint needs the general form (a file without [dh])")
            } else {
                units::nearest(other, allowed.iter().copied())
                    .map(|h| format!("; did you mean \"{h}\"?"))
                    .unwrap_or_default()
            };
            return Err(t.ctx.err(
                Some(&v.span()),
                format!(
                    "{}: expected {expected}, found \"{other}\"{hint}",
                    t.key_path("type")
                ),
            ));
        }
    };
    for (key, applies) in [
        ("pitch", matches!(kind, JointKind::Helical { .. })),
        ("axis2", matches!(kind, JointKind::Universal { .. })),
    ] {
        if let (false, Some(v)) = (applies, t.get(key)) {
            return Err(t.ctx.err(
                Some(&v.span()),
                format!(
                    "{}: a {} joint has no {key}",
                    t.key_path(key),
                    kind.as_str()
                ),
            ));
        }
    }
    Ok(kind)
}

fn limits(t: &Tab, kind: JointKind) -> Result<Limits> {
    let Some(l) = t.table("limits")? else {
        return Ok(Limits::default());
    };
    l.check_keys(LIMIT_KEYS, |_| None)?;
    let position = match l.array("position")? {
        None => None,
        Some(a) => {
            let path = l.key_path("position");
            if a.len() != 2 {
                let v = l.get("position").map(|v| v.span());
                return Err(t.ctx.err(
                    v.as_ref(),
                    format!("{path}: expected [min, max], found {} values", a.len()),
                ));
            }
            let lo = quantity(t.ctx, &format!("{path}[1]"), &a[0], joint_dim(kind))?;
            let hi = quantity(t.ctx, &format!("{path}[2]"), &a[1], joint_dim(kind))?;
            if lo > hi {
                return Err(t.ctx.err(
                    Some(&a[0].span()),
                    format!(
                        "{path}: min {} is above max {} (give [min, max])",
                        t.ctx.source(&a[0]),
                        t.ctx.source(&a[1])
                    ),
                ));
            }
            Some((lo, hi))
        }
    };
    let (vel, eff) = rate_dims(kind);
    let positive = |key: &str, dim: Dimension| -> Result<Option<f64>> {
        let v = l.quantity(key, dim)?;
        match (v, l.get(key)) {
            (Some(x), Some(val)) if x <= 0.0 => Err(t.ctx.err(
                Some(&val.span()),
                format!(
                    "{}: must be > 0, got {} (leave it out for no limit)",
                    l.key_path(key),
                    t.ctx.source(val)
                ),
            )),
            _ => Ok(v),
        }
    };
    Ok(Limits {
        position,
        velocity: positive("velocity", vel)?,
        effort: positive("effort", eff)?,
    })
}

fn inertial(t: &Tab, visuals: &[Visual]) -> Result<Option<Inertial>> {
    match t.table("inertial")? {
        Some(it) => inertial_table(&it, true, visuals).map(Some),
        None => Ok(None),
    }
}

/// `[[joints.visual]]` entries.
fn visuals(t: &Tab) -> Result<Vec<Visual>> {
    visuals_at(t, "visual")
}

/// The array of visual tables at `key` (`[[joints.visual]]`, `[[base_visual]]`).
fn visuals_at(t: &Tab, key: &str) -> Result<Vec<Visual>> {
    let Some(v) = t.get(key) else {
        return Ok(Vec::new());
    };
    let DeValue::Array(items) = v.get_ref() else {
        return Err(t.wrong_type(key, v, "an array of visual tables"));
    };
    let mut out = Vec::with_capacity(items.len());
    for (k, item) in items.iter().enumerate() {
        let path = format!("{}[{}]", t.key_path(key), k + 1);
        let DeValue::Table(map) = item.get_ref() else {
            return Err(t.ctx.err(
                Some(&item.span()),
                format!(
                    "{path}: expected a table, found {}",
                    item.get_ref().type_str()
                ),
            ));
        };
        let vt = Tab {
            ctx: t.ctx,
            path,
            map,
            span: Some(item.span()),
        };
        out.push(visual(&vt)?);
    }
    Ok(out)
}

fn visual(vt: &Tab) -> Result<Visual> {
    vt.check_keys(VISUAL_KEYS, |_| None)?;
    let kinds = "\"box\", \"cylinder\", \"sphere\" or \"mesh\"";
    let ty = vt.req_string("type", kinds)?;
    let own: &[&str] = match ty.as_str() {
        "box" => &["size"],
        "cylinder" => &["radius", "length"],
        "sphere" => &["radius"],
        "mesh" => &["file", "scale"],
        other => {
            let span = vt.get("type").map(|v| v.span());
            let hint = units::nearest(other, ["box", "cylinder", "sphere", "mesh"])
                .map(|h| format!("; did you mean \"{h}\"?"))
                .unwrap_or_default();
            return Err(vt.ctx.err(
                span.as_ref(),
                format!(
                    "{}: expected {kinds}, found \"{other}\"{hint}",
                    vt.key_path("type")
                ),
            ));
        }
    };
    for key in ["size", "radius", "length", "file", "scale"] {
        if let (Some(v), false) = (vt.get(key), own.contains(&key)) {
            return Err(vt.ctx.err(
                Some(&v.span()),
                format!(
                    "{}: a {ty} has no \"{key}\" (it takes {})",
                    vt.key_path(key),
                    own.join(", ")
                ),
            ));
        }
    }
    let len = |key: &str| -> Result<f64> {
        vt.quantity(key, Dimension::Length)?
            .ok_or_else(|| vt.missing(key, "a length"))
    };
    let shape = match ty.as_str() {
        "box" => Shape::Box {
            size: vt.req_vec3("size", Dimension::Length, "edge lengths [x, y, z]")?,
        },
        "cylinder" => Shape::Cylinder {
            radius: len("radius")?,
            length: len("length")?,
        },
        "sphere" => Shape::Sphere {
            radius: len("radius")?,
        },
        _ => {
            let scale = match vt.get("scale") {
                None => 1.0,
                Some(v) => match v.get_ref() {
                    DeValue::String(s) => units::parse(&format!("1 {s}"), Dimension::Length)
                        .map_err(|e| {
                            vt.ctx.err(
                                Some(&v.span()),
                                format!(
                                    "{}: expected a number or a length unit such as \"mm\": {}",
                                    vt.key_path("scale"),
                                    quantity_msg(e)
                                ),
                            )
                        })?,
                    _ => quantity(vt.ctx, &vt.key_path("scale"), v, Dimension::Dimensionless)?,
                },
            };
            Shape::Mesh {
                path: vt.req_string("file", "the STL file, relative to the model file")?,
                scale,
            }
        }
    };
    if let Err(e) = shape.validate() {
        return Err(vt.ctx.err(vt.span.as_ref(), format!("{}: {e}", vt.path)));
    }
    let color = match vt.get("color") {
        None => None,
        Some(v) => {
            let c = vec3(vt.ctx, &vt.key_path("color"), v, Dimension::Dimensionless)?;
            if c.iter().any(|x| !(0.0..=1.0).contains(x)) {
                return Err(vt.ctx.err(
                    Some(&v.span()),
                    format!(
                        "{}: each of r, g, b must be in [0, 1]",
                        vt.key_path("color")
                    ),
                ));
            }
            Some([c.x as f32, c.y as f32, c.z as f32])
        }
    };
    Ok(Visual {
        shape,
        origin: vt.pose("origin")?.unwrap_or_else(Se3::identity),
        color,
    })
}

/// `drive = { rotor_inertia, gear_ratio, viscous, coulomb }`, all optional.
fn drive(t: &Tab, kind: JointKind) -> Result<Drive> {
    let Some(d) = t.table("drive")? else {
        return Ok(Drive::default());
    };
    d.check_keys(DRIVE_KEYS, |_| None)?;
    let (rotor, force) = match kind {
        JointKind::Prismatic => (Dimension::Mass, Dimension::Force),
        _ => (Dimension::Inertia, Dimension::Torque),
    };
    let def = Drive::default();
    Ok(Drive {
        rotor_inertia: d
            .quantity("rotor_inertia", rotor)?
            .unwrap_or(def.rotor_inertia),
        gear_ratio: d
            .quantity("gear_ratio", Dimension::Dimensionless)?
            .unwrap_or(def.gear_ratio),
        viscous: d
            .quantity("viscous", Dimension::Dimensionless)?
            .unwrap_or(def.viscous),
        coulomb: d.quantity("coulomb", force)?.unwrap_or(def.coulomb),
    })
}

/// An inertial table; `inertia` may be left out (a point mass) unless `inertia_required`.
fn inertial_table(it: &Tab, inertia_required: bool, visuals: &[Visual]) -> Result<Inertial> {
    it.check_keys(INERTIAL_KEYS, |_| None)?;
    let from_geometry = matches!(
        it.get("inertia").map(|v| v.get_ref()),
        Some(DeValue::String(s)) if s.as_ref() == "from geometry"
    );
    let density = it.quantity("density", Dimension::Density)?;
    if from_geometry {
        for key in ["mass", "com", "frame"] {
            if let Some(v) = it.get(key) {
                return Err(it.ctx.err(
                    Some(&v.span()),
                    format!("{}: with inertia = \"from geometry\" the mass properties come from the visuals and density", it.key_path(key)),
                ));
            }
        }
        let density = density.ok_or_else(|| it.missing("density", "e.g. \"2700 kg/m^3\""))?;
        return visuals_inertial(visuals, density, it.ctx.base_dir).map_err(|e| {
            it.ctx
                .err(it.span.as_ref(), format!("{}: from geometry: {e}", it.path))
        });
    }
    if let Some(v) = it.get("density") {
        return Err(it.ctx.err(
            Some(&v.span()),
            format!(
                "{}: density is only used with inertia = \"from geometry\"",
                it.key_path("density")
            ),
        ));
    }
    let mass = it
        .quantity("mass", Dimension::Mass)?
        .ok_or_else(|| it.missing("mass", "kg"))?;
    let com = it.req_vec3("com", Dimension::Length, "centre of mass [x, y, z]")?;
    let Some(tensor) = it.table("inertia")? else {
        if inertia_required {
            return Err(it.missing("inertia", "{ xx, yy, zz, xy, xz, yz }"));
        }
        return Ok(Inertial::point_mass(mass, com));
    };
    tensor.check_keys(INERTIA_KEYS, |_| None)?;
    let q = |k: &str| tensor.quantity(k, Dimension::Inertia);
    let req = |k: &str| q(k)?.ok_or_else(|| tensor.missing(k, "kg m^2"));
    let (xx, yy, zz) = (req("xx")?, req("yy")?, req("zz")?);
    let xy = q("xy")?.unwrap_or(0.0);
    let xz = q("xz")?.unwrap_or(0.0);
    let yz = q("yz")?.unwrap_or(0.0);
    let yx = q("yx")?.unwrap_or(xy);
    let zx = q("zx")?.unwrap_or(xz);
    let zy = q("zy")?.unwrap_or(yz);
    let inertia = Mat3::new(xx, xy, xz, yx, yy, yz, zx, zy, zz);
    Ok(match it.pose("frame")? {
        Some(t_link_c) => Inertial::from_frame(mass, com, inertia, &t_link_c),
        None => Inertial { mass, com, inertia },
    })
}

fn joint_common(t: &Tab, index: usize, dh: bool) -> Result<JointCommon> {
    let name = t.req_string("name", "the joint's name")?;
    let kind = joint_kind(t, dh)?;
    let visuals = visuals(t)?;
    Ok(JointCommon {
        name,
        link: t
            .string("link")?
            .unwrap_or_else(|| format!("link{}", index + 1)),
        kind,
        flip: t.bool("flip")?.unwrap_or(false),
        offset: t.quantity("offset", joint_dim(kind))?.unwrap_or(0.0),
        limits: limits(t, kind)?,
        inertial: inertial(t, &visuals)?,
        drive: drive(t, kind)?,
        visuals,
    })
}

fn dh_joint(t: &Tab, index: usize) -> Result<DhRow> {
    t.check_keys(DH_JOINT_KEYS, |k| match k {
        "parent" | "origin" | "axis" | "link_frame" => Some(format!(
            "\"{k}\" belongs to the general form (a file without [dh]); a D-H joint is placed by a, alpha, d and theta"
        )),
        _ => None,
    })?;
    let c = joint_common(t, index, true)?;
    let (var, constant) = match c.kind {
        JointKind::Prismatic => ("d", "theta"),
        _ => ("theta", "d"),
    };
    if let Some(v) = t.get(var) {
        return Err(t.ctx.err(
            Some(&v.span()),
            format!(
                "{}: {var} is the variable of a {} joint; give its constant part as offset (and {constant} for the fixed column)",
                t.key_path(var),
                c.kind.as_str()
            ),
        ));
    }
    let fixed = t
        .quantity(
            constant,
            if constant == "d" {
                Dimension::Length
            } else {
                Dimension::Angle
            },
        )?
        .unwrap_or(0.0);
    let (d, theta) = match c.kind {
        JointKind::Prismatic => (c.offset, fixed),
        _ => (fixed, c.offset),
    };
    Ok(DhRow {
        joint_name: c.name,
        link_name: c.link,
        kind: c.kind,
        a: t.quantity("a", Dimension::Length)?.unwrap_or(0.0),
        alpha: t.quantity("alpha", Dimension::Angle)?.unwrap_or(0.0),
        d,
        theta,
        flip: c.flip,
        limits: c.limits,
        inertial: c.inertial,
        drive: c.drive,
        visuals: c.visuals,
    })
}

fn tree_joint(t: &Tab, index: usize, earlier: &[Joint]) -> Result<(Joint, Link)> {
    t.check_keys(TREE_JOINT_KEYS, |k| match k {
        "a" | "alpha" | "d" | "theta" => Some(format!(
            "\"{k}\" is a D-H parameter and needs a [dh] table with the convention"
        )),
        _ => None,
    })?;
    let c = joint_common(t, index, false)?;
    let parent = match t.string("parent")? {
        None => None,
        Some(p) => match earlier.iter().position(|j| j.name == p) {
            Some(i) => Some(i),
            None => {
                let span = t.get("parent").map(|v| v.span());
                let names: Vec<&str> = earlier.iter().map(|j| j.name.as_str()).collect();
                let hint = units::nearest(&p, names.iter().copied())
                    .map(|h| format!("; did you mean \"{h}\"?"))
                    .unwrap_or_default();
                return Err(t.ctx.err(
                    span.as_ref(),
                    format!(
                        "{}: no earlier joint is called \"{p}\"{hint} (a parent must be listed before its children; omit parent for a joint on the base)",
                        t.key_path("parent")
                    ),
                ));
            }
        },
    };
    let has_axis = matches!(
        c.kind,
        JointKind::Revolute
            | JointKind::Prismatic
            | JointKind::Helical { .. }
            | JointKind::Universal { .. }
    );
    let axis = if has_axis {
        t.req_vec3(
            "axis",
            Dimension::Dimensionless,
            "the unit joint axis [x, y, z] in the joint frame",
        )?
    } else {
        if let Some(v) = t.get("axis") {
            return Err(t.ctx.err(
                Some(&v.span()),
                format!(
                    "{}: a {} joint has no axis (it moves in its joint frame's axes)",
                    t.key_path("axis"),
                    c.kind.as_str()
                ),
            ));
        }
        Vec3::z()
    };
    let mimic = match t.table("mimic")? {
        None => None,
        Some(m) => {
            m.check_keys(MIMIC_KEYS, |_| None)?;
            let followed = m.req_string("joint", "the name of the joint it follows")?;
            let Some(index) = earlier.iter().position(|j| j.name == followed) else {
                let span = m.get("joint").map(|v| v.span());
                return Err(t.ctx.err(
                    span.as_ref(),
                    format!(
                        "{}: no earlier joint is called \"{followed}\" (a mimic joint follows a joint listed before it)",
                        m.key_path("joint")
                    ),
                ));
            };
            Some(Mimic {
                joint: index,
                multiplier: m
                    .quantity("multiplier", Dimension::Dimensionless)?
                    .unwrap_or(1.0),
                offset: m.quantity("offset", joint_dim(c.kind))?.unwrap_or(0.0),
            })
        }
    };
    let joint = Joint {
        name: c.name,
        kind: c.kind,
        parent,
        t_parent_joint: t.pose("origin")?.unwrap_or_else(Se3::identity),
        axis,
        flip: c.flip,
        offset: c.offset,
        limits: c.limits,
        drive: c.drive,
        mimic,
    };
    let link = Link {
        name: c.link,
        t_joint_link: t.pose("link_frame")?.unwrap_or_else(Se3::identity),
        inertial: c.inertial,
        visuals: c.visuals,
    };
    Ok((joint, link))
}

/// `[[frames]]` entries: `name`, `link` (a link name; omitted for the base)
/// and `origin`, resolved against the model's link names.
fn frames(root: &Tab, link_names: &[&str]) -> Result<Vec<Frame>> {
    let Some(v) = root.get("frames") else {
        return Ok(Vec::new());
    };
    let DeValue::Array(items) = v.get_ref() else {
        return Err(root.wrong_type("frames", v, "[[frames]] entries"));
    };
    let mut out = Vec::with_capacity(items.len());
    for (k, item) in items.iter().enumerate() {
        let path = format!("frames[{}]", k + 1);
        let DeValue::Table(map) = item.get_ref() else {
            return Err(root.ctx.err(
                Some(&item.span()),
                format!(
                    "{path}: expected a table, found {}",
                    item.get_ref().type_str()
                ),
            ));
        };
        let ft = Tab {
            ctx: root.ctx,
            path,
            map,
            span: Some(item.span()),
        };
        ft.check_keys(FRAME_KEYS, |_| None)?;
        let name = ft.req_string("name", "the frame's name")?;
        let link = match ft.string("link")? {
            None => None,
            Some(l) => match link_names.iter().position(|n| *n == l) {
                Some(i) => Some(i),
                None => {
                    let span = ft.get("link").map(|v| v.span());
                    let hint = units::nearest(&l, link_names.iter().copied())
                        .map(|h| format!("; did you mean \"{h}\"?"))
                        .unwrap_or_default();
                    return Err(root.ctx.err(
                        span.as_ref(),
                        format!(
                            "{}: no link is called \"{l}\"{hint} (omit link for a frame on the base)",
                            ft.key_path("link")
                        ),
                    ));
                }
            },
        };
        out.push(Frame {
            name,
            link,
            t_link_frame: ft.pose("origin")?.unwrap_or_else(Se3::identity),
        });
    }
    Ok(out)
}

fn task_space(root: &Tab) -> Result<Option<TaskSpace>> {
    let Some(ts) = root.table("task_space")? else {
        return Ok(None);
    };
    let coords = ts
        .array("coords")?
        .ok_or_else(|| ts.missing("coords", "the ordered coordinate names"))?;
    let mut names = Vec::new();
    for (k, v) in coords.iter().enumerate() {
        match v.get_ref() {
            DeValue::String(s) if s.as_ref() == "coords" => {
                return Err(ts.ctx.err(
                    Some(&v.span()),
                    "task_space.coords: a coordinate cannot be called \"coords\"",
                ));
            }
            DeValue::String(s) => names.push(s.to_string()),
            other => {
                return Err(ts.ctx.err(
                    Some(&v.span()),
                    format!(
                        "task_space.coords[{}]: expected a string, found {}",
                        k + 1,
                        other.type_str()
                    ),
                ));
            }
        }
    }
    let mut allowed: Vec<&str> = vec!["coords"];
    allowed.extend(names.iter().map(String::as_str));
    ts.check_keys(&allowed, |_| None)?;
    let mut entries = Vec::new();
    for name in &names {
        let coord = match ts.table(name)? {
            None => match name.as_str() {
                "x" => TaskCoord::Position(0),
                "y" => TaskCoord::Position(1),
                "z" => TaskCoord::Position(2),
                _ => {
                    return Err(ts.ctx.err(
                        ts.span.as_ref(),
                        format!(
                            "task_space: coordinate \"{name}\" needs a [task_space.{name}] table with type = \"angle\" or \"position\" (only x, y, z default to positions)"
                        ),
                    ));
                }
            },
            Some(c) => {
                let ty = c.req_string("type", "\"angle\" or \"position\"")?;
                match ty.as_str() {
                    "angle" => {
                        c.check_keys(ANGLE_COORD_KEYS, |_| None)?;
                        let d = Dimension::Dimensionless;
                        TaskCoord::Angle {
                            axis: c.req_vec3("axis", d, "the world rotation axis")?,
                            reference: c.req_vec3("reference", d, "the world zero direction")?,
                            tool_axis: c.req_vec3("tool_axis", d, "the tool axis that turns")?,
                        }
                    }
                    "position" => {
                        c.check_keys(POSITION_COORD_KEYS, |_| None)?;
                        let axis = c.req_string("axis", "\"x\", \"y\" or \"z\"")?;
                        match axis.as_str() {
                            "x" => TaskCoord::Position(0),
                            "y" => TaskCoord::Position(1),
                            "z" => TaskCoord::Position(2),
                            other => {
                                let span = c.get("axis").map(|v| v.span());
                                return Err(c.ctx.err(
                                    span.as_ref(),
                                    format!(
                                        "{}: expected \"x\", \"y\" or \"z\", found \"{other}\"",
                                        c.key_path("axis")
                                    ),
                                ));
                            }
                        }
                    }
                    other => {
                        let span = c.get("type").map(|v| v.span());
                        return Err(c.ctx.err(
                            span.as_ref(),
                            format!(
                                "{}: expected \"angle\" or \"position\", found \"{other}\"",
                                c.key_path("type")
                            ),
                        ));
                    }
                }
            }
        };
        entries.push(TaskEntry {
            name: name.clone(),
            coord,
        });
    }
    Ok(Some(TaskSpace { coords: entries }))
}

/// Parses a model file's text; `file_name` is used in error messages.
///
/// Errors: [`Error::Parse`] with the file and line for TOML syntax errors,
/// unknown keys (with the nearest valid key), missing required keys, values of
/// the wrong type or unit (naming the key path, e.g. `joints[2].a`; array
/// entries are numbered from 1); [`Error::InvalidModel`] from model
/// validation, unchanged.
pub fn parse_model_str(text: &str, file_name: &str) -> Result<Model> {
    let ctx = Ctx {
        file: file_name,
        text,
        base_dir: Path::new(file_name).parent(),
    };
    let doc = DeTable::parse(text).map_err(|e| {
        let line = e.span().map(|s| ctx.line(&s));
        let mut msg = e.message().trim().to_string();
        // the parser's "duplicate key" does not say which
        if msg == "duplicate key" {
            if let Some(key) = e.span().and_then(|s| text.get(s)) {
                msg = format!("duplicate key `{}`", key.trim());
            }
        }
        Error::Parse {
            file: file_name.to_string(),
            line,
            msg,
        }
    })?;
    let root = Tab {
        ctx: &ctx,
        path: String::new(),
        map: doc.get_ref(),
        span: None,
    };
    root.check_keys(ROOT_KEYS, |_| None)?;
    let name = root.req_string("name", "the model's name")?;
    let description = root.string("description")?.unwrap_or_default();
    let source = root.string("source")?.unwrap_or_default();
    let gravity = root
        .vec3("gravity", Dimension::Acceleration)?
        .unwrap_or(Vec3::new(0.0, 0.0, -9.81));
    let base = root.pose("base")?.unwrap_or_else(Se3::identity);
    let tool = root.pose("tool")?.unwrap_or_else(Se3::identity);
    let tool_link = root.string("tool_link")?;
    let task = task_space(&root)?;
    let payload = match root.table("payload")? {
        Some(t) => Some(inertial_table(&t, false, &[])?),
        None => None,
    };
    let base_visuals = visuals_at(&root, "base_visual")?;
    let convention = match root.table("dh")? {
        None => None,
        Some(dh) => {
            dh.check_keys(DH_KEYS, |_| None)?;
            let c = dh.req_string("convention", "\"standard\" or \"modified\"")?;
            Some(match c.as_str() {
                "standard" => DhConvention::Standard,
                "modified" => DhConvention::Modified,
                other => {
                    let span = dh.get("convention").map(|v| v.span());
                    let hint = units::nearest(other, ["standard", "modified"])
                        .map(|h| format!("; did you mean \"{h}\"?"))
                        .unwrap_or_default();
                    return Err(ctx.err(
                        span.as_ref(),
                        format!("dh.convention: expected \"standard\" or \"modified\", found \"{other}\"{hint}"),
                    ));
                }
            })
        }
    };
    let joints_val = root
        .get("joints")
        .ok_or_else(|| root.missing("joints", "one [[joints]] entry per joint"))?;
    let DeValue::Array(joint_vals) = joints_val.get_ref() else {
        return Err(root.wrong_type("joints", joints_val, "[[joints]] entries"));
    };
    if joint_vals.is_empty() {
        return Err(ctx.err(
            Some(&joints_val.span()),
            "joints: the model has no joints (give one [[joints]] entry per joint)",
        ));
    }
    let mut tabs = Vec::with_capacity(joint_vals.len());
    for (i, v) in joint_vals.iter().enumerate() {
        let path = format!("joints[{}]", i + 1);
        let DeValue::Table(t) = v.get_ref() else {
            return Err(ctx.err(
                Some(&v.span()),
                format!("{path}: expected a table, found {}", v.get_ref().type_str()),
            ));
        };
        tabs.push(Tab {
            ctx: &ctx,
            path,
            map: t,
            span: Some(v.span()),
        });
    }
    match convention {
        Some(convention) => {
            let rows = tabs
                .iter()
                .enumerate()
                .map(|(i, t)| dh_joint(t, i))
                .collect::<Result<Vec<_>>>()?;
            if let (Some(tl), Some(last)) = (&tool_link, rows.last()) {
                if *tl != last.link_name {
                    let span = root.get("tool_link").map(|v| v.span());
                    return Err(ctx.err(
                        span.as_ref(),
                        format!(
                            "tool_link: a D-H model carries its tool on the last link (\"{}\"), not \"{tl}\"",
                            last.link_name
                        ),
                    ));
                }
            }
            let link_names: Vec<&str> = rows.iter().map(|r| r.link_name.as_str()).collect();
            let frames = frames(&root, &link_names)?;
            let extras = DhExtras {
                name,
                description,
                source,
                gravity,
                t_world_base: base,
                t_flange_tool: tool,
                task,
                payload,
                frames,
                base_visuals,
            };
            DhTable { convention, rows }.to_model(extras)
        }
        None => {
            let mut joints: Vec<Joint> = Vec::with_capacity(tabs.len());
            let mut links = Vec::with_capacity(tabs.len());
            for (i, t) in tabs.iter().enumerate() {
                let (j, l) = tree_joint(t, i, &joints)?;
                joints.push(j);
                links.push(l);
            }
            let tool_index = match &tool_link {
                None => links.len().saturating_sub(1),
                Some(tl) => match links.iter().position(|l: &Link| l.name == *tl) {
                    Some(i) => i,
                    None => {
                        let span = root.get("tool_link").map(|v| v.span());
                        let names: Vec<&str> = links.iter().map(|l| l.name.as_str()).collect();
                        let hint = units::nearest(tl, names.iter().copied())
                            .map(|h| format!("; did you mean \"{h}\"?"))
                            .unwrap_or_default();
                        return Err(ctx.err(
                            span.as_ref(),
                            format!(
                                "tool_link: no link is called \"{tl}\"{hint} (links: {})",
                                names.join(", ")
                            ),
                        ));
                    }
                },
            };
            let link_names: Vec<&str> = links.iter().map(|l| l.name.as_str()).collect();
            let frames = frames(&root, &link_names)?;
            Model::from_parts(ModelParts {
                name,
                description,
                source,
                joints,
                links,
                gravity,
                t_world_base: base,
                t_flange_tool: tool,
                tool_link: tool_index,
                task,
                payload,
                frames,
                base_visuals,
            })
        }
    }
}

/// Reads and parses a model file (see [`parse_model_str`]); I/O failures are [`Error::Io`].
pub fn read_model_file(path: &Path) -> Result<Model> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|cause| Error::Io {
        path: file.clone(),
        cause,
    })?;
    let text = String::from_utf8(bytes).map_err(|e| {
        let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        Error::Parse {
            file: file.clone(),
            line: Some(good.iter().filter(|&&b| b == b'\n').count() + 1),
            msg: format!(
                "not UTF-8 text (byte {} is not valid UTF-8); a model file is TOML text",
                good.len() + 1
            ),
        }
    })?;
    parse_model_str(&text, &file)
}

// ---------------------------------------------------------------- writing

/// A TOML basic string.
fn toml_str(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            '\r' => out.push_str("\\r"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A TOML key: bare when possible, quoted otherwise.
fn toml_key(s: &str) -> String {
    if !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        s.to_string()
    } else {
        toml_str(s)
    }
}

/// A quantity as TOML: a bare float for SI text, a string when it carries a unit.
fn qv(text: String) -> String {
    if text.parse::<f64>().is_ok() {
        text
    } else {
        toml_str(&text)
    }
}

fn q(value: f64, dim: Dimension) -> String {
    qv(units::format_quantity(value + 0.0, dim))
}

/// Several values of one dimension: all with the unit (zeros as `"0 mm"`)
/// when every non-zero one has an exact unit form, else all bare SI.
fn q_array(values: &[f64], dim: Dimension) -> String {
    let values: Vec<f64> = values.iter().map(|v| v + 0.0).collect();
    let texts: Vec<String> = values
        .iter()
        .map(|&v| units::format_quantity(v, dim))
        .collect();
    let unit = match dim {
        Dimension::Length => Some(" mm"),
        Dimension::Angle => Some(" deg"),
        _ => None,
    };
    let with_units = unit.is_some_and(|u| {
        texts
            .iter()
            .zip(&values)
            .all(|(t, v)| t.ends_with(u) || *v == 0.0)
            && texts.iter().any(|t| t.ends_with(u))
    });
    let items: Vec<String> = if with_units {
        let u = unit.unwrap_or_default();
        texts
            .iter()
            .zip(&values)
            .map(|(t, v)| {
                if t.ends_with(u) {
                    toml_str(t)
                } else {
                    toml_str(&format!("{}{u}", zero_text(*v)))
                }
            })
            .collect()
    } else {
        values.iter().map(|&v| si(v)).collect()
    };
    format!("[{}]", items.join(", "))
}

fn zero_text(v: f64) -> &'static str {
    if v.is_sign_negative() { "-0" } else { "0" }
}

/// Shortest round-trip SI text; `-0.0` is written as `0.0` (they compare equal).
fn si(v: f64) -> String {
    units::format_si(v + 0.0)
}

fn vec_si(v: &Vec3) -> String {
    format!("[{}, {}, {}]", si(v.x), si(v.y), si(v.z))
}

fn pose_inline(t: &Se3) -> String {
    let xyz = q_array(t.translation.as_slice(), Dimension::Length);
    if t.rotation == Mat3::identity() {
        return format!("{{ xyz = {xyz} }}");
    }
    let rpy = Rpy::from_rotation(&t.rotation);
    if rpy.to_rotation() == t.rotation {
        return format!(
            "{{ xyz = {xyz}, rpy = {} }}",
            q_array(&rpy.to_array(), Dimension::Angle)
        );
    }
    let r = &t.rotation;
    let rows: Vec<String> = (0..3)
        .map(|i| format!("[{}, {}, {}]", si(r[(i, 0)]), si(r[(i, 1)]), si(r[(i, 2)])))
        .collect();
    format!("{{ xyz = {xyz}, rotation = [{}] }}", rows.join(", "))
}

fn limits_inline(l: &Limits, kind: JointKind) -> Option<String> {
    let mut parts = Vec::new();
    if let Some((lo, hi)) = l.position {
        parts.push(format!(
            "position = {}",
            q_array(&[lo, hi], joint_dim(kind))
        ));
    }
    if let Some(v) = l.velocity {
        parts.push(format!("velocity = {}", si(v)));
    }
    if let Some(e) = l.effort {
        parts.push(format!("effort = {}", si(e)));
    }
    if parts.is_empty() {
        None
    } else {
        Some(format!("{{ {} }}", parts.join(", ")))
    }
}

fn write_inertial(out: &mut String, i: &Inertial) {
    let _ = writeln!(out, "\n[joints.inertial]");
    let _ = writeln!(out, "mass = {}", si(i.mass));
    let _ = writeln!(
        out,
        "com = {}",
        q_array(i.com.as_slice(), Dimension::Length)
    );
    let _ = writeln!(out, "inertia = {{ {} }}", inertia_inline(&i.inertia));
}

/// Shortest text of a colour channel that reads back to the same `f32`.
fn color_text(c: f32) -> String {
    let short = format!("{c:?}");
    if short.parse::<f64>().map(|v| v as f32) == Ok(c) {
        short
    } else {
        si(f64::from(c))
    }
}

fn write_visuals(out: &mut String, visuals: &[Visual]) {
    write_visuals_as(out, visuals, "joints.visual");
}

fn write_visuals_as(out: &mut String, visuals: &[Visual], header: &str) {
    for v in visuals {
        let _ = writeln!(out, "\n[[{header}]]");
        match &v.shape {
            Shape::Box { size } => {
                let _ = writeln!(
                    out,
                    "type = \"box\"\nsize = {}",
                    q_array(size.as_slice(), Dimension::Length)
                );
            }
            Shape::Cylinder { radius, length } => {
                let _ = writeln!(
                    out,
                    "type = \"cylinder\"\nradius = {}\nlength = {}",
                    q(*radius, Dimension::Length),
                    q(*length, Dimension::Length)
                );
            }
            Shape::Sphere { radius } => {
                let _ = writeln!(
                    out,
                    "type = \"sphere\"\nradius = {}",
                    q(*radius, Dimension::Length)
                );
            }
            Shape::Mesh { path, scale } => {
                let _ = writeln!(
                    out,
                    "type = \"mesh\"\nfile = {}\nscale = {}",
                    toml_str(path),
                    si(*scale)
                );
            }
        }
        if v.origin != Se3::identity() {
            let _ = writeln!(out, "origin = {}", pose_inline(&v.origin));
        }
        if let Some(c) = v.color {
            let _ = writeln!(
                out,
                "color = [{}, {}, {}]",
                color_text(c[0]),
                color_text(c[1]),
                color_text(c[2])
            );
        }
    }
}

fn inertia_inline(m: &Mat3) -> String {
    let mut t = format!(
        "xx = {}, yy = {}, zz = {}, xy = {}, xz = {}, yz = {}",
        si(m[(0, 0)]),
        si(m[(1, 1)]),
        si(m[(2, 2)]),
        si(m[(0, 1)]),
        si(m[(0, 2)]),
        si(m[(1, 2)])
    );
    // Only a numerically asymmetric tensor needs its lower triangle.
    for (key, lower, upper) in [
        ("yx", (1, 0), (0, 1)),
        ("zx", (2, 0), (0, 2)),
        ("zy", (2, 1), (1, 2)),
    ] {
        if m[lower] != m[upper] {
            let _ = write!(t, ", {key} = {}", si(m[lower]));
        }
    }
    t
}

/// `drive = { ... }` for a non-default drive.
fn write_drive(out: &mut String, d: &Drive) {
    if *d == Drive::default() {
        return;
    }
    let _ = writeln!(
        out,
        "drive = {{ rotor_inertia = {}, gear_ratio = {}, viscous = {}, coulomb = {} }}",
        si(d.rotor_inertia),
        si(d.gear_ratio),
        si(d.viscous),
        si(d.coulomb)
    );
}

fn write_joint_tail(out: &mut String, flip: bool, offset: f64, limits: &Limits, kind: JointKind) {
    if offset != 0.0 {
        let _ = writeln!(out, "offset = {}", q(offset, joint_dim(kind)));
    }
    if flip {
        let _ = writeln!(out, "flip = true");
    }
    if let Some(l) = limits_inline(limits, kind) {
        let _ = writeln!(out, "limits = {l}");
    }
}

/// Writes `model` in the TOML model format, losslessly:
/// `parse_model_str(&model_to_toml(&m), ..)` equals `m` (including its D-H
/// table). Lengths are written in mm and angles in deg where that text parses
/// back bit for bit, other values as shortest round-trip SI numbers;
/// rotations as `rpy` where that is exact, else as a `rotation` matrix.
pub fn model_to_toml(model: &Model) -> String {
    let p = model.parts();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# {}: kinodyn model file (format: docs/model-format.md).",
        p.name.replace('\n', " ")
    );
    let _ = writeln!(
        out,
        "# Bare numbers are SI (m, rad, kg, kg m^2, m/s^2, m/s, rad/s, N, N m); strings carry units."
    );
    let _ = writeln!(out, "name = {}", toml_str(&p.name));
    if !p.description.is_empty() {
        let _ = writeln!(out, "description = {}", toml_str(&p.description));
    }
    if !p.source.is_empty() {
        let _ = writeln!(out, "source = {}", toml_str(&p.source));
    }
    let _ = writeln!(out, "gravity = {}", vec_si(&p.gravity));
    if p.t_world_base != Se3::identity() {
        let _ = writeln!(out, "base = {}", pose_inline(&p.t_world_base));
    }
    if p.t_flange_tool != Se3::identity() {
        let _ = writeln!(out, "tool = {}", pose_inline(&p.t_flange_tool));
    }
    if let Some(pl) = &p.payload {
        let _ = writeln!(
            out,
            "payload = {{ mass = {}, com = {}, inertia = {{ {} }} }}",
            si(pl.mass),
            q_array(pl.com.as_slice(), Dimension::Length),
            inertia_inline(&pl.inertia)
        );
    }
    match model.dh_table() {
        Some(dh) => {
            let _ = writeln!(out, "\n[dh]\nconvention = \"{}\"", dh.convention.as_str());
            for r in &dh.rows {
                let _ = writeln!(out, "\n[[joints]]");
                let _ = writeln!(out, "name = {}", toml_str(&r.joint_name));
                let _ = writeln!(out, "link = {}", toml_str(&r.link_name));
                let _ = writeln!(out, "type = \"{}\"", r.kind.as_str());
                let _ = writeln!(out, "a = {}", q(r.a, Dimension::Length));
                let _ = writeln!(out, "alpha = {}", q(r.alpha, Dimension::Angle));
                match r.kind {
                    JointKind::Prismatic => {
                        let _ = writeln!(out, "theta = {}", q(r.theta, Dimension::Angle));
                    }
                    _ => {
                        let _ = writeln!(out, "d = {}", q(r.d, Dimension::Length));
                    }
                }
                write_joint_tail(&mut out, r.flip, r.offset(), &r.limits, r.kind);
                write_drive(&mut out, &r.drive);
                if let Some(i) = &r.inertial {
                    write_inertial(&mut out, i);
                }
                write_visuals(&mut out, &r.visuals);
            }
        }
        None => {
            if p.tool_link + 1 != p.links.len() {
                // Top-level keys must precede the first table; insert it here.
                let _ = writeln!(out, "tool_link = {}", toml_str(&p.links[p.tool_link].name));
            }
            for (j, l) in p.joints.iter().zip(&p.links) {
                let _ = writeln!(out, "\n[[joints]]");
                let _ = writeln!(out, "name = {}", toml_str(&j.name));
                let _ = writeln!(out, "link = {}", toml_str(&l.name));
                let _ = writeln!(out, "type = \"{}\"", j.kind.as_str());
                if let Some(parent) = j.parent {
                    let _ = writeln!(out, "parent = {}", toml_str(&p.joints[parent].name));
                }
                if j.t_parent_joint != Se3::identity() {
                    let _ = writeln!(out, "origin = {}", pose_inline(&j.t_parent_joint));
                }
                match j.kind {
                    JointKind::Revolute | JointKind::Prismatic => {
                        let _ = writeln!(out, "axis = {}", vec_si(&j.axis));
                    }
                    JointKind::Helical { pitch } => {
                        let _ = writeln!(out, "axis = {}", vec_si(&j.axis));
                        let _ = writeln!(out, "pitch = {}", q(pitch, Dimension::Length));
                    }
                    JointKind::Universal { axis2 } => {
                        let _ = writeln!(out, "axis = {}", vec_si(&j.axis));
                        let _ = writeln!(out, "axis2 = {}", vec_si(&axis2));
                    }
                    _ => {}
                }
                if let Some(m) = &j.mimic {
                    let _ = writeln!(
                        out,
                        "mimic = {{ joint = {}, multiplier = {}, offset = {} }}",
                        toml_str(&p.joints[m.joint].name),
                        si(m.multiplier),
                        q(m.offset, joint_dim(j.kind))
                    );
                }
                if l.t_joint_link != Se3::identity() {
                    let _ = writeln!(out, "link_frame = {}", pose_inline(&l.t_joint_link));
                }
                write_joint_tail(&mut out, j.flip, j.offset, &j.limits, j.kind);
                write_drive(&mut out, &j.drive);
                if let Some(i) = &l.inertial {
                    write_inertial(&mut out, i);
                }
                write_visuals(&mut out, &l.visuals);
            }
        }
    }
    for f in &p.frames {
        let _ = writeln!(out, "\n[[frames]]\nname = {}", toml_str(&f.name));
        if let Some(l) = f.link {
            let _ = writeln!(out, "link = {}", toml_str(&p.links[l].name));
        }
        if f.t_link_frame != Se3::identity() {
            let _ = writeln!(out, "origin = {}", pose_inline(&f.t_link_frame));
        }
    }
    write_visuals_as(&mut out, &p.base_visuals, "base_visual");
    if let Some(task) = &p.task {
        let names: Vec<String> = task.coords.iter().map(|e| toml_str(&e.name)).collect();
        let _ = writeln!(out, "\n[task_space]\ncoords = [{}]", names.join(", "));
        for e in &task.coords {
            match &e.coord {
                TaskCoord::Position(k) if ["x", "y", "z"].get(*k) == Some(&e.name.as_str()) => {}
                TaskCoord::Position(k) => {
                    let axis = ["x", "y", "z"].get(*k).copied().unwrap_or("x");
                    let _ = writeln!(
                        out,
                        "\n[task_space.{}]\ntype = \"position\"\naxis = \"{axis}\"",
                        toml_key(&e.name)
                    );
                }
                TaskCoord::Angle {
                    axis,
                    reference,
                    tool_axis,
                } => {
                    let _ = writeln!(
                        out,
                        "\n[task_space.{}]\ntype = \"angle\"\naxis = {}\nreference = {}\ntool_axis = {}",
                        toml_key(&e.name),
                        vec_si(axis),
                        vec_si(reference),
                        vec_si(tool_axis)
                    );
                }
            }
        }
    }
    out
}

/// Writes `model` to `path` ([`model_to_toml`]). Refuses to replace an
/// existing file unless `overwrite`; writes a temporary file in the same
/// directory first and moves it into place, so a reader never sees half a file.
pub fn write_model_file(model: &Model, path: &Path, overwrite: bool) -> Result<()> {
    let text = model_to_toml(model);
    super::write_atomically(path, overwrite, |w, name| {
        w.write_all(text.as_bytes()).map_err(|cause| Error::Io {
            path: name.to_string(),
            cause,
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strings_and_keys_are_escaped() {
        assert_eq!(
            toml_str("a \"b\"\\\n\u{7f}"),
            "\"a \\\"b\\\"\\\\\\n\\u007F\""
        );
        assert_eq!(toml_key("phi"), "phi");
        assert_eq!(toml_key("p x"), "\"p x\"");
        assert_eq!(toml_key(""), "\"\"");
    }

    #[test]
    fn arrays_use_one_unit_or_none() {
        assert_eq!(
            q_array(&[0.0, -0.0, -0.05], Dimension::Length),
            "[\"0 mm\", \"0 mm\", \"-50 mm\"]"
        );
        assert_eq!(
            q_array(&[0.0, 0.123_456_789_012_345_68], Dimension::Length),
            "[0.0, 0.12345678901234568]"
        );
        assert_eq!(q_array(&[0.0, 0.0], Dimension::Angle), "[0.0, 0.0]");
        assert_eq!(
            q_array(&[std::f64::consts::PI, 0.0], Dimension::Angle),
            "[\"180 deg\", \"0 deg\"]"
        );
        assert_eq!(q(0.2577, Dimension::Length), "\"257.7 mm\"");
        assert_eq!(q(-0.0, Dimension::Length), "0.0");
    }

    #[test]
    fn poses_use_rpy_only_when_exact() {
        assert_eq!(pose_inline(&Se3::identity()), "{ xyz = [0.0, 0.0, 0.0] }");
        let t = Se3::rot_x(std::f64::consts::FRAC_PI_2) * Se3::trans_x(0.1);
        assert_eq!(
            pose_inline(&t),
            "{ xyz = [\"100 mm\", \"0 mm\", \"0 mm\"], rpy = [\"90 deg\", \"0 deg\", \"0 deg\"] }"
        );
        let r = crate::spatial::rotation_about(&Vec3::new(0.6, 0.0, 0.8), 0.3);
        assert!(pose_inline(&Se3::from_rotation(r)).contains("rotation = [["));
    }
}
