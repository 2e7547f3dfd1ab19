//! Each term of the illumination equation against values computed by hand.

use litpipe::glam::{Mat4, Vec3};
use litpipe::lighting::*;
use litpipe::scene::{Light, LightKind, Material, SpecularModel, Viewer};

fn material() -> Material {
    Material {
        ambient_color: Vec3::new(1.0, 0.5, 0.25),
        diffuse_color: Vec3::new(0.5, 1.0, 0.5),
        specular_color: Vec3::new(1.0, 1.0, 0.5),
        emission: Vec3::ZERO,
        ka: 0.2,
        kd: 0.6,
        ks: 0.4,
        shininess: 2.0,
    }
}

const MODEL: LightingModel = LightingModel {
    specular: SpecularModel::Phong,
    viewer: Viewer::Local,
    attenuate_specular: true,
};

fn close(a: Vec3, b: Vec3) {
    assert!((a - b).abs().max_element() < 1e-5, "{a} != {b}");
}

fn directional(l: Vec3, diffuse: Vec3, specular: Vec3) -> EyeLight {
    EyeLight {
        geometry: EyeGeometry::Directional { l: l.normalize() },
        diffuse,
        specular,
    }
}

#[test]
fn ambient_is_ka_oa_ia_per_channel() {
    let t = illuminate_with(
        Vec3::new(0.0, 0.0, -1.0),
        Vec3::Z,
        &material(),
        Vec3::new(0.5, 1.0, 2.0),
        &[],
        &MODEL,
        |_, _, _| {},
    );
    close(
        t.ambient,
        Vec3::new(0.2 * 1.0 * 0.5, 0.2 * 0.5 * 1.0, 0.2 * 0.25 * 2.0),
    );
    assert_eq!(t.diffuse, Vec3::ZERO);
    assert_eq!(t.specular, Vec3::ZERO);
}

#[test]
fn emission_adds_unlit() {
    let m = Material {
        emission: Vec3::new(0.1, 0.2, 0.3),
        ..material()
    };
    let i = illuminate(
        Vec3::new(0.0, 0.0, -1.0),
        Vec3::Z,
        &m,
        Vec3::ZERO,
        &[],
        &MODEL,
    );
    close(i, Vec3::new(0.1, 0.2, 0.3));
}

#[test]
fn diffuse_is_kd_od_id_cos_theta() {
    // Light at 60 degrees from the normal: N . L = 0.5.
    let l = Vec3::new(3f32.sqrt() / 2.0, 0.0, 0.5);
    let light = directional(l, Vec3::new(1.0, 0.5, 2.0), Vec3::ZERO);
    let t = illuminate_with(
        Vec3::new(0.0, 0.0, -1.0),
        Vec3::Z,
        &material(),
        Vec3::ZERO,
        &[light],
        &MODEL,
        |_, _, _| {},
    );
    close(
        t.diffuse,
        0.6 * 0.5 * Vec3::new(0.5 * 1.0, 1.0 * 0.5, 0.5 * 2.0),
    );
}

#[test]
fn light_from_behind_gives_no_diffuse_and_no_specular() {
    let light = directional(Vec3::new(0.0, 0.3, -1.0), Vec3::ONE, Vec3::ONE);
    let t = illuminate_with(
        Vec3::new(0.0, 0.0, -1.0),
        Vec3::Z,
        &material(),
        Vec3::ZERO,
        &[light],
        &MODEL,
        |_, _, _| {},
    );
    assert_eq!(t.diffuse, Vec3::ZERO);
    assert_eq!(t.specular, Vec3::ZERO);
}

#[test]
fn phong_specular_is_ks_os_is_r_dot_v_to_the_n() {
    // Surface at the origin-facing point p = (0, 0, -2), N = +Z, V = +Z (towards the eye).
    // L at 45 degrees in the xz plane: R = 2 N (N.L) - L = (-sqrt(1/2), 0, sqrt(1/2)).
    let s = 0.5f32.sqrt();
    let light = directional(Vec3::new(s, 0.0, s), Vec3::ZERO, Vec3::new(1.0, 2.0, 1.0));
    let t = illuminate_with(
        Vec3::new(0.0, 0.0, -2.0),
        Vec3::Z,
        &material(),
        Vec3::ZERO,
        &[light],
        &MODEL,
        |_, _, _| {},
    );
    // R . V = sqrt(1/2); (R . V)^2 = 0.5.
    close(
        t.specular,
        0.4 * 0.5 * Vec3::new(1.0, 1.0, 0.5) * Vec3::new(1.0, 2.0, 1.0),
    );
    close(
        reflect(Vec3::Z, Vec3::new(s, 0.0, s)),
        Vec3::new(-s, 0.0, s),
    );
}

