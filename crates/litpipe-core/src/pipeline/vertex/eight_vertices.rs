//! [`transform_positions`](super::transform_positions) eight vertices at a time in AVX
//! registers, with the scalar loop's operations in its order per lane: glam's `Mat4 * Vec4`
//! (`((X x + Y y) + Z z) + W`, the last times `w = 1`, which is exact) and `transform_point3`
//! (the same sums), `viewport::outcode` (outside where a distance is NaN or negative) and
//! `viewport::project` (the divide, the viewport, `snap`, and the default where a result is
//! not finite or `1 / w <= 0`).
//!
//! The vertices are loaded three registers at a time and shuffled into x, y and z registers
//! (Intel's "3D vector normalization using 256-bit AVX", 2012); the screen vertices go out by
//! a 4 x 8 transpose and the eye positions as overlapping 16-byte stores. Eight vertices at a
//! time measured slower in an earlier version that gathered them one lane at a time.

use super::super::viewport::{self, ONE};
use super::{PositionOutputs, PositionTransforms};
use glam::{Mat3, Mat4, Vec3};
use std::arch::x86_64::*;

// The loads and stores below assume these layouts: glam's `Vec3` as three packed floats
// (not `Vec3A`), and a screen vertex as four 4-byte fields.
const _: () = assert!(size_of::<Vec3>() == 12 && align_of::<Vec3>() == 4);
const _: () = assert!(size_of::<super::super::viewport::ScreenVertex>() == 16);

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
            // `viewport::outcode`: a bit per plane whose distance is not >= 0.
            let gxw = _mm256_mul_ps(guard[0], cw);
            let gyw = _mm256_mul_ps(guard[1], cw);
            let near_far = _mm256_or_si256(
                outside(_mm256_add_ps(cz, cw), viewport::NEAR),
                outside(_mm256_sub_ps(cw, cz), viewport::FAR),
            );
            let left_right = _mm256_or_si256(
                outside(_mm256_add_ps(gxw, cx), viewport::LEFT),
                outside(_mm256_sub_ps(gxw, cx), viewport::RIGHT),
            );
            let bottom_top = _mm256_or_si256(
                outside(_mm256_add_ps(gyw, cy), viewport::BOTTOM),
                outside(_mm256_sub_ps(gyw, cy), viewport::TOP),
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

            // `viewport::project`, for every lane; kept where the outcode is 0 and the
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
/// `viewport::outcode` counts a point outside.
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
        let magnitude = _mm256_and_si256(_mm256_castps_si256(v), _mm256_set1_epi32(0x7fff_ffff));
        _mm256_castsi256_ps(_mm256_cmpgt_epi32(
            _mm256_set1_epi32(0x7f80_0000),
            magnitude,
        ))
    }
}

/// `viewport::snap` per lane: `v + 0.5` where `v >= 0`, else `v - 0.5`, truncated. The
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
