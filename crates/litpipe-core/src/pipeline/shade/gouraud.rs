//! Gouraud shading: the vertex colours, lit in stage 1, interpolated unclamped (slide 26) and
//! encoded, a pixel at a time (the reference) or many at a time.

use super::ShadeInputs;
use super::encode::{encode_lanes, packed_background, write_rows};
use super::gbuffer::{GBuffer, GROUP, STAGE};
use super::planes::{Corners, LanePlanes, WeightPlanes, blend4};
use super::runs::{DIRECT_RUN, Runs, cache_pays, cached, dense, lane_numbers, run_length};
#[cfg(target_arch = "x86_64")]
use crate::lanes::Avx2x16;
use crate::lanes::{Lanes, Real, V3, Wide};
use crate::pipeline::frame::{FrameTarget, SimdLevel};
use crate::pipeline::output;
use crate::pipeline::raster::{NO_TRIANGLE, Rect, TileBuffers};
use crate::pipeline::setup::{Chunk, TriSetup};
use crate::pipeline::viewport::TILE;
use crate::scene::Interpolation;
use glam::{Vec3, Vec4};

/// Gouraud: the unclamped vertex colours of a set-up triangle as attribute planes, for the
/// colour-only path: `planes::Planes` of red, green and blue with the denominator's plane in the
/// fourth lane of each `Vec4`, so that a pixel's numerators and denominator are one register.
#[derive(Clone, Copy)]
pub(super) struct TriColors {
    origin: [i32; 2],
    /// Red, green, blue and the denominator at the origin, and their steps in x and y.
    c0: Vec4,
    cdx: Vec4,
    cdy: Vec4,
    perspective: bool,
}

impl TriColors {
    #[inline(always)]
    pub(super) fn new(inputs: &ShadeInputs, chunk: &Chunk, tri: &TriSetup) -> Self {
        let c = Corners::of(chunk, tri).values(gouraud_colors(inputs, tri));
        let w = WeightPlanes::new(tri, inputs.ctx.settings.interpolation);
        // As `Planes::new` blends them: the colours, and a 1 for the denominator.
        let v = c.map(|c| c.extend(1.0));
        let [s0, sdx, sdy] = w.over_w();
        TriColors {
            origin: w.origin,
            c0: blend4(v, s0),
            cdx: blend4(v, sdx),
            cdy: blend4(v, sdy),
            perspective: w.perspective,
        }
    }

    /// Planes that no triangle has, for the cache's empty slots.
    pub(super) const UNUSED: Self = TriColors {
        origin: [0, 0],
        c0: Vec4::W,
        cdx: Vec4::ZERO,
        cdy: Vec4::ZERO,
        perspective: false,
    };

    /// Pixel `(x, y)`'s offsets from the planes' origin.
    #[inline(always)]
    fn offsets(&self, x: i32, y: i32) -> (f32, f32) {
        ((x - self.origin[0]) as f32, (y - self.origin[1]) as f32)
    }

    /// The numerators of red, green and blue and the denominator at offsets `dx, dy`: per lane
    /// the operations of [`LanePlanes::at`].
    #[inline(always)]
    fn numerators(&self, dx: f32, dy: f32) -> Vec4 {
        self.c0 + self.cdx * dx + self.cdy * dy
    }

    /// The planes in every lane, for runs of pixels `N` at a time.
    #[inline(always)]
    fn splat<R: Real>(&self) -> LanePlanes<R, 3> {
        let rgb = |v: Vec4| [R::splat(v.x), R::splat(v.y), R::splat(v.z)];
        LanePlanes {
            c0: rgb(self.c0),
            cdx: rgb(self.cdx),
            cdy: rgb(self.cdy),
            den: [self.c0.w, self.cdx.w, self.cdy.w].map(R::splat),
        }
    }

    /// The unclamped colour at pixel `(x, y)`: [`LanePlanes::color`] in the lanes of one
    /// `Vec4`, the same operations per lane, so the pixel-at-a-time and many-lane paths give
    /// the same bits.
    #[inline]
    pub(super) fn at(&self, x: i32, y: i32) -> Vec3 {
        let (dx, dy) = self.offsets(x, y);
        let n = self.numerators(dx, dy);
        let inv = if self.perspective { 1.0 / n.w } else { 1.0 };
        n.truncate() * inv
    }

