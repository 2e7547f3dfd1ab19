//! `litpipe.Scene`, and with `Camera`, `Light`, `Material` and `Object` (their own modules,
//! re-exported here) the scene contract's tables as Python classes with keyword arguments
//! named like the TOML keys. They only convert: every value is checked by the core's
//! `validate::scene`, and rendering is the core's `Renderer`.

pub use crate::camera::*;
use crate::convert::{self, type_name};
use crate::errors;
pub use crate::light::*;
pub use crate::material::*;
use crate::mesh::{Param, PyMesh, Source, as_mesh};
pub use crate::object::*;
use crate::output;
use litpipe::glam::Vec3;
use litpipe::primitives::Primitive;
use litpipe::{
    Camera, Light, NormalMode, Object, Outputs, RenderSettings, Renderer, Scene, normals, validate,
};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// Everything needed to render an image: the ``[render]`` settings (as keyword arguments and
/// attributes: ``width``, ``height``, ``shading``, ``background``, ``cull``, ``two_sided``,
/// ``interpolation``, ``specular``, ``viewer``, ``encoding``, ``attenuate_specular``,
/// ``samples``, ``alpha``), a ``camera``, the ``ambient`` intensity Ia, a list of ``lights`` and a list of ``objects``.
///
/// Defaults are the scene contract's, as for a TOML file that leaves a key out: 640 x 480,
/// Phong shading, black background, one sample per pixel, no alpha, no ambient light and no
/// lights.
#[pyclass(name = "Scene", module = "litpipe")]
pub struct PyScene {
    pub render: RenderSettings,
    pub camera: Py<PyCamera>,
    pub ambient: Vec3,
    pub lights: Py<PyList>,
    pub objects: Py<PyList>,
}

pub(crate) const SETTINGS: &str = "width, height, shading, background, cull, two_sided, interpolation, specular, viewer, encoding, attenuate_specular, samples, alpha";

/// Samples per pixel of a mesh's quick look (`Scene.load` of a mesh file, `Scene.from_mesh`),
/// as the CLI's quick look (`QUICK_LOOK_SAMPLES` in crates/litpipe-cli/src/main.rs).
pub const QUICK_LOOK_SAMPLES: u32 = 4;

/// `render.samples`: 1, 2, 4, 8 or 16, with the scene file's message otherwise.
pub(crate) fn sample_count(path: &str, v: &Bound<'_, PyAny>) -> PyResult<u32> {
    let n = convert::integer(path, v, i64::MIN, i64::MAX).map_err(|e| {
        if e.is_instance_of::<PyTypeError>(v.py()) {
            e
        } else {
            PyValueError::new_err(format!("{path} must be 1, 2, 4, 8 or 16, got {v}"))
        }
    })?;
    match u32::try_from(n) {
        Ok(n) if litpipe::scene::SAMPLE_COUNTS.contains(&n) => Ok(n),
        _ => Err(PyValueError::new_err(format!(
            "{path} must be 1, 2, 4, 8 or 16, got {n}"
        ))),
    }
}

/// Sets one `[render]` value by its key.
pub fn apply_setting(r: &mut RenderSettings, key: &str, v: &Bound<'_, PyAny>) -> PyResult<()> {
    use convert::*;
    let path = format!("render.{key}");
    match key {
        "width" => r.width = side(&path, v)?,
        "height" => r.height = side(&path, v)?,
        "shading" => r.shading = parse_name(&path, v, SHADING)?,
        "background" => r.background = vec3(&path, v)?,
        "cull" => r.cull = parse_name(&path, v, CULL)?,
        "two_sided" => r.two_sided = boolean(&path, v)?,
        "interpolation" => r.interpolation = parse_name(&path, v, INTERPOLATION)?,
        "specular" => r.specular = parse_name(&path, v, SPECULAR)?,
        "viewer" => r.viewer = parse_name(&path, v, VIEWER)?,
        "encoding" => r.encoding = parse_name(&path, v, ENCODING)?,
        "attenuate_specular" => r.attenuate_specular = boolean(&path, v)?,
        "samples" => r.samples = sample_count(&path, v)?,
        "alpha" => r.alpha = boolean(&path, v)?,
        _ => {
            return Err(PyTypeError::new_err(format!(
                "unexpected keyword argument '{key}'; the render settings are: {SETTINGS}"
            )));
        }
    }
    Ok(())
}

