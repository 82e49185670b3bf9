//! URDF import and export (`docs/file-formats.md`, section URDF).
//!
//! Import ([`read_urdf`], [`parse_urdf_str`]) turns the link tree of a URDF
//! file into a [`Model`]: every revolute, continuous and prismatic joint on
//! the selected part of the tree becomes a kinodyn joint whose link frame is
//! the URDF child link's frame; fixed joints (and moving joints off a selected
//! chain, locked at q = 0) are merged into the moving link above them, their
//! links kept as named [`Frame`]s. Export ([`model_to_urdf`]) writes any model
//! so that importing it gives the same kinematics and dynamics, with the
//! kinodyn extension elements `<kinodyn>`, `<kinodyn_link>` and
//! `<kinodyn_drive>` (ignored by other URDF tools) for what URDF cannot say.
//!
//! The XML is read with `roxmltree`, which gives every element's position,
//! so each error names the element and its line.

use crate::error::{Error, Result};
use crate::geometry::{Shape, Visual};
use crate::math::{Mat3, Vec3};
use crate::model::{
    Drive, Frame, Inertial, Joint, JointKind, Limits, Link, Mimic, Model, ModelParts,
    check_inertial_physical, check_inertial_values,
};
use crate::spatial::{Rpy, Se3, rotation_about};
use roxmltree::{Document, Node};
use std::collections::{HashMap, HashSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Options of a URDF import.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct UrdfOptions {
    /// The link whose frame becomes the base (world) frame; everything above
    /// it is dropped. Default: the tree's root link.
    pub base_link: Option<String>,
    /// Selects the chain from the base link to this link: moving joints off
    /// that chain are locked at q = 0 and merged like fixed joints. The tip
    /// is also the default tool. Default: every moving joint below the base.
    pub tip_link: Option<String>,
    /// `package://NAME/rest` mesh paths resolve to `DIR/rest` for `(NAME, DIR)`.
    pub package_paths: Vec<(String, PathBuf)>,
    /// The base link moves freely: a free-flyer joint `root_joint` (nq 7,
    /// nv 6) carries it, so the base link's mass counts (a legged robot, a
    /// humanoid, a drone).
    pub floating_base: bool,
}

/// The result of a URDF import: the model and what was lost on the way
/// (skipped visuals, ignored extension entries, ...), one line each.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfImport {
    /// The model.
    pub model: Model,
    /// Human-readable warnings, in document order.
    pub warnings: Vec<String>,
}

/// Reads a URDF file (see [`parse_urdf_str`]); relative mesh paths resolve
/// against the file's directory.
///
/// Errors: [`Error::Io`] when the file cannot be read, else those of
/// [`parse_urdf_str`].
pub fn read_urdf(path: &Path, opts: &UrdfOptions) -> Result<UrdfImport> {
    let text = std::fs::read_to_string(path).map_err(|cause| Error::Io {
        path: path.display().to_string(),
        cause,
    })?;
    let dir = path.parent().map(|d| {
        if d.as_os_str().is_empty() {
            Path::new(".")
        } else {
            d
        }
    });
    parse(&text, &path.display().to_string(), dir, opts)
}

/// Parses URDF text. `base_dir` is the directory relative mesh paths are
/// resolved against (none: they are kept as written).
///
/// Errors ([`Error::Parse`] with the line of the offending element unless
/// said otherwise): not XML; a root element other than `<robot>`; missing or
/// duplicate link and joint names; a joint without parent or child, or naming
/// an unknown link (with the nearest name); a link with two parent joints;
/// cycles or more than one root link; an unknown joint type (listing the valid
/// ones); malformed numbers (wrong count, not a number, NaN or infinite); a
/// zero axis; position limits with lower > upper; a negative mass, or zero
/// mass with a non-zero inertia; with a `base_dir`, an STL mesh whose file
/// does not exist (the path looked for, as resolved). Physically impossible inertias are
/// [`Error::InvalidModel`] located at `FILE: link "NAME" (line N)`.
/// [`Error::Unsupported`]: a floating, planar or mimic joint that would be a
/// degree of freedom of the model. [`Error::InvalidArgument`]: unknown base or
/// tip link, a tip not below the base, an unknown `package://` name.
pub fn parse_urdf_str(
    text: &str,
    base_dir: Option<&Path>,
    opts: &UrdfOptions,
) -> Result<UrdfImport> {
    parse(text, "<urdf>", base_dir, opts)
}

// ---------------------------------------------------------------- reading

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum UKind {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
    Floating,
    Planar,
}

const JOINT_TYPES: &str = "revolute, continuous, prismatic, fixed, floating, planar";

struct ULink {
    name: String,
    line: usize,
    inertial: Option<Inertial>,
    visuals: Vec<Visual>,
}

struct UJoint {
    name: String,
    line: usize,
    kind: UKind,
    parent: usize,
    child: usize,
    origin: Se3,
    axis: Vec3,
    limits: Limits,
    damping: f64,
    friction: f64,
    /// `(followed joint, multiplier, offset)` of `<mimic>`.
    mimic: Option<(String, f64, f64)>,
}

#[derive(Default)]
struct Extension {
    tool: Option<(String, usize)>,
    gravity: Option<Vec3>,
    base: Option<(String, usize)>,
    links: Vec<(String, String, usize)>,
    drives: Vec<(String, f64, f64, usize)>,
}

struct Ctx<'a, 'i> {
    file: &'a str,
    doc: &'a Document<'i>,
    base_dir: Option<&'a Path>,
    opts: &'a UrdfOptions,
    warnings: Vec<String>,
}

fn tag<'a>(n: &Node<'a, '_>) -> &'a str {
    n.tag_name().name()
}

fn children<'a, 'i>(n: Node<'a, 'i>, name: &'static str) -> impl Iterator<Item = Node<'a, 'i>> {
    n.children()
        .filter(move |c| c.is_element() && tag(c) == name)
}

fn child<'a, 'i>(n: Node<'a, 'i>, name: &'static str) -> Option<Node<'a, 'i>> {
    children(n, name).next()
}

impl Ctx<'_, '_> {
    fn line(&self, n: Node) -> usize {
        self.doc.text_pos_at(n.range().start).row as usize
    }

    fn err(&self, n: Node, msg: impl Into<String>) -> Error {
        Error::Parse {
            file: self.file.to_string(),
            line: Some(self.line(n)),
            msg: msg.into(),
        }
    }

    fn at(&self, n: Node) -> String {
        format!("{}:{}", self.file, self.line(n))
    }

    fn warn(&mut self, n: Node, msg: impl Into<String>) {
        let w = format!("{}: {}", self.at(n), msg.into());
        self.warnings.push(w);
    }

    /// A required attribute.
    fn req<'n>(&self, n: Node<'n, '_>, attr: &str, owner: &str) -> Result<&'n str> {
        n.attribute(attr).ok_or_else(|| {
            self.err(
                n,
                format!("{owner}<{}>: missing attribute \"{attr}\"", tag(&n)),
            )
        })
    }

    /// `count` numbers separated by white space in attribute `attr`.
    fn numbers(&self, n: Node, attr: &str, count: usize, owner: &str) -> Result<Option<Vec<f64>>> {
        let Some(text) = n.attribute(attr) else {
            return Ok(None);
        };
        let shown = format!("{owner}<{} {attr}=\"{text}\">", tag(&n));
        let mut out = Vec::with_capacity(count);
        for word in text.split_whitespace() {
            let v: f64 = word
                .parse()
                .map_err(|_| self.err(n, format!("{shown}: \"{word}\" is not a number")))?;
            if !v.is_finite() {
                return Err(self.err(n, format!("{shown}: \"{word}\" is not a finite number")));
            }
            out.push(v);
        }
        if out.len() != count {
            return Err(self.err(
                n,
                format!(
                    "{shown}: expected {count} number{}, found {}",
                    if count == 1 { "" } else { "s" },
                    out.len()
                ),
            ));
        }
        Ok(Some(out))
    }

