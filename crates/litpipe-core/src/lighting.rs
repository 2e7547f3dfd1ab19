//! The illumination equation: ambient + diffuse + specular, per RGB channel.
//!
//! This is the only place where light meets surface. It is the lecture's slide 16,
//!
//! ```text
//! I_C = O_aC I_aC + f_att O_dC I_dC (N . L) + O_sC I_sC (R . V)^n        (slide 16)
//! ```
//!
//! with the coefficients `k_a, k_d, k_s` of slide 16's first form kept as scalars, summed over
//! the lights (slide 17), plus an emission term and spot lights as in OpenGL:
//!
//! ```text
//! I_C = E_C + ka Oa_C Ia_C
//!     + sum_i f_att_i spot_i ( kd Od_C Id_iC max(0, N . L_i) + ks Os_C Is_iC max(0, R_i . V)^n )
//! ```
//!
//! Names, all in eye space (after the model-view transform, slide 22), all unit vectors:
//! `n` the surface normal, `l` towards the light, `v` towards the eye, `r = 2 n (n . l) - l` the
//! mirror direction of `l` (slide 14), `h = normalize(l + v)` Blinn's half vector.

use crate::scene::{LightKind, Material, SpecularModel, Viewer};
use glam::{Mat4, Vec3};

/// A light moved into eye space, ready for [`illuminate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EyeLight {
    /// Geometry in eye space.
    pub geometry: EyeGeometry,
    /// `Id`.
    pub diffuse: Vec3,
    /// `Is`.
    pub specular: Vec3,
}

/// A light's geometry in eye space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EyeGeometry {
    /// A light at infinity; `l` is the unit vector towards it, the same at every point.
    Directional {
        /// Unit vector towards the light.
        l: Vec3,
    },
    /// A point light (a spot light with `cos_cutoff = -1`, `exponent = 0` behaves the same).
    Point {
        /// Eye-space position.
        position: Vec3,
        /// `[a, b, c]` of `f_att = 1 / (a + b d + c d^2)`.
        attenuation: [f32; 3],
    },
    /// A spot light.
    Spot {
        /// Eye-space position.
        position: Vec3,
        /// Unit axis of the cone, the way the light travels (`D`).
        axis: Vec3,
        /// Cosine of the cone's half-angle.
        cos_cutoff: f32,
        /// Falloff exponent.
        exponent: f32,
        /// `[a, b, c]`.
        attenuation: [f32; 3],
    },
}

impl EyeLight {
    /// Moves a world-space light into eye space with the view matrix.
    pub fn from_world(light: &crate::scene::Light, eye_from_world: &Mat4) -> Self {
        let geometry = match light.kind {
            LightKind::Directional { direction } => EyeGeometry::Directional {
                l: -eye_from_world
                    .transform_vector3(direction)
                    .normalize_or_zero(),
            },
            LightKind::Point {
                position,
                attenuation,
            } => EyeGeometry::Point {
                position: eye_from_world.transform_point3(position),
                attenuation,
            },
            LightKind::Spot {
                position,
                direction,
                cutoff,
                exponent,
                attenuation,
            } => EyeGeometry::Spot {
                position: eye_from_world.transform_point3(position),
                axis: eye_from_world
                    .transform_vector3(direction)
                    .normalize_or_zero(),
                cos_cutoff: cutoff.to_radians().cos(),
                exponent,
                attenuation,
            },
        };
        EyeLight {
            geometry,
            diffuse: light.diffuse,
            specular: light.specular,
        }
    }
}

/// The options of the equation that do not belong to a material or a light.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightingModel {
    /// `(R . V)^n` or `(N . H)^n`.
    pub specular: SpecularModel,
    /// Local or infinite viewer.
    pub viewer: Viewer,
    /// Whether `f_att` also scales the specular term (Foley and van Dam, OpenGL) or only the
    /// diffuse term (the lecture's slide 10 and 16, literally).
    pub attenuate_specular: bool,
}

/// The equation's terms at one point, unclamped. Their sum is the intensity.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Terms {
    /// `E`.
    pub emission: Vec3,
    /// `ka Oa Ia`.
    pub ambient: Vec3,
    /// The sum of every light's diffuse term.
    pub diffuse: Vec3,
    /// The sum of every light's specular term.
    pub specular: Vec3,
}

impl Terms {
    /// `I = E + ambient + diffuse + specular`.
    #[inline]
    pub fn total(&self) -> Vec3 {
        self.emission + self.ambient + self.diffuse + self.specular
    }
}

/// The equation's terms at one point plus the contribution of one chosen light, for arbitrary
/// output variables. Linear in every part, so it interpolates like a colour.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// The four terms.
    pub terms: Terms,
    /// The diffuse plus specular contribution of the chosen light.
    pub light: Vec3,
}

impl Sample {
    /// `w.x a + w.y b + w.z c`, part by part.
    #[inline]
    pub fn blend(w: Vec3, a: &Sample, b: &Sample, c: &Sample) -> Sample {
        let mix = |f: fn(&Sample) -> Vec3| w.x * f(a) + w.y * f(b) + w.z * f(c);
        Sample {
            terms: Terms {
                emission: mix(|s| s.terms.emission),
                ambient: mix(|s| s.terms.ambient),
                diffuse: mix(|s| s.terms.diffuse),
                specular: mix(|s| s.terms.specular),
            },
            light: mix(|s| s.light),
        }
    }
}

