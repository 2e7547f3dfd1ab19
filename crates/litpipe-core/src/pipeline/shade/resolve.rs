//! Multisampling's resolve, and the alpha plane.
//!
//! A tile's pixels whose samples one triangle covers (or none) were shaded by the tile paths
//! exactly as single-sample pixels (`raster_ms`). Here each mixed pixel (samples of more than
//! one triangle, or of a triangle and the background) is shaded once per triangle that covers
//! any of its samples, with the per-pixel reference functions (`shade_pixel`,
//! [`shade_sample`], [`geometry`]) or their forms at a sample, then:
//!
//! - colour: each sample's colour clamped to `[0, 1]` (a triangle's colour once, weighted by
//!   the number of its samples; uncovered samples are the background), the mean taken in linear
//!   light and then encoded. With alpha, the mean over the covered samples only (straight
//!   alpha), so that `alpha C + (1 - alpha) background`, in linear light, is the colour without
//!   alpha;
//! - the unclamped linear colour and the term images: the same weighted mean, unclamped (the
//!   background counts as the background in `linear` and as zero terms, as a background pixel
//!   has them), so the terms still add up to the linear colour where the samples are covered;
//! - depth: the nearest sample's (the least); position and normal: those of the nearest
//!   sample's triangle at its shading point; coverage: the largest count of any sample.
//!
//! Where a triangle is shaded: at the pixel centre when the centre is inside it (by the
//! rasterizer's own edge test with the top-left rule), which is where a single sample would
//! shade it; otherwise at its covered sample nearest the centre (the lowest in the pattern's
//! order among equally near ones). A covered sample is inside the triangle, so no attribute is
//! extrapolated beyond it (a GPU shading at the centre would extrapolate, which is why GPUs
//! offer centroid sampling); the nearest one keeps the point as close as possible to the centre.

use super::gbuffer::GBuffer;
use super::gouraud::TriColors;
use super::phong::TriGeometry;
use super::planes::{Corners, WeightPlanes};
use super::{ShadeInputs, geometry, material_of, shade_sample};
use crate::lighting::{
    Sample, Terms, illuminate, illuminate_sample, illuminate_sample_tinted, illuminate_tinted,
};
use crate::pipeline::frame::{FrameTarget, Outputs, PixelOut, SimdLevel};
use crate::pipeline::output;
use crate::pipeline::raster::{NO_TRIANGLE, Rect, TileBuffers};
use crate::pipeline::raster_ms::{SampleBuffers, pattern};
use crate::pipeline::setup::{Chunk, TriSetup};
use crate::pipeline::viewport::TILE;
use crate::scene::Shading;
use glam::Vec3;

/// Writes the alpha of every pixel of `rect` from the pixel-level ids: 255 where a triangle
/// covers the pixel (every sample), 0 where none does. `resolve_tile` then writes the mixed
/// pixels' own.
pub(crate) fn write_alpha(rect: Rect, ids: Option<&[u32]>, target: &FrameTarget) {
    for y in rect[1]..=rect[3] {
        let row = ((y - rect[1]) as u32 * TILE) as usize;
        for x in rect[0]..=rect[2] {
            let covered = ids.is_some_and(|ids| ids[row + (x - rect[0]) as usize] != NO_TRIANGLE);
            // Safety: tiles are disjoint, so no other thread writes pixel (x, y), and `x, y`
            // lie inside the image (`rect` is clamped to it).
            unsafe { target.write_alpha(x as usize, y as usize, if covered { 255 } else { 0 }) };
        }
    }
}