    fn number(&self, n: Node, attr: &str, owner: &str) -> Result<Option<f64>> {
        Ok(self.numbers(n, attr, 1, owner)?.map(|v| v[0]))
    }

    fn req_number(&self, n: Node, attr: &str, owner: &str) -> Result<f64> {
        self.number(n, attr, owner)?.ok_or_else(|| {
            self.err(
                n,
                format!("{owner}<{}>: missing attribute \"{attr}\"", tag(&n)),
            )
        })
    }

    fn vec3(&self, n: Node, attr: &str, owner: &str) -> Result<Option<Vec3>> {
        Ok(self
            .numbers(n, attr, 3, owner)?
            .map(|v| Vec3::new(v[0], v[1], v[2])))
    }

    /// The `<origin xyz rpy>` child of `n` (identity when absent).
    fn origin(&self, n: Node, owner: &str) -> Result<Se3> {
        let Some(o) = child(n, "origin") else {
            return Ok(Se3::identity());
        };
        let xyz = self.vec3(o, "xyz", owner)?.unwrap_or_else(Vec3::zeros);
        let rotation = match self.vec3(o, "rpy", owner)? {
            None => Mat3::identity(),
            Some(a) => Rpy {
                roll: a.x,
                pitch: a.y,
                yaw: a.z,
            }
            .to_rotation(),
        };
        Ok(Se3::new(rotation, xyz))
    }

    /// A mesh file name resolved to a path: `package://NAME/rest` through the
    /// package paths, `file://` as an absolute path, relative paths against
    /// the URDF's directory; made absolute.
    fn resolve_mesh(&self, n: Node, filename: &str, owner: &str) -> Result<String> {
        let path: PathBuf = if let Some(rest) = filename.strip_prefix("package://") {
            let (pkg, sub) = rest.split_once('/').unwrap_or((rest, ""));
            match self.opts.package_paths.iter().find(|(name, _)| name == pkg) {
                Some((_, dir)) => dir.join(sub),
                None => {
                    let known: Vec<&str> = self
                        .opts
                        .package_paths
                        .iter()
                        .map(|(n, _)| n.as_str())
                        .collect();
                    let hint = crate::units::nearest(pkg, known.iter().copied())
                        .map(|h| format!("; did you mean \"{h}\"?"))
                        .unwrap_or_default();
                    return Err(Error::InvalidArgument(format!(
                        "{}: {owner}mesh \"{filename}\": unknown package \"{pkg}\"{hint}; pass --package-path {pkg}=DIR with the directory that holds the package",
                        self.at(n)
                    )));
                }
            }
        } else if let Some(rest) = filename.strip_prefix("file://") {
            PathBuf::from(rest)
        } else {
            let p = Path::new(filename);
            match self.base_dir {
                Some(d) if p.is_relative() => d.join(p),
                _ => p.to_path_buf(),
            }
        };
        // a file read from disk must have its meshes (text parsed from a
        // string has no folder to look in); say where it was looked for, as
        // the user would type it
        if self.base_dir.is_some() && !path.is_file() {
            let shown = path.strip_prefix(".").unwrap_or(&path);
            let why = if filename.starts_with("package://") {
                "package paths resolve through --package-path NAME=DIR"
            } else if filename.starts_with("file://") || Path::new(filename).is_absolute() {
                "the path is absolute"
            } else {
                "relative mesh paths start at the URDF file's folder"
            };
            return Err(self.err(
                n,
                format!(
                    "{owner}mesh \"{filename}\": no such file: {} ({why})",
                    shown.display()
                ),
            ));
        }
        let path = if path.is_relative() && self.base_dir.is_none() {
            path
        } else {
            std::path::absolute(&path).unwrap_or(path)
        };
        Ok(path.to_string_lossy().into_owned())
    }
}

/// A rotation whose z column is the unit `axis` (the identity for z).
fn z_onto(axis: &Vec3) -> Mat3 {
    let z = axis.normalize();
    if (z - Vec3::z()).norm() == 0.0 {
        return Mat3::identity();
    }
    let helper = if z.x.abs() < 0.9 {
        Vec3::x()
    } else {
        Vec3::y()
    };
    let x = (helper - z * z.dot(&helper)).normalize();
    Mat3::from_columns(&[x, z.cross(&x), z])
}

fn is_stl(filename: &str) -> bool {
    Path::new(filename)
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("stl"))
}

/// What a `<geometry>` element holds.
enum Geom {
    Shape(Shape),
    /// A mesh file (unresolved name) and its uniform scale.
    Mesh(String, f64),
}

