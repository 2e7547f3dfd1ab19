//! Wavefront OBJ through `tobj`, with the `.mtl` files its `mtllib` lines name: polygons are
//! triangulated as fans, `v x y z r g b` colours, `vn` normals and `vt` texture coordinates
//! are kept where every face has them, every group and object is merged into one mesh, and
//! each `usemtl` group's triangles carry its material's id.
//!
//! Most files are read by [`fast`], in one streaming pass that builds the mesh as tobj and the
//! merge below would; a file it does not take (or an error) is read again the general way.

use super::{FileMaterial, Files, MeshFile, TextureRef, mesh_error};
use crate::error::{ErrorKind, LoadError, escaped};
use litpipe::Mesh;
use litpipe::glam::{Vec2, Vec3};
use litpipe::scene::Material;
use std::cell::RefCell;
use std::path::Path;

mod fast;

/// Reads a Wavefront OBJ file's mesh (without its materials).
pub fn load_obj(path: &Path) -> Result<Mesh, LoadError> {
    read_file(path, &super::NoFiles).map(|f| f.mesh)
}

/// Parses OBJ `text`'s mesh, without materials; `path` names it in errors.
pub fn parse_obj(path: &Path, text: &str) -> Result<Mesh, LoadError> {
    if let Some(f) = fast::read(path, text.as_bytes(), &super::NoFiles)? {
        return Ok(f.mesh);
    }
    check_obj_lines(path, text)?;
    parse(path, text, &super::NoFiles, &mut Vec::new()).map(|f| f.mesh)
}

/// Reads the OBJ file at `path`, with the material libraries `files` opens: streamed from
/// disk through [`fast::read`], or, for a file it does not take, read whole by [`read`].
pub(crate) fn read_file(path: &Path, files: &dyn Files) -> Result<MeshFile, LoadError> {
    let io = |e: std::io::Error| LoadError::io(path, &e);
    let file = std::fs::File::open(path).map_err(io)?;
    if let Some(f) = fast::read(
        path,
        std::io::BufReader::with_capacity(1 << 16, file),
        files,
    )? {
        return Ok(f);
    }
    let source = std::fs::read(path).map_err(io)?;
    read_general(path, &source, files)
}

/// Reads `source`, an OBJ file, with the material libraries `files` opens.
pub(crate) fn read(path: &Path, source: &[u8], files: &dyn Files) -> Result<MeshFile, LoadError> {
    match fast::read(path, source, files)? {
        Some(f) => Ok(f),
        None => read_general(path, source, files),
    }
}

/// [`read`] through tobj, for every file: the whole text checked line by line first (to place
/// a bad index), then parsed by tobj, then merged.
fn read_general(path: &Path, source: &[u8], files: &dyn Files) -> Result<MeshFile, LoadError> {
    // Checked as UTF-8 first: most files are, and `from_utf8_lossy` takes seven times as long
    // to find that out.
    let text = match std::str::from_utf8(source) {
        Ok(text) => std::borrow::Cow::Borrowed(text),
        Err(_) => String::from_utf8_lossy(source),
    };
    check_obj_lines(path, &text)?;
    let mut warnings = Vec::new();
    parse(path, &text, files, &mut warnings)
}

/// The options tobj reads with: what [`fast`] does too.
const OPTIONS: tobj::LoadOptions = tobj::LoadOptions {
    triangulate: true,
    single_index: true,
    ignore_points: true,
    ignore_lines: true,
};

