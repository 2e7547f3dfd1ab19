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
//! I_C = E_C + ka Oa_C C_C Ia_C
//!     + sum_i f_att_i spot_i ( kd Od_C C_C Id_iC max(0, N . L_i) + ks Os_C Is_iC max(0, R_i . V)^n )
//! ```
//!
//! where `C` is the surface's colour at the point: the mesh's vertex colour (interpolated, or
//! the mean of a triangle's three for flat shading), which multiplies `Oa` and `Od` and not
//! `Os`; a mesh without vertex colours has no `C` at all (see [`Tint`]: `()` leaves `Oa` and
//! `Od` as they are, at no cost).
//!
//! Names, all in eye space (after the model-view transform, slide 22), all unit vectors:
//! `n` the surface normal, `l` towards the light, `v` towards the eye, `r = 2 n (n . l) - l` the
//! mirror direction of `l` (slide 14), `h = normalize(l + v)` Blinn's half vector.

use crate::lanes::{Real, V3};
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
    illuminate_sample_tinted(p, n, material, (), ambient, lights, model, chosen)
}

/// [`illuminate_sample`] with surface colour `color` multiplying `Oa` and `Od`.
#[inline]
#[allow(clippy::too_many_arguments)] // The equation's inputs, as `illuminate_lanes` takes them.
pub fn illuminate_sample_tinted(
    p: Vec3,
    n: Vec3,
    material: &Material,
    color: impl Tint<f32>,
    ambient: Vec3,
    lights: &[EyeLight],
    model: &LightingModel,
    chosen: Option<usize>,
) -> Sample {
    let mut light = Vec3::ZERO;
    let terms = illuminate_tinted(p, n, material, color, ambient, lights, model, |i, d, s| {
        if Some(i) == chosen {
            light = d + s;
        }
    });
    Sample { terms, light }
}

/// `f_att = 1 / (a + b d + c d^2)` (slide 10). Not clamped, as in OpenGL.
#[inline]
pub fn attenuation(abc: [f32; 3], d: f32) -> f32 {
    attenuation_lanes(abc, d)
}

/// The mirror direction `R = 2 N (N . L) - L` (slide 14).
#[inline]
pub fn reflect(n: Vec3, l: Vec3) -> Vec3 {
    2.0 * n.dot(l) * n - l
}

/// The surface colour `C` that multiplies `Oa` and `Od` in [`illuminate_lanes`]: `()` for a
/// surface without one (the identity, which compiles to nothing), a colour per lane (`V3<R>`,
/// or `Vec3` for one lane) for a mesh with vertex colours.
pub trait Tint<R: Real>: Copy {
    /// `o` times this colour, channel by channel.
    fn tint(self, o: V3<R>) -> V3<R>;
}

impl<R: Real> Tint<R> for () {
    #[inline(always)]
    fn tint(self, o: V3<R>) -> V3<R> {
        o
    }
}

impl<R: Real> Tint<R> for V3<R> {
    #[inline(always)]
    fn tint(self, o: V3<R>) -> V3<R> {
        o * self
    }
}

impl Tint<f32> for Vec3 {
    #[inline(always)]
    fn tint(self, o: V3<f32>) -> V3<f32> {
        o * V3::from(self)
    }
}

/// A material with one value per lane (see [`crate::lanes`]).
#[derive(Debug, Clone, Copy)]
pub struct LaneMaterial<R> {
    /// `Oa`.
    pub ambient_color: V3<R>,
    /// `Od`.
    pub diffuse_color: V3<R>,
    /// `Os`.
    pub specular_color: V3<R>,
    /// `E`.
    pub emission: V3<R>,
    /// `ka`.
    pub ka: R,
    /// `kd`.
    pub kd: R,
    /// `ks`.
    pub ks: R,
    /// `n`.
    pub shininess: R,
}

impl From<&Material> for LaneMaterial<f32> {
    #[inline(always)]
    fn from(m: &Material) -> Self {
        LaneMaterial {
            ambient_color: m.ambient_color.into(),
            diffuse_color: m.diffuse_color.into(),
            specular_color: m.specular_color.into(),
            emission: m.emission.into(),
            ka: m.ka,
            kd: m.kd,
            ks: m.ks,
            shininess: m.shininess,
        }
    }
}

