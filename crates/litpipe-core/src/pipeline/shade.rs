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
//! - Gouraud: the vertex colours, interpolated unclamped (slide 26);
//! - Phong: the vertex normals and eye-space positions, interpolated, the normal renormalised,
//!   and the equation evaluated here (slide 28).
//!
//! The displayed value is clamped and encoded by `output`.

use super::batch::{material_gather, material_splat};
use super::raster::{NO_TRIANGLE, Rect, TileBuffers};
use super::setup::{Chunk, TILE, TriSetup};
use super::vertex::{Triangles, VertexStream};
use super::{FrameContext, FrameTarget, Outputs, PixelOut, SimdLevel};
#[cfg(target_arch = "x86_64")]
use crate::lanes::{Avx2x8, Avx2x16};
use crate::lanes::{Lanes, Real, V3, Wide};
use crate::lighting::illuminate_lanes;
use crate::lighting::{Sample, illuminate, illuminate_sample};
use crate::scene::{Interpolation, Shading};
use glam::{Vec3, Vec4};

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

/// Where a set-up triangle's corner values come from: vertex-stream indices and, for a
/// clipped triangle, the weights of those vertices at each of its corners.
#[derive(Clone, Copy)]
struct Corners<'a> {
    vertices: [usize; 3],
    bary: Option<&'a [Vec3; 3]>,
}

impl<'a> Corners<'a> {
    #[inline]
    fn of(chunk: &'a Chunk, tri: &TriSetup) -> Self {
        let v = tri.corners.map(|i| i as usize);
        match chunk.bary(tri) {
            Some(bary) => Corners {
                vertices: v,
                bary: Some(bary),
            },
            None if tri.swapped() => Corners {
                vertices: [v[0], v[2], v[1]],
                bary: None,
            },
            None => Corners {
                vertices: v,
                bary: None,
            },
        }
    }

    /// A per-vertex attribute at the set-up triangle's three corners. Always inlined: pass 1
    /// calls it for every triangle it meets, and out of line it cost the bunny's Phong frame
    /// 5% of pass 1's instructions.
    #[inline(always)]
    fn values(&self, attribute: &[Vec3]) -> [Vec3; 3] {
        let v = self.vertices.map(|i| attribute[i]);
        match self.bary {
            None => v,
            Some(bary) => bary.map(|b| b.x * v[0] + b.y * v[1] + b.z * v[2]),
        }
    }

    /// The weights of `self.vertices` at a point with corner weights `w`.
    #[inline]
    fn weights(&self, w: Vec3) -> Vec3 {
        match self.bary {
            None => w,
            Some(b) => w.x * b[0] + w.y * b[1] + w.z * b[2],
        }
    }
}

/// A set-up triangle's screen-space weights as planes around the first pixel of its bounding
/// box: exact there (from the integer edge functions), stepped in `f32` over the few pixels of
/// a tile, so within a few ulps of the exact weights. Built once per triangle and tile.
#[derive(Clone, Copy)]
pub(crate) struct WeightPlanes {
    origin: [i32; 2],
    l0: Vec3,
    ldx: Vec3,
    ldy: Vec3,
    inv_w: Vec3,
    perspective: bool,
}

impl WeightPlanes {
    #[inline(always)]
    pub(crate) fn new(tri: &TriSetup, interpolation: Interpolation) -> Self {
        let [x0, y0, ..] = tri.bbox();
        let origin = [x0, y0];
        let scale = tri.inv_area2 as f64;
        let at = |e: &super::setup::Edge| (e.at_pixel(origin[0], origin[1]) as f64 * scale) as f32;
        // A pixel's step, `(256 d) scale`, as `d (256 scale)`: both products are exact
        // scalings by 2^8 of `d scale`, so the two round alike, and the six steps go as one
        // multiplication per lane.
        let pixel_scale = scale * super::setup::ONE as f64;
        let [e0, e1, e2] = &tri.edges;
        let steps = [e0.a, e1.a, e2.a, e0.b, e1.b, e2.b, 0, 0];
        let [ax, bx, cx, ay, by, cy, ..] = steps.map(|d| (d as f64 * pixel_scale) as f32);
        WeightPlanes {
            origin,
            l0: Vec3::new(at(e0), at(e1), at(e2)),
            ldx: Vec3::new(ax, bx, cx),
            ldy: Vec3::new(ay, by, cy),
            inv_w: Vec3::from_array(tri.inv_w),
            perspective: interpolation == Interpolation::Perspective,
        }
    }

    /// The weight planes over `w` at each corner (the weights themselves in screen space):
    /// `l0 q, ldx q, ldy q`, whose blend with the corners' values gives the numerators' planes
    /// and, blending 1s, the denominator's.
    #[inline(always)]
    fn over_w(&self) -> [Vec3; 3] {
        let q = if self.perspective {
            self.inv_w
        } else {
            Vec3::ONE
        };
        [self.l0 * q, self.ldx * q, self.ldy * q]
    }
}

/// `K` attributes of a set-up triangle as planes over the pixel grid (Heckbert and Moreton
/// 1991). With perspective-correct interpolation, attribute `k` at offsets `dx, dy` from the
/// bounding box's corner is
///
/// ```text
/// (c0[k] + cdx[k] dx + cdy[k] dy) / (d0 + ddx dx + ddy dy)
/// ```
///
/// whose numerator is `sum_i a_ik l_i / w_i` and denominator `sum_i l_i / w_i`: both linear in
/// screen space, as the weights `l_i` are ([`WeightPlanes`]), so `b_i = (l_i / w_i) / sum_j
/// (l_j / w_j)` blends the corners' values. With screen-space interpolation the numerator is
/// `sum_i a_ik l_i` and the denominator 1. Built once per triangle and tile from its weight
/// planes; per pixel, two products and two sums per attribute and one division.
#[derive(Clone, Copy)]
pub(crate) struct Planes<const K: usize> {
    origin: [i32; 2],
    c0: [f32; K],
    cdx: [f32; K],
    cdy: [f32; K],
    /// `d0, ddx, ddy`.
    den: [f32; 3],
    perspective: bool,
}

impl<const K: usize> Planes<K> {
    /// The planes of `values`, the attributes at the set-up triangle's three corners.
    #[inline(always)]
    fn new(tri: &TriSetup, interpolation: Interpolation, values: [[f32; K]; 3]) -> Self {
        const { assert!(K < 4 * BLEND) };
        let w = WeightPlanes::new(tri, interpolation);
        // The weight planes over `w` at each corner (the weights themselves in screen space),
        // blended with the corners' values four attributes at a time (`Vec4`, the same IEEE
        // operations per lane as `f32`): the `K` values and after them a 1, whose blend
        // `1 s.x + 1 s.y + 1 s.z` is exactly the denominator's `s.x + s.y + s.z`.
        let [s0, sdx, sdy] = w.over_w();
        // The `Vec4`s that hold the values and the 1.
        let used = (K + 4) / 4;
        let corner = |i: usize| -> [Vec4; BLEND] {
            let at = |j: usize| if j < K { values[i][j] } else { 1.0 };
            let mut v = [Vec4::ONE; BLEND];
            for (h, v) in v.iter_mut().enumerate().take(used) {
                *v = Vec4::new(at(4 * h), at(4 * h + 1), at(4 * h + 2), at(4 * h + 3));
            }
            v
        };
        let v = [corner(0), corner(1), corner(2)];
        let (c0, cdx, cdy) = (
            blend(&v, s0, used),
            blend(&v, sdx, used),
            blend(&v, sdy, used),
        );
        let first = |b: &[f32; 4 * BLEND]| -> [f32; K] { b[..K].try_into().expect("K < 4 BLEND") };
        Planes {
            origin: w.origin,
            c0: first(&c0),
            cdx: first(&cdx),
            cdy: first(&cdy),
            den: [c0[K], cdx[K], cdy[K]],
            perspective: w.perspective,
        }
    }

    /// Planes that no triangle has, for caches' empty slots.
    const UNUSED: Self = Planes {
        origin: [0, 0],
        c0: [0.0; K],
        cdx: [0.0; K],
        cdy: [0.0; K],
        den: [1.0, 0.0, 0.0],
        perspective: false,
    };