/// Loads the material library `lib` that `path` names, through `files`, as tobj's material
/// loader: what goes wrong is pushed onto `problems` as a warning.
fn load_library(
    path: &Path,
    lib: &Path,
    files: &dyn Files,
    problems: &RefCell<Vec<String>>,
) -> tobj::MTLLoadResult {
    let name = lib.to_string_lossy();
    let shown = files.path(&name);
    match files.read(&name) {
        Ok(bytes) => match mtl_colours(&bytes) {
            Ok(mtl) => tobj::load_mtl_buf(&mut mtl.as_ref()).inspect_err(|e| {
                problems.borrow_mut().push(format!(
                    "{}: {e}; its materials are replaced by the default material",
                    shown.display()
                ))
            }),
            Err((line, message)) => {
                problems.borrow_mut().push(format!(
                    "{}:{line}: {message}; its materials are replaced by the default material",
                    shown.display()
                ));
                Err(tobj::LoadError::MaterialParseError)
            }
        },
        Err(e) => {
            problems.borrow_mut().push(format!(
                "{}: material library {} ({}); using the default material",
                path.display(),
                escaped(&format!("\"{}\"", shown.display())),
                LoadError::io(&shown, &e).message
            ));
            Err(tobj::LoadError::OpenFileFailed)
        }
    }
}

fn parse(
    path: &Path,
    text: &str,
    files: &dyn Files,
    warnings: &mut Vec<String>,
) -> Result<MeshFile, LoadError> {
    let problems: RefCell<Vec<String>> = RefCell::new(Vec::new());
    let (models, materials) = tobj::load_obj_buf(&mut text.as_bytes(), &OPTIONS, |lib| {
        load_library(path, lib, files, &problems)
    })
    .map_err(|e| {
        locate_bad_value(path, text).unwrap_or_else(|| {
            LoadError::new(path, ErrorKind::Invalid, format!("malformed OBJ: {e}"))
        })
    })?;
    warnings.extend(problems.into_inner());
    let materials: Vec<FileMaterial> = materials
        .unwrap_or_default()
        .iter()
        .map(|m| mtl_material(m, files))
        .collect();

    let faced = || models.iter().filter(|m| !m.mesh.indices.is_empty());
    let per_vertex =
        |m: &tobj::Model, values: &[f32], n: usize| values.len() * 3 == m.mesh.positions.len() * n;
    let all_normals = faced().all(|m| per_vertex(m, &m.mesh.normals, 3));
    let all_colors = faced().all(|m| per_vertex(m, &m.mesh.vertex_color, 3));
    let all_uvs = faced().all(|m| per_vertex(m, &m.mesh.texcoords, 2));
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut colors = Vec::new();
    let mut uvs = Vec::new();
    let mut triangles = Vec::new();
    let mut material_ids = Vec::new();
    for model in faced() {
        let m = &model.mesh;
        let base = positions.len() as u32;
        let v3 = |p: &[f32]| Vec3::new(p[0], p[1], p[2]);
        positions.extend(m.positions.chunks_exact(3).map(v3));
        if all_normals {
            normals.extend(m.normals.chunks_exact(3).map(v3));
        }
        if all_colors {
            colors.extend(m.vertex_color.chunks_exact(3).map(v3));
        }
        if all_uvs {
            uvs.extend(m.texcoords.chunks_exact(2).map(|t| Vec2::new(t[0], t[1])));
        }
        let before = triangles.len();
        triangles.extend(
            m.indices
                .chunks_exact(3)
                .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
        );
        let id = m
            .material_id
            .filter(|&i| i < materials.len())
            .map_or(u32::MAX, |i| i as u32);
        material_ids.resize(material_ids.len() + triangles.len() - before, id);
    }
    if triangles.is_empty() {
        return Err(LoadError::new(
            path,
            ErrorKind::Invalid,
            "the OBJ file has no faces",
        ));
    }
    let mesh = Mesh::with_normals(positions, normals, triangles)
        .and_then(|m| m.with_colors(colors))
        .and_then(|m| m.with_uvs(uvs))
        .map_err(|e| locate_bad_value(path, text).unwrap_or_else(|| mesh_error(path, e)))?;
    if material_ids.iter().all(|&i| i == u32::MAX) {
        material_ids.clear();
    }
    Ok(MeshFile {
        mesh,
        material_ids,
        materials,
        warnings: std::mem::take(warnings),
    })
}