/// The render settings a mesh's quick look starts from: the defaults, with
/// `QUICK_LOOK_SAMPLES` per pixel.
pub(crate) fn quick_look_settings() -> RenderSettings {
    RenderSettings {
        samples: QUICK_LOOK_SAMPLES,
        ..RenderSettings::default()
    }
}

/// Applies `**settings` (None values are skipped).
pub fn apply_settings(
    r: &mut RenderSettings,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<()> {
    if let Some(d) = settings {
        for (k, v) in d.iter() {
            if v.is_none() {
                continue;
            }
            let k: String = k.extract()?;
            apply_setting(r, &k, &v)?;
        }
    }
    let scene = Scene {
        render: r.clone(),
        ..Scene::default()
    };
    validate::scene(&scene).map_err(errors::scene)
}

pub(crate) fn typed_list<'py, T: pyo3::PyTypeCheck>(
    py: Python<'py>,
    items: Option<&Bound<'py, PyAny>>,
    what: &str,
    class: &str,
) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    if let Some(items) = items.filter(|v| !v.is_none()) {
        let iter = items.try_iter().map_err(|_| {
            PyTypeError::new_err(format!(
                "scene.{what} must be a list of litpipe.{class}, got {}",
                type_name(items)
            ))
        })?;
        for (i, item) in iter.enumerate() {
            let item = item?;
            if item.cast::<T>().is_err() {
                return Err(PyTypeError::new_err(format!(
                    "scene.{what}[{i}] must be a litpipe.{class}, got {}",
                    type_name(&item)
                )));
            }
            list.append(item)?;
        }
    }
    Ok(list)
}

/// Renderers by thread count, kept so that their pools and scratch memory are reused.
static RENDERERS: Mutex<Vec<(usize, Arc<Renderer>)>> = Mutex::new(Vec::new());

pub(crate) fn renderer(threads: usize) -> PyResult<Arc<Renderer>> {
    let mut cache = RENDERERS.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, r)) = cache.iter().find(|(t, _)| *t == threads) {
        return Ok(r.clone());
    }
    let r = Arc::new(Renderer::new(threads).map_err(errors::render)?);
    cache.push((threads, r.clone()));
    Ok(r)
}

/// What a scene file says about each object that the core scene no longer knows: the mesh's
/// name and primitive parameters, the normals key and the material's name.
pub(crate) struct ObjectInfo {
    mesh: String,
    params: Vec<(String, Param)>,
    normals: Option<NormalMode>,
    material: Option<String>,
}

pub(crate) const OBJECT_KEYS: [&str; 6] = [
    "mesh",
    "material",
    "translate",
    "rotate",
    "scale",
    "normals",
];

pub(crate) fn object_infos(source: &str) -> Vec<ObjectInfo> {
    let Ok(table) = source.parse::<toml::Table>() else {
        return Vec::new();
    };
    let Some(objects) = table.get("objects").and_then(|o| o.as_array()) else {
        return Vec::new();
    };
    objects
        .iter()
        .filter_map(|o| {
            let o = o.as_table()?;
            let mesh = o.get("mesh")?.as_str()?.to_string();
            let params = o
                .iter()
                .filter(|(k, _)| !OBJECT_KEYS.contains(&k.as_str()))
                .filter_map(|(k, v)| {
                    let p = match v {
                        toml::Value::Integer(i) => Param::Int(*i),
                        toml::Value::Float(f) => Param::Float(*f),
                        toml::Value::Boolean(b) => Param::Bool(*b),
                        _ => return None,
                    };
                    Some((k.clone(), p))
                })
                .collect();
            let normals = o
                .get("normals")
                .and_then(|n| n.as_str())
                .and_then(|n| convert::NORMALS.iter().find(|(k, _)| *k == n))
                .map(|(_, m)| *m);
            let material = o
                .get("material")
                .and_then(|m| m.as_str())
                .map(str::to_string);
            Some(ObjectInfo {
                mesh,
                params,
                normals,
                material,
            })
        })
        .collect()
}

