//! The illumination equation over arrays of points, at the frame's SIMD level: per vertex for
//! Gouraud shading (stage 1) and per triangle for flat shading (stage 3).
//!
//! Every level evaluates [`illuminate_lanes`], the one equation, with the same operations per
//! lane, so every level gives the same colours bit for bit; `SimdLevel::Scalar` goes one point
//! at a time and is the reference.

use super::{FrameContext, SimdLevel};
use crate::lanes::{Lanes, V3};
use crate::lighting::{LaneMaterial, illuminate, illuminate_lanes};
use crate::scene::Material;
use glam::Vec3;

/// Where each point's material comes from.
#[derive(Clone, Copy)]
pub(crate) enum Materials<'a> {
    /// One material for every point.
    One(&'a Material),
    /// An index into `FrameContext::materials` per point.
    PerPoint(&'a [u32]),
}

/// Writes the unclamped intensity at eye-space points `p` with unit normals `n` (times
/// `sign`) into `out`; the three slices have the same length.
pub(crate) fn illuminate_points(
    ctx: &FrameContext,
    materials: Materials,
    p: &[Vec3],
    n: &[Vec3],
    sign: f32,
    out: &mut [Vec3],
) {
    debug_assert!(p.len() == out.len() && n.len() == out.len());
    match ctx.simd {
        SimdLevel::Scalar => {
            for (k, out) in out.iter_mut().enumerate() {
                let m = match materials {
                    Materials::One(m) => m,
                    Materials::PerPoint(ids) => &ctx.materials[ids[k] as usize],
                };
                *out = illuminate(p[k], sign * n[k], m, ctx.ambient, &ctx.lights, &ctx.model);
            }
        }
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx512 => {
            // Safety: a renderer only selects a level its CPU supports (`SimdLevel::is_supported`).
            unsafe { points_avx512(ctx, materials, p, n, sign, out) }
        }
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx2 => {
            // Safety: as above.
            unsafe { points_avx2(ctx, materials, p, n, sign, out) }
        }
        _ => points::<8>(ctx, materials, p, n, sign, out),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn points_avx512(
    ctx: &FrameContext,
    materials: Materials,
    p: &[Vec3],
    n: &[Vec3],
    sign: f32,
    out: &mut [Vec3],
) {
    points::<16>(ctx, materials, p, n, sign, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn points_avx2(
    ctx: &FrameContext,
    materials: Materials,
    p: &[Vec3],
    n: &[Vec3],
    sign: f32,
    out: &mut [Vec3],
) {
    points::<16>(ctx, materials, p, n, sign, out)
}

/// `N` points at a time; the last group repeats its last point in the unused lanes.
#[inline(always)]
fn points<const N: usize>(
    ctx: &FrameContext,
    materials: Materials,
    p: &[Vec3],
    n: &[Vec3],
    sign: f32,
    out: &mut [Vec3],
) {
    let one = match materials {
        Materials::One(m) => Some(material_splat::<N>(m)),
        Materials::PerPoint(_) => None,
    };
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
        let gathered;
        let m = match (&one, materials) {
            (Some(m), _) => m,
            (None, Materials::PerPoint(ids)) => {
                let ids: [u32; N] = std::array::from_fn(|i| ids[at(i)]);
                gathered = if ids.iter().all(|&id| id == ids[0]) {
                    material_splat::<N>(&ctx.materials[ids[0] as usize])
                } else {
                    material_gather::<N>(ctx, &ids)
                };
                &gathered
            }
            (None, Materials::One(_)) => unreachable!("splatted above"),
        };
        let c = illuminate_lanes(
            gather(p, 1.0),
            gather(n, sign),
            m,
            ctx.ambient,
            &ctx.lights,
            &ctx.model,
            |_, _, _| {},
        )
        .total();
        for (lane, out) in out[base..base + len].iter_mut().enumerate() {
            *out = c.lane(lane);
        }
    }
}

/// One material in every lane.
#[inline(always)]
pub(crate) fn material_splat<const N: usize>(m: &Material) -> LaneMaterial<Lanes<N>> {
    LaneMaterial {
        ambient_color: V3::splat(m.ambient_color),
        diffuse_color: V3::splat(m.diffuse_color),
        specular_color: V3::splat(m.specular_color),
        emission: V3::splat(m.emission),
        ka: Lanes::<N>([m.ka; N]),
        kd: Lanes::<N>([m.kd; N]),
        ks: Lanes::<N>([m.ks; N]),
        shininess: Lanes::<N>([m.shininess; N]),
    }
}

/// Material `ids[i]` in lane `i`.
#[inline(always)]
pub(crate) fn material_gather<const N: usize>(
    ctx: &FrameContext,
    ids: &[u32],
) -> LaneMaterial<Lanes<N>> {
    let each = |f: &dyn Fn(&Material) -> f32| {
        Lanes::<N>(std::array::from_fn(|i| f(&ctx.materials[ids[i] as usize])))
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
