//! Multisampling and alpha (`render.samples`, `render.alpha`): the same image at every thread
//! count and SIMD level, interior pixels as with one sample, alpha as covered area, and the
//! averaged term images adding up.
#![allow(clippy::needless_range_loop)] // Pixels are compared across several planes by index.

mod common;

use common::*;
use litpipe::glam::Vec3;
use litpipe::scene::*;
use litpipe::{Frame, Mesh, Outputs, Renderer, SimdLevel};

/// A smooth sphere in front of a tilted quad, lit by two lights: silhouettes over the
/// background and over another surface, and many small triangles' shared edges.
fn spheres(shading: Shading, samples: u32, alpha: bool) -> Scene {
    let sphere = smooth_sphere(0.8, 24, 12);
    let quad = Mesh::new(
        vec![
            Vec3::new(-1.5, -1.2, -0.5),
            Vec3::new(1.4, -1.0, -0.9),
            Vec3::new(1.2, 1.3, -0.7),
            Vec3::new(-1.3, 1.1, -0.4),
        ],
        vec![[0, 1, 2], [0, 2, 3]],
    )
    .unwrap();
    let quad = litpipe::normals::apply(quad, litpipe::NormalMode::Face);
    scene(
        RenderSettings {
            samples,
            alpha,
            background: Vec3::new(0.1, 0.2, 0.3),
            ..settings(96, 80, shading)
        },
        perspective_camera(Vec3::new(0.3, 0.2, 3.5), Vec3::ZERO, 45.0, 0.5, 20.0),
        vec![object(sphere, shiny()), object(quad, Material::default())],
        point_and_directional(),
        Vec3::splat(0.1),
    )
}

/// Everything a frame holds, as bits.
fn bits(f: &Frame) -> Vec<u32> {
    let mut v: Vec<u32> = f.color.iter().map(|&b| b as u32).collect();
    v.extend(f.alpha.iter().flatten().map(|&a| a as u32 + 1000));
    for plane in [&f.linear, &f.depth, &f.position, &f.normal]
        .into_iter()
        .flatten()
    {
        v.extend(plane.iter().map(|x| x.to_bits()));
    }
    v.extend(f.coverage.iter().flatten());
    if let Some(t) = &f.terms {
        for plane in [&t.emission, &t.ambient, &t.diffuse, &t.specular] {
            v.extend(plane.iter().map(|x| x.to_bits()));
        }
    }
    v
}

