//! A mesh file's own materials in the Python package, as the scene contract gives them to a
//! scene file's objects ("Mesh files and what they carry"): an object without a material of
//! its own draws the file's `usemtl` groups or glTF materials, one core object per material
//! the triangles use (`litpipe_io::mesh_file::MeshFile::objects`, the scene loader's own
//! code); an object given a material draws every triangle with it.
//!
//! Here are the materials a `Mesh` keeps ([`FileMaterials`]), the core objects of an
//! `Object` ([`PyObject3d::to_core_objects`]), the scene loader's objects turned back into
//! Python objects ([`scene_objects`]), the quick look's object ([`framed_object`]), and the
//! renumbering of a core scene's errors to the Python scene's objects ([`ObjectOrigins`]).

use crate::errors;
use crate::mesh::{PyMesh, Source};
use crate::scene::{PyMaterial, PyObject3d};
use litpipe::scene::{Material, Object, Transform};
use litpipe::validate::SceneError;
use litpipe::{Mesh, Scene};
use litpipe_io::mesh_file::{FileMaterial, MeshFile};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

/// One part of an object drawn with its file's materials: the triangles of one material (the
/// whole mesh when they all use one) and that material.
pub type Part = (Arc<Mesh>, Material);

/// A mesh file's materials without its mesh: which material each triangle uses, and the
/// materials. Only files that have materials have one.
#[derive(Debug)]
pub struct FileMaterials(MeshFile);

impl PartialEq for FileMaterials {
    fn eq(&self, other: &Self) -> bool {
        self.0.material_ids == other.0.material_ids && self.0.materials == other.0.materials
    }
}

impl FileMaterials {
    /// A file, read, as its mesh and its materials (None when it has none).
    pub fn split(mut file: MeshFile) -> (Mesh, Option<Arc<FileMaterials>>) {
        let mesh = std::mem::take(&mut file.mesh);
        if file.materials.is_empty() {
            return (mesh, None);
        }
        file.warnings.clear();
        (mesh, Some(Arc::new(FileMaterials(file))))
    }

    /// The materials of `file`, copied (None when it has none).
    pub fn of(file: &MeshFile) -> Option<Arc<FileMaterials>> {
        if file.materials.is_empty() {
            return None;
        }
        Some(Arc::new(FileMaterials(MeshFile {
            mesh: Mesh::default(),
            material_ids: file.material_ids.clone(),
            materials: file.materials.clone(),
            warnings: Vec::new(),
        })))
    }

    /// The file's materials, in the order the ids count them.
    pub fn materials(&self) -> &[FileMaterial] {
        &self.0.materials
    }

    /// The parts that draw `mesh` (the file's mesh with an object's normals: the same
    /// triangles in the same order) with the file's materials, `fallback` where the file
    /// gives a triangle none.
    pub fn parts(&self, mesh: Arc<Mesh>, fallback: Material) -> Vec<Part> {
        self.0
            .objects(mesh, Transform::default(), None, fallback)
            .into_iter()
            .map(|o| (o.mesh, o.material))
            .collect()
    }

    /// Each of `n` triangles' index into [`FileMaterials::materials`], -1 where the file
    /// gives it none.
    pub fn ids(&self, n: usize) -> Vec<i64> {
        let known = self.0.materials.len() as u64;
        let id = |i: u32| {
            if u64::from(i) < known {
                i64::from(i)
            } else {
                -1
            }
        };
        if self.0.material_ids.len() == n {
            self.0.material_ids.iter().map(|&i| id(i)).collect()
        } else {
            vec![id(0); n]
        }
    }
}

/// Reads the mesh file at `path` as a `Mesh` with its materials, its warnings (such as a
/// missing `.mtl` file) issued as Python warnings.
pub fn read_mesh_file(py: Python<'_>, path: &Path) -> PyResult<PyMesh> {
    let file = litpipe_io::mesh_file::load_file(path).map_err(errors::load)?;
    warn(py, &file.warnings)?;
    Ok(mesh_of_file(path, file))
}

/// A `Mesh` of a file already read.
pub fn mesh_of_file(path: &Path, file: MeshFile) -> PyMesh {
    let (mesh, materials) = FileMaterials::split(file);
    let path = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    PyMesh::loaded(Source::File(path), Arc::new(mesh), materials)
}

