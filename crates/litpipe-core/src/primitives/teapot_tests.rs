//! Tests of the teapot and of the BPT parser.

use super::super::checks::{assert_sound, assert_valid, directed_edges};
use super::*;

/// The patch groups of Newell's data, in file order.
const RIM: std::ops::RangeInclusive<usize> = 0..=3;
const BODY: std::ops::RangeInclusive<usize> = 4..=11;
const HANDLE: std::ops::RangeInclusive<usize> = 12..=15;
const SPOUT: std::ops::RangeInclusive<usize> = 16..=17;
const SPOUT_TIP: std::ops::RangeInclusive<usize> = 18..=19;
const KNOB: std::ops::RangeInclusive<usize> = 20..=23;
const LID: std::ops::RangeInclusive<usize> = 24..=27;
const BOTTOM: std::ops::RangeInclusive<usize> = 28..=31;

/// The oriented analytic normal and the point of patch `k` at `(u, v)`.
fn sample(patches: &[Patch], flips: &[bool], k: usize, u: f64, v: f64) -> (DVec3, DVec3) {
    let sign = if flips[k] { -1.0 } else { 1.0 };
    let (p, _, _) = bezier::evaluate(&patches[k], u, v);
    (p, sign * bezier::normal(&patches[k], u, v))
}

fn radial(p: DVec3) -> DVec3 {
    DVec3::new(p.x, 0.0, p.z)
}

#[test]
fn embedded_data_parses_into_32_patches() {
    let patches = parse_bpt(UTAH_TEAPOT).unwrap();
    assert_eq!(patches.len(), 32);
    assert_eq!(patches[0][0][0], Vec3::new(1.4, 0.0, 2.4));
    assert_eq!(patches[31][3][3], Vec3::new(1.5, 0.0, 0.15));
    // The lid's top and the bottom's centre are degenerate: a whole row is one point.
    assert_eq!(patches[20][0], [Vec3::new(0.0, 0.0, 3.15); 4]);
    assert_eq!(patches[28][0], [Vec3::ZERO; 4]);
}

#[test]
fn parse_errors_name_the_line() {
    let point = "1 2 3\n";
    let patch = format!("3 3\n{}", point.repeat(16));
    assert_eq!(parse_bpt(&format!("1\n{patch}")).unwrap().len(), 1);
    assert_eq!(
        parse_bpt(&format!("\n2\n\n{patch}\n{patch}\n\n"))
            .unwrap()
            .len(),
        2
    );
    let err = |text: &str| parse_bpt(text).unwrap_err();
    assert_eq!(
        err("  \n"),
        "the BPT data is empty: expected the number of patches"
    );
    assert_eq!(
        err("\nthirty-two\n"),
        "line 2: expected the number of patches, found \"thirty-two\""
    );
    assert_eq!(
        err(&format!("1\n{}", patch.replace("3 3", "2 3"))),
        "line 2: expected the degrees \"3 3\" of patch 1 (only bicubic patches are supported), \
         found \"2 3\""
    );
    let bad_point = format!("1\n3 3\n{}1 2 x\n{}", point.repeat(4), point.repeat(11));
    assert_eq!(
        err(&bad_point),
        "line 7: expected a control point \"x y z\" of three finite numbers, found \"1 2 x\""
    );
    assert!(err(&format!("1\n3 3\n1 2\n{}", point.repeat(15))).starts_with("line 3:"));
    assert!(err(&format!("1\n3 3\n1 2 3 4\n{}", point.repeat(15))).starts_with("line 3:"));
    assert!(err(&format!("1\n3 3\n1 2 inf\n{}", point.repeat(15))).starts_with("line 3:"));
    assert_eq!(
        err(&format!("1\n3 3\n{}", point.repeat(5))),
        "the BPT data ends after line 7, but patch 1 has only 5 of its 16 control points"
    );
    assert_eq!(
        err(&format!("2\n{patch}")),
        "the BPT data ends after line 18, but patch 2 of 2 is missing"
    );
    assert_eq!(
        err(&format!("1\n{patch}1 1 1\n")),
        "line 19: unexpected \"1 1 1\" after the 1 patches announced on line 1"
    );
}

