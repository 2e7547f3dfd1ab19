//! Stage 4, rasterization of one tile into a visibility buffer.
//!
//! The tile's triangles are replayed in submission order. For every pixel centre inside a
//! triangle (all three biased edge functions `>= 0`, see `setup`) the depth is interpolated
//! affinely in screen space, `z = z0 + E_1 dz_1 + E_2 dz_2`, and the depth test keeps the
//! nearest: strictly less, so that at equal depth the earlier triangle stays. The winner's id
//! is written to the visibility buffer; shading happens afterwards, once per visible pixel
//! (`shade`), so hidden surfaces are never lit.
//!
//! Names: `e0, e1, e2` are the edge functions at the current pixel, each biased by the
//! top-left rule; stepping one pixel right adds `a * ONE`.

use super::frame::SimdLevel;
use super::setup::Chunk;
use super::viewport::{ONE, SUBPIXEL_BITS, TILE};
use glam::Vec3;

/// Asks the CPU to bring the cache line of `p` towards the caches; nothing on other
/// architectures. Any address will do: prefetching has no effect on memory and never faults.
#[inline(always)]
pub(crate) fn prefetch_line(p: *const u8) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch reads nothing the program sees and cannot fault.
    unsafe {
        std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(p.cast());
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}

/// The visibility buffer's value for "no triangle".
pub(crate) const NO_TRIANGLE: u32 = u32::MAX;

/// Per-tile scratch memory: depth, the winning triangle and (optionally) coverage counts.
pub(crate) struct TileBuffers {
    /// Window depth of the nearest surface so far.
    pub depth: Vec<f32>,
    /// `chunk << 16 | local` of the nearest triangle, or [`NO_TRIANGLE`].
    pub id: Vec<u32>,
    /// How many triangles covered each pixel centre, before the depth test.
    pub coverage: Vec<u32>,
    /// How many triangles the tile's bins held.
    pub binned: usize,
}

impl TileBuffers {
    /// Buffers for one tile.
    pub fn new() -> Self {
        let n = (TILE * TILE) as usize;
        TileBuffers {
            // A window of up to `WINDOW` pixels may start at any pixel of the tile.
            depth: vec![f32::INFINITY; n + WINDOW],
            id: vec![NO_TRIANGLE; n + WINDOW],
            coverage: vec![0; n],
            binned: 0,
        }
    }
}

/// The pixel rectangle of a tile, inclusive: `[x0, y0, x1, y1]`.
pub(crate) type Rect = [i32; 4];

/// Per-vertex attributes that shading will read at the corners of the tile's triangles: the
/// rasterizer asks for them a few triangles ahead, so that shading finds them in the caches
/// (an empty slice: none).
pub(crate) type Attributes<'a> = [&'a [Vec3]; 2];

/// Rasterizes every triangle binned to `tile` (whose pixels are `rect`) into `buf`, compiled
/// for SIMD level `level`. Integer edge tests and the same `f32` operations per pixel on every
/// level, so the result never depends on it.
pub(crate) fn raster_tile(
    level: SimdLevel,
    chunks: &[Chunk],
    (tile, rect): (usize, Rect),
    buf: &mut TileBuffers,
    count_coverage: bool,
    attributes: Attributes,
) {
    buf.binned = chunks.iter().map(|c| c.bins.tile(tile).len()).sum();
    match level {
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx512 => {
            // Safety: a renderer only selects a level its CPU supports (`SimdLevel::is_supported`).
            unsafe { raster_tile_avx512(chunks, tile, rect, buf, count_coverage, attributes) }
        }
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx2 => {
            // Safety: as above.
            unsafe { raster_tile_avx2(chunks, tile, rect, buf, count_coverage, attributes) }
        }
        _ => raster_tile_with::<false>(chunks, tile, rect, buf, count_coverage, attributes),
    }
}

simd_fns! {
    fn (raster_tile_avx2, raster_tile_avx512)(
        chunks: &[Chunk],
        tile: usize,
        rect: Rect,
        buf: &mut TileBuffers,
        count_coverage: bool,
        attributes: Attributes,
    ) {
        avx2: raster_tile_with::<true>(chunks, tile, rect, buf, count_coverage, attributes),
        avx512: raster_tile_with::<false>(chunks, tile, rect, buf, count_coverage, attributes),
    }
}