impl PyScene {
    fn new_parts(
        py: Python<'_>,
        render: RenderSettings,
        camera: PyCamera,
        ambient: Vec3,
        lights: Vec<Light>,
        objects: Vec<PyObject3d>,
    ) -> PyResult<Self> {
        let light_list = PyList::empty(py);
        for l in lights {
            light_list.append(Py::new(py, PyLight { inner: l })?)?;
        }
        let object_list = PyList::empty(py);
        for o in objects {
            object_list.append(Py::new(py, o)?)?;
        }
        Ok(PyScene {
            render,
            camera: Py::new(py, camera)?,
            ambient,
            lights: light_list.unbind(),
            objects: object_list.unbind(),
        })
    }

    /// The core scene, every list entry checked for its type.
    pub fn to_core(&self, py: Python<'_>) -> PyResult<Scene> {
        self.to_core_with_origins(py).map(|(scene, _)| scene)
    }

    /// The core scene checked by `validate::scene`, its errors naming the Python objects.
    pub fn to_core_checked(&self, py: Python<'_>) -> PyResult<Scene> {
        let (scene, origins) = self.to_core_with_origins(py)?;
        crate::file_materials::validate(&scene, &origins)?;
        Ok(scene)
    }

    /// The core scene and, for each core object, the Python object it is part of (an object
    /// drawn with its file's materials is one core object per material).
    fn to_core_with_origins(
        &self,
        py: Python<'_>,
    ) -> PyResult<(Scene, crate::file_materials::ObjectOrigins)> {
        let mut lights = Vec::new();
        for (i, item) in self.lights.bind(py).iter().enumerate() {
            let l = item.cast::<PyLight>().map_err(|_| {
                PyTypeError::new_err(format!(
                    "scene.lights[{i}] must be a litpipe.Light, got {}",
                    type_name(&item)
                ))
            })?;
            lights.push(l.try_borrow()?.inner);
        }
        let items = self.objects.bind(py);
        let (objects, origins) = crate::file_materials::ObjectOrigins::collect(
            items.iter().enumerate().map(|(i, item)| {
                let o = item.cast::<PyObject3d>().map_err(|_| {
                    PyTypeError::new_err(format!(
                        "scene.objects[{i}] must be a litpipe.Object, got {}",
                        type_name(&item)
                    ))
                })?;
                o.try_borrow()?.to_core_objects(py)
            }),
        )?;
        let scene = Scene {
            render: self.render.clone(),
            camera: self.camera.bind(py).try_borrow()?.to_core(),
            ambient: self.ambient,
            lights,
            objects,
        };
        Ok((scene, origins))
    }

    /// A Python scene from a parsed scene file, with the file's object information: one
    /// object per `[[objects]]` entry.
    fn from_loaded(
        py: Python<'_>,
        parsed: litpipe_io::scene_file::Parsed,
        infos: Vec<ObjectInfo>,
        base: &Path,
    ) -> PyResult<Self> {
        let mut materials: HashMap<String, Py<PyMaterial>> = HashMap::new();
        let mut meshes: HashMap<String, Py<PyMesh>> = HashMap::new();
        let objects = if infos.len() == parsed.sources.len() {
            let entries = infos.iter().zip(&parsed.sources).map(|(info, source)| {
                let key = format!("{} {:?}", info.mesh, info.params);
                let mesh = match meshes.get(&key) {
                    Some(m) => m.clone_ref(py),
                    None => {
                        let first = source.objects.start;
                        let m =
                            Py::new(py, mesh_from_info(info, base, &parsed.scene.objects[first]))?;
                        meshes.insert(key, m.clone_ref(py));
                        m
                    }
                };
                Ok(crate::file_materials::EntryInfo {
                    material: info.material.as_deref(),
                    mesh,
                    normals: info.normals,
                })
            });
            crate::file_materials::scene_objects(py, &parsed, entries, &mut materials)?
        } else {
            // The TOML did not read as the loader read it: every core object as arrays.
            let mut objects = Vec::with_capacity(parsed.scene.objects.len());
            for o in &parsed.scene.objects {
                objects.push(PyObject3d::new_unchecked(
                    Py::new(py, PyMesh::new(Source::Arrays, Some(o.mesh.clone())))?,
                    Some(Py::new(py, PyMaterial::from_core(o.material))?),
                    o.transform,
                    None,
                    Some(o.mesh.clone()),
                ));
            }
            objects
        };
        let core = parsed.scene;
        PyScene::new_parts(
            py,
            core.render,
            PyCamera::from_core(&core.camera),
            core.ambient,
            core.lights,
            objects,
        )
    }

