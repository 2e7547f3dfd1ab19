//! Flat, Gouraud and Phong shading on the same coarse object (slides 24-32).

mod common;
use common::*;
use litpipe::glam::Vec3;
use litpipe::primitives::Primitive;
use litpipe::scene::*;
use litpipe::{Mesh, Outputs};

fn render_mesh(mesh: &Mesh, shading: Shading, light_dir: Vec3) -> Vec<f32> {
    let light = Light {
        kind: LightKind::Directional {
            direction: light_dir,
        },
        diffuse: Vec3::ONE,
        specular: Vec3::ONE,
    };
    let mut r = settings(200, 200, shading);
    r.cull = Cull::Back;
    let s = scene(
        r,
        ortho_camera(2.4),
        vec![object(mesh.clone(), shiny())],
        vec![light],
        Vec3::splat(0.2),
    );
    // Luminance-free measure: the blue channel, unclamped.
    linear_image(&s).chunks_exact(3).map(|c| c[2]).collect()
}

#[test]
fn gouraud_misses_a_highlight_inside_a_triangle_that_phong_shows() {
    // A coarse icosphere; light and viewer arranged so the mirror direction hits the middle of
    // a face, far from every vertex (slide 29, right).
    let mesh = litpipe::normals::apply(
        Primitive::Icosphere {
            radius: 1.0,
            subdivisions: 0,
        }
        .mesh(),
        litpipe::NormalMode::Average,
    );
    // Find the face whose centroid normal is closest to +Z (the view direction).
    let (best, _) = (0..mesh.triangles().len())
        .map(|t| {
            let c = mesh.corners(t);
            (t, ((c[0] + c[1] + c[2]) / 3.0).normalize().z)
        })
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    let c = mesh.corners(best);
    let n_face = ((c[0] + c[1] + c[2]) / 3.0).normalize();
    // Light direction so that R = V = +Z at that normal: L = 2 N (N.V) - V.
    let l = 2.0 * n_face.z * n_face - Vec3::Z;
    let phong = render_mesh(&mesh, Shading::Phong, -l);
    let gouraud = render_mesh(&mesh, Shading::Gouraud, -l);
    let flat = render_mesh(&mesh, Shading::Flat, -l);
    let max = |v: &[f32]| v.iter().copied().fold(0.0f32, f32::max);
    // Phong reaches the full highlight (ks = 0.9 on top of the diffuse); Gouraud's vertices
    // all see (R . V)^80 close to 0, so its maximum stays far below.
    assert!(max(&phong) > 1.2, "phong max {}", max(&phong));
    assert!(
        max(&gouraud) < max(&phong) - 0.6,
        "gouraud max {} vs phong {}",
        max(&gouraud),
        max(&phong)
    );
    // Flat shading evaluates at the centroid with the face normal: that face gets the full
    // highlight over its whole area.
    assert!(max(&flat) > 1.2);
}

#[test]
fn gouraud_spreads_a_highlight_at_a_vertex_over_its_triangles() {
    // Highlight exactly at a vertex: Gouraud interpolates that vertex's bright value across
    // every adjacent triangle, Phong keeps it small (slide 29, left).
    let mesh = litpipe::normals::apply(
        Primitive::Icosphere {
            radius: 1.0,
            subdivisions: 1,
        }
        .mesh(),
        litpipe::NormalMode::Average,
    );
    let (v, _) = mesh
        .normals()
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.z.total_cmp(&b.1.z))
        .unwrap();
    let n = mesh.normals()[v];
    let l = 2.0 * n.z * n - Vec3::Z;
    let phong = render_mesh(&mesh, Shading::Phong, -l);
    let gouraud = render_mesh(&mesh, Shading::Gouraud, -l);
    let bright = |img: &[f32]| img.iter().filter(|&&b| b > 0.9).count();
    assert!(
        bright(&phong) > 20,
        "phong has a highlight: {}",
        bright(&phong)
    );
    assert!(
        bright(&gouraud) > 3 * bright(&phong),
        "gouraud spreads it: {} vs {}",
        bright(&gouraud),
        bright(&phong)
    );
}

