//! `litpipe.Mesh`: a triangle mesh from numpy arrays, a file, trimesh, meshio or a built-in
//! primitive. Immutable; it remembers where it came from so that `Scene.to_toml` can write a
//! primitive as a primitive and a file as its path, and the material colour its source gave
//! (a trimesh's material) for the objects that use it.

use crate::convert::{self, type_name};
use crate::errors;
use crate::file_materials::{self, FileMaterials};
use litpipe::Mesh;
use litpipe::glam::{Vec2, Vec3};
use litpipe::normals;
use litpipe::primitives::Primitive;
use litpipe::scene::Material;
use numpy::{PyArray1, PyArray2, PyArrayDescrMethods, PyArrayMethods, PyUntypedArray};
use numpy::{PyUntypedArrayMethods, ndarray::ArrayView2};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyInt, PyList, PyString, PyTuple};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// A primitive parameter as it was given, to be written back with its type.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Param {
    Int(i64),
    Float(f64),
    Bool(bool),
}

impl Param {
    /// The value as [`Primitive::set`] takes it.
    pub fn as_f64(self) -> f64 {
        match self {
            Param::Int(i) => i as f64,
            Param::Float(f) => f,
            Param::Bool(b) => f64::from(u8::from(b)),
        }
    }
}

/// Sorts primitive parameters into the primitive's declaration order, so that a scene written
/// by `to_toml` does not depend on the order they were given in.
pub fn canonical_order(primitive: &Primitive, params: &mut [(String, Param)]) {
    let names = primitive.parameter_names();
    params.sort_by_key(|(k, _)| names.iter().position(|n| n == k).unwrap_or(usize::MAX));
}

/// Three floats, as getters return points and colours.
type Tuple3 = (f64, f64, f64);

/// Where a mesh came from.
#[derive(Debug, Clone)]
pub enum Source {
    /// A built-in primitive with the parameters that were set, in order.
    Primitive {
        primitive: Primitive,
        params: Vec<(String, Param)>,
    },
    /// A mesh file (absolute path).
    File(PathBuf),
    /// Arrays (numpy, trimesh, meshio, computed normals).
    Arrays,
}

/// A triangle mesh: vertex positions, optional unit vertex normals, linear RGB vertex
/// colours and texture coordinates, and counter-clockwise index triples.
///
/// ``Mesh(vertices, faces, normals=None, colors=None, uvs=None)`` (the same as
/// ``Mesh.from_arrays``), or ``Mesh.from_file``, ``Mesh.from_trimesh``, ``Mesh.from_meshio``,
/// ``Mesh.primitive``. A mesh is immutable: ``vertices``, ``faces``, ``normals``, ``colors``
/// and ``uvs`` return read-only numpy copies.
#[pyclass(name = "Mesh", module = "litpipe", frozen)]
pub struct PyMesh {
    pub source: Source,
    /// The generated or loaded mesh and its file's materials; a primitive or file mesh that
    /// came from a scene file is generated or read again only when asked for.
    loaded: Mutex<Loaded>,
    /// The material its source gave it (a trimesh's uniform material or face colour), which
    /// an object using the mesh takes when it is given none.
    pub material: Option<Material>,
}

/// What of a mesh is known yet.
struct Loaded {
    mesh: Option<Arc<Mesh>>,
    /// The file's materials: `None` until a file mesh is read, `Some(None)` for a file
    /// without materials and every other mesh.
    materials: Option<Option<Arc<FileMaterials>>>,
}

impl PyMesh {
    pub fn new(source: Source, mesh: Option<Arc<Mesh>>) -> Self {
        let materials = match source {
            Source::File(_) => None,
            _ => Some(None),
        };
        PyMesh {
            source,
            loaded: Mutex::new(Loaded { mesh, materials }),
            material: None,
        }
    }

    /// A mesh read, with its file's materials.
    pub fn loaded(source: Source, mesh: Arc<Mesh>, materials: Option<Arc<FileMaterials>>) -> Self {
        PyMesh {
            source,
            loaded: Mutex::new(Loaded {
                mesh: Some(mesh),
                materials: Some(materials),
            }),
            material: None,
        }
    }

    /// The mesh a primitive stands for.
    pub fn from_primitive(primitive: Primitive, params: Vec<(String, Param)>) -> Self {
        PyMesh::new(Source::Primitive { primitive, params }, None)
    }

    /// The mesh file at `path` with its materials (loaded now, so that errors surface here);
    /// what the file warns of becomes a Python warning.
    pub fn load_file(py: Python<'_>, path: &Path) -> PyResult<Self> {
        file_materials::read_mesh_file(py, path)
    }

