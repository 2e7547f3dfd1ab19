//! `litpipe.Camera`, `Light`, `Material`, `Object` and `Scene`: the scene contract's tables as
//! Python classes with keyword arguments named like the TOML keys. They only convert: every
//! value is checked by the core's `validate::scene`, and rendering is the core's `Renderer`.

use crate::convert::{self, ProjectionKind, type_name};
use crate::errors;
use crate::mesh::{Param, PyMesh, Source, as_mesh};
use crate::output;
use litpipe::glam::Vec3;
use litpipe::primitives::Primitive;
use litpipe::{
    Camera, Light, LightKind, Material, Mesh, NormalMode, Object, Outputs, Projection,
    RenderSettings, Renderer, Scene, Transform, normals, validate,
};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

// ---------------------------------------------------------------------------------------------
// Camera

/// A look-at camera: the ``[camera]`` table.
///
/// ``Camera(eye=(0, 1, 5), target=(0, 0, 0), up=(0, 1, 0), projection="perspective",
/// fov_y=45.0, height=2.0, near=0.1, far=100.0)``; ``fov_y`` (degrees, vertical) applies to
/// perspective cameras, ``height`` (world units) to orthographic ones.
#[pyclass(name = "Camera", module = "litpipe")]
#[derive(Clone)]
pub struct PyCamera {
    eye: Vec3,
    target: Vec3,
    up: Vec3,
    projection: ProjectionKind,
    fov_y: f32,
    height: f32,
    near: f32,
    far: f32,
}

impl PyCamera {
    pub fn to_core(&self) -> Camera {
        Camera {
            eye: self.eye,
            target: self.target,
            up: self.up,
            projection: match self.projection {
                ProjectionKind::Perspective => Projection::Perspective { fov_y: self.fov_y },
                ProjectionKind::Orthographic => Projection::Orthographic {
                    height: self.height,
                },
            },
            near: self.near,
            far: self.far,
        }
    }

    pub fn from_core(c: &Camera) -> Self {
        let (projection, fov_y, height) = match c.projection {
            Projection::Perspective { fov_y } => (ProjectionKind::Perspective, fov_y, 2.0),
            Projection::Orthographic { height } => (ProjectionKind::Orthographic, 45.0, height),
        };
        PyCamera {
            eye: c.eye,
            target: c.target,
            up: c.up,
            projection,
            fov_y,
            height,
            near: c.near,
            far: c.far,
        }
    }
}

#[pymethods]
impl PyCamera {
    #[new]
    #[pyo3(signature = (*, eye=None, target=None, up=None, projection=None, fov_y=None, height=None, near=None, far=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        eye: Option<&Bound<'_, PyAny>>,
        target: Option<&Bound<'_, PyAny>>,
        up: Option<&Bound<'_, PyAny>>,
        projection: Option<&Bound<'_, PyAny>>,
        fov_y: Option<&Bound<'_, PyAny>>,
        height: Option<&Bound<'_, PyAny>>,
        near: Option<&Bound<'_, PyAny>>,
        far: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let mut c = PyCamera::from_core(&Camera::default());
        if let Some(v) = eye {
            c.eye = convert::vec3("camera.eye", v)?;
        }
        if let Some(v) = target {
            c.target = convert::vec3("camera.target", v)?;
        }
        if let Some(v) = up {
            c.up = convert::vec3("camera.up", v)?;
        }
        if let Some(v) = projection {
            c.projection = convert::parse_name("camera.projection", v, convert::PROJECTION)?;
        }
        match c.projection {
            ProjectionKind::Perspective if height.is_some() => {
                return Err(PyValueError::new_err(
                    "camera.height: applies to orthographic cameras only; a perspective camera takes fov_y",
                ));
            }
            ProjectionKind::Orthographic if fov_y.is_some() => {
                return Err(PyValueError::new_err(
                    "camera.fov_y: applies to perspective cameras only; an orthographic camera takes height",
                ));
            }
            _ => {}
        }
        if let Some(v) = fov_y {
            c.fov_y = convert::float("camera.fov_y", v)?;
        }
        if let Some(v) = height {
            c.height = convert::float("camera.height", v)?;
        }
        if let Some(v) = near {
            c.near = convert::float("camera.near", v)?;
        }
        if let Some(v) = far {
            c.far = convert::float("camera.far", v)?;
        }
        let scene = Scene {
            camera: c.to_core(),
            ..Scene::default()
        };
        validate::scene(&scene).map_err(errors::scene)?;
        Ok(c)
    }

    /// A copy of this camera.
    fn copy(&self) -> Self {
        self.clone()
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> PyResult<bool> {
        Ok(match other.cast::<PyCamera>() {
            Ok(o) => self.to_core() == o.try_borrow()?.to_core(),
            Err(_) => false,
        })
    }

    fn __repr__(&self) -> String {
        let lens = match self.projection {
            ProjectionKind::Perspective => format!("fov_y={}", self.fov_y),
            ProjectionKind::Orthographic => format!("height={}", self.height),
        };
        format!(
            "Camera(eye={:?}, target={:?}, up={:?}, projection=\"{}\", {lens}, near={}, far={})",
            self.eye.to_array(),
            self.target.to_array(),
            self.up.to_array(),
            self.get_projection(),
            self.near,
            self.far
        )
    }
}

