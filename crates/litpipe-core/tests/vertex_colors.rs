//! Vertex colours: they multiply `Oa` and `Od` (not `Os`) in every shading mode. Flat uses the
//! mean of a triangle's three at its centroid, Gouraud lights each vertex with its own colour
//! and interpolates the results, Phong interpolates the colour per pixel; checked against the
//! equation written out here on one triangle, face-on under an orthographic camera so that a
//! pixel's weights are those of its centre in the plane. A mesh without colours renders as one
//! with colours of 1, alone and beside coloured ones, and colours change nothing across SIMD
//! levels and thread counts.

mod common;
use common::*;
use litpipe::glam::{DVec3, Vec3};
use litpipe::scene::*;
use litpipe::{Frame, Mesh, Outputs, Renderer, SimdLevel};

/// The material of the closed-form checks: every colour and coefficient different.
fn material() -> Material {
    Material {
        ambient_color: Vec3::new(0.5, 0.6, 0.7),
        diffuse_color: Vec3::new(0.9, 0.8, 0.7),
        specular_color: Vec3::new(0.8, 0.7, 0.9),
        emission: Vec3::new(0.01, 0.02, 0.03),
        ka: 0.3,
        kd: 0.7,
        ks: 0.5,
        shininess: 10.0,
    }
}

const AMBIENT: Vec3 = Vec3::new(0.2, 0.25, 0.3);
/// The point light, in world space: close above the triangle, so that `N . L` changes a lot
/// across it and Gouraud's interpolated products part from Phong's product of interpolations.
const LIGHT_AT: Vec3 = Vec3::new(0.2, 0.1, 0.6);
const LIGHT_ATTENUATION: [f32; 3] = [1.0, 0.5, 0.0];
const LIGHT_DIFFUSE: Vec3 = Vec3::new(1.0, 0.9, 0.8);
const LIGHT_SPECULAR: Vec3 = Vec3::new(0.7, 0.6, 0.7);
/// The orthographic camera's eye, looking down -Z.
const EYE_Z: f64 = 10.0;

/// The three vertex colours.
const COLORS: [Vec3; 3] = [
    Vec3::new(1.0, 0.2, 0.1),
    Vec3::new(0.1, 1.0, 0.3),
    Vec3::new(0.2, 0.3, 1.0),
];

/// 64 x 64 pixels over 2 x 2 world units: a pixel is 1/32, so every corner below lies on a
/// pixel corner, exact in the 16.8 fixed point.
const SIDE: u32 = 64;

/// The triangle's corners in the plane z = 0, counter-clockwise seen from the camera.
const CORNERS: [[f64; 2]; 3] = [[-0.75, -0.75], [0.75, -0.75], [-0.75, 0.75]];

/// The triangle with vertex normals `normal`, winding reversed if `back` (then it shows its
/// back face to the camera), with `colors` if given.
fn triangle(normal: Vec3, back: bool, colors: Option<[Vec3; 3]>) -> Mesh {
    let p = CORNERS.map(|[x, y]| Vec3::new(x as f32, y as f32, 0.0));
    let tri = if back { [0, 2, 1] } else { [0, 1, 2] };
    let mesh = Mesh::with_normals(p.to_vec(), vec![normal; 3], vec![tri]).unwrap();
    match colors {
        Some(c) => mesh.with_colors(c.to_vec()).unwrap(),
        None => mesh,
    }
}

fn light(position: Vec3) -> Light {
    Light {
        kind: LightKind::Point {
            position,
            attenuation: LIGHT_ATTENUATION,
        },
        diffuse: LIGHT_DIFFUSE,
        specular: LIGHT_SPECULAR,
    }
}

fn one_triangle_scene(mesh: Mesh, shading: Shading, two_sided: bool) -> Scene {
    let mut r = settings(SIDE, SIDE, shading);
    r.two_sided = two_sided;
    scene(
        r,
        ortho_camera(2.0),
        vec![object(mesh, material())],
        vec![light(LIGHT_AT)],
        AMBIENT,
    )
}

fn d(v: Vec3) -> DVec3 {
    v.as_dvec3()
}

/// The equation, written out: eye-space point `p` (the eye at the origin), unit normal `n`,
/// surface colour `c`, local viewer, Phong's `R . V`, attenuated specular (the defaults).
fn closed_form(p: DVec3, n: DVec3, c: DVec3) -> DVec3 {
    closed_form_lit(p, n, c, LIGHT_AT)
}

