//! The UV sphere and the icosphere.
//!
//! On a sphere the outward unit normal at a point is the point divided by the radius, so both
//! generators build unit vectors first and scale them for the positions.

use super::{around_y, assemble};
use crate::mesh::Mesh;
use glam::Vec3;
use std::collections::HashMap;
use std::f32::consts::{PI, TAU};

/// A UV sphere: `rings - 1` circles of latitude with `segments` vertices each, plus one vertex
/// at each pole.
///
/// The seam at angle 0 reuses the first vertex of each circle and the poles are single vertices
/// with triangle fans, so the mesh is welded everywhere: averaged normals are smooth.
pub(super) fn uv_sphere(radius: f32, segments: u32, rings: u32) -> Mesh {
    let (s, r) = (segments, rings);
    let n_vertices = (s * (r - 1) + 2) as usize;
    let mut unit = Vec::with_capacity(n_vertices);
    unit.push(Vec3::Y);
    for k in 1..r {
        // theta is the angle from the north pole; the circle at theta has radius sin(theta).
        let (sin_theta, cos_theta) = (PI * k as f32 / r as f32).sin_cos();
        for j in 0..s {
            let phi = TAU * j as f32 / s as f32;
            unit.push(sin_theta * around_y(phi) + cos_theta * Vec3::Y);
        }
    }
    unit.push(Vec3::NEG_Y);
    let south = (unit.len() - 1) as u32;
    // Vertex j of circle k (1-based), with j wrapping around the seam.
    let v = |k: u32, j: u32| 1 + (k - 1) * s + j % s;

    // Going down in theta and then around in phi is counter-clockwise seen from outside (the
    // tangents d/dtheta x d/dphi point outward), so each quad is (k, j), (k+1, j), (k+1, j+1),
    // (k, j+1); at the poles two of its corners are the pole and it becomes one triangle.
    let mut triangles = Vec::with_capacity((2 * s * (r - 1)) as usize);
    for j in 0..s {
        triangles.push([0, v(1, j), v(1, j + 1)]);
    }
    for k in 1..r - 1 {
        for j in 0..s {
            let (a, b, c, d) = (v(k, j), v(k + 1, j), v(k + 1, j + 1), v(k, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    for j in 0..s {
        triangles.push([v(r - 1, j), south, v(r - 1, j + 1)]);
    }
    let positions = unit.iter().map(|&u| radius * u).collect();
    assemble(positions, unit, triangles)
}

/// An icosphere: the regular icosahedron, each of whose triangles is split into four at its
/// edge midpoints `subdivisions` times, every new vertex pushed out onto the sphere.
///
/// Its triangles are far more uniform than the UV sphere's, which crowds them at the poles.
pub(super) fn icosphere(radius: f32, subdivisions: u32) -> Mesh {
    // The icosahedron's 12 vertices are the cyclic permutations of (0, +-1, +-phi), with phi the
    // golden ratio; the faces are listed counter-clockwise seen from outside.
    let phi = (1.0 + 5f32.sqrt()) / 2.0;
    let mut unit: Vec<Vec3> = [
        (-1.0, phi, 0.0),
        (1.0, phi, 0.0),
        (-1.0, -phi, 0.0),
        (1.0, -phi, 0.0),
        (0.0, -1.0, phi),
        (0.0, 1.0, phi),
        (0.0, -1.0, -phi),
        (0.0, 1.0, -phi),
        (phi, 0.0, -1.0),
        (phi, 0.0, 1.0),
        (-phi, 0.0, -1.0),
        (-phi, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| Vec3::new(x, y, z).normalize())
    .collect();
    let mut triangles: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions {
        // Each edge is shared by two triangles; the cache gives both the same midpoint vertex,
        // which keeps the mesh welded.
        let mut midpoints: HashMap<(u32, u32), u32> =
            HashMap::with_capacity(triangles.len() * 3 / 2);
        let mut midpoint = |a: u32, b: u32| {
            *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                unit.push((unit[a as usize] + unit[b as usize]).normalize());
                (unit.len() - 1) as u32
            })
        };
        triangles = triangles
            .iter()
            .flat_map(|&[a, b, c]| {
                let (ab, bc, ca) = (midpoint(a, b), midpoint(b, c), midpoint(c, a));
                // The three corner triangles and the middle one keep the parent's winding.
                [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]
            })
            .collect();
    }
    let positions = unit.iter().map(|&u| radius * u).collect();
    assemble(positions, unit, triangles)
}

#[cfg(test)]
mod tests {
    use super::super::checks::{assert_rel, assert_valid, assert_watertight, signed_volume};
    use super::*;
    use std::collections::HashSet;

    fn sphere_volume(r: f32) -> f64 {
        4.0 / 3.0 * std::f64::consts::PI * f64::from(r).powi(3)
    }

    /// Every vertex lies on the sphere and its normal is the radial direction.
    fn assert_on_sphere(m: &Mesh, radius: f32) {
        for (p, n) in m.positions().iter().zip(m.normals()) {
            assert!(
                (p.length() / radius - 1.0).abs() < 1e-6,
                "{p} is off the sphere"
            );
            assert!(
                (*p / radius - *n).length() < 1e-6,
                "normal {n} at {p} is not radial"
            );
        }
    }

    /// No two vertices share a position: the seams are welded.
    fn assert_welded(m: &Mesh) {
        let distinct: HashSet<[u32; 3]> = m
            .positions()
            .iter()
            .map(|p| p.to_array().map(f32::to_bits))
            .collect();
        assert_eq!(distinct.len(), m.positions().len());
    }

    #[test]
    fn uv_spheres_are_valid_closed_and_welded() {
        for (radius, s, r) in [(1.0, 32, 16), (1.0, 3, 2), (2.5, 5, 3), (0.5, 64, 32)] {
            let m = uv_sphere(radius, s, r);
            assert_valid(&m);
            assert_watertight(&m);
            assert_welded(&m);
            assert_on_sphere(&m, radius);
            assert_eq!(m.triangles().len() as u32, 2 * s * (r - 1));
            assert_eq!(m.positions().len() as u32, s * (r - 1) + 2);
            assert!(signed_volume(&m) > 0.0);
        }
    }

    #[test]
    fn uv_sphere_volume_converges() {
        let r = 1.5;
        let exact = sphere_volume(r);
        let coarse = signed_volume(&uv_sphere(r, 16, 8));
        let fine = signed_volume(&uv_sphere(r, 64, 32));
        let finer = signed_volume(&uv_sphere(r, 256, 128));
        assert_rel(fine, exact, 0.01, "64 x 32 sphere");
        // An inscribed polyhedron is smaller than the sphere and approaches it from below.
        assert!(coarse < fine && fine < finer && finer < exact);
        assert_rel(finer, exact, 0.001, "256 x 128 sphere");
    }

    #[test]
    fn icospheres_are_valid_closed_and_welded() {
        for (radius, s) in [(1.0, 0), (1.0, 2), (3.0, 1), (0.25, 4)] {
            let m = icosphere(radius, s);
            assert_valid(&m);
            assert_watertight(&m);
            assert_welded(&m);
            assert_on_sphere(&m, radius);
            assert_eq!(m.triangles().len(), 20 * 4usize.pow(s));
            // Euler: V - E + F = 2 with E = 3F/2 gives V = F/2 + 2 = 10 * 4^s + 2.
            assert_eq!(m.positions().len(), 10 * 4usize.pow(s) + 2);
        }
    }

    #[test]
    fn icosahedron_is_regular_and_icosphere_volume_converges() {
        // All 30 edges of the base icosahedron have the same length, 4 / sqrt(10 + 2 sqrt 5)
        // on the unit sphere.
        let m = icosphere(1.0, 0);
        let expected = 4.0 / (10.0 + 2.0 * 5f32.sqrt()).sqrt();
        for t in 0..m.triangles().len() {
            let [a, b, c] = m.corners(t);
            for e in [b - a, c - b, a - c] {
                assert!((e.length() - expected).abs() < 1e-5);
            }
        }
        let exact = sphere_volume(2.0);
        let volumes: Vec<f64> = (0..=5).map(|s| signed_volume(&icosphere(2.0, s))).collect();
        assert!(volumes.windows(2).all(|w| 0.0 < w[0] && w[0] < w[1]));
        assert_rel(volumes[4], exact, 0.01, "icosphere level 4");
        assert_rel(volumes[5], exact, 0.002, "icosphere level 5");
    }

    #[test]
    fn finest_icosphere_has_the_documented_size() {
        let m = icosphere(1.0, 8);
        assert_eq!(m.triangles().len(), 20 * 65536);
        assert_eq!(m.positions().len(), 10 * 65536 + 2);
    }
}
