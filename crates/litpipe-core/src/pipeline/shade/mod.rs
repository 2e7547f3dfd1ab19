//! Stage 5, shading: each visible pixel once, from the visibility buffer.
//!
//! For the triangle that won the pixel, the screen-space weights `l_i = E_i / (2 area)` come
//! from the exact edge functions at the pixel centre. With perspective-correct interpolation
//! the weights become `b_i = (l_i / w_i) / sum_j (l_j / w_j)` (Heckbert and Moreton 1991):
//! attributes over `w` are linear in screen space, attributes themselves are not (slide 36).
//! With `Interpolation::Screen` the weights stay `l_i`, the lecture's artifact.
//!
//! The weights are then mapped back to the original, unclipped triangle, and:
//! - flat: the triangle's colour from setup (the equation at the centroid with the face normal);
//! - Gouraud: the lit vertex colours, interpolated unclamped (slide 26);
//! - Phong: the vertex normals and eye-space positions (and vertex colours, for an object that
//!   has them), interpolated, the normal renormalised, and the equation evaluated here
//!   (slide 28).
//!
//! The displayed value is clamped and encoded by `output`.
//!
//! This module is the tile driver: the per-pixel reference functions ([`shade_pixel`],
//! [`shade_sample`], [`geometry`]), the path for tiles that write more than the colour
//! ([`shade_tile`]) and the choice of the colour-only path. The rest, by what it is:
//! - `planes`: weight and attribute planes, one lane or many;
//! - `runs`: the runs of one triangle's pixels in a tile, and what is decided per run;
//! - `flat`, `gouraud`, `phong`: each shading mode's colour-only tile paths;
//! - `gbuffer`: the G-buffer, staging area and caches of the many-wide passes;
//! - `resolve`, `resolve_lanes`: multisampling's mixed pixels, one at a time or many (Phong);
//! - `encode`: colours into bytes and bytes into the frame's rows.

mod encode;
mod flat;
mod gbuffer;
mod gouraud;
mod phong;
mod planes;
pub(crate) mod resolve;
mod resolve_lanes;
mod runs;

pub(crate) use encode::fill_background;
pub(crate) use gbuffer::GBuffer;

use gouraud::TriColors;
use phong::TriGeometry;
use planes::{Corners, WeightPlanes};

use crate::lighting::{
    Sample, illuminate, illuminate_sample, illuminate_sample_tinted, illuminate_tinted,
};
use crate::pipeline::frame::{FrameContext, FrameTarget, Outputs, PixelOut, SimdLevel};
use crate::pipeline::output;
use crate::pipeline::raster::{NO_TRIANGLE, Rect, TileBuffers};
use crate::pipeline::setup::{Chunk, TriSetup};
use crate::pipeline::vertex::{Triangles, VertexStream};
use crate::pipeline::viewport::TILE;
use crate::scene::Shading;
use glam::Vec3;

/// Everything the shading of a tile reads.
pub(crate) struct ShadeInputs<'a> {
    pub ctx: &'a FrameContext,
    pub vertices: &'a VertexStream,
    pub triangles: Triangles<'a>,
    pub chunks: &'a [Chunk],
}

impl<'a> ShadeInputs<'a> {
    /// The chunk and the set-up triangle of visibility-buffer id `id`.
    #[inline]
    pub(crate) fn lookup(&self, id: u32) -> (&'a Chunk, &'a TriSetup) {
        let chunk = &self.chunks[(id >> 16) as usize];
        (chunk, &chunk.tris[(id & 0xffff) as usize])
    }
}

/// The eye-space position and shading normal at pixel `(x, y)` of `tri`.
pub(crate) fn geometry(
    inputs: &ShadeInputs,
    chunk: &Chunk,
    tri: &TriSetup,
    x: i32,
    y: i32,
) -> (Vec3, Vec3) {
    TriGeometry::new(inputs, chunk, tri).at(x, y)
}

