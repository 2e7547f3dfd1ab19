//! Specimen meshes for the lecture's artifacts (slides 37 and 38): surfaces whose true normals
//! are known, and a grid with planted T-junctions.
//!
//! They are generated here, in code, so that tests can build them at any size; the gallery's
//! scene files (`scenes/gallery/*.obj`) are these meshes written out, and a test keeps the two
//! in step.

use crate::mesh::Mesh;
use glam::Vec3;

/// A corrugated sheet `y = amplitude cos(2 pi x / wavelength)` over `x` in `0..length`, `z` in
/// `-depth/2..depth/2`, sampled at its crests and troughs only (every half wavelength).
///
/// Away from its two ends, every vertex normal of this mesh points straight up, averaged,
/// area- or angle-weighted alike: each crest and each trough has as many faces rising as
/// falling, at the same slope. So Gouraud and Phong shading render a strongly folded surface as
/// a flat one (slide 38), and only splitting at creases shows the folds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Corrugation {
    /// Height of the crests above y = 0.
    pub amplitude: f32,
    /// Distance from crest to crest.
    pub wavelength: f32,
    /// Number of half waves along x: the mesh has `half_waves + 1` columns of vertices.
    pub half_waves: u32,
    /// Extent along z.
    pub depth: f32,
}

impl Default for Corrugation {
    fn default() -> Self {
        Corrugation {
            amplitude: 0.25,
            wavelength: 1.0,
            half_waves: 8,
            depth: 3.0,
        }
    }
}

impl Corrugation {
    /// The length of the sheet along x.
    pub fn length(&self) -> f32 {
        0.5 * self.wavelength * self.half_waves as f32
    }

    /// The mesh, centred on x = 0: one quad (two triangles) per half wave, facing +y.
    pub fn mesh(&self) -> Mesh {
        let x0 = -0.5 * self.length();
        let z = 0.5 * self.depth;
        let mut positions = Vec::new();
        for i in 0..=self.half_waves {
            let x = x0 + 0.5 * self.wavelength * i as f32;
            let y = if i % 2 == 0 {
                self.amplitude
            } else {
                -self.amplitude
            };
            positions.push(Vec3::new(x, y, -z));
            positions.push(Vec3::new(x, y, z));
        }
        let mut triangles = Vec::new();
        for i in 0..self.half_waves {
            let (a, b, c, d) = (2 * i, 2 * i + 1, 2 * i + 3, 2 * i + 2);
            // Diagonals alternate, so each vertex has as many triangles (and as much area and
            // angle) on its rising side as on its falling side. Both windings face +y.
            if i % 2 == 0 {
                triangles.push([a, b, c]);
                triangles.push([a, c, d]);
            } else {
                triangles.push([a, b, d]);
                triangles.push([b, c, d]);
            }
        }
        Mesh::new(positions, triangles).expect("the corrugation is a valid mesh")
    }

    /// The true unit normal of the smooth sheet at model-space `x` (centred like the mesh).
    pub fn true_normal(&self, x: f32) -> Vec3 {
        let k = std::f32::consts::TAU / self.wavelength;
        let phase = k * (x + 0.5 * self.length());
        // y = A cos(k x): dy/dx = -A k sin(k x); the normal is (-dy/dx, 1, 0), normalised.
        Vec3::new(self.amplitude * k * phase.sin(), 1.0, 0.0).normalize()
    }
}

/// A cube from -1 to 1 with its 8 corners shared by all faces, as an OBJ file without normals
/// gives it. Its averaged vertex normals point along the diagonals (slide 38).
pub fn welded_cube() -> Mesh {
    let positions: Vec<Vec3> = (0..8)
        .map(|i| {
            Vec3::new(
                if i & 1 == 0 { -1.0 } else { 1.0 },
                if i & 2 == 0 { -1.0 } else { 1.0 },
                if i & 4 == 0 { -1.0 } else { 1.0 },
            )
        })
        .collect();
    // Each face counter-clockwise from outside.
    let quads = [
        [1, 3, 7, 5], // +x
        [0, 4, 6, 2], // -x
        [2, 6, 7, 3], // +y
        [0, 1, 5, 4], // -y
        [4, 5, 7, 6], // +z
        [0, 2, 3, 1], // -z
    ];
    let triangles = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    Mesh::new(positions, triangles).expect("the cube is a valid mesh")
}

/// The true unit normal of the cube `-1..1` at a model-space point on its surface: the axis of
/// the largest coordinate.
pub fn cube_true_normal(p: Vec3) -> Vec3 {
    let a = p.abs();
    if a.x >= a.y && a.x >= a.z {
        Vec3::new(p.x.signum(), 0.0, 0.0)
    } else if a.y >= a.z {
        Vec3::new(0.0, p.y.signum(), 0.0)
    } else {
        Vec3::new(0.0, 0.0, p.z.signum())
    }
}