    /// Pixel `(x, y)`'s offsets from the planes' origin, as every interpolation takes them.
    #[inline(always)]
    fn offsets(&self, x: i32, y: i32) -> (f32, f32) {
        ((x - self.origin[0]) as f32, (y - self.origin[1]) as f32)
    }

    /// The planes in every lane.
    #[inline(always)]
    fn splat<R: Real>(&self) -> LanePlanes<R, K> {
        // Loops rather than `array::map`, which does not inline into the SIMD functions.
        let mut t = LanePlanes {
            c0: [R::splat(0.0); K],
            cdx: [R::splat(0.0); K],
            cdy: [R::splat(0.0); K],
            den: [R::splat(0.0); 3],
        };
        for k in 0..K {
            t.c0[k] = R::splat(self.c0[k]);
            t.cdx[k] = R::splat(self.cdx[k]);
            t.cdy[k] = R::splat(self.cdy[k]);
        }
        for k in 0..3 {
            t.den[k] = R::splat(self.den[k]);
        }
        t
    }
}

/// `Vec4`s of attributes [`Planes::new`] blends: Phong's six and the denominator's 1.
const BLEND: usize = 2;

/// `v[0] s.x + v[1] s.y + v[2] s.z`, in that order, for each attribute of the first `used`
/// `Vec4`s.
#[inline(always)]
fn blend(v: &[[Vec4; BLEND]; 3], s: Vec3, used: usize) -> [f32; 4 * BLEND] {
    let mut out = [1.0; 4 * BLEND];
    for h in 0..used {
        let b = blend4([v[0][h], v[1][h], v[2][h]], s);
        out[4 * h..4 * h + 4].copy_from_slice(&b.to_array());
    }
    out
}

/// `v[0] s.x + v[1] s.y + v[2] s.z`, in that order: the corners' values blended.
#[inline(always)]
fn blend4(v: [Vec4; 3], s: Vec3) -> Vec4 {
    v[0] * s.x + v[1] * s.y + v[2] * s.z
}

/// A triangle's attribute planes per lane (see [`Planes`]). Each lane may hold a different
/// triangle.
struct LanePlanes<R, const K: usize> {
    c0: [R; K],
    cdx: [R; K],
    cdy: [R; K],
    den: [R; 3],
}

impl<R: Real, const K: usize> LanePlanes<R, K> {
    /// The numerators at offsets `dx, dy` from the bounding box's corner, and one over the
    /// denominator (1 with screen-space interpolation), one pixel per lane: the same
    /// operations for one lane or many.
    #[inline(always)]
    fn at(&self, dx: R, dy: R, perspective: bool) -> ([R; K], R) {
        let mut num = [R::splat(0.0); K];
        for (k, out) in num.iter_mut().enumerate() {
            *out = self.c0[k] + self.cdx[k] * dx + self.cdy[k] * dy;
        }
        let inv = if perspective {
            R::splat(1.0) / (self.den[0] + self.den[1] * dx + self.den[2] * dy)
        } else {
            R::splat(1.0)
        };
        (num, inv)
    }
}

impl<R: Real> LanePlanes<R, 6> {
    /// Phong: the eye-space position and unit shading normal. The normal's numerator is
    /// normalised as it is: the denominator, positive, only scales it. (The numerator shrinks
    /// as `1 / w`, but its squares stay normal numbers for `w` below about `1e19`, where the
    /// equation's own `|p|^2` would overflow first.)
    #[inline(always)]
    fn position_normal(&self, dx: R, dy: R, perspective: bool) -> (V3<R>, V3<R>) {
        let ([px, py, pz, nx, ny, nz], inv) = self.at(dx, dy, perspective);
        let p = V3 {
            x: px,
            y: py,
            z: pz,
        };
        let n = V3 {
            x: nx,
            y: ny,
            z: nz,
        };
        (p * inv, n.normalize_or_zero())
    }
}

impl<R: Real> LanePlanes<R, 3> {
    /// Gouraud: the unclamped colour.
    #[inline(always)]
    fn color(&self, dx: R, dy: R, perspective: bool) -> V3<R> {
        let ([x, y, z], inv) = self.at(dx, dy, perspective);
        V3 { x, y, z } * inv
    }
}

/// Eye-space positions and shading normals (not yet renormalised, already flipped for
/// two-sided back faces) of a set-up triangle as attribute planes: computed once per triangle
/// and reused for each of its pixels.
#[derive(Clone, Copy)]
pub(crate) struct TriGeometry {
    planes: Planes<6>,
}

impl TriGeometry {
    #[inline(always)]
    pub(crate) fn new(inputs: &ShadeInputs, chunk: &Chunk, tri: &TriSetup) -> Self {
        let ctx = inputs.ctx;
        let corners = Corners::of(chunk, tri);
        let v = inputs.vertices;
        let mut n = if ctx.settings.shading == Shading::Flat {
            // The face normal of the original corners, as flat shading's colour has it.
            let p = tri.corners.map(|i| v.eye_position[i as usize].into());
            let object = inputs.triangles.objects[tri.object as usize];
            let sign = if object.mirrored { -1.0 } else { 1.0 };
            [super::batch::centroid_and_normal(&p, sign).1.into(); 3]
        } else {
            corners.values(&v.eye_normal)
        };
        if tri.back_facing() && ctx.settings.two_sided {
            n = n.map(|n| -n);
        }
        let p = corners.values(&v.eye_position);
        let values = std::array::from_fn(|i| [p[i].x, p[i].y, p[i].z, n[i].x, n[i].y, n[i].z]);
        TriGeometry {
            planes: Planes::new(tri, ctx.settings.interpolation, values),
        }
    }

    /// The eye-space position and unit shading normal at pixel `(x, y)`.
    #[inline]
    pub(crate) fn at(&self, x: i32, y: i32) -> (Vec3, Vec3) {
        let (dx, dy) = self.planes.offsets(x, y);
        let (p, n) = self
            .planes
            .splat::<f32>()
            .position_normal(dx, dy, self.planes.perspective);
        (p.into(), n.into())
    }
}

/// A set-up triangle's screen-space weights per lane (see [`WeightPlanes`]): the weights at
/// its bounding box's corner, their steps in x and y, and `1 / w` at its corners.
struct LaneWeights<R> {
    l0: V3<R>,
    ldx: V3<R>,
    ldy: V3<R>,
    inv_w: V3<R>,
}

impl<R: Real> LaneWeights<R> {
    /// The weights of the triangle's vertices at offsets `dx, dy` from the bounding box's
    /// corner, normalised: `b_i` of the module's introduction.
    #[inline(always)]
    fn at(&self, dx: R, dy: R, perspective: bool) -> V3<R> {
        let l = self.l0 + self.ldx * dx + self.ldy * dy;
        if perspective {
            let q = l * self.inv_w;
            q * (R::splat(1.0) / (q.x + q.y + q.z))
        } else {
            l
        }
    }
}

impl WeightPlanes {
    /// Pixel `(x, y)`'s offsets from the planes' origin.
    #[inline(always)]
    fn offsets(&self, x: i32, y: i32) -> (f32, f32) {
        ((x - self.origin[0]) as f32, (y - self.origin[1]) as f32)
    }

    /// The planes in every lane.
    #[inline(always)]
    fn splat<R: Real>(&self) -> LaneWeights<R> {
        LaneWeights {
            l0: V3::splat(self.l0),
            ldx: V3::splat(self.ldx),
            ldy: V3::splat(self.ldy),
            inv_w: V3::splat(self.inv_w),
        }
    }
}

/// Gouraud: the unclamped vertex colours of a set-up triangle as attribute planes, for the
/// colour-only path: [`Planes`] of red, green and blue with the denominator's plane in the
/// fourth lane of each `Vec4`, so that a pixel's numerators and denominator are one register.
#[derive(Clone, Copy)]
struct TriColors {
    origin: [i32; 2],
    /// Red, green, blue and the denominator at the origin, and their steps in x and y.
    c0: Vec4,
    cdx: Vec4,
    cdy: Vec4,
    perspective: bool,
}

