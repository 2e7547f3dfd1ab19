//! The `litpipe` command line: render a scene file or any mesh in one command.

use clap::{Args, Parser, Subcommand, ValueEnum};
use litpipe::{Encoding, Interpolation, RenderSettings, Renderer, Scene, Shading, SpecularModel};
use litpipe_io::LoadError;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

mod aov;
mod batch;
mod gallery;
mod mesh_cmd;
mod serve;
mod turntable;

#[derive(Parser)]
#[command(
    name = "litpipe",
    version,
    about = "The lit rasterization pipeline of the lecture Illumination and Shading, on the CPU"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene (.toml) or a mesh file to PNG; with no SCENE, the lecture's room.
    Render {
        /// A .toml scene or a mesh file (.obj, .ply, .stl, .gltf, .glb); omitted: the
        /// built-in room.
        scene: Option<PathBuf>,
        /// Output PNG file.
        #[arg(short, long, default_value = "render.png")]
        output: PathBuf,
        /// Also write output variables, comma-separated: ambient, diffuse, specular, emission,
        /// normal, position, depth, coverage, linear, light:K. Each goes to OUT-NAME.png (for
        /// viewing) and OUT-NAME.pfm (the float values).
        #[arg(long, value_delimiter = ',')]
        aov: Vec<String>,
        #[command(flatten)]
        overrides: Overrides,
    },
    /// Render N frames after a warm-up and print timings as one JSON object.
    Bench {
        /// A .toml scene or a mesh file; "room" for the built-in room.
        scene: PathBuf,
        /// Frames to time after the warm-up.
        #[arg(long, default_value_t = 30)]
        frames: u32,
        /// Warm-up frames, not timed.
        #[arg(long, default_value_t = 5)]
        warmup: u32,
        #[command(flatten)]
        overrides: Overrides,
    },
    /// Render the lecture's figures and an index.html into a folder.
    Gallery {
        /// Output folder (created if missing).
        #[arg(short, long, default_value = "gallery")]
        output: PathBuf,
        /// Render the scene files of this folder (edited copies of scenes/gallery) instead of
        /// the built-in ones.
        #[arg(long)]
        scenes: Option<PathBuf>,
        /// Only these figures, comma-separated ids (such as 09-diffuse,34-mach-bands).
        #[arg(long, value_delimiter = ',')]
        only: Vec<String>,
        /// Multiply every image side by this factor.
        #[arg(long, default_value_t = 1.0)]
        scale: f32,
        /// Worker threads (default: all cores).
        #[arg(long, default_value_t = 0)]
        threads: usize,
    },
    /// Serve the browser page (and with --api a render service) on 127.0.0.1; prints the URL.
    Serve(serve::ServeArgs),
    /// Render many meshes from many views (a dataset): PNGs, depth and normals as EXR,
    /// transforms.json per input and OUT/results.jsonl; reruns skip complete inputs.
    Batch(batch::BatchArgs),
    /// Render one mesh turning about +y as an animated GIF or PNG.
    Turntable(turntable::TurntableArgs),
    /// Check or repair a mesh's topology (T-junctions, duplicates, winding).
    Mesh {
        #[command(subcommand)]
        command: MeshCommand,
    },
}

#[derive(Subcommand)]
enum MeshCommand {
    /// Read a mesh file and print a JSON summary: triangles, vertices, which attributes it
    /// has, its materials and warnings, the time the read took and the process's peak memory.
    Info {
        /// A mesh file (.obj, .ply, .stl, .gltf, .glb).
        file: PathBuf,
    },
    /// Print a JSON report: triangles, vertices, degenerate triangles, duplicate vertices,
    /// non-manifold and boundary edges, faces wound against their neighbours, T-junctions.
    Check {
        /// A mesh file (.obj, .ply, .stl, .gltf, .glb).
        file: PathBuf,
        /// Distance below which two points count as one (default: 1e-5 of the bounding box's
        /// diagonal).
        #[arg(long)]
        tolerance: Option<f32>,
    },
    /// Weld duplicate vertices, split the long edge at every T-junction, recompute normals,
    /// and write OBJ, PLY or STL (by the output's extension); prints a JSON summary.
    Fix {
        /// A mesh file (.obj, .ply, .stl, .gltf, .glb).
        file: PathBuf,
        /// Output mesh file: .obj, .ply or .stl.
        #[arg(short, long)]
        output: PathBuf,
        /// Normals of the repaired mesh.
        #[arg(long, value_enum, default_value = "average")]
        normals: mesh_cmd::NormalsArg,
        /// Split the normals where faces meet at more than this angle (degrees).
        #[arg(long)]
        crease_angle: Option<f32>,
        /// Distance below which two points count as one (default: 1e-5 of the bounding box's
        /// diagonal).
        #[arg(long)]
        tolerance: Option<f32>,
    },
}