#[test]
fn gouraud_equals_phong_when_all_normals_agree() {
    // A flat square with equal vertex normals under a directional light and infinite viewer:
    // the equation is the same at every point, so all three modes give the same image.
    let mesh = Mesh::with_normals(
        vec![
            Vec3::new(-0.8, -0.8, 0.0),
            Vec3::new(0.8, -0.8, 0.0),
            Vec3::new(0.8, 0.8, 0.0),
            Vec3::new(-0.8, 0.8, 0.0),
        ],
        vec![Vec3::Z; 4],
        vec![[0, 1, 2], [0, 2, 3]],
    )
    .unwrap();
    let light = Light {
        kind: LightKind::Directional {
            direction: Vec3::new(-0.3, -0.2, -1.0),
        },
        diffuse: Vec3::ONE,
        specular: Vec3::ONE,
    };
    let mut images = Vec::new();
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        let mut r = settings(64, 64, shading);
        r.viewer = Viewer::Infinite;
        let s = scene(
            r,
            ortho_camera(2.0),
            vec![object(mesh.clone(), shiny())],
            vec![light],
            Vec3::splat(0.2),
        );
        images.push(common::render(&s, 1, Outputs::default()).color);
    }
    assert_eq!(images[0], images[1]);
    assert_eq!(images[1], images[2]);
}

#[test]
fn flat_shading_is_constant_per_triangle_and_gouraud_is_continuous_across_edges() {
    let mesh = smooth_sphere(1.0, 12, 6);
    let l = Vec3::new(-0.4, -0.5, -1.0);
    let flat = render_mesh(&mesh, Shading::Flat, l);
    let gouraud = render_mesh(&mesh, Shading::Gouraud, l);
    // Largest jump between horizontal neighbours, both on the sphere.
    let jump = |img: &[f32]| {
        let mut worst = 0.0f32;
        for y in 0..200 {
            for x in 0..199 {
                let (a, b) = (img[y * 200 + x], img[y * 200 + x + 1]);
                if a > 0.05 && b > 0.05 {
                    worst = worst.max((a - b).abs());
                }
            }
        }
        worst
    };
    assert!(
        jump(&flat) > 4.0 * jump(&gouraud),
        "flat {} gouraud {}",
        jump(&flat),
        jump(&gouraud)
    );
}

#[test]
fn two_sided_lighting_lights_back_faces_with_the_flipped_normal() {
    // A square facing away from the camera (clockwise as seen), lit from the camera side.
    let mesh = Mesh::with_normals(
        vec![
            Vec3::new(-0.8, -0.8, 0.0),
            Vec3::new(0.8, 0.8, 0.0),
            Vec3::new(0.8, -0.8, 0.0),
        ],
        vec![-Vec3::Z; 3],
        vec![[0, 1, 2]],
    )
    .unwrap();
    let light = Light {
        kind: LightKind::Directional {
            direction: -Vec3::Z,
        },
        diffuse: Vec3::ONE,
        specular: Vec3::ZERO,
    };
    let m = Material {
        ka: 0.0,
        kd: 1.0,
        ks: 0.0,
        ..Material::from_color(Vec3::ONE)
    };
    let shade = |two_sided: bool, shading: Shading| {
        let mut r = settings(32, 32, shading);
        r.two_sided = two_sided;
        let s = scene(
            r,
            ortho_camera(2.0),
            vec![object(mesh.clone(), m)],
            vec![light],
            Vec3::ZERO,
        );
        common::render(&s, 1, Outputs::default()).pixel(20, 20)
    };
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        assert_eq!(
            shade(false, shading),
            [0, 0, 0],
            "{shading:?}: one-sided, the normal faces away"
        );
        assert_eq!(
            shade(true, shading),
            [255, 255, 255],
            "{shading:?}: two-sided, lit with -N"
        );
    }
}

