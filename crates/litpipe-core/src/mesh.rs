//! Triangle meshes: flat arrays of positions, normals and index triples.
//!
//! A [`Mesh`] is always valid once built: every index is in range and every coordinate is finite.
//! Front faces wind counter-clockwise as seen from outside, so the face normal of the triangle
//! `[a, b, c]` is `(B - A) x (C - A)` (slide 23).

use glam::Vec3;

/// Why a mesh could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// A triangle refers to a vertex that does not exist.
    #[error("triangle {triangle} refers to vertex {index}, but the mesh has {n_vertices} vertices")]
    IndexOutOfRange {
        /// Index of the offending triangle.
        triangle: usize,
        /// The out-of-range vertex index.
        index: u32,
        /// Number of vertices in the mesh.
        n_vertices: usize,
    },
    /// A position or normal is NaN or infinite.
    #[error("{what} {index} is not finite: {value:?}")]
    NotFinite {
        /// "position" or "normal".
        what: &'static str,
        /// Index of the vertex.
        index: usize,
        /// The offending value.
        value: [f32; 3],
    },
    /// The normals array does not have one normal per vertex.
    #[error("the mesh has {n_vertices} vertices but {n_normals} normals")]
    NormalCount {
        /// Number of vertices.
        n_vertices: usize,
        /// Number of normals given.
        n_normals: usize,
    },
    /// More vertices than a `u32` index can address.
    #[error("the mesh has {0} vertices; at most 2^32 - 1 are supported")]
    TooManyVertices(usize),
}

/// An indexed triangle mesh.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    positions: Vec<Vec3>,
    /// One unit normal per vertex, or empty when the mesh has none yet.
    normals: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// Builds a mesh without normals, checking every index and coordinate.
    pub fn new(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Result<Self, MeshError> {
        Self::with_normals(positions, Vec::new(), triangles)
    }

    /// Builds a mesh with one normal per vertex (or none, if `normals` is empty).
    ///
    /// Normals are renormalised; a zero normal stays zero.
    pub fn with_normals(
        positions: Vec<Vec3>,
        mut normals: Vec<Vec3>,
        triangles: Vec<[u32; 3]>,
    ) -> Result<Self, MeshError> {
        if positions.len() >= u32::MAX as usize {
            return Err(MeshError::TooManyVertices(positions.len()));
        }
        check_finite("position", &positions)?;
        if !normals.is_empty() {
            if normals.len() != positions.len() {
                return Err(MeshError::NormalCount {
                    n_vertices: positions.len(),
                    n_normals: normals.len(),
                });
            }
            check_finite("normal", &normals)?;
            for n in &mut normals {
                *n = n.normalize_or_zero();
            }
        }
        let n_vertices = positions.len();
        for (triangle, tri) in triangles.iter().enumerate() {
            if let Some(&index) = tri.iter().find(|&&i| i as usize >= n_vertices) {
                return Err(MeshError::IndexOutOfRange {
                    triangle,
                    index,
                    n_vertices,
                });
            }
        }
        Ok(Mesh {
            positions,
            normals,
            triangles,
        })
    }

    /// Vertex positions, in model space.
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// Unit vertex normals, one per vertex, or an empty slice.
    pub fn normals(&self) -> &[Vec3] {
        &self.normals
    }

    /// Index triples, counter-clockwise from outside.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Whether the mesh carries vertex normals.
    pub fn has_normals(&self) -> bool {
        !self.normals.is_empty()
    }

    /// The three corner positions of triangle `t`.
    pub fn corners(&self, t: usize) -> [Vec3; 3] {
        self.triangles[t].map(|i| self.positions[i as usize])
    }

    /// Axis-aligned bounds `(min, max)`, or `None` for a mesh with no vertices.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let first = *self.positions.first()?;
        Some(
            self.positions
                .iter()
                .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p))),
        )
    }

    /// Replaces the normals (one per vertex, already unit length).
    pub(crate) fn set_normals_unchecked(&mut self, normals: Vec<Vec3>) {
        debug_assert_eq!(normals.len(), self.positions.len());
        self.normals = normals;
    }

    /// Splits the parts into their arrays.
    pub fn into_parts(self) -> (Vec<Vec3>, Vec<Vec3>, Vec<[u32; 3]>) {
        (self.positions, self.normals, self.triangles)
    }
}

fn check_finite(what: &'static str, values: &[Vec3]) -> Result<(), MeshError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(MeshError::NotFinite {
            what,
            index,
            value: values[index].to_array(),
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn out_of_range_index_is_an_error() {
        let err = Mesh::new(vec![Vec3::ZERO; 3], vec![[0, 1, 3]]).unwrap_err();
        assert_eq!(
            err.to_string(),
            "triangle 0 refers to vertex 3, but the mesh has 3 vertices"
        );
    }

    #[test]
    fn nan_position_is_an_error() {
        let err = Mesh::new(vec![Vec3::ZERO, Vec3::NAN], vec![]).unwrap_err();
        assert!(matches!(err, MeshError::NotFinite { index: 1, .. }));
    }

    #[test]
    fn bounds_cover_every_vertex() {
        let m = Mesh::new(
            vec![Vec3::new(1.0, -2.0, 0.0), Vec3::new(-1.0, 3.0, 5.0)],
            vec![],
        )
        .unwrap();
        assert_eq!(
            m.bounds(),
            Some((Vec3::new(-1.0, -2.0, 0.0), Vec3::new(1.0, 3.0, 5.0)))
        );
    }
}
