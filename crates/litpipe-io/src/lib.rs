//! litpipe's edges: scene files, mesh files and images. The core (`litpipe`) does no I/O.
//!
//! - [`scene_file`]: TOML scenes in the scene contract's format, with errors that point at the
//!   line and column and suggest the nearest valid key;
//! - [`mesh_file`]: OBJ (with MTL), PLY, STL, glTF and GLB meshes; [`mesh_writer`] writes
//!   OBJ ([`obj_writer`]), PLY and STL;
//! - [`image`]: PNG files, written atomically;
//! - [`framing`]: a default camera, lights and material for any mesh;
//! - [`default_scene`]: the lecture's room (slides 19 and 20), embedded.

#![warn(missing_docs)]

pub mod error;
pub mod framing;
pub mod image;
pub mod mesh_file;
pub mod mesh_writer;
pub mod obj_writer;
pub mod scene_file;

pub use error::{ErrorKind, LoadError};

use std::path::Path;

/// The TOML of the embedded default scene, the lecture's room.
pub const ROOM_TOML: &str = include_str!("../../../scenes/room.toml");

/// The lecture's room: purple walls, a brown floor, a desk with a computer, a chair, a teapot,
/// a vase, a potted plant and a white sphere hanging from the ceiling (slides 19 and 20).
pub fn default_scene() -> litpipe::Scene {
    scene_file::parse(ROOM_TOML, Path::new("<built-in room>"), Path::new(""))
        .expect("the embedded room scene is valid (tested)")
}

/// The crease angle of the automatic framing for meshes without normals.
pub const QUICK_LOOK_CREASE_DEGREES: f32 = 60.0;

/// Reads a scene or a mesh: a `.toml` file is a scene, anything else a mesh framed
/// automatically with `render` as its settings.
pub fn load_scene_or_mesh(
    path: &Path,
    render: litpipe::RenderSettings,
) -> Result<litpipe::Scene, LoadError> {
    load_scene_or_mesh_from(path, render, framing::View::default()).map(|(scene, _)| scene)
}

/// [`load_scene_or_mesh`], with a mesh framed from `view`, and the warnings the files gave
/// (such as a missing `.mtl` file), one line each.
pub fn load_scene_or_mesh_from(
    path: &Path,
    render: litpipe::RenderSettings,
    view: framing::View,
) -> Result<(litpipe::Scene, Vec<String>), LoadError> {
    let is_toml = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
    if is_toml {
        scene_file::load_with_warnings(path)
    } else {
        let file = mesh_file::load_file(path)?;
        Ok((quick_look(&file, render, view), file.warnings))
    }
}

/// The quick look of a mesh file: framed from `view`, with the file's materials where it has
/// them and the framing's neutral material elsewhere.
pub fn quick_look(
    file: &mesh_file::MeshFile,
    render: litpipe::RenderSettings,
    view: framing::View,
) -> litpipe::Scene {
    // The file's normals if it has them; otherwise averaged normals split at creases sharper
    // than 60 degrees, so a box looks like a box (slide 38 shows the alternative).
    let mesh = if file.mesh.has_normals() {
        file.mesh.clone()
    } else {
        litpipe::normals::with_creases(
            &file.mesh,
            litpipe::NormalMode::Average,
            QUICK_LOOK_CREASE_DEGREES,
        )
    };
    let objects = file.objects(
        std::sync::Arc::new(mesh),
        litpipe::scene::Transform::default(),
        None,
        framing::default_material(),
    );
    framing::frame_objects(objects, render, view)
}