impl TriColors {
    #[inline(always)]
    fn new(inputs: &ShadeInputs, chunk: &Chunk, tri: &TriSetup) -> Self {
        let c = Corners::of(chunk, tri).values(gouraud_colors(inputs, tri));
        let w = WeightPlanes::new(tri, inputs.ctx.settings.interpolation);
        // As `Planes::new` blends them: the colours, and a 1 for the denominator.
        let v = c.map(|c| c.extend(1.0));
        let [s0, sdx, sdy] = w.over_w();
        TriColors {
            origin: w.origin,
            c0: blend4(v, s0),
            cdx: blend4(v, sdx),
            cdy: blend4(v, sdy),
            perspective: w.perspective,
        }
    }

    /// Planes that no triangle has, for the cache's empty slots.
    const UNUSED: Self = TriColors {
        origin: [0, 0],
        c0: Vec4::W,
        cdx: Vec4::ZERO,
        cdy: Vec4::ZERO,
        perspective: false,
    };

    /// Pixel `(x, y)`'s offsets from the planes' origin.
    #[inline(always)]
    fn offsets(&self, x: i32, y: i32) -> (f32, f32) {
        ((x - self.origin[0]) as f32, (y - self.origin[1]) as f32)
    }

    /// The numerators of red, green and blue and the denominator at offsets `dx, dy`: per lane
    /// the operations of [`LanePlanes::at`].
    #[inline(always)]
    fn numerators(&self, dx: f32, dy: f32) -> Vec4 {
        self.c0 + self.cdx * dx + self.cdy * dy
    }

    /// The planes in every lane, for runs of pixels `N` at a time.
    #[inline(always)]
    fn splat<R: Real>(&self) -> LanePlanes<R, 3> {
        let rgb = |v: Vec4| [R::splat(v.x), R::splat(v.y), R::splat(v.z)];
        LanePlanes {
            c0: rgb(self.c0),
            cdx: rgb(self.cdx),
            cdy: rgb(self.cdy),
            den: [self.c0.w, self.cdx.w, self.cdy.w].map(R::splat),
        }
    }

    /// The unclamped colour at pixel `(x, y)`: [`LanePlanes::color`] in the lanes of one
    /// `Vec4`, the same operations per lane, so the pixel-at-a-time and many-lane paths give
    /// the same bits.
    #[inline]
    fn at(&self, x: i32, y: i32) -> Vec3 {
        let (dx, dy) = self.offsets(x, y);
        let n = self.numerators(dx, dy);
        let inv = if self.perspective { 1.0 / n.w } else { 1.0 };
        n.truncate() * inv
    }
}

/// Gouraud: the vertex colours lit for the side of the surface `tri` shows.
#[inline]
fn gouraud_colors<'a>(inputs: &ShadeInputs<'a>, tri: &TriSetup) -> &'a [Vec3] {
    if tri.back_facing() && inputs.ctx.settings.two_sided {
        &inputs.vertices.color_back
    } else {
        &inputs.vertices.color_front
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
            illuminate(
                p,
                n,
                &ctx.materials[material_of(inputs, tri) as usize],
                ctx.ambient,
                &ctx.lights,
                &ctx.model,
            )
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
            illuminate_sample(
                p,
                n,
                &ctx.materials[material_of(inputs, tri) as usize],
                ctx.ambient,
                &ctx.lights,
                &ctx.model,
                ctx.chosen_light,
            )
        }
    }
}

/// Shades every pixel of a rasterized tile and writes it to the frame.
pub(crate) fn shade_tile(
    inputs: &ShadeInputs,
    rect: Rect,
    buf: &mut TileBuffers,
    target: &FrameTarget,
    outputs: Outputs,
) {
    if outputs.wants_only_color() && !inputs.ctx.terms {
        shade_tile_color(inputs, rect, buf, target);
        return;
    }
    let encoding = inputs.ctx.settings.encoding;
    let background = inputs.ctx.settings.background;
    let background_bytes = super::output::encode(background, encoding);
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
                px.bytes = super::output::encode(px.linear, encoding);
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

/// The common case: only the encoded colour is wanted. The same shading as [`shade_tile`],
/// written straight into the frame's rows; background pixels are a copy, flat-shaded pixels
/// the triangle's colour encoded once.
fn shade_tile_color(inputs: &ShadeInputs, rect: Rect, buf: &mut TileBuffers, target: &FrameTarget) {
    if inputs.ctx.simd != SimdLevel::Scalar {
        match inputs.ctx.settings.shading {
            Shading::Phong => return shade_tile_lanes(inputs, rect, buf, target),
            Shading::Gouraud => return shade_tile_gouraud_lanes(inputs, rect, buf, target),
            Shading::Flat => {}
        }
    }
    let encoding = inputs.ctx.settings.encoding;
    let flat = inputs.ctx.settings.shading == Shading::Flat;
    // Phong without many-wide shading: the per-pixel reference.
    if !flat && inputs.ctx.settings.shading == Shading::Phong {
        return shade_tile_reference(inputs, rect, buf, target);
    }
    let background = super::output::encode(inputs.ctx.settings.background, encoding);
    let width = (rect[2] - rect[0] + 1) as usize;
    // The last triangle seen and its encoded flat colour or its Gouraud colours: neighbours,
    // and a triangle's rows, mostly share triangles.
    let mut last: (u32, [u8; 3]) = (NO_TRIANGLE, background);
    let mut gouraud: Option<(u32, TriColors)> = None;
    for y in rect[1]..=rect[3] {
        let start = ((y - rect[1]) as u32 * TILE) as usize;
        let ids = &buf.id[start..start + width];
        // Safety: tiles are disjoint, so this tile's rows are written by this thread alone,
        // and `rect` lies inside the image.
        let row = unsafe { target.color_row(y as usize, rect[0] as usize, width) };
        let mut k = 0;
        while k < width {
            let id = ids[k];
            if id == NO_TRIANGLE || flat {
                // A run of pixels won by one triangle (flat: one colour) or by none.
                let run = run_length(&ids[k..], id);
                let out = &mut row[3 * k..3 * (k + run)];
                if id == NO_TRIANGLE {
                    super::output::fill_rgb(out, background);
                } else {
                    if id != last.0 {
                        let chunk = &inputs.chunks[(id >> 16) as usize];
                        let color = chunk.flat_colors[(id & 0xffff) as usize];
                        last = (id, super::output::encode(color, encoding));
                    }
                    super::output::fill_rgb(out, last.1);
                }
                k += run;
                continue;
            }
            // Gouraud, a pixel at a time.
            let colors = match gouraud {
                Some(c) if c.0 == id => c.1,
                _ => {
                    let (chunk, tri) = inputs.lookup(id);
                    gouraud.insert((id, TriColors::new(inputs, chunk, tri))).1
                }
            };
            let x = rect[0] + k as i32;
            row[3 * k..3 * k + 3]
                .copy_from_slice(&super::output::encode(colors.at(x, y), encoding));
            k += 1;
        }
    }
}

/// The runs of pixels that one triangle won (or none: `id = NO_TRIANGLE`) in a tile, row by
/// row, left to right, as `(id, place, x, y, run)`: `place` is the run's first pixel in the
/// tile (`y * TILE + x` from the tile's corner), `(x, y)` that pixel in the image. An
/// iterator rather than a function taking a closure: a loop body in a closure would be
/// compiled without the caller's `#[target_feature]`s.
struct Runs<'a> {
    rect: Rect,
    ids: &'a [u32],
    width: usize,
    y: i32,
    /// The current row's run starts not yet returned, one bit per pixel.
    starts: u64,
    /// Where the current row starts in `ids`.
    row: usize,
}

impl<'a> Runs<'a> {
    #[inline(always)]
    fn new(rect: Rect, ids: &'a [u32]) -> Self {
        let width = (rect[2] - rect[0] + 1) as usize;
        debug_assert!(width <= TILE as usize);
        let mut runs = Runs {
            rect,
            ids,
            width,
            y: rect[1],
            starts: 0,
            row: 0,
        };
        runs.starts = runs.row_starts();
        runs
    }