py_fields! { PyCamera {
    /// The eye position, world space.
    get_eye, set_eye: Vector(eye) "camera.eye";
    /// The point looked at, world space.
    get_target, set_target: Vector(target) "camera.target";
    /// The up direction, world space.
    get_up, set_up: Vector(up) "camera.up";
    /// ``"perspective"`` or ``"orthographic"``.
    get_projection, set_projection: Name(projection) "camera.projection";
    /// Vertical field of view in degrees (perspective).
    get_fov_y, set_fov_y: Float(fov_y) "camera.fov_y";
    /// Height of the view in world units (orthographic).
    get_height, set_height: Float(height) "camera.height";
    /// Distance to the near plane, > 0.
    get_near, set_near: Float(near) "camera.near";
    /// Distance to the far plane, > near.
    get_far, set_far: Float(far) "camera.far";
} }

// ---------------------------------------------------------------------------------------------
// Light

/// A light: one ``[[lights]]`` entry. Build one with ``Light.point``, ``Light.directional``,
/// ``Light.spot`` or ``Light(kind, ...)`` with the TOML keys.
///
/// ``intensity`` sets both the diffuse (Id) and specular (Is) intensities; ``diffuse`` and
/// ``specular`` override them. Intensities are linear RGB and may exceed 1.
#[pyclass(name = "Light", module = "litpipe")]
#[derive(Clone)]
pub struct PyLight {
    pub inner: Light,
}

fn kind_name(k: &LightKind) -> &'static str {
    match k {
        LightKind::Point { .. } => "point",
        LightKind::Directional { .. } => "directional",
        LightKind::Spot { .. } => "spot",
    }
}

#[allow(clippy::too_many_arguments)]
fn build_light(
    kind: &str,
    position: Option<&Bound<'_, PyAny>>,
    direction: Option<&Bound<'_, PyAny>>,
    intensity: Option<&Bound<'_, PyAny>>,
    diffuse: Option<&Bound<'_, PyAny>>,
    specular: Option<&Bound<'_, PyAny>>,
    attenuation: Option<&Bound<'_, PyAny>>,
    cutoff: Option<&Bound<'_, PyAny>>,
    exponent: Option<&Bound<'_, PyAny>>,
) -> PyResult<Light> {
    let kind = convert::lookup(
        "light.kind",
        kind,
        &[("point", 0u8), ("directional", 1), ("spot", 2)],
    )?;
    let kind_text = ["point", "directional", "spot"][kind as usize];
    let forbid = |present: bool, field: &str| -> PyResult<()> {
        if present {
            Err(PyValueError::new_err(format!(
                "light.{field}: a {kind_text} light has no `{field}`"
            )))
        } else {
            Ok(())
        }
    };
    let need = |v: Option<&Bound<'_, PyAny>>, field: &str| -> PyResult<Vec3> {
        match v {
            Some(v) if !v.is_none() => convert::vec3(&format!("light.{field}"), v),
            _ => Err(PyValueError::new_err(format!(
                "light: a {kind_text} light needs `{field}`"
            ))),
        }
    };
    let opt3 = |v: Option<&Bound<'_, PyAny>>, field: &str| -> PyResult<Option<Vec3>> {
        match v {
            Some(v) if !v.is_none() => Ok(Some(convert::vec3(&format!("light.{field}"), v)?)),
            _ => Ok(None),
        }
    };
    let present = |v: Option<&Bound<'_, PyAny>>| v.is_some_and(|v| !v.is_none());
    let intensity = opt3(intensity, "intensity")?.unwrap_or(Vec3::ONE);
    let abc = opt3(attenuation, "attenuation")?.map_or([1.0, 0.0, 0.0], |v| v.to_array());
    let kind = match kind {
        0 => {
            forbid(present(direction), "direction")?;
            forbid(present(cutoff), "cutoff")?;
            forbid(present(exponent), "exponent")?;
            LightKind::Point {
                position: need(position, "position")?,
                attenuation: abc,
            }
        }
        1 => {
            forbid(present(position), "position")?;
            forbid(present(attenuation), "attenuation")?;
            forbid(present(cutoff), "cutoff")?;
            forbid(present(exponent), "exponent")?;
            LightKind::Directional {
                direction: need(direction, "direction")?,
            }
        }
        _ => LightKind::Spot {
            position: need(position, "position")?,
            direction: need(direction, "direction")?,
            cutoff: match cutoff {
                Some(v) if !v.is_none() => convert::float("light.cutoff", v)?,
                _ => 30.0,
            },
            exponent: match exponent {
                Some(v) if !v.is_none() => convert::float("light.exponent", v)?,
                _ => 0.0,
            },
            attenuation: abc,
        },
    };
    let light = Light {
        kind,
        diffuse: opt3(diffuse, "diffuse")?.unwrap_or(intensity),
        specular: opt3(specular, "specular")?.unwrap_or(intensity),
    };
    check_light(&light)?;
    Ok(light)
}