#[test]
fn blinn_specular_is_n_dot_h_to_the_n() {
    let s = 0.5f32.sqrt();
    let light = directional(Vec3::new(s, 0.0, s), Vec3::ZERO, Vec3::ONE);
    let model = LightingModel {
        specular: SpecularModel::Blinn,
        ..MODEL
    };
    let t = illuminate_with(
        Vec3::new(0.0, 0.0, -2.0),
        Vec3::Z,
        &material(),
        Vec3::ZERO,
        &[light],
        &model,
        |_, _, _| {},
    );
    // H = normalize(L + V) is 22.5 degrees from N: (N . H)^2 = cos^2(22.5) = (1 + cos 45) / 2.
    let nh2 = (1.0 + s) / 2.0;
    close(t.specular, 0.4 * nh2 * Vec3::new(1.0, 1.0, 0.5));
}

#[test]
fn infinite_viewer_uses_the_z_axis() {
    // Off-axis point: with a local viewer V = normalize(-p) differs from +Z.
    let p = Vec3::new(3.0, 0.0, -3.0);
    let s = 0.5f32.sqrt();
    let light = directional(Vec3::new(s, 0.0, s), Vec3::ZERO, Vec3::ONE);
    let infinite = LightingModel {
        viewer: Viewer::Infinite,
        ..MODEL
    };
    let t_inf = illuminate_with(
        p,
        Vec3::Z,
        &material(),
        Vec3::ZERO,
        &[light],
        &infinite,
        |_, _, _| {},
    );
    close(t_inf.specular, 0.4 * 0.5 * Vec3::new(1.0, 1.0, 0.5));
    // Local: V = (-s, 0, s) = R exactly, so (R . V)^2 = 1.
    let t_loc = illuminate_with(
        p,
        Vec3::Z,
        &material(),
        Vec3::ZERO,
        &[light],
        &MODEL,
        |_, _, _| {},
    );
    close(t_loc.specular, 0.4 * Vec3::new(1.0, 1.0, 0.5));
}

#[test]
fn point_light_is_attenuated_by_a_plus_bd_plus_cd2() {
    // Light 2 units straight above the point: d = 2, N . L = 1.
    let light = EyeLight {
        geometry: EyeGeometry::Point {
            position: Vec3::new(0.0, 0.0, 0.0),
            attenuation: [1.0, 0.5, 0.25],
        },
        diffuse: Vec3::ONE,
        specular: Vec3::ONE,
    };
    let p = Vec3::new(0.0, 0.0, -2.0);
    let f_att = 1.0 / (1.0 + 0.5 * 2.0 + 0.25 * 4.0);
    assert!((attenuation([1.0, 0.5, 0.25], 2.0) - f_att).abs() < 1e-7);
    let t = illuminate_with(
        p,
        Vec3::Z,
        &material(),
        Vec3::ZERO,
        &[light],
        &MODEL,
        |_, _, _| {},
    );
    close(t.diffuse, f_att * 0.6 * Vec3::new(0.5, 1.0, 0.5));
    // L = V = N, so R . V = 1: the specular is ks Os Is f_att.
    close(t.specular, f_att * 0.4 * Vec3::new(1.0, 1.0, 0.5));
    // The lecture's literal form: f_att on the diffuse term only.
    let literal = LightingModel {
        attenuate_specular: false,
        ..MODEL
    };
    let t = illuminate_with(
        p,
        Vec3::Z,
        &material(),
        Vec3::ZERO,
        &[light],
        &literal,
        |_, _, _| {},
    );
    close(t.diffuse, f_att * 0.6 * Vec3::new(0.5, 1.0, 0.5));
    close(t.specular, 0.4 * Vec3::new(1.0, 1.0, 0.5));
}

