//! The pipeline: a sort-middle tiled rasterizer (Molnar et al. 1994), in stage order.
//!
//! ```text
//! vertex ──► clip ──► setup + binning ──► per tile: raster ──► shade ──► output
//! (par over   (per     (par over fixed      (par over tiles; each replays its triangles in
//!  vertices)   tri)     triangle chunks)      submission order, so the image never depends
//!                                              on the number of threads)
//! ```
//!
//! Data between stages lives in flat arrays owned by the [`Renderer`] and reused from frame to
//! frame; the per-pixel loops do no allocation and no dynamic dispatch.
//!
//! Modules, each using only those before it: `frame` (what every stage reads or writes for a
//! frame), `viewport` (outcodes, the viewport and the fixed-point grid), `batch` (the equation
//! over arrays of points), then the stages `vertex`, `clip`, `setup`, `raster`, `shade` and
//! [`output`] (the encoding, which uses no other module and which shade calls per pixel).
//! This module runs them.

/// Defines a pair of functions compiled for the AVX2 and the AVX-512 level, each a call to an
/// `#[inline(always)]` generic function that the target features then apply to:
///
/// ```text
/// simd_fns! {
///     fn (name_avx2, name_avx512)(x: &[f32]) -> f32 {
///         avx2: body::<16>(x),
///         avx512: body::<16>(x),
///     }
/// }
/// ```
///
/// The target features are named here once for the whole pipeline. Calling either function
/// is `unsafe`: the caller checks the level with `SimdLevel::is_supported`.
macro_rules! simd_fns {
    (
        fn ($avx2:ident, $avx512:ident)($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)? {
            avx2: $body2:expr,
            avx512: $body512:expr $(,)?
        }
    ) => {
        /// The AVX2 level (with FMA and the bit extensions every AVX2 CPU has).
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt,popcnt")]
        fn $avx2($($arg: $ty),*) $(-> $ret)? {
            $body2
        }

        /// The AVX-512 level (F, VL, BW and DQ, and the bit extensions).
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx512f,avx512vl,avx512bw,avx512dq,bmi1,bmi2,lzcnt,popcnt")]
        fn $avx512($($arg: $ty),*) $(-> $ret)? {
            $body512
        }
    };
}

// What the stages share; none of these uses a stage.
pub(crate) mod batch;
pub(crate) mod frame;
pub(crate) mod viewport;
// The stages, in pipeline order: each uses the modules above and the earlier stages only,
// except that shade calls output's encoding per pixel (output uses no other module).
pub(crate) mod clip;
pub mod output;
pub(crate) mod raster;
pub(crate) mod raster_ms;
pub(crate) mod setup;
pub(crate) mod shade;
pub(crate) mod vertex;

use frame::{FrameContext, FrameTarget};
pub use frame::{Outputs, SimdLevel};

use crate::lighting::EyeLight;
use crate::scene::{Material, Scene, Shading};
use crate::validate::{self, SceneError};
use glam::Vec3;
use rayon::prelude::*;
use std::sync::Mutex;

/// The equation's terms as unclamped RGB `f32` images (see [`Outputs::terms`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TermImages {
    /// `E`.
    pub emission: Vec<f32>,
    /// `ka Oa Ia`.
    pub ambient: Vec<f32>,
    /// The diffuse terms of all lights.
    pub diffuse: Vec<f32>,
    /// The specular terms of all lights.
    pub specular: Vec<f32>,
    /// The chosen light's diffuse plus specular, if one was chosen.
    pub light: Option<Vec<f32>>,
}

/// Counts of what a frame did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FrameStats {
    /// Triangles submitted.
    pub triangles: usize,
    /// Triangles (after clipping) that reached the rasterizer.
    pub triangles_rasterized: usize,
    /// Pixels covered by a triangle after the depth test.
    pub pixels_shaded: usize,
}

/// A rendered image.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// RGB bytes, row 0 at the top, `3 * width * height` of them. With several samples per
    /// pixel, the mean of the samples' clamped colours in linear light, encoded; with
    /// [`Frame::alpha`], the mean over the covered samples only.
    pub color: Vec<u8>,
    /// With `RenderSettings::alpha`: one byte per pixel, `round(255 covered / samples)`, the
    /// fraction of the pixel's samples that a triangle covers (straight alpha: the colour is
    /// not premultiplied, and composited over the background in linear light it gives the
    /// image without alpha).
    pub alpha: Option<Vec<u8>>,
    /// Unclamped linear RGB, if requested.
    pub linear: Option<Vec<f32>>,
    /// Window depth, if requested.
    pub depth: Option<Vec<f32>>,
    /// Coverage counts, if requested.
    pub coverage: Option<Vec<u32>>,
    /// Eye-space positions, if requested.
    pub position: Option<Vec<f32>>,
    /// Eye-space shading normals, if requested.
    pub normal: Option<Vec<f32>>,
    /// The equation's terms, if requested.
    pub terms: Option<TermImages>,
    /// What the frame did.
    pub stats: FrameStats,
}

