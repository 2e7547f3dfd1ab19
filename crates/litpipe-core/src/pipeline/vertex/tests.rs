use super::*;

#[test]
fn the_normal_matrix_turns_normals_as_the_inverse_transpose_does() {
    let mut rng = crate::test_rng::Rng(11);
    let mut random = move || rng.range(-1.0, 1.0);
    for case in 0..300 {
        let m = Mat3::from_cols_array(&std::array::from_fn(|_| random()));
        if m.determinant().abs() < 0.05 {
            continue;
        }
        // Every scale, mirrored ones included: the same directions as the inverse
        // transpose, which is still finite at these.
        let scale = [1e-9f32, 1e-3, 1.0, 1e3, 1e9][case % 5];
        let sign = if case % 2 == 0 { 1.0 } else { -1.0 };
        let m = m * (sign * scale);
        let (ours, exact) = (normal_matrix(m), m.inverse().transpose());
        let largest = ours
            .abs()
            .to_cols_array()
            .into_iter()
            .fold(0.0f32, f32::max);
        assert!((largest - 1.0).abs() < 1e-6, "largest entry {largest}");
        for _ in 0..4 {
            let n = Vec3::new(random(), random(), random());
            let (a, b) = ((ours * n).normalize(), (exact * n).normalize());
            assert!(a.dot(b) > 1.0 - 1e-5, "{a} against {b} for {m}");
        }
    }
    // Scales whose determinant overflows or underflows f32 still give normals.
    for scale in [1e-15f32, 1e15] {
        let m = Mat3::from_diagonal(Vec3::new(1.0, 2.0, -3.0)) * scale;
        let n = (normal_matrix(m) * Vec3::new(1.0, 1.0, 1.0)).normalize();
        let want = Vec3::new(1.0, 0.5, -1.0 / 3.0).normalize();
        assert!(n.dot(want) > 1.0 - 1e-6, "{n} at scale {scale}");
    }
    assert_eq!(normal_matrix(Mat3::ZERO), Mat3::ZERO);
}

/// Every output of [`transform_positions`] at `level`, as bits, from buffers filled with
/// other values first (so that an entry left unwritten shows).
#[allow(clippy::type_complexity)]
fn transformed(
    level: SimdLevel,
    info: &ObjectInfo,
    eye_from_model: &Mat4,
    viewport: &Viewport,
    positions: &[Vec3],
) -> (Vec<u8>, Vec<([i32; 2], u32, u32)>, Vec<[u32; 3]>) {
    let n = positions.len();
    let unwritten = super::super::viewport::ScreenVertex {
        xy: [7, 7],
        z: 7.0,
        inv_w: 7.0,
    };
    let (mut code, mut screen, mut eye) = (vec![0xff; n], vec![unwritten; n], vec![Vec3::NAN; n]);
    let t = PositionTransforms {
        info,
        eye_from_model,
        viewport,
    };
    let out = PositionOutputs {
        code: &mut code,
        screen: &mut screen,
        eye: &mut eye,
    };
    transform_positions(level, &t, positions, out);
    let screen = screen
        .iter()
        .map(|s| (s.xy, s.z.to_bits(), s.inv_w.to_bits()))
        .collect();
    let eye = eye.iter().map(|p| p.to_array().map(f32::to_bits)).collect();
    (code, screen, eye)
}

#[test]
fn positions_on_the_planes_and_at_infinite_or_zero_w_are_the_same_bits_at_every_level() {
    // A made-up clip matrix with w = 1e38 x and x = y = z = 0: every distance to a plane
    // is w (or 0, exactly on every plane, where x = 0), so the outcode is 0 for x >= 0,
    // yet the projection fails where w overflows to infinity (1 / w = 0) or is 0 (1 / w
    // infinite). Those lanes must come out as the default screen vertex, as `project`'s
    // `None` gives.
    let clip = Mat4::from_cols(
        Vec4::new(0.0, 0.0, 0.0, 1e38),
        Vec4::ZERO,
        Vec4::ZERO,
        Vec4::ZERO,
    );
    let info = ObjectInfo {
        material: 0,
        colored: false,
        mirrored: false,
        vertex_base: 0,
        triangle_base: 0,
        clip_from_model: clip,
        eye: Vec4::W,
        normal_from_model: Mat3::IDENTITY,
    };
    let xs = [4.0, 0.0, 1.0, -1.0, 0.5, 8.0, -0.0, 1e-30];
    let positions: Vec<Vec3> = (0..16)
        .map(|k| Vec3::new(xs[k % 8], k as f32, 0.0))
        .collect();
    let viewport = Viewport::new(64, 64);
    let run = |level: SimdLevel| {
        let (code, screen, _) = transformed(level, &info, &Mat4::IDENTITY, &viewport, &positions);
        (code, screen)
    };
    let (code, screen) = run(SimdLevel::Scalar);
    // x = 4 and 8: w = inf; x = 0: w = 0, on every plane; both inside, not projected.
    for k in [0, 1, 5] {
        assert_eq!((code[k], screen[k]), (0, ([0, 0], 0, 0)), "vertex {k}");
    }
    // x = 1: w = 1e38, projected; x = -1: behind the eye.
    assert_eq!((code[2], screen[2].2), (0, (1.0f32 / 1e38).to_bits()));
    assert_ne!(code[3], 0);
    for level in SimdLevel::levels_under_test() {
        assert_eq!(run(level), (code.clone(), screen.clone()), "{level:?}");
    }
}

