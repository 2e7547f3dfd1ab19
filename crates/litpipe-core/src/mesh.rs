//! Triangle meshes: flat arrays of positions, normals, optional vertex colours and texture
//! coordinates, and index triples.
//!
//! A [`Mesh`] is always valid once built: every index is in range and every coordinate is finite.
//! Front faces wind counter-clockwise as seen from outside, so the face normal of the triangle
//! `[a, b, c]` is `(B - A) x (C - A)` (slide 23).

use glam::{Vec2, Vec3, Vec4};
use std::sync::OnceLock;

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
    /// A position, normal or colour is NaN or infinite.
    #[error("{what} {index} is not finite: {value:?}")]
    NotFinite {
        /// "position", "normal", "colour" or "texture coordinate".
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
    /// A per-vertex attribute array does not have one value per vertex.
    #[error("the mesh has {n_vertices} vertices but {n_values} {what}")]
    AttributeCount {
        /// "colours" or "texture coordinates".
        what: &'static str,
        /// Number of vertices.
        n_vertices: usize,
        /// Number of values given.
        n_values: usize,
    },
    /// More vertices than a `u32` index can address.
    #[error("the mesh has {0} vertices; at most 2^32 - 1 are supported")]
    TooManyVertices(usize),
}

/// An indexed triangle mesh.
#[derive(Clone, Default)]
pub struct Mesh {
    positions: Vec<Vec3>,
    /// One unit normal per vertex, or empty when the mesh has none yet.
    normals: Vec<Vec3>,
    /// One linear RGB colour per vertex, or empty. It multiplies the material's `Oa` and `Od`
    /// at the vertex (the contract's vertex colours).
    colors: Vec<Vec3>,
    /// One texture coordinate per vertex, or empty, with `(0, 0)` at the image's bottom-left
    /// (OpenGL's and OBJ's convention; glTF's top-left ones are flipped when read).
    uvs: Vec<Vec2>,
    triangles: Vec<[u32; 3]>,
    /// The triangles' [`Cluster`]s, built the first time a renderer asks for them; they depend
    /// on the positions and triangles only, which never change once the mesh is built.
    clusters: OnceLock<Vec<Cluster>>,
}

impl PartialEq for Mesh {
    /// Meshes are equal when their arrays are: whether the clusters were built yet does not
    /// matter.
    fn eq(&self, other: &Self) -> bool {
        self.positions == other.positions
            && self.normals == other.normals
            && self.colors == other.colors
            && self.uvs == other.uvs
            && self.triangles == other.triangles
    }
}

