//! The illumination equation over arrays of points, at the frame's SIMD level: per vertex for
//! Gouraud shading (stage 1, [`illuminate_points`]) and, with the helpers here, per triangle
//! for flat shading (stage 3, `setup::flat_colors`), with the centroids and face normals
//! computed the same way ([`centroid_and_normal`]). It uses no stage's types: the vertex and
//! setup stages both call it.
//!
//! Every level evaluates [`illuminate_lanes`], the one equation, with the same operations per
//! lane, so every level gives the same colours bit for bit; `SimdLevel::Scalar` goes one point
//! at a time and is the reference.

use super::frame::{FrameContext, SimdLevel};
#[cfg(target_arch = "x86_64")]
use crate::lanes::Avx2x16;
use crate::lanes::{Lanes, Real, V3, Wide};
use crate::lighting::{LaneMaterial, Tint, illuminate_lanes, illuminate_tinted};
use crate::scene::Material;
use glam::Vec3;

/// Writes the unclamped intensity at eye-space points `p` with unit normals `n` (times
/// `sign`) and, for a mesh with vertex colours, colours `colors` into `out`; the slices have
/// the same length. Points without colours take the equation without the factor (not a
/// multiplication by 1).
pub(crate) fn illuminate_points(
    ctx: &FrameContext,
    material: &Material,
    p: &[Vec3],
    n: &[Vec3],
    colors: Option<&[Vec3]>,
    sign: f32,
    out: &mut [Vec3],
) {
    debug_assert!(p.len() == out.len() && n.len() == out.len());
    match colors {
        None => points_at_level::<false>(ctx, material, p, n, &[], sign, out),
        Some(c) => {
            debug_assert!(c.len() == out.len());
            points_at_level::<true>(ctx, material, p, n, c, sign, out)
        }
    }
}

/// [`illuminate_points`] at the frame's SIMD level, with colours `c` if `COLORED`.
#[inline(always)]
fn points_at_level<const COLORED: bool>(
    ctx: &FrameContext,
    material: &Material,
    p: &[Vec3],
    n: &[Vec3],
    c: &[Vec3],
    sign: f32,
    out: &mut [Vec3],
) {
    match ctx.simd {
        SimdLevel::Scalar => {
            let (ambient, lights, model) = (ctx.ambient, &ctx.lights, &ctx.model);
            let none = |_, _, _| {};
            for (k, out) in out.iter_mut().enumerate() {
                let (p, n) = (p[k], sign * n[k]);
                *out = if COLORED {
                    illuminate_tinted(p, n, material, c[k], ambient, lights, model, none)
                } else {
                    illuminate_tinted(p, n, material, (), ambient, lights, model, none)
                }
                .total();
            }
        }
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx512 => {
            // Safety: a renderer only selects a level its CPU supports (`SimdLevel::is_supported`).
            unsafe {
                match COLORED {
                    false => points_avx512(ctx, material, p, n, sign, out),
                    true => points_colored_avx512(ctx, material, p, n, c, sign, out),
                }
            }
        }
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx2 => {
            // Safety: as above.
            unsafe {
                match COLORED {
                    false => points_avx2(ctx, material, p, n, sign, out),
                    true => points_colored_avx2(ctx, material, p, n, c, sign, out),
                }
            }
        }
        _ => points::<Lanes<8>, 8, COLORED>(ctx, material, p, n, c, sign, out),
    }
}

simd_fns! {
    fn (points_avx2, points_avx512)(
        ctx: &FrameContext,
        material: &Material,
        p: &[Vec3],
        n: &[Vec3],
        sign: f32,
        out: &mut [Vec3],
    ) {
        avx2: points::<Avx2x16, 16, false>(ctx, material, p, n, &[], sign, out),
        avx512: points::<Lanes<16>, 16, false>(ctx, material, p, n, &[], sign, out),
    }
}

simd_fns! {
    fn (points_colored_avx2, points_colored_avx512)(
        ctx: &FrameContext,
        material: &Material,
        p: &[Vec3],
        n: &[Vec3],
        c: &[Vec3],
        sign: f32,
        out: &mut [Vec3],
    ) {
        avx2: points::<Avx2x16, 16, true>(ctx, material, p, n, c, sign, out),
        avx512: points::<Lanes<16>, 16, true>(ctx, material, p, n, c, sign, out),
    }
}

/// `N` points at a time; the last group repeats its last point in the unused lanes.
#[inline(always)]
fn points<W: Wide<N>, const N: usize, const COLORED: bool>(
    ctx: &FrameContext,
    material: &Material,
    p: &[Vec3],
    n: &[Vec3],
    c: &[Vec3],
    sign: f32,
    out: &mut [Vec3],
) {
    let m = material_splat::<W>(material);
    for base in (0..out.len()).step_by(N) {
        let len = (out.len() - base).min(N);
        let at = |i: usize| base + i.min(len - 1);
        // Loops rather than `array::from_fn`, which does not inline into the SIMD functions.
        let gather = |v: &[Vec3], s: f32| {
            let mut r = V3::<Lanes<N>>::default();
            for i in 0..N {
                let q = v[at(i)];
                (r.x.0[i], r.y.0[i], r.z.0[i]) = (s * q.x, s * q.y, s * q.z);
            }
            r
        };
        let (p, n) = (wide3(gather(p, 1.0)), wide3(gather(n, sign)));
        let out = &mut out[base..base + len];
        if COLORED {
            light_into(ctx, p, n, &m, wide3::<W, N>(gather(c, 1.0)), out);
        } else {
            light_into(ctx, p, n, &m, (), out);
        }
    }
}

