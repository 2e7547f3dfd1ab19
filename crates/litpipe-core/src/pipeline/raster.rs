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

use super::setup::{Chunk, ONE, TILE};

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
    /// The visible pixels' geometry, for eight-wide Phong shading.
    pub gbuffer: super::shade::GBuffer,
}

impl TileBuffers {
    /// Buffers for one tile.
    pub fn new() -> Self {
        let n = (TILE * TILE) as usize;
        TileBuffers {
            depth: vec![f32::INFINITY; n],
            id: vec![NO_TRIANGLE; n],
            coverage: vec![0; n],
            gbuffer: super::shade::GBuffer::new(),
        }
    }
}

/// The pixel rectangle of a tile, inclusive: `[x0, y0, x1, y1]`.
pub(crate) type Rect = [i32; 4];

/// Rasterizes every triangle binned to `tile` (whose pixels are `rect`) into `buf`.
pub(crate) fn raster_tile(
    chunks: &[Chunk],
    tile: usize,
    rect: Rect,
    buf: &mut TileBuffers,
    count_coverage: bool,
) {
    buf.depth.fill(f32::INFINITY);
    buf.id.fill(NO_TRIANGLE);
    if count_coverage {
        buf.coverage.fill(0);
    }
    for (chunk_index, chunk) in chunks.iter().enumerate() {
        for &local in chunk.bins.tile(tile) {
            let tri = &chunk.tris[local as usize];
            let id = (chunk_index as u32) << 16 | local as u32;
            // The part of the triangle's bounding box inside this tile.
            let x0 = tri.bbox[0].max(rect[0]);
            let y0 = tri.bbox[1].max(rect[1]);
            let x1 = tri.bbox[2].min(rect[2]);
            let y1 = tri.bbox[3].min(rect[3]);
            let [ea, eb, ec] = tri.edges;
            let step = [ea.a * ONE, eb.a * ONE, ec.a * ONE];
            for y in y0..=y1 {
                // Biased edge functions at the first pixel of the row.
                let mut e0 = ea.at_pixel(x0, y) + ea.bias;
                let mut e1 = eb.at_pixel(x0, y) + eb.bias;
                let mut e2 = ec.at_pixel(x0, y) + ec.bias;
                let row = ((y - rect[1]) as u32 * TILE) as usize;
                for x in x0..=x1 {
                    if (e0 | e1 | e2) >= 0 {
                        let i = row + (x - rect[0]) as usize;
                        if count_coverage {
                            buf.coverage[i] += 1;
                        }
                        // Depth from the unbiased weights of vertices 1 and 2.
                        let z = tri.z0
                            + (e1 - eb.bias) as f32 * tri.dz[0]
                            + (e2 - ec.bias) as f32 * tri.dz[1];
                        if z < buf.depth[i] {
                            buf.depth[i] = z;
                            buf.id[i] = id;
                        }
                    }
                    e0 += step[0];
                    e1 += step[1];
                    e2 += step[2];
                }
            }
        }
    }
}
