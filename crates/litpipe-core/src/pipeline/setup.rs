//! Stage 3, triangle setup and binning.
//!
//! Each (clipped) triangle is divided by `w`, mapped to the viewport and snapped to 16.8 fixed
//! point: 8 sub-pixel bits, as in llvmpipe and Direct3D. Pixel centres sit at `(x + 0.5, y + 0.5)`,
//! i.e. at `256 x + 128` in fixed point. Row 0 is the top row, so y points down on screen.
//!
//! The three edge functions (Pineda 1988; Giesen, "Triangle rasterization in practice", 2013)
//! are exact 64-bit integers: with the guard band of `clip` every coordinate is below 2^23
//! sub-pixel units, so a product stays below 2^47. A pixel is covered when every edge function
//! is >= 0 at its centre, where an edge that is not a top or left edge first subtracts 1: the
//! top-left rule. Two triangles sharing an edge walk it in opposite directions, so their edge
//! functions there are exact negations and exactly one of them owns each pixel centre on it.
//!
//! The signed area in this y-down space is negative for triangles that wind counter-clockwise
//! in normalised device coordinates, i.e. front faces. Culling and zero-area rejection use that
//! same exact integer area. Every kept triangle is reordered to positive area, so "inside" is
//! always "all three edge functions non-negative".
//!
//! Binning: each triangle is appended to the bin of every 64x64 tile its bounding box overlaps
//! and that no edge function rejects outright. Triangles are set up in fixed-size chunks in
//! parallel; each chunk keeps its triangles and bins in submission order, and the tile stage
//! replays the chunks in order, so the image never depends on the thread count.

use super::FrameContext;
use super::clip::{self, ClipVertex};
use super::vertex::{ObjectInfo, TriangleStream, VertexStream};
use crate::lighting::{Sample, illuminate_sample};
use crate::normals::face_normal;
use crate::scene::{Cull, Shading};
use glam::{Vec2, Vec3, Vec4};

/// Sub-pixel bits of the fixed-point grid.
pub(crate) const SUBPIXEL_BITS: u32 = 8;
/// One pixel in fixed point.
pub(crate) const ONE: i64 = 1 << SUBPIXEL_BITS;
/// Half a pixel in fixed point: the offset of a pixel centre.
pub(crate) const HALF: i64 = ONE / 2;
/// Tile side in pixels.
pub(crate) const TILE: u32 = 64;
/// Input triangles per setup chunk. Fixed, so chunking never depends on the thread count; small
/// enough that a clipped chunk's local triangle ids fit in 16 bits.
pub(crate) const CHUNK: usize = 8192;
const _: () = assert!(CHUNK * clip::MAX_CLIPPED_TRIANGLES <= 1 << 16);
/// The guard band reaches this many pixels beyond each side of the viewport.
const GUARD_PIXELS: f32 = 8192.0;

/// The viewport: image size, tile grid and guard band.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Viewport {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Tiles across.
    pub tiles_x: u32,
    /// Tiles down.
    pub tiles_y: u32,
    /// Guard band half-extent in NDC units (the viewport is 1).
    pub guard: Vec2,
}

impl Viewport {
    /// The viewport of a `width` x `height` image.
    pub fn new(width: u32, height: u32) -> Self {
        Viewport {
            width,
            height,
            tiles_x: width.div_ceil(TILE),
            tiles_y: height.div_ceil(TILE),
            guard: Vec2::new(
                1.0 + 2.0 * GUARD_PIXELS / width as f32,
                1.0 + 2.0 * GUARD_PIXELS / height as f32,
            ),
        }
    }

    /// Number of tiles.
    pub fn n_tiles(&self) -> usize {
        (self.tiles_x * self.tiles_y) as usize
    }
}

/// An edge function `E(x, y) = a x + b y + c` over fixed-point coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Edge {
    /// Change per sub-pixel step in x.
    pub a: i64,
    /// Change per sub-pixel step in y.
    pub b: i64,
    /// The constant.
    pub c: i64,
    /// 0 for a top or left edge, -1 otherwise: the top-left rule.
    pub bias: i64,
}

impl Edge {
    /// The edge from `p` to `q`; positive on its left in y-down coordinates, i.e. inside a
    /// triangle of positive area.
    fn new(p: [i64; 2], q: [i64; 2]) -> Self {
        let dx = q[0] - p[0];
        let dy = q[1] - p[1];
        let a = -dy;
        let b = dx;
        // A top edge is horizontal with the inside below it (dx > 0 here); a left edge goes up.
        let top_left = dy < 0 || (dy == 0 && dx > 0);
        Edge {
            a,
            b,
            c: -(a * p[0] + b * p[1]),
            bias: if top_left { 0 } else { -1 },
        }
    }