/// Evaluates the equation and keeps its terms and the contribution of light `chosen`.
#[inline]
pub fn illuminate_sample(
    p: Vec3,
    n: Vec3,
    material: &Material,
    ambient: Vec3,
    lights: &[EyeLight],
    model: &LightingModel,
    chosen: Option<usize>,
) -> Sample {
    let mut light = Vec3::ZERO;
    let terms = illuminate_with(p, n, material, ambient, lights, model, |i, d, s| {
        if Some(i) == chosen {
            light = d + s;
        }
    });
    Sample { terms, light }
}

/// `f_att = 1 / (a + b d + c d^2)` (slide 10). Not clamped, as in OpenGL.
#[inline]
pub fn attenuation([a, b, c]: [f32; 3], d: f32) -> f32 {
    1.0 / (a + d * (b + d * c))
}

/// The mirror direction `R = 2 N (N . L) - L` (slide 14).
#[inline]
pub fn reflect(n: Vec3, l: Vec3) -> Vec3 {
    2.0 * n.dot(l) * n - l
}

/// Evaluates the equation at eye-space point `p` with unit normal `n`.
///
/// `per_light(i, diffuse, specular)` receives each light's two terms after attenuation, for
/// arbitrary output variables; pass `|_, _, _| {}` when they are not needed (it inlines away).
#[inline]
pub fn illuminate_with(
    p: Vec3,
    n: Vec3,
    material: &Material,
    ambient: Vec3,
    lights: &[EyeLight],
    model: &LightingModel,
    mut per_light: impl FnMut(usize, Vec3, Vec3),
) -> Terms {
    // The viewer: towards the eye at the eye-space origin, or the +Z axis (slides 12-14, 25).
    let v = match model.viewer {
        Viewer::Local => (-p).normalize_or_zero(),
        Viewer::Infinite => Vec3::Z,
    };

    let mut terms = Terms {
        emission: material.emission,
        // Ambient: I = Ia ka Oa (slides 6 and 16).
        ambient: material.ka * material.ambient_color * ambient,
        diffuse: Vec3::ZERO,
        specular: Vec3::ZERO,
    };

    for (i, light) in lights.iter().enumerate() {
        // l towards the light; f_att from the distance d (slide 10); spot cone as in OpenGL.
        let (l, f_att, spot) = match light.geometry {
            EyeGeometry::Directional { l } => (l, 1.0, 1.0),
            EyeGeometry::Point {
                position,
                attenuation: abc,
            } => {
                let to_light = position - p;
                let d = to_light.length();
                (to_light / d, attenuation(abc, d), 1.0)
            }
            EyeGeometry::Spot {
                position,
                axis,
                cos_cutoff,
                exponent,
                attenuation: abc,
            } => {
                let to_light = position - p;
                let d = to_light.length();
                let l = to_light / d;
                let cos_axis = (-l).dot(axis);
                let spot = if cos_axis >= cos_cutoff {
                    cos_axis.max(0.0).powf(exponent)
                } else {
                    0.0
                };
                (l, attenuation(abc, d), spot)
            }
        };
        if !l.is_finite() {
            // The light sits exactly on the surface point: no direction, no light.
            per_light(i, Vec3::ZERO, Vec3::ZERO);
            continue;
        }

        // Diffuse: I = Ip kd Od (N . L), clamped at 0 for light from behind (slides 8, 16).
        let n_dot_l = n.dot(l);
        if n_dot_l <= 0.0 {
            // No diffuse and, by the contract, no specular from a light behind the surface.
            per_light(i, Vec3::ZERO, Vec3::ZERO);
            continue;
        }
        let diffuse =
            (f_att * spot * material.kd * n_dot_l) * material.diffuse_color * light.diffuse;

        // Specular: I = Ip ks Os cos^n(alpha), cos(alpha) = R . V (slides 13-14), or N . H.
        let cos_alpha = match model.specular {
            SpecularModel::Phong => reflect(n, l).dot(v),
            SpecularModel::Blinn => n.dot((l + v).normalize_or_zero()),
        };
        let specular_att = if model.attenuate_specular { f_att } else { 1.0 };
        let specular =
            (specular_att * spot * material.ks * cos_alpha.max(0.0).powf(material.shininess))
                * material.specular_color
                * light.specular;

        per_light(i, diffuse, specular);
        terms.diffuse += diffuse;
        terms.specular += specular;
    }
    terms
}

/// Evaluates the equation at eye-space point `p` with unit normal `n` and returns the unclamped
/// intensity per channel.
#[inline]
pub fn illuminate(
    p: Vec3,
    n: Vec3,
    material: &Material,
    ambient: Vec3,
    lights: &[EyeLight],
    model: &LightingModel,
) -> Vec3 {
    illuminate_with(p, n, material, ambient, lights, model, |_, _, _| {}).total()
}
