//! Scenes shared by the benchmarks and the profiling example.

use litpipe::NormalMode;
use litpipe::glam::Vec3;
use litpipe::primitives::Primitive;
use litpipe::scene::*;
use std::sync::Arc;

/// The scenes of `scenes/bench/`: a UV sphere, a directional and an attenuated point light.
pub fn sphere_scene(segments: u32, rings: u32, shading: Shading) -> Scene {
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
