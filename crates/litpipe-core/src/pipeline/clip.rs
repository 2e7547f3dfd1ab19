//! Stage 2, clipping in homogeneous clip space (Sutherland and Hodgman 1974).
//!
//! A clip-space point `(x, y, z, w)` is inside the view volume when `-w <= z <= w` (OpenGL's
//! depth range) and inside the guard band when `|x| <= g_x w` and `|y| <= g_y w`. The guard
//! band is wider than the viewport: triangles that poke out of the viewport but stay inside the
//! guard band are not clipped, the rasterizer's bounding box simply stops at the viewport. Only
//! triangles that cross the near or far plane or leave the guard band are cut, which keeps
//! every snapped coordinate small enough for exact integer edge functions (see `setup`).
//!
//! Clipped vertices carry their barycentric coordinates with respect to the original triangle,
//! so attributes are always interpolated from the original three vertices.
//!
//! Watertightness: a new vertex on an edge shared by two triangles must come out bit-identical
//! in both. Each edge is therefore intersected from its endpoints in a canonical order (by their
//! bit patterns), never in the order the polygon happens to walk it.

use super::viewport::{PLANES, distance};
use glam::{Vec2, Vec3, Vec4};

/// A vertex of a clipped polygon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ClipVertex {
    /// Clip-space position.
    pub position: Vec4,
    /// Weights of the original triangle's three vertices.
    pub bary: Vec3,
}

/// The largest polygon one plane can add a vertex to: 3 + 6.
const MAX_POLYGON: usize = 9;
/// The most triangles a clipped triangle fans into.
pub(crate) const MAX_CLIPPED_TRIANGLES: usize = MAX_POLYGON - 2;

/// The point where the edge `a`-`b` crosses `plane`, computed the same way whichever way
/// round the edge is given.
#[inline]
fn intersect(a: ClipVertex, b: ClipVertex, plane: u8, guard: Vec2) -> ClipVertex {
    let key = |v: &ClipVertex| v.position.to_array().map(f32::to_bits);
    let (p, q) = if key(&a) <= key(&b) { (a, b) } else { (b, a) };
    let dp = distance(p.position, plane, guard);
    let dq = distance(q.position, plane, guard);
    let t = dp / (dp - dq);
    ClipVertex {
        position: p.position + t * (q.position - p.position),
        bary: p.bary + t * (q.bary - p.bary),
    }
}

/// The result of clipping one triangle: a fan of at most [`MAX_CLIPPED_TRIANGLES`] triangles.
pub(crate) struct Clipped {
    polygon: [ClipVertex; MAX_POLYGON],
    len: usize,
}

impl Clipped {
    /// The triangles of the fan, in order.
    pub fn triangles(&self) -> impl Iterator<Item = [ClipVertex; 3]> + '_ {
        (1..self.len.saturating_sub(1))
            .map(|k| [self.polygon[0], self.polygon[k], self.polygon[k + 1]])
    }
}

/// Clips triangle `v` (with outcodes `codes`, not all zero and sharing no bit) against every
/// plane one of its vertices is outside of.
pub(crate) fn clip_triangle(v: [Vec4; 3], codes: [u8; 3], guard: Vec2) -> Clipped {
    let corner = |k: usize| ClipVertex {
        position: v[k],
        bary: Vec3::AXES[k],
    };
    let mut poly = [corner(0); MAX_POLYGON];
    poly[1] = corner(1);
    poly[2] = corner(2);
    let mut len = 3;
    let mut scratch = [corner(0); MAX_POLYGON];
    let any = codes[0] | codes[1] | codes[2];
    for plane in PLANES {
        if any & plane == 0 {
            continue;
        }
        let mut out = 0;
        for i in 0..len {
            let a = poly[i];
            let b = poly[(i + 1) % len];
            let da = distance(a.position, plane, guard);
            let db = distance(b.position, plane, guard);
            let a_in = da >= 0.0;
            let b_in = db >= 0.0;
            if a_in {
                scratch[out] = a;
                out += 1;
            }
            if a_in != b_in && out < MAX_POLYGON {
                scratch[out] = intersect(a, b, plane, guard);
                out += 1;
            }
        }
        poly[..out].copy_from_slice(&scratch[..out]);
        len = out;
        if len < 3 {
            len = 0;
            break;
        }
    }
    Clipped { polygon: poly, len }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::viewport::outcode;

    const G: Vec2 = Vec2::new(4.0, 4.0);

    #[test]
    fn near_clip_keeps_the_part_in_front_and_every_vertex_inside() {
        // One vertex behind the near plane (z < -w).
        let v = [
            Vec4::new(0.0, 0.0, 0.5, 1.0),
            Vec4::new(1.0, 0.0, 0.5, 1.0),
            Vec4::new(0.0, 1.0, -3.0, 1.0),
        ];
        let codes = v.map(|p| outcode(p, G));
        let clipped = clip_triangle(v, codes, G);
        let tris: Vec<_> = clipped.triangles().collect();
        assert_eq!(tris.len(), 2, "a quad");
        for t in &tris {
            for cv in t {
                assert!(cv.position.z + cv.position.w >= -1e-6);
                // Barycentrics reproduce the position from the original corners.
                let p = cv.bary.x * v[0] + cv.bary.y * v[1] + cv.bary.z * v[2];
                assert!((p - cv.position).length() < 1e-5);
                assert!((cv.bary.element_sum() - 1.0).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn shared_edge_intersections_are_bit_identical() {
        let a = Vec4::new(0.3, 0.1, 0.7, 1.0);
        let b = Vec4::new(-0.2, 0.9, -5.0, 1.0);
        let c1 = Vec4::new(0.9, 0.9, 0.2, 1.0);
        let c2 = Vec4::new(-0.9, -0.4, 0.1, 1.0);
        // Triangles (a, b, c1) and (b, a, c2) share the edge a-b, walked in opposite directions.
        let t1 = [a, b, c1];
        let t2 = [b, a, c2];
        let p1: Vec<Vec4> = clip_triangle(t1, t1.map(|p| outcode(p, G)), G)
            .triangles()
            .flatten()
            .map(|v| v.position)
            .collect();
        let p2: Vec<Vec4> = clip_triangle(t2, t2.map(|p| outcode(p, G)), G)
            .triangles()
            .flatten()
            .map(|v| v.position)
            .collect();
        let on_edge = |p: &&Vec4| (p.z + p.w).abs() < 1e-6;
        let e1: Vec<_> = p1
            .iter()
            .filter(on_edge)
            .filter(|p| p.x < 0.3 && p.x > -0.2)
            .collect();
        let e2: Vec<_> = p2
            .iter()
            .filter(on_edge)
            .filter(|p| p.x < 0.3 && p.x > -0.2)
            .collect();
        assert!(!e1.is_empty() && !e2.is_empty());
        assert_eq!(
            e1[0].to_array().map(f32::to_bits),
            e2[0].to_array().map(f32::to_bits)
        );
    }

    #[test]
    fn fully_outside_one_plane_after_clipping_is_empty() {
        // Each vertex outside a different plane, but the triangle misses the volume.
        let v = [
            Vec4::new(10.0, 0.0, 0.0, 1.0),
            Vec4::new(10.0, 10.0, 0.0, 1.0),
            Vec4::new(0.0, 10.0, 0.0, 1.0),
        ];
        let clipped = clip_triangle(v, v.map(|p| outcode(p, G)), G);
        assert_eq!(clipped.triangles().count(), 0);
    }
}