    /// The run starts of row `self.y`: pixel 0 and every pixel whose id differs from its left
    /// neighbour's, within the row's width. Found for the whole row at once, so that finding
    /// each run is a count of trailing zeros rather than a scan that mispredicts its end.
    #[inline(always)]
    fn row_starts(&mut self) -> u64 {
        const T: usize = TILE as usize;
        self.row = (self.y - self.rect[1]) as usize * T;
        let row: &[u32; T] = self.ids[self.row..self.row + T].try_into().expect("a row");
        let mut differs = 1u64;
        for k in 1..T {
            differs |= u64::from(row[k] != row[k - 1]) << k;
        }
        let inside = if self.width == T {
            u64::MAX
        } else {
            (1u64 << self.width) - 1
        };
        differs & inside
    }
}

impl Iterator for Runs<'_> {
    type Item = (u32, usize, i32, i32, usize);

    #[inline(always)]
    fn next(&mut self) -> Option<Self::Item> {
        if self.starts == 0 {
            self.y += 1;
            if self.y > self.rect[3] {
                return None;
            }
            self.starts = self.row_starts();
        }
        let k = self.starts.trailing_zeros() as usize;
        self.starts &= self.starts - 1;
        let end = if self.starts == 0 {
            self.width
        } else {
            self.starts.trailing_zeros() as usize
        };
        let at = self.row + k;
        Some((self.ids[at], at, self.rect[0] + k as i32, self.y, end - k))
    }
}

/// The entry of direct-mapped `cache` for triangle `id`, made with `make` if the slot holds
/// another triangle.
#[inline(always)]
fn cached<T>(cache: &mut [(u32, T)], id: u32, make: impl FnOnce() -> T) -> &T {
    let slot = &mut cache[id as usize % CACHE];
    if slot.0 != id {
        *slot = (id, make());
    }
    &slot.1
}

/// Runs at the start of a tile that [`cache_pays`] looks at.
const CACHE_SAMPLE: usize = 128;

/// Whether the triangle cache of [`gouraud_pass`] and [`geometry_pass`] pays in this tile: a
/// triangle's pixels lie on several rows, with other triangles' in between, and a
/// direct-mapped cache by id keeps its constants for its next row. Where most triangles
/// cover a pixel or two of one row it rarely holds the one asked for (13% of the runs on the
/// 1M bunny, against 34% on the regular 1M sphere and 75% at 100k), and filling it costs more
/// than making the constants again: the pass then goes without it, the constants staying in
/// registers (bunny Gouraud -3%, Phong -2.5% at 1 thread). It is kept in a tile that is not
/// `dense` ([`dense`]: more than four of its pixels per triangle binned to it, as on the 1k to
/// 100k spheres: without it there the 10k sphere was 14-23% slower) without looking further, and
/// elsewhere if at least a quarter of the tile's first [`CACHE_SAMPLE`] runs would have found
/// their triangle (a second walk over those runs, which cost the 1k sphere 15% when every
/// tile took it). The values are the same either way.
#[inline(always)]
fn cache_pays(rect: Rect, ids: &[u32], dense: bool) -> bool {
    if !dense {
        return true;
    }
    let mut tags = [NO_TRIANGLE; CACHE];
    let (mut runs, mut hits) = (0, 0);
    for (id, ..) in Runs::new(rect, ids).take(CACHE_SAMPLE) {
        if id != NO_TRIANGLE {
            let tag = &mut tags[id as usize % CACHE];
            hits += u32::from(*tag == id);
            *tag = id;
            runs += 1;
        }
    }
    4 * hits >= runs
}

/// Whether the tile holds fewer than four of its pixels per triangle binned to it: mostly
/// triangles of a pixel or two.
#[inline(always)]
fn dense(rect: Rect, binned: usize) -> bool {
    let pixels = (rect[2] - rect[0] + 1) as usize * (rect[3] - rect[1] + 1) as usize;
    4 * binned > pixels
}

/// The background colour's bytes, packed as `r | g << 8 | b << 16`.
fn packed_background(ctx: &FrameContext) -> u32 {
    let [r, g, b] = super::output::encode(ctx.settings.background, ctx.settings.encoding);
    u32::from_le_bytes([r, g, b, 0])
}

/// How many entries from the start of `ids` equal `id`: eight at a time while they all do.
#[inline(always)]
fn run_length(ids: &[u32], id: u32) -> usize {
    let mut n = 0;
    for eight in ids.chunks_exact(8) {
        // `fold` rather than `all`, which stops early and so does not vectorise.
        if !eight.iter().fold(true, |same, &i| same & (i == id)) {
            break;
        }
        n += 8;
    }
    n + ids[n..].iter().take_while(|&&i| i == id).count()
}

/// Writes the background colour over the whole of `rect`.
pub(crate) fn fill_background(inputs: &ShadeInputs, rect: Rect, target: &FrameTarget) {
    let background =
        super::output::encode(inputs.ctx.settings.background, inputs.ctx.settings.encoding);
    let width = (rect[2] - rect[0] + 1) as usize;
    // One row built once and copied whole (a pixel's three bytes at a time is much slower).
    let mut pattern = [0u8; 3 * TILE as usize];
    super::output::fill_rgb(&mut pattern, background);
    for y in rect[1]..=rect[3] {
        // Safety: tiles are disjoint, so this tile's rows are written by this thread alone,
        // and `rect` lies inside the image.
        let row = unsafe { target.color_row(y as usize, rect[0] as usize, width) };
        row.copy_from_slice(&pattern[..3 * width]);
    }
}

/// Phong shading one pixel at a time with [`shade_pixel`]: the reference for the many-wide path.
fn shade_tile_reference(inputs: &ShadeInputs, rect: Rect, buf: &TileBuffers, target: &FrameTarget) {
    let encoding = inputs.ctx.settings.encoding;
    let background = super::output::encode(inputs.ctx.settings.background, encoding);
    let width = (rect[2] - rect[0] + 1) as usize;
    for y in rect[1]..=rect[3] {
        let start = ((y - rect[1]) as u32 * TILE) as usize;
        // Safety: tiles are disjoint, so this tile's rows are written by this thread alone,
        // and `rect` lies inside the image.
        let row = unsafe { target.color_row(y as usize, rect[0] as usize, width) };
        for (k, out) in row.chunks_exact_mut(3).enumerate() {
            let id = buf.id[start + k];
            let bytes = if id == NO_TRIANGLE {
                background
            } else {
                super::output::encode(shade_pixel(inputs, id, rect[0] + k as i32, y), encoding)
            };
            out.copy_from_slice(&bytes);
        }
    }
}

/// Phong shading many pixels at a time: pass 1 interpolates every visible pixel's eye-space
/// position and normal into the tile's G-buffer (structure of arrays), pass 2 evaluates the
/// equation on groups of 8 or 16 with [`illuminate_lanes`] and writes each pixel's bytes, pass 3
/// writes the rows. The result is bit-identical to the per-pixel path: pass 1 is the same
/// [`LanePlanes::position_normal`] as [`geometry`], pass 2 the same equation with the same operations per lane.
fn shade_tile_lanes(inputs: &ShadeInputs, rect: Rect, buf: &mut TileBuffers, target: &FrameTarget) {
    let ctx = inputs.ctx;
    let gb = &mut buf.gbuffer;
    // Pass 1: geometry of the visible pixels.
    let count = geometry_dispatch(ctx.simd, inputs, rect, &buf.id, buf.binned, gb);
    // Pad the last group with copies of the last pixel.
    if count > 0 {
        for i in count..count.next_multiple_of(GROUP) {
            gb.copy_entry(count - 1, i);
        }
    }
    // Pass 2: the equation, many pixels at a time, into the tile's bytes.
    light_groups_dispatch(ctx.simd, gb, count, ctx);
    // Pass 3: the tile's bytes (background from pass 1, shaded pixels from pass 2) into the
    // frame's rows.
    write_rows(rect, &gb.rgb, target);
}

