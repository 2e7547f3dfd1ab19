//! The OBJ reader for the files most OBJ files are: one pass over the lines as they stream in,
//! building the mesh's arrays as it goes, with the result [`super::read_general`] (tobj, then
//! the merge) gives, in a fraction of the memory. tobj keeps every face as an enum of up to four
//! `(v, vt, vn)` triples of `usize` (104 bytes a triangle) and a hash map of every distinct
//! triple before it makes its arrays, which the merge then copies: ten times the mesh's own
//! arrays at the peak, and the file's bytes beside them.
//!
//! What is taken: `v` lines of 3 numbers (every one) or 6 (every one, a colour), `vt` lines of
//! 2 or 3 numbers, `vn` lines of 3, all finite; `f` lines of 3 or more corners `v`, `v/vt`,
//! `v//vn` or `v/vt/vn` whose indices refer to elements defined before the line; `o`, `g`,
//! `usemtl` with a name, `mtllib`, comment lines, and every line tobj ignores. Anything else,
//! such as a line that is not UTF-8, a `#` after a statement, an `l` line, `v x y z w`, or any
//! error, makes [`read`] return `None` having kept nothing, and the caller reads the file the
//! general way, which gives the same mesh where this path would have, and the error with its
//! line where there is one.
//!
//! The same as tobj's single-index export: within a model (a run of faces between `o`/`g`
//! lines and material changes), each distinct `(v, vt, vn)` triple is one vertex, numbered in
//! order of first use, with a position, a colour where the `v` lines have them, a texture
//! coordinate where the corner names one and a normal where it names one; polygons are fans
//! from their first corner. As in the merge, normals and texture coordinates are kept only
//! when every vertex has one.

use super::{load_library, mtl_material};
use crate::error::LoadError;
use crate::mesh_file::{FileMaterial, Files, MaterialIds, MeshFile};
use litpipe::Mesh;
use litpipe::glam::{Vec2, Vec3};
use std::cell::RefCell;
use std::collections::HashMap;
use std::io::BufRead;
use std::path::Path;

/// No such element (a corner without a texture coordinate or normal), as tobj's
/// `MISSING_INDEX`.
const MISSING: u32 = u32::MAX;

/// Reads an OBJ file from `source`, with the material libraries `files` opens; `None` when
/// the file has something this path does not take (an I/O error is an error).
pub(super) fn read(
    path: &Path,
    mut source: impl BufRead,
    files: &dyn Files,
) -> Result<Option<MeshFile>, LoadError> {
    let mut state = State::default();
    let problems = RefCell::new(Vec::new());
    let mut buf = Vec::new();
    loop {
        buf.clear();
        let n = source
            .read_until(b'\n', &mut buf)
            .map_err(|e| LoadError::io(path, &e))?;
        if n == 0 {
            break;
        }
        // As `BufRead::lines`, which tobj reads by: without the `\n` or `\r\n`.
        let mut line = &buf[..];
        if let Some(l) = line.strip_suffix(b"\n") {
            line = l.strip_suffix(b"\r").unwrap_or(l);
        }
        let Ok(line) = std::str::from_utf8(line) else {
            return Ok(None);
        };
        if state.line(line, &mut |lib| load_library(path, lib, files, &problems)) != Some(()) {
            return Ok(None);
        }
    }
    Ok(state
        .finish(files)
        .map(|(mesh, material_ids, materials)| MeshFile {
            mesh,
            material_ids,
            materials,
            warnings: problems.into_inner(),
        }))
}

/// What has been read so far.
#[derive(Default)]
struct State {
    /// The file's `v`, `vt` and `vn` elements, and the `v` lines' colours.
    pos: Vec<Vec3>,
    colour: Vec<Vec3>,
    texcoord: Vec<Vec2>,
    normal: Vec<Vec3>,
    /// Whether the `v` lines have colours, once the first has said.
    coloured: Option<bool>,

    /// The mesh's arrays: per vertex and per triangle.
    positions: Vec<Vec3>,
    colors: Vec<Vec3>,
    normals: Vec<Vec3>,
    uvs: Vec<Vec2>,
    /// Whether every vertex so far has had a normal, and a texture coordinate.
    no_normals: bool,
    no_uvs: bool,
    triangles: Vec<[u32; 3]>,
    material_ids: MaterialIds,

