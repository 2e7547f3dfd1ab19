//! Automatic framing: a scene that shows any mesh, with a default material and lights.

use litpipe::Mesh;
use litpipe::glam::Vec3;
use litpipe::scene::*;
use std::sync::Arc;

/// A scene that frames `mesh`: a camera looking at its bounding sphere from the front, above
/// and to the right, a key light and a fill light, and a neutral material.
pub fn frame_mesh(mesh: Arc<Mesh>, render: RenderSettings) -> Scene {
    let (lo, hi) = mesh.bounds().unwrap_or((Vec3::splat(-1.0), Vec3::ONE));
    let centre = 0.5 * (lo + hi);
    let radius = mesh
        .positions()
        .iter()
        .map(|p| p.distance(centre))
        .fold(0.0f32, f32::max)
        .max(1e-6);
    let fov_y: f32 = 35.0;
    let aspect = render.width as f32 / render.height as f32;
    // The sphere must fit the narrower of the two fields of view.
    let half = (fov_y.to_radians() * 0.5).tan();
    let half_min = half.min(half * aspect).atan();
    let distance = 1.08 * radius / half_min.sin();
    let direction = Vec3::new(0.55, 0.45, 1.0).normalize();
    let eye = centre + distance * direction;
    let camera = Camera {
        eye,
        target: centre,
        up: Vec3::Y,
        projection: Projection::Perspective { fov_y },
        near: (distance - radius * 1.5).max(distance * 1e-3),
        far: distance + radius * 1.5,
    };
    // The key light comes from above the camera and a little to its left; the fill from the
    // right. Both are fixed relative to the view direction, so every mesh is lit the same way.
    let right = direction.cross(Vec3::Y).normalize();
    let towards_key = (direction + 0.9 * Vec3::Y - 0.4 * right).normalize();
    let towards_fill = (0.3 * direction + right - 0.1 * Vec3::Y).normalize();
    let key = Light {
        kind: LightKind::Directional {
            direction: -towards_key,
        },
        diffuse: Vec3::splat(0.9),
        specular: Vec3::splat(0.9),
    };
    let fill = Light {
        kind: LightKind::Directional {
            direction: -towards_fill,
        },
        diffuse: Vec3::new(0.25, 0.27, 0.32),
        specular: Vec3::ZERO,
    };
    let material = Material {
        ka: 0.3,
        kd: 0.75,
        ks: 0.35,
        shininess: 40.0,
        ..Material::from_color(Vec3::new(0.72, 0.74, 0.78))
    };
    Scene {
        render,
        camera,
        ambient: Vec3::splat(0.35),
        lights: vec![key, fill],
        objects: vec![Object {
            mesh,
            material,
            transform: Transform::default(),
        }],
    }
}
