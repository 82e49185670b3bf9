//! Link geometry: primitive shapes and STL meshes placed in link frames,
//! their triangle meshes, and mass properties from geometry
//! ([`mass_properties`]). Default shapes drawn from a model's kinematics and
//! the meshes a viewer draws are in [`crate::visuals`].
//!
//! Every mesh is in metres, in the frame named by its function; a closed mesh
//! is consistently oriented with outward normals (counter-clockwise seen from
//! outside), which is what [`check_closed`] verifies.

mod mass;
mod stl;

pub use mass::{MassProperties, check_closed, mass_properties};
pub use stl::{read_stl, read_stl_bytes, stl_binary_bytes};

use crate::error::{Error, Result};
use crate::math::{Mat3, Vec3};
use crate::spatial::Inertial;
use crate::spatial::Se3;
use std::f64::consts::{PI, TAU};
use std::path::Path;

/// A solid's shape in its own frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A box centred on the origin with edge lengths `size` (x, y, z), m.
    Box {
        /// Edge lengths, m.
        size: Vec3,
    },
    /// A cylinder along z, centred on the origin.
    Cylinder {
        /// Radius, m.
        radius: f64,
        /// Length along z, m.
        length: f64,
    },
    /// A sphere centred on the origin.
    Sphere {
        /// Radius, m.
        radius: f64,
    },
    /// A closed triangle mesh in an STL file.
    Mesh {
        /// The file, as written (relative paths are resolved by the caller,
        /// e.g. against the model file's directory).
        path: String,
        /// Multiplies the file's coordinates to give metres (0.001 for mm).
        scale: f64,
    },
}

/// A shape placed in a link frame, with an optional colour.
#[derive(Clone, Debug, PartialEq)]
pub struct Visual {
    /// The shape.
    pub shape: Shape,
    /// Pose of the shape's frame in the link frame.
    pub origin: Se3,
    /// RGB in `[0, 1]`; `None` for the link's default colour.
    pub color: Option<[f32; 3]>,
}

/// An indexed triangle mesh, metres.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    /// Vertex positions.
    pub vertices: Vec<Vec3>,
    /// Triangles as indices into `vertices`, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

impl TriMesh {
    /// The mesh moved by `t_a_self` (its frame's pose in frame `a`).
    pub fn transformed(&self, t_a_self: &Se3) -> TriMesh {
        TriMesh {
            vertices: self
                .vertices
                .iter()
                .map(|v| t_a_self.transform_point(v))
                .collect(),
            triangles: self.triangles.clone(),
        }
    }

    /// Appends `other` (indices shifted).
    pub fn append(&mut self, other: &TriMesh) {
        let base = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&other.vertices);
        self.triangles
            .extend(other.triangles.iter().map(|t| t.map(|i| i + base)));
    }
}

fn positive(what: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidArgument(format!(
            "{what} must be positive and finite, got {v}"
        )))
    }
}

impl Shape {
    /// An error unless every dimension (and a mesh's scale) is finite and positive.
    pub fn validate(&self) -> Result<()> {
        match self {
            Shape::Box { size } => {
                for (k, v) in size.iter().enumerate() {
                    positive(&format!("box size[{}]", k + 1), *v)?;
                }
                Ok(())
            }
            Shape::Cylinder { radius, length } => {
                positive("cylinder radius", *radius)?;
                positive("cylinder length", *length)
            }
            Shape::Sphere { radius } => positive("sphere radius", *radius),
            Shape::Mesh { path, scale } => positive(&format!("scale of mesh {path}"), *scale),
        }
    }

    /// The exact mass properties of a primitive of uniform `density` in its
    /// own frame (box `m (b^2 + c^2) / 12`; cylinder `m (3 r^2 + l^2) / 12`
    /// and `m r^2 / 2`; sphere `2 m r^2 / 5`); a mesh is read (relative paths
    /// against `base_dir`) and integrated by [`mass_properties`].
    pub fn mass_properties(&self, density: f64, base_dir: Option<&Path>) -> Result<MassProperties> {
        self.validate()?;
        positive("density", density)?;
        let (volume, diag) = match self {
            Shape::Box { size } => {
                let v = size.x * size.y * size.z;
                let (x2, y2, z2) = (size.x * size.x, size.y * size.y, size.z * size.z);
                (v, Vec3::new(y2 + z2, x2 + z2, x2 + y2) / 12.0)
            }
            Shape::Cylinder { radius, length } => {
                let r2 = radius * radius;
                let side = (3.0 * r2 + length * length) / 12.0;
                (PI * r2 * length, Vec3::new(side, side, r2 / 2.0))
            }
            Shape::Sphere { radius } => {
                let r2 = radius * radius;
                (4.0 / 3.0 * PI * r2 * radius, Vec3::repeat(0.4 * r2))
            }
            Shape::Mesh { path, .. } => {
                // name the file: a link can have several meshes
                return mass_properties(&self.tessellate_in(32, base_dir)?, density).map_err(|e| {
                    match e {
                        Error::InvalidMesh(msg) => Error::InvalidMesh(format!("{path}: {msg}")),
                        e => e,
                    }
                });
            }
        };
        let mass = volume * density;
        Ok(MassProperties {
            volume,
            mass,
            com: Vec3::zeros(),
            inertia: Mat3::from_diagonal(&(diag * mass)),
        })
    }

