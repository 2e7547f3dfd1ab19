//! What is drawn: the camera, the lights, the materials and the objects, as plain values.
//!
//! These types mirror the scene contract (`SCENE-FORMAT.md`) one to one. They hold no file
//! names and do no I/O: `litpipe-io` turns a TOML file into a [`Scene`], and the Python and
//! WebAssembly bindings build one directly.

use crate::mesh::Mesh;
use glam::{EulerRot, Mat4, Quat, Vec3};
use std::sync::Arc;

/// Where the illumination equation is evaluated (slides 24-32).
///
/// Not to be confused with the Phong *reflection model* (`(R . V)^n`, [`SpecularModel::Phong`]):
/// `Shading::Phong` is Phong *shading*, the interpolation of normals.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Shading {
    /// Once per triangle, with the face normal, at the centroid.
    Flat,
    /// At each vertex with its vertex normal; colours interpolated (Gouraud 1971).
    Gouraud,
    /// Normals and eye-space positions interpolated; equation per pixel (Phong 1975).
    Phong,
}

/// Which faces are discarded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Cull {
    /// Discard faces that wind clockwise on screen (seen from behind).
    Back,
    /// Discard faces that wind counter-clockwise on screen.
    Front,
    /// Keep everything.
    None,
}

/// How attributes are interpolated across a triangle (slide 36).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Interpolation {
    /// Perspective-correct: attributes over w and 1/w interpolated linearly, then divided.
    Perspective,
    /// Linear in screen space, the lecture's artifact.
    Screen,
}

/// The specular term.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SpecularModel {
    /// `(R . V)^n` with `R = 2 N (N . L) - L`, the lecture's (slide 14).
    Phong,
    /// `(N . H)^n` with `H = normalize(L + V)`, OpenGL's (Blinn 1977).
    Blinn,
}

/// Where the viewer is, for the specular term.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Viewer {
    /// `V` points from the surface point to the eye.
    Local,
    /// `V` is the eye-space +Z axis (slide 25's "viewer at infinity").
    Infinite,
}

/// How linear intensities become bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Encoding {
    /// `byte = round(255 * clamp(I, 0, 1))`.
    Linear,
    /// The sRGB transfer function (IEC 61966-2-1) applied to `clamp(I, 0, 1)`.
    Srgb,
}

/// Image-wide settings: the `[render]` table.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderSettings {
    /// Image width in pixels, 1..=16384.
    pub width: u32,
    /// Image height in pixels, 1..=16384.
    pub height: u32,
    /// Flat, Gouraud or Phong shading.
    pub shading: Shading,
    /// Linear RGB colour of pixels no triangle covers.
    pub background: Vec3,
    /// Face culling.
    pub cull: Cull,
    /// Light back-facing fragments with `-N`.
    pub two_sided: bool,
    /// Perspective-correct or screen-space interpolation.
    pub interpolation: Interpolation,
    /// Phong or Blinn specular.
    pub specular: SpecularModel,
    /// Local or infinite viewer.
    pub viewer: Viewer,
    /// Linear or sRGB bytes.
    pub encoding: Encoding,
    /// Whether `f_att` scales the specular term too (true) or only the diffuse (the lecture).
    pub attenuate_specular: bool,
    /// Coverage and depth samples per pixel: 1 (the pixel centre), 2, 4, 8 or 16 at the
    /// standard Direct3D/Vulkan positions; the pixel is the mean of its samples' clamped
    /// colours in linear light (`pipeline::raster_ms`).
    pub samples: u32,
    /// Whether the frame carries an alpha plane: the fraction of covered samples, with the
    /// colour the mean over the covered samples only (straight alpha, not premultiplied).
    pub alpha: bool,
}

/// The largest accepted image side.
pub const MAX_IMAGE_SIDE: u32 = 16384;

/// The sample counts `RenderSettings::samples` takes.
pub const SAMPLE_COUNTS: [u32; 5] = [1, 2, 4, 8, 16];

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            width: 640,
            height: 480,
            shading: Shading::Phong,
            background: Vec3::ZERO,
            cull: Cull::Back,
            two_sided: false,
            interpolation: Interpolation::Perspective,
            specular: SpecularModel::Phong,
            viewer: Viewer::Local,
            encoding: Encoding::Linear,
            attenuate_specular: true,
            samples: 1,
            alpha: false,
        }
    }
}

/// The projection of a camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projection {
    /// Perspective with a vertical field of view in degrees.
    Perspective {
        /// Vertical field of view, degrees, in (0, 180).
        fov_y: f32,
    },
    /// Orthographic with the height of the view in world units.
    Orthographic {
        /// Height of the view volume, world units.
        height: f32,
    },
}

/// A look-at camera (OpenGL conventions: right-handed, looking down -Z in eye space).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// The eye position, world space.
    pub eye: Vec3,
    /// The point looked at, world space.
    pub target: Vec3,
    /// The up direction, world space.
    pub up: Vec3,
    /// Perspective or orthographic.
    pub projection: Projection,
    /// Distance to the near plane, > 0.
    pub near: f32,
    /// Distance to the far plane, > near.
    pub far: f32,
}

impl Default for Camera {
    fn default() -> Self {
        Camera {
            eye: Vec3::new(0.0, 1.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            projection: Projection::Perspective { fov_y: 45.0 },
            near: 0.1,
            far: 100.0,
        }
    }
}

impl Camera {
    /// The view matrix, `eye_from_world`.
    pub fn eye_from_world(&self) -> Mat4 {
        glam::camera::rh::view::look_at_mat4(self.eye, self.target, self.up)
    }

