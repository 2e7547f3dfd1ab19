//! Mesh files: Wavefront OBJ (with its MTL materials), PLY, STL, glTF 2.0 and GLB, read into
//! a [`MeshFile`]: the core's [`Mesh`] (positions, optional normals, vertex colours and texture
//! coordinates) with one material id per triangle and the file's own materials, mapped onto
//! the lecture's equation as `docs/SCENE-FORMAT.md` ("Mesh files and what they carry") says.
//!
//! Every reader takes the file's bytes and a [`Files`] to open the files it names (an OBJ's
//! `.mtl`, a glTF's buffers and images), so that the same code reads from disk, from memory
//! (the browser page, the service) and from a fuzzer; [`load_file`] streams STL and OBJ files
//! from disk through the same readers instead, so that their bytes are not held beside the
//! mesh they make. Bad bytes are an error naming the file and the line (text formats) or byte
//! offset (binary ones); a reader never trusts a count in a header further than the bytes
//! that follow it can hold.

mod gltf;
mod obj;
mod ply;
mod stl;

pub use obj::{load_obj, parse_obj};

use crate::error::{ErrorKind, LoadError};
use litpipe::Mesh;
use litpipe::scene::{Material, Object, Transform};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The formats litpipe reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Wavefront OBJ, with the `.mtl` files its `mtllib` lines name.
    Obj,
    /// PLY: ASCII, binary little- or big-endian.
    Ply,
    /// STL: ASCII or binary (decided by the size, not by the word `solid`).
    Stl,
    /// glTF 2.0 JSON, with buffers and images as data URIs or files.
    Gltf,
    /// glTF 2.0 binary container.
    Glb,
}

impl Format {
    /// Every format, in the order the docs list them.
    pub const ALL: [Format; 5] = [
        Format::Obj,
        Format::Ply,
        Format::Stl,
        Format::Gltf,
        Format::Glb,
    ];

    /// The format of a file extension or a name (`"glb"`, `".PLY"`, case-insensitive).
    pub fn from_name(name: &str) -> Option<Format> {
        let name = name.trim_start_matches('.').to_ascii_lowercase();
        Format::ALL.into_iter().find(|f| f.extension() == name)
    }

    /// The format of `path`, by its extension.
    pub fn of_path(path: &Path) -> Option<Format> {
        Format::from_name(&path.extension()?.to_string_lossy())
    }

    /// The extension, lower case and without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Obj => "obj",
            Format::Ply => "ply",
            Format::Stl => "stl",
            Format::Gltf => "gltf",
            Format::Glb => "glb",
        }
    }
}

/// Whether `path` names a mesh file litpipe reads (by its extension).
pub fn is_mesh_file(path: &Path) -> bool {
    Format::of_path(path).is_some()
}

/// A mesh file, read: one mesh with one material id per triangle, and the file's materials.
#[derive(Debug, Clone)]
pub struct MeshFile {
    /// Every triangle of the file, in the file's frame (a glTF's node transforms applied).
    pub mesh: Mesh,
    /// For each triangle, an index into `materials`; empty when every triangle uses
    /// material 0. An index past the end of `materials` takes the default material.
    pub material_ids: Vec<u32>,
    /// The file's own materials (MTL, glTF), mapped onto the equation; empty when the file
    /// has none (PLY, STL, an OBJ without `usemtl`).
    pub materials: Vec<FileMaterial>,
    /// What was read but could not be used, such as a missing `.mtl` file: one line each,
    /// for the caller to print.
    pub warnings: Vec<String>,
}

/// One of a file's materials.
#[derive(Debug, Clone, PartialEq)]
pub struct FileMaterial {
    /// The name the file gives it (may be empty).
    pub name: String,
    /// Its values in the lecture's equation.
    pub material: Material,
    /// Its base-colour texture (`map_Kd`, `baseColorTexture`), kept for the textures issue:
    /// read, not yet applied.
    pub texture: Option<TextureRef>,
}