#[test]
fn eye_normals_are_the_same_bits_at_every_simd_level() {
    let mut rng = crate::test_rng::Rng(7);
    let mut random = move || rng.range(-1.0, 1.0);
    // Unit, tiny, huge and zero normals, 37 of them (not a multiple of any lane count).
    let normals: Vec<Vec3> = (0..37)
        .map(|k| {
            let n = Vec3::new(random(), random(), random());
            match k % 5 {
                0 => Vec3::ZERO,
                1 => n * 1e-30,
                2 => n * 1e30,
                _ => n.normalize_or_zero(),
            }
        })
        .collect();
    for scale in [Vec3::ONE, Vec3::new(3.0, 0.2, -1.0)] {
        let m = Mat3::from_cols(
            Vec3::new(random(), random(), random()) * scale.x,
            Vec3::new(random(), random(), random()) * scale.y,
            Vec3::new(random(), random(), random()) * scale.z,
        );
        let mut reference = vec![Vec3::NAN; normals.len()];
        eye_normals(SimdLevel::Scalar, &m, &normals, &mut reference);
        assert_eq!(reference[0], Vec3::ZERO);
        assert!((reference[3].length() - 1.0).abs() < 1e-6);
        for level in SimdLevel::levels_under_test() {
            let mut out = vec![Vec3::NAN; normals.len()];
            eye_normals(level, &m, &normals, &mut out);
            let bits = |v: &[Vec3]| -> Vec<[u32; 3]> {
                v.iter().map(|n| n.to_array().map(f32::to_bits)).collect()
            };
            assert_eq!(bits(&out), bits(&reference), "{level:?}");
        }
    }
}

#[test]
fn positions_are_the_same_bits_at_every_simd_level() {
    let mut rng = crate::test_rng::Rng(5);
    let mut random = move || rng.range(-4.0, 4.0);
    // Oblique everything, so that every entry of the matrices counts in every sum (with
    // zeros the order of the sums would not show).
    let camera = crate::scene::Camera {
        eye: Vec3::new(1.0, 2.0, 3.0),
        ..Default::default()
    };
    let world_from_model = Mat4::from_scale_rotation_translation(
        Vec3::new(1.0, 0.5, 2.0),
        glam::Quat::from_axis_angle(Vec3::new(1.0, 2.0, -3.0).normalize(), 0.3),
        Vec3::new(0.1, -0.2, 0.3),
    );
    let eye_from_model = camera.eye_from_world() * world_from_model;
    let viewport = Viewport::new(640, 360);
    let info = ObjectInfo {
        material: 0,
        colored: false,
        mirrored: false,
        vertex_base: 0,
        triangle_base: 0,
        clip_from_model: camera.clip_from_eye(640.0 / 360.0) * eye_from_model,
        eye: Vec4::W,
        normal_from_model: Mat3::IDENTITY,
    };
    // Around the camera: inside the view, behind the eye, beyond the guard band, at the
    // eye itself (w = 0), and not finite; 203 of them (not a multiple of 8).
    let specials = [
        eye_from_model.inverse().transform_point3(Vec3::ZERO),
        Vec3::NAN,
        Vec3::new(f32::INFINITY, 0.0, 0.0),
        Vec3::new(0.0, f32::NEG_INFINITY, 1.0),
        Vec3::new(1e30, -1e30, 0.0),
        Vec3::new(0.0, 0.0, 2.9),
        Vec3::new(1e-30, 0.0, 0.0),
    ];
    let positions: Vec<Vec3> = (0..203)
        .map(|k| match specials.get(k / 3) {
            Some(&p) if k % 3 == 0 => p,
            _ => Vec3::new(random(), random(), random()),
        })
        .collect();
    let run = |level: SimdLevel| transformed(level, &info, &eye_from_model, &viewport, &positions);
    let reference = run(SimdLevel::Scalar);
    // The cases are there: inside and outside (the eye, behind the near plane, among
    // them), and the outside ones have no screen position.
    let (code, screen, _) = &reference;
    assert!(code.iter().filter(|&&c| c == 0).count() > 20);
    assert!(code.iter().filter(|&&c| c != 0).count() > 20);
    assert!(code[0] & super::super::viewport::NEAR != 0);
    assert!((0..code.len()).all(|k| code[k] == 0 || screen[k] == ([0, 0], 0, 0)));
    for level in SimdLevel::levels_under_test() {
        let got = run(level);
        for (k, p) in positions.iter().enumerate() {
            let (a, b) = (
                (got.0[k], got.1[k], got.2[k]),
                (reference.0[k], reference.1[k], reference.2[k]),
            );
            assert_eq!(a, b, "{level:?}, vertex {k} at {p}");
        }
    }
}
