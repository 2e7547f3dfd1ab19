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

use super::setup::Viewport;
use super::{FrameContext, SimdLevel, batch};
use crate::lanes::{Lanes, V3};
use crate::lighting::{Sample, illuminate_sample};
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
    /// The planes each clip-space position is outside of (`clip::outcode`).
    pub outcode: Vec<u8>,
    /// Screen positions of the vertices with outcode 0 (`setup::project`); unused otherwise.
    pub screen: Vec<super::setup::ScreenVertex>,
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
    let sized =
        |v: &mut Vec<_>, wanted: bool| v.resize(if wanted { n_vertices } else { 0 }, Vec3::ZERO);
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
                let sample = |k: usize, sign: f32| {
                    illuminate_sample(
                        eye_p[k],
                        sign * eye_n[k],
                        material,
                        ctx.ambient,
                        &ctx.lights,
                        &ctx.model,
                        ctx.chosen_light,
                    )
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
    screen: &'a mut [super::setup::ScreenVertex],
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
        out.code[k] = super::clip::outcode(c, t.viewport.guard);
        out.screen[k] = match out.code[k] {
            0 => super::setup::project(c, t.viewport).unwrap_or_default(),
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
        screen: &mut [super::setup::ScreenVertex],
        eye: &mut [Vec3],
    ) -> usize {
        // Safety (both): AVX2's instructions, in a function compiled with AVX2 or AVX-512
        // (which implies it), called only where the CPU has the level.
        avx2: unsafe { eight_vertices::positions(t, positions, PositionOutputs { code, screen, eye }) },
        avx512: unsafe { eight_vertices::positions(t, positions, PositionOutputs { code, screen, eye }) },
    }
}

/// [`transform_positions`] eight vertices at a time in AVX registers, with the scalar loop's
/// operations in its order per lane: glam's `Mat4 * Vec4` (`((X x + Y y) + Z z) + W`, the last
/// times `w = 1`, which is exact) and `transform_point3` (the same sums), `clip::outcode`
/// (outside where a distance is NaN or negative) and `setup::project` (the divide, the
/// viewport, `snap`, and the default where a result is not finite or `1 / w <= 0`).
///
/// The vertices are loaded three registers at a time and shuffled into x, y and z registers
/// (Intel's "3D vector normalization using 256-bit AVX", 2012); the screen vertices go out by
/// a 4 x 8 transpose and the eye positions as overlapping 16-byte stores. Eight vertices at a
/// time measured slower in an earlier version that gathered them one lane at a time.
#[cfg(target_arch = "x86_64")]
mod eight_vertices {
    use super::super::clip;
    use super::super::setup::ONE;
    use super::{PositionOutputs, PositionTransforms};
    use glam::{Mat3, Mat4, Vec3};
    use std::arch::x86_64::*;

    // The loads and stores below assume these layouts: glam's `Vec3` as three packed floats
    // (not `Vec3A`), and a screen vertex as four 4-byte fields.
    const _: () = assert!(size_of::<Vec3>() == 12 && align_of::<Vec3>() == 4);
    const _: () = assert!(size_of::<super::super::setup::ScreenVertex>() == 16);