/// [`Terms`] with one value per lane.
#[derive(Debug, Clone, Copy)]
pub struct LaneTerms<R> {
    /// `E`.
    pub emission: V3<R>,
    /// `ka Oa Ia`.
    pub ambient: V3<R>,
    /// Sum of the lights' diffuse terms.
    pub diffuse: V3<R>,
    /// Sum of the lights' specular terms.
    pub specular: V3<R>,
}

impl<R: Real> LaneTerms<R> {
    /// `I = E + ambient + diffuse + specular`.
    #[inline(always)]
    pub fn total(&self) -> V3<R> {
        self.emission + self.ambient + self.diffuse + self.specular
    }
}

/// The equation, for one point per lane: eye-space points `p` with unit normals `n` and
/// surface colour `color` (`()` for none, see [`Tint`]).
///
/// This is the one implementation; [`illuminate_with`] is it with one lane. Branches are
/// written as per-lane selections so that every lane does the same operations; the only
/// branches skip, for a whole group, work whose result is exactly zero in every lane (a light
/// that lights none of them, `pow` where every lane's base is 0), so a lane's result never
/// depends on its neighbours. Material and light colours are finite and non-negative, as
/// `validate` ensures; vertex colours are finite (`Mesh`).
/// `per_light(i, diffuse, specular)` receives each light's two terms after attenuation.
#[inline(always)]
#[allow(clippy::too_many_arguments)] // The equation's inputs, each named as the slide names it.
pub fn illuminate_lanes<R: Real>(
    p: V3<R>,
    n: V3<R>,
    m: &LaneMaterial<R>,
    color: impl Tint<R>,
    ambient: Vec3,
    lights: &[EyeLight],
    model: &LightingModel,
    mut per_light: impl FnMut(usize, V3<R>, V3<R>),
) -> LaneTerms<R> {
    let one = R::splat(1.0);
    let zero = R::splat(0.0);
    // The viewer: towards the eye at the eye-space origin, or the +Z axis (slides 12-14, 25).
    let v = match model.viewer {
        Viewer::Local => (-p).normalize_or_zero(),
        Viewer::Infinite => V3::splat(Vec3::Z),
    };

    let n_dot_v = n.dot(v);
    // The surface's ambient and diffuse colours: Oa C and Od C (C the vertex colour).
    let oa = color.tint(m.ambient_color);
    let od = color.tint(m.diffuse_color);

    let mut terms = LaneTerms {
        emission: m.emission,
        // Ambient: I = Ia ka Oa C (slides 6 and 16).
        ambient: oa * m.ka * V3::splat(ambient),
        diffuse: V3::splat(Vec3::ZERO),
        specular: V3::splat(Vec3::ZERO),
    };

    for (i, light) in lights.iter().enumerate() {
        // l towards the light; f_att from the distance d (slide 10); the spot cone as in
        // OpenGL. `present` is 0 where the light sits exactly on the point (no direction).
        let (l, f_att, spot, present) = match light.geometry {
            EyeGeometry::Directional { l } => (V3::splat(l), one, one, one),
            EyeGeometry::Point {
                position,
                attenuation: abc,
            } => {
                let to_light = V3::splat(position) - p;
                let d = to_light.length();
                (to_light * (one / d), attenuation_lanes(abc, d), one, d)
            }
            EyeGeometry::Spot {
                position,
                axis,
                cos_cutoff,
                exponent,
                attenuation: abc,
            } => {
                let to_light = V3::splat(position) - p;
                let d = to_light.length();
                let l = to_light * (one / d);
                let cos_axis = (-l).dot(V3::splat(axis));
                let spot = R::where_ge(
                    cos_axis,
                    R::splat(cos_cutoff),
                    cos_axis.max(zero).powf(R::splat(exponent)),
                );
                (l, attenuation_lanes(abc, d), spot, d)
            }
        };

        // Diffuse: I = Ip kd Od C (N . L), none for light from behind (slides 8, 16). By the
        // contract the specular term is 0 there too, so `lit` masks both.
        let n_dot_l = n.dot(l);
        let lit = R::where_positive(present, n_dot_l);
        if !lit.any_positive() {
            // Unlit in every lane: both terms are exactly 0 (and adding +0 changes no sum,
            // which starts at +0 and only grows), so the rest is skipped.
            per_light(i, V3::splat(Vec3::ZERO), V3::splat(Vec3::ZERO));
            continue;
        }
        // The mask goes on the one factor per lane rather than on the three channels: the
        // same values, as colours are finite (`validate`, `Mesh`; a negative vertex colour
        // makes a masked lane -0, which adds to the sums as +0 does).
        let diffuse =
            od * V3::splat(light.diffuse) * R::where_positive(lit, f_att * spot * m.kd * n_dot_l);

        // Specular: I = Ip ks Os cos^n(alpha), cos(alpha) = R . V with R = 2 N (N . L) - L
        // (slides 13-14), or N . H with H = normalize(L + V) (Blinn 1977).
        let cos_alpha = match model.specular {
            // R . V = (2 N (N . L) - L) . V = 2 (N . L)(N . V) - L . V, with N . V once per
            // point rather than R once per light.
            SpecularModel::Phong => R::splat(2.0) * n_dot_l * n_dot_v - l.dot(v),
            SpecularModel::Blinn => n.dot((l + v).normalize_or_zero()),
        };
        let specular_att = if model.attenuate_specular { f_att } else { one };
        let x = cos_alpha.max(zero);
        let factor = specular_att * spot * m.ks;
        // `x^n` is exactly 0 where `x = 0` and `n >= 1`; where that holds in every lane, and
        // the factor is finite (f_att is infinite right at a light with a = b = 0, and
        // infinity times 0 would be NaN), the term is 0 and `pow`, the longest part of the
        // equation, is skipped.
        let skip = !x.any_positive()
            && !R::where_positive(one - m.shininess, one).any_positive()
            && factor.all_finite();
        let specular = if skip {
            V3::splat(Vec3::ZERO)
        } else {
            m.specular_color
                * V3::splat(light.specular)
                * R::where_positive(lit, factor * x.powf(m.shininess))
        };

        per_light(i, diffuse, specular);
        terms.diffuse = terms.diffuse + diffuse;
        terms.specular = terms.specular + specular;
    }
    terms
}

