//! Scene files: TOML in the scene contract's format (`SCENE-FORMAT.md`), read into a
//! [`litpipe::Scene`].
//!
//! Parsing is strict: an unknown key, a wrong type, a value out of range, NaN or infinity, a
//! missing material or mesh file are errors that name the file, the line and the column, and
//! unknown keys and names come with the nearest valid one as a suggestion.

use crate::error::{ErrorKind, LoadError};
use crate::mesh_file;
use litpipe::Mesh;
use litpipe::glam::Vec3;
use litpipe::normals::{self, NormalMode};
use litpipe::primitives::Primitive;
use litpipe::scene::*;
use serde::Deserialize;
use std::collections::{BTreeMap, HashMap};
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

// ---------------------------------------------------------------------------------------------
// The file's shape, as serde reads it.

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawScene {
    #[serde(default)]
    render: RawRender,
    #[serde(default)]
    camera: RawCamera,
    #[serde(default)]
    ambient: RawAmbient,
    #[serde(default)]
    lights: Vec<Spanned<RawLight>>,
    #[serde(default)]
    materials: BTreeMap<String, Spanned<RawMaterial>>,
    #[serde(default)]
    objects: Vec<Spanned<RawObject>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawRender {
    width: Option<Spanned<i64>>,
    height: Option<Spanned<i64>>,
    shading: Option<ShadingName>,
    background: Option<Spanned<[f32; 3]>>,
    cull: Option<CullName>,
    two_sided: Option<bool>,
    interpolation: Option<InterpolationName>,
    specular: Option<SpecularName>,
    viewer: Option<ViewerName>,
    encoding: Option<EncodingName>,
    attenuate_specular: Option<bool>,
    samples: Option<Spanned<i64>>,
    alpha: Option<bool>,
}

/// Enum names as they appear in files.
macro_rules! names {
    ($raw:ident => $core:ident { $($text:literal => $variant:ident),* $(,)? }) => {
        #[derive(Deserialize, Clone, Copy)]
        enum $raw { $(#[serde(rename = $text)] $variant),* }
        impl From<$raw> for $core {
            fn from(r: $raw) -> $core { match r { $($raw::$variant => $core::$variant),* } }
        }
    };
}
names!(ShadingName => Shading { "flat" => Flat, "gouraud" => Gouraud, "phong" => Phong });
names!(CullName => Cull { "back" => Back, "front" => Front, "none" => None });
names!(InterpolationName => Interpolation { "perspective" => Perspective, "screen" => Screen });
names!(SpecularName => SpecularModel { "phong" => Phong, "blinn" => Blinn });
names!(ViewerName => Viewer { "local" => Local, "infinite" => Infinite });
names!(EncodingName => Encoding { "linear" => Linear, "srgb" => Srgb });
names!(NormalsName => NormalMode {
    "average" => Average, "area" => Area, "angle" => Angle, "face" => Face, "file" => File,
});

#[derive(Deserialize, Clone, Copy, PartialEq)]
enum ProjectionName {
    #[serde(rename = "perspective")]
    Perspective,
    #[serde(rename = "orthographic")]
    Orthographic,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawCamera {
    eye: Option<[f32; 3]>,
    target: Option<[f32; 3]>,
    up: Option<[f32; 3]>,
    projection: Option<ProjectionName>,
    fov_y: Option<f32>,
    height: Option<f32>,
    near: Option<f32>,
    far: Option<f32>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawAmbient {
    intensity: Option<[f32; 3]>,
}

#[derive(Deserialize, Clone, Copy, PartialEq)]
enum LightKindName {
    #[serde(rename = "point")]
    Point,
    #[serde(rename = "directional")]
    Directional,
    #[serde(rename = "spot")]
    Spot,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLight {
    kind: LightKindName,
    position: Option<[f32; 3]>,
    direction: Option<[f32; 3]>,
    intensity: Option<[f32; 3]>,
    diffuse: Option<[f32; 3]>,
    specular: Option<[f32; 3]>,
    attenuation: Option<[f32; 3]>,
    cutoff: Option<f32>,
    exponent: Option<f32>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawMaterial {
    color: Option<[f32; 3]>,
    ambient_color: Option<[f32; 3]>,
    diffuse_color: Option<[f32; 3]>,
    specular_color: Option<[f32; 3]>,
    emission: Option<[f32; 3]>,
    ka: Option<f32>,
    kd: Option<f32>,
    ks: Option<f32>,
    shininess: Option<f32>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(untagged)]
enum RawScale {
    Uniform(f32),
    Axes([f32; 3]),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawObject {
    mesh: Spanned<String>,
    material: Option<Spanned<String>>,
    translate: Option<[f32; 3]>,
    rotate: Option<[f32; 3]>,
    scale: Option<RawScale>,
    normals: Option<NormalsName>,
    /// litpipe's extension: split vertex normals at edges sharper than this many degrees.
    crease_angle: Option<Spanned<f32>>,
    // Primitive parameters; which apply depends on the primitive.
    radius: Option<Spanned<f64>>,
    segments: Option<Spanned<f64>>,
    rings: Option<Spanned<f64>>,
    subdivisions: Option<Spanned<f64>>,
    size: Option<Spanned<f64>>,
    height: Option<Spanned<f64>>,
    caps: Option<Spanned<bool>>,
    tube_radius: Option<Spanned<f64>>,
    tube_segments: Option<Spanned<f64>>,
    tessellation: Option<Spanned<f64>>,
}

// ---------------------------------------------------------------------------------------------
// Reading.

/// Reads and checks the scene file at `path`.
pub fn load(path: &Path) -> Result<Scene, LoadError> {
    let source = std::fs::read_to_string(path).map_err(|e| LoadError::io(path, &e))?;
    let base = path.parent().unwrap_or(Path::new("")).to_path_buf();
    parse(&source, path, &base)
}

/// Parses scene TOML `source`; `file` names it in errors and `base` is the folder mesh paths
/// are relative to.
pub fn parse(source: &str, file: &Path, base: &Path) -> Result<Scene, LoadError> {
    parse_with_warnings(source, file, base).map(|(scene, _)| scene)
}

/// Reads and checks the scene file at `path`, with the warnings its mesh files gave (such as
/// a missing `.mtl` file), one line each.
pub fn load_with_warnings(path: &Path) -> Result<(Scene, Vec<String>), LoadError> {
    let source = std::fs::read_to_string(path).map_err(|e| LoadError::io(path, &e))?;
    let base = path.parent().unwrap_or(Path::new("")).to_path_buf();
    parse_with_warnings(&source, path, &base)
}

/// [`parse`], with the warnings the scene's mesh files gave.
pub fn parse_with_warnings(
    source: &str,
    file: &Path,
    base: &Path,
) -> Result<(Scene, Vec<String>), LoadError> {
    parse_detailed(source, file, base).map(|p| (p.scene, p.warnings))
}

/// A scene file read, with what became of each of its `[[objects]]` entries: what a caller
/// that rebuilds the file's objects (the Python package) needs beyond the core scene.
#[derive(Debug, Clone)]
pub struct Parsed {
    /// The scene, as [`parse`] returns it.
    pub scene: Scene,
    /// What the scene's mesh files warned of, one line each.
    pub warnings: Vec<String>,
    /// One entry per `[[objects]]` entry of the file, in order.
    pub sources: Vec<ObjectSource>,
}

/// What one `[[objects]]` entry became.
#[derive(Debug, Clone)]
pub struct ObjectSource {
    /// Its objects in [`Parsed::scene`]'s `objects`: one, or one per material of its mesh
    /// file ([`mesh_file::MeshFile::objects`]).
    pub objects: Range<usize>,
    /// The mesh file it names, as read; None for a primitive.
    pub file: Option<Arc<mesh_file::MeshFile>>,
}

/// [`parse_with_warnings`], with what became of each `[[objects]]` entry.
pub fn parse_detailed(source: &str, file: &Path, base: &Path) -> Result<Parsed, LoadError> {
    parse_from(source, file, MeshSource::Dir(base))
}

/// [`parse_detailed`] with the mesh files read from `files` instead of a folder: a scene's
/// `mesh = NAME` and the files its mesh files name (an OBJ's `.mtl`, a glTF's buffers) are
/// looked up by `files` alone, so nothing outside it is ever opened (the service's posted
/// scenes, which may name only the parts posted with them).
pub fn parse_in(
    source: &str,
    file: &Path,
    files: &dyn mesh_file::Files,
) -> Result<Parsed, LoadError> {
    parse_from(source, file, MeshSource::Files(files))
}

/// Where a scene's mesh files are read from.
#[derive(Clone, Copy)]
enum MeshSource<'a> {
    /// A folder on disk: paths are relative to it.
    Dir(&'a Path),
    /// Named files, and nothing else.
    Files(&'a dyn mesh_file::Files),
}

fn parse_from(source: &str, file: &Path, base: MeshSource) -> Result<Parsed, LoadError> {
    let doc = DeTable::parse(source).ok();
    let raw: RawScene =
        toml::from_str(source).map_err(|e| toml_error(file, source, doc.as_ref(), &e))?;
    let cx = Cx {
        file,
        source,
        doc: doc.as_ref(),
        warnings: Default::default(),
    };
    let (scene, sources) = resolve(raw, &cx, base)?;
    litpipe::validate::scene(&scene)
        .map_err(|e| cx.at_path(&cx.key_in_file(&e.path), &e.message))?;
    Ok(Parsed {
        scene,
        warnings: cx.warnings.into_inner(),
        sources,
    })
}

/// Error context: the file and its parsed document, to turn key paths into positions.
struct Cx<'a> {
    file: &'a Path,
    source: &'a str,
    doc: Option<&'a Spanned<DeTable<'a>>>,
    /// What the mesh files read so far warned of.
    warnings: std::cell::RefCell<Vec<String>>,
}

impl Cx<'_> {
    /// The key the file wrote for the value at `path`: a light's `diffuse` and `specular`
    /// come from its `intensity` when the file does not give them.
    fn key_in_file(&self, path: &str) -> String {
        for own in [".diffuse", ".specular"] {
            if let Some(light) = path.strip_suffix(own)
                && light.starts_with("lights[")
            {
                let table = self.doc.and_then(|d| locate(d, light));
                let has_own = self.doc.and_then(|d| locate(d, path)) != table;
                if !has_own {
                    return format!("{light}.intensity");
                }
            }
        }
        path.to_string()
    }

    fn at_span(&self, span: Range<usize>, message: impl Into<String>) -> LoadError {
        LoadError::at(
            self.file,
            self.source,
            Some(span.start),
            ErrorKind::Invalid,
            message,
        )
    }

    /// An error at the value named by `path` (`render.width`, `lights[1].cutoff`), or at the
    /// nearest enclosing value that exists in the file.
    fn at_path(&self, path: &str, message: &str) -> LoadError {
        let offset = self.doc.and_then(|d| locate(d, path)).map(|r| r.start);
        LoadError::at(
            self.file,
            self.source,
            offset,
            ErrorKind::Invalid,
            format!("{path}: {message}"),
        )
    }
}

/// The span of the value at `path`, or of the deepest part of the path that is present.
fn locate(doc: &Spanned<DeTable<'_>>, path: &str) -> Option<Range<usize>> {
    let mut node: Option<&Spanned<DeValue<'_>>> = None;
    let mut best = None;
    for part in path.split('.') {
        let (key, index) = match part.split_once('[') {
            Some((k, rest)) => (k, rest.trim_end_matches(']').parse::<usize>().ok()),
            None => (part, None),
        };
        let next = match node {
            None => doc.get_ref().get(key),
            Some(n) => n.get_ref().get(key),
        };
        let Some(mut node_now) = next else { break };
        best = Some(node_now.span());
        if let Some(i) = index {
            let Some(next) = node_now.get_ref().get(i) else {
                break;
            };
            node_now = next;
            best = Some(node_now.span());
        }
        node = Some(node_now);
    }
    best
}

/// Turns a TOML or serde error into one line with a position, and suggests the nearest key
/// or name for unknown ones.
fn toml_error(
    file: &Path,
    source: &str,
    doc: Option<&Spanned<DeTable<'_>>>,
    e: &toml::de::Error,
) -> LoadError {
    let message = e.message().trim().replace('\n', " ");
    // serde names the Rust type it wanted; a user wrote TOML.
    let message = message
        .replace("expected i64", "expected an integer")
        .replace("expected f32", "expected a number")
        .replace("expected f64", "expected a number")
        .replace("expected a boolean", "expected true or false");
    let kind = if message.starts_with("invalid type") {
        ErrorKind::Type
    } else {
        ErrorKind::Invalid
    };
    let message = suggest(&message).unwrap_or(message);
    let message = message.replace(
        "data did not match any variant of untagged enum RawScale",
        "scale must be a number or an array of three numbers",
    );
    // A wrong value is named by its key (`render.width: invalid type ...`); an unknown key
    // names itself.
    let key = match (doc, e.span()) {
        (Some(doc), Some(span)) if kind == ErrorKind::Type || !message.starts_with("unknown") => {
            key_at(doc.get_ref(), span.start, "")
        }
        _ => None,
    };
    let message = match key {
        Some(key) if !message.starts_with(&key) => format!("{key}: {message}"),
        _ => message,
    };
    LoadError::at(file, source, e.span().map(|s| s.start), kind, message)
}

/// The dotted key path (`render.width`, `lights[1].position`) of the innermost value of
/// `table` whose span holds byte `offset`.
fn key_at(table: &DeTable<'_>, offset: usize, prefix: &str) -> Option<String> {
    for (key, value) in table {
        let path = if prefix.is_empty() {
            key.get_ref().to_string()
        } else {
            format!("{prefix}.{}", key.get_ref())
        };
        if let Some(found) = value_key_at(value, offset, &path) {
            return Some(found);
        }
    }
    None
}

fn value_key_at(value: &Spanned<DeValue<'_>>, offset: usize, path: &str) -> Option<String> {
    // A table's or an array of tables' own span need not cover its members (`[render]` and
    // `[[lights]]` headers), so their members are looked at first.
    let inner = match value.get_ref() {
        DeValue::Table(t) => key_at(t, offset, path),
        DeValue::Array(items) => {
            items
                .iter()
                .enumerate()
                .find_map(|(i, item)| match item.get_ref() {
                    DeValue::Table(_) => value_key_at(item, offset, &format!("{path}[{i}]")),
                    _ => None,
                })
        }
        _ => None,
    };
    inner.or_else(|| value.span().contains(&offset).then(|| path.to_string()))
}

/// "unknown field `widht`, expected one of `width`, ..." becomes
/// "unknown key `widht`; did you mean `width`? (expected one of ...)".
fn suggest(message: &str) -> Option<String> {
    let (what, rest) = if let Some(r) = message.strip_prefix("unknown field `") {
        ("key", r)
    } else if let Some(r) = message.strip_prefix("unknown variant `") {
        ("value", r)
    } else {
        return None;
    };
    let (bad, rest) = rest.split_once('`')?;
    let candidates: Vec<&str> = rest.split('`').skip(1).step_by(2).collect();
    let expected = candidates
        .iter()
        .map(|c| format!("`{c}`"))
        .collect::<Vec<_>>()
        .join(", ");
    let nearest = nearest(bad, &candidates);
    Some(match nearest {
        Some(n) => {
            format!("unknown {what} `{bad}`; did you mean `{n}`? (expected one of {expected})")
        }
        None => format!("unknown {what} `{bad}` (expected one of {expected})"),
    })
}

/// The candidate closest to `word`, if it is close enough to be a plausible typo.
pub(crate) fn nearest<'a>(word: &str, candidates: &[&'a str]) -> Option<&'a str> {
    candidates
        .iter()
        .map(|c| (strsim::damerau_levenshtein(&word.to_lowercase(), c), *c))
        .filter(|(d, c)| *d <= (c.len().max(word.len()) / 3).max(2))
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

fn v3(a: [f32; 3]) -> Vec3 {
    Vec3::from_array(a)
}

fn resolve(
    raw: RawScene,
    cx: &Cx,
    base: MeshSource,
) -> Result<(Scene, Vec<ObjectSource>), LoadError> {
    let defaults = RenderSettings::default();
    let r = raw.render;
    let side = |v: Option<Spanned<i64>>, default: u32, name: &str| -> Result<u32, LoadError> {
        match v {
            None => Ok(default),
            Some(s) => {
                let n = *s.get_ref();
                if (1..=MAX_IMAGE_SIDE as i64).contains(&n) {
                    Ok(n as u32)
                } else {
                    Err(cx.at_span(
                        s.span(),
                        format!("render.{name} must be in 1..={MAX_IMAGE_SIDE}, got {n}"),
                    ))
                }
            }
        }
    };
    let samples = match r.samples {
        None => defaults.samples,
        Some(s) => {
            let n = *s.get_ref();
            match u32::try_from(n) {
                Ok(n) if litpipe::scene::SAMPLE_COUNTS.contains(&n) => n,
                _ => {
                    return Err(cx.at_span(
                        s.span(),
                        format!("render.samples must be 1, 2, 4, 8 or 16, got {n}"),
                    ));
                }
            }
        }
    };
    let render = RenderSettings {
        width: side(r.width, defaults.width, "width")?,
        height: side(r.height, defaults.height, "height")?,
        shading: r.shading.map_or(defaults.shading, Into::into),
        background: r
            .background
            .map_or(defaults.background, |b| v3(*b.get_ref())),
        cull: r.cull.map_or(defaults.cull, Into::into),
        two_sided: r.two_sided.unwrap_or(defaults.two_sided),
        interpolation: r.interpolation.map_or(defaults.interpolation, Into::into),
        specular: r.specular.map_or(defaults.specular, Into::into),
        viewer: r.viewer.map_or(defaults.viewer, Into::into),
        encoding: r.encoding.map_or(defaults.encoding, Into::into),
        attenuate_specular: r.attenuate_specular.unwrap_or(defaults.attenuate_specular),
        samples,
        alpha: r.alpha.unwrap_or(defaults.alpha),
    };

    let c = raw.camera;
    let cam_default = Camera::default();
    let projection = match c.projection.unwrap_or(ProjectionName::Perspective) {
        ProjectionName::Perspective => {
            if c.height.is_some() {
                return Err(cx.at_path(
                    "camera.height",
                    "applies to orthographic cameras only; a perspective camera takes fov_y",
                ));
            }
            Projection::Perspective {
                fov_y: c.fov_y.unwrap_or(45.0),
            }
        }
        ProjectionName::Orthographic => {
            if c.fov_y.is_some() {
                return Err(cx.at_path(
                    "camera.fov_y",
                    "applies to perspective cameras only; an orthographic camera takes height",
                ));
            }
            Projection::Orthographic {
                height: c.height.unwrap_or(2.0),
            }
        }
    };
    let camera = Camera {
        eye: c.eye.map_or(cam_default.eye, v3),
        target: c.target.map_or(cam_default.target, v3),
        up: c.up.map_or(cam_default.up, v3),
        projection,
        near: c.near.unwrap_or(cam_default.near),
        far: c.far.unwrap_or(cam_default.far),
    };

    let mut lights = Vec::with_capacity(raw.lights.len());
    for (i, spanned) in raw.lights.iter().enumerate() {
        lights.push(resolve_light(i, spanned, cx)?);
    }

    let mut materials = HashMap::new();
    for (name, m) in &raw.materials {
        materials.insert(name.as_str(), resolve_material(m.get_ref()));
    }

    let mut meshes: HashMap<(String, String), ObjectMesh> = HashMap::new();
    let mut objects = Vec::with_capacity(raw.objects.len());
    let mut sources = Vec::with_capacity(raw.objects.len());
    for (i, spanned) in raw.objects.iter().enumerate() {
        let o = spanned.get_ref();
        let material = match &o.material {
            None => None,
            Some(name) => match materials.get(name.get_ref().as_str()) {
                Some(m) => Some(*m),
                None => {
                    let known: Vec<&str> = materials.keys().copied().collect();
                    let hint = match nearest(name.get_ref(), &known) {
                        Some(n) => format!("; did you mean \"{n}\"?"),
                        None if known.is_empty() => "; the file defines no [materials]".to_string(),
                        None => format!("; the file defines: {}", known.join(", ")),
                    };
                    return Err(cx.at_span(
                        name.span(),
                        format!(
                            "objects[{i}]: unknown material \"{}\"{hint}",
                            name.get_ref()
                        ),
                    ));
                }
            },
        };
        let (mesh, file) = object_mesh(i, o, cx, base, &mut meshes)?;
        let scale = match o.scale {
            None => Vec3::ONE,
            Some(RawScale::Uniform(s)) => Vec3::splat(s),
            Some(RawScale::Axes(a)) => v3(a),
        };
        let transform = Transform {
            scale,
            rotate: o.rotate.map_or(Vec3::ZERO, v3),
            translate: o.translate.map_or(Vec3::ZERO, v3),
        };
        let first = objects.len();
        match &file {
            // A mesh file's own materials, one object per material, unless `material` names
            // one for all of it.
            Some(file) => {
                objects.extend(file.objects(mesh, transform, material, Material::default()))
            }
            None => objects.push(Object {
                mesh,
                material: material.unwrap_or_default(),
                transform,
            }),
        }
        sources.push(ObjectSource {
            objects: first..objects.len(),
            file,
        });
    }
    // Material values are checked here, under their own names, before objects use them.
    for (name, m) in &raw.materials {
        let material = materials[name.as_str()];
        check_material(name, &material)
            .map_err(|(field, msg)| cx.at_path(&format!("materials.{name}.{field}"), &msg))
            .map_err(|e| LoadError {
                location: e
                    .location
                    .or(Some(crate::error::line_column(cx.source, m.span().start))),
                ..e
            })?;
    }

    let scene = Scene {
        render,
        camera,
        ambient: raw.ambient.intensity.map_or(Scene::default().ambient, v3),
        lights,
        objects,
    };
    Ok((scene, sources))
}

fn check_material(_name: &str, m: &Material) -> Result<(), (String, String)> {
    for (field, v) in [
        ("color", m.diffuse_color),
        ("ambient_color", m.ambient_color),
        ("specular_color", m.specular_color),
        ("emission", m.emission),
    ] {
        if !v.is_finite() || v.min_element() < 0.0 {
            return Err((
                field.into(),
                format!("must be finite and non-negative, got {:?}", v.to_array()),
            ));
        }
    }
    for (field, v) in [
        ("ka", m.ka),
        ("kd", m.kd),
        ("ks", m.ks),
        ("shininess", m.shininess),
    ] {
        if !v.is_finite() || v < 0.0 {
            return Err((
                field.into(),
                format!("must be a finite number >= 0, got {v}"),
            ));
        }
    }
    Ok(())
}

fn resolve_material(m: &RawMaterial) -> Material {
    let base = Material::default();
    let color = m.color.map(v3);
    Material {
        ambient_color: m
            .ambient_color
            .map(v3)
            .or(color)
            .unwrap_or(base.ambient_color),
        diffuse_color: m
            .diffuse_color
            .map(v3)
            .or(color)
            .unwrap_or(base.diffuse_color),
        specular_color: m.specular_color.map_or(base.specular_color, v3),
        emission: m.emission.map_or(base.emission, v3),
        ka: m.ka.unwrap_or(base.ka),
        kd: m.kd.unwrap_or(base.kd),
        ks: m.ks.unwrap_or(base.ks),
        shininess: m.shininess.unwrap_or(base.shininess),
    }
}

fn resolve_light(i: usize, spanned: &Spanned<RawLight>, cx: &Cx) -> Result<Light, LoadError> {
    let l = spanned.get_ref();
    let path = |f: &str| format!("lights[{i}].{f}");
    let missing = |f: &str, kind: &str| {
        cx.at_span(
            spanned.span(),
            format!("lights[{i}]: a {kind} light needs `{f}`"),
        )
    };
    let forbid = |present: bool, f: &str, kind: &str| -> Result<(), LoadError> {
        if present {
            Err(cx.at_path(&path(f), &format!("a {kind} light has no `{f}`")))
        } else {
            Ok(())
        }
    };
    let intensity = l.intensity.map_or(Vec3::ONE, v3);
    let attenuation = l.attenuation.unwrap_or([1.0, 0.0, 0.0]);
    let kind = match l.kind {
        LightKindName::Point => {
            forbid(l.direction.is_some(), "direction", "point")?;
            forbid(l.cutoff.is_some(), "cutoff", "point")?;
            forbid(l.exponent.is_some(), "exponent", "point")?;
            LightKind::Point {
                position: v3(l.position.ok_or_else(|| missing("position", "point"))?),
                attenuation,
            }
        }
        LightKindName::Directional => {
            forbid(l.position.is_some(), "position", "directional")?;
            forbid(l.attenuation.is_some(), "attenuation", "directional")?;
            forbid(l.cutoff.is_some(), "cutoff", "directional")?;
            forbid(l.exponent.is_some(), "exponent", "directional")?;
            LightKind::Directional {
                direction: v3(l
                    .direction
                    .ok_or_else(|| missing("direction", "directional"))?),
            }
        }
        LightKindName::Spot => LightKind::Spot {
            position: v3(l.position.ok_or_else(|| missing("position", "spot"))?),
            direction: v3(l.direction.ok_or_else(|| missing("direction", "spot"))?),
            cutoff: l.cutoff.unwrap_or(30.0),
            exponent: l.exponent.unwrap_or(0.0),
            attenuation,
        },
    };
    Ok(Light {
        kind,
        diffuse: l.diffuse.map_or(intensity, v3),
        specular: l.specular.map_or(intensity, v3),
    })
}

/// The primitive parameters an object sets, with their spans.
fn primitive_params(o: &RawObject) -> Vec<(&'static str, f64, Range<usize>)> {
    let mut out = Vec::new();
    let mut num = |name: &'static str, v: &Option<Spanned<f64>>| {
        if let Some(s) = v {
            out.push((name, *s.get_ref(), s.span()));
        }
    };
    num("radius", &o.radius);
    num("segments", &o.segments);
    num("rings", &o.rings);
    num("subdivisions", &o.subdivisions);
    num("size", &o.size);
    num("height", &o.height);
    num("tube_radius", &o.tube_radius);
    num("tube_segments", &o.tube_segments);
    num("tessellation", &o.tessellation);
    if let Some(c) = &o.caps {
        out.push(("caps", if *c.get_ref() { 1.0 } else { 0.0 }, c.span()));
    }
    out
}

/// A mesh made for an object, and the file it came from (for the file's materials).
type ObjectMesh = (Arc<Mesh>, Option<Arc<mesh_file::MeshFile>>);

/// The mesh of object `i`: a primitive or a file, with its normals chosen, and the file it
/// was read from.
fn object_mesh(
    i: usize,
    o: &RawObject,
    cx: &Cx,
    base: MeshSource,
    cache: &mut HashMap<(String, String), ObjectMesh>,
) -> Result<ObjectMesh, LoadError> {
    let name = o.mesh.get_ref();
    let params = primitive_params(o);
    let mode: Option<NormalMode> = o.normals.map(Into::into);
    let is_file = name.contains('.') || name.contains('/') || name.contains('\\');
    let crease = match &o.crease_angle {
        None => None,
        Some(c) => {
            let a = *c.get_ref();
            if !(0.0..=180.0).contains(&a) {
                return Err(cx.at_span(
                    c.span(),
                    format!("objects[{i}]: crease_angle must be in 0..=180 degrees, got {a}"),
                ));
            }
            if matches!(mode, Some(NormalMode::Face | NormalMode::File)) {
                return Err(cx.at_span(
                    c.span(),
                    format!("objects[{i}]: crease_angle applies to normals = \"average\", \"area\" or \"angle\""),
                ));
            }
            Some(a)
        }
    };
    let key = (
        name.clone(),
        format!(
            "{params:?} {mode:?} {crease:?}",
            params = params.iter().map(|p| (p.0, p.1)).collect::<Vec<_>>()
        ),
    );
    if let Some(m) = cache.get(&key) {
        return Ok(m.clone());
    }
    let mesh = if is_file {
        if let Some((p, _, span)) = params.first() {
            return Err(cx.at_span(
                span.clone(),
                format!(
                    "objects[{i}]: `{p}` is a primitive parameter; it does not apply to a mesh file"
                ),
            ));
        }
        let (path, read): (PathBuf, Result<_, LoadError>) = match base {
            MeshSource::Dir(base) => {
                let path = base.join(name);
                let read = mesh_file::load_file(&path);
                (path, read)
            }
            MeshSource::Files(files) => {
                let path = files.path(name);
                let read = match mesh_file::Format::of_path(&path) {
                    None => Err(mesh_file::unsupported(&path)),
                    Some(format) => files
                        .read(name)
                        .map_err(|e| LoadError::io(&path, &e))
                        .and_then(|bytes| mesh_file::read(format, &path, &bytes, files)),
                };
                (path, read)
            }
        };
        let file = read.map_err(|e| {
            if e.kind == ErrorKind::NotFound {
                LoadError {
                    kind: ErrorKind::NotFound,
                    ..cx.at_span(
                        o.mesh.span(),
                        format!("objects[{i}]: mesh file {} not found", path.display()),
                    )
                }
            } else {
                e
            }
        })?;
        cx.warnings
            .borrow_mut()
            .extend(file.warnings.iter().cloned());
        // STL has no vertex normals: its welded vertices are smoothed only within the quick
        // look's crease angle, so that a CAD part keeps its edges sharp.
        let is_stl = mesh_file::Format::of_path(&path) == Some(mesh_file::Format::Stl);
        let crease = crease.or((is_stl && mode.is_none() && !file.mesh.has_normals())
            .then_some(crate::QUICK_LOOK_CREASE_DEGREES));
        let mesh = match crease {
            Some(a) => normals::with_creases(&file.mesh, mode.unwrap_or(NormalMode::Average), a),
            None => normals::apply(file.mesh.clone(), mode.unwrap_or(NormalMode::File)),
        };
        let out = (Arc::new(mesh), Some(Arc::new(file)));
        cache.insert(key, out.clone());
        return Ok(out);
    } else {
        let mut primitive = Primitive::from_name(name).map_err(|e| {
            let hint = nearest(name, &Primitive::NAMES)
                .map_or(String::new(), |n| format!("; did you mean \"{n}\"?"));
            cx.at_span(o.mesh.span(), format!("objects[{i}]: {e}{hint}"))
        })?;
        for (p, v, span) in &params {
            primitive
                .set(p, *v)
                .map_err(|e| cx.at_span(span.clone(), format!("objects[{i}]: {e}")))?;
        }
        match crease {
            Some(a) => {
                normals::with_creases(&primitive.mesh(), mode.unwrap_or(NormalMode::Average), a)
            }
            None => normals::apply(primitive.mesh(), mode.unwrap_or(NormalMode::Average)),
        }
    };
    let out = (Arc::new(mesh), None);
    cache.insert(key, out.clone());
    Ok(out)
}