impl std::fmt::Debug for Mesh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Mesh")
            .field("positions", &self.positions)
            .field("normals", &self.normals)
            .field("colors", &self.colors)
            .field("uvs", &self.uvs)
            .field("triangles", &self.triangles)
            .finish_non_exhaustive()
    }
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
            colors: Vec::new(),
            uvs: Vec::new(),
            triangles,
            clusters: OnceLock::new(),
        })
    }

    /// The mesh with one linear RGB colour per vertex (or none, if `colors` is empty).
    pub fn with_colors(mut self, colors: Vec<Vec3>) -> Result<Self, MeshError> {
        if !colors.is_empty() {
            check_count("colours", self.positions.len(), colors.len())?;
            check_finite("colour", &colors)?;
        }
        self.colors = colors;
        Ok(self)
    }

    /// The mesh with one texture coordinate per vertex (or none, if `uvs` is empty), `(0, 0)`
    /// at the image's bottom-left.
    pub fn with_uvs(mut self, uvs: Vec<Vec2>) -> Result<Self, MeshError> {
        if !uvs.is_empty() {
            check_count("texture coordinates", self.positions.len(), uvs.len())?;
            if let Some(index) = uvs.iter().position(|v| !v.is_finite()) {
                let v = uvs[index];
                return Err(MeshError::NotFinite {
                    what: "texture coordinate",
                    index,
                    value: [v.x, v.y, 0.0],
                });
            }
        }
        self.uvs = uvs;
        Ok(self)
    }

    /// Vertex positions, in model space.
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// Unit vertex normals, one per vertex, or an empty slice.
    pub fn normals(&self) -> &[Vec3] {
        &self.normals
    }

    /// Linear RGB vertex colours, one per vertex, or an empty slice.
    pub fn colors(&self) -> &[Vec3] {
        &self.colors
    }

    /// Whether the mesh carries vertex colours.
    pub fn has_colors(&self) -> bool {
        !self.colors.is_empty()
    }

    /// Texture coordinates, one per vertex (`(0, 0)` at the image's bottom-left), or an empty
    /// slice.
    pub fn uvs(&self) -> &[Vec2] {
        &self.uvs
    }

    /// The mesh made of triangles `which` of this one (in that order), with only the vertices
    /// they use, renumbered in order of first use, and their normals, colours and texture
    /// coordinates.
    pub fn submesh(&self, which: impl IntoIterator<Item = usize>) -> Mesh {
        let mut new_index = vec![u32::MAX; self.positions.len()];
        let mut used: Vec<u32> = Vec::new();
        let triangles: Vec<[u32; 3]> = which
            .into_iter()
            .map(|t| {
                self.triangles[t].map(|v| {
                    let slot = &mut new_index[v as usize];
                    if *slot == u32::MAX {
                        *slot = used.len() as u32;
                        used.push(v);
                    }
                    *slot
                })
            })
            .collect();
        let pick = |values: &[Vec3]| -> Vec<Vec3> {
            if values.is_empty() {
                Vec::new()
            } else {
                used.iter().map(|&v| values[v as usize]).collect()
            }
        };
        Mesh {
            positions: pick(&self.positions),
            normals: pick(&self.normals),
            colors: pick(&self.colors),
            uvs: if self.uvs.is_empty() {
                Vec::new()
            } else {
                used.iter().map(|&v| self.uvs[v as usize]).collect()
            },
            triangles,
            clusters: OnceLock::new(),
        }
    }

    /// Copies vertex `from`'s colour and texture coordinate (where the mesh has them) onto the
    /// end of `colors` and `uvs`: for functions that split vertices.
    pub(crate) fn copy_attributes(&self, from: u32, colors: &mut Vec<Vec3>, uvs: &mut Vec<Vec2>) {
        if let Some(c) = self.colors.get(from as usize) {
            colors.push(*c);
        }
        if let Some(uv) = self.uvs.get(from as usize) {
            uvs.push(*uv);
        }
    }

    /// Replaces the colours and texture coordinates (each empty or one per vertex, already
    /// checked).
    pub(crate) fn set_attributes_unchecked(&mut self, colors: Vec<Vec3>, uvs: Vec<Vec2>) {
        debug_assert!(colors.is_empty() || colors.len() == self.positions.len());
        debug_assert!(uvs.is_empty() || uvs.len() == self.positions.len());
        self.colors = colors;
        self.uvs = uvs;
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

    /// The [`Cluster`] of every [`CLUSTER`] consecutive triangles (the last may hold fewer),
    /// built on first use, in parallel on the current rayon pool.
    ///
    /// Not to be called from inside a rayon task that other tasks calling it may run beside:
    /// a thread waiting for the build steals work, and a stolen call on the same thread would
    /// wait for itself (rayon#1251). The renderer builds them between stages and setup reads
    /// them with [`Mesh::built_clusters`].
    pub(crate) fn clusters(&self) -> &[Cluster] {
        self.clusters.get_or_init(|| {
            use rayon::prelude::*;
            self.triangles
                .par_chunks(CLUSTER)
                .map(|tris| Cluster::of(&self.positions, tris))
                .collect()
        })
    }

    /// The clusters if [`Mesh::clusters`] has built them, without building them.
    pub(crate) fn built_clusters(&self) -> Option<&[Cluster]> {
        self.clusters.get().map(Vec::as_slice)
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

/// Consecutive triangles per [`Cluster`].
pub(crate) const CLUSTER: usize = 64;

/// Where a run of [`CLUSTER`] consecutive triangles lies and which way they face: a sphere
/// around their corners and a cone around their face normals (the normal cones of Shirman and
/// Abi-Ezzi 1993, which meshoptimizer builds per meshlet). When the eye sees the back of every
/// triangle the bounds allow, back-face culling drops the whole run without looking at its
/// triangles one by one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Cluster {
    center: Vec3,
    radius: f32,
    /// The unit mean of the triangles' unit face normals.
    axis: Vec3,
    /// The sine of the largest angle between `axis` and a face normal; 2 where no bound holds
    /// (normals over more than a hemisphere, or a triangle without a normal).
    sin_spread: f32,
}

/// The relative slack of [`Cluster::faces_away`], far above the rounding of its `f32`
/// arithmetic: a cluster within this of a silhouette is left to the per-triangle test. (That
/// test decides on corners snapped to 1/256 pixel, which can flip the winding of a triangle
/// far smaller than a pixel or nearly edge-on; no slack on the cluster covers that, see
/// `setup_chunk`.)
const CLUSTER_SLACK: f32 = 1e-3;

impl Cluster {
    /// The bounds of triangles `tris` (at most [`CLUSTER`]) of a mesh with vertex positions
    /// `positions`. One pass gathers the corners and the unit face normals, a second over
    /// those bounds them.
    fn of(positions: &[Vec3], tris: &[[u32; 3]]) -> Self {
        debug_assert!(tris.len() <= CLUSTER);
        let mut corners = [Vec3::ZERO; 3 * CLUSTER];
        let mut normals = [Vec3::ZERO; CLUSTER];
        let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
        let (mut sum, mut degenerate) = (Vec3::ZERO, false);
        for (k, t) in tris.iter().enumerate() {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            corners[3 * k..3 * k + 3].copy_from_slice(&[a, b, c]);
            (lo, hi) = (lo.min(a.min(b).min(c)), hi.max(a.max(b).max(c)));
            match (b - a).cross(c - a).try_normalize() {
                Some(n) => (normals[k], sum) = (n, sum + n),
                None => degenerate = true,
            }
        }
        let center = 0.5 * (lo + hi);
        let radius = corners[..3 * tris.len()]
            .iter()
            .map(|p| p.distance_squared(center))
            .fold(0.0f32, f32::max)
            .sqrt();
        let cone = match sum.try_normalize() {
            Some(axis) if !degenerate => {
                let cos_spread = normals[..tris.len()]
                    .iter()
                    .map(|n| axis.dot(*n))
                    .fold(1.0f32, f32::min);
                (cos_spread > 0.0).then(|| (axis, (1.0 - cos_spread * cos_spread).max(0.0).sqrt()))
            }
            _ => None,
        };
        let (axis, sin_spread) = cone.unwrap_or((Vec3::ZERO, 2.0));
        Cluster {
            center,
            radius,
            axis,
            sin_spread,
        }
    }

    /// Whether the eye sees the back of every triangle of the cluster. `eye` is in model
    /// space: the eye's position with `w = 1`, or for an eye at infinity the direction
    /// towards it with `w = 0`.
    ///
    /// A triangle with unit normal `n` through corner `q` faces away when
    /// `n . (eye.xyz - q eye.w) < 0`. With `d = eye.xyz - center eye.w`, every such vector
    /// lies within `r = radius |eye.w|` of `d`; every `n` lies within the spread of `axis`,
    /// so all of them face away when `axis . d + r < -sin(spread) (|d| + r)`. NaN (a singular
    /// transform) culls nothing.
    pub(crate) fn faces_away(&self, eye: Vec4) -> bool {
        let d = eye.truncate() - self.center * eye.w;
        let r = self.radius * eye.w.abs();
        let reach = d.length() + r;
        self.axis.dot(d) + r < -(self.sin_spread + CLUSTER_SLACK) * reach
    }
}

fn check_count(what: &'static str, n_vertices: usize, n_values: usize) -> Result<(), MeshError> {
    if n_values == n_vertices {
        Ok(())
    } else {
        Err(MeshError::AttributeCount {
            what,
            n_vertices,
            n_values,
        })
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
    fn a_cluster_faces_away_only_where_every_triangle_does() {
        // Two squares facing +z, at z = 0 and z = 1: from z = 0.5 the eye sees the front of
        // the lower one and the back of the upper one.
        let square = |z: f32| {
            [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].map(|(x, y)| Vec3::new(x, y, z))
        };
        let positions: Vec<Vec3> = [square(0.0), square(1.0)].concat();
        let tris = [[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]];
        let c = Cluster::of(&positions, &tris);
        assert_eq!(c.sin_spread, 0.0);
        let at = |x: f32, y: f32, z: f32| c.faces_away(Vec4::new(x, y, z, 1.0));
        assert!(at(0.3, 0.2, -2.0), "below both");
        assert!(
            !at(0.3, 0.2, 0.5),
            "between them: the lower one faces the eye"
        );
        assert!(
            !at(0.3, 0.2, -0.01),
            "just below the lower one: within the slack"
        );
        assert!(!at(0.0, 0.0, 3.0), "above both");
        // Far off to the side, below both but nearly in their planes: within the slack.
        assert!(!at(1e4, 0.0, -0.5));
        // An eye at infinity: only the direction counts.
        assert!(c.faces_away(Vec4::new(0.1, 0.0, -1.0, 0.0)));
        assert!(!c.faces_away(Vec4::new(1.0, 0.0, 0.0, 0.0)));
        assert!(!c.faces_away(Vec4::new(f32::NAN, 0.0, -1.0, 1.0)));

        // Normals spread over more than a hemisphere (a closed cube), or a degenerate
        // triangle: never culled.
        let cube = crate::primitives::Primitive::Cube { size: 2.0 }.mesh();
        let c = Cluster::of(cube.positions(), cube.triangles());
        assert!(!c.faces_away(Vec4::new(0.0, 0.0, -100.0, 1.0)));
        let c = Cluster::of(&positions, &[[0, 1, 2], [0, 0, 3]]);
        assert!(!c.faces_away(Vec4::new(0.3, 0.2, -2.0, 1.0)));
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