    /// The core mesh, generating or reading it on first use.
    pub fn core(&self) -> PyResult<Arc<Mesh>> {
        let mut guard = self.loaded.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(m) = guard.mesh.as_ref() {
            return Ok(m.clone());
        }
        let mesh = match &self.source {
            Source::Primitive { primitive, .. } => primitive.mesh(),
            Source::File(path) => {
                let file = litpipe_io::mesh_file::load_file(path).map_err(errors::load)?;
                let (mesh, materials) = FileMaterials::split(file);
                guard.materials.get_or_insert(materials);
                mesh
            }
            Source::Arrays => Mesh::default(),
        };
        let mesh = Arc::new(mesh);
        guard.mesh = Some(mesh.clone());
        Ok(mesh)
    }

    /// The mesh file's materials, reading the file on first use; None for a file without
    /// materials and every other mesh.
    pub fn file_materials(&self) -> PyResult<Option<Arc<FileMaterials>>> {
        {
            let guard = self.loaded.lock().unwrap_or_else(|e| e.into_inner());
            if let Some(m) = &guard.materials {
                return Ok(m.clone());
            }
        }
        self.core()?;
        let guard = self.loaded.lock().unwrap_or_else(|e| e.into_inner());
        Ok(guard.materials.clone().flatten())
    }

    /// Gives a file mesh not read yet the materials the scene loader read from its file.
    pub fn seed_file_materials(&self, materials: Option<Arc<FileMaterials>>) {
        let mut guard = self.loaded.lock().unwrap_or_else(|e| e.into_inner());
        guard.materials.get_or_insert(materials);
    }

    /// The normals the scene loader gives this mesh when an object names no `normals`:
    /// "average" for primitives, "file" (the mesh's own, else "average") otherwise.
    pub fn default_normals(&self) -> litpipe::NormalMode {
        match self.source {
            Source::Primitive { .. } => litpipe::NormalMode::Average,
            _ => litpipe::NormalMode::File,
        }
    }

    /// A primitive by name with parameters from a Python dict.
    pub fn primitive_from_kwargs(name: &str, params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut primitive = Primitive::from_name(name).map_err(errors::primitive)?;
        let mut given = Vec::new();
        if let Some(params) = params {
            for (key, value) in params.iter() {
                let key: String = key.extract()?;
                let what = format!("parameter `{key}` of \"{name}\"");
                let is_bool = value.is_instance_of::<PyBool>();
                let v = if is_bool {
                    f64::from(u8::from(value.extract::<bool>()?))
                } else {
                    convert::number(&what, &value)?
                };
                primitive.set(&key, v).map_err(errors::primitive)?;
                let param = if is_bool || key == "caps" {
                    Param::Bool(v != 0.0)
                } else if value.is_instance_of::<PyInt>() || value.hasattr("__index__")? {
                    Param::Int(v as i64)
                } else {
                    Param::Float(v)
                };
                given.push((key, param));
            }
        }
        canonical_order(&primitive, &mut given);
        let mesh = primitive.mesh();
        Ok(PyMesh::new(
            Source::Primitive {
                primitive,
                params: given,
            },
            Some(Arc::new(mesh)),
        ))
    }

    /// A mesh from array-likes (anything `numpy.asarray` takes).
    pub fn from_array_likes(
        vertices: &Bound<'_, PyAny>,
        faces: &Bound<'_, PyAny>,
        normals: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        PyMesh::from_all_arrays(vertices, faces, normals, None, None)
    }

    /// A mesh from array-likes with optional colours (floats, or uint8 over 255) and
    /// texture coordinates.
    pub fn from_all_arrays(
        vertices: &Bound<'_, PyAny>,
        faces: &Bound<'_, PyAny>,
        normals: Option<&Bound<'_, PyAny>>,
        colors: Option<&Bound<'_, PyAny>>,
        uvs: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let positions = float_rows("vertices", vertices)?;
        let triangles = index_rows("faces", faces, positions.len())?;
        let per_vertex = |name: &str, rows: usize| {
            if rows != positions.len() {
                return Err(PyValueError::new_err(format!(
                    "{name} must have one row per vertex: {} vertices but {rows} {name}",
                    positions.len(),
                )));
            }
            Ok(())
        };
        let normals = match given(normals) {
            Some(n) => float_rows("normals", &n)?,
            None => Vec::new(),
        };
        if !normals.is_empty() {
            per_vertex("normals", normals.len())?;
        }
        let colors = match given(colors) {
            Some(c) => {
                let array = as_array("colors", &c)?;
                let bytes = dtype_name(&array) == "uint8";
                let mut rows = float_rows("colors", array.as_any())?;
                if bytes {
                    rows.iter_mut().for_each(|c| *c /= 255.0);
                }
                per_vertex("colors", rows.len())?;
                rows
            }
            None => Vec::new(),
        };
        let uvs = match given(uvs) {
            Some(u) => {
                let rows = float_columns::<2>("uvs", &u)?;
                per_vertex("uvs", rows.len())?;
                rows.into_iter().map(Vec2::from_array).collect()
            }
            None => Vec::new(),
        };
        let mesh = Mesh::with_normals(positions, normals, triangles)
            .and_then(|m| m.with_colors(colors))
            .and_then(|m| m.with_uvs(uvs))
            .map_err(errors::mesh)?;
        Ok(PyMesh::new(Source::Arrays, Some(Arc::new(mesh))))
    }