#[derive(Args, Clone, Default)]
pub(crate) struct Overrides {
    /// Shading mode.
    #[arg(long, value_enum)]
    shading: Option<ShadingArg>,
    /// Image width in pixels (1..=16384).
    #[arg(long)]
    width: Option<u32>,
    /// Image height in pixels (1..=16384).
    #[arg(long)]
    height: Option<u32>,
    /// Attribute interpolation.
    #[arg(long, value_enum)]
    interpolation: Option<InterpolationArg>,
    /// Specular term: phong (R.V)^n or blinn (N.H)^n.
    #[arg(long, value_enum)]
    specular: Option<SpecularArg>,
    /// Byte encoding of the output.
    #[arg(long, value_enum)]
    encoding: Option<EncodingArg>,
    /// Worker threads (default: all cores); the image is the same for every count.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// SIMD level of Phong shading (default: the best this CPU has); every level gives the
    /// same image.
    #[arg(long, value_enum)]
    simd: Option<SimdArg>,
    /// A mesh file's view: degrees about +y (0 looks from +z, 90 from +x).
    #[arg(long, allow_negative_numbers = true)]
    azimuth: Option<f32>,
    /// A mesh file's view: degrees above the horizontal (-90..=90).
    #[arg(long, allow_negative_numbers = true)]
    elevation: Option<f32>,
    /// Background colour as linear R,G,B (such as 1,1,1 for white).
    #[arg(long, value_parser = parse_rgb)]
    background: Option<litpipe::glam::Vec3>,
    /// Samples per pixel: 1, 2, 4, 8 or 16 (anti-aliasing; default: the scene file's, 1, or 4
    /// for the quick look of a mesh file).
    #[arg(long)]
    samples: Option<u32>,
    /// Write RGBA: alpha is the fraction of the pixel's samples that a triangle covers (the
    /// colour not premultiplied).
    #[arg(long)]
    alpha: bool,
}

/// `R,G,B`: three finite numbers.
fn parse_rgb(text: &str) -> Result<litpipe::glam::Vec3, String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let numbers: Option<Vec<f32>> = parts
        .iter()
        .map(|p| p.parse::<f32>().ok().filter(|v| v.is_finite()))
        .collect();
    match numbers.as_deref() {
        Some(&[r, g, b]) => Ok(litpipe::glam::Vec3::new(r, g, b)),
        _ => Err(format!(
            "expected three finite numbers R,G,B (such as 0.1,0.1,0.1), got \"{}\"",
            litpipe_io::error::escaped(text)
        )),
    }
}

#[derive(ValueEnum, Clone, Copy)]
enum SimdArg {
    Scalar,
    Lanes8,
    Avx2,
    Avx512,
}

impl From<SimdArg> for litpipe::SimdLevel {
    fn from(s: SimdArg) -> Self {
        match s {
            SimdArg::Scalar => litpipe::SimdLevel::Scalar,
            SimdArg::Lanes8 => litpipe::SimdLevel::Lanes8,
            SimdArg::Avx2 => litpipe::SimdLevel::Avx2,
            SimdArg::Avx512 => litpipe::SimdLevel::Avx512,
        }
    }
}

#[derive(ValueEnum, Clone, Copy)]
enum ShadingArg {
    Flat,
    Gouraud,
    Phong,
}
#[derive(ValueEnum, Clone, Copy)]
enum InterpolationArg {
    Perspective,
    Screen,
}
#[derive(ValueEnum, Clone, Copy)]
enum SpecularArg {
    Phong,
    Blinn,
}
#[derive(ValueEnum, Clone, Copy)]
enum EncodingArg {
    Linear,
    Srgb,
}