/// Writes a tile's packed colours, `y * TILE + x`, into the frame's rows.
fn write_rows(rect: Rect, rgb: &[u32], target: &FrameTarget) {
    let width = (rect[2] - rect[0] + 1) as usize;
    for y in rect[1]..=rect[3] {
        let start = ((y - rect[1]) as u32 * TILE) as usize;
        // Safety: tiles are disjoint, so this tile's rows are written by this thread alone,
        // and `rect` lies inside the image.
        let row = unsafe { target.color_row(y as usize, rect[0] as usize, width) };
        super::output::unpack_rgb(row, &rgb[start..start + width]);
    }
}

/// Gouraud shading many pixels at a time: pass 1 interpolates every visible pixel's vertex
/// colours and encodes them into the tile's bytes, pass 2 writes the rows. Bit-identical to
/// the pixel-at-a-time path: [`TriColors::at`] is [`LanePlanes::color`] with one lane.
fn shade_tile_gouraud_lanes(
    inputs: &ShadeInputs,
    rect: Rect,
    buf: &mut TileBuffers,
    target: &FrameTarget,
) {
    let gb = &mut buf.gbuffer;
    match inputs.ctx.simd {
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx512 => {
            // Safety: a renderer only selects a level its CPU supports (`SimdLevel::is_supported`).
            unsafe { gouraud_pass_avx512(inputs, rect, &buf.id, buf.binned, gb) }
        }
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx2 => {
            // Safety: as above.
            unsafe { gouraud_pass_avx2(inputs, rect, &buf.id, buf.binned, gb) }
        }
        _ => gouraud_pass::<Lanes<8>, 8>(inputs, rect, &buf.id, buf.binned, gb),
    }
    write_rows(rect, &gb.rgb, target);
}

simd_fns! {
    fn (gouraud_pass_avx2, gouraud_pass_avx512)(
        inputs: &ShadeInputs,
        rect: Rect,
        ids: &[u32],
        binned: usize,
        gb: &mut GBuffer,
    ) {
        avx2: gouraud_pass::<Avx2x16, 16>(inputs, rect, ids, binned, gb),
        avx512: gouraud_pass::<Lanes<16>, 16>(inputs, rect, ids, binned, gb),
    }
}

/// Pass 1 of [`shade_tile_gouraud_lanes`], organised like [`geometry_pass`]: runs of at least
/// [`DIRECT_RUN`] pixels of one triangle go `N` at a time with its constants in every lane,
/// written straight to their places (a group may write up to `N - 1` entries past its run,
/// which later pixels overwrite); shorter runs wait in the stage.
#[inline(always)]
fn gouraud_pass<W: Wide<N>, const N: usize>(
    inputs: &ShadeInputs,
    rect: Rect,
    ids: &[u32],
    binned: usize,
    gb: &mut GBuffer,
) {
    // In a dense tile, runs of up to 7 pixels are staged; elsewhere only single pixels
    // ([`WIDE_GOURAUD_RUN`]).
    let dense = dense(rect, binned);
    let wide = if dense { WIDE_GOURAUD_RUN } else { DIRECT_RUN };
    if cache_pays(rect, ids, dense) {
        gouraud_runs::<W, N, true>(inputs, rect, ids, wide, gb)
    } else {
        gouraud_runs::<W, N, false>(inputs, rect, ids, wide, gb)
    }
}

/// [`gouraud_pass`] with the triangle cache or without it (`CACHED`, [`cache_pays`]).
#[inline(always)]
fn gouraud_runs<W: Wide<N>, const N: usize, const CACHED: bool>(
    inputs: &ShadeInputs,
    rect: Rect,
    ids: &[u32],
    wide: usize,
    gb: &mut GBuffer,
) {
    const { assert!(N <= GROUP, "the tile's bytes are padded for GROUP lanes") };
    let ctx = inputs.ctx;
    let perspective = ctx.settings.interpolation == Interpolation::Perspective;
    let encoding = ctx.settings.encoding;
    // As in `geometry_pass`: a direct-mapped cache of triangles' constants, by id.
    let mut cache = std::mem::take(&mut gb.colors);
    if CACHED {
        cache.iter_mut().for_each(|c| c.0 = NO_TRIANGLE);
    }
    let lane_offsets = W::from_array(lane_numbers());
    let packed_background = packed_background(ctx);
    gb.stage.len = 0;
    for (id, at, x, y, run) in Runs::new(rect, ids) {
        if id == NO_TRIANGLE {
            gb.rgb[at..at + run].fill(packed_background);
            continue;
        }
        let make = || {
            let (chunk, tri) = inputs.lookup(id);
            TriColors::new(inputs, chunk, tri)
        };
        let made;
        let t = if CACHED {
            cached(&mut cache, id, make)
        } else {
            made = make();
            &made
        };
        let (dx0, dy) = t.offsets(x, y);
        if run >= wide {
            let lanes = t.splat::<W>();
            for group in (0..run).step_by(N) {
                let dx = W::splat(dx0 + group as f32) + lane_offsets;
                let c = lanes.color(dx, W::splat(dy), perspective);
                let place = at + group;
                gb.rgb[place..place + N].copy_from_slice(&encode_lanes(&c, encoding));
            }
        } else {
            for j in 0..run {
                let n = t.numerators(dx0 + j as f32, dy);
                gb.stage.push_numerators(n, (at + j) as u16);
                if gb.stage.len == STAGE {
                    flush_colors::<W, N>(gb, perspective, encoding);
                }
            }
        }
    }
    gb.colors = cache;
    flush_colors::<W, N>(gb, perspective, encoding);
}

/// Interpolates and encodes the staged Gouraud pixels into the tile's bytes.
#[inline(always)]
fn flush_colors<W: Wide<N>, const N: usize>(
    gb: &mut GBuffer,
    perspective: bool,
    encoding: crate::scene::Encoding,
) {
    let len = gb.stage.len;
    for base in (0..len).step_by(N) {
        let st = &*gb.stage.fields;
        // As `LanePlanes::color` finishes a colour.
        let [r, g, b, den] = [0, 1, 2, 3].map(|k| st.lanes::<W, N>(k, base));
        let inv = if perspective {
            W::splat(1.0) / den
        } else {
            W::splat(1.0)
        };
        let c = V3 { x: r, y: g, z: b } * inv;
        let packed = encode_lanes(&c, encoding);
        let pixels = &gb.stage.pixel[base..(base + N).min(len)];
        for (&pixel, rgb) in pixels.iter().zip(packed) {
            gb.rgb[pixel as usize] = rgb;
        }
    }
    gb.stage.len = 0;
}

/// `N` unclamped colours encoded and packed as `r | g << 8 | b << 16`: [`super::output::encode`]
/// per lane, all lanes at once for linear bytes.
#[inline(always)]
fn encode_lanes<W: Wide<N>, const N: usize>(
    c: &V3<W>,
    encoding: crate::scene::Encoding,
) -> [u32; N] {
    match encoding {
        // Linear bytes for all lanes at once: the same clamp and rounding as `encode`.
        crate::scene::Encoding::Linear => W::pack_linear(c.x, c.y, c.z),
        crate::scene::Encoding::Srgb => {
            let [r, g, b] = [c.x.to_array(), c.y.to_array(), c.z.to_array()];
            let mut packed = [0u32; N];
            for (lane, out) in packed.iter_mut().enumerate() {
                let c = Vec3::new(r[lane], g[lane], b[lane]);
                let [r, g, b] = super::output::encode(c, encoding);
                *out = u32::from_le_bytes([r, g, b, 0]);
            }
            packed
        }
    }
}

/// Runs [`geometry_pass`] compiled for `level`; returns the number of visible pixels.
fn geometry_dispatch(
    level: SimdLevel,
    inputs: &ShadeInputs,
    rect: Rect,
    ids: &[u32],
    binned: usize,
    gb: &mut GBuffer,
) -> usize {
    match level {
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx512 => {
            // Safety: a renderer only selects a level its CPU supports (`SimdLevel::is_supported`).
            unsafe { geometry_pass_avx512(inputs, rect, ids, binned, gb) }
        }
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx2 => {
            // Safety: as above.
            unsafe { geometry_pass_avx2(inputs, rect, ids, binned, gb) }
        }
        _ => geometry_pass::<Lanes<8>, Lanes<4>, 8, 4>(inputs, rect, ids, binned, gb),
    }
}

