//! Slides 23-38: normals, the shading modes, Mach bands, interpolation, T-junctions, vertex
//! normals.

use super::super::analysis::*;
use super::super::draw::Projector;
use super::super::*;
use super::ctx;
use litpipe::glam::Vec3;

/// For each pixel, the brightness difference to its right neighbour, where both are well
/// inside the surface (all four neighbours covered) and at about the same depth (not across an
/// occluding contour).
fn interior_steps(frame: &Frame) -> Vec<Option<f32>> {
    let b = brightness(frame);
    let mask = covered(frame);
    let depth = frame.depth.as_ref().unwrap();
    let (w, h) = (frame.width as usize, frame.height as usize);
    let inside = |x: usize, y: usize| {
        let i = y * w + x;
        x > 0
            && y > 0
            && x + 1 < w
            && y + 1 < h
            && mask[i]
            && mask[i - 1]
            && mask[i + 1]
            && mask[i - w]
            && mask[i + w]
    };
    (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            (x + 1 < w
                && inside(x, y)
                && inside(x + 1, y)
                && (depth[i + 1] - depth[i]).abs() < 2e-3)
                .then(|| b[i + 1] - b[i])
        })
        .collect()
}

/// Steps larger than `at_least` and three times larger than the steps beside them: jumps in
/// value, not steep but continuous shading.
fn isolated_jumps(steps: &[Option<f32>], at_least: f32) -> usize {
    (1..steps.len().saturating_sub(1))
        .filter(|&i| match (steps[i - 1], steps[i], steps[i + 1]) {
            (Some(l), Some(d), Some(r)) => {
                d.abs() > at_least && d.abs() > 3.0 * l.abs().max(r.abs())
            }
            _ => false,
        })
        .count()
}

#[test]
fn slides_24_32_flat_is_piecewise_constant_gouraud_continuous_phong_keeps_the_highlight() {
    let scene = ctx().scene_one_sample("24-shading.toml").unwrap();
    let modes = fig_shading::in_each_mode(ctx(), &scene).unwrap();
    let steps: Vec<Vec<Option<f32>>> = modes.iter().map(|(_, f)| interior_steps(f)).collect();
    let share_equal = |s: &[Option<f32>]| {
        let valid: Vec<f32> = s.iter().flatten().copied().collect();
        valid.iter().filter(|d| d.abs() < 1e-6).count() as f32 / valid.len() as f32
    };
    // Flat: most neighbours are equal, and the facets' edges are jumps.
    assert!(share_equal(&steps[0]) > 0.8);
    let (flat, gouraud) = (
        isolated_jumps(&steps[0], 0.02),
        isolated_jumps(&steps[1], 0.02),
    );
    // (Gouraud's few are where the spout and the lid meet the body, surfaces that cross.)
    assert!(flat > 10 * gouraud.max(1), "{flat} {gouraud}");
    // Gouraud: hardly any neighbours are equal.
    assert!(share_equal(&steps[1]) < 0.1);
    let peak = |f: &Frame| brightness(f).into_iter().fold(0.0f32, f32::max);
    assert!(peak(&modes[2].1) > peak(&modes[1].1) + 0.15);
}

#[test]
fn slide_29_gouraud_spreads_one_highlight_and_misses_the_other() {
    let f = fig_shading::highlight_panels(ctx()).unwrap();
    let bright = |f: &Frame| brightness(f).iter().filter(|&&b| b > 0.8).count();
    let peak = |f: &Frame| brightness(f).into_iter().fold(0.0f32, f32::max);
    assert!(bright(&f[1]) > 10, "Phong shows the first highlight");
    assert!(
        bright(&f[0]) > 3 * bright(&f[1]),
        "{} vs {}",
        bright(&f[0]),
        bright(&f[1])
    );
    assert!(
        peak(&f[3]) > 1.0,
        "Phong shows the second highlight: {}",
        peak(&f[3])
    );
    assert!(
        peak(&f[2]) < peak(&f[3]) - 0.6,
        "Gouraud misses it: {}",
        peak(&f[2])
    );
}

