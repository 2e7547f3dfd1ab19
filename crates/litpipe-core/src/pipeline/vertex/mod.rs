//! Stage 1, vertex processing: transforms, and per-vertex lighting for Gouraud shading
//! ([`light_needed`], which runs after setup, for the vertices of the triangles it kept).
//!
//! Every object's vertices go through `clip_from_eye * eye_from_world * world_from_model`. The
//! illumination equation is evaluated "after the model-view transformation" (slide 22), so
//! positions and normals are also kept in eye space; normals go through the inverse transpose
//! of the model-view matrix so that they stay perpendicular to non-uniformly scaled surfaces.
//!
//! All objects' vertices are concatenated into one vertex stream. Their triangles stay in the
//! scene's meshes: [`ObjectInfo`] records where each object's vertices and triangles start, so
//! later stages see one flat sequence of triangles in submission order without a copy.

use super::batch;
use super::frame::{FrameContext, SimdLevel};
use super::viewport::{self, ScreenVertex, Viewport};
use crate::lanes::{Lanes, V3};
use crate::lighting::{Sample, illuminate_sample, illuminate_sample_tinted};
use crate::scene::{Projection, Scene, Shading};
use glam::{Mat3, Mat4, Vec3, Vec4};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// Vertices processed per parallel task. Fixed, so the work split never depends on the
/// number of threads (the results would not differ anyway: vertices are independent).
const VERTEX_CHUNK: usize = 4096;

/// The transformed vertices of every object, one entry per vertex, in object order.
#[derive(Debug, Default)]
pub(crate) struct VertexStream {
    /// The planes each clip-space position is outside of (`viewport::outcode`).
    pub outcode: Vec<u8>,
    /// Screen positions of the vertices with outcode 0 (`viewport::project`); unused otherwise.
    pub screen: Vec<ScreenVertex>,
    /// Eye-space positions.
    pub eye_position: Vec<Vec3>,
    /// Eye-space unit normals (zero where the mesh has a zero normal); empty for flat shading,
    /// which uses face normals.
    pub eye_normal: Vec<Vec3>,
    /// Gouraud: the unclamped intensity with `N` (front faces). Only the blocks that
    /// [`light_needed`] lights are this frame's; the others may hold an earlier frame's values,
    /// which no kept triangle reads.
    pub color_front: Vec<Vec3>,
    /// Gouraud with two-sided lighting: the unclamped intensity with `-N` (back faces).
    pub color_back: Vec<Vec3>,
    /// Gouraud with term images: the terms with `N`, then (two-sided) with `-N`.
    pub sample_front: Vec<Sample>,
    pub sample_back: Vec<Sample>,
    /// The meshes' vertex colours (linear RGB), with 1 for the vertices of objects without
    /// them; empty, and never touched, when no object of the scene has vertex colours.
    pub colors: Vec<Vec3>,
    /// Gouraud: which blocks of [`LIT_BLOCK`] vertices hold a corner of a triangle that
    /// survived setup; only those are lit ([`light_needed`]).
    pub needed: Vec<AtomicBool>,
}

impl VertexStream {
    /// Gouraud: marks the blocks of a kept triangle's vertices for [`light_needed`].
    #[inline]
    pub fn mark_needed(&self, corners: [u32; 3]) {
        for v in corners {
            // Read first: most blocks are marked already, and a store would take the cache
            // line away from the other threads each time.
            let block = &self.needed[v as usize / LIT_BLOCK];
            if !block.load(Ordering::Relaxed) {
                block.store(true, Ordering::Relaxed);
            }
        }
    }
}

/// Vertices lit together, or not at all, by [`light_needed`].
pub(crate) const LIT_BLOCK: usize = 16;

