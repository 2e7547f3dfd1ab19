//! Stage 4 with several samples per pixel (`RenderSettings::samples` = 2, 4, 8 or 16): coverage
//! and depth per sample into the tile's sample planes, then each pixel classified for shading.
//!
//! Every sample is tested by the exact integer edge functions of `setup` with the top-left rule,
//! as pixel centres are at one sample: a sample sits `16 k` sub-pixel units (`k` sixteenths of a
//! pixel) from its pixel centre, which the 16.8 fixed point holds exactly, so two triangles
//! sharing an edge still cover each sample on it exactly once. Depth is interpolated per sample
//! from the same plane as at the centre (`z0 + E_1 dz_1 + E_2 dz_2` with the sample's unbiased
//! edge functions) and tested per sample, strictly less, in submission order.
//!
//! The sample planes are per tile (one [`TileBuffers`] per sample, reused by the worker), so
//! nothing of the frame's size is multiplied by the sample count. After the tile's triangles,
//! [`classify`] writes the pixel-level buffers that shading reads: a pixel whose samples all
//! hold one triangle (or none) gets that id, and shading treats it exactly as a single-sample
//! pixel (its centre is inside that triangle: the pattern's convex hull contains the centre and
//! the edge functions are affine); a pixel whose samples differ ("mixed", an edge) gets
//! [`NO_TRIANGLE`] there and its place in [`SampleBuffers::mixed`], for `shade::resolve`.

use super::frame::SimdLevel;
use super::raster::{
    NO_TRIANGLE, PREFETCH_AHEAD, Rect, SPAN_MIN, TileBuffers, WINDOW, covered_span, inside,
    prefetch,
};
use super::setup::Chunk;
use super::viewport::{ONE, SUBPIXEL_BITS, TILE};

/// The standard sample positions, `[x, y]` in sixteenths of a pixel from its centre, y down
/// (image rows): Direct3D 11's `D3D11_STANDARD_MULTISAMPLE_PATTERN` (the D3D11.3 functional
/// specification, section 3.5.7, "Standard Multisample Quality Levels"), which Vulkan's
/// "Standard sample locations" table (chapter "Rasterization", section "Multisampling") gives
/// as the same points measured from the pixel's corner (`(x + 8) / 16, (y + 8) / 16`).
/// llvmpipe uses the 4x pattern mirrored, being y up.
pub(crate) const SAMPLES_2: [[i8; 2]; 2] = [[4, 4], [-4, -4]];
/// 4x (see [`SAMPLES_2`]).
pub(crate) const SAMPLES_4: [[i8; 2]; 4] = [[-2, -6], [6, -2], [-6, 2], [2, 6]];
/// 8x (see [`SAMPLES_2`]).
pub(crate) const SAMPLES_8: [[i8; 2]; 8] = [
    [1, -3],
    [-1, 3],
    [5, 1],
    [-3, -5],
    [-5, 5],
    [-7, -1],
    [3, 7],
    [7, -7],
];
/// 16x (see [`SAMPLES_2`]).
pub(crate) const SAMPLES_16: [[i8; 2]; 16] = [
    [1, 1],
    [-1, -3],
    [-3, 2],
    [4, -1],
    [-5, -2],
    [2, 5],
    [5, 3],
    [3, -5],
    [-2, 6],
    [0, -7],
    [-4, -6],
    [-6, 4],
    [-8, 0],
    [7, -4],
    [6, 7],
    [-7, -8],
];

/// The sample pattern of `samples` per pixel (one sample: the centre).
pub(crate) fn pattern(samples: u32) -> &'static [[i8; 2]] {
    match samples {
        2 => &SAMPLES_2,
        4 => &SAMPLES_4,
        8 => &SAMPLES_8,
        16 => &SAMPLES_16,
        _ => &[[0, 0]],
    }
}

/// One worker's sample planes and the tile's mixed pixels.
pub(crate) struct SampleBuffers {
    /// Depth, winning triangle and (optionally) coverage count of each sample, one
    /// [`TileBuffers`] per sample of the pattern.
    pub planes: Vec<TileBuffers>,
    /// The places (`y * TILE + x` in the tile) of the pixels whose samples hold more than one
    /// triangle, or a triangle and the background, in raster order.
    pub mixed: Vec<u16>,
}

