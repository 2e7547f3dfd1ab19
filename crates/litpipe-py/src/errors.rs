//! Rust errors as Python exceptions of the right type, with the CLI's one-line messages.

use litpipe::RenderError;
use litpipe::mesh::MeshError;
use litpipe::primitives::PrimitiveError;
use litpipe::validate::SceneError;
use litpipe_io::{ErrorKind, LoadError};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;

/// A load error: `FileNotFoundError`, `OSError`, `ValueError` or `TypeError` by its kind, with
/// `LoadError`'s `Display` (`file:line:column: message`) as the message, as the CLI prints it.
pub fn load(e: LoadError) -> PyErr {
    let message = e.to_string();
    // The scene loader reports a missing mesh file at the line of its `mesh = "..."` key,
    // which makes the error `Invalid`; it is still a missing file.
    let missing_mesh = e.kind == ErrorKind::Invalid
        && e.message.contains(": mesh file ")
        && e.message.ends_with(" not found");
    match e.kind {
        ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
        _ if missing_mesh => PyFileNotFoundError::new_err(message),
        ErrorKind::Io => PyOSError::new_err(message),
        ErrorKind::Invalid => PyValueError::new_err(message),
        ErrorKind::Type => PyTypeError::new_err(message),
    }
}

/// A mesh that cannot be built: `ValueError`.
pub fn mesh(e: MeshError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A bad primitive: an unknown parameter is a `TypeError` (like an unexpected keyword
/// argument), an unknown name or a value out of range a `ValueError`.
pub fn primitive(e: PrimitiveError) -> PyErr {
    match e {
        PrimitiveError::UnknownParameter { .. } => PyTypeError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// A scene value out of range: `ValueError` naming the field.
pub fn scene(e: SceneError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A scene error on a standalone object: `lights[0].cutoff` becomes `light.cutoff`.
pub fn scene_as(e: SceneError, prefix: &str, name: &str) -> PyErr {
    let path = match e.path.strip_prefix(prefix) {
        Some(rest) => format!("{name}{rest}"),
        None => e.path,
    };
    PyValueError::new_err(format!("{path}: {}", e.message))
}

/// A failed render: `ValueError` for a bad scene, `RuntimeError` for the thread pool.
pub fn render(e: RenderError) -> PyErr {
    match e {
        RenderError::Scene(e) => scene(e),
        e @ RenderError::NoSuchLight { .. } => PyValueError::new_err(e.to_string()),
        other => PyRuntimeError::new_err(other.to_string()),
    }
}

/// A panic caught at the boundary: `RuntimeError`, never an abort.
pub fn panic(payload: Box<dyn std::any::Any + Send>) -> PyErr {
    let what = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_string());
    PyRuntimeError::new_err(format!("litpipe: internal error: {what}"))
}