    /// The unclamped colour at `(fx, fy)` pixels from the centre of pixel `(x, y)` (a sample
    /// of a multisampled pixel, `resolve`): [`TriColors::at`] at moved offsets.
    #[inline]
    pub(super) fn at_moved(&self, x: i32, y: i32, (fx, fy): (f32, f32)) -> Vec3 {
        let (dx, dy) = self.offsets(x, y);
        let n = self.numerators(dx + fx, dy + fy);
        let inv = if self.perspective { 1.0 / n.w } else { 1.0 };
        n.truncate() * inv
    }
}

/// Gouraud: the vertex colours lit for the side of the surface `tri` shows.
#[inline]
fn gouraud_colors<'a>(inputs: &ShadeInputs<'a>, tri: &TriSetup) -> &'a [Vec3] {
    if tri.back_facing() && inputs.ctx.settings.two_sided {
        &inputs.vertices.color_back
    } else {
        &inputs.vertices.color_front
    }
}

/// Gouraud shading a pixel at a time: the reference for the many-wide path. Runs of
/// background pixels are a copy; a triangle's colours are made once for the pixels it wins in
/// a row (the last triangle met is kept: a triangle's rows mostly follow each other).
pub(super) fn shade_tile_pixels(
    inputs: &ShadeInputs,
    rect: Rect,
    ids: &[u32],
    target: &FrameTarget,
) {
    let encoding = inputs.ctx.settings.encoding;
    let background = output::encode(inputs.ctx.settings.background, encoding);
    let width = (rect[2] - rect[0] + 1) as usize;
    let mut gouraud: Option<(u32, TriColors)> = None;
    for y in rect[1]..=rect[3] {
        let start = ((y - rect[1]) as u32 * TILE) as usize;
        let ids = &ids[start..start + width];
        // Safety: tiles are disjoint, so this tile's rows are written by this thread alone,
        // and `rect` lies inside the image.
        let row = unsafe { target.color_row(y as usize, rect[0] as usize, width) };
        let mut k = 0;
        while k < width {
            let id = ids[k];
            if id == NO_TRIANGLE {
                // A run of pixels won by no triangle.
                let run = run_length(&ids[k..], id);
                output::fill_rgb(&mut row[3 * k..3 * (k + run)], background);
                k += run;
                continue;
            }
            let colors = match gouraud {
                Some(c) if c.0 == id => c.1,
                _ => {
                    let (chunk, tri) = inputs.lookup(id);
                    gouraud.insert((id, TriColors::new(inputs, chunk, tri))).1
                }
            };
            let x = rect[0] + k as i32;
            row[3 * k..3 * k + 3].copy_from_slice(&output::encode(colors.at(x, y), encoding));
            k += 1;
        }
    }
}
/// In a tile of triangles of a pixel or two ([`dense`]), Gouraud runs of at least this many
/// pixels go `N` at a time with the triangle's planes in every lane ([`gouraud_pass`]);
/// shorter ones are staged a pixel at a time, each its numerators and denominator (one
/// register's operations): against [`DIRECT_RUN`], the 1M bunny and sphere -1.5% and -4.5%
/// at 1 thread; in other tiles, where it cost the 1k to 100k spheres 3-4%, [`DIRECT_RUN`].
const WIDE_GOURAUD_RUN: usize = 8;

/// Gouraud shading many pixels at a time: pass 1 interpolates every visible pixel's vertex
/// colours and encodes them into the tile's bytes, pass 2 writes the rows. Bit-identical to
/// the pixel-at-a-time path: [`TriColors::at`] is [`LanePlanes::color`] with one lane.
pub(super) fn shade_tile_lanes(
    inputs: &ShadeInputs,
    rect: Rect,
    buf: &TileBuffers,
    gb: &mut GBuffer,
    target: &FrameTarget,
) {
    match inputs.ctx.simd {
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx512 => {
            // Safety: a renderer only selects a level its CPU supports (`SimdLevel::is_supported`).
            unsafe { gouraud_pass_avx512(inputs, rect, &buf.id, buf.binned, gb) }
        }
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx2 => {
            // Safety: as above.
            unsafe { gouraud_pass_avx2(inputs, rect, &buf.id, buf.binned, gb) }
        }
        _ => gouraud_pass::<Lanes<8>, 8>(inputs, rect, &buf.id, buf.binned, gb),
    }
    write_rows(rect, &gb.rgb, target);
}

simd_fns! {
    fn (gouraud_pass_avx2, gouraud_pass_avx512)(
        inputs: &ShadeInputs,
        rect: Rect,
        ids: &[u32],
        binned: usize,
        gb: &mut GBuffer,
    ) {
        avx2: gouraud_pass::<Avx2x16, 16>(inputs, rect, ids, binned, gb),
        avx512: gouraud_pass::<Lanes<16>, 16>(inputs, rect, ids, binned, gb),
    }
}

