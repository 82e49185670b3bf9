//! STL files (binary and ASCII, through `stl_io`): reading into an indexed
//! [`TriMesh`] with duplicate vertices merged, and writing binary STL.

use super::TriMesh;
use crate::error::{Error, Result};
use crate::math::Vec3;
use std::collections::HashMap;
use std::path::Path;

fn io_err(path: &Path, cause: std::io::Error) -> Error {
    Error::Io {
        path: path.display().to_string(),
        cause,
    }
}

/// Reads an STL file (binary or ASCII) and multiplies its coordinates by
/// `scale` (0.001 for a file in mm). Vertices with the same coordinates are
/// merged (`-0` equals `0`), so that [`super::check_closed`] can see shared
/// edges; degenerate triangles (two corners equal) are dropped.
///
/// Errors: [`Error::Io`] naming the file when it cannot be opened or is not
/// valid STL (truncated, malformed); [`Error::InvalidArgument`] for a scale
/// that is not finite and positive or a non-finite coordinate.
pub fn read_stl(path: &Path, scale: f64) -> Result<TriMesh> {
    if !scale.is_finite() || scale <= 0.0 {
        return Err(Error::InvalidArgument(format!(
            "{}: scale must be positive and finite, got {scale}",
            path.display()
        )));
    }
    let file = std::fs::File::open(path).map_err(|e| io_err(path, e))?;
    let mut reader = std::io::BufReader::new(file);
    stl_from_reader(&mut reader, path, scale)
}

/// [`read_stl`] on the bytes of an STL file (binary or ASCII) already in
/// memory; `name` names it in errors. Errors as [`read_stl`].
pub fn read_stl_bytes(bytes: &[u8], name: &str, scale: f64) -> Result<TriMesh> {
    let path = Path::new(name);
    if !scale.is_finite() || scale <= 0.0 {
        return Err(Error::InvalidArgument(format!(
            "{}: scale must be positive and finite, got {scale}",
            path.display()
        )));
    }
    stl_from_reader(&mut std::io::Cursor::new(bytes), path, scale)
}

/// The triangles of `reader`, merged and scaled as [`read_stl`] describes;
/// `path` names the file in errors.
fn stl_from_reader<R: std::io::Read + std::io::Seek>(
    reader: &mut R,
    path: &Path,
    scale: f64,
) -> Result<TriMesh> {
    let triangles = stl_io::create_stl_reader(reader).map_err(|e| io_err(path, e))?;
    let mut mesh = TriMesh::default();
    let mut index: HashMap<[u32; 3], u32> = HashMap::new();
    for t in triangles {
        let t = t.map_err(|e| io_err(path, e))?;
        let mut tri = [0u32; 3];
        for (k, v) in t.vertices.iter().enumerate() {
            let p = v.0.map(|c| c + 0.0);
            if p.iter().any(|c| !c.is_finite()) {
                return Err(Error::InvalidArgument(format!(
                    "{}: a vertex is not finite ({:?})",
                    path.display(),
                    p
                )));
            }
            let next = mesh.vertices.len() as u32;
            let i = *index.entry(p.map(f32::to_bits)).or_insert(next);
            if i == next {
                mesh.vertices.push(Vec3::new(
                    f64::from(p[0]) * scale,
                    f64::from(p[1]) * scale,
                    f64::from(p[2]) * scale,
                ));
            }
            tri[k] = i;
        }
        if tri[0] != tri[1] && tri[1] != tri[2] && tri[0] != tri[2] {
            mesh.triangles.push(tri);
        }
    }
    Ok(mesh)
}

/// The bytes of a binary STL file of `mesh` (coordinates as f32, facet
/// normals from the vertex order): an 80-byte header, the triangle count, and
/// 50 bytes per triangle.
pub fn stl_binary_bytes(mesh: &TriMesh) -> Vec<u8> {
    let mut out = Vec::with_capacity(84 + 50 * mesh.triangles.len());
    let mut header = [0u8; 80];
    let text = b"kinodyn binary STL";
    header[..text.len()].copy_from_slice(text);
    out.extend_from_slice(&header);
    out.extend_from_slice(&(mesh.triangles.len() as u32).to_le_bytes());
    let put = |out: &mut Vec<u8>, v: &Vec3| {
        for c in v.iter() {
            out.extend_from_slice(&(*c as f32).to_le_bytes());
        }
    };
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.vertices.get(i as usize).copied().unwrap_or_default());
        let n = (b - a).cross(&(c - a));
        let n = if n.norm() > 0.0 { n.normalize() } else { n };
        put(&mut out, &n);
        for v in [a, b, c] {
            put(&mut out, &v);
        }
        out.extend_from_slice(&[0, 0]);
    }
    out
}

/// Writes `mesh` to `path` as binary STL ([`stl_binary_bytes`]).
pub fn write_stl_binary(mesh: &TriMesh, path: &Path) -> Result<()> {
    std::fs::write(path, stl_binary_bytes(mesh)).map_err(|e| io_err(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetrahedron() -> TriMesh {
        TriMesh {
            vertices: vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
                Vec3::new(0.0, 0.0, 1.0),
            ],
            triangles: vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
        }
    }

    #[test]
    fn read_stl_bytes_reads_binary_and_ascii_and_refuses_garbage() {
        let m = read_stl_bytes(&stl_binary_bytes(&tetrahedron()), "t.stl", 2.0).unwrap();
        assert_eq!((m.vertices.len(), m.triangles.len()), (4, 4));
        assert!(m.vertices.iter().any(|v| v.x == 2.0));
        let ascii = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        let m = read_stl_bytes(ascii.as_bytes(), "t.stl", 1.0).unwrap();
        assert_eq!((m.vertices.len(), m.triangles.len()), (3, 1));
        let e = read_stl_bytes(b"solid t\nfacet normal", "t.stl", 1.0).unwrap_err();
        assert!(e.to_string().starts_with("t.stl: "), "{e}");
        let e = read_stl_bytes(&[0u8; 90], "t.stl", 0.0).unwrap_err();
        assert!(e.to_string().contains("scale must be positive"), "{e}");
    }
}