#[test]
fn culling_modes_select_faces() {
    let ccw = Mesh::new(
        vec![
            Vec3::new(-0.8, -0.8, 0.0),
            Vec3::new(0.8, -0.8, 0.0),
            Vec3::new(0.0, 0.8, 0.0),
        ],
        vec![[0, 1, 2]],
    )
    .unwrap();
    let cw = Mesh::new(ccw.positions().to_vec(), vec![[0, 2, 1]]).unwrap();
    let covered = |mesh: &Mesh, cull: Cull| {
        let mut r = settings(32, 32, Shading::Flat);
        r.cull = cull;
        let s = scene(
            r,
            ortho_camera(2.0),
            vec![object(
                litpipe::normals::apply(mesh.clone(), litpipe::NormalMode::Average),
                emissive(Vec3::ONE),
            )],
            vec![],
            Vec3::ZERO,
        );
        common::render(&s, 1, Outputs::default()).pixel(16, 16) != [0, 0, 0]
    };
    assert!(covered(&ccw, Cull::Back) && !covered(&cw, Cull::Back));
    assert!(!covered(&ccw, Cull::Front) && covered(&cw, Cull::Front));
    assert!(covered(&ccw, Cull::None) && covered(&cw, Cull::None));
}

#[test]
fn images_are_identical_for_every_thread_count() {
    let mesh = smooth_sphere(1.0, 64, 32);
    let light = Light {
        kind: LightKind::Point {
            position: Vec3::new(2.0, 2.0, 3.0),
            attenuation: [1.0, 0.1, 0.0],
        },
        diffuse: Vec3::ONE,
        specular: Vec3::ONE,
    };
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        let s = scene(
            settings(333, 211, shading),
            ortho_camera(2.2),
            vec![object(mesh.clone(), shiny())],
            vec![light],
            Vec3::splat(0.2),
        );
        let outputs = Outputs {
            linear: true,
            depth: true,
            ..Outputs::default()
        };
        let one = common::render(&s, 1, outputs);
        for threads in [2, 3, 7] {
            let other = common::render(&s, threads, outputs);
            assert_eq!(one, other, "{shading:?} with {threads} threads");
        }
    }
}

#[test]
fn meshes_denser_than_the_pixels_shade_alike_on_every_simd_level() {
    use litpipe::{Renderer, SimdLevel};
    // Triangles far below a pixel (where the shading passes drop their triangle cache) over
    // whole tiles, beside a coarse sphere (where they keep it), under a perspective camera.
    let mut dense = object(smooth_sphere(1.0, 400, 200), shiny());
    dense.transform.translate = Vec3::new(-0.4, 0.0, 0.0);
    let mut coarse = object(smooth_sphere(0.4, 16, 8), shiny());
    coarse.transform.translate = Vec3::new(1.0, 0.0, 0.5);
    let camera = perspective_camera(Vec3::new(0.0, 0.2, 3.0), Vec3::ZERO, 50.0, 0.5, 20.0);
    let cases = [
        (
            Shading::Gouraud,
            Interpolation::Perspective,
            Encoding::Linear,
        ),
        (Shading::Gouraud, Interpolation::Screen, Encoding::Linear),
        (Shading::Gouraud, Interpolation::Perspective, Encoding::Srgb),
        (Shading::Phong, Interpolation::Perspective, Encoding::Linear),
    ];
    for (shading, interpolation, encoding) in cases {
        let mut r = settings(200, 150, shading);
        r.cull = Cull::Back;
        r.interpolation = interpolation;
        r.encoding = encoding;
        let s = scene(
            r,
            camera,
            vec![dense.clone(), coarse.clone()],
            point_and_directional(),
            Vec3::splat(0.2),
        );
        let reference = Renderer::with_simd(2, SimdLevel::Scalar)
            .unwrap()
            .render(&s)
            .unwrap();
        assert!(reference.stats.pixels_shaded > 3000);
        assert!(2 * reference.stats.triangles_rasterized > reference.stats.pixels_shaded);
        for level in SimdLevel::levels_under_test() {
            let frame = Renderer::with_simd(2, level).unwrap().render(&s).unwrap();
            let differing = (frame.color.iter().zip(&reference.color))
                .filter(|(a, b)| a != b)
                .count();
            assert_eq!(
                differing, 0,
                "bytes that differ at {level:?} with {shading:?}, {interpolation:?}, {encoding:?}"
            );
        }
    }
}