impl Overrides {
    fn apply(&self, r: &mut RenderSettings) {
        if let Some(s) = self.shading {
            r.shading = match s {
                ShadingArg::Flat => Shading::Flat,
                ShadingArg::Gouraud => Shading::Gouraud,
                ShadingArg::Phong => Shading::Phong,
            };
        }
        if let Some(w) = self.width {
            r.width = w;
        }
        if let Some(h) = self.height {
            r.height = h;
        }
        if let Some(i) = self.interpolation {
            r.interpolation = match i {
                InterpolationArg::Perspective => Interpolation::Perspective,
                InterpolationArg::Screen => Interpolation::Screen,
            };
        }
        if let Some(s) = self.specular {
            r.specular = match s {
                SpecularArg::Phong => SpecularModel::Phong,
                SpecularArg::Blinn => SpecularModel::Blinn,
            };
        }
        if let Some(e) = self.encoding {
            r.encoding = match e {
                EncodingArg::Linear => Encoding::Linear,
                EncodingArg::Srgb => Encoding::Srgb,
            };
        }
        if let Some(b) = self.background {
            r.background = b;
        }
        if let Some(s) = self.samples {
            r.samples = s;
        }
        if self.alpha {
            r.alpha = true;
        }
    }

    /// The view of a mesh file's quick look; `dashes` is how the options are spelled in
    /// messages (`"--"` on the command line, `""` for the service's query parameters).
    fn view(&self, dashes: &str) -> Result<litpipe_io::framing::View, Failure> {
        for (name, value, limit) in [
            ("azimuth", self.azimuth, f32::MAX),
            ("elevation", self.elevation, 90.0),
        ] {
            if let Some(v) = value
                && !(v.is_finite() && v.abs() <= limit)
            {
                let range = if limit == 90.0 {
                    "a number of degrees in -90..=90"
                } else {
                    "a finite number of degrees"
                };
                return Err(Failure(format!("{dashes}{name} must be {range}, got {v}")));
            }
        }
        Ok(litpipe_io::framing::View {
            azimuth: self.azimuth,
            elevation: self.elevation,
        })
    }
}

/// A failure to report: one line, then a non-zero exit.
pub(crate) struct Failure(pub(crate) String);

impl From<LoadError> for Failure {
    fn from(e: LoadError) -> Self {
        Failure(e.to_string())
    }
}

/// Samples per pixel of a mesh file's quick look.
pub(crate) const QUICK_LOOK_SAMPLES: u32 = 4;

/// What to render: the built-in room, a file on disk, or bytes posted to the service.
pub(crate) enum Input<'a> {
    /// A scene or mesh file on disk; None (or "room" where no such file exists): the room.
    Path(Option<&'a Path>),
    /// A mesh file's bytes: `name` names it in messages, `files` opens the files it names.
    Mesh {
        name: &'a Path,
        format: litpipe_io::mesh_file::Format,
        bytes: &'a [u8],
        files: &'a dyn litpipe_io::mesh_file::Files,
    },
    /// A scene file's text, whose mesh files are looked up in `files` alone.
    Scene {
        name: &'a Path,
        source: &'a str,
        files: &'a dyn litpipe_io::mesh_file::Files,
    },
}

/// Where the overrides came from, for messages: the command line or the service's query.
#[derive(Clone, Copy)]
pub(crate) enum Origin {
    CommandLine,
    Query,
}

impl Origin {
    fn dashes(self) -> &'static str {
        match self {
            Origin::CommandLine => "--",
            Origin::Query => "",
        }
    }
    fn name(self) -> &'static str {
        match self {
            Origin::CommandLine => "command line",
            Origin::Query => "query",
        }
    }
}

