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

use super::clip::{self, ClipVertex};
use super::vertex::{Triangles, VertexStream};
use super::{FrameContext, batch};
use crate::lighting::{Sample, illuminate_sample};
use crate::mesh::CLUSTER;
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
/// The most input triangles per setup chunk: small enough that a clipped chunk's local
/// triangle ids fit in 16 bits.
pub(crate) const CHUNK: usize = 8192;
const _: () = assert!(CHUNK * clip::MAX_CLIPPED_TRIANGLES <= 1 << 16);

/// Input triangles per setup chunk for a frame of `n` triangles: a sixteenth of them (in whole
/// clusters of 64), between 1024 and [`CHUNK`], so that a frame of a few thousand triangles
/// still splits into enough chunks to keep every thread busy (two chunks of 8192 and 1608
/// left one thread with 84% of a 10k frame's setup), and a large frame into few enough that
/// visiting every chunk's bins per tile stays cheap. It depends on the triangle count only,
/// never on the thread count; no output depends on it.
pub(crate) fn chunk_size(n: usize) -> usize {
    n.div_ceil(16).next_multiple_of(64).clamp(1024, CHUNK)
}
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

/// An edge function `E(x, y) = a x + b y + c` over fixed-point coordinates. Inside the guard
/// band `|a|, |b| < 2^24`, so they are kept in `i32`; `c` needs up to 48 bits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Edge {
    /// Change per sub-pixel step in x.
    pub a: i32,
    /// Change per sub-pixel step in y.
    pub b: i32,
    /// The constant.
    pub c: i64,
}

impl Edge {
    /// The edge from `p` to `q`; positive on its left in y-down coordinates, i.e. inside a
    /// triangle of positive area.
    #[inline(always)]
    fn new(p: [i32; 2], q: [i32; 2]) -> Self {
        let a = p[1] - q[1];
        let b = q[0] - p[0];
        Edge {
            a,
            b,
            c: -(a as i64 * p[0] as i64 + b as i64 * p[1] as i64),
        }
    }

    /// Whether the edge from `p` to `q` is a top or a left edge: a top edge is horizontal
    /// with the inside below it (`dx > 0` here); a left edge goes up. Without branches
    /// (`&`, `|`): on an irregular mesh the direction of an edge is a coin toss, and with
    /// `||` and `&&` these were half of setup's mispredicted branches on the 1M bunny.
    #[inline(always)]
    fn is_top_left(p: [i32; 2], q: [i32; 2]) -> bool {
        let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
        (dy < 0) | ((dy == 0) & (dx > 0))
    }

    /// The value at the centre of pixel `(x, y)`.
    #[inline]
    pub fn at_pixel(&self, x: i32, y: i32) -> i64 {
        self.a as i64 * (x as i64 * ONE + HALF) + self.b as i64 * (y as i64 * ONE + HALF) + self.c
    }
}

/// `TriSetup::clipped` of a triangle that was not clipped: its vertices are the original
/// triangle's, with weights `(1, 0, 0)`, `(0, 1, 0)`, `(0, 0, 1)`.
pub(crate) const NOT_CLIPPED: u32 = u32::MAX;

/// A triangle ready for rasterization. Kept small (112 bytes): a 1M-triangle frame writes and
/// reads back one per visible triangle. What only some triangles need lives beside it in the
/// [`Chunk`]: the weights of clipped triangles' corners and flat colours.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TriSetup {
    /// Edge `i` is opposite vertex `i`; `E_i / area2` is vertex `i`'s screen-space weight.
    pub edges: [Edge; 3],
    /// Window depth at vertex 0.
    pub z0: f32,
    /// Depth change per unit of `E_1` and of `E_2`.
    pub dz: [f32; 2],
    /// `1 / (2 * area)` in fixed-point units.
    pub inv_area2: f32,
    /// `1 / w` at the three vertices, for perspective-correct interpolation.
    pub inv_w: [f32; 3],
    /// Pixel bounding box, clamped to the viewport: `x0..=x1`, `y0..=y1`.
    bbox: [u16; 4],
    /// The object the triangle belongs to.
    pub object: u32,
    /// The original triangle's vertices, in the vertex stream and in the mesh's order: what
    /// shading reads, without going back to the mesh.
    pub corners: [u32; 3],
    /// Index into `Chunk::clipped_bary`, or [`NOT_CLIPPED`].
    pub clipped: u32,
    /// Bit `i`: edge `i` is not a top or left edge; bit 3: the triangle faces away; bit 4:
    /// vertices 1 and 2 were swapped.
    flags: u8,
    /// For a triangle whose bounding box holds at most 2 x 2 pixel centres, the ones it
    /// covers: bit `2 dy + dx` for pixel `(x0 + dx, y0 + dy)`; 0 for a larger triangle. The
    /// rasterizer depth-tests these pixels without evaluating edges again.
    pub small: u8,
}