/// Shades, averages and writes every mixed pixel of the tile (see the module's introduction),
/// after the tile paths wrote the others.
pub(crate) fn resolve_tile(
    inputs: &ShadeInputs,
    rect: Rect,
    sb: &SampleBuffers,
    buf: &TileBuffers,
    gb: &mut GBuffer,
    target: &FrameTarget,
    outputs: Outputs,
) {
    let ctx = inputs.ctx;
    let settings = &ctx.settings;
    if ctx.simd != SimdLevel::Scalar
        && settings.shading == Shading::Phong
        && outputs.wants_only_color()
        && !ctx.terms
    {
        // The common case, many pixels at a time: the same bytes.
        super::resolve_lanes::resolve_tile_lanes(inputs, rect, sb, gb, target);
        return;
    }
    let pattern = pattern(settings.samples);
    let planes = &sb.planes[..pattern.len()];
    let inv = 1.0 / pattern.len() as f32;
    let background = settings.background;
    let want_geometry = outputs.position || outputs.normal;
    // A triangle's planes, kept for its next mixed pixels (most edge triangles touch several).
    let mut cache = [(NO_TRIANGLE, TriPlanes::Flat); CACHE];
    for &at in &sb.mixed {
        let at = at as usize;
        let x = rect[0] + (at % TILE as usize) as i32;
        let y = rect[1] + (at / TILE as usize) as i32;
        let PixelTriangles {
            tris,
            n,
            uncovered,
            nearest,
        } = pixel_triangles(planes, at);
        let mut px = PixelOut {
            bytes: [0; 3],
            linear: Vec3::ZERO,
            depth: buf.depth[at],
            coverage: buf.coverage[at],
            position: Vec3::ZERO,
            normal: Vec3::ZERO,
            sample: Sample::default(),
        };
        // The clamped colours' weighted sum, and the last one.
        let (mut clamped, mut last) = (Vec3::ZERO, Vec3::ZERO);
        for (k, &(id, mask)) in tris[..n].iter().enumerate() {
            let (chunk, tri) = inputs.lookup(id);
            // Flat shading's colour and terms are the triangle's own: where it is shaded
            // matters only for the position and normal.
            let moved = if settings.shading == Shading::Flat && !want_geometry {
                [0, 0]
            } else {
                shading_point(tri, x, y, pattern, mask)
            };
            let linear = if ctx.terms {
                let sample = sample_at(inputs, id, x, y, moved);
                add_sample(&mut px.sample, &sample, mask.count_ones() as f32);
                match settings.shading {
                    Shading::Gouraud => shade_cached(inputs, &mut cache, id, x, y, moved),
                    Shading::Flat | Shading::Phong => sample.terms.total(),
                }
            } else {
                shade_cached(inputs, &mut cache, id, x, y, moved)
            };
            let w = mask.count_ones() as f32;
            last = unit3(linear);
            clamped += w * last;
            px.linear += w * linear;
            if want_geometry && k == nearest {
                (px.position, px.normal) = geometry_at(inputs, chunk, tri, x, y, moved);
            }
        }
        let covered = pattern.len() - uncovered as usize;
        let bg = uncovered as f32;
        let color = if settings.alpha && n == 1 {
            // One triangle's samples: its colour, exactly.
            last
        } else if settings.alpha {
            clamped / covered as f32
        } else {
            (clamped + bg * unit3(background)) * inv
        };
        px.bytes = output::encode(color, settings.encoding);
        px.linear = (px.linear + bg * background) * inv;
        scale_sample(&mut px.sample, inv);
        // Safety: tiles are disjoint, so no other thread writes pixel (x, y), and `x, y` lie
        // inside the image (`rect` is clamped to it).
        unsafe {
            target.write(x as usize, y as usize, &px);
            target.write_alpha(x as usize, y as usize, output::byte(covered as f32 * inv));
        }
    }
}

/// The triangles of a mixed pixel's samples ([`pixel_triangles`]).
pub(super) struct PixelTriangles {
    /// In the order of their first sample: the id, and the samples it covers as bits.
    pub(super) tris: [(u32, u16); 16],
    /// How many `tris` holds.
    pub(super) n: usize,
    /// The samples no triangle covers.
    pub(super) uncovered: u8,
    /// The entry of `tris` that holds the nearest sample (the least depth; the first of equal
    /// ones).
    pub(super) nearest: usize,
}

/// The triangles that cover the samples of pixel `at` (its place in the tile) in the sample
/// `planes`.
#[inline(always)]
pub(super) fn pixel_triangles(planes: &[TileBuffers], at: usize) -> PixelTriangles {
    let mut tris = [(NO_TRIANGLE, 0u16); 16];
    let (mut n, mut uncovered) = (0, 0);
    let (mut nearest_depth, mut nearest) = (f32::INFINITY, 0);
    for (s, plane) in planes.iter().enumerate() {
        let id = plane.id[at];
        if id == NO_TRIANGLE {
            uncovered += 1;
            continue;
        }
        let k = match tris[..n].iter().position(|t| t.0 == id) {
            Some(k) => k,
            None => {
                tris[n].0 = id;
                n += 1;
                n - 1
            }
        };
        tris[k].1 |= 1 << s;
        if plane.depth[at] < nearest_depth {
            (nearest_depth, nearest) = (plane.depth[at], k);
        }
    }
    PixelTriangles {
        tris,
        n,
        uncovered,
        nearest,
    }
}

