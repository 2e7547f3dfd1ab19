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

mod bins;
mod flat;

pub(crate) use bins::Bins;

use super::clip::{self, ClipVertex};
use super::frame::{FrameContext, SimdLevel};
use super::vertex::{Triangles, VertexStream};
use super::viewport::{HALF, ONE, SUBPIXEL_BITS, ScreenVertex, Viewport, project};
use crate::lighting::{Sample, illuminate_sample, illuminate_sample_tinted};
use crate::mesh::CLUSTER;
use crate::scene::{Cull, Shading};
use bins::{bin_triangle, sort_bins};
use flat::{flat_colors, flat_geometry, mean_color};
use glam::Vec3;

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
    /// vertices 1 and 2 were swapped; bits 5 and 6: with several samples per pixel, the
    /// interpolation's origin ([`TriSetup::origin`]) is one pixel right of, and one below, the
    /// box's corner.
    flags: u8,
    /// For a triangle whose bounding box holds at most 2 x 2 pixel centres, the ones it
    /// covers: bit `2 dy + dx` for pixel `(x0 + dx, y0 + dy)`; 0 for a larger triangle. The
    /// rasterizer depth-tests these pixels without evaluating edges again.
    pub small: u8,
}

impl TriSetup {
    /// The triangle without its small-triangle coverage, so that the rasterizer takes its
    /// general path (for the tests that compare the two).
    #[cfg(test)]
    pub(crate) fn without_small(&self) -> Self {
        TriSetup { small: 0, ..*self }
    }

    /// The pixel bounding box `[x0, y0, x1, y1]`, inclusive.
    #[inline(always)]
    pub fn bbox(&self) -> [i32; 4] {
        self.bbox.map(i32::from)
    }