impl TriSetup {
    /// The pixel bounding box `[x0, y0, x1, y1]`, inclusive.
    #[inline(always)]
    pub fn bbox(&self) -> [i32; 4] {
        self.bbox.map(i32::from)
    }

    /// The top-left rule's bias of edge `i`: 0 for a top or left edge, -1 otherwise.
    #[inline(always)]
    pub fn bias(&self, i: usize) -> i64 {
        bias(self.flags, i)
    }

    /// Whether the triangle faces away from the eye.
    #[inline(always)]
    pub fn back_facing(&self) -> bool {
        self.flags & 8 != 0
    }

    /// Whether vertices 1 and 2 were swapped to make the area positive: an unclipped
    /// triangle's corners are then the original triangle's vertices 0, 2, 1.
    #[inline(always)]
    pub fn swapped(&self) -> bool {
        self.flags & SWAPPED != 0
    }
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
    /// Clipped triangles: the original triangle's weights at each of the three corners.
    pub clipped_bary: Vec<[Vec3; 3]>,
    /// Flat shading: each triangle's unclamped colour, parallel to `tris`.
    pub flat_colors: Vec<Vec3>,
    /// Flat shading with term images: each triangle's terms, parallel to `tris`.
    pub flat_samples: Vec<Sample>,
    /// (tile, local triangle) pairs before sorting; kept to reuse the memory.
    pairs: Vec<(u32, u16)>,
    /// Clusters of triangles culled whole (`mesh::Cluster`); one that straddles two chunks
    /// counts in both.
    pub clusters_culled: u32,
}

impl Chunk {
    /// The original triangle's weights at the three corners of `tri`.
    #[inline]
    pub fn bary(&self, tri: &TriSetup) -> Option<&[Vec3; 3]> {
        (tri.clipped != NOT_CLIPPED).then(|| &self.clipped_bary[tri.clipped as usize])
    }
}

/// Sets up triangles `range` of the frame's sequence into `out`, compiled for the frame's SIMD
/// level (integer and `f32` code, but the wider level's three-operand instructions and bit
/// extensions make it shorter); the same operations, so the same bits, at every level.
pub(crate) fn setup_chunk(
    range: std::ops::Range<usize>,
    ctx: &FrameContext,
    viewport: &Viewport,
    vertices: &VertexStream,
    triangles: Triangles,
    out: &mut Chunk,
) {
    match ctx.simd {
        #[cfg(target_arch = "x86_64")]
        super::SimdLevel::Avx512 => {
            // Safety: a renderer only selects a level its CPU supports (`SimdLevel::is_supported`).
            unsafe { setup_chunk_avx512(range, ctx, viewport, vertices, triangles, out) }
        }
        #[cfg(target_arch = "x86_64")]
        super::SimdLevel::Avx2 => {
            // Safety: as above.
            unsafe { setup_chunk_avx2(range, ctx, viewport, vertices, triangles, out) }
        }
        _ => setup_chunk_with(range, ctx, viewport, vertices, triangles, out),
    }
}