fn parse(
    text: &str,
    file: &str,
    base_dir: Option<&Path>,
    opts: &UrdfOptions,
) -> Result<UrdfImport> {
    let doc = Document::parse(text).map_err(|e| Error::Parse {
        file: file.to_string(),
        line: Some(e.pos().row as usize),
        msg: format!("not a valid XML document: {e}"),
    })?;
    let mut ctx = Ctx {
        file,
        doc: &doc,
        base_dir,
        opts,
        warnings: Vec::new(),
    };
    let robot = doc.root_element();
    if tag(&robot) != "robot" {
        return Err(ctx.err(
            robot,
            format!(
                "the root element is <{}>, but a URDF file has <robot>",
                tag(&robot)
            ),
        ));
    }
    if robot.descendants().any(|d| {
        d.is_element()
            && d.tag_name()
                .namespace()
                .is_some_and(|ns| ns.contains("xacro"))
    }) {
        ctx.warn(
            robot,
            "the file contains xacro elements, which are ignored; expand it with xacro first",
        );
    }
    let name = ctx.req(robot, "name", "")?.to_string();
    let materials = robot_materials(&ctx, robot)?;

    // links
    let mut links: Vec<ULink> = Vec::new();
    let mut link_index: HashMap<String, usize> = HashMap::new();
    for n in children(robot, "link") {
        let lname = ctx.req(n, "name", "")?.to_string();
        if let Some(&k) = link_index.get(&lname) {
            return Err(ctx.err(
                n,
                format!(
                    "<link name=\"{lname}\">: the name is used by an earlier link (line {})",
                    links[k].line
                ),
            ));
        }
        let ul = parse_link(&mut ctx, n, &lname, &materials)?;
        link_index.insert(lname, links.len());
        links.push(ul);
    }
    if links.is_empty() {
        return Err(ctx.err(robot, "<robot> has no <link>"));
    }

    // joints
    let mut joints: Vec<UJoint> = Vec::new();
    let mut parent_joint: Vec<Option<usize>> = vec![None; links.len()];
    for n in children(robot, "joint") {
        let uj = parse_joint(&ctx, n, &links, &link_index)?;
        if let Some(k) = joints.iter().position(|o| o.name == uj.name) {
            return Err(ctx.err(
                n,
                format!(
                    "<joint name=\"{}\">: the name is used by an earlier joint (line {})",
                    uj.name, joints[k].line
                ),
            ));
        }
        if let Some(k) = parent_joint[uj.child] {
            return Err(ctx.err(
                n,
                format!(
                    "link \"{}\" has two parent joints: \"{}\" (line {}) and \"{}\" (line {})",
                    links[uj.child].name, joints[k].name, joints[k].line, uj.name, uj.line
                ),
            ));
        }
        parent_joint[uj.child] = Some(joints.len());
        joints.push(uj);
    }
    let ext = parse_extension(&mut ctx, robot)?;
    for j in &joints {
        if let Some((m, _, _)) = &j.mimic {
            if !joints.iter().any(|o| o.name == *m) {
                let hint = crate::units::nearest(m, joints.iter().map(|o| o.name.as_str()))
                    .map(|h| format!("; did you mean \"{h}\"?"))
                    .unwrap_or_default();
                return Err(Error::Parse {
                    file: file.to_string(),
                    line: Some(j.line),
                    msg: format!(
                        "joint \"{}\": <mimic joint=\"{m}\">: no joint is called \"{m}\"{hint}",
                        j.name
                    ),
                });
            }
            if *m == j.name {
                return Err(Error::Parse {
                    file: file.to_string(),
                    line: Some(j.line),
                    msg: format!("joint \"{}\": <mimic> names the joint itself", j.name),
                });
            }
        }
    }

    // one root, no cycles
    let roots: Vec<usize> = (0..links.len())
        .filter(|&i| parent_joint[i].is_none())
        .collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => {
            return Err(ctx.err(
                robot,
                "the joints form a cycle: every link has a parent joint, so there is no root link",
            ));
        }
        many => {
            let list: Vec<String> = many
                .iter()
                .map(|&i| format!("\"{}\" (line {})", links[i].name, links[i].line))
                .collect();
            return Err(ctx.err(
                robot,
                format!(
                    "no unique root link: {} have no parent joint (a URDF robot is one tree)",
                    list.join(", ")
                ),
            ));
        }
    };
    let mut child_joints: Vec<Vec<usize>> = vec![Vec::new(); links.len()];
    for (k, j) in joints.iter().enumerate() {
        child_joints[j.parent].push(k);
    }
    {
        let mut seen = vec![false; links.len()];
        let mut stack = vec![root];
        while let Some(l) = stack.pop() {
            seen[l] = true;
            stack.extend(child_joints[l].iter().map(|&k| joints[k].child));
        }
        if let Some(l) = (0..links.len()).find(|&l| !seen[l]) {
            let j = parent_joint[l].map(|k| &joints[k]);
            let (jn, jl) = j.map(|j| (j.name.as_str(), j.line)).unwrap_or(("?", 0));
            return Err(Error::Parse {
                file: file.to_string(),
                line: Some(jl),
                msg: format!(
                    "the joints form a cycle through link \"{}\" (line {}) and joint \"{jn}\"",
                    links[l].name, links[l].line
                ),
            });
        }
    }

    // chain selection
    let link_names: Vec<&str> = links.iter().map(|l| l.name.as_str()).collect();
    let find_link = |what: &str, name: &str| -> Result<usize> {
        link_index.get(name).copied().ok_or_else(|| {
            let hint = crate::units::nearest(name, link_names.iter().copied())
                .map(|h| format!("; did you mean \"{h}\"?"))
                .unwrap_or_default();
            Error::InvalidArgument(format!(
                "{what} link \"{name}\": {file} has no link of that name{hint}"
            ))
        })
    };
    let base = match &opts.base_link {
        Some(b) => find_link("base", b)?,
        None => root,
    };
    let tip = opts
        .tip_link
        .as_deref()
        .map(|t| find_link("tip", t))
        .transpose()?;
    let mut on_path: HashSet<usize> = HashSet::new();
    if let Some(t) = tip {
        let mut cur = t;
        loop {
            if cur == base && cur != t {
                break;
            }
            match parent_joint[cur] {
                Some(k) if cur != base => {
                    on_path.insert(k);
                    cur = joints[k].parent;
                }
                _ => {
                    return Err(Error::InvalidArgument(format!(
                        "tip link \"{}\" is not below base link \"{}\" in {file}",
                        links[t].name, links[base].name
                    )));
                }
            }
        }
    }
    if base != root {
        let mut below = 0usize;
        let mut stack = vec![base];
        while let Some(l) = stack.pop() {
            below += 1;
            stack.extend(child_joints[l].iter().map(|&k| joints[k].child));
        }
        let dropped = links.len() - below;
        if dropped > 0 {
            ctx.warnings.push(format!(
                "{file}: base link \"{}\": {dropped} link(s) above or beside it are dropped",
                links[base].name
            ));
        }
    }

    // depth-first walk from the base, children in document order: moving
    // joints become kinodyn joints (numbered in this order), the rest is
    // merged into the moving link above (or the base)
    let ext_base_applies = ext.base.is_some() && base == root;
    let joint_index: HashMap<&str, usize> = joints
        .iter()
        .enumerate()
        .map(|(k, j)| (j.name.as_str(), k))
        .collect();
    let selected =
        |k: usize| joints[k].kind != UKind::Fixed && (tip.is_none() || on_path.contains(&k));
    // a mimic joint moves when the joint it follows does; else it is locked
    // at its offset like any joint off the selection
    let followed = |k: usize| -> Option<usize> {
        joints[k]
            .mimic
            .as_ref()
            .and_then(|(m, _, _)| joint_index.get(m.as_str()).copied())
    };
    let active =
        |k: usize| selected(k) && (joints[k].mimic.is_none() || followed(k).is_some_and(selected));
    let mut mjoints: Vec<Joint> = Vec::new();
    let mut mlinks: Vec<Link> = Vec::new();
    // the URDF joint of each model joint (none for the floating base's)
    let mut urdf_joint_of: Vec<Option<usize>> = Vec::new();
    let mut frames: Vec<Frame> = Vec::new();
    let mut base_visuals: Vec<Visual> = Vec::new();
    let mut placement: Vec<Option<(Option<usize>, Se3)>> = vec![None; links.len()];
    // (joint leading to the link or None for the base, parent body, t_body_parent)
    let mut stack: Vec<(Option<usize>, Option<usize>, Se3)> = vec![(None, None, Se3::identity())];
    // the followed URDF joint of each mimic joint of the model
    let mut mimics: Vec<(usize, usize, f64, f64)> = Vec::new();
    while let Some((edge, pbody, pt)) = stack.pop() {
        let (l, body, t, moving) = match edge {
            None if opts.floating_base => {
                if mjoints.iter().any(|j| j.name == "root_joint")
                    || joints.iter().any(|j| j.name == "root_joint")
                {
                    return Err(Error::InvalidArgument(format!(
                        "{file}: a joint is already called \"root_joint\", the name of the floating base's joint"
                    )));
                }
                mjoints.push(Joint {
                    name: "root_joint".to_string(),
                    kind: JointKind::FreeFlyer,
                    parent: None,
                    t_parent_joint: Se3::identity(),
                    axis: Vec3::z(),
                    flip: false,
                    offset: 0.0,
                    limits: Limits::default(),
                    drive: Drive::default(),
                    mimic: None,
                });
                mlinks.push(Link {
                    name: links[base].name.clone(),
                    t_joint_link: Se3::identity(),
                    inertial: None,
                    visuals: Vec::new(),
                });
                urdf_joint_of.push(None);
                (base, Some(0), Se3::identity(), true)
            }
            None => (base, None, Se3::identity(), false),
            Some(k) if active(k) => {
                let j = &joints[k];
                // a planar joint moves in the plane normal to its axis: its
                // joint frame is turned so that z is the axis, and its link
                // frame turned back to the URDF child frame
                let (kind, turn) = match j.kind {
                    UKind::Prismatic => (JointKind::Prismatic, Mat3::identity()),
                    UKind::Floating => (JointKind::FreeFlyer, Mat3::identity()),
                    UKind::Planar => (JointKind::Planar, z_onto(&j.axis)),
                    // revolute and continuous (fixed joints are not active)
                    _ => (JointKind::Revolute, Mat3::identity()),
                };
                let scalar = kind.is_scalar();
                let idx = mjoints.len();
                if let (Some(f), Some((_, m, o))) = (followed(k), &j.mimic) {
                    mimics.push((idx, f, *m, *o));
                }
                mjoints.push(Joint {
                    name: j.name.clone(),
                    kind,
                    parent: pbody,
                    t_parent_joint: pt * j.origin * Se3::from_rotation(turn),
                    axis: if scalar { j.axis } else { Vec3::z() },
                    flip: false,
                    offset: 0.0,
                    limits: if scalar { j.limits } else { Limits::default() },
                    drive: if scalar {
                        Drive {
                            viscous: j.damping,
                            coulomb: j.friction,
                            ..Drive::default()
                        }
                    } else {
                        Drive::default()
                    },
                    mimic: None,
                });
                mlinks.push(Link {
                    name: links[j.child].name.clone(),
                    t_joint_link: Se3::from_rotation(turn.transpose()),
                    inertial: None,
                    visuals: Vec::new(),
                });
                urdf_joint_of.push(Some(k));
                (j.child, Some(idx), Se3::identity(), true)
            }
            Some(k) => {
                // locked at q = 0, a mimic joint at its offset
                let j = &joints[k];
                let lock = match (&j.mimic, j.kind) {
                    (Some((_, _, o)), UKind::Revolute | UKind::Continuous) => {
                        JointKind::Revolute.motion(&j.axis, *o)
                    }
                    (Some((_, _, o)), UKind::Prismatic) => JointKind::Prismatic.motion(&j.axis, *o),
                    _ => Se3::identity(),
                };
                (j.child, pbody, pt * j.origin * lock, false)
            }
        };
        placement[l] = Some((body, t));
        let ul = &links[l];
        let moved = ul.visuals.iter().map(|v| Visual {
            origin: t * v.origin,
            ..v.clone()
        });
        match body {
            Some(b) => {
                if let Some(i) = &ul.inertial {
                    let moved = i.transformed(&t);
                    let cur = &mut mlinks[b].inertial;
                    *cur = Some(match cur {
                        Some(c) => c.combined(&moved),
                        None => moved,
                    });
                }
                mlinks[b].visuals.extend(moved);
            }
            None => base_visuals.extend(moved),
        }
        let exporters_world = l == root && ext_base_applies;
        if !moving && !exporters_world {
            frames.push(Frame {
                name: ul.name.clone(),
                link: body,
                t_link_frame: t,
            });
        }
        for &k in child_joints[l].iter().rev() {
            stack.push((Some(k), body, t));
        }
    }
    if mjoints.is_empty() {
        return Err(Error::InvalidArgument(format!(
            "{file}: no moving joint between base link \"{}\" and {}: a model needs at least one revolute, continuous or prismatic joint",
            links[base].name,
            match tip {
                Some(t) => format!("tip link \"{}\"", links[t].name),
                None => "the leaves".to_string(),
            }
        )));
    }

    for (idx, f, multiplier, offset) in mimics {
        let Some(joint) = urdf_joint_of.iter().position(|&k| k == Some(f)) else {
            continue;
        };
        if !mjoints[joint].kind.is_scalar() || joints[f].mimic.is_some() {
            let j = &joints[urdf_joint_of[idx].unwrap_or(f)];
            return Err(Error::Unsupported(format!(
                "{file}:{}: joint \"{}\" mimics joint \"{}\", which is not a revolute, continuous or prismatic joint of its own",
                j.line, j.name, joints[f].name
            )));
        }
        mjoints[idx].mimic = Some(Mimic {
            joint,
            multiplier,
            offset,
        });
    }

    // drives from the extension
    for (jname, rotor, gear, line) in &ext.drives {
        match mjoints.iter_mut().find(|j| j.name == *jname) {
            Some(j) => {
                j.drive.rotor_inertia = *rotor;
                j.drive.gear_ratio = *gear;
            }
            None => ctx.warnings.push(format!(
                "{file}:{line}: <kinodyn_drive joint=\"{jname}\">: no moving joint of the model has that name; ignored"
            )),
        }
    }

    // the tool: the extension's, else the tip, else the chain's last link
    let mut tool_urdf: Option<usize> = None;
    if let Some((tname, line)) = &ext.tool {
        match link_index.get(tname.as_str()).copied() {
            Some(l) if matches!(placement[l], Some((Some(_), _))) => tool_urdf = Some(l),
            _ => ctx.warnings.push(format!(
                "{file}:{line}: <kinodyn tool=\"{tname}\">: no link of the selected chain below the base has that name; the default tool is used"
            )),
        }
    }
    let tool_urdf = match (tool_urdf, tip) {
        (Some(l), _) => l,
        (None, Some(t)) => t,
        (None, None) => {
            let mut l = match urdf_joint_of.iter().rev().flatten().next() {
                Some(&last) => joints[last].child,
                None => base,
            };
            while let [k] = child_joints[l].as_slice() {
                if joints[*k].kind != UKind::Fixed {
                    break;
                }
                l = joints[*k].child;
            }
            l
        }
    };
    let (tool_link, t_flange_tool) = match placement[tool_urdf] {
        Some((Some(b), t)) => (b, t),
        _ => {
            return Err(Error::InvalidArgument(format!(
                "{file}: the tool link \"{}\" is fixed to the base; choose a tip link below a moving joint",
                links[tool_urdf].name
            )));
        }
    };
    let mut parts = ModelParts {
        name,
        description: String::new(),
        source: format!("URDF {file}"),
        joints: mjoints,
        links: mlinks,
        gravity: ext.gravity.unwrap_or(Vec3::new(0.0, 0.0, -9.81)),
        t_world_base: Se3::identity(),
        t_flange_tool,
        tool_link,
        task: None,
        payload: None,
        frames,
        base_visuals,
    };

    // link frames and base frame written by kinodyn's exporter
    for (body, frame, line) in &ext.links {
        let i = parts.links.iter().position(|l| l.name == *body);
        let f = parts
            .frames
            .iter()
            .position(|f| f.name == *frame && f.link.is_some() && f.link == i);
        match (i, f) {
            (Some(i), Some(f)) => {
                let fr = parts.frames.remove(f);
                relocate_link(&mut parts, i, &fr.t_link_frame);
                parts.links[i].name = fr.name;
            }
            _ => ctx.warnings.push(format!(
                "{file}:{line}: <kinodyn_link body=\"{body}\" frame=\"{frame}\">: no frame of that name is fixed to a moving link of that name; ignored"
            )),
        }
    }
    if let Some((bname, line)) = &ext.base {
        let f = parts
            .frames
            .iter()
            .position(|f| f.name == *bname && f.link.is_none());
        match f {
            Some(f) if ext_base_applies => {
                let fr = parts.frames.remove(f);
                relocate_base(&mut parts, &fr.t_link_frame);
            }
            _ => ctx.warnings.push(format!(
                "{file}:{line}: <kinodyn base=\"{bname}\">: no frame of that name is fixed to the root link; ignored"
            )),
        }
    }
    let model = Model::from_parts_lenient(parts).map_err(|e| match e {
        Error::InvalidModel { location, msg } => Error::InvalidModel {
            location: format!("{file}: {location}"),
            msg,
        },
        other => other,
    })?;
    Ok(UrdfImport {
        model,
        warnings: ctx.warnings,
    })
}