    /// The pixel the attribute planes of shading start from: the corner of the box of pixel
    /// centres the triangle can cover, also with several samples per pixel (whose box may
    /// reach a pixel further left and up), so that a pixel is interpolated with the same bits
    /// whatever the sample count.
    #[inline(always)]
    pub fn origin(&self) -> [i32; 2] {
        [
            i32::from(self.bbox[0]) + i32::from((self.flags >> 5) & 1),
            i32::from(self.bbox[1]) + i32::from((self.flags >> 6) & 1),
        ]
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
    if ctx.settings.samples > 1 {
        // Multisampling: boxes and culls by the samples rather than the pixel centres.
        match ctx.simd {
            #[cfg(target_arch = "x86_64")]
            SimdLevel::Avx512 => {
                // Safety: a renderer only selects a level its CPU supports.
                unsafe { setup_chunk_ms_avx512(range, ctx, viewport, vertices, triangles, out) }
            }
            #[cfg(target_arch = "x86_64")]
            SimdLevel::Avx2 => {
                // Safety: as above.
                unsafe { setup_chunk_ms_avx2(range, ctx, viewport, vertices, triangles, out) }
            }
            _ => setup_chunk_with::<true>(range, ctx, viewport, vertices, triangles, out),
        }
        return;
    }
    match ctx.simd {
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx512 => {
            // Safety: a renderer only selects a level its CPU supports (`SimdLevel::is_supported`).
            unsafe { setup_chunk_avx512(range, ctx, viewport, vertices, triangles, out) }
        }
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx2 => {
            // Safety: as above.
            unsafe { setup_chunk_avx2(range, ctx, viewport, vertices, triangles, out) }
        }
        _ => setup_chunk_with::<false>(range, ctx, viewport, vertices, triangles, out),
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
        avx2: setup_chunk_with::<false>(range, ctx, viewport, vertices, triangles, out),
        avx512: setup_chunk_with::<false>(range, ctx, viewport, vertices, triangles, out),
    }
}

simd_fns! {
    fn (setup_chunk_ms_avx2, setup_chunk_ms_avx512)(
        range: std::ops::Range<usize>,
        ctx: &FrameContext,
        viewport: &Viewport,
        vertices: &VertexStream,
        triangles: Triangles,
        out: &mut Chunk,
    ) {
        avx2: setup_chunk_with::<true>(range, ctx, viewport, vertices, triangles, out),
        avx512: setup_chunk_with::<true>(range, ctx, viewport, vertices, triangles, out),
    }
}

/// [`setup_chunk`]'s body; `MS`: the frame has more than one sample per pixel
/// ([`setup_triangle_with`]).
#[inline(always)]
fn setup_chunk_with<const MS: bool>(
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
                    if let Some(tri) = setup_triangle_with::<MS>(
                        [&s[i0], &s[i1], &s[i2]],
                        viewport,
                        mirrored,
                        cull,
                        (o as u32, corner_ids),
                    ) {
                        bin_triangle::<MS>(&tri, viewport, before as u16, &mut out.pairs);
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
                        let Some(mut tri) = setup_triangle_with::<MS>(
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
                        bin_triangle::<MS>(&tri, viewport, out.tris.len() as u16, &mut out.pairs);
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
        flat_colors(
            ctx,
            &out.tris,
            triangles.objects,
            &vertices.eye_position,
            &vertices.colors,
            &mut out.flat_colors,
        );
        if ctx.terms {
            for tri in &out.tris {
                let object = triangles.objects[tri.object as usize];
                let (p, n) = flat_geometry(ctx, vertices, tri, object.mirrored);
                let m = &ctx.materials[object.material as usize];
                let (ambient, lights, model) = (ctx.ambient, &ctx.lights, &ctx.model);
                let chosen = ctx.chosen_light;
                out.flat_samples.push(if vertices.colors.is_empty() {
                    illuminate_sample(p, n, m, ambient, lights, model, chosen)
                } else {
                    let c = mean_color(&vertices.colors, tri.corners);
                    illuminate_sample_tinted(p, n, m, c, ambient, lights, model, chosen)
                });
            }
        }
    }
    sort_bins(viewport.n_tiles(), &out.pairs, &mut out.bins);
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

/// How far samples reach from a pixel centre in sub-pixel units: `[left/up, right/down]`,
/// 8/16 and 7/16 of a pixel (the standard patterns' extremes, `raster_ms::SAMPLES`).
pub(crate) const MS_REACH: [i64; 2] = [8 * 16, 7 * 16];

/// `TriSetup::flags` bit: vertices 1 and 2 were swapped to make the area positive.
const SWAPPED: u8 = 16;

/// Snaps, culls and builds the edge functions of one projected triangle; `id` is its object
/// and the original triangle's vertices in the vertex stream. One sample per pixel (for the
/// tests; the frame's setup calls [`setup_triangle_with`]).
#[cfg(test)]
#[inline(always)]
pub(super) fn setup_triangle(
    screen: [&ScreenVertex; 3],
    viewport: &Viewport,
    mirrored: bool,
    cull: Cull,
    id: (u32, [u32; 3]),
) -> Option<TriSetup> {
    setup_triangle_with::<false>(screen, viewport, mirrored, cull, id)
}

/// [`setup_triangle`]; with `MS` (several samples per pixel) the bounding box holds every
/// pixel one of whose samples can be inside (samples lie within 8/16 px of the centre, see
/// `raster_ms::SAMPLES`), and the culls by pixel centres are skipped (a triangle may cover
/// samples and no centre; `small` stays 0).
#[inline(always)]
pub(super) fn setup_triangle_with<const MS: bool>(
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
    // With several samples (`MS`): pixels whose sample offsets, -8/16..=7/16 px from the
    // centre (`MS_REACH`), reach `[min, max]`: `256 x + 128 - 128 <= max` and
    // `256 x + 128 + 112 >= min`.
    let (reach_lo, reach_hi) = if MS {
        (MS_REACH[0] as i32, MS_REACH[1] as i32)
    } else {
        (0, 0)
    };
    let first = |v: i32| (v - HALF as i32 - reach_hi + ONE as i32 - 1) >> SUBPIXEL_BITS;
    let last = |v: i32| (v - HALF as i32 + reach_lo) >> SUBPIXEL_BITS;
    let x0 = first(min(0)).max(0);
    let y0 = first(min(1)).max(0);
    // The single-sample box's corner, which is the planes' origin (`TriSetup::origin`): 0 or
    // 1 pixel from the multisample box's.
    let origin_moved = if MS {
        let first_centre = |v: i32| (v - HALF as i32 + ONE as i32 - 1) >> SUBPIXEL_BITS;
        let dx = first_centre(min(0)).max(0) - x0;
        let dy = first_centre(min(1)).max(0) - y0;
        debug_assert!((0..=1).contains(&dx) && (0..=1).contains(&dy));
        (dx as u8) << 5 | (dy as u8) << 6
    } else {
        0
    };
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
        | swapped
        | origin_moved;
    // A triangle whose box holds at most 2 x 2 pixel centres (most of a dense mesh's) is
    // tested at each of them: one that covers none is dropped here, before it costs a
    // set-up record, bin entries and a visit in the tile stage. The same test as the
    // rasterizer's, so no covered pixel is lost. Which of its pixel centres a triangle of a
    // pixel or two covers is close to a coin toss on an irregular mesh, so the four tests
    // are computed without branches (`small_coverage`): on the 1M bunny setup is 11% faster
    // than with a branch per test, on the regular 1M sphere 3-7% slower. (Testing the empty
    // box without a branch as well gave the bunny 13% and cost the sphere 13%.)
    let mut small = 0;
    if !MS && x1 - x0 <= 1 && y1 - y0 <= 1 {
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

#[cfg(test)]
mod tests;
