//! `litpipe.Object`: one ``[[objects]]`` entry as a Python class.

use crate::convert::{self, type_name};
use crate::errors;
use crate::material::PyMaterial;
use crate::mesh::{PyMesh, Source, as_mesh};
use litpipe::{Material, Mesh, NormalMode, Object, Scene, Transform, normals, validate};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use std::sync::{Arc, Mutex};

/// A mesh placed in the world with a material: one ``[[objects]]`` entry.
///
/// ``Object(mesh, material=None, *, translate=(0, 0, 0), rotate=(0, 0, 0), scale=1.0,
/// normals=None)``: ``mesh`` is a ``Mesh``, a primitive name, a mesh file path, a trimesh or
/// a meshio mesh; ``rotate`` is in degrees about x, then y, then z; ``scale`` one number or
/// three; ``normals`` one of ``"average"``, ``"area"``, ``"angle"``, ``"face"``, ``"file"``
/// (None: ``"average"`` for primitives, ``"file"`` for other meshes, as in scene files).
///
/// Without ``material``, an object whose mesh file has materials (MTL, glTF:
/// ``Mesh.materials``) draws each triangle with its file's material and its ``material`` is
/// None, as a scene file's object without ``material`` does; a ``material`` overrides them all.
#[pyclass(name = "Object", module = "litpipe")]
pub struct PyObject3d {
    pub mesh: Py<PyMesh>,
    /// None: the mesh file's own materials.
    pub material: Option<Py<PyMaterial>>,
    pub transform: Transform,
    pub normals: Option<NormalMode>,
    /// The material of triangles whose file gives them none, when the object has no material
    /// of its own: the default material (scene files), or the quick look's neutral one.
    pub fallback: Material,
    /// The mesh with its normals applied, for the mode it was computed for.
    cache: Mutex<Option<(NormalMode, Arc<Mesh>)>>,
    /// That mesh split by its file's materials (`file_materials`), for the mode.
    pub(crate) parts: Mutex<Option<(NormalMode, Arc<Vec<crate::file_materials::Part>>)>>,
}

impl PyObject3d {
    pub fn new_unchecked(
        mesh: Py<PyMesh>,
        material: Option<Py<PyMaterial>>,
        transform: Transform,
        normals: Option<NormalMode>,
        cached: Option<Arc<Mesh>>,
    ) -> Self {
        let mode = normals.unwrap_or_else(|| mesh.get().default_normals());
        PyObject3d {
            mesh,
            material,
            transform,
            normals,
            fallback: Material::default(),
            cache: Mutex::new(cached.map(|m| (mode, m))),
            parts: Mutex::new(None),
        }
    }

    /// The normals the object's mesh gets: its own choice or the mesh's default.
    pub fn normal_mode(&self) -> NormalMode {
        self.normals
            .unwrap_or_else(|| self.mesh.get().default_normals())
    }

    /// The mesh with the object's normals, computed once per mode.
    pub fn effective_mesh(&self) -> PyResult<Arc<Mesh>> {
        let mesh = self.mesh.get();
        let mode = self.normal_mode();
        let mut guard = self.cache.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((m, cached)) = guard.as_ref()
            && *m == mode
        {
            return Ok(cached.clone());
        }
        let core = mesh.core()?;
        // As a scene file's object: an STL file's welded vertices (it has no normals) are
        // smoothed only within the quick look's crease angle, so a CAD part keeps its edges.
        let stl = matches!(&mesh.source, Source::File(p)
            if litpipe_io::mesh_file::Format::of_path(p) == Some(litpipe_io::mesh_file::Format::Stl));
        let applied = Arc::new(if stl && self.normals.is_none() && !core.has_normals() {
            normals::with_creases(
                &core,
                NormalMode::Average,
                litpipe_io::QUICK_LOOK_CREASE_DEGREES,
            )
        } else {
            normals::apply((*core).clone(), mode)
        });
        *guard = Some((mode, applied.clone()));
        Ok(applied)
    }
}

pub(crate) fn check_transform(t: &Transform) -> PyResult<()> {
    let scene = Scene {
        objects: vec![Object {
            mesh: Arc::new(Mesh::default()),
            material: Material::default(),
            transform: *t,
        }],
        ..Scene::default()
    };
    validate::scene(&scene).map_err(|e| errors::scene_as(e, "objects[0]", "object"))
}

pub(crate) fn as_material(
    py: Python<'_>,
    obj: Option<&Bound<'_, PyAny>>,
) -> PyResult<Py<PyMaterial>> {
    match obj {
        None => Py::new(
            py,
            PyMaterial {
                inner: Material::default(),
                name: None,
            },
        ),
        Some(v) if v.is_none() => as_material(py, None),
        Some(v) => v
            .cast::<PyMaterial>()
            .map(|m| m.clone().unbind())
            .map_err(|_| {
                PyTypeError::new_err(format!(
                    "material must be a litpipe.Material, got {}",
                    type_name(v)
                ))
            }),
    }
}

