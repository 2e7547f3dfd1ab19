//! Images with closed-form answers: the rendered pixels against the analytic surfaces.

mod common;
use common::*;
use litpipe::glam::Vec3;
use litpipe::primitives::Primitive;
use litpipe::scene::*;
use litpipe::{Mesh, Outputs};

fn byte(i: f32) -> i32 {
    (i.clamp(0.0, 1.0) * 255.0).round() as i32
}

#[test]
fn phong_shaded_sphere_matches_the_analytic_sphere_per_pixel() {
    let mesh = Primitive::Sphere {
        radius: 1.0,
        segments: 256,
        rings: 128,
    }
    .mesh();
    let material = Material {
        ambient_color: Vec3::new(1.0, 0.9, 0.8),
        diffuse_color: Vec3::new(0.9, 0.6, 0.3),
        specular_color: Vec3::ONE,
        emission: Vec3::ZERO,
        ka: 0.1,
        kd: 0.7,
        ks: 0.4,
        shininess: 20.0,
    };
    let l = Vec3::new(1.0, 1.0, 1.0).normalize();
    let light = Light {
        kind: LightKind::Directional { direction: -l },
        diffuse: Vec3::ONE,
        specular: Vec3::ONE,
    };
    let ambient = Vec3::splat(0.3);
    let mut render = settings(256, 256, Shading::Phong);
    render.cull = Cull::Back;
    render.viewer = Viewer::Infinite;
    let s = scene(
        render,
        ortho_camera(2.2),
        vec![object(mesh, material)],
        vec![light],
        ambient,
    );
    let frame = common::render(&s, 2, Outputs::default());

    let mut checked = 0;
    let mut worst = 0;
    for py in 0..256u32 {
        for px in 0..256u32 {
            let x = (px as f32 + 0.5 - 128.0) * 2.2 / 256.0;
            let y = -(py as f32 + 0.5 - 128.0) * 2.2 / 256.0;
            let r2 = x * x + y * y;
            if r2 > 0.95 * 0.95 {
                continue; // Near the silhouette the polygon and the sphere differ.
            }
            let n = Vec3::new(x, y, (1.0 - r2).sqrt());
            let n_dot_l = n.dot(l).max(0.0);
            let r = 2.0 * n.dot(l) * n - l;
            let spec = if n.dot(l) > 0.0 {
                r.dot(Vec3::Z).max(0.0).powf(20.0)
            } else {
                0.0
            };
            let expected = 0.1 * material.ambient_color * ambient
                + 0.7 * n_dot_l * material.diffuse_color
                + 0.4 * spec * Vec3::ONE;
            let got = frame.pixel(px, py);
            for c in 0..3 {
                let d = (got[c] as i32 - byte(expected[c])).abs();
                worst = worst.max(d);
            }
            checked += 1;
        }
    }
    assert!(checked > 30_000, "checked {checked} pixels");
    assert!(worst <= 1, "worst difference {worst}/255");
}

#[test]
fn plane_under_a_point_light_matches_f_att_and_n_dot_l() {
    // The plane z = 0 facing +Z, seen from the +Z axis by an orthographic camera.
    let mesh = Mesh::new(
        vec![
            Vec3::new(-10.0, -10.0, 0.0),
            Vec3::new(10.0, -10.0, 0.0),
            Vec3::new(10.0, 10.0, 0.0),
            Vec3::new(-10.0, 10.0, 0.0),
        ],
        vec![[0, 1, 2], [0, 2, 3]],
    )
    .unwrap();
    let mesh = litpipe::normals::apply(mesh, litpipe::NormalMode::Average);
    let material = Material {
        ka: 0.0,
        kd: 0.9,
        ks: 0.0,
        ..Material::from_color(Vec3::ONE)
    };
    let light_pos = Vec3::new(0.3, -0.2, 1.5);
    let abc = [0.5, 0.3, 0.2];
    let light = Light {
        kind: LightKind::Point {
            position: light_pos,
            attenuation: abc,
        },
        diffuse: Vec3::new(1.0, 0.8, 0.6),
        specular: Vec3::ZERO,
    };
    for shading in [Shading::Phong, Shading::Gouraud] {
        let s = scene(
            settings(200, 160, shading),
            ortho_camera(4.0),
            vec![object(mesh.clone(), material)],
            vec![light],
            Vec3::ZERO,
        );
        let frame = common::render(
            &s,
            2,
            Outputs {
                linear: true,
                ..Outputs::default()
            },
        );
        for (px, py) in [(100u32, 80u32), (10, 10), (150, 30), (60, 140), (199, 159)] {
            let x = (px as f32 + 0.5 - 100.0) * 4.0 / 160.0;
            let y = -(py as f32 + 0.5 - 80.0) * 4.0 / 160.0;
            let p = Vec3::new(x, y, 0.0);
            let d = light_pos.distance(p);
            let f_att = 1.0 / (abc[0] + abc[1] * d + abc[2] * d * d);
            let n_dot_l = (light_pos - p).normalize().z;
            let expected = 0.9 * f_att * n_dot_l * Vec3::new(1.0, 0.8, 0.6);
            let got = frame.linear_pixel(px, py).unwrap();
            match shading {
                // Phong evaluates the equation at the pixel: exact up to rounding.
                Shading::Phong => assert!(
                    (got - expected).abs().max_element() < 1e-4,
                    "({px}, {py}): {got} vs {expected}"
                ),
                // Gouraud interpolates the four corner values: not the same function, and the
                // difference is what slide 27 is about. Only the centre-independent sanity.
                _ => assert!(got.min_element() >= 0.0),
            }
        }
    }
}