    /// A framed scene whose one object shows `mesh` with the framing's normals (the framed
    /// objects are its parts, one per material of its file).
    fn from_framed(py: Python<'_>, framed: Scene, mesh: Py<PyMesh>) -> PyResult<Self> {
        let objects = crate::file_materials::framed_object(py, &framed.objects, mesh)?
            .into_iter()
            .collect();
        PyScene::new_parts(
            py,
            framed.render,
            PyCamera::from_core(&framed.camera),
            framed.ambient,
            framed.lights,
            objects,
        )
    }

    fn load_text(py: Python<'_>, text: &str, file: &Path, base: &Path) -> PyResult<Self> {
        let parsed =
            litpipe_io::scene_file::parse_detailed(text, file, base).map_err(errors::load)?;
        crate::file_materials::warn(py, &parsed.warnings)?;
        PyScene::from_loaded(py, parsed, object_infos(text), base)
    }
}

/// The mesh an object of a scene file names: a primitive (generated again only if its data is
/// asked for) or a file (read again only if its data is asked for).
pub(crate) fn mesh_from_info(info: &ObjectInfo, base: &Path, object: &Object) -> PyMesh {
    let name = &info.mesh;
    let is_file = name.contains('.') || name.contains('/') || name.contains('\\');
    if is_file {
        let path = base.join(name);
        let path = std::path::absolute(&path).unwrap_or(path);
        return PyMesh::new(Source::File(path), None);
    }
    let Ok(mut primitive) = Primitive::from_name(name) else {
        return PyMesh::new(Source::Arrays, Some(object.mesh.clone()));
    };
    for (k, v) in &info.params {
        if primitive.set(k, v.as_f64()).is_err() {
            return PyMesh::new(Source::Arrays, Some(object.mesh.clone()));
        }
    }
    let mut params = info.params.clone();
    crate::mesh::canonical_order(&primitive, &mut params);
    PyMesh::from_primitive(primitive, params)
}