    /// The value at the centre of pixel `(x, y)`.
    #[inline]
    pub fn at_pixel(&self, x: i32, y: i32) -> i64 {
        self.a * (x as i64 * ONE + HALF) + self.b * (y as i64 * ONE + HALF) + self.c
    }
}

/// A triangle ready for rasterization.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TriSetup {
    /// Edge `i` is opposite vertex `i`; `E_i / area2` is vertex `i`'s screen-space weight.
    pub edges: [Edge; 3],
    /// `1 / (2 * area)` in fixed-point units.
    pub inv_area2: f32,
    /// Pixel bounding box, clamped to the viewport: `x0..=x1`, `y0..=y1`.
    pub bbox: [i32; 4],
    /// Window depth at vertex 0.
    pub z0: f32,
    /// Depth change per unit of `E_1` and of `E_2`.
    pub dz: [f32; 2],
    /// `1 / w` at the three vertices, for perspective-correct interpolation.
    pub inv_w: [f32; 3],
    /// Weights of the original triangle's vertices at each of the three vertices.
    pub bary: [Vec3; 3],
    /// Index of the original triangle in the triangle stream.
    pub triangle: u32,
    /// Whether the triangle faces away from the eye.
    pub back_facing: bool,
    /// Flat shading: the unclamped colour of the whole triangle.
    pub flat_color: Vec3,
}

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

/// The output of setting up one chunk of triangles.
#[derive(Debug, Default)]
pub(crate) struct Chunk {
    /// Set-up triangles, in submission order.
    pub tris: Vec<TriSetup>,
    /// Their tiles.
    pub bins: Bins,
    /// Flat shading with term images: each triangle's terms, parallel to `tris`.
    pub flat_samples: Vec<Sample>,
    /// (tile, local triangle) pairs before sorting; kept to reuse the memory.
    pairs: Vec<(u32, u16)>,
}

/// Sets up triangles `range` of the stream into `out`.
pub(crate) fn setup_chunk(
    range: std::ops::Range<usize>,
    ctx: &FrameContext,
    viewport: &Viewport,
    vertices: &VertexStream,
    triangles: &TriangleStream,
    objects: &[ObjectInfo],
    out: &mut Chunk,
) {
    out.tris.clear();
    out.flat_samples.clear();
    out.pairs.clear();
    for t in range {
        let indices = triangles.indices[t];
        let object = objects[triangles.object[t] as usize];
        let codes = indices.map(|i| vertices.outcode[i as usize]);
        if codes[0] & codes[1] & codes[2] != 0 {
            continue; // Trivially outside one plane.
        }
        let mut flat_color = None;
        let mut emit = |screen: [ScreenVertex; 3], bary: [Vec3; 3], out: &mut Chunk| {
            let Some(mut tri) = setup_triangle(
                screen,
                bary,
                viewport,
                object.mirrored,
                ctx.settings.cull,
                t as u32,
            ) else {
                return;
            };
            if ctx.settings.shading == Shading::Flat {
                let sample: Sample = *flat_color.get_or_insert_with(|| {
                    flat_shade(ctx, vertices, indices, object, tri.back_facing)
                });
                tri.flat_color = sample.terms.total();
                if ctx.terms {
                    out.flat_samples.push(sample);
                }
            }
            let local = out.tris.len() as u16;
            bin_triangle(&tri, viewport, local, &mut out.pairs);
            out.tris.push(tri);
        };
        if codes[0] | codes[1] | codes[2] == 0 {
            // Inside the guard band and the depth range: projected once per vertex already.
            let screen = indices.map(|i| vertices.screen[i as usize]);
            emit(screen, [Vec3::X, Vec3::Y, Vec3::Z], out);
        } else {
            let clip_pos = indices.map(|i| vertices.clip[i as usize]);
            let clipped = clip::clip_triangle(clip_pos, codes, viewport.guard);
            for corners in clipped.triangles() {
                let projected = corners.map(|c: ClipVertex| project(c.position, viewport));
                if let [Some(a), Some(b), Some(c)] = projected {
                    emit([a, b, c], corners.map(|c| c.bary), out);
                }
            }
        }
    }
    sort_bins(viewport.n_tiles(), &mut out.pairs, &mut out.bins);
}