/// A plane receding from the camera: for every pixel, the interpolated eye-space position
/// against the ray-plane intersection.
fn tilted_plane_errors(interpolation: Interpolation) -> (f32, usize) {
    // Two large triangles on the plane y = -1, from z = -1.5 to z = -40.
    let mesh = Mesh::new(
        vec![
            Vec3::new(-6.0, -1.0, -1.5),
            Vec3::new(6.0, -1.0, -1.5),
            Vec3::new(6.0, -1.0, -40.0),
            Vec3::new(-6.0, -1.0, -40.0),
        ],
        vec![[0, 1, 2], [0, 2, 3]],
    )
    .unwrap();
    let camera = perspective_camera(Vec3::ZERO, Vec3::new(0.0, 0.0, -1.0), 60.0, 0.5, 100.0);
    let (w, h) = (160u32, 120u32);
    let mut render = settings(w, h, Shading::Phong);
    render.interpolation = interpolation;
    let s = scene(
        render,
        camera,
        vec![object(
            litpipe::normals::apply(mesh, litpipe::NormalMode::Average),
            Material::default(),
        )],
        vec![],
        Vec3::splat(0.2),
    );
    let frame = common::render(
        &s,
        2,
        Outputs {
            position: true,
            ..Outputs::default()
        },
    );
    let pos = frame.position.unwrap();
    let tan = (30f32).to_radians().tan();
    let aspect = w as f32 / h as f32;
    let mut worst = 0.0f32;
    let mut n = 0;
    for py in 0..h {
        for px in 0..w {
            let i = 3 * (py * w + px) as usize;
            let p = Vec3::new(pos[i], pos[i + 1], pos[i + 2]);
            if p == Vec3::ZERO {
                continue;
            }
            // The ray through the pixel centre, and where it meets y = -1.
            let ndc_x = 2.0 * (px as f32 + 0.5) / w as f32 - 1.0;
            let ndc_y = 1.0 - 2.0 * (py as f32 + 0.5) / h as f32;
            let dir = Vec3::new(ndc_x * tan * aspect, ndc_y * tan, -1.0);
            let t = -1.0 / dir.y;
            let analytic = t * dir;
            worst = worst.max((p - analytic).length() / analytic.length());
            n += 1;
        }
    }
    (worst, n)
}

#[test]
fn perspective_interpolation_gives_the_analytic_surface_point() {
    let (worst, n) = tilted_plane_errors(Interpolation::Perspective);
    assert!(n > 3000, "{n} pixels on the plane");
    assert!(worst < 1e-3, "relative error {worst}");
}

#[test]
fn screen_space_interpolation_measurably_does_not() {
    let (worst, n) = tilted_plane_errors(Interpolation::Screen);
    assert!(n > 3000);
    assert!(
        worst > 0.2,
        "screen-space interpolation should be far off on a receding plane: {worst}"
    );
}