/// [`closed_form`] with the light at `light_at` (world space).
fn closed_form_lit(p: DVec3, n: DVec3, c: DVec3, light_at: Vec3) -> DVec3 {
    let m = material();
    let light = d(light_at) - DVec3::new(0.0, 0.0, EYE_Z);
    let to_light = light - p;
    let dist = to_light.length();
    let l = to_light / dist;
    let [a, b, q] = LIGHT_ATTENUATION.map(f64::from);
    let f_att = 1.0 / (a + b * dist + q * dist * dist);
    let v = (-p).normalize();
    let n_dot_l = n.dot(l).max(0.0);
    let r = 2.0 * n.dot(l) * n - l;
    let r_dot_v = if n_dot_l > 0.0 {
        r.dot(v).max(0.0)
    } else {
        0.0
    };
    d(m.emission)
        + m.ka as f64 * d(m.ambient_color) * c * d(AMBIENT)
        + f_att
            * (m.kd as f64 * d(m.diffuse_color) * c * d(LIGHT_DIFFUSE) * n_dot_l
                + m.ks as f64
                    * d(m.specular_color)
                    * d(LIGHT_SPECULAR)
                    * r_dot_v.powf(m.shininess as f64))
}

/// Pixel `(x, y)`'s centre in the plane and its weights of the three corners.
fn centre_and_weights(x: u32, y: u32) -> (DVec3, [f64; 3]) {
    let wx = -1.0 + (x as f64 + 0.5) / 32.0;
    let wy = 1.0 - (y as f64 + 0.5) / 32.0;
    let [a, b, c] = CORNERS;
    let wb = (wx - a[0]) / (b[0] - a[0]);
    let wc = (wy - a[1]) / (c[1] - a[1]);
    (DVec3::new(wx, wy, -EYE_Z), [1.0 - wb - wc, wb, wc])
}

/// The corners in eye space.
fn eye_corners() -> [DVec3; 3] {
    CORNERS.map(|[x, y]| DVec3::new(x, y, -EYE_Z))
}

fn blend(w: [f64; 3], v: [DVec3; 3]) -> DVec3 {
    w[0] * v[0] + w[1] * v[1] + w[2] * v[2]
}

/// What each mode should show at pixel `(x, y)` of the triangle (front face, normals +Z).
fn expected(shading: Shading, x: u32, y: u32) -> DVec3 {
    let (p, w) = centre_and_weights(x, y);
    let colors = COLORS.map(d);
    let n = DVec3::Z;
    match shading {
        // The equation once, at the centroid with the face normal and the mean colour.
        Shading::Flat => {
            let e = eye_corners();
            let centroid = (e[0] + e[1] + e[2]) / 3.0;
            let mean = (colors[0] + colors[1] + colors[2]) / 3.0;
            closed_form(centroid, n, mean)
        }
        // Each vertex lit with its own colour; the results interpolated.
        Shading::Gouraud => {
            let e = eye_corners();
            let lit = [0, 1, 2].map(|i| closed_form(e[i], n, colors[i]));
            blend(w, lit)
        }
        // The colour (and position) interpolated, then the equation at the pixel.
        Shading::Phong => closed_form(p, n, blend(w, colors)),
    }
}

/// Pixels inside the triangle, away from its edges, spread over it.
const PIXELS: [(u32, u32); 5] = [(20, 40), (12, 52), (40, 52), (14, 24), (24, 30)];

fn linear(scene: &Scene) -> Frame {
    let outputs = Outputs {
        linear: true,
        ..Outputs::default()
    };
    Renderer::new(2)
        .unwrap()
        .render_with(scene, outputs)
        .unwrap()
}

fn assert_close(got: Vec3, want: DVec3, what: &str) {
    let err = (d(got) - want).abs().max_element();
    assert!(err < 2e-5, "{what}: got {got}, want {want} (off by {err})");
}

#[test]
fn each_mode_shades_vertex_colours_as_the_equation_says() {
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        let s = one_triangle_scene(triangle(Vec3::Z, false, Some(COLORS)), shading, false);
        let f = linear(&s);
        for (x, y) in PIXELS {
            let (_, w) = centre_and_weights(x, y);
            assert!(w.iter().all(|&w| w > 0.05), "({x}, {y}) is inside: {w:?}");
            let got = f.linear_pixel(x, y).unwrap();
            let what = format!("{shading:?} ({x}, {y})");
            assert_close(got, expected(shading, x, y), &what);
        }
        // The colour-only paths (many pixels at a time but at the scalar level) give the
        // bytes of these values.
        for level in levels() {
            let colour = render_at(&s, level, 2, Outputs::default());
            assert!(colour.color == f.color, "{shading:?} at {level:?}");
        }
    }
}