/// The MTL file `bytes` with every colour statement (`Ka`, `Kd`, `Ks`, `Ke`) in the three
/// numbers tobj requires: `Kd 0.5`, which the MTL format defines as `Kd 0.5 0.5 0.5`, is
/// written out so; a colour of no number or two is an error at its 1-based line. tobj 4.0.5
/// panics on a colour of fewer than three numbers (found by fuzzing).
fn mtl_colours(bytes: &[u8]) -> Result<std::borrow::Cow<'_, [u8]>, (usize, String)> {
    let colour = |line: &[u8]| {
        let text = String::from_utf8_lossy(line);
        let mut words = text.split_whitespace();
        let key = words
            .next()
            .filter(|k| ["Ka", "Kd", "Ks", "Ke"].contains(k))?;
        Some((
            key.to_string(),
            words.map(str::to_string).collect::<Vec<_>>(),
        ))
    };
    let short = |line: &[u8]| colour(line).is_some_and(|(_, values)| values.len() < 3);
    if !bytes.split(|&b| b == b'\n').any(short) {
        return Ok(std::borrow::Cow::Borrowed(bytes));
    }
    let mut out = Vec::with_capacity(bytes.len() + 64);
    for (i, line) in bytes.split(|&b| b == b'\n').enumerate() {
        if i > 0 {
            out.push(b'\n');
        }
        match colour(line) {
            Some((key, values)) if values.len() < 3 => {
                let [r] = values.as_slice() else {
                    return Err((
                        i + 1,
                        format!(
                            "`{key}` needs three numbers (r g b) or one (grey); this line has {}",
                            values.len()
                        ),
                    ));
                };
                out.extend_from_slice(format!("{key} {r} {r} {r}").as_bytes());
            }
            _ => out.extend_from_slice(line),
        }
    }
    Ok(std::borrow::Cow::Owned(out))
}

/// An MTL material in the equation, exactly as the contract maps it: `Ka -> Oa` with `ka = 1`,
/// `Kd -> Od` with `kd = 1`, `Ks -> Os` with `ks = 1`, `Ns -> n`, `Ke -> E`, `map_Kd` the
/// texture. What a material leaves out: `Kd` 0.8 grey, `Ka` equal to `Kd`, `Ks` black (no
/// highlight), `Ns` 32, `Ke` black. `illum 0` and `illum 1` (the MTL illumination models
/// without a highlight) give `ks = 0`. Transparency (`d`, `Tr`) is ignored.
pub(crate) fn mtl_material(m: &tobj::Material, files: &dyn Files) -> FileMaterial {
    let v = |c: Option<[f32; 3]>| c.map(Vec3::from_array);
    let finite = |c: Vec3| {
        if c.is_finite() {
            c.max(Vec3::ZERO)
        } else {
            Vec3::ZERO
        }
    };
    let diffuse = finite(v(m.diffuse).unwrap_or(Vec3::splat(0.8)));
    let shininess = m.shininess.filter(|n| n.is_finite() && *n >= 0.0);
    FileMaterial {
        name: m.name.clone(),
        material: Material {
            ambient_color: finite(v(m.ambient).unwrap_or(diffuse)),
            diffuse_color: diffuse,
            specular_color: finite(v(m.specular).unwrap_or(Vec3::ZERO)),
            emission: finite(v(m.emissive).unwrap_or(Vec3::ZERO)),
            ka: 1.0,
            kd: 1.0,
            ks: if matches!(m.illumination_model, Some(0 | 1)) {
                0.0
            } else {
                1.0
            },
            shininess: shininess.unwrap_or(32.0),
        },
        texture: m
            .diffuse_texture
            .as_deref()
            .and_then(texture_file_name)
            .map(|name| TextureRef::File(files.path(name))),
    }
}