    /// The first vertex and first triangle of the current model.
    model_vertex: u32,
    model_triangle: usize,
    /// The material of the current model, an index into `materials`.
    material: Option<usize>,
    /// Per `v` element, the last vertex made from it (a vertex of the current model if it is
    /// at least `model_vertex`), or `MISSING`.
    slot: Vec<u32>,
    /// Per `v` element, the `vt` and `vn` of the vertex in `slot`; empty until a corner names
    /// either.
    slot_key: Vec<[u32; 2]>,
    /// The vertices of the triples whose `v` element's slot holds another vertex.
    others: HashMap<[u32; 3], u32>,
    /// The corners of the face being read.
    corners: Vec<[u32; 3]>,

    /// The materials, as tobj merges the libraries.
    materials: Vec<tobj::Material>,
    material_map: HashMap<String, usize>,
}

impl State {
    /// Takes one line (`None` when this path does not take it).
    fn line(
        &mut self,
        line: &str,
        load: &mut dyn FnMut(&Path) -> tobj::MTLLoadResult,
    ) -> Option<()> {
        let mut words = line.split_whitespace();
        let Some(first) = words.next() else {
            return Some(());
        };
        if first.starts_with('#') {
            return Some(());
        }
        if line.contains('#') {
            // tobj and the index check read such lines differently.
            return None;
        }
        match first {
            "v" => {
                let mut x = [0.0f32; 6];
                let mut n = 0;
                for w in words {
                    *x.get_mut(n)? = finite(w)?;
                    n += 1;
                }
                let coloured = match n {
                    3 => false,
                    6 => true,
                    _ => return None,
                };
                if *self.coloured.get_or_insert(coloured) != coloured {
                    return None;
                }
                self.pos.push(Vec3::new(x[0], x[1], x[2]));
                if coloured {
                    self.colour.push(Vec3::new(x[3], x[4], x[5]));
                }
            }
            "vt" => {
                let mut x = [0.0f32; 3];
                let mut n = 0;
                for w in words {
                    *x.get_mut(n)? = finite(w)?;
                    n += 1;
                }
                if n < 2 {
                    return None;
                }
                self.texcoord.push(Vec2::new(x[0], x[1]));
            }
            "vn" => {
                let mut x = [0.0f32; 3];
                let mut n = 0;
                for w in words {
                    *x.get_mut(n)? = finite(w)?;
                    n += 1;
                }
                if n < 3 {
                    return None;
                }
                self.normal.push(Vec3::from_array(x));
            }
            "f" => self.face(words)?,
            "l" => return None,
            "o" | "g" => self.end_model(),
            "mtllib" => {
                // As tobj: the rest of the line after its first space, trimmed.
                let lib = line.split_once(' ').unwrap_or_default().1.trim();
                self.merge(load(Path::new(lib)));
            }
            "usemtl" => {
                let name = line.split_once(' ').unwrap_or_default().1.trim();
                if name.is_empty() {
                    return None;
                }
                let material = self.material_map.get(name).copied();
                if material != self.material {
                    self.end_model();
                }
                self.material = material;
            }
            _ => {}
        }
        Some(())
    }

    /// Ends the current model if it has faces: the next one numbers its vertices afresh.
    fn end_model(&mut self) {
        if self.triangles.len() > self.model_triangle {
            self.model_vertex = self.positions.len() as u32;
            self.model_triangle = self.triangles.len();
        }
    }

    /// tobj's merge of a material library into the materials read so far.
    fn merge(&mut self, library: tobj::MTLLoadResult) {
        if let Ok((mut materials, map)) = library {
            let offset = self.materials.len();
            self.materials.append(&mut materials);
            for (name, i) in map {
                self.material_map.insert(name, i + offset);
            }
        }
    }

