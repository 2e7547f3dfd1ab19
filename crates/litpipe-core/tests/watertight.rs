//! Watertightness in the manner of piglit's `triangle-rasterization-overdraw`: meshes whose
//! triangles tile a region must cover every pixel centre in it exactly once (no cracks, no
//! double hits), including when triangles cross the near plane or reach far outside the
//! viewport and are clipped.

mod common;
use common::*;
use litpipe::Mesh;
use litpipe::glam::Vec3;

/// A fan of `n` triangles around `centre` with vertices at random angles on a circle.
fn fan(rng: &mut Rng, centre: Vec3, radius: f32, n: usize, z: impl Fn(Vec3) -> f32) -> Mesh {
    // Random angles, redrawn until no gap reaches half a turn (a fan triangle must be convex).
    let angles = loop {
        let mut a: Vec<f32> = (0..n.max(3))
            .map(|_| rng.range(0.0, std::f32::consts::TAU))
            .collect();
        a.sort_by(f32::total_cmp);
        a.dedup();
        let wrap = a[0] + std::f32::consts::TAU - a[a.len() - 1];
        let max_gap = a.windows(2).map(|w| w[1] - w[0]).fold(wrap, f32::max);
        if max_gap < std::f32::consts::PI - 0.05 {
            break a;
        }
    };
    let mut positions = vec![centre];
    for &a in &angles {
        let p = centre + radius * Vec3::new(a.cos(), a.sin(), 0.0);
        positions.push(Vec3::new(p.x, p.y, z(p)));
    }
    let m = angles.len() as u32;
    let triangles = (0..m).map(|i| [0, 1 + i, 1 + (i + 1) % m]).collect();
    Mesh::new(positions, triangles).unwrap()
}

/// A jittered grid of `nx` by `ny` quads spanning `[-hx, hx] x [-hy, hy]`, two triangles each,
/// with the diagonal direction chosen at random.
fn grid(rng: &mut Rng, nx: usize, ny: usize, hx: f32, hy: f32) -> Mesh {
    let mut positions = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            let mut x = -hx + 2.0 * hx * i as f32 / nx as f32;
            let mut y = -hy + 2.0 * hy * j as f32 / ny as f32;
            if i > 0 && i < nx {
                x += rng.range(-0.3, 0.3) * hx / nx as f32;
            }
            if j > 0 && j < ny {
                y += rng.range(-0.3, 0.3) * hy / ny as f32;
            }
            positions.push(Vec3::new(x, y, 0.0));
        }
    }
    let id = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
    let mut triangles = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if rng.next_u64() & 1 == 0 {
                triangles.push([a, b, c]);
                triangles.push([a, c, d]);
            } else {
                triangles.push([a, b, d]);
                triangles.push([b, c, d]);
            }
        }
    }
    Mesh::new(positions, triangles).unwrap()
}

fn assert_all(counts: &[u32], expected: u32, what: &str) {
    let wrong: Vec<(usize, u32)> = counts
        .iter()
        .copied()
        .enumerate()
        .filter(|&(_, c)| c != expected)
        .take(5)
        .collect();
    assert!(
        wrong.is_empty(),
        "{what}: pixels (index, count) not covered exactly {expected} times: {wrong:?}"
    );
}

#[test]
fn fans_larger_than_the_screen_cover_every_pixel_once() {
    let mut rng = Rng(1);
    for case in 0..12 {
        let centre = Vec3::new(rng.range(-0.8, 0.8), rng.range(-0.6, 0.6), 0.0);
        let n = 3 + (rng.next_u64() % 60) as usize;
        let mesh = fan(&mut rng, centre, 6.0, n, |_| 0.0);
        let counts = coverage(mesh, ortho_camera(2.0), 211, 157);
        assert_all(&counts, 1, &format!("fan case {case} with {n} triangles"));
    }
}