/// Pass 1 of [`shade_tile_lanes`], organised like Phong's `phong::geometry_pass`: runs of at least
/// [`DIRECT_RUN`] pixels of one triangle go `N` at a time with its constants in every lane,
/// written straight to their places (a group may write up to `N - 1` entries past its run,
/// which later pixels overwrite); shorter runs wait in the stage.
#[inline(always)]
fn gouraud_pass<W: Wide<N>, const N: usize>(
    inputs: &ShadeInputs,
    rect: Rect,
    ids: &[u32],
    binned: usize,
    gb: &mut GBuffer,
) {
    // In a dense tile, runs of up to 7 pixels are staged; elsewhere only single pixels
    // ([`WIDE_GOURAUD_RUN`]).
    let dense = dense(rect, binned);
    let wide = if dense { WIDE_GOURAUD_RUN } else { DIRECT_RUN };
    if cache_pays(rect, ids, dense) {
        gouraud_runs::<W, N, true>(inputs, rect, ids, wide, gb)
    } else {
        gouraud_runs::<W, N, false>(inputs, rect, ids, wide, gb)
    }
}

/// [`gouraud_pass`] with the triangle cache or without it (`CACHED`, [`cache_pays`]).
#[inline(always)]
fn gouraud_runs<W: Wide<N>, const N: usize, const CACHED: bool>(
    inputs: &ShadeInputs,
    rect: Rect,
    ids: &[u32],
    wide: usize,
    gb: &mut GBuffer,
) {
    const { assert!(N <= GROUP, "the tile's bytes are padded for GROUP lanes") };
    let ctx = inputs.ctx;
    let perspective = ctx.settings.interpolation == Interpolation::Perspective;
    let encoding = ctx.settings.encoding;
    // As in `geometry_pass`: a direct-mapped cache of triangles' constants, by id.
    let mut cache = std::mem::take(&mut gb.colors);
    if CACHED {
        cache.iter_mut().for_each(|c| c.0 = NO_TRIANGLE);
    }
    let lane_offsets = W::from_array(lane_numbers());
    let packed_background = packed_background(ctx);
    gb.stage.len = 0;
    for (id, at, x, y, run) in Runs::new(rect, ids) {
        if id == NO_TRIANGLE {
            gb.rgb[at..at + run].fill(packed_background);
            continue;
        }
        let make = || {
            let (chunk, tri) = inputs.lookup(id);
            TriColors::new(inputs, chunk, tri)
        };
        let made;
        let t = if CACHED {
            cached(&mut cache, id, make)
        } else {
            made = make();
            &made
        };
        let (dx0, dy) = t.offsets(x, y);
        if run >= wide {
            let lanes = t.splat::<W>();
            for group in (0..run).step_by(N) {
                let dx = W::splat(dx0 + group as f32) + lane_offsets;
                let c = lanes.color(dx, W::splat(dy), perspective);
                let place = at + group;
                gb.rgb[place..place + N].copy_from_slice(&encode_lanes(&c, encoding));
            }
        } else {
            for j in 0..run {
                let n = t.numerators(dx0 + j as f32, dy);
                gb.stage.push_numerators(n, (at + j) as u16);
                if gb.stage.len == STAGE {
                    flush_colors::<W, N>(gb, perspective, encoding);
                }
            }
        }
    }
    gb.colors = cache;
    flush_colors::<W, N>(gb, perspective, encoding);
}

/// Interpolates and encodes the staged Gouraud pixels into the tile's bytes.
#[inline(always)]
fn flush_colors<W: Wide<N>, const N: usize>(
    gb: &mut GBuffer,
    perspective: bool,
    encoding: crate::scene::Encoding,
) {
    let len = gb.stage.len;
    for base in (0..len).step_by(N) {
        let st = &*gb.stage.fields;
        // As `LanePlanes::color` finishes a colour.
        let [r, g, b, den] = [0, 1, 2, 3].map(|k| st.lanes::<W, N>(k, base));
        let inv = if perspective {
            W::splat(1.0) / den
        } else {
            W::splat(1.0)
        };
        let c = V3 { x: r, y: g, z: b } * inv;
        let packed = encode_lanes(&c, encoding);
        let pixels = &gb.stage.pixel[base..(base + N).min(len)];
        for (&pixel, rgb) in pixels.iter().zip(packed) {
            gb.rgb[pixel as usize] = rgb;
        }
    }
    gb.stage.len = 0;
}