/// Where a texture image is.
#[derive(Debug, Clone, PartialEq)]
pub enum TextureRef {
    /// A file, as the mesh file names it, resolved against the mesh file's folder.
    File(PathBuf),
    /// Bytes inside the mesh file (a data URI, a GLB buffer view), with their MIME type when
    /// the file gives one.
    Bytes {
        /// The encoded image.
        data: Vec<u8>,
        /// `image/png`, `image/jpeg`, ...
        mime: Option<String>,
    },
}

/// Opens the files a mesh file names.
pub trait Files {
    /// The bytes of `name` (as the mesh file spells it, relative to the mesh file).
    fn read(&self, name: &str) -> std::io::Result<Vec<u8>>;
    /// The path under which `name` is reported in messages and kept in [`TextureRef::File`].
    fn path(&self, name: &str) -> PathBuf;
    /// Most vertices, and triangles, that a reader whose file can multiply its own bytes (a
    /// glTF's nodes and primitives drawing the same accessors) may make, checked before it
    /// allocates them: a caller bounding memory (the service) lowers it.
    fn max_elements(&self) -> usize {
        usize::MAX
    }
}

/// The files in a folder: a mesh file's neighbours on disk.
pub struct Dir(pub PathBuf);

impl Files for Dir {
    fn read(&self, name: &str) -> std::io::Result<Vec<u8>> {
        std::fs::read(self.path(name))
    }
    fn path(&self, name: &str) -> PathBuf {
        // Exporters on Windows write `.\textures\wood.jpg`.
        let name = if std::path::MAIN_SEPARATOR == '/' {
            name.replace('\\', "/")
        } else {
            name.to_string()
        };
        self.0.join(name)
    }
}

/// No files at all: every name is missing (a mesh file given as bytes alone).
pub struct NoFiles;

impl Files for NoFiles {
    fn read(&self, _name: &str) -> std::io::Result<Vec<u8>> {
        Err(std::io::Error::new(
            std::io::ErrorKind::NotFound,
            "no such file",
        ))
    }
    fn path(&self, name: &str) -> PathBuf {
        PathBuf::from(name)
    }
}

/// Reads the mesh file at `path`, by its extension, with the files it names beside it.
///
/// STL and OBJ files are read as they stream from disk, so that the bytes of the file are not
/// held beside the mesh they make; the other formats are read whole first.
pub fn load_file(path: &Path) -> Result<MeshFile, LoadError> {
    let format = Format::of_path(path).ok_or_else(|| unsupported(path))?;
    let io = |e: std::io::Error| LoadError::io(path, &e);
    let dir = path.parent().map_or_else(PathBuf::new, Path::to_path_buf);
    match format {
        Format::Stl => {
            let file = std::fs::File::open(path).map_err(io)?;
            let len = file.metadata().map_err(io)?.len();
            stl::read_from(path, file, len)
        }
        Format::Obj => obj::read_file(path, &Dir(dir)),
        _ => {
            let bytes = std::fs::read(path).map_err(io)?;
            read(format, path, &bytes, &Dir(dir))
        }
    }
}

/// Reads the mesh of the file at `path` (every triangle, without its materials).
pub fn load(path: &Path) -> Result<Mesh, LoadError> {
    load_file(path).map(|f| f.mesh)
}

/// Reads `bytes` as a mesh file of `format`; `path` names it in messages and `files` opens
/// the files it names.
pub fn read(
    format: Format,
    path: &Path,
    bytes: &[u8],
    files: &dyn Files,
) -> Result<MeshFile, LoadError> {
    match format {
        Format::Obj => obj::read(path, bytes, files),
        Format::Ply => ply::read(path, bytes),
        Format::Stl => stl::read(path, bytes),
        Format::Gltf | Format::Glb => gltf::read(path, bytes, files),
    }
}