/// The unclamped intensity of pixel `(x, y)`, which visibility-buffer id `id` covers.
#[inline]
pub(crate) fn shade_pixel(inputs: &ShadeInputs, id: u32, x: i32, y: i32) -> Vec3 {
    let ctx = inputs.ctx;
    let (chunk, tri) = inputs.lookup(id);
    match ctx.settings.shading {
        Shading::Flat => chunk.flat_colors[(id & 0xffff) as usize],
        // The colour-only paths' own interpolation, so that asking for more outputs changes
        // no colour.
        Shading::Gouraud => TriColors::new(inputs, chunk, tri).at(x, y),
        Shading::Phong => {
            let (p, n) = geometry(inputs, chunk, tri, x, y);
            let m = &ctx.materials[material_of(inputs, tri) as usize];
            let (ambient, lights, model) = (ctx.ambient, &ctx.lights, &ctx.model);
            match phong::surface_color(inputs, chunk, tri, x, y) {
                None => illuminate(p, n, m, ambient, lights, model),
                Some(c) => {
                    illuminate_tinted(p, n, m, c, ambient, lights, model, |_, _, _| {}).total()
                }
            }
        }
    }
}

/// The index of `tri`'s material in `FrameContext::materials`.
#[inline]
fn material_of(inputs: &ShadeInputs, tri: &TriSetup) -> u32 {
    inputs.triangles.objects[tri.object as usize].material
}

/// The equation's terms at pixel `(x, y)` of visibility-buffer id `id`, interpolated as the
/// shading mode interpolates colour (for term images).
pub(crate) fn shade_sample(inputs: &ShadeInputs, id: u32, x: i32, y: i32) -> Sample {
    let ctx = inputs.ctx;
    let (chunk, tri) = inputs.lookup(id);
    match ctx.settings.shading {
        Shading::Flat => chunk.flat_samples[(id & 0xffff) as usize],
        Shading::Gouraud => {
            // The weights of the colour's interpolation (`TriColors`), mapped back to the
            // original vertices.
            let corners = Corners::of(chunk, tri);
            let planes = WeightPlanes::new(tri, ctx.settings.interpolation);
            let (dx, dy) = planes.offsets(x, y);
            let w = corners.weights(planes.splat::<f32>().at(dx, dy, planes.perspective).into());
            let s = if tri.back_facing() && ctx.settings.two_sided {
                &inputs.vertices.sample_back
            } else {
                &inputs.vertices.sample_front
            };
            let [i0, i1, i2] = corners.vertices;
            Sample::blend(w, &s[i0], &s[i1], &s[i2])
        }
        Shading::Phong => {
            let (p, n) = geometry(inputs, chunk, tri, x, y);
            let m = &ctx.materials[material_of(inputs, tri) as usize];
            let (ambient, lights, model) = (ctx.ambient, &ctx.lights, &ctx.model);
            let chosen = ctx.chosen_light;
            match phong::surface_color(inputs, chunk, tri, x, y) {
                None => illuminate_sample(p, n, m, ambient, lights, model, chosen),
                Some(c) => illuminate_sample_tinted(p, n, m, c, ambient, lights, model, chosen),
            }
        }
    }
}

