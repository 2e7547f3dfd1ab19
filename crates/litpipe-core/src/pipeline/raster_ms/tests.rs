//! The multisample rasterizer's coverage, against the edge equations.

use super::*;
use crate::pipeline::setup::{TriSetup, setup_triangle_with};
use crate::pipeline::viewport::{ScreenVertex, Viewport};
use crate::scene::Cull;

/// A 2 x 2-tile viewport and its tiles' rectangles.
fn tiles() -> (Viewport, [Rect; 4]) {
    let t = TILE as i32;
    let rect = |i: i32| {
        let (x, y) = ((i % 2) * t, (i / 2) * t);
        [x, y, x + t - 1, y + t - 1]
    };
    (
        Viewport::new(2 * TILE, 2 * TILE),
        [rect(0), rect(1), rect(2), rect(3)],
    )
}

/// Every triangle of `chunk` in every tile's bin (the rasterizer clips them to the tile).
fn bin_everywhere(chunk: &mut Chunk) {
    let n = chunk.tris.len() as u32;
    chunk.bins.offsets = (0..=4).map(|t| t * n).collect();
    chunk.bins.items = (0..4).flat_map(|_| 0..n as u16).collect();
}

fn vertex(xy: [i32; 2], z: f32) -> ScreenVertex {
    ScreenVertex { xy, z, inv_w: 1.0 }
}

/// The multisampled set-up of a screen triangle (any winding, no culling).
fn set_up(v: [[i32; 2]; 3], z: f32, viewport: &Viewport) -> Option<TriSetup> {
    let [a, b, c] = v.map(|xy| vertex(xy, z));
    setup_triangle_with::<true>([&a, &b, &c], viewport, false, Cull::None, (0, [0; 3]))
}

/// Rasterizes `chunk` at every SIMD level into the four tiles and checks the levels agree;
/// returns the scalar level's sample planes per tile.
fn raster(chunk: &Chunk, samples: u32, coverage: bool) -> Vec<SampleBuffers> {
    let (_, rects) = tiles();
    let run = |level: SimdLevel| -> Vec<SampleBuffers> {
        (0..4)
            .map(|tile| {
                let mut sb = SampleBuffers::new();
                let chunks = std::slice::from_ref(chunk);
                raster_tile_ms(
                    level,
                    chunks,
                    (tile, rects[tile]),
                    &mut sb,
                    samples,
                    coverage,
                );
                sb
            })
            .collect()
    };
    let scalar = run(SimdLevel::Scalar);
    let bits = |sb: &[SampleBuffers]| -> Vec<(Vec<u32>, Vec<u32>, Vec<u32>)> {
        sb.iter()
            .flat_map(|s| &s.planes[..pattern(samples).len()])
            .map(|p| {
                let depth = p.depth.iter().map(|d| d.to_bits()).collect();
                (depth, p.id.clone(), p.coverage.clone())
            })
            .collect()
    };
    for level in SimdLevel::ALL.into_iter().filter(|l| l.is_supported()) {
        assert!(
            bits(&run(level)) == bits(&scalar),
            "{level:?} differs from the scalar level at {samples} samples"
        );
    }
    scalar
}

#[test]
fn samples_on_shared_edges_are_covered_exactly_once() {
    // A jittered grid of vertices reaching past the four tiles, two triangles per cell, with
    // cells so small that some triangles hold samples and no pixel centre: inside the union
    // every sample of every pattern is covered by exactly one triangle.
    let (viewport, _) = tiles();
    let mut rng = crate::test_rng::Rng(18);
    for (cell, samples) in [(700, 2), (300, 4), (1100, 8), (450, 16)] {
        let n = (2 * TILE as i32 * 256) / cell + 3;
        let grid: Vec<Vec<[i32; 2]>> = (0..n)
            .map(|j| {
                (0..n)
                    .map(|i| {
                        let jitter = |r: &mut crate::test_rng::Rng| r.below(cell as u64 / 2) as i32;
                        [
                            (i - 1) * cell + jitter(&mut rng),
                            (j - 1) * cell + jitter(&mut rng),
                        ]
                    })
                    .collect()
            })
            .collect();
        let mut chunk = Chunk::default();
        for j in 0..n as usize - 1 {
            for i in 0..n as usize - 1 {
                let [a, b, c, d] = [
                    grid[j][i],
                    grid[j][i + 1],
                    grid[j + 1][i + 1],
                    grid[j + 1][i],
                ];
                // Alternate the diagonal, and the windings, so that edges of every direction meet.
                let tris = if (i + j) % 2 == 0 {
                    [[a, b, c], [a, d, c]]
                } else {
                    [[a, b, d], [b, c, d]]
                };
                for t in tris {
                    chunk.tris.extend(set_up(t, 0.5, &viewport));
                }
            }
        }
        assert!(chunk.tris.len() < 1 << 16);
        bin_everywhere(&mut chunk);
        let planes = raster(&chunk, samples, true);
        for (tile, sb) in planes.iter().enumerate() {
            for (s, plane) in sb.planes[..samples as usize].iter().enumerate() {
                let counts = &plane.coverage[..(TILE * TILE) as usize];
                if let Some(i) = counts.iter().position(|&c| c != 1) {
                    panic!(
                        "{samples} samples, tile {tile}, sample {s}, pixel {i}: covered {} times",
                        counts[i]
                    );
                }
            }
        }
    }
}