fn check_light(light: &Light) -> PyResult<()> {
    let scene = Scene {
        lights: vec![*light],
        ..Scene::default()
    };
    validate::scene(&scene).map_err(|e| errors::scene_as(e, "lights[0]", "light"))
}

impl PyLight {
    fn no_field(&self, field: &str) -> PyErr {
        PyValueError::new_err(format!(
            "light.{field}: a {} light has no `{field}`",
            kind_name(&self.inner.kind)
        ))
    }
}

#[pymethods]
impl PyLight {
    #[new]
    #[pyo3(signature = (kind, *, position=None, direction=None, intensity=None, diffuse=None, specular=None, attenuation=None, cutoff=None, exponent=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        kind: &str,
        position: Option<&Bound<'_, PyAny>>,
        direction: Option<&Bound<'_, PyAny>>,
        intensity: Option<&Bound<'_, PyAny>>,
        diffuse: Option<&Bound<'_, PyAny>>,
        specular: Option<&Bound<'_, PyAny>>,
        attenuation: Option<&Bound<'_, PyAny>>,
        cutoff: Option<&Bound<'_, PyAny>>,
        exponent: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        Ok(PyLight {
            inner: build_light(
                kind,
                position,
                direction,
                intensity,
                diffuse,
                specular,
                attenuation,
                cutoff,
                exponent,
            )?,
        })
    }

    /// A point light at ``position`` (world space); ``f_att = 1 / (a + b d + c d^2)`` with
    /// ``attenuation = (a, b, c)``, default ``(1, 0, 0)``.
    #[staticmethod]
    #[pyo3(signature = (position, *, intensity=None, diffuse=None, specular=None, attenuation=None))]
    fn point(
        position: &Bound<'_, PyAny>,
        intensity: Option<&Bound<'_, PyAny>>,
        diffuse: Option<&Bound<'_, PyAny>>,
        specular: Option<&Bound<'_, PyAny>>,
        attenuation: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        Ok(PyLight {
            inner: build_light(
                "point",
                Some(position),
                None,
                intensity,
                diffuse,
                specular,
                attenuation,
                None,
                None,
            )?,
        })
    }

    /// A light at infinity travelling along ``direction`` (so ``L = -normalize(direction)``).
    #[staticmethod]
    #[pyo3(signature = (direction, *, intensity=None, diffuse=None, specular=None))]
    fn directional(
        direction: &Bound<'_, PyAny>,
        intensity: Option<&Bound<'_, PyAny>>,
        diffuse: Option<&Bound<'_, PyAny>>,
        specular: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        Ok(PyLight {
            inner: build_light(
                "directional",
                None,
                Some(direction),
                intensity,
                diffuse,
                specular,
                None,
                None,
                None,
            )?,
        })
    }

    /// A spot light at ``position`` shining along ``direction``; ``cutoff`` is the cone's
    /// half-angle in degrees (default 30), ``exponent`` the falloff ``max(0, -L.D)^exponent``
    /// (default 0).
    #[staticmethod]
    #[pyo3(signature = (position, direction, *, cutoff=None, exponent=None, intensity=None, diffuse=None, specular=None, attenuation=None))]
    #[allow(clippy::too_many_arguments)]
    fn spot(
        position: &Bound<'_, PyAny>,
        direction: &Bound<'_, PyAny>,
        cutoff: Option<&Bound<'_, PyAny>>,
        exponent: Option<&Bound<'_, PyAny>>,
        intensity: Option<&Bound<'_, PyAny>>,
        diffuse: Option<&Bound<'_, PyAny>>,
        specular: Option<&Bound<'_, PyAny>>,
        attenuation: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        Ok(PyLight {
            inner: build_light(
                "spot",
                Some(position),
                Some(direction),
                intensity,
                diffuse,
                specular,
                attenuation,
                cutoff,
                exponent,
            )?,
        })
    }

    /// ``"point"``, ``"directional"`` or ``"spot"``.
    #[getter]
    fn kind(&self) -> &'static str {
        kind_name(&self.inner.kind)
    }

    /// World-space position (point and spot lights), else None.
    #[getter]
    fn get_position(&self) -> Option<(f64, f64, f64)> {
        match self.inner.kind {
            LightKind::Point { position, .. } | LightKind::Spot { position, .. } => {
                Some(convert::tuple3(position))
            }
            LightKind::Directional { .. } => None,
        }
    }
    #[setter]
    fn set_position(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        let p = convert::vec3("light.position", v)?;
        match &mut self.inner.kind {
            LightKind::Point { position, .. } | LightKind::Spot { position, .. } => *position = p,
            LightKind::Directional { .. } => return Err(self.no_field("position")),
        }
        Ok(())
    }

    /// Direction of travel (directional and spot lights), else None.
    #[getter]
    fn get_direction(&self) -> Option<(f64, f64, f64)> {
        match self.inner.kind {
            LightKind::Directional { direction } | LightKind::Spot { direction, .. } => {
                Some(convert::tuple3(direction))
            }
            LightKind::Point { .. } => None,
        }
    }
    #[setter]
    fn set_direction(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        let d = convert::vec3("light.direction", v)?;
        match &mut self.inner.kind {
            LightKind::Directional { direction } | LightKind::Spot { direction, .. } => {
                *direction = d
            }
            LightKind::Point { .. } => return Err(self.no_field("direction")),
        }
        Ok(())
    }

    /// ``(a, b, c)`` of ``f_att = 1 / (a + b d + c d^2)`` (point and spot lights), else None.
    #[getter]
    fn get_attenuation(&self) -> Option<(f64, f64, f64)> {
        match self.inner.kind {
            LightKind::Point { attenuation, .. } | LightKind::Spot { attenuation, .. } => {
                Some(convert::tuple3(Vec3::from_array(attenuation)))
            }
            LightKind::Directional { .. } => None,
        }
    }
    #[setter]
    fn set_attenuation(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        let a = convert::vec3("light.attenuation", v)?.to_array();
        match &mut self.inner.kind {
            LightKind::Point { attenuation, .. } | LightKind::Spot { attenuation, .. } => {
                *attenuation = a
            }
            LightKind::Directional { .. } => return Err(self.no_field("attenuation")),
        }
        Ok(())
    }

    /// The cone's half-angle in degrees (spot lights), else None.
    #[getter]
    fn get_cutoff(&self) -> Option<f32> {
        match self.inner.kind {
            LightKind::Spot { cutoff, .. } => Some(cutoff),
            _ => None,
        }
    }
    #[setter]
    fn set_cutoff(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        let c = convert::float("light.cutoff", v)?;
        match &mut self.inner.kind {
            LightKind::Spot { cutoff, .. } => *cutoff = c,
            _ => return Err(self.no_field("cutoff")),
        }
        Ok(())
    }

    /// The spot falloff exponent (spot lights), else None.
    #[getter]
    fn get_exponent(&self) -> Option<f32> {
        match self.inner.kind {
            LightKind::Spot { exponent, .. } => Some(exponent),
            _ => None,
        }
    }
    #[setter]
    fn set_exponent(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        let x = convert::float("light.exponent", v)?;
        match &mut self.inner.kind {
            LightKind::Spot { exponent, .. } => *exponent = x,
            _ => return Err(self.no_field("exponent")),
        }
        Ok(())
    }

    /// A copy of this light.
    fn copy(&self) -> Self {
        self.clone()
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> PyResult<bool> {
        Ok(match other.cast::<PyLight>() {
            Ok(o) => self.inner == o.try_borrow()?.inner,
            Err(_) => false,
        })
    }

    fn __repr__(&self) -> String {
        let l = &self.inner;
        let geometry = match l.kind {
            LightKind::Point {
                position,
                attenuation,
            } => format!(
                "point({:?}, attenuation={attenuation:?}",
                position.to_array()
            ),
            LightKind::Directional { direction } => {
                format!("directional({:?}", direction.to_array())
            }
            LightKind::Spot {
                position,
                direction,
                cutoff,
                exponent,
                attenuation,
            } => format!(
                "spot({:?}, {:?}, cutoff={cutoff}, exponent={exponent}, attenuation={attenuation:?}",
                position.to_array(),
                direction.to_array()
            ),
        };
        format!(
            "Light.{geometry}, diffuse={:?}, specular={:?})",
            l.diffuse.to_array(),
            l.specular.to_array()
        )
    }
}