pub(crate) fn unsupported(path: &Path) -> LoadError {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    let known = Format::ALL
        .map(|f| format!(".{}", f.extension()))
        .join(", ");
    let found = if ext.is_empty() {
        "a mesh file without an extension".to_string()
    } else {
        format!(
            "unsupported mesh format \"{}\"",
            crate::error::escaped(&ext)
        )
    };
    LoadError::new(
        path,
        ErrorKind::Invalid,
        format!("{found}; litpipe reads {known} files"),
    )
}

impl MeshFile {
    /// A file of one mesh without materials.
    pub fn from_mesh(mesh: Mesh) -> MeshFile {
        MeshFile {
            mesh,
            material_ids: Vec::new(),
            materials: Vec::new(),
            warnings: Vec::new(),
        }
    }

    /// The material of material id `id`: the file's, or `default` where it has none.
    pub fn material(&self, id: u32, default: &Material) -> Material {
        self.materials
            .get(id as usize)
            .map_or(*default, |m| m.material)
    }

    /// The objects that draw `mesh` (this file's mesh, or one made from it, such as with other
    /// normals, that has the same triangles in the same order) with `transform`: one object per
    /// material the triangles use, each with its own triangles, in order of first use, or a
    /// single object when `material` overrides the file's materials or there is only one.
    /// Triangles whose material the file does not define take `default`.
    pub fn objects(
        &self,
        mesh: Arc<Mesh>,
        transform: Transform,
        material: Option<Material>,
        default: Material,
    ) -> Vec<Object> {
        let single = |material| {
            vec![Object {
                mesh: mesh.clone(),
                material,
                transform,
            }]
        };
        if let Some(m) = material {
            return single(m);
        }
        let ids = &self.material_ids;
        let first = ids.first().copied().unwrap_or(0);
        if ids.len() != mesh.triangles().len() || ids.iter().all(|&i| i == first) {
            return single(self.material(first, &default));
        }
        // The triangles of each material, in order of the material's first use.
        let mut order: Vec<u32> = Vec::new();
        let mut groups: Vec<Vec<usize>> = Vec::new();
        for (t, &id) in ids.iter().enumerate() {
            let g = match order.iter().position(|&o| o == id) {
                Some(g) => g,
                None => {
                    order.push(id);
                    groups.push(Vec::new());
                    order.len() - 1
                }
            };
            groups[g].push(t);
        }
        order
            .iter()
            .zip(groups)
            .map(|(&id, tris)| Object {
                mesh: Arc::new(mesh.submesh(tris)),
                material: self.material(id, &default),
                transform,
            })
            .collect()
    }
}

/// One material id per triangle as a reader collects them: a single number while every
/// triangle so far has the same id (most files), so that no array is made for them then.
#[derive(Debug, Default)]
pub(crate) struct MaterialIds {
    /// Every triangle's id, or empty while they are all `first`.
    ids: Vec<u32>,
    first: Option<u32>,
    len: usize,
}

impl MaterialIds {
    /// Gives triangles `self.len()..len` material `id`.
    pub(crate) fn resize(&mut self, len: usize, id: u32) {
        if len <= self.len {
            return;
        }
        if self.ids.is_empty() {
            match *self.first.get_or_insert(id) {
                f if f == id => {}
                f => self.ids = vec![f; self.len],
            }
        }
        if !self.ids.is_empty() {
            self.ids.resize(len, id);
        }
        self.len = len;
    }

    /// The id every triangle has, if they all have the same (and there is one).
    pub(crate) fn uniform(&self) -> Option<u32> {
        self.first.filter(|_| self.ids.is_empty())
    }

    /// Every triangle's id.
    pub(crate) fn into_vec(self) -> Vec<u32> {
        match self.uniform() {
            Some(id) => vec![id; self.len],
            None => self.ids,
        }
    }
}

/// `LoadError` for a [`litpipe::MeshError`] found after reading (no position known).
pub(crate) fn mesh_error(path: &Path, e: litpipe::MeshError) -> LoadError {
    LoadError::new(path, ErrorKind::Invalid, e.to_string())
}