simd_fns! {
    fn (geometry_pass_avx2, geometry_pass_avx512)(
        inputs: &ShadeInputs,
        rect: Rect,
        ids: &[u32],
        binned: usize,
        gb: &mut GBuffer,
    ) -> usize {
        avx2: geometry_pass::<Avx2x16, Avx2x8, 16, 8>(inputs, rect, ids, binned, gb),
        avx512: geometry_pass::<Lanes<16>, Lanes<8>, 16, 8>(inputs, rect, ids, binned, gb),
    }
}

/// Runs of at least this many pixels of one triangle are interpolated `N` at a time with the
/// triangle's constants in every lane; shorter runs (the pixels of small triangles) wait in the
/// staging area with their triangle's constants copied per pixel, and go `N` at a time with a
/// different triangle in each lane. Two since the leftovers of Phong runs can go in
/// half-width groups (`geometry_pass`): against four, 1M Phong -2% (1T and 2T), 100k -4%, 10k
/// unchanged; Gouraud (`gouraud_pass`, whose runs all go in full groups: half-width ones
/// measured no gain there) -1.6% at 1M.
const DIRECT_RUN: usize = 2;

/// In a tile of triangles of a pixel or two ([`dense`]), Gouraud runs of at least this many
/// pixels go `N` at a time with the triangle's planes in every lane ([`gouraud_pass`]);
/// shorter ones are staged a pixel at a time, each its numerators and denominator (one
/// register's operations): against [`DIRECT_RUN`], the 1M bunny and sphere -1.5% and -4.5%
/// at 1 thread; in other tiles, where it cost the 1k to 100k spheres 3-4%, [`DIRECT_RUN`].
const WIDE_GOURAUD_RUN: usize = 8;

/// Pass 1 of [`shade_tile_lanes`]: every visible pixel's position, normal, material and place
/// in the tile into the G-buffer. A group writes up to `N - 1` lanes past its last pixel, which
/// later pixels overwrite (the G-buffer has room for them).
///
/// A run's whole groups of `N` are lit here; what is left of it goes to the G-buffer in one
/// group of `N`, or of `M = N / 2` lanes (`H`) if it fits: half of the runs' leftovers at
/// 10k-100k triangles are 8 pixels or fewer, and an `M`-lane group costs half as much (10k Phong
/// 1T -6%; a third width of 4 lanes for leftovers of 1-4 pixels measured no gain). Lanes are
/// independent, so the width changes no bits.
#[inline(always)]
fn geometry_pass<W: Wide<N>, H: Wide<M>, const N: usize, const M: usize>(
    inputs: &ShadeInputs,
    rect: Rect,
    ids: &[u32],
    binned: usize,
    gb: &mut GBuffer,
) -> usize {
    if cache_pays(rect, ids, dense(rect, binned)) {
        geometry_runs::<W, H, N, M, true>(inputs, rect, ids, gb)
    } else {
        geometry_runs::<W, H, N, M, false>(inputs, rect, ids, gb)
    }
}

/// [`geometry_pass`] with the triangle cache or without it (`CACHED`, [`cache_pays`]).
#[inline(always)]
fn geometry_runs<W: Wide<N>, H: Wide<M>, const N: usize, const M: usize, const CACHED: bool>(
    inputs: &ShadeInputs,
    rect: Rect,
    ids: &[u32],
    gb: &mut GBuffer,
) -> usize {
    let perspective = inputs.ctx.settings.interpolation == Interpolation::Perspective;
    let mut count = 0;
    // A direct-mapped cache of triangles' constants by id ([`cache_pays`]), taken out of the
    // G-buffer (no allocation) so that an entry can be borrowed while the G-buffer is written.
    let mut cache = std::mem::take(&mut gb.cache);
    if CACHED {
        cache.iter_mut().for_each(|c| c.0 = NO_TRIANGLE);
    }
    let lane_offsets = W::from_array(lane_numbers());
    let packed_background = packed_background(inputs.ctx);
    gb.stage.len = 0;
    for (id, at, x, y, run) in Runs::new(rect, ids) {
        if id == NO_TRIANGLE {
            // Background runs go straight into the tile's bytes.
            gb.rgb[at..at + run].fill(packed_background);
            continue;
        }
        let make = || {
            let (chunk, tri) = inputs.lookup(id);
            (
                TriGeometry::new(inputs, chunk, tri),
                material_of(inputs, tri),
            )
        };
        let made;
        let &(ref g, material) = if CACHED {
            cached(&mut cache, id, make)
        } else {
            made = make();
            &made
        };
        let (dx0, dy) = g.planes.offsets(x, y);
        if run >= DIRECT_RUN {
            // Whole groups of `N`, then the rest in one group of `N`, or of `M` if it fits.
            let whole = run - run % N;
            let rest = run - whole;
            if whole > 0 || rest > M {
                let t = g.planes.splat::<W>();
                for group in (0..whole).step_by(N) {
                    let dx = W::splat(dx0 + group as f32) + lane_offsets;
                    let (p, n) = t.position_normal(dx, W::splat(dy), perspective);
                    // A whole group of one triangle: lit here, without the trip through the
                    // G-buffer (the same operations per lane as `light_groups`).
                    let m = material_splat::<W>(&inputs.ctx.materials[material as usize]);
                    let packed = light_packed::<W, N>(inputs.ctx, p, n, &m);
                    gb.rgb[at + group..at + group + N].copy_from_slice(&packed);
                }
                if rest > M {
                    let run = (at + whole, rest, material);
                    count = put_run(gb, count, &t, dx0 + whole as f32, dy, run, perspective);
                }
            }
            if rest > 0 && rest <= M {
                let t = g.planes.splat::<H>();
                let run = (at + whole, rest, material);
                count = put_run(gb, count, &t, dx0 + whole as f32, dy, run, perspective);
            }
        } else {
            for j in 0..run {
                gb.stage
                    .push(&g.planes, dx0 + j as f32, dy, material, (at + j) as u16);
                if gb.stage.len == STAGE {
                    count = flush_stage::<W, N>(gb, count, perspective);
                }
            }
        }
    }
    gb.cache = cache;
    flush_stage::<W, N>(gb, count, perspective)
}

/// Interpolates a run of `len <= N` pixels of one triangle, `(at, len, material)` with `at` its
/// first pixel's place in the tile, into the G-buffer from entry `count` on; `(dx, dy)` is the
/// first pixel's offset from the planes' origin. Returns the new count.
#[inline(always)]
fn put_run<W: Wide<N>, const N: usize>(
    gb: &mut GBuffer,
    count: usize,
    t: &LanePlanes<W, 6>,
    dx: f32,
    dy: f32,
    (at, len, material): (usize, usize, u32),
    perspective: bool,
) -> usize {
    debug_assert!(len <= N);
    let mut pixels = [0u16; N];
    for (lane, pixel) in pixels.iter_mut().enumerate() {
        *pixel = (at + lane) as u16;
    }
    let dx = W::splat(dx) + W::from_array(lane_numbers());
    let (p, n) = t.position_normal(dx, W::splat(dy), perspective);
    gb.put_lanes(count, &p, &n, &[material; N], &pixels);
    count + len
}

/// Interpolates the staged pixels into the G-buffer from entry `count` on; returns the new
/// count.
#[inline(always)]
fn flush_stage<W: Wide<N>, const N: usize>(
    gb: &mut GBuffer,
    mut count: usize,
    perspective: bool,
) -> usize {
    let len = gb.stage.len;
    for base in (0..len).step_by(N) {
        let st = &*gb.stage.fields;
        let (t, dx, dy) = st.planes::<W, N, 6>(base);
        let (p, n) = t.position_normal(dx, dy, perspective);
        let pixels: [u16; N] = gb.stage.pixel[base..base + N].try_into().expect("N lanes");
        let materials: [u32; N] = gb.stage.material[base..base + N]
            .try_into()
            .expect("N lanes");
        gb.put_lanes(count, &p, &n, &materials, &pixels);
        count += (len - base).min(N);
    }
    gb.stage.len = 0;
    count
}