simd_fns! {
    fn (setup_chunk_avx2, setup_chunk_avx512)(
        range: std::ops::Range<usize>,
        ctx: &FrameContext,
        viewport: &Viewport,
        vertices: &VertexStream,
        triangles: Triangles,
        out: &mut Chunk,
    ) {
        avx2: setup_chunk_with(range, ctx, viewport, vertices, triangles, out),
        avx512: setup_chunk_with(range, ctx, viewport, vertices, triangles, out),
    }
}

/// [`setup_chunk`]'s body.
#[inline(always)]
fn setup_chunk_with(
    range: std::ops::Range<usize>,
    ctx: &FrameContext,
    viewport: &Viewport,
    vertices: &VertexStream,
    triangles: Triangles,
    out: &mut Chunk,
) {
    out.tris.clear();
    out.clipped_bary.clear();
    out.flat_colors.clear();
    out.flat_samples.clear();
    out.pairs.clear();
    out.clusters_culled = 0;
    let flat = ctx.settings.shading == Shading::Flat;
    let gouraud = ctx.settings.shading == Shading::Gouraud;
    let objects = triangles.objects;
    // The last object starting at or before the range (earlier ones with the same start are
    // empty).
    let mut o = objects
        .partition_point(|ob| ob.triangle_base as usize <= range.start)
        .saturating_sub(1);
    let mut t = range.start;
    while t < range.end {
        let object = objects[o];
        let mesh = triangles.scene.objects[o].mesh.triangles();
        let base = object.vertex_base as usize;
        let first = object.triangle_base as usize;
        let end = (first + mesh.len()).min(range.end);
        let (cull, mirrored) = (ctx.settings.cull, object.mirrored);
        // Built by the renderer before setup, for a frame that culls back faces.
        let clusters = match cull {
            Cull::Back => {
                let built = triangles.scene.objects[o].mesh.built_clusters();
                debug_assert!(built.is_some(), "clusters are built before setup");
                built.unwrap_or(&[])
            }
            _ => &[],
        };
        let (mut local, local_end) = (t - first, end - first);
        while local < local_end {
            let cluster = local / CLUSTER;
            let stop = ((cluster + 1) * CLUSTER).min(local_end);
            // A cluster whose every triangle faces away is culled whole. The per-triangle test
            // below would cull each of them too, unless snapping its corners to 1/256 pixel
            // flips its winding (a triangle far smaller than a pixel, or edge-on): such a
            // triangle faces away, and is dropped with its cluster
            // (`clustered_culling_drops_only_back_faces`).
            let skip = clusters
                .get(cluster)
                .is_some_and(|c| c.faces_away(object.eye));
            out.clusters_culled += u32::from(skip);
            let run = if skip { &[][..] } else { &mesh[local..stop] };
            local = stop;
            for corners in run {
                let [i0, i1, i2] = corners.map(|i| base + i as usize);
                let codes = [
                    vertices.outcode[i0],
                    vertices.outcode[i1],
                    vertices.outcode[i2],
                ];
                if codes[0] & codes[1] & codes[2] != 0 {
                    continue; // Trivially outside one plane.
                }
                let before = out.tris.len();
                let corner_ids = [i0 as u32, i1 as u32, i2 as u32];
                if codes[0] | codes[1] | codes[2] == 0 {
                    // Inside the guard band and the depth range: projected once per vertex already.
                    let s = &vertices.screen;
                    if let Some(tri) = setup_triangle(
                        [&s[i0], &s[i1], &s[i2]],
                        viewport,
                        mirrored,
                        cull,
                        (o as u32, corner_ids),
                    ) {
                        bin_triangle(&tri, viewport, before as u16, &mut out.pairs);
                        out.tris.push(tri);
                        if gouraud {
                            vertices.mark_needed(corner_ids);
                        }
                    }
                } else {
                    let positions = triangles.scene.objects[o].mesh.positions();
                    let c = corners.map(|i| object.clip(positions[i as usize]));
                    let clipped = clip::clip_triangle(c, codes, viewport.guard);
                    for corners in clipped.triangles() {
                        let projected = corners.map(|c: ClipVertex| project(c.position, viewport));
                        let [Some(a), Some(b), Some(c)] = projected else {
                            continue;
                        };
                        let Some(mut tri) = setup_triangle(
                            [&a, &b, &c],
                            viewport,
                            mirrored,
                            cull,
                            (o as u32, corner_ids),
                        ) else {
                            continue;
                        };
                        let mut bary = corners.map(|c| c.bary);
                        if tri.flags & SWAPPED != 0 {
                            bary.swap(1, 2);
                        }
                        tri.clipped = out.clipped_bary.len() as u32;
                        out.clipped_bary.push(bary);
                        bin_triangle(&tri, viewport, out.tris.len() as u16, &mut out.pairs);
                        out.tris.push(tri);
                        if gouraud {
                            vertices.mark_needed(corner_ids);
                        }
                    }
                }
            }
        }
        t = end;
        o += 1;
    }
    if flat {
        // The equation once per triangle, with the face normal, at the centroid: many at a time.
        batch::flat_colors(
            ctx,
            &out.tris,
            triangles.objects,
            &vertices.eye_position,
            &mut out.flat_colors,
        );
        if ctx.terms {
            for tri in &out.tris {
                let object = triangles.objects[tri.object as usize];
                let (centroid, normal) = flat_geometry(ctx, vertices, tri, object.mirrored);
                out.flat_samples.push(illuminate_sample(
                    centroid,
                    normal,
                    &ctx.materials[object.material as usize],
                    ctx.ambient,
                    &ctx.lights,
                    &ctx.model,
                    ctx.chosen_light,
                ));
            }
        }
    }
    sort_bins(viewport.n_tiles(), &out.pairs, &mut out.bins);
}