#[test]
fn every_thread_count_and_simd_level_gives_the_same_image_at_every_sample_count() {
    let all = Outputs {
        linear: true,
        depth: true,
        coverage: true,
        position: true,
        normal: true,
        terms: true,
        light: Some(0),
    };
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        for samples in [2, 4, 8, 16] {
            for (alpha, outputs) in [(false, Outputs::default()), (true, all)] {
                let s = spheres(shading, samples, alpha);
                let reference = Renderer::with_simd(1, SimdLevel::Scalar)
                    .unwrap()
                    .render_with(&s, outputs)
                    .unwrap();
                let want = bits(&reference);
                for level in SimdLevel::ALL.into_iter().filter(|l| l.is_supported()) {
                    for threads in [1, 2, 3] {
                        let got = Renderer::with_simd(threads, level)
                            .unwrap()
                            .render_with(&s, outputs)
                            .unwrap();
                        assert!(
                            bits(&got) == want,
                            "{shading:?}, {samples} samples, alpha {alpha}: {level:?} on \
                             {threads} threads differs"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn more_samples_change_only_edge_pixels_and_keep_interior_ones_exact() {
    // One large triangle: a pixel whose samples it covers whole is shaded as with one sample,
    // bit for bit; edge pixels lie between the background and the surface.
    let mesh = Mesh::new(
        vec![
            Vec3::new(-0.8, -0.7, 0.0),
            Vec3::new(0.9, -0.5, 0.3),
            Vec3::new(0.1, 0.85, -0.2),
        ],
        vec![[0, 1, 2]],
    )
    .unwrap();
    let mesh = litpipe::normals::apply(mesh, litpipe::NormalMode::Face);
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        let make = |samples, alpha| {
            scene(
                RenderSettings {
                    samples,
                    alpha,
                    ..settings(64, 64, shading)
                },
                ortho_camera(2.0),
                vec![object(mesh.clone(), shiny())],
                point_and_directional(),
                Vec3::splat(0.1),
            )
        };
        let linear = Outputs {
            linear: true,
            ..Outputs::default()
        };
        let one = render(&make(1, false), 2, linear);
        for samples in [2, 4, 8, 16] {
            let many = render(&make(samples, true), 2, linear);
            let alpha = many.alpha.as_ref().unwrap();
            let (mut interior, mut edge) = (0, 0);
            for i in 0..64 * 64 {
                if alpha[i] == 255 {
                    interior += 1;
                    assert_eq!(many.color[3 * i..3 * i + 3], one.color[3 * i..3 * i + 3]);
                    let (a, b) = (
                        &many.linear.as_ref().unwrap(),
                        &one.linear.as_ref().unwrap(),
                    );
                    assert_eq!(a[3 * i..3 * i + 3], b[3 * i..3 * i + 3], "pixel {i}");
                } else if alpha[i] > 0 {
                    edge += 1;
                }
            }
            assert!(
                interior > 800 && edge > 60,
                "{interior} interior, {edge} edge pixels"
            );
        }
    }
}

#[test]
fn alpha_sums_to_the_triangle_area_and_composites_to_the_image_without_alpha() {
    // 64 x 64 pixels over 2 x 2 world units: 32 pixels per unit.
    let p = [
        Vec3::new(-0.83, -0.71, 0.0),
        Vec3::new(0.91, -0.47, 0.0),
        Vec3::new(0.13, 0.87, 0.0),
    ];
    let area = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length() * 32.0 * 32.0;
    let mesh = Mesh::new(p.to_vec(), vec![[0, 1, 2]]).unwrap();
    let make = |samples, alpha| {
        scene(
            RenderSettings {
                samples,
                alpha,
                background: Vec3::new(0.2, 0.5, 0.1),
                ..settings(64, 64, Shading::Flat)
            },
            ortho_camera(2.0),
            vec![object(mesh.clone(), emissive(Vec3::new(0.9, 0.3, 0.6)))],
            vec![],
            Vec3::ZERO,
        )
    };
    for samples in [1, 2, 4, 8, 16] {
        let with = render(&make(samples, true), 2, Outputs::default());
        let without = render(&make(samples, false), 2, Outputs::default());
        let alpha = with.alpha.as_ref().unwrap();
        let sum: f32 = alpha.iter().map(|&a| a as f32 / 255.0).sum();
        // Sampling error along the perimeter (about 200 px) shrinks with more samples.
        let tolerance = 0.02 * area * 4.0 / samples as f32;
        assert!(
            (sum - area).abs() < tolerance.max(0.01 * area),
            "{samples} samples: alpha sums to {sum}, area {area}"
        );
        // Straight alpha: the colour is the surface's, and over the background in linear
        // light (linear bytes here) it gives the image without alpha, to rounding.
        for i in 0..64 * 64 {
            let a = alpha[i] as f32 / 255.0;
            for c in 0..3 {
                let bg = [0.2, 0.5, 0.1][c];
                let composite = a * with.color[3 * i + c] as f32 / 255.0 + (1.0 - a) * bg;
                let plain = without.color[3 * i + c] as f32 / 255.0;
                assert!((composite - plain).abs() < 1.5 / 255.0, "pixel {i}");
            }
            if alpha[i] > 0 {
                assert_eq!(with.color[3 * i..3 * i + 3], [230, 77, 153], "pixel {i}");
            }
        }
    }
}

#[test]
fn term_images_add_up_to_the_linear_image_at_four_samples() {
    let outputs = Outputs {
        linear: true,
        terms: true,
        ..Outputs::default()
    };
    for shading in [Shading::Flat, Shading::Phong] {
        let mut s = spheres(shading, 4, false);
        // A black background: its samples add nothing to either side.
        s.render.background = Vec3::ZERO;
        let f = render(&s, 2, outputs);
        let (l, t) = (f.linear.as_ref().unwrap(), f.terms.as_ref().unwrap());
        let mut partial = 0;
        for i in 0..l.len() {
            let sum = t.emission[i] + t.ambient[i] + t.diffuse[i] + t.specular[i];
            assert!(
                (sum - l[i]).abs() <= 1e-5 * l[i].abs().max(1.0),
                "{shading:?}: value {i}: terms {sum}, linear {}",
                l[i]
            );
            partial += usize::from(l[i] > 0.0 && l[i] < 0.05);
        }
        assert!(partial > 0);
    }
}

#[test]
fn a_sample_count_other_than_a_power_of_two_up_to_16_is_an_error() {
    let mut s = spheres(Shading::Phong, 3, false);
    let err = Renderer::new(1).unwrap().render(&s).unwrap_err();
    assert_eq!(
        err.to_string(),
        "render.samples: must be 1, 2, 4, 8 or 16, got 3"
    );
    s.render.samples = 32;
    assert!(Renderer::new(1).unwrap().render(&s).is_err());
}

#[test]
fn dense_coloured_meshes_give_the_scalar_levels_image_at_every_level() {
    // Phong's mixed pixels are lit many at a time at the SIMD levels (in batches of a few
    // thousand entries per tile) and one at a time by the scalar reference. A dense sphere
    // filling the frame makes nearly every pixel mixed, by several triangles, so that a tile
    // holds more entries than one batch at 8 and 16 samples; half its vertices coloured and a
    // plain quad beside it put uncoloured objects into a coloured frame.
    let sphere = smooth_sphere(1.0, 160, 80);
    let n = sphere.positions().len();
    let colors = (0..n)
        .map(|i| {
            let t = i as f32 / n as f32;
            Vec3::new(0.2 + 0.8 * t, 1.0 - 0.7 * t, 0.5 + 0.5 * (7.0 * t).sin())
        })
        .collect();
    let sphere = sphere.with_colors(colors).unwrap();
    let quad = Mesh::new(
        vec![
            Vec3::new(-3.0, -3.0, -1.5),
            Vec3::new(3.0, -3.0, -1.5),
            Vec3::new(3.0, 3.0, -1.5),
            Vec3::new(-3.0, 3.0, -1.5),
        ],
        vec![[0, 1, 2], [0, 2, 3]],
    )
    .unwrap();
    let quad = litpipe::normals::apply(quad, litpipe::NormalMode::Face);
    for samples in [4, 8, 16] {
        for (alpha, interpolation) in [
            (false, Interpolation::Perspective),
            (true, Interpolation::Screen),
        ] {
            let s = scene(
                RenderSettings {
                    samples,
                    alpha,
                    interpolation,
                    background: Vec3::new(0.1, 0.2, 0.3),
                    ..settings(128, 96, Shading::Phong)
                },
                perspective_camera(Vec3::new(0.2, 0.3, 2.6), Vec3::ZERO, 50.0, 0.5, 20.0),
                vec![
                    object(sphere.clone(), shiny()),
                    object(quad.clone(), Material::default()),
                ],
                point_and_directional(),
                Vec3::splat(0.1),
            );
            let reference = Renderer::with_simd(1, SimdLevel::Scalar)
                .unwrap()
                .render(&s)
                .unwrap();
            // Shaded (not background) pixels: the sphere and the quad cover the frame.
            let bg = reference.color[..3].to_vec();
            let covered = reference.color.chunks(3).filter(|p| *p != bg).count();
            assert!(covered > 128 * 96 / 2, "{covered} pixels covered");
            for level in SimdLevel::levels_under_test() {
                for threads in [1, 2] {
                    let got = Renderer::with_simd(threads, level)
                        .unwrap()
                        .render(&s)
                        .unwrap();
                    assert!(
                        got.color == reference.color && got.alpha == reference.alpha,
                        "{samples} samples, alpha {alpha}: {level:?} on {threads} threads \
                         differs from the scalar level"
                    );
                }
            }
        }
    }
}