/// `clamp(c, 0, 1)` per channel, as the output stage clamps.
#[inline]
pub(super) fn unit3(c: Vec3) -> Vec3 {
    Vec3::new(output::unit(c.x), output::unit(c.y), output::unit(c.z))
}

/// `sum += w s`, part by part.
fn add_sample(sum: &mut Sample, s: &Sample, w: f32) {
    let t = &mut sum.terms;
    t.emission += w * s.terms.emission;
    t.ambient += w * s.terms.ambient;
    t.diffuse += w * s.terms.diffuse;
    t.specular += w * s.terms.specular;
    sum.light += w * s.light;
}

/// `s *= k`, part by part.
fn scale_sample(s: &mut Sample, k: f32) {
    let Terms {
        emission,
        ambient,
        diffuse,
        specular,
    } = &mut s.terms;
    for v in [emission, ambient, diffuse, specular, &mut s.light] {
        *v *= k;
    }
}

/// Where triangle `tri`, covering the samples `mask` of pixel `(x, y)`, is shaded: the offset
/// from the centre in sixteenths of a pixel, `[0, 0]` when the centre is inside it (the edge
/// test with the top-left rule), else its covered sample nearest the centre.
pub(crate) fn shading_point(
    tri: &TriSetup,
    x: i32,
    y: i32,
    pattern: &[[i8; 2]],
    mask: u16,
) -> [i8; 2] {
    let centre_inside = (0..3).all(|i| tri.edges[i].at_pixel(x, y) + tri.bias(i) >= 0);
    if centre_inside {
        return [0, 0];
    }
    let distance = |p: [i8; 2]| p[0] as i32 * p[0] as i32 + p[1] as i32 * p[1] as i32;
    let mut best = [0, 0];
    let mut best_distance = i32::MAX;
    for (s, &p) in pattern.iter().enumerate() {
        if mask & (1 << s) != 0 && distance(p) < best_distance {
            (best, best_distance) = (p, distance(p));
        }
    }
    best
}

/// Entries of [`resolve_tile`]'s cache of triangles' planes.
const CACHE: usize = 64;

/// A triangle's interpolation planes for the frame's shading mode.
#[derive(Clone, Copy)]
enum TriPlanes {
    Flat,
    Gouraud(TriColors),
    Phong(TriGeometry),
}

/// `shade_pixel` at `moved` sixteenths of a pixel from the centre of pixel `(x, y)` (at the
/// centre, `shade_pixel`'s value), with the triangle's planes from the direct-mapped `cache` (made there if its
/// slot holds another triangle): the same functions on the same planes, so the same bits.
fn shade_cached(
    inputs: &ShadeInputs,
    cache: &mut [(u32, TriPlanes); CACHE],
    id: u32,
    x: i32,
    y: i32,
    moved: [i8; 2],
) -> Vec3 {
    let ctx = inputs.ctx;
    let (chunk, tri) = inputs.lookup(id);
    let slot = &mut cache[id as usize % CACHE];
    if slot.0 != id {
        let planes = match ctx.settings.shading {
            Shading::Flat => TriPlanes::Flat,
            Shading::Gouraud => TriPlanes::Gouraud(TriColors::new(inputs, chunk, tri)),
            Shading::Phong => TriPlanes::Phong(TriGeometry::new(inputs, chunk, tri)),
        };
        *slot = (id, planes);
    }
    match &slot.1 {
        TriPlanes::Flat => chunk.flat_colors[(id & 0xffff) as usize],
        TriPlanes::Gouraud(c) if moved == [0, 0] => c.at(x, y),
        TriPlanes::Gouraud(c) => c.at_moved(x, y, pixels(moved)),
        TriPlanes::Phong(g) => {
            let (p, n) = if moved == [0, 0] {
                g.at(x, y)
            } else {
                moved_geometry(g, x, y, moved)
            };
            let m = &ctx.materials[material_of(inputs, tri) as usize];
            let (ambient, lights, model) = (ctx.ambient, &ctx.lights, &ctx.model);
            match surface_color_at(inputs, chunk, tri, x, y, moved) {
                None => illuminate(p, n, m, ambient, lights, model),
                Some(c) => {
                    illuminate_tinted(p, n, m, c, ambient, lights, model, |_, _, _| {}).total()
                }
            }
        }
    }
}

