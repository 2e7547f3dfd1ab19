//! Checks shared by the primitives' tests.

use crate::mesh::Mesh;
use glam::{DVec3, Vec3};
use std::collections::HashMap;

/// Asserts what every primitive promises: [`assert_sound`], and every triangle wound so that
/// its face normal `(B - A) x (C - A)` agrees with the mean of its three vertex normals (outward
/// and consistent winding).
pub fn assert_valid(m: &Mesh) {
    assert_sound(m);
    for (t, tri) in m.triangles().iter().enumerate() {
        let [a, b, c] = m.corners(t).map(Vec3::as_dvec3);
        let face = (b - a).cross(c - a);
        let mean: DVec3 = tri
            .iter()
            .map(|&i| m.normals()[i as usize].as_dvec3())
            .sum();
        assert!(
            face.dot(mean) > 0.0,
            "triangle {t} = {tri:?} at {a}, {b}, {c} winds against its vertex normals {mean}"
        );
    }
}

/// Asserts normals present and unit length, indices in range and no zero-area triangle.
pub fn assert_sound(m: &Mesh) {
    let n = m.positions().len();
    assert!(m.has_normals(), "no normals");
    assert_eq!(m.normals().len(), n);
    assert!(!m.triangles().is_empty(), "no triangles");
    let (lo, hi) = m.bounds().unwrap();
    let diagonal = f64::from((hi - lo).length());
    for (i, normal) in m.normals().iter().enumerate() {
        assert!(
            (normal.length() - 1.0).abs() < 1e-5,
            "normal {i} = {normal} is not unit length"
        );
    }
    for (t, tri) in m.triangles().iter().enumerate() {
        assert!(
            tri.iter().all(|&i| (i as usize) < n),
            "triangle {t} = {tri:?}"
        );
        let [a, b, c] = m.corners(t).map(Vec3::as_dvec3);
        let face = (b - a).cross(c - a);
        assert!(
            face.length() > 1e-9 * diagonal * diagonal,
            "triangle {t} = {tri:?} at {a}, {b}, {c} has (nearly) zero area"
        );
    }
}

/// The signed volume, the sum of `A . (B x C) / 6` over the triangles: the enclosed volume of a
/// closed mesh, positive exactly when it winds outward (the divergence theorem).
pub fn signed_volume(m: &Mesh) -> f64 {
    (0..m.triangles().len())
        .map(|t| {
            let [a, b, c] = m.corners(t).map(Vec3::as_dvec3);
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

/// The total surface area.
pub fn area(m: &Mesh) -> f64 {
    (0..m.triangles().len())
        .map(|t| {
            let [a, b, c] = m.corners(t).map(Vec3::as_dvec3);
            (b - a).cross(c - a).length() / 2.0
        })
        .sum()
}

/// A hashable key for an exact position (with -0 and +0 identified).
fn key(p: Vec3) -> [u32; 3] {
    (p + Vec3::ZERO).to_array().map(f32::to_bits)
}

/// Directed edges between exact positions, with how many triangles traverse each.
pub fn directed_edges(m: &Mesh) -> HashMap<([u32; 3], [u32; 3]), usize> {
    let mut edges = HashMap::new();
    for t in 0..m.triangles().len() {
        let c = m.corners(t).map(key);
        for k in 0..3 {
            *edges.entry((c[k], c[(k + 1) % 3])).or_insert(0) += 1;
        }
    }
    edges
}

/// Asserts that the mesh is closed and consistently wound once vertices are welded by exact
/// position: every edge is used exactly twice, once in each direction.
pub fn assert_watertight(m: &Mesh) {
    let edges = directed_edges(m);
    for (&(a, b), &count) in &edges {
        assert_eq!(count, 1, "edge {a:?} -> {b:?} is traversed {count} times");
        assert_eq!(
            edges.get(&(b, a)),
            Some(&1),
            "edge {a:?} -> {b:?} has no opposite: the mesh has a hole"
        );
    }
}

/// Asserts `|actual / expected - 1| <= tolerance`.
pub fn assert_rel(actual: f64, expected: f64, tolerance: f64, what: &str) {
    assert!(
        (actual / expected - 1.0).abs() <= tolerance,
        "{what}: {actual} differs from {expected} by more than {tolerance} (relative)"
    );
}