impl SampleBuffers {
    /// Buffers for no samples yet: [`raster_tile_ms`] adds the planes it needs.
    pub fn new() -> Self {
        SampleBuffers {
            planes: Vec::new(),
            mixed: Vec::with_capacity((TILE * TILE) as usize),
        }
    }
}

/// Rasterizes every triangle binned to `tile` at every sample of `samples` per pixel into
/// `sb`'s planes, compiled for `level`; the same integer tests and `f32` operations per sample
/// on every level.
pub(crate) fn raster_tile_ms(
    level: SimdLevel,
    chunks: &[Chunk],
    (tile, rect): (usize, Rect),
    sb: &mut SampleBuffers,
    samples: u32,
    count_coverage: bool,
) {
    let pattern = pattern(samples);
    while sb.planes.len() < pattern.len() {
        sb.planes.push(TileBuffers::new());
    }
    let planes = &mut sb.planes[..pattern.len()];
    match level {
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx512 => {
            // Safety: a renderer only selects a level its CPU supports (`SimdLevel::is_supported`).
            unsafe { raster_ms_avx512(chunks, tile, rect, planes, pattern, count_coverage) }
        }
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx2 => {
            // Safety: as above.
            unsafe { raster_ms_avx2(chunks, tile, rect, planes, pattern, count_coverage) }
        }
        _ => raster_ms_with::<false>(chunks, tile, rect, planes, pattern, count_coverage),
    }
}

simd_fns! {
    fn (raster_ms_avx2, raster_ms_avx512)(
        chunks: &[Chunk],
        tile: usize,
        rect: Rect,
        planes: &mut [TileBuffers],
        pattern: &[[i8; 2]],
        count_coverage: bool,
    ) {
        avx2: raster_ms_with::<true>(chunks, tile, rect, planes, pattern, count_coverage),
        avx512: raster_ms_with::<false>(chunks, tile, rect, planes, pattern, count_coverage),
    }
}