#[test]
fn slides_34_35_mach_band_profiles_jump_in_value_then_in_slope() {
    let p = fig_shading::mach_profiles(ctx()).unwrap();
    let near_edge = |x: f32, edges: &[f32]| edges.iter().any(|e| (x - e).abs() <= 1.5);
    for (k, profile) in p.iter().enumerate() {
        let v: Vec<f32> = profile.values.iter().map(|v| v.1).collect();
        let xs: Vec<f32> = profile.values.iter().map(|v| v.0 as f32 + 1.0).collect();
        let d = differences(&v);
        let dd = differences(&d);
        // The inner edges: not the two silhouettes.
        let (lo, hi) = (xs[0] + 2.0, xs[xs.len() - 1] - 3.0);
        // The inner edges between lit faces (beyond the terminator only ambient light is left).
        // Judged on the flat profile, where a face is either lit or at the ambient level.
        let m = &profile.scene.objects[0].material;
        let ambient = m.ka * gray(profile.scene.ambient * m.ambient_color);
        let lit = |e: f32| {
            p[0].values
                .iter()
                .any(|&(x, b)| (x as f32 + 0.5 - e).abs() < 4.0 && b > ambient + 0.01)
        };
        let inner: Vec<f32> = profile
            .edges
            .iter()
            .copied()
            .filter(|&e| e > lo && e < hi && lit(e))
            .collect();
        assert!(inner.len() >= 4, "{:?}", profile.edges);
        let body = |x: f32| x > lo && x < hi;
        let largest = |vals: &[f32], at: f32, off: usize| {
            (0..vals.len())
                .filter(|&i| (xs[i + off] - at).abs() <= 1.5 + off as f32)
                .map(|i| vals[i].abs())
                .fold(0.0f32, f32::max)
        };
        match k {
            0 => {
                // Flat: constant between edges, a step at each one.
                for (i, &dv) in d.iter().enumerate() {
                    if body(xs[i]) && !near_edge(xs[i], &profile.edges) {
                        assert!(dv.abs() < 1e-5, "flat slope {dv} at {}", xs[i]);
                    }
                }
                for &e in &inner {
                    assert!(largest(&d, e, 0) > 0.01, "flat step at {e}");
                }
            }
            1 => {
                // Gouraud: continuous (the step across an edge is no larger than the steps a
                // few pixels away), linear between edges, the slope changing at each edge.
                for &e in &inner {
                    let beside = [-4.0, 4.0]
                        .map(|o| largest(&d, e + o, 0))
                        .into_iter()
                        .fold(0.0, f32::max);
                    assert!(
                        largest(&d, e, 0) < 1.5 * beside + 1e-4,
                        "Gouraud jumps at {e}"
                    );
                }
                for (i, &c) in dd.iter().enumerate() {
                    if body(xs[i]) && !near_edge(xs[i] + 0.5, &profile.edges) {
                        assert!(c.abs() < 2e-4, "Gouraud kink {c} at {}", xs[i]);
                    }
                }
                for &e in &inner {
                    assert!(largest(&dd, e, 1) > 1e-3, "Gouraud slope change at {e}");
                }
            }
            _ => {
                // Phong: smaller slope changes at the edges than Gouraud's.
                let gouraud: Vec<f32> = p[1].values.iter().map(|v| v.1).collect();
                let gdd = differences(&differences(&gouraud));
                for &e in &inner {
                    assert!(
                        largest(&dd, e, 1) < 0.7 * largest(&gdd, e, 1),
                        "Phong at {e}"
                    );
                }
            }
        }
    }
}

#[test]
fn slide_23_every_visible_face_gets_its_normal_drawn() {
    let made = (figures()
        .iter()
        .find(|f| f.id == "23-normals")
        .unwrap()
        .make)(ctx())
    .unwrap();
    let scene = ctx().scene("23-normals.toml").unwrap();
    let flat = {
        let mut s = scene.clone();
        s.render.shading = litpipe::Shading::Flat;
        s
    };
    let frame = ctx()
        .render(
            &flat,
            Outputs {
                depth: true,
                ..Outputs::default()
            },
        )
        .unwrap();
    let mesh = super::overlay::world_mesh(&flat, 0);
    let projector = Projector::new(&flat);
    let length = 0.35 * object_sphere(&flat, 0).1;
    let (mut drawn, mut total) = (0, 0);
    for t in 0..mesh.triangles().len() {
        let c = mesh.corners(t);
        let (p, n) = ((c[0] + c[1] + c[2]) / 3.0, litpipe::normals::face_normal(c));
        if n.dot(flat.camera.eye - p) <= 0.0 || !super::overlay::visible(&projector, &frame, p) {
            continue;
        }
        total += 1;
        // Halfway along the arrow the left panel is the arrows' yellow.
        // (A one-pixel line may straddle two pixels: look at the 3 x 3 around.)
        let q = projector.world_to_pixel(p + 0.5 * length * n).unwrap();
        let yellow = (0..9).any(|k| {
            let (x, y) = (q.x as i64 + k % 3 - 1, q.y as i64 + k / 3 - 1);
            let [r, g, b] = made.image.get(x.max(0) as u32, y.max(0) as u32);
            r > 180 && g > 150 && b < 140
        });
        drawn += yellow as usize;
    }
    assert!(total >= 20, "{total} visible faces");
    assert!(drawn as f32 >= 0.9 * total as f32, "{drawn} of {total}");
}

