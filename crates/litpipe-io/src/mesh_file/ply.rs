//! PLY files (ASCII, binary little- and big-endian) through `ply-rs-bw`, with a direct reader
//! for the common binary layouts.
//!
//! What is read from the `vertex` element: `x y z` (any scalar type), normals `nx ny nz`,
//! colours `red green blue` (also `r g b` and `diffuse_red diffuse_green diffuse_blue`; an
//! `alpha` is ignored) and texture coordinates `u v` (also `s t`, `texture_u texture_v`,
//! `texture_s texture_t`), each kept only when all its components are there. From the `face`
//! element: the `vertex_indices` (or `vertex_index`) list, of any count and integer index type;
//! polygons are triangulated as fans. Every other element and property is skipped.
//!
//! Vertex colours are kept as linear RGB, undecoded: an integer channel is divided by its
//! type's largest value (a `uchar` by 255), a `float` or `double` one is taken as it is.
//! PLY says nothing about colour spaces, and the tools that write these files (trimesh,
//! Open3D, MeshLab) hand the values straight to GL as vertex colours, so litpipe does the same.
//! Texture coordinates keep PLY's convention, which is litpipe's: `(0, 0)` at the image's
//! bottom-left, so nothing is flipped.
//!
//! Hostile input: before the body is read, the header's counts are checked against the bytes
//! that follow it (a binary record needs at least the sum of its scalar sizes, an ASCII one
//! at least two bytes), so a 100-byte file declaring 2^31 vertices fails at once instead of
//! looping. `ply-rs-bw` caps its own preallocation (64 Ki entries per element or list), but it
//! would loop over a declared count and silently merge a property or element declared twice
//! (its header is a map by name), so both are refused here too. Its ASCII grammar takes no
//! `nan` or `inf`; such a value is reported at its line with the vertex it belongs to.

use super::{MeshFile, mesh_error};
use crate::error::{ErrorKind, LoadError, escaped};
use litpipe::Mesh;
use litpipe::glam::{Vec2, Vec3};
use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{
    ElementDef, Encoding, Header, PropertyAccess, PropertyAccessResult, PropertyType, ScalarType,
};
use std::collections::HashSet;
use std::path::Path;

/// Reads `bytes`, a PLY file; `path` names it in messages.
pub(crate) fn read(path: &Path, bytes: &[u8]) -> Result<MeshFile, LoadError> {
    read_with(path, bytes, true)
}

/// Reads `bytes`, with the direct binary reader where the layout allows it and `fast` is set,
/// and through `ply-rs-bw` otherwise (the tests compare the two).
fn read_with(path: &Path, bytes: &[u8], fast: bool) -> Result<MeshFile, LoadError> {
    let scan = scan_header(path, bytes)?;
    let header = parse_header(path, bytes, &scan)?;
    let body = &bytes[scan.body_start..];
    check_counts(path, &header, &scan, body.len())?;
    let plan = Plan::new(path, &header, &scan)?;
    let decoded = if header.encoding != Encoding::Ascii && fast && plan.fast_layout(&header) {
        read_binary_fast(path, &header, &scan, &plan, body)?
    } else {
        read_with_ply_rs(path, &header, &scan, &plan, body)?
    };
    let Decoded {
        positions,
        normals,
        colors,
        uvs,
        triangles,
    } = decoded;
    let mesh = Mesh::with_normals(positions, normals, triangles)
        .and_then(|m| m.with_colors(colors))
        .and_then(|m| m.with_uvs(uvs))
        .map_err(|e| mesh_error(path, e))?;
    Ok(MeshFile::from_mesh(mesh))
}

/// What the reader's own pass over the header found.
struct Scan {
    /// Offset of the first byte after the `end_header` line.
    body_start: usize,
    /// Number of lines up to and including `end_header`.
    header_lines: usize,
    /// The line of each `element` declaration, in order.
    element_lines: Vec<usize>,
}

/// One line of the header as text (lossy, without its line break).
fn header_line(raw: &[u8]) -> String {
    let raw = raw.strip_suffix(b"\n").unwrap_or(raw);
    let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
    String::from_utf8_lossy(raw).into_owned()
}

/// Checks the magic, the format line and that no element or property is declared twice, and
/// finds where the body starts.
fn scan_header(path: &Path, bytes: &[u8]) -> Result<Scan, LoadError> {
    let mut offset = 0;
    let mut line_no = 0;
    // Names seen, in sets: a header of a million properties must not take a million squared.
    let mut elements: HashSet<String> = HashSet::new();
    let mut element = String::new();
    let mut properties: HashSet<String> = HashSet::new();
    let mut element_lines = Vec::new();
    let mut format_seen = false;
    while offset < bytes.len() {
        let end = bytes[offset..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |p| offset + p + 1);
        let text = header_line(&bytes[offset..end]);
        offset = end;
        line_no += 1;
        let words: Vec<&str> = text.split_ascii_whitespace().collect();
        if line_no == 1 {
            if words != ["ply"] {
                return Err(LoadError::new(
                    path,
                    ErrorKind::Invalid,
                    "not a PLY file: it does not start with the line \"ply\"",
                ));
            }
            continue;
        }
        let bad = |msg: String| Err(LoadError::at_line(path, line_no, ErrorKind::Invalid, msg));
        match words.first().copied() {
            Some("end_header") => {
                if !format_seen {
                    return bad("the header has no format line".into());
                }
                return Ok(Scan {
                    body_start: end,
                    header_lines: line_no,
                    element_lines,
                });
            }
            Some("format") => {
                let known = ["ascii", "binary_little_endian", "binary_big_endian"];
                match words.get(1) {
                    Some(f) if known.contains(f) => format_seen = true,
                    other => {
                        return bad(format!(
                            "unknown PLY format \"{}\"; litpipe reads ascii, \
                             binary_little_endian and binary_big_endian",
                            escaped(other.copied().unwrap_or(""))
                        ));
                    }
                }
            }
            Some("element") => {
                let name = words.get(1).copied().unwrap_or("").to_string();
                if !elements.insert(name.clone()) {
                    return bad(format!("element \"{}\" is declared twice", escaped(&name)));
                }
                element = name;
                properties.clear();
                element_lines.push(line_no);
            }
            Some("property") => {
                let name = words.last().copied().unwrap_or("").to_string();
                if !elements.is_empty() && !properties.insert(name.clone()) {
                    return bad(format!(
                        "property \"{}\" of element \"{}\" is declared twice",
                        escaped(&name),
                        escaped(&element)
                    ));
                }
            }
            _ => {}
        }
    }
    if line_no == 0 {
        return Err(LoadError::new(
            path,
            ErrorKind::Invalid,
            "not a PLY file: it is empty (a PLY file starts with the line \"ply\")",
        ));
    }
    Err(LoadError::new(
        path,
        ErrorKind::Invalid,
        "the PLY header has no end_header line (the file is truncated or not a PLY file)",
    ))
}

/// The header as `ply-rs-bw` reads it.
fn parse_header(path: &Path, bytes: &[u8], scan: &Scan) -> Result<Header, LoadError> {
    let mut reader = Reader::new(&bytes[..scan.body_start]);
    Parser::<Skip>::new()
        .read_header(&mut reader)
        .map_err(|e| match e.line() {
            Some(line) => {
                let text = bytes
                    .split(|&b| b == b'\n')
                    .nth(line.saturating_sub(1))
                    .map(header_line)
                    .unwrap_or_default();
                LoadError::at_line(
                    path,
                    line,
                    ErrorKind::Invalid,
                    format!("malformed PLY header line \"{}\"", escaped(&text)),
                )
            }
            None => LoadError::new(
                path,
                ErrorKind::Invalid,
                format!("malformed PLY header: {}", first_line(&e.to_string())),
            ),
        })
}

/// The first line of a library's message, made safe to print.
fn first_line(message: &str) -> String {
    escaped(message.lines().next().unwrap_or("").trim())
}

fn scalar_size(t: &ScalarType) -> usize {
    match t {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    }
}

fn type_name(t: &ScalarType) -> &'static str {
    match t {
        ScalarType::Char => "char",
        ScalarType::UChar => "uchar",
        ScalarType::Short => "short",
        ScalarType::UShort => "ushort",
        ScalarType::Int => "int",
        ScalarType::UInt => "uint",
        ScalarType::Float => "float",
        ScalarType::Double => "double",
    }
}

/// The fewest bytes one binary record of `element` can take (every list empty).
fn min_binary_size(element: &ElementDef) -> usize {
    element
        .properties
        .values()
        .map(|p| match &p.data_type {
            PropertyType::Scalar(t) => scalar_size(t),
            PropertyType::List(count, _) => scalar_size(count),
        })
        .sum()
}