#[pymethods]
impl PyScene {
    #[new]
    #[pyo3(signature = (*, width=None, height=None, shading=None, background=None, cull=None, two_sided=None, interpolation=None, specular=None, viewer=None, encoding=None, attenuate_specular=None, samples=None, alpha=None, camera=None, ambient=None, lights=None, objects=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        width: Option<&Bound<'_, PyAny>>,
        height: Option<&Bound<'_, PyAny>>,
        shading: Option<&Bound<'_, PyAny>>,
        background: Option<&Bound<'_, PyAny>>,
        cull: Option<&Bound<'_, PyAny>>,
        two_sided: Option<&Bound<'_, PyAny>>,
        interpolation: Option<&Bound<'_, PyAny>>,
        specular: Option<&Bound<'_, PyAny>>,
        viewer: Option<&Bound<'_, PyAny>>,
        encoding: Option<&Bound<'_, PyAny>>,
        attenuate_specular: Option<&Bound<'_, PyAny>>,
        samples: Option<&Bound<'_, PyAny>>,
        alpha: Option<&Bound<'_, PyAny>>,
        camera: Option<&Bound<'_, PyAny>>,
        ambient: Option<&Bound<'_, PyAny>>,
        lights: Option<&Bound<'_, PyAny>>,
        objects: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let settings = PyDict::new(py);
        for (k, v) in [
            ("width", width),
            ("height", height),
            ("shading", shading),
            ("background", background),
            ("cull", cull),
            ("two_sided", two_sided),
            ("interpolation", interpolation),
            ("specular", specular),
            ("viewer", viewer),
            ("encoding", encoding),
            ("attenuate_specular", attenuate_specular),
            ("samples", samples),
            ("alpha", alpha),
        ] {
            if let Some(v) = v {
                settings.set_item(k, v)?;
            }
        }
        let mut render = RenderSettings::default();
        apply_settings(&mut render, Some(&settings))?;
        let camera = match camera.filter(|c| !c.is_none()) {
            None => Py::new(py, PyCamera::from_core(&Camera::default()))?,
            Some(c) => c
                .cast::<PyCamera>()
                .map_err(|_| {
                    PyTypeError::new_err(format!(
                        "camera must be a litpipe.Camera, got {}",
                        type_name(c)
                    ))
                })?
                .clone()
                .unbind(),
        };
        let ambient = match ambient.filter(|a| !a.is_none()) {
            None => Scene::default().ambient,
            Some(a) => convert::vec3("ambient.intensity", a)?,
        };
        let check = Scene {
            ambient,
            ..Scene::default()
        };
        validate::scene(&check).map_err(errors::scene)?;
        Ok(PyScene {
            render,
            camera,
            ambient,
            lights: typed_list::<PyLight>(py, lights, "lights", "Light")?.unbind(),
            objects: typed_list::<PyObject3d>(py, objects, "objects", "Object")?.unbind(),
        })
    }

    /// Reads a TOML scene file. Raises FileNotFoundError, ValueError or TypeError with the
    /// CLI's one-line message (``file:line:column: message``).
    #[staticmethod]
    fn from_toml(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let text = std::fs::read_to_string(&path)
            .map_err(|e| errors::load(litpipe_io::LoadError::io(&path, &e)))?;
        let base = path.parent().unwrap_or(Path::new("")).to_path_buf();
        PyScene::load_text(py, &text, &path, &base)
    }

    /// Parses scene TOML from a string; mesh file paths are relative to ``base_dir`` (default:
    /// the current directory), and errors name the file ``"<string>"``.
    #[staticmethod]
    #[pyo3(signature = (text, base_dir=None))]
    fn parse_toml(py: Python<'_>, text: &str, base_dir: Option<PathBuf>) -> PyResult<Self> {
        let base = base_dir.unwrap_or_default();
        PyScene::load_text(py, text, Path::new("<string>"), &base)
    }

    /// The built-in default scene, the lecture's room (what ``litpipe render`` draws with no
    /// scene).
    #[staticmethod]
    fn room(py: Python<'_>) -> PyResult<Self> {
        PyScene::load_text(
            py,
            litpipe_io::ROOM_TOML,
            Path::new("<built-in room>"),
            Path::new(""),
        )
    }

    /// A scene that frames ``mesh`` automatically (a camera on its bounding sphere, a key and
    /// a fill light, a neutral material), as ``litpipe render MESH.obj`` does: the mesh keeps
    /// its own normals, and one without normals gets averaged normals split at creases
    /// sharper than 60 degrees. ``mesh`` is anything ``Object`` takes; ``settings`` are render
    /// settings (``width=``, ``shading=``, ...). Like the CLI's quick look it takes 4 samples
    /// per pixel unless ``samples=`` says otherwise.
    #[staticmethod]
    #[pyo3(signature = (mesh, **settings))]
    fn from_mesh(
        py: Python<'_>,
        mesh: &Bound<'_, PyAny>,
        settings: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mut render = quick_look_settings();
        apply_settings(&mut render, settings)?;
        let mesh = as_mesh(mesh)?;
        let base = mesh.get().core()?;
        let shown = if base.has_normals() {
            base
        } else {
            Arc::new(normals::with_creases(
                &base,
                NormalMode::Average,
                litpipe_io::QUICK_LOOK_CREASE_DEGREES,
            ))
        };
        let mut framed = match mesh.get().file_materials()? {
            // The file's materials, as the quick look of the file gives them.
            Some(materials) => litpipe_io::framing::frame_objects(
                crate::file_materials::quick_look_objects(&materials, shown),
                render,
                litpipe_io::framing::View::default(),
            ),
            None => litpipe_io::framing::frame_mesh(shown, render),
        };
        if let Some(m) = mesh.get().material {
            framed.objects.iter_mut().for_each(|o| o.material = m);
        }
        PyScene::from_framed(py, framed, mesh)
    }

    /// Reads what ``litpipe render PATH`` reads: a ``.toml`` scene, or a mesh file framed
    /// automatically (``litpipe_io::load_scene_or_mesh``). ``settings`` override the render
    /// settings as the CLI's flags do. A mesh file's quick look takes 4 samples per pixel
    /// unless ``samples=`` says otherwise, as the CLI's does; a scene file keeps its own
    /// ``render.samples`` (default 1).
    #[staticmethod]
    #[pyo3(signature = (path, **settings))]
    fn load(py: Python<'_>, path: PathBuf, settings: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let is_toml = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
        if is_toml {
            let mut scene = PyScene::from_toml(py, path)?;
            apply_settings(&mut scene.render, settings)?;
            return Ok(scene);
        }
        let mut render = quick_look_settings();
        apply_settings(&mut render, settings)?;
        let file = litpipe_io::mesh_file::load_file(&path).map_err(errors::load)?;
        crate::file_materials::warn(py, &file.warnings)?;
        let framed = litpipe_io::quick_look(&file, render, litpipe_io::framing::View::default());
        let mesh = Py::new(py, crate::file_materials::mesh_of_file(&path, file))?;
        PyScene::from_framed(py, framed, mesh)
    }

    /// Adds an object and returns it: ``scene.add(mesh, material, translate=..., rotate=...,
    /// scale=..., normals=...)`` with the arguments of ``Object``.
    #[pyo3(signature = (mesh, material=None, *, translate=None, rotate=None, scale=None, normals=None))]
    #[allow(clippy::too_many_arguments)]
    fn add(
        &self,
        py: Python<'_>,
        mesh: &Bound<'_, PyAny>,
        material: Option<&Bound<'_, PyAny>>,
        translate: Option<&Bound<'_, PyAny>>,
        rotate: Option<&Bound<'_, PyAny>>,
        scale: Option<&Bound<'_, PyAny>>,
        normals: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<PyObject3d>> {
        let object = Py::new(
            py,
            make_object(mesh, material, translate, rotate, scale, normals)?,
        )?;
        self.objects.bind(py).append(object.clone_ref(py))?;
        Ok(object)
    }

    /// Renders the scene.
    ///
    /// ``dtype="uint8"`` returns the encoded image, an ``(H, W, 3)`` ``litpipe.Image`` (a
    /// numpy array) exactly as the CLI writes it; ``dtype="float32"`` the unclamped linear
    /// intensities instead. With any of ``depth``, ``coverage``, ``position`` or ``normal``
    /// it returns a ``litpipe.Frame`` holding the image and those planes: depth ``(H, W)``
    /// float32 window depth in [0, 1] (1 where nothing was drawn), coverage ``(H, W)`` uint32,
    /// position and normal ``(H, W, 3)`` float32 in eye space. ``terms=True`` adds the
    /// equation's terms ``emission``, ``ambient``, ``diffuse``, ``specular`` as ``(H, W, 3)``
    /// float32 (they add up to the unclamped image), and ``light=K`` the diffuse plus specular
    /// contribution of light ``K`` as ``light``. With the ``alpha`` setting the image has a
    /// fourth channel, the frame's alpha plane (the fraction of the pixel's samples a
    /// triangle covers, straight alpha, as the CLI's RGBA PNG): ``(H, W, 4)`` uint8 RGBA, or
    /// with ``dtype="float32"`` ``(H, W, 4)`` float32 with the alpha in 0..1 (``alpha / 255``
    /// of the byte). ``threads=0`` uses every core;
    /// the image is the same for every count. The GIL is released while rendering.
    #[pyo3(signature = (dtype=None, *, depth=false, coverage=false, position=false, normal=false, terms=false, light=None, threads=None))]
    #[allow(clippy::too_many_arguments)]
    fn render(
        &self,
        py: Python<'_>,
        dtype: Option<&Bound<'_, PyAny>>,
        depth: bool,
        coverage: bool,
        position: bool,
        normal: bool,
        terms: bool,
        light: Option<&Bound<'_, PyAny>>,
        threads: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<PyAny>> {
        let float = match dtype {
            Some(d) if !d.is_none() => output::parse_dtype(d)?,
            _ => false,
        };
        let threads = match threads {
            Some(t) if !t.is_none() => convert::integer("threads", t, 0, 4096)? as usize,
            _ => 0,
        };
        let light = match light {
            Some(k) if !k.is_none() => {
                Some(convert::integer("light", k, 0, u32::MAX as i64)? as usize)
            }
            _ => None,
        };
        let scene = self.to_core_checked(py)?;
        let outputs = Outputs {
            linear: float,
            depth,
            coverage,
            position,
            normal,
            terms,
            light,
        };
        let frame = render_core(py, scene, outputs, threads)?;
        output::frame_to_python(py, frame, outputs)
    }

    /// The rendered image as PNG bytes, for Jupyter.
    fn _repr_png_<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let scene = self.to_core_checked(py)?;
        let frame = render_core(py, scene, Outputs::default(), 0)?;
        let png = if frame.alpha.is_some() {
            litpipe_io::image::encode_png_rgba(frame.width, frame.height, &frame.rgba())
        } else {
            litpipe_io::image::encode_png(frame.width, frame.height, &frame.color)
        }
        .map_err(|e| PyRuntimeError::new_err(format!("PNG encoding failed: {e}")))?;
        Ok(PyBytes::new(py, &png))
    }

    /// The scene as TOML text in the scene contract's format.
    ///
    /// Primitives are written as primitives (``mesh = "sphere"`` with their parameters) and
    /// mesh files as their paths. A mesh built from arrays has no file: with ``path`` given,
    /// the scene is written there (atomically) and each array mesh as an OBJ file next to it
    /// (``<stem>.mesh<k>.obj``); without ``path`` such a scene raises ValueError.
    #[pyo3(signature = (path=None))]
    fn to_toml(&self, py: Python<'_>, path: Option<PathBuf>) -> PyResult<String> {
        crate::toml_out::write(py, self, path.as_deref())
    }

    /// A copy with its own settings, camera and lists (the lights and objects in them are
    /// shared).
    fn copy(&self, py: Python<'_>) -> PyResult<Self> {
        let camera = self.camera.bind(py).try_borrow()?.clone();
        Ok(PyScene {
            render: self.render.clone(),
            camera: Py::new(py, camera)?,
            ambient: self.ambient,
            lights: PyList::new(py, self.lights.bind(py).iter())?.unbind(),
            objects: PyList::new(py, self.objects.bind(py).iter())?.unbind(),
        })
    }

    fn __copy__(&self, py: Python<'_>) -> PyResult<Self> {
        self.copy(py)
    }

    /// The camera (shared: editing it changes the scene).
    #[getter]
    fn get_camera(&self, py: Python<'_>) -> Py<PyCamera> {
        self.camera.clone_ref(py)
    }
    #[setter]
    fn set_camera(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.camera = v
            .cast::<PyCamera>()
            .map_err(|_| {
                PyTypeError::new_err(format!(
                    "camera must be a litpipe.Camera, got {}",
                    type_name(v)
                ))
            })?
            .clone()
            .unbind();
        Ok(())
    }
    /// The lights, a Python list of ``Light`` (append to it freely).
    #[getter]
    fn get_lights(&self, py: Python<'_>) -> Py<PyList> {
        self.lights.clone_ref(py)
    }
    #[setter]
    fn set_lights(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.lights = typed_list::<PyLight>(v.py(), Some(v), "lights", "Light")?.unbind();
        Ok(())
    }
    /// The objects, a Python list of ``Object``.
    #[getter]
    fn get_objects(&self, py: Python<'_>) -> Py<PyList> {
        self.objects.clone_ref(py)
    }
    #[setter]
    fn set_objects(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.objects = typed_list::<PyObject3d>(v.py(), Some(v), "objects", "Object")?.unbind();
        Ok(())
    }

    /// Equal when they render the same: same settings, camera, lights, materials, transforms
    /// and meshes (with their normals applied).
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> PyResult<bool> {
        let py = other.py();
        Ok(match other.cast::<PyScene>() {
            Ok(o) => self.to_core(py)? == o.try_borrow()?.to_core(py)?,
            Err(_) => false,
        })
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "<litpipe.Scene {}x{} {}, {} lights, {} objects>",
            self.render.width,
            self.render.height,
            self.get_shading(),
            self.lights.bind(py).len(),
            self.objects.bind(py).len()
        )
    }
}

