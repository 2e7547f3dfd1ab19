//! The cylinder and the cone: surfaces of revolution around the y axis with flat caps.
//!
//! The side is welded around the axis (including the seam at angle 0); the rim where a cap
//! meets the side is a crease, so cap vertices are separate copies carrying the cap's normal.

use super::{around_y, assemble};
use crate::mesh::Mesh;
use glam::Vec3;
use std::f32::consts::{PI, TAU};

/// The points `radius * around_y(2 pi j / segments)` of a circle around the y axis at height
/// `y`, computed once so that the side and the cap share bit-identical positions.
fn circle(radius: f32, y: f32, segments: u32) -> Vec<Vec3> {
    (0..segments)
        .map(|j| {
            let d = radius * around_y(TAU * j as f32 / segments as f32);
            Vec3::new(d.x, y, d.z)
        })
        .collect()
}

/// Appends a cap: a centre vertex and a copy of `ring` with `normal` (+y or -y), as a fan.
///
/// Around the y axis the ring runs counter-clockwise seen from +y, so the fan (centre, j, j+1)
/// faces +y and (centre, j+1, j) faces -y.
fn push_cap(
    positions: &mut Vec<Vec3>,
    normals: &mut Vec<Vec3>,
    triangles: &mut Vec<[u32; 3]>,
    ring: &[Vec3],
    normal: Vec3,
) {
    let s = ring.len() as u32;
    let centre = positions.len() as u32;
    positions.push(Vec3::new(0.0, ring[0].y, 0.0));
    positions.extend_from_slice(ring);
    normals.extend(std::iter::repeat_n(normal, ring.len() + 1));
    let v = |j: u32| centre + 1 + j % s;
    for j in 0..s {
        triangles.push(if normal.y > 0.0 {
            [centre, v(j), v(j + 1)]
        } else {
            [centre, v(j + 1), v(j)]
        });
    }
}

/// A cylinder of `radius` around the y axis from y = -height/2 to +height/2, with `segments`
/// vertices around, optionally closed by two discs.
pub(super) fn cylinder(radius: f32, height: f32, segments: u32, caps: bool) -> Mesh {
    let s = segments;
    let bottom = circle(radius, -height / 2.0, s);
    let top = circle(radius, height / 2.0, s);
    let mut positions: Vec<Vec3> = bottom.iter().chain(&top).copied().collect();
    // The side's normal is horizontal and radial.
    let mut normals: Vec<Vec3> = (0..2 * s)
        .map(|j| around_y(TAU * (j % s) as f32 / s as f32))
        .collect();
    let mut triangles = Vec::with_capacity(4 * s as usize);
    let (b, t) = (|j: u32| j % s, |j: u32| s + j % s);
    for j in 0..s {
        // Around (j to j+1) then up is counter-clockwise seen from outside.
        triangles.push([b(j), b(j + 1), t(j + 1)]);
        triangles.push([b(j), t(j + 1), t(j)]);
    }
    if caps {
        push_cap(&mut positions, &mut normals, &mut triangles, &top, Vec3::Y);
        push_cap(
            &mut positions,
            &mut normals,
            &mut triangles,
            &bottom,
            Vec3::NEG_Y,
        );
    }
    assemble(positions, normals, triangles)
}

/// A cone around the y axis with a base of `radius` at y = -height/2 and its apex at +height/2,
/// optionally closed by a disc at the base.
///
/// The apex is a singular point where no single normal is right, so it is split into one vertex
/// per segment, each carrying the analytic normal at the middle angle of its segment: the
/// triangles are never degenerate and the shading of each sliver stays smooth.
pub(super) fn cone(radius: f32, height: f32, segments: u32, caps: bool) -> Mesh {
    let s = segments;
    let base = circle(radius, -height / 2.0, s);
    // The side satisfies rho / radius + y / height = 1/2 (rho the distance from the axis), whose
    // gradient is proportional to (height * radial + radius * y): the outward normal.
    let normal_at = |phi: f32| (height * around_y(phi) + radius * Vec3::Y).normalize();
    let mut positions = base.clone();
    let mut normals: Vec<Vec3> = (0..s)
        .map(|j| normal_at(TAU * j as f32 / s as f32))
        .collect();
    let apex = Vec3::new(0.0, height / 2.0, 0.0);
    positions.extend(std::iter::repeat_n(apex, s as usize));
    normals.extend((0..s).map(|j| normal_at(TAU * j as f32 / s as f32 + PI / s as f32)));
    let mut triangles = Vec::with_capacity(2 * s as usize);
    for j in 0..s {
        triangles.push([j, (j + 1) % s, s + j]);
    }
    if caps {
        push_cap(
            &mut positions,
            &mut normals,
            &mut triangles,
            &base,
            Vec3::NEG_Y,
        );
    }
    assemble(positions, normals, triangles)
}

#[cfg(test)]
mod tests {
    use super::super::checks::{
        assert_rel, assert_valid, assert_watertight, directed_edges, signed_volume,
    };
    use super::*;
    use std::f64::consts::PI as PI64;

