//! Phong shading: the vertex normals and eye-space positions interpolated, the normal
//! renormalised and the equation evaluated per pixel (slide 28), a pixel at a time (the
//! reference) or in three passes over the tile's G-buffer. Vertex colours are interpolated per
//! pixel too, and multiply `Oa` and `Od` there; a frame with vertex colours runs the passes'
//! `COLORED` variant, which carries them through the G-buffer (1 for the objects without).

use super::encode::{encode_lanes, packed_background, write_rows};
use super::gbuffer::{GBuffer, GROUP, STAGE};
use super::planes::{Corners, LanePlanes, Planes};
use super::runs::{DIRECT_RUN, Runs, cache_pays, cached, dense, lane_numbers};
use super::{ShadeInputs, material_of, shade_pixel};
#[cfg(target_arch = "x86_64")]
use crate::lanes::{Avx2x8, Avx2x16};
use crate::lanes::{Lanes, V3, Wide};
use crate::lighting::{Tint, illuminate_lanes};
use crate::pipeline::batch::{self, material_gather, material_splat};
use crate::pipeline::frame::{FrameContext, FrameTarget, SimdLevel};
use crate::pipeline::output;
use crate::pipeline::raster::{NO_TRIANGLE, Rect, TileBuffers};
use crate::pipeline::setup::{Chunk, TriSetup};
use crate::pipeline::viewport::TILE;
use crate::scene::{Interpolation, Shading};
use glam::Vec3;

/// Eye-space positions and shading normals (not yet renormalised, already flipped for
/// two-sided back faces) of a set-up triangle as attribute planes: computed once per triangle
/// and reused for each of its pixels.
#[derive(Clone, Copy)]
pub(crate) struct TriGeometry {
    pub(super) planes: Planes<6>,
}

impl TriGeometry {
    #[inline(always)]
    pub(crate) fn new(inputs: &ShadeInputs, chunk: &Chunk, tri: &TriSetup) -> Self {
        let ctx = inputs.ctx;
        let corners = Corners::of(chunk, tri);
        let v = inputs.vertices;
        let mut n = if ctx.settings.shading == Shading::Flat {
            // The face normal of the original corners, as flat shading's colour has it.
            let p = tri.corners.map(|i| v.eye_position[i as usize].into());
            let object = inputs.triangles.objects[tri.object as usize];
            let sign = if object.mirrored { -1.0 } else { 1.0 };
            [batch::centroid_and_normal(&p, sign).1.into(); 3]
        } else {
            corners.values(&v.eye_normal)
        };
        if tri.back_facing() && ctx.settings.two_sided {
            n = n.map(|n| -n);
        }
        let p = corners.values(&v.eye_position);
        let values = std::array::from_fn(|i| [p[i].x, p[i].y, p[i].z, n[i].x, n[i].y, n[i].z]);
        TriGeometry {
            planes: Planes::new(tri, ctx.settings.interpolation, values),
        }
    }

    /// The eye-space position and unit shading normal at pixel `(x, y)`.
    #[inline]
    pub(crate) fn at(&self, x: i32, y: i32) -> (Vec3, Vec3) {
        let (dx, dy) = self.planes.offsets(x, y);
        let (p, n) = self
            .planes
            .splat::<f32>()
            .position_normal(dx, dy, self.planes.perspective);
        (p.into(), n.into())
    }
}

/// Phong: the vertex colour of a coloured object's triangle at pixel `(x, y)`, interpolated
/// as its positions and normals are (perspective-correct, or in screen space); `None` for an
/// object without vertex colours.
#[inline]
pub(crate) fn surface_color(
    inputs: &ShadeInputs,
    chunk: &Chunk,
    tri: &TriSetup,
    x: i32,
    y: i32,
) -> Option<Vec3> {
    if !inputs.triangles.objects[tri.object as usize].colored {
        return None;
    }
    let planes = color_planes(inputs, chunk, tri);
    let (dx, dy) = planes.offsets(x, y);
    Some(planes.splat::<f32>().surface_color(dx, dy).into())
}

