//! Helpers shared by the integration tests: scenes built in code.
#![allow(dead_code)]

use litpipe::glam::Vec3;
use litpipe::scene::*;
use litpipe::{Frame, Mesh, Outputs, Renderer};
use std::sync::Arc;

/// A small deterministic generator (SplitMix64), so tests need no seed plumbing: the unit
/// tests' own, from the crate's source.
#[path = "../../src/test_rng.rs"]
mod test_rng;
#[allow(unused_imports)] // Not every test file uses it.
pub(crate) use test_rng::Rng;

/// An orthographic camera looking down -Z at the xy plane, `height` world units tall.
pub fn ortho_camera(height: f32) -> Camera {
    Camera {
        eye: Vec3::new(0.0, 0.0, 10.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        projection: Projection::Orthographic { height },
        near: 1.0,
        far: 20.0,
    }
}

/// A perspective camera at `eye` looking at `target`, y up, with a vertical field of view of
/// `fov_y` degrees and the depth range `near..far`.
pub fn perspective_camera(eye: Vec3, target: Vec3, fov_y: f32, near: f32, far: f32) -> Camera {
    Camera {
        eye,
        target,
        up: Vec3::Y,
        projection: Projection::Perspective { fov_y },
        near,
        far,
    }
}

pub fn settings(width: u32, height: u32, shading: Shading) -> RenderSettings {
    RenderSettings {
        width,
        height,
        shading,
        cull: Cull::None,
        ..RenderSettings::default()
    }
}

pub fn object(mesh: Mesh, material: Material) -> Object {
    Object {
        mesh: Arc::new(mesh),
        material,
        transform: Transform::default(),
    }
}

pub fn scene(
    render: RenderSettings,
    camera: Camera,
    objects: Vec<Object>,
    lights: Vec<Light>,
    ambient: Vec3,
) -> Scene {
    Scene {
        render,
        camera,
        ambient,
        lights,
        objects,
    }
}

pub fn render(scene: &Scene, threads: usize, outputs: Outputs) -> Frame {
    Renderer::new(threads)
        .unwrap()
        .render_with(scene, outputs)
        .unwrap()
}

/// The unclamped linear image of `scene` (RGB per pixel), on 2 threads.
pub fn linear_image(scene: &Scene) -> Vec<f32> {
    render(
        scene,
        2,
        Outputs {
            linear: true,
            ..Outputs::default()
        },
    )
    .linear
    .unwrap()
}

/// Coverage counts of `mesh` under `camera`, with culling off.
pub fn coverage(mesh: Mesh, camera: Camera, width: u32, height: u32) -> Vec<u32> {
    let s = scene(
        settings(width, height, Shading::Flat),
        camera,
        vec![object(mesh, Material::default())],
        vec![],
        Vec3::splat(0.2),
    );
    render(
        &s,
        2,
        Outputs {
            coverage: true,
            ..Outputs::default()
        },
    )
    .coverage
    .unwrap()
}

/// A flat, unlit material that shows `color` exactly (emission only).
pub fn emissive(color: Vec3) -> Material {
    Material {
        ambient_color: Vec3::ZERO,
        diffuse_color: Vec3::ZERO,
        specular_color: Vec3::ZERO,
        emission: color,
        ka: 0.0,
        kd: 0.0,
        ks: 0.0,
        shininess: 1.0,
    }
}

/// A blue material with a strong, tight highlight.
pub fn shiny() -> Material {
    Material {
        ka: 0.1,
        kd: 0.4,
        ks: 0.9,
        shininess: 80.0,
        ..Material::from_color(Vec3::new(0.2, 0.4, 0.9))
    }
}

/// A UV sphere with averaged vertex normals (the lecture's smooth-shading normals).
pub fn smooth_sphere(radius: f32, segments: u32, rings: u32) -> Mesh {
    litpipe::normals::apply(
        litpipe::primitives::Primitive::Sphere {
            radius,
            segments,
            rings,
        }
        .mesh(),
        litpipe::NormalMode::Average,
    )
}

/// An attenuated white point light up and to the right, and a dim bluish light at infinity.
pub fn point_and_directional() -> Vec<Light> {
    vec![
        Light {
            kind: LightKind::Point {
                position: Vec3::new(2.0, 2.0, 3.0),
                attenuation: [1.0, 0.1, 0.02],
            },
            diffuse: Vec3::ONE,
            specular: Vec3::ONE,
        },
        Light {
            kind: LightKind::Directional {
                direction: Vec3::new(1.0, -0.5, -1.0),
            },
            diffuse: Vec3::new(0.3, 0.3, 0.5),
            specular: Vec3::splat(0.5),
        },
    ]
}
