//! Rendered frames as numpy arrays, and PNG encoding and writing through `litpipe_io::image`.

use crate::convert::type_name;
use crate::errors;
use litpipe::{Frame, Outputs};
use numpy::{
    PyArray1, PyArray3, PyArrayDescrMethods, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyString};
use std::path::PathBuf;

/// `"uint8"` (false) or `"float32"` (true); numpy dtypes and types are accepted too.
pub fn parse_dtype(dtype: &Bound<'_, PyAny>) -> PyResult<bool> {
    let bad_value = |name: &str| {
        PyValueError::new_err(format!(
            "dtype must be \"uint8\" or \"float32\", got \"{name}\""
        ))
    };
    if let Ok(s) = dtype.cast::<PyString>() {
        let s = s.to_cow()?;
        return match &*s {
            "uint8" | "u1" => Ok(false),
            "float32" | "f4" => Ok(true),
            other => Err(bad_value(other)),
        };
    }
    let np = dtype.py().import("numpy")?;
    let name: String = np
        .call_method1("dtype", (dtype,))
        .and_then(|d| d.getattr("name"))
        .and_then(|n| n.extract())
        .map_err(|_| {
            PyTypeError::new_err(format!(
                "dtype must be \"uint8\" or \"float32\", got {}",
                type_name(dtype)
            ))
        })?;
    match name.as_str() {
        "uint8" => Ok(false),
        "float32" => Ok(true),
        other => Err(bad_value(other)),
    }
}

fn plane<'py, T: numpy::Element>(
    py: Python<'py>,
    data: Vec<T>,
    height: usize,
    width: usize,
    channels: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let array = PyArray1::from_vec(py, data);
    Ok(if channels == 1 {
        array.reshape([height, width])?.into_any()
    } else {
        array.reshape([height, width, channels])?.into_any()
    })
}

/// `array.view(litpipe.Image)`, or the plain array if the package is not importable.
pub fn as_image<'py>(array: Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    match array.py().import("litpipe._types") {
        Ok(m) => array.call_method1("view", (m.getattr("Image")?,)),
        Err(_) => Ok(array),
    }
}

/// `rgb` (3 values a pixel) with `alpha` (one a pixel) interleaved as a fourth channel.
fn with_alpha<T: Copy>(rgb: &[T], alpha: &[u8], to_t: impl Fn(u8) -> T) -> Vec<T> {
    rgb.chunks_exact(3)
        .zip(alpha)
        .flat_map(|(c, &a)| [c[0], c[1], c[2], to_t(a)])
        .collect()
}

/// The image, or a `litpipe.Frame` with the requested planes. With an alpha plane the image
/// is RGBA: uint8 bytes, or float32 with the alpha as `a / 255`.
pub fn frame_to_python(py: Python<'_>, mut frame: Frame, outputs: Outputs) -> PyResult<Py<PyAny>> {
    let (w, h) = (frame.width as usize, frame.height as usize);
    let alpha = frame.alpha.take();
    let color = if outputs.linear {
        let linear = frame
            .linear
            .take()
            .ok_or_else(|| PyRuntimeError::new_err("the renderer returned no linear image"))?;
        match &alpha {
            Some(a) => plane(
                py,
                with_alpha(&linear, a, |a| f32::from(a) / 255.0),
                h,
                w,
                4,
            )?,
            None => plane(py, linear, h, w, 3)?,
        }
    } else {
        let rgb = std::mem::take(&mut frame.color);
        match &alpha {
            Some(a) => plane(py, with_alpha(&rgb, a, |a| a), h, w, 4)?,
            None => plane(py, rgb, h, w, 3)?,
        }
    };
    let image = as_image(color)?;
    if !(outputs.depth
        || outputs.coverage
        || outputs.position
        || outputs.normal
        || outputs.terms
        || outputs.light.is_some())
    {
        return Ok(image.unbind());
    }
    let kwargs = PyDict::new(py);
    kwargs.set_item("color", image)?;
    if let Some(d) = frame.depth.take() {
        kwargs.set_item("depth", plane(py, d, h, w, 1)?)?;
    }
    if let Some(c) = frame.coverage.take() {
        kwargs.set_item("coverage", plane(py, c, h, w, 1)?)?;
    }
    if let Some(p) = frame.position.take() {
        kwargs.set_item("position", plane(py, p, h, w, 3)?)?;
    }
    if let Some(n) = frame.normal.take() {
        kwargs.set_item("normal", plane(py, n, h, w, 3)?)?;
    }
    if let Some(t) = frame.terms.take() {
        kwargs.set_item("emission", plane(py, t.emission, h, w, 3)?)?;
        kwargs.set_item("ambient", plane(py, t.ambient, h, w, 3)?)?;
        kwargs.set_item("diffuse", plane(py, t.diffuse, h, w, 3)?)?;
        kwargs.set_item("specular", plane(py, t.specular, h, w, 3)?)?;
        if let Some(l) = t.light {
            kwargs.set_item("light", plane(py, l, h, w, 3)?)?;
        }
    }
    let stats = PyDict::new(py);
    stats.set_item("triangles", frame.stats.triangles)?;
    stats.set_item("triangles_rasterized", frame.stats.triangles_rasterized)?;
    stats.set_item("pixels_shaded", frame.stats.pixels_shaded)?;
    kwargs.set_item("stats", stats)?;
    let cls = py.import("litpipe._types")?.getattr("Frame")?;
    Ok(cls.call((), Some(&kwargs))?.unbind())
}