/// Renders with the GIL released; a panic in the core becomes a RuntimeError.
pub fn render_core(
    py: Python<'_>,
    scene: Scene,
    outputs: Outputs,
    threads: usize,
) -> PyResult<litpipe::Frame> {
    let renderer = renderer(threads)?;
    let result = py.detach(move || {
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            renderer.render_with(&scene, outputs)
        }))
    });
    match result {
        Ok(Ok(frame)) => Ok(frame),
        Ok(Err(e)) => Err(errors::render(e)),
        Err(payload) => Err(errors::panic(payload)),
    }
}

py_fields! { PyScene {
    /// Ia, the one ambient light (linear RGB): the ``[ambient]`` table's ``intensity``.
    get_ambient, set_ambient: Vector(ambient) "ambient.intensity";
} }

py_fields! { PyScene, settings in render {
    /// Image width in pixels, 1..=16384.
    get_width, set_width: Count(render.width) "width";
    /// Image height in pixels, 1..=16384.
    get_height, set_height: Count(render.height) "height";
    /// ``"flat"``, ``"gouraud"`` or ``"phong"``.
    get_shading, set_shading: Name(render.shading) "shading";
    /// Linear RGB of pixels no triangle covers.
    get_background, set_background: Vector(render.background) "background";
    /// ``"back"``, ``"front"`` or ``"none"``.
    get_cull, set_cull: Name(render.cull) "cull";
    /// Whether back-facing fragments are lit with -N.
    get_two_sided, set_two_sided: Flag(render.two_sided) "two_sided";
    /// ``"perspective"`` (correct) or ``"screen"`` (the lecture's artifact).
    get_interpolation, set_interpolation: Name(render.interpolation) "interpolation";
    /// ``"phong"`` ((R.V)^n) or ``"blinn"`` ((N.H)^n).
    get_specular, set_specular: Name(render.specular) "specular";
    /// ``"local"`` or ``"infinite"``.
    get_viewer, set_viewer: Name(render.viewer) "viewer";
    /// ``"linear"`` or ``"srgb"``.
    get_encoding, set_encoding: Name(render.encoding) "encoding";
    /// Whether f_att scales the specular term too (True) or only the diffuse (the lecture).
    get_attenuate_specular, set_attenuate_specular: Flag(render.attenuate_specular) "attenuate_specular";
    /// Samples per pixel: 1, 2, 4, 8 or 16 (anti-aliasing; the pixel is the mean of its
    /// samples in linear light).
    get_samples, set_samples: Count(render.samples) "samples";
    /// Whether the image has an alpha channel: the fraction of the pixel's samples that a
    /// triangle covers (straight alpha: the colour is not premultiplied).
    get_alpha, set_alpha: Flag(render.alpha) "alpha";
} }