/// A vertex after the perspective divide and the viewport transform, snapped.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct ScreenVertex {
    /// 16.8 fixed-point pixel coordinates, row 0 at the top.
    pub xy: [i64; 2],
    /// Window depth in [0, 1].
    pub z: f32,
    /// `1 / w`.
    pub inv_w: f32,
}

/// Divides clip-space `p` by `w` and maps it to the viewport, snapped; `None` where the
/// result is not finite or `w <= 0`. Every vertex, clipped or not, goes through this one
/// function, so a vertex shared by several triangles snaps to the same point in each.
#[inline]
pub(crate) fn project(p: Vec4, viewport: &Viewport) -> Option<ScreenVertex> {
    let (w, h) = (viewport.width as f32, viewport.height as f32);
    let iw = 1.0 / p.w;
    // Perspective divide, then the viewport transform with row 0 at the top.
    let sx = (p.x * iw * 0.5 + 0.5) * w;
    let sy = (0.5 - p.y * iw * 0.5) * h;
    let sz = p.z * iw * 0.5 + 0.5;
    if !(sx.is_finite() && sy.is_finite() && sz.is_finite() && iw > 0.0) {
        return None;
    }
    Some(ScreenVertex {
        xy: [snap(sx * ONE as f32), snap(sy * ONE as f32)],
        z: sz,
        inv_w: iw,
    })
}

/// Snaps, culls and builds the edge functions of one projected triangle whose vertices have
/// the original triangle's weights `bary`.
fn setup_triangle(
    screen: [ScreenVertex; 3],
    mut bary: [Vec3; 3],
    viewport: &Viewport,
    mirrored: bool,
    cull: Cull,
    triangle: u32,
) -> Option<TriSetup> {
    let mut fixed = screen.map(|v| v.xy);
    let mut z = screen.map(|v| v.z);
    let mut inv_w = screen.map(|v| v.inv_w);

    // Twice the signed area, exactly. Negative means counter-clockwise in NDC: a front face.
    let area2 = (fixed[1][0] - fixed[0][0]) * (fixed[2][1] - fixed[0][1])
        - (fixed[1][1] - fixed[0][1]) * (fixed[2][0] - fixed[0][0]);
    if area2 == 0 {
        return None; // Degenerate on the pixel grid: no sample can be inside.
    }
    let back_facing = (area2 > 0) != mirrored;
    match cull {
        Cull::Back if back_facing => return None,
        Cull::Front if !back_facing => return None,
        _ => {}
    }
    let area2 = if area2 < 0 {
        fixed.swap(1, 2);
        z.swap(1, 2);
        inv_w.swap(1, 2);
        bary.swap(1, 2);
        -area2
    } else {
        area2
    };

    // Pixels whose centre can be inside: 256 x + 128 within [min, max].
    let min = |d: usize| fixed.iter().map(|p| p[d]).min().unwrap();
    let max = |d: usize| fixed.iter().map(|p| p[d]).max().unwrap();
    let first = |v: i64| (v - HALF).div_euclid(ONE) + i64::from((v - HALF).rem_euclid(ONE) != 0);
    let last = |v: i64| (v - HALF).div_euclid(ONE);
    let x0 = first(min(0)).max(0);
    let y0 = first(min(1)).max(0);
    let x1 = last(max(0)).min(viewport.width as i64 - 1);
    let y1 = last(max(1)).min(viewport.height as i64 - 1);
    if x0 > x1 || y0 > y1 {
        return None; // No pixel centre in the bounding box.
    }

    let edges = [
        Edge::new(fixed[1], fixed[2]),
        Edge::new(fixed[2], fixed[0]),
        Edge::new(fixed[0], fixed[1]),
    ];
    debug_assert_eq!(
        edges[0].a * fixed[0][0] + edges[0].b * fixed[0][1] + edges[0].c,
        area2
    );
    let inv_area2 = (1.0 / area2 as f64) as f32;
    Some(TriSetup {
        edges,
        inv_area2,
        bbox: [x0 as i32, y0 as i32, x1 as i32, y1 as i32],
        z0: z[0],
        dz: [(z[1] - z[0]) * inv_area2, (z[2] - z[0]) * inv_area2],
        inv_w,
        bary,
        triangle,
        back_facing,
        flat_color: Vec3::ZERO,
    })
}