    /// The same mesh with `material` as the material of objects that name none.
    pub fn with_material(mut self, material: Option<Material>) -> Self {
        self.material = material;
        self
    }

    fn describe(&self) -> String {
        match &self.source {
            Source::Primitive { primitive, params } => {
                let mut s = format!("\"{}\"", primitive.name());
                for (k, v) in params {
                    match v {
                        Param::Int(i) => s += &format!(", {k}={i}"),
                        Param::Float(f) => s += &format!(", {k}={f:?}"),
                        Param::Bool(b) => {
                            s += &format!(", {k}={}", if *b { "True" } else { "False" })
                        }
                    }
                }
                format!("primitive({s})")
            }
            Source::File(p) => format!("file({:?})", p.display().to_string()),
            Source::Arrays => "arrays".to_string(),
        }
    }
}

/// An optional argument that was given and is not None.
fn given<'py>(v: Option<&Bound<'py, PyAny>>) -> Option<Bound<'py, PyAny>> {
    v.filter(|v| !v.is_none()).cloned()
}

/// `numpy.asarray(obj)` as an untyped array.
fn as_array<'py>(name: &str, obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyUntypedArray>> {
    let np = obj.py().import("numpy")?;
    let array = np
        .call_method1("asarray", (obj,))
        .map_err(|e| PyValueError::new_err(format!("{name} cannot be read as an array: {e}")))?;
    array.cast_into::<PyUntypedArray>().map_err(|_| {
        PyTypeError::new_err(format!("{name} must be an array, got {}", type_name(obj)))
    })
}

fn check_shape(name: &str, array: &Bound<'_, PyUntypedArray>, rows: &str) -> PyResult<()> {
    check_columns(name, array, rows, 3)
}

fn check_columns(
    name: &str,
    array: &Bound<'_, PyUntypedArray>,
    rows: &str,
    columns: usize,
) -> PyResult<()> {
    if array.ndim() != 2 || array.shape()[1] != columns {
        return Err(PyValueError::new_err(format!(
            "{name} must have shape ({rows}, {columns}), got {:?}",
            array.shape()
        )));
    }
    Ok(())
}

fn dtype_name(array: &Bound<'_, PyUntypedArray>) -> String {
    array
        .dtype()
        .getattr("name")
        .map_or_else(|_| "?".to_string(), |n| n.to_string())
}

/// An `(N, 3)` array of numbers as `Vec3`s (integers allowed; bools, strings, objects and
/// complex numbers rejected).
fn float_rows(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<Vec3>> {
    Ok(float_columns::<3>(name, obj)?
        .into_iter()
        .map(Vec3::from_array)
        .collect())
}

/// An `(N, C)` array of numbers as rows of `f32`s.
fn float_columns<const C: usize>(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<[f32; C]>> {
    let array = as_array(name, obj)?;
    let kind = array.dtype().kind();
    if !matches!(kind, b'f' | b'i' | b'u') {
        return Err(PyTypeError::new_err(format!(
            "{name} must be an array of floats, got dtype {}",
            dtype_name(&array)
        )));
    }
    check_columns(name, &array, "N", C)?;
    let array = array.call_method1("astype", ("float64",))?;
    let array = array.cast_into::<PyArray2<f64>>()?;
    let readonly = array.readonly();
    let view: ArrayView2<'_, f64> = readonly.as_array();
    Ok(view
        .rows()
        .into_iter()
        .map(|r| std::array::from_fn(|k| r[k] as f32))
        .collect())
}

/// An `(M, 3)` array of integers as `u32` triples, every index in `0..n_vertices`.
fn index_rows(name: &str, obj: &Bound<'_, PyAny>, n_vertices: usize) -> PyResult<Vec<[u32; 3]>> {
    let array = as_array(name, obj)?;
    let kind = array.dtype().kind();
    if !matches!(kind, b'i' | b'u') {
        return Err(PyTypeError::new_err(format!(
            "{name} must be an array of integers, got dtype {}",
            dtype_name(&array)
        )));
    }
    check_shape(name, &array, "M")?;
    let rows: Vec<[i64; 3]> = if kind == b'u' {
        let a = array.call_method1("astype", ("uint64",))?;
        let a = a.cast_into::<PyArray2<u64>>()?;
        let r = a.readonly();
        r.as_array()
            .rows()
            .into_iter()
            .map(|r| [0, 1, 2].map(|k| i64::try_from(r[k]).unwrap_or(i64::MAX)))
            .collect()
    } else {
        let a = array.call_method1("astype", ("int64",))?;
        let a = a.cast_into::<PyArray2<i64>>()?;
        let r = a.readonly();
        r.as_array()
            .rows()
            .into_iter()
            .map(|r| [r[0], r[1], r[2]])
            .collect()
    };
    let mut out = Vec::with_capacity(rows.len());
    for (t, row) in rows.iter().enumerate() {
        let mut tri = [0u32; 3];
        for k in 0..3 {
            let i = row[k];
            if i < 0 {
                return Err(PyValueError::new_err(format!(
                    "triangle {t} refers to vertex {i}; vertex indices must not be negative"
                )));
            }
            if i as u64 >= n_vertices as u64 {
                return Err(PyValueError::new_err(format!(
                    "triangle {t} refers to vertex {i}, but the mesh has {n_vertices} vertices"
                )));
            }
            tri[k] = i as u32;
        }
        out.push(tri);
    }
    Ok(out)
}

fn numpy_rows<'py, T: numpy::Element + Copy>(
    py: Python<'py>,
    flat: Vec<T>,
    rows: usize,
    readonly: bool,
) -> PyResult<Bound<'py, PyAny>> {
    numpy_table(py, flat, rows, 3, readonly)
}

