//! `litpipe.batch`: the batch engine of `litpipe batch` (crate `litpipe-batch`), run
//! in-process with the GIL released; the Ray backend's actors keep one `_BatchRenderer` each.

use litpipe_batch::{Event, Options, Renderers, Views};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// Renders batches with a fixed set of renderers (one per worker), kept between calls.
#[pyclass(name = "_BatchRenderer", module = "litpipe._litpipe")]
pub struct BatchRenderer {
    renderers: Renderers,
    opts: Options,
}

#[pymethods]
impl BatchRenderer {
    #[new]
    #[pyo3(signature = (
        views = "orbit:12", aovs = Vec::new(), workers = 0, width = 512, height = 512,
        samples = 4, alpha = false, time_limit = None,
        max_triangles = litpipe_batch::DEFAULT_MAX_TRIANGLES,
        max_file_bytes = litpipe_batch::DEFAULT_MAX_FILE_BYTES, exr_compression = "rle",
        write_results = true
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        views: &str,
        aovs: Vec<String>,
        workers: usize,
        width: u32,
        height: u32,
        samples: u32,
        alpha: bool,
        time_limit: Option<f64>,
        max_triangles: usize,
        max_file_bytes: u64,
        exr_compression: &str,
        write_results: bool,
    ) -> PyResult<Self> {
        let bad = |e: String| PyValueError::new_err(e.replace("--views ", "views="));
        let mut opts = Options::new(Views::parse(views).map_err(bad)?);
        opts.set_aovs(&aovs).map_err(PyValueError::new_err)?;
        opts.exr_compression = litpipe_batch::files::ExrCompression::parse(exr_compression)
            .map_err(PyValueError::new_err)?;
        opts.render.width = width;
        opts.render.height = height;
        opts.render.samples = samples;
        opts.render.alpha = alpha;
        opts.time_limit = match time_limit {
            None => None,
            Some(t) if t.is_finite() && t > 0.0 => Some(Duration::from_secs_f64(t)),
            Some(t) => {
                return Err(PyValueError::new_err(format!(
                    "time_limit must be a positive number of seconds or None, got {t}"
                )));
            }
        };
        opts.max_triangles = max_triangles;
        opts.max_file_bytes = max_file_bytes;
        opts.write_results = write_results;
        opts.workers = workers;
        let renderers = Renderers::new(workers).map_err(PyRuntimeError::new_err)?;
        Ok(BatchRenderer { renderers, opts })
    }

    /// Renders ``items`` (``(path, name)`` pairs) into ``out``; returns the rows as JSON
    /// lines in the order of ``items``, and the totals as JSON. Ctrl-C stops the batch,
    /// keeping the rows so far in ``out/results.jsonl``, and raises KeyboardInterrupt.
    fn run(
        &self,
        py: Python<'_>,
        items: Vec<(PathBuf, String)>,
        out: PathBuf,
    ) -> PyResult<(Vec<String>, String)> {
        let inputs: Vec<litpipe_batch::Input> = items
            .into_iter()
            .map(|(path, name)| litpipe_batch::Input { path, name })
            .collect();
        let stop = AtomicBool::new(false);
        let mut interrupt: Option<PyErr> = None;
        let result = py.detach(|| {
            let mut events = |e: Event| {
                if let Event::Row(_) = e
                    && interrupt.is_none()
                    && let Err(err) = Python::attach(|py| py.check_signals())
                {
                    interrupt = Some(err);
                    stop.store(true, Ordering::SeqCst);
                }
            };
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                litpipe_batch::run_with(
                    &self.renderers,
                    &inputs,
                    &out,
                    &self.opts,
                    &stop,
                    &mut events,
                )
            }))
        });
        if let Some(err) = interrupt {
            return Err(err);
        }
        let report = match result {
            Ok(r) => r.map_err(PyValueError::new_err)?,
            Err(payload) => return Err(crate::errors::panic(payload)),
        };
        let lines = report.rows.iter().map(|r| r.to_json()).collect();
        let totals = serde_json::to_string(&report.totals).expect("totals serialize");
        Ok((lines, totals))
    }
}

/// Expands inputs (files, folders, .txt/.jsonl lists) into ``(path, name)`` pairs.
#[pyfunction]
pub fn _batch_expand(inputs: Vec<PathBuf>) -> PyResult<Vec<(PathBuf, String)>> {
    litpipe_batch::expand(&inputs)
        .map(|v| v.into_iter().map(|i| (i.path, i.name)).collect())
        .map_err(PyValueError::new_err)
}

/// Writes ``out/results.jsonl`` atomically from JSON lines.
#[pyfunction]
pub fn _batch_write_results(out: PathBuf, lines: Vec<String>) -> PyResult<()> {
    litpipe_batch::write_results(&out, &lines).map_err(pyo3::exceptions::PyOSError::new_err)
}
