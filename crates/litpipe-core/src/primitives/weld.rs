//! Welding vertices that coincide, except across creases.

use glam::{IVec3, Vec3};
use std::collections::HashMap;

/// Collects vertices, merging each new one into an earlier vertex within `tolerance` of it
/// whose normal is within the crease angle; otherwise it stays a vertex of its own.
///
/// Positions are hashed into cubic cells of edge `tolerance`, so every vertex within
/// `tolerance` of a new one lies in one of the 27 cells around it: the search is exact, unlike
/// rounding to a grid, which separates close points that straddle a cell boundary.
pub(super) struct Welder {
    tolerance: f32,
    min_cos: f32,
    cells: HashMap<IVec3, Vec<u32>>,
    positions: Vec<Vec3>,
    /// The sum of the normals merged into each vertex; its direction is the vertex normal.
    normal_sums: Vec<Vec3>,
}

impl Welder {
    /// A welder merging within `tolerance` unless the normals differ by more than
    /// `crease_degrees`.
    pub(super) fn new(tolerance: f32, crease_degrees: f32) -> Self {
        Welder {
            tolerance,
            min_cos: crease_degrees.to_radians().cos(),
            cells: HashMap::new(),
            positions: Vec::new(),
            normal_sums: Vec::new(),
        }
    }

    fn cell(&self, p: Vec3) -> IVec3 {
        (p / self.tolerance).floor().as_ivec3()
    }

    /// The index of the vertex for `position` with unit `normal`, new or merged.
    pub(super) fn insert(&mut self, position: Vec3, normal: Vec3) -> u32 {
        let cell = self.cell(position);
        let mut best: Option<(u32, f32)> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(candidates) = self.cells.get(&(cell + IVec3::new(dx, dy, dz))) else {
                        continue;
                    };
                    for &i in candidates {
                        let k = i as usize;
                        if self.positions[k].distance(position) > self.tolerance {
                            continue;
                        }
                        let cos = self.normal_sums[k].normalize_or_zero().dot(normal);
                        if cos >= self.min_cos && best.is_none_or(|(_, c)| cos > c) {
                            best = Some((i, cos));
                        }
                    }
                }
            }
        }
        if let Some((i, _)) = best {
            self.normal_sums[i as usize] += normal;
            return i;
        }
        let i = self.positions.len() as u32;
        self.positions.push(position);
        self.normal_sums.push(normal);
        self.cells.entry(cell).or_default().push(i);
        i
    }

    /// The positions and the unit normals (each the mean direction of the merged normals).
    pub(super) fn finish(self) -> (Vec<Vec3>, Vec<Vec3>) {
        let normals = self
            .normal_sums
            .into_iter()
            .map(Vec3::normalize_or_zero)
            .collect();
        (self.positions, normals)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merges_close_points_with_similar_normals_only() {
        let mut w = Welder::new(1e-3, 60.0);
        let a = w.insert(Vec3::new(0.0, 0.0, 0.0), Vec3::Y);
        // Just across a cell boundary but within the tolerance: merged.
        let b = w.insert(
            Vec3::new(-0.0004, 0.0009, 0.0),
            Vec3::new(0.0, 1.0, 0.1).normalize(),
        );
        assert_eq!(a, b);
        // Same place, normal 90 degrees away: a crease, kept apart.
        let c = w.insert(Vec3::ZERO, Vec3::X);
        assert_ne!(a, c);
        // Same normal but too far: kept apart.
        let d = w.insert(Vec3::new(0.002, 0.0, 0.0), Vec3::Y);
        assert_ne!(a, d);
        // A normal 50 degrees from +y and 40 from +x qualifies for both vertices; it joins the
        // one closer in angle.
        let (sin, cos) = 50f32.to_radians().sin_cos();
        let e = w.insert(Vec3::ZERO, Vec3::new(sin, cos, 0.0));
        assert_eq!(e, c);
        let (positions, normals) = w.finish();
        assert_eq!(positions.len(), 3);
        // The merged normal is the mean direction of the two merged ones.
        let expected = (Vec3::Y + Vec3::new(0.0, 1.0, 0.1).normalize()).normalize();
        assert!((normals[a as usize] - expected).length() < 1e-6);
    }
}
