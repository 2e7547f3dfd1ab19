//! `litpipe.Camera`: the ``[camera]`` table as a Python class.

use crate::convert::{self, ProjectionKind};
use crate::errors;
use litpipe::glam::Vec3;
use litpipe::{Camera, Projection, Scene, validate};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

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