/// A vertex after the perspective divide and the viewport transform, snapped. `repr(C)`: the
/// vertex stage's AVX2 path writes it as four 4-byte lanes.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[repr(C)]
pub(crate) struct ScreenVertex {
    /// 16.8 fixed-point pixel coordinates, row 0 at the top; below 2^23 in magnitude inside
    /// the guard band.
    pub xy: [i32; 2],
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

/// The pixel centres of the (up to) 2 x 2 at the corner of box `[x0, y0, x1, y1]` that the
/// triangle with `edges` and `flags` covers, as [`TriSetup::small`]'s bits: each edge once at
/// `(x0, y0)` and stepped from there (exact in integers), without branches.
#[inline(always)]
fn small_coverage(edges: &[Edge; 3], flags: u8, [x0, y0, x1, y1]: [i32; 4]) -> u8 {
    let at = edges_at(edges, flags, x0, y0);
    let inside = |e: [i64; 3], dx: i64, dy: i64| {
        let step = |i: usize| e[i] + dx * edges[i].a as i64 * ONE + dy * edges[i].b as i64 * ONE;
        (step(0) >= 0) & (step(1) >= 0) & (step(2) >= 0)
    };
    let (right, below) = (x0 < x1, y0 < y1);
    u8::from(inside(at, 0, 0))
        | u8::from(right & inside(at, 1, 0)) << 1
        | u8::from(below & inside(at, 0, 1)) << 2
        | u8::from(right & below & inside(at, 1, 1)) << 3
}

/// The three edge functions plus their top-left biases at the centre of pixel `(x, y)`.
#[inline(always)]
fn edges_at(edges: &[Edge; 3], flags: u8, x: i32, y: i32) -> [i64; 3] {
    [0, 1, 2].map(|i| edges[i].at_pixel(x, y) + bias(flags, i))
}

/// The top-left rule's bias of edge `i` for [`TriSetup::flags`] `flags`: 0 for a top or left
/// edge, -1 otherwise.
#[inline(always)]
fn bias(flags: u8, i: usize) -> i64 {
    -(((flags >> i) & 1) as i64)
}

/// `TriSetup::flags` bit: vertices 1 and 2 were swapped to make the area positive.
const SWAPPED: u8 = 16;

/// Snaps, culls and builds the edge functions of one projected triangle; `id` is its object
/// and the original triangle's vertices in the vertex stream.
#[inline(always)]
fn setup_triangle(
    screen: [&ScreenVertex; 3],
    viewport: &Viewport,
    mirrored: bool,
    cull: Cull,
    (object, corners): (u32, [u32; 3]),
) -> Option<TriSetup> {
    let [v0, v1, v2] = screen;
    // Twice the signed area, exactly. Negative means counter-clockwise in NDC: a front face.
    let d1 = [(v1.xy[0] - v0.xy[0]) as i64, (v1.xy[1] - v0.xy[1]) as i64];
    let d2 = [(v2.xy[0] - v0.xy[0]) as i64, (v2.xy[1] - v0.xy[1]) as i64];
    let area2 = d1[0] * d2[1] - d1[1] * d2[0];
    if area2 == 0 {
        return None; // Degenerate on the pixel grid: no sample can be inside.
    }
    let back_facing = (area2 > 0) != mirrored;
    match cull {
        Cull::Back if back_facing => return None,
        Cull::Front if !back_facing => return None,
        _ => {}
    }
    // Reorder to positive area.
    let (v1, v2, area2, swapped) = if area2 < 0 {
        (v2, v1, -area2, SWAPPED)
    } else {
        (v1, v2, area2, 0)
    };
    let fixed = [v0.xy, v1.xy, v2.xy];

    // Pixels whose centre can be inside: 256 x + 128 within [min, max]. The shifts are floor
    // divisions by ONE.
    let min = |d: usize| fixed[0][d].min(fixed[1][d]).min(fixed[2][d]);
    let max = |d: usize| fixed[0][d].max(fixed[1][d]).max(fixed[2][d]);
    let first = |v: i32| (v - HALF as i32 + ONE as i32 - 1) >> SUBPIXEL_BITS;
    let last = |v: i32| (v - HALF as i32) >> SUBPIXEL_BITS;
    let x0 = first(min(0)).max(0);
    let y0 = first(min(1)).max(0);
    let x1 = last(max(0)).min(viewport.width as i32 - 1);
    let y1 = last(max(1)).min(viewport.height as i32 - 1);
    if x0 > x1 || y0 > y1 {
        return None; // No pixel centre in the bounding box.
    }

    let edges = [
        Edge::new(fixed[1], fixed[2]),
        Edge::new(fixed[2], fixed[0]),
        Edge::new(fixed[0], fixed[1]),
    ];
    debug_assert_eq!(
        edges[0].a as i64 * fixed[0][0] as i64
            + edges[0].b as i64 * fixed[0][1] as i64
            + edges[0].c,
        area2
    );
    let not_top_left = |p, q| u8::from(!Edge::is_top_left(p, q));
    let flags = not_top_left(fixed[1], fixed[2])
        | not_top_left(fixed[2], fixed[0]) << 1
        | not_top_left(fixed[0], fixed[1]) << 2
        | u8::from(back_facing) << 3
        | swapped;
    // A triangle whose box holds at most 2 x 2 pixel centres (most of a dense mesh's) is
    // tested at each of them: one that covers none is dropped here, before it costs a
    // set-up record, bin entries and a visit in the tile stage. The same test as the
    // rasterizer's, so no covered pixel is lost. Which of its pixel centres a triangle of a
    // pixel or two covers is close to a coin toss on an irregular mesh, so the four tests
    // are computed without branches (`small_coverage`): on the 1M bunny setup is 11% faster
    // than with a branch per test, on the regular 1M sphere 3-7% slower. (Testing the empty
    // box without a branch as well gave the bunny 13% and cost the sphere 13%.)
    let mut small = 0;
    if x1 - x0 <= 1 && y1 - y0 <= 1 {
        small = small_coverage(&edges, flags, [x0, y0, x1, y1]);
        if small == 0 {
            return None; // No pixel centre covered.
        }
    }
    let inv_area2 = (1.0 / area2 as f64) as f32;
    Some(TriSetup {
        edges,
        z0: v0.z,
        dz: [(v1.z - v0.z) * inv_area2, (v2.z - v0.z) * inv_area2],
        inv_area2,
        inv_w: [v0.inv_w, v1.inv_w, v2.inv_w],
        bbox: [x0 as u16, y0 as u16, x1 as u16, y1 as u16],
        object,
        corners,
        clipped: NOT_CLIPPED,
        flags,
        small,
    })
}

/// Rounds a finite fixed-point coordinate to the nearest integer, halves away from zero, without
/// the libm call `f32::round` becomes on baseline x86-64. Every vertex goes through this one
/// function, so a shared vertex snaps to the same point in every triangle.
#[inline]
fn snap(v: f32) -> i32 {
    if v >= 0.0 {
        (v + 0.5) as i32
    } else {
        (v - 0.5) as i32
    }
}

/// Flat shading with term images: the centroid and the face normal of `tri`'s eye-space
/// corners, as `batch::flat_colors` computes them for the colour.
fn flat_geometry(
    ctx: &FrameContext,
    vertices: &VertexStream,
    tri: &TriSetup,
    mirrored: bool,
) -> (Vec3, Vec3) {
    let p = tri
        .corners
        .map(|i| vertices.eye_position[i as usize].into());
    // (B - A) x (C - A) of the eye-space corners is the inverse-transpose normal up to the sign
    // of the model-view determinant.
    let flip = mirrored != (tri.back_facing() && ctx.settings.two_sided);
    let (centroid, n) = batch::centroid_and_normal(&p, if flip { -1.0 } else { 1.0 });
    (centroid.into(), n.into())
}

/// Appends `(tile, local)` for every tile the triangle may cover.
#[inline(always)]
fn bin_triangle(tri: &TriSetup, viewport: &Viewport, local: u16, pairs: &mut Vec<(u32, u16)>) {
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
                e.at_pixel(x, y) + tri.bias(i) < 0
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
fn sort_bins(n_tiles: usize, pairs: &[(u32, u16)], bins: &mut Bins) {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn top_left_rule_classifies_edges() {
        // Positive area in y-down space: (0,0) -> (1,0) -> (0,1), a top edge and a left edge.
        assert!(Edge::is_top_left([0, 0], [256, 0]), "top");
        assert!(Edge::is_top_left([0, 256], [0, 0]), "left");
        assert!(!Edge::is_top_left([256, 0], [0, 256]), "diagonal");
        assert!(!Edge::is_top_left([256, 256], [0, 256]), "bottom");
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
        assert_ne!(Edge::is_top_left(p, q), Edge::is_top_left(q, p));
    }

    #[test]
    fn small_triangles_are_kept_exactly_when_they_cover_a_pixel_centre() {
        let viewport = Viewport::new(16, 16);
        let vertex = |x: i32, y: i32| ScreenVertex {
            xy: [x, y],
            z: 0.5,
            inv_w: 1.0,
        };
        let setup = |v: [ScreenVertex; 3]| {
            setup_triangle(
                [&v[0], &v[1], &v[2]],
                &viewport,
                false,
                Cull::None,
                (0, [0; 3]),
            )
        };
        // Pixel (3, 4) has its centre at (3.5, 4.5), i.e. (896, 1152) in fixed point.
        let (cx, cy) = (3 * 256 + 128, 4 * 256 + 128);
        // Around the centre: kept, with its one pixel in the box.
        let around = setup([
            vertex(cx - 100, cy - 100),
            vertex(cx + 100, cy - 100),
            vertex(cx, cy + 100),
        ]);
        assert_eq!(around.map(|t| t.bbox()), Some([3, 4, 3, 4]));
        // Its box holds only that pixel too, but the centre is on the far side of its long edge:
        // dropped.
        let beside = setup([
            vertex(cx - 50, cy - 40),
            vertex(cx - 50, cy + 60),
            vertex(cx + 50, cy + 60),
        ]);
        assert_eq!(beside.map(|t| t.bbox()), None);

        // A sliver whose 2 x 1 box holds two centres and whose area covers neither: dropped.
        let sliver = setup([
            vertex(cx - 50, cy - 20),
            vertex(cx + 300, cy + 240),
            vertex(cx + 300, cy + 250),
        ]);
        assert!(sliver.is_none());
        // A centre on a top edge belongs to the triangle (top-left rule): kept.
        let top = setup([
            vertex(cx - 100, cy),
            vertex(cx + 100, cy),
            vertex(cx, cy + 100),
        ]);
        assert!(top.is_some());
        // On a bottom edge it does not: dropped.
        let bottom = setup([
            vertex(cx - 100, cy),
            vertex(cx, cy - 100),
            vertex(cx + 100, cy),
        ]);
        assert!(bottom.is_none());
    }

    /// A set-up triangle with the clipped weights of its corners, if it was clipped.
    type SetUp = (TriSetup, Option<[Vec3; 3]>);

    /// The set-up triangles of every chunk of `scene`, and how many clusters were culled
    /// whole.
    fn set_up(scene: &crate::scene::Scene) -> (Vec<SetUp>, u32) {
        let ctx = FrameContext::new(
            scene,
            super::super::Outputs::default(),
            super::super::SimdLevel::Scalar,
            Vec::new(),
            Vec::new(),
        );
        let viewport = Viewport::new(scene.render.width, scene.render.height);
        let (mut vertices, mut objects) = (VertexStream::default(), Vec::new());
        super::super::vertex::run(scene, &ctx, &viewport, &mut vertices, &mut objects);
        let triangles = Triangles::new(scene, &objects);
        // As the renderer does between the stages.
        if scene.render.cull == Cull::Back {
            for object in &scene.objects {
                object.mesh.clusters();
            }
        }
        let (mut all, mut culled) = (Vec::new(), 0);
        let mut chunk = Chunk::default();
        let size = chunk_size(triangles.len());
        for start in (0..triangles.len()).step_by(size) {
            let end = (start + size).min(triangles.len());
            setup_chunk(
                start..end,
                &ctx,
                &viewport,
                &vertices,
                triangles,
                &mut chunk,
            );
            culled += chunk.clusters_culled;
            all.extend(chunk.tris.iter().map(|t| {
                let bary = chunk.bary(t).copied();
                (TriSetup { clipped: 0, ..*t }, bary)
            }));
        }
        (all, culled)
    }

    #[test]
    fn clustered_culling_drops_only_back_faces() {
        use crate::primitives::Primitive;
        use crate::scene::{Camera, Object, Projection, Scene, Transform};
        use glam::Vec3;
        // Closed and open meshes, fine and coarse, and a sphere with jittered vertices, whose
        // clusters' normals spread irregularly.
        let mut meshes = vec![
            Primitive::Sphere {
                radius: 1.0,
                segments: 96,
                rings: 48,
            }
            .mesh(),
            Primitive::Torus {
                radius: 1.0,
                tube_radius: 0.3,
                segments: 64,
                tube_segments: 32,
            }
            .mesh(),
            Primitive::Teapot {
                size: 1.0,
                tessellation: 8,
            }
            .mesh(),
            Primitive::Cube { size: 2.0 }.mesh(),
        ];
        let mut rng = crate::test_rng::Rng(12345);
        let mut random = move || rng.range(-0.5, 0.5);
        let (positions, _, triangles) = meshes[0].clone().into_parts();
        let jittered = positions
            .iter()
            .map(|p| *p * (1.0 + 0.2 * random()))
            .collect();
        meshes.push(crate::Mesh::new(jittered, triangles).unwrap());

        let transforms = [
            Transform::default(),
            Transform {
                scale: Vec3::new(2.0, 0.5, 1.0),
                rotate: Vec3::new(30.0, 70.0, -10.0),
                translate: Vec3::new(0.3, -0.2, 0.5),
            },
            // Mirrored: front and back are swapped back on screen.
            Transform {
                scale: Vec3::new(-1.0, 1.0, 1.5),
                rotate: Vec3::new(0.0, 40.0, 20.0),
                translate: Vec3::ZERO,
            },
        ];
        let cameras = [
            (
                Vec3::new(0.5, 1.0, 5.0),
                Projection::Perspective { fov_y: 45.0 },
            ),
            // Close: triangles cross the near plane and are clipped.
            (
                Vec3::new(0.2, 0.1, 1.2),
                Projection::Perspective { fov_y: 90.0 },
            ),
            (
                Vec3::new(-3.0, 2.0, 1.0),
                Projection::Orthographic { height: 3.0 },
            ),
            // Just outside the surface, where the horizon is near and a cluster's extent
            // decides whether it can be culled.
            (
                Vec3::new(0.1, 0.05, 1.06),
                Projection::Perspective { fov_y: 120.0 },
            ),
        ];
        let mut culled_somewhere = 0;
        for mesh in &meshes {
            let mesh = std::sync::Arc::new(mesh.clone());
            for transform in transforms {
                for (eye, projection) in cameras {
                    let mut scene = Scene {
                        camera: Camera {
                            eye,
                            projection,
                            near: 0.05,
                            ..Camera::default()
                        },
                        ..Scene::default()
                    };
                    scene.render.width = 160;
                    scene.render.height = 120;
                    scene.objects.push(Object {
                        mesh: mesh.clone(),
                        material: Default::default(),
                        transform,
                    });
                    // Without culling nothing uses the clusters: its front faces are the
                    // reference, in the same order.
                    scene.render.cull = Cull::None;
                    let (all, none_culled) = set_up(&scene);
                    assert_eq!(none_culled, 0);
                    let front: Vec<_> = all.into_iter().filter(|(t, _)| !t.back_facing()).collect();
                    scene.render.cull = Cull::Back;
                    let (kept, clusters_culled) = set_up(&scene);
                    assert!(kept == front, "{eye} {projection:?} {transform:?}");
                    culled_somewhere += clusters_culled;
                }
            }
        }
        // The test means something only if whole clusters were culled.
        assert!(culled_somewhere > 250, "{culled_somewhere} clusters culled");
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
    fn raster_four_tiles(
        chunk: &Chunk,
        level: super::super::SimdLevel,
    ) -> Vec<(Vec<u32>, Vec<u32>, Vec<u32>)> {
        use super::super::raster::{TileBuffers, raster_tile};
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
        let mut general = Chunk {
            tris: small
                .tris
                .iter()
                .map(|t| TriSetup { small: 0, ..*t })
                .collect(),
            ..Chunk::default()
        };
        for chunk in [&mut small, &mut general] {
            bin_to_four_tiles(chunk);
        }
        let raster = |chunk: &Chunk| raster_four_tiles(chunk, super::super::SimdLevel::Scalar);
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
        use super::super::SimdLevel;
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
        for level in SimdLevel::ALL.into_iter().filter(|l| l.is_supported()) {
            assert!(
                raster(level) == scalar,
                "{level:?} differs from the scalar rasterizer"
            );
        }
    }

    #[test]
    fn bins_are_the_pairs_stably_sorted_by_tile() {
        let mut rng = crate::test_rng::Rng(99);
        let mut bins = Bins::default();
        for round in 0..50 {
            let n_tiles = 1 + round % 7;
            // Runs of one tile of random lengths, as consecutive triangles give.
            let mut pairs = Vec::new();
            while pairs.len() < 40 * round {
                let tile = rng.below(n_tiles as u64) as u32;
                for _ in 0..1 + rng.below(5) {
                    pairs.push((tile, pairs.len() as u16));
                }
            }
            sort_bins(n_tiles, &pairs, &mut bins);
            for tile in 0..n_tiles {
                let expected: Vec<u16> = pairs
                    .iter()
                    .filter(|p| p.0 as usize == tile)
                    .map(|p| p.1)
                    .collect();
                assert_eq!(bins.tile(tile), &expected[..], "round {round} tile {tile}");
            }
        }
    }

    #[test]
    fn bounding_box_shifts_match_floor_and_ceiling_division() {
        for v in -1000i32..1000 {
            let f = (v - HALF as i32 + ONE as i32 - 1) >> SUBPIXEL_BITS;
            let l = (v - HALF as i32) >> SUBPIXEL_BITS;
            let exact = (v as f64 - HALF as f64) / ONE as f64;
            assert_eq!(f, exact.ceil() as i32, "first pixel for {v}");
            assert_eq!(l, exact.floor() as i32, "last pixel for {v}");
        }
    }
}