/// Makes the link frame of link `i` the frame at `t_body_new` in its current
/// link frame, re-expressing everything given in that frame.
fn relocate_link(p: &mut ModelParts, i: usize, t_old_new: &Se3) {
    let inv = t_old_new.inverse();
    let l = &mut p.links[i];
    l.t_joint_link = l.t_joint_link * *t_old_new;
    l.inertial = l.inertial.map(|b| b.transformed(&inv));
    for v in &mut l.visuals {
        v.origin = inv * v.origin;
    }
    for j in p.joints.iter_mut().filter(|j| j.parent == Some(i)) {
        j.t_parent_joint = inv * j.t_parent_joint;
    }
    for f in p.frames.iter_mut().filter(|f| f.link == Some(i)) {
        f.t_link_frame = inv * f.t_link_frame;
    }
    if p.tool_link == i {
        p.t_flange_tool = inv * p.t_flange_tool;
    }
}

/// Makes the frame at `t_world_base` (in the current base frame) the base frame.
fn relocate_base(p: &mut ModelParts, t_world_base: &Se3) {
    let inv = t_world_base.inverse();
    p.t_world_base = *t_world_base;
    for j in p.joints.iter_mut().filter(|j| j.parent.is_none()) {
        j.t_parent_joint = inv * j.t_parent_joint;
    }
    for f in p.frames.iter_mut().filter(|f| f.link.is_none()) {
        f.t_link_frame = inv * f.t_link_frame;
    }
    for v in &mut p.base_visuals {
        v.origin = inv * v.origin;
    }
}