/// The rasterizer; `AVX2` (only inside the AVX2 function) writes the depth windows with
/// explicit AVX2 code ([`avx2_window`]).
#[inline(always)]
fn raster_tile_with<const AVX2: bool>(
    chunks: &[Chunk],
    tile: usize,
    rect: Rect,
    buf: &mut TileBuffers,
    count_coverage: bool,
    attributes: Attributes,
) {
    buf.depth.fill(f32::INFINITY);
    buf.id.fill(NO_TRIANGLE);
    if count_coverage {
        buf.coverage.fill(0);
    }
    for (chunk_index, chunk) in chunks.iter().enumerate() {
        let bin = chunk.bins.tile(tile);
        for (i, &local) in bin.iter().enumerate() {
            // The set-up triangles were written long before and are mostly out of the caches:
            // ask for one a few places ahead, so that its load overlaps this one's work.
            if let Some(&ahead) = bin.get(i + PREFETCH_AHEAD) {
                prefetch(&chunk.tris[ahead as usize]);
            }
            // And the attributes at the corners of the triangle half as far ahead, whose
            // record the line above asked for four triangles ago: on a mesh whose
            // neighbouring triangles are far apart in memory shading would miss them.
            if let Some(&ahead) = bin.get(i + PREFETCH_AHEAD / 2) {
                let corners = chunk.tris[ahead as usize].corners;
                for attribute in attributes {
                    if !attribute.is_empty() {
                        for c in corners {
                            prefetch_line(attribute.as_ptr().wrapping_add(c as usize).cast());
                        }
                    }
                }
            }
            let tri = &chunk.tris[local as usize];
            let id = (chunk_index as u32) << 16 | local as u32;
            // The part of the triangle's bounding box inside this tile.
            let bbox = tri.bbox();
            let x0 = bbox[0].max(rect[0]);
            let y0 = bbox[1].max(rect[1]);
            let x1 = bbox[2].min(rect[2]);
            let y1 = bbox[3].min(rect[3]);
            let [ea, eb, ec] = tri.edges;
            let bias = [tri.bias(0), tri.bias(1), tri.bias(2)];
            // Steps per pixel. |a| < 2^24 inside the guard band, so `a * k` fits in i32 for
            // every k within a tile.
            let a = [ea.a, eb.a, ec.a];
            // Depth changes by this much per pixel to the right.
            let dzdx = ONE as f32 * (eb.a as f32 * tri.dz[0] + ec.a as f32 * tri.dz[1]);
            if tri.small != 0 {
                // At most 2 x 2 pixels, whose coverage setup found by the same test: only
                // their depths, computed as the rows below compute them (from the row's first
                // pixel in this tile, then `k` steps right), so the result is the same bits.
                // Which of them are in this tile, as the same bits: the loop then visits only
                // the covered pixels here, without a branch per pixel to mispredict (which of
                // its 2 x 2 centres a triangle of a pixel or two covers is close to a coin
                // toss on an irregular mesh).
                let (left, right) = (bbox[0], bbox[0] + 1);
                let (top, bottom) = (bbox[1], bbox[1] + 1);
                let col = [(left >= x0) & (left <= x1), (right >= x0) & (right <= x1)];
                let row = [(top >= y0) & (top <= y1), (bottom >= y0) & (bottom <= y1)];
                let here = u8::from(col[0] & row[0])
                    | u8::from(col[1] & row[0]) << 1
                    | u8::from(col[0] & row[1]) << 2
                    | u8::from(col[1] & row[1]) << 3;
                let mut bits = tri.small & here;
                while bits != 0 {
                    let bit = bits.trailing_zeros() as i32;
                    bits &= bits - 1;
                    let (x, y) = (bbox[0] + (bit & 1), bbox[1] + (bit >> 1));
                    let z_row = tri.z0
                        + eb.at_pixel(x0, y) as f32 * tri.dz[0]
                        + ec.at_pixel(x0, y) as f32 * tri.dz[1];
                    let z = z_row + (x - x0) as f32 * dzdx;
                    let i = ((y - rect[1]) as u32 * TILE) as usize + (x - rect[0]) as usize;
                    if count_coverage {
                        buf.coverage[i] += 1;
                    }
                    // The depth test as selects, not a branch (the same result: a NaN depth
                    // never wins).
                    let nearer = z < buf.depth[i];
                    buf.depth[i] = if nearer { z } else { buf.depth[i] };
                    buf.id[i] = if nearer { id } else { buf.id[i] };
                }
                continue;
            }
            let n = (x1 - x0 + 1).max(0) as usize;
            // Biased edge functions at the first pixel of the first row, stepped exactly (in
            // integers) from row to row.
            let mut e = [
                ea.at_pixel(x0, y0) + bias[0],
                eb.at_pixel(x0, y0) + bias[1],
                ec.at_pixel(x0, y0) + bias[2],
            ];
            let row_step = [ea.b as i64 * ONE, eb.b as i64 * ONE, ec.b as i64 * ONE];
            for y in y0..=y1 {
                // A step right adds 256 a, so e + 256 a k >= 0 exactly when (e >> 8) + a k >= 0
                // (llvmpipe's trick), which runs in i32 once e >> 8 is clamped to where its
                // sign can no longer change.
                let q = e.map(|v| (v >> SUBPIXEL_BITS).clamp(-(1 << 30), 1 << 30) as i32);
                // Depth at the first pixel from the unbiased weights of vertices 1 and 2.
                let z_row = tri.z0
                    + (e[1] - bias[1]) as f32 * tri.dz[0]
                    + (e[2] - bias[2]) as f32 * tri.dz[1];
                for (e, step) in e.iter_mut().zip(row_step) {
                    *e += step;
                }
                let start = ((y - rect[1]) as u32 * TILE) as usize + (x0 - rect[0]) as usize;
                // The covered pixels of the row: exactly the k in 0..n with q_i + a_i k >= 0 for
                // all three edges. Wide rows solve for that span (three divisions) and skip
                // the test per pixel; narrow ones test each pixel.
                let (first, end) = if n > SPAN_MIN {
                    let span = covered_span(q, a, n);
                    (span.start, span.end)
                } else {
                    (0, n)
                };
                if first >= end {
                    continue;
                }
                if count_coverage {
                    for (k, c) in buf.coverage[start + first..start + end]
                        .iter_mut()
                        .enumerate()
                    {
                        *c += u32::from(inside(q, a, (first + k) as i32));
                    }
                }
                // Whole windows, so that the loops below run only their vector bodies (a loop
                // over the row's own length leaves its last pixels, or all of a short row's,
                // to scalar code): one of `SPAN_MIN` pixels for a narrow row, which also tests
                // each pixel against the edges, and whole ones of `WINDOW` for a wide row
                // (the AVX2 level: windows of 8, `avx2_window`). Pixels past the row keep
                // their values: the test is masked by `k < end`.
                let end = end as i32;
                #[cfg(target_arch = "x86_64")]
                if AVX2 {
                    let at = start + first;
                    if n <= SPAN_MIN {
                        // Safety: `AVX2` is only set in the AVX2 function; the buffers have
                        // WINDOW entries of padding past the tile for the window.
                        unsafe {
                            avx2_window::<true>(buf, at, first, 1, end, z_row, dzdx, q, a, id)
                        };
                    } else {
                        let windows = (end as usize - first).div_ceil(8);
                        // Safety: as above; the windows end within the row's padded span.
                        unsafe {
                            avx2_window::<false>(
                                buf, at, first, windows, end, z_row, dzdx, q, a, id,
                            )
                        };
                    }
                    continue;
                }
                if n <= SPAN_MIN {
                    // At most SPAN_MIN pixels: one window of that many.
                    let range = start + first..start + first + SPAN_MIN;
                    let depth = &mut buf.depth[range.clone()];
                    let ids = &mut buf.id[range];
                    for i in 0..SPAN_MIN {
                        let k = (first + i) as i32;
                        // Through i32: a u64 to f32 conversion does not vectorise.
                        let z = z_row + k as f32 * dzdx;
                        let closer = (k < end) & inside(q, a, k) & (z < depth[i]);
                        depth[i] = if closer { z } else { depth[i] };
                        ids[i] = if closer { id } else { ids[i] };
                    }
                } else {
                    let len = (end as usize - first).next_multiple_of(WINDOW);
                    let range = start + first..start + first + len;
                    let depth = &mut buf.depth[range.clone()];
                    let ids = &mut buf.id[range];
                    for i in 0..len {
                        let k = (first + i) as i32;
                        let z = z_row + k as f32 * dzdx;
                        let closer = (k < end) & (z < depth[i]);
                        depth[i] = if closer { z } else { depth[i] };
                        ids[i] = if closer { id } else { ids[i] };
                    }
                }
            }
        }
    }
}