#[test]
fn fans_reaching_far_outside_the_guard_band_are_clipped_without_cracks() {
    let mut rng = Rng(2);
    for case in 0..6 {
        let centre = Vec3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), 0.0);
        // Radius 1e5 world units: about 1e7 pixels, far beyond the guard band.
        let mesh = fan(&mut rng, centre, 1.0e5, 5 + case * 7, |_| 0.0);
        let counts = coverage(mesh, ortho_camera(2.0), 190, 130);
        assert_all(&counts, 1, &format!("huge fan case {case}"));
    }
}

#[test]
fn jittered_grids_cover_every_pixel_once() {
    let mut rng = Rng(3);
    for (nx, ny) in [(7, 5), (40, 31), (150, 97), (420, 270)] {
        // The grid is a bit larger than the view so that every pixel is inside it. The
        // finest has triangles smaller than a pixel, which the rasterizer takes by their
        // covered pixels from setup.
        let mesh = grid(&mut rng, nx, ny, 1.7, 1.1);
        let counts = coverage(mesh, ortho_camera(2.0), 300, 200);
        assert_all(&counts, 1, &format!("grid {nx}x{ny}"));
    }
}

#[test]
fn fans_crossing_the_near_plane_cover_the_ground_once() {
    // A ground plane y = -1 made of a fan reaching behind the camera; the camera looks along
    // -Z, so every pixel below the horizon sees the ground exactly once.
    let mut rng = Rng(4);
    for case in 0..6 {
        let n = 4 + case * 9;
        let centre = Vec3::new(rng.range(-2.0, 2.0), rng.range(-12.0, -4.0), 0.0);
        let flat = fan(&mut rng, centre, 60.0, n, |_| 0.0);
        // Map the fan's (x, y, 0) to the ground (x, -1, y).
        let (p, _, t) = flat.into_parts();
        let ground: Vec<Vec3> = p.iter().map(|q| Vec3::new(q.x, -1.0, q.y)).collect();
        let mesh = Mesh::new(ground, t).unwrap();
        let camera = perspective_camera(Vec3::ZERO, Vec3::new(0.0, -0.3, -1.0), 70.0, 0.1, 1000.0);
        let (w, h) = (160, 120);
        let counts = coverage(mesh, camera, w, h);
        assert!(
            counts.iter().all(|&c| c <= 1),
            "case {case}: a pixel was drawn twice"
        );
        // The bottom third of the image is well below the horizon and inside the fan.
        let bottom = &counts[(w * h * 2 / 3) as usize..];
        assert_all(bottom, 1, &format!("near-plane fan case {case}"));
    }
}

#[test]
fn random_triangle_soup_never_double_counts_a_shared_edge() {
    // Random quads split along their diagonal: the two halves must cover the quad exactly.
    let mut rng = Rng(5);
    for case in 0..40 {
        let pts: Vec<Vec3> = (0..4)
            .map(|_| Vec3::new(rng.range(-1.2, 1.2), rng.range(-0.9, 0.9), 0.0))
            .collect();
        // Use the convex hull order if the four points form a convex quad; skip otherwise.
        let centre = pts.iter().copied().sum::<Vec3>() / 4.0;
        let mut order: Vec<usize> = (0..4).collect();
        order.sort_by(|&a, &b| {
            let da = pts[a] - centre;
            let db = pts[b] - centre;
            da.y.atan2(da.x).total_cmp(&db.y.atan2(db.x))
        });
        let q: Vec<Vec3> = order.iter().map(|&i| pts[i]).collect();
        let convex = (0..4).all(|i| {
            let a = q[i];
            let b = q[(i + 1) % 4];
            let c = q[(i + 2) % 4];
            (b - a).cross(c - b).z > 1e-3
        });
        if !convex {
            continue;
        }
        let whole = Mesh::new(q.clone(), vec![[0, 1, 2], [0, 2, 3]]).unwrap();
        let other = Mesh::new(q.clone(), vec![[0, 1, 3], [1, 2, 3]]).unwrap();
        let a = coverage(whole, ortho_camera(2.0), 97, 71);
        let b = coverage(other, ortho_camera(2.0), 97, 71);
        assert!(a.iter().all(|&c| c <= 1), "case {case}: double hit");
        assert_eq!(
            a, b,
            "case {case}: both diagonals must cover the same pixels"
        );
    }
}