py_fields! { PyLight {
    /// Id, the diffuse intensity (linear RGB).
    get_diffuse, set_diffuse: Vector(inner.diffuse) "light.diffuse";
    /// Is, the specular intensity (linear RGB).
    get_specular, set_specular: Vector(inner.specular) "light.specular";
} }

// ---------------------------------------------------------------------------------------------
// Material

/// The lecture's material: object colours Oa, Od, Os, coefficients ka, kd, ks, exponent n
/// (``shininess``) and an emission E. One ``[materials.NAME]`` table.
///
/// ``color`` sets Oa and Od; ``ambient_color`` and ``diffuse_color`` override them. Defaults:
/// color 0.8 grey, white ``specular_color``, no emission, ka 0.1, kd 0.7, ks 0.5, shininess 32.
/// ``name`` is the table name ``Scene.to_toml`` writes (optional).
#[pyclass(name = "Material", module = "litpipe")]
#[derive(Clone)]
pub struct PyMaterial {
    pub inner: Material,
    pub name: Option<String>,
}

fn check_material(m: &Material) -> PyResult<()> {
    let scene = Scene {
        objects: vec![Object {
            mesh: Arc::new(Mesh::default()),
            material: *m,
            transform: Transform::default(),
        }],
        ..Scene::default()
    };
    validate::scene(&scene).map_err(|e| errors::scene_as(e, "objects[0].material", "material"))
}