#[test]
fn the_closed_forms_tell_the_modes_apart() {
    // The check above would pass for a mode that used another mode's rule only if their
    // values agreed: they do not, by far more than its tolerance, at every pixel it checks.
    for (x, y) in PIXELS {
        let [flat, gouraud, phong] =
            [Shading::Flat, Shading::Gouraud, Shading::Phong].map(|s| expected(s, x, y));
        for (a, b) in [(flat, gouraud), (gouraud, phong), (flat, phong)] {
            assert!((a - b).abs().max_element() > 2e-3, "({x}, {y}): {a} vs {b}");
        }
        // And the colour matters: without it (C = 1) every mode gives another value.
        let (p, _) = centre_and_weights(x, y);
        let white = closed_form(p, DVec3::Z, DVec3::ONE);
        assert!((white - phong).abs().max_element() > 0.05);
    }
}

#[test]
fn a_back_face_lit_two_sided_takes_its_vertex_colours_too() {
    // The triangle wound the other way with normals away from the camera: two-sided
    // lighting shows its back face lit with the normals reversed, so exactly as the front.
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        let f = linear(&one_triangle_scene(
            triangle(-Vec3::Z, true, Some(COLORS)),
            shading,
            true,
        ));
        for (x, y) in PIXELS {
            let got = f.linear_pixel(x, y).unwrap();
            let what = format!("back face, {shading:?} ({x}, {y})");
            assert_close(got, expected(shading, x, y), &what);
        }
    }
}

#[test]
fn the_specular_term_is_not_coloured() {
    // Term images of the Phong triangle: ambient and diffuse carry the colour, specular is
    // the colourless term, and the terms add up to the unclamped image.
    let s = one_triangle_scene(
        triangle(Vec3::Z, false, Some(COLORS)),
        Shading::Phong,
        false,
    );
    let outputs = Outputs {
        linear: true,
        terms: true,
        ..Outputs::default()
    };
    let f = Renderer::new(2).unwrap().render_with(&s, outputs).unwrap();
    let t = f.terms.as_ref().unwrap();
    let m = material();
    for (x, y) in PIXELS {
        let (p, w) = centre_and_weights(x, y);
        let c = blend(w, COLORS.map(d));
        let at = |img: &[f32]| {
            let i = 3 * (y * SIDE + x) as usize;
            Vec3::new(img[i], img[i + 1], img[i + 2])
        };
        let ambient = m.ka as f64 * d(m.ambient_color) * c * d(AMBIENT);
        let what = |term: &str| format!("{term} at ({x}, {y})");
        assert_close(at(&t.ambient), ambient, &what("ambient"));
        // The specular term of the uncoloured equation: the same with C = 1, minus its
        // ambient and diffuse parts, is what an uncoloured surface's term images show.
        let colourless = closed_form(p, DVec3::Z, DVec3::ZERO) - d(m.emission);
        assert_close(at(&t.specular), colourless, &what("specular"));
        let sum = at(&t.emission) + at(&t.ambient) + at(&t.diffuse) + at(&t.specular);
        assert_close(sum, d(f.linear_pixel(x, y).unwrap()), &what("sum"));
        assert_close(at(&t.emission), d(m.emission), &what("emission"));
    }
}

