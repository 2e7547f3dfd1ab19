//! glTF materials mapped onto the lecture's equation (`docs/gltf-materials.md` gives the
//! reasoning):
//!
//! - metallic-roughness, with base colour `C` (`baseColorFactor`'s RGB, times the texture when
//!   textures are applied), metallic `m`, roughness `r` and `alpha = r^2`:
//!   `Oa = Od = C (1 - m + m alpha)`, `ka = kd = 1`; `Os = mix(0.04, C, m)`;
//!   `n = clamp(1 / (2 alpha^2) - 1/2, 1, 1000)` (the Blinn-Phong exponent `2 / alpha^2 - 2`
//!   that matches GGX's peak, divided by 4 for the lecture's Phong `R.V`); and
//!   `ks = (n + 2) / 2 (1 - m alpha)`, the energy-conserving Phong lobe, less the share of a
//!   rough metal's reflection that the diffuse term already carries.
//! - `KHR_materials_pbrSpecularGlossiness`: `Oa = Od = diffuseFactor`, `Os = specularFactor`,
//!   `n` as above with `r = 1 - glossinessFactor`, `ks = (n + 2) / 2`.
//! - `KHR_materials_unlit`: `E = C`, `ka = kd = ks = 0`.
//! - `E = emissiveFactor x KHR_materials_emissive_strength` otherwise.
//! - The base colour's texture (`baseColorTexture`, or `diffuseTexture`) is kept as
//!   [`TextureRef`]: a file, or the bytes of a data URI or buffer view. A texture that cannot
//!   be found is a warning, not an error.
//!
//! Non-finite or negative factors are taken as 0, metallic and roughness clamped to `[0, 1]`.

use super::{Ctx, data_uri, uri_path};
use crate::mesh_file::{FileMaterial, Files, TextureRef};
use gltf::json;
use litpipe::glam::Vec3;
use litpipe::scene::Material;

/// The specular colour of dielectrics (4% reflectance at normal incidence).
const DIELECTRIC_F0: f32 = 0.04;

fn clean(x: f32) -> f32 {
    if x.is_finite() { x.max(0.0) } else { 0.0 }
}

fn color(c: [f32; 4]) -> Vec3 {
    Vec3::new(clean(c[0]), clean(c[1]), clean(c[2]))
}

fn unit(x: f32, default: f32) -> f32 {
    if x.is_finite() {
        x.clamp(0.0, 1.0)
    } else {
        default
    }
}

/// The Phong exponent for roughness `r` (see the module's documentation).
pub(super) fn exponent(roughness: f32) -> f32 {
    let alpha = roughness * roughness;
    let alpha2 = (alpha * alpha).max(1e-6);
    (0.5 / alpha2 - 0.5).clamp(1.0, 1000.0)
}

/// The metallic-roughness rule.
pub(super) fn metallic_roughness(base: Vec3, metallic: f32, roughness: f32) -> Material {
    let (m, r) = (unit(metallic, 1.0), unit(roughness, 1.0));
    let alpha = r * r;
    let diffuse = base * (1.0 - m + m * alpha);
    let n = exponent(r);
    Material {
        ambient_color: diffuse,
        diffuse_color: diffuse,
        specular_color: Vec3::splat(DIELECTRIC_F0).lerp(base, m),
        emission: Vec3::ZERO,
        ka: 1.0,
        kd: 1.0,
        ks: (n + 2.0) / 2.0 * (1.0 - m * alpha),
        shininess: n,
    }
}

/// The `KHR_materials_pbrSpecularGlossiness` rule.
pub(super) fn specular_glossiness(diffuse: Vec3, specular: Vec3, glossiness: f32) -> Material {
    let n = exponent(1.0 - unit(glossiness, 1.0));
    Material {
        ambient_color: diffuse,
        diffuse_color: diffuse,
        specular_color: specular,
        emission: Vec3::ZERO,
        ka: 1.0,
        kd: 1.0,
        ks: (n + 2.0) / 2.0,
        shininess: n,
    }
}

/// The `KHR_materials_unlit` rule.
pub(super) fn unlit(base: Vec3) -> Material {
    Material {
        ambient_color: base,
        diffuse_color: base,
        specular_color: Vec3::ZERO,
        emission: base,
        ka: 0.0,
        kd: 0.0,
        ks: 0.0,
        shininess: 1.0,
    }
}

/// glTF's default material (white, metallic 1, roughness 1) under the rule. The reader does
/// not use it: a primitive without a material takes the caller's default, as in the other
/// formats (see `read`); the tests keep it to show what the rule makes of it.
#[cfg(test)]
pub(super) fn default_material() -> FileMaterial {
    FileMaterial {
        name: "default".to_string(),
        material: metallic_roughness(Vec3::ONE, 1.0, 1.0),
        texture: None,
    }
}