#[test]
fn slide_36_screen_space_differs_on_large_deep_triangles_and_agrees_on_small_ones() {
    let rows = fig_artifacts::interpolation_rows(ctx()).unwrap();
    let max =
        |r: &fig_artifacts::InterpolationRow| r.difference.iter().copied().fold(0.0f32, f32::max);
    let (plane, plane_fine, cube, cube_fine) =
        (max(&rows[0]), max(&rows[1]), max(&rows[2]), max(&rows[3]));
    assert!(plane > 0.2 && cube > 0.2, "{plane} {cube}");
    assert!(
        plane_fine < 0.1 * plane && cube_fine < 0.1 * cube,
        "{plane_fine} {cube_fine}"
    );
}

/// The largest brightness step across the boundary between columns `c - 1` and `c`, and the
/// largest step between any other pair of horizontal neighbours inside the surface.
fn seam_and_rest(frame: &Frame, c: usize) -> (f32, f32) {
    let steps = interior_steps(frame);
    let w = frame.width as usize;
    let (mut seam, mut rest) = (0.0f32, 0.0f32);
    for (i, s) in steps.iter().enumerate() {
        if let Some(s) = s {
            if i % w == c - 1 {
                seam = seam.max(s.abs());
            } else if i % w != c && i % w != c - 2 {
                rest = rest.max(s.abs());
            }
        }
    }
    (seam, rest)
}

#[test]
fn slide_37_the_t_junctions_are_found_and_their_seam_is_repaired() {
    let d = fig_artifacts::tjunction_data(ctx()).unwrap();
    let (_, planted) = litpipe::specimens::tjunction_grid();
    let mut found: Vec<Vec3> = d.report.t_junctions.iter().map(|j| j.position).collect();
    found.sort_by(|a, b| a.z.total_cmp(&b.z));
    assert_eq!(found.len(), planted.len());
    for p in &found {
        assert!(planted.iter().any(|q| q.distance(*p) < 1e-6) && p.x.abs() < 1e-6);
    }
    assert!(
        litpipe::topology::check(&d.fixed_scene.objects[0].mesh, 1e-5)
            .t_junctions
            .is_empty(),
        "the repaired mesh has none"
    );
    // The junctions lie on x = 0, which the camera (in the plane x = 0) sees as the boundary
    // between the two middle columns.
    let c = d.frame.width as usize / 2;
    let (seam, rest) = seam_and_rest(&d.frame, c);
    let (seam_fixed, rest_fixed) = seam_and_rest(&d.fixed_frame, c);
    assert!(seam > 3.0 * rest, "a seam: {seam} against {rest} elsewhere");
    assert!(
        seam_fixed <= 1.2 * rest_fixed,
        "no seam: {seam_fixed} against {rest_fixed}"
    );
}

#[test]
fn slide_38_vertex_normals_flatten_the_sheet_and_round_the_cube() {
    let rows = fig_artifacts::normal_panels(ctx()).unwrap();
    // The middle half of the sheet, left to right, along the middle row.
    let spread = |p: &fig_artifacts::NormalPanel| {
        let (w, h) = (p.frame.width as usize, p.frame.height as usize);
        let b = brightness(&p.frame);
        let row = &b[(h / 2) * w + w / 4..(h / 2) * w + 3 * w / 4];
        let (lo, hi) = row
            .iter()
            .fold((f32::MAX, f32::MIN), |(lo, hi), &v| (lo.min(v), hi.max(v)));
        hi - lo
    };
    let errors = |p: &fig_artifacts::NormalPanel| {
        let mut e: Vec<f32> = p.error.iter().flatten().copied().collect();
        e.sort_by(f32::total_cmp);
        e
    };
    let sheet = &rows[0];
    for p in &sheet[..3] {
        assert!(
            spread(p) < 0.02,
            "averaged, area or angle: flat, {}",
            spread(p)
        );
        assert!(
            *errors(p).last().unwrap() > 50.0,
            "although the true normals tilt by 57 degrees"
        );
    }
    assert!(
        spread(&sheet[3]) > 0.3,
        "creases show the folds: {}",
        spread(&sheet[3])
    );
    let cube = &rows[1];
    for p in &cube[..3] {
        let e = errors(p);
        assert!(
            e[e.len() / 2] > 15.0,
            "rounded off: median error {}",
            e[e.len() / 2]
        );
    }
    let e = errors(&cube[3]);
    assert!(
        e[e.len() * 99 / 100] < 1.0,
        "split at creases, the faces are flat again"
    );
    // The plain average depends on how the faces were split; the angle-weighted one does not.
    let cube_mesh = litpipe::specimens::welded_cube();
    let avg = litpipe::normals::vertex_normals(&cube_mesh, litpipe::NormalMode::Average);
    let angle = litpipe::normals::vertex_normals(&cube_mesh, litpipe::NormalMode::Angle);
    let worst = avg
        .iter()
        .zip(&angle)
        .map(|(a, b)| a.angle_between(*b).to_degrees())
        .fold(0.0, f32::max);
    assert!(worst > 5.0, "{worst}");
}
