//! The T-junction finder and repair (slide 37) on generated meshes, and the topology report on
//! clean primitives.

mod common;
use common::Rng;
use litpipe::glam::Vec3;
use litpipe::primitives::Primitive;
use litpipe::specimens::split_grid;
use litpipe::topology::{check, default_tolerance, split_t_junctions, weld};
use litpipe::{Mesh, NormalMode};

fn sorted(mut v: Vec<[i64; 3]>) -> Vec<[i64; 3]> {
    v.sort();
    v
}

/// Positions as integer keys in units of 1e-4, for comparing sets of points.
fn keys(points: impl IntoIterator<Item = Vec3>) -> Vec<[i64; 3]> {
    sorted(
        points
            .into_iter()
            .map(|p| (p * 1e4).round().as_i64vec3().to_array())
            .collect(),
    )
}

#[test]
fn every_planted_junction_is_found_in_random_grids() {
    let mut rng = Rng(37);
    let mut total = 0;
    for round in 0..40 {
        let n = 2 + (round % 6) as u32;
        let split: Vec<bool> = (0..n * n).map(|_| rng.range(0.0, 1.0) < 0.4).collect();
        let (mesh, planted) = split_grid(n, rng.range(0.0, 0.6), &split);
        let report = check(&mesh, default_tolerance(&mesh));
        let found = keys(report.t_junctions.iter().map(|j| j.position));
        assert_eq!(found, keys(planted.iter().copied()), "grid {n} {split:?}");
        total += planted.len();
        for j in &report.t_junctions {
            assert_eq!(
                j.triangles.len(),
                1,
                "a junction sits on one big triangle's edge"
            );
        }
        // Junctions are all that is wrong with these meshes.
        assert!(report.non_manifold_edges.is_empty() && report.inconsistent_winding.is_empty());
        assert!(report.degenerate_triangles.is_empty() && report.duplicate_vertices.is_empty());
    }
    assert!(total > 100, "the rounds planted {total} junctions");
}

#[test]
fn clean_meshes_have_no_junctions() {
    let clean = [
        Primitive::from_name("sphere").unwrap().mesh(),
        Primitive::from_name("icosphere").unwrap().mesh(),
        Primitive::from_name("torus").unwrap().mesh(),
        Primitive::from_name("cube").unwrap().mesh(),
        Primitive::from_name("cylinder").unwrap().mesh(),
        Primitive::from_name("cone").unwrap().mesh(),
        Primitive::Plane {
            size: 2.0,
            subdivisions: 7,
        }
        .mesh(),
        Primitive::from_name("teapot").unwrap().mesh(),
        litpipe::specimens::welded_cube(),
        litpipe::specimens::Corrugation::default().mesh(),
        // A grid that is divided everywhere or nowhere has no junction.
        split_grid(4, 0.3, &[true; 16]).0,
        split_grid(4, 0.3, &[false; 16]).0,
    ];
    for mesh in clean {
        let r = check(&mesh, default_tolerance(&mesh));
        assert!(r.t_junctions.is_empty(), "{:?}", &r.t_junctions[..1]);
    }
}

#[test]
fn closed_primitives_are_closed_and_consistently_wound() {
    for name in ["sphere", "icosphere", "torus", "cube", "cylinder", "cone"] {
        let mesh = Primitive::from_name(name).unwrap().mesh();
        let r = check(&mesh, default_tolerance(&mesh));
        assert!(
            r.boundary_edges.is_empty(),
            "{name}: {:?}",
            r.boundary_edges
        );
        assert!(r.non_manifold_edges.is_empty(), "{name}");
        assert!(r.inconsistent_winding.is_empty(), "{name}");
    }
    // An open plane has its rim as boundary: 4 sides of 3 edges.
    let plane = Primitive::Plane {
        size: 2.0,
        subdivisions: 3,
    }
    .mesh();
    assert_eq!(check(&plane, 1e-6).boundary_edges.len(), 12);
}

#[test]
fn repair_removes_every_junction_and_keeps_the_surface() {
    let mut rng = Rng(7);
    for _ in 0..20 {
        let n = 3 + (rng.next_u64() % 4) as u32;
        let split: Vec<bool> = (0..n * n).map(|_| rng.range(0.0, 1.0) < 0.5).collect();
        let (mesh, planted) = split_grid(n, 0.4, &split);
        let tol = default_tolerance(&mesh);
        let (fixed, repaired) = split_t_junctions(&mesh, tol);
        assert_eq!(repaired, planted.len());
        let r = check(&fixed, tol);
        assert!(r.t_junctions.is_empty());
        assert!(r.degenerate_triangles.is_empty());
        assert!(r.inconsistent_winding.is_empty());
        // The rim is the only boundary left: 4 n big steps, each possibly split in two.
        assert!(
            r.boundary_edges.len() <= 8 * n as usize,
            "{} {n}",
            r.boundary_edges.len()
        );
        // Same area and orientation: every new triangle lies in an old one.
        let area = |m: &Mesh| -> f32 {
            (0..m.triangles().len())
                .map(|t| litpipe::normals::face_normal_unnormalized(m.corners(t)).y)
                .sum()
        };
        assert!((area(&fixed) - area(&mesh)).abs() < 1e-4 * area(&mesh));
    }
}

#[test]
fn welding_merges_split_vertices_and_drops_collapsed_triangles() {
    let cube = Primitive::from_name("cube").unwrap().mesh();
    let (welded, merged, dropped) = weld(&cube, 1e-5);
    assert_eq!((welded.positions().len(), merged, dropped), (8, 16, 0));
    // Averaged normals of the welded cube point along the diagonals.
    let n = litpipe::normals::vertex_normals(&welded, NormalMode::Angle);
    for (p, n) in welded.positions().iter().zip(&n) {
        assert!((*n - p.normalize()).length() < 1e-5);
    }
    let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1.0, 1e-7, 0.0)];
    let m = Mesh::new(p, vec![[0, 1, 2], [1, 3, 2]]).unwrap();
    let (w, merged, dropped) = weld(&m, 1e-5);
    assert_eq!((w.triangles().len(), merged, dropped), (1, 1, 1));
}