/// Per-object values the later stages need.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ObjectInfo {
    /// Index into `FrameContext::materials`.
    pub material: u32,
    /// Whether the model-view matrix mirrors (negative determinant): the winding on screen is
    /// then reversed, and front and back are swapped back so that mirrored objects are not
    /// drawn inside out (as three.js does).
    pub mirrored: bool,
    /// Whether the object's mesh has vertex colours (in [`VertexStream::colors`]).
    pub colored: bool,
    /// Where the object's vertices start in the vertex stream.
    pub vertex_base: u32,
    /// Where the object's triangles start in the frame's sequence of triangles.
    pub triangle_base: u32,
    /// `clip_from_eye * eye_from_world * world_from_model`. Clip-space positions are not
    /// stored (they would be 16 bytes a vertex, written and mostly never read): the few
    /// triangles that need clipping compute their corners' again with [`ObjectInfo::clip`].
    pub clip_from_model: Mat4,
    /// The eye in model space, for culling whole clusters of triangles
    /// ([`crate::mesh::Cluster::faces_away`]): its position with `w = 1`, or for an
    /// orthographic camera the direction towards it with `w = 0`.
    pub eye: Vec4,
    /// The normals' transform to eye space (the inverse transpose up to a positive factor).
    pub normal_from_model: Mat3,
}

impl ObjectInfo {
    /// The clip-space position of model-space point `p`: the same operations as the vertex
    /// stage's, so the same bits.
    #[inline]
    pub fn clip(&self, p: Vec3) -> Vec4 {
        self.clip_from_model * p.extend(1.0)
    }
}

/// The frame's triangles: every object's, in submission order; `objects` says where each
/// object's vertices and triangles start.
#[derive(Clone, Copy)]
pub(crate) struct Triangles<'a> {
    pub scene: &'a Scene,
    pub objects: &'a [ObjectInfo],
}

impl<'a> Triangles<'a> {
    /// The triangles of `scene`, whose objects went through the vertex stage into `objects`.
    pub fn new(scene: &'a Scene, objects: &'a [ObjectInfo]) -> Self {
        Triangles { scene, objects }
    }

    /// How many triangles the frame has.
    pub fn len(&self) -> usize {
        self.scene
            .objects
            .iter()
            .map(|o| o.mesh.triangles().len())
            .sum()
    }
}