#[test]
fn spot_light_cone_and_exponent() {
    let spot = |axis: Vec3| EyeLight {
        geometry: EyeGeometry::Spot {
            position: Vec3::ZERO,
            axis: axis.normalize(),
            cos_cutoff: 30f32.to_radians().cos(),
            exponent: 4.0,
            attenuation: [1.0, 0.0, 0.0],
        },
        diffuse: Vec3::ONE,
        specular: Vec3::ZERO,
    };
    let p = Vec3::new(0.0, 0.0, -2.0);
    // On the axis: spot = 1.
    let t = illuminate_with(
        p,
        Vec3::Z,
        &material(),
        Vec3::ZERO,
        &[spot(-Vec3::Z)],
        &MODEL,
        |_, _, _| {},
    );
    close(t.diffuse, 0.6 * Vec3::new(0.5, 1.0, 0.5));
    // 20 degrees off the axis: inside the cone, spot = cos(20)^4.
    let a = 20f32.to_radians();
    let axis = Vec3::new(a.sin(), 0.0, -a.cos());
    let t = illuminate_with(
        p,
        Vec3::Z,
        &material(),
        Vec3::ZERO,
        &[spot(axis)],
        &MODEL,
        |_, _, _| {},
    );
    close(t.diffuse, a.cos().powi(4) * 0.6 * Vec3::new(0.5, 1.0, 0.5));
    // 40 degrees off: outside, nothing.
    let a = 40f32.to_radians();
    let axis = Vec3::new(a.sin(), 0.0, -a.cos());
    let t = illuminate_with(
        p,
        Vec3::Z,
        &material(),
        Vec3::ZERO,
        &[spot(axis)],
        &MODEL,
        |_, _, _| {},
    );
    assert_eq!(t.diffuse, Vec3::ZERO);
}

#[test]
fn lights_add_up_and_per_light_terms_sum_to_the_total() {
    let a = directional(Vec3::Z, Vec3::new(0.2, 0.0, 0.0), Vec3::ZERO);
    let b = directional(
        Vec3::new(1.0, 0.0, 1.0),
        Vec3::new(0.0, 0.3, 0.0),
        Vec3::ONE,
    );
    let mut parts = Vec3::ZERO;
    let t = illuminate_with(
        Vec3::new(0.0, 0.0, -1.0),
        Vec3::Z,
        &material(),
        Vec3::splat(0.1),
        &[a, b],
        &MODEL,
        |_, d, s| parts += d + s,
    );
    close(parts, t.diffuse + t.specular);
    let only_a = illuminate_with(
        Vec3::new(0.0, 0.0, -1.0),
        Vec3::Z,
        &material(),
        Vec3::ZERO,
        &[a],
        &MODEL,
        |_, _, _| {},
    );
    let only_b = illuminate_with(
        Vec3::new(0.0, 0.0, -1.0),
        Vec3::Z,
        &material(),
        Vec3::ZERO,
        &[b],
        &MODEL,
        |_, _, _| {},
    );
    close(t.diffuse, only_a.diffuse + only_b.diffuse);
}

