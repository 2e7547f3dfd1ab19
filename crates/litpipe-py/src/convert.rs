//! Python values to Rust values and back, with the errors a Python user expects: `TypeError`
//! for a value of the wrong type, `ValueError` for a value of the right type that is not
//! allowed, each naming the parameter by its scene-contract key (`render.width`, `camera.eye`).

use litpipe::glam::Vec3;
use litpipe::{
    Cull, Encoding, Interpolation, NormalMode, Shading, SpecularModel, Viewer,
    scene::MAX_IMAGE_SIDE,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyByteArray, PyBytes, PyInt, PyString};

/// The Python type name of `obj`, for messages.
pub fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "object".to_string())
}

fn is_text(obj: &Bound<'_, PyAny>) -> bool {
    obj.is_instance_of::<PyString>()
        || obj.is_instance_of::<PyBytes>()
        || obj.is_instance_of::<PyByteArray>()
}

/// A number (int or float, also numpy scalars); bools are accepted as 0 and 1.
pub fn number(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<f64> {
    if is_text(obj) || obj.is_none() {
        return Err(PyTypeError::new_err(format!(
            "{name} must be a number, got {}",
            type_name(obj)
        )));
    }
    obj.extract::<f64>().map_err(|_| {
        if obj.is_instance_of::<PyInt>() {
            PyValueError::new_err(format!("{name} is too large: {obj}"))
        } else {
            PyTypeError::new_err(format!("{name} must be a number, got {}", type_name(obj)))
        }
    })
}

/// A number as `f32` (range and finiteness are checked by the core's validation).
pub fn float(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<f32> {
    Ok(number(name, obj)? as f32)
}

/// Three numbers: a tuple, a list, a numpy array or any other sequence.
pub fn vec3(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec3> {
    let wrong_type = || {
        PyTypeError::new_err(format!(
            "{name} must be a sequence of 3 numbers, got {}",
            type_name(obj)
        ))
    };
    if is_text(obj) || obj.is_none() {
        return Err(wrong_type());
    }
    let iter = obj.try_iter().map_err(|_| wrong_type())?;
    let mut values = Vec::with_capacity(3);
    for item in iter {
        let item = item?;
        if values.len() == 3 {
            values.push(0.0);
            break;
        }
        values.push(number(&format!("{name} component"), &item)?);
    }
    if values.len() != 3 {
        let got = if values.len() > 3 {
            "more than 3".to_string()
        } else {
            values.len().to_string()
        };
        return Err(PyValueError::new_err(format!(
            "{name} must have 3 components, got {got}"
        )));
    }
    Ok(Vec3::new(
        values[0] as f32,
        values[1] as f32,
        values[2] as f32,
    ))
}

/// A scale: one number for all axes, or three.
pub fn scale(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec3> {
    if !is_text(obj) && (obj.is_instance_of::<PyInt>() || obj.extract::<f64>().is_ok()) {
        return Ok(Vec3::splat(float(name, obj)?));
    }
    vec3(name, obj).map_err(|e| {
        if e.is_instance_of::<PyTypeError>(obj.py()) {
            PyTypeError::new_err(format!(
                "{name} must be a number or a sequence of 3 numbers, got {}",
                type_name(obj)
            ))
        } else {
            e
        }
    })
}

/// A strict bool: `True` or `False` (numpy bools too), not 0 or "yes".
pub fn boolean(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<bool> {
    if obj.is_instance_of::<PyBool>() {
        return obj.extract::<bool>();
    }
    if (type_name(obj) == "bool" || type_name(obj) == "bool_")
        && let Ok(b) = obj.extract::<bool>()
    {
        return Ok(b);
    }
    Err(PyTypeError::new_err(format!(
        "{name} must be True or False, got {}",
        type_name(obj)
    )))
}

/// A whole number from `lo` to `hi`.
pub fn integer(name: &str, obj: &Bound<'_, PyAny>, lo: i64, hi: i64) -> PyResult<i64> {
    if obj.is_instance_of::<PyBool>() || !obj.hasattr("__index__")? {
        return Err(PyTypeError::new_err(format!(
            "{name} must be an integer, got {}",
            type_name(obj)
        )));
    }
    let out_of_range =
        || PyValueError::new_err(format!("{name} must be in {lo}..={hi}, got {obj}"));
    let value: i64 = obj.extract().map_err(|_| out_of_range())?;
    if !(lo..=hi).contains(&value) {
        return Err(out_of_range());
    }
    Ok(value)
}

/// An image side, 1..=16384.
pub fn side(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<u32> {
    Ok(integer(name, obj, 1, i64::from(MAX_IMAGE_SIDE))? as u32)
}

/// A tuple of three floats, for getters.
pub fn tuple3(v: Vec3) -> (f64, f64, f64) {
    (f64::from(v.x), f64::from(v.y), f64::from(v.z))
}

/// The names of an enum as the scene contract spells them.
pub type Names<T> = &'static [(&'static str, T)];

pub const SHADING: Names<Shading> = &[
    ("flat", Shading::Flat),
    ("gouraud", Shading::Gouraud),
    ("phong", Shading::Phong),
];
pub const CULL: Names<Cull> = &[
    ("back", Cull::Back),
    ("front", Cull::Front),
    ("none", Cull::None),
];
pub const INTERPOLATION: Names<Interpolation> = &[
    ("perspective", Interpolation::Perspective),
    ("screen", Interpolation::Screen),
];
pub const SPECULAR: Names<SpecularModel> = &[
    ("phong", SpecularModel::Phong),
    ("blinn", SpecularModel::Blinn),
];
pub const VIEWER: Names<Viewer> = &[("local", Viewer::Local), ("infinite", Viewer::Infinite)];
pub const ENCODING: Names<Encoding> = &[("linear", Encoding::Linear), ("srgb", Encoding::Srgb)];
pub const NORMALS: Names<NormalMode> = &[
    ("average", NormalMode::Average),
    ("area", NormalMode::Area),
    ("angle", NormalMode::Angle),
    ("face", NormalMode::Face),
    ("file", NormalMode::File),
];

/// Whether a camera is perspective or orthographic (the core keeps the parameter inside).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProjectionKind {
    Perspective,
    Orthographic,
}
pub const PROJECTION: Names<ProjectionKind> = &[
    ("perspective", ProjectionKind::Perspective),
    ("orthographic", ProjectionKind::Orthographic),
];

/// The value called `text` in `names`, or a `ValueError` listing the valid names.
pub fn lookup<T: Copy>(name: &str, text: &str, names: Names<T>) -> PyResult<T> {
    names
        .iter()
        .find(|(n, _)| *n == text)
        .map(|(_, v)| *v)
        .ok_or_else(|| {
            let valid: Vec<String> = names.iter().map(|(n, _)| format!("\"{n}\"")).collect();
            PyValueError::new_err(format!(
                "{name} must be one of {}; got \"{text}\"",
                valid.join(", ")
            ))
        })
}

/// A Python string naming a value of `names`.
pub fn parse_name<T: Copy>(name: &str, obj: &Bound<'_, PyAny>, names: Names<T>) -> PyResult<T> {
    let text = obj.cast::<PyString>().map_err(|_| {
        PyTypeError::new_err(format!("{name} must be a string, got {}", type_name(obj)))
    })?;
    lookup(name, &text.to_cow()?, names)
}

/// The contract's name of `value`.
pub fn name_of<T: Copy + PartialEq>(value: T, names: Names<T>) -> &'static str {
    names
        .iter()
        .find(|(_, v)| *v == value)
        .map_or("?", |(n, _)| n)
}