/// The planes of a triangle's vertex colours, with the same origin as its [`TriGeometry`]'s
/// (both are the first pixel of its bounding box), or [`Planes::WHITE`] for an object without
/// vertex colours: exactly 1 at every pixel, so that the `COLORED` passes shade it with the
/// bits of the equation without the factor.
#[inline(always)]
pub(super) fn color_planes(inputs: &ShadeInputs, chunk: &Chunk, tri: &TriSetup) -> Planes<3> {
    if !inputs.triangles.objects[tri.object as usize].colored {
        return Planes::WHITE;
    }
    let c = Corners::of(chunk, tri).values(&inputs.vertices.colors);
    let interpolation = inputs.ctx.settings.interpolation;
    Planes::new(tri, interpolation, c.map(|c| c.to_array()))
}

/// Phong shading one pixel at a time with [`shade_pixel`]: the reference for the many-wide path.
pub(super) fn shade_tile_reference(
    inputs: &ShadeInputs,
    rect: Rect,
    buf: &TileBuffers,
    target: &FrameTarget,
) {
    let encoding = inputs.ctx.settings.encoding;
    let background = output::encode(inputs.ctx.settings.background, encoding);
    let width = (rect[2] - rect[0] + 1) as usize;
    for y in rect[1]..=rect[3] {
        let start = ((y - rect[1]) as u32 * TILE) as usize;
        // Safety: tiles are disjoint, so this tile's rows are written by this thread alone,
        // and `rect` lies inside the image.
        let row = unsafe { target.color_row(y as usize, rect[0] as usize, width) };
        for (k, out) in row.chunks_exact_mut(3).enumerate() {
            let id = buf.id[start + k];
            let bytes = if id == NO_TRIANGLE {
                background
            } else {
                output::encode(shade_pixel(inputs, id, rect[0] + k as i32, y), encoding)
            };
            out.copy_from_slice(&bytes);
        }
    }
}

/// Phong shading many pixels at a time: pass 1 interpolates every visible pixel's eye-space
/// position and normal (and, in a frame with vertex colours, its surface colour) into the
/// tile's G-buffer (structure of arrays), pass 2 evaluates the equation on groups of 8 or 16
/// with [`illuminate_lanes`] and writes each pixel's bytes, pass 3 writes the rows. The result
/// is bit-identical to the per-pixel path: pass 1 is the same [`LanePlanes::position_normal`]
/// as [`geometry`](super::geometry) and the same [`LanePlanes::surface_color`] as
/// [`surface_color`], pass 2 the same equation with the same operations per lane (a colour of
/// exactly 1 for an object without vertex colours in a coloured frame: `Oa 1 = Oa`).
pub(super) fn shade_tile_lanes(
    inputs: &ShadeInputs,
    rect: Rect,
    buf: &TileBuffers,
    gb: &mut GBuffer,
    target: &FrameTarget,
) {
    let ctx = inputs.ctx;
    let colored = !inputs.vertices.colors.is_empty();
    // Pass 1: geometry of the visible pixels.
    let count = geometry_dispatch(ctx.simd, colored, inputs, rect, &buf.id, buf.binned, gb);
    // Pad the last group with copies of the last pixel.
    if count > 0 {
        for i in count..count.next_multiple_of(GROUP) {
            gb.copy_entry(count - 1, i, colored);
        }
    }
    // Pass 2: the equation, many pixels at a time, into the tile's bytes.
    light_groups_dispatch(ctx.simd, colored, gb, count, ctx);
    // Pass 3: the tile's bytes (background from pass 1, shaded pixels from pass 2) into the
    // frame's rows.
    write_rows(rect, &gb.rgb, target);
}

