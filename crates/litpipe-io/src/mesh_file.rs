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
    // Checked as UTF-8 first: most files are, and `from_utf8_lossy` takes seven times as long
    // to find that out.
    let text = match std::str::from_utf8(&source) {
        Ok(text) => std::borrow::Cow::Borrowed(text),
        Err(_) => String::from_utf8_lossy(&source),
    };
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
    let mut counts = Counts::default();
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let start = offset;
        offset += line.len();
        if !counts.plain_line(line.as_bytes()) {
            counts.line(path, text, line, start)?;
        }
    }
    Ok(())
}

/// The vertices, texture coordinates and normals an OBJ file has defined so far.
#[derive(Default)]
struct Counts {
    v: i64,
    vt: i64,
    vn: i64,
}

impl Counts {
    /// The count of the face index slot `slot` (`v/vt/vn`) and what it counts.
    fn of_slot(&self, slot: usize) -> (i64, &'static str) {
        match slot {
            0 => (self.v, "vertex"),
            1 => (self.vt, "texture coordinate"),
            _ => (self.vn, "normal"),
        }
    }

    /// Whether `index` refers to an element of a list of `count`.
    fn in_range(index: i64, count: i64) -> bool {
        if index > 0 {
            index <= count
        } else {
            index < 0 && -index <= count
        }
    }