    /// Processes the whole groups of eight of `positions`; returns how many vertices it did.
    ///
    /// # Safety
    /// Only for functions compiled with AVX2 (`simd_fns!`), on a CPU that has it.
    #[inline(always)]
    pub(super) unsafe fn positions(
        t: &PositionTransforms,
        positions: &[Vec3],
        out: PositionOutputs,
    ) -> usize {
        let (info, viewport) = (t.info, t.viewport);
        let PositionOutputs { code, screen, eye } = out;
        let n = positions.len() / 8 * 8;
        assert!(code.len() >= n && screen.len() >= n && eye.len() >= n);
        // Safety: AVX2 is enabled in the functions this is inlined into (the caller's
        // contract); every pointer below addresses whole groups of eight entries inside the slices (the
        // assertion above), and `ScreenVertex` is `repr(C)`: two i32s and two f32s.
        unsafe {
            let clip = columns(&info.clip_from_model);
            let eye_from_model = columns(t.eye_from_model);
            let guard = [
                _mm256_set1_ps(viewport.guard.x),
                _mm256_set1_ps(viewport.guard.y),
            ];
            let (w, h) = (viewport.width as f32, viewport.height as f32);
            let (w, h) = (_mm256_set1_ps(w), _mm256_set1_ps(h));
            let (half, one, one_fixed) = (
                _mm256_set1_ps(0.5),
                _mm256_set1_ps(1.0),
                _mm256_set1_ps(ONE as f32),
            );
            for base in (0..n).step_by(8) {
                let [x, y, z] = load_soa(positions.as_ptr().add(base).cast());
                // Clip space, as `ObjectInfo::clip`.
                let cx = transform(&clip, 0, x, y, z);
                let cy = transform(&clip, 1, x, y, z);
                let cz = transform(&clip, 2, x, y, z);
                let cw = transform(&clip, 3, x, y, z);
                // `clip::outcode`: a bit per plane whose distance is not >= 0.
                let gxw = _mm256_mul_ps(guard[0], cw);
                let gyw = _mm256_mul_ps(guard[1], cw);
                let near_far = _mm256_or_si256(
                    outside(_mm256_add_ps(cz, cw), clip::NEAR),
                    outside(_mm256_sub_ps(cw, cz), clip::FAR),
                );
                let left_right = _mm256_or_si256(
                    outside(_mm256_add_ps(gxw, cx), clip::LEFT),
                    outside(_mm256_sub_ps(gxw, cx), clip::RIGHT),
                );
                let bottom_top = _mm256_or_si256(
                    outside(_mm256_add_ps(gyw, cy), clip::BOTTOM),
                    outside(_mm256_sub_ps(gyw, cy), clip::TOP),
                );
                let codes = _mm256_or_si256(near_far, _mm256_or_si256(left_right, bottom_top));
                let words = _mm_packs_epi32(
                    _mm256_castsi256_si128(codes),
                    _mm256_extracti128_si256::<1>(codes),
                );
                _mm_storel_epi64(
                    code.as_mut_ptr().add(base).cast(),
                    _mm_packus_epi16(words, words),
                );

                // `setup::project`, for every lane; kept where the outcode is 0 and the
                // results are finite with `1 / w > 0`.
                let iw = _mm256_div_ps(one, cw);
                let sx = _mm256_mul_ps(
                    _mm256_add_ps(_mm256_mul_ps(_mm256_mul_ps(cx, iw), half), half),
                    w,
                );
                let sy = _mm256_mul_ps(
                    _mm256_sub_ps(half, _mm256_mul_ps(_mm256_mul_ps(cy, iw), half)),
                    h,
                );
                let sz = _mm256_add_ps(_mm256_mul_ps(_mm256_mul_ps(cz, iw), half), half);
                let keep = _mm256_and_ps(
                    _mm256_and_ps(finite(sx), _mm256_and_ps(finite(sy), finite(sz))),
                    _mm256_and_ps(
                        _mm256_cmp_ps::<_CMP_GT_OQ>(iw, _mm256_setzero_ps()),
                        _mm256_castsi256_ps(_mm256_cmpeq_epi32(codes, _mm256_setzero_si256())),
                    ),
                );
                let sxi = snap(_mm256_mul_ps(sx, one_fixed));
                let syi = snap(_mm256_mul_ps(sy, one_fixed));
                let rows = [
                    _mm256_and_ps(keep, _mm256_castsi256_ps(sxi)),
                    _mm256_and_ps(keep, _mm256_castsi256_ps(syi)),
                    _mm256_and_ps(keep, sz),
                    _mm256_and_ps(keep, iw),
                ];
                store_transposed(screen.as_mut_ptr().add(base).cast(), rows);

                // Eye space, as glam's `transform_point3`.
                let e = [
                    transform_point(&eye_from_model, 0, x, y, z),
                    transform_point(&eye_from_model, 1, x, y, z),
                    transform_point(&eye_from_model, 2, x, y, z),
                ];
                store_aos(eye.as_mut_ptr().add(base).cast(), e);
            }
        }
        n
    }

