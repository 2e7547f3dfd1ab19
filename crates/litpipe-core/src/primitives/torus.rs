//! The torus.

use super::{around_y, assemble};
use crate::mesh::Mesh;
use glam::Vec3;
use std::f32::consts::TAU;

/// A torus around the y axis: the circle of `tube_radius` in the plane through the axis, centred
/// at distance `radius` from it, swept around the axis.
///
/// With `phi` the angle around the y axis and `psi` the angle around the tube, the point is
/// `(radius + tube_radius cos psi) d(phi) + tube_radius sin psi y` and the outward normal
/// `cos psi d(phi) + sin psi y`, `d(phi)` the horizontal unit vector. Both angles wrap, and
/// both seams reuse their first vertices, so the mesh is closed and welded.
///
/// A tube wider than the radius gives a self-intersecting "spindle" torus; where its sheet has
/// passed through the axis the parametrisation is reversed, and so is its normal, to keep the
/// normals on the side the triangles face.
pub(super) fn torus(radius: f32, tube_radius: f32, segments: u32, tube_segments: u32) -> Mesh {
    let (s, t) = (segments, tube_segments);
    let mut positions = Vec::with_capacity((s * t) as usize);
    let mut normals = Vec::with_capacity((s * t) as usize);
    for i in 0..s {
        let d = around_y(TAU * i as f32 / s as f32);
        for j in 0..t {
            let (sin_psi, cos_psi) = (TAU * j as f32 / t as f32).sin_cos();
            let rho = radius + tube_radius * cos_psi;
            positions.push(rho * d + tube_radius * sin_psi * Vec3::Y);
            let normal = cos_psi * d + sin_psi * Vec3::Y;
            normals.push(if rho < 0.0 { -normal } else { normal });
        }
    }
    let v = |i: u32, j: u32| (i % s) * t + j % t;
    let mut triangles = Vec::with_capacity((2 * s * t) as usize);
    for i in 0..s {
        for j in 0..t {
            // d/dphi x d/dpsi points outward (at psi = 0 it is tangent x up = radial), so the
            // quad (i, j), (i+1, j), (i+1, j+1), (i, j+1) winds counter-clockwise from outside.
            let (a, b, c, d) = (v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1));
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
    use std::f64::consts::PI;

    #[test]
    fn tori_are_valid_closed_and_welded() {
        for (r, tube, s, t) in [
            (1.0, 0.25, 48, 24),
            (1.0, 0.25, 3, 3),
            (2.0, 0.5, 5, 4),
            (1.0, 0.9, 64, 32),
        ] {
            let m = torus(r, tube, s, t);
            assert_valid(&m);
            assert_watertight(&m);
            assert_eq!(m.triangles().len() as u32, 2 * s * t);
            assert_eq!(m.positions().len() as u32, s * t);
            for (p, n) in m.positions().iter().zip(m.normals()) {
                // The centre of the tube's cross-section through p is radius along p's
                // horizontal direction; p lies at tube_radius from it, along the normal.
                let centre = r * Vec3::new(p.x, 0.0, p.z).normalize();
                assert!(((*p - centre).length() - tube).abs() < 1e-5);
                assert!(
                    ((*p - centre) / tube - *n).length() < 1e-4,
                    "normal {n} at {p}"
                );
            }
        }
    }

    #[test]
    fn torus_volume_and_area_follow_pappus() {
        // Pappus: V = (pi r^2) (2 pi R) and A = (2 pi r) (2 pi R).
        let (r_major, r_tube) = (1.5f32, 0.4f32);
        let (big, small) = (f64::from(r_major), f64::from(r_tube));
        let exact_v = 2.0 * PI * PI * big * small * small;
        let exact_a = 4.0 * PI * PI * big * small;
        let m = torus(r_major, r_tube, 64, 64);
        assert_rel(signed_volume(&m), exact_v, 0.01, "torus volume");
        assert_rel(area(&m), exact_a, 0.01, "torus area");
        let coarse = signed_volume(&torus(r_major, r_tube, 16, 16));
        let fine = signed_volume(&torus(r_major, r_tube, 256, 256));
        assert!(0.0 < coarse && coarse < fine && fine < exact_v);
        assert_rel(fine, exact_v, 1e-3, "fine torus volume");
    }

    #[test]
    fn spindle_torus_does_not_break() {
        // The tube crosses the axis; with an even tube count the innermost circle of vertices
        // collapses onto the axis, where its zero-area triangles must be dropped.
        for (tube, t) in [(1.0, 8), (1.5, 12), (1.5, 9)] {
            let m = torus(1.0, tube, 16, t);
            assert!(m.normals().iter().all(|n| (n.length() - 1.0).abs() < 1e-5));
            for k in 0..m.triangles().len() {
                let [a, b, c] = m.corners(k);
                assert!((b - a).cross(c - a).length() > 1e-9);
            }
        }
    }
}