/// Runs [`geometry_pass`] compiled for `level`, carrying surface colours if `colored`;
/// returns the number of visible pixels.
fn geometry_dispatch(
    level: SimdLevel,
    colored: bool,
    inputs: &ShadeInputs,
    rect: Rect,
    ids: &[u32],
    binned: usize,
    gb: &mut GBuffer,
) -> usize {
    // Safety (of each call of a SIMD level's function): a renderer only selects a level its
    // CPU supports (`SimdLevel::is_supported`).
    match (level, colored) {
        #[cfg(target_arch = "x86_64")]
        (SimdLevel::Avx512, false) => unsafe {
            geometry_pass_avx512(inputs, rect, ids, binned, gb)
        },
        #[cfg(target_arch = "x86_64")]
        (SimdLevel::Avx512, true) => unsafe {
            geometry_pass_colored_avx512(inputs, rect, ids, binned, gb)
        },
        #[cfg(target_arch = "x86_64")]
        (SimdLevel::Avx2, false) => unsafe { geometry_pass_avx2(inputs, rect, ids, binned, gb) },
        #[cfg(target_arch = "x86_64")]
        (SimdLevel::Avx2, true) => unsafe {
            geometry_pass_colored_avx2(inputs, rect, ids, binned, gb)
        },
        (_, false) => {
            geometry_pass::<Lanes<8>, Lanes<4>, 8, 4, false>(inputs, rect, ids, binned, gb)
        }
        (_, true) => geometry_pass::<Lanes<8>, Lanes<4>, 8, 4, true>(inputs, rect, ids, binned, gb),
    }
}

simd_fns! {
    fn (geometry_pass_avx2, geometry_pass_avx512)(
        inputs: &ShadeInputs,
        rect: Rect,
        ids: &[u32],
        binned: usize,
        gb: &mut GBuffer,
    ) -> usize {
        avx2: geometry_pass::<Avx2x16, Avx2x8, 16, 8, false>(inputs, rect, ids, binned, gb),
        avx512: geometry_pass::<Lanes<16>, Lanes<8>, 16, 8, false>(inputs, rect, ids, binned, gb),
    }
}

simd_fns! {
    fn (geometry_pass_colored_avx2, geometry_pass_colored_avx512)(
        inputs: &ShadeInputs,
        rect: Rect,
        ids: &[u32],
        binned: usize,
        gb: &mut GBuffer,
    ) -> usize {
        avx2: geometry_pass::<Avx2x16, Avx2x8, 16, 8, true>(inputs, rect, ids, binned, gb),
        avx512: geometry_pass::<Lanes<16>, Lanes<8>, 16, 8, true>(inputs, rect, ids, binned, gb),
    }
}

/// Pass 1 of [`shade_tile_lanes`]: every visible pixel's position, normal, material and place
/// in the tile into the G-buffer. A group writes up to `N - 1` lanes past its last pixel, which
/// later pixels overwrite (the G-buffer has room for them).
///
/// A run's whole groups of `N` are lit here; what is left of it goes to the G-buffer in one
/// group of `N`, or of `M = N / 2` lanes (`H`) if it fits: half of the runs' leftovers at
/// 10k-100k triangles are 8 pixels or fewer, and an `M`-lane group costs half as much (10k Phong
/// 1T -6%; a third width of 4 lanes for leftovers of 1-4 pixels measured no gain). Lanes are
/// independent, so the width changes no bits. With `COLORED` (a frame with vertex colours)
/// each pixel's surface colour goes along: lit here, or into the G-buffer's colour columns.
#[inline(always)]
fn geometry_pass<W: Wide<N>, H: Wide<M>, const N: usize, const M: usize, const COLORED: bool>(
    inputs: &ShadeInputs,
    rect: Rect,
    ids: &[u32],
    binned: usize,
    gb: &mut GBuffer,
) -> usize {
    if cache_pays(rect, ids, dense(rect, binned)) {
        geometry_runs::<W, H, N, M, true, COLORED>(inputs, rect, ids, gb)
    } else {
        geometry_runs::<W, H, N, M, false, COLORED>(inputs, rect, ids, gb)
    }
}

/// [`geometry_pass`] with the triangle cache or without it (`CACHED`, [`cache_pays`]).
#[inline(always)]
fn geometry_runs<
    W: Wide<N>,
    H: Wide<M>,
    const N: usize,
    const M: usize,
    const CACHED: bool,
    const COLORED: bool,
