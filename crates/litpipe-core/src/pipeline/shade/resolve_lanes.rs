//! Multisampling's mixed pixels in Phong shading, many at a time.
//!
//! The same entries as `resolve::resolve_tile` makes, one per triangle that covers any of a
//! mixed pixel's samples, shaded at the same point (`resolve::shading_point`), go through the
//! G-buffer as the tile's own pixels do: their triangles' planes and offsets into the staging
//! area, interpolated into positions and normals (and surface colours) 8 or 16 at a time,
//! and lit by `phong::light_entries` in groups. Each entry's colour is then clamped, weighted
//! by its number of samples and averaged per pixel in the order of the scalar path, so the
//! bytes are those of `resolve_tile` at every SIMD level: the lanes run the same operations on
//! the same values as the per-pixel functions (as pass 1 and 2 of `phong::shade_tile_lanes`
//! do for single-sample pixels).
//!
//! On a dense mesh nearly every covered pixel is mixed, by two to four triangles at 4
//! samples; lit one at a time they were most of the 4x frame's shading.

use super::gbuffer::{GBuffer, MixedPixel, STAGE};
use super::phong::{TriGeometry, color_planes, flush_stage, light_entries};
use super::planes::Planes;
use super::resolve::{PixelTriangles, pixel_triangles, pixels, shading_point, unit3};
use super::{ShadeInputs, material_of};
#[cfg(target_arch = "x86_64")]
use crate::lanes::Avx2x16;
use crate::lanes::{Lanes, Wide};
use crate::pipeline::frame::{FrameTarget, SimdLevel};
use crate::pipeline::output;
use crate::pipeline::raster::{NO_TRIANGLE, Rect};
use crate::pipeline::raster_ms::{SampleBuffers, pattern};
use crate::pipeline::viewport::TILE;
use crate::scene::Interpolation;
use glam::Vec3;

/// The entries a batch holds before it is lit and written: the G-buffer's room less a full
/// stage and one more pixel's entries (at most 16), so that neither overflows it.
const BATCH: usize = (TILE * TILE) as usize - STAGE - 16;

/// Entries of the triangle cache ([`GBuffer::resolve_cache`]): the triangles of a few rows of
/// a tile's mixed pixels on a dense mesh.
pub(super) const RESOLVE_CACHE: usize = 256;

/// Shades, averages and writes the tile's mixed pixels in a Phong frame that asks for the
/// colour only, at a SIMD level of many lanes (not `SimdLevel::Scalar`).
pub(super) fn resolve_tile_lanes(
    inputs: &ShadeInputs,
    rect: Rect,
    sb: &SampleBuffers,
    gb: &mut GBuffer,
    target: &FrameTarget,
) {
    let colored = !inputs.vertices.colors.is_empty();
    // Safety (of each call of a SIMD level's function): a renderer only selects a level its
    // CPU supports (`SimdLevel::is_supported`).
    match (inputs.ctx.simd, colored) {
        #[cfg(target_arch = "x86_64")]
        (SimdLevel::Avx512, false) => unsafe { mixed_avx512(inputs, rect, sb, gb, target) },
        #[cfg(target_arch = "x86_64")]
        (SimdLevel::Avx512, true) => unsafe { mixed_colored_avx512(inputs, rect, sb, gb, target) },
        #[cfg(target_arch = "x86_64")]
        (SimdLevel::Avx2, false) => unsafe { mixed_avx2(inputs, rect, sb, gb, target) },
        #[cfg(target_arch = "x86_64")]
        (SimdLevel::Avx2, true) => unsafe { mixed_colored_avx2(inputs, rect, sb, gb, target) },
        (_, false) => mixed::<Lanes<8>, 8, false>(inputs, rect, sb, gb, target),
        (_, true) => mixed::<Lanes<8>, 8, true>(inputs, rect, sb, gb, target),
    }
}

simd_fns! {
    fn (mixed_avx2, mixed_avx512)(
        inputs: &ShadeInputs,
        rect: Rect,
        sb: &SampleBuffers,
        gb: &mut GBuffer,
        target: &FrameTarget,
    ) {
        avx2: mixed::<Avx2x16, 16, false>(inputs, rect, sb, gb, target),
        avx512: mixed::<Lanes<16>, 16, false>(inputs, rect, sb, gb, target),
    }
}

simd_fns! {
    fn (mixed_colored_avx2, mixed_colored_avx512)(
        inputs: &ShadeInputs,
        rect: Rect,
        sb: &SampleBuffers,
        gb: &mut GBuffer,
        target: &FrameTarget,
    ) {
        avx2: mixed::<Avx2x16, 16, true>(inputs, rect, sb, gb, target),
        avx512: mixed::<Lanes<16>, 16, true>(inputs, rect, sb, gb, target),
    }
}