/// Whether every record of `element` has the same size (no lists), and that size.
fn fixed_size(element: &ElementDef) -> Option<usize> {
    element
        .properties
        .values()
        .all(|p| matches!(p.data_type, PropertyType::Scalar(_)))
        .then(|| min_binary_size(element))
}

/// Refuses a header whose counts the body cannot hold, before anything is read or allocated.
fn check_counts(
    path: &Path,
    header: &Header,
    scan: &Scan,
    body_len: usize,
) -> Result<(), LoadError> {
    let ascii = header.encoding == Encoding::Ascii;
    let mut needed: usize = 0;
    for (k, element) in header.elements.values().enumerate() {
        // An ASCII record is a line: at least one number and a line break. A binary record of
        // no properties takes no bytes, but still counts one here so that a count is bounded.
        let min = if ascii {
            2
        } else {
            min_binary_size(element).max(1)
        };
        let total = element.count.checked_mul(min);
        let need = total.map_or_else(|| "more than 2^64".to_string(), |t| format!("at least {t}"));
        needed = total
            .and_then(|t| needed.checked_add(t))
            .unwrap_or(usize::MAX);
        // The last line of an ASCII file may lack its line break.
        let available = if ascii { body_len + 1 } else { body_len };
        if needed > available {
            let line = scan.element_lines.get(k).copied().unwrap_or(1);
            return Err(LoadError::at_line(
                path,
                line,
                ErrorKind::Invalid,
                format!(
                    "the header declares {} \"{}\" elements, which need {need} bytes \
                     ({min} each{}), but only {body_len} bytes follow the header \
                     (the file is truncated or its header is wrong)",
                    element.count,
                    escaped(&element.name),
                    if k > 0 {
                        ", after the elements before it"
                    } else {
                        ""
                    },
                ),
            ));
        }
    }
    Ok(())
}

/// The vertex attributes litpipe reads, by their slot in [`Vertex`].
const NAMES: [&str; 23] = [
    "x",
    "y",
    "z",
    "nx",
    "ny",
    "nz",
    "red",
    "green",
    "blue",
    "r",
    "g",
    "b",
    "diffuse_red",
    "diffuse_green",
    "diffuse_blue",
    "u",
    "v",
    "s",
    "t",
    "texture_u",
    "texture_v",
    "texture_s",
    "texture_t",
];
/// Slots `COLOR_SLOTS` hold colour channels, which integers are normalized for.
const COLOR_SLOTS: std::ops::Range<usize> = 6..15;

fn slot(name: &str) -> Option<usize> {
    NAMES.iter().position(|n| *n == name)
}

/// Which element and properties hold what.
struct Plan {
    /// Index (in header order) and count of the vertex element.
    vertex: usize,
    n_vertices: usize,
    /// Index of the face element.
    face: usize,
    /// The face element's list of corners.
    indices_name: String,
    /// Slots of the position, normal, colour and texture coordinate.
    pos: [usize; 3],
    normal: Option<[usize; 3]>,
    color: Option<[usize; 3]>,
    uv: Option<[usize; 2]>,
}

impl Plan {
    fn new(path: &Path, header: &Header, scan: &Scan) -> Result<Plan, LoadError> {
        let at = |k: usize, msg: String| {
            let line = scan.element_lines.get(k).copied().unwrap_or(1);
            LoadError::at_line(path, line, ErrorKind::Invalid, msg)
        };
        let Some((vertex, _, vertices)) = header.elements.get_full("vertex") else {
            return Err(LoadError::new(
                path,
                ErrorKind::Invalid,
                "the PLY file has no vertex element",
            ));
        };
        let scalar = |name: &str| {
            vertices
                .properties
                .get(name)
                .is_some_and(|p| matches!(p.data_type, PropertyType::Scalar(_)))
        };
        let group = |names: &[&str]| names.iter().all(|n| scalar(n));
        if !group(&["x", "y", "z"]) {
            return Err(at(
                vertex,
                "the vertex element has no scalar x, y and z properties".into(),
            ));
        }
        let slots3 = |n: [&str; 3]| n.map(|n| slot(n).unwrap_or(0));
        let pick3 =
            |options: &[[&str; 3]]| options.iter().find(|o| group(&o[..])).map(|o| slots3(*o));
        let normal = pick3(&[["nx", "ny", "nz"]]);
        let color = pick3(&[
            ["red", "green", "blue"],
            ["r", "g", "b"],
            ["diffuse_red", "diffuse_green", "diffuse_blue"],
        ]);
        let uv = [
            ["u", "v"],
            ["s", "t"],
            ["texture_u", "texture_v"],
            ["texture_s", "texture_t"],
        ]
        .iter()
        .find(|o| group(&o[..]))
        .map(|o| o.map(|n| slot(n).unwrap_or(0)));

        let faces = header.elements.get_full("face").filter(|f| f.2.count > 0);
        let Some((face, _, faces)) = faces else {
            return Err(LoadError::new(
                path,
                ErrorKind::Invalid,
                format!(
                    "the PLY file is a point cloud: {} vertices and no faces, so there is \
                     nothing to shade",
                    vertices.count
                ),
            ));
        };
        let indices = ["vertex_indices", "vertex_index"]
            .into_iter()
            .find(|n| faces.properties.contains_key(*n));
        let Some(indices_name) = indices else {
            return Err(at(
                face,
                "the face element has no vertex_indices (or vertex_index) list".into(),
            ));
        };
        match &faces.properties[indices_name].data_type {
            PropertyType::List(_, ScalarType::Float | ScalarType::Double) => {
                return Err(at(
                    face,
                    format!("the face element's {indices_name} are not integers"),
                ));
            }
            PropertyType::Scalar(_) => {
                return Err(at(
                    face,
                    format!("the face element's {indices_name} is not a list"),
                ));
            }
            PropertyType::List(..) => {}
        }
        Ok(Plan {
            vertex,
            n_vertices: vertices.count,
            face,
            indices_name: indices_name.to_string(),
            pos: [0, 1, 2],
            normal,
            color,
            uv,
        })
    }

    /// Whether the direct binary reader takes this layout: vertex records of scalars only,
    /// and every list's count a single byte.
    fn fast_layout(&self, header: &Header) -> bool {
        let vertex = &header.elements[self.vertex];
        fixed_size(vertex).is_some()
            && header.elements.values().all(|e| {
                e.properties.values().all(|p| match &p.data_type {
                    PropertyType::Scalar(_) => true,
                    PropertyType::List(count, _) => scalar_size(count) == 1,
                })
            })
    }

    fn decoded(&self, vertices: usize, faces: usize) -> Decoded {
        Decoded {
            positions: Vec::with_capacity(vertices),
            normals: Vec::with_capacity(if self.normal.is_some() { vertices } else { 0 }),
            colors: Vec::with_capacity(if self.color.is_some() { vertices } else { 0 }),
            uvs: Vec::with_capacity(if self.uv.is_some() { vertices } else { 0 }),
            triangles: Vec::with_capacity(faces),
        }
    }
}

/// The arrays of the mesh.
#[derive(Debug, PartialEq)]
struct Decoded {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    colors: Vec<Vec3>,
    uvs: Vec<Vec2>,
    triangles: Vec<[u32; 3]>,
}

impl Decoded {
    fn push_vertex(&mut self, plan: &Plan, v: &[f32; 23]) {
        let v3 = |s: [usize; 3]| Vec3::new(v[s[0]], v[s[1]], v[s[2]]);
        self.positions.push(v3(plan.pos));
        if let Some(s) = plan.normal {
            self.normals.push(v3(s));
        }
        if let Some(s) = plan.color {
            self.colors.push(v3(s));
        }
        if let Some(s) = plan.uv {
            self.uvs.push(Vec2::new(v[s[0]], v[s[1]]));
        }
    }

    /// The first vertex whose position is not finite, as an error at `place(index)`.
    fn check_positions(&self, place: impl Fn(usize, String) -> LoadError) -> Result<(), LoadError> {
        match self.positions.iter().position(|p| !p.is_finite()) {
            Some(i) => {
                let p = self.positions[i];
                Err(place(
                    i,
                    format!(
                        "vertex {i} has a position that is not finite: ({}, {}, {})",
                        p.x, p.y, p.z
                    ),
                ))
            }
            None => Ok(()),
        }
    }
}