>(
    inputs: &ShadeInputs,
    rect: Rect,
    ids: &[u32],
    gb: &mut GBuffer,
) -> usize {
    let perspective = inputs.ctx.settings.interpolation == Interpolation::Perspective;
    let mut count = 0;
    // A direct-mapped cache of triangles' constants by id ([`cache_pays`]), taken out of the
    // G-buffer (no allocation) so that an entry can be borrowed while the G-buffer is written;
    // with `COLORED`, the one whose entries hold the colour's planes too.
    let mut cache = std::mem::take(&mut gb.cache);
    let mut colored_cache = std::mem::take(&mut gb.colored_cache);
    if CACHED {
        match COLORED {
            false => cache.iter_mut().for_each(|c| c.0 = NO_TRIANGLE),
            true => colored_cache.iter_mut().for_each(|c| c.0 = NO_TRIANGLE),
        }
    }
    let lane_offsets = W::from_array(lane_numbers());
    let packed_background = packed_background(inputs.ctx);
    gb.stage.len = 0;
    for (id, at, x, y, run) in Runs::new(rect, ids) {
        if id == NO_TRIANGLE {
            // Background runs go straight into the tile's bytes.
            gb.rgb[at..at + run].fill(packed_background);
            continue;
        }
        let (made, made_colored);
        let (g, material, color) = if COLORED {
            let make = || {
                let (chunk, tri) = inputs.lookup(id);
                (
                    TriGeometry::new(inputs, chunk, tri),
                    material_of(inputs, tri),
                    color_planes(inputs, chunk, tri),
                )
            };
            let (g, material, color) = if CACHED {
                cached(&mut colored_cache, id, make)
            } else {
                made_colored = make();
                &made_colored
            };
            (g, *material, color)
        } else {
            let make = || {
                let (chunk, tri) = inputs.lookup(id);
                (
                    TriGeometry::new(inputs, chunk, tri),
                    material_of(inputs, tri),
                )
            };
            let (g, material) = if CACHED {
                cached(&mut cache, id, make)
            } else {
                made = make();
                &made
            };
            (g, *material, &Planes::WHITE)
        };
        let (dx0, dy) = g.planes.offsets(x, y);
        if run >= DIRECT_RUN {
            // Whole groups of `N`, then the rest in one group of `N`, or of `M` if it fits.
            let whole = run - run % N;
            let rest = run - whole;
            if whole > 0 || rest > M {
                let t = (g.planes.splat::<W>(), color.splat::<W>());
                for group in (0..whole).step_by(N) {
                    let dx = W::splat(dx0 + group as f32) + lane_offsets;
                    let (p, n) = t.0.position_normal(dx, W::splat(dy), perspective);
                    // A whole group of one triangle: lit here, without the trip through the
                    // G-buffer (the same operations per lane as `light_groups`).
                    let m = material_splat::<W>(&inputs.ctx.materials[material as usize]);
                    let packed = if COLORED {
                        let c = t.1.surface_color(dx, W::splat(dy));
                        light_packed::<W, N>(inputs.ctx, p, n, &m, c)
                    } else {
                        light_packed::<W, N>(inputs.ctx, p, n, &m, ())
                    };
                    gb.rgb[at + group..at + group + N].copy_from_slice(&packed);
                }
                if rest > M {
                    let run = (at + whole, rest, material);
                    let dx = dx0 + whole as f32;
                    count = put_run::<W, N, COLORED>(gb, count, &t, dx, dy, run, perspective);
                }
            }
            if rest > 0 && rest <= M {
                let t = (g.planes.splat::<H>(), color.splat::<H>());
                let run = (at + whole, rest, material);
                let dx = dx0 + whole as f32;
                count = put_run::<H, M, COLORED>(gb, count, &t, dx, dy, run, perspective);
            }
        } else {
            for j in 0..run {
                if COLORED {
                    gb.stage.push_color(color);
                }
                gb.stage
                    .push(&g.planes, dx0 + j as f32, dy, material, (at + j) as u16);
                if gb.stage.len == STAGE {
                    count = flush_stage::<W, N, COLORED>(gb, count, perspective);
                }
            }
        }
    }
    gb.cache = cache;
    gb.colored_cache = colored_cache;
    flush_stage::<W, N, COLORED>(gb, count, perspective)
}