/// `phong::surface_color` (the interpolated vertex colour of an object that has them) at
/// `moved` sixteenths of a pixel from pixel `(x, y)`'s centre.
fn surface_color_at(
    inputs: &ShadeInputs,
    chunk: &Chunk,
    tri: &TriSetup,
    x: i32,
    y: i32,
    moved: [i8; 2],
) -> Option<Vec3> {
    if moved == [0, 0] {
        return super::phong::surface_color(inputs, chunk, tri, x, y);
    }
    if !inputs.triangles.objects[tri.object as usize].colored {
        return None;
    }
    let planes = super::phong::color_planes(inputs, chunk, tri);
    let (dx, dy) = planes.offsets(x, y);
    let (fx, fy) = pixels(moved);
    Some(planes.splat::<f32>().surface_color(dx + fx, dy + fy).into())
}

/// Position and normal from `g` at `moved` sixteenths of a pixel from pixel `(x, y)`'s centre.
fn moved_geometry(g: &TriGeometry, x: i32, y: i32, moved: [i8; 2]) -> (Vec3, Vec3) {
    let (dx, dy) = g.planes.offsets(x, y);
    let (fx, fy) = pixels(moved);
    let (p, n) = g
        .planes
        .splat::<f32>()
        .position_normal(dx + fx, dy + fy, g.planes.perspective);
    (p.into(), n.into())
}

/// A sample offset in pixels.
#[inline]
pub(super) fn pixels(moved: [i8; 2]) -> (f32, f32) {
    (moved[0] as f32 / 16.0, moved[1] as f32 / 16.0)
}

/// [`geometry`] at `moved` sixteenths of a pixel from the centre of pixel `(x, y)`.
pub(crate) fn geometry_at(
    inputs: &ShadeInputs,
    chunk: &Chunk,
    tri: &TriSetup,
    x: i32,
    y: i32,
    moved: [i8; 2],
) -> (Vec3, Vec3) {
    if moved == [0, 0] {
        return geometry(inputs, chunk, tri, x, y);
    }
    moved_geometry(&TriGeometry::new(inputs, chunk, tri), x, y, moved)
}

/// [`shade_sample`] at `moved` sixteenths of a pixel from the centre of pixel `(x, y)`.
pub(crate) fn sample_at(inputs: &ShadeInputs, id: u32, x: i32, y: i32, moved: [i8; 2]) -> Sample {
    if moved == [0, 0] {
        return shade_sample(inputs, id, x, y);
    }
    let ctx = inputs.ctx;
    let (chunk, tri) = inputs.lookup(id);
    match ctx.settings.shading {
        Shading::Flat => shade_sample(inputs, id, x, y),
        Shading::Gouraud => {
            let corners = Corners::of(chunk, tri);
            let planes = WeightPlanes::new(tri, ctx.settings.interpolation);
            let (dx, dy) = planes.offsets(x, y);
            let (fx, fy) = pixels(moved);
            let w = planes
                .splat::<f32>()
                .at(dx + fx, dy + fy, planes.perspective);
            let w = corners.weights(w.into());
            let s = if tri.back_facing() && ctx.settings.two_sided {
                &inputs.vertices.sample_back
            } else {
                &inputs.vertices.sample_front
            };
            let [i0, i1, i2] = corners.vertices;
            Sample::blend(w, &s[i0], &s[i1], &s[i2])
        }
        Shading::Phong => {
            let (p, n) = geometry_at(inputs, chunk, tri, x, y, moved);
            let m = &ctx.materials[material_of(inputs, tri) as usize];
            let (ambient, lights, model) = (ctx.ambient, &ctx.lights, &ctx.model);
            let chosen = ctx.chosen_light;
            match surface_color_at(inputs, chunk, tri, x, y, moved) {
                None => illuminate_sample(p, n, m, ambient, lights, model, chosen),
                Some(c) => illuminate_sample_tinted(p, n, m, c, ambient, lights, model, chosen),
            }
        }
    }
}