/// Appends the fan of `corners` (face `face`) to `triangles`, checking every index.
fn fan(
    face: usize,
    corners: impl ExactSizeIterator<Item = i64>,
    n_vertices: usize,
    triangles: &mut Vec<[u32; 3]>,
) -> Result<(), String> {
    let n = corners.len();
    if n < 3 {
        return Err(format!(
            "face {face} has {n} corner{}; a face needs at least 3",
            if n == 1 { "" } else { "s" }
        ));
    }
    let mut first = 0;
    let mut previous = 0;
    for (k, i) in corners.enumerate() {
        if i < 0 || i as u64 >= n_vertices as u64 {
            return Err(format!(
                "face {face} refers to vertex {i}, but the file has {n_vertices} vertices"
            ));
        }
        let i = i as u32;
        match k {
            0 => first = i,
            1 => {}
            _ => triangles.push([first, previous, i]),
        }
        previous = i;
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// The direct binary reader.

/// A scalar at the start of `b`, as `f64` (`b` holds at least its size).
#[inline]
fn scalar_at(b: &[u8], t: &ScalarType, big: bool) -> f64 {
    macro_rules! get {
        ($ty:ty, $n:expr) => {{
            let a: [u8; $n] = b[..$n].try_into().unwrap_or([0; $n]);
            f64::from(if big {
                <$ty>::from_be_bytes(a)
            } else {
                <$ty>::from_le_bytes(a)
            })
        }};
    }
    match t {
        ScalarType::Char => f64::from(b[0] as i8),
        ScalarType::UChar => f64::from(b[0]),
        ScalarType::Short => get!(i16, 2),
        ScalarType::UShort => get!(u16, 2),
        ScalarType::Int => get!(i32, 4),
        ScalarType::UInt => get!(u32, 4),
        ScalarType::Float => get!(f32, 4),
        ScalarType::Double => get!(f64, 8),
    }
}

/// An integer type's largest value, which a colour channel of that type is divided by.
fn color_scale(t: &ScalarType) -> f64 {
    match t {
        ScalarType::Char => f64::from(i8::MAX),
        ScalarType::UChar => f64::from(u8::MAX),
        ScalarType::Short => f64::from(i16::MAX),
        ScalarType::UShort => f64::from(u16::MAX),
        ScalarType::Int => f64::from(i32::MAX),
        ScalarType::UInt => f64::from(u32::MAX),
        ScalarType::Float | ScalarType::Double => 1.0,
    }
}

/// How the direct reader walks one property of a record with lists: the list's count and item
/// types (`None` for a scalar), the scalar's or item's size, and whether it is the corners.
type Step = (Option<(ScalarType, ScalarType)>, usize, bool);

fn read_binary_fast(
    path: &Path,
    header: &Header,
    scan: &Scan,
    plan: &Plan,
    body: &[u8],
) -> Result<Decoded, LoadError> {
    let big = header.encoding == Encoding::BinaryBigEndian;
    let n_faces = header.elements[plan.face].count;
    let mut out = plan.decoded(plan.n_vertices, n_faces);
    let file_offset = |o: usize| (scan.body_start + o) as u64;
    let truncated = |o: usize, what: &str, index: usize| {
        LoadError::at_byte(
            path,
            file_offset(o),
            ErrorKind::Invalid,
            format!(
                "the file ends inside {} {index} (it is truncated)",
                escaped(what)
            ),
        )
    };
    let mut pos = 0usize;
    let mut vertex_start = 0;
    for (k, element) in header.elements.values().enumerate() {
        if k == plan.vertex {
            let size = fixed_size(element).unwrap_or(0);
            // Each slot's offset in the record, its type and its scale.
            let mut fields: Vec<(usize, usize, ScalarType, f64)> = Vec::new();
            let mut off = 0;
            for (name, p) in &element.properties {
                if let PropertyType::Scalar(t) = &p.data_type {
                    if let Some(s) = slot(name) {
                        let scale = if COLOR_SLOTS.contains(&s) {
                            color_scale(t)
                        } else {
                            1.0
                        };
                        fields.push((s, off, t.clone(), scale));
                    }
                    off += scalar_size(t);
                }
            }
            let total = element.count * size; // checked against the body already
            if body.len() - pos < total {
                let i = (body.len() - pos) / size.max(1);
                return Err(truncated(pos + i * size, "vertex", i));
            }
            vertex_start = pos;
            let mut v = [0f32; 23];
            for record in body[pos..pos + total].chunks_exact(size.max(1)) {
                for (s, off, t, scale) in &fields {
                    v[*s] = match t {
                        ScalarType::Float => {
                            let b: [u8; 4] = record[*off..*off + 4].try_into().unwrap_or([0; 4]);
                            if big {
                                f32::from_be_bytes(b)
                            } else {
                                f32::from_le_bytes(b)
                            }
                        }
                        _ => (scalar_at(&record[*off..], t, big) / scale) as f32,
                    };
                }
                out.push_vertex(plan, &v);
            }
            pos += total;
            continue;
        }
        if let Some(size) = fixed_size(element) {
            let total = element.count * size;
            if body.len() - pos < total {
                let i = (body.len() - pos) / size.max(1);
                return Err(truncated(pos + i * size, &element.name, i));
            }
            pos += total;
            continue;
        }
        let is_face = k == plan.face;
        let mut corners: Vec<i64> = Vec::new();
        // The common face record, a single list of 4-byte indices after a one-byte count,
        // read in a tight loop; anything else goes property by property below.
        let simple = is_face && element.properties.len() == 1;
        let item = match element.properties.first().map(|(_, p)| &p.data_type) {
            Some(PropertyType::List(
                ScalarType::UChar,
                t @ (ScalarType::Int | ScalarType::UInt),
            )) => Some(t.clone()),
            _ => None,
        };
        if let Some(item) = item.filter(|_| simple) {
            let n_vertices = plan.n_vertices as u64;
            let signed = item == ScalarType::Int;
            let index_at = |o: usize| -> i64 {
                let b: [u8; 4] = body[o..o + 4].try_into().unwrap_or([0; 4]);
                let u = if big {
                    u32::from_be_bytes(b)
                } else {
                    u32::from_le_bytes(b)
                };
                if signed {
                    i64::from(u as i32)
                } else {
                    i64::from(u)
                }
            };
            for index in 0..element.count {
                let start = pos;
                let Some(&c) = body.get(pos) else {
                    return Err(truncated(start, &element.name, index));
                };
                let n = usize::from(c);
                let end = pos + 1 + 4 * n;
                if end > body.len() {
                    return Err(truncated(start, &element.name, index));
                }
                if n == 3 {
                    let t = [index_at(pos + 1), index_at(pos + 5), index_at(pos + 9)];
                    if t.iter().all(|&i| (i as u64) < n_vertices) {
                        out.triangles.push(t.map(|i| i as u32));
                        pos = end;
                        continue;
                    }
                }
                corners.clear();
                corners.extend((0..n).map(|j| index_at(pos + 1 + 4 * j)));
                fan(
                    index,
                    corners.iter().copied(),
                    plan.n_vertices,
                    &mut out.triangles,
                )
                .map_err(|m| LoadError::at_byte(path, file_offset(start), ErrorKind::Invalid, m))?;
                pos = end;
            }
            continue;
        }
        // Each property's size (scalars) or count and item types (lists), and whether it is
        // the face's corners.
        let steps: Vec<Step> = element
            .properties
            .iter()
            .map(|(name, p)| match &p.data_type {
                PropertyType::Scalar(t) => (None, scalar_size(t), false),
                PropertyType::List(c, t) => (
                    Some((c.clone(), t.clone())),
                    scalar_size(t),
                    is_face && *name == plan.indices_name,
                ),
            })
            .collect();
        for index in 0..element.count {
            let start = pos;
            for (list, size, corners_here) in &steps {
                let Some((count_type, item)) = list else {
                    pos += size;
                    if pos > body.len() {
                        return Err(truncated(start, &element.name, index));
                    }
                    continue;
                };
                let Some(&c) = body.get(pos) else {
                    return Err(truncated(start, &element.name, index));
                };
                let n = match count_type {
                    ScalarType::Char if (c as i8) < 0 => {
                        return Err(LoadError::at_byte(
                            path,
                            file_offset(pos),
                            ErrorKind::Invalid,
                            format!(
                                "{} {index} has a list of {} entries",
                                escaped(&element.name),
                                c as i8
                            ),
                        ));
                    }
                    _ => usize::from(c),
                };
                pos += 1;
                let end = pos + n * size;
                if end > body.len() {
                    return Err(truncated(start, &element.name, index));
                }
                if *corners_here {
                    corners.clear();
                    corners.extend(
                        body[pos..end]
                            .chunks_exact(*size)
                            .map(|b| scalar_at(b, item, big) as i64),
                    );
                }
                pos = end;
            }
            if is_face {
                fan(
                    index,
                    corners.iter().copied(),
                    plan.n_vertices,
                    &mut out.triangles,
                )
                .map_err(|m| LoadError::at_byte(path, file_offset(start), ErrorKind::Invalid, m))?;
            }
        }
    }
    let size = fixed_size(&header.elements[plan.vertex]).unwrap_or(0);
    out.check_positions(|i, m| {
        LoadError::at_byte(
            path,
            file_offset(vertex_start + i * size),
            ErrorKind::Invalid,
            m,
        )
    })?;
    Ok(out)
}

// ---------------------------------------------------------------------------------------
// Through ply-rs-bw.

/// A record of an element litpipe does not read.
struct Skip;

impl PropertyAccess for Skip {
    fn new() -> Self {
        Skip
    }
}

/// A vertex record: every attribute litpipe reads, by slot.
struct Vertex([f32; 23]);

impl Vertex {
    fn set(&mut self, name: &str, value: f64, scale: f64) -> PropertyAccessResult {
        match slot(name) {
            Some(s) => {
                let scale = if COLOR_SLOTS.contains(&s) { scale } else { 1.0 };
                self.0[s] = (value / scale) as f32;
                PropertyAccessResult::Set
            }
            None => PropertyAccessResult::Ignored,
        }
    }
}

impl PropertyAccess for Vertex {
    fn new() -> Self {
        Vertex([0.0; 23])
    }
    fn set_char(&mut self, name: &str, value: i8) -> PropertyAccessResult {
        self.set(name, value.into(), color_scale(&ScalarType::Char))
    }
    fn set_uchar(&mut self, name: &str, value: u8) -> PropertyAccessResult {
        self.set(name, value.into(), color_scale(&ScalarType::UChar))
    }
    fn set_short(&mut self, name: &str, value: i16) -> PropertyAccessResult {
        self.set(name, value.into(), color_scale(&ScalarType::Short))
    }
    fn set_ushort(&mut self, name: &str, value: u16) -> PropertyAccessResult {
        self.set(name, value.into(), color_scale(&ScalarType::UShort))
    }
    fn set_int(&mut self, name: &str, value: i32) -> PropertyAccessResult {
        self.set(name, value.into(), color_scale(&ScalarType::Int))
    }
    fn set_uint(&mut self, name: &str, value: u32) -> PropertyAccessResult {
        self.set(name, value.into(), color_scale(&ScalarType::UInt))
    }
    fn set_float(&mut self, name: &str, value: f32) -> PropertyAccessResult {
        self.set(name, value.into(), 1.0)
    }
    fn set_double(&mut self, name: &str, value: f64) -> PropertyAccessResult {
        self.set(name, value, 1.0)
    }
}

/// A face record: its corner lists under either name.
#[derive(Default)]
struct Face {
    vertex_indices: Vec<i64>,
    vertex_index: Vec<i64>,
}

impl Face {
    fn set<T: Into<i64>>(&mut self, name: &str, value: Vec<T>) -> PropertyAccessResult {
        let list = match name {
            "vertex_indices" => &mut self.vertex_indices,
            "vertex_index" => &mut self.vertex_index,
            _ => return PropertyAccessResult::Ignored,
        };
        *list = value.into_iter().map(Into::into).collect();
        PropertyAccessResult::Set
    }
}

impl PropertyAccess for Face {
    fn new() -> Self {
        Face::default()
    }
    fn set_list_char(&mut self, name: &str, value: Vec<i8>) -> PropertyAccessResult {
        self.set(name, value)
    }
    fn set_list_uchar(&mut self, name: &str, value: Vec<u8>) -> PropertyAccessResult {
        self.set(name, value)
    }
    fn set_list_short(&mut self, name: &str, value: Vec<i16>) -> PropertyAccessResult {
        self.set(name, value)
    }
    fn set_list_ushort(&mut self, name: &str, value: Vec<u16>) -> PropertyAccessResult {
        self.set(name, value)
    }
    fn set_list_int(&mut self, name: &str, value: Vec<i32>) -> PropertyAccessResult {
        self.set(name, value)
    }
    fn set_list_uint(&mut self, name: &str, value: Vec<u32>) -> PropertyAccessResult {
        self.set(name, value)
    }
}

fn read_with_ply_rs(
    path: &Path,
    header: &Header,
    scan: &Scan,
    plan: &Plan,
    body: &[u8],
) -> Result<Decoded, LoadError> {
    let ascii = header.encoding == Encoding::Ascii;
    let mut reader = Reader::new(body);
    let mut vertices: Vec<Vertex> = Vec::new();
    let mut faces: Vec<Face> = Vec::new();
    // The body line (ASCII) or record number at which each element starts.
    let mut first_record = 0usize;
    let mut vertex_first = 0;
    let mut face_first = 0;
    // The byte offset of the vertex records, while every record before them has a fixed size.
    let mut vertex_offset = Some(0usize);
    let mut fixed_before = Some(0usize);
    for (k, element) in header.elements.values().enumerate() {
        let failed = |e: ply_rs_bw::parser::ParseError| {
            ply_rs_error(path, header, scan, body, element, first_record, &e)
        };
        if k == plan.vertex {
            vertex_first = first_record;
            vertex_offset = fixed_before;
            vertices = Parser::<Vertex>::new()
                .read_payload_for_element(&mut reader, element, header)
                .map_err(failed)?;
        } else if k == plan.face {
            face_first = first_record;
            faces = Parser::<Face>::new()
                .read_payload_for_element(&mut reader, element, header)
                .map_err(failed)?;
        } else {
            Parser::<Skip>::new()
                .read_payload_for_element(&mut reader, element, header)
                .map_err(failed)?;
        }
        first_record += element.count;
        fixed_before = fixed_before
            .zip(fixed_size(element))
            .map(|(before, size)| before + size * element.count);
    }
    let mut out = plan.decoded(vertices.len(), faces.len().saturating_mul(2));
    for v in &vertices {
        out.push_vertex(plan, &v.0);
    }
    drop(vertices);
    let line_of = |first: usize, i: usize| scan.header_lines + first + i + 1;
    let vertex_size = fixed_size(&header.elements[plan.vertex]);
    out.check_positions(|i, m| {
        if ascii {
            LoadError::at_line(path, line_of(vertex_first, i), ErrorKind::Invalid, m)
        } else if let Some((offset, size)) = vertex_offset.zip(vertex_size) {
            let o = scan.body_start + offset + i * size;
            LoadError::at_byte(path, o as u64, ErrorKind::Invalid, m)
        } else {
            LoadError::new(path, ErrorKind::Invalid, m)
        }
    })?;
    for (f, face) in faces.iter().enumerate() {
        let corners = if plan.indices_name == "vertex_indices" {
            &face.vertex_indices
        } else {
            &face.vertex_index
        };
        fan(
            f,
            corners.iter().copied(),
            plan.n_vertices,
            &mut out.triangles,
        )
        .map_err(|m| {
            if ascii {
                LoadError::at_line(path, line_of(face_first, f), ErrorKind::Invalid, m)
            } else {
                LoadError::new(path, ErrorKind::Invalid, m)
            }
        })?;
    }
    Ok(out)
}

/// `ply-rs-bw`'s error while reading `element`'s records (the first of which is record
/// `first` of the body), told in litpipe's words and placed at its line where it has one.
fn ply_rs_error(
    path: &Path,
    header: &Header,
    scan: &Scan,
    body: &[u8],
    element: &ElementDef,
    first: usize,
    e: &ply_rs_bw::parser::ParseError,
) -> LoadError {
    let name = escaped(&element.name);
    // ply-rs-bw counts the body's lines (or binary records) from 1.
    let index = e.line().map(|l| l.saturating_sub(1).saturating_sub(first));
    if e.kind() == std::io::ErrorKind::UnexpectedEof {
        let which = index.map_or_else(String::new, |i| format!(" {i}"));
        return LoadError::new(
            path,
            ErrorKind::Invalid,
            format!(
                "the file ends inside {name}{which} (the header declares {}; the file is truncated)",
                element.count
            ),
        );
    }
    if header.encoding == Encoding::Ascii {
        if e.kind() == std::io::ErrorKind::InvalidData && e.line().is_none() {
            return LoadError::new(
                path,
                ErrorKind::Invalid,
                format!("the {name} lines are not text (invalid UTF-8)"),
            );
        }
        if let (Some(line), Some(i)) = (e.line(), index) {
            let text = body
                .split(|&b| b == b'\n')
                .nth(line - 1)
                .map(header_line)
                .unwrap_or_default();
            let why = diagnose_ascii(&text, element)
                .unwrap_or_else(|| format!("cannot read the line \"{}\"", escaped(&text)));
            return LoadError::at_line(
                path,
                scan.header_lines + line,
                ErrorKind::Invalid,
                format!("{name} {i}: {why}"),
            );
        }
    }
    let which = index.map_or_else(String::new, |i| format!(" {i}"));
    LoadError::new(
        path,
        ErrorKind::Invalid,
        format!("cannot read {name}{which}: {}", first_line(&e.to_string())),
    )
}

/// Whether `tok` is a number as PLY's ASCII grammar (and ply-rs-bw) writes it: an optional
/// sign, digits, optionally a point and digits, optionally an exponent.
fn ply_number(tok: &str) -> bool {
    let b = tok.as_bytes();
    let mut i = 0;
    let digits = |i: &mut usize| {
        let start = *i;
        while *i < b.len() && b[*i].is_ascii_digit() {
            *i += 1;
        }
        *i > start
    };
    if i < b.len() && (b[i] == b'-' || b[i] == b'+') {
        i += 1;
    }
    if !digits(&mut i) {
        return false;
    }
    if i < b.len() && b[i] == b'.' {
        i += 1;
        if !digits(&mut i) {
            return false;
        }
    }
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        i += 1;
        if i < b.len() && (b[i] == b'-' || b[i] == b'+') {
            i += 1;
        }
        if !digits(&mut i) {
            return false;
        }
    }
    i == b.len()
}

/// What is wrong with an ASCII record `line` of `element`, found again by hand.
fn diagnose_ascii(line: &str, element: &ElementDef) -> Option<String> {
    let mut tokens = line.split_ascii_whitespace();
    let check = |tok: Option<&str>, t: &ScalarType, what: &str| -> Option<String> {
        let Some(tok) = tok else {
            return Some(format!(
                "the line ends before {what}; the header declares more values"
            ));
        };
        let shown = escaped(tok);
        let float = matches!(t, ScalarType::Float | ScalarType::Double);
        match tok.parse::<f64>() {
            Ok(v) if !v.is_finite() => {
                return Some(format!("{what} is \"{shown}\", not a finite number"));
            }
            Ok(_) if !ply_number(tok) => {
                return Some(format!(
                    "{what} \"{shown}\" is not a number as PLY writes one (digits on both \
                     sides of a point)"
                ));
            }
            Ok(v) if !float => {
                let (lo, hi) = match t {
                    ScalarType::Char => (f64::from(i8::MIN), f64::from(i8::MAX)),
                    ScalarType::UChar => (0.0, f64::from(u8::MAX)),
                    ScalarType::Short => (f64::from(i16::MIN), f64::from(i16::MAX)),
                    ScalarType::UShort => (0.0, f64::from(u16::MAX)),
                    ScalarType::Int => (f64::from(i32::MIN), f64::from(i32::MAX)),
                    _ => (0.0, f64::from(u32::MAX)),
                };
                if v.fract() != 0.0 || v < lo || v > hi || tok.contains(['.', 'e', 'E']) {
                    return Some(format!(
                        "{what} \"{shown}\" is not a {} (an integer from {lo} to {hi})",
                        type_name(t)
                    ));
                }
            }
            Ok(_) => {}
            Err(_) => return Some(format!("{what} \"{shown}\" is not a number")),
        }
        None
    };
    for (name, p) in &element.properties {
        match &p.data_type {
            PropertyType::Scalar(t) => {
                if let Some(m) = check(tokens.next(), t, name) {
                    return Some(m);
                }
            }
            PropertyType::List(count_type, item) => {
                let tok = tokens.next();
                let what = format!("the length of {name}");
                if let Some(m) = check(tok, count_type, &what) {
                    return Some(m);
                }
                let n: usize = tok.and_then(|t| t.parse().ok()).unwrap_or(0);
                for k in 0..n {
                    if let Some(m) = check(tokens.next(), item, &format!("{name}[{k}]")) {
                        return Some(m);
                    }
                }
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const REAL: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/real-meshes"
    );

    #[derive(Clone, Copy, Debug, PartialEq)]
    enum Enc {
        Ascii,
        Le,
        Be,
    }

    impl Enc {
        fn name(self) -> &'static str {
            match self {
                Enc::Ascii => "ascii",
                Enc::Le => "binary_little_endian",
                Enc::Be => "binary_big_endian",
            }
        }
    }

    fn integer(ty: &str) -> bool {
        !matches!(ty, "float" | "double" | "float32" | "float64")
    }

    fn put(out: &mut Vec<u8>, ty: &str, v: f64, enc: Enc) {
        if enc == Enc::Ascii {
            if integer(ty) {
                out.extend_from_slice(format!("{} ", v as i64).as_bytes());
            } else {
                out.extend_from_slice(format!("{v} ").as_bytes());
            }
            return;
        }
        macro_rules! b {
            ($x:expr) => {{
                let x = $x;
                if enc == Enc::Le {
                    out.extend_from_slice(&x.to_le_bytes())
                } else {
                    out.extend_from_slice(&x.to_be_bytes())
                }
            }};
        }
        match ty {
            "char" | "int8" => b!(v as i8),
            "uchar" | "uint8" => b!(v as u8),
            "short" | "int16" => b!(v as i16),
            "ushort" | "uint16" => b!(v as u16),
            "int" | "int32" => b!(v as i32),
            "uint" | "uint32" => b!(v as u32),
            "float" | "float32" => b!(v as f32),
            "double" | "float64" => b!(v),
            _ => panic!("unknown type {ty}"),
        }
    }

    /// A PLY file: vertices with `props` (name, type), faces as lists `list` (count type,
    /// index type, name) with optional extra face properties after the list.
    struct Spec<'a> {
        props: &'a [(&'a str, &'a str)],
        vertices: &'a [Vec<f64>],
        list: (&'a str, &'a str, &'a str),
        faces: &'a [Vec<i64>],
    }

    fn ply(spec: &Spec, enc: Enc) -> Vec<u8> {
        let mut out = format!(
            "ply\nformat {} 1.0\ncomment made by a test\nelement vertex {}\n",
            enc.name(),
            spec.vertices.len()
        );
        for (name, ty) in spec.props {
            out += &format!("property {ty} {name}\n");
        }
        out += &format!(
            "element face {}\nproperty list {} {} {}\nend_header\n",
            spec.faces.len(),
            spec.list.0,
            spec.list.1,
            spec.list.2
        );
        let mut out = out.into_bytes();
        let newline = |out: &mut Vec<u8>| {
            if enc == Enc::Ascii {
                out.pop();
                out.push(b'\n');
            }
        };
        for v in spec.vertices {
            for ((_, ty), x) in spec.props.iter().zip(v) {
                put(&mut out, ty, *x, enc);
            }
            newline(&mut out);
        }
        for f in spec.faces {
            put(&mut out, spec.list.0, f.len() as f64, enc);
            for &i in f {
                put(&mut out, spec.list.1, i as f64, enc);
            }
            newline(&mut out);
        }
        out
    }

    fn load(bytes: &[u8]) -> Result<Mesh, LoadError> {
        read(Path::new("t.ply"), bytes).map(|f| f.mesh)
    }

    /// Reads `bytes` through both readers and checks they agree.
    fn load_both(bytes: &[u8]) -> Result<Mesh, LoadError> {
        let fast = read_with(Path::new("t.ply"), bytes, true).map(|f| f.mesh);
        let slow = read_with(Path::new("t.ply"), bytes, false).map(|f| f.mesh);
        match (&fast, &slow) {
            (Ok(a), Ok(b)) => assert_eq!(a, b, "the direct reader and ply-rs-bw disagree"),
            (Err(_), Err(_)) => {}
            _ => panic!("one reader failed: direct {fast:?}, ply-rs-bw {slow:?}"),
        }
        fast
    }

    fn err(bytes: &[u8]) -> LoadError {
        let e = load(bytes).expect_err("the file should be refused");
        let slow = read_with(Path::new("t.ply"), bytes, false).expect_err("refused by both");
        assert!(!e.message.chars().any(char::is_control), "{e}");
        assert!(!slow.message.chars().any(char::is_control), "{slow}");
        e
    }

    /// A square pyramid: a quad base and four triangles, with normals, colours and uvs.
    fn pyramid_vertices() -> Vec<Vec<f64>> {
        // x y z nx ny nz red green blue u v
        vec![
            vec![-1.0, 0.0, -1.0, 0.0, -1.0, 0.0, 255.0, 0.0, 0.0, 0.0, 0.0],
            vec![1.0, 0.0, -1.0, 0.0, -1.0, 0.0, 0.0, 255.0, 0.0, 1.0, 0.0],
            vec![1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 255.0, 1.0, 1.0],
            vec![-1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 51.0, 102.0, 204.0, 0.0, 1.0],
            vec![0.0, 2.5, 0.0, 0.0, 1.0, 0.0, 255.0, 255.0, 255.0, 0.5, 0.25],
        ]
    }

    const PYRAMID_PROPS: [(&str, &str); 11] = [
        ("x", "float"),
        ("y", "float"),
        ("z", "float"),
        ("nx", "float"),
        ("ny", "float"),
        ("nz", "float"),
        ("red", "uchar"),
        ("green", "uchar"),
        ("blue", "uchar"),
        ("u", "float"),
        ("v", "float"),
    ];

    fn pyramid_faces() -> Vec<Vec<i64>> {
        vec![
            vec![0, 1, 2, 3],
            vec![0, 4, 1],
            vec![1, 4, 2],
            vec![2, 4, 3],
            vec![3, 4, 0],
        ]
    }

    fn pyramid(enc: Enc) -> Vec<u8> {
        ply(
            &Spec {
                props: &PYRAMID_PROPS,
                vertices: &pyramid_vertices(),
                list: ("uchar", "int", "vertex_indices"),
                faces: &pyramid_faces(),
            },
            enc,
        )
    }

    fn check_pyramid(m: &Mesh) {
        let v = pyramid_vertices();
        let positions: Vec<Vec3> = v
            .iter()
            .map(|r| Vec3::new(r[0] as f32, r[1] as f32, r[2] as f32))
            .collect();
        assert_eq!(m.positions(), &positions[..]);
        let normals: Vec<Vec3> = v
            .iter()
            .map(|r| Vec3::new(r[3] as f32, r[4] as f32, r[5] as f32))
            .collect();
        assert_eq!(m.normals(), &normals[..]);
        let colors: Vec<Vec3> = v
            .iter()
            .map(|r| Vec3::new(r[6] as f32, r[7] as f32, r[8] as f32) / 255.0)
            .collect();
        assert_eq!(m.colors(), &colors[..]);
        assert_eq!(m.colors()[3], Vec3::new(0.2, 0.4, 0.8));
        let uvs: Vec<Vec2> = v
            .iter()
            .map(|r| Vec2::new(r[9] as f32, r[10] as f32))
            .collect();
        assert_eq!(m.uvs(), &uvs[..]);
        assert_eq!(
            m.triangles(),
            &[
                [0, 1, 2],
                [0, 2, 3],
                [0, 4, 1],
                [1, 4, 2],
                [2, 4, 3],
                [3, 4, 0]
            ]
        );
    }

    #[test]
    fn ascii_and_both_binaries_give_the_same_mesh() {
        let ascii = load_both(&pyramid(Enc::Ascii)).unwrap();
        let le = load_both(&pyramid(Enc::Le)).unwrap();
        let be = load_both(&pyramid(Enc::Be)).unwrap();
        check_pyramid(&ascii);
        assert_eq!(ascii, le);
        assert_eq!(ascii, be);
    }

    #[test]
    fn crlf_line_breaks_and_extra_spaces() {
        let text = String::from_utf8(pyramid(Enc::Ascii)).unwrap();
        let crlf = text
            .replace('\n', " \r\n")
            .replace("format ascii", "format  ascii");
        check_pyramid(&load_both(crlf.as_bytes()).unwrap());
        // A binary file whose header lines end in CRLF: the body starts after end_header's.
        let bytes = pyramid(Enc::Le);
        let head = bytes
            .windows(11)
            .position(|w| w == b"end_header\n")
            .unwrap()
            + 11;
        let header = String::from_utf8(bytes[..head].to_vec())
            .unwrap()
            .replace('\n', "\r\n");
        let mut crlf = header.into_bytes();
        crlf.extend_from_slice(&bytes[head..]);
        check_pyramid(&load_both(&crlf).unwrap());
    }

    #[test]
    fn every_scalar_type_for_positions_counts_and_indices() {
        let types = [
            "char", "uchar", "short", "ushort", "int", "uint", "float", "double", "int8", "uint8",
            "int16", "uint16", "int32", "uint32", "float32", "float64",
        ];
        let vertices = vec![
            vec![0.0, 0.0, 0.0],
            vec![2.0, 0.0, 0.0],
            vec![2.0, 3.0, 0.0],
            vec![0.0, 3.0, 1.0],
        ];
        let faces = vec![vec![0, 1, 2, 3]];
        for ty in types {
            for enc in [Enc::Ascii, Enc::Le, Enc::Be] {
                let props = [("x", ty), ("y", ty), ("z", ty)];
                let mut lists = vec![("uchar", ty)];
                if integer(ty) {
                    lists.push((ty, "uint"));
                    lists.push((ty, ty));
                }
                for (count, index) in lists {
                    let index = if integer(index) { index } else { "int" };
                    let bytes = ply(
                        &Spec {
                            props: &props,
                            vertices: &vertices,
                            list: (count, index, "vertex_indices"),
                            faces: &faces,
                        },
                        enc,
                    );
                    let m = load_both(&bytes)
                        .unwrap_or_else(|e| panic!("{ty} {count} {index} {enc:?}: {e}"));
                    assert_eq!(m.positions()[2], Vec3::new(2.0, 3.0, 0.0), "{ty} {enc:?}");
                    assert_eq!(m.positions()[3], Vec3::new(0.0, 3.0, 1.0), "{ty} {enc:?}");
                    assert_eq!(m.triangles(), &[[0, 1, 2], [0, 2, 3]], "{ty} {enc:?}");
                }
            }
        }
    }

    #[test]
    fn a_quad_and_a_pentagon_are_fans() {
        let vertices: Vec<Vec<f64>> = (0..9).map(|i| vec![i as f64, 0.0, 1.0]).collect();
        for enc in [Enc::Ascii, Enc::Le, Enc::Be] {
            let bytes = ply(
                &Spec {
                    props: &[("x", "float"), ("y", "float"), ("z", "float")],
                    vertices: &vertices,
                    list: ("uchar", "uint", "vertex_indices"),
                    faces: &[vec![0, 1, 2, 3], vec![4, 5, 6, 7, 8]],
                },
                enc,
            );
            let m = load_both(&bytes).unwrap();
            assert_eq!(
                m.triangles(),
                &[[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7], [4, 7, 8]]
            );
            assert!(!m.has_normals() && !m.has_colors() && m.uvs().is_empty());
        }
    }

    /// A triangle with the attribute properties `props` after x y z, whose values are `values`
    /// for every vertex.
    fn triangle_with(props: &[(&str, &str)], values: &[f64], enc: Enc) -> Vec<u8> {
        let mut all = vec![("x", "float"), ("y", "float"), ("z", "float")];
        all.extend_from_slice(props);
        let vertices: Vec<Vec<f64>> = (0..3)
            .map(|i| {
                let mut v = vec![i as f64, (i * i) as f64, 0.0];
                v.extend_from_slice(values);
                v
            })
            .collect();
        ply(
            &Spec {
                props: &all,
                vertices: &vertices,
                list: ("uchar", "int", "vertex_indices"),
                faces: &[vec![0, 1, 2]],
            },
            enc,
        )
    }

    #[test]
    fn colours_as_bytes_or_floats_under_every_name() {
        for enc in [Enc::Ascii, Enc::Le, Enc::Be] {
            let bytes = triangle_with(
                &[
                    ("red", "uchar"),
                    ("green", "uchar"),
                    ("blue", "uchar"),
                    ("alpha", "uchar"),
                ],
                &[255.0, 51.0, 0.0, 7.0],
                enc,
            );
            let m = load_both(&bytes).unwrap();
            assert_eq!(m.colors(), &[Vec3::new(1.0, 0.2, 0.0); 3]);
            for names in [
                ["red", "green", "blue"],
                ["r", "g", "b"],
                ["diffuse_red", "diffuse_green", "diffuse_blue"],
            ] {
                let props: Vec<(&str, &str)> = names.iter().map(|n| (*n, "float")).collect();
                let m = load_both(&triangle_with(&props, &[0.25, 0.5, 2.0], enc)).unwrap();
                assert_eq!(m.colors(), &[Vec3::new(0.25, 0.5, 2.0); 3], "{names:?}");
            }
            // A ushort channel is divided by 65535.
            let props = [("red", "ushort"), ("green", "ushort"), ("blue", "ushort")];
            let m = load_both(&triangle_with(&props, &[65535.0, 0.0, 65535.0], enc)).unwrap();
            assert_eq!(m.colors()[0], Vec3::new(1.0, 0.0, 1.0));
            // Two channels alone are no colour.
            let props = [("red", "uchar"), ("green", "uchar")];
            let m = load_both(&triangle_with(&props, &[1.0, 2.0], enc)).unwrap();
            assert!(!m.has_colors());
        }
    }

    #[test]
    fn texture_coordinates_under_every_name_unflipped() {
        for enc in [Enc::Ascii, Enc::Le, Enc::Be] {
            for names in [
                ["u", "v"],
                ["s", "t"],
                ["texture_u", "texture_v"],
                ["texture_s", "texture_t"],
            ] {
                let props: Vec<(&str, &str)> = names.iter().map(|n| (*n, "float")).collect();
                let m = load_both(&triangle_with(&props, &[0.25, 0.75], enc)).unwrap();
                assert_eq!(m.uvs(), &[Vec2::new(0.25, 0.75); 3], "{names:?}");
            }
            let props = [("nx", "double"), ("ny", "double"), ("nz", "double")];
            let m = load_both(&triangle_with(&props, &[0.0, 0.0, 2.0], enc)).unwrap();
            assert_eq!(m.normals(), &[Vec3::Z; 3]);
        }
    }

    #[test]
    fn vertex_index_is_read_like_vertex_indices() {
        for enc in [Enc::Ascii, Enc::Le, Enc::Be] {
            let spec = |name| Spec {
                props: &PYRAMID_PROPS,
                vertices: &[],
                list: ("uchar", "int", name),
                faces: &[],
            };
            let a = ply(
                &Spec {
                    vertices: &pyramid_vertices(),
                    faces: &pyramid_faces(),
                    ..spec("vertex_index")
                },
                enc,
            );
            check_pyramid(&load_both(&a).unwrap());
        }
    }

    #[test]
    fn properties_in_any_order_and_other_elements_are_skipped() {
        let order = [10, 6, 2, 8, 4, 0, 9, 1, 7, 3, 5];
        let props: Vec<(&str, &str)> = order.iter().map(|&k| PYRAMID_PROPS[k]).collect();
        let vertices: Vec<Vec<f64>> = pyramid_vertices()
            .iter()
            .map(|v| order.iter().map(|&k| v[k]).collect())
            .collect();
        for enc in [Enc::Ascii, Enc::Le, Enc::Be] {
            let bytes = ply(
                &Spec {
                    props: &props,
                    vertices: &vertices,
                    list: ("uchar", "int", "vertex_indices"),
                    faces: &pyramid_faces(),
                },
                enc,
            );
            check_pyramid(&load_both(&bytes).unwrap());
        }
        // Faces first, with properties around the list, and an edge element in between.
        for enc in [Enc::Ascii, Enc::Le, Enc::Be] {
            let mut out = format!(
                "ply\nformat {} 1.0\nelement face 2\nproperty uchar flags\n\
                 property list uchar int vertex_indices\nproperty float quality\n\
                 element edge 1\nproperty list uchar int vertex1\nproperty int vertex2\n\
                 element vertex 4\nproperty double z\nproperty short x\nproperty float y\n\
                 end_header\n",
                enc.name()
            )
            .into_bytes();
            let nl = |out: &mut Vec<u8>| {
                if enc == Enc::Ascii {
                    out.push(b'\n')
                }
            };
            for f in [[0, 1, 2], [0, 2, 3]] {
                put(&mut out, "uchar", 9.0, enc);
                put(&mut out, "uchar", 3.0, enc);
                for i in f {
                    put(&mut out, "int", i as f64, enc);
                }
                put(&mut out, "float", 0.5, enc);
                nl(&mut out);
            }
            put(&mut out, "uchar", 2.0, enc);
            put(&mut out, "int", 1.0, enc);
            put(&mut out, "int", 2.0, enc);
            put(&mut out, "int", 3.0, enc);
            nl(&mut out);
            for v in [
                [0.0, 1.0, 2.0],
                [3.0, 4.0, 5.0],
                [6.0, 7.0, 8.0],
                [9.0, 10.0, 11.0],
            ] {
                put(&mut out, "double", v[0], enc);
                put(&mut out, "short", v[1], enc);
                put(&mut out, "float", v[2], enc);
                nl(&mut out);
            }
            let m = load_both(&out).unwrap_or_else(|e| panic!("{enc:?}: {e}"));
            assert_eq!(m.positions()[1], Vec3::new(4.0, 5.0, 3.0));
            assert_eq!(m.triangles(), &[[0, 1, 2], [0, 2, 3]]);
        }
    }

    #[test]
    fn a_point_cloud_is_refused_with_its_vertex_count() {
        let none = b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n\
            property float y\nproperty float z\nend_header\n0 0 0\n1 1 1\n";
        let e = err(none);
        assert!(
            e.message
                .contains("point cloud: 2 vertices and no faces, so there is nothing to shade"),
            "{e}"
        );
        let zero = ply(
            &Spec {
                props: &PYRAMID_PROPS,
                vertices: &pyramid_vertices(),
                list: ("uchar", "int", "vertex_indices"),
                faces: &[],
            },
            Enc::Le,
        );
        assert!(err(&zero).message.contains("point cloud: 5 vertices"));
    }

    #[test]
    fn a_huge_count_in_a_small_file_fails_before_reading() {
        for enc in [Enc::Ascii, Enc::Le, Enc::Be] {
            let mut bytes = format!(
                "ply\nformat {} 1.0\nelement vertex 2147483648\nproperty float x\n\
                 property float y\nproperty float z\nelement face 1\n\
                 property list uchar int vertex_indices\nend_header\n",
                enc.name()
            )
            .into_bytes();
            bytes.resize(bytes.len().max(100), b'0');
            let e = err(&bytes);
            let min = if enc == Enc::Ascii { 2 } else { 12 };
            assert_eq!(e.location, Some((3, 1)), "{e}");
            assert!(
                e.message.starts_with(&format!(
                    "the header declares 2147483648 \"vertex\" elements, which need at least \
                     {} bytes ({min} each)",
                    2147483648u64 * min
                )),
                "{e}"
            );
        }
        // The faces' count, after the vertices, and a count past 2^64 bytes.
        let e = err(
            b"ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n\
            property float y\nproperty float z\nelement face 18446744073709551615\n\
            property list uchar int vertex_indices\nproperty double q\nend_header\n\
            \0\0\0\0\0\0\0\0\0\0\0\0",
        );
        assert_eq!(e.location, Some((7, 1)));
        assert!(e.message.contains("more than 2^64 bytes"), "{e}");
        // An element of no properties still needs a byte per record to be believed.
        let e = err(
            b"ply\nformat binary_little_endian 1.0\nelement nothing 4000000000\n\
            element vertex 1\nproperty float x\nproperty float y\nproperty float z\n\
            element face 0\nproperty list uchar int vertex_indices\nend_header\n",
        );
        assert!(e.message.contains("\"nothing\""), "{e}");
    }

    #[test]
    fn a_truncated_body_is_an_error() {
        for enc in [Enc::Ascii, Enc::Le, Enc::Be] {
            let bytes = pyramid(enc);
            // Cut inside the faces: the count check passes, the faces run out.
            let cut = &bytes[..bytes.len() - 9];
            let e = err(cut);
            assert!(
                e.message.contains("truncated") || e.message.contains("ends before"),
                "{enc:?}: {e}"
            );
        }
        let e = err(b"ply\nformat ascii 1.0\nelement vertex 3\n");
        assert!(e.message.contains("no end_header"), "{e}");
    }

    #[test]
    fn wrong_magic_and_unknown_format() {
        assert!(
            err(b"PLY\nformat ascii 1.0\nend_header\n")
                .message
                .contains("not a PLY file")
        );
        assert!(
            err(b"solid cube\n")
                .message
                .contains("does not start with the line \"ply\"")
        );
        assert!(err(b"").message.contains("not a PLY file"));
        let e = err(b"ply\nformat binary_middle_endian\x1b[2J 1.0\nend_header\n");
        assert_eq!(e.location, Some((2, 1)));
        assert!(
            e.message
                .starts_with("unknown PLY format \"binary_middle_endian\\u{1b}[2J\"")
        );
        let e = err(b"ply\nelement vertex 1\nend_header\n");
        assert!(e.message.contains("no format line"), "{e}");
        let e = err(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n");
        assert_eq!(e.location, Some((4, 1)), "{e}");
        assert!(
            e.message
                .contains("malformed PLY header line \"property float128 x\"")
        );
        let e = err(
            b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n\
            property double x\nend_header\n",
        );
        assert!(
            e.message
                .contains("property \"x\" of element \"vertex\" is declared twice")
        );
    }

    #[test]
    fn bad_faces_are_named() {
        for enc in [Enc::Ascii, Enc::Le, Enc::Be] {
            let spec = |faces| Spec {
                props: &PYRAMID_PROPS,
                vertices: &[],
                list: ("uchar", "int", "vertex_indices"),
                faces,
            };
            let vertices = pyramid_vertices();
            let faces = [vec![0, 1, 2], vec![0, 1, 5]];
            let e = err(&ply(
                &Spec {
                    vertices: &vertices,
                    ..spec(&faces)
                },
                enc,
            ));
            assert!(
                e.message
                    .contains("face 1 refers to vertex 5, but the file has 5 vertices"),
                "{e}"
            );
            if enc == Enc::Ascii {
                assert_eq!(e.location, Some((25, 1)), "{e}");
            } else {
                assert!(e.byte.is_some(), "{e}");
            }
            let faces = [vec![0, 1, 2], vec![0, 1, 2], vec![-1, 1, 2]];
            let e = err(&ply(
                &Spec {
                    vertices: &vertices,
                    ..spec(&faces)
                },
                enc,
            ));
            assert!(e.message.contains("face 2 refers to vertex -1"), "{e}");
            let faces = [vec![0, 1]];
            let e = err(&ply(
                &Spec {
                    vertices: &vertices,
                    ..spec(&faces)
                },
                enc,
            ));
            assert!(
                e.message
                    .contains("face 0 has 2 corners; a face needs at least 3"),
                "{e}"
            );
        }
    }

    #[test]
    fn non_finite_positions_are_placed() {
        let header = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n\
            property float y\nproperty float z\nelement face 1\n\
            property list uchar int vertex_indices\nend_header\n";
        for (value, shown) in [
            ("nan", "\"nan\", not a finite number"),
            ("-inf", "\"-inf\""),
        ] {
            let text = format!("{header}0 0 0\n1 {value} 0\n0 1 0\n3 0 1 2\n");
            let e = err(text.as_bytes());
            assert_eq!(e.location, Some((11, 1)), "{e}");
            assert!(e.message.starts_with("vertex 1: y is "), "{e}");
            assert!(e.message.contains(shown), "{e}");
        }
        // Too large for f32: read, then found not finite.
        let e = err(format!("{header}0 0 0\n1 1 0\n0 1e39 0\n3 0 1 2\n").as_bytes());
        assert_eq!(e.location, Some((12, 1)), "{e}");
        assert!(
            e.message
                .contains("vertex 2 has a position that is not finite"),
            "{e}"
        );
        // A wrong value elsewhere is named too.
        let e = err(format!("{header}0 0 0\n1 1 0\n0 1 0\n3 0 x 2\n").as_bytes());
        assert_eq!(e.location, Some((13, 1)), "{e}");
        assert!(
            e.message
                .contains("face 0: vertex_indices[1] \"x\" is not a number"),
            "{e}"
        );
        let e = err(format!("{header}0 0 0\n1 1. 0\n0 1 0\n3 0 1 2\n").as_bytes());
        assert!(
            e.message
                .contains("y \"1.\" is not a number as PLY writes one"),
            "{e}"
        );
        let e = err(format!("{header}0 0 0\n1 1\n0 1 0\n3 0 1 2\n").as_bytes());
        assert!(
            e.message.contains("vertex 1: the line ends before z"),
            "{e}"
        );
        for enc in [Enc::Le, Enc::Be] {
            let mut vertices = pyramid_vertices();
            vertices[3][2] = f64::NAN;
            let bytes = ply(
                &Spec {
                    props: &PYRAMID_PROPS,
                    vertices: &vertices,
                    list: ("uchar", "int", "vertex_indices"),
                    faces: &pyramid_faces(),
                },
                enc,
            );
            let e = err(&bytes);
            let body = bytes
                .windows(11)
                .position(|w| w == b"end_header\n")
                .unwrap()
                + 11;
            // 8 floats and 3 bytes a vertex.
            assert_eq!(e.byte, Some((body + 3 * 35) as u64), "{e}");
            assert!(
                e.message
                    .contains("vertex 3 has a position that is not finite"),
                "{e}"
            );
        }
    }

    #[test]
    fn the_real_draco_spheres_agree_in_every_encoding() {
        let files = [
            "ply/test_pos_color_ascii.ply",
            "ply/test_pos_color.ply",
            "ply/test_pos_color_big_endian.ply",
            "derived/test_pos_color_ascii.trimesh_binary_le.ply",
        ];
        let meshes: Vec<Mesh> = files
            .iter()
            .map(|f| {
                let bytes = std::fs::read(format!("{REAL}/{f}")).unwrap();
                load_both(&bytes).unwrap_or_else(|e| panic!("{f}: {e}"))
            })
            .collect();
        for (m, f) in meshes.iter().zip(files) {
            assert_eq!(m.positions().len(), 114, "{f}");
            assert_eq!(m.triangles().len(), 224, "{f}");
            assert_eq!(m.colors().len(), 114, "{f}");
            assert!(!m.has_normals() && m.uvs().is_empty(), "{f}");
            // The colours are bytes over 255: 20 distinct ones.
            let mut distinct: Vec<[u32; 3]> = m
                .colors()
                .iter()
                .map(|c| (*c * 255.0).round().as_uvec3().to_array())
                .collect();
            distinct.sort();
            distinct.dedup();
            assert_eq!(distinct.len(), 20, "{f}");
            // draco's two binary files hold the same f32 bits, and trimesh's re-encoding of
            // the ASCII file the ASCII file's values; the ASCII file writes 6 significant
            // digits, so the two pairs agree to within rounding of the sixth.
            let twin = if f.contains("ascii") {
                &meshes[0]
            } else {
                &meshes[1]
            };
            assert_eq!(m.positions(), twin.positions(), "{f}");
            for (a, b) in m.positions().iter().zip(meshes[1].positions()) {
                assert!((*a - *b).abs().max_element() <= 1e-6, "{f}: {a} vs {b}");
            }
            assert_eq!(m.colors(), meshes[1].colors(), "{f}");
            assert_eq!(m.triangles(), meshes[1].triangles(), "{f}");
        }
    }

    #[test]
    fn suzanne_has_quads_normals_and_uvs() {
        let bytes = std::fs::read(format!("{REAL}/ply/suzanne.ply")).unwrap();
        let m = load_both(&bytes).unwrap();
        assert_eq!(m.positions().len(), 1966);
        assert_eq!(m.triangles().len(), 968);
        assert_eq!(m.normals().len(), 1966);
        assert_eq!(m.uvs().len(), 1966);
        assert!(m.normals().iter().all(|n| (n.length() - 1.0).abs() < 1e-3));
        assert!(
            m.uvs()
                .iter()
                .all(|t| (0.0..=1.0).contains(&t.x) && (0.0..=1.0).contains(&t.y))
        );
        let (lo, hi) = m.bounds().unwrap();
        assert!(lo.x < -1.3 && hi.x > 1.3, "{lo} {hi}");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]

        #[test]
        fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
            let _ = read_with(Path::new("r.ply"), &bytes, true);
            let _ = read_with(Path::new("r.ply"), &bytes, false);
        }

        #[test]
        fn random_bodies_never_panic(
            enc in 0..3usize,
            body in proptest::collection::vec(any::<u8>(), 0..400),
            cut in 0..1000usize,
        ) {
            let enc = [Enc::Ascii, Enc::Le, Enc::Be][enc];
            let file = pyramid(enc);
            let head = file.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
            let mut bytes = file[..head].to_vec();
            bytes.extend_from_slice(&body);
            let _ = read_with(Path::new("r.ply"), &bytes, true);
            let _ = read_with(Path::new("r.ply"), &bytes, false);
            // And the real file cut anywhere, or with one byte changed.
            let cut = cut % file.len();
            let _ = load_both(&file[..cut]);
            let mut changed = file.clone();
            changed[cut] ^= body.first().copied().unwrap_or(1) | 1;
            let _ = read_with(Path::new("r.ply"), &changed, true);
            let _ = read_with(Path::new("r.ply"), &changed, false);
        }
    }
}