#[test]
fn images_are_identical_on_every_simd_level() {
    use litpipe::{Renderer, SimdLevel};
    // Two objects with different materials (so groups of eight mix materials), every light
    // kind, both specular models and viewers, two-sided lighting with culling off.
    let sphere = smooth_sphere(0.7, 40, 20);
    let torus = litpipe::normals::apply(
        Primitive::Torus {
            radius: 0.8,
            tube_radius: 0.2,
            segments: 24,
            tube_segments: 12,
        }
        .mesh(),
        litpipe::NormalMode::Angle,
    );
    let mut lights = point_and_directional();
    lights.push(Light {
        kind: LightKind::Spot {
            position: Vec3::new(0.0, 0.0, 3.0),
            direction: -Vec3::Z,
            cutoff: 20.0,
            exponent: 5.0,
            attenuation: [1.0, 0.0, 0.05],
        },
        diffuse: Vec3::new(0.6, 0.2, 0.1),
        specular: Vec3::ONE,
    });
    let mut torus_object = object(
        torus,
        Material {
            shininess: 7.5,
            ..Material::from_color(Vec3::new(0.2, 0.8, 0.3))
        },
    );
    torus_object.transform.rotate = Vec3::new(60.0, 0.0, 0.0);
    // A square turned away from the camera: only its back face shows, lit from behind.
    let mut back = object(
        Primitive::Plane {
            size: 2.0,
            subdivisions: 6,
        }
        .mesh(),
        shiny(),
    );
    back.transform = Transform {
        scale: Vec3::splat(0.5),
        rotate: Vec3::new(-100.0, 0.0, 0.0),
        translate: Vec3::new(-0.75, -0.6, -1.0),
    };
    // Phong evaluates the equation per pixel, Gouraud per vertex, flat per triangle: each at
    // the renderer's SIMD level. Pixels interpolate through 1/w under a perspective camera
    // (or in screen space, the lecture's artifact), and with w = 1 under an orthographic one.
    let perspective = perspective_camera(Vec3::new(0.4, 0.3, 3.2), Vec3::ZERO, 50.0, 0.5, 20.0);
    let (ortho, perspective_correct, screen) = (
        None,
        Some(Interpolation::Perspective),
        Some(Interpolation::Screen),
    );
    use Encoding::{Linear, Srgb};
    use Shading::{Flat, Gouraud, Phong};
    let cases = [
        (Phong, SpecularModel::Phong, Viewer::Local, ortho, Linear),
        (Phong, SpecularModel::Blinn, Viewer::Infinite, ortho, Linear),
        (
            Phong,
            SpecularModel::Phong,
            Viewer::Local,
            perspective_correct,
            Linear,
        ),
        (
            Phong,
            SpecularModel::Phong,
            Viewer::Local,
            perspective_correct,
            Srgb,
        ),
        (Gouraud, SpecularModel::Phong, Viewer::Local, ortho, Linear),
        (
            Gouraud,
            SpecularModel::Blinn,
            Viewer::Local,
            perspective_correct,
            Linear,
        ),
        (Gouraud, SpecularModel::Phong, Viewer::Local, screen, Linear),
        (
            Gouraud,
            SpecularModel::Phong,
            Viewer::Local,
            perspective_correct,
            Srgb,
        ),
        (Flat, SpecularModel::Blinn, Viewer::Local, ortho, Linear),
    ];
    for (shading, specular, viewer, interpolation, encoding) in cases {
        let mut r = settings(199, 143, shading);
        r.encoding = encoding;
        r.specular = specular;
        r.viewer = viewer;
        r.two_sided = true;
        let camera = match interpolation {
            None => ortho_camera(2.4),
            Some(mode) => {
                r.interpolation = mode;
                perspective
            }
        };
        let s = scene(
            r,
            camera,
            vec![
                object(sphere.clone(), shiny()),
                torus_object.clone(),
                back.clone(),
            ],
            lights.clone(),
            Vec3::splat(0.2),
        );
        let linear = Outputs {
            linear: true,
            ..Outputs::default()
        };
        let scalar = Renderer::with_simd(2, SimdLevel::Scalar).unwrap();
        let reference = scalar.render(&s).unwrap();
        let reference_linear = scalar.render_with(&s, linear).unwrap().linear;
        assert!(reference.stats.pixels_shaded > 5000);
        for level in SimdLevel::levels_under_test() {
            let renderer = Renderer::with_simd(2, level).unwrap();
            let frame = renderer.render(&s).unwrap();
            let differing = frame
                .color
                .iter()
                .zip(&reference.color)
                .filter(|(a, b)| a != b)
                .count();
            assert_eq!(
                differing, 0,
                "bytes that differ at {level:?} with {shading:?}, {specular:?}, {viewer:?}, \
                 {interpolation:?}, {encoding:?}"
            );
            let frame_linear = renderer.render_with(&s, linear).unwrap().linear;
            assert!(
                frame_linear == reference_linear,
                "linear output of {level:?} with {shading:?}, {specular:?}, {viewer:?}, \
                 {interpolation:?}, {encoding:?}"
            );
        }
    }
}