/// Interpolates a run of `len <= N` pixels of one triangle, `(at, len, material)` with `at` its
/// first pixel's place in the tile, into the G-buffer from entry `count` on; `(dx, dy)` is the
/// first pixel's offset from the planes' origin, `t` the geometry's planes and the colour's
/// (used if `COLORED`). Returns the new count.
#[inline(always)]
fn put_run<W: Wide<N>, const N: usize, const COLORED: bool>(
    gb: &mut GBuffer,
    count: usize,
    t: &(LanePlanes<W, 6>, LanePlanes<W, 3>),
    dx: f32,
    dy: f32,
    (at, len, material): (usize, usize, u32),
    perspective: bool,
) -> usize {
    debug_assert!(len <= N);
    let mut pixels = [0u16; N];
    for (lane, pixel) in pixels.iter_mut().enumerate() {
        *pixel = (at + lane) as u16;
    }
    let dx = W::splat(dx) + W::from_array(lane_numbers());
    let (p, n) = t.0.position_normal(dx, W::splat(dy), perspective);
    gb.put_lanes(count, &p, &n, &[material; N], &pixels);
    if COLORED {
        gb.put_colors(count, &t.1.surface_color(dx, W::splat(dy)));
    }
    count + len
}

/// Interpolates the staged pixels (and their colours, if `COLORED`) into the G-buffer from
/// entry `count` on; returns the new count.
#[inline(always)]
pub(super) fn flush_stage<W: Wide<N>, const N: usize, const COLORED: bool>(
    gb: &mut GBuffer,
    mut count: usize,
    perspective: bool,
) -> usize {
    let len = gb.stage.len;
    for base in (0..len).step_by(N) {
        let st = &*gb.stage.fields;
        let (t, dx, dy) = st.planes::<W, N, 6>(base);
        let (p, n) = t.position_normal(dx, dy, perspective);
        let pixels: [u16; N] = gb.stage.pixel[base..base + N].try_into().expect("N lanes");
        let materials: [u32; N] = gb.stage.material[base..base + N]
            .try_into()
            .expect("N lanes");
        gb.put_lanes(count, &p, &n, &materials, &pixels);
        if COLORED {
            let c = gb
                .stage
                .fields
                .color_planes::<W, N>(base)
                .surface_color(dx, dy);
            gb.put_colors(count, &c);
        }
        count += (len - base).min(N);
    }
    gb.stage.len = 0;
    count
}

/// Runs [`light_groups`] compiled for `level`: sixteen lanes with AVX-512 and AVX2, eight
/// otherwise; with the G-buffer's surface colours if `colored`.
fn light_groups_dispatch(
    level: SimdLevel,
    colored: bool,
    gb: &mut GBuffer,
    count: usize,
    ctx: &FrameContext,
) {
    // Safety (of each call of a SIMD level's function): a renderer only selects a level its
    // CPU supports (`SimdLevel::is_supported`).
    match (level, colored) {
        #[cfg(target_arch = "x86_64")]
        (SimdLevel::Avx512, false) => unsafe { light_groups_avx512(gb, count, ctx) },
        #[cfg(target_arch = "x86_64")]
        (SimdLevel::Avx512, true) => unsafe { light_groups_colored_avx512(gb, count, ctx) },
        #[cfg(target_arch = "x86_64")]
        (SimdLevel::Avx2, false) => unsafe { light_groups_avx2(gb, count, ctx) },
        #[cfg(target_arch = "x86_64")]
        (SimdLevel::Avx2, true) => unsafe { light_groups_colored_avx2(gb, count, ctx) },
        (_, false) => light_groups::<Lanes<8>, 8, false>(gb, count, ctx),
        (_, true) => light_groups::<Lanes<8>, 8, true>(gb, count, ctx),
    }
}

simd_fns! {
    fn (light_groups_avx2, light_groups_avx512)(
        gb: &mut GBuffer,
        count: usize,
        ctx: &FrameContext,
    ) {
        avx2: light_groups::<Avx2x16, 16, false>(gb, count, ctx),
        avx512: light_groups::<Lanes<16>, 16, false>(gb, count, ctx),
    }
}

