//! STL files (binary and ASCII): reading into an indexed [`TriMesh`] with
//! duplicate vertices merged, and writing binary STL.
//!
//! The reader is our own, so that every malformed file gets a message that
//! says what is wrong and where: a binary file whose length disagrees with its
//! triangle count (truncated, or with bytes after the last triangle), an ASCII
//! file with the line of the first unexpected word, a non-finite coordinate.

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

/// A malformed STL file: `FILE[:LINE]: MSG`.
fn bad(path: &Path, line: Option<usize>, msg: impl Into<String>) -> Error {
    Error::Parse {
        file: path.display().to_string(),
        line,
        msg: msg.into(),
    }
}

/// Bytes of a binary STL's header: 80 free bytes and the triangle count.
const BINARY_HEADER: usize = 84;
/// Bytes of one binary triangle: normal, three corners (f32) and 2 spare bytes.
const BINARY_TRIANGLE: usize = 50;

/// One triangle's corners as read, with where it came from for messages.
struct RawTriangle {
    corners: [[f32; 3]; 3],
    /// 1-based triangle number.
    number: usize,
    /// The line of each corner's `vertex` in an ASCII file.
    lines: Option<[usize; 3]>,
}

/// The triangles of a binary STL file, whose length must be exactly
/// 84 + 50 x the count in its header.
fn binary_triangles(path: &Path, bytes: &[u8]) -> Result<Vec<RawTriangle>> {
    let mut count = [0u8; 4];
    count.copy_from_slice(&bytes[80..BINARY_HEADER]);
    let count = u32::from_le_bytes(count) as usize;
    let want = BINARY_HEADER as u128 + BINARY_TRIANGLE as u128 * count as u128;
    let have = bytes.len() as u128;
    if have != want {
        let whole = (bytes.len() - BINARY_HEADER) / BINARY_TRIANGLE;
        let how = if have < want {
            format!(
                "the file is truncated: {} bytes, which hold {whole} whole triangles",
                bytes.len()
            )
        } else {
            format!(
                "the file has {} bytes: {} extra after the last triangle",
                bytes.len(),
                have - want
            )
        };
        return Err(bad(
            path,
            None,
            format!("binary STL: the header says {count} triangles ({want} bytes), but {how}"),
        ));
    }
    let f = |at: usize| {
        let mut b = [0u8; 4];
        b.copy_from_slice(&bytes[at..at + 4]);
        f32::from_le_bytes(b)
    };
    Ok((0..count)
        .map(|k| {
            let at = BINARY_HEADER + BINARY_TRIANGLE * k + 12;
            let corner = |c: usize| [f(at + 12 * c), f(at + 12 * c + 4), f(at + 12 * c + 8)];
            RawTriangle {
                corners: [corner(0), corner(1), corner(2)],
                number: k + 1,
                lines: None,
            }
        })
        .collect())
}

/// The words of an ASCII STL file with their lines, read one at a time.
struct Words<'a> {
    path: &'a Path,
    words: Vec<(usize, &'a str)>,
    at: usize,
    last_line: usize,
}

impl<'a> Words<'a> {
    /// The next word; `want` says what should come, for the message at the end of the file.
    fn next(&mut self, want: &str) -> Result<(usize, &'a str)> {
        let Some(&w) = self.words.get(self.at) else {
            return Err(bad(
                self.path,
                Some(self.last_line),
                format!("ASCII STL: the file ends where {want} should come (no `endsolid`)"),
            ));
        };
        self.at += 1;
        Ok(w)
    }

    /// The next word, which must be `want`.
    fn expect(&mut self, want: &str) -> Result<()> {
        let (line, got) = self.next(&format!("`{want}`"))?;
        if got == want {
            return Ok(());
        }
        Err(bad(
            self.path,
            Some(line),
            format!("ASCII STL: expected `{want}`, found `{got}`"),
        ))
    }

    /// The next word as a number (`what` names it in the message).
    fn number(&mut self, what: &str) -> Result<f32> {
        let (line, w) = self.next(what)?;
        w.parse::<f32>().map_err(|_| {
            bad(
                self.path,
                Some(line),
                format!("ASCII STL: `{w}` is not a number (expected {what})"),
            )
        })
    }
}