/// The multisample rasterizer: per triangle and row, each sample's row of the tile as
/// `raster::raster_tile_with` does a row of pixel centres (the same span solving, windows and
/// depth test), with the edge functions moved to the sample.
#[inline(always)]
fn raster_ms_with<const AVX2: bool>(
    chunks: &[Chunk],
    tile: usize,
    rect: Rect,
    planes: &mut [TileBuffers],
    pattern: &[[i8; 2]],
    count_coverage: bool,
) {
    for p in planes.iter_mut() {
        p.depth.fill(f32::INFINITY);
        p.id.fill(NO_TRIANGLE);
        if count_coverage {
            p.coverage.fill(0);
        }
    }
    for (chunk_index, chunk) in chunks.iter().enumerate() {
        let bin = chunk.bins.tile(tile);
        for (i, &local) in bin.iter().enumerate() {
            if let Some(&ahead) = bin.get(i + PREFETCH_AHEAD) {
                prefetch(&chunk.tris[ahead as usize]);
            }
            let tri = &chunk.tris[local as usize];
            let id = (chunk_index as u32) << 16 | local as u32;
            let bbox = tri.bbox();
            let x0 = bbox[0].max(rect[0]);
            let y0 = bbox[1].max(rect[1]);
            let x1 = bbox[2].min(rect[2]);
            let y1 = bbox[3].min(rect[3]);
            if x0 > x1 || y0 > y1 {
                continue;
            }
            let [ea, eb, ec] = tri.edges;
            let bias = [tri.bias(0), tri.bias(1), tri.bias(2)];
            let a = [ea.a, eb.a, ec.a];
            let dzdx = ONE as f32 * (eb.a as f32 * tri.dz[0] + ec.a as f32 * tri.dz[1]);
            let n = (x1 - x0 + 1) as usize;
            // Each edge function's change from a pixel centre to each sample: exact integers.
            let mut moved = [[0i64; 3]; 16];
            for (m, &[ox, oy]) in moved.iter_mut().zip(pattern) {
                let (ox, oy) = (16 * ox as i64, 16 * oy as i64);
                *m = [
                    ea.a as i64 * ox + ea.b as i64 * oy,
                    eb.a as i64 * ox + eb.b as i64 * oy,
                    ec.a as i64 * ox + ec.b as i64 * oy,
                ];
            }
            let mut e = [
                ea.at_pixel(x0, y0) + bias[0],
                eb.at_pixel(x0, y0) + bias[1],
                ec.at_pixel(x0, y0) + bias[2],
            ];
            let row_step = [ea.b as i64 * ONE, eb.b as i64 * ONE, ec.b as i64 * ONE];
            for y in y0..=y1 {
                let start = ((y - rect[1]) as u32 * TILE) as usize + (x0 - rect[0]) as usize;
                for (buf, m) in planes.iter_mut().zip(&moved) {
                    let es = [e[0] + m[0], e[1] + m[1], e[2] + m[2]];
                    let q = es.map(|v| (v >> SUBPIXEL_BITS).clamp(-(1 << 30), 1 << 30) as i32);
                    let z_row = tri.z0
                        + (es[1] - bias[1]) as f32 * tri.dz[0]
                        + (es[2] - bias[2]) as f32 * tri.dz[1];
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
                    let end = end as i32;
                    #[cfg(target_arch = "x86_64")]
                    if AVX2 {
                        let at = start + first;
                        if n <= SPAN_MIN {
                            // Safety: `AVX2` is only set in the AVX2 function; the planes have
                            // WINDOW entries of padding past the tile for the window.
                            unsafe {
                                super::raster::avx2_window::<true>(
                                    buf, at, first, 1, end, z_row, dzdx, q, a, id,
                                )
                            };
                        } else {
                            let windows = (end as usize - first).div_ceil(8);
                            // Safety: as above; the windows end within the row's padded span.
                            unsafe {
                                super::raster::avx2_window::<false>(
                                    buf, at, first, windows, end, z_row, dzdx, q, a, id,
                                )
                            };
                        }
                        continue;
                    }
                    if n <= SPAN_MIN {
                        let range = start + first..start + first + SPAN_MIN;
                        let depth = &mut buf.depth[range.clone()];
                        let ids = &mut buf.id[range];
                        for i in 0..SPAN_MIN {
                            let k = (first + i) as i32;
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
                for (e, step) in e.iter_mut().zip(row_step) {
                    *e += step;
                }
            }
        }
    }
}

/// Writes the pixel-level buffers shading reads from the sample planes, and lists the tile's
/// mixed pixels (see the module's introduction): per pixel the id its samples share or
/// [`NO_TRIANGLE`], the nearest sample's depth (the least) and the largest of the samples'
/// coverage counts.
pub(crate) fn classify(sb: &mut SampleBuffers, samples: u32, rect: Rect, buf: &mut TileBuffers) {
    const N: usize = (TILE * TILE) as usize;
    let planes = &sb.planes[..pattern(samples).len()];
    let (first, rest) = planes.split_first().expect("at least one sample");
    let ids: &mut [u32; N] = (&mut buf.id[..N]).try_into().expect("a tile");
    let depth: &mut [f32; N] = (&mut buf.depth[..N]).try_into().expect("a tile");
    let coverage: &mut [u32; N] = (&mut buf.coverage[..N]).try_into().expect("a tile");
    ids.copy_from_slice(&first.id[..N]);
    depth.copy_from_slice(&first.depth[..N]);
    coverage.copy_from_slice(&first.coverage[..N]);
    let mut differs = [false; N];
    for p in rest {
        let (pid, pd, pc) = (&p.id[..N], &p.depth[..N], &p.coverage[..N]);
        for i in 0..N {
            differs[i] |= pid[i] != ids[i];
            depth[i] = depth[i].min(pd[i]);
            coverage[i] = coverage[i].max(pc[i]);
        }
    }
    sb.mixed.clear();
    let width = (rect[2] - rect[0] + 1) as usize;
    for y in 0..=(rect[3] - rect[1]) as usize {
        for x in 0..width {
            let i = y * TILE as usize + x;
            if differs[i] {
                ids[i] = NO_TRIANGLE;
                sb.mixed.push(i as u16);
            }
        }
    }
}

#[cfg(test)]
mod tests;
