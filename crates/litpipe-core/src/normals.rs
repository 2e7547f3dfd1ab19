//! Face and vertex normals (slide 23).
//!
//! The face normal of a counter-clockwise triangle `A, B, C` is `N = (B - A) x (C - A)`. A vertex
//! normal is the mean of the normals of the faces around it; the lecture takes the plain average
//! of the unit face normals, `N_v = (N_1 + N_2 + N_3 + N_4) / 4`, and renormalises it. Weighting
//! by area (the unnormalised cross product) and by the corner angle (Thürmer and Wüthrich 1998)
//! are the common alternatives; slide 38 shows why none of them is the true normal.

use crate::mesh::Mesh;
use glam::Vec3;

/// How vertex normals are obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum NormalMode {
    /// The lecture's plain mean of the unit normals of the incident faces.
    Average,
    /// Weighted by triangle area.
    Area,
    /// Weighted by the angle of the triangle at the vertex.
    Angle,
    /// Each triangle keeps its own face normal (vertices are split).
    Face,
    /// The normals that came with the mesh (from its file or its generator).
    File,
}

/// The unnormalised face normal `(B - A) x (C - A)`; its length is twice the area.
#[inline]
pub fn face_normal_unnormalized([a, b, c]: [Vec3; 3]) -> Vec3 {
    (b - a).cross(c - a)
}

/// The unit face normal, or zero for a degenerate triangle.
#[inline]
pub fn face_normal(corners: [Vec3; 3]) -> Vec3 {
    face_normal_unnormalized(corners).normalize_or_zero()
}

/// Vertex normals of `mesh` by the given weighting. Degenerate triangles contribute nothing; a
/// vertex with no non-degenerate face gets a zero normal.
///
/// `NormalMode::Face` and `NormalMode::File` are not weightings: use [`apply`] for them.
pub fn vertex_normals(mesh: &Mesh, mode: NormalMode) -> Vec<Vec3> {
    let mut sum = vec![Vec3::ZERO; mesh.positions().len()];
    for (t, tri) in mesh.triangles().iter().enumerate() {
        let corners = mesh.corners(t);
        let cross = face_normal_unnormalized(corners);
        if cross == Vec3::ZERO || !cross.is_finite() {
            continue;
        }
        let unit = cross.normalize();
        for k in 0..3 {
            let weight_vec = match mode {
                NormalMode::Average | NormalMode::Face | NormalMode::File => unit,
                NormalMode::Area => cross,
                NormalMode::Angle => unit * corner_angle(corners, k),
            };
            sum[tri[k] as usize] += weight_vec;
        }
    }
    sum.into_iter().map(Vec3::normalize_or_zero).collect()
}

/// The interior angle of the triangle at corner `k`, in radians.
fn corner_angle(corners: [Vec3; 3], k: usize) -> f32 {
    let p = corners[k];
    let e1 = (corners[(k + 1) % 3] - p).normalize_or_zero();
    let e2 = (corners[(k + 2) % 3] - p).normalize_or_zero();
    e1.dot(e2).clamp(-1.0, 1.0).acos()
}

/// Returns `mesh` with its normals set by `mode`.
///
/// `File` keeps the mesh's own normals and falls back to `Average` when it has none. `Face`
/// splits every vertex so that each triangle carries its face normal.
pub fn apply(mesh: Mesh, mode: NormalMode) -> Mesh {
    match mode {
        NormalMode::File if mesh.has_normals() => mesh,
        NormalMode::File => apply(mesh, NormalMode::Average),
        NormalMode::Face => facet(&mesh),
        NormalMode::Average | NormalMode::Area | NormalMode::Angle => {
            let normals = vertex_normals(&mesh, mode);
            let mut mesh = mesh;
            mesh.set_normals_unchecked(normals);
            mesh
        }
    }
}

