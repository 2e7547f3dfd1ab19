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

/// Vertex normals with crease-angle splitting (as VTK's `FeatureAngle` and three.js's
/// `toCreasedNormals`): at each corner, only the faces around the vertex whose normals are within
/// `crease_degrees` of this corner's face are averaged (weighted by `mode`), and a vertex is
/// split wherever its corners end up with different normals. Smooth regions stay welded; edges
/// sharper than the crease angle stay sharp.
pub fn with_creases(mesh: &Mesh, mode: NormalMode, crease_degrees: f32) -> Mesh {
    let cos_crease = crease_degrees.to_radians().cos();
    let n_tris = mesh.triangles().len();
    let mut unit = Vec::with_capacity(n_tris);
    let mut weight = Vec::with_capacity(n_tris);
    for t in 0..n_tris {
        let corners = mesh.corners(t);
        let cross = face_normal_unnormalized(corners);
        let u = cross.normalize_or_zero();
        unit.push(u);
        weight.push([0, 1, 2].map(|k| match mode {
            NormalMode::Area => cross,
            NormalMode::Angle => u * corner_angle(corners, k),
            _ => u,
        }));
    }
    // The corners (triangle, slot) around each vertex.
    let mut around: Vec<Vec<(u32, u8)>> = vec![Vec::new(); mesh.positions().len()];
    for (t, tri) in mesh.triangles().iter().enumerate() {
        for (k, &v) in tri.iter().enumerate() {
            around[v as usize].push((t as u32, k as u8));
        }
    }
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let (mut colors, mut uvs) = (Vec::new(), Vec::new());
    let mut triangles = mesh.triangles().to_vec();
    for (v, corners) in around.iter().enumerate() {
        let mut made: Vec<(Vec3, u32)> = Vec::new();
        for &(t, k) in corners {
            let own = unit[t as usize];
            let n = corners
                .iter()
                .filter(|&&(t2, _)| own != Vec3::ZERO && unit[t2 as usize].dot(own) >= cos_crease)
                .map(|&(t2, k2)| weight[t2 as usize][k2 as usize])
                .sum::<Vec3>()
                .normalize_or_zero();
            let index = match made.iter().find(|(m, _)| *m == n) {
                Some(&(_, i)) => i,
                None => {
                    let i = positions.len() as u32;
                    positions.push(mesh.positions()[v]);
                    normals.push(n);
                    mesh.copy_attributes(v as u32, &mut colors, &mut uvs);
                    made.push((n, i));
                    i
                }
            };
            triangles[t as usize][k as usize] = index;
        }
    }
    let mut out = Mesh::new(positions, triangles).expect("a split of a valid mesh is valid");
    out.set_normals_unchecked(normals);
    out.set_attributes_unchecked(colors, uvs);
    out
}

/// Splits every vertex so that each triangle has three vertices of its own with its face normal.
pub fn facet(mesh: &Mesh) -> Mesh {
    let n = mesh.triangles().len();
    let mut positions = Vec::with_capacity(3 * n);
    let mut normals = Vec::with_capacity(3 * n);
    let mut triangles = Vec::with_capacity(n);
    let (mut colors, mut uvs) = (Vec::new(), Vec::new());
    for t in 0..n {
        let corners = mesh.corners(t);
        let normal = face_normal(corners);
        let base = positions.len() as u32;
        positions.extend_from_slice(&corners);
        normals.extend_from_slice(&[normal; 3]);
        triangles.push([base, base + 1, base + 2]);
        for v in mesh.triangles()[t] {
            mesh.copy_attributes(v, &mut colors, &mut uvs);
        }
    }
    let mut out = Mesh::new(positions, triangles).expect("facets of a valid mesh are valid");
    out.set_normals_unchecked(normals);
    out.set_attributes_unchecked(colors, uvs);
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

    /// A unit cube with 8 shared corners, as an OBJ without normals would give it.
    fn welded_cube() -> Mesh {
        let p: Vec<Vec3> = (0..8)
            .map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32))
            .collect();
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let t = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        Mesh::new(p, t).unwrap()
    }

    #[test]
    fn creases_split_a_cube_into_its_faces_and_keep_smooth_meshes_welded() {
        let cube = welded_cube();
        // Averaged normals of a welded cube point along the diagonals (slide 38)...
        let avg = vertex_normals(&cube, NormalMode::Average);
        assert!(approx(avg[7], Vec3::ONE.normalize()));
        // ...while a 60-degree crease gives every face its own normal: 6 faces x 4 corners.
        let split = with_creases(&cube, NormalMode::Average, 60.0);
        assert_eq!(split.positions().len(), 24);
        for t in 0..split.triangles().len() {
            let f = face_normal(split.corners(t));
            for &i in &split.triangles()[t] {
                assert!(approx(split.normals()[i as usize], f));
            }
        }
        // A crease of 180 degrees splits nothing: the same as plain averaging.
        let smooth = with_creases(&cube, NormalMode::Average, 180.0);
        assert_eq!(smooth.positions().len(), 8);
        assert!(approx(smooth.normals()[7], avg[7]));
    }

    #[test]
    fn facet_gives_each_triangle_its_face_normal() {
        let m = facet(&corner_mesh());
        assert_eq!(m.positions().len(), 9);
        assert!(approx(m.normals()[0], Vec3::Z));
        assert!(approx(m.normals()[3], Vec3::X));
    }
}
