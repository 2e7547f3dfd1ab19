//! Mesh topology: what `litpipe mesh check` reports and `litpipe mesh fix` repairs.
//!
//! Pure computation on a [`Mesh`]. Edges are taken between *welded* vertices (vertices closer
//! than the tolerance count as one), so a mesh whose vertices are split for normals (a cube
//! with sharp edges) still has closed, manifold edges; the split vertices are reported as
//! duplicates.
//!
//! A T-junction (slide 37) is a vertex that lies on the inside of an edge of a triangle without
//! being one of that triangle's vertices: the triangles on one side of the edge are shaded with
//! a value at that vertex that the triangle on the other side never sees, and the shading jumps
//! along the edge. [`split_t_junctions`] repairs them by splitting the long edge's triangle at
//! the junction vertices.

use crate::mesh::Mesh;
use glam::{IVec3, Vec3};
use std::collections::HashMap;

/// The default tolerance relative to the diagonal of the mesh's bounding box.
pub const RELATIVE_TOLERANCE: f32 = 1e-5;

/// The absolute tolerance [`RELATIVE_TOLERANCE`] gives for `mesh`.
pub fn default_tolerance(mesh: &Mesh) -> f32 {
    let diagonal = mesh.bounds().map_or(1.0, |(lo, hi)| (hi - lo).length());
    (RELATIVE_TOLERANCE * diagonal).max(f32::MIN_POSITIVE)
}

/// One T-junction: `vertex` lies on the inside of the edge `edge` of `triangles`.
#[derive(Debug, Clone, PartialEq)]
pub struct TJunction {
    /// The vertex on the edge.
    pub vertex: u32,
    /// Its position.
    pub position: Vec3,
    /// The edge's two vertices.
    pub edge: [u32; 2],
    /// The triangles that have this edge (and not the vertex).
    pub triangles: Vec<usize>,
    /// Where the vertex lies along the edge, from 0 at `edge[0]` to 1 at `edge[1]`.
    pub t: f32,
}

/// Everything `mesh check` reports. Vertex indices are the mesh's own; an edge is named by the
/// first vertex (lowest index) of each of its two welded ends.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Report {
    /// Number of triangles.
    pub triangles: usize,
    /// Number of vertices.
    pub vertices: usize,
    /// Number of distinct positions (vertices after welding).
    pub welded_vertices: usize,
    /// The tolerance used, in model units.
    pub tolerance: f32,
    /// Triangles with two coinciding corners or a height below the tolerance.
    pub degenerate_triangles: Vec<usize>,
    /// Groups of two or more vertices at the same position.
    pub duplicate_vertices: Vec<Vec<u32>>,
    /// Edges of exactly one triangle.
    pub boundary_edges: Vec<[u32; 2]>,
    /// Edges of three or more triangles.
    pub non_manifold_edges: Vec<[u32; 2]>,
    /// Triangles whose winding disagrees with their neighbours': in each connected part, the
    /// smaller of the two orientation classes.
    pub inconsistent_winding: Vec<usize>,
    /// Every T-junction.
    pub t_junctions: Vec<TJunction>,
}

/// Welded vertex ids: `rep[v]` is the lowest-indexed vertex within `tolerance` of the first
/// vertex of its cluster (greedy, in index order).
pub fn weld_map(positions: &[Vec3], tolerance: f32) -> Vec<u32> {
    let cell = |p: Vec3| (p / tolerance).floor().as_ivec3();
    let mut cells: HashMap<IVec3, Vec<u32>> = HashMap::new();
    let mut rep = Vec::with_capacity(positions.len());
    for (v, &p) in positions.iter().enumerate() {
        let c = cell(p);
        let mut found = None;
        'search: for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    if let Some(list) = cells.get(&(c + IVec3::new(dx, dy, dz)))
                        && let Some(&r) = list
                            .iter()
                            .find(|&&r| positions[r as usize].distance(p) <= tolerance)
                    {
                        found = Some(r);
                        break 'search;
                    }
                }
            }
        }
        match found {
            Some(r) => rep.push(r),
            None => {
                cells.entry(c).or_default().push(v as u32);
                rep.push(v as u32);
            }
        }
    }
    rep
}