fn numpy_table<'py, T: numpy::Element + Copy>(
    py: Python<'py>,
    flat: Vec<T>,
    rows: usize,
    columns: usize,
    readonly: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let array = PyArray1::from_vec(py, flat).reshape([rows, columns])?;
    if readonly {
        let kwargs = PyDict::new(py);
        kwargs.set_item("write", false)?;
        array.call_method("setflags", (), Some(&kwargs))?;
    }
    Ok(array.into_any())
}

fn vertices_array(py: Python<'_>, m: &Mesh, readonly: bool) -> PyResult<Py<PyAny>> {
    let flat: Vec<f32> = m.positions().iter().flat_map(|p| p.to_array()).collect();
    Ok(numpy_rows(py, flat, m.positions().len(), readonly)?.unbind())
}

fn faces_array(py: Python<'_>, m: &Mesh, readonly: bool) -> PyResult<Py<PyAny>> {
    let flat: Vec<i64> = m
        .triangles()
        .iter()
        .flat_map(|t| t.map(i64::from))
        .collect();
    Ok(numpy_rows(py, flat, m.triangles().len(), readonly)?.unbind())
}

fn normals_array(py: Python<'_>, m: &Mesh, readonly: bool) -> PyResult<Option<Py<PyAny>>> {
    if !m.has_normals() {
        return Ok(None);
    }
    let flat: Vec<f32> = m.normals().iter().flat_map(|n| n.to_array()).collect();
    Ok(Some(
        numpy_rows(py, flat, m.normals().len(), readonly)?.unbind(),
    ))
}

fn colors_array(py: Python<'_>, m: &Mesh, readonly: bool) -> PyResult<Option<Py<PyAny>>> {
    if !m.has_colors() {
        return Ok(None);
    }
    let flat: Vec<f32> = m.colors().iter().flat_map(|c| c.to_array()).collect();
    Ok(Some(
        numpy_rows(py, flat, m.colors().len(), readonly)?.unbind(),
    ))
}

fn uvs_array(py: Python<'_>, m: &Mesh, readonly: bool) -> PyResult<Option<Py<PyAny>>> {
    if m.uvs().is_empty() {
        return Ok(None);
    }
    let flat: Vec<f32> = m.uvs().iter().flat_map(|c| c.to_array()).collect();
    Ok(Some(
        numpy_table(py, flat, m.uvs().len(), 2, readonly)?.unbind(),
    ))
}

#[pymethods]
impl PyMesh {
    /// ``Mesh(vertices, faces, normals=None, colors=None, uvs=None)``: the same as
    /// ``Mesh.from_arrays``.
    #[new]
    #[pyo3(signature = (vertices, faces, normals=None, colors=None, uvs=None))]
    fn py_new(
        vertices: &Bound<'_, PyAny>,
        faces: &Bound<'_, PyAny>,
        normals: Option<&Bound<'_, PyAny>>,
        colors: Option<&Bound<'_, PyAny>>,
        uvs: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        PyMesh::from_all_arrays(vertices, faces, normals, colors, uvs)
    }