/// Runs [`light_groups`] compiled for `level`: sixteen lanes with AVX-512, eight otherwise.
fn light_groups_dispatch(level: SimdLevel, gb: &mut GBuffer, count: usize, ctx: &FrameContext) {
    match level {
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx512 => {
            // Safety: a renderer only selects a level its CPU supports (`SimdLevel::is_supported`).
            unsafe { light_groups_avx512(gb, count, ctx) }
        }
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx2 => {
            // Safety: as above.
            unsafe { light_groups_avx2(gb, count, ctx) }
        }
        _ => light_groups::<Lanes<8>, 8>(gb, count, ctx),
    }
}

simd_fns! {
    fn (light_groups_avx2, light_groups_avx512)(
        gb: &mut GBuffer,
        count: usize,
        ctx: &FrameContext,
    ) {
        avx2: light_groups::<Avx2x16, 16>(gb, count, ctx),
        avx512: light_groups::<Lanes<16>, 16>(gb, count, ctx),
    }
}

/// Pass 2 of [`shade_tile_lanes`], `N` pixels at a time; inlined into each SIMD level's
/// function. The G-buffer is padded to a multiple of [`GROUP`] pixels.
#[inline(always)]
fn light_groups<W: Wide<N>, const N: usize>(gb: &mut GBuffer, count: usize, ctx: &FrameContext) {
    // The entries as groups of `N`, checked once here rather than at every group.
    let padded = count.next_multiple_of(N);
    let (px, py, pz) = (
        groups::<N>(&gb.px, padded),
        groups::<N>(&gb.py, padded),
        groups::<N>(&gb.pz, padded),
    );
    let (nx, ny, nz) = (
        groups::<N>(&gb.nx, padded),
        groups::<N>(&gb.ny, padded),
        groups::<N>(&gb.nz, padded),
    );
    let materials = gb.material[..padded].as_chunks::<N>().0;
    let pixels = gb.pixel[..padded].as_chunks::<N>().0;
    let rgb: &mut [u32; (TILE * TILE) as usize] = (&mut gb.rgb[..(TILE * TILE) as usize])
        .try_into()
        .expect("a tile");
    for g in 0..px.len() {
        let p = V3 {
            x: W::from_array(px[g]),
            y: W::from_array(py[g]),
            z: W::from_array(pz[g]),
        };
        let n = V3 {
            x: W::from_array(nx[g]),
            y: W::from_array(ny[g]),
            z: W::from_array(nz[g]),
        };
        let mats = &materials[g];
        let m = if mats.iter().fold(true, |same, &m| same & (m == mats[0])) {
            material_splat::<W>(&ctx.materials[mats[0] as usize])
        } else {
            material_gather::<W, N>(ctx, mats)
        };
        for (&pixel, packed) in pixels[g].iter().zip(light_packed::<W, N>(ctx, p, n, &m)) {
            // A place in the tile, below TILE * TILE: the mask only tells the compiler so.
            debug_assert!(u32::from(pixel) < TILE * TILE);
            rgb[pixel as usize & (TILE * TILE - 1) as usize] = packed;
        }
    }
}

/// The equation at `N` points, encoded and packed as [`encode_lanes`] packs them.
#[inline(always)]
fn light_packed<W: Wide<N>, const N: usize>(
    ctx: &FrameContext,
    p: V3<W>,
    n: V3<W>,
    m: &crate::lighting::LaneMaterial<W>,
) -> [u32; N] {
    let c = illuminate_lanes(p, n, m, ctx.ambient, &ctx.lights, &ctx.model, |_, _, _| {}).total();
    encode_lanes(&c, ctx.settings.encoding)
}

/// `[0, 1, .., N - 1]`, the lanes' offsets along a row.
#[inline(always)]
fn lane_numbers<const N: usize>() -> [f32; N] {
    let mut a = [0.0; N];
    for (i, a) in a.iter_mut().enumerate() {
        *a = i as f32;
    }
    a
}

/// The first `len` entries of `a` (a multiple of `N`) as groups of `N`.
#[inline(always)]
fn groups<const N: usize>(a: &[f32], len: usize) -> &[[f32; N]] {
    a[..len].as_chunks::<N>().0
}

/// The widest group [`light_groups`] and [`gouraud_pass`] take.
const GROUP: usize = 16;
// `light_groups` masks places in the tile with `TILE * TILE - 1`.
const _: () = assert!((TILE * TILE).is_power_of_two());

/// Pixels the staging area of [`geometry_pass`] and [`gouraud_pass`] holds; a multiple of
/// [`GROUP`].
const STAGE: usize = 64;

/// Short runs' pixels, one lane each: for Phong with their triangles' attribute planes
/// ([`Stage::push`], the fields that [`Field`] lays out, read by [`flush_stage`]); for Gouraud
/// with their colours' numerators and denominator in fields 0 to 3 ([`Stage::push_numerators`],
/// read by [`flush_colors`]).
struct Stage {
    fields: Box<StageFields>,
    pixel: [u16; STAGE],
    material: [u32; STAGE],
    len: usize,
}

impl Stage {
    fn new() -> Self {
        Stage {
            fields: Box::new(StageFields([[1.0; STAGE]; STAGE_FIELDS])),
            pixel: [0; STAGE],
            material: [0; STAGE],
            len: 0,
        }
    }

    /// Phong: appends a pixel at `dx, dy` from the planes' origin, with its triangle's planes
    /// and material.
    #[inline(always)]
    fn push<const K: usize>(
        &mut self,
        planes: &Planes<K>,
        dx: f32,
        dy: f32,
        material: u32,
        pixel: u16,
    ) {
        let i = self.len;
        let f = &mut self.fields.0;
        for k in 0..K {
            f[Field::C0(k).at::<K>()][i] = planes.c0[k];
            f[Field::Cdx(k).at::<K>()][i] = planes.cdx[k];
            f[Field::Cdy(k).at::<K>()][i] = planes.cdy[k];
        }
        for (k, &d) in planes.den.iter().enumerate() {
            f[Field::Den(k).at::<K>()][i] = d;
        }
        f[Field::Dx.at::<K>()][i] = dx;
        f[Field::Dy.at::<K>()][i] = dy;
        self.pixel[i] = pixel;
        self.material[i] = material;
        self.len = i + 1;
    }

    /// Gouraud: appends a pixel with its colour's numerators and denominator, in fields 0 to 3.
    #[inline(always)]
    fn push_numerators(&mut self, n: Vec4, pixel: u16) {
        let i = self.len;
        let f = &mut self.fields.0;
        let [r, g, b, den] = n.to_array();
        (f[0][i], f[1][i], f[2][i], f[3][i]) = (r, g, b, den);
        self.pixel[i] = pixel;
        self.len = i + 1;
    }
}

/// The fields of the most attributes a stage holds: Phong's six.
const STAGE_FIELDS: usize = Field::Dy.at::<6>() + 1;

/// A staged pixel's values, each in its own field of [`StageFields`]: for `K` attributes,
/// [`Field::at`] is the one statement of the layout, which [`Stage::push`] writes and
/// [`StageFields::planes`] reads.
#[derive(Clone, Copy)]
enum Field {
    /// Attribute `k`'s numerator at the planes' origin.
    C0(usize),
    /// Its step in x.
    Cdx(usize),
    /// Its step in y.
    Cdy(usize),
    /// The denominator's plane: `d0, ddx, ddy`.
    Den(usize),
    /// The pixel's offsets from the planes' origin.
    Dx,
    Dy,
}

impl Field {
    /// The field's index with `K` attributes.
    #[inline(always)]
    const fn at<const K: usize>(self) -> usize {
        match self {
            Field::C0(k) => k,
            Field::Cdx(k) => K + k,
            Field::Cdy(k) => 2 * K + k,
            Field::Den(k) => 3 * K + k,
            Field::Dx => 3 * K + 3,
            Field::Dy => 3 * K + 4,
        }
    }
}

/// The stage's fields of [`STAGE`] pixels each.
struct StageFields([[f32; STAGE]; STAGE_FIELDS]);