/// Runs the vertex stage for the whole scene, reusing the buffers' memory.
pub(crate) fn run(
    scene: &Scene,
    ctx: &FrameContext,
    viewport: &Viewport,
    vertices: &mut VertexStream,
    objects: &mut Vec<ObjectInfo>,
) {
    let n_vertices: usize = scene.objects.iter().map(|o| o.mesh.positions().len()).sum();
    let gouraud = ctx.settings.shading == Shading::Gouraud;
    let two_sided_gouraud = gouraud && ctx.settings.two_sided;
    let with_normals = ctx.settings.shading != Shading::Flat;

    // Every entry that is read later is overwritten below or by `light_needed`, so the
    // buffers are only resized, never cleared.
    vertices.outcode.resize(n_vertices, 0);
    vertices.screen.resize(n_vertices, Default::default());
    vertices.eye_position.resize(n_vertices, Vec3::ZERO);
    vertices
        .eye_normal
        .resize(if with_normals { n_vertices } else { 0 }, Vec3::ZERO);
    // Vertex colours only when some object has them: they are copied into the stream (1 for
    // the objects without), so that every stage reads them by stream index.
    let any_colors = scene.objects.iter().any(|o| o.mesh.has_colors());
    let sized =
        |v: &mut Vec<_>, wanted: bool| v.resize(if wanted { n_vertices } else { 0 }, Vec3::ZERO);
    sized(&mut vertices.colors, any_colors);
    sized(&mut vertices.color_front, gouraud);
    sized(&mut vertices.color_back, two_sided_gouraud);
    let samples = |v: &mut Vec<Sample>, wanted: bool| {
        v.resize(if wanted { n_vertices } else { 0 }, Sample::default())
    };
    samples(&mut vertices.sample_front, gouraud && ctx.terms);
    samples(&mut vertices.sample_back, two_sided_gouraud && ctx.terms);
    let blocks = if gouraud {
        n_vertices.div_ceil(LIT_BLOCK)
    } else {
        0
    };
    // Cleared and refilled in the memory it already has.
    vertices.needed.clear();
    vertices
        .needed
        .resize_with(blocks, || AtomicBool::new(false));
    objects.clear();

    let mut base = 0usize;
    let mut triangle_base = 0usize;
    for (object_index, object) in scene.objects.iter().enumerate() {
        let mesh = &object.mesh;
        let n = mesh.positions().len();
        let eye_from_model = ctx.eye_from_world * object.transform.world_from_model();
        let clip_from_model = ctx.clip_from_eye * eye_from_model;
        // Normals by the inverse transpose (the contract; Foley and van Dam 5.6).
        let normal_from_model = normal_matrix(Mat3::from_mat4(eye_from_model));
        let mirrored = Mat3::from_mat4(eye_from_model).determinant() < 0.0;
        let eye_in_eye_space = match scene.camera.projection {
            Projection::Perspective { .. } => Vec4::W,
            Projection::Orthographic { .. } => Vec4::Z,
        };
        let info = ObjectInfo {
            material: object_index as u32,
            colored: mesh.has_colors(),
            mirrored,
            vertex_base: base as u32,
            triangle_base: triangle_base as u32,
            clip_from_model,
            eye: eye_from_model.inverse() * eye_in_eye_space,
            normal_from_model,
        };
        objects.push(info);
        let material = &ctx.materials[object_index];

        let range = base..base + n;
        if any_colors {
            let colors = &mut vertices.colors[range.clone()];
            match info.colored {
                true => colors.copy_from_slice(mesh.colors()),
                false => colors.fill(Vec3::ONE),
            }
        }
        let positions = mesh.positions();
        let normals = mesh.normals();
        vertices.outcode[range.clone()]
            .par_chunks_mut(VERTEX_CHUNK)
            .zip(vertices.screen[range.clone()].par_chunks_mut(VERTEX_CHUNK))
            .zip(vertices.eye_position[range.clone()].par_chunks_mut(VERTEX_CHUNK))
            .enumerate()
            .for_each(|(chunk, ((code, screen), eye_p))| {
                let start = chunk * VERTEX_CHUNK;
                let positions = &positions[start..start + code.len()];
                let t = PositionTransforms {
                    info: &info,
                    eye_from_model: &eye_from_model,
                    viewport,
                };
                let out = PositionOutputs {
                    code,
                    screen,
                    eye: eye_p,
                };
                transform_positions(ctx.simd, &t, positions, out);
            });
        // Gouraud's normals, like its colours, wait for setup and are transformed only where a
        // triangle needs them (`light_needed`), unless term images need every vertex's.
        let normals_later = gouraud && !ctx.terms;
        if with_normals && !normals_later {
            vertices.eye_normal[range.clone()]
                .par_chunks_mut(VERTEX_CHUNK)
                .enumerate()
                .for_each(|(chunk, eye_n)| {
                    let start = chunk * VERTEX_CHUNK;
                    eye_normals_from(ctx.simd, &normal_from_model, normals, start, eye_n);
                });
        }

        if gouraud {
            let eye_p = &vertices.eye_position[range.clone()];
            let eye_n = &vertices.eye_normal[range.clone()];
            // The colours wait for setup (`light_needed`); term images, for which speed
            // matters less, are computed here for every vertex.
            if ctx.terms {
                let colors = &vertices.colors;
                let sample = |k: usize, sign: f32| {
                    let (p, n, ambient) = (eye_p[k], sign * eye_n[k], ctx.ambient);
                    let (lights, model, chosen) = (&ctx.lights, &ctx.model, ctx.chosen_light);
                    match info.colored {
                        false => illuminate_sample(p, n, material, ambient, lights, model, chosen),
                        true => {
                            let c = colors[base + k];
                            illuminate_sample_tinted(
                                p, n, material, c, ambient, lights, model, chosen,
                            )
                        }
                    }
                };
                for (k, out) in vertices.sample_front[range.clone()].iter_mut().enumerate() {
                    *out = sample(k, 1.0);
                }
                if two_sided_gouraud {
                    for (k, out) in vertices.sample_back[range.clone()].iter_mut().enumerate() {
                        *out = sample(k, -1.0);
                    }
                }
            }
        }
        base += n;
        triangle_base += mesh.triangles().len();
    }
}