/// Splits every vertex so that each triangle has three vertices of its own with its face normal.
pub fn facet(mesh: &Mesh) -> Mesh {
    let n = mesh.triangles().len();
    let mut positions = Vec::with_capacity(3 * n);
    let mut normals = Vec::with_capacity(3 * n);
    let mut triangles = Vec::with_capacity(n);
    for t in 0..n {
        let corners = mesh.corners(t);
        let normal = face_normal(corners);
        let base = positions.len() as u32;
        positions.extend_from_slice(&corners);
        normals.extend_from_slice(&[normal; 3]);
        triangles.push([base, base + 1, base + 2]);
    }
    let mut out = Mesh::new(positions, triangles).expect("facets of a valid mesh are valid");
    out.set_normals_unchecked(normals);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn approx(a: Vec3, b: Vec3) -> bool {
        (a - b).length() < 1e-5
    }

    #[test]
    fn face_normal_follows_counter_clockwise_winding() {
        let ccw = [Vec3::ZERO, Vec3::X, Vec3::Y];
        assert_eq!(face_normal(ccw), Vec3::Z);
        assert_eq!(face_normal([Vec3::ZERO, Vec3::Y, Vec3::X]), -Vec3::Z);
        assert_eq!(
            face_normal_unnormalized([Vec3::ZERO, 2.0 * Vec3::X, 3.0 * Vec3::Y]),
            6.0 * Vec3::Z
        );
    }

    /// A vertex shared by one large face with normal +Z and two small faces with normal +X.
    fn corner_mesh() -> Mesh {
        // Big triangle in z=0 (normal +Z), two thin ones in x=0 (normal +X), all sharing vertex 0.
        let p = vec![
            Vec3::ZERO,
            Vec3::new(4.0, 0.0, 0.0),
            Vec3::new(0.0, 4.0, 0.0),
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(0.0, 1.0, -1.0),
        ];
        // (B-A)x(C-A) for [0,1,2] = 4X x 4Y = +16Z; for [0,4,3]: (Y-Z) x (-Z) = -X... choose order for +X.
        let t = vec![[0, 1, 2], [0, 3, 4], [0, 4, 2]];
        Mesh::new(p, t).unwrap()
    }

    #[test]
    fn average_is_the_plain_mean_of_unit_normals() {
        let m = corner_mesh();
        let face: Vec<Vec3> = (0..3).map(|t| face_normal(m.corners(t))).collect();
        assert!(approx(face[0], Vec3::Z));
        assert!(approx(face[1], Vec3::X));
        assert!(approx(face[2], Vec3::X));
        let n = vertex_normals(&m, NormalMode::Average);
        // (Z + X + X) / 3, renormalised.
        assert!(approx(n[0], Vec3::new(2.0, 0.0, 1.0).normalize()));
    }

    #[test]
    fn area_weighting_favours_the_large_face() {
        let m = corner_mesh();
        let n = vertex_normals(&m, NormalMode::Area);
        // Areas: 8 (Z), 0.5 (X), 2 (X): sum = 8 Z + 2.5 X.
        assert!(approx(n[0], Vec3::new(2.5, 0.0, 8.0).normalize()));
    }

    #[test]
    fn angle_weighting_uses_corner_angles() {
        let m = corner_mesh();
        let n = vertex_normals(&m, NormalMode::Angle);
        // Corner angles at vertex 0: 90 degrees (Z), 45 (X), 45 (X): sum = pi/2 Z + pi/2 X.
        assert!(approx(n[0], Vec3::new(1.0, 0.0, 1.0).normalize()));
    }

    #[test]
    fn degenerate_triangles_contribute_nothing() {
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, 2.0 * Vec3::X];
        let m = Mesh::new(p, vec![[0, 1, 2], [0, 1, 3]]).unwrap();
        let n = vertex_normals(&m, NormalMode::Average);
        assert_eq!(n[0], Vec3::Z);
        assert_eq!(n[3], Vec3::ZERO);
    }

    #[test]
    fn facet_gives_each_triangle_its_face_normal() {
        let m = facet(&corner_mesh());
        assert_eq!(m.positions().len(), 9);
        assert!(approx(m.normals()[0], Vec3::Z));
        assert!(approx(m.normals()[3], Vec3::X));
    }
}
