//! `litpipe.Light`: one ``[[lights]]`` entry as a Python class.

use crate::convert;
use crate::errors;
use litpipe::glam::Vec3;
use litpipe::{Light, LightKind, Scene, validate};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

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

pub(crate) fn kind_name(k: &LightKind) -> &'static str {
    match k {
        LightKind::Point { .. } => "point",
        LightKind::Directional { .. } => "directional",
        LightKind::Spot { .. } => "spot",
    }
}

#[allow(clippy::too_many_arguments)]
pub(crate) fn build_light(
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

pub(crate) fn check_light(light: &Light) -> PyResult<()> {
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