#[test]
fn clipped_vertices_carry_the_colours() {
    // The third corner lifted behind the eye: the near plane clips the triangle, and the
    // clipped corners' colours (Phong), lit colours (Gouraud) and the original corners' mean
    // (flat) must still be those of the whole triangle. Orthographic, so a pixel's weights
    // are still those of its centre's x and y. The triangle faces mostly -Y: the light is
    // below it, lighting every corner.
    let lift = 12.0;
    let light_at = Vec3::new(0.0, -2.0, 3.0);
    let p = [
        Vec3::new(-0.75, -0.75, 0.0),
        Vec3::new(0.75, -0.75, 0.0),
        Vec3::new(-0.75, 0.75, lift),
    ];
    let face = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
    let mesh = Mesh::with_normals(p.to_vec(), vec![face; 3], vec![[0, 1, 2]])
        .unwrap()
        .with_colors(COLORS.to_vec())
        .unwrap();
    let eye = p.map(|p| d(p) - DVec3::new(0.0, 0.0, EYE_Z));
    let (n, colors) = (d(face), COLORS.map(d));
    let m = material();
    let lit = |p, c: DVec3| {
        // Lit indeed: a white surface there is above its ambient and emission by far more
        // than the tolerance of the checks.
        let white = closed_form_lit(p, n, DVec3::ONE, light_at);
        let unlit = d(m.emission) + m.ka as f64 * d(m.ambient_color) * d(AMBIENT);
        assert!(
            (white - unlit).min_element() > 0.01,
            "{white} against {unlit}"
        );
        closed_form_lit(p, n, c, light_at)
    };
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        let mut s = one_triangle_scene(mesh.clone(), shading, false);
        s.lights = vec![light(light_at)];
        let f = linear(&s);
        // Rows whose weight of the lifted corner keeps them in front of the near plane
        // (eye z < -1: that corner's weight below 9 / 12).
        for (x, y) in [(20, 40), (12, 52), (40, 52), (16, 36)] {
            let (_, w) = centre_and_weights(x, y);
            assert!(w[2] < 0.7, "({x}, {y}) is in front of the near plane");
            let want = match shading {
                Shading::Flat => {
                    let centroid = (eye[0] + eye[1] + eye[2]) / 3.0;
                    lit(centroid, (colors[0] + colors[1] + colors[2]) / 3.0)
                }
                Shading::Gouraud => blend(w, [0, 1, 2].map(|i| lit(eye[i], colors[i]))),
                Shading::Phong => lit(blend(w, eye), blend(w, colors)),
            };
            let got = f.linear_pixel(x, y).unwrap();
            assert_close(got, want, &format!("clipped, {shading:?} ({x}, {y})"));
        }
        // Clipped indeed: a pixel of the triangle near the lifted corner (its weight 0.95,
        // behind the near plane) is empty.
        let (_, w) = centre_and_weights(9, 10);
        assert!(w.iter().all(|&w| w > 0.0) && w[2] > 0.9, "{w:?}");
        assert_eq!(f.pixel(9, 10), [0, 0, 0], "{shading:?}");
    }
}

/// Which vertex colours a mesh of [`two_objects`] has.
#[derive(Clone, Copy)]
enum Colors {
    None,
    /// All 1.
    Ones,
    /// Changing over the mesh with the direction from its centre.
    Varying,
}

/// A dense sphere (triangles below a pixel) and a coarse torus under a perspective camera,
/// with vertex colours `sphere` and `torus`.
fn two_objects(shading: Shading, sphere: Colors, torus: Colors) -> Scene {
    let tint = |mesh: Mesh, colors: Colors| {
        let c = |p: &Vec3| match colors {
            Colors::None => None,
            Colors::Ones => Some(Vec3::ONE),
            Colors::Varying => Some((p.normalize_or_zero() + 1.2) / 2.2),
        };
        let c: Option<Vec<Vec3>> = mesh.positions().iter().map(c).collect();
        mesh.with_colors(c.unwrap_or_default()).unwrap()
    };
    let mut dense = object(tint(smooth_sphere(0.8, 300, 150), sphere), shiny());
    dense.transform.translate = Vec3::new(-0.5, 0.0, 0.0);
    let torus_mesh = litpipe::normals::apply(
        litpipe::primitives::Primitive::Torus {
            radius: 0.5,
            tube_radius: 0.2,
            segments: 24,
            tube_segments: 12,
        }
        .mesh(),
        litpipe::NormalMode::Angle,
    );
    let mut coarse = object(
        tint(torus_mesh, torus),
        Material {
            shininess: 7.5,
            ..Material::from_color(Vec3::new(0.2, 0.8, 0.3))
        },
    );
    coarse.transform.translate = Vec3::new(0.9, 0.1, 0.3);
    coarse.transform.rotate = Vec3::new(60.0, 0.0, 0.0);
    let mut r = settings(240, 160, shading);
    r.two_sided = true;
    scene(
        r,
        perspective_camera(Vec3::new(0.0, 0.2, 3.0), Vec3::ZERO, 50.0, 0.5, 20.0),
        vec![dense, coarse],
        point_and_directional(),
        Vec3::splat(0.2),
    )
}

const MODES: [Shading; 3] = [Shading::Flat, Shading::Gouraud, Shading::Phong];

fn levels() -> impl Iterator<Item = SimdLevel> {
    SimdLevel::ALL.into_iter().filter(|l| l.is_supported())
}

fn render_at(s: &Scene, level: SimdLevel, threads: usize, outputs: Outputs) -> Frame {
    Renderer::with_simd(threads, level)
        .unwrap()
        .render_with(s, outputs)
        .unwrap()
}

