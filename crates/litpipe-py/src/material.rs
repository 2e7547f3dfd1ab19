//! `litpipe.Material`: one ``[materials.NAME]`` table as a Python class.

use crate::convert;
use crate::errors;
use litpipe::{Material, Mesh, Object, Scene, Transform, validate};
use pyo3::prelude::*;
use std::sync::Arc;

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

pub(crate) fn check_material(m: &Material) -> PyResult<()> {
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