    /// Builds a mesh from arrays.
    ///
    /// ``vertices``: ``(N, 3)`` numbers; ``faces``: ``(M, 3)`` integers, 0-based, each
    /// triangle counter-clockwise seen from outside; ``normals``: ``(N, 3)`` numbers or None
    /// (normalised on the way in); ``colors``: ``(N, 3)`` linear RGB, floats (as they are) or
    /// uint8 (divided by 255), or None; ``uvs``: ``(N, 2)`` texture coordinates, ``(0, 0)`` at
    /// the image's bottom-left, or None. Anything ``numpy.asarray`` accepts will do.
    ///
    /// Raises TypeError for a wrong dtype (float faces, string vertices), ValueError for a
    /// wrong shape, NaN or infinity, or an index out of range.
    #[staticmethod]
    #[pyo3(signature = (vertices, faces, normals=None, colors=None, uvs=None))]
    fn from_arrays(
        vertices: &Bound<'_, PyAny>,
        faces: &Bound<'_, PyAny>,
        normals: Option<&Bound<'_, PyAny>>,
        colors: Option<&Bound<'_, PyAny>>,
        uvs: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        PyMesh::from_all_arrays(vertices, faces, normals, colors, uvs)
    }

    /// Reads a mesh file by its extension: ``.obj`` (with its ``.mtl``), ``.ply``, ``.stl``,
    /// ``.gltf`` or ``.glb``, with the vertex colours and texture coordinates it has; raises
    /// FileNotFoundError or ValueError with the file, line (or byte) and column, as the CLI
    /// does.
    ///
    /// The file's own materials (MTL, glTF) come along as ``materials`` and ``material_ids``:
    /// an ``Object`` given the mesh and no material draws each triangle with its file's
    /// material, as a scene file's object without ``material`` does.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        PyMesh::load_file(py, &path)
    }

    /// Converts a ``trimesh.Trimesh`` or a ``trimesh.Scene`` (every mesh of the scene graph
    /// with its node's transform applied, concatenated).
    ///
    /// The mesh takes trimesh's vertex colours (``visual.vertex_colors`` over 255, alpha
    /// dropped) and texture coordinates (``visual.uv``). A uniform colour (a material's
    /// ``main_color``, or the same face colour on every face) becomes the mesh's ``material``,
    /// which objects use when they are given none; differing face colours become vertex
    /// colours, the faces' corners split. With ``vertex_normals=True`` the mesh takes
    /// trimesh's vertex normals along; by default the scene chooses the normals.
    #[staticmethod]
    #[pyo3(signature = (mesh, vertex_normals=false))]
    fn from_trimesh(mesh: &Bound<'_, PyAny>, vertex_normals: bool) -> PyResult<Self> {
        let py = mesh.py();
        let parts = py
            .import("litpipe._trimesh")?
            .call_method1("arrays", (mesh, vertex_normals))?;
        let parts = parts.cast_into::<PyTuple>()?;
        let item = |i: usize| parts.get_item(i);
        let (vertices, faces, normals, colors, uvs) =
            (item(0)?, item(1)?, item(2)?, item(3)?, item(4)?);
        let color = item(5)?;
        let material = if color.is_none() {
            None
        } else {
            Some(Material::from_color(convert::vec3(
                "material.color",
                &color,
            )?))
        };
        Ok(
            PyMesh::from_all_arrays(&vertices, &faces, Some(&normals), Some(&colors), Some(&uvs))?
                .with_material(material),
        )
    }

    /// Converts a ``meshio.Mesh``: its ``triangle`` cells, and its ``quad`` cells split into
    /// two triangles each; other cell types (lines, vertices, volumes) are ignored.
    ///
    /// ``normals`` names a ``point_data`` entry to take as vertex normals (such as
    /// ``"obj:vn"`` or ``"Normals"``); by default none are taken. Vertex colours and texture
    /// coordinates come from ``point_data`` under a PLY file's names, as meshio reads and
    /// writes them: ``red``, ``green``, ``blue`` (or ``r g b``, ``diffuse_red ...``; integers
    /// over their type's largest value, floats as linear RGB) and ``u``, ``v`` (or ``s t``,
    /// ``texture_u texture_v``, ``texture_s texture_t``, or an OBJ's ``obj:vt``).
    #[staticmethod]
    #[pyo3(signature = (mesh, normals=None))]
    fn from_meshio(mesh: &Bound<'_, PyAny>, normals: Option<&str>) -> PyResult<Self> {
        let py = mesh.py();
        if !(mesh.hasattr("points")? && mesh.hasattr("cells")?) {
            return Err(PyTypeError::new_err(format!(
                "from_meshio expects a meshio.Mesh, got {}",
                type_name(mesh)
            )));
        }
        let points = mesh.getattr("points")?;
        let n_points = as_array("points", &points)?
            .shape()
            .first()
            .copied()
            .unwrap_or(0);
        let mut faces: Vec<[i64; 3]> = Vec::new();
        let mut types = Vec::new();
        for block in mesh.getattr("cells")?.try_iter()? {
            let block = block?;
            let (kind, data) = if block.hasattr("type")? && block.hasattr("data")? {
                (block.getattr("type")?, block.getattr("data")?)
            } else {
                let t = block.cast::<PyTuple>().map_err(|_| {
                    PyTypeError::new_err("meshio cells must be CellBlocks or (type, data) pairs")
                })?;
                (t.get_item(0)?, t.get_item(1)?)
            };
            let kind: String = kind.extract()?;
            let corners = match kind.as_str() {
                "triangle" => 3,
                "quad" => 4,
                _ => {
                    types.push(kind);
                    continue;
                }
            };
            let array = as_array(&format!("cells[\"{kind}\"]"), &data)?;
            if !matches!(array.dtype().kind(), b'i' | b'u') {
                return Err(PyTypeError::new_err(format!(
                    "{kind} cells must be integers, got dtype {}",
                    dtype_name(&array)
                )));
            }
            if array.ndim() != 2 || array.shape()[1] != corners {
                return Err(PyValueError::new_err(format!(
                    "{kind} cells must have shape (K, {corners}), got {:?}",
                    array.shape()
                )));
            }
            let a = array.call_method1("astype", ("int64",))?;
            let a = a.cast_into::<PyArray2<i64>>()?;
            let r = a.readonly();
            for row in r.as_array().rows() {
                faces.push([row[0], row[1], row[2]]);
                if corners == 4 {
                    faces.push([row[0], row[2], row[3]]);
                }
            }
        }
        if faces.is_empty() && n_points > 0 {
            let found = if types.is_empty() {
                "no cells".to_string()
            } else {
                format!("only {} cells", types.join(", "))
            };
            return Err(PyValueError::new_err(format!(
                "the meshio mesh has no triangle or quad cells ({found})"
            )));
        }
        let normals = match normals {
            None => None,
            Some(key) => {
                let point_data = mesh.getattr("point_data")?;
                match point_data.get_item(key) {
                    Ok(n) => Some(n),
                    Err(_) => {
                        let keys: Vec<String> = point_data
                            .call_method0("keys")?
                            .try_iter()?
                            .filter_map(|k| k.ok().map(|k| k.to_string()))
                            .collect();
                        return Err(PyValueError::new_err(format!(
                            "the meshio mesh has no point_data \"{key}\"; it has: [{}]",
                            keys.join(", ")
                        )));
                    }
                }
            }
        };
        let faces_array = numpy_rows(
            py,
            faces.iter().flatten().copied().collect::<Vec<i64>>(),
            faces.len(),
            false,
        )?;
        let helpers = py.import("litpipe._meshio")?;
        let point_data = mesh.getattr("point_data")?;
        let colors = helpers.call_method1("point_colors", (&point_data, n_points))?;
        let uvs = helpers.call_method1("point_uvs", (&point_data, n_points))?;
        PyMesh::from_all_arrays(
            &points,
            &faces_array,
            normals.as_ref(),
            Some(&colors),
            Some(&uvs),
        )
    }

    /// A built-in primitive: ``"sphere"``, ``"icosphere"``, ``"cube"``, ``"plane"``,
    /// ``"cylinder"``, ``"cone"``, ``"torus"`` or ``"teapot"``, with its parameters as in scene
    /// files (``radius``, ``segments``, ``rings``, ``subdivisions``, ``size``, ``height``,
    /// ``caps``, ``tube_radius``, ``tube_segments``, ``tessellation``).
    ///
    /// The mesh carries analytic normals; as in scene files, an object using it gets averaged
    /// normals unless it asks for ``normals="file"``.
    #[staticmethod]
    #[pyo3(signature = (name, **params))]
    fn primitive(name: &str, params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        PyMesh::primitive_from_kwargs(name, params)
    }

    /// Vertex positions, ``(N, 3)`` float32, read-only.
    #[getter]
    fn vertices(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let m = self.core()?;
        vertices_array(py, &m, true)
    }

    /// Triangles, ``(M, 3)`` int64 vertex indices, read-only.
    #[getter]
    fn faces(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let m = self.core()?;
        faces_array(py, &m, true)
    }

    /// Unit vertex normals, ``(N, 3)`` float32, read-only; None if the mesh has none.
    #[getter]
    fn normals(&self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
        let m = self.core()?;
        normals_array(py, &m, true)
    }

    /// Linear RGB vertex colours, ``(N, 3)`` float32, read-only; None if the mesh has none.
    #[getter]
    fn colors(&self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
        let m = self.core()?;
        colors_array(py, &m, true)
    }

    /// Texture coordinates, ``(N, 2)`` float32, read-only, ``(0, 0)`` at the image's
    /// bottom-left; None if the mesh has none.
    #[getter]
    fn uvs(&self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
        let m = self.core()?;
        uvs_array(py, &m, true)
    }

    /// The material the mesh's source gave it (a trimesh's uniform colour), as a new
    /// ``Material``, or None. An object given this mesh and no material uses it.
    #[getter]
    fn material(&self, py: Python<'_>) -> PyResult<Option<Py<crate::scene::PyMaterial>>> {
        self.material
            .map(|m| Py::new(py, crate::scene::PyMaterial::from_core(m)))
            .transpose()
    }

    /// The mesh file's own materials (its MTL's, its glTF's), each a new ``Material`` named
    /// as in the file, in the order ``material_ids`` counts them; empty for a file without
    /// materials and for every other mesh. An ``Object`` given the mesh and no material
    /// draws each triangle with its material.
    #[getter]
    fn materials<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        file_materials::materials_list(py, self.file_materials()?.as_deref())
    }

    /// For each triangle, its index into ``materials``, ``(M,)`` int64, read-only: -1 where
    /// the file gives the triangle no material (it takes the default material). None when the
    /// mesh has no file materials.
    #[getter]
    fn material_ids(&self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
        let n = self.core()?.triangles().len();
        file_materials::ids_array(py, self.file_materials()?.as_deref(), n)
    }

    /// The number of vertices.
    #[getter]
    fn n_vertices(&self) -> PyResult<usize> {
        Ok(self.core()?.positions().len())
    }

    /// The number of triangles.
    #[getter]
    fn n_faces(&self) -> PyResult<usize> {
        Ok(self.core()?.triangles().len())
    }

    /// Axis-aligned bounds ``((xmin, ymin, zmin), (xmax, ymax, zmax))``, None when empty.
    #[getter]
    fn bounds(&self) -> PyResult<Option<(Tuple3, Tuple3)>> {
        Ok(self
            .core()?
            .bounds()
            .map(|(lo, hi)| (convert::tuple3(lo), convert::tuple3(hi))))
    }

    /// ``"primitive"``, ``"file"`` or ``"arrays"``: how ``Scene.to_toml`` writes the mesh.
    #[getter]
    fn kind(&self) -> &'static str {
        match self.source {
            Source::Primitive { .. } => "primitive",
            Source::File(_) => "file",
            Source::Arrays => "arrays",
        }
    }

    /// The primitive's name, or None.
    #[getter]
    fn primitive_name(&self) -> Option<&'static str> {
        match &self.source {
            Source::Primitive { primitive, .. } => Some(primitive.name()),
            _ => None,
        }
    }

    /// The primitive parameters that were set, as a dict (empty for other meshes).
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        if let Source::Primitive { params, .. } = &self.source {
            for (k, v) in params {
                match v {
                    Param::Int(i) => d.set_item(k, i)?,
                    Param::Float(f) => d.set_item(k, f)?,
                    Param::Bool(b) => d.set_item(k, b)?,
                }
            }
        }
        Ok(d)
    }

    /// The mesh file's path, or None.
    #[getter]
    fn path(&self) -> Option<PathBuf> {
        match &self.source {
            Source::File(p) => Some(p.clone()),
            _ => None,
        }
    }

    /// A new mesh (from arrays) with vertex normals computed by ``mode``: ``"average"`` (the
    /// lecture's plain mean of the incident faces' unit normals), ``"area"``, ``"angle"``,
    /// ``"face"`` (vertices split, facets) or ``"file"`` (keep the mesh's own).
    fn with_normals(&self, mode: &Bound<'_, PyAny>) -> PyResult<Self> {
        let mode = convert::parse_name("normals", mode, convert::NORMALS)?;
        let mesh = normals::apply((*self.core()?).clone(), mode);
        Ok(PyMesh::new(Source::Arrays, Some(Arc::new(mesh))))
    }

    /// A ``trimesh.Trimesh`` with the same vertices, faces (and normals), ``process=False``.
    fn to_trimesh<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let trimesh = py.import("trimesh")?;
        let m = self.core()?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("vertices", vertices_array(py, &m, false)?)?;
        kwargs.set_item("faces", faces_array(py, &m, false)?)?;
        if let Some(n) = normals_array(py, &m, false)? {
            kwargs.set_item("vertex_normals", n)?;
        }
        if m.has_colors() {
            let bytes: Vec<u8> = m
                .colors()
                .iter()
                .flat_map(|c| (c.clamp(Vec3::ZERO, Vec3::ONE) * 255.0).round().to_array())
                .map(|c| c as u8)
                .collect();
            kwargs.set_item(
                "vertex_colors",
                numpy_rows(py, bytes, m.colors().len(), false)?,
            )?;
        } else if !m.uvs().is_empty() {
            let visual = trimesh.getattr("visual")?.getattr("TextureVisuals")?.call(
                (),
                Some(&{
                    let k = PyDict::new(py);
                    k.set_item("uv", uvs_array(py, &m, false)?)?;
                    k
                }),
            )?;
            kwargs.set_item("visual", visual)?;
        }
        kwargs.set_item("process", false)?;
        trimesh.getattr("Trimesh")?.call((), Some(&kwargs))
    }

    /// A ``meshio.Mesh`` with one ``triangle`` cell block and, as ``point_data``, what the
    /// mesh has of vertex normals (``"normals"``, ``(N, 3)``), colours (``"red"``,
    /// ``"green"``, ``"blue"``: linear RGB float32, one array each) and texture coordinates
    /// (``"u"``, ``"v"``). Colours and texture coordinates take a PLY file's names, as meshio's
    /// PLY reader gives them and its writer writes them (``meshio.write("m.ply", ...)``), and
    /// ``from_meshio`` reads them back.
    fn to_meshio<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let meshio = py.import("meshio")?;
        let m = self.core()?;
        let cells = PyList::empty(py);
        cells.append(("triangle", faces_array(py, &m, false)?))?;
        let kwargs = PyDict::new(py);
        let point_data = PyDict::new(py);
        if let Some(n) = normals_array(py, &m, false)? {
            point_data.set_item("normals", n)?;
        }
        let column = |values: Vec<f32>| PyArray1::from_vec(py, values);
        if m.has_colors() {
            let c = m.colors();
            point_data.set_item("red", column(c.iter().map(|c| c.x).collect()))?;
            point_data.set_item("green", column(c.iter().map(|c| c.y).collect()))?;
            point_data.set_item("blue", column(c.iter().map(|c| c.z).collect()))?;
        }
        if !m.uvs().is_empty() {
            let t = m.uvs();
            point_data.set_item("u", column(t.iter().map(|t| t.x).collect()))?;
            point_data.set_item("v", column(t.iter().map(|t| t.y).collect()))?;
        }
        if !point_data.is_empty() {
            kwargs.set_item("point_data", point_data)?;
        }
        meshio
            .getattr("Mesh")?
            .call((vertices_array(py, &m, false)?, cells), Some(&kwargs))
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> PyResult<bool> {
        match other.cast::<PyMesh>() {
            Ok(o) => Ok(*self.core()? == *o.get().core()?
                && self.material == o.get().material
                && self.file_materials()? == o.get().file_materials()?),
            Err(_) => Ok(false),
        }
    }

    fn __repr__(&self) -> String {
        let counts = self
            .core()
            .map(|m| {
                format!(
                    "{} vertices, {} faces{}{}{}{}",
                    m.positions().len(),
                    m.triangles().len(),
                    if m.has_normals() { ", normals" } else { "" },
                    if m.has_colors() { ", colors" } else { "" },
                    if m.uvs().is_empty() { "" } else { ", uvs" },
                    if self.material.is_some() {
                        ", material".to_string()
                    } else {
                        match self.file_materials() {
                            Ok(Some(m)) => format!(", {} file materials", m.materials().len()),
                            _ => String::new(),
                        }
                    },
                )
            })
            .unwrap_or_else(|e| e.to_string());
        format!("<litpipe.Mesh {}: {counts}>", self.describe())
    }
}