#[test]
fn reused_frames_equal_fresh_ones() {
    use litpipe::{Frame, Renderer};
    let mesh = smooth_sphere(1.0, 16, 8);
    let light = Light {
        kind: LightKind::Directional {
            direction: Vec3::new(-1.0, -1.0, -1.0),
        },
        diffuse: Vec3::ONE,
        specular: Vec3::ONE,
    };
    let r = Renderer::new(2).unwrap();
    let mut frame = Frame::default();
    // Different sizes, modes and outputs one after another into the same frame.
    for (w, h, shading, outputs) in [
        (
            120,
            90,
            Shading::Phong,
            Outputs {
                depth: true,
                normal: true,
                ..Outputs::default()
            },
        ),
        (64, 200, Shading::Gouraud, Outputs::default()),
        (
            120,
            90,
            Shading::Flat,
            Outputs {
                terms: true,
                light: Some(0),
                linear: true,
                ..Outputs::default()
            },
        ),
        (
            120,
            90,
            Shading::Phong,
            Outputs {
                depth: true,
                normal: true,
                ..Outputs::default()
            },
        ),
    ] {
        let s = scene(
            settings(w, h, shading),
            ortho_camera(2.2),
            vec![object(mesh.clone(), shiny())],
            vec![light],
            Vec3::splat(0.2),
        );
        r.render_into(&s, outputs, &mut frame).unwrap();
        let fresh = Renderer::new(1).unwrap().render_with(&s, outputs).unwrap();
        assert_eq!(frame, fresh, "{w}x{h} {shading:?}");
    }
}