#[test]
fn every_patch_points_outward() {
    let patches = patches(1.0);
    let flips = bezier::outward_flips(&patches);
    // Newell's patches are consistently oriented, all with dP/du x dP/dv pointing inward (u
    // along the rows of control points): the propagation finds no patch at odds with its
    // neighbours and flips every one.
    assert_eq!(flips, vec![true; 32]);
    let steps: Vec<f64> = (0..=8).map(|k| f64::from(k) / 8.0).collect();
    for k in 0..32 {
        for &u in &steps {
            for &v in &steps {
                let (p, n) = sample(&patches, &flips, k, u, v);
                assert!((n.length() - 1.0).abs() < 1e-9);
                let outward = if BODY.contains(&k) {
                    // The body is a surface of revolution whose profile descends, so the
                    // outward normal leans away from the axis.
                    n.dot(radial(p))
                } else if KNOB.contains(&k) || LID.contains(&k) || BOTTOM.contains(&k) {
                    // Likewise for the lid and its knob (descending from the top) and the
                    // bottom (rising from its centre). For the knob and the bottom u = 0 is the
                    // pole, where the normal is along the axis: +y at the top, -y at the bottom.
                    if u == 0.0 && !LID.contains(&k) {
                        let expected = if BOTTOM.contains(&k) { -1.0 } else { 1.0 };
                        assert!(
                            (n.y - expected).abs() < 1e-5,
                            "pole normal {n} of patch {k}"
                        );
                        continue;
                    }
                    n.dot(radial(p))
                } else if HANDLE.contains(&k) || SPOUT.contains(&k) {
                    // Tubes: each row of control points is half a cross-section, from the plane
                    // of symmetry and back to it; the tube's centre line lies midway between the
                    // ends of the curve of constant u.
                    let ends = bezier::evaluate(&patches[k], u, 0.0).0
                        + bezier::evaluate(&patches[k], u, 1.0).0;
                    n.dot(p - ends / 2.0)
                } else {
                    // The rim and the spout's tip are lips curled over like arches from u = 0
                    // to u = 1: the normal points away from the middle of the arch's base. (The
                    // inner side of the rim faces the axis, so "away from the axis" would fail.)
                    assert!(RIM.contains(&k) || SPOUT_TIP.contains(&k));
                    let ends = bezier::evaluate(&patches[k], 0.0, v).0
                        + bezier::evaluate(&patches[k], 1.0, v).0;
                    n.dot(p - ends / 2.0)
                };
                assert!(outward > 0.0, "patch {k} at ({u}, {v}): normal {n} at {p}");
            }
        }
    }
    // On the rim's inner edge the outward normal does face the axis.
    let (p, n) = sample(&patches, &flips, 0, 0.0, 0.5);
    assert!(n.dot(radial(p).normalize()) < -0.85);
}

#[test]
fn reversing_a_patch_is_detected() {
    // Transposing a patch's control points swaps u and v, which reverses dP/du x dP/dv; the
    // orientation must follow, giving the same outward normals as before.
    let mut patches = patches(1.0);
    let original = bezier::outward_flips(&patches);
    for k in [5, 13, 22, 30] {
        let p = patches[k];
        patches[k] = std::array::from_fn(|i| std::array::from_fn(|j| p[j][i]));
    }
    let flips = bezier::outward_flips(&patches);
    for k in 0..32 {
        assert_eq!(
            flips[k] != original[k],
            [5, 13, 22, 30].contains(&k),
            "patch {k}"
        );
    }
}