#[test]
fn colours_of_one_render_as_no_colours_in_every_mode_and_level() {
    let all = Outputs {
        linear: true,
        terms: true,
        ..Outputs::default()
    };
    for shading in MODES {
        let plain = two_objects(shading, Colors::None, Colors::None);
        let ones = two_objects(shading, Colors::Ones, Colors::Ones);
        for level in levels() {
            for outputs in [Outputs::default(), all] {
                let a = render_at(&plain, level, 2, outputs);
                assert!(a.stats.pixels_shaded > 5000);
                let b = render_at(&ones, level, 2, outputs);
                assert!(a == b, "{shading:?} at {level:?} with {outputs:?}");
            }
        }
    }
}

#[test]
fn an_object_without_colours_beside_a_coloured_one_renders_as_in_a_frame_without() {
    // The frame carries colours (1 for the torus); the torus's pixels must be those of the
    // frame in which neither object has colours, and the sphere's must change.
    for shading in MODES {
        let plain = two_objects(shading, Colors::None, Colors::None);
        let mixed = two_objects(shading, Colors::Varying, Colors::None);
        let mut torus_only = plain.clone();
        torus_only.objects.remove(0);
        for level in levels() {
            let a = render_at(&plain, level, 2, Outputs::default());
            let b = render_at(&mixed, level, 2, Outputs::default());
            let torus = render_at(&torus_only, level, 2, Outputs::default());
            let (mut same, mut changed) = (0, 0);
            for ((a, b), t) in (a.color.chunks(3).zip(b.color.chunks(3))).zip(torus.color.chunks(3))
            {
                if t != [0, 0, 0] && a == t {
                    // A pixel the torus wins in the full frame.
                    assert_eq!(a, b, "{shading:?} at {level:?}: a torus pixel changed");
                    same += 1;
                } else if a != b {
                    changed += 1;
                }
            }
            assert!(
                same > 1000 && changed > 5000,
                "{shading:?} at {level:?}: {same}, {changed}"
            );
        }
    }
}

#[test]
fn coloured_images_are_identical_on_every_simd_level_and_thread_count() {
    // The scalar level is the reference, a pixel at a time; the others shade Gouraud and
    // Phong many pixels at a time (Phong with the colours in its G-buffer), over both
    // interpolations and encodings, with one coloured and one uncoloured object.
    let cases = [
        (Interpolation::Perspective, Encoding::Linear),
        (Interpolation::Screen, Encoding::Linear),
        (Interpolation::Perspective, Encoding::Srgb),
    ];
    for shading in MODES {
        for (interpolation, encoding) in cases {
            let mut s = two_objects(shading, Colors::Varying, Colors::None);
            s.render.interpolation = interpolation;
            s.render.encoding = encoding;
            let reference = render_at(&s, SimdLevel::Scalar, 1, Outputs::default());
            assert!(reference.stats.pixels_shaded > 5000);
            for level in levels() {
                for threads in [1, 2, 3] {
                    let frame = render_at(&s, level, threads, Outputs::default());
                    let differing = (frame.color.iter().zip(&reference.color))
                        .filter(|(a, b)| a != b)
                        .count();
                    assert_eq!(
                        differing, 0,
                        "{shading:?}, {interpolation:?}, {encoding:?} at {level:?}, {threads} threads"
                    );
                }
            }
            // Asking for term images (a pixel at a time) changes no colour either.
            let terms = Outputs {
                terms: true,
                linear: true,
                ..Outputs::default()
            };
            let with_terms = render_at(&s, SimdLevel::detect(), 2, terms);
            assert!(
                with_terms.color == reference.color,
                "{shading:?} with terms"
            );
        }
    }
}

#[test]
fn coloured_term_images_add_up_to_the_unclamped_image() {
    for shading in MODES {
        let s = two_objects(shading, Colors::Varying, Colors::Varying);
        let outputs = Outputs {
            linear: true,
            terms: true,
            ..Outputs::default()
        };
        let f = render(&s, 2, outputs);
        let (t, linear) = (f.terms.as_ref().unwrap(), f.linear.as_ref().unwrap());
        let mut lit = 0;
        for (i, &value) in linear.iter().enumerate() {
            let sum = t.emission[i] + t.ambient[i] + t.diffuse[i] + t.specular[i];
            if sum != 0.0 {
                lit += 1;
                assert!(
                    (sum - value).abs() < 1e-5,
                    "{shading:?} {i}: {sum} vs {value}"
                );
            }
        }
        assert!(lit > 10_000, "{shading:?}: {lit}");
    }
}