    /// [`tessellate`] with a mesh's relative path resolved against `base_dir`.
    pub fn tessellate_in(&self, segments: usize, base_dir: Option<&Path>) -> Result<TriMesh> {
        match (self, base_dir) {
            (Shape::Mesh { path, scale }, Some(dir)) if Path::new(path).is_relative() => {
                positive(&format!("scale of mesh {path}"), *scale)?;
                read_stl(&dir.join(path), *scale)
            }
            _ => tessellate(self, segments),
        }
    }
}

/// The mass properties of a set of visuals of one `density`, united by
/// summation (overlaps count twice), in the link frame: each body moved by
/// its origin (`c = R c' + p`, `I = R I' R^T`, report eqs 22-23) and combined
/// with the parallel-axis theorem.
///
/// Errors: no visuals; an invalid shape or density; a mesh that cannot be
/// read or is not closed.
pub fn visuals_inertial(
    visuals: &[Visual],
    density: f64,
    base_dir: Option<&Path>,
) -> Result<Inertial> {
    if visuals.is_empty() {
        return Err(Error::InvalidArgument(
            "mass properties from geometry need at least one visual".into(),
        ));
    }
    let mut total = Inertial::zero();
    for v in visuals {
        let mp = v.shape.mass_properties(density, base_dir)?;
        total = total.combined(&mp.to_inertial().transformed(&v.origin));
    }
    Ok(total)
}

/// A closed, outward-oriented triangle mesh of a primitive in its own frame;
/// `segments` (at least 3) is the number of sides around a cylinder or a
/// sphere (which gets `max(segments / 2, 2)` bands). A [`Shape::Mesh`] is read
/// with [`read_stl`] (its path as given).
///
/// Errors: a non-positive or non-finite dimension; fewer than 3 segments; a
/// mesh file that cannot be read.
pub fn tessellate(shape: &Shape, segments: usize) -> Result<TriMesh> {
    shape.validate()?;
    if segments < 3 {
        return Err(Error::InvalidArgument(format!(
            "tessellation needs at least 3 segments, got {segments}"
        )));
    }
    let n = segments as u32;
    let ring = |k: u32| {
        let (s, c) = (TAU * f64::from(k % n) / f64::from(n)).sin_cos();
        (c, s)
    };
    Ok(match shape {
        Shape::Box { size } => {
            let h = size / 2.0;
            let vertices = (0..8)
                .map(|i| {
                    Vec3::new(
                        if i & 1 == 0 { -h.x } else { h.x },
                        if i & 2 == 0 { -h.y } else { h.y },
                        if i & 4 == 0 { -h.z } else { h.z },
                    )
                })
                .collect();
            let quads: [[u32; 4]; 6] = [
                [0, 2, 3, 1], // -z
                [4, 5, 7, 6], // +z
                [0, 1, 5, 4], // -y
                [2, 6, 7, 3], // +y
                [0, 4, 6, 2], // -x
                [1, 3, 7, 5], // +x
            ];
            let triangles = quads
                .iter()
                .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
                .collect();
            TriMesh {
                vertices,
                triangles,
            }
        }
        Shape::Cylinder { radius, length } => {
            let h = length / 2.0;
            let mut vertices = Vec::with_capacity(2 * segments + 2);
            for z in [-h, h] {
                for k in 0..n {
                    let (c, s) = ring(k);
                    vertices.push(Vec3::new(radius * c, radius * s, z));
                }
            }
            vertices.push(Vec3::new(0.0, 0.0, -h));
            vertices.push(Vec3::new(0.0, 0.0, h));
            let (bc, tc) = (2 * n, 2 * n + 1);
            let mut triangles = Vec::with_capacity(4 * segments);
            for k in 0..n {
                let k1 = (k + 1) % n;
                let (b0, b1, t0, t1) = (k, k1, n + k, n + k1);
                triangles.push([b0, b1, t1]);
                triangles.push([b0, t1, t0]);
                triangles.push([tc, t0, t1]);
                triangles.push([bc, b1, b0]);
            }
            TriMesh {
                vertices,
                triangles,
            }
        }
        Shape::Sphere { radius } => {
            let bands = (n / 2).max(2);
            let mut vertices = vec![Vec3::new(0.0, 0.0, *radius)];
            for b in 1..bands {
                let (sp, cp) = (PI * f64::from(b) / f64::from(bands)).sin_cos();
                for k in 0..n {
                    let (c, s) = ring(k);
                    vertices.push(Vec3::new(radius * sp * c, radius * sp * s, radius * cp));
                }
            }
            vertices.push(Vec3::new(0.0, 0.0, -radius));
            let south = vertices.len() as u32 - 1;
            let at = |band: u32, k: u32| 1 + (band - 1) * n + (k % n);
            let mut triangles = Vec::new();
            for k in 0..n {
                triangles.push([0, at(1, k), at(1, k + 1)]);
                for b in 1..bands - 1 {
                    let (u0, u1, l0, l1) = (at(b, k), at(b, k + 1), at(b + 1, k), at(b + 1, k + 1));
                    triangles.push([u0, l0, l1]);
                    triangles.push([u0, l1, u1]);
                }
                triangles.push([south, at(bands - 1, k + 1), at(bands - 1, k)]);
            }
            TriMesh {
                vertices,
                triangles,
            }
        }
        Shape::Mesh { path, scale } => read_stl(Path::new(path), *scale)?,
    })
}