/// Each line as a Python `UserWarning`.
pub fn warn(py: Python<'_>, warnings: &[String]) -> PyResult<()> {
    let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
    for w in warnings {
        PyErr::warn(py, &category, &std::ffi::CString::new(w.as_str())?, 1)?;
    }
    Ok(())
}

/// `Mesh.materials`: the file's materials as new `Material`s named as in the file.
pub fn materials_list<'py>(
    py: Python<'py>,
    materials: Option<&FileMaterials>,
) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for m in materials.map_or(&[][..], FileMaterials::materials) {
        let name = (!m.name.is_empty()).then(|| m.name.clone());
        list.append(Py::new(
            py,
            PyMaterial {
                inner: m.material,
                name,
            },
        )?)?;
    }
    Ok(list)
}

/// `Mesh.material_ids`: `(M,)` int64, read-only, or None without file materials.
pub fn ids_array(
    py: Python<'_>,
    materials: Option<&FileMaterials>,
    n_triangles: usize,
) -> PyResult<Option<Py<PyAny>>> {
    let Some(materials) = materials else {
        return Ok(None);
    };
    let array = PyArray1::from_vec(py, materials.ids(n_triangles));
    let kwargs = PyDict::new(py);
    kwargs.set_item("write", false)?;
    array.call_method("setflags", (), Some(&kwargs))?;
    Ok(Some(array.into_any().unbind()))
}

impl PyObject3d {
    /// The core objects this object draws: one with its material, or, without one, one per
    /// material of its mesh file (the mesh's own material, or the fallback, for other meshes).
    pub fn to_core_objects(&self, py: Python<'_>) -> PyResult<Vec<Object>> {
        let transform = self.transform;
        let single = |material| -> PyResult<Vec<Object>> {
            Ok(vec![Object {
                mesh: self.effective_mesh()?,
                material,
                transform,
            }])
        };
        if let Some(m) = &self.material {
            return single(m.bind(py).try_borrow()?.inner);
        }
        let mesh = self.mesh.get();
        let Some(materials) = mesh.file_materials()? else {
            return single(mesh.material.unwrap_or(self.fallback));
        };
        let mode = self.normal_mode();
        let mut guard = self.parts.lock().unwrap_or_else(|e| e.into_inner());
        let parts = match guard.as_ref() {
            Some((m, parts)) if *m == mode => parts.clone(),
            _ => {
                let parts = Arc::new(materials.parts(self.effective_mesh()?, self.fallback));
                *guard = Some((mode, parts.clone()));
                parts
            }
        };
        Ok(parts
            .iter()
            .map(|(mesh, material)| Object {
                mesh: mesh.clone(),
                material: *material,
                transform,
            })
            .collect())
    }

    /// Seeds the parts cache with `parts`, computed for the object's current normals.
    pub fn with_parts(self, parts: Vec<Part>) -> Self {
        let mode = self.normal_mode();
        *self.parts.lock().unwrap_or_else(|e| e.into_inner()) = Some((mode, Arc::new(parts)));
        self
    }
}

/// `Object.material = None`: the mesh file's materials for a mesh that has them, the default
/// material otherwise (as `Object(mesh)` gives).
pub fn material_for_none(py: Python<'_>, mesh: &PyMesh) -> PyResult<Option<Py<PyMaterial>>> {
    if mesh.file_materials()?.is_some() {
        return Ok(None);
    }
    Ok(Some(Py::new(
        py,
        PyMaterial::from_core(mesh.material.unwrap_or_default()),
    )?))
}

/// For each object of a core scene, the index of the Python object it came from.
pub struct ObjectOrigins(Vec<usize>);

impl ObjectOrigins {
    /// The core objects of the Python `objects`, in order, and where each came from.
    pub fn collect(
        objects: impl Iterator<Item = PyResult<Vec<Object>>>,
    ) -> PyResult<(Vec<Object>, ObjectOrigins)> {
        let mut all = Vec::new();
        let mut origins = Vec::new();
        for (i, parts) in objects.enumerate() {
            let parts = parts?;
            origins.extend(std::iter::repeat_n(i, parts.len()));
            all.extend(parts);
        }
        Ok((all, ObjectOrigins(origins)))
    }

    /// `e` with its `objects[K]` renumbered to the Python object that core object `K` is part
    /// of.
    pub fn error(&self, e: SceneError) -> SceneError {
        let renumbered = e.path.strip_prefix("objects[").and_then(|rest| {
            let (k, tail) = rest.split_once(']')?;
            let origin = self.0.get(k.parse::<usize>().ok()?)?;
            Some(format!("objects[{origin}]{tail}"))
        });
        match renumbered {
            Some(path) => SceneError { path, ..e },
            None => e,
        }
    }
}