    /// Counts or checks `line`, any line of the file: `start` is its offset in `text`.
    fn line(&mut self, path: &Path, text: &str, line: &str, start: usize) -> Result<(), LoadError> {
        let body = line.split('#').next().unwrap_or("");
        let mut words = body.split_whitespace();
        match words.next() {
            Some("v") => self.v += 1,
            Some("vt") => self.vt += 1,
            Some("vn") => self.vn += 1,
            Some("f") => {
                for word in words {
                    let word_offset = start + (word.as_ptr() as usize - line.as_ptr() as usize);
                    for (slot, part) in word.split('/').enumerate() {
                        if part.is_empty() {
                            continue;
                        }
                        let (count, what) = self.of_slot(slot);
                        let bad = |msg: String| {
                            LoadError::at(path, text, Some(word_offset), ErrorKind::Invalid, msg)
                        };
                        let index: i64 = part
                            .parse()
                            .map_err(|_| bad(format!("face index \"{part}\" is not an integer")))?;
                        if !Self::in_range(index, count) {
                            return Err(bad(format!(
                                "face refers to {what} {index}, but only {count} are defined before this line"
                            )));
                        }
                    }
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// [`Counts::line`] for the lines most of a file is made of, without decoding
    /// characters: a `v`, `vt` or `vn` line, or an `f` line of ASCII whose indices are
    /// plain integers in range. Returns false, having counted nothing, for any other line,
    /// which [`Counts::line`] then takes. On a 1M-triangle OBJ this is most of the check's
    /// time saved.
    fn plain_line(&mut self, line: &[u8]) -> bool {
        match line {
            [b'v', b' ' | b'\t', ..] => self.v += 1,
            [b'v', b't', b' ' | b'\t', ..] => self.vt += 1,
            [b'v', b'n', b' ' | b'\t', ..] => self.vn += 1,
            [b'f', b' ' | b'\t', rest @ ..] => return self.plain_face(rest),
            _ => return false,
        }
        true
    }

    /// Whether the indices of an `f` line after its `f` are all plain and in range: in one
    /// pass over the bytes, each part of a `v/vt/vn` word an optional `-` and 1 to 18 ASCII
    /// digits (so that it cannot overflow). Anything else, such as a `+` that `str::parse`
    /// would take, or a byte that is not ASCII, returns false.
    fn plain_face(&self, rest: &[u8]) -> bool {
        let (mut slot, mut value, mut digits, mut negative) = (0, 0i64, 0, false);
        for &b in rest {
            match b {
                b'0'..=b'9' if digits < 18 => {
                    value = value * 10 + i64::from(b - b'0');
                    digits += 1;
                }
                b'-' if digits == 0 && !negative => negative = true,
                // The end of a part: `/`, `#`, or the whitespace `split_whitespace` splits
                // at, in ASCII.
                b'/' | b'#' | b' ' | b'\t' | b'\n' | b'\r' | 0x0b | 0x0c => {
                    if digits > 0 {
                        let index = if negative { -value } else { value };
                        if !Self::in_range(index, self.of_slot(slot).0) {
                            return false;
                        }
                    } else if negative {
                        return false;
                    }
                    match b {
                        b'#' => return true,
                        b'/' => slot += 1,
                        _ => slot = 0,
                    }
                    (value, digits, negative) = (0, 0, false);
                }
                _ => return false,
            }
        }
        // A last line without a line break.
        digits == 0 && !negative
            || Self::in_range(if negative { -value } else { value }, self.of_slot(slot).0)
    }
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

    #[test]
    fn the_plain_path_agrees_with_the_general_one() {
        // With 3 vertices, 2 texture coordinates and 1 normal defined: each line through
        // `plain_line` and through `line`. Where the plain path takes a line, the general one
        // accepts it and counts the same; every line marked `true` must take the plain path.
        let lines = [
            ("v 1 2 3\n", true),
            ("vt 0.5 0.5\n", true),
            ("vn 0 0 1\r\n", true),
            ("v\t1 2 3", true),
            ("f 1 2 3\n", true),
            ("f 1 2 3", true),
            ("f 1/1/1 2/2/1 3/2/1\r\n", true),
            ("f 1//1 2//1 3//1 # a comment\n", true),
            ("f -1 -2 -3\n", true),
            ("f\t1\t2 \t 3  \n", true),
            ("f 000000000000000001 2 3\n", true),
            ("f 1 2 4\n", false),
            ("f 1/3 2 3\n", false),
            ("f 1//2 2 3\n", false),
            ("f 0 1 2\n", false),
            ("f -4 1 2\n", false),
            ("f +1 2 3\n", false),
            ("f 1 - 2\n", false),
            ("f 1 --2 3\n", false),
            ("f 1-2 3 4\n", false),
            ("f 1 2 3x\n", false),
            ("f 1 2 3 -", false),
            ("f 1 2 0000000000000000001\n", false),
            ("f 99999999999999999999 1 2\n", false),
            ("f 1 2\u{a0}3\n", false),
            ("f 1 2 3 #\u{e9}\n", true),
            ("  v 1 2 3\n", false),
            ("vp 1 2\n", false),
            ("f# 1 2 3\n", false),
            ("# v 1 2 3\n", false),
            ("g group\n", false),
        ];
        let path = Path::new("t.obj");
        for (line, plain) in lines {
            let fresh = || Counts { v: 3, vt: 2, vn: 1 };
            let (mut a, mut b) = (fresh(), fresh());
            let took = a.plain_line(line.as_bytes());
            assert_eq!(took, plain, "{line:?}: plain path taken");
            let general = b.line(path, line, line, 0);
            if took {
                assert!(general.is_ok(), "{line:?}: the general path rejects it");
                assert_eq!((a.v, a.vt, a.vn), (b.v, b.vt, b.vn), "{line:?}: counts");
            } else {
                assert_eq!(
                    (a.v, a.vt, a.vn),
                    (3, 2, 1),
                    "{line:?}: counted, then refused"
                );
            }
        }
    }

    #[test]
    fn a_non_utf8_file_still_loads() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("latin1.obj");
        let mut bytes = b"# caf\xe9\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_vec();
        std::fs::write(&file, &bytes).unwrap();
        assert_eq!(load_obj(&file).unwrap().triangles().len(), 1);
        bytes.extend_from_slice(b"f 1 2 \xe94\n");
        std::fs::write(&file, &bytes).unwrap();
        let e = load_obj(&file).unwrap_err().to_string();
        assert!(e.contains(":6:7: face index"), "{e}");
    }
}