/// A ground plane that passes under the eye and on behind it, so that the near plane cuts
/// it in view and the triangles along the cut are clipped; and before it in the vertex stream an object of five
/// vertices behind the eye, which nothing draws, so that the plane's vertices start inside a
/// block of 16. Lit by a directional light from straight above with an infinite viewer, every
/// vertex of the plane has the same colour.
fn clipped_ground_scene(shading: Shading, with_hidden: bool, light_color: Vec3) -> Scene {
    let plane = Primitive::Plane {
        size: 40.0,
        subdivisions: 40,
    }
    .mesh();
    let mut ground = object(plane, shiny());
    ground.transform.translate = Vec3::new(0.0, -1.0, 0.0);
    let hidden_mesh = Mesh::new(
        vec![
            Vec3::new(0.0, 0.0, 9.0),
            Vec3::new(1.0, 0.0, 9.0),
            Vec3::new(0.0, 1.0, 9.0),
            Vec3::new(1.0, 1.0, 9.0),
            Vec3::new(0.5, 0.5, 9.5),
        ],
        vec![[0, 1, 2], [1, 3, 2], [2, 3, 4]],
    )
    .unwrap();
    let hidden = object(
        litpipe::normals::apply(hidden_mesh, litpipe::NormalMode::Average),
        shiny(),
    );
    let mut r = settings(160, 120, shading);
    r.viewer = Viewer::Infinite;
    // Looking down at 45 degrees from 1 above the ground, with the near plane 1.2 away: the
    // lower part of the view cuts the ground, so clipped triangles fill the bottom rows.
    let camera = perspective_camera(
        Vec3::new(0.0, 0.0, 3.0),
        Vec3::new(0.0, -1.0, 2.0),
        90.0,
        1.2,
        50.0,
    );
    let light = Light {
        kind: LightKind::Directional {
            direction: -Vec3::Y,
        },
        diffuse: light_color,
        specular: Vec3::splat(0.3),
    };
    let objects = if with_hidden {
        vec![hidden, ground]
    } else {
        vec![ground]
    };
    scene(r, camera, objects, vec![light], Vec3::splat(0.1))
}

#[test]
fn gouraud_lights_every_vertex_that_a_kept_triangle_uses() {
    use litpipe::{Renderer, SimdLevel};
    // Phong evaluates the same constant colour at every pixel; Gouraud must interpolate it
    // from vertices that were all lit this frame (a vertex left unlit would be black in a new
    // renderer, or an earlier frame's colour in a used one), through clipped triangles and
    // blocks of 16 vertices shared with another object.
    let light = Vec3::new(0.6, 0.5, 0.4);
    let phong = clipped_ground_scene(Shading::Phong, false, light);
    let expected = common::render(&phong, 1, Outputs::default()).pixel(80, 60);
    // Ambient alone would give about 2 in blue; the light's diffuse term gives far more.
    assert!(expected[2] > 20, "the ground is lit: {expected:?}");
    for level in SimdLevel::levels_under_test() {
        let fresh = Renderer::with_simd(2, level).unwrap();
        let used = Renderer::with_simd(2, level).unwrap();
        // An earlier frame in another light, laid out without the hidden object, so that
        // colours left from it would be wrong, and at other places.
        used.render(&clipped_ground_scene(
            Shading::Gouraud,
            false,
            Vec3::new(1.0, 0.0, 0.0),
        ))
        .unwrap();
        let gouraud = clipped_ground_scene(Shading::Gouraud, true, light);
        for (renderer, which) in [(&fresh, "new"), (&used, "used")] {
            let frame = renderer.render(&gouraud).unwrap();
            let mut covered = 0;
            for y in 0..frame.height {
                for x in 0..frame.width {
                    let px = frame.pixel(x, y);
                    if px == [0, 0, 0] {
                        continue; // Sky.
                    }
                    covered += 1;
                    for (c, e) in px.iter().zip(expected) {
                        assert!(
                            c.abs_diff(e) <= 1,
                            "{level:?}, {which} renderer, at ({x}, {y}): {px:?}, not {expected:?}"
                        );
                    }
                }
            }
            assert!(
                covered > 160 * 60,
                "{level:?}: the ground covers {covered} pixels"
            );
        }
        // The hidden object changes nothing.
        let alone = fresh
            .render(&clipped_ground_scene(Shading::Gouraud, false, light))
            .unwrap();
        assert!(
            alone.color == fresh.render(&gouraud).unwrap().color,
            "{level:?}"
        );
    }
}

