//! Binning: each set-up triangle goes to the bin of every 64x64 tile its bounding box
//! overlaps and no edge function rejects outright, and a chunk's `(tile, triangle)` pairs are
//! sorted into per-tile lists in submission order.

use super::TriSetup;
use crate::pipeline::viewport::{TILE, Viewport};

/// Tiles' lists of triangles, one chunk's worth: a compressed sparse row layout.
#[derive(Debug, Default)]
pub(crate) struct Bins {
    /// `offsets[t]..offsets[t + 1]` indexes `items` for tile `t`.
    pub offsets: Vec<u32>,
    /// Local triangle indices, in submission order within each tile.
    pub items: Vec<u16>,
    /// Where the next item of each tile goes while sorting; kept to reuse the memory.
    cursor: Vec<u32>,
}

impl Bins {
    /// The local triangle ids binned to `tile`.
    #[inline]
    pub fn tile(&self, tile: usize) -> &[u16] {
        &self.items[self.offsets[tile] as usize..self.offsets[tile + 1] as usize]
    }
}

/// Appends `(tile, local)` for every tile the triangle may cover; with `MS` (several samples
/// per pixel) the corner test allows for samples up to half a pixel from the centres.
#[inline(always)]
pub(super) fn bin_triangle<const MS: bool>(
    tri: &TriSetup,
    viewport: &Viewport,
    local: u16,
    pairs: &mut Vec<(u32, u16)>,
) {
    let [x0, y0, x1, y1] = tri.bbox();
    let (tx0, tx1) = (x0 as u32 / TILE, x1 as u32 / TILE);
    let (ty0, ty1) = (y0 as u32 / TILE, y1 as u32 / TILE);
    if tx0 == tx1 && ty0 == ty1 {
        pairs.push((ty0 * viewport.tiles_x + tx0, local));
        return;
    }
    for ty in ty0..=ty1 {
        for tx in tx0..=tx1 {
            // Reject the tile if one edge is negative at all four corner pixel centres (an
            // edge function is affine, so its maximum over the tile is at a corner).
            let (px0, py0) = ((tx * TILE) as i32, (ty * TILE) as i32);
            let px1 = (px0 + TILE as i32 - 1).min(viewport.width as i32 - 1);
            let py1 = (py0 + TILE as i32 - 1).min(viewport.height as i32 - 1);
            let outside = tri.edges.iter().enumerate().any(|(i, e)| {
                let x = if e.a > 0 { px1 } else { px0 };
                let y = if e.b > 0 { py1 } else { py0 };
                // A sample is at most half a pixel (128 units) from its centre in x and y.
                let slack = if MS {
                    128 * (e.a.unsigned_abs() as i64 + e.b.unsigned_abs() as i64)
                } else {
                    0
                };
                e.at_pixel(x, y) + tri.bias(i) + slack < 0
            });
            if !outside {
                pairs.push((ty * viewport.tiles_x + tx, local));
            }
        }
    }
}

/// Counting sort of `(tile, local)` pairs into per-tile lists, stable in submission order.
///
/// Both passes go a run of pairs in one tile at a time, with the tile's count or place in a
/// register: consecutive triangles mostly share a tile, and updating one counter in memory
/// pair after pair makes each update wait for the store before it.
pub(super) fn sort_bins(n_tiles: usize, pairs: &[(u32, u16)], bins: &mut Bins) {
    bins.offsets.clear();
    bins.offsets.resize(n_tiles + 1, 0);
    let runs = || {
        pairs
            .chunk_by(|a, b| a.0 == b.0)
            .map(|run| (run[0].0 as usize, run))
    };
    for (tile, run) in runs() {
        bins.offsets[tile + 1] += run.len() as u32;
    }
    for t in 0..n_tiles {
        bins.offsets[t + 1] += bins.offsets[t];
    }
    bins.items.clear();
    bins.items.resize(pairs.len(), 0);
    bins.cursor.clear();
    bins.cursor.extend_from_slice(&bins.offsets[..n_tiles]);
    for (tile, run) in runs() {
        let start = bins.cursor[tile] as usize;
        for (item, &(_, local)) in bins.items[start..start + run.len()].iter_mut().zip(run) {
            *item = local;
        }
        bins.cursor[tile] += run.len() as u32;
    }
}