/// The file name of an MTL texture statement's arguments (`-s 1 1 1 -bm 0.5 wood grain.png`):
/// the options and their values dropped, the rest kept whole (names may contain spaces).
pub(crate) fn texture_file_name(args: &str) -> Option<&str> {
    let mut rest = args.trim();
    while rest.starts_with('-') {
        let (option, after) = rest.split_once(char::is_whitespace)?;
        // How many values each option takes at most (`-o`, `-s`, `-t` take 1 to 3 numbers).
        let (min, max) = match option {
            "-o" | "-s" | "-t" => (1, 3),
            "-mm" => (2, 2),
            _ => (1, 1),
        };
        rest = after.trim_start();
        for k in 0..max {
            let Some((value, after)) = rest.split_once(char::is_whitespace) else {
                break;
            };
            if k >= min && value.parse::<f32>().is_err() {
                break;
            }
            rest = after.trim_start();
        }
    }
    (!rest.is_empty()).then_some(rest)
}

/// The first `v`, `vt` or `vn` line whose numbers tobj refused or that are not finite (NaN,
/// infinite, or too large for `f32`), or whose vertex colour is missing where the first
/// vertex had one: looked for only once something is known to be wrong, to place it.
fn locate_bad_value(path: &Path, text: &str) -> Option<LoadError> {
    let mut first_colored = None;
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let start = offset;
        offset += line.len();
        let mut words = line.split('#').next().unwrap_or("").split_whitespace();
        let keyword = words.next();
        let (what, counts): (&str, &[usize]) = match keyword {
            Some("v") => ("vertex", &[3, 4, 6]),
            Some("vt") => ("texture coordinate", &[2, 3]),
            Some("vn") => ("normal", &[3]),
            _ => continue,
        };
        let bad = |msg: String| {
            Some(LoadError::at(
                path,
                text,
                Some(start),
                ErrorKind::Invalid,
                msg,
            ))
        };
        let mut n = 0;
        for word in words {
            n += 1;
            match word.parse::<f32>() {
                Ok(x) if x.is_finite() => {}
                Ok(_) => {
                    return bad(format!(
                        "{what} value \"{}\" is not a finite number",
                        escaped(word)
                    ));
                }
                Err(_) => {
                    return bad(format!(
                        "{what} value \"{}\" is not a number",
                        escaped(word)
                    ));
                }
            }
        }
        if !counts.contains(&n) {
            let expected = match counts {
                [3] => "3 numbers".to_string(),
                [2, 3] => "2 or 3 numbers".to_string(),
                _ => "3 numbers (x y z), 4 (x y z w) or 6 (x y z r g b)".to_string(),
            };
            return bad(format!("a {what} needs {expected}; this line has {n}"));
        }
        if keyword == Some("v") {
            let colored = n == 6;
            match first_colored {
                None => first_colored = Some(colored),
                Some(first) if first != colored => {
                    let which = if first {
                        "has no colour"
                    } else {
                        "has a colour"
                    };
                    return bad(format!(
                        "this vertex {which}, unlike the first vertex: vertex colours must be given on every `v` line or none"
                    ));
                }
                Some(_) => {}
            }
        }
    }
    None
}

