//! Batch rendering at dataset scale: many inputs, each framed automatically and rendered from
//! many views, with depth and normals as EXR and a `transforms.json` (nerfstudio) per input,
//! and a `results.jsonl` with one row per input. Shared by `litpipe batch` and the Python
//! package's `litpipe.batch`.
//!
//! The pipeline ([`run`]), every stage on threads of its own with bounded channels between
//! them, so memory stays bounded whatever the batch's size:
//!
//! ```text
//! loaders (read + check limits) ──► render workers (one Renderer and Frame each, reused)
//!     ──► encoders (PNG, EXR, files into OUT/NAME.partial/) ──► the last view of an input
//!         writes transforms.json and renames the folder to OUT/NAME/ ──► a row
//! ```
//!
//! Every file's bytes are the same for any number of workers; `results.jsonl` lists the inputs
//! in input order, and only its `seconds` differ from run to run.

#![warn(missing_docs)]

pub mod files;
pub mod inputs;
mod run;
pub mod views;

pub use inputs::{Input, expand};
pub use run::{Renderers, run, run_with};
pub use views::Views;

use serde::Serialize;
use std::path::Path;
use std::time::Duration;

/// The batch's settings.
#[derive(Debug, Clone)]
pub struct Options {
    /// The views of every input.
    pub views: Views,
    /// Write `NNN-depth.exr` per view: camera-space distance along the view axis.
    pub depth: bool,
    /// Write `NNN-normal.exr` per view: world-space unit normals.
    pub normal: bool,
    /// The compression of the EXR files.
    pub exr_compression: files::ExrCompression,
    /// Image size, samples, alpha, shading and the rest (the camera and lights come from the
    /// views, the materials from the files).
    pub render: litpipe::RenderSettings,
    /// Render workers, each with a renderer of its own (0: one per core).
    pub workers: usize,
    /// The longest an input may take, checked after loading and before each view.
    pub time_limit: Option<Duration>,
    /// The most triangles an input may have.
    pub max_triangles: usize,
    /// The largest input file, bytes.
    pub max_file_bytes: u64,
    /// The most pixels per image (width x height).
    pub max_pixels: u64,
    /// Write `OUT/results.jsonl` (the Ray backend's workers leave it to the driver).
    pub write_results: bool,
}

/// Defaults of the limits.
pub const DEFAULT_MAX_TRIANGLES: usize = 20_000_000;
/// The default largest input file: 4 GiB.
pub const DEFAULT_MAX_FILE_BYTES: u64 = 4 << 30;
/// The default most pixels per image: 8192 x 8192.
pub const DEFAULT_MAX_PIXELS: u64 = 8192 * 8192;

impl Options {
    /// `views`, no AOVs, 512x512 with the quick look's 4 samples, default limits, no time
    /// limit, one worker per core.
    pub fn new(views: Views) -> Options {
        Options {
            views,
            depth: false,
            normal: false,
            exr_compression: files::ExrCompression::default(),
            render: litpipe::RenderSettings {
                width: 512,
                height: 512,
                samples: 4,
                ..Default::default()
            },
            workers: 0,
            time_limit: None,
            max_triangles: DEFAULT_MAX_TRIANGLES,
            max_file_bytes: DEFAULT_MAX_FILE_BYTES,
            max_pixels: DEFAULT_MAX_PIXELS,
            write_results: true,
        }
    }

    /// Parses an AOV list (`depth`, `normal`) into the options.
    pub fn set_aovs<S: AsRef<str>>(&mut self, list: &[S]) -> Result<(), String> {
        for a in list {
            match a.as_ref().trim() {
                "" => {}
                "depth" => self.depth = true,
                "normal" | "normals" => self.normal = true,
                other => {
                    return Err(format!(
                        "unknown batch output \"{other}\"; batch writes depth and normal (as EXR)"
                    ));
                }
            }
        }
        Ok(())
    }
}

/// One line of `results.jsonl`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// The input as given or found.
    pub input: String,
    /// Its output folder's name.
    pub name: String,
    /// `"ok"` or `"error"`.
    pub status: &'static str,
    /// The one-line message of a failed input (`null` for `ok`).
    pub error: Option<String>,
    /// Views written (0 for a failed input).
    pub views: usize,
    /// Seconds the input took (0 for one skipped as already complete).
    pub seconds: f64,
    /// The input's place in the batch.
    #[serde(skip)]
    pub index: usize,
}

impl Row {
    /// The row as one line of JSON (keys in the contract's order).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("rows serialize")
    }
}

/// Where the time went, summed over the inputs (each stage on its own threads, so the sum may
/// exceed the wall time).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Totals {
    /// Reading and checking files.
    pub load_seconds: f64,
    /// Rendering views.
    pub render_seconds: f64,
    /// PNG and EXR encoding.
    pub encode_seconds: f64,
    /// Writing files and renaming folders.
    pub write_seconds: f64,
    /// Views written.
    pub views: usize,
    /// Inputs rendered now.
    pub rendered: usize,
    /// Inputs skipped as complete.
    pub skipped: usize,
    /// Inputs that failed.
    pub failed: usize,
    /// Wall time of the batch.
    pub wall_seconds: f64,
}

/// What a batch did.
#[derive(Debug, Clone)]
pub struct Report {
    /// The rows of the inputs that finished, in input order.
    pub rows: Vec<Row>,
    /// Where the time went.
    pub totals: Totals,
    /// Whether the batch was stopped before every input finished.
    pub interrupted: bool,
}

/// What [`run`] tells its caller as it goes.
#[derive(Debug)]
pub enum Event<'a> {
    /// An input finished (rendered, skipped or failed).
    Row(&'a Row),
    /// A view was written.
    View,
}

/// Writes `OUT/results.jsonl` atomically: `lines` (one JSON row each) in the order given.
pub fn write_results(out: &Path, lines: &[String]) -> Result<(), String> {
    let mut text = String::new();
    for l in lines {
        text.push_str(l);
        text.push('\n');
    }
    let path = out.join("results.jsonl");
    litpipe_io::image::write_atomically(&path, text.as_bytes()).map_err(|e| e.to_string())
}