/// The triangles around each undirected welded edge, with the direction each traverses it in
/// (`true` when it runs from the lower to the higher id).
type EdgeMap = HashMap<[u32; 2], Vec<(usize, bool)>>;

fn edge_map(triangles: &[[u32; 3]], rep: &[u32]) -> EdgeMap {
    let mut edges: EdgeMap = HashMap::new();
    for (t, tri) in triangles.iter().enumerate() {
        let w = tri.map(|v| rep[v as usize]);
        if w[0] == w[1] || w[1] == w[2] || w[0] == w[2] {
            continue;
        }
        for k in 0..3 {
            let (a, b) = (w[k], w[(k + 1) % 3]);
            edges
                .entry([a.min(b), a.max(b)])
                .or_default()
                .push((t, a < b));
        }
    }
    edges
}

/// Analyses `mesh` with the given tolerance (see [`default_tolerance`]).
pub fn check(mesh: &Mesh, tolerance: f32) -> Report {
    let positions = mesh.positions();
    let triangles = mesh.triangles();
    let rep = weld_map(positions, tolerance);

    let mut groups: HashMap<u32, Vec<u32>> = HashMap::new();
    for (v, &r) in rep.iter().enumerate() {
        groups.entry(r).or_default().push(v as u32);
    }
    let welded_vertices = groups.len();
    let mut duplicate_vertices: Vec<Vec<u32>> =
        groups.into_values().filter(|g| g.len() > 1).collect();
    duplicate_vertices.sort();

    let degenerate_triangles = (0..triangles.len())
        .filter(|&t| is_degenerate(mesh, &rep, t, tolerance))
        .collect();

    let edges = edge_map(triangles, &rep);
    let mut boundary_edges = Vec::new();
    let mut non_manifold_edges = Vec::new();
    for (&edge, around) in &edges {
        match around.len() {
            1 => boundary_edges.push(edge),
            2 => {}
            _ => non_manifold_edges.push(edge),
        }
    }
    boundary_edges.sort();
    non_manifold_edges.sort();

    Report {
        triangles: triangles.len(),
        vertices: positions.len(),
        welded_vertices,
        tolerance,
        degenerate_triangles,
        duplicate_vertices,
        boundary_edges,
        non_manifold_edges,
        inconsistent_winding: inconsistent_winding(triangles.len(), &edges),
        t_junctions: t_junctions(mesh, &rep, &edges, tolerance),
    }
}

fn is_degenerate(mesh: &Mesh, rep: &[u32], t: usize, tolerance: f32) -> bool {
    let w = mesh.triangles()[t].map(|v| rep[v as usize]);
    if w[0] == w[1] || w[1] == w[2] || w[0] == w[2] {
        return true;
    }
    let [a, b, c] = mesh.corners(t);
    let longest = (b - a).length().max((c - b).length()).max((a - c).length());
    // Twice the area over the longest side is the smallest height.
    (b - a).cross(c - a).length() <= tolerance * longest
}

/// Flood-fills orientations over manifold edges and returns, per connected part, the smaller
/// class of triangles (those that would have to be flipped to agree with the rest).
fn inconsistent_winding(n_triangles: usize, edges: &EdgeMap) -> Vec<usize> {
    let mut neighbours: Vec<Vec<(usize, bool)>> = vec![Vec::new(); n_triangles];
    for around in edges.values() {
        if let [(t, dt), (u, du)] = around[..] {
            // Two triangles agree when they run along their shared edge in opposite directions.
            let agree = dt != du;
            neighbours[t].push((u, agree));
            neighbours[u].push((t, agree));
        }
    }
    let mut flip: Vec<Option<bool>> = vec![None; n_triangles];
    let mut out = Vec::new();
    for seed in 0..n_triangles {
        if flip[seed].is_some() || neighbours[seed].is_empty() {
            continue;
        }
        flip[seed] = Some(false);
        let mut part = vec![seed];
        let mut stack = vec![seed];
        while let Some(t) = stack.pop() {
            let ft = flip[t].unwrap_or(false);
            for &(u, agree) in &neighbours[t] {
                if flip[u].is_none() {
                    flip[u] = Some(if agree { ft } else { !ft });
                    part.push(u);
                    stack.push(u);
                }
            }
        }
        let flipped: Vec<usize> = part
            .iter()
            .copied()
            .filter(|&t| flip[t] == Some(true))
            .collect();
        if 2 * flipped.len() <= part.len() {
            out.extend(flipped);
        } else {
            out.extend(part.iter().copied().filter(|&t| flip[t] == Some(false)));
        }
    }
    out.sort_unstable();
    out
}

