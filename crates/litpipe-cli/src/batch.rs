//! `litpipe batch`: many meshes from many views, through the engine in `litpipe-batch`, with
//! a progress bar and Ctrl-C.

use crate::Failure;
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use litpipe_batch::{Event, Options, Views};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

#[derive(Args)]
pub struct BatchArgs {
    /// Mesh files, scene files (.toml), folders of them (searched recursively), or lists:
    /// .txt (one path a line) or .jsonl (a path string or {"input": PATH, "name": NAME} a line).
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// Output folder: OUT/NAME/ per input, and OUT/results.jsonl.
    #[arg(short, long)]
    output: PathBuf,
    /// orbit:N[:ELEVATION] (N views about +y, ELEVATION degrees up, default 20), sphere:N
    /// (N views spread evenly over a sphere) or a cameras .json (frames[].transform_matrix,
    /// as transforms.json writes them).
    #[arg(long, default_value = "orbit:12")]
    views: String,
    /// Float images per view, comma-separated: depth (camera-space distance, EXR), normal
    /// (world-space normals, EXR).
    #[arg(long, value_delimiter = ',')]
    aov: Vec<String>,
    /// Compression of the EXR files: none (fastest, largest), rle or zip (smallest, slowest).
    #[arg(long, default_value = "rle")]
    exr_compression: String,
    /// Image width in pixels.
    #[arg(long, default_value_t = 512)]
    width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 512)]
    height: u32,
    /// Samples per pixel: 1, 2, 4, 8 or 16.
    #[arg(long, default_value_t = 4)]
    samples: u32,
    /// Write RGBA PNGs (alpha: the covered fraction of the pixel).
    #[arg(long)]
    alpha: bool,
    /// Background colour as linear R,G,B.
    #[arg(long, value_parser = crate::parse_rgb)]
    background: Option<litpipe::glam::Vec3>,
    /// Render workers, each with its own renderer (default: one per core); the files are the
    /// same for every count.
    #[arg(long, default_value_t = 0)]
    workers: usize,
    /// Seconds an input may take before it is given up as an error row (checked after
    /// loading and between views); 0: no limit.
    #[arg(long, default_value_t = 600.0)]
    time_limit: f64,
    /// Inputs with more triangles are error rows.
    #[arg(long, default_value_t = litpipe_batch::DEFAULT_MAX_TRIANGLES)]
    max_triangles: usize,
    /// Input files larger than this many bytes are error rows (not read).
    #[arg(long, default_value_t = litpipe_batch::DEFAULT_MAX_FILE_BYTES)]
    max_file_bytes: u64,
    /// The most pixels per image (width x height).
    #[arg(long, default_value_t = litpipe_batch::DEFAULT_MAX_PIXELS)]
    max_pixels: u64,
    /// No progress bar and no messages but errors.
    #[arg(short, long)]
    quiet: bool,
    /// Print one JSON object on stdout at the end: where the time went (load, render,
    /// encode, write), views and inputs.
    #[arg(long)]
    timings: bool,
}

/// The batch's options from the command line.
fn options(a: &BatchArgs) -> Result<Options, Failure> {
    let mut o = Options::new(Views::parse(&a.views).map_err(Failure)?);
    o.set_aovs(&a.aov)
        .map_err(|e| Failure(format!("--aov: {e}")))?;
    o.exr_compression = litpipe_batch::files::ExrCompression::parse(&a.exr_compression)
        .map_err(|e| Failure(format!("--exr-compression: {e}")))?;
    o.render.width = a.width;
    o.render.height = a.height;
    o.render.samples = a.samples;
    o.render.alpha = a.alpha;
    if let Some(b) = a.background {
        o.render.background = b;
    }
    o.workers = a.workers;
    if !(a.time_limit.is_finite() && a.time_limit >= 0.0) {
        return Err(Failure(format!(
            "--time-limit must be a number of seconds >= 0, got {}",
            a.time_limit
        )));
    }
    o.time_limit = (a.time_limit > 0.0).then(|| Duration::from_secs_f64(a.time_limit));
    o.max_triangles = a.max_triangles;
    o.max_file_bytes = a.max_file_bytes;
    o.max_pixels = a.max_pixels;
    Ok(o)
}

pub fn run(a: BatchArgs) -> Result<(), Failure> {
    let opts = options(&a)?;
    let inputs = litpipe_batch::expand(&a.inputs).map_err(Failure)?;
    if inputs.is_empty() {
        return Err(Failure(
            "no inputs: the folders hold no .obj, .ply, .stl, .gltf, .glb or .toml files".into(),
        ));
    }
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        // A second Ctrl-C ends the process at once.
        let _ = ctrlc::set_handler(move || {
            if stop.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
        });
    }
    let bar = if a.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::with_draw_target(Some(inputs.len() as u64), ProgressDrawTarget::stderr())
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} inputs, {per_sec}, {msg}, ETA {eta}")
            .expect("the template is valid"),
    );
    let start = Instant::now();
    let mut views = 0usize;
    let mut events = |e: Event| match e {
        Event::Row(row) => {
            if row.status != "ok" {
                bar.suspend(|| {
                    eprintln!(
                        "litpipe: {}: {}",
                        row.name,
                        row.error.as_deref().unwrap_or("failed")
                    )
                });
            }
            bar.inc(1);
        }
        Event::View => {
            views += 1;
            let rate = views as f64 / start.elapsed().as_secs_f64().max(1e-9);
            bar.set_message(format!("{views} views, {rate:.1} views/s"));
        }
    };
    let report =
        litpipe_batch::run(&inputs, &a.output, &opts, &stop, &mut events).map_err(Failure)?;
    bar.finish_and_clear();
    let t = &report.totals;
    if a.timings {
        println!("{}", serde_json::to_string(t).expect("totals serialize"));
    }
    if !a.quiet {
        eprintln!(
            "litpipe: {} rendered, {} skipped as complete, {} failed; {} views in {:.1} s ({:.1} views/s); {}",
            t.rendered,
            t.skipped,
            t.failed,
            t.views,
            t.wall_seconds,
            t.views as f64 / t.wall_seconds.max(1e-9),
            a.output.join("results.jsonl").display()
        );
    }
    if report.interrupted {
        return Err(Failure(format!(
            "interrupted: {} of {} inputs finished; rerun the same command to complete the rest",
            report.rows.len(),
            inputs.len()
        )));
    }
    if t.failed > 0 {
        return Err(Failure(format!(
            "{} of {} inputs failed (their rows in {} say why)",
            t.failed,
            inputs.len(),
            a.output.join("results.jsonl").display()
        )));
    }
    Ok(())
}
