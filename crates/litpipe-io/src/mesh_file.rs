//! Mesh files. OBJ through `tobj`: polygons are triangulated as fans, `vn` normals are used
//! when every face has them, and all groups and objects are merged into one mesh.

use crate::error::{ErrorKind, LoadError};
use litpipe::Mesh;
use litpipe::glam::Vec3;
use std::path::Path;

/// Reads the mesh file at `path` (by its extension; `.obj` for now).
pub fn load(path: &Path) -> Result<Mesh, LoadError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    match ext.as_str() {
        "obj" => load_obj(path),
        _ => Err(LoadError::new(
            path,
            ErrorKind::Invalid,
            format!("unsupported mesh format \"{ext}\"; litpipe reads .obj files"),
        )),
    }
}

/// Reads a Wavefront OBJ file.
pub fn load_obj(path: &Path) -> Result<Mesh, LoadError> {
    let source = std::fs::read(path).map_err(|e| LoadError::io(path, &e))?;
    let text = String::from_utf8_lossy(&source);
    check_obj_indices(path, &text)?;
    parse_obj(path, &text)
}

/// Parses OBJ `text`; `path` names it in errors.
pub fn parse_obj(path: &Path, text: &str) -> Result<Mesh, LoadError> {
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, _materials) = tobj::load_obj_buf(&mut text.as_bytes(), &options, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| LoadError::new(path, ErrorKind::Invalid, format!("malformed OBJ: {e}")))?;

    let all_have_normals = models
        .iter()
        .all(|m| m.mesh.indices.is_empty() || m.mesh.normals.len() == m.mesh.positions.len());
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut triangles = Vec::new();
    for model in &models {
        let m = &model.mesh;
        let base = positions.len() as u32;
        positions.extend(
            m.positions
                .chunks_exact(3)
                .map(|p| Vec3::new(p[0], p[1], p[2])),
        );
        if all_have_normals {
            normals.extend(
                m.normals
                    .chunks_exact(3)
                    .map(|n| Vec3::new(n[0], n[1], n[2])),
            );
        }
        triangles.extend(
            m.indices
                .chunks_exact(3)
                .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
        );
    }
    if triangles.is_empty() {
        return Err(LoadError::new(
            path,
            ErrorKind::Invalid,
            "the OBJ file has no faces",
        ));
    }
    if !all_have_normals {
        normals.clear();
    }
    Mesh::with_normals(positions, normals, triangles)
        .map_err(|e| LoadError::new(path, ErrorKind::Invalid, e.to_string()))
}

/// Checks every face index of an OBJ file against the vertices defined so far, so that an
/// out-of-range index is reported at its line and column (tobj reports no position).
fn check_obj_indices(path: &Path, text: &str) -> Result<(), LoadError> {
    let (mut n_v, mut n_vt, mut n_vn) = (0i64, 0i64, 0i64);
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let start = offset;
        offset += line.len();
        let body = line.split('#').next().unwrap_or("");
        let mut words = body.split_whitespace();
        match words.next() {
            Some("v") => n_v += 1,
            Some("vt") => n_vt += 1,
            Some("vn") => n_vn += 1,
            Some("f") => {
                for word in words {
                    let word_offset = start + (word.as_ptr() as usize - line.as_ptr() as usize);
                    for (slot, part) in word.split('/').enumerate() {
                        if part.is_empty() {
                            continue;
                        }
                        let (count, what) = match slot {
                            0 => (n_v, "vertex"),
                            1 => (n_vt, "texture coordinate"),
                            _ => (n_vn, "normal"),
                        };
                        let bad = |msg: String| {
                            LoadError::at(path, text, Some(word_offset), ErrorKind::Invalid, msg)
                        };
                        let index: i64 = part
                            .parse()
                            .map_err(|_| bad(format!("face index \"{part}\" is not an integer")))?;
                        let ok = if index > 0 {
                            index <= count
                        } else {
                            index < 0 && -index <= count
                        };
                        if !ok {
                            return Err(bad(format!(
                                "face refers to {what} {index}, but only {count} are defined before this line"
                            )));
                        }
                    }
                }
            }
            _ => {}
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quads_are_triangulated_and_groups_merged() {
        let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\ng a\nf 1 2 3 4\ng b\nf 1 3 4\n";
        let m = parse_obj(Path::new("t.obj"), obj).unwrap();
        assert_eq!(m.triangles().len(), 3);
        assert!(!m.has_normals());
    }

    #[test]
    fn vn_normals_are_used() {
        let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 2\nf 1//1 2//1 3//1\n";
        let m = parse_obj(Path::new("t.obj"), obj).unwrap();
        assert_eq!(m.normals(), &[Vec3::Z; 3]);
    }

    #[test]
    fn out_of_range_index_names_line_and_column() {
        let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n";
        let e = check_obj_indices(Path::new("t.obj"), obj).unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.obj:4:7: face refers to vertex 4, but only 3 are defined before this line"
        );
    }

    #[test]
    fn negative_indices_are_relative() {
        let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n";
        assert!(check_obj_indices(Path::new("t.obj"), obj).is_ok());
        assert!(check_obj_indices(Path::new("t.obj"), "v 0 0 0\nf -2 1 1\n").is_err());
    }
}