impl StageFields {
    /// The planes of `K` attributes and `dx, dy` of pixels `at..at + N`, as [`Stage::push`]
    /// stored them.
    #[inline(always)]
    fn planes<W: Wide<N>, const N: usize, const K: usize>(
        &self,
        at: usize,
    ) -> (LanePlanes<W, K>, W, W) {
        let mut t = LanePlanes {
            c0: [W::splat(0.0); K],
            cdx: [W::splat(0.0); K],
            cdy: [W::splat(0.0); K],
            den: [W::splat(0.0); 3],
        };
        for k in 0..K {
            t.c0[k] = self.lanes(Field::C0(k).at::<K>(), at);
            t.cdx[k] = self.lanes(Field::Cdx(k).at::<K>(), at);
            t.cdy[k] = self.lanes(Field::Cdy(k).at::<K>(), at);
        }
        for k in 0..3 {
            t.den[k] = self.lanes(Field::Den(k).at::<K>(), at);
        }
        let (dx, dy) = (Field::Dx.at::<K>(), Field::Dy.at::<K>());
        (t, self.lanes(dx, at), self.lanes(dy, at))
    }

    #[inline(always)]
    fn lanes<W: Wide<N>, const N: usize>(&self, field: usize, at: usize) -> W {
        W::from_array(self.0[field][at..at + N].try_into().expect("N lanes"))
    }
}

/// Entries of the triangle caches of [`geometry_pass`] and [`gouraud_pass`].
const CACHE: usize = 64;

/// A tile's visible pixels as a structure of arrays, for [`shade_tile_lanes`] (Phong), and the
/// caches, stage and bytes [`shade_tile_gouraud_lanes`] also uses.
pub(crate) struct GBuffer {
    /// Recently met triangles' ids, constants and materials, at `id % CACHE`.
    cache: Vec<(u32, (TriGeometry, u32))>,
    /// Gouraud: recently met triangles' ids and constants, at `id % CACHE`.
    colors: Vec<(u32, TriColors)>,
    px: Vec<f32>,
    py: Vec<f32>,
    pz: Vec<f32>,
    nx: Vec<f32>,
    ny: Vec<f32>,
    nz: Vec<f32>,
    material: Vec<u32>,
    /// Each entry's pixel in the tile, `y * TILE + x`.
    pixel: Vec<u16>,
    /// The shaded bytes of each pixel of the tile, by pixel.
    /// (Red, green and blue in the low three bytes: one store per pixel.)
    rgb: Vec<u32>,
    stage: Stage,
}

impl GBuffer {
    /// Room for a whole tile plus one padded group.
    pub fn new() -> Self {
        let n = (TILE * TILE) as usize + GROUP;
        GBuffer {
            cache: vec![
                (
                    NO_TRIANGLE,
                    (
                        TriGeometry {
                            planes: Planes::UNUSED
                        },
                        0
                    )
                );
                CACHE
            ],
            colors: vec![(NO_TRIANGLE, TriColors::UNUSED); CACHE],
            px: vec![0.0; n],
            py: vec![0.0; n],
            pz: vec![0.0; n],
            nx: vec![0.0; n],
            ny: vec![0.0; n],
            nz: vec![0.0; n],
            material: vec![0; n],
            pixel: vec![0; n],
            // Padded: a group of Gouraud pixels may write past the tile's last one.
            rgb: vec![0; n],
            stage: Stage::new(),
        }
    }

    /// Stores `N` pixels with their own materials and places from entry `i` on.
    #[inline(always)]
    fn put_lanes<W: Wide<N>, const N: usize>(
        &mut self,
        i: usize,
        p: &V3<W>,
        n: &V3<W>,
        materials: &[u32; N],
        pixels: &[u16; N],
    ) {
        let lanes = i..i + N;
        self.px[lanes.clone()].copy_from_slice(&p.x.to_array());
        self.py[lanes.clone()].copy_from_slice(&p.y.to_array());
        self.pz[lanes.clone()].copy_from_slice(&p.z.to_array());
        self.nx[lanes.clone()].copy_from_slice(&n.x.to_array());
        self.ny[lanes.clone()].copy_from_slice(&n.y.to_array());
        self.nz[lanes.clone()].copy_from_slice(&n.z.to_array());
        self.material[lanes.clone()].copy_from_slice(materials);
        self.pixel[lanes].copy_from_slice(pixels);
    }

    fn copy_entry(&mut self, from: usize, to: usize) {
        for a in [
            &mut self.px,
            &mut self.py,
            &mut self.pz,
            &mut self.nx,
            &mut self.ny,
            &mut self.nz,
        ] {
            a[to] = a[from];
        }
        self.material[to] = self.material[from];
        self.pixel[to] = self.pixel[from];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_cover_every_pixel_of_the_rect_once_in_maximal_runs() {
        let mut rng = crate::test_rng::Rng(7);
        let t = TILE as usize;
        for case in 0..200 {
            // Tiles cut by the image's edge too, and ids with long and short runs.
            let (w, h) = (1 + case % t, 1 + (case * 7) % t);
            let rect = [128, 64, 128 + w as i32 - 1, 64 + h as i32 - 1];
            let kinds = 1 + case % 5;
            let ids: Vec<u32> = (0..t * t + 16)
                .map(|_| match rng.below(kinds as u64 + 1) {
                    0 => NO_TRIANGLE,
                    k => k as u32,
                })
                .collect();
            let mut want = Vec::new();
            for y in 0..h {
                let mut k = 0;
                while k < w {
                    let id = ids[y * t + k];
                    let run = ids[y * t + k..y * t + w]
                        .iter()
                        .take_while(|&&i| i == id)
                        .count();
                    want.push((id, y * t + k, rect[0] + k as i32, rect[1] + y as i32, run));
                    k += run;
                }
            }
            let got: Vec<_> = Runs::new(rect, &ids).collect();
            assert_eq!(got, want, "{w} x {h}");
        }
    }

    #[test]
    fn a_pixel_step_scales_alike_before_or_after_the_product() {
        // `WeightPlanes::new` takes `(256 d) s` as `d (256 s)`: exact scalings by 2^8 of the
        // same product, for every edge step inside the guard band and every area.
        let mut rng = crate::test_rng::Rng(11);
        let one = super::super::setup::ONE as f64;
        for _ in 0..100_000 {
            let d = rng.below(1 << 25) as i32 - (1 << 24);
            let bits = rng.below(48);
            let area2 = 1 + rng.below(1 << bits) as i64;
            let s = (1.0 / area2 as f64) as f32 as f64;
            assert_eq!(
                ((d as f64 * one * s) as f32).to_bits(),
                ((d as f64 * (s * one)) as f32).to_bits(),
                "d {d}, area {area2}"
            );
        }
    }

    #[test]
    fn the_cache_is_used_where_runs_find_their_triangle() {
        let t = TILE as usize;
        let rect = [0, 0, t as i32 - 1, t as i32 - 1];
        // Every pixel its own triangle: no run finds its triangle again.
        let unique: Vec<u32> = (0..(t * t + 16) as u32).collect();
        // Triangles four pixels wide and two rows tall: every second row's runs find theirs.
        let pairs: Vec<u32> = (0..t * t + 16)
            .map(|i| ((i / t / 2) * t + i % t / 4) as u32)
            .collect();
        let dense_tile = t * t;
        assert!(!cache_pays(rect, &unique, dense(rect, dense_tile)));
        assert!(cache_pays(rect, &pairs, dense(rect, dense_tile)));
        // Few triangles for the tile's pixels: larger triangles, the cache without looking.
        assert!(cache_pays(rect, &unique, dense(rect, t * t / 4)));
        assert!(!cache_pays(rect, &unique, dense(rect, t * t / 4 + 1)));
    }

    #[test]
    fn run_length_counts_the_leading_equal_ids() {
        for len in 0..40 {
            for run in 0..=len {
                let ids: Vec<u32> = (0..len).map(|i| if i < run { 7 } else { 9 }).collect();
                assert_eq!(run_length(&ids, 7), run, "run {run} of {len}");
            }
        }
        assert_eq!(run_length(&[NO_TRIANGLE; 64], NO_TRIANGLE), 64);
    }
}