impl PyMaterial {
    /// A material with these values and no name.
    pub fn from_core(inner: Material) -> Self {
        PyMaterial { inner, name: None }
    }
}

#[pymethods]
impl PyMaterial {
    #[new]
    #[pyo3(signature = (color=None, *, ambient_color=None, diffuse_color=None, specular_color=None, emission=None, ka=None, kd=None, ks=None, shininess=None, name=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        color: Option<&Bound<'_, PyAny>>,
        ambient_color: Option<&Bound<'_, PyAny>>,
        diffuse_color: Option<&Bound<'_, PyAny>>,
        specular_color: Option<&Bound<'_, PyAny>>,
        emission: Option<&Bound<'_, PyAny>>,
        ka: Option<&Bound<'_, PyAny>>,
        kd: Option<&Bound<'_, PyAny>>,
        ks: Option<&Bound<'_, PyAny>>,
        shininess: Option<&Bound<'_, PyAny>>,
        name: Option<String>,
    ) -> PyResult<Self> {
        let mut m = Material::default();
        if let Some(v) = color.filter(|v| !v.is_none()) {
            let c = convert::vec3("material.color", v)?;
            m.ambient_color = c;
            m.diffuse_color = c;
        }
        if let Some(v) = ambient_color.filter(|v| !v.is_none()) {
            m.ambient_color = convert::vec3("material.ambient_color", v)?;
        }
        if let Some(v) = diffuse_color.filter(|v| !v.is_none()) {
            m.diffuse_color = convert::vec3("material.diffuse_color", v)?;
        }
        if let Some(v) = specular_color.filter(|v| !v.is_none()) {
            m.specular_color = convert::vec3("material.specular_color", v)?;
        }
        if let Some(v) = emission.filter(|v| !v.is_none()) {
            m.emission = convert::vec3("material.emission", v)?;
        }
        if let Some(v) = ka.filter(|v| !v.is_none()) {
            m.ka = convert::float("material.ka", v)?;
        }
        if let Some(v) = kd.filter(|v| !v.is_none()) {
            m.kd = convert::float("material.kd", v)?;
        }
        if let Some(v) = ks.filter(|v| !v.is_none()) {
            m.ks = convert::float("material.ks", v)?;
        }
        if let Some(v) = shininess.filter(|v| !v.is_none()) {
            m.shininess = convert::float("material.shininess", v)?;
        }
        check_material(&m)?;
        Ok(PyMaterial { inner: m, name })
    }

    /// Od, the diffuse colour; setting it sets Oa and Od, like the TOML key.
    #[getter]
    fn get_color(&self) -> (f64, f64, f64) {
        convert::tuple3(self.inner.diffuse_color)
    }
    #[setter]
    fn set_color(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        let c = convert::vec3("material.color", v)?;
        self.inner.ambient_color = c;
        self.inner.diffuse_color = c;
        Ok(())
    }
    /// The table name ``Scene.to_toml`` writes, or None for a generated one.
    #[getter]
    fn get_name(&self) -> Option<String> {
        self.name.clone()
    }
    #[setter]
    fn set_name(&mut self, name: Option<String>) {
        self.name = name;
    }

    /// A copy of this material.
    fn copy(&self) -> Self {
        self.clone()
    }

    /// Equal when every colour and coefficient is; the name is not compared.
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> PyResult<bool> {
        Ok(match other.cast::<PyMaterial>() {
            Ok(o) => self.inner == o.try_borrow()?.inner,
            Err(_) => false,
        })
    }

    fn __repr__(&self) -> String {
        let m = &self.inner;
        let name = self
            .name
            .as_ref()
            .map_or(String::new(), |n| format!(", name={n:?}"));
        format!(
            "Material(ambient_color={:?}, diffuse_color={:?}, specular_color={:?}, emission={:?}, ka={}, kd={}, ks={}, shininess={}{name})",
            m.ambient_color.to_array(),
            m.diffuse_color.to_array(),
            m.specular_color.to_array(),
            m.emission.to_array(),
            m.ka,
            m.kd,
            m.ks,
            m.shininess
        )
    }
}

