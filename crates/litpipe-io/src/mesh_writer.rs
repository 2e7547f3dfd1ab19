//! Writing meshes by the output's extension: OBJ ([`crate::obj_writer`]), binary
//! little-endian PLY (positions, and normals, colours and texture coordinates where the mesh
//! has them) and binary STL (facets with their face normals; STL has nothing else). Every file
//! is written atomically: a failed write leaves no file behind.

use crate::error::{ErrorKind, LoadError};
use crate::mesh_file::Format;
use litpipe::Mesh;
use std::path::Path;

/// Writes `mesh` to `path` as OBJ, PLY or STL by its extension, with `comment` in the file
/// where the format has room for one (OBJ and PLY comments, the STL header's 80 bytes).
pub fn write_mesh(path: &Path, mesh: &Mesh, comment: &str) -> Result<(), LoadError> {
    let bytes = match Format::of_path(path) {
        Some(Format::Obj) => crate::obj_writer::obj_text(mesh, comment).into_bytes(),
        Some(Format::Ply) => ply_bytes(mesh, comment),
        Some(Format::Stl) => stl_bytes(mesh, comment),
        _ => {
            return Err(LoadError::new(
                path,
                ErrorKind::Invalid,
                "litpipe writes meshes as .obj, .ply or .stl (by the output's extension)",
            ));
        }
    };
    crate::image::write_atomically(path, &bytes)
}

/// A binary little-endian PLY file of `mesh`: `x y z` floats, `nx ny nz` with normals,
/// `red green blue` bytes (the linear colour times 255, rounded) with colours, `s t` with
/// texture coordinates, and faces as `vertex_indices` lists of three `uint`s.
pub fn ply_bytes(mesh: &Mesh, comment: &str) -> Vec<u8> {
    let mut header = String::from("ply\nformat binary_little_endian 1.0\n");
    for line in comment.lines() {
        header.push_str(&format!("comment {line}\n"));
    }
    header.push_str(&format!("element vertex {}\n", mesh.positions().len()));
    header.push_str("property float x\nproperty float y\nproperty float z\n");
    if mesh.has_normals() {
        header.push_str("property float nx\nproperty float ny\nproperty float nz\n");
    }
    if mesh.has_colors() {
        header.push_str("property uchar red\nproperty uchar green\nproperty uchar blue\n");
    }
    if !mesh.uvs().is_empty() {
        header.push_str("property float s\nproperty float t\n");
    }
    header.push_str(&format!("element face {}\n", mesh.triangles().len()));
    header.push_str("property list uchar uint vertex_indices\nend_header\n");
    let mut out = header.into_bytes();
    for (i, p) in mesh.positions().iter().enumerate() {
        for v in p.to_array() {
            out.extend_from_slice(&v.to_le_bytes());
        }
        if let Some(n) = mesh.normals().get(i) {
            for v in n.to_array() {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        if let Some(c) = mesh.colors().get(i) {
            out.extend(
                c.to_array()
                    .map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8),
            );
        }
        if let Some(uv) = mesh.uvs().get(i) {
            for v in uv.to_array() {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
    }
    for t in mesh.triangles() {
        out.push(3);
        for i in t {
            out.extend_from_slice(&i.to_le_bytes());
        }
    }
    out
}

/// A binary STL file of `mesh`: an 80-byte header (the comment's first line, cut to fit, and
/// never beginning with `solid`), the facet count, and per facet its unit face normal, its
/// corners and two zero attribute bytes.
pub fn stl_bytes(mesh: &Mesh, comment: &str) -> Vec<u8> {
    let mut header = [b' '; 80];
    let text = format!("binary STL: {}", comment.lines().next().unwrap_or(""));
    for (h, b) in header.iter_mut().zip(text.bytes().filter(u8::is_ascii)) {
        *h = b;
    }
    let mut out = header.to_vec();
    out.extend_from_slice(&(mesh.triangles().len() as u32).to_le_bytes());
    for t in 0..mesh.triangles().len() {
        let corners = mesh.corners(t);
        let normal = litpipe::normals::face_normal(corners);
        for v in std::iter::once(normal).chain(corners) {
            for x in v.to_array() {
                out.extend_from_slice(&x.to_le_bytes());
            }
        }
        out.extend_from_slice(&[0, 0]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh_file::{self, NoFiles};
    use litpipe::glam::{Vec2, Vec3};
    use litpipe::primitives::Primitive;

    fn coloured_torus() -> Mesh {
        let m = Primitive::Torus {
            radius: 1.0,
            tube_radius: 0.3,
            segments: 9,
            tube_segments: 5,
        }
        .mesh();
        let m = litpipe::normals::apply(m, litpipe::NormalMode::Average);
        let n = m.positions().len();
        // Colours that bytes hold exactly, so that they survive the PLY's uchar.
        let colors = (0..n)
            .map(|i| Vec3::new((i % 256) as f32, ((7 * i) % 256) as f32, 255.0) / 255.0)
            .collect();
        let uvs = (0..n).map(|i| Vec2::new(i as f32 / 8.0, 0.25)).collect();
        m.with_colors(colors).unwrap().with_uvs(uvs).unwrap()
    }

    #[test]
    fn ply_round_trips_every_attribute() {
        let m = coloured_torus();
        let bytes = ply_bytes(&m, "a test");
        let back = mesh_file::read(Format::Ply, Path::new("t.ply"), &bytes, &NoFiles).unwrap();
        let b = &back.mesh;
        assert!(b.positions() == m.positions() && b.triangles() == m.triangles());
        assert!(b.colors() == m.colors() && b.uvs() == m.uvs());
        // Normals are renormalised when read: the same to rounding.
        assert_eq!(b.normals().len(), m.normals().len());
        for (x, y) in b.normals().iter().zip(m.normals()) {
            assert!(x.distance(*y) < 1e-6, "{x} {y}");
        }
    }

    #[test]
    fn stl_round_trips_the_welded_triangles() {
        let m = coloured_torus();
        let bytes = stl_bytes(&m, "solid-looking comment");
        assert_eq!(bytes.len(), 84 + 50 * m.triangles().len());
        assert!(!bytes.starts_with(b"solid"));
        let back = mesh_file::read(Format::Stl, Path::new("t.stl"), &bytes, &NoFiles).unwrap();
        assert_eq!(back.mesh.triangles().len(), m.triangles().len());
        for t in 0..m.triangles().len() {
            assert_eq!(back.mesh.corners(t), m.corners(t), "triangle {t}");
        }
        // Welded by position: the torus's vertices again.
        assert_eq!(back.mesh.positions().len(), m.positions().len());
    }

    #[test]
    fn an_unknown_extension_writes_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("m.3mf");
        let e = write_mesh(&out, &coloured_torus(), "").unwrap_err();
        assert!(e.to_string().contains(".obj, .ply or .stl"), "{e}");
        assert!(!out.exists());
    }
}