simd_fns! {
    fn (light_groups_colored_avx2, light_groups_colored_avx512)(
        gb: &mut GBuffer,
        count: usize,
        ctx: &FrameContext,
    ) {
        avx2: light_groups::<Avx2x16, 16, true>(gb, count, ctx),
        avx512: light_groups::<Lanes<16>, 16, true>(gb, count, ctx),
    }
}

/// Pass 2 of [`shade_tile_lanes`], `N` pixels at a time; inlined into each SIMD level's
/// function. The G-buffer is padded to a multiple of [`GROUP`] pixels. With `COLORED`, each
/// pixel's surface colour multiplies `Oa` and `Od`.
#[inline(always)]
fn light_groups<W: Wide<N>, const N: usize, const COLORED: bool>(
    gb: &mut GBuffer,
    count: usize,
    ctx: &FrameContext,
) {
    // Taken out of the G-buffer (no allocation) while its entries are read.
    let mut rgb = std::mem::take(&mut gb.rgb);
    let tile: &mut [u32; (TILE * TILE) as usize] = (&mut rgb[..(TILE * TILE) as usize])
        .try_into()
        .expect("a tile");
    for at in (0..count).step_by(N) {
        let c = light_entries::<W, N, COLORED>(gb, at, ctx);
        let packed = encode_lanes(&c, ctx.settings.encoding);
        let pixels: &[u16; N] = gb.pixel[at..at + N].try_into().expect("N lanes");
        for (&pixel, packed) in pixels.iter().zip(packed) {
            // A place in the tile, below TILE * TILE: the mask only tells the compiler so.
            debug_assert!(u32::from(pixel) < TILE * TILE);
            tile[pixel as usize & (TILE * TILE - 1) as usize] = packed;
        }
    }
    gb.rgb = rgb;
}

/// The equation's unclamped totals at the G-buffer's entries `at..at + N` (their positions,
/// normals, materials and, with `COLORED`, surface colours): pass 2's lanes, and the mixed
/// pixels' of `resolve_lanes`.
#[inline(always)]
pub(super) fn light_entries<W: Wide<N>, const N: usize, const COLORED: bool>(
    gb: &GBuffer,
    at: usize,
    ctx: &FrameContext,
) -> V3<W> {
    let lanes = |a: &[f32]| W::from_array(a[at..at + N].try_into().expect("N lanes"));
    let p = V3 {
        x: lanes(&gb.px),
        y: lanes(&gb.py),
        z: lanes(&gb.pz),
    };
    let n = V3 {
        x: lanes(&gb.nx),
        y: lanes(&gb.ny),
        z: lanes(&gb.nz),
    };
    let mats: &[u32; N] = gb.material[at..at + N].try_into().expect("N lanes");
    let m = if mats.iter().fold(true, |same, &m| same & (m == mats[0])) {
        material_splat::<W>(&ctx.materials[mats[0] as usize])
    } else {
        material_gather::<W, N>(ctx, mats)
    };
    let (lights, model) = (&ctx.lights, &ctx.model);
    if COLORED {
        let c = V3 {
            x: lanes(&gb.cr),
            y: lanes(&gb.cg),
            z: lanes(&gb.cb),
        };
        illuminate_lanes(p, n, &m, c, ctx.ambient, lights, model, |_, _, _| {}).total()
    } else {
        illuminate_lanes(p, n, &m, (), ctx.ambient, lights, model, |_, _, _| {}).total()
    }
}

/// The equation at `N` points with surface colours `color` (`()` for none), encoded and
/// packed as [`encode_lanes`] packs them.
#[inline(always)]
fn light_packed<W: Wide<N>, const N: usize>(
    ctx: &FrameContext,
    p: V3<W>,
    n: V3<W>,
    m: &crate::lighting::LaneMaterial<W>,
    color: impl Tint<W>,
) -> [u32; N] {
    let (lights, model) = (&ctx.lights, &ctx.model);
    let c = illuminate_lanes(p, n, m, color, ctx.ambient, lights, model, |_, _, _| {}).total();
    encode_lanes(&c, ctx.settings.encoding)
}