#[test]
fn teapot_meshes_are_valid_welded_and_consistently_wound() {
    for (size, n) in [(1.0, 8), (1.0, 4), (2.5, 16), (1.0, 3), (1.0, 2), (0.5, 64)] {
        let m = teapot(size, n);
        if n >= 3 {
            assert_valid(&m);
        } else {
            // With 2 x 2 quads per patch the spout's curled tip is too coarse for the faces to
            // follow the analytic normals; the mesh is still sound.
            assert_sound(&m);
        }
        // Welding merged the shared boundaries and the degenerate rows.
        let samples = 32 * (n + 1) * (n + 1);
        assert!((m.positions().len() as u32) < samples);
        // No two triangles run along the same edge in the same direction: the orientation is
        // consistent across patch boundaries.
        assert!(directed_edges(&m).values().all(|&c| c == 1));
        // Welding is complete: no two vertices within the tolerance have normals within 60
        // degrees of each other.
        if n > 16 {
            continue; // the pairwise search below is quadratic
        }
        let tolerance = 1e-5 * size;
        for (i, (p, a)) in m.positions().iter().zip(m.normals()).enumerate() {
            for (q, b) in m.positions()[i + 1..].iter().zip(&m.normals()[i + 1..]) {
                assert!(
                    p.distance(*q) > tolerance || a.dot(*b) < 0.5,
                    "unwelded at {p}"
                );
            }
        }
    }
}

#[test]
fn lid_top_and_bottom_centre_are_single_vertices_along_the_axis() {
    let m = teapot(1.0, 8);
    for (point, normal) in [
        (Vec3::new(0.0, 1.575, 0.0), Vec3::Y),
        (Vec3::ZERO, Vec3::NEG_Y),
    ] {
        let at: Vec<usize> = (0..m.positions().len())
            .filter(|&i| m.positions()[i].distance(point) < 1e-5)
            .collect();
        assert_eq!(at.len(), 1, "{point}");
        assert!(m.normals()[at[0]].distance(normal) < 1e-4, "{point}");
        // Its fan: one triangle per patch column around the pole, 4 patches of n columns.
        let fan = m.triangles().iter().filter(|t| t.contains(&(at[0] as u32)));
        assert_eq!(fan.count(), 4 * 8);
    }
}

#[test]
fn teapot_spans_the_expected_bounds() {
    for size in [1.0f32, 3.0] {
        let (lo, hi) = teapot(size, 8).bounds().unwrap();
        let close = |a: f32, b: f32| (a - b).abs() < 1e-5 * size;
        assert!(close(lo.x, -1.5 * size), "{lo}");
        assert!(close(lo.y, 0.0) && close(hi.y, 1.575 * size), "{lo} {hi}");
        assert!(close(lo.z, -size) && close(hi.z, size), "{lo} {hi}");
        // The spout's control points reach x = 3.525 / 2, the surface itself only about
        // 3.434 / 2: a Bezier surface lies inside the hull of its control points.
        assert!(hi.x > 1.71 * size && hi.x < 1.7625 * size, "{hi}");
    }
}

#[test]
fn creases_are_split_where_the_normals_jump() {
    // Positions held by more than one vertex are the creases. In Newell's data only one patch
    // corner meets a surface it does not continue smoothly: the lower end of the handle touches
    // the body at (-2, 0, 0.9), where the handle's normal faces the body.
    for n in [4, 8, 16] {
        let m = teapot(1.0, n);
        let mut split = Vec::new();
        for (i, p) in m.positions().iter().enumerate() {
            if let Some(j) = m.positions()[..i]
                .iter()
                .position(|q| q.distance(*p) < 1e-5)
            {
                // Split copies really differ by more than 60 degrees.
                assert!(m.normals()[i].dot(m.normals()[j]) < 0.5);
                split.push(*p);
            }
        }
        assert_eq!(split.len(), 1, "{split:?}");
        assert!(split[0].distance(Vec3::new(-1.0, 0.45, 0.0)) < 1e-6);
    }
}