/// `scene` checked, its errors naming the Python scene's objects.
pub fn validate(scene: &Scene, origins: &ObjectOrigins) -> PyResult<()> {
    litpipe::validate::scene(scene).map_err(|e| errors::scene(origins.error(e)))
}

/// What a scene file says about one `[[objects]]` entry beyond the core scene.
pub struct EntryInfo<'a> {
    /// The material's name, if the entry names one.
    pub material: Option<&'a str>,
    /// The mesh the entry names, as a Python mesh (made once per name and parameters).
    pub mesh: Py<PyMesh>,
    /// The entry's `normals`.
    pub normals: Option<litpipe::NormalMode>,
}

/// The Python objects of a parsed scene file: one per `[[objects]]` entry (however many core
/// objects its file's materials made), an entry without `material` drawing its file's
/// materials. `materials` shares named materials between entries.
pub fn scene_objects<'a>(
    py: Python<'_>,
    parsed: &litpipe_io::scene_file::Parsed,
    infos: impl Iterator<Item = PyResult<EntryInfo<'a>>>,
    materials: &mut HashMap<String, Py<PyMaterial>>,
) -> PyResult<Vec<PyObject3d>> {
    let mut out = Vec::with_capacity(parsed.sources.len());
    for (source, info) in parsed.sources.iter().zip(infos) {
        let info = info?;
        let parts = &parsed.scene.objects[source.objects.clone()];
        let Some(first) = parts.first() else {
            continue;
        };
        let file_materials = source.file.as_deref().and_then(FileMaterials::of);
        if let Some(m) = &file_materials {
            info.mesh.get().seed_file_materials(Some(m.clone()));
        } else if source.file.is_some() {
            info.mesh.get().seed_file_materials(None);
        }
        let material = match info.material {
            Some(name) => Some(match materials.get(name) {
                Some(m) => m.clone_ref(py),
                None => {
                    let m = Py::new(
                        py,
                        PyMaterial {
                            inner: first.material,
                            name: Some(name.to_string()),
                        },
                    )?;
                    materials.insert(name.to_string(), m.clone_ref(py));
                    m
                }
            }),
            None if file_materials.is_some() => None,
            None => Some(Py::new(py, PyMaterial::from_core(first.material))?),
        };
        let own = material.is_none();
        // One part is the whole mesh with the object's normals; several are its pieces.
        let cached = (parts.len() == 1).then(|| first.mesh.clone());
        let object =
            PyObject3d::new_unchecked(info.mesh, material, first.transform, info.normals, cached);
        out.push(if own {
            object.with_parts(parts.iter().map(|o| (o.mesh.clone(), o.material)).collect())
        } else {
            object
        });
    }
    Ok(out)
}

/// The one object of a quick look at `mesh`: `parts` are the framed scene's objects (the
/// file's materials, the framing's neutral material where the file gives none).
pub fn framed_object(
    py: Python<'_>,
    parts: &[Object],
    mesh: Py<PyMesh>,
) -> PyResult<Option<PyObject3d>> {
    let Some(first) = parts.first() else {
        return Ok(None);
    };
    let own = mesh.get().file_materials()?.is_some();
    let material = if own {
        None
    } else {
        Some(Py::new(py, PyMaterial::from_core(first.material))?)
    };
    let cached = (parts.len() == 1).then(|| first.mesh.clone());
    let mut object = PyObject3d::new_unchecked(mesh, material, first.transform, None, cached);
    object.fallback = litpipe_io::framing::default_material();
    Ok(Some(if own {
        object.with_parts(parts.iter().map(|o| (o.mesh.clone(), o.material)).collect())
    } else {
        object
    }))
}

/// The quick look's objects of a mesh with file materials: `shown` (the mesh with the quick
/// look's normals) split by them, the framing's neutral material where the file gives none.
pub fn quick_look_objects(materials: &FileMaterials, shown: Arc<Mesh>) -> Vec<Object> {
    materials
        .parts(shown, litpipe_io::framing::default_material())
        .into_iter()
        .map(|(mesh, material)| Object {
            mesh,
            material,
            transform: Transform::default(),
        })
        .collect()
}