/// The depth test of [`raster_tile_with`] for `windows` windows of eight pixels from tile
/// index `at` (row pixels `first..`), written with AVX2 intrinsics: each pixel tested against
/// `k < end` and, with `EDGES`, the edges; the closer ones keep `z` and `id`. The same
/// operations per pixel as the portable loops (no fused multiply-add), stored whole with a
/// blend rather than the masked stores (`vmaskmovps`) LLVM makes of the portable loops, which
/// AMD's Zen cores execute many times slower.
///
/// # Safety
/// The CPU must have AVX2, and `at + 8 windows` must lie within the tile buffers.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn avx2_window<const EDGES: bool>(
    buf: &mut TileBuffers,
    at: usize,
    first: usize,
    windows: usize,
    end: i32,
    z_row: f32,
    dzdx: f32,
    q: [i32; 3],
    a: [i32; 3],
    id: u32,
) {
    use std::arch::x86_64::*;
    debug_assert!(at + 8 * windows <= buf.depth.len() && at + 8 * windows <= buf.id.len());
    // Safety: guaranteed by the caller.
    unsafe {
        let depth = buf.depth.as_mut_ptr().add(at);
        let ids = buf.id.as_mut_ptr().add(at).cast::<__m256i>();
        let lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        let new_id = _mm256_set1_epi32(id as i32);
        for w in 0..windows {
            let k = _mm256_add_epi32(_mm256_set1_epi32((first + 8 * w) as i32), lane);
            // Through i32, as the portable loop converts.
            let z = _mm256_add_ps(
                _mm256_set1_ps(z_row),
                _mm256_mul_ps(_mm256_cvtepi32_ps(k), _mm256_set1_ps(dzdx)),
            );
            let old = _mm256_loadu_ps(depth.add(8 * w));
            let mut closer = _mm256_and_si256(
                _mm256_cmpgt_epi32(_mm256_set1_epi32(end), k),
                _mm256_castps_si256(_mm256_cmp_ps::<_CMP_LT_OQ>(z, old)),
            );
            if EDGES {
                // `inside`: q_i + a_i k (wrapping) >= 0 for all three edges.
                let e = |j: usize| {
                    _mm256_add_epi32(
                        _mm256_set1_epi32(q[j]),
                        _mm256_mullo_epi32(_mm256_set1_epi32(a[j]), k),
                    )
                };
                let any_negative = _mm256_or_si256(e(0), _mm256_or_si256(e(1), e(2)));
                closer = _mm256_and_si256(
                    closer,
                    _mm256_cmpgt_epi32(any_negative, _mm256_set1_epi32(-1)),
                );
            }
            // Blended as bytes: LLVM turns a blend of lanes with the values just loaded from
            // the same place back into a masked store; it has none for bytes.
            let blended =
                _mm256_blendv_epi8(_mm256_castps_si256(old), _mm256_castps_si256(z), closer);
            _mm256_storeu_ps(depth.add(8 * w), _mm256_castsi256_ps(blended));
            let old_ids = _mm256_loadu_si256(ids.add(w));
            _mm256_storeu_si256(ids.add(w), _mm256_blendv_epi8(old_ids, new_id, closer));
        }
    }
}