/// The texture a material's base colour takes.
fn base_texture(m: &json::Material) -> Option<&json::texture::Info> {
    m.extensions
        .as_ref()
        .and_then(|e| e.pbr_specular_glossiness.as_ref())
        .map_or(m.pbr_metallic_roughness.base_color_texture.as_ref(), |sg| {
            sg.diffuse_texture.as_ref()
        })
}

/// The image of a texture info, if every index on the way exists.
fn image<'a>(ctx: &Ctx<'a>, info: &json::texture::Info) -> Option<&'a json::Image> {
    let texture = ctx.root.textures.get(info.index.value())?;
    ctx.root.images.get(texture.source.value())
}

/// The buffers that the materials' base-colour images are in.
pub(super) fn image_buffers(ctx: &Ctx) -> Vec<usize> {
    let mut out: Vec<usize> = ctx
        .root
        .materials
        .iter()
        .filter_map(|m| image(ctx, base_texture(m)?)?.buffer_view)
        .filter_map(|v| ctx.root.buffer_views.get(v.value()))
        .map(|v| v.buffer.value())
        .filter(|&b| b < ctx.root.buffers.len())
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// Material `index` of the file in the equation, with its texture.
pub(super) fn convert(
    ctx: &Ctx,
    index: usize,
    m: &json::Material,
    buffers: &[&[u8]],
    have: &[bool],
    files: &dyn Files,
    warnings: &mut Vec<String>,
) -> FileMaterial {
    let ext = m.extensions.as_ref();
    let pbr = &m.pbr_metallic_roughness;
    let base = color(pbr.base_color_factor.0);
    let strength = ext
        .and_then(|e| e.emissive_strength.as_ref())
        .map_or(1.0, |s| clean(s.emissive_strength.0));
    let emission = color({
        let [r, g, b] = m.emissive_factor.0;
        [r, g, b, 1.0]
    }) * strength;
    let material = if ext.is_some_and(|e| e.unlit.is_some()) {
        unlit(base)
    } else if let Some(sg) = ext.and_then(|e| e.pbr_specular_glossiness.as_ref()) {
        let [r, g, b] = sg.specular_factor.0;
        Material {
            emission,
            ..specular_glossiness(
                color(sg.diffuse_factor.0),
                color([r, g, b, 1.0]),
                sg.glossiness_factor.0,
            )
        }
    } else {
        Material {
            emission,
            ..metallic_roughness(base, pbr.metallic_factor.0, pbr.roughness_factor.0)
        }
    };
    let texture = base_texture(m).and_then(|info| {
        texture(ctx, index, info, buffers, have, files)
            .map_err(|e| warnings.push(format!("{}: {e}", ctx.path.display())))
            .ok()
    });
    FileMaterial {
        name: m.name.clone().unwrap_or_default(),
        material,
        texture,
    }
}

/// Where the image of a texture is.
fn texture(
    ctx: &Ctx,
    material: usize,
    info: &json::texture::Info,
    buffers: &[&[u8]],
    have: &[bool],
    files: &dyn Files,
) -> Result<TextureRef, String> {
    use crate::error::escaped;
    let me = format!("materials[{material}]");
    let t = info.index.value();
    let Some(texture) = ctx.root.textures.get(t) else {
        return Err(format!(
            "{me}: texture {t} does not exist; the material has no texture"
        ));
    };
    let i = texture.source.value();
    let Some(image) = ctx.root.images.get(i) else {
        return Err(format!(
            "textures[{t}]: image {i} does not exist; {me} has no texture"
        ));
    };
    let mime = image.mime_type.as_ref().map(|m| m.0.clone());
    if let Some(uri) = &image.uri {
        return match data_uri(uri) {
            Some(Ok((uri_mime, data))) => Ok(TextureRef::Bytes {
                data,
                mime: uri_mime.or(mime),
            }),
            Some(Err(e)) => Err(format!(
                "images[{i}]: the data URI {e}; {me} has no texture"
            )),
            None => Ok(TextureRef::File(files.path(&uri_path(uri)))),
        };
    }
    let Some(v) = image.buffer_view else {
        return Err(format!(
            "images[{i}] has neither a uri nor a bufferView; {me} has no texture"
        ));
    };
    let v = v.value();
    let view = ctx.root.buffer_views.get(v).ok_or_else(|| {
        format!("images[{i}]: bufferView {v} does not exist; {me} has no texture")
    })?;
    let (start, len) = ctx.view_range(v, view).map_err(|e| e.message)?;
    let b = view.buffer.value();
    let data = have
        .get(b)
        .filter(|h| **h)
        .and_then(|_| buffers.get(b)?.get(start as usize..(start + len) as usize))
        .ok_or_else(|| {
            format!(
                "images[{i}]: buffer {b} is not available; {me} has no texture ({})",
                escaped(image.name.as_deref().unwrap_or(""))
            )
        })?;
    Ok(TextureRef::Bytes {
        data: data.to_vec(),
        mime,
    })
}