#[test]
fn colour_only_images_are_identical_for_every_thread_count_and_encoding() {
    // The colour-only path (G-buffer passes for Phong and Gouraud, runs for flat) that
    // `images_are_identical_for_every_thread_count` does not take.
    let mesh = smooth_sphere(1.0, 48, 24);
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        for encoding in [Encoding::Linear, Encoding::Srgb] {
            let mut r = settings(301, 177, shading);
            r.encoding = encoding;
            let s = scene(
                r,
                ortho_camera(2.2),
                vec![object(mesh.clone(), shiny())],
                point_and_directional(),
                Vec3::splat(0.2),
            );
            let one = common::render(&s, 1, Outputs::default());
            assert!(one.stats.pixels_shaded > 10_000);
            for threads in [2, 5] {
                let other = common::render(&s, threads, Outputs::default());
                assert!(
                    one.color == other.color,
                    "{shading:?}, {encoding:?}, {threads} threads"
                );
            }
        }
    }
}

#[test]
fn asking_for_more_outputs_changes_no_colour() {
    // The colour-only path (runs, G-buffer passes) and the path that also writes other
    // outputs (a pixel at a time) must give the same bytes, here with perspective-correct
    // weights over many small triangles, where two ways of interpolating would part.
    let mesh = smooth_sphere(1.0, 70, 71);
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        let s = scene(
            settings(960, 540, shading),
            perspective_camera(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, 45.0, 0.1, 20.0),
            vec![object(mesh.clone(), shiny())],
            point_and_directional(),
            Vec3::splat(0.2),
        );
        let colour = common::render(&s, 2, Outputs::default());
        assert!(colour.stats.pixels_shaded > 5000);
        let geometry = Outputs {
            linear: true,
            depth: true,
            normal: true,
            ..Outputs::default()
        };
        // Term images take another path through the equation for the terms.
        let terms = Outputs {
            terms: true,
            light: Some(1),
            ..Outputs::default()
        };
        for more in [geometry, terms] {
            let with_more = common::render(&s, 2, more);
            let differing = colour
                .color
                .iter()
                .zip(&with_more.color)
                .filter(|(a, b)| a != b)
                .count();
            assert_eq!(differing, 0, "{shading:?} with {more:?}");
        }
    }
}

#[test]
fn phong_shades_a_sphere_alike_at_any_scale() {
    // The same view at several scales: a unit sphere 3 units in front of the eye, and ones
    // up to 1e15 times smaller or larger and nearer or farther. A light at infinity and a
    // local viewer are scale-free, so the images agree to rounding: the normal matrix must not
    // divide by a determinant that overflows (at 1e15 it is 1e45), and interpolation must not
    // lose the normal as 1 / w shrinks. (Beyond about 1e19, eye-space positions' |p|^2
    // overflows in the equation itself.)
    let view = |scale: f32| {
        let mut sphere = object(smooth_sphere(1.0, 24, 12), shiny());
        sphere.transform.scale = Vec3::splat(scale);
        sphere.transform.translate = Vec3::new(0.0, 0.0, -3.0 * scale);
        let s = scene(
            settings(96, 96, Shading::Phong),
            perspective_camera(
                Vec3::ZERO,
                Vec3::new(0.0, 0.0, -1.0),
                40.0,
                0.5 * scale,
                10.0 * scale,
            ),
            vec![sphere],
            vec![Light {
                kind: LightKind::Directional {
                    direction: Vec3::new(-0.3, -0.5, -1.0),
                },
                diffuse: Vec3::ONE,
                specular: Vec3::ONE,
            }],
            Vec3::splat(0.2),
        );
        linear_image(&s)
    };
    let near = view(1.0);
    let lit = near.iter().filter(|&&v| v > 0.05).count();
    assert!(lit > 3000, "{lit} lit channel values");
    for scale in [1e-15, 1e-6, 1e9, 1e15] {
        let worst = near
            .iter()
            .zip(&view(scale))
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f32, f32::max);
        assert!(worst < 1e-3, "at scale {scale}: largest difference {worst}");
    }
}