/// Materials defined under `<robot>`: name to colour (`None`: no `<color>`).
fn robot_materials(ctx: &Ctx, robot: Node) -> Result<HashMap<String, Option<[f32; 3]>>> {
    let mut out = HashMap::new();
    for m in children(robot, "material") {
        let name = ctx.req(m, "name", "")?;
        out.insert(
            name.to_string(),
            color_of(ctx, m, &format!("material \"{name}\": "))?,
        );
    }
    Ok(out)
}

fn color_of(ctx: &Ctx, material: Node, owner: &str) -> Result<Option<[f32; 3]>> {
    let Some(c) = child(material, "color") else {
        return Ok(None);
    };
    let Some(v) = ctx.numbers(c, "rgba", 4, owner)? else {
        return Ok(None);
    };
    if v.iter().any(|x| !(0.0..=1.0).contains(x)) {
        return Err(ctx.err(
            c,
            format!(
                "{owner}<color rgba=\"{}\">: each channel must be in [0, 1]",
                c.attribute("rgba").unwrap_or_default()
            ),
        ));
    }
    Ok(Some([v[0] as f32, v[1] as f32, v[2] as f32]))
}

fn parse_geometry(ctx: &mut Ctx, g: Node, owner: &str) -> Result<Option<Geom>> {
    let Some(shape) = g.children().find(|c| c.is_element()) else {
        ctx.warn(g, format!("{owner}<geometry> is empty; skipped"));
        return Ok(None);
    };
    let positive = |ctx: &Ctx, n: Node, attr: &str| -> Result<f64> {
        let v = ctx.req_number(n, attr, owner)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(ctx.err(
                n,
                format!("{owner}<{} {attr}=\"{v}\">: must be > 0", tag(&n)),
            ))
        }
    };
    Ok(Some(match tag(&shape) {
        "box" => {
            let size = ctx.numbers(shape, "size", 3, owner)?.ok_or_else(|| {
                ctx.err(shape, format!("{owner}<box>: missing attribute \"size\""))
            })?;
            if size.iter().any(|v| *v <= 0.0) {
                return Err(ctx.err(shape, format!("{owner}<box size>: every edge must be > 0")));
            }
            Geom::Shape(Shape::Box {
                size: Vec3::new(size[0], size[1], size[2]),
            })
        }
        "cylinder" => Geom::Shape(Shape::Cylinder {
            radius: positive(ctx, shape, "radius")?,
            length: positive(ctx, shape, "length")?,
        }),
        "sphere" => Geom::Shape(Shape::Sphere {
            radius: positive(ctx, shape, "radius")?,
        }),
        "mesh" => {
            let filename = ctx.req(shape, "filename", owner)?.to_string();
            let scale = match ctx.vec3(shape, "scale", owner)? {
                None => 1.0,
                Some(s) if s.x == s.y && s.y == s.z && s.x > 0.0 => s.x,
                Some(s) => {
                    ctx.warn(
                        shape,
                        format!(
                            "{owner}mesh \"{filename}\" has scale {} {} {}; only a uniform positive scale is supported; skipped",
                            s.x, s.y, s.z
                        ),
                    );
                    return Ok(None);
                }
            };
            Geom::Mesh(filename, scale)
        }
        other => {
            ctx.warn(
                shape,
                format!("{owner}geometry <{other}> is not supported; skipped"),
            );
            return Ok(None);
        }
    }))
}

fn parse_link(
    ctx: &mut Ctx,
    n: Node,
    name: &str,
    materials: &HashMap<String, Option<[f32; 3]>>,
) -> Result<ULink> {
    let owner = format!("link \"{name}\": ");
    let line = ctx.line(n);
    let inertial = match child(n, "inertial") {
        None => None,
        Some(it) => {
            let frame = ctx.origin(it, &owner)?;
            let m = child(it, "mass")
                .ok_or_else(|| ctx.err(it, format!("{owner}<inertial> has no <mass>")))?;
            let mass = ctx.req_number(m, "value", &owner)?;
            let inertia = match child(it, "inertia") {
                None => Mat3::zeros(),
                Some(t) => {
                    let g = |a: &str| ctx.req_number(t, a, &owner);
                    let (xx, xy, xz, yy, yz, zz) = (
                        g("ixx")?,
                        g("ixy")?,
                        g("ixz")?,
                        g("iyy")?,
                        g("iyz")?,
                        g("izz")?,
                    );
                    Mat3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
                }
            };
            if mass < 0.0 {
                return Err(ctx.err(
                    m,
                    format!("{owner}<mass value=\"{mass}\">: a mass cannot be negative"),
                ));
            }
            if mass == 0.0 {
                if inertia != Mat3::zeros() {
                    return Err(ctx.err(
                        m,
                        format!("{owner}<mass value=\"0\"> with a non-zero inertia: give the mass, or zero inertia for a massless link"),
                    ));
                }
                None
            } else {
                // the origin places the inertia's frame: its xyz is the
                // centre of mass, its rpy turns the tensor's axes (not the
                // centre of mass)
                let b = Inertial::from_frame(mass, Vec3::zeros(), inertia, &frame);
                let loc = format!("{}: link \"{name}\" (line {line})", ctx.file);
                check_inertial_values(&b, &loc)?;
                if let Err(e) = check_inertial_physical(&b, &loc) {
                    let what = match e {
                        Error::InvalidModel { location, msg } => format!("{location}: {msg}"),
                        other => other.to_string(),
                    };
                    ctx.warnings.push(format!(
                        "{what}; kept as given (the algorithms compute with it, as Pinocchio does)"
                    ));
                }
                Some(b)
            }
        }
    };
    // collision STL meshes, for visuals the viewer cannot read
    let mut stl_collision: Option<(Se3, String, f64)> = None;
    for c in children(n, "collision") {
        if let Some(g) = child(c, "geometry") {
            if let Some(m) = child(g, "mesh") {
                let f = m.attribute("filename").unwrap_or_default();
                if is_stl(f) && stl_collision.is_none() {
                    let mut quiet = Ctx {
                        file: ctx.file,
                        doc: ctx.doc,
                        base_dir: ctx.base_dir,
                        opts: ctx.opts,
                        warnings: Vec::new(),
                    };
                    if let Some(Geom::Mesh(file, scale)) = parse_geometry(&mut quiet, g, &owner)? {
                        stl_collision = Some((ctx.origin(c, &owner)?, file, scale));
                    }
                }
            }
        }
    }
    let mut visuals = Vec::new();
    for v in children(n, "visual") {
        let Some(g) = child(v, "geometry") else {
            ctx.warn(v, format!("{owner}<visual> has no <geometry>; skipped"));
            continue;
        };
        let mut origin = ctx.origin(v, &owner)?;
        let shape = match parse_geometry(ctx, g, &owner)? {
            None => continue,
            Some(Geom::Shape(s)) => s,
            Some(Geom::Mesh(file, scale)) if is_stl(&file) => Shape::Mesh {
                path: ctx.resolve_mesh(g, &file, &owner)?,
                scale,
            },
            Some(Geom::Mesh(file, _)) => match &stl_collision {
                Some((co, cf, cs)) => {
                    ctx.warn(
                        g,
                        format!("{owner}visual mesh \"{file}\" is not STL; the collision mesh \"{cf}\" is shown instead"),
                    );
                    origin = *co;
                    Shape::Mesh {
                        path: ctx.resolve_mesh(g, cf, &owner)?,
                        scale: *cs,
                    }
                }
                None => {
                    ctx.warn(
                        g,
                        format!("{owner}visual mesh \"{file}\" is not STL (the viewer reads STL only) and the link has no STL collision mesh; skipped"),
                    );
                    continue;
                }
            },
        };
        let color = match child(v, "material") {
            None => None,
            Some(m) => match color_of(ctx, m, &owner)? {
                Some(c) => Some(c),
                None => match m.attribute("name") {
                    Some(mn) => match materials.get(mn) {
                        Some(c) => *c,
                        None => {
                            ctx.warn(
                                m,
                                format!("{owner}material \"{mn}\" is not defined; default colour"),
                            );
                            None
                        }
                    },
                    None => None,
                },
            },
        };
        visuals.push(Visual {
            shape,
            origin,
            color,
        });
    }
    Ok(ULink {
        name: name.to_string(),
        line,
        inertial,
        visuals,
    })
}

