//! `Scene.to_toml`: a scene in the scene contract's TOML format.
//!
//! Every value is written, so the file does not depend on the defaults. Numbers are written
//! with the shortest decimal that reads back as the same `f32`, so a scene whose meshes are
//! primitives or files reads back equal. Meshes built from arrays are written as OBJ files
//! next to the scene (and only when the scene is written to a path).

use crate::convert::{self, name_of};
use crate::errors;
use crate::mesh::{Param, PyMesh, Source};
use crate::scene::{PyObject3d, PyScene};
use litpipe::glam::Vec3;
use litpipe::{LightKind, Material, Mesh, Projection};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn num(v: f32) -> String {
    format!("{v:?}")
}

fn arr(v: Vec3) -> String {
    format!("[{}, {}, {}]", num(v.x), num(v.y), num(v.z))
}

/// A TOML basic string.
fn quote(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            '\r' => out.push_str("\\r"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A TOML key: bare when it can be, quoted otherwise.
fn key(s: &str) -> String {
    let bare = !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if bare { s.to_string() } else { quote(s) }
}

/// Wavefront OBJ text of `mesh` (with `vn` normals, `vt` texture coordinates and `v x y z r g
/// b` vertex colours when it has them).
fn obj_text(mesh: &Mesh) -> String {
    let mut s = String::from("# written by litpipe (Scene.to_toml)\n");
    for (i, p) in mesh.positions().iter().enumerate() {
        let _ = write!(s, "v {} {} {}", num(p.x), num(p.y), num(p.z));
        if let Some(c) = mesh.colors().get(i) {
            let _ = write!(s, " {} {} {}", num(c.x), num(c.y), num(c.z));
        }
        s.push('\n');
    }
    for t in mesh.uvs() {
        let _ = writeln!(s, "vt {} {}", num(t.x), num(t.y));
    }
    for n in mesh.normals() {
        let _ = writeln!(s, "vn {} {} {}", num(n.x), num(n.y), num(n.z));
    }
    let with_uvs = !mesh.uvs().is_empty();
    let with_normals = mesh.has_normals();
    let corner = |i: u32| match (with_uvs, with_normals) {
        (false, false) => format!("{i}"),
        (true, false) => format!("{i}/{i}"),
        (false, true) => format!("{i}//{i}"),
        (true, true) => format!("{i}/{i}/{i}"),
    };
    for t in mesh.triangles() {
        let [a, b, c] = t.map(|i| corner(i + 1));
        let _ = writeln!(s, "f {a} {b} {c}");
    }
    s
}

/// The scene's TOML; with `path`, also writes it there and its array meshes beside it.
pub fn write(py: Python<'_>, scene: &PyScene, path: Option<&Path>) -> PyResult<String> {
    let core = scene.to_core_checked(py)?;
    let out_dir: Option<PathBuf> = path.map(|p| {
        let dir = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::path::absolute(&dir).unwrap_or(dir)
    });
    let stem = path
        .and_then(|p| p.file_stem())
        .map_or("scene".to_string(), |s| s.to_string_lossy().into_owned());

    let mut s = String::from("# written by litpipe (Scene.to_toml)\n\n");
    let r = &core.render;
    let _ = writeln!(s, "[render]");
    let _ = writeln!(s, "width = {}", r.width);
    let _ = writeln!(s, "height = {}", r.height);
    let _ = writeln!(s, "shading = \"{}\"", name_of(r.shading, convert::SHADING));
    let _ = writeln!(s, "background = {}", arr(r.background));
    let _ = writeln!(s, "cull = \"{}\"", name_of(r.cull, convert::CULL));
    let _ = writeln!(s, "two_sided = {}", r.two_sided);
    let _ = writeln!(
        s,
        "interpolation = \"{}\"",
        name_of(r.interpolation, convert::INTERPOLATION)
    );
    let _ = writeln!(
        s,
        "specular = \"{}\"",
        name_of(r.specular, convert::SPECULAR)
    );
    let _ = writeln!(s, "viewer = \"{}\"", name_of(r.viewer, convert::VIEWER));
    let _ = writeln!(
        s,
        "encoding = \"{}\"",
        name_of(r.encoding, convert::ENCODING)
    );
    let _ = writeln!(s, "attenuate_specular = {}", r.attenuate_specular);
    let _ = writeln!(s, "samples = {}", r.samples);
    let _ = writeln!(s, "alpha = {}", r.alpha);

    let c = &core.camera;
    let _ = writeln!(s, "\n[camera]");
    let _ = writeln!(s, "eye = {}", arr(c.eye));
    let _ = writeln!(s, "target = {}", arr(c.target));
    let _ = writeln!(s, "up = {}", arr(c.up));
    match c.projection {
        Projection::Perspective { fov_y } => {
            let _ = writeln!(s, "projection = \"perspective\"\nfov_y = {}", num(fov_y));
        }
        Projection::Orthographic { height } => {
            let _ = writeln!(s, "projection = \"orthographic\"\nheight = {}", num(height));
        }
    }
    let _ = writeln!(s, "near = {}", num(c.near));
    let _ = writeln!(s, "far = {}", num(c.far));

    let _ = writeln!(s, "\n[ambient]\nintensity = {}", arr(core.ambient));

    for l in &core.lights {
        let _ = writeln!(s, "\n[[lights]]");
        match l.kind {
            LightKind::Point {
                position,
                attenuation,
            } => {
                let _ = writeln!(s, "kind = \"point\"\nposition = {}", arr(position));
                let _ = writeln!(s, "attenuation = {}", arr(Vec3::from_array(attenuation)));
            }
            LightKind::Directional { direction } => {
                let _ = writeln!(s, "kind = \"directional\"\ndirection = {}", arr(direction));
            }
            LightKind::Spot {
                position,
                direction,
                cutoff,
                exponent,
                attenuation,
            } => {
                let _ = writeln!(s, "kind = \"spot\"\nposition = {}", arr(position));
                let _ = writeln!(s, "direction = {}", arr(direction));
                let _ = writeln!(s, "cutoff = {}\nexponent = {}", num(cutoff), num(exponent));
                let _ = writeln!(s, "attenuation = {}", arr(Vec3::from_array(attenuation)));
            }
        }
        let _ = writeln!(
            s,
            "diffuse = {}\nspecular = {}",
            arr(l.diffuse),
            arr(l.specular)
        );
    }

    // Materials get their own name where they have one, shared by identity and by value. An
    // object drawn with its mesh file's materials names none, as in the scene file it reads
    // back from; one without a material whose mesh has no file materials is written with the
    // material it is drawn with.
    let objects = scene.objects.bind(py);
    let mut by_ptr: Vec<(usize, String)> = Vec::new();
    let mut named: Vec<(String, Material)> = Vec::new();
    let mut object_material: Vec<Option<String>> = Vec::new();
    for item in objects.iter() {
        let o = item.cast::<PyObject3d>()?.try_borrow()?;
        let (ptr, name, inner) = match &o.material {
            Some(material) => {
                let ptr = material.as_ptr() as usize;
                if let Some((_, n)) = by_ptr.iter().find(|(p, _)| *p == ptr) {
                    object_material.push(Some(n.clone()));
                    continue;
                }
                let m = material.bind(py).try_borrow()?;
                (Some(ptr), m.name.clone(), m.inner)
            }
            None => {
                let mesh = o.mesh.get();
                if mesh.file_materials()?.is_some() {
                    object_material.push(None);
                    continue;
                }
                (None, None, mesh.material.unwrap_or(o.fallback))
            }
        };
        let base = name.unwrap_or_else(|| "material".to_string());
        let mut k = 1;
        let name = loop {
            let candidate = if k == 1 {
                base.clone()
            } else {
                format!("{base}_{k}")
            };
            match named.iter().find(|(n, _)| *n == candidate) {
                Some((_, existing)) if *existing == inner => break candidate,
                Some(_) => k += 1,
                None => {
                    named.push((candidate.clone(), inner));
                    break candidate;
                }
            }
        };
        if let Some(ptr) = ptr {
            by_ptr.push((ptr, name.clone()));
        }
        object_material.push(Some(name));
    }
    for (name, m) in &named {
        let _ = writeln!(s, "\n[materials.{}]", key(name));
        let _ = writeln!(s, "ambient_color = {}", arr(m.ambient_color));
        let _ = writeln!(s, "diffuse_color = {}", arr(m.diffuse_color));
        let _ = writeln!(s, "specular_color = {}", arr(m.specular_color));
        let _ = writeln!(s, "emission = {}", arr(m.emission));
        let _ = writeln!(
            s,
            "ka = {}\nkd = {}\nks = {}",
            num(m.ka),
            num(m.kd),
            num(m.ks)
        );
        let _ = writeln!(s, "shininess = {}", num(m.shininess));
    }

    let mut side_files: Vec<(PathBuf, String)> = Vec::new();
    let mut array_meshes: Vec<(usize, String)> = Vec::new();
    for (i, item) in objects.iter().enumerate() {
        let o = item.cast::<PyObject3d>()?.try_borrow()?;
        let mesh: &PyMesh = o.mesh.get();
        let _ = writeln!(s, "\n[[objects]]");
        match &mesh.source {
            Source::Primitive { primitive, params } => {
                let _ = writeln!(s, "mesh = {}", quote(primitive.name()));
                for (k, v) in params {
                    let value = match v {
                        Param::Int(i) => i.to_string(),
                        Param::Float(f) => format!("{f:?}"),
                        Param::Bool(b) => b.to_string(),
                    };
                    let _ = writeln!(s, "{} = {value}", key(k));
                }
            }
            Source::File(file) => {
                let shown = match &out_dir {
                    Some(dir) => file.strip_prefix(dir).unwrap_or(file),
                    None => file.as_path(),
                };
                let _ = writeln!(s, "mesh = {}", quote(&shown.to_string_lossy()));
            }
            Source::Arrays => {
                let Some(dir) = &out_dir else {
                    return Err(PyValueError::new_err(format!(
                        "objects[{i}]: the mesh was built from arrays and has no file; pass a path to to_toml() to write it as an OBJ file next to the scene"
                    )));
                };
                let ptr = o.mesh.as_ptr() as usize;
                let file_name = match array_meshes.iter().find(|(p, _)| *p == ptr) {
                    Some((_, n)) => n.clone(),
                    None => {
                        let n = format!("{stem}.mesh{}.obj", array_meshes.len());
                        let data = mesh.core()?;
                        side_files.push((dir.join(&n), obj_text(&data)));
                        array_meshes.push((ptr, n.clone()));
                        n
                    }
                };
                let _ = writeln!(s, "mesh = {}", quote(&file_name));
            }
        }
        if let Some(name) = &object_material[i] {
            let _ = writeln!(s, "material = {}", quote(name));
        }
        let t = &o.transform;
        let _ = writeln!(s, "translate = {}", arr(t.translate));
        let _ = writeln!(s, "rotate = {}", arr(t.rotate));
        if t.scale.x == t.scale.y && t.scale.y == t.scale.z {
            let _ = writeln!(s, "scale = {}", num(t.scale.x));
        } else {
            let _ = writeln!(s, "scale = {}", arr(t.scale));
        }
        if let Some(n) = o.normals {
            let _ = writeln!(s, "normals = \"{}\"", name_of(n, convert::NORMALS));
        }
    }

    if let Some(path) = path {
        for (file, text) in &side_files {
            litpipe_io::image::write_atomically(file, text.as_bytes()).map_err(errors::load)?;
        }
        litpipe_io::image::write_atomically(path, s.as_bytes()).map_err(errors::load)?;
    }
    Ok(s)
}
