//! A session: the page's parameters, the scene they describe, and the views rendered from it.
//!
//! The page and the native reference renderer drive a session with the same text, a list of
//! `key=value` items separated by `;` or newlines (see [`Params::set`] for the keys), so that a
//! browser frame and a native frame of the same parameters can be compared byte for byte.
//!
//! The scene is rebuilt from the parameters for every frame (it is a few small values); only
//! the mesh, with its normals and its framing, is cached until the object or the normals change.
//! All drawing is done by [`litpipe::Renderer`]; the views other than `color` are made from the
//! renderer's outputs:
//!
//! - `ambient`, `diffuse`, `specular`: one term of the illumination equation
//!   (`Outputs::terms`: `ka Oa Ia`, the diffuse terms of all lights, their specular terms),
//!   interpolated as the shading mode interpolates, clamped and encoded like the full image;
//!   with linear encoding the three add up to `color` wherever nothing clamps.
//! - `normal`: `Outputs::normal`, the eye-space shading normal, as `round(255 * (N + 1) / 2)`.
//! - `depth`: `Outputs::depth`, the window depth, stretched over the covered pixels (near is
//!   bright).
//! - `checker`: the colour image times a 3D checker (8 cells across the object) of the
//!   interpolated surface position (`Outputs::position`, mapped back to world space), bright
//!   cells 1 and dark cells 0.35: a texture stand-in that shows how `interpolation = screen`
//!   bends what is drawn on a surface (the lecture's slide 36).

use crate::meshes::{ObjectKind, parse_obj, read_mesh};
use litpipe::glam::{Vec3, Vec4Swizzles};
use litpipe::pipeline::output::encode;
use litpipe::scene::{
    Camera, Cull, Encoding, Interpolation, Light, LightKind, Material, Object, Projection,
    RenderSettings, Scene, Shading, SpecularModel, Transform, Viewer,
};
use litpipe::{Mesh, NormalMode, Outputs, Renderer};
use std::sync::Arc;

/// What the image shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum View {
    /// The rendered image.
    Color,
    /// The ambient term alone.
    Ambient,
    /// The diffuse term alone.
    Diffuse,
    /// The specular term alone.
    Specular,
    /// Eye-space normals as colours.
    Normal,
    /// Window depth as grey.
    Depth,
    /// The image times a checker of the surface position.
    Checker,
}