    /// The projection matrix, `clip_from_eye`, for the given aspect ratio (width / height).
    /// Depth maps to OpenGL's clip range `-w <= z <= w`.
    pub fn clip_from_eye(&self, aspect: f32) -> Mat4 {
        use glam::camera::rh::proj::opengl;
        match self.projection {
            Projection::Perspective { fov_y } => {
                opengl::perspective(fov_y.to_radians(), aspect, self.near, self.far)
            }
            Projection::Orthographic { height } => {
                let h = 0.5 * height;
                let w = h * aspect;
                opengl::orthographic(-w, w, -h, h, self.near, self.far)
            }
        }
    }
}

/// The kind of a light and its geometry, in world space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LightKind {
    /// A point light: `f_att = 1 / (a + b d + c d^2)`.
    Point {
        /// World-space position.
        position: Vec3,
        /// `[a, b, c]`.
        attenuation: [f32; 3],
    },
    /// A light at infinity; `direction` is the way the light travels, so `L = -direction`.
    Directional {
        /// Direction of travel (need not be unit).
        direction: Vec3,
    },
    /// A point light restricted to a cone around `direction`.
    Spot {
        /// World-space position.
        position: Vec3,
        /// The cone's axis, the way the light travels.
        direction: Vec3,
        /// Half-angle of the cone, degrees, in [0, 90].
        cutoff: f32,
        /// Falloff exponent inside the cone.
        exponent: f32,
        /// `[a, b, c]`.
        attenuation: [f32; 3],
    },
}

/// A light with its diffuse (`Id`) and specular (`Is`) intensities per channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Light {
    /// Kind and geometry.
    pub kind: LightKind,
    /// `Id`, linear RGB, may exceed 1.
    pub diffuse: Vec3,
    /// `Is`, linear RGB, may exceed 1.
    pub specular: Vec3,
}

/// The lecture's material (slides 15-16): object colours `Oa, Od, Os`, coefficients `ka, kd,
/// ks` and exponent `n`, plus an emission `E`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// `Oa`.
    pub ambient_color: Vec3,
    /// `Od`.
    pub diffuse_color: Vec3,
    /// `Os`.
    pub specular_color: Vec3,
    /// `E`.
    pub emission: Vec3,
    /// Coefficient of ambient reflection.
    pub ka: f32,
    /// Coefficient of diffuse reflection.
    pub kd: f32,
    /// Coefficient of specular reflection.
    pub ks: f32,
    /// The specular exponent `n`.
    pub shininess: f32,
}

impl Default for Material {
    fn default() -> Self {
        Material::from_color(Vec3::splat(0.8))
    }
}

impl Material {
    /// A plastic-like material with `Oa = Od = color` and a white highlight.
    pub fn from_color(color: Vec3) -> Self {
        Material {
            ambient_color: color,
            diffuse_color: color,
            specular_color: Vec3::ONE,
            emission: Vec3::ZERO,
            ka: 0.1,
            kd: 0.7,
            ks: 0.5,
            shininess: 32.0,
        }
    }
}

/// Scale, then rotate (about x, then y, then z, degrees), then translate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// Per-axis scale.
    pub scale: Vec3,
    /// Rotation angles in degrees about x, then y, then z.
    pub rotate: Vec3,
    /// Translation.
    pub translate: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Transform {
            scale: Vec3::ONE,
            rotate: Vec3::ZERO,
            translate: Vec3::ZERO,
        }
    }
}

impl Transform {
    /// The model matrix, `world_from_model`.
    pub fn world_from_model(&self) -> Mat4 {
        let r = self.rotate * (std::f32::consts::PI / 180.0);
        // Rotating about x first, then y, then z is R = Rz * Ry * Rx (applied right to left).
        let rotation = Quat::from_euler(EulerRot::ZYX, r.z, r.y, r.x);
        Mat4::from_scale_rotation_translation(self.scale, rotation, self.translate)
    }
}

/// One mesh placed in the world with a material.
#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    /// The mesh, with its vertex normals already chosen.
    pub mesh: Arc<Mesh>,
    /// Its material.
    pub material: Material,
    /// Its model transform.
    pub transform: Transform,
}

/// Everything needed to render an image.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scene {
    /// The `[render]` settings.
    pub render: RenderSettings,
    /// The camera.
    pub camera: Camera,
    /// `Ia`, the one ambient light.
    pub ambient: Vec3,
    /// Any number of point, directional and spot lights.
    pub lights: Vec<Light>,
    /// The objects.
    pub objects: Vec<Object>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transform_scales_then_rotates_then_translates() {
        let t = Transform {
            scale: Vec3::new(2.0, 1.0, 1.0),
            rotate: Vec3::new(0.0, 90.0, 0.0),
            translate: Vec3::new(0.0, 0.0, 10.0),
        };
        // X scaled to 2X, rotated +90 about y to -2Z, then moved by +10Z.
        let p = t.world_from_model().transform_point3(Vec3::X);
        assert!((p - Vec3::new(0.0, 0.0, 8.0)).length() < 1e-5, "{p}");
    }

    #[test]
    fn rotation_order_is_x_then_y_then_z() {
        let t = Transform {
            rotate: Vec3::new(90.0, 90.0, 0.0),
            ..Transform::default()
        };
        // Y rotated about x by 90 becomes Z; Z rotated about y by 90 becomes X.
        let p = t.world_from_model().transform_point3(Vec3::Y);
        assert!((p - Vec3::X).length() < 1e-5, "{p}");
    }
}
