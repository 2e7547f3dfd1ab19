//! Writing meshes as Wavefront OBJ: `v` lines (`v x y z r g b` with vertex colours), `vt`
//! lines with texture coordinates, `vn` lines with normals, and one `f` line per triangle
//! (1-based, `v/vt/vn` with what the mesh has). Coordinates are written in Rust's
//! shortest round-trip form, so reading the file back gives the same `f32` values.

use crate::error::LoadError;
use litpipe::Mesh;
use std::fmt::Write;
use std::path::Path;

/// The OBJ text of `mesh`, with `comment` lines (each prefixed with `# `) at the top.
pub fn obj_text(mesh: &Mesh, comment: &str) -> String {
    let mut s = String::new();
    for line in comment.lines() {
        let _ = writeln!(s, "# {line}");
    }
    for (i, p) in mesh.positions().iter().enumerate() {
        let _ = match mesh.colors().get(i) {
            Some(c) => writeln!(s, "v {} {} {} {} {} {}", p.x, p.y, p.z, c.x, c.y, c.z),
            None => writeln!(s, "v {} {} {}", p.x, p.y, p.z),
        };
    }
    for t in mesh.uvs() {
        let _ = writeln!(s, "vt {} {}", t.x, t.y);
    }
    for n in mesh.normals() {
        let _ = writeln!(s, "vn {} {} {}", n.x, n.y, n.z);
    }
    let (with_uvs, with_normals) = (!mesh.uvs().is_empty(), mesh.has_normals());
    for t in mesh.triangles() {
        let [a, b, c] = t.map(|i| i + 1);
        let _ = match (with_uvs, with_normals) {
            (false, true) => writeln!(s, "f {a}//{a} {b}//{b} {c}//{c}"),
            (true, true) => writeln!(s, "f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}"),
            (true, false) => writeln!(s, "f {a}/{a} {b}/{b} {c}/{c}"),
            (false, false) => writeln!(s, "f {a} {b} {c}"),
        };
    }
    s
}

/// Writes `mesh` to `path` as OBJ, atomically (a failed write leaves no file behind).
pub fn write_obj(path: &Path, mesh: &Mesh, comment: &str) -> Result<(), LoadError> {
    crate::image::write_atomically(path, obj_text(mesh, comment).as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use litpipe::primitives::Primitive;

    #[test]
    fn meshes_round_trip_exactly() {
        for mesh in [
            Primitive::Torus {
                radius: 1.0,
                tube_radius: 0.3,
                segments: 7,
                tube_segments: 5,
            }
            .mesh(),
            litpipe::specimens::welded_cube(),
        ] {
            let text = obj_text(&mesh, "a test\nof two lines");
            assert!(text.starts_with("# a test\n# of two lines\nv "));
            let back = crate::mesh_file::parse_obj(Path::new("t.obj"), &text).unwrap();
            // The reader numbers vertices in the order faces first use them: compare corners.
            assert_eq!(back.triangles().len(), mesh.triangles().len());
            assert_eq!(back.has_normals(), mesh.has_normals());
            for t in 0..mesh.triangles().len() {
                assert_eq!(back.corners(t), mesh.corners(t));
                for k in 0..3 {
                    let n = |m: &Mesh| m.normals().get(m.triangles()[t][k] as usize).copied();
                    let (a, b) = (n(&back), n(&mesh));
                    assert!(a.zip(b).is_none_or(|(a, b)| (a - b).length() < 1e-6));
                }
            }
        }
    }

    #[test]
    fn writing_into_a_missing_folder_fails_cleanly() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("no/such/dir/m.obj");
        let e = write_obj(&path, &litpipe::specimens::welded_cube(), "").unwrap_err();
        assert!(e.to_string().contains("m.obj"), "{e}");
    }
}
