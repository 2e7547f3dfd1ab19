//! Whole frames of the benchmark spheres at 1920x1080, per shading mode, thread count and SIMD
//! level: `cargo bench -p litpipe --bench frame`. Compare within one run; the machine is shared.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use litpipe::glam::Vec3;
use litpipe::primitives::Primitive;
use litpipe::scene::*;
use litpipe::{NormalMode, Renderer, SimdLevel};
use std::sync::Arc;

/// The scenes of `scenes/bench/`: a UV sphere, a directional and an attenuated point light.
fn sphere_scene(segments: u32, rings: u32, shading: Shading) -> Scene {
    let mesh = litpipe::normals::apply(
        Primitive::Sphere {
            radius: 1.0,
            segments,
            rings,
        }
        .mesh(),
        NormalMode::Average,
    );
    Scene {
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
    }
}

fn phong_by_simd_level(c: &mut Criterion) {
    let mut g = c.benchmark_group("phong_1080p_sphere1k");
    g.sample_size(10);
    let scene = sphere_scene(22, 23, Shading::Phong);
    for level in SimdLevel::ALL.into_iter().filter(|l| l.is_supported()) {
        let r = Renderer::with_simd(2, level).unwrap();
        g.bench_function(BenchmarkId::from_parameter(level.name()), |b| {
            b.iter(|| r.render(&scene).unwrap())
        });
    }
    g.finish();
}

fn modes_and_threads(c: &mut Criterion) {
    let mut g = c.benchmark_group("sphere100k_1080p");
    g.sample_size(10);
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        let scene = sphere_scene(224, 222, shading);
        for threads in [1, 2] {
            let r = Renderer::new(threads).unwrap();
            g.bench_function(
                BenchmarkId::new(format!("{shading:?}").to_lowercase(), format!("{threads}t")),
                |b| b.iter(|| r.render(&scene).unwrap()),
            );
        }
    }
    g.finish();
}

criterion_group!(benches, phong_by_simd_level, modes_and_threads);
criterion_main!(benches);