/// Checks every face of an OBJ file: at least three corners, and every index against the
/// vertices defined so far, so that an out-of-range index is reported at its line and column
/// (tobj reports no position).
fn check_obj_lines(path: &Path, text: &str) -> Result<(), LoadError> {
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
                let corners = words.clone().count();
                if corners < 3 {
                    return Err(LoadError::at(
                        path,
                        text,
                        Some(start),
                        ErrorKind::Invalid,
                        format!("a face needs at least 3 corners; this one has {corners}"),
                    ));
                }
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
                        let index: i64 = part.parse().map_err(|_| {
                            bad(format!(
                                "face index \"{}\" is not an integer",
                                escaped(part)
                            ))
                        })?;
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
        // Corners seen, and whether one is under way.
        let (mut corners, mut in_corner) = (0, false);
        for &b in rest {
            match b {
                b'0'..=b'9' if digits < 18 => {
                    value = value * 10 + i64::from(b - b'0');
                    digits += 1;
                    in_corner = true;
                }
                b'-' if digits == 0 && !negative => (negative, in_corner) = (true, true),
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
                        b'/' => (slot, in_corner) = (slot + 1, true),
                        _ => {
                            corners += usize::from(in_corner);
                            (slot, in_corner) = (0, false);
                            if b == b'#' {
                                return corners >= 3;
                            }
                        }
                    }
                    (value, digits, negative) = (0, 0, false);
                }
                _ => return false,
            }
        }
        // A last line without a line break.
        let last = digits == 0 && !negative
            || Self::in_range(if negative { -value } else { value }, self.of_slot(slot).0);
        last && corners + usize::from(in_corner) >= 3
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every name opens the same MTL text.
    struct OneMtl(&'static str);

    impl Files for OneMtl {
        fn read(&self, _name: &str) -> std::io::Result<Vec<u8>> {
            Ok(self.0.as_bytes().to_vec())
        }
        fn path(&self, name: &str) -> std::path::PathBuf {
            name.into()
        }
    }

    #[test]
    fn an_mtl_colour_of_one_number_is_grey_and_of_two_a_warning() {
        let obj = b"mtllib m.mtl\nusemtl a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
        let grey = read(
            Path::new("t.obj"),
            obj,
            &OneMtl("newmtl a\r\nKd 0.5\r\nKs 1 1 1\n"),
        );
        let grey = grey.unwrap();
        assert!(grey.warnings.is_empty(), "{:?}", grey.warnings);
        assert_eq!(grey.materials[0].material.diffuse_color, Vec3::splat(0.5));
        assert_eq!(grey.materials[0].material.specular_color, Vec3::ONE);
        // tobj 4.0.5 panicked on these (fuzzing found it): now the default material.
        for mtl in ["newmtl a\nKa 0.1 0.2\n", "newmtl a\nKe\n"] {
            let f = read(Path::new("t.obj"), obj, &OneMtl(mtl)).unwrap();
            assert!(f.materials.is_empty());
            assert!(f.warnings[0].starts_with("m.mtl:2: `K"), "{:?}", f.warnings);
        }
    }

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
        let e = check_obj_lines(Path::new("t.obj"), obj).unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.obj:4:7: face refers to vertex 4, but only 3 are defined before this line"
        );
    }

    #[test]
    fn negative_indices_are_relative() {
        let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n";
        assert!(check_obj_lines(Path::new("t.obj"), obj).is_ok());
        assert!(check_obj_lines(Path::new("t.obj"), "v 0 0 0\nf -2 1 1\n").is_err());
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

    /// The fast path's result, and the general one's, which must agree where the fast path
    /// takes the file.
    fn both(obj: &str, files: &dyn Files) -> Option<(MeshFile, MeshFile)> {
        let path = Path::new("t.obj");
        let fast = fast::read(path, obj.as_bytes(), files).expect("no I/O error in memory")?;
        let general = read_general(path, obj.as_bytes(), files)
            .unwrap_or_else(|e| panic!("the fast path took a file the general one refuses: {e}"));
        Some((fast, general))
    }

    fn assert_same(a: &MeshFile, b: &MeshFile, obj: &str) {
        assert_eq!(a.mesh, b.mesh, "{obj}");
        assert_eq!(a.material_ids, b.material_ids, "{obj}");
        assert_eq!(a.materials, b.materials, "{obj}");
        assert_eq!(a.warnings, b.warnings, "{obj}");
    }

    const MTL: &str = "newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n";

    #[test]
    fn the_fast_path_takes_common_files_and_agrees() {
        let obj = "# made by hand\nmtllib m.mtl\no a\nv 0 0 0 1 0 0\nv 1 0 0 0 1 0\n\
                   v 1 1 0 0 0 1\nv 0 1 0 1 1 1\nvt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n\
                   usemtl red\nf 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/2/1\r\ng b\n\
                   usemtl blue\nf -4/-3/-1 -2/-1/-1 -1/-2/-1\nusemtl nothing\ns 1\n\
                   f 1/1/1 2/2/1 3/3/1 4/1/1\n";
        let (a, b) = both(obj, &OneMtl(MTL)).expect("the fast path takes it");
        assert_same(&a, &b, obj);
        assert_eq!(a.mesh.triangles().len(), 5);
        assert!(a.mesh.has_normals() && a.mesh.has_colors() && !a.mesh.uvs().is_empty());
        assert_eq!(a.material_ids, [0, 0, 1, u32::MAX, u32::MAX]);
        // Without a texture coordinate on one corner, none are kept; a missing library is a
        // warning on both paths.
        let obj = "mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3\n";
        let (a, b) = both(obj, &super::super::NoFiles).expect("the fast path takes it");
        assert_same(&a, &b, obj);
        assert!(a.mesh.uvs().is_empty() && a.warnings.len() == 1);
    }

    #[test]
    fn the_fast_path_leaves_what_it_does_not_take() {
        for obj in [
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0 # c\nf 1 2 3\n",
            "v 0 0 0 2\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
            "v 0 0 0\nv 1 0 0 1 1 1\nv 0 1 0\nf 1 2 3\n",
            "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2 3\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl\nf 1 2 3\n",
            "v 0 0 0\nv 1 0 0\n",
        ] {
            assert!(
                fast::read(Path::new("t.obj"), obj.as_bytes(), &super::super::NoFiles)
                    .unwrap()
                    .is_none(),
                "{obj}"
            );
        }
        let latin1 = b"# caf\xe9\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
        assert!(
            fast::read(Path::new("t.obj"), &latin1[..], &super::super::NoFiles)
                .unwrap()
                .is_none()
        );
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2000))]

        #[test]
        fn the_fast_path_agrees_with_tobj(
            prefix in 0..3usize,
            lines in proptest::collection::vec(
                proptest::prop_oneof![
                    // Lines the fast path takes (where the indices are in range)...
                    12 => proptest::sample::select(vec![
                        "v 0 0 0", "v 1 0 0", "v 1 1 0.5", "v -1 2 3", "vt 0 0", "vt 1 0.5",
                        "vt 0.2 0.3 0", "vn 0 0 1", "vn 1 0 0", "vn 0 0 0", "f 1 2 3",
                        "f -1 -2 -3", "f 1/1 2/2 3/1", "f 1//1 2//1 3//2",
                        "f 1/1/1 2/2/1 3/1/2 4/2/2", "f 1 2 3 4 5", "f 3 2 1", "f 1/1 2 3",
                        "f 2/1/1 3/1/1 4/1/1", "f +1 2 3", "f 2 3 4", "f 1/2 3/1 2/2",
                        "g a", "o b", "g", "usemtl red", "usemtl blue", "usemtl missing",
                        " usemtl red", "mtllib m.mtl", "# comment", "#v 1 2 3", "", "   ",
                        "s 1", "p 1", "\r",
                    ]),
                    // ... and lines it leaves to the general path.
                    1 => proptest::sample::select(vec![
                        "v 0 0 1 1 0 0", "v 1 2 3 4", "v 1 2", "v 1e39 0 0", "vt 1",
                        "f 1/2/3/4 2 3", "f 1 2", "f 0 1 2", "f 1 2 3 # c", "usemtl", "l 1 2",
                    ]),
                ],
                0..30,
            ),
            crlf in proptest::bool::ANY,
        ) {
            // Vertices, texture coordinates and normals first (coloured or not), so that most
            // faces are in range.
            let head = [
                "",
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nvt 0 0\nvt 1 1\nvn 0 0 1\nvn 0 1 0\n",
                "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nv 1 1 0 1 1 1\nvt 0 0\nvn 0 0 1\n",
            ][prefix];
            let obj = head.to_string() + &lines.join(if crlf { "\r\n" } else { "\n" });
            if let Some((a, b)) = both(&obj, &OneMtl(MTL)) {
                assert_same(&a, &b, &obj);
            }
        }
    }
}
