//! Bicubic Bezier patches: evaluation by Bernstein polynomials, normals, and orientation.
//!
//! A bicubic patch with control points `P[i][j]` is `P(u, v) = sum_ij B_i(u) B_j(v) P[i][j]`
//! with the cubic Bernstein polynomials `B_i(t) = C(3, i) t^i (1 - t)^(3 - i)` (Bezier 1970s;
//! see e.g. Farin, *Curves and Surfaces for CAGD*, ch. 14). Its tangents are the same sums with
//! one `B` replaced by its derivative, and its normal is `dP/du x dP/dv`. Here `u` runs along
//! the rows of control points (the first index) and `v` along a row (the second index).
//!
//! Evaluation is in `f64`: near a degenerate corner the tangent that vanishes is the small
//! difference of nearly equal sums.

use glam::DVec3;
use std::collections::VecDeque;

/// The 4 x 4 control points of a bicubic patch, `[row u][column v]`.
pub(super) type Patch = [[DVec3; 4]; 4];

/// The cubic Bernstein polynomials at `t`.
fn bernstein(t: f64) -> [f64; 4] {
    let s = 1.0 - t;
    [s * s * s, 3.0 * t * s * s, 3.0 * t * t * s, t * t * t]
}

/// Their derivatives: `B_i'(t) = 3 (B_{i-1}^2(t) - B_i^2(t))` in terms of the quadratics.
fn bernstein_derivative(t: f64) -> [f64; 4] {
    let s = 1.0 - t;
    [
        -3.0 * s * s,
        3.0 * s * s - 6.0 * t * s,
        6.0 * t * s - 3.0 * t * t,
        3.0 * t * t,
    ]
}

/// `sum_ij a_i b_j P[i][j]`.
fn combine(patch: &Patch, a: [f64; 4], b: [f64; 4]) -> DVec3 {
    let mut sum = DVec3::ZERO;
    for (row, ai) in patch.iter().zip(a) {
        for (point, bj) in row.iter().zip(b) {
            sum += ai * bj * *point;
        }
    }
    sum
}

/// The point `P(u, v)` and the tangents `dP/du`, `dP/dv`.
pub(super) fn evaluate(patch: &Patch, u: f64, v: f64) -> (DVec3, DVec3, DVec3) {
    let (bu, bv) = (bernstein(u), bernstein(v));
    let (du, dv) = (bernstein_derivative(u), bernstein_derivative(v));
    (
        combine(patch, bu, bv),
        combine(patch, du, bv),
        combine(patch, bu, dv),
    )
}

/// How far from a degenerate edge the normal is taken instead, in parameter units.
const INSET: f64 = 1e-3;

/// The unit normal `dP/du x dP/dv` at `(u, v)`.
///
/// Where a whole row of control points coincides (the teapot's lid top and bottom centre) one
/// tangent vanishes and the cross product with it; there the normal is taken slightly inside
/// the patch, at `INSET` from the edges, which is the limit of the neighbouring normals.
pub(super) fn normal(patch: &Patch, u: f64, v: f64) -> DVec3 {
    let extent = patch
        .iter()
        .flatten()
        .map(|p| p.distance(patch[0][0]))
        .fold(0.0, f64::max);
    let (_, du, dv) = evaluate(patch, u, v);
    let n = du.cross(dv);
    if n.length() > 1e-9 * extent * extent {
        return n.normalize();
    }
    let inside = |t: f64| t.clamp(INSET, 1.0 - INSET);
    let (_, du, dv) = evaluate(patch, inside(u), inside(v));
    du.cross(dv).normalize_or_zero()
}

/// The four boundary curves' control points, in the order that runs counter-clockwise around
/// the patch seen from the side `dP/du x dP/dv` points to: v = 0 with u rising, u = 1 with v
/// rising, v = 1 with u falling, u = 0 with v falling.
fn boundary(p: &Patch) -> [[DVec3; 4]; 4] {
    [
        [p[0][0], p[1][0], p[2][0], p[3][0]],
        p[3],
        [p[3][3], p[2][3], p[1][3], p[0][3]],
        [p[0][3], p[0][2], p[0][1], p[0][0]],
    ]
}

fn same_curve(a: &[DVec3; 4], b: &[DVec3; 4], tolerance: f64) -> bool {
    a.iter().zip(b).all(|(p, q)| p.distance(*q) <= tolerance)
}

