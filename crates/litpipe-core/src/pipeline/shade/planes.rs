//! Attribute planes: a set-up triangle's screen-space weights and the values at its corners,
//! folded into one plane per attribute and one for the perspective denominator (Heckbert and
//! Moreton 1991), built once per triangle and tile and evaluated one pixel or many at a time.

use crate::lanes::{Real, V3};
use crate::pipeline::setup::{self, Chunk, TriSetup};
use crate::pipeline::viewport;
use crate::scene::Interpolation;
use glam::{Vec3, Vec4};

/// Where a set-up triangle's corner values come from: vertex-stream indices and, for a
/// clipped triangle, the weights of those vertices at each of its corners.
#[derive(Clone, Copy)]
pub(super) struct Corners<'a> {
    pub(super) vertices: [usize; 3],
    bary: Option<&'a [Vec3; 3]>,
}

impl<'a> Corners<'a> {
    #[inline]
    pub(super) fn of(chunk: &'a Chunk, tri: &TriSetup) -> Self {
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
    pub(super) fn values(&self, attribute: &[Vec3]) -> [Vec3; 3] {
        let v = self.vertices.map(|i| attribute[i]);
        match self.bary {
            None => v,
            Some(bary) => bary.map(|b| b.x * v[0] + b.y * v[1] + b.z * v[2]),
        }
    }

    /// The weights of `self.vertices` at a point with corner weights `w`.
    #[inline]
    pub(super) fn weights(&self, w: Vec3) -> Vec3 {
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
    pub(super) origin: [i32; 2],
    l0: Vec3,
    ldx: Vec3,
    ldy: Vec3,
    inv_w: Vec3,
    pub(super) perspective: bool,
}

impl WeightPlanes {
    #[inline(always)]
    pub(crate) fn new(tri: &TriSetup, interpolation: Interpolation) -> Self {
        let origin = tri.origin();
        let scale = tri.inv_area2 as f64;
        let at = |e: &setup::Edge| (e.at_pixel(origin[0], origin[1]) as f64 * scale) as f32;
        // A pixel's step, `(256 d) scale`, as `d (256 scale)`: both products are exact
        // scalings by 2^8 of `d scale`, so the two round alike, and the six steps go as one
        // multiplication per lane.
        let pixel_scale = scale * viewport::ONE as f64;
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
    pub(super) fn over_w(&self) -> [Vec3; 3] {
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
    pub(super) c0: [f32; K],
    pub(super) cdx: [f32; K],
    pub(super) cdy: [f32; K],
    /// `d0, ddx, ddy`.
    pub(super) den: [f32; 3],
    pub(super) perspective: bool,
}

impl<const K: usize> Planes<K> {
    /// The planes of `values`, the attributes at the set-up triangle's three corners.
    #[inline(always)]
    pub(super) fn new(tri: &TriSetup, interpolation: Interpolation, values: [[f32; K]; 3]) -> Self {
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
    pub(super) const UNUSED: Self = Planes {
        origin: [0, 0],
        c0: [0.0; K],
        cdx: [0.0; K],
        cdy: [0.0; K],
        den: [1.0, 0.0, 0.0],
        perspective: false,
    };

    /// Pixel `(x, y)`'s offsets from the planes' origin, as every interpolation takes them.
    #[inline(always)]
    pub(super) fn offsets(&self, x: i32, y: i32) -> (f32, f32) {
        ((x - self.origin[0]) as f32, (y - self.origin[1]) as f32)
    }

    /// The planes in every lane.
    #[inline(always)]
    pub(super) fn splat<R: Real>(&self) -> LanePlanes<R, K> {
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

impl Planes<3> {
    /// A colour of exactly 1 at every pixel through [`LanePlanes::surface_color`], `(1 + 0 dx +
    /// 0 dy) / (1 + 0 dx + 0 dy)` for any finite offsets: the vertex colour of an object without
    /// one in a pass that carries colours, so that its `Oa` and `Od` times it are `Oa` and `Od`
    /// bit for bit, as without the factor.
    pub(super) const WHITE: Self = Planes {
        origin: [0, 0],
        c0: [1.0; 3],
        cdx: [0.0; 3],
        cdy: [0.0; 3],
        den: [1.0, 0.0, 0.0],
        perspective: false,
    };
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
pub(super) fn blend4(v: [Vec4; 3], s: Vec3) -> Vec4 {
    v[0] * s.x + v[1] * s.y + v[2] * s.z
}

/// A triangle's attribute planes per lane (see [`Planes`]). Each lane may hold a different
/// triangle.
pub(super) struct LanePlanes<R, const K: usize> {
    pub(super) c0: [R; K],
    pub(super) cdx: [R; K],
    pub(super) cdy: [R; K],
    pub(super) den: [R; 3],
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
    pub(super) fn position_normal(&self, dx: R, dy: R, perspective: bool) -> (V3<R>, V3<R>) {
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
    pub(super) fn color(&self, dx: R, dy: R, perspective: bool) -> V3<R> {
        let ([x, y, z], inv) = self.at(dx, dy, perspective);
        V3 { x, y, z } * inv
    }
}

impl<R: Real> LanePlanes<R, 3> {
    /// Phong: the vertex colour, the numerators divided by the denominator in either
    /// interpolation (a division rather than a product with its reciprocal, so that a colour of
    /// 1 at every corner is exactly 1 at every pixel: the numerators are then the
    /// denominator's own operations).
    #[inline(always)]
    pub(super) fn surface_color(&self, dx: R, dy: R) -> V3<R> {
        let ([x, y, z], _) = self.at(dx, dy, false);
        let den = self.den[0] + self.den[1] * dx + self.den[2] * dy;
        V3 { x, y, z } / den
    }
}

/// A set-up triangle's screen-space weights per lane (see [`WeightPlanes`]): the weights at
/// its bounding box's corner, their steps in x and y, and `1 / w` at its corners.
pub(super) struct LaneWeights<R> {
    l0: V3<R>,
    ldx: V3<R>,
    ldy: V3<R>,
    inv_w: V3<R>,
}

impl<R: Real> LaneWeights<R> {
    /// The weights of the triangle's vertices at offsets `dx, dy` from the bounding box's
    /// corner, normalised: `b_i` of the module's introduction.
    #[inline(always)]
    pub(super) fn at(&self, dx: R, dy: R, perspective: bool) -> V3<R> {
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
    pub(super) fn offsets(&self, x: i32, y: i32) -> (f32, f32) {
        ((x - self.origin[0]) as f32, (y - self.origin[1]) as f32)
    }

    /// The planes in every lane.
    #[inline(always)]
    pub(super) fn splat<R: Real>(&self) -> LaneWeights<R> {
        LaneWeights {
            l0: V3::splat(self.l0),
            ldx: V3::splat(self.ldx),
            ldy: V3::splat(self.ldy),
            inv_w: V3::splat(self.inv_w),
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::pipeline::viewport;

    #[test]
    fn a_pixel_step_scales_alike_before_or_after_the_product() {
        // `WeightPlanes::new` takes `(256 d) s` as `d (256 s)`: exact scalings by 2^8 of the
        // same product, for every edge step inside the guard band and every area.
        let mut rng = crate::test_rng::Rng(11);
        let one = viewport::ONE as f64;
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
}
