//! The shapes made of flat faces: the cube and the plane.

use super::assemble;
use crate::mesh::Mesh;
use glam::Vec3;

/// An axis-aligned cube of edge `size` centred at the origin.
///
/// Each face has four vertices of its own carrying the face's normal: the edges are creases, so
/// the 8 corners are split into 24 vertices and averaged normals stay flat on every face.
pub(super) fn cube(size: f32) -> Mesh {
    let h = size / 2.0;
    let axes = [Vec3::X, Vec3::Y, Vec3::Z];
    let mut positions = Vec::with_capacity(24);
    let mut normals = Vec::with_capacity(24);
    let mut triangles = Vec::with_capacity(12);
    for a in 0..3 {
        for sign in [1.0, -1.0] {
            let n = sign * axes[a];
            // Two tangents with t1 x t2 = n: the next two axes in cyclic order for the positive
            // face (x -> y -> z -> x), swapped for the negative one.
            let (mut t1, mut t2) = (axes[(a + 1) % 3], axes[(a + 2) % 3]);
            if sign < 0.0 {
                std::mem::swap(&mut t1, &mut t2);
            }
            let base = positions.len() as u32;
            // Corners in the order (-,-), (+,-), (+,+), (-,+) of (t1, t2): counter-clockwise
            // seen from outside, since (c1 - c0) x (c2 - c0) = 4 t1 x t2 = 4 n (times h^2).
            for (u, v) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                positions.push(h * (n + u * t1 + v * t2));
                normals.push(n);
            }
            triangles.push([base, base + 1, base + 2]);
            triangles.push([base, base + 2, base + 3]);
        }
    }
    assemble(positions, normals, triangles)
}

/// A square of edge `size` in the xz plane at y = 0, facing +y, as an `n` x `n` grid of quads,
/// each split into two triangles.
pub(super) fn plane(size: f32, n: u32) -> Mesh {
    let h = size / 2.0;
    let row = n + 1;
    let mut positions = Vec::with_capacity((row * row) as usize);
    // Vertex (i, j) sits at x = -h + size i / n, z = -h + size j / n, i varying fastest.
    for j in 0..row {
        for i in 0..row {
            // The last coordinate is set exactly so that the square spans -h..h.
            let coord = |k: u32| {
                if k == n {
                    h
                } else {
                    -h + size * k as f32 / n as f32
                }
            };
            positions.push(Vec3::new(coord(i), 0.0, coord(j)));
        }
    }
    let normals = vec![Vec3::Y; positions.len()];
    let v = |i: u32, j: u32| j * row + i;
    let mut triangles = Vec::with_capacity((2 * n * n) as usize);
    for j in 0..n {
        for i in 0..n {
            // Facing +y needs z before x: (B - A) x (C - A) = dz x (dz + dx) = dz x dx = +y.
            let (a, b, c, d) = (v(i, j), v(i, j + 1), v(i + 1, j + 1), v(i + 1, j));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    assemble(positions, normals, triangles)
}

#[cfg(test)]
mod tests {
    use super::super::checks::{area, assert_rel, assert_valid, assert_watertight, signed_volume};
    use super::*;

    #[test]
    fn cube_is_closed_with_the_exact_volume_and_split_edges() {
        for size in [2.0, 3.0, 0.5, 7.25] {
            let m = cube(size);
            assert_valid(&m);
            assert_watertight(&m);
            assert_eq!(m.positions().len(), 24);
            assert_eq!(m.triangles().len(), 12);
            // Every coordinate is exactly +-size/2: only the final sums round.
            let s = f64::from(size);
            assert_rel(signed_volume(&m), s * s * s, 1e-12, "cube volume");
            assert_rel(area(&m), 6.0 * s * s, 1e-12, "cube area");
            assert_eq!(
                m.bounds(),
                Some((Vec3::splat(-size / 2.0), Vec3::splat(size / 2.0)))
            );
            for (t, tri) in m.triangles().iter().enumerate() {
                // The three vertices of a triangle carry its face normal, a signed axis.
                let face = crate::normals::face_normal(m.corners(t));
                for &i in tri {
                    assert_eq!(m.normals()[i as usize], face);
                }
                assert_eq!(face.abs().max_element(), 1.0);
            }
        }
        // Each of the 8 corners is shared by exactly 3 vertices, one per face.
        let m = cube(2.0);
        for corner in m.positions() {
            let copies = m.positions().iter().filter(|p| *p == corner).count();
            assert_eq!(copies, 3);
        }
    }

    #[test]
    fn plane_is_a_flat_grid_facing_up() {
        for (size, n) in [(2.0, 1), (2.0, 3), (10.0, 16), (0.1, 7)] {
            let m = plane(size, n);
            assert_valid(&m);
            assert_eq!(m.triangles().len() as u32, 2 * n * n);
            assert_eq!(m.positions().len() as u32, (n + 1) * (n + 1));
            let h = size / 2.0;
            assert_eq!(
                m.bounds(),
                Some((Vec3::new(-h, 0.0, -h), Vec3::new(h, 0.0, h)))
            );
            assert_rel(area(&m), f64::from(size).powi(2), 1e-5, "plane area");
            for t in 0..m.triangles().len() {
                let face = crate::normals::face_normal(m.corners(t));
                assert!((face - Vec3::Y).length() < 1e-6);
            }
            // An open sheet: every interior edge appears in both directions, the 4n boundary
            // edges once.
            let edges = super::super::checks::directed_edges(&m);
            let boundary = edges.keys().filter(|(a, b)| !edges.contains_key(&(*b, *a)));
            assert_eq!(boundary.count() as u32, 4 * n);
            assert!(edges.values().all(|&c| c == 1));
        }
    }
}