/// Every vertex strictly inside an edge (within `tolerance`) that is not a corner of the edge's
/// triangles.
fn t_junctions(mesh: &Mesh, rep: &[u32], edges: &EdgeMap, tolerance: f32) -> Vec<TJunction> {
    let positions = mesh.positions();
    let triangles = mesh.triangles();
    let mut used: Vec<u32> = triangles
        .iter()
        .flatten()
        .map(|&v| rep[v as usize])
        .collect();
    used.sort_unstable();
    used.dedup();
    if edges.is_empty() {
        return Vec::new();
    }
    let mean_edge = edges
        .keys()
        .map(|&[a, b]| positions[a as usize].distance(positions[b as usize]))
        .sum::<f32>()
        / edges.len() as f32;
    let h = mean_edge.max(4.0 * tolerance).max(f32::MIN_POSITIVE);
    let cell = |p: Vec3| (p / h).floor().as_ivec3();
    let mut grid: HashMap<IVec3, Vec<u32>> = HashMap::new();
    for &v in &used {
        grid.entry(cell(positions[v as usize])).or_default().push(v);
    }

    let mut keys: Vec<&[u32; 2]> = edges.keys().collect();
    keys.sort();
    let mut out = Vec::new();
    let mut candidates = Vec::new();
    for &edge in keys {
        let [a, b] = edge;
        let (pa, pb) = (positions[a as usize], positions[b as usize]);
        let length = pa.distance(pb);
        if length <= 2.0 * tolerance {
            continue;
        }
        // Walk the edge in steps of a cell and look in the 27 cells around each step.
        candidates.clear();
        let steps = (length / h).ceil() as usize + 1;
        for s in 0..=steps {
            let c = cell(pa.lerp(pb, s as f32 / steps as f32));
            for dz in -1..=1 {
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        if let Some(list) = grid.get(&(c + IVec3::new(dx, dy, dz))) {
                            candidates.extend_from_slice(list);
                        }
                    }
                }
            }
        }
        candidates.sort_unstable();
        candidates.dedup();
        let around = &edges[&edge];
        for &v in &candidates {
            if v == a || v == b {
                continue;
            }
            let p = positions[v as usize];
            let t = (p - pa).dot(pb - pa) / (length * length);
            let on_edge = p.distance(pa.lerp(pb, t)) <= tolerance;
            let inside = p.distance(pa) > tolerance && p.distance(pb) > tolerance;
            if !(on_edge && inside && t > 0.0 && t < 1.0) {
                continue;
            }
            let corner_of = |tri: usize| triangles[tri].iter().any(|&w| rep[w as usize] == v);
            if around.iter().any(|&(tri, _)| corner_of(tri)) {
                continue;
            }
            out.push(TJunction {
                vertex: v,
                position: p,
                edge,
                triangles: around.iter().map(|&(tri, _)| tri).collect(),
                t,
            });
        }
    }
    out
}

/// Merges vertices closer than `tolerance` into the first of them and drops the triangles that
/// collapse (two corners on one vertex). The result has no normals; returns it with the number
/// of vertices merged away and of triangles dropped.
pub fn weld(mesh: &Mesh, tolerance: f32) -> (Mesh, usize, usize) {
    let rep = weld_map(mesh.positions(), tolerance);
    let mut new_index = vec![u32::MAX; rep.len()];
    let mut positions = Vec::new();
    for (v, &r) in rep.iter().enumerate() {
        if r as usize == v {
            new_index[v] = positions.len() as u32;
            positions.push(mesh.positions()[v]);
        }
    }
    let mut dropped = 0;
    let mut triangles = Vec::with_capacity(mesh.triangles().len());
    for tri in mesh.triangles() {
        let t = tri.map(|v| new_index[rep[v as usize] as usize]);
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            dropped += 1;
        } else {
            triangles.push(t);
        }
    }
    let merged = mesh.positions().len() - positions.len();
    let out = Mesh::new(positions, triangles).expect("welding keeps a mesh valid");
    (out, merged, dropped)
}