/// Any mesh-like value as a `Mesh`: a `Mesh`, a primitive name, a mesh file path, a trimesh or
/// a meshio mesh.
pub fn as_mesh(obj: &Bound<'_, PyAny>) -> PyResult<Py<PyMesh>> {
    let py = obj.py();
    if let Ok(m) = obj.cast::<PyMesh>() {
        return Ok(m.clone().unbind());
    }
    let mesh = if let Ok(s) = obj.cast::<PyString>() {
        let s = s.to_cow()?;
        let is_file = s.contains('.') || s.contains('/') || s.contains('\\');
        if is_file {
            PyMesh::load_file(py, Path::new(&*s))?
        } else {
            PyMesh::primitive_from_kwargs(&s, None)?
        }
    } else if obj.hasattr("__fspath__")? {
        let path: PathBuf = obj.extract()?;
        PyMesh::load_file(py, &path)?
    } else if obj.hasattr("vertices")? && obj.hasattr("faces")?
        || type_name(obj) == "Scene" && obj.hasattr("dump")?
    {
        PyMesh::from_trimesh(obj, false)?
    } else if obj.hasattr("points")? && obj.hasattr("cells")? {
        PyMesh::from_meshio(obj, None)?
    } else {
        return Err(PyTypeError::new_err(format!(
            "expected a litpipe.Mesh, a primitive name, a mesh file path, a trimesh or a meshio mesh; got {}",
            type_name(obj)
        )));
    };
    Py::new(py, mesh)
}