/// A grid of quads over `x, z` in `-1..1`, facing +y, on the gently curved surface
/// `y = bulge (1 - x^2) (1 - z^2)`, where the quads flagged in `split` (row-major, `n x n`) are
/// each divided into four. Wherever a divided quad meets an undivided one, the midpoint of their
/// shared edge is a T-junction: a vertex of the small quads that lies on the big quad's edge
/// without being one of its vertices (slide 37).
///
/// Returns the mesh and the positions of the T-junctions it contains.
pub fn split_grid(n: u32, bulge: f32, split: &[bool]) -> (Mesh, Vec<Vec3>) {
    assert_eq!(split.len(), (n * n) as usize, "one flag per quad");
    let size = 2.0 / n as f32;
    // Vertices on a grid of half steps, created on demand; a T-vertex sits on the big quad's
    // straight edge, so its height is the mean of the edge's ends, not the surface's.
    let half = 2 * n + 1;
    let mut index = vec![u32::MAX; (half * half) as usize];
    let mut positions = Vec::new();
    let surface = |i: u32, j: u32| {
        let x = -1.0 + 0.5 * size * i as f32;
        let z = -1.0 + 0.5 * size * j as f32;
        Vec3::new(x, bulge * (1.0 - x * x) * (1.0 - z * z), z)
    };
    let is_split = |qi: i64, qj: i64| {
        qi >= 0 && qj >= 0 && qi < n as i64 && qj < n as i64 && split[(qj * n as i64 + qi) as usize]
    };
    let mut vertex = |i: u32, j: u32, positions: &mut Vec<Vec3>| -> u32 {
        let k = (j * half + i) as usize;
        if index[k] == u32::MAX {
            let p = if i % 2 == 1 && j.is_multiple_of(2) {
                0.5 * (surface(i - 1, j) + surface(i + 1, j))
            } else if j % 2 == 1 && i.is_multiple_of(2) {
                0.5 * (surface(i, j - 1) + surface(i, j + 1))
            } else {
                surface(i, j)
            };
            index[k] = positions.len() as u32;
            positions.push(p);
        }
        index[k]
    };
    let mut triangles = Vec::new();
    let mut junctions = Vec::new();
    for qj in 0..n {
        for qi in 0..n {
            let (i, j) = (2 * qi, 2 * qj);
            if split[(qj * n + qi) as usize] {
                for (di, dj) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    quad(
                        &mut triangles,
                        &mut positions,
                        &mut vertex,
                        i + di,
                        j + dj,
                        1,
                    );
                }
                // Edge midpoints shared with an undivided neighbour are T-junctions.
                for (ni, nj, mi, mj) in [
                    (qi as i64 - 1, qj as i64, i, j + 1),
                    (qi as i64 + 1, qj as i64, i + 2, j + 1),
                    (qi as i64, qj as i64 - 1, i + 1, j),
                    (qi as i64, qj as i64 + 1, i + 1, j + 2),
                ] {
                    let inside = ni >= 0 && nj >= 0 && ni < n as i64 && nj < n as i64;
                    if inside && !is_split(ni, nj) {
                        let v = vertex(mi, mj, &mut positions);
                        junctions.push(positions[v as usize]);
                    }
                }
            } else {
                quad(&mut triangles, &mut positions, &mut vertex, i, j, 2);
            }
        }
    }
    let mesh = Mesh::new(positions, triangles).expect("the grid is a valid mesh");
    (mesh, junctions)
}

/// Two triangles for the quad with corner `(i, j)` and side `s` on the half-step grid.
fn quad(
    triangles: &mut Vec<[u32; 3]>,
    positions: &mut Vec<Vec3>,
    vertex: &mut impl FnMut(u32, u32, &mut Vec<Vec3>) -> u32,
    i: u32,
    j: u32,
    s: u32,
) {
    let a = vertex(i, j, positions);
    let b = vertex(i, j + s, positions);
    let c = vertex(i + s, j + s, positions);
    let d = vertex(i + s, j, positions);
    // Facing +y as the plane primitive does: z before x.
    triangles.push([a, b, c]);
    triangles.push([a, c, d]);
}

/// The gallery's T-junction specimen: a 4 x 4 grid whose right half is divided, so that the
/// four quads along `x = 0` carry a T-junction each.
pub fn tjunction_grid() -> (Mesh, Vec<Vec3>) {
    let n = 4;
    let split: Vec<bool> = (0..n * n).map(|k| k % n >= n / 2).collect();
    split_grid(n, 0.35, &split)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::normals::{NormalMode, face_normal, vertex_normals};

    #[test]
    fn corrugated_vertex_normals_are_all_parallel() {
        let c = Corrugation::default();
        let m = c.mesh();
        // Every vertex but those of the two end columns, which have a single face.
        for mode in [NormalMode::Average, NormalMode::Area, NormalMode::Angle] {
            let normals = vertex_normals(&m, mode);
            for n in &normals[2..normals.len() - 2] {
                assert!((*n - Vec3::Y).length() < 1e-5, "{mode:?} {n}");
            }
        }
        // ...although the faces are steep.
        let tilt = face_normal(m.corners(0))
            .angle_between(Vec3::Y)
            .to_degrees();
        assert!(tilt > 40.0, "{tilt}");
        // The true normal is vertical at crests and troughs and steepest between them.
        let x0 = -0.5 * c.length();
        assert!((c.true_normal(x0) - Vec3::Y).length() < 1e-5);
        let mid = c.true_normal(x0 + 0.25 * c.wavelength);
        assert!(mid.angle_between(Vec3::Y).to_degrees() > 50.0);
    }

    #[test]
    fn welded_cube_faces_point_outwards() {
        let m = welded_cube();
        for t in 0..m.triangles().len() {
            let c = m.corners(t);
            let centroid = (c[0] + c[1] + c[2]) / 3.0;
            let n = face_normal(c);
            assert!((n - cube_true_normal(centroid)).length() < 1e-6);
        }
    }

    #[test]
    fn split_grid_plants_a_junction_per_mixed_edge() {
        let (m, junctions) = tjunction_grid();
        assert_eq!(junctions.len(), 4);
        for t in 0..m.triangles().len() {
            assert!(face_normal(m.corners(t)).y > 0.5, "faces up");
        }
    }
}