/// An `(H, W, 3)` or `(H, W, 4)` uint8 array as `(width, height, channels, bytes)`, top row
/// first.
fn rgb_bytes(array: &Bound<'_, PyAny>) -> PyResult<(u32, u32, usize, Vec<u8>)> {
    let np = array.py().import("numpy")?;
    let a = np
        .call_method1("asarray", (array,))?
        .cast_into::<PyUntypedArray>()
        .map_err(|_| {
            PyTypeError::new_err(format!("image must be an array, got {}", type_name(array)))
        })?;
    let dtype = a.dtype();
    if !(dtype.kind() == b'u' && dtype.itemsize() == 1) {
        let name = dtype
            .getattr("name")
            .map_or("?".to_string(), |n| n.to_string());
        return Err(PyTypeError::new_err(format!(
            "image must be uint8, got dtype {name}"
        )));
    }
    let shape = a.shape().to_vec();
    if shape.len() != 3 || !(shape[2] == 3 || shape[2] == 4) || shape[0] == 0 || shape[1] == 0 {
        return Err(PyValueError::new_err(format!(
            "image must have shape (H, W, 3) or (H, W, 4) with H, W >= 1, got {shape:?}"
        )));
    }
    let too_big =
        |n: usize| u32::try_from(n).map_err(|_| PyValueError::new_err("image is too large"));
    let (h, w) = (too_big(shape[0])?, too_big(shape[1])?);
    let a = a.cast_into::<PyArray3<u8>>()?;
    let r = a.readonly();
    let bytes: Vec<u8> = r.as_array().iter().copied().collect();
    Ok((w, h, shape[2], bytes))
}

/// PNG bytes of an RGB (3 channels) or straight-alpha RGBA (4 channels) image.
fn encode(w: u32, h: u32, channels: usize, bytes: &[u8]) -> Result<Vec<u8>, String> {
    if channels == 4 {
        litpipe_io::image::encode_png_rgba(w, h, bytes)
    } else {
        litpipe_io::image::encode_png(w, h, bytes)
    }
    .map_err(|e| format!("PNG encoding failed: {e}"))
}

/// Encodes an ``(H, W, 3)`` uint8 array as RGB PNG bytes, an ``(H, W, 4)`` one as RGBA
/// (straight alpha).
#[pyfunction]
pub fn encode_png<'py>(
    py: Python<'py>,
    image: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyBytes>> {
    let (w, h, channels, bytes) = rgb_bytes(image)?;
    let png = py
        .detach(move || encode(w, h, channels, &bytes))
        .map_err(PyRuntimeError::new_err)?;
    Ok(PyBytes::new(py, &png))
}

/// Writes an ``(H, W, 3)`` uint8 array to ``path`` as PNG (an ``(H, W, 4)`` one as RGBA),
/// atomically (a temporary file renamed into place), as the CLI does.
#[pyfunction]
pub fn write_png(path: PathBuf, image: &Bound<'_, PyAny>) -> PyResult<()> {
    let (w, h, channels, bytes) = rgb_bytes(image)?;
    let py = image.py();
    if channels == 3 {
        return py
            .detach(move || litpipe_io::image::write_png(&path, w, h, &bytes))
            .map_err(errors::load);
    }
    let png = py
        .detach(|| encode(w, h, channels, &bytes))
        .map_err(PyRuntimeError::new_err)?;
    py.detach(move || litpipe_io::image::write_atomically(&path, &png))
        .map_err(errors::load)
}