/// What the positions' part of the vertex stage transforms with.
struct PositionTransforms<'a> {
    info: &'a ObjectInfo,
    eye_from_model: &'a Mat4,
    viewport: &'a Viewport,
}

/// Where the positions' part of the vertex stage writes, one entry per vertex.
struct PositionOutputs<'a> {
    code: &'a mut [u8],
    screen: &'a mut [ScreenVertex],
    eye: &'a mut [Vec3],
}

/// The positions' part of the vertex stage for vertices `positions`: each one's outcode, its
/// screen position where the outcode is 0 (`ScreenVertex::default()` elsewhere) and its
/// eye-space position, at SIMD level `simd`. The same bits at every level: the scalar loop is
/// the reference.
fn transform_positions(
    simd: SimdLevel,
    t: &PositionTransforms,
    positions: &[Vec3],
    out: PositionOutputs,
) {
    let done = match simd {
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx2 => {
            // Safety: a renderer only selects a level its CPU supports (`SimdLevel::is_supported`).
            unsafe { positions_avx2(t, positions, out.code, out.screen, out.eye) }
        }
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx512 => {
            // Safety: as above.
            unsafe { positions_avx512(t, positions, out.code, out.screen, out.eye) }
        }
        _ => 0,
    };
    for (k, &p) in positions.iter().enumerate().skip(done) {
        let c = t.info.clip(p);
        // Once per vertex rather than once per triangle corner.
        out.code[k] = viewport::outcode(c, t.viewport.guard);
        out.screen[k] = match out.code[k] {
            0 => viewport::project(c, t.viewport).unwrap_or_default(),
            _ => Default::default(),
        };
        out.eye[k] = t.eye_from_model.transform_point3(p);
    }
}

simd_fns! {
    fn (positions_avx2, positions_avx512)(
        t: &PositionTransforms,
        positions: &[Vec3],
        code: &mut [u8],
        screen: &mut [ScreenVertex],
        eye: &mut [Vec3],
    ) -> usize {
        // Safety (both): AVX2's instructions, in a function compiled with AVX2 or AVX-512
        // (which implies it), called only where the CPU has the level.
        avx2: unsafe { eight_vertices::positions(t, positions, PositionOutputs { code, screen, eye }) },
        avx512: unsafe { eight_vertices::positions(t, positions, PositionOutputs { code, screen, eye }) },
    }
}

// `transform_positions` with AVX2 eight vertices at a time.
#[cfg(target_arch = "x86_64")]
mod eight_vertices;

/// The inverse transpose of `m` up to a positive factor, which is all that unit normals need:
/// its cofactor matrix (the inverse transpose times the determinant), times the
/// determinant's sign, scaled so that its largest entry is 1. No division by the determinant,
/// which overflows `f32` for objects scaled beyond about 10^12 (and underflows below
/// 10^-12), where the inverse would give no normals at all. A singular `m` gives zeros.
pub(crate) fn normal_matrix(m: Mat3) -> Mat3 {
    let cofactors = Mat3::from_cols(
        m.y_axis.cross(m.z_axis),
        m.z_axis.cross(m.x_axis),
        m.x_axis.cross(m.y_axis),
    );
    // Only the determinant's sign is used, which survives its overflow to an infinity.
    let det = m.z_axis.dot(cofactors.z_axis);
    let largest = cofactors
        .abs()
        .to_cols_array()
        .into_iter()
        .fold(0.0f32, f32::max);
    if det == 0.0 || det.is_nan() || largest == 0.0 || !largest.is_finite() {
        return Mat3::ZERO;
    }
    cofactors * (det.signum() / largest)
}