/// Which patches must be flipped so that `dP/du x dP/dv` points outward everywhere.
///
/// First, consistency: two patches that share a boundary curve are oriented alike when they run
/// along it in opposite directions (as two triangles sharing an edge do), so the orientation is
/// propagated across shared curves (degenerate curves, a single point, are not shared edges).
/// Then, for each connected set of patches, the sign: the flux of the position field through
/// the surface, `integral of n . (P - c) dA` with `c` the set's centroid, equals three times the
/// enclosed volume for a closed surface (the divergence theorem) and stays positive for the
/// nearly closed pieces of the teapot when the normals point outward. If it is negative, the
/// whole set is flipped.
pub(super) fn outward_flips(patches: &[Patch]) -> Vec<bool> {
    let scale = patches
        .iter()
        .flatten()
        .flatten()
        .map(|p| p.abs().max_element())
        .fold(0.0, f64::max);
    let tolerance = 1e-9 * scale.max(1e-30);
    let edges: Vec<Vec<[DVec3; 4]>> = patches
        .iter()
        .map(|p| {
            let mut curves = boundary(p).to_vec();
            curves.retain(|c| !c.iter().all(|q| q.distance(c[0]) <= tolerance));
            curves
        })
        .collect();
    // neighbours[a] holds (b, whether b's orientation is opposite to a's).
    let mut neighbours = vec![Vec::new(); patches.len()];
    for a in 0..patches.len() {
        for b in a + 1..patches.len() {
            for ea in &edges[a] {
                for eb in &edges[b] {
                    let mut reversed = *eb;
                    reversed.reverse();
                    let relation = if same_curve(ea, &reversed, tolerance) {
                        Some(false)
                    } else if same_curve(ea, eb, tolerance) {
                        Some(true)
                    } else {
                        None
                    };
                    if let Some(opposite) = relation {
                        neighbours[a].push((b, opposite));
                        neighbours[b].push((a, opposite));
                    }
                }
            }
        }
    }
    let mut flip: Vec<Option<bool>> = vec![None; patches.len()];
    for root in 0..patches.len() {
        if flip[root].is_some() {
            continue;
        }
        // Breadth-first over the set containing `root`. (A contradiction, a non-orientable
        // set, cannot be fixed by flipping; the first assignment is kept.)
        flip[root] = Some(false);
        let mut members = vec![root];
        let mut queue = VecDeque::from([root]);
        while let Some(a) = queue.pop_front() {
            for &(b, opposite) in &neighbours[a] {
                if flip[b].is_none() {
                    flip[b] = Some(flip[a].unwrap() ^ opposite);
                    members.push(b);
                    queue.push_back(b);
                }
            }
        }
        let sign = |m: usize| if flip[m] == Some(true) { -1.0 } else { 1.0 };
        if flux(patches, &members, sign) < 0.0 {
            for &m in &members {
                flip[m] = flip[m].map(|f| !f);
            }
        }
    }
    flip.into_iter().map(|f| f.unwrap_or(false)).collect()
}

/// `integral of sign * (dP/du x dP/dv) . (P - c) du dv` over `members`, with `c` their
/// area-weighted centroid, by the midpoint rule on an 8 x 8 grid per patch.
fn flux(patches: &[Patch], members: &[usize], sign: impl Fn(usize) -> f64) -> f64 {
    const N: usize = 8;
    let mut samples = Vec::with_capacity(members.len() * N * N);
    for &m in members {
        for i in 0..N {
            for j in 0..N {
                let (u, v) = ((i as f64 + 0.5) / N as f64, (j as f64 + 0.5) / N as f64);
                let (p, du, dv) = evaluate(&patches[m], u, v);
                samples.push((p, sign(m) * du.cross(dv)));
            }
        }
    }
    let area: f64 = samples.iter().map(|(_, n)| n.length()).sum();
    let centroid = samples.iter().map(|(p, n)| *p * n.length()).sum::<DVec3>() / area;
    samples.iter().map(|(p, n)| n.dot(*p - centroid)).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A bilinear-looking flat patch over the unit square in z = 0, u along x and v along y.
    fn flat() -> Patch {
        std::array::from_fn(|i| std::array::from_fn(|j| DVec3::new(i as f64, j as f64, 0.0) / 3.0))
    }

    #[test]
    fn bernstein_polynomials_are_a_partition_of_unity() {
        for k in 0..=10 {
            let t = k as f64 / 10.0;
            let b = bernstein(t);
            assert!((b.iter().sum::<f64>() - 1.0).abs() < 1e-15);
            assert!(b.iter().all(|&x| x >= 0.0));
            assert!(bernstein_derivative(t).iter().sum::<f64>().abs() < 1e-14);
            // The derivative agrees with a central difference.
            let h = 1e-6;
            let (lo, hi) = (bernstein(t - h), bernstein(t + h));
            for i in 0..4 {
                let numeric = (hi[i] - lo[i]) / (2.0 * h);
                assert!((numeric - bernstein_derivative(t)[i]).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn evenly_spaced_control_points_give_the_identity_map() {
        // Linear precision: equally spaced control points reproduce the parameters.
        let p = flat();
        let (point, du, dv) = evaluate(&p, 0.3, 0.8);
        assert!((point - DVec3::new(0.3, 0.8, 0.0)).length() < 1e-15);
        assert!((du - DVec3::X).length() < 1e-14 && (dv - DVec3::Y).length() < 1e-14);
        assert_eq!(normal(&p, 0.5, 0.5), DVec3::Z);
    }

    #[test]
    fn degenerate_corner_takes_the_normal_from_inside() {
        // Collapse the row u = 0 to a point: a triangle-like patch whose normal is still +z.
        let mut p = flat();
        p[0] = [DVec3::ZERO; 4];
        let (_, _, dv) = evaluate(&p, 0.0, 0.5);
        assert_eq!(dv, DVec3::ZERO);
        assert!((normal(&p, 0.0, 0.5) - DVec3::Z).length() < 1e-12);
    }

    #[test]
    fn a_reversed_neighbour_is_flipped() {
        // Two flat patches side by side along x, sharing the curve x = 1, the second
        // transposed (u and v swapped, which reverses dP/du x dP/dv).
        let a: Patch = flat();
        let mut b: Patch = flat().map(|row| row.map(|q| q + DVec3::X));
        b = std::array::from_fn(|i| std::array::from_fn(|j| b[j][i]));
        let flips = outward_flips(&[a, b]);
        assert_ne!(flips[0], flips[1]);
        let n = |p: &Patch, f: bool| normal(p, 0.5, 0.5) * if f { -1.0 } else { 1.0 };
        assert_eq!(n(&a, flips[0]), n(&b, flips[1]));
    }
}