/// Splits every triangle whose edge carries T-junction vertices into a fan from its opposite
/// corner through those vertices, until no T-junction is left (or after a few rounds for
/// meshes where a split keeps uncovering new ones). Vertices are kept as they are (weld first);
/// normals are dropped. Returns the mesh and the number of junctions repaired.
pub fn split_t_junctions(mesh: &Mesh, tolerance: f32) -> (Mesh, usize) {
    let mut current = Mesh::new(mesh.positions().to_vec(), mesh.triangles().to_vec())
        .expect("a copy of a valid mesh is valid");
    let mut before = None;
    let mut round = 0;
    let left = loop {
        let report = check(&current, tolerance);
        let left = report.t_junctions.len();
        before.get_or_insert(left);
        if left == 0 || round == 8 {
            break left;
        }
        round += 1;
        let mut on_edge: HashMap<[u32; 2], Vec<(f32, u32)>> = HashMap::new();
        for j in &report.t_junctions {
            on_edge.entry(j.edge).or_default().push((j.t, j.vertex));
        }
        for list in on_edge.values_mut() {
            list.sort_by(|x, y| x.0.total_cmp(&y.0));
        }
        let rep = weld_map(current.positions(), tolerance);
        let mut triangles = Vec::with_capacity(current.triangles().len() + 2 * left);
        for tri in current.triangles() {
            let w = tri.map(|v| rep[v as usize]);
            let split = (0..3).find_map(|k| {
                let (a, b) = (w[k], w[(k + 1) % 3]);
                on_edge
                    .get(&[a.min(b), a.max(b)])
                    .map(|list| (k, a < b, list))
            });
            let Some((k, forward, list)) = split else {
                triangles.push(*tri);
                continue;
            };
            // The edge tri[k] -> tri[k+1] with its junctions in that order; fan from tri[k+2].
            let mut chain = vec![tri[k]];
            if forward {
                chain.extend(list.iter().map(|&(_, v)| v));
            } else {
                chain.extend(list.iter().rev().map(|&(_, v)| v));
            }
            chain.push(tri[(k + 1) % 3]);
            let apex = tri[(k + 2) % 3];
            for pair in chain.windows(2) {
                triangles.push([pair[0], pair[1], apex]);
            }
        }
        current = Mesh::new(current.positions().to_vec(), triangles)
            .expect("splitting keeps a mesh valid");
    };
    (current, before.unwrap_or(0) - left)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::Primitive;

    #[test]
    fn a_closed_split_cube_is_clean_but_has_duplicates() {
        let cube = Primitive::Cube { size: 2.0 }.mesh();
        let r = check(&cube, default_tolerance(&cube));
        assert_eq!((r.triangles, r.vertices, r.welded_vertices), (12, 24, 8));
        assert_eq!(r.duplicate_vertices.len(), 8);
        assert!(r.boundary_edges.is_empty() && r.non_manifold_edges.is_empty());
        assert!(r.inconsistent_winding.is_empty() && r.t_junctions.is_empty());
        assert!(r.degenerate_triangles.is_empty());
    }

    #[test]
    fn a_flipped_face_is_found() {
        let cube = crate::specimens::welded_cube();
        let (p, _, mut t) = cube.into_parts();
        t[3].swap(1, 2);
        let m = Mesh::new(p, t).unwrap();
        let r = check(&m, 1e-6);
        assert_eq!(r.inconsistent_winding, vec![3]);
    }

    #[test]
    fn degenerate_and_non_manifold_triangles_are_found() {
        let p = vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::Y,
            -Vec3::Y,
            Vec3::Z,
            2.0 * Vec3::X,
        ];
        let t = vec![[0, 1, 2], [1, 0, 3], [0, 1, 4], [0, 1, 5]];
        let m = Mesh::new(p, t).unwrap();
        let r = check(&m, 1e-6);
        assert_eq!(r.degenerate_triangles, vec![3]);
        assert_eq!(r.non_manifold_edges, vec![[0, 1]]);
    }
}