impl View {
    const ALL: [(&'static str, View); 7] = [
        ("color", View::Color),
        ("ambient", View::Ambient),
        ("diffuse", View::Diffuse),
        ("specular", View::Specular),
        ("normal", View::Normal),
        ("depth", View::Depth),
        ("checker", View::Checker),
    ];
}

/// The largest image side a session renders.
pub const MAX_SIDE: u32 = 4096;

/// Everything the page can set. The defaults are the page's start-up state.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    /// `width`, pixels, 1..=4096 (default 512).
    pub width: u32,
    /// `height`, pixels, 1..=4096 (default 512).
    pub height: u32,
    /// `object`: `sphere_coarse`, `sphere_fine`, `icosphere`, `teapot` (default), `torus`,
    /// `cube`, `cylinder`, `plane`, `tjunction`, or `obj` (the last OBJ file loaded).
    pub object: ObjectKind,
    /// `normals`: `file` (default: the generator's analytic normals, or the OBJ file's),
    /// `average`, `area`, `angle`, `face`.
    pub normals: NormalMode,
    /// `shading`: `flat`, `gouraud`, `phong` (default).
    pub shading: Shading,
    /// `interpolation`: `perspective` (default), `screen`.
    pub interpolation: Interpolation,
    /// `specular`: `phong` (default, `(R.V)^n`), `blinn` (`(N.H)^n`).
    pub specular: SpecularModel,
    /// `viewer`: `local` (default), `infinite`.
    pub viewer: Viewer,
    /// `encoding`: `linear` (default), `srgb`.
    pub encoding: Encoding,
    /// `attenuate_specular`: `1` (default) or `0`, the lecture's literal form.
    pub attenuate_specular: bool,
    /// `samples` per pixel: `1` (default), `2`, `4`, `8` or `16` (multisampled anti-aliasing,
    /// as `render.samples`; the page asks for 4).
    pub samples: u32,
    /// `ka`, 0..=10.
    pub ka: f32,
    /// `kd`, 0..=10.
    pub kd: f32,
    /// `ks`, 0..=10.
    pub ks: f32,
    /// `n`, the specular exponent, 0..=100000.
    pub n: f32,
    /// `attenuation=a,b,c`: `f_att = 1 / (a + b d + c d^2)`, non-negative, not all zero.
    pub attenuation: [f32; 3],
    /// `color=r,g,b`: the object colour `Oa = Od` (linear); `Os` is white.
    pub color: Vec3,
    /// `light_color=r,g,b`: `Id = Is` of the first light.
    pub light_color: Vec3,
    /// `light=x,y,z`: the first point light, world space (the object fits the unit sphere).
    pub light: Vec3,
    /// `light2`: `1` or `0` (default), the second point light.
    pub light2: bool,
    /// `light2_color=r,g,b`.
    pub light2_color: Vec3,
    /// `light2_position=x,y,z`.
    pub light2_position: Vec3,
    /// `ambient=r,g,b`: `Ia`.
    pub ambient: Vec3,
    /// `background=r,g,b`.
    pub background: Vec3,
    /// `yaw`, degrees: the camera orbits the object's centre; 0 looks from +z, 90 from +x.
    pub yaw: f32,
    /// `pitch`, degrees, -89..=89: positive looks from above.
    pub pitch: f32,
    /// `distance` of the eye from the centre, 0.2..=100, in units of the object's radius.
    pub distance: f32,
    /// `fov`, the vertical field of view, degrees, 1..=170.
    pub fov: f32,
    /// `view`: `color` (default), `ambient`, `diffuse`, `specular`, `normal`, `depth`,
    /// `checker`.
    pub view: View,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            width: 512,
            height: 512,
            object: ObjectKind::Teapot,
            normals: NormalMode::File,
            shading: Shading::Phong,
            interpolation: Interpolation::Perspective,
            specular: SpecularModel::Phong,
            viewer: Viewer::Local,
            encoding: Encoding::Linear,
            attenuate_specular: true,
            samples: 1,
            ka: 0.15,
            kd: 0.7,
            ks: 0.5,
            n: 40.0,
            attenuation: [1.0, 0.0, 0.0],
            color: Vec3::new(0.8, 0.25, 0.15),
            light_color: Vec3::ONE,
            light: Vec3::new(1.5, 2.0, 2.5),
            light2: false,
            light2_color: Vec3::new(0.35, 0.4, 0.55),
            light2_position: Vec3::new(-3.0, 0.5, 1.0),
            ambient: Vec3::ONE,
            background: Vec3::new(0.07, 0.075, 0.09),
            yaw: 20.0,
            pitch: 20.0,
            distance: 3.8,
            fov: 35.0,
            view: View::Color,
        }
    }
}

fn keyword<T: Copy>(key: &str, value: &str, table: &[(&str, T)]) -> Result<T, String> {
    table
        .iter()
        .find(|(name, _)| *name == value)
        .map(|&(_, v)| v)
        .ok_or_else(|| {
            let names: Vec<&str> = table.iter().map(|(n, _)| *n).collect();
            format!("{key} must be one of {}, not \"{value}\"", names.join(", "))
        })
}

fn number(key: &str, value: &str, lo: f32, hi: f32) -> Result<f32, String> {
    let x: f32 = value
        .trim()
        .parse()
        .map_err(|_| format!("{key} must be a number, not \"{value}\""))?;
    if !(lo..=hi).contains(&x) {
        return Err(format!("{key} must be from {lo} to {hi}, not {value}"));
    }
    Ok(x)
}

fn vector(key: &str, value: &str, lo: f32, hi: f32) -> Result<Vec3, String> {
    let parts: Vec<&str> = value.split(',').collect();
    if parts.len() != 3 {
        return Err(format!(
            "{key} must be three numbers x,y,z, not \"{value}\""
        ));
    }
    let mut v = [0.0; 3];
    for (slot, part) in v.iter_mut().zip(parts) {
        *slot = number(key, part, lo, hi)?;
    }
    Ok(Vec3::from_array(v))
}

fn flag(key: &str, value: &str) -> Result<bool, String> {
    keyword(
        key,
        value,
        &[("1", true), ("0", false), ("true", true), ("false", false)],
    )
}

impl Params {
    /// Applies every `key=value` item of `text`, separated by `;` or newlines; blank items
    /// are ignored. Stops at the first bad item, with the items before it applied.
    pub fn apply(&mut self, text: &str) -> Result<(), String> {
        for item in text.split([';', '\n']) {
            let item = item.trim();
            if item.is_empty() {
                continue;
            }
            let (key, value) = item
                .split_once('=')
                .ok_or_else(|| format!("\"{item}\" is not key=value"))?;
            self.set(key.trim(), value.trim())?;
        }
        Ok(())
    }

