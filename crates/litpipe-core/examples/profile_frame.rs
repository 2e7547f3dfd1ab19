//! Renders the 1k-triangle benchmark sphere at 1920x1080 a few times, for profilers that count
//! instructions (valgrind --tool=callgrind) rather than time:
//! `cargo run --release -p litpipe --example profile_frame -- phong avx2 3 [segments rings]`
//! (22 x 23 gives the 1k sphere, 708 x 706 the 1M one).

use litpipe::glam::Vec3;
use litpipe::primitives::Primitive;
use litpipe::scene::*;
use litpipe::{NormalMode, Renderer, SimdLevel};
use std::sync::Arc;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let shading = match args.get(1).map(String::as_str) {
        Some("flat") => Shading::Flat,
        Some("gouraud") => Shading::Gouraud,
        _ => Shading::Phong,
    };
    let level = SimdLevel::ALL
        .into_iter()
        .find(|l| Some(l.name()) == args.get(2).map(String::as_str))
        .unwrap_or_else(SimdLevel::detect);
    let frames: usize = args.get(3).and_then(|f| f.parse().ok()).unwrap_or(3);
    let segments = args.get(4).and_then(|f| f.parse().ok()).unwrap_or(22);
    let rings = args.get(5).and_then(|f| f.parse().ok()).unwrap_or(23);
    let mesh = litpipe::normals::apply(
        Primitive::Sphere {
            radius: 1.0,
            segments,
            rings,
        }
        .mesh(),
        NormalMode::Average,
    );
    let scene = Scene {
        render: RenderSettings {
            width: 1920,
            height: 1080,
            shading,
            ..RenderSettings::default()
        },
        camera: Camera {
            eye: Vec3::new(0.0, 0.0, 3.0),
            far: 20.0,
            ..Camera::default()
        },
        ambient: Vec3::splat(0.1),
        lights: vec![
            Light {
                kind: LightKind::Directional {
                    direction: Vec3::new(-0.4, -0.6, -1.0),
                },
                diffuse: Vec3::splat(0.7),
                specular: Vec3::splat(0.7),
            },
            Light {
                kind: LightKind::Point {
                    position: Vec3::splat(2.0),
                    attenuation: [1.0, 0.1, 0.02],
                },
                diffuse: Vec3::splat(0.6),
                specular: Vec3::splat(0.6),
            },
        ],
        objects: vec![Object {
            mesh: Arc::new(mesh),
            material: Material {
                ka: 1.0,
                kd: 0.8,
                ks: 0.5,
                shininess: 32.0,
                ..Material::from_color(Vec3::new(0.7, 0.5, 0.3))
            },
            transform: Transform::default(),
        }],
    };
    let renderer = Renderer::with_simd(1, level).expect("supported level");
    let mut shaded = 0;
    for _ in 0..frames {
        shaded = renderer
            .render(&scene)
            .expect("valid scene")
            .stats
            .pixels_shaded;
    }
    println!(
        "{} frames at {}, {shaded} pixels shaded",
        frames,
        level.name()
    );
}
