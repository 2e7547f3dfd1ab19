//! Term images: emission + ambient + diffuse + specular is the unclamped image, and the
#![allow(clippy::needless_range_loop)] // Parallel arrays read clearest by index.
//! per-light images add up to diffuse + specular.

mod common;
use common::*;
use litpipe::glam::Vec3;
use litpipe::scene::*;
use litpipe::{Outputs, RenderError, Renderer};

fn lit_scene(shading: Shading) -> Scene {
    let mesh = smooth_sphere(1.0, 24, 12);
    let material = Material {
        emission: Vec3::new(0.05, 0.0, 0.02),
        ..Material::from_color(Vec3::new(0.7, 0.5, 0.3))
    };
    let lights = point_and_directional();
    let mut r = settings(96, 80, shading);
    r.cull = Cull::Back;
    scene(
        r,
        ortho_camera(2.4),
        vec![object(mesh, material)],
        lights,
        Vec3::splat(0.25),
    )
}

#[test]
fn terms_add_up_to_the_unclamped_image_in_every_mode() {
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        let s = lit_scene(shading);
        let f = render(
            &s,
            2,
            Outputs {
                linear: true,
                terms: true,
                ..Outputs::default()
            },
        );
        let t = f.terms.as_ref().unwrap();
        let linear = f.linear.as_ref().unwrap();
        let mut lit = 0;
        for i in 0..linear.len() {
            let sum = t.emission[i] + t.ambient[i] + t.diffuse[i] + t.specular[i];
            let covered = sum != 0.0;
            if covered {
                lit += 1;
                assert!(
                    (sum - linear[i]).abs() < 1e-5,
                    "{shading:?} value {i}: {sum} vs {}",
                    linear[i]
                );
            }
        }
        assert!(lit > 3000, "{shading:?}: {lit} values on the sphere");
        // And the bytes of the colour image are those of the unclamped image, clamped.
        let plain = render(&s, 1, Outputs::default());
        let diff = plain
            .color
            .iter()
            .zip(&f.color)
            .map(|(a, b)| a.abs_diff(*b))
            .max()
            .unwrap();
        assert_eq!(
            diff, 0,
            "{shading:?}: images with and without terms differ by {diff}"
        );
    }
}

#[test]
fn light_images_add_up_to_diffuse_plus_specular() {
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        let s = lit_scene(shading);
        let per_light: Vec<Vec<f32>> = (0..2)
            .map(|k| {
                render(
                    &s,
                    2,
                    Outputs {
                        terms: true,
                        light: Some(k),
                        ..Outputs::default()
                    },
                )
                .terms
                .unwrap()
                .light
                .unwrap()
            })
            .collect();
        let all = render(
            &s,
            2,
            Outputs {
                terms: true,
                ..Outputs::default()
            },
        )
        .terms
        .unwrap();
        for i in 0..all.diffuse.len() {
            let sum = per_light[0][i] + per_light[1][i];
            assert!(
                (sum - (all.diffuse[i] + all.specular[i])).abs() < 1e-5,
                "{shading:?} value {i}"
            );
        }
        assert!(per_light[0].iter().any(|&v| v > 0.1) && per_light[1].iter().any(|&v| v > 0.1));
    }
}

#[test]
fn asking_for_a_missing_light_is_an_error() {
    let s = lit_scene(Shading::Phong);
    let e = Renderer::new(1)
        .unwrap()
        .render_with(
            &s,
            Outputs {
                light: Some(2),
                ..Outputs::default()
            },
        )
        .unwrap_err();
    assert!(matches!(
        e,
        RenderError::NoSuchLight {
            index: 2,
            n_lights: 2
        }
    ));
    assert_eq!(
        e.to_string(),
        "there is no light 2 to show: the scene has 2 lights (counted from 0)"
    );
}

#[test]
fn gouraud_positions_and_normals_are_phongs() {
    // Gouraud transforms only the normals of the vertices that kept triangles use (after
    // setup); Phong transforms every vertex's before it. Both interpolate the same vertex
    // normals, so where one shows a normal the other shows the same bits, on a sphere whose
    // far side is culled in whole clusters and whose silhouette is cut by the image's edge.
    let mut s = lit_scene(Shading::Phong);
    s.objects[0].mesh = smooth_sphere(1.0, 64, 32).into();
    s.objects[0].transform.translate = Vec3::new(0.6, 0.0, 0.0);
    let outputs = Outputs {
        position: true,
        normal: true,
        ..Outputs::default()
    };
    let phong = render(&s, 2, outputs);
    s.render.shading = Shading::Gouraud;
    let gouraud = render(&s, 2, outputs);
    let normals = phong.normal.as_ref().unwrap();
    let covered = normals
        .chunks(3)
        .filter(|n| n.iter().any(|&v| v != 0.0))
        .count();
    assert!(covered > 2000, "{covered} pixels show the sphere");
    for (name, g, p) in [
        ("normal", &gouraud.normal, &phong.normal),
        ("position", &gouraud.position, &phong.position),
    ] {
        let (g, p) = (g.as_ref().unwrap(), p.as_ref().unwrap());
        let first = (0..p.len()).find(|&i| g[i].to_bits() != p[i].to_bits());
        assert_eq!(first, None, "{name} value {first:?} differs");
    }
}

#[test]
fn geometry_planes_change_no_colour_and_match_the_full_path() {
    // Depth, position and normal alone take the colour-only shading (many pixels at a time)
    // and write the planes beside it; with `linear` too, every plane comes from the
    // pixel-at-a-time loop. Both must give the same bytes and the same planes.
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        for alpha in [false, true] {
            let mut s = lit_scene(shading);
            s.render.alpha = alpha;
            for level in litpipe::SimdLevel::ALL
                .into_iter()
                .filter(|l| l.is_supported())
            {
                let r = Renderer::with_simd(2, level).unwrap();
                let plain = r.render(&s).unwrap();
                let geometry = Outputs {
                    depth: true,
                    position: true,
                    normal: true,
                    ..Outputs::default()
                };
                let fast = r.render_with(&s, geometry).unwrap();
                let full = r
                    .render_with(
                        &s,
                        Outputs {
                            linear: true,
                            ..geometry
                        },
                    )
                    .unwrap();
                let what = format!("{shading:?}, alpha {alpha}, {}", level.name());
                assert_eq!(fast.color, plain.color, "{what}");
                assert_eq!(fast.alpha, plain.alpha, "{what}");
                assert_eq!(full.color, plain.color, "{what}");
                assert_eq!(fast.depth, full.depth, "{what}");
                assert_eq!(fast.position, full.position, "{what}");
                assert_eq!(fast.normal, full.normal, "{what}");
                let drawn = fast
                    .depth
                    .as_ref()
                    .unwrap()
                    .iter()
                    .filter(|&&d| d < 1.0)
                    .count();
                assert!(drawn > 1000, "{what}: {drawn} pixels drawn");
            }
        }
    }
}