impl Frame {
    /// The RGBA bytes, `4 * width * height` of them (alpha 255 where there is no alpha plane).
    pub fn rgba(&self) -> Vec<u8> {
        let alpha = |i: usize| self.alpha.as_ref().map_or(255, |a| a[i]);
        self.color
            .chunks_exact(3)
            .enumerate()
            .flat_map(|(i, c)| [c[0], c[1], c[2], alpha(i)])
            .collect()
    }

    /// The bytes of pixel `(x, y)`.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        let i = 3 * (y as usize * self.width as usize + x as usize);
        [self.color[i], self.color[i + 1], self.color[i + 2]]
    }

    /// The unclamped linear intensity of pixel `(x, y)`, if it was requested.
    pub fn linear_pixel(&self, x: u32, y: u32) -> Option<Vec3> {
        let i = 3 * (y as usize * self.width as usize + x as usize);
        self.linear
            .as_ref()
            .map(|l| Vec3::new(l[i], l[i + 1], l[i + 2]))
    }
}

/// Why a render failed.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The scene has a value out of range.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The requested light does not exist.
    #[error("there is no light {index} to show: the scene has {n_lights} lights (counted from 0)")]
    NoSuchLight {
        /// The index asked for.
        index: usize,
        /// How many lights the scene has.
        n_lights: usize,
    },
    /// The CPU cannot run the requested SIMD level.
    #[error("this CPU does not support SIMD level {0}")]
    Simd(&'static str),
    /// The thread pool could not be started.
    #[error("could not start {threads} rendering threads: {message}")]
    Threads {
        /// Threads asked for.
        threads: usize,
        /// The system's reason.
        message: String,
    },
}

/// How long each stage of the last frame took (zero where the platform has no clock, as on
/// wasm32-unknown-unknown). Stages run one after the other, each on every thread.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StageTimes {
    /// Stage 1: transforms, and per-vertex lighting for Gouraud shading (which runs after
    /// setup, for the vertices of the triangles it kept).
    pub vertex: std::time::Duration,
    /// Stages 2-3: clipping, triangle setup and binning (and flat shading's lighting).
    pub setup: std::time::Duration,
    /// Stages 4-6: per tile, rasterization, shading and output.
    pub tiles: std::time::Duration,
}

impl StageTimes {
    /// The whole frame.
    pub fn total(&self) -> std::time::Duration {
        self.vertex + self.setup + self.tiles
    }
}