/// Whether the point `p` (fixed point) is inside the edge from `u` to `v` of a triangle of
/// positive area in y-down coordinates, by the edge equation and the top-left rule, written
/// out here independently of `setup`.
fn inside_edge(u: [i64; 2], v: [i64; 2], p: [i64; 2]) -> bool {
    let e =
        (u[1] - v[1]) * p[0] + (v[0] - u[0]) * p[1] - ((u[1] - v[1]) * u[0] + (v[0] - u[0]) * u[1]);
    let (dx, dy) = (v[0] - u[0], v[1] - u[1]);
    let top_left = dy < 0 || (dy == 0 && dx > 0);
    if top_left { e >= 0 } else { e > 0 }
}

#[test]
fn a_half_plane_covers_the_fraction_of_samples_its_edge_puts_inside() {
    // A triangle far larger than the four tiles with one edge across them, at slopes steep,
    // shallow and exact (horizontal, vertical, 45 degrees: samples on the edge itself): each
    // pixel's covered samples, and so its alpha, are those the edge equation puts inside.
    let (viewport, _) = tiles();
    let big = 200_000;
    let edges: [([i32; 2], [i32; 2]); 6] = [
        ([-big, 3 * 256 + 37], [big, 120 * 256 + 11]),
        ([40 * 256 + 99, -big], [90 * 256 + 3, big]),
        ([-big, 64 * 256 + 128 + 32], [big, 64 * 256 + 128 + 32]),
        ([61 * 256 + 128 + 16, big], [61 * 256 + 128 + 16, -big]),
        ([-big, -big], [big, big]),
        ([big, -big + 7 * 16], [-big, big + 7 * 16]),
    ];
    for samples in [2, 4, 8, 16] {
        // Pixels partly covered, over all the edges (2x's samples both lie on the 45-degree
        // edge through the pixel centres, which then leaves no pixel partly covered).
        let mut partial = 0;
        for (u, v) in edges {
            // The third corner on the edge's left (inside, y down), far away.
            let mid = [(u[0] + v[0]) / 2, (u[1] + v[1]) / 2];
            let normal = [(u[1] - v[1]).signum(), (v[0] - u[0]).signum()];
            let w = [mid[0] + big * normal[0], mid[1] + big * normal[1]];
            let Some(tri) = set_up([u, v, w], 0.5, &viewport) else {
                panic!("no triangle")
            };
            let mut chunk = Chunk::default();
            chunk.tris.push(tri);
            bin_everywhere(&mut chunk);
            let planes = raster(&chunk, samples, false);
            let (_, rects) = tiles();
            let (u, v, w) = (u.map(i64::from), v.map(i64::from), w.map(i64::from));
            let area = (v[0] - u[0]) * (w[1] - u[1]) - (v[1] - u[1]) * (w[0] - u[0]);
            let (v, w) = if area < 0 { (w, v) } else { (v, w) };
            for (sb, rect) in planes.iter().zip(rects) {
                for y in rect[1]..=rect[3] {
                    for x in rect[0]..=rect[2] {
                        let i = ((y - rect[1]) * TILE as i32 + x - rect[0]) as usize;
                        let mut got = 0;
                        let mut want = 0;
                        for (s, &[ox, oy]) in pattern(samples).iter().enumerate() {
                            let p = [
                                x as i64 * 256 + 128 + 16 * ox as i64,
                                y as i64 * 256 + 128 + 16 * oy as i64,
                            ];
                            let inside = inside_edge(u, v, p)
                                && inside_edge(v, w, p)
                                && inside_edge(w, u, p);
                            want += u32::from(inside);
                            got += u32::from(sb.planes[s].id[i] != NO_TRIANGLE);
                        }
                        assert_eq!(got, want, "{samples} samples, pixel ({x}, {y})");
                        partial += u32::from(want > 0 && want < samples);
                    }
                }
            }
        }
        assert!(
            partial >= 300,
            "{samples} samples: {partial} partly covered pixels"
        );
    }
}

#[test]
fn a_pixel_whose_samples_one_triangle_covers_has_its_centre_inside() {
    // The premise of shading such pixels as single-sample ones: over many small random
    // triangles, a pixel all of whose samples a triangle covers has its centre inside it too.
    let (viewport, rects) = tiles();
    let mut rng = crate::test_rng::Rng(5);
    for samples in [2, 4, 8, 16] {
        let mut checked = 0;
        for _ in 0..400 {
            let mut corner = || {
                [
                    30 * 256 + rng.below(2000) as i32,
                    30 * 256 + rng.below(2000) as i32,
                ]
            };
            let Some(tri) = set_up([corner(), corner(), corner()], 0.5, &viewport) else {
                continue;
            };
            let mut chunk = Chunk::default();
            chunk.tris.push(tri);
            bin_everywhere(&mut chunk);
            let mut sb = SampleBuffers::new();
            raster_tile_ms(
                SimdLevel::Scalar,
                &[chunk],
                (0, rects[0]),
                &mut sb,
                samples,
                false,
            );
            for i in 0..(TILE * TILE) as usize {
                let all = sb.planes[..samples as usize]
                    .iter()
                    .all(|p| p.id[i] != NO_TRIANGLE);
                if all {
                    let (x, y) = ((i % TILE as usize) as i32, (i / TILE as usize) as i32);
                    let centre = (0..3).all(|e| tri.edges[e].at_pixel(x, y) + tri.bias(e) >= 0);
                    assert!(centre, "{samples} samples, pixel ({x}, {y})");
                    checked += 1;
                }
            }
        }
        assert!(checked > 100, "{checked} pixels");
    }
}
