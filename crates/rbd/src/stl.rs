//! STL meshes: the files a URDF `<visual><geometry><mesh filename>` names, read for drawing
//! (the dynamics never read them: a link's mass and inertia are its `<inertial>`).
//!
//! The parsing is `stl_io`'s; which of its readers runs is decided here, by the file's length:
//! a binary STL is exactly 84 + 50 n bytes for the n triangles its header counts, and CAD
//! exporters write binary files whose 80-byte header begins with `solid`, which `stl_io`'s own
//! probe would take for ASCII. Every coordinate must be finite and a mesh holds at most
//! [`MAX_TRIANGLES`]: a hostile file is refused with a message, never a panic or an allocation
//! its header asks for.

use std::io::Cursor;
use std::sync::Arc;

/// Most triangles one mesh may hold: CAD exports of a robot's link reach 10⁵; a million is
/// 36 MB of corners, the most a view should upload for one link.
pub const MAX_TRIANGLES: usize = 1_000_000;

/// A triangle mesh read from STL, in the file's own coordinates (a URDF scales them by its
/// `<mesh scale>`; the file's units are metres unless that scale says otherwise).
#[derive(Clone, Debug, PartialEq)]
pub struct TriMesh {
    /// The triangles' corners, as the file lists them. STL asks for counter-clockwise corners
    /// seen from outside; exporters do not all keep to it, so a viewer should light both sides.
    pub triangles: Arc<[[[f32; 3]; 3]]>,
    /// The smallest box holding every corner: `[min, max]` (kept: a view fits its camera to
    /// it every frame).
    bounds: [[f32; 3]; 2],
}

/// Why a file is not a mesh Brazo draws.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct MeshError(pub String);

impl TriMesh {
    /// The smallest box holding every corner: `[min, max]`.
    pub fn bounds(&self) -> [[f32; 3]; 2] {
        self.bounds
    }

    /// The mesh of `triangles`, whose corners are finite.
    fn new(triangles: Arc<[[[f32; 3]; 3]]>) -> Self {
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for p in triangles.iter().flatten() {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        Self {
            triangles,
            bounds: [lo, hi],
        }
    }
}

/// Reads an STL file, binary or ASCII.
///
/// # Errors
/// Empty, neither a binary STL (84 + 50 n bytes) nor an ASCII one (`solid …`, `stl_io`'s
/// message for what it could not read), no triangle, more than [`MAX_TRIANGLES`], or a
/// coordinate that is not a finite number.
pub fn read_stl(bytes: &[u8]) -> Result<TriMesh, MeshError> {
    if bytes.is_empty() {
        return Err(MeshError("empty file".into()));
    }
    let counted = (bytes.len() >= 84)
        .then(|| u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize);
    // In u64: 50 n overflows a 32-bit usize (wasm) for a hostile count.
    let binary = counted.is_some_and(|n| 84 + 50 * n as u64 == bytes.len() as u64);
    let triangles: Vec<[[f32; 3]; 3]> = if binary {
        // Binary STL is fixed records (RFC-less but universal): read here, since `stl_io`
        // tells the two apart by a leading `solid `, which some exporters write into a binary
        // file's header too.
        let n = counted.unwrap_or(0);
        if n > MAX_TRIANGLES {
            return Err(too_many(n));
        }
        let f = |b: &[u8]| f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
        bytes[84..]
            .chunks_exact(50)
            .map(|r| {
                // 12 bytes of normal (ignored: recomputed from the corners), then the corners.
                let corner = |k: usize| {
                    let o = 12 + 12 * k;
                    [f(&r[o..]), f(&r[o + 4..]), f(&r[o + 8..])]
                };
                [corner(0), corner(1), corner(2)]
            })
            .collect()
    } else {
        let start = bytes
            .iter()
            .position(|b| !b.is_ascii_whitespace())
            .unwrap_or(0);
        if !bytes[start..].starts_with(b"solid") {
            let why = match counted {
                Some(n) => format!(
                    "not an STL file: {} bytes, not the 84 + 50 × {n} of a binary STL whose \
                     header counts {n} triangles, and not ASCII STL (which begins with `solid`)",
                    bytes.len()
                ),
                None => format!(
                    "not an STL file: {} bytes, shorter than a binary STL's 84-byte header, \
                     and not ASCII STL (which begins with `solid`)",
                    bytes.len()
                ),
            };
            return Err(MeshError(why));
        }
        // `stl_io` wants `solid` followed by a space (a name); `solid` alone is valid STL.
        let text = ascii_with_named_solid(&bytes[start..]);
        let mut cursor = Cursor::new(text.as_slice());
        let reader = stl_io::create_stl_reader(&mut cursor)
            .map_err(|e| MeshError(format!("ASCII STL: {e}")))?;
        let mut out = Vec::new();
        for t in reader {
            if out.len() == MAX_TRIANGLES {
                return Err(too_many(MAX_TRIANGLES + 1));
            }
            let t =
                t.map_err(|e| MeshError(format!("ASCII STL, after {} triangles: {e}", out.len())))?;
            out.push(t.vertices.map(|v| v.0));
        }
        out
    };
    if triangles.is_empty() {
        return Err(MeshError("an STL file with no triangle".into()));
    }
    if let Some(i) = triangles
        .iter()
        .position(|c| c.iter().flatten().any(|x| !x.is_finite()))
    {
        return Err(MeshError(format!(
            "triangle {} has a coordinate that is not a finite number",
            i + 1
        )));
    }
    Ok(TriMesh::new(triangles.into()))
}

fn too_many(n: usize) -> MeshError {
    MeshError(format!(
        "{n} triangles, more than the {MAX_TRIANGLES} a mesh may hold (decimate it)"
    ))
}

/// The ASCII text with its first line `solid NAME` (a name added where the line is `solid`).
fn ascii_with_named_solid(text: &[u8]) -> Vec<u8> {
    let end = text.iter().position(|&b| b == b'\n').unwrap_or(text.len());
    let first = &text[..end];
    if first.trim_ascii() == b"solid" {
        let mut v = b"solid mesh".to_vec();
        v.extend_from_slice(&text[end..]);
        v
    } else {
        text.to_vec()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn binary(header: &[u8], triangles: &[[[f32; 3]; 3]]) -> Vec<u8> {
        let mut v = vec![0u8; 80];
        v[..header.len()].copy_from_slice(header);
        v.extend_from_slice(&(triangles.len() as u32).to_le_bytes());
        for t in triangles {
            v.extend_from_slice(&[0u8; 12]);
            for p in t {
                for x in p {
                    v.extend_from_slice(&x.to_le_bytes());
                }
            }
            v.extend_from_slice(&[0u8; 2]);
        }
        v
    }

    const TRI: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.5]];