/// Loads the scene (or the built-in room) and applies the overrides, with the warnings the
/// files gave. A mesh file's quick look gets `quick_look_samples` per pixel unless `samples`
/// says. The command line's `render` and the service's `POST /render` both load through here.
pub(crate) fn load(
    input: Input,
    overrides: &Overrides,
    quick_look_samples: u32,
    origin: Origin,
) -> Result<(Scene, Vec<String>), Failure> {
    let d = origin.dashes();
    // A mesh file's quick look is anti-aliased unless asked otherwise.
    let mut render = RenderSettings {
        samples: quick_look_samples,
        ..RenderSettings::default()
    };
    overrides.apply(&mut render);
    let scene_view = |name: &Path| {
        if overrides.azimuth.is_some() || overrides.elevation.is_some() {
            return Err(Failure(format!(
                "{}: {d}azimuth and {d}elevation choose the view of a mesh file; a scene file has its own [camera]",
                name.display()
            )));
        }
        Ok(())
    };
    let (mut scene, warnings) = match input {
        Input::Path(None) => (litpipe_io::default_scene(), Vec::new()),
        Input::Path(Some(p)) if p == Path::new("room") && !p.exists() => {
            (litpipe_io::default_scene(), Vec::new())
        }
        Input::Path(Some(p)) => {
            let is_scene = p
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
            if is_scene {
                scene_view(p)?;
            }
            litpipe_io::load_scene_or_mesh_from(p, render, overrides.view(d)?)?
        }
        Input::Mesh {
            name,
            format,
            bytes,
            files,
        } => {
            let view = overrides.view(d)?;
            let file = litpipe_io::mesh_file::read(format, name, bytes, files)?;
            let scene = litpipe_io::quick_look(&file, render, view);
            (scene, file.warnings)
        }
        Input::Scene {
            name,
            source,
            files,
        } => {
            scene_view(name)?;
            let parsed = litpipe_io::scene_file::parse_in(source, name, files)?;
            (parsed.scene, parsed.warnings)
        }
    };
    overrides.apply(&mut scene.render);
    // Range checks for the overrides, which bypass the file's checks.
    litpipe::validate::scene(&scene).map_err(|e| Failure(format!("{}: {e}", origin.name())))?;
    Ok((scene, warnings))
}

fn print_warnings(warnings: &[String]) {
    for w in warnings {
        eprintln!("litpipe: warning: {w}");
    }
}

pub(crate) fn renderer(overrides: &Overrides) -> Result<Renderer, Failure> {
    let r = match overrides.simd {
        None => Renderer::new(overrides.threads),
        Some(level) => Renderer::with_simd(overrides.threads, level.into()),
    };
    r.map_err(|e| Failure(e.to_string()))
}