/// [`attenuation`] per lane.
#[inline(always)]
fn attenuation_lanes<R: Real>([a, b, c]: [f32; 3], d: R) -> R {
    R::splat(1.0) / (R::splat(a) + d * (R::splat(b) + d * R::splat(c)))
}

/// Evaluates the equation at eye-space point `p` with unit normal `n`: [`illuminate_lanes`]
/// with one lane.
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
    per_light: impl FnMut(usize, Vec3, Vec3),
) -> Terms {
    illuminate_tinted(p, n, material, (), ambient, lights, model, per_light)
}

/// [`illuminate_with`] with surface colour `color` (a vertex colour, `()` for none)
/// multiplying `Oa` and `Od`.
#[inline]
#[allow(clippy::too_many_arguments)] // The equation's inputs, as `illuminate_lanes` takes them.
pub fn illuminate_tinted(
    p: Vec3,
    n: Vec3,
    material: &Material,
    color: impl Tint<f32>,
    ambient: Vec3,
    lights: &[EyeLight],
    model: &LightingModel,
    mut per_light: impl FnMut(usize, Vec3, Vec3),
) -> Terms {
    let t = illuminate_lanes::<f32>(
        p.into(),
        n.into(),
        &material.into(),
        color,
        ambient,
        lights,
        model,
        |i, d, s| per_light(i, d.into(), s.into()),
    );
    Terms {
        emission: t.emission.into(),
        ambient: t.ambient.into(),
        diffuse: t.diffuse.into(),
        specular: t.specular.into(),
    }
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