/// A clock that reads zero where there is none.
#[derive(Clone, Copy)]
struct Clock(#[cfg(not(all(target_family = "wasm", target_os = "unknown")))] std::time::Instant);

impl Clock {
    fn start() -> Self {
        Clock(
            #[cfg(not(all(target_family = "wasm", target_os = "unknown")))]
            std::time::Instant::now(),
        )
    }

    /// The time since the last lap (or the start), and restarts.
    fn lap(&mut self) -> std::time::Duration {
        #[cfg(not(all(target_family = "wasm", target_os = "unknown")))]
        {
            let now = std::time::Instant::now();
            let d = now - self.0;
            self.0 = now;
            d
        }
        #[cfg(all(target_family = "wasm", target_os = "unknown"))]
        std::time::Duration::ZERO
    }
}

/// Memory reused from frame to frame.
#[derive(Default)]
struct Scratch {
    /// The last frame's stage times.
    times: StageTimes,
    /// `FrameContext`'s lists, kept between frames.
    lights: Vec<EyeLight>,
    materials: Vec<Material>,
    vertices: vertex::VertexStream,
    objects: Vec<vertex::ObjectInfo>,
    /// One set of tile buffers per worker thread, indexed by rayon's thread index.
    tiles: Vec<Mutex<TileScratch>>,
    chunks: Vec<setup::Chunk>,
}

/// Renders scenes with a fixed number of threads, reusing its memory between frames.
pub struct Renderer {
    /// `None` where no thread can be started (wasm32-unknown-unknown): frames then run on the
    /// calling thread, to which rayon's global pool falls back there.
    pool: Option<rayon::ThreadPool>,
    scratch: Mutex<Scratch>,
    simd: SimdLevel,
}

impl Renderer {
    /// A renderer with `threads` worker threads; 0 means one per core. On
    /// wasm32-unknown-unknown, which has no threads, it renders on the calling thread whatever
    /// `threads` is.
    pub fn new(threads: usize) -> Result<Self, RenderError> {
        if cfg!(all(target_family = "wasm", not(target_feature = "atomics"))) {
            return Ok(Renderer {
                pool: None,
                scratch: Mutex::new(Scratch::default()),
                simd: SimdLevel::detect(),
            });
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("litpipe-{i}"))
            .build()
            .map_err(|e| RenderError::Threads {
                threads,
                message: e.to_string(),
            })?;
        Ok(Renderer {
            pool: Some(pool),
            scratch: Mutex::new(Scratch::default()),
            simd: SimdLevel::detect(),
        })
    }

    /// A renderer with `threads` threads that shades at SIMD level `simd` (for tests and
    /// benchmarks; [`Renderer::new`] picks the best level).
    pub fn with_simd(threads: usize, simd: SimdLevel) -> Result<Self, RenderError> {
        if !simd.is_supported() {
            return Err(RenderError::Simd(simd.name()));
        }
        let mut r = Renderer::new(threads)?;
        r.simd = simd;
        Ok(r)
    }

    /// The SIMD level in use.
    pub fn simd(&self) -> SimdLevel {
        self.simd
    }

    /// How long each stage of the last frame rendered by this renderer took.
    pub fn last_stage_times(&self) -> StageTimes {
        self.scratch.lock().unwrap_or_else(|e| e.into_inner()).times
    }

    /// The number of worker threads.
    pub fn threads(&self) -> usize {
        self.pool.as_ref().map_or(1, |p| p.current_num_threads())
    }

    /// Renders the encoded colour image.
    pub fn render(&self, scene: &Scene) -> Result<Frame, RenderError> {
        self.render_with(scene, Outputs::default())
    }

    /// Renders the colour image and the extra `outputs`.
    pub fn render_with(&self, scene: &Scene, outputs: Outputs) -> Result<Frame, RenderError> {
        let mut frame = Frame::default();
        self.render_into(scene, outputs, &mut frame)?;
        Ok(frame)
    }

    /// Renders into `frame`, reusing its memory: rendering frame after frame of the same size
    /// allocates nothing in steady state.
    pub fn render_into(
        &self,
        scene: &Scene,
        outputs: Outputs,
        frame: &mut Frame,
    ) -> Result<(), RenderError> {
        validate::scene(scene)?;
        if let Some(index) = outputs.light
            && index >= scene.lights.len()
        {
            return Err(RenderError::NoSuchLight {
                index,
                n_lights: scene.lights.len(),
            });
        }
        let mut guard = self.scratch.lock().unwrap_or_else(|e| e.into_inner());
        let scratch: &mut Scratch = &mut guard;
        let simd = self.simd;
        match &self.pool {
            Some(pool) => pool.install(|| render_frame(scene, outputs, simd, scratch, frame)),
            None => render_frame(scene, outputs, simd, scratch, frame),
        }
        Ok(())
    }
}

/// One worker's memory for the tile stage: the rasterizer's buffers, shading's G-buffer
/// for Phong and Gouraud shading many pixels at a time, and the sample planes of a
/// multisampled frame (none until one is rendered).
struct TileScratch {
    raster: raster::TileBuffers,
    gbuffer: shade::GBuffer,
    samples: raster_ms::SampleBuffers,
}

impl TileScratch {
    fn new() -> Self {
        TileScratch {
            raster: raster::TileBuffers::new(),
            gbuffer: shade::GBuffer::new(),
            samples: raster_ms::SampleBuffers::new(),
        }
    }
}

/// The most tiles the tile stage hands a thread at a time (see `render_frame`).
const TILES_PER_TASK: usize = 2;

/// One frame, on the current rayon pool.
fn render_frame(
    scene: &Scene,
    outputs: Outputs,
    simd: SimdLevel,
    scratch: &mut Scratch,
    frame: &mut Frame,
) {
    let mut clock = Clock::start();
    let Scratch {
        times,
        lights,
        materials,
        vertices,
        objects,
        tiles,
        chunks,
    } = scratch;
    let ctx = FrameContext::new(
        scene,
        outputs,
        simd,
        std::mem::take(lights),
        std::mem::take(materials),
    );
    let viewport = viewport::Viewport::new(ctx.settings.width, ctx.settings.height);
    let workers = rayon::current_num_threads() + 1;
    if tiles.len() < workers {
        tiles.resize_with(workers, || Mutex::new(TileScratch::new()));
    }

    // 1. Vertex stage.
    vertex::run(scene, &ctx, &viewport, vertices, objects);
    let triangles = vertex::Triangles::new(scene, objects);
    times.vertex = clock.lap();

    // The meshes' clusters for culling back faces whole, built on a mesh's first frame here
    // between stages, not inside the setup tasks (see `Mesh::clusters`).
    if ctx.settings.cull == crate::scene::Cull::Back {
        for object in &scene.objects {
            object.mesh.clusters();
        }
    }

    // 2-3. Clipping, setup and binning, in chunks of triangles (`setup::chunk_size`).
    let n_triangles = triangles.len();
    let size = setup::chunk_size(n_triangles);
    let n_chunks = n_triangles.div_ceil(size);
    chunks.resize_with(n_chunks.max(chunks.len()), setup::Chunk::default);
    let chunks = &mut chunks[..n_chunks];
    chunks.par_iter_mut().enumerate().for_each(|(c, chunk)| {
        let start = c * size;
        let end = (start + size).min(n_triangles);
        setup::setup_chunk(start..end, &ctx, &viewport, vertices, triangles, chunk);
    });

    times.setup = clock.lap();

    // 1, continued: Gouraud's vertex lighting, for the vertices the surviving triangles use.
    vertex::light_needed(scene, &ctx, vertices, objects);
    times.vertex += clock.lap();

    // 4-6. Per tile: raster, shade, output.
    let n_pixels = (viewport.width * viewport.height) as usize;
    frame.width = viewport.width;
    frame.height = viewport.height;
    // Every pixel of every plane is written below, so old contents need no clearing.
    frame.color.resize(3 * n_pixels, 0);
    reuse(&mut frame.linear, outputs.linear, 3 * n_pixels);
    reuse(&mut frame.alpha, ctx.settings.alpha, n_pixels);
    reuse(&mut frame.depth, outputs.depth, n_pixels);
    reuse(&mut frame.coverage, outputs.coverage, n_pixels);
    reuse(&mut frame.position, outputs.position, 3 * n_pixels);
    reuse(&mut frame.normal, outputs.normal, 3 * n_pixels);
    if ctx.terms {
        let t = frame.terms.get_or_insert_with(TermImages::default);
        for plane in [
            &mut t.emission,
            &mut t.ambient,
            &mut t.diffuse,
            &mut t.specular,
        ] {
            plane.resize(3 * n_pixels, 0.0);
        }
        reuse(&mut t.light, outputs.light.is_some(), 3 * n_pixels);
    } else {
        frame.terms = None;
    }
    frame.stats = FrameStats {
        triangles: n_triangles,
        triangles_rasterized: chunks.iter().map(|c| c.tris.len()).sum(),
        pixels_shaded: 0,
    };
    let target = FrameTarget {
        width: viewport.width as usize,
        color: frame.color.as_mut_ptr(),
        linear: frame
            .linear
            .as_mut()
            .map_or(std::ptr::null_mut(), |v| v.as_mut_ptr()),
        depth: frame
            .depth
            .as_mut()
            .map_or(std::ptr::null_mut(), |v| v.as_mut_ptr()),
        coverage: frame
            .coverage
            .as_mut()
            .map_or(std::ptr::null_mut(), |v| v.as_mut_ptr()),
        position: frame
            .position
            .as_mut()
            .map_or(std::ptr::null_mut(), |v| v.as_mut_ptr()),
        normal: frame
            .normal
            .as_mut()
            .map_or(std::ptr::null_mut(), |v| v.as_mut_ptr()),
        alpha: frame
            .alpha
            .as_mut()
            .map_or(std::ptr::null_mut(), |v| v.as_mut_ptr()),
        terms: match frame.terms.as_mut() {
            None => [std::ptr::null_mut(); 5],
            Some(t) => [
                t.emission.as_mut_ptr(),
                t.ambient.as_mut_ptr(),
                t.diffuse.as_mut_ptr(),
                t.specular.as_mut_ptr(),
                t.light
                    .as_mut()
                    .map_or(std::ptr::null_mut(), |v| v.as_mut_ptr()),
            ],
        },
    };
    let inputs = shade::ShadeInputs {
        ctx: &ctx,
        vertices,
        triangles,
        chunks,
    };
    // What shading reads at the triangles' corners, for the rasterizer to ask for ahead.
    let attributes: raster::Attributes = match ctx.settings.shading {
        Shading::Flat => [&[], &[]],
        Shading::Gouraud if ctx.settings.two_sided => [&vertices.color_front, &vertices.color_back],
        Shading::Gouraud => [&vertices.color_front, &[]],
        Shading::Phong => [&vertices.eye_position, &vertices.eye_normal],
    };
    let (samples, alpha) = (ctx.settings.samples, ctx.settings.alpha);
    let multisample = samples > 1;
    let shade_one = |tile: usize| {
        // Safety of the lock: each worker only ever takes its own buffers.
        let worker = rayon::current_thread_index()
            .unwrap_or(0)
            .min(tiles.len() - 1);
        let tx = tile as u32 % viewport.tiles_x;
        let ty = tile as u32 / viewport.tiles_x;
        let rect = [
            (tx * viewport::TILE) as i32,
            (ty * viewport::TILE) as i32,
            ((tx + 1) * viewport::TILE).min(viewport.width) as i32 - 1,
            ((ty + 1) * viewport::TILE).min(viewport.height) as i32 - 1,
        ];
        // A tile no triangle touches is background: no buffers to clear, nothing to shade.
        if outputs.wants_only_color() && chunks.iter().all(|c| c.bins.tile(tile).is_empty()) {
            shade::fill_background(&inputs, rect, &target);
            if alpha {
                shade::resolve::write_alpha(rect, None, &target);
            }
            return 0;
        }
        let mut guard = tiles[worker].lock().unwrap_or_else(|e| e.into_inner());
        let TileScratch {
            raster: buf,
            gbuffer,
            samples: sample_buffers,
        } = &mut *guard;
        if multisample {
            // Coverage and depth per sample, then the pixel-level buffers the tile paths
            // shade: the pixels one triangle covers whole, and the mixed ones listed.
            buf.binned = chunks.iter().map(|c| c.bins.tile(tile).len()).sum();
            raster_ms::raster_tile_ms(
                ctx.simd,
                chunks,
                (tile, rect),
                sample_buffers,
                samples,
                outputs.coverage,
            );
            raster_ms::classify(sample_buffers, samples, rect, buf);
        } else {
            raster::raster_tile(
                ctx.simd,
                chunks,
                (tile, rect),
                buf,
                outputs.coverage,
                attributes,
            );
        }
        shade::shade_tile(&inputs, rect, buf, gbuffer, &target, outputs);
        if alpha {
            shade::resolve::write_alpha(rect, Some(&buf.id), &target);
        }
        let mut mixed = 0;
        if multisample {
            shade::resolve::resolve_tile(
                &inputs,
                rect,
                sample_buffers,
                buf,
                gbuffer,
                &target,
                outputs,
            );
            mixed = sample_buffers.mixed.len();
        }
        // Counted in u32, which vectorises (a usize count does not, on baseline x86-64).
        mixed
            + buf
                .id
                .iter()
                .map(|&id| u32::from(id != raster::NO_TRIANGLE))
                .sum::<u32>() as usize
    };
    // Rayon splits the tiles into halves, quarters and so on, each thread working through a
    // contiguous stretch of the image (neighbouring tiles share set-up records and frame rows
    // in its caches). A stretch it has started is never split again, so without a limit the
    // stage ended with one thread finishing a long stretch of crowded tiles while the other
    // waited; at most `TILES_PER_TASK` tiles per stretch, the threads end within a few tiles of
    // each other. Tiles write disjoint pixels, so the schedule changes no output.
    let shaded: usize = (0..viewport.n_tiles())
        .into_par_iter()
        .with_max_len(TILES_PER_TASK)
        .map(shade_one)
        .sum();
    frame.stats.pixels_shaded = shaded;
    times.tiles = clock.lap();
    (*lights, *materials) = (ctx.lights, ctx.materials);
}

/// Keeps, resizes or drops an optional plane.
fn reuse<T: Copy + Default>(plane: &mut Option<Vec<T>>, wanted: bool, len: usize) {
    if wanted {
        plane.get_or_insert_with(Vec::new).resize(len, T::default());
    } else {
        *plane = None;
    }
}