fn parse_joint(
    ctx: &Ctx,
    n: Node,
    links: &[ULink],
    link_index: &HashMap<String, usize>,
) -> Result<UJoint> {
    let name = ctx.req(n, "name", "")?.to_string();
    let owner = format!("joint \"{name}\": ");
    let ty = ctx.req(n, "type", &owner)?;
    let kind = match ty {
        "revolute" => UKind::Revolute,
        "continuous" => UKind::Continuous,
        "prismatic" => UKind::Prismatic,
        "fixed" => UKind::Fixed,
        "floating" => UKind::Floating,
        "planar" => UKind::Planar,
        other => {
            let hint = crate::units::nearest(other, JOINT_TYPES.split(", "))
                .map(|h| format!("; did you mean \"{h}\"?"))
                .unwrap_or_default();
            return Err(ctx.err(
                n,
                format!("{owner}unknown type \"{other}\"{hint} (valid types: {JOINT_TYPES})"),
            ));
        }
    };
    let end = |which: &'static str| -> Result<usize> {
        let e = child(n, which)
            .ok_or_else(|| ctx.err(n, format!("{owner}missing <{which} link=\"...\">")))?;
        let l = ctx.req(e, "link", &owner)?;
        link_index.get(l).copied().ok_or_else(|| {
            let hint = crate::units::nearest(l, links.iter().map(|x| x.name.as_str()))
                .map(|h| format!("; did you mean \"{h}\"?"))
                .unwrap_or_default();
            ctx.err(
                e,
                format!("{owner}<{which} link=\"{l}\">: no link is called \"{l}\"{hint}"),
            )
        })
    };
    let parent = end("parent")?;
    let child_link = end("child")?;
    if parent == child_link {
        return Err(ctx.err(
            n,
            format!("{owner}the parent and the child are the same link"),
        ));
    }
    let origin = ctx.origin(n, &owner)?;
    let axis = match child(n, "axis") {
        None => Vec3::x(),
        Some(a) => {
            let v = ctx.vec3(a, "xyz", &owner)?.unwrap_or_else(Vec3::x);
            let norm = v.norm();
            if norm == 0.0 && kind != UKind::Fixed {
                return Err(ctx.err(
                    a,
                    format!("{owner}<axis xyz=\"0 0 0\">: the axis must not be zero"),
                ));
            }
            if norm == 0.0 { Vec3::x() } else { v / norm }
        }
    };
    let mut limits = Limits::default();
    if let Some(l) = child(n, "limit") {
        let lower = ctx.number(l, "lower", &owner)?;
        let upper = ctx.number(l, "upper", &owner)?;
        if matches!(kind, UKind::Revolute | UKind::Prismatic)
            && (lower.is_some() || upper.is_some())
        {
            let (lo, hi) = (lower.unwrap_or(0.0), upper.unwrap_or(0.0));
            if lo > hi {
                return Err(ctx.err(
                    l,
                    format!("{owner}<limit lower=\"{lo}\" upper=\"{hi}\">: lower is above upper"),
                ));
            }
            limits.position = Some((lo, hi));
        }
        for (attr, slot) in [
            ("velocity", &mut limits.velocity),
            ("effort", &mut limits.effort),
        ] {
            if let Some(v) = ctx.number(l, attr, &owner)? {
                if v < 0.0 {
                    return Err(ctx.err(l, format!("{owner}<limit {attr}=\"{v}\">: must be >= 0")));
                }
                *slot = (v > 0.0).then_some(v);
            }
        }
    }
    let (mut damping, mut friction) = (0.0, 0.0);
    if let Some(d) = child(n, "dynamics") {
        damping = ctx.number(d, "damping", &owner)?.unwrap_or(0.0);
        friction = ctx.number(d, "friction", &owner)?.unwrap_or(0.0);
        for (attr, v) in [("damping", damping), ("friction", friction)] {
            if v < 0.0 {
                return Err(ctx.err(d, format!("{owner}<dynamics {attr}=\"{v}\">: must be >= 0")));
            }
        }
    }
    let mimic = match child(n, "mimic") {
        None => None,
        Some(m) => Some((
            ctx.req(m, "joint", &owner)?.to_string(),
            ctx.number(m, "multiplier", &owner)?.unwrap_or(1.0),
            ctx.number(m, "offset", &owner)?.unwrap_or(0.0),
        )),
    };
    Ok(UJoint {
        name,
        line: ctx.line(n),
        kind,
        parent,
        child: child_link,
        origin,
        axis,
        limits,
        damping,
        friction,
        mimic,
    })
}

fn parse_extension(ctx: &mut Ctx, robot: Node) -> Result<Extension> {
    let mut ext = Extension::default();
    for (k, e) in children(robot, "kinodyn").enumerate() {
        if k > 0 {
            ctx.warn(e, "a second <kinodyn> element is ignored");
            continue;
        }
        let line = ctx.line(e);
        ext.tool = e.attribute("tool").map(|t| (t.to_string(), line));
        ext.base = e.attribute("base").map(|t| (t.to_string(), line));
        ext.gravity = ctx.vec3(e, "gravity", "")?;
    }
    for e in children(robot, "kinodyn_link") {
        let line = ctx.line(e);
        ext.links.push((
            ctx.req(e, "body", "")?.to_string(),
            ctx.req(e, "frame", "")?.to_string(),
            line,
        ));
    }
    for e in children(robot, "kinodyn_drive") {
        let line = ctx.line(e);
        let j = ctx.req(e, "joint", "")?.to_string();
        let owner = format!("joint \"{j}\": ");
        ext.drives.push((
            j.clone(),
            ctx.number(e, "rotor_inertia", &owner)?.unwrap_or(0.0),
            ctx.number(e, "gear_ratio", &owner)?.unwrap_or(1.0),
            line,
        ));
    }
    Ok(ext)
}

// ---------------------------------------------------------------- writing

