use super::*;

#[test]
fn top_left_rule_classifies_edges() {
    // Positive area in y-down space: (0,0) -> (1,0) -> (0,1), a top edge and a left edge.
    assert!(Edge::is_top_left([0, 0], [256, 0]), "top");
    assert!(Edge::is_top_left([0, 256], [0, 0]), "left");
    assert!(!Edge::is_top_left([256, 0], [0, 256]), "diagonal");
    assert!(!Edge::is_top_left([256, 256], [0, 256]), "bottom");
}

#[test]
fn shared_edge_functions_are_negations() {
    let p = [123, -45];
    let q = [999, 777];
    let e = Edge::new(p, q);
    let f = Edge::new(q, p);
    for (x, y) in [(0, 0), (3, 2), (-7, 11)] {
        assert_eq!(e.at_pixel(x, y), -f.at_pixel(x, y));
    }
    // Exactly one of the two owns a point on the edge.
    assert_ne!(Edge::is_top_left(p, q), Edge::is_top_left(q, p));
}

#[test]
fn small_triangles_are_kept_exactly_when_they_cover_a_pixel_centre() {
    let viewport = Viewport::new(16, 16);
    let vertex = |x: i32, y: i32| ScreenVertex {
        xy: [x, y],
        z: 0.5,
        inv_w: 1.0,
    };
    let setup = |v: [ScreenVertex; 3]| {
        setup_triangle(
            [&v[0], &v[1], &v[2]],
            &viewport,
            false,
            Cull::None,
            (0, [0; 3]),
        )
    };
    // Pixel (3, 4) has its centre at (3.5, 4.5), i.e. (896, 1152) in fixed point.
    let (cx, cy) = (3 * 256 + 128, 4 * 256 + 128);
    // Around the centre: kept, with its one pixel in the box.
    let around = setup([
        vertex(cx - 100, cy - 100),
        vertex(cx + 100, cy - 100),
        vertex(cx, cy + 100),
    ]);
    assert_eq!(around.map(|t| t.bbox()), Some([3, 4, 3, 4]));
    // Its box holds only that pixel too, but the centre is on the far side of its long edge:
    // dropped.
    let beside = setup([
        vertex(cx - 50, cy - 40),
        vertex(cx - 50, cy + 60),
        vertex(cx + 50, cy + 60),
    ]);
    assert_eq!(beside.map(|t| t.bbox()), None);

    // A sliver whose 2 x 1 box holds two centres and whose area covers neither: dropped.
    let sliver = setup([
        vertex(cx - 50, cy - 20),
        vertex(cx + 300, cy + 240),
        vertex(cx + 300, cy + 250),
    ]);
    assert!(sliver.is_none());
    // A centre on a top edge belongs to the triangle (top-left rule): kept.
    let top = setup([
        vertex(cx - 100, cy),
        vertex(cx + 100, cy),
        vertex(cx, cy + 100),
    ]);
    assert!(top.is_some());
    // On a bottom edge it does not: dropped.
    let bottom = setup([
        vertex(cx - 100, cy),
        vertex(cx, cy - 100),
        vertex(cx + 100, cy),
    ]);
    assert!(bottom.is_none());
}

/// A set-up triangle with the clipped weights of its corners, if it was clipped.
type SetUp = (TriSetup, Option<[Vec3; 3]>);

/// The set-up triangles of every chunk of `scene`, and how many clusters were culled
/// whole.
fn set_up(scene: &crate::scene::Scene) -> (Vec<SetUp>, u32) {
    let ctx = FrameContext::new(
        scene,
        super::super::frame::Outputs::default(),
        super::super::frame::SimdLevel::Scalar,
        Vec::new(),
        Vec::new(),
    );
    let viewport = Viewport::new(scene.render.width, scene.render.height);
    let (mut vertices, mut objects) = (VertexStream::default(), Vec::new());
    super::super::vertex::run(scene, &ctx, &viewport, &mut vertices, &mut objects);
    let triangles = Triangles::new(scene, &objects);
    // As the renderer does between the stages.
    if scene.render.cull == Cull::Back {
        for object in &scene.objects {
            object.mesh.clusters();
        }
    }
    let (mut all, mut culled) = (Vec::new(), 0);
    let mut chunk = Chunk::default();
    let size = chunk_size(triangles.len());
    for start in (0..triangles.len()).step_by(size) {
        let end = (start + size).min(triangles.len());
        setup_chunk(
            start..end,
            &ctx,
            &viewport,
            &vertices,
            triangles,
            &mut chunk,
        );
        culled += chunk.clusters_culled;
        all.extend(chunk.tris.iter().map(|t| {
            let bary = chunk.bary(t).copied();
            (TriSetup { clipped: 0, ..*t }, bary)
        }));
    }
    (all, culled)
}

