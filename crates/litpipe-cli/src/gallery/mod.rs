//! `litpipe gallery -o DIR`: the lecture's figures, each from a scene file under
//! `scenes/gallery/` (embedded in the binary and copied to `DIR/scenes/`), plus the plots and
//! overlays that explain them, and an `index.html` that shows every image with its slide, its
//! parameters and what to look at.

pub mod analysis;
mod describe;
pub mod draw;
mod fig_artifacts;
mod fig_color;
mod fig_light;
mod fig_shading;
mod html;
mod overlay;
pub mod plot;
pub mod scenes;
#[cfg(test)]
mod tests;

use draw::Canvas;
use litpipe::{Frame, Outputs, Renderer, Scene};
use litpipe_io::LoadError;
use std::path::{Path, PathBuf};

/// One figure of the gallery.
pub struct Figure {
    /// The file stem of its image, `DIR/<id>.png`; also what `--only` takes.
    pub id: &'static str,
    /// The lecture's slide or slides it illustrates.
    pub slide: &'static str,
    /// A title.
    pub title: &'static str,
    /// One sentence on what to look at.
    pub look: &'static str,
    /// The scene files it renders (names under `scenes/gallery/`).
    pub scenes: &'static [&'static str],
    /// Renders the figure.
    pub make: fn(&Ctx) -> Result<Made, String>,
}

/// A rendered figure: its image and the parameters to show beside it.
pub struct Made {
    pub image: Canvas,
    pub params: Vec<String>,
}

/// Every figure, in slide order.
pub fn figures() -> Vec<&'static Figure> {
    fig_light::FIGURES
        .iter()
        .chain(fig_color::FIGURES)
        .chain(fig_shading::FIGURES)
        .chain(fig_artifacts::FIGURES)
        .collect()
}

/// Samples per pixel of the gallery's figures.
pub const GALLERY_SAMPLES: u32 = 4;

/// What a figure needs: the renderer, the folder its scene files are read from, and the size
/// factor.
pub struct Ctx {
    renderer: Renderer,
    scene_dir: PathBuf,
    /// Every image side is multiplied by this (1 for the real gallery; tests use less).
    pub scale: f32,
}

impl Ctx {
    /// A context reading scenes from `scene_dir`.
    pub fn new(scene_dir: &Path, scale: f32, threads: usize) -> Result<Ctx, String> {
        Ok(Ctx {
            renderer: Renderer::new(threads).map_err(|e| e.to_string())?,
            scene_dir: scene_dir.to_path_buf(),
            scale,
        })
    }

    /// Loads `scenes/gallery/<name>`, scales its image size and anti-aliases it
    /// ([`GALLERY_SAMPLES`] per pixel, unless the file asks for more than one itself).
    pub fn scene(&self, name: &str) -> Result<Scene, String> {
        let mut scene =
            litpipe_io::scene_file::load(&self.scene_dir.join(name)).map_err(|e| e.to_string())?;
        if scene.render.samples == 1 {
            scene.render.samples = GALLERY_SAMPLES;
        }
        let (w, h) = (scene.render.width, scene.render.height);
        self.resize(&mut scene, w, h);
        Ok(scene)
    }

    /// [`Ctx::scene`] with one sample per pixel (unless the file asks for more): for the
    /// figures whose plots and checks read single pixels of one triangle each (profiles
    /// across flat bands, the highlight's pixel, the terms' extremes). They show the same
    /// scene anti-aliased ([`Ctx::render_shown`]).
    pub fn scene_one_sample(&self, name: &str) -> Result<Scene, String> {
        let mut scene = self.scene(name)?;
        if scene.render.samples == GALLERY_SAMPLES {
            scene.render.samples = 1;
        }
        Ok(scene)
    }

    /// Sets the image size to `width x height` times the scale.
    pub fn resize(&self, scene: &mut Scene, width: u32, height: u32) {
        scene.render.width = ((width as f32 * self.scale).round() as u32).max(8);
        scene.render.height = ((height as f32 * self.scale).round() as u32).max(8);
    }

    /// Renders the colour image and the unclamped linear image, plus `extra` planes.
    pub fn render(&self, scene: &Scene, extra: Outputs) -> Result<Frame, String> {
        let outputs = Outputs {
            linear: true,
            ..extra
        };
        self.renderer
            .render_with(scene, outputs)
            .map_err(|e| e.to_string())
    }