/// The triangles of an ASCII STL file: `solid [NAME]`, then `facet normal
/// NX NY NZ`, `outer loop`, three `vertex X Y Z`, `endloop`, `endfacet` per
/// triangle, then `endsolid [NAME]` (words separated by any white space).
/// The first word of `text` is `solid`.
fn ascii_triangles(path: &Path, text: &str) -> Result<Vec<RawTriangle>> {
    let words: Vec<(usize, &str)> = text
        .lines()
        .enumerate()
        .flat_map(|(i, l)| l.split_whitespace().map(move |w| (i + 1, w)))
        .collect();
    let solid_line = words.first().map_or(1, |w| w.0);
    // the name is the rest of the `solid` line
    let at = words.iter().take_while(|w| w.0 == solid_line).count();
    let mut words = Words {
        path,
        words,
        at,
        last_line: text.lines().count().max(1),
    };
    let mut out = Vec::new();
    loop {
        let (line, w) = words.next("`facet` or `endsolid`")?;
        match w {
            "endsolid" => break,
            "facet" => {}
            other => {
                return Err(bad(
                    path,
                    Some(line),
                    format!("ASCII STL: expected `facet` or `endsolid`, found `{other}`"),
                ));
            }
        }
        words.expect("normal")?;
        for _ in 0..3 {
            words.number("a normal component")?;
        }
        words.expect("outer")?;
        words.expect("loop")?;
        let mut corners = [[0f32; 3]; 3];
        let mut lines = [line; 3];
        for (c, l) in corners.iter_mut().zip(&mut lines) {
            *l = words.words.get(words.at).map_or(words.last_line, |w| w.0);
            words.expect("vertex")?;
            for x in c.iter_mut() {
                *x = words.number("a vertex coordinate")?;
            }
        }
        words.expect("endloop")?;
        words.expect("endfacet")?;
        out.push(RawTriangle {
            corners,
            number: out.len() + 1,
            lines: Some(lines),
        });
    }
    Ok(out)
}

/// Reads an STL file (binary or ASCII) and multiplies its coordinates by
/// `scale` (0.001 for a file in mm). Vertices with the same coordinates are
/// merged (`-0` equals `0`), so that [`super::check_closed`] can see shared
/// edges; degenerate triangles (two corners equal) are dropped.
///
/// A file is binary when its length is 84 + 50 x the triangle count in
/// bytes 80..84 (so a binary header that starts with `solid` is read
/// right), else ASCII when it starts with `solid`.
///
/// Errors: [`Error::Io`] naming the file when it cannot be read;
/// [`Error::Parse`] naming the file (and the line, for ASCII) when it is
/// not valid STL: shorter than a binary header and not ASCII, a binary
/// length that disagrees with its triangle count, an unexpected word or a
/// bad number in an ASCII file, a coordinate that is NaN or infinite;
/// [`Error::InvalidArgument`] for a scale that is not finite and positive.
pub fn read_stl(path: &Path, scale: f64) -> Result<TriMesh> {
    if !scale.is_finite() || scale <= 0.0 {
        return Err(Error::InvalidArgument(format!(
            "{}: scale must be positive and finite, got {scale}",
            path.display()
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| io_err(path, e))?;
    stl_from_bytes(&bytes, path, scale)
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
    stl_from_bytes(bytes, path, scale)
}

/// The triangles of the STL file `bytes`, merged and scaled as [`read_stl`]
/// describes; `path` names the file in errors.
fn stl_from_bytes(bytes: &[u8], path: &Path, scale: f64) -> Result<TriMesh> {
    let binary_fits = bytes.len() >= BINARY_HEADER && {
        let mut c = [0u8; 4];
        c.copy_from_slice(&bytes[80..BINARY_HEADER]);
        bytes.len() as u128
            == BINARY_HEADER as u128 + BINARY_TRIANGLE as u128 * u128::from(u32::from_le_bytes(c))
    };
    let starts_solid = {
        let head = &bytes[..bytes.len().min(512)];
        let lead = head.iter().take_while(|b| b.is_ascii_whitespace()).count();
        head[lead..].starts_with(b"solid")
            && head.get(lead + 5).is_none_or(|b| b.is_ascii_whitespace())
    };
    let triangles = if binary_fits || (!starts_solid && bytes.len() >= BINARY_HEADER) {
        binary_triangles(path, bytes)?
    } else if starts_solid {
        let text = std::str::from_utf8(bytes).map_err(|e| {
            bad(
                path,
                None,
                format!(
                    "starts like ASCII STL (`solid`) but is not text (byte {}), and its length does not fit a binary STL's triangle count",
                    e.valid_up_to() + 1
                ),
            )
        })?;
        ascii_triangles(path, text)?
    } else if bytes.is_empty() {
        return Err(bad(path, None, "the file is empty (not an STL file)"));
    } else {
        return Err(bad(
            path,
            None,
            format!(
                "not an STL file: {} bytes, shorter than a binary STL's 84-byte header, and not ASCII STL (which starts with `solid`)",
                bytes.len()
            ),
        ));
    };
    let mut mesh = TriMesh::default();
    let mut index: HashMap<[u32; 3], u32> = HashMap::new();
    for t in triangles {
        let mut tri = [0u32; 3];
        for (k, v) in t.corners.iter().enumerate() {
            let p = v.map(|c| c + 0.0);
            if p.iter().any(|c| !c.is_finite()) {
                return Err(bad(
                    path,
                    t.lines.map(|l| l[k]),
                    format!(
                        "triangle {}, corner {}: a coordinate is not finite ({}, {}, {})",
                        t.number,
                        k + 1,
                        p[0],
                        p[1],
                        p[2]
                    ),
                ));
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
        assert!(e.to_string().starts_with("t.stl:2: "), "{e}");
        let e = read_stl_bytes(&[0u8; 90], "t.stl", 0.0).unwrap_err();
        assert!(e.to_string().contains("scale must be positive"), "{e}");
    }
}
