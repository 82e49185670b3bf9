//! Mass properties of a closed triangle mesh of uniform density, exactly, by
//! the divergence theorem.
//!
//! Each oriented triangle `(a, b, c)` and a reference point `o` span a signed
//! tetrahedron of volume `det / 6`, `det = (a - o) . ((b - o) x (c - o))`; over
//! a closed, outward-oriented surface the signed volumes sum to the solid's
//! volume, and so do their first and second moments. For a tetrahedron with
//! one vertex at the origin and the others `v1, v2, v3` (`s = v1 + v2 + v3`):
//!
//! - first moment `det / 24 * s`;
//! - covariance `C = ∫ x x^T dV = det / 120 * (v1 v1^T + v2 v2^T + v3 v3^T + s s^T)`
//!   (the canonical tetrahedron's covariance mapped by the linear map
//!   `[v1 v2 v3]`; Eberly, *Polyhedral Mass Properties (Revisited)*, Geometric
//!   Tools 2002, and Mirtich, "Fast and accurate computation of polyhedral mass
//!   properties", J. Graphics Tools 1(2), 1996).
//!
//! The inertia about the centre of mass is `rho (tr(C_c) 1 - C_c)` with
//! `C_c = C - V c c^T`. Cost: O(triangles) plus the edge check.

use super::TriMesh;
use crate::error::{Error, Result};
use crate::math::{Mat3, Vec3};
use crate::spatial::Inertial;
use std::collections::HashMap;

/// Volume, mass, centre of mass and inertia about the centre of mass of a
/// uniform solid, in the frame of its mesh (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassProperties {
    /// Volume, m^3.
    pub volume: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass, m.
    pub com: Vec3,
    /// Inertia tensor about the centre of mass, kg m^2.
    pub inertia: Mat3,
}

impl MassProperties {
    /// The same body as an [`Inertial`] (mass, com, inertia about the com).
    pub fn to_inertial(&self) -> Inertial {
        Inertial {
            mass: self.mass,
            com: self.com,
            inertia: self.inertia,
        }
    }
}

/// Checks that `mesh` bounds a solid: every edge is shared by exactly two
/// triangles that traverse it in opposite directions, every index is in
/// range, and the enclosed signed volume is positive (outward normals).
///
/// Errors ([`Error::InvalidMesh`]): `mesh is not closed: N open edges`,
/// inconsistently oriented edges (with their count), out-of-range indices,
/// an empty mesh, and a negative volume (faces point inward).
pub fn check_closed(mesh: &TriMesh) -> Result<()> {
    let n = mesh.vertices.len();
    if mesh.triangles.is_empty() {
        return Err(Error::InvalidMesh("mesh has no triangles".into()));
    }
    // directed edge counts keyed by the undirected edge (lo, hi): (lo->hi, hi->lo)
    let mut edges: HashMap<(u32, u32), (usize, usize)> = HashMap::new();
    for (k, t) in mesh.triangles.iter().enumerate() {
        if t.iter().any(|&i| i as usize >= n) {
            return Err(Error::InvalidMesh(format!(
                "triangle {} refers to a vertex beyond the {n} vertices",
                k + 1
            )));
        }
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            continue; // degenerate: no area, no volume, no edges
        }
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            let e = edges.entry((a.min(b), a.max(b))).or_insert((0, 0));
            if a < b {
                e.0 += 1;
            } else {
                e.1 += 1;
            }
        }
    }
    let open = edges.values().filter(|(f, r)| f + r == 1).count();
    if open > 0 {
        return Err(Error::InvalidMesh(format!(
            "mesh is not closed: {open} open edges"
        )));
    }
    let inconsistent = edges.values().filter(|(f, r)| f != r).count();
    if inconsistent > 0 {
        return Err(Error::InvalidMesh(format!(
            "mesh is not consistently oriented: {inconsistent} edges are traversed twice in the same direction"
        )));
    }
    let v = moments(mesh).0;
    if v.is_nan() || v <= 0.0 {
        return Err(Error::InvalidMesh(format!(
            "mesh encloses a non-positive volume ({v:e} m^3): its faces point inward (flip the triangles)"
        )));
    }
    Ok(())
}

/// `(volume, first moment, covariance)` about the origin, accumulated about
/// the vertex centroid for accuracy.
fn moments(mesh: &TriMesh) -> (f64, Vec3, Mat3) {
    let o = if mesh.vertices.is_empty() {
        Vec3::zeros()
    } else {
        mesh.vertices.iter().sum::<Vec3>() / mesh.vertices.len() as f64
    };
    let mut vol = 0.0;
    let mut first = Vec3::zeros();
    let mut cov = Mat3::zeros();
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.vertices[i as usize] - o);
        let det = a.dot(&b.cross(&c));
        let s = a + b + c;
        vol += det / 6.0;
        first += s * (det / 24.0);
        cov += (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose())
            * (det / 120.0);
    }
    // shift back from o to the origin: x = y + o
    let cov_origin = cov + first * o.transpose() + o * first.transpose() + o * o.transpose() * vol;
    (vol, first + o * vol, cov_origin)
}

/// Volume, mass, centre of mass and inertia about the centre of mass of the
/// uniform solid bounded by `mesh` (metres) with `density` (kg/m^3), in the
/// mesh's frame. Exact for the polyhedron (see the module docs).
///
/// Errors: a `density` that is not finite and positive
/// ([`Error::InvalidArgument`]); a mesh that [`check_closed`] rejects.
pub fn mass_properties(mesh: &TriMesh, density: f64) -> Result<MassProperties> {
    if !density.is_finite() || density <= 0.0 {
        return Err(Error::InvalidArgument(format!(
            "density must be positive and finite, got {density} kg/m^3"
        )));
    }
    check_closed(mesh)?;
    let (vol, first, cov) = moments(mesh);
    let com = first / vol;
    let cov_c = cov - com * com.transpose() * vol;
    let inertia = (Mat3::identity() * cov_c.trace() - cov_c) * density;
    Ok(MassProperties {
        volume: vol,
        mass: vol * density,
        com,
        inertia: (inertia + inertia.transpose()) * 0.5,
    })
}