pub(crate) fn parse_normals(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<NormalMode>> {
    match obj {
        Some(v) if !v.is_none() => Ok(Some(convert::parse_name(
            "object.normals",
            v,
            convert::NORMALS,
        )?)),
        _ => Ok(None),
    }
}

/// Builds an object from Python arguments.
pub(crate) fn make_object(
    mesh: &Bound<'_, PyAny>,
    material: Option<&Bound<'_, PyAny>>,
    translate: Option<&Bound<'_, PyAny>>,
    rotate: Option<&Bound<'_, PyAny>>,
    scale: Option<&Bound<'_, PyAny>>,
    normals: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyObject3d> {
    let py = mesh.py();
    let mut transform = Transform::default();
    if let Some(v) = translate.filter(|v| !v.is_none()) {
        transform.translate = convert::vec3("object.translate", v)?;
    }
    if let Some(v) = rotate.filter(|v| !v.is_none()) {
        transform.rotate = convert::vec3("object.rotate", v)?;
    }
    if let Some(v) = scale.filter(|v| !v.is_none()) {
        transform.scale = convert::scale("object.scale", v)?;
    }
    check_transform(&transform)?;
    let normals = parse_normals(normals)?;
    let mesh = as_mesh(mesh)?;
    // A mesh that came with a material (a trimesh's colour) lends it to an object given none;
    // a mesh file's materials are the object's own when it is given none (None).
    let material = match material.filter(|m| !m.is_none()) {
        None => crate::file_materials::material_for_none(py, mesh.get())?,
        material => Some(as_material(py, material)?),
    };
    Ok(PyObject3d::new_unchecked(
        mesh, material, transform, normals, None,
    ))
}

#[pymethods]
impl PyObject3d {
    #[new]
    #[pyo3(signature = (mesh, material=None, *, translate=None, rotate=None, scale=None, normals=None))]
    fn new(
        mesh: &Bound<'_, PyAny>,
        material: Option<&Bound<'_, PyAny>>,
        translate: Option<&Bound<'_, PyAny>>,
        rotate: Option<&Bound<'_, PyAny>>,
        scale: Option<&Bound<'_, PyAny>>,
        normals: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        make_object(mesh, material, translate, rotate, scale, normals)
    }

    /// The mesh (as given, before its normals are chosen).
    #[getter]
    fn get_mesh(&self, py: Python<'_>) -> Py<PyMesh> {
        self.mesh.clone_ref(py)
    }
    #[setter]
    fn set_mesh(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.mesh = as_mesh(v)?;
        *self.cache.get_mut().unwrap_or_else(|e| e.into_inner()) = None;
        *self.parts.get_mut().unwrap_or_else(|e| e.into_inner()) = None;
        Ok(())
    }
    /// The material (shared: editing it changes every object that uses it), or None when
    /// the object draws its mesh file's own materials (``mesh.materials``). Setting None
    /// gives it the file's materials again (the default material for a mesh without any).
    #[getter]
    fn get_material(&self, py: Python<'_>) -> Option<Py<PyMaterial>> {
        self.material.as_ref().map(|m| m.clone_ref(py))
    }
    #[setter]
    fn set_material(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.material = if v.is_none() {
            crate::file_materials::material_for_none(v.py(), self.mesh.get())?
        } else {
            Some(as_material(v.py(), Some(v))?)
        };
        Ok(())
    }
    /// How vertex normals are chosen, or None for the default.
    #[getter]
    fn get_normals(&self) -> Option<&'static str> {
        self.normals.map(|n| convert::name_of(n, convert::NORMALS))
    }
    #[setter]
    fn set_normals(&mut self, v: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        self.normals = parse_normals(v)?;
        Ok(())
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> PyResult<bool> {
        let py = other.py();
        Ok(match other.cast::<PyObject3d>() {
            Ok(o) => self.to_core_objects(py)? == o.try_borrow()?.to_core_objects(py)?,
            Err(_) => false,
        })
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let mesh = self.mesh.bind(py).repr()?.to_string();
        let t = &self.transform;
        Ok(format!(
            "Object({mesh}, translate={:?}, rotate={:?}, scale={:?}, normals={})",
            t.translate.to_array(),
            t.rotate.to_array(),
            t.scale.to_array(),
            self.get_normals()
                .map_or("None".to_string(), |n| format!("\"{n}\""))
        ))
    }
}

py_fields! { PyObject3d {
    /// Translation, applied last.
    get_translate, set_translate: Vector(transform.translate) "object.translate";
    /// Rotation in degrees about x, then y, then z, applied after the scale.
    get_rotate, set_rotate: Vector(transform.rotate) "object.rotate";
    /// Per-axis scale, applied first (set one number or three).
    get_scale, set_scale: Scale(transform.scale) "object.scale";
} }

// ---------------------------------------------------------------------------------------------