    /// `eye_normals` for the whole groups of eight of `normals`: glam's `Mat3 * Vec3`
    /// (`(X x + Y y) + Z z`) and `batch::unit_or_zero` per lane. Returns how many it did.
    ///
    /// # Safety
    /// As for [`positions`].
    #[inline(always)]
    pub(super) unsafe fn normals(m: &Mat3, normals: &[Vec3], out: &mut [Vec3]) -> usize {
        let n = normals.len() / 8 * 8;
        assert!(out.len() >= n);
        // Safety: as in `positions`.
        unsafe {
            let m = columns(&Mat4::from_mat3(*m));
            let zero = _mm256_setzero_ps();
            for base in (0..n).step_by(8) {
                let [x, y, z] = load_soa(normals.as_ptr().add(base).cast());
                let mut rows = [zero; 3];
                for (r, row) in rows.iter_mut().enumerate() {
                    let xy = _mm256_add_ps(_mm256_mul_ps(m[0][r], x), _mm256_mul_ps(m[1][r], y));
                    *row = _mm256_add_ps(xy, _mm256_mul_ps(m[2][r], z));
                }
                // `batch::unit_or_zero`: `v * (1 / |v|)` where that factor is positive and
                // finite, +0 elsewhere.
                let [nx, ny, nz] = rows;
                let squared = _mm256_add_ps(
                    _mm256_add_ps(_mm256_mul_ps(nx, nx), _mm256_mul_ps(ny, ny)),
                    _mm256_mul_ps(nz, nz),
                );
                let rcp = _mm256_div_ps(_mm256_set1_ps(1.0), _mm256_sqrt_ps(squared));
                let usable = _mm256_and_ps(
                    _mm256_cmp_ps::<_CMP_GT_OQ>(rcp, zero),
                    _mm256_cmp_ps::<_CMP_GE_OQ>(_mm256_set1_ps(f32::MAX), rcp),
                );
                let factor = _mm256_and_ps(usable, rcp);
                let keep = _mm256_cmp_ps::<_CMP_GT_OQ>(factor, zero);
                let unit = [
                    _mm256_and_ps(keep, _mm256_mul_ps(nx, factor)),
                    _mm256_and_ps(keep, _mm256_mul_ps(ny, factor)),
                    _mm256_and_ps(keep, _mm256_mul_ps(nz, factor)),
                ];
                store_aos(out.as_mut_ptr().add(base).cast(), unit);
            }
        }
        n
    }

    /// The immediate of `_mm256_shuffle_ps` that takes lanes `w, x` of the first operand and
    /// `y, z` of the second, in each half (`_MM_SHUFFLE`, unstable in `std::arch`).
    const fn order(z: i32, y: i32, x: i32, w: i32) -> i32 {
        (z << 6) | (y << 4) | (x << 2) | w
    }

    /// `m`'s entries in every lane, `[column][row]`.
    #[inline(always)]
    unsafe fn columns(m: &Mat4) -> [[__m256; 4]; 4] {
        let m = m.to_cols_array_2d();
        // Safety: as in `eight_at_a_time`.
        let mut out = [[unsafe { _mm256_setzero_ps() }; 4]; 4];
        for c in 0..4 {
            for r in 0..4 {
                out[c][r] = unsafe { _mm256_set1_ps(m[c][r]) };
            }
        }
        out
    }

    /// `bit` in the lanes where distance `d` is not `>= 0` (negative or NaN), as
    /// `clip::outcode` counts a point outside.
    #[inline(always)]
    unsafe fn outside(d: __m256, bit: u8) -> __m256i {
        unsafe {
            let out = _mm256_cmp_ps::<_CMP_NGE_UQ>(d, _mm256_setzero_ps());
            _mm256_and_si256(_mm256_castps_si256(out), _mm256_set1_epi32(bit as i32))
        }
    }

    /// Row `r` of `m * (x, y, z, 1)` as glam's `Mat4 * Vec4` computes it: `((m0 x + m1 y) +
    /// m2 z) + m3`, every operand in glam's place (the first operand's NaN is the one an
    /// x86 sum of two NaNs keeps).
    #[inline(always)]
    unsafe fn transform(m: &[[__m256; 4]; 4], r: usize, x: __m256, y: __m256, z: __m256) -> __m256 {
        unsafe {
            let xy = _mm256_add_ps(_mm256_mul_ps(m[0][r], x), _mm256_mul_ps(m[1][r], y));
            _mm256_add_ps(_mm256_add_ps(xy, _mm256_mul_ps(m[2][r], z)), m[3][r])
        }
    }