    /// Sets one parameter; the keys are the field names documented on [`Params`].
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), String> {
        const BIG: f32 = 1e6;
        match key {
            "width" => self.width = number(key, value, 1.0, MAX_SIDE as f32)? as u32,
            "height" => self.height = number(key, value, 1.0, MAX_SIDE as f32)? as u32,
            "object" => self.object = keyword(key, value, &ObjectKind::ALL)?,
            "normals" => {
                self.normals = keyword(
                    key,
                    value,
                    &[
                        ("file", NormalMode::File),
                        ("average", NormalMode::Average),
                        ("area", NormalMode::Area),
                        ("angle", NormalMode::Angle),
                        ("face", NormalMode::Face),
                    ],
                )?
            }
            "shading" => {
                self.shading = keyword(
                    key,
                    value,
                    &[
                        ("flat", Shading::Flat),
                        ("gouraud", Shading::Gouraud),
                        ("phong", Shading::Phong),
                    ],
                )?
            }
            "interpolation" => {
                self.interpolation = keyword(
                    key,
                    value,
                    &[
                        ("perspective", Interpolation::Perspective),
                        ("screen", Interpolation::Screen),
                    ],
                )?
            }
            "specular" => {
                self.specular = keyword(
                    key,
                    value,
                    &[
                        ("phong", SpecularModel::Phong),
                        ("blinn", SpecularModel::Blinn),
                    ],
                )?
            }
            "viewer" => {
                self.viewer = keyword(
                    key,
                    value,
                    &[("local", Viewer::Local), ("infinite", Viewer::Infinite)],
                )?
            }
            "encoding" => {
                self.encoding = keyword(
                    key,
                    value,
                    &[("linear", Encoding::Linear), ("srgb", Encoding::Srgb)],
                )?
            }
            "attenuate_specular" => self.attenuate_specular = flag(key, value)?,
            "samples" => {
                self.samples = keyword(
                    key,
                    value,
                    &[("1", 1), ("2", 2), ("4", 4), ("8", 8), ("16", 16)],
                )?
            }
            "ka" => self.ka = number(key, value, 0.0, 10.0)?,
            "kd" => self.kd = number(key, value, 0.0, 10.0)?,
            "ks" => self.ks = number(key, value, 0.0, 10.0)?,
            "n" => self.n = number(key, value, 0.0, 100_000.0)?,
            "attenuation" => {
                let abc = vector(key, value, 0.0, BIG)?;
                if abc == Vec3::ZERO {
                    return Err("attenuation a,b,c must not all be 0".to_owned());
                }
                self.attenuation = abc.to_array();
            }
            "color" => self.color = vector(key, value, 0.0, BIG)?,
            "light_color" => self.light_color = vector(key, value, 0.0, BIG)?,
            "light" => self.light = vector(key, value, -BIG, BIG)?,
            "light2" => self.light2 = flag(key, value)?,
            "light2_color" => self.light2_color = vector(key, value, 0.0, BIG)?,
            "light2_position" => self.light2_position = vector(key, value, -BIG, BIG)?,
            "ambient" => self.ambient = vector(key, value, 0.0, BIG)?,
            "background" => self.background = vector(key, value, 0.0, BIG)?,
            "yaw" => self.yaw = number(key, value, -BIG, BIG)?,
            "pitch" => self.pitch = number(key, value, -89.0, 89.0)?,
            "distance" => self.distance = number(key, value, 0.2, 100.0)?,
            "fov" => self.fov = number(key, value, 1.0, 170.0)?,
            "view" => self.view = keyword(key, value, &View::ALL)?,
            _ => return Err(format!("unknown parameter \"{key}\"")),
        }
        Ok(())
    }

    /// The camera: orbiting the origin (where the object's centre is put) at `distance`.
    pub fn camera(&self) -> Camera {
        let (yaw, pitch) = (self.yaw.to_radians(), self.pitch.to_radians());
        let eye = self.distance
            * Vec3::new(
                pitch.cos() * yaw.sin(),
                pitch.sin(),
                pitch.cos() * yaw.cos(),
            );
        Camera {
            eye,
            target: Vec3::ZERO,
            up: Vec3::Y,
            projection: Projection::Perspective { fov_y: self.fov },
            // The object fits the unit sphere around the target.
            near: (self.distance - 1.5).max(0.02),
            far: self.distance + 1.5,
        }
    }
}

/// The mesh of the current object, with normals applied, and the transform that puts its
/// bounding sphere at the origin with radius 1.
struct Prepared {
    object: ObjectKind,
    normals: NormalMode,
    obj_generation: u64,
    mesh: Arc<Mesh>,
    transform: Transform,
}