/// Escapes text for an XML attribute value.
fn xml(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            '\t' => out.push_str("&#9;"),
            c if (c as u32) < 0x20 => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

/// Shortest text that reads back to the same `f64`.
fn num(v: f64) -> String {
    format!("{:?}", v + 0.0)
}

fn nums(v: &[f64]) -> String {
    v.iter().map(|x| num(*x)).collect::<Vec<_>>().join(" ")
}

fn rpy_rotation(a: &[f64; 3]) -> Mat3 {
    Rpy {
        roll: a[0],
        pitch: a[1],
        yaw: a[2],
    }
    .to_rotation()
}

/// Roll, pitch, yaw of a rotation, robust at gimbal lock: starting from
/// [`Rpy::from_rotation`], each angle is refitted in turn (the best rotation
/// about its axis given the other two) and the angles that reproduce `r`
/// best, recomputed by [`Rpy::to_rotation`], are kept.
pub(crate) fn robust_rpy(r: &Mat3) -> [f64; 3] {
    let err = |a: &[f64; 3]| (rpy_rotation(a) - r).abs().max();
    let mut cur = Rpy::from_rotation(r).to_array();
    let mut best = (err(&cur), cur);
    let rx = |a: f64| rotation_about(&Vec3::x(), a);
    let ry = |a: f64| rotation_about(&Vec3::y(), a);
    let rz = |a: f64| rotation_about(&Vec3::z(), a);
    for _ in 0..6 {
        if best.0 == 0.0 {
            break;
        }
        // yaw: Rz = R (Ry Rx)^T
        let m = r * (ry(cur[1]) * rx(cur[0])).transpose();
        cur[2] = (m[(1, 0)] - m[(0, 1)]).atan2(m[(0, 0)] + m[(1, 1)]);
        // roll: Rx = (Rz Ry)^T R
        let m = (rz(cur[2]) * ry(cur[1])).transpose() * r;
        cur[0] = (m[(2, 1)] - m[(1, 2)]).atan2(m[(1, 1)] + m[(2, 2)]);
        // pitch: Ry = Rz^T R Rx^T
        let m = rz(cur[2]).transpose() * r * rx(cur[0]).transpose();
        cur[1] = (m[(0, 2)] - m[(2, 0)]).atan2(m[(0, 0)] + m[(2, 2)]);
        let e = err(&cur);
        if e < best.0 {
            best = (e, cur);
        }
    }
    best.1.map(|x| x + 0.0)
}

fn origin_xml(out: &mut String, indent: &str, t: &Se3) {
    if *t == Se3::identity() {
        return;
    }
    let _ = write!(
        out,
        "{indent}<origin xyz=\"{}\"",
        nums(t.translation.as_slice())
    );
    if t.rotation != Mat3::identity() {
        let _ = write!(out, " rpy=\"{}\"", nums(&robust_rpy(&t.rotation)));
    }
    let _ = writeln!(out, "/>");
}

/// Link and joint names of the exported file, unique in each namespace.
struct Names {
    taken: HashSet<String>,
}

impl Names {
    fn fresh(&mut self, want: &str) -> String {
        let mut name = want.to_string();
        let mut k = 1;
        while self.taken.contains(&name) {
            name = format!("{want}_{k}");
            k += 1;
        }
        self.taken.insert(name.clone());
        name
    }
}

fn visuals_xml(out: &mut String, link: &str, visuals: &[Visual], t: &Se3) {
    for (k, v) in visuals.iter().enumerate() {
        let _ = writeln!(out, "    <visual>");
        origin_xml(out, "      ", &(*t * v.origin));
        let _ = writeln!(out, "      <geometry>");
        match &v.shape {
            Shape::Box { size } => {
                let _ = writeln!(out, "        <box size=\"{}\"/>", nums(size.as_slice()));
            }
            Shape::Cylinder { radius, length } => {
                let _ = writeln!(
                    out,
                    "        <cylinder radius=\"{}\" length=\"{}\"/>",
                    num(*radius),
                    num(*length)
                );
            }
            Shape::Sphere { radius } => {
                let _ = writeln!(out, "        <sphere radius=\"{}\"/>", num(*radius));
            }
            Shape::Mesh { path, scale } => {
                let _ = writeln!(
                    out,
                    "        <mesh filename=\"{}\" scale=\"{}\"/>",
                    xml(path),
                    nums(&[*scale; 3])
                );
            }
        }
        let _ = writeln!(out, "      </geometry>");
        if let Some(c) = v.color {
            let _ = writeln!(
                out,
                "      <material name=\"{}\"><color rgba=\"{:?} {:?} {:?} 1\"/></material>",
                xml(&format!("{link}_visual{}", k + 1)),
                c[0],
                c[1],
                c[2]
            );
        }
        let _ = writeln!(out, "    </visual>");
    }
}

fn fixed_joint_xml(out: &mut String, name: &str, parent: &str, child: &str, t: &Se3) {
    let _ = writeln!(out, "  <joint name=\"{}\" type=\"fixed\">", xml(name));
    origin_xml(out, "    ", t);
    let _ = writeln!(out, "    <parent link=\"{}\"/>", xml(parent));
    let _ = writeln!(out, "    <child link=\"{}\"/>", xml(child));
    let _ = writeln!(out, "  </joint>");
}

/// Writes `model` as URDF. Importing the text ([`parse_urdf_str`]) gives
/// the same kinematics and dynamics (to rounding): same tool pose, frames,
/// Jacobians, M(q), joint forces and gravity, and the same link frames and
/// names. How:
///
/// - a flipped joint gets the negated axis, an offset is folded into the
///   joint's origin (`origin * motion(axis, offset)`); limits stay on q;
///   a revolute joint without position limits is `continuous`;
/// - a link whose link frame is not its joint's body frame (a standard D-H
///   link) is written as a moving link `NAME_body` carrying its inertial and
///   visuals, with the link frame as a fixed child link `NAME` (where its
///   children and frames attach), recorded in `<kinodyn_link body frame>`;
/// - the payload is merged into the tool link's inertial; the tool is a
///   fixed child link `tool` (unless it is a link or frame already), named in
///   `<kinodyn tool>` together with the gravity;
/// - a base transform becomes a root link `world` with the base link
///   `base_link` fixed to it, recorded in `<kinodyn base>`; frames are fixed
///   joints to empty links; base visuals go on the base link;
/// - drive friction is `<dynamics damping friction>`, rotor inertia and gear
///   ratio go in `<kinodyn_drive joint rotor_inertia gear_ratio>`.
///
/// Numbers are shortest round-trip decimals; every name is XML-escaped.
/// Mesh paths are written as stored (relative ones relative to the file
/// that will hold the URDF). The model's description, task space and the
/// per-joint limits' units are not written.
///
/// Errors: [`Error::Unsupported`] for a helical, universal, spherical or
/// translation joint, which URDF cannot describe.
pub fn model_to_urdf(model: &Model) -> Result<String> {
    let p = model.parts();
    let mut links_taken: HashSet<String> = p.links.iter().map(|l| l.name.clone()).collect();
    links_taken.extend(p.frames.iter().map(|f| f.name.clone()));
    let mut lnames = Names { taken: links_taken };
    let mut jnames = Names {
        taken: p.joints.iter().map(|j| j.name.clone()).collect(),
    };
    let mut out = String::new();
    let _ = writeln!(out, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        out,
        "<!-- written by kinodyn (docs/file-formats.md, URDF); the kinodyn elements are ignored by other URDF tools -->"
    );
    let _ = writeln!(out, "<robot name=\"{}\">", xml(&p.name));

    // base
    // the root link is the base frame; with a base transform it is the
    // world, and the base frame a fixed child of it
    let reused_base = p.frames.iter().position(|f| {
        f.link.is_none() && f.t_link_frame == Se3::identity() && p.t_world_base == Se3::identity()
    });
    let base_name = match reused_base {
        Some(k) => p.frames[k].name.clone(),
        None => lnames.fresh("base_link"),
    };
    let world = (p.t_world_base != Se3::identity()).then(|| lnames.fresh("world"));

    // tool
    let tool_frame = p
        .frames
        .iter()
        .find(|f| f.link == Some(p.tool_link) && f.t_link_frame == p.t_flange_tool)
        .map(|f| f.name.clone());
    let (tool_name, new_tool) = match tool_frame {
        Some(n) => (n, false),
        None if p.t_flange_tool == Se3::identity() => (p.links[p.tool_link].name.clone(), false),
        None => (lnames.fresh("tool"), true),
    };
    let bodies: Vec<Option<String>> = p
        .links
        .iter()
        .map(|l| {
            (l.t_joint_link != Se3::identity()).then(|| lnames.fresh(&format!("{}_body", l.name)))
        })
        .collect();

    let _ = write!(
        out,
        "  <kinodyn tool=\"{}\" gravity=\"{}\"",
        xml(&tool_name),
        nums(p.gravity.as_slice())
    );
    if world.is_some() {
        let _ = write!(out, " base=\"{}\"", xml(&base_name));
    }
    let _ = writeln!(out, "/>");
    for (l, b) in p.links.iter().zip(&bodies) {
        if let Some(b) = b {
            let _ = writeln!(
                out,
                "  <kinodyn_link body=\"{}\" frame=\"{}\"/>",
                xml(b),
                xml(&l.name)
            );
        }
    }
    for j in &p.joints {
        if j.drive.rotor_inertia != 0.0 || j.drive.gear_ratio != 1.0 {
            let _ = writeln!(
                out,
                "  <kinodyn_drive joint=\"{}\" rotor_inertia=\"{}\" gear_ratio=\"{}\"/>",
                xml(&j.name),
                num(j.drive.rotor_inertia),
                num(j.drive.gear_ratio)
            );
        }
    }

    if let Some(w) = &world {
        let _ = writeln!(out, "  <link name=\"{}\"/>", xml(w));
        let jn = jnames.fresh(&format!("{w}_to_{base_name}"));
        fixed_joint_xml(&mut out, &jn, w, &base_name, &p.t_world_base);
    }
    if p.base_visuals.is_empty() {
        let _ = writeln!(out, "  <link name=\"{}\"/>", xml(&base_name));
    } else {
        let _ = writeln!(out, "  <link name=\"{}\">", xml(&base_name));
        visuals_xml(&mut out, &base_name, &p.base_visuals, &Se3::identity());
        let _ = writeln!(out, "  </link>");
    }

    for (i, (j, l)) in p.joints.iter().zip(&p.links).enumerate() {
        let parent = match j.parent {
            Some(k) => p.links[k].name.as_str(),
            None => base_name.as_str(),
        };
        let moving = bodies[i].as_deref().unwrap_or(&l.name);
        let ty = match (j.kind, j.limits.position) {
            (JointKind::Revolute, Some(_)) => "revolute",
            (JointKind::Revolute, None) => "continuous",
            (JointKind::Prismatic, _) => "prismatic",
            (JointKind::FreeFlyer, _) => "floating",
            (JointKind::Planar, _) => "planar",
            (other, _) => {
                return Err(Error::Unsupported(format!(
                    "joint \"{}\" is {}, which URDF cannot describe (it has revolute, continuous, prismatic, planar, floating and fixed joints); write the model as TOML instead",
                    j.name,
                    other.as_str()
                )));
            }
        };
        let _ = writeln!(out, "  <joint name=\"{}\" type=\"{ty}\">", xml(&j.name));
        let origin = if j.offset == 0.0 {
            j.t_parent_joint
        } else {
            j.t_parent_joint * j.kind.motion(&j.axis, j.offset)
        };
        origin_xml(&mut out, "    ", &origin);
        let _ = writeln!(out, "    <parent link=\"{}\"/>", xml(parent));
        let _ = writeln!(out, "    <child link=\"{}\"/>", xml(moving));
        if j.kind.is_scalar() {
            let _ = writeln!(
                out,
                "    <axis xyz=\"{}\"/>",
                nums((j.axis * j.sign()).as_slice())
            );
        } else if j.kind == JointKind::Planar {
            let _ = writeln!(out, "    <axis xyz=\"0 0 1\"/>");
        }
        if let Some(m) = &j.mimic {
            let _ = writeln!(
                out,
                "    <mimic joint=\"{}\" multiplier=\"{}\" offset=\"{}\"/>",
                xml(&p.joints[m.joint].name),
                num(m.multiplier),
                num(m.offset)
            );
        }
        let lim = &j.limits;
        if lim.position.is_some()
            || lim.velocity.is_some()
            || lim.effort.is_some()
            || ty != "continuous"
        {
            let _ = write!(out, "    <limit");
            if let Some((lo, hi)) = lim.position {
                let _ = write!(out, " lower=\"{}\" upper=\"{}\"", num(lo), num(hi));
            }
            let _ = writeln!(
                out,
                " effort=\"{}\" velocity=\"{}\"/>",
                num(lim.effort.unwrap_or(0.0)),
                num(lim.velocity.unwrap_or(0.0))
            );
        }
        if j.drive.viscous != 0.0 || j.drive.coulomb != 0.0 {
            let _ = writeln!(
                out,
                "    <dynamics damping=\"{}\" friction=\"{}\"/>",
                num(j.drive.viscous),
                num(j.drive.coulomb)
            );
        }
        let _ = writeln!(out, "  </joint>");
        // the moving link: mass properties (payload included) and shapes in
        // the body frame
        let tjl = &l.t_joint_link;
        let b = model.link_inertial(i);
        let _ = writeln!(out, "  <link name=\"{}\">", xml(moving));
        if b.mass > 0.0 {
            let com = tjl.transform_point(&b.com);
            let r = &tjl.rotation;
            let inertia = r * b.inertia * r.transpose();
            let _ = writeln!(out, "    <inertial>");
            let _ = writeln!(out, "      <origin xyz=\"{}\"/>", nums(com.as_slice()));
            let _ = writeln!(out, "      <mass value=\"{}\"/>", num(b.mass));
            let _ = writeln!(
                out,
                "      <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>",
                num(inertia[(0, 0)]),
                num(inertia[(0, 1)]),
                num(inertia[(0, 2)]),
                num(inertia[(1, 1)]),
                num(inertia[(1, 2)]),
                num(inertia[(2, 2)])
            );
            let _ = writeln!(out, "    </inertial>");
        }
        visuals_xml(&mut out, moving, &l.visuals, tjl);
        let _ = writeln!(out, "  </link>");
        if let Some(body) = &bodies[i] {
            let jn = jnames.fresh(&format!("{}_frame", l.name));
            fixed_joint_xml(&mut out, &jn, body, &l.name, tjl);
            let _ = writeln!(out, "  <link name=\"{}\"/>", xml(&l.name));
        }
    }
    for (k, f) in p.frames.iter().enumerate() {
        if Some(k) == reused_base {
            continue;
        }
        let parent = match f.link {
            Some(i) => p.links[i].name.as_str(),
            None => base_name.as_str(),
        };
        let jn = jnames.fresh(&format!("{}_joint", f.name));
        fixed_joint_xml(&mut out, &jn, parent, &f.name, &f.t_link_frame);
        let _ = writeln!(out, "  <link name=\"{}\"/>", xml(&f.name));
    }
    if new_tool {
        let jn = jnames.fresh(&format!("{tool_name}_joint"));
        fixed_joint_xml(
            &mut out,
            &jn,
            &p.links[p.tool_link].name,
            &tool_name,
            &p.t_flange_tool,
        );
        let _ = writeln!(out, "  <link name=\"{}\"/>", xml(&tool_name));
    }
    let _ = writeln!(out, "</robot>");
    Ok(out)
}

/// Writes `model` as a URDF file ([`model_to_urdf`]) through a temporary file
/// renamed into place; refuses to replace an existing file unless `overwrite`.
pub fn write_urdf_file(model: &Model, path: &Path, overwrite: bool) -> Result<()> {
    let text = model_to_urdf(model)?;
    super::write_atomically(path, overwrite, |w, name| {
        w.write_all(text.as_bytes()).map_err(|cause| Error::Io {
            path: name.to_string(),
            cause,
        })
    })
}