    /// Row `r` of glam's `transform_point3`: `m3 + (m2 z + (m1 y + m0 x))`, the same sums as
    /// [`transform`] with glam's operands in glam's places.
    #[inline(always)]
    unsafe fn transform_point(
        m: &[[__m256; 4]; 4],
        r: usize,
        x: __m256,
        y: __m256,
        z: __m256,
    ) -> __m256 {
        unsafe {
            let yx = _mm256_add_ps(_mm256_mul_ps(m[1][r], y), _mm256_mul_ps(m[0][r], x));
            _mm256_add_ps(m[3][r], _mm256_add_ps(_mm256_mul_ps(m[2][r], z), yx))
        }
    }

    /// All ones where `v` is finite.
    #[inline(always)]
    unsafe fn finite(v: __m256) -> __m256 {
        unsafe {
            let magnitude =
                _mm256_and_si256(_mm256_castps_si256(v), _mm256_set1_epi32(0x7fff_ffff));
            _mm256_castsi256_ps(_mm256_cmpgt_epi32(
                _mm256_set1_epi32(0x7f80_0000),
                magnitude,
            ))
        }
    }

    /// `setup::snap` per lane: `v + 0.5` where `v >= 0`, else `v - 0.5`, truncated. The
    /// truncation gives `i32::MIN` where `as i32` would saturate, but no kept lane is out of
    /// range: a vertex inside the guard band (outcode 0) has `|x / w|` within the band, so
    /// `|sx * ONE|` stays below 2^23 or so; the caller masks off the lanes that are not finite.
    #[inline(always)]
    unsafe fn snap(v: __m256) -> __m256i {
        unsafe {
            let bias = _mm256_blendv_ps(
                _mm256_set1_ps(-0.5),
                _mm256_set1_ps(0.5),
                _mm256_cmp_ps::<_CMP_GE_OQ>(v, _mm256_setzero_ps()),
            );
            _mm256_cvttps_epi32(_mm256_add_ps(v, bias))
        }
    }

    /// Eight `Vec3`s from `p` (24 floats) as their x, y and z lanes.
    #[inline(always)]
    unsafe fn load_soa(p: *const f32) -> [__m256; 3] {
        unsafe {
            // x0 y0 z0 x1 | x4 y4 z4 x5, y1 z1 x2 y2 | y5 z5 x6 y6, z2 x3 y3 z3 | z6 x7 y7 z7.
            let m03 = _mm256_loadu2_m128(p.add(12), p);
            let m14 = _mm256_loadu2_m128(p.add(16), p.add(4));
            let m25 = _mm256_loadu2_m128(p.add(20), p.add(8));
            let xy = _mm256_shuffle_ps::<{ order(2, 1, 3, 2) }>(m14, m25);
            let yz = _mm256_shuffle_ps::<{ order(1, 0, 2, 1) }>(m03, m14);
            [
                _mm256_shuffle_ps::<{ order(2, 0, 3, 0) }>(m03, xy),
                _mm256_shuffle_ps::<{ order(3, 1, 2, 0) }>(yz, xy),
                _mm256_shuffle_ps::<{ order(3, 0, 3, 1) }>(yz, m25),
            ]
        }
    }

    /// Lane `i` of each of the four rows, `[a, b, c, d]`, as four consecutive floats at
    /// `p + 4 i`: 32 floats.
    #[inline(always)]
    unsafe fn store_transposed(p: *mut f32, [a, b, c, d]: [__m256; 4]) {
        unsafe {
            let (ab_lo, ab_hi) = (_mm256_unpacklo_ps(a, b), _mm256_unpackhi_ps(a, b));
            let (cd_lo, cd_hi) = (_mm256_unpacklo_ps(c, d), _mm256_unpackhi_ps(c, d));
            // Vertices 0 and 4, 1 and 5, 2 and 6, 3 and 7.
            let v04 = _mm256_shuffle_ps::<{ order(1, 0, 1, 0) }>(ab_lo, cd_lo);
            let v15 = _mm256_shuffle_ps::<{ order(3, 2, 3, 2) }>(ab_lo, cd_lo);
            let v26 = _mm256_shuffle_ps::<{ order(1, 0, 1, 0) }>(ab_hi, cd_hi);
            let v37 = _mm256_shuffle_ps::<{ order(3, 2, 3, 2) }>(ab_hi, cd_hi);
            _mm256_storeu_ps(p, _mm256_permute2f128_ps::<0x20>(v04, v15));
            _mm256_storeu_ps(p.add(8), _mm256_permute2f128_ps::<0x20>(v26, v37));
            _mm256_storeu_ps(p.add(16), _mm256_permute2f128_ps::<0x31>(v04, v15));
            _mm256_storeu_ps(p.add(24), _mm256_permute2f128_ps::<0x31>(v26, v37));
        }
    }