/// Whether pixel `k` of a row is inside all three edges: `q_i + a_i k >= 0`, with `q` the
/// row's edge functions shifted to whole pixels. Wrapping, because the windows also compute
/// pixels past the row's end, which may overflow and are masked; within a row nothing does.
#[inline(always)]
pub(crate) fn inside(q: [i32; 3], a: [i32; 3], k: i32) -> bool {
    let e = |j: usize| q[j].wrapping_add(a[j].wrapping_mul(k));
    (e(0) | e(1) | e(2)) >= 0
}

/// Pixels of a wide row the rasterizer tests and writes at once; the tile buffers have this
/// many entries of padding, which the narrow rows' windows of `SPAN_MIN` fit in too.
pub(crate) const WINDOW: usize = 16;
const _: () = assert!(SPAN_MIN <= WINDOW);

/// How many triangles ahead [`raster_tile`] prefetches.
pub(crate) const PREFETCH_AHEAD: usize = 8;

/// Asks the CPU to bring `t` (the cache lines of its first 128 bytes) towards the caches.
#[inline(always)]
pub(crate) fn prefetch<T>(t: &T) {
    let p = (t as *const T).cast::<u8>();
    prefetch_line(p);
    prefetch_line(p.wrapping_add(64));
}

/// Rows at most this wide test each pixel; wider ones solve for their covered span.
pub(crate) const SPAN_MIN: usize = 8;