/// [`resolve_tile_lanes`] with `N` lanes; with `COLORED`, a frame with vertex colours.
#[inline(always)]
fn mixed<W: Wide<N>, const N: usize, const COLORED: bool>(
    inputs: &ShadeInputs,
    rect: Rect,
    sb: &SampleBuffers,
    gb: &mut GBuffer,
    target: &FrameTarget,
) {
    let ctx = inputs.ctx;
    let pattern = pattern(ctx.settings.samples);
    let planes = &sb.planes[..pattern.len()];
    let perspective = ctx.settings.interpolation == Interpolation::Perspective;
    // The triangle cache, taken out of the G-buffer while it is written (ids are the frame's,
    // so it starts empty in each tile).
    let mut cache = std::mem::take(&mut gb.resolve_cache);
    cache.iter_mut().for_each(|c| c.0 = NO_TRIANGLE);
    gb.stage.len = 0;
    gb.mixed.clear();
    let mut count = 0;
    for &at in &sb.mixed {
        if count + gb.stage.len > BATCH {
            count = flush_stage::<W, N, COLORED>(gb, count, perspective);
            finish::<W, N, COLORED>(inputs, rect, gb, count, target);
            count = 0;
        }
        let at = at as usize;
        let x = rect[0] + (at % TILE as usize) as i32;
        let y = rect[1] + (at / TILE as usize) as i32;
        let PixelTriangles {
            tris, n, uncovered, ..
        } = pixel_triangles(planes, at);
        gb.mixed.push(MixedPixel {
            at: at as u16,
            first: (count + gb.stage.len) as u16,
            n: n as u8,
            uncovered,
        });
        for &(id, mask) in &tris[..n] {
            // A triangle touches several mixed pixels, on two or three rows of the tile.
            let slot = &mut cache[id as usize % RESOLVE_CACHE];
            if slot.0 != id {
                let (chunk, tri) = inputs.lookup(id);
                let color = match COLORED {
                    true => color_planes(inputs, chunk, tri),
                    false => Planes::WHITE,
                };
                let g = TriGeometry::new(inputs, chunk, tri);
                *slot = (id, (g, material_of(inputs, tri), color));
            }
            let (g, material, color) = &slot.1;
            let moved = shading_point(inputs.lookup(id).1, x, y, pattern, mask);
            // The offsets `resolve_tile`'s functions interpolate at: the centre's, or the
            // centre's plus the sample's (the same f32 operations).
            let (mut dx, mut dy) = g.planes.offsets(x, y);
            if moved != [0, 0] {
                let (fx, fy) = pixels(moved);
                (dx, dy) = (dx + fx, dy + fy);
            }
            gb.weight[count + gb.stage.len] = mask.count_ones() as f32;
            if COLORED {
                gb.stage.push_color(color);
            }
            gb.stage.push(&g.planes, dx, dy, *material, at as u16);
            if gb.stage.len == STAGE {
                count = flush_stage::<W, N, COLORED>(gb, count, perspective);
            }
        }
    }
    count = flush_stage::<W, N, COLORED>(gb, count, perspective);
    finish::<W, N, COLORED>(inputs, rect, gb, count, target);
    gb.resolve_cache = cache;
}

/// Lights the G-buffer's first `count` entries, then averages and writes the pixels they
/// belong to (`GBuffer::mixed`), as `resolve_tile` does.
#[inline(always)]
fn finish<W: Wide<N>, const N: usize, const COLORED: bool>(
    inputs: &ShadeInputs,
    rect: Rect,
    gb: &mut GBuffer,
    count: usize,
    target: &FrameTarget,
) {
    let ctx = inputs.ctx;
    let settings = &ctx.settings;
    // Pad the last group with copies of the last entry.
    if count > 0 {
        for i in count..count.next_multiple_of(N) {
            gb.copy_entry(count - 1, i, COLORED);
        }
    }
    for at in (0..count).step_by(N) {
        let c = light_entries::<W, N, COLORED>(gb, at, ctx);
        for (lit, v) in gb.lit.iter_mut().zip([c.x, c.y, c.z]) {
            lit[at..at + N].copy_from_slice(&v.to_array());
        }
    }
    let samples = pattern(settings.samples).len();
    let inv = 1.0 / samples as f32;
    let background = unit3(settings.background);
    for p in &gb.mixed {
        let (mut clamped, mut last) = (Vec3::ZERO, Vec3::ZERO);
        for e in p.first as usize..p.first as usize + p.n as usize {
            last = unit3(Vec3::new(gb.lit[0][e], gb.lit[1][e], gb.lit[2][e]));
            clamped += gb.weight[e] * last;
        }
        let covered = samples - p.uncovered as usize;
        let color = if settings.alpha && p.n == 1 {
            // One triangle's samples: its colour, exactly.
            last
        } else if settings.alpha {
            clamped / covered as f32
        } else {
            (clamped + p.uncovered as f32 * background) * inv
        };
        let bytes = output::encode(color, settings.encoding);
        let x = rect[0] as usize + (p.at as u32 % TILE) as usize;
        let y = rect[1] as usize + (p.at as u32 / TILE) as usize;
        // Safety: tiles are disjoint, so no other thread writes pixel (x, y), and `x, y` lie
        // inside the image (`rect` is clamped to it).
        unsafe {
            target.color_row(y, x, 1).copy_from_slice(&bytes);
            target.write_alpha(x, y, output::byte(covered as f32 * inv));
        }
    }
    gb.mixed.clear();
}