/// Rounds a finite fixed-point coordinate to the nearest integer, halves away from zero, without
/// the libm call `f32::round` becomes on baseline x86-64. Every vertex goes through this one
/// function, so a shared vertex snaps to the same point in every triangle.
#[inline]
fn snap(v: f32) -> i64 {
    if v >= 0.0 {
        (v + 0.5) as i64
    } else {
        (v - 0.5) as i64
    }
}

/// Flat shading: the equation once per triangle, with the face normal, at the centroid.
fn flat_shade(
    ctx: &FrameContext,
    vertices: &VertexStream,
    indices: [u32; 3],
    object: ObjectInfo,
    back_facing: bool,
) -> Sample {
    let p = indices.map(|i| vertices.eye_position[i as usize]);
    // (B - A) x (C - A) of the eye-space corners is the inverse-transpose normal up to the sign
    // of the model-view determinant.
    let mut n = face_normal(p);
    if object.mirrored {
        n = -n;
    }
    if back_facing && ctx.settings.two_sided {
        n = -n;
    }
    let centroid = (p[0] + p[1] + p[2]) / 3.0;
    illuminate_sample(
        centroid,
        n,
        &ctx.materials[object.material as usize],
        ctx.ambient,
        &ctx.lights,
        &ctx.model,
        ctx.chosen_light,
    )
}

/// Appends `(tile, local)` for every tile the triangle may cover.
fn bin_triangle(tri: &TriSetup, viewport: &Viewport, local: u16, pairs: &mut Vec<(u32, u16)>) {
    let [x0, y0, x1, y1] = tri.bbox;
    let (tx0, tx1) = (x0 as u32 / TILE, x1 as u32 / TILE);
    let (ty0, ty1) = (y0 as u32 / TILE, y1 as u32 / TILE);
    for ty in ty0..=ty1 {
        for tx in tx0..=tx1 {
            if tx0 != tx1 || ty0 != ty1 {
                // Reject the tile if one edge is negative at all four corner pixel centres
                // (an edge function is affine, so its maximum over the tile is at a corner).
                let (px0, py0) = ((tx * TILE) as i32, (ty * TILE) as i32);
                let px1 = (px0 + TILE as i32 - 1).min(viewport.width as i32 - 1);
                let py1 = (py0 + TILE as i32 - 1).min(viewport.height as i32 - 1);
                let outside = tri.edges.iter().any(|e| {
                    let x = if e.a > 0 { px1 } else { px0 };
                    let y = if e.b > 0 { py1 } else { py0 };
                    e.at_pixel(x, y) + e.bias < 0
                });
                if outside {
                    continue;
                }
            }
            pairs.push((ty * viewport.tiles_x + tx, local));
        }
    }
}

/// Counting sort of `(tile, local)` pairs into per-tile lists, stable in submission order.
fn sort_bins(n_tiles: usize, pairs: &mut [(u32, u16)], bins: &mut Bins) {
    bins.offsets.clear();
    bins.offsets.resize(n_tiles + 1, 0);
    for &(tile, _) in pairs.iter() {
        bins.offsets[tile as usize + 1] += 1;
    }
    for t in 0..n_tiles {
        bins.offsets[t + 1] += bins.offsets[t];
    }
    bins.items.clear();
    bins.items.resize(pairs.len(), 0);
    bins.cursor.clear();
    bins.cursor.extend_from_slice(&bins.offsets[..n_tiles]);
    for &(tile, local) in pairs.iter() {
        let slot = &mut bins.cursor[tile as usize];
        bins.items[*slot as usize] = local;
        *slot += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn top_left_rule_classifies_edges() {
        // Positive area in y-down space: (0,0) -> (1,0) -> (0,1), a top edge and a left edge.
        let top = Edge::new([0, 0], [256, 0]);
        assert_eq!(top.bias, 0);
        let left = Edge::new([0, 256], [0, 0]);
        assert_eq!(left.bias, 0);
        let diagonal = Edge::new([256, 0], [0, 256]);
        assert_eq!(diagonal.bias, -1);
        let bottom = Edge::new([256, 256], [0, 256]);
        assert_eq!(bottom.bias, -1);
    }

    #[test]
    fn shared_edge_functions_are_negations() {
        let p = [123, -45];
        let q = [999, 777];
        let e = Edge::new(p, q);
        let f = Edge::new(q, p);
        for (x, y) in [(0, 0), (3, 2), (-7, 11)] {
            assert_eq!(e.at_pixel(x, y), -f.at_pixel(x, y));
        }
        // Exactly one of the two owns a point on the edge.
        assert_ne!(e.bias, f.bias);
    }
}