    /// The area of the regular `s`-gon inscribed in a circle of radius `r`.
    fn polygon_area(r: f32, s: u32) -> f64 {
        let r = f64::from(r);
        f64::from(s) / 2.0 * r * r * (2.0 * PI64 / f64::from(s)).sin()
    }

    /// Number of directed edges without an opposite: the length of the boundary.
    fn boundary_edges(m: &Mesh) -> usize {
        let edges = directed_edges(m);
        edges
            .keys()
            .filter(|(a, b)| !edges.contains_key(&(*b, *a)))
            .count()
    }

    const PARAMETERS: [(f32, f32, u32); 5] = [
        (1.0, 2.0, 32),
        (1.0, 2.0, 3),
        (0.5, 3.0, 7),
        (2.0, 0.25, 64),
        (1.0, 1.0, 256),
    ];

    #[test]
    fn capped_cylinder_is_a_closed_prism_with_the_exact_volume() {
        for (r, h, s) in PARAMETERS {
            let m = cylinder(r, h, s, true);
            assert_valid(&m);
            assert_watertight(&m);
            assert_eq!(m.triangles().len() as u32, 4 * s);
            assert_eq!(m.positions().len() as u32, 4 * s + 2);
            // The mesh is exactly the prism over the inscribed polygon.
            let v = signed_volume(&m);
            assert_rel(
                v,
                polygon_area(r, s) * f64::from(h),
                1e-5,
                "cylinder volume",
            );
            let (lo, hi) = m.bounds().unwrap();
            assert_eq!((lo.y, hi.y), (-h / 2.0, h / 2.0));
        }
        // ... which tends to pi r^2 h.
        let v = signed_volume(&cylinder(1.5, 2.0, 1024, true));
        assert_rel(v, PI64 * 1.5 * 1.5 * 2.0, 1e-4, "fine cylinder volume");
    }

    #[test]
    fn cylinder_normals_are_radial_on_the_side_and_axial_on_the_caps() {
        let m = cylinder(2.0, 3.0, 16, true);
        for (p, n) in m.positions().iter().zip(m.normals()) {
            let radial = Vec3::new(p.x, 0.0, p.z) / 2.0;
            let on_rim = (radial.length() - 1.0).abs() < 1e-6;
            let is_side = (*n - radial).length() < 1e-6;
            let is_cap = *n == Vec3::Y * p.y.signum() && p.y.abs() == 1.5;
            assert!(is_side || is_cap, "normal {n} at {p}");
            // Every rim point has two vertices: the side's and the cap's (a crease).
            if on_rim {
                let copies = m.positions().iter().filter(|q| *q == p).count();
                assert_eq!(copies, 2);
            }
        }
    }

    #[test]
    fn open_cylinder_has_two_boundary_circles() {
        let m = cylinder(1.0, 2.0, 12, false);
        assert_valid(&m);
        assert_eq!(m.triangles().len(), 24);
        assert_eq!(m.positions().len(), 24);
        assert_eq!(boundary_edges(&m), 24);
    }

    #[test]
    fn capped_cone_is_a_closed_pyramid_with_the_exact_volume() {
        for (r, h, s) in PARAMETERS {
            let m = cone(r, h, s, true);
            assert_valid(&m);
            assert_watertight(&m);
            assert_eq!(m.triangles().len() as u32, 2 * s);
            assert_eq!(m.positions().len() as u32, 3 * s + 1);
            let v = signed_volume(&m);
            assert_rel(
                v,
                polygon_area(r, s) * f64::from(h) / 3.0,
                1e-5,
                "cone volume",
            );
        }
        let v = signed_volume(&cone(1.0, 3.0, 1024, true));
        assert_rel(v, PI64 * 3.0 / 3.0, 1e-4, "fine cone volume");
    }

    #[test]
    fn cone_normals_are_the_analytic_slant_normals() {
        let (r, h, s) = (1.0f32, 2.0f32, 8u32);
        let m = cone(r, h, s, false);
        assert_valid(&m);
        assert_eq!(boundary_edges(&m), s as usize);
        // The slant makes the same angle with the axis everywhere: cos = r / sqrt(r^2 + h^2).
        let cos_axis = r / (r * r + h * h).sqrt();
        for n in m.normals() {
            assert!((n.y - cos_axis).abs() < 1e-6);
        }
        // Apex j carries the normal at the middle of segment j, whose horizontal part bisects
        // the segment's two base vertices.
        for j in 0..s as usize {
            let apex_normal = m.normals()[s as usize + j];
            let mid = m.positions()[j] + m.positions()[(j + 1) % s as usize];
            let horizontal = Vec3::new(apex_normal.x, 0.0, apex_normal.z);
            assert!(
                horizontal
                    .normalize()
                    .dot(Vec3::new(mid.x, 0.0, mid.z).normalize())
                    > 0.99999
            );
            assert_eq!(m.positions()[s as usize + j], Vec3::new(0.0, h / 2.0, 0.0));
        }
    }
}