/// Eye-space unit normals of model-space normals `normals`: `m * n` at unit length, as glam's
/// `(m * n).normalize_or_zero()` computes it, at SIMD level `simd` (the same bits at every
/// level; glam's is the scalar reference).
/// The eye-space normals of the mesh's vertices `start..start + out.len()` into `out`, or
/// zeros for a mesh without normals.
fn eye_normals_from(simd: SimdLevel, m: &Mat3, normals: &[Vec3], start: usize, out: &mut [Vec3]) {
    match normals.get(start..start + out.len()) {
        Some(normals) => eye_normals(simd, m, normals, out),
        None => out.fill(Vec3::ZERO),
    }
}

fn eye_normals(simd: SimdLevel, m: &Mat3, normals: &[Vec3], out: &mut [Vec3]) {
    match simd {
        SimdLevel::Scalar => {
            for (out, &n) in out.iter_mut().zip(normals) {
                *out = (*m * n).normalize_or_zero();
            }
        }
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx512 => {
            // Safety: a renderer only selects a level its CPU supports (`SimdLevel::is_supported`).
            unsafe { normals_avx512(m, normals, out) }
        }
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx2 => {
            // Safety: as above.
            unsafe { normals_avx2(m, normals, out) }
        }
        _ => normals_lanes::<8>(m, normals, out),
    }
}

simd_fns! {
    fn (normals_avx2, normals_avx512)(m: &Mat3, normals: &[Vec3], out: &mut [Vec3]) {
        avx2: {
            // Safety: as for `positions_avx2`.
            let done = unsafe { eight_vertices::normals(m, normals, out) };
            normals_lanes::<8>(m, &normals[done..], &mut out[done..])
        },
        avx512: {
            // Safety: as for `positions_avx2`.
            let done = unsafe { eight_vertices::normals(m, normals, out) };
            normals_lanes::<16>(m, &normals[done..], &mut out[done..])
        },
    }
}

/// [`eye_normals`], `N` at a time: glam's `Mat3 * Vec3` (`(X x + Y y) + Z z`) and
/// `normalize_or_zero` per lane.
#[inline(always)]
fn normals_lanes<const N: usize>(m: &Mat3, normals: &[Vec3], out: &mut [Vec3]) {
    let cols = m.to_cols_array_2d();
    for base in (0..out.len()).step_by(N) {
        let len = (out.len() - base).min(N);
        let mut n = V3::<Lanes<N>>::default();
        for i in 0..N {
            let q = normals[base + i.min(len - 1)];
            (n.x.0[i], n.y.0[i], n.z.0[i]) = (q.x, q.y, q.z);
        }
        let mut rows = [Lanes::<N>::default(); 3];
        for (r, out) in rows.iter_mut().enumerate() {
            let (x, y, z) = (cols[0][r], cols[1][r], cols[2][r]);
            *out = Lanes([x; N]) * n.x + Lanes([y; N]) * n.y + Lanes([z; N]) * n.z;
        }
        let unit = batch::unit_or_zero(V3 {
            x: rows[0],
            y: rows[1],
            z: rows[2],
        });
        for (i, out) in out[base..base + len].iter_mut().enumerate() {
            *out = unit.lane(i);
        }
    }
}