/// Flat shading's point and normal of a triangle with eye-space corners `p`: the centroid and
/// the unit face normal `(B - A) x (C - A)` times `sign` (-1 for mirrored objects and for back
/// faces lit two-sided), one triangle per lane. The one computation for the colour
/// (`setup::flat_colors`), the term images and the normal image.
#[inline(always)]
pub(crate) fn centroid_and_normal<R: Real>(p: &[V3<R>; 3], sign: R) -> (V3<R>, V3<R>) {
    let n = unit_or_zero(cross(p[1] - p[0], p[2] - p[0])) * sign;
    ((p[0] + p[1] + p[2]) / R::splat(3.0), n)
}

/// The equation at `N` points with surface colours `color` (`()` for none); the first
/// `out.len()` lanes go to `out`.
#[inline(always)]
pub(crate) fn light_into<W: Wide<N>, const N: usize>(
    ctx: &FrameContext,
    p: V3<W>,
    n: V3<W>,
    m: &LaneMaterial<W>,
    color: impl Tint<W>,
    out: &mut [Vec3],
) {
    let (lights, model) = (&ctx.lights, &ctx.model);
    let c = illuminate_lanes(p, n, m, color, ctx.ambient, lights, model, |_, _, _| {}).total();
    let [x, y, z] = [c.x.to_array(), c.y.to_array(), c.z.to_array()];
    for (lane, out) in out.iter_mut().enumerate() {
        *out = Vec3::new(x[lane], y[lane], z[lane]);
    }
}

/// Array lanes as the level's lane type.
#[inline(always)]
pub(crate) fn wide3<W: Wide<N>, const N: usize>(v: V3<Lanes<N>>) -> V3<W> {
    V3 {
        x: W::from_array(v.x.0),
        y: W::from_array(v.y.0),
        z: W::from_array(v.z.0),
    }
}

/// `a x b` per lane, in glam's order of operations.
#[inline(always)]
fn cross<R: Real>(a: V3<R>, b: V3<R>) -> V3<R> {
    V3 {
        x: a.y * b.z - b.y * a.z,
        y: a.z * b.x - b.z * a.x,
        z: a.x * b.y - b.x * a.y,
    }
}

/// `v` at unit length as glam's `normalize_or_zero` computes it: `v * (1 / |v|)` where that
/// factor is positive and finite, `+0` elsewhere (not `v * 0`, whose zeros keep the signs of
/// `v`).
#[inline(always)]
pub(crate) fn unit_or_zero<R: Real>(v: V3<R>) -> V3<R> {
    let rcp = R::splat(1.0) / v.dot(v).sqrt();
    let factor = R::where_ge(R::splat(f32::MAX), rcp, R::where_positive(rcp, rcp));
    V3 {
        x: R::where_positive(factor, v.x * factor),
        y: R::where_positive(factor, v.y * factor),
        z: R::where_positive(factor, v.z * factor),
    }
}

/// One material in every lane.
#[inline(always)]
pub(crate) fn material_splat<R: Real>(m: &Material) -> LaneMaterial<R> {
    LaneMaterial {
        ambient_color: V3::splat(m.ambient_color),
        diffuse_color: V3::splat(m.diffuse_color),
        specular_color: V3::splat(m.specular_color),
        emission: V3::splat(m.emission),
        ka: R::splat(m.ka),
        kd: R::splat(m.kd),
        ks: R::splat(m.ks),
        shininess: R::splat(m.shininess),
    }
}

/// Material `ids[i]` in lane `i`.
#[inline(always)]
pub(crate) fn material_gather<W: Wide<N>, const N: usize>(
    ctx: &FrameContext,
    ids: &[u32],
) -> LaneMaterial<W> {
    let each = |f: &dyn Fn(&Material) -> f32| {
        W::from_array(std::array::from_fn(|i| f(&ctx.materials[ids[i] as usize])))
    };
    let v3 = |f: &dyn Fn(&Material) -> Vec3| V3 {
        x: each(&|m| f(m).x),
        y: each(&|m| f(m).y),
        z: each(&|m| f(m).z),
    };
    LaneMaterial {
        ambient_color: v3(&|m| m.ambient_color),
        diffuse_color: v3(&|m| m.diffuse_color),
        specular_color: v3(&|m| m.specular_color),
        emission: v3(&|m| m.emission),
        ka: each(&|m| m.ka),
        kd: each(&|m| m.kd),
        ks: each(&|m| m.ks),
        shininess: each(&|m| m.shininess),
    }
}