/// One page's renderer state.
pub struct Session {
    /// The parameters, as last set.
    pub params: Params,
    renderer: Renderer,
    obj: Option<Arc<Mesh>>,
    obj_generation: u64,
    prepared: Option<Prepared>,
    rgba: Vec<u8>,
    size: (u32, u32),
    triangles: usize,
}

impl Session {
    /// A session with the default parameters.
    pub fn new() -> Result<Session, String> {
        // In the browser the module has one thread; natively, use every core (the image does
        // not depend on the number of threads).
        let threads = if cfg!(target_family = "wasm") { 1 } else { 0 };
        let renderer = Renderer::new(threads).map_err(|e| e.to_string())?;
        Ok(Session {
            params: Params::default(),
            renderer,
            obj: None,
            obj_generation: 0,
            prepared: None,
            rgba: Vec::new(),
            size: (0, 0),
            triangles: 0,
        })
    }

    /// Parses an OBJ file's text and makes it the current object (`object=obj`).
    pub fn load_obj(&mut self, text: &str) -> Result<(), String> {
        let mesh = parse_obj(text)?;
        self.obj = Some(Arc::new(mesh));
        self.obj_generation += 1;
        self.params.object = ObjectKind::Obj;
        Ok(())
    }

    /// Reads a mesh file's bytes (OBJ, PLY, STL, GLB or glTF, by the extension of `name`) and
    /// makes it the current object (`object=obj`).
    pub fn load_mesh(&mut self, name: &str, bytes: &[u8]) -> Result<(), String> {
        let mesh = read_mesh(name, bytes)?;
        self.obj = Some(Arc::new(mesh));
        self.obj_generation += 1;
        self.params.object = ObjectKind::Obj;
        Ok(())
    }

    /// The mesh and transform of the current object, rebuilt only when it changed.
    fn prepare(&mut self) -> Result<&Prepared, String> {
        let (object, normals) = (self.params.object, self.params.normals);
        let fresh = self.prepared.as_ref().is_some_and(|p| {
            p.object == object && p.normals == normals && p.obj_generation == self.obj_generation
        });
        if !fresh {
            let mesh = match object.builtin_mesh() {
                Some(mesh) => mesh,
                None => self
                    .obj
                    .as_deref()
                    .cloned()
                    .ok_or("object=obj, but no OBJ file has been loaded")?,
            };
            let mesh = litpipe::normals::apply(mesh, normals);
            let transform = unit_framing(&mesh);
            self.prepared = Some(Prepared {
                object,
                normals,
                obj_generation: self.obj_generation,
                mesh: Arc::new(mesh),
                transform,
            });
        }
        Ok(self.prepared.as_ref().expect("prepared just above"))
    }

    /// The scene that the parameters describe.
    pub fn scene(&mut self) -> Result<Scene, String> {
        let p = self.params.clone();
        let prepared = self.prepare()?;
        let material = Material {
            ambient_color: p.color,
            diffuse_color: p.color,
            specular_color: Vec3::ONE,
            emission: Vec3::ZERO,
            ka: p.ka,
            kd: p.kd,
            ks: p.ks,
            shininess: p.n,
        };
        let point = |position: Vec3, color: Vec3| Light {
            kind: LightKind::Point {
                position,
                attenuation: p.attenuation,
            },
            diffuse: color,
            specular: color,
        };
        let mut lights = vec![point(p.light, p.light_color)];
        if p.light2 {
            lights.push(point(p.light2_position, p.light2_color));
        }
        let open = prepared.object.is_open();
        Ok(Scene {
            render: RenderSettings {
                width: p.width,
                height: p.height,
                shading: p.shading,
                background: p.background,
                cull: if open { Cull::None } else { Cull::Back },
                two_sided: open,
                interpolation: p.interpolation,
                specular: p.specular,
                viewer: p.viewer,
                encoding: p.encoding,
                attenuate_specular: p.attenuate_specular,
                samples: p.samples,
                alpha: false,
            },
            camera: p.camera(),
            ambient: p.ambient,
            lights,
            objects: vec![Object {
                mesh: Arc::clone(&prepared.mesh),
                material,
                transform: prepared.transform,
            }],
        })
    }