#[test]
fn world_lights_move_into_eye_space() {
    let view = Mat4::from_translation(Vec3::new(0.0, 0.0, -5.0));
    let light = Light {
        kind: LightKind::Point {
            position: Vec3::new(1.0, 2.0, 3.0),
            attenuation: [1.0, 0.0, 0.0],
        },
        diffuse: Vec3::ONE,
        specular: Vec3::ONE,
    };
    match EyeLight::from_world(&light, &view).geometry {
        EyeGeometry::Point { position, .. } => close(position, Vec3::new(1.0, 2.0, -2.0)),
        other => panic!("{other:?}"),
    }
    let sun = Light {
        kind: LightKind::Directional {
            direction: Vec3::new(0.0, -2.0, 0.0),
        },
        ..light
    };
    match EyeLight::from_world(&sun, &view).geometry {
        EyeGeometry::Directional { l } => close(l, Vec3::Y),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_mirror_direction_away_from_the_eye_gives_no_specular_unless_n_is_zero() {
    use litpipe::lanes::{F32x8, Real, V3};
    // N = +Z and L at 60 degrees from it, so R = (-sin 60, 0, cos 60); the point sits far
    // to the left of the eye, so V = (4, 0, 1) / sqrt(17) and R . V < 0. (R . V)^n is then 0
    // for n > 0 but 1 for n = 0 (x^0 = 1, as pow defines it). Eight lanes all in that state
    // must agree with one, whichever work the group skips.
    let (c, s) = (0.5f32, 0.75f32.sqrt());
    let light = directional(Vec3::new(s, 0.0, c), Vec3::ZERO, Vec3::new(1.0, 2.0, 1.0));
    let model = MODEL;
    let p = Vec3::new(-4.0, 0.0, -1.0);
    assert!(reflect(Vec3::Z, Vec3::new(s, 0.0, c)).dot((-p).normalize()) < -0.7);
    for (shininess, factor) in [(0.0, 1.0), (0.5, 0.0), (1.0, 0.0), (32.0, 0.0)] {
        let m = Material {
            shininess,
            ..material()
        };
        let one = illuminate_with(p, Vec3::Z, &m, Vec3::ZERO, &[light], &model, |_, _, _| {});
        let expected = factor * 0.4 * Vec3::new(1.0, 1.0, 0.5) * Vec3::new(1.0, 2.0, 1.0);
        close(one.specular, expected);
        let lanes = illuminate_lanes::<F32x8>(
            V3::splat(p),
            V3::splat(Vec3::Z),
            &LaneMaterial {
                ambient_color: V3::splat(m.ambient_color),
                diffuse_color: V3::splat(m.diffuse_color),
                specular_color: V3::splat(m.specular_color),
                emission: V3::splat(m.emission),
                ka: F32x8::splat(m.ka),
                kd: F32x8::splat(m.kd),
                ks: F32x8::splat(m.ks),
                shininess: F32x8::splat(m.shininess),
            },
            (),
            Vec3::ZERO,
            &[light],
            &model,
            |_, _, _| {},
        );
        for lane in 0..8 {
            assert_eq!(
                lanes.specular.lane(lane),
                one.specular,
                "n = {shininess}, lane {lane}"
            );
            assert_eq!(
                lanes.diffuse.lane(lane),
                one.diffuse,
                "n = {shininess}, lane {lane}"
            );
        }
    }
    // Lit from behind in every lane: no term at all.
    let behind = directional(-Vec3::Z, Vec3::ONE, Vec3::ONE);
    let t = illuminate_with(
        Vec3::new(0.0, 0.0, -2.0),
        Vec3::Z,
        &Material {
            shininess: 0.0,
            ..material()
        },
        Vec3::ZERO,
        &[behind],
        &MODEL,
        |_, _, _| {},
    );
    assert_eq!((t.diffuse, t.specular), (Vec3::ZERO, Vec3::ZERO));
}

#[test]
fn a_surface_colour_multiplies_the_ambient_and_diffuse_colours_only() {
    // A point light at an angle, so that every term is there; the colour C scales Oa and Od
    // channel by channel and leaves E and the specular term as they are. C = 1 gives the
    // very bits of the equation without a colour.
    let light = EyeLight {
        geometry: EyeGeometry::Point {
            position: Vec3::new(1.0, 2.0, 1.0),
            attenuation: [1.0, 0.2, 0.0],
        },
        diffuse: Vec3::new(0.9, 0.8, 1.0),
        specular: Vec3::ONE,
    };
    let m = Material {
        emission: Vec3::new(0.1, 0.0, 0.05),
        ..material()
    };
    let (p, n, ambient) = (
        Vec3::new(0.2, 0.1, -3.0),
        Vec3::new(0.0, 0.6, 0.8),
        Vec3::splat(0.3),
    );
    let none = |_, _, _| {};
    let plain = illuminate_with(p, n, &m, ambient, &[light], &MODEL, none);
    assert!(plain.diffuse.min_element() > 0.01 && plain.specular.min_element() > 0.01);
    let c = Vec3::new(0.25, 0.5, 2.0);
    let tinted = illuminate_tinted(p, n, &m, c, ambient, &[light], &MODEL, none);
    close(tinted.ambient, m.ka * m.ambient_color * c * ambient);
    close(tinted.diffuse, plain.diffuse * c);
    assert_eq!(tinted.specular, plain.specular);
    assert_eq!(tinted.emission, plain.emission);
    let white = illuminate_tinted(p, n, &m, Vec3::ONE, ambient, &[light], &MODEL, none);
    assert_eq!(white, plain);
}