/// Shades every pixel of a rasterized tile and writes it to the frame.
pub(crate) fn shade_tile(
    inputs: &ShadeInputs,
    rect: Rect,
    buf: &TileBuffers,
    gb: &mut GBuffer,
    target: &FrameTarget,
    outputs: Outputs,
) {
    if outputs.wants_only_color() && !inputs.ctx.terms {
        shade_tile_color(inputs, rect, buf, gb, target);
        return;
    }
    if !inputs.ctx.terms && !outputs.terms && !outputs.linear && !outputs.coverage {
        // Only geometry besides the colour (depth, position, normal: what batch renders of
        // datasets ask for): the colour by the colour-only paths, many pixels at a time, which
        // give the same bytes as the pixel-at-a-time loop below; then the planes.
        shade_tile_color(inputs, rect, buf, gb, target);
        write_geometry(inputs, rect, buf, target, outputs);
        return;
    }
    let encoding = inputs.ctx.settings.encoding;
    let background = inputs.ctx.settings.background;
    let background_bytes = output::encode(background, encoding);
    for y in rect[1]..=rect[3] {
        let row = ((y - rect[1]) as u32 * TILE) as usize;
        for x in rect[0]..=rect[2] {
            let i = row + (x - rect[0]) as usize;
            let id = buf.id[i];
            let mut px = PixelOut {
                bytes: background_bytes,
                linear: background,
                depth: 1.0,
                coverage: buf.coverage[i],
                position: Vec3::ZERO,
                normal: Vec3::ZERO,
                sample: Sample::default(),
            };
            if id != NO_TRIANGLE {
                if inputs.ctx.terms {
                    px.sample = shade_sample(inputs, id, x, y);
                    // Flat and Phong: one evaluation gives both the terms and the colour, as
                    // the colour-only paths compute it. Gouraud interpolates the vertices'
                    // totals for the colour, not the sum of the interpolated terms (which
                    // differs in the last bits), so that asking for term images changes no
                    // colour.
                    px.linear = match inputs.ctx.settings.shading {
                        Shading::Gouraud => shade_pixel(inputs, id, x, y),
                        Shading::Flat | Shading::Phong => px.sample.terms.total(),
                    };
                } else {
                    px.linear = shade_pixel(inputs, id, x, y);
                }
                px.bytes = output::encode(px.linear, encoding);
                px.depth = buf.depth[i];
                if outputs.position || outputs.normal {
                    let (chunk, tri) = inputs.lookup(id);
                    (px.position, px.normal) = geometry(inputs, chunk, tri, x, y);
                }
            }
            // Safety: tiles are disjoint, so no other thread writes pixel (x, y), and `x, y`
            // lie inside the image (`rect` is clamped to it).
            unsafe { target.write(x as usize, y as usize, &px) };
        }
    }
}

/// Writes the depth, position and normal planes of a tile (1, zero and zero where nothing was
/// drawn), as [`shade_tile`]'s pixel loop does.
fn write_geometry(
    inputs: &ShadeInputs,
    rect: Rect,
    buf: &TileBuffers,
    target: &FrameTarget,
    outputs: Outputs,
) {
    let mut cache: Option<(u32, TriGeometry)> = None;
    for y in rect[1]..=rect[3] {
        let row = ((y - rect[1]) as u32 * TILE) as usize;
        for x in rect[0]..=rect[2] {
            let i = row + (x - rect[0]) as usize;
            let id = buf.id[i];
            let (mut depth, mut position, mut normal) = (1.0, Vec3::ZERO, Vec3::ZERO);
            if id != NO_TRIANGLE {
                depth = buf.depth[i];
                if outputs.position || outputs.normal {
                    // The triangle's planes once per run of its pixels, not once per pixel
                    // (the same values as `geometry`, which makes them anew each call).
                    if cache.as_ref().is_none_or(|(c, _)| *c != id) {
                        let (chunk, tri) = inputs.lookup(id);
                        cache = Some((id, TriGeometry::new(inputs, chunk, tri)));
                    }
                    let (_, g) = cache.as_ref().expect("set just above");
                    (position, normal) = g.at(x, y);
                }
            }
            // Safety: as in `shade_tile`.
            unsafe { target.write_geometry(x as usize, y as usize, depth, position, normal) };
        }
    }
}

/// The common case: only the encoded colour is wanted. The same shading as [`shade_tile`],
/// written straight into the frame's rows: many pixels at a time for Gouraud and Phong unless
/// the level is `SimdLevel::Scalar` (then a pixel at a time, the reference), flat shading as
/// runs of one colour.
fn shade_tile_color(
    inputs: &ShadeInputs,
    rect: Rect,
    buf: &TileBuffers,
    gb: &mut GBuffer,
    target: &FrameTarget,
) {
    let lanes = inputs.ctx.simd != SimdLevel::Scalar;
    match inputs.ctx.settings.shading {
        Shading::Flat => flat::shade_tile(inputs, rect, &buf.id, target),
        Shading::Gouraud if lanes => gouraud::shade_tile_lanes(inputs, rect, buf, gb, target),
        Shading::Gouraud => gouraud::shade_tile_pixels(inputs, rect, &buf.id, target),
        Shading::Phong if lanes => phong::shade_tile_lanes(inputs, rect, buf, gb, target),
        Shading::Phong => phong::shade_tile_reference(inputs, rect, buf, target),
    }
}