/// The `k` in `0..n` where `q_i + a_i k >= 0` for every edge `i`, which is an interval
/// because each condition is a half-line in `k`.
#[inline(always)]
pub(crate) fn covered_span(q: [i32; 3], a: [i32; 3], n: usize) -> std::ops::Range<usize> {
    let (mut lo, mut hi) = (0i64, n as i64 - 1);
    for (q, a) in q.into_iter().zip(a) {
        let (q, a) = (q as i64, a as i64);
        if a > 0 {
            // k >= -q / a, rounded up.
            lo = lo.max(-(q.div_euclid(a)));
        } else if a < 0 {
            // k <= q / -a, rounded down.
            hi = hi.min(q.div_euclid(-a));
        } else if q < 0 {
            return 0..0;
        }
    }
    if lo > hi {
        0..0
    } else {
        lo as usize..hi as usize + 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::setup::{TriSetup, setup_triangle};
    use crate::pipeline::viewport::{ScreenVertex, Viewport};
    use crate::scene::Cull;
    use proptest::prelude::*;

    proptest! {
        /// The solved span is exactly the set of pixels the per-pixel test accepts.
        #[test]
        fn covered_span_is_the_per_pixel_test(
            q in prop::array::uniform3(-(1i32 << 30)..=(1 << 30)),
            a in prop::array::uniform3(-(1i32 << 24)..(1 << 24)),
            small in prop::array::uniform3(-3000i32..3000),
            n in 1usize..=64,
            use_small in any::<bool>(),
        ) {
            // Small steps too, so that spans end inside the row as often as not.
            let a = if use_small { small.map(|s| s / 8) } else { a };
            let q = if use_small { small } else { q };
            let span = covered_span(q, a, n);
            for k in 0..n {
                let k32 = k as i32;
                let inside = (0..3).all(|i| q[i] as i64 + a[i] as i64 * k32 as i64 >= 0);
                prop_assert_eq!(span.contains(&k), inside, "k = {}", k);
            }
        }
    }

    /// Puts every triangle of `chunk` in the bins of all four tiles of a 2 x 2-tile viewport:
    /// the rasterizer clips each to the tile.
    fn bin_to_four_tiles(chunk: &mut Chunk) {
        let n = chunk.tris.len() as u32;
        chunk.bins.offsets = (0..=4).map(|t| t * n).collect();
        chunk.bins.items = (0..4).flat_map(|_| 0..n as u16).collect();
    }

    /// The four tiles of `chunk` rasterized at `level`: per tile, its depths as bits (equal
    /// values of different bits would not do), ids and coverage counts.
    fn raster_four_tiles(chunk: &Chunk, level: SimdLevel) -> Vec<(Vec<u32>, Vec<u32>, Vec<u32>)> {
        (0..4)
            .map(|tile| {
                let (x, y) = (
                    (tile % 2) as i32 * TILE as i32,
                    (tile / 2) as i32 * TILE as i32,
                );
                let rect = [x, y, x + TILE as i32 - 1, y + TILE as i32 - 1];
                let mut buf = TileBuffers::new();
                raster_tile(
                    level,
                    std::slice::from_ref(chunk),
                    (tile, rect),
                    &mut buf,
                    true,
                    [&[], &[]],
                );
                let depth = buf.depth.iter().map(|d| d.to_bits()).collect();
                (depth, buf.id, buf.coverage)
            })
            .collect()
    }

    #[test]
    fn small_triangles_rasterize_as_the_general_path_does() {
        // Four tiles, so that tile edges cut some triangles' boxes.
        let viewport = Viewport::new(2 * TILE, 2 * TILE);
        let mut rng = crate::test_rng::Rng(99);
        let mut random = move |n: i32| rng.below(n as u64) as i32;
        // Overlapping triangles a few pixels across or less, with random depths, around the
        // middle where the four tiles meet and hanging over the viewport's edges.
        let mut small = Chunk::default();
        while small.tris.len() < 6000 {
            let spread = if small.tris.len() % 2 == 0 {
                8
            } else {
                2 * TILE as i32 + 8
            };
            let centre = |r: i32| {
                if spread == 8 {
                    TILE as i32 * 256 + r
                } else {
                    r
                }
            };
            let (cx, cy) = (
                centre(random(spread * 256) - 4 * 256),
                centre(random(spread * 256) - 4 * 256),
            );
            let mut v = |_: ()| ScreenVertex {
                xy: [cx + random(900) - 450, cy + random(900) - 450],
                z: random(1000) as f32 / 1000.0,
                inv_w: 1.0,
            };
            let [a, b, c] = [v(()), v(()), v(())];
            if let Some(t) = setup_triangle([&a, &b, &c], &viewport, false, Cull::None, (0, [0; 3]))
            {
                small.tris.push(t);
            }
        }
        let is_small = |t: &&TriSetup| t.small != 0;
        assert!(small.tris.iter().filter(is_small).count() > 2000);
        // Small triangles whose box a tile edge cuts.
        let cut = |t: &&TriSetup| {
            let [x0, y0, x1, y1] = t.bbox();
            let edge = TILE as i32;
            (x0 < edge && x1 >= edge) || (y0 < edge && y1 >= edge)
        };
        assert!(small.tris.iter().filter(is_small).filter(cut).count() > 200);
        let mut general = Chunk::default();
        general.tris = small.tris.iter().map(TriSetup::without_small).collect();
        for chunk in [&mut small, &mut general] {
            bin_to_four_tiles(chunk);
        }
        let raster = |chunk: &Chunk| raster_four_tiles(chunk, SimdLevel::Scalar);
        let (a, b) = (raster(&small), raster(&general));
        assert!(a == b, "the small path differs from the general one");
        let overlaps: usize = a
            .iter()
            .map(|t| t.2.iter().filter(|&&c| c > 1).count())
            .sum();
        assert!(overlaps > 500, "{overlaps} pixels covered more than once");
    }

    #[test]
    fn every_simd_level_rasterizes_as_the_scalar_one() {
        // Overlapping triangles from sub-pixel to wider than a tile, so that every kind of row
        // (narrow rows tested per pixel, wide rows' spans) and tile edge is met, with depths
        // from a few values so that ties are common (the earlier triangle keeps the pixel).
        let viewport = Viewport::new(2 * TILE, 2 * TILE);
        let mut rng = crate::test_rng::Rng(2026);
        let mut random = move |n: i32| rng.below(n as u64) as i32;
        let mut chunk = Chunk::default();
        while chunk.tris.len() < 3000 {
            let size = [300, 2000, 4000, 9000, 40000][chunk.tris.len() % 5];
            let span = 2 * TILE as i32 * 256;
            let (cx, cy) = (random(span + 4096) - 2048, random(span + 4096) - 2048);
            let mut v = |_: ()| ScreenVertex {
                xy: [cx + random(size) - size / 2, cy + random(size) - size / 2],
                z: random(8) as f32 / 8.0,
                inv_w: 1.0,
            };
            let [a, b, c] = [v(()), v(()), v(())];
            if let Some(t) = setup_triangle([&a, &b, &c], &viewport, false, Cull::None, (0, [0; 3]))
            {
                chunk.tris.push(t);
            }
        }
        bin_to_four_tiles(&mut chunk);
        let raster = |level: SimdLevel| raster_four_tiles(&chunk, level);
        let scalar = raster(SimdLevel::Scalar);
        let covered: usize = scalar
            .iter()
            .map(|t| t.1.iter().filter(|&&id| id != u32::MAX).count())
            .sum();
        assert!(covered > 15000, "{covered} pixels covered");
        for level in SimdLevel::levels_under_test() {
            assert!(
                raster(level) == scalar,
                "{level:?} differs from the scalar rasterizer"
            );
        }
    }
}