    /// Eight `Vec3`s, lane `i` of `[x, y, z]`, at `p + 3 i`: 24 floats, written as 16-byte
    /// stores in order, each overwriting the one before's fourth float, the last as 8 + 4.
    #[inline(always)]
    unsafe fn store_aos(p: *mut f32, [x, y, z]: [__m256; 3]) {
        unsafe {
            let (xy_lo, xy_hi) = (_mm256_unpacklo_ps(x, y), _mm256_unpackhi_ps(x, y));
            let (zz_lo, zz_hi) = (_mm256_unpacklo_ps(z, z), _mm256_unpackhi_ps(z, z));
            let v04 = _mm256_shuffle_ps::<{ order(1, 0, 1, 0) }>(xy_lo, zz_lo);
            let v15 = _mm256_shuffle_ps::<{ order(3, 2, 3, 2) }>(xy_lo, zz_lo);
            let v26 = _mm256_shuffle_ps::<{ order(1, 0, 1, 0) }>(xy_hi, zz_hi);
            let v37 = _mm256_shuffle_ps::<{ order(3, 2, 3, 2) }>(xy_hi, zz_hi);
            _mm_storeu_ps(p, _mm256_castps256_ps128(v04));
            _mm_storeu_ps(p.add(3), _mm256_castps256_ps128(v15));
            _mm_storeu_ps(p.add(6), _mm256_castps256_ps128(v26));
            _mm_storeu_ps(p.add(9), _mm256_castps256_ps128(v37));
            _mm_storeu_ps(p.add(12), _mm256_extractf128_ps::<1>(v04));
            _mm_storeu_ps(p.add(15), _mm256_extractf128_ps::<1>(v15));
            _mm_storeu_ps(p.add(18), _mm256_extractf128_ps::<1>(v26));
            let last = _mm256_extractf128_ps::<1>(v37);
            _mm_storel_epi64(p.add(21).cast(), _mm_castps_si128(last));
            _mm_store_ss(p.add(23), _mm_movehl_ps(last, last));
        }
    }
}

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
        // One side's colours from normals already transformed.
        let light = |out: &mut [Vec3], eye_n: &[Vec3], sign: f32| {
            for_needed_runs(&mut out[range.clone()], base, needed, |a, b, out| {
                batch::illuminate_points(ctx, material, &eye_p[a..b], &eye_n[a..b], sign, out);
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
                        batch::illuminate_points(ctx, material, &eye_p[a..b], eye_n, 1.0, front);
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
mod tests {
    use super::*;

    #[test]
    fn the_normal_matrix_turns_normals_as_the_inverse_transpose_does() {
        let mut rng = crate::test_rng::Rng(11);
        let mut random = move || rng.range(-1.0, 1.0);
        for case in 0..300 {
            let m = Mat3::from_cols_array(&std::array::from_fn(|_| random()));
            if m.determinant().abs() < 0.05 {
                continue;
            }
            // Every scale, mirrored ones included: the same directions as the inverse
            // transpose, which is still finite at these.
            let scale = [1e-9f32, 1e-3, 1.0, 1e3, 1e9][case % 5];
            let sign = if case % 2 == 0 { 1.0 } else { -1.0 };
            let m = m * (sign * scale);
            let (ours, exact) = (normal_matrix(m), m.inverse().transpose());
            let largest = ours
                .abs()
                .to_cols_array()
                .into_iter()
                .fold(0.0f32, f32::max);
            assert!((largest - 1.0).abs() < 1e-6, "largest entry {largest}");
            for _ in 0..4 {
                let n = Vec3::new(random(), random(), random());
                let (a, b) = ((ours * n).normalize(), (exact * n).normalize());
                assert!(a.dot(b) > 1.0 - 1e-5, "{a} against {b} for {m}");
            }
        }
        // Scales whose determinant overflows or underflows f32 still give normals.
        for scale in [1e-15f32, 1e15] {
            let m = Mat3::from_diagonal(Vec3::new(1.0, 2.0, -3.0)) * scale;
            let n = (normal_matrix(m) * Vec3::new(1.0, 1.0, 1.0)).normalize();
            let want = Vec3::new(1.0, 0.5, -1.0 / 3.0).normalize();
            assert!(n.dot(want) > 1.0 - 1e-6, "{n} at scale {scale}");
        }
        assert_eq!(normal_matrix(Mat3::ZERO), Mat3::ZERO);
    }

    /// Every output of [`transform_positions`] at `level`, as bits, from buffers filled with
    /// other values first (so that an entry left unwritten shows).
    #[allow(clippy::type_complexity)]
    fn transformed(
        level: SimdLevel,
        info: &ObjectInfo,
        eye_from_model: &Mat4,
        viewport: &Viewport,
        positions: &[Vec3],
    ) -> (Vec<u8>, Vec<([i32; 2], u32, u32)>, Vec<[u32; 3]>) {
        let n = positions.len();
        let unwritten = super::super::setup::ScreenVertex {
            xy: [7, 7],
            z: 7.0,
            inv_w: 7.0,
        };
        let (mut code, mut screen, mut eye) =
            (vec![0xff; n], vec![unwritten; n], vec![Vec3::NAN; n]);
        let t = PositionTransforms {
            info,
            eye_from_model,
            viewport,
        };
        let out = PositionOutputs {
            code: &mut code,
            screen: &mut screen,
            eye: &mut eye,
        };
        transform_positions(level, &t, positions, out);
        let screen = screen
            .iter()
            .map(|s| (s.xy, s.z.to_bits(), s.inv_w.to_bits()))
            .collect();
        let eye = eye.iter().map(|p| p.to_array().map(f32::to_bits)).collect();
        (code, screen, eye)
    }

    #[test]
    fn positions_on_the_planes_and_at_infinite_or_zero_w_are_the_same_bits_at_every_level() {
        // A made-up clip matrix with w = 1e38 x and x = y = z = 0: every distance to a plane
        // is w (or 0, exactly on every plane, where x = 0), so the outcode is 0 for x >= 0,
        // yet the projection fails where w overflows to infinity (1 / w = 0) or is 0 (1 / w
        // infinite). Those lanes must come out as the default screen vertex, as `project`'s
        // `None` gives.
        let clip = Mat4::from_cols(
            Vec4::new(0.0, 0.0, 0.0, 1e38),
            Vec4::ZERO,
            Vec4::ZERO,
            Vec4::ZERO,
        );
        let info = ObjectInfo {
            material: 0,
            mirrored: false,
            vertex_base: 0,
            triangle_base: 0,
            clip_from_model: clip,
            eye: Vec4::W,
            normal_from_model: Mat3::IDENTITY,
        };
        let xs = [4.0, 0.0, 1.0, -1.0, 0.5, 8.0, -0.0, 1e-30];
        let positions: Vec<Vec3> = (0..16)
            .map(|k| Vec3::new(xs[k % 8], k as f32, 0.0))
            .collect();
        let viewport = Viewport::new(64, 64);
        let run = |level: SimdLevel| {
            let (code, screen, _) =
                transformed(level, &info, &Mat4::IDENTITY, &viewport, &positions);
            (code, screen)
        };
        let (code, screen) = run(SimdLevel::Scalar);
        // x = 4 and 8: w = inf; x = 0: w = 0, on every plane; both inside, not projected.
        for k in [0, 1, 5] {
            assert_eq!((code[k], screen[k]), (0, ([0, 0], 0, 0)), "vertex {k}");
        }
        // x = 1: w = 1e38, projected; x = -1: behind the eye.
        assert_eq!((code[2], screen[2].2), (0, (1.0f32 / 1e38).to_bits()));
        assert_ne!(code[3], 0);
        for level in SimdLevel::ALL.into_iter().filter(|l| l.is_supported()) {
            assert_eq!(run(level), (code.clone(), screen.clone()), "{level:?}");
        }
    }

    #[test]
    fn eye_normals_are_the_same_bits_at_every_simd_level() {
        let mut rng = crate::test_rng::Rng(7);
        let mut random = move || rng.range(-1.0, 1.0);
        // Unit, tiny, huge and zero normals, 37 of them (not a multiple of any lane count).
        let normals: Vec<Vec3> = (0..37)
            .map(|k| {
                let n = Vec3::new(random(), random(), random());
                match k % 5 {
                    0 => Vec3::ZERO,
                    1 => n * 1e-30,
                    2 => n * 1e30,
                    _ => n.normalize_or_zero(),
                }
            })
            .collect();
        for scale in [Vec3::ONE, Vec3::new(3.0, 0.2, -1.0)] {
            let m = Mat3::from_cols(
                Vec3::new(random(), random(), random()) * scale.x,
                Vec3::new(random(), random(), random()) * scale.y,
                Vec3::new(random(), random(), random()) * scale.z,
            );
            let mut reference = vec![Vec3::NAN; normals.len()];
            eye_normals(SimdLevel::Scalar, &m, &normals, &mut reference);
            assert_eq!(reference[0], Vec3::ZERO);
            assert!((reference[3].length() - 1.0).abs() < 1e-6);
            for level in SimdLevel::ALL.into_iter().filter(|l| l.is_supported()) {
                let mut out = vec![Vec3::NAN; normals.len()];
                eye_normals(level, &m, &normals, &mut out);
                let bits = |v: &[Vec3]| -> Vec<[u32; 3]> {
                    v.iter().map(|n| n.to_array().map(f32::to_bits)).collect()
                };
                assert_eq!(bits(&out), bits(&reference), "{level:?}");
            }
        }
    }

    #[test]
    fn positions_are_the_same_bits_at_every_simd_level() {
        let mut rng = crate::test_rng::Rng(5);
        let mut random = move || rng.range(-4.0, 4.0);
        // Oblique everything, so that every entry of the matrices counts in every sum (with
        // zeros the order of the sums would not show).
        let camera = crate::scene::Camera {
            eye: Vec3::new(1.0, 2.0, 3.0),
            ..Default::default()
        };
        let world_from_model = Mat4::from_scale_rotation_translation(
            Vec3::new(1.0, 0.5, 2.0),
            glam::Quat::from_axis_angle(Vec3::new(1.0, 2.0, -3.0).normalize(), 0.3),
            Vec3::new(0.1, -0.2, 0.3),
        );
        let eye_from_model = camera.eye_from_world() * world_from_model;
        let viewport = Viewport::new(640, 360);
        let info = ObjectInfo {
            material: 0,
            mirrored: false,
            vertex_base: 0,
            triangle_base: 0,
            clip_from_model: camera.clip_from_eye(640.0 / 360.0) * eye_from_model,
            eye: Vec4::W,
            normal_from_model: Mat3::IDENTITY,
        };
        // Around the camera: inside the view, behind the eye, beyond the guard band, at the
        // eye itself (w = 0), and not finite; 203 of them (not a multiple of 8).
        let specials = [
            eye_from_model.inverse().transform_point3(Vec3::ZERO),
            Vec3::NAN,
            Vec3::new(f32::INFINITY, 0.0, 0.0),
            Vec3::new(0.0, f32::NEG_INFINITY, 1.0),
            Vec3::new(1e30, -1e30, 0.0),
            Vec3::new(0.0, 0.0, 2.9),
            Vec3::new(1e-30, 0.0, 0.0),
        ];
        let positions: Vec<Vec3> = (0..203)
            .map(|k| match specials.get(k / 3) {
                Some(&p) if k % 3 == 0 => p,
                _ => Vec3::new(random(), random(), random()),
            })
            .collect();
        let run =
            |level: SimdLevel| transformed(level, &info, &eye_from_model, &viewport, &positions);
        let reference = run(SimdLevel::Scalar);
        // The cases are there: inside and outside (the eye, behind the near plane, among
        // them), and the outside ones have no screen position.
        let (code, screen, _) = &reference;
        assert!(code.iter().filter(|&&c| c == 0).count() > 20);
        assert!(code.iter().filter(|&&c| c != 0).count() > 20);
        assert!(code[0] & super::super::clip::NEAR != 0);
        assert!((0..code.len()).all(|k| code[k] == 0 || screen[k] == ([0, 0], 0, 0)));
        for level in SimdLevel::ALL.into_iter().filter(|l| l.is_supported()) {
            let got = run(level);
            for (k, p) in positions.iter().enumerate() {
                let (a, b) = (
                    (got.0[k], got.1[k], got.2[k]),
                    (reference.0[k], reference.1[k], reference.2[k]),
                );
                assert_eq!(a, b, "{level:?}, vertex {k} at {p}");
            }
        }
    }
}
