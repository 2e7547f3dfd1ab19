//! The Utah teapot and the BPT format of Bezier patches.
//!
//! Martin Newell modelled the teapot in 1975 at the University of Utah as 32 bicubic Bezier
//! patches (rim, body, handle, spout, lid and bottom); the data are in the public domain. They
//! are z-up and span x -3.0..3.525 (control points), y -2..2, z 0..3.15. Here they are rotated
//! by -90 degrees about x into the y-up world (z -> y, y -> -z) and scaled by `size / 2`, so a
//! teapot of size 1 has a belly of radius 1, a height of 1.575, stands on y = 0 with its body
//! around the y axis, and points its spout towards +x.
//!
//! Each patch is tessellated into a grid with analytic normals; the grids are welded across
//! patch boundaries (so averaged normals are smooth there) except where the analytic normals of
//! coinciding vertices differ by more than 60 degrees, a crease.

use super::assemble;
use super::bezier::{self, Patch};
use super::weld::Welder;
use crate::mesh::Mesh;
use glam::{DVec3, Vec3};

/// Martin Newell's 1975 teapot, the 32 patches in the BPT format (public domain).
const UTAH_TEAPOT: &str = include_str!("utah-teapot.bpt");

/// Parses the BPT text format of Bezier patches: the number of patches on the first line, then
/// per patch a line with its degrees in u and v (only "3 3", bicubic, is supported) followed by
/// its 16 control points "x y z", one per line, row by row. Blank lines are ignored.
///
/// Returns the patches as `[row][column]` control points; an error names the line (1-based).
pub fn parse_bpt(text: &str) -> Result<Vec<[[Vec3; 4]; 4]>, String> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, line)| (i + 1, line.trim()))
        .filter(|(_, line)| !line.is_empty());
    let (count_line, first) = lines
        .next()
        .ok_or("the BPT data is empty: expected the number of patches")?;
    let count: usize = first.parse().map_err(|_| {
        format!("line {count_line}: expected the number of patches, found \"{first}\"")
    })?;
    let mut last_line = count_line;
    let mut patches = Vec::with_capacity(count.min(1024));
    for p in 1..=count {
        let (n, header) = lines.next().ok_or_else(|| {
            format!("the BPT data ends after line {last_line}, but patch {p} of {count} is missing")
        })?;
        last_line = n;
        if !header.split_whitespace().eq(["3", "3"]) {
            return Err(format!(
                "line {n}: expected the degrees \"3 3\" of patch {p} (only bicubic patches are \
                 supported), found \"{header}\""
            ));
        }
        let mut points = [Vec3::ZERO; 16];
        for (k, point) in points.iter_mut().enumerate() {
            let (n, line) = lines.next().ok_or_else(|| {
                format!(
                    "the BPT data ends after line {last_line}, but patch {p} has only {k} of its \
                     16 control points"
                )
            })?;
            last_line = n;
            *point = parse_point(line).ok_or_else(|| {
                format!(
                    "line {n}: expected a control point \"x y z\" of three finite numbers, \
                     found \"{line}\""
                )
            })?;
        }
        patches.push(std::array::from_fn(|i| {
            std::array::from_fn(|j| points[4 * i + j])
        }));
    }
    if let Some((n, line)) = lines.next() {
        return Err(format!(
            "line {n}: unexpected \"{line}\" after the {count} patches announced on line \
             {count_line}"
        ));
    }
    Ok(patches)
}

/// Three whitespace-separated finite numbers.
fn parse_point(line: &str) -> Option<Vec3> {
    let mut fields = line.split_whitespace().map(str::parse::<f32>);
    let mut next = || fields.next()?.ok().filter(|x| x.is_finite());
    let point = Vec3::new(next()?, next()?, next()?);
    fields.next().is_none().then_some(point)
}

/// The teapot's patches in the world frame: y up, scaled by `size / 2`.
pub(super) fn patches(size: f32) -> Vec<Patch> {
    let scale = f64::from(size) / 2.0;
    parse_bpt(UTAH_TEAPOT)
        .expect("the embedded teapot data parse")
        .iter()
        .map(|patch| {
            // A rotation and a scaling are linear, and Bezier patches are affine invariant:
            // transforming the control points transforms the surface.
            patch.map(|row| {
                row.map(|q| {
                    let q = q.as_dvec3();
                    scale * DVec3::new(q.x, q.z, -q.y)
                })
            })
        })
        .collect()
}

/// The Utah teapot with each patch tessellated into `n` x `n` quads.
pub(super) fn teapot(size: f32, n: u32) -> Mesh {
    let patches = patches(size);
    let flips = bezier::outward_flips(&patches);
    let tolerance = 1e-5 * size;
    let mut welder = Welder::new(tolerance, 60.0);
    let mut triangles = Vec::with_capacity(patches.len() * 2 * (n * n) as usize);
    let row = (n + 1) as usize;
    let mut grid = Vec::with_capacity(row * row);
    for (patch, &flip) in patches.iter().zip(&flips) {
        let sign = if flip { -1.0 } else { 1.0 };
        grid.clear();
        for i in 0..=n {
            for j in 0..=n {
                let (u, v) = (f64::from(i) / f64::from(n), f64::from(j) / f64::from(n));
                let (p, _, _) = bezier::evaluate(patch, u, v);
                let normal = sign * bezier::normal(patch, u, v);
                let p = p.as_vec3();
                grid.push((welder.insert(p, normal.as_vec3()), p));
            }
        }
        let at = |i: usize, j: usize| grid[i * row + j];
        for i in 0..n as usize {
            for j in 0..n as usize {
                // (u, v) counter-clockwise: (i, j), (i+1, j), (i+1, j+1), (i, j+1); reversed
                // for a flipped patch.
                let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                let quad = if flip { [a, d, c, b] } else { [a, b, c, d] };
                for tri in [[quad[0], quad[1], quad[2]], [quad[0], quad[2], quad[3]]] {
                    // At a degenerate row two corners of the quad coincide: of its two
                    // triangles only the one without a repeated point is emitted.
                    let coincide = |k: usize, l: usize| {
                        tri[k].0 == tri[l].0 || tri[k].1.distance(tri[l].1) <= tolerance
                    };
                    if !(coincide(0, 1) || coincide(1, 2) || coincide(2, 0)) {
                        triangles.push(tri.map(|(index, _)| index));
                    }
                }
            }
        }
    }
    let (positions, normals) = welder.finish();
    assemble(positions, normals, triangles)
}

#[cfg(test)]
#[path = "teapot_tests.rs"]
mod tests;