fn run(cli: Cli) -> Result<(), Failure> {
    let command = cli.command.unwrap_or(Command::Render {
        scene: None,
        output: PathBuf::from("render.png"),
        aov: Vec::new(),
        overrides: Overrides::default(),
    });
    match command {
        Command::Render {
            scene,
            output,
            aov,
            overrides,
        } => {
            let aovs = aov::parse(&aov).map_err(Failure)?;
            let (scene, warnings) = load(
                Input::Path(scene.as_deref()),
                &overrides,
                QUICK_LOOK_SAMPLES,
                Origin::CommandLine,
            )?;
            print_warnings(&warnings);
            let frame = renderer(&overrides)?
                .render_with(&scene, aov::outputs(&aovs))
                .map_err(|e| Failure(e.to_string()))?;
            aov::write_all(&aovs, &frame, &output, scene.render.encoding)?;
            litpipe_io::image::write_frame_png(&output, &frame)?;
            Ok(())
        }
        Command::Bench {
            scene,
            frames,
            warmup,
            overrides,
        } => {
            if frames == 0 {
                return Err(Failure("--frames must be at least 1".into()));
            }
            // Benchmarks keep one sample unless `--samples` asks for more, so that a mesh file's
            // frames compare with earlier runs.
            let (scene, warnings) = load(
                Input::Path(Some(&scene)),
                &overrides,
                1,
                Origin::CommandLine,
            )?;
            print_warnings(&warnings);
            let r = renderer(&overrides)?;
            let mut times = Vec::with_capacity(frames as usize);
            let mut stages: [Vec<f64>; 3] = Default::default();
            // One frame reused throughout, as an application rendering frame after frame would.
            let mut frame = litpipe::Frame::default();
            for k in 0..warmup + frames {
                let start = Instant::now();
                r.render_into(&scene, litpipe::Outputs::default(), &mut frame)
                    .map_err(|e| Failure(e.to_string()))?;
                let ms = start.elapsed().as_secs_f64() * 1e3;
                if k >= warmup {
                    times.push(ms);
                    let t = r.last_stage_times();
                    for (list, d) in stages.iter_mut().zip([t.vertex, t.setup, t.tiles]) {
                        list.push(d.as_secs_f64() * 1e3);
                    }
                }
            }
            let median = |times: &mut Vec<f64>| {
                times.sort_by(f64::total_cmp);
                if times.len() % 2 == 1 {
                    times[times.len() / 2]
                } else {
                    0.5 * (times[times.len() / 2 - 1] + times[times.len() / 2])
                }
            };
            let [vertex, setup, tiles] = stages.each_mut().map(median);
            let median = median(&mut times);
            let json = serde_json::json!({
                "frames": frames,
                "warmup": warmup,
                "ms_median": median,
                "ms_min": times[0],
                "ms_max": times[times.len() - 1],
                "ms_mean": times.iter().sum::<f64>() / times.len() as f64,
                "stage_ms_median": {"vertex": vertex, "setup": setup, "tiles": tiles},
                "memory": memory_report(&scene),
                "triangles": frame.stats.triangles,
                "triangles_rasterized": frame.stats.triangles_rasterized,
                "pixels": scene.render.width as u64 * scene.render.height as u64,
                "pixels_shaded": frame.stats.pixels_shaded,
                "width": scene.render.width,
                "height": scene.render.height,
                "shading": format!("{:?}", scene.render.shading).to_lowercase(),
                "threads": r.threads(),
                "simd": r.simd().name(),
            });
            println!("{json}");
            Ok(())
        }
        Command::Gallery {
            output,
            scenes,
            only,
            scale,
            threads,
        } => {
            let n = gallery::run(&gallery::Options {
                output: output.clone(),
                scenes,
                only,
                scale,
                threads,
                progress: true,
            })
            .map_err(Failure)?;
            eprintln!(
                "litpipe: wrote {n} figures and {}",
                output.join("index.html").display()
            );
            Ok(())
        }
        Command::Serve(args) => serve::run(args),
        Command::Batch(args) => batch::run(args),
        Command::Turntable(args) => turntable::run(args),
        Command::Mesh { command } => {
            let json = match command {
                MeshCommand::Info { file } => mesh_cmd::info(&file),
                MeshCommand::Check { file, tolerance } => mesh_cmd::check(&file, tolerance),
                MeshCommand::Fix {
                    file,
                    output,
                    normals,
                    crease_angle,
                    tolerance,
                } => mesh_cmd::fix(&file, &output, normals, crease_angle, tolerance),
            }
            .map_err(Failure)?;
            // A closed pipe (`| head`) is not an error worth a message.
            let text = serde_json::to_string_pretty(&json).expect("JSON values print");
            let _ = writeln!(std::io::stdout(), "{text}");
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // A bug must still end in one line and a non-zero status, never a backtrace.
    std::panic::set_hook(Box::new(|info| {
        eprintln!("litpipe: internal error: {info}");
    }));
    match std::panic::catch_unwind(|| run(cli)) {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(Failure(message))) => {
            eprintln!("litpipe: error: {message}");
            ExitCode::FAILURE
        }
        Err(_) => ExitCode::from(101),
    }
}

/// The process's peak resident memory against what the frame needs at least: the meshes
/// (positions, normals, indices) and a framebuffer as GL keeps one (RGBA8 colour and a 32-bit
/// depth per pixel). Peak RSS also counts the program itself and the loading of the scene, so
/// the ratio is an upper bound. `null` where the system does not report a peak (not Linux).
/// The process's peak resident memory (VmHWM) in bytes, where Linux tells it.
pub(crate) fn peak_rss_bytes() -> Option<usize> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: usize = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

fn memory_report(scene: &litpipe::Scene) -> serde_json::Value {
    let mesh_bytes: usize = scene
        .objects
        .iter()
        .map(|o| {
            let m = &o.mesh;
            12 * (m.positions().len() + m.normals().len() + m.triangles().len())
        })
        .sum();
    let framebuffer_bytes = 8 * scene.render.width as usize * scene.render.height as usize;
    let peak = peak_rss_bytes();
    serde_json::json!({
        "peak_rss_bytes": peak,
        "mesh_bytes": mesh_bytes,
        "framebuffer_bytes": framebuffer_bytes,
        "peak_over_mesh_and_framebuffer":
            peak.map(|p| p as f64 / (mesh_bytes + framebuffer_bytes) as f64),
    })
}