/// Gouraud: transforms the normals of (unless `run` already did, for term images) and lights
/// the vertices that a triangle which survived setup uses (setup marks their blocks with
/// [`VertexStream::mark_needed`]), in blocks of [`LIT_BLOCK`], many at a time. Culled
/// triangles' vertices are never read: on the 1M-triangle benchmark sphere, 72% of the blocks
/// are skipped, on the 1M bunny 58%. A vertex's normal and colour do not depend on which
/// others are transformed and lit, so the image is the same as for all of them.
pub(crate) fn light_needed(
    scene: &Scene,
    ctx: &FrameContext,
    vertices: &mut VertexStream,
    objects: &[ObjectInfo],
) {
    if ctx.settings.shading != Shading::Gouraud {
        return;
    }
    let two_sided = ctx.settings.two_sided;
    let VertexStream {
        eye_position: eye_p,
        eye_normal,
        colors,
        color_front,
        color_back,
        needed,
        ..
    } = vertices;
    for (object_index, info) in objects.iter().enumerate() {
        let base = info.vertex_base as usize;
        let mesh = &scene.objects[object_index].mesh;
        let range = base..base + mesh.positions().len();
        let material = &ctx.materials[info.material as usize];
        // The vertex colours of a coloured object's vertices `a..b`.
        let colors: &[Vec3] = colors;
        let tint = |a: usize, b: usize| info.colored.then(|| &colors[a..b]);
        // One side's colours from normals already transformed.
        let light = |out: &mut [Vec3], eye_n: &[Vec3], sign: f32| {
            for_needed_runs(&mut out[range.clone()], base, needed, |a, b, out| {
                let (p, n, c) = (&eye_p[a..b], &eye_n[a..b], tint(a, b));
                batch::illuminate_points(ctx, material, p, n, c, sign, out);
            });
        };
        if ctx.terms {
            // Term images had `run` transform every normal.
            light(color_front, eye_normal, 1.0);
        } else {
            // Each run's normals, then its front colours from them while they are in the
            // cache, in one pass.
            let m = &info.normal_from_model;
            eye_normal[range.clone()]
                .par_chunks_mut(VERTEX_CHUNK)
                .zip(color_front[range.clone()].par_chunks_mut(VERTEX_CHUNK))
                .enumerate()
                .for_each(|(chunk, (eye_n, front))| {
                    let start = base + chunk * VERTEX_CHUNK;
                    needed_runs(start, eye_n.len(), needed, |k, end| {
                        let (a, b) = (start + k, start + end);
                        let eye_n = &mut eye_n[k..end];
                        eye_normals_from(ctx.simd, m, mesh.normals(), a - base, eye_n);
                        let front = &mut front[k..end];
                        let (p, c) = (&eye_p[a..b], tint(a, b));
                        batch::illuminate_points(ctx, material, p, eye_n, c, 1.0, front);
                    });
                });
        }
        if two_sided {
            light(color_back, eye_normal, -1.0);
        }
    }
}

/// Calls `f(a, b, &mut out[a - base..b - base])` for each run `a..b` of vertices in blocks
/// marked needed, `out` being the vertices `base..` of a per-vertex array, on every thread in
/// chunks of [`VERTEX_CHUNK`].
fn for_needed_runs(
    out: &mut [Vec3],
    base: usize,
    needed: &[AtomicBool],
    f: impl Fn(usize, usize, &mut [Vec3]) + Sync,
) {
    out.par_chunks_mut(VERTEX_CHUNK)
        .enumerate()
        .for_each(|(chunk, out)| {
            let start = base + chunk * VERTEX_CHUNK;
            needed_runs(start, out.len(), needed, |k, end| {
                f(start + k, start + end, &mut out[k..end]);
            });
        });
}

/// Calls `f(k, end)` for each run `start + k..start + end` of vertices in blocks marked
/// needed among the `len` vertices from `start`, each run clipped to them and in one call.
fn needed_runs(start: usize, len: usize, needed: &[AtomicBool], mut f: impl FnMut(usize, usize)) {
    let block = |k: usize| (start + k) / LIT_BLOCK;
    let next_block = |k: usize| ((block(k) + 1) * LIT_BLOCK - start).min(len);
    let mut k = 0;
    while k < len {
        if !needed[block(k)].load(Ordering::Relaxed) {
            k = next_block(k);
            continue;
        }
        let mut end = next_block(k);
        while end < len && needed[block(end)].load(Ordering::Relaxed) {
            end = next_block(end);
        }
        f(k, end);
        k = end;
    }
}

#[cfg(test)]
mod tests;