    #[test]
    fn binary_and_ascii_files_give_the_same_triangles() {
        let b = read_stl(&binary(b"", &[TRI, TRI])).unwrap();
        assert_eq!(b.triangles.len(), 2);
        assert_eq!(b.triangles[1], TRI);
        let ascii = "solid\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  \
                     vertex 0 1 0.5\n endloop\nendfacet\nendsolid\n";
        let a = read_stl(ascii.as_bytes()).unwrap();
        assert_eq!(a.triangles[..], [TRI]);
        assert_eq!(a.bounds(), [[0.0, 0.0, 0.0], [1.0, 1.0, 0.5]]);
    }

    #[test]
    fn a_binary_file_whose_header_begins_with_solid_is_read_as_binary() {
        let m = read_stl(&binary(b"solid part exported by a CAD tool", &[TRI])).unwrap();
        assert_eq!(m.triangles[..], [TRI]);
    }

    #[test]
    fn hostile_files_are_refused_with_a_message() {
        let cases: Vec<(Vec<u8>, &str)> = vec![
            (Vec::new(), "empty file"),
            (b"<robot name=\"x\"/>".to_vec(), "not an STL file"),
            (binary(b"", &[]), "no triangle"),
            (
                binary(b"", &[[[f32::NAN, 0.0, 0.0], [0.0; 3], [0.0; 3]]]),
                "not a finite",
            ),
            (
                {
                    // A header that counts four billion triangles, and 50 bytes of them.
                    let mut v = binary(b"", &[TRI]);
                    v[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
                    v
                },
                "not an STL file",
            ),
            (
                b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0\n".to_vec(),
                "ASCII STL",
            ),
            (
                b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 inf\n".to_vec(),
                "ASCII STL",
            ),
        ];
        for (bytes, expected) in cases {
            let e = read_stl(&bytes).expect_err(expected);
            assert!(e.0.contains(expected), "{expected:?} not in {:?}", e.0);
        }
    }
}
