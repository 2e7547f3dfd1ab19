//! Flat shading's colours, in setup: the equation once per kept triangle at its centroid with
//! its face normal (the lecture's flat shading, not OpenGL's provoking vertex), many
//! triangles at a time at the frame's SIMD level, with `batch`'s lane helpers.

use super::TriSetup;
#[cfg(target_arch = "x86_64")]
use crate::lanes::Avx2x16;
use crate::lanes::{Lanes, V3, Wide};
use crate::pipeline::batch::{
    centroid_and_normal, light_into, material_gather, material_splat, wide3,
};
use crate::pipeline::frame::{FrameContext, SimdLevel};
use crate::pipeline::vertex::{ObjectInfo, VertexStream};
use glam::Vec3;

/// Flat shading: each triangle's unclamped colour, the equation once at its centroid with its
/// face normal `(B - A) x (C - A)` of the eye-space corners, unit length (flipped for mirrored
/// objects and for back faces lit two-sided), into `out` (resized to `tris`). Every level runs
/// [`flat_lanes`], with one lane for `SimdLevel::Scalar`. With vertex colours (`colors`, the
/// stream's, empty when no object has them) `Oa` and `Od` are multiplied by the mean of the
/// triangle's three ([`mean_color`]); without, the equation has no colour factor at all.
pub(super) fn flat_colors(
    ctx: &FrameContext,
    tris: &[TriSetup],
    objects: &[ObjectInfo],
    eye_position: &[Vec3],
    colors: &[Vec3],
    out: &mut Vec<Vec3>,
) {
    out.clear();
    out.resize(tris.len(), Vec3::ZERO);
    let f = FlatInputs {
        ctx,
        tris,
        objects,
        eye_position,
        colors,
    };
    match (ctx.simd, colors.is_empty()) {
        (SimdLevel::Scalar, true) => flat_lanes::<Lanes<1>, 1, false>(&f, out),
        (SimdLevel::Scalar, false) => flat_lanes::<Lanes<1>, 1, true>(&f, out),
        #[cfg(target_arch = "x86_64")]
        (SimdLevel::Avx512, true) => {
            // Safety: a renderer only selects a level its CPU supports (`SimdLevel::is_supported`).
            unsafe { flat_avx512(&f, out) }
        }
        #[cfg(target_arch = "x86_64")]
        (SimdLevel::Avx512, false) => {
            // Safety: as above.
            unsafe { flat_colored_avx512(&f, out) }
        }
        #[cfg(target_arch = "x86_64")]
        (SimdLevel::Avx2, true) => {
            // Safety: as above.
            unsafe { flat_avx2(&f, out) }
        }
        #[cfg(target_arch = "x86_64")]
        (SimdLevel::Avx2, false) => {
            // Safety: as above.
            unsafe { flat_colored_avx2(&f, out) }
        }
        (_, true) => flat_lanes::<Lanes<8>, 8, false>(&f, out),
        (_, false) => flat_lanes::<Lanes<8>, 8, true>(&f, out),
    }
}

/// Flat shading's surface colour: the mean of the triangle's three vertex colours (of the
/// original triangle's corners `corners`, stream indices), the one computation for the colour
/// and the term images.
#[inline(always)]
pub(super) fn mean_color(colors: &[Vec3], corners: [u32; 3]) -> Vec3 {
    let [a, b, c] = corners.map(|v| colors[v as usize]);
    (a + b + c) / 3.0
}

/// What [`flat_colors`] reads.
struct FlatInputs<'a> {
    ctx: &'a FrameContext,
    tris: &'a [TriSetup],
    objects: &'a [ObjectInfo],
    eye_position: &'a [Vec3],
    colors: &'a [Vec3],
}

simd_fns! {
    fn (flat_avx2, flat_avx512)(f: &FlatInputs, out: &mut [Vec3]) {
        avx2: flat_lanes::<Avx2x16, 16, false>(f, out),
        avx512: flat_lanes::<Lanes<16>, 16, false>(f, out),
    }
}

simd_fns! {
    fn (flat_colored_avx2, flat_colored_avx512)(f: &FlatInputs, out: &mut [Vec3]) {
        avx2: flat_lanes::<Avx2x16, 16, true>(f, out),
        avx512: flat_lanes::<Lanes<16>, 16, true>(f, out),
    }
}

/// [`flat_colors`], `N` triangles at a time; the last group repeats its last triangle. With
/// `COLORED`, each lane's mean vertex colour multiplies `Oa` and `Od`.
#[inline(always)]
fn flat_lanes<W: Wide<N>, const N: usize, const COLORED: bool>(f: &FlatInputs, out: &mut [Vec3]) {
    let ctx = f.ctx;
    let two_sided = ctx.settings.two_sided;
    for base in (0..f.tris.len()).step_by(N) {
        let len = (f.tris.len() - base).min(N);
        let mut p = [V3::<Lanes<N>>::default(); 3];
        let mut sign = Lanes::<N>([1.0; N]);
        let mut ids = [0u32; N];
        let mut color = V3::<Lanes<N>>::default();
        #[allow(clippy::needless_range_loop)] // Lane i of several arrays.
        for i in 0..N {
            let tri = &f.tris[base + i.min(len - 1)];
            for (corner, &v) in p.iter_mut().zip(&tri.corners) {
                let q = f.eye_position[v as usize];
                (corner.x.0[i], corner.y.0[i], corner.z.0[i]) = (q.x, q.y, q.z);
            }
            let object = f.objects[tri.object as usize];
            // (B - A) x (C - A) is the inverse-transpose normal up to the sign of the
            // model-view determinant.
            let flip = object.mirrored != (tri.back_facing() && two_sided);
            sign.0[i] = if flip { -1.0 } else { 1.0 };
            ids[i] = object.material;
            if COLORED {
                let c = mean_color(f.colors, tri.corners);
                (color.x.0[i], color.y.0[i], color.z.0[i]) = (c.x, c.y, c.z);
            }
        }
        let (centroid, n) = centroid_and_normal(
            &[wide3(p[0]), wide3(p[1]), wide3(p[2])],
            W::from_array(sign.0),
        );
        let m = if ids.iter().fold(true, |same, &id| same & (id == ids[0])) {
            material_splat::<W>(&ctx.materials[ids[0] as usize])
        } else {
            material_gather::<W, N>(ctx, &ids)
        };
        let out = &mut out[base..base + len];
        if COLORED {
            light_into(ctx, centroid, n, &m, wide3::<W, N>(color), out);
        } else {
            light_into(ctx, centroid, n, &m, (), out);
        }
    }
}

/// Flat shading with term images: the centroid and the face normal of `tri`'s eye-space
/// corners, as [`flat_colors`] computes them for the colour.
pub(super) fn flat_geometry(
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
    let (centroid, n) = centroid_and_normal(&p, if flip { -1.0 } else { 1.0 });
    (centroid.into(), n.into())
}