#[test]
fn clustered_culling_drops_only_back_faces() {
    use crate::primitives::Primitive;
    use crate::scene::{Camera, Object, Projection, Scene, Transform};
    use glam::Vec3;
    // Closed and open meshes, fine and coarse, and a sphere with jittered vertices, whose
    // clusters' normals spread irregularly.
    let mut meshes = vec![
        Primitive::Sphere {
            radius: 1.0,
            segments: 96,
            rings: 48,
        }
        .mesh(),
        Primitive::Torus {
            radius: 1.0,
            tube_radius: 0.3,
            segments: 64,
            tube_segments: 32,
        }
        .mesh(),
        Primitive::Teapot {
            size: 1.0,
            tessellation: 8,
        }
        .mesh(),
        Primitive::Cube { size: 2.0 }.mesh(),
    ];
    let mut rng = crate::test_rng::Rng(12345);
    let mut random = move || rng.range(-0.5, 0.5);
    let (positions, _, triangles) = meshes[0].clone().into_parts();
    let jittered = positions
        .iter()
        .map(|p| *p * (1.0 + 0.2 * random()))
        .collect();
    meshes.push(crate::Mesh::new(jittered, triangles).unwrap());

    let transforms = [
        Transform::default(),
        Transform {
            scale: Vec3::new(2.0, 0.5, 1.0),
            rotate: Vec3::new(30.0, 70.0, -10.0),
            translate: Vec3::new(0.3, -0.2, 0.5),
        },
        // Mirrored: front and back are swapped back on screen.
        Transform {
            scale: Vec3::new(-1.0, 1.0, 1.5),
            rotate: Vec3::new(0.0, 40.0, 20.0),
            translate: Vec3::ZERO,
        },
    ];
    let cameras = [
        (
            Vec3::new(0.5, 1.0, 5.0),
            Projection::Perspective { fov_y: 45.0 },
        ),
        // Close: triangles cross the near plane and are clipped.
        (
            Vec3::new(0.2, 0.1, 1.2),
            Projection::Perspective { fov_y: 90.0 },
        ),
        (
            Vec3::new(-3.0, 2.0, 1.0),
            Projection::Orthographic { height: 3.0 },
        ),
        // Just outside the surface, where the horizon is near and a cluster's extent
        // decides whether it can be culled.
        (
            Vec3::new(0.1, 0.05, 1.06),
            Projection::Perspective { fov_y: 120.0 },
        ),
    ];
    let mut culled_somewhere = 0;
    for mesh in &meshes {
        let mesh = std::sync::Arc::new(mesh.clone());
        for transform in transforms {
            for (eye, projection) in cameras {
                let mut scene = Scene {
                    camera: Camera {
                        eye,
                        projection,
                        near: 0.05,
                        ..Camera::default()
                    },
                    ..Scene::default()
                };
                scene.render.width = 160;
                scene.render.height = 120;
                scene.objects.push(Object {
                    mesh: mesh.clone(),
                    material: Default::default(),
                    transform,
                });
                // Without culling nothing uses the clusters: its front faces are the
                // reference, in the same order.
                scene.render.cull = Cull::None;
                let (all, none_culled) = set_up(&scene);
                assert_eq!(none_culled, 0);
                let front: Vec<_> = all.into_iter().filter(|(t, _)| !t.back_facing()).collect();
                scene.render.cull = Cull::Back;
                let (kept, clusters_culled) = set_up(&scene);
                assert!(kept == front, "{eye} {projection:?} {transform:?}");
                culled_somewhere += clusters_culled;
            }
        }
    }
    // The test means something only if whole clusters were culled.
    assert!(culled_somewhere > 250, "{culled_somewhere} clusters culled");
}

#[test]
fn bins_are_the_pairs_stably_sorted_by_tile() {
    let mut rng = crate::test_rng::Rng(99);
    let mut bins = Bins::default();
    for round in 0..50 {
        let n_tiles = 1 + round % 7;
        // Runs of one tile of random lengths, as consecutive triangles give.
        let mut pairs = Vec::new();
        while pairs.len() < 40 * round {
            let tile = rng.below(n_tiles as u64) as u32;
            for _ in 0..1 + rng.below(5) {
                pairs.push((tile, pairs.len() as u16));
            }
        }
        sort_bins(n_tiles, &pairs, &mut bins);
        for tile in 0..n_tiles {
            let expected: Vec<u16> = pairs
                .iter()
                .filter(|p| p.0 as usize == tile)
                .map(|p| p.1)
                .collect();
            assert_eq!(bins.tile(tile), &expected[..], "round {round} tile {tile}");
        }
    }
}

#[test]
fn bounding_box_shifts_match_floor_and_ceiling_division() {
    for v in -1000i32..1000 {
        let f = (v - HALF as i32 + ONE as i32 - 1) >> SUBPIXEL_BITS;
        let l = (v - HALF as i32) >> SUBPIXEL_BITS;
        let exact = (v as f64 - HALF as f64) / ONE as f64;
        assert_eq!(f, exact.ceil() as i32, "first pixel for {v}");
        assert_eq!(l, exact.floor() as i32, "last pixel for {v}");
    }
}