    /// The colour image of `scene` as a figure shows it: at [`GALLERY_SAMPLES`] per pixel
    /// (or the scene's own count, if more), for the figures whose data come from a
    /// single-sample render ([`Ctx::scene_one_sample`]).
    pub fn render_shown(&self, scene: &Scene) -> Result<Frame, String> {
        let mut shown = scene.clone();
        shown.render.samples = shown.render.samples.max(GALLERY_SAMPLES);
        self.render(&shown, Outputs::default())
    }

    /// Line widths and similar sizes, scaled with the image but never below 1 pixel.
    pub fn px(&self, v: f32) -> f32 {
        (v * self.scale).max(1.0)
    }
}

/// Options of `litpipe gallery`.
pub struct Options {
    pub output: PathBuf,
    /// Read the scene files from this folder instead of the built-in copies.
    pub scenes: Option<PathBuf>,
    /// Render only these figures (by id).
    pub only: Vec<String>,
    pub scale: f32,
    pub threads: usize,
    /// Draw a progress bar on stderr (when it is a terminal).
    pub progress: bool,
}

fn io_error(e: LoadError) -> String {
    e.to_string()
}

/// Renders the gallery into `options.output`. Every image is rendered before anything but the
/// scene copies is written, and each file is written atomically, so a failure leaves no
/// half-made gallery: no index.html and no images of the failed run.
pub fn run(options: &Options) -> Result<usize, String> {
    let out = &options.output;
    if !(options.scale > 0.0 && options.scale <= 4.0) {
        return Err(format!("--scale must be in (0, 4], got {}", options.scale));
    }
    let chosen: Vec<&Figure> = figures()
        .into_iter()
        .filter(|f| options.only.is_empty() || options.only.iter().any(|o| o == f.id))
        .collect();
    if let Some(unknown) = options
        .only
        .iter()
        .find(|o| !figures().iter().any(|f| f.id == o.as_str()))
    {
        let ids: Vec<&str> = figures().iter().map(|f| f.id).collect();
        return Err(format!(
            "--only: no figure \"{unknown}\"; the figures are: {}",
            ids.join(", ")
        ));
    }
    std::fs::create_dir_all(out).map_err(|e| io_error(LoadError::io(out, &e)))?;
    // The scene files, as the user can copy and edit them, and as the figures read them.
    let scene_copy = out.join("scenes");
    std::fs::create_dir_all(&scene_copy).map_err(|e| io_error(LoadError::io(&scene_copy, &e)))?;
    for (name, text) in scenes::FILES {
        let text = match &options.scenes {
            None => text.to_string(),
            Some(dir) => {
                let p = dir.join(name);
                std::fs::read_to_string(&p).map_err(|e| io_error(LoadError::io(&p, &e)))?
            }
        };
        litpipe_io::image::write_atomically(&scene_copy.join(name), text.as_bytes())
            .map_err(io_error)?;
    }
    let ctx = Ctx::new(&scene_copy, options.scale, options.threads)?;

    let bar = if options.progress {
        indicatif::ProgressBar::new(chosen.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} figures  {msg}")
            .expect("a valid template"),
    );
    let mut made = Vec::with_capacity(chosen.len());
    for figure in &chosen {
        bar.set_message(figure.id);
        let m = (figure.make)(&ctx).map_err(|e| format!("figure {}: {e}", figure.id))?;
        made.push((*figure, m));
        bar.inc(1);
    }
    bar.finish_and_clear();

    for (figure, m) in &made {
        let path = out.join(format!("{}.png", figure.id));
        litpipe_io::image::write_png(&path, m.image.width, m.image.height, &m.image.rgb)
            .map_err(io_error)?;
    }
    let bar_path = out.join("heat-scale.png");
    let scale_bar = draw::heat_bar(256, 12);
    litpipe_io::image::write_png(&bar_path, scale_bar.width, scale_bar.height, &scale_bar.rgb)
        .map_err(io_error)?;
    let index = html::index(&made);
    litpipe_io::image::write_atomically(&out.join("index.html"), index.as_bytes())
        .map_err(io_error)?;
    Ok(made.len())
}