py_fields! { PyMaterial {
    /// Oa, the ambient colour.
    get_ambient_color, set_ambient_color: Vector(inner.ambient_color) "material.ambient_color";
    /// Od, the diffuse colour.
    get_diffuse_color, set_diffuse_color: Vector(inner.diffuse_color) "material.diffuse_color";
    /// Os, the specular colour.
    get_specular_color, set_specular_color: Vector(inner.specular_color) "material.specular_color";
    /// E, the emission.
    get_emission, set_emission: Vector(inner.emission) "material.emission";
    /// The coefficient of ambient reflection.
    get_ka, set_ka: Float(inner.ka) "material.ka";
    /// The coefficient of diffuse reflection.
    get_kd, set_kd: Float(inner.kd) "material.kd";
    /// The coefficient of specular reflection.
    get_ks, set_ks: Float(inner.ks) "material.ks";
    /// The specular exponent n.
    get_shininess, set_shininess: Float(inner.shininess) "material.shininess";
} }

// ---------------------------------------------------------------------------------------------
// Object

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

fn check_transform(t: &Transform) -> PyResult<()> {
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

fn as_material(py: Python<'_>, obj: Option<&Bound<'_, PyAny>>) -> PyResult<Py<PyMaterial>> {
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

fn parse_normals(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<NormalMode>> {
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
fn make_object(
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
// Scene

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

const SETTINGS: &str = "width, height, shading, background, cull, two_sided, interpolation, specular, viewer, encoding, attenuate_specular, samples, alpha";

/// Samples per pixel of a mesh's quick look (`Scene.load` of a mesh file, `Scene.from_mesh`),
/// as the CLI's quick look (`QUICK_LOOK_SAMPLES` in crates/litpipe-cli/src/main.rs).
pub const QUICK_LOOK_SAMPLES: u32 = 4;

/// `render.samples`: 1, 2, 4, 8 or 16, with the scene file's message otherwise.
fn sample_count(path: &str, v: &Bound<'_, PyAny>) -> PyResult<u32> {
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
fn quick_look_settings() -> RenderSettings {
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

fn typed_list<'py, T: pyo3::PyTypeCheck>(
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

fn renderer(threads: usize) -> PyResult<Arc<Renderer>> {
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
struct ObjectInfo {
    mesh: String,
    params: Vec<(String, Param)>,
    normals: Option<NormalMode>,
    material: Option<String>,
}

const OBJECT_KEYS: [&str; 6] = [
    "mesh",
    "material",
    "translate",
    "rotate",
    "scale",
    "normals",
];

fn object_infos(source: &str) -> Vec<ObjectInfo> {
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
fn mesh_from_info(info: &ObjectInfo, base: &Path, object: &Object) -> PyMesh {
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