    /// Renders the current view into the RGBA buffer ([`Session::rgba`]).
    pub fn render(&mut self) -> Result<(), String> {
        let view = self.params.view;
        let scene = self.scene()?;
        let term = matches!(view, View::Ambient | View::Diffuse | View::Specular);
        let outputs = Outputs {
            normal: view == View::Normal,
            depth: view == View::Depth || term,
            terms: term,
            position: view == View::Checker,
            linear: view == View::Checker,
            ..Outputs::default()
        };
        let frame = self
            .renderer
            .render_with(&scene, outputs)
            .map_err(|e| e.to_string())?;
        self.triangles = frame.stats.triangles;
        self.size = (frame.width, frame.height);
        let n = frame.width as usize * frame.height as usize;
        self.rgba.clear();
        self.rgba.resize(4 * n, 255);
        for (out, rgb) in self
            .rgba
            .chunks_exact_mut(4)
            .zip(frame.color.chunks_exact(3))
        {
            out[..3].copy_from_slice(rgb);
        }
        let covered = |plane: &[f32], i: usize| {
            plane[3 * i] != 0.0 || plane[3 * i + 1] != 0.0 || plane[3 * i + 2] != 0.0
        };
        match view {
            View::Ambient | View::Diffuse | View::Specular => {
                let terms = frame
                    .terms
                    .as_ref()
                    .ok_or("the renderer made no term images")?;
                let plane = match view {
                    View::Ambient => &terms.ambient,
                    View::Diffuse => &terms.diffuse,
                    _ => &terms.specular,
                };
                let depth = frame.depth.as_deref().unwrap_or_default();
                let encoding = scene.render.encoding;
                for (i, _) in depth.iter().enumerate().filter(|&(_, &d)| d < 1.0) {
                    let c = Vec3::from_slice(&plane[3 * i..3 * i + 3]);
                    self.rgba[4 * i..4 * i + 3].copy_from_slice(&encode(c, encoding));
                }
            }
            View::Normal => {
                let normal = frame.normal.as_deref().unwrap_or_default();
                for i in (0..n).filter(|&i| covered(normal, i)) {
                    for c in 0..3 {
                        let v = 0.5 * (normal[3 * i + c] + 1.0);
                        self.rgba[4 * i + c] = (255.0 * v.clamp(0.0, 1.0)).round() as u8;
                    }
                }
            }
            View::Depth => {
                let depth = frame.depth.as_deref().unwrap_or_default();
                let drawn = || depth.iter().copied().filter(|&d| d < 1.0);
                let lo = drawn().fold(f32::INFINITY, f32::min);
                let hi = drawn().fold(f32::NEG_INFINITY, f32::max);
                let span = (hi - lo).max(1e-12);
                for (i, &d) in depth.iter().enumerate().filter(|&(_, &d)| d < 1.0) {
                    let grey = 1.0 - 0.85 * (d - lo) / span;
                    let byte = (255.0 * grey).round() as u8;
                    self.rgba[4 * i..4 * i + 3].fill(byte);
                }
            }
            View::Checker => {
                let position = frame.position.as_deref().unwrap_or_default();
                let linear = frame.linear.as_deref().unwrap_or_default();
                let world_from_eye = scene.camera.eye_from_world().inverse();
                let encoding = scene.render.encoding;
                for i in (0..n).filter(|&i| covered(position, i)) {
                    let eye = Vec3::from_slice(&position[3 * i..3 * i + 3]);
                    let world = (world_from_eye * eye.extend(1.0)).xyz();
                    // Cells centred on the axes, so that a plane through the origin does not
                    // sit on a cell boundary.
                    let cell = (4.0 * world + 0.5).floor();
                    let dark = (cell.x + cell.y + cell.z).rem_euclid(2.0) != 0.0;
                    let factor = if dark { 0.35 } else { 1.0 };
                    let c = factor * Vec3::from_slice(&linear[3 * i..3 * i + 3]);
                    self.rgba[4 * i..4 * i + 3].copy_from_slice(&encode(c, encoding));
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// The last rendered image: RGBA bytes, row 0 at the top, alpha 255.
    pub fn rgba(&self) -> &[u8] {
        &self.rgba
    }

    /// The width and height of the last rendered image, `(0, 0)` before the first.
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// Triangles submitted in the last frame.
    pub fn triangles(&self) -> usize {
        self.triangles
    }
}

/// The transform that puts the mesh's bounding box centre at the origin and scales the
/// farthest vertex from it to distance 1.
fn unit_framing(mesh: &Mesh) -> Transform {
    let (lo, hi) = mesh.bounds().unwrap_or((Vec3::splat(-1.0), Vec3::ONE));
    let centre = 0.5 * (lo + hi);
    let radius = mesh
        .positions()
        .iter()
        .map(|p| p.distance(centre))
        .fold(0.0f32, f32::max);
    let scale = if radius > 0.0 { 1.0 / radius } else { 1.0 };
    Transform {
        scale: Vec3::splat(scale),
        rotate: Vec3::ZERO,
        translate: -scale * centre,
    }
}
