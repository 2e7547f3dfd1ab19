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

mod binary;
mod header;
#[cfg(test)]
mod tests;
mod via_ply_rs;

use super::{MeshFile, mesh_error};
use crate::error::{ErrorKind, LoadError};
use binary::*;
use header::*;
use litpipe::Mesh;
use litpipe::glam::{Vec2, Vec3};
use ply_rs_bw::ply::{Encoding, Header, PropertyType, ScalarType};
use std::path::Path;
use via_ply_rs::*;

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
