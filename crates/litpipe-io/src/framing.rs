//! Automatic framing: a scene that shows any mesh, with a default material and lights.

use litpipe::Mesh;
use litpipe::glam::Vec3;
use litpipe::scene::*;
use std::sync::Arc;

/// Where the framing camera looks from.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct View {
    /// Degrees about +y; 0 looks from +z, 90 from +x. `None`: the default view's.
    pub azimuth: Option<f32>,
    /// Degrees above the horizontal (-90..=90). `None`: the default view's.
    pub elevation: Option<f32>,
}

/// The default view's direction from the target towards the eye: in front, above and to the
/// right (azimuth 28.8 degrees, elevation 21.6 degrees).
const DEFAULT_DIRECTION: Vec3 = Vec3::new(0.55, 0.45, 1.0);

impl View {
    /// The unit direction from the target towards the eye, and the camera's up vector.
    pub fn direction_and_up(&self) -> (Vec3, Vec3) {
        let default = DEFAULT_DIRECTION.normalize();
        if self.azimuth.is_none() && self.elevation.is_none() {
            return (default, Vec3::Y);
        }
        let azimuth = self
            .azimuth
            .unwrap_or(default.x.atan2(default.z).to_degrees())
            .to_radians();
        let elevation = self
            .elevation
            .unwrap_or(default.y.asin().to_degrees())
            .clamp(-90.0, 90.0)
            .to_radians();
        let (sa, ca) = azimuth.sin_cos();
        let (se, ce) = elevation.sin_cos();
        let direction = Vec3::new(sa * ce, se, ca * ce).normalize();
        // Straight from above or below, y cannot be up: the image's top is then the far side
        // of the horizontal direction the azimuth names.
        let up = if ce.abs() < 1e-4 {
            -se.signum() * Vec3::new(sa, 0.0, ca)
        } else {
            Vec3::Y
        };
        (direction, up)
    }
}

/// The neutral material the framing gives a mesh without materials of its own.
pub fn default_material() -> Material {
    Material {
        ka: 0.3,
        kd: 0.75,
        ks: 0.35,
        shininess: 40.0,
        ..Material::from_color(Vec3::new(0.72, 0.74, 0.78))
    }
}

/// A scene that frames `mesh`: a camera looking at its bounding sphere from the front, above
/// and to the right, a key light and a fill light, and a neutral material.
pub fn frame_mesh(mesh: Arc<Mesh>, render: RenderSettings) -> Scene {
    let objects = vec![Object {
        mesh,
        material: default_material(),
        transform: Transform::default(),
    }];
    frame_objects(objects, render, View::default())
}

/// The bounding sphere the framing fits into the view: the centre of the bounding box and the
/// largest distance of a point from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// The centre of the axis-aligned bounding box, world space.
    pub centre: Vec3,
    /// The largest distance of a vertex from `centre` (at least 1e-6).
    pub radius: f32,
}

/// The bounding sphere of `objects` where their transforms put them (a unit box's for no
/// points).
pub fn bounds(objects: &[Object]) -> Bounds {
    let points = || {
        objects.iter().flat_map(|o| {
            let m = o.transform.world_from_model();
            o.mesh
                .positions()
                .iter()
                .map(move |&p| m.transform_point3(p))
        })
    };
    let (lo, hi) = points()
        .fold(None, |b: Option<(Vec3, Vec3)>, p| {
            Some(b.map_or((p, p), |(lo, hi)| (lo.min(p), hi.max(p))))
        })
        .unwrap_or((Vec3::splat(-1.0), Vec3::ONE));
    let centre = 0.5 * (lo + hi);
    let radius = points()
        .map(|p| p.distance(centre))
        .fold(0.0f32, f32::max)
        .max(1e-6);
    Bounds { centre, radius }
}

/// The framing's vertical field of view, degrees.
pub const FOV_Y_DEGREES: f32 = 35.0;

/// The near and far planes of a camera at `distance` from the centre of `bounds`: the sphere
/// with half a radius to spare on either side.
pub fn near_far(bounds: Bounds, distance: f32) -> (f32, f32) {
    (
        (distance - bounds.radius * 1.5).max(distance * 1e-3),
        distance + bounds.radius * 1.5,
    )
}

/// The framing's camera for `bounds` seen from `view` in an image of `render`'s size: the
/// sphere fits the narrower field of view with 8% to spare. Also the view's direction (from
/// the target towards the eye) and up vector, which place the lights.
pub fn camera(bounds: Bounds, render: &RenderSettings, view: View) -> (Camera, Vec3, Vec3) {
    let fov_y = FOV_Y_DEGREES;
    let aspect = render.width as f32 / render.height as f32;
    // The sphere must fit the narrower of the two fields of view.
    let half = (fov_y.to_radians() * 0.5).tan();
    let half_min = half.min(half * aspect).atan();
    let distance = 1.08 * bounds.radius / half_min.sin();
    let (direction, up) = view.direction_and_up();
    let (near, far) = near_far(bounds, distance);
    let camera = Camera {
        eye: bounds.centre + distance * direction,
        target: bounds.centre,
        up,
        projection: Projection::Perspective { fov_y },
        near,
        far,
    };
    (camera, direction, up)
}

/// The framing's two lights for a view `direction` (from the target towards the eye, unit)
/// and `up`: the key light comes from above the camera and a little to its left; the fill
/// from the right. Both are fixed relative to the view, so every mesh is lit the same way.
pub fn lights(direction: Vec3, up: Vec3) -> Vec<Light> {
    let right = direction.cross(up).normalize();
    let towards_key = (direction + 0.9 * up - 0.4 * right).normalize();
    let towards_fill = (0.3 * direction + right - 0.1 * up).normalize();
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
    vec![key, fill]
}

/// The framing's ambient intensity.
pub const AMBIENT: Vec3 = Vec3::splat(0.35);

/// A scene that frames `objects` (drawn where their transforms put them) from `view`, with a
/// key light and a fill light that keep their place relative to the view.
pub fn frame_objects(objects: Vec<Object>, render: RenderSettings, view: View) -> Scene {
    let (camera, direction, up) = camera(bounds(&objects), &render, view);
    Scene {
        render,
        camera,
        ambient: AMBIENT,
        lights: lights(direction, up),
        objects,
    }
}