    /// An `f` line's corners, after the `f`.
    fn face<'a>(&mut self, words: impl Iterator<Item = &'a str>) -> Option<()> {
        let mut corners = std::mem::take(&mut self.corners);
        corners.clear();
        let counts = [self.pos.len(), self.texcoord.len(), self.normal.len()];
        for word in words {
            let mut corner = [MISSING; 3];
            for (slot, part) in word.split('/').enumerate() {
                if part.is_empty() {
                    continue;
                }
                let count = *counts.get(slot)?;
                // Parsed as both the index check (`i64`) and tobj (`isize`) do.
                let index: i64 = part.parse().ok()?;
                let at = if index > 0 && index as u64 <= count as u64 {
                    index - 1
                } else if index < 0 && index.unsigned_abs() <= count as u64 {
                    count as i64 + index
                } else {
                    return None;
                };
                corner[slot] = u32::try_from(at).ok().filter(|&i| i != MISSING)?;
            }
            if corner[0] == MISSING {
                return None;
            }
            corners.push(corner);
        }
        if corners.len() < 3 {
            return None;
        }
        let mut vertices = [0u32; 3];
        for i in 0..corners.len() {
            let v = self.vertex(corners[i])?;
            match i {
                0 | 1 => vertices[i] = v,
                _ => {
                    vertices[2] = v;
                    self.triangles.push(vertices);
                    vertices[1] = v;
                }
            }
        }
        let id = self.material.map_or(u32::MAX, |m| m as u32);
        self.material_ids.resize(self.triangles.len(), id);
        self.corners = corners;
        Some(())
    }

    /// The vertex of the current model for corner `[v, vt, vn]`, made if new.
    fn vertex(&mut self, corner: [u32; 3]) -> Option<u32> {
        let [v, vt, vn] = corner;
        let v = v as usize;
        if v >= self.slot.len() {
            self.slot.resize(self.pos.len(), MISSING);
            if !self.slot_key.is_empty() {
                self.slot_key.resize(self.pos.len(), [MISSING; 2]);
            }
        }
        if (vt, vn) != (MISSING, MISSING) && self.slot_key.is_empty() {
            // Every vertex so far was made from a corner without either.
            self.slot_key = vec![[MISSING; 2]; self.slot.len()];
        }
        let key = |s: &Self| s.slot_key.get(v).copied().unwrap_or([MISSING; 2]);
        let slot = self.slot[v];
        let in_model = slot != MISSING && slot >= self.model_vertex;
        if in_model && key(self) == [vt, vn] {
            return Some(slot);
        }
        if in_model
            && let Some(&other) = self.others.get(&corner)
            && other >= self.model_vertex
        {
            return Some(other);
        }
        let new = u32::try_from(self.positions.len())
            .ok()
            .filter(|&n| n < MISSING - 1)?;
        self.positions.push(self.pos[v]);
        if self.coloured == Some(true) {
            self.colors.push(self.colour[v]);
        }
        match self.texcoord.get(vt as usize) {
            Some(uv) if !self.no_uvs => self.uvs.push(*uv),
            Some(_) => {}
            None => self.no_uvs = true,
        }
        match self.normal.get(vn as usize) {
            Some(n) if !self.no_normals => self.normals.push(*n),
            Some(_) => {}
            None => self.no_normals = true,
        }
        if in_model {
            self.others.insert(corner, new);
        } else {
            self.slot[v] = new;
            if let Some(k) = self.slot_key.get_mut(v) {
                *k = [vt, vn];
            }
        }
        Some(new)
    }

    /// The mesh, its material ids and materials, as the merge makes them.
    fn finish(mut self, files: &dyn Files) -> Option<(Mesh, Vec<u32>, Vec<FileMaterial>)> {
        if self.triangles.is_empty() {
            return None;
        }
        // Free the file's elements before the mesh is checked.
        drop((
            std::mem::take(&mut self.pos),
            std::mem::take(&mut self.colour),
            std::mem::take(&mut self.texcoord),
            std::mem::take(&mut self.normal),
            std::mem::take(&mut self.slot),
            std::mem::take(&mut self.slot_key),
            std::mem::take(&mut self.others),
        ));
        if self.no_normals {
            self.normals = Vec::new();
        }
        if self.no_uvs {
            self.uvs = Vec::new();
        }
        let mesh = Mesh::with_normals(self.positions, self.normals, self.triangles)
            .and_then(|m| m.with_colors(self.colors))
            .and_then(|m| m.with_uvs(self.uvs))
            .ok()?;
        let material_ids = match self.material_ids.uniform() {
            Some(u32::MAX) => Vec::new(),
            _ => self.material_ids.into_vec(),
        };
        let materials = self
            .materials
            .iter()
            .map(|m| mtl_material(m, files))
            .collect();
        Some((mesh, material_ids, materials))
    }
}

/// `word` as a finite `f32`, parsed as tobj parses it.
fn finite(word: &str) -> Option<f32> {
    word.parse::<f32>().ok().filter(|x| x.is_finite())
}
