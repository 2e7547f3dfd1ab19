//! `litpipe._litpipe`: the Python bindings of litpipe.
//!
//! The bindings hold no rendering logic. They convert Python values into the core's plain
//! data (`litpipe::Scene`, `Mesh`, ...), call `litpipe::Renderer` with the GIL released, and
//! use `litpipe-io` for scene files, mesh files, automatic framing and PNG output. Every
//! failure is a Python exception (`ValueError`, `TypeError`, `FileNotFoundError`, `OSError`)
//! with the CLI's one-line message; a panic in the core is caught and becomes `RuntimeError`.
//!
//! The `litpipe` Python package (`python/litpipe`) re-exports these classes and adds the
//! `Image` and `Frame` result types and the one-call `litpipe.render`.

// First: the modules after it use its macro.
#[macro_use]
mod fields;

mod batch;
mod camera;
mod convert;
mod errors;
mod file_materials;
mod light;
mod material;
mod mesh;
mod object;
mod output;
mod scene;
mod toml_out;

use pyo3::prelude::*;

/// Native part of litpipe; use the ``litpipe`` package.
#[pymodule]
fn _litpipe(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add(
        "PRIMITIVES",
        pyo3::types::PyTuple::new(m.py(), litpipe::primitives::Primitive::NAMES)?,
    )?;
    m.add_class::<mesh::PyMesh>()?;
    m.add_class::<scene::PyCamera>()?;
    m.add_class::<scene::PyLight>()?;
    m.add_class::<scene::PyMaterial>()?;
    m.add_class::<scene::PyObject3d>()?;
    m.add_class::<scene::PyScene>()?;
    m.add_function(wrap_pyfunction!(output::encode_png, m)?)?;
    m.add_function(wrap_pyfunction!(output::write_png, m)?)?;
    m.add_class::<batch::BatchRenderer>()?;
    m.add_function(wrap_pyfunction!(batch::_batch_expand, m)?)?;
    m.add_function(wrap_pyfunction!(batch::_batch_write_results, m)?)?;
    Ok(())
}