/// Gouraud on one large triangle in the plane z = 0 under a point light: every pixel is the
/// three corners' lit colours (the equation at each corner, computed here) weighted by the
/// barycentric coordinates of the surface point the pixel shows, computed here from the pixel
/// centre's ray: the orthographic ray's foot, or where the perspective ray meets the plane
/// (perspective-correct interpolation gives the surface point's weights, slide 36).
fn gouraud_against_barycentric_weights(camera: Camera, ray: impl Fn(f32, f32) -> Vec3) {
    let corners = [
        Vec3::new(-10.0, -10.0, 0.0),
        Vec3::new(10.0, -10.0, 0.0),
        Vec3::new(0.0, 10.0, 0.0),
    ];
    let mesh = Mesh::new(corners.to_vec(), vec![[0, 1, 2]]).unwrap();
    let mesh = litpipe::normals::apply(mesh, litpipe::NormalMode::Average);
    let material = Material {
        ka: 0.0,
        kd: 0.9,
        ks: 0.0,
        ..Material::from_color(Vec3::ONE)
    };
    let (light_pos, abc, id) = (
        Vec3::new(2.0, -1.0, 3.0),
        [1.0, 0.05, 0.0],
        Vec3::new(1.0, 0.8, 0.6),
    );
    let light = Light {
        kind: LightKind::Point {
            position: light_pos,
            attenuation: abc,
        },
        diffuse: id,
        specular: Vec3::ZERO,
    };
    // The equation at a point of the plane (normal +z): kd Od Id f_att (N . L).
    let lit = |p: Vec3| {
        let d = light_pos.distance(p);
        let f_att = 1.0 / (abc[0] + abc[1] * d + abc[2] * d * d);
        0.9 * f_att * (light_pos - p).normalize().z * id
    };
    let at_corners = corners.map(lit);
    let (w, h) = (160u32, 120u32);
    let render = |shading| {
        let s = scene(
            settings(w, h, shading),
            camera,
            vec![object(mesh.clone(), material)],
            vec![light],
            Vec3::ZERO,
        );
        let outputs = Outputs {
            linear: true,
            ..Outputs::default()
        };
        common::render(&s, 2, outputs)
    };
    let (gouraud, phong) = (render(Shading::Gouraud), render(Shading::Phong));
    let area = |a: Vec3, b: Vec3, c: Vec3| (b - a).cross(c - a).z;
    let whole = area(corners[0], corners[1], corners[2]);
    let (mut checked, mut unlike_phong) = (0, 0);
    for py in (0..h).step_by(7) {
        for px in (0..w).step_by(5) {
            let p = ray(px as f32 + 0.5, py as f32 + 0.5);
            let weights = [
                area(p, corners[1], corners[2]) / whole,
                area(corners[0], p, corners[2]) / whole,
                area(corners[0], corners[1], p) / whole,
            ];
            if weights.iter().any(|&l| l < 0.01) {
                continue; // outside, or too near an edge to say which side a pixel is on
            }
            let expected: Vec3 = (0..3).map(|k| weights[k] * at_corners[k]).sum();
            let got = gouraud.linear_pixel(px, py).unwrap();
            assert!(
                (got - expected).abs().max_element() < 2e-5,
                "({px}, {py}): {got} against {expected} (weights {weights:?})"
            );
            checked += 1;
            // The interpolated colour is not the equation at the pixel (slide 27).
            let at_pixel = phong.linear_pixel(px, py).unwrap();
            unlike_phong += usize::from((at_pixel - got).abs().max_element() > 1e-3);
        }
    }
    assert!(checked > 300, "{checked} pixels checked");
    assert!(
        unlike_phong > checked / 2,
        "{unlike_phong} of {checked} differ from Phong"
    );
}

#[test]
fn gouraud_interpolates_the_corners_colours_orthographic() {
    // ortho_camera(4.0) at 160 x 120: 30 pixels per unit, the origin at the image's centre.
    gouraud_against_barycentric_weights(ortho_camera(4.0), |x, y| {
        Vec3::new((x - 80.0) / 30.0, -(y - 60.0) / 30.0, 0.0)
    });
}

#[test]
fn gouraud_interpolates_the_corners_colours_in_perspective() {
    let eye = Vec3::new(0.0, 0.0, 5.0);
    let camera = perspective_camera(eye, Vec3::ZERO, 60.0, 0.5, 100.0);
    let (tan, aspect) = ((30f32).to_radians().tan(), 160.0 / 120.0);
    gouraud_against_barycentric_weights(camera, |x, y| {
        let dir = Vec3::new(
            (2.0 * x / 160.0 - 1.0) * tan * aspect,
            (1.0 - 2.0 * y / 120.0) * tan,
            -1.0,
        );
        eye + eye.z * dir
    });
}
